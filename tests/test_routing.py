"""One route for a set on a level (``toolkit.routing``): the judge, ``simulate --level`` and the
executor's re-plans search and plan the same way."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from conftest import ROOT, cli_run
from toolkit.compile.compiler import compile_file
from toolkit.errors import NavigationError
from toolkit.execution import Obstacle, simulate
from toolkit.navigation import ProcessOptions, load_level, segment_walkable
from toolkit.navigation.walls import corner_room, walls
from toolkit.planning import Planner
from toolkit.quality import scenario_from_id
from toolkit.quality.run import run_scenario
from toolkit.routing import (
    MARGIN_STEPS,
    WIDEN_MIN_GAIN_M,
    corner_margin,
    merge_corners,
    merge_length,
    radius_of,
    route,
    route_on_level,
    widen_corners,
)

ANIMSETS = ROOT / "animsets"
LEVELS = ROOT / "tests" / "data" / "levels"


@pytest.mark.parametrize("animset, sid, stops", [("sentry", "levels/den312d.map.scen/302", 0),
                                                 ("soldier", "levels/den312d.map.scen/302", 0)])
def test_simulate_level_on_a_judge_scenario_plays_the_judge_s_actions_and_metrics(animset, sid, stops):
    # the judge stopped both at the second corner of a 2.24 m jog (the sentry's sharp turn would enter on
    # the wrong foot, the soldier's curve left no room); the soldier's run_turn_l30 now starts on the right
    # foot 0.02 s after it struck (fitting.landed_late), and the sentry's route makes the jog's two corners
    # one (shorter than its merge length, 2.7 m): both run it through. simulate --level must plan the same
    # path with the same room
    tables = compile_file(ANIMSETS / f"{animset}.yaml").tables
    scen = LEVELS / "den312d.map.scen"
    scenario = scenario_from_id(sid, [LEVELS / "den312d.map", scen])
    result, replay = run_scenario(animset, tables, scenario, keep=True)
    assert result.error is None and result.metrics["stops_where_path_goes_on"] == stops
    assert result.metrics["wrong_foot_entries"] == 0
    (x0, y0), (x1, y1) = scenario.points
    out = cli_run("simulate", str(ANIMSETS / f"{animset}.yaml"), "--level", str(LEVELS / "den312d.map"),
                  "--from", f"{x0},{y0}", "--to", f"{x1},{y1}", "--format", "json")
    assert out.exit_code == 0, out.output
    doc = json.loads(out.output)
    assert doc["actions"] == [a.as_dict() for a in replay.actions]
    assert doc["metrics"] == replay.sim.metrics
    assert doc["events"] == replay.sim.events


def test_a_route_is_searched_with_the_corner_margin_and_falls_back_to_less_where_no_route(tmp_path):
    tables = compile_file(ANIMSETS / "sentry.yaml").tables
    options = ProcessOptions.from_tables(tables)
    radius, margin = radius_of(tables), corner_margin(tables)
    assert (radius, margin) == (0.3, 0.3)  # the sentry's running turns cut 0.3 m or more: the cap
    # two rooms joined by a gap one cell wide and three long: a centre 0.6 or 0.5 m from every wall
    # cannot pass it; the search takes the next step of the margin, radius + margin / 3
    rows = [".....@@@....."] * 2 + ["." * 13] + [".....@@@....."] * 2
    grid = tmp_path / "gap.map"
    grid.write_text("type octile\nheight 5\nwidth 13\nmap\n" + "\n".join(rows) + "\n")
    level = load_level(grid)
    through = route_on_level(level, [1.5, 2.5], [11.5, 2.5], tables, options)
    assert MARGIN_STEPS == 3 and through.result.radius == pytest.approx(radius + margin / 3)
    assert (through.margin, through.disc) == (margin, radius)
    assert through.room == (math.inf, math.inf)  # a straight path: no corner
    # den312d's row 50: both ends lie 0.5 m from a wall, nearer than radius + margin, so the search moves
    # them 0.1 m out at the full margin and puts them back as the path's ends (searched at radius + 2/3 of
    # the margin, every corner had less room: 0.2 / 0.306 / 0.2); the corners' room is measured with the
    # disc against the level's own walls (the searched level's touches the path)
    den = load_level(LEVELS / "den312d.map")
    wide = route_on_level(den, [10.5, 10.5], [19.5, 24.5], tables, options)
    assert wide.result.radius == pytest.approx(radius + margin)
    assert wide.points[0] == (10.5, 10.5) and wide.points[-1] == (19.5, 24.5)
    assert [tuple(round(v, 6) for v in p) for p in (wide.result.raw.points[0], wide.result.raw.points[-1])] == \
        [(10.4, 10.5), (19.6, 24.5)]
    assert wide.room[0] == wide.room[-1] == math.inf and len(wide.room) == len(wide.path.points) == 4
    # (searched: five points, rooms 0.2 / 0.428 / 0.226; the 1.1 m hook from the real start to the
    # searched one is dropped, the start's line to the next corner walkable at the radius: merge_corners;
    # the last corner then taken wider, as far as its legs may follow: widen_corners)
    assert [round(r, 3) for r in wide.room[1:-1]] == [0.41, 0.248]
    # the executor's detour test holds the real ends (they are off the level searched at the margin)
    assert wide.walkable(wide.points[0], wide.points[1]) and wide.walkable(wide.points[-2], wide.points[-1])
    assert not segment_walkable(wide.result.level, wide.points[0], wide.points[1])
    assert wide.room_for(wide.points) == list(wide.room)
    # den312d's row 0: the start moved out turned at once (a 0.14 m leg, a fail-safe step); the corner it
    # made is dropped where the real start sees past it
    row0 = route_on_level(den, [10.5, 11.5], [13.5, 12.5], tables, options)
    assert row0.result.radius == pytest.approx(radius + margin) and row0.points == [(10.5, 11.5), (13.5, 12.5)]
    walled = tmp_path / "walled.map"
    walled.write_text("type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n..@..\n")
    with pytest.raises(NavigationError):
        route_on_level(load_level(walled), [0.5, 1.5], [4.5, 1.5], tables, options)


def test_on_a_navmesh_the_route_moves_its_corners_off_the_boundary_and_gives_them_their_room():
    # string-pulled corners lie on the eroded boundary (room 0 there made every corner a stop; no room
    # at all let the arcs cut the erosion band): the courtyard's corner at (20, 6) is moved outward with
    # the set's whole margin (no search is narrowed by it) and still turns on the run, then jumps
    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    found, where = route(tables, None, None, None, None)  # the bundled courtyard navmesh
    margin = corner_margin(tables, capped=False)
    assert where == "courtyard.obj" and (found.margin, found.disc, found.result.radius) == (margin, 0.0, 0.0)
    assert margin > corner_margin(tables) == radius_of(tables)  # (a grid map's is capped at the radius)
    assert found.room is not None and found.room_for(found.points) == list(found.room) and found.walls is not None
    assert math.dist(found.result.raw.points[1], (20.0, 6.0)) < 1e-6 and found.room[1] > 0.3
    plan = Planner(tables).plan(found.points, list(found.path.flags), room=found.room)
    assert [a.clip for a in plan.actions][2:5] == ["run_turn_l45_lf", "run_loop", "run_jump_takeoff"]


def test_a_polyline_route_has_no_room(tmp_path):
    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    poly = tmp_path / "p.json"
    poly.write_text(json.dumps({"points": [[0, 0], [10, 0], [10, 10]]}))
    found, where = route(tables, None, None, None, poly)
    assert where == "p.json" and found.room is None and found.room_for(found.points) is None


def test_routing_imports_first_without_a_cycle():
    # the package-level cycle tests/test_imports.py does not see: routing before the judge's package
    done = subprocess.run([sys.executable, "-c", "import toolkit.routing"], cwd=ROOT, capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stderr


def test_a_re_plan_is_held_to_the_room_the_executor_is_given_for_its_path():
    # run into an obstacle 5 m along a 20 m leg before a 90-degree corner: with room the re-plan
    # turns it with the running turn; with none at the corner it stops there (the room is asked for
    # the re-planned points, which end with the rest of the path)
    sentry = compile_file(ANIMSETS / "sentry.yaml").tables
    points = [(0.0, 0.0), (20.0, 0.0), (20.0, 10.0)]
    plan = Planner(sentry).plan(points)
    asked: list[list[tuple[float, float]]] = []

    def room(value):  # type: ignore[no-untyped-def]
        def of(pts):  # type: ignore[no-untyped-def]
            asked.append(list(pts))
            return [math.inf] + [value] * (len(pts) - 2) + [math.inf]
        return of

    turned = simulate(sentry, plan, points, obstacles=[Obstacle(5.0, 0.0, 0.3)], room=room(math.inf))
    stopped = simulate(sentry, plan, points, obstacles=[Obstacle(5.0, 0.0, 0.3)], room=room(0.0))
    assert [e["event"] for e in turned.events] == ["obstacle_hit", "replan"]
    assert len(asked) == 2 and asked[0] == asked[1] and asked[0][-2:] == points[1:]
    ends = [[a.clip for a in sim.actions if a.end_kind is not None] for sim in (turned, stopped)]
    assert ends[0][0] == "sentry_turn_run_l90"
    assert [a.end_kind for a in stopped.actions if a.end_kind is not None] == ["stop", "stop"]


def _open_grid(tmp_path, rows):
    grid = tmp_path / "g.map"
    grid.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n")
    return load_level(grid)


def test_two_corners_a_short_leg_apart_are_merged_where_the_legs_meet_or_at_the_leg_s_middle(tmp_path):
    level = _open_grid(tmp_path, ["." * 12] * 12)
    none = frozenset()
    # two left turns of 45 degrees 1.41 m apart: one corner of 90 where the legs before and after meet
    pts, fl = merge_corners(level, [(1.0, 1.0), (5.0, 1.0), (6.0, 2.0), (6.0, 6.0)], [none] * 4, 1.5)
    assert pts == [(1.0, 1.0), (6.0, 1.0), (6.0, 6.0)] and fl == [none] * 3
    # a jog (left 45, right 45): the legs never meet; one point at the short leg's middle
    pts, _ = merge_corners(level, [(1.0, 1.0), (5.0, 1.0), (6.0, 2.0), (10.0, 2.0)], [none] * 4, 1.5)
    assert pts == [(1.0, 1.0), (5.5, 1.5), (10.0, 2.0)]
    # a leg as long as the merge length, or a flagged corner: kept
    assert merge_corners(level, [(1.0, 1.0), (5.0, 1.0), (6.0, 2.0), (6.0, 6.0)], [none] * 4, 1.4)[0] == \
        [(1.0, 1.0), (5.0, 1.0), (6.0, 2.0), (6.0, 6.0)]
    flagged = [none, frozenset({"stop"}), none, none]
    assert merge_corners(level, [(1.0, 1.0), (5.0, 1.0), (6.0, 2.0), (6.0, 6.0)], flagged, 1.5)[1] == flagged
    # where the legs meet is walled: the middle instead; both walled: kept
    walled = _open_grid(tmp_path, ["......@....."] + ["." * 12] * 11)  # the cell x 6-7, y 0-1
    hooked = [(1.0, 0.5), (5.3, 0.5), (6.5, 1.7), (6.5, 6.0)]
    assert merge_corners(walled, hooked, [none] * 4, 2.0)[0] == [(1.0, 0.5), (5.9, 1.1), (6.5, 6.0)]
    assert merge_corners(_open_grid(tmp_path, ["......@....."] * 2 + ["." * 12] * 10), hooked, [none] * 4,
                         2.0)[0] == hooked
    # a short last (or first) leg: its corner dropped where the line from the end past it is walkable
    assert merge_corners(level, [(1.0, 1.0), (6.0, 1.0), (6.2, 1.3)], [none] * 3, 1.5) == \
        ([(1.0, 1.0), (6.2, 1.3)], [none] * 2)
    assert merge_corners(level, [(6.2, 1.3), (6.0, 1.0), (1.0, 1.0)], [none] * 3, 1.5)[0] == [(6.2, 1.3), (1.0, 1.0)]
    hook = [(9.5, 0.3), (7.2, 1.1), (6.5, 1.1)]  # round the corner of the wall cell x 6-7, y 0-1 (0.7 m)
    assert merge_corners(walled, hook, [none] * 3, 1.5)[0] == hook  # the line to the goal crosses the cell
    assert merge_corners(level, hook, [none] * 3, 1.5)[0] == [(9.5, 0.3), (6.5, 1.1)]  # no cell there
    assert merge_corners(level, hook, [none] * 3, 0.7)[0] == hook  # as long as the merge length: kept
    # the sentry: its sharp 70-degree cuts' 1.5 m and half its run's 2.4 m stride
    assert merge_length(compile_file(ANIMSETS / "sentry.yaml").tables) == pytest.approx(1.5 + 1.2)


def test_a_corner_short_of_the_margin_is_moved_outward_along_its_bisector_and_gains_room(tmp_path):
    # a wall cell (x 5-6, y 5-6); the path runs north past it 0.32 m from it and turns left around
    # its corner (6, 6), 0.45 m from it: 0.02 m of room for a disc of 0.3
    level = _open_grid(tmp_path, ["." * 12] * 5 + [".....@......"] + ["." * 12] * 6)
    wall = walls(level)
    none = frozenset()
    pts = [(6.3182, 0.5), (6.3182, 6.3182), (0.5, 6.3182)]
    rooms = corner_room(wall, pts, 0.3, 1.75)
    assert 0.0 < rooms[1] < 0.3 - WIDEN_MIN_GAIN_M
    moved, got = widen_corners(level, wall, pts, [none] * 3, rooms, 0.3, 1.75, 0.3)
    (x, y) = moved[1]
    assert moved[0] == pts[0] and moved[2] == pts[2]
    assert x - pts[1][0] == pytest.approx(y - pts[1][1]) and x > pts[1][0]  # outward (north-east) along the bisector
    assert got[1] == pytest.approx(corner_room(wall, moved, 0.3, 1.75)[1]) and got[1] >= rooms[1] + WIDEN_MIN_GAIN_M
    # room enough already, or a flagged corner: not moved
    assert widen_corners(level, wall, pts, [none] * 3, rooms, 0.3, 1.75, rooms[1])[0] == pts
    assert widen_corners(level, wall, pts, [none, frozenset({"crouch"}), none], rooms, 0.3, 1.75, 0.3)[0] == pts
