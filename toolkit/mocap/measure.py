"""Measuring a clip: what the planner needs, read off the motion itself.

Rules (stated once, used everywhere):

- joints by role, from the skeleton's structure (names only for sides): the hips are the joint
  where two legs and a trunk branch (of the joints with three branches or more, the one with the
  largest subtree; its largest branch is the trunk, the two longest others — by bone lengths — the
  legs); the chest likewise inside the trunk (the two longest branches the arms, the longest other
  the neck); the head the last joint of the neck's longest chain; a foot the joints of a leg's
  longest chain within 35% of its length from the chain's end; a thigh or shoulder the first joint
  of its chain away from the fork. A skeleton without such a fork: the joint named hips or pelvis
  (as a word), else the root, and no legs;
- sides from a left/right token in the names of a leg's (arm's) chain in any common convention
  (``Bip01 L Thigh``, ``LeftUpLeg``, ``Character1_LeftFoot``, ``L_Thigh``, ``l_foot``, ``UpperLeg_L``,
  ``LHipJoint``, ``lfoot``); names that do not tell the legs apart: by geometry, the left leg being
  to the left of where the feet point (ankle to toe) with up out of the ground; names that put the
  left leg on the right of an upright body: a mirrored (left-handed) file, measured mirrored back
  with a warning;
- the body is the hips and every joint below them; a ground root above the hips is not body;
- up axis (signed: ``-y`` is y down): the direction in which the head stands above the feet,
  averaged over the clip; its confidence is the share of that axis in the head-over-feet vector.
  A body lying face down has its head and feet at one height: its up is out of the plane of its
  length and its hips' width, taken when the hips travel along its length (a crawl; a standing walk
  travels across it) or, still, when the feet point along the body (toes stretched behind), with
  confidence 0.6 (override ``up``);
- the ground frame: axes (a, b) with a x b = up (:func:`ground_axes`, the one place axes are decided);
- floor: the 5th percentile of the feet's heights (a static joint at the origin does not count);
- unit: of metres, centimetres, millimetres, inches and CMU's own (1/0.45 inch), the one that
  makes the body's stature nearest 1.70 m, the stature being the bones' hips-to-ankle plus
  hips-to-head lengths over 0.82 (bone lengths, the median over the frames of each joint's
  translation from its parent, are the same crouched, kneeling or lying; without legs and a trunk,
  the geometric mean of the hips' height over 0.55 and the head's over 0.85); confidence 1 at an
  exact fit, 0.5 halfway (in log scale) to the next unit; no unit within 1.2-2.2 m: the scale that
  makes the stature 1.70 m, confidence 0 (override ``unit_scale``);
- layout: the root motion is on a ground root (the file's root is not the hips, sits low, and
  travels at least half as far as the hips) or on the hips (the root is the hips, a root at the
  pelvis that travels with them, or a ground root that stays put while the hips travel); the
  track is that joint's projection on the ground (override ``root``);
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
  5th percentile of that point's height; within 5 cm or 4% of the leg's length) and slow (under
  0.35 m/s); while the body is still (track under 0.25 m/s) a slow foot within 15 cm of its ground
  level is planted as well (a body at rest stands on its feet); gaps under 0.06 s are closed and
  plants under 0.04 s dropped; the entry foot is the planted foot at the first frame (both: the one
  that stays down longer; none: the one that lands first), the exit foot likewise at the last
  frame (none: the one that lifted last);
- loop: the last frame continues the first: the body's pose relative to the hips, turned into the
  facing, matches within 12% of the leg's length and the track's ground velocity over the start
  and end speeds' windows (turned into the mean facing there) within 0.2 m/s plus 15% of the speed;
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
import re
from dataclasses import asdict, dataclass, field, replace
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
BONES_OF_STATURE = 0.82
"""Hips to ankle plus hips to head along the bones, as a share of a human's stature."""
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
    mirrored: bool
    """A left-handed file (the joints named left on the right): measured mirrored back (ground axis a negated)."""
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


