"""Issue 17's ``--end-stance``: a plan ends in the stance it started in unless asked; asked, it ends in
that stance at the goal. And a path of one point (the character at the goal already) plans nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import ANIMSETS
from conftest import cli_run as run


@pytest.fixture(scope="module")
def soldier():  # type: ignore[no-untyped-def]
    from toolkit.compile.compiler import compile_file

    return compile_file(ANIMSETS / "soldier.yaml").tables


def _line(tmp_path: Path, *points: tuple[float, float]) -> Path:
    p = tmp_path / "line.json"
    p.write_text(json.dumps({"points": [list(q) for q in points]}))
    return p


def test_a_plan_ends_in_its_start_stance_unless_asked(soldier) -> None:  # type: ignore[no-untyped-def]
    from toolkit.kinds import ActionKind
    from toolkit.planning import plan_path

    plain = plan_path(soldier, [(0.0, 0.0), (9.0, 0.0)])
    assert soldier.state_names[plain.final.state] == "stand"
    assert all(a.kind != ActionKind.STANCE for a in plain.actions)
    asked = plan_path(soldier, [(0.0, 0.0), (9.0, 0.0)], end_stance="crouch")
    assert soldier.state_names[asked.final.state] == "crouch"
    # the same moves, then the stance change at the goal
    assert [a.clip for a in asked.actions] == [a.clip for a in plain.actions] + ["stand_to_crouch"]
    last = asked.actions[-1]
    assert last.kind == ActionKind.STANCE and last.start == pytest.approx((9.0, 0.0))
    assert asked.duration == pytest.approx(plain.duration + last.duration)
    # asked for the stance it ends in anyway: nothing added
    same = plan_path(soldier, [(0.0, 0.0), (9.0, 0.0)], end_stance="stand")
    assert [a.clip for a in same.actions] == [a.clip for a in plain.actions]


def test_a_path_of_one_point_plans_nothing_but_the_stance_asked(soldier) -> None:  # type: ignore[no-untyped-def]
    from toolkit.planning import plan_path

    here = plan_path(soldier, [(3.0, 4.0)], facing=90.0)
    assert here.actions == [] and here.segments == []
    assert here.final.position == (3.0, 4.0) and here.final.facing == 90.0
    assert soldier.state_names[here.final.state] == "stand"
    crouch = plan_path(soldier, [(3.0, 4.0)], end_stance="crouch")
    assert [a.clip for a in crouch.actions] == ["stand_to_crouch"]
    assert soldier.state_names[crouch.final.state] == "crouch"


def test_an_unknown_end_stance_names_the_sets_stances(soldier) -> None:  # type: ignore[no-untyped-def]
    from toolkit.errors import UsageError
    from toolkit.planning import plan_path

    with pytest.raises(UsageError, match="unknown stance 'prone'; this set has: stand, crouch"):
        plan_path(soldier, [(0.0, 0.0), (5.0, 0.0)], end_stance="prone")


def test_cli_end_stance_and_a_goal_where_the_character_stands(tmp_path: Path) -> None:
    soldier = str(ANIMSETS / "soldier.yaml")
    r = run("plan", soldier, "--path", str(_line(tmp_path, (0, 0), (9, 0))), "--end-stance", "crouch", "-f", "json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["actions"][-1]["clip"] == "stand_to_crouch"
    r = run("simulate", soldier, "--path", str(_line(tmp_path, (0, 0), (9, 0))), "--end-stance", "crouch",
            "-f", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["actions"][-1]["clip"] == "stand_to_crouch" and doc["metrics"]["final_position_error_m"] < 0.02
    r = run("plan", str(ANIMSETS / "civilian.yaml"), "--path", str(_line(tmp_path, (0, 0), (9, 0))),
            "--end-stance", "crouch")
    assert r.exit_code == 2 and "unknown stance 'crouch'; this set has: stand" in r.output
    # from == to: nothing to play, said plainly, exit 0 (it was "a path needs at least two points", exit 1)
    r = run("simulate", soldier, "--from", "2,0,2", "--to", "2,0,2", "-f", "json")  # on the bundled courtyard
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["actions"] == [] and doc["metrics"]["duration_s"] == 0.0
    assert doc["metrics"]["final_position_error_m"] == 0.0


def test_a_replan_keeps_the_end_stance() -> None:
    # the bundled courtyard; the obstacle makes the executor re-plan the tail (it dropped the stance change)
    r = run("simulate", "--end-stance", "crouch", "--obstacle", "12,4,0.8", "-f", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert [e["reason"] for e in doc["events"] if e["event"] == "replan"] == ["obstacle"]
    assert [a["clip"] for a in doc["actions"]][-2:] == ["run_stop_l", "stand_to_crouch"]


def test_one_point_from_a_moving_start_is_refused(soldier) -> None:  # type: ignore[no-untyped-def]
    from toolkit.planning import CharacterState, Planner, PlanningError

    run_state = soldier.state_index("transfer:run")
    moving = CharacterState(run_state, (0.0, 0.0), 0.0, 0.0, True)
    planner = Planner(soldier)
    with pytest.raises(PlanningError, match="a path of one point from a moving start: nowhere to stop"):
        planner.plan([(0.0, 0.0)], start=moving)
    with pytest.raises(PlanningError, match="a path of one point from a moving start"):
        planner.plan([(0.0, 0.0)], start=moving, end_state=soldier.state_index("crouch"))
