"""The speed-scale fit: how a transfer covers a distance so that the right foot plants at its end.

Ground speed is speed x speed_scale and cadence playback_rate / cycle. A transfer does not jump to
its speed scale and playback rate: playback ramps both from where they are (1 after a clip: the
clip played its own motion) toward the fitted values at the gait's ``rate_change_per_s``, then holds
them. The fit is made for that ramp (``ramped``, ``ramp_time``, written once): the time to cover the
distance with the scale ramping from ``s_in`` to s, and the foot cycles played in that time with the
rate ramping from ``r_in`` to p, must bring the wanted foot down as the end clip starts. Playback
re-aims every frame with the same fit from the scale, rate, phase and distance it has, so the foot
timing the planner chose is the one played. Where the strike is out of reach because the foot
cycle runs ahead of the distance (a short transfer after a clip), the foot still lands if, at the
fastest scale and slowest rate, it struck at most ``PLANTED_SINCE`` of a cycle before the end clip
starts (``landed_late``): the tolerance a foot planted with no distance left has (``planted_now``).
``fit_one`` is the fit for one candidate in plain Python
(the one-character search and playback), ``fit_arrays`` the same arithmetic element for element
(the batch driver); tests hold them equal.
"""

from __future__ import annotations

import math

import numpy as np

from .numeric import frac

GaitRow = tuple[float, float, float, float, float, float, tuple[float, float], float]
"""A gait's (speed, cycle length, scale low, scale high, rate low, rate high, (left, right) phase,
ramp: how fast its speed scale and playback rate may change, per second)."""
DEFAULT_RAMP_PER_S = 0.5
"""A gait's ramp when it declares no ``rate_change_per_s`` (0)."""


PLANTED_SINCE = 0.08
"""A foot that struck at most this much of a cycle ago counts as planted (its contact lasts longer)."""
STRIKE_WAIT_S = 0.01
"""A foot that strikes at most this many seconds from now lands an end clip that starts now (within
the judge's one frame at 60 frames a second: ``quality.metrics.FOOT_TOLERANCE_FRAMES``)."""


def planted_now(offset, cycle):  # type: ignore[no-untyped-def]
    """Whether the foot whose strike is ``offset`` cycles after the current phase (the strike's
    phase minus it, any real) lands an end clip that starts now, with no distance left to run: it
    struck less than ``PLANTED_SINCE`` of a cycle ago, or strikes within ``STRIKE_WAIT_S``
    (``cycle`` seconds long). Floats or arrays, the same operations. (It was within 0.08 cycle
    either way: a stop right after a turning clip that leaves the gait 0.05 s before its foot
    strikes was planned as on its foot, and played 3 frames early.)"""
    if isinstance(offset, np.ndarray):
        ahead = frac(offset)
        return (ahead >= 1.0 - PLANTED_SINCE) | (ahead <= 1e-12) | (ahead * cycle <= STRIKE_WAIT_S)
    ahead = offset % 1.0
    return ahead >= 1.0 - PLANTED_SINCE or ahead <= 1e-12 or ahead * cycle <= STRIKE_WAIT_S


def ramp_of(declared: float) -> float:
    """A gait's ramp per second: the declared ``rate_change_per_s``, else ``DEFAULT_RAMP_PER_S``."""
    return declared if declared > 0 else DEFAULT_RAMP_PER_S


def ramped(amount, time, start, ramp):  # type: ignore[no-untyped-def]
    """The value x that, ramped to from ``start`` at ``ramp`` per second and then held, integrates
    to ``amount`` over ``time`` seconds (a scale: distance / speed; a rate: cycles x cycle length),
    and whether there is one (the ramp completes within the time): with q = x - start,
    amount = start t + q t - q |q| / (2 ramp); floats or arrays, the same operations."""
    k = amount - start * time
    lt = ramp * time
    disc = lt * lt - 2.0 * ramp * abs(k)
    if isinstance(disc, np.ndarray):
        r = lt - np.sqrt(np.maximum(disc, 0.0))
        q = np.where(k > 0.0, r, np.where(k < 0.0, -r, 0.0))
        return start + q, disc >= 0.0
    if disc < 0.0:
        return start, False
    r = lt - math.sqrt(disc)
    q = r if k > 0.0 else (-r if k < 0.0 else 0.0)
    return start + q, True


