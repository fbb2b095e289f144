"""Issue 17: plans a designer would accept (start heading, stance kept, corners steered, ...)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from conftest import ANIMSETS
from conftest import cli_run as run


def _line(tmp_path: Path, length: float) -> Path:
    p = tmp_path / "line.json"
    p.write_text(json.dumps({"points": [[0, 0], [length, 0]]}))
    return p


@pytest.mark.parametrize(("heading", "clip"), [(90.0, "stand_start_walk_r90"), (0.0, "stand_start_walk_f")])
def test_start_heading_picks_the_start_that_turns_from_it(tmp_path: Path, heading: float, clip: str) -> None:
    r = run("plan", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading",
            str(heading), "-f", "json")
    assert r.exit_code == 0, r.output
    actions = json.loads(r.output)["actions"]
    assert actions[0]["clip"] == clip
    assert actions[0]["heading_in"] == pytest.approx(heading)


def test_start_heading_is_wrapped_and_simulated_to_the_goal(tmp_path: Path) -> None:
    r = run("simulate", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading",
            "450", "-f", "json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["metrics"]["final_position_error_m"] < 0.02


def test_start_heading_not_a_number_is_a_usage_error(tmp_path: Path) -> None:
    r = run("plan", str(ANIMSETS / "soldier.yaml"), "--path", str(_line(tmp_path, 5.0)), "--start-heading", "nan")
    assert r.exit_code == 2
    assert "--start-heading must be a finite number" in r.output


@pytest.mark.parametrize("length", [2.25, 3.0, 9.0])
def test_soldier_on_open_ground_keeps_its_stance(length: float) -> None:
    from toolkit.compile.compiler import compile_file
    from toolkit.kinds import ActionKind
    from toolkit.planning import plan_path

    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    plan = plan_path(tables, [(0.0, 0.0), (length, 0.0)])
    assert ActionKind.STANCE not in [a.kind for a in plan.actions]
    assert plan.final.state == tables.default_state
