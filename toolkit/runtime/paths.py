"""Path jobs in slices: a path's search advanced a bounded number of steps per slice, then the
processing of the path it found as a slice of its own.

Like Detour's ``initSlicedFindPath`` / ``updateSlicedFindPath``: the search is resumable and each
slice does a bounded amount of work, so that no frame overruns its budget by more than one slice.
In a crowd the searches of many jobs share their slices (``PathSearches``: one compiled call,
``anyangle.QueryBatch``, answers the queued searches in order, ``BATCH_STEPS`` expansions a slice in
all); a job on its own runs its own ``anyangle.Query``, ``slice_steps`` a slice. Either way the path
is ``find_path``'s. What a slice costs is learned as the slices run (``PathCosts``), and the
scheduler reads that estimate before it starts the slice; a batched slice under a frame's deadline
runs piece by piece, each piece held to the deadline's rule (``budget``, ``_Pieces``).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from ..errors import NavigationError
from ..navigation import Extents, Level, ProcessedPath, ProcessOptions, RawPath, process_path
from ..navigation.anyangle import Query, QueryArrays, QueryBatch, build_mesh
from ..navigation.process import (
    area_flagged,
    batch_keeps_raw_points,
    batch_points,
    keeps_raw_points,
    unchanged_path,
    warm_up_batch_checks,
)
from ..navigation.search import Corridor, Location, heights_along, locate
from .budget import Deadline
from .scheduler import Job
from .stacks import CostLine

Point = tuple[float, float]
SLICE_STEPS = 512
"""Search steps per slice (a step expands one search node: ~0.3 us compiled, so that a slice of 512
is ~0.1-0.2 ms with its call overhead; on the 247 x 167 rooms map at least 89 % of the searches end in
their first slice, against 57 % at 256, which saved 6-8 % of a path's cost standalone)."""
BATCH_STEPS = 4096
"""Search steps of one batched slice (``PathSearches``): all the queries it answers share them. In
issue 15's crowd a slice of 512 takes 0.17-0.19 ms CPU (p50; p99 0.44-0.50) and answers ~2.5
searches; slices of 1,024 took 0.38 ms (p99 0.75, max 1.04) and pushed single frames to 4.6 ms."""
BATCH_QUERIES = 64
"""The most searches one batched slice begins (each costs its ends and, when it ends, its read-back:
a bound on the slice's work whatever the queries' lengths)."""
BATCH_SIZE = 64
"""Searches one ``QueryBatch`` holds before a fresh one takes over (when all of its are read back):
its output arrays stay small, so no slice pays for growing them much."""
SEARCH_NODES = 4096
"""Search nodes the arrays a crowd's batches search with are made for before the first frame (and
touched then: a fresh array's first writes fault its pages in, inside a slice: 0.25-0.3 ms of CPU in
the crowd's first frames, as did growing them from 1,024 nodes there)."""
BATCH_OUTPUT = 32 * BATCH_SIZE
"""Path rows (points, polygons, entries) a fresh ``QueryBatch`` is made with: on the 247 x 167 rooms
map 64 crowd paths filled ~650 points and ~1,100 polygons (max 1,307); made at 256 rows, a batch grew
its arrays 3-4 times (and its query arrays twice, from 16), ~1 us a path in ``np.resize``."""
SMALLEST_CHUNK = 32
"""The fewest expansions a call of a batched slice's search makes when the frame's deadline sizes it
(a call costs ~3.5 us beside its expansions): with room for fewer the slice ends there."""
NO_ROUTE = "navigation: no route from the start to the goal on this level"


@dataclass
class PathCosts:
    """What path work costs on one level, as measured (milliseconds)."""

    per_step: float = 0.0004
    first_slice: float = 0.5
    """A job's first slice: the query set up, both ends located, the search's first steps (about
    twice a later slice, measured apart so that neither estimate is off by the other)."""
    process: CostLine = field(default_factory=lambda: CostLine(fixed=0.1, per_item=0.02))
    """Processing a found path that keeps its raw points (``keeps_raw_points``: most paths, ~0.02-0.03
    ms), per polygon of its corridor."""
    process_full: CostLine = field(default_factory=lambda: CostLine(fixed=0.3, per_item=0.02))
    """Processing a path the steps change (points merged, removed, moved apart, fail-safes: the
    walkability checks make it 0.1-0.7 ms), per polygon of its corridor: a line of its own, so that
    the scheduler does not start one on the few microseconds left that the common case needs."""
    clock: Callable[[], float] = time.perf_counter
    """What the slices are timed by: the scheduler's clock, so that the estimates are in the budget's
    own time (CPU time, when the budget is CPU time)."""

    def observe_search(self, ms: float, steps: int) -> None:
        if steps > 0:  # (an interrupted slice counts at most three times the estimate, as in CostLine)
            self.per_step += 0.05 * (min(ms / steps, 3.0 * self.per_step) - self.per_step)

    def observe_first(self, ms: float) -> None:
        self.first_slice += 0.05 * (min(ms, 3.0 * self.first_slice) - self.first_slice)

    batch_slice: float = 0.6
    """A batched search slice (``PathSearches.run_slice``: ``BATCH_STEPS`` expansions shared by the
    searches it begins and goes on with, their ends and their paths read back and delivered; in issue
    15's crowd 0.55-0.6 ms CPU a slice of 1,024, learned from 0.2 it ran the first frames over 4.5 ms)."""

    batch_spread: float = 0.2
    """How far a batched slice strays from ``batch_slice`` (a running mean of the absolute error)."""

    def observe_batch(self, ms: float) -> None:
        ms = min(ms, 3.0 * self.batch_slice)
        self.batch_spread += 0.05 * (abs(ms - self.batch_slice) - self.batch_spread)
        self.batch_slice += 0.05 * (ms - self.batch_slice)

    def batch_estimate(self) -> float:
        """What a batched slice is expected to take at most, near enough: its mean and twice its spread
        (the slices vary with how many searches they begin and read back)."""
        return self.batch_slice + 2.0 * self.batch_spread

    # The pieces of a batched slice that the frame's deadline sizes one by one (``PathSearches``),
    # each timed on its own there: what it is expected to take at most is its mean and twice its spread.
    begin: PieceCost = field(default_factory=lambda: PieceCost(0.02, 0.01))
    """A search begun: its ends read (a moving character's origin located) and added to the batch."""
    deliver: PieceCost = field(default_factory=lambda: PieceCost(0.03, 0.01))
    """A search read back: its path checked, processed (points kept) and delivered to its agent."""
    step: PieceCost = field(default_factory=lambda: PieceCost(0.0005, 0.0002))
    """An expansion of the batched search (after a stack batch an expansion took 2-3 times its warm cost,
    the search's arrays out of the cache: the spread)."""
    call: float = 0.004
    """A call of the batched search, beside its expansions."""

    def chunk_estimate(self, steps: int) -> float:
        """What a call of ``steps`` expansions may take."""
        return self.call + steps * self.step.estimate()

    def chunk_steps(self, ms: float) -> int:
        """The most expansions a call estimated within ``ms`` may make (``chunk_estimate``)."""
        return max(int((ms - self.call) / self.step.estimate()), 0)

    def observe_chunk(self, steps: int, ms: float) -> None:
        """Learn from a call of ``steps`` expansions that took ``ms``."""
        if steps >= SMALLEST_CHUNK:
            self.step.observe((min(ms, 3.0 * self.chunk_estimate(steps)) - self.call) / steps)

    def piece_estimate(self) -> float:
        """The largest of a batched slice's first pieces (a search begun, a call of ``SMALLEST_CHUNK``
        expansions, a path read back): what a slice that sizes itself to the deadline needs to start."""
        return max(self.begin.estimate(), self.deliver.estimate(), self.chunk_estimate(SMALLEST_CHUNK))


@dataclass
class PieceCost:
    """What one piece of work takes (ms): a running mean and a running mean of its absolute error."""

    mean: float
    spread: float

    def estimate(self) -> float:
        """What the piece is expected to take at most, near enough: its mean and twice its spread."""
        return self.mean + 2.0 * self.spread

    def observe(self, ms: float) -> None:
        """Learn from a piece that took ``ms`` (one the machine interrupted counts at most three times
        the estimate, as in ``CostLine``)."""
        ms = min(ms, 3.0 * self.estimate())
        self.spread += 0.05 * (abs(ms - self.mean) - self.spread)
        self.mean += 0.05 * (ms - self.mean)


class Cancellable(Protocol):
    cancelled: bool



class PathSearches:
    """One level's path searches answered together: a batched slice (``run_slice``) begins the
    searches of the path jobs queued first (in the order they were queued: ``enqueue``) and goes on
    with those begun, all in one compiled call (``anyangle.QueryBatch``) of at most ``steps``
    expansions in all, then reads back the paths that ended. A job's path is ``Query``'s for the same
    ends, to the bit (``QueryBatch``'s answers are), so the crowd's paths are ``find_path``'s.

    A path read back that keeps its raw points (``keeps_raw_points``: most of a crowd's) is processed
    and delivered there, in the slice that found it (its processing is a list copy: the corridor is
    computed if read, ``ProcessedPath``), and its job leaves the scheduler finished (``retire``: a
    slice a path the less); a path the processing steps change gets a slice of its own (0.1-0.7 ms).
    Without ``retire`` only the job that runs the slice is delivered there.

    A slice begins searches while those begun and not ended are expected (the mean expansions a
    search has taken) to need fewer than its steps, and at most ``BATCH_QUERIES``; it always begins
    the job that runs it. Its work is bounded by its steps and that count: a frame overruns by at
    most one slice, as with ``Query``'s slices. A job whose scheduler entry was cancelled before its
    search began is skipped; one cancelled after is answered and dropped."""

    def __init__(self, level: Level, costs: PathCosts, steps: int = BATCH_STEPS,
                 max_queries: int = BATCH_QUERIES,
                 retire: Callable[[Job], None] | None = None,
                 deadline: Callable[[], Deadline | None] | None = None) -> None:
        self.level = level
        self.deadline = deadline
        """The frame's deadline when a slice runs (``Scheduler.deadline``): the slice runs piece by piece —
        each search begun, each call of the search (sized to what the deadline lets start), each path
        read back — starting each only when the deadline allows its estimate (``budget``, ``_Pieces``),
        its first piece always (the scheduler let the slice in by that piece's estimate,
        ``slice_estimate``). None, or a deadline of None (a budget in work units): every slice is a
        whole one, bounded by its steps and searches."""
        self.retire = retire
        """What finishes the scheduler entry of a job whose path a slice run by another job delivered
        (``Scheduler.retire``; None: such a path waits for its job's own slice)."""
        self.mesh = build_mesh(level)
        self.costs = costs
        self.steps = steps
        self.max_queries = max_queries
        if not self.mesh.query_pool:  # (sized and touched before the first frame: SEARCH_NODES)
            arrays = QueryArrays(self.mesh, SEARCH_NODES)
            for name in QueryArrays.__slots__:
                a = getattr(arrays, name)
                a[...] = a  # (each page written once, its values kept)
            self.mesh.query_pool.append(arrays)
        self.batch = QueryBatch(self.mesh, capacity=BATCH_SIZE, output=BATCH_OUTPUT)
        self.portal_ends: list[tuple[Point, Point] | None] = [None if p is None else (p.left, p.right)
                                                                for p in self.mesh.portals]
        """Each edge slot's portal as the corridor holds it (left, right; None: a wall, never entered)."""
        self.flagged = area_flagged(level)
        warm_up_batch_checks()  # (compiled before the first slice)
        """Whether each polygon has area flags (the compiled ``keeps_raw_points``)."""
        self.members: dict[int, PathJob] = {}
        """The batch's searches not read back yet, by query index."""
        self.waiting: deque[PathJob] = deque()
        """Jobs queued whose search has not begun, oldest first."""
        self.mean_steps = 200.0
        """Expansions a search has taken (a running mean): how many searches a slice begins."""
        self.slices = 0
        self.searches = 0

    def enqueue(self, job: PathJob) -> None:
        self.waiting.append(job)

    def _begin(self, job: PathJob) -> None:
        located = job.begin()
        if located is not None:
            a, b = located
            q = self.batch.add(a.point, a.poly, b.point, b.poly)
            job.query = q
            self.members[q] = job

    def run_slice(self, job: PathJob) -> None:
        """One batched slice, run by ``job`` (whose search begins in it if it has not)."""
        costs = self.costs
        start = costs.clock()
        deadline = self.deadline() if self.deadline is not None else None
        pieces = None if deadline is None else _Pieces(deadline, costs, start)
        """The pieces one by one, against the frame's deadline (None: a budget in work units, or no
        deadline given: the whole slice, bounded by its steps and searches)."""
        left, quota = self.steps, self.max_queries
        first = True
        stop = False
        while True:
            batch, members = self.batch, self.members
            # what the searches begun and not ended are expected to need (queries end in the order
            # added: those from the batch's cursor on, the one there part-way)
            at, count = batch.cursor, len(batch)
            expected = 0.0 if at >= count else \
                max(self.mean_steps - float(batch.steps[at]), 1.0) + (count - at - 1) * max(self.mean_steps, 1.0)
            begun = 0
            begin_self = first and not job.started
            first = False
            room = BATCH_SIZE - len(batch)
            while (begin_self or (self.waiting and expected + begun * self.mean_steps < left)) and \
                    begun < min(quota, room):
                if begin_self:  # the job the scheduler chose first, then the others in the order queued
                    other, begin_self = job, False
                else:
                    other = self.waiting.popleft()
                    if other.started or other.failure is not None or \
                            (other.entry is not None and other.entry.cancelled):
                        continue
                if pieces is not None and not pieces.may(costs.begin):
                    self.waiting.appendleft(other)
                    stop = True
                    break
                self._begin(other)
                begun += 1
            quota -= begun
            if not members:
                break
            while not stop and not batch.done:
                steps = left if pieces is None else pieces.chunk_steps(left)
                if steps == 0:
                    stop = True
                    break
                ran = batch.run(steps)
                left -= ran
                if pieces is None or left <= 0 or ran == 0:
                    break
            for q in list(members):  # (in the order added, which is the order the batch answers them)
                if not batch.ended(q):
                    break
                if pieces is not None and not pieces.may(costs.deliver):
                    stop = True
                    break
                self._read_back(q, members.pop(q), job)
            if stop or not batch.done:
                break
            if len(batch) >= BATCH_SIZE and not members:  # every search read back: a fresh batch (bounded arrays)
                batch.close()
                self.batch = QueryBatch(self.mesh, capacity=BATCH_SIZE, output=BATCH_OUTPUT)
                self.members = {}
            if left <= 0 or quota <= 0 or not self.waiting:
                break
        self.slices += 1
        if pieces is None:
            costs.observe_batch((costs.clock() - start) * 1000.0)
        elif pieces.since == 1:
            pieces.read()  # (the last piece, timed alone: learned from)

    def slice_estimate(self) -> float:
        """What the next batched slice is expected to take at most: a whole one's
        (``PathCosts.batch_estimate``), or with a ``deadline`` its first piece's (the slice sizes
        itself, piece by piece, to what the deadline lets start: ``PathCosts.piece_estimate``)."""
        return self.costs.piece_estimate() if self.deadline is not None else self.costs.batch_estimate()

    def _read_back(self, q: int, done: PathJob, runner: PathJob) -> None:
        """Read query ``q``'s answer into its job; a path that keeps its raw points is delivered here
        (where its job is the runner or ``retire`` finishes it), else in its job's next slice."""
        batch = self.batch
        self.mean_steps += 0.05 * (float(batch.steps[q]) - self.mean_steps)
        self.searches += 1
        if done.entry is not None and done.entry.cancelled:
            return
        if not batch.found(q):
            done.failure = NO_ROUTE
            return
        keeps = batch_keeps_raw_points(batch, q, self.flagged, done.options)  # (None: it cannot tell)
        here = done is runner or done.entry is None or self.retire is not None
        if keeps and here:  # the points as found: processed without the raw path made
            self._finish(done, runner, unchanged_path(self.level, batch_points(batch, q)))
            return
        points, polys, entries = batch.path(q)
        assert done._located is not None
        a, b = done._located
        corridor = Corridor(polys, list(map(self.portal_ends.__getitem__, entries)))  # type: ignore[arg-type]  # (entered: never a wall)
        done.raw = RawPath(a, b, corridor, points, heights_along(self.level, polys, points))
        done._keeps = keeps
        if here and done.keeps_raw_points():
            self._finish(done, runner, process_path(self.level, done.raw, done.options, unchanged=True))

    def _finish(self, done: PathJob, runner: PathJob, path: ProcessedPath) -> None:
        """Deliver ``done``'s processed path in the slice ``runner`` runs (another job's: retired)."""
        if done is not runner and done.entry is not None:
            assert self.retire is not None and isinstance(done.entry, Job)
            self.retire(done.entry)
        done.finish(path)


class _Pieces:
    """A batched slice run piece by piece against the frame's deadline (``budget``): a piece starts
    only when its estimate is within the credit the deadline gave at the last clock reading (what
    may start then, ``Deadline.startable_ms``, less the estimates of the pieces started since); when
    it is not, the clock is read again and the credit is what may start now. The estimates started
    on one credit add up to at most what the deadline allowed at its reading, so no run of pieces
    takes the frame past its limit unless a piece misses its estimate by more than ``budget.MISS``;
    early in a frame a run of pieces costs one reading, near its end (little credit) every piece is
    followed by one. A piece timed alone (the only one between two readings) is learned from
    (``PathCosts``: near the ends of frames, where the estimates matter). The slice's first piece
    starts whatever the credit (the scheduler let the slice in by its estimate)."""

    __slots__ = ("deadline", "costs", "now", "credit", "first", "since", "last", "steps")

    def __init__(self, deadline: Deadline, costs: PathCosts, now: float) -> None:
        self.deadline, self.costs, self.now = deadline, costs, now
        self.credit = deadline.startable_ms(now)
        self.first = True
        self.since = 0
        """Pieces started since the last reading."""
        self.last: PieceCost | None = None
        """The cost of the last piece started (None: a call of the search, of ``steps`` expansions)."""
        self.steps = 0

    def may(self, cost: PieceCost) -> bool:
        """Whether a piece of ``cost`` may start (its estimate then taken from the credit)."""
        estimate = cost.estimate()
        if not (self.first or estimate <= self.credit):
            self.read()
            if estimate > self.credit:
                return False
        self.first = False
        self.credit -= estimate
        self.since += 1
        self.last = cost
        return True

    def chunk_steps(self, left: int) -> int:
        """How many expansions the next call of the search may make (at most ``left``; 0: none may)."""
        costs = self.costs
        least = min(left, SMALLEST_CHUNK)
        steps = min(left, costs.chunk_steps(self.credit))
        if steps < least and not self.first:
            self.read()
            steps = min(left, costs.chunk_steps(self.credit))
            if steps < least:
                return 0
        steps = max(steps, least)
        self.first = False
        self.credit -= costs.chunk_estimate(steps)
        self.since += 1
        self.last, self.steps = None, steps
        return steps

    def read(self) -> None:
        """Read the clock: the credit is what the deadline lets start now; a piece timed alone since the
        last reading is learned from."""
        now = self.costs.clock()
        if self.since == 1:
            ms = (now - self.now) * 1000.0
            if self.last is None:
                self.costs.observe_chunk(self.steps, ms)
            else:
                self.last.observe(ms)
        self.since = 0
        self.now = now
        self.credit = self.deadline.startable_ms(now)


class PathJob:
    """One agent's path: ``run`` does one slice, False while work remains.

    The ends are asked for (``ends()``: origin, goal and a token the agent uses to check, when the
    path arrives, that it still starts where the agent's kept plan ends) when the first slice runs,
    not when the job is queued: a moving character's origin is the end of the segment it plays
    then, and a goal changed in between (debounced requests) is the one searched for.

    The first slice locates both ends (``search.locate``; an end ``ends()`` gives as a ``Location``
    is taken as located: the agent locates its goal when it accepts the request, and where it
    stands when it is placed) and starts the shortest-path query
    (``anyangle.Query``: the whole search in one compiled call a slice, the path read back there);
    each slice expands at most ``slice_steps`` nodes; the path's processing is a slice of its own.
    With ``searches`` (a crowd's shared ``PathSearches``) the search runs in the batched slices
    instead: the job's slice runs one (which may answer the searches of the jobs queued after it,
    whose next slice is then their processing), its ends read when its search begins there.
    The path is ``PathQuery``'s (``find_path``'s) for the same ends, to the bit.
    """

    def __init__(self, level: Level, ends: Callable[[], tuple[Point | Location, Point | Location, int]],
                 options: ProcessOptions,
                 costs: PathCosts, deliver: Callable[[ProcessedPath, int], None], fail: Callable[[str], None],
                 slice_steps: int = SLICE_STEPS, extents: Extents | None = None,
                 searches: PathSearches | None = None) -> None:
        self.level = level
        self.extents = extents
        """Half-extents the ends are located with (Detour's ``findNearestPoly``; None: the default)."""
        self.ends = ends
        self.options = options
        self.costs = costs
        self.deliver = deliver
        self.fail = fail
        self.slice_steps = slice_steps
        self.searches = searches
        """The level's batched searches this job's search runs in (None: a ``Query`` of its own)."""
        self.entry: Cancellable | None = None
        """The scheduler's entry for this job (its ``cancelled`` flag: a batched slice skips it)."""
        self.query: Query | int | None = None
        """The search: its ``Query``, or its index in the batch of ``searches``."""
        self.token = 0
        self.raw: RawPath | None = None
        self._keeps: bool | None = None
        """Whether the found path keeps its raw points (``keeps_raw_points``, asked once)."""
        self.delivered = False
        """Whether the path was processed and delivered (in a batched slice: ``PathSearches``)."""
        self.failure: str | None = None
        """Why the search found no path (set by a batched slice; reported in this job's next slice)."""
        self._located: tuple[Location, Location] | None = None
        if searches is not None:
            searches.enqueue(self)

    @property
    def started(self) -> bool:
        return self.query is not None

    def cost_ms(self) -> float:
        """What the next slice should take."""
        if self.delivered:
            return 0.0
        if self.searches is not None and self.raw is None:
            return 0.01 if self.failure is not None else self.searches.slice_estimate()
        if self.query is None:
            return self.costs.first_slice
        if self.raw is None:
            return self.costs.per_step * self.slice_steps
        return self._process_line().predict(len(self.raw.corridor.polys))

    def keeps_raw_points(self) -> bool:
        """Whether the found path keeps its raw points (``process.keeps_raw_points``, asked once)."""
        if self._keeps is None:
            assert self.raw is not None
            self._keeps = keeps_raw_points(self.level, self.raw, self.options)
        return self._keeps

    def _process_line(self) -> CostLine:
        """The cost line of this job's processing (the raw path's points kept, or the full steps)."""
        return self.costs.process if self.keeps_raw_points() else self.costs.process_full

    def finish(self, path: ProcessedPath) -> None:
        """Deliver the processed path (once)."""
        assert not self.delivered
        self.delivered = True
        self.deliver(path, self.token)

    def begin(self) -> tuple[Location, Location] | None:
        """Read the ends and locate them (the search begins); None when one cannot be located (the
        reason is this job's ``failure``, reported in its next slice)."""
        origin, goal, self.token = self.ends()
        try:
            a = origin if isinstance(origin, Location) else \
                locate(self.level, (float(origin[0]), float(origin[1])), None, "start", self.extents)
            b = goal if isinstance(goal, Location) else \
                locate(self.level, (float(goal[0]), float(goal[1])), None, "goal", self.extents)
        except NavigationError as exc:
            self.failure = f"navigation: {exc}"
            return None
        self._located = (a, b)
        return a, b

    def run(self) -> bool:
        start = self.costs.clock()
        if self.delivered:  # (by a batched slice another job ran, outside a scheduler)
            return True
        if self.searches is not None and self.raw is None:
            if self.failure is None:
                self.searches.run_slice(self)
            if self.failure is not None:
                self.fail(self.failure)
                return True
            return self.delivered  # (a path the steps change is processed in a slice of its own)
        first = self.query is None
        if self.query is None:
            if self.begin() is None:
                assert self.failure is not None
                self.fail(self.failure)
                return True
            assert self._located is not None
            a, b = self._located
            self.query = Query(build_mesh(self.level), a.point, a.poly, b.point, b.poly)
        if self.raw is None:
            query = self.query
            assert isinstance(query, Query)
            before = query.steps
            finished = query.run(self.slice_steps)
            ms = (self.costs.clock() - start) * 1000.0
            if first:
                self.costs.observe_first(ms)
            else:
                self.costs.observe_search(ms, query.steps - before)
            if not finished:
                return False
            if not query.found:
                self.fail(NO_ROUTE)
                return True
            assert self._located is not None
            a, b = self._located
            corridor = Corridor(query.polys, [(p.left, p.right) for p in query.portals()])
            self.raw = RawPath(a, b, corridor, query.points, heights_along(self.level, query.polys, query.points))
            return False  # processing is a slice of its own
        line = self._process_line()
        processed = process_path(self.level, self.raw, self.options, unchanged=self._keeps)
        line.observe(len(self.raw.corridor.polys), (self.costs.clock() - start) * 1000.0)
        self.finish(processed)
        return True
