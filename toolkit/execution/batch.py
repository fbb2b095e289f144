"""The executor for many characters at once: the same playback, vectorised over characters.

Every frame, one numpy pass advances all characters by the rules of ``playback`` (the ones the
single executor plays by): those in a clip along its warped root motion, those in a transfer along
their line with gradual, foot-timed speed-scale changes and IK-pinned feet. Only the characters
whose action ends that frame go through Python, to load their next action. It plays unobstructed
plans (no obstacles, no re-planning: for those use ``Executor``) and gives the frames ``Executor``
gives (positions, headings, feet; tests/test_execution.py compares them frame by frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..compile.tables import Tables
from ..kinds import ActionKind
from ..planning.model import Plan
from . import playback as pb
from .executor import check_dt
from .playback import Leg, Profile


@dataclass
class BatchTrace:
    """Every frame of every character (``BatchExecutor.run(record=True)``): rows of character k are
    ``rows[k]``, in frame order."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    left: np.ndarray
    right: np.ndarray
    left_foot: np.ndarray
    """(frames, 2) the pinned left foot while a transfer pins it; nan otherwise."""
    right_foot: np.ndarray
    character: np.ndarray
    transfer: np.ndarray
    rows: list[np.ndarray] = field(default_factory=list)


@dataclass
class BatchResult:
    positions: np.ndarray
    """(characters, 2) where each character ended."""
    headings: np.ndarray
    frames: np.ndarray
    """Frames each character played."""
    metrics: list[dict[str, float]]
    trace: BatchTrace | None = None


