"""A crowd under one planning budget: random goals, an AI that changes its mind, and the metrics.

Each frame the AI may re-target some agents (each about every ``retarget_s`` seconds), the
scheduler runs planning jobs within the budget, and every agent plays one frame of its clips.
"""

from __future__ import annotations

import gc
import itertools
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..compile.tables import Tables
from ..errors import OptionError
from ..execution.executor import check_dt
from ..execution.playback import Rules
from ..navigation import Extents, Level, ProcessOptions, clearance_level
from ..navigation.anyangle import prepare_mesh
from ..planning import Planner
from .agent import Agent, Status
from .paths import PathCosts, PathSearches
from .scheduler import Priority, Scheduler
from .stacks import STACK_PLANNERS

Point = tuple[float, float]

MAX_AGENTS = 100_000
FULL_COLLECTION_FRAMES = 600
"""The crowd collects its young garbage after every frame and all of it every this many frames."""
MAX_FRAMES = 1_000_000
"""Longest run, in frames (4.6 hours at 60 per second)."""


SAMPLE_ATTEMPTS = 100
"""Draws ``RandomPoints.sample`` makes for a point over one floor before it gives the last one."""


def largest_region(level: Level, areas: Sequence[float]) -> set[int]:
    """The polygons of the level's largest connected region (its portals' components) by the
    polygons' ``areas``: a crowd's characters and goals are drawn there, so that every goal has a
    route from every start."""
    seen: set[int] = set()
    best: tuple[float, set[int]] = (-1.0, set())
    for first in range(len(level.polys)):
        if first in seen:
            continue
        region, todo = {first}, [first]
        while todo:
            for portal in level.portals[todo.pop()] if level.portals else ():
                if portal.neighbour not in region:
                    region.add(portal.neighbour)
                    todo.append(portal.neighbour)
        seen |= region
        area = sum(areas[i] for i in region)
        if area > best[0]:
            best = (area, region)
    return best[1]


class RandomPoints:
    """Uniformly random walkable points of one level's largest connected region (``largest_region``;
    on a level of one region, all of it): polygons weighted by area, then a triangle of the
    polygon's fan by area; on a level of several floors, a point over more than one floor in plan
    is drawn again (the plan point alone would not say which floor). The areas and the cumulative
    weights are computed once, here (a point costs two binary searches)."""

    def __init__(self, level: Level) -> None:
        self.level = level
        self.fans: list[list[tuple[Point, Point, Point]]] = []
        self.fan_weights: list[list[float]] = []
        areas = []
        for i in range(len(level.polys)):
            pts = level.polygon(i)
            tris = [(pts[0], pts[k], pts[k + 1]) for k in range(1, len(pts) - 1)]
            w = [abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])) for a, b, c in tris]
            self.fans.append(tris)
            self.fan_weights.append(list(itertools.accumulate(w)))
            areas.append(sum(w) / 2)
        region = largest_region(level, areas)
        self.cumulative = list(itertools.accumulate(a if i in region else 0.0 for i, a in enumerate(areas)))
        if not self.cumulative or self.cumulative[-1] <= 0:
            raise ValueError("the level has no walkable area")
        self.one_floor = level.flat_height() is not None

    def sample(self, rng: random.Random) -> Point:
        for _ in range(SAMPLE_ATTEMPTS):
            p = self._draw(rng)
            if self.one_floor or len({round(self.level.height_at(i, p), 3) for i in self.level.polygons_at(p)}) <= 1:
                break
        return p

    def _draw(self, rng: random.Random) -> Point:
        i = rng.choices(range(len(self.cumulative)), cum_weights=self.cumulative)[0]
        a, b, c = rng.choices(self.fans[i], cum_weights=self.fan_weights[i])[0]
        r1, r2 = rng.random(), rng.random()
        if r1 + r2 > 1:
            r1, r2 = 1 - r1, 1 - r2
        return (a[0] + r1 * (b[0] - a[0]) + r2 * (c[0] - a[0]), a[1] + r1 * (b[1] - a[1]) + r2 * (c[1] - a[1]))


def random_point(level: Level, rng: random.Random) -> Point:
    """One uniformly random walkable point (for many, keep a ``RandomPoints``)."""
    return RandomPoints(level).sample(rng)


