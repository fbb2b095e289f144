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
searched with no clearance (Recast erodes it by the agent radius when it bakes it: the mesh is where
the centre may go, the disc is 0), and its string-pulled corners lie on the eroded boundary's
vertices, where the room is 0: given no room, arcs and turning clips cut the erosion band at every
corner (N1 at 296a6e3: 905 / 350 / 528 frames off the mesh, up to 0.17 m); given that room, every
corner was a stop. So a navmesh path's corners are merged and moved off the boundary as a grid
path's are, with the set's whole margin (``corner_margin(capped=False)``: no search is narrowed by
it), a corner trading a little of a neighbour's room for its own (``widen_corners``' ``trade``),
each walk from its point's own floor and each corner's room against its own floor's walls
(``_navmesh_route``). A polyline (``--path``) is processed as it is, with no room.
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
from .navigation.search import Extents, heights_along
from .navigation.walls import corner_room, wall_heights, walls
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
WIDEN_PASSES = 3
"""How many times ``widen_corners`` goes over a navmesh path's corners (``trade``)."""
WIDEN_REACH = 1.5
"""On a navmesh (``widen_corners``' ``trade``), a corner moves at most this many times the margin
(over the cosine of half its turn) from where the search left it: the legs turn with it, so a move of
the margin alone leaves a little less room than the margin (the civilian's 70-90 degree corners:
0.108-0.134 of its 0.138)."""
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


def corner_margin(tables: Any, capped: bool = True) -> float:
    """The clearance a path keeps beyond the character's radius so that its corners can be turned:
    the deepest a turning clip (at its own turn, ``sweep.turn_cut``) or a passed corner's arc (60
    degrees at its gait's radius, ``sweep.pass_cut``) goes inside a corner, at most the radius (a grid
    path is searched with it: more closes narrow passages). ``capped`` False: all of it (a navmesh's
    corners are moved off the boundary where the polygon has room, ``_navmesh_route``; no search
    is narrowed by it)."""
    turns, _half, arcs, _shortest = _turn_cuts(tables)
    cuts = turns + [pass_cut(r, 60.0, math.inf, math.inf) for r in arcs if r > 0]
    deepest = max(cuts, default=0.0)
    return min(deepest, radius_of(tables)) if capped else deepest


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
    """The corner margin asked for (0: none, as on a polyline; on a navmesh all of it, uncapped)."""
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
    wall_height: np.ndarray | None = None
    """On a navmesh, the floor's height at each wall's ends (``walls.wall_heights``): a corner's room is
    measured against its own floor's walls; None: every wall bounds every point (a flat level)."""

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
        heights = heights_near(self.path, points) if self.wall_height is not None else None
        return corner_room(self.walls, points, self.disc, self.span, heights, self.wall_height)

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
    flags = list(result.path.flags)
    if level.kind == "navmesh":
        return _navmesh_route(result, tables, wall, span)
    # against the level's own walls with the disc (the searched level's boundary touches the path at
    # its corners: it was searched with the margin)
    free = walk_level if walk_level is not None else result.level  # where the centre may go (the real ends too)
    if margin > 0:
        points, flags = merge_corners(free, points, flags, merge_length(tables))
    rooms = corner_room(wall, points, disc, span)
    if margin > 0 and any(r < margin - 1e-9 for r in rooms):
        points, rooms = widen_corners(free, wall, points, flags, rooms, disc, span, margin)
    if points != [(float(p[0]), float(p[1])) for p in result.path.points]:
        result = _with_points(result, points, flags)
    return Route(result, disc, margin, wall, span, tuple(rooms), walk_level, level)


