"""Run scenarios: find or process the path, plan it, play it, measure it.

A ``Job`` is what a worker gets (plain data: the compiled tables as bytes, a chunk of scenarios);
``run_job`` returns one ``ScenarioResult`` per scenario, in order. Every step is the library's
public one, the same as ``locomo simulate --path`` (synthetic corpora: the path is processed as a
polyline on open ground) or ``locomo simulate --level`` (levels corpus), so a scenario's figures can
be checked against ``locomo simulate --trace``: a level scenario takes ``toolkit.routing``'s route
(the corner margin, each corner's room, the room of the executor's re-plans), as ``simulate --level``
does. Worker processes keep what they loaded (tables by their hash, levels by path) for the next chunk.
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
from ..kinds import ActionKind
from ..navigation import Level, Polyline, ProcessedPath, ProcessOptions, load_level, path_from_polyline
from ..planning import Planner
from ..planning.model import Plan
from ..routing import DEFAULT_RADIUS_M, Route, radius_of, route_on_level
from .clearance import Hallway, LevelArea
from .corpora import HALLWAY_HALF_WIDTH_M, Scenario, path_document, random_pair, read_scen, scen_map
from .metrics import measure

DT = 1.0 / 60.0
PAIR_ATTEMPTS = 20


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
    group: str = ""
    """What the judge also holds apart (``judge.check``): the corpus, or a levels scenario's
    ``levels/<level file>`` (``group_of``); a share pooled over several maps hides a map that fails."""


def group_of(scenario: Scenario) -> str:
    """``scenario``'s group: its corpus, and for a level its file's name (``levels/arena.map``)."""
    return scenario.corpus if scenario.level is None else f"{scenario.corpus}/{Path(scenario.level).name}"


@lru_cache(maxsize=8)
def _tables(data: bytes) -> Tables:
    return tables_from_json(data)


_PLANNERS: dict[int, Planner] = {}
KEPT_PLANNERS = 8
"""How many sets' planners a process keeps (the sets a run judges: a worker reads each set once)."""


def kept_planner(tables: Tables) -> Planner:
    """The planner this process keeps for ``tables``, as a game keeps one per set: its look-up tables
    (ends, foot grids) are built by its first plan, not again for every scenario, so
    ``planning_us_per_segment`` is the planning a running game pays (a new planner's first plan cost
    ~1 ms more than a kept one's 0.1 ms on arena). Plans do not depend on it (test)."""
    planner = _PLANNERS.get(id(tables))
    if planner is None or planner.t is not tables:
        if len(_PLANNERS) >= KEPT_PLANNERS:
            _PLANNERS.pop(next(iter(_PLANNERS)))
        planner = _PLANNERS[id(tables)] = Planner(tables)
    return planner


@lru_cache(maxsize=8)
def level_area(path: str) -> tuple[Level, LevelArea]:
    p = Path(path)
    if p.suffix.lower() == ".scen":
        p = scen_map(p, read_scen(p))
    level = load_level(p)
    return level, LevelArea(level)