def ramp_time(amount, value, start, ramp):  # type: ignore[no-untyped-def]
    """How long until ``amount`` is covered (``ramped``'s integral) when the value ramps from
    ``start`` toward ``value`` at ``ramp`` per second and holds it; floats or arrays."""
    q = value - start
    tau = abs(q) / ramp
    during = (start + value) * 0.5 * tau
    done = tau + (amount - during) / value  # the ramp completes before the amount is covered
    if isinstance(done, np.ndarray):
        up = (np.sqrt(start * start + 2.0 * ramp * amount) - start) / ramp
        down = (start - np.sqrt(np.maximum(start * start - 2.0 * ramp * amount, 0.0))) / ramp
        return np.where(during <= amount, done, np.where(q > 0.0, up, down))
    if during <= amount:
        return done
    if q > 0.0:
        return (math.sqrt(start * start + 2.0 * ramp * amount) - start) / ramp
    return (start - math.sqrt(max(start * start - 2.0 * ramp * amount, 0.0))) / ramp

def ramp_integral(value, start, ramp, time):  # type: ignore[no-untyped-def]
    """What a value ramping from ``start`` toward ``value`` at ``ramp`` per second, then held,
    integrates to over ``time`` seconds (the ramp completed or not); floats or arrays."""
    q = value - start
    done = value * time - q * abs(q) / (2.0 * ramp)
    during = start * time + (0.5 * ramp * time * time) * (np.sign(q) if isinstance(q, np.ndarray) else
                                                           (1.0 if q > 0.0 else (-1.0 if q < 0.0 else 0.0)))
    if isinstance(done, np.ndarray):
        return np.where(time * ramp >= np.abs(q), done, during)
    return done if time * ramp >= abs(q) else during


def landed_late(dv, c, s_hi, p_lo, s_in, r_in, ramp, offset):  # type: ignore[no-untyped-def]
    """Where the wanted foot's strike is out of reach because the foot cycle runs ahead of the
    distance (the foot would strike before the end clip starts, and the fit cannot slow the cycle
    enough): whether it still lands, the transfer ramping from ``s_in``, ``r_in`` toward the fastest
    scale ``s_hi`` and the slowest rate ``p_lo`` (the fewest foot cycles over the distance, ``dv``
    seconds at scale 1): the foot then struck at most ``PLANTED_SINCE`` of a cycle before the clip
    starts (its contact lasts longer; the same tolerance as a foot planted with no distance left,
    ``planted_now``). ``offset``: the strike's phase minus the start phase. The fit is then
    ``(s_hi, p_lo)``, which costs what those limits cost (an exact landing elsewhere stays cheaper).
    Floats or arrays, the same operations."""
    time = ramp_time(dv, s_hi, s_in, ramp)
    played = ramp_integral(p_lo, r_in, ramp, time) / c
    if isinstance(played, np.ndarray):
        return frac(played - offset) <= PLANTED_SINCE
    return (played - offset) % 1.0 <= PLANTED_SINCE


def phase_after(phase0, dist, v, cycle, s, p, ramp, s_lo=1.0, s_hi=1.0, p_lo=1.0,  # type: ignore[no-untyped-def]
                p_hi=1.0):
    """The foot phase after a transfer of ``dist`` metres fitted after a clip (the fit's model):
    the scale ramps to ``s`` and the rate to ``p`` at ``ramp`` per second from 1 as far as the
    limits allow (``s_lo``..``p_hi``; playback clamps into them), and holds them, as playback plays
    it; floats or arrays. (Taken at s and p all along, the phase after a passed corner was off by the
    ramp: a zero-length end after it, e.g. a take-off right at the next segment's start, was then
    judged on a phase the frames never reach.)"""
    if isinstance(dist, np.ndarray) or isinstance(s, np.ndarray):
        s0, r0 = np.minimum(np.maximum(1.0, s_lo), s_hi), np.minimum(np.maximum(1.0, p_lo), p_hi)
        time = ramp_time(dist / v, s, s0, ramp)
        return frac(phase0 + ramp_integral(p, r0, ramp, time) / cycle)
    s0 = s_lo if s_lo > 1.0 else 1.0  # min(max(1.0, s_lo), s_hi) and the same of the rate, without calls
    if s_hi < s0:
        s0 = s_hi
    r0 = p_lo if p_lo > 1.0 else 1.0
    if p_hi < r0:
        r0 = p_hi
    time = ramp_time(dist / v, s, s0, ramp)
    return (phase0 + ramp_integral(p, r0, ramp, time) / cycle) % 1.0


