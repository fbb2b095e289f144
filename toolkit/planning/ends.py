"""The kinds of segment end, as one table of entries both planning drivers read.

A planned segment ends in one of the ways listed in ``ENTRIES``: stopped at its end point, passing
a shallow corner in the transfer, across the corner in a turning clip, or taking off over an
obstacle. Each entry says, once:

- ``columns``: which of a gait's clips give it columns of the end table (one column per clip; a
  kind with no clip has one column);
- ``offered``: when it is offered (``Offer``: always; at a shallow corner; at a corner its clip's
  turn matches; at a jump flag), and so how far ahead the look-ahead must see;
- ``span``: where its clip plays against the end point (wholly before it, or half before and half
  after), which sets each column's ``before`` (room taken before the end point) and ``carry``
  (metres already covered of the next segment);
- ``fixed``: the part of its cost that does not depend on the path (the clip's duration, a stop's
  not-final follow-up and penalty), in the named weights of ``costs.py``; the path-dependent part
  (the next segment's time, the corner's warp, stopping where the path goes on) goes with ``offered``;
- ``after``: the state it leaves the character in (``After``);
- ``writes``: the fields of the ``Action`` its clip is written with (beyond those every action has);
- ``warp``: how far (metres) its clip's played length may depart from its space: a stop's is the
  set's ``stop_warp`` times its space (``stop_shift`` picks the shift that lands the stop's entry foot
  at speed scale 1; ``costs.STOP_WARP_WEIGHT`` per unit), the other kinds' 0.

``end_columns`` turns the entries into each gait's columns (``EndColumn``), which the one-character
search (``planner.py``) reads as rows of its end table and the batch driver (``batch.py``) as its
(gait, column) arrays; an entry's ``code`` is its column kind there. Adding a kind of end whose
rules are among those below is one entry here (and a motion profile in execution, and a case in
``tests/test_ends.py``); see docs/architecture.md for a worked example.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..kinds import ClipKind, EndKind, StateKind, TransferKind
from .costs import FOOT_MISMATCH_COST, NOT_FINAL_COST, PASS_TURN_DEG, STOP_WARP_WEIGHT
from .fitting import planted_now
from .numeric import frac

if TYPE_CHECKING:
    from .core import PlanTables


class Offer(Enum):
    """When an end kind is offered at a segment's end."""

    ALWAYS = "always"
    """At every segment end; at the path's last point and at stop and failsafe flags, the only kind."""
    SHALLOW_CORNER = "shallow corner"
    """At a corner within ``PASS_TURN_DEG``, or one the gait's arc fits (``costs.arc_fits``), whose
    next segment allows the gait and can be finished."""
    MATCHING_TURN = "matching turn"
    """At a corner the clip's turn matches within the set's ``turn_warp_deg``, into a gait the next
    segment allows, from which the next segment can be finished after the carry."""
    JUMP_FLAG = "jump flag"
    """At an end point flagged ``jump``, into a traversal that allows jumping."""
    STOPPED_CORNER = "stopped corner"
    """To a moving character, at a corner the path goes on where the gait's own best end is a stop:
    a clip into a slower gait the segment allows, after which that gait's own way through the
    corner (a passed corner or a turning clip) ends the segment. Not counted on by the look-ahead
    (``EndTable.ahead``) nor offered from a stance (a start into the slower gait is)."""


class Span(Enum):
    """Where an end kind's clip plays against the segment's end point."""

    NONE = "no clip"
    BEFORE = "wholly before"
    """before = the clip's space; carry 0."""
    BEFORE_WITH_FOLLOW_UP = "wholly before, with the clip a not-final stop must play after it"
    """before = the clip's space and its follow-up's length; carry 0."""
    ACROSS = "half before, half after"
    """before = carry = half the clip's space."""
    BEFORE_SLOWER = "wholly before, the slower gait's way through the corner after it"
    """before = the clip's space (the slower gait's transfer and end take more, found per corner);
    carry 0."""


class After(Enum):
    """The state an end leaves the character in."""

    STANDING = "standing at the end point, in the stop's stance (after its follow-up clip if not final)"
    SAME_GAIT = "moving on in the same gait along the next segment, the foot phase carried"
    CLIP_GAIT = "moving in the clip's gait, carry metres into the next segment, at the phase after the clip"
    TRAVERSAL = "in the traversal at the end point, along the next segment"
    SLOWER_GAIT = ("moving in the clip's (slower) gait inside the segment, at the phase after the clip: that gait's "
                   "own end follows, and leaves the character as its kind does")


