"""Motion capture: BVH import with vectorised forward kinematics, clip measurement, draft sets."""

from __future__ import annotations

import hashlib
from functools import lru_cache

from .bvh import BvhError, Motion, load_bvh, parse_bvh, read_bvh_bytes
from .measure import Measurement, MotionKind, RootLayout, measure, measure_motion

__all__ = ["BvhError", "Measurement", "Motion", "MotionKind", "RootLayout", "load_bvh", "measure", "measure_cached",
           "measure_motion", "parse_bvh"]


def measure_cached(path: str, up: str | None = None, unit_scale: float | None = None,
                   root: str | None = None) -> Measurement:
    """Measure a file (with overrides, as :func:`measure`); a file whose bytes were measured before in
    this process with the same overrides is not measured again.

    The file goes through the BVH reader's checks (regular file, size limit) before a byte is read.
    """
    digest = hashlib.sha256(read_bvh_bytes(path)).hexdigest()
    return _measure_by_digest(digest, path, up, unit_scale, root)


@lru_cache(maxsize=256)
def _measure_by_digest(digest: str, path: str, up: str | None, unit_scale: float | None,
                       root: str | None) -> Measurement:  # keyed by content; an edit misses
    return measure(path, unit_scale=unit_scale, up=up, root=root)
