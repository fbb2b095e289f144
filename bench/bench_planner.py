"""Planner benchmarks (issue 5): planning one segment from compiled tables, against a networkx baseline.

The baseline searches clip combinations per query the straightforward way: on a networkx graph of
the compiled states and clips it enumerates every clip chain of up to three clips from the idle
stance back to a stance (start, loop, stop), keeps those whose spaces fit the segment, and picks
the quickest. It knows nothing of feet, speed scales, turns or look-ahead, so it does less work
than the planner; it is the floor a graph search per query costs.

    python bench/bench_planner.py
    python bench/bench_planner.py --before TREE [--rounds 15]

``--before TREE`` measures only the issue's bar, side by side in one process: the ``toolkit`` of
TREE (a source tree, e.g. one made with ``git archive``) is imported under another name next to
this tree's, and rounds of networkx, TREE and this tree alternate (CPU time). With ``--batch`` it
also times, the same way, the batch targets' call (``bench_runtime.py --batch-only``: 1,000 and
10,000 characters' next segments on arena, ``BatchPlanner.plan`` then ``stacks()``) on both trees.
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import networkx as nx

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.planning import CharacterState, Planner, Segment  # noqa: E402


def baseline(tables, length: float) -> list[str]:  # type: ignore[no-untyped-def]
    graph = nx.MultiDiGraph()
    c = tables.clips
    for k, name in enumerate(tables.clip_names):
        if c["kind"][k] in (2, 3, 4, 5):
            graph.add_edge(int(c["from"][k]), int(c["to"][k]), key=name, space=float(c["space"][k]),
                           duration=float(c["duration"][k]))
    home = tables.default_state
    best: tuple[float, list[str]] = (float("inf"), [])
    for path in nx.all_simple_edge_paths(graph, home, [s for s in graph if tables.states["kind"][s] == 0 and s != home]
                                         + [home], cutoff=3):
        space = sum(graph.edges[e]["space"] for e in path)
        if space <= length:
            duration = sum(graph.edges[e]["duration"] for e in path)
            if duration < best[0]:
                best = (duration, [e[2] for e in path])
    for _u, v, k, d in graph.out_edges(home, keys=True, data=True):  # single direct clips
        if v == home and d["space"] <= length and d["duration"] < best[0]:
            best = (d["duration"], [k])
    return best[1]


def timed(fn, repeats: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


SET = "soldier"
"""The bundled set the bench plans on."""
POINTS = [(0.0, 0.0), (12.0, 0.0), (12.0, 12.0), (0.0, 12.0)]
"""The bench's path: a 12 m segment from idle ending in a 90-degree turn, then two more."""


