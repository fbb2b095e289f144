"""One frame's planning budget as each piece of work reads it: the rule that bounds a frame.

A frame may take its budget and at most ``OVERRUN_MS`` more **as long as no piece of work takes
more than ``MISS`` times its estimate**: a piece (a path search's call, a search begun, a path read
back and delivered, a stack request, a scheduler slice) with estimate ``e`` is started at elapsed
time ``t`` only when

    t + e <= budget                      (it fits what is left), and
    t + MISS * e <= budget + OVERRUN_MS  (a miss of MISS times cannot take the frame past the limit),

and the clock is read again after it, so what starts next is sized from the room actually left.
Near the end of a frame only small pieces start (with 0.3 ms left, none estimated above 0.17 ms;
with 0.05 left, none above 0.05), so a frame ends at ``budget + OVERRUN_MS`` at worst without
stopping short of its budget. ``Deadline.startable_ms`` is the largest estimate that may start.

Exceptions, by design (each said where it is decided): a moving character's stack never waits
(``Scheduler``: those queued are planned first in the frame, whatever they cost; those a path
delivered during the frame made are planned at its end, after the paths, whatever they cost: the
rule does not reserve room for them, so a frame whose paths bring moving stacks may end past
``budget + OVERRUN_MS`` by their cost, ~0.1 ms each in issue 15's crowd; a review built a frame of
4.8 ms on a 4 ms budget from them with every piece on its estimate), the first slice of a frame
runs whatever its estimate (a job larger than any room must run some time: alone), and the head
of a queue that has waited ``FORCE_AFTER`` frames runs (no starvation); in each of those only the
first piece is exempt, a sliced job's later pieces are held to the rule.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

MISS = 3.0
"""How many times its estimate a piece of work may take with the frame still within
``OVERRUN_MS`` of its budget (in issue 15's crowd a search call after a stack batch ran 2-3 times
its estimate an expansion)."""
OVERRUN_MS = 0.2
"""What a frame may take beyond its budget when no piece misses its estimate by more than
``MISS`` times (issue 15: a 4 ms budget, never above 4.5 ms: 0.3 ms of margin left for a miss larger
than that)."""


def startable(left_ms: float, overrun_ms: float = OVERRUN_MS, miss: float = MISS) -> float:
    """The largest estimate a piece may have to start with ``left_ms`` of the budget left."""
    return min(left_ms, (left_ms + overrun_ms) / miss)


@dataclass
class Deadline:
    """One frame's budget on its clock: started at ``start`` (the clock's seconds), ``budget_ms`` long."""

    clock: Callable[[], float]
    start: float
    budget_ms: float
    overrun_ms: float = OVERRUN_MS
    miss: float = MISS

    def left_ms(self, now: float | None = None) -> float:
        """What is left of the budget (ms; negative once it is spent)."""
        return self.budget_ms - ((self.clock() if now is None else now) - self.start) * 1000.0

    def startable_ms(self, now: float | None = None) -> float:
        """The largest estimate a piece may have to start now (``now``: a clock reading just taken)."""
        return startable(self.left_ms(now), self.overrun_ms, self.miss)

    def allows(self, estimate_ms: float, now: float | None = None) -> bool:
        """Whether a piece of work estimated at ``estimate_ms`` may start now (the module's rule)."""
        return estimate_ms <= self.startable_ms(now)
