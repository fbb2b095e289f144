"""Landmarks (ALT) in the compiled Polyanya: each landmark's distances to the mesh's vertices are the
shortest (the exhaustive search against one query a vertex), the bound a root gets never exceeds its
true distance to the goal, compiled and reference give the same distances, and the bound makes the
search expand fewer nodes while its paths keep the oracle's length (tests/test_anyangle.py checks
the paths themselves with the landmarks every mesh now has)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import FUZZ, inside, mesh_case
from conftest import GRIDS as grids
from toolkit.navigation import _polyanya as kernel
from toolkit.navigation import grid_level, load_obj, locate
from toolkit.navigation.anyangle import (
    LANDMARKS,
    Mesh,
    MeshArrays,
    Query,
    add_landmarks,
    build_mesh,
    landmark_distances,
    landmark_state,
    reference_kernel,
    split_vertices,
)

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from gen_level import generate  # noqa: E402
from visibility_oracle import VisibilityOracle  # noqa: E402


def _vertex_points(mesh: MeshArrays) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex id: its first slot and that slot's polygon."""
    first = np.full(mesh.vertices, -1, dtype=np.int64)
    first[mesh.vid[::-1]] = np.arange(len(mesh.vid))[::-1]
    poly_of_slot = np.searchsorted(mesh.off, np.arange(len(mesh.vid)), side="right") - 1
    return first, poly_of_slot


def _query_length(mesh: MeshArrays, a, pa: int, b, pb: int) -> float:
    query = Query(mesh, a, pa, b, pb)
    query.run(1 << 40)
    if not query.found:
        return math.inf
    return sum(math.dist(p, q) for p, q in zip(query.points, query.points[1:], strict=False))


@settings(max_examples=15 * FUZZ, deadline=None)
@given(grids)
def test_each_landmarks_distance_to_a_vertex_is_the_shortest_paths_length(passable):
    if np.count_nonzero(passable) < 2:
        return
    mesh = build_mesh(grid_level(passable))
    assert mesh.land.shape[1] >= 1
    first, poly_of_slot = _vertex_points(mesh)
    split = split_vertices(mesh)
    for j, lv in enumerate(mesh.landmarks[:3].tolist()):
        source = (float(mesh.px[first[lv]]), float(mesh.py[first[lv]]))
        for v in range(mesh.vertices):
            e = int(first[v])
            want = _query_length(mesh, source, int(poly_of_slot[first[lv]]), (float(mesh.px[e]), float(mesh.py[e])),
                                 int(poly_of_slot[e]))
            if split[v]:  # (two points: no distance a root could use; each side's slots are checked below)
                assert math.isnan(mesh.land[v, j])
                continue
            got = mesh.land[v, j]
            assert got == want or abs(got - want) <= 1e-9 * max(1.0, want), (j, v, got, want)
        # Per slot: a path whose last leg is in the slot's polygon, so never shorter than the vertex's.
        by_vertex = np.full(mesh.vertices, math.inf)
        np.minimum.at(by_vertex, mesh.vid, mesh.slot_land[:, j])
        assert np.all(mesh.slot_land[:, j] >= by_vertex[mesh.vid])


