"""Clearance: the walkable area a character of radius R may stand in, as a level of its own.

Grid maps are eroded exactly in the max-norm: every blocked cell (and the outside of the map)
grows by R on each side, and what stays free is cut along the grown obstacles' borders, so each
column and row of cells splits into at most three (widths f, 1 - 2f, f for f = R mod 1 < 1/2). A
point of the eroded area is at least R from every wall in the max-norm, hence in the Euclidean norm
too; paths keep R exactly along walls and a little more than R (up to R * sqrt 2) at convex corners,
which they round as a square of side 2R rather than a circle.

Polylines without a corridor walk the open plane: there is no wall to keep away from. Navmesh OBJ
files from Recast are eroded when they are baked (the agent radius), so they take R = 0 only, as do
polylines with a corridor.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NavigationError, UsageError
from .level import Level
from .loaders import rect_level


def clearance_level(level: Level, radius: float) -> Level:
    """``level`` with the walkable area shrunk by ``radius`` metres (cached on the level)."""
    if not (math.isfinite(radius) and radius >= 0.0):
        raise ValueError(f"radius must be a finite number >= 0, not {radius!r}")
    if radius == 0.0:
        return level
    cache: dict[float, Level] = level.__dict__.setdefault("_clearance", {})
    if radius in cache:
        return cache[radius]
    if level.kind == "grid" and level.passable is not None:
        eroded = _erode_grid(level, radius)
    elif level.kind == "polyline" and len(level.polys) == 1 and not level.portals[0]:
        eroded = level  # the open plane
    elif level.kind == "navmesh":
        raise UsageError(f"a clearance radius ({radius:g} m) on a navmesh: Recast navmeshes are eroded "
                              "by the agent radius when they are baked; bake one with the radius instead")
    else:
        raise UsageError(f"a clearance radius ({radius:g} m) needs a grid map or a polyline without a "
                              "corridor; this level is a polyline corridor")
    cache[radius] = eroded
    return eroded


def _erode_grid(level: Level, radius: float) -> Level:
    assert level.passable is not None
    cell = level.scale
    r = radius / cell  # in cells
    rows, cols = level.passable.shape
    f = r - math.floor(r)
    offsets = sorted({0.0, f, 1.0 - f} - {1.0}) if f > 1e-12 else [0.0]
    k = len(offsets)
    widths = np.diff(np.array(offsets + [1.0]))
    centres = np.array(offsets) + widths / 2.0
    blocked = ~level.passable
    reach = math.ceil(r) + 1
    pad = np.ones((rows + 2 * reach, cols + 2 * reach), dtype=bool)
    pad[reach:reach + rows, reach:reach + cols] = blocked
    # An integral image answers "any blocked cell in this window" in constant time per cell.
    integral = np.zeros((pad.shape[0] + 1, pad.shape[1] + 1), dtype=np.int64)
    integral[1:, 1:] = pad.cumsum(0).cumsum(1)
    free = np.zeros((rows * k, cols * k), dtype=bool)
    for iy, cy in enumerate(centres):
        # Blocked cells j' with j' - r < j + c < j' + 1 + r: offsets lo..hi from the cell.
        lo_y, hi_y = math.floor(cy - 1 - r) + 1, math.ceil(cy + r) - 1
        for ix, cx in enumerate(centres):
            lo_x, hi_x = math.floor(cx - 1 - r) + 1, math.ceil(cx + r) - 1
            r0, r1 = reach + lo_y, reach + hi_y + 1
            c0, c1 = reach + lo_x, reach + hi_x + 1
            window = (integral[r1:r1 + rows, c1:c1 + cols] - integral[r0:r0 + rows, c1:c1 + cols]
                      - integral[r1:r1 + rows, c0:c0 + cols] + integral[r0:r0 + rows, c0:c0 + cols])
            free[iy::k, ix::k] = window == 0
    xs = (np.arange(cols)[:, None] + np.array(offsets)[None, :]).ravel()
    ys = (np.arange(rows)[:, None] + np.array(offsets)[None, :]).ravel()
    xs = np.append(xs, cols) * cell
    ys = np.append(ys, rows) * cell
    if not free.any():
        raise NavigationError(f"no room for a radius of {radius:g} m anywhere on this map")
    eroded = rect_level(free, xs, ys, kind="grid", scale=cell, source=level.source)
    eroded.warnings = list(level.warnings)
    return eroded
