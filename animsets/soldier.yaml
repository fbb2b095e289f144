# yaml-language-server: $schema=../schemas/animset.schema.json
#
# The default animation set: an infantry soldier who stands and crouches, walks, runs and
# crouch-walks, starts in eight directions, stops on either foot, turns while running (flowing, and sharp
# ones for tight corridors), turns in place, takes single steps and jumps over low obstacles from a run.
#
# Angles are degrees, positive to the left; lengths are metres; times are seconds.
# Spaces are hand-tweaked: the floor a clip needs along its travel direction.
format: 1
name: soldier
description: Infantry soldier, stand and crouch, walk / run / crouch-walk, jump over low cover.
default_stance: stand

settings:
  failsafe_turn_tolerance_deg: 25
  # The run's stops may be played up to 30% longer or shorter (0.72 m of 2.4): a run stride is 2.45 m,
  # so some stop lands its entry foot at speed scale 1 at every distance past a start and a stop.
  stop_warp: 0.3
  failsafe_step_max_m: 1.0

stances:
  stand:
    idle: [stand_idle, stand_idle_look_around]
    pretransfer:
      # Starts into the run in eight directions, relative to the facing at the start.
      - {clip: stand_start_run_f,     transfer: run, direction: 0,    space: 2.2, exit_foot: left}
      - {clip: stand_start_run_fl45,  transfer: run, direction: 45,   space: 2.3, exit_foot: left}
      - {clip: stand_start_run_l90,   transfer: run, direction: 90,   space: 2.5, exit_foot: right}
      - {clip: stand_start_run_bl135, transfer: run, direction: 135,  space: 2.8, exit_foot: right}
      - {clip: stand_start_run_b180,  transfer: run, direction: 180,  space: 3.0, exit_foot: left}
      - {clip: stand_start_run_br135, transfer: run, direction: -135, space: 2.8, exit_foot: left}
      - {clip: stand_start_run_r90,   transfer: run, direction: -90,  space: 2.5, exit_foot: left}
      - {clip: stand_start_run_fr45,  transfer: run, direction: -45,  space: 2.3, exit_foot: right}
      # Starts into the walk.
      - {clip: stand_start_walk_f,    transfer: walk, direction: 0,   space: 0.9, exit_foot: left}
      - {clip: stand_start_walk_l90,  transfer: walk, direction: 90,  space: 1.1, exit_foot: right}
      - {clip: stand_start_walk_r90,  transfer: walk, direction: -90, space: 1.1, exit_foot: left}
      - {clip: stand_start_walk_b180, transfer: walk, direction: 180, space: 1.3, exit_foot: left}
    changes:
      - {clip: stand_to_crouch, to: crouch, space: 0.3}
    failsafe:
      turn: [stand_turn_l45, stand_turn_r45, stand_turn_l90, stand_turn_r90, stand_turn_180]
      step: [stand_step_f]

  crouch:
    idle: [crouch_idle]
    # No crouch-to-run clip on purpose: to run from a crouch the planner stands up first.
    pretransfer:
      - {clip: crouch_start_walk_f,    transfer: crouch_walk, direction: 0,   space: 0.8, exit_foot: left}
      - {clip: crouch_start_walk_l90,  transfer: crouch_walk, direction: 90,  space: 1.0, exit_foot: right}
      - {clip: crouch_start_walk_r90,  transfer: crouch_walk, direction: -90, space: 1.0, exit_foot: left}
      - {clip: crouch_start_walk_b180, transfer: crouch_walk, direction: 180, space: 1.2, exit_foot: left}
    changes:
      - {clip: crouch_to_stand, to: stand, space: 0.3}
    failsafe:
      turn: [crouch_turn_l45, crouch_turn_r45, crouch_turn_l90, crouch_turn_r90, crouch_turn_180]
      step: [crouch_step_f]

