"""The planner's cost model and limits: every weight a plan is ranked by, named once.

A candidate's cost is its time (seconds of clips and travel) plus penalties in the same unit. Both
drivers — the one-character search (``planner.py``) and the batch driver (``batch.py``) — read
these names; neither writes a weight as a bare number. Issue 12 (plan quality) changes the model
here.
"""

from __future__ import annotations

import math

import numpy as np

# -- limits: what may be warped or steered, and how far --------------------------------------------
START_CORRECTION_DEG = 30.0
"""A start may be steered this far from its authored direction (at no more than the correction cost)."""
TURN_CORRECTION_DEG = 15.0
"""A turning clip may be warped this far from its authored turn: the default of the set's
``settings.turn_warp_deg`` (tables that do not carry it)."""
PASS_TURN_DEG = 12.0
"""Corners shallower than this are steered through by the transfer, with no clip, wherever they are."""
ACROSS_START_DEG = 60.0
"""A standing character whose segment is shorter than every start into a gait may play a start across
the segment's corner onto the next one, where the corner turns at most this much (its straight line
cutting the corner within the corner's room): the run starts along the path, instead of a step to the
corner and a stop there. (30 until issue 17's fifth wave: with the sentry's short starts, 1.2-1.4 m,
a start that barely reaches past a 30-60 degree corner cuts it by a few centimetres, within the room.)"""
ARC_MAX_COS = 0.5
"""Corners up to 60 degrees (the cosine of the angle at least this) may be passed along an arc;
sharper ones are for turning clips (authored motion) or a stop."""
ARC_ROOM = 0.5
"""A corner up to 60 degrees is passed along an arc in the gait when the arc's tangent length (its
radius times tan(angle / 2)) is within this fraction of both segments at the corner."""
TURN_ACCEL_MPS2 = 4.0
"""A gait with no declared turn-rate limit turns at most as fast as keeps the sideways
acceleration (speed times turn rate) within this."""
TURN_RATE_MAX_DEG_S = 180.0
"""... and at most this many degrees per second."""
DIRECT_WARP = 0.4
"""A step (direct transition) may be stretched or shrunk by this fraction of its length."""
DIRECT_ANGLE_DEG = 30.0
"""A step may be played this far off its authored direction."""
STEER_AFTER_TURN_DEG = PASS_TURN_DEG
"""A turning clip's warp is taken, up to this many degrees, by steering the loop after the clip
onto the next segment (no more than a corner the gait steers through with no clip at all,
``PASS_TURN_DEG``): the clip is played warped only by the rest (``Action.turn_warp_deg``), and the
transfer after it turns the heading left at the gait's turn rate (``playback.steer``). The plan
prices a degree of the corner the clip's authored turn misses at ``TURN_WARP_COST_PER_DEG`` either
way (warped or steered): which clip is chosen, and so every stop and foot, is as before; only where
the miss is played changes."""
STEER_SHARE = 0.5
"""... and at most what the gait's turn rate turns over this share of the metres the next segment
leaves after the clip (``steer_allowance``; the rest of them for steering back onto the line)."""
STOP_WARP = 0.2
"""A stop may be played over its authored space stretched or shrunk by this fraction, so that its
entry foot lands at speed scale 1 (instead of a wrong foot, or a slower gait): the default of the
set's ``settings.stop_warp`` (tables that do not carry it)."""
STEP_REACH = 1.0 + DIRECT_WARP + 0.1
"""Past this many times a stance's longest step no step fits (a bound with a margin over ``1 + DIRECT_WARP``;
both drivers skip the steps there)."""

