"""Batch planning: the next segment of many characters at once, vectorised over characters.

A game keeps its characters and their paths in flat arrays; so does this module. ``PathTable``
holds many paths' segments (geometry computed exactly as ``Segment`` computes it) and
``CharacterBatch`` many characters' states. ``BatchPlanner.plan`` plans every character's current
segment in one numpy pass over all characters and all their options:

- moving in a gait: the end table of its gait (stops, a passed corner, turning clips, take-offs),
  the recursive "can the next segments still be finished" look-ahead (as a worklist), the passed
  corner's aim at the next end clip, the speed scale that puts the right foot down, the cost;
- standing in a stance: the step, the three starts nearest the direction into each allowed gait
  (each after a turn in place if it needs one), a stance change along a route and the options after
  it, and the fail-safe when nothing fits;

then the argmin, the actions and the state reached, as arrays (``BatchPlan``). The arithmetic is
the planner's, operation for operation and in the same order, so the plans are the same to the last
bit (a property test holds it): ``BatchPlan.segment_plan(k)`` equals ``Planner.plan_segment``'s.

Left to the planner, one at a time, and returned in the same ``BatchPlan``: characters in a
traversal, a moving character for whom nothing fits (the squeezed stop), a standing one whose
segment is already covered (a turn in place) or who would need a second stance change.
``BatchPlan.vectorised`` says which were which. Asked for the cheapest way (``plan_batch``, the
runtime's stack planner), a batch too small to repay the vectorised pass's fixed cost
(``worth_vectorising``: a few characters, or a few hundred all moving) is planned one character at
a time, the same plans.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import DTypeLike

from ..kinds import ActionKind, ClipKind, EndKind, StateKind
from .actions import (
    after_direct,
    direct_action,
    end_action,
    failsafe,
    start_action,
    step_action,
    transfer_action,
    wrong_foot_warning,
)
from .core import PlanTables, SegmentPlanner
from .costs import (
    ARC_COST_PER_DEG,
    CORRECTION_COST_PER_DEG,
    DIRECT_ANGLE_DEG,
    DIRECT_WARP,
    EXTRA_COST,
    FAILSAFE_COST,
    FIT_WEIGHT,
    FOOT_GRID_M,
    FOOT_MISMATCH_COST,
    NOT_FINAL_COST,
    OVER_CAP_COST_PER_DEG,
    PASS_TURN_DEG,
    START_CORRECTION_DEG,
    STEER_AFTER_TURN_DEG,
    STEP_REACH,
    STEP_WARP_WEIGHT,
    STOP_COST,
    STOP_WARP_WEIGHT,
    TURN_FOOT_COST,
    TURN_WARP_COST_PER_DEG,
    UNASKED_STANCE_COST,
    arc_fits_array,
    least_travel_array,
)
from .ends import AFTER, KIND_OF_CODE, OFFER_OF_CODE, After, Offer, stop_shift_arrays
from .fitting import fit_arrays, phase_after
from .lookahead import can_finish
from .model import Action, CharacterState, Segment, SegmentPlan, wrap
from .numeric import rem360
from .numeric import wrap_array as _wrap
from .paths import FAILSAFE, FLAG_BITS, GAIT_FLAGS, JUMP, STOP, CharacterBatch, PathTable, flag_bits
from .stacks import PLAN_DIRECT, PLAN_FAILSAFE, PLAN_MOVING, PLAN_START, Stacks, read_stacks

# The kinds as module constants: an enum member looked up on its class costs ~0.2 us, a global ~20 ns.
_A_DIRECT = ActionKind.DIRECT
_A_EXTRA = ActionKind.EXTRA
_A_STANCE = ActionKind.STANCE
_E_STOP = EndKind.STOP
_SAME_GAIT, _STANDING, _TRAVERSAL = After.SAME_GAIT, After.STANDING, After.TRAVERSAL
_JUMP_OFFER = list(Offer).index(Offer.JUMP_FLAG)

VECTORISE_FIXED_US = 1000.0
"""What the vectorised pass costs whatever the batch's size, in microseconds (0.6-1.7 ms CPU for
1-4 characters on the shared 2-core Xeon, by load), and what it saves against planning one at a time,
per moving and per standing character, reading the plans back as objects (there: 16 against 18 us
a moving character, 35-45 against 60-100 a standing one, by where on its path it stands; the figure
taken for it is the least). A batch is vectorised when what it saves passes the fixed cost
(``BatchPlanner.worth_vectorising``); else its characters are planned one at a time."""
VECTORISE_SAVES_US = (2.0, 25.0)
SINGLE_PASS_PAIRS = 4000
"""Up to this many (standing character, gait) pairs are scored in one pass; past it, in two (the
gaits' branch and bound: fewer pairs scored, for the cost of a second pass)."""


def _idx(mask: np.ndarray) -> np.ndarray:
    """``np.flatnonzero`` of a 1-D mask, without its Python-level wrapper (a batch makes ~20 calls)."""
    return mask.nonzero()[0]


def _full(shape: int | tuple[int, ...], value: float, dtype: DTypeLike = np.float64) -> np.ndarray:
    """``np.full``, without its Python-level wrapper (half its cost for the small arrays of a batch);
    unlike it, the dtype is not taken from the value (float unless given)."""
    out: np.ndarray = np.empty(shape, dtype=dtype)
    out.fill(value)
    return out


def _row_min(a: np.ndarray) -> np.ndarray:
    """``a.min(axis=1)`` of a matrix with a few columns (at least one), column by column: numpy's
    reduction along short rows costs several times as much. The same values (a minimum rounds nothing)."""
    out = a[:, 0]
    for j in range(1, a.shape[1]):
        out = np.minimum(out, a[:, j])
    return out


def _row_any(a: np.ndarray) -> np.ndarray:
    """``a.any(axis=1)`` of a boolean matrix with a few columns, column by column (see ``_row_min``)."""
    out = np.zeros(a.shape[0], dtype=bool)
    for j in range(a.shape[1]):
        out = out | a[:, j]
    return out


@dataclass
class BatchPlan:
    """Plans of a batch, as arrays over characters (rows of characters not planned in the vectorised
    pass hold zeros; their plans are in ``others``).

    Per character: ``goal`` (index into GOALS), the transfer (``has_transfer``, from ``tr_start`` to
    ``tr_end``, at distance ``tr_at`` along the segment, ``speed_scale``, ``playback_rate``,
    ``tr_duration``), the end clip (``clip``, -1 for a passed corner; from ``tr_end`` to ``post_end``,
    heading ``heading`` to ``post_heading_out``, triggered at ``trigger``, ``post_duration``), the clip
    a not-final stop needs after it (``then_clip``, -1 if none, to ``then_end``), the state reached
    (``end_state``, ``end_position``, ``end_heading``, ``end_moving``, ``end_phase``, ``end_offset``),
    ``foot_ok`` and ``cost``."""

    core: PlanTables
    chars: CharacterBatch
    paths: PathTable
    vectorised: np.ndarray
    others: dict[int, SegmentPlan] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.vectorised)

    def segment_plan(self, k: int) -> SegmentPlan:
        """Character k's plan as the planner's objects (equal to ``Planner.plan_segment``'s)."""
        if k in self.others:
            return self.others[k]
        c = self.chars
        return self._read({name: a[k].tolist() for name, a in self.arrays.items()}, c.character(k), int(c.path[k]),
                          int(c.segment[k]))

    def stacks(self) -> Stacks:
        """Every character's action stack and end state as arrays (``stacks.Stacks``; the same
        values as ``plans()``, at a fraction of the cost: what a runtime reads back)."""
        return read_stacks(self)

    def plans(self) -> list[SegmentPlan]:
        """Every character's plan as the planner's objects (``segment_plan`` of each; the arrays read
        as lists once)."""
        others = self.others
        if len(others) == len(self):
            return [others[k] for k in range(len(self))]
        names = list(self.arrays)
        rows = zip(*[a.tolist() for a in self.arrays.values()], strict=True)
        c = self.chars
        x, y = c.position[:, 0].tolist(), c.position[:, 1].tolist()
        states = zip(c.state.tolist(), x, y, c.facing.tolist(), c.heading.tolist(), c.moving.tolist(),
                     c.phase.tolist(), c.offset.tolist(), c.path.tolist(), c.segment.tolist(), strict=True)
        out = []
        for k, (row, (st, px, py, facing, heading, moving, phase, offset, path, i)) in enumerate(
                zip(rows, states, strict=True)):
            if k in others:
                out.append(others[k])
            else:
                state = CharacterState(st, (px, py), facing, heading, moving, phase, offset)
                out.append(self._read(dict(zip(names, row, strict=True)), state, path, i))
        return out

    def _read(self, r: dict, state: CharacterState, path: int, i: int) -> SegmentPlan:
        """A character's plan from its row ``r`` of the arrays (as Python values: ``tolist``), its
        state and its (path, segment)."""
        p = self.core
        first = r.get("route_clip", -1)
        if first < 0:
            return self._read_from(r, state, path, i)
        seg = self.paths.segments[path][i]
        action = direct_action(p, first, state, seg.index, state.offset, _A_STANCE)
        plan = self._read_from(r, after_direct(p, first, state), path, i)
        plan.actions.insert(0, action)
        return plan

    def _read_from(self, r: dict, start: CharacterState, path: int, i: int,
                   ) -> SegmentPlan:  # noqa: C901 - a branch per end
        p = self.core
        segments = self.paths.segments[path]
        seg = segments[i]
        heading = seg.heading
        kind = r["kind"]
        clip = r["clip"]
        end_position = (r["end_x"], r["end_y"])
        if kind == PLAN_FAILSAFE:  # made as the planner makes it (the same clips, counted above)
            made, end, cost, warns = failsafe(p, start, seg)
            return SegmentPlan(i, made, end, _E_STOP, warns, cost)
        if kind == PLAN_DIRECT:  # (after the turns in place, if any, as the planner makes them)
            offset = start.offset
            remaining = seg.length - offset
            length = p.step_lengths[clip]
            pos = (seg.start[0] + seg.ux * offset, seg.start[1] + seg.uy * offset)
            made = []
            state = start._replace(position=pos)
            for t in [v for v in r["turn_seq"] if v >= 0]:
                made.append(direct_action(p, t, state, seg.index, offset, _A_EXTRA))
                state = after_direct(p, t, state)
            facing = state.facing
            made.append(step_action(p, clip, pos, seg.end, facing, offset, remaining, length, seg.index))
            end = CharacterState(start.state, seg.end, facing, facing, False, 0.0, 0.0)
            return SegmentPlan(i, made, end, _E_STOP, [], r["cost"])
        gait = start.state if kind == PLAN_MOVING else p.dst[r["start_clip"]]
        goal = KIND_OF_CODE[r["goal"]]
        after = AFTER[goal]
        s, rate = r["speed_scale"], r["playback_rate"]
        actions: list[Action] = []
        warnings: list[str] = []
        if kind == PLAN_START:  # the turns in place and the start, as the planner makes them
            offset = start.offset
            at = (seg.start[0] + seg.ux * offset, seg.start[1] + seg.uy * offset)
            state = CharacterState(start.state, at, start.facing, start.heading, start.moving, start.phase, offset)
            for t in [v for v in r["turn_seq"] if v >= 0]:
                actions.append(direct_action(p, t, state, seg.index, offset, _A_EXTRA))
                state = after_direct(p, t, state)
            first = r["start_clip"]
            correction = wrap(heading - state.facing - p.dir[first])
            s_pre = p.space[first]
            actions.append(start_action(p, first, at, (at[0] + seg.ux * s_pre, at[1] + seg.uy * s_pre), state.facing,
                                        heading, offset, correction, seg.index))
        if not r["foot_ok"]:
            warnings.append(wrong_foot_warning(p, seg.index, clip, gait))
        pos = (r["tr_start_x"], r["tr_start_y"])
        if r["has_transfer"]:
            end_pos = (r["tr_end_x"], r["tr_end_y"])
            actions.append(transfer_action(p, gait, pos, end_pos, heading, r["tr_at"], s, rate,
                                           r["tr_duration"], r["distance"], seg.index,
                                           after is _SAME_GAIT))
            pos = end_pos
        end_state = r["end_state"]
        end_heading = r["end_heading"]
        end = CharacterState(end_state, end_position, end_heading, end_heading, r["end_moving"],
                             r["end_phase"], r["end_offset"])
        if after is not _SAME_GAIT:
            post_end = (r["post_end_x"], r["post_end_y"])
            trigger = r["trigger"]
            if after is _STANDING:
                actions.append(end_action(p, goal, clip, pos, post_end, heading, r["post_heading_out"],
                                          trigger, rate, seg.index, stretch=r["stretch"]))
                f = r["then_clip"]
                if f >= 0:
                    stop_state = CharacterState(p.dst[clip], post_end, heading, heading, False, 0.0,
                                                seg.length - p.then_len[clip])
                    actions.append(direct_action(p, f, stop_state, seg.index, seg.length - p.then_len[clip],
                                                 _A_DIRECT, "then"))
            elif after is _TRAVERSAL:
                actions.append(end_action(p, goal, clip, pos, seg.end, heading, heading, trigger, rate, seg.index))
            else:
                actions.append(end_action(p, goal, clip, pos, post_end, heading, r["post_heading_out"],
                                          trigger, rate, seg.index, r["warp"]))
        return SegmentPlan(i, actions, end, goal, warnings, r["cost"])