class BatchExecutor:
    def __init__(self, tables: Tables, dt: float = 1.0 / 60.0, warp_cap: float = 0.5, leg: Leg = Leg()) -> None:
        check_dt(dt)  # the single executor's frame-time range: 1e-300 would play for ever
        self.rules = pb.Rules(tables, dt=dt, warp_cap=warp_cap, leg=leg)
        self.t = tables
        self.dt = dt
        self.warp_cap = warp_cap
        self.leg = leg

    def run(self, plans: list[Plan], goals: list[tuple[float, float]], max_frames: int = 1_000_000,  # noqa: PLR0915
            record: bool = False) -> BatchResult:
        """Play every plan to its end (or ``max_frames``); ``goals`` are what the errors are measured
        to; ``record`` keeps every frame (``BatchResult.trace``)."""
        n = len(plans)
        st = self.t.states
        rules = self.rules
        dt = self.dt
        actions = [p.actions for p in plans]
        idx = np.zeros(n, dtype=np.int64)
        x = np.array([a[0].start[0] for a in actions], dtype=np.float64)
        y = np.array([a[0].start[1] for a in actions], dtype=np.float64)
        heading = np.array([a[0].heading_in for a in actions], dtype=np.float64)
        scale = np.ones(n)
        rate = np.ones(n)
        phase = np.zeros(n)
        done = np.zeros(n, dtype=bool)
        frames = np.zeros(n, dtype=np.int64)
        travelled = np.zeros(n)
        slide_raw = np.zeros(n)
        slide_ik = np.zeros(n)
        max_rate_change = np.zeros(n)
        min_scale = np.full(n, np.inf)
        max_scale = np.full(n, -np.inf)
        pinned = np.zeros((n, 2, 2))
        pinned_ok = np.zeros((n, 2), dtype=bool)
        # The current action of every character, as columns.
        is_transfer = np.zeros(n, dtype=bool)
        s0x, s0y, s1x, s1y = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        cx, cy = np.zeros(n), np.zeros(n)
        curved = np.zeros(n, dtype=bool)
        h_in, h_out, h_offset, correction = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        n_frames = np.ones(n, dtype=np.int64)
        k = np.zeros(n, dtype=np.int64)
        ox, oy, rx, ry = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        prof = np.zeros(n, dtype=np.int64)
        ratio = np.zeros(n)
        rate_target = np.ones(n)
        curve = np.zeros((n, rules.samples))
        # transfers
        ux, uy = np.zeros(n), np.zeros(n)
        nux, nuy, turn_rate = np.zeros(n), np.zeros(n), np.full(n, 1e9)
        tangent, arc_r = np.zeros(n), np.zeros(n)
        length = np.zeros(n)
        speed = np.zeros(n)
        cycle = np.ones(n)
        s_lo, s_hi, p_lo, p_hi = np.ones(n), np.ones(n), np.ones(n), np.ones(n)
        limit = np.full(n, 0.5)
        planned_scale, planned_rate = np.ones(n), np.ones(n)
        held_scale, held_rate = np.ones(n), np.ones(n)  # ``Executor.last_aim``
        has_held = np.zeros(n, dtype=bool)
        target_phase = np.full(n, np.nan)
        target_foot = np.zeros(n, dtype=np.int64)
        beyond, prev_tangent, prev_radius, turn = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        through = np.zeros(n, dtype=bool)
        gait_of = np.zeros(n, dtype=np.int64)
        fit_rows = np.array([row[:6] for row in rules.gait_row], dtype=np.float64).reshape(-1, 6)
        fit_ramp = np.array([row[7] for row in rules.gait_row], dtype=np.float64)
        left_lo, left_hi, right_lo, right_hi = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        contact_fraction = np.zeros(n)
        finished_clip = np.zeros(n, dtype=bool)
        log: list[tuple[np.ndarray, ...]] = []

        def load(c: int) -> None:
            """Start character c's action idx[c] (from where it is)."""
            a = actions[c][idx[c]]
            s0x[c], s0y[c] = a.start
            if a.kind == ActionKind.TRANSFER:
                gait = rules.gait_of_loop[a.clip]
                is_transfer[c] = True
                nxt = actions[c][idx[c] + 1] if idx[c] + 1 < len(actions[c]) else None
                ux[c], uy[c], length[c], nux[c], nuy[c], tangent[c], arc_r[c] = rules.transfer_line(a, nxt)
                through[c] = nxt is not None and nxt.kind == ActionKind.TRANSFER
                turn_rate[c] = rules.turn_rate[gait]
                speed[c] = float(st["speed"][gait])
                cycle[c] = float(st["cycle_length"][gait]) or 1.0
                s_lo[c], s_hi[c] = st["speed_scale"][gait]
                p_lo[c], p_hi[c] = st["playback_rate"][gait]
                limit[c] = float(st["rate_change_per_s"][gait]) or 0.5
                planned_scale[c] = a.speed_scale
                planned_rate[c] = a.playback_rate
                if not has_held[c]:
                    held_scale[c], held_rate[c] = a.speed_scale, a.playback_rate
                left_lo[c], left_hi[c] = st["left_phase"][gait]
                right_lo[c], right_hi[c] = st["right_phase"][gait]
                aim_at = rules.aim_target(actions[c], int(idx[c]))
                foot, beyond[c] = aim_at.foot, aim_at.beyond
                prev_tangent[c], prev_radius[c] = aim_at.prev_tangent, aim_at.prev_radius
                turn[c] = rules.corner(a, nxt)[2]
                target_phase[c] = np.nan
                if foot >= 0:
                    target_phase[c] = left_lo[c] if foot == 0 else right_lo[c]
                    target_foot[c] = foot
                gait_of[c] = gait
                contact_fraction[c] = (float(left_hi[c]) - float(left_lo[c])) % 1.0
                rate[c] = min(max(rate[c], p_lo[c]), p_hi[c])
                return
            is_transfer[c] = False
            has_held[c] = False
            cs = rules.start_clip(a, (float(x[c]), float(y[c])), float(heading[c]))
            ox[c], oy[c] = cs.offset
            rx[c], ry[c] = cs.residual
            raw, after_ik = rules.warp_slide(cs.miss)
            slide_raw[c] += raw
            slide_ik[c] += after_ik
            h_offset[c] = cs.heading_offset
            correction[c] = cs.correction
            rate_target[c] = a.playback_rate
            n_frames[c] = cs.frames
            k[c] = 0
            s1x[c], s1y[c] = a.end
            h_in[c], h_out[c] = a.heading_in, a.heading_out if cs.heading_out is None else cs.heading_out
            curved[c] = cs.control is not None
            cx[c], cy[c] = cs.control if cs.control is not None else (0.0, 0.0)
            prof[c] = cs.profile
            ratio[c] = cs.ratio
            if cs.curve is not None:
                curve[c] = cs.curve

        for c in range(n):
            load(c)
        for _frame in range(max_frames):
            # Resolve actions that end this frame (a finished clip, a transfer at its trigger point).
            while True:
                along = (x - s0x) * ux + (y - s0y) * uy
                remaining = length - along
                ending = ~done & ((is_transfer & (remaining <= 1e-9)) | (~is_transfer & finished_clip))
                if not ending.any():
                    break
                for c_ in np.flatnonzero(ending):
                    c = int(c_)
                    if not is_transfer[c]:
                        pinned_ok[c] = False
                        phase[c] = rules.phase_after(actions[c][idx[c]], float(phase[c]))
                        scale[c] = 1.0  # a clip plays its own motion: the next transfer ramps from 1
                    finished_clip[c] = False
                    idx[c] += 1
                    if idx[c] >= len(actions[c]):
                        done[c] = True
                        is_transfer[c] = False
                    else:
                        load(c)
            active = ~done
            if not active.any():
                break
            C = np.flatnonzero(active & ~is_transfer)
            T = np.flatnonzero(active & is_transfer)
            if len(C):
                k[C] += 1
                u = k[C] / n_frames[C]
                nx, ny, nh = pb.clip_frame(s0x[C], s0y[C], s1x[C], s1y[C], cx[C], cy[C], curved[C], prof[C], ratio[C],
                                           curve[C] if (prof[C] == Profile.CURVE).any() else None, ox[C], oy[C],
                                           rx[C], ry[C], h_in[C], h_out[C], h_offset[C], u, correction[C])
                travelled[C] += np.hypot(nx - x[C], ny - y[C])
                x[C], y[C], heading[C] = nx, ny, nh
                new_rate = pb.ramp(rate[C], rate_target[C], pb.RATE_EASE_PER_S, dt)
                max_rate_change[C] = np.maximum(max_rate_change[C], np.abs(new_rate - rate[C]) / dt)
                rate[C] = new_rate
                frames[C] += 1
                finished_clip[C] = k[C] >= n_frames[C]
            if len(T):
                rem = remaining[T]
                wanted, wanted_rate = planned_scale[T].copy(), planned_rate[T].copy()
                route = pb.route_left(x[T], y[T], s0x[T], s0y[T], ux[T], uy[T], length[T], nux[T], nuy[T], tangent[T],
                                      arc_r[T], turn[T], prev_tangent[T], prev_radius[T]) + beyond[T]
                aim = ~np.isnan(target_phase[T]) & (route > pb.AIM_FEET_FROM_M)
                if aim.any():  # re-aimed by the planner's own fit over the route (``playback.aim``)
                    r = T[aim]
                    g = gait_of[r]
                    wanted[aim], wanted_rate[aim] = pb.aim_arrays(fit_rows[g], fit_ramp[g], target_phase[r],
                                                                  route[aim],
                                                                  phase[r], target_foot[r], scale[r], rate[r],
                                                                  held_scale[r], held_rate[r])
                    held_scale[r], held_rate[r], has_held[r] = wanted[aim], wanted_rate[aim], True
                f = pb.transfer_frame(x[T], y[T], along[T], rem, scale[T], rate[T], phase[T], wanted, speed[T],
                                      cycle[T], s_lo[T], s_hi[T], p_lo[T], p_hi[T], limit[T], wanted_rate,
                                      s0x[T], s0y[T], ux[T], uy[T], left_lo[T], left_hi[T], right_lo[T],
                                      right_hi[T], contact_fraction[T], dt, heading[T], length[T], nux[T], nuy[T],
                                      turn_rate[T], tangent[T], arc_r[T], through[T])
                max_rate_change[T] = np.maximum(max_rate_change[T], np.abs(f.rate - rate[T]) / dt)
                x[T], y[T], heading[T] = f.x, f.y, f.heading
                scale[T], rate[T], phase[T] = f.scale, f.rate, f.phase
                travelled[T] += f.move
                slide_raw[T] += f.slide
                h = np.radians(heading[T])
                fx, fy = np.cos(h), np.sin(h)
                for foot, side, down in ((0, 1.0, f.left), (1, -1.0, f.right)):
                    px, py, slide = pb.pin_foot(self.leg, x[T], y[T], fx, fy, side, down, pinned_ok[T, foot],
                                                pinned[T, foot, 0], pinned[T, foot, 1], f.ahead)
                    pinned[T, foot, 0], pinned[T, foot, 1] = px, py
                    pinned_ok[T, foot] = down
                    slide_ik[T] += slide
                min_scale[T] = np.minimum(min_scale[T], f.scale)
                max_scale[T] = np.maximum(max_scale[T], f.scale)
                frames[T] += 1
            if record:
                rows = np.flatnonzero(active)
                planted_now = np.ones((len(rows), 2), dtype=bool)
                feet = np.full((len(rows), 2, 2), np.nan)
                moving = is_transfer[rows]
                planted_now[moving] = pinned_ok[rows[moving]]
                held = moving[:, None] & pinned_ok[rows]
                feet[held] = pinned[rows][held]
                log.append((rows, x[rows].copy(), y[rows].copy(), heading[rows].copy(), planted_now, feet, moving))
        metrics = []
        for c in range(n):
            final_heading = actions[c][-1].heading_out
            metres = max(float(travelled[c]), 1e-9)
            metrics.append({
                "final_position_error_m": round(math.dist((float(x[c]), float(y[c])), goals[c]), 6),
                "final_heading_error_deg": round(abs(float(pb.wrap(np.array(heading[c] - final_heading)))), 4),
                "foot_slide_cm_per_m": round(100 * float(slide_raw[c]) / metres, 4),
                "foot_slide_after_ik_cm_per_m": round(100 * float(slide_ik[c]) / metres, 4),
                "min_speed_scale": round(float(min_scale[c]) if np.isfinite(min_scale[c]) else 1.0, 4),
                "max_speed_scale": round(float(max_scale[c]) if np.isfinite(max_scale[c]) else 1.0, 4),
                "max_playback_rate_change_per_s": round(float(max_rate_change[c]), 4),
                "duration_s": round(float(frames[c]) * dt, 4),
                "distance_m": round(float(travelled[c]), 4),
            })
        trace = _trace(log, n) if record else None
        return BatchResult(np.column_stack([x, y]), heading.copy(), frames, metrics, trace)


def _trace(log: list[tuple[np.ndarray, ...]], n: int) -> BatchTrace:
    if not log:
        empty = np.zeros(0)
        return BatchTrace(empty, empty, empty, empty.astype(bool), empty.astype(bool), np.zeros((0, 2)),
                          np.zeros((0, 2)), empty.astype(np.int64), empty.astype(bool), [empty.astype(np.int64)] * n)
    character = np.concatenate([e[0] for e in log])
    planted = np.concatenate([e[4] for e in log])
    feet = np.concatenate([e[5] for e in log])
    order = np.argsort(character, kind="stable")
    starts = np.searchsorted(character[order], np.arange(n + 1))
    return BatchTrace(np.concatenate([e[1] for e in log]), np.concatenate([e[2] for e in log]),
                      np.concatenate([e[3] for e in log]), planted[:, 0], planted[:, 1], feet[:, 0], feet[:, 1],
                      character, np.concatenate([e[6] for e in log]),
                      [order[starts[c]:starts[c + 1]] for c in range(n)])
