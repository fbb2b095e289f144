"""Analytic two-bone IK (hip, knee, foot), as used to pin planted feet.

Given the hip, the wanted foot position, the two bone lengths and a pole direction (where the knee
should point), the solver returns the knee and the foot it can reach: the target itself when it is
within reach, else the nearest reachable point on the line from the hip toward it (fully stretched
at ``upper + lower``, or folded to the shortest reach ``|upper - lower|``, which is more than zero
when the bones differ in length). The knee lies in the plane of hip, target and pole, on the pole's
side, so the joint bends the way a knee does.

The solver is written once, on coordinates (``two_bone_ik_xyz``), with operations that take floats
or numpy arrays alike: ``two_bone_ik_arrays`` solves many legs at once (rows of (n, 3) arrays),
``two_bone_ik`` one leg, and the single and the batch executor pin feet with the same arithmetic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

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


def _select(cond: Any, a: Any, b: Any) -> Any:
    if isinstance(cond, np.ndarray):
        return np.where(cond, a, b)
    return a if cond else b


def _sqrt(x: Any) -> Any:
    return np.sqrt(x) if isinstance(x, np.ndarray) else math.sqrt(x)


def _min(a: Any, b: Any) -> Any:
    return np.minimum(a, b) if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) else min(a, b)


def _max(a: Any, b: Any) -> Any:
    return np.maximum(a, b) if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) else max(a, b)


def two_bone_ik_xyz(hx: Any, hy: Any, hz: Any, tx: Any, ty: Any, tz: Any, upper: float, lower: float, px: Any,
                    py: Any, pz: Any) -> tuple[Any, ...]:
    """The solver on coordinates: each argument a float (one leg) or an array (many legs), the same
    arithmetic either way. Returns knee x, y, z, foot x, y, z and the error."""
    dx, dy, dz = tx - hx, ty - hy, tz - hz
    d = _sqrt(dx * dx + dy * dy + dz * dz)
    longest, shortest = upper + lower, abs(upper - lower)
    pole_len = _sqrt(px * px + py * py + pz * pz)
    close = d < 1e-12
    lost = close & (pole_len < 1e-12)  # no target direction and no pole: straight down
    safe_d = _select(close, 1.0, d)
    safe_pole = _max(pole_len, 1e-12)
    ux = _select(lost, 0.0, _select(close, -px / safe_pole, dx / safe_d))
    uy = _select(lost, 0.0, _select(close, -py / safe_pole, dy / safe_d))
    uz = _select(lost, -1.0, _select(close, -pz / safe_pole, dz / safe_d))
    reach = _min(_max(d, shortest), longest)
    fx, fy, fz = hx + ux * reach, hy + uy * reach, hz + uz * reach
    # Law of cosines: the angle at the hip between the hip-foot line and the thigh.
    cos_hip = _select(reach > 1e-12, (upper * upper + reach * reach - lower * lower) /
                      (2 * upper * _max(reach, 1e-12)), 1.0)
    cos_hip = _min(1.0, _max(-1.0, cos_hip))
    sin_hip = _sqrt(1.0 - cos_hip * cos_hip)
    # The bend direction: the pole made perpendicular to the hip-foot line (any perpendicular when
    # the pole lies along the leg).
    along = px * ux + py * uy + pz * uz
    bx, by, bz = px - ux * along, py - uy * along, pz - uz * along
    norm = _sqrt(bx * bx + by * by + bz * bz)
    degenerate = norm < 1e-12
    use_x = abs(ux) < 0.9  # helper (1, 0, 0) unless the leg is near the x axis, then (0, 1, 0)
    cx = _select(use_x, 0.0, -uz)  # u x helper
    cy = _select(use_x, uz, 0.0)
    cz = _select(use_x, -uy, ux)
    bx, by, bz = _select(degenerate, cx, bx), _select(degenerate, cy, by), _select(degenerate, cz, bz)
    norm = _select(degenerate, _sqrt(cx * cx + cy * cy + cz * cz), norm)
    bx, by, bz = bx / norm, by / norm, bz / norm
    kx = hx + upper * (cos_hip * ux + sin_hip * bx)
    ky = hy + upper * (cos_hip * uy + sin_hip * by)
    kz = hz + upper * (cos_hip * uz + sin_hip * bz)
    ex, ey, ez = tx - fx, ty - fy, tz - fz
    return kx, ky, kz, fx, fy, fz, _sqrt(ex * ex + ey * ey + ez * ez)


def two_bone_ik_arrays(hip: np.ndarray, target: np.ndarray, upper: float, lower: float,
                       pole: np.ndarray) -> IkArrays:
    """Two-bone IK for each row of ``hip``, ``target`` and ``pole`` ((n, 3) arrays)."""
    h = np.asarray(hip, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(target, dtype=np.float64).reshape(-1, 3)
    p = np.asarray(pole, dtype=np.float64).reshape(-1, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        kx, ky, kz, fx, fy, fz, error = two_bone_ik_xyz(h[:, 0], h[:, 1], h[:, 2], t[:, 0], t[:, 1], t[:, 2], upper,
                                                        lower, p[:, 0], p[:, 1], p[:, 2])
    return IkArrays(knee=np.column_stack([kx, ky, kz]), foot=np.column_stack([fx, fy, fz]), error=error)


def two_bone_ik(hip: np.ndarray, target: np.ndarray, upper: float, lower: float,
                pole: np.ndarray) -> IkResult:
    """Two-bone IK for one leg (``two_bone_ik_xyz`` on floats: the arithmetic of the arrays' rows)."""
    h, t, p = ([float(v) for v in np.asarray(a, dtype=np.float64).reshape(3)] for a in (hip, target, pole))
    kx, ky, kz, fx, fy, fz, error = two_bone_ik_xyz(h[0], h[1], h[2], t[0], t[1], t[2], upper, lower, p[0], p[1], p[2])
    return IkResult(knee=np.array([kx, ky, kz]), foot=np.array([fx, fy, fz]), reached=error < 1e-9, error=error)
