"""Motion capture: BVH import with vectorised forward kinematics, and clip measurement."""

from __future__ import annotations

import hashlib
from functools import lru_cache

from .bvh import BvhError, Motion, load_bvh, parse_bvh
from .measure import Measurement, measure, measure_motion

__all__ = ["BvhError", "Measurement", "Motion", "load_bvh", "measure", "measure_cached", "measure_motion",
           "parse_bvh"]


def measure_cached(path: str) -> Measurement:
    """Measure a file; a file whose bytes were measured before in this process is not measured again."""
    try:
        with open(path, "rb") as fh:
            digest = hashlib.sha256(fh.read()).hexdigest()
    except FileNotFoundError:
        raise BvhError(f"{path}: no such BVH file") from None
    except IsADirectoryError:
        raise BvhError(f"{path}: is a folder") from None
    return _measure_by_digest(digest, path)


@lru_cache(maxsize=256)
def _measure_by_digest(digest: str, path: str) -> Measurement:  # keyed by content; an edit misses
    return measure(path)
