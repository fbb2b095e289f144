"""Coverage: gaps in what the set can do (warnings: the planner copes, but less well).

C001 start-directions — between the directions of a stance's starts into one transfer there is
    a gap wider than ``settings.start_direction_gap_deg``; starting that way needs a turn first.
    Fails:  starts at ``direction: 0`` and ``direction: 90`` only (a gap of 270 degrees)
    Passes: starts at ``direction: 0``, ``direction: 90``, ``direction: -90`` and ``direction: 180``
C002 turn-angles — between the turn angles a gait can take while moving (straight ahead counts as
    0) there is a gap wider than ``settings.turn_angle_gap_deg``; such corners need a stop.
C003 stop-on-each-foot — a gait cannot stop on one of its feet; stops then wait for that foot or
    need a big speed adjustment.
    Fails:  ``run_stop_l`` the only stop of ``run``
    Passes: ``run_stop_l`` and ``run_stop_r``
"""

from __future__ import annotations

from collections.abc import Iterator

from ...animset.derived import circular_gaps
from ...findings import Finding, Severity
from .base import Context, Family, Rule

W = Severity.WARNING
STARTS = Rule("C001", "start-directions", W, "a wide gap between a stance's start directions")
TURNS = Rule("C002", "turn-angles", W, "a wide gap between a gait's running turn angles")
FEET = Rule("C003", "stop-on-each-foot", W, "a gait cannot stop on one of its feet")


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    s = a.settings
    for stance in a.stances.values():
        by_transfer: dict[str, list[float]] = {}
        for start in stance.starts:
            by_transfer.setdefault(start.transfer, []).append(start.direction)
        for tname, directions in by_transfer.items():
            if tname not in a.transfers:
                continue  # R003 reports it
            gap, middle = circular_gaps(directions)
            if gap > s.start_direction_gap_deg + 1e-9:
                yield ctx.finding(STARTS, f"stance '{stance.name}' starts into '{tname}' leave a "
                                  f"{gap:.0f} deg gap around {middle:+.0f} deg (allowed "
                                  f"{s.start_direction_gap_deg:g}); add a start near "
                                  f"{middle:+.0f}", (*stance.path, "pretransfer"), key=True,
                                  state=f"stance:{stance.name}")
    for transfer in a.transfers.values():
        if transfer.kind != "gait":
            continue
        state = f"transfer:{transfer.name}"
        own = [p for p in transfer.posts if p.to.kind == "transfer" and p.to.name == transfer.name]
        if own:
            gap, middle = circular_gaps([0.0] + [p.turn for p in own])
            if gap > s.turn_angle_gap_deg + 1e-9:
                yield ctx.finding(TURNS, f"'{transfer.name}' turns leave a {gap:.0f} deg gap around "
                                  f"{middle:+.0f} deg (allowed {s.turn_angle_gap_deg:g}); add a "
                                  f"turn near {middle:+.0f} or corners there need a stop",
                                  (*transfer.path, "posttransfer"), key=True, state=state)
        feet = {p.entry_foot for p in transfer.posts if p.to.kind == "stance"}
        if feet:
            for foot in ("left", "right"):
                if foot not in feet:
                    yield ctx.finding(FEET, f"'{transfer.name}' has no stop entered on the {foot} "
                                      f"foot; add one so stops need no wait for the other foot",
                                      (*transfer.path, "posttransfer"), key=True, state=state)


FAMILY = Family("coverage", (STARTS, TURNS, FEET), check)
