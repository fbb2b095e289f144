"""Measured: hand-tweaked figures checked against the clip's own motion capture.

A clip may name its animation ``source`` (a BVH file, relative to the animation set's folder). The
validator then measures it (once per file content) and compares:

M001 measured-mismatch — the hand-tweaked space of a start, stop, turn, stance change or direct
    transition, a transfer's speed (against its loop clip), or a turn, differs from the measured
    figure by more than ``settings.measure_tolerance`` (a fraction; 0.25) or
    ``settings.measure_turn_tolerance_deg`` (20; angles compared round the circle, so 180 and -179
    agree). Reported at the hand value's line (warning).
M002 source-unreadable — the source file is missing or is not a readable BVH file (or has no joint of
    the clip's ``root:`` name).
M003 source-outside — the source path leaves the animation set's folder (through ``..`` or a link);
    allowed only with ``allow_sources_outside = true`` in the project configuration.
M004 measured-uncertain — the source's up axis, unit or root layout could not be read with
    confidence (``locomo measure`` says why); the figures M001 compares against may be off.
    Reported at the source's line (warning). The clip's entry can say what the file holds:
    ``up:`` (``x``, ``y``, ``z``, ``-x``, ``-y``, ``-z``), ``unit_scale:`` (metres per unit) and
    ``root:`` (the joint carrying the root motion); what it says is not doubted.
"""

from __future__ import annotations

from collections.abc import Iterator

from ...findings import Finding, Severity
from .base import Context, Family, Rule

MISMATCH = Rule("M001", "measured-mismatch", Severity.WARNING,
                "a hand-tweaked space, speed or turn disagrees with the clip's motion capture")
UNREADABLE = Rule("M002", "source-unreadable", Severity.ERROR, "a clip's source file cannot be measured")
OUTSIDE = Rule("M003", "source-outside", Severity.ERROR, "a clip's source file is outside the set's folder")
UNCERTAIN = Rule("M004", "measured-uncertain", Severity.WARNING,
                 "a clip's source could not be measured with confidence (axis, unit or root)")


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    sourced = {name: info for name, info in a.clips.items() if info.source}
    if not sourced:
        return
    from ...errors import UsageError
    from ...mocap import BvhError  # numpy and the BVH reader only when a clip has a source
    from ..sources import SourceProblem, resolve

    measured = {}
    for name, info in sourced.items():
        where = (*info.path, "source")
        source = resolve(ctx.doc.file, name, str(info.source), info.up, info.unit_scale, info.root,
                         ctx.allow_sources_outside)
        if source.problem is SourceProblem.LOOP:
            yield ctx.finding(UNREADABLE, f"source of clip '{name}' cannot be measured: a loop of symbolic links",
                              where, clip=name)
            continue
        if source.problem is SourceProblem.OUTSIDE:
            yield ctx.finding(OUTSIDE, f"source '{info.source}' of clip '{name}' leaves the animation set's folder; "
                              "move the file under it, or set allow_sources_outside = true in the project's "
                              "[tool.locomo]", where, clip=name)
            continue
        try:
            measured[name] = source.measure()
        except (BvhError, OSError, UsageError) as exc:  # UsageError: a root joint the file does not have
            yield ctx.finding(UNREADABLE, f"source of clip '{name}' cannot be measured: {exc}", where, clip=name)
            continue
        for doubt in measured[name].warnings:
            yield ctx.finding(UNCERTAIN, f"source of clip '{name}': {doubt}; the measured figures may be off",
                              where, clip=name)
    s = a.settings
    tol, turn_tol = s.measure_tolerance, s.measure_turn_tolerance_deg

    def rel(hand: float, got: float) -> float:
        return abs(hand - got) / max(abs(got), 1e-6)

    for action in a.actions():
        m = measured.get(action.clip)
        if m is None:
            continue
        if m.space_m > 0 and rel(action.space, m.space_m) > tol:
            yield ctx.finding(MISMATCH, f"'{action.clip}' claims {action.space:g} m of space but its source measures "
                              f"{m.space_m:.2f} m (tolerance {tol:.0%})", (*action.path, "space"), clip=action.clip)
        turn = getattr(action, "turn", None)
        if turn is not None and abs((turn - m.heading_change_deg + 180.0) % 360.0 - 180.0) > turn_tol:
            doc_path = (*action.path, "turn")
            yield ctx.finding(MISMATCH, f"'{action.clip}' turns {turn:+g} deg but its source turns "
                              f"{m.heading_change_deg:+.1f} deg (tolerance {turn_tol:g} deg)", doc_path,
                              clip=action.clip)
    for transfer in a.transfers.values():
        for clip in transfer.loop[:1]:
            m = measured.get(clip)
            if m is not None and m.speed_mps > 0 and rel(transfer.speed, m.speed_mps) > tol:
                yield ctx.finding(MISMATCH, f"'{transfer.name}' runs at {transfer.speed:g} m/s but its loop '{clip}' "
                                  f"measures {m.speed_mps:.2f} m/s (tolerance {tol:.0%})", (*transfer.path, "speed"),
                                  clip=clip)


FAMILY = Family("measured", (MISMATCH, UNREADABLE, OUTSIDE, UNCERTAIN), check)
