"""Analytic two-bone IK (hip, knee, foot), as used to pin planted feet.

Given the hip, the wanted foot position, the two bone lengths and a pole direction (where the knee
should point), the solver returns the knee and the foot it can reach: the target itself when it is
within reach, else the nearest reachable point on the line from the hip toward it (fully stretched,
or folded to the shortest reach). The knee lies in the plane of hip, target and pole, on the pole's
side, so the joint bends the way a knee does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class IkResult:
    knee: np.ndarray
    foot: np.ndarray
    reached: bool
    error: float
    """Distance between the wanted and the reached foot (0 when reached)."""


def two_bone_ik(hip: np.ndarray, target: np.ndarray, upper: float, lower: float,
                pole: np.ndarray) -> IkResult:
    hip = np.asarray(hip, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    pole = np.asarray(pole, dtype=np.float64)
    to_target = target - hip
    d = float(np.linalg.norm(to_target))
    longest, shortest = upper + lower, abs(upper - lower)
    if d < 1e-12:
        direction = -pole / max(float(np.linalg.norm(pole)), 1e-12)
    else:
        direction = to_target / d
    reach = min(max(d, shortest), longest)
    foot = hip + direction * reach
    # Law of cosines: the angle at the hip between the hip-foot line and the thigh.
    cos_hip = (upper * upper + reach * reach - lower * lower) / (2 * upper * reach) if reach > 1e-12 else 1.0
    cos_hip = min(1.0, max(-1.0, cos_hip))
    sin_hip = math.sqrt(1.0 - cos_hip * cos_hip)
    # The bend direction: the pole made perpendicular to the hip-foot line.
    bend = pole - direction * float(np.dot(pole, direction))
    norm = float(np.linalg.norm(bend))
    if norm < 1e-12:  # pole along the leg: pick any perpendicular
        helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        bend = np.cross(direction, helper)
        norm = float(np.linalg.norm(bend))
    bend /= norm
    knee = hip + upper * (cos_hip * direction + sin_hip * bend)
    error = float(np.linalg.norm(target - foot))
    return IkResult(knee=knee, foot=foot, reached=error < 1e-9, error=error)
