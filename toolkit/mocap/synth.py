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


LEG_M = 0.43
"""Thigh and shin length (m): the knee is placed so that both keep it (while the foot is in reach)."""
POSTURES: dict[str, tuple[float, float]] = {"stand": (0.93, 0.0), "crouch": (0.58, 35.0), "prone": (0.15, 90.0)}
"""Posture: the hips' height (m) and the trunk's lean forward (degrees; 90: lying face down)."""


def _knee(hip: np.ndarray, ankle: np.ndarray, forward: np.ndarray, bend: float) -> np.ndarray:
    """Two-bone IK: the knee LEG_M from the hip and the ankle, bent towards ``bend`` x forward."""
    d = ankle - hip
    dist = np.linalg.norm(d, axis=1, keepdims=True)
    unit = d / np.maximum(dist, 1e-9)
    perp = forward * bend - np.sum(forward * bend * unit, axis=1, keepdims=True) * unit
    perp /= np.maximum(np.linalg.norm(perp, axis=1, keepdims=True), 1e-9)
    out = np.sqrt(np.maximum(LEG_M ** 2 - (dist / 2) ** 2, 0.0))
    return (hip + ankle) / 2 + perp * out


def _rotation(axis: int, angle: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotations by ``angle`` radians about a file axis."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((len(angle), 3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3
    out[:, axis, axis] = 1.0
    out[:, i, i], out[:, i, j], out[:, j, i], out[:, j, j] = c, -s, s, c
    return out


def _swing(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, 3, 3) shortest rotations taking unit vectors ``a`` to ``b`` (n, 3)."""
    v = np.cross(a, b)
    c = np.sum(a * b, axis=1)
    k = np.zeros((len(a), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    return np.eye(3)[None] + k + (k @ k) / (1.0 + c)[:, None, None]


def _euler_zxy(r: np.ndarray) -> np.ndarray:
    """Degrees (z, x, y) with r = Rz Rx Ry: the BVH channels ``Zrotation Xrotation Yrotation``."""
    x = np.arcsin(np.clip(r[:, 2, 1], -1.0, 1.0))
    z = np.arctan2(-r[:, 0, 1], r[:, 1, 1])
    y = np.arctan2(-r[:, 2, 0], r[:, 2, 2])
    return np.degrees(np.stack([z, x, y], axis=1))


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
              fps: float = 30.0, noise_m: float = 0.0, seed: int = 0, names: str = "bandai",
              posture: str = "stand", rotations: bool = False, mirror: bool = False) -> Synth:
    """The BVH text of ``spec`` and its known figures (metres, degrees; see the module docstring).

    ``names``: joint names as in Bandai Namco's files (``UpperLeg_L``), Mixamo's (``LeftUpLeg``),
    Mixamo's with its namespace (``mixamorig:LeftUpLeg``) or a character prefix
    (``Character1_LeftUpLeg``), 3ds Max Biped's (``Bip01 L Thigh``), lower case (``l_thigh``) or
    names that say nothing of sides (``none``: ``j0``, ``j1``...). ``posture``: ``stand``,
    ``crouch`` (hips at 0.58 m, trunk leaning 35 degrees, knees bent) or ``prone`` (lying face down,
    legs stretched behind). ``rotations``: joints carry rotation channels (each bone turns towards
    its child, the hips with the heading), with position channels only where a bone's length
    changes. ``mirror``: X negated (a left-handed file)."""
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
    hips_h, lean = POSTURES[posture]
    lean_r = math.radians(lean)
    up_f, up_h = math.sin(lean_r), math.cos(lean_r)  # the trunk's direction: (forward, up)
    world["Hips"] = at(ground, 0.0, 0.0, hips_h + bob)
    for joint, along, ahead in (("Spine", 0.17, 0.0), ("Neck", 0.55, 0.0), ("Head", 0.65, 0.02)):
        world[joint] = at(ground, along * up_f + ahead * up_h, 0.0, hips_h + along * up_h - ahead * up_f + bob)
    planted: dict[str, np.ndarray] = {}
    covered = (phase - spec.start_phase) * spec.walk_speed / CADENCE_HZ  # ground path so far
    still = speed < 1e-9
    prone = posture == "prone"

    def _spot_mid(mid: float, lateral: float) -> np.ndarray:
        """Where the body is (on the ground, ``lateral`` to its left) when the gait is at phase ``mid``
        (extrapolated along the first or last step beyond the clip's ends)."""
        s_mid = (mid - spec.start_phase) * spec.walk_speed / CADENCE_HZ
        k = int(np.clip(np.searchsorted(covered, s_mid), 1, n - 1))
        k0 = k - 1
        span = covered[k] - covered[k0]
        u = (s_mid - covered[k0]) / span if span > 1e-12 else 0.0
        pos = ground[k0] + (ground[k] - ground[k0]) * u  # extrapolates along the edge's direction
        h = heading[k0] + (heading[k] - heading[k0]) * min(max(u, 0.0), 1.0)
        return pos + np.array([-math.sin(h), math.cos(h)]) * lateral

    def _spot(a: int, b: int, offset: float, lateral: float) -> np.ndarray:
        """Where a foot is planted: under the body if it stands still in the plant, else where the
        body is at mid-stance (the phase at which the foot is 0.3 cycles into its stance)."""
        rest = np.flatnonzero(still[a:b])
        if rest.size:
            k = a + int(rest[0])
            return ground[k] + left[k] * lateral
        return _spot_mid(math.floor(phase[a] + offset) + 0.3 - offset, lateral)

    for side, sign, offset in (("L", 1.0, 0.0), ("R", -1.0, 0.5)):
        world[f"Shoulder_{side}"] = at(ground, 0.49 * up_f, sign * 0.18, hips_h + 0.49 * up_h + bob)
        world[f"UpperLeg_{side}"] = at(ground, 0.03 * up_f, sign * width, hips_h - 0.03 + bob)
        ideal = ground + left * sign * width
        stance = np.mod(phase + offset, 1.0) < 0.6 - 1e-9
        stance |= still  # standing still: both feet down
        foot = np.zeros((n, 2))
        lift = np.zeros(n)
        if prone:  # legs stretched out behind, feet dragged along on the floor
            stance = np.ones(n, dtype=bool)
            foot[:] = ideal - fwd * LEG_M * 1.95
        edges = np.flatnonzero(np.diff(np.concatenate([[0], stance.astype(np.int8), [0]])))
        plants = [] if prone else list(zip(edges[::2], edges[1::2], strict=True))
        spots = [_spot(a, b, offset, sign * width) for a, b in plants]
        for (a, b), spot in zip(plants, spots, strict=True):
            foot[a:b] = spot
        for k, ((_, b), (a2, _)) in enumerate(zip(plants, plants[1:], strict=False)):
            u = _smoothstep((np.arange(b, a2) - (b - 1)) / (a2 - b + 1))
            foot[b:a2] = spots[k] + (spots[k + 1] - spots[k]) * u[:, None]
            lift[b:a2] = 0.12 * np.sin(math.pi * u)
        # Before the first plant and after the last the foot swings, from the plant before the clip
        # and towards the one after it (the swing is the last 0.4 of the foot's cycle).
        swing_u = _smoothstep(np.clip((np.mod(phase + offset, 1.0) - 0.6) / 0.4, 0.0, 1.0))
        if plants and plants[0][0] > 0:
            a0 = plants[0][0]
            before = _spot_mid(math.floor(phase[a0] + offset) - 1 + 0.3 - offset, sign * width)
            u = swing_u[:a0, None]
            foot[:a0] = before + (spots[0] - before) * u
            lift[:a0] = 0.12 * np.sin(math.pi * u[:, 0])
        if plants and plants[-1][1] < n:
            b1 = plants[-1][1]
            after = _spot_mid(math.floor(phase[plants[-1][0]] + offset) + 1 + 0.3 - offset, sign * width)
            u = swing_u[b1:, None]
            foot[b1:] = spots[-1] + (after - spots[-1]) * u
            lift[b1:] = 0.12 * np.sin(math.pi * u[:, 0])
        if not plants and not prone:
            foot[:] = ideal
            lift[:] = 0.05
        planted[{"L": "left", "R": "right"}[side]] = stance if (plants or prone) else np.zeros(n, dtype=bool)
        hip = world[f"UpperLeg_{side}"]
        if prone:
            ankle = np.concatenate([foot, np.full((n, 1), 0.10)], axis=1)
            toe = np.concatenate([foot - fwd * 0.10, np.full((n, 1), 0.03)], axis=1)
        else:
            ankle = np.concatenate([foot, (0.08 + lift)[:, None]], axis=1)
            toe = np.concatenate([foot + fwd * 0.12, (0.02 + lift)[:, None]], axis=1)
        world[f"LowerLeg_{side}"] = _knee(hip, ankle, np.concatenate([fwd, np.zeros((n, 1))], axis=1),
                                          -1.0 if prone else 1.0)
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
    if mirror:  # a left-handed file: X negated
        for v in file_pos.values():
            v[:, 0] *= -1.0
    lines = ["HIERARCHY"]
    columns: list[np.ndarray] = []
    children: dict[str | None, list[str]] = {}
    for name, parent in tree:
        children.setdefault(parent, []).append(name)
    rot: dict[str, np.ndarray] = {}
    if rotations:
        yaw = _rotation(axes[2], heading - heading[0])
        for name, _parent in tree:
            kids = children.get(name, [])
            rot[name] = yaw
            if len(kids) == 1:  # the bone turns to its child: the child's offset stays put in its frame
                d = file_pos[kids[0]] - file_pos[name]
                d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
                rot[name] = _swing(np.einsum("nij,j->ni", yaw, d[0]), d) @ yaw

    def emit(name: str, parent: str | None, depth: int) -> None:
        pad = "\t" * depth
        local = file_pos[name] - (file_pos[parent] if parent else 0.0)
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {rename.get(name, name)}")
        lines.append(pad + "{")
        if rotations:  # local translation and rotation in the parent's frame
            frame = rot[parent] if parent else np.repeat(np.eye(3)[None], n, axis=0)
            local = np.einsum("nji,nj->ni", frame, local)
            angles = _euler_zxy(np.einsum("nji,njk->nik", frame, rot[name]))
            moves = parent is None or float(np.ptp(local, axis=0).max()) > 1e-6
            lines.append(f"{pad}\tOFFSET {local[0, 0]:.6f} {local[0, 1]:.6f} {local[0, 2]:.6f}")
            if moves:
                lines.append(f"{pad}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
                columns.append(np.concatenate([local, angles], axis=1))
            else:
                lines.append(f"{pad}\tCHANNELS 3 Zrotation Xrotation Yrotation")
                columns.append(angles)
        else:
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
    lines += [" ".join(f"{v:.6f}" for v in row) for row in data]
    steps = np.linalg.norm(np.diff(ground, axis=0), axis=1)
    d = ground[-1] - ground[0]
    h0 = heading[0]
    disp = (float(d[0] * math.cos(h0) + d[1] * math.sin(h0)), float(-d[0] * math.sin(h0) + d[1] * math.cos(h0)))
    return Synth("\n".join(lines) + "\n", float(steps.sum()), disp, math.degrees(float(heading[-1] - heading[0])),
                 (n - 1) / fps, planted)


_MIXAMO = {"Shoulder_L": "LeftShoulder", "Shoulder_R": "RightShoulder", "UpperLeg_L": "LeftUpLeg",
           "UpperLeg_R": "RightUpLeg", "LowerLeg_L": "LeftLeg", "LowerLeg_R": "RightLeg", "Foot_L": "LeftFoot",
           "Foot_R": "RightFoot", "Toes_L": "LeftToeBase", "Toes_R": "RightToeBase"}
_JOINTS = ("joint_Root", "Hips", "Spine", "Neck", "Head", *_MIXAMO)
_BIPED = {"joint_Root": "Bip01", "Hips": "Bip01 Pelvis", "Spine": "Bip01 Spine", "Neck": "Bip01 Neck",
          "Head": "Bip01 Head", **{k: "Bip01 " + v for k, v in {
              "Shoulder_L": "L Clavicle", "Shoulder_R": "R Clavicle", "UpperLeg_L": "L Thigh", "UpperLeg_R": "R Thigh",
              "LowerLeg_L": "L Calf", "LowerLeg_R": "R Calf", "Foot_L": "L Foot", "Foot_R": "R Foot",
              "Toes_L": "L Toe0", "Toes_R": "R Toe0"}.items()}}
_LOWER = {"Hips": "pelvis", "Spine": "spine_01", "Neck": "neck_01", "Head": "head", "Shoulder_L": "l_clavicle",
          "Shoulder_R": "r_clavicle", "UpperLeg_L": "l_thigh", "UpperLeg_R": "r_thigh", "LowerLeg_L": "l_calf",
          "LowerLeg_R": "r_calf", "Foot_L": "l_foot", "Foot_R": "r_foot", "Toes_L": "l_ball", "Toes_R": "r_ball"}
_NAMES: dict[str, dict[str, str]] = {
    "mixamorig": {k: f"mixamorig:{_MIXAMO.get(k, k)}" for k in ("Hips", "Spine", "Neck", "Head", *_MIXAMO)},
    "character1": {k: f"Character1_{_MIXAMO.get(k, k)}" for k in _JOINTS},
    "bandai": {},
    "mixamo": _MIXAMO,
    "biped": _BIPED,
    "lower": _LOWER,
    "none": {k: f"j{i}" for i, k in enumerate(_JOINTS)},
}
