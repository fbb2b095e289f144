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

import importlib.util
import math
import os
import warnings
from collections.abc import Callable, Generator
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from ..errors import NavigationError
from . import _polyanya as _kernel
from .level import Level, Point, Portal

_NO_NEIGHBOUR = -1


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


def _snap(p: Point, eps: float) -> tuple[int, int]:
    """A point's identity up to rounding (16 eps)."""
    q = eps * 16
    return (round(p[0] / q), round(p[1] / q))


class MeshArrays:
    """The conforming mesh flattened for the compiled search (see ``_polyanya``): per edge slot the
    vertex (``px``, ``py``, identity ``vid``, ``corner``), the polygon across (``nb``) and the edge's
    index there (``twin``); per polygon its first slot (``off``) and whether it is a dead end."""

    def __init__(self, mesh: Mesh) -> None:
        level = mesh.level
        polys = [mesh.poly(pi) for pi in range(len(level.polys))]
        sizes = np.array([len(mp.pts) for mp in polys], dtype=np.int64)
        self.off = np.zeros(len(polys) + 1, dtype=np.int64)
        np.cumsum(sizes, out=self.off[1:])
        self.max_n = int(sizes.max()) if len(sizes) else 0
        pts = [p for mp in polys for p in mp.pts]
        self.px = np.array([p[0] for p in pts], dtype=np.float64)
        self.py = np.array([p[1] for p in pts], dtype=np.float64)
        ids: dict[tuple[float, float, float], int] = {}
        self.vid = np.array([ids.setdefault(key, len(ids)) for mp in polys for key in mp.keys], dtype=np.int64)
        self.vertices = len(ids)
        self.corner = np.array([c for mp in polys for c in mp.corner], dtype=np.bool_)
        self.nb = np.array([v for mp in polys for v in mp.nbs], dtype=np.int64)
        self.twin = np.array([t for mp in polys for t in mp.twins], dtype=np.int64)
        self.dead = np.array(mesh.dead_end, dtype=np.bool_)
        self.land = np.empty((self.vertices, 0))
        """Per vertex id, its shortest distance from each landmark (``add_landmarks``; no columns: the
        search's bound is the straight way alone)."""
        self.slot_land = np.empty((len(self.vid), 0))
        """Per edge slot, the same by paths whose last leg is in the slot's polygon."""
        self.landmarks = np.empty(0, dtype=np.int64)
        """The landmarks' vertex ids (each a column of ``land``)."""
        self.cover = np.empty((0, 7))
        """The nodes of each landmark's search, by polygon entered (g, root x, y, left x, y, right x, y):
        exact landmark distances to a query's goal (``_polyanya._goal_distance``); rows
        ``cover_off[p * k + j] .. cover_off[p * k + j + 1] - 1`` for polygon p and landmark j."""
        self.cover_off = np.zeros(1, dtype=np.int64)
        self.eps = mesh.eps
        self.walk_buffer = np.empty(len(polys) + 2, dtype=np.int64)
        """Where ``ray_walk`` writes the polygons it passes (read at once)."""
        self.pool: list[tuple[np.ndarray, ...]] = []
        """Arrays of ended searches, for the next ones."""
        self.query_pool: list[QueryArrays] = []
        """The same for whole queries (``Query``)."""
        self.on_grid = level.grid is not None and level.cell_xs is not None and level.cell_ys is not None
        """Whether points are located by the grid's cell borders (``_polyanya.grid_at``), as
        ``Level.polygons_at`` locates them there."""
        if self.on_grid:
            assert level.grid is not None and level.cell_xs is not None and level.cell_ys is not None
            self.xs = np.ascontiguousarray(level.cell_xs, dtype=np.float64)
            self.ys = np.ascontiguousarray(level.cell_ys, dtype=np.float64)
            self.owner = np.ascontiguousarray(level.grid, dtype=np.int64)
        else:
            self.xs = self.ys = np.empty(0)
            self.owner = np.empty((0, 0), dtype=np.int64)
        self.tol = 1e-9 * level.scale
        self.flat = level.flat_height()
        self.at = np.empty(max(8, len(polys) + 2), dtype=np.int64)
        """Scratch for the polygons holding a point (read at once)."""
        self.corridor_buffer = np.empty(4 * len(polys) + 16, dtype=np.int64)
        """Where ``corridor_polys`` writes (read at once)."""
        self.portals: list[Portal | None] = [None] * len(pts)
        """Per slot: the level's portal crossed when entering the polygon through that edge."""
        for pi, mp in enumerate(polys):
            for k, v in enumerate(mp.nbs):
                if v != _NO_NEIGHBOUR:
                    self.portals[int(self.off[pi]) + k] = polys[v].portals[mp.twins[k]]


def landmark_state(mesh: MeshArrays) -> np.ndarray:
    """A query's landmark bounds (``_polyanya.end_bounds``): 3 per landmark and 1 per vertex."""
    return np.empty(3 * mesh.land.shape[1] + mesh.vertices)


