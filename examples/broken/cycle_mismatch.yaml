# yaml-language-server: $schema=../../schemas/animset.schema.json
# BROKEN ON PURPOSE (P004): The walk loop lasts 1.5 cycles: foot phases drift every loop (a warning, an error here by locomo.toml).
# `locomo validate` reports P004 at the line whose comment says so (expect: ...).
format: 1
name: cycle_mismatch
default_stance: stand

stances:
  stand:
    idle: [idle]
    pretransfer:
      - {clip: start_f,    transfer: walk, direction: 0,   space: 0.8, exit_foot: left}
      - {clip: start_l90,  transfer: walk, direction: 90,  space: 1.0, exit_foot: right}
      - {clip: start_r90,  transfer: walk, direction: -90, space: 1.0, exit_foot: left}
      - {clip: start_b180, transfer: walk, direction: 180, space: 1.2, exit_foot: left}
    failsafe:
      turn: [turn_l45, turn_r45, turn_l90, turn_r90, turn_180]
      step: [step_f]

transfers:
  walk:
    stance: stand
    loop: [walk_loop]  # expect: P004
    speed: 1.3
    cycle: {length: 1.15, left: [0.0, 0.6], right: [0.5, 0.1]}
    posttransfer:
      - {clip: stop_l,        to: {stance: stand}, space: 0.8, entry_foot: left}
      - {clip: stop_r,        to: {stance: stand}, space: 0.8, entry_foot: right}
      - {clip: walk_turn_l90, to: {transfer: walk}, turn: 90,  space: 1.1, entry_foot: left}
      - {clip: walk_turn_r90, to: {transfer: walk}, turn: -90, space: 1.1, entry_foot: right}
      - {clip: walk_turn_180, to: {transfer: walk}, turn: 180, space: 1.0, entry_foot: left}

direct:
  - {clip: step_f,   from: {stance: stand}, to: {stance: stand}, displacement: [0.55, 0.0], space: 0.65}
  - {clip: turn_l45, from: {stance: stand}, to: {stance: stand}, turn: 45,  space: 0.5}
  - {clip: turn_r45, from: {stance: stand}, to: {stance: stand}, turn: -45, space: 0.5}
  - {clip: turn_l90, from: {stance: stand}, to: {stance: stand}, turn: 90,  space: 0.5}
  - {clip: turn_r90, from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.5}
  - {clip: turn_180, from: {stance: stand}, to: {stance: stand}, turn: 180, space: 0.6}

clips:
  idle:          {duration: 5.0, loop: true}
  start_f:       {duration: 0.8}
  start_l90:     {duration: 1.0}
  start_r90:     {duration: 1.0}
  start_b180:    {duration: 1.2}
  walk_loop:     {duration: 1.725, loop: true}
  stop_l:        {duration: 0.9}
  stop_r:        {duration: 0.9}
  walk_turn_l90: {duration: 1.1}
  walk_turn_r90: {duration: 1.1}
  walk_turn_180: {duration: 1.3}
  step_f:        {duration: 0.7}
  turn_l45:      {duration: 0.6}
  turn_r45:      {duration: 0.6}
  turn_l90:      {duration: 0.8}
  turn_r90:      {duration: 0.8}
  turn_180:      {duration: 1.1}
