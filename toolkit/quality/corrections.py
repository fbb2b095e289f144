"""What each planned clip was asked to do beyond its own motion: the one adapter between plans and metrics.

The planner's ``Action`` has typed fields for the corrections it makes (``end_kind``,
``turn_warp_deg``, ``start_correction_deg``, ``step_stretch``). Plans made before the planner fills
them carry their defaults; this module then derives the same figures from the plan's geometry and the
compiled tables (turn warp = planned heading change - the clip's authored turn, and so on). Every
metric reads corrections through ``facts`` only, so which source is used is decided here, once:
``fields_filled`` says whether a plan carries the planner's own figures.

``own_motion`` is where a clip would take the root by itself, in its start facing: the tables'
displacement and turn for direct transitions and stance changes, the space along the authored
direction for starts, the space forward for stops, take-offs and landings, and for turning clips
the planned run-in to the corner then the run-out along the authored turn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from ..compile.tables import Tables
from ..execution.playback import turn_control
from ..kinds import ActionKind, ClipKind, EndKind, StateKind
from ..planning.model import Action, wrap


class Facts(NamedTuple):
    """One action's kinds and planned corrections (degrees, ratios)."""

    clip: int
    """Row in the tables (-1 when the clip is not in them)."""
    end_kind: EndKind | None
    turning: bool
    """A posttransfer from a gait into a gait (a turning clip, or a gait change played across a corner)."""
    stops: bool
    """Ends in a stance (a stop, or a clip played on the spot that leaves the character idle)."""
    authored_turn: float
    authored_direction: float
    turn_warp_deg: float
    start_correction_deg: float
    step_stretch: float
    own: tuple[float, float, float]
    """(forward, left, turn): the clip's own root motion from its start pose."""


def fields_filled(actions: Sequence[Action]) -> bool:
    """Whether the planner filled the correction fields: some action carries an ``end_kind`` or a
    correction other than its default (a plan whose every field holds its default gives the same
    figures either way)."""
    return any(a.end_kind is not None or a.turn_warp_deg != 0.0 or a.start_correction_deg != 0.0
               or a.step_stretch != 1.0 for a in actions)


def facts(a: Action, tables: Tables, filled: bool) -> Facts:
    """The kinds and corrections of one planned (or played) action."""
    try:
        i = tables.clip_index(a.clip)
    except ValueError:
        i = -1
    c, st = tables.clips, tables.states
    kind = ClipKind(int(c["kind"][i])) if i >= 0 else ClipKind.UNUSED
    turn = float(c["turn"][i]) if i >= 0 else 0.0
    direction = float(c["direction"][i]) if i >= 0 else 0.0
    space = float(c["space"][i]) if i >= 0 else 0.0
    src = int(c["from"][i]) if i >= 0 else -1
    dst = int(c["to"][i]) if i >= 0 else -1
    to_stance = dst >= 0 and int(st["kind"][dst]) == StateKind.STANCE
    from_gait = src >= 0 and int(st["kind"][src]) == StateKind.TRANSFER
    to_gait = dst >= 0 and int(st["kind"][dst]) == StateKind.TRANSFER and int(st["transfer_kind"][dst]) == 0
    turning = kind == ClipKind.POSTTRANSFER and from_gait and to_gait
    planned_turn = wrap(a.heading_out - a.heading_in)
    stops = a.kind in (ActionKind.POSTTRANSFER, ActionKind.EXTRA) and kind == ClipKind.POSTTRANSFER and to_stance

    # Own motion in the clip's start facing.
    if kind in (ClipKind.DIRECT, ClipKind.STANCE):
        fwd, left = (float(v) for v in c["displacement"][i])
        own = (fwd, left, turn)
    elif kind == ClipKind.PRETRANSFER:
        r = math.radians(direction)
        own = (space * math.cos(r), space * math.sin(r), direction)
    elif turning:
        corner = turn_control(a)  # the executor's own corner of a turning clip's arc
        if corner is None:
            own = (space, 0.0, turn)
        else:
            before, carry = math.dist(a.start, corner), math.dist(corner, a.end)
            r = math.radians(turn)
            own = (before + carry * math.cos(r), carry * math.sin(r), turn)
    elif kind == ClipKind.POSTTRANSFER:
        own = (space, 0.0, turn)
    else:
        own = (0.0, 0.0, 0.0)

    if filled:
        end = EndKind(a.end_kind) if a.end_kind is not None else None
        return Facts(i, end, turning, stops, turn, direction, a.turn_warp_deg, a.start_correction_deg,
                     a.step_stretch, own)
    # Derived from the plan's geometry and the tables (the planner's fields not yet filled).
    end_kind: EndKind | None = None
    if kind == ClipKind.POSTTRANSFER:
        if src >= 0 and int(st["transfer_kind"][src]) == 1:  # a landing: out of a traversal, ends no segment
            end_kind = None
        elif to_stance:
            end_kind = EndKind.STOP
        elif dst >= 0 and int(st["transfer_kind"][dst]) == 1:
            end_kind = EndKind.TRAVERSE
        elif turning:
            end_kind = EndKind.TURN
    turn_warp = wrap(planned_turn - turn) if turning else 0.0
    start_corr = wrap(planned_turn - direction) if kind == ClipKind.PRETRANSFER else 0.0
    authored = math.hypot(own[0], own[1])
    stretch = math.dist(a.start, a.end) / authored if kind == ClipKind.DIRECT and authored > 1e-6 else 1.0
    if stops and a.kind == ActionKind.POSTTRANSFER and space > 1e-6:  # a stop played over more or less than its space
        stretch = math.dist(a.start, a.end) / space
    return Facts(i, end_kind, turning, stops, turn, direction, turn_warp, start_corr, stretch, own)


__all__ = ["Facts", "facts", "fields_filled"]
