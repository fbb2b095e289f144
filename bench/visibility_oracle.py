"""An independent oracle for Euclidean shortest paths on grid maps: a visibility graph.

It shares no code with ``toolkit.navigation``: it works on the grid itself (no polygons, no
portals). The walkable area is the union of the passable cells, two cells joined where they share an
edge; a segment is free when every piece of it between grid lines lies in a passable cell (running
along a wall is fine) and it does not squeeze through a *pinch* (a grid point where only two
diagonally opposite cells are passable). A shortest path bends only at convex obstacle corners (grid
points with exactly one blocked cell around them, the outside of the map counting as blocked), so
Dijkstra over the corners, the start and the goal, joined where the segment between them is free,
gives the exact length.

Building the graph tests every pair of corners: fine for the Moving AI maps of tests/data (a few
hundred corners), not meant for large maps.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

Point = tuple[float, float]


class VisibilityOracle:
    def __init__(self, passable: np.ndarray) -> None:
        self.passable = passable
        self.rows, self.cols = passable.shape
        self.corners = self._corners()
        n = len(self.corners)
        self.edges: list[list[tuple[int, float]]] = [[] for _ in range(n)]
        for i in range(n):
            for j in range(i + 1, n):
                a, b = self.corners[i], self.corners[j]
                if self.free(a, b):
                    d = math.dist(a, b)
                    self.edges[i].append((j, d))
                    self.edges[j].append((i, d))

    def cell(self, r: int, c: int) -> bool:
        return 0 <= r < self.rows and 0 <= c < self.cols and bool(self.passable[r, c])

    def _corners(self) -> list[Point]:
        out = []
        for y in range(self.rows + 1):
            for x in range(self.cols + 1):
                around = [self.cell(y - 1, x - 1), self.cell(y - 1, x), self.cell(y, x - 1), self.cell(y, x)]
                if sum(around) == 3:
                    out.append((float(x), float(y)))
        return out

    def _in_free_cell(self, x: float, y: float) -> bool:
        """Whether (x, y) lies in a closed passable cell."""
        cols = {math.floor(x), math.ceil(x) - 1}
        rows = {math.floor(y), math.ceil(y) - 1}
        return any(self.cell(r, c) for r in rows for c in cols)

    def _pinch(self, x: int, y: int) -> bool:
        a, b, c, d = self.cell(y - 1, x - 1), self.cell(y - 1, x), self.cell(y, x - 1), self.cell(y, x)
        return (a and d and not b and not c) or (b and c and not a and not d)

    def free(self, a: Point, b: Point) -> bool:
        ts = {0.0, 1.0}
        vertex_ts: list[float] = []
        for axis in (0, 1):
            lo, hi = sorted((a[axis], b[axis]))
            if b[axis] != a[axis]:
                for k in range(math.ceil(lo), math.floor(hi) + 1):
                    ts.add((k - a[axis]) / (b[axis] - a[axis]))
        ordered = sorted(t for t in ts if 0.0 <= t <= 1.0)
        for t0, t1 in zip(ordered, ordered[1:], strict=False):
            if t1 - t0 < 1e-12:
                continue
            t = (t0 + t1) / 2
            if not self._in_free_cell(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t):
                return False
        for t in ordered:
            if 1e-12 < t < 1 - 1e-12:
                x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
                rx, ry = round(x), round(y)
                if abs(x - rx) < 1e-9 and abs(y - ry) < 1e-9:
                    vertex_ts.append(t)
                    if self._pinch(rx, ry):
                        return False
        return True

    def shortest(self, start: Point, goal: Point) -> float:
        """The Euclidean shortest path length from start to goal (math.inf when there is none)."""
        if self.free(start, goal):
            return math.dist(start, goal)
        n = len(self.corners)
        goal_edges = {i: math.dist(c, goal) for i, c in enumerate(self.corners) if self.free(c, goal)}
        if not goal_edges:
            return math.inf
        dist = [math.inf] * n
        heap = []
        for i, c in enumerate(self.corners):
            if self.free(start, c):
                dist[i] = math.dist(start, c)
                heapq.heappush(heap, (dist[i] + math.dist(c, goal), dist[i], i))
        best = math.inf
        while heap:
            f, d, i = heapq.heappop(heap)
            if f >= best:
                break
            if d > dist[i]:
                continue
            if i in goal_edges:
                best = min(best, d + goal_edges[i])
            for j, w in self.edges[i]:
                nd = d + w
                if nd < dist[j]:
                    dist[j] = nd
                    heapq.heappush(heap, (nd + math.dist(self.corners[j], goal), nd, j))
        return best


def crosses_blocked(passable: np.ndarray, a, b) -> bool:
    """Whether segment a-b passes through the inside of a blocked cell (touching borders is fine)."""
    ts = {0.0, 1.0}
    for axis in (0, 1):
        lo, hi = sorted((a[axis], b[axis]))
        if b[axis] != a[axis]:
            for k in range(math.ceil(lo), math.floor(hi) + 1):
                ts.add((k - a[axis]) / (b[axis] - a[axis]))
    ordered = sorted(t for t in ts if 0 <= t <= 1)
    rows, cols = passable.shape
    for t0, t1 in zip(ordered, ordered[1:], strict=False):
        if t1 - t0 < 1e-12:
            continue
        t = (t0 + t1) / 2
        x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
        cells = {(cy, cx) for cx in {math.floor(x), math.ceil(x) - 1} for cy in {math.floor(y), math.ceil(y) - 1}}
        if not any(0 <= r < rows and 0 <= c < cols and passable[r, c] for r, c in cells):
            return True
    return False


def segment_box_distance(a, b, box) -> float:
    """Euclidean distance between segment a-b and an axis-aligned box (x0, y0, x1, y1); 0 when they meet."""
    x0, y0, x1, y1 = box
    # Liang-Barsky: does the segment enter the box?
    t0, t1 = 0.0, 1.0
    dx, dy = b[0] - a[0], b[1] - a[1]
    inside = True
    for p, q in ((-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])):
        if p == 0:
            if q < 0:
                inside = False
                break
        else:
            t = q / p
            if p < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    if inside and t0 <= t1:
        return 0.0

    def point_box(px, py):
        return math.hypot(max(x0 - px, 0.0, px - x1), max(y0 - py, 0.0, py - y1))

    def point_segment(px, py):
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else min(1.0, max(0.0, ((px - a[0]) * dx + (py - a[1]) * dy) / length2))
        return math.hypot(a[0] + dx * t - px, a[1] + dy * t - py)

    return min(point_box(*a), point_box(*b), *(point_segment(x, y) for x in (x0, x1) for y in (y0, y1)))


def clearance(passable: np.ndarray, points) -> float:
    """Least Euclidean distance from the path to a blocked cell or the map's outside (exact)."""
    rows, cols = passable.shape
    walls = [(c, r, c + 1, r + 1) for r, c in np.argwhere(~passable)]
    walls += [(-1, -1, cols + 1, 0), (-1, rows, cols + 1, rows + 1), (-1, 0, 0, rows), (cols, 0, cols + 1, rows)]
    boxes = np.array(walls, dtype=float)
    best = math.inf
    for a, b in zip(points, points[1:], strict=False):
        near = boxes[(boxes[:, 0] - 1 <= max(a[0], b[0])) & (boxes[:, 2] + 1 >= min(a[0], b[0]))
                     & (boxes[:, 1] - 1 <= max(a[1], b[1])) & (boxes[:, 3] + 1 >= min(a[1], b[1]))]
        best = min([best, *(segment_box_distance(a, b, tuple(w)) for w in near.tolist())])
    return best