_TOKENS = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")
_LEFT = frozenset(("left", "l", "lft", "lt"))
_RIGHT = frozenset(("right", "r", "rgt", "rt"))
_BODY_PARTS = ("hand", "foot", "toe", "ankle", "thigh", "leg", "upleg", "hip", "knee", "arm", "shoulder", "clavicle")


def _side(name: str) -> str | None:
    """``left``/``right`` from a side token in a joint's name in any common convention (``Bip01 L Thigh``,
    ``LeftUpLeg``, ``Character1_LeftFoot``, ``L_Thigh``, ``l_foot``, ``UpperLeg_L``, ``thigh.l``, ``LHipJoint``,
    ``lfoot``), else None."""
    words = [w.lower() for w in _TOKENS.findall(_bare(name))]
    left, right = any(w in _LEFT for w in words), any(w in _RIGHT for w in words)
    if left != right:
        return "left" if left else "right"
    for w in words:  # one lower-case word: lfoot, rhand
        if len(w) > 1 and w[0] in "lr" and w[1:] in _BODY_PARTS:
            return "left" if w[0] == "l" else "right"
    return None


def _bones(motion: Motion) -> np.ndarray:
    """Each joint's bone length (its translation from its parent, median over the frames: position
    channels move joints, rotations do not change the length), in file units."""
    out = np.zeros(len(motion.joints))
    for j, joint in enumerate(motion.joints):
        t = np.repeat(joint.offset[None, :], motion.frames, axis=0)
        for name, col in zip(joint.channels, motion.channel_index[j], strict=True):
            if name.lower().endswith("position"):
                t[:, _AXIS[name[0].upper()]] = motion.data[:, col]
        out[j] = float(np.median(np.linalg.norm(t, axis=1)))
    return out


_AXIS = {"X": 0, "Y": 1, "Z": 2}


@dataclass(frozen=True, slots=True)
class _Tree:
    bone: np.ndarray
    reach: np.ndarray
    """Longest path (sum of bone lengths) from each joint down to a leaf."""
    down: list[int]
    """The child on that path (-1 at a leaf)."""
    size: list[int]
    """Joints in each joint's subtree (end sites not counted)."""


def _tree(motion: Motion) -> _Tree:
    n = len(motion.joints)
    bone = _bones(motion)
    reach = np.zeros(n)
    down = [-1] * n
    size = [0 if j.end_site else 1 for j in motion.joints]
    for j in range(n - 1, -1, -1):  # parents come before their children in a BVH file
        for c in motion.joints[j].children:
            size[j] += size[c]
            if bone[c] + reach[c] > reach[j] or down[j] < 0:
                reach[j], down[j] = bone[c] + reach[c], c
    return _Tree(bone, reach, down, size)


def _chain(tree: _Tree, top: int) -> list[int]:
    out = [top]
    while tree.down[out[-1]] >= 0:
        out.append(tree.down[out[-1]])
    return out


def _fork(motion: Motion, tree: _Tree, within: list[int], hips: bool) -> tuple[int, list[int], int] | None:
    """The joint (of ``within``) where two limbs and a trunk branch: among joints with three branches or
    more, the one with the largest subtree. Returns it, its two limbs' first joints and the trunk's.
    At the hips the trunk is the largest branch (it holds the arms and head) and the legs the two
    longest others; at the chest the arms are the two longest branches and the neck the longest other."""
    best = None
    for j in within:
        kids = [c for c in motion.joints[j].children if tree.size[c] > 0]
        if len(kids) < 3 or (best is not None and tree.size[j] <= tree.size[best[0]]):
            continue
        by_reach = sorted(kids, key=lambda c: -(tree.bone[c] + tree.reach[c]))
        if hips:
            trunk = max(kids, key=lambda c: (tree.size[c], tree.bone[c] + tree.reach[c]))
            limbs = [c for c in by_reach if c != trunk][:2]
        else:
            limbs, trunk = by_reach[:2], by_reach[2]
        best = (j, limbs, trunk)
    return best


