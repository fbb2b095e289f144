"""A per-frame planning budget with three priorities, deferring the lowest first.

Planning is spiky and execution cheap. Jobs wait in three queues; each frame the scheduler runs the
highest priority first (action stacks for moving characters, then for idle ones, then new
navigation paths), oldest first within a priority, and starts a job only while budget is left, so a
frame overruns its budget by at most the one job that was running when it ran out. The budget is
milliseconds of wall time, or — for deterministic tests — work units that each job declares.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum


class Priority(IntEnum):
    PATH = 0
    """A new navigation path (lowest: deferred first)."""
    IDLE_STACK = 1
    """An action stack for a standing character."""
    MOVING_STACK = 2
    """An action stack for a moving character (highest)."""


@dataclass
class Job:
    priority: Priority
    agent: int
    run: Callable[[], None]
    units: float = 1.0
    """Declared cost in work units (used when the budget is in units)."""
    submitted: int = 0
    label: str = ""


@dataclass
class FrameStats:
    frame: int
    spent_ms: float
    spent_units: float
    jobs: int
    deferred: int
    waits: list[int] = field(default_factory=list)
    """Frames each job that ran this frame had waited (by priority order)."""
    priorities: list[Priority] = field(default_factory=list)
    last_job_ms: float = 0.0
    """How long the last job of the frame took: the overrun may not exceed it."""


class Scheduler:
    def __init__(self, budget_ms: float | None = None, budget_units: float | None = None,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        if (budget_ms is None) == (budget_units is None):
            raise ValueError("give a budget in milliseconds or in work units (one of them)")
        if (budget_ms is not None and budget_ms <= 0) or (budget_units is not None and budget_units <= 0):
            raise ValueError("the budget must be positive")
        self.budget_ms = budget_ms
        self.budget_units = budget_units
        self.clock = clock
        self.queues: dict[Priority, deque[Job]] = {p: deque() for p in Priority}
        self.frame = 0

    def submit(self, job: Job) -> None:
        job.submitted = self.frame
        self.queues[job.priority].append(job)

    def cancel(self, agent: int, priority: Priority | None = None) -> int:
        """Drop an agent's queued jobs (all, or of one priority); how many were dropped."""
        dropped = 0
        for p, queue in self.queues.items():
            if priority is not None and p != priority:
                continue
            keep = deque(j for j in queue if j.agent != agent)
            dropped += len(queue) - len(keep)
            self.queues[p] = keep
        return dropped

    def pending(self, agent: int | None = None) -> int:
        return sum(1 for q in self.queues.values() for j in q if agent is None or j.agent == agent)

    def run_frame(self) -> FrameStats:
        """Run jobs for one frame within the budget; the rest wait for later frames."""
        start = self.clock()
        spent_units = 0.0
        stats = FrameStats(self.frame, 0.0, 0.0, 0, 0)
        for priority in sorted(Priority, reverse=True):
            queue = self.queues[priority]
            while queue:
                if self.budget_units is not None and spent_units >= self.budget_units:
                    break
                admitted = self.clock()  # a job's cost runs from the check that let it in
                if self.budget_ms is not None and (admitted - start) * 1000.0 >= self.budget_ms:
                    break
                job = queue.popleft()
                job.run()
                ended = self.clock()
                stats.last_job_ms = (ended - admitted) * 1000.0
                stats.spent_ms = (ended - start) * 1000.0  # planning time: up to the end of the last job
                spent_units += job.units
                stats.jobs += 1
                stats.waits.append(self.frame - job.submitted)
                stats.priorities.append(priority)
        stats.spent_units = spent_units
        stats.deferred = self.pending()
        self.frame += 1
        return stats
