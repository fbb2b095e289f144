"""List the wrong-foot entries of a judge run: each one's clip, what came before it, and why no foot landed.

Reads `locomo evaluate -f json` reports, replays every scenario with a wrong-foot entry
(``quality.run.run_scenario``, as the judge ran it) and prints, per entry counted by the judge's own
test (``quality.metrics.wrong_entries``): the set, scenario, segment, the end clip and its entry foot,
the transfer before it (seconds) and the time since the last clip, that clip, the executed foot phase,
each foot's time to its next strike and since its last one (seconds), and whether the plan warned.

    python bench/wrong_feet.py /tmp/run_s.json /tmp/run_r1.json [--level FILE ...]

Levels are found by the file names in the scenario ids (default: the Moving AI maps in
``../shared/data/maps`` and ``tests/data/levels``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from toolkit.compile.compiler import load_or_compile  # noqa: E402
from toolkit.kinds import ActionKind  # noqa: E402
from toolkit.quality.corpora import scenario_from_id  # noqa: E402
from toolkit.quality.corrections import facts, fields_filled  # noqa: E402
from toolkit.quality.metrics import Played, match_frames, wrong_entries  # noqa: E402
from toolkit.quality.run import DT, run_scenario  # noqa: E402
from toolkit.resources import bundled_dir  # noqa: E402

DEFAULT_LEVEL_DIRS = (ROOT.parent / "shared" / "data" / "maps", ROOT.parent.parent / "shared" / "data" / "maps",
                      ROOT / "tests" / "data" / "levels")


def entries(animset: str, sid: str, levels: list[Path]) -> tuple[int, list[dict[str, object]]]:
    """The judge's count for one scenario and a row per wrong-foot entry."""
    tables = load_or_compile(bundled_dir("animsets") / f"{animset}.yaml")
    result, replay = run_scenario(animset, tables, scenario_from_id(sid, levels), keep=True)
    assert replay is not None
    frames, actions = replay.frames, replay.actions
    spans = match_frames(frames, actions)
    filled = fields_filled(replay.plan.actions)
    played = [Played(a, facts(a, tables, filled), lo, hi) for a, (lo, hi) in zip(actions, spans, strict=True)]
    st = tables.states
    rows = []
    for k in wrong_entries(tables, frames, played, DT):
        a = actions[k]
        lo = spans[k][0]
        last = frames[lo - 1]
        j, since = k - 1, 0.0
        while j >= 0 and actions[j].kind == ActionKind.TRANSFER:
            since += actions[j].duration
            j -= 1
        prev = actions[k - 1]
        clip = tables.clip_index(a.clip)
        gait = int(tables.clips["from"][clip])
        cycle = float(st["cycle_length"][gait])
        gaps = {}
        if last.phase is not None:
            for name in ("left", "right"):
                strike = float(st[f"{name}_phase"][gait][0])
                ahead = (strike - float(last.phase)) % 1.0
                gaps[name] = (round(ahead * cycle, 3), round(-(1.0 - ahead) * cycle, 3))
        rows.append({"set": animset, "scenario": sid, "segment": a.segment, "clip": a.clip, "foot": a.foot,
                     "transfer_s": round(prev.duration, 3) if prev.kind == ActionKind.TRANSFER else 0.0,
                     "since_clip_s": round(since, 3), "after": actions[j].clip if j >= 0 else None,
                     "phase": None if last.phase is None else round(float(last.phase), 3), "gaps_s": gaps,
                     "warned": any(w.startswith(f"segment {a.segment}:") for w in replay.plan.warnings)})
    return int(result.metrics.get("wrong_foot_entries", 0)), rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("reports", nargs="+", type=Path)
    ap.add_argument("--level", action="append", type=Path, default=[])
    args = ap.parse_args(argv)
    levels = list(args.level)
    for d in DEFAULT_LEVEL_DIRS:
        if d.is_dir():
            levels += sorted(p for p in d.iterdir() if p.suffix in (".map", ".scen", ".obj"))
    total = 0
    for report in args.reports:
        doc = json.loads(report.read_text())
        for r in doc["scenarios"]:
            if not r["metrics"] or not r["metrics"].get("wrong_foot_entries"):
                continue
            count, rows = entries(r["animset"], r["id"], levels)
            total += count
            for row in rows:
                print(json.dumps(row))
            if count != len(rows):  # pragma: no cover - the judge and this list read one test
                print(f"{r['animset']} {r['id']}: the judge counts {count}, listed {len(rows)}", file=sys.stderr)
                return 2
    print(f"{total} wrong-foot entries", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
