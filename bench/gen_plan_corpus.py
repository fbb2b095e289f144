"""Record the plan corpus: paths on the three bundled sets, and the plans today's planner makes.

The corpus (``tests/data/plan_corpus.json.gz``) holds each path (points, flags, start stance and
facing) with its plan: every action as ``Action.as_dict()``, each segment's goal, cost and end
state, and the warnings. ``tests/test_plan_corpus.py`` plans the paths again and compares exactly,
so that restructuring the planner cannot change a plan unnoticed. The paths are straight runs of
many lengths and start facings, corners of every angle, seeded zigzags, flagged paths (crouch,
no_run, walk, stop, jump, failsafe), and paths found on the Moving AI maps in ``tests/data/levels``
(the processed points are stored: the corpus does not depend on the navigation code).

    python bench/gen_plan_corpus.py            # rewrite the corpus from the current planner
    python bench/gen_plan_corpus.py --check    # compare only (exit 1 on a difference)
"""

from __future__ import annotations

import gzip
import json
import math
import random
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.planning import Planner  # noqa: E402

CORPUS = ROOT / "tests" / "data" / "plan_corpus.json.gz"
SETS = ("soldier", "civilian", "sentry")
FLAG_CHOICES = ([], ["crouch"], ["no_run"], ["walk"], ["stop"], ["jump"], ["failsafe"])


def _legs(start: tuple[float, float], heading: float, legs: list[tuple[float, float]]) -> list[list[float]]:
    """Points from ``start``: each leg turns by its angle (degrees), then runs its length."""
    points = [list(start)]
    for length, turn in legs:
        heading += turn
        x, y = points[-1]
        points.append([round(x + length * math.cos(math.radians(heading)), 6),
                       round(y + length * math.sin(math.radians(heading)), 6)])
    return points


def _map_paths(tables, count: int, seed: int) -> list[dict]:  # type: ignore[no-untyped-def]
    """Processed paths between scenario pairs of the two Moving AI maps (points and flags)."""
    from toolkit.navigation import ProcessOptions, load_grid_map, path_on_level

    rng = random.Random(seed)
    options = ProcessOptions.from_tables(tables)
    out: list[dict] = []
    for name in ("arena.map", "den312d.map"):
        level = load_grid_map(ROOT / "tests" / "data" / "levels" / name)
        rows = [line.split("\t") for line in (ROOT / "tests" / "data" / "levels" / f"{name}.scen")
                .read_text().splitlines()[1:]]
        rng.shuffle(rows)
        got = 0
        for row in rows:
            if got >= count // 2:
                break
            sx, sy, gx, gy = (float(v) + 0.5 for v in row[4:8])
            try:
                found = path_on_level(level, [sx, sy], [gx, gy], options)
            except Exception:  # noqa: BLE001 - a pair the map cannot join is skipped
                continue
            path = found.path
            if len(path.points) < 2:
                continue
            out.append({"source": f"{name}:{row[4]},{row[5]}->{row[6]},{row[7]}",
                        "points": [[float(x), float(y)] for x, y in path.points],
                        "flags": [sorted(f) for f in path.flags]})
            got += 1
    return out