transfers:
  walk:
    stance: stand
    loop: [walk_loop]
    speed: 1.5
    cycle: {length: 1.1, left: [0.0, 0.6], right: [0.5, 0.1]}
    limits: {speed_scale: [0.8, 1.2], playback_rate: [0.85, 1.15], rate_change_per_s: 0.5}
    posttransfer:
      - {clip: walk_stop_l,    to: {stance: stand}, space: 0.9, entry_foot: left}
      - {clip: walk_stop_r,    to: {stance: stand}, space: 0.9, entry_foot: right}
      - {clip: walk_turn_l90,  to: {transfer: walk}, turn: 90,  space: 1.2, entry_foot: left}
      - {clip: walk_turn_r90,  to: {transfer: walk}, turn: -90, space: 1.2, entry_foot: right}
      - {clip: walk_turn_180,  to: {transfer: walk}, turn: 180, space: 1.0, entry_foot: left}
      - {clip: walk_to_run,    to: {transfer: run},  space: 1.6, entry_foot: left}
      # Walking turns between the 90s, as the civilian has them: grid routes bend at 18-27, 34-45 and 53-63 degrees,
      # and a walk with only 90/180 turns stopped at every one of them (den312d's one-cell jogs and doors, where the
      # run's turns cut too deep). A walking turn is one stride (about 1.1-1.3 m over 0.9-1.15 s), planted on the
      # inside foot as the 90s are: the shallow ones keep nearly the walk's pace (1.45 m/s at 20 degrees), the sharp
      # ones slow to about 0.9 m/s, as the 180 does, so the curve's radius stays at 0.4-0.6 m (a fraction of the run's
      # sharp cuts) and fits a one-cell corner with the corner margin the route keeps.
      - {clip: walk_turn_l20,  to: {transfer: walk}, turn: 20,   space: 1.3,  entry_foot: left}
      - {clip: walk_turn_r20,  to: {transfer: walk}, turn: -20,  space: 1.3,  entry_foot: right}
      - {clip: walk_turn_l45,  to: {transfer: walk}, turn: 45,   space: 1.25, entry_foot: left}
      - {clip: walk_turn_r45,  to: {transfer: walk}, turn: -45,  space: 1.25, entry_foot: right}
      - {clip: walk_turn_l60,  to: {transfer: walk}, turn: 60,   space: 1.2,  entry_foot: left}
      - {clip: walk_turn_r60,  to: {transfer: walk}, turn: -60,  space: 1.2,  entry_foot: right}
      - {clip: walk_turn_l70,  to: {transfer: walk}, turn: 70,   space: 1.2,  entry_foot: left}
      - {clip: walk_turn_r70,  to: {transfer: walk}, turn: -70,  space: 1.2,  entry_foot: right}
      - {clip: walk_turn_l110, to: {transfer: walk}, turn: 110,  space: 1.15, entry_foot: left}
      - {clip: walk_turn_r110, to: {transfer: walk}, turn: -110, space: 1.15, entry_foot: right}
      - {clip: walk_turn_l135, to: {transfer: walk}, turn: 135,  space: 1.1,  entry_foot: left}
      - {clip: walk_turn_r135, to: {transfer: walk}, turn: -135, space: 1.1,  entry_foot: right}
      - {clip: walk_turn_l160, to: {transfer: walk}, turn: 160,  space: 1.05, entry_foot: left}
      - {clip: walk_turn_r160, to: {transfer: walk}, turn: -160, space: 1.05, entry_foot: right}

  run:
    stance: stand
    loop: [run_loop]
    speed: 3.5
    cycle: {length: 0.7, left: [0.0, 0.35], right: [0.5, 0.85]}
    limits: {speed_scale: [0.85, 1.15], playback_rate: [0.9, 1.1], rate_change_per_s: 0.6}
    posttransfer:
      - {clip: run_stop_l,      to: {stance: stand}, space: 2.4, entry_foot: left}
      - {clip: run_stop_r,      to: {stance: stand}, space: 2.4, entry_foot: right}
      # Quick stops (issue 17): the run's stops take 1.68-3.12 m warped, so a short last leg after a turning clip or a
      # passed corner (den312d's 1.7-1.9 m legs off its 1:2 diagonals) often had no stop on the foot the run left
      # down. A harder braking stop, 3.5 m/s to rest in 1.8 m (1.26-2.34 m warped) over 1.0 s (3.4 m/s^2, under
      # max_accel_mps2), on either foot, then 0.2 s to settle: 0.27 s dearer over the last 2.4 m than a long stop, taken
      # where no long one lands its foot near speed scale 1. (At 1.6 m it also fitted a 2.24 m jog between two sharp
      # cuts, and the soldier stopped and started again in the jog where it ran through.)
      - {clip: run_stop_quick_l, to: {stance: stand}, space: 1.8, entry_foot: left}
      - {clip: run_stop_quick_r, to: {stance: stand}, space: 1.8, entry_foot: right}
      - {clip: run_turn_l20,    to: {transfer: run}, turn: 20,   space: 1.9, entry_foot: right}
      - {clip: run_turn_r20,    to: {transfer: run}, turn: -20,  space: 1.9, entry_foot: left}
      - {clip: run_turn_l70, to: {transfer: run}, turn: 70, space: 2.3, entry_foot: right}
      - {clip: run_turn_r70, to: {transfer: run}, turn: -70, space: 2.3, entry_foot: left}
      - {clip: run_turn_l110, to: {transfer: run}, turn: 110, space: 2.8, entry_foot: right}
      - {clip: run_turn_r110, to: {transfer: run}, turn: -110, space: 2.8, entry_foot: left}
      - {clip: run_turn_l160, to: {transfer: run}, turn: 160, space: 3.1, entry_foot: right}
      - {clip: run_turn_r160, to: {transfer: run}, turn: -160, space: 3.1, entry_foot: left}
      - {clip: run_turn_l45,    to: {transfer: run}, turn: 45,   space: 2.0, entry_foot: right}
      - {clip: run_turn_r45,    to: {transfer: run}, turn: -45,  space: 2.0, entry_foot: left}
      - {clip: run_turn_l90,    to: {transfer: run}, turn: 90,   space: 2.6, entry_foot: right}
      - {clip: run_turn_r90,    to: {transfer: run}, turn: -90,  space: 2.6, entry_foot: left}
      - {clip: run_turn_l135,   to: {transfer: run}, turn: 135,  space: 3.0, entry_foot: right}
      - {clip: run_turn_r135,   to: {transfer: run}, turn: -135, space: 3.0, entry_foot: left}
      - {clip: run_turn_180,    to: {transfer: run}, turn: 180,  space: 3.2, entry_foot: left}
      # The 45 and 70 degree flowing turns captured on the other foot too: a run start leaves on the left foot,
      # so an 8 m leg into a left turn landed the right foot only at the limit of the speed scale (or not at all:
      # the soldier stopped at 65-75 degree left corners), and the sharp turns below won on open ground.
      - {clip: run_turn_l45_lf, to: {transfer: run}, turn: 45, space: 2.0, entry_foot: left}
      - {clip: run_turn_r45_rf, to: {transfer: run}, turn: -45, space: 2.0, entry_foot: right}
      - {clip: run_turn_l70_lf, to: {transfer: run}, turn: 70, space: 2.3, entry_foot: left}
      - {clip: run_turn_r70_rf, to: {transfer: run}, turn: -70, space: 2.3, entry_foot: right}
      # ... and the 20 degree ones: a 30 degree corner after the start took the left-foot 45 warped 15 (the
      # right-foot 20 landed no foot within the speed scale).
      - {clip: run_turn_l20_lf, to: {transfer: run}, turn: 20, space: 1.9, entry_foot: left}
      - {clip: run_turn_r20_rf, to: {transfer: run}, turn: -20, space: 1.9, entry_foot: right}
      # 30 degree flowing turns between the 20s and the 45s: grid routes bend at 26.6 and 33.7 degrees (1:2 and
      # 2:3 diagonals), 12.5 degrees from either, and those corners played a turn warped 11-12.7 degrees.
      - {clip: run_turn_l30, to: {transfer: run}, turn: 30, space: 1.95, entry_foot: right}
      - {clip: run_turn_r30, to: {transfer: run}, turn: -30, space: 1.95, entry_foot: left}
      # Sharp running turns for tight corridors (issue 17: den312d's 1-3 m ones stopped the soldier at 60-76 degree
      # corners): he brakes into the corner to about 2-2.5 m/s, plants and pushes off along the new line, so the
      # clip takes 1.4-1.5 m of floor (the flowing turns above 2.3-2.6 m) over one run cycle (0.7 s: a mean
      # 2.0-2.1 m/s, against their 3.3); at that speed the curve's tightest radius (0.8-1.0 m) asks well under
      # max_accel_mps2. Captured planting either foot, so the approach need not be re-timed; on open ground the
      # flowing turns stay cheaper where one matches.
      - {clip: run_cut_l60_lf, to: {transfer: run}, turn: 60, space: 1.5, entry_foot: left}
      - {clip: run_cut_l60_rf, to: {transfer: run}, turn: 60, space: 1.5, entry_foot: right}
      - {clip: run_cut_r60_lf, to: {transfer: run}, turn: -60, space: 1.5, entry_foot: left}
      - {clip: run_cut_r60_rf, to: {transfer: run}, turn: -60, space: 1.5, entry_foot: right}
      - {clip: run_cut_l70_lf, to: {transfer: run}, turn: 70, space: 1.4, entry_foot: left}
      - {clip: run_cut_l70_rf, to: {transfer: run}, turn: 70, space: 1.4, entry_foot: right}
      - {clip: run_cut_r70_lf, to: {transfer: run}, turn: -70, space: 1.4, entry_foot: left}
      - {clip: run_cut_r70_rf, to: {transfer: run}, turn: -70, space: 1.4, entry_foot: right}
      # ... and at 45 degrees (1.5 m, 0.65 s): den312d's 2.24 m legs between a 27 and a 42 degree corner left 0.26 m of
      # run between a 30-degree turn and a flowing 45's 1 m run-in, too little to bring either foot down (S row 65).
      - {clip: run_cut_l45_lf, to: {transfer: run}, turn: 45, space: 1.5, entry_foot: left}
      - {clip: run_cut_l45_rf, to: {transfer: run}, turn: 45, space: 1.5, entry_foot: right}
      - {clip: run_cut_r45_lf, to: {transfer: run}, turn: -45, space: 1.5, entry_foot: left}
      - {clip: run_cut_r45_rf, to: {transfer: run}, turn: -45, space: 1.5, entry_foot: right}
      - {clip: run_to_walk,     to: {transfer: walk}, space: 1.8, entry_foot: right}
      - {clip: run_jump_takeoff, to: {transfer: jump_over}, space: 1.5, entry_foot: left}
      # A hard stop that leaves the soldier off balance: not final, the recovery must follow.
      - clip: run_stop_skid
        to: {stance: stand}
        space: 1.9
        entry_foot: right
        final: false
        then: [stand_skid_recover]

  crouch_walk:
    stance: crouch
    loop: [crouch_walk_loop]
    speed: 1.0
    cycle: {length: 1.3, left: [0.0, 0.62], right: [0.5, 0.12]}
    limits: {speed_scale: [0.8, 1.2], playback_rate: [0.85, 1.15], rate_change_per_s: 0.5}
    posttransfer:
      - {clip: crouch_walk_stop_l,   to: {stance: crouch}, space: 0.7, entry_foot: left}
      - {clip: crouch_walk_stop_r,   to: {stance: crouch}, space: 0.7, entry_foot: right}
      - {clip: crouch_walk_turn_l90, to: {transfer: crouch_walk}, turn: 90,  space: 1.0, entry_foot: left}
      - {clip: crouch_walk_turn_r90, to: {transfer: crouch_walk}, turn: -90, space: 1.0, entry_foot: right}
      - {clip: crouch_walk_turn_180, to: {transfer: crouch_walk}, turn: 180, space: 0.9, entry_foot: left}

  jump_over:
    description: Vault a low obstacle (up to 1 m high) from a run; entered only from run_jump_takeoff.
    stance: stand
    kind: traversal
    flag: jump
    distance: 2.4
    loop: [jump_over_low]
    speed: 4.0
    cycle: {length: 0.6, left: [0.0, 0.15], right: [0.85, 1.0]}
    limits: {speed_scale: [0.95, 1.05], playback_rate: [0.95, 1.05], rate_change_per_s: 0.2}
    posttransfer:
      - {clip: jump_land_run,  to: {transfer: run},   space: 1.2, entry_foot: right}
      - {clip: jump_land_stop, to: {stance: stand},   space: 2.2, entry_foot: right}