@dataclass(frozen=True, slots=True)
class _Roles:
    hips: int
    body: list[int]
    head: int | None
    thighs: tuple[int | None, int | None]
    """(left, right)"""
    shoulders: tuple[int | None, int | None]
    feet: dict[str, list[int]]
    leg_m: float
    """Hips to ankle along a leg, in file units (bone lengths: any posture)."""
    trunk_m: float
    """Hips to head along the spine, in file units."""
    sided_by: str
    """``names``, ``geometry`` or ``none``: how left and right were told apart."""


def _lateral(tree: _Tree, chain: list[int], leg: float) -> int:
    """The first joint of a limb's chain away from the trunk (a zero-length hip or clavicle joint is not)."""
    run = 0.0
    for j in chain:
        run += float(tree.bone[j])
        if run > 0.03 * leg:
            return j
    return chain[0]


def _roles(motion: Motion) -> _Roles:
    """Joints by their place in the skeleton (the module docstring); sides by name where names say."""
    tree = _tree(motion)
    everything = list(range(len(motion.joints)))
    fork = _fork(motion, tree, everything, hips=True)
    if fork is None:
        return _roles_by_name(motion, tree)
    hips, legs, trunk = fork
    body = _subtree(motion, hips)
    leg_chains = [_chain(tree, top) for top in legs]
    leg_len = max(float(tree.bone[top] + tree.reach[top]) for top in legs)
    feet_sets, ankles = [], []
    for chain in leg_chains:
        total = float(tree.bone[chain[0]] + tree.reach[chain[0]])
        tail = [j for j in chain if float(tree.reach[j]) <= 0.35 * total]
        feet_sets.append(tail)
        ankles.append(tail[0] if tail else chain[-1])
    legs_m = [sum(float(tree.bone[j]) for j in chain[: chain.index(a) + 1]) for chain, a in zip(leg_chains, ankles,
                                                                                                  strict=True)]
    trunk_chain = [hips] + _chain(tree, trunk)
    upper = _fork(motion, tree, _subtree(motion, trunk), hips=False)
    shoulders: list[int | None] = [None, None]
    if upper is not None:
        chest, arms, neck = upper
        shoulders = [_lateral(tree, _chain(tree, a), leg_len) for a in arms]
        path = [hips]
        while path[-1] != chest:  # hips to chest
            path.append(next(c for c in motion.joints[path[-1]].children if chest in _subtree(motion, c)))
        trunk_chain = path + _chain(tree, neck)
    heads = [j for j in trunk_chain if not motion.joints[j].end_site]
    head = heads[-1] if len(heads) > 1 else None
    trunk_m = sum(float(tree.bone[j]) for j in trunk_chain[1: trunk_chain.index(head) + 1]) if head is not None \
        else 0.0
    thighs = [_lateral(tree, chain, leg_len) for chain in leg_chains]

    def side_of(chain: list[int]) -> str | None:
        votes = [_side(motion.joints[j].name) for j in chain]
        got = {v for v in votes if v}
        return got.pop() if len(got) == 1 else None

    sides = [side_of(chain) for chain in leg_chains]
    sided_by = "names" if set(sides) == {"left", "right"} else "none"
    if sided_by == "none":
        sides = ["left", "right"]  # provisional: told apart by geometry once the up axis is known
    order = [0, 1] if sides[0] == "left" else [1, 0]
    if upper is not None:
        arm_sides = [side_of(_chain(tree, a)) for a in upper[1]]
        if set(arm_sides) == {"left", "right"} and sided_by == "names":
            shoulders = shoulders if arm_sides[0] == "left" else shoulders[::-1]
        elif sided_by == "none":
            shoulders = [None, None]  # no names: the thighs alone give the facing
    return _Roles(hips, body, head, (thighs[order[0]], thighs[order[1]]), (shoulders[0], shoulders[1]),
                  {"left": feet_sets[order[0]], "right": feet_sets[order[1]]}, float(np.mean(legs_m)), trunk_m,
                  sided_by)


