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
corrections, foot mismatches, stops where the path goes on, fail-safes).

Planning one segment is a branch and bound over the compiled tables' candidate lists, read into
plain Python per state: gaits, then (start, end clip) pairs, are costed in order of a lower bound
and the search stops when the bound passes the best cost in hand; only the winner's actions are
built. It gives exactly the plan an exhaustive argmin gives (tests compare the parts with their
numpy definitions). Many characters at once: ``toolkit.planning.batch`` (numpy over characters).

The planner reads compiled ``Tables`` only.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..compile.tables import Tables
from ..errors import LocomoError, UsageError
from ..text import decimals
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
_KS_LIST = (-1.0, 0.0, 1.0, 2.0)
"""Whole foot cycles around the nearest count tried when fitting a transfer's length (see fit_scale)."""
_STOP_FLAGS = frozenset({"stop", "failsafe"})
_FEET = {0: "left", 1: "right", -1: None}
EndRow = tuple[str, int, float, float, int, float, float]
MAX_PATH_POINTS = 100_000
MEMO_PATHS = 20_000
FEASIBILITY_DEPTH = 6
"""How many segments ahead "can the character still finish from there" is checked (costs are
looked at over the next segment only; feasibility further, so that short runs of segments cannot
trap a moving character)."""


def _total(values: list[float], clips: list[int]) -> float:
    """The sum of ``values`` over ``clips``, added left to right (the same float as a plain loop)."""
    out = 0.0
    for c in clips:
        out += values[c]
    return out


def frac(x: np.ndarray) -> np.ndarray:
    """``x % 1.0`` element for element, to the last bit, at a fraction of numpy's cost: for x >= 0
    both are the exact fractional part; for x < 0, ``%`` adds 1.0 to the exact fmod, the same single
    rounding as x - floor(x)."""
    return x - np.floor(x)


_0, _180, _360, _720 = (np.array(x) for x in (0.0, 180.0, 360.0, 720.0))
"""Constants as 0-d arrays, for the array arithmetic called most often: numpy converts a Python
float operand on every call (~0.5 us on these machines), a 0-d float64 array it takes as it is (the
same values, the same results)."""


def rem360(a: np.ndarray, checked: bool = True, narrow: bool = False) -> np.ndarray:
    """``a % 360.0`` element for element, to the last bit: on [-360, 1080) it is a, a - 360 or
    a - 720 (exact: whole numbers off a float of about their size) or a + 360 (one rounding, as
    ``%`` makes it); anything else goes to ``%``. ``checked=False`` is for a caller that knows a is
    in [-360, 1080) or nan (the range is then not looked at), and ``narrow`` for one that knows it
    is in [-360, 720) (the sum or difference of two angles in [-180, 180], plus 180)."""
    if a.size <= 640:  # small: one ``%`` costs less than the six calls below (the same values)
        return a % 360.0
    if checked:
        if not (a.min() >= -360.0 and a.max() < 1080.0):
            return a % 360.0
        narrow = False
    r = a - _360 * (a >= _360)
    if not narrow:
        r -= _360 * (a >= _720)
    r += _360 * (a < _0)
    return r