# -- weights ------------------------------------------------------------------------------------------
CORRECTION_COST_PER_DEG = 0.02
"""Per degree a clip is played off its authored angle: a start's correction, a turning clip's warp,
a step's direction miss."""
TURN_WARP_COST_PER_DEG = 0.1
"""Per degree a turning clip is played off its authored turn: three times a start's correction, so
that a speed scale a few percent off 1 (``FIT_WEIGHT``), the next clip over or another foot's is
taken before a clip warped to the set's limit (at 0.02 a 15-degree warp cost what 3% of speed scale
did, and a fifth of the turning runs of each set played a clip warped 13-15 degrees)."""
ARC_COST_PER_DEG = 0.05
"""Per degree of a corner passed along an arc (corners within ``PASS_TURN_DEG``: none): an arc
ranks below a turning clip that matches the corner closely (authored motion first)."""
OVER_CAP_COST_PER_DEG = 0.2
"""Per degree of a start's correction beyond the cap (``max(START_CORRECTION_DEG, the set's
fail-safe tolerance)``), on top of ``CORRECTION_COST_PER_DEG``."""
FIT_WEIGHT = 10.0
"""Per unit the transfer's speed scale and playback rate depart from 1: ``FIT_WEIGHT * (|s - 1| + |p - 1|)``
(both drivers write that product inline, in its place in their sums: the float order is part of the plan).
Also the travel time past which the least travel cost (``least_travel``) is below the time itself."""
STEP_WARP_WEIGHT = 5.0
"""Per unit a step is stretched or shrunk (``|played length / authored length - 1|``)."""
STOP_WARP_WEIGHT = 5.0
"""Per unit a stop is stretched or shrunk (``|played length / space - 1|``; ``ends.stop_shift``)."""
FAILSAFE_COST = 20.0
"""Playing the fail-safe (turn toward the target, step there)."""
STOP_COST = 4.0
"""Stopping where the path goes on."""
FOOT_MISMATCH_COST = 4.9
"""An end clip that starts on the wrong foot (no speed scale inside the limits lands on it): just
under ``UNASKED_STANCE_COST``, so that a slower gait or another stop is taken before a wrong foot,
but a wrong foot before a crouch nobody asked for (issue 17: at 3.0 the civilian and the soldier
entered 1 and 10 straight-corpus stops on the wrong foot where another plan lands on the right one)."""
SHORT_AFTER_SLOW = 2.0
"""A turning clip (a slow-down's too) that leaves less than this many strides of its gait on the next
segment ranks with a wrong foot at that segment's own best end (``Planner._next_foot``,
``Planner.turn_foot``): a jog after the corner (den312d's 1.41 m) may leave no room to land the next foot."""
FOOT_GRID_M = 0.01
"""The step of the table ``Planner.stop_foot_grid`` keeps per turning clip: whether the stop a next
segment of that many metres (rounded down to it) ends in lands its entry foot is worked out once per
gait and exit phase, at each step up to ``SHORT_AFTER_SLOW`` strides, and read by both drivers (a
look-up instead of a stop's fit per turning clip and corner)."""
TURN_FOOT_COST = FOOT_MISMATCH_COST
"""A turning clip whose exit phase leaves the stop that ends the path (or a stop flag) fewer than
``SHORT_AFTER_SLOW`` strides on, too short to re-time the feet, with no stop that lands its entry foot
(``Planner.turn_foot``): the wrong foot that stop will be planned on, at its own price (issue 17,
feet5). At 1.0 (feet4) the look-ahead priced it a fifth of what the stop then paid, and a turning clip
into a stop on the wrong foot still ranked under a stop before the corner and a step to the goal
(the soldier's quick stop at once after run_turn_l45_lf, 4.9 + 1.4 of warp, against run_stop_r and
stand_dash_fl45)."""
NOT_FINAL_COST = 0.5
"""A stop that is not final (a clip must follow it)."""
EXTRA_COST = 1.0
"""Each turn in place played before a start."""
UNASKED_STANCE_COST = 5.0
"""A stance change nothing asks for: the segment's flags allow a gait the character's stance has a
start into, and it changes stance anyway (a designer does not want a crouch on open ground)."""
SQUEEZED_STOP_COST = 100.0
"""A moving character for whom nothing fits stops as soon as it can, past the end if need be."""


def turn_rate_limit(speed: float, declared: float) -> float:
    """A gait's turn-rate limit in degrees per second: the declared one (> 0), else from its speed
    (``TURN_ACCEL_MPS2``, at most ``TURN_RATE_MAX_DEG_S``)."""
    if declared > 0.0:
        return declared
    return min(TURN_RATE_MAX_DEG_S, math.degrees(TURN_ACCEL_MPS2 / max(speed, 1e-6)))


def arc_radius(speed: float, rate_deg_s: float) -> float:
    """The radius of the arc a gait at ``speed`` turned at ``rate_deg_s`` follows."""
    return speed / math.radians(rate_deg_s)


