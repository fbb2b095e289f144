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


def explain(name_or_id: str) -> str | None:
    """The user documentation of a rule: its summary and its family module's docstring."""
    rid = rule_id(name_or_id)
    if rid is None:
        return None
    rule = RULES[rid]
    module = _MODULES[rule.family]
    doc = (module.__doc__ or "").strip()
    lines = [f"{rule.id} {rule.name} ({rule.severity.value}, family {rule.family})",
             "", rule.summary + "."]
    if rule.doc and rule.doc != module.__doc__:
        lines += ["", rule.doc.strip()]
    lines += ["", doc]
    return "\n".join(lines)


__all__ = ["Context", "Family", "Rule", "FAMILIES", "RULES", "rule_id", "explain"]
