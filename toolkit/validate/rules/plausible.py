"""Plausible values: figures inside the schema's ranges that no designer could mean.

The schema bounds every figure from above and keeps it positive, but ``speed: 1e-300`` is positive:
it validates, compiles, and plans a move of 2.7e301 seconds. This rule puts a floor (and, where the
schema has none, a ceiling) under the figures of the physical world a clip lives in.

V001 implausible-value — a figure outside what a character does (the ranges, from ``RANGES``, are
    listed below).

    Fails:  ``speed: 1e-300``, ``duration: 0.000001``, ``displacement: [1e-9, 0]``
    Passes: ``speed: 1.4``, ``duration: 0.7``, ``displacement: [0.6, 0]``
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from ... import plausible as P
from ...findings import Finding, Severity
from .base import Context, Family, Rule

IMPLAUSIBLE = Rule("V001", "implausible-value", Severity.ERROR,
                   "a figure no character could mean (a speed of 1e-300 m/s, a clip shorter than a frame)")

_ANY = object()
_SPACES = (("stances", _ANY, "pretransfer", _ANY, "space"), ("stances", _ANY, "changes", _ANY, "space"),
           ("transfers", _ANY, "posttransfer", _ANY, "space"), ("direct", _ANY, "space"))
_ANGLES = (("stances", _ANY, "pretransfer", _ANY, "direction"), ("stances", _ANY, "changes", _ANY, "turn"),
           ("transfers", _ANY, "posttransfer", _ANY, "turn"), ("direct", _ANY, "turn"))

# (where, low, high, zero allowed, unit, what it is); the ranges are toolkit.plausible's, shared with
# the check of compiled tables.
def _at(where: tuple[Any, ...], rng: P.Plausible, zero_ok: bool = False
        ) -> tuple[tuple[Any, ...], float, float, bool, str, str]:
    return where, rng.low, rng.high, zero_ok, rng.unit, rng.what


RANGES: tuple[tuple[tuple[Any, ...], float, float, bool, str, str], ...] = (
    _at(("clips", _ANY, "duration"), P.DURATION),
    _at(("transfers", _ANY, "speed"), P.SPEED),
    _at(("transfers", _ANY, "cycle", "length"), P.CYCLE),
    _at(("transfers", _ANY, "distance"), P.DISTANCE),
    _at(("transfers", _ANY, "limits", "speed_scale", _ANY), P.SPEED_SCALE),
    _at(("transfers", _ANY, "limits", "playback_rate", _ANY), P.PLAYBACK_RATE),
    _at(("transfers", _ANY, "limits", "rate_change_per_s"), P.RATE_CHANGE),
    *(_at(where, P.SPACE) for where in _SPACES),
    _at(("direct", _ANY, "displacement", _ANY), P.DISPLACEMENT, zero_ok=True),
    *(_at(where, P.ANGLE, zero_ok=True) for where in _ANGLES),
    _at(("settings", "max_space_m"), P.MAX_SPACE),
    _at(("settings", "max_accel_mps2"), P.MAX_ACCEL),
    _at(("settings", "min_segment_m"), P.MIN_SEGMENT),
)


def _values(node: Any, pattern: tuple[Any, ...], path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    """(path, value) of every value of the document at ``pattern`` (``_ANY`` matches any key or index)."""
    if not pattern:
        yield path, node
        return
    step, rest = pattern[0], pattern[1:]
    if isinstance(node, dict):
        keys = node.keys() if step is _ANY else ([step] if step in node else [])
        for key in keys:
            yield from _values(node[key], rest, (*path, key))
    elif isinstance(node, list) and step is _ANY:
        for i, item in enumerate(node):
            yield from _values(item, rest, (*path, i))


def check(ctx: Context) -> Iterator[Finding]:
    data = ctx.doc.data
    for where, low, high, zero_ok, unit, what in RANGES:
        for path, value in _values(data, where):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                continue  # the schema reports what is not a number
            size = abs(value)
            if (zero_ok and size == 0) or low <= size <= high:
                continue
            clip = path[1] if path[0] == "clips" else None
            shown = f"{value:g} {unit}".strip()
            yield ctx.finding(IMPLAUSIBLE, f"{'.'.join(map(str, path))} is {shown}: implausible for {what}; "
                              f"a character's figures lie between {low:.3g} and {high:g} {unit}".rstrip(),
                              path, clip=clip)


def _ranges_text() -> str:
    rows = []
    for where, low, high, zero_ok, unit, what in RANGES:
        name = ".".join("*" if step is _ANY else str(step) for step in where)
        rows.append(f"    {name:<44} {'0, or ' if zero_ok else ''}{low:.3g} to {high:g} {unit}".rstrip()
                    + f"  ({what})")
    return "Plausible ranges:\n\n" + "\n".join(rows) + "\n"


__doc__ = (__doc__ or "") + "\n" + _ranges_text()

FAMILY = Family("plausible", (IMPLAUSIBLE,), check)
