"""The scheduler's policy between moving stacks, paths and idle stacks, on a fake clock: moving
characters' stacks never wait, paths and idle stacks go oldest first (the path on a tie), stacks
planned one at a time stop when the budget is spent, and ``pending()`` counts what is queued."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.runtime import Job, Priority, Scheduler, StackRequest
from toolkit.runtime.stacks import ONE_REQUEST_TAIL, one_at_a_time


class ClockPlanner:
    """``plan_segment`` takes ``ms`` of the fake clock and answers the request's index."""

    def __init__(self, now: list[float], ms: float) -> None:
        self.now, self.ms = now, ms

    def plan_segment(self, state: Any, segments: Any, index: int) -> Any:
        self.now[0] += self.ms / 1000.0
        return index


class FixedStacks:
    """A stack planner whose requests each take ``ms`` of the fake clock, planned one at a time
    (``stacks.one_at_a_time``, as the runtime's planners do below the vectorised pass; its tail
    reserve is then exactly one request, ``ms``)."""

    def __init__(self, now: list[float], ms: float) -> None:
        self.planner, self.ms = ClockPlanner(now, ms), ms
        self.calls: list[int] = []

    def plan(self, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None = None,
             keep: int = 0, deliver: Callable[[int, Any], None] | None = None) -> list[Any]:
        plans = one_at_a_time(self.planner, requests, left_ms, keep,  # type: ignore[arg-type]
                              self.ms / ONE_REQUEST_TAIL, deliver)
        self.calls.append(len(plans))
        return plans

    def estimate_ms(self, count: int) -> float:
        return self.ms * count

    def capacity(self, left_ms: float) -> int:
        return int(left_ms / self.estimate_ms(1) + 1e-9)


def setup(budget_ms: float, stack_ms: float) -> tuple[list[float], Scheduler, list[str]]:
    now = [0.0]
    # (the policy alone: a slice starts when its estimate fits what is left, ``miss=1, overrun_ms=0``;
    # the deadline's margin is held in test_runtime.py)
    return now, Scheduler(budget_ms=budget_ms, clock=lambda: now[0], stacks=FixedStacks(now, stack_ms),
                          miss=1.0, overrun_ms=0.0), []


def path(now: list[float], order: list[str], name: str, ms: float) -> Job:
    def run() -> None:
        now[0] += ms / 1000.0
        order.append(name)
    return Job(Priority.PATH, 0, run, cost_ms=lambda: ms)


def stack(order: list[str], name: str, moving: bool, agent: int = 1) -> StackRequest:
    return StackRequest(agent, None, [], 0, lambda _plan: order.append(name), moving=moving)  # type: ignore[arg-type]


def test_a_moving_stack_is_never_deferred_for_a_path_even_one_queued_before_it():
    now, scheduler, order = setup(budget_ms=2.0, stack_ms=1.5)
    for k in range(3):
        scheduler.submit(path(now, order, f"path-{k}", 1.0))
    scheduler.run_frame()  # frame 0: two paths
    assert order == ["path-0", "path-1"]
    scheduler.request_stack(stack(order, "moving", moving=True))
    scheduler.request_stack(stack(order, "moving-2", moving=True, agent=2))
    stats = scheduler.run_frame()  # frame 1: both moving stacks (3 ms: over the budget), path-2 waits
    assert order[2:] == ["moving", "moving-2"] and stats.waits == [0, 0] and stats.spent_ms == 3.0
    assert stats.priorities == [Priority.MOVING_STACK] * 2
    scheduler.run_frame()
    assert order[4:] == ["path-2"]


def test_idle_stacks_wait_for_the_paths_queued_before_or_with_them_and_take_what_the_paths_leave():
    now, scheduler, order = setup(budget_ms=4.1, stack_ms=0.5)
    scheduler.request_stack(stack(order, "idle-old", moving=False))  # frame 0
    scheduler.run_frame()
    assert order == ["idle-old"]
    for k in range(3):  # frame 1: three 1 ms paths and four 0.5 ms idle stacks
        scheduler.submit(path(now, order, f"path-{k}", 1.0))
    for k in range(4):
        scheduler.request_stack(stack(order, f"idle-{k}", moving=False, agent=10 + k))
    stats = scheduler.run_frame()
    # the paths first (queued in the same frame), then the 1.1 ms they left: two of the stacks (the
    # batch's capacity is read for what is left once it is chosen, CHOOSING_MS later)
    assert order[1:] == ["path-0", "path-1", "path-2", "idle-0", "idle-1"]
    assert stats.spent_ms == 4.0 and scheduler.pending() == 2
    scheduler.submit(path(now, order, "path-new", 1.0))  # frame 2: a path queued after the two stacks
    stats = scheduler.run_frame()
    assert order[6:] == ["idle-2", "idle-3", "path-new"] and stats.waits == [1, 1, 0]


