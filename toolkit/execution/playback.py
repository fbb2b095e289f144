"""The per-clip playback rules, once: what every executor does to play a clip or a transfer.

Used by the single executor (``executor.py``, one character, with re-planning and obstacles), the
batch executor (``batch.py``, many characters in numpy passes) and the runtime's agents. Each rule
is written once, with arithmetic operators only or through the small helpers below, so that it
takes Python floats (one character) or numpy arrays (many) and gives the same numbers either way:

- **motion profile** (``Rules.profile``): chosen from typed data — the clip's ``ClipKind`` and the
  ``StateKind`` of its destination state in the compiled tables, and the action's ``ActionKind``:
  a curve measured from motion capture when the tables carry one; a start accelerates from rest; a
  posttransfer into a stance (a stop) decelerates to rest; one into a moving state (a turning
  clip, a take-off, a landing) keeps its speed (linear); everything else eases in and out;
- **warps**: the difference between where a clip was planned to start and where the character is
  is blended out over the clip (capped at ``warp_cap``; the rest is kept for a re-plan), the
  heading likewise; a turning posttransfer follows the arc between its two heading lines;
- **speed-scale ramp** of a transfer: toward the scale and rate that plant the next clip's entry foot
  on time, re-aimed every frame by the planner's own fit of the ramp (``aim``: ``fitting.fit_one``),
  never faster than the transfer's rate limit;
- **feet**: the cycle phases say which foot is planted; a planted foot is pinned where it strikes
  and held by two-bone IK (``ik.two_bone_ik_arrays``) while the leg reaches; the slide is measured
  before and after IK.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np

from ..compile.tables import Tables
from ..kinds import ActionKind, ClipKind, EndKind, StateKind, TransferKind
from ..planning.core import PlanTables
from ..planning.costs import PASS_TURN_DEG, turn_rate_limit
from ..planning.fitting import GaitRow, fit_arrays, fit_one
from ..planning.model import Action
from ..planning.sweep import ARC_LOOKAHEAD_M, pass_arc
from .ik import two_bone_ik_xyz

Point = tuple[float, float]
Num = Any  # a float, or a numpy array of them (every rule below takes either)


class Profile(IntEnum):
    """How a clip's root moves along its path over its normalised time."""

    SMOOTH = 0
    LINEAR = 1
    ACCEL = 2
    DECEL = 3
    CURVE = 4
    RAMP = 5
    """A gait change (a posttransfer into another gait, no turn: slowing down before a corner, speeding
    up after it): the speed ramps linearly from the gait it leaves (``ratio`` times the clip's mean
    speed, at most 2) to what its space and duration leave at its end (2 - ``ratio`` times)."""


@dataclass(frozen=True, slots=True)
class Leg:
    """The leg the feet are pinned with: bone lengths and where the hips are."""

    upper: float = 0.5
    lower: float = 0.5
    hip_height: float = 0.85
    hip_half_width: float = 0.1

    @property
    def reach(self) -> float:
        """How far (horizontally) a planted foot may be from its hip before the leg is straight."""
        return math.sqrt(max((self.upper + self.lower) ** 2 - self.hip_height ** 2, 0.0))


BODY_RADIUS = 0.35
RATE_EASE_PER_S = 0.5
"""How fast a non-transfer clip eases the playback rate toward its own (per second)."""
AIM_FEET_FROM_M = 0.05
"""A transfer aims its speed scale at the next foot while more than this is left to run."""
PHASE_RESET = frozenset({ActionKind.POSTTRANSFER, ActionKind.DIRECT, ActionKind.STANCE, ActionKind.EXTRA,
                         ActionKind.FAILSAFE})
"""Clips after which the foot cycle starts again (at 0)."""


# -- helpers that take floats or arrays --------------------------------------------------------------

def _array(x: Num) -> bool:
    return isinstance(x, np.ndarray)


def clip(x: Num, lo: Num, hi: Num) -> Num:
    return np.minimum(np.maximum(x, lo), hi) if _array(x) or _array(lo) else min(max(x, lo), hi)


def wrap(a: Num) -> Num:
    """An angle in (-180, 180]."""
    w = (a + 180.0) % 360.0 - 180.0
    if _array(w):
        return np.where(w == -180.0, 180.0, w)
    return 180.0 if w == -180.0 else w


def smooth(u: Num) -> Num:
    return u * u * (3.0 - 2.0 * u)


def accel(u: Num, ratio: Num) -> Num:
    """0 -> 1 starting at rest and ending at ``ratio`` times the clip's mean speed."""
    return (3 - ratio) * u * u + (ratio - 2) * u ** 3


def decel(u: Num, ratio: Num) -> Num:
    """0 -> 1 starting at ``ratio`` times the mean speed and ending at rest."""
    v = 1 - u
    return 1 - accel(v, ratio)


def curve_at(u: Num, curve: np.ndarray) -> Num:
    """A measured progress curve (samples at even times) at normalised time u; rows of ``curve``
    for arrays of u."""
    samples = curve.shape[-1]
    x = u * (samples - 1)
    if _array(u):
        lo = np.minimum(np.floor(x).astype(np.int64), samples - 2)
        part = x - lo
        rows = np.arange(len(u))
        return curve[rows, lo] * (1 - part) + curve[rows, lo + 1] * part
    lo_i = min(int(math.floor(x)), samples - 2)
    part = x - lo_i
    return float(curve[lo_i]) * (1 - part) + float(curve[lo_i + 1]) * part


def speed_ramp(u: Num, ratio: Num) -> Num:
    """0 -> 1 with the speed going linearly from ``ratio`` to 2 - ``ratio`` times the mean speed."""
    return ratio * u + (1 - ratio) * u * u


