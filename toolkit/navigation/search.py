"""Path finding on a level: point location, A* over the polygon graph, the funnel algorithm.

A* runs over polygons; each polygon is entered at the point of its portal that lies on the
straightest line from where the previous one was entered toward the goal, so that g-costs follow
taut paths rather than portal midpoints. The corridor it finds is then string-pulled by the
funnel algorithm (Mononen's "simple stupid funnel") into the shortest path through it.

``corridor="detour"`` runs A* as Detour's ``dtNavMeshQuery::findPath`` does instead (each polygon
entered at the 3D midpoint of the edge it was first reached through, 3D distances, heuristic x
0.999, closed polygons reopened when reached cheaper), for a game whose runtime is Detour and wants
the same corridors offline; the string pulling is the same either way.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Generator
from dataclasses import dataclass, field

import numpy as np

from ..errors import NavigationError
from .anyangle import Query, build_mesh, warm_up
from .level import Level, Point, Portal, cross


@dataclass(frozen=True, slots=True)
class Location:
    poly: int
    point: Point
    height: float


@dataclass
class Corridor:
    """Polygons from start to goal and the portals between them (as left, right pairs)."""

    polys: list[int]
    portals: list[tuple[Point, Point]]


@dataclass
class RawPath:
    start: Location
    goal: Location
    corridor: Corridor
    points: list[Point]
    heights: list[float] = field(default_factory=list)

    @property
    def length(self) -> float:
        return sum(math.dist(a, b) for a, b in zip(self.points, self.points[1:], strict=False))


@dataclass(frozen=True, slots=True)
class Extents:
    """Half-extents of the box a point is looked for in, like Detour's ``findNearestPoly``: plan x and
    y and up, in metres."""

    x: float
    y: float
    up: float

    def __post_init__(self) -> None:
        for v in (self.x, self.y, self.up):
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"extents must be finite numbers >= 0, not {self.x:g}, {self.y:g}, {self.up:g}")


DETOUR_EXTENTS = Extents(2.0, 2.0, 4.0)
"""RecastDemo's half-extents (2, 4, 2 with Y up): the default on navmeshes."""
EXACT = Extents(0.0, 0.0, 0.0)
"""No tolerance: the point must lie on the walkable area (the default on grid maps and polylines)."""


def default_extents(level: Level) -> Extents:
    return DETOUR_EXTENTS if level.kind == "navmesh" else EXACT


def locate(level: Level, point: Point, height: float | None = None, what: str = "point",
           extents: Extents | None = None) -> Location:
    """The polygon a point is on, found as Detour's ``findNearestPoly`` finds it.

    Polygons whose plan area holds the point come first: with a height, those whose own vertical
    span, widened by ``extents.up``, holds it, the nearest floor in height winning; without, the one
    floor there (several floors need a height). Otherwise the nearest polygon whose closest point
    lies within the plan extents (and whose span holds the height) is taken, and the point moves to
    that closest point. ``extents`` defaults to ``default_extents(level)``.
    """
    flat = level.flat_height()
    hits = level.polygons_at(point)
    if height is None and flat is not None and hits:  # one floor: the first polygon holding the point
        return Location(hits[0], point, flat)
    ext = extents if extents is not None else default_extents(level)
    if height is None:
        floors = [(flat if flat is not None else level.height_at(i, point), i) for i in hits]
        heights = sorted({round(h, 3) for h, _ in floors})
        if len(heights) > 1:
            raise NavigationError(f"the {what} {_fmt(level, point, None)} is over {len(heights)} floors "
                                  f"(heights {', '.join(f'{h:g}' for h in heights)}); give its height too")
        if floors:
            h, i = min(floors)
            return Location(i, point, h)
    else:
        spans = _spans(level)
        over = [(abs(level.height_at(i, point) - height), i) for i in hits
                if spans[i, 0] - ext.up <= height <= spans[i, 1] + ext.up]
        if over:
            _, i = min(over)
            return Location(i, point, level.height_at(i, point))
    near = _nearest(level, point, height, ext) if ext.x > 0 or ext.y > 0 else None
    if near is not None:
        return near
    box = f"{ext.x / level.scale:g} x {ext.y / level.scale:g} in plan, {ext.up / level.scale:g} up"
    if ext.x > 0 or ext.y > 0 or ext.up > 0:
        where = f"(nothing within {box}: --extents)"
    else:
        where = "(give --extents X,Y,Z to accept the nearest walkable point)"
    if hits and height is not None:
        gap = min(abs(level.height_at(i, point) - height) for i in hits)
        raise NavigationError(f"the {what} {_fmt(level, point, height)} is off the walkable area: the floor "
                              f"there is {gap / level.scale:.2f} away in height {where}")
    raise NavigationError(f"the {what} {_fmt(level, point, height)} is off the walkable area {where}")


