"""The names of a plan's cost terms: what each part of a candidate's cost is, and its weight.

The planner's cost functions (``planner.py``) add a candidate's cost up piece by piece; given a
list to fill, the same functions record each piece there as a ``Cost`` — its ``Term``, its value
in seconds and, for a weighted term, the amount the weight multiplied (degrees, a fraction, a
count). ``toolkit.planning.explain`` uses them to say why a segment's option won; nothing here
computes a cost. Each term names its weight in ``costs.py`` (``Term.weight``) so that a reader can
find it.
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple


class Term(str, Enum):
    """One named part of a candidate's cost (a ``str`` enum: its value is the words a page shows)."""

    TURN_IN_PLACE = "turn in place"
    """The durations of the turns in place played before a start (s)."""
    TURNS_IN_PLACE = "turns in place (count)"
    """``EXTRA_COST`` per turn in place played before a start."""
    START_CLIP = "start clip"
    """The start clip's duration (s)."""
    START_CORRECTION = "start correction"
    """``CORRECTION_COST_PER_DEG`` per degree a start is steered off its authored direction."""
    OVER_CAP = "correction over the cap"
    """``OVER_CAP_COST_PER_DEG`` per degree of a start's correction beyond the cap."""
    TRAVEL = "travel"
    """The transfer's time over its distance at its speed scale (s)."""
    FIT = "speed scale and rate"
    """``FIT_WEIGHT`` per unit the transfer's speed scale and playback rate depart from 1."""
    WRONG_FOOT = "wrong foot"
    """``FOOT_MISMATCH_COST``: the end clip starts on the wrong foot."""
    END_CLIP = "end clip"
    """The end clip's duration (s): a stop, a turning clip or a take-off."""
    FOLLOW_UP = "follow-up clip"
    """The duration of the clip a not-final stop must play after it (s)."""
    NOT_FINAL = "stop not final"
    """``NOT_FINAL_COST``: a stop that must be followed by another clip."""
    STOP_WARP = "stop warp"
    """``STOP_WARP_WEIGHT`` per unit a stop is played longer or shorter than its space (to land its foot)."""
    STOP_GOES_ON = "stop where the path goes on"
    """``STOP_COST``: stopping at a point the path goes on from."""
    TURN_WARP = "turn warp"
    """``TURN_WARP_COST_PER_DEG`` per degree a turning clip is warped to match the corner."""
    TURN_STEER = "turn steered"
    """``TURN_WARP_COST_PER_DEG`` per degree of a turning clip's miss of the corner the loop after it
    steers (``costs.STEER_AFTER_TURN_DEG``): the same price as a degree the clip is warped."""
    STEP_CLIP = "step clip"
    """The step's (direct transition's) duration (s)."""
    STEP_STRETCH = "step stretch"
    """``STEP_WARP_WEIGHT`` per unit the step is stretched or shrunk."""
    STEP_DIRECTION = "step direction"
    """``CORRECTION_COST_PER_DEG`` per degree the step is played off its authored direction."""
    STANCE_CHANGE = "stance change"
    """The duration of the clip that changes stance first (s)."""
    UNASKED_STANCE = "unasked stance change"
    """``UNASKED_STANCE_COST``: a stance change nothing on the segment asks for."""
    FAILSAFE = "fail-safe"
    """``FAILSAFE_COST``: playing the fail-safe."""
    FAILSAFE_CLIPS = "fail-safe clips"
    """The fail-safe's turn and steps' durations (s)."""
    SQUEEZED_STOP = "squeezed stop"
    """``SQUEEZED_STOP_COST``: nothing fits a moving character, which stops as soon as it can."""
    GAIT_CHANGE = "gait change"
    """A clip into another gait inside the segment (s): slowing down before a corner (``EndKind.SLOW``),
    or speeding up after one; the travel, fit and wrong foot before it are their own terms."""
    NEXT_SEGMENT = "next segment (look-ahead)"
    """Look-ahead: the next segment's length at the speed the end leaves the character able to cover
    it in (s). Ranks the ways a segment can end; not part of the segment's own cost."""
    ARC = "arc (look-ahead)"
    """Look-ahead: ``ARC_COST_PER_DEG`` per degree of a corner passed along an arc. Ranks the ways a
    segment can end; not part of the segment's own cost."""

    @property
    def weight(self) -> str | None:
        """The name of the weight in ``costs.py`` this term multiplies (None: a time in seconds)."""
        return _WEIGHTS.get(self)


_WEIGHTS = {
    Term.TURNS_IN_PLACE: "EXTRA_COST", Term.START_CORRECTION: "CORRECTION_COST_PER_DEG",
    Term.OVER_CAP: "OVER_CAP_COST_PER_DEG", Term.FIT: "FIT_WEIGHT", Term.WRONG_FOOT: "FOOT_MISMATCH_COST",
    Term.NOT_FINAL: "NOT_FINAL_COST",
    Term.STOP_WARP: "STOP_WARP_WEIGHT", Term.STOP_GOES_ON: "STOP_COST", Term.TURN_WARP: "TURN_WARP_COST_PER_DEG",
    Term.TURN_STEER: "TURN_WARP_COST_PER_DEG",
    Term.STEP_STRETCH: "STEP_WARP_WEIGHT", Term.STEP_DIRECTION: "CORRECTION_COST_PER_DEG",
    Term.UNASKED_STANCE: "UNASKED_STANCE_COST", Term.FAILSAFE: "FAILSAFE_COST",
    Term.SQUEEZED_STOP: "SQUEEZED_STOP_COST", Term.ARC: "ARC_COST_PER_DEG",
}


class Cost(NamedTuple):
    """One recorded part of a cost: its term, its value (s) and the amount its weight multiplied
    (degrees, a fraction, a count; None for a time or a fixed penalty)."""

    term: Term
    value: float
    amount: float | None = None


Ledger = list[Cost]
"""Where a cost function records its parts, in the order it adds them."""

__all__ = ["Cost", "Ledger", "Term"]
