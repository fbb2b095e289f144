"""``evaluate``: the corpora on each set, run in parallel, summarised, judged, with the coverage atlas."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..compile.tables import Tables
from ..errors import UsageError
from .atlas import Atlas, build_atlas
from .corpora import ATLAS_CORPORA, DEFAULT_CORPORA, Scenario, build
from .judge import (
    DEFAULT_THRESHOLDS,
    Failure,
    Threshold,
    check,
    compare,
    mark,
    summarise,
)
from .metrics import regrets
from .parallel import Progress, default_jobs, run_dask, run_local
from .run import DT, Job, ScenarioResult, chunks, level_area

MAX_CHUNK = 24


@dataclass
class Evaluation:
    animsets: list[str]
    scenarios: list[Scenario]
    """Per set, in the order of ``results``."""
    results: list[ScenarioResult]
    summary: dict[str, dict[str, dict[str, float]]]
    thresholds: tuple[Threshold, ...]
    failures: list[Failure]
    atlases: dict[str, Atlas] = field(default_factory=dict)
    marks: dict[tuple[str, str], list[str]] = field(default_factory=dict)
    baseline: str | None = None
    tables: dict[str, Tables] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return not self.failures

    @property
    def exit_code(self) -> int:
        return 0 if self.passed else 1


def stances_of(tables: Tables) -> list[str]:
    return [n for i, n in enumerate(tables.state_names) if int(tables.states["kind"][i]) == 0]


def add_regrets(scenarios: Sequence[Scenario], results: Sequence[ScenarioResult]) -> None:
    """``duration_regret_s`` of straight scenarios, per set and facing (needs the whole sweep)."""
    groups: dict[tuple[str, float], dict[float, ScenarioResult]] = {}
    for s, r in zip(scenarios, results, strict=True):
        if s.corpus == "straight" and s.distance is not None and not r.error:
            groups.setdefault((r.animset, s.facing_offset or 0.0), {})[s.distance] = r
    for group in groups.values():
        values = regrets({d: r.metrics["duration_s"] for d, r in group.items()})
        for d, r in group.items():
            r.metrics["duration_regret_s"] = values[d]


def chosen_corpora(corpora: Sequence[str] | None, levels: Sequence[Path] = ()) -> list[str]:
    """The corpora a run uses: those named (the defaults when none), and ``levels`` with levels."""
    chosen = list(corpora) if corpora else list(DEFAULT_CORPORA) + (["levels"] if levels else [])
    if levels and "levels" not in chosen:
        chosen.append("levels")
    return chosen


def check_atlas(corpora: Sequence[str] | None, levels: Sequence[Path] = ()) -> None:
    """``UsageError`` before any run when the corpora give the coverage atlas nothing to draw."""
    if not set(chosen_corpora(corpora, levels)) & set(ATLAS_CORPORA):
        raise UsageError(f"--atlas needs the {' or '.join(ATLAS_CORPORA)} corpus")


def evaluate(sets: Sequence[tuple[str, Tables]], corpora: Sequence[str] | None = None, levels: Sequence[Path] = (),
             scenarios: int | None = None, seed: int = 0, jobs: int | None = None, scheduler: str | None = None,
             thresholds: Sequence[Threshold] = DEFAULT_THRESHOLDS, baseline: dict | None = None,
             dt: float = DT, progress: Progress | None = None,
             on_total: Callable[[int], None] | None = None) -> Evaluation:
    """Run the corpora on every (name, tables) set and judge the results."""
    if not sets:
        raise UsageError("no animation set to evaluate")
    chosen = chosen_corpora(corpora, levels)
    all_scenarios: list[Scenario] = []
    job_list: list[Job] = []
    workers = jobs if jobs is not None else default_jobs()
    if workers < 1:
        raise UsageError("--jobs must be at least 1")
    for level in levels:  # unreadable levels are usage errors here, not failed scenarios in the workers
        level_area(str(level))
    per_set: list[list[Scenario]] = []
    for _name, tables in sets:
        scen = build(chosen, stances_of(tables), tables.state_names[tables.default_state], levels, scenarios, seed)
        per_set.append(scen)
    total = sum(len(s) for s in per_set)
    if on_total:
        on_total(total)
    size = max(1, min(MAX_CHUNK, math.ceil(total / (max(workers, 1) * 4))))
    for (name, tables), scen in zip(sets, per_set, strict=True):
        data = tables.to_json_bytes()
        for chunk in chunks(scen, size):
            job_list.append(Job(name, data, chunk, dt))
        all_scenarios += scen
    if scheduler:
        nested = run_dask(job_list, scheduler, progress)
    else:
        nested = run_local(job_list, workers, progress)
    results = [r for rs in nested for r in rs]
    add_regrets(all_scenarios, results)
    summary = summarise(results)
    failures = check(results, summary, thresholds)
    if baseline is not None:
        failures += compare(results, baseline)
    names = [n for n, _t in sets]
    atlases = {n: build_atlas(n, results) for n in names
               if any(r.animset == n and r.corpus in ATLAS_CORPORA for r in results)}
    return Evaluation(names, all_scenarios, results, summary, tuple(thresholds), failures, atlases,
                      mark(results, failures), tables={n: t for n, t in sets})


__all__ = ["Evaluation", "add_regrets", "check_atlas", "chosen_corpora", "evaluate"]