class _TurnFinder:
    """The turn-in-place sequence nearest an angle, per stance, as the planner picks it (the least
    ``rint(miss * 1e6) / 1e6 * 1e3 + duration``, first of equals), found among a few candidates:
    for each 1-degree bin of the angle, the sequences that can be the least for some angle in it
    (their miss can exceed the nearest one's by at most the bin's width and the spread of the
    durations / 1e3), the rest never. The same answer as the argmin over the whole table."""

    WIDTH = 1.0

    def __init__(self, total: np.ndarray, dur: np.ndarray) -> None:
        n, width = total.shape
        bins = int(round(360.0 / self.WIDTH))
        sets: list[list[list[int]]] = []
        for st in range(n):
            valid = [q for q in range(width) if math.isfinite(dur[st, q])]
            rows: list[list[int]] = []
            if not valid:
                rows = [[0]] * bins
            else:
                spread = float(dur[st, valid].max() - dur[st, valid].min())
                slack = self.WIDTH + spread / 1e3 + 1e-3
                centres = -180.0 + (np.arange(bins) + 0.5) * self.WIDTH
                gap = np.maximum(np.abs(_wrap(total[st, valid][None, :] - centres[:, None])) - self.WIDTH / 2, 0.0)
                near = gap.min(axis=1, keepdims=True)
                rows = [[valid[j] for j in _idx(row).tolist()] for row in gap <= near + slack]
            sets.append(rows)
        k = max(len(r) for rows in sets for r in rows)
        self.candidates = np.array([[r + [r[-1]] * (k - len(r)) for r in rows] for rows in sets], dtype=np.int64)
        self.total, self.dur, self.bins = total, dur, bins
        # the candidates, their totals and durations, by stance * bins + bin (one 1-D lookup each)
        each = np.arange(n)[:, None, None]
        self._flat_q = self.candidates.reshape(n * bins, -1)
        self._flat_total = total[each, self.candidates].reshape(n * bins, -1)
        self._flat_dur = dur[each, self.candidates].reshape(n * bins, -1)

    def find(self, stance: np.ndarray, angle: np.ndarray) -> np.ndarray:
        b = np.minimum(np.maximum(np.floor((angle + 180.0) / self.WIDTH), 0), self.bins - 1).astype(np.int64)
        at = stance * self.bins + b
        tmiss = np.abs(rem360(angle[:, None] - self._flat_total.take(at, axis=0) + 180.0) - 180.0)
        pick = (np.rint(tmiss * 1e6) / 1e6 * 1e3 + self._flat_dur.take(at, axis=0)).argmin(axis=1)
        return self._flat_q.ravel()[at * self._flat_q.shape[1] + pick]


