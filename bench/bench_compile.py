"""Compiler benchmarks (issue 3): route look-up from tables against networkx per query; compile time.

    python bench/bench_compile.py
    python bench/bench_compile.py --states 2000 [--against /work/main] [--rounds 2]

``--states`` (issue 21) compiles a generated set of that many states with the whole CLI, in a separate
process, and reports wall time, CPU time and peak memory; with ``--against TREE`` the same set is
compiled by that tree's cli.py too, alternating, so the two are compared under the same load.
"""

from __future__ import annotations

import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import networkx as nx  # noqa: E402

from common import ROOT, machine  # noqa: E402
from gen_animset import generate  # noqa: E402
from toolkit.animset.graph import state_graph  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.validate import validate_file  # noqa: E402


def route_lookup(path: Path, queries: int, label: str) -> None:
    animset = validate_file(path).animset
    tables = compile_file(path).tables
    graph = state_graph(animset)
    states = animset.states()
    rng = random.Random(7)
    pairs = [(rng.randrange(len(states)), rng.randrange(len(states))) for _ in range(queries)]
    tables.route(0, 0)  # build the list views once, as a runtime would at load time
    start = time.perf_counter()
    ours = [len(tables.route(i, j)) for i, j in pairs]
    t_tables = time.perf_counter() - start
    start = time.perf_counter()
    theirs = [len(nx.shortest_path(graph, states[i], states[j], weight="duration")) - 1 for i, j in pairs]
    t_nx = time.perf_counter() - start
    same = sum(a == b for a, b in zip(ours, theirs, strict=True))
    print(f"| {label}: {len(states)} states, {queries:,} random queries | tables {t_tables / queries * 1e6:.2f} us "
          f"| networkx {t_nx / queries * 1e6:.1f} us | **{t_nx / t_tables:.0f}x** | same hop count "
          f"{same}/{queries} |")


def compile_time(n_clips: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gen.yaml"
        path.write_text(generate(n_clips))
        start = time.perf_counter()
        tables = compile_file(path).tables
        data = tables.to_json_bytes()
        print(f"| compile {n_clips:,} clips ({len(tables.state_names)} states) | {time.perf_counter() - start:.2f} s, "
              f"{len(data) / 1e6:.1f} MB of JSON |")


def compile_process(tree: Path, animset: Path, out: Path) -> tuple[float, float, float]:
    """(wall s, CPU s, peak RSS MB) of `python TREE/cli.py compile ANIMSET -o OUT`."""
    import os
    import subprocess

    start = time.perf_counter()
    child = subprocess.Popen([sys.executable, str(tree / "cli.py"), "compile", str(animset), "-o", str(out)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{tree}: compile failed")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def worst(states: int, against: Path | None, rounds: int) -> None:
    trees = [("this tree", ROOT)] + ([(str(against), against)] if against else [])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gen.yaml"
        path.write_text(generate(max(1, states // 2) * 19))  # groups of a stance and a gait, and the home stance
        for r in range(rounds):
            for label, tree in trees:
                out = Path(tmp) / f"out{r}.json"
                wall, cpu, rss = compile_process(tree, path, out)
                size = out.stat().st_size / 1e6
                n = 2 * max(1, states // 2) + 1
                print(f"| compile {n:,} states ({path.stat().st_size / 1e6:.1f} MB set), {label}, round {r + 1} "
                      f"| wall {wall:.1f} s | CPU {cpu:.1f} s | peak RSS {rss:.0f} MB | {size:.0f} MB of JSON |")
                out.unlink()


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser()
    parser.add_argument("--states", type=int, default=0)
    parser.add_argument("--against", type=Path, default=None)
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    if args.states:
        print(f"machine: {machine()}; date: {time.strftime('%Y-%m-%d %H:%M')}")
        worst(args.states, args.against, args.rounds)
        return
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    route_lookup(ROOT / "animsets" / "soldier.yaml", 20_000, "soldier")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "gen.yaml"
        path.write_text(generate(2_000))
        route_lookup(path, 5_000, "generated 2,000 clips")
    compile_time(10_000)


if __name__ == "__main__":
    main()
