"""Why a segment's plan won: every option the planner weighed, each cost in its named terms, and the runner-up.

``explain_segment`` re-runs the one-character search for one segment on demand, exhaustively: the
same candidates the planner's branch and bound ranks (the step, each allowed gait's three nearest
starts against each way the segment can end, stance changes first, the fail-safe), costed by the
planner's own functions (``Planner._end_cost``, ``_fill_cost``, ``_start_base``, ``_direct_option``,
``actions.failsafe``), which, given a list, record each part they add as a ``terms.Cost``. Nothing
here adds a cost up: an option's ``cost`` is the planner's number, its ``terms`` the parts the
planner recorded while adding it, and ``rank`` the planner's key.

Why on demand and not in the search: the branch and bound stops as soon as no pair can beat the
best in hand, so it never costs most runners-up; keeping an exact runner-up would mean bounding
against the second best, more pairs costed on every segment of every plan. Explaining costs nothing
until asked (``plan --explain``, the ``--html`` pages).

The planner decides in two steps, and so does ``decide``: among one gait's (start, end) pairs —
and, for a moving character, among the ways its segment can end — by ``rank``, the segment's cost
plus the look-ahead (how long the next segment takes as that end leaves the character, and an arc's
cost: ``Option.lookahead``); then among the gaits' winners, the step, stance changes and turns in
place by ``cost`` alone. Ties go to the first, as in the planner. The runner-up is what ``decide``
picks once the winner is taken away: what the planner would have played had the winner not been
there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from ..compile.tables import Tables
from ..kinds import EndKind
from .actions import after_direct, failsafe
from .costs import ARC_ROOM, PASS_TURN_DEG, UNASKED_STANCE_COST, arc_fits
from .ends import KIND_OF_CODE, OFFER_OF_CODE, Offer
from .model import CharacterState, Plan, Segment, wrap
from .planner import Planner, stance_index, turn_in_room
from .sweep import pass_cut, turn_cut
from .terms import Cost, Term

_STOP_FLAGS = frozenset({"stop", "failsafe"})
_NOT_ACROSS = frozenset({"stop", "failsafe", "jump"})


class OptionKind(str, Enum):
    """What an option plays."""

    GAIT = "start, transfer, end"
    """From a stance: a start into a gait, the transfer, the end clip (or a corner passed)."""
    MOVING = "transfer, end"
    """Already moving: the transfer and the way the segment ends."""
    ACROSS = "start across the corner"
    """From a stance, on a segment shorter than the gait's starts: a start played across the corner
    onto the next segment (``Planner._across_options``)."""
    STEP = "step"
    """One direct transition covering the rest of the segment."""
    ROUTE = "stance change first"
    """A stance change, then one of the options of the stance it leads to."""
    TURN_ONLY = "turn in place"
    """Nothing left to cover: turn to face the next segment."""
    FAILSAFE = "fail-safe"
    """Nothing else fits: turn toward the target, step there."""
    SQUEEZED_STOP = "squeezed stop"
    """A moving character for whom nothing fits stops as soon as it can."""


@dataclass(frozen=True, slots=True, eq=False)
class Option:
    """One way to play a segment, as the planner costed it."""

    kind: OptionKind
    end_kind: EndKind
    cost: float
    """The segment's cost, the planner's number (what ``SegmentPlan.cost`` records when it wins)."""
    rank: float
    """What it was ranked by against the other pairs of its gait: ``cost`` plus the look-ahead."""
    terms: tuple[Cost, ...]
    """The parts of ``cost``, as the planner added them (their values sum to it)."""
    lookahead: tuple[Cost, ...] = ()
    """The parts of ``rank`` beyond ``cost`` (the planner's end table's look-ahead terms)."""
    gait: str | None = None
    start: str | None = None
    end_clip: str | None = None
    """The end clip (a stop, turning clip or take-off; the step for a step); None for a corner passed."""
    route: tuple[str, ...] = ()
    """The stance-change clips played first."""
    group: int = 0
    """Options of one group are ranked by ``rank``; the groups' winners by ``cost``."""
    change: str | None = None
    """A gait-change clip played inside the segment before the end: slowing down before the corner
    (``EndKind.SLOW``; ``gait`` is then the slower one) or speeding up (``gait`` the faster one)."""

    @property
    def label(self) -> str:
        """The option in words: ``"stop run_stop_l in run (from stand_start_run_f)"``."""
        if self.kind in (OptionKind.GAIT, OptionKind.MOVING, OptionKind.ROUTE) and self.gait is not None:
            end = f"{self.end_kind} " + (self.end_clip or "(corner passed in the gait)")
            text = (f"{self.change}, then " if self.change else "") + f"{end} in {self.gait}" \
                + (f" (from {self.start})" if self.start else "")
        elif self.kind is OptionKind.ACROSS:
            text = f"{self.start} across the corner in {self.gait}"
        elif self.kind is OptionKind.STEP or (self.kind is OptionKind.ROUTE and self.end_clip):
            text = f"step {self.end_clip}"
        else:
            text = self.kind.value
        return (f"{', '.join(self.route)} first, then " if self.route else "") + text

    def as_dict(self) -> dict[str, Any]:
        """The option as JSON: its words, figures and terms by name (``term.value``)."""
        return {"option": self.label, "kind": self.kind.name.lower(), "end_kind": str(self.end_kind),
                "gait": self.gait, "start": self.start, "end_clip": self.end_clip, "route": list(self.route),
                "change": self.change,
                "cost": _r(self.cost), "rank": _r(self.rank), "terms": _named(self.terms),
                "lookahead": _named(self.lookahead), "detail": _detail(self.terms + self.lookahead)}


