"""Instructions the planner executes on the plan corpus, for comparing two trees under any load.

Timings on a shared machine move by tens of percent; an instruction count does not. This runs the
corpus's paths (tests/data/plan_corpus.json.gz, all three bundled sets) through ``Planner.plan``
under valgrind's callgrind twice — once planning nothing, once every path — and prints the
difference (start-up, imports and compiling the sets subtracted), with the garbage collector off
during planning and ``PYTHONHASHSEED=0`` so that two runs of one tree count alike.

    python bench/count_planner_instructions.py [TREE ...]     (default: this tree)
"""

from __future__ import annotations

import gzip
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

CORPUS = Path(__file__).resolve().parent.parent / "tests" / "data" / "plan_corpus.json.gz"


def plan_corpus(root: str, n: int) -> int:
    """Plan the first ``n`` corpus paths of each set with the tree at ``root``; the segments planned."""
    import gc

    sys.path.insert(0, root)
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import Planner

    corpus = json.loads(gzip.decompress(CORPUS.read_bytes()))
    tables = {name: compile_file(Path(root) / "animsets" / f"{name}.yaml").tables
              for name in ("civilian", "sentry", "soldier")}
    gc.collect()
    gc.disable()
    segments = 0
    for name, t in tables.items():
        planner = Planner(t)
        for p in corpus["sets"][name][:n]:
            points = [(float(x[0]), float(x[1])) for x in p["points"]]
            segments += len(planner.plan(points, [frozenset(f) for f in p["flags"]]).segments)
    return segments


def count(root: str, n: int) -> tuple[int, int]:
    """(instructions, segments) of ``plan_corpus(root, n)`` in a fresh interpreter under callgrind."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = dict(os.environ, PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1")
        run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                              __file__, "--plan", root, str(n)], capture_output=True, text=True, env=env, check=True)
        collected = re.search(r"Collected : (\d+)", run.stderr)
        segments = re.search(r"segments (\d+)", run.stdout)
        assert collected and segments, run.stderr[-2000:]
        return int(collected.group(1)), int(segments.group(1))


def main(trees: list[str]) -> None:
    print("| tree | instructions planning the corpus | segments | per segment |")
    print("|---|---:|---:|---:|")
    for tree in trees:
        empty, _ = count(tree, 0)
        full, segments = count(tree, 10**9)
        print(f"| {tree} | {(full - empty) / 1e6:.2f} M | {segments} | {(full - empty) / segments / 1e3:.1f} k |")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--plan"]:
        print("segments", plan_corpus(sys.argv[2], int(sys.argv[3])))
    else:
        main(sys.argv[1:] or [str(Path(__file__).resolve().parent.parent)])
