"""Measuring a clip: what the planner needs, read off the motion itself.

Rules (stated once, used everywhere):

- joints by role, from their names (without a ``namespace:`` prefix): the hips (``hips``,
  ``pelvis`` or ``hip``, else the first joint), the head (``head``, else the deepest unsided joint
  below the hips), the thighs (``upleg``/``upperleg``/``thigh``, then ``hip``, then ``leg``), the
  shoulders (``shoulder``, ``upperarm``, ``arm``) and the feet (``foot``/``ankle``/``toe`` and their
  end sites), each with its side (``Left``/``L``/``_l``...);
- the body is the hips and every joint below them; a ground root above the hips is not body;
- up axis: the axis along which the head stands above the feet, averaged over the clip (override
  ``up``); its confidence is the share of that axis in the head-over-feet vector;
- floor: the 5th percentile of the feet's heights (a static joint at the origin does not count);
- unit: of metres, centimetres, millimetres, inches and CMU's own (1/0.45 inch), the one that
  makes the body's stature nearest 1.70 m, the stature being the geometric mean of the hips'
  height over 0.55 and the head joint's over 0.85 (heights above the floor, 90th percentile over
  the frames: upright ones); confidence 1 at an exact fit,
  0.5 halfway (in log scale) to the next unit; no unit within 1.2-2.2 m: the scale that makes the
  stature 1.70 m, confidence 0 (override ``unit_scale``);
- layout: the root motion is on a ground root (the file's root is not the hips, sits low, and
  travels at least half as far as the hips) or on the hips (the root is the hips, or a ground root
  that stays put while the hips travel); the track is that joint's projection on the ground
  (override ``root``);
- facing is perpendicular to the line from the right to the left thigh plus the line from the
  right to the left shoulder (their sum halves the pelvis' swing); heading change is the
  unwrapped change of facing from the start to the end, where an end at which the body moves is
  its single frame (a loop's ends are in the same phase of the gait, where the swing cancels) and
  an end at which it stands still is the mean over the start or end speed's window;
- displacement is the track's ground displacement in the initial facing frame: (forward, left);
  travel direction is its direction relative to the initial facing, end direction that of the
  track over the last window (the direction a start leaves in);
- distance is the track's ground path sampled at 10 Hz (mocap jitter at 120 Hz adds up);
  speed is distance over duration; start and end speeds are the track's chord over the first and
  last window (10% of the clip, 0.1 to 0.5 s) over that window's time;
- space is the extent of the ground track along the travel direction (for clips that hardly move,
  the largest distance of the track from its start);
- a foot is planted while its lowest point (ankle, toe or toe end) is near its ground level (the
  5th percentile of that point's height; within 5 cm or 4% of the hip height) and slow (under
  0.35 m/s); while the body is still (track under 0.25 m/s) a slow foot within 15 cm of its ground
  level is planted as well (a body at rest stands on its feet); gaps under 0.06 s are closed and
  plants under 0.04 s dropped; the entry foot is the planted foot at the first frame (both: the one
  that stays down longer; none: the one that lands first), the exit foot likewise at the last
  frame (none: the one that lifted last);
- loop: the last frame continues the first: the body's pose relative to the hips, turned into the
  facing, matches within 12% of the hip height and the hips' ground velocity within 0.3 m/s plus a
  quarter of the speed;
- kind (:class:`MotionKind`), the first that applies: *idle* (moves under 0.15 m, path under
  0.3 m, turns under 20 deg); *turn* in place (turns 30 deg or more, moves under 0.5 m, begins and
  ends still); *moving-turn* (moving at both ends, turns 30 deg or more: ``heading_change_deg`` is
  its angle; a loop that turns is one too); *loop* (a loop, moving at both ends); *start* (begins still, ends moving);
  *stop* (begins moving, ends still); *step* (begins and ends still, moves 1 m or less);
  *start-stop* (begins and ends still); otherwise *move*. Still is under 0.25 m/s, moving
  0.5 m/s or more.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..kinds import ClipKind
from .bvh import BvhError, Motion, load_bvh

STILL_MPS = 0.25
MOVING_MPS = 0.5
CURVE_SAMPLES = 17
"""Samples of a clip's root-motion progress curve (fraction of its ground path at even times)."""
STATURE_M = 1.70
UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": 0.0254 / 0.45}
"""Metres per file unit of the units a clip may be written in (CMU's: 1/0.45 inch)."""
MAX_REACH = 1e9
"""Joints farther than this from the origin, in file units, are not a body's motion (1e9 mm is 1,000 km)."""
CONFIDENT = 0.75
"""Below this confidence a decision comes with a warning."""


