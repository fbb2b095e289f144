"""Navigation benchmarks (issue 4): a 512 x 512 grid map query; the Moving AI scenarios.

    python bench/bench_navigation.py
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.errors import NavigationError  # noqa: E402
from toolkit.navigation import find_path, grid_level, load_grid_map  # noqa: E402

DATA = ROOT / "tests" / "data" / "levels"


def city_map(size: int = 512, seed: int = 3, count: int = 655, largest: int = 24) -> np.ndarray:
    """Passable grid with ``count`` random rectangular blocks up to ``largest`` cells wide."""
    rng = np.random.default_rng(seed)
    grid = np.ones((size, size), dtype=bool)
    for _ in range(count):
        w, h = rng.integers(1 if largest < 10 else 2, largest, size=2)
        x, y = rng.integers(0, size - w), rng.integers(0, size - h)
        grid[y:y + h, x:x + w] = False
    return grid


def grid_queries(grid: np.ndarray, label: str, queries: int = 300) -> None:
    start = time.perf_counter()
    level = grid_level(grid)
    load = time.perf_counter() - start
    free = np.argwhere(grid)
    rng = np.random.default_rng(11)
    times, lengths = [], []
    while len(times) < queries:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        t0 = time.perf_counter()
        try:
            path = find_path(level, (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5))
        except NavigationError:
            continue
        times.append(time.perf_counter() - t0)
        lengths.append(path.length)
    times.sort()
    print(f"| 512 x 512 {label} map, {grid.mean() * 100:.0f}% passable, {len(level.polys):,} rectangles "
          f"(built in {load:.2f} s) | {queries} random queries, mean length {statistics.mean(lengths):.0f} cells "
          f"| median **{statistics.median(times) * 1000:.2f} ms**, p90 {times[int(0.9 * len(times))] * 1000:.2f} ms, "
          f"max {times[-1] * 1000:.2f} ms |")


def moving_ai() -> None:
    for name in ("arena", "den312d"):
        level = load_grid_map(DATA / f"{name}.map")
        worst, count, times = 0.0, 0, []
        for line in (DATA / f"{name}.map.scen").read_text().splitlines()[1:]:
            f = line.split("\t")
            if len(f) < 9:
                continue
            sx, sy, gx, gy = map(int, f[4:8])
            optimal = float(f[8])
            t0 = time.perf_counter()
            path = find_path(level, (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5))
            times.append(time.perf_counter() - t0)
            if optimal > 0:
                worst = max(worst, path.length / optimal)
            count += 1
        print(f"| Moving AI {name} ({len(level.polys)} rectangles) | {count} scenarios | worst length / optimal "
              f"octile **{worst:.6f}** (published optima are rounded to 5 decimals) | median "
              f"{statistics.median(times) * 1000:.2f} ms |")


def main() -> None:
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    moving_ai()
    grid_queries(city_map(), "city (large blocks)")
    grid_queries(city_map(seed=5, count=512 * 512 // 60, largest=8), "scatter (small blocks)", 150)


if __name__ == "__main__":
    main()
