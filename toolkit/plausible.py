"""The plausible ranges of a character's figures: one table, read by the validator's V001
(``validate/rules/plausible.py``, on the set's text) and by the tables check (``compile/check.py``, on
a compiled file), so that a figure refused in a set is refused in tables too."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Plausible:
    """A figure's plausible magnitude: ``low <= |value| <= high`` (or 0, where the user says so)."""

    low: float
    high: float
    unit: str
    what: str

    def holds(self, value: float, zero_ok: bool = False) -> bool:
        size = abs(value)
        return (zero_ok and size == 0) or self.low <= size <= self.high


DURATION = Plausible(1 / 120, 600.0, "s", "a clip's duration (shorter than a frame at 120 fps?)")
SPEED = Plausible(0.05, 20.0, "m/s", "a transfer's speed")
CYCLE = Plausible(0.1, 10.0, "s", "a foot cycle")
DISTANCE = Plausible(0.05, 50.0, "m", "a traversal's distance")
SPEED_SCALE = Plausible(0.1, 10.0, "", "a speed-scale limit")
PLAYBACK_RATE = Plausible(0.1, 10.0, "", "a playback-rate limit")
RATE_CHANGE = Plausible(0.001, 10.0, "/s", "a rate limit")
SPACE = Plausible(0.01, 100.0, "m", "a clip's space (less than a centimetre?)")
DISPLACEMENT = Plausible(0.001, 50.0, "m", "a displacement (less than a millimetre?)")
ANGLE = Plausible(0.01, 180.0, "deg", "an angle")
MAX_SPACE = Plausible(0.1, 1000.0, "m", "max_space_m")
MAX_ACCEL = Plausible(0.1, 1000.0, "m/s^2", "max_accel_mps2")
MIN_SEGMENT = Plausible(0.01, 100.0, "m", "min_segment_m")