direct:
  # Single steps (the fail-safe step is the forward one).
  - {clip: stand_step_f,  from: {stance: stand}, to: {stance: stand}, displacement: [0.6, 0.0],  space: 0.7}
  - {clip: stand_step_b,  from: {stance: stand}, to: {stance: stand}, displacement: [-0.5, 0.0], space: 0.6}
  - {clip: stand_step_l,  from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.5],  space: 0.6}
  - {clip: stand_step_r,  from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.5], space: 0.6}
  - {clip: stand_two_steps_f, from: {stance: stand}, to: {stance: stand}, displacement: [1.2, 0.0], space: 1.3}
  - {clip: stand_step_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.45, 0.45],  space: 0.75}
  - {clip: stand_step_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.45, -0.45], space: 0.75}
  - {clip: stand_three_steps_f, from: {stance: stand}, to: {stance: stand}, displacement: [1.8, 0.0], space: 1.9}
  - {clip: stand_step_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.4, 0.4], space: 0.7}
  - {clip: stand_step_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.4, -0.4], space: 0.7}
  - {clip: stand_two_steps_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 1.0], space: 1.1}
  - {clip: stand_two_steps_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -1.0], space: 1.1}
  - {clip: stand_two_steps_b, from: {stance: stand}, to: {stance: stand}, displacement: [-1.0, 0.0], space: 1.1}
  - {clip: stand_two_steps_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.85, 0.85], space: 1.3}
  - {clip: stand_two_steps_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.85, -0.85], space: 1.3}
  # short steps in eight directions (0.25 m: a shuffle, never a turn in place first) and back-diagonal double steps
  - {clip: stand_step_short_f, from: {stance: stand}, to: {stance: stand}, displacement: [0.25, 0.0], space: 0.35}
  - {clip: stand_step_short_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.25], space: 0.35}
  - {clip: stand_step_short_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.25], space: 0.35}
  - {clip: stand_step_short_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.25, 0.0], space: 0.35}
  - {clip: stand_step_short_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, 0.18], space: 0.35}
  - {clip: stand_step_short_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, -0.18], space: 0.35}
  - {clip: stand_step_short_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, 0.18], space: 0.35}
  - {clip: stand_step_short_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, -0.18], space: 0.35}
  - {clip: stand_two_steps_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.8, 0.8], space: 1.28}
  - {clip: stand_two_steps_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.8, -0.8], space: 1.28}
  # dashes: a run start and a stop as one clip, for the distances below a run start and a run stop (4.6 m)
  - {clip: stand_dash_f, from: {stance: stand}, to: {stance: stand}, displacement: [2.8, 0.0], space: 3.0}
  - {clip: stand_dash_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [1.98, 1.98], space: 3.0}
  - {clip: stand_dash_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [1.98, -1.98], space: 3.0}
  - {clip: stand_dash_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 3.0], space: 3.2}
  - {clip: stand_dash_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -3.0], space: 3.2}
  - {clip: stand_dash_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-2.33, 2.33], space: 3.5}
  - {clip: stand_dash_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-2.33, -2.33], space: 3.5}
  - {clip: stand_dash_b, from: {stance: stand}, to: {stance: stand}, displacement: [-3.4, 0.0], space: 3.6}
  # short side dashes (2 m): below the 3 m side dash the soldier walked a start and a stop, 0.35 s slower at 2 m than at 2.25 m
  - {clip: stand_dash_short_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 2.0], space: 2.2}
  - {clip: stand_dash_short_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -2.0], space: 2.2}
  # three steps in the other seven directions (1.6 m): short moves from a turned facing without a turn in place
  - {clip: stand_three_steps_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 1.6], space: 1.8}
  - {clip: stand_three_steps_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -1.6], space: 1.8}
  - {clip: stand_three_steps_b, from: {stance: stand}, to: {stance: stand}, displacement: [-1.6, 0.0], space: 1.8}
  - {clip: stand_three_steps_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [1.15, 1.15], space: 1.8}
  - {clip: stand_three_steps_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [1.15, -1.15], space: 1.8}
  - {clip: stand_three_steps_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-1.15, 1.15], space: 1.8}
  - {clip: stand_three_steps_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-1.15, -1.15], space: 1.8}
  # Turns in place.
  - {clip: stand_turn_l45, from: {stance: stand}, to: {stance: stand}, turn: 45,  space: 0.5}
  - {clip: stand_turn_r45, from: {stance: stand}, to: {stance: stand}, turn: -45, space: 0.5}
  - {clip: stand_turn_l90, from: {stance: stand}, to: {stance: stand}, turn: 90,  space: 0.5}
  - {clip: stand_turn_r90, from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.5}
  - {clip: stand_turn_180, from: {stance: stand}, to: {stance: stand}, turn: 180, space: 0.6}
  # Recovery after the skid stop.
  - {clip: stand_skid_recover, from: {stance: stand}, to: {stance: stand}, displacement: [0.3, 0.0], space: 0.4}
  # Crouched steps and turns.
  - {clip: crouch_step_f,   from: {stance: crouch}, to: {stance: crouch}, displacement: [0.4, 0.0], space: 0.5}
  - {clip: crouch_turn_l45, from: {stance: crouch}, to: {stance: crouch}, turn: 45,  space: 0.5}
  - {clip: crouch_turn_r45, from: {stance: crouch}, to: {stance: crouch}, turn: -45, space: 0.5}
  - {clip: crouch_turn_l90, from: {stance: crouch}, to: {stance: crouch}, turn: 90,  space: 0.5}
  - {clip: crouch_turn_r90, from: {stance: crouch}, to: {stance: crouch}, turn: -90, space: 0.5}
  - {clip: crouch_turn_180, from: {stance: crouch}, to: {stance: crouch}, turn: 180, space: 0.6}
  # From a run straight into cover: slide and end crouched.
  - {clip: run_slide_to_crouch, from: {transfer: run}, to: {stance: crouch}, displacement: [3.0, 0.0], space: 3.4}

