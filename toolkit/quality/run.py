"""Run scenarios: find or process the path, plan it, play it, measure it.

A ``Job`` is what a worker gets (plain data: the compiled tables as bytes, a chunk of scenarios);
``run_job`` returns one ``ScenarioResult`` per scenario, in order. Every step is the library's
public one, the same as ``locomo simulate --path`` (synthetic corpora: the path is processed as a
polyline on open ground) or ``locomo simulate --level`` (levels corpus), so a scenario's figures can
be checked against ``locomo simulate --trace`` — except, for now, that a level scenario's path is
searched with the corner margin and planned with each corner's room (``_path``), which
``simulate --level`` does not yet do. Worker processes keep what they loaded (tables by their hash,
levels by path) for the next chunk.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..compile.tables import Tables, tables_from_json
from ..errors import LocomoError, NavigationError
from ..execution import Simulation, simulate
from ..kinds import ActionKind, ClipKind, StateKind
from ..navigation import (
    Level,
    Polyline,
    ProcessedPath,
    ProcessOptions,
    character_radius,
    load_level,
    path_from_polyline,
    path_on_level,
    segment_walkable,
)
from ..navigation.request import search_settings
from ..planning import Planner
from ..planning.core import PlanTables
from ..planning.model import Plan
from ..planning.sweep import pass_cut, turn_cut
from .clearance import Hallway, LevelArea, corner_room
from .corpora import HALLWAY_HALF_WIDTH_M, Scenario, path_document, random_pair, read_scen, scen_map
from .metrics import measure

DT = 1.0 / 60.0
DEFAULT_RADIUS_M = 0.3
"""The character's radius when the tables carry none (``settings.character_radius_m``'s default)."""
PAIR_ATTEMPTS = 20
MARGIN_STEPS = 3
"""A grid path is searched with the radius plus the corner margin, then with 2/3, 1/3 of it and none,
until one finds a route (a start or goal near a wall, a narrow passage)."""


@dataclass(frozen=True)
class Job:
    animset: str
    tables_json: bytes
    scenarios: tuple[Scenario, ...]
    dt: float = DT


@dataclass
class ScenarioResult:
    id: str
    animset: str
    corpus: str
    path: dict[str, object]
    metrics: dict[str, float]
    error: str | None = None
    clips: list[str] = field(default_factory=list)
    """What was played, as ``kind:clip`` (for the coverage atlas)."""
    gaits: list[str] = field(default_factory=list)
    """The transfers played, by state name, in order (repeats merged)."""


@lru_cache(maxsize=8)
def _tables(data: bytes) -> Tables:
    return tables_from_json(data)


@lru_cache(maxsize=8)
def level_area(path: str) -> tuple[Level, LevelArea]:
    p = Path(path)
    if p.suffix.lower() == ".scen":
        p = scen_map(p, read_scen(p))
    level = load_level(p)
    return level, LevelArea(level)


def radius_of(tables: Tables) -> float:
    """The character's radius: the set's ``settings.character_radius_m`` (compiled as
    ``derived.character_radius_m``), else ``DEFAULT_RADIUS_M`` (the setting's default, for tables
    compiled before it)."""
    value = character_radius(tables)
    return value if value is not None else DEFAULT_RADIUS_M


def corner_margin(tables: Tables) -> float:
    """The clearance a path keeps beyond the character's radius so that its corners can be turned:
    the deepest a turning clip (at its own turn, ``sweep.turn_cut``) or a passed corner's arc (60
    degrees at its gait's radius, ``sweep.pass_cut``) goes inside a corner, at most the radius."""
    c, st = tables.clips, tables.states
    into_gait = (c["kind"] == ClipKind.POSTTRANSFER) & (st["kind"][c["to"]] == StateKind.TRANSFER)
    cuts = [turn_cut(float(space) / 2, float(space) / 2, float(turn))
            for space, turn in zip(c["space"][into_gait], c["turn"][into_gait], strict=True)]
    cuts += [pass_cut(r, 60.0, math.inf, math.inf) for r in PlanTables(tables).arc if r > 0]
    return min(max(cuts, default=0.0), radius_of(tables))


