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
soldier stopped there (R1: 14 of the civilian's 16 stops, 19 of the soldier's 41). Two corners a
short leg apart are then made one (``merge_corners``), and where a narrow passage made the search
keep less than the whole margin, each corner short of it is moved away from its inside, as far as
the level lets both its legs follow (``widen_corners``: the way a runner takes a corner wide where
the floor allows). The planner is then given each corner's room (``navigation.walls.corner_room``
against the level's own walls with the character's disc, within ``corner_span`` of the corner). A navmesh is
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
from .navigation.process import walk_polys
from .navigation.request import ends_of, polyline_path, search_settings
from .navigation.search import Extents
from .navigation.walls import corner_room, walls
from .planning.core import PlanTables
from .planning.sweep import pass_cut, turn_cut

Point = tuple[float, float]

DEFAULT_RADIUS_M = 0.3
"""The character's radius when the tables carry none (``settings.character_radius_m``'s default)."""
MARGIN_STEPS = 3
"""A grid path is searched with the radius plus the corner margin, then with 2/3, 1/3 of it and none,
until one finds a route (a start or goal near a wall, a narrow passage)."""
END_SHIFT = 2.0
"""How far (times the margin tried, in plan x and y) ``ends_off_the_wall`` may move an end for the search."""
WIDEN_STEPS = (1.0, 0.75, 0.5, 0.25)
"""A corner with less room than the margin is tried moved outward by the room it lacks (along the
outside of its bisector, scaled so the room it gains is that), then by these fractions of it."""
WIDEN_MIN_GAIN_M = 0.02
"""A corner is moved only where its room grows by at least this much (and no neighbour's room drops
below the margin it had reached)."""


def radius_of(tables: Any) -> float:
    """The character's radius: the set's ``settings.character_radius_m`` (compiled as
    ``derived.character_radius_m``), else ``DEFAULT_RADIUS_M`` (the setting's default, for tables
    compiled before it)."""
    value = character_radius(tables)
    return value if value is not None else DEFAULT_RADIUS_M


def _turn_cuts(tables: Any) -> tuple[list[float], float, list[float], float]:
    """(how deep each turning clip into a gait cuts at its own turn, the longest such clip's half
    space, each gait's arc radius, ``merge_length``): what ``corner_margin``, ``corner_span`` and
    ``merge_length`` read, made once per tables object (``PlanTables`` is not free: about 0.5 ms)."""
    key = id(tables)
    hit = _FIGURES.get(key)
    if hit is not None and hit[0]() is tables:
        return hit[1]
    c, st = tables.clips, tables.states
    into_gait = (c["kind"] == ClipKind.POSTTRANSFER) & (st["kind"][c["to"]] == StateKind.TRANSFER)
    cuts = [turn_cut(float(space) / 2, float(space) / 2, float(turn))
            for space, turn in zip(c["space"][into_gait], c["turn"][into_gait], strict=True)]
    half = float(c["space"][into_gait].max()) / 2.0 if into_gait.any() else 0.0
    pt = PlanTables(tables)
    turning = {int(g) for g in c["from"][into_gait]}
    half_stride = max([pt.gait[g][0] * pt.gait[g][1] / 2.0 for g in turning], default=0.0)
    merge = float(c["space"][into_gait].min()) + half_stride if into_gait.any() else 0.0
    figures = (cuts, half, [float(r) for r in pt.arc], merge)

    def forget(_ref: weakref.ReferenceType[Any], k: int = key) -> None:
        _FIGURES.pop(k, None)

    _FIGURES[key] = (weakref.ref(tables, forget), figures)
    return figures


_FIGURES: dict[int, tuple[weakref.ReferenceType[Any], tuple[list[float], float, list[float], float]]] = {}


def corner_margin(tables: Any) -> float:
    """The clearance a path keeps beyond the character's radius so that its corners can be turned:
    the deepest a turning clip (at its own turn, ``sweep.turn_cut``) or a passed corner's arc (60
    degrees at its gait's radius, ``sweep.pass_cut``) goes inside a corner, at most the radius."""
    turns, _half, arcs, _shortest = _turn_cuts(tables)
    cuts = turns + [pass_cut(r, 60.0, math.inf, math.inf) for r in arcs if r > 0]
    return min(max(cuts, default=0.0), radius_of(tables))


def corner_span(tables: Any) -> float:
    """How far from a corner the motion through it reaches along either segment: the longest run-in
    of a turning clip (half its space) or tangent of an arc (a 60-degree corner at its gait's radius)."""
    _turns, half, arcs, _shortest = _turn_cuts(tables)
    return max([half] + [r * math.tan(math.radians(30.0)) for r in arcs])