@dataclass
class CrowdResult:
    frames: int
    agents: int
    planning_ms: list[float]
    overruns_ms: list[float]
    beyond_one_job_ms: list[float]
    deferrals: int
    waits_moving: list[int]
    latencies: list[int]
    forced_stops: int
    arrived: int
    failed: int
    requests: int
    rejected: int
    jobs: int
    batches: int = 0
    """Stack batches planned (one a frame at most)."""
    batched_requests: int = 0
    """Stack requests planned in those batches."""
    slices: int = 0
    paths: int = 0
    """Paths found."""
    path_restarts: int = 0
    over_estimate_ms: list[float] = field(default_factory=list)
    unanswered: list[int] = field(default_factory=list)
    """Ages (frames) of the requests still waiting for their first clip when the run ended (not in
    ``latencies``, which counts the answered ones)."""
    budget_ms: float | None = None
    path_latencies: list[int] = field(default_factory=list)
    """Frames from a request to its path (``Agent.path_latencies``)."""
    paths_unanswered: list[int] = field(default_factory=list)
    """Ages (frames) of the requests still waiting for their path when the run ended."""
    positions: list[list[tuple[float, float]]] = field(default_factory=list)

    def metrics(self) -> dict[str, object]:
        def stats(values: list[float] | list[int]) -> dict[str, float]:
            if not values:
                return {"p50": 0.0, "p99": 0.0, "max": 0.0}
            v = np.asarray(values, dtype=np.float64)
            return {"p50": round(float(np.percentile(v, 50)), 4), "p99": round(float(np.percentile(v, 99)), 4),
                    "max": round(float(v.max()), 4)}

        return {
            "planning_ms": stats(self.planning_ms),
            "budget_overrun_ms_max": round(max(self.overruns_ms, default=0.0), 4),
            "overrun_beyond_one_job_ms_max": round(max(self.beyond_one_job_ms, default=0.0), 4),
            "deferrals": self.deferrals,
            "wait_frames": stats(self.waits_moving),
            "request_latency_frames": stats(self.latencies),
            "unanswered_requests": len(self.unanswered),
            "unanswered_age_frames": stats(self.unanswered),
            "path_latency_frames": stats(self.path_latencies),
            "path_latency_p99_with_unanswered_frames": stats(self.path_latencies + self.paths_unanswered)["p99"],
            "paths_unanswered": len(self.paths_unanswered),
            "frames_over_budget": sum(1 for v in self.planning_ms
                                      if self.budget_ms is not None and v > self.budget_ms),
            "forced_stops": self.forced_stops,
            "slice_over_estimate_ms_max": round(max(self.over_estimate_ms, default=0.0), 4),
            "jobs": self.jobs, "batches": self.batches, "batched_requests": self.batched_requests,
            "slices": self.slices, "paths": self.paths, "path_restarts": self.path_restarts, "requests": self.requests,
            "rejected": self.rejected,
            "arrivals": self.arrived, "failed": self.failed, "agents": self.agents, "frames": self.frames,
        }


def check_crowd(agents: int, frames: int, budget_ms: float | None, budget_units: float | None,
                stacks: str = "batch") -> None:
    """Refuse a crowd ``run_crowd`` cannot run (``OptionError``, exit 2 on the command line), before
    any work: agents within 1..MAX_AGENTS, frames within 1..MAX_FRAMES, one budget, positive, and a
    stack planner of ``STACK_PLANNERS``."""
    if not 1 <= agents <= MAX_AGENTS:
        raise OptionError(f"{{agents}} must be between 1 and {MAX_AGENTS}", "agents")
    if not 1 <= frames <= MAX_FRAMES:
        raise OptionError(f"{{frames}} must be between 1 and {MAX_FRAMES:,}", "frames")
    if (budget_ms is None) == (budget_units is None):
        raise OptionError("give {budget_ms} or {budget_units} (one of them)", "budget_ms", "budget_units")
    if not (budget_ms is None or budget_ms > 0) or not (budget_units is None or budget_units > 0):
        raise OptionError("the budget must be positive")
    if stacks not in STACK_PLANNERS:
        raise OptionError(f"{{stacks}} must be one of {', '.join(STACK_PLANNERS)}, not {stacks!r}", "stacks")


