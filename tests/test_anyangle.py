"""The compiled Polyanya (``toolkit/navigation/_polyanya.py`` under numba) against the same source run
as plain Python (``anyangle.reference_kernel``) and against the visibility-graph oracle of
bench/visibility_oracle.py, on generated maps; slicing; the fallback when numba is missing."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import FUZZ, inside
from conftest import GRIDS as grids
from toolkit.errors import NavigationError
from toolkit.navigation import _polyanya as kernel
from toolkit.navigation import clearance_level, find_path, grid_level, locate
from toolkit.navigation.anyangle import AnyAnglePath, Search, build_mesh, polyanya_steps, reference_kernel
from toolkit.navigation.search import drop_collinear

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from gen_level import generate  # noqa: E402
from visibility_oracle import VisibilityOracle, clearance, crosses_blocked  # noqa: E402


def shortest(level, a, b, *, reference=False, budget=None) -> tuple[AnyAnglePath, int, int]:
    """The path, the expansions done and the pieces it took (``budget`` expansions a piece)."""
    la, lb = locate(level, a), locate(level, b)
    build_mesh(level)  # (the first search of a level builds it: a step of its own, not counted here)
    steps = polyanya_steps(level, la.point, la.poly, lb.point, lb.poly, budget=(lambda: budget) if budget else None,
                           kernel=reference_kernel() if reference else None)
    done = pieces = 0
    while True:
        try:
            used = next(steps)
        except StopIteration as stop:
            return stop.value, done, pieces
        assert budget is None or used <= budget
        done += used
        pieces += 1


def length(points) -> float:
    return sum(math.dist(p, q) for p, q in zip(points, points[1:], strict=False))




def test_the_search_is_compiled_here():
    assert kernel.COMPILED, kernel.WHY_NOT_COMPILED  # numba is a dependency (pyproject.toml)


@settings(max_examples=40 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_compiled_and_reference_searches_give_the_oracles_shortest_path(passable, seed):
    free = np.argwhere(passable)
    if len(free) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    oracle = VisibilityOracle(passable)
    for _ in range(3):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        a, b = inside((r0, c0), rng), (c1 + 0.5, r1 + 0.5)
        expected = oracle.shortest(a, b)
        if expected == math.inf:
            for reference in (False, True):
                with pytest.raises(NavigationError, match="no route"):
                    shortest(level, a, b, reference=reference)
            continue
        compiled, done, _ = shortest(level, a, b)
        plain, plain_done, _ = shortest(level, a, b, reference=True)
        assert compiled.points == plain.points and compiled.polys == plain.polys and done == plain_done
        assert compiled.portals == plain.portals
        assert compiled.points[0] == a and compiled.points[-1] == b
        assert length(compiled.points) == pytest.approx(expected, rel=1e-9, abs=1e-12)
        for p, q in zip(compiled.points, compiled.points[1:], strict=False):
            assert not crosses_blocked(passable, p, q), (p, q)


@settings(max_examples=25 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_with_a_radius_both_searches_agree_and_keep_it_from_every_wall(passable, seed):
    level = grid_level(passable)
    try:
        eroded = clearance_level(level, 0.3)
    except NavigationError:
        return  # no room anywhere
    rng = np.random.default_rng(seed)
    centres = [eroded.center(i) for i in range(len(eroded.polys))]
    for _ in range(3):
        a, b = centres[rng.integers(len(centres))], centres[rng.integers(len(centres))]
        try:
            path = find_path(level, a, b, radius=0.3)
        except NavigationError:
            with pytest.raises(NavigationError):
                shortest(eroded, a, b, reference=True)
            continue
        plain, _, _ = shortest(eroded, a, b, reference=True)
        assert path.points == drop_collinear(plain.points)  # (find_path drops collinear turning points)
        assert clearance(passable, path.points) >= 0.3 - 1e-9


@settings(max_examples=40 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_a_search_in_pieces_equals_the_one_piece_search_and_does_the_same_expansions(passable, seed, budget):
    free = np.argwhere(passable)
    if len(free) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
    a, b = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)
    try:
        whole, done, _ = shortest(level, a, b)
    except NavigationError:
        with pytest.raises(NavigationError):
            shortest(level, a, b, budget=budget)
        return
    pieces_path, pieces_done, pieces = shortest(level, a, b, budget=budget)
    assert pieces_path == whole and pieces_done == done
    assert pieces == max(1, math.ceil(done / budget)) or done == 0


def test_arrays_that_fill_up_grow_and_the_search_goes_on_where_it_stopped():
    rows = generate(60, 40, 7)
    level = grid_level(np.array([[c == "." for c in row] for row in rows]))
    mesh = build_mesh(level)
    a, b = level.center(0), level.center(len(level.polys) - 1)
    ends = (a, level.polygons_at(a), b, level.polygons_at(b))
    roomy = Search(mesh, *ends)
    assert roomy.run(1 << 30)
    cramped = Search(mesh, *ends, capacity=1)
    grown = 0
    while not cramped.run(3):
        grown = max(grown, len(cramped.nf))
    assert cramped.path() == roomy.path() and cramped.steps == roomy.steps > 5
    assert len(cramped.nf) >= int(roomy.si[kernel.N_NODES]) and grown > 1


def _child(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={**os.environ, **env})


ARENA_QUERY = """
from toolkit.navigation import find_path, load_grid_map
from toolkit.navigation import _polyanya
path = find_path(load_grid_map("tests/data/levels/arena.map"), (9.0, 1.5), (41.0, 47.5))
print(_polyanya.COMPILED, round(path.length, 9), len(path.points))
"""


def test_without_numba_the_same_source_runs_as_python_with_a_warning_saying_why():
    expected = find_path(grid_level(np.ones((2, 2), dtype=bool)), (0.5, 0.5), (1.5, 1.5))  # (warms up here)
    assert expected.length == pytest.approx(math.sqrt(2))
    compiled = _child(ARENA_QUERY)
    assert compiled.returncode == 0 and compiled.stderr == "", compiled.stderr
    missing = _child("import sys; sys.modules['numba'] = None\n" + ARENA_QUERY)
    assert missing.returncode == 0, missing.stderr
    assert "runs as plain Python, ~50x slower: numba is not installed" in missing.stderr
    assert missing.stdout.split()[1:] == compiled.stdout.split()[1:]
    assert missing.stdout.split()[0] == "False" and compiled.stdout.split()[0] == "True"
    asked = _child(ARENA_QUERY, LOCOMO_NO_JIT="1")  # asked for: no warning
    assert asked.returncode == 0 and asked.stderr == "" and asked.stdout == missing.stdout


@settings(max_examples=60 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_the_compiled_ray_walk_says_walkable_exactly_where_the_oracle_sees_a_free_segment(passable, seed):
    """Ends in random cells, half of them on cell corners (the walk then runs through mesh vertices
    and defers to the exact search), against the visibility oracle's own segment test."""
    from toolkit.navigation import segment_walkable

    free = np.argwhere(passable)
    if len(free) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    oracle = VisibilityOracle(passable)
    for _ in range(8):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        if rng.random() < 0.5:
            a, b = (float(c0 + rng.integers(0, 2)), float(r0 + rng.integers(0, 2))), (c1 + 0.5, r1 + 0.5)
        else:
            a, b = inside((r0, c0), rng), (c1 + 0.5, r1 + 0.5)
        assert segment_walkable(level, a, b) == oracle.free(a, b), (a, b)
