"""What each clip of a plan *does*, for pictures and pages: the one place that decides its colour.

``ActionKind`` (toolkit/kinds.py) says what an entry of an action stack is; a picture needs one step
finer, because a posttransfer can be a stop, a turn while moving or a take-off, and a reader must see
where the character stops. ``Role`` is that finer reading, derived from the action's kind and the
compiled tables' state kinds (never from clip names). The page and the matplotlib pictures both
colour by it, so the legend means the same thing everywhere.
"""

from __future__ import annotations

from ..compile.tables import Tables
from ..kinds import ActionKind, ClipKind, StateKind, TransferKind
from ..planning.model import Action
from .palette import COLOURS, EVENT_COLOURS, EXECUTED, FEET, LABEL_COLOURS, OBSTACLE, PALETTE, Role

__all__ = ["COLOURS", "EVENT_COLOURS", "EXECUTED", "FEET", "LABEL_COLOURS", "OBSTACLE", "PALETTE", "Role", "gait_of",
           "role"]


def role(action: Action, tables: Tables) -> Role:
    """The role of one planned or played action (its kind, and for posttransfers what they enter)."""
    kind = ActionKind(action.kind)
    if kind is ActionKind.PRETRANSFER:
        return Role.START
    if kind is ActionKind.STANCE:
        return Role.STANCE
    if kind is ActionKind.DIRECT:
        return Role.IN_PLACE
    if kind is ActionKind.EXTRA:
        return Role.EXTRA
    if kind is ActionKind.FAILSAFE:
        return Role.FAILSAFE
    clip = _clip_number(tables, action.clip)
    if clip is None:  # a clip the tables do not know (never from the planner): say what the kind says
        return Role.GAIT if kind is ActionKind.TRANSFER else Role.STOP
    states, clips = tables.states, tables.clips
    if kind is ActionKind.TRANSFER:
        gait = int(clips["from"][clip]) if int(clips["kind"][clip]) == ClipKind.LOOP else -1
        if gait >= 0 and int(states["transfer_kind"][gait]) == TransferKind.TRAVERSAL:
            return Role.TRAVERSAL
        return Role.GAIT
    src, dst = int(clips["from"][clip]), int(clips["to"][clip])
    if int(states["kind"][dst]) == StateKind.STANCE:
        return Role.STOP
    if int(states["transfer_kind"][dst]) == TransferKind.TRAVERSAL:
        return Role.TAKEOFF
    if int(states["transfer_kind"][src]) == TransferKind.TRAVERSAL:
        return Role.LANDING
    return Role.TURN if src == dst else Role.GAIT_CHANGE


def gait_of(action: Action, tables: Tables) -> int | None:
    """The transfer state an action plays in (its speed-scale and playback-rate limits), if any."""
    clip = _clip_number(tables, action.clip)
    if clip is None:
        return None
    clips = tables.clips
    kind = ActionKind(action.kind)
    if kind is ActionKind.TRANSFER or kind is ActionKind.POSTTRANSFER:
        state = int(clips["from"][clip])
    elif kind is ActionKind.PRETRANSFER:
        state = int(clips["to"][clip])
    else:
        return None
    return state if int(tables.states["kind"][state]) == StateKind.TRANSFER else None


def _clip_number(tables: Tables, name: str) -> int | None:
    try:
        return tables.clip_names.index(name)
    except ValueError:
        return None
