"""The route for a set on a level (``toolkit.routing``) against the search it replaced in
``plan --level`` and ``simulate --level``: the path searched with the radius alone and planned with
no room.

For each bundled set, Moving AI rows spread evenly over den312d and arena (``tests/data/levels``):
CPU time (``time.process_time``) of (a) ``path_on_level`` at the character's radius then
``Planner.plan`` without room and (b) ``route_on_level`` (the corner margin with its fallback, each
corner's room against the level's walls) then ``Planner.plan`` with that room; rounds alternate a and
b so machine noise hits both alike; medians over rounds. The walls are computed once per level (the
judge caches them; ``simulate --level`` computes them once per command).

    python bench/bench_routing.py [ROWS_PER_MAP] [ROUNDS]
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.errors import NavigationError  # noqa: E402
from toolkit.navigation import ProcessOptions, load_level, path_on_level  # noqa: E402
from toolkit.navigation.walls import walls  # noqa: E402
from toolkit.planning import Planner  # noqa: E402
from toolkit.quality.corpora import read_scen  # noqa: E402
from toolkit.routing import radius_of, route_on_level  # noqa: E402

LEVELS = ROOT / "tests" / "data" / "levels"


def rows(scen: Path, n: int) -> list[tuple[list[float], list[float]]]:
    got = read_scen(scen)
    step = max(1, len(got) // n)
    return [(list(r.start), list(r.goal)) for r in got[::step][:n]]


def main() -> None:
    per_map = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    print("| set | rows | old: search + plan (ms CPU / row) | route: search + room + plan | ratio | "
          "searches per row (route) |")
    print("|---|---|---|---|---|---|")
    levels = {name: load_level(LEVELS / name) for name in ("den312d.map", "arena.map")}
    wall = {name: walls(level) for name, level in levels.items()}
    queries = [(name, a, b) for name in levels for a, b in rows(LEVELS / f"{name}.scen", per_map)]
    for animset in ("civilian", "sentry", "soldier"):
        tables = compile_file(ROOT / "animsets" / f"{animset}.yaml").tables
        options = ProcessOptions.from_tables(tables)
        radius = radius_of(tables)
        planner = Planner(tables)
        ok = []
        for name, a, b in queries:  # rows both ways can route (the same set of rows for both)
            try:
                path_on_level(levels[name], a, b, options, radius=radius)
                ok.append((name, a, b))
            except NavigationError:
                continue

        def old(ok=ok, options=options, radius=radius, planner=planner) -> None:  # type: ignore[no-untyped-def]
            for name, a, b in ok:
                r = path_on_level(levels[name], a, b, options, radius=radius)
                planner.plan([(float(p[0]), float(p[1])) for p in r.path.points], list(r.path.flags))

        def new(ok=ok, tables=tables, options=options, planner=planner) -> None:  # type: ignore[no-untyped-def]
            for name, a, b in ok:
                found = route_on_level(levels[name], a, b, tables, options, level_walls=wall[name])
                planner.plan(found.points, list(found.path.flags), room=found.room)

        times: dict[str, list[float]] = {"old": [], "new": []}
        old()
        new()  # warm caches alike
        for _ in range(rounds):
            for key, fn in (("old", old), ("new", new)):
                t0 = time.process_time()
                fn()
                times[key].append(time.process_time() - t0)
        searches = 0
        for name, a, b in ok:
            found = route_on_level(levels[name], a, b, tables, options, level_walls=wall[name])
            margin = found.margin
            searches += 1 + (round((radius + margin - found.result.radius) / (margin / 3)) if margin > 0 else 0)
        o, n = statistics.median(times["old"]), statistics.median(times["new"])
        ratios = sorted(b / a for a, b in zip(times["old"], times["new"], strict=True))
        print(f"| {animset} | {len(ok)} | {1e3 * o / len(ok):.1f} | {1e3 * n / len(ok):.1f} | {n / o:.2f}x "
              f"(rounds {ratios[0]:.2f}-{ratios[-1]:.2f}x) | {searches / len(ok):.2f} |")


if __name__ == "__main__":
    main()
