"""Plots of levels and paths (matplotlib, no display needed): polygons, corridor, raw and processed path.

The level reads as a floor plan: what is not walkable is the grey background, walkable polygons are
pale, the corridor the path crosses is blue-tinted, flagged areas (jump, crouch) are hatched orange;
the legend says so. A ``Floor`` draws the level as loaded (its own walls), the corridor on the level
searched (shrunk by the clearance and corner margin) and, with a radius, the centre's limit dashed:
so a root that comes near a wall is shown against the wall itself, not the search's margin.
``place_labels`` puts text where it overprints nothing already placed. The colours are
toolkit/view/palette.py's, shared with every picture and the HTML pages.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..view.palette import (
    BLOCKED,
    CORRIDOR,
    CORRIDOR_EDGE,
    FLAGGED,
    FLAGGED_EDGE,
    FUNNEL,
    GOAL,
    LIMIT,
    PLANNED,
    START,
    WALKABLE,
    WALKABLE_EDGE,
)
from .level import Level, Point

if TYPE_CHECKING:
    from ..routing import Route
    from .process import ProcessedPath

POLYLINE_MARGIN = 3.0
"""Metres shown around the paths on a level with no edges of its own (a polyline's, or none)."""


def frame_bounds(level: Level | None, focus: Sequence[Point] = ()) -> tuple[float, float, float, float]:
    """The plan rectangle ``(x0, y0, x1, y1)`` a picture or page of ``level`` shows.

    A level's own bounds; a polyline's level (one unbounded polygon) or no level at all frames
    ``focus`` (the paths drawn on it) with ``POLYLINE_MARGIN`` around it.
    """
    if level is not None and (level.kind != "polyline" or not focus):
        return level.plan_bounds()
    pts = list(focus) or [(0.0, 0.0)]
    m = POLYLINE_MARGIN
    return (min(p[0] for p in pts) - m, min(p[1] for p in pts) - m,
            max(p[0] for p in pts) + m, max(p[1] for p in pts) + m)


def ground_axes(level: Level | None) -> tuple[str, str]:
    """The names of the plan's two axes: ``x`` and ``z`` on a y-up navmesh, else ``x`` and ``y``."""
    return ("x", "z") if level is not None and level.kind == "navmesh" and level.up == "y" else ("x", "y")


@dataclass(frozen=True)
class Floor:
    """What a picture draws under a path: ``level`` as loaded (its walls are the real ones),
    ``searched`` the level the path's corridor indexes (``level`` shrunk by the clearance and the corner
    margin; ``level`` itself when nothing was shrunk), and ``radius`` the character's disc: above 0 the
    centre's limit (``level`` at that radius) is drawn dashed."""

    level: Level
    searched: Level
    radius: float = 0.0
    path: ProcessedPath | None = None
    """The route's path, whose floor a position is judged on (a navmesh with floors over floors)."""

    @classmethod
    def of(cls, route: Route) -> Floor:
        """The floor of a route (``toolkit.routing.Route``): its level as loaded when it has one."""
        searched = route.result.level
        return cls(route.source if route.source is not None else searched, searched, route.disc, route.path)

    def limit(self) -> Level | None:
        """Where the centre may go at ``radius`` (None: no radius, or a level that is not shrunk)."""
        from .clearance import clearance_level

        if self.radius <= 0.0 or self.level.kind != "grid":
            return None
        return clearance_level(self.level, self.radius)


def floor_of(level: Level | Floor) -> Floor:
    return level if isinstance(level, Floor) else Floor(level, level)


def new_figure(level: Level | Floor, title: str, corridor: Sequence[int] = (), ax: Any = None,
               focus: Sequence[Point] = ()):  # type: ignore[no-untyped-def]
    """A figure (or the given axes) with the level drawn as a floor plan; returns (fig, ax).

    ``level`` a Level, or a ``Floor`` (the level as loaded, the corridor on the level searched, the
    centre's limit dashed). ``focus``: points to frame when the level has no edges of its own (a
    polyline's level).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection

    floor = floor_of(level)
    level, searched = floor.level, floor.searched

    x0, y0, x1, y1 = frame_bounds(level, focus)
    span = max(x1 - x0, y1 - y0, 1e-6)
    if ax is None:
        size = 9.0
        fig, ax = plt.subplots(figsize=(size, size * max(0.3, min(3.0, (y1 - y0 + 1e-9) / (x1 - x0 + 1e-9)))))
    else:
        fig = ax.figure
    ax.set_facecolor(BLOCKED)
    polys = [level.polygon(i) for i in range(len(level.polys))]
    ax.add_collection(PolyCollection(polys, facecolors=WALKABLE, edgecolors=WALKABLE_EDGE, linewidths=0.4))
    chosen = sorted(set(corridor))
    if chosen:
        on = [searched.polygon(i) for i in chosen] if searched is not level else [polys[i] for i in chosen]
        ax.add_collection(PolyCollection(on, facecolors=CORRIDOR, edgecolors=CORRIDOR_EDGE, linewidths=0.5, zorder=1))
    limit = floor.limit()
    if limit is not None:
        from .walls import walls

        ax.add_collection(LineCollection(list(walls(limit)), colors=LIMIT, linewidths=0.7, linestyles=(0, (3, 2)),
                                         zorder=2))
    flagged = [i for i in range(len(level.polys)) if level.flags[i]]
    if flagged:
        ax.add_collection(PolyCollection([polys[i] for i in flagged], facecolors=FLAGGED, edgecolors=FLAGGED_EDGE,
                                         linewidths=0.6, hatch="//", zorder=2))
        for i in flagged:
            ax.annotate(",".join(sorted(level.flags[i])), level.center(i), fontsize=7, color="#e65100", ha="center",
                        zorder=3)
    ax.set_xlim(x0 - 0.02 * span, x1 + 0.02 * span)
    ax.set_ylim(y0 - 0.02 * span, y1 + 0.02 * span)
    if level.kind == "grid":
        ax.invert_yaxis()  # rows grow downwards, as the map file reads
    ax.set_aspect("equal")
    ax.set_title(title)
    names = ground_axes(level)
    ax.set_xlabel(f"{names[0]} (m)")
    ax.set_ylabel(f"{names[1]} (m)")
    return fig, ax


def level_legend(level: Level | Floor, corridor: Sequence[int] = ()) -> list[Any]:
    """Legend handles for what ``new_figure`` draws: walkable, corridor, not walkable, flagged, the limit."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    floor = floor_of(level)
    level = floor.level
    flagged = any(level.flags)
    bounded = level.kind != "polyline"
    handles: list[Any] = []
    if bounded:
        handles.append(Patch(facecolor=WALKABLE, edgecolor="#90a4ae", label="walkable"))
    if corridor:
        handles.append(Patch(facecolor=CORRIDOR, edgecolor=CORRIDOR_EDGE, label="corridor (polygons on the path)"))
    if bounded:
        handles.append(Patch(facecolor=BLOCKED, label="not walkable"))
    if flagged:
        handles.append(Patch(facecolor=FLAGGED, edgecolor=FLAGGED_EDGE, hatch="//", label="flagged area"))
    if floor.limit() is not None:
        handles.append(Line2D([], [], color=LIMIT, lw=0.9, ls=(0, (3, 2)),
                              label=f"centre's limit ({floor.radius:g} m from walls)"))
    return handles


def legend(ax: Any, level: Level | Floor, corridor: Sequence[int] = (), extra: Sequence[Any] = (), target: Any = None,
           **kwargs: Any) -> Any:
    """The axes' own labelled artists, then the level's handles; outside the plot on the right (or in
    ``target``, an axes of its own)."""
    handles, _ = ax.get_legend_handles_labels()
    options: dict[str, Any] = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": 8, "frameon": False}
    if target is not None:
        options.update(bbox_to_anchor=(0.0, 1.0), borderaxespad=0.0)
    options.update(kwargs)
    return (target or ax).legend(handles=[*handles, *extra, *level_legend(level, corridor)], **options)


def draw_path(ax, points: Sequence[Point], style: str = "-", colour: str = PLANNED, label: str = "",  # type: ignore[no-untyped-def]
              width: float = 1.8, zorder: float = 4) -> None:
    if points:
        ax.plot([p[0] for p in points], [p[1] for p in points], style, color=colour, lw=width, label=label,
                zorder=zorder)


OFFSETS = ((0, 7), (0, -13), (9, -3), (-9, -3), (9, 7), (-9, 7), (9, -13), (-9, -13), (0, 19), (0, -25),
           (18, -3), (-18, -3))
"""Where ``place_labels`` tries a label, in points from its anchor, in order."""


def place_labels(ax: Any, labels: Sequence[tuple[float, float, str, str, int]], fontsize: float = 7.0) -> int:
    """Annotate ``(x, y, text, colour, priority)`` labels (lowest priority first) where each overlaps
    no label already placed, trying the ``OFFSETS`` in turn; returns how many found no free place."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    placed: list[Any] = []
    dropped = 0
    for x, y, text, colour, _ in sorted(labels, key=lambda item: item[4]):
        for dx, dy in OFFSETS:
            ann = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=fontsize,
                              color=colour, ha="center" if dx == 0 else ("left" if dx > 0 else "right"),
                              va="center", zorder=8,
                              bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none",
                                    "alpha": 0.8})
            box = ann.get_window_extent(renderer).expanded(1.04, 1.1)
            inside = ax.get_window_extent(renderer)
            if not any(box.overlaps(other) for other in placed) and inside.contains(box.x0, box.y0) and \
                    inside.contains(box.x1, box.y1):
                placed.append(box)
                break
            ann.remove()
        else:
            dropped += 1
    return dropped


PLOT_FORMATS = ("svg", "png", "pdf")
"""The picture formats a plot is saved in, by the output's suffix."""


def plot_format(out: str | os.PathLike[str]) -> str:
    """The format a plot named ``out`` is saved in: its suffix (none: svg); ``InputError`` for another."""
    from pathlib import Path

    from ..errors import InputError

    fmt = Path(out).suffix.lower().lstrip(".") or "svg"
    if fmt not in PLOT_FORMATS:
        raise InputError(f"{out}: plots are svg, png or pdf")
    return fmt


def save(fig, out: str | os.PathLike[str]) -> None:  # type: ignore[no-untyped-def]
    """Save atomically; the format follows the suffix (svg, png, pdf)."""
    import matplotlib.pyplot as plt

    from ..errors import InputError
    from ..io import write_bytes_atomic

    try:
        fmt = plot_format(out)
    except InputError:
        plt.close(fig)
        raise
    import matplotlib

    buffer = io.BytesIO()
    # SVG text stays text (selectable, searchable, smaller) rather than outlines
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        fig.savefig(buffer, format=fmt, bbox_inches="tight", dpi=110,
                    metadata={"Date": None} if fmt == "svg" else None)
    plt.close(fig)
    write_bytes_atomic(out, buffer.getvalue())


def plot_path(level: Level | Floor, raw: Sequence[Point], points: Sequence[Point], flags: Sequence[frozenset[str]],
              corridor: Sequence[int], out: str | os.PathLike[str], title: str,
              extra: Callable[..., None] | None = None) -> None:
    fig, ax = new_figure(level, title, corridor, focus=[*raw, *points])
    draw_path(ax, raw, "--", FUNNEL, "funnel path", 1.0)
    draw_path(ax, points, "-", PLANNED, "processed path")
    labels = []
    for p, f in zip(points, flags, strict=False):
        if f:
            labels.append((p[0], p[1], ",".join(sorted(f)), "#c62828", 1))
            ax.plot([p[0]], [p[1]], "o", color="#c62828", ms=4, zorder=6)
    if points:
        ax.plot([points[0][0]], [points[0][1]], "s", color=START, ms=7, label="start", zorder=7)
        ax.plot([points[-1][0]], [points[-1][1]], "*", color=GOAL, ms=11, label="goal", zorder=7)
    if extra is not None:
        extra(ax)
    place_labels(ax, labels)
    legend(ax, level, corridor)
    save(fig, out)
