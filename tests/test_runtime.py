"""Runtime: the scheduler's budget and priorities, patient requests, forced stops, `locomo crowd`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cli import app
from conftest import ANIMSETS, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.navigation import ProcessOptions, load_grid_map
from toolkit.planning import Planner
from toolkit.runtime import BatchStackPlanner, Job, Priority, Scheduler, Status, run_crowd
from toolkit.runtime.agent import Agent

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
ARENA = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")


def test_moving_stacks_run_first_then_paths_and_idle_stacks_oldest_first_the_path_on_a_tie():
    order: list[str] = []
    scheduler = Scheduler(budget_units=2)
    for name, priority in (("path-a", Priority.PATH), ("idle-a", Priority.IDLE_STACK), ("path-b", Priority.PATH),
                           ("moving-a", Priority.MOVING_STACK), ("moving-b", Priority.MOVING_STACK)):
        scheduler.submit(Job(priority, 0, lambda name=name: order.append(name), units=1))
    first = scheduler.run_frame()
    assert order == ["moving-a", "moving-b"] and first.deferred == 3
    scheduler.run_frame()  # all three queued in frame 0: the paths first
    assert order[2:] == ["path-a", "path-b"]
    scheduler.submit(Job(Priority.PATH, 1, lambda: order.append("path-c"), units=1))  # queued in frame 2
    third = scheduler.run_frame()  # idle-a (frame 0) is older than path-c (frame 2)
    assert order[4:] == ["idle-a", "path-c"] and third.waits == [2, 0]


def test_an_idle_stack_waits_only_for_the_paths_queued_before_it_and_a_queued_path_is_not_starved():
    order: list[str] = []
    scheduler = Scheduler(budget_units=1)
    scheduler.submit(Job(Priority.IDLE_STACK, 0, lambda: order.append("idle-0"), units=1))
    scheduler.run_frame()  # (nothing else queued)
    for f in range(1, 7):  # each frame a new path and a new idle stack are queued, one unit of budget
        scheduler.submit(Job(Priority.PATH, f, lambda f=f: order.append(f"path-{f}"), units=1))
        scheduler.submit(Job(Priority.IDLE_STACK, f, lambda f=f: order.append(f"idle-{f}"), units=1))
        scheduler.run_frame()
    # one entry a frame, always the oldest queued (a path before the stack queued with it): neither
    # kind waits for work queued after it, so neither starves
    assert order == ["idle-0", "path-1", "idle-1", "path-2", "idle-2", "path-3", "idle-3"]
    assert Scheduler.path_first(4, 4) and Scheduler.path_first(3, 4) and not Scheduler.path_first(5, 4)


def test_a_frame_overruns_by_at_most_the_job_that_was_running():
    now = [0.0]
    scheduler = Scheduler(budget_ms=2.0, clock=lambda: now[0])

    def job(ms: float):  # a job that takes ``ms`` of the fake clock
        def run() -> None:
            now[0] += ms / 1000.0
        return run

    for ms in (1.5, 1.5, 1.5):
        scheduler.submit(Job(Priority.IDLE_STACK, 0, job(ms)))
    stats = scheduler.run_frame()
    assert stats.jobs == 2  # the second starts with 0.5 ms left and overruns by 1.0 ms
    assert stats.spent_ms == pytest.approx(3.0)
    assert stats.spent_ms - 2.0 <= stats.last_job_ms + 1e-9
    assert stats.deferred == 1


def test_a_budget_is_required_once():
    with pytest.raises(ValueError):
        Scheduler()
    with pytest.raises(ValueError):
        Scheduler(budget_ms=1, budget_units=1)


def agent(budget: float = 10, start=(2.5, 11.5)):
    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=budget, stacks=BatchStackPlanner(planner))
    a = Agent(0, ARENA, planner, ProcessOptions.from_tables(SOLDIER), scheduler, start)
    return a, scheduler


def step(a, scheduler, frames: int, start: int = 0):
    for f in range(start, start + frames):
        scheduler.run_frame()
        a.update(f, 1 / 60)


def test_an_agent_reports_status_and_arrives():
    a, scheduler = agent()
    assert a.request((40.5, 40.5), 0) == (True, "accepted")
    assert a.status is Status.PLANNING
    step(a, scheduler, 2)  # frame 0: the path; frame 1: the first segment's stack
    assert a.status in (Status.MOVING, Status.ARRIVING)
    step(a, scheduler, 1200, 1)
    assert a.status is Status.ARRIVED and a.position == pytest.approx((40.5, 40.5))
    messages = [m for _, m in a.log]
    assert messages[0] == "status idle -> planning" and messages[-1].endswith("-> arrived")


def test_a_forced_stop_stops_where_the_agent_is_and_it_still_arrives():
    a, scheduler = agent()
    a.request((40.5, 40.5), 0)
    step(a, scheduler, 60)  # running along the first segment; the next one starts at (31, 35)
    here = a.position
    assert a.state.moving and math.dist(here, a.segments[a.next_segment].start) > 10
    a.queue.clear()  # its stack played out, the next one late: what ``update`` then does
    a._forced_stop()
    assert a.position == here and a.state.position == here and not a.state.moving  # it jumped to (31, 35)
    step(a, scheduler, 1500, 60)
    assert a.status is Status.ARRIVED and a.position == pytest.approx((40.5, 40.5))


def test_invalid_requests_are_refused_with_the_subsystem_that_failed():
    a, _ = agent()
    ok, reason = a.request((0.5, 0.5), 0)  # a wall
    assert not ok and reason.startswith("navigation: the goal (0.50, 0.50) is off the walkable area")
    assert a.status is Status.IDLE


def test_requests_within_the_debounce_window_replace_the_pending_one():
    a, scheduler = agent(budget=0.5)  # nothing runs in frame 0 (a path costs 3 units)
    a.request((40.5, 40.5), 0)
    ok, reason = a.request((20.5, 30.5), 3)
    assert (ok, reason) == (True, "debounced")
    assert scheduler.pending(0) == 1
    step(a, scheduler, 20)
    assert a.points[-1] == (20.5, 30.5)


def test_a_new_goal_while_moving_keeps_the_current_stack_and_replaces_only_the_tail():
    a, scheduler = agent()
    a.request((40.5, 40.5), 0)
    step(a, scheduler, 60)
    assert a.status is Status.MOVING
    playing = [p.action for p in a.queue]
    kept = a.points[: a.next_segment + 1]
    a.request((40.5, 20.5), 60)
    step(a, scheduler, 1, 60)
    assert a.queue and a.queue[0].action in playing  # what was playing goes on
    assert a.points[: len(kept)] == kept  # the processed prefix is kept
    assert a.points[-1] == (40.5, 20.5)
    assert not any("status moving -> planning" in m for _, m in a.log)  # no stop-start
    step(a, scheduler, 1500, 61)
    assert a.status is Status.ARRIVED and a.position == pytest.approx((40.5, 20.5))


def test_a_moving_agent_starved_of_planning_stops_and_waits_then_goes_on():
    a, scheduler = agent(budget=10)
    a.request((40.5, 40.5), 0)
    step(a, scheduler, 2)
    assert a.state.moving  # the first segment ends in a running turn: the next stack is needed moving
    frame = 2
    while not a.forced_stops and frame < 2000:  # the scheduler is starved: no job runs
        was = a.position
        a.update(frame, 1 / 60)
        frame += 1
    assert a.forced_stops == 1 and a.status is Status.WAITING
    assert math.dist(a.position, was) < 0.15  # on the spot: one frame's move at most (it jumped back 0.9 m)
    assert any("stopped on the spot" in m for _, m in a.log)
    waiting = [r for r in scheduler.requests[Priority.IDLE_STACK] if not r.cancelled]
    assert scheduler.pending(0) == 1 and len(waiting) == 1 and not waiting[0].moving  # re-asked, from idle
    step(a, scheduler, 1500, frame)
    assert a.status is Status.ARRIVED and a.position == pytest.approx((40.5, 40.5))


def test_a_small_crowd_in_work_units_is_deterministic():
    one = run_crowd(SOLDIER, ARENA, agents=8, frames=240, budget_units=4, seed=3).metrics()
    two = run_crowd(SOLDIER, ARENA, agents=8, frames=240, budget_units=4, seed=3).metrics()
    for key in ("deferrals", "wait_frames", "forced_stops", "jobs", "requests", "arrivals"):
        assert one[key] == two[key]
    assert one["failed"] == 0 and one["rejected"] == 0


def test_cli_crowd_json(tmp_path):
    result = CliRunner().invoke(app, ["crowd", "--level", str(ROOT / "tests" / "data" / "levels" / "arena.map"),
                                      "--agents", "10", "--frames", "120", "--budget-ms", "2", "-f", "json",
                                      "--plot", str(tmp_path / "c.png")])
    assert result.exit_code == 0, result.output
    m = json.loads(result.stdout)["metrics"]
    assert set(m["planning_ms"]) == {"p50", "p99", "max"} and set(m["wait_frames"]) == {"p50", "p99", "max"}
    for key in ("budget_overrun_ms_max", "deferrals", "forced_stops"):
        assert key in m
    # measured on the real clock, so only its presence here: a moving character's stack is planned
    # even when the budget is spent (it never waits), which a loaded machine can make non-zero; "no
    # job starts once the budget is spent" is held on a fake clock (test_a_frame_overruns_by_at_most_...)
    assert m["overrun_beyond_one_job_ms_max"] >= 0.0
    assert (tmp_path / "c.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("args, message", [(["--agents", "0"], "--agents must be"),
                                           ([], "give --budget-ms or --budget-units"),
                                           (["--budget-ms", "-1"], "must be positive"),
                                           (["--radius", "-1"], "--radius must be a finite number"),
                                           (["--extents", "2,4"], "--extents must be X,Y,Z"),
                                           (["--clock", "sundial"], "--clock must be wall or cpu")])
def test_cli_crowd_bad_options(args, message):
    base = ["crowd", "--level", str(ROOT / "tests" / "data" / "levels" / "arena.map"), "--frames", "5"]
    extra = [] if "--budget-ms" in args or not args else ["--budget-ms", "2"]
    result = CliRunner().invoke(app, base + args + extra)
    assert result.exit_code == 2 and message in result.output


def test_batch_planning_gives_the_same_plans_as_one_at_a_time(monkeypatch):
    import random

    from toolkit.planning import batch as batch_module

    monkeypatch.setattr(batch_module, "VECTORISE_FIXED_US", -1.0)  # 40 characters: vectorised only when told

    import numpy as np

    from toolkit.navigation import path_on_level
    from toolkit.planning import CharacterState, Segment

    planner = Planner(SOLDIER)
    options = ProcessOptions.from_tables(SOLDIER)
    free = np.argwhere(ARENA.passable)
    rng = random.Random(4)
    requests = []
    while len(requests) < 40:
        a, b = free[rng.randrange(len(free))], free[rng.randrange(len(free))]
        path = path_on_level(ARENA, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        if len(path.points) < 3:
            continue
        segments = [Segment(i, path.points[i], path.points[i + 1], path.flags[i], path.flags[i + 1])
                    for i in range(len(path.points) - 1)]
        first = planner.plan_segment(CharacterState(SOLDIER.default_state, path.points[0], 0.0, 0.0, False),
                                     segments, 0)
        requests.append((first.end, segments, 1))  # moving, mostly
        requests.append((CharacterState(SOLDIER.default_state, path.points[0], 0.0, 0.0, False), segments, 0))
    one_by_one = [Planner(SOLDIER).plan_segment(*r) for r in requests]
    together = planner.plan_segments(requests)
    assert sum(r[0].moving for r in requests) >= 15  # the rest stopped at their first corner
    assert [p.actions for p in together] == [p.actions for p in one_by_one]
    assert [p.end for p in together] == [p.end for p in one_by_one]
    assert [(p.cost, p.goal, p.warnings) for p in together] == [(p.cost, p.goal, p.warnings) for p in one_by_one]
    # and the moving characters were planned in the vectorised pass, not one at a time
    from toolkit.planning.batch import BatchPlanner, CharacterBatch, PathTable
    paths = [r[1] for r in requests]
    batch = BatchPlanner(planner).plan(CharacterBatch.from_states([r[0] for r in requests], range(len(requests)),
                                                                  [r[2] for r in requests]),
                                       PathTable.from_segments(paths))
    assert batch.vectorised.all()  # moving and standing alike; none needed the planner one at a time
    assert [batch.segment_plan(k).actions for k in range(len(requests))] == [p.actions for p in one_by_one]


# -- batched stacks, sliced paths, random points ----------------------------------------------------

def test_a_batch_too_small_to_repay_the_vectorised_pass_is_planned_one_at_a_time_with_the_same_plans():
    """``BatchPlanner.worth_vectorising``: asked for the cheapest way, a few characters, or a few
    hundred all moving, go one at a time (``vectorised`` all false, every plan in ``others``), read
    back as objects and as arrays as the vectorised pass's; fifty standing characters, or a thousand
    moving, go through the vectorised pass."""
    from toolkit.planning import CharacterState, Segment
    from toolkit.planning.batch import BatchPlanner, CharacterBatch, PathTable

    planner = Planner(SOLDIER)
    run = SOLDIER.state_index("transfer:run")
    segments = [Segment(0, (2.5, 11.5), (30.5, 11.5), frozenset(), frozenset()),
                Segment(1, (30.5, 11.5), (30.5, 30.5), frozenset(), frozenset())]
    standing = CharacterState(SOLDIER.default_state, (2.5, 11.5), 90.0, 90.0, False)
    moving = CharacterState(run, (2.5, 11.5), 0.0, 0.0, True, 0.25, 0.0)

    def batch_of(states):  # type: ignore[no-untyped-def]
        return CharacterBatch.from_states(states, [0] * len(states), [0] * len(states))

    worth = BatchPlanner.worth_vectorising  # (moving, standing)
    assert not worth(3, 0) and not worth(0, 3) and not worth(400, 0) and not worth(7, 7) and not worth(4, 16)
    assert worth(0, 50) and worth(1000, 0) and worth(100, 40)
    might = BatchPlanner.might_be_worth_vectorising  # (count): were they all standing
    assert not might(1) and not might(40) and might(41) and might(1000)

    states = [moving, standing, moving]
    small = BatchPlanner(planner).plan(batch_of(states), PathTable.from_segments([segments]), cheapest=True)
    assert not small.vectorised.any() and sorted(small.others) == [0, 1, 2]
    one_by_one = [Planner(SOLDIER).plan_segment(s, segments, 0) for s in states]
    assert [(p.actions, p.end, p.cost, p.goal) for p in small.plans()] == \
        [(p.actions, p.end, p.cost, p.goal) for p in one_by_one]
    vectorised = BatchPlanner(planner).plan(batch_of(states), PathTable.from_segments([segments]))  # (always)
    assert vectorised.vectorised.all()
    got, want = small.stacks(), vectorised.stacks()
    assert got.count.tolist() == want.count.tolist()
    assert [got.end(k) for k in range(3)] == [want.end(k) for k in range(3)]
    total = int(want.count.sum())
    assert [got.action(j) for j in range(total)] == [want.action(j) for j in range(total)]


def test_the_stack_requests_of_a_frame_are_planned_as_one_batch_with_the_planners_plans():
    from toolkit.planning import CharacterState, Segment
    from toolkit.runtime import StackRequest

    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=100, stacks=BatchStackPlanner(planner))
    paths = [[(2.5, 11.5), (20.5, 11.5), (20.5, 30.5)], [(40.5, 40.5), (10.5, 40.5)], [(5.5, 5.5), (5.5, 25.5)]]
    got: dict[int, object] = {}
    expected = []
    for k, pts in enumerate(paths):
        segments = [Segment(i, pts[i], pts[i + 1], frozenset(), frozenset()) for i in range(len(pts) - 1)]
        state = CharacterState(SOLDIER.default_state, pts[0], 0.0, 0.0, False)
        expected.append(Planner(SOLDIER).plan_segment(state, segments, 0))
        scheduler.request_stack(StackRequest(k, state, segments, 0, lambda plan, k=k: got.__setitem__(k, plan),
                                             moving=False))
    stats = scheduler.run_frame()
    assert (scheduler.batches, scheduler.batched_requests, stats.batch_size, stats.jobs) == (1, 3, 3, 1)
    assert [got[k].actions for k in range(3)] == [p.actions for p in expected]  # type: ignore[attr-defined]
    assert stats.waits == [0, 0, 0] and scheduler.pending() == 0


def test_moving_stack_requests_all_go_first_and_idle_ones_only_while_the_budget_lasts():
    from toolkit.planning import CharacterState, Segment
    from toolkit.runtime import StackRequest

    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=3, stacks=BatchStackPlanner(planner))
    segments = [Segment(0, (2.5, 11.5), (30.5, 11.5), frozenset(), frozenset())]
    idle = CharacterState(SOLDIER.default_state, (2.5, 11.5), 0.0, 0.0, False)
    done: list[int] = []
    for k in range(4):  # four idle requests, then two moving ones (queued later, planned first)
        scheduler.request_stack(StackRequest(k, idle, segments, 0, lambda _p, k=k: done.append(k), moving=False))
    first = Planner(SOLDIER).plan_segment(idle, segments, 0)
    assert first.end.moving is False  # a 28 m segment alone: the stop ends it, so plan a moving one by hand
    run = SOLDIER.state_index("transfer:run")
    moving = CharacterState(run, (2.5, 11.5), 0.0, 0.0, True)
    for k in (10, 11):
        scheduler.request_stack(StackRequest(k, moving, segments, 0, lambda _p, k=k: done.append(k), moving=True))
    stats = scheduler.run_frame()
    assert done == [10, 11, 0] and stats.batch_size == 3  # 3 units: both moving, one idle
    assert stats.priorities == [Priority.MOVING_STACK, Priority.MOVING_STACK, Priority.IDLE_STACK]
    scheduler.run_frame()
    assert done == [10, 11, 0, 1, 2, 3] and scheduler.batches == 2


def test_a_sliced_job_runs_again_first_in_its_queue_and_a_slice_starts_only_when_its_estimate_fits():
    now = [0.0]  # (the order alone, each estimate trusted: miss=1, overrun_ms=0; the margin is held below)
    scheduler = Scheduler(budget_ms=4.0, clock=lambda: now[0], miss=1.0, overrun_ms=0.0)
    work = {"a": 5, "b": 1}  # slices left
    order: list[str] = []

    def slice_of(name: str):  # type: ignore[no-untyped-def]
        def run() -> bool:
            now[0] += 0.001  # 1 ms a slice
            order.append(name)
            work[name] -= 1
            return work[name] == 0
        return run

    scheduler.submit(Job(Priority.PATH, 0, slice_of("a"), cost_ms=lambda: 1.0))
    scheduler.submit(Job(Priority.PATH, 1, slice_of("b"), cost_ms=lambda: 1.0))
    stats = scheduler.run_frame()
    assert order == ["a"] * 4 and stats.spent_ms == pytest.approx(4.0) and stats.jobs == 0  # the 5th does not fit
    stats = scheduler.run_frame()
    assert order == ["a"] * 5 + ["b"] and stats.jobs == 2 and stats.waits == [1, 1]
    # a slice whose estimate exceeds what is left waits for the next frame (the frame does not overrun)
    scheduler.submit(Job(Priority.PATH, 2, lambda: (now.__setitem__(0, now[0] + 0.0035), True)[1],
                         cost_ms=lambda: 3.5))
    scheduler.submit(Job(Priority.MOVING_STACK, 3, lambda: now.__setitem__(0, now[0] + 0.001), cost_ms=lambda: 1.0))
    stats = scheduler.run_frame()
    assert stats.jobs == 1 and stats.spent_ms == pytest.approx(1.0)  # only the 1 ms job: 3.5 > 3 left
    stats = scheduler.run_frame()
    assert stats.jobs == 1 and stats.spent_ms == pytest.approx(3.5)
    # a slice larger than the whole budget still runs, alone, at the start of a frame
    scheduler.submit(Job(Priority.PATH, 4, lambda: now.__setitem__(0, now[0] + 0.006), cost_ms=lambda: 6.0))
    stats = scheduler.run_frame()
    assert stats.jobs == 1 and stats.slices == 1 and stats.spent_ms == pytest.approx(6.0)


def test_a_path_job_in_slices_finds_what_find_path_and_process_path_find():
    from toolkit.navigation import find_path, process_path
    from toolkit.runtime import PathCosts, PathJob

    options = ProcessOptions.from_tables(SOLDIER)
    for origin, goal in (((2.5, 11.5), (40.5, 40.5)), ((40.5, 40.5), (10.5, 5.5))):
        got: list = []
        job = PathJob(ARENA, lambda o=origin, g=goal: (o, g, 7), options, PathCosts(),
                      deliver=lambda path, token, got=got: got.append((path, token)), fail=pytest.fail,
                      slice_steps=3)
        slices = 1
        while not job.run():
            slices += 1
        whole = process_path(ARENA, find_path(ARENA, origin, goal), options)
        assert got[0][0].points == whole.points and got[0][0].flags == whole.flags and got[0][1] == 7
        assert job.query is not None and slices == -(-job.query.steps // 3) + 1  # search slices, then processing


def test_a_path_job_with_no_route_fails_with_the_navigation_reason():
    from toolkit.navigation import grid_level
    from toolkit.runtime import PathCosts, PathJob

    grid = np.ones((5, 9), dtype=bool)
    grid[:, 4] = False  # a wall across the level
    level = grid_level(grid)
    failed: list[str] = []
    job = PathJob(level, lambda: ((1.5, 2.5), (7.5, 2.5), -1), ProcessOptions(), PathCosts(),
                  deliver=lambda p, t: pytest.fail("no path exists"), fail=failed.append, slice_steps=2)
    while not job.run():
        pass
    assert failed == ["navigation: no route from the start to the goal on this level"]


def test_random_points_are_walkable_deterministic_and_do_not_measure_the_polygons_again():
    import random

    from toolkit.runtime import RandomPoints

    points = RandomPoints(ARENA)
    calls = []
    original = ARENA.polygon
    ARENA.polygon = lambda i: calls.append(i) or original(i)  # type: ignore[method-assign]
    try:
        one = [points.sample(random.Random(9)) for _ in range(3)]
        many = [points.sample(rng) for rng in [random.Random(2)] for _ in range(500)]
    finally:
        del ARENA.polygon
    assert calls == []
    assert one[0] == one[1] == one[2]
    assert all(ARENA.polygons_at(p) for p in many)
    # uniform over the walkable area: each half of the walkable cells gets about half the points
    xs = np.array([p[0] for p in many])
    cells = np.argwhere(ARENA.passable)[:, 1] + 0.5
    assert abs((xs < np.median(cells)).mean() - 0.5) < 0.08


def test_crowd_metrics_count_the_batches_and_the_requests_they_planned():
    m = run_crowd(SOLDIER, ARENA, agents=12, frames=120, budget_units=6, seed=2).metrics()
    assert 1 <= m["batches"] <= 120 and m["batched_requests"] >= 12  # each agent's first stack at least
    assert m["batched_requests"] > m["batches"]  # requests of a frame go together
    assert m["forced_stops"] == 0 and m["failed"] == 0


def test_the_crowd_can_plan_its_stacks_one_at_a_time_with_the_same_protocol():
    batch = run_crowd(SOLDIER, ARENA, agents=6, frames=90, budget_units=8, seed=4, keep_positions=True)
    single = run_crowd(SOLDIER, ARENA, agents=6, frames=90, budget_units=8, seed=4, stacks="sequential",
                       keep_positions=True)
    assert len(batch.positions) == 90 and len(set(batch.positions[-1])) == 6
    assert batch.positions == single.positions and batch.latencies == single.latencies  # same plans, same order
    with pytest.raises(ValueError, match="stacks must be one of"):
        run_crowd(SOLDIER, ARENA, agents=1, frames=1, budget_units=1, stacks="magic")


def test_a_slice_too_large_for_what_is_left_lets_a_smaller_one_behind_it_run_and_runs_after_three_frames():
    now = [0.0]  # (as above: each estimate trusted)
    scheduler = Scheduler(budget_ms=4.0, clock=lambda: now[0], miss=1.0, overrun_ms=0.0)
    order: list[str] = []

    def job(name: str, ms: float) -> Job:
        def run() -> None:
            now[0] += ms / 1000.0
            order.append(name)
        return Job(Priority.PATH, 0, run, cost_ms=lambda: ms)

    scheduler.submit(Job(Priority.MOVING_STACK, 9, lambda: now.__setitem__(0, now[0] + 0.002), cost_ms=lambda: 2.0))
    for name, ms in (("big", 3.0), ("small", 1.0), ("small2", 1.0)):
        scheduler.submit(job(name, ms))
    stats = scheduler.run_frame()  # 2 ms spent first: "big" does not fit, the two small ones behind it do
    assert order == ["small", "small2"] and stats.spent_ms == pytest.approx(4.0)
    for _ in range(2):  # a frame that has spent part of its budget never fits "big" (3 ms) ...
        scheduler.submit(Job(Priority.MOVING_STACK, 9, lambda: now.__setitem__(0, now[0] + 0.002),
                             cost_ms=lambda: 2.0))
        scheduler.run_frame()
    assert order == ["small", "small2"]
    scheduler.submit(Job(Priority.MOVING_STACK, 9, lambda: now.__setitem__(0, now[0] + 0.002), cost_ms=lambda: 2.0))
    stats = scheduler.run_frame()  # ... so after three frames at the head it runs anyway: one slice over
    assert order == ["small", "small2", "big"] and stats.spent_ms == pytest.approx(5.0)


def test_the_adaptive_stack_planner_gives_the_batch_plans_and_picks_the_cheaper_way():
    from toolkit.planning import CharacterState, Segment
    from toolkit.runtime import StackRequest
    from toolkit.runtime.stacks import AdaptiveStackPlanner

    planner = Planner(SOLDIER)
    adaptive = AdaptiveStackPlanner(planner)
    segments = [Segment(0, (2.5, 11.5), (30.5, 11.5), frozenset(), frozenset()),
                Segment(1, (30.5, 11.5), (30.5, 40.5), frozenset(), frozenset())]
    state = CharacterState(SOLDIER.default_state, (2.5, 11.5), 0.0, 0.0, False)
    requests = [StackRequest(k, state, segments, 0, lambda _p: None, moving=False) for k in range(3)]
    adaptive.batch.cost.fixed, adaptive.batch.cost.per_item = 5.0, 0.01  # batches look expensive
    adaptive.sequential.cost.fixed, adaptive.sequential.cost.per_item = 0.0, 0.1
    assert adaptive.estimate_ms(3) == pytest.approx(0.3)
    plans = adaptive.plan(requests)
    assert adaptive.sequential.cost.fixed + adaptive.sequential.cost.per_item != pytest.approx(0.1)  # it learned
    assert [p.actions for p in plans] == [Planner(SOLDIER).plan_segment(state, segments, 0).actions] * 3


def test_the_generated_rooms_map_is_a_deterministic_connected_moving_ai_map(tmp_path):
    import sys
    from collections import deque

    sys.path.insert(0, str(ROOT / "bench"))
    from gen_level import generate, write_map

    rows = generate(247, 167, 312)
    assert rows == generate(247, 167, 312) and rows != generate(247, 167, 313)
    write_map(tmp_path / "rooms.map", rows)
    level = load_grid_map(tmp_path / "rooms.map")
    assert level.passable.shape == (167, 247) and not level.passable[0].any() and not level.passable[:, 0].any()
    free = {(int(r), int(c)) for r, c in np.argwhere(level.passable)}
    seen, todo = {min(free)}, deque([min(free)])
    while todo:  # every walkable cell reachable from any other (4-connected)
        r, c = todo.popleft()
        for n in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if n in free and n not in seen:
                seen.add(n)
                todo.append(n)
    assert len(seen) == len(free) > 10_000


def test_a_crowd_with_a_radius_walks_the_clearance_level_and_locates_with_the_extents():
    from toolkit.navigation import Extents, clearance_level

    kept = clearance_level(ARENA, 0.45)
    result = run_crowd(SOLDIER, ARENA, agents=6, frames=90, budget_units=4, seed=2, radius=0.45,
                       extents=Extents(0.5, 0.5, 1.0), keep_positions=True)
    assert result.failed == 0 and result.rejected == 0 and result.paths > 0
    assert all(kept.polygons_at(p) for p in result.positions[0])  # the agents start off the eroded walls
    # ... and a start in a cell that the radius takes away is off the clearance level
    assert ARENA.polygons_at((3.1, 1.1)) and not kept.polygons_at((3.1, 1.1))
    with pytest.raises(ValueError, match="radius must be"):
        run_crowd(SOLDIER, ARENA, agents=2, frames=2, budget_units=4, radius=-1.0)


@pytest.mark.parametrize("retire", [False, True])
def test_batched_path_searches_deliver_what_find_path_and_process_path_find_in_queue_order(retire):
    """Path jobs sharing one ``PathSearches`` (slices of 40 expansions, at most 3 searches begun a
    slice, so that searches span slices and slices answer several): each delivered path is
    ``process_path(find_path(...))``'s, a job cancelled before its search is never begun nor
    delivered, a goal with no route fails with the navigation reason, and each slice's work is
    bounded (at most 3 searches begun). With ``retire`` (``Scheduler.retire``) the paths a slice
    finds are delivered in it, their jobs counted finished and gone from the scheduler."""
    import random

    from toolkit.navigation import find_path, grid_level, process_path
    from toolkit.runtime import PathCosts, PathJob, PathSearches, RandomPoints

    options = ProcessOptions.from_tables(SOLDIER)
    costs = PathCosts()
    scheduler = Scheduler(budget_units=2)
    searches = PathSearches(ARENA, costs, steps=40, max_queries=3, retire=scheduler.retire if retire else None)
    rng = random.Random(4)
    points = RandomPoints(ARENA)
    ends = [(points.sample(rng), points.sample(rng)) for _ in range(40)]
    got: dict[int, list] = {}
    begun: list[int] = []
    jobs = []
    for k, (o, g) in enumerate(ends):
        def ask(k: int = k, o: tuple = o, g: tuple = g) -> tuple:
            begun.append(k)
            return o, g, k
        work = PathJob(ARENA, ask, options, costs, deliver=lambda p, t: got.setdefault(t, []).append(p),
                       fail=pytest.fail, searches=searches)
        job = Job(Priority.PATH, k, work.run, cost_ms=work.cost_ms)
        work.entry = job
        scheduler.submit(job)
        jobs.append(work)
    for k in (5, 6, 30):
        scheduler.cancel(k)
    slices_before = searches.slices
    finished = slices = 0
    for _ in range(400):
        if not scheduler.pending():
            break
        before, delivered_before = len(begun), len(got)
        stats = scheduler.run_frame()
        assert len(begun) - before <= 3 * stats.slices  # at most 3 searches begun a slice
        finished += stats.jobs
        slices += stats.slices
        assert stats.jobs == len(got) - delivered_before  # (each delivered path's job counted once)
    assert not scheduler.pending() and searches.slices > slices_before
    assert finished == 37 and all(not q for q in scheduler.queues.values() if any(not j.cancelled for j in q))
    # the slices that were not batched searches process a path found by another job's slice: none with retire
    own = slices - (searches.slices - slices_before)
    assert (own == 0) == retire and own < 37
    assert sorted(got) == [k for k in range(40) if k not in (5, 6, 30)]
    assert not {5, 6, 30} & set(begun) and sorted(begun) == sorted(set(begun))
    for k, paths in got.items():
        o, g = ends[k]
        want = process_path(ARENA, find_path(ARENA, o, g), options)
        assert len(paths) == 1 and paths[0].points == want.points and paths[0].flags == want.flags
    # no route: the job fails with the reason, in its own slice
    grid = np.ones((5, 9), dtype=bool)
    grid[:, 4] = False
    walled = grid_level(grid)
    failed: list[str] = []
    lone = PathSearches(walled, PathCosts())
    job = PathJob(walled, lambda: ((1.5, 2.5), (7.5, 2.5), -1), ProcessOptions(), PathCosts(),
                  deliver=lambda p, t: pytest.fail("no path exists"), fail=failed.append, searches=lone)
    while not job.run():
        pass
    assert failed == ["navigation: no route from the start to the goal on this level"]


def test_a_crowd_searches_in_batches_and_its_paths_are_find_paths():
    """``run_crowd`` answers its agents' searches in batched slices (``PathSearches``), most of its
    paths delivered in the slice that found them, and every path delivered in it is
    ``process_path(find_path(...))``'s for the same ends, every field (the corridor and the heights,
    computed when read, too)."""
    from toolkit.navigation import ProcessOptions, find_path, process_path
    from toolkit.runtime import paths as runtime_paths

    seen: list = []
    real = runtime_paths.PathJob.finish

    def record(self, path):  # type: ignore[no-untyped-def]
        seen.append((self.level, self._located, self.raw is None, path))
        return real(self, path)

    calls = []
    slice_real = runtime_paths.PathSearches.run_slice

    def counted(self, job):  # type: ignore[no-untyped-def]
        calls.append(len(self.members))
        return slice_real(self, job)

    from toolkit.planning.model import Segment

    found_real = Agent._path_found
    kept_paths = []

    def found(self, tail, kept):  # type: ignore[no-untyped-def]
        found_real(self, tail, kept)
        kept_paths.append(kept >= 0 and self.path_job is None)
        # the segments (kept ones reused) are those of the points, made afresh
        assert self.segments == [Segment(i, self.points[i], self.points[i + 1], self.flags[i], self.flags[i + 1])
                                 for i in range(len(self.points) - 1)] or len(self.points) < 2

    mp = pytest.MonkeyPatch()
    mp.setattr(runtime_paths.PathJob, "finish", record)
    mp.setattr(runtime_paths.PathSearches, "run_slice", counted)
    mp.setattr(Agent, "_path_found", found)
    try:
        result = run_crowd(SOLDIER, ARENA, 60, 40, budget_units=6, retarget_s=0.2)
    finally:
        mp.undo()
    assert result.paths >= 60 and len(seen) >= 60
    assert len(calls) < len(seen)  # several searches a slice
    assert any(kept_paths)  # (some arrived while their agents moved: their kept segments were reused)
    assert sum(fast for _, _, fast, _ in seen) > len(seen) // 2  # (processed from the found points alone)
    options = ProcessOptions.from_tables(SOLDIER)
    for level, (a, b), _, path in seen:
        assert path == process_path(level, find_path(level, a.point, b.point), options)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=1, max_size=12),
       st.integers(0, 12), st.sampled_from([frozenset(), frozenset({"crouch"}), frozenset({"jump", "stop"})]))
def test_segment_chain_makes_the_segments_segment_makes(points, first, flag):
    from toolkit.planning.model import Segment

    flags = [flag if k % 2 else frozenset() for k in range(len(points))]
    want = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(first, len(points) - 1)]
    got = Segment.chain(points, flags, first)
    assert [tuple(g) for g in got] == [tuple(w) for w in want] and all(type(g) is Segment for g in got)


@settings(max_examples=60, deadline=None)
@given(budget=st.floats(1.0, 8.0), jobs=st.lists(st.tuples(st.floats(0.0, 1.0), st.lists(st.floats(0.0, 3.0),
                                                                                   min_size=1, max_size=4)),
                                          min_size=1, max_size=60))
def test_no_frame_ends_past_its_budget_and_overrun_while_no_slice_takes_over_miss_times_its_estimate(budget, jobs):
    """``budget``'s rule, by construction: a slice starts only when the frame's deadline allows its
    estimate, so a frame whose slices each take up to ``MISS`` times their estimates ends within
    ``OVERRUN_MS`` of its budget (jobs of 1-4 slices, estimates up to what a frame's start allows,
    each slice taking 0-3 times its estimate: the adversary's worst). Before the rule a slice started
    when its estimate fitted what was left, and a slice 3 times its estimate took the frame 2 of its
    estimates past the budget."""
    from toolkit.runtime.budget import MISS, OVERRUN_MS, startable

    now = [0.0]
    scheduler = Scheduler(budget_ms=budget, clock=lambda: now[0])
    largest = startable(budget)  # (larger ones run alone at a frame's start: the rule's stated exception)
    for k, (share, misses) in enumerate(jobs):
        estimate = share * largest
        left = list(misses)

        def run(estimate: float = estimate, left: list = left) -> bool:
            now[0] += left.pop(0) * estimate / 1000.0
            return not left
        scheduler.submit(Job(Priority.PATH, k, run, cost_ms=lambda e=estimate: e))
    for _ in range(400):
        if not scheduler.pending():
            break
        stats = scheduler.run_frame()
        assert stats.spent_ms <= budget + OVERRUN_MS + 1e-9
    assert not scheduler.pending() and MISS == 3.0


def test_a_crowd_on_a_clock_whose_work_misses_its_estimates_keeps_every_frame_within_its_budget_and_overrun(
        monkeypatch):
    """``run_crowd`` on a deterministic clock that each piece of planning work advances by a cost
    model (not wall time): an expansion 0.5 us, three times that in the first call after a stack
    request (the search's arrays out of the cache), a search begun 30 us (every 7th 90: a moving
    character's origin located), a path read back and delivered 40 us (every 5th 120), a stack
    request 100 us — each miss within ``MISS`` of the running means the runtime learns. Every frame
    ends within ``OVERRUN_MS`` of its 4 ms budget (the scheduler and the batched path slices start
    each piece only when the frame's deadline allows it, the clock read again after it), the
    budget is used, and the crowd is served: paths delivered, no moving stack waits, no forced stop."""
    from toolkit.navigation import anyangle
    from toolkit.runtime import paths as runtime_paths
    from toolkit.runtime.budget import OVERRUN_MS

    now = [0.0]
    cold = [False]
    counts = {"begin": 0, "read": 0}
    run = anyangle.QueryBatch.run

    def expand(self, steps):  # type: ignore[no-untyped-def]
        ran = run(self, steps)
        now[0] += ran * 0.5e-6 * (3.0 if cold[0] else 1.0)
        cold[0] = False
        return ran
    begin = runtime_paths.PathSearches._begin

    def begun(self, job):  # type: ignore[no-untyped-def]
        counts["begin"] += 1
        now[0] += 90e-6 if counts["begin"] % 7 == 0 else 30e-6
        return begin(self, job)
    read_back = runtime_paths.PathSearches._read_back

    def read(self, *args):  # type: ignore[no-untyped-def]
        counts["read"] += 1
        now[0] += 120e-6 if counts["read"] % 5 == 0 else 40e-6
        return read_back(self, *args)
    plan_segment = Planner.plan_segment

    def planned(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        now[0] += 100e-6
        cold[0] = True
        return plan_segment(self, *args, **kwargs)
    monkeypatch.setattr(anyangle.QueryBatch, "run", expand)
    monkeypatch.setattr(runtime_paths.PathSearches, "_begin", begun)
    monkeypatch.setattr(runtime_paths.PathSearches, "_read_back", read)
    monkeypatch.setattr(Planner, "plan_segment", planned)
    result = run_crowd(SOLDIER, ARENA, agents=300, frames=40, budget_ms=4.0, clock=lambda: now[0])
    m = result.metrics()
    assert max(result.planning_ms) <= 4.0 + OVERRUN_MS + 1e-9, max(result.planning_ms)
    assert max(result.planning_ms) > 3.9  # (the frames are full: the budget is used, not left)
    assert m["paths"] >= 300 and m["wait_frames"]["max"] == 0 and m["forced_stops"] == 0
