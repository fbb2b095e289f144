"""The landmark bound of a successor's interval in the compiled Polyanya (``_polyanya.search``): no
node is ever priced above a real path through it (so the first final node popped stays optimal), and
the bound takes fewer expansions for the oracle's lengths than the search without it (the paths
themselves are checked against the oracle, compiled against reference, in tests/test_anyangle*.py,
which run with it on every mesh)."""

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
from toolkit.navigation import grid_level, locate
from toolkit.navigation.anyangle import Query, QueryArrays, build_mesh, reference_kernel

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from gen_level import generate  # noqa: E402
from visibility_oracle import VisibilityOracle  # noqa: E402


def _length(points) -> float:  # type: ignore[no-untyped-def]
    return sum(math.dist(p, q) for p, q in zip(points, points[1:], strict=False))


def _run(mesh, a, pa: int, b, pb: int, module) -> tuple[QueryArrays, int, int]:  # type: ignore[no-untyped-def]
    """One whole query on its own arrays (left as the search left them); its status and expansions."""
    arrays = QueryArrays(mesh)
    while True:
        arrays.best.fill(math.inf)
        arrays.si.fill(0)
        arrays.si[module.STATUS] = module.NEW
        arrays.sf[:5] = (a[0], a[1], b[0], b[1], math.inf)
        out = module.query(mesh.off, mesh.px, mesh.py, mesh.vid, mesh.corner, mesh.nb, mesh.twin, mesh.dead, mesh.eps,
                           mesh.max_n, mesh.land, mesh.slot_land, mesh.cover, mesh.cover_off, arrays.gb,
                           arrays.goal_mask, arrays.nf, arrays.ni, arrays.heap, arrays.rf, arrays.ri, arrays.best,
                           arrays.si, arrays.sf, pa, pb, arrays.starts, arrays.goals, 1 << 40, arrays.xy,
                           arrays.polys, arrays.entries, arrays.counts)
        if out % 4 != module.NEED_SPACE:
            return arrays, out % 4, out // 4
        arrays.goal_mask[:] = False
        arrays.grow()


@settings(max_examples=20 * FUZZ, deadline=None)
@given(grids, st.integers(0, 2**32 - 1))
def test_no_node_is_priced_above_a_real_path_through_its_interval(passable, seed):
    case = mesh_case(passable, seed)
    if case is None:
        return
    free, rng, level, mesh = case
    (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
    start = inside((r0, c0), rng)
    goal = inside((r1, c1), rng)
    ls, lg = locate(level, start), locate(level, goal)
    arrays, status, _ = _run(mesh, ls.point, ls.poly, lg.point, lg.poly, kernel)
    if status != kernel.FOUND:
        return
    nf, ni = arrays.nf, arrays.ni
    for node in range(int(arrays.si[kernel.N_NODES])):
        if ni[node, 2] == kernel.FINAL:
            continue
        f, g = nf[node, 0], nf[node, 1]
        root = (nf[node, 2], nf[node, 3])
        left, right = (nf[node, 4], nf[node, 5]), (nf[node, 6], nf[node, 7])
        poly = int(ni[node, 1])
        # A real path through the node: straight from its root to a point q of its interval (seen from
        # the root), then the shortest way on from q. Its price may not be more than any such path's.
        for t in (0.0, 0.5, 1.0):
            q = (left[0] + (right[0] - left[0]) * t, left[1] + (right[1] - left[1]) * t)
            on = Query(mesh, q, poly, lg.point, lg.poly)
            on.run(1 << 40)
            if not on.found:
                continue
            real = g + math.dist(root, q) + _length(on.points)
            assert f <= real + 1e-9 * max(1.0, real), (node, t, f, real)


def test_the_interval_bound_takes_fewer_expansions_for_the_oracles_lengths(monkeypatch):
    passable = np.array([[c == "." for c in row] for row in generate(64, 48, 312)])
    level = grid_level(passable)
    mesh = build_mesh(level)
    oracle = VisibilityOracle(passable)
    plain = reference_kernel()
    rng = np.random.default_rng(3)
    free = np.argwhere(passable)
    cases = []
    for _ in range(20):
        (r0, c0), (r1, c1) = free[rng.integers(len(free))], free[rng.integers(len(free))]
        cases.append((inside((r0, c0), rng), (c1 + 0.5, r1 + 0.5)))
    used = plain.ACTIVE
    assert kernel.ACTIVE == used > 0
    steps = {}
    for active in (used, 0):  # (the reference reads its constants as it runs: 0, no interval bound)
        monkeypatch.setattr(plain, "ACTIVE", active)
        total = 0
        for a, b in cases:
            la, lb = locate(level, a), locate(level, b)
            arrays, status, done = _run(mesh, la.point, la.poly, lb.point, lb.poly, plain)
            assert status == plain.FOUND
            points = arrays.xy[:int(arrays.counts[0])].tolist()
            want = oracle.shortest(a, b)
            assert abs(_length(points) - want) <= 1e-9 * max(1.0, want)
            total += done
        steps[active] = total
    assert steps[used] < 0.9 * steps[0], steps
