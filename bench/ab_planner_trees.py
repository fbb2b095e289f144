"""A/B of planning speed between two source trees (issue 17).

The plan corpus's paths (tests/data/plan_corpus.json.gz) planned one at a time (CPU us per planned
segment, best of 3) and their first segments from the default stance as one batch, four times over
(CPU us per character, best of 3). Run it once per tree, alternating, on the same machine; the
plans differ between trees when the cost model does, so this is the same work asked, not the
same work done.

    python bench/ab_planner_trees.py TREE
"""

from __future__ import annotations

import gzip
import json
import sys
import time
from pathlib import Path

CORPUS = Path(__file__).resolve().parent.parent / "tests" / "data" / "plan_corpus.json.gz"


def main(root: str) -> dict[str, tuple[float, float]]:
    sys.path.insert(0, root)
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import Planner
    from toolkit.planning.model import CharacterState, Segment

    corpus = json.loads(gzip.decompress(CORPUS.read_bytes()))
    out: dict[str, tuple[float, float]] = {}
    for name in ("civilian", "sentry", "soldier"):
        tables = compile_file(Path(root) / "animsets" / f"{name}.yaml").tables
        paths = [([tuple(x) for x in p["points"]], [frozenset(f) for f in p["flags"]]) for p in corpus["sets"][name]]
        best, segs = float("inf"), 0
        for _ in range(3):
            planner, segs = Planner(tables), 0
            t0 = time.process_time()
            for points, flags in paths:
                segs += len(planner.plan(points, flags).segments)
            best = min(best, time.process_time() - t0)
        requests = []
        for points, flags in paths:
            segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
            h = segments[0].heading
            requests.append((CharacterState(tables.default_state, points[0], h, h, False), segments, 0))
        requests *= 4
        batch = float("inf")
        for _ in range(3):
            planner = Planner(tables)
            planner.plan_batch(requests[:8])
            t0 = time.process_time()
            planner.plan_batch(requests)
            batch = min(batch, time.process_time() - t0)
        out[name] = (round(best / segs * 1e6, 1), round(batch / len(requests) * 1e6, 1))
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1] if len(sys.argv) > 1 else ".")))
