"""Navigation: levels in, processed paths out.

``loaders`` reads navmesh OBJ files, Moving AI grid maps and polylines into a ``Level`` of convex
polygons; ``search`` locates points, runs A* over the polygons and string-pulls the corridor;
``process`` shapes the path for animations; ``plan_path`` does all three.
"""

from __future__ import annotations

from dataclasses import dataclass

from .level import Level, Point, Portal
from .loaders import Polyline, grid_level, load_grid_map, load_level, load_obj, load_polyline
from .process import ProcessedPath, ProcessOptions, path_walkable, process_path, segment_walkable
from .search import (
    CORRIDORS,
    Corridor,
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
    raw: RawPath
    path: ProcessedPath


def path_on_level(level: Level, start: list[float], goal: list[float], options: ProcessOptions,
                  corridor: str = "taut") -> PathResult:
    """Find and process a path between two points given in the level's own coordinates; ``corridor``
    is the polygon search (``taut``, or ``detour`` for the corridors Detour's findPath picks)."""
    a, ah = level.from_level(start)
    b, bh = level.from_level(goal)
    raw = find_path(level, a, b, ah, bh, corridor=corridor)
    return PathResult(level, raw, process_path(level, raw, options))


def path_from_polyline(poly: Polyline, options: ProcessOptions) -> PathResult:
    """Process a given polyline (its corridor, if any, bounds every change)."""
    from .search import Corridor as _Corridor

    start = locate(poly.level, poly.points[0], None, "first point")
    goal = locate(poly.level, poly.points[-1], None, "last point")
    raw = RawPath(start, goal, _Corridor([start.poly], []), list(poly.points), [0.0] * len(poly.points))
    return PathResult(poly.level, raw, process_path(poly.level, raw, options, poly.flags))


__all__ = ["CORRIDORS", "Corridor", "Level", "Location", "PathQuery", "PathResult", "Point", "Polyline", "Portal",
           "ProcessOptions", "ProcessedPath", "RawPath", "find_corridor", "find_corridor_detour", "find_path",
           "grid_level", "load_grid_map", "load_level", "load_obj", "load_polyline", "locate", "path_from_polyline",
           "path_on_level", "path_walkable", "process_path", "segment_walkable", "string_pull"]
