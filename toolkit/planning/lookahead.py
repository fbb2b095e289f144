"""The look-ahead both drivers share: can a segment still be finished, entered moving in a gait?

An end that keeps the character moving into the next segment (a passed corner, a turning clip) is
offered only when that segment can be ended from there — by a stop that fits in what is left of it,
or by an end of its own that carries on, and so on up to ``FEASIBILITY_DEPTH`` segments ahead (so
that short runs of segments cannot trap a moving character). The rules are the ends' (``ends.py``:
``Offer``); the columns and the gaits allowed are the ``EndTable``'s. ``finishes`` answers one
question in Python floats (the one-character search, and a batch's few questions), ``can_finish``
many at once with arrays (a batch's many); the same tests in the same order, so the same answers.
"""

from __future__ import annotations

import numpy as np

from .costs import PASS_TURN_DEG, arc_fits, arc_fits_array
from .ends import EndTable, Offer
from .model import Segment, wrap
from .numeric import rem360, wrap_array
from .paths import FAILSAFE, GAIT_FLAGS, JUMP, STOP, PathTable, flag_bits

FEASIBILITY_DEPTH = 6
"""How many segments ahead "can the character still finish from there" is checked (costs are
looked at over the next segment only; feasibility further)."""

LOOK_AHEAD_ONE_BY_ONE = 48
"""Up to this many questions at once are answered one by one (``finishes``); more with arrays. (A
level of the array look-ahead costs some 90 numpy calls, ~0.2 ms, whatever its size, a question
answered in Python a few microseconds; a batch of 1,000 asks some 40.)"""

_STOP_FLAGS = frozenset({"stop", "failsafe"})
_SHALLOW, _JUMP = Offer.SHALLOW_CORNER, Offer.JUMP_FLAG
_OFFERS = list(Offer)
_SHALLOW_I, _TURN_I, _JUMP_I = (_OFFERS.index(o) for o in (Offer.SHALLOW_CORNER, Offer.MATCHING_TURN, Offer.JUMP_FLAG))


def finishes(e: EndTable, g: int, segments: list[Segment], i: int, carry: float, depth: int) -> bool:
    """Whether segment ``i`` of ``segments``, entered moving in gait ``g`` with ``carry`` metres of
    it already covered, can end (looked at up to ``FEASIBILITY_DEPTH`` deep from ``depth``)."""
    if depth > FEASIBILITY_DEPTH:
        return True  # beyond the look-ahead: the plan for that segment will decide
    seg = segments[i]
    room = seg[5] - carry
    slack = room + 1e-6
    if e.min_stop_list[g] <= slack:
        return True  # a stop fits (stops are always offered)
    end_flags = seg[4]
    if i == len(segments) - 1 or end_flags & _STOP_FLAGS:
        return False  # only a stop ends it, and none fits
    columns = e.ahead[g]
    if "jump" in end_flags:
        return any(offer is _JUMP and before <= slack for offer, before, _to, _turn, _carry in columns)
    nxt = segments[i + 1]
    allowed = e.allowed_rows[flag_bits(nxt[3]) & GAIT_FLAGS]
    alpha = wrap(nxt[6] - seg[6])
    for offer, before, to, turn, after in columns:
        if not (before <= slack and allowed[to]):
            continue
        if offer is _SHALLOW:
            if abs(alpha) > PASS_TURN_DEG and not arc_fits(e.arc_list[g], seg[7], seg[8], nxt[7], nxt[8], seg[5],
                                                           nxt[5]):
                continue
        elif offer is _JUMP or abs(((turn - alpha) + 180.0) % 360.0 - 180.0) > e.turn_warp:
            continue
        if finishes(e, to, segments, i + 1, after, depth + 1):
            return True
    return False


def can_finish(e: EndTable, gait: np.ndarray, seg: np.ndarray, left: np.ndarray, carry: np.ndarray, depth: int,
               paths: PathTable) -> np.ndarray:
    """``finishes`` for many (gait, global segment of ``paths``, carry) at once (``left``: how many
    segments follow on its path)."""
    out = np.ones(len(gait), dtype=bool)
    if depth > FEASIBILITY_DEPTH or not len(gait):
        return out
    if len(gait) <= LOOK_AHEAD_ONE_BY_ONE:
        owner = paths.first.searchsorted(seg, "right") - 1
        for k, (g, s, p, c) in enumerate(zip(gait.tolist(), seg.tolist(), owner.tolist(), carry.tolist(),
                                             strict=True)):
            out[k] = finishes(e, g, paths.segments[p], s - int(paths.first[p]), c, depth)
        return out
    room = paths.length[seg] - carry
    todo = (~(e.min_stop[gait] <= room + 1e-6)).nonzero()[0]  # a stop fits: done
    if not len(todo):
        return out
    g, seg, left, room = gait[todo], seg[todo], left[todo], room[todo]
    # Stops do not fit; does another end clip (its room before the end point within ``room``)?
    # (the gaits' rows by take; the (row, column) pairs flat)
    offer, before, to, turn = (e.offer.take(g, axis=0), e.before.take(g, axis=0), e.to.take(g, axis=0),
                               e.turn.take(g, axis=0))
    ef = paths.end_flags[seg]
    final = (left == 0) | ((ef & (STOP | FAILSAFE)) != 0)
    jump = ~final & ((ef & JUMP) != 0)
    fits = before <= (room + 1e-6)[:, None]
    found = (jump[:, None] & (offer == _JUMP_I) & fits).any(axis=1)
    stays = ~final & ~jump
    nxt = np.where(left == 0, seg, seg + 1)
    bits = paths.flags[nxt] & GAIT_FLAGS
    allowed_to = e.allowed_at[(bits * e.states)[:, None] + to]
    alpha = wrap_array(paths.heading[nxt] - paths.heading[seg], not paths.bounded)
    ask = stays[:, None] & fits & allowed_to & (
        ((offer == _SHALLOW_I) & ((np.abs(alpha) <= PASS_TURN_DEG)
                                  | arc_fits_array(e.arc[g], paths.ux[seg], paths.uy[seg], paths.ux[nxt],
                                                   paths.uy[nxt], paths.length[seg], paths.length[nxt]))[:, None])
        | ((offer == _TURN_I)
           & (np.abs(rem360((turn - alpha[:, None]) + 180.0, not e.angles_ok, True) - 180.0)
              <= e.turn_warp)))
    cf = ask.ravel().nonzero()[0]
    if len(cf):
        ci = cf // e.width
        gc = g[ci] * e.width + (cf - ci * e.width)
        ok = can_finish(e, to.ravel()[cf], nxt[ci], left[ci] - 1, e.carry_at[gc], depth + 1, paths)
        found[ci[ok]] = True
    out[todo] = found
    return out


__all__ = ["FEASIBILITY_DEPTH", "LOOK_AHEAD_ONE_BY_ONE", "can_finish", "finishes"]
