"""Path jobs in slices: a ``PathQuery`` advanced a bounded number of steps per slice, then the
processing of the path it found as a slice of its own.

Like Detour's ``initSlicedFindPath`` / ``updateSlicedFindPath``: the search is resumable and each
slice does at most ``slice_steps`` steps (``toolkit.navigation.PathQuery``), so that no frame
overruns its budget by more than one slice. What a slice costs is learned as the slices run
(``PathCosts``: milliseconds per search step, and processing as a line in the corridor's length),
and the scheduler reads that estimate before it starts the slice.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..errors import NavigationError
from ..navigation import Extents, Level, PathQuery, ProcessedPath, ProcessOptions, RawPath, process_path
from .stacks import CostLine

Point = tuple[float, float]
SLICE_STEPS = 256
"""Search steps per slice (a step locates an end or expands one search node: ~0.3 us compiled, so
that a slice of 256 is ~0.1 ms with its call overhead)."""


@dataclass
class PathCosts:
    """What path work costs on one level, as measured (milliseconds)."""

    per_step: float = 0.0004
    first_slice: float = 0.5
    """A job's first slice: the query set up, both ends located, the search's first steps (about
    twice a later slice, measured apart so that neither estimate is off by the other)."""
    process: CostLine = field(default_factory=lambda: CostLine(fixed=0.1, per_item=0.02))
    """Processing a found path, per polygon of its corridor."""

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
    """

    def __init__(self, level: Level, ends: Callable[[], tuple[Point, Point, int]], options: ProcessOptions,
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
        self.query: PathQuery | None = None
        self.token = 0
        self.raw: RawPath | None = None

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
        start = time.perf_counter()
        first = self.query is None
        if self.query is None:
            origin, goal, self.token = self.ends()
            self.query = PathQuery(self.level, origin, goal, extents=self.extents)
        if self.raw is None:
            before = self.query.steps
            finished = self.query.update(self.slice_steps)
            ms = (time.perf_counter() - start) * 1000.0
            if first:
                self.costs.observe_first(ms)
            else:
                self.costs.observe_search(ms, self.query.steps - before)
            if not finished:
                return False
            try:
                self.raw = self.query.result()
            except NavigationError as exc:
                self.fail(f"navigation: {exc}")
                return True
            return False  # processing is a slice of its own
        processed = process_path(self.level, self.raw, self.options)
        self.costs.process.observe(len(self.raw.corridor.polys), (time.perf_counter() - start) * 1000.0)
        self.deliver(processed, self.token)
        return True