def _roles_by_name(motion: Motion, tree: _Tree) -> _Roles:
    """A skeleton without a fork of two legs and a trunk: the joint named hips or pelvis, else the root."""
    hips = next((i for i, j in enumerate(motion.joints) if {"hips", "pelvis", "hip"} &
                 {w.lower() for w in _TOKENS.findall(_bare(j.name))}), 0)
    body = _subtree(motion, hips)
    depth = {hips: 0}
    for i in body[1:]:
        depth[i] = depth.get(motion.joints[i].parent, 0) + 1
    spine = [i for i in body if _side(motion.joints[i].name) is None and not motion.joints[i].end_site]
    head = max(spine, key=lambda i: depth[i]) if len(spine) > 1 else None
    return _Roles(hips, body, head, (None, None), (None, None), {}, 0.0, 0.0, "none")


def _subtree(motion: Motion, top: int) -> list[int]:
    inside = {top}
    for i, j in enumerate(motion.joints):  # parents come before their children in a BVH file
        if j.parent in inside:
            inside.add(i)
    return sorted(inside)


# -- axes, units, layout --------------------------------------------------------------------------------

_GROUND = {0: (1, 2), 1: (2, 0), 2: (0, 1)}
"""Ground axes (a, b) with a x b = up: the ground frame stays right-handed with up out of it."""
UP_AXES = ("x", "y", "z", "-x", "-y", "-z")


def check_up(up: str, subject: str = "up axis ") -> str:
    """``up`` as one of :data:`UP_AXES` (lower case), else a usage error (``subject`` starts its message)."""
    if up.lower() not in UP_AXES:
        raise UsageError(f"{subject}must be one of {', '.join(UP_AXES)}, not {up!r}")
    return up.lower()


def check_unit_scale(unit_scale: float, subject: str = "unit scale ") -> float:
    """``unit_scale`` (metres per file unit) if finite and above 0, else a usage error."""
    if not (math.isfinite(unit_scale) and unit_scale > 0):
        raise UsageError(f"{subject}must be a finite number above 0, not {unit_scale!r}")
    return float(unit_scale)


def ground_axes(up: str) -> tuple[int, int, int, float]:
    """For an up axis (``y``, ``-z``...): the file axes (a, b) of the ground, the up axis and its sign,
    with a x b = up (a right-handed ground frame with up out of it). The one place axes are decided."""
    up = check_up(up)
    k = "xyz".index(up[-1])
    a, b = _GROUND[k]
    return (a, b, k, 1.0) if not up.startswith("-") else (b, a, k, -1.0)


def to_ground_frame(P: np.ndarray, up: str) -> np.ndarray:
    """Positions (..., 3) in file axes as (ground a, ground b, height) for the up axis ``up``."""
    a, b, k, sign = ground_axes(up)
    return np.stack([P[..., a], P[..., b], sign * P[..., k]], axis=-1)