class MotionKind(str, Enum):
    """What a clip's motion does (the rules are in the module docstring)."""

    IDLE = "idle"
    TURN = "turn"
    LOOP = "loop"
    MOVING_TURN = "moving-turn"
    START = "start"
    STOP = "stop"
    STEP = "step"
    START_STOP = "start-stop"
    MOVE = "move"

    def __str__(self) -> str:
        return self.value

    @property
    def clip_kind(self) -> ClipKind:
        """The role such a clip takes in an animation set (UNUSED: none fits by itself)."""
        return _CLIP_KIND[self]


_CLIP_KIND = {MotionKind.IDLE: ClipKind.IDLE, MotionKind.LOOP: ClipKind.LOOP, MotionKind.START: ClipKind.PRETRANSFER,
              MotionKind.STOP: ClipKind.POSTTRANSFER, MotionKind.MOVING_TURN: ClipKind.POSTTRANSFER,
              MotionKind.TURN: ClipKind.DIRECT, MotionKind.STEP: ClipKind.DIRECT,
              MotionKind.START_STOP: ClipKind.UNUSED, MotionKind.MOVE: ClipKind.UNUSED}


class RootLayout(str, Enum):
    """Which joint carries the root motion."""

    GROUND_ROOT = "ground-root"
    HIPS = "hips"

    def __str__(self) -> str:
        return self.value


@dataclass
class Measurement:
    file: str
    duration_s: float
    fps: float
    frames: int
    unit_scale: float
    unit: str
    """The unit's name (``m``, ``cm``, ``mm``, ``inch``, ``cmu``; ``given``; ``fitted``: none fits)."""
    up: str
    layout: RootLayout
    root_joint: str
    """The joint whose ground track is the root motion."""
    confidence: dict[str, float]
    """Of the up axis, the unit and the layout (0 ... 1; 1 when given)."""
    warnings: list[str]
    distance_m: float
    displacement_m: list[float]
    speed_mps: float
    heading_change_deg: float
    travel_direction_deg: float
    end_direction_deg: float
    """Direction of travel over the last window, relative to the initial facing (a start's direction)."""
    space_m: float
    contacts: dict[str, list[list[float]]]
    entry_foot: str | None
    exit_foot: str | None
    loop: bool
    kind: MotionKind
    start_speed_mps: float
    end_speed_mps: float
    stature_m: float
    speed_profile: list[float] = field(repr=False)
    progress: list[float] = field(default_factory=list, repr=False)
    """Fraction of the ground path covered at CURVE_SAMPLES even times (0 ... 1)."""

    @property
    def kind_guess(self) -> str:
        return self.kind.value

    def as_dict(self, profile: bool = False) -> dict[str, object]:
        d = asdict(self)
        d["kind"] = self.kind.value
        d["layout"] = self.layout.value
        if not profile:
            d.pop("speed_profile")
            d.pop("progress")
        return d


# -- joints by role -----------------------------------------------------------------------------------

def _bare(name: str) -> str:
    """A joint's name without its namespace (``mixamorig:LeftFoot`` -> ``LeftFoot``)."""
    return name.rsplit(":", 1)[-1]


def _side(name: str) -> str | None:
    name = _bare(name)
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
    return [i for i, j in enumerate(motion.joints)
            if not j.end_site and any(w in _bare(j.name).lower() for w in words) and _side(j.name) == side]


def _hips(motion: Motion) -> int:
    for i, j in enumerate(motion.joints):
        if _bare(j.name).lower() in ("hips", "pelvis", "hip"):
            return i
    return 0


def _subtree(motion: Motion, top: int) -> list[int]:
    inside = {top}
    for i, j in enumerate(motion.joints):  # parents come before their children in a BVH file
        if j.parent in inside:
            inside.add(i)
    return sorted(inside)


def _first(motion: Motion, side: str, *groups: tuple[str, ...]) -> list[int]:
    for words in groups:
        found = _find(motion, words, side)
        if found:
            return found
    return []


@dataclass(frozen=True, slots=True)
class _Roles:
    hips: int
    body: list[int]
    head: int | None
    thighs: tuple[int | None, int | None]
    shoulders: tuple[int | None, int | None]
    feet: dict[str, list[int]]


