# yaml-language-server: $schema=../schemas/animset.schema.json
#
# A walk-only civilian: one stance, one gait, starts in four directions, stops on either foot,
# turns while walking (20, 45, 70, 90, 110, 135, 160 and 180 degrees), turns in place, single, short and double
# steps in eight directions. No running, no crouching.
format: 1
name: civilian
description: Walk-only townsperson.
default_stance: stand

settings:
  # The walk's stops are short (0.8 m) against its stride (1.5 m): a stop may be played up to half
  # longer or shorter (a longer or shorter last step), so that a short walk from a start ends on the
  # planted foot instead of a wrong one, or a turn in place.
  stop_warp: 0.5

stances:
  stand:
    idle: [civ_idle, civ_idle_check_phone]
    pretransfer:
      - {clip: civ_start_walk_f,    transfer: walk, direction: 0,   space: 0.8, exit_foot: left}
      - {clip: civ_start_walk_l90,  transfer: walk, direction: 90,  space: 1.0, exit_foot: right}
      - {clip: civ_start_walk_r90,  transfer: walk, direction: -90, space: 1.0, exit_foot: left}
      - {clip: civ_start_walk_b180, transfer: walk, direction: 180, space: 1.2, exit_foot: left}
    failsafe:
      turn: [civ_turn_l90, civ_turn_r90, civ_turn_180, civ_turn_l45, civ_turn_r45]
      step: [civ_step_f]

transfers:
  walk:
    stance: stand
    loop: [civ_walk_loop]
    speed: 1.3
    cycle: {length: 1.15, left: [0.0, 0.6], right: [0.5, 0.1]}
    limits: {speed_scale: [0.8, 1.2], playback_rate: [0.85, 1.15], rate_change_per_s: 0.5}
    posttransfer:
      - {clip: civ_walk_stop_l,   to: {stance: stand}, space: 0.8, entry_foot: left}
      - {clip: civ_walk_stop_r,   to: {stance: stand}, space: 0.8, entry_foot: right}
      - {clip: civ_walk_turn_l90, to: {transfer: walk}, turn: 90,  space: 1.1, entry_foot: left}
      - {clip: civ_walk_turn_r90, to: {transfer: walk}, turn: -90, space: 1.1, entry_foot: right}
      - {clip: civ_walk_turn_180, to: {transfer: walk}, turn: 180, space: 1.0, entry_foot: left}
      - {clip: civ_walk_turn_l20, to: {transfer: walk}, turn: 20,  space: 1.2, entry_foot: left}
      - {clip: civ_walk_turn_r20, to: {transfer: walk}, turn: -20, space: 1.2, entry_foot: right}
      - {clip: civ_walk_turn_l45, to: {transfer: walk}, turn: 45,  space: 1.1, entry_foot: left}
      - {clip: civ_walk_turn_r45, to: {transfer: walk}, turn: -45, space: 1.1, entry_foot: right}
      - {clip: civ_walk_turn_l135, to: {transfer: walk}, turn: 135,  space: 1.0, entry_foot: left}
      - {clip: civ_walk_turn_r135, to: {transfer: walk}, turn: -135, space: 1.0, entry_foot: right}
      - {clip: civ_walk_turn_l70, to: {transfer: walk}, turn: 70, space: 1.1, entry_foot: left}
      - {clip: civ_walk_turn_r70, to: {transfer: walk}, turn: -70, space: 1.1, entry_foot: right}
      # 60-degree walking turns: indoor corridors meet at 53-59 degrees (den312d's diagonals), midway
      # between the 45 and 70 clips, where either was warped 11-13 degrees.
      - {clip: civ_walk_turn_l60, to: {transfer: walk}, turn: 60, space: 1.1, entry_foot: left}
      - {clip: civ_walk_turn_r60, to: {transfer: walk}, turn: -60, space: 1.1, entry_foot: right}
      - {clip: civ_walk_turn_l110, to: {transfer: walk}, turn: 110, space: 1.05, entry_foot: left}
      - {clip: civ_walk_turn_r110, to: {transfer: walk}, turn: -110, space: 1.05, entry_foot: right}
      - {clip: civ_walk_turn_l160, to: {transfer: walk}, turn: 160, space: 1.0, entry_foot: left}
      - {clip: civ_walk_turn_r160, to: {transfer: walk}, turn: -160, space: 1.0, entry_foot: right}

