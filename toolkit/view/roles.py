"""What each clip of a plan *does*, for pictures and pages: the one place that decides its colour.

``ActionKind`` (toolkit/kinds.py) says what an entry of an action stack is; a picture needs one step
finer, because a posttransfer can be a stop, a turn while moving or a take-off, and a reader must see
where the character stops. ``Role`` is that finer reading, derived from the action's kind and the
compiled tables' state kinds (never from clip names). The page and the matplotlib pictures both
colour by it, so the legend means the same thing everywhere.
"""

from __future__ import annotations

from enum import Enum

from ..compile.tables import Tables
from ..kinds import ActionKind, ClipKind, StateKind, TransferKind
from ..navigation.plot import (
    BLOCKED,
    CORRIDOR,
    CORRIDOR_EDGE,
    FLAGGED,
    FLAGGED_EDGE,
    FUNNEL,
    GOAL,
    PLANNED,
    START,
    WALKABLE,
    WALKABLE_EDGE,
)
from ..planning.model import Action


class Role(str, Enum):
    START = "start"
    GAIT = "gait"
    TAKEOFF = "takeoff"
    TRAVERSAL = "traversal"
    LANDING = "landing"
    TURN = "turn"
    STOP = "stop"
    IN_PLACE = "in place"
    STANCE = "stance change"
    EXTRA = "extra"
    FAILSAFE = "fail-safe"

    def __str__(self) -> str:
        return self.value


COLOURS: dict[Role, str] = {
    Role.START: "#2e7d32",      # green: the character sets off
    Role.GAIT: "#90a4ae",       # blue-grey: the neutral base of a plan (not the path's blue)
    Role.TAKEOFF: "#ef6c00",
    Role.TRAVERSAL: "#ffb300",
    Role.LANDING: "#8d6e63",
    Role.TURN: "#7b1fa2",       # purple: turning while moving
    Role.STOP: "#c62828",       # red: where the character stops
    Role.IN_PLACE: "#00838f",   # steps and turns on the spot
    Role.STANCE: "#5d4037",
    Role.EXTRA: "#ad1457",      # evasive and other inserted clips
    Role.FAILSAFE: "#212121",
}
"""Clip colours by role (also the page's lane colours)."""

LABEL_COLOURS: dict[Role, str] = {**COLOURS, Role.GAIT: "#455a64", Role.TRAVERSAL: "#9a6700"}
"""Clip-name colours by role: the fill colours, darker where a light fill would not read on white."""

EXECUTED = "#d81b60"
"""The executed root path (magenta: apart from the planned path's blue and from every clip colour)."""
OBSTACLE = "#616161"
EVENT_COLOURS = {"replan": "#6a1b9a", "obstacle_hit": "#c62828", "missed_start": "#ef6c00",
                 "left_corridor": "#ef6c00", "failsafe": "#212121", "warning": "#8d6e63"}
"""Executor and planner events, by the executor's event names."""
FEET = {"left": "#1e88e5", "right": "#fb8c00"}

PALETTE = {"planned": PLANNED, "executed": EXECUTED, "funnel": FUNNEL, "walkable": WALKABLE,
           "walkEdge": WALKABLE_EDGE, "corridor": CORRIDOR, "corridorEdge": CORRIDOR_EDGE, "blocked": BLOCKED,
           "flagged": FLAGGED, "flagEdge": FLAGGED_EDGE, "obstacle": OBSTACLE, "start": START, "goal": GOAL,
           "left": FEET["left"], "right": FEET["right"]}
"""The colours the HTML page draws with (it reads them from the document), the pictures' own."""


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
    return Role.TURN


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