def landmark_distances(mesh: MeshArrays, source: Point, poly: int, kernel: ModuleType | None = None,
                       max_steps: int = 1 << 62) -> tuple[np.ndarray, int, np.ndarray, np.ndarray] | None:
    """The shortest distance from ``source`` (in polygon ``poly``) to every mesh vertex, per edge slot:
    by paths whose last leg is in the slot's polygon (inf where none reaches; the least over a
    vertex's slots is its distance). One Polyanya with no goal run until nothing is left to expand
    (``_polyanya.node_distances``; dead ends are entered too, their vertices are needed), and the
    expansions it took; None when that is more than ``max_steps``. Also the search's nodes into each
    polygon (rows g, root x, y, left x, y, right x, y, and their polygons), with a row of g 0 and an
    interval of the source alone for each polygon holding the source: what
    ``_polyanya._goal_distance`` takes the least way through to a point of the polygon."""
    kernel = kernel if kernel is not None else _active
    nf, ni, heap, rf, ri, best, goal_mask = search_arrays(mesh, 4096)
    starts = np.empty(64, dtype=np.int64)
    x, y = float(source[0]), float(source[1])
    n_starts = kernel.fan(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.eps, int(poly), x, y, starts)
    si = np.zeros(5, dtype=np.int64)
    sf = np.array([x, y, x, y, math.inf, 0.0])  # (the goal only orders the expansions: near the source first)
    none, gb, open_ends = np.empty((mesh.vertices, 0)), np.empty(0), np.zeros(len(mesh.dead), dtype=np.bool_)
    kernel.start(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.twin, starts, n_starts, nf, ni, heap, rf, ri, si, sf)
    steps = 0
    while True:
        out = kernel.search(mesh.off, mesh.px, mesh.py, mesh.vid, mesh.corner, mesh.nb, mesh.twin, open_ends, mesh.eps,
                            mesh.max_n, none, gb, goal_mask, nf, ni, heap, rf, ri, best, si, sf, max_steps - steps)
        steps += out // 4
        if out % 4 == kernel.RUNNING:
            return None
        if out % 4 != kernel.NEED_SPACE:
            break
        nf, ni, heap, rf, ri = grown_arrays(nf, ni, heap, rf, ri)
    distances = np.full(len(mesh.vid), math.inf)
    kernel.node_distances(mesh.off, mesh.px, mesh.py, nf, ni, si, sf, starts, n_starts, distances)
    n = int(si[kernel.N_NODES])
    made = ni[:n, 2] != kernel.FINAL
    rows = np.concatenate([np.tile([0.0, x, y, x, y, x, y], (n_starts, 1)), nf[:n][made, 1:8]])
    polys = np.concatenate([starts[:n_starts], ni[:n, 1][made]])
    return distances, int(steps), rows, polys

def split_vertices(mesh: MeshArrays) -> np.ndarray:
    """Per vertex id: whether the polygons around it fall apart into parts that meet only there
    (regions touching at a point; the search does not pass through such a point)."""
    poly_of_slot = np.searchsorted(mesh.off, np.arange(len(mesh.vid)), side="right") - 1
    around: dict[int, set[int]] = {}
    joined: dict[int, list[tuple[int, int]]] = {}
    for e in range(len(mesh.vid)):
        v, p = int(mesh.vid[e]), int(poly_of_slot[e])
        around.setdefault(v, set()).add(p)
        q = int(mesh.nb[e])  # (the edge from this vertex on: the polygon across holds it too)
        if q >= 0:
            joined.setdefault(v, []).append((p, q))
        n0, n1 = int(mesh.off[p]), int(mesh.off[p + 1])
        before = n0 + (e - n0 - 1) % (n1 - n0)  # (the edge into this vertex)
        q = int(mesh.nb[before])
        if q >= 0:
            joined.setdefault(v, []).append((p, q))
    split = np.zeros(mesh.vertices, dtype=np.bool_)
    for v, polys in around.items():
        if len(polys) < 2:
            continue
        part = {p: p for p in polys}  # (each polygon's part, merged along the edges at the vertex)
        for p, q in joined.get(v, []):
            if q in part and part[p] != part[q]:
                old, new = part[q], part[p]
                part = {r: new if s == old else s for r, s in part.items()}
        split[v] = len(set(part.values())) > 1
    return split


LANDMARK_STEPS = 1 << 19
"""The most expansions a level's landmarks may take to set up, all of them: their searches are
exhaustive, cheap on grid levels with rooms and corridors (3-10 expansions a polygon: the 247 x 167
rooms level's 16 in 26 ms) but not on an open field of small polygons (~130 a polygon: one of
100,000 hexagons took 35 s), where the straight-line bound is good anyway. Each landmark's search
may also take at most ``LANDMARK_STEPS_PER_POLYGON`` a polygon; one that does not end within what
it may take is not used, nor any after it."""
LANDMARK_STEPS_PER_POLYGON = 16
LANDMARK_BYTES = 32 << 20
"""The most memory a level's landmark distances may take (8 bytes a vertex and an edge slot each), and
with them their searches' nodes (``MeshArrays.cover``, 56 bytes a node: left out when they do not fit)."""


