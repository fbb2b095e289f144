"""Building a plan's actions and warnings: each kind of action written in one place.

Both drivers decide the numbers (where a clip starts and ends, its speed scale and rate, the warp
of a turn, the correction of a start) in their own form, Python floats or arrays; the actions they
return are made here, so that the fields an action carries — its ``ActionKind``, its ``EndKind``,
the adjustments it makes (``turn_warp_deg``, ``start_correction_deg``, ``step_stretch``, speed scale,
playback rate) — and the note for people are written once. No code reads the note.
"""

from __future__ import annotations

import math

from ..kinds import ActionKind, EndKind
from .core import PlanTables, _total
from .costs import FAILSAFE_COST
from .ends import AFTER, After
from .model import Action, CharacterState, PlanningError, Point, Segment, along, wrap
from .terms import Cost, Term


def _signed_tenths(value: float) -> str:
    """``value`` with its sign and one decimal, a -0.0 printed +0.0 (notes never read "-0.0 deg")."""
    text = f"{value:+.1f}"
    return "+0.0" if text == "-0.0" else text


def _signed_units(value: float) -> str:
    """``value`` with its sign and no decimals, a -0 printed +0."""
    text = f"{value:+.0f}"
    return "+0" if text == "-0" else text


_SIGNED_DEGREES: dict[float, str] = {}


def _signed_degrees(value: float) -> str:
    """``f"{value:+.0f}"``, remembered by value (a clip's authored direction or turn: a set has few,
    and the notes of every start and turning clip print one)."""
    text = _SIGNED_DEGREES.get(value)
    if text is None:
        if len(_SIGNED_DEGREES) > 4096:
            _SIGNED_DEGREES.clear()
        text = _SIGNED_DEGREES[value] = f"{value:+.0f}"
    return text

# The kinds as module constants: an enum member looked up on its class costs ~0.2 us, a global ~20 ns.
_A_DIRECT = ActionKind.DIRECT
_A_FAILSAFE = ActionKind.FAILSAFE
_A_POSTTRANSFER = ActionKind.POSTTRANSFER
_A_PRETRANSFER = ActionKind.PRETRANSFER
_A_TRANSFER = ActionKind.TRANSFER
_E_PASS = EndKind.PASS
_CLIP_GAIT, _TRAVERSAL = After.CLIP_GAIT, After.TRAVERSAL

# (Actions are made with every field given in order: a named tuple built with keywords costs more.)

FEET = {0: "left", 1: "right", -1: None}
"""A foot code as an action names it."""


def direct_action(t: PlanTables, clip: int, state: CharacterState, segment: int, trigger: float,
                  kind: ActionKind, note: str = "") -> Action:
    """A direct clip (a turn in place, a stance change, a step, a stop's follow-up) played from ``state``."""
    fwd, left = t.disp[clip]
    r = math.radians(state.facing)
    cos, sin = math.cos(r), math.sin(r)
    end = (state.position[0] + fwd * cos - left * sin, state.position[1] + fwd * sin + left * cos)
    out = wrap(state.facing + t.turn[clip])
    return Action(kind, t.names[clip], state.position, end, state.facing, out, trigger, 1.0, 1.0, t.dur[clip],
                  segment, note, None, None, 0.0, 0.0, 1.0)


def after_direct(t: PlanTables, clip: int, state: CharacterState) -> CharacterState:
    """The state a direct clip played from ``state`` ends in."""
    fwd, left = t.disp[clip]
    r = math.radians(state.facing)
    cos, sin = math.cos(r), math.sin(r)
    pos = (state.position[0] + fwd * cos - left * sin, state.position[1] + fwd * sin + left * cos)
    facing = wrap(state.facing + t.turn[clip])
    return CharacterState(t.dst[clip], pos, facing, facing, False, 0.0, state.offset + math.hypot(fwd, left))


def step_action(t: PlanTables, clip: int, start: Point, end: Point, facing: float, trigger: float, remaining: float,
                step: float, segment: int) -> Action:
    """A step (direct transition) stretched from its authored ``step`` metres to ``remaining``."""
    stretch = remaining / step
    return Action(_A_DIRECT, t.names[clip], start, end, facing, facing, trigger, stretch, 1.0, t.dur[clip],
                  segment, f"warped {_signed_units((stretch - 1) * 100)}% to {remaining:.2f} m", None,
                  None, 0.0, 0.0, stretch)


def start_action(t: PlanTables, clip: int, start: Point, end: Point, facing: float, heading: float, trigger: float,
                 correction: float, segment: int) -> Action:
    """A start (pretransfer) steered by ``correction`` degrees off its authored direction."""
    note = f"direction {_signed_degrees(t.dir[clip])}, corrected {_signed_tenths(correction)} deg"
    return Action(_A_PRETRANSFER, t.names[clip], start, end, facing, heading, trigger, 1.0, 1.0, t.dur[clip],
                  segment, note, FEET[t.exit[clip]], None, 0.0, correction, 1.0)


