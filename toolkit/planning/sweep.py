"""How far the motion through a corner strays inside it: the arc a gait passes a corner along, and
the curve a turning clip sweeps, measured from the path.

The planner holds each against the room the walkable area leaves at the corner (``Planner.plan``'s
``room``: per path point, how far inside the corner the character's centre may go with its whole
disc still inside); playback follows the same arc (``pass_arc``), so that what the planner checked
is what is played.

- **Passed corner** (``EndKind.PASS``): the line, an arc of the gait's radius (``costs.arc_radius``)
  tangent to both segments, the next line. Its tangent length is ``radius * tan(turn / 2)``, at most
  half of either segment (a shorter radius where it would not fit); the arc's middle lies
  ``radius * (1 - cos(turn / 2))`` from the path, plus what steering toward it from
  ``ARC_LOOKAHEAD_M`` ahead cuts off (``ARC_PURSUIT_M``).
- **Turning clip**: the quadratic curve from its start (``before`` ahead of the corner) through the
  corner to its end (``after`` past it), as ``playback.along_path`` plays it; with equal run-in and
  run-out ``h`` its middle lies ``h / 4 * |sin(turn)|`` from the path, the farthest it goes.
"""

from __future__ import annotations

import math

ARC_LOOKAHEAD_M = 0.3
"""A transfer that passes a corner steers toward the point this far ahead on its arc."""
ARC_PURSUIT_M = 0.02
"""What steering toward a point ``ARC_LOOKAHEAD_M`` ahead on an arc cuts inside it, at most: about
``lookahead^2 / (8 radius)`` (0.011 m at a radius of 1 m), with a margin."""


def pass_arc(radius: float, turn_deg: float, len0: float, len1: float) -> tuple[float, float]:
    """The arc a corner turning ``turn_deg`` between segments of ``len0`` and ``len1`` metres is
    passed along by a gait of arc ``radius``: (tangent length, radius played); (0, 0) for no turn."""
    half = math.radians(abs(turn_deg)) / 2.0
    if half < 1e-9 or radius <= 0.0:
        return 0.0, 0.0
    tangent = radius * math.tan(half)
    cap = 0.5 * min(len0, len1)
    if tangent > cap:  # a tighter arc where the gait's does not fit between the corners
        return cap, cap / math.tan(half)
    return tangent, radius


def pass_cut(radius: float, turn_deg: float, len0: float, len1: float) -> float:
    """How far inside a passed corner the character's centre goes (metres from the path)."""
    _tangent, played = pass_arc(radius, turn_deg, len0, len1)
    if played <= 0.0:
        return 0.0
    return played * (1.0 - math.cos(math.radians(abs(turn_deg)) / 2.0)) + ARC_PURSUIT_M


def turn_cut(before: float, after: float, turn_deg: float) -> float:
    """How far inside the corner a turning clip's curve goes (metres from the path): its middle,
    ``h / 4 * |sin(turn)|`` for the equal run-in and run-out ``h`` the planner gives it (the larger
    of the two when they differ)."""
    return max(before, after) / 4.0 * abs(math.sin(math.radians(turn_deg)))


__all__ = ["ARC_LOOKAHEAD_M", "ARC_PURSUIT_M", "pass_arc", "pass_cut", "turn_cut"]
