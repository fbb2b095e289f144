"""Measurement on real motion capture against reference figures (issue 19's targets).

    python bench/check_mocap.py [--shared ../shared/data/mocap] [--before ../main]

Reads the real clips from /work/shared/data/mocap when present (the Bandai Namco clips are CC BY-NC:
read there, never copied into the project) and derives more clips from them: crops (a stop cut
from CMU 131_01 where its stylised walk is steady, that stop played backwards as a start, an idle
from its still end; the clip's one start from standing turns 100 degrees as it sets off while the
walker faces 25 degrees off its travel: no steady facing to compare against) and turns (each
frame's step and pose turned by an eased angle: the body turns by exactly that angle), and two
clips written Z-up in inches (the same motion: the same reference figures, with z up).

Reference figures are computed here without the measurement code, from the hips' own trajectory
with the axis and unit the datasets document (Y up; Bandai centimetres, CMU 1/0.45 inch):
- distance: the sum of the hips' ground chords over 0.2 s spans;
- heading change: 0 for a cyclic clip (first and last poses relative to the hips match within
  5 cm, in the world frame); else the change of the facing from the thighs' line, averaged at an
  end where the body stands (hips under 0.25 m/s over 0.25 s) over those frames and at an end where
  it moves over the first (last) second, a gait cycle, which cancels the pelvis' swing; a turned
  clip's reference is its base clip's plus the turn applied (exact by construction);
- kind: still or moving ends from the hips' chord over 0.25 s (under 0.25 m/s still, 0.5 or more
  moving), loop when the first and last poses (relative to the hips) match within 5 cm, turn
  from the reference heading, step/start-stop from the hips' displacement.
Targets: up axis right, distance within 2%, heading change within 5 degrees, kind right.
``--before`` measures the same files with another checkout's ``cli.py`` (e.g. main) for comparison.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from toolkit.mocap.bvh import Motion, load_bvh  # noqa: E402
from toolkit.mocap.measure import measure_motion  # noqa: E402

CMU_UNIT = 0.0254 / 0.45


@dataclass
class Case:
    name: str
    motion: Motion
    unit: float
    applied_turn_deg: float = 0.0
    kind: str | None = None  # the reference kind; None: derived from the figures below
    bvh: str | None = None  # the file as BVH text (for --before), when it is one


class Turned(Motion):
    """A clip turned by ``total_deg`` (eased in and out over the middle 60%) as a walker turns: every
    frame's step of the hips on the ground and the body around them are turned by the angle reached
    at that frame, so the path curves with the facing (a turn in place stays in place)."""

    total_deg: float = 0.0

    def world_positions(self) -> np.ndarray:
        P = super().world_positions()
        hips = self.index("Hips")
        u = np.clip((np.arange(self.frames) / max(self.frames - 1, 1) - 0.2) / 0.6, 0.0, 1.0)
        angles = np.radians(self.total_deg * u * u * (3 - 2 * u))  # held for the first and last 20%
        c, s = np.cos(angles), np.sin(angles)
        track = P[:, hips][:, [2, 0]]  # (z, x): the Y-up ground frame, z x x = +y
        steps = np.diff(track, axis=0)
        turned_steps = np.stack([steps[:, 0] * c[1:] - steps[:, 1] * s[1:],
                                 steps[:, 0] * s[1:] + steps[:, 1] * c[1:]], axis=1)
        new_track = track[0] + np.concatenate([[[0.0, 0.0]], np.cumsum(turned_steps, axis=0)])
        rel_z, rel_x = P[:, :, 2] - track[:, None, 0], P[:, :, 0] - track[:, None, 1]
        out = P.copy()
        out[:, :, 2] = new_track[:, None, 0] + rel_z * c[:, None] - rel_x * s[:, None]
        out[:, :, 0] = new_track[:, None, 1] + rel_z * s[:, None] + rel_x * c[:, None]
        return out


class ZUp(Motion):
    """A Y-up clip written Z-up in inches: (x, y, z) -> (z, x, y), a right-handed frame, times
    ``to_inch`` (1/2.54 from centimetres, 1/0.45 from CMU's unit)."""

    base: Motion

    @classmethod
    def of(cls, base: Motion, to_inch: float) -> ZUp:
        """``base`` in inches: its offsets and position channels scaled (bone lengths scale with them)."""
        joints = [replace(j, offset=j.offset * to_inch) for j in base.joints]
        data = base.data.copy()
        for j, joint in enumerate(base.joints):
            for name, col in zip(joint.channels, base.channel_index[j], strict=True):
                if name.lower().endswith("position"):
                    data[:, col] *= to_inch
        z = cls(base.file, joints, base.frame_time, data, base.channel_index)
        z.base = base
        return z

    def world_positions(self) -> np.ndarray:
        P = super().world_positions()
        return np.stack([P[:, :, 2], P[:, :, 0], P[:, :, 1]], axis=2)


def turned(motion: Motion, total_deg: float) -> Turned:
    t = Turned(motion.file, motion.joints, motion.frame_time, motion.data, motion.channel_index)
    t.total_deg = total_deg
    return t


def crop(motion: Motion, start_s: float, end_s: float) -> Motion:
    a, b = int(round(start_s / motion.frame_time)), int(round(end_s / motion.frame_time)) + 1
    return replace(motion, data=motion.data[a:b])


def crop_text(path: Path, start_s: float, end_s: float, frame_time: float) -> str:
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.strip().startswith("Frame Time"))
    rows = [line for line in lines[head + 1:] if line.strip()]
    a, b = int(round(start_s / frame_time)), int(round(end_s / frame_time)) + 1
    return "\n".join(lines[: head - 1] + [f"Frames: {b - a}", lines[head]] + rows[a:b]) + "\n"