def merge_length(tables: Any) -> float:
    """A leg shorter than this between two corners is merged into one corner where the level allows
    (``merge_corners``): the shortest turning clip's space (the run-out of one turn and the run-in of
    the next, at their shortest) and the longest half stride of the gaits that turn (a foot lands every
    half stride, and the next clip must start on its foot: with less than that left between the two
    clips the foot is down only by chance, and the character stopped: R1, 9 of the sentry's 23 stops,
    after its 20-degree turn's 1.1 m carry on den312d's 2.24 m legs). 0: a set with no turning clips
    merges nothing."""
    return _turn_cuts(tables)[3]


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
    source: Level | None = None
    """The level as loaded, before any clearance (the pictures draw its floor plan); None on a polyline."""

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
    if level.kind == "navmesh":
        return Route(result, disc, margin, wall, span, None, walk_level, level)
    flags = list(result.path.flags)
    free = walk_level if walk_level is not None else result.level  # where the centre may go (the real ends too)
    if margin > 0:
        points, flags = merge_corners(free, points, flags, merge_length(tables))
    rooms = corner_room(wall, points, disc, span)
    if margin > 0 and any(r < margin - 1e-9 for r in rooms):
        points, rooms = widen_corners(free, wall, points, flags, rooms, disc, span, margin)
    if points != [(float(p[0]), float(p[1])) for p in result.path.points]:
        result = _with_points(result, points, flags)
    return Route(result, disc, margin, wall, span, tuple(rooms), walk_level, level)


def merge_corners(searched: Level, points: list[Point], flags: list[frozenset[str]], shortest: float,
                  ) -> tuple[list[Point], list[frozenset[str]]]:
    """Two corners without flags joined by a leg shorter than ``shortest`` (``merge_length``) made one
    corner where the level allows: (the points, their flags). The one corner is where the legs before
    and after meet, extended (two turns the same way: the corner taken wide, one turn of their sum),
    else the short leg's middle (a jog: a turn of what is left of the two); the first of these whose
    two legs stay in ``searched`` (where the centre may go: the level searched, or the one at the
    radius alone where the ends were moved off a wall for the search, ``Route.walk_level``). Then a
    first or last leg shorter than ``shortest`` loses its corner where the line from the path's end to
    the point past that corner stays in ``searched`` (a hook the search left by an end beside a wall:
    R1, the sentry stopped 0.3 m before its goal twice)."""
    pts, fl = list(points), list(flags)
    k = 1
    while k < len(pts) - 2:
        (ax, ay), (vx, vy), (wx, wy), (bx, by) = pts[k - 1], pts[k], pts[k + 1], pts[k + 2]
        leg = math.hypot(wx - vx, wy - vy)
        if leg >= shortest or fl[k] or fl[k + 1]:
            k += 1
            continue
        la, lb = math.hypot(vx - ax, vy - ay), math.hypot(bx - wx, by - wy)
        candidates: list[Point] = []
        if la > 1e-9 and lb > 1e-9:
            ix, iy, ox, oy = (vx - ax) / la, (vy - ay) / la, (bx - wx) / lb, (by - wy) / lb
            det = ix * oy - iy * ox  # lines v + s * in and w - t * out meet where s * in + t * out = w - v
            if abs(det) > 1e-9:
                s_ = ((wx - vx) * oy - (wy - vy) * ox) / det
                t_ = (ix * (wy - vy) - iy * (wx - vx)) / det
                if 0.0 <= s_ <= 2.0 * leg and 0.0 <= t_ <= 2.0 * leg:
                    candidates.append((vx + ix * s_, vy + iy * s_))
        candidates.append(((vx + wx) / 2.0, (vy + wy) / 2.0))
        for x in candidates:
            if walk_polys(searched, pts[k - 1], x) is not None and walk_polys(searched, x, pts[k + 2]) is not None:
                pts[k:k + 2] = [x]
                del fl[k + 1]
                break
        else:
            k += 1
    # a short first or last leg: its corner dropped where the line from the end past it stays walkable
    for first in (True, False):
        if len(pts) < 3:
            break
        k = 1 if first else len(pts) - 2
        end, far = (pts[0], pts[2]) if first else (pts[-1], pts[-3])
        if math.dist(end, pts[k]) < shortest and not fl[k] and walk_polys(searched, far, end) is not None:
            del pts[k]
            del fl[k]
    return pts, fl


