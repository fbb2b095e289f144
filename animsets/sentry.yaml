# yaml-language-server: $schema=../schemas/animset.schema.json
#
# A sentry robot on a short leash: it stands, runs and stops, with the fewest clips that still
# prove sound (and, since issue 17, the few more a designer adds so plans pass the quality judge).
# Starts in eight directions (and short, hard ones straight, at 45 and at 90 degrees), stops on either foot
# (a full, a medium and a quick, hard stop), 20, 45, 70, 90, 110, 135, 160 and 180 degree running turns, sharp
# 45, 60, 70 and 90 degree ones for tight corridors; for short moves steps, double steps and dashes in eight
# directions.
format: 1
name: sentry
description: Bipedal sentry robot; runs only, no walk, no crouch.
default_stance: stand

settings:
  failsafe_turn_tolerance_deg: 45
  # Stops (2.8 m, quick ones 1.3 m) may be played 30% longer or shorter, so the entry foot lands at speed scale 1
  # (at 20% eight straight moves of 3.75-4.5 m still entered their stop on the wrong foot; at 25% five).
  stop_warp: 0.3
  failsafe_max_turns: 2
  max_accel_mps2: 8

stances:
  stand:
    idle: [sentry_idle]
    pretransfer:
      - {clip: sentry_start_f,    transfer: run, direction: 0,   space: 2.0, exit_foot: right}
      - {clip: sentry_start_l90,  transfer: run, direction: 90,  space: 2.2, exit_foot: left}
      - {clip: sentry_start_r90,  transfer: run, direction: -90, space: 2.2, exit_foot: right}
      - {clip: sentry_start_b180, transfer: run, direction: 180, space: 2.6, exit_foot: right}
      - {clip: sentry_start_fl45,  transfer: run, direction: 45,   space: 2.1, exit_foot: left}
      - {clip: sentry_start_fr45,  transfer: run, direction: -45,  space: 2.1, exit_foot: right}
      - {clip: sentry_start_bl135, transfer: run, direction: 135,  space: 2.4, exit_foot: left}
      - {clip: sentry_start_br135, transfer: run, direction: -135, space: 2.4, exit_foot: right}
      # Short starts (issue 17, den312d's 1-3 m first legs): a hard push-off, the first two strides short and
      # quick, at speed by 1.2-1.4 m (the full starts above ease in over 2.0-2.6 m). From standing to the run's
      # 4 m/s in 1.2 m is 16 / 2.4 = 6.7 m/s^2 (1.3 m: 6.2, 1.4 m: 5.7), within the 8 m/s^2 of max_accel_mps2;
      # 0.7-0.8 s at a mean 1.7 m/s. Captured straight ahead and leaving at 45 and 90 degrees.
      - {clip: sentry_start_short_f,    transfer: run, direction: 0,   space: 1.2, exit_foot: right}
      - {clip: sentry_start_short_fl45, transfer: run, direction: 45,  space: 1.3, exit_foot: left}
      - {clip: sentry_start_short_fr45, transfer: run, direction: -45, space: 1.3, exit_foot: right}
      - {clip: sentry_start_short_l90,  transfer: run, direction: 90,  space: 1.4, exit_foot: left}
      - {clip: sentry_start_short_r90,  transfer: run, direction: -90, space: 1.4, exit_foot: right}
    failsafe:
      turn: [sentry_turn_l90, sentry_turn_r90]
      step: [sentry_step_f]

