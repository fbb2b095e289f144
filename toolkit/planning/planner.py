"""The locomotion planner: action stacks for path segments, chosen backwards from the goal.

For each segment the planner first decides how it must end — stopped at its end point, still
moving after a turning clip at the corner, passing a shallow corner in the transfer, or taking off
over an obstacle — by looking at the next segments (is there room after the corner to carry on?).
Then it fills the segment backwards from that end: the end clip, the transfer before it (length
and speed scale chosen so that the end clip's entry foot is down when it starts, inside the
transfer's limits; a stop may be played a little longer or shorter, within the set's ``stop_warp``,
to land that foot at speed scale 1), and, from idle, the start clip (with a turn in place first when
no start within its correction points the right way, never when one does). Short moves use one direct
transition (a step; after a turn in place when no step points the right way); a stance with no start into the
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
import weakref
from bisect import bisect_left, bisect_right
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from operator import attrgetter

import numpy as np

from ..compile.tables import Tables
from ..errors import UsageError
from ..kinds import ActionKind, ClipKind, EndKind, StateKind, TransferKind
from .actions import (
    FEET,
    after_direct,
    direct_action,
    end_action,
    failsafe,
    start_action,
    step_action,
    transfer_action,
    wrong_foot_warning,
)
from .batch import BatchPlan, BatchPlanner, plan_batch
from .core import EndRow, Fit, PlanTables, TurnPost, _total
from .costs import (
    ACROSS_START_DEG,
    ARC_COST_PER_DEG,
    CORRECTION_COST_PER_DEG,
    DIRECT_ANGLE_DEG,
    DIRECT_WARP,
    EXTRA_COST,
    FIT_WEIGHT,
    FOOT_GRID_M,
    FOOT_MISMATCH_COST,
    NOT_FINAL_COST,
    OVER_CAP_COST_PER_DEG,
    PASS_TURN_DEG,
    SHORT_AFTER_SLOW,
    SQUEEZED_STOP_COST,
    STEP_REACH,
    STEP_WARP_WEIGHT,
    STOP_COST,
    STOP_WARP_WEIGHT,
    TURN_FOOT_COST,
    TURN_WARP_COST_PER_DEG,
    UNASKED_STANCE_COST,
    arc_fits,
    least_travel,
    steer_allowance,
    steer_split,
)
from .ends import AFTER, KIND_OF_CODE, OFFER_OF_CODE, After, Offer, stop_shift
from .fitting import fit_arrays, fit_one, phase_after
from .lookahead import finishes
from .model import Action, CharacterState, Plan, PlanningError, Segment, SegmentPlan, along, state_of, wrap
from .sweep import pass_cut, turn_cut
from .terms import Cost, Term

# The kinds as module constants: an enum member looked up on its class costs ~0.2 us, a global ~20 ns.
_A_DIRECT = ActionKind.DIRECT
_A_EXTRA = ActionKind.EXTRA
_A_POSTTRANSFER = ActionKind.POSTTRANSFER
_A_STANCE = ActionKind.STANCE
_A_TRANSFER = ActionKind.TRANSFER
_E_PASS = EndKind.PASS
_E_STOP = EndKind.STOP
_E_SLOW = EndKind.SLOW

_AFTER = AFTER
_STANDING, _SAME_GAIT, _TRAVERSAL, _CLIP_GAIT = After.STANDING, After.SAME_GAIT, After.TRAVERSAL, After.CLIP_GAIT
_STOP_FLAGS = frozenset({"stop", "failsafe"})
_NOT_ACROSS = frozenset({"stop", "failsafe", "jump"})
# (Flags are tested with ``isdisjoint``: ``flags & _STOP_FLAGS`` makes a set each time.)
_COST = attrgetter("cost")
MAX_PATH_POINTS = 100_000
_FEW_TURNS = 4
"""A gait with at most this many turning clips has them all tested at a corner (``_turns_near``)."""
MEMO_PATHS = 64
"""How many paths' memos a planner keeps (``Planner._memo``), the oldest forgotten first."""
_FOOT_GRIDS: dict[int, tuple[weakref.ref, dict]] = {}
"""``Planner.stop_foot_grid``'s tables, per compiled set (by its id, with a weak reference to it)."""


@dataclass(slots=True)
class _Candidate:
    cost: float
    actions: list[Action]
    end: CharacterState | None
    goal: EndKind
    warnings: list[str] = field(default_factory=list)
    make: Callable[[], _Candidate] | None = None
    """Set on a candidate costed but not yet built (its actions are made only if it is chosen)."""

    def built(self) -> _Candidate:
        if self.make is None:
            return self
        return self.make()


def turn_in_room(half: float, alpha: float, room: float) -> bool:
    """Whether a turning clip with run-in and run-out ``half`` through a corner of ``alpha`` degrees
    keeps the disc within ``room`` (``sweep.turn_cut``; inf: open ground)."""
    return room == math.inf or turn_cut(half, half, alpha) <= room