def corner_span(tables: Tables) -> float:
    """How far from a corner the motion through it reaches along either segment: the longest run-in
    of a turning clip (half its space) or tangent of an arc (a 60-degree corner at its gait's radius)."""
    c, st = tables.clips, tables.states
    into_gait = (c["kind"] == ClipKind.POSTTRANSFER) & (st["kind"][c["to"]] == StateKind.TRANSFER)
    half = float(c["space"][into_gait].max()) / 2.0 if into_gait.any() else 0.0
    arcs = PlanTables(tables).arc
    return max([half] + [r * math.tan(math.radians(30.0)) for r in arcs])


def open_ground(points: Sequence[tuple[float, float]], name: str) -> Level:
    """Open ground around a synthetic path (as a polyline without a corridor is read)."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    m = 1e6
    verts = np.array([(min(xs) - m, min(ys) - m, 0.0), (max(xs) + m, min(ys) - m, 0.0),
                      (max(xs) + m, max(ys) + m, 0.0), (min(xs) - m, max(ys) + m, 0.0)])
    return Level(kind="polyline", verts=verts, polys=[(0, 1, 2, 3)], flags=[frozenset()], portals=[[]], source=name)


def _path(scenario: Scenario, options: ProcessOptions, tables: Tables,
          ) -> tuple[object, object, object, float, Level | None]:
    """(processed path, walkable area, walkable test for the executor, the radius of the disc the
    area is judged with: the character's; 0 on a navmesh, which Recast erodes by the agent radius
    when it bakes it, so that its polygons are already where the centre may go; the level searched,
    where the centre may go: None on open ground).

    On a grid map the path is searched with the character's radius plus ``corner_margin`` (room to
    turn: the deepest its arcs and turning clips go inside a corner), else, where that finds no
    route, with the radius alone; the planner holds every corner's arc or turning clip to the room
    the searched level leaves there (``clearance.corner_room``)."""
    if scenario.level is None:
        pts = [tuple(p) for p in scenario.points]
        poly = Polyline(list(pts), list(scenario.flags), open_ground(pts, scenario.id))  # type: ignore[arg-type]
        path = path_from_polyline(poly, options).path
        return path, Hallway(path.points, HALLWAY_HALF_WIDTH_M), None, radius_of(tables), None
    level, area = level_area(scenario.level)
    radius = search_settings(level, tables, None, None)[0]  # as `locomo simulate --level` searches
    margin = corner_margin(tables) if radius > 0 else 0.0
    radii = [radius + margin * k / MARGIN_STEPS for k in range(MARGIN_STEPS, -1, -1)] if margin > 0 else [radius]
    if scenario.points:  # a .scen row: cell coordinates
        ends = [(list(scenario.points[0]), list(scenario.points[1]))]
    else:
        seed, k = int(scenario.tags[0]), int(scenario.tags[1])
        ends = [(_level_coords(level, a), _level_coords(level, b))
                for a, b in (random_pair(level, Path(scenario.level).name, seed, k, attempt)
                             for attempt in range(PAIR_ATTEMPTS))]
    result = None
    for start, goal in ends:  # the first pair with a route (at the first clearance that has one)
        for r in radii:
            try:
                result = path_on_level(level, start, goal, options, radius=r)
                break
            except NavigationError:
                continue
        if result is not None:
            break
    if result is None:
        if scenario.points:
            raise NavigationError(f"{Path(scenario.level).name}: no route between the row's start and goal")
        raise NavigationError(f"{Path(scenario.level).name}: no connected start and goal in {PAIR_ATTEMPTS} "
                              "draws")  # pragma: no cover - a level with walkable area has some connected pair
    searched = result.level  # the clearance level the path was searched on: where the centre may go
    disc = 0.0 if level.kind == "navmesh" else radius_of(tables)
    return result.path, area, (lambda p, q: segment_walkable(searched, p, q)), disc, searched


def _level_coords(level: Level, p: tuple[float, float]) -> list[float]:
    polys = level.polygons_at(p)
    height = level.height_at(polys[0], p) if polys and level.kind == "navmesh" else None
    return level.to_level(p, height)


class Replay(NamedTuple):
    """What a scenario played (kept for drawing and for the view page)."""

    sim: Simulation
    plan: Plan
    path: ProcessedPath
    level: Level | None
    """The scenario's level (None: open ground)."""
    room: tuple[float, ...] | None = None
    """Per path point, the room the plan was held to (``Planner.plan``'s ``room``; None: open ground)."""

    @property
    def frames(self) -> list:
        return self.sim.frames

    @property
    def actions(self) -> list:
        return self.sim.actions


