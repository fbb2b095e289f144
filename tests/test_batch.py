"""Batch planning (toolkit.planning.batch): the same plans as one at a time, to the last bit."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ, one_at_a_time
from toolkit.compile.compiler import compile_file
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.batch import PLAN_DIRECT, PLAN_MOVING, PLAN_START, BatchPlanner, CharacterBatch, PathTable

pytestmark = pytest.mark.usefixtures("vectorise_every_batch")
"""The two drivers compared: every batch through the vectorised pass, however small."""

SETS = {name: compile_file(ANIMSETS / f"{name}.yaml").tables for name in ("soldier", "civilian", "sentry")}

legs = st.lists(st.tuples(st.sampled_from([0.3, 0.8, 1.5, 2.2, 3.0, 6.0, 12.0, 25.0]), st.floats(0.8, 1.2),
                          st.sampled_from([0.0, 0.0, 5.0, -5.0, 10.0, 45.0, -45.0, 90.0, -90.0, 135.0, 170.0]),
                          st.sampled_from([frozenset(), frozenset(), frozenset(), frozenset({"crouch"}),
                                           frozenset({"no_run"}), frozenset({"stop"}), frozenset({"jump"})])),
                min_size=1, max_size=6)


def walk(planner, points, flags, stance, facing):
    """Plan a path one segment at a time; every (state, segments, i) asked, and the plans."""
    segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
    return one_at_a_time(planner, segments, CharacterState(stance, points[0], facing, facing, False))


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


def assert_same_plans(got, expected):
    """Plan for plan: the same actions, state reached, goal, warnings, cost and segment."""
    for g, e in zip(got, expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost, g.segment) == \
            (e.actions, e.end, e.goal, e.warnings, e.cost, e.segment)


@settings(max_examples=60 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=1, max_size=6))
def test_a_batch_plans_what_one_at_a_time_plans(name, characters):
    tables = SETS[name]
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    got = planner.plan_segments(asked)
    assert_same_plans(got, expected)


def test_moving_standing_and_routed_characters_are_vectorised_and_read_back_exactly():
    tables = SETS["soldier"]
    planner = Planner(tables)
    # a long run, a short step, a standing character on a segment flagged crouch (its stance has
    # no start into a crouched gait: the flag asks for the stance change)
    asked, expected = [], []
    for points, flags in (([(0.0, 0.0), (20.0, 0.0), (20.0, 20.0)], frozenset()),
                          ([(0.0, 0.0), (0.8, 0.0)], frozenset()),
                          ([(0.0, 0.0), (9.0, 0.0)], frozenset({"crouch"}))):
        a, e = walk(planner, points, [flags] * len(points), tables.default_state, 0.0)
        asked += a
        expected += e
    paths = [asked[0][1], asked[2][1], asked[3][1]]
    which = {id(p): k for k, p in enumerate(paths)}
    chars = CharacterBatch.from_states([a[0] for a in asked], [which[id(a[1])] for a in asked], [a[2] for a in asked])
    batch = BatchPlanner(planner).plan(chars, PathTable.from_segments(paths))
    assert batch.vectorised.tolist() == [True, True, True, True]
    assert batch.arrays["kind"].tolist() == [PLAN_START, PLAN_MOVING, PLAN_DIRECT, PLAN_START]
    import numpy as np

    for name in ("kind", "goal", "clip", "then_clip", "end_state", "start_clip", "route_clip", "turn_seq"):
        assert batch.arrays[name].dtype == np.int64, name  # clips and kinds stay integers
    for name in ("foot_ok", "has_transfer", "end_moving"):
        assert batch.arrays[name].dtype == np.bool_, name
    assert int(batch.arrays["route_clip"][3]) >= 0  # flagged crouch: crouch first
    assert [a.kind for a in batch.segment_plan(3).actions][:2] == ["stance", "pretransfer"]
    assert [batch.segment_plan(k) for k in range(4)] == expected
    assert batch.plans() == expected
    assert_stacks_equal_plans(batch)  # the stance change read back as arrays too


def batched_as_if_large(name, characters, setting, value):
    """Plan the drawn characters one at a time, then as a batch with the planning module's ``setting``
    at ``value`` (what a batch of thousands would meet); both plans."""
    import toolkit.planning.batch
    import toolkit.planning.lookahead

    batch = toolkit.planning.lookahead if setting == "LOOK_AHEAD_ONE_BY_ONE" else toolkit.planning.batch

    tables = SETS[name]
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    kept = getattr(batch, setting)
    setattr(batch, setting, value)
    try:
        return planner.plan_segments(asked), expected
    finally:
        setattr(batch, setting, kept)


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=2, max_size=8))
def test_the_two_pass_gait_bound_of_large_batches_plans_the_same(name, characters):
    assert_same_plans(*batched_as_if_large(name, characters, "SINGLE_PASS_PAIRS", 0))  # two passes


@settings(max_examples=40 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=1, max_size=8))
def test_the_look_ahead_answers_the_same_with_arrays_as_one_by_one(name, characters):
    # every level of the look-ahead with arrays (small batches answer one by one)
    assert_same_plans(*batched_as_if_large(name, characters, "LOOK_AHEAD_ONE_BY_ONE", 0))


@settings(max_examples=50 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(st.integers(0, 5), st.one_of(
    st.floats(-180, 180), st.integers(-4, 4).map(lambda k: 45.0 * k), st.integers(-180, 180).map(float))),
    min_size=1, max_size=50))
def test_the_turn_in_place_finder_picks_what_the_whole_table_picks(name, asked):
    import numpy as np

    batcher = BatchPlanner(Planner(SETS[name]))
    for finder in (batcher.tt_find, batcher.fs_find):
        stance = np.array([s % finder.total.shape[0] for s, _ in asked], dtype=np.int64)
        angle = np.array([a if a > -180.0 else 180.0 for _, a in asked])
        tmiss = np.abs((angle[:, None] - finder.total[stance] + 180.0) % 360.0 - 180.0)
        whole = np.argmin(np.rint(tmiss * 1e6) / 1e6 * 1e3 + finder.dur[stance], axis=1)
        assert finder.find(stance, angle).tolist() == whole.tolist()


edge_angles = st.one_of(st.floats(-1e4, 1e4), st.sampled_from(
    [-720.0, -540.0, -360.0, -180.0, -0.0, 0.0, 180.0, 360.0, 540.0, 720.0, 719.9999999999999, 900.0, 1080.0,
     1079.9999999999998, 899.9999999999999, 539.9999999999999, 360.00000000000006, 1e-300, -1e-300,
     -360.00000000000006, 359.99999999999994, float("inf"), float("nan")]))


@settings(max_examples=200 * FUZZ, deadline=None)
@given(st.lists(edge_angles, min_size=1, max_size=40), st.floats(-400.0, 400.0))
def test_the_cheap_remainders_are_numpys_to_the_last_bit(values, shift):
    import numpy as np

    from toolkit.planning.model import wrap
    from toolkit.planning.numeric import frac, rem360
    from toolkit.planning.numeric import wrap_array as _wrap

    def same_bits(got, want):  # nan where nan, and every other value bit for bit (-0.0 is not 0.0)
        nan = np.isnan(want)
        return (np.isnan(got) == nan).all() and got[~nan].tobytes() == want[~nan].tobytes()

    def big(v):  # and the same values repeated past 640: the arithmetic, not ``%``
        return (v, np.tile(v, 1 + 700 // len(v))) if len(v) else (v,)

    x = np.array(values)
    for a in (x, x + shift, x / 360.0):
        for b in big(a):
            with np.errstate(invalid="ignore"):
                assert same_bits(frac(b), b % 1.0)
                assert same_bits(rem360(b), b % 360.0)
        for inside in big(a[(a >= -360.0) & (a < 1080.0)]):  # what a caller that knows the range may skip checking
            assert same_bits(rem360(inside, checked=False), inside % 360.0)
        for narrow in big(a[(a >= -360.0) & (a < 720.0)]):
            assert same_bits(rem360(narrow, checked=False, narrow=True), narrow % 360.0)
    finite = x[np.isfinite(x)]
    for f in big(finite):
        assert same_bits(_wrap(f), np.array([wrap(float(v)) for v in f]))
    for near in big(finite[(finite >= -540.0) & (finite < 540.0)]):
        assert same_bits(_wrap(near, checked=False), np.array([wrap(float(v)) for v in near]))
    for wider in big(finite[(finite >= -540.0) & (finite < 900.0)]):
        assert same_bits(_wrap(wider, checked=False, wide=True), np.array([wrap(float(v)) for v in wider]))


@settings(max_examples=50 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(st.integers(0, 5), st.one_of(
    st.floats(-180, 180), st.integers(-8, 8).map(lambda k: 22.5 * k), st.integers(-180, 180).map(float),
    st.sampled_from([25.0, -25.0, 20.0, 70.0, 115.0, 155.0, -155.0, 179.99999999999997]))), min_size=1, max_size=50))
def test_the_turning_slots_looked_at_are_all_that_can_match(name, asked):
    import numpy as np

    from toolkit.planning.costs import TURN_CORRECTION_DEG
    from toolkit.planning.numeric import wrap_array as _wrap

    batcher = BatchPlanner(Planner(SETS[name]))
    gait = np.array([g % batcher.turn_angle.shape[0] for g, _ in asked], dtype=np.int64)
    alpha = _wrap(np.array([a for _, a in asked]))
    with np.errstate(invalid="ignore"):
        whole = np.abs(((batcher.turn_angle[gait] - alpha[:, None]) + 180.0) % 360.0 - 180.0) <= TURN_CORRECTION_DEG
    slots = batcher.turn_slots[gait, np.minimum(np.floor(alpha + 180.0), 359.0).astype(np.int64)]
    found = [set(slots[k][whole[k, np.minimum(slots[k], whole.shape[1] - 1)] & (slots[k] < whole.shape[1])].tolist())
             for k in range(len(asked))]
    assert found == [set(np.flatnonzero(row).tolist()) for row in whole]


@settings(max_examples=50 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(st.integers(0, 5), st.one_of(
    st.floats(-180, 180), st.integers(-12, 12).map(lambda k: 15.0 * k),
    st.sampled_from([30.0, -30.0, 179.99999999999997]))), min_size=1, max_size=50))
def test_the_steps_looked_at_are_all_that_can_be_within_reach(name, asked):
    import numpy as np

    from toolkit.planning.costs import DIRECT_ANGLE_DEG
    from toolkit.planning.numeric import wrap_array as _wrap

    batcher = BatchPlanner(Planner(SETS[name]))
    stance = np.array([s % batcher.step_clip.shape[0] for s, _ in asked], dtype=np.int64)
    need = _wrap(np.array([a for _, a in asked]))
    miss = np.abs(((batcher.step_angle[stance] - need[:, None]) + 180.0) % 360.0 - 180.0)
    usable = (batcher.step_clip[stance] >= 0) & (batcher.step_len[stance] > 1e-6)
    near = usable & (miss <= DIRECT_ANGLE_DEG)
    whole = [set(batcher.step_clip[s][row].tolist()) for s, row in zip(stance, near, strict=True)]
    at = stance * 360 + np.minimum(np.floor(need + 180.0), 359.0).astype(np.int64)
    slot_miss = np.abs(((batcher.step_slot_angle[at] - need[:, None]) + 180.0) % 360.0 - 180.0)
    found = [set(clips[(clips >= 0) & (m <= DIRECT_ANGLE_DEG)].tolist())
             for clips, m in zip(batcher.step_slot[at], slot_miss, strict=True)]
    assert found == whole


@settings(max_examples=20 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                                min_size=1, max_size=4),
       st.sampled_from([360.0, -360.0, 720.0, 1000.0, -900.5]))
def test_facings_outside_a_turn_plan_the_same_through_the_checked_wraps(name, characters, turns):
    """Facings beyond [-180, 180] (a caller's own) take the range-checked remainders; the plans stay
    the planner's."""
    tables = SETS[name]
    planner = Planner(tables)
    asked, _ = walk_all(tables, planner, characters)
    asked = [(s._replace(facing=s.facing + turns, heading=s.heading + turns), segs, i) for s, segs, i in asked]
    expected = [planner.plan_segment(*a) for a in asked]
    got = planner.plan_segments(asked)
    assert_same_plans(got, expected)


# -- generated sets: the one core holds on sets nobody wrote ----------------------------------------

_GENERATED: dict[int, object] = {}


def generated(seed):  # type: ignore[no-untyped-def]
    """The tables of ``bench/gen_animset.random_set(seed)`` (compiled once per seed)."""
    if seed not in _GENERATED:
        import sys
        import tempfile
        from pathlib import Path

        from conftest import ROOT

        sys.path.insert(0, str(ROOT / "bench"))
        from gen_animset import random_set

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"random_{seed}.yaml"
            path.write_text(random_set(seed))
            _GENERATED[seed] = compile_file(path).tables
    return _GENERATED[seed]


def test_generated_sets_have_limits_without_1_every_end_kind_and_several_stances():
    """What the property test below draws from really varies: over its seeds some gaits' limits
    leave out 1, some sets have two stances, take-offs, not-final stops."""
    import numpy as np

    from toolkit.planning.ends import ENTRIES

    seen_kinds, without_one, two_stances = set(), 0, 0
    for seed in range(40):
        tables = generated(seed)
        planner = Planner(tables)
        lo, hi = tables.states["speed_scale"][:, 0], tables.states["speed_scale"][:, 1]
        without_one += int(((lo > 1.0) | (hi < 1.0))[planner.gaits].sum())
        two_stances += int((tables.states["kind"] == 0).sum() == 2)
        seen_kinds |= {int(k) for k in np.unique(planner.core.end_table.kind) if k >= 0}
    assert seen_kinds == {e.code for e in ENTRIES}
    assert without_one >= 10 and two_stances >= 10


@settings(max_examples=40 * FUZZ, deadline=None)
@given(st.integers(0, 39), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)), min_size=1,
                                    max_size=6))