def widen_corners(searched: Level, wall: np.ndarray, points: list[Point], flags: list[frozenset[str]],
                  rooms: list[float], disc: float, span: float, margin: float) -> tuple[list[Point], list[float]]:
    """Corners with less room than ``margin`` moved away from their inside where the level allows:
    (the points, their room). A corner without flags is moved outward along its bisector by what its
    room lacks (divided by the cosine of half its turn: what moving the corner gains at its segments)
    or ``WIDEN_STEPS`` of that, the first move whose two segments stay in ``searched`` (where the
    centre may go, as ``merge_corners`` has it) and that gains
    ``WIDEN_MIN_GAIN_M`` without taking a neighbour's room below ``margin`` (or below what it had);
    each corner in path order, its room measured as ``corner_room`` does, against the level's walls."""
    pts, room = list(points), list(rooms)
    for k in range(1, len(pts) - 1):
        if room[k] >= margin - 1e-9 or flags[k]:
            continue
        (ax, ay), (vx, vy), (bx, by) = pts[k - 1], pts[k], pts[k + 1]
        la, lb = math.hypot(vx - ax, vy - ay), math.hypot(bx - vx, by - vy)
        if la < 1e-9 or lb < 1e-9:
            continue
        ix, iy, ox, oy = (vx - ax) / la, (vy - ay) / la, (bx - vx) / lb, (by - vy) / lb
        wx, wy = ix - ox, iy - oy  # away from the inside of the corner
        w = math.hypot(wx, wy)
        if w < 0.05:  # under about 3 degrees: no inside to speak of
            continue
        wx, wy = wx / w, wy / w
        gain = max(math.sqrt(max(1.0 + (ix * ox + iy * oy), 0.0) / 2.0), 0.3)  # cos(turn / 2)
        lo, hi = max(k - 2, 0), min(k + 3, len(pts))
        for f in WIDEN_STEPS:
            d = (margin - room[k]) / gain * f
            moved = (vx + wx * d, vy + wy * d)
            if walk_polys(searched, pts[k - 1], moved) is None or walk_polys(searched, moved, pts[k + 1]) is None:
                continue
            local = pts[lo:hi]
            local[k - lo] = moved
            got = corner_room(wall, local, disc, span)
            around = [(j, got[j - lo]) for j in (k - 1, k + 1) if 0 < j < len(pts) - 1]
            if got[k - lo] < room[k] + WIDEN_MIN_GAIN_M or \
                    any(r < min(room[j], margin) - 1e-9 for j, r in around):
                continue
            pts[k] = moved
            room[k] = got[k - lo]
            for j, r in around:
                room[j] = r
            break
    return pts, room


def _with_points(result: PathResult, points: list[Point], flags: list[frozenset[str]]) -> PathResult:
    """``result`` with its path's points moved or merged (``widen_corners``, ``merge_corners``; a grid
    level: heights 0), its corridor the polygons the new polyline runs through."""
    old = result.path
    polys: list[int] = []
    for p, q in zip(points, points[1:], strict=False):
        for poly in walk_polys(result.level, p, q) or []:
            if not polys or polys[-1] != poly:
                polys.append(poly)
    path = ProcessedPath(points=list(points), heights=[0.0] * len(points), flags=list(flags),
                         corridor=polys or list(old.corridor), raw_points=list(old.raw_points),
                         notes=old.notes + [f"corners merged or moved outward to leave room to turn: {len(points)} "
                                            f"points (were {len(old.points)})"])
    return PathResult(result.level, result.raw, path, result.radius)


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
    path = found.path
    pts, heights, flags = list(path.points), list(path.heights), list(path.flags)
    if len(pts) < 2:
        return None
    a, b = level.from_level(start)[0], level.from_level(goal)[0]
    near = clearance_level(level, clearance)
    pts[0], pts[-1] = a, b
    # a corner the moved end made (within the shift of the real end) is dropped where the real end sees
    # past it: else a leg of a few centimetres, stepped or a fail-safe (den312d row 0: 0.14 m)
    for first in (True, False):
        while len(pts) > 2:
            k, after, end = (1, 2, a) if first else (len(pts) - 2, len(pts) - 3, b)
            if flags[k] or math.dist(end, pts[k]) > reach or not segment_walkable(near, end, pts[after]):
                break
            del pts[k], heights[k], flags[k]
    if not all(segment_walkable(near, p, q) for p, q in ((pts[0], pts[1]), (pts[-2], pts[-1]))):
        return None
    return replace(found, path=replace(path, points=pts, heights=heights, flags=flags))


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


__all__ = ["DEFAULT_RADIUS_M", "END_SHIFT", "MARGIN_STEPS", "WIDEN_MIN_GAIN_M", "WIDEN_STEPS", "Route",
           "corner_margin", "corner_span", "ends_off_the_wall", "merge_corners", "merge_length", "radius_of", "route",
           "route_on_level", "widen_corners"]