def run_scenario(animset: str, tables: Tables, scenario: Scenario, dt: float = DT,
                 keep: bool = False) -> tuple[ScenarioResult, Replay | None]:
    """One scenario's result (and, with ``keep``, what it played)."""
    options = ProcessOptions.from_tables(tables)
    try:
        path, area, walkable, disc, searched = _path(scenario, options, tables)
        points = [(float(p[0]), float(p[1])) for p in path.points]  # type: ignore[attr-defined]
        flags = list(path.flags)  # type: ignore[attr-defined]
        start_state = tables.state_index(scenario.start_stance, "stance") if scenario.start_stance else None
        planner = Planner(tables)
        t0 = time.perf_counter()
        # against the level's own walls with the judged disc (the searched level's boundary touches
        # the path at its corners: it was searched with the margin)
        room = corner_room(area.walls, points, disc, corner_span(tables)) if isinstance(area, LevelArea) else None
        plan: Plan = planner.plan(points, flags, start_state=start_state, facing=scenario.facing, room=room)
        planning = time.perf_counter() - t0
        sim = simulate(tables, plan, points, flags, dt=dt, walkable=walkable)  # type: ignore[arg-type]
        facing = scenario.facing if scenario.facing is not None else \
            math.degrees(math.atan2(points[1][1] - points[0][1], points[1][0] - points[0][0]))
        metrics = measure(tables, sim, points, flags, points[0], facing, area, disc, dt,  # type: ignore[arg-type]
                          planned=plan.actions)
    except (LocomoError, KeyError) as exc:
        message = str(exc) if not isinstance(exc, KeyError) else f"unknown stance {exc}"
        return ScenarioResult(scenario.id, animset, scenario.corpus, scenario.path_dict(), {}, message), None
    segments = max(len(points) - 1, 1)
    metrics["planning_us_per_segment"] = round(1e6 * planning / segments, 1)
    path_doc = path_document(scenario, points, flags)
    clips = [f"{a.kind}:{a.clip}" for a in sim.actions]
    gaits: list[str] = []
    for a in sim.actions:
        if a.kind == ActionKind.TRANSFER and a.clip in tables.clip_names:
            name = tables.state_names[int(tables.clips["from"][tables.clip_index(a.clip)])]
            if not gaits or gaits[-1] != name:
                gaits.append(name)
    level = level_area(scenario.level)[0] if scenario.level is not None else None
    replay = Replay(sim, plan, path, level, None if room is None else tuple(room)) if keep else None  # type: ignore[arg-type]
    return ScenarioResult(scenario.id, animset, scenario.corpus, path_doc, metrics, None, clips, gaits), replay


def run_job(job: Job) -> list[ScenarioResult]:
    tables = _tables(job.tables_json)
    return [run_scenario(job.animset, tables, s, job.dt)[0] for s in job.scenarios]


def chunks(scenarios: Sequence[Scenario], size: int) -> list[tuple[Scenario, ...]]:
    return [tuple(scenarios[i:i + size]) for i in range(0, len(scenarios), max(1, size))]


__all__ = ["DEFAULT_RADIUS_M", "DT", "Job", "ScenarioResult", "chunks", "radius_of", "run_job", "run_scenario"]
