"""Navigation: levels in, processed paths out.

``loaders`` reads navmesh OBJ files, Moving AI grid maps and polylines into a ``Level`` of convex
polygons; ``search`` locates points and finds the path (``anyangle``: Polyanya, the Euclidean
shortest path; or A* over the polygons and the funnel), in one piece or sliced (``PathQuery``);
``process`` shapes the path for animations; ``plan_path`` does all three.
"""

from __future__ import annotations

from dataclasses import dataclass

from .clearance import clearance_level
from .level import Level, Point, Portal
from .loaders import Polyline, grid_level, load_grid_map, load_level, load_obj, load_polyline
from .process import ProcessedPath, ProcessOptions, path_walkable, process_path, segment_walkable
from .search import (
    CORRIDORS,
    DEFAULT_CORRIDOR,
    Corridor,
    Extents,
    Location,
    PathQuery,
    RawPath,
    find_corridor,
    find_corridor_detour,
    find_path,
    locate,
    string_pull,
)


@dataclass
class PathResult:
    level: Level
    """The level searched (the clearance level when ``radius`` > 0)."""
    raw: RawPath
    path: ProcessedPath
    radius: float = 0.0
    """The clearance kept from walls (metres)."""


def path_on_level(level: Level, start: list[float], goal: list[float], options: ProcessOptions,
                  corridor: str = DEFAULT_CORRIDOR, *, radius: float = 0.0,
                  extents: Extents | None = None) -> PathResult:
    """Find and process a path between two points given in the level's own coordinates; ``corridor``
    is the search (``shortest``, ``taut`` or ``detour``: see ``search.CORRIDORS``), ``radius`` the
    clearance kept from walls (metres; the result's level is then the clearance level searched),
    ``extents`` how far from the walkable area an end may lie (``search.locate``)."""
    a, ah = level.from_level(start)
    b, bh = level.from_level(goal)
    query = PathQuery(level, a, b, ah, bh, corridor=corridor, radius=radius, extents=extents)
    raw = query.result()
    return PathResult(query.level, raw, process_path(query.level, raw, options), radius)


def path_from_polyline(poly: Polyline, options: ProcessOptions, *, radius: float = 0.0) -> PathResult:
    """Process a given polyline (its corridor, if any, bounds every change). A polyline without a
    corridor walks the open plane, where a clearance ``radius`` changes nothing; one with a corridor
    takes none (``clearance.clearance_level``)."""
    from .clearance import clearance_level
    from .search import Corridor as _Corridor

    level = clearance_level(poly.level, radius)
    start = locate(level, poly.points[0], None, "first point")
    goal = locate(level, poly.points[-1], None, "last point")
    raw = RawPath(start, goal, _Corridor([start.poly], []), list(poly.points), [0.0] * len(poly.points))
    return PathResult(level, raw, process_path(level, raw, options, poly.flags), radius)


def character_radius(tables: object) -> float | None:
    """The animation set's character radius (metres), when its compiled tables carry one."""
    derived = getattr(tables, "derived", {})
    value = derived.get("character_radius_m") if isinstance(derived, dict) else None
    return float(value) if isinstance(value, (int, float)) and value >= 0 else None


__all__ = ["CORRIDORS", "DEFAULT_CORRIDOR", "Corridor", "Level", "Location", "PathQuery", "PathResult", "Point",
           "Extents", "Polyline", "Portal", "character_radius", "clearance_level",
           "ProcessOptions", "ProcessedPath", "RawPath", "find_corridor", "find_corridor_detour", "find_path",
           "grid_level", "load_grid_map", "load_level", "load_obj", "load_polyline", "locate", "path_from_polyline",
           "path_on_level", "path_walkable", "process_path", "segment_walkable", "string_pull"]