@dataclass(frozen=True, slots=True)
class SegmentExplanation:
    """Why segment ``segment``'s plan won."""

    segment: int
    chosen: Option
    runner_up: Option | None
    """What the planner would have played without ``chosen`` (None: nothing else fits)."""
    options: tuple[Option, ...]
    """Every option weighed, in the planner's order."""
    not_offered: tuple[str, ...] = field(default=())
    """The ends the chosen gait has clips for that were not offered, or did not fit, each with the reason."""
    other_end: Option | None = None
    """What the planner would play were the chosen way of ending (end kind and clip) not there: the
    runner-up when that ends otherwise, else the best that does (None: every option ends so)."""

    def as_dict(self) -> dict[str, Any]:
        """The explanation as JSON: ``choice`` of the viewer's segment documents."""
        out = self.chosen.as_dict()
        out["runner_up"] = None if self.runner_up is None else self.runner_up.as_dict()
        out["other_end"] = None if self.other_end is None else self.other_end.as_dict()
        out["options"] = len(self.options)
        out["not_offered"] = list(self.not_offered)
        return out

    def text(self) -> str:
        """The explanation for people: the winner and the runner-up, term by term."""
        c, r = self.chosen, self.runner_up
        lines = [f"segment {self.segment}: {c.label}: cost {c.cost:.3f}"
                 + (f", ranked {c.rank:.3f} with the look-ahead" if c.lookahead else "")
                 + f" ({len(self.options)} option{'s' if len(self.options) != 1 else ''} weighed)"]
        if r is None:
            lines.append("  runner-up: none (nothing else fits)")
        else:
            by = "rank" if r.group == c.group else "cost"
            gap = (r.rank - c.rank) if by == "rank" else (r.cost - c.cost)
            ranked = f", ranked {r.rank:.3f}" if r.lookahead else ""
            lines.append(f"  runner-up: {r.label}: cost {r.cost:.3f}{ranked} ({by} +{gap:.3f})")
        o = self.other_end
        if o is not None and o is not r:
            lines.append(f"  best other ending: {o.label}: cost {o.cost:.3f}"
                         + (f", ranked {o.rank:.3f}" if o.lookahead else ""))
        mine, theirs = _named(c.terms + c.lookahead), _named(r.terms + r.lookahead) if r else {}
        names = list(mine) + [n for n in theirs if n not in mine]
        width = max((len(n) for n in names), default=4)
        lines.append(f"    {'term':<{width}}  {'chosen':>8}" + (f"  {'runner-up':>9}" if r else ""))
        for n in names:
            lines.append(f"    {n:<{width}}  {_cell(mine.get(n)):>8}" + (f"  {_cell(theirs.get(n)):>9}" if r else ""))
        lines += [f"  not offered: {why}" for why in self.not_offered]
        return "\n".join(lines)


def _r(v: float) -> float:
    out = round(float(v), 4) + 0.0
    return out if math.isfinite(out) else 0.0


def _cell(v: float | None) -> str:
    return "-" if v is None else f"{v + 0.0:.3f}"


