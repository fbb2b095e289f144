"""Polyanya's inner loop on arrays, compiled by numba when it is installed (one source either way).

Every function here is plain Python over numpy arrays and scalars; ``jit`` compiles it with numba
(``cache=True``: the machine code is kept beside this file, or in numba's user cache when the
package directory is read-only, so a process after the first loads it instead of compiling). With
``LOCOMO_NO_JIT=1`` in the environment, or without numba, the same functions run as Python (~50x
slower a query, ~29 us an expansion against ~0.3-0.6: the reference the tests compare against, and
the fallback).

The mesh (``MeshArrays`` in ``anyangle.py``) is flat: polygon ``p``'s edges are the slots
``off[p] .. off[p + 1] - 1``; slot ``e`` holds the polygon's vertex ``k = e - off[p]`` (``px``,
``py``; the vertex's identity ``vid``, whether it is a ``corner``) and the edge from that vertex
to the next (the polygon across ``nb``, -1 for a wall, and the edge's index there ``twin``).

A search's state is arrays too, so that it can stop after a bounded number of expansions and go on
at the next call exactly where it stopped (the same result as one piece): nodes (``nf``: f, g,
root x, y, left x, y, right x, y; ``ni``: root vertex id or -1, polygon, entering edge or FINAL,
record), a binary heap of (f, g, node index) rows ordered by (f, -g, index), records (``rf``: root x, y;
``ri``: parent record, polygon, entering edge or -1), and per vertex the least g found for it as
a root (``best``).
"""

from __future__ import annotations

import math
import os

import numpy as np

FINAL = -2
"""The entering edge of a final node (the goal reached; its cost is exact)."""

RUNNING, FOUND, NO_ROUTE, NEED_SPACE = 0, 1, 2, 3
"""What a call of ``search`` ended with: the step budget spent, the goal reached, no route (or none
within the length bound), or the arrays are full (grow them and call again)."""

# scalars of a search: ints ``si``, floats ``sf``
N_NODES, HEAP_SIZE, N_RECS, STATUS, FINAL_NODE = 0, 1, 2, 3, 4
START_X, START_Y, GOAL_X, GOAL_Y, MAX_LENGTH, START_BOUND = 0, 1, 2, 3, 4, 5
SF_SIZE = 6
ACTIVE = 3
"""How many landmarks bound a successor's interval (``search``): those whose bound at the start is
greatest (each costs every successor a few operations; the root's bound uses all of them)."""

COMPILED = False
"""Whether the functions below are numba-compiled (False: plain Python, the fallback)."""
WHY_NOT_COMPILED = ""


def _identity(fn):  # type: ignore[no-untyped-def]
    return fn


jit = jit_no_refs = _identity
if os.environ.get("LOCOMO_NO_JIT", "") not in ("", "0"):
    WHY_NOT_COMPILED = "LOCOMO_NO_JIT is set"
else:
    try:
        import numba
    except ImportError as exc:
        WHY_NOT_COMPILED = f"numba is not installed ({exc})"
    else:
        jit = numba.njit(cache=True, nogil=True)
        jit_no_refs = numba.njit(cache=True, nogil=True, _nrt=False)  # type: ignore[call-overload]
        """For the search's small functions that allocate nothing (``_bound``, the heap's): compiled
        without numba's reference counting, which otherwise counts each array a call is given up and
        down (two atomic operations: they were 12% of a query's time)."""
        COMPILED = True


@jit
def _hypot(dx: float, dy: float) -> float:
    """sqrt(dx^2 + dy^2) as IEEE arithmetic gives it: the same bits compiled or not (Python's
    ``math.hypot`` and the C library's differ in the last place, which would reorder ties)."""
    return math.sqrt(dx * dx + dy * dy)


@jit
def _dist(ax: float, ay: float, bx: float, by: float) -> float:
    return _hypot(bx - ax, by - ay)


@jit
def _h(x0: float, y0: float, lx: float, ly: float, rx: float, ry: float, gx: float, gy: float) -> float:
    """Length of the shortest path from the root through the interval [left, right] to the goal,
    ignoring obstacles (the goal reflected across the interval's line when it is on the root's side)."""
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


@jit
def _on_segment(x: float, y: float, ax: float, ay: float, bx: float, by: float, eps: float) -> bool:
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    if length2 <= 0.0:
        return _hypot(x - ax, y - ay) <= eps
    t = ((x - ax) * dx + (y - ay) * dy) / length2
    return -eps <= t * math.sqrt(length2) <= math.sqrt(length2) + eps


