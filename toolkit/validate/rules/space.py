"""Space: the hand-tweaked space of every clip must be plausible.

P001 space-too-large — a clip needs more than ``settings.max_space_m`` (warning): is it metres?
P002 space-below-displacement — a direct transition moves farther than the space it claims.
    Fails:  ``displacement: [1.2, 0.0], space: 0.8``
    Passes: ``displacement: [1.2, 0.0], space: 1.3``
P003 implausible-acceleration — a start or stop reaches or leaves its transfer's speed within its
    space harder than ``settings.max_accel_mps2`` (v^2 / 2s), a sign the space is too small.
P004 cycle-mismatch — a loop clip is not a whole number of foot cycles long, or a traversal's
    clip does not last distance / speed (warning): foot phases and timing would drift.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from ...findings import Finding, Severity
from .base import Context, Family, Rule

TOO_LARGE = Rule("P001", "space-too-large", Severity.WARNING, "a clip needs implausibly much space")
BELOW = Rule("P002", "space-below-displacement", Severity.ERROR,
             "a direct transition moves farther than its space")
ACCEL = Rule("P003", "implausible-acceleration", Severity.WARNING,
             "a start or stop would need an implausible acceleration")
CYCLE = Rule("P004", "cycle-mismatch", Severity.WARNING,
             "a loop clip is not a whole number of cycles long")


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    s = a.settings
    for action in a.actions():
        if action.space > s.max_space_m:
            yield ctx.finding(TOO_LARGE, f"'{action.clip}' needs {action.space:g} m, more than "
                              f"max_space_m ({s.max_space_m:g} m); check the figure is metres",
                              (*action.path, "space"), clip=action.clip)
    for direct in a.direct:
        moved = math.hypot(*direct.displacement)
        if moved > direct.space + 1e-9:
            yield ctx.finding(BELOW, f"'{direct.clip}' moves {moved:.2f} m but claims only "
                              f"{direct.space:g} m of space; set space to at least {moved:.2f}",
                              (*direct.path, "space"), clip=direct.clip)
    for stance in a.stances.values():
        for start in stance.starts:
            transfer = a.transfers.get(start.transfer)
            if transfer is None:
                continue
            accel = transfer.speed ** 2 / (2 * start.space)
            if accel > s.max_accel_mps2:
                yield ctx.finding(ACCEL, f"'{start.clip}' reaches {transfer.speed:g} m/s within "
                                  f"{start.space:g} m: {accel:.1f} m/s^2 (max {s.max_accel_mps2:g}); "
                                  f"it needs about {transfer.speed ** 2 / (2 * s.max_accel_mps2):.2f}"
                                  " m", (*start.path, "space"), clip=start.clip)
    for transfer in a.transfers.values():
        for post in transfer.posts:
            if post.to.kind != "stance":
                continue
            decel = transfer.speed ** 2 / (2 * post.space)
            if decel > s.max_accel_mps2:
                yield ctx.finding(ACCEL, f"'{post.clip}' stops from {transfer.speed:g} m/s within "
                                  f"{post.space:g} m: {decel:.1f} m/s^2 (max {s.max_accel_mps2:g}); "
                                  f"it needs about {transfer.speed ** 2 / (2 * s.max_accel_mps2):.2f}"
                                  " m", (*post.path, "space"), clip=post.clip)
        for i, name in enumerate(transfer.loop):
            info = a.clips.get(name)
            if info is None:
                continue
            path = (*transfer.path, "loop", i)
            if transfer.kind == "gait":
                cycles = info.duration / transfer.cycle.length
                if not math.isfinite(cycles) or round(cycles) < 1 or \
                        abs(cycles - round(cycles)) > 0.02 * max(1, round(cycles)):
                    yield ctx.finding(CYCLE, f"loop '{name}' lasts {info.duration:g} s = "
                                      f"{cycles:.2f} cycles of {transfer.cycle.length:g} s; a loop "
                                      "must hold a whole number of cycles", path, clip=name)
            elif transfer.distance is not None:
                expected = transfer.distance / transfer.speed
                if abs(info.duration - expected) > 0.1 * expected:
                    yield ctx.finding(CYCLE, f"traversal clip '{name}' lasts {info.duration:g} s but "
                                      f"covering {transfer.distance:g} m at {transfer.speed:g} m/s "
                                      f"takes {expected:.2f} s", path, clip=name)


FAMILY = Family("space", (TOO_LARGE, BELOW, ACCEL, CYCLE), check)
