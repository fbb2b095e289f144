"""A level's walls and how much room they leave at a path's corners (plain geometry over ``Level``).

``walls(level)``: the polygon edges (or their parts) that no portal covers; ``wall_heights(level)``:
the floor's height at each one's ends (a navmesh with floors over floors: a wall bounds its own floor
only). ``corner_room``: per path point, how far inside its corner a disc's centre may stray from the
path and stay clear of them (``toolkit.routing`` gives it to the planner; ``toolkit.quality.clearance``
judges with the walls).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .level import Level

Point = tuple[float, float]


def segment_distances(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(F, S) distances of F points to S segments a -> b."""
    d = b - a
    l2 = np.maximum((d * d).sum(axis=1), 1e-18)
    rel = xy[:, None, :] - a[None, :, :]
    t = np.clip((rel * d[None, :, :]).sum(axis=2) / l2[None, :], 0.0, 1.0)
    nearest = a[None, :, :] + t[:, :, None] * d[None, :, :]
    return np.sqrt(((xy[:, None, :] - nearest) ** 2).sum(axis=2))


FLOOR_GAP_M = 1.0
"""A wall bounds the floor of a point whose height lies within this of the wall's heights (its ends'
range, widened by this): half of Recast's default agent height (2 m), the least gap between two
floors a character stands on, one over the other."""


def walls(level: Level) -> np.ndarray:
    """(W, 2, 2) wall segments: the parts of polygon edges that no portal covers."""
    return _walls3(level)[:, :, :2]


def wall_heights(level: Level) -> np.ndarray:
    """(W, 2) the height of the floor at each end of ``walls(level)``'s segments, in the same order."""
    return _walls3(level)[:, :, 2]


def _walls3(level: Level) -> np.ndarray:
    """(W, 2, 3) wall segments with their heights (plan x, plan y, height), cached on the level."""
    cached = level.__dict__.get("_walls3")
    if cached is not None and cached[0] == len(level.polys):
        return cached[1]  # type: ignore[no-any-return]
    out: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
    vl = level.verts
    for pi, idx in enumerate(level.polys):
        pts = level.polygon(pi)
        hs = [float(vl[v][2]) for v in idx]
        portals = level.portals[pi] if pi < len(level.portals) else []
        n = len(idx)
        for k in range(n):
            p, q = pts[k], pts[(k + 1) % n]
            hp, hq = hs[k], hs[(k + 1) % n]
            dx, dy = q[0] - p[0], q[1] - p[1]
            length = math.hypot(dx, dy)
            if length < 1e-12:
                continue
            covered: list[tuple[float, float]] = []
            for portal in portals:
                ts = []
                for e in (portal.left, portal.right):
                    t = ((e[0] - p[0]) * dx + (e[1] - p[1]) * dy) / (length * length)
                    off = abs((e[0] - p[0]) * dy - (e[1] - p[1]) * dx) / length
                    ts.append((t, off))
                if all(off < 1e-6 * max(1.0, length) for _t, off in ts):
                    lo, hi = sorted((ts[0][0], ts[1][0]))
                    if hi > 1e-9 and lo < 1 - 1e-9:
                        covered.append((max(lo, 0.0), min(hi, 1.0)))
            covered.sort()
            at = 0.0

            def at_t(t: float, p: Point = p, dx: float = dx, dy: float = dy, hp: float = hp, hq: float = hq,
                     ) -> tuple[float, float, float]:
                return (p[0] + dx * t, p[1] + dy * t, hp + (hq - hp) * t)

            for lo, hi in covered:
                if lo > at + 1e-9:
                    out.append((at_t(at), at_t(lo)))
                at = max(at, hi)
            if at < 1 - 1e-9:
                out.append((at_t(at), (q[0], q[1], hq)))
    arr = np.asarray(out, dtype=np.float64).reshape(-1, 2, 3)
    level.__dict__["_walls3"] = (len(level.polys), arr)
    return arr