def _spans(level: Level) -> np.ndarray:
    """(P, 2): each polygon's lowest and highest vertex height (cached on the level)."""
    spans = getattr(level, "_spans", None)
    if spans is None:
        spans = np.empty((len(level.polys), 2))
        for i, idx in enumerate(level.polys):
            hs = level.verts[list(idx), 2]
            spans[i] = (hs.min(), hs.max())
        level._spans = spans  # type: ignore[attr-defined]
    return spans


def _nearest(level: Level, point: Point, height: float | None, ext: Extents) -> Location | None:
    """The nearest polygon point within the plan extents (3D distance, as Detour)."""
    b = level.boxes()
    x, y = point
    near = np.flatnonzero((b[:, 0] <= x + ext.x) & (b[:, 2] >= x - ext.x) & (b[:, 1] <= y + ext.y)
                          & (b[:, 3] >= y - ext.y))
    if height is not None:
        spans = _spans(level)
        near = near[(spans[near, 0] - ext.up <= height) & (spans[near, 1] + ext.up >= height)]
    best: tuple[float, int, Point, float] | None = None
    for i in near:
        c = _closest_on_polygon(level.polygon(int(i)), point)
        if abs(c[0] - x) > ext.x + 1e-12 or abs(c[1] - y) > ext.y + 1e-12:
            continue
        h = level.height_at(int(i), c)
        d = math.hypot(c[0] - x, c[1] - y, (h - height) if height is not None else 0.0)
        if best is None or d < best[0]:
            best = (d, int(i), c, h)
    if best is None:
        return None
    return Location(best[1], best[2], best[3])


