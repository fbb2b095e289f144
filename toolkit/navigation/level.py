"""A level as convex walkable polygons, in one internal frame.

Whatever the source (a navmesh OBJ, a grid map, a polyline with a corridor), a level is a set of
convex polygons, counter-clockwise in plan, with a height at each vertex. Internally positions are
metres in plan (x, y) plus a height; ``Level.to_level`` / ``from_level`` convert to and from the
source's own coordinates (an OBJ's axes, a grid map's cell units).

Polygons that share an edge, or part of one, are neighbours; the shared part is a *portal*,
stored per polygon as it is seen when leaving it (left and right end, facing out).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

EPS = 1e-9

Point = tuple[float, float]


def cross(o: Point, a: Point, b: Point) -> float:
    """Twice the signed area of (o, a, b): > 0 when b is left of o->a."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def polygon_area(points: Sequence[Point]) -> float:
    """Signed area (> 0 for counter-clockwise)."""
    total = 0.0
    n = len(points)
    for i in range(n):
        x1, y1 = points[i]
        x2, y2 = points[(i + 1) % n]
        total += x1 * y2 - x2 * y1
    return total / 2.0


def _in_triangle(a: Sequence[float], b: Sequence[float], c: Sequence[float], p: Point) -> bool:
    det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
    if abs(det) < EPS:
        return False
    u = ((p[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (p[1] - a[1])) / det
    v = ((b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])) / det
    return u >= -1e-7 and v >= -1e-7 and u + v <= 1 + 1e-7


def is_convex(points: Sequence[Point], eps: float = 1e-9) -> bool:
    n = len(points)
    for i in range(n):
        if cross(points[i], points[(i + 1) % n], points[(i + 2) % n]) < -eps:
            return False
    return True


@dataclass(frozen=True, slots=True)
class Portal:
    """The shared part of an edge, seen from the polygon being left: left and right ends."""

    neighbour: int
    left: Point
    right: Point

    @property
    def midpoint(self) -> Point:
        return ((self.left[0] + self.right[0]) / 2.0, (self.left[1] + self.right[1]) / 2.0)

    @property
    def width(self) -> float:
        return math.dist(self.left, self.right)


@dataclass
class Level:
    """Convex walkable polygons with their portals. Build one with the loaders."""

    kind: str
    """'navmesh', 'grid' or 'polyline'."""
    verts: np.ndarray
    """(N, 3): plan x, plan y, height, in metres."""
    polys: list[tuple[int, ...]]
    """Vertex indices of each polygon, counter-clockwise in plan."""
    flags: list[frozenset[str]]
    """Per polygon: area flags (crouch, no_run, jump, ...)."""
    portals: list[list[Portal]] = field(default_factory=list)
    scale: float = 1.0
    """Metres per level unit (a grid map's cell size)."""
    up: str = "y"
    """The source's up axis (OBJ files): 'y' or 'z'."""
    source: str = ""
    warnings: list[str] = field(default_factory=list)
    grid: np.ndarray | None = None
    """Grid maps: (rows, cols) polygon id of each cell, -1 where blocked."""
    passable: np.ndarray | None = None
    """Grid maps: (rows, cols) True where the cell is passable."""
    cell_xs: np.ndarray | None = None
    """Grid levels: the plan x of each column border (cols + 1; uneven after erosion)."""
    cell_ys: np.ndarray | None = None
    """Grid levels: the plan y of each row border (rows + 1)."""
    _boxes: np.ndarray | None = field(default=None, repr=False)

    # -- coordinates ----------------------------------------------------------------------------
    def from_level(self, coords: Sequence[float]) -> tuple[Point, float | None]:
        """Level coordinates to (plan point in metres, height or None)."""
        c = [float(v) for v in coords]
        if self.kind == "navmesh":
            if len(c) == 3:
                if self.up == "y":
                    return (c[0] * self.scale, c[2] * self.scale), c[1] * self.scale
                return (c[0] * self.scale, c[1] * self.scale), c[2] * self.scale
            return (c[0] * self.scale, c[1] * self.scale), None
        height = c[2] * self.scale if len(c) == 3 else None
        return (c[0] * self.scale, c[1] * self.scale), height

    def to_level(self, point: Point, height: float | None = None) -> list[float]:
        """A plan point (and height) back to the level's own coordinates."""
        x, y = point[0] / self.scale, point[1] / self.scale
        if self.kind == "navmesh":
            h = (height if height is not None else 0.0) / self.scale
            return [x, h, y] if self.up == "y" else [x, y, h]
        return [x, y]

    # -- geometry ---------------------------------------------------------------------------------
    def _vertex_list(self) -> list[list[float]]:
        """The vertices as Python floats (cached: per-vertex numpy indexing is slow)."""
        cached = self.__dict__.get("_vl")
        if cached is None or len(cached) != len(self.verts):
            cached = self.verts.tolist()
            self.__dict__["_vl"] = cached
        return cached

    def polygon(self, i: int) -> list[Point]:
        vl = self._vertex_list()
        return [(vl[v][0], vl[v][1]) for v in self.polys[i]]

    def contains(self, i: int, p: Point, eps: float = 1e-7) -> bool:
        pts = self.polygon(i)
        n = len(pts)
        return all(cross(pts[k], pts[(k + 1) % n], p) >= -eps for k in range(n))

    def flat_height(self) -> float | None:
        """The one height of every vertex when the level is flat (grid maps, polylines), else None:
        then ``height_at`` is that height everywhere."""
        cached = self.__dict__.get("_flat")
        if cached is None or cached[0] != len(self.verts):
            h = self.verts[:, 2] if len(self.verts) else np.zeros(1)
            cached = (len(self.verts), float(h[0]) if float(h.min()) == float(h.max()) else None)
            self.__dict__["_flat"] = cached
        return cached[1]

    def height_at(self, i: int, p: Point) -> float:
        """Height of polygon ``i`` at plan point ``p`` (from the fan triangle that holds it)."""
        idx = self.polys[i]
        vl = self._vertex_list()
        a = vl[idx[0]]
        best = a[2]
        for k in range(1, len(idx) - 1):
            b, c = vl[idx[k]], vl[idx[k + 1]]
            if a[2] == b[2] == c[2]:
                if _in_triangle(a, b, c, p):
                    return a[2]
                best = a[2]
                continue
            det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            if abs(det) < EPS:
                continue
            u = ((p[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (p[1] - a[1])) / det
            v = ((b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])) / det
            h = a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2])
            if u >= -1e-7 and v >= -1e-7 and u + v <= 1 + 1e-7:
                return h
            best = h
        return best

    def boxes(self) -> np.ndarray:
        """(P, 4) plan bounding boxes: min x, min y, max x, max y."""
        if self._boxes is None:
            boxes = np.empty((len(self.polys), 4))
            for i, idx in enumerate(self.polys):
                pts = self.verts[list(idx), :2]
                boxes[i, :2] = pts.min(axis=0)
                boxes[i, 2:] = pts.max(axis=0)
            self._boxes = boxes
        return self._boxes

    def polygons_at(self, p: Point) -> list[int]:
        """Every polygon whose plan area holds ``p`` (several where floors overlap)."""
        if self.grid is not None and self.cell_xs is not None and self.cell_ys is not None:
            cached = self.__dict__.get("_grid_lists")
            if cached is None or cached[0] is not self.grid:  # (bisect on lists: numpy per point is slow)
                cached = (self.grid, self.cell_xs.tolist(), self.cell_ys.tolist(), self.grid.tolist())
                self.__dict__["_grid_lists"] = cached
            _, xs, ys, owner = cached
            rows, cols = len(owner), len(owner[0])
            tol = 1e-9 * self.scale
            # A point on a cell border belongs to the cells on both sides.
            x, y = p[0], p[1]
            c0, c1 = bisect.bisect_right(xs, x + tol) - 1, bisect.bisect_left(xs, x - tol) - 1
            r0, r1 = bisect.bisect_right(ys, y + tol) - 1, bisect.bisect_left(ys, y - tol) - 1
            if c0 == c1 and r0 == r1:  # inside one cell (the usual case)
                if 0 <= r0 < rows and 0 <= c0 < cols and owner[r0][c0] >= 0:
                    return [owner[r0][c0]]
                return []
            hits = {owner[r][c] for r in {r0, r1} for c in {c0, c1}
                    if 0 <= r < rows and 0 <= c < cols and owner[r][c] >= 0}
            return sorted(hits)
        b = self.boxes()
        candidates = np.flatnonzero((b[:, 0] <= p[0] + 1e-7) & (b[:, 2] >= p[0] - 1e-7)
                                    & (b[:, 1] <= p[1] + 1e-7) & (b[:, 3] >= p[1] - 1e-7))
        return [int(i) for i in candidates if self.contains(int(i), p)]

    def center(self, i: int) -> Point:
        pts = self.verts[list(self.polys[i]), :2]
        return (float(pts[:, 0].mean()), float(pts[:, 1].mean()))

    def plan_bounds(self) -> tuple[float, float, float, float]:
        if not len(self.verts):
            return (0.0, 0.0, 1.0, 1.0)
        return (float(self.verts[:, 0].min()), float(self.verts[:, 1].min()),
                float(self.verts[:, 0].max()), float(self.verts[:, 1].max()))
