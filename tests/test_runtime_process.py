"""Path processing's fast path (``process.keeps_raw_points``): where the steps would change nothing, the
raw points are taken as they are; the result is the full steps' result, to the bit."""

from __future__ import annotations

import random
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.errors import NavigationError
from toolkit.navigation import ProcessOptions, find_path, grid_level, process_path
from toolkit.navigation import process as P

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from gen_level import generate  # noqa: E402


def rooms(width: int, height: int, seed: int):  # type: ignore[no-untyped-def]
    return grid_level(np.array([[c == "." for c in row] for row in generate(width, height, seed)]))


def full_steps(level, raw, options, monkeypatch):  # type: ignore[no-untyped-def]
    with monkeypatch.context() as m:
        m.setattr(P, "keeps_raw_points", lambda *a: False)
        return process_path(level, raw, options)


def pairs(level, count: int, seed: int):  # type: ignore[no-untyped-def]
    rng = random.Random(seed)
    centres = [level.verts[list(poly), :2].mean(axis=0) for poly in level.polys]
    out: list = []  # (RawPath)
    for _ in range(count * 20):
        if len(out) == count:
            break
        a, b = rng.choice(centres), rng.choice(centres)
        try:
            out.append(find_path(level, (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))))
        except NavigationError:
            continue
    return out


OPTIONS = [ProcessOptions(), ProcessOptions(min_segment=0.7, turn_space=3.2, approach_distance=1.5),
           ProcessOptions(merge_tolerance=0.5, min_segment=6.0, turn_space=12.0, sharp_turn_deg=20.0)]


def test_the_fast_path_is_taken_on_most_crowd_paths_and_gives_the_full_steps_result(monkeypatch):  # type: ignore[no-untyped-def]
    level = rooms(60, 40, 312)
    raws = pairs(level, 60, 1)
    taken = {o: 0 for o in OPTIONS}
    for raw in raws:
        for options in OPTIONS:
            taken[options] += P.keeps_raw_points(level, raw, options)
            assert process_path(level, raw, options) == full_steps(level, raw, options, monkeypatch)
    # the default and the soldier's tolerances take it on most paths; the wide ones on fewer: both branches run
    assert taken[OPTIONS[0]] > 30 and taken[OPTIONS[1]] > 30
    assert taken[OPTIONS[2]] < taken[OPTIONS[1]]


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), merge=st.floats(0.01, 1.0), min_segment=st.floats(0.0, 8.0),
       space=st.floats(0.5, 15.0), sharp=st.floats(10.0, 120.0))
def test_processing_with_or_without_the_fast_path_is_the_same_on_generated_maps(seed, merge, min_segment, space, sharp):  # type: ignore[no-untyped-def]
    level = rooms(32, 24, seed)
    options = ProcessOptions(merge_tolerance=merge, min_segment=min_segment, turn_space=space, sharp_turn_deg=sharp)
    mp = pytest.MonkeyPatch()
    try:
        for raw in pairs(level, 6, seed):
            assert process_path(level, raw, options) == full_steps(level, raw, options, mp)
    finally:
        mp.undo()


def test_a_corridor_with_area_flags_never_takes_the_fast_path(monkeypatch):  # type: ignore[no-untyped-def]
    level = rooms(60, 40, 7)
    for poly in range(0, len(level.polys), 3):  # crouch areas and jumps, through the rooms
        level.flags[poly] = frozenset({"crouch"} if poly % 2 else {"jump"})
    raws = pairs(level, 40, 3)
    through = [r for r in raws if any(level.flags[p] for p in r.corridor.polys) and len(r.corridor.polys) >= 2]
    assert len(through) > 10
    for raw in through:
        assert not P.keeps_raw_points(level, raw, OPTIONS[1])
        assert process_path(level, raw, OPTIONS[1]) == full_steps(level, raw, OPTIONS[1], monkeypatch)


def test_a_path_job_estimates_and_learns_its_processing_on_the_line_of_the_steps_it_takes():  # type: ignore[no-untyped-def]
    from toolkit.runtime.paths import PathCosts, PathJob

    level = rooms(60, 40, 312)
    raw = next(r for r in pairs(level, 60, 1)
               if P.keeps_raw_points(level, r, OPTIONS[1]) and not P.keeps_raw_points(level, r, OPTIONS[2]))
    ends = (raw.start.point, raw.goal.point)
    for options in (OPTIONS[1], OPTIONS[2]):
        keeps = P.keeps_raw_points(level, raw, options)
        costs = PathCosts(clock=time.thread_time)
        delivered: list = []
        job = PathJob(level, lambda: (ends[0], ends[1], 0), options, costs,
                      deliver=lambda p, t, out=delivered: out.append(p), fail=lambda why: None)
        while job.raw is None:
            job.run()
        line, other = (costs.process, costs.process_full) if keeps else (costs.process_full, costs.process)
        assert job.cost_ms() == line.predict(len(job.raw.corridor.polys))
        before, untouched = list(line._sums), list(other._sums)
        assert job.run()
        assert line._sums != before and other._sums == untouched
        assert delivered == [process_path(level, find_path(level, *ends), options)]
    # (the soldier's tolerances keep this path's points, the wide ones change them: both lines ran)
