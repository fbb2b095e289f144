"""The locomotion planner: action stacks for path segments, chosen backwards from the goal.

For each segment the planner first decides how it must end — stopped at its end point, still
moving after a turning clip at the corner, passing a shallow corner in the transfer, or taking off
over an obstacle — by looking at the next segments (is there room after the corner to carry on?).
Then it fills the segment backwards from that end: the end clip, the transfer before it (length
and speed scale chosen so that the end clip's entry foot is down when it starts, inside the
transfer's limits), and, from idle, the start clip (with a turn in place first when no start points
the right way). Short moves use one direct transition (a step); a stance with no start into the
best transfer changes stance first (routes from the compiled tables); when nothing fits the
fail-safe plays: turn toward the target, step there. Candidates are ranked by one cost (time,
corrections, foot mismatches, stops where the path goes on, fail-safes) and scored with numpy over
the compiled tables' candidate lists.

The planner reads compiled ``Tables`` only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..compile.tables import Tables
from ..errors import LocomoError, UsageError
from .model import Action, CharacterState, Plan, Segment, SegmentPlan, along, wrap

IDLE, LOOP, PRE, POST, STANCE, DIRECT = 0, 1, 2, 3, 4, 5
START_CORRECTION_DEG = 30.0
"""A start may be steered this far from its authored direction."""
TURN_CORRECTION_DEG = 25.0
"""A turning clip may be warped this far from its authored turn."""
PASS_TURN_DEG = 12.0
"""Corners shallower than this are steered through by the transfer, with no clip."""
DIRECT_WARP = 0.4
DIRECT_ANGLE_DEG = 30.0
FAILSAFE_COST = 20.0
STOP_COST = 4.0
FOOT_MISMATCH_COST = 3.0
NOT_FINAL_COST = 0.5
EXTRA_COST = 1.0


_KS = np.array([-1.0, 0.0, 1.0, 2.0])
MAX_PATH_POINTS = 100_000
MEMO_PATHS = 20_000
FEASIBILITY_DEPTH = 6
"""How many segments ahead "can the character still finish from there" is checked (costs are
looked at over the next segment only; feasibility further, so that short runs of segments cannot
trap a moving character)."""


class PlanningError(LocomoError):
    """The set offers nothing that reaches the goal (no fail-safe either)."""

    exit_code = 1


@dataclass
class _Candidate:
    cost: float
    actions: list[Action]
    end: CharacterState
    goal: str
    warnings: list[str] = field(default_factory=list)


class Planner:
    """Plans on one compiled animation set. Reusable for many characters and paths."""

    def __init__(self, tables: Tables) -> None:
        self.t = tables
        c = tables.clips
        s = tables.states
        self.kind = c["kind"].astype(np.int64)
        self.src = c["from"].astype(np.int64)
        self.dst = c["to"].astype(np.int64)
        self.space = c["space"]
        self.duration = c["duration"]
        self.turn = c["turn"]
        self.direction = c["direction"]
        self.disp = c["displacement"]
        self.entry = c["entry_foot"].astype(np.int64)
        self.exit = c["exit_foot"].astype(np.int64)
        self.final = c["final"].astype(bool)
        self.state_kind = s["kind"].astype(np.int64)
        self.stance_of = s["stance"].astype(np.int64)
        self.tkind = s["transfer_kind"].astype(np.int64)
        self.speed = s["speed"]
        self.cycle = s["cycle_length"]
        self.phases = np.stack([s["left_phase"][:, 0], s["right_phase"][:, 0]], axis=1)
        self.scale_limits = s["speed_scale"]
        self.rate_limits = s["playback_rate"]
        self.names = tables.clip_names
        self.state_names = tables.state_names
        self.tolerance = float(tables.derived.get("failsafe_turn_tolerance_deg", 30.0))
        self._loops: dict[int, str] = {}
        for clip in range(len(self.names)):
            if self.kind[clip] == LOOP:
                self._loops.setdefault(int(self.src[clip]), self.names[clip])
        self._combos: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray, list[list[int]]]] = {}
        self._memos: dict[int, tuple[list[Segment], dict[tuple, object]]] = {}

    # -- tables by state ------------------------------------------------------------------------
    @cached_property
    def gaits(self) -> list[int]:
        return [i for i in range(len(self.state_names)) if self.state_kind[i] == 1 and self.tkind[i] == 0]

    def clips_from(self, state: int, kind: int) -> np.ndarray:
        row = self.t.candidates.row(state)
        return row[self.kind[row] == kind]

    def allowed_gaits(self, flags: frozenset[str]) -> list[int]:
        gaits = self.gaits
        if "crouch" in flags:
            crouched = [g for g in gaits if "crouch" in self.state_names[int(self.stance_of[g])]]
            gaits = crouched or gaits
        if "no_run" in flags or "walk" in flags:
            slow = [g for g in gaits if self.speed[g] <= 2.0]
            gaits = slow or [min(gaits, key=lambda g: self.speed[g])]
        return gaits

    # -- foot phase and speed scale -------------------------------------------------------------
    def _phase_after_start(self, clip: int) -> float:
        gait = int(self.dst[clip])
        foot = int(self.exit[clip])
        return float(self.phases[gait, foot]) if foot >= 0 else 0.0

    def _phase_after_post(self, clip: int) -> float:
        gait = int(self.dst[clip])
        if self.state_kind[gait] != 1 or self.cycle[gait] <= 0:
            return 0.0
        foot = int(self.entry[clip])
        base = float(self.phases[int(self.src[clip]), foot]) if foot >= 0 else 0.0
        return (base + float(self.duration[clip]) / float(self.cycle[gait])) % 1.0

    def fit_scale(self, gait: int, distance: float | np.ndarray, phase0: float | np.ndarray,
                  feet: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For each (distance, wanted entry foot): speed scale, playback rate, and whether it lands.

        Ground speed is speed x speed_scale and cadence playback_rate / cycle, so the stride is
        speed x cycle x speed_scale / playback_rate; the stride ratio r = speed_scale / playback_rate
        sets how many cycles cover the distance. It must make the foot plant as the end clip starts.
        Vectorised over the candidates; a foot of -1 means "any foot".
        """
        feet = np.asarray(feet)
        n = len(feet)
        dist = np.broadcast_to(np.asarray(distance, dtype=np.float64), (n,))
        v, c = float(self.speed[gait]), float(self.cycle[gait])
        free = feet < 0
        if v <= 0 or c <= 0:
            return np.ones(n), np.ones(n), np.ones(n, dtype=bool)
        s_lo, s_hi = self.scale_limits[gait]
        p_lo, p_hi = self.rate_limits[gait]
        cycles = dist / (v * c)
        phase0 = np.broadcast_to(np.asarray(phase0, dtype=np.float64), (n,))
        target = np.where(free, phase0, self.phases[gait, np.maximum(feet, 0)])
        delta = (target - phase0) % 1.0
        wanted = np.floor(cycles - delta)[:, None] + _KS[None, :] + delta[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(wanted > 1e-9, cycles[:, None] / wanted, np.inf)
            scale = np.clip(ratio, s_lo, s_hi)
            rate = np.where(np.isfinite(ratio), scale / ratio, np.inf)
        good = np.isfinite(ratio) & (rate >= p_lo - 1e-9) & (rate <= p_hi + 1e-9)
        cost = np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf)
        best = np.argmin(cost, axis=1)
        rows = np.arange(n)
        found = np.isfinite(cost[rows, best])
        s = np.where(found & ~free, scale[rows, best], 1.0)
        p = np.where(found & ~free, rate[rows, best], 1.0)
        # No distance left: only a foot that is already (nearly) planted lands.
        still = dist <= 1e-9
        near = np.abs(((target - phase0) + 0.5) % 1.0 - 0.5) < 0.08
        ok = np.where(still, near, found) | free
        return np.where(still, 1.0, s), np.where(still, 1.0, p), ok

    # -- the plan -------------------------------------------------------------------------------
    def plan(self, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
             start: CharacterState | None = None, start_state: int | None = None,
             facing: float | None = None) -> Plan:
        """Plan a whole path: each segment from the state the previous one ends in."""
        if len(points) < 2:
            raise PlanningError("a path needs at least two points")
        if len(points) > MAX_PATH_POINTS:
            raise PlanningError(f"a path of more than {MAX_PATH_POINTS:,} points; plan it in parts")
        flags = flags or [frozenset()] * len(points)
        segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
        if start is None:
            st = self.t.default_state if start_state is None else start_state
            if self.state_kind[st] != 0:
                raise PlanningError(f"the start state must be a stance, not {self.state_names[st]}")
            start = CharacterState(st, points[0], facing if facing is not None else segments[0].heading,
                                   facing if facing is not None else segments[0].heading, False)
        state = start
        plans: list[SegmentPlan] = []
        warnings: list[str] = []
        for seg in segments:
            sp = self.plan_segment(state, segments, seg.index)
            plans.append(sp)
            warnings.extend(sp.warnings)
            state = sp.end
        actions = [a for sp in plans for a in sp.actions]
        return Plan(actions, plans, state, warnings)

    def plan_segment(self, state: CharacterState, segments: list[Segment], i: int) -> SegmentPlan:
        """The action stack for segment ``i`` from ``state`` (incremental planning)."""
        seg = segments[i]
        actions: list[Action] = []
        warnings: list[str] = []
        if self.state_kind[state.state] == 1 and self.tkind[state.state] == 1:
            state = self._traverse(state, seg, actions)
        options: list[_Candidate] = []
        if state.moving:
            options = self._moving_options(state, segments, i)
            if not options:  # nothing fits: stop as soon as possible, past the end if need be
                options = [self._emergency_stop(state, seg)]
        else:
            options = self._idle_options(state, segments, i, depth=0)
            if not options:
                options = [self._failsafe(state, seg)]
        best = min(options, key=lambda c: c.cost)
        actions += best.actions
        warnings += best.warnings
        return SegmentPlan(i, actions, best.end, best.goal, warnings, best.cost)

    def plan_segments(self, requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> list[SegmentPlan]:
        """Plan many characters' segments together (batch planning).

        Characters moving in a gait have every end option of every character scored in one
        vectorised pass per gait (the same element-wise arithmetic as ``plan_segment``, so the plans
        are the same); the others (idle, traversing, nothing fitting) are planned one by one.
        """
        out: list[SegmentPlan | None] = [None] * len(requests)
        groups: dict[int, list[int]] = {}
        for k, (state, segments, i) in enumerate(requests):
            traversing = self.state_kind[state.state] == 1 and self.tkind[state.state] == 1
            if not state.moving or traversing or not len(self._end_table(state.state, segments, i)["goal"]):
                out[k] = self.plan_segment(state, segments, i)
            else:
                groups.setdefault(state.state, []).append(k)
        for gait, ks in groups.items():
            tables = [self._end_table(gait, requests[k][1], requests[k][2]) for k in ks]
            sizes = [len(e["goal"]) for e in tables]
            remaining = np.concatenate([np.full(n, requests[k][1][requests[k][2]].length - requests[k][0].offset)
                                        for k, n in zip(ks, sizes, strict=True)])
            phase0 = np.concatenate([np.full(n, requests[k][0].phase) for k, n in zip(ks, sizes, strict=True)])
            before = np.concatenate([e["before"] for e in tables])
            fixed = np.concatenate([e["fixed"] for e in tables])
            feet = np.concatenate([e["feet"] for e in tables]).copy()
            extra = np.zeros(len(feet))
            start = 0
            for k, e, n in zip(ks, tables, sizes, strict=True):
                passing = np.array([g == "pass" for g in e["goal"]])
                if passing.any():
                    foot, ahead = self._pass_lookahead(gait, requests[k][1], requests[k][2])
                    feet[start:start + n][passing] = foot
                    extra[start:start + n][passing] = ahead
                start += n
            distance = remaining - before
            fits = distance >= -1e-6
            distance = np.maximum(distance, 0.0)
            scale, rate, ok = self.fit_scale(gait, distance + extra, phase0, feet)
            v = float(self.speed[gait])
            travel = np.where(distance > 1e-9, distance / (v * scale), 0.0)
            cost = fixed + travel + 10 * (np.abs(scale - 1) + np.abs(rate - 1)) + np.where(ok, 0.0, FOOT_MISMATCH_COST)
            cost = np.where(fits, cost, np.inf)
            start = 0
            for k, e, n in zip(ks, tables, sizes, strict=True):
                row = cost[start:start + n]
                start += n
                state, segments, i = requests[k]
                best = int(np.argmin(row))
                cand = None
                if np.isfinite(row[best]):
                    cand = self._fill(state, segments[i], segments, i, gait, segments[i].length - state.offset,
                                      e["goal"][best], int(e["clip"][best]), float(e["before"][best]),
                                      float(e["carry"][best]), start_actions=[], start_cost=0.0)
                if cand is None:
                    out[k] = self.plan_segment(state, segments, i)
                else:
                    out[k] = SegmentPlan(i, cand.actions, cand.end, cand.goal, cand.warnings, cand.cost)
        return [p for p in out if p is not None]

    # -- ends -------------------------------------------------------------------------------------
    def _end_options(self, gait: int, segments: list[Segment], i: int, depth: int = 0,
                     ) -> list[tuple[str, int, float, float]]:
        """How segment i may end in ``gait``: (goal, clip or -1, space before the end point, carry).

        Ends that keep moving into the next segment are offered only when that segment can be
        finished from there (checked up to ``FEASIBILITY_DEPTH`` segments ahead).
        """
        return self._cached(segments, ("end-options", gait, i, min(depth, FEASIBILITY_DEPTH + 1)),  # type: ignore[no-any-return]
                            lambda: self._end_options_uncached(gait, segments, i, depth))

    def _can_finish(self, gait: int, segments: list[Segment], i: int, carry: float, depth: int) -> bool:
        """Whether segment i, entered moving in ``gait`` with ``carry`` already covered, can end."""
        if depth > FEASIBILITY_DEPTH:
            return True  # beyond the look-ahead: the plan for that segment will decide
        room = segments[i].length - carry
        return any(before <= room + 1e-6 for _goal, _clip, before, _c in self._end_options(gait, segments, i, depth))

    def _end_options_uncached(self, gait: int, segments: list[Segment], i: int,
                              depth: int) -> list[tuple[str, int, float, float]]:
        seg = segments[i]
        last = i == len(segments) - 1
        out: list[tuple[str, int, float, float]] = []
        posts = self.clips_from(gait, POST)
        stops = [int(c) for c in posts if self.state_kind[self.dst[c]] == 0]
        out += [("stop", c, float(self.space[c]) + self._then_length(c), 0.0) for c in stops]
        if last or seg.end_flags & {"stop", "failsafe"}:
            return out
        nxt = segments[i + 1]
        if "jump" in seg.end_flags:
            for c in posts:
                to = int(self.dst[c])
                if self.state_kind[to] == 1 and self.tkind[to] == 1 and \
                        (self.t.flags[to] in (None, "jump")):
                    out.append(("traverse", int(c), float(self.space[c]), 0.0))
            return out
        alpha = wrap(nxt.heading - seg.heading)
        allowed_next = set(self.allowed_gaits(nxt.flags))
        if abs(alpha) <= PASS_TURN_DEG and gait in allowed_next and \
                self._can_finish(gait, segments, i + 1, 0.0, depth + 1):
            out.append(("pass", -1, 0.0, 0.0))
        for c in posts:
            to = int(self.dst[c])
            if self.state_kind[to] != 1 or self.tkind[to] != 0 or to not in allowed_next:
                continue
            if abs(wrap(float(self.turn[c]) - alpha)) > TURN_CORRECTION_DEG:
                continue
            half = float(self.space[c]) / 2.0
            if self._can_finish(to, segments, i + 1, half, depth + 1):
                out.append(("turn", int(c), half, half))
        return out

    def _cached(self, segments: list[Segment], key: tuple, make):  # type: ignore[no-untyped-def]
        """Per-path memo (the segments list identifies the path being planned); many paths at once
        for batch planning, the oldest forgotten past MEMO_PATHS."""
        entry = self._memos.get(id(segments))
        if entry is None or entry[0] is not segments:
            if len(self._memos) >= MEMO_PATHS:
                self._memos.pop(next(iter(self._memos)))
            entry = self._memos[id(segments)] = (segments, {})
        memo = entry[1]
        if key not in memo:
            memo[key] = make()
        return memo[key]

    def _end_table(self, gait: int, segments: list[Segment], i: int) -> dict[str, np.ndarray | list[str]]:
        """The ways segment i can end in ``gait``, as arrays, with the cost of each end clip."""
        def make() -> dict[str, np.ndarray | list[str]]:
            options = self._end_options(gait, segments, i)
            goes_on = i < len(segments) - 1 and not (segments[i].end_flags & {"stop", "failsafe"})
            # Look-ahead cost: how long the next segment takes in the gait an end leaves the character
            # in (moving on), or in the fastest gait it allows (stopping first and starting again).
            ahead_len = segments[i + 1].length if i + 1 < len(segments) else 0.0
            fastest = max((float(self.speed[g]) for g in self.allowed_gaits(segments[i + 1].flags)), default=0.0) \
                if i + 1 < len(segments) else 0.0
            fixed = []
            for goal, clip, _before, _carry in options:
                if goal == "pass":
                    fixed.append(ahead_len / max(float(self.speed[gait]), 1e-6))
                    continue
                cost = float(self.duration[clip])
                if goal == "turn":
                    cost += ahead_len / max(float(self.speed[int(self.dst[clip])]), 1e-6)
                if goal == "stop":
                    row = self.t.then.row(clip)
                    cost += float(self.duration[int(row[0])]) if len(row) else 0.0
                    cost += 0.0 if self.final[clip] else NOT_FINAL_COST
                    cost += STOP_COST if goes_on else 0.0
                    cost += ahead_len / fastest if goes_on and fastest > 0 else 0.0
                elif goal == "turn":
                    alpha = wrap(segments[i + 1].heading - segments[i].heading)
                    cost += 0.02 * abs(wrap(alpha - float(self.turn[clip])))
                fixed.append(cost)
            return {
                "goal": [o[0] for o in options],
                "clip": np.array([o[1] for o in options], dtype=np.int64),
                "before": np.array([o[2] for o in options], dtype=np.float64),
                "carry": np.array([o[3] for o in options], dtype=np.float64),
                "feet": np.array([int(self.entry[o[1]]) if o[1] >= 0 else -1 for o in options], dtype=np.int64),
                "fixed": np.array(fixed, dtype=np.float64),
            }

        return self._cached(segments, ("ends", gait, i), make)  # type: ignore[no-any-return]

    def _score(self, gait: int, phase0: float | np.ndarray, remaining: float | np.ndarray, ends: dict,
               segments: list[Segment], i: int) -> np.ndarray:
        """Total cost of each end option (inf where it does not fit), for one or K starting points.

        Vectorised: K starting points (phase, remaining length) by E end options in one pass.
        """
        n = len(ends["goal"])
        phase0 = np.atleast_1d(np.asarray(phase0, dtype=np.float64))
        remaining = np.atleast_1d(np.asarray(remaining, dtype=np.float64))
        k = max(len(phase0), len(remaining))
        if n == 0:
            return np.zeros((k, 0)) if k > 1 else np.zeros(0)
        distance = remaining[:, None] - ends["before"][None, :]
        fits = distance >= -1e-6
        distance = np.maximum(distance, 0.0)
        feet = np.broadcast_to(ends["feet"], (k, n)).copy()
        fit_distance = distance.copy()
        passing = np.array([g == "pass" for g in ends["goal"]])
        if passing.any():
            foot, extra = self._pass_lookahead(gait, segments, i)
            feet[:, passing] = foot
            fit_distance[:, passing] += extra
        phases = np.broadcast_to(phase0[:, None], (k, n))
        scale, rate, ok = self.fit_scale(gait, fit_distance.ravel(), phases.ravel(), feet.ravel())
        scale, rate, ok = scale.reshape(k, n), rate.reshape(k, n), ok.reshape(k, n)
        v = float(self.speed[gait])
        travel = np.where(distance > 1e-9, distance / (v * scale), 0.0)
        cost = ends["fixed"][None, :] + travel + 10 * (np.abs(scale - 1) + np.abs(rate - 1)) + \
            np.where(ok, 0.0, FOOT_MISMATCH_COST)
        cost = np.where(fits, cost, np.inf)
        return cost if k > 1 or len(phase0) > 1 else cost[0]

    def _pass_lookahead(self, gait: int, segments: list[Segment], i: int) -> tuple[int, float]:
        """Passing corner i+1 unbroken: the next segment's best end foot and the distance to it."""
        def make() -> tuple[int, float]:
            nxt = segments[i + 1]
            ends = self._end_table(gait, segments, i + 1)
            best: tuple[float, int, float] | None = None
            for k, goal in enumerate(ends["goal"]):
                if goal == "pass":
                    continue
                extra = nxt.length - float(ends["before"][k])
                if extra < -1e-6:
                    continue
                extra = max(extra, 0.0)
                key = float(ends["fixed"][k])
                if best is None or key < best[0]:
                    best = (key, int(ends["feet"][k]), extra)
            return (-1, 0.0) if best is None else (best[1], best[2])

        return self._cached(segments, ("pass", gait, i), make)  # type: ignore[no-any-return]

    def _then_length(self, clip: int) -> float:
        """How far the clip that must follow a not-final clip moves (0 for final clips)."""
        row = self.t.then.row(clip)
        return float(np.hypot(*self.disp[int(row[0])])) if len(row) else 0.0

    # -- moving -----------------------------------------------------------------------------------
    def _moving_options(self, state: CharacterState, segments: list[Segment], i: int) -> list[_Candidate]:
        seg = segments[i]
        gait = state.state
        remaining = seg.length - state.offset
        ends = self._end_table(gait, segments, i)
        costs = self._score(gait, state.phase, remaining, ends, segments, i)
        if not len(costs) or not np.isfinite(costs).any():
            return []
        k = int(np.argmin(costs))
        cand = self._fill(state, seg, segments, i, gait, remaining, ends["goal"][k], int(ends["clip"][k]),
                          float(ends["before"][k]), float(ends["carry"][k]), start_actions=[], start_cost=0.0)
        return [cand] if cand is not None else []

    def _fill(self, state: CharacterState, seg: Segment, segments: list[Segment], i: int, gait: int,
              remaining: float, goal: str, clip: int, before: float, carry: float,
              start_actions: list[Action], start_cost: float) -> _Candidate | None:
        """Transfer then end clip over what is left of the segment; None if it does not fit."""
        distance = remaining - before
        if distance < -1e-6:
            return None
        distance = max(distance, 0.0)
        heading = seg.heading
        at = seg.length - remaining
        pos = along(seg.start, heading, at)
        actions = list(start_actions)
        cost = start_cost
        warnings: list[str] = []
        feet = np.array([int(self.entry[clip]) if clip >= 0 else -1])
        fit_distance = distance
        if goal == "pass":  # aim the feet at the next segment's end clip, which follows unbroken
            pass_foot, extra = self._pass_lookahead(gait, segments, i)
            feet, fit_distance = np.array([pass_foot]), distance + extra
        scale, rate, ok = self.fit_scale(gait, fit_distance, state.phase, feet)
        s, p = float(scale[0]), float(rate[0])
        if not ok[0]:
            cost += FOOT_MISMATCH_COST
            what = f"'{self.names[clip]}'" if clip >= 0 else "the next segment's end clip (corner passed)"
            warnings.append(f"segment {seg.index}: {what} starts on the wrong foot (no speed scale "
                            f"inside the limits of {self.state_names[gait]} lands on it)")
        v = float(self.speed[gait])
        if distance > 1e-9:
            end_pos = along(pos, heading, distance)
            duration = distance / (v * s)
            loop = self._loop_clip(gait)
            actions.append(Action("transfer", loop, pos, end_pos, heading, heading, at, s, p, duration, seg.index,
                                  note=f"{distance:.2f} m"))
            cost += duration + 10 * (abs(s - 1) + abs(p - 1))
            pos = end_pos
        phase = (state.phase + distance * p / (v * s * float(self.cycle[gait]))) % 1.0 if distance > 0 else state.phase
        trigger = seg.length - before
        if goal == "pass":
            nxt = segments[i + 1]
            end = CharacterState(gait, seg.end, nxt.heading, nxt.heading, True, phase, 0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        duration = float(self.duration[clip])
        name = self.names[clip]
        foot = ("left", "right")[int(self.entry[clip])] if self.entry[clip] >= 0 else None
        if goal == "stop":
            then_len = self._then_length(clip)
            stop_end = along(seg.end, heading, -then_len)
            actions.append(Action("posttransfer", name, pos, stop_end, heading, wrap(heading + float(self.turn[clip])),
                                  trigger, 1.0, p, duration, seg.index, foot=foot))
            cost += duration + (NOT_FINAL_COST if not self.final[clip] else 0.0)
            stance = int(self.dst[clip])
            end = CharacterState(stance, stop_end, heading, heading, False, 0.0, seg.length - then_len)
            if i < len(segments) - 1 and not (seg.end_flags & {"stop", "failsafe"}):
                cost += STOP_COST
            follow = self.t.then.row(clip)
            if len(follow):  # a not-final stop: play what must follow, ending on the end point
                f = int(follow[0])
                actions.append(self._direct_action(f, end, seg.index, seg.length - then_len, "then"))
                cost += float(self.duration[f])
                end = self._after_direct(f, end)
            end = end.at(position=seg.end, offset=0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        if goal == "traverse":
            to = int(self.dst[clip])
            actions.append(Action("posttransfer", name, pos, seg.end, heading, heading, trigger, 1.0, p, duration,
                                  seg.index, foot=foot, note="takeoff"))
            cost += duration
            nxt = segments[i + 1]
            end = CharacterState(to, seg.end, nxt.heading, nxt.heading, True, 0.0, 0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        # A turning clip across the corner: half before it, half into the next segment.
        nxt = segments[i + 1]
        to = int(self.dst[clip])
        out_pos = along(seg.end, nxt.heading, carry)
        warp = wrap(wrap(nxt.heading - heading) - float(self.turn[clip]))
        actions.append(Action("posttransfer", name, pos, out_pos, heading, nxt.heading, trigger, 1.0, p, duration,
                              seg.index, foot=foot, note=f"turn {float(self.turn[clip]):+.0f}, warp {warp:+.1f} deg"))
        cost += duration + 0.02 * abs(warp)
        end = CharacterState(to, out_pos, nxt.heading, nxt.heading, True, self._phase_after_post(clip), carry)
        return _Candidate(cost, actions, end, goal, warnings)

    def _loop_clip(self, gait: int) -> str:
        return self._loops.get(gait, self.state_names[gait])

    def _traverse(self, state: CharacterState, seg: Segment, actions: list[Action]) -> CharacterState:
        """Play a traversal over its fixed distance, then land (into a gait, or stopping)."""
        gait = state.state
        distance = float(self.t.states["distance"][gait])
        heading = seg.heading
        pos = along(seg.start, heading, state.offset)
        end_pos = along(pos, heading, distance)
        v = float(self.speed[gait])
        actions.append(Action("transfer", self._loop_clip(gait), pos, end_pos, heading, heading, state.offset, 1.0,
                              1.0, distance / v if v > 0 else 0.0, seg.index, note="traversal"))
        landings = [int(c) for c in self.clips_from(gait, POST)]
        moving = [c for c in landings if self.state_kind[self.dst[c]] == 1]
        clip = (moving or landings)[0]
        land_end = along(end_pos, heading, float(self.space[clip]))
        foot = ("left", "right")[int(self.entry[clip])] if self.entry[clip] >= 0 else None
        actions.append(Action("posttransfer", self.names[clip], end_pos, land_end, heading, heading,
                              state.offset + distance, 1.0, 1.0, float(self.duration[clip]), seg.index, foot=foot,
                              note="landing"))
        to = int(self.dst[clip])
        offset = state.offset + distance + float(self.space[clip])
        return CharacterState(to, land_end, heading, heading, bool(self.state_kind[to] == 1),
                              self._phase_after_post(clip), offset)

    def _emergency_stop(self, state: CharacterState, seg: Segment) -> _Candidate:
        stops = [int(c) for c in self.clips_from(state.state, POST) if self.state_kind[self.dst[c]] == 0]
        if not stops:
            raise PlanningError(f"{self.state_names[state.state]} has no stop")
        clip = min(stops, key=lambda c: float(self.space[c]))
        remaining = seg.length - state.offset
        pos = along(seg.start, seg.heading, state.offset)
        foot = ("left", "right")[int(self.entry[clip])] if self.entry[clip] >= 0 else None
        action = Action("posttransfer", self.names[clip], pos, seg.end, seg.heading, seg.heading, state.offset, 1.0,
                        1.0, float(self.duration[clip]), seg.index, foot=foot, note="squeezed stop")
        end = CharacterState(int(self.dst[clip]), seg.end, seg.heading, seg.heading, False)
        return _Candidate(100.0, [action], end, "stop",
                          [f"segment {seg.index}: only {remaining:.2f} m left to stop from "
                           f"{self.state_names[state.state]} ({self.names[clip]} needs {self.space[clip]:g} m)"])

    # -- idle -------------------------------------------------------------------------------------
    def _idle_options(self, state: CharacterState, segments: list[Segment], i: int, depth: int,
                      visited: frozenset[int] = frozenset()) -> list[_Candidate]:
        seg = segments[i]
        stance = state.state
        remaining = seg.length - state.offset
        out: list[_Candidate] = []
        goes_on = i < len(segments) - 1 and not (seg.end_flags & {"stop", "failsafe"})
        direct = self._direct_option(state, seg, goes_on)
        if direct is not None:
            out.append(direct)
        if remaining < 1e-6:
            out.append(self._turn_only(state, seg))
            return out
        later = []
        for gait in self.allowed_gaits(seg.flags):
            starts = self.clips_from(stance, PRE)
            starts = starts[self.dst[starts] == gait]
            if len(starts):
                out += self._start_options(state, segments, i, gait, starts)
            elif depth < 2:
                later.append(gait)
        for gait in later:
            # Branch and bound: the stance change plus covering the rest at the gait's top speed is a
            # lower bound of anything that route gives; skip it when something cheaper is in hand.
            bound = float(self.t.route_cost["time"][stance, gait]) + \
                remaining / (float(self.speed[gait]) * float(self.scale_limits[gait][1]))
            if out and bound >= min(c.cost for c in out):
                continue
            out += self._via_route(state, segments, i, gait, depth, visited | {stance})
        return out

    def _start_options(self, state: CharacterState, segments: list[Segment], i: int, gait: int,
                       starts: np.ndarray) -> list[_Candidate]:
        """The best start into ``gait`` (turning to face first if need be) and its best end."""
        seg = segments[i]
        heading = seg.heading
        need = wrap(heading - state.facing)
        # Vectorised over the starts: how far each is from the direction needed.
        miss = np.abs((self.direction[starts] - need + 180.0) % 360.0 - 180.0)
        ends = self._end_table(gait, segments, i)
        remaining = seg.length - state.offset
        best: tuple[float, int, list[int], float, int] | None = None
        # A set whose starts and turns are coarse (it says so with its fail-safe tolerance) gets
        # steered further; past that, a larger correction still beats stepping the whole way.
        cap = max(START_CORRECTION_DEG, self.tolerance)
        picked: list[tuple[int, list[int], float]] = []
        for k in np.argsort(miss, kind="stable")[:3]:
            clip = int(starts[k])
            turns: list[int] = []
            facing = state.facing
            extra_cost = 0.0
            if miss[k] > cap:
                found = self._turn_to(state.state, wrap(heading - float(self.direction[clip]) - facing))
                if found:
                    turns = found
                    facing = wrap(facing + float(sum(self.turn[t] for t in turns)))
                    extra_cost = float(sum(self.duration[t] for t in turns)) + EXTRA_COST * len(turns)
            correction = wrap(heading - facing - float(self.direction[clip]))
            if abs(correction) > 90.0:
                continue
            base = extra_cost + float(self.duration[clip]) + 0.02 * abs(correction) + \
                0.2 * max(0.0, abs(correction) - cap)
            picked.append((clip, turns, base))
        if picked and len(ends["goal"]):
            clips = [p[0] for p in picked]
            costs = self._score(gait, np.array([self._phase_after_start(c) for c in clips]),
                                remaining - self.space[clips], ends, segments, i).reshape(len(clips), -1)
            totals = costs + np.array([p[2] for p in picked])[:, None]
            flat = int(np.argmin(totals))
            row, e = divmod(flat, totals.shape[1])
            if np.isfinite(totals[row, e]):
                best = (float(totals[row, e]), picked[row][0], picked[row][1], picked[row][2], e)
        if best is None:
            return []
        _, clip, turns, base, e = best
        extra: list[Action] = []
        s = state.at(position=along(seg.start, heading, state.offset))
        for t in turns:
            extra.append(self._direct_action(t, s, seg.index, state.offset, "extra"))
            s = self._after_direct(t, s)
        facing = s.facing
        correction = wrap(heading - facing - float(self.direction[clip]))
        s_pre = float(self.space[clip])
        pos = along(seg.start, heading, state.offset)
        start_end = along(pos, heading, s_pre)
        pre = Action("pretransfer", self.names[clip], pos, start_end, facing, heading, state.offset, 1.0, 1.0,
                     float(self.duration[clip]), seg.index, foot=("left", "right")[int(self.exit[clip])],
                     note=f"direction {float(self.direction[clip]):+.0f}, corrected {correction:+.1f} deg")
        moving = CharacterState(gait, start_end, heading, heading, True, self._phase_after_start(clip),
                                state.offset + s_pre)
        cand = self._fill(moving, seg, segments, i, gait, remaining - s_pre, ends["goal"][e], int(ends["clip"][e]),
                          float(ends["before"][e]), float(ends["carry"][e]), extra + [pre], base)
        return [cand] if cand is not None else []

    def _via_route(self, state: CharacterState, segments: list[Segment], i: int, gait: int,
                   depth: int, visited: frozenset[int]) -> list[_Candidate]:
        """No start from this stance into ``gait``: change stance along the best route first."""
        first = int(self.t.route_next["time"][state.state, gait])
        if first < 0 or self.kind[first] not in (STANCE, DIRECT) or self.state_kind[self.dst[first]] != 0 \
                or int(self.dst[first]) in visited:
            return []
        seg = segments[i]
        action = self._direct_action(first, state, seg.index, state.offset, "stance")
        after = self._after_direct(first, state)
        out = []
        for cand in self._idle_options(after, segments, i, depth + 1, visited):
            cand.actions.insert(0, action)
            cand.cost += float(self.duration[first])
            out.append(cand)
        return out

    def _direct_action(self, clip: int, state: CharacterState, segment: int, trigger: float, kind: str) -> Action:
        fwd, left = (float(v) for v in self.disp[clip])
        r = math.radians(state.facing)
        end = (state.position[0] + fwd * math.cos(r) - left * math.sin(r),
               state.position[1] + fwd * math.sin(r) + left * math.cos(r))
        out = wrap(state.facing + float(self.turn[clip]))
        kind_name = kind if kind in ("extra", "failsafe", "stance") else "direct"
        return Action(kind_name, self.names[clip], state.position, end, state.facing, out, trigger, 1.0, 1.0,
                      float(self.duration[clip]), segment, note=kind if kind == "then" else "")

    def _after_direct(self, clip: int, state: CharacterState) -> CharacterState:
        fwd, left = (float(v) for v in self.disp[clip])
        r = math.radians(state.facing)
        pos = (state.position[0] + fwd * math.cos(r) - left * math.sin(r),
               state.position[1] + fwd * math.sin(r) + left * math.cos(r))
        facing = wrap(state.facing + float(self.turn[clip]))
        return CharacterState(int(self.dst[clip]), pos, facing, facing, False, 0.0,
                              state.offset + math.hypot(fwd, left))

    def _direct_option(self, state: CharacterState, seg: Segment, goes_on: bool = False) -> _Candidate | None:
        """One direct transition (a step) covering the rest of the segment, if one is close."""
        remaining = seg.length - state.offset
        if remaining < 1e-6:
            return None
        need = wrap(seg.heading - state.facing)
        rows = self.clips_from(state.state, DIRECT)
        rows = rows[self.dst[rows] == state.state]
        if not len(rows):
            return None
        lengths = np.hypot(self.disp[rows, 0], self.disp[rows, 1])
        moving = lengths > 1e-6
        angle = np.degrees(np.arctan2(self.disp[rows, 1], self.disp[rows, 0]))
        miss = np.abs((angle - need + 180.0) % 360.0 - 180.0)
        warp = np.abs(remaining / np.where(moving, lengths, np.inf) - 1.0)
        fits = moving & (miss <= DIRECT_ANGLE_DEG) & (warp <= DIRECT_WARP)
        if not fits.any():
            return None
        cost = np.where(fits, self.duration[rows] + 5 * warp + 0.02 * miss, np.inf)
        k = int(np.argmin(cost))
        clip = int(rows[k])
        pos = along(seg.start, seg.heading, state.offset)
        action = Action("direct", self.names[clip], pos, seg.end, state.facing, state.facing, state.offset,
                        float(remaining / lengths[k]), 1.0, float(self.duration[clip]), seg.index,
                        note=f"warped {remaining / lengths[k] - 1:+.0%} to {remaining:.2f} m")
        end = CharacterState(state.state, seg.end, state.facing, state.facing, False, 0.0, 0.0)
        return _Candidate(float(cost[k]) + (STOP_COST if goes_on else 0.0), [action], end, "stop")

    def _turn_to(self, stance: int, angle: float, failsafe_only: bool = False) -> list[int] | None:
        """Turn clips in place (up to three) whose sum is nearest ``angle``, quickest first; None if none."""
        key = (stance, failsafe_only)
        if key not in self._combos:
            if failsafe_only:
                pool = [int(c) for c in self.t.failsafe_turn.row(stance)]
            else:
                pool = [int(c) for c in self.clips_from(stance, DIRECT)
                        if self.dst[c] == stance and abs(float(self.turn[c])) > 1e-6
                        and np.hypot(*self.disp[c]) < 1e-6]
            seqs: list[list[int]] = [[]]
            frontier: list[list[int]] = [[]]
            for _ in range(3):
                frontier = [f + [c] for f in frontier for c in pool if not f or c >= f[-1]]
                seqs += frontier
            totals = np.array([float(sum(self.turn[c] for c in q)) for q in seqs])
            durations = np.array([float(sum(self.duration[c] for c in q)) for q in seqs])
            self._combos[key] = (totals, durations, seqs) if pool else (np.zeros(0), np.zeros(0), [])
        totals, durations, seqs = self._combos[key]
        if not seqs:
            return None
        miss = np.abs((angle - totals + 180.0) % 360.0 - 180.0)
        k = int(np.argmin(np.round(miss, 6) * 1e3 + durations))
        return list(seqs[k])

    def _turn_only(self, state: CharacterState, seg: Segment) -> _Candidate:
        turns = self._turn_to(state.state, wrap(seg.heading - state.facing)) or []
        actions = []
        s = state
        for t in turns:
            actions.append(self._direct_action(t, s, seg.index, seg.length, "extra"))
            s = self._after_direct(t, s)
        return _Candidate(sum(a.duration for a in actions), actions, s.at(offset=0.0, position=seg.end), "stop")

    def _failsafe(self, state: CharacterState, seg: Segment) -> _Candidate:
        """What always works: turn toward the target, then step there (steps warped to fit)."""
        stance = state.state
        turns = self._turn_to(stance, wrap(seg.heading - state.facing), failsafe_only=True)
        steps = [int(c) for c in self.t.failsafe_step.row(stance)]
        if turns is None or not steps:
            raise PlanningError(f"stance {self.state_names[stance]} has no fail-safe turn and step, and nothing "
                                f"else reaches {seg.end} (validate the set: F001/F002)")
        actions: list[Action] = []
        s = state.at(position=along(seg.start, seg.heading, state.offset))
        for t in turns:
            actions.append(self._direct_action(t, s, seg.index, state.offset, "failsafe"))
            s = self._after_direct(t, s)
        step = min(steps, key=lambda c: -np.hypot(*self.disp[c]))
        step_len = float(np.hypot(*self.disp[step]))
        remaining = seg.length - state.offset
        count = max(1, math.ceil(remaining / step_len - 1e-9)) if remaining > 1e-6 else 0
        heading = seg.heading
        pos = s.position
        for k in range(count):
            end = along(pos, heading, remaining / count)
            actions.append(Action("failsafe", self.names[step], pos, end, s.facing, s.facing,
                                  state.offset + k * remaining / count, remaining / count / step_len, 1.0,
                                  float(self.duration[step]), seg.index, note="fail-safe step"))
            pos = end
        end_state = CharacterState(stance, seg.end, s.facing, s.facing, False)
        cost = FAILSAFE_COST + sum(a.duration for a in actions)
        return _Candidate(cost, actions, end_state, "stop", [f"segment {seg.index}: fail-safe (turn and "
                                                              f"{count} step(s))"])


def plan_path(tables: Tables, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
              start_state: str | None = None, facing: float | None = None) -> Plan:
    """Plan a processed path with a fresh planner. ``start_state`` names a stance."""
    planner = Planner(tables)
    st = None
    if start_state is not None:
        try:
            st = tables.state_index(start_state, "stance")
        except KeyError:
            stances = [n for i, n in enumerate(tables.state_names) if tables.states["kind"][i] == 0]
            raise UsageError(f"unknown stance '{start_state}'; this set has: {', '.join(stances)}") from None
    return planner.plan(points, flags, start_state=st, facing=facing)

