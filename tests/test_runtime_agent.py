"""The runtime's agents move by the executor's playback (``execution.playback.Player``): the frames
they play through the scheduler follow the clips' motion profiles, from where the character is."""

from __future__ import annotations

import math

import pytest

from conftest import ANIMSETS, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.navigation import ProcessOptions, load_grid_map
from toolkit.planning import Planner
from toolkit.runtime import Agent, BatchStackPlanner, Scheduler

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
ARENA = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")


def test_agents_move_by_the_playback_rules_a_start_accelerates_and_a_stop_slows_to_rest():
    from toolkit.execution.playback import Profile, Rules, clip_frame

    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=10, stacks=BatchStackPlanner(planner))
    a = Agent(0, ARENA, planner, ProcessOptions.from_tables(SOLDIER), scheduler, (2.5, 11.5))
    a.request((40.5, 40.5), 0)
    for f in range(2):
        scheduler.run_frame()
        a.update(f, 1 / 60)
    rules = Rules(SOLDIER)
    seen = set()
    for f in range(2, 900):
        scheduler.run_frame()
        a.update(f, 1 / 60)
        c, act = a.player.clip, a.player.action
        if c is None or act is None:
            continue
        u = a.player.k / c.frames
        profile, ratio = rules.profile(act)
        assert (c.profile, c.ratio) == (profile, ratio)
        ctrl = c.control or (0.0, 0.0)
        h_out = act.heading_out if c.heading_out is None else c.heading_out
        want = clip_frame(act.start[0], act.start[1], act.end[0], act.end[1], ctrl[0], ctrl[1], c.control is not None,
                          profile, ratio, c.curve, c.offset[0], c.offset[1], c.residual[0], c.residual[1],
                          act.heading_in, h_out, c.heading_offset, u, c.correction)
        assert a.position == pytest.approx(want[:2], abs=1e-12) and a.heading == pytest.approx(want[2], abs=1e-9)
        assert math.hypot(*c.offset) < 0.05  # played from where the transfer before it left it: near its start
        seen.add(profile)
        if profile is Profile.ACCEL and 0.2 < u < 0.5:  # a start covers less than its share of the way early on
            assert math.dist(act.start, a.position) < u * math.dist(act.start, act.end)
        if profile is Profile.DECEL and 0.5 < u < 0.8:  # a stop has covered more than its share late on
            assert math.dist(act.start, a.position) > u * math.dist(act.start, act.end)
    assert {Profile.ACCEL, Profile.DECEL} <= seen