def arc_fits(radius: float, ux0: float, uy0: float, ux1: float, uy1: float, len0: float, len1: float) -> bool:
    """Whether the corner between two segments (unit directions, lengths) is passed along an arc
    of ``radius``: at most 60 degrees (``ARC_MAX_COS``), and its tangent length ``radius * tan(angle / 2)`` (from
    the directions: |cross| / (1 + dot)) within ``ARC_ROOM`` of both (arithmetic only, so that the
    array form gives the same floats)."""
    dot = ux0 * ux1 + uy0 * uy1
    cross = abs(ux0 * uy1 - uy0 * ux1)
    return dot >= ARC_MAX_COS and radius * (cross / (1.0 + dot)) <= ARC_ROOM * min(len0, len1)


def arc_fits_array(radius: np.ndarray, ux0: np.ndarray, uy0: np.ndarray, ux1: np.ndarray, uy1: np.ndarray,
                   len0: np.ndarray, len1: np.ndarray) -> np.ndarray:
    """``arc_fits`` element for element (the same floats)."""
    dot = ux0 * ux1 + uy0 * uy1
    cross = np.abs(ux0 * uy1 - uy0 * ux1)
    return (dot >= ARC_MAX_COS) & (radius * (cross / (1.0 + dot)) <= ARC_ROOM * np.minimum(len0, len1))


def steer_per_m(speed: float, rate_deg_s: float) -> float:
    """Degrees a gait at ``speed`` turned at ``rate_deg_s`` may steer per metre of segment left after a
    turning clip (``STEER_SHARE`` of them turning; 0 for a gait that does not move)."""
    return STEER_SHARE * rate_deg_s / speed if speed > 0.0 else 0.0


def steer_split(warp: float, allow: float) -> tuple[float, float]:
    """A turning clip's warp (degrees off the corner) as (what the clip is warped by, what the loop
    after it steers), the steered part at most ``allow`` either way: ``min(allow, STEER_AFTER_TURN_DEG,
    rest * steer_per_m)`` (``steer_allowance``)."""
    steered = min(max(warp, -allow), allow)
    return warp - steered, steered


def steer_allowance(rest: float, per_m: float) -> float:
    """How far (degrees) the loop may steer after a turning clip that leaves ``rest`` metres of the
    next segment, in a gait that steers ``per_m`` degrees a metre (``steer_per_m``)."""
    return min(STEER_AFTER_TURN_DEG, rest * per_m)


def least_travel(time: float, s_hi: float) -> float:
    """A lower bound of travel time plus the fit penalty over a distance that takes ``time`` seconds
    at speed scale 1, the scale at most ``max(s_hi, 1)``: min over s of time / s + FIT_WEIGHT (s - 1),
    at s = sqrt(time / FIT_WEIGHT) (>= 1 once time passes FIT_WEIGHT; below it, time itself)."""
    if time <= FIT_WEIGHT:
        return time
    s = min(math.sqrt(time / FIT_WEIGHT), max(s_hi, 1.0))
    return time / s + FIT_WEIGHT * (s - 1.0)


def least_travel_array(time: np.ndarray, s_hi: np.ndarray) -> np.ndarray:
    """``least_travel`` element for element (the same floats)."""
    top = np.minimum(np.maximum(np.sqrt(time / FIT_WEIGHT), 1.0), np.maximum(s_hi, 1.0))
    return np.where(time <= FIT_WEIGHT, time, time / top + FIT_WEIGHT * (top - 1.0))


__all__ = [
    "ACROSS_START_DEG", "ARC_COST_PER_DEG", "ARC_MAX_COS", "ARC_ROOM", "TURN_ACCEL_MPS2", "TURN_RATE_MAX_DEG_S",
    "arc_fits",
    "arc_fits_array", "arc_radius", "turn_rate_limit",
    "CORRECTION_COST_PER_DEG", "DIRECT_ANGLE_DEG", "DIRECT_WARP", "EXTRA_COST", "FAILSAFE_COST", "FIT_WEIGHT",
    "FOOT_GRID_M", "FOOT_MISMATCH_COST", "NOT_FINAL_COST", "OVER_CAP_COST_PER_DEG", "PASS_TURN_DEG", "SHORT_AFTER_SLOW",
    "SQUEEZED_STOP_COST", "TURN_FOOT_COST",
    "START_CORRECTION_DEG", "STEP_REACH", "STEP_WARP_WEIGHT", "STOP_COST", "STOP_WARP", "STOP_WARP_WEIGHT",
    "TURN_CORRECTION_DEG", "TURN_WARP_COST_PER_DEG", "STEER_AFTER_TURN_DEG", "STEER_SHARE",
    "steer_allowance", "steer_per_m", "steer_split",
    "UNASKED_STANCE_COST", "least_travel",
    "least_travel_array",
]
