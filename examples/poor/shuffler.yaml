# yaml-language-server: $schema=../../schemas/animset.schema.json
#
# A deliberately poor animation set: it validates (`locomo validate --strict` finds nothing), and
# `locomo evaluate examples/poor/shuffler.yaml` fails it, saying why. The judge's own test that it can fail.
#
# What is poor about it, and what the judge reports:
# - its only walking turns are 90 and 180 degrees: most other corners are stops where the path goes
#   on (stops_where_path_goes_on per corner), the rest turning clips warped by up to 20 degrees
#   (turn_warp_deg; it declares turn_warp_deg: 25, past the 15-degree default);
# - the walk's speed scale and playback rate may change by only 1%, so the walk can seldom be fitted
#   to bring a stop's or a turn's entry foot down on time (wrong_foot_entries, where it cannot);
# - its 90-degree walking turns need 7 m (a wide arc): played across a corner they cut it, and the
#   character's disc leaves the 2 m hallway (clearance_violation_frames);
# - short moves have one step: fail-safes (failsafe_segments per segment) and slow short distances
#   (duration_regret_s).
format: 1
name: shuffler
description: "A deliberately poor set (examples/poor) - it validates, and locomo evaluate fails it."
default_stance: stand
settings:
  turn_warp_deg: 25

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
    limits: {speed_scale: [0.99, 1.01], playback_rate: [0.99, 1.01], rate_change_per_s: 0.5}
    posttransfer:
      - {clip: civ_walk_stop_l,   to: {stance: stand}, space: 0.8, entry_foot: left}
      - {clip: civ_walk_stop_r,   to: {stance: stand}, space: 0.8, entry_foot: right}
      - {clip: civ_walk_turn_l90, to: {transfer: walk}, turn: 90,  space: 7.0, entry_foot: left}
      - {clip: civ_walk_turn_r90, to: {transfer: walk}, turn: -90, space: 7.0, entry_foot: right}
      - {clip: civ_walk_turn_180, to: {transfer: walk}, turn: 180, space: 1.0, entry_foot: left}

direct:
  - {clip: civ_step_f,    from: {stance: stand}, to: {stance: stand}, displacement: [0.55, 0.0], space: 0.65}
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
  civ_step_f:           {duration: 0.7}
  civ_turn_l45:         {duration: 0.6}
  civ_turn_r45:         {duration: 0.6}
  civ_turn_l90:         {duration: 0.8}
  civ_turn_r90:         {duration: 0.8}
  civ_turn_180:         {duration: 1.1}
