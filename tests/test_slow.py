"""Slowing down instead of stopping (``EndKind.SLOW``): a run that cannot take a corner at speed changes
to the walk before it, turns it with a walking turn and speeds up again after it; the soldier's walking
turns; both drivers the same."""

from __future__ import annotations

import math

import pytest

from conftest import ANIMSETS
from toolkit.compile.compiler import compile_file
from toolkit.execution import simulate
from toolkit.kinds import ActionKind, EndKind
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.explain import explain_plan

pytestmark = pytest.mark.usefixtures("vectorise_every_batch")
"""The two drivers compared: every batch through the vectorised pass, however small."""

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
F = frozenset
# a shallow bend (passed in the run), a 59-degree corner, a 60-degree one back, 20 m legs; each corner
# leaves the disc 0.15 m: the run's sharp 70 fits the first (0.149 m deep at 59 degrees); at the second
# every running turn's curve goes deeper (run_cut_r60: 0.162 m), the walking turn's does not (0.13 m)
POINTS = [(0.0, 0.0), (20.0, 0.0), (40.0, 0.5), (50.0, 17.82), (70.0, 17.82)]
ROOM = [math.inf, 0.15, 0.15, 0.15, math.inf]


def test_a_run_slows_to_a_walk_for_a_corner_it_cannot_take_and_speeds_up_after_it():
    plan = Planner(SOLDIER).plan(POINTS, room=ROOM)
    assert [sp.goal for sp in plan.segments] == [EndKind.PASS, EndKind.TURN, EndKind.SLOW, EndKind.STOP]
    slow = plan.segments[2]
    assert [(a.kind, a.clip, a.end_kind) for a in slow.actions] == [
        (ActionKind.TRANSFER, "run_loop", None), (ActionKind.POSTTRANSFER, "run_to_walk", EndKind.SLOW),
        (ActionKind.TRANSFER, "walk_loop", None), (ActionKind.POSTTRANSFER, "walk_turn_r60", EndKind.TURN),
        (ActionKind.TRANSFER, "walk_loop", None), (ActionKind.POSTTRANSFER, "walk_to_run", None)]
    assert slow.warnings == [] and slow.end.moving and slow.end.state == SOLDIER.state_index("run", "transfer")
    # the clips are laid end to end along the path: the walk to the corner, the turn across it, the walk
    # and the speed-up on the next segment
    acts = slow.actions
    assert all(math.dist(a.end, b.start) < 1e-9 for a, b in zip(acts, acts[1:], strict=False))
    assert math.dist(slow.end.position, acts[-1].end) < 1e-9
    assert slow.end.offset == pytest.approx(math.dist(POINTS[3], slow.end.position))
    # without the room, the run's sharp turn takes it: slowing down is for corners the gait cannot take
    open_ground = Planner(SOLDIER).plan(POINTS)
    assert [sp.goal for sp in open_ground.segments] == [EndKind.PASS, EndKind.TURN, EndKind.TURN, EndKind.STOP]


def test_the_slowed_down_plan_plays_without_a_re_plan_and_arrives():
    plan = Planner(SOLDIER).plan(POINTS, room=ROOM)
    sim = simulate(SOLDIER, plan, POINTS, [F()] * len(POINTS))
    played = [a.clip for a in sim.actions]
    assert "run_to_walk" in played and "walk_turn_r60" in played and "walk_to_run" in played
    assert sim.metrics["replans"] == 0 and sim.metrics["failsafes"] == 0
    assert sim.metrics["final_position_error_m"] < 0.02


