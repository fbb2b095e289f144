"""The colours of every picture and page: clip roles, the level, paths, feet and events.

A leaf module (no imports but ``enum``), so that the graph command, the matplotlib pictures and the
HTML pages all read the same colours without loading the planner. ``Role`` says what a clip does
(toolkit/view/roles.py decides it for a plan's actions, toolkit/diagram for a set's clips).
"""

from __future__ import annotations

from enum import Enum

WALKABLE = "#fafafa"
WALKABLE_EDGE = "#cfd8dc"
CORRIDOR = "#dbeafe"
CORRIDOR_EDGE = "#93c5fd"
BLOCKED = "#b0bec5"
"""Not walkable: the background behind the walkable polygons."""
LIMIT = "#000000"
"""The centre's limit: the line the character's centre keeps its radius behind (dashed)."""
FLAGGED = "#ffe0b2"
FLAGGED_EDGE = "#ffb74d"
PLANNED = "#1565c0"
"""The processed (planned) path."""
FUNNEL = "#9e9e9e"
START = "#2e7d32"
GOAL = "#c62828"


class Role(str, Enum):
    START = "start"
    GAIT = "gait"
    TAKEOFF = "takeoff"
    TRAVERSAL = "traversal"
    LANDING = "landing"
    TURN = "turn"
    GAIT_CHANGE = "gait change"
    STOP = "stop"
    IN_PLACE = "in place"
    STANCE = "stance change"
    EXTRA = "extra"
    FAILSAFE = "fail-safe"

    def __str__(self) -> str:
        return self.value


COLOURS: dict[Role, str] = {
    Role.START: "#2e7d32",      # green: the character sets off
    Role.GAIT: "#a5d6a7",       # pale sage: the base of a plan (not the path's blue, not the grey of walls)
    Role.TAKEOFF: "#ef6c00",
    Role.TRAVERSAL: "#ffb300",
    Role.LANDING: "#8d6e63",
    Role.TURN: "#7b1fa2",       # purple: turning while moving
    Role.GAIT_CHANGE: "#827717",  # olive: walk to run and back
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
           "flagged": FLAGGED, "flagEdge": FLAGGED_EDGE, "limit": LIMIT, "obstacle": OBSTACLE, "start": START,
           "goal": GOAL,
           "left": FEET["left"], "right": FEET["right"]}
"""The colours the HTML page draws with (it reads them from the document), the pictures' own."""

AGENT_COLOURS = ("#1f77b4", "#aec7e8", "#ff7f0e", "#ffbb78", "#2ca02c", "#98df8a", "#d62728", "#ff9896", "#9467bd",
                 "#c5b0d5", "#8c564b", "#c49c94", "#e377c2", "#f7b6d2", "#7f7f7f", "#c7c7c7", "#bcbd22", "#dbdb8d",
                 "#17becf", "#9edae5")
"""A crowd's track colours (matplotlib's tab20), agent by agent; the picture and the page both use them."""


def agent_colour(agent: int) -> str:
    return AGENT_COLOURS[agent % len(AGENT_COLOURS)]


def agent_key(agents: int) -> str:
    """The legend's words for a crowd's tracks: whether each agent has a colour of its own."""
    n = len(AGENT_COLOURS)
    if agents <= n:
        return f"track ({agents} agent{'s' if agents != 1 else ''}, one colour each)"
    return f"track ({agents} agents; the {n} colours repeat: agents {n} apart share one)"
