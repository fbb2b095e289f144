"""How closely a crowd's re-targeted agents follow their plans: frames off their planned line.

    python bench/bench_retarget.py --level MAP [--agents 40] [--frames 600] [--seed 0] [--budget-units 20]
        [--retarget-s 10] [--tree DIR] [-f json]

Runs ``run_crowd`` (the AI re-targets each agent about every 10 s; moving agents keep the stack being
played) and, after every agent's frame, measures: on a transfer frame, the root's distance to the
transfer's planned line (its start to its end point); on every frame, whether the root is on the
walkable area the crowd walks (its clearance level: within the character's radius of a wall, e.g. a
turning clip cutting a corner), whether it is off the level's walkable area altogether (in a wall), and
the heading change from the frame before.
``--tree`` runs another checkout's ``toolkit`` (e.g. main exported with ``git archive``) for a
side-by-side comparison.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

OFF_LINE_M = 0.75



def measure(level_file: Path, agents: int, frames: int, seed: int, budget_units: float,
            retarget_s: float = 10.0) -> dict[str, object]:
    from toolkit.compile.compiler import load_or_compile
    from toolkit.execution.executor import distance_to_path
    from toolkit.kinds import ActionKind
    from toolkit.navigation import load_level
    from toolkit.navigation.request import search_settings
    from toolkit.runtime import Agent, run_crowd

    tables = load_or_compile(None)
    level = load_level(level_file)
    radius, box = search_settings(level, tables, None, None)
    seen = {"transfer_frames": 0, "off_line_frames": 0, "off_line_max_m": 0.0, "frames": 0,
            "off_walkable_frames": 0, "in_wall_frames": 0, "heading_step_max_deg": 0.0}
    worst: list[tuple[float, int, int]] = []
    original = Agent.update

    def update(self: Agent, frame: int, dt: float) -> None:
        before = self.heading
        original(self, frame, dt)
        if self.step is None:
            return
        seen["frames"] += 1
        if not self.level.polygons_at(self.position):
            seen["off_walkable_frames"] += 1
            if not level.polygons_at(self.position):
                seen["in_wall_frames"] += 1
        turn = abs((self.heading - before + 180.0) % 360.0 - 180.0)
        seen["heading_step_max_deg"] = max(seen["heading_step_max_deg"], turn)
        act = self.player.action
        if act is not None and act.kind == ActionKind.TRANSFER and self.player.clip is None:
            d = distance_to_path((act.start, act.end), *self.position)
            seen["transfer_frames"] += 1
            if d > OFF_LINE_M:
                seen["off_line_frames"] += 1
                worst.append((d, self.id, frame))
            seen["off_line_max_m"] = max(seen["off_line_max_m"], d)

    Agent.update = update  # type: ignore[method-assign]
    try:
        result = run_crowd(tables, level, agents, frames, budget_units=budget_units, seed=seed, radius=radius,
                           extents=box, retarget_s=retarget_s)
    finally:
        Agent.update = original  # type: ignore[method-assign]
    m = result.metrics()
    worst.sort(reverse=True)
    return {"level": level_file.name, "agents": agents, "frames": frames, "seed": seed,
            **{k: round(v, 3) if isinstance(v, float) else v for k, v in seen.items()},
            "worst": [(round(d, 2), a, f) for d, a, f in worst[:3]],
            "arrivals": m["arrivals"], "failed": m["failed"], "forced_stops": m["forced_stops"],
            "path_restarts": m["path_restarts"], "requests": m["requests"]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", type=Path, action="append", required=True)
    parser.add_argument("--agents", type=int, default=40)
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--seed", type=int, action="append")
    parser.add_argument("--budget-units", type=float, default=20.0)
    parser.add_argument("--retarget-s", type=float, default=10.0, help="the AI re-targets each agent about this "
                        "often (0: never; arrived agents get a new goal)")
    parser.add_argument("--tree", type=Path, help="run this checkout's toolkit instead of this one's")
    parser.add_argument("-f", "--format", choices=["text", "json"], default="text")
    args = parser.parse_args(argv)
    root = (args.tree or Path(__file__).resolve().parent.parent).resolve()
    sys.path.insert(0, str(root))
    rows = [measure(level, args.agents, args.frames, seed, args.budget_units, args.retarget_s)
            for level in args.level for seed in (args.seed or [0])]
    if args.format == "json":
        print(json.dumps(rows, indent=1))
    else:
        for r in rows:
            print(f"{r['level']} seed {r['seed']}: off-line (> {OFF_LINE_M} m) {r['off_line_frames']} of "
                  f"{r['transfer_frames']} transfer frames, max {r['off_line_max_m']} m; off walkable "
                  f"{r['off_walkable_frames']} of {r['frames']}, in a wall {r['in_wall_frames']}; "
                  f"heading step max {r['heading_step_max_deg']} deg; "
                  f"arrivals {r['arrivals']}, failed {r['failed']}, forced stops {r['forced_stops']}, "
                  f"restarts {r['path_restarts']}; worst {r['worst']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
