"""Optimal any-angle paths on a polygon mesh: Polyanya (Cui, Harabor, Grastien, IJCAI 2017).

Polyanya searches over *intervals*: a node is a root point (the start or a corner of the walkable
area) and a segment of a polygon edge that is visible from the root through the polygons searched
so far. Expanding a node projects the two rays root->left and root->right through the polygon
beyond the interval: what lies between them is seen from the same root (observable successors);
what lies beside them is reached by turning at the interval's end, when that end is a corner
(non-observable successors, rooted there). The f-value is the exact length of the shortest path
through the interval to the goal ignoring obstacles, so the first node popped that enters the goal's
polygon gives the Euclidean shortest path: optimal, any-angle, and not tied to a corridor.

The search needs a *conforming* mesh: every edge shared whole by at most two polygons. A level's
partial portals (T-junctions of grid rectangles, Recast tile borders) are resolved by inserting the
neighbour's vertex into the edge, which keeps each polygon convex (the vertex is collinear).
Corners are the vertices where the walkable area turns by more than 180 degrees (an obstacle's
convex corner); only they can be turning points of a shortest path.
"""

from __future__ import annotations

import bisect
import heapq
import math
from collections.abc import Generator
from dataclasses import dataclass

from ..errors import NavigationError
from .level import Level, Point, Portal

_NO_NEIGHBOUR = -1
_FINAL = -2
"""The entering edge of a final node (the goal reached; its cost is exact)."""


class MeshPolygon:
    """One polygon of the conforming mesh: vertices, and per edge k (pts[k] -> pts[k + 1]) the
    polygon across (-1 for a wall), the edge's index in it, and the level's portal it lies in; per
    vertex whether it is a corner and its identity (plan position and height)."""

    __slots__ = ("pts", "nbs", "twins", "portals", "corner", "keys", "index", "open")

    def __init__(self, pts: list[Point], nbs: list[int], portals: list[Portal | None],
                 keys: list[tuple[float, float, float]], index: dict) -> None:
        self.pts, self.nbs, self.portals, self.keys, self.index = pts, nbs, portals, keys, index
        self.twins: list[int] = []
        self.corner: list[bool] = []
        self.open: list[int] = []
        """The edges with a polygon across, in order."""