class BatchPlanner:
    """Vectorised planning of many characters' next segments on one compiled set."""

    def __init__(self, planner: SegmentPlanner) -> None:
        self.one = planner
        """What plans the characters the vectorised pass leaves (``SegmentPlanner``)."""
        self.core = p = planner.core
        n = len(p.state_names)
        # the end table: each gait's columns (ends.py), as (gait, column) arrays, and flat
        self.ends = e = p.end_table
        columns = e.columns
        width = e.width
        self.kind, self.clip, self.before, self.carry = e.kind, e.clip, e.before, e.carry
        self.foot, self.base, self.to, self.turn = e.foot, e.base, e.to, e.turn
        speeds = np.array(p.speed, dtype=np.float64)
        self.inv_speed = np.maximum(speeds, 1e-6)  # what the look-ahead divides by
        self.steer_per_m = p.steer_per_m_array
        self.min_stop = e.min_stop
        self.speed = speeds
        self.cycle = np.array(p.cycle, dtype=np.float64)
        g = np.array([p.gait[st][:6] for st in range(n)], dtype=np.float64).reshape(n, 6)
        self.s_lo, self.s_hi, self.p_lo, self.p_hi = g[:, 2], g[:, 3], g[:, 4], g[:, 5]
        self.phases = np.array([p.gait[st][6] for st in range(n)], dtype=np.float64).reshape(n, 2)
        self.ramp = np.array([p.gait[st][7] for st in range(n)], dtype=np.float64)
        gaits_moving = p.gaits
        self.fit_regular = all(self.s_lo[st] <= 1.0 <= self.s_hi[st] and self.p_lo[st] <= 1.0 <= self.p_hi[st]
                               and self.p_lo[st] > 1e-9 and math.isfinite(self.p_hi[st])
                               and self.speed[st] > 0 and self.cycle[st] > 0 for st in gaits_moving)
        """Every moving gait's limits contain 1, its rate limits are positive and finite, its speed and
        cycle positive (``fit_arrays``' regular)."""
        self.allowed, self.fastest = e.allowed, e.fastest
        self.width = width
        self.kind_at, self.clip_at, self.before_at, self.carry_at = e.kind_at, e.clip_at, e.before_at, e.carry_at
        self.foot_at, self.base_at, self.to_at, self.turn_at = e.foot_at, e.base_at, e.to_at, e.turn_at
        self.allowed_at = e.allowed_at
        self.dur = np.array(p.dur + [0.0], dtype=np.float64)
        self.final = np.array(p.final + [True], dtype=bool)
        self.then_first = np.array(p.then_first + [-1], dtype=np.int64)
        self.then_len = np.array(p.then_len + [0.0], dtype=np.float64)
        self.clip_dst = np.array(p.dst + [0], dtype=np.int64)
        self.clip_turn = np.array(p.turn + [0.0], dtype=np.float64)
        self.disp = np.array(p.disp + [[0.0, 0.0]], dtype=np.float64).reshape(-1, 2)
        self.after_post = np.array([p.phase_after_post(cl) for cl in range(len(p.names))] + [0.0], dtype=np.float64)
        self.moving_gait = np.isin(np.arange(n), p.gaits)
        gait_of = np.arange(n).repeat(width)
        inv_v = 1.0 / np.maximum(speeds[gait_of], 1e-12)
        pays = STOP_WARP_WEIGHT / np.where(e.space_at > 0, e.space_at, 1.0) < inv_v
        self.warp_pays_at = np.where(pays, e.warp_at, 0.0)
        """Per (gait, column), flat: how much of a warped stop's warp its bound may take off the transfer:
        all of it where a metre of the stop played longer costs less than the metre of transfer it saves
        (``STOP_WARP_WEIGHT`` / space under 1 / speed), else none (a warped stop then costs at least the
        unwarped transfer's time, ``ends.stop_shift``): fewer stops are costed, the same answer."""
        # Each gait's stops split by their bound's row-free part (fixed cost less the room they take over the
        # speed): the least ("eager") are costed with the other ends; the rest ("lazy": the soldier's quick
        # stops and skid) only for rows whose best so far reaches a bound of theirs (``_score``).
        ns = [int(k) for k in e.n_stops]
        reach_at = self.before_at + self.warp_pays_at
        keys = [[float(self.base_at[st * width + c] - reach_at[st * width + c] / max(float(speeds[st]), 1e-12))
                 for c in range(ns[st])] for st in range(n)]
        eager = [[c for c in range(ns[st]) if keys[st][c] <= min(keys[st]) + 1e-9] for st in range(n)]
        lazy = [[c for c in range(ns[st]) if c not in eager[st]] for st in range(n)]
        wide = max([1] + [len(x) for x in eager + lazy])
        self.eager_n = np.array([len(x) for x in eager] + [0], dtype=np.int64)
        self.eager_cols = np.array([x + [0] * (wide - len(x)) for x in eager] + [[0] * wide], dtype=np.int64)
        self.lazy_n = np.array([len(x) for x in lazy] + [0], dtype=np.int64)
        self.lazy_cols = np.array([x + [0] * (wide - len(x)) for x in lazy] + [[0] * wide], dtype=np.int64)
        self.lazy_base = np.array([min((float(self.base_at[st * width + c]) for c in lazy[st]), default=np.inf)
                                   for st in range(n)] + [np.inf])
        self.lazy_reach = np.array([max((float(reach_at[st * width + c]) for c in lazy[st]), default=0.0)
                                    for st in range(n)] + [0.0])
        self.has_lazy = bool(self.lazy_n.any())
        # what filling a plan reads of its end column, per (gait, column), flat: the clip's duration,
        # the not-final stop's clip after it (``then``), the state, phase and offset the end leaves
        clip = self.clip_at
        afters = list(After)
        stop = self.ends.after_at == afters.index(After.STANDING)
        turning = self.ends.after_at == afters.index(After.CLIP_GAIT)
        self.standing_at, self.turning_at = stop, turning
        self.traversal_at = self.ends.after_at == afters.index(After.TRAVERSAL)
        self.passing_at = self.ends.after_at == afters.index(After.SAME_GAIT)
        self.dur_at = self.dur[clip]
        self.stop_add_at = self.dur_at + np.where(self.final[clip], 0.0, NOT_FINAL_COST)
        self.then_at = np.where(stop, self.then_first[clip], -1)
        self.then_dur_at, self.then_turn_at = self.dur[self.then_at], self.clip_turn[self.then_at]
        self.clip_turn_at = self.clip_turn[clip]
        self.end_state_at = np.where(self.passing_at, self.to_at,
                                     np.where(self.then_at >= 0, self.clip_dst[self.then_at], self.clip_dst[clip]))
        self.end_phase_at = np.where(turning, self.after_post[clip], 0.0)
        self.end_offset_at = np.where(turning, self.carry_at, 0.0)
        self.then_len_at = self.then_len[clip]
        # per gait: how many stop columns (the first ones; the pass column follows), the turn angles
        # of its turning columns (after the pass column; nan where none)
        self.n_stops = e.n_stops
        self.slows = np.array([any(OFFER_OF_CODE[c.code] is Offer.STOPPED_CORNER for c in cols) for cols in columns]
                              + [False], dtype=bool)
        """Per gait, whether it may slow down before a corner (``EndKind.SLOW``): asked of the planner
        where its vectorised end is a stop at a corner the path goes on."""
        least_turn = [min([c.before for c in cols if OFFER_OF_CODE[c.code] is Offer.MATCHING_TURN], default=math.inf)
                      for cols in columns]
        self.slow_room = np.array([min([c.before + least_turn[c.to] for c in cols
                                        if OFFER_OF_CODE[c.code] is Offer.STOPPED_CORNER], default=math.inf)
                                   for cols in columns] + [math.inf], dtype=np.float64)
        """Per gait, the least room a slow-down takes before the corner (its clip's space and the slower
        gait's shortest turning clip's run-in): with less left, the planner finds none (not asked)."""
        self.arc = p.arc_array
        self.arc_min = np.float64(min([p.arc[g] for g in p.gaits] + [math.inf]))
        """The least arc radius of any gait: a corner no gait can pass along an arc is passed by none."""
        turning_cols = [[c for c in cols if OFFER_OF_CODE[c.code] is Offer.MATCHING_TURN] for cols in columns]
        turns = max([len(c) for c in turning_cols] + [1])
        self.turn_angle = _full((n, turns), np.nan)
        for st, cols in enumerate(turning_cols):
            angles = [c.turn for c in cols]
            self.turn_angle[st, :len(angles)] = angles
        self.turn_slots = self._slots(self.turn_angle, p.turn_warp)
        self.turn_warp = p.turn_warp
        self.angles_ok = e.angles_ok
        self.turn_angle_padded = np.column_stack([self.turn_angle, _full(n, np.nan)])  # the slot past the end
        self._slots_flat = self.turn_slots.reshape(n * 360, -1)  # by gait * 360 + bin
        self._slot_angles = self.turn_angle_padded[np.arange(n)[:, None, None], self.turn_slots].reshape(n * 360, -1)
        self.foot_grid = self._foot_grid(planner)
        self._idle_tables()

    def _foot_grid(self, planner: SegmentPlanner) -> np.ndarray:
        """Per clip, ``planner.stop_foot_grids``: each turning clip's, into its gait from its exit phase (the wrong
        foot of the stop a short next segment that ends the path would end in, per ``FOOT_GRID_M``
        of it), as a padded boolean matrix read flat (other clips' rows, and past a row's end, false:
        ``Planner.turn_foot``'s test)."""
        p = self.core
        rows = planner.stop_foot_grids()  # (every turning clip's, as the one planner reads them)
        width = max([len(r) for r in rows.values()] + [1])
        grid = np.zeros((len(p.names) + 1, width), dtype=bool)
        for c, r in rows.items():
            grid[c, :len(r)] = r
        return grid

    @staticmethod
    def _slots(angles: np.ndarray, reach: float) -> np.ndarray:
        """Per row (a gait's turning clips, a stance's steps) and per 1-degree bin of an angle (bin b
        holds angles in [b - 180, b - 179]), the columns whose angle can be within ``reach`` of some
        angle in it (ascending; padded with the column past the end; nan angles are never taken).
        Any other column misses every angle of the bin by more than the reach (a margin of 0.01
        degree covers the rounding), so looking at these alone finds the same clips."""
        n, width = angles.shape
        centres = -180.0 + np.arange(360) + 0.5
        rows = []
        for st in range(n):
            valid = _idx(~np.isnan(angles[st]))
            far = np.maximum(np.abs(_wrap(angles[st, valid][None, :] - centres[:, None])) - 0.5, 0.0)
            rows.append([valid[row].tolist() for row in far <= reach + 0.01])
        k = max([len(r) for rows_ in rows for r in rows_] + [1])
        table = _full((n, 360, k), width, dtype=np.int64)
        for st, rows_ in enumerate(rows):
            for b, r in enumerate(rows_):
                table[st, b, :len(r)] = r
        return table

    def _idle_tables(self) -> None:
        """What planning from a stance reads: steps, starts by gait, turn-in-place sequences."""
        p = self.core
        n = len(p.state_names)
        self.stance: np.ndarray = np.array([p.skind[st] == StateKind.STANCE for st in range(n)], dtype=bool)
        self.gaits = list(p.gaits)
        width = max([len(p.steps[st]) for st in range(n)] + [1])
        self.step_clip = _full((n, width), -1, dtype=np.int64)
        self.step_len = np.zeros((n, width))
        self.step_angle = np.zeros((n, width))
        self.step_dur = np.zeros((n, width))
        for st in range(n):
            for k, (cl, length, angle, dur) in enumerate(p.steps[st]):
                self.step_clip[st, k], self.step_len[st, k], self.step_angle[st, k], self.step_dur[st, k] = \
                    cl, length, angle, dur
        # the steps that can be within reach of a direction, per stance and 1-degree bin (``_slots``)
        usable = (self.step_clip >= 0) & (self.step_len > 1e-6)
        slots = self._slots(np.where(usable, self.step_angle, np.nan), DIRECT_ANGLE_DEG).reshape(n * 360, -1)
        each = np.repeat(np.arange(n), 360)[:, None]
        pad = lambda a, v: np.column_stack([a, _full(n, v, dtype=a.dtype)])  # noqa: E731 - the column past the end
        self.step_slot = pad(self.step_clip, -1)[each, slots]
        self.step_slot_len = pad(self.step_len, 0.0)[each, slots]
        self.step_slot_angle = pad(self.step_angle, 0.0)[each, slots]
        self.step_slot_dur = pad(self.step_dur, 0.0)[each, slots]
        # past STEP_REACH times a stance's longest step no step fits (the planner's bound too)
        longest = np.where(usable, self.step_len, -np.inf).max(axis=1, initial=-np.inf)
        self.step_reach = STEP_REACH * longest
        width = max([len(v) for v in p.starts.values()] + [3])  # at least the three nearest
        self.start_clip = _full((n, n, width), -1, dtype=np.int64)
        self.start_width = width
        self.shortest_start = _full((n, n), np.inf)  # the least room a start from a stance into a gait takes
        for (st, g), clips in p.starts.items():
            self.start_clip[st, g, :len(clips)] = clips
            if clips:
                self.shortest_start[st, g] = min(p.space[c] for c in clips)
        self.has_starts: np.ndarray = np.asarray((self.start_clip >= 0).any(axis=2))
        self.start_rows = self.start_clip.reshape(n * n, width)  # by stance * states + gait
        self.start_dirs = np.array(p.dir + [0.0], dtype=np.float64)[self.start_rows]
        ends = (self.kind >= 0) & ~self.passing_at.reshape(self.kind.shape)
        self.shortest_end = np.where(ends, self.before - self.ends.warp, np.inf).min(axis=1)
        """Per gait, the least room before its end point an end clip other than a passed corner takes."""
        self.dirs = np.array(p.dir + [0.0], dtype=np.float64)
        self.space = np.array(p.space + [0.0], dtype=np.float64)
        self.after_start = np.array([p.phase_after_start(cl) for cl in range(len(p.names))] + [0.0])
        tables = [p.turn_table(st, False) if self.stance[st] else [] for st in range(n)]
        width = max([len(t) for t in tables] + [1])
        self.tt_total = np.zeros((n, width))
        self.tt_dur = _full((n, width), np.inf)
        self.tt_len = np.zeros((n, width), dtype=np.int64)
        self.tt_clips = _full((n, width, 3), -1, dtype=np.int64)
        for st, table in enumerate(tables):
            for q, (total, dur, seq) in enumerate(table):
                self.tt_total[st, q], self.tt_dur[st, q], self.tt_len[st, q] = total, dur, len(seq)
                self.tt_clips[st, q, :len(seq)] = seq
        self.has_turns = np.array([bool(t) for t in tables], dtype=bool)
        # per gait flags' bits and stance: whether a step may be played there (``PlanTables.step_allowed``)
        self.step_ok = np.array([[p.step_allowed(st, frozenset(name for name, bit in FLAG_BITS.items() if bits & bit))
                                  for st in range(n)] for bits in range(GAIT_FLAGS + 1)], dtype=bool)
        self.tt_find = _TurnFinder(self.tt_total, self.tt_dur)
        # flat, by stance * width + sequence; the clips' row past the end is no turn at all
        self.tt_total_at, self.tt_dur_at = self.tt_total.ravel(), self.tt_dur.ravel()
        self.tt_len_at = self.tt_len.ravel()
        self.tt_rows = np.vstack([self.tt_clips.reshape(-1, 3), _full((1, 3), -1, dtype=np.int64)])
        self.no_turn = self.tt_total.size
        # the fail-safe: its turn sequences and its longest step, per stance
        fs = [p.turn_table(st, True) if self.stance[st] else [] for st in range(n)]
        width = max([len(t) for t in fs] + [1])
        self.fs_total = np.zeros((n, width))
        self.fs_dur = _full((n, width), np.inf)
        self.fs_clips = _full((n, width, 3), -1, dtype=np.int64)
        for st, table in enumerate(fs):
            for q, (total, dur, seq) in enumerate(table):
                self.fs_total[st, q], self.fs_dur[st, q] = total, dur
                self.fs_clips[st, q, :len(seq)] = seq
        self.fs_find = _TurnFinder(self.fs_total, self.fs_dur)
        # per sequence: how many turns, their durations added one by one from 0 (as the planner adds them)
        self.fs_turns = (self.fs_clips >= 0).sum(axis=2)
        self.fs_spent = np.zeros(self.fs_total.shape)
        for st, table in enumerate(fs):
            for q, (_total, _dur, seq) in enumerate(table):
                for c in seq:
                    self.fs_spent[st, q] += float(self.dur[c])
        self.fs_step = _full(n, -1, dtype=np.int64)
        self.fs_step_len = np.ones(n)
        for st in range(n):
            steps = [int(c) for c in p.t.failsafe_step.row(st)] if self.stance[st] else []
            if steps:
                self.fs_step[st] = min(steps, key=lambda c: -np.hypot(*p.disp_array[c]))
                self.fs_step_len[st] = float(np.hypot(*p.disp_array[self.fs_step[st]]))
        self.fs_ok = np.array([bool(fs[st]) and self.fs_step[st] >= 0 for st in range(n)], dtype=bool)
        self.route_time = np.asarray(p.t.route_cost["time"], dtype=np.float64)
        self.top_speed = self.speed * self.s_hi
        self.quickest_start = _full((n, n), np.inf)
        self.widest_start = np.zeros((n, n))
        for (st, g), (quick, wide) in p.start_costs.items():
            self.quickest_start[st, g], self.widest_start[st, g] = quick, wide
        self.longest_end = np.array(p.longest_end, dtype=np.float64)
        self.quickest_stop = np.array(p.quickest_stop, dtype=np.float64)
        self.cap = max(START_CORRECTION_DEG, p.tolerance)
        first = np.asarray(p.t.route_next["time"], dtype=np.int64)
        self.route_first = first
        safe = np.where(first >= 0, first, 0)
        self.route_dst = np.where(first >= 0, self.clip_dst[safe], -1)
        kinds = np.array(p.kinds + [-1], dtype=np.int64)
        changes = np.isin(kinds[safe], (ClipKind.STANCE, ClipKind.DIRECT))
        self.route_ok = (first >= 0) & changes & self.stance[np.maximum(self.route_dst, 0)]
        self.step_hypot = np.array([math.hypot(*d) for d in p.disp] + [0.0])
        # the (stance, gait) tables for the gaits alone, read a stance's row at a time
        ids = np.array(self.gaits, dtype=np.int64)
        self.gait_ids = ids
        self.g_allowed = self.allowed[:, ids]
        self.g_has_starts = self.has_starts[:, ids]
        self.g_shortest_start = self.shortest_start[:, ids]
        self.g_route_first = self.route_first[:, ids]
        self.g_route_time = self.route_time[:, ids]
        self.g_route_dst = self.route_dst[:, ids]
        away = self.route_ok[:, ids] & (self.g_route_dst != np.arange(n)[:, None])
        self.g_route_away = away  # a route to the gait that leaves the stance
        self.g_route_new = ~self.g_has_starts & away  # and is needed: no start into the gait

    # -- the end table, vectorised ------------------------------------------------------------------
    def _ends(self, st: np.ndarray, seg: np.ndarray, left: np.ndarray, paths: PathTable,
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For characters in gait ``st`` ending global segment ``seg`` (``left`` segments after it
        on their path): the end options offered (``Planner._end_table``), as (row, column) pairs of
        the gait's column table, with each one's fixed cost. Stops are always offered; a passed
        corner, turning clips and take-offs are looked at only where they can be.

        The rows ``pr`` (returned last) where a passed corner may be offered have their next
        segment's end options too (what a passed corner aims the feet at; no corner passed there),
        as rows ``n + j`` for ``pr[j]`` (n rows given): both tables in one pass, with one look-ahead.
        Then each row's corner angle (the next segment's heading off this one's, wrapped), whether it
        ends in a stop for certain and its stops' look-ahead (``STOP_COST`` and the next segment's
        time at the fastest gait it allows, where the path goes on). A row's own stops are its gait's
        eager ones (``eager_cols``: ``_score`` adds the lazy ones where they can win); the next
        segments' are all of them (a passed corner aims at the least fixed cost of the whole table)."""
        w, states = self.width, len(self.inv_speed)

        def rows_of(st: np.ndarray, seg: np.ndarray, left: np.ndarray) -> tuple[np.ndarray, ...]:
            ef = paths.end_flags[seg]
            final = (left == 0) | ((ef & (STOP | FAILSAFE)) != 0)
            jump = ~final & ((ef & JUMP) != 0)
            nxt = np.where(left == 0, seg, seg + 1)
            alpha = _wrap(paths.heading[nxt] - paths.heading[seg], not paths.bounded)
            return final, jump, nxt, paths.flags[nxt] & GAIT_FLAGS, alpha

        final, jump, nxt, bits, alpha = rows_of(st, seg, left)
        own = len(st)
        stays = ~final & ~jump
        arcs = arc_fits_array(self.arc[st], paths.ux[seg], paths.uy[seg], paths.ux[nxt], paths.uy[nxt],
                              paths.length[seg], paths.length[nxt])
        pr = _idx(stays & ((np.abs(alpha) <= PASS_TURN_DEG) | arcs) & self.allowed_at[bits * states + st])
        if len(pr):  # the next segments of the rows that may pass their corner, as more rows
            more = rows_of(st[pr], seg[pr] + 1, left[pr] - 1)
            st, seg, left = np.concatenate([st, st[pr]]), np.concatenate([seg, seg[pr] + 1]), \
                np.concatenate([left, left[pr] - 1])
            final, jump, nxt, bits, alpha = (np.concatenate([a, b]) for a, b in zip((final, jump, nxt, bits, alpha),
                                                                                     more, strict=True))
            stays = ~final & ~jump
        ahead = paths.length[nxt]
        rows, cols, fixed = [], [], []
        # the stops: the first columns of each gait (the rows' own: the eager ones, ``lazy`` later;
        # the next segments' all of them, for what a passed corner aims at)
        fastest = self.fastest[bits]
        tail = np.where(fastest > 0, ahead / np.where(fastest > 0, fastest, 1.0), 0.0)
        count = self.n_stops[st]
        if self.has_lazy:
            count = np.concatenate([self.eager_n[st[:own]], count[own:]]) if len(pr) else self.eager_n[st]
        r = np.arange(len(st)).repeat(count)
        c = np.arange(len(r)) - (count.cumsum() - count).repeat(count)
        if self.has_lazy:
            mine = r < own
            c[mine] = self.eager_cols[st[r[mine]], c[mine]]
        base = self.base_at[st[r] * w + c]
        rows.append(r)
        cols.append(c)
        fixed.append(np.where(final[r], base, (base + STOP_COST) + tail[r]))
        sure = self.angles_ok and paths.bounded  # table angles and headings in [-180, 180]
        # a passed corner, and the turning clips across the corner: those within the correction of
        # the corner's angle (looked at only among the few a corner of about this angle can match:
        # ``_slots``); each only if the segments after it can still be finished (one look-ahead
        # for all)
        at = st * 360 + np.minimum(np.floor(alpha + 180.0), 359.0).astype(np.int64)
        slots = self._slots_flat.take(at, axis=0)
        miss = np.abs(rem360((self._slot_angles.take(at, axis=0) - alpha[:, None]) + 180.0, not self.angles_ok, True)
                      - 180.0)
        near = _idx(((miss <= self.turn_warp) & stays[:, None]).ravel())  # (row, slot), flat
        r = near // slots.shape[1] if slots.shape[1] > 1 else near
        g = st[r]
        c = self.n_stops[g] + 1 + slots.ravel()[near]
        gc = g * w + c
        to = self.to_at[gc]
        keep = self.allowed_at[bits[r] * states + to]
        r, g, c, to, gc = r[keep], g[keep], c[keep], to[keep], gc[keep]
        half = self.before_at[gc]
        # both kinds at once: the gait moved in after the corner, the room taken of the next segment
        passes = len(pr)
        after_gait = np.concatenate([st[pr], to])
        taken = np.concatenate([np.zeros(len(pr)), half])
        at = np.concatenate([pr, r])
        quick = self.min_stop[after_gait] <= (ahead[at] - taken) + 1e-6
        slow = _idx(~quick)
        if len(slow):
            quick[slow] = can_finish(self.ends, after_gait[slow], nxt[at[slow]], left[at[slow]] - 1, taken[slow], 1,
                                     paths)
        kept = pr[quick[:passes]]
        rows.append(kept)
        cols.append(self.n_stops[st[kept]])
        bend = np.abs(alpha[kept])
        fixed.append(ahead[kept] / self.inv_speed[st[kept]]
                     + np.where(bend > PASS_TURN_DEG, ARC_COST_PER_DEG * bend, 0.0))
        ok = quick[passes:]
        r, c, to, gc = r[ok], c[ok], to[ok], gc[ok]
        rows.append(r)
        cols.append(c)
        rest = np.maximum(ahead[r] - half[ok], 0.0)
        turn_fixed = ((self.base_at[gc] + rest / self.inv_speed[to])
                      + TURN_WARP_COST_PER_DEG * np.abs(_wrap(alpha[r] - self.turn_at[gc], not sure)))
        grid = self.foot_grid
        at = (rest / FOOT_GRID_M).astype(np.int64)
        nx, lr = nxt[r], left[r]
        ef = paths.end_flags[nx]
        after = np.where(lr >= 2, nx + 1, nx)  # the segment after the next one (where there is one)
        least = self.min_stop[to]  # the least stop a gait the corner after the next segment is passed or turned in has
        if self.ends.lowering_turn.shape[1] and np.isfinite(self.ends.lowering_stop[to]).any():
            alpha2 = _wrap(paths.heading[after] - paths.heading[nx], not paths.bounded)
            for j in range(self.ends.lowering_turn.shape[1]):
                turn, room = self.ends.lowering_turn[to, j], self.ends.lowering_stop[to, j]
                near = np.abs(rem360((turn - alpha2) + 180.0) - 180.0) <= self.turn_warp
                least = np.where(near & (room < least), room, least)
        stops = (lr == 1) | ((ef & (STOP | FAILSAFE)) != 0) | (
            (lr >= 2) & ((ef & JUMP) == 0) & ((lr == 2) | ((paths.end_flags[after] & (STOP | FAILSAFE)) != 0))
            & (paths.length[after] + 1e-6 < least))  # (``Planner.turn_foot``)
        short = _idx((at < grid.shape[1]) & stops)
        if len(short):  # the stop that ends the next segment, too short to re-time the feet, on the wrong foot
            k = short[grid.ravel()[self.clip_at[gc[short]] * grid.shape[1] + at[short]]]
            turn_fixed[k] += TURN_FOOT_COST
        fixed.append(turn_fixed)
        # take-offs
        jr = _idx(jump)
        if len(jr):
            off = _idx((self.ends.offer.take(st[jr], axis=0) == _JUMP_OFFER).ravel())
            q = off // w
            r, c = jr[q], off - q * w
            rows.append(r)
            cols.append(c)
            fixed.append(self.base_at[st[r] * w + c])
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(fixed), pr, alpha, final[:own], tail[:own]

    def _fit(self, gait: np.ndarray, dist: np.ndarray, phase0: np.ndarray, feet: np.ndarray,
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Planner.fit_scale`` with each element's gait its own (``fit_arrays``)."""
        return fit_arrays(self.speed[gait], self.cycle[gait], self.s_lo[gait], self.s_hi[gait], self.p_lo[gait],
                          self.p_hi[gait], self.phases.ravel()[gait * 2 + np.maximum(feet, 0)], dist, phase0, feet,
                          self.ramp[gait], self.fit_regular)

    # -- scoring and filling, shared by moving and idle characters ----------------------------------
    def _score(self, gait: np.ndarray, seg: np.ndarray, left: np.ndarray, remaining: np.ndarray,
               phase: np.ndarray, base: np.ndarray, paths: PathTable) -> dict[str, np.ndarray]:
        """For characters (rows) entering the transfer of ``gait`` from R ways in (columns of
        ``remaining``, ``phase``, ``base``: the length left, the foot phase, the cost so far; base inf
        where a way in is not usable), the cheapest (way in, end) pair: ``Planner._best_end``'s
        answer (first of equals in (way in, end) order): ``rows``, the rows that have one (in order),
        and for each its way in, end column, distance, speed scale, rate, foot fit and corner angle."""
        n, ways = remaining.shape
        width = self.width
        ei, ec, efixed, pr, alpha, final, tail = self._ends(gait, seg, left, paths)
        mine = ei < n  # the rows' own end options; the others are the next segments' of ``pr``
        pi, pc, fixed = ei[mine], ec[mine], efixed[mine]
        gc = gait[pi] * width + pc  # (gait, column), flat
        feet = self.foot_at[gc]
        extra = np.zeros(len(pi))
        is_pass = self.passing_at[gc]
        if is_pass.any():  # a passed corner aims the feet at the next segment's best end clip
            qi, qc, fixed2 = ei[~mine] - n, ec[~mine], efixed[~mine]
            room = paths.length[seg[pr[qi]] + 1] - self.before_at[gait[pr[qi]] * width + qc]
            at = qi * width + qc
            key = _full(len(pr) * width, np.inf)
            key[at] = np.where(room >= -1e-6, fixed2, np.inf)
            roomy = np.zeros(len(pr) * width)
            roomy[at] = room
            passing = pi[is_pass]
            j = pr.searchsorted(passing)  # (``pr`` holds every row that may pass, in order)
            pick = key.reshape(len(pr), width).take(j, axis=0).argmin(axis=1)
            at = j * width + pick
            some = np.isfinite(key[at])
            feet[is_pass] = np.where(some, self.foot_at[gait[passing] * width + pick], -1)
            extra[is_pass] = np.where(some, np.maximum(roomy[at], 0.0), 0.0)
        # (rows gathered with take, pairs read flat: numpy's 2-D fancy indexing costs several times more)
        distance = remaining.take(pi, axis=0) - self.before_at[gc][:, None]
        warp = self.ends.warp_at[gc]  # a warped stop may take less room, or more (``ends.stop_shift``)
        fits = np.isfinite(base.take(pi, axis=0)) & ((distance + warp[:, None]) >= -1e-6)
        fl = _idx(fits.ravel())  # (end option, way in), flat
        fp = fl // ways if ways > 1 else fl
        fr = fl - fp * ways
        d0 = distance.ravel()[fl]
        d = np.where(d0 < 0.0, 0.0, d0)
        row, col = pi[fp], pc[fp]
        g = gait[row]
        rw = row * ways + fr  # (row, way in), flat
        base_at, phase_at = base.ravel(), phase.ravel()
        # Branch and bound, exact: a pair costs at least its fixed cost, its cost so far, and the least
        # travel and speed-scale penalty over its distance (``Planner._travel_bound``). Each row's pair
        # of least bound is costed; only pairs whose bound is not above that cost can be the row's
        # cheapest (or tie), so only they are costed too; each pair is costed once. (Rows are not
        # bounded against each other: a row's score counts the next segment's travel, which its
        # option's cost does not.)
        v = self.speed[g]
        dl = d - self.warp_pays_at[gc][fp] if self.ends.warped else d  # (the bound's least travel)
        time = np.where(dl > 1e-9, dl / v, 0.0)
        least = least_travel_array(time, self.s_hi[g])
        bound = np.where(v > 0, fixed[fp] + least + base_at[rw], -np.inf)
        flat = fr * width + col
        # each row's least bound (by scatter-min: a dense (rows, ways x ends) grid and an argmin along
        # its short rows cost ten times as much); the pairs at it are costed first
        row_bound = _full(n, np.inf)
        np.minimum.at(row_bound, row, bound)
        first = _idx((bound == row_bound[row]) & np.isfinite(bound))

        def costed(e: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
            q, ge, de, we = fp[e], g[e], d[e], rw[e]  # (each gathered once)
            ph, fq, fe = phase_at[we], fixed[q], feet[q]
            s, rate, ok = self._fit(ge, de + extra[q], ph, fe)
            moves = de > 1e-9
            travel = np.where(moves, de / (self.speed[ge] * s), 0.0)
            fitted = np.where(moves, FIT_WEIGHT * (np.abs(s - 1) + np.abs(rate - 1)), 0.0)  # (no transfer: none)
            cost = ((fq + travel) + fitted) \
                + np.where(ok, 0.0, FOOT_MISMATCH_COST)
            shift = np.zeros(len(e))
            if self.ends.warped:  # a warped stop, where that costs less (``Planner._end_cost``)
                d0e = d0[e]
                plain = d0e >= -1e-6
                if not plain.all():
                    s, rate, ok = np.where(plain, s, 1.0), np.where(plain, rate, 1.0), plain & ok
                    cost = np.where(plain, cost, np.inf)
                wq = warp[q]
                w = _idx((wq > 0.0) & ((s != 1.0) | (rate != 1.0) | ~ok))
                if len(w):
                    gw, fw, pw = ge[w], fe[w], ph[w]
                    target = np.where(fw >= 0, self.phases.ravel()[gw * 2 + np.maximum(fw, 0)], pw)
                    more, sh, lands = stop_shift_arrays(self.speed[gw], self.cycle[gw], target, d0e[w],
                                                        pw, self.ends.space_at[gc[q[w]]], wq[w])
                    more = fq[w] + more
                    take = more < cost[w]
                    t = w[take]
                    cost[t], shift[t], s[t], rate[t], ok[t] = more[take], sh[take], 1.0, 1.0, lands[take]
            return cost + base_at[we], s, rate, ok, shift

        c1, s1, r1, ok1, w1 = costed(first)
        upper = _full(n, np.inf)
        np.minimum.at(upper, row[first], c1)
        keep = bound - 1e-6 <= upper[row]
        keep[first] = False
        more = _idx(keep)
        if self.has_lazy:  # the lazy stops, for the rows whose best so far reaches their least bound
            lg = self.lazy_n[gait] > 0
            reach = np.maximum(remaining - self.lazy_reach[gait][:, None], 0.0) / self.inv_speed[gait][:, None]
            lb = (self.lazy_base[gait] + np.where(final, 0.0, STOP_COST + tail))[:, None] \
                + least_travel_array(np.where(reach > 1e-9, reach, 0.0), self.s_hi[gait][:, None]) + base
            lr = _idx(lg & (lb.min(axis=1) - 1e-6 <= upper))
            if len(lr):
                count = self.lazy_n[gait[lr]]
                r = lr.repeat(count)
                k = np.arange(len(r)) - (count.cumsum() - count).repeat(count)
                c = self.lazy_cols[gait[r], k]
                gcl = gait[r] * width + c
                bl = self.base_at[gcl]
                fl_ = np.where(final[r], bl, (bl + STOP_COST) + tail[r])
                distance = remaining.take(r, axis=0) - self.before_at[gcl][:, None]
                wl = self.ends.warp_at[gcl]
                fits = np.isfinite(base.take(r, axis=0)) & ((distance + wl[:, None]) >= -1e-6)
                fl = _idx(fits.ravel())
                q = fl // ways if ways > 1 else fl
                d0l = distance.ravel()[fl]
                dd = np.where(d0l < 0.0, 0.0, d0l)
                rowl = r[q]
                gl = gait[rowl]
                rwl = rowl * ways + (fl - q * ways)
                vl = self.speed[gl]
                dll = dd - self.warp_pays_at[gcl][q] if self.ends.warped else dd
                tl = np.where(dll > 1e-9, dll / vl, 0.0)
                bound_l = np.where(vl > 0, fl_[q] + least_travel_array(tl, self.s_hi[gl]) + base_at[rwl], -np.inf)
                keep = _idx(bound_l - 1e-6 <= upper[rowl])
                if len(keep):  # (appended to the pairs: ``costed`` reads them as its own)
                    at0, n0 = len(pi), len(fp)
                    q = q[keep]
                    fp = np.concatenate([fp, q + at0])
                    fixed = np.concatenate([fixed, fl_])
                    feet = np.concatenate([feet, self.foot_at[gcl]])
                    extra = np.concatenate([extra, np.zeros(len(gcl))])
                    warp = np.concatenate([warp, wl])
                    gc = np.concatenate([gc, gcl])
                    pi = np.concatenate([pi, r])
                    g = np.concatenate([g, gl[keep]])
                    d = np.concatenate([d, dd[keep]])
                    d0 = np.concatenate([d0, d0l[keep]])
                    rw = np.concatenate([rw, rwl[keep]])
                    row = np.concatenate([row, rowl[keep]])
                    flat = np.concatenate([flat, (fl - (fl // ways if ways > 1 else fl) * ways)[keep] * width
                                           + c[q]])
                    more = np.concatenate([more, np.arange(n0, len(fp))])
        c2, s2, r2, ok2, w2 = costed(more)
        e_all = np.concatenate([first, more])
        cost = np.concatenate([c1, c2])
        s, rate, ok = np.concatenate([s1, s2]), np.concatenate([r1, r2]), np.concatenate([ok1, ok2])
        shift = np.concatenate([w1, w2])
        d, row, flat = d[e_all], row[e_all], flat[e_all]
        # each row's cheapest pair, the first of equals in (way in, end) order
        least = _full(n, np.inf)
        np.minimum.at(least, row, cost)
        at_least = _idx(cost == least[row])
        order = _full(n, ways * width, dtype=np.int64)
        np.minimum.at(order, row[at_least], flat[at_least])
        chosen = at_least[flat[at_least] == order[row[at_least]]]
        found = _idx(np.isfinite(least))  # the rows with a pair, in order, and each one's pair
        e = np.zeros(n, dtype=np.int64)
        e[row[chosen]] = chosen
        e = e[found]
        best = order[found]
        way = best // width
        return {"rows": found, "way": way, "col": best - way * width, "alpha": alpha[found], "rank": least[found],
                "d": d[e], "s": s[e], "rate": rate[e], "ok": ok[e], "shift": shift[e]}

    def _fill(self, gait: np.ndarray, seg: np.ndarray, left: np.ndarray, remaining: np.ndarray,
              phase0: np.ndarray, col: np.ndarray, d: np.ndarray, s: np.ndarray, rate: np.ndarray,
              ok: np.ndarray, start_cost: np.ndarray, alpha: np.ndarray, paths: PathTable,
              shift: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """``Planner._fill`` for many characters: the transfer over ``d`` then end column ``col``
        (``alpha``: the corner's angle, as ``_ends`` gives it; ``shift``: how much longer a warped
        stop plays than its space, as ``_score`` picks it)."""
        gc = gait * self.width + col
        kind = self.kind_at[gc]
        clip = self.clip_at[gc]
        before, carry = self.before_at[gc], self.carry_at[gc]
        warped = shift != 0.0 if shift is not None else np.zeros(len(gc), dtype=bool)
        if warped.any():  # the stop's room, and the transfer before it, as ``Planner._fill`` makes them
            assert shift is not None
            before = np.where(warped, before + shift, before)
            d = np.where(warped, np.maximum(remaining - before, 0.0), d)
        length, heading = paths.length[seg], paths.heading[seg]
        ux, uy = paths.ux[seg], paths.uy[seg]
        sx, sy = paths.start_x[seg], paths.start_y[seg]
        ex, ey = paths.end_x[seg], paths.end_y[seg]
        at = length - remaining
        px, py = sx + ux * at, sy + uy * at
        v = self.speed[gait]
        cost = np.where(ok, start_cost, start_cost + FOOT_MISMATCH_COST)
        moves = d > 1e-9
        tx, ty = px + ux * d, py + uy * d
        tr_duration = d / (v * s)
        cost = np.where(moves, cost + (tr_duration + FIT_WEIGHT * (np.abs(s - 1) + np.abs(rate - 1))), cost)
        phase = np.where(d > 0, phase_after(phase0, d, v, self.cycle[gait], s, rate, self.ramp[gait], self.s_lo[gait],
                                            self.s_hi[gait], self.p_lo[gait], self.p_hi[gait]), phase0)
        trigger = length - before
        last = left == 0
        nxt = np.where(last, seg, seg + 1)
        h1 = paths.heading[nxt]
        dur = self.dur_at[gc]
        is_stop = self.standing_at[gc]
        then_len = self.then_len_at[gc]
        stop_x, stop_y = ex - ux * then_len, ey - uy * then_len  # (the same floats as ex + ux * -then_len)
        goes_on = ~last & ((paths.end_flags[seg] & (STOP | FAILSAFE)) == 0)
        stop_cost = cost + self.stop_add_at[gc]
        space = self.ends.space_at[gc]
        if warped.any():
            assert shift is not None
            stop_cost = np.where(warped, stop_cost + STOP_WARP_WEIGHT * (np.abs(shift) / np.where(warped, space, 1.0)),
                                 stop_cost)
        stop_cost = np.where(goes_on, stop_cost + STOP_COST, stop_cost)
        then = self.then_at[gc]
        stop_cost = np.where(then >= 0, stop_cost + self.then_dur_at[gc], stop_cost)
        sure = self.angles_ok and paths.bounded
        stop_heading = np.where(then >= 0, _wrap(heading + self.then_turn_at[gc], not sure), heading)
        is_turn = self.turning_at[gc]
        nux, nuy = paths.ux[nxt], paths.uy[nxt]
        turn_turn = self.clip_turn_at[gc]
        warp = _wrap(alpha - turn_turn, not sure)
        turn_cost = cost + (dur + TURN_WARP_COST_PER_DEG * np.abs(warp))
        allow = np.minimum(STEER_AFTER_TURN_DEG, np.maximum(paths.length[nxt] - carry, 0.0)
                           * self.steer_per_m[self.to_at[gc]])  # costs.steer_allowance
        warp = warp - np.minimum(np.maximum(warp, -allow), allow)  # the clip's own (costs.steer_split)
        is_jump = self.traversal_at[gc]
        is_pass = self.passing_at[gc]
        end_x = np.where(is_turn, ex + nux * carry, ex)
        end_y = np.where(is_turn, ey + nuy * carry, ey)
        return {
            "goal": kind, "clip": clip, "distance": d, "speed_scale": s, "playback_rate": rate, "foot_ok": ok,
            "has_transfer": moves, "tr_start_x": px, "tr_start_y": py, "tr_end_x": tx, "tr_end_y": ty, "tr_at": at,
            "tr_duration": tr_duration, "trigger": trigger, "warp": warp, "then_clip": then,
            "stretch": np.where(warped, (space + (shift if shift is not None else 0.0)) / np.where(warped, space, 1.0),
                                1.0),
            "post_end_x": np.where(is_stop, stop_x, end_x), "post_end_y": np.where(is_stop, stop_y, end_y),
            "post_heading_out": np.where(is_stop, _wrap(heading + turn_turn, not sure), h1),
            "end_state": self.end_state_at[gc], "end_x": end_x, "end_y": end_y,
            "end_heading": np.where(is_stop, stop_heading, h1),
            "end_moving": ~is_stop,
            "end_phase": np.where(is_pass, phase, self.end_phase_at[gc]),
            "end_offset": self.end_offset_at[gc],
            "cost": np.where(is_stop, stop_cost, np.where(is_turn, turn_cost, np.where(is_jump, cost + dur, cost))),
        }

    # -- the batch --------------------------------------------------------------------------------
    def plan(self, chars: CharacterBatch, paths: PathTable, cheapest: bool = False) -> BatchPlan:
        """Plan every character's current segment (see the module's docstring); with ``cheapest``, a
        batch too small to repay the vectorised pass (``worth_vectorising``) is planned one character
        at a time instead (the same plans; ``arrays`` then empty, ``stacks()`` and ``plans()`` as ever).

        Characters standing in a stance are planned as ``Planner._idle_options`` ranks their options:
        a step, a start into each allowed gait, and, for a gait with no start from the stance unless
        bounded out, the stance change along the best route followed by the options of the new
        stance. The options after a stance change are costed for every route that might be taken
        (before the bound is known), so that every start of every character, and every moving
        character's end, is scored in one pass."""
        moving = int(np.count_nonzero(chars.moving))
        if cheapest and not self.worth_vectorising(moving, len(chars) - moving):
            return self._left_to_the_planner(BatchPlan(self.core, chars, paths, np.zeros(len(chars), dtype=bool)))
        with np.errstate(divide="ignore", invalid="ignore"):  # (once: inf and nan are masked where they arise)
            return self._plan(chars, paths)

    @staticmethod
    def worth_vectorising(moving: int, standing: int) -> bool:
        """Whether a batch of ``moving`` and ``standing`` characters costs less in the vectorised
        pass than one at a time (``VECTORISE_FIXED_US`` against ``VECTORISE_SAVES_US``)."""
        per_moving, per_standing = VECTORISE_SAVES_US
        return per_moving * moving + per_standing * standing > VECTORISE_FIXED_US

    @staticmethod
    def might_be_worth_vectorising(count: int) -> bool:
        """Whether a batch of ``count`` characters could be worth vectorising (if every one were of
        the kind that saves the most); when not, they need not be counted."""
        return count * max(VECTORISE_SAVES_US) > VECTORISE_FIXED_US

    def _left_to_the_planner(self, result: BatchPlan) -> BatchPlan:
        """Plan the characters ``result`` has not planned (``vectorised`` false) one at a time."""
        chars, paths = result.chars, result.paths
        for c in _idx(~result.vectorised).tolist():
            if c in result.others:
                continue  # (slowed down: planned already)
            segments = paths.segments[int(chars.path[c])]
            result.others[c] = self.one.plan_segment(chars.character(c), segments, int(chars.segment[c]))
        return result

    def _plan(self, chars: CharacterBatch, paths: PathTable) -> BatchPlan:  # noqa: PLR0915 - one pass, in order
        n = len(chars)
        st = chars.state
        left_all = paths.count[chars.path] - 1 - chars.segment
        seg_all = paths.first[chars.path] + chars.segment
        gaits = self.gait_ids
        ng = len(gaits)
        per = max(ng, 1)  # (row, gait) pairs are flat: row * per + gait column
        arrays: dict[str, np.ndarray] = {}
        vectorised = np.zeros(n, dtype=bool)

        def put(idx: np.ndarray, values: dict[str, np.ndarray]) -> None:
            for name, v in values.items():
                if name not in arrays:
                    shape = (n,) + v.shape[1:]
                    arrays[name] = _full(shape, -1, dtype=v.dtype) if name in ("turn_seq", "start_clip", "route_clip") \
                        else np.zeros(shape, dtype=v.dtype)
                arrays[name][idx] = v
            vectorised[idx] = True

        # Standing characters (depth 0) and, for each gait they have no start into, the state after
        # the first clip of the route to it (depth 1).
        idle = _idx(~chars.moving & self.stance[st])
        s0, seg0, facing0, offset0 = st[idle], seg_all[idle], chars.facing[idle], chars.offset[idle]
        rem0 = paths.length[seg0] - offset0
        allowed0 = self.g_allowed.take(paths.flags[seg0] & GAIT_FLAGS, axis=0)
        route0 = allowed0 & self.g_route_new.take(s0, axis=0) & (rem0 >= 1e-6)[:, None]
        rf = _idx(route0.ravel())
        ri = rf // per
        rg = rf - ri * per
        first = self.g_route_first.ravel()[s0[ri] * per + rg]
        m0, m1 = len(idle), len(ri)
        owner = np.concatenate([idle, idle[ri]])
        stance = np.concatenate([s0, self.clip_dst[first]])
        sure = self.angles_ok and paths.bounded and chars.bounded  # every angle here in [-180, 180]
        facing = np.concatenate([facing0, _wrap(facing0[ri] + self.clip_turn[first], not sure)])
        offset = np.concatenate([offset0, offset0[ri] + self.step_hypot[first]])
        visited = np.concatenate([_full(m0, -1, np.int64), s0[ri]])
        seg, left = seg_all[owner], left_all[owner]
        length, heading = paths.length[seg], paths.heading[seg]
        remaining = length - offset
        goes_on = (left > 0) & ((paths.end_flags[seg] & (STOP | FAILSAFE)) == 0)
        need = _wrap(heading - facing, not sure)
        # A step: the direct transition back into the stance nearest the distance and direction.
        # (only the steps that can be within reach of the direction: ``step_slot``; only for the rows
        # whose length left a step can be warped to: no step fits past 1.4 times its length)
        near = _idx((remaining >= 1e-6) & (remaining <= self.step_reach[stance])
                    & self.step_ok.ravel()[(paths.flags[seg] & GAIT_FLAGS) * len(self.stance) + stance])
        step_clip = _full(m0 + m1, -1, dtype=np.int64)
        direct = _full(m0 + m1, np.inf)
        if len(near):
            nd = need[near]
            at = stance[near] * 360 + np.minimum(np.floor(nd + 180.0), 359.0).astype(np.int64)
            step = self.step_slot_len.take(at, axis=0)
            slot = self.step_slot.take(at, axis=0)
            miss = np.abs(rem360(self.step_slot_angle.take(at, axis=0) - nd[:, None] + 180.0, not self.angles_ok,
                                 True) - 180.0)
            warp = np.abs(remaining[near][:, None] / step - 1.0)
            fits = (slot >= 0) & (step > 1e-6) & (miss <= DIRECT_ANGLE_DEG) & (warp <= DIRECT_WARP)
            cost = np.where(fits, self.step_slot_dur.take(at, axis=0) + STEP_WARP_WEIGHT * warp
                            + CORRECTION_COST_PER_DEG * miss, np.inf)
            pick = cost.argmin(axis=1) + np.arange(len(near)) * cost.shape[1]  # flat
            step_clip[near] = slot.ravel()[pick]
            direct[near] = cost.ravel()[pick] + np.where(goes_on[near], STOP_COST, 0.0)
        # no step points the right way: a turn in place toward the way first (``Planner._turned_step``)
        step_turns = _full(m0 + m1, self.no_turn, dtype=np.int64)  # rows of ``tt_rows``
        step_facing = facing.copy()
        if len(near):
            tn = near[~np.isfinite(direct[near]) & self.has_turns[stance[near]]]
            if len(tn):
                self._turned_steps(tn, stance, need, remaining, facing, goes_on, sure, direct, step_clip, step_turns,
                                   step_facing)
        # Starts: every (standing state, allowed gait with a start from its stance) pair.
        allowed = self.g_allowed.take(paths.flags[seg] & GAIT_FLAGS, axis=0)
        # (a pair whose shortest start and shortest end clip cannot both fit is left out: it would find nothing)
        alpha = _wrap(paths.heading[np.where(left == 0, seg, seg + 1)] - heading, not paths.bounded)
        # a passed corner may be offered (its room is 0): shallow, or an arc of any gait fits
        nx_ = np.where(left == 0, seg, seg + 1)
        passes = goes_on & ((np.abs(alpha) <= PASS_TURN_DEG)
                            | arc_fits_array(self.arc_min, paths.ux[seg], paths.uy[seg], paths.ux[nx_], paths.uy[nx_],
                                             paths.length[seg], paths.length[nx_]))
        room = remaining[:, None] - self.g_shortest_start.take(stance, axis=0)
        fit = room - np.where(passes[:, None], 0.0, self.shortest_end[gaits][None, :]) >= -1e-6
        af = _idx((allowed & self.g_has_starts.take(stance, axis=0) & (remaining >= 1e-6)[:, None] & fit).ravel())
        ai = af // per
        ag = af - ai * per
        npair = len(ai)
        pair = _full((m0 + m1) * per, -1, dtype=np.int64)  # by row * per + gait column
        pair[af] = np.arange(npair)
        mov = _idx(chars.moving & self.moving_gait[st])
        # every plan ``_fill`` made (a part per pass, rows counted across the parts), which moving
        # characters' they are, and each started pair's row in them
        fills: list[dict[str, np.ndarray]] = []
        moving_to: list[np.ndarray] = []
        moving_from: list[np.ndarray] = []
        moving_rank: list[np.ndarray] = []
        pair_row = _full(npair, -1, dtype=np.int64)
        pair_cost = _full(npair, np.inf)
        pair_found = np.zeros(npair, dtype=bool)
        pair_start = _full(npair, -1, dtype=np.int64)
        pair_turns = _full(npair, self.no_turn, dtype=np.int64)  # rows of tt_rows

        def evaluate(pairs: np.ndarray, moving: np.ndarray) -> None:
            """Score and fill the given start pairs (and moving characters) in one pass."""
            rp = ai[pairs]
            ways = self._ways(gaits[ag[pairs]], stance[rp], heading[rp], facing[rp], need[rp], remaining[rp],
                              sure) if len(pairs) else {}
            k = len(moving)
            pad = _full((k, 2 if len(pairs) else 0), np.inf)  # moving characters have one way in
            gait = np.concatenate([st[moving], gaits[ag[pairs]]])
            seg_r = np.concatenate([seg_all[moving], seg[ai[pairs]]])
            left_r = np.concatenate([left_all[moving], left[ai[pairs]]])
            rest = np.concatenate([(paths.length[seg_all[moving]] - chars.offset[moving])[:, None], pad], axis=1)
            phase = np.concatenate([chars.phase[moving][:, None], pad], axis=1)
            base = np.concatenate([np.zeros((k, 1)), pad], axis=1)
            if len(pairs):
                rest = np.concatenate([rest, ways["rest"]])
                phase = np.concatenate([phase, ways["phase"]])
                base = np.concatenate([base, ways["base"]])
            best = self._score(gait, seg_r, left_r, rest, phase, base, paths)
            found = best["rows"]
            way = best["way"]
            at = found * rest.shape[1] + way  # (row, way in), flat
            fill = self._fill(gait[found], seg_r[found], left_r[found], rest.ravel()[at], phase.ravel()[at],
                              best["col"], best["d"], best["s"], best["rate"], best["ok"], base.ravel()[at],
                              best["alpha"], paths, best["shift"])
            offset = sum(len(q["cost"]) for q in fills)
            fills.append(fill)
            moved = int(found.searchsorted(k))  # the moving characters' rows come first
            moving_to.append(moving[found[:moved]])
            moving_from.append(offset + np.arange(moved))
            moving_rank.append(best["rank"][:moved])
            if not len(pairs):
                return
            p = pairs[found[moved:] - k]
            pair_row[p] = offset + moved + np.arange(len(p))
            pair_cost[p] = fill["cost"][moved:]
            pair_found[p] = True
            w = way[moved:]
            at = (found[moved:] - k) * 3 + w  # (pair, way in), flat
            pair_start[p] = ways["start"].ravel()[at]
            pair_turns[p] = ways["turns_all"][at]

        # Branch and bound over the gaits, in two passes: each standing character's gait of least
        # lower bound (``Planner._idle_options``' gait bound) with the moving characters; then only the pairs whose
        # bound is not above the best option found (others cannot win or tie), and the routes not
        # bounded out by it (a superset of those the planner explores: the final choice is exact).
        if npair <= SINGLE_PASS_PAIRS:  # few: one pass over all (a second pass costs more than it saves)
            evaluate(np.arange(npair), mov)
            firsts = np.zeros(0, dtype=np.int64)
        else:
            firsts = self._first_pass(stance, gaits, ai, ag, pair, remaining, goes_on, m0, evaluate, mov)
        options = _full((m0 + m1, 1 + ng), np.inf)
        options[:, 0] = direct
        opt_at = ai * (1 + ng) + 1 + ag  # a pair's place in ``options``, flat
        done = _idx(pair_found)
        options.ravel()[opt_at[done]] = pair_cost[done]
        if npair > SINGLE_PASS_PAIRS:
            best1 = _row_min(options[:m0])
            owner_best = np.concatenate([best1, best1[ri]])
            later_bound = self.g_route_time.ravel()[s0[ri] * per + rg] + rem0[ri] / self.top_speed[gaits[rg]]
            open_route = np.concatenate([np.zeros(m0, dtype=bool),
                                         ~(np.isfinite(best1[ri]) & (later_bound >= best1[ri]))])
            second = np.ones(npair, dtype=bool)
            second[firsts] = False
            lb = self._gait_bounds(stance[ai], gaits[ag], remaining[ai], ~goes_on[ai])
            # a pair after a stance change costs that clip too (its options are the block's, plus it)
            change = np.concatenate([np.zeros(m0), self.dur[first]])
            second &= (change[ai] + lb) - 1e-9 <= owner_best[ai]
            second &= np.where(ai < m0, True, open_route[ai])
            evaluate(_idx(second), np.zeros(0, dtype=np.int64))
            done = _idx(pair_found)
            options.ravel()[opt_at[done]] = pair_cost[done]
        # after a stance change, a second one: the planner's (all gaits at once: a row found to need
        # one stays so, whichever gait found it first)
        best_here = _row_min(options)[:, None]
        dst = self.g_route_dst.take(stance, axis=0)
        bound = self.g_route_time.take(stance, axis=0) + remaining[:, None] / self.top_speed[gaits][None, :]
        again = allowed & ~self.g_has_starts.take(stance, axis=0) & ~(np.isfinite(best_here) & (bound >= best_here)) \
            & self.g_route_away.take(stance, axis=0) & (dst != visited[:, None])
        fallback = (remaining < 1e-6) | (_row_any(again) & (visited >= 0))
        # Standing characters: their own options, then (gait by gait, unless bounded out) a route's.
        columns = [options[:m0]]
        best0 = _row_min(options[:m0])
        fallback0 = fallback[:m0].copy()
        inner = _full(m0 * per, -1, dtype=np.int64)  # depth-1 row per (character, gait), flat
        inner[rf] = m0 + np.arange(m1)
        # a stance change is asked for only when no allowed gait has a start from the stance
        unasked = np.where(_row_any(allowed0 & self.g_has_starts.take(s0, axis=0)), UNASKED_STANCE_COST, 0.0)
        for col, g in enumerate(gaits):
            bound = self.route_time[s0, g] + rem0 / self.top_speed[g]
            explore = _idx(route0[:, col] & ~(np.isfinite(best0) & (bound >= best0)) & ~fallback[:m0])
            block = _full((m0, 1 + ng), np.inf)
            r1 = inner[explore * per + col]
            block[explore] = (options.take(r1, axis=0) + self.dur[first[r1 - m0]][:, None]) + unasked[explore][:, None]
            fallback0[explore] |= fallback[r1]
            columns.append(block)
            best0 = np.minimum(best0, _row_min(block))
        costs = np.concatenate(columns, axis=1)
        choice = costs.argmin(axis=1) if m0 else np.zeros(0, dtype=np.int64)
        chosen = costs.ravel()[np.arange(m0) * costs.shape[1] + choice]
        k = _idx(np.isfinite(chosen) & ~fallback0)
        blocks, cols = choice[k] // (1 + ng), choice[k] % (1 + ng)
        row = np.where(blocks == 0, k, inner[k * per + np.maximum(blocks - 1, 0)])
        routed = blocks > 0
        d = cols == 0
        if d.any():
            r = row[d]
            put(idle[k[d]], {"kind": _full(len(r), PLAN_DIRECT, np.int64), "clip": step_clip[r],
                             "cost": chosen[k[d]], "end_state": stance[r], "end_x": paths.end_x[seg[r]],
                             "end_y": paths.end_y[seg[r]], "end_heading": step_facing[r],
                             "turn_seq": self.tt_rows.take(step_turns[r], axis=0),
                             "end_moving": np.zeros(len(r), dtype=bool), "end_phase": np.zeros(len(r)),
                             "end_offset": np.zeros(len(r))})
        # The moving characters' plans and the chosen starts', from the fills in one gather each
        started = ~d
        r = row[started]
        pidx = pair[r * per + cols[started] - 1]
        moving_done = np.concatenate(moving_to) if moving_to else np.zeros(0, dtype=np.int64)
        to = np.concatenate([moving_done, idle[k[started]]])
        if len(to):
            plans = fills[0] if len(fills) == 1 else \
                {name: np.concatenate([q[name] for q in fills]) for name in fills[0]}
            at = np.concatenate(moving_from + [pair_row[pidx]])
            put(to, {name: v[at] for name, v in plans.items()} | {"kind": np.concatenate(
                [_full(len(moving_done), PLAN_MOVING, np.int64), _full(len(r), PLAN_START, np.int64)])})
        if len(r):
            put(idle[k[started]], {"start_clip": pair_start[pidx], "cost": chosen[k[started]],
                                   "turn_seq": self.tt_rows.take(pair_turns[pidx], axis=0)})
        if routed.any():
            put(idle[k[routed]], {"route_clip": first[row[routed] - m0]})
        # Nothing fits: the fail-safe (turn toward the target, step there).
        f = _idx(~np.isfinite(chosen) & ~fallback0 & self.fs_ok[s0])
        if len(f):
            put(idle[f], self._failsafe(s0[f], seg_all[idle[f]], chars.facing[idle[f]], chars.offset[idle[f]], paths,
                                        sure))
        result = BatchPlan(self.core, chars, paths, vectorised, {}, arrays)
        # Moving characters whose own best end is a stop at a corner the path goes on, in a gait that
        # may slow down before it: the planner's slow-down (``SegmentPlanner.slow_down``), against the
        # stop's rank from this pass, one at a time; the stop stays where slowing down is no better.
        if self.slows.any() and moving_to:
            done_m = np.concatenate(moving_to)
            rank_m = np.concatenate(moving_rank)
            g_m, s_m = st[done_m], seg_all[done_m]
            goes_on_m = (left_all[done_m] > 0) & ((paths.end_flags[s_m] & (STOP | FAILSAFE | JUMP)) == 0)
            left_m = paths.length[s_m] - chars.offset[done_m]
            ask = _idx(self.slows[g_m] & goes_on_m & ~arrays["end_moving"][done_m]
                       & (left_m >= self.slow_room[g_m] - 1e-6))
            for c, rank in zip(done_m[ask].tolist(), rank_m[ask].tolist(), strict=True):
                segments = paths.segments[int(chars.path[c])]
                slowed = self.one.slow_down(chars.character(c), segments, int(chars.segment[c]), rank)
                if slowed is not None:
                    vectorised[c] = False
                    result.others[c] = slowed
        return self._left_to_the_planner(result)

    def _turned_steps(self, tn: np.ndarray, stance: np.ndarray, need: np.ndarray, remaining: np.ndarray,
                      facing: np.ndarray, goes_on: np.ndarray, sure: bool, direct: np.ndarray, step_clip: np.ndarray,
                      step_turns: np.ndarray, step_facing: np.ndarray) -> None:
        """``Planner._turned_step`` for rows ``tn`` (no step within the angle): each step whose length
        warps to the distance and that is nearer the facing than the way, after the turn in place
        nearest pointing it the way (``_TurnFinder``), the cheapest (first of equals); written into
        ``direct``, ``step_clip``, ``step_turns`` and ``step_facing`` (the facing after the turns,
        wrapped clip by clip as ``after_direct`` does)."""
        st, nd, rem = stance[tn], need[tn], remaining[tn]
        clips, length = self.step_clip.take(st, axis=0), self.step_len.take(st, axis=0)
        angle, dur = self.step_angle.take(st, axis=0), self.step_dur.take(st, axis=0)
        width = clips.shape[1]
        real = (clips >= 0) & (length > 1e-6)
        warp = np.abs(rem[:, None] / np.where(real, length, 1.0) - 1.0)
        ok = real & ~(np.abs(angle) >= np.abs(nd)[:, None]) & (warp <= DIRECT_WARP)
        to = _wrap(nd[:, None] - angle).ravel()
        rows = st.repeat(width)
        sq = rows * self.tt_total.shape[1] + self.tt_find.find(rows, to)
        count = self.tt_len_at[sq].reshape(-1, width)
        total = self.tt_total_at[sq].reshape(-1, width)
        miss = np.abs(((angle - (nd[:, None] - total)) + 180.0) % 360.0 - 180.0)
        ok &= (count > 0) & (miss <= DIRECT_ANGLE_DEG)
        cost = np.where(ok, (((self.tt_dur_at[sq].reshape(-1, width) + EXTRA_COST * count) + dur)
                             + STEP_WARP_WEIGHT * warp) + CORRECTION_COST_PER_DEG * miss, np.inf)
        pick = cost.argmin(axis=1)
        at = np.arange(len(tn)) * width + pick
        found = np.isfinite(cost.ravel()[at])
        f = tn[found]
        if not len(f):
            return
        at = at[found]
        direct[f] = cost.ravel()[at] + np.where(goes_on[f], STOP_COST, 0.0)
        step_clip[f] = clips.ravel()[at]
        step_turns[f] = sq[at]
        after = facing[f].copy()
        seq = self.tt_rows.take(sq[at], axis=0)
        for j in range(seq.shape[1]):
            q = seq[:, j] >= 0
            after = np.where(q, _wrap(after + self.clip_turn[np.where(q, seq[:, j], 0)], not sure), after)
        step_facing[f] = after

    def _first_pass(self, stance: np.ndarray, gaits: np.ndarray, ai: np.ndarray, ag: np.ndarray, pair: np.ndarray,
                    remaining: np.ndarray, goes_on: np.ndarray, m0: int, evaluate: Callable, mov: np.ndarray,
                    ) -> np.ndarray:
        """The first pass of the gait branch and bound: each standing character's (depth 0) start pair
        of least gait bound, scored with the moving characters. Returns the pairs scored."""
        lb = self._gait_bounds(stance[ai], gaits[ag], remaining[ai], ~goes_on[ai])
        per = max(len(gaits), 1)  # ``pair`` is by row * per + gait column
        grid = _full(len(pair), np.inf)
        grid[ai * per + ag] = lb
        lowest = grid[:m0 * per].reshape(m0, per).argmin(axis=1) if m0 else np.zeros(0, dtype=np.int64)
        firsts = pair[np.arange(m0) * per + lowest]
        firsts = firsts[firsts >= 0]
        evaluate(firsts, mov[:0])
        evaluate(firsts[:0], mov)  # apart: a moving character has one way in, a standing one three
        return firsts

    def _gait_bounds(self, stance: np.ndarray, gait: np.ndarray, remaining: np.ndarray,
                     stops_only: np.ndarray) -> np.ndarray:
        """``Planner._idle_options``' gait bound for many (stance, gait) pairs."""
        distance = remaining - self.widest_start[stance, gait] - self.longest_end[gait]
        v = self.speed[gait]
        d = np.where(distance > 1e-9, distance / v, 0.0)
        travel = least_travel_array(d, self.s_hi[gait])
        return self.quickest_start[stance, gait] + travel + np.where(stops_only, self.quickest_stop[gait], 0.0)

    def _failsafe(self, stance: np.ndarray, seg: np.ndarray, facing: np.ndarray, offset: np.ndarray,
                  paths: PathTable, sure: bool) -> dict[str, np.ndarray]:
        """``Planner._failsafe`` for many characters: the fail-safe turn sequence nearest the
        direction, then as many longest fail-safe steps as cover the rest (each warped to fit)."""
        heading = paths.heading[seg]
        angle = _wrap(heading - facing, not sure)
        sq = stance * self.fs_total.shape[1] + self.fs_find.find(stance, angle)
        seq = self.fs_clips.reshape(-1, 3).take(sq, axis=0)
        after, spent = facing, self.fs_spent.ravel()[sq]
        for j in range(int(self.fs_turns.ravel()[sq].max(initial=0))):  # turn by turn, as the actions are made
            t = seq[:, j]
            after = np.where(t >= 0, _wrap(after + self.clip_turn[t], not sure), after)
        remaining = paths.length[seg] - offset
        step = self.fs_step[stance]
        count = np.where(remaining > 1e-6, np.maximum(1, np.ceil(remaining / self.fs_step_len[stance] - 1e-9)), 0)
        count = count.astype(np.int64)
        for k in range(int(count.max(initial=0))):
            spent = np.where(k < count, spent + self.dur[step], spent)
        return {"kind": _full(len(stance), PLAN_FAILSAFE, np.int64), "clip": step, "turn_seq": seq, "steps": count,
                "cost": FAILSAFE_COST + spent, "end_state": stance, "end_x": paths.end_x[seg],
                "end_y": paths.end_y[seg], "end_heading": after, "end_moving": np.zeros(len(stance), dtype=bool),
                "end_phase": np.zeros(len(stance)), "end_offset": np.zeros(len(stance))}

    def _ways(self, g: np.ndarray, stance: np.ndarray, heading: np.ndarray, facing: np.ndarray, need: np.ndarray,
              remaining: np.ndarray, sure: bool = False) -> dict[str, np.ndarray]:
        """The ways into gait ``g`` for many standing states (``Planner._start_options``): the three
        starts nearest the direction (stable order), each after a turn in place if more than the cap
        off, with the length left after it, its foot phase and its cost so far (inf if unusable)."""
        sg = stance * len(self.stance) + g  # (stance, gait), flat
        clips = self.start_rows.take(sg, axis=0)  # (need: the direction off the facing, wrapped)
        off = np.abs(rem360(self.start_dirs.take(sg, axis=0) - need[:, None] + 180.0, not self.angles_ok, True)
                     - 180.0)
        miss = np.where(clips >= 0, off, np.inf)
        nearest = np.argsort(miss, axis=1, kind="stable")[:, :3] + (np.arange(len(clips)) * self.start_width)[:, None]
        clip3, miss3 = clips.ravel()[nearest], miss.ravel()[nearest]
        real = (clip3 >= 0) & np.isfinite(miss3)
        # a turn in place first, for a start more than the cap off (only those are looked at); the
        # (pair, way in) arrays flat; ``turns_all``: the sequence's row of ``tt_rows``
        after_at = facing.repeat(3)
        extra_at = np.zeros(clip3.size)
        turns = _full(clip3.size, self.no_turn, dtype=np.int64)
        tf = _idx((real & (miss3 > self.cap) & self.has_turns[stance][:, None]).ravel())
        if len(tf):
            ti = tf // 3
            st = stance[ti]
            angle = _wrap((heading[ti] - self.dirs[clip3.ravel()[tf]]) - facing[ti], not sure, wide=True)
            sq = st * self.tt_total.shape[1] + self.tt_find.find(st, angle)
            count = self.tt_len_at[sq]
            turned = count > 0
            after_at[tf] = np.where(turned, _wrap(facing[ti] + self.tt_total_at[sq]), facing[ti])
            extra_at[tf] = np.where(turned, self.tt_dur_at[sq] + EXTRA_COST * count, 0.0)
            turns[tf] = np.where(turned, sq, self.no_turn)
        after, extra = after_at.reshape(-1, 3), extra_at.reshape(-1, 3)
        correction = _wrap((heading[:, None] - after) - self.dirs[clip3], not sure, wide=True)  # after: wrapped
        # a start within its correction covers the direction: no turn in place before another
        usable = real & (np.abs(correction) <= 90.0) & ~((miss3[:, :1] <= self.cap) & (miss3 > self.cap))
        base = ((extra + self.dur[clip3]) + CORRECTION_COST_PER_DEG * np.abs(correction)) \
            + OVER_CAP_COST_PER_DEG * np.maximum(0.0, np.abs(correction) - self.cap)
        return {"base": np.where(usable, base, np.inf), "rest": remaining[:, None] - self.space[clip3],
                "phase": self.after_start[clip3], "start": clip3, "turns_all": turns}


def batch_of(requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> tuple[CharacterBatch, PathTable]:
    """(state, segments, i) requests as a batch: the characters, and their paths (each list of
    segments once)."""
    paths: list[list[Segment]] = []
    seen: dict[int, int] = {}
    ids = []
    for _state, segments, _i in requests:
        if id(segments) not in seen:
            seen[id(segments)] = len(paths)
            paths.append(segments)
        ids.append(seen[id(segments)])
    return (CharacterBatch.from_states([r[0] for r in requests], ids, [r[2] for r in requests]),
            PathTable.from_segments(paths))


def plan_batch(planner: SegmentPlanner | BatchPlanner,
               requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> BatchPlan:
    """Plan each (state, segments, i) as one batch (a ``BatchPlanner`` kept, or one made for the
    planner), the cheapest way (``BatchPlanner.plan``'s ``cheapest``)."""
    batcher = planner if isinstance(planner, BatchPlanner) else BatchPlanner(planner)
    chars, paths = batch_of(requests)
    return batcher.plan(chars, paths, cheapest=True)


__all__ = ["BatchPlan", "BatchPlanner", "CharacterBatch", "PathTable", "Stacks", "batch_of", "flag_bits",
           "plan_batch"]
