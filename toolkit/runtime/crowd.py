"""A crowd under one planning budget: random goals, an AI that changes its mind, and the metrics.

Each frame the AI may re-target some agents (each about every ``retarget_s`` seconds), the
scheduler runs planning jobs within the budget, and every agent plays one frame of its clips.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..compile.tables import Tables
from ..navigation import Level, ProcessOptions
from ..planning import Planner
from .agent import Agent, Status
from .scheduler import Priority, Scheduler

MAX_AGENTS = 100_000


def random_point(level: Level, rng: random.Random) -> tuple[float, float]:
    """A uniformly random walkable point (polygons weighted by area)."""
    areas = _areas(level)
    i = rng.choices(range(len(level.polys)), weights=areas)[0]
    pts = level.polygon(i)
    tris = [(pts[0], pts[k], pts[k + 1]) for k in range(1, len(pts) - 1)]
    w = [abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])) for a, b, c in tris]
    a, b, c = rng.choices(tris, weights=w)[0]
    r1, r2 = rng.random(), rng.random()
    if r1 + r2 > 1:
        r1, r2 = 1 - r1, 1 - r2
    return (a[0] + r1 * (b[0] - a[0]) + r2 * (c[0] - a[0]), a[1] + r1 * (b[1] - a[1]) + r2 * (c[1] - a[1]))


def _areas(level: Level) -> list[float]:
    out = []
    for i in range(len(level.polys)):
        pts = level.polygon(i)
        out.append(abs(sum(pts[k][0] * pts[(k + 1) % len(pts)][1] - pts[(k + 1) % len(pts)][0] * pts[k][1]
                           for k in range(len(pts)))) / 2)
    return out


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
            "forced_stops": self.forced_stops,
            "jobs": self.jobs, "requests": self.requests, "rejected": self.rejected,
            "arrivals": self.arrived, "failed": self.failed, "agents": self.agents, "frames": self.frames,
        }


def run_crowd(tables: Tables, level: Level, agents: int, frames: int, budget_ms: float | None = None,
              budget_units: float | None = None, seed: int = 0, dt: float = 1.0 / 60.0, retarget_s: float = 10.0,
              progress: Callable[[int], None] | None = None, keep_positions: bool = False) -> CrowdResult:
    if not 1 <= agents <= MAX_AGENTS:
        raise ValueError(f"agents must be between 1 and {MAX_AGENTS}")
    rng = random.Random(seed)
    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    scheduler = Scheduler(budget_ms=budget_ms, budget_units=budget_units)
    crowd = [Agent(k, level, planner, options, scheduler, random_point(level, rng)) for k in range(agents)]
    requests = rejected = 0
    for agent in crowd:
        ok, _ = agent.request(random_point(level, rng), 0)
        requests += 1
        rejected += not ok
    planning: list[float] = []
    overruns: list[float] = []
    beyond: list[float] = []
    waits: list[int] = []
    deferrals = jobs = 0
    positions: list[list[tuple[float, float]]] = []
    p_retarget = dt / retarget_s if retarget_s > 0 else 0.0
    for frame in range(frames):
        for agent in crowd:
            if agent.status in (Status.ARRIVED, Status.FAILED) or rng.random() < p_retarget:
                ok, _ = agent.request(random_point(level, rng), frame)
                requests += 1
                rejected += not ok
        stats = scheduler.run_frame()
        planning.append(stats.spent_ms)
        if budget_ms is not None:
            over = max(0.0, stats.spent_ms - budget_ms)
            overruns.append(over)
            beyond.append(max(0.0, over - stats.last_job_ms))
        deferrals += stats.deferred
        jobs += stats.jobs
        waits += [w for w, p in zip(stats.waits, stats.priorities, strict=True) if p is Priority.MOVING_STACK]
        for agent in crowd:
            agent.update(frame, dt)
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
                       rejected=rejected, jobs=jobs, positions=positions)