def _navmesh_route(result: PathResult, tables: Any, wall: np.ndarray, span: float) -> Route:
    """The route on a navmesh, its corners given room to turn: the navmesh is where the centre may go
    (Recast eroded it by the agent radius when it baked it: the disc is 0), and its string-pulled path
    bends at the eroded boundary's vertices, where the room is 0 (a turning clip or an arc cut into the
    erosion band at every corner: N1, 905 / 350 / 528 frames outside the mesh, up to 0.17 m). So, as on
    a grid map: two corners a short leg apart are made one (``merge_corners``) and every corner with
    less room than ``corner_margin`` is moved away from its inside as far as the mesh lets both its legs
    follow (``widen_corners``); the planner is given each corner's room against the mesh's walls of
    the corner's own floor (``walls.wall_heights``: a bridge over a corner is not its wall), and where
    no move gives a corner room the planner knows it has none. Walks start on the polygon of the
    point's own floor (``_FloorWalk``)."""
    level = result.level
    margin = corner_margin(tables, capped=False)
    path = result.path
    points = [(float(p[0]), float(p[1])) for p in path.points]
    flags = list(path.flags)
    heights = [float(h) for h in path.heights]
    wall_h = wall_heights(level) if len(wall) == len(walls(level)) else None
    walk = _FloorWalk(level)
    if margin > 0:
        points, flags = merge_corners(level, points, flags, merge_length(tables), heights=heights, walk=walk)
        heights = heights_near(path, points)
    rooms = corner_room(wall, points, 0.0, span, heights, wall_h)
    if margin > 0 and any(r < margin - 1e-9 for r in rooms):
        points, rooms = widen_corners(level, wall, points, flags, rooms, 0.0, span, margin, heights=heights,
                                      wall_height=wall_h, walk=walk, trade=True)
    if points != [(float(p[0]), float(p[1])) for p in path.points]:
        result = _with_points(result, points, flags, heights)
        # the moved corners' own floor heights (``_with_points`` reads them off the mesh; widening measured
        # with the old corner's): the room measured as a re-plan's is (``room_for``)
        rooms = corner_room(wall, points, 0.0, span, list(result.path.heights), wall_h)
    return Route(result, 0.0, margin, wall, span, tuple(rooms), None, level, wall_h)


class _FloorWalk:
    """Whether a segment stays on a navmesh, walked from the polygon of its start's own floor: where
    floors overlap in plan, the one whose height at the start is nearest ``height`` (a walk from the
    floor above would follow the wrong floor's portals)."""

    def __init__(self, level: Level) -> None:
        self.level = level

    def __call__(self, p: Point, q: Point, height: float | None) -> bool:
        level = self.level
        starts = level.polygons_at(p)
        if height is not None and len(starts) > 1:
            starts = [min(starts, key=lambda s: abs(level.height_at(s, p) - height))]
        return any(walk_polys(level, p, q, s) is not None for s in starts) if starts else False


Walk = Any
"""``walk(p, q, height at p) -> bool``: whether the segment p -> q stays walkable (``_FloorWalk``)."""


def _plain_walk(level: Level) -> Walk:
    return lambda p, q, _h: walk_polys(level, p, q) is not None


def merge_corners(searched: Level, points: list[Point], flags: list[frozenset[str]], shortest: float,
                  heights: Sequence[float] | None = None, walk: Walk | None = None,
                  ) -> tuple[list[Point], list[frozenset[str]]]:
    """Two corners without flags joined by a leg shorter than ``shortest`` (``merge_length``) made one
    corner where the level allows: (the points, their flags). The one corner is where the legs before
    and after meet, extended (two turns the same way: the corner taken wide, one turn of their sum),
    else the short leg's middle (a jog: a turn of what is left of the two); the first of these whose
    two legs stay in ``searched`` (where the centre may go: the level searched, or the one at the
    radius alone where the ends were moved off a wall for the search, ``Route.walk_level``). Then a
    first or last leg shorter than ``shortest`` loses its corner where the line from the path's end to
    the point past that corner stays in ``searched`` (a hook the search left by an end beside a wall:
    R1, the sentry stopped 0.3 m before its goal twice). ``walk`` and ``heights`` (per point): how
    walkability is tested, from which floor (``_FloorWalk`` on a navmesh); default: ``walk_polys``."""
    pts, fl = list(points), list(flags)
    hs: list[float | None] = list(heights) if heights is not None else [None] * len(pts)
    walks = walk if walk is not None else _plain_walk(searched)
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
            h0, h1 = hs[k], hs[k + 1]
            hx = None if h0 is None or h1 is None else (h0 + h1) / 2.0  # (near both corners: their floor)
            if walks(pts[k - 1], x, hs[k - 1]) and walks(x, pts[k + 2], hx):
                pts[k:k + 2] = [x]
                del fl[k + 1]
                hs[k:k + 2] = [hx]
                break
        else:
            k += 1
    # a short first or last leg: its corner dropped where the line from the end past it stays walkable
    for first in (True, False):
        if len(pts) < 3:
            break
        k = 1 if first else len(pts) - 2
        end, far, h_far = (pts[0], pts[2], hs[2]) if first else (pts[-1], pts[-3], hs[-3])
        if math.dist(end, pts[k]) < shortest and not fl[k] and walks(far, end, h_far):
            del pts[k]
            del fl[k]
            del hs[k]
    return pts, fl


