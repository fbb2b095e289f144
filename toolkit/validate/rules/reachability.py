"""Reachability: no state the character cannot get into, none it cannot get out of.

Runs on the networkx state graph of the set (states are nodes, clips are edges).

G001 unreachable-state — a stance or transfer that no chain of clips reaches from the default
    stance: its clips can never play. Add a start, change or turn that leads there.
G002 trap-state — a state from which the default stance can never be reached again: a pose the
    character could be stuck in. Add a stop, a stance change or a direct transition out of it.
G003 endless-not-final — a not-final posttransfer whose ``then`` chain never reaches a final clip.
G004 transfer-without-stop — a gait with no clip that ends in a stance (it can never stop).
G005 stance-without-start — a stance with no start clip (warning): the character moves from it only
    by fail-safe steps, or by changing stance first.
"""

from __future__ import annotations

from collections.abc import Iterator

import networkx as nx

from ...animset.graph import default_state
from ...animset.model import StateRef
from ...findings import Finding, Severity
from .base import Context, Family, Rule

E, W = Severity.ERROR, Severity.WARNING
UNREACHABLE = Rule("G001", "unreachable-state", E, "a state no clip chain reaches from the default stance")
TRAP = Rule("G002", "trap-state", E, "a state from which the default stance cannot be reached")
ENDLESS = Rule("G003", "endless-not-final", E, "a not-final chain that never reaches a final clip")
NO_STOP = Rule("G004", "transfer-without-stop", E, "a gait that no clip brings to a stance")
NO_START = Rule("G005", "stance-without-start", W, "a stance with no start clip")


def _path_of(ctx: Context, state: StateRef) -> tuple:
    return ("stances" if state.kind == "stance" else "transfers", state.name)


def check(ctx: Context) -> Iterator[Finding]:
    a = ctx.animset
    graph = ctx.graph
    home = default_state(a)
    if home not in graph:
        return  # R002 reports the unknown default stance
    reachable = nx.descendants(graph, home) | {home}
    returns = nx.ancestors(graph, home) | {home}
    for state in graph.nodes:
        label = f"{state.kind} '{state.name}'"
        if state not in reachable:
            yield ctx.finding(UNREACHABLE, f"{label} cannot be reached from the default stance "
                              f"'{home.name}'; add a clip that leads into it", _path_of(ctx, state),
                              key=True, state=str(state))
        if state not in returns:
            yield ctx.finding(TRAP, f"from {label} the character can never get back to stance "
                              f"'{home.name}': a pose it could be stuck in; add a stop, stance "
                              "change or direct transition out of it", _path_of(ctx, state),
                              key=True, state=str(state))

    # Not-final chains: a clip terminates when it is final or one of its 'then' clips terminates.
    posts = {p.clip: p for t in a.transfers.values() for p in t.posts}
    actions = {act.clip for act in a.actions()}
    ends = {c for c in actions if not (c in posts and not posts[c].final)}
    changed = True
    while changed:
        changed = False
        for clip, post in posts.items():
            if clip not in ends and any(n in ends for n in post.then):
                ends.add(clip)
                changed = True
    for clip, post in posts.items():
        if not post.final and clip not in ends:
            yield ctx.finding(ENDLESS, f"not-final clip '{clip}' never leads to a final clip through "
                              "its 'then' chain; end the chain with a final clip",
                              (*post.path, "then") if post.then else post.path, clip=clip,
                              key=bool(post.then))

    for transfer in a.transfers.values():
        if transfer.kind != "gait":
            continue
        node = StateRef("transfer", transfer.name)
        stops = [d for _, d in graph.out_edges(node)] if node in graph else []
        if not any(d.kind == "stance" for d in stops):
            yield ctx.finding(NO_STOP, f"transfer '{transfer.name}' has no clip that ends in a "
                              "stance: add a stop under its posttransfer (e.g. to: {stance: "
                              f"{transfer.stance}}})", transfer.path, key=True,
                              state=str(node))

    for stance in a.stances.values():
        if stance.starts:
            continue
        node = StateRef("stance", stance.name)
        others = [s for s in nx.descendants(graph, node)
                  if s.kind == "stance" and a.stances[s.name].starts] if node in graph else []
        via = f", or by changing to '{sorted(others)[0].name}' first" if others else ""
        yield ctx.finding(NO_START, f"stance '{stance.name}' has no start (pretransfer) clip; the "
                          f"character moves from it only by fail-safe steps{via}", stance.path,
                          key=True, state=str(node))


FAMILY = Family("reachability", (UNREACHABLE, TRAP, ENDLESS, NO_STOP, NO_START), check)