def _closest_on_polygon(pts: list[Point], p: Point) -> Point:
    n = len(pts)
    if all(cross(pts[k], pts[(k + 1) % n], p) >= 0.0 for k in range(n)):
        return p
    best, best_d = p, math.inf
    for k in range(n):
        a, b = pts[k], pts[(k + 1) % n]
        dx, dy = b[0] - a[0], b[1] - a[1]
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else min(1.0, max(0.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
        c = (a[0] + dx * t, a[1] + dy * t)
        d = math.dist(c, p)
        if d < best_d:
            best, best_d = c, d
    return best


def _fmt(level: Level, point: Point, height: float | None) -> str:
    coords = level.to_level(point, height)
    if height is None and level.kind == "navmesh":
        coords = [coords[0], coords[2]] if level.up == "y" else coords[:2]
    return "(" + ", ".join(f"{c:g}" for c in coords) + ")"


def _entry(a: Point, b: Point, left: Point, right: Point) -> Point:
    """The point x of segment [left, right] minimising |a x| + |x b|."""
    dx, dy = right[0] - left[0], right[1] - left[1]
    length = math.hypot(dx, dy)
    if length < 1e-12:
        return left
    ux, uy = dx / length, dy / length
    da = -uy * (a[0] - left[0]) + ux * (a[1] - left[1])
    db = -uy * (b[0] - left[0]) + ux * (b[1] - left[1])
    ta = ux * (a[0] - left[0]) + uy * (a[1] - left[1])
    tb = ux * (b[0] - left[0]) + uy * (b[1] - left[1])
    wa, wb = abs(da), abs(db)
    t = (ta + tb) / 2.0 if wa + wb < 1e-12 else ta + (tb - ta) * wa / (wa + wb)
    t = min(max(t, 0.0), length)
    return (left[0] + ux * t, left[1] + uy * t)


def find_corridor(level: Level, start: Location, goal: Location) -> Corridor:
    """A* over polygons from the start's polygon to the goal's."""
    return _run(_taut_steps(level, start, goal))


def _run(steps: Generator[None, None, Corridor]) -> Corridor:
    """Run a stepwise search to its end."""
    while True:
        try:
            next(steps)
        except StopIteration as stop:
            return stop.value


def _taut_steps(level: Level, start: Location, goal: Location) -> Generator[None, None, Corridor]:
    """The taut A*, one polygon expansion per step (a generator that returns the corridor)."""
    if start.poly == goal.poly:
        return Corridor([start.poly], [])
    goal_point = goal.point
    portals = level.portals
    g: dict[int, float] = {start.poly: 0.0}
    entry: dict[int, Point] = {start.poly: start.point}
    parent: dict[int, tuple[int, Portal]] = {}
    heap: list[tuple[float, int, int]] = [(math.dist(start.point, goal_point), 0, start.poly)]
    closed: set[int] = set()
    counter = 0
    dist = math.dist
    while heap:
        _, _, u = heapq.heappop(heap)
        if u in closed:
            continue
        if u == goal.poly:
            break
        yield
        closed.add(u)
        here = entry[u]
        gu = g[u]
        for portal in portals[u]:
            v = portal.neighbour
            if v in closed:
                continue
            p = _entry(here, goal_point, portal.left, portal.right)
            cost = gu + dist(here, p)
            if v == goal.poly:
                cost += 0.0
            if cost < g.get(v, math.inf) - 1e-12:
                g[v] = cost
                entry[v] = p
                parent[v] = (u, portal)
                counter += 1
                heapq.heappush(heap, (cost + dist(p, goal_point), counter, v))
    if goal.poly not in parent:
        raise NavigationError("no route from the start to the goal on this level")
    return _walk_back(parent, start.poly, goal.poly)


def _walk_back(parent: dict, start: int, goal: int) -> Corridor:
    """The corridor from ``start`` to ``goal`` by the parents A* left (polygon, portal crossed)."""
    polys = [goal]
    steps: list[tuple[Point, Point]] = []
    node = goal
    while node != start:
        prev, portal = parent[node]
        steps.append((portal.left, portal.right))
        polys.append(prev)
        node = prev
    polys.reverse()
    steps.reverse()
    return Corridor(polys, steps)


def string_pull(start: Point, goal: Point, portals: list[tuple[Point, Point]]) -> list[Point]:
    """The funnel algorithm: the shortest path from start to goal through the portals in order."""
    gates = [(start, start), *portals, (goal, goal)]
    path = [start]
    apex = left = right = start
    apex_i = left_i = right_i = 0
    i = 1
    while i < len(gates):
        new_left, new_right = gates[i]
        # Tighten the right side.
        if cross(apex, right, new_right) >= 0.0:
            if apex == right or cross(apex, left, new_right) < 0.0:
                right, right_i = new_right, i
            else:  # the right crossed over the left: the left corner is on the path
                if path[-1] != left:
                    path.append(left)
                apex, apex_i = left, left_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        # Tighten the left side.
        if cross(apex, left, new_left) <= 0.0:
            if apex == left or cross(apex, right, new_left) > 0.0:
                left, left_i = new_left, i
            else:
                if path[-1] != right:
                    path.append(right)
                apex, apex_i = right, right_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    if path[-1] != goal:
        path.append(goal)
    return path


def drop_collinear(points: list[Point], eps: float = 1e-9) -> list[Point]:
    """Remove points that lie on the straight line between their neighbours (and duplicates)."""
    out: list[Point] = []
    for p in points:
        if out and math.dist(out[-1], p) < 1e-12:
            continue
        while len(out) >= 2:
            a, b = out[-2], out[-1]
            scale = max(math.dist(a, b), math.dist(b, p), 1e-12)
            if abs(cross(a, b, p)) <= eps * scale * scale and \
                    (b[0] - a[0]) * (p[0] - b[0]) + (b[1] - a[1]) * (p[1] - b[1]) >= 0:
                out.pop()
            else:
                break
        out.append(p)
    return out


CORRIDORS = ("shortest", "taut", "detour")
"""Polygon searches: ``shortest`` (Polyanya, the default), ``taut`` (A* over polygons + funnel, the
earlier default), ``detour`` (as Detour's findPath)."""
DEFAULT_CORRIDOR = "shortest"


def find_corridor_detour(level: Level, start: Location, goal: Location) -> Corridor:
    """A* over polygons as Detour's ``findPath`` runs it (see the module's docstring)."""
    return _run(_detour_steps(level, start, goal))


def _detour_steps(level: Level, start: Location, goal: Location) -> Generator[None, None, Corridor]:
    """Detour's A*, one polygon expansion per step."""
    if start.poly == goal.poly:
        return Corridor([start.poly], [])
    h_scale = 0.999
    end = (goal.point[0], goal.point[1], goal.height)
    here = (start.point[0], start.point[1], start.height)
    pos: dict[int, tuple[float, float, float]] = {start.poly: here}
    cost: dict[int, float] = {start.poly: 0.0}
    total: dict[int, float] = {start.poly: math.dist(here, end) * h_scale}
    parent: dict[int, tuple[int, Portal] | None] = {start.poly: None}
    state: dict[int, str] = {start.poly: "open"}
    heap: list[tuple[float, int, int]] = [(total[start.poly], 0, start.poly)]
    counter = 0
    reached = False
    while heap:
        t, _, u = heapq.heappop(heap)
        if state.get(u) != "open" or t != total[u]:
            continue  # a stale entry
        state[u] = "closed"
        if u == goal.poly:
            reached = True
            break
        yield
        came = parent[u]
        for portal in level.portals[u]:
            v = portal.neighbour
            if came is not None and v == came[0]:
                continue  # not back to where it came from
            if v not in pos:  # first visit: the 3D midpoint of the edge it is reached through
                hl, hr = level.height_at(u, portal.left), level.height_at(u, portal.right)
                pos[v] = ((portal.left[0] + portal.right[0]) * 0.5, (portal.left[1] + portal.right[1]) * 0.5,
                          (hl + hr) * 0.5)
            step = math.dist(pos[u], pos[v])
            if v == goal.poly:
                c = cost[u] + step + math.dist(pos[v], end)
                h = 0.0
            else:
                c = cost[u] + step
                h = math.dist(pos[v], end) * h_scale
            if v in state and c + h >= total[v]:
                continue
            cost[v], total[v], parent[v], state[v] = c, c + h, (u, portal), "open"
            counter += 1
            heapq.heappush(heap, (c + h, counter, v))
    if not reached:
        raise NavigationError("no route from the start to the goal on this level")
    return _walk_back(parent, start.poly, goal.poly)


def find_path(level: Level, start: Point, goal: Point, start_height: float | None = None,
              goal_height: float | None = None, corridor: str = DEFAULT_CORRIDOR, radius: float = 0.0,
              extents: Extents | None = None) -> RawPath:
    """Locate both ends (``locate``) and find the path (see ``CORRIDORS``): ``PathQuery`` in one piece."""
    return PathQuery(level, start, goal, start_height, goal_height, corridor=corridor, radius=radius,
                     extents=extents).result()


class PathQuery:
    """A path search that runs in slices: ``update(max_steps)`` does at most that many steps of work
    and returns True once the search has finished (found a path or failed); ``result()`` gives the
    path (finishing the search first if it has not) or raises what ``find_path`` raises.

    A step is one unit of search work: locating an end, expanding one search node, building a
    level's mesh the first time it is searched (``anyangle.prepare_mesh`` does that at load), or
    reading the path back. The result is the same however the work is sliced, and equal to
    ``find_path``'s; the shortest-path search keeps its state in arrays between calls and does the
    same expansions in one piece or in many.
    """

    def __init__(self, level: Level, start: Point, goal: Point, start_height: float | None = None,
                 goal_height: float | None = None, *, corridor: str = DEFAULT_CORRIDOR, radius: float = 0.0,
                 extents: Extents | None = None) -> None:
        if corridor not in CORRIDORS:
            raise ValueError(f"corridor must be one of {', '.join(CORRIDORS)}, not {corridor!r}")
        if not (math.isfinite(radius) and radius >= 0.0):
            raise ValueError(f"radius must be a finite number >= 0, not {radius!r}")
        self.source_level = level
        self.corridor = corridor
        self.radius = radius
        self.extents = extents
        self._steps_gen = self._search((float(start[0]), float(start[1])),
                                       (float(goal[0]), float(goal[1])), start_height, goal_height)
        self._steps = 0
        self._budget = 0
        self._done = False
        self._path: RawPath | None = None
        self._error: NavigationError | None = None

    @property
    def done(self) -> bool:
        """Whether the search has finished (with a path or with an error)."""
        return self._done

    @property
    def steps(self) -> int:
        """Steps of work done so far."""
        return self._steps

    def update(self, max_steps: int) -> bool:
        """Do at most ``max_steps`` steps; True when the search has finished."""
        if max_steps < 0:
            raise ValueError(f"max_steps must be >= 0, not {max_steps}")
        self._budget = max_steps
        while not self._done and self._budget > 0:
            used = 1
            try:
                done = next(self._steps_gen)
                used = 1 if done is None else done
            except StopIteration as stop:
                self._path = stop.value
                self._done = True
            except NavigationError as exc:
                self._error = exc
                self._done = True
            self._steps += used
            self._budget -= used
        return self._done

    def result(self) -> RawPath:
        """The path; raises ``NavigationError`` when there is none. Finishes the search if needed."""
        while not self._done:
            self.update(1 << 30)
        if self._error is not None:
            raise self._error
        assert self._path is not None
        return self._path

    def _locate(self, level: Level, point: Point, height: float | None, what: str) -> Location:
        try:
            return locate(level, point, height, what, self.extents)
        except NavigationError:
            if level is self.source_level or not self.source_level.polygons_at(point):
                raise
            raise NavigationError(f"the {what} {_fmt(self.source_level, point, height)} is closer than the "
                                  f"radius {self.radius / self.source_level.scale:g} to a wall") from None

    @property
    def level(self) -> Level:
        """The level searched: the given one, or its clearance level (``clearance_level``) when
        ``radius`` > 0; the path's corridor polygons are this level's. Building it is the first step."""
        if self.radius == 0.0:
            return self.source_level
        from .clearance import clearance_level

        return clearance_level(self.source_level, self.radius)

    def _search(self, start: Point, goal: Point, start_height: float | None,
                goal_height: float | None) -> Generator[int | None, None, RawPath]:
        level = self.level
        if self.radius > 0.0:
            yield 1
        a = self._locate(level, start, start_height, "start")
        yield 1
        b = self._locate(level, goal, goal_height, "goal")
        yield 1
        if self.corridor == "shortest":
            # The whole query in the compiled search (``anyangle.Query``: the same path as
            # ``polyanya_steps``, collinear points dropped there), one call a slice.
            built = "_mesh_arrays" in level.__dict__
            mesh = build_mesh(level)
            warm_up()
            if not built:
                yield 1
            query = Query(mesh, a.point, a.poly, b.point, b.poly)
            while True:
                before = query.steps
                ended = query.run(max(self._budget, 1))
                yield query.steps - before
                if ended:
                    break
            if not query.found:
                raise NavigationError("no route from the start to the goal on this level")
            found = Corridor(query.polys, [(p.left, p.right) for p in query.portals()])  # type: ignore[union-attr]
            points = query.points
        else:
            steps = _taut_steps(level, a, b) if self.corridor == "taut" else _detour_steps(level, a, b)
            found = yield from steps
            points = drop_collinear(string_pull(a.point, b.point, found.portals))
        path = RawPath(a, b, found, points)
        path.heights = heights_along(level, found.polys, points)
        return path


def heights_along(level: Level, polys: list[int], points: list[Point]) -> list[float]:
    """Height of each point, taken from the first corridor polygon (in order) that holds it."""
    flat = level.flat_height()
    if flat is not None:  # a flat level: the same height everywhere, whichever polygon holds a point
        return [flat] * len(points)
    heights = []
    k = 0
    for p in points:
        for j in range(k, len(polys)):
            if level.contains(polys[j], p, eps=1e-6):
                k = j
                heights.append(level.height_at(polys[j], p))
                break
        else:
            heights.append(level.height_at(polys[min(k, len(polys) - 1)], p))
    return heights