def test_the_slow_down_is_explained_as_the_planner_plays_it_and_the_batch_plans_it_the_same():
    planner = Planner(SOLDIER)
    plan, why = explain_plan(planner, POINTS, room=ROOM)
    chosen = why[2].chosen
    assert chosen.end_kind is EndKind.SLOW and chosen.cost == plan.segments[2].cost
    assert chosen.label == "run_to_walk, then slow walk_turn_r60 in walk"
    assert chosen.rank < why[2].runner_up.rank  # type: ignore[union-attr]
    # the batch driver leaves a moving character whose own end is a stop at a corner the path goes on
    # to the one-character search (its paths carry no room: a jog of 1.41 m after a 45-degree corner,
    # which no running turn leaves room to finish, slows the run down on open ground too)
    jog = [(0.0, 0.0), (20.0, 0.0), (21.0, 1.0), (40.0, 1.0)]
    segments = [Segment(i, jog[i], jog[i + 1], F(), F()) for i in range(len(jog) - 1)]
    run = CharacterState(SOLDIER.state_index("run", "transfer"), jog[0], 0.0, 0.0, True, 0.0, 0.0)
    batch = planner.plan_batch([(run, segments, 0)])
    one = planner.plan_segment(run, segments, 0)
    assert not batch.vectorised[0] and batch.plans()[0] == one and one.goal is EndKind.SLOW


def test_a_moving_run_that_can_take_its_corner_is_planned_in_the_vectorised_pass():
    planner = Planner(SOLDIER)
    segments = [Segment(i, POINTS[i], POINTS[i + 1], F(), F()) for i in range(len(POINTS) - 1)]
    run = CharacterState(SOLDIER.state_index("run", "transfer"), POINTS[1], 0.0, 0.0, True, 0.0, 0.0)
    batch = planner.plan_batch([(run, segments, 1)])
    assert batch.vectorised[0] and batch.plans()[0] == planner.plan_segment(run, segments, 1)


@pytest.mark.parametrize("angle, clip", [(20, "walk_turn_l20"), (45, "walk_turn_l45"), (60, "walk_turn_l60"),
                                         (-70, "walk_turn_r70"), (110, "walk_turn_l110"), (-135, "walk_turn_r135"),
                                         (160, "walk_turn_l160")])
def test_the_soldier_walks_through_corners_with_his_walking_turns(angle, clip):
    # a path flagged walk (no run): the walk's turns take every corner, none is a stop
    h = math.radians(angle)
    points = [(0.0, 0.0), (8.0, 0.0), (8.0 + 8.0 * math.cos(h), 8.0 * math.sin(h))]
    plan = Planner(SOLDIER).plan(points, [F({"walk"})] * 3)
    assert [sp.goal for sp in plan.segments] == [EndKind.TURN, EndKind.STOP]
    turn = next(a for a in plan.actions if a.end_kind is EndKind.TURN)
    assert turn.clip == clip and turn.turn_warp_deg == 0.0


def test_a_gait_change_is_played_with_its_speed_ramping_from_the_gait_it_leaves():
    # Profile.RAMP: run_to_walk enters at the run's 3.5 m/s (its mean 1.8 m / 0.8 s = 2.25 m/s, so it
    # leaves at 1.0 m/s), walk_to_run enters at the walk's 1.5 m/s (leaves at 3.1 m/s): the frames' speed
    # falls through the one and rises through the other, no step in it
    plan = Planner(SOLDIER).plan(POINTS, room=ROOM)
    sim = simulate(SOLDIER, plan, POINTS, [F()] * len(POINTS))
    dt = 1.0 / 60.0
    for clip, v_in, v_out in (("run_to_walk", 3.5, 1.0), ("walk_to_run", 1.5, 3.08)):
        k = next(n for n, a in enumerate(sim.actions) if a.clip == clip)
        idx = [n for n, f in enumerate(sim.frames) if f.action == k]
        speeds = [math.dist((sim.frames[n - 1].x, sim.frames[n - 1].y), (sim.frames[n].x, sim.frames[n].y)) / dt
                  for n in idx]
        assert speeds[0] == pytest.approx(v_in, abs=0.15) and speeds[-1] == pytest.approx(v_out, abs=0.15)
        steps = [b - a for a, b in zip(speeds, speeds[1:], strict=False)]
        assert all(s < 1e-6 for s in steps) if v_out < v_in else all(s > -1e-6 for s in steps)