def describe(tables) -> str:  # type: ignore[no-untyped-def]
    """The set planned on, with the counts that make a segment's search longer."""
    kinds = tables.clips["kind"].tolist()
    return (f"animsets/{SET}.yaml: {len(tables.state_names)} states, {len(kinds)} clips "
            f"({sum(1 for k in kinds if k == 3)} ends and turning clips, {sum(1 for k in kinds if k == 2)} starts)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", type=Path, help="a source tree to measure side by side with this one")
    parser.add_argument("--rounds", type=int, default=30, help="alternating rounds of --before (300 calls each)")
    parser.add_argument("--batch", action="store_true", help="with --before: the batch targets' call on both trees too")
    parser.add_argument("--batch-rounds", type=int, default=7,
                        help="with --batch: alternating batches of each size and tree (the ratio's median is printed)")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    if args.before is not None:
        side_by_side_trees(args.before, args.rounds, args.batch, args.batch_rounds)
        return
    tables = compile_file(ROOT / "animsets" / f"{SET}.yaml").tables
    print(f"set: {describe(tables)}")
    planner = Planner(tables)
    points = POINTS
    segments = [Segment(i, points[i], points[i + 1], frozenset(), frozenset()) for i in range(3)]
    idle = CharacterState(tables.default_state, points[0], 0.0, 0.0, False)
    moving = planner.plan_segment(idle, segments, 0).end

    def fresh(state: CharacterState, i: int) -> None:  # a new path each time: no memo carried over
        segs = [Segment(k, points[k], points[k + 1], frozenset(), frozenset()) for k in range(3)]
        planner.plan_segment(state, segs, i)

    t_idle = timed(lambda: fresh(idle, 0), 300)
    t_moving = timed(lambda: fresh(moving, 1), 300)
    t_base = timed(lambda: baseline(tables, 12.0), 100)
    print(f"| soldier, 12 m segment from idle ending in a running 90-degree turn | planner {t_idle * 1e6:.0f} us |")
    print(f"| soldier, 12 m segment while running, turning again | planner {t_moving * 1e6:.0f} us |")
    print(f"| baseline: networkx clip-chain search per query (start-stop only) | {t_base * 1e6:.0f} us | "
          f"planner from idle is {t_base / t_idle:.1f}x faster |")
    whole = timed(lambda: planner.plan(points), 100)
    print(f"| whole 3-segment path (plan) | {whole * 1e3:.2f} ms |")
    every = mix(tables)
    # The bar, side by side in this process: one networkx shortest path on a graph of
    # 30 states and 200 clips, against one segment planned from a stance and along a path. Rounds
    # alternate so that the load other processes put on the machine falls on both alike; each is
    # timed twice: wall time per call (the median of 300 calls), and CPU time (``time.process_time``)
    # of 300 calls together, which leaves out the time other processes take.
    query = shortest_path_query()
    rounds: dict[str, list[float]] = {"nx": [], "idle": [], "moving": [], "alone": []}
    cpu: dict[str, list[float]] = {"nx": [], "idle": [], "moving": []}
    for _ in range(9):
        for key, fn in (("nx", query), ("idle", lambda: fresh(idle, 0)), ("moving", lambda: fresh(moving, 1))):
            rounds[key].append(timed(fn, 300))
            start = time.process_time()
            for _ in range(300):
                fn()
            cpu[key].append((time.process_time() - start) / 300)
        # the planning alone: each call a new path (no memo carried), its segments built before the clock
        paths = [[Segment(k, points[k], points[k + 1], frozenset(), frozenset()) for k in range(3)]
                 for _ in range(300)]
        times = []
        for segs in paths:
            start = time.perf_counter()
            planner.plan_segment(idle, segs, 0)
            times.append(time.perf_counter() - start)
        rounds["alone"].append(statistics.median(times))
    nx_t, idle_t, moving_t, alone_t = (statistics.median(rounds[k]) for k in ("nx", "idle", "moving", "alone"))
    print(f"| networkx.shortest_path, 30 states, 200 clips (same process, alternating rounds; wall) | "
          f"{nx_t * 1e6:.0f} us | one segment from a stance **{idle_t * 1e6:.0f} us** ({idle_t / nx_t:.2f}x; "
          f"without building the path's 3 segments {alone_t * 1e6:.0f} us, {alone_t / nx_t:.2f}x); "
          f"while moving {moving_t * 1e6:.0f} us ({moving_t / nx_t:.2f}x); every segment along 200 den312d paths, "
          f"median {every * 1e6:.0f} us ({every / nx_t:.2f}x) |")
    c_nx, c_idle, c_moving = (statistics.median(cpu[k]) for k in ("nx", "idle", "moving"))
    pairs = sorted(i / n for i, n in zip(cpu["idle"], cpu["nx"], strict=True))
    print(f"| the same, CPU time of 300 calls a round, median of 9 rounds | {c_nx * 1e6:.1f} us | one segment from a "
          f"stance **{c_idle * 1e6:.1f} us ({c_idle / c_nx:.2f}x**; round by round {pairs[0]:.2f}-{pairs[-1]:.2f}x) | "
          f"while moving {c_moving * 1e6:.1f} us ({c_moving / c_nx:.2f}x) |")


def stance_calls(package: str, root: Path):  # type: ignore[no-untyped-def]
    """The bench's two calls on the tree whose ``toolkit`` is importable as ``package``: one
    segment from a stance and one while moving, each on a new path (its 3 segments made inside)."""
    compiler = importlib.import_module(f"{package}.compile.compiler")
    planning = importlib.import_module(f"{package}.planning")
    tables = compiler.compile_file(root / "animsets" / f"{SET}.yaml").tables
    planner = planning.Planner(tables)
    seg, points = planning.Segment, POINTS
    none: frozenset[str] = frozenset()
    idle = planning.CharacterState(tables.default_state, points[0], 0.0, 0.0, False)
    moving = planner.plan_segment(idle, [seg(k, points[k], points[k + 1], none, none) for k in range(3)], 0).end

    def from_stance() -> None:
        planner.plan_segment(idle, [seg(k, points[k], points[k + 1], none, none) for k in range(3)], 0)

    def while_moving() -> None:
        planner.plan_segment(moving, [seg(k, points[k], points[k + 1], none, none) for k in range(3)], 1)

    return tables, from_stance, while_moving


