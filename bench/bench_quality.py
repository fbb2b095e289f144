"""The quality judge's throughput (issue 16): straight + corners for one set, with 1 and 2 processes.

    python bench/bench_quality.py [--set soldier] [--rounds 3] [--cluster]

Each round runs the library's ``evaluate`` with 1 and 2 local processes (and, with ``--cluster``, on
a loopback Dask cluster of two workers), in turn, so that machine noise hits them alike; then the
whole command ``locomo evaluate SET --corpus straight --corpus corners --jobs 2`` is timed from the
shell (start-up and compile included: the issue's 60 s target). Also checks that every runner gives
the same figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.quality import evaluate  # noqa: E402


def strip(ev):  # type: ignore[no-untyped-def]
    return [(r.id, {k: v for k, v in r.metrics.items() if k != "planning_us_per_segment"}) for r in ev.results]


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--set", default="soldier")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--cluster", action="store_true")
    args = ap.parse_args()
    tables = compile_file(ROOT / "animsets" / f"{args.set}.yaml").tables
    sets = [(args.set, tables)]
    corpora = ["straight", "corners"]
    print(f"machine: {machine()}; load: {os.getloadavg()}")
    runners: dict[str, dict] = {"1 process": {"jobs": 1}, "2 processes": {"jobs": 2}}
    cluster = None
    if args.cluster:
        from distributed import LocalCluster

        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=":0")
        runners["dask, 2 workers"] = {"scheduler": cluster.scheduler_address}
    times: dict[str, list[float]] = {k: [] for k in runners}
    cpu: dict[str, list[float]] = {k: [] for k in runners}
    reference = None
    n = 0
    for _ in range(args.rounds):
        for name, kw in runners.items():
            t0 = time.perf_counter()
            c0 = _cpu()
            ev = evaluate(sets, corpora, **kw)
            times[name].append(time.perf_counter() - t0)
            cpu[name].append(_cpu() - c0)  # this process and its finished worker processes
            n = len(ev.results)
            got = strip(ev)
            if reference is None:
                reference = got
            assert got == reference, f"{name} gave other figures"
    if cluster is not None:
        cluster.close()
    base = statistics.median(times["1 process"])
    for name, ts in times.items():
        med = statistics.median(ts)
        cpu_note = "" if name.startswith("dask") else f"; CPU {statistics.median(cpu[name]):.2f} s"
        print(f"{name:<16} {n} scenarios: median {med:.2f} s ({n / med:.0f} scenarios/s), runs "
              f"{', '.join(f'{t:.2f}' for t in ts)}; speed-up {base / med:.2f}x{cpu_note}")
    cmd = [sys.executable, str(ROOT / "cli.py"), "evaluate", str(ROOT / "animsets" / f"{args.set}.yaml"),
           "--corpus", "straight", "--corpus", "corners", "--jobs", "2", "-f", "json", "-o", os.devnull]
    walls = []
    for _ in range(args.rounds):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        walls.append(time.perf_counter() - t0)
    print(f"locomo evaluate {args.set} --corpus straight --corpus corners --jobs 2: "
          f"median {statistics.median(walls):.2f} s "
          f"(runs {', '.join(f'{t:.2f}' for t in walls)}); load after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
