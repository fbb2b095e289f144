"""Synthetic BVH clips with known answers: walks, starts, stops, turns, steps and idles.

A clip is described by a :class:`ClipSpec` (phases of speed and turning over time); :func:`synth_bvh`
walks a simple biped through it and writes the BVH text in the layout, up axis and unit asked for.
The feet step for real: each foot is planted (still, on the ground) for 60% of the gait cycle and
swings (lifted, moving) otherwise, so contacts, entry and exit feet are known; a body that stands
still has both feet down. Every joint carries position channels (rotations stay zero), so the
forward kinematics reproduce the generated world positions exactly.

Layouts: ``ground-root`` (a ``joint_Root`` on the ground under the hips carries the travel, as in
the Bandai Namco dataset-1), ``static-root`` (a ``joint_Root`` that stays at the origin while the hips
travel, as in dataset-2) and ``hips-root`` (the hips are the file's root, as in CMU).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

CADENCE_HZ = 0.9
"""Gait cycles (two steps) per second at full walking speed."""
LAYOUTS = ("ground-root", "static-root", "hips-root")


@dataclass(frozen=True, slots=True)
class Phase:
    """``seconds`` of motion: the speed goes from ``speed_from`` to ``speed_to`` (m/s, smoothly) and the
    facing turns by ``turn_deg`` (positive left)."""

    seconds: float
    speed_from: float = 0.0
    speed_to: float = 0.0
    turn_deg: float = 0.0


@dataclass(frozen=True, slots=True)
class ClipSpec:
    phases: tuple[Phase, ...]
    walk_speed: float = 1.3
    """The speed at which the gait reaches its full cadence (slower speeds step proportionally slower)."""
    travel_deg: float = 0.0
    """Direction of travel relative to the facing (90: sidestep left)."""
    start_heading_deg: float = 0.0
    start_phase: float = 0.0
    """Gait phase at the first frame, in cycles (0: both feet down, left about to carry)."""


@dataclass(frozen=True, slots=True)
class Synth:
    """What was generated: the text, and the figures a measurement should find."""

    text: str
    distance_m: float
    displacement_m: tuple[float, float]
    heading_change_deg: float
    duration_s: float
    planted: dict[str, np.ndarray] = field(repr=False)
    """Per foot, per frame: planted or not."""


def walk_loop(cycles: int = 2, speed: float = 1.3) -> ClipSpec:
    """Whole gait cycles at a steady ``speed`` (at full cadence: the last frame continues the first)."""
    return ClipSpec((Phase(cycles / CADENCE_HZ, speed, speed),), walk_speed=speed)


def start(speed: float = 1.3, turn_deg: float = 0.0, travel_deg: float = 0.0) -> ClipSpec:
    return ClipSpec((Phase(0.4), Phase(1.2, 0.0, speed, turn_deg), Phase(0.6, speed, speed)), travel_deg=travel_deg)


def stop(speed: float = 1.3) -> ClipSpec:
    return ClipSpec((Phase(0.6, speed, speed), Phase(1.2, speed, 0.0), Phase(0.5)))


def turn_in_place(turn_deg: float = 90.0) -> ClipSpec:
    return ClipSpec((Phase(0.3), Phase(1.0, 0.0, 0.0, turn_deg), Phase(0.3)))


def moving_turn(turn_deg: float = 90.0, speed: float = 1.3) -> ClipSpec:
    return ClipSpec((Phase(0.3, speed, speed), Phase(1.2, speed, speed, turn_deg), Phase(0.3, speed, speed)))


def step(length_m: float = 0.5) -> ClipSpec:
    peak = length_m / 0.6  # the speed rises to `peak` and back over 1.2 s: a smoothstep ramp covers half each
    return ClipSpec((Phase(0.3), Phase(0.6, 0.0, peak), Phase(0.6, peak, 0.0), Phase(0.3)))


def idle(seconds: float = 2.0) -> ClipSpec:
    return ClipSpec((Phase(seconds),))


def _smoothstep(u: np.ndarray) -> np.ndarray:
    return u * u * (3.0 - 2.0 * u)


def _profiles(spec: ClipSpec, fps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: time, speed, heading (radians)."""
    total = sum(p.seconds for p in spec.phases)
    n = max(2, int(round(total * fps)) + 1)
    t = np.arange(n) / fps
    speed = np.zeros(n)
    heading = np.full(n, math.radians(spec.start_heading_deg))
    t0, turned = 0.0, 0.0
    for k, p in enumerate(spec.phases):
        inside = (t >= t0 - 1e-9) & ((t <= t0 + p.seconds + 1e-9) | (k == len(spec.phases) - 1))
        u = _smoothstep(np.clip((t[inside] - t0) / p.seconds, 0.0, 1.0)) if p.seconds > 0 else np.ones(inside.sum())
        speed[inside] = p.speed_from + (p.speed_to - p.speed_from) * u
        heading[inside] = np.radians(spec.start_heading_deg + turned + p.turn_deg * u)
        turned += p.turn_deg
        t0 += p.seconds
    return t, speed, heading