class EndColumn(NamedTuple):
    """One column of a gait's end table: an end kind with one clip (or none)."""

    code: int
    """The end kind's code (``EndEntry.code``)."""
    clip: int
    """The end clip, -1 for a kind with no clip."""
    before: float
    """Room it takes before the segment's end point."""
    carry: float
    """How far into the next segment it leaves the character."""
    foot: int
    """The foot that must be planted when it starts (-1: any)."""
    fixed: float
    """The path-independent part of its cost."""
    to: int
    """The state after its clip (for a kind with no clip, the gait itself)."""
    turn: float
    """Its clip's turn (degrees; 0 where it does not turn)."""
    warp: float = 0.0
    """How far its clip's played length may depart from its space (metres; ``EndEntry.warp``): it
    takes from ``before - warp`` to ``before + warp`` before the end point."""


@dataclass(frozen=True)
class EndEntry:
    kind: EndKind
    code: int
    columns: str
    """Which of a gait's clips give its columns, in words (``clips`` picks them)."""
    clips: Callable[[PlanTables, int], list[int]]
    offered: Offer
    span: Span
    fixed: Callable[[PlanTables, int], float]
    """The path-independent cost of a column with this clip (-1: no clip)."""
    after: After
    writes: tuple[str, ...]
    warp: Callable[[PlanTables, int], float] = lambda _t, _c: 0.0
    """How far (metres) a column with this clip may play longer or shorter than its space."""


def _posts(t: PlanTables, gait: int) -> list[int]:
    return list(t.rows[gait][ClipKind.POSTTRANSFER])


def _into_stance(t: PlanTables, gait: int) -> list[int]:
    return [c for c in _posts(t, gait) if t.skind[t.dst[c]] == StateKind.STANCE]


def _into_gait(t: PlanTables, gait: int) -> list[int]:
    return [c for c in _posts(t, gait)
            if t.skind[t.dst[c]] == StateKind.TRANSFER and t.tkind[t.dst[c]] == TransferKind.GAIT]


def _into_jump(t: PlanTables, gait: int) -> list[int]:
    return [c for c in _posts(t, gait)
            if t.skind[t.dst[c]] == StateKind.TRANSFER and t.tkind[t.dst[c]] == TransferKind.TRAVERSAL
            and t.state_flags[t.dst[c]] in (None, "jump")]


def _into_slower(t: PlanTables, gait: int) -> list[int]:
    """Gait changes (no turn) into a slower gait: what a run slows to a walk with before a corner."""
    if t.tkind[gait] != TransferKind.GAIT:
        return []
    return [c for c in _into_gait(t, gait)
            if abs(t.turn[c]) <= PASS_TURN_DEG
            and t.dst[c] != gait and t.speed[t.dst[c]] < t.speed[gait]]


def _no_clip(_t: PlanTables, _gait: int) -> list[int]:
    return [-1]


def _stop_fixed(t: PlanTables, clip: int) -> float:
    return (t.dur[clip] + t.then_dur[clip]) + (0.0 if t.final[clip] else NOT_FINAL_COST)


def _stop_warp(t: PlanTables, clip: int) -> float:
    """A stop's warp in metres; none from a gait whose limits leave out speed scale or rate 1 (a
    warped stop's transfer plays at 1)."""
    _v, _c, s_lo, s_hi, p_lo, p_hi = t.gait[t.srcs[clip]][:6]
    return t.stop_warp * t.space[clip] if s_lo <= 1.0 <= s_hi and p_lo <= 1.0 <= p_hi else 0.0


ENTRIES: tuple[EndEntry, ...] = (
    EndEntry(EndKind.STOP, 0, "posttransfers into a stance", _into_stance, Offer.ALWAYS, Span.BEFORE_WITH_FOLLOW_UP,
             _stop_fixed,
             After.STANDING, ("foot", "heading_out", "end_kind", "step_stretch"), _stop_warp),
    EndEntry(EndKind.PASS, 1, "none (the transfer steers through)", _no_clip, Offer.SHALLOW_CORNER, Span.NONE,
             lambda _t, _c: 0.0, After.SAME_GAIT, ()),
    EndEntry(EndKind.TURN, 2, "posttransfers into a gait", _into_gait, Offer.MATCHING_TURN, Span.ACROSS,
             lambda t, c: t.dur[c], After.CLIP_GAIT, ("foot", "heading_out", "end_kind", "turn_warp_deg")),
    EndEntry(EndKind.TRAVERSE, 3, "posttransfers into a traversal that allows jumping", _into_jump,
             Offer.JUMP_FLAG, Span.BEFORE, lambda t, c: t.dur[c], After.TRAVERSAL, ("foot", "end_kind")),
    EndEntry(EndKind.SLOW, 4, "posttransfers into a slower gait, with no turn", _into_slower, Offer.STOPPED_CORNER,
             Span.BEFORE_SLOWER, lambda t, c: t.dur[c], After.SLOWER_GAIT, ("foot", "end_kind")),
)
"""Every kind of segment end, in column order (a gait's stops first; ties go to the first column)."""