def transfer_action(t: PlanTables, gait: int, start: Point, end: Point, heading: float, trigger: float, scale: float,
                    rate: float, duration: float, distance: float, segment: int, passes: bool = False) -> Action:
    """The transfer (the gait's loop) over ``distance`` at speed scale ``scale`` and playback ``rate``;
    ``passes``: it ends the segment itself, steering through the corner (``EndKind.PASS``)."""
    return Action(_A_TRANSFER, t.loop_names[gait], start, end, heading, heading, trigger, scale, rate,
                  duration, segment, f"{distance:.2f} m", None, _E_PASS if passes else None, 0.0, 0.0, 1.0)


def end_action(t: PlanTables, kind: EndKind, clip: int, start: Point, end: Point, heading_in: float,
               heading_out: float, trigger: float, rate: float, segment: int, warp: float = 0.0,
               stretch: float = 1.0) -> Action:
    """The clip that ends a segment in ``kind`` (see ``ends.ENTRIES``: the fields each kind writes);
    ``stretch``: a warped stop's played length / its space (``step_stretch``)."""
    after = AFTER[kind]
    note = ""
    if after is _CLIP_GAIT:
        note = f"turn {_signed_degrees(t.turn[clip])}, warp {_signed_tenths(warp)} deg"
    elif after is _TRAVERSAL:
        note = "takeoff"
    elif stretch != 1.0:
        note = f"stop warped {_signed_units((stretch - 1) * 100)}%"
    return Action(_A_POSTTRANSFER, t.names[clip], start, end, heading_in, heading_out, trigger, 1.0, rate,
                  t.dur[clip], segment, note, FEET[t.entry[clip]], kind, warp if after is _CLIP_GAIT else 0.0, 0.0,
                  stretch)


def wrong_foot_warning(t: PlanTables, segment: int, clip: int, gait: int) -> str:
    """The warning for an end clip no speed scale inside the gait's limits lands on the right foot."""
    what = f"'{t.names[clip]}'" if clip >= 0 else "the next segment's end clip (corner passed)"
    return (f"segment {segment}: {what} starts on the wrong foot (no speed scale inside the limits of "
            f"{t.state_names[gait]} lands on it)")


def failsafe(t: PlanTables, state: CharacterState, seg: Segment, terms: list[Cost] | None = None,
             ) -> tuple[list[Action], CharacterState, float, list[str]]:
    """What always works: turn toward the target, then step there (steps warped to fit). Returns
    the actions, the state reached, the cost and the warning; ``terms``, when given, gets the parts
    of the cost (``terms.Cost``)."""
    stance = state.state
    turns = t.turn_to(stance, wrap(seg.heading - state.facing), failsafe_only=True)
    steps = [int(c) for c in t.t.failsafe_step.row(stance)]
    if turns is None or not steps:
        raise PlanningError(f"stance {t.state_names[stance]} has no fail-safe turn and step, and nothing "
                            f"else reaches {seg.end} (validate the set: F001/F002)")
    actions: list[Action] = []
    s = state._replace(position=along(seg.start, seg.heading, state.offset))
    for q in turns:
        actions.append(direct_action(t, q, s, seg.index, state.offset, _A_FAILSAFE))
        s = after_direct(t, q, s)
    step = min(steps, key=lambda c: -t.step_lengths[c])
    step_len = t.step_lengths[step]
    remaining = seg.length - state.offset
    count = max(1, math.ceil(remaining / step_len - 1e-9)) if remaining > 1e-6 else 0
    heading = seg.heading
    pos = s.position
    for k in range(count):
        end = along(pos, heading, remaining / count)
        stretch = remaining / count / step_len
        actions.append(Action(_A_FAILSAFE, t.names[step], pos, end, s.facing, s.facing,
                              state.offset + k * remaining / count, stretch, 1.0, t.dur[step], seg.index,
                              note="fail-safe step", step_stretch=stretch))
        pos = end
    end_state = CharacterState(stance, seg.end, s.facing, s.facing, False)
    clips = _total([a.duration for a in actions], list(range(len(actions))))
    cost = FAILSAFE_COST + clips
    if terms is not None:
        terms += [Cost(Term.FAILSAFE, FAILSAFE_COST), Cost(Term.FAILSAFE_CLIPS, clips)]
    return actions, end_state, cost, [f"segment {seg.index}: fail-safe (turn and {count} step(s))"]


__all__ = ["FEET", "after_direct", "direct_action", "end_action", "failsafe", "start_action", "step_action",
           "transfer_action", "wrong_foot_warning"]
