"""Path jobs in slices: a ``PathQuery`` advanced a bounded number of steps per slice, then the
processing of the path it found as a slice of its own.

Like Detour's ``initSlicedFindPath`` / ``updateSlicedFindPath``: the search is resumable and each
slice does at most ``slice_steps`` steps (``toolkit.navigation.anyangle.Query``), so that no frame
overruns its budget by more than one slice. What a slice costs is learned as the slices run
(``PathCosts``: milliseconds per search step, and processing as a line in the corridor's length),
and the scheduler reads that estimate before it starts the slice.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..errors import NavigationError
from ..navigation import Extents, Level, ProcessedPath, ProcessOptions, RawPath, process_path
from ..navigation.anyangle import Query, build_mesh
from ..navigation.search import Corridor, Location, heights_along, locate
from .stacks import CostLine

Point = tuple[float, float]
SLICE_STEPS = 512
"""Search steps per slice (a step expands one search node: ~0.3 us compiled, so that a slice of 512
is ~0.1-0.2 ms with its call overhead; on the 247 x 167 rooms map at least 89 % of the searches end in
their first slice, against 57 % at 256, which saved 6-8 % of a path's cost standalone)."""


@dataclass
class PathCosts:
    """What path work costs on one level, as measured (milliseconds)."""

    per_step: float = 0.0004
    first_slice: float = 0.5
    """A job's first slice: the query set up, both ends located, the search's first steps (about
    twice a later slice, measured apart so that neither estimate is off by the other)."""
    process: CostLine = field(default_factory=lambda: CostLine(fixed=0.1, per_item=0.02))
    """Processing a found path, per polygon of its corridor."""
    clock: Callable[[], float] = time.perf_counter
    """What the slices are timed by: the scheduler's clock, so that the estimates are in the budget's
    own time (CPU time, when the budget is CPU time)."""

    def observe_search(self, ms: float, steps: int) -> None:
        if steps > 0:  # (an interrupted slice counts at most three times the estimate, as in CostLine)
            self.per_step += 0.05 * (min(ms / steps, 3.0 * self.per_step) - self.per_step)

    def observe_first(self, ms: float) -> None:
        self.first_slice += 0.05 * (min(ms, 3.0 * self.first_slice) - self.first_slice)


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
    The path is ``PathQuery``'s (``find_path``'s) for the same ends, to the bit.
    """

    def __init__(self, level: Level, ends: Callable[[], tuple[Point | Location, Point | Location, int]],
                 options: ProcessOptions,
                 costs: PathCosts, deliver: Callable[[ProcessedPath, int], None], fail: Callable[[str], None],
                 slice_steps: int = SLICE_STEPS, extents: Extents | None = None) -> None:
        self.level = level
        self.extents = extents
        """Half-extents the ends are located with (Detour's ``findNearestPoly``; None: the default)."""
        self.ends = ends
        self.options = options
        self.costs = costs
        self.deliver = deliver
        self.fail = fail
        self.slice_steps = slice_steps
        self.query: Query | None = None
        self.token = 0
        self.raw: RawPath | None = None
        self._located: tuple[Location, Location] | None = None

    @property
    def started(self) -> bool:
        return self.query is not None

    def cost_ms(self) -> float:
        """What the next slice should take."""
        if self.query is None:
            return self.costs.first_slice
        if self.raw is None:
            return self.costs.per_step * self.slice_steps
        return self.costs.process.predict(len(self.raw.corridor.polys))

    def run(self) -> bool:
        start = self.costs.clock()
        first = self.query is None
        if self.query is None:
            origin, goal, self.token = self.ends()
            try:
                a = origin if isinstance(origin, Location) else \
                    locate(self.level, (float(origin[0]), float(origin[1])), None, "start", self.extents)
                b = goal if isinstance(goal, Location) else \
                    locate(self.level, (float(goal[0]), float(goal[1])), None, "goal", self.extents)
            except NavigationError as exc:
                self.fail(f"navigation: {exc}")
                return True
            self._located = (a, b)
            self.query = Query(build_mesh(self.level), a.point, a.poly, b.point, b.poly)
        if self.raw is None:
            query = self.query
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
                self.fail("navigation: no route from the start to the goal on this level")
                return True
            assert self._located is not None
            a, b = self._located
            corridor = Corridor(query.polys, [(p.left, p.right) for p in query.portals()])
            self.raw = RawPath(a, b, corridor, query.points, heights_along(self.level, query.polys, query.points))
            return False  # processing is a slice of its own
        processed = process_path(self.level, self.raw, self.options)
        self.costs.process.observe(len(self.raw.corridor.polys), (self.costs.clock() - start) * 1000.0)
        self.deliver(processed, self.token)
        return True
