"""Navigation: loaders, point location, A* + funnel, Moving AI scenarios, path processing, `locomo path`."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import FUZZ
from conftest import cli_run as run
from toolkit.errors import InputError, NavigationError
from toolkit.navigation import (
    ProcessOptions,
    find_path,
    grid_level,
    load_grid_map,
    load_obj,
    load_polyline,
    path_walkable,
    process_path,
    string_pull,
)
from toolkit.navigation.search import drop_collinear

DATA = Path(__file__).parent / "data" / "levels"
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))

from visibility_oracle import VisibilityOracle, clearance, crosses_blocked, segment_box_distance  # noqa: E402


def obj(tmp_path: Path, text: str, name: str = "level.obj") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def approx_points(points, expected, tol=1e-9):
    assert len(points) == len(expected), points
    for p, e in zip(points, expected, strict=True):
        assert math.dist(p, e) < tol, (points, expected)


# -- funnel on hand-checked meshes ---------------------------------------------------------------

L_SHAPE = """\
v 0 0 0
v 1 0 0
v 1 0 1
v 0 0 1
v 2 0 0
v 2 0 1
v 2 0 2
v 1 0 2
f 1 4 3 2
f 2 3 6 5
f 3 8 7 6
"""  # three unit squares (+Y up, plan x/z): [0,1]x[0,1], [1,2]x[0,1], [1,2]x[1,2]


def test_funnel_bends_once_around_the_inner_corner(tmp_path):
    level = load_obj(obj(tmp_path, L_SHAPE))
    path = find_path(level, (0.2, 0.5), (1.5, 1.8))
    assert path.corridor.polys == [0, 1, 2]
    approx_points(path.points, [(0.2, 0.5), (1.0, 1.0), (1.5, 1.8)])
    assert path.length == pytest.approx(math.dist((0.2, 0.5), (1, 1)) + math.dist((1, 1), (1.5, 1.8)))


def test_straight_line_through_a_corridor_has_no_corners(tmp_path):
    level = load_obj(obj(tmp_path, L_SHAPE))
    approx_points(find_path(level, (0.1, 0.5), (1.9, 0.5)).points, [(0.1, 0.5), (1.9, 0.5)])


PARTIAL = """\
v 0 0 0
v 2 0 0
v 2 0 4
v 0 0 4
v 2 0 1
v 3 0 1
v 3 0 2
v 2 0 2
v 2 0 2.5
v 3 0 2.5
v 3 0 3.5
v 2 0 3.5
v 4 0 1
v 4 0 3.5
f 1 4 3 2
f 5 8 7 6
f 9 12 11 10
f 6 7 10 11 14 13
"""  # a tall room whose right edge x=2 is shared in part by two doorways [1,2] and [2.5,3.5]


def test_partial_portals_connect_and_the_path_uses_the_near_doorway(tmp_path):
    level = load_obj(obj(tmp_path, PARTIAL))
    room_portals = sorted((p.neighbour, p.left, p.right) for p in level.portals[0])
    assert room_portals == [(1, (2.0, 2.0), (2.0, 1.0)), (2, (2.0, 3.5), (2.0, 2.5))]
    straight = find_path(level, (1.0, 3.8), (3.5, 3.0))  # the line passes the upper doorway at y = 3.48
    assert straight.corridor.polys == [0, 2, 3]
    approx_points(straight.points, [(1.0, 3.8), (3.5, 3.0)])
    path = find_path(level, (0.5, 3.9), (3.5, 3.4))  # the line would pass x = 2 at y = 3.65: above it
    assert path.corridor.polys == [0, 2, 3]
    approx_points(path.points, [(0.5, 3.9), (2.0, 3.5), (3.5, 3.4)])
    low = find_path(level, (0.5, 0.5), (3.5, 1.2))
    assert low.corridor.polys == [0, 1, 3]
    approx_points(low.points, [(0.5, 0.5), (2.0, 1.0), (3.5, 1.2)])


def test_collinear_corners_are_dropped():
    portals = [((1.0, 1.0), (1.0, 0.0)), ((2.0, 1.0), (2.0, 0.0)), ((3.0, 1.0), (3.0, 0.0))]
    assert string_pull((0.0, 0.0), (4.0, 0.0), portals) == [(0.0, 0.0), (4.0, 0.0)]
    assert drop_collinear([(0, 0), (1, 1), (2, 2), (2, 2), (3, 1)]) == [(0, 0), (2, 2), (3, 1)]


def test_funnel_zigzag_touches_each_wall_corner():
    # Doorways alternate high and low: the shortest path touches the near corner of each.
    portals = [((1.0, 3.0), (1.0, 2.0)), ((2.0, 1.0), (2.0, 0.0)), ((3.0, 3.0), (3.0, 2.0))]
    path = string_pull((0.0, 2.5), (4.0, 2.5), portals)
    assert path == [(0.0, 2.5), (1.0, 2.0), (2.0, 1.0), (3.0, 2.0), (4.0, 2.5)]


# -- loaders ----------------------------------------------------------------------------------------

TWO_FLOORS = """\
v 0 0 0
v 4 0 0
v 4 0 4
v 0 0 4
v 0 3 0
v 4 3 0
v 4 3 4
v 0 3 4
v 4 0 0
v 6 0 0
v 6 0 4
v 4 0 4
f 1 4 3 2
f 5 8 7 6
f 9 12 11 10
"""  # a ground floor and a floor 3 m above it over the same plan area; the ground continues east


def test_point_location_respects_height_on_overlapping_floors(tmp_path):
    level = load_obj(obj(tmp_path, TWO_FLOORS))
    with pytest.raises(NavigationError, match="over 2 floors"):
        find_path(level, (1.0, 1.0), (5.0, 1.0))
    ground = find_path(level, (1.0, 1.0), (5.0, 1.0), start_height=0.1)
    assert ground.corridor.polys == [0, 2]
    assert ground.heights == [0.0, 0.0]
    with pytest.raises(NavigationError, match="no route"):
        find_path(level, (1.0, 1.0), (5.0, 1.0), start_height=2.9)  # the upper floor has no stairs
    # The floors overlap in plan along x = 4 but do not connect (3 m apart).
    assert {p.neighbour for p in level.portals[1]} == set()


def test_z_up_obj_uses_x_and_y_as_plan(tmp_path):
    text = "v 0 0 5\nv 2 0 5\nv 2 2 5\nv 0 2 5\nf 1 2 3 4\n"
    level = load_obj(obj(tmp_path, text), up="z")
    assert level.from_level([1, 1, 5]) == ((1.0, 1.0), 5.0)
    path = find_path(level, (0.5, 0.5), (1.5, 1.5))
    assert path.heights == [5.0, 5.0]


def test_obj_negative_indices_clockwise_faces_and_degenerate_faces(tmp_path):
    text = "v 0 0 0\nv 0 0 1\nv 1 0 1\nv 1 0 0\nf -4 -3 -2 -1\nf 1 2 2\n"
    level = load_obj(obj(tmp_path, text))
    assert len(level.polys) == 1
    assert level.warnings and "degenerate face" in level.warnings[0] and ":6" in level.warnings[0]
    assert level.contains(0, (0.5, 0.5))


@pytest.mark.parametrize("text, message", [
    ("v 0 0\nf 1 1 1\n", ":1:1: a vertex needs three numbers"),
    ("v 0 0 nan\nf 1 1 1\n", ":1:1: vertex is not finite"),
    ("v 0 0 0\nf 1 2 3\n", ":2:1: face refers to vertex 2 of 1"),
    ("v 0 0 0\n", "no faces"),
    ("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "every face is degenerate"),
])
def test_bad_obj_files_are_clear_errors(tmp_path, text, message):
    with pytest.raises(InputError, match=message):
        load_obj(obj(tmp_path, text))


def test_grid_map_rectangles_cover_exactly_the_passable_cells():
    level = load_grid_map(DATA / "den312d.map")
    assert level.passable is not None and level.grid is not None
    assert ((level.grid >= 0) == level.passable).all()
    area = sum(abs(level.polygon(i)[2][0] - level.polygon(i)[0][0]) *
               abs(level.polygon(i)[2][1] - level.polygon(i)[0][1]) for i in range(len(level.polys)))
    assert area == level.passable.sum()


@pytest.mark.parametrize("text, message", [
    ("type octile\nheight 2\nwidth 2\n", "no 'map' line"),
    ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "says 3 rows but the file has 2"),
    ("type octile\nheight 1\nwidth 3\nmap\n..\n", "row has 2 cells, expected 3"),
    ("type octile\nheight 1\nwidth 2\nmap\n@@\n", "no passable cell"),
    ("type octile\nwidth 2\nmap\n..\n", "needs 'height N' and 'width N'"),
])
def test_bad_grid_maps_are_clear_errors(tmp_path, text, message):
    path = tmp_path / "x.map"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        load_grid_map(path)


def test_polyline_with_flags_and_corridor(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"points": [[0, 0], {"x": 5, "y": 0, "flags": ["crouch"]}, [5, 5]],
                                "corridor": [[[-1, -1], [6, -1], [6, 1], [-1, 1]], [[4, 1], [6, 1], [6, 6], [4, 6]]]}))
    poly = load_polyline(path)
    assert poly.points == [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]
    assert poly.flags == [frozenset(), frozenset({"crouch"}), frozenset()]
    assert poly.has_corridor and len(poly.level.polys) == 2
    assert [p.neighbour for p in poly.level.portals[0]] == [1]


@pytest.mark.parametrize("doc, message", [
    ({"points": [[0, 0]]}, "at least two points"),
    ({"points": [[0, 0], [1, "a"]]}, "point 1 must be"),
    ({"points": [[0, 0], {"x": 1, "y": 1, "flags": ["fly"]}]}, "unknown flag"),
    ({"points": [[0, 0], [1, 1]], "corridor": [[[0, 0], [1, 0], [2, 0]]]}, "degenerate"),
    ({"points": [[0, 0], [1, 1]], "corridor": [[[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]]]}, "not convex"),
])
def test_bad_polylines_are_clear_errors(tmp_path, doc, message):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=message):
        load_polyline(path)


# -- Moving AI benchmarks -----------------------------------------------------------------------------

def scenarios(name: str):
    for line in (DATA / f"{name}.map.scen").read_text().splitlines()[1:]:
        f = line.split("\t")
        if len(f) >= 9:
            yield tuple(map(int, f[4:8])), float(f[8])


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_moving_ai_paths_are_the_euclidean_shortest_paths_and_cross_no_blocked_cell(name):
    level = load_grid_map(DATA / f"{name}.map")
    oracle = VisibilityOracle(level.passable)
    count = 0
    for i, ((sx, sy, gx, gy), optimal) in enumerate(scenarios(name)):
        a, b = (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5)
        path = find_path(level, a, b)
        assert path.length <= optimal * (1 + 1e-5), (sx, sy, gx, gy, path.length, optimal)  # 5-digit optima
        if i % 3 == 0:  # every scenario against the oracle: bench/bench_navigation.py
            assert path.length == pytest.approx(oracle.shortest(a, b), rel=1e-9), (sx, sy, gx, gy)
        for p, q in zip(path.points, path.points[1:], strict=False):
            assert not crosses_blocked(level.passable, p, q), (sx, sy, gx, gy, p, q)
        count += 1
    assert count == {"arena": 160, "den312d": 320}[name]


@settings(max_examples=150 * FUZZ, deadline=None)
@given(st.integers(3, 9), st.integers(3, 9), st.floats(0.15, 0.45), st.integers(0, 2**32 - 1))
def test_shortest_paths_on_random_grids_equal_the_visibility_graph(rows, cols, density, seed):
    rng = np.random.default_rng(seed)
    passable = rng.random((rows, cols)) > density
    free = np.argwhere(passable)
    if len(free) < 2:
        return
    level = grid_level(passable)
    oracle = VisibilityOracle(passable)
    for _ in range(4):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        a, b = (c0 + rng.uniform(0.05, 0.95), r0 + rng.uniform(0.05, 0.95)), (c1 + 0.5, r1 + 0.5)
        expected = oracle.shortest(a, b)
        if expected == math.inf:
            with pytest.raises(NavigationError, match="no route"):
                find_path(level, a, b)
            continue
        path = find_path(level, a, b)
        assert path.length == pytest.approx(expected, rel=1e-9)
        assert path.length <= find_path(level, a, b, corridor="taut").length + 1e-9
        for p, q in zip(path.points, path.points[1:], strict=False):
            assert not crosses_blocked(passable, p, q)


def test_crossing_check_itself_catches_a_cut_corner():
    passable = np.array([[True, True], [False, True]])
    assert crosses_blocked(passable, (0.5, 0.5), (1.5, 1.5)) is False  # through the shared corner
    assert crosses_blocked(passable, (0.2, 1.0), (1.5, 1.5)) is True   # through the blocked cell


def test_navmesh_paths_are_walkable_and_straight_inside_one_island():
    level = load_obj(DATA / "nav_test.navmesh.obj")
    start, goal = (51.57069, -43.30015), (29.76069, -15.25015)  # poly centres, +Y-up plan (x, z)
    path = find_path(level, start, goal)
    assert path.points == [start, goal]
    assert path_walkable(level, path.points)
    with pytest.raises(NavigationError, match="no route"):
        find_path(level, start, (-12.13932, 14.04985))  # another island


# -- path processing --------------------------------------------------------------------------------

def corridor_level(width: int, height: int, blocked: list[tuple[int, int, int, int]]):
    grid = np.ones((height, width), dtype=bool)
    for c0, r0, c1, r1 in blocked:
        grid[r0:r1, c0:c1] = False
    return grid_level(grid)


def test_short_segments_are_removed_where_a_shortcut_is_walkable():
    level = corridor_level(20, 10, [])
    from toolkit.navigation.search import Corridor, RawPath, locate

    pts = [(1.0, 1.0), (5.0, 1.0), (5.3, 1.2), (10.0, 5.0)]
    raw = RawPath(locate(level, pts[0]), locate(level, pts[-1]), Corridor([0], []), pts)
    out = process_path(level, raw, ProcessOptions(min_segment=1.0))
    assert all(s >= 1.0 for s in out.segments())
    assert out.points[0] == pts[0] and out.points[-1] == pts[-1]
    assert any("under the minimum 1 m" in n for n in out.notes)


def test_points_closer_than_the_tolerance_merge():
    level = corridor_level(20, 10, [])
    from toolkit.navigation.search import Corridor, RawPath, locate

    pts = [(1.0, 1.0), (5.0, 1.0), (5.01, 1.0), (9.0, 4.0)]
    raw = RawPath(locate(level, pts[0]), locate(level, pts[-1]), Corridor([0], []), pts)
    out = process_path(level, raw, ProcessOptions(merge_tolerance=0.05))
    assert out.points == [(1.0, 1.0), (5.0, 1.0), (9.0, 4.0)]


def test_close_opposite_turns_move_apart_when_there_is_room():
    level = corridor_level(30, 12, [])
    from toolkit.navigation.search import Corridor, RawPath, locate

    pts = [(1.0, 2.0), (10.0, 2.0), (10.0, 3.0), (20.0, 3.0)]  # S-bend with turns 1 m apart
    raw = RawPath(locate(level, pts[0]), locate(level, pts[-1]), Corridor([0], []), pts)
    out = process_path(level, raw, ProcessOptions(turn_space=2.6))
    assert math.dist(out.points[1], out.points[2]) >= 2.6
    assert not any("failsafe" in f for f in out.flags)
    assert path_walkable(level, out.points)


def test_close_opposite_turns_without_room_mark_the_failsafe():
    # A 1-cell-wide jog: east, north, east. The funnel turns at (5, 2) and (6, 4), 2.24 m apart.
    grid = np.zeros((7, 12), dtype=bool)
    grid[1, 0:6] = True
    grid[1:5, 5] = True
    grid[4, 5:12] = True
    level = grid_level(grid)
    path = find_path(level, (0.5, 1.5), (11.5, 4.5))
    approx_points(path.points, [(0.5, 1.5), (5.0, 2.0), (6.0, 4.0), (11.5, 4.5)])
    out = process_path(level, path, ProcessOptions(turn_space=4.0, sharp_turn_deg=45))
    assert out.points == path.points  # no room to move them
    assert out.flags[1] == frozenset({"failsafe"})
    assert any("fail-safe at point 1" in n for n in out.notes)


def test_jump_areas_get_an_entry_point_and_an_approach_point(tmp_path):
    text = "\n".join(["v 0 0 0", "v 10 0 0", "v 10 0 2", "v 0 0 2", "v 11 0 0", "v 11 0 2", "v 20 0 0", "v 20 0 2",
                      "f 1 4 3 2", "usemtl jump", "f 2 3 6 5", "usemtl floor", "f 5 6 8 7"]) + "\n"
    level = load_obj(obj(tmp_path, text))
    assert level.flags == [frozenset(), frozenset({"jump"}), frozenset()]
    raw = find_path(level, (1.0, 1.0), (19.0, 1.0))
    out = process_path(level, raw, ProcessOptions(approach_distance=2.0))
    jumps = [p for p, f in zip(out.points, out.flags, strict=True) if "jump" in f]
    assert jumps == [(10.0, 1.0)]
    approach = [p for p, f in zip(out.points, out.flags, strict=True) if "approach" in f]
    assert approach == [(8.0, 1.0)]


@settings(max_examples=60 * FUZZ, deadline=None)
@given(seed=st.integers(0, 10_000), data=st.data())
def test_processed_paths_stay_inside_the_walkable_area(seed, data):
    rng = np.random.default_rng(seed)
    grid = rng.random((16, 16)) > 0.3
    free = np.argwhere(grid)
    if len(free) < 2:
        return
    level = grid_level(grid)
    a = free[data.draw(st.integers(0, len(free) - 1))]
    b = free[data.draw(st.integers(0, len(free) - 1))]
    try:
        raw = find_path(level, (a[1] + 0.5, a[0] + 0.5), (b[1] + 0.5, b[0] + 0.5))
    except NavigationError:
        return  # disconnected: a clear "no route"
    out = process_path(level, raw, ProcessOptions(min_segment=1.5, turn_space=2.0))
    for p, q in zip(out.points, out.points[1:], strict=False):
        for t in np.linspace(0, 1, 41):  # an independent check: every sample lies on a polygon
            x = (p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t)
            assert level.polygons_at(x), (p, q, x)
        assert not crosses_blocked(grid, p, q)
    assert out.points[0] == raw.points[0] and out.points[-1] == raw.points[-1]


# -- CLI ----------------------------------------------------------------------------------------------



def test_cli_path_json_on_a_grid_map():
    result = run("path", str(DATA / "arena.map"), "--from", "1.5,11.5", "--to", "40.5,40.5", "-f", "json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert set(doc) >= {"points", "corridor", "length", "flags", "raw_points"}
    assert doc["points"][0] == [1.5, 11.5] and doc["points"][-1] == [40.5, 40.5]
    pts = doc["points"]
    assert doc["length"] == pytest.approx(sum(math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False)))
    assert doc["raw_points"][0] == [1.5, 11.5]
    assert doc["min_segment_m"] == 0.7  # the soldier's shortest stop


def test_cli_path_text_and_plot(tmp_path):
    out = tmp_path / "p.svg"
    result = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", "51.57,-3.29,-43.3",
                 "--to", "29.76,-0.89,-15.25", "--plot", str(out))
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("path on nav_test.navmesh.obj (navmesh, 110 polygons): 2 points")
    assert out.read_bytes().startswith(b"<?xml")


@pytest.mark.parametrize("args, code, message", [
    (["--from", "0.5,0.5", "--to", "40.5,40.5"], 1, "the start (0.5, 0.5) is off the walkable area"),
    (["--from", "1.5,11.5", "--to", "nope"], 2, "is not X,Y or X,Y,Z"),
    (["--from", "1.5,11.5"], 2, "give --from X,Y[,Z] and --to X,Y[,Z]"),
    (["--from", "1.5,11.5", "--to", "2.5,inf"], 2, "finite numbers"),
])
def test_cli_path_errors(args, code, message):
    result = run("path", str(DATA / "arena.map"), *args)
    assert result.exit_code == code
    assert message in result.output


def test_cli_path_no_route_exits_1():
    result = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", "51.57,-3.29,-43.3",
                 "--to", "-12.14,-2.27,14.05")
    assert result.exit_code == 1 and "no route" in result.output


def test_cli_path_on_a_polyline(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps([[0, 0], [10, 0], [10.2, 0.1], [10, 10]]))
    result = run("path", str(path), "-f", "json", "--min-segment", "1")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["points"][0] == [0.0, 0.0] and doc["points"][-1] == [10.0, 10.0]
    assert len(doc["points"]) == 3


# -- Detour's own paths on the Recast navmesh (recorded from Detour; see tests/data/README.md) -------
DETOUR = json.loads((DATA / "nav_test.detour-paths.json").read_text())["queries"]


def _same_corners(ours, theirs, tol=1e-3):
    return len(ours) == len(theirs) and all(math.dist(a, b) <= tol for a, b in zip(ours, theirs, strict=True))


def _portals_along(level, polys):
    out = []
    for u, v in zip(polys, polys[1:], strict=False):
        portal = next(p for p in level.portals[u] if p.neighbour == v)
        out.append((portal.left, portal.right))
    return out


def test_the_funnel_gives_detours_corners_on_the_same_corridor():
    from toolkit.navigation import locate, string_pull

    level = load_obj(DATA / "nav_test.navmesh.obj")
    assert len(DETOUR) == 300
    for q in DETOUR:
        a = locate(level, (q["start"][0], q["start"][2]), q["start"][1])
        b = locate(level, (q["goal"][0], q["goal"][2]), q["goal"][1])
        for corridor, corners in ((q["detour_corridor"], q["detour_corners"]),
                                  (q["taut_corridor"], q["detour_corners_on_taut"])):
            assert (a.poly, b.poly) == (corridor[0], corridor[-1])
            ours = drop_collinear(string_pull(a.point, b.point, _portals_along(level, corridor)))
            assert _same_corners(ours, corners), (q["start"], q["goal"])


def test_detour_corridor_search_finds_detours_corridor_and_path_end_to_end():
    level = load_obj(DATA / "nav_test.navmesh.obj")
    for q in DETOUR:
        s, g = q["start"], q["goal"]
        path = find_path(level, (s[0], s[2]), (g[0], g[2]), s[1], g[1], corridor="detour")
        assert path.corridor.polys == q["detour_corridor"]
        assert _same_corners(path.points, q["detour_corners"])
        taut = find_path(level, (s[0], s[2]), (g[0], g[2]), s[1], g[1], corridor="taut")
        assert taut.corridor.polys == q["taut_corridor"]
        assert _same_corners(taut.points, q["detour_corners_on_taut"])
    with pytest.raises(ValueError, match="corridor must be one of shortest, taut, detour"):
        find_path(level, (s[0], s[2]), (g[0], g[2]), corridor="midpoint")


def _plan_length(points) -> float:
    return sum(math.dist(p, q) for p, q in zip(points, points[1:], strict=False))


def test_shortest_paths_on_a_recast_navmesh_are_never_longer_than_detours():
    level = load_obj(DATA / "nav_test.navmesh.obj")
    shorter = 0
    for q in DETOUR:
        s, g = q["start"], q["goal"]
        path = find_path(level, (s[0], s[2]), (g[0], g[2]), s[1], g[1])
        detour = _plan_length(q["detour_corners"])
        # Detour computes in float32 and stores corners to 6 decimals: ~1e-5 m off ours on one corridor.
        assert path.length <= detour * (1 + 1e-6) + 1e-5, (s, g, path.length, detour)
        assert path_walkable(level, path.points)
        shorter += path.length < detour * (1 - 1e-6)
        corridor = path.corridor
        assert (corridor.polys[0], corridor.polys[-1]) == (path.start.poly, path.goal.poly)
        for (u, v), (left, right) in zip(zip(corridor.polys, corridor.polys[1:], strict=False), corridor.portals,
                                          strict=True):
            assert any(p.neighbour == v and (p.left, p.right) == (left, right) for p in level.portals[u])
    assert shorter > 20


def test_cli_path_takes_the_detour_corridor_search():
    q = DETOUR[1]
    s, g = ",".join(map(str, q["start"])), ",".join(map(str, q["goal"]))
    result = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", s, "--to", g, "--corridor", "detour",
                 "--format", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["corridor"] == q["detour_corridor"]
    bad = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", s, "--to", g, "--corridor", "midpoint")
    assert bad.exit_code == 2


def test_plan_and_simulate_take_the_corridor_search_too():
    q = DETOUR[1]
    s, g = ",".join(map(str, q["start"])), ",".join(map(str, q["goal"]))
    for command in ("plan", "simulate"):
        result = run(command, "--level", str(DATA / "nav_test.navmesh.obj"), "--from", s, "--to", g,
                     "--corridor", "detour", "--format", "json")
        assert result.exit_code == 0, result.output
        doc = json.loads(result.stdout)
        if command == "plan":
            assert doc["path"]["corridor"] == q["detour_corridor"]
        else:
            assert doc["metrics"]["final_position_error_m"] < 0.02


# -- sliced queries -----------------------------------------------------------------------------------

def _sliced(level, start, goal, slice_steps, **kw):
    from toolkit.navigation import PathQuery

    query = PathQuery(level, start, goal, **kw)
    updates, before = 0, 0
    while not query.update(slice_steps):
        updates += 1
        assert query.steps - before == slice_steps  # an unfinished slice does exactly its budget
        before = query.steps
        assert not query.done
    assert query.done and query.steps - before <= slice_steps
    return query, updates


@pytest.mark.parametrize("corridor", ["shortest", "taut", "detour"])
def test_a_sliced_query_equals_the_one_piece_search_on_every_scenario(corridor):
    level = load_grid_map(DATA / "den312d.map")
    sliced_some = 0
    for (sx, sy, gx, gy), _ in list(scenarios("den312d"))[::8]:
        a, b = (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5)
        whole = find_path(level, a, b, corridor=corridor)
        for slice_steps in (1, 7):
            query, updates = _sliced(level, a, b, slice_steps, corridor=corridor)
            path = query.result()
            assert path.points == whole.points and path.corridor.polys == whole.corridor.polys
            sliced_some += updates > 0
    assert sliced_some > 10


def test_a_sliced_query_fails_as_find_path_does_and_steps_stop_when_done():
    from toolkit.navigation import PathQuery

    level = load_obj(DATA / "nav_test.navmesh.obj")
    start, other_island = (51.57069, -43.30015), (-12.13932, 14.04985)
    with pytest.raises(NavigationError) as whole:
        find_path(level, start, other_island)
    query, _ = _sliced(level, start, other_island, 3)
    with pytest.raises(NavigationError) as sliced:
        query.result()
    assert str(sliced.value) == str(whole.value)
    steps = query.steps
    assert query.update(5) is True and query.steps == steps  # no more work once done
    off = PathQuery(level, (1e4, 1e4), start)
    assert off.steps == 0 and not off.done  # locating is a step too, not the constructor's work
    with pytest.raises(NavigationError, match="off the walkable area"):
        off.result()
    with pytest.raises(ValueError, match="corridor must be one of"):
        PathQuery(level, start, start, corridor="midpoint")


def test_result_finishes_an_unfinished_query():
    from toolkit.navigation import PathQuery

    level = load_grid_map(DATA / "arena.map")
    (sx, sy, gx, gy), _ = list(scenarios("arena"))[-1]
    a, b = (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5)
    query = PathQuery(level, a, b)
    assert query.update(2) is False
    assert query.result().points == find_path(level, a, b).points and query.done


# -- Detour's query tolerance ---------------------------------------------------------------------------

RAMP = """v 0 0 0
v 10 7 0
v 10 7 4
v 0 0 4
v 10 7 0
v 20 7 0
v 20 7 4
v 10 7 4
f 1 4 3 2
f 5 8 7 6
"""


def test_points_are_located_like_detours_find_nearest_poly(tmp_path):
    from toolkit.navigation import locate
    from toolkit.navigation.search import Extents

    level = load_obj(obj(tmp_path, RAMP))  # a ramp rising 7 m over 10 m, then a flat 7 m up
    # Over the ramp, 2.07 m above its surface: within the ramp's own span (0..7) widened by 4 up.
    at = locate(level, (5.0, 2.0), 3.5 + 2.07)
    assert at.poly == 0 and at.point == (5.0, 2.0) and at.height == pytest.approx(3.5)
    # Beside the mesh (1 m off in plan): the nearest point in 3D wins, the ramp's (9, 0) at 6.3 m
    # (1.22 m away) over the flat's (10, 0) at 7 m (1.41 m away).
    near = locate(level, (9.0, -1.0), 7.0)
    assert near.poly == 0 and near.point == (9.0, 0.0) and near.height == pytest.approx(6.3)
    # Off the mesh by 1.5 m in plan: moved to the nearest edge point.
    off = locate(level, (25.0 - 3.5, 5.5), 7.0)
    assert off.poly == 1 and off.point == (20.0, 4.0)
    with pytest.raises(NavigationError, match=r"the goal \(23, 7, 2\) is off the walkable area \(nothing "
                                              r"within 2 x 2 in plan, 4 up: --extents\)"):
        locate(level, (23.0, 2.0), 7.0, "goal")
    assert locate(level, (23.0, 2.0), 7.0, "goal", Extents(3.5, 3.5, 1.0)).point == (20.0, 2.0)
    with pytest.raises(NavigationError, match="the floor there is 12.00 away in height"):
        locate(level, (15.0, 2.0), 19.0)
    with pytest.raises(ValueError, match="extents must be finite"):
        Extents(-1.0, 2.0, 2.0)


def test_grid_maps_need_exact_points_unless_extents_are_given():
    from toolkit.navigation import locate
    from toolkit.navigation.search import Extents

    level = load_grid_map(DATA / "arena.map")
    with pytest.raises(NavigationError, match=r"off the walkable area \(give --extents"):
        locate(level, (0.5, 0.5))
    snapped = locate(level, (0.5, 0.5), extents=Extents(2.0, 2.0, 0.0))
    assert snapped.poly in level.polygons_at(snapped.point)
    assert 0 < math.dist(snapped.point, (0.5, 0.5)) <= 2 * math.sqrt(2)


# -- clearance --------------------------------------------------------------------------------------------

def test_box_distance_itself():
    assert segment_box_distance((0, 0), (3, 0), (1, -1, 2, 1)) == 0.0
    assert segment_box_distance((0, 2), (3, 2), (1, -1, 2, 1)) == pytest.approx(1.0)
    assert segment_box_distance((0, 3), (3, 0), (2, 2, 3, 3)) == pytest.approx(math.sqrt(0.5))


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_paths_with_a_radius_keep_it_from_every_wall(name):
    level = load_grid_map(DATA / f"{name}.map")
    for i, ((sx, sy, gx, gy), _) in enumerate(scenarios(name)):
        if i % 2:
            continue
        a, b = (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5)
        path = find_path(level, a, b, radius=0.3)
        assert clearance(level.passable, path.points) >= 0.3 - 1e-9, (sx, sy, gx, gy)
        assert path.length >= find_path(level, a, b).length - 1e-9


def test_clearance_on_an_open_map_costs_little_and_starts_near_walls_are_refused():
    from toolkit.navigation import PathQuery

    passable = np.ones((60, 60), dtype=bool)
    passable[20:40, 28:32] = False  # one pillar in an open yard
    level = grid_level(passable)
    a, b = (30.0, 5.0), (30.0, 55.0)
    free, kept = find_path(level, a, b), find_path(level, a, b, radius=0.3)
    assert clearance(passable, kept.points) == pytest.approx(0.3)
    assert free.length < kept.length <= free.length * 1.02
    query = PathQuery(level, (27.8, 30.0), b, radius=0.3)
    with pytest.raises(NavigationError, match=r"the start \(27.8, 30\) is closer than the radius 0.3 to a wall"):
        query.result()
    assert query.level is not level and query.level.kind == "grid"
    with pytest.raises(ValueError, match="radius must be"):
        PathQuery(level, a, b, radius=-1.0)


def test_a_radius_on_a_navmesh_or_a_corridor_is_refused_and_the_open_plane_ignores_it(tmp_path):
    from toolkit.errors import UsageError
    from toolkit.navigation import clearance_level

    with pytest.raises(UsageError, match="Recast navmeshes are eroded"):
        find_path(load_obj(DATA / "nav_test.navmesh.obj"), (51.57069, -43.30015), (29.76069, -15.25015),
                  radius=0.3)
    open_plane = load_polyline(write_json(tmp_path / "p.json", [[0, 0], [5, 0]])).level
    assert clearance_level(open_plane, 0.3) is open_plane


# -- the CLI's navigation options ----------------------------------------------------------------------------

def write_json(path: Path, doc) -> Path:
    path.write_text(json.dumps(doc))
    return path


def test_cli_path_answers_many_queries_in_order(tmp_path):
    queries = write_json(tmp_path / "q.json", [{"from": [3.5, 3.5], "to": [40.5, 40.5]},
                                                {"from": [0.5, 0.5], "to": [4.5, 4.5]},
                                                {"from": [20.5, 20.5], "to": [3.5, 3.5]}])
    result = run("path", str(DATA / "arena.map"), "--queries", str(queries))
    assert result.exit_code == 1  # one query has no answer
    doc = json.loads(result.stdout)["results"]
    assert [("error" in r) for r in doc] == [False, True, False]
    one = json.loads(run("path", str(DATA / "arena.map"), "--from", "20.5,20.5", "--to", "3.5,3.5",
                         "-f", "json").stdout)
    assert doc[2] == one
    assert doc[1]["error"].startswith("the start (0.5, 0.5) is off the walkable area")
    bad = write_json(tmp_path / "bad.json", [{"from": [1, 2], "to": "x"}])
    result = run("path", str(DATA / "arena.map"), "--queries", str(bad))
    assert result.exit_code == 2 and "query 0: 'to' must be [x, y] or [x, y, z]" in result.output


def test_cli_path_radius_and_extents_options():
    args = ["path", str(DATA / "arena.map"), "--from", "3.5,3.5", "--to", "40.5,40.5", "-f", "json"]
    kept = json.loads(run(*args, "--radius", "0.5").stdout)
    assert kept["radius_m"] == 0.5 and kept["length"] > json.loads(run(*args, "--radius", "0").stdout)["length"]
    # no --radius: the set's settings.character_radius_m (the bundled soldier: the default, 0.3)
    assert json.loads(run(*args).stdout)["radius_m"] == 0.3
    snapped = run("path", str(DATA / "arena.map"), "--from", "0.5,0.5", "--to", "40.5,40.5", "--extents", "2,2,0")
    assert snapped.exit_code == 0, snapped.output
    for bad, message in ((["--radius", "-1"], "--radius must be a finite number >= 0"),
                         (["--extents", "1,2"], "--extents must be X,Y,Z"),
                         (["--extents", "1,nan,2"], "--extents must be finite numbers >= 0")):
        result = run(*args, *bad)
        assert result.exit_code == 2 and message in result.output
    navmesh = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", "51.57,-3.29,-43.3",
                  "--to", "29.76,-0.89,-15.25", "--radius", "0.5")
    assert navmesh.exit_code == 2 and "Recast navmeshes are eroded" in navmesh.output
    plan = run("plan", "--level", str(DATA / "arena.map"), "--from", "3.5,3.5", "--to", "40.5,40.5",
               "--radius", "0.3", "--cell-size", "1", "-f", "json")
    assert plan.exit_code == 0, plan.output


def test_cli_path_text_says_its_units_and_counts_in_the_singular():
    result = run("path", str(DATA / "arena.map"), "--from", "3.5,3.5", "--to", "4.5,3.5")
    assert result.exit_code == 0, result.output
    assert " 2 points, 1 cells long, corridor of 1 polygon;" in result.stdout
    metres = run("path", str(DATA / "arena.map"), "--from", "3.5,3.5", "--to", "5.5,3.5", "--cell-size", "0.5")
    assert "2 cells long (1 m)" in metres.stdout
    navmesh = run("path", str(DATA / "nav_test.navmesh.obj"), "--from", "51.57,-3.29,-43.3",
                  "--to", "29.76,-0.89,-15.25")
    assert " m long, corridor of " in navmesh.stdout


def test_a_path_exactly_through_mesh_vertices_reports_the_polygons_it_crosses(tmp_path):
    n = 6
    lines = [f"v {i} 0 {j}" for j in range(n + 1) for i in range(n + 1)]
    for j in range(n):
        for i in range(n):
            a, b, c, d = j * (n + 1) + i + 1, j * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 1
            lines += [f"f {a} {b} {c}", f"f {a} {c} {d}"]
    level_file = obj(tmp_path, "\n".join(lines) + "\n", "triangles.obj")
    result = run("path", str(level_file), "--from", "0.2,0,0.2", "--to", "5.8,0,5.8", "-f", "json")
    corridor = json.loads(result.stdout)["corridor"]
    assert corridor[0] == 0 and corridor[-1] == 2 * (n * n) - 2 and len(corridor) >= 2 * n - 1
    level = load_obj(level_file)
    for u, v in zip(corridor, corridor[1:], strict=False):
        assert any(p.neighbour == v for p in level.portals[u])


# -- limits and large inputs -------------------------------------------------------------------------------

def test_a_long_strip_of_collinear_edges_connects_each_quad_to_its_neighbours(tmp_path):
    n = 3000
    lines = [f"v {i * 0.5} 0 {z}" for i in range(n + 1) for z in (0, 1)]
    lines += [f"f {2 * i + 1} {2 * i + 2} {2 * i + 4} {2 * i + 3}" for i in range(n)]
    level = load_obj(obj(tmp_path, "\n".join(lines) + "\n", "strip.obj"))
    assert [sorted(p.neighbour for p in row) for row in level.portals[:3]] == [[1], [0, 2], [1, 3]]
    assert sum(len(row) for row in level.portals) == 2 * (n - 1)
    path = find_path(level, (0.2, 0.5), (n * 0.5 - 0.2, 0.5))
    assert path.points == [(0.2, 0.5), (n * 0.5 - 0.2, 0.5)] and len(path.corridor.polys) == n


def test_coordinates_beyond_the_limit_are_refused_with_their_line(tmp_path):
    with pytest.raises(InputError, match=r"level.obj:2:1: vertex coordinate beyond 1e\+07"):
        load_obj(obj(tmp_path, "v 0 0 0\nv 1e308 0 0\nv 1 0 1\nf 1 2 3\n"))
    with pytest.raises(InputError, match="point 1 must be"):
        load_polyline(write_json(tmp_path / "far.json", [[0, 0], [1e308, 0]]))


def test_grid_maps_too_fragmented_for_a_level_are_refused(monkeypatch):
    from toolkit.navigation import loaders

    monkeypatch.setattr(loaders, "MAX_GRID_POLYGONS", 10)
    with pytest.raises(InputError, match=r"make 32 rectangles, more than the 10 a level may have"):
        grid_level(np.indices((8, 8)).sum(axis=0) % 2 == 0)  # a checkerboard: one rectangle per cell


def test_building_the_mesh_is_one_step_of_the_first_search_and_a_prepared_mesh_needs_none():
    from toolkit.navigation import PathQuery
    from toolkit.navigation.anyangle import build_mesh, prepare_mesh

    ends = ((9.0, 1.5), (41.0, 47.5))
    cold = PathQuery(load_grid_map(DATA / "arena.map"), *ends)
    cold_path = cold.result()
    warm_level = load_grid_map(DATA / "arena.map")
    mesh = prepare_mesh(warm_level)
    assert build_mesh(warm_level) is mesh and len(mesh.off) == len(warm_level.polys) + 1
    warm = PathQuery(warm_level, *ends)
    assert warm.result().points == cold_path.points
    assert cold.steps - warm.steps == 1


def test_a_search_sliced_one_expansion_at_a_time_does_the_same_work_as_one_piece():
    from toolkit.navigation import PathQuery, anyangle

    level = load_grid_map(DATA / "den312d.map")
    anyangle.prepare_mesh(level)
    start, goal = level.center(0), level.center(len(level.polys) - 1)
    whole = PathQuery(level, start, goal)
    path = whole.result()
    assert len(path.corridor.polys) > 8
    sliced = PathQuery(level, start, goal)
    updates = 0
    while not sliced.update(1):
        updates += 1
    assert sliced.result().points == path.points and sliced.result().corridor.polys == path.corridor.polys
    # the same expansions, one per update: the state kept between calls loses nothing
    assert sliced.steps == whole.steps and updates == whole.steps - 1 > 50


def test_a_flat_level_has_one_height_and_a_navmesh_none(tmp_path):
    grid = load_grid_map(DATA / "arena.map")
    assert grid.flat_height() == 0.0
    assert load_obj(DATA / "nav_test.navmesh.obj").flat_height() is None
