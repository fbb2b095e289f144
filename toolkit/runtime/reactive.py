"""A reactive locomotion controller: no plan, it picks stops and turns as it goes, as engines do.

The chapter's claim is that planning ahead beats a state machine that reacts to the distance left.
This module is that state machine, made as good as an engine's: it knows every clip's space, turn,
entry foot and duration from the compiled tables (the same ones the planner reads), and the path it
follows (its points and flags, as a navigation system hands them over). What it does not do is look
ahead past the next path point or fit the gait's speed so that a foot lands on time.

- **Idle** at a path point: take the start (into the fastest gait) whose authored direction is
  nearest the path's, when its space and the gait's shortest stop fit before the next point; turn in
  place first (the stance's turn clip nearest the miss) when no start is within the correction limit;
  too short for a start and stop: the step whose length and direction are nearest (within the step
  warp), else the fail-safe (turn toward the point, fail-safe steps).
- **In a gait**, each frame: the distance left to the next point is compared with each candidate
  clip's trigger distance (a stop's space at a goal or at a corner no turn covers; half a turning
  clip's space at a corner, the turn within the set's warp limit of the corner's angle; no clip below the
  pass angle). The first clip that would end at the point and whose entry foot is planted is
  triggered; when the entry foot is not down it waits, frame by frame, up to ``max_foot_wait_m``
  past the trigger distance, then triggers anyway (a wrong-foot entry).
- Whatever the clip's own motion misses (the point overshot or not reached, the turn's angle against
  the corner's, a start's direction against the path's) is the **warp needed**: the correction an
  executor would have to hide. The controller then continues from the path's point, as an engine's
  path follower snaps back.

The figures (``ReactiveRun``) use the quality judge's names where they mean the same
(``wrong_foot_entries``, ``stops_where_path_goes_on``, ``failsafe_segments``, ``corners``,
``segments``); ``arrival_error_m`` is the final clip's miss of the goal before any warp.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..compile.tables import Tables
from ..execution.playback import planted
from ..kinds import ClipKind, Foot, StateKind, TransferKind
from ..planning.costs import DIRECT_ANGLE_DEG, DIRECT_WARP, PASS_TURN_DEG, START_CORRECTION_DEG, TURN_CORRECTION_DEG
from ..planning.model import wrap

Point = tuple[float, float]

STOP_FLAGS = frozenset({"stop", "failsafe"})
"""Path-point flags at which the character must stand (as the planner reads them)."""


@dataclass(frozen=True)
class ReactiveOptions:
    dt: float = 1.0 / 60.0
    max_foot_wait_m: float = 0.25
    """How far past a clip's trigger distance the controller waits for the clip's entry foot."""
    turn_limit_deg: float = TURN_CORRECTION_DEG
    """A turning clip is used for a corner within this many degrees of its turn (the planner's limit,
    for tables that do not declare ``turn_warp_deg``)."""
    pass_deg: float = PASS_TURN_DEG
    """Corners shallower than this are passed in the gait (the planner's limit)."""
    start_limit_deg: float = START_CORRECTION_DEG
    step_warp: float = DIRECT_WARP
    step_angle_deg: float = DIRECT_ANGLE_DEG


@dataclass
class ReactiveRun:
    """What one reactive run played and how far its clips missed."""

    clips: list[str] = field(default_factory=list)
    arrival_error_m: float = 0.0
    warp_m: float = 0.0
    """The largest position correction any clip needed (its own motion's end against the path)."""
    warp_deg: float = 0.0
    """The largest heading correction any clip needed (a turn against its corner, a start against the path)."""
    wrong_foot_entries: int = 0
    stops_where_path_goes_on: int = 0
    corners: int = 0
    failsafe_segments: int = 0
    segments: int = 0
    turns_in_place: int = 0
    duration_s: float = 0.0

    def metrics(self) -> dict[str, float]:
        return {"arrival_error_m": self.arrival_error_m, "warp_m": self.warp_m, "warp_deg": self.warp_deg,
                "wrong_foot_entries": float(self.wrong_foot_entries),
                "stops_where_path_goes_on": float(self.stops_where_path_goes_on), "corners": float(self.corners),
                "failsafe_segments": float(self.failsafe_segments), "segments": float(self.segments),
                "turns_in_place": float(self.turns_in_place), "duration_s": self.duration_s}


@dataclass(frozen=True)
class _Clip:
    row: int
    name: str
    space: float
    turn: float
    direction: float
    duration: float
    entry: int
    exit: int
    to: int
    disp: Point


def _row(csr: object, state: int) -> list[int]:
    """The items of a compiled CSR table's row (a state's fail-safe turns or steps)."""
    offsets, items = csr.offsets, csr.items  # type: ignore[attr-defined]
    return [int(i) for i in items[int(offsets[state]):int(offsets[state + 1])]]


class ReactiveController:
    """The reactive state machine over one set's compiled tables."""

    def __init__(self, tables: Tables, options: ReactiveOptions = ReactiveOptions()) -> None:
        self.t = tables
        self.o = options
        c, st = tables.clips, tables.states
        self._clips = [_Clip(i, tables.clip_names[i], float(c["space"][i]), float(c["turn"][i]),
                             float(c["direction"][i]), float(c["duration"][i]), int(c["entry_foot"][i]),
                             int(c["exit_foot"][i]), int(c["to"][i]),
                             (float(c["displacement"][i][0]), float(c["displacement"][i][1])))
                       for i in range(len(tables.clip_names))]
        self._kind = [int(k) for k in c["kind"]]
        self._from = [int(f) for f in c["from"]]
        tol = tables.derived.get("failsafe_turn_tolerance_deg") if isinstance(tables.derived, dict) else None
        self.start_limit = max(options.start_limit_deg, float(tol) if isinstance(tol, (int, float)) else 0.0)
        warp = tables.derived.get("turn_warp_deg") if isinstance(tables.derived, dict) else None
        self.turn_limit = float(warp) if isinstance(warp, (int, float)) else options.turn_limit_deg
        """The set's declared turning-clip warp limit (``settings.turn_warp_deg``), as the planner reads it."""

        def gait(s: int) -> bool:
            return int(st["kind"][s]) == StateKind.TRANSFER and int(st["transfer_kind"][s]) == TransferKind.GAIT

        self._is_gait = gait

    # -- tables ---------------------------------------------------------------------------------------
    def _of(self, kind: ClipKind, src: int) -> list[_Clip]:
        return [k for k in self._clips if self._kind[k.row] == kind and self._from[k.row] == src]

    def _stops(self, gait: int) -> list[_Clip]:
        st = self.t.states
        return [k for k in self._of(ClipKind.POSTTRANSFER, gait) if int(st["kind"][k.to]) == StateKind.STANCE
                and bool(self.t.clips["final"][k.row])]

    def _turns(self, gait: int) -> list[_Clip]:
        return [k for k in self._of(ClipKind.POSTTRANSFER, gait) if k.to == gait and abs(k.turn) > 1e-6]

    def _starts(self, stance: int) -> list[_Clip]:
        return [k for k in self._of(ClipKind.PRETRANSFER, stance) if self._is_gait(k.to)]

    def _directs(self, stance: int) -> list[_Clip]:
        return [k for k in self._of(ClipKind.DIRECT, stance) if k.to == stance]

    def _planted(self, gait: int, foot: int, phase: float) -> bool:
        if foot < 0:
            return True
        st = self.t.states
        lo, hi = (float(v) for v in (st["left_phase"] if foot == Foot.LEFT else st["right_phase"])[gait])
        return bool(planted(phase, lo, hi))

    # -- playing --------------------------------------------------------------------------------------
    def play(self, points: Sequence[Point], flags: Sequence[frozenset[str]] | None = None,
             facing: float | None = None, stance: int | None = None) -> ReactiveRun:
        """Follow ``points`` from the first, standing in ``stance`` (default: the set's default)."""
        pts = [(float(p[0]), float(p[1])) for p in points]
        fl = list(flags) if flags is not None else [frozenset()] * len(pts)
        n = len(pts) - 1
        run = ReactiveRun(corners=max(n - 1, 0), segments=max(n, 1))
        if n < 1:
            return run
        heads = [math.degrees(math.atan2(pts[k + 1][1] - pts[k][1], pts[k + 1][0] - pts[k][0])) for k in range(n)]
        lens = [math.dist(pts[k], pts[k + 1]) for k in range(n)]
        state = stance if stance is not None else int(self.t.default_state)
        face = heads[0] if facing is None else float(facing)
        k, s = 0, 0.0
        st = self.t.states

        def play_clip(clip: _Clip) -> None:
            run.clips.append(clip.name)
            run.duration_s += clip.duration

        def miss(m: float, deg: float = 0.0) -> None:
            run.warp_m = max(run.warp_m, m)
            run.warp_deg = max(run.warp_deg, abs(deg))

        while k < n:
            left = lens[k] - s
            goal = k == n - 1 or bool(fl[k + 1] & STOP_FLAGS)
            if left <= 1e-6:
                k, s = k + 1, 0.0
                continue
            e = wrap(heads[k] - face)
            # -- idle: start, step or fail-safe ------------------------------------------------------
            best = None
            for c in self._starts(state):
                stops = self._stops(c.to)
                if not stops or c.space + min(x.space for x in stops) > left + 1e-6:
                    continue
                resid = abs(wrap(e - c.direction))
                if resid > self.start_limit:
                    continue
                key = (-float(st["speed"][c.to]), resid)
                if best is None or key < best[0]:
                    best = (key, c)
            fits_turned = any(c.space + min((x.space for x in self._stops(c.to)), default=math.inf) <= left + 1e-6
                              for c in self._starts(state))
            if best is None and fits_turned:
                turns = [c for c in self._directs(state) if abs(c.turn) > 1e-6 and math.hypot(*c.disp) < 1e-6]
                starts = self._starts(state)
                if turns:
                    # The turn in place after which some start is nearest the path's direction.
                    after = {c.row: min(abs(wrap(e - c.turn - x.direction)) for x in starts) for c in turns}
                    tc = min(turns, key=lambda c: (after[c.row], abs(c.turn)))
                    if after[tc.row] <= self.start_limit:
                        play_clip(tc)
                        face = wrap(face + tc.turn)
                        run.turns_in_place += 1
                        continue
            if best is not None:
                c = best[1]
                play_clip(c)
                resid = wrap(e - c.direction)
                miss(c.space * abs(math.sin(math.radians(resid))) + c.space * (1 - math.cos(math.radians(resid))),
                     resid)
                gait, s, face = c.to, s + c.space, heads[k]
                phase = self._exit_phase(gait, c.exit)
                k, s, state, face = self._gait(gait, k, s, phase, pts, fl, heads, lens, run, play_clip, miss)
                continue
            # A step whose length and direction are near enough.
            steps = []
            for c in self._directs(state):
                length = math.hypot(*c.disp)
                if length < 1e-6 or abs(c.turn) > 1e-6:
                    continue
                angle = math.degrees(math.atan2(c.disp[1], c.disp[0]))
                if abs(left / length - 1) <= self.o.step_warp and abs(wrap(e - angle)) <= self.o.step_angle_deg:
                    steps.append((abs(left / length - 1) + abs(wrap(e - angle)) / 90, c, length, angle))
            if steps:
                _, c, length, angle = min(steps, key=lambda x: x[0])
                play_clip(c)
                end_x = length * math.cos(math.radians(wrap(e - angle)))
                end_y = length * math.sin(math.radians(wrap(e - angle)))
                miss(math.hypot(left - end_x, end_y), 0.0)
                if goal:
                    run.arrival_error_m = math.hypot(left - end_x, end_y)
                k, s = k + 1, 0.0
                if not goal:
                    run.stops_where_path_goes_on += 1
                continue
            # Fail-safe: turn toward the point, then fail-safe steps.
            run.failsafe_segments += 1
            ft = _row(self.t.failsafe_turn, state)
            turns = [self._clips[i] for i in ft] or \
                [c for c in self._directs(state) if abs(c.turn) > 1e-6 and math.hypot(*c.disp) < 1e-6]
            while turns and abs(e) > self.start_limit:
                tc = min(turns, key=lambda c: abs(wrap(e - c.turn)))
                if abs(wrap(e - tc.turn)) >= abs(e):
                    break
                play_clip(tc)
                face = wrap(face + tc.turn)
                e = wrap(heads[k] - face)
            miss(0.0, e)
            step = self._failsafe_step(state)
            if step is None:
                raise ValueError(f"stance {self.t.state_names[state]} has no step")
            count = max(1, math.ceil(left / math.hypot(*step.disp) - 1e-9))
            for _ in range(count):
                play_clip(step)
            face = heads[k]
            if not goal:
                run.stops_where_path_goes_on += 1
            k, s = k + 1, 0.0
        return run

    def _failsafe_step(self, stance: int) -> _Clip | None:
        rows = _row(self.t.failsafe_step, stance)
        if rows:
            return self._clips[rows[0]]
        steps = [c for c in self._directs(stance) if math.hypot(*c.disp) > 1e-6 and abs(c.turn) < 1e-6]
        return min(steps, key=lambda c: math.hypot(*c.disp)) if steps else None

    def _exit_phase(self, gait: int, foot: int) -> float:
        st = self.t.states
        if foot < 0:
            return 0.0
        return float((st["left_phase"] if foot == Foot.LEFT else st["right_phase"])[gait][0])

    def _gait(self, gait: int, k: int, s: float, phase: float, pts: list[Point], fl: list[frozenset[str]],
              heads: list[float], lens: list[float], run: ReactiveRun, play_clip, miss):  # type: ignore[no-untyped-def]
        """Play the gait loop frame by frame from distance ``s`` on segment ``k`` until a stop; returns
        (segment, distance, stance, facing) where the character stands."""
        st = self.t.states
        v = float(st["speed"][gait])
        cycle = float(st["cycle_length"][gait])
        dt = self.o.dt
        n = len(lens)
        stops = self._stops(gait)
        turns = self._turns(gait)
        while True:
            goal = k == n - 1 or bool(fl[k + 1] & STOP_FLAGS)
            alpha = 0.0 if goal else wrap(heads[k + 1] - heads[k])
            left = lens[k] - s
            if not goal and abs(alpha) < self.o.pass_deg:
                if left <= v * dt / 2:
                    k, s = k + 1, -left
                    continue
                cands: list[tuple[_Clip, float, bool]] = []
            elif goal:
                cands = [(c, c.space, True) for c in stops]
            else:
                near = [c for c in turns if abs(wrap(alpha - c.turn)) <= self.turn_limit]
                cands = [(c, c.space / 2, False) for c in near] if near else [(c, c.space, True) for c in stops]
            due = [(c, d, stop) for c, d, stop in cands if left <= d + v * dt / 2]
            if due:
                foot_ok = [x for x in due if self._planted(gait, x[0].entry, phase)]
                late = max(d - left for _, d, _ in due)
                pick = None
                if foot_ok:
                    pick = min(foot_ok, key=lambda x: (abs(x[1] - left), abs(wrap(alpha - x[0].turn))))
                elif late >= self.o.max_foot_wait_m or left <= 0:
                    pick = min(due, key=lambda x: (abs(x[1] - left), abs(wrap(alpha - x[0].turn))))
                    run.wrong_foot_entries += 1
                if pick is not None:
                    c, d, stop = pick
                    play_clip(c)
                    if stop:
                        err = abs(d - left)
                        miss(err)
                        if goal:
                            run.arrival_error_m = err
                        else:
                            run.stops_where_path_goes_on += 1
                        return k + 1, 0.0, c.to, heads[k]
                    # A turning clip: half its space to the corner, half along its own turn.
                    h0 = math.radians(heads[k])
                    h1 = math.radians(heads[k] + c.turn)
                    corner = pts[k + 1]
                    px, py = corner[0] - left * math.cos(h0), corner[1] - left * math.sin(h0)
                    end = (px + d * math.cos(h0) + d * math.cos(h1), py + d * math.sin(h0) + d * math.sin(h1))
                    h2 = math.radians(heads[k + 1])
                    want = (corner[0] + d * math.cos(h2), corner[1] + d * math.sin(h2))
                    miss(math.dist(end, want), wrap(alpha - c.turn))
                    phase = self._exit_phase(gait, c.exit) if c.exit >= 0 else (phase + c.duration / cycle) % 1.0
                    k, s = k + 1, d
                    continue
            s += v * dt
            phase = (phase + dt / cycle) % 1.0
            run.duration_s += dt


__all__ = ["ReactiveController", "ReactiveOptions", "ReactiveRun", "STOP_FLAGS"]