def progress(profile: Num, u: Num, ratio: Num, curve: np.ndarray | None = None) -> Num:
    """Fraction of a clip's path covered at normalised time u, by its profile."""
    if _array(profile):
        f = np.where(profile == Profile.SMOOTH, smooth(u), np.where(profile == Profile.LINEAR, u, np.where(
            profile == Profile.ACCEL, accel(u, ratio), np.where(profile == Profile.RAMP, speed_ramp(u, ratio),
                                                                decel(u, ratio)))))
        f = np.where((profile == Profile.ACCEL) | (profile == Profile.DECEL), np.clip(f, 0.0, 1.0), f)
        on_curve = profile == Profile.CURVE
        if on_curve.any() and curve is not None:
            f[on_curve] = curve_at(u[on_curve], curve[on_curve])
        return f
    if profile == Profile.CURVE:
        assert curve is not None
        return curve_at(u, curve)
    if profile == Profile.LINEAR:
        return u
    if profile == Profile.ACCEL:
        return clip(accel(u, ratio), 0.0, 1.0)
    if profile == Profile.DECEL:
        return clip(decel(u, ratio), 0.0, 1.0)
    if profile == Profile.RAMP:
        return speed_ramp(u, ratio)
    return smooth(u)


def along_path(s0x: Num, s0y: Num, s1x: Num, s1y: Num, cx: Num, cy: Num, curved: Num, f: Num) -> tuple[Num, Num]:
    """The planned root at fraction f: the straight line, or the arc through the turn's corner."""
    if _array(f):
        w0, w1, w2 = (1 - f) ** 2, 2 * (1 - f) * f, f * f
        return (np.where(curved, w0 * s0x + w1 * cx + w2 * s1x, s0x + (s1x - s0x) * f),
                np.where(curved, w0 * s0y + w1 * cy + w2 * s1y, s0y + (s1y - s0y) * f))
    if curved:
        w0, w1, w2 = (1 - f) ** 2, 2 * (1 - f) * f, f * f
        return (w0 * s0x + w1 * cx + w2 * s1x, w0 * s0y + w1 * cy + w2 * s1y)
    return (s0x + (s1x - s0x) * f, s0y + (s1y - s0y) * f)


def warped(planned: Num, offset: Num, residual: Num, u: Num) -> Num:
    """The planned coordinate with the start offset blended out over the clip (the residual stays)."""
    g = smooth(u)
    return planned + (1 - g) * (offset - residual) + residual


def clip_heading(h_in: Num, h_out: Num, h_offset: Num, u: Num, correction: Num = 0.0) -> Num:
    """The heading at normalised time u: the clip's own rotation on a smoothstep (as authored), the
    planner's ``correction`` of it (a turning clip's warp, a start's correction: degrees) spread evenly
    over the clip, so that it adds its mean rate rather than 1.5 times it to the peak, and the start
    heading offset blended out."""
    g = smooth(u)
    return wrap(h_in + (wrap(h_out - h_in) - correction) * g + correction * u + (1 - g) * h_offset)


def ramp(value: Num, target: Num, limit: Num, dt: float) -> Num:
    """``value`` moved toward ``target`` by at most ``limit * dt``."""
    step = limit * dt
    return value + clip(target - value, -step, step)


def planted(phase: Num, lo: Num, hi: Num) -> Num:
    """Whether the foot whose contact phases are [lo, hi] (wrapping past 1) is down."""
    if _array(phase):
        return np.where(lo <= hi, (lo <= phase) & (phase <= hi), (phase >= lo) | (phase <= hi))
    if lo <= hi:
        return lo <= phase <= hi
    return phase >= lo or phase <= hi


def aim(row: GaitRow, remaining: float, phase: float, foot: int, scale: float, rate: float, held_scale: float,
        held_rate: float) -> tuple[float, float]:
    """The speed scale and playback rate a transfer ramps toward so that ``foot`` plants as its end
    clip starts, ``remaining`` metres on: the planner's fit (``fitting.fit_one``) from the scale, rate
    and phase it plays now, the same model of the ramp the plan was fitted with; where no scale and
    rate inside the limits land it, the ones held (what the transfers since the last clip were last
    aimed at, else the planned ones). (Falling back to the planned ones instead switched a fit
    riding its limits to another foot cycle mid-transfer, one the ramp could no longer reach: a
    generated gait whose scale limits leave out 1 entered its stop 11.5 frames early.)"""
    s, p, ok = fit_one(row, remaining, phase, foot, scale, rate)
    return (s, p) if ok else (held_scale, held_rate)


def route_left(x: Num, y: Num, start_x: Num, start_y: Num, ux: Num, uy: Num, length: Num, nux: Num, nuy: Num,
               tangent: Num, arc_r: Num, turn: Num, prev_tangent: Num, prev_radius: Num) -> Num:
    """How far a transfer's route goes on from where the character is (``x``, ``y``) to the end T2 of
    the arc that rounds the corner at its end (``tangent``, radius ``arc_r``, ``turn`` radians onto
    the next line ``nux``, ``nuy``; 0, 0, 0: to the line's end): the rest of the arc of the corner it
    started at (``prev_tangent``, ``prev_radius``) while still on it, the straight part, its own arc
    (``steer``'s route, which the character follows). On an arc, the arc still to go is read from
    where the character is along the line the arc leads onto (a point of an arc of radius r is
    ``r sin(angle to go)`` before T2 along it): the same measure before and after the transfer
    switches, so the estimate does not jump at a passed corner. The line's length is what the
    planner timed; the arcs cut the corners shorter."""
    arr = _array(x)
    asin = np.arcsin if arr else math.asin
    along = (x - start_x) * ux + (y - start_y) * uy
    s1 = length - tangent
    on_prev = along < prev_tangent
    back = clip((prev_tangent - along) / select(prev_radius > 0.0, prev_radius, 1.0), 0.0, 1.0)
    lead = select(on_prev, prev_radius * asin(back) + maximum(s1 - prev_tangent, 0.0), maximum(s1 - along, 0.0))
    beyond_corner = (x - start_x - ux * length) * nux + (y - start_y - uy * length) * nuy  # along the next line
    to_go = clip((tangent - beyond_corner) / select(arc_r > 0.0, arc_r, 1.0), 0.0, 1.0)
    own = select(along > s1, arc_r * minimum(asin(to_go), turn), lead + arc_r * turn)
    return select(tangent > 0.0, own, lead)