direct:
  - {clip: civ_step_f,    from: {stance: stand}, to: {stance: stand}, displacement: [0.55, 0.0], space: 0.65}
  - {clip: civ_step_short_f, from: {stance: stand}, to: {stance: stand}, displacement: [0.25, 0.0], space: 0.35}
  - {clip: civ_two_steps_f,  from: {stance: stand}, to: {stance: stand}, displacement: [1.1, 0.0],  space: 1.2}
  - {clip: civ_step_l,     from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.45],  space: 0.55}
  - {clip: civ_step_r,     from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.45], space: 0.55}
  - {clip: civ_step_fl45,  from: {stance: stand}, to: {stance: stand}, displacement: [0.4, 0.4],   space: 0.65}
  - {clip: civ_step_fr45,  from: {stance: stand}, to: {stance: stand}, displacement: [0.4, -0.4],  space: 0.65}
  - {clip: civ_step_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.45, 0.0], space: 0.55}
  - {clip: civ_step_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.35, 0.35], space: 0.6}
  - {clip: civ_step_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.35, -0.35], space: 0.6}
  - {clip: civ_two_steps_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 1.1], space: 1.2}
  - {clip: civ_two_steps_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -1.1], space: 1.2}
  - {clip: civ_two_steps_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.9, 0.0], space: 1.0}
  - {clip: civ_two_steps_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.8, 0.8], space: 1.25}
  - {clip: civ_two_steps_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.8, -0.8], space: 1.25}
  # short steps in eight directions (0.25 m: a shuffle, never a turn in place first) and back-diagonal double steps
  - {clip: civ_step_short_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.25], space: 0.35}
  - {clip: civ_step_short_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.25], space: 0.35}
  - {clip: civ_step_short_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.25, 0.0], space: 0.35}
  - {clip: civ_step_short_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, 0.18], space: 0.35}
  - {clip: civ_step_short_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, -0.18], space: 0.35}
  - {clip: civ_step_short_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, 0.18], space: 0.35}
  - {clip: civ_step_short_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, -0.18], space: 0.35}
  - {clip: civ_two_steps_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.75, 0.75], space: 1.21}
  - {clip: civ_two_steps_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.75, -0.75], space: 1.21}
  - {clip: civ_turn_l45,  from: {stance: stand}, to: {stance: stand}, turn: 45,  space: 0.5}
  - {clip: civ_turn_r45,  from: {stance: stand}, to: {stance: stand}, turn: -45, space: 0.5}
  - {clip: civ_turn_l90,  from: {stance: stand}, to: {stance: stand}, turn: 90,  space: 0.5}
  - {clip: civ_turn_r90,  from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.5}
  - {clip: civ_turn_180,  from: {stance: stand}, to: {stance: stand}, turn: 180, space: 0.6}

clips:
  civ_idle:             {duration: 5.0, loop: true}
  civ_idle_check_phone: {duration: 6.0}
  civ_start_walk_f:     {duration: 0.8}
  civ_start_walk_l90:   {duration: 1.0}
  civ_start_walk_r90:   {duration: 1.0}
  civ_start_walk_b180:  {duration: 1.2}
  civ_walk_loop:        {duration: 2.3, loop: true}
  civ_walk_stop_l:      {duration: 0.9}
  civ_walk_stop_r:      {duration: 0.9}
  civ_walk_turn_l90:    {duration: 1.1}
  civ_walk_turn_r90:    {duration: 1.1}
  civ_walk_turn_180:    {duration: 1.3}
  civ_walk_turn_l20:    {duration: 0.95}
  civ_walk_turn_r20:    {duration: 0.95}
  civ_walk_turn_l45:    {duration: 0.95}
  civ_walk_turn_r45:    {duration: 0.95}
  civ_walk_turn_l135:   {duration: 1.2}
  civ_walk_turn_r135:   {duration: 1.2}
  civ_walk_turn_l70:    {duration: 1.05}
  civ_walk_turn_r70:    {duration: 1.05}
  civ_walk_turn_l60:    {duration: 1.0}
  civ_walk_turn_r60:    {duration: 1.0}
  civ_walk_turn_l110:   {duration: 1.15}
  civ_walk_turn_r110:   {duration: 1.15}
  civ_walk_turn_l160:   {duration: 1.25}
  civ_walk_turn_r160:   {duration: 1.25}
  civ_step_f:           {duration: 0.7}
  civ_step_short_f:     {duration: 0.5}
  civ_two_steps_f:      {duration: 1.1}
  civ_step_l:           {duration: 0.7}
  civ_step_r:           {duration: 0.7}
  civ_step_fl45:        {duration: 0.7}
  civ_step_fr45:        {duration: 0.7}
  civ_step_b:           {duration: 0.8}
  civ_step_bl135:       {duration: 0.8}
  civ_step_br135:       {duration: 0.8}
  civ_two_steps_l:      {duration: 1.3}
  civ_two_steps_r:      {duration: 1.3}
  civ_two_steps_b:      {duration: 1.4}
  civ_two_steps_fl45:   {duration: 1.2}
  civ_two_steps_fr45:   {duration: 1.2}
  civ_step_short_l: {duration: 0.5}
  civ_step_short_r: {duration: 0.5}
  civ_step_short_b: {duration: 0.5}
  civ_step_short_fl45: {duration: 0.5}
  civ_step_short_fr45: {duration: 0.5}
  civ_step_short_bl135: {duration: 0.5}
  civ_step_short_br135: {duration: 0.5}
  civ_two_steps_bl135: {duration: 1.3}
  civ_two_steps_br135: {duration: 1.3}
  civ_turn_l45:         {duration: 0.6}
  civ_turn_r45:         {duration: 0.6}
  civ_turn_l90:         {duration: 0.8}
  civ_turn_r90:         {duration: 0.8}
  civ_turn_180:         {duration: 1.1}
