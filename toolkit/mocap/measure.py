"""Measuring a clip: what the planner needs, read off the motion itself.

Rules (stated once, used everywhere):
- up axis: the axis along which the hips stand highest above the lowest joint (override: ``up``);
- unit: ``unit_scale`` metres per file unit, else guessed from the hip height (centimetres for
  70-120, metres for 0.7-1.2, inches for 28-48, otherwise whatever makes the hips 0.95 m high);
- the root's ground track is the hips' projection on the ground plane (it does not matter whether
  the file moves the root or the hips);
- facing is perpendicular to the line from the right to the left hip (or leg), on the ground;
- displacement is the hips' ground displacement in the initial facing frame: (forward, left);
- travel direction is the displacement's direction relative to the initial facing;
- heading change is the unwrapped change of facing from the first to the last frame;
- space is the extent of the ground track along the travel direction (for clips that hardly move,
  the largest distance of the track from its start);
- a foot is planted while its lowest point (ankle or toe) is within 5 cm of the lowest height that
  point reaches in the clip (at least 3% of the hip height) and moves slower than 0.35 m/s;
- a loop is a moving clip whose last frame continues its first: the pose relative to the hips and
  the velocity both match within 8% of the hip height;
- kind: idle (moves < 15 cm, turns < 20 deg), turn (turns >= 45 deg, travels < 1 m), loop, start
  (begins still, ends moving), stop (begins moving, ends still), start-stop, or move.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .bvh import Motion, load_bvh

STILL_MPS = 0.25
CURVE_SAMPLES = 17
"""Samples of a clip's root-motion progress curve (fraction of its ground path at even times)."""


@dataclass
class Contact:
    foot: str
    intervals: list[tuple[float, float]]
    """Planted intervals as fractions of the clip, [start, end]."""


@dataclass
class Measurement:
    file: str
    duration_s: float
    fps: float
    frames: int
    unit_scale: float
    up: str
    distance_m: float
    displacement_m: list[float]
    speed_mps: float
    heading_change_deg: float
    travel_direction_deg: float
    space_m: float
    contacts: dict[str, list[list[float]]]
    entry_foot: str | None
    exit_foot: str | None
    loop: bool
    kind_guess: str
    start_speed_mps: float
    end_speed_mps: float
    speed_profile: list[float] = field(repr=False)
    progress: list[float] = field(default_factory=list, repr=False)
    """Fraction of the ground path covered at CURVE_SAMPLES even times (0 ... 1)."""

    def as_dict(self, profile: bool = False) -> dict[str, object]:
        d = asdict(self)
        if not profile:
            d.pop("speed_profile")
            d.pop("progress")
        return d


def _side(name: str) -> str | None:
    low = name.lower()
    if low.startswith("left") or low.endswith(("_l", ".l", "left")) or (len(name) > 1 and name[0] == "L"
                                                                          and name[1].isupper()):
        return "left"
    if low.startswith("right") or low.endswith(("_r", ".r", "right")) or (len(name) > 1 and name[0] == "R"
                                                                            and name[1].isupper()):
        return "right"
    if low.startswith("l") and len(low) > 1 and low[1:] in ("hand", "foot", "toe", "ankle"):
        return "left"
    if low.startswith("r") and len(low) > 1 and low[1:] in ("hand", "foot", "toe", "ankle"):
        return "right"
    return None


def _find(motion: Motion, words: tuple[str, ...], side: str | None) -> list[int]:
    out = []
    for i, j in enumerate(motion.joints):
        low = j.name.lower()
        if any(w in low for w in words) and _side(j.name) == side:
            out.append(i)
    return out


def _hips(motion: Motion) -> int:
    for i, j in enumerate(motion.joints):
        if j.name.lower() in ("hips", "pelvis", "hip"):
            return i
    return 0


def measure(path: str | Path, unit_scale: float | None = None, up: str | None = None) -> Measurement:
    motion = load_bvh(path)
    return measure_motion(motion, unit_scale=unit_scale, up=up)


