"""The state graph of an animation set: states are nodes, clips are edges.

Nodes are ``StateRef``s (idle in a stance, moving in a transfer); each action entry (start, stance
change, posttransfer, direct transition) is one edge keyed by its clip, carrying its kind, space
and duration. The validator runs reachability on it; the compiler computes routes on it.
"""

from __future__ import annotations

import networkx as nx

from .model import (
    AnimSet,
    Direct,
    Post,
    StanceChange,
    Start,
    StateRef,
    action_source,
    action_target,
)


def action_kind(action: object) -> str:
    if isinstance(action, Start):
        return "pretransfer"
    if isinstance(action, Post):
        return "posttransfer"
    if isinstance(action, StanceChange):
        return "stance"
    assert isinstance(action, Direct)
    return "direct"


def state_graph(animset: AnimSet) -> nx.MultiDiGraph:
    """The set's states and clips as a networkx multigraph (edges to unknown states are left out)."""
    graph = nx.MultiDiGraph(name=animset.name)
    states = set(animset.states())
    graph.add_nodes_from(sorted(states))
    for action in animset.actions():
        src, dst = action_source(action), action_target(action)
        if src not in states or dst not in states:
            continue
        info = animset.clips.get(action.clip)
        graph.add_edge(src, dst, key=action.clip, kind=action_kind(action), space=action.space,
                       duration=info.duration if info else 0.0)
    return graph


def default_state(animset: AnimSet) -> StateRef:
    return StateRef("stance", animset.default_stance)
