"""Compiler benchmarks (issue 3): route look-up from tables against networkx per query; compile time.

    python bench/bench_compile.py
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


def main() -> None:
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
