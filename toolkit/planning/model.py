"""What the planner works with and what it returns: character state, segments, actions.

Angles are degrees in the plan, counter-clockwise from +x; headings are absolute, clip angles
(start directions, turns) relative. Positions are plan metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..navigation.level import Point

ACTION_KINDS = ("pretransfer", "transfer", "posttransfer", "direct", "stance", "extra", "failsafe")


def wrap(angle: float) -> float:
    """An angle in (-180, 180]."""
    a = (angle + 180.0) % 360.0 - 180.0
    return 180.0 if a == -180.0 else a


def heading_of(a: Point, b: Point) -> float:
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def along(a: Point, heading: float, distance: float) -> Point:
    r = math.radians(heading)
    return (a[0] + math.cos(r) * distance, a[1] + math.sin(r) * distance)


@dataclass(frozen=True, slots=True)
class CharacterState:
    """Where the character is and what it is doing.

    ``state`` is a row of the compiled tables: a stance (idle) or a transfer (moving). ``phase`` is
    the foot-cycle fraction while moving (0 when the left foot plants, by the cycle's phases).
    ``offset`` is how far into the current path segment the character already is.
    """

    state: int
    position: Point
    facing: float
    heading: float
    moving: bool
    phase: float = 0.0
    offset: float = 0.0

    def at(self, **changes: object) -> CharacterState:
        return replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True)
class Segment:
    index: int
    start: Point
    end: Point
    flags: frozenset[str]
    """Flags of the segment's start point (crouch, no_run, ...), which hold along it."""
    end_flags: frozenset[str]
    """Flags of its end point (jump, stop, failsafe, ...)."""

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def heading(self) -> float:
        return heading_of(self.start, self.end)


@dataclass(frozen=True, slots=True)
class Action:
    kind: str
    clip: str
    start: Point
    end: Point
    heading_in: float
    heading_out: float
    trigger_at: float
    """Distance along the segment (from its start point) where the action starts."""
    speed_scale: float
    playback_rate: float
    duration: float
    segment: int
    note: str = ""
    foot: str | None = None
    """For posttransfers: the foot planted when it starts; for starts: the foot it leaves on."""

    def as_dict(self) -> dict[str, object]:
        def r(v: float, digits: int) -> float:
            return round(v, digits) + 0.0  # no "-0.0"

        return {
            "kind": self.kind, "clip": self.clip,
            "start": [r(v, 4) for v in self.start], "end": [r(v, 4) for v in self.end],
            "heading_in": r(self.heading_in, 3), "heading_out": r(self.heading_out, 3),
            "trigger_at": r(self.trigger_at, 4), "speed_scale": r(self.speed_scale, 4),
            "playback_rate": r(self.playback_rate, 4), "duration": r(self.duration, 4),
            "segment": self.segment, "foot": self.foot, "note": self.note,
        }


@dataclass
class SegmentPlan:
    segment: int
    actions: list[Action]
    end: CharacterState
    goal: str
    """What the segment was planned to end in: 'stop', 'turn', 'pass', 'traverse'."""
    warnings: list[str] = field(default_factory=list)
    cost: float = 0.0


@dataclass
class Plan:
    actions: list[Action]
    segments: list[SegmentPlan]
    final: CharacterState
    warnings: list[str]

    @property
    def duration(self) -> float:
        return sum(a.duration for a in self.actions)
