"""What the planner works with and what it returns: character state, segments, actions.

Angles are degrees in the plan, counter-clockwise from +x; headings are absolute, clip angles
(start directions, turns) relative. Positions are plan metres.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import NamedTuple

from ..errors import LocomoError
from ..kinds import ActionKind, EndKind

Point = tuple[float, float]
"""A position in the plan, metres (the same as ``toolkit.navigation.level.Point``)."""

ACTION_KINDS = tuple(k.value for k in ActionKind)


class PlanningError(LocomoError):
    """The set offers nothing that reaches the goal (no fail-safe either)."""

    exit_code = 1


def wrap(angle: float) -> float:
    """An angle in (-180, 180]."""
    a = (angle + 180.0) % 360.0 - 180.0
    return 180.0 if a == -180.0 else a


def heading_of(a: Point, b: Point) -> float:
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def along(a: Point, heading: float, distance: float) -> Point:
    r = math.radians(heading)
    return (a[0] + math.cos(r) * distance, a[1] + math.sin(r) * distance)


class CharacterState(NamedTuple):
    """Where the character is and what it is doing (an immutable record: a named tuple, because the
    planner makes thousands of them a second and a frozen dataclass costs four times as much to build).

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
        return self._replace(**changes)  # type: ignore[arg-type]


state_of: Callable[[tuple[int, Point, float, float, bool, float, float]], CharacterState] = partial(
    tuple.__new__, CharacterState)
"""``CharacterState`` made from its seven fields given as one tuple, in order: ``state_of((state, position,
facing, heading, moving, phase, offset))`` is ``CharacterState(state, ...)`` without the named tuple's
``__new__``, a Python function (0.37 against 0.7 us; the planner makes two or three a segment)."""


_new, _atan2, _degrees, _radians, _cos, _sin, _dist = (tuple.__new__, math.atan2, math.degrees, math.radians, math.cos,
                                                       math.sin, math.dist)
"""What ``Segment`` is made with, bound once (a runtime makes a path's segments each time one arrives)."""


class _SegmentFields(NamedTuple):
    """``Segment``'s fields: what it is made with, then what is computed from them once. (Named-tuple
    fields read as fast as an index, 16 ns, where a property over ``itemgetter`` took 28-51 ns; the
    planner reads some twenty a segment.)"""

    index: int  # type: ignore[assignment]  # (shadows tuple.index, as the property did)
    start: Point
    end: Point
    flags: frozenset[str]
    end_flags: frozenset[str]
    length: float
    heading: float
    ux: float
    """cos and sin of the heading: ``along(p, seg.heading, d) == (p[0] + seg.ux * d, p[1] + seg.uy * d)``."""
    uy: float


class Segment(_SegmentFields):
    """One straight piece of a path: ``Segment(index, start, end, flags, end_flags)``.

    ``flags`` are the flags of the start point (crouch, no_run, ...), which hold along it;
    ``end_flags`` those of its end point (jump, stop, failsafe, ...). Its length and heading are
    computed once, when it is made (the planner reads them many times per segment).
    """

    __slots__ = ()

    def __new__(cls, index: int, start: Point, end: Point, flags: frozenset[str],  # type: ignore[misc]
                end_flags: frozenset[str]) -> Segment:
        heading = _degrees(_atan2(end[1] - start[1], end[0] - start[0]))  # heading_of, inline
        r = _radians(heading)
        return _new(cls, (index, start, end, flags, end_flags, _dist(start, end), heading, _cos(r), _sin(r)))

    @classmethod
    def chain(cls, points: list[Point], flags: list[frozenset[str]], first: int = 0) -> list[Segment]:
        """``[Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(first,
        len(points) - 1)]``, the same tuples made without a call per segment (a runtime builds a
        path's segments each time one arrives)."""
        new, atan2, degrees, radians, cos, sin, dist = (tuple.__new__, math.atan2, math.degrees, math.radians,
                                                        math.cos, math.sin, math.dist)
        out = []
        for i in range(first, len(points) - 1):
            start, end = points[i], points[i + 1]
            heading = degrees(atan2(end[1] - start[1], end[0] - start[0]))
            r = radians(heading)
            out.append(new(cls, (i, start, end, flags[i], flags[i + 1], dist(start, end), heading, cos(r), sin(r))))
        return out

    def __getnewargs__(self) -> tuple:  # type: ignore[override]
        return tuple(self[:5])

    def __repr__(self) -> str:
        return (f"Segment(index={self[0]!r}, start={self[1]!r}, end={self[2]!r}, flags={self[3]!r}, "
                f"end_flags={self[4]!r})")

    def _replace(self, **changes: object) -> Segment:  # type: ignore[override]
        """A copy with some of the five made-with fields changed (the rest computed again)."""
        fields = dict(zip(self._fields[:5], self[:5], strict=True))
        unknown = set(changes) - set(fields)
        if unknown:
            raise ValueError(f"a Segment is made with {', '.join(self._fields[:5])}, not {', '.join(sorted(unknown))}")
        fields.update(changes)
        return Segment(**fields)  # type: ignore[arg-type]


