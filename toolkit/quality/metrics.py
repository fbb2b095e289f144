"""The judge's metrics of one scenario, measured from the executed frames and the plan's typed fields.

``measure`` reads a ``Simulation`` (frames, the actions played, the executor's foot-slide figures),
the processed path, the compiled tables and the scenario's walkable area; nothing here reads a note
or a message. Each metric is declared once in ``METRICS`` with its unit, what it means and whether it
is zero by construction (kept, and flagged as such: it is no evidence of quality). docs/quality.md
defines each one; tests/test_quality.py checks each against a hand-computed case.

Frames are matched to the actions played in order: consecutive actions of the same clip and kind
share one run of frames; identical clips (a fail-safe's steps) split it evenly, transfers keep it whole.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..compile.tables import Tables
from ..kinds import ActionKind, ClipKind, Foot, StateKind
from ..planning.costs import turn_rate_limit
from ..planning.model import Action, wrap
from .corrections import Facts, facts, fields_filled

Point = tuple[float, float]
STOP_FLAGS = frozenset({"stop", "failsafe"})


@dataclass(frozen=True)
class Metric:
    name: str
    unit: str
    summary: str
    by_construction: bool = False
    """Zero (or nearly) by construction: the executor warps clips onto their ends / IK pins feet."""
    timing: bool = False
    """Measured time: kept apart from the deterministic metrics (noise, never compared exactly)."""
    count: bool = False


METRICS: tuple[Metric, ...] = (
    Metric("final_position_error_m", "m", "distance from the last frame's root to the goal", by_construction=True),
    Metric("final_heading_error_deg", "deg", "last frame's heading against the planned final heading",
           by_construction=True),
    Metric("root_warp_m", "m", "the most any clip's root ended away from where its own motion takes it"),
    Metric("root_warp_deg", "deg", "the most any clip's root was turned beyond its own turn"),
    Metric("turn_warp_deg", "deg", "largest |executed heading change - authored turn| of a posttransfer into a gait; "
           "absent from a run that plays none"),
    Metric("turn_steer_deg", "deg", "largest heading a turning clip into a gait leaves the transfer after it to steer "
           "onto the next line (its corner's turn beyond the clip's played one); absent from a run that plays none"),
    Metric("start_correction_deg", "deg", "largest |executed heading change - authored direction| of a start"),
    Metric("step_stretch", "ratio", "largest |executed length / authored length - 1| of a step (direct transition)"),
    Metric("failsafe_step_scale", "ratio", "largest |executed length / authored length - 1| of a fail-safe step"),
    Metric("stop_warp", "ratio", "largest |executed length / authored space - 1| of a stop (the set's stop_warp)"),
    Metric("speed_scale_min", "ratio", "lowest speed scale in a transfer frame"),
    Metric("speed_scale_max", "ratio", "highest speed scale in a transfer frame"),
    Metric("playback_rate_min", "ratio", "lowest playback rate in a transfer frame"),
    Metric("playback_rate_max", "ratio", "highest playback rate in a transfer frame"),
    Metric("speed_scale_limit_share", "share", "most of the declared speed-scale limit used (1: at the limit)"),
    Metric("playback_rate_limit_share", "share", "most of the declared playback-rate limit used (1: at the limit)"),
    Metric("stops_where_path_goes_on", "count", "corners (not flagged stop) where the character is idle", count=True),
    Metric("corners", "count", "interior points of the processed path", count=True),
    Metric("unrequested_stance_changes", "count", "stance changes toward a stance the path's flags do not ask for",
           count=True),
    Metric("ends_in_other_stance", "count", "1 when the final stance is not the one the goal's flags ask for",
           count=True),
    Metric("turns_in_place_before_start", "count", "turn-in-place clips played right before a start", count=True),
    Metric("failsafe_clips", "count", "fail-safe clips played", count=True),
    Metric("failsafe_segments", "count", "runs of fail-safe clips (each serves one segment)", count=True),
    Metric("segments", "count", "segments of the processed path", count=True),
    Metric("duration_regret_s", "s", "straight corpus: this distance's duration minus the quickest of the next "
           "1 m of distances (0 if none is quicker)"),
    Metric("max_heading_rate_deg_per_s", "deg/s", "largest heading change between two frames, per second"),
    Metric("heading_rate_over_limit_frames", "count", "frames that turn faster than what plays allows (the gait's "
           "turn-rate limit; a clip's own rotation)", count=True),
    Metric("heading_rate_limit_share", "share", "most of that limit a frame used (1: at the limit)"),
    Metric("wrong_foot_entries", "count", "posttransfers whose entry foot is not planted in the frame before them "
           "(nor strikes within a frame)", count=True),
    Metric("foot_slide_cm_per_m", "cm/m", "planted-foot slide before IK per metre travelled (the executor's)"),
    Metric("foot_slide_after_ik_cm_per_m", "cm/m", "slide left after two-bone IK (the executor's)",
           by_construction=True),
    Metric("clearance_violation_frames", "count", "frames whose disc of the character's radius leaves the "
           "walkable area", count=True),
    Metric("max_penetration_m", "m", "deepest the disc reaches outside the walkable area"),
    Metric("max_lateral_deviation_m", "m", "largest distance of a frame from the (re-planned) path (the executor's)"),
    Metric("replans", "count", "re-plans while playing", count=True),
    Metric("duration_s", "s", "executed duration"),
    Metric("distance_m", "m", "ground travelled"),
    Metric("planning_us_per_segment", "us", "planning time per path segment", timing=True),
)
METRIC_NAMES = tuple(m.name for m in METRICS)
BY_NAME = {m.name: m for m in METRICS}
TIMING_METRICS = frozenset(m.name for m in METRICS if m.timing)
REGRET_WINDOW_M = 1.0
FOOT_TOLERANCE_FRAMES = 1.0
"""An entry foot that strikes within this many frames after its clip starts is on time (frame quantisation)."""


class Area(Protocol):
    def penetration(self, xy: np.ndarray, radius: float) -> np.ndarray: ...


@dataclass(frozen=True)
class Played:
    """One played action with its frames (``lo``..``hi`` exclusive) and its facts."""

    action: Action
    facts: Facts
    lo: int
    hi: int


def match_frames(frames: Sequence[object], actions: Sequence[Action]) -> list[tuple[int, int]]:
    """Frame ranges of the played actions, in order (see the module docstring)."""
    runs: list[tuple[tuple[str, str], int, int]] = []
    for k, f in enumerate(frames):
        key = (f.clip, f.kind)  # type: ignore[attr-defined]
        if runs and runs[-1][0] == key:
            runs[-1] = (key, runs[-1][1], k + 1)
        else:
            runs.append((key, k, k + 1))
    out: list[tuple[int, int]] = [(0, 0)] * len(actions)
    r, i, at = 0, 0, 0
    while i < len(actions):
        key = (actions[i].clip, str(actions[i].kind))
        j = i
        while j + 1 < len(actions) and (actions[j + 1].clip, str(actions[j + 1].kind)) == key:
            j += 1
        if r < len(runs) and runs[r][0] == key:
            _, lo, hi = runs[r]
            r += 1
            block = list(range(i, j + 1))
            if key[1] == ActionKind.TRANSFER:
                out[i] = (lo, hi)
                for b in block[1:]:
                    out[b] = (hi, hi)
            else:
                n = len(block)
                weights = [actions[b].duration / max(actions[b].playback_rate, 1e-9) for b in block]
                total = sum(weights) or 1.0
                edges = [lo + round((hi - lo) * sum(weights[:m]) / total) for m in range(n + 1)]
                if (hi - lo) % n == 0 and len(set(weights)) == 1:
                    edges = [lo + (hi - lo) // n * m for m in range(n + 1)]
                for m, b in enumerate(block):
                    out[b] = (edges[m], edges[m + 1])
            at = hi
        else:  # no frames (a transfer with nothing left to cover)
            for b in range(i, j + 1):
                out[b] = (at, at)
        i = j + 1
    return out


def _stance_of(tables: Tables, state: int) -> int:
    st = tables.states
    return int(st["stance"][state]) if int(st["kind"][state]) == StateKind.TRANSFER else int(state)


def _crouched(tables: Tables, stance: int) -> bool:
    return "crouch" in tables.state_names[stance]


def _nearest_segment(points: Sequence[Point], p: Point) -> int:
    best, pick = math.inf, 0
    for k in range(len(points) - 1):
        a, b = points[k], points[k + 1]
        dx, dy = b[0] - a[0], b[1] - a[1]
        l2 = dx * dx + dy * dy
        t = 0.0 if l2 < 1e-12 else min(1.0, max(0.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2))
        d = math.hypot(p[0] - a[0] - dx * t, p[1] - a[1] - dy * t)
        if d < best - 1e-12:
            best, pick = d, k
    return pick


def _requested_crouch(tables: Tables, flags: Sequence[frozenset[str]], segment: int) -> bool:
    """Whether the flags of a segment ask for a crouched stance (and the set has one)."""
    has_crouch = any(_crouched(tables, s) for s in range(len(tables.state_names))
                     if int(tables.states["kind"][s]) == StateKind.STANCE)
    return has_crouch and "crouch" in flags[segment]


def measure(tables: Tables, sim: object, points: Sequence[Point], flags: Sequence[frozenset[str]],
            start: Point, start_facing: float, area: Area, radius: float, dt: float,
            planned: Sequence[Action] | None = None) -> dict[str, float]:
    """Every deterministic metric of one played scenario (``duration_regret_s`` and the timing are
    added by the run)."""
    frames = list(sim.frames)  # type: ignore[attr-defined]
    actions = list(sim.actions)  # type: ignore[attr-defined]
    filled = fields_filled(planned if planned is not None else actions)
    ranges = match_frames(frames, actions)
    played = [Played(a, facts(a, tables, filled), lo, hi) for a, (lo, hi) in zip(actions, ranges, strict=True)]
    xs = np.array([f.x for f in frames])
    ys = np.array([f.y for f in frames])
    hs = np.array([f.heading for f in frames])
    goal = points[-1]
    c, st = tables.clips, tables.states

    def pose_before(k: int) -> tuple[float, float, float]:
        return (float(xs[k - 1]), float(ys[k - 1]), float(hs[k - 1])) if k > 0 else (start[0], start[1], start_facing)

    m: dict[str, float] = {}
    if frames:
        m["final_position_error_m"] = math.dist((xs[-1], ys[-1]), goal)
        m["final_heading_error_deg"] = abs(wrap(float(hs[-1]) - actions[-1].heading_out))
    else:
        m["final_position_error_m"] = math.dist(start, goal)
        m["final_heading_error_deg"] = 0.0

    warp_m = warp_deg = turn_warp = turn_steer = start_corr = stretch = fs_scale = stop_warp = 0.0
    turned = False
    for p in played:
        a, f = p.action, p.facts
        if a.kind == ActionKind.TRANSFER or p.hi <= p.lo:
            continue
        x0, y0, h0 = pose_before(p.lo)
        x1, y1, h1 = float(xs[p.hi - 1]), float(ys[p.hi - 1]), float(hs[p.hi - 1])
        r = math.radians(h0)
        fwd, left, turn = f.own
        own_end = (x0 + fwd * math.cos(r) - left * math.sin(r), y0 + fwd * math.sin(r) + left * math.cos(r))
        warp_m = max(warp_m, math.dist((x1, y1), own_end))
        warp_deg = max(warp_deg, abs(wrap(h1 - (h0 + turn))))
        executed_turn = wrap(h1 - h0)
        if f.turning:
            turned = True
            turn_warp = max(turn_warp, abs(wrap(executed_turn - f.authored_turn)))
            turn_steer = max(turn_steer, abs(wrap(a.heading_out - h1)))
        if f.clip >= 0 and int(c["kind"][f.clip]) == ClipKind.PRETRANSFER:
            start_corr = max(start_corr, abs(wrap(executed_turn - f.authored_direction)))
        authored = math.hypot(fwd, left)
        if f.clip >= 0 and int(c["kind"][f.clip]) == ClipKind.DIRECT and authored > 1e-6:
            ratio = abs(math.dist((x0, y0), (x1, y1)) / authored - 1.0)
            if a.kind == ActionKind.FAILSAFE:
                fs_scale = max(fs_scale, ratio)
            else:
                stretch = max(stretch, ratio)
        elif f.stops and a.kind == ActionKind.POSTTRANSFER and fwd > 1e-6:  # a stop: its space, played
            stop_warp = max(stop_warp, abs(math.dist((x0, y0), (x1, y1)) / fwd - 1.0))
    m.update(root_warp_m=warp_m, root_warp_deg=warp_deg, start_correction_deg=start_corr,
             step_stretch=stretch, failsafe_step_scale=fs_scale, stop_warp=stop_warp)
    if turned:  # a run with no turning clip into a gait has no turn warp (not 0: it would dilute the p95)
        m["turn_warp_deg"] = turn_warp
        m["turn_steer_deg"] = turn_steer

    # Speed scale and playback rate in transfer frames, and the share of each declared limit used.
    s_min = s_max = p_min = p_max = 1.0
    s_share = p_share = 0.0
    seen = False
    for p in played:
        if p.action.kind != ActionKind.TRANSFER or p.hi <= p.lo or p.facts.clip < 0:
            continue
        gait = int(c["from"][p.facts.clip])
        s_lo, s_hi = (float(v) for v in st["speed_scale"][gait])
        r_lo, r_hi = (float(v) for v in st["playback_rate"][gait])
        for f in frames[p.lo:p.hi]:
            s, rate = float(f.speed_scale), float(f.playback_rate)
            if not seen:
                s_min = s_max = s
                p_min = p_max = rate
                seen = True
            s_min, s_max, p_min, p_max = min(s_min, s), max(s_max, s), min(p_min, rate), max(p_max, rate)
            s_share = max(s_share, _share(s, s_lo, s_hi))
            p_share = max(p_share, _share(rate, r_lo, r_hi))
    m.update(speed_scale_min=s_min, speed_scale_max=s_max, playback_rate_min=p_min, playback_rate_max=p_max,
             speed_scale_limit_share=s_share, playback_rate_limit_share=p_share)

    # Naturalness.
    corners = len(points) - 2
    stops = 0
    if frames and corners > 0:
        owner = np.zeros(len(frames), dtype=np.int64)
        for n, p in enumerate(played):
            owner[p.lo:p.hi] = n
        after = 0
        for k in range(1, len(points) - 1):
            d = np.hypot(xs[after:] - points[k][0], ys[after:] - points[k][1])
            if not len(d):
                break
            j = after + int(np.argmin(d))
            after = j
            a_ = played[int(owner[j])]
            # Moving: in a transfer, a start under way (one that began at the corner leaves the frame
            # before it, idle, as near) or a posttransfer that does not stop.
            moving = a_.action.kind in (ActionKind.TRANSFER, ActionKind.PRETRANSFER) or (
                a_.action.kind == ActionKind.POSTTRANSFER and not a_.facts.stops)
            if not moving and not (flags[k] & STOP_FLAGS):
                stops += 1
    m["stops_where_path_goes_on"] = stops
    m["corners"] = corners

    unrequested = 0
    for p in played:
        f = p.facts
        if f.clip < 0 or int(c["kind"][f.clip]) == ClipKind.LOOP:
            continue
        src, dst = int(c["from"][f.clip]), int(c["to"][f.clip])
        if src < 0 or dst < 0 or _stance_of(tables, src) == _stance_of(tables, dst):
            continue
        seg = _nearest_segment(points, p.action.start)
        to = _stance_of(tables, dst)
        # The stance its segment asks for, or the next one's (a change may anticipate an area's edge).
        asked = [_requested_crouch(tables, flags, k) for k in (seg, seg + 1) if k < len(points) - 1]
        if not any(_crouched(tables, to) == w and (w or to == tables.default_state) for w in asked):
            unrequested += 1
    m["unrequested_stance_changes"] = unrequested

    final_state = _final_state(tables, played)
    wants_crouch = _requested_crouch(tables, flags, len(points) - 2)
    final_stance = _stance_of(tables, final_state) if final_state is not None else tables.default_state
    other = _crouched(tables, final_stance) != wants_crouch or \
        (not wants_crouch and final_stance != tables.default_state)
    m["ends_in_other_stance"] = int(other)

    in_place = 0
    for n, p in enumerate(played):
        f = p.facts
        if f.clip < 0 or int(c["kind"][f.clip]) != ClipKind.PRETRANSFER:
            continue
        k = n - 1
        while k >= 0 and _turn_in_place(tables, played[k]):
            in_place += 1
            k -= 1
    m["turns_in_place_before_start"] = in_place
    kinds = [p.action.kind for p in played]
    m["failsafe_clips"] = sum(1 for k in kinds if k == ActionKind.FAILSAFE)
    m["failsafe_segments"] = sum(1 for n, k in enumerate(kinds)
                                 if k == ActionKind.FAILSAFE and (n == 0 or kinds[n - 1] != ActionKind.FAILSAFE))
    m["segments"] = len(points) - 1
    rate = 0.0
    prev = start_facing
    for h in hs:
        rate = max(rate, abs(wrap(float(h) - prev)) / dt)
        prev = float(h)
    m["max_heading_rate_deg_per_s"] = rate
    over, share = _heading_rate_against_limits(tables, played, hs, start_facing, dt)
    m["heading_rate_over_limit_frames"] = over
    m["heading_rate_limit_share"] = share

    # Feet in the executed frames.
    m["wrong_foot_entries"] = len(wrong_entries(tables, frames, played, dt))
    sm = sim.metrics  # type: ignore[attr-defined]
    m["foot_slide_cm_per_m"] = float(sm["foot_slide_cm_per_m"])
    m["foot_slide_after_ik_cm_per_m"] = float(sm["foot_slide_after_ik_cm_per_m"])

    # Clearance.
    pen = area.penetration(np.column_stack([xs, ys]) if frames else np.zeros((0, 2)), radius)
    m["clearance_violation_frames"] = int((pen > 1e-9).sum())
    m["max_penetration_m"] = float(max(0.0, pen.max())) if len(pen) else 0.0
    m["max_lateral_deviation_m"] = float(sm["max_lateral_deviation_m"])
    m["replans"] = int(sm["replans"])
    m["duration_s"] = len(frames) * dt
    m["distance_m"] = float(np.hypot(np.diff(np.r_[start[0], xs]), np.diff(np.r_[start[1], ys])).sum()) if frames \
        else 0.0
    return {k: (round(float(v), 6) + 0.0 if not isinstance(v, int) else v) for k, v in m.items()}


def wrong_entries(tables: Tables, frames: Sequence[object], played: Sequence[Played], dt: float) -> list[int]:
    """The played posttransfers (indices into ``played``) whose entry foot is not planted in the
    frame before them, nor strikes within ``FOOT_TOLERANCE_FRAMES`` after it (``_foot_on_time``):
    after a transfer, at the executed foot phase of its gait; after a start, its exit foot; straight
    after a clip into a gait (a turning clip, nothing left to run between), at the phase it left the
    gait in. The judge's ``wrong_foot_entries`` is their count."""
    c = tables.clips
    wrong: list[int] = []
    for n, p in enumerate(played):
        a = p.action
        if a.kind != ActionKind.POSTTRANSFER or a.foot is None or p.hi <= p.lo:
            continue
        entry = Foot.LEFT if a.foot == Foot.LEFT.label else Foot.RIGHT
        before = [q for q in played[:n] if q.hi > q.lo]
        if not before:
            continue
        prev_p = before[-1]
        prev_clip = prev_p.facts.clip
        last = frames[p.lo - 1]
        if prev_p.action.kind == ActionKind.TRANSFER:
            gait = int(c["from"][prev_clip]) if prev_clip >= 0 else -1
            on_time = _foot_on_time(tables, last, gait, entry, dt)
        elif prev_clip >= 0 and int(c["kind"][prev_clip]) == ClipKind.PRETRANSFER:
            on_time = int(c["exit_foot"][prev_clip]) == int(entry)
        elif prev_clip >= 0 and last.phase is not None:  # type: ignore[attr-defined]
            on_time = _foot_on_time(tables, last, int(c["to"][prev_clip]), entry, dt)
        else:
            on_time = True
        if not on_time:
            wrong.append(n)
    return wrong