def widen_corners(searched: Level, wall: np.ndarray, points: list[Point], flags: list[frozenset[str]],
                  rooms: list[float], disc: float, span: float, margin: float, heights: Sequence[float] | None = None,
                  wall_height: np.ndarray | None = None, walk: Walk | None = None,
                  trade: bool = False) -> tuple[list[Point], list[float]]:
    """Corners with less room than ``margin`` moved away from their inside where the level allows:
    (the points, their room). A corner without flags is moved outward along its bisector by what its
    room lacks (divided by the cosine of half its turn: what moving the corner gains at its segments)
    or ``WIDEN_STEPS`` of that, the first move whose two segments stay in ``searched`` (where the
    centre may go, as ``merge_corners`` has it) and that gains
    ``WIDEN_MIN_GAIN_M`` without taking a neighbour's room below ``margin`` (or below what it had);
    each corner in path order, its room measured as ``corner_room`` does, against the level's walls
    (with ``heights`` per point and ``wall_height``, those of its floor). ``walk`` as ``merge_corners``
    takes it. With ``trade`` (a navmesh, where every corner starts with no room), a move may take
    some of a neighbour's room where the least room of the three corners (each counted up to the
    margin, the least first, then the next: ``_leximin_gain``) grows by ``WIDEN_MIN_GAIN_M`` (or half
    of what the corner lacks, when it lacks less than twice that: the civilian's 0.12 of 0.138), and the
    corners are gone over again (``WIDEN_PASSES``) so that a neighbour that gave room gets it back
    where the level has it; each corner moves along its own outward direction as the search left
    it (the obstacle it bends round is on that corner's inside: a neighbour's move can flip the turn
    of a slight corner, whose new "outside" is then the wall; a corner of under 3 degrees moves off
    the wall it grazes, ``_off_the_wall``), and never further than ``WIDEN_REACH`` times the margin
    (over the cosine of half its turn) from where it was."""
    pts, room = list(points), list(rooms)
    hs: list[float | None] = list(heights) if heights is not None else [None] * len(pts)
    walks = walk if walk is not None else _plain_walk(searched)
    # (trade: each corner's, as the search left it; a corner of under 3 degrees too, off the wall it grazes)
    outward = [_outward(pts, k) or _off_the_wall(pts, k, wall) if trade else None for k in range(len(pts))]
    shift = [0.0] * len(pts)  # (trade: how far each corner has been moved along it)
    for _ in range(WIDEN_PASSES if trade else 1):
        moved_any = False
        for k in range(1, len(pts) - 1):
            if room[k] >= margin - 1e-9 or flags[k]:
                continue
            here = outward[k] if trade else _outward(pts, k)
            if here is None:
                continue
            wx, wy, gain = here
            vx, vy = pts[k]
            if trade:  # from where the search left it, at most the move that gives the whole margin
                vx, vy = vx - wx * shift[k], vy - wy * shift[k]
            lo, hi = max(k - 2, 0), min(k + 3, len(pts))
            for f in WIDEN_STEPS:
                d = (margin - room[k]) / gain * f
                if trade:
                    d = min(shift[k] + d, WIDEN_REACH * margin / gain)
                    if d <= shift[k] + 1e-9:
                        break
                moved = (vx + wx * d, vy + wy * d)
                if not walks(pts[k - 1], moved, hs[k - 1]) or not walks(moved, pts[k + 1], hs[k]):
                    continue
                local = pts[lo:hi]
                local[k - lo] = moved
                got = corner_room(wall, local, disc, span, None if heights is None else list(heights)[lo:hi],
                                  wall_height)
                around = [(j, got[j - lo]) for j in (k - 1, k + 1) if 0 < j < len(pts) - 1]
                if trade:
                    before = [room[k]] + [room[j] for j, _r in around]
                    ok = _leximin_gain(before, [got[k - lo]] + [r for _j, r in around], margin) >= \
                        min(WIDEN_MIN_GAIN_M, (margin - room[k]) / 2.0)
                else:
                    ok = got[k - lo] >= room[k] + WIDEN_MIN_GAIN_M and \
                        not any(r < min(room[j], margin) - 1e-9 for j, r in around)
                if not ok:
                    continue
                pts[k] = moved
                shift[k] = d
                room[k] = got[k - lo]
                for j, r in around:
                    room[j] = r
                moved_any = True
                break
        if not moved_any:
            break
    return pts, room


def _outward(pts: Sequence[Point], k: int) -> tuple[float, float, float] | None:
    """The unit direction away from the inside of corner ``k`` (along its bisector) and the cosine
    of half its turn (at least 0.3: what moving the corner gains at its segments); None: an end, a
    leg of no length or a turn under about 3 degrees (no inside to speak of)."""
    if k <= 0 or k >= len(pts) - 1:
        return None
    (ax, ay), (vx, vy), (bx, by) = pts[k - 1], pts[k], pts[k + 1]
    la, lb = math.hypot(vx - ax, vy - ay), math.hypot(bx - vx, by - vy)
    if la < 1e-9 or lb < 1e-9:
        return None
    ix, iy, ox, oy = (vx - ax) / la, (vy - ay) / la, (bx - vx) / lb, (by - vy) / lb
    wx, wy = ix - ox, iy - oy
    w = math.hypot(wx, wy)
    if w < 0.05:
        return None
    return wx / w, wy / w, max(math.sqrt(max(1.0 + (ix * ox + iy * oy), 0.0) / 2.0), 0.3)


