"""Executor benchmarks (issue 6): accuracy over many runs, limits, foot slide, cost per frame.

    python bench/bench_execution.py [--runs 100]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.execution import BatchExecutor, Executor  # noqa: E402
from toolkit.navigation import ProcessOptions, load_grid_map, load_obj, path_on_level, segment_walkable  # noqa: E402
from toolkit.planning import Planner  # noqa: E402


def run_many(tables, level, pairs):  # type: ignore[no-untyped-def]
    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    executor = Executor(tables, walkable=lambda p, q: segment_walkable(level, p, q))
    rows, frames, seconds, inside = [], 0, 0.0, True
    for a, b in pairs:
        result = path_on_level(level, a, b, options)
        if len(result.path.points) < 2:
            continue
        plan = planner.plan(result.path.points, result.path.flags)
        start = time.perf_counter()
        sim = executor.run(plan, result.path.points, result.path.flags)
        seconds += time.perf_counter() - start
        frames += len(sim.frames)
        rows.append(sim.metrics)
        st = tables.states
        for f in sim.frames:
            if f.kind == "transfer":
                gait = executor.gait_of_loop[f.clip]
                lo, hi = st["speed_scale"][gait]
                if not lo - 1e-9 <= f.speed_scale <= hi + 1e-9:
                    inside = False
    return rows, frames, seconds, inside


def describe(values: list[float]) -> str:
    v = np.array(values)
    return f"median {np.median(v):.4g}, p95 {np.percentile(v, 95):.4g}, max {v.max():.4g}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=100)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    tables = compile_file(ROOT / "animsets" / "soldier.yaml").tables
    courtyard = load_obj(ROOT / "toolkit" / "levels" / "courtyard.obj")
    rows, frames, seconds, inside = run_many(tables, courtyard, [([2.0, 0.0, 2.0], [28.0, 0.0, 18.0])])
    m = rows[0]
    print(f"| bundled courtyard (run, turn, jump, stop) | final position error {m['final_position_error_m']} m, "
          f"heading error {m['final_heading_error_deg']} deg, foot slide {m['foot_slide_cm_per_m']} cm/m before IK, "
          f"{m['foot_slide_after_ik_cm_per_m']} after | speed scale inside limits every frame: {inside} |")
    level = load_grid_map(ROOT / "tests" / "data" / "levels" / "den312d.map")
    free = np.argwhere(level.passable)
    rng = np.random.default_rng(21)
    pairs = []
    while len(pairs) < args.runs:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        if abs(int(a[0]) - int(b[0])) + abs(int(a[1]) - int(b[1])) > 10:
            pairs.append(([a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5]))
    rows, frames, seconds, inside = run_many(tables, level, pairs)
    pos = [r["final_position_error_m"] for r in rows]
    head = [r["final_heading_error_deg"] for r in rows]
    print(f"| Moving AI den312d, {len(rows)} random start/goal pairs, soldier | final position error: "
          f"{describe(pos)} m; heading error: {describe(head)} deg | within 2 cm and 2 deg: "
          f"{sum(p <= 0.02 for p in pos)}/{len(rows)} and {sum(h <= 2.0 for h in head)}/{len(rows)} |")
    print(f"| same runs | foot slide before IK: {describe([r['foot_slide_cm_per_m'] for r in rows])} cm/m; after IK: "
          f"{describe([r['foot_slide_after_ik_cm_per_m'] for r in rows])} cm/m | speed scale inside limits every "
          f"frame: {inside}; re-plans {sum(r['replans'] for r in rows)}, fail-safe clips "
          f"{sum(r['failsafes'] for r in rows)} |")
    print(f"| cost, one character at a time (Executor) | {frames:,} frames in {seconds:.2f} s: "
          f"{seconds / frames * 1e6:.1f} us per character per frame |")
    batch(tables, level, free, rng)


def batch(tables, level, free, rng, size: int = 1000) -> None:  # type: ignore[no-untyped-def]
    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    plans, goals = [], []
    while len(plans) < size:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        path = path_on_level(level, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        if len(path.points) >= 2:
            plans.append(planner.plan(path.points, path.flags))
            goals.append(path.points[-1])
    start = time.perf_counter()
    result = BatchExecutor(tables).run(plans, goals)
    seconds = time.perf_counter() - start
    frames = int(result.frames.sum())
    worst = max(m["final_position_error_m"] for m in result.metrics)
    print(f"| cost, a batch of {size:,} characters (BatchExecutor, same frames as Executor) | {frames:,} character "
          f"frames in {seconds:.2f} s: **{seconds / frames * 1e6:.2f} us per character per frame**, amortised; "
          f"worst final position error {worst} m |")


if __name__ == "__main__":
    main()
