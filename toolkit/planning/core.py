"""The planning tables: what both planning drivers read of a compiled set, read once.

``PlanTables(tables)`` holds the compiled columns as numpy arrays (for the batch driver) and as plain
Python lists and tuples per state (for the one-character search, where a handful of candidates
makes numpy's per-call overhead the whole cost), and what is derived from them once: each gait's
end columns (``ends.end_columns``), its stops and turning clips, each stance's steps, starts and
turn-in-place sequences, the phases after clips, the gait bounds' figures. The one-character search
(``planner.Planner``) and the batch driver (``batch.BatchPlanner``) both read this object and
nothing private of each other.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import NamedTuple, Protocol

import numpy as np

from ..compile.tables import Tables
from ..kinds import ClipKind, EndKind, StateKind, TransferKind
from .costs import (
    PASS_TURN_DEG,
    START_CORRECTION_DEG,
    STOP_WARP,
    TURN_CORRECTION_DEG,
    arc_radius,
    steer_per_m,
    turn_rate_limit,
)
from .ends import KIND_OF_CODE, OFFER_OF_CODE, EndColumn, EndTable, Offer, end_columns
from .fitting import GaitRow, ramp_of
from .model import CharacterState, Segment, SegmentPlan

EndRow = tuple[EndKind, int, float, float, int, float, float, float]
"""A row of the one-character search's end table: (end kind, clip, before, carry, entry foot, fixed
cost, extra distance the feet are fitted over, warp: how far its clip may play longer or shorter
than its space, ``EndColumn.warp``)."""

Fit = tuple[float, float, bool] | tuple[float, float, bool, float]
"""A transfer's fit: (speed scale, playback rate, the entry foot lands), and for a warped stop its
shift (metres it plays longer than its space: ``ends.stop_shift``) as a fourth element."""


class TurnPost(NamedTuple):
    """A gait's turning clip into a gait: the clip, the gait after, its turn, half its space, its end kind."""

    clip: int
    to: int
    turn: float
    half: float
    kind: EndKind


def _total(values: list[float], clips: list[int]) -> float:
    """The sum of ``values`` over ``clips``, added left to right (the same float as a plain loop)."""
    out = 0.0
    for c in clips:
        out += values[c]
    return out


