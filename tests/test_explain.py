"""Why a segment's plan won (toolkit.planning.explain): the planner's own terms, the winner it plays, the runner-up."""

from __future__ import annotations

import json
import math

from hypothesis import given, settings
from hypothesis import strategies as st
from test_batch import SETS, generated, legs, walk_all

from conftest import FUZZ
from conftest import cli_run as run
from toolkit.kinds import ActionKind, EndKind
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.costs import FOOT_MISMATCH_COST, TURN_WARP_COST_PER_DEG
from toolkit.planning.explain import Option, OptionKind, decide, explain_path, explain_plan, explain_segment
from toolkit.planning.terms import Term

ABS = 1e-9
"""Terms are added in the planner's order, not always in its grouping: sums agree to float rounding."""


def reference_pick(options: list[Option]) -> Option | None:
    """What the planner plays among ``options``, written out independently of ``explain.decide``:
    per group the least rank (first of equals by place), then the least cost (first of equals by the
    group's first place)."""
    firsts: dict[int, int] = {}
    best: dict[int, tuple[float, int, Option]] = {}
    for place, o in enumerate(options):
        firsts.setdefault(o.group, place)
        if o.group not in best or (o.rank, place) < best[o.group][:2]:
            best[o.group] = (o.rank, place, o)
    if not best:
        return None
    return sorted(best.values(), key=lambda b: (b[2].cost, firsts[b[2].group]))[0][2]


def check(planner: Planner, state: CharacterState, segments: list[Segment], i: int) -> None:
    """One segment: the explanation's winner is the plan, every option's terms sum to its cost,
    the look-ahead to its rank, and the runner-up is the pick without the winner."""
    sp = planner.plan_segment(state, segments, i)
    ex = explain_segment(planner, state, segments, i)
    c = ex.chosen
    assert c.cost == sp.cost and c.end_kind == sp.goal
    clips = [a.clip for a in sp.actions]
    if c.end_clip is not None:
        assert c.end_clip in clips
    if c.start is not None:
        assert any(a.kind == ActionKind.PRETRANSFER and a.clip == c.start for a in sp.actions)
    assert list(c.route) == [a.clip for a in sp.actions if a.kind == ActionKind.STANCE][:len(c.route)]
    for o in ex.options:
        assert math.isclose(math.fsum(t.value for t in o.terms), o.cost, rel_tol=0.0, abs_tol=ABS), o
        assert math.isclose(o.cost + math.fsum(t.value for t in o.lookahead), o.rank, rel_tol=0.0, abs_tol=ABS), o
        assert all(t.term in (Term.NEXT_SEGMENT, Term.ARC, Term.WRONG_FOOT) for t in o.lookahead)
        assert not any(t.term in (Term.NEXT_SEGMENT, Term.ARC) for t in o.terms)
    assert reference_pick(list(ex.options)) is c
    rest = [o for o in ex.options if o is not c]
    assert ex.runner_up is reference_pick(rest)
    # never the winner's twin (two gaits reached by one stance change are listed once)
    assert ex.runner_up is None or (ex.runner_up.label, ex.runner_up.cost) != (c.label, c.cost)
    other = [o for o in ex.options if (o.end_kind, o.end_clip) != (c.end_kind, c.end_clip)]
    assert ex.other_end is reference_pick(other)
    if c.kind is OptionKind.MOVING and ex.runner_up is not None:  # one gait: the least rank of the others
        assert ex.runner_up.rank == min(o.rank for o in rest) >= c.rank