def _foot_on_time(tables: Tables, last: object, gait: int, foot: Foot, dt: float) -> bool:
    """Whether ``foot`` is planted in frame ``last`` (the last before a posttransfer), or strikes
    within ``FOOT_TOLERANCE_FRAMES`` after it: the executed foot-cycle phase of ``gait`` there
    (``Frame.phase``) is that close before the foot's contact starts, at the frame's playback rate.
    (Read from the phase, not from how long the foot has been seen in the air: a transfer after a
    clip can be shorter than the foot's swing, and a clip's frames carry no foot cycle.)"""
    phase = last.phase  # type: ignore[attr-defined]
    if phase is None or gait < 0:
        return bool(last.left if foot == Foot.LEFT else last.right)  # type: ignore[attr-defined]
    st = tables.states
    lo, hi = (float(v) for v in st["left_phase" if foot == Foot.LEFT else "right_phase"][gait])
    if lo <= phase <= hi if lo <= hi else (phase >= lo or phase <= hi):
        return True
    rate = max(float(last.playback_rate), 1e-6)  # type: ignore[attr-defined]
    ahead = (lo - float(phase)) % 1.0 * float(st["cycle_length"][gait]) / rate / dt
    return ahead <= FOOT_TOLERANCE_FRAMES + 1e-9  # (rounding of the phase's sum)