def _off_the_wall(pts: Sequence[Point], k: int, wall: np.ndarray) -> tuple[float, float, float] | None:
    """For a corner of under about 3 degrees (``_outward`` has none): the unit normal of its legs'
    mean direction on the side away from the walls that meet at the corner (a string-pulled path
    grazing a boundary vertex on a straight line: the wall is on one side), and a gain of 1; None: an
    end, no wall at the corner, or walls on both sides."""
    if k <= 0 or k >= len(pts) - 1 or not len(wall):
        return None
    (ax, ay), (vx, vy), (bx, by) = pts[k - 1], pts[k], pts[k + 1]
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return None
    dx, dy = dx / length, dy / length
    ends = wall.reshape(-1, 2)
    at = np.hypot(ends[:, 0] - vx, ends[:, 1] - vy) < 1e-6  # wall ends at the corner
    if not at.any():
        return None
    other = wall[:, ::-1].reshape(-1, 2)[at]  # the far end of each wall that ends there
    side = dx * (other[:, 1] - vy) - dy * (other[:, 0] - vx)  # > 0: left of the path
    if (side > 1e-9).all():
        return dy, -dx, 1.0  # the walls on the left: move right
    if (side < -1e-9).all():
        return -dy, dx, 1.0
    return None


def _leximin_gain(before: Sequence[float], after: Sequence[float], cap: float) -> float:
    """How much ``after`` betters ``before`` where it first differs, each counted up to ``cap`` and
    sorted, the least first (negative: worse there; 0: the same)."""
    for b, a in zip(sorted(min(r, cap) for r in before), sorted(min(r, cap) for r in after), strict=True):
        if abs(a - b) > 1e-9:
            return a - b
    return 0.0


def heights_near(path: ProcessedPath, points: Sequence[Point]) -> list[float]:
    """Per point, the height of ``path`` where it passes nearest in plan (linear along each segment):
    the floor of a point moved a little off the path (a widened or merged corner, a re-plan's)."""
    pts = np.asarray(path.points, dtype=np.float64).reshape(-1, 2)
    hs = np.asarray(path.heights, dtype=np.float64)
    if len(pts) < 2:
        return [float(hs[0]) if len(hs) else 0.0] * len(points)
    a, b = pts[:-1], pts[1:]
    d = b - a
    l2 = np.maximum((d * d).sum(axis=1), 1e-18)
    out = []
    for p in points:
        t = np.clip(((np.asarray(p) - a) * d).sum(axis=1) / l2, 0.0, 1.0)
        gap = ((a + t[:, None] * d - np.asarray(p)) ** 2).sum(axis=1)
        j = int(np.argmin(gap))
        out.append(float(hs[j] + t[j] * (hs[j + 1] - hs[j])))
    return out


def _with_points(result: PathResult, points: list[Point], flags: list[frozenset[str]],
                 heights: Sequence[float] | None = None) -> PathResult:
    """``result`` with its path's points moved or merged (``widen_corners``, ``merge_corners``), their
    ``heights`` (None: a grid level, 0), its corridor the polygons the new polyline runs through."""
    old, level = result.path, result.level
    polys: list[int] = []
    floors = heights is not None and level.kind == "navmesh"
    for k, (p, q) in enumerate(zip(points, points[1:], strict=False)):
        start = None
        if floors and heights is not None:  # each leg walked from its start's own floor (floors over floors)
            under, h = level.polygons_at(p), heights[k]
            start = min(under, key=lambda s: abs(level.height_at(s, p) - h)) if under else None
        for poly in walk_polys(level, p, q, start) or []:
            if not polys or polys[-1] != poly:
                polys.append(poly)
    if floors and polys:
        heights = heights_along(level, polys, points)
    path = ProcessedPath(points=list(points), heights=list(heights) if heights is not None else [0.0] * len(points),
                         flags=list(flags),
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


__all__ = ["DEFAULT_RADIUS_M", "END_SHIFT", "MARGIN_STEPS", "WIDEN_MIN_GAIN_M", "WIDEN_PASSES", "WIDEN_REACH",
           "WIDEN_STEPS", "Route", "corner_margin", "corner_span", "ends_off_the_wall", "heights_near", "merge_corners",
           "merge_length", "radius_of", "route", "route_on_level", "widen_corners"]
