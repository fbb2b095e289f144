"""Batch planning (toolkit.planning.batch): the same plans as one at a time, to the last bit."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ
from toolkit.compile.compiler import compile_file
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.batch import PLAN_DIRECT, PLAN_MOVING, PLAN_START, BatchPlanner, CharacterBatch, PathTable

SETS = {name: compile_file(ANIMSETS / f"{name}.yaml").tables for name in ("soldier", "civilian", "sentry")}

legs = st.lists(st.tuples(st.sampled_from([0.3, 0.8, 1.5, 2.2, 3.0, 6.0, 12.0, 25.0]), st.floats(0.8, 1.2),
                          st.sampled_from([0.0, 0.0, 5.0, -5.0, 10.0, 45.0, -45.0, 90.0, -90.0, 135.0, 170.0]),
                          st.sampled_from([frozenset(), frozenset(), frozenset(), frozenset({"crouch"}),
                                           frozenset({"no_run"}), frozenset({"stop"}), frozenset({"jump"})])),
                min_size=1, max_size=6)


def walk(planner, points, flags, stance, facing):
    """Plan a path one segment at a time; every (state, segments, i) asked, and the plans."""
    segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
    state = CharacterState(stance, points[0], facing, facing, False)
    asked, plans = [], []
    for i in range(len(segments)):
        asked.append((state, segments, i))
        plans.append(planner.plan_segment(state, segments, i))
        state = plans[-1].end
    return asked, plans


def walk_all(tables, planner, characters):
    """``walk`` for each drawn character (legs, facing, stance pick), everything asked and planned."""
    stances = [i for i in range(len(tables.state_names)) if tables.states["kind"][i] == 0]
    asked, expected = [], []
    for path, facing, pick in characters:
        points, flags, heading = [(0.0, 0.0)], [frozenset()], 0.0
        for length, stretch, turn, flag in path:
            heading += turn
            points.append((points[-1][0] + length * stretch * math.cos(math.radians(heading)),
                           points[-1][1] + length * stretch * math.sin(math.radians(heading))))
            flags.append(flag)
        a, e = walk(planner, points, flags, stances[pick % len(stances)], facing)
        asked += a
        expected += e
    return asked, expected


@settings(max_examples=60 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=1, max_size=6))
def test_a_batch_plans_what_one_at_a_time_plans(name, characters):
    tables = SETS[name]
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    got = planner.plan_segments(asked)
    for g, e in zip(got, expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost, g.segment) == \
            (e.actions, e.end, e.goal, e.warnings, e.cost, e.segment)


def test_moving_standing_and_routed_characters_are_vectorised_and_read_back_exactly():
    tables = SETS["soldier"]
    planner = Planner(tables)
    crouch = tables.state_index("crouch", "stance")
    # a long run, a short step, a crouched character whose stance has no start into a standing gait
    asked, expected = [], []
    for points, stance in (([(0.0, 0.0), (20.0, 0.0), (20.0, 20.0)], tables.default_state),
                           ([(0.0, 0.0), (0.8, 0.0)], tables.default_state),
                           ([(0.0, 0.0), (9.0, 0.0)], crouch)):
        a, e = walk(planner, points, [frozenset()] * len(points), stance, 0.0)
        asked += a
        expected += e
    paths = [asked[0][1], asked[2][1], asked[3][1]]
    which = {id(p): k for k, p in enumerate(paths)}
    chars = CharacterBatch.from_states([a[0] for a in asked], [which[id(a[1])] for a in asked], [a[2] for a in asked])
    batch = BatchPlanner(planner).plan(chars, PathTable.from_segments(paths))
    assert batch.vectorised.tolist() == [True, True, True, True]
    assert batch.arrays["kind"].tolist() == [PLAN_START, PLAN_MOVING, PLAN_DIRECT, PLAN_START]
    assert int(batch.arrays["route_clip"][3]) >= 0  # crouched: stand up first
    assert [a.kind for a in batch.segment_plan(3).actions][:2] == ["stance", "pretransfer"]
    assert [batch.segment_plan(k) for k in range(4)] == expected
    assert batch.plans() == expected


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=2, max_size=8))
def test_the_two_pass_gait_bound_of_large_batches_plans_the_same(name, characters):
    import toolkit.planning.batch as batch

    tables = SETS[name]
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    single = batch.SINGLE_PASS_PAIRS
    batch.SINGLE_PASS_PAIRS = 0  # as a batch of thousands would: two passes
    try:
        got = planner.plan_segments(asked)
    finally:
        batch.SINGLE_PASS_PAIRS = single
    for g, e in zip(got, expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost) == (e.actions, e.end, e.goal, e.warnings, e.cost)
