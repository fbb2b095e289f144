"""Pictures of an animation set: its state machines as a graphviz diagram.

One cluster per stance holds the stance (idle) and the transfers that belong to it; every clip that
moves the character between states is a labelled edge (name, space), coloured by what it does (the
pictures' and pages' palette: stops red, turns purple, starts green); clips that leave a state and
return to it are listed inside it. What the validator found is drawn on the picture: unreachable
states greyed and dashed, trap states red, stances with a missing fail-safe outlined in red with the
reason. A key explains the colours and marks.
"""

from __future__ import annotations

import html
import os
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ..animset.graph import action_kind
from ..animset.model import AnimSet, Post, StateRef, action_source, action_target
from ..errors import InputError
from ..findings import Finding
from ..view.palette import COLOURS, Role

IMAGE_FORMATS = ("svg", "png", "pdf")
FORMATS = (*IMAGE_FORMATS, "dot")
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


def clip_role(animset: AnimSet, action: object) -> Role:
    """What a clip of the set does (the pictures' and pages' ``Role``): starts, stops, turns while
    moving, gait changes, take-offs and landings, stance changes, clips in place."""
    kind = action_kind(action)
    if kind == "pretransfer":
        return Role.START
    if kind == "stance":
        return Role.STANCE
    if kind == "direct":
        return Role.IN_PLACE
    assert isinstance(action, Post)
    target = action.to
    if target.kind == "stance":
        return Role.STOP
    def traversal(name: str) -> bool:
        t = animset.transfers.get(name)
        return t is not None and t.kind == "traversal"
    if traversal(target.name):
        return Role.TAKEOFF
    if traversal(action.transfer):
        return Role.LANDING
    return Role.TURN if target.name == action.transfer else Role.GAIT_CHANGE


def _cell(text: str, colour: str = "#000000", size: int = 9, bold: bool = False) -> str:
    body = html.escape(text)
    if bold:
        body = f"<b>{body}</b>"
    return f'<tr><td align="left"><font point-size="{size}" color="{colour}">{body}</font></td></tr>'


def _legend(dot: Any) -> None:
    """A key in the picture's corner: what each edge colour, line style and node mark means."""
    rows = [_cell("key", "#37474f", 10, bold=True)]
    for r, text in ((Role.START, "start (stance to gait)"), (Role.STOP, "stop (gait to stance)"),
                    (Role.TURN, "turn while moving (listed in the gait)"), (Role.GAIT_CHANGE, "gait change"),
                    (Role.TAKEOFF, "take-off"), (Role.LANDING, "landing"), (Role.STANCE, "stance change"),
                    (Role.IN_PLACE, "in place / direct (listed in the state)")):
        rows.append(f'<tr><td align="left"><font point-size="9" color="{COLOURS[r]}">━━ </font>'
                    f'<font point-size="9">{html.escape(text)}</font></td></tr>')
    rows += [_cell("- - -  not final: more must follow", "#37474f"),
             _cell("box: stance (idle) · ellipse: transfer", "#37474f"),
             _cell("thick outline: the default stance", "#37474f"),
             _cell("grey, dashed: unreachable", "#757575"),
             _cell("red fill: trap (cannot return)", "#c62828"),
             _cell("double red outline: fail-safe missing", "#c62828")]
    dot.node("legend", label="<<table border=\"0\" cellspacing=\"0\" cellpadding=\"1\">" + "".join(rows)
             + "</table>>", shape="note", color="#b0bec5", fillcolor="#fafafa", style="filled")


HIGHLIGHTED_RULES = ("G001", "G002", "F001", "F002")
"""The rules whose findings the diagram marks: unreachable states, traps, missing fail-safes."""


def highlighted(findings: Iterable[Finding]) -> list[Finding]:
    """The findings ``state_diagram`` marks on the picture, in order."""
    return [f for f in findings if f.rule in HIGHLIGHTED_RULES]


