"""Every kind of segment end (toolkit/planning/ends.py), planned by both drivers, with its typed fields.

``CASES`` holds one path per entry of ``ENTRIES``: a new end kind without a case here fails
``test_every_end_kind_has_a_case``. Each case is planned one at a time and as a batch; the segment
must end in its kind, the clip that ends it must say so (``Action.end_kind``), and the adjustments
it makes must be the fields the entry writes.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ
from toolkit.compile.compiler import compile_file
from toolkit.kinds import ActionKind, EndKind
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.costs import steer_allowance, steer_split
from toolkit.planning.ends import BY_KIND, ENTRIES, After, EndTable, Offer
from toolkit.planning.model import wrap

pytestmark = pytest.mark.usefixtures("vectorise_every_batch")
"""The two drivers compared: every batch through the vectorised pass, however small."""

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
F = frozenset

CASES: dict[EndKind, tuple[list[tuple[float, float]], list[frozenset[str]]]] = {
    EndKind.STOP: ([(0.0, 0.0), (10.0, 0.0)], [F(), F()]),
    EndKind.PASS: ([(0.0, 0.0), (10.0, 0.0), (20.0, 1.5)], [F(), F(), F()]),
    EndKind.TURN: ([(0.0, 0.0), (10.0, 0.0), (12.0, 10.0)], [F(), F(), F()]),
    EndKind.TRAVERSE: ([(0.0, 0.0), (10.0, 0.0), (16.0, 0.0)], [F(), F({"jump"}), F()]),
    EndKind.SLOW: ([(0.0, 0.0), (20.0, 0.0), (21.0, 1.0), (40.0, 1.0)], [F(), F(), F(), F()]),
}
"""A path whose first segment ends in the kind (the turn is 79 degrees, warped from a 90 within the 15-degree limit;
the slow-down is a run into a 45-degree jog of 1.41 m, which no running turn's carry leaves room to finish)."""
MOVING = {EndKind.SLOW: "run"}
"""The kinds offered only to a moving character: the gait it runs the first segment in (else it stands)."""


def both_drivers(points, flags, moving=None):  # type: ignore[no-untyped-def]
    planner = Planner(SOLDIER)
    segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
    start = CharacterState(SOLDIER.default_state, points[0], 0.0, 0.0, False) if moving is None else \
        CharacterState(SOLDIER.state_index(moving, "transfer"), points[0], 0.0, 0.0, True, 0.0, 0.0)
    one = planner.plan_segment(start, segments, 0)
    batch = planner.plan_segments([(start, segments, 0)])[0]
    return segments, one, batch


def test_every_end_kind_has_a_case_and_an_entry():
    assert set(CASES) == {e.kind for e in ENTRIES} == set(EndKind)
    assert [e.code for e in ENTRIES] == list(range(len(ENTRIES)))


@pytest.mark.parametrize("kind", list(CASES), ids=str)
def test_each_end_kind_is_planned_by_both_drivers_and_named_on_its_clip(kind):
    segments, one, batch = both_drivers(*CASES[kind], MOVING.get(kind))
    assert one == batch
    assert one.goal is kind
    ending = [a for a in one.actions if a.end_kind is not None]
    entry = BY_KIND[kind]
    if entry.after is After.SLOWER_GAIT:  # the gait change, then the slower gait's own way through the corner
        assert [a.end_kind for a in ending] == [kind, EndKind.TURN]
        change, turn = ending
        assert change.kind is turn.kind is ActionKind.POSTTRANSFER and change.turn_warp_deg == 0.0
        slower = int(SOLDIER.clips["to"][SOLDIER.clip_names.index(change.clip)])
        assert int(SOLDIER.clips["from"][SOLDIER.clip_names.index(turn.clip)]) == slower
        assert one.end.moving and one.end.state == slower
        return
    assert [a.end_kind for a in ending] == [kind]  # exactly one clip ends the segment
    a = ending[0]
    if entry.after is After.SAME_GAIT:  # no end clip: the transfer passes the corner, in the same gait
        started = next(b for b in one.actions if b.kind is ActionKind.PRETRANSFER)
        gait = int(SOLDIER.clips["to"][SOLDIER.clip_names.index(started.clip)])
        assert a.kind is ActionKind.TRANSFER and one.end.state == gait
    else:
        assert a.kind is ActionKind.POSTTRANSFER
    assert one.end.moving is (entry.after is not After.STANDING)
    if "turn_warp_deg" in entry.writes:
        clip_turn = float(SOLDIER.clips["turn"][SOLDIER.clip_names.index(a.clip)])
        corner = wrap(segments[1].heading - segments[0].heading)
        core = Planner(SOLDIER).core
        half = core.space[SOLDIER.clip_names.index(a.clip)] / 2.0
        allow = steer_allowance(segments[1].length - half, core.steer_per_m[one.end.state])
        own, steered = steer_split(wrap(corner - clip_turn), allow)
        assert a.turn_warp_deg == own  # the clip's own warp; the run after it steers the rest
        assert abs(wrap(corner - clip_turn)) > 1.0 and steered != 0.0  # 73 degrees is no clip's turn
    else:
        assert a.turn_warp_deg == 0.0


def test_a_start_carries_its_correction_and_a_step_its_stretch():
    planner = Planner(SOLDIER)
    plan = planner.plan([(0.0, 0.0), (10.0 * math.cos(math.radians(20)), 10.0 * math.sin(math.radians(20)))],
                        facing=0.0)
    start = next(a for a in plan.actions if a.kind is ActionKind.PRETRANSFER)
    authored = float(SOLDIER.clips["direction"][SOLDIER.clip_names.index(start.clip)])
    assert start.start_correction_deg == wrap(20.0 - authored) and start.start_correction_deg != 0.0
    step = planner.plan([(0.0, 0.0), (0.5, 0.0)]).actions
    assert [a.kind for a in step] == [ActionKind.DIRECT]
    authored_len = math.hypot(*SOLDIER.clips["displacement"][SOLDIER.clip_names.index(step[0].clip)])
    assert step[0].step_stretch == 0.5 / authored_len == step[0].speed_scale
    assert step[0].end_kind is None and step[0].as_dict()["step_stretch"] == round(0.5 / authored_len, 4)


def test_offers_say_when_each_kind_is_looked_at():
    assert [e.offered for e in ENTRIES] == [Offer.ALWAYS, Offer.SHALLOW_CORNER, Offer.MATCHING_TURN, Offer.JUMP_FLAG,
                                            Offer.STOPPED_CORNER]
    planner = Planner(SOLDIER)
    table = EndTable(planner.core)
    run = SOLDIER.state_index("run")
    kinds = [int(k) for k in table.kind[run] if k >= 0]
    assert kinds == sorted(kinds)  # a gait's columns come entry by entry: stops first, ties to them
    assert {KIND for KIND in kinds} == {e.code for e in ENTRIES}  # the soldier's run has every kind


# -- the warped stop (``EndEntry.warp``: the set's ``settings.stop_warp``) ------------------------------

def _soldier_with(setting: str, tmp_path):  # type: ignore[no-untyped-def]
    text = (ANIMSETS / "soldier.yaml").read_text().replace("  stop_warp: 0.3\n", f"  {setting}\n", 1)
    path = tmp_path / "soldier.yaml"
    path.write_text(text)
    return compile_file(path).tables


WARPED_STOP = ([(0.0, 0.0), (4.5, 0.0)], [F(), F()])
"""4.5 m from a stand: the soldier's run start (2.2 m) and run stop (2.4 m) need 4.6 m."""


def test_a_warped_stop_keeps_the_run_where_the_authored_stop_does_not_fit():
    segments, one, batch = both_drivers(*WARPED_STOP)
    assert one == batch
    assert [a.clip for a in one.actions] == ["stand_start_run_f", "run_stop_l"]
    stop = one.actions[-1]
    assert stop.end_kind is EndKind.STOP and one.goal is EndKind.STOP
    assert stop.step_stretch == (2.4 - 0.1) / 2.4  # shrunk by the 0.1 m that is missing
    assert math.dist(stop.start, stop.end) == pytest.approx(2.3)
    assert stop.as_dict()["step_stretch"] == round(2.3 / 2.4, 4) and stop.note == "stop warped -4%"


def test_a_warped_stop_lands_its_foot_at_speed_scale_1_instead_of_a_wrong_foot():
    """6.1 m: a transfer of 1.5 m lands neither foot within the run's limits; the right foot lands
    at 1.225 m (half a stride), the stop played 0.275 m longer (within 20% of 2.4 m). (At 6.25 m the
    quick stop lands the left foot unwarped after one stride.)"""
    planner = Planner(SOLDIER)
    plan = planner.plan([(0.0, 0.0), (6.1, 0.0)])
    assert [a.clip for a in plan.actions] == ["stand_start_run_f", "run_loop", "run_stop_r"]
    transfer, stop = plan.actions[1], plan.actions[2]
    assert (transfer.speed_scale, transfer.playback_rate) == (1.0, 1.0)
    assert math.dist(transfer.start, transfer.end) == pytest.approx(3.5 * 0.7 / 2)
    assert stop.step_stretch == pytest.approx((2.4 + 0.275) / 2.4) and not plan.warnings


def test_without_a_stop_warp_the_set_walks_the_short_distance(tmp_path):
    tables = _soldier_with("stop_warp: 0", tmp_path)
    assert tables.derived["stop_warp"] == 0
    planner = Planner(tables)
    points, flags = WARPED_STOP
    plan = planner.plan(points, flags)
    assert [a.clip for a in plan.actions] == ["stand_start_walk_f", "walk_loop", "walk_stop_r"]
    assert all(a.step_stretch == 1.0 for a in plan.actions)
    assert planner.core.end_table.warped is False
    assert SOLDIER.derived["stop_warp"] == 0.3  # the soldier's own (the default is 0.2)


def test_a_stop_warp_beyond_a_half_is_refused_by_the_schema(tmp_path):
    from toolkit.validate.engine import validate_file

    path = tmp_path / "soldier.yaml"
    path.write_text((ANIMSETS / "soldier.yaml").read_text().replace("  stop_warp: 0.3\n", "  stop_warp: 0.8\n"))
    findings = validate_file(path).findings
    assert [(f.rule, f.path, f.message) for f in findings if f.path == ("settings", "stop_warp")] == \
        [("S001", ("settings", "stop_warp"), "settings.stop_warp is 0.8; it must be <= 0.5")]


_GENERATED: dict[int, object] = {}


def _generated(seed: int):  # type: ignore[no-untyped-def]
    """``bench/gen_animset.random_set(seed)``, compiled once per seed."""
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


@settings(max_examples=30 * FUZZ, deadline=None)
@given(st.integers(0, 39), st.floats(0.3, 14.0), st.floats(-180.0, 180.0))
def test_stops_on_generated_sets_are_warped_within_the_limit_and_land_their_foot(seed, length, facing):
    """Over sets nobody wrote (bench/gen_animset.py): a stop never plays beyond its set's
    ``stop_warp`` of its space, a warped one follows a transfer at speed scale and rate 1 (or none)
    and starts on its entry foot, and the batch driver plans the same."""
    tables = _generated(seed)
    planner = Planner(tables)
    segments = [Segment(0, (0.0, 0.0), (length, 0.0), F(), F())]
    start = CharacterState(tables.default_state, (0.0, 0.0), facing, facing, False)
    one = planner.plan_segment(start, segments, 0)
    assert planner.plan_segments([(start, segments, 0)])[0] == one
    limit = planner.core.stop_warp
    for k, a in enumerate(one.actions):
        if a.end_kind is not EndKind.STOP:
            continue
        space = float(tables.clips["space"][tables.clip_names.index(a.clip)])
        assert abs(a.step_stretch - 1.0) <= limit + 1e-9
        assert math.dist(a.start, a.end) == pytest.approx(space * a.step_stretch, abs=1e-9)
        if a.step_stretch != 1.0 and k > 0 and one.actions[k - 1].kind is ActionKind.TRANSFER:
            before = one.actions[k - 1]
            assert (before.speed_scale, before.playback_rate) == (1.0, 1.0)
            assert not any(a.clip in w for w in one.warnings)  # no wrong foot


@settings(max_examples=300, deadline=None)
@given(st.floats(0.5, 6.0), st.floats(0.4, 1.4), st.floats(0.0, 1.0), st.floats(-3.0, 12.0), st.floats(0.0, 1.0),
       st.floats(0.3, 3.0), st.floats(0.0, 0.5))
def test_stop_shift_is_the_same_in_python_floats_and_arrays(v, cycle, target, d0, phase0, space, fraction):
    import numpy as np

    from toolkit.planning.ends import stop_shift, stop_shift_arrays

    warp = fraction * space
    cost, shift, lands = stop_shift(v, cycle, target, d0, phase0, space, warp)
    a = [np.array([x]) for x in (v, cycle, target, d0, phase0, space, warp)]
    costs, shifts, landed = stop_shift_arrays(*a)
    assert (costs[0], shifts[0], bool(landed[0])) == (cost, shift, lands)
    assert math.isfinite(cost) or abs(d0) > warp  # within the warp the stop at once is always there
    if math.isfinite(cost):
        assert abs(shift) <= warp
        d = d0 - shift
        assert d >= -1e-9
        units = (phase0 + d / (v * cycle) - target) % 1.0  # cycles since the foot struck
        planted = units >= 1.0 - 1e-12 or units <= 1e-12 or units < 0.08 or (1.0 - units) * cycle <= 0.01
        edges = (abs(units - 0.08), abs((1.0 - units) * cycle - 0.01))
        if d > 1e-9 or min(edges) > 1e-9:  # (at the planted band's edges the two roundings may differ)
            assert lands is (planted or d > 1e-9)  # whole strides: the foot lands; at once: planted or striking