def test_stacks_planned_one_at_a_time_stop_when_the_budget_is_spent_and_the_rest_go_first_next_frame():
    now, scheduler, order = setup(budget_ms=4.0, stack_ms=1.0)
    stacks = scheduler.stacks
    assert isinstance(stacks, FixedStacks)
    stacks.estimate_ms = lambda count: 0.5 * count  # type: ignore[method-assign]  # (half what they take)
    assert stacks.capacity(4.0) == 8
    for k in range(7):
        scheduler.request_stack(stack(order, f"idle-{k}", moving=False, agent=k))
    stats = scheduler.run_frame()  # all 7 admitted on the estimate (3.5 ms); planning stops at 4 ms
    assert order == [f"idle-{k}" for k in range(4)] and stats.spent_ms == 4.0 and stacks.calls == [4]
    assert scheduler.pending() == 3 and stats.batch_size == 4
    scheduler.request_stack(stack(order, "moving", moving=True, agent=99))
    stats = scheduler.run_frame()  # the moving one first, then the three left, oldest first
    assert order[4:] == ["moving", "idle-4", "idle-5", "idle-6"] and stats.waits == [0, 1, 1, 1]


def test_one_at_a_time_stops_before_a_request_when_less_than_the_tail_reserve_is_left():
    now = [0.0]
    planner = ClockPlanner(now, 0.1)
    left = lambda: 1.05 - now[0] * 1000.0  # noqa: E731 - 1.05 ms of budget on the fake clock
    requests = [stack([], f"r{k}", moving=False) for k in range(20)]
    # a mean of 0.1 ms a request: stop once less than ONE_REQUEST_TAIL * 0.1 ms (0.4) is left: before
    # the 8th request 1.05 - 0.7 = 0.35 ms is left
    assert ONE_REQUEST_TAIL == 4.0
    plans = one_at_a_time(planner, requests, left, 0, 0.1)  # type: ignore[arg-type]
    assert len(plans) == 7 and plans == [0] * 7
    now[0] = 0.0
    assert len(one_at_a_time(planner, requests, left, 15, 0.1)) == 15  # ``keep``: planned whatever is left
    now[0] = 0.5  # the budget already spent: the first request still runs (a batch makes progress)
    assert len(one_at_a_time(planner, requests, left, 0, 0.1)) == 1
    assert len(one_at_a_time(planner, requests, None, 0, 0.1)) == 20  # no budget given: all of them


def test_a_moving_stack_requested_by_a_path_delivered_mid_frame_is_planned_in_that_frame():
    now, scheduler, order = setup(budget_ms=2.0, stack_ms=1.0)

    def delivered() -> None:  # a moving character's new path arrives: it asks for its next stack
        now[0] += 0.002  # (the path took the whole budget)
        order.append("path")
        scheduler.request_stack(stack(order, "moving", moving=True))
        scheduler.request_stack(stack(order, "idle", moving=False, agent=2))

    scheduler.submit(Job(Priority.PATH, 1, delivered, cost_ms=lambda: 2.0))
    stats = scheduler.run_frame()
    assert order == ["path", "moving"] and stats.spent_ms == 3.0 and scheduler.pending() == 1
    assert stats.waits == [0, 0] and stats.priorities == [Priority.PATH, Priority.MOVING_STACK]


def test_moving_stacks_past_the_budget_are_all_planned_even_one_at_a_time():
    now, scheduler, order = setup(budget_ms=2.0, stack_ms=1.0)
    for k in range(5):
        scheduler.request_stack(stack(order, f"moving-{k}", moving=True, agent=k))
    scheduler.request_stack(stack(order, "idle", moving=False, agent=9))
    stats = scheduler.run_frame()
    assert order == [f"moving-{k}" for k in range(5)] and stats.spent_ms == 5.0 and scheduler.pending() == 1


OPS = st.lists(st.tuples(st.sampled_from(["path", "idle", "moving", "cancel", "frame"]), st.integers(0, 5)),
               max_size=60)


