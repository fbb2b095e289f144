"""Batch planning: the next segment of many characters at once, vectorised over characters.

A game keeps its characters and their paths in flat arrays; so does this module. ``PathTable``
holds many paths' segments (geometry computed exactly as ``Segment`` computes it) and
``CharacterBatch`` many characters' states. ``BatchPlanner.plan`` plans, for every character moving
in a gait, the action stack of its current segment in one numpy pass over all characters and
all end options of their gaits (stops, a passed corner, turning clips, take-offs): the end table,
the look-ahead of a passed corner, the speed scale that puts the right foot down, the cost, the
argmin, and the actions and end state, as arrays (``BatchPlan``). The arithmetic is the same,
operation for operation, as ``Planner.plan_segment``'s, so the plans are the same (tested, to the
last bit): a plan read back with ``BatchPlan.segment_plan(k)`` equals the one-at-a-time plan.

Characters the vectorised pass does not cover are planned one at a time by the planner and
returned in the same ``BatchPlan``: idle characters (starts, steps, stance changes, turns in place),
characters in a traversal, a next segment shorter than every stop of a gait an end would leave the
character in (whether it can still be finished is a recursive look-ahead), and a segment where
nothing fits (the squeezed stop). ``BatchPlan.vectorised`` says which were which.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .model import Action, CharacterState, Segment, SegmentPlan
from .planner import (
    FEASIBILITY_DEPTH,
    FOOT_MISMATCH_COST,
    NOT_FINAL_COST,
    PASS_TURN_DEG,
    STOP_COST,
    TURN_CORRECTION_DEG,
    Planner,
)

CROUCH, NO_RUN, WALK, STOP, FAILSAFE, JUMP = 1, 2, 4, 8, 16, 32
FLAG_BITS = {"crouch": CROUCH, "no_run": NO_RUN, "walk": WALK, "stop": STOP, "failsafe": FAILSAFE, "jump": JUMP}
"""The flags the planner reads, as bits (other flags do not change a plan)."""
GAIT_FLAGS = CROUCH | NO_RUN | WALK
STOP_KIND, PASS_KIND, TURN_KIND, TRAVERSE_KIND = 0, 1, 2, 3
GOALS = ("stop", "pass", "turn", "traverse")
_FEET = {0: "left", 1: "right", -1: None}


def flag_bits(flags: frozenset[str]) -> int:
    bits = 0
    for name in flags:
        bits |= FLAG_BITS.get(name, 0)
    return bits


def _wrap(x: np.ndarray) -> np.ndarray:
    """``wrap`` element for element: an angle in (-180, 180]."""
    a = (x + 180.0) % 360.0 - 180.0
    return np.where(a == -180.0, 180.0, a)


@dataclass
class PathTable:
    """Many paths' segments in flat arrays. Path p's segments are rows ``first[p]`` to
    ``first[p] + count[p] - 1``; ``segments[p]`` keeps them as ``Segment`` objects (for the
    characters planned one at a time and for reading plans back)."""

    segments: list[list[Segment]]
    first: np.ndarray
    count: np.ndarray
    start: np.ndarray
    end: np.ndarray
    length: np.ndarray
    heading: np.ndarray
    ux: np.ndarray
    uy: np.ndarray
    flags: np.ndarray
    end_flags: np.ndarray

    @classmethod
    def from_segments(cls, paths: Sequence[list[Segment]]) -> PathTable:
        flat = [s for segs in paths for s in segs]
        count = np.array([len(segs) for segs in paths], dtype=np.int64)
        first = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.int64) if len(paths) else np.zeros(0, np.int64)
        if flat:
            geo = np.array([(s[1][0], s[1][1], s[2][0], s[2][1], s[5], s[6], s[7], s[8]) for s in flat],
                           dtype=np.float64)
        else:
            geo = np.zeros((0, 8))
        bits: dict[frozenset[str], int] = {}

        def b(f: frozenset[str]) -> int:
            if f not in bits:
                bits[f] = flag_bits(f)
            return bits[f]

        flags = np.array([b(s[3]) for s in flat], dtype=np.int64)
        end_flags = np.array([b(s[4]) for s in flat], dtype=np.int64)
        return cls(list(paths), first, count, geo[:, 0:2], geo[:, 2:4], geo[:, 4], geo[:, 5], geo[:, 6], geo[:, 7],
                   flags, end_flags)


@dataclass
class CharacterBatch:
    """Many characters' states (the fields of ``CharacterState``) and where on which path they are."""

    state: np.ndarray
    position: np.ndarray
    facing: np.ndarray
    heading: np.ndarray
    moving: np.ndarray
    phase: np.ndarray
    offset: np.ndarray
    path: np.ndarray
    segment: np.ndarray
    """Index of the segment to plan, within its path."""

    @classmethod
    def from_states(cls, states: Sequence[CharacterState], path: Sequence[int], segment: Sequence[int],
                    ) -> CharacterBatch:
        n = len(states)
        rows = np.array([(s[0], s[1][0], s[1][1], s[2], s[3], s[4], s[5], s[6]) for s in states],
                        dtype=np.float64).reshape(n, 8)
        return cls(rows[:, 0].astype(np.int64), rows[:, 1:3], rows[:, 3], rows[:, 4], rows[:, 5].astype(bool),
                   rows[:, 6], rows[:, 7], np.asarray(path, dtype=np.int64), np.asarray(segment, dtype=np.int64))

    def character(self, k: int) -> CharacterState:
        x, y = self.position[k].tolist()
        return CharacterState(int(self.state[k]), (x, y), float(self.facing[k]), float(self.heading[k]),
                              bool(self.moving[k]), float(self.phase[k]), float(self.offset[k]))

    def __len__(self) -> int:
        return len(self.state)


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

    planner: Planner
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
        return self._read(k, {name: a[k] for name, a in self.arrays.items()})

    def plans(self) -> list[SegmentPlan]:
        rows = {name: a.tolist() for name, a in self.arrays.items()}
        return [self.others[k] if k in self.others else self._read(k, {n: v[k] for n, v in rows.items()})
                for k in range(len(self))]

    def _read(self, k: int, r: dict) -> SegmentPlan:  # noqa: C901 - one branch per kind of end
        p = self.planner
        c = self.chars
        path, i = int(c.path[k]), int(c.segment[k])
        segments = self.paths.segments[path]
        seg = segments[i]
        gait = int(c.state[k])
        goal = GOALS[int(r["goal"])]
        clip = int(r["clip"])
        s, rate = float(r["speed_scale"]), float(r["playback_rate"])
        actions: list[Action] = []
        warnings: list[str] = []
        heading = seg.heading
        if not bool(r["foot_ok"]):
            what = f"'{p.names[clip]}'" if clip >= 0 else "the next segment's end clip (corner passed)"
            warnings.append(f"segment {seg.index}: {what} starts on the wrong foot (no speed scale "
                            f"inside the limits of {p.state_names[gait]} lands on it)")
        pos = (float(r["tr_start_x"]), float(r["tr_start_y"]))
        if bool(r["has_transfer"]):
            end_pos = (float(r["tr_end_x"]), float(r["tr_end_y"]))
            distance = float(r["distance"])
            actions.append(Action("transfer", p._loop_names[gait], pos, end_pos, heading, heading, float(r["tr_at"]),
                                  s, rate, float(r["tr_duration"]), seg.index, note=f"{distance:.2f} m"))
            pos = end_pos
        end_state = int(r["end_state"])
        end_position = (float(r["end_x"]), float(r["end_y"]))
        end_heading = float(r["end_heading"])
        end = CharacterState(end_state, end_position, end_heading, end_heading, bool(r["end_moving"]),
                             float(r["end_phase"]), float(r["end_offset"]))
        if goal != "pass":
            name = p.names[clip]
            foot = _FEET[p._entry[clip]]
            post_end = (float(r["post_end_x"]), float(r["post_end_y"]))
            trigger, duration = float(r["trigger"]), p._dur[clip]
            if goal == "stop":
                actions.append(Action("posttransfer", name, pos, post_end, heading, float(r["post_heading_out"]),
                                      trigger, 1.0, rate, duration, seg.index, foot=foot))
                f = int(r["then_clip"])
                if f >= 0:
                    stop_state = CharacterState(p._dst[clip], post_end, heading, heading, False, 0.0,
                                                seg.length - p._then_len[clip])
                    actions.append(p._direct_action(f, stop_state, seg.index, seg.length - p._then_len[clip], "then"))
            elif goal == "traverse":
                actions.append(Action("posttransfer", name, pos, seg.end, heading, heading, trigger, 1.0, rate,
                                      duration, seg.index, foot=foot, note="takeoff"))
            else:
                turn = p._turn[clip]
                warp = float(r["warp"])
                actions.append(Action("posttransfer", name, pos, post_end, heading, float(r["post_heading_out"]),
                                      trigger, 1.0, rate, duration, seg.index, foot=foot,
                                      note=f"turn {turn:+.0f}, warp {warp:+.1f} deg"))
        return SegmentPlan(i, actions, end, goal, warnings, float(r["cost"]))


