"""``process.keeps_raw_points`` on a batched search's output arrays, compiled by numba where it is
installed (``_polyanya.jit``: plain Python otherwise, the same source).

The answer is the Python function's wherever it is sure: its floats (``sqrt(dx*dx + dy*dy)`` for
``math.dist``, ``atan2``, degrees as a product) may differ from the Python ones in the last places,
so a gap or a turn within ``SURE`` of a threshold it is compared with (or a turn within ``SURE`` of 0
or of +-180 degrees, where its sign or its wrap could differ) makes it answer ``UNSURE``, and the
caller asks the Python function: a verdict of ``KEPT`` or ``CHANGED`` is the one Python gives.
"""

from __future__ import annotations

import math

import numpy as np

from ._polyanya import jit

KEPT, CHANGED, UNSURE = 1, 0, -1
SURE = 1e-9
"""How far (metres, degrees; relative above 1) a value must be from what it is compared with for the
compiled verdict to stand: the floats differ by a few units in the last place (~1e-13 here)."""
RAD_TO_DEG = 180.0 / math.pi


@jit
def _vs(value: float, limit: float) -> int:
    """Whether ``value < limit``: 1, 0, or -1 when they are within ``SURE`` (relative above 1)."""
    margin = SURE * max(1.0, abs(limit))
    if value < limit - margin:
        return 1
    if value > limit + margin:
        return 0
    return -1


@jit
def raw_points_kept(offsets: np.ndarray, q: int, xy: np.ndarray, polys: np.ndarray, flagged: np.ndarray,
                    shortest: float, sharp: float, space: float) -> int:
    """``keeps_raw_points`` for query ``q`` of a ``QueryBatch`` (its points ``xy[offsets[q, 0]:offsets[q + 1, 0]]``,
    its corridor ``polys[offsets[q, 1]:offsets[q + 1, 1]]``; ``flagged[poly]``: the polygon has area
    flags; ``shortest``: the shortest gap kept, ``sharp`` and ``space``: ``ProcessOptions``'
    ``sharp_turn_deg`` and ``turn_space``): ``KEPT``, ``CHANGED`` or ``UNSURE``."""
    p0, p1 = offsets[q, 1], offsets[q + 1, 1]
    if p1 - p0 >= 2:
        for k in range(p0, p1):
            if flagged[polys[k]]:
                return CHANGED
    lo, hi = offsets[q, 0], offsets[q + 1, 0]
    n = hi - lo
    if n < 2:
        return KEPT
    verdict = KEPT
    for k in range(lo, hi - 1):
        gap = math.sqrt((xy[k + 1, 0] - xy[k, 0]) ** 2 + (xy[k + 1, 1] - xy[k, 1]) ** 2)
        short = _vs(gap, shortest)
        if short == 1:
            return CHANGED
        if short == -1:
            verdict = UNSURE
    if n < 4:
        return verdict
    t1 = 0.0
    for k in range(lo, hi - 2):
        h0 = math.atan2(xy[k + 1, 1] - xy[k, 1], xy[k + 1, 0] - xy[k, 0])
        h1 = math.atan2(xy[k + 2, 1] - xy[k + 1, 1], xy[k + 2, 0] - xy[k + 1, 0])
        t2 = ((h1 - h0) * RAD_TO_DEG + 180.0) % 360.0 - 180.0
        if abs(t2) < SURE or abs(t2) > 180.0 - SURE:
            verdict = UNSURE  # (its sign, or its wrap, may differ)
        if k > lo:  # the turns at points k and k + 1 (t1 at k, t2 at k + 1), the gap between them
            a = _vs(sharp, abs(t1))
            b = _vs(sharp, abs(t2))
            gap = math.sqrt((xy[k + 1, 0] - xy[k, 0]) ** 2 + (xy[k + 1, 1] - xy[k, 1]) ** 2)
            d = _vs(gap, space)
            opposite = t1 * t2 < 0.0
            if a == 1 and b == 1 and d == 1 and opposite and abs(t1) >= SURE and abs(t2) >= SURE:
                return CHANGED
            if a != 0 and b != 0 and d != 0 and opposite:
                verdict = UNSURE
        t1 = t2
    return verdict


def warm_up() -> None:
    """Compile ``raw_points_kept`` (or load it from numba's cache) before the first path is timed."""
    offsets = np.array([[0, 0, 0], [4, 2, 0]], dtype=np.int64)
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]])
    raw_points_kept(offsets, 0, xy, np.zeros(2, dtype=np.int64), np.zeros(1, dtype=np.bool_), 0.05, 60.0, 2.0)
