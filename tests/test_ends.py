"""Every kind of segment end (toolkit/planning/ends.py), planned by both drivers, with its typed fields.

``CASES`` holds one path per entry of ``ENTRIES``: a new end kind without a case here fails
``test_every_end_kind_has_a_case``. Each case is planned one at a time and as a batch; the segment
must end in its kind, the clip that ends it must say so (``Action.end_kind``), and the adjustments
it makes must be the fields the entry writes.
"""

from __future__ import annotations

import math

import pytest

from conftest import ANIMSETS
from toolkit.compile.compiler import compile_file
from toolkit.kinds import ActionKind, EndKind
from toolkit.planning import CharacterState, Planner, Segment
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
}
"""A path whose first segment ends in the kind (the turn is 79 degrees, warped from a 90 within the 15-degree limit)."""


def both_drivers(points, flags):  # type: ignore[no-untyped-def]
    planner = Planner(SOLDIER)
    segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
    start = CharacterState(SOLDIER.default_state, points[0], 0.0, 0.0, False)
    one = planner.plan_segment(start, segments, 0)
    batch = planner.plan_segments([(start, segments, 0)])[0]
    return segments, one, batch


def test_every_end_kind_has_a_case_and_an_entry():
    assert set(CASES) == {e.kind for e in ENTRIES} == set(EndKind)
    assert [e.code for e in ENTRIES] == list(range(len(ENTRIES)))


@pytest.mark.parametrize("kind", list(CASES), ids=str)
def test_each_end_kind_is_planned_by_both_drivers_and_named_on_its_clip(kind):
    segments, one, batch = both_drivers(*CASES[kind])
    assert one == batch
    assert one.goal is kind
    ending = [a for a in one.actions if a.end_kind is not None]
    assert [a.end_kind for a in ending] == [kind]  # exactly one clip ends the segment
    a = ending[0]
    entry = BY_KIND[kind]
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
        assert a.turn_warp_deg == wrap(corner - clip_turn)
        assert abs(a.turn_warp_deg) > 1.0  # 73 degrees is no clip's turn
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
    assert [e.offered for e in ENTRIES] == [Offer.ALWAYS, Offer.SHALLOW_CORNER, Offer.MATCHING_TURN, Offer.JUMP_FLAG]
    planner = Planner(SOLDIER)
    table = EndTable(planner.core)
    run = SOLDIER.state_index("run")
    kinds = [int(k) for k in table.kind[run] if k >= 0]
    assert kinds == sorted(kinds)  # a gait's columns come entry by entry: stops first, ties to them
    assert {KIND for KIND in kinds} == {e.code for e in ENTRIES}  # the soldier's run has every kind
