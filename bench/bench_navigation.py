"""Navigation benchmarks (issues 4, 18, 21), side by side in one run.

    python bench/bench_navigation.py [--queries N]

1. Every Moving AI scenario of tests/data/levels (arena, den312d): the shortest path (Polyanya)
   against the published octile optimum and an independent visibility-graph oracle
   (bench/visibility_oracle.py); blocked cells crossed; with a 0.3 radius, the least distance from
   a path point to a wall.
2. The Recast navmesh of tests/data: the shortest path against Detour's on its 300 stored queries.
3. 512 x 512 maps generated here deterministically in Moving AI format (rooms, a maze, random
   obstacles; no 512 x 512 map ships with the project): random queries timed in-process,
   Polyanya and the earlier A* + funnel ("taut") on the same queries, alternating.
4. Sliced queries: the time of one ``PathQuery.update(STEPS)`` slice (the runtime's slice size).
5. The compiled search's start-up: compiling it with an empty numba cache (a fresh clone's first
   run), loading it from the cache (every later process), and the CLI's ``path`` command both ways.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from visibility_oracle import VisibilityOracle, clearance, crosses_blocked  # noqa: E402

from common import ROOT, machine  # noqa: E402
from toolkit.errors import NavigationError  # noqa: E402
from toolkit.navigation import PathQuery, find_path, load_grid_map, load_obj  # noqa: E402

DATA = ROOT / "tests" / "data" / "levels"
SLICE_STEPS = 256  # toolkit/runtime/paths.py's SLICE_STEPS


# -- generated 512 x 512 maps --------------------------------------------------------------------------

def rooms_map(size: int = 512, room: int = 32, door: int = 4, seed: int = 1) -> np.ndarray:
    """Square rooms with one-cell walls and a door in each wall at a random place."""
    rng = np.random.default_rng(seed)
    grid = np.ones((size, size), dtype=bool)
    for k in range(0, size, room):
        grid[k, :] = False
        grid[:, k] = False
    for r in range(0, size, room):
        for c in range(0, size, room):
            if c + room < size:  # door in the east wall
                d = r + 1 + int(rng.integers(0, room - door - 1))
                grid[d:d + door, c + room] = True
            if r + room < size:  # door in the south wall
                d = c + 1 + int(rng.integers(0, room - door - 1))
                grid[r + room, d:d + door] = True
    return grid


def maze_map(size: int = 512, cell: int = 16, wall: int = 4, seed: int = 2) -> np.ndarray:
    """A perfect maze (depth-first) of corridors ``cell - wall`` wide."""
    rng = np.random.default_rng(seed)
    n = size // cell
    grid = np.zeros((size, size), dtype=bool)
    seen = np.zeros((n, n), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True

    def open_cell(r: int, c: int) -> None:
        grid[r * cell + wall:(r + 1) * cell, c * cell + wall:(c + 1) * cell] = True

    open_cell(0, 0)
    while stack:
        r, c = stack[-1]
        options = [(r + dr, c + dc) for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
                   if 0 <= r + dr < n and 0 <= c + dc < n and not seen[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        nr, nc = options[int(rng.integers(len(options)))]
        seen[nr, nc] = True
        open_cell(nr, nc)
        r0, r1 = sorted((r, nr))
        c0, c1 = sorted((c, nc))
        grid[r0 * cell + wall:(r1 + 1) * cell, c0 * cell + wall:(c1 + 1) * cell] = True
        stack.append((nr, nc))
    return grid


def obstacles_map(size: int = 512, seed: int = 3, count: int = 655, largest: int = 24) -> np.ndarray:
    """Random rectangular blocks up to ``largest`` cells wide."""
    rng = np.random.default_rng(seed)
    grid = np.ones((size, size), dtype=bool)
    for _ in range(count):
        w, h = rng.integers(1 if largest < 10 else 2, largest, size=2)
        x, y = rng.integers(0, size - w), rng.integers(0, size - h)
        grid[y:y + h, x:x + w] = False
    return grid


def write_map(grid: np.ndarray, path: Path) -> Path:
    rows = ["".join("." if v else "@" for v in row) for row in grid]
    path.write_text(f"type octile\nheight {grid.shape[0]}\nwidth {grid.shape[1]}\nmap\n" + "\n".join(rows) + "\n")
    return path


# -- checks ---------------------------------------------------------------------------------------------

def moving_ai() -> None:
    print("| map | scenarios | longer than octile | worst length / oracle - 1 | blocked cells crossed | "
          "radius 0.3: least clearance | median query |")
    print("|---|---|---|---|---|---|---|")
    for name in ("arena", "den312d"):
        level = load_grid_map(DATA / f"{name}.map")
        oracle = VisibilityOracle(level.passable)
        longer, worst, crossed, least, times, count = 0, 0.0, 0, math.inf, [], 0
        for line in (DATA / f"{name}.map.scen").read_text().splitlines()[1:]:
            f = line.split("\t")
            if len(f) < 9:
                continue
            a, b = (int(f[4]) + 0.5, int(f[5]) + 0.5), (int(f[6]) + 0.5, int(f[7]) + 0.5)
            t0 = time.perf_counter()
            path = find_path(level, a, b)
            times.append(time.perf_counter() - t0)
            optimal = float(f[8])
            longer += path.length > optimal * (1 + 1e-5) + 1e-9  # the published optima have 5 decimals
            expected = oracle.shortest(a, b)
            worst = max(worst, abs(path.length - expected) / max(expected, 1e-12))
            crossed += any(crosses_blocked(level.passable, p, q) for p, q in zip(path.points, path.points[1:],
                                                                                  strict=False))
            kept = find_path(level, a, b, radius=0.3)
            least = min(least, clearance(level.passable, kept.points))
            count += 1
        print(f"| {name} | {count} | {longer} | {worst:.1e} | {crossed} | {least:.6f} | "
              f"{statistics.median(times) * 1000:.2f} ms |")


def navmesh_vs_detour() -> None:
    level = load_obj(DATA / "nav_test.navmesh.obj")
    queries = json.loads((DATA / "nav_test.detour-paths.json").read_text())["queries"]
    longer, shorter, worst = 0, 0, 0.0
    for q in queries:
        s, g = q["start"], q["goal"]
        path = find_path(level, (s[0], s[2]), (g[0], g[2]), s[1], g[1])
        corners = q["detour_corners"]
        detour = sum(math.dist(p, r) for p, r in zip(corners, corners[1:], strict=False))
        longer += path.length > detour * (1 + 1e-6) + 1e-5  # Detour's float32, corners stored to 6 decimals
        shorter += path.length < detour * (1 - 1e-6)
        worst = max(worst, path.length / detour - 1 if detour > 0 else 0.0)
    print(f"\nRecast navmesh, {len(queries)} Detour queries: longer than Detour {longer}, shorter {shorter}, "
          f"worst length / Detour - 1 = {worst:.1e}")


def earlier_navigation(rev: str):  # type: ignore[no-untyped-def]
    """``toolkit.navigation`` as revision ``rev`` has it, importable beside this tree's (its whole
    ``toolkit`` package extracted as ``toolkit_before``), to time both side by side in one process on
    the same queries. Its compiled search is cached in the temporary copy."""
    import importlib
    import subprocess

    where = Path(tempfile.mkdtemp())
    archive = subprocess.run(["git", "archive", rev, "toolkit"], cwd=ROOT, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    (where / "toolkit").rename(where / "toolkit_before")
    sys.path.insert(0, str(where))
    return importlib.import_module("toolkit_before.navigation")


def generated(queries: int, before: str | None = None) -> None:
    """Times are this process's CPU time (``time.process_time``): the machine is shared, and wall
    time counts what the other processes took. Every mesh is set up before timing (as a runtime
    does at load, ``prepare_mesh``)."""
    from toolkit.navigation.anyangle import prepare_mesh

    earlier = earlier_navigation(before) if before else None
    head = f" | before ({before}) median / p95 | before / after median" if earlier else ""
    print(f"\n| 512 x 512 map | rectangles | {queries} queries: shortest median / p95 / max | taut (A* + funnel) "
          f"median / p95 | shortest / taut length | slice of {SLICE_STEPS} steps: median / max{head} |")
    print("|---|---|---|---|---|---|" + ("---|---|" if earlier else ""))
    clock = time.process_time
    with tempfile.TemporaryDirectory() as tmp:
        for label, grid in (("rooms", rooms_map()), ("maze", maze_map()), ("random obstacles", obstacles_map())):
            level = load_grid_map(write_map(grid, Path(tmp) / f"{label.replace(' ', '_')}.map"))
            prepare_mesh(level)
            old_level = None
            if earlier:
                old_level = earlier.load_grid_map(Path(tmp) / f"{label.replace(' ', '_')}.map")
                earlier.anyangle.prepare_mesh(old_level)
            # One component: queries between cells that reach each other.
            free = np.argwhere(grid)
            rng = np.random.default_rng(11)
            shortest, taut, ratio, slices, old = [], [], [], [], []
            while len(shortest) < queries:
                a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
                pa, pb = (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5)
                try:
                    t0 = clock()
                    one = find_path(level, pa, pb)
                    t1 = clock()
                    other = find_path(level, pa, pb, corridor="taut")
                    t2 = clock()
                except NavigationError:
                    continue
                if earlier:
                    t3 = clock()
                    then = earlier.find_path(old_level, pa, pb)
                    old.append(clock() - t3)
                    assert then.points == one.points, (pa, pb)
                shortest.append(t1 - t0)
                taut.append(t2 - t1)
                ratio.append(one.length / other.length if other.length > 0 else 1.0)
                query = PathQuery(level, pa, pb)
                while True:
                    s0 = clock()
                    done = query.update(SLICE_STEPS)
                    slices.append(clock() - s0)
                    if done:
                        break
                assert query.result().points == one.points
            shortest.sort()
            taut.sort()
            old.sort()
            ms = 1000.0
            tail = f" {statistics.median(old) * ms:.2f} / {old[int(0.95 * len(old))] * ms:.2f} ms | " \
                   f"{statistics.median(old) / statistics.median(shortest):.2f}x |" if old else ""
            print(f"| {label} | {len(level.polys):,} | **{statistics.median(shortest) * ms:.2f}** / "
                  f"{shortest[int(0.95 * len(shortest))] * ms:.2f} / {shortest[-1] * ms:.2f} ms | "
                  f"{statistics.median(taut) * ms:.2f} / {taut[int(0.95 * len(taut))] * ms:.2f} ms | "
                  f"mean {statistics.mean(ratio):.4f}, worst {max(ratio):.4f} | "
                  f"{statistics.median(slices) * ms:.3f} / {max(slices) * ms:.2f} ms |{tail}")


def crowd_map(queries: int, before: str | None, rounds: int) -> None:
    """Issue 15's crowd level (the 247 x 167 rooms map of bench/gen_level.py, seed 312): what one path
    costs a crowd, stage by stage, as ``runtime.paths.PathJob`` does it (both ends located, the whole
    query, the raw path, processing with the soldier set's options), CPU microseconds a path, this
    tree and ``before`` alternately on the same random ends; then the same queries through one
    ``QueryBatch`` (one run, and runs of the runtime's slice)."""
    import random

    from gen_level import generate
    from gen_level import write_map as write_rows

    from toolkit.compile.compiler import compile_file
    from toolkit.navigation import anyangle, search

    trees = {"after": sys.modules["toolkit.navigation"]}
    if before:
        trees[f"before ({before})"] = earlier_navigation(before)
    tables = compile_file(ROOT / "animsets" / "soldier.yaml").tables
    clock = time.process_time
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rooms247x167.map"
        write_rows(path, generate(247, 167, 312))
        levels = {name: nav.load_grid_map(path) for name, nav in trees.items()}
    meshes = {name: trees[name].anyangle.prepare_mesh(level) for name, level in levels.items()}
    level = levels["after"]
    free = np.argwhere(level.grid >= 0)
    rng = random.Random(5)
    ends = []
    for _ in range(queries):
        a, b = free[rng.randrange(len(free))], free[rng.randrange(len(free))]
        ends.append(((a[1] + rng.random(), a[0] + rng.random()), (b[1] + rng.random(), b[0] + rng.random())))
    print(f"\nCrowd level (247 x 167 rooms, {len(level.polys)} rectangles), {queries} random queries, "
          f"CPU us a path (best of {rounds} rounds, the trees alternating):\n")
    print("| tree | locate both ends | query (search) | raw path | processing | all | expansions mean / p50 / p95 |")
    print("|---|---|---|---|---|---|---|")
    best: dict[str, list[float]] = {name: [math.inf] * 4 for name in trees}
    points: dict[str, list[list[tuple[float, float]]]] = {}
    expansions: dict[str, list[int]] = {}
    for _ in range(rounds):
        for name, nav in trees.items():
            lv, mesh = levels[name], meshes[name]
            options = nav.process.ProcessOptions.from_tables(tables)
            spent = [0.0] * 4
            got, steps = [], []
            for pa, pb in ends:
                t0 = clock()
                la = nav.search.locate(lv, pa, None, "start")
                lb = nav.search.locate(lv, pb, None, "goal")
                t1 = clock()
                query = nav.anyangle.Query(mesh, la.point, la.poly, lb.point, lb.poly)
                query.run(1 << 40)
                t2 = clock()
                corridor = nav.search.Corridor(query.polys, [(p.left, p.right) for p in query.portals()])
                raw = nav.search.RawPath(la, lb, corridor, query.points,
                                         nav.search.heights_along(lv, query.polys, query.points))
                t3 = clock()
                nav.process.process_path(lv, raw, options)
                t4 = clock()
                for k, dt in enumerate((t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
                    spent[k] += dt
                got.append(query.points)
                steps.append(query.steps)
            best[name] = [min(b, s) for b, s in zip(best[name], spent, strict=True)]
            points[name], expansions[name] = got, steps
    for name in trees:
        us = [v / queries * 1e6 for v in best[name]]
        s = sorted(expansions[name])
        print(f"| {name} | {us[0]:.1f} | {us[1]:.1f} | {us[2]:.1f} | {us[3]:.1f} | **{sum(us):.1f}** | "
              f"{statistics.mean(s):.1f} / {s[len(s) // 2]} / {s[int(0.95 * len(s))]} |")
    for name in trees:
        if name != "after":
            same = sum(a == b for a, b in zip(points[name], points["after"], strict=True))
            worst = max(abs(_length(a) - _length(b)) for a, b in zip(points[name], points["after"], strict=True))
            print(f"\nThe same points as {name}: {same} of {queries} (length difference at most {worst:.1e} m)")
    located = [(search.locate(level, pa), search.locate(level, pb)) for pa, pb in ends]
    mesh = meshes["after"]
    print("\n| `QueryBatch` of all the queries | runs | CPU us a query | the same paths as `Query` |")
    print("|---|---|---|---|")
    want = []
    for la, lb in located:
        query = anyangle.Query(mesh, la.point, la.poly, lb.point, lb.poly)
        query.run(1 << 40)
        want.append((query.points, query.polys, query.entries))
    for budget in (1 << 40, SLICE_STEPS):
        spent_best = math.inf
        for _ in range(rounds):
            batch = anyangle.QueryBatch(mesh)
            for la, lb in located:
                batch.add(la.point, la.poly, lb.point, lb.poly)
            runs = 0
            t0 = clock()
            while not batch.done:
                batch.run(budget)
                runs += 1
            spent_best = min(spent_best, clock() - t0)
            same = all(batch.path(q) == want[q] for q in range(len(want)))
            batch.close()
        label = "one run" if budget > SLICE_STEPS else f"runs of {budget} expansions"
        print(f"| {label} | {runs} | {spent_best / queries * 1e6:.1f} | {same} |")


def _length(points) -> float:  # type: ignore[no-untyped-def]
    return sum(math.dist(a, b) for a, b in zip(points, points[1:], strict=False))


def octile_distances(grid: np.ndarray, source: tuple[int, int]) -> np.ndarray:
    """Octile shortest distances from cell ``source`` (row, col) to every cell, as the Moving AI
    benchmarks count them: 8 moves, diagonals only where both cells beside them are passable."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    rows, cols = grid.shape
    ids = np.arange(rows * cols).reshape(rows, cols)
    heads, tails, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = 0, rows - dr
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = grid[r0:r1, c0:c1] & grid[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:  # no corner cutting
            a = a & grid[r0 + dr:r1 + dr, c0:c1] & grid[r0:r1, c0 + dc:c1 + dc]
        u = ids[r0:r1, c0:c1][a]
        v = ids[r0 + dr:r1 + dr, c0 + dc:c1 + dc][a]
        heads += [u, v]
        tails += [v, u]
        weights += [np.full(2 * len(u), math.sqrt(2.0) if dr and dc else 1.0)]
    graph = coo_matrix((np.concatenate(weights), (np.concatenate(heads), np.concatenate(tails))),
                       shape=(rows * cols, rows * cols)).tocsr()
    return dijkstra(graph, indices=int(ids[source]))


def clearance_cost(queries: int) -> None:
    """Length with a 0.3 radius against the octile optimum (Moving AI's published one on arena, an
    octile Dijkstra on the generated maps) and against the shortest length without a radius, on
    the open maps (arena, random obstacles) and the rooms map."""
    from toolkit.navigation import grid_level

    print("| map | queries | radius 0.3 length / octile optimum: mean / worst | radius 0.3 / shortest: mean / worst |")
    print("|---|---|---|---|")
    arena = load_grid_map(DATA / "arena.map")
    to_octile, to_shortest = [], []
    for line in (DATA / "arena.map.scen").read_text().splitlines()[1:]:
        f = line.split("\t")
        if len(f) < 9:
            continue
        a, b = (int(f[4]) + 0.5, int(f[5]) + 0.5), (int(f[6]) + 0.5, int(f[7]) + 0.5)
        try:
            kept = find_path(arena, a, b, radius=0.3)
        except NavigationError:
            continue  # an end closer than 0.3 to a wall
        to_octile.append(kept.length / float(f[8]) if float(f[8]) > 0 else 1.0)
        to_shortest.append(kept.length / max(find_path(arena, a, b).length, 1e-9))
    print(f"| arena (Moving AI) | {len(to_octile)} of 160 | {statistics.mean(to_octile):.4f} / {max(to_octile):.4f} | "
          f"{statistics.mean(to_shortest):.4f} / {max(to_shortest):.4f} |")
    for label, grid in (("random obstacles 512", obstacles_map()), ("rooms 512", rooms_map())):
        level = grid_level(grid)
        free = np.argwhere(grid)
        rng = np.random.default_rng(5)
        to_octile, to_shortest = [], []
        while len(to_octile) < queries:
            a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
            pa, pb = (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5)
            try:
                kept = find_path(level, pa, pb, radius=0.3)
            except NavigationError:
                continue
            octile = float(octile_distances(grid, (int(a[0]), int(a[1])))[int(b[0]) * grid.shape[1] + int(b[1])])
            to_octile.append(kept.length / octile if octile > 0 else 1.0)
            to_shortest.append(kept.length / max(find_path(level, pa, pb).length, 1e-9))
        print(f"| {label} | {queries} | {statistics.mean(to_octile):.4f} / {max(to_octile):.4f} | "
              f"{statistics.mean(to_shortest):.4f} / {max(to_shortest):.4f} |")


STARTUP = """
import time
t0 = time.process_time()
import numba  # noqa: F401
t1 = time.process_time()
from toolkit.navigation.anyangle import warm_up
from toolkit.navigation import _polyanya
warm_up()
print(t1 - t0, time.process_time() - t1, _polyanya.COMPILED)
"""


def startup(rounds: int = 2) -> None:
    """CPU seconds of a new process: importing numba, then compiling (empty cache) or loading the
    search; and the CPU (and wall) time of ``locomo path`` on arena, both ways."""
    import os
    import resource
    import subprocess

    print("\n| start-up (CPU s, new process) | import numba | compile or load the search | "
          "`locomo path` arena: CPU (wall) |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            for label in ("empty cache: compile", "cached: load"):
                cache = Path(tmp) / f"cache{r}"
                env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
                if label.startswith("empty"):
                    subprocess.run(["rm", "-rf", str(cache)], check=True)
                out = subprocess.run([sys.executable, "-c", STARTUP], cwd=ROOT, env=env, capture_output=True,
                                     text=True, check=True).stdout.split()
                if label.startswith("empty"):
                    subprocess.run(["rm", "-rf", str(cache)], check=True)
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "cli.py", "path", str(DATA / "arena.map"), "--from", "9,1",
                                "--to", "41,47", "--radius", "0"],  # (the start is on a wall's corner)
                               cwd=ROOT, env=env, capture_output=True, check=True)
                wall = time.perf_counter() - t0
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
                print(f"| {label} (round {r + 1}) | {float(out[0]):.2f} | {float(out[1]):.2f} "
                      f"(compiled: {out[2]}) | {cpu:.2f} s ({wall:.2f} s wall) |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--queries", type=int, default=300)
    parser.add_argument("--before", default=None, help="a revision whose Polyanya is timed beside this tree's")
    parser.add_argument("--only-generated", action="store_true", help="only the 512 x 512 rows")
    parser.add_argument("--startup", action="store_true", help="only the compile / cached-load rows")
    parser.add_argument("--clearance", action="store_true", help="only the radius-against-octile rows")
    parser.add_argument("--crowd-map", action="store_true", help="only issue 15's crowd level, stage by stage")
    parser.add_argument("--rounds", type=int, default=3, help="with --crowd-map: rounds, the best kept")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    with open("/proc/loadavg") as f:
        print(f"load: {f.read().split()[:3]}")
    if args.startup:
        startup()
        return
    if args.clearance:
        clearance_cost(min(args.queries, 50))
        return
    if args.crowd_map:
        crowd_map(args.queries, args.before, args.rounds)
        return
    if not args.only_generated:
        moving_ai()
        navmesh_vs_detour()
    generated(args.queries, args.before)
    if not args.only_generated:
        print()
        clearance_cost(min(args.queries, 50))
        startup()


if __name__ == "__main__":
    main()
