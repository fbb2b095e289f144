"""The executor for many characters at once: the same playback, vectorised over characters.

Every frame, one numpy pass advances all characters: those in a clip along its warped root motion,
those in a transfer along their line with gradual, foot-timed speed-scale changes and IK-pinned
feet. Only the characters whose action ends that frame go through Python, to load their next
action. It plays unobstructed plans (no obstacles, no re-planning: for those use ``Executor``)
and gives the same frames as ``Executor`` (tests/test_execution.py compares them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..compile.tables import Tables
from ..planning.model import Plan
from .executor import HIP_HALF_WIDTH, HIP_HEIGHT, LEG, REACH, Executor

_SMOOTH, _LINEAR, _ACCEL, _DECEL, _CURVE = 0, 1, 2, 3, 4


def _wrap(a: np.ndarray) -> np.ndarray:
    w = (a + 180.0) % 360.0 - 180.0
    return np.where(w == -180.0, 180.0, w)


def _smooth(u: np.ndarray) -> np.ndarray:
    return u * u * (3.0 - 2.0 * u)


@dataclass
class BatchResult:
    positions: np.ndarray
    """(characters, 2) where each character ended."""
    headings: np.ndarray
    frames: np.ndarray
    """Frames each character played."""
    metrics: list[dict[str, float]]


class BatchExecutor:
    def __init__(self, tables: Tables, dt: float = 1.0 / 60.0, warp_cap: float = 0.5) -> None:
        self.single = Executor(tables, dt=dt, warp_cap=warp_cap)  # the per-clip rules, shared
        self.t = tables
        self.dt = dt
        self.warp_cap = warp_cap

    def run(self, plans: list[Plan], goals: list[tuple[float, float]], max_frames: int = 1_000_000) -> BatchResult:
        """Play every plan to its end (or ``max_frames``); ``goals`` are what the errors are measured to."""
        n = len(plans)
        st = self.t.states
        dt = self.dt
        actions = [p.actions for p in plans]
        idx = np.zeros(n, dtype=np.int64)
        pos = np.array([a[0].start for a in actions], dtype=np.float64)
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
        pinned = np.zeros((n, 2, 3))
        pinned_ok = np.zeros((n, 2), dtype=bool)
        # The current action of every character, as columns.
        is_transfer = np.zeros(n, dtype=bool)
        a_start = np.zeros((n, 2))
        a_end = np.zeros((n, 2))
        ctrl = np.zeros((n, 2))
        has_ctrl = np.zeros(n, dtype=bool)
        h_in = np.zeros(n)
        h_out = np.zeros(n)
        n_frames = np.ones(n, dtype=np.int64)
        k = np.zeros(n, dtype=np.int64)
        offset = np.zeros((n, 2))
        residual = np.zeros((n, 2))
        h_offset = np.zeros(n)
        prof = np.zeros(n, dtype=np.int64)
        ratio = np.zeros(n)
        rate_target = np.ones(n)
        # transfers
        direction = np.zeros((n, 2))
        length = np.zeros(n)
        speed = np.zeros(n)
        cycle = np.ones(n)
        s_lo = np.ones(n)
        s_hi = np.ones(n)
        p_lo = np.ones(n)
        p_hi = np.ones(n)
        limit = np.full(n, 0.5)
        planned_scale = np.ones(n)
        planned_rate = np.ones(n)
        target_phase = np.full(n, np.nan)
        left_iv = np.zeros((n, 2))
        right_iv = np.zeros((n, 2))
        contact_fraction = np.zeros(n)
        finished_clip = np.zeros(n, dtype=bool)
        samples = self.t.clips["progress"].shape[1]
        curve = np.zeros((n, samples))

        def load(c: int) -> None:
            """Start character c's action idx[c] (from where it is)."""
            a = actions[c][idx[c]]
            if a.kind == "transfer":
                gait = self.single.gait_of_loop[a.clip]
                is_transfer[c] = True
                a_start[c] = a.start
                d = math.dist(a.start, a.end)
                h = math.atan2(a.end[1] - a.start[1], a.end[0] - a.start[0]) if d > 1e-9 else math.radians(a.heading_in)
                direction[c] = (math.cos(h), math.sin(h))
                length[c] = d
                speed[c] = float(st["speed"][gait])
                cycle[c] = float(st["cycle_length"][gait]) or 1.0
                s_lo[c], s_hi[c] = st["speed_scale"][gait]
                p_lo[c], p_hi[c] = st["playback_rate"][gait]
                limit[c] = float(st["rate_change_per_s"][gait]) or 0.5
                planned_scale[c] = a.speed_scale
                planned_rate[c] = a.playback_rate
                nxt = actions[c][idx[c] + 1] if idx[c] + 1 < len(actions[c]) else None
                target_phase[c] = np.nan
                if nxt is not None and nxt.foot is not None and nxt.kind == "posttransfer":
                    foot_phases = st["left_phase"] if nxt.foot == "left" else st["right_phase"]
                    target_phase[c] = float(foot_phases[gait][0])
                left_iv[c] = st["left_phase"][gait]
                right_iv[c] = st["right_phase"][gait]
                lo_, hi_ = (float(x) for x in st["left_phase"][gait])
                contact_fraction[c] = (hi_ - lo_) % 1.0
                rate[c] = min(max(rate[c], p_lo[c]), p_hi[c])
                return
            is_transfer[c] = False
            off = pos[c] - np.array(a.start)
            miss = float(np.hypot(*off))
            residual[c] = 0.0
            if miss > self.warp_cap:
                keep = 1.0 - self.warp_cap / miss
                residual[c] = off * keep
                miss = self.warp_cap
            offset[c] = off
            slide_raw[c] += miss
            slide_ik[c] += max(0.0, miss - REACH)
            h_offset[c] = float(_wrap(np.array(heading[c] - a.heading_in)))
            rate_target[c] = a.playback_rate
            duration = a.duration / max(a.playback_rate, 1e-6)
            n_frames[c] = max(1, int(round(duration / dt)))
            k[c] = 0
            a_start[c], a_end[c] = a.start, a.end
            h_in[c], h_out[c] = a.heading_in, a.heading_out
            control = self.single._control(a)
            has_ctrl[c] = control is not None
            ctrl[c] = control if control is not None else (0.0, 0.0)
            dist = math.dist(a.start, a.end)
            prof[c] = _SMOOTH
            clip = self.single.clip_index.get(a.clip)
            if clip is not None and self.t.clips["has_curve"][clip]:
                prof[c] = _CURVE
                curve[c] = self.t.clips["progress"][clip]
            elif a.kind in ("pretransfer", "posttransfer"):
                v = self.single._speed_near(a)
                if dist >= 1e-9 and v > 0:
                    ends_still = a.kind == "posttransfer" and "turn" not in a.note and \
                        a.note not in ("takeoff", "landing")
                    if a.kind == "posttransfer" and not ends_still:
                        prof[c] = _LINEAR
                    else:
                        ratio[c] = min(max(v * duration / dist, 0.0), 3.0)
                        prof[c] = _ACCEL if a.kind == "pretransfer" else _DECEL

        def finish_clip(c: int) -> None:
            a = actions[c][idx[c]]
            pinned_ok[c] = False
            if a.kind in ("posttransfer", "direct", "stance", "extra", "failsafe"):
                phase[c] = 0.0
            if a.kind == "pretransfer":
                gait = self.single._gait_to(a)
                phase[c] = float(st["left_phase"][gait][0] if a.foot == "left" else st["right_phase"][gait][0])

        for c in range(n):
            load(c)
        for _frame in range(max_frames):
            # Resolve actions that end this frame (a finished clip, a transfer at its trigger point).
            while True:
                along = np.einsum("ij,ij->i", pos - a_start, direction)
                remaining = length - along
                ending = ~done & ((is_transfer & (remaining <= 1e-9)) | (~is_transfer & finished_clip))
                if not ending.any():
                    break
                for c_ in np.flatnonzero(ending):
                    c = int(c_)
                    if not is_transfer[c]:
                        finish_clip(c)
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
            C = active & ~is_transfer
            T = active & is_transfer
            if C.any():
                k[C] += 1
                u = k[C] / n_frames[C]
                w = ratio[C]
                acc_u = (3 - w) * u * u + (w - 2) * u ** 3
                v1 = 1 - u
                acc_d = 1 - ((3 - w) * v1 * v1 + (w - 2) * v1 ** 3)
                code = prof[C]
                f = np.where(code == _SMOOTH, _smooth(u), np.where(code == _LINEAR, u, np.where(code == _ACCEL, acc_u,
                                                                                               acc_d)))
                f = np.where((code == _ACCEL) | (code == _DECEL), np.clip(f, 0.0, 1.0), f)
                on_curve = code == _CURVE
                if on_curve.any():
                    x = u[on_curve] * (samples - 1)
                    lo_i = np.minimum(np.floor(x).astype(np.int64), samples - 2)
                    part = x - lo_i
                    rows_c = curve[np.flatnonzero(C)[on_curve]]
                    pick = np.arange(len(x))
                    f[on_curve] = rows_c[pick, lo_i] * (1 - part) + rows_c[pick, lo_i + 1] * part
                s0, s1, cc = a_start[C], a_end[C], ctrl[C]
                straight = s0 + (s1 - s0) * f[:, None]
                bez = ((1 - f) ** 2)[:, None] * s0 + (2 * (1 - f) * f)[:, None] * cc + (f * f)[:, None] * s1
                planned = np.where(has_ctrl[C][:, None], bez, straight)
                g = _smooth(u)[:, None]
                new = planned + (1 - g) * (offset[C] - residual[C]) + residual[C]
                travelled[C] += np.hypot(*(new - pos[C]).T)
                pos[C] = new
                turned = _wrap(h_out[C] - h_in[C]) * _smooth(u)
                heading[C] = _wrap(h_in[C] + turned + (1 - g[:, 0]) * h_offset[C])
                step = 0.5 * dt
                new_rate = rate[C] + np.clip(rate_target[C] - rate[C], -step, step)
                max_rate_change[C] = np.maximum(max_rate_change[C], np.abs(new_rate - rate[C]) / dt)
                rate[C] = new_rate
                frames[C] += 1
                finished_clip[C] = k[C] >= n_frames[C]
            if T.any():
                rem = remaining[T]
                wanted = planned_scale[T].copy()
                tp = target_phase[T]
                aim_feet = ~np.isnan(tp) & (rem > 0.05)
                if aim_feet.any():
                    wanted[aim_feet] = self._scale_for(rem[aim_feet], speed[T][aim_feet], cycle[T][aim_feet],
                                                       tp[aim_feet], phase[T][aim_feet], rate[T][aim_feet],
                                                       s_lo[T][aim_feet], s_hi[T][aim_feet], planned_scale[T][aim_feet])
                lim = limit[T] * dt
                sc = scale[T] + np.clip(wanted - scale[T], -lim, lim)
                sc = np.clip(sc, s_lo[T], s_hi[T])
                scale[T] = sc
                new_rate = rate[T] + np.clip(planned_rate[T] - rate[T], -lim, lim)
                new_rate = np.clip(new_rate, p_lo[T], p_hi[T])
                max_rate_change[T] = np.maximum(max_rate_change[T], np.abs(new_rate - rate[T]) / dt)
                rate[T] = new_rate
                spd = speed[T] * sc
                move = np.minimum(spd * dt, rem)
                ahead = along[T] + np.maximum(1.0, spd * 0.5)
                aim = a_start[T] + direction[T] * ahead[:, None]
                h = np.arctan2(aim[:, 1] - pos[T][:, 1], aim[:, 0] - pos[T][:, 0])
                pos[T] = pos[T] + np.stack([np.cos(h), np.sin(h)], axis=1) * move[:, None]
                heading[T] = np.degrees(h)
                travelled[T] += move
                ph = (phase[T] + dt * rate[T] / cycle[T]) % 1.0
                phase[T] = ph
                planted = np.stack([_planted(ph, left_iv[T]), _planted(ph, right_iv[T])], axis=1)
                slide_raw[T] += np.abs(speed[T] * (sc - rate[T])) * dt * planted.sum(axis=1)
                contact_travel = spd * contact_fraction[T] * cycle[T] / np.maximum(rate[T], 1e-6)
                self._feet(np.flatnonzero(T), pos, heading, planted, contact_travel / 2.0, pinned, pinned_ok, slide_ik)
                min_scale[T] = np.minimum(min_scale[T], sc)
                max_scale[T] = np.maximum(max_scale[T], sc)
                frames[T] += 1
        metrics = []
        for c in range(n):
            final_heading = actions[c][-1].heading_out
            metres = max(float(travelled[c]), 1e-9)
            metrics.append({
                "final_position_error_m": round(math.dist(tuple(pos[c]), goals[c]), 6),
                "final_heading_error_deg": round(abs(float(_wrap(np.array(heading[c] - final_heading)))), 4),
                "foot_slide_cm_per_m": round(100 * float(slide_raw[c]) / metres, 4),
                "foot_slide_after_ik_cm_per_m": round(100 * float(slide_ik[c]) / metres, 4),
                "min_speed_scale": round(float(min_scale[c]) if np.isfinite(min_scale[c]) else 1.0, 4),
                "max_speed_scale": round(float(max_scale[c]) if np.isfinite(max_scale[c]) else 1.0, 4),
                "max_playback_rate_change_per_s": round(float(max_rate_change[c]), 4),
                "duration_s": round(float(frames[c]) * dt, 4),
                "distance_m": round(float(travelled[c]), 4),
            })
        return BatchResult(pos.copy(), heading.copy(), frames, metrics)

    @staticmethod
    def _scale_for(remaining: np.ndarray, v: np.ndarray, cycle: np.ndarray, target: np.ndarray, phase: np.ndarray,
                   rate: np.ndarray, lo: np.ndarray, hi: np.ndarray, planned: np.ndarray) -> np.ndarray:
        delta = (target - phase) % 1.0
        cycles = remaining * rate / (v * cycle)
        t = np.trunc(cycles - delta)
        first = np.maximum(0.0, t - 1.0)
        ks = first[:, None] + np.arange(4)[None, :]
        valid_k = ks < (t + 3.0)[:, None]
        nn = ks + delta[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = cycles[:, None] / nn
        ok = valid_k & (nn > 1e-6) & (s >= lo[:, None] - 1e-9) & (s <= hi[:, None] + 1e-9)
        cost = np.where(ok, np.abs(s - planned[:, None]), np.inf)
        best = np.argmin(cost, axis=1)
        rows = np.arange(len(remaining))
        found = np.isfinite(cost[rows, best])
        return np.where(found, s[rows, best], planned)

    @staticmethod
    def _feet(rows: np.ndarray, pos: np.ndarray, heading: np.ndarray, planted: np.ndarray, ahead: np.ndarray,
              pinned: np.ndarray, pinned_ok: np.ndarray, slide_ik: np.ndarray) -> None:
        h = np.radians(heading[rows])
        fwd = np.stack([np.cos(h), np.sin(h)], axis=1)
        side = np.stack([-fwd[:, 1], fwd[:, 0]], axis=1)
        longest = LEG[0] + LEG[1]
        for foot, sign in ((0, 1.0), (1, -1.0)):
            hip_xy = pos[rows] + side * HIP_HALF_WIDTH * sign
            hip = np.concatenate([hip_xy, np.full((len(rows), 1), HIP_HEIGHT)], axis=1)
            down = planted[:, foot]
            had = pinned_ok[rows, foot]
            new_pin = down & ~had
            if new_pin.any():
                r = rows[new_pin]
                pinned[r, foot, :2] = hip_xy[new_pin] + fwd[new_pin] * ahead[new_pin][:, None]
                pinned[r, foot, 2] = 0.0
            check = down & had
            if check.any():
                r = rows[check]
                to = pinned[r, foot] - hip[check]
                d = np.linalg.norm(to, axis=1)
                over = d > longest
                if over.any():
                    rr = r[over]
                    unit = to[over] / d[over][:, None]
                    reached = hip[check][over] + unit * longest
                    slide_ik[rr] += d[over] - longest
                    pinned[rr, foot, :2] = reached[:, :2]
                    pinned[rr, foot, 2] = 0.0
            pinned_ok[rows, foot] = down


def _planted(phase: np.ndarray, interval: np.ndarray) -> np.ndarray:
    a, b = interval[:, 0], interval[:, 1]
    return np.where(a <= b, (a <= phase) & (phase <= b), (phase >= a) | (phase <= b))
