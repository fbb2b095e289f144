"""Shared test helpers: small animation sets built inline, and the repository's folders."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from gen_level import generate  # noqa: E402

FUZZ = max(1, int(os.environ.get("LOCOMO_FUZZ_SCALE", "1")))
"""Multiplies the property tests' example counts (bench/fuzz.py runs them long)."""
RANDOM = FUZZ > 1 or os.environ.get("LOCOMO_FUZZ_RANDOM") == "1"
"""Whether the property tests draw new examples each run. By default they do not: the suite (CI's
and ``python -m pytest -q``) plays the same generated examples every time, so a run's verdict is
the code's, not the draw's (a random draw found a 1-in-hundreds runtime case mid-session and would
have failed CI at random). ``LOCOMO_FUZZ_SCALE=N`` (``bench/fuzz.py``) or ``LOCOMO_FUZZ_RANDOM=1``
hunts: fresh examples each run, N times as many; a failure found is pinned with ``@example``."""
settings.register_profile("locomo", derandomize=not RANDOM, database=None if not RANDOM else settings().database)
settings.load_profile("locomo")
ANIMSETS = ROOT / "animsets"
BROKEN = ROOT / "examples" / "broken"

GRIDS = st.one_of(
    st.tuples(st.integers(3, 12), st.integers(3, 12), st.floats(0.1, 0.45), st.integers(0, 2**32 - 1))
    .map(lambda t: np.random.default_rng(t[3]).random((t[0], t[1])) > t[2]),
    st.tuples(st.integers(16, 28), st.integers(16, 24), st.integers(0, 10_000))
    .map(lambda t: np.array([[c == "." for c in row] for row in generate(t[0], t[1], t[2])])),
)
"""Free-cell grids for the any-angle property tests: random noise (3-12 cells a side) or generated
rooms (``bench/gen_level.py``, 16-28 x 16-24)."""


def inside(cell, rng) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """A random point strictly inside grid cell ``(row, col)`` (x = col, y = row), off its edges."""
    r, c = cell
    return (c + rng.uniform(0.05, 0.95), r + rng.uniform(0.05, 0.95))


def one_at_a_time(planner, segments, state):  # type: ignore[no-untyped-def]
    """``segments`` planned one at a time from ``state`` (as the runtime asks): every
    (state, segments, i) asked, and the plans; the batch driver is held to the same plans."""
    asked, plans = [], []
    for i in range(len(segments)):
        asked.append((state, segments, i))
        plans.append(planner.plan_segment(state, segments, i))
        state = plans[-1].end
    return asked, plans


def vectorised(planner, asked):  # type: ignore[no-untyped-def]
    """The batch driver's plans of ``asked``, every one planned in its vectorised pass."""
    from toolkit.planning.batch import batch_of

    batch = planner.batch_planner.plan(*batch_of(asked))
    assert bool(batch.vectorised.all())
    return batch.plans()


def mesh_case(passable, seed: int, cells: int = 2):  # type: ignore[no-untyped-def]
    """A generated grid's property-test case: (free cells, rng, level, its navigation mesh), or None
    when the grid has fewer than ``cells`` free cells (nothing to ask)."""
    from toolkit.navigation import grid_level
    from toolkit.navigation.anyangle import build_mesh

    free = np.argwhere(passable)
    if len(free) < cells:
        return None
    level = grid_level(passable)
    return free, np.random.default_rng(seed), level, build_mesh(level)