def _up_axis(P: np.ndarray, roles: _Roles, fps: float, warnings: list[str]) -> tuple[str, float]:
    """The up axis (signed) and its confidence (the module docstring)."""
    feet = [j for js in roles.feet.values() for j in js]
    if roles.head is not None and feet:
        v = (P[:, roles.head, :] - P[:, feet, :].mean(axis=1)).mean(axis=0)
        what = "the head over the feet"
        lt, rt = roles.thighs
        if lt is not None and rt is not None:
            # A body lying face down has its head and feet at one height: up is then out of the plane
            # of its length and its hips' width (feet to head crossed with right to left). Told apart
            # by the travel: up is across the way the hips move (a standing walk moves along that
            # normal, a crawl along the length); a body that stays put is taken as upright.
            n = np.cross(v, (P[:, lt, :] - P[:, rt, :]).mean(axis=0))
            every = max(1, int(round(fps / 10.0)))  # 10 Hz: mocap jitter does not add up
            steps = np.diff(P[::every, roles.hips, :], axis=0)

            def along(u: np.ndarray) -> float:
                norm = float(np.linalg.norm(u))
                return float(np.abs(steps @ (u / norm)).sum()) if norm > 0 else 0.0

            unit_v = v / max(float(np.linalg.norm(v)), 1e-12)
            lengthwise = float(np.mean([np.abs(d @ unit_v) / np.maximum(np.linalg.norm(d, axis=1), 1e-12)
                                        for d in (P[:, f[-1], :] - P[:, f[0], :] for f in roles.feet.values())]))
            moves = max(along(v), along(n)) > 0.2 * roles.leg_m
            if (moves and along(v) > 2.0 * along(n)) or (not moves and lengthwise > 0.7):
                # Moving: along its length (a crawl). Still: feet pointing along the body (toes
                # stretched behind), not across it as a standing or kneeling body's feet do.
                v, what = n, "the plane of a lying body (face down)"
    else:
        lowest = P[:, roles.body, :].min(axis=1)
        v = (P[:, roles.hips, :] - lowest).mean(axis=0)
        what = "the hips over the lowest joint (no legs and trunk found)"
    axis = int(np.argmax(np.abs(v)))
    norm = float(np.linalg.norm(v))
    confidence = abs(float(v[axis])) / norm if norm > 0 else 0.0
    if not what.startswith("the head"):  # a guess: said with a warning
        confidence = min(confidence, 0.6 if what.startswith("the plane") else 0.5)
    name = ("-" if v[axis] < 0 else "") + "xyz"[axis]
    if confidence < CONFIDENT:
        warnings.append(f"up axis {name} is uncertain (confidence {confidence:.2f}, from {what}); {_override('up')}")
    return name, confidence


def _override(key: str) -> str:
    """How to say what a file holds when it is read wrong: an option of measure/scaffold, a key in a set."""
    return f"if it is wrong, say so: --{key.replace('_', '-')} to locomo measure, {key}: on the clip's entry in a set"


def _unit(stature_file: float, warnings: list[str]) -> tuple[str, float, float]:
    if not stature_file > 0:
        warnings.append(f"the body has no height; unit taken as metres ({_override('unit_scale')})")
        return "m", 1.0, 0.0
    off = sorted((abs(math.log(stature_file * scale / STATURE_M)), name) for name, scale in UNITS.items())
    (best, name), (second, _) = off[0], off[1]
    implied = stature_file * UNITS[name]
    if not 1.2 <= implied <= 2.2:
        scale = STATURE_M / stature_file
        warnings.append(f"no known unit gives a human stature (metres would make it {stature_file:.3g} m); "
                        f"scaled to {STATURE_M} m ({scale:.4g} m per unit; {_override('unit_scale')})")
        return "fitted", scale, 0.0
    confidence = 1.0 - best / (best + second) if best + second > 0 else 1.0
    if confidence < CONFIDENT:
        warnings.append(f"unit {name} is uncertain (stature {implied:.2f} m, confidence {confidence:.2f}); "
                        f"{_override('unit_scale')}")
    return name, UNITS[name], confidence