def aim_arrays(rows: np.ndarray, ramp: np.ndarray, foot_phase: np.ndarray, remaining: np.ndarray,
               phase: np.ndarray, foot: np.ndarray, scale: np.ndarray, rate: np.ndarray, held_scale: np.ndarray,
               held_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``aim`` for many transfers (``fitting.fit_arrays``: the same numbers); ``rows`` their gaits'
    (speed, cycle, scale and rate limits) columns."""
    s, p, ok = fit_arrays(rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4], rows[:, 5], foot_phase,
                          remaining, phase, foot, ramp, s_in=scale, r_in=rate)
    return np.where(ok, s, held_scale), np.where(ok, p, held_rate)


def steer(x: Num, y: Num, heading: Num, start_x: Num, start_y: Num, ux: Num, uy: Num, length: Num, nux: Num,
          nuy: Num, along: Num, speed: Num, step: Num, max_turn: Num, tangent: Num = 0.0,
          arc_r: Num = 0.0, remaining: Num = math.inf) -> tuple[Num, Num, Num, Num]:
    """One frame of a transfer: toward a point ahead on its line (back onto it) — past the line's
    end onto the next line (``nux``, ``nuy``) — the heading turned at most ``max_turn`` degrees from
    ``heading``, a ``step`` long but no further along the line than the ``remaining`` metres to its
    end (measured along the line: the step is longer than that when it is not parallel to it).
    New x, y, heading and the step's length. A corner passed in the gait (``tangent`` > 0) is rounded by the
    arc of radius ``arc_r`` tangent to both lines ``tangent`` metres from the corner
    (``planning.sweep.pass_arc``, what the planner checked against the walls), steered toward from
    ``sweep.ARC_LOOKAHEAD_M`` ahead."""
    arr = _array(x)
    rounded = tangent > 0.0
    lookahead = np.maximum(1.0, speed * 0.5) if arr else max(1.0, speed * 0.5)
    ahead = along + select(rounded, ARC_LOOKAHEAD_M, lookahead)
    # On the incoming line up to the arc, then the arc, then the next line (no arc: tangent 0).
    s1 = length - tangent
    cross = ux * nuy - uy * nux
    dot = ux * nux + uy * nuy
    side = select(cross >= 0.0, 1.0, -1.0)
    turn = (np.arctan2(np.abs(cross), dot) if arr else math.atan2(abs(cross), dot)) * select(rounded, 1.0, 0.0)
    arc_len = arc_r * turn
    beyond = maximum(ahead - s1, 0.0)
    on = ahead - beyond
    on_arc = minimum(beyond, arc_len)
    phi = select(rounded, on_arc / select(rounded, arc_r, 1.0), 0.0) * side
    # the arc from its start T1 = start + u * s1 about its centre, T1 - centre = side * r * (uy, -ux)
    t1x, t1y = start_x + ux * on, start_y + uy * on
    rx, ry = side * arc_r * uy, side * arc_r * -ux
    c, s = (np.cos(phi), np.sin(phi)) if arr else (math.cos(phi), math.sin(phi))
    ox, oy = rx * c - ry * s - rx, rx * s + ry * c - ry  # the arc point relative to T1
    rest = beyond - on_arc  # past the arc, along the next line
    ax, ay = t1x + ox + nux * rest, t1y + oy + nuy * rest
    if arr:
        want = np.degrees(np.arctan2(ay - y, ax - x))
        h = heading + np.clip(wrap(want - heading), -max_turn, max_turn)
        r = np.radians(h)
        fx, fy = np.cos(r), np.sin(r)
    else:
        want = math.degrees(math.atan2(ay - y, ax - x))
        h = heading + min(max(wrap(want - heading), -max_turn), max_turn)
        r = math.radians(h)
        fx, fy = math.cos(r), math.sin(r)
    # Capping the step at ``remaining`` itself (not along the line) ended a transfer whose heading
    # is off its line (rounding a passed corner) in frames of ever shorter steps: the character stood
    # still for 2-4 frames at each corner while its feet went on.
    forward = fx * ux + fy * uy
    move = minimum(step, select(forward > 1e-9, remaining / maximum(forward, 1e-9), step))
    return x + fx * move, y + fy * move, wrap(h), move


def select(cond: Num, a: Num, b: Num) -> Num:
    if _array(cond):
        return np.where(cond, a, b)
    return a if cond else b


def maximum(a: Num, b: Num) -> Num:
    return np.maximum(a, b) if _array(a) or _array(b) else max(a, b)


def minimum(a: Num, b: Num) -> Num:
    return np.minimum(a, b) if _array(a) or _array(b) else min(a, b)


def clip_frame(s0x: Num, s0y: Num, s1x: Num, s1y: Num, cx: Num, cy: Num, curved: Num, profile: Num, ratio: Num,
               curve: np.ndarray | None, ox: Num, oy: Num, rx: Num, ry: Num, h_in: Num, h_out: Num, h_offset: Num,
               u: Num, correction: Num = 0.0) -> tuple[Num, Num, Num]:
    """Where a non-transfer clip puts the root at normalised time u: its profile along its planned
    path (or arc), the start offset blended out (``clip_heading``: the heading). Returns x, y, heading."""
    f = progress(profile, u, ratio, curve)
    px, py = along_path(s0x, s0y, s1x, s1y, cx, cy, curved, f)
    return warped(px, ox, rx, u), warped(py, oy, ry, u), clip_heading(h_in, h_out, h_offset, u, correction)


@dataclass(slots=True)
class TransferFrame:
    x: Num
    y: Num
    heading: Num
    scale: Num
    rate: Num
    phase: Num
    left: Num
    right: Num
    move: Num
    slide: Num
    """Slide of the planted feet this frame before IK (stride against playback rate)."""
    ahead: Num
    """Where a foot that strikes now is pinned: this far ahead of its hip."""


def transfer_frame(x: Num, y: Num, along: Num, remaining: Num, scale: Num, rate: Num, phase: Num, wanted: Num,
                   v: Num, cycle: Num, s_lo: Num, s_hi: Num, p_lo: Num, p_hi: Num, limit: Num, planned_rate: Num,
                   start_x: Num, start_y: Num, ux: Num, uy: Num, left_lo: Num, left_hi: Num, right_lo: Num,
                   right_hi: Num, contact_fraction: Num, dt: float, heading: Num = 0.0, length: Num = 0.0,
                   nux: Num = 0.0, nuy: Num = 0.0, turn_rate: Num = 1e9, tangent: Num = 0.0,
                   arc_r: Num = 0.0, through: Num = False) -> TransferFrame:
    """One frame of a transfer: the speed scale ramped toward ``wanted`` and the playback rate toward
    its planned value (both at most ``limit`` per second, inside their limits), the step steered back
    onto the line (and past its end onto the next, ``nux``, ``nuy``) turning at most ``turn_rate``
    degrees per second (a passed corner along its arc: ``tangent``, ``arc_r``, see ``steer``), the
    foot cycle advanced and the planted feet's slide. The step stops at the line's end unless the
    transfer goes ``through`` it into the next transfer (a corner passed in the gait), which then
    starts where the character is: no short frame at a passed corner."""
    scale = clip(ramp(scale, wanted, limit, dt), s_lo, s_hi)
    rate = clip(ramp(rate, planned_rate, limit, dt), p_lo, p_hi)
    speed = v * scale
    x, y, heading, move = steer(x, y, heading, start_x, start_y, ux, uy, length, nux, nuy, along, speed, speed * dt,
                                turn_rate * dt, tangent, arc_r, select(through, math.inf, remaining))
    phase = (phase + dt * rate / cycle) % 1.0
    left, right = planted(phase, left_lo, left_hi), planted(phase, right_lo, right_hi)
    feet_down = left * 1.0 + right * 1.0
    slide = abs(v * (scale - rate)) * dt * feet_down
    ahead = speed * (contact_fraction * cycle / maximum(rate, 1e-6)) / 2.0
    return TransferFrame(x, y, heading, scale, rate, phase, left, right, move, slide, ahead)


# -- the clip table ------------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Aim:
    """What a transfer aims its feet at (``Rules.aim_target``)."""

    foot: int
    """0 left, 1 right: the entry foot of the end clip it leads to; -1 none."""
    beyond: float
    """Metres of route from the end of its own corner's arc to that clip."""
    prev_tangent: float
    """The arc of the corner it starts at (tangent length, radius; 0, 0 for none)."""
    prev_radius: float


@dataclass(frozen=True, slots=True)
class ClipStart:
    """What playing a non-transfer clip from where the character is needs, decided at its start."""

    frames: int
    profile: Profile
    ratio: float
    offset: Point
    residual: Point
    miss: float
    """The start offset the warp blends out (capped)."""
    missed: float
    """The whole start offset when it exceeded the cap (0 when it did not)."""
    heading_offset: float
    control: Point | None
    curve: np.ndarray | None
    correction: float = 0.0
    """The planner's correction of the clip's own turn (a turning clip's warp, a start's correction)."""
    heading_out: float | None = None
    """The heading it ends at (None: the action's ``heading_out``). A turning clip into a gait
    (``EndKind.TURN``) ends at the heading it starts at plus its authored turn plus its planned warp
    (``Action.turn_warp_deg``), so that it is never played warped beyond what the planner chose: a
    heading it starts off by (an arc before it not finished turning) and what its warp leaves of the
    corner are steered by the transfer after it, at the gait's turn rate (``steer``)."""


class Rules:
    """The per-clip data of one compiled set, as playback reads it."""

    def __init__(self, tables: Tables, dt: float = 1.0 / 60.0, warp_cap: float = 0.5, leg: Leg = Leg()) -> None:
        self.t = tables
        self.dt = dt
        self.warp_cap = warp_cap
        self.leg = leg
        c, st = tables.clips, tables.states
        self.clip_index = {name: i for i, name in enumerate(tables.clip_names)}
        self.clip_kind = [ClipKind(int(k)) for k in c["kind"]]
        self.src = [int(x) for x in c["from"]]
        self.dst = [int(x) for x in c["to"]]
        self.state_kind = [StateKind(int(k)) for k in st["kind"]]
        gaits = {k for k, (sk, tk) in enumerate(zip(st["kind"], st["transfer_kind"], strict=True))
                 if StateKind(int(sk)) is StateKind.TRANSFER and int(tk) == TransferKind.GAIT}
        self.gait_change = [int(k) == ClipKind.POSTTRANSFER and self.src[i] in gaits and self.dst[i] in gaits
                            and self.src[i] != self.dst[i] and abs(float(c["turn"][i])) <= PASS_TURN_DEG
                            for i, k in enumerate(c["kind"])]
        """Per clip, whether it changes gait with no turn (``Profile.RAMP``): a run's into the walk, and back."""
        self.has_curve = [bool(x) for x in c["has_curve"]]
        self.turn = [float(x) for x in c["turn"]]
        """Per clip, its authored turn (degrees)."""
        self.gait_of_loop = {name: self.src[i] for i, name in enumerate(tables.clip_names)
                             if self.clip_kind[i] is ClipKind.LOOP}
        self.samples = int(c["progress"].shape[1])
        declared = list(tables.derived.get("turn_rate_deg_s") or [0.0] * len(tables.state_names))
        self.turn_rate = [turn_rate_limit(float(v), float(d)) if v > 0 else 1e9
                          for v, d in zip(st["speed"].tolist(), declared, strict=True)]
        """Per state, how fast its loop may be turned (degrees per second; the planner's limit)."""
        core = PlanTables(tables)
        self.arc = core.arc
        self.gait_row = core.gait
        """Per state, its fit row (``fitting.GaitRow``: the planner's)."""
        """Per state, the radius of the arc its loop passes a corner along (the planner's)."""
        self.after_start, self.after_post = core.after_start, core.after_post
        """Per clip, the foot phase a start or a posttransfer leaves its gait in (the planner's: one
        definition, ``PlanTables.phase_after_start`` / ``phase_after_post``; 0 into a stance)."""

    def transfer_line(self, a: Action, nxt: Action | None) -> tuple[float, float, float, float, float, float, float]:
        """A transfer's line (unit direction, length), the line it steers onto past its end — the
        next transfer's where it passes a corner in the gait (``EndKind.PASS``), else its own — and
        the arc it rounds that corner along (tangent length, radius: ``sweep.pass_arc`` of its
        gait's radius; 0, 0 for none)."""
        d = math.dist(a.start, a.end)
        h = math.atan2(a.end[1] - a.start[1], a.end[0] - a.start[0]) if d > 1e-9 else math.radians(a.heading_in)
        ux, uy = math.cos(h), math.sin(h)
        nux, nuy = ux, uy
        tangent = arc_r = 0.0
        if a.end_kind is EndKind.PASS and nxt is not None and nxt.kind == ActionKind.TRANSFER:
            nd = math.dist(nxt.start, nxt.end)
            if nd > 1e-9:
                nux, nuy = (nxt.end[0] - nxt.start[0]) / nd, (nxt.end[1] - nxt.start[1]) / nd
                turn = math.degrees(math.atan2(ux * nuy - uy * nux, ux * nux + uy * nuy))
                gait = self.gait_of_loop.get(a.clip)
                if gait is not None:
                    tangent, arc_r = pass_arc(self.arc[gait], turn, d, nd)
        return ux, uy, d, nux, nuy, tangent, arc_r

    def corner(self, a: Action, nxt: Action | None) -> tuple[float, float, float]:
        """The arc transfer ``a`` rounds the corner at its end along (tangent length, radius, turn
        in radians; 0, 0, 0 for none)."""
        ux, uy, _d, nux, nuy, tangent, arc_r = self.transfer_line(a, nxt)
        if tangent <= 0.0:
            return 0.0, 0.0, 0.0
        return tangent, arc_r, math.atan2(abs(ux * nuy - uy * nux), ux * nux + uy * nuy)

    def aim_target(self, actions: Sequence[Action], i: int) -> Aim:
        """What transfer ``actions[i]`` aims its feet at: the entry foot of the end clip that follows
        it unbroken — past the corners passed in the gait after it, as the planner fits a passed
        corner's transfer to the next segment's end clip (``Planner._pass_lookahead``) — and how far
        the route goes past its own corner's arc to that clip (the next transfers' lines with their
        arcs: ``route_left``), with the arc of the corner it starts at. Aiming only at an end clip
        right after it, a chain of passes played its planned scales unaimed and left the last, short
        transfer a foot cycle it could not make up (den312d: a turn 12 frames late)."""
        a = actions[i]
        prev = actions[i - 1] if i > 0 else None
        prev_t = prev_r = 0.0
        if prev is not None and prev.kind == ActionKind.TRANSFER and prev.clip == a.clip:
            prev_t, prev_r, _ = self.corner(prev, a)
        own_t, _r, _turn = self.corner(a, actions[i + 1] if i + 1 < len(actions) else None)
        beyond = 0.0
        j = i + 1
        while j < len(actions) and actions[j].kind == ActionKind.TRANSFER and actions[j].clip == a.clip:
            t, r, turn = self.corner(actions[j], actions[j + 1] if j + 1 < len(actions) else None)
            beyond += max(math.dist(actions[j].start, actions[j].end) - own_t - t, 0.0) + r * turn
            own_t = t
            j += 1
        if j < len(actions) and actions[j].kind == ActionKind.POSTTRANSFER and actions[j].foot is not None:
            return Aim(0 if actions[j].foot == "left" else 1, beyond, prev_t, prev_r)
        return Aim(-1, 0.0, prev_t, prev_r)

    def profile(self, a: Action) -> tuple[Profile, float]:
        """The clip's motion profile and, for starts and stops, its end (or start) speed in units of
        its mean speed; from the clip's kind and its destination state's kind in the tables."""
        i = self.clip_index.get(a.clip)
        if i is not None and self.has_curve[i]:
            return Profile.CURVE, 0.0
        kind = ActionKind(a.kind)
        if i is None or kind not in (ActionKind.PRETRANSFER, ActionKind.POSTTRANSFER):
            return Profile.SMOOTH, 0.0
        v = float(self.t.states["speed"][self.dst[i] if kind is ActionKind.PRETRANSFER else self.src[i]])
        dist = math.dist(a.start, a.end)
        if dist < 1e-9 or v <= 0:
            return Profile.SMOOTH, 0.0
        if kind is ActionKind.POSTTRANSFER and self.gait_change[i]:  # slowing down or speeding up
            duration = a.duration / max(a.playback_rate, 1e-6)
            return Profile.RAMP, min(max(v * duration / dist, 0.0), 2.0)
        if kind is ActionKind.POSTTRANSFER and self.state_kind[self.dst[i]] is not StateKind.STANCE:
            return Profile.LINEAR, 0.0  # a turning clip, a take-off or a landing: it keeps moving
        duration = a.duration / max(a.playback_rate, 1e-6)
        ratio = min(max(v * duration / dist, 0.0), 3.0)
        return (Profile.ACCEL if kind is ActionKind.PRETRANSFER else Profile.DECEL), ratio

    def start_clip(self, a: Action, pos: Point, heading: float) -> ClipStart:
        """A non-transfer clip started at ``pos``, ``heading``: its warp, frames and profile."""
        offset = (pos[0] - a.start[0], pos[1] - a.start[1])
        miss = math.hypot(*offset)
        residual = (0.0, 0.0)
        missed = 0.0
        if miss > self.warp_cap:  # warp only as far as the cap; the rest is left for a re-plan
            missed = miss
            keep = 1.0 - self.warp_cap / miss
            residual = (offset[0] * keep, offset[1] * keep)
            miss = self.warp_cap
        duration = a.duration / max(a.playback_rate, 1e-6)
        frames = max(1, int(round(duration / self.dt)))
        profile, ratio = self.profile(a)
        i = self.clip_index.get(a.clip)
        curve = self.t.clips["progress"][i] if profile is Profile.CURVE and i is not None else None
        kind = ActionKind(a.kind)
        correction = a.start_correction_deg if kind is ActionKind.PRETRANSFER else \
            a.turn_warp_deg if kind is ActionKind.POSTTRANSFER else 0.0
        h_out = None
        if kind is ActionKind.POSTTRANSFER and a.end_kind is EndKind.TURN and i is not None:
            h_out = wrap(heading + self.turn[i] + a.turn_warp_deg)
        return ClipStart(frames, profile, ratio, offset, residual, miss, missed, wrap(heading - a.heading_in),
                         turn_control(a), curve, correction, h_out)

    def warp_slide(self, miss: Num) -> tuple[Num, Num]:
        """Foot slide of a warp: it drags whichever foot is planted by its length; IK pins the foot
        while the drag stays within the leg's reach. (Before IK, after IK.)"""
        after = np.maximum(0.0, miss - self.leg.reach) if _array(miss) else max(0.0, miss - self.leg.reach)
        return miss, after

    def into_gait(self, a: Action) -> bool:
        """Whether clip ``a`` leaves the character in a gait (a start, a turning clip, a take-off)."""
        i = self.clip_index.get(a.clip)
        return i is not None and ActionKind(a.kind) in (ActionKind.PRETRANSFER, ActionKind.POSTTRANSFER) and \
            self.state_kind[self.dst[i]] is not StateKind.STANCE

    def phase_after(self, a: Action, phase: float) -> float:
        """The foot-cycle phase when clip ``a`` has played: a start leaves on its foot, a turning
        clip (or a take-off, a landing) at the phase the planner timed, stops and other clips
        restart the cycle."""
        kind = ActionKind(a.kind)
        i = self.clip_index.get(a.clip)
        if kind is ActionKind.PRETRANSFER and i is not None:
            return self.after_start[i]
        if kind is ActionKind.POSTTRANSFER:  # into a gait: where the planner's foot timing leaves it
            return self.after_post[i] if i is not None else 0.0
        if kind in PHASE_RESET:
            return 0.0
        return phase


def turn_control(a: Action) -> Point | None:
    """The corner of a turning clip's arc (where its two heading lines meet)."""
    turn = wrap(a.heading_out - a.heading_in)
    if a.kind != ActionKind.POSTTRANSFER or abs(turn) < 1.0:
        return None
    h1, h2 = math.radians(a.heading_in), math.radians(a.heading_out)
    d1 = (math.cos(h1), math.sin(h1))
    d2 = (math.cos(h2), math.sin(h2))
    denom = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(denom) < 1e-9:
        return None
    dx, dy = a.end[0] - a.start[0], a.end[1] - a.start[1]
    t = (dx * d2[1] - dy * d2[0]) / denom
    return (a.start[0] + d1[0] * t, a.start[1] + d1[1] * t)


def pin_foot(leg: Leg, x: Num, y: Num, fx: Num, fy: Num, side: float, down: Num, had: Num, pinned_x: Num,
             pinned_y: Num, ahead: Num) -> tuple[Num, Num, Num]:
    """One foot (``side`` 1 left, -1 right) of one character (floats) or many (arrays) in one frame:
    a foot that comes down is pinned ahead of its hip by ``ahead`` (half the ground covered while it
    is planted); a pinned foot is held by two-bone IK, and where the leg cannot reach it the foot
    goes where IK puts it (its slide). ``fx, fy`` is the facing direction. Returns the pinned x, y
    and the slide after IK."""
    hip_x = x - fy * leg.hip_half_width * side
    hip_y = y + fx * leg.hip_half_width * side
    new = down & ~had if _array(down) else (down and not had)
    px = select(new, hip_x + fx * ahead, pinned_x)
    py = select(new, hip_y + fy * ahead, pinned_y)
    held = down & had if _array(down) else (down and had)
    if not _array(held) and not held:  # one foot not held: nothing for IK to move (the same numbers)
        return px, py, 0.0
    _kx, _ky, _kz, foot_x, foot_y, _fz, error = two_bone_ik_xyz(hip_x, hip_y, leg.hip_height, px, py, 0.0,
                                                                leg.upper, leg.lower, fx, fy, 0.0)
    moved = held & (error >= 1e-9) if _array(held) else (held and error >= 1e-9)
    return select(moved, foot_x, px), select(moved, foot_y, py), select(moved, error, 0.0)


# -- one character, frame by frame -----------------------------------------------------------------

@dataclass(slots=True)
class Step:
    """One frame one character played (``Player.step``)."""

    x: float
    y: float
    heading: float
    left: bool
    """Whether the left foot is planted (a clip plays its own feet: both)."""
    right: bool
    left_foot: Point | None
    """Where the planted left foot is pinned (after IK) while a transfer pins it; None otherwise."""
    right_foot: Point | None
    phase: float | None
    """A transfer's foot-cycle phase after the frame; None in a clip."""
    lateral: float
    """A transfer's distance from its line before the step (0 in a clip)."""


class Player:
    """One character playing actions frame by frame by the rules above: what the single executor
    (``executor.Executor``) and the runtime's agents (``runtime.agent.Agent``) both move through,
    so that an agent playing a plan gives the executor's frames (positions, headings, feet). The
    batch executor plays the same rules over many characters in numpy passes.

    An action is played as ``begin`` (from where the character is), ``step`` until ``done``,
    ``end``. A transfer reads the actions after it (its corner's arc, the foot its speed scale aims
    at: ``Rules.transfer_line``, ``Rules.aim_target``) when it begins, and again on ``ahead`` when
    more actions arrive while it plays (an agent's next stack)."""

    def __init__(self, rules: Rules, pos: Point, heading: float, state: int, feet: bool = True) -> None:
        """``feet``: pin the planted feet by IK in transfers (``Step.left_foot``, ``right_foot`` and the slide
        after IK); without, the same positions, headings and planted feet, none pinned."""
        self.rules = rules
        self.feet = feet
        self.dt = rules.dt
        self.pos = pos
        self.heading = heading
        self.state = state
        """The gait (or stance) the character is in: a transfer's gait once it begins."""
        self.scale = 1.0
        self.rate = 1.0
        self.phase = 0.0
        self.last_aim: tuple[float, float] | None = None
        """The scale and rate the transfers since the last clip were last aimed at (``aim``'s
        fallback where no scale and rate land the foot any more)."""
        self.pinned: list[Point] = [(0.0, 0.0), (0.0, 0.0)]  # (left, right) feet pinned while planted
        self.pinned_ok = [False, False]
        self.slide_raw = 0.0
        self.slide_ik = 0.0
        self.travelled = 0.0
        self.max_rate_change = 0.0
        self.action: Action | None = None
        self.clip: ClipStart | None = None
        """The clip being played (``Rules.start_clip``); None in a transfer."""
        self.k = 0
        """Frames of the clip played."""
        self.steps = 0
        """Frames of the transfer played."""

    # -- an action -------------------------------------------------------------------------------------
    def begin(self, actions: Sequence[Action], i: int) -> ClipStart | None:
        """Start ``actions[i]`` from where the character is; a clip's start (its warp) is returned."""
        a = actions[i]
        self.action = a
        if a.kind == ActionKind.TRANSFER:
            self.clip = None
            self.steps = 0
            gait = self.rules.gait_of_loop.get(a.clip, self.state)
            self.state = gait
            st = self.rules.t.states
            self.v = float(st["speed"][gait])
            self.cycle = float(st["cycle_length"][gait]) or 1.0
            self.s_lo, self.s_hi = (float(x) for x in st["speed_scale"][gait])
            self.p_lo, self.p_hi = (float(x) for x in st["playback_rate"][gait])
            self.limit = float(st["rate_change_per_s"][gait]) or 0.5
            self.left_lo, self.left_hi = (float(x) for x in st["left_phase"][gait])
            self.right_lo, self.right_hi = (float(x) for x in st["right_phase"][gait])
            self.contact_fraction = (self.left_hi - self.left_lo) % 1.0
            self.turn_rate = self.rules.turn_rate[gait]
            self.row = self.rules.gait_row[gait]
            self.ahead(actions, i)
            self.rate = min(max(self.rate, self.p_lo), self.p_hi)
            return None
        c = self.rules.start_clip(a, self.pos, self.heading)
        raw, after_ik = self.rules.warp_slide(c.miss)
        self.slide_raw += raw
        self.slide_ik += after_ik
        self.clip = c
        self.k = 0
        self.control = c.control if c.control is not None else (0.0, 0.0)
        self.h_out = a.heading_out if c.heading_out is None else c.heading_out
        return c

    def ahead(self, actions: Sequence[Action], i: int) -> None:
        """Read what transfer ``actions[i]`` (being played) steers onto and aims its feet at from the
        actions after it."""
        a = actions[i]
        nxt = actions[i + 1] if i + 1 < len(actions) else None
        self.line = self.rules.transfer_line(a, nxt)
        self.turn = self.rules.corner(a, nxt)[2]
        self.aim_at = self.rules.aim_target(actions, i)
        self.through = nxt is not None and nxt.kind == ActionKind.TRANSFER  # a passed corner: no short last step

    def done(self) -> bool:
        """Whether the action begun has played out: a clip its frames, a transfer its line."""
        if self.clip is not None:
            return self.k >= self.clip.frames
        a = self.action
        assert a is not None
        ux, uy, length = self.line[0], self.line[1], self.line[2]
        along = (self.pos[0] - a.start[0]) * ux + (self.pos[1] - a.start[1]) * uy
        return length - along <= 1e-9 or self.steps > 100000

    def left_s(self) -> float:
        """Seconds the action begun has still to play: a clip its frames, a transfer what is left of its
        line at the speed it plays now."""
        if self.clip is not None:
            return (self.clip.frames - self.k) * self.dt
        a = self.action
        assert a is not None
        along = (self.pos[0] - a.start[0]) * self.line[0] + (self.pos[1] - a.start[1]) * self.line[1]
        return max(self.line[2] - along, 0.0) / max(self.v * self.scale, 1e-6)

    def step(self) -> Step:
        """Play one frame of the action begun (not ``done``)."""
        a = self.action
        assert a is not None
        c = self.clip
        if c is not None:
            self.k += 1
            u = self.k / c.frames
            control = self.control
            x, y, heading = clip_frame(a.start[0], a.start[1], a.end[0], a.end[1], control[0], control[1],
                                       c.control is not None, c.profile, c.ratio, c.curve, c.offset[0], c.offset[1],
                                       c.residual[0], c.residual[1], a.heading_in, self.h_out, c.heading_offset, u,
                                       c.correction)
            old = self.pos
            self.pos = (x, y)
            self.heading = heading
            new = ramp(self.rate, a.playback_rate, RATE_EASE_PER_S, self.dt)
            self.max_rate_change = max(self.max_rate_change, abs(new - self.rate) / self.dt)
            self.rate = new
            self.travelled += math.dist(old, self.pos)
            return Step(x, y, heading, True, True, None, None, None, 0.0)
        ux, uy, length, nux, nuy, tangent, arc_r = self.line
        pos = self.pos
        along = (pos[0] - a.start[0]) * ux + (pos[1] - a.start[1]) * uy
        remaining = length - along
        wanted, wanted_rate = a.speed_scale, a.playback_rate
        target = self.aim_at
        if target.foot >= 0:  # re-aimed by the planner's own fit over the route to the end clip
            route = route_left(pos[0], pos[1], a.start[0], a.start[1], ux, uy, length, nux, nuy, tangent, arc_r,
                               self.turn, target.prev_tangent, target.prev_radius) + target.beyond
            if route > AIM_FEET_FROM_M:
                held = self.last_aim if self.last_aim is not None else (a.speed_scale, a.playback_rate)
                wanted, wanted_rate = aim(self.row, route, self.phase, target.foot, self.scale, self.rate, *held)
                self.last_aim = (wanted, wanted_rate)
        lateral = -(pos[0] - a.start[0]) * uy + (pos[1] - a.start[1]) * ux  # before the step
        f = transfer_frame(pos[0], pos[1], along, remaining, self.scale, self.rate, self.phase, wanted, self.v,
                           self.cycle, self.s_lo, self.s_hi, self.p_lo, self.p_hi, self.limit, wanted_rate,
                           a.start[0], a.start[1], ux, uy, self.left_lo, self.left_hi, self.right_lo, self.right_hi,
                           self.contact_fraction, self.dt, self.heading, length, nux, nuy, self.turn_rate, tangent,
                           arc_r, self.through)
        self.max_rate_change = max(self.max_rate_change, abs(f.rate - self.rate) / self.dt)
        self.pos, self.heading = (f.x, f.y), f.heading
        self.scale, self.rate, self.phase = f.scale, f.rate, f.phase
        self.travelled += f.move
        self.slide_raw += f.slide
        self.steps += 1
        if not self.feet:
            return Step(f.x, f.y, f.heading, f.left, f.right, None, None, f.phase, lateral)
        self._feet(f.left, f.right, f.ahead)
        return Step(f.x, f.y, f.heading, f.left, f.right, self.pinned[0] if f.left else None,
                    self.pinned[1] if f.right else None, f.phase, lateral)

    def end(self) -> None:
        """After a clip has played its frames: the feet unpinned, the foot cycle where the clip leaves
        it (``Rules.phase_after``), the speed scale back to 1 (a clip plays its own motion), no aim held."""
        if self.clip is None:
            return
        assert self.action is not None
        self.pinned_ok = [False, False]
        self.phase = self.rules.phase_after(self.action, self.phase)
        self.scale = 1.0
        self.last_aim = None

    def _feet(self, left: bool, right: bool, ahead: float) -> None:
        """Pin planted feet where they strike; two-bone IK holds them there while the leg reaches,
        else they are dragged (``pin_foot``)."""
        h = math.radians(self.heading)
        fx, fy = math.cos(h), math.sin(h)
        leg = self.rules.leg
        for foot, side, down in ((0, 1.0, left), (1, -1.0, right)):
            px, py, slide = pin_foot(leg, self.pos[0], self.pos[1], fx, fy, side, down, self.pinned_ok[foot],
                                     self.pinned[foot][0], self.pinned[foot][1], ahead)
            self.pinned[foot] = (px, py)
            self.pinned_ok[foot] = down
            self.slide_ik += slide
