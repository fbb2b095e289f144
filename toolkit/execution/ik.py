"""Analytic two-bone IK (hip, knee, foot), as used to pin planted feet.

Given the hip, the wanted foot position, the two bone lengths and a pole direction (where the knee
should point), the solver returns the knee and the foot it can reach: the target itself when it is
within reach, else the nearest reachable point on the line from the hip toward it (fully stretched
at ``upper + lower``, or folded to the shortest reach ``|upper - lower|``, which is more than zero
when the bones differ in length). The knee lies in the plane of hip, target and pole, on the pole's
side, so the joint bends the way a knee does.

``two_bone_ik_arrays`` solves many legs at once (rows of (n, 3) arrays); ``two_bone_ik`` is one leg,
solved by it, so the single and the batch executor pin feet with the same arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class IkResult:
    knee: np.ndarray
    foot: np.ndarray
    reached: bool
    error: float
    """Distance between the wanted and the reached foot (0 when reached)."""


@dataclass(frozen=True, slots=True)
class IkArrays:
    knee: np.ndarray
    """(n, 3)"""
    foot: np.ndarray
    """(n, 3) the reached foot positions"""
    error: np.ndarray
    """(n,) distance between the wanted and the reached foot"""

    @property
    def reached(self) -> np.ndarray:
        return self.error < 1e-9


def two_bone_ik_arrays(hip: np.ndarray, target: np.ndarray, upper: float, lower: float,
                       pole: np.ndarray) -> IkArrays:
    """Two-bone IK for each row of ``hip``, ``target`` and ``pole`` ((n, 3) arrays)."""
    hip = np.asarray(hip, dtype=np.float64).reshape(-1, 3)
    target = np.asarray(target, dtype=np.float64).reshape(-1, 3)
    pole = np.asarray(pole, dtype=np.float64).reshape(-1, 3)
    to_target = target - hip
    d = np.sqrt((to_target * to_target).sum(axis=1))
    longest, shortest = upper + lower, abs(upper - lower)
    pole_len = np.sqrt((pole * pole).sum(axis=1))
    close = d < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        direction = np.where(close[:, None], -pole / np.maximum(pole_len, 1e-12)[:, None], to_target / d[:, None])
    lost = close & (pole_len < 1e-12)  # no target direction and no pole: straight down
    if lost.any():
        direction[lost] = (0.0, 0.0, -1.0)
    reach = np.minimum(np.maximum(d, shortest), longest)
    foot = hip + direction * reach[:, None]
    # Law of cosines: the angle at the hip between the hip-foot line and the thigh.
    with np.errstate(divide="ignore", invalid="ignore"):
        cos_hip = np.where(reach > 1e-12, (upper * upper + reach * reach - lower * lower) / (2 * upper * reach), 1.0)
    cos_hip = np.minimum(1.0, np.maximum(-1.0, cos_hip))
    sin_hip = np.sqrt(1.0 - cos_hip * cos_hip)
    # The bend direction: the pole made perpendicular to the hip-foot line.
    bend = pole - direction * (pole * direction).sum(axis=1)[:, None]
    norm = np.sqrt((bend * bend).sum(axis=1))
    along = norm < 1e-12
    if along.any():  # pole along the leg: any perpendicular
        dirs = direction[along]
        helper = np.where((np.abs(dirs[:, 0]) < 0.9)[:, None], np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
        bend[along] = np.cross(dirs, helper)
        norm[along] = np.sqrt((bend[along] * bend[along]).sum(axis=1))
    bend = bend / norm[:, None]
    knee = hip + upper * (cos_hip[:, None] * direction + sin_hip[:, None] * bend)
    miss = target - foot
    error = np.sqrt((miss * miss).sum(axis=1))
    return IkArrays(knee=knee, foot=foot, error=error)


def two_bone_ik(hip: np.ndarray, target: np.ndarray, upper: float, lower: float,
                pole: np.ndarray) -> IkResult:
    """Two-bone IK for one leg (``two_bone_ik_arrays`` on one row)."""
    r = two_bone_ik_arrays(hip, target, upper, lower, pole)
    error = float(r.error[0])
    return IkResult(knee=r.knee[0], foot=r.foot[0], reached=error < 1e-9, error=error)