_KS = np.array([-1.0, 0.0, 1.0, 2.0])
_KS_LIST = (-1.0, 0.0, 1.0, 2.0)
"""Whole foot cycles around the nearest count tried when fitting a transfer's length."""


def _fit_column(dv: np.ndarray, cycle: np.ndarray, wanted: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray,
                rate_lo: np.ndarray, rate_hi: np.ndarray, ramp: np.ndarray, s_in: np.ndarray | float = 1.0,
                r_in: np.ndarray | float = 1.0, hold: np.ndarray | float = 1.0,
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One count's column of ``fit_arrays`` (or, broadcast, several): its cost (inf where no scale
    and rate inside the limits, the rate's widened by 1e-9 each way, land the foot), scale, rate.
    ``dv``: the distance over the speed (seconds at scale 1); ``wanted``: foot cycles to play.
    The same steps as ``fit_one``'s loop body."""
    usable = wanted > 1e-9
    played = wanted * cycle  # seconds of cycle at rate 1
    if s_in.__class__ is float and r_in.__class__ is float and hold.__class__ is float \
            and s_in == 1.0 and r_in == 1.0 and hold == 1.0:
        return _fit_column_fresh(dv, played, usable, s_lo, s_hi, rate_lo, rate_hi, ramp)
    time = ramp_time(played, hold, r_in, ramp)
    scale, reach = ramped(dv, time, s_in, ramp)
    inside = reach & (scale >= s_lo) & (scale <= s_hi)
    bound = np.where(reach, np.where(scale > s_hi, s_hi, s_lo), np.where(dv > time, s_hi, s_lo))
    scale = np.where(inside, scale, bound)
    t_bound = ramp_time(dv, scale, s_in, ramp)
    rate, got = ramped(played, t_bound, r_in, ramp)
    rate = np.where(inside, hold, rate)
    good = usable & (inside | got) & (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def _fit_column_fresh(dv: np.ndarray, played: np.ndarray, usable: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray,
                      rate_lo: np.ndarray, rate_hi: np.ndarray, ramp: np.ndarray,
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_fit_column`` from scale and rate 1 with the rate held at 1 (``fit_one``'s fresh path), the
    same values: the cycle's time is what it plays (``ramp_time(played, 1, 1, ramp)`` to the bit where
    usable), and the rate is worked out only where the scale leaves its limits (elsewhere it is held)."""
    scale, reach = ramped(dv, played, 1.0, ramp)
    inside = reach & (scale >= s_lo) & (scale <= s_hi)
    out = np.flatnonzero(~inside)
    rate = np.ones(len(dv))
    ok = inside.copy()
    if len(out):
        so, sh, sl = scale[out], s_hi[out], s_lo[out]
        bound = np.where(reach[out], np.where(so > sh, sh, sl), np.where(dv[out] > played[out], sh, sl))
        scale[out] = bound
        rate[out], ok[out] = ramped(played[out], ramp_time(dv[out], bound, 1.0, ramp[out]), 1.0, ramp[out])
    good = usable & ok & (rate >= rate_lo) & (rate <= rate_hi)
    return np.where(good, np.abs(scale - 1) + np.abs(rate - 1), np.inf), scale, rate


def fit_arrays(v: np.ndarray, c: np.ndarray, s_lo: np.ndarray, s_hi: np.ndarray, p_lo: np.ndarray,
               p_hi: np.ndarray, foot_phase: np.ndarray, dist: np.ndarray, phase0: np.ndarray, feet: np.ndarray,
               ramp: np.ndarray, regular: bool = False, s_in: np.ndarray | None = None,
               r_in: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed-scale fit element for element, each element with its gait's figures (speed, cycle,
    limits, the phase of the wanted foot, ramp), from scale and rate 1; see the module's docstring.
    Shared by the planner and the batch planner, so that both do the same arithmetic.

    Two foot-cycle counts are enough where the limits contain 1 (``fit_one`` tries four): the fit's
    cost, as a function of ratio = cycles / wanted, falls strictly to ratio = 1 and rises strictly
    after it (|ratio - 1| inside the scale limits, then the clamped scale plus the rate's distance
    from 1), and the counts the rate limits allow make an interval around 1. The ratios fall as the
    count rises, so the least cost is at one of the two counts whose wanted lengths bracket
    ``cycles`` (wanted <= cycles < next wanted, picked in floats so that a rounded floor cannot shift
    them), the lower on a tie, which is what the argmin over all four returns: no count beyond them
    can tie (adjacent ratios differ by about 1 / wanted, far above rounding while cycles < 1e9).

    ``regular``: the caller knows that every element's limits contain 1, its rate limits are
    positive and finite, and its speed and cycle positive (they are then not looked at). ``s_in``,
    ``r_in``: the scale and rate each transfer has now (playback re-aiming; default 1, as after a
    clip); given, all four counts are looked at, as ``fit_one`` does."""
    free = feet < 0
    target = np.where(free, phase0, foot_phase)
    offset = target - phase0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cycles = dist / (v * c)
        dv = dist / v
        delta = frac(offset)
        base = np.floor(cycles - delta)
        rate_lo, rate_hi = p_lo - 1e-9, p_hi + 1e-9
        if s_in is None and bool((cycles < 1e9).all()) and (regular or bool(
                ((s_lo <= 1.0) & (s_hi >= 1.0) & (p_lo <= 1.0) & (p_hi >= 1.0)).all())):
            # Only the two counts around the exact one can be the least (see above): each column on
            # its own, the lower count first (the argmin's first of equals).
            k0 = np.where(base + delta > cycles, -1.0, np.where((base + 1.0) + delta <= cycles, 1.0, 0.0))
            fits = [_fit_column(dv, c, (base + k) + delta, s_lo, s_hi, rate_lo, rate_hi, ramp) for k in (k0, k0 + 1.0)]
            (c0, s0, r0), (c1, s1, r1) = fits
            second = c1 < c0
            found = np.isfinite(np.where(second, c1, c0))
            use = found & ~free
            s = np.where(use, np.where(second, s1, s0), 1.0)
            p = np.where(use, np.where(second, r1, r0), 1.0)
        else:
            hold = np.minimum(np.maximum(1.0, p_lo), p_hi)  # the rate held while the scale fits
            start_s = np.minimum(np.maximum(1.0, s_lo), s_hi) if s_in is None else s_in  # after a clip: 1,
            start_r = hold if r_in is None else r_in  # as far as the limits allow (playback clamps into them)
            cost, scale, rate = _fit_column(dv[:, None], c[:, None], (base[:, None] + _KS[None, :]) + delta[:, None],
                                            s_lo[:, None], s_hi[:, None], rate_lo[:, None], rate_hi[:, None],
                                            ramp[:, None], start_s[:, None], start_r[:, None], hold[:, None])
            best = np.argmin(cost, axis=1)
            rows = np.arange(len(dist))
            found = np.isfinite(cost[rows, best])
            s = np.where(found & ~free, scale[rows, best], 1.0)
            p = np.where(found & ~free, rate[rows, best], 1.0)
        late = ~found & ~free & (dist > 1e-9) & (v > 0) & (c > 0)
        if late.any():  # the strike out of reach: landed late, at the limits (``landed_late``, as ``fit_one``)
            w = np.flatnonzero(late)
            start_s = np.minimum(np.maximum(1.0, s_lo[w]), s_hi[w]) if s_in is None else s_in[w]
            start_r = np.minimum(np.maximum(1.0, p_lo[w]), p_hi[w]) if r_in is None else r_in[w]
            landed = landed_late(dv[w], c[w], s_hi[w], p_lo[w], start_s, start_r, ramp[w], offset[w])
            found, s, p = found.copy(), s.copy(), p.copy()
            found[w] = landed
            s[w] = np.where(landed, s_hi[w], s[w])
            p[w] = np.where(landed, p_lo[w], p[w])
    # No distance left: only a foot that is already (nearly) planted lands.
    still = dist <= 1e-9
    at = np.flatnonzero(still)
    if len(at):  # (the few with no distance: the planted test on them alone, the same values)
        ok = found.copy()
        ok[at] = planted_now(offset[at], c[at])
        ok |= free
        s, p = np.where(still, 1.0, s), np.where(still, 1.0, p)
    else:
        ok = found | free
    if regular:
        return s, p, ok
    degenerate = (v <= 0) | (c <= 0)  # a gait that does not move: nothing to fit
    return np.where(degenerate, 1.0, s), np.where(degenerate, 1.0, p), ok | degenerate



def fit_one(gait: GaitRow, dist: float, phase0: float, foot: int, s_in: float | None = None,
            r_in: float | None = None) -> tuple[float, float, bool]:
    """``fit_arrays`` for one (distance, start phase, foot), in plain Python (the same arithmetic);
    ``gait`` is the gait's (speed, cycle, scale limits, rate limits, (left, right) phases, ramp).
    ``s_in``, ``r_in``: the scale and rate the transfer has now (the planner: None, after a clip: 1
    as far as the limits allow, which playback clamps into; playback: what it plays, when it
    re-aims). While the scale fits, the rate is held at 1 as far as its limits allow (``hold``): a
    gait whose rate limits leave out 1 was fitted as if it played at 1, and landed its feet up to 2.5
    frames early.)"""
    v, c, s_lo, s_hi, p_lo, p_hi, phases, ramp = gait
    if v <= 0 or c <= 0:
        return 1.0, 1.0, True
    hold = p_lo if p_lo > 1.0 else 1.0  # min(max(1.0, p_lo), p_hi), without two calls (the hot path)
    if p_hi < hold:
        hold = p_hi
    if s_in is None:
        s_in = s_lo if s_lo > 1.0 else 1.0  # min(max(1.0, s_lo), s_hi), likewise
        if s_hi < s_in:
            s_in = s_hi
    if r_in is None:
        r_in = hold
    target = phase0 if foot < 0 else phases[foot]
    if dist <= 1e-9:  # no distance left: only a foot that is already (nearly) planted lands
        return 1.0, 1.0, foot < 0 or bool(planted_now(target - phase0, c))
    if foot < 0:
        return 1.0, 1.0, True
    cycles = dist / (v * c)
    dv = dist / v
    delta = (target - phase0) % 1.0
    base = math.floor(cycles - delta)
    best = math.inf
    s = p = 1.0
    lo, hi = p_lo - 1e-9, p_hi + 1e-9
    ks: tuple[float, ...] = _KS_LIST
    fresh = s_in == 1.0 and r_in == 1.0 and hold == 1.0
    two_ramp = 2.0 * ramp
    if fresh and cycles < 1e9 and s_lo <= 1.0 <= s_hi and p_lo <= 1.0 <= p_hi:
        # the two counts around the exact one, as ``fit_arrays`` looks at (the same least: see there)
        k0 = -1.0 if base + delta > cycles else (1.0 if (base + 1.0) + delta <= cycles else 0.0)
        ks = (k0, k0 + 1.0)
    for k in ks:
        wanted = (base + k) + delta
        if wanted <= 1e-9:
            continue
        played = wanted * c
        if fresh:  # ``ramped(dv, played, 1.0, ramp)`` written out (the same operations: the hot path)
            time = played  # what ramp_time(played, 1.0, 1.0, ramp) gives, to the bit
            kk = dv - time  # dv - 1.0 * time
            lt = ramp * time
            disc = lt * lt - two_ramp * (kk if kk >= 0.0 else -kk)
            reach = disc >= 0.0
            if reach:
                r = lt - math.sqrt(disc)
                scale = 1.0 + (r if kk > 0.0 else (-r if kk < 0.0 else 0.0))
            else:
                scale = 1.0
        else:
            time = ramp_time(played, hold, r_in, ramp)
            scale, reach = ramped(dv, time, s_in, ramp)
        rate = hold
        if not (reach and s_lo <= scale <= s_hi):  # at a scale limit: the rate makes up the rest
            scale = (s_hi if scale > s_hi else s_lo) if reach else (s_hi if dv > time else s_lo)
            rate, got = ramped(played, ramp_time(dv, scale, s_in, ramp), r_in, ramp)
            if not got:
                continue
        if lo <= rate <= hi:
            cost = abs(scale - 1) + abs(rate - 1)
            if cost < best:
                best, s, p = cost, scale, rate
    if best != math.inf:
        return s, p, True
    if landed_late(dv, c, s_hi, p_lo, s_in, r_in, ramp, target - phase0):
        return s_hi, p_lo, True
    return 1.0, 1.0, False


__all__ = ["DEFAULT_RAMP_PER_S", "PLANTED_SINCE", "STRIKE_WAIT_S", "GaitRow", "fit_arrays", "fit_one", "phase_after",
           "landed_late", "planted_now", "ramp_integral", "ramp_of", "ramp_time", "ramped"]
