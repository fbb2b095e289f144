"""Derived figures, reported as info so designers see what the planner will assume.

D001 min-segment-length — the minimum path segment length: the space of the shortest stop (or
    ``settings.min_segment_m``). The path processor makes every segment at least this long.
D002 largest-space — the largest space any clip needs: how far ahead the planner must look.
"""

from __future__ import annotations

from collections.abc import Iterator

from ...animset.derived import largest_space, min_segment_length
from ...findings import Finding, Severity
from .base import Context, Family, Rule

MIN_SEGMENT = Rule("D001", "min-segment-length", Severity.INFO, "the minimum path segment length")
LARGEST = Rule("D002", "largest-space", Severity.INFO, "the largest space a clip needs")


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    seg = min_segment_length(a)
    if seg is not None:
        why = f"the shortest stop, '{seg.clip}'" if seg.clip else "settings.min_segment_m"
        yield ctx.finding(MIN_SEGMENT, f"minimum path segment: {seg.value:g} m ({why})", seg.path)
    big = largest_space(a)
    if big is not None:
        yield ctx.finding(LARGEST, f"largest space need: {big.value:g} m ('{big.clip}')", big.path)


FAMILY = Family("derived", (MIN_SEGMENT, LARGEST), check)
