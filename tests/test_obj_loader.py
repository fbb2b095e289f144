"""The level loaders' reading (toolkit/navigation/loaders.py): the navmesh OBJ loader and the portal
builder (what a file gives, the errors in the file's order, the limits, portals held to a
brute-force oracle) and how a Moving AI map's lines are split."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import FUZZ
from toolkit.errors import InputError
from toolkit.navigation import Level, loaders
from toolkit.navigation.loaders import build_portals, load_obj


def write(tmp_path: Path, text: str, name: str = "level.obj") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# -- errors: the first in the file, as a reader going line by line stops at -----------------------------

@pytest.mark.parametrize("text, message", [
    ("v 0 0 0\nf 1 2 3\nv a b c\n", r"level.obj:2:1: face refers to vertex 2 of 1$"),
    ("v a b c\nf 1 2 3\n", r"level.obj:1:1: a vertex needs three numbers: 'v a b c'$"),
    ("f x 2 3\nv 1e308 0 0\n", r"level.obj:1:1: bad face index 'x'$"),
    ("v 0 0 0\nv 1e308 0 0\nf x 2 3\n", r"level.obj:2:1: vertex coordinate beyond 1e\+07: 'v 1e308 0 0'$"),
    ("v 0 0 0\nv 1 inf 0\nv 1 2\n", r"level.obj:2:1: vertex is not finite: 'v 1 inf 0'$"),
    ("v 0 0 0\nv 1 2\nv nan 0 0\n", r"level.obj:2:1: a vertex needs three numbers: 'v 1 2'$"),
    ("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1/4/1 2//2 3/3\nf 1/1 2/2 4/4\n", r"level.obj:5:1: face refers to vertex 4/4 of 3$"),
    ("v 0 0 0\nf " + "9" * 400 + " 1 1\n", r"level.obj:2:1: face refers to vertex 9{20} of 1$"),
    ("v 0 0 0\nf 0 1 1\n", r"level.obj:2:1: face refers to vertex 0 of 1$"),
])
def test_a_broken_obj_names_its_first_problem_in_file_order(tmp_path, text, message):
    with pytest.raises(InputError, match=message):
        load_obj(write(tmp_path, text))


def test_faces_keep_their_order_flags_and_warnings(tmp_path):
    text = ("v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 2 0 0\nv 2 0 1\nv 1.5 0 0.2\n"
            "f 1 2 3 4\n"          # a quad (counter-clockwise in plan x, z)
            "usemtl crouch\n"
            "f 2 3 6 5\n"          # clockwise in plan: reversed
            "f 1 1 2\n"            # repeated vertex: no area
            "f 2 5 7 6 3\n"        # not convex: kept with a warning
            "f 2 2 5 6 3 2\n")     # repeated vertices dropped, then a quad
    level = load_obj(write(tmp_path, text))
    assert level.polys == [(0, 1, 2, 3), (4, 5, 2, 1), (1, 4, 6, 5, 2), (1, 4, 5, 2)]
    assert level.flags == [frozenset(), frozenset({"crouch"}), frozenset({"crouch"}), frozenset({"crouch"})]
    path = str(tmp_path / "level.obj")
    assert level.warnings == [f"{path}:11: degenerate face (no area in plan) ignored",
                              f"{path}:12: face is not convex; it is used as its convex hull's fan, "
                              "which may cut corners"]


# -- limits ------------------------------------------------------------------------------------------------

def test_more_faces_than_the_limit_are_refused_at_the_line_past_it(tmp_path, monkeypatch):
    monkeypatch.setattr(loaders, "MAX_POLYGONS", 3)
    text = "v 0 0 0\nv 1 0 0\nv 0 0 1\n" + "f 1 2 3\n" * 4
    with pytest.raises(InputError, match=r"level.obj:7: more than 3 faces, the most an OBJ level may have$"):
        load_obj(write(tmp_path, text))


def test_faces_of_more_corners_in_all_than_the_limit_are_refused_at_the_line_past_it(tmp_path, monkeypatch):
    monkeypatch.setattr(loaders, "MAX_CORNERS", 10)
    text = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n" + "f 1 2 3 4\n" * 3
    with pytest.raises(InputError, match=r"level.obj:7: the faces have more than 10 corners in all, the most"):
        load_obj(write(tmp_path, text))


def test_a_polyline_corridor_is_held_to_the_same_polygon_and_corner_limits(tmp_path, monkeypatch):
    import json

    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    path = tmp_path / "line.json"
    path.write_text(json.dumps({"points": [[0.5, 0.5], [0.6, 0.6]], "corridor": [square] * 3}))
    monkeypatch.setattr(loaders, "MAX_POLYGONS", 2)
    with pytest.raises(InputError, match=r"line.json: a corridor of 3 polygons, more than the 2 a level may have$"):
        loaders.load_polyline(path)
    monkeypatch.setattr(loaders, "MAX_POLYGONS", 3)
    monkeypatch.setattr(loaders, "MAX_CORNERS", 11)
    with pytest.raises(InputError, match=r"line.json: the corridor's polygons have more than 11 corners in all"):
        loaders.load_polyline(path)


def test_a_file_of_more_lines_than_the_limit_is_refused_before_it_is_parsed(tmp_path, monkeypatch):
    monkeypatch.setattr(loaders, "MAX_OBJ_LINES", 10)
    with pytest.raises(InputError, match=r"level.obj: 13 lines, more than the 10 an OBJ level may have$"):
        load_obj(write(tmp_path, "v 0 0 0\n" * 12))
    with pytest.raises(InputError, match=r"level.obj: 13 lines, more than the 10"):  # old Mac breaks count too
        load_obj(write(tmp_path, "v 0 0 0\r" * 12))
    with pytest.raises(InputError, match=r"level.obj: 12 lines, more than the 10"):  # CRLF is one break
        load_obj(write(tmp_path, "v 0 0 0\r\n" * 11))


def test_faces_stacked_on_one_footprint_past_the_pair_limit_are_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(loaders, "MAX_PORTAL_CANDIDATES", 1_000)
    text = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 1 0 0\nv 2 0 0\nv 2 0 1\nv 1 0 1\n"
    text += "f 1 2 3 4\nf 5 6 7 8\n" * 40  # 40 copies of two quads side by side: 80 x 80 / 2 pairs on x = 1
    with pytest.raises(InputError, match=r"pairs of overlapping collinear edges, more than the 1,000"):
        load_obj(write(tmp_path, text))
    monkeypatch.setattr(loaders, "MAX_PORTAL_CANDIDATES", 100_000)
    level = load_obj(write(tmp_path, text))
    assert {p.neighbour for p in level.portals[0]} == set(range(1, 80, 2))  # each left quad to each right one


# -- portals against a brute-force oracle ---------------------------------------------------------------

def oracle(level: Level, tolerance: float = 0.5) -> set[tuple[int, int, tuple[float, float], tuple[float, float]]]:
    """Every (polygon, neighbour, left, right) by comparing every edge with every other: collinear
    within 1e-9, opposite directions, overlapping by more than 1e-6 of the level's size, heights
    within ``tolerance`` at both ends of the overlap (linear along each edge)."""
    x0, y0, x1, y1 = level.plan_bounds()
    tol = 1e-6 * max(x1 - x0, y1 - y0, 1.0)
    edges = []
    for pi, idx in enumerate(level.polys):
        for k in range(len(idx)):
            p, q = level.verts[idx[k]], level.verts[idx[(k + 1) % len(idx)]]
            edges.append((pi, p, q))
    out = set()
    for pa, ap, aq in edges:
        for pb, bp, bq in edges:
            if pa == pb:
                continue
            d = aq[:2] - ap[:2]
            length = math.hypot(*d)
            u = d / length
            if abs(u[0] * (bp[1] - ap[1]) - u[1] * (bp[0] - ap[0])) > 1e-9 or \
                    abs(u[0] * (bq[1] - ap[1]) - u[1] * (bq[0] - ap[0])) > 1e-9:
                continue  # not on a's line
            tb0, tb1 = float(np.dot(bp[:2] - ap[:2], u)), float(np.dot(bq[:2] - ap[:2], u))
            if not tb1 < tb0:
                continue  # not facing a
            lo, hi = max(0.0, tb1), min(length, tb0)
            if hi - lo <= tol:
                continue
            heights_agree = all(
                abs((ap[2] + (aq[2] - ap[2]) * t / length) - (bp[2] + (bq[2] - bp[2]) * (tb0 - t) / (tb0 - tb1)))
                <= tolerance for t in (lo, hi))
            if heights_agree:
                left = tuple(np.round(ap[:2] + u * hi, 9))
                right = tuple(np.round(ap[:2] + u * lo, 9))
                out.add((pa, pb, left, right))
    return out


@settings(max_examples=60 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cells=st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4), st.sampled_from([0.0, 0.0, 0.3, 2.0]),
                                st.sampled_from([None, 0.25, 0.5])), min_size=1, max_size=14),
       scale=st.sampled_from([1.0, 0.7, 1e-3, 1e4]))
def test_portals_are_every_facing_overlap_of_edges_and_nothing_else(cells, scale):
    """Unit squares on a small grid (some on higher floors, some with a T-junction splitting their
    top edge, some repeated): the builder finds exactly what comparing every edge pair finds."""
    verts: list[tuple[float, float, float]] = []
    polys: list[tuple[int, ...]] = []
    for i, j, h, split in cells:
        corners = [(i, j), (i + 1, j), (i + 1, j + 1)] + ([(i + split, j + 1)] if split else []) + [(i, j + 1)]
        polys.append(tuple(range(len(verts), len(verts) + len(corners))))
        verts += [(x * scale, y * scale, h * scale) for x, y in corners]
    level = Level(kind="navmesh", verts=np.array(verts), polys=polys, flags=[frozenset()] * len(polys))
    build_portals(level, height_tolerance=0.5 * scale)
    got = {(pa, p.neighbour, tuple(np.round(p.left, 9)), tuple(np.round(p.right, 9)))
           for pa, row in enumerate(level.portals) for p in row}
    assert got == oracle(level, 0.5 * scale)
    for row in level.portals:  # each list sorted by neighbour, then left, then right
        assert row == sorted(row, key=lambda p: (p.neighbour, p.left, p.right))


# -- Moving AI maps: only the rows the header announces are split off ---------------------------------

@pytest.mark.parametrize("tail", ["", "\n" * 1_000_000, "junk\n" * 10])
@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_a_map_reads_its_announced_rows_whatever_the_line_breaks_and_whatever_follows(tmp_path, newline, tail):
    text = newline.join(["type octile", "height 3", "width 4", "map", "..@.", ".@..", "....", ""]) + tail
    path = tmp_path / "level.map"
    path.write_bytes(text.encode())
    level = loaders.load_grid_map(path)
    assert level.passable is not None and level.passable.tolist() == [
        [True, True, False, True], [True, False, True, True], [True, True, True, True]]


def test_a_map_with_fewer_rows_than_announced_says_how_many_it_has(tmp_path):
    path = write(tmp_path, "type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "level.map")
    with pytest.raises(InputError, match=r"level.map: the header says 3 rows but the file has 2$"):
        loaders.load_grid_map(path)