def run_crowd(tables: Tables, level: Level, agents: int, frames: int, budget_ms: float | None = None,
              budget_units: float | None = None, seed: int = 0, dt: float = 1.0 / 60.0, retarget_s: float = 10.0,
              progress: Callable[[int], None] | None = None, keep_positions: bool = False,
              stacks: str = "batch", clock: Callable[[], float] = time.perf_counter, radius: float = 0.0,
              extents: Extents | None = None) -> CrowdResult:
    """Run ``agents`` characters for ``frames`` frames under one planning budget; ``stacks`` names
    the stack planner (``STACK_PLANNERS``: the batch driver, or one at a time); ``clock`` is what the
    budget is measured by (wall time; ``time.thread_time`` measures this thread's CPU time, which
    leaves out the time the machine gave to other processes). ``radius`` is the clearance kept from
    walls (the crowd walks ``clearance_level(level, radius)``: positions, goals and paths keep it, as
    ``find_path(radius=...)`` does); ``extents`` the half-extents path ends are located with."""
    check_crowd(agents, frames, budget_ms, budget_units, stacks)
    check_dt(dt)
    level = clearance_level(level, radius)  # (raises ValueError for a radius that is not >= 0)
    prepare_mesh(level)  # once, before the first frame: no slice builds the mesh or loads the compiled search
    rng = random.Random(seed)
    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    scheduler = Scheduler(budget_ms=budget_ms, budget_units=budget_units, clock=clock,
                          stacks=STACK_PLANNERS[stacks](planner, clock))
    points = RandomPoints(level)
    costs = PathCosts(clock=clock)
    searches = PathSearches(level, costs, retire=scheduler.retire, deadline=lambda: scheduler.deadline)
    rules = Rules(tables, dt=dt)
    crowd = [Agent(k, level, planner, options, scheduler, points.sample(rng), path_costs=costs, rules=rules,
                   feet=False, extents=extents, path_searches=searches) for k in range(agents)]
    # The crowd's long-lived objects (level, tables, agents) leave the collector's generations for
    # the run, so that a full collection does not walk them inside a frame (with 2,000 agents one
    # took ~40 ms of a 4 ms budget); they are handed back at the end.
    # The collector runs between frames, not inside one (``_run``): a full collection triggered by a
    # path job's allocations took ~2-3 ms inside a slice.
    gc.collect()
    gc.freeze()
    enabled = gc.isenabled()
    gc.disable()
    try:
        return _run(crowd, scheduler, points, rng, frames, budget_ms, dt, retarget_s, progress, keep_positions)
    finally:
        if enabled:
            gc.enable()
        gc.unfreeze()


def _run(crowd: list[Agent], scheduler: Scheduler, points: RandomPoints, rng: random.Random, frames: int,
         budget_ms: float | None, dt: float, retarget_s: float, progress: Callable[[int], None] | None,
         keep_positions: bool) -> CrowdResult:
    agents = len(crowd)
    requests = rejected = 0
    for agent in crowd:
        ok, _ = agent.request(points.sample(rng), 0)
        requests += 1
        rejected += not ok
    planning: list[float] = []
    overruns: list[float] = []
    beyond: list[float] = []
    over_estimate: list[float] = []
    slices = 0
    waits: list[int] = []
    deferrals = jobs = 0
    positions: list[list[tuple[float, float]]] = []
    p_retarget = dt / retarget_s if retarget_s > 0 else 0.0
    for frame in range(frames):
        for agent in crowd:
            if agent.status in (Status.ARRIVED, Status.FAILED) or rng.random() < p_retarget:
                ok, _ = agent.request(points.sample(rng), frame)
                requests += 1
                rejected += not ok
        stats = scheduler.run_frame()
        planning.append(stats.spent_ms)
        if budget_ms is not None:
            over = max(0.0, stats.spent_ms - budget_ms)
            overruns.append(over)
            beyond.append(max(0.0, over - stats.last_job_ms))
            over_estimate.append(stats.over_estimate_ms)
        slices += stats.slices
        deferrals += stats.deferred
        jobs += stats.jobs
        waits += [w for w, p in zip(stats.waits, stats.priorities, strict=True) if p is Priority.MOVING_STACK]
        for agent in crowd:
            agent.update(frame, dt)
        if (frame + 1) % FULL_COLLECTION_FRAMES:  # between frames (see run_crowd)
            gc.collect(1)
        else:  # all of it, and what survives joins the frozen objects (the next full one skips them)
            gc.collect()
            gc.freeze()
        if keep_positions:
            positions.append([a.position for a in crowd])
        if progress is not None:
            progress(frame)
    return CrowdResult(frames=frames, agents=agents, planning_ms=planning, overruns_ms=overruns,
                       beyond_one_job_ms=beyond, deferrals=deferrals,
                       waits_moving=waits, latencies=[x for a in crowd for x in a.latencies],
                       forced_stops=sum(a.forced_stops for a in crowd),
                       arrived=sum(a.arrivals for a in crowd),
                       failed=sum(1 for a in crowd if a.status is Status.FAILED), requests=requests,
                       rejected=rejected, jobs=jobs, batches=scheduler.batches,
                       batched_requests=scheduler.batched_requests, slices=slices,
                       paths=sum(a.paths for a in crowd), path_restarts=sum(a.path_restarts for a in crowd),
                       over_estimate_ms=over_estimate,
                       unanswered=[frames - a.pending_since for a in crowd if a.pending_since is not None],
                       budget_ms=budget_ms,
                       path_latencies=[x for a in crowd for x in a.path_latencies],
                       paths_unanswered=[frames - a.pending_since for a in crowd
                                         if a.pending_since is not None and a.path_job is not None],
                       positions=positions)


