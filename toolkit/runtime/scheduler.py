"""A per-frame planning budget with three priorities, deferring the lowest first.

Planning is spiky and execution cheap. Work waits in three priorities; each frame the scheduler
runs the highest first (action stacks for moving characters, then for idle ones, then new
navigation paths), oldest first within a priority, and starts work only while budget is left.

- Stack requests (``StackRequest``) queued by the frame go to the ``StackPlanner`` as **one** batch
  job: every moving character's request, then as many idle ones as the planner's estimate says
  fit in the budget (the rest wait, oldest first).
- Jobs run in slices (Detour's ``updateSlicedFindPath``): ``Job.run`` does one bounded slice and
  returns False while work remains; the job stays first in its queue for the next slice, in this
  frame or a later one. A job may say what its next slice should cost (``Job.cost_ms``); the
  scheduler starts a slice only when that fits what is left, so a frame overruns its budget by at
  most what one slice took beyond its estimate (one slice). A job that returns None ran whole.

The budget is milliseconds of wall time, or — for deterministic tests — work units that jobs and
stack requests declare.
"""

from __future__ import annotations

import itertools
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum

from .stacks import StackPlanner, StackRequest


class Priority(IntEnum):
    PATH = 0
    """A new navigation path (lowest: deferred first)."""
    IDLE_STACK = 1
    """An action stack for a standing character."""
    MOVING_STACK = 2
    """An action stack for a moving character (highest)."""


@dataclass(eq=False)
class Job:
    priority: Priority
    agent: int
    run: Callable[[], bool | None]
    """One slice of the work: False while more remains (then it is run again), True or None when done."""
    units: float = 1.0
    """Declared cost of a slice in work units (used when the budget is in units)."""
    submitted: int = 0
    label: str = ""
    cost_ms: Callable[[], float] | None = None
    """What the next slice is expected to take (ms); a slice is started only when it fits."""
    slices: int = 0
    waited: int = 0
    """Frames this job has been at the head of its queue without a slice run."""
    ran_frame: int = -1
    cancelled: bool = False


LOOK_PAST = 8
"""How far into a queue the scheduler looks for a job whose next slice fits what is left."""
FORCE_AFTER = 3
"""Frames the head of a queue may wait for its slice to fit; then it runs even if it does not."""
STACK_UNITS = 1.0
"""Work units of one stack request (when the budget is in units)."""


@dataclass
class FrameStats:
    frame: int
    spent_ms: float
    spent_units: float
    jobs: int
    """Jobs finished this frame (a batch of stacks counts as one)."""
    deferred: int
    waits: list[int] = field(default_factory=list)
    """Frames each job or stack request finished this frame had waited (by priority order)."""
    priorities: list[Priority] = field(default_factory=list)
    last_job_ms: float = 0.0
    """How long the last slice of the frame took: the overrun may not exceed it."""
    slices: int = 0
    batch_size: int = 0
    """Stack requests planned this frame (in one batch)."""
    over_estimate_ms: float = 0.0
    """How much the slice that overran the budget took beyond its own estimate (0 if none overran)."""


def _priority(entry: Job | StackRequest) -> Priority:
    if isinstance(entry, StackRequest):
        return Priority.MOVING_STACK if entry.moving else Priority.IDLE_STACK
    return entry.priority


