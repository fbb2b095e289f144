"""The planner: the chapter's cases, contiguity and goal-reaching invariants, `locomo plan`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, BASE, FUZZ, edit
from conftest import cli_run as run
from toolkit.compile.compiler import compile_animset, compile_file
from toolkit.planning import Planner, PlanningError
from toolkit.validate import validate_text

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
PLANNER = Planner(SOLDIER)


def kinds(plan):
    return [(a.kind, a.clip) for a in plan.actions]


def assert_contiguous_and_reaches(plan, goal, tol=1e-6):
    for a, b in zip(plan.actions, plan.actions[1:], strict=False):
        assert math.dist(a.end, b.start) < tol, (a, b)
    assert math.dist(plan.actions[-1].end, goal) < tol
    assert math.dist(plan.final.position, goal) < tol
    assert not plan.final.moving


def phase_at_end_of_transfer(tables, plan, start_clip, transfer_action):
    gait = tables.state_index("transfer:run")
    foot = int(tables.clips["exit_foot"][tables.clip_index(start_clip)])
    phase0 = [tables.states["left_phase"][gait][0], tables.states["right_phase"][gait][0]][foot]
    distance = math.dist(transfer_action.start, transfer_action.end)
    v, c = tables.states["speed"][gait], tables.states["cycle_length"][gait]
    # scale and rate ramp from 1 to the planned ones at the gait's rate_change_per_s, then hold
    from toolkit.planning.fitting import ramp_of, ramp_time

    ramp = ramp_of(float(tables.states["rate_change_per_s"][gait]))
    s, p = transfer_action.speed_scale, transfer_action.playback_rate
    time = ramp_time(distance / v, s, 1.0, ramp)
    assert abs(p - 1.0) / ramp <= time  # the rate's ramp is over before the transfer is
    return (phase0 + (p * time - (p - 1.0) * abs(p - 1.0) / (2.0 * ramp)) / c) % 1.0


def test_a_20_m_run_stops_on_the_planted_foot_exactly_at_the_goal():
    plan = PLANNER.plan([(0.0, 0.0), (20.0, 0.0)])
    assert [k for k, _ in kinds(plan)] == ["pretransfer", "transfer", "posttransfer"]
    start, loop, stop = plan.actions
    assert (start.clip, loop.clip) == ("stand_start_run_f", "run_loop")
    assert stop.clip in ("run_stop_l", "run_stop_r")
    assert_contiguous_and_reaches(plan, (20.0, 0.0))
    lo, hi = SOLDIER.states["speed_scale"][SOLDIER.state_index("transfer:run")]
    assert lo <= loop.speed_scale <= hi
    phase = phase_at_end_of_transfer(SOLDIER, plan, start.clip, loop)
    gait = SOLDIER.state_index("transfer:run")
    wanted = {"left": SOLDIER.states["left_phase"][gait][0], "right": SOLDIER.states["right_phase"][gait][0]}
    assert stop.foot in wanted
    assert abs(((phase - wanted[stop.foot]) + 0.5) % 1.0 - 0.5) < 1e-9
    assert stop.trigger_at == pytest.approx(20.0 - 2.4)
    assert plan.warnings == []


def test_a_0_8_m_move_uses_a_step_not_a_run():
    plan = PLANNER.plan([(0.0, 0.0), (0.8, 0.0)])
    assert [k for k, _ in kinds(plan)] == ["direct"]
    assert plan.actions[0].clip in ("stand_step_f", "stand_two_steps_f")
    assert_contiguous_and_reaches(plan, (0.8, 0.0))


def test_a_90_degree_corner_at_running_speed_uses_the_turning_clip_when_it_fits():
    plan = PLANNER.plan([(0.0, 0.0), (12.0, 0.0), (12.0, 12.0)])
    assert ("posttransfer", "run_turn_l90") in kinds(plan)
    assert not any(c in ("run_stop_l", "run_stop_r") and a.segment == 0
                   for (k, c), a in zip(kinds(plan), plan.actions, strict=True))
    turn = next(a for a in plan.actions if a.clip == "run_turn_l90")
    assert (turn.heading_in, turn.heading_out) == (0.0, 90.0)
    assert turn.trigger_at == pytest.approx(12.0 - 1.3)
    assert_contiguous_and_reaches(plan, (12.0, 12.0))


def test_a_90_degree_corner_too_close_to_the_goal_stops_turns_and_starts_again():
    plan = PLANNER.plan([(0.0, 0.0), (20.0, 0.0), (20.0, 2.0)])
    names = [c for _, c in kinds(plan)]
    assert "run_turn_l90" not in names
    first_stop = next(i for i, a in enumerate(plan.actions) if a.clip in ("run_stop_l", "run_stop_r"))
    assert plan.actions[first_stop].end == (20.0, 0.0)
    after = plan.actions[first_stop + 1]
    # the last 2 m by the short side dash, a direct move (a walk start and stop before the soldier had one)
    assert after.kind == "direct" and after.clip == "stand_dash_short_l"
    assert_contiguous_and_reaches(plan, (20.0, 2.0))


def test_a_crouched_start_with_no_crouch_to_run_clip_stands_up_first():
    plan = PLANNER.plan([(0.0, 0.0), (20.0, 0.0)], start_state=SOLDIER.state_index("stance:crouch"))
    assert kinds(plan)[:2] == [("stance", "crouch_to_stand"), ("pretransfer", "stand_start_run_f")]
    assert_contiguous_and_reaches(plan, (20.0, 0.0))


def test_a_start_behind_the_character_uses_the_backward_start():
    plan = PLANNER.plan([(0.0, 0.0), (-10.0, 0.0)], facing=0.0)
    assert plan.actions[0].clip == "stand_start_run_b180"
    assert_contiguous_and_reaches(plan, (-10.0, 0.0))


def test_four_direction_starts_turn_to_face_first_when_the_direction_is_off():
    civilian = Planner(compile_file(ANIMSETS / "civilian.yaml").tables)
    plan = civilian.plan([(0.0, 0.0), (-7.0, -7.0)], facing=0.0)  # 135 deg to the left, no 135 start
    first, second = plan.actions[0], plan.actions[1]
    assert first.kind == "extra" and first.clip in ("civ_turn_l45", "civ_turn_r45")
    assert second.kind == "pretransfer"
    assert_contiguous_and_reaches(plan, (-7.0, -7.0))


FAILSAFE_ONLY = """\
format: 1
name: failsafe_only
default_stance: stand
stances:
  stand:
    idle: [idle]
    failsafe: {turn: [turn_l90, turn_r90, turn_l45, turn_r45, turn_180], step: [step_f]}
