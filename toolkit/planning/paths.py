"""Many characters and their paths as flat arrays: what the batch driver plans over.

A game keeps its characters and their paths in flat arrays; so does the batch driver. ``PathTable``
holds many paths' segments (geometry computed exactly as ``Segment`` computes it, flags as bits)
and ``CharacterBatch`` many characters' states. The one-character search reads a path's figures in
the same form (``PathTable.from_segments`` of one path) for the look-ahead both drivers share.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .model import CharacterState, Segment

CROUCH, NO_RUN, WALK, STOP, FAILSAFE, JUMP = 1, 2, 4, 8, 16, 32
FLAG_BITS = {"crouch": CROUCH, "no_run": NO_RUN, "walk": WALK, "stop": STOP, "failsafe": FAILSAFE, "jump": JUMP}
"""The flags the planner reads, as bits (other flags do not change a plan)."""
GAIT_FLAGS = CROUCH | NO_RUN | WALK


def flag_bits(flags: frozenset[str]) -> int:
    bits = 0
    for name in flags:
        bits |= FLAG_BITS.get(name, 0)
    return bits


@dataclass
class PathTable:
    """Many paths' segments in flat arrays. Path p's segments are rows ``first[p]`` to
    ``first[p] + count[p] - 1``; ``segments[p]`` keeps them as ``Segment`` objects (for the
    characters planned one at a time and for reading plans back)."""

    segments: list[list[Segment]]
    first: np.ndarray
    count: np.ndarray
    start: np.ndarray
    end: np.ndarray
    length: np.ndarray
    heading: np.ndarray
    ux: np.ndarray
    uy: np.ndarray
    flags: np.ndarray
    end_flags: np.ndarray
    index: np.ndarray | None = None
    """Each segment's ``Segment.index`` (None: its place in its path)."""
    bounded: bool = field(init=False)
    """Every heading in [-180, 180] (as ``Segment`` makes them)."""
    start_x: np.ndarray = field(init=False)
    start_y: np.ndarray = field(init=False)
    end_x: np.ndarray = field(init=False)
    end_y: np.ndarray = field(init=False)
    """The coordinates apart (what planning gathers from; cheaper than pairs of indices)."""

    def __post_init__(self) -> None:
        self.bounded = bool(((self.heading >= -180.0) & (self.heading <= 180.0)).all())
        self.start_x, self.start_y = self.start[:, 0].copy(), self.start[:, 1].copy()
        self.end_x, self.end_y = self.end[:, 0].copy(), self.end[:, 1].copy()

    @classmethod
    def from_segments(cls, paths: Sequence[list[Segment]]) -> PathTable:
        flat = [s for segs in paths for s in segs]
        count = np.array([len(segs) for segs in paths], dtype=np.int64)
        first = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.int64) if len(paths) else np.zeros(0, np.int64)
        if flat:
            geo = np.array([(s[1][0], s[1][1], s[2][0], s[2][1], s[5], s[6], s[7], s[8]) for s in flat],
                           dtype=np.float64)
        else:
            geo = np.zeros((0, 8))
        bits: dict[frozenset[str], int] = {}

        def b(f: frozenset[str]) -> int:
            if f not in bits:
                bits[f] = flag_bits(f)
            return bits[f]

        flags = np.array([b(s[3]) for s in flat], dtype=np.int64)
        end_flags = np.array([b(s[4]) for s in flat], dtype=np.int64)
        index = np.array([s[0] for s in flat], dtype=np.int64)
        return cls(list(paths), first, count, geo[:, 0:2], geo[:, 2:4], geo[:, 4].copy(), geo[:, 5].copy(),
                   geo[:, 6].copy(), geo[:, 7].copy(), flags, end_flags, index)


@dataclass
class CharacterBatch:
    """Many characters' states (the fields of ``CharacterState``) and where on which path they are."""

    state: np.ndarray
    position: np.ndarray
    facing: np.ndarray
    heading: np.ndarray
    moving: np.ndarray
    phase: np.ndarray
    offset: np.ndarray
    path: np.ndarray
    segment: np.ndarray
    """Index of the segment to plan, within its path."""
    bounded: bool = field(init=False)
    """Every facing in [-180, 180] (as the planner leaves them)."""

    def __post_init__(self) -> None:
        self.bounded = bool(((self.facing >= -180.0) & (self.facing <= 180.0)).all())

    @classmethod
    def from_states(cls, states: Sequence[CharacterState], path: Sequence[int], segment: Sequence[int],
                    ) -> CharacterBatch:
        n = len(states)
        rows = np.array([(s[0], s[1][0], s[1][1], s[2], s[3], s[4], s[5], s[6]) for s in states],
                        dtype=np.float64).reshape(n, 8)
        return cls(rows[:, 0].astype(np.int64), rows[:, 1:3], rows[:, 3], rows[:, 4], rows[:, 5].astype(bool),
                   rows[:, 6], rows[:, 7], np.asarray(path, dtype=np.int64), np.asarray(segment, dtype=np.int64))

    def character(self, k: int) -> CharacterState:
        x, y = self.position[k].tolist()
        return CharacterState(int(self.state[k]), (x, y), float(self.facing[k]), float(self.heading[k]),
                              bool(self.moving[k]), float(self.phase[k]), float(self.offset[k]))

    def __len__(self) -> int:
        return len(self.state)


__all__ = ["CROUCH", "FAILSAFE", "FLAG_BITS", "GAIT_FLAGS", "JUMP", "NO_RUN", "STOP", "WALK", "CharacterBatch",
           "PathTable", "flag_bits"]
