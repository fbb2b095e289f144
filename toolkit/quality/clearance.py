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
from ..navigation.process import ProcessedPath
from ..navigation.search import heights_along
from ..navigation.walls import FLOOR_GAP_M, corner_room, segment_distances, wall_heights, walls

Point = tuple[float, float]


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
        return segment_distances(xy, self.a, self.b).min(axis=1) + radius - self.half_width


class LevelArea:
    """A level's walkable polygons; the walls are computed once."""

    def __init__(self, level: Level) -> None:
        self.level = level
        self.walls = walls(level)
        self.wall_height = wall_heights(level)
        self.floors = level.kind == "navmesh" and level.flat_height() is None
        """Whether heights tell floors apart (a navmesh that is not flat)."""

    def penetration(self, xy: np.ndarray, radius: float, heights: np.ndarray | None = None) -> np.ndarray:
        """Per position, how far the disc reaches outside; with ``heights`` (per position, on a level
        with floors), on the floor at that height only (``FLOOR_GAP_M``)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not len(xy):
            return np.zeros(0)
        lo, hi = xy.min(axis=0) - radius - 1.0, xy.max(axis=0) + radius + 1.0
        w, wh = self.walls, self.wall_height
        near = ((np.minimum(w[:, 0], w[:, 1]) <= hi) & (np.maximum(w[:, 0], w[:, 1]) >= lo)).all(axis=1)
        w, wh = w[near], wh[near]
        by_floor = heights is not None and self.floors
        level = self.level
        if by_floor:
            assert heights is not None
            inside = np.array([any(abs(level.height_at(i, (float(x), float(y))) - float(h)) <= FLOOR_GAP_M
                                   for i in level.polygons_at((float(x), float(y))))
                               for (x, y), h in zip(xy, heights, strict=True)], dtype=bool)
        else:
            inside = np.array([bool(level.polygons_at((float(x), float(y)))) for x, y in xy], dtype=bool)
        if not len(w):  # no wall nearby: inside is clear, outside is far out
            return np.where(inside, -np.inf, np.inf)
        dist = np.empty(len(xy))
        for start in range(0, len(xy), 512):  # bounded memory: 512 positions at a time
            d = segment_distances(xy[start:start + 512], w[:, 0], w[:, 1])
            if by_floor:  # another floor's wall is no wall here
                assert heights is not None
                h = np.asarray(heights, dtype=np.float64)[start:start + 512, None]
                other = (h < wh.min(axis=1)[None, :] - FLOOR_GAP_M) | (h > wh.max(axis=1)[None, :] + FLOOR_GAP_M)
                inside_d = np.where(other, np.inf, d).min(axis=1)  # (its floor's walls)
                out_d = d.min(axis=1)  # (off its floor: at least this far from any floor's edge)
                seg = inside[start:start + 512]
                dist[start:start + 512] = np.where(seg, inside_d, out_d)
            else:
                dist[start:start + 512] = d.min(axis=1)
        return np.where(inside, radius - dist, radius + dist)

    def on_floor(self, path: ProcessedPath) -> FloorArea | LevelArea:
        """This area judged along ``path`` (each position on the floor of the path where it passes
        nearest, ``FloorArea``); the area itself on a level without floors."""
        if not self.floors or len(path.points) < 2:
            return self
        samples: list[Point] = [path.points[0]]
        for a, b in zip(path.points, path.points[1:], strict=False):
            n = max(1, math.ceil(math.dist(a, b) / FLOOR_SAMPLE_M))
            samples += [(a[0] + (b[0] - a[0]) * i / n, a[1] + (b[1] - a[1]) * i / n) for i in range(1, n + 1)]
        corridor = list(path.corridor)
        heights = heights_along(self.level, corridor, samples) if corridor else [0.0] * len(samples)
        return FloorArea(self, samples, heights)


FLOOR_SAMPLE_M = 0.25
"""``LevelArea.on_floor`` takes the floor's height along the path every this many metres (from the
path's corridor: the mesh's own height, not a line between its corners over a hill)."""


class FloorArea:
    """A ``LevelArea`` with floors, each position judged on the floor of the path it follows."""

    def __init__(self, area: LevelArea, points: Sequence[Point], heights: Sequence[float]) -> None:
        self.area = area
        self.points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        self.heights = np.asarray(heights, dtype=np.float64)

    def heights_at(self, xy: np.ndarray) -> np.ndarray:
        """Per position, the height at the nearest of ``points`` (within FLOOR_SAMPLE_M of the path's)."""
        pts, hs = self.points, self.heights
        out = np.empty(len(xy))
        for start in range(0, len(xy), 256):
            gap = ((xy[start:start + 256, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
            out[start:start + 256] = hs[gap.argmin(axis=1)]
        return out

    def penetration(self, xy: np.ndarray, radius: float) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return self.area.penetration(xy, radius, self.heights_at(xy))


__all__ = ["FloorArea", "Hallway", "LevelArea", "corner_room", "walls"]