direct:
  - {clip: step_f, from: {stance: stand}, to: {stance: stand}, displacement: [0.5, 0.0], space: 0.6}
  - {clip: turn_l45, from: {stance: stand}, to: {stance: stand}, turn: 45, space: 0.5}
  - {clip: turn_r45, from: {stance: stand}, to: {stance: stand}, turn: -45, space: 0.5}
  - {clip: turn_l90, from: {stance: stand}, to: {stance: stand}, turn: 90, space: 0.5}
  - {clip: turn_r90, from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.5}
  - {clip: turn_180, from: {stance: stand}, to: {stance: stand}, turn: 180, space: 0.6}
clips:
  idle: {duration: 3}
  step_f: {duration: 0.7}
  turn_l45: {duration: 0.6}
  turn_r45: {duration: 0.6}
  turn_l90: {duration: 0.8}
  turn_r90: {duration: 0.8}
  turn_180: {duration: 1.1}
"""


def test_a_set_with_only_a_failsafe_still_reaches_the_goal():
    result = validate_text(FAILSAFE_ONLY, "failsafe_only.yaml")
    assert result.ok, result.findings
    tables = compile_animset(result.animset, FAILSAFE_ONLY.encode(), "failsafe_only.yaml")
    plan = Planner(tables).plan([(0.0, 0.0), (0.0, 4.0), (3.0, 4.0)], facing=0.0)
    assert {a.kind for a in plan.actions} == {"failsafe"}
    turns = [a for a in plan.actions if a.clip.startswith("turn")]
    assert turns[0].clip == "turn_l90" and turns[0].segment == 0
    steps = [a for a in plan.actions if a.clip == "step_f"]
    assert [a.segment for a in steps] == [0] * 8 + [1] * 6
    assert all(a.speed_scale == pytest.approx(1.0) for a in steps)
    assert_contiguous_and_reaches(plan, (3.0, 4.0))
    assert any("fail-safe" in w for w in plan.warnings)


def test_not_final_stops_are_followed_by_their_then_clip_and_end_on_the_goal():
    # Make the skid stop the only stop of the run.
    text = (ANIMSETS / "soldier.yaml").read_text()
    text = text.replace("      - {clip: run_stop_l,      to: {stance: stand}, space: 2.4, entry_foot: left}\n", "")
    text = text.replace("      - {clip: run_stop_r,      to: {stance: stand}, space: 2.4, entry_foot: right}\n", "")
    text = text.replace("  run_stop_l:             {duration: 1.1}\n  run_stop_r:             {duration: 1.1}\n", "")
    for foot in ("l", "r"):  # (and the quick stops)
        text = text.replace(f"      - {{clip: run_stop_quick_{foot}, to: {{stance: stand}}, space: 1.8, entry_foot: "
                            f"{'left' if foot == 'l' else 'right'}}}\n", "")
        text = text.replace(f"  run_stop_quick_{foot}:       {{duration: 1.2}}\n", "")
    assert "run_stop_quick" not in text
    result = validate_text(text, "soldier.yaml")
    assert result.ok, [f for f in result.findings if f.severity.value == "error"]
    tables = compile_animset(result.animset, text.encode(), "soldier.yaml")
    plan = Planner(tables).plan([(0.0, 0.0), (20.0, 0.0)])
    names = [c for _, c in kinds(plan)]
    assert names[-2:] == ["run_stop_skid", "stand_skid_recover"]
    assert plan.actions[-2].end == pytest.approx((19.7, 0.0))
    assert_contiguous_and_reaches(plan, (20.0, 0.0))


def test_jump_points_take_off_traverse_and_land():
    flags = [frozenset(), frozenset({"approach"}), frozenset({"jump"}), frozenset()]
    plan = PLANNER.plan([(0.0, 0.0), (10.5, 0.0), (12.0, 0.0), (20.0, 0.0)], flags)
    names = [c for _, c in kinds(plan)]
    i = names.index("run_jump_takeoff")
    assert names[i + 1:i + 3] == ["jump_over_low", "jump_land_run"]
    assert plan.actions[i].end == (12.0, 0.0)
    assert plan.actions[i + 1].end == pytest.approx((14.4, 0.0))
    assert_contiguous_and_reaches(plan, (20.0, 0.0))


def test_speed_scales_and_rates_stay_inside_the_declared_limits():
    plan = PLANNER.plan([(0.0, 0.0), (13.0, 0.0), (13.0, 9.0), (3.0, 12.0), (3.0, 30.0)])
    for a in plan.actions:
        if a.kind == "transfer":
            gait = next(i for i, n in enumerate(SOLDIER.state_names)
                        if SOLDIER.states["kind"][i] == 1 and a.clip.startswith(n.split("_")[0]))
            lo, hi = SOLDIER.states["speed_scale"][gait]
            plo, phi = SOLDIER.states["playback_rate"][gait]
            assert lo - 1e-9 <= a.speed_scale <= hi + 1e-9
            assert plo - 1e-9 <= a.playback_rate <= phi + 1e-9
    assert_contiguous_and_reaches(plan, (3.0, 30.0))


def test_a_plan_is_the_concatenation_of_segment_plans_from_the_state_reached():
    points = [(0.0, 0.0), (12.0, 0.0), (12.0, 12.0), (0.0, 12.0)]
    whole = PLANNER.plan(points)
    from toolkit.planning import CharacterState, Segment

    segments = [Segment(i, points[i], points[i + 1], frozenset(), frozenset()) for i in range(3)]
    state = CharacterState(SOLDIER.default_state, points[0], 0.0, 0.0, False)
    actions = []
    for i in range(3):
        sp = PLANNER.plan_segment(state, segments, i)
        actions += sp.actions
        state = sp.end
    assert actions == whole.actions


def test_bad_start_states_are_refused():
    with pytest.raises(PlanningError, match="must be a stance"):
        PLANNER.plan([(0.0, 0.0), (5.0, 0.0)], start_state=SOLDIER.state_index("transfer:run"))
    with pytest.raises(PlanningError, match="at least one point"):
        PLANNER.plan([])
    with pytest.raises(PlanningError, match="the end state must be a stance, not run"):
        PLANNER.plan([(0.0, 0.0), (5.0, 0.0)], end_state=SOLDIER.state_index("transfer:run"))
    # one point: at the goal already, nothing to play (test_end_stance)
    assert PLANNER.plan([(0.0, 0.0)]).actions == []


@settings(max_examples=80 * FUZZ, deadline=None)
@given(points=st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30)), min_size=2, max_size=6),
       stance=st.sampled_from(["stand", "crouch"]), facing=st.floats(-180, 180),
       animset=st.sampled_from(["soldier", "civilian", "sentry"]))
def test_random_paths_and_start_states_always_reach_the_goal(points, stance, facing, animset):
    cleaned = [points[0]]
    for p in points[1:]:
        if math.dist(p, cleaned[-1]) > 0.05:
            cleaned.append(p)
    if len(cleaned) < 2:
        return
    tables = SOLDIER if animset == "soldier" else compile_file(ANIMSETS / f"{animset}.yaml").tables
    planner = PLANNER if animset == "soldier" else Planner(tables)
    st_index = tables.state_index(f"stance:{stance}") if stance in tables.state_names else None
    plan = planner.plan(cleaned, start_state=st_index, facing=facing)
    assert_contiguous_and_reaches(plan, cleaned[-1], tol=1e-5)
    assert len(plan.actions) <= 40 * len(cleaned)


def test_the_planner_reads_tables_only(tmp_path):
    """A fresh interpreter that loads compiled tables and plans with both drivers has imported no
    YAML, no validator, no animation-set model, no navigation: planning reads tables only."""
    import subprocess
    import sys

    from conftest import ROOT

    compiled = tmp_path / "soldier.tables.json"
    compiled.write_bytes(SOLDIER.to_json_bytes())
    script = (
        "import sys\n"
        "from toolkit.compile import load_tables\n"
        "from toolkit.planning import CharacterState, Planner, Segment\n"
        f"t = load_tables({str(compiled)!r})\n"
        "p = Planner(t)\n"
        "segs = [Segment(0, (0.0, 0.0), (9.0, 0.0), frozenset(), frozenset())]\n"
        "state = CharacterState(t.default_state, (0.0, 0.0), 0.0, 0.0, False)\n"
        "assert p.plan_segments([(state, segs, 0)]) == [p.plan_segment(state, segs, 0)]\n"
        "print(' '.join(sorted(m for m in sys.modules if m.startswith('toolkit') or m in ('yaml', 'ruamel'))))\n")
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, check=True)
    loaded = set(out.stdout.split())
    assert "toolkit.planning.batch" in loaded and "toolkit.compile.tables" in loaded
    allowed = {"toolkit", "toolkit.kinds", "toolkit.errors", "toolkit.compile", "toolkit.io",  # io: the one reader
               "toolkit.plausible"}  # V001's ranges, which the tables check applies on load
    extra = {m for m in loaded if m not in allowed and not m.startswith(("toolkit.planning", "toolkit.compile."))}
    assert extra == set()
    assert not {m for m in loaded if m.startswith(("toolkit.compile.compiler", "toolkit.validate", "toolkit.animset"))}


# -- CLI --------------------------------------------------------------------------------------------



def test_locomo_plan_with_no_arguments_plans_the_bundled_example():
    result = run("plan")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0].startswith("soldier on courtyard.obj: 5 path points")
    # (navmesh corners get no room, ``toolkit.routing``: the courtyard's first corner is a wall vertex of
    # the eroded mesh, where room 0 made the soldier stop and lose its jump)
    assert "run_jump_takeoff" in result.stdout and "run_turn_l45" in result.stdout
    assert lines[-1].split()[3] in ("run_stop_l", "run_stop_r")


def test_locomo_plan_json_shape(tmp_path):
    result = run("plan", "-f", "json", "--plot", str(tmp_path / "p.svg"))
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["animset"] == "soldier"
    assert set(doc["path"]) >= {"points", "flags", "corridor", "length"}
    keys = {"kind", "clip", "start", "end", "heading_in", "heading_out", "trigger_at", "speed_scale",
            "playback_rate", "duration", "segment", "foot", "note", "end_kind", "turn_warp_deg",
            "start_correction_deg", "step_stretch"}
    assert all(keys == set(a) for a in doc["actions"])
    ends = [a for a in doc["actions"] if a["end_kind"] is not None]
    assert {a["end_kind"] for a in ends} <= {"stop", "pass", "turn", "traverse"}
    assert doc["actions"][-1]["end_kind"] == "stop" and doc["actions"][-1]["kind"] == "posttransfer"
    # a turn's shape, read on open ground
    corner = tmp_path / "corner.json"
    corner.write_text(json.dumps({"points": [[0, 0], [12, 0], [12, 12]]}))
    turned = json.loads(run("plan", "-f", "json", "--path", str(corner)).stdout)
    turns = [a for a in turned["actions"] if a["end_kind"] == "turn"]
    assert turns and all(a["kind"] == "posttransfer" and keys == set(a) for a in turns)
    starts = [a for a in doc["actions"] if a["kind"] == "pretransfer"]
    assert starts and all(abs(a["start_correction_deg"]) <= 90.0 for a in starts)
    assert doc["actions"][-1]["end"] == [28.0, 18.0]
    assert (tmp_path / "p.svg").read_bytes().startswith(b"<?xml")


def test_locomo_plan_on_a_polyline_with_a_yaml_set(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps([[0, 0], [8, 0], [8, 6]]))
    (tmp_path / "base.yaml").write_text(BASE)
    result = run("plan", str(tmp_path / "base.yaml"), "--path", str(path), "-f", "json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["animset"] == "base" and doc["actions"][-1]["end"] == [8.0, 6.0]


def test_locomo_plan_with_compiled_tables(tmp_path):
    assert run("compile", str(ANIMSETS / "sentry.yaml"), "-o", str(tmp_path / "t.npz")).exit_code == 0
    result = run("plan", str(tmp_path / "t.npz"))
    assert result.exit_code == 0 and result.stdout.startswith("sentry on courtyard.obj")


@pytest.mark.parametrize("args, code, message", [
    (["--start-state", "prone"], 2, "unknown stance 'prone'; this set has: stand, crouch"),
    (["--level", "nope.obj", "--from", "1,0,1", "--to", "2,0,2"], 2, "nope.obj: no such level file"),
    (["--from", "100,0,100", "--to", "2,0,2", "--level", "COURTYARD"], 1, "off the walkable area"),
])
def test_locomo_plan_bad_inputs(args, code, message):
    from toolkit.resources import bundled_level

    args = [str(bundled_level()) if a == "COURTYARD" else a for a in args]
    result = run("plan", *args)
    assert result.exit_code == code
    assert message in result.output


def test_locomo_plan_refuses_an_invalid_set(tmp_path):
    (tmp_path / "bad.yaml").write_text(edit(BASE, ("    idle: [idle]", "    idle: [idel]")))
    result = run("plan", str(tmp_path / "bad.yaml"))
    assert result.exit_code == 1
    assert "bad.yaml:6:12: error R001" in result.output and "does not compile" in result.output


def test_locomo_plan_refuses_damaged_tables(tmp_path):
    (tmp_path / "t.json").write_text('{"format": "locomo-tables", "format_version": 7}')
    result = run("plan", str(tmp_path / "t.json"))
    assert result.exit_code == 2 and "format version 7" in result.output




CROUCH_LEVEL = """\
v 0 0 0
v 0 0 4
v 10 0 4
v 10 0 0
v 14 0 4
v 14 0 0
v 30 0 4
v 30 0 0
usemtl floor
f 1 2 3 4
usemtl crouch
f 4 3 5 6
usemtl floor
f 6 5 7 8
"""


def test_a_crouch_area_is_crossed_crouched_and_left_standing(tmp_path):
    from toolkit.navigation import ProcessOptions, load_obj, path_on_level

    (tmp_path / "crouch.obj").write_text(CROUCH_LEVEL)
    level = load_obj(tmp_path / "crouch.obj")
    path = path_on_level(level, [1, 0, 2], [28, 0, 2], ProcessOptions.from_tables(SOLDIER)).path
    assert path.points == [(1.0, 2.0), (10.0, 2.0), (14.0, 2.0), (28.0, 2.0)]
    assert path.flags[1] == frozenset({"crouch"}) and path.flags[2] == frozenset()
    plan = PLANNER.plan(path.points, path.flags)
    by_segment = {s: [a.clip for a in plan.actions if a.segment == s] for s in range(3)}
    assert "stand_to_crouch" in by_segment[1] and "crouch_walk_loop" in by_segment[1]
    assert by_segment[2][:2] == ["crouch_to_stand", "stand_start_run_f"]
    assert_contiguous_and_reaches(plan, (28.0, 2.0))


# -- the one-segment search's plain-Python fast path agrees with its vectorised definitions ---------
CIVILIAN = compile_file(ANIMSETS / "civilian.yaml").tables
SENTRY = compile_file(ANIMSETS / "sentry.yaml").tables


@settings(max_examples=300 * FUZZ, deadline=None)
@given(st.sampled_from([SOLDIER, CIVILIAN, SENTRY]), st.data(),
       st.one_of(st.floats(0.0, 60.0), st.sampled_from([0.0, 1e-10, 1e-9, 2e-9, 0.5, 1.0])),
       st.floats(0.0, 0.999999), st.sampled_from([-1, 0, 1]))
def test_fit_one_is_fit_scale_element_for_element(tables, data, distance, phase, foot):
    planner = Planner(tables)
    gait = data.draw(st.sampled_from(planner.gaits))
    s, p, ok = planner.fit_scale(gait, distance, phase, np.array([foot]))
    assert planner.fit_one(gait, distance, phase, foot) == (float(s[0]), float(p[0]), bool(ok[0]))


@settings(max_examples=200 * FUZZ, deadline=None)
@given(st.sampled_from([SOLDIER, CIVILIAN, SENTRY]), st.floats(-720.0, 720.0), st.booleans())
def test_turn_to_is_the_argmin_over_every_turn_sequence(tables, angle, failsafe_only):
    planner = Planner(tables)
    for stance in (i for i in range(len(tables.state_names)) if tables.states["kind"][i] == 0):
        got = planner._turn_to(stance, angle, failsafe_only)
        if failsafe_only:
            pool = [int(c) for c in tables.failsafe_turn.row(stance)]
        else:
            pool = [int(c) for c in planner.clips_from(stance, 5) if planner.dst[c] == stance
                    and abs(float(planner.turn[c])) > 1e-6 and np.hypot(*planner.disp[c]) < 1e-6]
        if not pool:
            assert got is None
            continue
        seqs = [[]]
        frontier = [[]]
        for _ in range(3):
            frontier = [f + [c] for f in frontier for c in pool if not f or c >= f[-1]]
            seqs += frontier
        totals = np.array([float(sum(planner.turn[c] for c in q)) for q in seqs])
        durations = np.array([float(sum(planner.duration[c] for c in q)) for q in seqs])
        miss = np.abs((angle - totals + 180.0) % 360.0 - 180.0)
        assert got == seqs[int(np.argmin(np.round(miss, 6) * 1e3 + durations))]


@settings(max_examples=150 * FUZZ, deadline=None)
@given(st.sampled_from([SOLDIER, CIVILIAN, SENTRY]), st.lists(st.tuples(st.floats(0.3, 30.0), st.floats(-170, 170)),
                                                              min_size=1, max_size=4),
       st.floats(-180, 180), st.data())
def test_a_start_costed_before_it_is_built_costs_the_same_built(tables, legs, facing, data):
    planner = Planner(tables)
    points = [(0.0, 0.0)]
    heading = 0.0
    for length, turn in legs:
        heading += turn
        points.append((points[-1][0] + length * math.cos(math.radians(heading)),
                       points[-1][1] + length * math.sin(math.radians(heading))))
    from toolkit.planning import CharacterState, Segment
    segments = [Segment(i, points[i], points[i + 1], frozenset(), frozenset()) for i in range(len(points) - 1)]
    stance = data.draw(st.sampled_from([i for i in range(len(tables.state_names)) if tables.states["kind"][i] == 0]))
    state = CharacterState(stance, points[0], facing, facing, False)
    for gait in planner.gaits:
        starts = planner._starts.get((stance, gait))
        if not starts:
            continue
        for cand, now in zip(planner._start_options(state, segments, 0, gait, starts),
                             planner._start_options(state, segments, 0, gait, starts, build=True), strict=True):
            assert cand.actions == [] and cand.make is not None
            built = cand.built()
            assert built.cost == cand.cost
            # built at once (the first gait costed from a stance): the same candidate
            assert now.make is None and (now.cost, now.actions, now.end, now.goal, now.warnings) == (
                built.cost, built.actions, built.end, built.goal, built.warnings)


def _fit_all_counts(v, c, s_lo, s_hi, p_lo, p_hi, foot_phase, dist, phase0, feet, ramp):
    """The speed-scale fit over all four counts (fit_arrays before it looked at two), each count's
    column as ``fitting._fit_column`` makes it (the ramped scale and rate)."""
    from toolkit.planning.fitting import _fit_column, landed_late, planted_now

    free = feet < 0
    target = np.where(free, phase0, foot_phase)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cycles = dist / (v * c)
        delta = (target - phase0) % 1.0
        wanted = np.floor(cycles - delta)[:, None] + np.array([-1.0, 0.0, 1.0, 2.0])[None, :] + delta[:, None]
        hold = np.minimum(np.maximum(1.0, p_lo), p_hi)  # from 1 as far as the limits allow, held there
        cost, scale, rate = _fit_column((dist / v)[:, None], c[:, None], wanted, s_lo[:, None], s_hi[:, None],
                                        (p_lo - 1e-9)[:, None], (p_hi + 1e-9)[:, None], ramp[:, None],
                                        np.minimum(np.maximum(1.0, s_lo), s_hi)[:, None], hold[:, None], hold[:, None])
    best = np.argmin(cost, axis=1)
    rows = np.arange(len(dist))
    found = np.isfinite(cost[rows, best])
    s = np.where(found & ~free, scale[rows, best], 1.0)
    p = np.where(found & ~free, rate[rows, best], 1.0)
    # the strike out of reach: the foot lands late if, at the fastest scale and slowest rate, it
    # struck at most PLANTED_SINCE of a cycle before the end clip starts (landed_late)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        late = ~found & ~free & (dist > 1e-9) & (v > 0) & (c > 0) & landed_late(
            dist / v, c, s_hi, p_lo, np.minimum(np.maximum(1.0, s_lo), s_hi), hold, ramp, target - phase0)
    found = found | late
    s, p = np.where(late, s_hi, s), np.where(late, p_lo, p)
    still = dist <= 1e-9
    near = planted_now(target - phase0, c)  # no distance left: planted, or about to strike
    ok = np.where(still, near, found) | free
    degenerate = (v <= 0) | (c <= 0)
    return np.where(still | degenerate, 1.0, s), np.where(still | degenerate, 1.0, p), ok | degenerate


@settings(max_examples=300 * FUZZ, deadline=None)
@given(st.lists(st.tuples(
    st.sampled_from([(4.0, 0.7), (1.5, 1.1), (0.6, 1.3), (3.3, 0.66)]),
    st.sampled_from([(0.8, 1.2, 0.8, 1.2), (1.0, 1.0, 1.0, 1.0), (0.5, 2.0, 0.9, 1.1), (0.9, 1.5, 1.0, 1.3),
                     (1.1, 1.4, 0.8, 1.2), (0.7, 0.9, 1.1, 1.5)]),
    st.floats(0.0, 0.999999), st.floats(0.0, 0.999999), st.sampled_from([-1, 0, 1]),
    st.one_of(st.floats(0.0, 200.0), st.integers(0, 60), st.sampled_from([1e-10, 1e-9, 1e-3])),
    st.booleans(), st.sampled_from([0.2, 0.5, 2.0, 1e6])), min_size=1, max_size=30))
def test_the_fit_looks_at_two_counts_and_finds_what_four_find(rows):
    from toolkit.planning.fitting import fit_arrays

    cols = list(zip(*[(v, c, *lim, fp, p0, foot, (n * v * c + (fp - p0) % 1.0 * v * c) if exact else n, ramp)
                      for (v, c), lim, fp, p0, foot, n, exact, ramp in rows], strict=True))
    v, c, s_lo, s_hi, p_lo, p_hi, fp, p0 = (np.array(x, dtype=np.float64) for x in cols[:8])
    feet, dist = np.array(cols[8], dtype=np.int64), np.array(cols[9], dtype=np.float64)
    ramp = np.array(cols[10], dtype=np.float64)
    for pick in (slice(None), [0]):  # the whole batch (all limits around 1, or not), and one row
        args = (v[pick], c[pick], s_lo[pick], s_hi[pick], p_lo[pick], p_hi[pick], fp[pick], dist[pick], p0[pick],
                feet[pick], ramp[pick])
        got, want = fit_arrays(*args), _fit_all_counts(*args)
        for g, w in zip(got, want, strict=True):
            assert g.tobytes() == w.tobytes()
        a_lo, a_hi, a_plo, a_phi = args[2], args[3], args[4], args[5]
        if ((a_lo <= 1.0) & (a_hi >= 1.0) & (a_plo <= 1.0) & (a_phi >= 1.0)).all():
            # the regular path (what the batch planner asks for when its gaits qualify): the same bytes
            for g, w in zip(fit_arrays(*args, regular=True), want, strict=True):
                assert g.tobytes() == w.tobytes()
