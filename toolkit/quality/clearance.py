"""The walkable area a scenario is judged against, and how far a disc pokes out of it.

``penetration(xy, radius)`` gives, per position, how far the character's disc of ``radius`` reaches
outside the walkable area (<= 0 when it is wholly inside). On a level the walls are the polygon edges
that no portal covers; a centre inside the walkable area pokes out by ``radius - distance to the
nearest wall``, a centre outside by ``radius + that distance``. Synthetic corpora lie on open ground:
their area is a hallway, every point within ``half_width`` of the path polyline.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..navigation.level import Level
from ..navigation.walls import corner_room, segment_distances, walls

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
            dist[start:start + 512] = segment_distances(xy[start:start + 512], w[:, 0], w[:, 1]).min(axis=1)
        return np.where(inside, radius - dist, radius + dist)


__all__ = ["Hallway", "LevelArea", "corner_room", "walls"]