def _roles(motion: Motion, P: np.ndarray) -> _Roles:
    hips = _hips(motion)
    body = _subtree(motion, hips)
    inside = set(body)

    def far(cands: list[int]) -> int | None:
        cands = [c for c in cands if c in inside]
        if not cands:
            return None
        return max(cands, key=lambda j: float(np.linalg.norm(P[0, j] - P[0, hips])))

    thighs = (far(_first(motion, "left", ("upleg", "upperleg", "thigh"), ("hip",), ("leg",))),
              far(_first(motion, "right", ("upleg", "upperleg", "thigh"), ("hip",), ("leg",))))
    shoulders = (far(_first(motion, "left", ("shoulder",), ("upperarm",), ("arm",))),
                 far(_first(motion, "right", ("shoulder",), ("upperarm",), ("arm",))))
    feet: dict[str, list[int]] = {}
    for side in ("left", "right"):
        joints = [j for j in _find(motion, ("foot", "ankle", "toe"), side) if j in inside]
        joints += [i for i, j in enumerate(motion.joints) if j.end_site and j.parent in joints]
        if joints:
            feet[side] = joints
    heads = [i for i in _find(motion, ("head",), None) if i in inside]
    head: int | None = heads[0] if heads else None
    if head is None:  # the deepest unsided joint below the hips: the top of the spine
        spine = [i for i in body if _side(motion.joints[i].name) is None and not motion.joints[i].end_site]
        depth = {hips: 0}
        for i in body[1:]:
            depth[i] = depth.get(motion.joints[i].parent, 0) + 1
        head = max(spine, key=lambda i: depth[i]) if len(spine) > 1 else None
    return _Roles(hips, body, head, thighs, shoulders, feet)


# -- axes, units, layout --------------------------------------------------------------------------------

_GROUND = {0: [1, 2], 1: [2, 0], 2: [0, 1]}
"""Ground axes (a, b) with a x b = up: the ground frame stays right-handed with up out of it."""


def _up_axis(P: np.ndarray, roles: _Roles, warnings: list[str]) -> tuple[int, float]:
    feet = [j for js in roles.feet.values() for j in js]
    if roles.head is not None and feet:
        v = (P[:, roles.head, :] - P[:, feet, :].mean(axis=1)).mean(axis=0)
        what = "the head over the feet"
    else:
        lowest = P[:, roles.body, :].min(axis=1)
        v = (P[:, roles.hips, :] - lowest).mean(axis=0)
        what = "the hips over the lowest joint (no head or feet found by name)"
    axis = int(np.argmax(np.abs(v)))
    norm = float(np.linalg.norm(v))
    confidence = abs(float(v[axis])) / norm if norm > 0 else 0.0
    if what.startswith("the hips"):
        confidence = min(confidence, 0.5)
    if v[axis] < 0:
        warnings.append(f"the body stands along -{'xyz'[axis]} ({what}); measured as if {'xyz'[axis]} were up")
        confidence = min(confidence, 0.5)
    elif confidence < CONFIDENT:
        warnings.append(f"up axis {'xyz'[axis]} is uncertain (confidence {confidence:.2f}, from {what}); "
                        "give --up if it is wrong")
    return axis, confidence


def _unit(stature_file: float, warnings: list[str]) -> tuple[str, float, float]:
    if not stature_file > 0:
        warnings.append("the body has no height; unit taken as metres (give --unit-scale)")
        return "m", 1.0, 0.0
    off = sorted((abs(math.log(stature_file * scale / STATURE_M)), name) for name, scale in UNITS.items())
    (best, name), (second, _) = off[0], off[1]
    implied = stature_file * UNITS[name]
    if not 1.2 <= implied <= 2.2:
        scale = STATURE_M / stature_file
        warnings.append(f"no known unit gives a human stature (metres would make it {stature_file:.3g} m); "
                        f"scaled to {STATURE_M} m ({scale:.4g} m per unit; give --unit-scale)")
        return "fitted", scale, 0.0
    confidence = 1.0 - best / (best + second) if best + second > 0 else 1.0
    if confidence < CONFIDENT:
        warnings.append(f"unit {name} is uncertain (stature {implied:.2f} m, confidence {confidence:.2f}); "
                        "give --unit-scale if it is wrong")
    return name, UNITS[name], confidence


def _path(track: np.ndarray, fps: float) -> float:
    every = max(1, int(round(fps / 10.0)))
    idx = np.unique(np.append(np.arange(0, len(track), every), len(track) - 1))
    return float(np.linalg.norm(np.diff(track[idx], axis=0), axis=1).sum())


