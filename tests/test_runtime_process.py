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


def batch_answers(level, count: int, seed: int):  # type: ignore[no-untyped-def]
    """A ``QueryBatch`` run to the end over ``count`` random pairs of polygon centres, and the
    indices of the queries it found a path for."""
    from toolkit.navigation.anyangle import QueryBatch, build_mesh
    from toolkit.navigation.search import locate

    rng = random.Random(seed)
    centres = [level.verts[list(poly), :2].mean(axis=0) for poly in level.polys]
    batch = QueryBatch(build_mesh(level))
    for _ in range(count):
        a, b = (locate(level, (float(c[0]), float(c[1]))) for c in (rng.choice(centres), rng.choice(centres)))
        batch.add(a.point, a.poly, b.point, b.poly)
    while not batch.done:
        batch.run(10_000)
    return batch, [q for q in range(count) if batch.found(q)]


def raw_of(batch, q):  # type: ignore[no-untyped-def]
    from toolkit.navigation.search import Corridor, RawPath

    points, polys, _ = batch.path(q)
    return RawPath(None, None, Corridor(polys, []), points)  # type: ignore[arg-type]  # (the check reads points and polygons)


def adversarial(raw, options: ProcessOptions, k: int) -> list[ProcessOptions]:  # type: ignore[no-untyped-def]
    """Tolerances set to this path's own gaps and turns, exactly: where a compiled float and a Python
    one could fall on either side."""
    import dataclasses
    import math

    pts = raw.points
    gaps = [math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False)]
    turns = [abs(P.turn_angle(pts[i - 1], pts[i], pts[i + 1])) for i in range(1, len(pts) - 1)]
    if not gaps:
        return []
    gap, turn = gaps[k % len(gaps)], turns[k % len(turns)] if turns else 60.0
    return [dataclasses.replace(options, merge_tolerance=gap), dataclasses.replace(options, min_segment=gap + 1e-9),
            dataclasses.replace(options, turn_space=gap, sharp_turn_deg=min(turn, 179.0) - 1e-3),
            dataclasses.replace(options, sharp_turn_deg=turn, turn_space=max(gaps) + 1.0)]


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), merge=st.floats(0.01, 1.0), min_segment=st.floats(0.0, 8.0),
       space=st.floats(0.5, 15.0), sharp=st.floats(10.0, 120.0), k=st.integers(0, 50))
def test_the_compiled_keeps_check_is_the_python_one_wherever_it_answers(seed, merge, min_segment, space, sharp, k):  # type: ignore[no-untyped-def]
    """``batch_keeps_raw_points`` (compiled, on a batch's output arrays) gives ``keeps_raw_points``'
    verdict on generated maps with generated tolerances, and on tolerances set exactly to a path's own
    gaps and turns it answers that verdict or None (then the Python check decides)."""
    level = rooms(32, 24, seed)
    for poly in range(seed % 5, len(level.polys), 7):
        level.flags[poly] = frozenset({"crouch"})
    flagged = P.area_flagged(level)
    options = ProcessOptions(merge_tolerance=merge, min_segment=min_segment, turn_space=space, sharp_turn_deg=sharp)
    batch, found = batch_answers(level, 8, seed)
    answered = 0
    for q in found:
        raw = raw_of(batch, q)
        assert P.batch_points(batch, q) == raw.points
        for opts in [options, ProcessOptions(), *adversarial(raw, options, k)]:
            verdict = P.batch_keeps_raw_points(batch, q, flagged, opts)
            assert verdict is None or verdict == P.keeps_raw_points(level, raw, opts)
            answered += verdict is not None
    assert not found or answered > 0


def test_the_compiled_keeps_check_leaves_a_tie_to_python_and_answers_the_rest():
    """A tolerance equal to a gap of the path (``math.dist``'s float) is a tie the compiled floats
    might break the other way: it answers None there; with the tolerances away from every gap and
    turn it answers (on the crowd-sized rooms map, every one of 60 paths)."""
    import dataclasses
    import math

    level = rooms(60, 40, 312)
    flagged = P.area_flagged(level)
    batch, found = batch_answers(level, 60, 1)
    assert len(found) == 60
    for q in found:
        raw = raw_of(batch, q)
        assert P.batch_keeps_raw_points(batch, q, flagged, OPTIONS[1]) == P.keeps_raw_points(level, raw, OPTIONS[1])
        if len(raw.points) >= 2:
            gap = min(math.dist(a, b) for a, b in zip(raw.points, raw.points[1:], strict=False))
            assert P.batch_keeps_raw_points(batch, q, flagged, dataclasses.replace(OPTIONS[1], merge_tolerance=gap,
                                                                                    min_segment=0.0)) is None


def test_a_processed_path_computes_its_corridor_and_heights_when_read_as_they_were_computed_before(monkeypatch):  # type: ignore[no-untyped-def]
    """``process_path``'s corridor and heights are computed when first read, on the points as they
    were processed: the lists ``_corridor`` and ``heights_along`` give for them (what was computed at
    once before), also after the caller changes ``points``; ``unchanged_path`` is the path the
    dataclass makes; ``dataclasses.replace`` keeps working."""
    import dataclasses

    from toolkit.navigation.search import heights_along

    level = rooms(60, 40, 312)
    calls = []
    real = P._corridor
    monkeypatch.setattr(P, "_corridor", lambda lv, pts: calls.append(1) or real(lv, pts))
    for raw in pairs(level, 20, 4):
        for options in OPTIONS:
            path = process_path(level, raw, options)
            assert not calls  # (nothing read yet)
            points = list(path.points)
            path.points.append((0.0, 0.0))  # a caller's change does not change what they are computed on
            assert path.corridor == real(level, points) and len(calls) == 1
            assert path.heights == heights_along(level, path.corridor, points) and len(calls) == 1
            calls.clear()
        made = P.ProcessedPath(points=list(raw.points), flags=[frozenset()] * len(raw.points),
                               raw_points=list(raw.points), level=level)
        quick = P.unchanged_path(level, raw.points)
        assert quick == made and quick.__dict__.keys() == made.__dict__.keys()
        moved = dataclasses.replace(quick, points=quick.points[:1])
        assert moved.corridor == quick.corridor and moved.points == quick.points[:1]
        calls.clear()
    with pytest.raises(ValueError, match="the level they are computed on"):
        P.ProcessedPath(points=[(0.0, 0.0)], flags=[frozenset()], raw_points=[(0.0, 0.0)])