class Mesh:
    """A level's polygons with each edge shared whole, built polygon by polygon as the search
    reaches them (grid maps), or at once where corners need every polygon (navmeshes)."""

    def __init__(self, level: Level) -> None:
        self.level = level
        lo_x, lo_y, hi_x, hi_y = level.plan_bounds()
        self.eps = eps = 1e-9 * max(hi_x - lo_x, hi_y - lo_y, 1.0)
        self.vl = level._vertex_list()
        self.grid = level.kind == "grid" and level.grid is not None and level.cell_xs is not None
        self.exact: dict[tuple[int, int], Point] = {}
        if not self.grid:
            for v in self.vl:
                p = (v[0], v[1])
                self.exact.setdefault(_snap(p, eps), p)
        self._base: list[MeshPolygon | None] = [None] * len(level.polys)
        self.dead_end = [len({p.neighbour for p in row}) <= 1 for row in level.portals] if level.portals \
            else [True] * len(level.polys)
        """Per polygon: whether it has at most one neighbour (a search entering it cannot go on)."""
        self._done: list[bool] = [False] * len(level.polys)
        self.built = 0
        """Polygons set up so far (``base``): the search counts each as a step of work."""
        if self.grid:
            assert level.cell_xs is not None and level.cell_ys is not None
            self.col_of = {x: i for i, x in enumerate(level.cell_xs.tolist())}
            self.row_of = {y: i for i, y in enumerate(level.cell_ys.tolist())}
        else:
            self._corners_by_angle()

    def key(self, p: Point) -> tuple:
        """A point's identity: exact on grids (sums of cell borders), rounded elsewhere."""
        return p if self.grid else _snap(p, self.eps)

    def poly(self, pi: int) -> MeshPolygon:
        mp = self.base(pi)
        if self._done[pi]:
            return mp
        twins = []
        for k, nb in enumerate(mp.nbs):
            twin = -1
            if nb != _NO_NEIGHBOUR:
                n = len(mp.pts)
                twin = self.base(nb).index.get((self.key(mp.pts[(k + 1) % n]), self.key(mp.pts[k])), -1)
                if twin == -1:  # the two sides disagree on the split: the edge is a wall
                    mp.nbs[k] = _NO_NEIGHBOUR
                    mp.portals[k] = None
            twins.append(twin)
        mp.twins = twins
        mp.open = [k for k, nb in enumerate(mp.nbs) if nb != _NO_NEIGHBOUR]
        if self.grid:
            mp.corner = [self._grid_corner(p) for p in mp.pts]
        self._done[pi] = True
        return mp

    def _grid_corner(self, p: Point) -> bool:
        """A grid vertex is a corner when exactly three of the four cells around it are walkable."""
        grid = self.level.grid
        assert grid is not None
        c, r = self.col_of.get(p[0]), self.row_of.get(p[1])
        if c is None or r is None:
            return False
        rows, cols = grid.shape
        free = 0
        for rr in (r - 1, r):
            for cc in (c - 1, c):
                if 0 <= rr < rows and 0 <= cc < cols and grid[rr, cc] >= 0:
                    free += 1
        return free == 3

    def _corners_by_angle(self) -> None:
        """Corners of a general mesh: boundary vertices with more than 180 degrees walkable around."""
        polys = [self.poly(pi) for pi in range(len(self.level.polys))]
        boundary: set = set()
        for mp in polys:
            n = len(mp.pts)
            for k in range(n):
                if mp.nbs[k] == _NO_NEIGHBOUR:
                    boundary.add(self.key(mp.pts[k]))
                    boundary.add(self.key(mp.pts[(k + 1) % n]))
        angle: dict = {}
        for mp in polys:
            pts = mp.pts
            n = len(pts)
            for k in range(n):
                here = pts[k]
                kh = self.key(here)
                if kh not in boundary:
                    continue
                prev, nxt = pts[k - 1], pts[(k + 1) % n]
                a1 = math.atan2(prev[1] - here[1], prev[0] - here[0])
                a2 = math.atan2(nxt[1] - here[1], nxt[0] - here[0])
                angle[kh] = angle.get(kh, 0.0) + (a1 - a2) % (2 * math.pi)  # ccw: from next round to prev
        for mp in polys:
            mp.corner = [angle.get(self.key(p), 0.0) > math.pi + 1e-7 for p in mp.pts]

    def base(self, pi: int) -> MeshPolygon:
        """Polygon ``pi`` with its neighbours' vertices inserted into its edges."""
        mp = self._base[pi]
        if mp is not None:
            return mp
        level, vl, eps, exact = self.level, self.vl, self.eps, self.exact
        idx = level.polys[pi]
        pts = [(vl[v][0], vl[v][1]) for v in idx]
        hs = [vl[v][2] for v in idx]
        n = len(pts)
        out_pts: list[Point] = []
        out_nb: list[int] = []
        out_portal: list[Portal | None] = []
        out_keys: list[tuple[float, float, float]] = []
        # Each portal lies on one edge: both its ends on the edge's line.
        on_edge: list[list[tuple[float, float, Point, Point, Portal]]] = [[] for _ in range(n)]
        for portal in level.portals[pi] if level.portals else []:
            r, left = portal.right, portal.left
            for k in range(n):
                a, b = pts[k], pts[(k + 1) % n]
                dx, dy = b[0] - a[0], b[1] - a[1]
                tol = 1e3 * eps * max(abs(dx) + abs(dy), 1.0)
                if abs(dx * (r[1] - a[1]) - dy * (r[0] - a[0])) > tol or \
                        abs(dx * (left[1] - a[1]) - dy * (left[0] - a[0])) > tol:
                    continue
                length2 = dx * dx + dy * dy
                # Leaving through a -> b, a portal's right end is on a's side, its left on b's.
                t0 = ((r[0] - a[0]) * dx + (r[1] - a[1]) * dy) / length2
                t1 = ((left[0] - a[0]) * dx + (left[1] - a[1]) * dy) / length2
                if t0 >= -1e-9 and t1 <= 1 + 1e-9 and t1 - t0 > 1e-12:
                    on_edge[k].append((t0, t1, r, left, portal))
                    break
        for k in range(n):
            ha, hb = hs[k], hs[(k + 1) % n]
            spans = sorted(on_edge[k], key=lambda sp: sp[0])
            cuts: list[tuple[float, Point]] = [(0.0, pts[k])]
            for t0, t1, r, left, _ in spans:
                for t, p in ((t0, r), (t1, left)):
                    if 1e-9 < t < 1 - 1e-9 and all(abs(t - c[0]) > 1e-9 for c in cuts[-2:]):
                        cuts.append((t, exact.get(_snap(p, eps), p) if exact else p))
            cuts.sort(key=lambda c: c[0])
            for j, (t, point) in enumerate(cuts):
                t_next = cuts[j + 1][0] if j + 1 < len(cuts) else 1.0
                mid = (t + t_next) / 2.0
                owner = None
                for sp in spans:
                    if sp[0] - 1e-9 <= mid <= sp[1] + 1e-9:
                        owner = sp[4]
                        break
                out_pts.append(point)
                out_keys.append((point[0], point[1], ha + (hb - ha) * t))
                out_nb.append(owner.neighbour if owner else _NO_NEIGHBOUR)
                out_portal.append(owner)
        m = len(out_pts)
        index = {(self.key(out_pts[k]), self.key(out_pts[(k + 1) % m])): k for k in range(m)}
        mp = MeshPolygon(out_pts, out_nb, out_portal, out_keys, index)
        self._base[pi] = mp
        self.built += 1
        return mp


