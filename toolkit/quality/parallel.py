"""Who runs the jobs: this process, local worker processes, or a Dask distributed cluster.

Each runner maps ``run_job`` over a list of jobs and returns the results in the jobs' order, so the
figures and their order are the same whatever runs them (the scenarios are deterministic; only
``planning_us_per_segment`` is a timing). A cluster needs ``dask[distributed]`` (the ``cluster``
extra) and, for ``levels`` scenarios, the level files at the same path on every worker.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

from ..errors import UsageError
from .run import Job, ScenarioResult, run_job

CONNECT_TIMEOUT_S = 10.0
SPAWN = "spawn"
Progress = Callable[[int], None]
"""Called with how many scenarios have just finished."""


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def run_serial(jobs: Sequence[Job], progress: Progress | None = None) -> list[list[ScenarioResult]]:
    out = []
    for job in jobs:
        out.append(run_job(job))
        if progress:
            progress(len(job.scenarios))
    return out


def run_local(jobs: Sequence[Job], workers: int, progress: Progress | None = None) -> list[list[ScenarioResult]]:
    """In ``workers`` local processes (one: in this process)."""
    if workers < 1:
        raise UsageError("--jobs must be at least 1")
    if workers == 1 or len(jobs) <= 1:
        return run_serial(jobs, progress)
    # Spawned, not forked: the parent may run threads (a progress bar), and a fork copies their locks.
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(SPAWN)) as pool:
        futures = [pool.submit(run_job, job) for job in jobs]
        out = []
        for job, fut in zip(jobs, futures, strict=True):  # in order: the results' order is the jobs'
            out.append(fut.result())
            if progress:
                progress(len(job.scenarios))
        return out


def run_dask(jobs: Sequence[Job], address: str, progress: Progress | None = None) -> list[list[ScenarioResult]]:
    """On the Dask distributed scheduler at ``address`` (``tcp://HOST:PORT``)."""
    try:
        from distributed import Client
    except ImportError:
        raise UsageError("--scheduler needs Dask distributed: pip install 'locomo[cluster]'") from None
    try:
        client = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    try:
        futures = client.map(run_job, list(jobs), pure=False)
        out = []
        for job, fut in zip(jobs, futures, strict=True):
            out.append(fut.result())
            if progress:
                progress(len(job.scenarios))
        return out
    finally:
        client.close()


__all__ = ["default_jobs", "run_dask", "run_local", "run_serial"]
