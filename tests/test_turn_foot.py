"""A turning clip that leaves a short next segment ranks with that segment's own end foot (issue 17)."""

from __future__ import annotations

import math

from conftest import ANIMSETS, one_at_a_time, vectorised
from toolkit.compile.compiler import compile_file
from toolkit.planning import Planner
from toolkit.planning.costs import TURN_FOOT_COST

# arena.map, random pair seed 3 row 47 (route and room copied): a 45-degree corner, then 2.2 m to the goal
POINTS = [(14.83710120021173, 35.88494254927952), (14.4, 35.6), (14.4, 14.4), (15.736547776230584, 12.728067772596871)]
ROOM = [math.inf, 0.3, 0.3, math.inf]


def test_the_turning_clip_whose_exit_foot_the_stop_after_it_starts_on_is_taken():
    # sentry_turn_run_l45 leaves the run with the left foot 0.2 s from its strike and the right one
    # 0.1 s past it: the quick stop straight after it started on the left foot in the air. The cut on
    # the right foot leaves it down for sentry_stop_quick_r.
    sentry = compile_file(ANIMSETS / "sentry.yaml").tables
    planner = Planner(sentry)
    plan = planner.plan(POINTS, room=ROOM)
    assert [a.clip for a in plan.actions][-2:] == ["sentry_cut_l45_rf", "sentry_stop_quick_r"]
    assert plan.warnings == []
    segments = planner.path_segments(POINTS, room=ROOM)[0]
    run = sentry.state_index("run")
    rest = segments[2].length - 0.5  # under two strides of the run
    clip = sentry.clip_index
    assert planner.turn_foot(run, segments, 1, rest, clip("sentry_turn_run_l45")) == TURN_FOOT_COST
    assert planner.turn_foot(run, segments, 1, rest, clip("sentry_cut_l45_rf")) == 0.0
    assert planner.turn_foot(run, segments, 1, 40.0, clip("sentry_turn_run_l45")) == 0.0  # room to re-time the feet


def test_both_drivers_plan_the_turn_and_its_stop_alike():
    sentry = compile_file(ANIMSETS / "sentry.yaml").tables
    planner = Planner(sentry)
    segments, start = planner.path_segments(POINTS, room=ROOM)
    asked, expected = one_at_a_time(planner, segments, start)
    got = vectorised(planner, asked)
    for g, e in zip(got, expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost) == (e.actions, e.end, e.goal, e.warnings, e.cost)
    assert [a.clip for a in expected[-1].actions][-1] == "sentry_stop_quick_r"



def test_the_stop_is_certain_where_the_leg_after_the_next_one_is_too_short_for_any_stop():
    # The same corner, its next segment no longer the last: a 31-degree corner after it, then a last leg.
    # 0.3 m is under every stop of the run, and no turning clip of the sentry's run turns into a gait whose
    # stops are shorter: the next segment ends in a stop for certain, and its foot counts as before. A last
    # leg of 5 m may be run into: the next segment need not stop, and the clip ranks on its own.
    sentry = compile_file(ANIMSETS / "sentry.yaml").tables
    planner = Planner(sentry)
    run, clip = sentry.state_index("run"), sentry.clip_index
    end = POINTS[-1]
    for last, wrong in ((0.3, TURN_FOOT_COST), (5.0, 0.0)):
        far = (end[0] + last * math.cos(math.radians(-20.0)), end[1] + last * math.sin(math.radians(-20.0)))
        points = POINTS + [far]
        segments = Planner(sentry).path_segments(points, room=ROOM + [math.inf])[0]
        rest = segments[2].length - 0.5
        assert planner.turn_foot(run, segments, 1, rest, clip("sentry_turn_run_l45")) == wrong
        assert planner.turn_foot(run, segments, 1, rest, clip("sentry_cut_l45_rf")) == 0.0
        start = Planner(sentry).path_segments(points, room=ROOM + [math.inf])[1]
        asked, expected = one_at_a_time(planner, segments, start)  # both drivers alike
        got = vectorised(planner, asked)
        assert [(g.actions, g.end, g.cost) for g in got] == [(e.actions, e.end, e.cost) for e in expected]
