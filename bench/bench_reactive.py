"""The chapter's claim, measured: a reactive controller against the planner on the same corpora.

For each bundled set and each scenario of the quality judge's ``straight`` and ``corners`` corpora
and ``levels`` pairs on the test maps (tests/data/levels), the scenario is planned and played as
``locomo evaluate`` does (``toolkit.quality.run.run_scenario``), and the same processed path is played
by ``toolkit.runtime.reactive.ReactiveController`` (no plan; triggers stops and turns by distance and
foot, as an engine's state machine). Printed: a markdown table per set and corpus.

Planner columns come from the executed frames: *arrival error before warp* is the last clip's own
motion (from its executed start pose) against the goal; *warp needed* the judge's ``root_warp_m`` /
``root_warp_deg`` (largest over clips); wrong-foot entries, stops where the path goes on and fail-safe
segments the judge's metrics. Reactive columns are the controller's figures of the same names.

    python bench/bench_reactive.py [--levels N] [--jobs 2] [--level FILE ...]
"""

from __future__ import annotations

import argparse
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SETS = ("soldier", "civilian", "sentry")
LEVELS = (ROOT / "tests/data/levels/arena.map", ROOT / "tests/data/levels/den312d.map")


def planner_arrival(tables, replay, goal) -> float:  # type: ignore[no-untyped-def]
    """The last non-loop clip's own motion from its executed start pose, against the goal."""
    from toolkit.kinds import ActionKind
    from toolkit.quality.corrections import facts, fields_filled
    from toolkit.quality.metrics import match_frames

    frames, actions = replay.frames, replay.actions
    ranges = match_frames(frames, actions)
    filled = fields_filled(replay.plan.actions)
    for a, (lo, hi) in reversed(list(zip(actions, ranges, strict=True))):
        if a.kind == ActionKind.TRANSFER or hi <= lo:
            continue
        if lo > 0:
            x0, y0, h0 = frames[lo - 1].x, frames[lo - 1].y, frames[lo - 1].heading
        else:
            x0, y0, h0 = a.start[0], a.start[1], a.heading_in
        fwd, left, _ = facts(a, tables, filled).own
        r = math.radians(h0)
        end = (x0 + fwd * math.cos(r) - left * math.sin(r), y0 + fwd * math.sin(r) + left * math.cos(r))
        return math.dist(end, goal)
    return 0.0


def run_one(args: tuple[str, list[str], tuple[Path, ...]]) -> list[dict[str, object]]:
    name, ids, levels = args
    from toolkit.compile.compiler import compile_file
    from toolkit.quality.corpora import scenario_from_id
    from toolkit.quality.run import run_scenario
    from toolkit.runtime.reactive import ReactiveController

    tables = compile_file(str(ROOT / "animsets" / f"{name}.yaml")).tables
    ctrl = ReactiveController(tables)
    out: list[dict[str, object]] = []
    for sid in ids:
        scenario = scenario_from_id(sid, levels)
        result, replay = run_scenario(name, tables, scenario, keep=True)
        if replay is None:
            out.append({"id": sid, "error": result.error})
            continue
        pts = [(float(p[0]), float(p[1])) for p in replay.path.points]
        m = result.metrics
        planned = {"arrival_error_m": planner_arrival(tables, replay, pts[-1]), "warp_m": m["root_warp_m"],
                   "warp_deg": m["root_warp_deg"], "wrong_foot_entries": m["wrong_foot_entries"],
                   "stops_where_path_goes_on": m["stops_where_path_goes_on"],
                   "failsafe_segments": m["failsafe_segments"], "segments": m["segments"], "corners": m["corners"],
                   "duration_s": m["duration_s"]}
        try:
            reactive = ctrl.play(pts, list(replay.path.flags), facing=scenario.facing).metrics()
        except ValueError as exc:
            out.append({"id": sid, "error": str(exc)})
            continue
        out.append({"id": sid, "corpus": scenario.corpus, "planned": planned, "reactive": reactive})
    return out


def summarise(rows: list[dict[str, object]]) -> dict[str, float]:
    import numpy as np

    def col(side: str, key: str) -> np.ndarray:
        return np.array([float(r[side][key]) for r in rows])  # type: ignore[index]

    s: dict[str, float] = {"n": float(len(rows))}
    for side in ("planned", "reactive"):
        a = col(side, "arrival_error_m")
        s[f"{side}.arrival_p95"] = float(np.percentile(a, 95))
        s[f"{side}.arrival_max"] = float(a.max())
        s[f"{side}.warp_m_p95"] = float(np.percentile(col(side, "warp_m"), 95))
        s[f"{side}.warp_deg_p95"] = float(np.percentile(col(side, "warp_deg"), 95))
        s[f"{side}.wrong_foot"] = float(col(side, "wrong_foot_entries").sum())
        corners = col(side, "corners").sum()
        s[f"{side}.stops_per_corner"] = float(col(side, "stops_where_path_goes_on").sum() / corners) if corners else 0.0
        s[f"{side}.failsafe_per_segment"] = float(col(side, "failsafe_segments").sum() / col(side, "segments").sum())
        s[f"{side}.duration"] = float(col(side, "duration_s").sum())
    return s


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, default=20, help="pairs per test map")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--level", type=Path, action="append", help="a level for the levels corpus (repeatable; "
                    "default: the two Moving AI maps in tests/data/levels)")
    args = ap.parse_args()
    levels = tuple(p.resolve() for p in (args.level or LEVELS))
    from toolkit.quality.corpora import build

    scen = build(["straight", "corners"], ["stand"], "stand") + build(["levels"], ["stand"], "stand", list(levels),
                                                                        scenarios=args.levels)
    ids = [s.id for s in scen]
    work = [(name, ids[i::args.jobs * 2], levels) for name in SETS for i in range(args.jobs * 2)]
    with ProcessPoolExecutor(args.jobs) as ex:
        results = list(ex.map(run_one, work))
    by: dict[tuple[str, str], list[dict[str, object]]] = {}
    errors = 0
    for (name, _, _), rows in zip(work, results, strict=True):
        for r in rows:
            if "error" in r:
                errors += 1
                continue
            by.setdefault((name, str(r["corpus"])), []).append(r)
    print("| set | corpus | n | controller | arrival error before warp p95 / max (m) | warp needed p95 (m / deg) "
          "| wrong-foot entries | stops where the path goes on, per corner | fail-safe segments, per segment "
          "| total duration (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in SETS:
        for corpus in ("straight", "corners", "levels"):
            rows = by.get((name, corpus), [])
            if not rows:
                continue
            s = summarise(rows)
            for side in ("planned", "reactive"):
                print(f"| {name} | {corpus} | {int(s['n'])} | {side} | {s[side + '.arrival_p95']:.3f} / "
                      f"{s[side + '.arrival_max']:.3f} | {s[side + '.warp_m_p95']:.2f} / "
                      f"{s[side + '.warp_deg_p95']:.1f} "
                      f"| {int(s[side + '.wrong_foot'])} | {s[side + '.stops_per_corner']:.3f} "
                      f"| {s[side + '.failsafe_per_segment']:.3f} | {s[side + '.duration']:.0f} |")
    print(f"\n{errors} scenario(s) could not be played")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