def synth_bvh(spec: ClipSpec, *, layout: str = "ground-root", up: str = "y", unit_m: float = 0.01,
              fps: float = 30.0, noise_m: float = 0.0, seed: int = 0, names: str = "bandai") -> Synth:
    """The BVH text of ``spec`` and its known figures (metres, degrees; see the module docstring).

    ``names``: joint names as in Bandai Namco's files (``UpperLeg_L``), Mixamo's (``LeftUpLeg``) or
    Mixamo's with its namespace (``mixamorig:LeftUpLeg``)."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}")
    t, speed, heading = _profiles(spec, fps)
    n = len(t)
    dt = 1.0 / fps
    travel = heading + math.radians(spec.travel_deg)
    # Ground positions (forward, left) in the world frame; trapezoid integration of the velocity.
    vel = np.stack([speed * np.cos(travel), speed * np.sin(travel)], axis=1)
    ground = np.concatenate([[[0.0, 0.0]], np.cumsum((vel[1:] + vel[:-1]) / 2 * dt, axis=0)])
    phase = spec.start_phase + np.concatenate([[0.0], np.cumsum((speed[1:] + speed[:-1]) / 2 * dt)]) \
        * CADENCE_HZ / spec.walk_speed
    fwd = np.stack([np.cos(heading), np.sin(heading)], axis=1)
    left = np.stack([-np.sin(heading), np.cos(heading)], axis=1)
    width = 0.09
    world: dict[str, np.ndarray] = {}  # name -> (n, 3) as (forward, left, up)

    def at(base: np.ndarray, f: float, lft: float, h: float | np.ndarray) -> np.ndarray:
        g = base + fwd * f + left * lft
        return np.concatenate([g, np.broadcast_to(np.asarray(h, dtype=float).reshape(-1, 1), (n, 1))], axis=1)

    bob = 0.015 * np.cos(4 * math.pi * phase) * np.minimum(speed / max(spec.walk_speed, 1e-9), 1.0)
    world["Hips"] = at(ground, 0.0, 0.0, 0.93 + bob)
    world["Spine"] = at(ground, 0.0, 0.0, 1.10 + bob)
    world["Neck"] = at(ground, 0.0, 0.0, 1.48 + bob)
    world["Head"] = at(ground, 0.02, 0.0, 1.58 + bob)
    planted: dict[str, np.ndarray] = {}
    covered = (phase - spec.start_phase) * spec.walk_speed / CADENCE_HZ  # ground path so far
    still = speed < 1e-9

    def _spot(a: int, b: int, offset: float, lateral: float) -> np.ndarray:
        """Where a foot is planted: under the body if it stands still in the plant, else where the
        body is at mid-stance (the phase at which the foot is 0.3 cycles into its stance)."""
        rest = np.flatnonzero(still[a:b])
        if rest.size:
            k = a + int(rest[0])
            return ground[k] + left[k] * lateral
        mid = math.floor(phase[a] + offset) + 0.3 - offset
        s_mid = (mid - spec.start_phase) * spec.walk_speed / CADENCE_HZ
        k = int(np.clip(np.searchsorted(covered, s_mid), 1, n - 1))
        k0 = k - 1
        span = covered[k] - covered[k0]
        u = (s_mid - covered[k0]) / span if span > 1e-12 else 0.0
        pos = ground[k0] + (ground[k] - ground[k0]) * u  # extrapolates along the edge's direction
        h = heading[k0] + (heading[k] - heading[k0]) * min(max(u, 0.0), 1.0)
        return pos + np.array([-math.sin(h), math.cos(h)]) * lateral

    for side, sign, offset in (("L", 1.0, 0.0), ("R", -1.0, 0.5)):
        world[f"Shoulder_{side}"] = at(ground, 0.0, sign * 0.18, 1.42 + bob)
        world[f"UpperLeg_{side}"] = at(ground, 0.0, sign * width, 0.90 + bob)
        ideal = ground + left * sign * width
        stance = np.mod(phase + offset, 1.0) < 0.6 - 1e-9
        stance |= speed < 1e-9  # standing still: both feet down
        # A stance interval holds the foot where the ideal foot is in its middle.
        foot = np.zeros((n, 2))
        lift = np.zeros(n)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], stance.astype(np.int8), [0]])))
        plants = list(zip(edges[::2], edges[1::2], strict=True))
        spots = [_spot(a, b, offset, sign * width) for a, b in plants]
        for (a, b), spot in zip(plants, spots, strict=True):
            foot[a:b] = spot
        for k, ((_, b), (a2, _)) in enumerate(zip(plants, plants[1:], strict=False)):
            u = _smoothstep((np.arange(b, a2) - (b - 1)) / (a2 - b + 1))
            foot[b:a2] = spots[k] + (spots[k + 1] - spots[k]) * u[:, None]
            lift[b:a2] = 0.12 * np.sin(math.pi * u)
        if plants and plants[0][0] > 0:  # swinging into the first plant
            foot[: plants[0][0]] = spots[0]
            lift[: plants[0][0]] = 0.05
        if plants and plants[-1][1] < n:
            foot[plants[-1][1]:] = spots[-1]
            lift[plants[-1][1]:] = 0.05
        if not plants:
            foot[:] = ideal
            lift[:] = 0.05
        planted[{"L": "left", "R": "right"}[side]] = stance if plants else np.zeros(n, dtype=bool)
        ankle = np.concatenate([foot, (0.08 + lift)[:, None]], axis=1)
        toe = np.concatenate([foot + fwd * 0.12, (0.02 + lift)[:, None]], axis=1)
        hip = world[f"UpperLeg_{side}"]
        knee = (hip + ankle) / 2
        knee[:, :2] += fwd * 0.05
        world[f"LowerLeg_{side}"] = knee
        world[f"Foot_{side}"] = ankle
        world[f"Toes_{side}"] = toe
    if noise_m > 0:
        rng = np.random.default_rng(seed)
        for joint in world:
            world[joint] = world[joint] + rng.normal(0.0, noise_m, world[joint].shape)
    tree = [("Hips", None), ("Spine", "Hips"), ("Neck", "Spine"), ("Head", "Neck"), ("Shoulder_L", "Neck"),
            ("Shoulder_R", "Neck"), ("UpperLeg_L", "Hips"), ("LowerLeg_L", "UpperLeg_L"), ("Foot_L", "LowerLeg_L"),
            ("Toes_L", "Foot_L"), ("UpperLeg_R", "Hips"), ("LowerLeg_R", "UpperLeg_R"), ("Foot_R", "LowerLeg_R"),
            ("Toes_R", "Foot_R")]
    if layout != "hips-root":
        world["joint_Root"] = at(ground if layout == "ground-root" else np.zeros((n, 2)), 0.0, 0.0, 0.0)
        if layout == "static-root":
            world["joint_Root"][:, :2] = 0.0
        tree = [("joint_Root", None)] + [(a, b or "joint_Root") for a, b in tree]
    axes = {"y": (2, 0, 1), "z": (0, 1, 2)}[up]  # file axis of (forward, left, up)

    def to_file(p: np.ndarray) -> np.ndarray:
        out = np.zeros_like(p)
        for src, dst in enumerate(axes):
            out[:, dst] = p[:, src]
        return out / unit_m

    rename = _NAMES[names]
    file_pos = {k: to_file(v) for k, v in world.items()}
    lines = ["HIERARCHY"]
    columns: list[np.ndarray] = []
    children: dict[str | None, list[str]] = {}
    for name, parent in tree:
        children.setdefault(parent, []).append(name)

    def emit(name: str, parent: str | None, depth: int) -> None:
        pad = "\t" * depth
        local = file_pos[name] - (file_pos[parent] if parent else 0.0)
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {rename.get(name, name)}")
        lines.append(pad + "{")
        lines.append(f"{pad}\tOFFSET {local[0, 0]:.6f} {local[0, 1]:.6f} {local[0, 2]:.6f}")
        if parent is None:
            lines.append(f"{pad}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
            columns.append(np.concatenate([local, np.zeros((n, 3))], axis=1))
        else:
            lines.append(f"{pad}\tCHANNELS 3 Xposition Yposition Zposition")
            columns.append(local)
        kids = children.get(name, [])
        for kid in kids:
            emit(kid, name, depth + 1)
        if not kids:
            lines.extend([f"{pad}\tEnd Site", pad + "\t{", f"{pad}\t\tOFFSET 0 0 0", pad + "\t}"])
        lines.append(pad + "}")

    emit(tree[0][0], None, 0)
    data = np.concatenate(columns, axis=1)
    lines += ["MOTION", f"Frames: {n}", f"Frame Time: {1.0 / fps:.8f}"]
    lines += [" ".join(f"{v:.5f}" for v in row) for row in data]
    steps = np.linalg.norm(np.diff(ground, axis=0), axis=1)
    d = ground[-1] - ground[0]
    h0 = heading[0]
    disp = (float(d[0] * math.cos(h0) + d[1] * math.sin(h0)), float(-d[0] * math.sin(h0) + d[1] * math.cos(h0)))
    return Synth("\n".join(lines) + "\n", float(steps.sum()), disp, math.degrees(float(heading[-1] - heading[0])),
                 (n - 1) / fps, planted)


_MIXAMO = {"Shoulder_L": "LeftShoulder", "Shoulder_R": "RightShoulder", "UpperLeg_L": "LeftUpLeg",
           "UpperLeg_R": "RightUpLeg", "LowerLeg_L": "LeftLeg", "LowerLeg_R": "RightLeg", "Foot_L": "LeftFoot",
           "Foot_R": "RightFoot", "Toes_L": "LeftToeBase", "Toes_R": "RightToeBase"}
_NAMES: dict[str, dict[str, str]] = {
    "mixamorig": {k: f"mixamorig:{_MIXAMO.get(k, k)}" for k in
                  ("Hips", "Spine", "Neck", "Head", *_MIXAMO)},
    "bandai": {},
    "mixamo": _MIXAMO,
}