def test_a_batch_plans_what_one_at_a_time_plans_on_generated_sets(seed, characters):
    tables = generated(seed)
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    assert_same_plans(planner.plan_segments(asked), expected)


@settings(max_examples=15 * FUZZ, deadline=None)
@given(st.integers(0, 39), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)), min_size=2,
                                    max_size=8), st.sampled_from(["SINGLE_PASS_PAIRS", "LOOK_AHEAD_ONE_BY_ONE"]))
def test_large_batch_paths_plan_the_same_on_generated_sets(seed, characters, setting):
    """The two-pass gait bound and the array look-ahead (what batches of thousands take) on generated sets."""
    import toolkit.planning.batch
    import toolkit.planning.lookahead

    module = toolkit.planning.lookahead if setting == "LOOK_AHEAD_ONE_BY_ONE" else toolkit.planning.batch
    tables = generated(seed)
    planner = Planner(tables)
    asked, expected = walk_all(tables, planner, characters)
    kept = getattr(module, setting)
    setattr(module, setting, 0)
    try:
        assert_same_plans(planner.plan_segments(asked), expected)
    finally:
        setattr(module, setting, kept)


def assert_stacks_equal_plans(batch):  # type: ignore[no-untyped-def]
    """``BatchPlan.stacks()`` holds what ``plans()`` holds, value for value (all but the notes)."""
    from toolkit.planning.ends import KIND_OF_CODE

    stacks, plans = batch.stacks(), batch.plans()
    assert stacks.count.tolist() == [len(p.actions) for p in plans]
    for k, plan in enumerate(plans):
        assert stacks.end(k) == plan.end and KIND_OF_CODE[int(stacks.goal[k])] == plan.goal
        assert float(stacks.cost[k]) == plan.cost
        for j, action in enumerate(plan.actions):
            assert stacks.action(int(stacks.first[k]) + j) == action._replace(note=""), (k, j)


