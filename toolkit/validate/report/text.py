"""Text: ``file:line:col: severity RULE message``, one finding a line, then a summary line."""

from __future__ import annotations

from ..engine import Report


def render(report: Report) -> str:
    lines = [f.text() for f in report.findings]
    s = report.summary()
    files = "file" if s["files"] == 1 else "files"
    lines.append(f"{s['files']} {files} checked: {s['errors']} error(s), {s['warnings']} "
                 f"warning(s), {s['infos']} info(s)")
    return "\n".join(lines) + "\n"