def _layout(motion: Motion, P: np.ndarray, roles: _Roles, ground: list[int], up: int, fps: float,
            hip_height: float, warnings: list[str]) -> tuple[RootLayout, int, float]:
    root, hips = 0, roles.hips
    if root == hips:
        return RootLayout.HIPS, hips, 1.0
    root_path = _path(P[:, root, :][:, ground], fps)
    hips_path = _path(P[:, hips, :][:, ground], fps)
    low = float(np.median(P[:, root, up] - P[:, hips, up])) < -0.5 * hip_height
    if hips_path < 0.1:  # a body that stays put: either reading gives the same figures
        return (RootLayout.GROUND_ROOT if low else RootLayout.HIPS), (root if low else hips), 0.5
    share = root_path / hips_path
    if share >= 0.5 and low:
        return RootLayout.GROUND_ROOT, root, min(1.0, 0.5 + share / 2)
    if share <= 0.1:
        return RootLayout.HIPS, hips, 1.0 - share
    warnings.append(f"root '{motion.joints[root].name}' travels {share:.0%} as far as the hips; the track "
                    "is taken on the hips (give --root to choose)")
    return RootLayout.HIPS, hips, 0.5


# -- measuring ----------------------------------------------------------------------------------------------

def measure(path: str | Path, unit_scale: float | None = None, up: str | None = None,
            root: str | None = None) -> Measurement:
    motion = load_bvh(path)
    return measure_motion(motion, unit_scale=unit_scale, up=up, root=root)