class BatchPlanner:
    """Vectorised planning of many characters' next segments on one compiled set."""

    def __init__(self, planner: Planner) -> None:
        self.p = planner
        p = planner
        n = len(p.state_names)
        columns: list[list[tuple]] = []
        for st in range(n):
            cols: list[tuple] = []
            if p._skind[st] == 1 and p._tkind[st] == 0:
                for _goal, cl, before, _carry, foot, fixed, _x in p._final_stop_rows[st]:
                    cols.append((STOP_KIND, cl, before, 0.0, foot, fixed, -1, 0.0))
                cols.append((PASS_KIND, -1, 0.0, 0.0, -1, 0.0, st, 0.0))
                for cl, to, turn, half in p._turn_posts[st]:
                    cols.append((TURN_KIND, cl, half, half, p._entry[cl], p._dur[cl], to, turn))
                for cl in p._rows[st][3]:
                    to = p._dst[cl]
                    if p._skind[to] == 1 and p._tkind[to] == 1 and (p.t.flags[to] in (None, "jump")):
                        cols.append((TRAVERSE_KIND, cl, p._space[cl], 0.0, p._entry[cl], p._dur[cl], to, 0.0))
            columns.append(cols)
        width = max([len(c) for c in columns] + [1])
        pad = (-1, -1, 0.0, 0.0, -1, 0.0, 0, 0.0)
        table = [cols + [pad] * (width - len(cols)) for cols in columns]
        self.kind = np.array([[c[0] for c in row] for row in table], dtype=np.int64)
        self.clip = np.array([[c[1] for c in row] for row in table], dtype=np.int64)
        self.before = np.array([[c[2] for c in row] for row in table], dtype=np.float64)
        self.carry = np.array([[c[3] for c in row] for row in table], dtype=np.float64)
        self.foot = np.array([[c[4] for c in row] for row in table], dtype=np.int64)
        self.base = np.array([[c[5] for c in row] for row in table], dtype=np.float64)
        self.to = np.array([[c[6] for c in row] for row in table], dtype=np.int64)
        self.turn = np.array([[c[7] for c in row] for row in table], dtype=np.float64)
        speeds = np.array(p._speed, dtype=np.float64)
        self.inv_speed = np.maximum(speeds, 1e-6)  # what the look-ahead divides by
        self.min_stop = np.array(p._min_stop, dtype=np.float64)
        self.speed = speeds
        self.cycle = np.array(p._cycle, dtype=np.float64)
        g = np.array([p._gait[st][:6] for st in range(n)], dtype=np.float64).reshape(n, 6)
        self.s_lo, self.s_hi, self.p_lo, self.p_hi = g[:, 2], g[:, 3], g[:, 4], g[:, 5]
        self.phases = np.array([p._gait[st][6] for st in range(n)], dtype=np.float64).reshape(n, 2)
        allowed = np.zeros((GAIT_FLAGS + 1, n), dtype=bool)
        fastest = np.zeros(GAIT_FLAGS + 1)
        for bits in range(GAIT_FLAGS + 1):
            names = frozenset(name for name, bit in FLAG_BITS.items() if bits & bit)
            gaits, top = p._allowed_and_fastest(names)
            allowed[bits, gaits] = True
            fastest[bits] = top
        self.allowed, self.fastest = allowed, fastest
        self.dur = np.array(p._dur + [0.0], dtype=np.float64)
        self.final = np.array(p._final + [True], dtype=bool)
        self.then_first = np.array(p._then_first + [-1], dtype=np.int64)
        self.then_len = np.array(p._then_len + [0.0], dtype=np.float64)
        self.clip_dst = np.array(p._dst + [0], dtype=np.int64)
        self.clip_turn = np.array(p._turn + [0.0], dtype=np.float64)
        self.disp = np.array(p._disp + [[0.0, 0.0]], dtype=np.float64).reshape(-1, 2)
        self.after_post = np.array([p._phase_after_post(cl) for cl in range(len(p.names))] + [0.0], dtype=np.float64)
        self.moving_gait = np.array([p._skind[st] == 1 and p._tkind[st] == 0 for st in range(n)], dtype=bool)

    # -- the end table, vectorised ------------------------------------------------------------------
    def _ends(self, st: np.ndarray, seg: np.ndarray, left: np.ndarray, paths: PathTable,
              with_pass: bool) -> tuple[np.ndarray, np.ndarray]:
        """For characters in gait ``st`` ending global segment ``seg`` (``left`` segments after it
        on their path): per column of their gait, the fixed cost and whether it is offered."""
        kind, base, to, turn, before = self.kind[st], self.base[st], self.to[st], self.turn[st], self.before[st]
        ef = paths.end_flags[seg]
        final = (left == 0) | ((ef & (STOP | FAILSAFE)) != 0)
        jump = ~final & ((ef & JUMP) != 0)
        nxt = np.where(left == 0, seg, seg + 1)
        ahead = paths.length[nxt]
        bits = paths.flags[nxt] & GAIT_FLAGS
        fastest = self.fastest[bits]
        with np.errstate(divide="ignore", invalid="ignore"):
            tail = np.where(fastest > 0, ahead / np.where(fastest > 0, fastest, 1.0), 0.0)
        alpha = _wrap(paths.heading[nxt] - paths.heading[seg])
        fixed = np.where(final[:, None], base, (base + STOP_COST) + tail[:, None])  # the stop columns
        is_stop = kind == STOP_KIND
        offered = is_stop.copy()
        stays = ~final & ~jump
        allowed_to = np.take_along_axis(self.allowed[bits], to, axis=1)
        # a passed corner
        is_pass = kind == PASS_KIND
        pass_ok = stays[:, None] & is_pass & (np.abs(alpha) <= PASS_TURN_DEG)[:, None] & allowed_to
        if not with_pass:
            pass_ok &= False
        quick = self.min_stop[to] <= (ahead[:, None] - 0.0) + 1e-6
        offered |= pass_ok & (quick | self._deeper(pass_ok & ~quick, to, 0.0, nxt, left, paths))
        fixed = np.where(is_pass, ahead[:, None] / self.inv_speed[to], fixed)
        # turning clips across the corner
        is_turn = kind == TURN_KIND
        miss = np.abs(((turn - alpha[:, None]) + 180.0) % 360.0 - 180.0)
        turn_ok = stays[:, None] & is_turn & allowed_to & (miss <= TURN_CORRECTION_DEG)
        quick = self.min_stop[to] <= (ahead[:, None] - before) + 1e-6
        offered |= turn_ok & (quick | self._deeper(turn_ok & ~quick, to, before, nxt, left, paths))
        turn_fixed = (base + ahead[:, None] / self.inv_speed[to]) + 0.02 * np.abs(_wrap(alpha[:, None] - turn))
        fixed = np.where(is_turn, turn_fixed, fixed)
        # take-offs
        is_jump = kind == TRAVERSE_KIND
        offered |= is_jump & jump[:, None]
        fixed = np.where(is_jump, base, fixed)
        return fixed, offered

    def _deeper(self, ask: np.ndarray, to: np.ndarray, carry: np.ndarray | float, nxt: np.ndarray,
                left: np.ndarray, paths: PathTable) -> np.ndarray:
        """Where ``ask``: can the next segment be finished entered in gait ``to`` with ``carry`` covered
        (``Planner._can_finish`` at depth 1)? False elsewhere."""
        out = np.zeros(ask.shape, dtype=bool)
        ci, cj = np.nonzero(ask)
        if len(ci):
            carry = np.broadcast_to(carry, ask.shape)[ci, cj]
            out[ci, cj] = self._can_finish(to[ci, cj], nxt[ci], left[ci] - 1, carry, 1, paths)
        return out

    def _can_finish(self, gait: np.ndarray, seg: np.ndarray, left: np.ndarray, carry: np.ndarray, depth: int,
                    paths: PathTable) -> np.ndarray:
        """``Planner._can_finish`` for many (gait, segment, carry) at once: whether the segment, entered
        moving in the gait with ``carry`` already covered, can end (looked at ``FEASIBILITY_DEPTH`` deep)."""
        out = np.ones(len(gait), dtype=bool)
        if depth > FEASIBILITY_DEPTH or not len(gait):
            return out
        room = paths.length[seg] - carry
        todo = np.flatnonzero(~(self.min_stop[gait] <= room + 1e-6))  # a stop fits: done
        if not len(todo):
            return out
        g, seg, left, room = gait[todo], seg[todo], left[todo], room[todo]
        # Stops do not fit; does another end clip (its room before the end point within ``room``)?
        kind, before, to, turn = self.kind[g], self.before[g], self.to[g], self.turn[g]
        ef = paths.end_flags[seg]
        final = (left == 0) | ((ef & (STOP | FAILSAFE)) != 0)
        jump = ~final & ((ef & JUMP) != 0)
        fits = before <= (room + 1e-6)[:, None]
        found = (jump[:, None] & (kind == TRAVERSE_KIND) & fits).any(axis=1)
        stays = ~final & ~jump
        nxt = np.where(left == 0, seg, seg + 1)
        bits = paths.flags[nxt] & GAIT_FLAGS
        allowed_to = np.take_along_axis(self.allowed[bits], to, axis=1)
        alpha = _wrap(paths.heading[nxt] - paths.heading[seg])
        ask = stays[:, None] & fits & allowed_to & (
            ((kind == PASS_KIND) & (np.abs(alpha) <= PASS_TURN_DEG)[:, None])
            | ((kind == TURN_KIND)
               & (np.abs(((turn - alpha[:, None]) + 180.0) % 360.0 - 180.0) <= TURN_CORRECTION_DEG)))
        ci, cj = np.nonzero(ask)
        if len(ci):
            ok = self._can_finish(to[ci, cj], nxt[ci], left[ci] - 1, self.carry[g][ci, cj], depth + 1, paths)
            found[ci[ok]] = True
        out[todo] = found
        return out

    def _fit(self, gait: np.ndarray, dist: np.ndarray, phase0: np.ndarray, feet: np.ndarray,
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Planner.fit_scale`` with each element's gait its own (the same arithmetic)."""
        v, c = self.speed[gait], self.cycle[gait]
        free = feet < 0
        target = np.where(free, phase0, self.phases[gait, np.maximum(feet, 0)])
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            cycles = dist / (v * c)
            delta = (target - phase0) % 1.0
            wanted = np.floor(cycles - delta)[:, None] + np.array([-1.0, 0.0, 1.0, 2.0])[None, :] + delta[:, None]
            ratio = np.where(wanted > 1e-9, cycles[:, None] / wanted, np.inf)
            scale = np.minimum(np.maximum(ratio, self.s_lo[gait][:, None]), self.s_hi[gait][:, None])
            rate = np.where(np.isfinite(ratio), scale / ratio, np.inf)
        lo, hi = (self.p_lo[gait] - 1e-9)[:, None], (self.p_hi[gait] + 1e-9)[:, None]
        good = np.isfinite(ratio) & (rate >= lo) & (rate <= hi)
        cost = np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf)
        best = np.argmin(cost, axis=1)
        rows = np.arange(len(dist))
        found = np.isfinite(cost[rows, best])
        s = np.where(found & ~free, scale[rows, best], 1.0)
        p = np.where(found & ~free, rate[rows, best], 1.0)
        still = dist <= 1e-9
        near = np.abs(((target - phase0) + 0.5) % 1.0 - 0.5) < 0.08
        ok = np.where(still, near, found) | free
        degenerate = (v <= 0) | (c <= 0)
        return (np.where(still | degenerate, 1.0, s), np.where(still | degenerate, 1.0, p), ok | degenerate)

    # -- the batch --------------------------------------------------------------------------------
    def plan(self, chars: CharacterBatch, paths: PathTable) -> BatchPlan:  # noqa: PLR0915 - one pass, in order
        """Plan every character's current segment (see the module's docstring)."""
        n = len(chars)
        st = chars.state
        left = paths.count[chars.path] - 1 - chars.segment
        seg = paths.first[chars.path] + chars.segment
        cand = chars.moving & self.moving_gait[st]
        idx = np.flatnonzero(cand)
        st_c, seg_c, left_c = st[idx], seg[idx], left[idx]
        fixed, offered = self._ends(st_c, seg_c, left_c, paths, with_pass=True)
        # A passed corner aims the feet at the next segment's best end clip (by fixed cost).
        kind = self.kind[st_c]
        feet = self.foot[st_c].copy()
        extra = np.zeros(fixed.shape)
        passing = np.flatnonzero((offered & (kind == PASS_KIND)).any(axis=1))
        if len(passing):
            seg2, left2 = seg_c[passing] + 1, left_c[passing] - 1
            fixed2, offered2 = self._ends(st_c[passing], seg2, left2, paths, with_pass=False)
            room = paths.length[seg2][:, None] - self.before[st_c[passing]]
            usable = offered2 & (room >= -1e-6)
            key = np.where(usable, fixed2, np.inf)
            pick = np.argmin(key, axis=1)
            rows = np.arange(len(passing))
            some = np.isfinite(key[rows, pick])
            foot = np.where(some, self.foot[st_c[passing]][rows, pick], -1)
            ahead = np.where(some, np.maximum(room[rows, pick], 0.0), 0.0)
            col = np.where(kind[passing] == PASS_KIND)
            feet[passing[col[0]], col[1]] = foot[col[0]]
            extra[passing[col[0]], col[1]] = ahead[col[0]]
        # Score every offered end of every character.
        remaining = paths.length[seg_c] - chars.offset[idx]
        before = self.before[st_c]
        distance = remaining[:, None] - before
        fits = offered & (distance >= -1e-6)
        ci, cj = np.nonzero(fits)
        d = distance[ci, cj]
        d = np.where(d < 0.0, 0.0, d)
        gait = st_c[ci]
        s, rate, ok = self._fit(gait, d + extra[ci, cj], chars.phase[idx][ci], feet[ci, cj])
        with np.errstate(divide="ignore", invalid="ignore"):
            travel = np.where(d > 1e-9, d / (self.speed[gait] * s), 0.0)
        cost = ((fixed[ci, cj] + travel) + 10 * (np.abs(s - 1) + np.abs(rate - 1))) \
            + np.where(ok, 0.0, FOOT_MISMATCH_COST)
        grid = np.full(fixed.shape, np.inf)
        grid[ci, cj] = cost
        where = np.full(fixed.shape, -1, dtype=np.int64)
        where[ci, cj] = np.arange(len(ci))
        best = np.argmin(grid, axis=1)
        rows = np.arange(len(idx))
        found = np.isfinite(grid[rows, best])
        idx, rows, best = idx[found], rows[found], best[found]
        e = where[rows, best]
        d, s, rate, ok = d[e], s[e], rate[e], ok[e]
        st_f, seg_f = st[idx], seg[idx]
        kind_f = self.kind[st_f, best]
        clip = self.clip[st_f, best]
        before_f, carry = self.before[st_f, best], self.carry[st_f, best]
        remaining = remaining[rows]
        # The actions and the state reached (``Planner._fill``'s arithmetic).
        length, heading = paths.length[seg_f], paths.heading[seg_f]
        ux, uy = paths.ux[seg_f], paths.uy[seg_f]
        sx, sy = paths.start[seg_f, 0], paths.start[seg_f, 1]
        ex, ey = paths.end[seg_f, 0], paths.end[seg_f, 1]
        at = length - remaining
        px, py = sx + ux * at, sy + uy * at
        v = self.speed[st_f]
        cost = np.where(ok, 0.0, FOOT_MISMATCH_COST)
        moves = d > 1e-9
        tx, ty = px + ux * d, py + uy * d
        with np.errstate(divide="ignore", invalid="ignore"):
            tr_duration = d / (v * s)
            cost = np.where(moves, cost + (tr_duration + 10 * (np.abs(s - 1) + np.abs(rate - 1))), cost)
            phase0 = chars.phase[idx]
            phase = np.where(d > 0, (phase0 + d * rate / (v * s * self.cycle[st_f])) % 1.0, phase0)
        trigger = length - before_f
        last = paths.count[chars.path[idx]] - 1 - chars.segment[idx] == 0
        nxt = np.where(last, seg_f, seg_f + 1)
        h1 = paths.heading[nxt]
        dur = self.dur[clip]
        safe = np.where(clip >= 0, clip, -1)
        # stops
        is_stop = kind_f == STOP_KIND
        then_len = self.then_len[safe]
        stop_x, stop_y = ex + ux * -then_len, ey + uy * -then_len
        goes_on = ~last & ((paths.end_flags[seg_f] & (STOP | FAILSAFE)) == 0)
        stop_cost = cost + (dur + np.where(self.final[safe], 0.0, NOT_FINAL_COST))
        stop_cost = np.where(goes_on, stop_cost + STOP_COST, stop_cost)
        then = np.where(is_stop, self.then_first[safe], -1)
        stop_cost = np.where(then >= 0, stop_cost + self.dur[then], stop_cost)
        then_turn = self.clip_turn[then]
        stop_heading = np.where(then >= 0, _wrap(heading + then_turn), heading)
        # turns
        is_turn = kind_f == TURN_KIND
        nux, nuy = paths.ux[nxt], paths.uy[nxt]
        warp = _wrap(_wrap(h1 - heading) - self.clip_turn[safe])
        turn_cost = cost + (dur + 0.02 * np.abs(warp))
        # take-offs and passes
        is_jump = kind_f == TRAVERSE_KIND
        is_pass = kind_f == PASS_KIND
        out = {
            "goal": kind_f, "clip": clip, "distance": d, "speed_scale": s, "playback_rate": rate, "foot_ok": ok,
            "has_transfer": moves, "tr_start_x": px, "tr_start_y": py, "tr_end_x": tx, "tr_end_y": ty, "tr_at": at,
            "tr_duration": tr_duration, "trigger": trigger, "warp": warp, "then_clip": then,
            "post_end_x": np.where(is_stop, stop_x, np.where(is_turn, ex + nux * carry, ex)),
            "post_end_y": np.where(is_stop, stop_y, np.where(is_turn, ey + nuy * carry, ey)),
            "post_heading_out": np.where(is_stop, _wrap(heading + self.clip_turn[safe]), h1),
            "end_state": np.where(is_pass, st_f, np.where(then >= 0, self.clip_dst[then], self.clip_dst[safe])),
            "end_x": np.where(is_turn, ex + nux * carry, ex), "end_y": np.where(is_turn, ey + nuy * carry, ey),
            "end_heading": np.where(is_stop, stop_heading, h1),
            "end_moving": ~is_stop,
            "end_phase": np.where(is_pass, phase, np.where(is_turn, self.after_post[safe], 0.0)),
            "end_offset": np.where(is_turn, carry, 0.0),
            "cost": np.where(is_stop, stop_cost, np.where(is_turn, turn_cost,
                                                          np.where(is_jump, cost + dur, cost))),
        }
        arrays: dict[str, np.ndarray] = {}
        for name, values in out.items():
            full = np.zeros(n, dtype=values.dtype)
            full[idx] = values
            arrays[name] = full
        vectorised = np.zeros(n, dtype=bool)
        vectorised[idx] = True
        result = BatchPlan(self.p, chars, paths, vectorised, {}, arrays)
        for k in np.flatnonzero(~vectorised).tolist():
            segments = paths.segments[int(chars.path[k])]
            result.others[k] = self.p.plan_segment(chars.character(k), segments, int(chars.segment[k]))
        return result


def plan_batch(planner: Planner, requests: Sequence[tuple[CharacterState, list[Segment], int]]) -> list[SegmentPlan]:
    """``Planner.plan_segment`` for each (state, segments, i), planned as one batch."""
    paths: list[list[Segment]] = []
    seen: dict[int, int] = {}
    ids = []
    for _state, segments, _i in requests:
        if id(segments) not in seen:
            seen[id(segments)] = len(paths)
            paths.append(segments)
        ids.append(seen[id(segments)])
    table = PathTable.from_segments(paths)
    chars = CharacterBatch.from_states([r[0] for r in requests], ids, [r[2] for r in requests])
    return BatchPlanner(planner).plan(chars, table).plans()


__all__ = ["BatchPlan", "BatchPlanner", "CharacterBatch", "PathTable", "flag_bits", "plan_batch"]