assert [e.offered for e in ENTRIES] == sorted((e.offered for e in ENTRIES), key=list(Offer).index), \
    "entries come by offer: those always offered first (the batch driver reads them as each gait's first columns)"

BY_KIND = {e.kind: e for e in ENTRIES}
AFTER = {e.kind: e.after for e in ENTRIES}
"""The state each ``EndKind`` leaves the character in."""
AFTER_OF_CODE = tuple(e.after for e in ENTRIES)
OFFER_OF_CODE = tuple(e.offered for e in ENTRIES)
KIND_OF_CODE = tuple(e.kind for e in ENTRIES)
"""``EndKind`` by column code."""
STOP, PASS, TURN, TRAVERSE, SLOW = (BY_KIND[k].code for k in (EndKind.STOP, EndKind.PASS, EndKind.TURN,
                                                               EndKind.TRAVERSE, EndKind.SLOW))
assert [e.code for e in ENTRIES] == list(range(len(ENTRIES))), "codes are the entries' places"


def column(t: PlanTables, entry: EndEntry, gait: int, clip: int) -> EndColumn:
    """The column ``entry`` makes of ``clip`` (-1: none) when ending in ``gait``."""
    if entry.span is Span.NONE:
        return EndColumn(entry.code, -1, 0.0, 0.0, -1, entry.fixed(t, clip), gait, 0.0, 0.0)
    if entry.span is Span.ACROSS:
        half = t.space[clip] / 2.0
        before, carry = half, half
    elif entry.span is Span.BEFORE_SLOWER:
        before, carry = t.space[clip], 0.0
    elif entry.span is Span.BEFORE_WITH_FOLLOW_UP:
        before, carry = t.space[clip] + t.then_len[clip], 0.0
    else:
        before, carry = t.space[clip], 0.0
    return EndColumn(entry.code, clip, before, carry, t.entry[clip], entry.fixed(t, clip), t.dst[clip], t.turn[clip],
                     entry.warp(t, clip))


def end_columns(t: PlanTables, gait: int) -> list[EndColumn]:
    """Every column of ``gait``'s end table, entry by entry (clips in candidate order)."""
    return [column(t, entry, gait, clip) for entry in ENTRIES for clip in entry.clips(t, gait)]


def stop_shift(v: float, cycle: float, target: float, d0: float, phase0: float, space: float,
               warp: float) -> tuple[float, float, bool]:
    """A warped stop (``EndColumn.warp`` > 0, its entry foot's phase ``target``): the shift (metres
    its clip plays longer than its space; negative: shorter) within ``warp`` that puts the entry foot
    down at speed scale and playback rate 1 when the transfer before it starts at ``phase0`` and
    would be ``d0`` metres long with the stop unwarped (what is left minus the column's ``before``),
    and that choice's cost beyond the column's fixed one (the transfer's
    time plus ``STOP_WARP_WEIGHT`` per unit of the space), and whether the foot lands; (inf, 0.0,
    False) when none is within ``warp``.

    The transfer lands the foot at whole strides from its phase (``(n + delta) * speed * cycle``
    metres, and at 0 where the foot is already down, as the fit takes it); the two whole counts
    around the unwarped transfer's length are tried, the stop at once (no transfer) first, the least
    cost taken (first of equals). The stop at once is there whenever ``d0`` is within the warp, on
    the wrong foot (``FOOT_MISMATCH_COST``) if that foot is not down: a stop shrunk to fit is always
    offered where the look-ahead counts on it (``PlanTables.min_stop``). ``stop_shift_arrays`` is
    the same element for element."""
    stride = v * cycle
    if stride <= 0.0:
        return math.inf, 0.0, False
    offset = target - phase0
    delta = offset % 1.0
    best, shift, lands = math.inf, 0.0, False
    if abs(d0) <= warp:  # the stop at once (on its foot if that foot is down)
        lands = bool(planted_now(offset, cycle))
        best, shift = STOP_WARP_WEIGHT * (abs(d0) / space) + (0.0 if lands else FOOT_MISMATCH_COST), d0
    n = math.floor(d0 / stride - delta)
    for k in (n, n + 1.0):
        units = k + delta
        if units < 0.0:
            continue
        d = units * stride
        sh = d0 - d
        if abs(sh) <= warp:
            cost = (d / v if d > 1e-9 else 0.0) + STOP_WARP_WEIGHT * (abs(sh) / space)
            if cost < best:
                best, shift, lands = cost, sh, True
    return best, shift, lands