class PlanTables:
    """A compiled set as the planning drivers read it (see the module's docstring)."""

    def __init__(self, tables: Tables) -> None:  # noqa: PLR0915 - one pass over the tables, in order
        self.t = tables
        c = tables.clips
        s = tables.states
        # numpy columns
        self.kind = c["kind"].astype(np.int64)
        self.src = c["from"].astype(np.int64)
        self.dst_array = c["to"].astype(np.int64)
        self.space_array = c["space"]
        self.duration = c["duration"]
        self.turn_array = c["turn"]
        self.direction = c["direction"]
        self.disp_array = c["displacement"]
        self.entry_array = c["entry_foot"].astype(np.int64)
        self.exit_array = c["exit_foot"].astype(np.int64)
        self.final_array = c["final"].astype(bool)
        self.state_kind = s["kind"].astype(np.int64)
        self.stance_of = s["stance"].astype(np.int64)
        self.tkind_array = s["transfer_kind"].astype(np.int64)
        self.speed_array = s["speed"]
        self.cycle_array = s["cycle_length"]
        self.phases = np.stack([s["left_phase"][:, 0], s["right_phase"][:, 0]], axis=1)
        self.scale_limits = s["speed_scale"]
        self.rate_limits = s["playback_rate"]
        self.names: list[str] = tables.clip_names
        self.state_names: list[str] = tables.state_names
        self.state_flags = tables.flags
        self.tolerance = float(tables.derived.get("failsafe_turn_tolerance_deg", 30.0))
        self.turn_warp = float(tables.derived.get("turn_warp_deg", TURN_CORRECTION_DEG))
        """How far a turning clip may be warped (the set's ``turn_warp_deg``)."""
        self.stop_warp = float(tables.derived.get("stop_warp", STOP_WARP))
        """How far a stop may play longer or shorter than its space, as a fraction of it (the set's ``stop_warp``)."""
        declared = list(tables.derived.get("turn_rate_deg_s") or [0.0] * len(tables.state_names))
        self.turn_rate: list[float] = [turn_rate_limit(float(v), float(d)) if v > 0 else 0.0
                                       for v, d in zip(self.speed_array.tolist(), declared, strict=True)]
        """Per state, its loop's turn-rate limit in degrees per second (0: it does not move)."""
        self.arc: list[float] = [arc_radius(float(v), r) if r > 0 else 0.0
                                 for v, r in zip(self.speed_array.tolist(), self.turn_rate, strict=True)]
        """Per state, the radius of the arc its loop passes a corner along (``costs.arc_fits``)."""
        self.arc_array = np.array(self.arc, dtype=np.float64)
        self.steer_per_m: list[float] = [steer_per_m(float(v), r)
                                         for v, r in zip(self.speed_array.tolist(), self.turn_rate, strict=True)]
        """Per state, the degrees its loop may steer per metre left after a turning clip (``costs.steer_per_m``)."""
        self.steer_per_m_array = np.array(self.steer_per_m, dtype=np.float64)
        loops: dict[int, int] = {}
        for clip in range(len(self.names)):
            if self.kind[clip] == ClipKind.LOOP:
                loops.setdefault(int(self.src[clip]), clip)
        # plain Python, per clip and per state (the same values)
        self.kinds: list[int] = self.kind.tolist()
        self.srcs: list[int] = self.src.tolist()
        self.dst: list[int] = self.dst_array.tolist()
        self.space: list[float] = self.space_array.tolist()
        self.dur: list[float] = self.duration.tolist()
        self.turn: list[float] = self.turn_array.tolist()
        self.dir: list[float] = self.direction.tolist()
        self.entry: list[int] = self.entry_array.tolist()
        self.exit: list[int] = self.exit_array.tolist()
        self.final: list[bool] = self.final_array.tolist()
        self.skind: list[int] = self.state_kind.tolist()
        self.tkind: list[int] = self.tkind_array.tolist()
        self.speed: list[float] = self.speed_array.tolist()
        self.cycle: list[float] = self.cycle_array.tolist()
        self.disp: list[list[float]] = self.disp_array.tolist()
        nstates = len(self.state_names)
        nclips = len(self.names)
        self.rows: list[list[tuple[int, ...]]] = []
        """Per state, its candidate clips by ``ClipKind`` (idle .. direct)."""
        for st in range(nstates):
            row = [int(v) for v in tables.candidates.row(st)]
            self.rows.append([tuple(cl for cl in row if self.kinds[cl] == k) for k in range(ClipKind.UNUSED)])
        self.gait: list[GaitRow] = []
        phases = self.phases.tolist()
        for st in range(nstates):
            s_lo, s_hi = (float(v) for v in self.scale_limits[st])
            p_lo, p_hi = (float(v) for v in self.rate_limits[st])
            self.gait.append((self.speed[st], self.cycle[st], s_lo, s_hi, p_lo, p_hi, (phases[st][0], phases[st][1]),
                              ramp_of(float(s["rate_change_per_s"][st]))))
        self.then_first = [-1] * nclips
        self.then_len = [0.0] * nclips
        self.then_dur = [0.0] * nclips
        for cl in range(nclips):
            follow = tables.then.row(cl)
            if len(follow):
                f = int(follow[0])
                self.then_first[cl] = f
                self.then_len[cl] = float(np.hypot(*self.disp_array[f]))
                self.then_dur[cl] = self.dur[f]
        self.gaits: list[int] = [i for i in range(nstates)
                                 if self.skind[i] == StateKind.TRANSFER and self.tkind[i] == TransferKind.GAIT]
        # Per state: its end columns (ends.py), and from them its stops (always offered; the least
        # room one needs), turning clips into gaits and take-offs, in column order.
        self.columns: list[list[EndColumn]] = [end_columns(self, st) for st in range(nstates)]
        self.stop_columns = [[c for c in cols if OFFER_OF_CODE[c.code] is Offer.ALWAYS] for cols in self.columns]
        """Per state, the columns always offered (stops)."""
        self.min_stop: list[float] = [min((c.before - c.warp for c in cols), default=math.inf)
                                      for cols in self.stop_columns]
        """Per state, the least room a stop needs (a warped stop shrunk as far as it may be)."""
        self.turn_posts: list[list[TurnPost]] = [
            [TurnPost(c.clip, c.to, c.turn, c.before, KIND_OF_CODE[c.code]) for c in cols
             if OFFER_OF_CODE[c.code] is Offer.MATCHING_TURN] for cols in self.columns]
        self.takeoff_columns = [[c for c in cols if OFFER_OF_CODE[c.code] is Offer.JUMP_FLAG] for cols in self.columns]
        self.fasters: list[list[int]] = [
            [c for c in (self.rows[g][ClipKind.POSTTRANSFER] if g in self.gaits else [])
             if self.skind[self.dst[c]] == StateKind.TRANSFER and self.tkind[self.dst[c]] == TransferKind.GAIT
             and abs(self.turn[c]) <= PASS_TURN_DEG and self.speed[self.dst[c]] > self.speed[g]]
            for g in range(nstates)]
        """Per gait, its clips into a faster gait with no turn (a walk's into the run): what a character
        slowed down for a corner speeds up with after it (``Planner._speed_tail``)."""
        self.final_stop_rows: list[list[EndRow]] = [
            [(KIND_OF_CODE[c.code], c.clip, c.before, c.carry, c.foot, c.fixed, 0.0, c.warp) for c in cols]
            for cols in self.stop_columns]
        """Per gait: its stops as end-table rows (all a final segment offers)."""
        self.loop_clip = [loops.get(st, -1) for st in range(nstates)]
        """Per state, its first loop clip (-1 if none)."""
        self.loop_names = [self.names[c] if c >= 0 else self.state_names[st] for st, c in enumerate(self.loop_clip)]
        """The clip name a transfer in the state plays (its first loop; the state's name if it has none)."""
        self.route_time: list[list[float]] = np.asarray(tables.route_cost["time"], dtype=np.float64).tolist()
        self.top_speed = [float(self.speed_array[st]) * float(self.scale_limits[st][1]) for st in range(nstates)]
        self.after_post = [self.phase_after_post(cl) for cl in range(nclips)]
        self.after_start = [self.phase_after_start(cl) for cl in range(nclips)]
        self.cap = max(START_CORRECTION_DEG, self.tolerance)
        """How far a start is steered before a turn in place is tried first (a set whose starts and
        turns are coarse says so with its fail-safe tolerance)."""
        # Per stance: the direct clips back into it (steps), with length, angle and duration.
        lengths = np.hypot(self.disp_array[:, 0], self.disp_array[:, 1]).tolist() if nclips else []
        angles = np.degrees(np.arctan2(self.disp_array[:, 1], self.disp_array[:, 0])).tolist() if nclips else []
        self.step_lengths: list[float] = lengths
        self.steps: list[list[tuple[int, float, float, float]]] = []
        for st in range(nstates):
            self.steps.append([(cl, lengths[cl], angles[cl], self.dur[cl])
                               for cl in self.rows[st][ClipKind.DIRECT] if self.dst[cl] == st])
        self.starts: dict[tuple[int, int], tuple[int, ...]] = {}
        for st in range(nstates):
            for cl in self.rows[st][ClipKind.PRETRANSFER]:
                self.starts.setdefault((st, self.dst[cl]), ())
                self.starts[(st, self.dst[cl])] += (cl,)
        # For the gait bound: the quickest start's duration and the widest start's space, the most
        # room any end clip of a gait takes before the end point, and its quickest stop.
        self.start_costs = {key: (min(self.dur[cl] for cl in clips), max(self.space[cl] for cl in clips))
                            for key, clips in self.starts.items()}
        self.longest_end = [max([c.before + c.warp for c in self.stop_columns[st]]
                                + [self.space[cl] for cl in self.rows[st][ClipKind.POSTTRANSFER]] + [0.0])
                            for st in range(nstates)]
        self.quickest_stop = [min([self.dur[c.clip] for c in self.stop_columns[st]], default=0.0)
                              for st in range(nstates)]
        self._combos: dict[tuple[int, bool], list[tuple[float, float, list[int]]]] = {}
        self._least_turns: dict[int, float] = {}
        self._gait_cache: dict[frozenset[str], list[int]] = {}
        self._fastest: dict[frozenset[str], tuple[list[int], float]] = {}

    @cached_property
    def end_table(self) -> EndTable:
        """The gaits' end columns as arrays (``ends.EndTable``)."""
        return EndTable(self)

    # -- by state -------------------------------------------------------------------------------------
    def clips_from(self, state: int, kind: int) -> np.ndarray:
        row = self.t.candidates.row(state)
        return row[self.kind[row] == kind]

    def allowed_gaits(self, flags: frozenset[str]) -> list[int]:
        """The gaits a segment with ``flags`` may be covered in (crouch, no_run and walk narrow them)."""
        cached = self._gait_cache.get(flags)
        if cached is not None:
            return cached
        gaits = self.gaits
        if "crouch" in flags:
            crouched = [g for g in gaits if "crouch" in self.state_names[int(self.stance_of[g])]]
            gaits = crouched or gaits
        if "no_run" in flags or "walk" in flags:
            slow = [g for g in gaits if self.speed_array[g] <= 2.0]
            gaits = slow or [min(gaits, key=lambda g: self.speed_array[g])] if gaits else gaits
        self._gait_cache[flags] = gaits
        return gaits

    def step_allowed(self, stance: int, flags: frozenset[str]) -> bool:
        """Whether a step (a direct transition) may be played in ``stance`` on a segment with
        ``flags``: the stance is one of the gaits' it allows (a crouch area is crossed crouched), or
        it allows none."""
        gaits = self.allowed_gaits(flags)
        return not gaits or any(int(self.stance_of[g]) == stance for g in gaits)

    def allowed_and_fastest(self, flags: frozenset[str]) -> tuple[list[int], float]:
        """The gaits a segment with ``flags`` allows, and the top speed among them (0 if none)."""
        got = self._fastest.get(flags)
        if got is None:
            allowed = self.allowed_gaits(flags)
            got = self._fastest[flags] = (allowed, max((self.speed[g] for g in allowed), default=0.0))
        return got

    # -- foot phases ------------------------------------------------------------------------------------
    def phase_after_start(self, clip: int) -> float:
        gait = self.dst[clip]
        foot = self.exit[clip]
        return self.gait[gait][6][foot] if foot >= 0 else 0.0

    def phase_after_post(self, clip: int) -> float:
        gait = self.dst[clip]
        if self.skind[gait] != StateKind.TRANSFER or self.cycle[gait] <= 0:
            return 0.0
        foot = self.entry[clip]
        base = self.gait[self.srcs[clip]][6][foot] if foot >= 0 else 0.0
        return (base + self.dur[clip] / self.cycle[gait]) % 1.0

    # -- turns in place -------------------------------------------------------------------------------
    def turn_table(self, stance: int, failsafe_only: bool) -> list[tuple[float, float, list[int]]]:
        """Every sequence of up to three turns in place (clip order not decreasing), as (total turn,
        duration, clips); of sequences with the same total only the quickest (the first of equals)."""
        key = (stance, failsafe_only)
        if key not in self._combos:
            if failsafe_only:
                pool = [int(c) for c in self.t.failsafe_turn.row(stance)]
            else:
                pool = [c for c in self.rows[stance][ClipKind.DIRECT]
                        if self.dst[c] == stance and abs(self.turn[c]) > 1e-6
                        and np.hypot(*self.disp_array[c]) < 1e-6]
            seqs: list[list[int]] = [[]]
            frontier: list[list[int]] = [[]]
            for _ in range(3):
                frontier = [f + [c] for f in frontier for c in pool if not f or c >= f[-1]]
                seqs += frontier
            kept: dict[float, tuple[float, float, list[int]]] = {}
            for q in seqs if pool else []:
                total, duration = _total(self.turn, q), _total(self.dur, q)
                if total not in kept or duration < kept[total][1]:
                    kept[total] = (total, duration, q)
            # in the order of each kept sequence's place among all, as an argmin over all would see them
            order = {id(q): n for n, q in enumerate(seqs)}
            self._combos[key] = sorted(kept.values(), key=lambda t: order[id(t[2])])
        return self._combos[key]

    def least_turn(self, stance: int) -> float:
        """The shortest duration of a non-empty turn in place from ``stance`` (inf if none)."""
        if stance not in self._least_turns:
            self._least_turns[stance] = min((d for _t, d, q in self.turn_table(stance, False) if q), default=math.inf)
        return self._least_turns[stance]

    def turn_to(self, stance: int, angle: float, failsafe_only: bool = False) -> list[int] | None:
        """Turn clips in place (up to three) whose sum is nearest ``angle``, quickest first; None if none.

        The miss is rounded as numpy rounds (x 1e6, to even, / 1e6) so that near-equal misses go to
        the quicker sequence."""
        table = self.turn_table(stance, failsafe_only)
        if not table:
            return None
        best, pick = math.inf, table[0][2]
        for total, duration, q in table:
            miss = abs((angle - total + 180.0) % 360.0 - 180.0)
            key = round(miss * 1e6) / 1e6 * 1e3 + duration
            if key < best:
                best, pick = key, q
        return list(pick)


class SegmentPlanner(Protocol):
    """What the batch driver needs of the one-character search: the tables it plans on,
    ``plan_segment`` for the characters the vectorised pass leaves and ``slow_down`` for those it
    ends with a stop where the path goes on (``planner.Planner`` is one)."""

    core: PlanTables

    def plan_segment(self, state: CharacterState, segments: list[Segment], i: int) -> SegmentPlan: ...

    def stop_foot_grids(self) -> dict[int, tuple[bool, ...]]:
        """Per turning clip, whether a stop that ends the path lands the wrong foot, per ``FOOT_GRID_M``
        of what is left after it (``Planner.stop_foot_grids``)."""
        ...

    def slow_down(self, state: CharacterState, segments: list[Segment], i: int, rank: float) -> SegmentPlan | None:
        """A moving character's slow-down before corner i + 1 where it ranks below ``rank`` (its own
        best end's, a stop's), as ``plan_segment`` would plan it; None where the stop stays."""
        ...


__all__ = ["EndRow", "Fit", "PlanTables", "SegmentPlanner", "TurnPost"]
