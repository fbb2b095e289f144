"""Action-stack requests and the planners that answer them many at a time.

An agent that needs its next segment's stack files a ``StackRequest``; the scheduler gathers the
requests queued in a frame and hands them to its ``StackPlanner`` as one job. ``BatchStackPlanner``
answers them with the batch driver (``toolkit.planning.batch``: one numpy pass over all the
characters, the same plans as one at a time), keeping one ``BatchPlanner`` per ``Planner``;
``SequentialStackPlanner`` plans them one at a time (for comparison and for tiny crowds), and
``AdaptiveStackPlanner`` picks, batch by batch, whichever is predicted cheaper. Each says
in advance what a batch of n requests will cost (a line fitted to what the last batches took), so
that the scheduler only starts a batch that fits what is left of the frame's budget.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from ..planning import CharacterState, Planner, Segment, SegmentPlan
from ..planning.batch import BatchPlanner, CharacterBatch, PathTable
from .budget import MISS, startable


@dataclass(eq=False)
class StackRequest:
    """Plan segment ``index`` of ``segments`` from ``state``; ``deliver`` gets the plan."""

    agent: int
    state: CharacterState
    segments: list[Segment]
    index: int
    deliver: Callable[[SegmentPlan], None]
    moving: bool
    submitted: int = 0
    cancelled: bool = False
    prepare: Callable[[], None] | None = None
    """What fills ``segments`` (in place) before the request is planned: an agent hands over a new
    path's segments unbuilt (``Agent``: the burst of a crowd's new paths does not build the segments
    of characters whose first stack waits behind those paths). ``path()`` calls it."""

    def path(self) -> list[Segment]:
        """``segments``, filled (``prepare``) — what a stack planner plans from."""
        if self.prepare is not None:
            self.prepare()
            self.prepare = None
        return self.segments


class StackPlanner(Protocol):
    """What the scheduler calls to plan the stack requests of a frame."""

    def plan(self, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None = None,
             keep: int = 0, deliver: Callable[[int, SegmentPlan], None] | None = None) -> list[SegmentPlan]:
        """The plans, in the order of ``requests``: all of them, or — when ``left_ms`` (what is
        left of the frame's budget) is given and the requests are planned one at a time — those of
        a prefix: planning stops before a request past the first ``keep`` (and past the first)
        when what is left is less than one request may cost (``ONE_REQUEST_TAIL``). ``deliver``
        (given the request's index and its plan) is called for each plan as soon as it is made —
        one at a time, before what is left is read for the next — so that handing the plans to
        their characters is inside the budget's checks and in the costs learned."""
        ...

    def estimate_ms(self, count: int) -> float:
        """What planning ``count`` requests together is expected to take."""
        ...

    def capacity(self, left_ms: float) -> int:
        """The most requests a batch is expected to plan within ``left_ms`` (the largest count
        whose ``estimate_ms`` fits: not always the first that does not fit minus one, when a
        larger batch goes a cheaper way)."""
        ...


@dataclass
class CostLine:
    """``fixed + per_item * n`` milliseconds, fitted by least squares to recent batches (older ones
    weigh less: each new observation scales the old by ``decay``)."""

    fixed: float
    per_item: float
    decay: float = 0.97
    _sums: list[float] = field(default_factory=lambda: [0.0] * 5)  # w, wn, wnn, wy, wny
    mean_item: float = -1.0
    """What one item has taken on average (ms / count of each batch, a running mean): the size of
    one request whatever the fit's split into fixed and per item (a least-squares slope over noisy
    batches can come out small, with the cost in ``fixed``). Starts at ``predict(1)``."""

    def __post_init__(self) -> None:
        if self.mean_item < 0.0:
            self.mean_item = self.predict(1)

    def observe(self, count: int, ms: float) -> None:
        # A slice the machine interrupted (another process ran) says nothing about the work: an
        # observation counts at most three times what was expected (and 0.05 ms).
        ms = min(ms, 3.0 * max(self.predict(count), 0.05))
        if count > 0:
            self.mean_item += 0.05 * (ms / count - self.mean_item)
        s = self._sums
        d = self.decay
        for k, v in enumerate((1.0, count, count * count, ms, count * ms)):
            s[k] = s[k] * d + v
        w, wn, wnn, wy, wny = s
        det = w * wnn - wn * wn
        if w < 3.0 or det <= 1e-9 * max(w * wnn, 1.0):  # too few batches, or all of one size
            scale = (wy / w) / max(self.predict(int(round(wn / w))), 1e-9)
            self.fixed *= scale
            self.per_item *= scale
            return
        per = (w * wny - wn * wy) / det
        fixed = (wy - per * wn) / w
        self.per_item = max(per, 0.0)
        self.fixed = max(fixed, 0.0)

    def predict(self, count: int) -> float:
        return self.fixed + self.per_item * count

    def capacity(self, ms: float, tail: float = 1.0) -> int:
        """The largest count the line predicts within ``ms`` (0 when not even one), with ``tail - 1``
        mean items more left at the end (``ONE_REQUEST_TAIL``: the reserve a request planned one at
        a time needs left before it starts)."""
        ms -= (tail - 1.0) * self.mean_item
        if self.per_item <= 0.0:
            return 1_000_000 if ms >= self.fixed else 0
        return max(int((ms - self.fixed) / self.per_item), 0)


ONE_REQUEST_TAIL = 4.0
"""One request may take this many times the mean cost of a request: planned one at a time, a
batch stops before a request when less than that is left (in the 2,000-agent crowd a standing
character's request took 0.17 ms on average, p50 0.12, p99 0.64, max 1.16; a moving one's 0.09,
p99 0.28), so that the end of a frame goes to slices whose cost is known better (paths). At least
``budget.MISS``: a request started is one the frame's ``Deadline`` allows (what is left is at least
``MISS`` times its estimate, the mean request)."""
assert ONE_REQUEST_TAIL >= MISS


def one_at_a_time(planner: Planner, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None,
                  keep: int, item_ms: float,
                  deliver: Callable[[int, SegmentPlan], None] | None = None) -> list[SegmentPlan]:
    """``Planner.plan_segment`` for each request in turn (each plan delivered before the next, with
    ``deliver``), stopping (``StackPlanner.plan``) before a request past the first ``keep`` when
    less than ``ONE_REQUEST_TAIL * item_ms`` (the mean request, ``CostLine.mean_item``) is left."""
    plans = []
    reserve = ONE_REQUEST_TAIL * item_ms
    for k, r in enumerate(requests):
        if left_ms is not None and k >= max(keep, 1) and left_ms() < reserve:
            break
        plan = planner.plan_segment(r.state, r.path(), r.index)
        plans.append(plan)
        if deliver is not None:
            deliver(k, plan)
    return plans


VECTOR_SPREAD = 0.15
"""How far above its fitted line a vectorised batch may run (in the crowd: a median of 3.51 ms and a
maximum of 4.05 for 60 standing requests)."""


class BatchStackPlanner:
    """The batch driver behind the protocol: one ``BatchPlanner`` for the planner, kept. ``clock``
    is what its costs are measured by: the scheduler's (``Scheduler.clock``), so that its estimates
    are in the budget's own time (CPU time, when the budget is CPU time)."""

    def __init__(self, planner: Planner, clock: Callable[[], float] = time.perf_counter) -> None:
        self.planner = planner
        self.clock = clock
        self.batcher = BatchPlanner(planner)
        self.cost = CostLine(fixed=0.0, per_item=0.06)
        """What a batch planned one at a time costs (too few to repay the vectorised pass)."""
        self.vector_cost = CostLine(fixed=1.5, per_item=0.06)
        """What a batch through the vectorised pass costs (the prior: the 2,000-agent crowd's
        standing requests, CPU time, 55 in 4.6 ms inside the crowd; 41 in 2.8, 60 in 3.5, 100 in 5.0,
        200 in 8.0 ms taken out of it and planned again, warm). At a 4 ms budget no batch that may
        vectorise (over 40) fits: the crowd plans one at a time, stopping when the budget is spent."""

    def vector_ms(self, count: int) -> float:
        """What a vectorised batch of ``count`` may take: its line and ``VECTOR_SPREAD`` above (it
        plans all or nothing, so its estimate must hold for the batch, not on average)."""
        return self.vector_cost.predict(count) * (1.0 + VECTOR_SPREAD)

    def plan(self, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None = None,
             keep: int = 0, deliver: Callable[[int, SegmentPlan], None] | None = None) -> list[SegmentPlan]:
        if not requests:
            return []
        start = self.clock()
        n = len(requests)
        vectorise = False
        if BatchPlanner.might_be_worth_vectorising(n):  # (else not even worth counting)
            moving = sum(1 for r in requests if r.state.moving)
            # worth it, and within what is left of the budget (else one at a time, stopping in time)
            vectorise = BatchPlanner.worth_vectorising(moving, n - moving) and \
                (left_ms is None or keep >= n or self.vector_ms(n) <= startable(left_ms()))
        if not vectorise:
            # too few to repay the vectorised pass: the batch driver would plan them one at a time
            # (``BatchPlanner.plan``); without building its arrays first
            plans = one_at_a_time(self.planner, requests, left_ms, keep, self.cost.mean_item, deliver)
            self.cost.observe(len(plans), (self.clock() - start) * 1000.0)
            return plans
        paths: list[list[Segment]] = []
        seen: dict[int, int] = {}
        ids = []
        for r in requests:
            segments = r.path()
            key = id(segments)
            if key not in seen:
                seen[key] = len(paths)
                paths.append(segments)
            ids.append(seen[key])
        table = PathTable.from_segments(paths)
        chars = CharacterBatch.from_states([r.state for r in requests], ids, [r.index for r in requests])
        result = self.batcher.plan(chars, table)
        plans = result.plans()
        if deliver is not None:
            for k, plan in enumerate(plans):
                deliver(k, plan)
        self.vector_cost.observe(len(requests), (self.clock() - start) * 1000.0)
        return plans

    def estimate_ms(self, count: int) -> float:
        """One at a time's line; for a batch that may go through the vectorised pass the smaller of
        that and ``vector_ms`` (``plan`` vectorises only a batch whose ``vector_ms`` the frame's
        deadline allows, ``budget.startable``; one at a time stops when the budget is spent)."""
        one = self.cost.predict(count)
        return min(one, self.vector_ms(count)) if BatchPlanner.might_be_worth_vectorising(count) else one

    def capacity(self, left_ms: float) -> int:
        one = self.cost.capacity(left_ms, ONE_REQUEST_TAIL)
        vector = self.vector_cost.capacity(startable(left_ms) / (1.0 + VECTOR_SPREAD))
        return max(one, vector) if BatchPlanner.might_be_worth_vectorising(vector) else one


class SequentialStackPlanner:
    """The same protocol, planned one request at a time by ``Planner.plan_segment`` (``clock`` as
    ``BatchStackPlanner``'s)."""

    def __init__(self, planner: Planner, clock: Callable[[], float] = time.perf_counter) -> None:
        self.planner = planner
        self.clock = clock
        self.cost = CostLine(fixed=0.0, per_item=0.06)
        planner.stop_foot_grids()  # before the first frame, not inside one (the batch driver's are built with it)

    def plan(self, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None = None,
             keep: int = 0, deliver: Callable[[int, SegmentPlan], None] | None = None) -> list[SegmentPlan]:
        start = self.clock()
        plans = one_at_a_time(self.planner, requests, left_ms, keep, self.cost.mean_item, deliver)
        if plans:
            self.cost.observe(len(plans), (self.clock() - start) * 1000.0)
        return plans

    def estimate_ms(self, count: int) -> float:
        return self.cost.predict(count)

    def capacity(self, left_ms: float) -> int:
        return self.cost.capacity(left_ms, ONE_REQUEST_TAIL)


class AdaptiveStackPlanner:
    """The batch driver for batches large enough to repay its fixed cost, one at a time below that:
    each batch goes the way whose fitted cost line predicts less for its size (both lines learn
    from the batches they plan; the same plans either way)."""

    def __init__(self, planner: Planner, clock: Callable[[], float] = time.perf_counter) -> None:
        self.batch = BatchStackPlanner(planner, clock)
        self.sequential = SequentialStackPlanner(planner, clock)

    def plan(self, requests: Sequence[StackRequest], left_ms: Callable[[], float] | None = None,
             keep: int = 0, deliver: Callable[[int, SegmentPlan], None] | None = None) -> list[SegmentPlan]:
        n = len(requests)
        way = self.batch if self.batch.estimate_ms(n) < self.sequential.estimate_ms(n) else self.sequential
        return way.plan(requests, left_ms, keep, deliver)

    def estimate_ms(self, count: int) -> float:
        return min(self.batch.estimate_ms(count), self.sequential.estimate_ms(count))

    def capacity(self, left_ms: float) -> int:
        return max(self.batch.capacity(left_ms), self.sequential.capacity(left_ms))


STACK_PLANNERS: dict[str, Callable[[Planner, Callable[[], float]], StackPlanner]] = {
    "batch": BatchStackPlanner, "sequential": SequentialStackPlanner, "adaptive": AdaptiveStackPlanner}
"""The stack planners by the name ``run_crowd`` and ``locomo crowd --stacks`` take."""