def add_landmarks(mesh: MeshArrays, count: int, kernel: ModuleType | None = None,
                  max_steps: int = LANDMARK_STEPS) -> None:
    """Give the mesh up to ``count`` landmarks (at vertices, each the farthest by path from those
    chosen before: a corner of the map first, then one in each part the others do not reach) and
    their exact distances (``slot_land`` per edge slot, ``land`` per vertex: NaN at a split vertex),
    so that the search's bound of what is left is also |d(L, goal) - d(L, root)| (ALT); a level's
    one-off cost, like building the mesh, within ``max_steps`` expansions and ``LANDMARK_BYTES``.
    Their searches' nodes are kept by polygon too (``cover``), for exact distances to a goal."""
    mesh.pool.clear()  # (their landmark state has the old size)
    mesh.query_pool.clear()
    mesh.land = np.empty((mesh.vertices, 0))
    mesh.slot_land = np.empty((len(mesh.vid), 0))
    mesh.landmarks = np.empty(0, dtype=np.int64)
    mesh.cover = np.empty((0, 7))
    mesh.cover_off = np.zeros(1, dtype=np.int64)
    count = min(count, LANDMARK_BYTES // (8 * (len(mesh.vid) + mesh.vertices) or 1))
    if mesh.vertices == 0 or count <= 0:
        return
    poly_of_slot = np.searchsorted(mesh.off, np.arange(len(mesh.vid)), side="right") - 1
    first_slot = np.full(mesh.vertices, -1, dtype=np.int64)
    first_slot[mesh.vid[::-1]] = np.arange(len(mesh.vid))[::-1]

    left = [max_steps]
    covers: list[tuple[np.ndarray, np.ndarray]] = []

    def from_vertex(v: int) -> tuple[np.ndarray, np.ndarray] | None:
        e = int(first_slot[v])
        found = landmark_distances(mesh, (float(mesh.px[e]), float(mesh.py[e])), int(poly_of_slot[e]), kernel,
                                   min(left[0], LANDMARK_STEPS_PER_POLYGON * len(mesh.dead) + 1024))
        if found is None:
            return None
        by_slot, steps, rows, polys = found
        left[0] -= steps
        by_vertex = np.full(mesh.vertices, math.inf)
        np.minimum.at(by_vertex, mesh.vid, by_slot)
        covers.append((rows, polys))
        return by_slot, by_vertex

    seed = from_vertex(0)  # (only to find a far first landmark)
    if seed is None:
        return
    covers.clear()
    d0 = seed[1]
    v = int(np.argmax(np.where(np.isfinite(d0), d0, -1.0)))
    nearest = np.full(mesh.vertices, math.inf)
    """Per vertex: its distance from the nearest landmark so far (inf: none reaches it)."""
    slots: list[np.ndarray] = []
    vertices: list[np.ndarray] = []
    chosen: list[int] = []
    for _ in range(count):
        found = from_vertex(v)
        if found is None:
            break
        chosen.append(v)
        by_slot, by_vertex = found
        slots.append(by_slot)
        vertices.append(by_vertex)
        np.minimum(nearest, by_vertex, out=nearest)
        v = int(np.argmax(nearest))
        if nearest[v] <= 0.0:
            break  # (every vertex is a landmark)
    if not chosen:
        return
    land = np.stack(vertices, axis=1)
    land[split_vertices(mesh)] = math.nan
    mesh.land = np.ascontiguousarray(land)
    mesh.slot_land = np.ascontiguousarray(np.stack(slots, axis=1))
    mesh.landmarks = np.array(chosen, dtype=np.int64)
    # Each landmark's nodes by (polygon, landmark), for exact distances to a goal, where they fit.
    k, n_polys = len(chosen), len(mesh.dead)
    rows = np.concatenate([r for r, _ in covers[:k]])
    keys = np.concatenate([p * k + j for j, (_, p) in enumerate(covers[:k])])
    if 8 * (rows.size + land.size + mesh.slot_land.size + n_polys * k) <= LANDMARK_BYTES:
        order = np.argsort(keys, kind="stable")
        mesh.cover = np.ascontiguousarray(rows[order])
        mesh.cover_off = np.zeros(n_polys * k + 1, dtype=np.int64)
        np.cumsum(np.bincount(keys, minlength=n_polys * k), out=mesh.cover_off[1:])


LANDMARKS = 16
"""How many landmarks a level's mesh gets (``add_landmarks``): on issue 15's 247 x 167 rooms level,
16 take 2.2x fewer expansions a query than none (89.9 against 198.9), 32 2.5x, each ~1.5 ms to build
and 8 bytes a vertex and a slot."""


def build_mesh(level: Level) -> MeshArrays:
    """The conforming mesh of a level, flattened for the search, with its landmarks (built once,
    cached on the level)."""
    cached = level.__dict__.get("_mesh_arrays")
    if cached is None:
        cached = MeshArrays(Mesh(level))
        # (the plain Python search, where numba is missing, is ~50x slower an expansion: a budget to match)
        add_landmarks(cached, LANDMARKS, max_steps=LANDMARK_STEPS if _active.COMPILED else LANDMARK_STEPS // 32)
        level.__dict__["_mesh_arrays"] = cached
    return cached


def prepare_mesh(level: Level) -> MeshArrays:
    """Build the level's mesh now: what a runtime does once at load (like baking a navmesh), so that
    no search slice pays for it. Also loads (or compiles, the first time on a machine) the search."""
    mesh = build_mesh(level)
    warm_up()
    level.boxes()  # (locating a point off the walkable area needs them)
    reference_kernel()  # (``straight_polys`` checks its answer with the plain functions: loading them took 7 ms)
    return mesh


@dataclass
class AnyAnglePath:
    points: list[Point]
    polys: list[int]
    """The polygons the search went through, start to goal (consecutive ones share an edge)."""
    portals: list[Portal]


_active: ModuleType = _kernel
"""The search that runs: the compiled one, or the reference when numba is missing or fails."""
_warm = False


def compiled() -> ModuleType:
    """The search module that runs (the compiled one once ``warm_up`` has loaded it, or the reference)."""
    warm_up()
    return _active


def warm_up() -> None:
    """Run the search once on a tiny mesh, so that numba has compiled it (or loaded it from its
    cache) before the first real query is timed. Where numba is missing, or compiling fails, the
    plain Python reference runs instead (the same source, ~50x slower a query), with a warning saying why."""
    global _warm, _active
    if _warm:
        return
    _warm = True
    from .loaders import grid_level

    tiny = grid_level(np.array([[True, True, True], [True, False, True], [True, True, True]]))
    a, b = (0.5, 0.5), (2.5, 2.5)
    why = _kernel.WHY_NOT_COMPILED
    if _kernel.COMPILED:
        try:
            steps = polyanya_steps(tiny, a, tiny.polygons_at(a)[0], b, tiny.polygons_at(b)[0], kernel=_kernel)
            for _ in steps:  # (every compiled function is loaded at its first call, a few ms each: all are called here)
                pass
            mesh = build_mesh(tiny)
            ray_walk(mesh, tiny.polygons_at(a)[0], a, b)
            query = Query(mesh, a, tiny.polygons_at(a)[0], b, tiny.polygons_at(b)[0], kernel=_kernel)
            while not query.run(1 << 30):
                pass
            polygons_at(mesh, tiny, a)
            batch = QueryBatch(mesh, kernel=_kernel)
            batch.add(a, tiny.polygons_at(a)[0], b, tiny.polygons_at(b)[0])
            batch.run(1 << 30)
            batch.close()
            xy = np.array([a, b])
            _kernel.corridor_polys(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.xs, mesh.ys, mesh.owner, mesh.tol, xy,
                                   2, mesh.corridor_buffer, mesh.walk_buffer, mesh.at)
            _kernel.segment_polys(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.xs, mesh.ys, mesh.owner, mesh.tol, -1,
                                  a[0], a[1], b[0], b[1], mesh.walk_buffer, mesh.at)
            return
        except Exception as exc:  # a numba that cannot compile the search: run it as Python
            why = f"numba could not compile it ({type(exc).__name__}: {str(exc).splitlines()[0][:200]})"
    _active = reference_kernel()
    if why != "LOCOMO_NO_JIT is set":
        warnings.warn(f"the shortest-path search runs as plain Python, ~50x slower: {why}", RuntimeWarning,
                      stacklevel=2)


def search_arrays(mesh: MeshArrays, capacity: int) -> tuple[np.ndarray, ...]:
    """A search's state arrays for ``capacity`` nodes (the kernel's layout): node floats and ints, the
    heap (f, g, node), the result's floats and ints, the best g per vertex, the goal polygons' mask."""
    return (np.empty((capacity, 8)), np.empty((capacity, 4), dtype=np.int64), np.empty((capacity, 3)),
            np.empty((capacity, 2)), np.empty((capacity, 3), dtype=np.int64), np.full(mesh.vertices, math.inf),
            np.zeros(len(mesh.dead), dtype=np.bool_))


def grown_arrays(nf: np.ndarray, ni: np.ndarray, heap: np.ndarray, rf: np.ndarray,
                 ri: np.ndarray) -> tuple[np.ndarray, ...]:
    """``search_arrays``' node arrays at twice their capacity, their rows kept."""
    n = 2 * len(nf)
    return (np.resize(nf, (n, 8)), np.resize(ni, (n, 4)), np.resize(heap, (n, 3)), np.resize(rf, (n, 2)),
            np.resize(ri, (n, 3)))


class Search:
    """One Polyanya search whose state lives in arrays between calls: ``run(max_steps)`` expands at
    most that many nodes and says whether the search has ended (``path()`` then gives the path, or
    raises ``NavigationError``)."""

    def __init__(self, mesh: MeshArrays, start: Point, starts: list[int], goal: Point, goals: list[int],
                 max_length: float = math.inf, capacity: int | None = None, kernel: ModuleType | None = None) -> None:
        kernel = kernel if kernel is not None else _active
        self.mesh = mesh
        self.kernel = kernel
        # The arrays come from the mesh's pool when there are some (fresh memory costs more to touch
        # than the search itself) and go back to it when the path has been read.
        if capacity is None and mesh.pool:
            self.nf, self.ni, self.heap, self.rf, self.ri, self.best, self.goal_mask = mesh.pool.pop()
            self.best.fill(math.inf)
        else:
            self.nf, self.ni, self.heap, self.rf, self.ri, self.best, self.goal_mask = \
                search_arrays(mesh, capacity if capacity is not None else 1024)
        self.goals = goals
        self.goal_mask[goals] = True
        self.si = np.zeros(5, dtype=np.int64)
        self.sf = np.array([start[0], start[1], goal[0], goal[1], max_length, 0.0])
        self.gb = landmark_state(mesh)
        self.start, self.goal = start, goal
        self.status = kernel.RUNNING
        self.steps = 0
        self._path: AnyAnglePath | None = None
        while len(starts) * (mesh.max_n + 1) > len(self.nf):
            self._grow()
        starts_array, goals_array = np.array(starts, dtype=np.int64), np.array(goals, dtype=np.int64)
        kernel.end_bounds(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.slot_land, mesh.cover, mesh.cover_off, self.gb,
                          starts_array, len(starts), goals_array, len(goals), self.sf)
        kernel.start(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.twin, starts_array, len(starts), self.nf, self.ni,
                     self.heap, self.rf, self.ri, self.si, self.sf)

    def _grow(self) -> None:
        self.nf, self.ni, self.heap, self.rf, self.ri = grown_arrays(self.nf, self.ni, self.heap, self.rf, self.ri)

    def _release(self) -> None:
        """Give the arrays back to the mesh's pool (the search has ended and been read)."""
        if self.goal_mask is None:
            return
        self.goal_mask[self.goals] = False
        if len(self.mesh.pool) < 8:
            self.mesh.pool.append((self.nf, self.ni, self.heap, self.rf, self.ri, self.best, self.goal_mask))
        self.goal_mask = None  # type: ignore[assignment]

    def run(self, max_steps: int) -> bool:
        """Expand at most ``max_steps`` nodes (at least one when there is one); True once ended."""
        m, kernel = self.mesh, self.kernel
        while self.status in (kernel.RUNNING, kernel.NEED_SPACE) and max_steps > 0:
            out = kernel.search(m.off, m.px, m.py, m.vid, m.corner, m.nb, m.twin, m.dead, m.eps, m.max_n, m.land,
                                self.gb, self.goal_mask, self.nf, self.ni, self.heap, self.rf, self.ri, self.best,
                                self.si, self.sf, max_steps)
            self.status, done = out % 4, out // 4
            self.steps += done
            max_steps -= done
            if self.status == kernel.NEED_SPACE:
                self._grow()
            elif self.status == kernel.RUNNING:
                break
        return self.status in (kernel.FOUND, kernel.NO_ROUTE)

    def path(self) -> AnyAnglePath:
        """The path found (read once; the arrays then go back to the pool)."""
        if self._path is not None:
            return self._path
        kernel = self.kernel
        if self.status != kernel.FOUND:
            self._release()
            raise NavigationError("no route from the start to the goal on this level")
        rows = int(self.si[kernel.N_RECS]) + 2
        xy = np.empty((rows, 2))
        polys = np.empty(rows, dtype=np.int64)
        entries = np.empty((rows, 2), dtype=np.int64)
        n_pts, n_polys, n_entries = kernel.read_back(self.nf, self.ni, self.rf, self.ri, self.si, self.sf, xy,
                                                      polys, entries)
        points = [(float(x), float(y)) for x, y in xy[n_pts - 1::-1].tolist()]
        points[0], points[-1] = self.start, self.goal  # (the very same floats as given)
        off, portals = self.mesh.off, self.mesh.portals
        crossed: list[Portal] = []
        for poly, edge in entries[n_entries - 1::-1].tolist():
            portal = portals[int(off[poly]) + edge]
            assert portal is not None
            crossed.append(portal)
        self._release()
        self._path = AnyAnglePath(points, polys[n_polys - 1::-1].tolist(), crossed)
        return self._path


class QueryArrays:
    """A whole query's arrays (``Query``): the search's state and the path's outputs, pooled per mesh."""

    __slots__ = ("nf", "ni", "heap", "rf", "ri", "best", "goal_mask", "starts", "goals", "xy", "polys",
                 "entries", "counts", "si", "sf", "gb")

    def __init__(self, mesh: MeshArrays, capacity: int = 1024) -> None:
        self.nf, self.ni, self.heap, self.rf, self.ri, self.best, self.goal_mask = search_arrays(mesh, capacity)
        self.starts = np.empty(64, dtype=np.int64)
        self.goals = np.empty(64, dtype=np.int64)
        self.xy = np.empty((capacity + 2, 2))
        self.polys = np.empty(capacity + 2, dtype=np.int64)
        self.entries = np.empty((capacity + 2, 2), dtype=np.int64)
        self.counts = np.zeros(3, dtype=np.int64)
        self.si = np.zeros(8, dtype=np.int64)
        self.sf = np.empty(_kernel.SF_SIZE)
        self.gb = landmark_state(mesh)
        """The query's landmark bounds of d(landmark, goal) (``_polyanya.end_bounds``)."""

    def grow(self) -> None:
        self.nf, self.ni, self.heap, self.rf, self.ri = grown_arrays(self.nf, self.ni, self.heap, self.rf, self.ri)
        n = len(self.nf)
        self.xy = np.empty((n + 2, 2))
        self.polys = np.empty(n + 2, dtype=np.int64)
        self.entries = np.empty((n + 2, 2), dtype=np.int64)


class Query:
    """One shortest-path query run whole by the compiled ``_polyanya.query``, in slices: the runtime's
    path job (the same path as ``polyanya_steps``, with one call a slice and no Python in between).
    ``run(max_steps)`` expands at most that many nodes and says whether the query has ended; then
    ``points``, ``polys`` and ``portals`` hold the path (start first; collinear points dropped, as
    ``search.drop_collinear`` drops them), or ``found`` is False. The ends' polygons are given
    (``search.locate``)."""

    __slots__ = ("mesh", "kernel", "arrays", "steps", "ended", "found", "points", "polys", "entries", "_seed")

    def __init__(self, mesh: MeshArrays, start: Point, start_poly: int, goal: Point, goal_poly: int,
                 max_length: float = math.inf, kernel: ModuleType | None = None) -> None:
        kernel = kernel if kernel is not None else _active
        self.mesh, self.kernel = mesh, kernel
        a = mesh.query_pool.pop() if mesh.query_pool else QueryArrays(mesh)
        a.best.fill(math.inf)
        a.si.fill(0)
        a.si[kernel.STATUS] = kernel.NEW
        sf = a.sf
        sf[0], sf[1], sf[2], sf[3], sf[4] = start[0], start[1], goal[0], goal[1], max_length
        self.arrays: QueryArrays | None = a
        self.steps = 0
        self.ended = self.found = False
        self.points: list[Point] = []
        self.polys: list[int] = []
        self.entries: list[int] = []
        """The edge slot (``MeshArrays``) each polygon after the first was entered by."""
        self._seed = (int(start_poly), int(goal_poly))

    def run(self, max_steps: int) -> bool:
        """Expand at most ``max_steps`` nodes (at least one when there is one); True once ended."""
        a, m, kernel = self.arrays, self.mesh, self.kernel
        if a is None:
            return True
        start_poly, goal_poly = self._seed
        while True:
            out = kernel.query(m.off, m.px, m.py, m.vid, m.corner, m.nb, m.twin, m.dead, m.eps, m.max_n, m.land,
                               m.slot_land, m.cover, m.cover_off, a.gb, a.goal_mask, a.nf, a.ni, a.heap, a.rf, a.ri,
                               a.best, a.si, a.sf, start_poly, goal_poly, a.starts, a.goals, max_steps, a.xy,
                               a.polys, a.entries, a.counts)
            status, done = out % 4, out // 4
            self.steps += done
            max_steps -= done
            if status == kernel.NEED_SPACE:
                a.grow()
                continue
            if status == kernel.RUNNING:
                return False
            break
        self.ended = True
        if status == kernel.FOUND:
            self.found = True
            n_pts, n_polys, n_entries = (int(v) for v in a.counts)
            self.points = [(x, y) for x, y in a.xy[:n_pts].tolist()]
            self.polys = a.polys[:n_polys].tolist()
            self.entries = a.entries[:n_entries, 0].tolist()
        if len(m.query_pool) < 8:
            m.query_pool.append(a)
        self.arrays = None
        return True

    def portals(self) -> list[Portal]:
        """The level's portals the path crosses, in order."""
        portals = self.mesh.portals
        return [portals[slot] for slot in self.entries]  # type: ignore[misc]  # (entered: never a wall)


class QueryBatch:
    """Many shortest-path queries answered by one compiled call a slice (``_polyanya.query_batch``):
    each ``run(max_steps)`` expands at most that many nodes in all, the queries one after the other
    in the order added (the last one begun may stop part-way and go on at the next ``run``), and
    returns how many it expanded. A query's answer is the one ``Query`` gives for the same ends (the
    same points, polygons and entries, to the bit); it saves a compiled call and its Python per query
    (~8 us on a 451-polygon level). The ends' polygons are given (``search.locate``).

    A runtime with many path requests in a frame adds them (``add``), runs the batch with the slice's
    budget, and reads what has ended (``ended``, ``found``, ``path``) after each run."""

    def __init__(self, mesh: MeshArrays, kernel: ModuleType | None = None, capacity: int = 16,
                 output: int = 256) -> None:
        # (``capacity`` queries and ``output`` path rows before the arrays grow: a caller that knows
        # how many it adds sizes them once)
        self.mesh = mesh
        self.kernel = kernel if kernel is not None else _active
        self.arrays = mesh.query_pool.pop() if mesh.query_pool else QueryArrays(mesh)
        self.ends = np.empty((capacity, 4))
        self.end_polys = np.empty((capacity, 2), dtype=np.int64)
        self.status = np.full(capacity, self.kernel.NEW, dtype=np.int64)
        self.steps = np.zeros(capacity, dtype=np.int64)
        """Expansions per query so far."""
        self.offsets = np.zeros((capacity + 1, 3), dtype=np.int64)
        self.out_xy = np.empty((output, 2))
        self.out_polys = np.empty(output, dtype=np.int64)
        self.out_entries = np.empty(output, dtype=np.int64)
        self.bi = np.zeros(3, dtype=np.int64)

    def __len__(self) -> int:
        return int(self.bi[self.kernel.BATCH_COUNT])

    def add(self, start: Point, start_poly: int, goal: Point, goal_poly: int) -> int:
        """Queue a query; its index."""
        q = len(self)
        if q == len(self.ends):
            n = 2 * q
            self.ends = np.resize(self.ends, (n, 4))
            self.end_polys = np.resize(self.end_polys, (n, 2))
            self.status = np.resize(self.status, n)
            self.steps = np.resize(self.steps, n)
            self.offsets = np.resize(self.offsets, (n + 1, 3))
        self.ends[q] = (start[0], start[1], goal[0], goal[1])
        self.end_polys[q] = (start_poly, goal_poly)
        self.status[q] = self.kernel.NEW
        self.steps[q] = 0
        self.bi[self.kernel.BATCH_COUNT] = q + 1
        return q

    @property
    def done(self) -> bool:
        """Whether every query added has ended."""
        return int(self.bi[self.kernel.BATCH_CURSOR]) == len(self)

    @property
    def cursor(self) -> int:
        """The first query that has not ended (they end in the order added)."""
        return int(self.bi[self.kernel.BATCH_CURSOR])

    def run(self, max_steps: int) -> int:
        """Answer queries, expanding at most ``max_steps`` nodes in all; the expansions done."""
        a, m, kernel = self.arrays, self.mesh, self.kernel
        total = 0
        while not self.done:
            out = kernel.query_batch(m.off, m.px, m.py, m.vid, m.corner, m.nb, m.twin, m.dead, m.eps, m.max_n,
                                     m.land, m.slot_land, m.cover, m.cover_off, a.gb, a.goal_mask, a.nf, a.ni,
                                     a.heap, a.rf, a.ri, a.best, a.si, a.sf, a.starts, a.goals, a.xy, a.polys,
                                     a.entries, a.counts, self.ends, self.end_polys, self.status, self.steps,
                                     self.out_xy, self.out_polys, self.out_entries, self.offsets, self.bi,
                                     max_steps - total)
            code, done = out % 8, out // 8
            total += done
            if code == kernel.NEED_SPACE:
                a.grow()
            elif code == kernel.NEED_OUTPUT:
                self.out_xy = np.resize(self.out_xy, (2 * len(self.out_xy) + len(a.xy), 2))
                self.out_polys = np.resize(self.out_polys, 2 * len(self.out_polys) + len(a.polys))
                self.out_entries = np.resize(self.out_entries, 2 * len(self.out_entries) + len(a.entries))
            elif code == kernel.RUNNING:
                break
        return total

    def ended(self, q: int) -> bool:
        return int(self.status[q]) != self.kernel.NEW

    def found(self, q: int) -> bool:
        return int(self.status[q]) == self.kernel.FOUND

    def path(self, q: int) -> tuple[list[Point], list[int], list[int]]:
        """Query ``q``'s path (found): points start first, polygons, and the edge slots it entered
        them by (``Query.points``, ``polys``, ``entries``)."""
        if not self.found(q):
            raise NavigationError("no route from the start to the goal on this level" if self.ended(q)
                                  else "the query has not ended")
        o0, o1 = self.offsets[q:q + 2].tolist()
        points: list[Point] = list(map(tuple, self.out_xy[o0[0]:o1[0]].tolist()))  # type: ignore[arg-type]
        return points, self.out_polys[o0[1]:o1[1]].tolist(), self.out_entries[o0[2]:o1[2]].tolist()

    def portals(self, q: int) -> list[Portal]:
        """The level's portals query ``q``'s path crosses, in order."""
        return [self.mesh.portals[slot] for slot in self.path(q)[2]]  # type: ignore[misc]

    def close(self) -> None:
        """Give the search arrays back to the mesh's pool (the batch can run no more)."""
        if self.arrays is not None and len(self.mesh.query_pool) < 8:
            self.mesh.query_pool.append(self.arrays)
        self.arrays = None  # type: ignore[assignment]


def polygons_at(mesh: MeshArrays, level: Level, p: Point) -> list[int]:
    """``level.polygons_at(p)``, by the compiled cell lookup on a grid."""
    if not mesh.on_grid:
        return level.polygons_at(p)
    n = _active.grid_at(mesh.xs, mesh.ys, mesh.owner, float(p[0]), float(p[1]), mesh.tol, mesh.at)
    return mesh.at[:n].tolist()


_reference: ModuleType | None = None


def reference_kernel() -> ModuleType:
    """The search's source (``_polyanya``) loaded again as plain Python, without numba: the
    reference the compiled search is checked against (and what runs where numba is missing)."""
    global _reference
    if _reference is None:
        spec = importlib.util.spec_from_file_location("toolkit.navigation._polyanya_reference", _kernel.__file__)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        kept = os.environ.get("LOCOMO_NO_JIT")
        os.environ["LOCOMO_NO_JIT"] = "1"
        try:
            spec.loader.exec_module(module)
        finally:
            if kept is None:
                del os.environ["LOCOMO_NO_JIT"]
            else:
                os.environ["LOCOMO_NO_JIT"] = kept
        assert not module.COMPILED
        _reference = module
    return _reference


def _fan(mesh: MeshArrays, poly: int, p: Point, kernel: ModuleType) -> list[int]:
    """``poly`` and the polygons around it that also hold ``p`` (on a shared edge or vertex)."""
    out = np.empty(64, dtype=np.int64)
    count = kernel.fan(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.eps, int(poly), float(p[0]), float(p[1]), out)
    return out[:count].tolist()


def ray_walk(mesh: MeshArrays, poly: int, p: Point, q: Point) -> list[int] | int:
    """The polygons the segment p -> q runs through from ``poly`` (a ray walk, compiled; the
    coordinates go in as floats: integers would make numba compile another version, ~0.8 s), or
    ``WALL`` when it leaves through a wall, or ``UNSURE`` when the walk cannot tell (through a
    vertex; ``straight_polys`` decides exactly)."""
    out = mesh.walk_buffer
    count = _active.walk(mesh.off, mesh.px, mesh.py, mesh.nb, int(poly), float(p[0]), float(p[1]), float(q[0]),
                         float(q[1]), out)
    return out[:count].tolist() if count > 0 else int(count)


WALL, UNSURE = _kernel.WALL, _kernel.UNSURE


def straight_polys(level: Level, p: Point, p_poly: int, q: Point, q_poly: int) -> list[int] | None:
    """The polygons the straight segment p -> q runs through, or None when it leaves the walkable
    area: the shortest path, searched only as far as paths of the segment's own length."""
    steps = polyanya_steps(level, p, p_poly, q, q_poly, max_length=math.dist(p, q) * (1 + 1e-9) + 1e-9)
    try:
        while True:
            next(steps)
    except StopIteration as stop:
        path: AnyAnglePath = stop.value
        # Straight if it turns nowhere: every turning point on the segment (vertices it runs through)
        eps, plain = build_mesh(level).eps, reference_kernel()  # (the plain functions: one call each)
        if all(plain._on_segment(x, y, p[0], p[1], q[0], q[1], 10 * eps)
               and abs(plain._cross(p[0], p[1], q[0], q[1], x, y)) <= 10 * eps * max(1.0, math.dist(p, q))
               for x, y in path.points[1:-1]):
            return path.polys
        return None
    except NavigationError:
        return None


def polyanya_steps(level: Level, start: Point, start_poly: int, goal: Point, goal_poly: int,
                   max_length: float = math.inf, budget: Callable[[], int] | None = None,
                   kernel: ModuleType | None = None) -> Generator[int, None, AnyAnglePath]:
    """Polyanya from ``start`` (in ``start_poly``) to ``goal`` (in ``goal_poly``), in pieces: each
    ``next`` expands at most ``budget()`` nodes (all of them without a budget) and yields how many
    it did; building the level's mesh, the first time, is one step. Returns the shortest path, or
    raises ``NavigationError`` (also when it is longer than ``max_length``). ``kernel`` runs the
    search: by default the compiled one (``warm_up``), or ``reference_kernel()``."""
    built = "_mesh_arrays" in level.__dict__
    mesh = build_mesh(level)
    if kernel is None:
        warm_up()
    if not built:
        yield 1
    kernel = kernel if kernel is not None else _active
    starts = _fan(mesh, start_poly, start, kernel)
    goals = _fan(mesh, goal_poly, goal, kernel)
    common = [p for p in starts if p in goals]
    if common:
        return AnyAnglePath([start, goal] if start != goal else [start], [common[0]], [])
    search = Search(mesh, start, starts, goal, goals, max_length, kernel=kernel)
    while True:
        before = search.steps
        ended = search.run(budget() if budget is not None else 1 << 62)
        yield search.steps - before
        if ended:
            return search.path()