class Action(NamedTuple):
    """One clip of an action stack (an immutable named tuple, for the same reason as CharacterState)."""

    kind: ActionKind
    """What the clip is (a ``str`` enum: compares equal to its name, 'posttransfer', ...)."""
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
    end_kind: EndKind | None = None
    """``EndKind`` of the segment end this clip makes: set on end clips (a stop, a turning clip, a
    take-off, the squeezed stop) and on the transfer that passes a corner; ``None`` on the rest
    (starts, turns in place, stance changes, steps, fail-safe clips, landings)."""
    turn_warp_deg: float = 0.0
    """Turning clips: how far the played turn departs from the clip's authored turn (played - authored).
    What is left of the corner (``heading_out - heading_in`` minus the authored turn and this, at most
    ``costs.STEER_AFTER_TURN_DEG``) the transfer after the clip steers, at the gait's turn rate."""
    start_correction_deg: float = 0.0
    """Starts: how far the played start direction departs from the clip's authored direction."""
    step_stretch: float = 1.0
    """Direct transitions and fail-safe steps: played displacement length / authored length; stops:
    played length / authored space (a warped stop, within the set's ``stop_warp``)."""

    def as_dict(self) -> dict[str, object]:
        def r(v: float, digits: int) -> float:
            return round(v, digits) + 0.0  # no "-0.0"

        return {
            "kind": str(self.kind), "clip": self.clip,
            "start": [r(v, 4) for v in self.start], "end": [r(v, 4) for v in self.end],
            "heading_in": r(self.heading_in, 3), "heading_out": r(self.heading_out, 3),
            "trigger_at": r(self.trigger_at, 4), "speed_scale": r(self.speed_scale, 4),
            "playback_rate": r(self.playback_rate, 4), "duration": r(self.duration, 4),
            "segment": self.segment, "foot": self.foot, "note": self.note,
            "end_kind": None if self.end_kind is None else str(self.end_kind),
            "turn_warp_deg": r(self.turn_warp_deg, 3), "start_correction_deg": r(self.start_correction_deg, 3),
            "step_stretch": r(self.step_stretch, 4),
        }


@dataclass(slots=True)
class SegmentPlan:
    segment: int
    actions: list[Action]
    end: CharacterState
    goal: EndKind
    """What the segment was planned to end in (a ``str`` enum: compares equal to 'stop', 'turn', ...)."""
    warnings: list[str] = field(default_factory=list)
    cost: float = 0.0


@dataclass
class Plan:
    actions: list[Action]
    segments: list[SegmentPlan]
    final: CharacterState
    warnings: list[str]
    end_state: int | None = None
    """The stance it was asked to end in (``Planner.plan``'s ``end_state``; a re-plan keeps it)."""

    @property
    def duration(self) -> float:
        return sum(a.duration for a in self.actions)
