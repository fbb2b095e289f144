"""Angle and fraction arithmetic both planning drivers share, exact to the last bit.

The one-character search works in Python floats, the batch driver in numpy arrays; these are the
array forms of ``wrap`` (model.py) and ``% 1.0`` / ``% 360.0``, written so that each element gets
the same float the scalar form gives (tests compare them over generated values).
"""

from __future__ import annotations

import numpy as np

_0, _180, _360, _720 = (np.array(x) for x in (0.0, 180.0, 360.0, 720.0))
"""Constants as 0-d arrays, for the array arithmetic called most often: numpy converts a Python
float operand on every call (~0.5 us on these machines), a 0-d float64 array it takes as it is (the
same values, the same results)."""
_M180 = np.array(-180.0)


def frac(x: np.ndarray) -> np.ndarray:
    """``x % 1.0`` element for element, to the last bit, at a fraction of numpy's cost: for x >= 0
    both are the exact fractional part; for x < 0, ``%`` adds 1.0 to the exact fmod, the same single
    rounding as x - floor(x)."""
    return x - np.floor(x)


def rem360(a: np.ndarray, checked: bool = True, narrow: bool = False) -> np.ndarray:
    """``a % 360.0`` element for element, to the last bit: on [-360, 1080) it is a, a - 360 or
    a - 720 (exact: whole numbers off a float of about their size) or a + 360 (one rounding, as
    ``%`` makes it); anything else goes to ``%``. ``checked=False`` is for a caller that knows a is
    in [-360, 1080) or nan (the range is then not looked at), and ``narrow`` for one that knows it
    is in [-360, 720) (the sum or difference of two angles in [-180, 180], plus 180)."""
    if a.size <= 640:  # small: one ``%`` costs less than the six calls below (the same values)
        return a % 360.0
    if checked:
        if not (a.min() >= -360.0 and a.max() < 1080.0):
            return a % 360.0
        narrow = False
    r = a - _360 * (a >= _360)
    if not narrow:
        r -= _360 * (a >= _720)
    r += _360 * (a < _0)
    return r


def wrap_array(x: np.ndarray, checked: bool = True, wide: bool = False) -> np.ndarray:
    """``wrap`` element for element: an angle in (-180, 180]. ``checked=False`` where x is known
    to be in [-540, 540) (the sum or difference of two angles in [-180, 180]), or, ``wide``, in
    [-540, 900) (of three)."""
    a = rem360(x + _180, checked, not wide) - _180
    a += _360 * (a == _M180)  # (a is never -0.0: r - 180.0 is +0.0 for r = 180)
    return a


__all__ = ["frac", "rem360", "wrap_array"]