@settings(max_examples=30 * FUZZ, deadline=None)
@given(st.one_of(st.sampled_from(sorted(SETS)), st.integers(0, 39)),
       st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)), min_size=1, max_size=6))
def test_the_batch_read_back_as_arrays_holds_the_plans(name, characters):
    tables = SETS[name] if isinstance(name, str) else generated(name)
    planner = Planner(tables)
    asked, _expected = walk_all(tables, planner, characters)
    paths = []
    which: dict[int, int] = {}
    for _s, segments, _i in asked:
        if id(segments) not in which:
            which[id(segments)] = len(paths)
            paths.append(segments)
    chars = CharacterBatch.from_states([a[0] for a in asked], [which[id(a[1])] for a in asked], [a[2] for a in asked])
    assert_stacks_equal_plans(BatchPlanner(planner).plan(chars, PathTable.from_segments(paths)))


@settings(max_examples=60 * FUZZ, deadline=None)
@given(st.integers(0, 39), st.sampled_from(["soldier", "civilian", "sentry", None]),
       st.floats(-180.0, 180.0) | st.sampled_from([-180.0, 180.0, 0.0, -0.0, 15.0, -15.0, 165.0, -165.0]),
       st.sampled_from([None, 0.0, 5.0, 15.0, 44.999999, 179.9999999, 180.0]))
def test_the_turning_clips_found_by_bisection_are_those_a_scan_of_all_finds(seed, name, alpha, warp):
    """``Planner._turns_near`` (a bisection of each gait's turns, then the exact test) keeps every
    turning clip the exact warp test over all of them keeps, in their order, at any corner angle
    and warp limit (the few-clips shortcut off, so the bisection always runs)."""
    import toolkit.planning.planner as planner_module

    planner = Planner(generated(seed) if name is None else SETS[name])
    if warp is not None:
        planner._turn_warp = warp
    kept = planner_module._FEW_TURNS
    planner_module._FEW_TURNS = 0
    try:
        for gait in planner.gaits:
            def exact(posts):  # type: ignore[no-untyped-def]
                return [p for p in posts if abs((p.turn - alpha + 180.0) % 360.0 - 180.0) <= planner._turn_warp]
            assert exact(planner._turns_near(gait, alpha)) == exact(planner._turn_posts[gait])
    finally:
        planner_module._FEW_TURNS = kept
