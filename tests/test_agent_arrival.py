"""An agent has arrived only at its goal: a plan that played out off it (a clip begun beyond the
playback's warp cap keeps the rest of its miss, as the executor's ``missed_start``) is finished by a
plan from where the character stands, as the executor re-plans."""

from __future__ import annotations

import math

from conftest import ANIMSETS, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.kinds import EndKind
from toolkit.navigation import ProcessOptions, load_grid_map
from toolkit.planning import Planner
from toolkit.runtime import Agent, BatchStackPlanner, Scheduler, Status
from toolkit.runtime.agent import ARRIVAL_TOLERANCE_M

SOLDIER = compile_file(ANIMSETS / "soldier.yaml").tables
ARENA = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
GOAL = (5.5, 20.5)


def _run(push: float, again: bool = False) -> Agent:
    """Drive a soldier on arena from (5.5, 5.5) to GOAL; just before its last stop begins, the character
    is pushed ``push`` metres sideways (a game's collision response); ``again``: pushed once more at the
    next stop (the one the off-goal plan ends with)."""
    planner = Planner(SOLDIER)
    scheduler = Scheduler(budget_units=10, stacks=BatchStackPlanner(planner))
    a = Agent(0, ARENA, planner, ProcessOptions.from_tables(SOLDIER), scheduler, (5.5, 5.5))
    assert a.request(GOAL, 0) == (True, "accepted")
    pushes = 2 if again else 1
    pushed_at: object = None
    for f in range(3000):
        scheduler.run_frame()
        head = a.queue[0] if len(a.queue) == 1 else None
        if pushes and head is not None and not head.started and head.action is not pushed_at and \
                head.action.end_kind in (EndKind.STOP, None):
            x, y = a.player.pos
            a.player.pos = (x + push, y)
            pushes -= 1
            pushed_at = head.action
        a.update(f, 1 / 60)
        if a.status is Status.ARRIVED:
            return a
    raise AssertionError("never arrived")


def test_a_plan_played_out_off_the_goal_is_finished_from_where_the_character_stands():
    a = _run(0.8)  # 0.8 m: 0.5 m warped onto the stop's end, 0.3 m left
    assert a.status is Status.ARRIVED and a.reason == ""
    assert math.dist(a.position, GOAL) < 1e-9
    assert a.off_goal_replans == 1
    said = [m for _, m in a.log if "off the goal" in m]
    assert said == ["played out 0.30 m off the goal: planning the rest from here"]


def test_a_miss_within_the_warp_cap_is_no_re_plan():
    a = _run(0.4)
    assert a.status is Status.ARRIVED and math.dist(a.position, GOAL) < 1e-9 and a.off_goal_replans == 0


def test_an_off_goal_plan_is_tried_once_a_goal_then_the_miss_is_said():
    a = _run(0.8, again=True)
    off = math.dist(a.position, GOAL)
    assert off > ARRIVAL_TOLERANCE_M and a.off_goal_replans == 1
    assert a.status is Status.ARRIVED and a.reason == f"{off:.2f} m off the goal"


def test_the_agents_arrival_tolerance_is_the_judges_arrival_threshold():
    from toolkit.quality.judge import DEFAULT_THRESHOLDS

    [t] = [t for t in DEFAULT_THRESHOLDS if t.metric == "final_position_error_m"]
    assert t.limit == ARRIVAL_TOLERANCE_M