@jit
def _cross(ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> float:
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@jit
def _sort_few(values: np.ndarray, count: int) -> None:
    """``values[:count]`` sorted in place, ascending (an insertion sort: count is at most four)."""
    for i in range(1, count):
        v = values[i]
        j = i - 1
        while j >= 0 and values[j] > v:
            values[j + 1] = values[j]
            j -= 1
        values[j + 1] = v


@jit
def _holds(values: np.ndarray, count: int, v: int) -> bool:
    """Whether ``v`` is among ``values[:count]``."""
    for j in range(count):
        if values[j] == v:
            return True
    return False


@jit_no_refs
def _bound(land: np.ndarray, gb: np.ndarray, sf: np.ndarray, v: int) -> float:
    """A lower bound of the shortest distance from vertex ``v`` (or the start, -1) to the goal, by
    the landmarks (ALT: Goldberg and Harrelson 2005): for each landmark L, |d(L, goal) - d(L, v)|
    with d(L, v) exact (``land[v]``, ``landmark_distances``) and d(L, goal) bounded from both sides
    (``gb``, ``end_bounds``); a vertex that no landmark reaching the goal reaches is infinitely far,
    and one with NaN distances (where regions touch at a point: two points) has no bound.
    Shrunk by a relative 1e-9 so that rounding never makes it exceed the true distance; kept in
    ``gb`` for the rest of the query (a root is the root of many nodes)."""
    if v < 0:
        return sf[START_BOUND]
    k = land.shape[1]
    if k == 0:
        return 0.0
    out = gb[2 * k + v]
    if out > -0.5:  # (-1: not computed yet; a bound is never below -1e-9)
        return out
    out = 0.0
    for j in range(k):
        d, hi = land[v, j], gb[k + j]
        if hi == math.inf or d != d:
            continue  # (the landmark does not reach the goal, or the vertex is two points)
        if d == math.inf:
            out = math.inf  # (the landmark reaches the goal and not the vertex: neither does the goal)
            break
        a = gb[j] - d
        if a > out:
            out = a
        if d - hi > out:
            out = d - hi
    if out < math.inf:
        out = out - 1e-9 * (1.0 + out)
    gb[2 * k + v] = out
    return out


@jit
def _seg_dist(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> float:
    """The distance from (x, y) to the segment a-b."""
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 <= 0.0 else min(1.0, max(0.0, ((x - ax) * dx + (y - ay) * dy) / l2))
    return _dist(x, y, ax + dx * t, ay + dy * t)


@jit
def _end_side(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, sland: np.ndarray,
              polys: np.ndarray, n: int, x: float, y: float, lo: np.ndarray, hi: np.ndarray) -> None:
    """Bounds of d(L, p) for every landmark L into ``lo`` and ``hi``, for the point p = (x, y) in each
    of the convex polygons ``polys[:n]`` (-inf and inf when the landmark reaches none), from
    ``sland``: per edge slot, the distance from L to the slot's vertex by paths whose last leg is in
    the slot's polygon (a vertex where regions touch at a point is two points, one a side). From
    above, the least d(L, v) + |v - p| over their vertices v. From below, the greater of the greatest
    d(L, v) - |v - p| and what the way in costs at least: a shortest path to p enters the last of
    these polygons it enters through an open edge (a, b) (or starts at L, one of its vertices) and
    goes straight on, so it is at least the least over their open edges of (d(L, a) + d(L, b) - |ab|) / 2
    (the least d(L, q) of a point q on the edge, by the triangle inequality from both ends) + the
    distance from p to the edge."""
    k = sland.shape[1]
    way_in = np.full(k, math.inf)
    lo[:] = -math.inf
    hi[:] = math.inf
    for i in range(n):
        p = polys[i]
        e0, e1 = off[p], off[p + 1]
        for e in range(e0, e1):
            r = _dist(px[e], py[e], x, y)
            for j in range(k):
                d = sland[e, j]
                if d - r > lo[j]:
                    lo[j] = d - r
                if d + r < hi[j]:
                    hi[j] = d + r
                if d == 0.0 and r < way_in[j]:
                    way_in[j] = r
            if nb[e] < 0:
                continue
            f = e0 + (e - e0 + 1) % (e1 - e0)
            ax, ay, bx, by = px[e], py[e], px[f], py[f]
            length = _dist(ax, ay, bx, by)
            dx, dy = bx - ax, by - ay
            t = ((x - ax) * dx + (y - ay) * dy) / max(length * length, 1e-300)
            t = min(1.0, max(0.0, t))
            to_edge = _dist(ax + dx * t, ay + dy * t, x, y) - length / 2.0
            for j in range(k):
                w = (sland[e, j] + sland[f, j]) / 2.0 + to_edge
                if w < way_in[j]:
                    way_in[j] = w
    for j in range(k):
        if hi[j] == math.inf:
            lo[j] = -math.inf  # (no landmark way to p: (inf - r) above)
        elif way_in[j] > lo[j]:
            lo[j] = way_in[j]


@jit
def end_bounds(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, sland: np.ndarray, cover: np.ndarray,
               cover_off: np.ndarray, gb: np.ndarray, starts: np.ndarray, n_starts: int, goals: np.ndarray,
               n_goals: int, sf: np.ndarray) -> None:
    """A query's landmark state (``_bound``): with k landmarks, d(L, goal) from below in ``gb[:k]``
    and from above in ``gb[k:2k]``, the vertices' bounds not computed yet (-1) in ``gb[2k:2k + V]``,
    in its last k places the landmarks ``search`` bounds successors' intervals with (the ``ACTIVE``
    whose bound of the start is greatest, as floats; -1 after them), and the start's bound in
    ``sf[START_BOUND]``. For those landmarks d(L, goal) is exact when the mesh keeps their searches'
    nodes (``cover``, ``_goal_distance``)."""
    k = sland.shape[1]
    if k == 0:
        sf[START_BOUND] = 0.0
        return
    gb[2 * k:] = -1.0
    _end_side(off, px, py, nb, sland, goals, n_goals, sf[GOAL_X], sf[GOAL_Y], gb[:k], gb[k:2 * k])
    slo, shi, rank = np.empty(k), np.empty(k), np.empty(k)
    _end_side(off, px, py, nb, sland, starts, n_starts, sf[START_X], sf[START_Y], slo, shi)
    # The landmarks the successors' interval bounds use (``search``): the ACTIVE best at the start.
    base = len(gb) - k
    for j in range(k):  # (each landmark's bound of the start; -inf where it has none)
        rank[j] = -math.inf if shi[j] == math.inf or gb[k + j] == math.inf else \
            max(gb[j] - shi[j], slo[j] - gb[k + j])
    for a in range(min(ACTIVE, k)):
        pick, value = -1, -math.inf
        for j in range(k):
            if rank[j] > value:
                pick, value = j, rank[j]
        if pick < 0:
            break
        gb[base + a] = pick
        rank[pick] = -math.inf
        if cover_off.shape[0] > 1:
            d = _goal_distance(cover, cover_off, k, pick, goals, n_goals, sf[GOAL_X], sf[GOAL_Y])
            if d < math.inf:
                gb[pick] = max(gb[pick], d - 1e-9 * (1.0 + d))
                gb[k + pick] = min(gb[k + pick], d + 1e-9 * (1.0 + d))
    start_bound = 0.0
    for j in range(k):
        if shi[j] == math.inf or gb[k + j] == math.inf:
            continue  # (the landmark reaches neither end, or one only: no route, which the search finds)
        if gb[j] - shi[j] > start_bound:
            start_bound = gb[j] - shi[j]
        if slo[j] - gb[k + j] > start_bound:
            start_bound = slo[j] - gb[k + j]
    sf[START_BOUND] = start_bound - 1e-9 * (1.0 + start_bound)


@jit_no_refs
def _goal_distance(cover: np.ndarray, cover_off: np.ndarray, k: int, j: int, goals: np.ndarray, n_goals: int,
                  x: float, y: float) -> float:
    """d(L_j, p) for the point p = (x, y) in each of the polygons ``goals[:n_goals]``, exactly, from
    landmark j's exhaustive search (``anyangle.add_landmarks``): the least over the nodes it made
    into those polygons of g + the way through the node's interval to p (``_h``: a path, the polygon
    being convex), the rows ``cover_off[p * k + j] .. cover_off[p * k + j + 1] - 1`` of ``cover``
    (g, root x, y, left x, y, right x, y; the polygons around the landmark seen straight, as a
    node with an interval of the landmark alone). Its nodes cover every point of every polygon, as a
    goal's search covers the goal (``node_distances``), so the least is the distance; inf where it
    reaches none of them."""
    out = math.inf
    for i in range(n_goals):
        row = goals[i] * k + j
        for r in range(cover_off[row], cover_off[row + 1]):
            d = cover[r, 0] + _h(cover[r, 1], cover[r, 2], cover[r, 3], cover[r, 4], cover[r, 5], cover[r, 6], x, y)
            if d < out:
                out = d
    return out

@jit
def fan(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, eps: float, poly: int,
        x: float, y: float, out: np.ndarray) -> int:
    """``poly`` and the polygons around it that also hold (x, y) (on a shared edge or vertex), into
    ``out``; returns how many (at most ``len(out)``)."""
    out[0] = poly
    count = 1
    done = 0
    while done < count:
        u = out[done]
        done += 1
        e0, e1 = off[u], off[u + 1]
        n = e1 - e0
        for k in range(n):
            e = e0 + k
            v = nb[e]
            if v < 0:
                continue
            if _holds(out, count, v):
                continue
            f = e0 + (k + 1) % n
            ax, ay, bx, by = px[e], py[e], px[f], py[f]
            if _on_segment(x, y, ax, ay, bx, by, eps * 10) and \
                    abs(_cross(ax, ay, bx, by, x, y)) <= eps * 10 * max(1.0, _hypot(bx - ax, by - ay)):
                if count < len(out):
                    out[count] = v
                    count += 1
    return count


@jit
def _less(fa: float, ga: float, a: float, fb: float, gb: float, b: float) -> bool:
    """Heap order: f, then the node further along (larger g), then the one pushed first."""
    if fa != fb:
        return fa < fb
    if ga != gb:
        return ga > gb
    return a < b


@jit
def _node(nf: np.ndarray, ni: np.ndarray, si: np.ndarray, f: float, g: float, rx: float, ry: float, rvid: int,
          lx: float, ly: float, qx: float, qy: float, poly: int, edge: int, rec: int) -> None:
    """A new search node, not on the heap yet (``search`` puts it there, or expands it at once)."""
    node = si[N_NODES]
    si[N_NODES] = node + 1
    nf[node, 0] = f
    nf[node, 1] = g
    nf[node, 2] = rx
    nf[node, 3] = ry
    nf[node, 4] = lx
    nf[node, 5] = ly
    nf[node, 6] = qx
    nf[node, 7] = qy
    ni[node, 0] = rvid
    ni[node, 1] = poly
    ni[node, 2] = edge
    ni[node, 3] = rec


@jit_no_refs
def _heap_insert(heap: np.ndarray, si: np.ndarray, f: float, g: float, node: int) -> None:
    i = si[HEAP_SIZE]
    si[HEAP_SIZE] = i + 1
    fn = float(node)
    while i > 0:
        parent = (i - 1) >> 1
        if _less(f, g, fn, heap[parent, 0], heap[parent, 1], heap[parent, 2]):
            heap[i, 0], heap[i, 1], heap[i, 2] = heap[parent, 0], heap[parent, 1], heap[parent, 2]
            i = parent
        else:
            break
    heap[i, 0], heap[i, 1], heap[i, 2] = f, g, fn


@jit
def _push(nf: np.ndarray, ni: np.ndarray, heap: np.ndarray, si: np.ndarray, f: float, g: float,
          rx: float, ry: float, rvid: int, lx: float, ly: float, qx: float, qy: float, poly: int,
          edge: int, rec: int) -> None:
    """A new node, on the heap."""
    node = si[N_NODES]
    _node(nf, ni, si, f, g, rx, ry, rvid, lx, ly, qx, qy, poly, edge, rec)
    _heap_insert(heap, si, f, g, node)


@jit_no_refs
def _pop(heap: np.ndarray, si: np.ndarray) -> int:
    """The heap's rows are (f, g, node): its keys beside the node, read without touching the nodes."""
    top = int(heap[0, 2])
    size = si[HEAP_SIZE] - 1
    si[HEAP_SIZE] = size
    if size == 0:
        return top
    lf, lg, ln = heap[size, 0], heap[size, 1], heap[size, 2]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _less(heap[c + 1, 0], heap[c + 1, 1], heap[c + 1, 2], heap[c, 0], heap[c, 1], heap[c, 2]):
            c += 1
        if _less(heap[c, 0], heap[c, 1], heap[c, 2], lf, lg, ln):
            heap[i, 0], heap[i, 1], heap[i, 2] = heap[c, 0], heap[c, 1], heap[c, 2]
            i = c
        else:
            break
    heap[i, 0], heap[i, 1], heap[i, 2] = lf, lg, ln
    return top


@jit
def _record(rf: np.ndarray, ri: np.ndarray, si: np.ndarray, x: float, y: float, parent: int, poly: int,
            edge: int) -> int:
    r = si[N_RECS]
    si[N_RECS] = r + 1
    rf[r, 0] = x
    rf[r, 1] = y
    ri[r, 0] = parent
    ri[r, 1] = poly
    ri[r, 2] = edge
    return r


@jit
def start(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, twin: np.ndarray,
          starts: np.ndarray, n_starts: int, nf: np.ndarray, ni: np.ndarray, heap: np.ndarray,
          rf: np.ndarray, ri: np.ndarray, si: np.ndarray, sf: np.ndarray) -> None:
    """The first nodes: from the start through every open edge of the polygons holding it (f at
    least the start's landmark bound, ``sf[START_BOUND]``: ``end_bounds``)."""
    x, y, gx, gy, lb = sf[START_X], sf[START_Y], sf[GOAL_X], sf[GOAL_Y], sf[START_BOUND]
    for s in range(n_starts):
        sp = starts[s]
        rec = _record(rf, ri, si, x, y, -1, sp, -1)
        e0, e1 = off[sp], off[sp + 1]
        n = e1 - e0
        for k in range(n):
            e = e0 + k
            v = nb[e]
            if v < 0:
                continue
            if _holds(starts, n_starts, v):
                continue
            f = e0 + (k + 1) % n
            ax, ay, bx, by = px[e], py[e], px[f], py[f]
            _push(nf, ni, heap, si, max(_h(x, y, bx, by, ax, ay, gx, gy), lb), 0.0, x, y, -1, bx, by, ax, ay, v,
                  twin[e], rec)


@jit
def search(off: np.ndarray, px: np.ndarray, py: np.ndarray, vid: np.ndarray, corner: np.ndarray,
           nb: np.ndarray, twin: np.ndarray, dead: np.ndarray, eps: float, max_n: int, land: np.ndarray,
           gb: np.ndarray, goal_mask: np.ndarray, nf: np.ndarray, ni: np.ndarray, heap: np.ndarray, rf: np.ndarray,
           ri: np.ndarray, best: np.ndarray, si: np.ndarray, sf: np.ndarray, max_steps: int) -> int:
    """Expand at most ``max_steps`` nodes (each node popped, or expanded at once, is a step); returns
    the status (also kept in ``si[STATUS]``, with the final node in ``si[FINAL_NODE]`` when FOUND)
    and the steps done as ``status + 4 * steps``. A node's f is g plus the greatest of three lower
    bounds of what is left: the straight way through its interval (``_h``), its root's landmark
    bound (``_bound``; ``land`` with no columns: none), and the root's distance to the interval plus
    a landmark bound of the way on from any point q of it (for the query's ``ACTIVE`` landmarks L,
    |d(L, goal) - d(L, q)| with d(L, q) within [max(d(L, a) - |aq|, d(L, b) - |bq|), min(d(L, a) + |aq|,
    d(L, b) + |bq|)] for the edge's ends a and b, the triangle inequality along the edge; the start's
    own nodes and those of a root on the entering edge's line go without it). Each is at most the
    length of any path through the node, so the first final node popped is still optimal (the third
    is not monotone along a path, which Polyanya's pruning does not need: it compares g, and the heap
    top)."""
    gx, gy, max_length = sf[GOAL_X], sf[GOAL_Y], sf[MAX_LENGTH]
    inf = math.inf
    steps = 0
    cap_nodes, cap_recs = nf.shape[0], rf.shape[0]
    need = 3 * max_n + 2
    cuts = np.empty(4)
    k_land = land.shape[1]
    k2 = 2 * k_land
    a_base = len(gb) - k_land  # (the query's active landmarks: ``end_bounds``)
    n_active = 0
    while n_active < min(ACTIVE, k_land) and gb[a_base + n_active] >= 0.0:
        n_active += 1
    first = si[N_NODES]  # the nodes made by the last expansion: first .. si[N_NODES] - 1
    while True:
        # The last expansion's successors go on the heap, but a single one that would be popped next
        # (less than the heap's top, in the heap's order) is expanded at once: the same expansions
        # in the same order, without its push and pop (intermediate pruning, Cui et al. 2017; about
        # half the expansions on grid levels have one successor).
        node = -1
        last = si[N_NODES]
        if last - first == 1 and ni[first, 2] != FINAL and steps < max_steps and \
                last + need <= cap_nodes and si[N_RECS] + 2 <= cap_recs and \
                (si[HEAP_SIZE] == 0 or _less(nf[first, 0], nf[first, 1], float(first), heap[0, 0], heap[0, 1],
                                             heap[0, 2])):
            if nf[first, 0] > max_length:
                break
            node = first
        else:
            for k in range(first, last):
                _heap_insert(heap, si, nf[k, 0], nf[k, 1], k)
            if si[HEAP_SIZE] == 0:
                break
            if si[N_NODES] + need > cap_nodes or si[N_RECS] + 2 > cap_recs:
                si[STATUS] = NEED_SPACE
                return NEED_SPACE + 4 * steps
            if steps >= max_steps:
                si[STATUS] = RUNNING
                return RUNNING + 4 * steps
            if heap[0, 0] > max_length:
                break
            node = _pop(heap, si)
        first = last
        steps += 1
        g = nf[node, 1]
        x0, y0 = nf[node, 2], nf[node, 3]
        left_x, left_y, right_x, right_y = nf[node, 4], nf[node, 5], nf[node, 6], nf[node, 7]
        root_vid, poly, edge, rec = ni[node, 0], ni[node, 1], ni[node, 2], ni[node, 3]
        if edge == FINAL:
            si[STATUS] = FOUND
            si[FINAL_NODE] = node
            return FOUND + 4 * steps
        if root_vid >= 0 and best[root_vid] + 1e-9 * max(1.0, g) < g:
            continue  # the root has been reached more cheaply since
        here = _record(rf, ri, si, x0, y0, rec, poly, edge)
        if goal_mask[poly]:
            # The goal is in this convex polygon: straight from the root, or turning at an end of the
            # interval. The exact cost goes back on the heap: the first final node popped is optimal.
            bend = 0  # 0 none, 1 left, 2 right
            if abs(_cross(left_x, left_y, right_x, right_y, x0, y0)) <= \
                    10 * eps * _dist(left_x, left_y, right_x, right_y):
                if not _on_segment(x0, y0, left_x, left_y, right_x, right_y, eps * 10):
                    bend = 1 if _dist(x0, y0, left_x, left_y) <= _dist(x0, y0, right_x, right_y) else 2
            elif _cross(x0, y0, right_x, right_y, gx, gy) < 0.0:
                bend = 2
            elif _cross(x0, y0, left_x, left_y, gx, gy) > 0.0:
                bend = 1
            if bend == 0:
                cost = g + _dist(x0, y0, gx, gy)
                bx, by = x0, y0
            else:
                bx, by = (left_x, left_y) if bend == 1 else (right_x, right_y)
                cost = g + _dist(x0, y0, bx, by) + _dist(bx, by, gx, gy)
            _node(nf, ni, si, cost, cost, x0, y0, root_vid, bx, by, inf if bend == 0 else 0.0, 0.0, poly,
                  FINAL, here)
            continue
        e0 = off[poly]
        n = off[poly + 1] - e0
        e_left = e0 + edge
        e_right = e0 + (edge + 1) % n
        # An end of the interval within eps of the edge's vertex is that vertex.
        left_is_v = _dist(left_x, left_y, px[e_left], py[e_left]) <= eps
        if left_is_v:
            left_x, left_y = px[e_left], py[e_left]
        right_is_v = _dist(right_x, right_y, px[e_right], py[e_right]) <= eps
        if right_is_v:
            right_x, right_y = px[e_right], py[e_right]
        lx, ly = left_x - x0, left_y - y0
        rx, ry = right_x - x0, right_y - y0
        if abs(lx * ry - ly * rx) <= 10 * eps * _dist(left_x, left_y, right_x, right_y):
            # The root is on the entering edge's line. Inside the interval it is a vertex of the
            # polygon and sees all of it. Outside, the path runs along the line to the nearer end and
            # can only go on by turning there, when that end is a corner of the polygon.
            if not _on_segment(x0, y0, left_x, left_y, right_x, right_y, eps * 10):
                near_left = _dist(x0, y0, left_x, left_y) <= _dist(x0, y0, right_x, right_y)
                e_near = e_left if near_left else e_right
                if not (left_is_v if near_left else right_is_v) or not corner[e_near]:
                    continue
                nx, ny = (left_x, left_y) if near_left else (right_x, right_y)
                g = g + _dist(x0, y0, nx, ny)
                x0, y0, root_vid = nx, ny, vid[e_near]
                if best[root_vid] + 1e-9 * max(1.0, g) < g:
                    continue
                best[root_vid] = min(best[root_vid], g)
                here = _record(rf, ri, si, x0, y0, here, poly, -1)
            root_lb = sf[START_BOUND] if root_vid < 0 else gb[k2 + root_vid] if k2 else 0.0
            if root_lb < -0.5:
                root_lb = _bound(land, gb, sf, root_vid)
            for k in range(n):
                e = e0 + k
                v = nb[e]
                if k == edge or v < 0:
                    continue
                e2 = e0 + (k + 1) % n
                ax, ay, bx, by = px[e], py[e], px[e2], py[e2]
                _node(nf, ni, si, g + max(_h(x0, y0, bx, by, ax, ay, gx, gy), root_lb), g, x0, y0, root_vid, bx, by,
                      ax, ay, v, twin[e], here)
            continue
        left_corner = left_is_v and corner[e_left]
        right_corner = right_is_v and corner[e_right]
        g_left = g + _dist(x0, y0, left_x, left_y) if left_corner else 0.0
        g_right = g + _dist(x0, y0, right_x, right_y) if right_corner else 0.0
        key_left, key_right = vid[e_left], vid[e_right]
        if left_corner:
            known = best[key_left]
            if known + 1e-9 * max(1.0, g_left) < g_left:
                left_corner = False
            elif g_left < known:
                best[key_left] = g_left
        if right_corner:
            known = best[key_right]
            if known + 1e-9 * max(1.0, g_right) < g_right:
                right_corner = False
            elif g_right < known:
                best[key_right] = g_right
        # (each vertex's bound is computed once a query and kept in ``gb``: read here, so that the
        # call, and its reference counting of three arrays, is paid once a vertex, not once a use)
        root_lb = sf[START_BOUND] if root_vid < 0 else gb[k2 + root_vid] if k2 else 0.0
        if root_lb < -0.5:
            root_lb = _bound(land, gb, sf, root_vid)
        left_lb = right_lb = 0.0
        if left_corner and k2:
            left_lb = gb[k2 + key_left]
            if left_lb < -0.5:
                left_lb = _bound(land, gb, sf, key_left)
        if right_corner and k2:
            right_lb = gb[k2 + key_right]
            if right_lb < -0.5:
                right_lb = _bound(land, gb, sf, key_right)
        # Each vertex's side of the two rays, once: > 0 left of root->right (inside), < 0 right of it;
        # < 0 right of root->left (inside), > 0 left of it. The open edges counter-clockwise from the
        # entering one.
        for step_k in range(1, n):
            k = (edge + step_k) % n
            e = e0 + k
            v = nb[e]
            if v < 0 or (dead[v] and not goal_mask[v]):
                continue  # a wall, or a polygon the search could only leave the way it came
            e2 = e0 + (k + 1) % n
            pax, pay, pbx, pby = px[e], py[e], px[e2], py[e2]
            ra = rx * (pay - y0) - ry * (pax - x0)
            rb = rx * (pby - y0) - ry * (pbx - x0)
            la = lx * (pay - y0) - ly * (pax - x0)
            lb = lx * (pby - y0) - ly * (pbx - x0)
            whole = ra >= 0.0 and rb >= 0.0 and la <= 0.0 and lb <= 0.0  # all of the edge is seen
            cuts[0] = 0.0
            cuts[1] = 1.0
            m = 2
            if not whole:
                if (not right_corner and ra <= 0.0 and rb <= 0.0 and (ra < 0.0 or rb < 0.0)) or \
                        (not left_corner and la >= 0.0 and lb >= 0.0 and (la > 0.0 or lb > 0.0)):
                    continue  # beside the cone, with no corner to turn at
                if (ra < 0.0 < rb) or (rb < 0.0 < ra):
                    cuts[m] = ra / (ra - rb)
                    m += 1
                if (la < 0.0 < lb) or (lb < 0.0 < la):
                    cuts[m] = la / (la - lb)
                    m += 1
                _sort_few(cuts, m)
            # The edge's ends' landmark distances bound those of its points (see below).
            va, vb = vid[e], vid[e2]
            edge_ok = n_active > 0
            ab = _dist(pax, pay, pbx, pby) if edge_ok else 0.0
            for j in range(m - 1):
                t0, t1 = cuts[j], cuts[j + 1]
                if not whole and t1 - t0 <= 1e-12:
                    continue
                if t0 == 0.0:
                    p0x, p0y = pax, pay
                else:
                    p0x, p0y = pax + (pbx - pax) * t0, pay + (pby - pay) * t0
                if t1 == 1.0:
                    p1x, p1y = pbx, pby
                else:
                    p1x, p1y = pax + (pbx - pax) * t1, pay + (pby - pay) * t1
                if not whole and _dist(p0x, p0y, p1x, p1y) <= eps:
                    continue
                # Seen from the root, a successor's left end is toward b, its right toward a; a part
                # beside the cone is rooted at the corner on its side.
                sx, sy, sg, svid, slb = x0, y0, g, root_vid, root_lb
                if not whole:
                    tm = (t0 + t1) / 2.0
                    if ra + (rb - ra) * tm < 0.0:
                        if not right_corner:
                            continue
                        sx, sy, sg, svid, slb = right_x, right_y, g_right, key_right, right_lb
                    elif la + (lb - la) * tm > 0.0:
                        if not left_corner:
                            continue
                        sx, sy, sg, svid, slb = left_x, left_y, g_left, key_left, left_lb
                rest = max(_h(sx, sy, p1x, p1y, p0x, p0y, gx, gy), slb)
                if edge_ok:
                    # A path through this part goes from its root to a point q of it, then on to the
                    # goal: at least the root's distance to the part plus a bound of d(q, goal),
                    # |d(L, goal) - d(L, q)| with d(L, q) within what the edge's ends allow.
                    ap1, bp0 = t1 * ab, (1.0 - t0) * ab
                    eb = 0.0
                    for a in range(n_active):
                        jl = int(gb[a_base + a])
                        da, db = land[va, jl], land[vb, jl]
                        if not (abs(da) < inf and abs(db) < inf):
                            continue  # (an end where regions touch at a point, NaN, or not reached)
                        lo_q = max(da - ap1, db - bp0, (da + db - ab) / 2.0)
                        hi_q = min(da + ap1, db + bp0, (da + db + ab) / 2.0)
                        eb = max(eb, gb[jl] - hi_q, lo_q - gb[k_land + jl])
                    eb -= 1e-9 * (1.0 + eb)
                    rest = max(rest, _seg_dist(sx, sy, p0x, p0y, p1x, p1y) + eb)
                _node(nf, ni, si, sg + rest, sg, sx, sy, svid, p1x, p1y, p0x, p0y, v, twin[e], here)
    si[STATUS] = NO_ROUTE
    return NO_ROUTE + 4 * steps


@jit
def read_back(nf: np.ndarray, ni: np.ndarray, rf: np.ndarray, ri: np.ndarray, si: np.ndarray, sf: np.ndarray,
              out_xy: np.ndarray, out_polys: np.ndarray, out_entries: np.ndarray) -> tuple[int, int, int]:
    """The found path, goal first: its turning points into ``out_xy``, the polygons passed into
    ``out_polys``, and each (polygon, edge) it was entered by into ``out_entries``; the three counts.
    Each output has room for ``si[N_RECS] + 2`` rows."""
    node = si[FINAL_NODE]
    out_xy[0, 0], out_xy[0, 1] = sf[GOAL_X], sf[GOAL_Y]
    n_pts = 1
    if nf[node, 6] == 0.0:  # a bend before the goal (the final node's "right x" marks it)
        out_xy[1, 0], out_xy[1, 1] = nf[node, 4], nf[node, 5]
        n_pts = 2
    n_polys = 0
    n_entries = 0
    rec = ni[node, 3]
    while rec >= 0:
        x, y = rf[rec, 0], rf[rec, 1]
        if out_xy[n_pts - 1, 0] != x or out_xy[n_pts - 1, 1] != y:
            out_xy[n_pts, 0], out_xy[n_pts, 1] = x, y
            n_pts += 1
        poly, edge = ri[rec, 1], ri[rec, 2]
        if n_polys == 0 or out_polys[n_polys - 1] != poly:
            out_polys[n_polys] = poly
            n_polys += 1
        if edge >= 0:
            out_entries[n_entries, 0] = poly
            out_entries[n_entries, 1] = edge
            n_entries += 1
        rec = ri[rec, 0]
    return n_pts, n_polys, n_entries


@jit
def node_distances(off: np.ndarray, px: np.ndarray, py: np.ndarray, nf: np.ndarray, ni: np.ndarray, si: np.ndarray,
                   sf: np.ndarray, starts: np.ndarray, n_starts: int, out: np.ndarray) -> None:
    """After a search with no goal run until its heap is empty (``landmark_distances``): per edge
    slot, the shortest distance from the start to the slot's vertex by paths whose last leg is in
    the slot's polygon, into ``out`` (filled with inf before; inf where none reaches). The vertices of
    the polygons holding the start are seen straight; a vertex of any other is reached through a
    node's interval into the polygon (convex: the way through the interval, ``_h``, is a path), and
    the least of these over every node is the shortest (the nodes of an exhaustive Polyanya cover
    every point of every polygon, as they cover a goal's)."""
    x, y = sf[START_X], sf[START_Y]
    for i in range(n_starts):
        p = starts[i]
        for e in range(off[p], off[p + 1]):
            d = _dist(x, y, px[e], py[e])
            if d < out[e]:
                out[e] = d
    for node in range(si[N_NODES]):
        if ni[node, 2] == FINAL:
            continue
        g = nf[node, 1]
        x0, y0 = nf[node, 2], nf[node, 3]
        lx, ly, rx, ry = nf[node, 4], nf[node, 5], nf[node, 6], nf[node, 7]
        p = ni[node, 1]
        for e in range(off[p], off[p + 1]):
            d = g + _h(x0, y0, lx, ly, rx, ry, px[e], py[e])
            if d < out[e]:
                out[e] = d


@jit
def _contains(off: np.ndarray, px: np.ndarray, py: np.ndarray, poly: int, x: float, y: float, eps: float) -> bool:
    e0 = off[poly]
    n = off[poly + 1] - e0
    for k in range(n):
        a, b = e0 + k, e0 + (k + 1) % n
        if _cross(px[a], py[a], px[b], py[b], x, y) < -eps:
            return False
    return True


WALL, UNSURE = -1, -2
"""What ``walk`` says instead of a count: the segment leaves through a wall, or it cannot tell
(it passes through a vertex into a polygon that only touches it: the exact search decides)."""


@jit
def walk(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, poly: int, x0: float, y0: float,
         x1: float, y1: float, out: np.ndarray) -> int:
    """The polygons the segment (x0, y0) -> (x1, y1) runs through from ``poly``, into ``out``: a
    ray walk (each convex polygon left where the ray's exit parameter is least, Cyrus-Beck) through
    the edges' neighbours. Returns the count, ``WALL`` or ``UNSURE``."""
    dx, dy = x1 - x0, y1 - y0
    length = _hypot(dx, dy)
    near = 1e-9 * max(1.0, length)
    out[0] = poly
    count = 1
    t = 0.0
    for _ in range(len(off) + 2):
        e0 = off[poly]
        n = off[poly + 1] - e0
        if _contains(off, px, py, poly, x1, y1, 1e-7):
            return count
        t_exit = math.inf
        e_exit = -1
        for k in range(n):
            a, b = e0 + k, e0 + (k + 1) % n
            ex, ey = px[b] - px[a], py[b] - py[a]
            # Inside is left of each edge: f(t) = cross(edge, p + t d - a) >= 0. The ray leaves through
            # an edge where f decreases, at t = f(0) / -cross(edge, d).
            denom = ex * dy - ey * dx
            if denom < -1e-10 * _hypot(ex, ey) * length:
                te = _cross(px[a], py[a], px[b], py[b], x0, y0) / -denom
                if te < t_exit:
                    t_exit, e_exit = te, a
        if e_exit < 0 or t_exit < t - 1e-9 or t_exit > 1.0 + 1e-9:
            return UNSURE
        xx, yy = x0 + dx * t_exit, y0 + dy * t_exit
        # Collinear edges (a side split at its neighbours' vertices) leave at the same parameter:
        # the exit is through the one whose span holds the exit point.
        e_exit = -1
        for k in range(n):
            a, b = e0 + k, e0 + (k + 1) % n
            ex, ey = px[b] - px[a], py[b] - py[a]
            denom = ex * dy - ey * dx
            if denom < -1e-10 * _hypot(ex, ey) * length:
                te = _cross(px[a], py[a], px[b], py[b], x0, y0) / -denom
                if abs(te - t_exit) <= 1e-12 * max(1.0, abs(t_exit)):
                    s = ((xx - px[a]) * ex + (yy - py[a]) * ey) / (ex * ex + ey * ey)
                    if 0.0 <= s <= 1.0:
                        e_exit = a
                        break
        if e_exit < 0:
            return UNSURE
        k_exit = e_exit - e0
        b = e0 + (k_exit + 1) % n
        at_a = _dist(xx, yy, px[e_exit], py[e_exit]) <= near
        if at_a or _dist(xx, yy, px[b], py[b]) <= near:
            # Through a vertex: next is the polygon across one of the two edges that meet there which
            # holds the point just beyond; any other (one that only touches the vertex) is the exact
            # search's to decide.
            other = e0 + (k_exit + n - 1) % n if at_a else b
            tb = min(1.0, t_exit + 1e-6 / max(length, 1e-12))
            bx, by = x0 + dx * tb, y0 + dy * tb
            nxt = -1
            for cand in (nb[e_exit], nb[other]):
                if cand >= 0 and cand != poly and _contains(off, px, py, cand, bx, by, 1e-6):
                    nxt = cand
                    break
            if nxt < 0:
                return UNSURE
        else:
            nxt = nb[e_exit]
            if nxt < 0:
                return WALL
        if count >= len(out):
            return UNSURE
        poly = nxt
        out[count] = poly
        count += 1
        t = t_exit
    return UNSURE


# -- whole queries in one call (the runtime's path jobs) ----------------------------------------------

NEW = 4
"""``si[STATUS]`` of a query not begun (``query`` locates the fans and seeds the heap first)."""
N_STARTS, N_GOALS = 5, 6
"""More ints of a query's ``si`` (8 long): how many polygons hold the start and the goal."""


@jit
def grid_at(xs: np.ndarray, ys: np.ndarray, owner: np.ndarray, x: float, y: float, tol: float,
            out: np.ndarray) -> int:
    """``Level.polygons_at`` on a grid level, into ``out`` (sorted, at most 4): the cells whose
    borders (``xs``, ``ys``, widened by ``tol``) hold the point, by the polygon that owns each."""
    c0 = np.searchsorted(xs, x + tol, side="right") - 1
    c1 = np.searchsorted(xs, x - tol, side="left") - 1
    r0 = np.searchsorted(ys, y + tol, side="right") - 1
    r1 = np.searchsorted(ys, y - tol, side="left") - 1
    count = 0
    for r in (r0, r1):
        for c in (c0, c1):
            if 0 <= r < owner.shape[0] and 0 <= c < owner.shape[1]:
                v = owner[r, c]
                if v < 0:
                    continue
                if not _holds(out, count, v):
                    out[count] = v
                    count += 1
    _sort_few(out, count)
    return count


@jit
def _drop_collinear(xy: np.ndarray, n: int, eps: float) -> int:
    """``search.drop_collinear`` in place on the first ``n`` rows of ``xy``; the rows kept."""
    m = 0
    for i in range(n):
        x, y = xy[i, 0], xy[i, 1]
        if m > 0 and _dist(xy[m - 1, 0], xy[m - 1, 1], x, y) < 1e-12:
            continue
        while m >= 2:
            ax, ay, bx, by = xy[m - 2, 0], xy[m - 2, 1], xy[m - 1, 0], xy[m - 1, 1]
            scale = max(_dist(ax, ay, bx, by), _dist(bx, by, x, y), 1e-12)
            if abs((bx - ax) * (y - ay) - (by - ay) * (x - ax)) <= eps * scale * scale and \
                    (bx - ax) * (x - bx) + (by - ay) * (y - by) >= 0:
                m -= 1
            else:
                break
        xy[m, 0], xy[m, 1] = x, y
        m += 1
    return m


@jit
def query(off: np.ndarray, px: np.ndarray, py: np.ndarray, vid: np.ndarray, corner: np.ndarray,
          nb: np.ndarray, twin: np.ndarray, dead: np.ndarray, eps: float, max_n: int, land: np.ndarray,
          sland: np.ndarray, cover: np.ndarray, cover_off: np.ndarray, gb: np.ndarray, goal_mask: np.ndarray,
          nf: np.ndarray, ni: np.ndarray, heap: np.ndarray, rf: np.ndarray, ri: np.ndarray, best: np.ndarray,
          si: np.ndarray, sf: np.ndarray, start_poly: int, goal_poly: int, starts: np.ndarray, goals: np.ndarray,
          max_steps: int, out_xy: np.ndarray, out_polys: np.ndarray, out_entries: np.ndarray,
          counts: np.ndarray) -> int:
    """One whole query, resumable: the first call finds the polygons holding each end (``fan``),
    the landmark bounds (``end_bounds``) and seeds the search (``start``); each call then expands
    at most ``max_steps`` nodes
    (``search``) and, once the goal is reached, reads the path back start first into ``out_xy``
    (collinear points dropped), ``out_polys`` and the edge slot each polygon was entered by in
    ``out_entries[:, 0]`` (their counts into ``counts``),
    leaving ``goal_mask`` clear again. Returns what ``search`` returns (``status + 4 * steps``); the
    ends in ``sf`` and ``si[STATUS] == NEW`` before the first call. Outputs have room for
    ``len(rf) + 2`` rows; NEED_SPACE: grow the search arrays and the outputs, and call again."""
    if si[STATUS] == NEW:
        ns = fan(off, px, py, nb, eps, start_poly, sf[START_X], sf[START_Y], starts)
        ng = fan(off, px, py, nb, eps, goal_poly, sf[GOAL_X], sf[GOAL_Y], goals)
        si[N_STARTS], si[N_GOALS] = ns, ng
        for i in range(ns):
            for j in range(ng):
                if starts[i] == goals[j]:  # both ends in one polygon: the straight line
                    out_xy[0, 0], out_xy[0, 1] = sf[START_X], sf[START_Y]
                    out_xy[1, 0], out_xy[1, 1] = sf[GOAL_X], sf[GOAL_Y]
                    n_pts = 2 if (sf[START_X] != sf[GOAL_X] or sf[START_Y] != sf[GOAL_Y]) else 1
                    counts[0] = _drop_collinear(out_xy, n_pts, 1e-9)
                    out_polys[0] = starts[i]
                    counts[1], counts[2] = 1, 0
                    si[STATUS] = FOUND
                    return FOUND
        for j in range(ng):
            goal_mask[goals[j]] = True
        si[STATUS] = RUNNING
        end_bounds(off, px, py, nb, sland, cover, cover_off, gb, starts, ns, goals, ng, sf)
        start(off, px, py, nb, twin, starts, ns, nf, ni, heap, rf, ri, si, sf)
    out = search(off, px, py, vid, corner, nb, twin, dead, eps, max_n, land, gb, goal_mask, nf, ni, heap, rf, ri,
                 best, si, sf, max_steps)
    status = out % 4
    if status == FOUND or status == NO_ROUTE:
        for j in range(si[N_GOALS]):
            goal_mask[goals[j]] = False
    if status == FOUND:
        n_pts, n_polys, n_entries = read_back(nf, ni, rf, ri, si, sf, out_xy, out_polys, out_entries)
        for i in range(n_pts // 2):  # start first
            a, b = out_xy[i, 0], out_xy[i, 1]
            out_xy[i, 0], out_xy[i, 1] = out_xy[n_pts - 1 - i, 0], out_xy[n_pts - 1 - i, 1]
            out_xy[n_pts - 1 - i, 0], out_xy[n_pts - 1 - i, 1] = a, b
        out_xy[0, 0], out_xy[0, 1] = sf[START_X], sf[START_Y]
        out_xy[n_pts - 1, 0], out_xy[n_pts - 1, 1] = sf[GOAL_X], sf[GOAL_Y]
        for i in range(n_polys // 2):
            t = out_polys[i]
            out_polys[i] = out_polys[n_polys - 1 - i]
            out_polys[n_polys - 1 - i] = t
        for i in range((n_entries + 1) // 2):  # start first, as edge slots (off[polygon] + edge)
            j = n_entries - 1 - i
            a0 = off[out_entries[i, 0]] + out_entries[i, 1]
            out_entries[i, 0] = off[out_entries[j, 0]] + out_entries[j, 1]
            out_entries[j, 0] = a0
        counts[0] = _drop_collinear(out_xy, n_pts, 1e-9)
        counts[1], counts[2] = n_polys, n_entries
    return out


BATCH_CURSOR, BATCH_COUNT, BATCH_HELD = 0, 1, 2
"""Ints of a batch's state (``query_batch``): the query being answered, how many there are, and
whether the search arrays hold it (0 no, 1 searching, 2 found and not yet copied out)."""
NEED_OUTPUT = 4
"""``query_batch``'s answer when its output arrays are full (grow them and call again); its answers
are ``code + 8 * expansions``."""


@jit
def query_batch(off: np.ndarray, px: np.ndarray, py: np.ndarray, vid: np.ndarray, corner: np.ndarray,
                nb: np.ndarray, twin: np.ndarray, dead: np.ndarray, eps: float, max_n: int, land: np.ndarray,
                sland: np.ndarray, cover: np.ndarray, cover_off: np.ndarray, gb: np.ndarray, goal_mask: np.ndarray,
                nf: np.ndarray, ni: np.ndarray, heap: np.ndarray, rf: np.ndarray, ri: np.ndarray, best: np.ndarray,
                si: np.ndarray, sf: np.ndarray, starts: np.ndarray, goals: np.ndarray, xy: np.ndarray,
                polys: np.ndarray, entries: np.ndarray, counts: np.ndarray, ends: np.ndarray, end_polys: np.ndarray,
                status: np.ndarray, steps: np.ndarray, out_xy: np.ndarray, out_polys: np.ndarray,
                out_entries: np.ndarray, offsets: np.ndarray, bi: np.ndarray, max_steps: int) -> int:
    """Many queries (``query``) answered one after the other in one call, sharing one set of search
    arrays, with at most ``max_steps`` expansions in all (the last query begun may stop part-way and
    go on at the next call, as ``query`` does). Query ``q`` goes from ``ends[q, :2]`` (in polygon
    ``end_polys[q, 0]``) to ``ends[q, 2:]`` (``end_polys[q, 1]``); when it ends, ``status[q]`` is FOUND
    or NO_ROUTE (NEW before), ``steps[q]`` its expansions, and a path found is appended to the outputs:
    its points to ``out_xy``, its polygons to ``out_polys``, the edge slots it entered them by to
    ``out_entries``, their ends in ``offsets[q + 1]`` (points, polygons, entries; ``offsets[0]`` zeros).
    Returns RUNNING (queries remain: call again), FOUND (all answered), NEED_SPACE (grow the search
    arrays and their outputs, ``xy``, ``polys``, ``entries``) or NEED_OUTPUT (grow ``out_*``), each
    plus 8 * the expansions done."""
    total = 0
    while bi[BATCH_CURSOR] < bi[BATCH_COUNT]:
        q = bi[BATCH_CURSOR]
        if bi[BATCH_HELD] == 0:
            if total >= max_steps:
                return RUNNING + 8 * total
            best[:] = math.inf
            si[:] = 0
            si[STATUS] = NEW
            sf[START_X], sf[START_Y], sf[GOAL_X], sf[GOAL_Y] = ends[q, 0], ends[q, 1], ends[q, 2], ends[q, 3]
            sf[MAX_LENGTH] = math.inf
            bi[BATCH_HELD] = 1
        if bi[BATCH_HELD] == 1:
            out = query(off, px, py, vid, corner, nb, twin, dead, eps, max_n, land, sland, cover, cover_off, gb,
                        goal_mask, nf, ni, heap, rf, ri, best, si, sf, end_polys[q, 0], end_polys[q, 1], starts,
                        goals, max_steps - total, xy, polys, entries, counts)
            state, done = out % 4, out // 4
            total += done
            steps[q] += done
            if state == NEED_SPACE:
                return NEED_SPACE + 8 * total
            if state == RUNNING:
                return RUNNING + 8 * total
            if state == NO_ROUTE:
                status[q] = NO_ROUTE
                offsets[q + 1, 0], offsets[q + 1, 1], offsets[q + 1, 2] = offsets[q, 0], offsets[q, 1], offsets[q, 2]
                bi[BATCH_HELD] = 0
                bi[BATCH_CURSOR] = q + 1
                continue
            bi[BATCH_HELD] = 2
        n_pts, n_polys, n_entries = counts[0], counts[1], counts[2]
        o_pts, o_polys, o_entries = offsets[q, 0], offsets[q, 1], offsets[q, 2]
        if o_pts + n_pts > len(out_xy) or o_polys + n_polys > len(out_polys) or \
                o_entries + n_entries > len(out_entries):
            return NEED_OUTPUT + 8 * total
        out_xy[o_pts:o_pts + n_pts] = xy[:n_pts]
        out_polys[o_polys:o_polys + n_polys] = polys[:n_polys]
        out_entries[o_entries:o_entries + n_entries] = entries[:n_entries, 0]
        offsets[q + 1, 0], offsets[q + 1, 1] = o_pts + n_pts, o_polys + n_polys
        offsets[q + 1, 2] = o_entries + n_entries
        status[q] = FOUND
        bi[BATCH_HELD] = 0
        bi[BATCH_CURSOR] = q + 1
    return FOUND + 8 * total


@jit
def segment_polys(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, xs: np.ndarray, ys: np.ndarray,
                  owner: np.ndarray, tol: float, start_poly: int, x0: float, y0: float, x1: float, y1: float,
                  out: np.ndarray, at: np.ndarray) -> int:
    """``process.walk_polys``'s ray walks on a grid level: from ``start_poly`` (or, when it is -1,
    from each polygon holding the start in turn, ``grid_at``) the polygons the segment runs through
    (the count, into ``out``), else ``WALL`` when every walk hits a wall, else ``UNSURE``."""
    if start_poly >= 0:
        at[0] = start_poly
        n = 1
    else:
        n = grid_at(xs, ys, owner, x0, y0, tol, at)
    unsure = False
    for i in range(n):
        count = walk(off, px, py, nb, at[i], x0, y0, x1, y1, out)
        if count > 0:
            return count
        if count == UNSURE:
            unsure = True
    return UNSURE if unsure else WALL


@jit
def corridor_polys(off: np.ndarray, px: np.ndarray, py: np.ndarray, nb: np.ndarray, xs: np.ndarray,
                   ys: np.ndarray, owner: np.ndarray, tol: float, xy: np.ndarray, n: int, out: np.ndarray,
                   buffer: np.ndarray, at: np.ndarray) -> int:
    """The polygons the polyline ``xy[:n]`` runs through, consecutive repeats merged (``process``'s
    corridor of a processed path; a segment through a wall adds none): the count into ``out``, or
    ``UNSURE`` when a segment's walk cannot tell (the caller then asks the exact search), or -3 when
    ``out`` is full."""
    m = 0
    for k in range(n - 1):
        count = segment_polys(off, px, py, nb, xs, ys, owner, tol, -1, xy[k, 0], xy[k, 1], xy[k + 1, 0],
                              xy[k + 1, 1], buffer, at)
        if count == UNSURE:
            return UNSURE
        for i in range(max(count, 0)):
            v = buffer[i]
            if m == 0 or out[m - 1] != v:
                if m >= len(out):
                    return -3
                out[m] = v
                m += 1
    return m