def stop_shift_arrays(v: np.ndarray, cycle: np.ndarray, target: np.ndarray, d0: np.ndarray, phase0: np.ndarray,
                      space: np.ndarray, warp: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``stop_shift`` element for element (the same floats)."""
    stride = v * cycle
    good = stride > 0.0
    safe = np.where(good, stride, 1.0)
    offset = target - phase0
    delta = frac(offset)
    size = np.abs(d0)
    at_once = good & (size <= warp)
    best = np.full(len(d0), np.inf)
    shift = np.zeros(len(d0))
    lands = np.zeros(len(d0), dtype=bool)
    once = np.flatnonzero(at_once)
    if len(once):  # (the stop at once: the planted test on those alone, the same values)
        planted = planted_now(offset[once], cycle[once])
        best[once] = STOP_WARP_WEIGHT * (size[once] / space[once]) + np.where(planted, 0.0, FOOT_MISMATCH_COST)
        shift[once] = d0[once]
        lands[once] = planted
    n = np.floor(d0 / safe - delta)
    speed = np.where(v > 0, v, 1.0)
    for k in (n, n + 1.0):
        units = k + delta
        d = units * safe
        sh = d0 - d
        cost = np.where(d > 1e-9, d / speed, 0.0) + STOP_WARP_WEIGHT * (np.abs(sh) / space)
        better = good & (units >= 0.0) & (np.abs(sh) <= warp) & (cost < best)
        best = np.where(better, cost, best)
        shift = np.where(better, sh, shift)
        lands = lands | better
    return best, shift, lands


__all__ = ["AFTER", "AFTER_OF_CODE", "BY_KIND", "ENTRIES", "KIND_OF_CODE", "OFFER_OF_CODE", "After", "EndColumn",
           "EndEntry", "Offer", "Span", "column",
           "end_columns", "stop_shift", "stop_shift_arrays"]


class EndTable:
    """Every gait's end columns as (gait, column) arrays, padded to one width, with what the
    look-ahead reads: the gaits each combination of gait flags allows (and its fastest speed), the
    least room a stop needs. Built once per ``PlanTables`` (``PlanTables.end_table``); the batch
    driver scores on it and both drivers' look-ahead (``lookahead.py``) reads it."""

    PAD = EndColumn(-1, -1, 0.0, 0.0, -1, 0.0, 0, 0.0, 0.0)

    def __init__(self, t: PlanTables) -> None:
        from .paths import FLAG_BITS, GAIT_FLAGS

        n = len(t.state_names)
        moving = set(t.gaits)
        columns: list[list[EndColumn]] = [list(t.columns[st]) if st in moving else [] for st in range(n)]
        self.columns = columns
        width = max([len(c) for c in columns] + [1])
        table = [cols + [self.PAD] * (width - len(cols)) for cols in columns]
        self.width, self.states = width, n
        self.kind = np.array([[c.code for c in row] for row in table], dtype=np.int64)
        self.clip = np.array([[c.clip for c in row] for row in table], dtype=np.int64)
        self.before = np.array([[c.before for c in row] for row in table], dtype=np.float64)
        self.carry = np.array([[c.carry for c in row] for row in table], dtype=np.float64)
        self.foot = np.array([[c.foot for c in row] for row in table], dtype=np.int64)
        self.base = np.array([[c.fixed for c in row] for row in table], dtype=np.float64)
        self.to = np.array([[c.to for c in row] for row in table], dtype=np.int64)
        self.turn = np.array([[c.turn for c in row] for row in table], dtype=np.float64)
        self.warp = np.array([[c.warp for c in row] for row in table], dtype=np.float64)
        """Per (gait, column): how far its clip may play longer or shorter than its space (``EndColumn.warp``)."""
        self.space = np.array([[t.space[c.clip] if c.clip >= 0 else 0.0 for c in row] for row in table],
                              dtype=np.float64)
        """Per (gait, column): its clip's space (0 without a clip)."""
        # flat, read at gait * width + column: numpy's 1-D gathers cost a fifth of its 2-D ones
        self.kind_at, self.clip_at, self.before_at, self.carry_at = (
            self.kind.ravel(), self.clip.ravel(), self.before.ravel(), self.carry.ravel())
        self.foot_at, self.base_at, self.to_at, self.turn_at = (
            self.foot.ravel(), self.base.ravel(), self.to.ravel(), self.turn.ravel())
        self.warp_at, self.space_at = self.warp.ravel(), self.space.ravel()
        self.warped = bool((self.warp > 0.0).any())
        """Whether any column may be warped (a set with ``stop_warp: 0`` has none: nothing to look at)."""
        allowed = np.zeros((GAIT_FLAGS + 1, n), dtype=bool)
        fastest = np.zeros(GAIT_FLAGS + 1)
        for bits in range(GAIT_FLAGS + 1):
            names = frozenset(name for name, bit in FLAG_BITS.items() if bits & bit)
            gaits, top = t.allowed_and_fastest(names)
            allowed[bits, gaits] = True
            fastest[bits] = top
        self.allowed, self.fastest = allowed, fastest
        self.allowed_at = allowed.ravel()
        """By gait bits * states + state."""
        self.allowed_rows: list[list[bool]] = allowed.tolist()
        self.arc, self.arc_list = t.arc_array, t.arc
        """Per state, the radius of the arc it passes a corner along (``PlanTables.arc``)."""
        self.turn_warp = t.turn_warp
        """How far a turning clip may be warped (``PlanTables.turn_warp``)."""
        self.min_stop = np.array(t.min_stop, dtype=np.float64)
        self.min_stop_list = list(t.min_stop)
        offers, afters = list(Offer), list(After)
        self.offer = np.array([[offers.index(OFFER_OF_CODE[c.code]) if c.code >= 0 else -1 for c in row]
                               for row in table], dtype=np.int64)
        """Per (gait, column): its entry's ``Offer``, by index (-1: padding)."""
        self.after = np.array([[afters.index(AFTER_OF_CODE[c.code]) if c.code >= 0 else -1 for c in row]
                               for row in table], dtype=np.int64)
        """Per (gait, column): its entry's ``After``, by index (-1: padding)."""
        self.offer_at, self.after_at = self.offer.ravel(), self.after.ravel()
        always = offers.index(Offer.ALWAYS)
        self.n_stops = (self.offer == always).sum(axis=1).astype(np.int64)
        """Per gait, how many columns are always offered (its first ones: stops)."""
        # per gait, the columns the look-ahead asks about (a passed corner, turning clips, take-offs;
        # what is always offered is one test; slowing down is not counted on), as (offer, before, to, turn, carry)
        self.ahead: list[list[tuple[Offer, float, int, float, float]]] = [
            [(OFFER_OF_CODE[c.code], c.before, c.to, c.turn, c.carry) for c in cols
             if OFFER_OF_CODE[c.code] not in (Offer.ALWAYS, Offer.STOPPED_CORNER)] for cols in columns]
        self.lowering: list[list[tuple[float, float]]] = [
            [(turn, self.min_stop_list[to]) for offer, _b, to, turn, _c in self.ahead[g]
             if offer is Offer.MATCHING_TURN and self.min_stop_list[to] < self.min_stop_list[g]] for g in range(n)]
        """Per gait, its turning clips into a gait whose stops take less room than its own, as (turn,
        that room): a segment that ends the path and is shorter than the gait's least stop can be
        entered in it from a corner only by one of these, where it matches the corner
        (``Planner.turn_foot``: else the segment before the corner ends in a stop for certain)."""
        k = max([len(row) for row in self.lowering] + [1])
        self.lowering_turn = np.full((n, k), np.nan)
        self.lowering_stop = np.full((n, k), np.inf)
        for g, row in enumerate(self.lowering):
            for j, (turn, room) in enumerate(row):
                self.lowering_turn[g, j], self.lowering_stop[g, j] = turn, room
        angles = np.array(t.turn + t.dir + [a for st in t.steps for (_c, _l, a, _d) in st], dtype=np.float64)
        self.angles_ok = bool(((angles >= -180.0) & (angles <= 180.0)).all())
        """Every clip's turn and direction, and every step's angle, in [-180, 180] (as compiled sets
        have them): sums and differences with wrapped angles then need no range check."""


__all__ += ["EndTable"]
