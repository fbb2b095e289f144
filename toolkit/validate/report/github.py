"""GitHub Actions workflow commands: an annotation per finding, on the line it names."""

from __future__ import annotations

from ...findings import Severity
from ..engine import Report

_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice"}


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def render(report: Report) -> str:
    lines = [
        f"::{_LEVEL[f.severity]} file={_escape_property(f.file)},line={f.line},col={f.column},"
        f"title={_escape_property(f.rule)}::{_escape_data(f.message)}"
        for f in report.findings
    ]
    s = report.summary()
    lines.append(f"{s['files']} file(s) checked: {s['errors']} error(s), {s['warnings']} "
                 f"warning(s), {s['infos']} info(s)")
    return "\n".join(lines) + "\n"
