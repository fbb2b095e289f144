"""Fail-safes: in every stance the character can always turn toward a target and step there.

F001 failsafe-turn — the stance's fail-safe turns (chained up to ``settings.failsafe_max_turns``)
    must bring the character within ``settings.failsafe_turn_tolerance_deg`` of any heading.
    Fails:  ``turn: [stand_turn_l90]`` with ``failsafe_max_turns: 1`` (only 0 and +90 reachable)
    Fails:  ``turn: [stand_turn_l90, stand_turn_r90, stand_turn_180]`` at
        ``failsafe_turn_tolerance_deg: 25`` (+45 is 45 degrees from the nearest reachable heading)
    Passes: ``turn: [stand_turn_l45, stand_turn_r45, stand_turn_l90, stand_turn_r90, stand_turn_180]`` at
        ``failsafe_turn_tolerance_deg: 25`` (every heading within 22.5 degrees)
F002 failsafe-step — the stance needs a fail-safe step that moves more than 0 and at most
    ``settings.failsafe_step_max_m``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from ...animset.derived import circular_gaps, reachable_headings
from ...animset.model import Direct
from ...findings import Finding, Severity
from .base import Context, Family, Rule

TURN = Rule("F001", "failsafe-turn", Severity.ERROR,
            "a stance's fail-safe turns cannot reach every heading within the tolerance")
STEP = Rule("F002", "failsafe-step", Severity.ERROR, "a stance has no short fail-safe step")


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    s = a.settings
    direct = {d.clip: d for d in a.direct}
    for stance in a.stances.values():
        state = f"stance:{stance.name}"
        turns = [direct[c].turn for c in stance.failsafe_turn if c in direct]
        where = (*stance.path, "failsafe") if stance.failsafe_turn or stance.failsafe_step \
            else stance.path
        if not turns:
            yield ctx.finding(TURN, f"stance '{stance.name}' has no fail-safe turn; add turn-in-place "
                              "clips under direct: and list them in failsafe: {turn: [...]}",
                              where, key=True, state=state)
        else:
            headings = reachable_headings(turns, s.failsafe_max_turns)
            gap, worst = circular_gaps(headings)
            if gap > 2 * s.failsafe_turn_tolerance_deg + 1e-9:
                yield ctx.finding(TURN, f"stance '{stance.name}': with up to "
                                  f"{s.failsafe_max_turns} fail-safe turns a heading of "
                                  f"{worst:+.0f} deg is {gap / 2:.0f} deg away from the nearest "
                                  f"reachable one (tolerance {s.failsafe_turn_tolerance_deg:g}); add "
                                  f"a turn near {worst:+.0f}", (*stance.path, "failsafe", "turn"),
                                  key=True, state=state)
        steps: list[tuple[str, Direct]] = [(c, direct[c]) for c in stance.failsafe_step
                                           if c in direct]
        lengths = [(math.hypot(*d.displacement), c) for c, d in steps]
        good = [c for length, c in lengths if 0 < length <= s.failsafe_step_max_m + 1e-9]
        if not steps:
            yield ctx.finding(STEP, f"stance '{stance.name}' has no fail-safe step; add a short step "
                              "under direct: and list it in failsafe: {step: [...]}", where,
                              key=True, state=state)
        elif not good:
            longest = min(length for length, _ in lengths)
            yield ctx.finding(STEP, f"stance '{stance.name}': the shortest fail-safe step moves "
                              f"{longest:.2f} m, more than failsafe_step_max_m "
                              f"({s.failsafe_step_max_m:g} m); add a shorter step",
                              (*stance.path, "failsafe", "step"), key=True, state=state)


FAMILY = Family("failsafe", (TURN, STEP), check)