def _sides(P: np.ndarray, roles: _Roles, up_conf: float, warnings: list[str]) -> tuple[_Roles, bool]:
    """Left and right by geometry: the feet point forward (ankle to toe), and left is to the left of
    forward. Without side names the legs are told apart so; with them, names on the wrong sides of an
    upright body mean a mirrored (left-handed) file. Returns the roles and whether it is mirrored.
    ``P`` is in the ground frame."""
    lt, rt = roles.thighs
    if lt is None or rt is None or len(roles.feet.get("left", [])) < 2 or len(roles.feet.get("right", [])) < 2:
        return roles, False
    fwd = sum(P[:, f[-1], :2] - P[:, f[0], :2] for f in roles.feet.values())
    foot = sum(np.linalg.norm(P[:, f[-1], :] - P[:, f[0], :], axis=1) for f in roles.feet.values())
    across = P[:, lt, :2] - P[:, rt, :2]
    pointing = np.linalg.norm(fwd, axis=1) > 0.5 * foot  # feet flat enough to point
    if not pointing.any():
        return roles, False
    lefts = (fwd[:, 0] * across[:, 1] - fwd[:, 1] * across[:, 0])[pointing]
    agree = float(np.mean(lefts > 0))
    if roles.sided_by == "none":
        if agree < 0.5:
            roles = replace(roles, thighs=(rt, lt), feet={"left": roles.feet["right"], "right": roles.feet["left"]})
        return replace(roles, sided_by="geometry"), False
    feet = [j for js in roles.feet.values() for j in js]
    rise = (P[:, roles.head, :] - P[:, feet, :].mean(axis=1)).mean(axis=0) if roles.head is not None else np.zeros(3)
    upright = float(rise[2]) > 0.7 * float(np.linalg.norm(rise))  # a lying body's feet point any way
    if agree < 0.2 and upright and up_conf >= CONFIDENT:
        warnings.append("the joints named left stand on the body's right (the feet point forward): a mirrored, "
                        "left-handed file; measured mirrored back")
        return roles, True
    return roles, False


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
    beside = float(np.median(np.linalg.norm(P[:, root, :][:, ground] - P[:, hips, :][:, ground], axis=1)))
    if share >= 0.5 and not low and beside < 0.5 * hip_height:  # a root at the pelvis: it is the hips
        return RootLayout.HIPS, hips, min(1.0, 0.5 + share / 2)
    if share >= 0.5 and low:
        return RootLayout.GROUND_ROOT, root, min(1.0, 0.5 + share / 2)
    if share <= 0.1:
        return RootLayout.HIPS, hips, 1.0 - share
    warnings.append(f"root '{motion.joints[root].name}' travels {share:.0%} as far as the hips; the track "
                    f"is taken on the hips ({_override('root')})")
    return RootLayout.HIPS, hips, 0.5


# -- measuring ----------------------------------------------------------------------------------------------

def measure(path: str | Path, unit_scale: float | None = None, up: str | None = None,
            root: str | None = None) -> Measurement:
    motion = load_bvh(path)
    return measure_motion(motion, unit_scale=unit_scale, up=up, root=root)


def measure_files(files: list[Path], unit_scale: float | None = None, up: str | None = None,
                  root: str | None = None) -> tuple[list[Measurement], list[BvhError | OSError]]:
    """Measure each file; one that cannot be read does not hold back the others: the measurements
    of those read, and the errors of those not, each in order. A single file's error is raised."""
    results: list[Measurement] = []
    errors: list[BvhError | OSError] = []
    for f in files:
        try:
            results.append(measure(f, unit_scale=unit_scale, up=up, root=root))
        except (BvhError, OSError) as exc:
            if len(files) == 1:
                raise
            errors.append(exc)
    return results, errors