def open_ground(points: Sequence[tuple[float, float]], name: str) -> Level:
    """Open ground around a synthetic path (as a polyline without a corridor is read)."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    m = 1e6
    verts = np.array([(min(xs) - m, min(ys) - m, 0.0), (max(xs) + m, min(ys) - m, 0.0),
                      (max(xs) + m, max(ys) + m, 0.0), (min(xs) - m, max(ys) + m, 0.0)])
    return Level(kind="polyline", verts=verts, polys=[(0, 1, 2, 3)], flags=[frozenset()], portals=[[]], source=name)


def _path(scenario: Scenario, options: ProcessOptions, tables: Tables,
          ) -> tuple[object, object, object, float, Route | None]:
    """(processed path, walkable area, walkable test for the executor, the radius of the disc the
    area is judged with, the route on the level: None on open ground).

    A level scenario's path is ``routing.route_on_level``'s (as ``locomo simulate --level`` finds
    it): the disc is the character's on grid maps, 0 on a navmesh, which Recast erodes by the agent
    radius when it bakes it, so that its polygons are already where the centre may go."""
    if scenario.level is None:
        pts = [tuple(p) for p in scenario.points]
        poly = Polyline(list(pts), list(scenario.flags), open_ground(pts, scenario.id))  # type: ignore[arg-type]
        path = path_from_polyline(poly, options).path
        return path, Hallway(path.points, HALLWAY_HALF_WIDTH_M), None, radius_of(tables), None
    level, area = level_area(scenario.level)
    if scenario.points:  # a .scen row: cell coordinates
        ends = [(list(scenario.points[0]), list(scenario.points[1]))]
    else:
        seed, k = int(scenario.tags[0]), int(scenario.tags[1])
        ends = [(_level_coords(level, a), _level_coords(level, b))
                for a, b in (random_pair(level, Path(scenario.level).name, seed, k, attempt)
                             for attempt in range(PAIR_ATTEMPTS))]
    found = None
    for start, goal in ends:  # the first pair with a route
        try:
            found = route_on_level(level, start, goal, tables, options, level_walls=area.walls)
            break
        except NavigationError:
            continue
    if found is None:
        if scenario.points:
            raise NavigationError(f"{Path(scenario.level).name}: no route between the row's start and goal")
        raise NavigationError(f"{Path(scenario.level).name}: no connected start and goal in {PAIR_ATTEMPTS} "
                              "draws")  # pragma: no cover - a level with walkable area has some connected pair
    return found.path, area.on_floor(found.path), found.walkable, found.disc, found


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
    route: Route | None = None
    """The route on the level (None: open ground): the level searched, whose polygons the path's
    corridor indexes, and the disc (``navigation.plot.Floor.of``)."""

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
        path, area, walkable, disc, found = _path(scenario, options, tables)
        points = [(float(p[0]), float(p[1])) for p in path.points]  # type: ignore[attr-defined]
        flags = list(path.flags)  # type: ignore[attr-defined]
        start_state = tables.state_index(scenario.start_stance, "stance") if scenario.start_stance else None
        planner = kept_planner(tables)
        t0 = time.perf_counter()
        room = found.room if found is not None else None
        plan: Plan = planner.plan(points, flags, start_state=start_state, facing=scenario.facing, room=room)
        planning = time.perf_counter() - t0
        sim = simulate(tables, plan, points, flags, dt=dt, walkable=walkable,  # type: ignore[arg-type]
                       room=found.room_for if found is not None else None)
        facing = scenario.facing if scenario.facing is not None else \
            math.degrees(math.atan2(points[1][1] - points[0][1], points[1][0] - points[0][0]))
        metrics = measure(tables, sim, points, flags, points[0], facing, area, disc, dt,  # type: ignore[arg-type]
                          planned=plan.actions)
    except (LocomoError, KeyError) as exc:
        message = str(exc) if not isinstance(exc, KeyError) else f"unknown stance {exc}"
        return ScenarioResult(scenario.id, animset, scenario.corpus, scenario.path_dict(), {}, message,
                              group=group_of(scenario)), None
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
    replay = Replay(sim, plan, path, level, None if room is None else tuple(room), found) if keep else None  # type: ignore[arg-type]
    return ScenarioResult(scenario.id, animset, scenario.corpus, path_doc, metrics, None, clips, gaits,
                          group_of(scenario)), replay


def run_job(job: Job) -> list[ScenarioResult]:
    tables = _tables(job.tables_json)
    return [run_scenario(job.animset, tables, s, job.dt)[0] for s in job.scenarios]


def chunks(scenarios: Sequence[Scenario], size: int) -> list[tuple[Scenario, ...]]:
    return [tuple(scenarios[i:i + size]) for i in range(0, len(scenarios), max(1, size))]


__all__ = ["DEFAULT_RADIUS_M", "DT", "Job", "ScenarioResult", "chunks", "radius_of", "run_job", "run_scenario"]
