"""Findings: what the loader and the validator say about a file, as plain data with a position.

A designer's mistake is a finding, never an exception. Every output format (text, json, github,
sarif, junit) renders the same `Finding` objects.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

_ESCAPES = {c: f"\\x{c:02x}" for c in (*range(0x00, 0x20), 0x7F, *range(0x80, 0xA0))}
_ESCAPES.update({0x09: "\\t", 0x0A: "\\n", 0x0D: "\\r"})
_ESCAPES.update({c: f"\\u{c:04x}" for c in (0x2028, 0x2029, *range(0x202A, 0x202F), *range(0x2066, 0x206A))})


def printable(text: str) -> str:
    """``text`` with control characters written as escapes (``\\n``, ``\\x1b``): a name in a
    message can neither start a forged line of output nor send a terminal its commands. Line and
    paragraph separators and bidirectional overrides are escaped too."""
    return text.translate(_ESCAPES)


Path = tuple[Any, ...]
"""A position in the loaded data: keys and list indices from the document root."""


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"
    INFO = "info"

    @property
    def rank(self) -> int:
        return {"error": 0, "warning": 1, "info": 2}[self.value]


@dataclass(frozen=True, slots=True)
class Finding:
    """One problem (or derived figure) at one place in one file.

    ``line`` and ``column`` are 1-based; 0 means "the file as a whole".
    ``path`` is where in the data the finding points (used to find the line when the rule
    does not know it); ``clip`` names the clip the finding concerns, for per-clip suppression;
    ``related`` holds other (line, column) places the message mentions; ``suggestion`` is the
    name the message proposes instead of the one written at the position (did-you-mean), for
    editors' quick fixes.
    """

    rule: str
    severity: Severity
    message: str
    file: str = ""
    line: int = 0
    column: int = 0
    path: Path | None = None
    clip: str | None = None
    state: str | None = None
    related: tuple[tuple[int, int], ...] = field(default=())
    suggestion: str | None = None

    def at(self, file: str, line: int, column: int) -> Finding:
        return replace(self, file=file, line=line, column=column)

    def with_severity(self, severity: Severity) -> Finding:
        return replace(self, severity=severity)

    def sort_key(self) -> tuple[str, int, int, str, str]:
        return (self.file, self.line, self.column, self.rule, self.message)

    def text(self) -> str:
        """``file:line:col: severity RULE message``, the one line every text output prints."""
        return f"{self.file}:{self.line}:{self.column}: {self.severity.value} {self.rule} {self.message}"

    def as_dict(self) -> dict[str, Any]:
        return {
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "rule": self.rule,
            "severity": self.severity.value,
            "message": self.message,
        }


def closest_name(word: str, options: list[str]) -> str | None:
    """The option a misspelt ``word`` most likely meant (did-you-mean), or None."""
    import difflib

    close = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    return close[0] if close else None
