"""Plan viewer pages (issue 20): size and time to open in headless Chromium.

Target: a 60 s simulation's page opens in under 1 s and stays under 5 MB. Pages are written by the
library (as ``--html`` writes them) and opened from file:// in the system Chromium through Playwright,
each run in a new tab of one browser; "opened" is the viewer's ready mark (everything drawn, the
character placed), timed by the page itself from navigation start (``performance.now()``) and by the
driver from ``goto`` to the mark.

    python bench/bench_view.py [--runs 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.execution import Obstacle, simulate  # noqa: E402
from toolkit.navigation import (  # noqa: E402
    ProcessOptions,
    load_level,
    load_polyline,
    path_from_polyline,
    path_on_level,
    segment_walkable,  # noqa: E402
)
from toolkit.planning import plan_path  # noqa: E402
from toolkit.planning.explain import explain_path  # noqa: E402
from toolkit.runtime import run_crowd  # noqa: E402
from toolkit.view import browser as chromium  # noqa: E402
from toolkit.view import crowd_document, plan_document, simulation_document, write_page  # noqa: E402


def zigzag_simulation(tables, seconds: float, folder: Path):  # type: ignore[no-untyped-def]
    """A zigzag polyline (9 m legs, 90-degree corners) just long enough for ``seconds`` of simulation."""
    legs = 4
    while True:
        points = [[9.0 * i, 0.0 if i % 2 == 0 else 9.0] for i in range(legs + 1)]
        file = folder / "zigzag.json"
        file.write_text(json.dumps({"points": points}))
        result = path_from_polyline(load_polyline(file), ProcessOptions.from_tables(tables))
        path = result.path
        plan, why = explain_path(tables, path.points, path.flags)
        sim = simulate(tables, plan, path.points, path.flags)
        if sim.frames[-1].t >= seconds:
            return result, plan, sim, why
        legs += max(1, int(legs * (seconds / sim.frames[-1].t - 1.0)))


def open_times(context, page_file: Path, runs: int) -> tuple[list[float], list[float]]:  # type: ignore[no-untyped-def]
    own, driver = [], []
    for _ in range(runs):
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))  # noqa: B023
        start = time.perf_counter()
        page.goto(page_file.as_uri())
        page.wait_for_selector("body[data-ready='1']", timeout=30_000)
        driver.append(time.perf_counter() - start)
        own.append(float(page.get_attribute("body", "data-ready-ms") or "nan") / 1000.0)
        page.close()
        if errors:
            raise RuntimeError(f"{page_file.name}: {errors}")
    return own, driver


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    why = chromium.missing()
    if why:
        print(f"bench_view: {why}", file=sys.stderr)
        return 2
    tables = compile_file(ROOT / "animsets" / "soldier.yaml").tables
    courtyard = load_level(ROOT / "toolkit" / "levels" / "courtyard.obj")
    pages: list[tuple[str, dict, str]] = []

    with tempfile.TemporaryDirectory() as tmp:
        result, plan, sim, why = zigzag_simulation(tables, 60.0, Path(tmp))
    path = result.path
    pages.append(("simulation, zigzag", simulation_document(tables, result.level, path.points, path.flags,
                                                             path.corridor, plan, sim, "60 s zigzag",
                                                             explanations=why),
                  f"{sim.frames[-1].t:.1f} s, {len(sim.frames)} frames, {len(sim.actions)} clips, "
                  f"{len(why)} segments explained"))
    pages.append(("plan, zigzag", plan_document(tables, result.level, path.points, path.flags, path.corridor,
                                                 plan, "zigzag plan", explanations=why), f"{len(plan.actions)} clips"))
    court = path_on_level(courtyard, [2, 0, 2], [28, 0, 18], ProcessOptions.from_tables(tables)).path
    cplan = plan_path(tables, court.points, court.flags)
    obstacles = [Obstacle(10.0, 3.8, 0.5), Obstacle(22.0, 9.0, 0.4)]
    csim = simulate(tables, cplan, court.points, court.flags, obstacles=obstacles,
                    walkable=lambda p, q: segment_walkable(courtyard, p, q))
    pages.append(("simulation, courtyard + 2 obstacles",
                  simulation_document(tables, courtyard, court.points, court.flags, court.corridor, cplan, csim,
                                      "courtyard", obstacles=obstacles),
                  f"{csim.frames[-1].t:.1f} s, {len(csim.frames)} frames"))
    for agents, frames in ((50, 3600), (1000, 600)):
        crowd = run_crowd(tables, courtyard, agents, frames, budget_units=agents / 10, seed=1, keep_positions=True)
        pages.append((f"crowd, {agents} agents x {frames} frames",
                      crowd_document(courtyard, crowd.positions, crowd.planning_ms, crowd.metrics(), "crowd",
                                     budget_units=agents / 10), f"{agents * frames:,} positions"))

    print(f"machine: {machine()}")
    print(f"chromium: {chromium.chromium_path()}, {args.runs} runs per page (new tab each)\n")
    print("| page | what | size | opened (page's own clock), median / max | goto to ready, median / max |")
    print("|---|---|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp, chromium.browser() as context:
        for name, doc, what in pages:
            out = Path(tmp) / "page.html"
            size = write_page(out, doc)
            own, driver = open_times(context, out, args.runs)
            print(f"| {name} | {what} | {size / 1e6:.2f} MB | {statistics.median(own):.3f} / {max(own):.3f} s | "
                  f"{statistics.median(driver):.3f} / {max(driver):.3f} s |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
