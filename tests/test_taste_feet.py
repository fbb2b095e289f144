"""The soldier's short last legs after a turning clip and a passed corner stop on the foot the run leaves down
(issue 17: wrong-foot entries on the wide judge)."""

from __future__ import annotations

import math

from conftest import ANIMSETS, one_at_a_time, vectorised
from toolkit.compile.compiler import compile_file
from toolkit.execution import simulate
from toolkit.planning import Planner
from toolkit.quality.clearance import Hallway
from toolkit.quality.metrics import measure

# den312d.map, random pairs seed 1 row 29 (route and room copied from the judge): a 45-degree running turn,
# 4.2 m, a 20-degree turn, 2.24 m, a 31.5-degree corner passed, then 1.89 m to the goal. No stop of the run
# (2.4 m, 1.68-3.12 m warped) started on the foot the run had down there: ``run_stop_l`` was entered with the
# left foot 0.11 s from its strike.
POINTS = [(27.61463307019043, 24.14840603663339), (27.6, 50.6), (24.6, 53.6), (22.6, 54.6),
          (20.71305558227267, 54.436548790669406)]
ROOM = [math.inf, 0.3003318292376335, 0.504984471899923, 0.13654879066940567, math.inf]


def test_a_short_last_leg_after_a_passed_corner_is_reached_with_a_quick_stop_on_the_foot_that_is_down():
    # the quick stop lands the left foot at the last corner, three steps take the 1.89 m leg
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    plan = Planner(soldier).plan(POINTS, room=ROOM)
    assert [a.clip for a in plan.actions] == ["stand_start_run_f", "run_loop", "run_turn_l45", "run_loop",
                                              "run_loop", "run_stop_quick_l", "stand_three_steps_fl45"]
    assert plan.warnings == []
    sim = simulate(soldier, plan, POINTS)
    flags = [frozenset()] * len(POINTS)
    m = measure(soldier, sim, POINTS, flags, POINTS[0], plan.actions[0].heading_in, Hallway(POINTS, 50.0), 0.0,
                1 / 60, planned=plan.actions)
    assert m["wrong_foot_entries"] == 0  # the judge's measure, in the executed frames
    assert m["final_position_error_m"] <= 0.02


def test_on_open_ground_the_long_stops_stay_the_plan_mostly_and_every_straight_run_lands_its_stop():
    # 5-30 m straight ahead, every 0.25 m: the quick stop (1.8 m, 1.2 s: 0.27 s dearer over the last 2.4 m) is
    # taken where the long ones land only further from speed scale 1 (19 of 101), every stop on its foot
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    ends = []
    for k in range(101):
        plan = Planner(soldier).plan([(0.0, 0.0), (5.0 + 0.25 * k, 0.0)])
        assert plan.warnings == [], k
        ends.append(plan.actions[-1].clip)
    assert sum(c in ("run_stop_l", "run_stop_r") for c in ends) == 82
    assert sum(c.startswith("run_stop_quick_") for c in ends) == 19


def test_both_drivers_plan_the_quick_stop_alike():
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    planner = Planner(soldier)
    segments, start = planner.path_segments(POINTS, room=ROOM)
    asked, expected = one_at_a_time(planner, segments, start)
    for g, e in zip(vectorised(planner, asked), expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost) == (e.actions, e.end, e.goal, e.warnings, e.cost)
    assert [a.clip for sp in expected for a in sp.actions][-2] == "run_stop_quick_l"


# den312d.map.scen row 65 (route and room copied from the judge): a 30-degree running turn into a 2.24 m leg,
# then a 42-degree corner. The flowing 45s' 1 m run-in left 0.26 m of run after the 30's carry: neither foot
# came down in it (``run_turn_r45`` was entered with the left foot 0.037 s from its strike).
TWO_TURNS = [(10.5, 12.5), (12.4, 19.6), (18.6, 19.6), (20.6, 18.6), (24.5, 8.5)]
TWO_TURNS_ROOM = [math.inf, 0.30000000000000143, 0.30000000000000143, 0.47585118455143943, math.inf]


def test_two_running_turns_a_short_leg_apart_take_the_sharp_45_on_the_foot_that_is_down():
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    plan = Planner(soldier).plan(TWO_TURNS, room=TWO_TURNS_ROOM)
    assert [a.clip for a in plan.actions if a.clip != "run_loop"] == [
        "stand_start_run_f", "run_turn_r70_rf", "run_turn_r30", "run_cut_r45_lf", "run_stop_l"]
    assert plan.warnings == []
    sim = simulate(soldier, plan, TWO_TURNS)
    flags = [frozenset()] * len(TWO_TURNS)
    m = measure(soldier, sim, TWO_TURNS, flags, TWO_TURNS[0], plan.actions[0].heading_in,
                Hallway(TWO_TURNS, 50.0), 0.0, 1 / 60, planned=plan.actions)
    assert m["wrong_foot_entries"] == 0