class Planner:
    """Plans on one compiled animation set. Reusable for many characters and paths.

    The tables are read once into two forms: numpy arrays (``self.kind``, ``self.space``, ...) for
    the batch planner, and plain Python lists and tuples per state (``self._posts``, ...) for planning
    one segment, where a handful of candidates makes numpy's per-call overhead the whole cost.
    """

    def __init__(self, tables: Tables) -> None:
        self.t = tables
        self.core = core = PlanTables(tables)
        # the numpy columns (what tests and the batch driver compare against)
        self.kind, self.src, self.dst, self.space = core.kind, core.src, core.dst_array, core.space_array
        self.duration, self.turn, self.direction, self.disp = (core.duration, core.turn_array, core.direction,
                                                               core.disp_array)
        self.entry, self.exit, self.final = core.entry_array, core.exit_array, core.final_array
        self.state_kind, self.stance_of, self.tkind = core.state_kind, core.stance_of, core.tkind_array
        self.speed, self.cycle, self.phases = core.speed_array, core.cycle_array, core.phases
        self.scale_limits, self.rate_limits = core.scale_limits, core.rate_limits
        self.names, self.state_names, self.tolerance = core.names, core.state_names, core.tolerance
        self.gaits = core.gaits
        self.allowed_gaits = core.allowed_gaits
        self.clips_from = core.clips_from
        self._allowed_and_fastest = core.allowed_and_fastest
        self._turn_table = core.turn_table
        self._least_turn = core.least_turn
        self._turn_to = core.turn_to
        # the plain-Python tables the search reads (PlanTables' lists, under short local names)
        self._kind, self._dst, self._space, self._dur = core.kinds, core.dst, core.space, core.dur
        self._turn, self._dir, self._entry, self._exit = core.turn, core.dir, core.entry, core.exit
        self._final, self._skind, self._tkind = core.final, core.skind, core.tkind
        self._speed, self._cycle, self._disp, self._rows, self._gait = (core.speed, core.cycle, core.disp,
                                                                        core.rows, core.gait)
        self._then_first, self._then_len = core.then_first, core.then_len
        self._min_stop, self._turn_posts, self._takeoffs = core.min_stop, core.turn_posts, core.takeoff_columns
        self._loop_names, self._route_time, self._top_speed = core.loop_names, core.route_time, core.top_speed
        self._after_post, self._after_start, self._cap = core.after_post, core.after_start, core.cap
        self._final_stop_rows, self._steps, self._starts = core.final_stop_rows, core.steps, core.starts
        self._start_costs, self._longest_end, self._quickest_stop = (core.start_costs, core.longest_end,
                                                                     core.quickest_stop)
        self._ends = core.end_table
        self._slows: list[list[int]] = [[c.clip for c in cols if OFFER_OF_CODE[c.code] is Offer.STOPPED_CORNER]
                                        for cols in core.columns]
        """Per gait, its clips into a slower gait (``EndKind.SLOW``'s columns), in column order."""
        self._fasters = core.fasters
        """Per gait, its clips into a faster gait (``PlanTables.fasters``: a slow-down's way back, ``_speed_tail``)."""
        self._arc, self._turn_warp = core.arc, core.turn_warp
        self._steer_per_m = core.steer_per_m
        self._step_reach = [STEP_REACH * max([st[1] for st in steps if st[1] > 1e-6], default=-math.inf)
                            for steps in core.steps]
        self._traversal = [k == StateKind.TRANSFER and t == TransferKind.TRAVERSAL
                           for k, t in zip(core.skind, core.tkind, strict=True)]
        self._turn_order: list[tuple[list[float], list[int]]] = []
        """Per gait, its turning clips' turns mod 360 in increasing order and their places (``_turns_near``)."""
        for posts in core.turn_posts:
            order = sorted(range(len(posts)), key=lambda k, posts=posts: posts[k].turn % 360.0)  # type: ignore[misc]
            self._turn_order.append(([posts[k].turn % 360.0 for k in order], order))
        self._near: dict[tuple[int, int, int, bool], list[TurnPost]] = {}
        """``_turns_near``'s answers by (gait, bisection window): every corner angle whose window
        falls between the same two turns gets the same clips."""
        self._ways: dict[tuple[int, frozenset[str]], tuple[list[int], list[tuple], list[int], float]] = {}
        reach = [0.0] * len(self.state_names)
        for (stance, _gait), clips in core.starts.items():
            reach[stance] = max(reach[stance], min(self._space[c] for c in clips))
        self._across_reach = reach
        """Per stance, the longest of its gaits' shortest starts: a segment at least this long has a start
        that fits it into every gait (no start across its corner, ``_across_options``)."""
        self._memos: dict[int, tuple[list[Segment], dict[tuple, object]]] = {}
        self._last: tuple[list[Segment] | None, dict[tuple, object]] = (None, {})
        """The path last asked about and its memo (``_memo``)."""

    # -- foot phase and speed scale -------------------------------------------------------------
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
                          np.broadcast_to(np.asarray(phase0, dtype=np.float64), (n,)), feet,
                          np.array([self._gait[g][7] for g in gaits.tolist()]))

    def fit_one(self, gait: int, dist: float, phase0: float, foot: int) -> tuple[float, float, bool]:
        """``fit_scale`` for one (distance, start phase, foot), in plain Python (``fitting.fit_one``)."""
        return fit_one(self._gait[gait], dist, phase0, foot)

    def _end_cost(self, gait: int, remaining: float, phase0: float, option: EndRow,
                  ) -> tuple[float, Fit]:
        """Total cost of covering ``remaining`` moving in ``gait`` and ending with ``option``
        (an end-table row), inf when it does not fit; and the speed scale, rate and foot fit. A
        warped stop (``option[7]`` > 0) played longer or shorter (``ends.stop_shift``) where that costs
        less: its fit then has the shift as a fourth element (speed scale and rate 1, the foot down)."""
        distance = remaining - option[2]
        warp = option[7]
        if distance < -1e-6 and (warp == 0.0 or distance + warp < -1e-6):
            return math.inf, (1.0, 1.0, False)
        if distance >= -1e-6:
            distance = max(distance, 0.0)
            fit = fit_one(self._gait[gait], distance + option[6], phase0, option[4])
            s, p, ok = fit
            travel = distance / (self._speed[gait] * s) if distance > 1e-9 else 0.0
            fitted = FIT_WEIGHT * (abs(s - 1) + abs(p - 1)) if distance > 1e-9 else 0.0  # (no transfer: none)
            cost = option[5] + travel + fitted + (0.0 if ok else FOOT_MISMATCH_COST)
        else:
            cost, fit = math.inf, (1.0, 1.0, False)
        if warp > 0.0 and (fit[0] != 1.0 or fit[1] != 1.0 or not fit[2]):  # not exact as it is
            row = self._gait[gait]
            extra, shift, lands = stop_shift(row[0], row[1], row[6][option[4]] if option[4] >= 0 else phase0,
                                             remaining - option[2], phase0,
                                             self._space[option[1]], warp)
            if option[5] + extra < cost:
                return option[5] + extra, (1.0, 1.0, lands, shift)
        return cost, fit

    def _travel_bound(self, gait: int, distance: float) -> float:
        """A lower bound of travel + speed-scale penalty over ``distance`` (metres, >= 0): the
        minimum over speed scales s of D/s + 10|s - 1|, D the time at speed scale 1."""
        if distance <= 1e-9:
            return 0.0
        d = distance / self._speed[gait]
        return least_travel(d, self._gait[gait][3])

    # -- the plan -------------------------------------------------------------------------------
    def plan(self, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
             start: CharacterState | None = None, start_state: int | None = None,
             facing: float | None = None, room: Sequence[float] | None = None,
             end_state: int | None = None) -> Plan:
        """Plan a whole path: each segment from the state the previous one ends in. ``room``: per
        point, how far inside its corner the character's centre may stray from the path with its
        disc still in the walkable area (metres; None: open ground); a passed corner's arc or a
        turning clip's curve that goes deeper is not offered there (``sweep``). ``end_state``: the
        stance to end in (None: the one the path leaves the character in, its start stance unless a
        flag asks for another); reached at the goal by the quickest route of stance changes
        (``Tables.route``). A path of one point (at the goal already) plays nothing but that."""
        segments, start = self.path_segments(points, flags, start, start_state, facing, room)
        if not segments and start.moving:
            raise PlanningError("a path of one point from a moving start: nowhere to stop")
        state = start
        plans: list[SegmentPlan] = []
        warnings: list[str] = []
        for seg in segments:
            sp = self.plan_segment(state, segments, seg.index)
            plans.append(sp)
            warnings.extend(sp.warnings)
            state = sp.end
        actions = [a for sp in plans for a in sp.actions]
        if end_state is not None and end_state != state.state:
            state = self._end_in(state, end_state, max(len(segments) - 1, 0), actions)
        return Plan(actions, plans, state, warnings, end_state)

    def _end_in(self, state: CharacterState, stance: int, segment: int, actions: list[Action]) -> CharacterState:
        """Append to ``actions`` the stance changes from ``state`` (stopped at the goal) to ``stance``."""
        names = self.state_names
        if self.state_kind[stance] != StateKind.STANCE:
            raise PlanningError(f"the end state must be a stance, not {names[stance]}")
        if state.moving:  # (a path ends stopped; a jump's landing may leave it moving)
            raise PlanningError(f"the plan ends moving in {names[state.state]}: no stance change to {names[stance]} "
                                "from there")
        try:
            route = self.t.route(state.state, stance)
        except LookupError:
            route = []
        if not route or any(self.kind[c] not in (ClipKind.STANCE, ClipKind.DIRECT) for c in route):
            raise PlanningError(f"{names[state.state]} has no stance change to {names[stance]} in this set")
        for clip in route:
            actions.append(direct_action(self.core, clip, state, segment, state.offset, _A_STANCE))
            state = after_direct(self.core, clip, state)
        return state

    def path_segments(self, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
                      start: CharacterState | None = None, start_state: int | None = None,
                      facing: float | None = None, room: Sequence[float] | None = None,
                      ) -> tuple[list[Segment], CharacterState]:
        """The segments ``plan`` plans a path as (their memo holding ``room``), and the state it
        starts in (``plan``'s arguments)."""
        if not points:
            raise PlanningError("a path needs at least one point (one: at the goal already)")
        if len(points) > MAX_PATH_POINTS:
            raise PlanningError(f"a path of more than {MAX_PATH_POINTS:,} points; plan it in parts")
        flags = flags or [frozenset()] * len(points)
        segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
        if room is not None:
            if len(room) != len(points):
                raise PlanningError(f"room has {len(room)} values for {len(points)} points")
            self._memo(segments)[("room",)] = tuple(float(r) for r in room)
        if start is None:
            st = self.t.default_state if start_state is None else start_state
            if self.state_kind[st] != StateKind.STANCE:
                raise PlanningError(f"the start state must be a stance, not {self.state_names[st]}")
            heading = facing if facing is not None else segments[0].heading if segments else 0.0
            start = CharacterState(st, points[0], heading, heading, False)
        return segments, start

    def plan_segment(self, state: CharacterState, segments: list[Segment], i: int) -> SegmentPlan:
        """The action stack for segment ``i`` from ``state`` (incremental planning)."""
        seg = segments[i]
        actions: list[Action] = []
        warnings: list[str] = []
        if self._traversal[state.state]:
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
            options = self._idle_options(state, segments, i, 0)
            if not options:
                options = [self._failsafe(state, seg)]
        best = (options[0] if len(options) == 1 else min(options, key=_COST)).built()
        assert best.end is not None
        if not actions:  # the candidate's lists are its own
            return SegmentPlan(i, best.actions, best.end, best.goal, best.warnings, best.cost)
        actions += best.actions
        warnings += best.warnings
        return SegmentPlan(i, actions, best.end, best.goal, warnings, best.cost)

    def plan_segments(self, requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> list[SegmentPlan]:
        """Plan many characters' segments as one batch (``toolkit.planning.batch``: vectorised over
        the characters, or one at a time when too few to repay that; the same plans as
        ``plan_segment`` one at a time), as the planner's objects."""
        return self.plan_batch(requests).plans()

    def plan_batch(self, requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> BatchPlan:
        """``plan_segments``, the plans left as arrays (``BatchPlan``: ``stacks()`` reads them back
        fast, ``plans()`` as objects)."""
        return plan_batch(self.batch_planner, requests)

    @cached_property
    def batch_planner(self) -> BatchPlanner:
        """This planner's batch driver, made once and kept (its tables are built from this planner's)."""
        return BatchPlanner(self)

    # -- ends -------------------------------------------------------------------------------------
    def _can_finish(self, gait: int, segments: list[Segment], i: int, carry: float, depth: int) -> bool:
        """Whether segment i, entered moving in ``gait`` with ``carry`` already covered, can end
        (``lookahead.finishes``, remembered per path)."""
        if self._min_stop[gait] <= (segments[i][5] - carry) + 1e-6:
            return True  # a stop fits (the look-ahead's first test, before its memo)
        memo = self._memo(segments)
        key = ("finish", gait, i, carry, depth)
        got = memo.get(key)
        if got is None:
            got = memo[key] = finishes(self._ends, gait, segments, i, carry, depth)
        return got  # type: ignore[no-any-return]

    def _cached(self, segments: list[Segment], key: tuple, make):  # type: ignore[no-untyped-def]
        """``make()`` remembered under ``key`` in the memo of the path ``segments`` (``_memo``)."""
        memo = self._memo(segments)
        got = memo.get(key)
        if got is None:
            got = memo[key] = make()
        return got

    def _memo(self, segments: list[Segment]) -> dict:
        """The memo of the path ``segments`` (the list identifies the path being planned): what one
        segment's search worked out about the next ones, for when they are planned. Only the last
        ``MEMO_PATHS`` paths are remembered (a memo holds its path's list, so a planner that kept
        every path it was ever asked about would keep them all alive, and the garbage collector
        would walk them all: planning from a stance took 1.6x as long with 20,000 kept)."""
        last = self._last  # (one attribute: read and written whole)
        if last[0] is segments:
            return last[1]
        memos = self._memos
        entry = memos.get(id(segments))
        if entry is None or entry[0] is not segments:
            if len(memos) >= MEMO_PATHS:
                del memos[next(iter(memos))]
            entry = memos[id(segments)] = (segments, {})
        self._last = entry
        return entry[1]

    def _end_table(self, gait: int, segments: list[Segment], i: int,
                   lookahead: list[tuple[Cost, ...]] | None = None, memo: dict | None = None) -> list[EndRow]:
        """The ways segment i can end in ``gait`` (the ends of ``_end_options``), each with the cost
        of its end clip: rows (goal, clip, before, carry, entry foot, fixed cost, extra distance to
        fit the feet over). Look-ahead cost: how long the next segment takes in the gait an end leaves
        the character in (moving on), or in the fastest gait it allows (stopping and starting again).
        ``lookahead``, when given and the table is built (a path not planned before), gets each row's
        look-ahead terms (``terms.Cost``; ``explain``). ``memo``: the path's memo, when in hand."""
        if memo is None:
            memo = self._memo(segments)
        key = ("ends", gait, i)
        rows = memo.get(key)
        if rows is not None:
            return rows  # type: ignore[no-any-return]
        seg = segments[i]
        end_flags = seg[4]
        if i == len(segments) - 1 or not _STOP_FLAGS.isdisjoint(end_flags):
            rows = memo[key] = self._final_stop_rows[gait]
            if lookahead is not None:
                lookahead += [()] * len(rows)
            return rows
        nxt = segments[i + 1]
        ahead_len = nxt[5]
        allowed, fastest = self._allowed_and_fastest(nxt[3])
        tail = ahead_len / fastest if fastest > 0 else 0.0
        rows = [(goal, clip, before, carry, foot, (fixed + STOP_COST) + tail, extra, stop_warp)
                for goal, clip, before, carry, foot, fixed, extra, stop_warp in self._final_stop_rows[gait]]
        if lookahead is not None:
            lookahead += [(Cost(Term.NEXT_SEGMENT, tail, ahead_len),)] * len(rows)
        if "jump" in end_flags:
            rows += [(KIND_OF_CODE[c.code], c.clip, c.before, 0.0, c.foot, c.fixed, 0.0, 0.0)
                     for c in self._takeoffs[gait]]
            if lookahead is not None:
                lookahead += [()] * len(self._takeoffs[gait])
            memo[key] = rows
            return rows
        alpha = wrap(nxt[6] - seg[6])
        corner_room = self._corner_room(segments, i, memo)
        if (abs(alpha) <= PASS_TURN_DEG or arc_fits(self._arc[gait], seg[7], seg[8], nxt[7], nxt[8], seg[5], nxt[5])) \
                and gait in allowed and self._arc_in_room(gait, alpha, seg[5], nxt[5], corner_room) \
                and self._can_finish(gait, segments, i + 1, 0.0, 1):
            arc = ARC_COST_PER_DEG * abs(alpha) if abs(alpha) > PASS_TURN_DEG else 0.0
            ahead = ahead_len / max(self._speed[gait], 1e-6)
            rows.append((_E_PASS, -1, 0.0, 0.0, -1, ahead + arc, 0.0, 0.0))
            if lookahead is not None:
                lookahead.append((Cost(Term.NEXT_SEGMENT, ahead, ahead_len),)
                                 + ((Cost(Term.ARC, arc, abs(alpha)),) if arc else ()))
        rows += self._turn_rows(gait, segments, i, alpha, corner_room, allowed, lookahead)
        memo[key] = rows
        return rows

    def _turn_rows(self, gait: int, segments: list[Segment], i: int, alpha: float, corner_room: float,
                   allowed: Sequence[int] | frozenset[int], lookahead: list[tuple[Cost, ...]] | None = None,
                   ) -> list[EndRow]:
        """The end-table rows of ``gait``'s turning clips across corner i + 1 (of ``alpha`` degrees,
        leaving ``corner_room``): each within the warp limit, into a gait the next segment allows, its
        curve within the room, the next segment still finishable after its carry (``_end_table``'s,
        and a slow-down's ways through the corner)."""
        rows: list[EndRow] = []
        ahead_len = segments[i + 1][5]
        min_stop, speed, warp = self._min_stop, self._speed, self._turn_warp
        for c, to, turn, half, kind in self._turns_near(gait, alpha):
            if to not in allowed or abs((turn - alpha + 180.0) % 360.0 - 180.0) > warp:
                continue
            if not turn_in_room(half, alpha, corner_room):
                continue  # its curve would take the disc out of the walkable area
            if min_stop[to] <= (ahead_len - half) + 1e-6 or self._can_finish(to, segments, i + 1, half, 1):
                rest = max(ahead_len - half, 0.0)  # the clip itself covers its carry of the next segment
                ahead = rest / max(speed[to], 1e-6)
                fixed = self._dur[c] + ahead
                fixed += TURN_WARP_COST_PER_DEG * abs(wrap(alpha - turn))
                foot = self.turn_foot(to, segments, i, rest, c)
                fixed += foot
                rows.append((kind, c, half, half, self._entry[c], fixed, 0.0, 0.0))
                if lookahead is not None:
                    lookahead.append((Cost(Term.NEXT_SEGMENT, ahead, rest),)
                                     + ((Cost(Term.WRONG_FOOT, foot),) if foot else ()))
        return rows

    def _corner_room(self, segments: list[Segment], i: int, memo: dict | None = None) -> float:
        """The room the corner at the end of segment i leaves (``plan``'s ``room``; inf: open ground).
        ``memo``: the path's memo, when in hand."""
        room = (self._memo(segments) if memo is None else memo).get(("room",))
        return room[i + 1] if room is not None else math.inf  # type: ignore[index]

    def _arc_in_room(self, gait: int, alpha: float, len0: float, len1: float, room: float) -> bool:
        """Whether the gait's arc through a corner of ``alpha`` degrees keeps the disc within ``room``."""
        return room == math.inf or pass_cut(self._arc[gait], alpha, len0, len1) <= room

    def _turns_near(self, gait: int, alpha: float) -> list[TurnPost]:
        """The gait's turning clips whose turn may be within the warp limit of a corner of ``alpha``
        degrees, in their table order: all of them when there are few, else those a bisection of
        their turns (kept sorted, mod 360) finds within the limit and a margin (the caller tests
        each exactly). The list is shared: not to be changed."""
        posts = self._turn_posts[gait]
        if len(posts) <= _FEW_TURNS:
            return posts
        keys, order = self._turn_order[gait]
        reach = self._turn_warp + 1e-6
        if reach >= 180.0:
            return posts
        lo, hi = (alpha - reach) % 360.0, (alpha + reach) % 360.0
        a, b = bisect_left(keys, lo), bisect_right(keys, hi)
        window = (gait, a, b, lo <= hi)
        got = self._near.get(window)
        if got is None:
            # (when lo > hi the window crosses 0)
            near = order[a:b] if lo <= hi else order[a:] + order[:b]
            near.sort()
            got = self._near[window] = [posts[k] for k in near]
        return got

    def _score_rows(self, gait: int, segments: list[Segment], i: int) -> list[EndRow]:
        """The end table with a passed corner's rows aimed at the next segment's end clip."""
        memo = self._memo(segments)
        key = ("rows", gait, i)
        rows = memo.get(key)
        if rows is None:
            rows = self._end_table(gait, segments, i, None, memo)
            for r in rows:
                if r[0] is _E_PASS:
                    foot, extra = self._pass_lookahead(gait, segments, i)
                    rows = [(r[0], r[1], r[2], r[3], foot, r[5], extra, r[7]) if r[0] is _E_PASS else r for r in rows]
                    break
            memo[key] = rows
        return rows  # type: ignore[no-any-return]

    def _pass_lookahead(self, gait: int, segments: list[Segment], i: int) -> tuple[int, float]:
        """Passing corner i+1 unbroken: the next segment's best end foot and the distance to it."""
        def make() -> tuple[int, float]:
            length = segments[i + 1].length
            best: tuple[float, int, float] | None = None
            for row in self._end_table(gait, segments, i + 1):
                if row[0] is _E_PASS:
                    continue
                extra = length - row[2]
                if extra < -1e-6:
                    continue
                extra = max(extra, 0.0)
                if best is None or row[5] < best[0]:
                    best = (row[5], row[4], extra)
            return (-1, 0.0) if best is None else (best[1], best[2])

        return self._cached(segments, (_E_PASS, gait, i), make)  # type: ignore[no-any-return]

    def _best_end(self, gait: int, starts: list[list], rows: list[EndRow],
                  resolve: Callable[[int], float] | None = None) -> tuple[float, int, int, Fit]:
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
        if len(starts) == 1 and starts[0][3]:  # one way in, exact (a start that points the way)
            st = starts[0]
            cost, e, fit = self._one_way_end(gait, st[0], st[1], rows, st[2])
            return cost, (-1 if e < 0 else 0), e, fit
        v = self._speed[gait]
        n = len(rows)
        if v <= 0 or not n:
            return math.inf, -1, -1, (1.0, 1.0, False)
        firsts = []
        for st in starts:
            if st[0] > FIT_WEIGHT * v:
                return self._best_end_heap(gait, starts, rows, resolve)
            firsts.append(st[2] + st[0] / v)
        keys = [row[5] - (row[2] + row[7]) / v for row in rows]
        least = min(keys)
        best, best_flat = math.inf, -1
        best_fit: Fit = (1.0, 1.0, False)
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
                    if first + keys[e] - 1e-6 > best or (remaining - row[2]) + row[7] < -1e-6:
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
                       ) -> tuple[float, int, int, Fit]:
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
                if distance + row[7] < -1e-6:
                    continue
                distance -= row[7]  # (a warped stop may take more room: the bound's least travel)
                d = distance / v if distance > 1e-9 else 0.0  # the travel bound, inline when <= 10 s
                heap.append((row[5] + (d if d <= FIT_WEIGHT else self._travel_bound(gait, distance)) + base, r * n + e))
        heapq.heapify(heap)
        best, best_flat = math.inf, -1
        best_fit: Fit = (1.0, 1.0, False)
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
                    if distance + rows[e2][7] >= -1e-6:
                        heap.append((rows[e2][5] + self._travel_bound(gait, max(distance - rows[e2][7], 0.0))
                                     + start[2], r * n + e2))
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

    def _one_way_end(self, gait: int, remaining: float, phase: float, rows: list[EndRow], base: float = 0.0,
                     ) -> tuple[float, int, Fit]:
        """``_best_end`` for one way in, exact, ``base`` spent before it (a moving character: 0; a
        start that points the way): the row of least bound first, then every row whose bound is not
        above the best cost in hand, as ``_best_end``'s two sweeps cost them. Returns (cost, row, fit),
        inf and -1 if nothing fits."""
        v = self._speed[gait]
        n = len(rows)
        if v <= 0 or not n:
            return math.inf, -1, (1.0, 1.0, False)
        if remaining > FIT_WEIGHT * v:
            c, _r, e, fit = self._best_end_heap(gait, [[remaining, phase, base, True]], rows)
            return c, e, fit
        first = base + remaining / v
        keys = [row[5] - (row[2] + row[7]) / v for row in rows]
        e0 = keys.index(min(keys))
        best, pick = math.inf, -1
        best_fit: Fit = (1.0, 1.0, False)
        end_cost = self._end_cost
        for e in range(-1, n):  # (-1: the row of least bound, first)
            if e < 0:
                e = e0
            elif e == e0 and pick >= 0:
                continue
            if first + keys[e] - 1e-6 > best:
                continue
            row = rows[e]
            if (remaining - row[2]) + row[7] < -1e-6:
                continue
            cost, fit = end_cost(gait, remaining, phase, row)
            cost += base
            if cost < best or (cost == best and e < pick):
                best, pick, best_fit = cost, e, fit
        return best, pick, best_fit

    # -- moving -----------------------------------------------------------------------------------
    def _moving_options(self, state: CharacterState, segments: list[Segment], i: int) -> list[_Candidate]:
        seg = segments[i]
        gait = state.state
        remaining = seg.length - state.offset
        rows = self._score_rows(gait, segments, i)
        rank, k, fit = self._one_way_end(gait, remaining, state.phase, rows)
        if self._slows[gait] and (k < 0 or _AFTER[rows[k][0]] is _STANDING) and i < len(segments) - 1 \
                and not (seg[4] & _NOT_ACROSS):  # (the batch driver asks ``slow_down`` on the same terms)
            slow = self._slow_down(state, segments, i, gait, remaining, rank)
            if slow is not None:
                return [slow]
        if k < 0:
            return []
        goal, clip, before, carry = rows[k][:4]
        cand = self._fill(state, seg, segments, i, gait, remaining, goal, clip, before, carry,
                          start_actions=[], start_cost=0.0, fit=fit)
        return [cand] if cand is not None else []

    def slow_down(self, state: CharacterState, segments: list[Segment], i: int, rank: float) -> SegmentPlan | None:
        """``SegmentPlanner.slow_down``: the batch driver's moving character (not in a traversal)
        whose own best end, of ``rank``, is a stop at corner i + 1 where the path goes on."""
        seg = segments[i]
        slow = self._slow_down(state, segments, i, state.state, seg.length - state.offset, rank)
        if slow is None:
            return None
        return SegmentPlan(i, slow.actions, slow.end, slow.goal, slow.warnings, slow.cost)  # type: ignore[arg-type]

    def _lead_cost(self, gait: int, distance: float, fit: Fit, clip: int, terms: list[Cost]) -> float:
        """The cost of a transfer of ``distance`` in ``gait`` at ``fit`` and the gait-change ``clip``
        after it (``_slow_ways``, ``_speed_tail``), its parts recorded in ``terms``."""
        s, p, ok = fit[0], fit[1], fit[2]
        travel = distance / (self._speed[gait] * s) if distance > 1e-9 else 0.0
        fitted = FIT_WEIGHT * (abs(s - 1) + abs(p - 1))
        cost = travel + fitted
        terms += [Cost(Term.TRAVEL, travel, distance), Cost(Term.FIT, fitted, abs(s - 1) + abs(p - 1))]
        if not ok:
            cost += FOOT_MISMATCH_COST
            terms.append(Cost(Term.WRONG_FOOT, FOOT_MISMATCH_COST))
        cost += self._dur[clip]
        terms.append(Cost(Term.GAIT_CHANGE, self._dur[clip]))
        return cost

    def _slow_ways(self, state: CharacterState, segments: list[Segment], i: int, gait: int, remaining: float,
                   terms: list[list[Cost]] | None = None,
                   ) -> list[tuple[float, float, int, EndRow, float, tuple[float, float, bool], Fit, float,
                                   tuple[int, float, tuple[float, float, bool], float, float] | None]]:
        """Every way a moving character can slow down before corner i + 1 (``EndKind.SLOW``): a
        clip into a slower gait the segment allows (``_slows``), then one of that gait's turning clips
        across the corner (``_turn_rows``: as its end table offers them). The slower gait's part is
        as short as lands its end's entry foot at speed scale 1 from the phase after the clip (a
        stride more where that does not fit); the transfer before the clip is fitted to land the
        clip's own entry foot.
        After a turning clip, the character speeds up again on the next segment where that ranks lower
        (``_speed_tail``). Each as (rank, cost, clip, the slower gait's row, the metres left for it,
        the fit before the clip, the slower gait's fit, the run-in before the clip, the speed-up or
        None); rank is the cost plus the slower gait's row's look-ahead (the speed-up's and the
        faster gait's instead, where it speeds up; and a wrong foot at the next segment's own best end
        where it is shorter than ``SHORT_AFTER_SLOW`` strides: ``_next_foot``), as ``_one_way_end``
        ranks a row; ``terms``, when
        given, gets each way's parts but the slower gait's end (the run-in, the clip, the speed-up)."""
        seg = segments[i]
        allowed, _fastest = self._allowed_and_fastest(seg[3])
        allowed_next = self._allowed_and_fastest(segments[i + 1][3])[0]
        alpha = wrap(segments[i + 1][6] - seg[6])
        room = self._corner_room(segments, i)
        out = []
        for c in self._slows[gait]:
            slower = self._dst[c]
            if slower not in allowed:
                continue
            ways = self._turn_rows(slower, segments, i, alpha, room, allowed_next)
            if not ways:
                continue
            space, phase = self._space[c], self._after_post[c]
            row2 = self._gait[slower]
            stride = row2[0] * row2[1]
            for way in ways:
                target = row2[6][way[4]] if way[4] >= 0 else phase
                # the slower gait's transfer before its end (and a passed corner's on to the next end clip)
                lead = (((target - phase) % 1.0) * stride - way[6]) % stride if stride > 0 else 0.0
                for w in (lead, lead + stride):  # (a stride more only where the least does not fit)
                    left = way[2] + w
                    run_in = remaining - space - left
                    if run_in < -1e-6:
                        break
                    run_in = max(run_in, 0.0)
                    cost2, fit2 = self._end_cost(slower, left, phase, way)
                    if cost2 == math.inf:
                        continue
                    fit1 = fit_one(self._gait[gait], run_in, state.phase, self._entry[c])
                    parts: list[Cost] = []
                    cost = self._lead_cost(gait, run_in, fit1, c, parts)
                    rank = cost + cost2
                    rest = max(segments[i + 1][5] - way[3], 0.0)
                    if rest < SHORT_AFTER_SLOW * stride:  # too short to re-time the feet: its end's foot counts
                        rank += self._next_foot(slower, segments, i + 1, rest, self._after_post[way[1]])
                    tail_parts: list[Cost] = []
                    tail = self._speed_tail(slower, way, segments, i, tail_parts)
                    if tail is not None:  # sped up again after the corner: its look-ahead instead of the walk's
                        rest = max(segments[i + 1][5] - way[3], 0.0)
                        sped = (cost + (cost2 - rest / max(self._speed[slower], 1e-6))) + tail[3] + tail[4]
                        if sped < rank:
                            rank = sped
                        else:
                            tail, tail_parts = None, []
                    out.append((rank, cost, c, way, left, fit1, fit2, run_in, tail))
                    if terms is not None:
                        terms.append(parts + tail_parts)
                    break
        return out

    def turn_foot(self, to: int, segments: list[Segment], i: int, rest: float, c: int) -> float:
        """``TURN_FOOT_COST`` where turning clip ``c`` across corner i + 1 leaves ``rest`` metres of
        the next segment in gait ``to``, that segment ends in a stop for certain (it ends the path or
        at a stop flag, or the one after it does and is shorter than any stop a gait that corner could
        be passed or turned into has: ``EndTable.lowering``) and no stop
        from the clip's exit phase over those metres lands its entry foot (``stop_foot_grid``, fewer
        than ``SHORT_AFTER_SLOW`` strides: too short to re-time the feet); else 0 (issue 17: a stop
        straight after a turning clip whose exit foot is not the stop's). Both drivers add it last to
        the clip's fixed cost."""
        n = len(segments)
        if i + 2 > n:
            return 0.0
        if i + 2 < n and _STOP_FLAGS.isdisjoint(segments[i + 1][4]):  # the next segment goes on ...
            after = segments[i + 2]
            if "jump" in segments[i + 1][4] or (i + 3 < n and _STOP_FLAGS.isdisjoint(after[4])):
                return 0.0  # ... and may end otherwise than in a stop
            least = self._min_stop[to]  # (a corner passed or turned in the gait: its own stops)
            lowering = self._ends.lowering[to]
            if lowering:
                alpha = wrap(after[6] - segments[i + 1][6])
                for turn, room in lowering:
                    if abs((turn - alpha + 180.0) % 360.0 - 180.0) <= self._turn_warp and room < least:
                        least = room
            if not after[5] + 1e-6 < least:
                return 0.0  # the one after it ends the path, but some way through that corner fits it
        grid = self.stop_foot_grid(to, self._after_post[c])
        k = int(rest / FOOT_GRID_M)
        return TURN_FOOT_COST if k < len(grid) and grid[k] else 0.0

    def stop_foot_grids(self) -> dict[int, tuple[bool, ...]]:
        """``stop_foot_grid`` of every turning clip (into its gait, from its exit phase), worked out
        now: what a runtime asks before its first frame (left to ``turn_foot``'s first question, a
        grid took 13-18 ms inside one frame of a crowd planned one request at a time)."""
        return {c: self.stop_foot_grid(to, float(self._after_post[c]))
                for posts in self._turn_posts for c, to, *_ in posts}

    def stop_foot_grid(self, gait: int, phase: float) -> tuple[bool, ...]:
        """Per ``FOOT_GRID_M`` of a segment that ends the path, from 0 to ``SHORT_AFTER_SLOW`` strides of
        ``gait``: whether its best stop over that many metres from ``phase`` (``_one_way_end`` over the
        gait's stops) lands the wrong foot. Worked out once per compiled set (shared by its planners)."""
        memo = _FOOT_GRIDS.get(id(self.core.t))
        if memo is None or memo[0]() is not self.core.t:
            memo = _FOOT_GRIDS[id(self.core.t)] = (weakref.ref(self.core.t), {})
        grids = memo[1]
        key = (gait, phase)
        grid = grids.get(key)
        if grid is None:
            row = self._gait[gait]
            steps = int(SHORT_AFTER_SLOW * (row[0] * row[1]) / FOOT_GRID_M) + 1
            rows = self._final_stop_rows[gait]
            out = []
            for k in range(steps):
                _cost, e, fit = self._one_way_end(gait, k * FOOT_GRID_M, phase, rows)
                out.append(e >= 0 and not fit[2])
            grid = grids[key] = tuple(out)
        return grid  # type: ignore[no-any-return]

    def _next_foot(self, gait: int, segments: list[Segment], i: int, remaining: float, phase: float) -> float:
        """``FOOT_MISMATCH_COST`` where segment i's best end in ``gait`` over ``remaining`` metres from
        ``phase`` (``_one_way_end`` over its end table) lands the wrong foot, inf where none fits, else
        0: a slow-down's look-ahead where its turning clip leaves a next segment too short to re-time
        the feet."""
        rows = self._score_rows(gait, segments, i)
        _cost, k, fit = self._one_way_end(gait, remaining, phase, rows)
        return math.inf if k < 0 else 0.0 if fit[2] else FOOT_MISMATCH_COST

    def _speed_tail(self, slower: int, way: EndRow, segments: list[Segment], i: int, parts: list[Cost],
                    ) -> tuple[int, float, tuple[float, float, bool], float, float] | None:
        """After a slow-down's turning clip across corner i + 1 (``way``), the clip back into the faster
        gait (``PlanTables.fasters``) on the next segment as soon as its entry foot is down at speed
        scale 1, where that gait is allowed and can still finish the segment: (clip, metres of the
        slower gait before it, that transfer's fit, its cost with the clip's, the look-ahead of the rest
        of the segment in the faster gait); None where none fits. Its parts are added to ``parts``."""
        if _AFTER[way[0]] is not _CLIP_GAIT or i + 1 >= len(segments):
            return None
        nxt = segments[i + 1]
        allowed = self._allowed_and_fastest(nxt[3])[0]
        row = self._gait[slower]
        stride = row[0] * row[1]
        phase = self._after_post[way[1]]
        for u in self._fasters[slower]:
            faster = self._dst[u]
            foot = self._entry[u]
            if faster not in allowed:
                continue
            lead = ((row[6][foot] - phase) % 1.0) * stride if foot >= 0 and stride > 0 else 0.0
            offset = way[3] + lead + self._space[u]
            if not (self._min_stop[faster] <= (nxt[5] - offset) + 1e-6
                    or self._can_finish(faster, segments, i + 1, offset, 1)):
                continue
            fit = fit_one(row, lead, phase, foot)
            cost = self._lead_cost(slower, lead, fit, u, parts)
            return u, lead, fit, cost, max(nxt[5] - offset, 0.0) / max(self._speed[faster], 1e-6)
        return None

    def _slow_down(self, state: CharacterState, segments: list[Segment], i: int, gait: int, remaining: float,
                   rank: float) -> _Candidate | None:
        """Slow down before corner i + 1 instead of stopping there (``_slow_ways``' cheapest, the
        first of equals), when its rank is below ``rank`` (the stop's); None otherwise."""
        best = None
        for option in self._slow_ways(state, segments, i, gait, remaining):
            if option[0] < rank and (best is None or option[0] < best[0]):
                best = option
        if best is None:
            return None
        _rank, cost, c, way, left, fit1, fit2, run_in, tail = best
        seg = segments[i]
        s, p, ok = fit1
        at = seg.length - remaining
        pos = (seg.start[0] + seg.ux * at, seg.start[1] + seg.uy * at)
        actions: list[Action] = []
        warnings: list[str] = []
        if not ok:
            warnings.append(wrong_foot_warning(self.core, seg.index, c, gait))
        v = self._speed[gait]
        if run_in > 1e-9:
            end_pos = (pos[0] + seg.ux * run_in, pos[1] + seg.uy * run_in)
            actions.append(transfer_action(self.core, gait, pos, end_pos, seg.heading, at, s, p, run_in / (v * s),
                                           run_in, seg.index))
            pos = end_pos
        space = self._space[c]  # (the clip starts on its entry foot: the phase after it is the clip's own)
        out = (pos[0] + seg.ux * space, pos[1] + seg.uy * space)
        actions.append(end_action(self.core, _E_SLOW, c, pos, out, seg.heading, seg.heading, at + run_in, p,
                                  seg.index))
        slower = self._dst[c]
        state2 = CharacterState(slower, out, seg.heading, seg.heading, True, self._after_post[c], seg.length - left)
        cand = self._fill(state2, seg, segments, i, slower, left, way[0], way[1], way[2], way[3],
                          start_actions=actions, start_cost=cost, fit=fit2)
        if cand is None:
            return None
        cand.goal = _E_SLOW
        cand.warnings = warnings + cand.warnings
        if tail is not None:  # the clip back into the faster gait on the next segment
            assert cand.end is not None
            u, lead, fit3, tail_cost, _ahead = tail
            nxt = segments[i + 1]
            s3, p3, ok3 = fit3
            at2 = cand.end.offset
            pos = cand.end.position
            if not ok3:
                cand.warnings.append(wrong_foot_warning(self.core, seg.index, u, slower))
            if lead > 1e-9:
                end_pos = (pos[0] + nxt.ux * lead, pos[1] + nxt.uy * lead)
                cand.actions.append(transfer_action(self.core, slower, pos, end_pos, nxt.heading, seg.length + at2, s3,
                                                    p3, lead / (self._speed[slower] * s3), lead, seg.index))
                pos = end_pos
            out = (pos[0] + nxt.ux * self._space[u], pos[1] + nxt.uy * self._space[u])
            cand.actions.append(Action(_A_POSTTRANSFER, self.names[u], pos, out, nxt.heading, nxt.heading,
                                       seg.length + at2 + lead, 1.0, p3, self._dur[u], seg.index,
                                       f"speed up to {self.state_names[self._dst[u]]}", FEET[self._entry[u]]))
            cand.end = CharacterState(self._dst[u], out, nxt.heading, nxt.heading, True, self._after_post[u],
                                      at2 + lead + self._space[u])
            cand.cost += tail_cost
        return cand

    def _fill(self, state: CharacterState, seg: Segment, segments: list[Segment], i: int, gait: int,
              remaining: float, goal: EndKind, clip: int, before: float, carry: float,
              start_actions: list[Action], start_cost: float,
              fit: Fit | None = None) -> _Candidate | None:
        """Transfer then end clip over what is left of the segment; None if it does not fit.
        ``fit`` is the transfer's (speed scale, rate, foot lands) when already computed (a warped
        stop's with its shift: ``_end_cost``).
        ``_fill_cost`` is its cost without the actions (kept in step with it: tested). What it makes
        follows the end kind's ``After`` (ends.py). Its actions are appended to ``start_actions``."""
        after = _AFTER[goal]
        shift = fit[3] if fit is not None and len(fit) > 3 else 0.0
        if shift != 0.0:
            before = before + shift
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
        actions = start_actions
        cost = start_cost
        warnings: list[str] = []
        if fit is None:
            foot_wanted = self._entry[clip] if clip >= 0 else -1
            fit_distance = distance
            if after is _SAME_GAIT:  # aim the feet at the next segment's end clip, which follows unbroken
                foot_wanted, extra = self._pass_lookahead(gait, segments, i)
                fit_distance = distance + extra
            fit = fit_one(self._gait[gait], fit_distance, state.phase, foot_wanted)
        s, p, ok = fit[0], fit[1], fit[2]
        if not ok:
            cost += FOOT_MISMATCH_COST
            warnings.append(wrong_foot_warning(self.core, seg.index, clip, gait))
        v = self._speed[gait]
        if distance > 1e-9:
            end_pos = (pos[0] + ux * distance, pos[1] + uy * distance)
            duration = distance / (v * s)
            actions.append(transfer_action(self.core, gait, pos, end_pos, heading, at, s, p, duration, distance,
                                           seg.index, after is _SAME_GAIT))
            cost += duration + FIT_WEIGHT * (abs(s - 1) + abs(p - 1))
            pos = end_pos
        row = self._gait[gait]
        phase = phase_after(state.phase, distance, v, self._cycle[gait], s, p, row[7], row[2], row[3], row[4],
                            row[5]) if distance > 0 else state.phase
        trigger = length - before
        if after is _SAME_GAIT:
            nxt = segments[i + 1]
            h = nxt.heading
            end = state_of((gait, seg.end, h, h, True, phase, 0.0))
            return _Candidate(cost, actions, end, goal, warnings)
        duration = self._dur[clip]
        if after is _STANDING:
            then_len = self._then_len[clip]
            seg_end = seg.end
            stop_end = (seg_end[0] + ux * -then_len, seg_end[1] + uy * -then_len)
            space = self._space[clip]
            actions.append(end_action(self.core, goal, clip, pos, stop_end, heading, wrap(heading + self._turn[clip]),
                                      trigger, p, seg.index, stretch=(space + shift) / space if shift else 1.0))
            cost += duration + (NOT_FINAL_COST if not self._final[clip] else 0.0)
            if shift:
                cost += STOP_WARP_WEIGHT * (abs(shift) / space)
            stance = self._dst[clip]
            if i < len(segments) - 1 and _STOP_FLAGS.isdisjoint(seg.end_flags):
                cost += STOP_COST
            f = self._then_first[clip]
            if f >= 0:  # a not-final stop: play what must follow, ending on the end point
                end = state_of((stance, stop_end, heading, heading, False, 0.0, length - then_len))
                actions.append(direct_action(self.core, f, end, seg.index, length - then_len, _A_DIRECT,
                                             "then"))
                cost += self._dur[f]
                followed = after_direct(self.core, f, end)
                end = state_of((followed.state, seg_end, followed.facing, followed.heading, False, 0.0, 0.0))
            else:
                end = state_of((stance, seg_end, heading, heading, False, 0.0, 0.0))
            return _Candidate(cost, actions, end, goal, warnings)
        if after is _TRAVERSAL:
            to = self._dst[clip]
            actions.append(end_action(self.core, goal, clip, pos, seg.end, heading, heading, trigger, p, seg.index))
            cost += duration
            h = segments[i + 1].heading
            end = state_of((to, seg.end, h, h, True, 0.0, 0.0))
            return _Candidate(cost, actions, end, goal, warnings)
        # A turning clip across the corner: half before it, half into the next segment.
        nxt = segments[i + 1]
        h = nxt.heading
        to = self._dst[clip]
        out_pos = (seg.end[0] + nxt.ux * carry, seg.end[1] + nxt.uy * carry)
        turn = self._turn[clip]
        warp = wrap(wrap(h - heading) - turn)
        # the clip warped by own, the loop after it steering the rest
        own, _steered = steer_split(warp, steer_allowance(max(nxt.length - carry, 0.0), self._steer_per_m[to]))
        actions.append(end_action(self.core, goal, clip, pos, out_pos, heading, h, trigger, p, seg.index, own))
        cost += duration + TURN_WARP_COST_PER_DEG * abs(warp)
        end = state_of((to, out_pos, h, h, True, self._after_post[clip], carry))
        return _Candidate(cost, actions, end, goal, warnings)

    def _fill_cost(self, segments: list[Segment], i: int, gait: int, remaining: float, goal: EndKind, clip: int,
                   before: float, start_cost: float, fit: Fit, terms: list[Cost] | None = None) -> float:
        """The cost ``_fill`` gives, computed the same way, without making its actions. ``terms``,
        when given, gets each part after ``start_cost`` as it is added (``terms.Cost``; ``explain``)."""
        after = _AFTER[goal]
        s, p, ok = fit[0], fit[1], fit[2]
        shift = fit[3] if len(fit) > 3 else 0.0
        distance = max(remaining - (before + shift if shift != 0.0 else before), 0.0)
        cost = start_cost
        if not ok:
            cost += FOOT_MISMATCH_COST
            if terms is not None:
                terms.append(Cost(Term.WRONG_FOOT, FOOT_MISMATCH_COST))
        if distance > 1e-9:
            travel, fitted = distance / (self._speed[gait] * s), FIT_WEIGHT * (abs(s - 1) + abs(p - 1))
            cost += travel + fitted
            if terms is not None:
                terms += [Cost(Term.TRAVEL, travel, distance), Cost(Term.FIT, fitted, abs(s - 1) + abs(p - 1))]
        if after is _SAME_GAIT:
            return cost
        duration = self._dur[clip]
        if terms is not None:
            terms.append(Cost(Term.END_CLIP, duration))
        if after is _STANDING:
            not_final = NOT_FINAL_COST if not self._final[clip] else 0.0
            cost += duration + not_final
            if terms is not None and not_final:
                terms.append(Cost(Term.NOT_FINAL, not_final))
            if shift:
                stretched = STOP_WARP_WEIGHT * (abs(shift) / self._space[clip])
                cost += stretched
                if terms is not None:
                    terms.append(Cost(Term.STOP_WARP, stretched, abs(shift) / self._space[clip]))
            if i < len(segments) - 1 and _STOP_FLAGS.isdisjoint(segments[i].end_flags):
                cost += STOP_COST
                if terms is not None:
                    terms.append(Cost(Term.STOP_GOES_ON, STOP_COST))
            f = self._then_first[clip]
            if f >= 0:
                cost += self._dur[f]
                if terms is not None:
                    terms.append(Cost(Term.FOLLOW_UP, self._dur[f]))
            return cost
        if after is _TRAVERSAL:
            return cost + duration
        nxt = segments[i + 1]
        warp = wrap(wrap(nxt.heading - segments[i].heading) - self._turn[clip])
        warped = TURN_WARP_COST_PER_DEG * abs(warp)
        if terms is not None:  # the clip's own warp and what the loop after it steers, at one price a degree
            allow = steer_allowance(max(nxt.length - self._space[clip] / 2.0, 0.0), self._steer_per_m[self._dst[clip]])
            own, steered = steer_split(warp, allow)
            terms.append(Cost(Term.TURN_WARP, TURN_WARP_COST_PER_DEG * abs(own), abs(own)))
            if steered:
                terms.append(Cost(Term.TURN_STEER, TURN_WARP_COST_PER_DEG * abs(steered), abs(steered)))
        return cost + (duration + warped)

    def _traverse(self, state: CharacterState, seg: Segment, actions: list[Action]) -> CharacterState:
        """Play a traversal over its fixed distance, then land (into a gait, or stopping)."""
        gait = state.state
        distance = float(self.t.states["distance"][gait])
        heading = seg.heading
        pos = along(seg.start, heading, state.offset)
        end_pos = along(pos, heading, distance)
        v = float(self.speed[gait])
        actions.append(Action(_A_TRANSFER, self._loop_names[gait], pos, end_pos, heading, heading, state.offset,
                              1.0,
                              1.0, distance / v if v > 0 else 0.0, seg.index, note="traversal"))
        landings = [int(c) for c in self.clips_from(gait, ClipKind.POSTTRANSFER)]
        moving = [c for c in landings if self.state_kind[self.dst[c]] == StateKind.TRANSFER]
        clip = (moving or landings)[0]
        land_end = along(end_pos, heading, float(self.space[clip]))
        foot = ("left", "right")[int(self.entry[clip])] if self.entry[clip] >= 0 else None
        actions.append(Action(_A_POSTTRANSFER, self.names[clip], end_pos, land_end, heading, heading,
                              state.offset + distance, 1.0, 1.0, float(self.duration[clip]), seg.index, foot=foot,
                              note="landing"))
        to = int(self.dst[clip])
        offset = state.offset + distance + float(self.space[clip])
        return CharacterState(to, land_end, heading, heading, bool(self.state_kind[to] == StateKind.TRANSFER),
                              self.core.phase_after_post(clip), offset)

    def _emergency_stop(self, state: CharacterState, seg: Segment) -> _Candidate:
        stops = [int(c) for c in self.clips_from(state.state, ClipKind.POSTTRANSFER)
                 if self.state_kind[self.dst[c]] == StateKind.STANCE]
        if not stops:
            raise PlanningError(f"{self.state_names[state.state]} has no stop")
        clip = min(stops, key=lambda c: float(self.space[c]))
        remaining = seg.length - state.offset
        pos = along(seg.start, seg.heading, state.offset)
        foot = ("left", "right")[int(self.entry[clip])] if self.entry[clip] >= 0 else None
        action = Action(_A_POSTTRANSFER, self.names[clip], pos, seg.end, seg.heading, seg.heading,
                        state.offset, 1.0, 1.0, float(self.duration[clip]), seg.index, foot=foot, note="squeezed stop",
                        end_kind=_E_STOP, step_stretch=max(remaining, 0.0) / float(self.space[clip]))
        end = CharacterState(int(self.dst[clip]), seg.end, seg.heading, seg.heading, False)
        return _Candidate(SQUEEZED_STOP_COST, [action], end, _E_STOP,
                          [f"segment {seg.index}: only {remaining:.2f} m left to stop from "
                           f"{self.state_names[state.state]} ({self.names[clip]} needs {self.space[clip]:g} m)"])

    # -- idle -------------------------------------------------------------------------------------
    def _idle_options(self, state: CharacterState, segments: list[Segment], i: int, depth: int,
                      visited: frozenset[int] = frozenset()) -> list[_Candidate]:
        seg = segments[i]
        stance = state.state
        remaining = seg.length - state.offset
        out: list[_Candidate] = []
        goes_on = i < len(segments) - 1 and _STOP_FLAGS.isdisjoint(seg.end_flags)
        direct = self._direct_option(state, seg, goes_on)
        if direct is not None:
            out.append(direct)
        if remaining < 1e-6:
            out.append(self._turn_only(state, seg))
            return out
        gaits, ways, without, unasked = self._ways_from(stance, seg[3])
        # Branch and bound over the gaits: the gait with the least lower bound is costed first, and
        # a gait whose bound is above the best cost in hand cannot win (nor tie), so it is skipped.
        # (The bound: the quickest start, the least travel over what is left after the widest start
        # and the longest end clip, and, when the segment must end stopped, the quickest stop.)
        stops_only = not goes_on
        speed, longest_end, quickest_stop = self._speed, self._longest_end, self._quickest_stop
        bounds = []
        for k, gait, clips, quickest, widest in ways:
            distance = remaining - widest - longest_end[gait]
            d = distance / speed[gait] if distance > 1e-9 else 0.0
            travel = d if d <= FIT_WEIGHT else self._travel_bound(gait, distance)
            bounds.append((quickest + travel + (quickest_stop[gait] if stops_only else 0.0), k, gait, clips))
        if len(bounds) > 1:
            bounds.sort()
        best = direct.cost if direct is not None else math.inf
        found: dict[int, _Candidate] = {}
        first = True  # the gait of least bound: its start is built at once (it is chosen nine times in ten)
        for bound, _k, gait, clips in bounds:
            if bound - 1e-9 > best:
                break
            for cand in self._start_options(state, segments, i, gait, clips, first):
                found[gait] = cand
                if cand.cost < best:
                    best = cand.cost
            first = False
        if len(found) == 1 and not out:
            out = list(found.values())
        else:
            out += [found[gait] for gait in gaits if gait in found]
        if goes_on and remaining < self._across_reach[stance]:
            across = self._across_options(state, segments, i, ways)
            if across:
                out += across
                best = min(best, min(c.cost for c in across))
        later = without if depth < 2 else ()
        least = best  # the least cost in ``out`` (when it holds any)
        for gait in later:
            # Branch and bound: the stance change plus covering the rest at the gait's top speed is a
            # lower bound of anything that route gives; skip it when something cheaper is in hand.
            bound = self._route_time[stance][gait] + remaining / self._top_speed[gait]
            if out and bound >= least:
                continue
            routed = self._via_route(state, segments, i, gait, depth, visited | {stance}, unasked)
            if routed:
                out += routed
                least = min(least, min(c.cost for c in routed))
        return out

    def _across_options(self, state: CharacterState, segments: list[Segment], i: int, ways: list[tuple],
                        ledger: list[tuple[int, int, list[Cost]]] | None = None) -> list[_Candidate]:
        """A standing character on a segment shorter than every start into a gait: each such start,
        within its correction of the next segment's heading, played along a straight line from where
        the character stands to the point on the next segment its space reaches, across the corner
        (at most ``ACROSS_START_DEG``; the line's deepest point inside the corner within the corner's
        room, so only where the path's room is known: ``plan(room=...)``, a route on a level), from
        which the next segment can be finished in the gait. It ends the segment moving, that
        far into the next one (``EndKind.PASS``: the corner passed in the start). ``ledger``, when
        given, gets each candidate's (gait, start clip, cost terms) (``explain``)."""
        seg = segments[i]
        if i >= len(segments) - 1 or not _NOT_ACROSS.isdisjoint(seg[4]):
            return []
        remaining = seg[5] - state[6]
        nxt = segments[i + 1]
        alpha = wrap(nxt[6] - seg[6])
        if abs(alpha) > ACROSS_START_DEG:
            return []
        rooms = self._memo(segments).get(("room",))
        if rooms is None:
            return []  # (a path given without its corners' room: no corner is cut by a start)
        room: float = rooms[i + 1]  # type: ignore[index]
        allowed, _fastest = self._allowed_and_fastest(nxt[3])
        rad = math.radians(alpha)
        ca, sa = math.cos(rad), abs(math.sin(rad))
        facing0 = state[2]
        heading = nxt[6]
        need = wrap(heading - facing0)
        space, dirs = self._space, self._dir
        out: list[_Candidate] = []
        for _k, gait, clips, _quickest, _widest in ways:
            if gait not in allowed or min(space[c] for c in clips) <= remaining + 1e-6:
                continue  # (a start fits the segment: the segment's own options start there)
            for clip in clips:
                s = space[clip]
                carry = math.sqrt(s * s - (remaining * sa) ** 2) - remaining * ca
                if carry > nxt[5] + 1e-6 or remaining * carry * sa / s > room:
                    continue
                if not (self._min_stop[gait] <= (nxt[5] - carry) + 1e-6
                        or self._can_finish(gait, segments, i + 1, carry, 1)):
                    continue
                miss = abs((dirs[clip] - need + 180.0) % 360.0 - 180.0)
                if miss > self._cap:
                    continue  # (no turn in place first: a start that points the way or none)
                terms: list[Cost] | None = [] if ledger is not None else None
                base, _turns = self._start_base(state[0], facing0, heading, clip, miss, terms)
                if base == math.inf:
                    continue
                if ledger is not None and terms is not None:
                    ledger.append((gait, clip, terms))

                def make(gait: int = gait, clip: int = clip, carry: float = carry, base: float = base) -> _Candidate:
                    offset = state[6]
                    pos = (seg[1][0] + seg[7] * offset, seg[1][1] + seg[8] * offset)
                    end = (seg[2][0] + nxt[7] * carry, seg[2][1] + nxt[8] * carry)
                    correction = wrap(heading - facing0 - dirs[clip])
                    actions = [start_action(self.core, clip, pos, end, facing0, heading, offset, correction, seg[0])]
                    moving = CharacterState(gait, end, heading, heading, True, self._after_start[clip], carry)
                    return _Candidate(base, actions, moving, _E_PASS, [])

                out.append(_Candidate(base, [], None, _E_PASS, [], make))
        return out

    def _ways_from(self, stance: int, flags: frozenset[str]) -> tuple[list[int], list[tuple], list[int], float]:
        """For a standing character in ``stance`` on a segment with ``flags``: the gaits allowed;
        those it has starts into, as (place among the gaits, gait, its starts, the quickest start's
        duration, the widest start's space); those it has none into; and what changing stance costs
        unasked (``UNASKED_STANCE_COST`` when a start into an allowed gait exists, else 0). Worked
        out once per (stance, flags)."""
        key = (stance, flags)
        got = self._ways.get(key)
        if got is None:
            gaits = self.allowed_gaits(flags)
            starts = self._starts
            ways = [(k, g, starts[(stance, g)]) + self._start_costs[(stance, g)] for k, g in enumerate(gaits)
                    if (stance, g) in starts]
            without = [g for g in gaits if (stance, g) not in starts]
            got = self._ways[key] = (gaits, ways, without, UNASKED_STANCE_COST if ways else 0.0)
        return got

    def _start_options(self, state: CharacterState, segments: list[Segment], i: int, gait: int,
                       starts: Sequence[int], build: bool = False) -> list[_Candidate]:
        """The best start into ``gait`` (turning to face first if need be) and its best end, costed;
        its actions are built only if it is chosen (``_Candidate.make``), or at once when ``build``
        (the first gait costed from a stance, which wins in nine calls of ten on den312d paths: its
        cost is then ``_fill``'s, the same as ``_fill_cost``'s, tested)."""
        seg = segments[i]
        heading = seg[6]
        facing0 = state[2]
        need = wrap(heading - facing0)
        dirs = self._dir
        # A set whose starts and turns are coarse (it says so with its fail-safe tolerance) gets
        # steered further; past that, a larger correction still beats stepping the whole way.
        cap = self._cap
        # How far each start is from the direction needed; the three nearest are tried (the first
        # of equals first). A start within its correction covers the direction: no turn in place
        # before another, so only those within it are tried then (the nearest three's first ones).
        miss = [abs((dirs[c] - need + 180.0) % 360.0 - 180.0) for c in starts]
        within = [k for k, m in enumerate(miss) if m <= cap]
        covered = bool(within)
        if len(within) == 1:
            nearest = within
        else:
            nearest = sorted(within or range(len(starts)), key=miss.__getitem__)[:3]
        rows = self._score_rows(gait, segments, i)
        if not rows:
            return []
        remaining = seg[5] - state[6]
        # The ways in costed: [remaining, phase after, cost so far (a lower bound when not exact),
        # exact], for the nearest starts that can be used, in their order (ties go to the first).
        table: list[list] = []
        clips: list[int] = []
        misses: list[float] = []
        space, after_start, dur = self._space, self._after_start, self._dur
        least_turn = -1.0
        for k in nearest:
            clip = starts[k]
            m = miss[k]
            if m <= cap:  # no turn in place within the cap: its exact cost at once
                bound = self._start_base(state[0], facing0, heading, clip, m)[0]
                if bound == math.inf:
                    continue
                table.append([remaining - space[clip], after_start[clip], bound, True])
            elif covered:
                continue  # (a start within its correction covers the way: not this one)
            else:  # a turn in place first, maybe: cost it only if it could win
                if least_turn < 0.0:
                    least_turn = EXTRA_COST + self._least_turn(state[0])
                bound = dur[clip] + min(CORRECTION_COST_PER_DEG * m + OVER_CAP_COST_PER_DEG * (m - cap),
                                        least_turn) - 1e-6
                table.append([remaining - space[clip], after_start[clip], bound, False])
            clips.append(clip)
            misses.append(m)
        if not table:
            return []
        turns: list[list[int]] = [[], [], []]  # (at most three ways in)
        resolve: Callable[[int], float] | None = None  # (covered: every way in is exact already)
        if not covered:
            def base_of(r: int) -> float:
                """The exact cost of start r before its transfer (inf when it cannot be used)."""
                base, turns[r] = self._start_base(state[0], facing0, heading, clips[r], misses[r])
                return base

            resolve = base_of

        total, r, e, fit = self._best_end(gait, table, rows, resolve)
        if r < 0:
            return []
        clip, base = clips[r], table[r][2]
        goal, end_clip, before, carry = rows[e][:4]
        s_pre = space[clip]

        def make() -> _Candidate:
            offset = state[6]
            pos = (seg[1][0] + seg[7] * offset, seg[1][1] + seg[8] * offset)
            facing = facing0
            actions: list[Action] = []
            if turns[r]:
                s = CharacterState(state[0], pos, facing, state[3], state[4], state[5], offset)
                for t in turns[r]:
                    actions.append(direct_action(self.core, t, s, seg[0], offset, _A_EXTRA))
                    s = after_direct(self.core, t, s)
                facing = s[2]
            correction = wrap(heading - facing - dirs[clip])
            start_end = (pos[0] + seg[7] * s_pre, pos[1] + seg[8] * s_pre)
            actions.append(start_action(self.core, clip, pos, start_end, facing, heading, offset, correction, seg[0]))
            moving = state_of((gait, start_end, heading, heading, True, after_start[clip], offset + s_pre))
            cand = self._fill(moving, seg, segments, i, gait, remaining - s_pre, goal, end_clip, before, carry,
                              actions, base, fit)
            assert cand is not None  # it fitted when costed
            return cand

        if build:
            return [make()]
        cost = self._fill_cost(segments, i, gait, remaining - s_pre, goal, end_clip, before, base, fit)
        return [_Candidate(cost, [], None, goal, [], make)]

    def _start_base(self, stance: int, facing: float, heading: float, clip: int, miss: float,
                    terms: list[Cost] | None = None) -> tuple[float, list[int]]:
        """The exact cost of start ``clip`` from ``stance`` facing ``facing`` onto ``heading``, before
        its transfer (inf when it cannot be used; a turn in place first when it misses by more than
        the cap), and the turns in place. ``terms``, when given, gets the parts (``terms.Cost``)."""
        cap = self._cap
        turns: list[int] = []
        extra_cost = turned = each = 0.0
        if miss > cap:
            found = self._turn_to(stance, wrap(heading - self._dir[clip] - facing))
            if found:
                turns = found
                facing = wrap(facing + _total(self._turn, found))
                turned, each = _total(self._dur, found), EXTRA_COST * len(found)
                extra_cost = turned + each
        correction = abs(wrap(heading - facing - self._dir[clip]))
        if correction > 90.0:
            return math.inf, turns
        corrected = CORRECTION_COST_PER_DEG * correction
        over = OVER_CAP_COST_PER_DEG * (correction - cap) if correction > cap else 0.0
        if terms is not None:
            if turns:
                terms += [Cost(Term.TURN_IN_PLACE, turned), Cost(Term.TURNS_IN_PLACE, each, len(turns))]
            terms += [Cost(Term.START_CLIP, self._dur[clip]), Cost(Term.START_CORRECTION, corrected, correction)]
            if over:
                terms.append(Cost(Term.OVER_CAP, over, correction - cap))
        return extra_cost + self._dur[clip] + corrected + over, turns

    def _via_route(self, state: CharacterState, segments: list[Segment], i: int, gait: int,
                   depth: int, visited: frozenset[int], unasked: float = 0.0) -> list[_Candidate]:
        """No start from this stance into ``gait``: change stance along the best route first (at
        ``unasked`` more where nothing asks for the change: ``UNASKED_STANCE_COST``)."""
        first = self._route_first(state, gait, visited)
        if first < 0:
            return []
        seg = segments[i]
        action = direct_action(self.core, first, state, seg.index, state.offset, _A_STANCE)
        after = after_direct(self.core, first, state)
        out = []
        for option in self._idle_options(after, segments, i, depth + 1, visited):
            cand = option.built()
            cand.actions.insert(0, action)
            cand.cost += float(self.duration[first])
            cand.cost += unasked
            out.append(cand)
        return out

    def _route_first(self, state: CharacterState, gait: int, visited: frozenset[int]) -> int:
        """The stance change ``_via_route`` plays first toward ``gait`` (-1: none it may take)."""
        first = int(self.t.route_next["time"][state.state, gait])
        if first < 0 or self.kind[first] not in (ClipKind.STANCE, ClipKind.DIRECT) \
                or self.state_kind[self.dst[first]] != StateKind.STANCE \
                or int(self.dst[first]) in visited:
            return -1
        return first

    def _direct_option(self, state: CharacterState, seg: Segment, goes_on: bool = False,
                       terms: list[Cost] | None = None) -> _Candidate | None:
        """One direct transition (a step) covering the rest of the segment, if one is close.
        ``terms``, when given, gets the parts of its cost (``terms.Cost``)."""
        length = seg.length
        remaining = length - state.offset
        if remaining < 1e-6:
            return None
        steps = self._steps[state.state]
        if not steps or remaining > self._step_reach[state.state]:
            return None  # no step (or none that can be stretched this far)
        if not self.core.step_allowed(state.state, seg.flags):
            return None  # the segment asks for another stance
        need = wrap(seg.heading - state.facing)
        best, pick = math.inf, -1
        parts: tuple[float, ...] = ()
        for k, (_clip, step, angle, duration) in enumerate(steps):
            if step <= 1e-6:
                continue
            miss = abs((angle - need + 180.0) % 360.0 - 180.0)
            warp = abs(remaining / step - 1.0)
            if miss <= DIRECT_ANGLE_DEG and warp <= DIRECT_WARP:
                stretch, aim = STEP_WARP_WEIGHT * warp, CORRECTION_COST_PER_DEG * miss
                cost = duration + stretch + aim
                if cost < best:
                    best, pick, parts = cost, k, (0.0, 0.0, duration, stretch, warp, aim, miss)
        turns: list[int] = []
        if pick < 0:  # no step points the right way: turn in place first (``_turned_step``)
            turned = self._turned_step(state, steps, need, remaining)
            if turned is None:
                return None
            best, pick, turns, parts = turned
        if terms is not None:
            if turns:
                terms += [Cost(Term.TURN_IN_PLACE, parts[0]), Cost(Term.TURNS_IN_PLACE, parts[1], len(turns))]
            terms += [Cost(Term.STEP_CLIP, parts[2]), Cost(Term.STEP_STRETCH, parts[3], parts[4]),
                      Cost(Term.STEP_DIRECTION, parts[5], parts[6])]
            if goes_on:
                terms.append(Cost(Term.STOP_GOES_ON, STOP_COST))
        clip, step = steps[pick][0], steps[pick][1]
        pos = (seg.start[0] + seg.ux * state.offset, seg.start[1] + seg.uy * state.offset)
        actions = []
        s = state._replace(position=pos)
        for t in turns:
            actions.append(direct_action(self.core, t, s, seg.index, state.offset, _A_EXTRA))
            s = after_direct(self.core, t, s)
        actions.append(step_action(self.core, clip, pos, seg.end, s.facing, state.offset, remaining, step, seg.index))
        end = CharacterState(state.state, seg.end, s.facing, s.facing, False, 0.0, 0.0)
        return _Candidate(best + (STOP_COST if goes_on else 0.0), actions, end, _E_STOP)

    def _turned_step(self, state: CharacterState, steps: list[tuple[int, float, float, float]], need: float,
                     remaining: float) -> tuple[float, int, list[int], tuple[float, ...]] | None:
        """No step within ``DIRECT_ANGLE_DEG`` of the direction needed: each step whose length can be
        warped to ``remaining``, after the turn in place that points it nearest the way (``turn_to``),
        costed as a start after a turn is (its turns' time and ``EXTRA_COST`` each); only steps nearer
        the facing than the way is (the turn is toward it). The cheapest
        (first of equals) as (cost, step, turns); None if none lands within the angle. A short move
        from a turned facing keeps the stance it started in (instead of a stance change, or the
        fail-safe). Its parts come last: (turns' time, ``EXTRA_COST`` each, the step's duration, its
        stretch's cost, the stretch, its direction's cost, the miss) for ``terms``."""
        best: tuple[float, int, list[int], tuple[float, ...]] | None = None
        for k, (_clip, step, angle, duration) in enumerate(steps):
            if step <= 1e-6 or abs(angle) >= abs(need):
                continue  # (a turn toward the way, never away from it: no turning round to step back)
            warp = abs(remaining / step - 1.0)
            if warp > DIRECT_WARP:
                continue
            turns = self._turn_to(state.state, wrap(need - angle))
            if not turns:
                continue
            total = _total(self._turn, turns)
            miss = abs((angle - (need - total) + 180.0) % 360.0 - 180.0)
            if miss > DIRECT_ANGLE_DEG:
                continue
            turned, each = _total(self._dur, turns), EXTRA_COST * len(turns)
            stretch, aim = STEP_WARP_WEIGHT * warp, CORRECTION_COST_PER_DEG * miss
            cost = (turned + each) + duration + stretch + aim
            if best is None or cost < best[0]:
                best = (cost, k, turns, (turned, each, duration, stretch, warp, aim, miss))
        return best

    def _turn_only(self, state: CharacterState, seg: Segment) -> _Candidate:
        turns = self._turn_to(state.state, wrap(seg.heading - state.facing)) or []
        actions = []
        s = state
        for t in turns:
            actions.append(direct_action(self.core, t, s, seg.index, seg.length, _A_EXTRA))
            s = after_direct(self.core, t, s)
        return _Candidate(sum(a.duration for a in actions), actions, s._replace(offset=0.0, position=seg.end),
                          _E_STOP)

    def _failsafe(self, state: CharacterState, seg: Segment) -> _Candidate:
        """What always works: turn toward the target, then step there (``actions.failsafe``)."""
        actions, end, cost, warnings = failsafe(self.core, state, seg)
        return _Candidate(cost, actions, end, _E_STOP, warnings)


def plan_path(tables: Tables, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
              start_state: str | None = None, facing: float | None = None,
              room: Sequence[float] | None = None, end_stance: str | None = None) -> Plan:
    """Plan a processed path with a fresh planner. ``start_state`` and ``end_stance`` name stances;
    ``room`` as ``Planner.plan`` takes it (``routing.Route.room``)."""
    planner = Planner(tables)
    st = None if start_state is None else stance_index(tables, start_state)
    end = None if end_stance is None else stance_index(tables, end_stance)
    return planner.plan(points, flags, start_state=st, facing=facing, room=room, end_state=end)


def stance_index(tables: Tables, name: str) -> int:
    """The state index of the stance ``name`` (a ``UsageError`` naming the set's stances if none)."""
    try:
        return tables.state_index(name, "stance")
    except KeyError:
        stances = [n for i, n in enumerate(tables.state_names) if tables.states["kind"][i] == StateKind.STANCE]
        raise UsageError(f"unknown stance '{name}'; this set has: {', '.join(stances)}") from None