def build_mesh(level: Level) -> Mesh:
    """The conforming mesh of a level (cached on the level)."""
    cached = level.__dict__.get("_mesh")
    if cached is None:
        cached = Mesh(level)
        level.__dict__["_mesh"] = cached
    return cached


def prepare_mesh(level: Level) -> Mesh:
    """The conforming mesh of a level with every polygon set up: what a runtime does once at load
    (like baking a navmesh), so that no search slice pays for a polygon's first visit."""
    mesh = build_mesh(level)
    for pi in range(len(level.polys)):
        mesh.poly(pi)
    return mesh


def _snap(p: Point, eps: float) -> tuple[int, int]:
    """A point's identity up to rounding (16 eps)."""
    q = eps * 16
    return (round(p[0] / q), round(p[1] / q))


def _off_line(a: Point, b: Point, p: Point, eps: float) -> bool:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy)
    return abs(dx * (p[1] - a[1]) - dy * (p[0] - a[0])) > 1e3 * eps * max(length, 1.0)


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _h(root: Point, left: Point, right: Point, goal: Point) -> float:
    """Length of the shortest path from root through the interval [left, right] to goal, ignoring
    obstacles (the goal reflected across the interval's line when it is on the root's side)."""
    x0, y0 = root
    lx, ly = left
    rx, ry = right
    gx, gy = goal
    dx, dy = rx - lx, ry - ly
    side_root = dx * (y0 - ly) - dy * (x0 - lx)
    side_goal = dx * (gy - ly) - dy * (gx - lx)
    if side_root == 0.0:  # on the interval's line: straight if inside it, else via the nearer end
        t = ((x0 - lx) * dx + (y0 - ly) * dy) / max(dx * dx + dy * dy, 1e-300)
        if 0.0 <= t <= 1.0:
            return _hypot(gx - x0, gy - y0)
        if _hypot(lx - x0, ly - y0) <= _hypot(rx - x0, ry - y0):
            return _hypot(lx - x0, ly - y0) + _hypot(gx - lx, gy - ly)
        return _hypot(rx - x0, ry - y0) + _hypot(gx - rx, gy - ry)
    if side_goal != 0.0 and (side_root > 0) == (side_goal > 0):
        length2 = dx * dx + dy * dy
        if length2 > 0.0:
            t = ((gx - lx) * dx + (gy - ly) * dy) / length2
            gx, gy = 2 * (lx + dx * t) - gx, 2 * (ly + dy * t) - gy
    if (rx - x0) * (gy - y0) - (ry - y0) * (gx - x0) < 0.0:
        return _hypot(rx - x0, ry - y0) + _hypot(gx - rx, gy - ry)
    if (lx - x0) * (gy - y0) - (ly - y0) * (gx - x0) > 0.0:
        return _hypot(lx - x0, ly - y0) + _hypot(gx - lx, gy - ly)
    return _hypot(gx - x0, gy - y0)