@settings(max_examples=150, deadline=None)
@given(OPS)
def test_pending_counts_the_live_work_and_no_moving_stack_ever_waits(ops):
    """Over any sequence of submits, stack requests, cancels and frames: ``pending()`` (a count kept
    as work comes and goes) equals what the agents have live, every moving request is planned in the
    frame after it was made, and every idle stack or path eventually runs (none starves)."""
    now, scheduler, order = setup(budget_ms=3.0, stack_ms=0.7)
    made = 0
    for op, agent in ops:
        if op == "path":
            scheduler.submit(Job(Priority.PATH, agent, lambda: now.__setitem__(0, now[0] + 0.0008),
                                 cost_ms=lambda: 0.8))
        elif op in ("idle", "moving"):
            scheduler.request_stack(stack(order, f"{op}-{made}", moving=op == "moving", agent=agent))
            made += 1
        elif op == "cancel":
            scheduler.cancel(agent)
        else:
            stats = scheduler.run_frame()
            assert all(w == 0 for w, p in zip(stats.waits, stats.priorities, strict=True)
                       if p is Priority.MOVING_STACK)
            assert not any(not r.cancelled for r in scheduler.requests[Priority.MOVING_STACK])
        assert scheduler.pending() == sum(len(v) for v in scheduler._live.values())
    for _ in range(60):
        scheduler.run_frame()
    assert scheduler.pending() == 0


def test_the_batch_stack_planner_vectorises_only_a_batch_whose_estimate_fits_else_plans_one_at_a_time():
    from conftest import ANIMSETS
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import CharacterState, Planner, Segment
    from toolkit.runtime import BatchStackPlanner

    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    planner = Planner(tables)
    segments = [Segment(0, (2.5, 11.5), (30.5, 11.5), frozenset(), frozenset()),
                Segment(1, (30.5, 11.5), (30.5, 40.5), frozenset(), frozenset())]
    state = CharacterState(tables.default_state, (2.5, 11.5), 0.0, 0.0, False)
    requests = [StackRequest(k, state, segments, 0, lambda _p: None, moving=False) for k in range(50)]
    want = Planner(tables).plan_segment(state, segments, 0).actions

    def fresh() -> BatchStackPlanner:
        b = BatchStackPlanner(planner)
        b.cost.fixed, b.cost.per_item, b.cost.mean_item = 0.0, 0.1, 0.1
        b.vector_cost.fixed, b.vector_cost.per_item = 1.0, 0.02
        return b

    b = fresh()  # vectorised, within what the deadline lets start with 16 ms left (budget.startable:
    # (16 + OVERRUN_MS) / MISS = 5.4): (5.4 / 1.15 - 1) / 0.02 = 184; one at a time (the last with its
    # tail reserve of ONE_REQUEST_TAIL = 4 requests): (0.55 - 3 * 0.1) / 0.1 = 2.5, so 2 in 0.55 ms
    assert b.capacity(16.0) == 184 and b.capacity(0.55) == 2 and b.capacity(0.35) == 0
    assert b.capacity(4.0) == 37  # (4 ms: startable 1.4, vectorised 10 — not worth it —; one at a time 37)
    assert b.estimate_ms(20) == pytest.approx(2.0) and b.estimate_ms(50) == pytest.approx(1.15 * 2.0)
    plans = b.plan(requests, left_ms=lambda: 4.0)  # vector_ms(50) = 2.3 > 1.4 startable: one at a time
    assert len(plans) == 50 and b.vector_cost._sums[0] == 0 and b.cost._sums[0] > 0
    b = fresh()
    plans = b.plan(requests, left_ms=lambda: 8.0)  # 2.3 <= 2.733: all 50, vectorised
    assert len(plans) == 50 and b.vector_cost._sums[0] > 0 and b.cost._sums[0] == 0
    assert all(p.actions == want for p in plans)

    b = fresh()
    made = [0]
    plan_segment = planner.plan_segment

    def counted(*args):  # type: ignore[no-untyped-def]
        made[0] += 1
        return plan_segment(*args)

    b.planner = type("Counted", (), {"plan_segment": staticmethod(counted)})()  # type: ignore[assignment]
    plans = b.plan(requests, left_ms=lambda: 1.05 - 0.1 * made[0])  # 2.3 > 1.05: one at a time, stopping
    assert len(plans) == 7 == made[0] and b.vector_cost._sums[0] == 0 and b.cost._sums[0] > 0
    assert all(p.actions == want for p in plans)
    assert len(b.plan(requests, left_ms=lambda: 1.05, keep=50)) == 50  # all kept: vectorised whatever is left


