"""Figures as people read them: fixed decimals without a negative zero, and metric tables as lines.

``-0.00`` (a value like -1e-12 printed to two decimals) reads as a sign that means something; every
printed figure goes through ``decimals`` so that a value that rounds to zero prints as zero.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def decimals(value: float, digits: int = 2, sign: bool = False) -> str:
    """``value`` with ``digits`` decimals (a leading + when ``sign``); never ``-0.00``."""
    rounded = round(float(value), digits)
    if rounded == 0:
        rounded = 0.0  # -0.0 too
    return f"{rounded:+.{digits}f}" if sign else f"{rounded:.{digits}f}"


def figure(value: Any) -> str:
    """A metric value: numbers to four significant decimals without a negative zero, others as text."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, int):
        return f"{value:,}" if abs(value) >= 10_000 else str(value)
    text = f"{round(value, 4):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def metric_lines(metrics: Mapping[str, Any], indent: str = "  ") -> list[str]:
    """One line per metric, names aligned; a nested mapping (p50 / p99 / max) on its metric's line."""
    width = max((len(k) for k in metrics), default=0)
    lines = []
    for key, value in metrics.items():
        if isinstance(value, Mapping):
            shown = ", ".join(f"{k} {figure(v)}" for k, v in value.items())
        elif isinstance(value, (list, tuple)):
            shown = ", ".join(figure(v) for v in value)
        else:
            shown = figure(value)
        lines.append(f"{indent}{key:<{width}}  {shown}")
    return lines
