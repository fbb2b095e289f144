"""The route a set takes on a level: where its path is searched and how much room its corners leave.

One decision, used by every caller that plans on a level (the judge, ``locomo plan --level`` and
``simulate --level``, ``evaluate``, the executor's re-plans): on a grid map the path is searched with
the character's radius plus ``corner_margin`` (room to turn: the deepest the set's arcs and turning
clips go inside a corner), else, where that finds no route, with 2/3, 1/3 of the margin and none
(``MARGIN_STEPS``). Where the margin finds no route only because an end lies nearer a wall than
radius plus margin (a random pair drawn beside a wall), that end is moved out to the nearest point
with the margin's clearance for the search (``ends_off_the_wall``: at most ``END_SHIFT`` of the
margin) and put back as the path's end point, so the corners keep their margin: with the whole route
searched at the radius alone, every corner of it touched a wall (room 0), and the civilian and the
soldier stopped there (R1: 14 of the civilian's 16 stops, 19 of the soldier's 41). The planner is then
given each corner's room (``navigation.walls.corner_room`` against the level's own walls with the
character's disc, within ``corner_span`` of the corner). A navmesh is
searched with no clearance (Recast erodes it by the agent radius when it bakes it) and its corners
are given no room: string-pulled, they lie on the eroded boundary, where the room is 0, so every corner
was a stop (the bundled courtyard stopped at (20, 6) and lost its jump). Its arcs and turning clips
may cut into the erosion band; keeping them out needs the navmesh path's corners moved off the boundary
where the polygon has room, which is not built. A polyline (``--path``) is processed as it is, with no room.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from .errors import NavigationError
from .kinds import ClipKind, StateKind
from .navigation import (
    DEFAULT_CORRIDOR,
    Level,
    PathResult,
    ProcessedPath,
    ProcessOptions,
    character_radius,
    path_on_level,
    segment_walkable,
)
from .navigation.clearance import clearance_level
from .navigation.loaders import load_level
from .navigation.request import ends_of, polyline_path, search_settings
from .navigation.search import Extents
from .navigation.walls import corner_room, walls
from .planning.core import PlanTables
from .planning.sweep import pass_cut, turn_cut

Point = tuple[float, float]

DEFAULT_RADIUS_M = 0.3
"""The character's radius when the tables carry none (``settings.character_radius_m``'s default)."""
MARGIN_STEPS = 3
END_SHIFT = 2.0
"""How far (times the margin tried, in plan x and y) ``ends_off_the_wall`` may move an end for the search."""
"""A grid path is searched with the radius plus the corner margin, then with 2/3, 1/3 of it and none,
until one finds a route (a start or goal near a wall, a narrow passage)."""


def radius_of(tables: Any) -> float:
    """The character's radius: the set's ``settings.character_radius_m`` (compiled as
    ``derived.character_radius_m``), else ``DEFAULT_RADIUS_M`` (the setting's default, for tables
    compiled before it)."""
    value = character_radius(tables)
    return value if value is not None else DEFAULT_RADIUS_M


def _turn_cuts(tables: Any) -> tuple[list[float], float, list[float]]:
    """(how deep each turning clip into a gait cuts at its own turn, the longest such clip's half
    space, each gait's arc radius): what ``corner_margin`` and ``corner_span`` read, made once per
    tables object (``PlanTables`` is not free: about 0.5 ms)."""
    key = id(tables)
    hit = _FIGURES.get(key)
    if hit is not None and hit[0]() is tables:
        return hit[1]
    c, st = tables.clips, tables.states
    into_gait = (c["kind"] == ClipKind.POSTTRANSFER) & (st["kind"][c["to"]] == StateKind.TRANSFER)
    cuts = [turn_cut(float(space) / 2, float(space) / 2, float(turn))
            for space, turn in zip(c["space"][into_gait], c["turn"][into_gait], strict=True)]
    half = float(c["space"][into_gait].max()) / 2.0 if into_gait.any() else 0.0
    figures = (cuts, half, [float(r) for r in PlanTables(tables).arc])

    def forget(_ref: weakref.ReferenceType[Any], k: int = key) -> None:
        _FIGURES.pop(k, None)

    _FIGURES[key] = (weakref.ref(tables, forget), figures)
    return figures


_FIGURES: dict[int, tuple[weakref.ReferenceType[Any], tuple[list[float], float, list[float]]]] = {}


def corner_margin(tables: Any) -> float:
    """The clearance a path keeps beyond the character's radius so that its corners can be turned:
    the deepest a turning clip (at its own turn, ``sweep.turn_cut``) or a passed corner's arc (60
    degrees at its gait's radius, ``sweep.pass_cut``) goes inside a corner, at most the radius."""
    turns, _half, arcs = _turn_cuts(tables)
    cuts = turns + [pass_cut(r, 60.0, math.inf, math.inf) for r in arcs if r > 0]
    return min(max(cuts, default=0.0), radius_of(tables))


def corner_span(tables: Any) -> float:
    """How far from a corner the motion through it reaches along either segment: the longest run-in
    of a turning clip (half its space) or tangent of an arc (a 60-degree corner at its gait's radius)."""
    _turns, half, arcs = _turn_cuts(tables)
    return max([half] + [r * math.tan(math.radians(30.0)) for r in arcs])


@dataclass(frozen=True)
class Route:
    """A processed path for a set and what the planner and the executor hold it to."""

    result: PathResult
    """The search's result; ``result.level`` is the level searched (where the centre may go) and
    ``result.radius`` the clearance it was searched with (radius plus what margin found a route)."""
    disc: float
    """The radius of the character's disc the room (and the judge) measure with: the character's on
    a grid map, 0 on a navmesh (eroded when baked) and on a polyline."""
    margin: float
    """The corner margin asked for (0: none, as on a navmesh or a polyline)."""
    walls: np.ndarray | None
    """The level's own walls (``navigation.walls.walls``); None on a polyline (open ground or its corridor)."""
    span: float
    """``corner_span`` of the set: how far along each segment a corner's room is measured."""
    room: tuple[float, ...] | None
    """Per point of ``path``, the room its corner leaves (``Planner.plan(room=...)``); None: no room."""
    walk_level: Level | None = None
    """Where the centre may go when the ends were moved off a wall for the search (``ends_off_the_wall``:
    the level at the radius alone, which holds the real ends); None: ``result.level``."""

    @property
    def path(self) -> ProcessedPath:
        return self.result.path

    @property
    def points(self) -> list[Point]:
        return [(float(p[0]), float(p[1])) for p in self.result.path.points]

    def room_for(self, points: Sequence[Point]) -> list[float] | None:
        """The room of another path on this level (a re-plan's), as ``room`` is of this one."""
        if self.walls is None or self.room is None:
            return None
        return corner_room(self.walls, points, self.disc, self.span)

    def walkable(self, p: Point, q: Point) -> bool:
        """Whether the segment p -> q lies in the level searched (the executor's detour test)."""
        return segment_walkable(self.walk_level if self.walk_level is not None else self.result.level, p, q)


def route_on_level(level: Level, start: list[float], goal: list[float], tables: Any, options: ProcessOptions,
                   corridor: str = DEFAULT_CORRIDOR, radius: float | None = None, extents: str | None = None,
                   level_walls: np.ndarray | None = None) -> Route:
    """The route from ``start`` to ``goal`` (the level's own coordinates) on ``level`` for ``tables``.

    ``radius`` None is the set's clearance (``search_settings``: its character radius on grid maps, 0
    on navmeshes); given, it is the clearance searched with and the disc's radius on a grid map.
    ``level_walls``: the level's walls when the caller has them (``navigation.walls.walls(level)``).
    Raises ``NavigationError`` when no clearance down to the radius alone finds a route."""
    clearance, box = search_settings(level, tables, radius, extents)
    margin = corner_margin(tables) if clearance > 0 else 0.0
    steps = [clearance + margin * k / MARGIN_STEPS for k in range(MARGIN_STEPS, -1, -1)] if margin > 0 \
        else [clearance]
    result: PathResult | None = None
    error: NavigationError | None = None
    walk_level: Level | None = None
    for r in steps:
        try:
            result = path_on_level(level, start, goal, options, corridor=corridor, radius=r, extents=box)
            break
        except NavigationError as exc:
            error = exc
        if box is None and r > clearance:  # the ends moved off the wall for the search, then put back
            result = ends_off_the_wall(level, start, goal, options, corridor, clearance, r)
            if result is not None:
                walk_level = clearance_level(level, clearance)
                break
    if result is None:
        assert error is not None
        raise error
    disc = 0.0 if level.kind == "navmesh" else (radius if radius is not None else radius_of(tables))
    wall = walls(level) if level_walls is None else level_walls
    span = corner_span(tables)
    points = [(float(p[0]), float(p[1])) for p in result.path.points]
    # against the level's own walls with the disc (the searched level's boundary touches the path at
    # its corners: it was searched with the margin)
    room = None if level.kind == "navmesh" else tuple(corner_room(wall, points, disc, span))
    return Route(result, disc, margin, wall, span, room, walk_level)


def ends_off_the_wall(level: Level, start: list[float], goal: list[float], options: ProcessOptions, corridor: str,
                      clearance: float, radius: float) -> PathResult | None:
    """The path searched with clearance ``radius`` between ``start`` and ``goal`` each moved (when it
    lies nearer a wall than that) to the nearest point that has it, within ``END_SHIFT`` times
    ``radius - clearance``; the real ends then put back as the path's first and last points. None
    when no such point is near, no route joins them, or the leg from a real end to the path's next
    point leaves the level at ``clearance`` (the character's radius)."""
    reach = END_SHIFT * (radius - clearance)
    try:
        found = path_on_level(level, start, goal, options, corridor=corridor, radius=radius,
                              extents=Extents(reach, reach, 0.0))
    except NavigationError:
        return None
    pts = list(found.path.points)
    if len(pts) < 2:
        return None
    a, b = level.from_level(start)[0], level.from_level(goal)[0]
    near = clearance_level(level, clearance)
    if len(pts) == 2:
        if not segment_walkable(near, a, b):
            return None
    elif not (segment_walkable(near, a, pts[1]) and segment_walkable(near, pts[-2], b)):
        return None
    pts[0], pts[-1] = a, b
    return replace(found, path=replace(found.path, points=pts))


def route(tables: Any, level_file: Path | None, start: list[float] | None, goal: list[float] | None,
          path_file: Path | None, up: str = "y", cell_size: float = 1.0, corridor: str = DEFAULT_CORRIDOR,
          radius: float | None = None, extents: str | None = None) -> tuple[Route, str]:
    """The route ``locomo plan`` and ``simulate`` follow and the name of what it is on: a polyline
    file (processed as it is, no room), a level file with its ends, or (neither given) the bundled
    courtyard from DEFAULT_FROM to DEFAULT_TO (``request.ends_of``)."""
    options = ProcessOptions.from_tables(tables)
    level_file, start, goal = ends_of(level_file, start, goal, path_file)
    if path_file is not None:
        result = polyline_path(path_file, tables, options, radius)
        return Route(result, 0.0, 0.0, None, 0.0, None), path_file.name
    assert level_file is not None and start is not None and goal is not None
    level = load_level(level_file, up=up, cell_size=cell_size)
    return route_on_level(level, start, goal, tables, options, corridor, radius, extents), level_file.name


__all__ = ["DEFAULT_RADIUS_M", "END_SHIFT", "MARGIN_STEPS", "Route", "corner_margin", "corner_span",
           "ends_off_the_wall", "radius_of", "route", "route_on_level"]