def test_courtyard_segments_explained_with_their_named_terms_and_runners_up():
    tables = SETS["soldier"]
    from conftest import ROOT
    from toolkit.navigation import ProcessOptions, load_level, path_on_level

    level = load_level(ROOT / "toolkit" / "levels" / "courtyard.obj")
    path = path_on_level(level, [2, 0, 2], [28, 0, 18], ProcessOptions.from_tables(tables)).path
    plan, why = explain_path(tables, path.points, path.flags)
    assert [e.chosen.label for e in why] == [
        "turn run_turn_l45_lf in run (from stand_start_run_f)", "pass (corner passed in the gait) in run",
        "traverse run_jump_takeoff in run", "stop run_stop_l in run"]
    assert [e.chosen.cost for e in why] == [sp.cost for sp in plan.segments]
    first = why[0]
    assert [t.term for t in first.chosen.terms] == [Term.START_CLIP, Term.START_CORRECTION, Term.TRAVEL, Term.FIT,
                                                    Term.END_CLIP, Term.TURN_WARP, Term.TURN_STEER]
    warp, steered = first.chosen.terms[-2:]
    # 1.2 degrees off the corner: all of it steered by the run after the clip, the clip played unwarped
    assert warp.amount == abs(plan.actions[2].turn_warp_deg) == 0.0 and warp.value == 0.0
    assert math.isclose(steered.amount, 1.2188, abs_tol=1e-3)
    assert math.isclose(steered.value, TURN_WARP_COST_PER_DEG * steered.amount)  # one price a degree, either way
    # the runner-up is the sharp 45 on the same foot (its 0.65 s clip and shorter run-in cost more here), then
    # the flowing turn captured on the other foot (the start leaves on the left one)
    runner = first.runner_up
    assert runner is not None and runner.end_clip == "run_cut_l45_lf" and runner.rank > first.chosen.rank
    other_foot = [o for o in first.options if o.end_clip == "run_turn_l45" and o.start == "stand_start_run_f"]
    assert other_foot and min(o.rank for o in other_foot) > runner.rank
    assert first.other_end is runner
    # passing the corner along an arc: cheaper for this segment, dearer with the look-ahead
    (arc,) = [o for o in first.options if o.end_kind == EndKind.PASS and o.start == "stand_start_run_f"]
    assert arc.cost < first.chosen.cost and arc.rank > first.chosen.rank
    assert [t.term for t in arc.lookahead] == [Term.NEXT_SEGMENT, Term.ARC]
    # the last segment: the quick stop on the same foot is the runner-up, the other long stop lands on the wrong foot
    last = why[3]
    assert last.runner_up is not None and last.runner_up.end_clip == "run_stop_quick_l"
    (other,) = [o for o in last.options if o.end_clip == "run_stop_r"]
    assert {t.term: t.value for t in other.terms}[Term.WRONG_FOOT] == FOOT_MISMATCH_COST
    assert last.not_offered == ("pass, slow, traverse, turn: the path ends here (only stops are offered)",)
    assert why[1].runner_up is not None and Term.STOP_GOES_ON in {t.term for t in why[1].runner_up.terms}


def test_decide_takes_each_groups_least_rank_then_the_least_cost():
    def o(group, rank, cost):  # type: ignore[no-untyped-def]
        return Option(OptionKind.GAIT, EndKind.STOP, cost, rank, (), group=group)

    a, b, c, d = o(1, 5.0, 3.0), o(1, 4.0, 3.5), o(2, 9.0, 3.2), o(2, 9.0, 3.1)
    assert decide([a, b, c, d]) is c  # group 1 ranks b first (4 < 5); group 2's first of equal ranks is c
    assert decide([a, c, d]) is a
    assert decide([]) is None


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)),
                                               min_size=1, max_size=2))
def test_every_segment_explained_is_the_plan_on_the_bundled_sets(name, characters):
    tables = SETS[name]
    planner = Planner(tables)
    asked, _plans = walk_all(tables, planner, characters)
    for state, segments, i in asked:
        check(planner, state, segments, i)


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.integers(0, 39), st.lists(st.tuples(legs, st.floats(-180, 180), st.integers(0, 5)), min_size=1,
                                    max_size=2))
