"""Pictures of an animation set: its state machines as a graphviz diagram.

One cluster per stance holds the stance (idle) and the transfers that belong to it; every clip that
moves the character between states is a labelled edge (name, space). What the validator found is
drawn on the picture: unreachable states greyed and dashed, trap states red, stances with a missing
fail-safe outlined in red with the reason.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable
from pathlib import Path

from ..animset.graph import action_kind
from ..animset.model import AnimSet, Post, StateRef, action_source, action_target
from ..errors import InputError
from ..findings import Finding

IMAGE_FORMATS = ("svg", "png", "pdf")
FORMATS = (*IMAGE_FORMATS, "dot")
_EDGE_COLOUR = {"pretransfer": "#2e7d32", "posttransfer": "#1565c0", "stance": "#6a1b9a",
                "direct": "#616161"}
INSTALL_HINT = ("install graphviz (Debian/Ubuntu: apt-get install graphviz; macOS: brew install graphviz; "
                "Windows: winget install graphviz) so that its `dot` program is on PATH")


class DotMissing(InputError):
    """The `dot` program is not installed; the DOT source was written instead."""

    def __init__(self, dot_path: Path) -> None:
        super().__init__(f"graphviz's `dot` program was not found: wrote the DOT source to {dot_path}; "
                         f"{INSTALL_HINT}, or render it with `dot -Tsvg {dot_path}`")
        self.dot_path = dot_path


def _node_id(state: StateRef) -> str:
    # Not "kind:name": graphviz reads a colon in an edge end as a port.
    return f"{state.kind}/{state.name}"


def state_diagram(animset: AnimSet, findings: Iterable[Finding] = ()) -> str:
    """The DOT source of the set's state machines, with the findings' problems highlighted."""
    import graphviz

    unreachable: set[str] = set()
    traps: set[str] = set()
    failsafe: dict[str, list[str]] = {}
    for f in findings:
        if f.rule == "G001" and f.state:
            unreachable.add(f.state)
        elif f.rule == "G002" and f.state:
            traps.add(f.state)
        elif f.rule in ("F001", "F002") and f.state:
            failsafe.setdefault(f.state, []).append("no fail-safe turn" if f.rule == "F001" else "no fail-safe step")
    dot = graphviz.Digraph(name=animset.name, graph_attr={
        "rankdir": "LR", "fontname": "Helvetica", "label": f"animation set: {animset.name}",
        "labelloc": "t", "compound": "true"},
        node_attr={"fontname": "Helvetica", "fontsize": "11"},
        edge_attr={"fontname": "Helvetica", "fontsize": "9"})

    def node_attrs(state: StateRef, label: str, shape: str) -> dict[str, str]:
        key = str(state)
        attrs = {"label": label, "shape": shape, "style": "filled", "fillcolor": "#ffffff"}
        notes = []
        if key in unreachable:
            attrs.update(style="filled,dashed", fillcolor="#e0e0e0", fontcolor="#757575")
            notes.append("unreachable")
        if key in traps:
            attrs.update(fillcolor="#ffcdd2", color="#c62828", penwidth="2")
            notes.append("trap: cannot return")
        if key in failsafe:
            attrs.update(color="#c62828", penwidth="3", peripheries="2")
            notes.extend(failsafe[key])
        if key == str(StateRef("stance", animset.default_stance)):
            attrs["penwidth"] = attrs.get("penwidth", "2")
            notes.insert(0, "default")
        if notes:
            attrs["label"] = f"{label}\n({', '.join(notes)})"
        return attrs

    for stance in animset.stances.values():
        with dot.subgraph(name=f"cluster_{stance.name}") as cluster:
            cluster.attr(label=f"stance {stance.name}", style="rounded", color="#9e9e9e")
            state = StateRef("stance", stance.name)
            cluster.node(_node_id(state), **node_attrs(state, f"{stance.name}\nidle", "box"))
            for transfer in animset.transfers.values():
                if transfer.stance == stance.name:
                    t = StateRef("transfer", transfer.name)
                    label = f"{transfer.name}\n{transfer.speed:g} m/s" + \
                        (f"\n{transfer.kind}: {transfer.flag}" if transfer.kind == "traversal" else "")
                    cluster.node(_node_id(t), **node_attrs(t, label, "ellipse"))
    for transfer in animset.transfers.values():  # transfers of unknown stances (the set has errors)
        if transfer.stance not in animset.stances:
            t = StateRef("transfer", transfer.name)
            dot.node(_node_id(t), **node_attrs(t, transfer.name, "ellipse"))

    known = set(animset.states())
    in_place: dict[StateRef, list[str]] = {}
    for action in animset.actions():
        src, dst = action_source(action), action_target(action)
        if src not in known or dst not in known:
            continue
        kind = action_kind(action)
        if kind == "direct" and src == dst:  # steps and turns in place: one loop per state, readable
            in_place.setdefault(src, []).append(f"{action.clip} {action.space:g} m")
            continue
        attrs = {"label": f"{action.clip}\n{action.space:g} m", "color": _EDGE_COLOUR[kind],
                 "fontcolor": _EDGE_COLOUR[kind]}
        if isinstance(action, Post) and not action.final:
            attrs["style"] = "dashed"
            attrs["label"] += "\n(not final)"
        dot.edge(_node_id(src), _node_id(dst), **attrs)
    for state, labels in in_place.items():
        dot.edge(_node_id(state), _node_id(state), label="\n".join(labels), color=_EDGE_COLOUR["direct"],
                 fontcolor=_EDGE_COLOUR["direct"])
    return dot.source


def dot_available() -> bool:
    return shutil.which("dot") is not None


def render(source: str, out: str | os.PathLike[str], fmt: str | None = None) -> Path:
    """Write the diagram to ``out`` (format from ``fmt`` or the suffix), atomically.

    Raises ``DotMissing`` (after writing ``<out>.dot``) when an image is asked for without `dot`.
    """
    import graphviz

    from ..io import write_bytes_atomic, write_text_atomic

    out = Path(out)
    fmt = (fmt or out.suffix.lstrip(".") or "svg").lower()
    if fmt == "gv":
        fmt = "dot"
    if fmt not in FORMATS:
        raise InputError(f"{out}: unknown diagram format '{fmt}'; use one of {', '.join(FORMATS)}")
    if fmt == "dot":
        write_text_atomic(out, source)
        return out
    try:
        image = graphviz.Source(source).pipe(format=fmt)
    except graphviz.ExecutableNotFound:
        dot_path = out.with_suffix(".dot")
        write_text_atomic(dot_path, source)
        raise DotMissing(dot_path) from None
    except graphviz.CalledProcessError as exc:
        raise InputError(f"graphviz failed to render {out}: {exc.stderr!r}") from None
    write_bytes_atomic(out, image)
    return out
