"""JSON: ``{"files": [...], "findings": [...], "summary": {...}}`` with 1-based positions."""

from __future__ import annotations

import json

from ..engine import Report


def render(report: Report) -> str:
    doc = {
        "files": [r.file for r in report.files],
        "findings": [f.as_dict() for f in report.findings],
        "summary": report.summary(),
    }
    return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"