def _segments_apart(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(S, W) distances between segments p -> q (S, 2) and segments a -> b (W, 2) (0 where they cross)."""
    ends = np.minimum(np.minimum(segment_distances(p, a, b), segment_distances(q, a, b)),
                      np.minimum(segment_distances(a, p, q), segment_distances(b, p, q)).T)

    def side(o: np.ndarray, d: np.ndarray, x: np.ndarray) -> np.ndarray:
        return d[..., 0] * (x[..., 1] - o[..., 1]) - d[..., 1] * (x[..., 0] - o[..., 0])

    d = (q - p)[:, None, :]
    e = (b - a)[None, :, :]
    pp, qq, aa, bb = p[:, None, :], q[:, None, :], a[None, :, :], b[None, :, :]
    crosses = (side(pp, d, aa) * side(pp, d, bb) < 0) & (side(aa, e, pp) * side(aa, e, qq) < 0)
    return np.where(crosses, 0.0, ends)


PAIRS_PER_BLOCK = 262_144
"""Segment-wall pairs measured at once by ``corner_room`` (bounded memory on large levels)."""


def corner_room(walls: np.ndarray, points: Sequence[Point], radius: float, span: float,
                heights: Sequence[float] | None = None, wall_height: np.ndarray | None = None) -> list[float]:
    """Per path point, how far inside its corner the character's centre may stray from the path
    (metres) with its disc of ``radius`` still clear of every wall: the least distance from the path
    within ``span`` of the corner (on either segment) to a wall, less the radius (never below 0).
    A point within that of the path there is at least ``radius`` from every wall. The ends get inf
    (no corner); so does a level with no walls. All corners' pieces of path are measured against
    all walls at once (in blocks of ``PAIRS_PER_BLOCK`` pairs). With ``heights`` (per point) and
    ``wall_height`` (``wall_heights``, per wall), a corner is measured only against the walls of its
    own floor (``FLOOR_GAP_M``): on a navmesh with floors over floors, a bridge's edge above a corner
    leaves it all its room."""
    pts = [np.asarray(p, dtype=np.float64) for p in points]
    out = [math.inf] * len(pts)
    if not len(walls) or len(pts) < 3:
        return out
    a, b = walls[:, 0], walls[:, 1]
    starts, ends = [], []
    for k in range(1, len(pts) - 1):
        v = pts[k]
        for other in (pts[k - 1], pts[k + 1]):
            d = other - v
            length = float(np.hypot(*d))
            starts.append(v)
            ends.append(v + d * (min(span, length) / length) if length > 1e-12 else v)
    p, q = np.array(starts), np.array(ends)
    block = max(1, PAIRS_PER_BLOCK // len(walls))
    if heights is not None and wall_height is not None:
        h = np.repeat(np.asarray(heights, dtype=np.float64)[1:-1], 2)  # per piece: its corner's height
        lo, hi = wall_height.min(axis=1) - FLOOR_GAP_M, wall_height.max(axis=1) + FLOOR_GAP_M
        other = (h[:, None] < lo[None, :]) | (h[:, None] > hi[None, :])  # (pieces, W): another floor's wall
        nearest = np.concatenate([np.where(other[i:i + block], np.inf,
                                           _segments_apart(p[i:i + block], q[i:i + block], a, b)).min(axis=1)
                                  for i in range(0, len(p), block)])
    else:
        nearest = np.concatenate([_segments_apart(p[i:i + block], q[i:i + block], a, b).min(axis=1)
                                  for i in range(0, len(p), block)])
    for k in range(1, len(pts) - 1):
        best = min(float(nearest[2 * (k - 1)]), float(nearest[2 * (k - 1) + 1]))
        out[k] = max(best - radius, 0.0) if math.isfinite(best) else math.inf
    return out


__all__ = ["FLOOR_GAP_M", "corner_room", "segment_distances", "wall_heights", "walls"]
