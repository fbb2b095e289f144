"""Navigation: loaders, point location, A* + funnel, Moving AI scenarios, path processing, `locomo path`."""

from __future__ import annotations

import json
import math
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


def crosses_blocked(passable: np.ndarray, a, b) -> bool:
    """Whether segment a-b passes through the inside of a blocked cell (touching borders is fine)."""
    ts = {0.0, 1.0}
    for axis in (0, 1):
        lo, hi = sorted((a[axis], b[axis]))
        if b[axis] != a[axis]:
            for k in range(math.ceil(lo), math.floor(hi) + 1):
                ts.add((k - a[axis]) / (b[axis] - a[axis]))
    ts = sorted(t for t in ts if 0 <= t <= 1)
    rows, cols = passable.shape
    for t0, t1 in zip(ts, ts[1:], strict=False):
        if t1 - t0 < 1e-12:
            continue
        t = (t0 + t1) / 2
        x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
        cells = set()
        for cx in {math.floor(x), math.ceil(x) - 1}:
            for cy in {math.floor(y), math.ceil(y) - 1}:
                cells.add((cy, cx))
        if not any(0 <= r < rows and 0 <= c < cols and passable[r, c] for r, c in cells):
            return True
    return False


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_moving_ai_paths_are_no_longer_than_optimal_octile_and_cross_no_blocked_cell(name):
    level = load_grid_map(DATA / f"{name}.map")
    count = 0
    for (sx, sy, gx, gy), optimal in scenarios(name):
        path = find_path(level, (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5))
        assert path.length <= optimal * 1.001 + 1e-9, (sx, sy, gx, gy, path.length, optimal)
        for a, b in zip(path.points, path.points[1:], strict=False):
            assert not crosses_blocked(level.passable, a, b), (sx, sy, gx, gy, a, b)
        count += 1
    assert count == {"arena": 160, "den312d": 320}[name]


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
        taut = find_path(level, (s[0], s[2]), (g[0], g[2]), s[1], g[1])
        assert taut.corridor.polys == q["taut_corridor"]
        assert _same_corners(taut.points, q["detour_corners_on_taut"])
    with pytest.raises(ValueError, match="corridor must be one of taut, detour"):
        find_path(level, (s[0], s[2]), (g[0], g[2]), corridor="midpoint")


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


@pytest.mark.parametrize("corridor", ["taut", "detour"])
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
