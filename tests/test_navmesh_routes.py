"""Routes on a real Recast navmesh (``tests/data/levels/nav_test.navmesh.obj``, zlib licence): corners
moved off the eroded boundary with room to turn, floors over floors kept apart (the room, the judge)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from conftest import FUZZ, ROOT, cli_run
from toolkit.compile.compiler import compile_file
from toolkit.errors import NavigationError
from toolkit.navigation import ProcessOptions, load_level
from toolkit.navigation.level import Level
from toolkit.navigation.process import ProcessedPath
from toolkit.navigation.walls import FLOOR_GAP_M, corner_room, wall_heights, walls
from toolkit.quality import scenario_from_id
from toolkit.quality.clearance import FloorArea, LevelArea
from toolkit.quality.corpora import random_pair
from toolkit.quality.run import _level_coords, run_scenario
from toolkit.routing import WIDEN_REACH, _FloorWalk, corner_margin, route_on_level, widen_corners

ANIMSETS = ROOT / "animsets"
NAVMESH = ROOT / "tests" / "data" / "levels" / "nav_test.navmesh.obj"


@pytest.fixture(scope="module")
def mesh() -> Level:
    return load_level(NAVMESH)


def _tables(name: str):  # type: ignore[no-untyped-def]
    return compile_file(ANIMSETS / f"{name}.yaml").tables


def test_a_navmesh_corner_is_moved_off_the_eroded_boundary_and_the_run_stays_on_the_mesh(mesh):
    # the lead's example: string-pulled, the path bent at the boundary vertex (6.51, -5.8) and the
    # soldier's arc cut 0.08 m off the mesh there, with no room given to the planner (room None)
    soldier = _tables("soldier")
    found = route_on_level(mesh, [13, -2.27, -16.3], [1.7, -2.27, 22], soldier, ProcessOptions.from_tables(soldier))
    margin = corner_margin(soldier, capped=False)  # (a 60-degree corner passed on the run's 4 m arc)
    assert found.disc == 0.0 and found.margin == margin and margin == pytest.approx(0.556, abs=1e-3)
    assert found.room is not None and len(found.room) == len(found.points) == 3
    assert found.room[1] > 0.54  # moved outward along its bisector by the margin (the legs turn a little with it)
    raw = found.result.raw.points[1]
    assert math.dist(raw, (6.51069, -5.80015)) < 1e-3 and 0.55 < math.dist(raw, found.points[1]) < 0.58
    assert found.room_for(found.points) == list(found.room)
    # played, the centre never leaves the mesh (Recast eroded it by the agent radius: disc 0)
    from toolkit.execution import simulate
    from toolkit.planning import Planner
    plan = Planner(soldier).plan(found.points, list(found.path.flags), room=found.room)
    sim = simulate(soldier, plan, found.points, list(found.path.flags), walkable=found.walkable,
                   room=found.room_for)
    xy = np.array([(f.x, f.y) for f in sim.frames])
    assert LevelArea(mesh).penetration(xy, 0.0).max() <= 0.0


@pytest.mark.parametrize("animset, k", [("civilian", 6), ("civilian", 55), ("sentry", 1), ("soldier", 50),
                                        ("soldier", 6)])
def test_judge_scenarios_that_left_the_navmesh_keep_on_it(animset, k):
    # N1 at main 296a6e3 (seed 1): civilian 6 169 frames off the mesh (0.12 m), civilian 55 0.12 m,
    # sentry 1, soldier 50 0.11 m; soldier 6 stopped twice (two right turns 2 m apart, rooms 0.03 / 0.09)
    tables = _tables(animset)
    scenario = scenario_from_id(f"levels/nav_test.navmesh.obj/s=1/{k}", [NAVMESH])
    result, replay = run_scenario(animset, tables, scenario, keep=True)
    assert result.error is None
    assert result.metrics["clearance_violation_frames"] == 0 and result.metrics["max_penetration_m"] == 0.0
    assert replay is not None and replay.room is not None and all(r > 0 for r in replay.room)
    if (animset, k) == ("soldier", 6):
        assert result.metrics["stops_where_path_goes_on"] == 0


def test_widening_on_a_navmesh_trades_a_little_of_a_neighbour_s_room_for_a_corner_with_none(mesh):
    # N1 soldier 11: a 9-degree corner on the boundary (room 0) whose move to 0.3 m takes its neighbour
    # from 0.277 to 0.254: the grid rule (no neighbour below what it had) refused it and the soldier
    # stopped there; the least room of the three first (leximin) takes it
    pts = [(-8.382358104797532, 1.021704945918971), (0.21068, 9.79985), (5.8129628263732025, 17.769560435164266),
           (14.448055448163052, 20.73251265419553)]
    flags = [frozenset[str]()] * 4
    wall, wh = walls(mesh), wall_heights(mesh)
    hs = [-2.26952] * 4
    rooms = corner_room(wall, pts, 0.0, 2.3094, hs, wh)
    assert rooms[1] == 0.0 and rooms[2] == pytest.approx(0.277, abs=1e-3)
    strict = widen_corners(mesh, wall, pts, flags, rooms, 0.0, 2.3094, 0.3, hs, wh, _FloorWalk(mesh))
    assert strict[1][1] == 0.0
    traded = widen_corners(mesh, wall, pts, flags, rooms, 0.0, 2.3094, 0.3, hs, wh, _FloorWalk(mesh), trade=True)
    assert min(traded[1][1:3]) >= 0.29


def test_a_navmesh_corner_is_moved_along_its_own_outward_direction_not_one_a_neighbour_flipped(mesh):
    # N1 soldier 31: a 45-degree corner 2.2 m before a 14-degree one on a wall's tip; moving the first
    # (along a bisector recomputed each pass) flipped the second's turn, whose "outside" was then the
    # wall: the first drifted 1.6 m off and the second kept room 0 (a stop); each moves at most
    # WIDEN_REACH x margin / cos(half its turn) from where the search left it
    soldier = _tables("soldier")
    found = route_on_level(mesh, [3.6974332189229484, -2.26952, 8.63457044026142],
                           [16.83219294732737, -2.26952, 1.8079154610882355], soldier,
                           ProcessOptions.from_tables(soldier))
    margin = corner_margin(soldier, capped=False)
    assert found.room is not None and len(found.points) == 4 and min(found.room[1:-1]) > 0.53
    for moved, raw in zip(found.points[1:-1], found.result.raw.points[1:-1], strict=True):
        assert math.dist(moved, raw) <= WIDEN_REACH * margin / math.cos(math.radians(45.0 / 2)) + 1e-9


def test_a_corner_is_measured_against_its_own_floor_s_walls():
    # a wall 6 m above (a bridge's edge) right over a corner leaves it all its room; one on its floor does not
    wall = np.array([[[4.9, 0.2], [4.9, 3.0]]])
    pts = [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]
    assert corner_room(wall, pts, 0.0, 2.0) == [math.inf, pytest.approx(0.1), math.inf]
    above = np.array([[6.0, 6.0]])
    assert corner_room(wall, pts, 0.0, 2.0, [0.0, 0.0, 0.0], above) == [math.inf, math.inf, math.inf]
    beside = np.array([[0.0, 0.0 + FLOOR_GAP_M]])
    assert corner_room(wall, pts, 0.0, 2.0, [0.0, 0.0, 0.0], beside)[1] == pytest.approx(0.1)


def _two_floors() -> Level:
    # floor 0: the square (0, 0)-(10, 10) at height 0; floor 1: (8, -5)-(20, 5) at height 6 (over its corner)
    verts = np.array([(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0), (8, -5, 6), (20, -5, 6), (20, 5, 6), (8, 5, 6)],
                     dtype=np.float64)
    return Level(kind="navmesh", verts=verts, polys=[(0, 1, 2, 3), (4, 5, 6, 7)], flags=[frozenset(), frozenset()],
                 portals=[[], []], source="two floors")


def test_the_judge_takes_a_centre_off_its_floor_as_outside_even_under_another_floor():
    level = _two_floors()
    area = LevelArea(level)
    assert area.floors and wall_heights(level).shape == (8, 2)
    path = ProcessedPath(points=[(1.0, 2.0), (9.0, 2.0)], heights=[0.0, 0.0], flags=[frozenset(), frozenset()],
                         corridor=[0], raw_points=[(1.0, 2.0), (9.0, 2.0)])
    judged = area.on_floor(path)
    assert isinstance(judged, FloorArea)
    xy = np.array([(9.5, 2.0), (10.5, 2.0), (10.5, 7.0)])
    # plan only: (10.5, 2) lies in floor 1's square, so it counted as inside (-0.5: floor 0's edge at x = 10)
    assert list(area.penetration(xy, 0.0)) == pytest.approx([-0.5, -0.5, 0.5])
    # on the path's floor: 0.5 m off it under floor 1, and floor 1's edge at y = 5 is no wall of floor 0
    assert list(judged.penetration(xy, 0.0)) == pytest.approx([-0.5, 0.5, 0.5])
    # a flat level (a grid map, the courtyard) has no floors: judged as before
    assert area.on_floor(path) is not area and LevelArea(load_level(ROOT / "tests" / "data" / "levels" / "arena.map")
                                                         ).on_floor(path).__class__ is LevelArea


def test_simulate_level_on_the_navmesh_plays_the_judge_s_route_and_actions(mesh):
    # (a guard, not a fix: main took one route too, the old one) the judge and `locomo simulate --level`
    # take one route on a navmesh (its corners moved, its room,
    # the floors): N1 sentry 48 (five corners, up to 0.55 m of room each), from its ends in the OBJ's axes
    sentry = _tables("sentry")
    scenario = scenario_from_id("levels/nav_test.navmesh.obj/s=1/48", [NAVMESH])
    result, replay = run_scenario("sentry", sentry, scenario, keep=True)
    assert result.error is None and replay is not None and len(replay.path.points) == 7
    ends = [mesh.to_level(p, h) for p, h in ((replay.path.points[0], replay.path.heights[0]),
                                           (replay.path.points[-1], replay.path.heights[-1]))]
    out = cli_run("simulate", str(ANIMSETS / "sentry.yaml"), "--level", str(NAVMESH),
                  "--from", ",".join(f"{v!r}" for v in ends[0]), "--to", ",".join(f"{v!r}" for v in ends[1]),
                  "--format", "json")
    assert out.exit_code == 0, out.output
    doc = json.loads(out.output)
    assert doc["actions"] == [a.as_dict() for a in replay.actions]
    assert doc["metrics"] == replay.sim.metrics


SETS = {name: _tables(name) for name in ("civilian", "sentry", "soldier")}


@settings(max_examples=30 * FUZZ, deadline=None)
@given(st.sampled_from(sorted(SETS)), st.integers(0, 10_000))
@example("sentry", 29)  # a widened corner's room measured at its old height (0.555 m; 0.633 at its own floor)
def test_a_navmesh_route_keeps_its_ends_its_legs_on_the_mesh_and_measures_its_own_room(name, k):
    # over random pairs on the mesh: the real ends are kept, every leg walks from its start's own floor
    # through portals only, the room is what the re-plans measure (room_for), and the tightest corner
    # has at least the room the search's tightest corner had
    mesh = load_level(NAVMESH)
    tables = SETS[name]
    a, b = (_level_coords(mesh, p) for p in random_pair(mesh, "nav_test.navmesh.obj", 9, k))
    try:
        found = route_on_level(mesh, a, b, tables, ProcessOptions.from_tables(tables))
    except NavigationError:
        return  # (another region of the mesh: no route)
    raw = found.result.raw.points
    assert found.points[0] == pytest.approx(raw[0]) and found.points[-1] == pytest.approx(raw[-1])
    walk = _FloorWalk(mesh)
    heights = list(found.path.heights)
    for i, (p, q) in enumerate(zip(found.points, found.points[1:], strict=False)):
        assert walk(p, q, heights[i]), (i, p, q)
    assert found.room is not None and found.room_for(found.points) == pytest.approx(list(found.room))
    # every corner widening moved has more room than it had where it was (against the same route
    # unwidened: the search's own corners all have 0 room on an eroded mesh, a bound against those could
    # not fail); 83 corners moved over 180 draws of the three sets, each gained
    from unittest import mock

    import toolkit.routing as routing

    with mock.patch.object(routing, "widen_corners", lambda _lv, _w, pts, _f, rooms, *a, **k: (pts, rooms)):
        plain = route_on_level(mesh, a, b, tables, ProcessOptions.from_tables(tables))
    assert plain.room is not None and len(plain.points) == len(found.points)
    moved = [i for i in range(1, len(found.points) - 1) if found.points[i] != plain.points[i]]
    assert all(found.room[i] > plain.room[i] for i in moved), [(i, plain.room[i], found.room[i]) for i in moved]
