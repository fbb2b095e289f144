"""Issue 17: plans a designer would accept (start heading, stance kept, corners steered, ...)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ
from conftest import cli_run as run


def _line(tmp_path: Path, length: float) -> Path:
    p = tmp_path / "line.json"
    p.write_text(json.dumps({"points": [[0, 0], [length, 0]]}))
    return p


@pytest.mark.parametrize(("heading", "clip"), [(90.0, "stand_start_run_r90"), (0.0, "stand_start_run_f")])
def test_start_heading_picks_the_start_that_turns_from_it(tmp_path: Path, heading: float, clip: str) -> None:
    r = run("plan", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading",
            str(heading), "-f", "json")
    assert r.exit_code == 0, r.output
    actions = json.loads(r.output)["actions"]
    assert actions[0]["clip"] == clip
    assert actions[0]["heading_in"] == pytest.approx(heading)


def test_start_heading_is_wrapped_and_simulated_to_the_goal(tmp_path: Path) -> None:
    r = run("simulate", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading",
            "450", "-f", "json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["metrics"]["final_position_error_m"] < 0.02


def test_start_heading_not_a_number_is_a_usage_error(tmp_path: Path) -> None:
    r = run("plan", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading", "nan")
    assert r.exit_code == 2
    assert "--start-heading must be a finite number" in r.output


@pytest.mark.parametrize("length", [2.25, 3.0, 9.0])
def test_soldier_on_open_ground_keeps_its_stance(length: float) -> None:
    from toolkit.compile.compiler import compile_file
    from toolkit.kinds import ActionKind
    from toolkit.planning import plan_path

    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    plan = plan_path(tables, [(0.0, 0.0), (length, 0.0)])
    assert ActionKind.STANCE not in [a.kind for a in plan.actions]
    assert plan.final.state == tables.default_state


def _tables(name: str):  # type: ignore[no-untyped-def]
    from toolkit.compile.compiler import compile_file

    if name == "thin":  # the thin set (examples/poor): walking turns of 90 and 180 degrees only
        return compile_file(ANIMSETS.parent / "examples" / "poor" / "shuffler.yaml").tables
    return compile_file(ANIMSETS / f"{name}.yaml").tables


@pytest.mark.parametrize("angle", [15.0, 25.0, 40.0])
def test_civilian_passes_a_corner_its_turning_clips_do_not_cover_along_an_arc(angle: float) -> None:
    import math

    from toolkit.kinds import ActionKind, EndKind
    from toolkit.planning import plan_path

    a = math.radians(angle)
    plan = plan_path(_tables("thin"), [(0.0, 0.0), (10.0, 0.0), (10.0 + 10.0 * math.cos(a), 10.0 * math.sin(a))])
    first = [x for x in plan.actions if x.segment == 0]
    assert first[-1].kind == ActionKind.TRANSFER and first[-1].end_kind is EndKind.PASS
    assert [x.end_kind for x in plan.actions].count(EndKind.STOP) == 1  # only at the goal


def test_an_arc_that_does_not_fit_the_segments_is_not_taken() -> None:
    from toolkit.planning.costs import arc_fits, arc_radius, turn_rate_limit

    r = arc_radius(4.0, turn_rate_limit(4.0, 0.0))  # a run at the default rate: 4 m
    assert r == pytest.approx(4.0)
    # a 40-degree corner: tangent 4 tan 20 = 1.46 m, within half of 3 m segments, not of 2.5 m ones
    import math

    ux1, uy1 = math.cos(math.radians(40.0)), math.sin(math.radians(40.0))
    assert arc_fits(r, 1.0, 0.0, ux1, uy1, 3.0, 3.0)
    assert not arc_fits(r, 1.0, 0.0, ux1, uy1, 2.5, 10.0)
    assert not arc_fits(r, 1.0, 0.0, 0.0, 1.0, 100.0, 100.0)  # 90 degrees: for turning clips


@pytest.mark.parametrize(("name", "corner"), [("thin", 0.5), ("sentry", 0.2), ("soldier", 0.2)])
def test_a_passed_corner_is_played_within_the_gaits_turn_rate(name: str, corner: float) -> None:
    import math

    from toolkit.execution import simulate
    from toolkit.execution.playback import Rules
    from toolkit.planning import plan_path

    tables = _tables(name)
    points = [(0.0, 0.0), (12.0, 0.0), (12.0 + 12.0 * math.cos(corner), 12.0 * math.sin(corner))]
    plan = plan_path(tables, points)
    sim = simulate(tables, plan, points, [frozenset()] * 3)
    rules = Rules(tables)
    loops = {a.clip for a in plan.actions if a.kind == "transfer"}
    frames = sim.frames
    worst = 0.0
    for f0, f1 in zip(frames, frames[1:], strict=False):
        if f1.clip in loops and f0.clip in loops:
            rate = abs((f1.heading - f0.heading + 180.0) % 360.0 - 180.0) / (f1.t - f0.t)
            worst = max(worst, rate / rules.turn_rate[rules.gait_of_loop[f1.clip]])
    # it turns in the loop, never faster than the limit (now along its arc, at the limit where the
    # speed scale is above 1: the frames' times are rounded to 1e-6 s, 6e-5 of a frame)
    assert 0.1 < worst <= 1.0 + 1e-4
    assert sim.metrics["final_position_error_m"] < 0.02


def test_turn_warp_is_the_sets_setting_default_15() -> None:
    from toolkit.planning.core import PlanTables

    assert PlanTables(_tables("soldier")).turn_warp == 15.0


def test_a_short_move_from_a_turned_facing_turns_in_place_then_steps_in_both_drivers() -> None:
    """1.5 m behind the civilian (facing 180 off the way): no step points that way and no start and stop
    fit, so it turns a quarter in place toward the way and side-steps (no fail-safe, the stance kept);
    the batch driver plans the same, and its arrays read back the same actions."""
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import CharacterState, Planner, Segment
    from toolkit.planning.batch import BatchPlanner, CharacterBatch, PathTable

    tables = compile_file(ANIMSETS / "civilian.yaml").tables
    planner = Planner(tables)
    segments = [Segment(0, (0.0, 0.0), (1.5, 0.0), frozenset(), frozenset())]
    start = CharacterState(tables.default_state, (0.0, 0.0), 180.0, 180.0, False)
    one = planner.plan_segment(start, segments, 0)
    assert [(a.kind, a.clip) for a in one.actions] == [("extra", "civ_turn_l90"), ("direct", "civ_two_steps_l")]
    assert one.end.state == tables.default_state and one.end.facing == -90.0 and one.end.position == (1.5, 0.0)
    assert one.actions[1].step_stretch == pytest.approx(1.5 / 1.1)
    chars = CharacterBatch.from_states([start], [0], [0])
    batch = BatchPlanner(planner).plan(chars, PathTable.from_segments([segments]))
    assert bool(batch.vectorised[0]) and batch.segment_plan(0) == one
    stacks = batch.stacks()
    assert [stacks.action(int(stacks.first[0]) + j) for j in range(int(stacks.count[0]))] == \
        [a._replace(note="") for a in one.actions]


def test_a_start_within_its_correction_rules_out_a_turn_in_place_before_another() -> None:
    """2 m straight ahead: the civilian's forward start covers the way, so it never turns in place to
    take a sideways start instead (it did: turn right 90, start left 90, for a foot that lands)."""
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import Planner

    tables = compile_file(ANIMSETS / "civilian.yaml").tables
    for length in (1.75, 2.0, 2.25, 2.5, 3.0):
        plan = Planner(tables).plan([(0.0, 0.0), (length, 0.0)], facing=0.0)
        assert [a.kind for a in plan.actions][0] == "pretransfer", length
        assert plan.actions[0].clip == "civ_start_walk_f" and not plan.warnings, length


@pytest.mark.parametrize("name", ["soldier"])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_tight_corridors_jog_is_run_through_with_sharp_turns_not_stops(name: str, side: float) -> None:
    # den312d's corridors: a 2 x 1 cell jog (two 63.4-degree corners 2.24 m apart) where the path keeps
    # 0.2 m of room inside each corner: the flowing running turns go 0.26-0.30 m deep, the sharp ones
    # 0.17-0.18 m; both drivers run through (no stop before the goal), the sharp turns' curves within the room
    from toolkit.kinds import ActionKind, EndKind
    from toolkit.planning import Planner
    from toolkit.planning.sweep import turn_cut

    tables = _tables(name)
    points = [(0.0, 0.0), (20.0, 0.0), (21.0, 2.0 * side), (41.0, 2.0 * side)]
    room = [float("inf"), 0.2, 0.2, float("inf")]
    planner = Planner(tables)
    plan = planner.plan(points, room=room)
    ends = [a for a in plan.actions if a.kind == ActionKind.POSTTRANSFER]
    assert [a.end_kind for a in ends] == [EndKind.TURN, EndKind.TURN, EndKind.STOP]
    assert all("_cut_" in a.clip for a in ends[:2])
    for a in ends[:2]:
        half = tables.clips["space"][tables.clip_index(a.clip)] / 2.0
        assert turn_cut(half, half, 63.43) <= 0.2
    segments, state = planner.path_segments(points, room=room)
    for sp in plan.segments[:2]:  # the batch driver plans each segment as the search does
        (batch,) = planner.plan_segments([(state, segments, sp.segment)])
        assert [a.clip for a in batch.actions] == [a.clip for a in sp.actions] and batch.cost == sp.cost
        state = sp.end


def test_a_turning_clips_look_ahead_counts_the_next_segment_after_its_carry() -> None:
    # the clip covers half its space of the next segment itself: ranked by the rest of it (a sharp turn
    # that carries 0.7 m is not favoured over a flowing one that carries 1.15 m by double-counting)
    from toolkit.planning import Planner
    from toolkit.planning.explain import explain_plan
    from toolkit.planning.terms import Term

    tables = _tables("soldier")
    _plan, (first, _second) = explain_plan(Planner(tables), [(0.0, 0.0), (8.0, 0.0), (8.0, 8.0)])
    turns = [o for o in first.options if o.end_kind.value == "turn"]
    assert turns
    for o in turns:
        half = tables.clips["space"][tables.clip_index(o.end_clip)] / 2.0
        (ahead,) = [c for c in o.lookahead if c.term is Term.NEXT_SEGMENT]
        assert ahead.amount == pytest.approx(8.0 - half)
        speed = float(tables.states["speed"][tables.clips["to"][tables.clip_index(o.end_clip)]])
        assert ahead.value == pytest.approx((8.0 - half) / speed)


def test_a_start_that_does_not_fit_a_short_first_leg_is_played_across_its_shallow_corner() -> None:
    # den312d (10.5, 10.5) -> (19.5, 24.5): a path searched clear of the walls leaves a 1 m first leg, then
    # turns 14 degrees; the sentry's starts need 2 m or more. It started with a double step and stopped at
    # the corner; now its start runs straight from where it stands to along the next leg, cutting the corner
    # (0.12 m deep with its 2 m start; 0.04 m with the short 1.2 m start authored in the fifth wave, room 0.2),
    # and the run goes on (the explanation the planner's). Only where the
    # corners' room is known (a route on a level): a path given without it, as the batch driver's and the
    # runtime's are, is planned as before.
    import math

    from toolkit.kinds import ActionKind, EndKind
    from toolkit.planning import Planner
    from toolkit.planning.explain import OptionKind, explain_plan
    from toolkit.planning.model import CharacterState

    tables = _tables("sentry")
    points = [(10.5, 10.5), (10.5, 11.5), (12.5, 19.5), (19.5, 21.5), (19.5, 24.5)]
    room = [math.inf, 0.2, 0.31, 0.2, math.inf]
    planner = Planner(tables)
    plan, why = explain_plan(planner, points, room=room)
    first = plan.segments[0]
    assert first.goal is EndKind.PASS and [a.kind for a in first.actions] == [ActionKind.PRETRANSFER]
    start = first.actions[0]
    space = float(tables.clips["space"][tables.clip_index(start.clip)])
    assert math.dist(start.start, start.end) == pytest.approx(space)
    assert start.heading_out == pytest.approx(plan.segments[1].actions[0].heading_in)
    # the start's line passes inside the corner within its room
    (x0, y0), (x1, y1), (cx, cy) = start.start, start.end, points[1]
    depth = abs((x1 - x0) * (cy - y0) - (y1 - y0) * (cx - x0)) / space
    assert start.clip == "sentry_start_short_f" and 0.03 < depth <= 0.05
    end = first.end
    assert end.moving and end.offset == pytest.approx(math.dist(points[1], start.end))
    assert [sp.goal for sp in plan.segments].count(EndKind.STOP) == 1  # at the goal only
    assert why[0].chosen.kind is OptionKind.ACROSS and why[0].chosen.cost == first.cost
    segments, state = planner.path_segments(points, room=room)
    assert isinstance(state, CharacterState)
    (batch,) = planner.plan_segments([(state, segments, 0)])  # (a small batch: planned by the search)
    assert [a.clip for a in batch.actions] == [start.clip] and batch.cost == first.cost
    assert planner.plan(points).segments[0].goal is EndKind.STOP  # no room given: a step and a stop
    # no room for the cut (a corridor's corner as tight as the disc): a step and a stop, as before
    tight = planner.plan(points, room=[math.inf, 0.03, 0.31, 0.2, math.inf])
    assert tight.segments[0].goal is EndKind.STOP


# -- a turning clip's warp: only what the loop after it cannot steer, and never beyond the limit ----

_DEN312D_S1_7 = [(21.67, 9.78), (28.4, 26.6), (29.4, 27.6), (41.16, 29.76)]
"""den312d random pair s=1/7, the soldier: a 23-degree corner passed along the run's arc 1.41 m before
a 35-degree one turned by ``run_turn_r20``, whose clip starts before the arc has finished turning."""


def _clip_warps(tables, sim):  # type: ignore[no-untyped-def]
    """Per turning clip played: (executed heading change - authored turn, its action)."""
    from toolkit.kinds import ActionKind, EndKind
    from toolkit.planning.model import wrap
    from toolkit.quality.metrics import match_frames

    out = []
    for a, (lo, hi) in zip(sim.actions, match_frames(sim.frames, sim.actions), strict=True):
        if a.kind == ActionKind.POSTTRANSFER and a.end_kind is EndKind.TURN and lo > 0 and hi > lo:
            turn = float(tables.clips["turn"][tables.clip_index(a.clip)])
            out.append((wrap(sim.frames[hi - 1].heading - sim.frames[lo - 1].heading) - turn, a))
    return out


def test_a_turning_clip_that_starts_before_an_arc_has_finished_is_not_warped_beyond_the_limit() -> None:
    """The heading the clip starts off by (the arc's last 5 degrees) is kept through it and steered by
    the run after it, so the clip is played warped by what the plan gave it and never beyond the set's
    ``turn_warp_deg``. Played with the plan's whole warp on the clip (as planned before the run after a
    clip steered part of the corner), the clip ended on the next line from 5 degrees off: 19.6 degrees
    warped, over the limit of 15."""
    from toolkit.execution import simulate
    from toolkit.planning import Planner
    from toolkit.planning.model import Plan, wrap

    tables = _tables("soldier")
    points = _DEN312D_S1_7
    plan = Planner(tables).plan(points)
    # the same plan with no part of the corner left to the run after the clip: its whole warp on the clip
    whole = [a._replace(turn_warp_deg=wrap(wrap(a.heading_out - a.heading_in)
                                           - float(tables.clips["turn"][tables.clip_index(a.clip)])))
             if a.end_kind is not None and a.end_kind.value == "turn" else a for a in plan.actions]
    assert [round(a.turn_warp_deg, 1) for a in whole if a.end_kind is not None and a.end_kind.value == "turn"] \
        == [-14.6]
    for actions in (plan.actions, whole):
        p = Plan(actions, plan.segments, plan.final, plan.warnings)
        sim = simulate(tables, p, points, [frozenset()] * len(points))
        ((executed, a),) = _clip_warps(tables, sim)
        before = sim.frames[sim.frames.index(next(f for f in sim.frames if f.clip == a.clip)) - 1]
        assert abs(wrap(before.heading - a.heading_in)) > 4.0  # the arc not finished when the clip starts
        assert executed == pytest.approx(a.turn_warp_deg, abs=1e-6)  # played warped as planned
        assert abs(executed) <= 15.0
        assert sim.metrics["final_position_error_m"] < 0.02


@settings(max_examples=12 * FUZZ, deadline=None, derandomize=FUZZ == 1)
@given(angle=st.floats(15.0, 170.0), side=st.sampled_from(["L", "R"]), name=st.sampled_from(["soldier", "civilian"]))
def test_a_turning_clip_is_played_warped_as_planned_and_the_loop_steers_the_rest_within_its_rate(
        angle: float, side: str, name: str) -> None:
    """Any corner: each turning clip's executed warp is its action's ``turn_warp_deg`` (within the set's
    limit); the corner's rest (its turn against the clip's, at most ``STEER_AFTER_TURN_DEG``) is
    turned by the transfer after it onto the next line, no frame faster than the gait's turn rate,
    the disc in the hallway and the goal reached."""
    from toolkit.planning.costs import STEER_AFTER_TURN_DEG
    from toolkit.planning.model import wrap
    from toolkit.quality.corpora import corner
    from toolkit.quality.run import run_scenario

    tables = _tables(name)
    res, replay = run_scenario(name, tables, corner(round(angle, 1), side), keep=True)
    assert res.error is None and replay is not None
    for executed, a in _clip_warps(tables, replay.sim):
        assert executed == pytest.approx(a.turn_warp_deg, abs=1e-6) and abs(executed) <= 15.0
        turn = float(tables.clips["turn"][tables.clip_index(a.clip)])
        assert abs(wrap(wrap(a.heading_out - a.heading_in) - turn) - a.turn_warp_deg) <= STEER_AFTER_TURN_DEG + 1e-9
    m = res.metrics
    assert m["heading_rate_over_limit_frames"] == 0 and m["clearance_violation_frames"] == 0
    assert m["final_position_error_m"] < 0.02 and m["final_heading_error_deg"] < 2.0


def test_the_run_after_a_turning_clip_steers_the_corner_it_left_onto_the_next_line() -> None:
    """An 80-degree corner, the soldier: ``run_turn_l70_lf`` played as authored (no warp), then the run
    turns the 10 degrees left, at no more than its turn rate, and is on the next line's heading before
    its stop."""
    from toolkit.execution.playback import Rules
    from toolkit.kinds import ActionKind
    from toolkit.planning.model import wrap
    from toolkit.quality.corpora import corner
    from toolkit.quality.run import run_scenario

    tables = _tables("soldier")
    res, replay = run_scenario("soldier", tables, corner(80.0, "L"), keep=True)
    assert replay is not None
    ((executed, turn),) = _clip_warps(tables, replay.sim)
    assert turn.clip == "run_turn_l70_lf" and turn.turn_warp_deg == 0.0 and executed == pytest.approx(0.0, abs=1e-6)
    frames = replay.sim.frames
    k = max(i for i, f in enumerate(frames) if f.clip == turn.clip)
    assert wrap(turn.heading_out - frames[k].heading) == pytest.approx(10.0, abs=0.1)  # left to steer
    after = [f for f in frames[k + 1:] if f.kind == ActionKind.TRANSFER]
    limit = Rules(tables).turn_rate[int(tables.clips["from"][tables.clip_index(after[0].clip)])]
    steps = [abs(wrap(f1.heading - f0.heading)) / (f1.t - f0.t)
             for f0, f1 in zip([frames[k], *after], after, strict=False)]
    assert max(steps) <= limit * (1.0 + 1e-4) and max(steps) > 0.5 * limit  # steered, at the gait's rate
    assert abs(wrap(turn.heading_out - after[-1].heading)) < 0.5  # back along the next line before the stop
    assert res.metrics["heading_rate_over_limit_frames"] == 0
    # the judge's figures: the clip warped 0, the 10 degrees left for the run after it to steer
    assert res.metrics["turn_warp_deg"] == pytest.approx(0.0, abs=1e-6)
    assert res.metrics["turn_steer_deg"] == pytest.approx(10.0, abs=0.1)