def test_an_agent_locates_its_goal_on_request_and_its_start_when_placed_and_its_path_job_does_not_again(
        monkeypatch):
    from conftest import ANIMSETS, ROOT
    from toolkit.compile.compiler import compile_file
    from toolkit.navigation import ProcessOptions, find_path, load_grid_map, process_path
    from toolkit.planning import Planner
    from toolkit.runtime import BatchStackPlanner
    from toolkit.runtime import paths as runtime_paths
    from toolkit.runtime.agent import Agent

    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    arena = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
    options = ProcessOptions.from_tables(tables)
    planner = Planner(tables)
    scheduler = Scheduler(budget_units=10, stacks=BatchStackPlanner(planner))
    a = Agent(0, arena, planner, options, scheduler, (2.5, 11.5))
    assert a.standing_at is not None and a.standing_at[0] == (2.5, 11.5)
    assert a.request((40.5, 40.5), 0) == (True, "accepted")
    assert a.goal_at is not None and a.goal_at[0] == (40.5, 40.5)
    located: list[object] = []
    real = runtime_paths.locate
    monkeypatch.setattr(runtime_paths, "locate", lambda *args: located.append(args) or real(*args))
    scheduler.run_frame()  # the path, searched and processed (units: one slice each, 10 units)
    assert located == [] and a.paths == 1
    assert a.points == process_path(arena, find_path(arena, (2.5, 11.5), (40.5, 40.5)), options).points
    # a goal off the walkable area is refused at the request, as before
    accepted, reason = a.request((0.5, 0.5), 1)
    assert not accepted and "off the walkable area" in reason
    # once it has moved, the origin of a new path is located by the path job
    for f in range(1, 40):
        scheduler.run_frame()
        a.update(f, 1 / 60)
    assert a.standing_at is None
    a.request((10.5, 5.5), 40)
    for f in range(40, 45):
        scheduler.run_frame()
        a.update(f, 1 / 60)
    assert len(located) == 1 and located[0][2] is None and located[0][3] == "start"


def test_a_cost_line_keeps_the_mean_item_apart_from_its_fit_and_reserves_its_tail_with_it():
    from toolkit.runtime.stacks import CostLine

    line = CostLine(fixed=0.0, per_item=0.1)
    assert line.mean_item == pytest.approx(0.1)
    for count, ms in ((10, 3.0), (20, 3.2), (30, 3.4)) * 30:  # a fit with most of the cost in ``fixed``
        line.observe(count, ms)
    assert line.per_item == pytest.approx(0.02, abs=1e-6) and line.fixed == pytest.approx(2.8, abs=1e-4)
    # each batch's ms per item (0.3, 0.16, 0.113): the running mean sits between them, far above the slope
    assert 0.113 < line.mean_item < 0.3
    assert line.capacity(4.0) == 60 and line.capacity(4.0, tail=4.0) == int((4.0 - 3 * line.mean_item - 2.8) / 0.02)


def test_a_full_batch_of_idle_stacks_leaves_room_for_a_path_due_to_run_whatever_is_left():
    """Idle stacks queued before a path fill every frame, so the path waits; once it has waited
    ``FORCE_AFTER`` frames it runs whatever is left, and the batch before it leaves its estimate free:
    no frame goes over the budget by the forced slice (it went 3.5 + 1.0 ms)."""
    from toolkit.runtime.scheduler import FORCE_AFTER

    now, scheduler, order = setup(budget_ms=4.0, stack_ms=0.5)
    for k in range(60):
        scheduler.request_stack(stack(order, f"idle-{k}", moving=False, agent=k + 10))
    spent = [scheduler.run_frame().spent_ms]
    scheduler.submit(path(now, order, "path", 1.0))
    while "path" not in order:
        spent.append(scheduler.run_frame().spent_ms)
    assert len(spent) == FORCE_AFTER + 2  # frame 0, then FORCE_AFTER frames waited, then the forced one
    assert spent[:-1] == pytest.approx([3.5] * (FORCE_AFTER + 1))  # seven stacks a frame (4 - 0.05 choosing)
    assert spent[-1] == pytest.approx(3.5)  # five stacks (4 - 0.05 - 1.0 reserved) and the path: 4.5 without
    assert order.index("path") == len(order) - 1


@pytest.mark.parametrize("name", ["batch", "sequential", "adaptive"])
def test_every_stack_planner_builds_the_turning_clips_foot_grids_before_the_first_frame(name: str) -> None:
    """``Planner.turn_foot`` reads a grid per turning clip; built at its first question, one took
    13-18 ms inside a frame of ``--stacks sequential`` (the crowd target's planning max 18.5 ms)."""
    from conftest import ANIMSETS
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import Planner
    from toolkit.planning.planner import _FOOT_GRIDS
    from toolkit.runtime.stacks import STACK_PLANNERS

    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    planner = Planner(tables)
    STACK_PLANNERS[name](planner, lambda: 0.0)
    grids = _FOOT_GRIDS[id(tables)][1]
    wanted = {(to, float(planner.core.after_post[c])) for posts in planner.core.turn_posts for c, to, *_ in posts}
    assert wanted and wanted <= set(grids)
