"""A per-frame planning budget: moving characters' stacks first, then the oldest of the rest.

Planning is spiky and execution cheap. Each frame the scheduler runs, while budget is left:

1. every action stack of a **moving** character (``Priority.MOVING_STACK``): these never wait —
   a late one makes its character stop on the spot;
2. then paths (``Priority.PATH``) and idle characters' stacks (``Priority.IDLE_STACK``) **oldest
   first**, by the frame each was queued, a path first when both were queued in the same frame
   (``Scheduler.path_first``). Neither kind starves the other: whatever is queued later waits
   for what was queued earlier. A standing character without a path cannot move, and one with a
   path but no stack cannot either; the path goes first on a tie because each delivered path
   brings a stack request (so when 2,000 characters ask at once, their paths arrive first and
   then their stacks, instead of each path waiting for all the stacks of the paths before it).

- Stack requests (``StackRequest``) go to the ``StackPlanner`` in batches: the frame's first
  batch holds every moving character's request and the idle ones older than every queued path,
  while the planner's estimate says they fit; after the paths, a second batch takes any moving
  request a delivered path made (whatever is left) and the idle ones left while budget remains
  (the rest wait, oldest first).
- Jobs run in slices (Detour's ``updateSlicedFindPath``): ``Job.run`` does one bounded slice and
  returns False while work remains; the job stays first in its queue for the next slice, in this
  frame or a later one. A job may say what its next slice should cost (``Job.cost_ms``); the
  scheduler reads the clock after every slice and starts one only when the frame's ``Deadline``
  allows its estimate (``budget``: it fits what is left, and ``MISS`` times it fits what is left and
  ``OVERRUN_MS``), so no frame ends more than ``OVERRUN_MS`` past its budget unless a slice takes more
  than ``MISS`` times its estimate. A job that returns None ran whole. A sliced job that checks the
  deadline itself (``Scheduler.deadline``: a path search's slice, piece by piece) says what its first
  piece costs.

The budget is milliseconds of wall time, or — for deterministic tests — work units that jobs and
stack requests declare.
"""

from __future__ import annotations

import itertools
import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum

from ..planning import SegmentPlan
from .budget import MISS, OVERRUN_MS, Deadline
from .stacks import StackPlanner, StackRequest


class Priority(IntEnum):
    PATH = 0
    """A new navigation path (served oldest first with idle stacks; first on a tie)."""
    IDLE_STACK = 1
    """An action stack for a standing character (served oldest first with paths)."""
    MOVING_STACK = 2
    """An action stack for a moving character (highest: never waits for the others)."""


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
CHOOSING_MS = 0.05
"""What choosing a stack batch may take before it is planned (its capacity is read for what will be
left then: a planner that checks the budget again, e.g. before a vectorised pass, still finds it fits)."""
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
    """Stack requests planned this frame (in its batches: at most two)."""
    over_estimate_ms: float = 0.0
    """How much the slice that overran the budget took beyond its own estimate (0 if none overran)."""


def _priority(entry: Job | StackRequest) -> Priority:
    if isinstance(entry, StackRequest):
        return Priority.MOVING_STACK if entry.moving else Priority.IDLE_STACK
    return entry.priority


