"""Reporters: one module per output format, each rendering the same `Report`."""

from __future__ import annotations

from collections.abc import Callable

from ..engine import Report
from . import github, json_report, junit, sarif, text

FORMATS: dict[str, Callable[[Report], str]] = {
    "text": text.render,
    "json": json_report.render,
    "github": github.render,
    "sarif": sarif.render,
    "junit": junit.render,
}


def render(report: Report, fmt: str) -> str:
    return FORMATS[fmt](report)


__all__ = ["FORMATS", "render"]