def measure_motion(motion: Motion, unit_scale: float | None = None, up: str | None = None,
                   root: str | None = None) -> Measurement:
    if unit_scale is not None:
        unit_scale = check_unit_scale(unit_scale)
    if up is not None:
        up = check_up(up)
    if root is not None and root not in {j.name for j in motion.joints}:
        names = ", ".join(j.name for j in motion.joints if not j.end_site)
        raise UsageError(f"{motion.file}: no joint named {root!r} (joints: {names})")
    warnings: list[str] = []
    P = motion.world_positions()  # (frames, joints, 3) in file units
    reach = float(np.abs(P).max()) if np.isfinite(P).all() else math.inf
    if reach > MAX_REACH:
        raise BvhError(f"{motion.file}: joints reach {reach:.3g} file units from the origin (more than "
                       f"{MAX_REACH:.0e}): not the motion of a body")
    roles = _roles(motion)
    if up is None:
        up, up_conf = _up_axis(P, roles, motion.fps, warnings)
    else:
        up_conf = 1.0
    P = to_ground_frame(P, up)  # from here on: (ground a, ground b, height)
    ground, up_axis = [0, 1], 2
    roles, mirrored = _sides(P, roles, up_conf, warnings)
    if mirrored:
        P[:, :, 0] *= -1.0
    feet = [j for js in roles.feet.values() for j in js]
    floor = float(np.percentile(P[:, feet or roles.body, up_axis], 5))
    hips = roles.hips
    hip_height_file = float(np.percentile(P[:, hips, up_axis], 90) - floor)
    if roles.leg_m > 0 and roles.trunk_m > 0:  # bone lengths: the same in any posture
        stature_file = (roles.leg_m + roles.trunk_m) / BONES_OF_STATURE
    else:  # heights of a standing body
        statures = [hip_height_file / 0.55]
        if roles.head is not None:
            statures.append(float(np.percentile(P[:, roles.head, up_axis], 90) - floor) / 0.85)
        stature_file = math.sqrt(statures[0] * statures[-1]) if min(statures) > 0 else max(statures)
    if unit_scale is None:
        unit, unit_scale, unit_conf = _unit(stature_file, warnings)
    else:
        unit, unit_conf = "given", 1.0
    P = P * unit_scale
    leg = roles.leg_m * unit_scale if roles.leg_m > 0 else hip_height_file * unit_scale
    fps = motion.fps
    n = motion.frames
    if root is None:
        layout, track_joint, layout_conf = _layout(motion, P, roles, ground, up_axis, fps, leg, warnings)
    else:
        track_joint = motion.index(root)
        layout = RootLayout.HIPS if track_joint == hips else RootLayout.GROUND_ROOT
        layout_conf = 1.0
    hip_height = leg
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
    loop = _is_loop(P, roles, ground, track, facing, fps, hip_height,
                    distance / duration if duration > 0 else 0.0, window)
    kind = classify(moved, distance, heading_change, loop, start_speed, end_speed)
    return Measurement(
        file=motion.file, duration_s=round(duration, 6), fps=round(fps, 6), frames=n, unit_scale=unit_scale,
        unit=unit, up=up, layout=layout, root_joint=motion.joints[track_joint].name,
        confidence={"up": round(up_conf, 3), "unit": round(unit_conf, 3), "layout": round(layout_conf, 3)},
        warnings=warnings, distance_m=round(distance, 4), displacement_m=[round(fwd, 4), round(left, 4)],
        speed_mps=round(distance / duration, 4) if duration > 0 else 0.0,
        heading_change_deg=round(heading_change, 2), travel_direction_deg=round(travel, 2),
        end_direction_deg=round(end_dir, 2), space_m=round(space, 4),
        contacts=contacts, entry_foot=entry, exit_foot=exit_, loop=loop, kind=kind,
        start_speed_mps=round(start_speed, 4), end_speed_mps=round(end_speed, 4),
        stature_m=round(stature_file * unit_scale, 3), mirrored=mirrored,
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
    width = min(width, len(x))  # np.convolve's "same" returns max(len(x), width) samples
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
             hip_height: float, speed: float, window: int) -> bool:
    if P.shape[0] < 4:
        return False

    def pose(k: int) -> np.ndarray:  # the body relative to the hips, on the ground turned into the facing
        rel = P[k, roles.body, :] - P[k, roles.hips, :]
        flat = _turn2(rel[:, ground].T, -float(facing[k])).T
        others = np.delete(rel, ground, axis=1)
        return np.concatenate([flat, others], axis=1)

    pose_gap = float(np.abs(pose(0) - pose(P.shape[0] - 1)).max())
    w = window  # velocities over the start and end speeds' window: mocap jitter cancels over it
    v0 = _turn2((track[w] - track[0]) * fps / w, -float(facing[: w + 1].mean()))
    v1 = _turn2((track[-1] - track[-1 - w]) * fps / w, -float(facing[-1 - w:].mean()))
    return pose_gap < 0.12 * hip_height and float(np.linalg.norm(v0 - v1)) < 0.2 + 0.15 * speed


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
