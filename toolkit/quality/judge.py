"""Summaries, thresholds and baselines: what the figures of a run add up to, and whether they hold.

Per set and metric the summary gives p50, p95, max and total over the scenarios that have the metric.
A ``Threshold`` bounds one statistic of one metric (``share``: the metric's total over another
metric's total, e.g. stops where the path goes on per corner). It holds for a set's whole run and,
for shares and percentiles, for each group of it apart (a corpus, or one level: ``run.group_of``):
pooled over two maps, the sentry stopped at 4.6% of corners while on arena alone it stopped at 11%.
A group is judged apart once it is big enough that one event alone cannot fail it (a share's
denominator at least ``1 / limit``; ``GROUP_MIN_SCENARIOS`` scenarios for a percentile). The
defaults are the targets the bundled sets are held to (issue 17); ``[tool.locomo.evaluate]``
overrides them::

    [tool.locomo.evaluate]
    turn_warp_deg = {p95 = 8.0}                                  # tighter
    stops_where_path_goes_on = {share = 0.10, of = "corners"}
    final_heading_error_deg = false                              # not judged

A baseline (``write_baseline``) keeps every scenario's deterministic metrics and, apart, its timings;
``compare`` names each metric and the scenarios where a run is worse than the baseline beyond the
metric's noise band (timings: their set's median beyond ``TIMING_FACTOR`` times the baseline's).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, UsageError
from ..findings import printable
from .metrics import BY_NAME, METRIC_NAMES, TIMING_METRICS
from .run import ScenarioResult

STATS = ("p50", "p95", "max", "total", "share")
BASELINE_FORMAT = "locomo-evaluate-baseline"
BASELINE_VERSION = 1
DETERMINISTIC_BAND = 1e-6
"""Figures are rounded to 1e-6: a change smaller than that is noise."""
TIMING_FACTOR = 2.0
TIMING_FLOOR_US = 50.0
GROUP_MIN_SCENARIOS = 20
"""A percentile is judged on a group apart from ``GROUP_MIN_SCENARIOS`` scenarios up (p95 of fewer is the max)."""
GROUPED_STATS = frozenset({"share", "p50", "p95"})
"""The statistics a group can fail apart from its whole run (a max or a total of a part never exceeds the whole's)."""
HIGHER_IS_WORSE = frozenset(m for m in METRIC_NAMES if m not in {
    "corners", "segments", "distance_m", "duration_s", "speed_scale_min", "speed_scale_max",
    "playback_rate_min", "playback_rate_max"})
"""Metrics where a larger value is a worse motion (the rest describe the scenario or have a limit share)."""


@dataclass(frozen=True)
class Threshold:
    metric: str
    stat: str
    limit: float
    of: str | None = None

    def describe(self) -> str:
        if self.stat == "share":
            return f"{self.metric} per {self.of} <= {self.limit:g}"
        return f"{self.stat} {self.metric} <= {self.limit:g}"

    def as_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"metric": self.metric, "stat": self.stat, "limit": self.limit}
        if self.of:
            d["of"] = self.of
        return d


DEFAULT_THRESHOLDS: tuple[Threshold, ...] = (
    Threshold("final_position_error_m", "max", 0.02),
    Threshold("final_heading_error_deg", "max", 2.0),
    Threshold("stops_where_path_goes_on", "share", 0.05, "corners"),
    Threshold("failsafe_segments", "share", 0.02, "segments"),
    Threshold("duration_regret_s", "max", 0.25),
    Threshold("turn_warp_deg", "p95", 10.0),
    Threshold("wrong_foot_entries", "total", 0.0),
    Threshold("clearance_violation_frames", "total", 0.0),
    Threshold("heading_rate_over_limit_frames", "total", 0.0),
    Threshold("ends_in_other_stance", "total", 0.0),
    Threshold("unrequested_stance_changes", "total", 0.0),
)


