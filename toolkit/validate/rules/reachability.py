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
from typing import Any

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
    # One pass backwards from the clips that end (linear in the clips and their 'then' lists).
    posts = {p.clip: p for t in a.transfers.values() for p in t.posts}
    actions = {act.clip for act in a.actions()}
    ends = {c for c in actions if not (c in posts and not posts[c].final)}
    led_by: dict[str, list[str]] = {}
    for clip, post in posts.items():
        for follow in post.then:
            led_by.setdefault(follow, []).append(clip)
    queue = list(ends)
    while queue:
        for clip in led_by.get(queue.pop(), ()):
            if clip not in ends:
                ends.add(clip)
                queue.append(clip)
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

    # Per stance without a start: the first (by name) stance with a start that it can change to.
    # One pass over the condensation of the graph (linear), not a search from every stance.
    via = _first_reachable_starter(a, graph)
    for stance in a.stances.values():
        if stance.starts:
            continue
        node = StateRef("stance", stance.name)
        other = via.get(node)
        hint = f", or by changing to '{other.name}' first" if other is not None else ""
        yield ctx.finding(NO_START, f"stance '{stance.name}' has no start (pretransfer) clip; the "
                          f"character moves from it only by fail-safe steps{hint}", stance.path,
                          key=True, state=str(node))


def _first_reachable_starter(a: Any, graph: nx.DiGraph) -> dict[StateRef, StateRef]:
    """For each state, the least stance with a start clip among the other states it reaches;
    computed once over the strongly connected components (linear), not by a search per state."""
    if all(s.starts for s in a.stances.values()):
        return {}
    starters = {StateRef("stance", s.name) for s in a.stances.values() if s.starts}
    condensed = nx.condensation(graph)
    own: dict[int, StateRef | None] = {}  # the least starter inside a component
    down: dict[int, StateRef | None] = {}  # the least starter in the components it leads to
    for c in reversed(list(nx.topological_sort(condensed))):
        found = [s for s in condensed.nodes[c]["members"] if s in starters]
        own[c] = min(found) if found else None
        options = [x for d in condensed.successors(c) for x in (own[d], down[d]) if x is not None]
        down[c] = min(options) if options else None
    out: dict[StateRef, StateRef] = {}
    for state, c in condensed.graph["mapping"].items():
        # a state without a start is not a starter itself: its component's starters are others
        options = [x for x in (own[c], down[c]) if x is not None and x != state]
        if options:
            out[state] = min(options)
    return out


FAMILY = Family("reachability", (UNREACHABLE, TRAP, ENDLESS, NO_STOP, NO_START), check)