_hypot = math.hypot


@dataclass
class AnyAnglePath:
    points: list[Point]
    polys: list[int]
    """The polygons the search went through, start to goal (consecutive ones share an edge)."""
    portals: list[Portal]


def straight_polys(level: Level, p: Point, p_poly: int, q: Point, q_poly: int) -> list[int] | None:
    """The polygons the straight segment p -> q runs through, or None when it leaves the walkable
    area: the shortest path, searched only as far as paths of the segment's own length."""
    steps = polyanya_steps(level, p, p_poly, q, q_poly, max_length=math.dist(p, q) * (1 + 1e-9) + 1e-9)
    try:
        while True:
            next(steps)
    except StopIteration as stop:
        path: AnyAnglePath = stop.value
        return path.polys if len(path.points) <= 2 else None
    except NavigationError:
        return None


def polyanya_steps(level: Level, start: Point, start_poly: int, goal: Point, goal_poly: int,
                   max_length: float = math.inf) -> Generator[None, None, AnyAnglePath]:
    """Polyanya from ``start`` (in ``start_poly``) to ``goal`` (in ``goal_poly``); one node
    expansion per step. Returns the shortest path, or raises ``NavigationError`` (also when it is
    longer than ``max_length``)."""
    mesh = build_mesh(level)
    eps = mesh.eps
    built_before = mesh.built
    starts = _fan(level, mesh, start_poly, start)
    goals = _fan(level, mesh, goal_poly, goal)
    common = [p for p in starts if p in goals]
    if common:
        return AnyAnglePath([start, goal] if start != goal else [start], [common[0]], [])
    # A node: (f, -g, counter, root, root key, left, right, poly, entering edge, record); ``record``
    # indexes ``records``: (root, parent record, polygon, the edge it was entered by or -1).
    records: list[tuple[Point, int, int, int]] = []
    heap: list[tuple] = []
    best_g: dict[tuple[float, float, float], float] = {}
    counter = 0
    for sp in starts:
        records.append((start, -1, sp, -1))
        rec = len(records) - 1
        msp = mesh.poly(sp)
        pts, nbs = msp.pts, msp.nbs
        n = len(pts)
        for k in range(n):
            nb = nbs[k]
            a, b = pts[k], pts[(k + 1) % n]
            if nb == _NO_NEIGHBOUR or nb in starts:
                continue
            counter += 1
            heapq.heappush(heap, (_h(start, b, a, goal), -0.0, counter, start, None, b, a, nb, msp.twins[k], rec))
    for _ in range(mesh.built - built_before):  # the polygons set up around the ends: a step each
        yield
    dist = math.dist
    dead_end = mesh.dead_end
    ready = mesh._done
    done_polys = mesh._base
    heappop, heappush = heapq.heappop, heapq.heappush
    h = _h
    inf = math.inf
    while heap:
        f, g, _, root, root_key, left, right, poly, edge, rec = heappop(heap)
        g = -g  # stored negated: among equal f, the node further along first
        if f > max_length:
            break
        yield
        if edge == _FINAL:
            return (yield from _finish(mesh, records, rec, left, goal))
        if root_key is not None and best_g[root_key] + 1e-9 * max(1.0, g) < g:
            continue  # the root has been reached more cheaply since
        if ready[poly]:
            mp = done_polys[poly]  # type: ignore[assignment]
        else:  # setting a polygon up (and its neighbours' edges) is work of its own: one step each
            built = mesh.built
            mp = mesh.poly(poly)
            for _ in range(mesh.built - built):
                yield
        records.append((root, rec, poly, edge))  # the portal crossed is found when the path is read back
        here = len(records) - 1
        if poly in goals:
            # The goal is in this convex polygon: straight from the root, or turning at an end of the
            # interval. The exact cost goes back on the heap: the first final node popped is optimal.
            bend = _bend(root, left, right, goal, eps)
            cost = g + (dist(root, goal) if bend is None else dist(root, bend) + dist(bend, goal))
            counter += 1
            heappush(heap, (cost, -cost, counter, root, root_key, bend, None, poly, _FINAL, here))
            continue
        pts, nbs, twins, corner = mp.pts, mp.nbs, mp.twins, mp.corner
        n = len(pts)
        v_left, v_right = pts[edge], pts[(edge + 1) % n]
        if left is not v_left and dist(left, v_left) <= eps:
            left = v_left
        if right is not v_right and dist(right, v_right) <= eps:
            right = v_right
        x0, y0 = root
        lx, ly = left[0] - x0, left[1] - y0
        rx, ry = right[0] - x0, right[1] - y0
        if abs(lx * ry - ly * rx) <= 10 * eps * dist(left, right):
            # The root is on the entering edge's line. Inside the interval it is a vertex of the
            # polygon and sees all of it. Outside, the path runs along the line to the nearer end and
            # can only go on by turning there, when that end is a corner of the polygon.
            if not _on_segment(root, left, right, eps * 10):
                near_left = dist(root, left) <= dist(root, right)
                k_near = edge if near_left else (edge + 1) % n
                near = left if near_left else right
                if near is not pts[k_near] or not corner[k_near]:
                    continue
                g = g + dist(root, near)
                root, root_key = near, mp.keys[k_near]
                if best_g.get(root_key, math.inf) + 1e-9 * max(1.0, g) < g:
                    continue
                best_g[root_key] = min(best_g.get(root_key, math.inf), g)
                records.append((root, here, poly, -1))
                here = len(records) - 1
            for k in range(n):
                nb = nbs[k]
                if k == edge or nb == _NO_NEIGHBOUR:
                    continue
                a, b = pts[k], pts[(k + 1) % n]
                counter += 1
                heappush(heap, (g + h(root, b, a, goal), -g, counter, root, root_key, b, a, nb, twins[k], here))
            continue
        left_corner = left is v_left and corner[edge]
        right_corner = right is v_right and corner[(edge + 1) % n]
        g_left = g + dist(root, left) if left_corner else 0.0
        g_right = g + dist(root, right) if right_corner else 0.0
        key_left = mp.keys[edge]
        key_right = mp.keys[(edge + 1) % n]
        if left_corner:
            known = best_g.get(key_left, inf)
            if known + 1e-9 * max(1.0, g_left) < g_left:
                left_corner = False
            elif g_left < known:
                best_g[key_left] = g_left
        if right_corner:
            known = best_g.get(key_right, inf)
            if known + 1e-9 * max(1.0, g_right) < g_right:
                right_corner = False
            elif g_right < known:
                best_g[key_right] = g_right
        # Each vertex's side of the two rays, once: > 0 left of root->right (inside), < 0 right of it;
        # < 0 right of root->left (inside), > 0 left of it.
        # Only the polygon's open edges (``MeshPolygon.open``), counter-clockwise from the entering one.
        opened = mp.open
        at = bisect.bisect_right(opened, edge)
        for k in opened[at:] + opened[:at]:
            nb = nbs[k]
            if k == edge or (dead_end[nb] and nb not in goals):
                continue  # the way in, or a polygon the search could only leave the way it came
            k1 = k + 1 if k + 1 < n else 0
            pa, pb = pts[k], pts[k1]
            ra = rx * (pa[1] - y0) - ry * (pa[0] - x0)
            rb = rx * (pb[1] - y0) - ry * (pb[0] - x0)
            la = lx * (pa[1] - y0) - ly * (pa[0] - x0)
            lb = lx * (pb[1] - y0) - ly * (pb[0] - x0)
            if ra >= 0.0 and rb >= 0.0 and la <= 0.0 and lb <= 0.0:  # all of the edge is seen
                counter += 1
                heappush(heap, (g + h(root, pb, pa, goal), -g, counter, root, root_key, pb, pa, nb, twins[k], here))
                continue
            if (not right_corner and ra <= 0.0 and rb <= 0.0 and (ra < 0.0 or rb < 0.0)) or \
                    (not left_corner and la >= 0.0 and lb >= 0.0 and (la > 0.0 or lb > 0.0)):
                continue  # beside the cone, with no corner to turn at
            a, b = pa, pb
            cuts = [0.0, 1.0]
            if (ra < 0.0 < rb) or (rb < 0.0 < ra):
                cuts.append(ra / (ra - rb))
            if (la < 0.0 < lb) or (lb < 0.0 < la):
                cuts.append(la / (la - lb))
            cuts.sort()
            for j in range(len(cuts) - 1):
                t0, t1 = cuts[j], cuts[j + 1]
                if t1 - t0 <= 1e-12:
                    continue
                p0 = a if t0 == 0.0 else (a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0)
                p1 = b if t1 == 1.0 else (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1)
                if dist(p0, p1) <= eps:
                    continue
                tm = (t0 + t1) / 2.0
                rm = ra + (rb - ra) * tm
                lm = la + (lb - la) * tm
                # Seen from the root, a successor's left end is toward b, its right toward a.
                if rm < 0.0:
                    if right_corner:
                        counter += 1
                        heappush(heap, (g_right + h(right, p1, p0, goal), -g_right, counter, right, key_right,
                                        p1, p0, nb, twins[k], here))
                elif lm > 0.0:
                    if left_corner:
                        counter += 1
                        heappush(heap, (g_left + h(left, p1, p0, goal), -g_left, counter, left, key_left,
                                        p1, p0, nb, twins[k], here))
                else:
                    counter += 1
                    heappush(heap, (g + h(root, p1, p0, goal), -g, counter, root, root_key, p1, p0, nb,
                                    twins[k], here))
    raise NavigationError("no route from the start to the goal on this level")