# A small, valid walk-only set; tests edit it with str.replace to make one mistake at a time.
BASE = """\
format: 1
name: base
default_stance: stand
stances:
  stand:
    idle: [idle]
    pretransfer:
      - {clip: start_f,    transfer: walk, direction: 0,   space: 0.8, exit_foot: left}
      - {clip: start_l90,  transfer: walk, direction: 90,  space: 1.0, exit_foot: right}
      - {clip: start_r90,  transfer: walk, direction: -90, space: 1.0, exit_foot: left}
      - {clip: start_b180, transfer: walk, direction: 180, space: 1.2, exit_foot: left}
    failsafe:
      turn: [turn_l90, turn_r90, turn_180, turn_l45, turn_r45]
      step: [step_f]
transfers:
  walk:
    stance: stand
    loop: [walk_loop]
    speed: 1.3
    cycle: {length: 1.15, left: [0.0, 0.6], right: [0.5, 0.1]}
    posttransfer:
      - {clip: stop_l, to: {stance: stand}, space: 0.8, entry_foot: left}
      - {clip: stop_r, to: {stance: stand}, space: 0.8, entry_foot: right}
      - {clip: turn_walk_l90, to: {transfer: walk}, turn: 90, space: 1.1, entry_foot: left}
      - {clip: turn_walk_r90, to: {transfer: walk}, turn: -90, space: 1.1, entry_foot: right}
      - {clip: turn_walk_180, to: {transfer: walk}, turn: 180, space: 1.0, entry_foot: left}
direct:
  - {clip: step_f, from: {stance: stand}, to: {stance: stand}, displacement: [0.55, 0.0], space: 0.65}
  - {clip: turn_l45, from: {stance: stand}, to: {stance: stand}, turn: 45, space: 0.5}
  - {clip: turn_r45, from: {stance: stand}, to: {stance: stand}, turn: -45, space: 0.5}
  - {clip: turn_l90, from: {stance: stand}, to: {stance: stand}, turn: 90, space: 0.5}
  - {clip: turn_r90, from: {stance: stand}, to: {stance: stand}, turn: -90, space: 0.5}
  - {clip: turn_180, from: {stance: stand}, to: {stance: stand}, turn: 180, space: 0.6}
clips:
  idle: {duration: 5.0, loop: true}
  start_f: {duration: 0.8}
  start_l90: {duration: 1.0}
  start_r90: {duration: 1.0}
  start_b180: {duration: 1.2}
  walk_loop: {duration: 2.3, loop: true}
  stop_l: {duration: 0.9}
  stop_r: {duration: 0.9}
  turn_walk_l90: {duration: 1.1}
  turn_walk_r90: {duration: 1.1}
  turn_walk_180: {duration: 1.3}
  step_f: {duration: 0.7}
  turn_l45: {duration: 0.6}
  turn_r45: {duration: 0.6}
  turn_l90: {duration: 0.8}
  turn_r90: {duration: 0.8}
  turn_180: {duration: 1.1}
"""


def edit(text: str, *pairs: tuple[str, str]) -> str:
    """Apply replacements, failing loudly when a replacement does not apply."""
    for old, new in pairs:
        assert old in text, f"edit target not found: {old!r}"
        text = text.replace(old, new, 1)
    return text


def line_of(text: str, needle: str) -> int:
    """1-based line of the first line containing ``needle``."""
    for number, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return number
    raise AssertionError(f"{needle!r} not in text")


def col_of(text: str, needle: str, within: str | None = None) -> int:
    """1-based column of ``needle`` on the first line containing ``within`` (default: needle)."""
    for line in text.splitlines():
        if (within or needle) in line:
            return line.index(needle) + 1
    raise AssertionError(f"{needle!r} not in text")


@pytest.fixture
def base() -> str:
    return BASE


def cli_run(*args: str, env: dict[str, str] | None = None):  # type: ignore[no-untyped-def]
    """Run the CLI in-process; whatever it is given, it must never show a traceback."""
    from typer.testing import CliRunner

    from cli import app

    result = CliRunner().invoke(app, list(args), env=env)
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result


def data_paths(node, prefix=()):  # type: ignore[no-untyped-def]
    """Every path (keys and indices) into loaded data, the root first."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from data_paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from data_paths(v, (*prefix, i))


@pytest.fixture(scope="module")
def vectorise_every_batch():  # type: ignore[no-untyped-def]
    """Every batch goes through the batch driver's vectorised pass, however small (tests of the two
    drivers' equality; by default a small batch is planned one at a time: ``batch.worth_vectorising``)."""
    from toolkit.planning import batch

    kept = batch.VECTORISE_FIXED_US
    batch.VECTORISE_FIXED_US = -1.0
    yield
    batch.VECTORISE_FIXED_US = kept
