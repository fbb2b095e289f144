"""Motion-capture benchmarks (issues 8, 19): measuring a 1,000-frame, 30-joint clip; the real clips.

    python bench/bench_mocap.py [--shared ../shared/data/mocap] [--compare ../main --rounds 5]

Times are medians of 15 runs, as wall and as CPU time of this process (on a shared machine the
CPU time moves less with the load). ``--compare TREE`` measures the same clip with another
checkout's code and this one's in turn, ``--rounds`` times, in fresh processes, and prints both
and their ratio. The figures of the real clips against reference values are bench/check_mocap.py's.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
_TREE = next((sys.argv[i + 1] for i, a in enumerate(sys.argv[:-1]) if a == "--tree"), None)
sys.path.insert(0, _TREE or str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.mocap import load_bvh, measure  # noqa: E402


def chain_bvh(joints: int = 30, frames: int = 1000, seed: int = 1) -> str:
    """A skeleton of ``joints`` joints (hips, two legs with feet, a spine and arms) and random motion."""
    rng = np.random.default_rng(seed)
    lines = ["HIERARCHY", "ROOT Hips", "{", " OFFSET 0 90 0",
             " CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]
    names = []
    depth = 1
    for side, x in (("Left", 10), ("Right", -10)):
        for part, off in (("UpLeg", (x, 0, 0)), ("Leg", (0, -42, 0)), ("Foot", (0, -42, 0)), ("Toe", (0, -5, 10))):
            lines += [" " * depth + f"JOINT {side}{part}", " " * depth + "{",
                      " " * depth + f" OFFSET {off[0]} {off[1]} {off[2]}",
                      " " * depth + " CHANNELS 3 Zrotation Xrotation Yrotation"]
            names.append(f"{side}{part}")
            depth += 1
        lines += [" " * depth + "End Site", " " * depth + "{", " " * depth + " OFFSET 0 0 4", " " * depth + "}"]
        for _ in range(4):
            depth -= 1
            lines.append(" " * depth + "}")
    spine = joints - 1 - len(names)
    for k in range(spine):
        lines += [" " * depth + f"JOINT Spine{k}", " " * depth + "{", " " * depth + " OFFSET 0 5 0",
                  " " * depth + " CHANNELS 3 Zrotation Xrotation Yrotation"]
        depth += 1
    lines += [" " * depth + "End Site", " " * depth + "{", " " * depth + " OFFSET 0 5 0", " " * depth + "}"]
    for _ in range(spine):
        depth -= 1
        lines.append(" " * depth + "}")
    lines.append("}")
    channels = 6 + 3 * (joints - 1)
    data = rng.normal(0, 3, size=(frames, channels))
    data[:, 0:3] = np.stack([np.zeros(frames), np.full(frames, 90.0), np.linspace(0, 1500, frames)], axis=1)
    body = "\n".join(" ".join(f"{v:.4f}" for v in row) for row in data)
    return "\n".join(lines) + f"\nMOTION\nFrames: {frames}\nFrame Time: 0.0333333\n" + body + "\n"


def timed(path: Path) -> dict[str, float]:
    motion = load_bvh(path)
    assert len(motion.joints) - sum(j.end_site for j in motion.joints) == 30 and motion.frames == 1000
    measure(path)
    wall, cpu, parse = [], [], []
    for _ in range(15):
        t0 = time.perf_counter()
        load_bvh(path)
        parse.append(time.perf_counter() - t0)
        t0, c0 = time.perf_counter(), time.process_time()
        measure(path)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return {"wall_ms": statistics.median(wall) * 1e3, "cpu_ms": statistics.median(cpu) * 1e3,
            "read_ms": statistics.median(parse) * 1e3}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--shared", default=str(ROOT.parent / "shared" / "data" / "mocap"))
    parser.add_argument("--tree", default=None, help="Import toolkit from this checkout (used by --compare).")
    parser.add_argument("--json", action="store_true", help="Print only the timings, as JSON.")
    parser.add_argument("--compare", default=None, help="Another checkout to time in turn with this one.")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "chain.bvh"
        path.write_text(chain_bvh())
        if args.json:
            print(json.dumps(timed(path)))
            return
        print(f"machine: {machine()}")
        print(f"date: {time.strftime('%Y-%m-%d %H:%M')}, load: {os.getloadavg()[0]:.1f}")
        if args.compare:
            me = str(Path(__file__).resolve())
            runs: dict[str, list[dict[str, float]]] = {"other": [], "this": []}
            for _ in range(args.rounds):
                for key, tree in (("other", args.compare), ("this", str(ROOT))):
                    out = subprocess.run([sys.executable, me, "--json", "--tree", tree], capture_output=True,
                                         text=True, check=True).stdout
                    runs[key].append(json.loads(out))
            for key in ("cpu_ms", "wall_ms"):
                other = statistics.median(r[key] for r in runs["other"])
                this = statistics.median(r[key] for r in runs["this"])
                print(f"| 1,000 frames, 30 joints, {key[:-3]} | {args.compare}: {other:.1f} ms | this tree: "
                      f"{this:.1f} ms | ratio {this / other:.2f} |")
            return
        t = timed(path)
        print(f"| 1,000 frames, 30 joints: read + kinematics + measurement | median **{t['wall_ms']:.1f} ms** wall, "
              f"{t['cpu_ms']:.1f} ms CPU (of which reading the text {t['read_ms']:.1f} ms) |")
    shared = Path(args.shared)
    for f in sorted(shared.glob("*.bvh")):
        m = measure(f)
        print(f"| {f.name} | {m.kind_guess}, {m.frames} frames at {m.fps:.0f} fps, unit {m.unit_scale:.4g} m, "
              f"speed {m.speed_mps:.2f} m/s (start {m.start_speed_mps:.2f}, end {m.end_speed_mps:.2f}), "
              f"heading change {m.heading_change_deg:+.1f} deg, space {m.space_m:.2f} m |")


if __name__ == "__main__":
    main()
