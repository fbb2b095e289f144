"""The kinds every stage shares: of states, clips, actions and segment ends.

One definition, read by compile (the integer codes written into the tables), planning (the
action stacks), execution (which motion profile a clip plays with) and the runtime. The integer
values of ``StateKind``, ``ClipKind``, ``TransferKind`` and ``Foot`` are the codes in compiled
tables (format version 2); they never change meaning. ``ActionKind`` and ``EndKind`` are ``str``
enums so that plans serialise to their plain names and compare equal to them.
"""

from __future__ import annotations

from enum import Enum, IntEnum


class StateKind(IntEnum):
    STANCE = 0
    TRANSFER = 1


class TransferKind(IntEnum):
    GAIT = 0
    TRAVERSAL = 1


class ClipKind(IntEnum):
    IDLE = 0
    LOOP = 1
    PRETRANSFER = 2
    POSTTRANSFER = 3
    STANCE = 4
    DIRECT = 5
    UNUSED = 6


class Foot(IntEnum):
    LEFT = 0
    RIGHT = 1

    @property
    def label(self) -> str:
        return self.name.lower()


class ActionKind(str, Enum):
    """What one entry of an action stack is."""

    PRETRANSFER = "pretransfer"
    TRANSFER = "transfer"
    POSTTRANSFER = "posttransfer"
    DIRECT = "direct"
    STANCE = "stance"
    EXTRA = "extra"
    FAILSAFE = "failsafe"

    def __str__(self) -> str:
        return self.value


class EndKind(str, Enum):
    """How a planned segment ends (``SegmentPlan.goal``; ``Action.end_kind`` of the clip that ends it)."""

    STOP = "stop"
    PASS = "pass"
    TURN = "turn"
    TRAVERSE = "traverse"
    SLOW = "slow"
    """Slowed to a slower gait inside the segment (a gait-change clip), which then takes the corner."""

    def __str__(self) -> str:
        return self.value


__all__ = ["ActionKind", "ClipKind", "EndKind", "Foot", "StateKind", "TransferKind"]