HEADING_RATE_TOLERANCE_DEG_S = 1e-6
"""A frame is over its heading-rate limit when it turns faster than the limit by more than this (rounding)."""
SMOOTH_PEAK = 1.5
"""The peak rate of the executor's smoothstep rotation (``playback.clip_heading``) over its mean."""


def turn_rate_limits(tables: Tables) -> list[float]:
    """Per state, the turn-rate limit of its loop in degrees per second (the planner's and playback's:
    ``costs.turn_rate_limit`` of the declared ``limits.turn_rate_deg_s`` or the speed; 0 for stances)."""
    st = tables.states
    declared = list(tables.derived.get("turn_rate_deg_s") or [0.0] * len(tables.state_names))
    return [turn_rate_limit(float(v), float(d)) if int(k) == StateKind.TRANSFER and v > 0 else 0.0
            for v, d, k in zip(st["speed"].tolist(), declared, st["kind"].tolist(), strict=True)]


def heading_rate_limit(tables: Tables, limits: Sequence[float], p: Played) -> float:
    """How fast the frames of one played action may turn (degrees per second): a transfer, its gait's
    turn-rate limit; any other clip, the peak rate of its own rotation (its authored turn, or a start's
    authored direction, on the executor's smoothstep over its played duration) plus the turn-rate limit
    of the gait it leaves or enters (what a gait may steer: the planner's warps and corrections, the
    heading offset blended out)."""
    c = tables.clips
    i = p.facts.clip
    if i < 0:
        return math.inf
    src, dst = int(c["from"][i]), int(c["to"][i])
    if p.action.kind == ActionKind.TRANSFER:
        return limits[src]
    kind = int(c["kind"][i])
    rotation = abs(p.facts.authored_direction) if kind == ClipKind.PRETRANSFER else abs(p.facts.authored_turn)
    played = p.action.duration / max(p.action.playback_rate, 1e-9)
    own = SMOOTH_PEAK * rotation / played if played > 1e-9 else (math.inf if rotation > 0 else 0.0)
    steer = max(limits[src] if src >= 0 else 0.0, limits[dst] if dst >= 0 else 0.0)
    return own + steer


