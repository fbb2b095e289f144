"""The batch driver costs a gait's dearer stops ("lazy") only for rows whose best so far reaches their bound,
with the same plans as one at a time (issue 17: the soldier's quick stops beside its long ones cost the batch
of 10,000 two more stop columns a row)."""

from __future__ import annotations

import math

from conftest import ANIMSETS
from toolkit.compile.compiler import compile_file
from toolkit.planning import CharacterState, Planner, Segment
from toolkit.planning.batch import batch_of


def test_the_soldiers_run_costs_its_long_stops_first_and_its_quick_stops_and_skid_only_where_they_can_win():
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    batch = Planner(soldier).batch_planner
    run = soldier.state_index("run")
    names = soldier.clip_names
    eager = [names[batch.clip_at[run * batch.width + c]] for c in batch.eager_cols[run][:batch.eager_n[run]]]
    lazy = [names[batch.clip_at[run * batch.width + c]] for c in batch.lazy_cols[run][:batch.lazy_n[run]]]
    assert sorted(eager) == ["run_stop_l", "run_stop_r"]
    assert sorted(lazy) == ["run_stop_quick_l", "run_stop_quick_r", "run_stop_skid"]


def test_lazy_stops_are_planned_by_the_batch_as_one_at_a_time_where_they_win_and_where_they_do_not():
    # a run's last segment over a sweep of lengths and start phases: some end in a quick stop (a long stop
    # lands its foot only far from speed scale 1 there), most in a long one; each plan as the planner makes it
    soldier = compile_file(ANIMSETS / "soldier.yaml").tables
    planner = Planner(soldier)
    run = soldier.state_index("run")
    asked, expected = [], []
    for k in range(240):
        length = 1.3 + 0.05 * k
        heading = 7.0 * k
        end = (length * math.cos(math.radians(heading)), length * math.sin(math.radians(heading)))
        segments = [Segment(0, (0.0, 0.0), end, frozenset(), frozenset())]
        state = CharacterState(run, (0.0, 0.0), heading, heading, True, (0.37 * k) % 1.0)
        asked.append((state, segments, 0))
        expected.append(planner.plan_segment(state, segments, 0))
    batch = Planner(soldier).batch_planner.plan(*batch_of(asked))
    assert bool(batch.vectorised.all())
    for g, e in zip(batch.plans(), expected, strict=True):
        assert (g.actions, g.end, g.goal, g.warnings, g.cost) == (e.actions, e.end, e.goal, e.warnings, e.cost)
    ends = [e.actions[-1].clip for e in expected]
    assert any(c.startswith("run_stop_quick") for c in ends)
    assert sum(c in ("run_stop_l", "run_stop_r") for c in ends) > len(ends) // 2