def _fit_column(cycles: np.ndarray, wanted: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, rate_lo: np.ndarray,
                rate_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One count's column of ``fit_arrays`` (or, broadcast, several): its cost (inf where the rate
    limits, widened by 1e-9 each way, refuse it), scale, rate."""
    ratio = np.where(wanted > 1e-9, cycles / wanted, np.inf)
    scale = np.minimum(np.maximum(ratio, s_lo), s_hi)  # np.clip, per element
    finite = np.isfinite(ratio)
    rate = np.where(finite, scale / ratio, np.inf)
    good = finite & (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def _fit_column_regular(cycles: np.ndarray, wanted: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray,
                        rate_lo: np.ndarray, rate_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_fit_column`` for rate limits known to be positive and finite: an infinite ratio then
    gives a rate of 0 and a zero one an infinite rate, both outside them, so that the ratio's
    finiteness need not be looked at (the same cost; the scale and rate differ only where the
    cost is inf, and are not used there)."""
    ratio = np.where(wanted > 1e-9, cycles / wanted, np.inf)
    scale = np.minimum(np.maximum(ratio, s_lo), s_hi)
    rate = scale / ratio
    good = (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def fit_arrays(v: np.ndarray, c: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, p_lo: np.ndarray,
               p_hi: np.ndarray, foot_phase: np.ndarray, dist: np.ndarray, phase0: np.ndarray, feet: np.ndarray,
               regular: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed-scale fit element for element, each element with its gait's figures (speed, cycle,
    limits, and the phase of the wanted foot); see ``Planner.fit_scale``. Shared by the planner and
    the batch planner, so that both do the same arithmetic.

    Two foot-cycle counts are enough where the limits contain 1 (``fit_one`` tries four): the fit's
    cost, as a function of ratio = cycles / wanted, falls strictly to ratio = 1 and rises strictly
    after it (|ratio - 1| inside the scale limits, then the clamped scale plus the rate's distance
    from 1), and the counts the rate limits allow make an interval around 1. The ratios fall as the
    count rises, so the least cost is at one of the two counts whose wanted lengths bracket
    ``cycles`` (wanted <= cycles < next wanted, picked in floats so that a rounded floor cannot shift
    them), the lower on a tie, which is what the argmin over all four returns: no count beyond them
    can tie (adjacent ratios differ by about 1 / wanted, far above rounding while cycles < 1e9).

    ``regular``: the caller knows that every element's limits contain 1, its rate limits are
    positive and finite, and its speed and cycle positive (they are then not looked at)."""
    free = feet < 0
    target = np.where(free, phase0, foot_phase)
    offset = target - phase0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cycles = dist / (v * c)
        delta = frac(offset)
        base = np.floor(cycles - delta)
        rate_lo, rate_hi = p_lo - 1e-9, p_hi + 1e-9
        if bool((cycles < 1e9).all()) and (regular or bool(
                ((s_lo <= 1.0) & (s_hi >= 1.0) & (p_lo <= 1.0) & (p_hi >= 1.0)).all())):
            # Only the two counts around the exact one can be the least (see above): each column on
            # its own, the lower count first (the argmin's first of equals).
            k0 = np.where(base + delta > cycles, -1.0, np.where((base + 1.0) + delta <= cycles, 1.0, 0.0))
            column = _fit_column_regular if regular else _fit_column
            fits = [column(cycles, (base + k) + delta, s_lo, s_hi, rate_lo, rate_hi) for k in (k0, k0 + 1.0)]
            (c0, s0, r0), (c1, s1, r1) = fits
            second = c1 < c0
            found = np.isfinite(np.where(second, c1, c0))
            use = found & ~free
            s = np.where(use, np.where(second, s1, s0), 1.0)
            p = np.where(use, np.where(second, r1, r0), 1.0)
        else:
            cost, scale, rate = _fit_column(cycles[:, None], (base[:, None] + _KS[None, :]) + delta[:, None],
                                            s_lo[:, None], s_hi[:, None], rate_lo[:, None], rate_hi[:, None])
            best = np.argmin(cost, axis=1)
            rows = np.arange(len(dist))
            found = np.isfinite(cost[rows, best])
            s = np.where(found & ~free, scale[rows, best], 1.0)
            p = np.where(found & ~free, rate[rows, best], 1.0)
    # No distance left: only a foot that is already (nearly) planted lands.
    still = dist <= 1e-9
    near = np.abs(frac(offset + 0.5) - 0.5) < 0.08
    ok = np.where(still, near, found) | free
    if regular:
        return np.where(still, 1.0, s), np.where(still, 1.0, p), ok
    degenerate = (v <= 0) | (c <= 0)  # a gait that does not move: nothing to fit
    return np.where(still | degenerate, 1.0, s), np.where(still | degenerate, 1.0, p), ok | degenerate


class PlanningError(LocomoError):
    """The set offers nothing that reaches the goal (no fail-safe either)."""

    exit_code = 1


@dataclass(slots=True)
class _Candidate:
    cost: float
    actions: list[Action]
    end: CharacterState | None
    goal: str
    warnings: list[str] = field(default_factory=list)
    make: Callable[[], _Candidate] | None = None
    """Set on a candidate costed but not yet built (its actions are made only if it is chosen)."""

    def built(self) -> _Candidate:
        if self.make is None:
            return self
        return self.make()


class Planner:
    """Plans on one compiled animation set. Reusable for many characters and paths.

    The tables are read once into two forms: numpy arrays (``self.kind``, ``self.space``, ...) for
    the batch planner, and plain Python lists and tuples per state (``self._posts``, ...) for planning
    one segment, where a handful of candidates makes numpy's per-call overhead the whole cost.
    """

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
        self._combos: dict[tuple[int, bool], list[tuple[float, float, list[int]]]] = {}
        self._memos: dict[int, tuple[list[Segment], dict[tuple, object]]] = {}
        self._gait_cache: dict[frozenset[str], list[int]] = {}
        self._python_tables()

    def _python_tables(self) -> None:
        """Plain-Python copies of what the one-segment search reads (same values as the arrays)."""
        self._kind: list[int] = self.kind.tolist()
        self._src: list[int] = self.src.tolist()
        self._dst: list[int] = self.dst.tolist()
        self._space: list[float] = self.space.tolist()
        self._dur: list[float] = self.duration.tolist()
        self._turn: list[float] = self.turn.tolist()
        self._dir: list[float] = self.direction.tolist()
        self._entry: list[int] = self.entry.tolist()
        self._exit: list[int] = self.exit.tolist()
        self._final: list[bool] = self.final.tolist()
        self._skind: list[int] = self.state_kind.tolist()
        self._tkind: list[int] = self.tkind.tolist()
        self._speed: list[float] = self.speed.tolist()
        self._cycle: list[float] = self.cycle.tolist()
        self._disp: list[list[float]] = self.disp.tolist()
        nstates = len(self.state_names)
        self._rows: list[list[tuple[int, ...]]] = []
        for st in range(nstates):
            row = [int(v) for v in self.t.candidates.row(st)]
            self._rows.append([tuple(cl for cl in row if self._kind[cl] == k) for k in range(6)])
        self._gait: list[tuple[float, float, float, float, float, float, tuple[float, float]]] = []
        phases = self.phases.tolist()
        for st in range(nstates):
            s_lo, s_hi = (float(v) for v in self.scale_limits[st])
            p_lo, p_hi = (float(v) for v in self.rate_limits[st])
            self._gait.append((self._speed[st], self._cycle[st], s_lo, s_hi, p_lo, p_hi,
                               (phases[st][0], phases[st][1])))
        nclips = len(self.names)
        self._then_first = [-1] * nclips
        self._then_len = [0.0] * nclips
        self._then_dur = [0.0] * nclips
        for cl in range(nclips):
            follow = self.t.then.row(cl)
            if len(follow):
                f = int(follow[0])
                self._then_first[cl] = f
                self._then_len[cl] = float(np.hypot(*self.disp[f]))
                self._then_dur[cl] = self._dur[f]
        # Per gait: its stops as end options (always offered) and the least room one needs.
        self._stop_options: list[list[tuple[str, int, float, float]]] = []
        self._min_stop: list[float] = []
        for st in range(nstates):
            stops = [("stop", cl, self._space[cl] + self._then_len[cl], 0.0)
                     for cl in self._rows[st][POST] if self._skind[self._dst[cl]] == 0]
            self._stop_options.append(stops)
            self._min_stop.append(min((o[2] for o in stops), default=math.inf))
        # Per gait: its turning clips into gaits, (clip, gait after, turn, half its space), and the
        # part of each stop's cost that does not depend on the path, added in _end_table's order.
        self._turn_posts: list[list[tuple[int, int, float, float]]] = []
        for st in range(nstates):
            self._turn_posts.append([(cl, self._dst[cl], self._turn[cl], self._space[cl] / 2.0)
                                     for cl in self._rows[st][POST]
                                     if self._skind[self._dst[cl]] == 1 and self._tkind[self._dst[cl]] == 0])
        self._stop_fixed = [(self._dur[cl] + self._then_dur[cl]) + (0.0 if self._final[cl] else NOT_FINAL_COST)
                            for cl in range(nclips)]
        self._least_turns: dict[int, float] = {}
        self._loop_names = [self._loop_clip(st) for st in range(nstates)]
        self._route_time: list[list[float]] = np.asarray(self.t.route_cost["time"], dtype=np.float64).tolist()
        self._top_speed = [float(self.speed[st]) * float(self.scale_limits[st][1]) for st in range(nstates)]
        self._after_post = [self._phase_after_post(cl) for cl in range(nclips)]
        self._after_start = [self._phase_after_start(cl) for cl in range(nclips)]
        self._cap = max(START_CORRECTION_DEG, self.tolerance)
        self._fastest: dict[frozenset[str], tuple[list[int], float]] = {}
        self._final_stop_rows: list[list[EndRow]] = [
            [(goal, cl, before, carry, self._entry[cl], self._stop_fixed[cl], 0.0)
             for goal, cl, before, carry in self._stop_options[st]] for st in range(nstates)]
        # Per stance: the direct clips back into it (steps), with length, angle and duration.
        lengths = np.hypot(self.disp[:, 0], self.disp[:, 1]).tolist() if nclips else []
        angles = np.degrees(np.arctan2(self.disp[:, 1], self.disp[:, 0])).tolist() if nclips else []
        self._steps: list[list[tuple[int, float, float, float]]] = []
        for st in range(nstates):
            self._steps.append([(cl, lengths[cl], angles[cl], self._dur[cl])
                                for cl in self._rows[st][DIRECT] if self._dst[cl] == st])
        self._starts: dict[tuple[int, int], tuple[int, ...]] = {}
        for st in range(nstates):
            for cl in self._rows[st][PRE]:
                self._starts.setdefault((st, self._dst[cl]), ())
                self._starts[(st, self._dst[cl])] += (cl,)
        # For the gait bound: the quickest start's duration and the widest start's space, the most
        # room any end clip of a gait takes before the end point, and its quickest stop.
        self._start_costs = {key: (min(self._dur[cl] for cl in clips), max(self._space[cl] for cl in clips))
                             for key, clips in self._starts.items()}
        self._longest_end = [max([o[2] for o in self._stop_options[st]]
                                 + [self._space[cl] for cl in self._rows[st][POST]] + [0.0]) for st in range(nstates)]
        self._quickest_stop = [min([self._dur[o[1]] for o in self._stop_options[st]], default=0.0)
                               for st in range(nstates)]

    # -- tables by state ------------------------------------------------------------------------
    @cached_property
    def gaits(self) -> list[int]:
        return [i for i in range(len(self.state_names)) if self.state_kind[i] == 1 and self.tkind[i] == 0]

    def clips_from(self, state: int, kind: int) -> np.ndarray:
        row = self.t.candidates.row(state)
        return row[self.kind[row] == kind]

    def allowed_gaits(self, flags: frozenset[str]) -> list[int]:
        cached = self._gait_cache.get(flags)
        if cached is not None:
            return cached
        gaits = self.gaits
        if "crouch" in flags:
            crouched = [g for g in gaits if "crouch" in self.state_names[int(self.stance_of[g])]]
            gaits = crouched or gaits
        if "no_run" in flags or "walk" in flags:
            slow = [g for g in gaits if self.speed[g] <= 2.0]
            gaits = slow or [min(gaits, key=lambda g: self.speed[g])]
        self._gait_cache[flags] = gaits
        return gaits

    # -- foot phase and speed scale -------------------------------------------------------------
    def _phase_after_start(self, clip: int) -> float:
        gait = self._dst[clip]
        foot = self._exit[clip]
        return self._gait[gait][6][foot] if foot >= 0 else 0.0

    def _phase_after_post(self, clip: int) -> float:
        gait = self._dst[clip]
        if self._skind[gait] != 1 or self._cycle[gait] <= 0:
            return 0.0
        foot = self._entry[clip]
        base = self._gait[self._src[clip]][6][foot] if foot >= 0 else 0.0
        return (base + self._dur[clip] / self._cycle[gait]) % 1.0

    def fit_scale(self, gait: int, distance: float | np.ndarray, phase0: float | np.ndarray,
                  feet: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For each (distance, wanted entry foot): speed scale, playback rate, and whether it lands.

        Ground speed is speed x speed_scale and cadence playback_rate / cycle, so the stride is
        speed x cycle x speed_scale / playback_rate; the stride ratio r = speed_scale / playback_rate
        sets how many cycles cover the distance. It must make the foot plant as the end clip starts.
        Vectorised over the candidates; a foot of -1 means "any foot". ``fit_one`` is the same
        arithmetic for one candidate in plain Python (tested equal, element for element).
        """
        feet = np.asarray(feet)
        n = len(feet)
        gaits = np.full(n, gait, dtype=np.int64)
        return fit_arrays(self.speed[gaits], self.cycle[gaits], self.scale_limits[gaits, 0],
                          self.scale_limits[gaits, 1], self.rate_limits[gaits, 0], self.rate_limits[gaits, 1],
                          self.phases[gaits, np.maximum(feet, 0)],
                          np.broadcast_to(np.asarray(distance, dtype=np.float64), (n,)),
                          np.broadcast_to(np.asarray(phase0, dtype=np.float64), (n,)), feet)

    def fit_one(self, gait: int, dist: float, phase0: float, foot: int) -> tuple[float, float, bool]:
        """``fit_scale`` for one (distance, start phase, foot), in plain Python (same arithmetic)."""
        v, c, s_lo, s_hi, p_lo, p_hi, phases = self._gait[gait]
        if v <= 0 or c <= 0:
            return 1.0, 1.0, True
        target = phase0 if foot < 0 else phases[foot]
        if dist <= 1e-9:  # no distance left: only a foot that is already (nearly) planted lands
            return 1.0, 1.0, foot < 0 or abs(((target - phase0) + 0.5) % 1.0 - 0.5) < 0.08
        if foot < 0:
            return 1.0, 1.0, True
        cycles = dist / (v * c)
        delta = (target - phase0) % 1.0
        base = math.floor(cycles - delta)
        best = math.inf
        s = p = 1.0
        lo, hi = p_lo - 1e-9, p_hi + 1e-9
        for k in _KS_LIST:
            wanted = (base + k) + delta
            if wanted <= 1e-9:
                continue
            ratio = cycles / wanted
            scale = ratio if ratio > s_lo else s_lo  # np.clip: min(max(ratio, lo), hi)
            if scale > s_hi:
                scale = s_hi
            if ratio == 0.0:
                continue  # the rate would be infinite
            rate = scale / ratio
            if lo <= rate <= hi:
                cost = abs(scale - 1) + abs(rate - 1)
                if cost < best:
                    best, s, p = cost, scale, rate
        return (s, p, True) if best != math.inf else (1.0, 1.0, False)

    def _end_cost(self, gait: int, remaining: float, phase0: float, option: EndRow,
                  ) -> tuple[float, tuple[float, float, bool]]:
        """Total cost of covering ``remaining`` moving in ``gait`` and ending with ``option``
        (an end-table row), inf when it does not fit; and the speed scale, rate and foot fit."""
        distance = remaining - option[2]
        if distance < -1e-6:
            return math.inf, (1.0, 1.0, False)
        distance = max(distance, 0.0)
        fit = self.fit_one(gait, distance + option[6], phase0, option[4])
        s, p, ok = fit
        travel = distance / (self._speed[gait] * s) if distance > 1e-9 else 0.0
        return option[5] + travel + 10 * (abs(s - 1) + abs(p - 1)) + (0.0 if ok else FOOT_MISMATCH_COST), fit

    def _travel_bound(self, gait: int, distance: float) -> float:
        """A lower bound of travel + speed-scale penalty over ``distance`` (metres, >= 0): the
        minimum over speed scales s of D/s + 10|s - 1|, D the time at speed scale 1."""
        if distance <= 1e-9:
            return 0.0
        d = distance / self._speed[gait]
        if d <= 10.0:
            return d
        s = min(math.sqrt(d / 10.0), max(self._gait[gait][3], 1.0))
        return d / s + 10.0 * (s - 1.0)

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
        if self._skind[state.state] == 1 and self._tkind[state.state] == 1:
            state = self._traverse(state, seg, actions)
        options: list[_Candidate] = []
        if state.moving:
            options = self._moving_options(state, segments, i)
            if not options:  # nothing fits: stop as soon as possible, past the end if need be
                options = [self._emergency_stop(state, seg)]
            if not actions:
                best = options[0]
                return SegmentPlan(i, best.actions, best.end, best.goal, best.warnings, best.cost)  # type: ignore[arg-type]
        else:
            options = self._idle_options(state, segments, i, depth=0)
            if not options:
                options = [self._failsafe(state, seg)]
        best = min(options, key=lambda c: c.cost).built()
        assert best.end is not None
        actions += best.actions
        warnings += best.warnings
        return SegmentPlan(i, actions, best.end, best.goal, warnings, best.cost)

    def plan_segments(self, requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> list[SegmentPlan]:
        """Plan many characters' segments as one batch (``toolkit.planning.batch``: vectorised over
        the characters; the same plans as ``plan_segment`` one at a time)."""
        from .batch import plan_batch

        return plan_batch(self, requests)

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
        if self._min_stop[gait] <= room + 1e-6:
            return True  # a stop fits (stops are always among the end options)
        return any(before <= room + 1e-6 for _goal, _clip, before, _c in self._end_options(gait, segments, i, depth))

    def _end_options_uncached(self, gait: int, segments: list[Segment], i: int,
                              depth: int) -> list[tuple[str, int, float, float]]:
        seg = segments[i]
        last = i == len(segments) - 1
        out: list[tuple[str, int, float, float]] = list(self._stop_options[gait])
        if last or seg.end_flags & _STOP_FLAGS:
            return out
        nxt = segments[i + 1]
        if "jump" in seg.end_flags:
            for c in self._rows[gait][POST]:
                to = self._dst[c]
                if self._skind[to] == 1 and self._tkind[to] == 1 and (self.t.flags[to] in (None, "jump")):
                    out.append(("traverse", c, self._space[c], 0.0))
            return out
        alpha = wrap(nxt.heading - seg.heading)
        allowed_next = self.allowed_gaits(nxt.flags)
        if abs(alpha) <= PASS_TURN_DEG and gait in allowed_next and \
                self._can_finish(gait, segments, i + 1, 0.0, depth + 1):
            out.append(("pass", -1, 0.0, 0.0))
        room = nxt.length + 1e-6
        min_stop = self._min_stop
        for c, to, turn, half in self._turn_posts[gait]:
            if to not in allowed_next:
                continue
            miss = (turn - alpha + 180.0) % 360.0 - 180.0  # wrap(turn - alpha), but for +-180
            if abs(miss) > TURN_CORRECTION_DEG and abs(wrap(turn - alpha)) > TURN_CORRECTION_DEG:
                continue
            if min_stop[to] <= room - half or self._can_finish(to, segments, i + 1, half, depth + 1):
                out.append(("turn", c, half, half))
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

    def _memo(self, segments: list[Segment]) -> dict:
        """The memo of the path ``segments`` (see ``_cached``)."""
        entry = self._memos.get(id(segments))
        if entry is None or entry[0] is not segments:
            if len(self._memos) >= MEMO_PATHS:
                self._memos.pop(next(iter(self._memos)))
            entry = self._memos[id(segments)] = (segments, {})
        return entry[1]

    def _end_table(self, gait: int, segments: list[Segment], i: int) -> list[EndRow]:
        """The ways segment i can end in ``gait`` (the ends of ``_end_options``), each with the cost
        of its end clip: rows (goal, clip, before, carry, entry foot, fixed cost, extra distance to
        fit the feet over). Look-ahead cost: how long the next segment takes in the gait an end leaves
        the character in (moving on), or in the fastest gait it allows (stopping and starting again)."""
        memo = self._memo(segments)
        key = ("ends", gait, i)
        rows = memo.get(key)
        if rows is not None:
            return rows  # type: ignore[no-any-return]
        seg = segments[i]
        if i == len(segments) - 1 or seg.end_flags & _STOP_FLAGS:
            rows = memo[key] = self._final_stop_rows[gait]
            return rows
        nxt = segments[i + 1]
        ahead_len = nxt.length
        allowed, fastest = self._allowed_and_fastest(nxt.flags)
        tail = ahead_len / fastest if fastest > 0 else 0.0
        rows = [(goal, clip, before, carry, foot, (fixed + STOP_COST) + tail, extra)
                for goal, clip, before, carry, foot, fixed, extra in self._final_stop_rows[gait]]
        if "jump" in seg.end_flags:
            for c in self._rows[gait][POST]:
                to = self._dst[c]
                if self._skind[to] == 1 and self._tkind[to] == 1 and (self.t.flags[to] in (None, "jump")):
                    rows.append(("traverse", c, self._space[c], 0.0, self._entry[c], self._dur[c], 0.0))
            memo[key] = rows
            return rows
        alpha = wrap(nxt.heading - seg.heading)
        if abs(alpha) <= PASS_TURN_DEG and gait in allowed and self._can_finish(gait, segments, i + 1, 0.0, 1):
            rows.append(("pass", -1, 0.0, 0.0, -1, ahead_len / max(self._speed[gait], 1e-6), 0.0))
        min_stop, speed = self._min_stop, self._speed
        for c, to, turn, half in self._turn_posts[gait]:
            if to not in allowed or abs((turn - alpha + 180.0) % 360.0 - 180.0) > TURN_CORRECTION_DEG:
                continue
            if min_stop[to] <= (ahead_len - half) + 1e-6 or self._can_finish(to, segments, i + 1, half, 1):
                fixed = self._dur[c] + ahead_len / max(speed[to], 1e-6)
                fixed += 0.02 * abs(wrap(alpha - turn))
                rows.append(("turn", c, half, half, self._entry[c], fixed, 0.0))
        memo[key] = rows
        return rows

    def _allowed_and_fastest(self, flags: frozenset[str]) -> tuple[list[int], float]:
        """The gaits a segment with ``flags`` allows, and the top speed among them (0 if none)."""
        got = self._fastest.get(flags)
        if got is None:
            allowed = self.allowed_gaits(flags)
            got = self._fastest[flags] = (allowed, max((self._speed[g] for g in allowed), default=0.0))
        return got

    def _score_rows(self, gait: int, segments: list[Segment], i: int) -> list[EndRow]:
        """The end table with a passed corner's rows aimed at the next segment's end clip."""
        memo = self._memo(segments)
        key = ("rows", gait, i)
        rows = memo.get(key)
        if rows is None:
            rows = self._end_table(gait, segments, i)
            for r in rows:
                if r[0] == "pass":
                    foot, extra = self._pass_lookahead(gait, segments, i)
                    rows = [(r[0], r[1], r[2], r[3], foot, r[5], extra) if r[0] == "pass" else r for r in rows]
                    break
            memo[key] = rows
        return rows  # type: ignore[no-any-return]

    def _pass_lookahead(self, gait: int, segments: list[Segment], i: int) -> tuple[int, float]:
        """Passing corner i+1 unbroken: the next segment's best end foot and the distance to it."""
        def make() -> tuple[int, float]:
            length = segments[i + 1].length
            best: tuple[float, int, float] | None = None
            for row in self._end_table(gait, segments, i + 1):
                if row[0] == "pass":
                    continue
                extra = length - row[2]
                if extra < -1e-6:
                    continue
                extra = max(extra, 0.0)
                if best is None or row[5] < best[0]:
                    best = (row[5], row[4], extra)
            return (-1, 0.0) if best is None else (best[1], best[2])

        return self._cached(segments, ("pass", gait, i), make)  # type: ignore[no-any-return]

    def _best_end(self, gait: int, starts: list[list], rows: list[EndRow],
                  resolve: Callable[[int], float] | None = None) -> tuple[float, int, int, tuple[float, float, bool]]:
        """The cheapest (start, end row) pair. Each start is [remaining length, foot phase, cost so
        far, exact]: a start not exact carries a lower bound of its cost so far, and ``resolve(r)``
        gives the exact one (inf to drop it) when a pair of it has to be costed.

        Branch and bound, exact: a pair's cost is at least its fixed cost plus the least travel and
        speed-scale penalty; pairs are costed in order of that bound and the search stops once the
        bound passes the best cost found; ties go to the first pair in (start, row) order, as an
        argmin over the whole grid would. When every start has at most 10 s to go the bound is
        separable, start part + row part (``rem / v + base`` and ``fixed - before / v``), and the two
        sorted lists are walked with early exits; otherwise pairs go through a heap.
        Returns (cost, start, row, fit), cost inf and -1s if nothing fits."""
        v = self._speed[gait]
        n = len(rows)
        if v <= 0 or not n:
            return math.inf, -1, -1, (1.0, 1.0, False)
        firsts = []
        for st in starts:
            if st[0] > 10.0 * v:
                return self._best_end_heap(gait, starts, rows, resolve)
            firsts.append(st[2] + st[0] / v)
        keys = [row[5] - row[2] / v for row in rows]
        least = min(keys)
        best, best_flat, best_fit = math.inf, -1, (1.0, 1.0, False)
        # The pair of least bound first (often the answer), then every pair whose bound is not above
        # the best in hand; a skipped pair's bound is above a cost found, so it cannot win or tie.
        r0, e0 = firsts.index(min(firsts)), keys.index(least)
        end_cost = self._end_cost
        for sweep in (0, 1):
            for r in ((r0,) if sweep == 0 else range(len(starts))):
                start = starts[r]
                if firsts[r] + least - 1e-6 > best:
                    continue
                if not start[3]:  # a lower bound so far: make it exact
                    assert resolve is not None
                    start[2], start[3] = resolve(r), True
                    firsts[r] = start[2] + start[0] / v
                remaining, phase, base = start[0], start[1], start[2]
                first = firsts[r]
                for e in ((e0,) if sweep == 0 else range(n)):
                    if sweep and r == r0 and e == e0:
                        continue  # costed in the first sweep
                    row = rows[e]
                    if first + keys[e] - 1e-6 > best or remaining - row[2] < -1e-6:
                        continue
                    cost, fit = end_cost(gait, remaining, phase, row)
                    cost += base
                    flat = r * n + e
                    if cost < best or (cost == best and flat < best_flat):
                        best, best_flat, best_fit = cost, flat, fit
        if best_flat < 0:
            return math.inf, -1, -1, best_fit
        r, e = divmod(best_flat, n)
        return best, r, e, best_fit

    def _best_end_heap(self, gait: int, starts: list[list], rows: list[EndRow],
                       resolve: Callable[[int], float] | None = None,
                       ) -> tuple[float, int, int, tuple[float, float, bool]]:
        """The cheapest (start, end row) pair. Each start is [remaining length, foot phase, cost so
        far, exact]: a start not exact carries a lower bound of its cost so far, and ``resolve(r)``
        gives the exact one (inf to drop it) when a pair of it has to be costed.

        Branch and bound, exact: pairs are costed in order of a lower bound (fixed cost plus the
        least travel and speed-scale penalty), and the search stops once the bound passes the best
        cost found; ties go to the first pair in (start, row) order, as an argmin over the whole grid
        would. Returns (cost, start, row, fit), cost inf and -1s if nothing fits."""
        n = len(rows)
        heap = []
        v = self._speed[gait]
        for r, (remaining, _phase, base, _exact) in enumerate(starts):
            for e in range(n):
                row = rows[e]
                distance = remaining - row[2]
                if distance < -1e-6:
                    continue
                d = distance / v if distance > 1e-9 else 0.0  # the travel bound, inline when <= 10 s
                heap.append((row[5] + (d if d <= 10.0 else self._travel_bound(gait, distance)) + base, r * n + e))
        heapq.heapify(heap)
        best, best_flat, best_fit = math.inf, -1, (1.0, 1.0, False)
        while heap:
            lb, flat = heapq.heappop(heap)
            if lb - 1e-9 > best:
                break
            r, e = divmod(flat, n)
            start = starts[r]
            if not start[3]:  # a lower bound so far: make it exact, and queue its pairs again
                assert resolve is not None
                start[2], start[3] = resolve(r), True
                if start[2] == math.inf:
                    heap = [h for h in heap if h[1] // n != r]
                    heapq.heapify(heap)
                    continue
                heap = [h for h in heap if h[1] // n != r]
                for e2 in range(n):
                    distance = start[0] - rows[e2][2]
                    if distance >= -1e-6:
                        heap.append((rows[e2][5] + self._travel_bound(gait, max(distance, 0.0)) + start[2], r * n + e2))
                heapq.heapify(heap)
                continue
            cost, fit = self._end_cost(gait, start[0], start[1], rows[e])
            cost += start[2]
            if cost < best or (cost == best and flat < best_flat):
                best, best_flat, best_fit = cost, flat, fit
        if best_flat < 0:
            return math.inf, -1, -1, best_fit
        r, e = divmod(best_flat, n)
        return best, r, e, best_fit

    def _moving_end(self, gait: int, remaining: float, phase: float, rows: list[EndRow],
                    ) -> tuple[int, tuple[float, float, bool]]:
        """``_best_end`` for one way in with nothing spent (a moving character): the row of least
        bound first, then every row whose bound is not above the best cost in hand."""
        v = self._speed[gait]
        n = len(rows)
        if v <= 0 or not n or remaining > 10.0 * v:
            _c, _r, e, fit = self._best_end(gait, [[remaining, phase, 0.0, True]], rows)
            return e, fit
        first = remaining / v
        keys = [row[5] - row[2] / v for row in rows]
        e0 = keys.index(min(keys))
        best, pick, best_fit = math.inf, -1, (1.0, 1.0, False)
        for e in [e0] + list(range(n)):
            if first + keys[e] - 1e-6 > best or (e == e0 and pick >= 0):
                continue
            row = rows[e]
            if remaining - row[2] < -1e-6:
                continue
            cost, fit = self._end_cost(gait, remaining, phase, row)
            if cost < best or (cost == best and e < pick):
                best, pick, best_fit = cost, e, fit
        return pick, best_fit

    # -- moving -----------------------------------------------------------------------------------
    def _moving_options(self, state: CharacterState, segments: list[Segment], i: int) -> list[_Candidate]:
        seg = segments[i]
        gait = state.state
        remaining = seg.length - state.offset
        rows = self._score_rows(gait, segments, i)
        k, fit = self._moving_end(gait, remaining, state.phase, rows)
        if k < 0:
            return []
        goal, clip, before, carry = rows[k][:4]
        cand = self._fill(state, seg, segments, i, gait, remaining, goal, clip, before, carry,
                          start_actions=[], start_cost=0.0, fit=fit)
        return [cand] if cand is not None else []

    def _fill(self, state: CharacterState, seg: Segment, segments: list[Segment], i: int, gait: int,
              remaining: float, goal: str, clip: int, before: float, carry: float,
              start_actions: list[Action], start_cost: float,
              fit: tuple[float, float, bool] | None = None) -> _Candidate | None:
        """Transfer then end clip over what is left of the segment; None if it does not fit.
        ``fit`` is the transfer's (speed scale, rate, foot lands) when already computed.
        ``_fill_cost`` is its cost without the actions (kept in step with it: tested)."""
        distance = remaining - before
        if distance < -1e-6:
            return None
        if distance < 0.0:
            distance = 0.0
        heading = seg.heading
        length = seg.length
        at = length - remaining
        ux, uy = seg.ux, seg.uy
        pos = (seg.start[0] + ux * at, seg.start[1] + uy * at)
        actions = list(start_actions)
        cost = start_cost
        warnings: list[str] = []
        if fit is None:
            foot_wanted = self._entry[clip] if clip >= 0 else -1
            fit_distance = distance
            if goal == "pass":  # aim the feet at the next segment's end clip, which follows unbroken
                foot_wanted, extra = self._pass_lookahead(gait, segments, i)
                fit_distance = distance + extra
            fit = self.fit_one(gait, fit_distance, state.phase, foot_wanted)
        s, p, ok = fit
        if not ok:
            cost += FOOT_MISMATCH_COST
            what = f"'{self.names[clip]}'" if clip >= 0 else "the next segment's end clip (corner passed)"
            warnings.append(f"segment {seg.index}: {what} starts on the wrong foot (no speed scale "
                            f"inside the limits of {self.state_names[gait]} lands on it)")
        v = self._speed[gait]
        if distance > 1e-9:
            end_pos = (pos[0] + ux * distance, pos[1] + uy * distance)
            duration = distance / (v * s)
            loop = self._loop_names[gait]
            actions.append(Action("transfer", loop, pos, end_pos, heading, heading, at, s, p, duration, seg.index,
                                  f"{distance:.2f} m"))
            cost += duration + 10 * (abs(s - 1) + abs(p - 1))
            pos = end_pos
        phase = (state.phase + distance * p / (v * s * self._cycle[gait])) % 1.0 if distance > 0 else state.phase
        trigger = length - before
        if goal == "pass":
            nxt = segments[i + 1]
            h = nxt.heading
            end = CharacterState(gait, seg.end, h, h, True, phase, 0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        duration = self._dur[clip]
        name = self.names[clip]
        foot = _FEET[self._entry[clip]]
        if goal == "stop":
            then_len = self._then_len[clip]
            seg_end = seg.end
            stop_end = (seg_end[0] + ux * -then_len, seg_end[1] + uy * -then_len)
            actions.append(Action("posttransfer", name, pos, stop_end, heading, wrap(heading + self._turn[clip]),
                                  trigger, 1.0, p, duration, seg.index, "", foot))
            cost += duration + (NOT_FINAL_COST if not self._final[clip] else 0.0)
            stance = self._dst[clip]
            if i < len(segments) - 1 and not (seg.end_flags & _STOP_FLAGS):
                cost += STOP_COST
            f = self._then_first[clip]
            if f >= 0:  # a not-final stop: play what must follow, ending on the end point
                end = CharacterState(stance, stop_end, heading, heading, False, 0.0, length - then_len)
                actions.append(self._direct_action(f, end, seg.index, length - then_len, "then"))
                cost += self._dur[f]
                after = self._after_direct(f, end)
                end = CharacterState(after.state, seg_end, after.facing, after.heading, False, 0.0, 0.0)
            else:
                end = CharacterState(stance, seg_end, heading, heading, False, 0.0, 0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        if goal == "traverse":
            to = self._dst[clip]
            actions.append(Action("posttransfer", name, pos, seg.end, heading, heading, trigger, 1.0, p, duration,
                                  seg.index, foot=foot, note="takeoff"))
            cost += duration
            h = segments[i + 1].heading
            end = CharacterState(to, seg.end, h, h, True, 0.0, 0.0)
            return _Candidate(cost, actions, end, goal, warnings)
        # A turning clip across the corner: half before it, half into the next segment.
        nxt = segments[i + 1]
        h = nxt.heading
        to = self._dst[clip]
        out_pos = (seg.end[0] + nxt.ux * carry, seg.end[1] + nxt.uy * carry)
        turn = self._turn[clip]
        warp = wrap(wrap(h - heading) - turn)
        actions.append(Action("posttransfer", name, pos, out_pos, heading, h, trigger, 1.0, p, duration,
                              seg.index, f"turn {turn:+.0f}, warp {decimals(warp, 1, sign=True)} deg", foot))
        cost += duration + 0.02 * abs(warp)
        end = CharacterState(to, out_pos, h, h, True, self._after_post[clip], carry)
        return _Candidate(cost, actions, end, goal, warnings)

    def _fill_cost(self, segments: list[Segment], i: int, gait: int, remaining: float, goal: str, clip: int,
                   before: float, start_cost: float, fit: tuple[float, float, bool]) -> float:
        """The cost ``_fill`` gives, computed the same way, without making its actions."""
        s, p, ok = fit
        distance = max(remaining - before, 0.0)
        cost = start_cost
        if not ok:
            cost += FOOT_MISMATCH_COST
        if distance > 1e-9:
            cost += distance / (self._speed[gait] * s) + 10 * (abs(s - 1) + abs(p - 1))
        if goal == "pass":
            return cost
        duration = self._dur[clip]
        if goal == "stop":
            cost += duration + (NOT_FINAL_COST if not self._final[clip] else 0.0)
            if i < len(segments) - 1 and not (segments[i].end_flags & _STOP_FLAGS):
                cost += STOP_COST
            f = self._then_first[clip]
            if f >= 0:
                cost += self._dur[f]
            return cost
        if goal == "traverse":
            return cost + duration
        warp = wrap(wrap(segments[i + 1].heading - segments[i].heading) - self._turn[clip])
        return cost + (duration + 0.02 * abs(warp))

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
        goes_on = i < len(segments) - 1 and not (seg.end_flags & _STOP_FLAGS)
        direct = self._direct_option(state, seg, goes_on)
        if direct is not None:
            out.append(direct)
        if remaining < 1e-6:
            out.append(self._turn_only(state, seg))
            return out
        gaits = self.allowed_gaits(seg.flags)
        # Branch and bound over the gaits: the gait with the least lower bound is costed first, and
        # a gait whose bound is above the best cost in hand cannot win (nor tie), so it is skipped.
        stops_only = not goes_on
        starts = self._starts
        bounds = sorted([(self._gait_bound(stance, g, remaining, stops_only), k) for k, g in enumerate(gaits)
                         if (stance, g) in starts])
        best = direct.cost if direct is not None else math.inf
        found: dict[int, _Candidate] = {}
        for bound, k in bounds:
            if bound - 1e-9 > best:
                break
            gait = gaits[k]
            for cand in self._start_options(state, segments, i, gait, starts[(stance, gait)]):
                found[gait] = cand
                if cand.cost < best:
                    best = cand.cost
        later = []
        for gait in gaits:
            if gait in found:
                out.append(found[gait])
            elif depth < 2 and (stance, gait) not in starts:
                later.append(gait)
        for gait in later:
            # Branch and bound: the stance change plus covering the rest at the gait's top speed is a
            # lower bound of anything that route gives; skip it when something cheaper is in hand.
            bound = self._route_time[stance][gait] + remaining / self._top_speed[gait]
            if out and bound >= min(c.cost for c in out):
                continue
            out += self._via_route(state, segments, i, gait, depth, visited | {stance})
        return out

    def _gait_bound(self, stance: int, gait: int, remaining: float, stops_only: bool) -> float:
        """A lower bound of the cost of any plan that starts from ``stance`` into ``gait`` and
        covers ``remaining``: the quickest start, the least travel over what is left after the
        widest start and the longest end clip, and (when the segment must end stopped) the quickest
        stop."""
        quickest, widest = self._start_costs[(stance, gait)]
        distance = remaining - widest - self._longest_end[gait]
        d = distance / self._speed[gait] if distance > 1e-9 else 0.0
        travel = d if d <= 10.0 else self._travel_bound(gait, distance)
        return quickest + travel + (self._quickest_stop[gait] if stops_only else 0.0)

    def _start_options(self, state: CharacterState, segments: list[Segment], i: int, gait: int,
                       starts: Sequence[int]) -> list[_Candidate]:
        """The best start into ``gait`` (turning to face first if need be) and its best end, costed;
        its actions are built only if it is chosen (``_Candidate.make``)."""
        seg = segments[i]
        heading = seg.heading
        need = wrap(heading - state.facing)
        dirs = self._dir
        # How far each start is from the direction needed; the three nearest are tried.
        miss = [abs((dirs[c] - need + 180.0) % 360.0 - 180.0) for c in starts]
        rows = self._score_rows(gait, segments, i)
        if not rows:
            return []
        remaining = seg.length - state.offset
        # A set whose starts and turns are coarse (it says so with its fail-safe tolerance) gets
        # steered further; past that, a larger correction still beats stepping the whole way.
        cap = self._cap
        nearest = sorted(range(len(starts)), key=miss.__getitem__)[:3]
        clips = [starts[k] for k in nearest]
        turns: list[list[int]] = [[] for _ in nearest]

        def base_of(r: int) -> float:
            """The exact cost of start r before its transfer (inf when it cannot be used)."""
            clip = clips[r]
            facing = state.facing
            extra_cost = 0.0
            if miss[nearest[r]] > cap:
                found = self._turn_to(state.state, wrap(heading - dirs[clip] - facing))
                if found:
                    turns[r] = found
                    facing = wrap(facing + _total(self._turn, found))
                    extra_cost = _total(self._dur, found) + EXTRA_COST * len(found)
            correction = wrap(heading - facing - dirs[clip])
            if abs(correction) > 90.0:
                return math.inf
            return extra_cost + self._dur[clip] + 0.02 * abs(correction) + 0.2 * max(0.0, abs(correction) - cap)

        least_turn = self._least_turn(state.state)
        table: list[list] = []
        for r, k in enumerate(nearest):
            clip = clips[r]
            pre = [remaining - self._space[clip], self._after_start[clip], 0.0, False]
            if miss[k] > cap:  # a turn in place first, maybe: cost it only if it could win
                m = miss[k]
                pre[2] = self._dur[clip] + min(0.02 * m + 0.2 * (m - cap), EXTRA_COST + least_turn) - 1e-6
            else:
                pre[2], pre[3] = base_of(r), True
            table.append(pre)
        if all(p[2] == math.inf for p in table):
            return []
        total, r, e, fit = self._best_end(gait, table, rows, base_of)
        if r < 0:
            return []
        clip, base = clips[r], table[r][2]
        goal, end_clip, before, carry = rows[e][:4]
        s_pre = self._space[clip]

        def make(cost_only: bool = False) -> _Candidate:
            extra: list[Action] = []
            pos = (seg.start[0] + seg.ux * state.offset, seg.start[1] + seg.uy * state.offset)
            facing = state.facing
            if turns[r]:
                s = CharacterState(state.state, pos, facing, state.heading, state.moving, state.phase, state.offset)
                for t in turns[r]:
                    extra.append(self._direct_action(t, s, seg.index, state.offset, "extra"))
                    s = self._after_direct(t, s)
                facing = s.facing
            correction = wrap(heading - facing - dirs[clip])
            start_end = (pos[0] + seg.ux * s_pre, pos[1] + seg.uy * s_pre)
            pre = Action("pretransfer", self.names[clip], pos, start_end, facing, heading, state.offset, 1.0, 1.0,
                         self._dur[clip], seg.index, f"direction {dirs[clip]:+.0f}, "
                         f"corrected {decimals(correction, 1, True)} deg",
                         _FEET[self._exit[clip]])
            moving = CharacterState(gait, start_end, heading, heading, True, self._after_start[clip],
                                    state.offset + s_pre)
            cand = self._fill(moving, seg, segments, i, gait, remaining - s_pre, goal, end_clip, before, carry,
                              extra + [pre], base, fit=fit)
            assert cand is not None  # it fitted when costed
            return cand

        cost = self._fill_cost(segments, i, gait, remaining - s_pre, goal, end_clip, before, base, fit)
        return [_Candidate(cost, [], None, goal, make=make)]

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
        for option in self._idle_options(after, segments, i, depth + 1, visited):
            cand = option.built()
            cand.actions.insert(0, action)
            cand.cost += float(self.duration[first])
            out.append(cand)
        return out

    def _direct_action(self, clip: int, state: CharacterState, segment: int, trigger: float, kind: str) -> Action:
        fwd, left = self._disp[clip]
        r = math.radians(state.facing)
        cos, sin = math.cos(r), math.sin(r)
        end = (state.position[0] + fwd * cos - left * sin, state.position[1] + fwd * sin + left * cos)
        out = wrap(state.facing + self._turn[clip])
        kind_name = kind if kind in ("extra", "failsafe", "stance") else "direct"
        return Action(kind_name, self.names[clip], state.position, end, state.facing, out, trigger, 1.0, 1.0,
                      self._dur[clip], segment, note=kind if kind == "then" else "")

    def _after_direct(self, clip: int, state: CharacterState) -> CharacterState:
        fwd, left = self._disp[clip]
        r = math.radians(state.facing)
        cos, sin = math.cos(r), math.sin(r)
        pos = (state.position[0] + fwd * cos - left * sin, state.position[1] + fwd * sin + left * cos)
        facing = wrap(state.facing + self._turn[clip])
        return CharacterState(self._dst[clip], pos, facing, facing, False, 0.0, state.offset + math.hypot(fwd, left))

    def _direct_option(self, state: CharacterState, seg: Segment, goes_on: bool = False) -> _Candidate | None:
        """One direct transition (a step) covering the rest of the segment, if one is close."""
        length = seg.length
        remaining = length - state.offset
        if remaining < 1e-6:
            return None
        steps = self._steps[state.state]
        if not steps:
            return None
        need = wrap(seg.heading - state.facing)
        best, pick = math.inf, -1
        for k, (_clip, step, angle, duration) in enumerate(steps):
            if step <= 1e-6:
                continue
            miss = abs((angle - need + 180.0) % 360.0 - 180.0)
            warp = abs(remaining / step - 1.0)
            if miss <= DIRECT_ANGLE_DEG and warp <= DIRECT_WARP:
                cost = duration + 5 * warp + 0.02 * miss
                if cost < best:
                    best, pick = cost, k
        if pick < 0:
            return None
        clip, step = steps[pick][0], steps[pick][1]
        pos = (seg.start[0] + seg.ux * state.offset, seg.start[1] + seg.uy * state.offset)
        action = Action("direct", self.names[clip], pos, seg.end, state.facing, state.facing, state.offset,
                        remaining / step, 1.0, self._dur[clip], seg.index,
                        note=f"warped {remaining / step - 1:+.0%} to {remaining:.2f} m")
        end = CharacterState(state.state, seg.end, state.facing, state.facing, False, 0.0, 0.0)
        return _Candidate(best + (STOP_COST if goes_on else 0.0), [action], end, "stop")

    def _turn_table(self, stance: int, failsafe_only: bool) -> list[tuple[float, float, list[int]]]:
        """Every sequence of up to three turns in place (clip order not decreasing), as (total turn,
        duration, clips); of sequences with the same total only the quickest (the first of equals)."""
        key = (stance, failsafe_only)
        if key not in self._combos:
            if failsafe_only:
                pool = [int(c) for c in self.t.failsafe_turn.row(stance)]
            else:
                pool = [c for c in self._rows[stance][DIRECT]
                        if self._dst[c] == stance and abs(self._turn[c]) > 1e-6 and np.hypot(*self.disp[c]) < 1e-6]
            seqs: list[list[int]] = [[]]
            frontier: list[list[int]] = [[]]
            for _ in range(3):
                frontier = [f + [c] for f in frontier for c in pool if not f or c >= f[-1]]
                seqs += frontier
            kept: dict[float, tuple[float, float, list[int]]] = {}
            for q in seqs if pool else []:
                total, duration = _total(self._turn, q), _total(self._dur, q)
                if total not in kept or duration < kept[total][1]:
                    kept[total] = (total, duration, q)
            # in the order of each kept sequence's place among all, as an argmin over all would see them
            order = {id(q): n for n, q in enumerate(seqs)}
            self._combos[key] = sorted(kept.values(), key=lambda t: order[id(t[2])])
        return self._combos[key]

    def _least_turn(self, stance: int) -> float:
        """The shortest duration of a non-empty turn in place from ``stance`` (inf if none)."""
        if stance not in self._least_turns:
            self._least_turns[stance] = min((d for _t, d, q in self._turn_table(stance, False) if q), default=math.inf)
        return self._least_turns[stance]

    def _turn_to(self, stance: int, angle: float, failsafe_only: bool = False) -> list[int] | None:
        """Turn clips in place (up to three) whose sum is nearest ``angle``, quickest first; None if none.

        The miss is rounded as numpy rounds (x 1e6, to even, / 1e6) so that near-equal misses go to
        the quicker sequence."""
        table = self._turn_table(stance, failsafe_only)
        if not table:
            return None
        best, pick = math.inf, table[0][2]
        for total, duration, q in table:
            miss = abs((angle - total + 180.0) % 360.0 - 180.0)
            key = round(miss * 1e6) / 1e6 * 1e3 + duration
            if key < best:
                best, pick = key, q
        return list(pick)

    def _turn_only(self, state: CharacterState, seg: Segment) -> _Candidate:
        turns = self._turn_to(state.state, wrap(seg.heading - state.facing)) or []
        actions = []
        s = state
        for t in turns:
            actions.append(self._direct_action(t, s, seg.index, seg.length, "extra"))
            s = self._after_direct(t, s)
        return _Candidate(sum(a.duration for a in actions), actions, s._replace(offset=0.0, position=seg.end), "stop")

    def _failsafe(self, state: CharacterState, seg: Segment) -> _Candidate:
        """What always works: turn toward the target, then step there (steps warped to fit)."""
        stance = state.state
        turns = self._turn_to(stance, wrap(seg.heading - state.facing), failsafe_only=True)
        steps = [int(c) for c in self.t.failsafe_step.row(stance)]
        if turns is None or not steps:
            raise PlanningError(f"stance {self.state_names[stance]} has no fail-safe turn and step, and nothing "
                                f"else reaches {seg.end} (validate the set: F001/F002)")
        actions: list[Action] = []
        s = state._replace(position=along(seg.start, seg.heading, state.offset))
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
        cost = FAILSAFE_COST + _total([a.duration for a in actions], list(range(len(actions))))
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

