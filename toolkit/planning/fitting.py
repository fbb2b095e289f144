"""The speed-scale fit: how a transfer covers a distance so that the right foot plants at its end.

Ground speed is speed x speed_scale and cadence playback_rate / cycle, so the stride is
speed x cycle x speed_scale / playback_rate; the stride ratio r = speed_scale / playback_rate sets how
many cycles cover the distance. It must make the end clip's entry foot plant as the clip starts.
``fit_one`` is the fit for one candidate in plain Python (the one-character search), ``fit_arrays``
the same arithmetic element for element (the batch driver); tests hold them equal.
"""

from __future__ import annotations

import math

import numpy as np

from .numeric import frac

GaitRow = tuple[float, float, float, float, float, float, tuple[float, float]]
"""A gait's (speed, cycle length, scale low, scale high, rate low, rate high, (left, right) phase)."""

_KS = np.array([-1.0, 0.0, 1.0, 2.0])
_KS_LIST = (-1.0, 0.0, 1.0, 2.0)
"""Whole foot cycles around the nearest count tried when fitting a transfer's length."""


def _fit_column(cycles: np.ndarray, wanted: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, rate_lo: np.ndarray,
                rate_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One count's column of ``fit_arrays`` (or, broadcast, several): its cost (inf where the rate
    limits, widened by 1e-9 each way, refuse it), scale, rate."""
    ratio = np.where(wanted > 1e-9, cycles / wanted, np.inf)
    scale = np.minimum(np.maximum(ratio, s_lo), s_hi)  # np.clip, per element
    finite = np.isfinite(ratio)
    rate = np.where(finite, scale / ratio, np.inf)
    good = finite & (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def _fit_column_regular(cycles: np.ndarray, wanted: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray,
                        rate_lo: np.ndarray, rate_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_fit_column`` for rate limits known to be positive and finite: an infinite ratio then
    gives a rate of 0 and a zero one an infinite rate, both outside them, so that the ratio's
    finiteness need not be looked at (the same cost; the scale and rate differ only where the
    cost is inf, and are not used there)."""
    ratio = np.where(wanted > 1e-9, cycles / wanted, np.inf)
    scale = np.minimum(np.maximum(ratio, s_lo), s_hi)
    rate = scale / ratio
    good = (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def fit_arrays(v: np.ndarray, c: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, p_lo: np.ndarray,
               p_hi: np.ndarray, foot_phase: np.ndarray, dist: np.ndarray, phase0: np.ndarray, feet: np.ndarray,
               regular: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed-scale fit element for element, each element with its gait's figures (speed, cycle,
    limits, and the phase of the wanted foot); see the module's docstring. Shared by the planner and
    the batch planner, so that both do the same arithmetic.

    Two foot-cycle counts are enough where the limits contain 1 (``fit_one`` tries four): the fit's
    cost, as a function of ratio = cycles / wanted, falls strictly to ratio = 1 and rises strictly
    after it (|ratio - 1| inside the scale limits, then the clamped scale plus the rate's distance
    from 1), and the counts the rate limits allow make an interval around 1. The ratios fall as the
    count rises, so the least cost is at one of the two counts whose wanted lengths bracket
    ``cycles`` (wanted <= cycles < next wanted, picked in floats so that a rounded floor cannot shift
    them), the lower on a tie, which is what the argmin over all four returns: no count beyond them
    can tie (adjacent ratios differ by about 1 / wanted, far above rounding while cycles < 1e9).

    ``regular``: the caller knows that every element's limits contain 1, its rate limits are
    positive and finite, and its speed and cycle positive (they are then not looked at)."""
    free = feet < 0
    target = np.where(free, phase0, foot_phase)
    offset = target - phase0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cycles = dist / (v * c)
        delta = frac(offset)
        base = np.floor(cycles - delta)
        rate_lo, rate_hi = p_lo - 1e-9, p_hi + 1e-9
        if bool((cycles < 1e9).all()) and (regular or bool(
                ((s_lo <= 1.0) & (s_hi >= 1.0) & (p_lo <= 1.0) & (p_hi >= 1.0)).all())):
            # Only the two counts around the exact one can be the least (see above): each column on
            # its own, the lower count first (the argmin's first of equals).
            k0 = np.where(base + delta > cycles, -1.0, np.where((base + 1.0) + delta <= cycles, 1.0, 0.0))
            column = _fit_column_regular if regular else _fit_column
            fits = [column(cycles, (base + k) + delta, s_lo, s_hi, rate_lo, rate_hi) for k in (k0, k0 + 1.0)]
            (c0, s0, r0), (c1, s1, r1) = fits
            second = c1 < c0
            found = np.isfinite(np.where(second, c1, c0))
            use = found & ~free
            s = np.where(use, np.where(second, s1, s0), 1.0)
            p = np.where(use, np.where(second, r1, r0), 1.0)
        else:
            cost, scale, rate = _fit_column(cycles[:, None], (base[:, None] + _KS[None, :]) + delta[:, None],
                                            s_lo[:, None], s_hi[:, None], rate_lo[:, None], rate_hi[:, None])
            best = np.argmin(cost, axis=1)
            rows = np.arange(len(dist))
            found = np.isfinite(cost[rows, best])
            s = np.where(found & ~free, scale[rows, best], 1.0)
            p = np.where(found & ~free, rate[rows, best], 1.0)
    # No distance left: only a foot that is already (nearly) planted lands.
    still = dist <= 1e-9
    near = np.abs(frac(offset + 0.5) - 0.5) < 0.08
    ok = np.where(still, near, found) | free
    if regular:
        return np.where(still, 1.0, s), np.where(still, 1.0, p), ok
    degenerate = (v <= 0) | (c <= 0)  # a gait that does not move: nothing to fit
    return np.where(still | degenerate, 1.0, s), np.where(still | degenerate, 1.0, p), ok | degenerate



def fit_one(gait: GaitRow, dist: float, phase0: float, foot: int) -> tuple[float, float, bool]:
    """``fit_arrays`` for one (distance, start phase, foot), in plain Python (the same arithmetic);
    ``gait`` is the gait's (speed, cycle, scale limits, rate limits, (left, right) phases)."""
    v, c, s_lo, s_hi, p_lo, p_hi, phases = gait
    if v <= 0 or c <= 0:
        return 1.0, 1.0, True
    target = phase0 if foot < 0 else phases[foot]
    if dist <= 1e-9:  # no distance left: only a foot that is already (nearly) planted lands
        return 1.0, 1.0, foot < 0 or abs(((target - phase0) + 0.5) % 1.0 - 0.5) < 0.08
    if foot < 0:
        return 1.0, 1.0, True
    cycles = dist / (v * c)
    delta = (target - phase0) % 1.0
    base = math.floor(cycles - delta)
    best = math.inf
    s = p = 1.0
    lo, hi = p_lo - 1e-9, p_hi + 1e-9
    for k in _KS_LIST:
        wanted = (base + k) + delta
        if wanted <= 1e-9:
            continue
        ratio = cycles / wanted
        scale = ratio if ratio > s_lo else s_lo  # np.clip: min(max(ratio, lo), hi)
        if scale > s_hi:
            scale = s_hi
        if ratio == 0.0:
            continue  # the rate would be infinite
        rate = scale / ratio
        if lo <= rate <= hi:
            cost = abs(scale - 1) + abs(rate - 1)
            if cost < best:
                best, s, p = cost, scale, rate
    return (s, p, True) if best != math.inf else (1.0, 1.0, False)


__all__ = ["GaitRow", "fit_arrays", "fit_one"]