def test_every_segment_explained_is_the_plan_on_generated_sets(seed, characters):
    tables = generated(seed)
    planner = Planner(tables)
    asked, _plans = walk_all(tables, planner, characters)
    for state, segments, i in asked:
        check(planner, state, segments, i)


def test_explaining_leaves_the_plans_as_they_were():
    tables = SETS["civilian"]
    points = [(0.0, 0.0), (6.0, 0.0), (6.0, 5.0), (1.0, 9.0)]
    before = Planner(tables).plan(points)
    planner = Planner(tables)
    plan, why = explain_path(tables, points)
    again = planner.plan(points)
    assert [(sp.actions, sp.cost) for sp in plan.segments] == [(sp.actions, sp.cost) for sp in before.segments]
    assert [(sp.actions, sp.cost) for sp in again.segments] == [(sp.actions, sp.cost) for sp in before.segments]
    assert len(why) == 3


def test_cli_plan_explain_prints_each_segment_against_its_runner_up_and_json_carries_it(tmp_path):
    text = run("plan", "--explain")
    assert text.exit_code == 0, text.output
    # (the courtyard's corner at (20, 6) is moved off the navmesh's eroded boundary: a 51-degree turn)
    assert "segment 0: turn run_turn_l45_lf in run (from stand_start_run_f): cost 6.850" in text.stdout
    # (the runner-up the sharp 45 on the other foot; the last segment's the quick stop on the same foot: no
    # wrong-foot row to print since the soldier has them)
    assert "  runner-up: turn run_cut_l45_rf in run (from stand_start_run_f): cost 6.837" in text.stdout
    assert "  runner-up: stop run_stop_quick_l in run: cost 2.698 (rank +0.763)" in text.stdout
    out = run("plan", "-f", "json", "--explain")
    assert out.exit_code == 0
    doc = json.loads(out.stdout)
    assert [e["option"] for e in doc["explain"]][-1] == "stop run_stop_l in run"
    assert doc["explain"][0]["terms"]["turn warp"] == 0.0
    assert doc["explain"][0]["terms"]["turn steered"] == 0.6148
    assert doc["explain"][0]["detail"]["turn steered"] == "TURN_WARP_COST_PER_DEG x 6.15"
    assert "explain" not in json.loads(run("plan", "-f", "json").stdout)


def test_two_gaits_reached_by_one_stance_change_are_one_option_not_the_runner_up():
    """Generated set 7: on a crouch segment the standing character changes stance first; its two
    crouch gaits come through the same stance change, which the planner weighs twice (the same
    candidates). Listed once, the segment has no runner-up, not the winner's twin."""
    tables = generated(7)
    points = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (10.0, 3.5)]
    flags = [frozenset(), frozenset({"crouch"}), frozenset(), frozenset()]
    plan, why = explain_plan(Planner(tables), points, flags)
    route = why[1]
    assert route.chosen.kind is OptionKind.ROUTE and route.chosen.route == ("home_to_crouch",)
    assert route.chosen.cost == plan.segments[1].cost
    assert len(route.options) == 1 and route.runner_up is None


def test_a_turning_clip_dropped_for_the_corners_room_is_said_so():
    soldier = SETS["soldier"]
    points = [(0.0, 0.0), (12.0, 0.0), (12.0, 12.0)]
    _open, why = explain_plan(Planner(soldier), points)
    assert why[0].chosen.end_clip == "run_turn_l90" and not any("room" in r or "disc" in r for r in why[0].not_offered)
    # 0.05 m of room at the corner: run_turn_l90's curve (1.30 m run-in, 0.33 m inside) does not fit
    plan, why = explain_plan(Planner(soldier), points, room=(math.inf, 0.05, math.inf))
    assert "run_turn_l90" not in [a.clip for a in plan.actions]
    assert ("turn: run_turn_l90 matches the corner, but its curve goes 0.33 m inside it, which leaves the "
            "character's disc 0.05 m") in why[0].not_offered
