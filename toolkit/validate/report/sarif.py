"""SARIF 2.1.0, for code-scanning dashboards: one run, the rule catalogue, one result a finding."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ... import __version__
from ...findings import Severity
from ..engine import Report
from ..rules import RULES, explain, plain_text, rule_section

_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}


def _uri(file: str) -> str:
    return Path(file).as_posix()


def render(report: Report) -> str:
    ids = sorted(RULES)
    index = {rid: i for i, rid in enumerate(ids)}
    rules = [{
        "id": rid,
        "name": RULES[rid].name,
        "shortDescription": {"text": RULES[rid].summary},
        "fullDescription": {"text": plain_text(rule_section(rid)) or RULES[rid].summary},
        "defaultConfiguration": {"level": _LEVEL[RULES[rid].severity]},
        # locomo has no public web address to link to: the rule's documentation travels inline
        # (what `locomo explain` prints), which code-scanning dashboards show beside each result.
        "help": {"text": explain(rid) or RULES[rid].summary},
    } for rid in ids]
    results = []
    for f in report.findings:
        result: dict[str, Any] = {
            "ruleId": f.rule,
            "level": _LEVEL[f.severity],
            "message": {"text": f.message},
            "locations": [{"physicalLocation": {
                "artifactLocation": {"uri": _uri(f.file)},
                "region": {"startLine": max(f.line, 1), "startColumn": max(f.column, 1)},
            }}],
        }
        if f.rule in index:
            result["ruleIndex"] = index[f.rule]
        results.append(result)
    doc = {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {"name": "locomo", "version": __version__, "rules": rules}},
            "artifacts": [{"location": {"uri": _uri(r.file)}} for r in report.files],
            "results": results,
        }],
    }
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
