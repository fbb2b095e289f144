"""Motion-capture benchmarks (issue 8): measuring a 1,000-frame, 30-joint clip; the real clips.

    python bench/bench_mocap.py [--shared ../shared/data/mocap]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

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


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--shared", default=str(ROOT.parent / "shared" / "data" / "mocap"))
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "chain.bvh"
        path.write_text(chain_bvh())
        motion = load_bvh(path)
        assert len(motion.joints) - sum(j.end_site for j in motion.joints) == 30 and motion.frames == 1000
        measure(path)
        parse, whole = [], []
        for _ in range(15):
            t0 = time.perf_counter()
            load_bvh(path)
            parse.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            measure(path)
            whole.append(time.perf_counter() - t0)
        total, reading = statistics.median(whole) * 1e3, statistics.median(parse) * 1e3
        print(f"| 1,000 frames, 30 joints: read + kinematics + measurement | median **{total:.1f} ms** "
              f"(of which reading the text {reading:.1f} ms) |")
    shared = Path(args.shared)
    for f in sorted(shared.glob("*.bvh")):
        m = measure(f)
        print(f"| {f.name} | {m.kind_guess}, {m.frames} frames at {m.fps:.0f} fps, unit {m.unit_scale:.4g} m, "
              f"speed {m.speed_mps:.2f} m/s (start {m.start_speed_mps:.2f}, end {m.end_speed_mps:.2f}), "
              f"heading change {m.heading_change_deg:+.1f} deg, space {m.space_m:.2f} m |")


if __name__ == "__main__":
    main()