def measure_motion(motion: Motion, unit_scale: float | None = None, up: str | None = None,
                   root: str | None = None) -> Measurement:
    if unit_scale is not None and not (math.isfinite(unit_scale) and unit_scale > 0):
        raise UsageError(f"unit scale must be a finite number above 0, not {unit_scale!r}")
    if up is not None and up.lower() not in ("x", "y", "z"):
        raise UsageError(f"up axis must be x, y or z, not {up!r}")
    if root is not None and root not in {j.name for j in motion.joints}:
        names = ", ".join(j.name for j in motion.joints if not j.end_site)
        raise UsageError(f"{motion.file}: no joint named {root!r} (joints: {names})")
    warnings: list[str] = []
    P = motion.world_positions()  # (frames, joints, 3) in file units
    reach = float(np.abs(P).max()) if np.isfinite(P).all() else math.inf
    if reach > MAX_REACH:
        raise BvhError(f"{motion.file}: joints reach {reach:.3g} file units from the origin (more than "
                       f"{MAX_REACH:.0e}): not the motion of a body")
    roles = _roles(motion, P)
    if up is None:
        up_axis, up_conf = _up_axis(P, roles, warnings)
    else:
        up_axis, up_conf = "xyz".index(up.lower()), 1.0
    ground = _GROUND[up_axis]
    feet = [j for js in roles.feet.values() for j in js]
    floor = float(np.percentile(P[:, feet or roles.body, up_axis], 5))
    hips = roles.hips
    hip_height_file = float(np.percentile(P[:, hips, up_axis], 90) - floor)
    statures = [hip_height_file / 0.55]
    if roles.head is not None:
        statures.append(float(np.percentile(P[:, roles.head, up_axis], 90) - floor) / 0.85)
    stature_file = math.sqrt(statures[0] * statures[-1]) if min(statures) > 0 else max(statures)
    if unit_scale is None:
        unit, unit_scale, unit_conf = _unit(stature_file, warnings)
    else:
        unit, unit_conf = "given", 1.0
    P = P * unit_scale
    hip_height = hip_height_file * unit_scale
    fps = motion.fps
    n = motion.frames
    if root is None:
        layout, track_joint, layout_conf = _layout(motion, P, roles, ground, up_axis, fps, hip_height, warnings)
    else:
        track_joint = motion.index(root)
        layout = RootLayout.HIPS if track_joint == hips else RootLayout.GROUND_ROOT
        layout_conf = 1.0
    track = P[:, track_joint, :][:, ground]
    facing = _facing(P, roles, ground, track, fps)
    window = min(max(1, n // 10, int(round(fps * 0.1))), max(1, int(round(fps * 0.5))), max(1, n - 1))
    start_speed = float(np.linalg.norm(track[window] - track[0])) * fps / window if n > 1 else 0.0
    end_speed = float(np.linalg.norm(track[-1] - track[-1 - window])) * fps / window if n > 1 else 0.0
    f0 = float(facing[: window + 1].mean()) if start_speed < STILL_MPS else float(facing[0])
    f1 = float(facing[-1 - window:].mean()) if end_speed < STILL_MPS else float(facing[-1])
    heading_change = math.degrees(f1 - f0)
    disp = track[-1] - track[0]
    c, s = math.cos(f0), math.sin(f0)
    fwd = float(disp[0] * c + disp[1] * s)
    left = float(-disp[0] * s + disp[1] * c)
    distance = _path(track, fps)
    steps = np.linalg.norm(np.diff(track, axis=0), axis=1)
    covered = np.concatenate([[0.0], np.cumsum(steps)])
    times = np.linspace(0.0, n - 1, CURVE_SAMPLES)
    progress = np.interp(times, np.arange(n), covered / covered[-1]) if covered[-1] > 1e-6 else \
        np.linspace(0.0, 1.0, CURVE_SAMPLES)
    duration = (n - 1) / fps if n > 1 else 1.0 / fps
    speed = _speed_profile(track, fps)
    moved = math.hypot(fwd, left)
    travel = math.degrees(math.atan2(left, fwd)) if moved > 1e-6 else 0.0
    if moved > 0.15:
        u = disp / np.linalg.norm(disp)
        proj = (track - track[0]) @ u
        space = float(proj.max() - proj.min())
    else:
        space = float(np.linalg.norm(track - track[0], axis=1).max())
    tail = track[-1] - track[-1 - window] if n > 1 else np.zeros(2)
    if float(np.linalg.norm(tail)) > 1e-6:
        end_dir = math.degrees(math.atan2(float(tail[1]), float(tail[0])) - f0)
        end_dir = (end_dir + 180.0) % 360.0 - 180.0
    else:
        end_dir = travel
    contacts, entry, exit_ = _contacts(P, roles, up_axis, ground, fps, hip_height, speed)
    loop = _is_loop(P, roles, ground, track, facing, fps, hip_height, distance / duration if duration > 0 else 0.0)
    kind = classify(moved, distance, heading_change, loop, start_speed, end_speed)
    return Measurement(
        file=motion.file, duration_s=round(duration, 6), fps=round(fps, 6), frames=n, unit_scale=unit_scale,
        unit=unit, up="xyz"[up_axis], layout=layout, root_joint=motion.joints[track_joint].name,
        confidence={"up": round(up_conf, 3), "unit": round(unit_conf, 3), "layout": round(layout_conf, 3)},
        warnings=warnings, distance_m=round(distance, 4), displacement_m=[round(fwd, 4), round(left, 4)],
        speed_mps=round(distance / duration, 4) if duration > 0 else 0.0,
        heading_change_deg=round(heading_change, 2), travel_direction_deg=round(travel, 2),
        end_direction_deg=round(end_dir, 2), space_m=round(space, 4),
        contacts=contacts, entry_foot=entry, exit_foot=exit_, loop=loop, kind=kind,
        start_speed_mps=round(start_speed, 4), end_speed_mps=round(end_speed, 4),
        stature_m=round(stature_file * unit_scale, 3),
        speed_profile=[round(float(x), 4) for x in speed], progress=[round(float(x), 6) for x in progress])


def _facing(P: np.ndarray, roles: _Roles, ground: list[int], track: np.ndarray, fps: float) -> np.ndarray:
    across = np.zeros((P.shape[0], 2))
    for lj, rj in (roles.thighs, roles.shoulders):
        if lj is not None and rj is not None:
            line = (P[:, lj, :] - P[:, rj, :])[:, ground]
            across += line / np.maximum(np.linalg.norm(line, axis=1, keepdims=True), 1e-9)
    if np.abs(across).sum() > 0:
        forward = np.stack([across[:, 1], -across[:, 0]], axis=1)  # left is +90 deg from forward
    else:  # no sided joints: the direction of travel
        forward = np.gradient(track, axis=0) if len(track) > 1 else np.array([[1.0, 0.0]])
    return np.unwrap(np.arctan2(forward[:, 1], forward[:, 0]))


def _smooth(x: np.ndarray, width: int) -> np.ndarray:
    """Moving average that stays unbiased at the ends (it averages only the samples it has)."""
    if width <= 1 or len(x) < 2:
        return x
    kernel = np.ones(width)
    return np.convolve(x, kernel, mode="same") / np.convolve(np.ones(len(x)), kernel, mode="same")


def _speed_profile(track: np.ndarray, fps: float) -> np.ndarray:
    if len(track) < 2:
        return np.zeros(len(track))
    v = np.linalg.norm(np.gradient(track, axis=0), axis=1) * fps
    return _smooth(v, max(1, int(round(fps * 0.1))))


def _contacts(P: np.ndarray, roles: _Roles, up_axis: int, ground: list[int], fps: float, hip_height: float,
              body_speed: np.ndarray) -> tuple[dict[str, list[list[float]]], str | None, str | None]:
    n = P.shape[0]
    out: dict[str, list[list[float]]] = {}
    planted_at: dict[str, np.ndarray] = {}
    near = max(0.05, 0.04 * hip_height)
    body_still = body_speed < STILL_MPS
    for side, joints in roles.feet.items():
        heights = P[:, joints, up_axis]
        level = np.percentile(heights, 5, axis=0)
        above = heights - level  # each point's height above its own ground level
        lowest = above.argmin(axis=1)
        h = above[np.arange(n), lowest]
        if n > 1:
            speeds = np.linalg.norm(np.gradient(P[:, joints, :][:, :, ground], axis=0), axis=2) * fps
            v = _smooth(speeds[np.arange(n), lowest], max(1, int(round(fps * 0.05))))
        else:
            v = np.zeros(n)
        planted = ((h < near) & (v < 0.35)) | (body_still & (h < 0.15) & (v < STILL_MPS))
        planted = _clean(planted, gap=max(2, int(fps * 0.06)), shortest=max(2, int(fps * 0.04)))
        planted_at[side] = planted
        last = max(n - 1, 1)
        out[side] = [[round(a / last, 4), round((b - 1) / last, 4)] for a, b in _runs(planted)]

    def foot_at(frame: int, towards: int) -> str | None:
        down = [s for s, p in planted_at.items() if p[frame]]
        if len(down) == 1:
            return down[0]

        def run(s: str, value: bool) -> int:  # frames from `frame` while planted == value
            p, k, count = planted_at[s], frame, 0
            while 0 <= k < n and p[k] == value:
                count += 1
                k += towards
            return count

        if len(down) == 2:  # both planted: the one that stays down longer in that direction
            return max(down, key=lambda s: run(s, True))
        if not planted_at:
            return None
        feet = [s for s in planted_at if planted_at[s].any()]
        return min(feet, key=lambda s: run(s, False)) if feet else None  # the nearest plant

    return out, foot_at(0, 1), foot_at(n - 1, -1)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(), strict=True))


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