def _heading_rate_against_limits(tables: Tables, played: Sequence[Played], hs: np.ndarray, start_facing: float,
                                 dt: float) -> tuple[int, float]:
    """Frames over the heading-rate limit of what plays in them, and the largest rate / limit."""
    limits = turn_rate_limits(tables)
    over, share = 0, 0.0
    for p in played:
        if p.hi <= p.lo:
            continue
        limit = heading_rate_limit(tables, limits, p)
        prev = np.r_[float(hs[p.lo - 1]) if p.lo > 0 else start_facing, hs[p.lo:p.hi - 1]]
        rates = np.abs((hs[p.lo:p.hi] - prev + 180.0) % 360.0 - 180.0) / dt
        over += int((rates > limit + HEADING_RATE_TOLERANCE_DEG_S).sum())
        top = float(rates.max())
        share = max(share, top / limit if limit > 0 else (math.inf if top > HEADING_RATE_TOLERANCE_DEG_S else 0.0))
    return over, share


def _share(value: float, lo: float, hi: float) -> float:
    if value > 1.0:
        return (value - 1.0) / (hi - 1.0) if hi > 1.0 + 1e-12 else (math.inf if value > 1.0 + 1e-9 else 0.0)
    if value < 1.0:
        return (1.0 - value) / (1.0 - lo) if lo < 1.0 - 1e-12 else (math.inf if value < 1.0 - 1e-9 else 0.0)
    return 0.0