def _on_segment(p: Point, a: Point, b: Point, eps: float) -> bool:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    if length2 <= 0.0:
        return math.dist(p, a) <= eps
    t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    return -eps <= t * math.sqrt(length2) <= math.sqrt(length2) + eps


def _fan(level: Level, mesh: Mesh, poly: int, p: Point) -> list[int]:
    """``poly`` and the polygons around it that also hold ``p`` (on a shared edge or vertex)."""
    out = [poly]
    todo = [poly]
    while todo:
        u = todo.pop()
        mu = mesh.poly(u)
        pts, nbs = mu.pts, mu.nbs
        n = len(pts)
        for k in range(n):
            v = nbs[k]
            a, b = pts[k], pts[(k + 1) % n]
            if v != _NO_NEIGHBOUR and v not in out and _on_segment(p, a, b, mesh.eps * 10) \
                    and abs(_cross(a, b, p)) <= mesh.eps * 10 * max(1.0, math.dist(a, b)):
                out.append(v)
                todo.append(v)
    return out


def _bend(root: Point, left: Point, right: Point, goal: Point, eps: float) -> Point | None:
    """Where a path from ``root`` through [left, right] to ``goal`` just beyond it turns (or None)."""
    if abs(_cross(left, right, root)) <= 10 * eps * math.dist(left, right):
        if _on_segment(root, left, right, eps * 10):
            return None
        return left if math.dist(root, left) <= math.dist(root, right) else right
    if _cross(root, right, goal) < 0.0:
        return right
    if _cross(root, left, goal) > 0.0:
        return left
    return None


FINISH_STEP = 64
"""Records read back per step of ``_finish`` (a long path's reading is sliced too)."""


def _finish(mesh: Mesh, records: list[tuple[Point, int, int, int]], last: int, bend: Point | None,
            goal: Point) -> Generator[None, None, AnyAnglePath]:
    """Walk the records back: the turning points, the polygons passed and the portals crossed (one
    step per ``FINISH_STEP`` records)."""
    points = [goal]
    if bend is not None:
        points.append(bend)
    polys: list[int] = []
    portals: list[Portal] = []
    rec = last
    read = 0
    while rec >= 0:
        read += 1
        if read % FINISH_STEP == 0:
            yield
        point, parent, poly, edge = records[rec]
        if points[-1] != point:
            points.append(point)
        if not polys or polys[-1] != poly:
            polys.append(poly)
        if edge >= 0:  # entered ``poly`` through its edge ``edge`` from the parent's polygon
            mp = mesh.poly(poly)
            portal = mesh.poly(mp.nbs[edge]).portals[mp.twins[edge]]
            assert portal is not None
            portals.append(portal)
        rec = parent
    points.reverse()
    polys.reverse()
    portals.reverse()
    return AnyAnglePath(points, polys, portals)
