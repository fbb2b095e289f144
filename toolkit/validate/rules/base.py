"""What a rule is, and what a rule check gets to look at."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

from ...findings import Finding, Path, Severity

if TYPE_CHECKING:
    import networkx as nx

    from ...animset.model import AnimSet
    from ...animset.yamlload import Document


@dataclass(frozen=True, slots=True)
class Rule:
    """A rule's stable id, its name, its default severity and its user documentation."""

    id: str
    name: str
    severity: Severity
    summary: str
    doc: str = ""
    family: str = ""


@dataclass
class Context:
    """What semantic rules see: the document (for positions) and the built model."""

    doc: Document
    animset: AnimSet
    cache: dict[str, Any] = field(default_factory=dict)
    allow_sources_outside: bool = False

    @cached_property
    def graph(self) -> nx.MultiDiGraph:
        from ...animset.graph import state_graph

        return state_graph(self.animset)

    def finding(self, rule: Rule, message: str, path: Path, *, clip: str | None = None,
                state: str | None = None, key: bool = False,
                related: tuple[tuple[int, int], ...] = ()) -> Finding:
        mark = self.doc.mark(path, key=key)
        return Finding(rule=rule.id, severity=rule.severity, message=message, file=self.doc.file,
                       line=mark.line, column=mark.column, path=path, clip=clip, state=state,
                       related=related)


Check = Callable[[Context], Iterable[Finding]]


@dataclass(frozen=True, slots=True)
class Family:
    """A module's rules and the one function that checks them all."""

    name: str
    rules: tuple[Rule, ...]
    check: Check | None