def _turn_in_place(tables: Tables, p: Played) -> bool:
    f = p.facts
    if f.clip < 0 or p.action.kind not in (ActionKind.EXTRA, ActionKind.DIRECT, ActionKind.FAILSAFE):
        return False
    c = tables.clips
    return int(c["kind"][f.clip]) == ClipKind.DIRECT and abs(f.authored_turn) > 1e-6 and \
        math.hypot(*(float(v) for v in c["displacement"][f.clip])) < 1e-6


def _final_state(tables: Tables, played: Sequence[Played]) -> int | None:
    for p in reversed(played):
        if p.facts.clip >= 0 and int(tables.clips["kind"][p.facts.clip]) != ClipKind.IDLE:
            return int(tables.clips["to"][p.facts.clip])
    return None


def regrets(durations: dict[float, float], window: float = REGRET_WINDOW_M) -> dict[float, float]:
    """Duration regret per distance: how much longer it takes than the quickest distance in
    (d, d + window] (0 when none of them is quicker)."""
    ds = sorted(durations)
    out: dict[float, float] = {}
    for d in ds:
        longer = [durations[e] for e in ds if d < e <= d + window + 1e-9]
        out[d] = round(max(0.0, durations[d] - min(longer)), 6) + 0.0 if longer else 0.0
    return out


__all__ = ["BY_NAME", "METRICS", "METRIC_NAMES", "Metric", "TIMING_METRICS", "match_frames", "measure", "regrets",
           "wrong_entries"]