transfers:
  run:
    stance: stand
    loop: [sentry_run_loop]
    speed: 4.0
    cycle: {length: 0.6, left: [0.0, 0.3], right: [0.5, 0.8]}
    limits: {speed_scale: [0.9, 1.1], playback_rate: [0.9, 1.1], rate_change_per_s: 0.4}
    posttransfer:
      - {clip: sentry_stop_l,     to: {stance: stand}, space: 2.8, entry_foot: left}
      - {clip: sentry_stop_r,     to: {stance: stand}, space: 2.8, entry_foot: right}
      - {clip: sentry_stop_quick_l, to: {stance: stand}, space: 1.3, entry_foot: left}
      - {clip: sentry_stop_quick_r, to: {stance: stand}, space: 1.3, entry_foot: right}
      # A medium stop (issue 17, feet): 2.0 m from the run's 4 m/s (4 m/s^2, half of max_accel_mps2), between the
      # quick and the full stop. Played within stop_warp, a stop on the foot a start or a turning clip leaves the run
      # on covered 0.91-1.69 m after the clip (quick) and 1.96 m on (full), the other foot 1.2 m later: 1.7-1.95 m
      # after a clip had no stop on either foot (den312d, 60 rows and random pairs: quick stops entered on the
      # wrong foot 0.1-0.2 s after a clip). With it every length from 0.91 m has a stop on some foot.
      - {clip: sentry_stop_mid_l, to: {stance: stand}, space: 2.0, entry_foot: left}
      - {clip: sentry_stop_mid_r, to: {stance: stand}, space: 2.0, entry_foot: right}
      - {clip: sentry_turn_run_l20, to: {transfer: run}, turn: 20,  space: 2.2, entry_foot: right}
      - {clip: sentry_turn_run_r20, to: {transfer: run}, turn: -20, space: 2.2, entry_foot: left}
      - {clip: sentry_turn_run_l45, to: {transfer: run}, turn: 45,  space: 2.4, entry_foot: right}
      - {clip: sentry_turn_run_r45, to: {transfer: run}, turn: -45, space: 2.4, entry_foot: left}
      - {clip: sentry_turn_run_l135, to: {transfer: run}, turn: 135,  space: 3.2, entry_foot: right}
      - {clip: sentry_turn_run_r135, to: {transfer: run}, turn: -135, space: 3.2, entry_foot: left}
      - {clip: sentry_turn_run_l70, to: {transfer: run}, turn: 70, space: 2.7, entry_foot: right}
      - {clip: sentry_turn_run_r70, to: {transfer: run}, turn: -70, space: 2.7, entry_foot: left}
      - {clip: sentry_turn_run_l110, to: {transfer: run}, turn: 110, space: 3.1, entry_foot: right}
      - {clip: sentry_turn_run_r110, to: {transfer: run}, turn: -110, space: 3.1, entry_foot: left}
      - {clip: sentry_turn_run_l160, to: {transfer: run}, turn: 160, space: 3.4, entry_foot: right}
      - {clip: sentry_turn_run_r160, to: {transfer: run}, turn: -160, space: 3.4, entry_foot: left}
      - {clip: sentry_turn_run_l90, to: {transfer: run}, turn: 90,  space: 3.0, entry_foot: right}
      - {clip: sentry_turn_run_r90, to: {transfer: run}, turn: -90, space: 3.0, entry_foot: left}
      - {clip: sentry_turn_run_180, to: {transfer: run}, turn: 180, space: 3.5, entry_foot: left}
      # Sharp running turns (issue 17, den312d's 1-3 m corridors): the sentry brakes into the corner to about
      # 2.5-3 m/s, plants and pushes off along the new line, so its path through the corner is tight (1.5-1.8 m
      # of floor where the flowing turns above take 2.4-3.2 m) and it is slower (a mean 2.1-2.8 m/s over the clip
      # against the flowing turns' 3.4). At 2.5-3 m/s the curve's tightest radius (0.8-1.1 m) is within the
      # 8 m/s^2 of max_accel_mps2. Captured planting either foot, as a mocap session records a cut, so the
      # approach need not be re-timed. On open ground the flowing turns stay cheaper where one matches.
      - {clip: sentry_cut_l45_lf, to: {transfer: run}, turn: 45, space: 1.8, entry_foot: left}
      - {clip: sentry_cut_l45_rf, to: {transfer: run}, turn: 45, space: 1.8, entry_foot: right}
      - {clip: sentry_cut_r45_lf, to: {transfer: run}, turn: -45, space: 1.8, entry_foot: left}
      - {clip: sentry_cut_r45_rf, to: {transfer: run}, turn: -45, space: 1.8, entry_foot: right}
      - {clip: sentry_cut_l60_lf, to: {transfer: run}, turn: 60, space: 1.6, entry_foot: left}
      - {clip: sentry_cut_l60_rf, to: {transfer: run}, turn: 60, space: 1.6, entry_foot: right}
      - {clip: sentry_cut_r60_lf, to: {transfer: run}, turn: -60, space: 1.6, entry_foot: left}
      - {clip: sentry_cut_r60_rf, to: {transfer: run}, turn: -60, space: 1.6, entry_foot: right}
      - {clip: sentry_cut_l70_lf, to: {transfer: run}, turn: 70, space: 1.5, entry_foot: left}
      - {clip: sentry_cut_l70_rf, to: {transfer: run}, turn: 70, space: 1.5, entry_foot: right}
      - {clip: sentry_cut_r70_lf, to: {transfer: run}, turn: -70, space: 1.5, entry_foot: left}
      - {clip: sentry_cut_r70_rf, to: {transfer: run}, turn: -70, space: 1.5, entry_foot: right}
      # Sharp 90s (issue 17, fifth wave; den312d's right-angled doorways, where the flowing 90's 3 m curve cuts
      # 0.37 m): braking from 4 to about 2 m/s over the 0.8 m run-in (12 / 1.6 = 7.5 m/s^2), round a curve whose
      # tightest radius is about 0.57 m (2^2 / 0.57 = 7.0 m/s^2 sideways), and back to 4 m/s over the 0.8 m run-out
      # (7.5 m/s^2): all within the 8 m/s^2 of max_accel_mps2. 0.75 s with the plant, a mean 2.1 m/s (the flowing 90:
      # 3.3 m/s). Planting either foot.
      - {clip: sentry_cut_l90_lf, to: {transfer: run}, turn: 90, space: 1.6, entry_foot: left}
      - {clip: sentry_cut_l90_rf, to: {transfer: run}, turn: 90, space: 1.6, entry_foot: right}
      - {clip: sentry_cut_r90_lf, to: {transfer: run}, turn: -90, space: 1.6, entry_foot: left}
      - {clip: sentry_cut_r90_rf, to: {transfer: run}, turn: -90, space: 1.6, entry_foot: right}

