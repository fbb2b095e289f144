"""The plan corpus: 816 recorded paths planned again, by both drivers, give the recorded plans.

``tests/data/plan_corpus.json.gz`` was recorded by ``bench/gen_plan_corpus.py`` from the planner
before the planning core was restructured (issue 15); a change to a plan shows here as the first
path, segment and field that differ.
"""

from __future__ import annotations

import gzip
import json
import sys

import pytest

from conftest import ANIMSETS, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.planning import CharacterState, Planner, Segment

sys.path.insert(0, str(ROOT / "bench"))
from gen_plan_corpus import CORPUS, plan_record, segment_record  # noqa: E402

pytestmark = pytest.mark.usefixtures("vectorise_every_batch")
"""The two drivers compared: every batch through the vectorised pass, however small."""

with gzip.open(CORPUS, "rt") as _f:
    RECORDED = json.load(_f)["sets"]


def _compare(name: str, k: int, got: list[dict], recorded: list[dict]) -> None:
    assert len(got) == len(recorded), f"{name} case {k}: {len(got)} segments, recorded {len(recorded)}"
    for i, (g, r) in enumerate(zip(got, recorded, strict=True)):
        for key in ("goal", "cost", "end", "warnings"):
            assert g[key] == r[key], f"{name} case {k} segment {i}: {key} {g[key]!r} != {r[key]!r}"
        assert len(g["actions"]) == len(r["actions"]), f"{name} case {k} segment {i}: action count"
        for j, (ga, ra) in enumerate(zip(g["actions"], r["actions"], strict=True)):
            # the fields recorded (later fields, added since, are pinned by their own tests)
            assert {f: ga[f] for f in ra} == ra, f"{name} case {k} segment {i} action {j}"


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_the_planner_plans_the_recorded_corpus_exactly(name):
    planner = Planner(compile_file(ANIMSETS / f"{name}.yaml").tables)
    cases = RECORDED[name]
    assert len(cases) >= 270
    for k, case in enumerate(cases):
        _compare(name, k, plan_record(planner, case)["segments"], case["plan"]["segments"])


@pytest.mark.parametrize("name", sorted(RECORDED))
def test_the_batch_driver_plans_the_recorded_corpus_exactly(name):
    """Every path walked in lock step: each round plans all paths' next segments as one batch."""
    tables = compile_file(ANIMSETS / f"{name}.yaml").tables
    planner = Planner(tables)
    cases = RECORDED[name]
    paths, states = [], []
    for case in cases:
        points = [tuple(p) for p in case["points"]]
        flags = [frozenset(f) for f in case["flags"]]
        segments = [Segment(i, points[i], points[i + 1], flags[i], flags[i + 1]) for i in range(len(points) - 1)]
        facing = case["facing"] if case["facing"] is not None else segments[0].heading
        paths.append(segments)
        states.append(CharacterState(case["stance"], points[0], facing, facing, False))
    got: list[list[dict]] = [[] for _ in cases]
    for i in range(max(len(p) for p in paths)):
        live = [k for k, p in enumerate(paths) if i < len(p)]
        plans = planner.plan_segments([(states[k], paths[k], i) for k in live])
        for k, sp in zip(live, plans, strict=True):
            got[k].append(segment_record(sp))
            states[k] = sp.end
    for k, case in enumerate(cases):
        _compare(name, k, got[k], case["plan"]["segments"])
