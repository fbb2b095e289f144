"""The runtime's whole queries (``anyangle.Query``: fan, seed, search and read-back in one compiled call
a slice) and the compiled grid lookups of path processing, against what they replace: ``polyanya_steps``
with ``drop_collinear``, ``Level.polygons_at``, the segment-by-segment corridor of ray walks."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import FUZZ, inside
from conftest import GRIDS as grids
from toolkit.errors import NavigationError
from toolkit.navigation import grid_level, locate, process
from toolkit.navigation.anyangle import (
    UNSURE,
    Query,
    QueryBatch,
    build_mesh,
    polyanya_steps,
    polygons_at,
    ray_walk,
    reference_kernel,
    straight_polys,
)
from toolkit.navigation.search import drop_collinear

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))



def _ends(passable, rng):
    """Two random free cells' points: centres, or (half the time) a cell corner for the first."""
    free = np.argwhere(passable)
    (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
    if rng.random() < 0.5:
        return (float(c0 + rng.integers(0, 2)), float(r0 + rng.integers(0, 2))), (c1 + 0.5, r1 + 0.5)
    return inside((r0, c0), rng), (c1 + 0.5, r1 + 0.5)


@settings(max_examples=40 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_a_whole_query_gives_the_stepwise_searchs_path_portals_and_expansions_in_any_slices(passable, seed, budget):
    if np.count_nonzero(passable) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    mesh = build_mesh(level)
    for _ in range(4):
        a, b = _ends(passable, rng)
        la, lb = locate(level, a), locate(level, b)
        steps = polyanya_steps(level, la.point, la.poly, lb.point, lb.poly)
        done = 0
        try:
            while True:
                done += next(steps)
        except StopIteration as stop:
            want = stop.value
        except NavigationError:
            want = None
        for kernel in (None, reference_kernel()):
            query = Query(mesh, la.point, la.poly, lb.point, lb.poly, kernel=kernel)
            slices = 1
            while not query.run(budget):
                slices += 1
            if want is None:
                assert not query.found
                continue
            assert query.found and query.points == drop_collinear(want.points)
            assert query.polys == want.polys and query.portals() == want.portals
            assert query.steps == done and slices == max(1, -(-done // budget))


@settings(max_examples=30 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_expanding_a_single_successor_at_once_keeps_the_heaps_expansions(passable, seed):
    """Intermediate pruning (``search``): in slices of one expansion every successor goes through the
    heap (a slice ends before the next expansion), so a whole run must give the same path, portals
    and number of expansions as the one-expansion slices, compiled and reference."""
    if np.count_nonzero(passable) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    mesh = build_mesh(level)
    for _ in range(4):
        la, lb = (locate(level, p) for p in _ends(passable, rng))
        for kernel in (None, reference_kernel()):
            whole = Query(mesh, la.point, la.poly, lb.point, lb.poly, kernel=kernel)
            assert whole.run(1 << 40)
            heap_only = Query(mesh, la.point, la.poly, lb.point, lb.poly, kernel=kernel)
            while not heap_only.run(1):
                pass
            assert (whole.found, whole.points, whole.polys, whole.entries, whole.steps) == \
                (heap_only.found, heap_only.points, heap_only.polys, heap_only.entries, heap_only.steps)


@settings(max_examples=30 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1), st.integers(1, 300))
def test_a_batch_answers_each_query_as_query_does_with_at_most_its_budget_a_run(passable, seed, budget):
    """Points, polygons, entries and expansions to the bit, unreachable goals too, compiled and
    reference; 40 queries a batch, so that its outputs grow, half of them added after a first run."""
    if np.count_nonzero(passable) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    mesh = build_mesh(level)
    ends = [tuple(locate(level, p) for p in _ends(passable, rng)) for _ in range(40)]
    for kernel in (None, reference_kernel()):
        want, steps = [], []
        for la, lb in ends:
            query = Query(mesh, la.point, la.poly, lb.point, lb.poly, kernel=kernel)
            query.run(1 << 40)
            want.append((query.points, query.polys, query.entries) if query.found else None)
            steps.append(query.steps)
        batch = QueryBatch(mesh, kernel=kernel)
        for la, lb in ends[:20]:
            batch.add(la.point, la.poly, lb.point, lb.poly)
        assert batch.run(budget) <= budget  # (a batch is a queue: queries join it while it runs)
        for la, lb in ends[20:]:
            batch.add(la.point, la.poly, lb.point, lb.poly)
        runs = 0
        while not batch.done:
            assert batch.run(budget) <= budget
            runs += 1
            assert runs <= 10_000
        for q, path in enumerate(want):
            assert batch.ended(q) and batch.found(q) == (path is not None) and batch.steps[q] == steps[q]
            if path is not None:
                assert batch.path(q) == path
                assert batch.portals(q) == [mesh.portals[slot] for slot in path[2]]
        batch.close()


@settings(max_examples=40 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_the_compiled_cell_lookup_finds_what_level_polygons_at_finds(passable, seed):
    """Inside cells, on their borders and corners, and outside the map."""
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    mesh = build_mesh(level)
    rows, cols = passable.shape
    for _ in range(30):
        x = float(rng.integers(-1, cols + 2)) + rng.choice([0.0, 0.5, rng.uniform(0, 1)])
        y = float(rng.integers(-1, rows + 2)) + rng.choice([0.0, 0.5, rng.uniform(0, 1)])
        assert polygons_at(mesh, level, (x, y)) == level.polygons_at((x, y)), (x, y)


def _segment_by_segment(level, points):
    """The corridor as processing built it before it was compiled: a ray walk per segment from each
    polygon holding its start, the exact bounded search where a walk cannot tell."""
    mesh = build_mesh(level)
    polys: list[int] = []
    for p, q in zip(points, points[1:], strict=False):
        visited = None
        unsure = False
        for poly in level.polygons_at(p):
            walked = ray_walk(mesh, poly, p, q)
            if isinstance(walked, list):
                visited = walked
                break
            unsure = unsure or walked == UNSURE
        if visited is None and unsure:
            visited = next((found for poly in level.polygons_at(p) for end in level.polygons_at(q)
                            if (found := straight_polys(level, p, poly, q, end)) is not None), None)
        for poly in visited or []:
            if not polys or polys[-1] != poly:
                polys.append(poly)
    return polys


@settings(max_examples=40 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_the_compiled_corridor_is_the_segment_by_segment_corridor(passable, seed):
    """Random polylines over free cells (through walls too, on cell corners too)."""
    free = np.argwhere(passable)
    if len(free) < 2:
        return
    rng = np.random.default_rng(seed)
    level = grid_level(passable)
    for _ in range(4):
        points = [p for _ in range(int(rng.integers(1, 4))) for p in _ends(passable, rng)]
        assert process._corridor(level, points) == _segment_by_segment(level, points)


PREPARED = """
import numba
from toolkit.navigation import _polyanya, grid_level
from toolkit.navigation.anyangle import prepare_mesh
import numpy as np
from toolkit.navigation import find_path, segment_walkable
level = grid_level(np.ones((4, 5), dtype=bool))
prepare_mesh(level)
cold = [name for name, f in vars(_polyanya).items()
        if isinstance(f, numba.core.registry.CPUDispatcher) and not name.startswith("_") and not f.signatures]
print(",".join(cold) or "none")
find_path(level, (1, 1), (4, 3))  # integer points: no other version compiled (~0.8 s each)
segment_walkable(level, (1, 1), (4, 3))
segment_walkable(level, (1, 1), (4, 3), 0)
twice = [name for name, f in vars(_polyanya).items()
         if isinstance(f, numba.core.registry.CPUDispatcher) and len(f.signatures) > 1]
print(",".join(twice) or "none")
"""


def test_preparing_a_mesh_loads_every_compiled_function_so_none_loads_inside_a_slice():
    """A compiled function's first call loads its machine code (4-9 ms each: a crowd frame over budget),
    and integer coordinates would compile another version of it (~0.8 s): they go in as floats."""
    out = subprocess.run([sys.executable, "-c", PREPARED], cwd=ROOT, capture_output=True, text=True, timeout=120,
                         env={**os.environ})
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["none", "none"]
