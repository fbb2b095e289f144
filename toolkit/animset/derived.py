"""Figures derived from an animation set, shared by the validator (as info) and the compiler."""

from __future__ import annotations

from dataclasses import dataclass

from .model import AnimSet


@dataclass(frozen=True, slots=True)
class Figure:
    value: float
    clip: str | None
    path: tuple


def shortest_stop(animset: AnimSet) -> Figure | None:
    """The gait stop (posttransfer to a stance) that needs the least space."""
    best: Figure | None = None
    for transfer in animset.transfers.values():
        if transfer.kind != "gait":
            continue
        for post in transfer.posts:
            if post.to.kind == "stance" and (best is None or post.space < best.value):
                best = Figure(post.space, post.clip, post.path)
    return best


def min_segment_length(animset: AnimSet) -> Figure | None:
    """Minimum path segment length: ``settings.min_segment_m`` if set, else the shortest stop."""
    if animset.settings.min_segment_m is not None:
        return Figure(animset.settings.min_segment_m, None, ("settings", "min_segment_m"))
    return shortest_stop(animset)


def largest_space(animset: AnimSet) -> Figure | None:
    best: Figure | None = None
    for action in animset.actions():
        if best is None or action.space > best.value:
            best = Figure(action.space, action.clip, action.path)
    return best


def circular_gaps(angles: list[float]) -> tuple[float, float]:
    """Largest gap between angles on the circle (degrees) and the middle of that gap."""
    points = sorted({round(a % 360.0, 6) for a in angles})
    if not points:
        return 360.0, 0.0
    if len(points) == 1:
        return 360.0, _signed(points[0] + 180.0)
    gap, middle = 0.0, 0.0
    for i, p in enumerate(points):
        q = points[(i + 1) % len(points)] + (360.0 if i == len(points) - 1 else 0.0)
        if q - p > gap:
            gap, middle = q - p, p + (q - p) / 2.0
    return gap, _signed(middle)


def _signed(angle: float) -> float:
    a = angle % 360.0
    return a - 360.0 if a > 180.0 else a


def reachable_headings(turns: list[float], max_turns: int, step: float = 0.5) -> list[float]:
    """Headings reachable by chaining up to ``max_turns`` of the given turns (0 included)."""
    quant = {round((t % 360.0) / step) for t in turns}
    size = round(360.0 / step)
    seen = {0}
    frontier = {0}
    for _ in range(max_turns):
        frontier = {(h + t) % size for h in frontier for t in quant} - seen
        if not frontier:
            break
        seen |= frontier
    return [h * step for h in sorted(seen)]