class Scheduler:
    def __init__(self, budget_ms: float | None = None, budget_units: float | None = None,
                 clock: Callable[[], float] = time.perf_counter, stacks: StackPlanner | None = None) -> None:
        if (budget_ms is None) == (budget_units is None):
            raise ValueError("give a budget in milliseconds or in work units (one of them)")
        if (budget_ms is not None and budget_ms <= 0) or (budget_units is not None and budget_units <= 0):
            raise ValueError("the budget must be positive")
        self.budget_ms = budget_ms
        self.budget_units = budget_units
        self.clock = clock
        self.stacks = stacks
        self.queues: dict[Priority, deque[Job]] = {p: deque() for p in Priority}
        self.requests: dict[Priority, deque[StackRequest]] = {Priority.MOVING_STACK: deque(),
                                                              Priority.IDLE_STACK: deque()}
        self._live: dict[int, list[Job | StackRequest]] = {}
        """Each agent's queued work that is not cancelled."""
        self.frame = 0
        self.batches = 0
        self.batched_requests = 0

    # -- submitting --------------------------------------------------------------------------------
    def submit(self, job: Job) -> None:
        job.submitted = self.frame
        job.cancelled = False
        self.queues[job.priority].append(job)
        self._live.setdefault(job.agent, []).append(job)

    def request_stack(self, request: StackRequest) -> None:
        """Queue a stack request for the next batch (needs a ``StackPlanner``)."""
        if self.stacks is None:
            raise ValueError("this scheduler has no stack planner")
        request.submitted = self.frame
        self.requests[_priority(request)].append(request)
        self._live.setdefault(request.agent, []).append(request)

    def cancel(self, agent: int, priority: Priority | None = None) -> int:
        """Drop an agent's queued jobs and stack requests (all, or of one priority); how many. (They
        are marked and skipped when their queue reaches them: a cancel costs what the agent has
        queued, not what everyone has.)"""
        live = self._live.get(agent)
        if not live:
            return 0
        keep = []
        for entry in live:
            if priority is None or _priority(entry) == priority:
                entry.cancelled = True
            else:
                keep.append(entry)
        dropped = len(live) - len(keep)
        if keep:
            self._live[agent] = keep
        else:
            del self._live[agent]
        return dropped

    def _done(self, entry: Job | StackRequest) -> None:
        live = self._live.get(entry.agent)
        if live is not None:
            live.remove(entry)
            if not live:
                del self._live[entry.agent]

    def pending(self, agent: int | None = None) -> int:
        if agent is not None:
            return len(self._live.get(agent, ()))
        return sum(len(v) for v in self._live.values())

    # -- a frame -----------------------------------------------------------------------------------
    def run_frame(self) -> FrameStats:
        """Run work for one frame within the budget; the rest waits for later frames."""
        start = self.clock()
        stats = FrameStats(self.frame, 0.0, 0.0, 0, 0)
        spent_units = 0.0

        def left_ms() -> float:
            return self.budget_ms - (self.clock() - start) * 1000.0 if self.budget_ms is not None else 0.0

        def fits(estimate_ms: float, units: float) -> bool:
            if self.budget_units is not None:
                return spent_units < self.budget_units
            left = left_ms()
            return left > 0.0 and (estimate_ms <= left or stats.slices == 0)

        def ran(admitted: float, estimate_ms: float, units: float) -> None:
            nonlocal spent_units
            ended = self.clock()
            stats.last_job_ms = (ended - admitted) * 1000.0
            stats.spent_ms = (ended - start) * 1000.0  # planning time: up to the end of the last slice
            spent_units += units
            stats.slices += 1
            if self.budget_ms is not None and stats.spent_ms > self.budget_ms:
                stats.over_estimate_ms = max(stats.over_estimate_ms, stats.last_job_ms - estimate_ms)

        self._run_stacks(stats, fits, ran)
        for priority in sorted(Priority, reverse=True):
            queue = self.queues[priority]
            while queue:
                if queue[0].cancelled:
                    queue.popleft()
                    continue
                if self.budget_units is not None and spent_units >= self.budget_units:
                    break
                if self.budget_ms is not None and left_ms() <= 0.0:
                    break
                pick = self._next_fitting(queue, fits)
                if pick is None:
                    break
                job = queue[pick]
                estimate = job.cost_ms() if job.cost_ms is not None else 0.0
                admitted = self.clock()  # a slice's cost runs from the check that let it in
                finished = job.run() is not False
                job.slices += 1
                job.waited, job.ran_frame = 0, self.frame
                ran(admitted, estimate, job.units)
                if finished:
                    del queue[pick]
                    self._done(job)
                    stats.jobs += 1
                    stats.waits.append(self.frame - job.submitted)
                    stats.priorities.append(priority)
            else:
                continue
            break  # out of budget: lower priorities wait too
        for queue in self.queues.values():
            if queue and queue[0].ran_frame != self.frame:
                queue[0].waited += 1
        stats.spent_units = spent_units
        stats.deferred = self.pending()
        self.frame += 1
        return stats

    @staticmethod
    def _next_fitting(queue: deque[Job], fits: Callable[[float, float], bool]) -> int | None:
        """The first of the queue's first ``LOOK_PAST`` jobs whose next slice fits; the head of the
        queue when it has waited ``FORCE_AFTER`` frames (then it runs, alone if need be)."""
        head = queue[0]
        if head.waited >= FORCE_AFTER:
            return 0
        for k, job in enumerate(itertools.islice(queue, LOOK_PAST)):
            if not job.cancelled and fits(job.cost_ms() if job.cost_ms is not None else 0.0, job.units):
                return k
        return None

    def _run_stacks(self, stats: FrameStats, fits: Callable[[float, float], bool],
                    ran: Callable[[float, float, float], None]) -> None:
        """The frame's stack requests as one batch: every moving one, then idle ones while they fit."""
        if self.stacks is None:
            return
        for q in self.requests.values():
            while q and q[0].cancelled:
                q.popleft()
        moving, idle = self.requests[Priority.MOVING_STACK], self.requests[Priority.IDLE_STACK]
        if not moving and not idle:
            return
        chosen = [r for r in moving if not r.cancelled]
        count = len(chosen)
        units_left = (self.budget_units - STACK_UNITS * count) if self.budget_units is not None else 0.0
        taken_idle = 0
        for r in idle:
            if r.cancelled:
                taken_idle += 1
                continue
            if self.budget_units is not None:
                if units_left < STACK_UNITS and chosen:
                    break
                units_left -= STACK_UNITS
            elif chosen and not fits(self.stacks.estimate_ms(len(chosen) + 1), 0.0):
                break
            chosen.append(r)
            taken_idle += 1
        if not chosen:
            return
        estimate = self.stacks.estimate_ms(len(chosen))
        admitted = self.clock()
        plans = self.stacks.plan(chosen)
        moving.clear()
        for _ in range(taken_idle):
            idle.popleft()
        for r in chosen:
            self._done(r)
        for r, plan in zip(chosen, plans, strict=True):
            r.deliver(plan)
            stats.waits.append(self.frame - r.submitted)
            stats.priorities.append(Priority.MOVING_STACK if r.moving else Priority.IDLE_STACK)
        ran(admitted, estimate, STACK_UNITS * len(chosen))
        stats.jobs += 1
        stats.batch_size = len(chosen)
        self.batches += 1
        self.batched_requests += len(chosen)
