"""The rule catalogue: one module per rule family, each with its rules and one check.

A new family is a module with a ``FAMILY``; add it to ``FAMILIES`` and the engine, the reporters,
``locomo rules`` and ``locomo explain`` pick it up.
"""

from __future__ import annotations

from . import (
    coverage,
    derived,
    failsafe,
    measured,
    plausible,
    reachability,
    references,
    schema,
    space,
    yaml_hygiene,
)
from .base import Context, Family, Rule

FAMILIES: tuple[Family, ...] = (
    yaml_hygiene.FAMILY,
    schema.FAMILY,
    references.FAMILY,
    reachability.FAMILY,
    failsafe.FAMILY,
    coverage.FAMILY,
    space.FAMILY,
    plausible.FAMILY,
    measured.FAMILY,
    derived.FAMILY,
)

_MODULES = {
    "yaml": yaml_hygiene, "schema": schema, "references": references,
    "reachability": reachability, "failsafe": failsafe, "coverage": coverage, "space": space,
    "plausible": plausible,
    "measured": measured, "derived": derived,
}

RULES: dict[str, Rule] = {}
for _family in FAMILIES:
    for _rule in _family.rules:
        RULES[_rule.id] = Rule(_rule.id, _rule.name, _rule.severity, _rule.summary, _rule.doc,
                               _family.name)
BY_NAME: dict[str, str] = {r.name: r.id for r in RULES.values()}


def rule_id(name_or_id: str) -> str | None:
    """The rule id for an id (any case) or a name; None when there is no such rule."""
    upper = name_or_id.upper()
    if upper in RULES:
        return upper
    return BY_NAME.get(name_or_id.lower())


def rule_section(rid: str) -> str:
    """A rule's own part of its family module's docstring: from its ``ID name —`` line up to the
    next rule, or to a blank line after which the text is no longer indented (the docstrings are
    written so: one block per rule, its continuation, tables and examples indented)."""
    import re

    lines = (_MODULES[RULES[rid].family].__doc__ or "").splitlines()
    out: list[str] = []
    for i, line in enumerate(lines):
        if not out:
            if line.startswith(f"{rid} "):
                out.append(line.split(" — ", 1)[-1])  # the id and name are in explain's header already
            continue
        if re.match(r"[A-Z]\d{3} ", line):
            break
        if not line.strip():
            following = next((t for t in lines[i + 1:] if t.strip()), "")
            if not following.startswith(" "):
                break
        out.append(line[4:] if line.startswith("    ") else line)
    if out:
        out[0] = out[0][:1].upper() + out[0][1:]
    return "\n".join(out).rstrip()


def explain(name_or_id: str) -> str | None:
    """A rule's user documentation as plain text: its header, summary, and its part of the docs."""
    rid = rule_id(name_or_id)
    if rid is None:
        return None
    rule = RULES[rid]
    summary = rule.summary[:1].upper() + rule.summary[1:]
    section = rule_section(rid)
    lines = [f"{rule.id} {rule.name} ({rule.severity.value}, family {rule.family})"]
    if not plain_text(section).lower().startswith(plain_text(summary).rstrip(".").lower()):
        lines += ["", summary + "."]  # unless the rule's block says it in the same words
    if rule.doc and rule.doc != _MODULES[rule.family].__doc__:
        lines += ["", rule.doc.strip()]
    if section:
        lines += ["", section]
    return plain_text("\n".join(lines))


def plain_text(rst: str) -> str:
    """The docstrings' RST literals (double backticks) as plain text, for terminals and dashboards."""
    import re

    return re.sub(r"``(.+?)``", r"\1", rst)


__all__ = ["Context", "Family", "Rule", "FAMILIES", "RULES", "rule_id", "rule_section", "explain", "plain_text"]
