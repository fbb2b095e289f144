"""A crowd's random points: drawn in the level's largest connected region, over one floor (agent5's
tryout: on the Recast navmesh, agents spawned on two floors failed "over 2 floors", goals in other
regions "no route")."""

from __future__ import annotations

import random

import numpy as np

from conftest import ROOT
from toolkit.navigation import load_level
from toolkit.navigation.loaders import grid_level
from toolkit.navigation.search import locate
from toolkit.runtime.crowd import RandomPoints, largest_region

NAVMESH = ROOT / "tests" / "data" / "levels" / "nav_test.navmesh.obj"


def test_points_come_from_the_largest_region_only() -> None:
    grid = np.zeros((10, 16), dtype=bool)
    grid[1:9, 1:9] = True  # 64 cells
    grid[2:5, 11:15] = True  # 12 cells, walled off
    level = grid_level(grid)
    points = RandomPoints(level)
    rng = random.Random(3)
    drawn = [points.sample(rng) for _ in range(500)]
    assert all(1.0 <= x <= 9.0 and 1.0 <= y <= 9.0 for x, y in drawn)
    assert len(largest_region(level, [1.0] * len(level.polys))) < len(level.polys)


def test_a_level_of_one_region_draws_as_before() -> None:
    level = grid_level(np.ones((6, 7), dtype=bool))
    points, rng, again = RandomPoints(level), random.Random(8), random.Random(8)
    # every polygon weighted, the draw is the plain one (no point is drawn again on one floor)
    assert [points.sample(rng) for _ in range(50)] == [points._draw(again) for _ in range(50)]


def test_navmesh_points_are_over_one_floor_in_one_region_and_every_pair_has_a_route() -> None:
    from toolkit.navigation.level import polygon_area
    from toolkit.navigation.search import find_path

    level = load_level(NAVMESH)
    areas = [polygon_area(level.polygon(i)) for i in range(len(level.polys))]
    region = largest_region(level, areas)
    assert 0 < len(region) < len(level.polys)  # the Recast test mesh has separate regions
    points = RandomPoints(level)
    rng = random.Random(0)
    drawn = [points.sample(rng) for _ in range(40)]
    for p in drawn:
        assert len({round(level.height_at(i, p), 3) for i in level.polygons_at(p)}) == 1
        assert locate(level, p).poly in region  # one floor: located without a height
    for a, b in zip(drawn[::2], drawn[1::2], strict=True):
        assert len(find_path(level, a, b).points) >= 2  # a route between any two