class Scheduler:
    def __init__(self, budget_ms: float | None = None, budget_units: float | None = None,
                 clock: Callable[[], float] = time.perf_counter, stacks: StackPlanner | None = None,
                 overrun_ms: float = OVERRUN_MS, miss: float = MISS) -> None:
        if (budget_ms is None) == (budget_units is None):
            raise ValueError("give a budget in milliseconds or in work units (one of them)")
        if (budget_ms is not None and budget_ms <= 0) or (budget_units is not None and budget_units <= 0):
            raise ValueError("the budget must be positive")
        self.budget_ms = budget_ms
        self.budget_units = budget_units
        self.clock = clock
        self.stacks = stacks
        self.overrun_ms, self.miss = overrun_ms, miss
        """The frame's ``Deadline`` rule (``budget``): what a frame may take past its budget when no slice
        takes more than ``miss`` times its estimate (``miss=1, overrun_ms=0``: a slice starts when its
        estimate fits what is left, and a frame overruns by what one slice took beyond it)."""
        self.queues: dict[Priority, deque[Job]] = {p: deque() for p in Priority}
        self.requests: dict[Priority, deque[StackRequest]] = {Priority.MOVING_STACK: deque(),
                                                              Priority.IDLE_STACK: deque()}
        self._live: dict[int, list[Job | StackRequest]] = {}
        """Each agent's queued work that is not cancelled."""
        self._count = 0
        """How many entries ``_live`` holds (``pending()`` without walking every agent)."""
        self.deadline: Deadline | None = None
        """The frame's deadline (``budget.Deadline``; None with a budget in work units): a slice that
        sizes its work piece by piece (``PathSearches``) reads it."""
        self._retired: list[Job] = []
        """Jobs finished by another job's slice since the frame began (``retire``)."""
        self.frame = 0
        self.batches = 0
        self.batched_requests = 0

    # -- submitting --------------------------------------------------------------------------------
    def submit(self, job: Job) -> None:
        job.submitted = self.frame
        job.cancelled = False
        self.queues[job.priority].append(job)
        self._live.setdefault(job.agent, []).append(job)
        self._count += 1

    def request_stack(self, request: StackRequest) -> None:
        """Queue a stack request for the next batch (needs a ``StackPlanner``)."""
        if self.stacks is None:
            raise ValueError("this scheduler has no stack planner")
        request.submitted = self.frame
        self.requests[_priority(request)].append(request)
        self._live.setdefault(request.agent, []).append(request)
        self._count += 1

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
        self._count -= dropped
        if keep:
            self._live[agent] = keep
        else:
            del self._live[agent]
        return dropped

    def retire(self, job: Job) -> None:
        """Finish a queued job whose work a slice of another job did (a batched path slice found and
        delivered its path): it leaves its queue unrun, skipped as a cancelled one is, and counts as a
        job finished this frame."""
        if job.cancelled:
            return
        job.cancelled = True
        self._done(job)
        self._retired.append(job)

    def _done(self, entry: Job | StackRequest) -> None:
        live = self._live.get(entry.agent)
        if live is not None:
            live.remove(entry)
            self._count -= 1
            if not live:
                del self._live[entry.agent]

    def pending(self, agent: int | None = None) -> int:
        """Queued work not cancelled: an agent's, or everyone's."""
        if agent is not None:
            return len(self._live.get(agent, ()))
        return self._count

    # -- a frame -----------------------------------------------------------------------------------
    def run_frame(self) -> FrameStats:
        """Run work for one frame within the budget; the rest waits for later frames."""
        start = self.clock()
        stats = FrameStats(self.frame, 0.0, 0.0, 0, 0)
        spent_units = 0.0
        deadline = self.deadline = (Deadline(self.clock, start, self.budget_ms, self.overrun_ms, self.miss)
                                    if self.budget_ms is not None else None)

        last = [start]
        """When the last slice ended (a slice's check reads it: one clock reading a slice)."""

        def left_ms() -> float:
            return self.budget_ms - (self.clock() - start) * 1000.0 if self.budget_ms is not None else 0.0

        def ran(admitted: float, estimate_ms: float, units: float) -> None:
            nonlocal spent_units
            ended = last[0] = self.clock()
            stats.last_job_ms = (ended - admitted) * 1000.0
            stats.spent_ms = (ended - start) * 1000.0  # planning time: up to the end of the last slice
            spent_units += units
            stats.slices += 1
            if self.budget_ms is not None and stats.spent_ms > self.budget_ms:
                stats.over_estimate_ms = max(stats.over_estimate_ms, stats.last_job_ms - estimate_ms)

        def serve(choose: Callable[[], deque[Job] | None]) -> bool:
            """Run slices from the queue ``choose()`` names while they fit; False when the budget (or
            a slice that does not fit) stopped it, True when there was nothing left to run."""
            while True:
                queue = choose()
                if queue is None:
                    return True
                if deadline is None:
                    if spent_units >= (self.budget_units or 0.0):
                        return False
                    startable = math.inf
                else:  # (the clock as the last slice ended: one reading a slice)
                    if deadline.left_ms(last[0]) <= 0.0:
                        return False
                    startable = deadline.startable_ms(last[0])
                pick = self._next_fitting(queue, startable, alone=stats.slices == 0)
                if pick is None:
                    return False
                k, estimate = pick
                job = queue[k]
                admitted = last[0]  # a slice's cost runs from the check that let it in
                finished = job.run() is not False
                job.slices += 1
                job.waited, job.ran_frame = 0, self.frame
                ran(admitted, estimate, job.units)
                if finished:
                    del queue[k]
                    self._done(job)
                    stats.jobs += 1
                    stats.waits.append(self.frame - job.submitted)
                    stats.priorities.append(job.priority)

        path_since = self._oldest(Priority.PATH)
        self._run_stacks(stats, left_ms, ran, idle_before=path_since)
        if serve(lambda: self._head(Priority.MOVING_STACK)):
            serve(self._older_of_idle_and_path)
        # what the paths left of the budget: the idle stacks queued after them (and any moving request
        # a delivered path made this frame), while they fit
        self._run_stacks(stats, left_ms, ran, idle_before=None, units_spent=spent_units)
        for queue in self.queues.values():
            if queue and queue[0].ran_frame != self.frame:
                queue[0].waited += 1
        for job in self._retired:
            stats.jobs += 1
            stats.waits.append(self.frame - job.submitted)
            stats.priorities.append(job.priority)
        self._retired.clear()
        stats.spent_units = spent_units
        stats.deferred = self.pending()
        self.frame += 1
        return stats

    @staticmethod
    def path_first(path_queued: int, idle_queued: int) -> bool:
        """Whether a path queued in frame ``path_queued`` runs before an idle character's stack queued
        in frame ``idle_queued``: the older first, the path on a tie (the one rule between the two)."""
        return path_queued <= idle_queued

    def _head(self, priority: Priority) -> deque[Job] | None:
        """The queue of ``priority`` with its cancelled head jobs dropped; None when it is empty."""
        queue = self.queues[priority]
        while queue and queue[0].cancelled:
            queue.popleft()
        return queue if queue else None

    def _oldest(self, priority: Priority) -> int | None:
        """The frame the oldest live job of ``priority`` was queued (None: none queued)."""
        queue = self._head(priority)
        return queue[0].submitted if queue is not None else None

    def _older_of_idle_and_path(self) -> deque[Job] | None:
        """Of the idle-stack and the path job queues, the one whose head was queued first
        (``path_first``); None when both are empty."""
        idle, path = self._head(Priority.IDLE_STACK), self._head(Priority.PATH)
        if idle is None or path is None:
            return idle if path is None else path
        return path if self.path_first(path[0].submitted, idle[0].submitted) else idle

    def _forced_ms(self) -> float:
        """The estimate of the slices due to run this frame whatever is left (a queue's head that has
        waited ``FORCE_AFTER`` frames, ``_next_fitting``): the idle stacks of a batch leave room for
        them, so that the frame does not overrun by a forced slice after a full batch."""
        total = 0.0
        for priority in (Priority.PATH, Priority.IDLE_STACK):
            queue = self._head(priority)
            if queue is not None and queue[0].waited >= FORCE_AFTER and queue[0].cost_ms is not None:
                total += queue[0].cost_ms()
        return total

    @staticmethod
    def _next_fitting(queue: deque[Job], startable_ms: float, alone: bool) -> tuple[int, float] | None:
        """The first of the queue's first ``LOOK_PAST`` jobs whose next slice's estimate is within
        ``startable_ms`` (what the frame's ``Deadline`` lets start; any,
        when it would run ``alone`` in the frame), with that slice's estimate; the head of the
        queue when it has waited ``FORCE_AFTER`` frames (then it runs, alone if need be)."""
        head = queue[0]
        if head.waited >= FORCE_AFTER:
            return 0, head.cost_ms() if head.cost_ms is not None else 0.0
        for k, job in enumerate(itertools.islice(queue, LOOK_PAST)):
            if job.cancelled:
                continue
            estimate = job.cost_ms() if job.cost_ms is not None else 0.0
            if estimate <= startable_ms or alone:
                return k, estimate
        return None

    def _run_stacks(self, stats: FrameStats, left_ms: Callable[[], float],
                    ran: Callable[[float, float, float], None], idle_before: int | None,
                    units_spent: float | None = None) -> None:
        """One batch of stack requests: every moving one, fitting or not (they never wait: in the
        second batch those a delivered path made during the frame), then idle ones while they fit.
        The frame's first batch (``units_spent`` None) takes, with ``idle_before`` (the frame the
        oldest queued path was queued), only the idle ones that go before that path
        (``path_first``); the second, after the paths (``units_spent``: the work units spent so far),
        the idle ones left while they fit what is left. A planner that plans one request at a time
        stops when the budget is spent (``StackPlanner.plan``): the requests it did not reach stay
        first in their queues."""
        if self.stacks is None:
            return
        moving, idle = self.requests[Priority.MOVING_STACK], self.requests[Priority.IDLE_STACK]
        for q in (moving, idle):
            while q and q[0].cancelled:
                q.popleft()
        if not moving and not idle:
            return
        second = units_spent is not None
        # (nothing runs while the batch is chosen: what is left, and so how many fit, is read once)
        capacity = (self.stacks.capacity(left_ms() - CHOOSING_MS - self._forced_ms())
                    if self.budget_ms is not None else 0)
        units_left = self.budget_units - (units_spent or 0.0) if self.budget_units is not None else 0.0
        chosen: list[StackRequest] = []
        must = 0
        """The first ``must`` chosen are planned whatever the budget (moving characters' stacks)."""
        for priority, queue in ((Priority.MOVING_STACK, moving), (Priority.IDLE_STACK, idle)):
            for r in queue:
                if r.cancelled:
                    continue
                if priority is Priority.MOVING_STACK:  # moving ones never wait
                    must += 1
                else:
                    if priority is Priority.IDLE_STACK and idle_before is not None and \
                            self.path_first(idle_before, r.submitted):
                        break  # this one and those after it were queued after the oldest path
                    if self.budget_units is not None:
                        if units_left < STACK_UNITS and (chosen or second):
                            break
                    elif (chosen or second) and len(chosen) >= capacity:
                        break  # (the first request of an empty frame goes alone even if it does not fit)
                units_left -= STACK_UNITS
                chosen.append(r)
            else:
                continue
            break  # a request that does not fit: the ones after it wait too
        if not chosen:
            return
        estimate = self.stacks.estimate_ms(len(chosen))
        admitted = self.clock()
        delivered = [0]

        def deliver(k: int, plan: SegmentPlan) -> None:  # (as each is made: inside the budget's checks)
            r = chosen[k]
            r.deliver(plan)
            stats.waits.append(self.frame - r.submitted)
            stats.priorities.append(Priority.MOVING_STACK if r.moving else Priority.IDLE_STACK)
            delivered[0] = k + 1

        plans = self.stacks.plan(chosen, left_ms if self.budget_ms is not None else None, keep=must,
                                 deliver=deliver)
        for k in range(delivered[0], len(plans)):  # (a planner that hands them back only at the end)
            deliver(k, plans[k])
        planned = chosen[:len(plans)]  # (a prefix of the chosen: of the moving queue, then of the idle one)
        done = {id(r) for r in planned}
        for q in (moving, idle):
            while q and (q[0].cancelled or id(q[0]) in done):
                q.popleft()
        for r in planned:
            self._done(r)
        ran(admitted, estimate, STACK_UNITS * len(planned))
        stats.jobs += 1
        stats.batch_size += len(planned)
        self.batches += 1
        self.batched_requests += len(planned)