def _named(terms: Sequence[Cost]) -> dict[str, float]:
    out: dict[str, float] = {}
    for t in terms:
        out[t.term.value] = out.get(t.term.value, 0.0) + t.value
    return {k: _r(v) for k, v in out.items()}


def _detail(terms: Sequence[Cost]) -> dict[str, str]:
    """Per weighted term, its weight's name and the amount it multiplied, for people."""
    return {t.term.value: f"{t.term.weight}" + (f" x {t.amount:.3g}" if t.amount is not None else "")
            for t in terms if t.term.weight is not None}


# -- the options ---------------------------------------------------------------------------------

def _lookahead(p: Planner, gait: int, segments: list[Segment], i: int) -> list[tuple[Cost, ...]]:
    """Per row of the end table of segment i in ``gait``, its look-ahead terms, as the planner's
    ``_end_table`` records them when it builds the table (on a copy of the path: a fresh memo)."""
    fresh = list(segments)
    room = p._memo(segments).get(("room",))
    if room is not None:  # the path's corner room, which decides what is offered
        p._memo(fresh)[("room",)] = room
    ledger: list[tuple[Cost, ...]] = []
    p._end_table(gait, fresh, i, ledger)
    p._memos.pop(id(fresh), None)
    return ledger


def _ends(p: Planner, gait: int, segments: list[Segment], i: int, remaining: float, phase: float, base: float,
          base_terms: list[Cost], group: int, kind: OptionKind, start: str | None) -> list[Option]:
    """Every end of segment i in ``gait`` that fits ``remaining`` (after a start costing ``base``)."""
    rows = p._score_rows(gait, segments, i)
    look = _lookahead(p, gait, segments, i)
    out = []
    for e, row in enumerate(rows):
        key, fit = p._end_cost(gait, remaining, phase, row)
        if key == math.inf:  # it does not fit (the planner's own test)
            continue
        terms = list(base_terms)
        cost = p._fill_cost(segments, i, gait, remaining, row[0], row[1], row[2], base, fit, terms)
        out.append(Option(kind, row[0], cost, key + base, tuple(terms), look[e], p.state_names[gait], start,
                          p.names[row[1]] if row[1] >= 0 else None, (), group))
    return out


def _moving(p: Planner, state: CharacterState, segments: list[Segment], i: int) -> list[Option]:
    gait = state.state
    if p._speed[gait] <= 0:
        return []
    remaining = segments[i].length - state.offset
    out = _ends(p, gait, segments, i, remaining, state.phase, 0.0, [], 0, OptionKind.MOVING, None)
    best = decide(out)
    seg = segments[i]
    if p._slows[gait] and (best is None or best.end_kind is EndKind.STOP) and i < len(segments) - 1 \
            and not (seg.end_flags & _NOT_ACROSS):  # the planner's rule (``Planner._moving_options``)
        slow = _slow(p, state, segments, i, gait, remaining)
        if best is None or any(o.rank < best.rank for o in slow):
            return out + slow
    return out


def _slow(p: Planner, state: CharacterState, segments: list[Segment], i: int, gait: int,
          remaining: float) -> list[Option]:
    """The ways to slow down before the corner (``Planner._slow_ways``), as options of the moving group."""
    parts: list[list[Cost]] = []
    out = []
    for (rank, cost, c, way, left, _fit1, fit2, _run_in, tail), terms in zip(
            p._slow_ways(state, segments, i, gait, remaining, parts), parts, strict=True):
        slower = p._dst[c]
        terms = list(terms)
        total = p._fill_cost(segments, i, slower, left, way[0], way[1], way[2], cost, fit2, terms)
        if tail is not None:  # (its parts are among the terms already)
            total += tail[3]
        out.append(Option(OptionKind.MOVING, EndKind.SLOW, total, rank, tuple(terms),
                          (Cost(Term.NEXT_SEGMENT, rank - total),), p.state_names[slower], None,
                          p.names[way[1]] if way[1] >= 0 else None, change=p.names[c]))
    return out