def _is_loop(P: np.ndarray, roles: _Roles, ground: list[int], track: np.ndarray, facing: np.ndarray, fps: float,
             hip_height: float, speed: float) -> bool:
    if P.shape[0] < 4:
        return False

    def pose(k: int) -> np.ndarray:  # the body relative to the hips, on the ground turned into the facing
        rel = P[k, roles.body, :] - P[k, roles.hips, :]
        flat = _turn2(rel[:, ground].T, -float(facing[k])).T
        others = np.delete(rel, ground, axis=1)
        return np.concatenate([flat, others], axis=1)

    pose_gap = float(np.abs(pose(0) - pose(P.shape[0] - 1)).max())
    v0 = _turn2((track[1] - track[0]) * fps, -float(facing[0]))
    v1 = _turn2((track[-1] - track[-2]) * fps, -float(facing[-1]))
    return pose_gap < 0.12 * hip_height and float(np.linalg.norm(v0 - v1)) < 0.3 + 0.25 * speed


def _turn2(v: np.ndarray, angle: float) -> np.ndarray:
    """Rotate ground vectors (2, ...) by ``angle`` radians."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([v[0] * c - v[1] * s, v[0] * s + v[1] * c])


def classify(moved: float, distance: float, heading: float, loop: bool, start: float, end: float) -> MotionKind:
    """The kind of a clip from its figures (the rules are in the module docstring)."""
    begins_still, ends_still = start < STILL_MPS, end < STILL_MPS
    begins_moving, ends_moving = start >= MOVING_MPS, end >= MOVING_MPS
    if moved < 0.15 and distance < 0.3 and abs(heading) < 20:
        return MotionKind.IDLE
    if abs(heading) >= 30 and moved < 0.5 and begins_still and ends_still:
        return MotionKind.TURN
    if begins_moving and ends_moving and abs(heading) >= 30:
        return MotionKind.MOVING_TURN
    if loop and begins_moving and ends_moving:
        return MotionKind.LOOP
    if begins_still and ends_moving:
        return MotionKind.START
    if begins_moving and ends_still:
        return MotionKind.STOP
    if begins_still and ends_still:
        return MotionKind.STEP if moved <= 1.0 else MotionKind.START_STOP
    return MotionKind.MOVE
