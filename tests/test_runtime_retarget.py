"""Re-targeting a moving agent is continuous: a new goal given while the kept stack ends moving (a
turning clip into the old path's next leg, an arc, any end with ``offset > 0``) goes on from where that
stack really leaves the character, so the agent never steers back to a new path's start behind it."""

from __future__ import annotations

import math
import random

import numpy as np
from gen_level import generate
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ANIMSETS, FUZZ, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.execution.executor import distance_to_path
from toolkit.kinds import ActionKind, EndKind
from toolkit.navigation import ProcessOptions, grid_level, load_grid_map
from toolkit.planning import Action, Planner
from toolkit.runtime import Agent, BatchStackPlanner, Scheduler, Status
from toolkit.runtime.crowd import RandomPoints

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
ARENA = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
OFF_LINE_M = 0.75
"""How far a transfer frame may be from its planned line (start to end point)."""
GAP_M = 0.1
"""How far an action may begin from where the one played before it ended (as planned)."""



def _turning_end_queued(a: Agent) -> bool:
    """The kept stack ends moving, in a turning clip not yet begun, past its corner on the next leg."""
    return bool(a.state.moving and a.state.offset > 0 and a.queue and not a.queue[-1].started
                and a.queue[-1].action.end_kind == EndKind.TURN)


def _run(level, start, goal, new_goal, when, frames: int = 2400):  # type: ignore[no-untyped-def]
    """Drive one agent to ``goal``, re-target it to ``new_goal`` at the first frame ``when(agent)``
    holds; return (re-target frame or None, worst transfer frame off its line after it, the actions
    played in order, the agent)."""
    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=10, stacks=BatchStackPlanner(planner))
    a = Agent(0, level, planner, ProcessOptions.from_tables(SOLDIER), scheduler, start)
    assert a.request(goal, 0)[0]
    at = None
    worst = 0.0
    played: list[Action] = []
    for f in range(frames):
        scheduler.run_frame()
        if at is None and when(a):
            at = f
            assert a.request(new_goal, f) == (True, "accepted")
        a.update(f, 1 / 60)
        if a.previous is not None and (not played or played[-1] is not a.previous):
            played.append(a.previous)
        act = a.player.action
        if at is not None and act is not None and act.kind == ActionKind.TRANSFER and a.player.clip is None:
            worst = max(worst, distance_to_path((act.start, act.end), *a.position))
        if at is not None and a.status is Status.ARRIVED:
            break
    return at, worst, played, a


def _gaps(played: list[Action]) -> list[float]:
    return [math.dist(b.start, a.end) for a, b in zip(played, played[1:], strict=False)]


def test_an_agent_re_targeted_before_a_turning_clip_goes_on_from_the_clip_and_turns_back_at_a_corner():
    # arena: the first stack from (5.5, 5.5) ends in a turning clip past its corner, on the next leg;
    # the new goal is where the agent started, behind it. The new path was searched from that corner
    # (behind the clip's end) and its first transfer began 6 m back: the agent looped 6.4 m off its line.
    at, worst, played, a = _run(ARENA, (5.5, 5.5), (40.5, 20.5), (5.5, 5.5), _turning_end_queued)
    assert at is not None and a.status is Status.ARRIVED and a.position == (5.5, 5.5)
    assert worst <= OFF_LINE_M
    assert max(_gaps(played)) <= GAP_M  # every action begins where the one before it ended
    turn = next(i for i, p in enumerate(played) if p.end_kind == EndKind.TURN)
    after = played[turn + 1]  # the kept turning clip, then on along the leg it turned into
    assert after.kind == ActionKind.TRANSFER
    assert abs((after.heading_in - played[turn].heading_out + 180) % 360 - 180) < 1e-6


def _rooms(seed: int):  # type: ignore[no-untyped-def]
    rows = generate(24, 20, seed)
    return grid_level(np.array([[c == "." for c in row] for row in rows]))


@settings(max_examples=10 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 10_000), st.integers(0, 2**32 - 1), st.integers(0, 1))
def test_re_targets_on_generated_rooms_keep_every_frame_on_its_planned_line(map_seed, seed, moment):
    level = _rooms(map_seed)
    points = RandomPoints(level)
    rng = random.Random(seed)
    start, goal, new_goal = points.sample(rng), points.sample(rng), points.sample(rng)
    if moment == 0:  # just before a turning clip into the old path's next leg
        when = _turning_end_queued
    else:  # at some frame while moving
        frame = rng.randrange(20, 120)
        when = lambda a: a.frame >= frame and bool(a.queue) and a.state.moving  # noqa: E731
    at, worst, played, a = _run(level, start, goal, new_goal, when)
    if at is None:
        return  # the first goal was reached before the moment came
    assert worst <= OFF_LINE_M
    assert max(_gaps(played), default=0.0) <= GAP_M
    assert a.status is Status.ARRIVED and math.dist(a.position, new_goal) < 1e-9