def _gait(p: Planner, state: CharacterState, segments: list[Segment], i: int, gait: int, starts: Sequence[int],
          group: int) -> list[Option]:
    """A gait's (start, end) pairs: the three starts nearest the segment's heading, as the planner tries."""
    seg = segments[i]
    need = wrap(seg.heading - state.facing)
    miss = [abs((p._dir[c] - need + 180.0) % 360.0 - 180.0) for c in starts]
    remaining = seg.length - state.offset
    out: list[Option] = []
    nearest = sorted(range(len(starts)), key=miss.__getitem__)[:3]
    covered = miss[nearest[0]] <= p._cap  # the planner's rule: a start within its correction covers the way
    for k in nearest:
        if covered and miss[k] > p._cap:
            continue  # (no turn in place before another start then)
        clip = starts[k]
        terms: list[Cost] = []
        base, _turns = p._start_base(state.state, state.facing, seg.heading, clip, miss[k], terms)
        if base == math.inf:
            continue
        out += _ends(p, gait, segments, i, remaining - p._space[clip], p._after_start[clip], base, terms, group,
                     OptionKind.GAIT, p.names[clip])
    return out


def _idle(p: Planner, state: CharacterState, segments: list[Segment], i: int, depth: int,
          visited: frozenset[int], groups: list[int]) -> list[Option]:
    """The planner's ``_idle_options``, every candidate costed (no bound skips any)."""
    seg = segments[i]
    stance = state.state
    remaining = seg.length - state.offset
    out: list[Option] = []

    def group() -> int:
        groups[0] += 1
        return groups[0]

    goes_on = i < len(segments) - 1 and not (seg.end_flags & _STOP_FLAGS)
    terms: list[Cost] = []
    direct = p._direct_option(state, seg, goes_on, terms)
    if direct is not None:
        out.append(Option(OptionKind.STEP, EndKind.STOP, direct.cost, direct.cost, tuple(terms),
                          end_clip=direct.actions[0].clip, group=group()))
    if remaining < 1e-6:
        turned = p._turn_only(state, seg)
        out.append(Option(OptionKind.TURN_ONLY, EndKind.STOP, turned.cost, turned.cost,
                          (Cost(Term.TURN_IN_PLACE, turned.cost),), group=group()))
        return out
    gaits = p.allowed_gaits(seg.flags)
    starts = p._starts
    for gait in gaits:
        if (stance, gait) in starts:
            out += _gait(p, state, segments, i, gait, starts[(stance, gait)], group())
    if goes_on:
        ledger: list[tuple[int, int, list[Cost]]] = []
        across = p._across_options(state, segments, i, p._ways_from(stance, seg.flags)[1], ledger)
        for cand, (gait, clip, parts) in zip(across, ledger, strict=True):
            out.append(Option(OptionKind.ACROSS, EndKind.PASS, cand.cost, cand.cost, tuple(parts),
                              gait=p.state_names[gait], start=p.names[clip], group=group()))
    unasked = UNASKED_STANCE_COST if any((stance, g) in starts for g in gaits) else 0.0
    routed: set[int] = set()
    for gait in gaits:
        if depth < 2 and (stance, gait) not in starts:
            # Two gaits reached by the same stance change give the planner the same candidates twice (it
            # plays the first of equals); they are listed once, so that the runner-up is another option.
            first = p._route_first(state, gait, visited | {stance})
            if first in routed:
                continue
            routed.add(first)
            out += _route(p, state, segments, i, gait, depth, visited | {stance}, unasked, groups)
    return out


def _route(p: Planner, state: CharacterState, segments: list[Segment], i: int, gait: int, depth: int,
           visited: frozenset[int], unasked: float, groups: list[int]) -> list[Option]:
    """The planner's ``_via_route``: the stance change, then each candidate the new stance offers."""
    first = p._route_first(state, gait, visited)
    if first < 0:
        return []
    after = after_direct(p.core, first, state)
    extra = (Cost(Term.STANCE_CHANGE, float(p.duration[first])),) + (
        (Cost(Term.UNASKED_STANCE, unasked),) if unasked else ())
    out = []
    for o in _winners(_idle(p, after, segments, i, depth + 1, visited, groups)):
        cost = o.cost + float(p.duration[first])  # as the planner's _via_route adds them
        cost += unasked
        groups[0] += 1
        out.append(Option(OptionKind.ROUTE, o.end_kind, cost, cost, o.terms + extra, (), o.gait, o.start,
                          o.end_clip, (p.names[first],) + o.route, groups[0]))
    return out


def _winners(options: Sequence[Option]) -> list[Option]:
    """Each group's option of least ``rank`` (the first of equals), in the order the groups come."""
    best: dict[int, Option] = {}
    for o in options:
        if o.group not in best or o.rank < best[o.group].rank:
            best[o.group] = o
    return list(best.values())


