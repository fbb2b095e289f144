"""What a command asks of navigation, made into a path: the level or polyline file, the ends (with
the bundled defaults), the clearance radius and locate extents, and a ``--queries`` file.

The commands ``path``, ``plan``, ``simulate`` pass their options here unchanged; a value this module
does not take is an ``OptionError`` naming the parameter, which each caller spells its own way.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ..errors import InputError, OptionError
from . import DEFAULT_CORRIDOR, Extents, PathResult, ProcessOptions, character_radius, path_from_polyline, path_on_level
from .level import Level
from .loaders import load_level, load_polyline

MAX_QUERIES_BYTES = 64 * 1024 * 1024
"""Largest ``--queries`` file read."""
MAX_QUERIES = 10_000
"""Most queries one ``--queries`` file may ask (10,000 on the courtyard: ~4 s of CPU; 150,000 ran
for minutes)."""


def search_settings(level: Level, tables: Any, radius: float | None,
                    extents: str | None) -> tuple[float, Extents | None]:
    """The clearance radius (metres) and the locate extents a search on ``level`` runs with.

    ``radius`` None is the set's character radius on grid maps (navmeshes are eroded when baked), else
    0; ``extents`` is ``"X,Y,Z"`` half-extents in the level's own axes (Y up on a Y-up navmesh), None
    for the default of ``search.locate``."""
    if radius is not None and not (math.isfinite(radius) and radius >= 0):
        raise OptionError(f"{{radius}} must be a finite number >= 0, not {radius:g}", "radius")
    if radius is None:
        radius = (character_radius(tables) or 0.0) if level.kind == "grid" else 0.0
    box = None
    if extents is not None:
        try:
            x, y, z = (float(v) for v in extents.split(","))
        except ValueError:
            raise OptionError(f"{{extents}} must be X,Y,Z (three numbers), not {extents!r}", "extents") from None
        if not all(math.isfinite(v) and v >= 0 for v in (x, y, z)):
            raise OptionError(f"{{extents}} must be finite numbers >= 0, not {extents!r}", "extents")
        plan = (x, z, y) if level.kind == "navmesh" and level.up == "y" else (x, y, z)
        box = Extents(plan[0] * level.scale, plan[1] * level.scale, plan[2] * level.scale)
    return radius, box


def polyline_path(path_file: str | Path, tables: Any, options: ProcessOptions,
                  radius: float | None = None) -> PathResult:
    """A polyline file processed for ``tables`` (clearance ``radius``, default 0)."""
    poly = load_polyline(path_file)
    rad = search_settings(poly.level, tables, radius if radius is not None else 0.0, None)[0]
    return path_from_polyline(poly, options, radius=rad)


def level_path(level_file: str | Path, start: list[float], goal: list[float], tables: Any,
               options: ProcessOptions, up: str = "y", cell_size: float = 1.0, corridor: str = DEFAULT_CORRIDOR,
               radius: float | None = None, extents: str | None = None) -> PathResult:
    """The path from ``start`` to ``goal`` on a level file, searched as ``search_settings`` says."""
    level = load_level(level_file, up=up, cell_size=cell_size)
    rad, box = search_settings(level, tables, radius, extents)
    return path_on_level(level, start, goal, options, corridor=corridor, radius=rad, extents=box)


def route(tables: Any, level_file: Path | None, start: list[float] | None, goal: list[float] | None,
          path_file: Path | None, up: str = "y", cell_size: float = 1.0, corridor: str = DEFAULT_CORRIDOR,
          radius: float | None = None, extents: str | None = None) -> tuple[PathResult, str]:
    """The processed path a plan follows and the name of what it is on: a polyline file, a level file
    with its ends, or (neither given) the bundled courtyard from DEFAULT_FROM to DEFAULT_TO."""
    from ..resources import DEFAULT_FROM, DEFAULT_LEVEL, DEFAULT_TO, bundled_level

    options = ProcessOptions.from_tables(tables)
    if path_file is not None:
        if level_file is not None:
            raise OptionError("give either {path} or {level}, not both", "path", "level")
        return polyline_path(path_file, tables, options, radius), path_file.name
    if level_file is None:
        level_file = bundled_level(DEFAULT_LEVEL)
        start = start or DEFAULT_FROM
        goal = goal or DEFAULT_TO
    if start is None or goal is None:
        raise OptionError("give {from} X,Y[,Z] and {to} X,Y[,Z] with {level}", "from", "to", "level")
    return level_path(level_file, start, goal, tables, options, up, cell_size, corridor, radius,
                      extents), level_file.name


def read_queries(path: str | Path) -> list[tuple[list[float], list[float]]]:
    """The queries of a ``--queries`` file: a JSON list of {"from": [x, y(, z)], "to": [...]}."""
    from ..io import read_input

    data = read_input(path, "queries file", MAX_QUERIES_BYTES)
    try:
        doc = json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    except RecursionError:
        raise InputError(f"{path}: JSON nested too deeply") from None
    if not isinstance(doc, list):
        raise InputError(f"{path}: a queries file is a JSON list of {{\"from\": [x, y], \"to\": [x, y]}}")
    if len(doc) > MAX_QUERIES:
        raise InputError(f"{path}: {len(doc):,} queries, more than the {MAX_QUERIES:,} one run answers; split the file")
    out = []
    for i, item in enumerate(doc):
        ends = []
        for key in ("from", "to"):
            value = item.get(key) if isinstance(item, dict) else None
            if not (isinstance(value, list) and len(value) in (2, 3) and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)):
                raise InputError(f"{path}: query {i}: {key!r} must be [x, y] or [x, y, z] with finite numbers")
            ends.append([float(v) for v in value])
        out.append((ends[0], ends[1]))
    return out


def find_path(level_file: Path, start: list[float] | None, goal: list[float] | None, tables: Any,
              options: ProcessOptions, up: str = "y", cell_size: float = 1.0, corridor: str = DEFAULT_CORRIDOR,
              radius: float | None = None, extents: str | None = None) -> PathResult:
    """The path of ``locomo path``: a polyline ``.json`` file processed as it is, or a search between
    ``start`` and ``goal`` on any other level file."""
    if level_file.suffix.lower() == ".json":
        return polyline_path(level_file, tables, options, radius)
    if start is None or goal is None:
        raise OptionError("give {from} X,Y[,Z] and {to} X,Y[,Z] (a polyline .json needs neither)", "from", "to")
    return level_path(level_file, start, goal, tables, options, up, cell_size, corridor, radius, extents)