clips:
  stand_idle:             {duration: 4.0, loop: true}
  stand_idle_look_around: {duration: 3.2}
  stand_start_run_f:      {duration: 0.9}
  stand_start_run_fl45:   {duration: 0.95}
  stand_start_run_l90:    {duration: 1.0}
  stand_start_run_bl135:  {duration: 1.15}
  stand_start_run_b180:   {duration: 1.2}
  stand_start_run_br135:  {duration: 1.15}
  stand_start_run_r90:    {duration: 1.0}
  stand_start_run_fr45:   {duration: 0.95}
  stand_start_walk_f:     {duration: 0.8}
  stand_start_walk_l90:   {duration: 0.95}
  stand_start_walk_r90:   {duration: 0.95}
  stand_start_walk_b180:  {duration: 1.1}
  stand_to_crouch:        {duration: 0.6}
  crouch_idle:            {duration: 3.0, loop: true}
  crouch_start_walk_f:    {duration: 0.8}
  crouch_start_walk_l90:  {duration: 0.95}
  crouch_start_walk_r90:  {duration: 0.95}
  crouch_start_walk_b180: {duration: 1.1}
  crouch_to_stand:        {duration: 0.7}
  walk_loop:              {duration: 1.1, loop: true}
  walk_stop_l:            {duration: 0.9}
  walk_stop_r:            {duration: 0.9}
  walk_turn_l90:          {duration: 1.0}
  walk_turn_r90:          {duration: 1.0}
  walk_turn_180:          {duration: 1.2}
  walk_to_run:            {duration: 0.7}
  walk_turn_l20:          {duration: 0.9}
  walk_turn_r20:          {duration: 0.9}
  walk_turn_l45:          {duration: 0.9}
  walk_turn_r45:          {duration: 0.9}
  walk_turn_l60:          {duration: 0.95}
  walk_turn_r60:          {duration: 0.95}
  walk_turn_l70:          {duration: 0.95}
  walk_turn_r70:          {duration: 0.95}
  walk_turn_l110:         {duration: 1.05}
  walk_turn_r110:         {duration: 1.05}
  walk_turn_l135:         {duration: 1.1}
  walk_turn_r135:         {duration: 1.1}
  walk_turn_l160:         {duration: 1.15}
  walk_turn_r160:         {duration: 1.15}
  run_loop:               {duration: 0.7, loop: true}
  run_stop_l:             {duration: 1.1}
  run_stop_r:             {duration: 1.1}
  run_stop_quick_l:       {duration: 1.2}
  run_stop_quick_r:       {duration: 1.2}
  run_turn_l20:           {duration: 0.55}
  run_turn_r20:           {duration: 0.55}
  run_turn_l70:            {duration: 0.7}
  run_turn_r70:            {duration: 0.7}
  run_turn_l110:           {duration: 0.88}
  run_turn_r110:           {duration: 0.88}
  run_turn_l160:           {duration: 1.05}
  run_turn_r160:           {duration: 1.05}
  run_turn_l45:           {duration: 0.6}
  run_turn_r45:           {duration: 0.6}
  run_turn_l90:           {duration: 0.8}
  run_turn_r90:           {duration: 0.8}
  run_turn_l135:          {duration: 0.95}
  run_turn_r135:          {duration: 0.95}
  run_turn_180:           {duration: 1.1}
  run_turn_l45_lf: {duration: 0.6}
  run_turn_r45_rf: {duration: 0.6}
  run_turn_l20_lf: {duration: 0.55}
  run_turn_r20_rf: {duration: 0.55}
  run_turn_l30: {duration: 0.58}
  run_turn_r30: {duration: 0.58}
  run_turn_l70_lf: {duration: 0.7}
  run_turn_r70_rf: {duration: 0.7}
  run_cut_l60_lf: {duration: 0.7}
  run_cut_l60_rf: {duration: 0.7}
  run_cut_r60_lf: {duration: 0.7}
  run_cut_r60_rf: {duration: 0.7}
  run_cut_l70_lf: {duration: 0.7}
  run_cut_l70_rf: {duration: 0.7}
  run_cut_r70_lf: {duration: 0.7}
  run_cut_r70_rf: {duration: 0.7}
  run_cut_l45_lf: {duration: 0.65}
  run_cut_l45_rf: {duration: 0.65}
  run_cut_r45_lf: {duration: 0.65}
  run_cut_r45_rf: {duration: 0.65}
  run_to_walk:            {duration: 0.8}
  run_jump_takeoff:       {duration: 0.4}
  run_stop_skid:          {duration: 0.8}
  crouch_walk_loop:       {duration: 1.3, loop: true}
  crouch_walk_stop_l:     {duration: 0.8}
  crouch_walk_stop_r:     {duration: 0.8}
  crouch_walk_turn_l90:   {duration: 1.0}
  crouch_walk_turn_r90:   {duration: 1.0}
  crouch_walk_turn_180:   {duration: 1.2}
  jump_over_low:          {duration: 0.6}
  jump_land_run:          {duration: 0.4}
  jump_land_stop:         {duration: 0.9}
  stand_step_f:           {duration: 0.7}
  stand_step_b:           {duration: 0.7}
  stand_step_l:           {duration: 0.7}
  stand_step_r:           {duration: 0.7}
  stand_two_steps_f:      {duration: 1.2}
  stand_three_steps_f:    {duration: 1.6}
  stand_step_fl45:        {duration: 0.7}
  stand_step_fr45:        {duration: 0.7}
  stand_step_bl135:      {duration: 0.8}
  stand_step_br135:      {duration: 0.8}
  stand_two_steps_l:     {duration: 1.3}
  stand_two_steps_r:     {duration: 1.3}
  stand_two_steps_b:     {duration: 1.4}
  stand_two_steps_fl45:  {duration: 1.2}
  stand_two_steps_fr45:  {duration: 1.2}
  stand_step_short_f: {duration: 0.5}
  stand_step_short_l: {duration: 0.5}
  stand_step_short_r: {duration: 0.5}
  stand_step_short_b: {duration: 0.5}
  stand_step_short_fl45: {duration: 0.5}
  stand_step_short_fr45: {duration: 0.5}
  stand_step_short_bl135: {duration: 0.5}
  stand_step_short_br135: {duration: 0.5}
  stand_two_steps_bl135: {duration: 1.3}
  stand_two_steps_br135: {duration: 1.3}
  stand_dash_f: {duration: 1.4}
  stand_dash_fl45: {duration: 1.45}
  stand_dash_fr45: {duration: 1.45}
  stand_dash_l: {duration: 1.5}
  stand_dash_r: {duration: 1.5}
  stand_dash_bl135: {duration: 1.7}
  stand_dash_br135: {duration: 1.7}
  stand_dash_b: {duration: 1.75}
  stand_dash_short_l: {duration: 1.35}
  stand_dash_short_r: {duration: 1.35}
  stand_three_steps_l: {duration: 1.6}
  stand_three_steps_r: {duration: 1.6}
  stand_three_steps_b: {duration: 1.7}
  stand_three_steps_fl45: {duration: 1.6}
  stand_three_steps_fr45: {duration: 1.6}
  stand_three_steps_bl135: {duration: 1.7}
  stand_three_steps_br135: {duration: 1.7}
  stand_turn_l45:         {duration: 0.6}
  stand_turn_r45:         {duration: 0.6}
  stand_turn_l90:         {duration: 0.8}
  stand_turn_r90:         {duration: 0.8}
  stand_turn_180:         {duration: 1.1}
  stand_skid_recover:     {duration: 0.7}
  crouch_step_f:          {duration: 0.8}
  crouch_turn_l45:        {duration: 0.7}
  crouch_turn_r45:        {duration: 0.7}
  crouch_turn_l90:        {duration: 0.9}
  crouch_turn_r90:        {duration: 0.9}
  crouch_turn_180:        {duration: 1.2}
  run_slide_to_crouch:    {duration: 1.1}