def decide(options: Sequence[Option]) -> Option | None:
    """The option the planner plays: each group's least ``rank``, then of those the least ``cost``
    (the first of equals at both steps). None when there is none."""
    winners = _winners(options)
    if not winners:
        return None
    return min(winners, key=lambda o: o.cost)


def explain_segment(planner: Planner, state: CharacterState, segments: list[Segment], i: int) -> SegmentExplanation:
    """Why the planner plans segment ``i`` from ``state`` as it does (``Planner.plan_segment``'s
    arguments): every option it weighs, the winner (what ``plan_segment`` returns) and the runner-up."""
    p = planner
    seg = segments[i]
    if p._traversal[state.state]:
        state = p._traverse(state, seg, [])
    options: list[Option]
    if state.moving:
        options = _moving(p, state, segments, i)
        if not options:
            stop = p._emergency_stop(state, seg)
            options = [Option(OptionKind.SQUEEZED_STOP, EndKind.STOP, stop.cost, stop.cost,
                              (Cost(Term.SQUEEZED_STOP, stop.cost),), gait=p.state_names[state.state],
                              end_clip=stop.actions[0].clip)]
    else:
        options = _idle(p, state, segments, i, 0, frozenset(), [0])
        if not options:
            terms: list[Cost] = []
            _actions, _end, cost, _w = failsafe(p.core, state, seg, terms)
            options = [Option(OptionKind.FAILSAFE, EndKind.STOP, cost, cost, tuple(terms))]
    chosen = decide(options)
    assert chosen is not None
    runner_up = decide([o for o in options if o is not chosen])
    ending = (chosen.end_kind, chosen.end_clip)
    other_end = decide([o for o in options if (o.end_kind, o.end_clip) != ending])
    return SegmentExplanation(i, chosen, runner_up, tuple(options), not_offered(p, state, segments, i, chosen),
                              other_end)