def measure_motion(motion: Motion, unit_scale: float | None = None, up: str | None = None) -> Measurement:
    P = motion.world_positions()  # (frames, joints, 3)
    hips = _hips(motion)
    axes = {"x": 0, "y": 1, "z": 2}
    if up is None:
        lowest = P.min(axis=1)
        rise = (P[:, hips, :] - lowest).mean(axis=0)
        up_axis = int(np.argmax(rise))
    else:
        up_axis = axes[up.lower()]
    ground = [a for a in range(3) if a != up_axis]
    # Keep the ground frame right-handed with "up" out of it: (a, b) such that a x b = up.
    if up_axis == 1:
        ground = [2, 0]  # z, x: z x x = +y
    elif up_axis == 0:
        ground = [1, 2]
    else:
        ground = [0, 1]
    floor = float(P[:, :, up_axis].min())
    hip_height = float(np.median(P[:, hips, up_axis]) - floor)
    if unit_scale is None:
        unit_scale = _guess_unit(hip_height)
    P = P * unit_scale
    floor *= unit_scale
    hip_height *= unit_scale
    fps = motion.fps
    n = motion.frames
    track = P[:, hips, :][:, ground]
    # Facing from the hip line.
    def hip_joints(side: str) -> list[int]:  # the highest leg joint: prefer thigh-like names to knees
        for words in (("upleg", "upperleg", "thigh"), ("hip",), ("leg",)):
            found = _find(motion, words, side)
            if found:
                return found
        return []

    lefts, rights = hip_joints("left"), hip_joints("right")
    def far(cands: list[int]) -> int | None:
        if not cands:
            return None
        return max(cands, key=lambda j: float(np.linalg.norm(P[0, j] - P[0, hips])))
    lj, rj = far(lefts), far(rights)
    if lj is not None and rj is not None:
        across = (P[:, lj, :] - P[:, rj, :])[:, ground]
        # forward = across rotated by -90 deg in the ground plane (left is +90 from forward)
        forward = np.stack([across[:, 1], -across[:, 0]], axis=1)
    else:
        d = np.gradient(track, axis=0)
        forward = d
    facing = np.unwrap(np.arctan2(forward[:, 1], forward[:, 0]))
    f0 = float(facing[0])
    heading_change = math.degrees(float(facing[-1] - facing[0]))
    disp = track[-1] - track[0]
    c, s = math.cos(f0), math.sin(f0)
    fwd = float(disp[0] * c + disp[1] * s)
    left = float(-disp[0] * s + disp[1] * c)
    steps = np.linalg.norm(np.diff(track, axis=0), axis=1)
    distance = float(steps.sum())
    covered = np.concatenate([[0.0], np.cumsum(steps)])
    times = np.linspace(0.0, n - 1, CURVE_SAMPLES)
    progress = np.interp(times, np.arange(n), covered / distance) if distance > 1e-6 else \
        np.linspace(0.0, 1.0, CURVE_SAMPLES)
    duration = (n - 1) / fps if n > 1 else 1.0 / fps
    speed = np.zeros(n)
    if n > 1:
        v = np.gradient(track, axis=0) * fps
        width = max(1, int(round(fps * 0.1)))
        kernel = np.ones(width) / width
        speed = np.convolve(np.linalg.norm(v, axis=1), kernel, mode="same")
    moved = math.hypot(fwd, left)
    travel = math.degrees(math.atan2(left, fwd)) if moved > 1e-6 else 0.0
    if moved > 0.15:
        u = disp / np.linalg.norm(disp)
        proj = (track - track[0]) @ u
        space = float(proj.max() - proj.min())
    else:
        space = float(np.linalg.norm(track - track[0], axis=1).max())
    contacts, entry, exit_ = _contacts(motion, P, up_axis, ground, fps, hip_height)
    start_speed = float(speed[: max(1, n // 10)].mean())
    end_speed = float(speed[-max(1, n // 10):].mean())
    loop = _is_loop(P, hips, track, fps, hip_height) and distance > 0.3
    kind = _kind(moved, distance, heading_change, loop, start_speed, end_speed)
    return Measurement(
        file=motion.file, duration_s=round(duration, 6), fps=round(fps, 6), frames=n, unit_scale=unit_scale,
        up="xyz"[up_axis], distance_m=round(distance, 4), displacement_m=[round(fwd, 4), round(left, 4)],
        speed_mps=round(distance / duration, 4) if duration > 0 else 0.0,
        heading_change_deg=round(heading_change, 2), travel_direction_deg=round(travel, 2), space_m=round(space, 4),
        contacts=contacts, entry_foot=entry, exit_foot=exit_, loop=loop, kind_guess=kind,
        start_speed_mps=round(start_speed, 4), end_speed_mps=round(end_speed, 4),
        speed_profile=[round(float(x), 4) for x in speed], progress=[round(float(x), 6) for x in progress])


def _guess_unit(hip_height: float) -> float:
    if 70 <= hip_height <= 120:
        return 0.01
    if 0.7 <= hip_height <= 1.2:
        return 1.0
    if 28 <= hip_height <= 48:
        return 0.0254
    return 0.95 / hip_height if hip_height > 0 else 1.0


def _contacts(motion: Motion, P: np.ndarray, up_axis: int, ground: list[int], fps: float,
              hip_height: float) -> tuple[dict[str, list[list[float]]], str | None, str | None]:
    n = P.shape[0]
    out: dict[str, list[list[float]]] = {}
    planted_at: dict[str, np.ndarray] = {}
    for side in ("left", "right"):
        joints = _find(motion, ("foot", "ankle", "toe"), side)
        joints += [i for i, j in enumerate(motion.joints) if j.end_site and j.parent in joints]
        if not joints:
            continue
        heights = P[:, joints, up_axis]
        lowest = heights.argmin(axis=1)
        h = heights[np.arange(n), lowest]
        ground_pos = P[:, joints, :][:, :, ground][np.arange(n), lowest]
        v = np.linalg.norm(np.gradient(ground_pos, axis=0), axis=1) * fps if n > 1 else np.zeros(n)
        threshold = max(0.05, 0.03 * hip_height)
        planted = _clean((h - h.min() < threshold) & (v < 0.35), gap=max(2, int(fps * 0.06)),
                         shortest=max(2, int(fps * 0.04)))
        planted_at[side] = planted
        intervals = []
        k = 0
        while k < n:
            if planted[k]:
                j = k
                while j + 1 < n and planted[j + 1]:
                    j += 1
                intervals.append([round(k / max(n - 1, 1), 4), round(j / max(n - 1, 1), 4)])
                k = j + 1
            else:
                k += 1
        out[side] = intervals

    def foot_at(frame: int, towards: int) -> str | None:
        down = [s for s, p in planted_at.items() if p[frame]]
        if len(down) == 1:
            return down[0]
        if len(down) == 2:  # both planted: the one that stays down longer in that direction
            def run(s: str) -> int:
                p, k, count = planted_at[s], frame, 0
                while 0 <= k < n and p[k]:
                    count += 1
                    k += towards
                return count
            return max(down, key=run)
        return None

    return out, foot_at(0, 1), foot_at(n - 1, -1)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def _clean(mask: np.ndarray, gap: int, shortest: int) -> np.ndarray:
    """Close gaps shorter than ``gap`` frames, then drop plants shorter than ``shortest``."""
    out = mask.copy()
    runs = _runs(out)
    for (_a0, a1), (b0, _b1) in zip(runs, runs[1:], strict=False):
        if b0 - a1 < gap:
            out[a1:b0] = True
    for a0, a1 in _runs(out):
        if a1 - a0 < shortest and not (a0 == 0 or a1 == len(out)):
            out[a0:a1] = False
    return out


def _is_loop(P: np.ndarray, hips: int, track: np.ndarray, fps: float, hip_height: float) -> bool:
    if P.shape[0] < 4:
        return False
    rel0 = P[0] - P[0, hips]
    rel1 = P[-1] - P[-1, hips]
    pose = float(np.abs(rel0 - rel1).max())
    v0 = (track[1] - track[0]) * fps
    v1 = (track[-1] - track[-2]) * fps
    return pose < 0.08 * hip_height * 2 and float(np.linalg.norm(v0 - v1)) < 0.08 * hip_height * fps * 0.5


def _kind(moved: float, distance: float, heading: float, loop: bool, start: float, end: float) -> str:
    if moved < 0.15 and abs(heading) < 20 and distance < 0.3:
        return "idle"
    if abs(heading) >= 45 and distance < 1.0:
        return "turn"
    if loop:
        return "loop"
    if start < STILL_MPS and end >= STILL_MPS * 2:
        return "start"
    if start >= STILL_MPS * 2 and end < STILL_MPS:
        return "stop"
    if start < STILL_MPS and end < STILL_MPS:
        return "start-stop"
    return "move"