def cases(tables, name: str) -> list[dict]:  # type: ignore[no-untyped-def]
    """The paths planned on one set (about 270)."""
    rng = random.Random(f"corpus-{name}")
    stances = [i for i in range(len(tables.state_names)) if tables.states["kind"][i] == 0]
    out: list[dict] = []

    def add(kind: str, points: list[list[float]], flags: list[list[str]] | None = None,
            stance: int | None = None, facing: float | None = None) -> None:
        out.append({"kind": kind, "points": points, "flags": flags or [[] for _ in points],
                    "stance": tables.default_state if stance is None else stance, "facing": facing})

    for d in [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5, 1.8, 2.0, 2.4, 2.8, 3.2, 3.6, 4.0, 4.5, 5.0, 5.5, 6.0, 7.0,
              8.0, 9.0, 10.0, 11.0, 12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 25.0, 28.0, 31.0, 34.0, 37.0, 40.0,
              45.0, 50.0, 60.0, 75.0, 90.0]:
        add("straight", [[0.0, 0.0], [d, 0.0]])
    for d in (0.5, 1.0, 2.0, 3.5, 6.0, 9.0, 13.0, 20.0, 30.0, 45.0, 60.0, 80.0):
        for facing in (90.0, -45.0, 135.0, 180.0, -100.0):
            add("straight-facing", [[0.0, 0.0], [d, 0.0]], facing=facing)
    for angle in range(-180, 180, 10):
        for leg in (3.0, 10.0):
            add("corner", _legs((0.0, 0.0), 0.0, [(leg, 0.0), (leg, float(angle))]))
    for _ in range(30):
        legs = [(rng.choice([0.6, 1.5, 2.5, 4.0, 7.0, 12.0, 20.0]) * rng.uniform(0.8, 1.2),
                 rng.choice([0.0, 5.0, -8.0, 12.0, 30.0, -45.0, 60.0, -90.0, 120.0, 170.0]))
                for _ in range(rng.randint(3, 8))]
        add("zigzag", _legs((0.0, 0.0), rng.uniform(-180, 180), legs), stance=rng.choice(stances),
            facing=rng.choice([None, rng.uniform(-180, 180)]))
    for _ in range(30):
        legs = [(rng.choice([1.0, 3.0, 6.0, 10.0, 15.0]), rng.choice([0.0, 0.0, 10.0, -30.0, 90.0, -90.0]))
                for _ in range(rng.randint(2, 6))]
        points = _legs((0.0, 0.0), 0.0, legs)
        flags = [list(rng.choice(FLAG_CHOICES)) for _ in points]
        add("flags", points, flags, stance=rng.choice(stances))
    for path in _map_paths(tables, 40, seed=len(name)):
        add("map", path["points"], path["flags"])
        out[-1]["source"] = path["source"]
    return out


def segment_record(sp) -> dict:  # type: ignore[no-untyped-def]
    """One segment plan as recorded: goal, cost, end state, actions (``as_dict``), warnings."""
    e = sp.end
    return {"goal": str(sp.goal), "cost": round(sp.cost, 9),
            "end": [e.state, round(e.position[0], 6), round(e.position[1], 6), round(e.facing, 6),
                    round(e.heading, 6), e.moving, round(e.phase, 6), round(e.offset, 6)],
            "actions": [a.as_dict() for a in sp.actions], "warnings": list(sp.warnings)}


def plan_record(planner: Planner, case: dict) -> dict:
    """A case's plan: its segments' records (``segment_record``)."""
    points = [tuple(p) for p in case["points"]]
    flags = [frozenset(f) for f in case["flags"]]
    plan = planner.plan(points, flags, start_state=case["stance"], facing=case["facing"])
    return {"segments": [segment_record(sp) for sp in plan.segments]}


def build() -> dict:
    corpus: dict = {"about": "locomo plan corpus: paths and the plans made for them (bench/gen_plan_corpus.py)",
                    "sets": {}}
    for name in SETS:
        tables = compile_file(ROOT / "animsets" / f"{name}.yaml").tables
        planner = Planner(tables)
        entries = []
        for case in cases(tables, name):
            entries.append(case | {"plan": plan_record(planner, case)})
        corpus["sets"][name] = entries
    return corpus


def main() -> int:
    corpus = build()
    count = sum(len(v) for v in corpus["sets"].values())
    if "--check" in sys.argv:
        with gzip.open(CORPUS, "rt") as f:
            kept = json.load(f)
        same = kept["sets"] == json.loads(json.dumps(corpus["sets"]))
        print(f"{count} plans: {'the same' if same else 'DIFFERENT'}")
        return 0 if same else 1
    text = json.dumps(corpus, separators=(",", ":"), sort_keys=True)
    with gzip.GzipFile(CORPUS, "wb", mtime=0) as f:
        f.write(text.encode())
    print(f"{count} plans, {CORPUS.stat().st_size:,} bytes -> {CORPUS.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