def not_offered(p: Planner, state: CharacterState, segments: list[Segment], i: int, chosen: Option) -> tuple[str, ...]:
    """The kinds of end (``ends.ENTRIES``) the chosen gait has clips for but was offered none of at
    segment i's end, one reason each, by the planner's own tests (its ``_allowed_and_fastest``,
    ``arc_fits``, ``_can_finish`` and the set's ``turn_warp_deg``)."""
    if chosen.gait is None or chosen.kind is OptionKind.STEP:
        return ()
    gait = p.state_names.index(chosen.gait)
    seg = segments[i]
    rows = p._score_rows(gait, segments, i)
    out: list[str] = []
    if chosen.kind is OptionKind.MOVING:  # offered, but no room left for them
        remaining = seg.length - state.offset
        out += [f"{r[0]} {p.names[r[1]]}: needs {r[2] - r[7]:.2f} m before the end point"
                + (" (warped as far as it may be)" if r[7] > 0 else "") + f", {remaining:.2f} m left"
                for r in rows if r[1] >= 0 and p._end_cost(gait, remaining, state.phase, r)[0] == math.inf]
    offered = {r[0] for r in rows}
    columns = [c for c in p.core.columns[gait] if KIND_OF_CODE[c.code] not in offered]
    if not columns:
        return tuple(out)
    if i == len(segments) - 1 or seg.end_flags & _STOP_FLAGS:
        why = "the path ends here" if i == len(segments) - 1 else \
            f"the point is flagged {'/'.join(sorted(seg.end_flags & _STOP_FLAGS))}"
        return (*out, f"{', '.join(sorted({str(KIND_OF_CODE[c.code]) for c in columns}))}: {why} "
                      f"(only stops are offered)")
    if "jump" in seg.end_flags:
        return (*out, f"{', '.join(sorted({str(KIND_OF_CODE[c.code]) for c in columns}))}: the point is flagged "
                      f"jump (only stops and take-offs are offered)")
    nxt = segments[i + 1]
    alpha = wrap(nxt.heading - seg.heading)
    allowed, _fastest = p._allowed_and_fastest(nxt.flags)
    room = p._corner_room(segments, i)
    for code in sorted({c.code for c in columns}):
        kind, offer = KIND_OF_CODE[code], OFFER_OF_CODE[code]
        cols = [c for c in columns if c.code == code]
        if offer is Offer.JUMP_FLAG:
            out.append(f"{kind}: the point is not flagged jump")
        elif offer is Offer.STOPPED_CORNER:
            out.append(f"{kind}: " + ("offered only to a moving character" if not state.moving else
                                      f"{chosen.gait} has a way on here, or slowing down is no quicker than stopping"))
        elif offer is Offer.SHALLOW_CORNER:
            arc = arc_fits(p._arc[gait], seg[7], seg[8], nxt[7], nxt[8], seg[5], nxt[5])
            if abs(alpha) > PASS_TURN_DEG and not arc:
                out.append(f"{kind}: the corner turns {abs(alpha):.1f} deg, more than {PASS_TURN_DEG:g} deg, and "
                           f"{chosen.gait}'s arc (radius {p._arc[gait]:.2f} m) does not fit it (more than 60 deg, or "
                           f"its tangent longer than {ARC_ROOM:g} of a segment)")
            elif gait not in allowed:
                out.append(f"{kind}: the next segment does not allow {chosen.gait}")
            elif not p._arc_in_room(gait, alpha, seg[5], nxt[5], room):
                out.append(f"{kind}: {chosen.gait}'s arc goes {pass_cut(p._arc[gait], alpha, seg[5], nxt[5]):.2f} m "
                           f"inside the corner, which leaves the character's disc {room:.2f} m")
            else:
                out.append(f"{kind}: the next segment cannot be finished in {chosen.gait} after passing the corner")
        elif offer is Offer.MATCHING_TURN:
            def miss(c):  # type: ignore[no-untyped-def]
                return abs((c.turn - alpha + 180.0) % 360.0 - 180.0)
            near = min(cols, key=miss)
            if miss(near) > p._turn_warp:
                out.append(f"{kind}: the corner turns {alpha:+.1f} deg; the nearest turning clip, {p.names[near.clip]} "
                           f"({near.turn:+.0f} deg), is {miss(near):.1f} deg off, more than the set's turn_warp_deg "
                           f"{p._turn_warp:g}")
            elif near.to not in allowed:
                out.append(f"{kind}: {p.names[near.clip]} matches the corner, but the next segment does not allow "
                           f"{p.state_names[near.to]}")
            elif not turn_in_room(near.carry, alpha, room):
                out.append(f"{kind}: {p.names[near.clip]} matches the corner, but its curve goes "
                           f"{turn_cut(near.carry, near.carry, alpha):.2f} m inside it, which leaves the character's "
                           f"disc {room:.2f} m")
            else:
                out.append(f"{kind}: {p.names[near.clip]} matches the corner, but the next segment cannot be finished "
                           f"in {p.state_names[near.to]} after its {near.carry:.2f} m")
    return tuple(out)


def explain_plan(planner: Planner, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
                 start: CharacterState | None = None, start_state: int | None = None,
                 facing: float | None = None, room: Sequence[float] | None = None,
                 explain: bool = True, end_state: int | None = None) -> tuple[Plan, list[SegmentExplanation]]:
    """Plan a path (``Planner.plan``'s arguments) and explain each of its segments (none when
    ``explain`` is false: the plan alone, as ``Planner.plan`` makes it)."""
    plan = planner.plan(points, flags, start, start_state, facing, room, end_state)
    if not explain:
        return plan, []
    segments, state = planner.path_segments(points, flags, start, start_state, facing, room)
    out = []
    for sp in plan.segments:
        out.append(explain_segment(planner, state, segments, sp.segment))
        state = sp.end
    return plan, out


def explain_path(tables: Tables, points: list[tuple[float, float]], flags: list[frozenset[str]] | None = None,
                 start_state: str | None = None, facing: float | None = None, explain: bool = True,
                 room: Sequence[float] | None = None, end_stance: str | None = None,
                 ) -> tuple[Plan, list[SegmentExplanation]]:
    """``plan_path`` and each segment explained (``start_state`` and ``end_stance`` name stances;
    ``room`` the corners' room, ``Planner.plan``; ``explain_plan``)."""
    st = None if start_state is None else stance_index(tables, start_state)
    end = None if end_stance is None else stance_index(tables, end_stance)
    return explain_plan(Planner(tables), points, flags, start_state=st, facing=facing, room=room, explain=explain,
                        end_state=end)


__all__ = ["Option", "OptionKind", "SegmentExplanation", "decide", "explain_path", "explain_plan", "explain_segment",
           "not_offered"]