@dataclass
class Failure:
    animset: str
    metric: str
    value: float
    threshold: float
    scenarios: list[str]
    kind: str = "threshold"
    """threshold, regression, timing, baseline (scenarios the baseline lacks) or error."""
    stat: str = "max"
    detail: str = ""
    group: str = ""
    """The group that fails apart (``run.group_of``: ``levels/arena.map``); "" the set's whole run."""

    def as_dict(self) -> dict[str, Any]:
        return {"animset": self.animset, "metric": self.metric, "value": _num(self.value),
                "threshold": _num(self.threshold), "scenarios": self.scenarios, "kind": self.kind,
                "stat": self.stat, "detail": self.detail, "group": self.group}


def _num(v: float) -> float | None:
    return None if isinstance(v, float) and not math.isfinite(v) else v


# -- configuration ---------------------------------------------------------------------------------

def parse_thresholds(table: Any, source: str) -> tuple[Threshold, ...]:
    """The defaults with a ``[tool.locomo.evaluate]`` table's overrides applied."""
    if not isinstance(table, dict):
        raise UsageError(f"{source}: [tool.locomo.evaluate] must be a table")
    by_metric: dict[str, list[Threshold]] = {}
    for t in DEFAULT_THRESHOLDS:
        by_metric.setdefault(t.metric, []).append(t)
    for metric, value in table.items():
        if metric not in BY_NAME:
            raise UsageError(f"{source}: [tool.locomo.evaluate] names unknown metric '{metric}' (docs/quality.md "
                             "lists them)")
        if value is False:
            by_metric.pop(metric, None)
            continue
        if not isinstance(value, dict) or not value:
            raise UsageError(f"{source}: {metric} must be a table such as {{max = 1.0}} or false")
        of = value.get("of")
        if not any(stat != "of" for stat in value):
            raise UsageError(f"{source}: {metric} names no statistic; give one of {', '.join(STATS)}, "
                             "such as {max = 1.0}")
        if "of" in value and "share" not in value:
            raise UsageError(f"{source}: {metric}: of = ... belongs to a share; add share = LIMIT or drop it")
        new: list[Threshold] = []
        for stat, limit in value.items():
            if stat == "of":
                continue
            if stat not in STATS:
                raise UsageError(f"{source}: {metric}: unknown statistic '{stat}'; use {', '.join(STATS)}")
            if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not math.isfinite(limit):
                raise UsageError(f"{source}: {metric}.{stat} must be a finite number")
            if stat == "share" and (not isinstance(of, str) or of not in BY_NAME):
                raise UsageError(f"{source}: {metric}: a share needs of = \"METRIC\" (a known metric)")
            new.append(Threshold(metric, stat, float(limit), of if stat == "share" else None))
        by_metric[metric] = new
    return tuple(t for ts in by_metric.values() for t in ts)


def find_thresholds(start: str | Path = ".") -> tuple[tuple[Threshold, ...], str | None]:
    """Thresholds from the project configuration the validator reads (``validate.config.find_config``:
    the nearest ``locomo.toml``, with ``[evaluate]``, or ``pyproject.toml`` with ``[tool.locomo]``,
    with ``[tool.locomo.evaluate]``) at or above ``start``; the defaults when it has no such table."""
    from ..validate.config import _read_toml, find_config

    found = find_config(start)
    if found is None:
        return DEFAULT_THRESHOLDS, None
    data = _read_toml(found)
    if found.name == "pyproject.toml":
        tool = data.get("tool")
        locomo = tool.get("locomo") if isinstance(tool, dict) else None
        if not isinstance(locomo, dict):
            raise UsageError(f"{found}: [tool.locomo] must be a table")
        table = locomo.get("evaluate")
    else:
        table = data.get("evaluate")
    if table is None:
        return DEFAULT_THRESHOLDS, None
    return parse_thresholds(table, str(found)), str(found)


# -- summary and thresholds -------------------------------------------------------------------------