def batch_call(package: str, root: Path, count: int):  # type: ignore[no-untyped-def]
    """``bench_runtime.py --batch-only``'s timed call on the tree importable as ``package``: ``count``
    characters on their own random arena paths about to plan their second segment, planned as one
    batch and read back (``BatchPlanner.plan`` then ``BatchPlan.stacks()``), the arrays built before."""
    import numpy as np

    compiler = importlib.import_module(f"{package}.compile.compiler")
    navigation = importlib.import_module(f"{package}.navigation")
    planning = importlib.import_module(f"{package}.planning")
    batch = importlib.import_module(f"{package}.planning.batch")
    tables = compiler.compile_file(root / "animsets" / f"{SET}.yaml").tables
    level = navigation.load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
    planner = planning.Planner(tables)
    options = navigation.ProcessOptions.from_tables(tables)
    free = np.argwhere(level.passable)
    rng = np.random.default_rng(5)
    requests: list[tuple] = []
    while len(requests) < count:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        path = navigation.path_on_level(level, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        if len(path.points) < 3:
            continue
        segments = [planning.Segment(i, path.points[i], path.points[i + 1], path.flags[i], path.flags[i + 1])
                    for i in range(len(path.points) - 1)]
        first = planner.plan_segment(planning.CharacterState(tables.default_state, path.points[0], 0.0, 0.0, False),
                                     segments, 0)
        requests.append((first.end, segments, 1))
    table = batch.PathTable.from_segments([r[1] for r in requests])
    chars = batch.CharacterBatch.from_states([r[0] for r in requests], range(len(requests)), [r[2] for r in requests])
    batcher = planning.Planner(tables).batch_planner

    def run() -> None:
        batcher.plan(chars, table).stacks()

    run()  # (the first batch is timed apart in bench_runtime)
    return run


def side_by_side_trees(before: Path, rounds: int, batches: bool = False, batch_rounds: int = 7) -> None:
    """The issue's bar for TREE and this tree in one process, rounds alternating (CPU time)."""
    before = before.resolve()
    if not (before / "toolkit" / "__init__.py").is_file() or not (before / "animsets" / f"{SET}.yaml").is_file():
        raise SystemExit(f"{before} is not a source tree (no toolkit/ and animsets/{SET}.yaml)")
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(before / "toolkit", Path(tmp) / "toolkit_before",
                        ignore=shutil.ignore_patterns("__pycache__"))
        if (before / "schemas").is_dir():  # (the package finds the set's schema beside it)
            shutil.copytree(before / "schemas", Path(tmp) / "schemas")
        sys.path.insert(0, tmp)
        tables, idle_b, moving_b = stance_calls("toolkit_before", before)
        tables_a, idle_a, moving_a = stance_calls("toolkit", ROOT)
        batch_cpu: dict[tuple[int, str], list[float]] = {}
        for count in (1000, 10000) if batches else ():
            runs = {"before": batch_call("toolkit_before", before, count), "this": batch_call("toolkit", ROOT, count)}
            for r in range(batch_rounds):
                for key, fn in runs.items() if r % 2 == 0 else list(runs.items())[::-1]:
                    start = time.process_time()
                    fn()
                    batch_cpu.setdefault((count, key), []).append(time.process_time() - start)
        print(f"set: before {describe(tables)}; this tree {describe(tables_a)}")
        query = shortest_path_query()
        calls = {"nx": query, "before": idle_b, "this": idle_a, "before moving": moving_b, "this moving": moving_a}
        cpu: dict[str, list[float]] = {k: [] for k in calls}
        for fn in calls.values():  # warm up
            for _ in range(100):
                fn()
        for r in range(rounds):
            order = list(calls.items()) if r % 2 == 0 else [next(iter(calls.items()))] + list(calls.items())[:0:-1]
            for key, fn in order:
                start = time.process_time()
                for _ in range(300):
                    fn()
                cpu[key].append((time.process_time() - start) / 300)
    med = {k: statistics.median(v) for k, v in cpu.items()}

    def ratio(key: str) -> str:
        pairs = sorted(a / n for a, n in zip(cpu[key], cpu["nx"], strict=True))
        return f"{statistics.median(pairs):.3f}x (round by round {pairs[0]:.2f}-{pairs[-1]:.2f}x)"

    print(f"| {rounds} alternating rounds of 300 calls, CPU time | networkx {med['nx'] * 1e6:.1f} us |")
    print(f"| one segment from a stance, before ({before}) | {med['before'] * 1e6:.1f} us | {ratio('before')} |")
    print(f"| one segment from a stance, this tree | {med['this'] * 1e6:.1f} us | {ratio('this')} |")
    print(f"| while moving, before / this tree | {med['before moving'] * 1e6:.1f} / {med['this moving'] * 1e6:.1f} us "
          f"| {ratio('before moving')} / {ratio('this moving')} |")
    pairs = sorted(a / b for a, b in zip(cpu["this"], cpu["before"], strict=True))
    print(f"| this tree / before, from a stance, round by round | {statistics.median(pairs):.3f}x "
          f"({pairs[0]:.2f}-{pairs[-1]:.2f}x) |")
    for count in (1000, 10000) if batches else ():
        b, a = batch_cpu[(count, "before")], batch_cpu[(count, "this")]
        ratio_b = statistics.median(x / y for x, y in zip(a, b, strict=True))
        print(f"| batch of {count:,} next segments with read-back, {len(b)} alternating batches, CPU median (min) | "
              f"before {statistics.median(b) * 1e3:.1f} ({min(b) * 1e3:.1f}) ms | this tree "
              f"{statistics.median(a) * 1e3:.1f} ({min(a) * 1e3:.1f}) ms | this / before, batch by batch, median "
              f"{ratio_b:.3f} |")


def shortest_path_query():  # type: ignore[no-untyped-def]
    """One Dijkstra shortest path per call between random states of a random multigraph of 30
    states and 200 clips (weights: durations), as a graph-search planner would make per query."""
    import random

    rng = random.Random(3)
    graph = nx.MultiDiGraph()
    graph.add_nodes_from(range(30))
    for k in range(200):
        graph.add_edge(rng.randrange(30), rng.randrange(30), key=f"clip{k}", weight=rng.uniform(0.3, 2.0))
    pairs = [(rng.randrange(30), rng.randrange(30)) for _ in range(1000)]
    state = {"k": 0}

    def query() -> None:
        a, b = pairs[state["k"] % len(pairs)]
        state["k"] += 1
        try:
            nx.shortest_path(graph, a, b, weight="weight")
        except nx.NetworkXNoPath:
            pass

    return query


def mix(tables) -> float:  # type: ignore[no-untyped-def]
    """Every segment of 200 random Moving AI den312d paths planned one at a time, as a game plans
    them (from the state reached; each path's memo fresh), timed one segment at a time."""
    import numpy as np

    from toolkit.navigation import ProcessOptions, load_grid_map, path_on_level

    level = load_grid_map(ROOT / "tests" / "data" / "levels" / "den312d.map")
    options = ProcessOptions.from_tables(tables)
    assert level.passable is not None
    free = np.argwhere(level.passable)
    rng = np.random.default_rng(11)
    paths: list[list[Segment]] = []
    while len(paths) < 200:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        if abs(int(a[0]) - int(b[0])) + abs(int(a[1]) - int(b[1])) < 10:
            continue
        path = path_on_level(level, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        paths.append([Segment(i, path.points[i], path.points[i + 1], path.flags[i], path.flags[i + 1])
                      for i in range(len(path.points) - 1)])
    planner = Planner(tables)
    idle_times: list[float] = []
    moving_times: list[float] = []
    for segments in paths:
        state = CharacterState(tables.default_state, segments[0].start, segments[0].heading, segments[0].heading,
                               False)
        for i in range(len(segments)):
            start = time.perf_counter()
            plan = planner.plan_segment(state, segments, i)
            (moving_times if state.moving else idle_times).append(time.perf_counter() - start)
            state = plan.end
    every = idle_times + moving_times
    print(f"| every segment of 200 random den312d paths ({len(every):,} segments: {len(moving_times):,} planned "
          f"while moving, {len(idle_times):,} from a stance) | median **{statistics.median(every) * 1e6:.0f} us** "
          f"(moving {statistics.median(moving_times) * 1e6:.0f} us, from a stance "
          f"{statistics.median(idle_times) * 1e6:.0f} us; p95 {np.percentile(every, 95) * 1e6:.0f} us) |")
    return float(statistics.median(every))


if __name__ == "__main__":
    main()