@settings(max_examples=25 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_the_bound_a_root_gets_is_never_more_than_its_distance_to_the_goal(passable, seed):
    case = mesh_case(passable, seed)
    if case is None:
        return
    free, rng, level, mesh = case
    plain = reference_kernel()
    first, poly_of_slot = _vertex_points(mesh)
    corners = sorted({int(v) for v in mesh.vid[mesh.corner]})
    for _ in range(2):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        if rng.random() < 0.3:  # (a goal on a cell corner: held by up to four polygons, maybe two regions)
            goal = (float(c1 + rng.integers(0, 2)), float(r1 + rng.integers(0, 2)))
        else:
            goal = inside((r1, c1), rng)
        start = inside((r0, c0), rng)
        ls, lg = locate(level, start), locate(level, goal)
        starts, goals = np.empty(64, dtype=np.int64), np.empty(64, dtype=np.int64)
        ns = plain.fan(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.eps, ls.poly, ls.point[0], ls.point[1], starts)
        ng = plain.fan(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.eps, lg.poly, lg.point[0], lg.point[1], goals)
        sf = np.array([ls.point[0], ls.point[1], lg.point[0], lg.point[1], math.inf, 0.0])
        gb = landmark_state(mesh)
        plain.end_bounds(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.slot_land, mesh.cover, mesh.cover_off, gb, starts,
                         ns, goals, ng, sf)
        k = mesh.land.shape[1]
        for j in range(k):  # d(L, goal) from below and from above (equal, up to rounding, when tight)
            assert gb[j] <= gb[k + j] + 1e-12 * max(1.0, abs(gb[k + j]))
        whole = _query_length(mesh, ls.point, ls.poly, lg.point, lg.poly)
        assert sf[kernel.START_BOUND] <= whole
        for v in corners:
            e = int(first[v])
            true = _query_length(mesh, (float(mesh.px[e]), float(mesh.py[e])), int(poly_of_slot[e]), lg.point, lg.poly)
            bound = plain._bound(mesh.land, gb, sf, v)
            assert bound <= true, (v, bound, true)


@settings(max_examples=15 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_compiled_and_reference_give_the_same_landmark_distances(passable, seed):
    free = np.argwhere(passable)
    if len(free) < 1:
        return
    level = grid_level(passable)
    mesh = build_mesh(level)
    r, c = free[np.random.default_rng(seed).integers(len(free))]
    where = locate(level, (c + 0.5, r + 0.5))
    compiled = landmark_distances(mesh, where.point, where.poly)
    plain = landmark_distances(mesh, where.point, where.poly, kernel=reference_kernel())
    assert compiled is not None and plain is not None
    assert np.array_equal(compiled[0], plain[0]) and compiled[1] == plain[1]
    if compiled[1] > 1:  # (a budget it does not fit in: no distances)
        assert landmark_distances(mesh, where.point, where.poly, max_steps=compiled[1] - 1) is None


def test_landmarks_take_fewer_expansions_for_the_oracles_lengths_on_a_rooms_level():
    passable = np.array([[c == "." for c in row] for row in generate(96, 64, 312)])
    level = grid_level(passable)
    mesh = build_mesh(level)
    assert mesh.land.shape[1] == LANDMARKS
    bare = MeshArrays(Mesh(level))  # the same mesh without landmarks
    assert bare.land.shape[1] == 0
    oracle = VisibilityOracle(passable)
    rng = np.random.default_rng(7)
    free = np.argwhere(passable)
    with_steps = without_steps = 0
    for _ in range(40):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        a, b = inside((r0, c0), rng), (c1 + 0.5, r1 + 0.5)
        la, lb = locate(level, a), locate(level, b)
        lengths = []
        for m in (mesh, bare):
            query = Query(m, la.point, la.poly, lb.point, lb.poly)
            query.run(1 << 40)
            lengths.append(sum(math.dist(p, q) for p, q in zip(query.points, query.points[1:], strict=False)))
            if m is mesh:
                with_steps += query.steps
            else:
                without_steps += query.steps
        want = oracle.shortest(a, b)
        assert all(abs(length - want) <= 1e-9 * max(1.0, want) for length in lengths)
    assert with_steps < 0.7 * without_steps, (with_steps, without_steps)


def test_a_navmesh_gets_landmarks_and_no_bound_at_a_vertex_where_regions_touch():
    level = load_obj(ROOT / "tests" / "data" / "levels" / "nav_test.navmesh.obj")
    mesh = build_mesh(level)
    assert mesh.land.shape == (mesh.vertices, LANDMARKS)
    split = split_vertices(mesh)
    assert np.all(np.isnan(mesh.land[split])) and not np.any(np.isnan(mesh.land[~split]))
    add_landmarks(mesh, 0)
    assert mesh.land.shape == (mesh.vertices, 0) and mesh.slot_land.shape == (len(mesh.vid), 0)
    add_landmarks(mesh, 16, max_steps=10)  # (too little to set even one up: none, and the search as before)
    assert mesh.land.shape == (mesh.vertices, 0) and len(mesh.landmarks) == 0


@settings(max_examples=15 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_a_landmarks_exact_distance_to_a_goal_is_the_shortest_paths_length(passable, seed):
    case = mesh_case(passable, seed, 1)
    if case is None:
        return
    free, rng, level, mesh = case
    k = mesh.land.shape[1]
    assert mesh.cover_off.shape == (len(mesh.dead) * k + 1,) and mesh.cover_off[-1] == len(mesh.cover)
    first, poly_of_slot = _vertex_points(mesh)
    plain = reference_kernel()
    goals = np.empty(64, dtype=np.int64)
    for _ in range(3):
        r, c = free[rng.integers(len(free))]
        if rng.random() < 0.3:  # (on a cell corner: held by up to four polygons)
            goal = (float(c + rng.integers(0, 2)), float(r + rng.integers(0, 2)))
        else:
            goal = inside((r, c), rng)
        lg = locate(level, goal)
        ng = plain.fan(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.eps, lg.poly, lg.point[0], lg.point[1], goals)
        for j, lv in enumerate(mesh.landmarks[:4].tolist()):
            e = int(first[lv])
            want = _query_length(mesh, (float(mesh.px[e]), float(mesh.py[e])), int(poly_of_slot[e]), lg.point, lg.poly)
            for module in (plain, kernel):
                got = module._goal_distance(mesh.cover, mesh.cover_off, k, j, goals, ng, lg.point[0], lg.point[1])
                assert got == want or abs(got - want) <= 1e-9 * max(1.0, want), (j, goal, got, want)
