"""The walkable area a scenario is judged against, and how far a disc pokes out of it.

``penetration(xy, radius)`` gives, per position, how far the character's disc of ``radius`` reaches
outside the walkable area (<= 0 when it is wholly inside). On a level the walls are the polygon edges
that no portal covers; a centre inside the walkable area pokes out by ``radius - distance to the
nearest wall``, a centre outside by ``radius + that distance``. Synthetic corpora lie on open ground:
their area is a hallway, every point within ``half_width`` of the path polyline.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..navigation.level import Level

Point = tuple[float, float]


def _segment_distances(xy: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(F, S) distances of F points to S segments a -> b."""
    d = b - a
    l2 = np.maximum((d * d).sum(axis=1), 1e-18)
    rel = xy[:, None, :] - a[None, :, :]
    t = np.clip((rel * d[None, :, :]).sum(axis=2) / l2[None, :], 0.0, 1.0)
    nearest = a[None, :, :] + t[:, :, None] * d[None, :, :]
    return np.sqrt(((xy[:, None, :] - nearest) ** 2).sum(axis=2))


class Hallway:
    """Every point within ``half_width`` of the polyline ``points``."""

    def __init__(self, points: Sequence[Point], half_width: float) -> None:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self.a, self.b = pts[:-1], pts[1:]
        self.half_width = half_width

    def penetration(self, xy: np.ndarray, radius: float) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not len(xy):
            return np.zeros(0)
        return _segment_distances(xy, self.a, self.b).min(axis=1) + radius - self.half_width


def walls(level: Level) -> np.ndarray:
    """(W, 2, 2) wall segments: the parts of polygon edges that no portal covers."""
    out: list[tuple[Point, Point]] = []
    for pi, idx in enumerate(level.polys):
        pts = level.polygon(pi)
        portals = level.portals[pi] if pi < len(level.portals) else []
        n = len(idx)
        for k in range(n):
            p, q = pts[k], pts[(k + 1) % n]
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
            for lo, hi in covered:
                if lo > at + 1e-9:
                    out.append(((p[0] + dx * at, p[1] + dy * at), (p[0] + dx * lo, p[1] + dy * lo)))
                at = max(at, hi)
            if at < 1 - 1e-9:
                out.append(((p[0] + dx * at, p[1] + dy * at), q))
    return np.asarray(out, dtype=np.float64).reshape(-1, 2, 2)


def _segments_apart(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances between one segment p -> q and many segments a -> b (0 where they cross)."""
    ends = np.minimum(_segment_distances(np.array([p, q]), a, b).min(axis=0),
                      np.minimum(_segment_distances(a, p[None, :], q[None, :])[:, 0],
                                 _segment_distances(b, p[None, :], q[None, :])[:, 0]))

    def side(o: np.ndarray, d: np.ndarray, x: np.ndarray) -> np.ndarray:
        return d[..., 0] * (x[..., 1] - o[..., 1]) - d[..., 1] * (x[..., 0] - o[..., 0])

    d = q - p
    e = b - a
    crosses = (side(p, d, a) * side(p, d, b) < 0) & (side(a, e, p) * side(a, e, q) < 0)
    return np.where(crosses, 0.0, ends)


def corner_room(walls: np.ndarray, points: Sequence[Point], radius: float, span: float) -> list[float]:
    """Per path point, how far inside its corner the character's centre may stray from the path
    (metres) with its disc of ``radius`` still clear of every wall: the least distance from the path
    within ``span`` of the corner (on either segment) to a wall, less the radius (never below 0).
    A point within that of the path there is at least ``radius`` from every wall. The ends get inf
    (no corner); so does a level with no walls."""
    pts = [np.asarray(p, dtype=np.float64) for p in points]
    out = [math.inf] * len(pts)
    if not len(walls):
        return out
    a, b = walls[:, 0], walls[:, 1]
    for k in range(1, len(pts) - 1):
        v = pts[k]
        best = math.inf
        for other in (pts[k - 1], pts[k + 1]):
            d = other - v
            length = float(np.hypot(*d))
            end = v + d * (min(span, length) / length) if length > 1e-12 else v
            best = min(best, float(_segments_apart(v, end, a, b).min()))
        out[k] = max(best - radius, 0.0)
    return out


class LevelArea:
    """A level's walkable polygons; the walls are computed once."""

    def __init__(self, level: Level) -> None:
        self.level = level
        self.walls = walls(level)

    def penetration(self, xy: np.ndarray, radius: float) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not len(xy):
            return np.zeros(0)
        lo, hi = xy.min(axis=0) - radius - 1.0, xy.max(axis=0) + radius + 1.0
        w = self.walls
        near = ((np.minimum(w[:, 0], w[:, 1]) <= hi) & (np.maximum(w[:, 0], w[:, 1]) >= lo)).all(axis=1)
        w = w[near]
        inside = np.array([bool(self.level.polygons_at((float(x), float(y)))) for x, y in xy])
        if not len(w):  # no wall nearby: inside is clear, outside is far out
            return np.where(inside, -np.inf, np.inf)
        dist = np.empty(len(xy))
        for start in range(0, len(xy), 512):  # bounded memory: 512 positions at a time
            dist[start:start + 512] = _segment_distances(xy[start:start + 512], w[:, 0], w[:, 1]).min(axis=1)
        return np.where(inside, radius - dist, radius + dist)


__all__ = ["Hallway", "LevelArea", "corner_room", "walls"]