direct:
  - {clip: sentry_step_f,   from: {stance: stand}, to: {stance: stand}, displacement: [0.7, 0.0], space: 0.8}
  - {clip: sentry_step_short_f, from: {stance: stand}, to: {stance: stand}, displacement: [0.25, 0.0], space: 0.35}
  - {clip: sentry_two_steps_f,  from: {stance: stand}, to: {stance: stand}, displacement: [1.4, 0.0],  space: 1.5}
  - {clip: sentry_step_l,       from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.6],  space: 0.7}
  - {clip: sentry_step_r,       from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.6], space: 0.7}
  - {clip: sentry_step_fl45,    from: {stance: stand}, to: {stance: stand}, displacement: [0.5, 0.5],  space: 0.8}
  - {clip: sentry_step_fr45,    from: {stance: stand}, to: {stance: stand}, displacement: [0.5, -0.5], space: 0.8}
  - {clip: sentry_dash_f,       from: {stance: stand}, to: {stance: stand}, displacement: [2.6, 0.0],  space: 2.8}
  - {clip: sentry_step_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.55, 0.0], space: 0.65}
  - {clip: sentry_step_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.45, 0.45], space: 0.75}
  - {clip: sentry_step_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.45, -0.45], space: 0.75}
  - {clip: sentry_two_steps_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 1.2], space: 1.3}
  - {clip: sentry_two_steps_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -1.2], space: 1.3}
  - {clip: sentry_two_steps_b, from: {stance: stand}, to: {stance: stand}, displacement: [-1.1, 0.0], space: 1.2}
  - {clip: sentry_two_steps_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [1.0, 1.0], space: 1.5}
  - {clip: sentry_two_steps_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [1.0, -1.0], space: 1.5}
  # short steps in eight directions (0.25 m: a shuffle, never a turn in place first) and back-diagonal double steps
  - {clip: sentry_step_short_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 0.25], space: 0.35}
  - {clip: sentry_step_short_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -0.25], space: 0.35}
  - {clip: sentry_step_short_b, from: {stance: stand}, to: {stance: stand}, displacement: [-0.25, 0.0], space: 0.35}
  - {clip: sentry_step_short_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, 0.18], space: 0.35}
  - {clip: sentry_step_short_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [0.18, -0.18], space: 0.35}
  - {clip: sentry_step_short_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, 0.18], space: 0.35}
  - {clip: sentry_step_short_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.18, -0.18], space: 0.35}
  - {clip: sentry_two_steps_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.85, 0.85], space: 1.35}
  - {clip: sentry_two_steps_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-0.85, -0.85], space: 1.35}
  - {clip: sentry_dash_fl45, from: {stance: stand}, to: {stance: stand}, displacement: [1.85, 1.85], space: 2.8}
  - {clip: sentry_dash_fr45, from: {stance: stand}, to: {stance: stand}, displacement: [1.85, -1.85], space: 2.8}
  - {clip: sentry_dash_l, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, 2.6], space: 2.8}
  - {clip: sentry_dash_r, from: {stance: stand}, to: {stance: stand}, displacement: [0.0, -2.6], space: 2.8}
  - {clip: sentry_dash_bl135, from: {stance: stand}, to: {stance: stand}, displacement: [-1.85, 1.85], space: 2.8}
  - {clip: sentry_dash_br135, from: {stance: stand}, to: {stance: stand}, displacement: [-1.85, -1.85], space: 2.8}
  - {clip: sentry_dash_b, from: {stance: stand}, to: {stance: stand}, displacement: [-2.6, 0.0], space: 2.8}
  - {clip: sentry_turn_l90, from: {stance: stand}, to: {stance: stand}, turn: 90,  space: 0.6}
  - {clip: sentry_turn_r90, from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.6}

