"""The JSON documents the commands print: a path answer, a plan, a simulation and a crowd run.

Each is built here from the library's results, as plain data (lists, dicts, numbers rounded as the
commands print them), so that a program reads the same document the command line writes and a test
asserts it exactly. ``dumps`` writes a document the way its command prints it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from enum import Enum
from pathlib import Path
from typing import Any

from .errors import NavigationError


class Layout(Enum):
    """How a document is laid out as text."""

    KEY_PER_LINE = "key per line"
    """One top-level key a line, each value on one line (path and plan: a line per list, greppable)."""
    INDENTED = "indented"
    """``json.dumps(indent=1)`` (simulate and crowd)."""
    RESULT_PER_LINE = "result per line"
    """``{"results": [...]}`` with one result a line (``path --queries``)."""


def dumps(doc: dict[str, Any], layout: Layout) -> str:
    """``doc`` as JSON text laid out as ``layout`` (no final newline)."""
    if layout is Layout.INDENTED:
        return json.dumps(doc, indent=1)
    if layout is Layout.RESULT_PER_LINE:
        return '{"results": [\n' + ",\n".join(json.dumps(r) for r in doc["results"]) + "\n]}"
    return "{\n" + ",\n".join(f" {json.dumps(k)}: {json.dumps(v)}" for k, v in doc.items()) + "\n}"


def path_doc(result: Any, options: Any) -> dict[str, Any]:
    """One path answer (a ``navigation.PathResult`` searched with ``options``), in the level's own
    coordinates rounded to 6 places: points, corridor, length, flags, the funnel's raw points, and the
    minimum segment, clearance and notes it was shaped with."""
    level, path = result.level, result.path

    def coords(point: Any, height: float | None) -> list[float]:
        return [round(v, 6) for v in level.to_level(point, height if level.kind == "navmesh" else None)]

    raw_heights = result.raw.heights or [0.0] * len(result.raw.points)
    return {"points": [coords(p, h) for p, h in zip(path.points, path.heights, strict=True)],
            "corridor": path.corridor, "length": round(path.length / level.scale, 6),
            "flags": [sorted(f) for f in path.flags],
            "raw_points": [coords(p, h) for p, h in zip(result.raw.points, raw_heights, strict=True)],
            "min_segment_m": options.min_segment, "radius_m": result.radius, "notes": path.notes}


def queries_doc(level_file: str | Path, queries: Sequence[tuple[list[float], list[float]]],
                tables: Any, options: Any, up: str = "y", cell_size: float = 1.0, corridor: str = "shortest",
                radius: float | None = None, extents: str | None = None) -> dict[str, Any]:
    """``{"results": [...]}``: each query's path answer (``path_doc``) or ``{"error": message}`` when it
    has no path, in order, all on one level (a navmesh or a grid map) loaded once."""
    from .navigation import load_level, path_on_level
    from .navigation.request import search_settings

    level = load_level(level_file, up=up, cell_size=cell_size)
    rad, box = search_settings(level, tables, radius, extents)
    results: list[dict[str, Any]] = []
    for a, b in queries:
        try:
            results.append(path_doc(path_on_level(level, a, b, options, corridor=corridor, radius=rad,
                                                  extents=box), options))
        except NavigationError as exc:
            results.append({"error": str(exc)})
    return {"results": results}


def level_coords(point: Sequence[float], scale: float) -> list[float]:
    """A planned point in the level's own units, rounded to 4 places, as plans are printed."""
    return [round(v / scale, 4) for v in point]


def plan_doc(tables: Any, result: Any, plan: Any) -> dict[str, Any]:
    """A plan on a processed path (``navigation.PathResult``): the set's name, the path (points,
    flags, corridor, length, in level units), every action (``Action.as_dict`` with its start and end
    in level units), the warnings and the duration (s)."""
    level, path = result.level, result.path
    actions = []
    for a in plan.actions:
        d = a.as_dict()
        d["start"], d["end"] = level_coords(a.start, level.scale), level_coords(a.end, level.scale)
        actions.append(d)
    return {"animset": tables.animset,
            "path": {"points": [level_coords(p, level.scale) for p in path.points],
                     "flags": [sorted(f) for f in path.flags],
                     "corridor": path.corridor, "length": round(path.length / level.scale, 4)},
            "actions": actions, "warnings": plan.warnings,
            "duration": round(plan.duration, 4)}


def simulation_doc(sim: Any) -> dict[str, Any]:
    """A played plan (``execution.Simulation``): its metrics, the actions played, the events."""
    return {"metrics": sim.metrics, "actions": [a.as_dict() for a in sim.actions], "events": sim.events}


def crowd_doc(metrics: dict[str, Any]) -> dict[str, Any]:
    """A crowd run: its metrics (``CrowdResult.metrics()``)."""
    return {"metrics": metrics}