def state_diagram(animset: AnimSet, findings: Iterable[Finding] = ()) -> str:
    """The DOT source of the set's state machines, with the findings' problems highlighted.

    Clips from a state back to itself (turns while moving, steps and turns in place) are listed
    inside the state rather than drawn as loops, whose stacked labels other edges would cross.
    """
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

    known = set(animset.states())
    in_place: dict[StateRef, list[tuple[str, Role]]] = {}
    edges = []
    for action in animset.actions():
        src, dst = action_source(action), action_target(action)
        if src not in known or dst not in known:
            continue
        r = clip_role(animset, action)
        if src == dst:
            in_place.setdefault(src, []).append((f"{action.clip} {action.space:g} m", r))
        else:
            edges.append((src, dst, action, r))

    def node_attrs(state: StateRef, title: str, lines: list[str], shape: str) -> dict[str, str]:
        key = str(state)
        attrs = {"shape": shape, "style": "filled", "fillcolor": "#ffffff"}
        notes = []
        text = "#000000"
        if key in unreachable:
            attrs.update(style="filled,dashed", fillcolor="#e0e0e0", fontcolor="#757575")
            text = "#757575"
            notes.append("unreachable")
        if key in traps:
            attrs.update(fillcolor="#ffcdd2", color="#c62828", penwidth="2")
            notes.append("trap: cannot return")
        if key in failsafe:
            attrs.update(color="#c62828", penwidth="3", peripheries="2")
            notes.extend(failsafe[key])
        if key == str(StateRef("stance", animset.default_stance)):
            attrs["penwidth"] = attrs.get("penwidth", "2.5")
            notes.insert(0, "default")
        rows = [_cell(title, text, 11, bold=True)] + [_cell(line, text, 10) for line in lines]
        if notes:
            rows.append(_cell("(" + ", ".join(notes) + ")", "#c62828" if notes != ["default"] else text, 9))
        loops = in_place.get(state, [])
        for group, roles in (("turns while moving", (Role.TURN,)), ("in place", (Role.IN_PLACE,)),
                             ("back to itself", tuple(r for r in Role if r not in (Role.TURN, Role.IN_PLACE)))):
            members = [(label, r) for label, r in loops if r in roles]
            if members:
                rows.append(_cell(group + ":", COLOURS[members[0][1]], 9, bold=True))
                rows += [_cell("  " + label, COLOURS[r], 9) for label, r in members]
        attrs["label"] = "<<table border=\"0\" cellspacing=\"0\" cellpadding=\"0\">" + "".join(rows) + "</table>>"
        return attrs

    for stance in animset.stances.values():
        with dot.subgraph(name=f"cluster_{stance.name}") as cluster:
            cluster.attr(label=f"stance {stance.name}", style="rounded", color="#9e9e9e")
            state = StateRef("stance", stance.name)
            cluster.node(_node_id(state), **node_attrs(state, stance.name, ["idle"], "box"))
            for transfer in animset.transfers.values():
                if transfer.stance == stance.name:
                    t = StateRef("transfer", transfer.name)
                    lines = [f"{transfer.speed:g} m/s"] + ([f"{transfer.kind}: {transfer.flag}"]
                                                            if transfer.kind == "traversal" else [])
                    cluster.node(_node_id(t), **node_attrs(t, transfer.name, lines, "ellipse"))
    for transfer in animset.transfers.values():  # transfers of unknown stances (the set has errors)
        if transfer.stance not in animset.stances:
            t = StateRef("transfer", transfer.name)
            dot.node(_node_id(t), **node_attrs(t, transfer.name, [], "ellipse"))

    for src, dst, action, r in edges:
        colour = COLOURS[r]
        attrs = {"label": f"{action.clip}\n{action.space:g} m", "color": colour, "fontcolor": colour}
        if isinstance(action, Post) and not action.final:
            attrs["style"] = "dashed"
            attrs["label"] += "\n(not final)"
        dot.edge(_node_id(src), _node_id(dst), **attrs)
    _legend(dot)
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
