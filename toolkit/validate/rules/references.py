"""References: every name must name something, and every clip is used once.

R001 unknown-clip — a clip named in a stance, transfer or direct transition is not under ``clips:``.
    Fails:  ``idle: [stand_idel]`` (the clip under ``clips:`` is ``stand_idle``)
    Passes: ``idle: [stand_idle]``
R002 unknown-stance — a stance name (default_stance, a transfer's stance, a change's ``to``, a
    state ``{stance: X}``) that is not under ``stances:``.
R003 unknown-transfer — a transfer name (a start's ``transfer``, a state ``{transfer: X}``) that is
    not under ``transfers:``.
R004 duplicate-clip — one clip used by two entries; the compiled tables have one row per clip.
    Fails:  ``- {clip: run_stop_l, to: {stance: stand}, space: 2.4, entry_foot: right}`` beside the
        left-foot stop that plays ``run_stop_l`` already
    Passes: ``- {clip: run_stop_r, to: {stance: stand}, space: 2.4, entry_foot: right}``
R005 unused-clip — a clip under ``clips:`` that no entry uses (warning).
R006 failsafe-entry — a fail-safe list names a clip that is not a direct transition from the
    stance to itself, or a "turn" that does not turn / a "step" that does not move.
R007 then-mismatch — a not-final clip's ``then`` names a clip that does not start where it ends.
R008 traversal-fields — a traversal without ``flag`` and ``distance``, or a gait with them.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

from ...animset.model import Direct, StateRef, action_source
from ...findings import Finding, Severity, closest_name
from .base import Context, Family, Rule

E, W = Severity.ERROR, Severity.WARNING
UNKNOWN_CLIP = Rule("R001", "unknown-clip", E, "a clip name that is not under clips:")
UNKNOWN_STANCE = Rule("R002", "unknown-stance", E, "a stance name that is not under stances:")
UNKNOWN_TRANSFER = Rule("R003", "unknown-transfer", E, "a transfer name not under transfers:")
DUPLICATE_CLIP = Rule("R004", "duplicate-clip", E, "one clip used by two entries")
UNUSED_CLIP = Rule("R005", "unused-clip", W, "a clip under clips: that nothing uses")
FAILSAFE_ENTRY = Rule("R006", "failsafe-entry", E,
                      "a fail-safe names a clip that is not a turn/step of that stance")
THEN_MISMATCH = Rule("R007", "then-mismatch", E,
                     "a not-final clip's 'then' names a clip that does not start where it ends")
TRAVERSAL_FIELDS = Rule("R008", "traversal-fields", E,
                        "a traversal lacks flag/distance, or a gait has them")


def _suggest(name: str, options: list[str]) -> str:
    close = closest_name(name, options)
    return f"; did you mean '{close}'?" if close else ""


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    clip_names = list(a.clips)
    stance_names = list(a.stances)
    transfer_names = list(a.transfers)

    def clip_ref(name: str, path: tuple) -> Iterator[Finding]:
        if name not in a.clips:
            yield replace(ctx.finding(UNKNOWN_CLIP, f"clip '{name}' is not defined under clips:; add it "
                                      f"there with its duration{_suggest(name, clip_names)}", path, clip=name),
                          suggestion=closest_name(name, clip_names))

    def stance_ref(name: str, path: tuple) -> Iterator[Finding]:
        if name not in a.stances:
            yield replace(ctx.finding(UNKNOWN_STANCE, f"stance '{name}' is not defined under stances: "
                                      f"(known: {', '.join(stance_names)}){_suggest(name, stance_names)}",
                                      path), suggestion=closest_name(name, stance_names))

    def transfer_ref(name: str, path: tuple) -> Iterator[Finding]:
        if name not in a.transfers:
            known = ", ".join(transfer_names) or "none"
            yield replace(ctx.finding(UNKNOWN_TRANSFER, f"transfer '{name}' is not defined under "
                                      f"transfers: (known: {known}){_suggest(name, transfer_names)}", path),
                          suggestion=closest_name(name, transfer_names))

    def state_ref(state: StateRef, path: tuple) -> Iterator[Finding]:
        if state.kind == "stance":
            yield from stance_ref(state.name, (*path, "stance"))
        else:
            yield from transfer_ref(state.name, (*path, "transfer"))

    yield from stance_ref(a.default_stance, ("default_stance",))

    uses: dict[str, tuple] = {}

    def use(name: str, path: tuple) -> Iterator[Finding]:
        yield from clip_ref(name, path)
        if name in uses:
            first = ctx.doc.mark(uses[name])
            yield ctx.finding(DUPLICATE_CLIP, f"clip '{name}' is already used at line {first.line}; "
                              "each entry needs a clip of its own (copy the clip under a new name)",
                              path, clip=name, related=((first.line, first.column),))
        else:
            uses[name] = path

    for stance in a.stances.values():
        for i, name in enumerate(stance.idle):
            yield from use(name, (*stance.path, "idle", i))
        for start in stance.starts:
            yield from use(start.clip, (*start.path, "clip"))
            yield from transfer_ref(start.transfer, (*start.path, "transfer"))
        for change in stance.changes:
            yield from use(change.clip, (*change.path, "clip"))
            yield from stance_ref(change.to, (*change.path, "to"))
    for transfer in a.transfers.values():
        yield from stance_ref(transfer.stance, (*transfer.path, "stance"))
        for i, name in enumerate(transfer.loop):
            yield from use(name, (*transfer.path, "loop", i))
        for post in transfer.posts:
            yield from use(post.clip, (*post.path, "clip"))
            yield from state_ref(post.to, (*post.path, "to"))
        if transfer.kind == "traversal":
            missing = [k for k, v in (("flag", transfer.flag), ("distance", transfer.distance))
                       if v is None]
            if missing:
                yield ctx.finding(TRAVERSAL_FIELDS, f"traversal '{transfer.name}' needs "
                                  f"{' and '.join(missing)}: the path flag that asks for it and the "
                                  "distance it covers", transfer.path, key=True,
                                  state=f"transfer:{transfer.name}")
        else:
            for k, v in (("flag", transfer.flag), ("distance", transfer.distance)):
                if v is not None:
                    yield ctx.finding(TRAVERSAL_FIELDS, f"'{k}' only applies to traversals; add "
                                      f"'kind: traversal' to '{transfer.name}' or remove '{k}'",
                                      (*transfer.path, k), key=True,
                                      state=f"transfer:{transfer.name}")
    for direct in a.direct:
        yield from use(direct.clip, (*direct.path, "clip"))
        yield from state_ref(direct.source, (*direct.path, "from"))
        yield from state_ref(direct.to, (*direct.path, "to"))

    by_clip = {act.clip: act for act in a.actions()}
    for stance in a.stances.values():
        own = StateRef("stance", stance.name)
        for group, names in (("turn", stance.failsafe_turn), ("step", stance.failsafe_step)):
            for i, name in enumerate(names):
                path = (*stance.path, "failsafe", group, i)
                if name not in a.clips:
                    yield from clip_ref(name, path)
                    continue
                act = by_clip.get(name)
                if not isinstance(act, Direct) or act.source != own or act.to != own:
                    yield ctx.finding(FAILSAFE_ENTRY, f"fail-safe {group} '{name}' must be a direct "
                                      f"transition from {{stance: {stance.name}}} to itself; list it "
                                      "under direct: with those from/to", path, clip=name)
                elif group == "turn" and abs(act.turn) < 1e-9:
                    yield ctx.finding(FAILSAFE_ENTRY, f"fail-safe turn '{name}' does not turn "
                                      "(turn: 0); list it under step or give it its turn", path,
                                      clip=name)
                elif group == "step" and act.displacement == (0.0, 0.0):
                    yield ctx.finding(FAILSAFE_ENTRY, f"fail-safe step '{name}' does not move "
                                      "(displacement [0, 0]); give it its displacement", path,
                                      clip=name)

    for transfer in a.transfers.values():
        for post in transfer.posts:
            for i, name in enumerate(post.then):
                path = (*post.path, "then", i)
                if name not in a.clips:
                    yield from clip_ref(name, path)
                    continue
                nxt = by_clip.get(name)
                if nxt is None:
                    yield ctx.finding(THEN_MISMATCH, f"'{name}' is not an entry (start, change, "
                                      "posttransfer or direct transition) and cannot follow "
                                      f"'{post.clip}'", path, clip=post.clip)
                elif action_source(nxt) != post.to:
                    yield ctx.finding(THEN_MISMATCH, f"'{name}' starts in {action_source(nxt)} but "
                                      f"'{post.clip}' ends in {post.to}; pick a clip that starts "
                                      "there", path, clip=post.clip)
            if post.final and post.then:
                yield ctx.finding(THEN_MISMATCH, f"'{post.clip}' is final, so its 'then' is ignored; "
                                  "set 'final: false' or remove 'then'", (*post.path, "then"),
                                  clip=post.clip, key=True)

    for name, info in a.clips.items():
        if name not in uses:
            yield ctx.finding(UNUSED_CLIP, f"clip '{name}' is defined but no stance, transfer or "
                              "direct transition uses it; use it or remove it", info.path, key=True,
                              clip=name)


FAMILY = Family("references", (UNKNOWN_CLIP, UNKNOWN_STANCE, UNKNOWN_TRANSFER, DUPLICATE_CLIP,
                               UNUSED_CLIP, FAILSAFE_ENTRY, THEN_MISMATCH, TRAVERSAL_FIELDS), check)