def reference(case: Case) -> dict[str, object]:
    m = case.motion
    if isinstance(m, ZUp):  # the same motion: the same figures, with z up
        return {**reference(Case(case.name, m.base, case.unit)), "up": "z"}
    P = m.world_positions() * case.unit
    names = [j.name for j in m.joints]
    hips = names.index("Hips")
    track = P[:, hips][:, [2, 0]]
    fps = 1.0 / m.frame_time
    n = m.frames
    span = max(1, int(round(0.2 * fps)))
    idx = np.unique(np.append(np.arange(0, n, span), n - 1))
    distance = float(np.linalg.norm(np.diff(track[idx], axis=0), axis=1).sum())
    w = min(max(1, int(round(0.25 * fps))), n - 1)
    begin = float(np.linalg.norm(track[w] - track[0])) * fps / w
    end = float(np.linalg.norm(track[-1] - track[-1 - w])) * fps / w
    left = next(i for i, x in enumerate(names) if x in ("LeftHip", "UpperLeg_L"))
    right = next(i for i, x in enumerate(names) if x in ("RightHip", "UpperLeg_R"))

    def thigh_facing(frames: slice) -> float:
        across = (P[frames, left] - P[frames, right])[:, [2, 0]]
        across = (across / np.linalg.norm(across, axis=1, keepdims=True)).mean(axis=0)
        return math.atan2(-across[0], across[1])  # forward = across turned -90 deg

    k = min(int(round(fps)), n // 2)
    rel = P - P[:, hips:hips + 1]
    cyclic = float(np.linalg.norm(rel[0] - rel[-1], axis=1).max()) < 0.05
    h0 = thigh_facing(slice(0, (w if begin < 0.25 else k) + 1))
    h1 = thigh_facing(slice(n - 1 - (w if end < 0.25 else k), n))
    heading = 0.0 if cyclic else math.degrees((h1 - h0 + math.pi) % (2 * math.pi) - math.pi)
    if isinstance(m, Turned):
        base = Motion(m.file, m.joints, m.frame_time, m.data, m.channel_index)
        heading = float(reference(Case(case.name, base, case.unit))["heading_change_deg"]) + m.total_deg  # type: ignore[arg-type]
    moved = float(np.linalg.norm(track[-1] - track[0]))
    kind = case.kind
    if kind is None:
        still0, still1, moving0, moving1 = begin < 0.25, end < 0.25, begin >= 0.5, end >= 0.5
        if moved < 0.15 and abs(heading) < 20:
            kind = "idle"
        elif abs(heading) >= 30 and moved < 0.5 and still0 and still1:
            kind = "turn"
        elif moving0 and moving1 and abs(heading) >= 30:
            kind = "moving-turn"
        elif cyclic and moving0 and moving1:
            kind = "loop"
        elif still0 and moving1:
            kind = "start"
        elif moving0 and still1:
            kind = "stop"
        elif still0 and still1:
            kind = "step" if moved <= 1.0 else "start-stop"
        else:
            kind = "move"
    return {"up": "y", "distance_m": distance, "heading_change_deg": heading, "kind": kind}


def before(cli: Path, text: str) -> dict[str, object] | None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "clip.bvh"
        path.write_text(text)
        done = subprocess.run([sys.executable, str(cli), "measure", "-f", "json", str(path)], cwd=cli.parent,
                              capture_output=True, text=True, check=False)
    if done.returncode != 0:
        return None
    (doc,) = json.loads(done.stdout)
    return dict(doc)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--shared", default="/work/shared/data/mocap")
    parser.add_argument("--before", default=None, help="A checkout whose cli.py measures the 'before' figures.")
    args = parser.parse_args()
    shared = Path(args.shared)
    if not (shared / "cmu_131_01.bvh").is_file():
        print(f"no real clips in {shared}: nothing to check")
        return 0
    cases: list[Case] = []
    for f in sorted(shared.glob("*.bvh")):
        unit = CMU_UNIT if f.name.startswith("cmu") else 0.01
        cases.append(Case(f.name, load_bvh(f), unit, bvh=f.read_text()))
    cmu = shared / "cmu_131_01.bvh"
    c = load_bvh(cmu)
    ft = c.frame_time
    stop = crop(c, 4.75, 8.27)
    cases.append(Case("cmu_131_01 4.75-8.27 s (stop)", stop, CMU_UNIT, bvh=crop_text(cmu, 4.75, 8.27, ft)))
    cases.append(Case("cmu_131_01 4.75-8.27 s played backwards (start)", replace(stop, data=stop.data[::-1].copy()),
                      CMU_UNIT))
    cases.append(Case("cmu_131_01 7.0-8.27 s (idle)", crop(c, 7.0, 8.27), CMU_UNIT, bvh=crop_text(cmu, 7.0, 8.27, ft)))
    cases.append(Case("cmu_131_01 7.0-8.27 s turned +90", turned(crop(c, 7.0, 8.27), 90.0), CMU_UNIT, 90.0))
    cases.append(Case("cmu_131_01 7.0-8.27 s turned -180", turned(crop(c, 7.0, 8.27), -180.0), CMU_UNIT, -180.0))
    for name, deg in (("dataset-1_walk_normal_002.bvh", 60.0), ("dataset-2_walk_normal_005.bvh", -120.0),
                      ("dataset-1_run_normal_001.bvh", -45.0)):
        if (shared / name).is_file():
            cases.append(Case(f"{name[:-4]} turned {deg:+.0f}", turned(load_bvh(shared / name), deg), 0.01, deg))
    for name in ("dataset-2_walk_normal_005.bvh", "cmu_131_01.bvh"):
        if (shared / name).is_file():
            base = load_bvh(shared / name)
            cmu_file = name.startswith("cmu")
            z = ZUp.of(base, 1 / 0.45 if cmu_file else 1 / 2.54)
            cases.append(Case(f"{name[:-4]} written Z-up in inches", z, CMU_UNIT if cmu_file else 0.01))
    cli = Path(args.before) / "cli.py" if args.before else None
    failures = 0
    print("| clip | up | distance m (ref) | heading deg (ref) | kind (ref) | before: up, distance, heading, kind |"
          " result |")
    print("|---|---|---|---|---|---|---|")
    for case in cases:
        ref = reference(case)
        got = measure_motion(case.motion)
        d_err = abs(got.distance_m - float(ref["distance_m"])) / max(float(ref["distance_m"]), 0.1)  # type: ignore[arg-type]
        h_err = abs(got.heading_change_deg - float(ref["heading_change_deg"]))  # type: ignore[arg-type]
        ok = got.up == ref["up"] and d_err <= 0.02 and h_err <= 5.0 and got.kind.value == ref["kind"]
        failures += not ok
        was = "-"
        if cli is not None and case.bvh is not None:
            b = before(cli, case.bvh)
            was = "unreadable" if b is None else (f"{b['up']}, {b['distance_m']:.2f}, {b['heading_change_deg']:+.1f}, "
                                                  f"{b['kind_guess']}")
        print(f"| {case.name} | {got.up} | {got.distance_m:.2f} ({ref['distance_m']:.2f}, {d_err:.1%}) | "
              f"{got.heading_change_deg:+.1f} ({ref['heading_change_deg']:+.1f}) | {got.kind.value} ({ref['kind']}) | "
              f"{was} | {'ok' if ok else 'MISSED'} |")
    print(f"{len(cases) - failures} of {len(cases)} clips within the targets")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