clips:
  sentry_idle:         {duration: 2.0, loop: true}
  sentry_start_f:      {duration: 0.9}
  sentry_start_l90:    {duration: 1.0}
  sentry_start_r90:    {duration: 1.0}
  sentry_start_b180:   {duration: 1.2}
  sentry_start_fl45:   {duration: 0.95}
  sentry_start_fr45:   {duration: 0.95}
  sentry_start_bl135:  {duration: 1.1}
  sentry_start_br135:  {duration: 1.1}
  sentry_start_short_f:    {duration: 0.7}
  sentry_start_short_fl45: {duration: 0.75}
  sentry_start_short_fr45: {duration: 0.75}
  sentry_start_short_l90:  {duration: 0.8}
  sentry_start_short_r90:  {duration: 0.8}
  sentry_run_loop:     {duration: 1.2, loop: true}
  sentry_stop_l:       {duration: 1.2}
  sentry_stop_r:       {duration: 1.2}
  sentry_stop_quick_l: {duration: 0.8}
  sentry_stop_quick_r: {duration: 0.8}
  sentry_stop_mid_l:   {duration: 1.0}
  sentry_stop_mid_r:   {duration: 1.0}
  sentry_turn_run_l20: {duration: 0.6}
  sentry_turn_run_r20: {duration: 0.6}
  sentry_turn_run_l45: {duration: 0.7}
  sentry_turn_run_r45: {duration: 0.7}
  sentry_turn_run_l135: {duration: 1.05}
  sentry_turn_run_r135: {duration: 1.05}
  sentry_turn_run_l70: {duration: 0.8}
  sentry_turn_run_r70: {duration: 0.8}
  sentry_turn_run_l110: {duration: 0.95}
  sentry_turn_run_r110: {duration: 0.95}
  sentry_turn_run_l160: {duration: 1.15}
  sentry_turn_run_r160: {duration: 1.15}
  sentry_turn_run_l90: {duration: 0.9}
  sentry_turn_run_r90: {duration: 0.9}
  sentry_turn_run_180: {duration: 1.2}
  sentry_cut_l45_lf: {duration: 0.6}
  sentry_cut_l45_rf: {duration: 0.6}
  sentry_cut_r45_lf: {duration: 0.6}
  sentry_cut_r45_rf: {duration: 0.6}
  sentry_cut_l60_lf: {duration: 0.6}
  sentry_cut_l60_rf: {duration: 0.6}
  sentry_cut_r60_lf: {duration: 0.6}
  sentry_cut_r60_rf: {duration: 0.6}
  sentry_cut_l70_lf: {duration: 0.6}
  sentry_cut_l70_rf: {duration: 0.6}
  sentry_cut_r70_lf: {duration: 0.6}
  sentry_cut_r70_rf: {duration: 0.6}
  sentry_cut_l90_lf: {duration: 0.75}
  sentry_cut_l90_rf: {duration: 0.75}
  sentry_cut_r90_lf: {duration: 0.75}
  sentry_cut_r90_rf: {duration: 0.75}
  sentry_step_f:       {duration: 0.7}
  sentry_step_short_f: {duration: 0.5}
  sentry_two_steps_f:  {duration: 1.1}
  sentry_dash_f:       {duration: 1.3}
  sentry_dash_fl45:    {duration: 1.35}
  sentry_dash_fr45:    {duration: 1.35}
  sentry_dash_l:       {duration: 1.35}
  sentry_dash_r:       {duration: 1.35}
  sentry_dash_bl135:   {duration: 1.4}
  sentry_dash_br135:   {duration: 1.4}
  sentry_dash_b:       {duration: 1.4}
  sentry_step_l:       {duration: 0.7}
  sentry_step_r:       {duration: 0.7}
  sentry_step_fl45:    {duration: 0.7}
  sentry_step_fr45:    {duration: 0.7}
  sentry_step_b:       {duration: 0.8}
  sentry_step_bl135:   {duration: 0.8}
  sentry_step_br135:   {duration: 0.8}
  sentry_two_steps_l:  {duration: 1.2}
  sentry_two_steps_r:  {duration: 1.2}
  sentry_two_steps_b:  {duration: 1.3}
  sentry_two_steps_fl45: {duration: 1.1}
  sentry_two_steps_fr45: {duration: 1.1}
  sentry_step_short_l: {duration: 0.5}
  sentry_step_short_r: {duration: 0.5}
  sentry_step_short_b: {duration: 0.5}
  sentry_step_short_fl45: {duration: 0.5}
  sentry_step_short_fr45: {duration: 0.5}
  sentry_step_short_bl135: {duration: 0.5}
  sentry_step_short_br135: {duration: 0.5}
  sentry_two_steps_bl135: {duration: 1.2}
  sentry_two_steps_br135: {duration: 1.2}
  sentry_turn_l90:     {duration: 0.7}
  sentry_turn_r90:     {duration: 0.7}