def summarise(results: Sequence[ScenarioResult]) -> dict[str, dict[str, dict[str, float]]]:
    """Per set, per metric: p50, p95, max, total (and n, the scenarios that have it)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for animset in dict.fromkeys(r.animset for r in results):
        rs = [r for r in results if r.animset == animset and not r.error]
        per: dict[str, dict[str, float]] = {}
        for metric in METRIC_NAMES:
            values = np.array([r.metrics[metric] for r in rs if metric in r.metrics], dtype=np.float64)
            if not len(values):
                continue
            per[metric] = {"p50": _r(np.percentile(values, 50)), "p95": _r(np.percentile(values, 95)),
                           "max": _r(values.max()), "total": _r(values.sum()), "n": int(len(values))}
        out[animset] = per
    return out


def _r(v: float) -> float:
    return round(float(v), 6) + 0.0


def check(results: Sequence[ScenarioResult], summary: dict[str, dict[str, dict[str, float]]],
          thresholds: Iterable[Threshold]) -> list[Failure]:
    failures: list[Failure] = []
    for animset, per in summary.items():
        rs = [r for r in results if r.animset == animset]
        broken = [r.id for r in rs if r.error]
        if broken:
            failures.append(Failure(animset, "error", float(len(broken)), 0.0, broken, "error", "total",
                                    "scenarios that could not be planned or played"))
        groups = list(dict.fromkeys(r.group for r in rs if not r.error))
        parts = {g: [r for r in rs if r.group == g] for g in groups} if len(groups) > 1 else {}
        part_summaries = {g: summarise(part)[animset] for g, part in parts.items()}  # once a group, not a threshold
        for t in thresholds:
            if t.metric not in per:
                continue
            failures += _held(animset, t, rs, per, "")
            if t.stat in GROUPED_STATS:
                for g, part in parts.items():
                    failures += _held(animset, t, part, part_summaries[g], g)
    return failures


def _held(animset: str, t: Threshold, rs: Sequence[ScenarioResult], per: dict[str, dict[str, float]],
          group: str) -> list[Failure]:
    """``t`` on the scenarios ``rs`` (summarised as ``per``): [] when it holds (or, for a group, when the
    group is too small to be judged apart), else its failure naming the scenarios that count."""
    s = per.get(t.metric)
    if s is None:
        return []
    if t.stat == "share":
        denom = per.get(t.of or "", {}).get("total", 0.0)
        if group and denom * t.limit < 1.0:
            return []
        value = s["total"] / denom if denom > 0 else 0.0
        named = [r.id for r in rs if r.metrics.get(t.metric, 0) > 0]
    else:
        if group and s["n"] < GROUP_MIN_SCENARIOS:
            return []
        value = s[t.stat]
        named = [r.id for r in rs if r.metrics.get(t.metric, -math.inf) > t.limit + 1e-12] \
            if t.stat != "total" else [r.id for r in rs if r.metrics.get(t.metric, 0) > 0]
    if value <= t.limit + 1e-12:
        return []
    return [Failure(animset, t.metric, _r(value), t.limit, named, "threshold", t.stat,
                    t.describe() + (f" on {group}" if group else ""), group)]


def mark(results: Sequence[ScenarioResult], failures: Sequence[Failure]) -> dict[tuple[str, str], list[str]]:
    """Per (set, scenario id): the metrics it is named under in the failures."""
    out: dict[tuple[str, str], list[str]] = {(r.animset, r.id): [] for r in results}
    for f in failures:
        for sid in f.scenarios:
            names = out.setdefault((f.animset, sid), [])
            if f.metric not in names:
                names.append(f.metric)
    return out


# -- baselines ----------------------------------------------------------------------------------------

def baseline_doc(results: Sequence[ScenarioResult]) -> dict[str, Any]:
    scenarios: dict[str, dict[str, float]] = {}
    timings: dict[str, dict[str, float]] = {}
    for r in results:
        key = f"{r.animset}|{r.id}"
        scenarios[key] = {k: v for k, v in r.metrics.items() if k not in TIMING_METRICS}
        timings[key] = {k: v for k, v in r.metrics.items() if k in TIMING_METRICS}
    return {"format": BASELINE_FORMAT, "version": BASELINE_VERSION, "scenarios": scenarios, "timings": timings}


MAX_BASELINE_BYTES = 64 * 1024 * 1024


def _figures(table: Any, path: Path, name: str) -> dict[str, dict[str, float]]:
    if not isinstance(table, dict):
        raise InputError(f"{path}: not a locomo evaluate baseline ('{name}' must be an object of scenarios)")
    for key, metrics in table.items():
        if not isinstance(metrics, dict) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in metrics.values()):
            raise InputError(f"{path}: not a locomo evaluate baseline ('{name}' entry {printable(key)[:80]!r} "
                             "must map metric names to numbers)")
    return table


def read_baseline(path: Path) -> dict[str, Any]:
    """A baseline written by ``--write-baseline``, read (bounded, regular files only) and checked for
    shape before anything runs; an ``InputError`` saying what is wrong otherwise."""
    from ..io import load_json, read_input

    doc = load_json(read_input(path, "baseline", MAX_BASELINE_BYTES), str(path))
    if not isinstance(doc, dict) or doc.get("format") != BASELINE_FORMAT:
        raise InputError(f"{path}: not a locomo evaluate baseline (write one with --write-baseline)")
    if doc.get("version") != BASELINE_VERSION:
        raise InputError(f"{path}: baseline version {printable(str(doc.get('version')))[:40]}; this locomo reads "
                         f"{BASELINE_VERSION}")
    _figures(doc.get("scenarios"), path, "scenarios")
    _figures(doc.get("timings", {}), path, "timings")
    return doc


def compare(results: Sequence[ScenarioResult], baseline: dict[str, Any]) -> list[Failure]:
    """Regressions against a baseline: per set and metric, the scenarios now worse beyond the band."""
    base = baseline["scenarios"]
    worse: dict[tuple[str, str], list[tuple[str, float]]] = {}
    missing: dict[str, list[str]] = {}
    for r in results:
        old = base.get(f"{r.animset}|{r.id}")
        if not isinstance(old, dict):
            missing.setdefault(r.animset, []).append(r.id)
            continue
        for metric, value in r.metrics.items():
            known = isinstance(old.get(metric), (int, float))
            if metric not in HIGHER_IS_WORSE or metric in TIMING_METRICS or not known:
                continue
            if value > old[metric] + DETERMINISTIC_BAND:
                worse.setdefault((r.animset, metric), []).append((r.id, value - old[metric]))
    failures = [Failure(animset, metric, _r(max(d for _s, d in items)), DETERMINISTIC_BAND, [s for s, _d in items],
                        "regression", "max", f"worse than the baseline in {len(items)} scenario(s)")
                for (animset, metric), items in worse.items()]
    for animset, ids in missing.items():  # a baseline of other scenarios (or sets) compares nothing
        n = sum(1 for r in results if r.animset == animset)
        failures.append(Failure(animset, "baseline", float(len(ids)), 0.0, ids, "baseline", "total",
                                f"{len(ids)} of {n} scenario(s) are not in the baseline; write it again "
                                "with --write-baseline"))
    old_t = baseline.get("timings", {})
    for animset in dict.fromkeys(r.animset for r in results):
        for metric in sorted(TIMING_METRICS):
            now = [r.metrics[metric] for r in results if r.animset == animset and metric in r.metrics]
            was = [v[metric] for k, v in old_t.items() if k.startswith(animset + "|") and isinstance(v, dict)
                   and metric in v]
            if not now or not was:
                continue
            limit = float(np.median(was)) * TIMING_FACTOR + TIMING_FLOOR_US
            median = float(np.median(now))
            if median > limit:
                failures.append(Failure(animset, metric, _r(median), _r(limit), [], "timing", "p50",
                                        f"median {median:g} against the baseline's {float(np.median(was)):g}"))
    return failures


__all__ = ["DEFAULT_THRESHOLDS", "Failure", "Threshold", "baseline_doc", "check", "compare", "find_thresholds",
           "mark", "parse_thresholds", "read_baseline", "summarise"]
