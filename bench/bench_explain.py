"""What explaining costs (toolkit.planning.explain): CPU time per explained segment against planning it.

Every path of the plan corpus (tests/data/plan_corpus.json.gz) planned, then explained segment by
segment (``explain_plan``: the plan again, and each segment's exhaustive re-run), per bundled set;
best of 3 CPU times (``time.process_time``: other processes share the cores). Explaining runs only
when asked (``plan --explain``, the ``--html`` pages), never inside ``plan``.

    python bench/bench_explain.py
"""

from __future__ import annotations

import gzip
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.planning import Planner  # noqa: E402
from toolkit.planning.explain import explain_plan  # noqa: E402

CORPUS = ROOT / "tests" / "data" / "plan_corpus.json.gz"


def best_of(fn, repeats: int = 3) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def plan(tables, paths, counts) -> None:  # type: ignore[no-untyped-def]
    planner = Planner(tables)
    counts["segments"] = sum(len(planner.plan(pts, fl).segments) for pts, fl in paths)


def explain(tables, paths, counts) -> None:  # type: ignore[no-untyped-def]
    planner = Planner(tables)
    counts["options"] = 0
    for pts, fl in paths:
        _plan, why = explain_plan(planner, pts, fl)
        counts["options"] += sum(len(e.options) for e in why)


def main() -> None:
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    corpus = json.loads(gzip.decompress(CORPUS.read_bytes()))
    print("| set | paths | segments | plan, CPU us per segment | explain, CPU us per segment | options weighed "
          "per segment (mean) |")
    print("|---|---|---|---|---|---|")
    for name in ("civilian", "sentry", "soldier"):
        tables = compile_file(ROOT / "animsets" / f"{name}.yaml").tables
        paths = [([tuple(x) for x in p["points"]], [frozenset(f) for f in p["flags"]]) for p in corpus["sets"][name]]
        counts = {"segments": 0, "options": 0}
        t_plan = best_of(lambda t=tables, ps=paths, c=counts: plan(t, ps, c))
        t_explain = best_of(lambda t=tables, ps=paths, c=counts: explain(t, ps, c))
        n = counts["segments"]
        print(f"| {name} | {len(paths)} | {n} | {t_plan / n * 1e6:.0f} | {t_explain / n * 1e6:.0f} "
              f"({t_explain / t_plan:.1f}x, the plan included) | {counts['options'] / n:.1f} |")


if __name__ == "__main__":
    main()
