"""Plots of levels and paths (matplotlib, no display needed): polygons, corridor, raw and processed path."""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Sequence

from .level import Level, Point


def new_figure(level: Level, title: str, corridor: Sequence[int] = ()):  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    x0, y0, x1, y1 = level.plan_bounds()
    span = max(x1 - x0, y1 - y0, 1e-6)
    size = 9.0
    fig, ax = plt.subplots(figsize=(size, size * max(0.3, min(3.0, (y1 - y0 + 1e-9) / (x1 - x0 + 1e-9)))))
    if level.kind != "polyline" or len(level.polys) > 1 or span < 1e5:
        polys = [level.polygon(i) for i in range(len(level.polys))]
        ax.add_collection(PolyCollection(polys, facecolors="#eceff1", edgecolors="#b0bec5", linewidths=0.4))
        flagged = [i for i in range(len(level.polys)) if level.flags[i]]
        if flagged:
            ax.add_collection(PolyCollection([polys[i] for i in flagged], facecolors="#ffe0b2", edgecolors="#ffb74d",
                                             linewidths=0.6, hatch="//", zorder=2))
            for i in flagged:
                c = level.center(i)
                ax.annotate(",".join(sorted(level.flags[i])), c, fontsize=7, color="#e65100", ha="center")
        chosen = set(corridor)
        if chosen:
            ax.add_collection(PolyCollection([polys[i] for i in sorted(chosen)], facecolors="#bbdefb",
                                             edgecolors="#90caf9", linewidths=0.5, alpha=0.6, zorder=1))
        ax.set_xlim(x0 - 0.02 * span, x1 + 0.02 * span)
        ax.set_ylim(y0 - 0.02 * span, y1 + 0.02 * span)
    if level.kind == "grid":
        ax.invert_yaxis()  # rows grow downwards, as the map file reads
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)" if level.kind == "navmesh" and level.up == "y" else "y (m)")
    return fig, ax


def draw_path(ax, points: Sequence[Point], style: str = "-", colour: str = "#1565c0", label: str = "",  # type: ignore[no-untyped-def]
              width: float = 1.8) -> None:
    if points:
        ax.plot([p[0] for p in points], [p[1] for p in points], style, color=colour, lw=width, label=label)


def save(fig, out: str | os.PathLike[str]) -> None:  # type: ignore[no-untyped-def]
    """Save atomically; the format follows the suffix (svg, png, pdf)."""
    import matplotlib.pyplot as plt

    from ..errors import InputError
    from ..io import write_bytes_atomic

    fmt = str(out).rsplit(".", 1)[-1].lower() if "." in str(out) else "svg"
    if fmt not in ("svg", "png", "pdf"):
        plt.close(fig)
        raise InputError(f"{out}: plots are svg, png or pdf")
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, bbox_inches="tight", metadata={"Date": None} if fmt == "svg" else None)
    plt.close(fig)
    write_bytes_atomic(out, buffer.getvalue())


def plot_path(level: Level, raw: Sequence[Point], points: Sequence[Point], flags: Sequence[frozenset[str]],
              corridor: Sequence[int], out: str | os.PathLike[str], title: str,
              extra: Callable[..., None] | None = None) -> None:
    fig, ax = new_figure(level, title, corridor)
    draw_path(ax, raw, "--", "#9e9e9e", "funnel path", 1.0)
    draw_path(ax, points, "-", "#1565c0", "processed path")
    for p, f in zip(points, flags, strict=False):
        if f:
            ax.annotate(",".join(sorted(f)), p, fontsize=7, color="#c62828", xytext=(3, 3),
                        textcoords="offset points")
            ax.plot([p[0]], [p[1]], "o", color="#c62828", ms=4)
    if points:
        ax.plot([points[0][0]], [points[0][1]], "s", color="#2e7d32", ms=7, label="start")
        ax.plot([points[-1][0]], [points[-1][1]], "*", color="#c62828", ms=11, label="goal")
    if extra is not None:
        extra(ax)
    ax.legend(loc="best", fontsize=8)
    save(fig, out)
