"""`locomo graph`: DOT golden output, problems highlighted, rendering, and no `dot` installed."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from conftest import BASE, BROKEN
from conftest import cli_run as run
from toolkit.diagram import state_diagram
from toolkit.validate import validate_text

GOLDEN = Path(__file__).parent / "golden"
HAVE_DOT = shutil.which("dot") is not None




def test_dot_source_matches_golden():
    result = validate_text(BASE, "base.yaml")
    source = state_diagram(result.animset, result.findings)
    golden = GOLDEN / "base.dot"
    if os.environ.get("LOCOMO_UPDATE_GOLDEN") == "1":
        golden.write_text(source)
    assert source == golden.read_text()


def test_dot_has_a_cluster_per_stance_and_labelled_edges():
    result = validate_text(BASE, "base.yaml")
    source = state_diagram(result.animset, result.findings)
    assert "subgraph cluster_stand {" in source
    assert '"stance/stand" -> "transfer/walk" [label="start_f\n0.8 m"' in source
    assert source.count("->") == 4 + 2  # starts and stops; turns while walking and steps are in their states
    assert '"stance/stand" -> "stance/stand"' not in source


def test_clips_back_to_the_same_state_are_listed_inside_it_not_drawn_as_crossed_loops():
    from conftest import ANIMSETS
    from toolkit.validate import validate_file

    result = validate_file(ANIMSETS / "soldier.yaml")
    source = state_diagram(result.animset, result.findings)
    run = source[source.index('"transfer/run" [label=<'):]
    run = run[: run.index("\n")]
    assert "<b>turns while moving:</b>" in run and "  run_turn_l45 2 m" in run and "  run_turn_180 3.2 m" in run
    assert '"transfer/run" -> "transfer/run"' not in source


def test_edges_are_coloured_by_what_the_clip_does_and_a_key_explains_them():
    from conftest import ANIMSETS
    from toolkit.diagram import clip_role
    from toolkit.validate import validate_file
    from toolkit.view.palette import COLOURS, Role

    result = validate_file(ANIMSETS / "soldier.yaml")
    model = result.animset
    roles = {a.clip: clip_role(model, a) for a in model.actions()}
    assert (roles["run_stop_l"], roles["run_turn_l90"], roles["walk_to_run"], roles["run_jump_takeoff"],
            roles["jump_land_run"], roles["stand_start_run_f"], roles["stand_to_crouch"], roles["stand_step_f"]) == (
        Role.STOP, Role.TURN, Role.GAIT_CHANGE, Role.TAKEOFF, Role.LANDING, Role.START, Role.STANCE, Role.IN_PLACE)
    source = state_diagram(model, result.findings)
    assert f'"transfer/run" -> "stance/stand" [label="run_stop_l\n2.4 m" color="{COLOURS[Role.STOP]}"' in source
    assert f'"transfer/walk" -> "transfer/run" [label="walk_to_run\n1.6 m" color="{COLOURS[Role.GAIT_CHANGE]}"' \
        in source
    assert COLOURS[Role.STOP] != COLOURS[Role.TURN]
    assert "legend [label=<" in source and "stop (gait to stance)" in source


def test_problems_are_highlighted():
    text = (BROKEN / "trap_state.yaml").read_text()
    result = validate_text(text, "trap.yaml")
    source = state_diagram(result.animset, result.findings)
    assert "(trap: cannot return)" in source
    assert 'fillcolor="#ffcdd2"' in source
    unreachable = validate_text((BROKEN / "unreachable_state.yaml").read_text(), "u.yaml")
    assert "(unreachable)" in state_diagram(unreachable.animset, unreachable.findings)
    failsafe = validate_text((BROKEN / "missing_failsafe_step.yaml").read_text(), "f.yaml")
    assert "no fail-safe step" in state_diagram(failsafe.animset, failsafe.findings)


def test_not_final_clips_are_dashed():
    from conftest import ANIMSETS
    from toolkit.validate import validate_file

    result = validate_file(ANIMSETS / "soldier.yaml")
    source = state_diagram(result.animset, result.findings)
    assert 'label="run_stop_skid\n1.9 m\n(not final)"' in source
    assert "style=dashed" in source


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "base.yaml").write_text(BASE)
    return tmp_path


@pytest.mark.parametrize("suffix, magic", [("svg", b"<?xml"), ("png", b"\x89PNG"), ("pdf", b"%PDF")])
def test_cli_renders_images(workdir, suffix, magic):
    if not HAVE_DOT:
        if os.environ.get("CI"):
            pytest.fail("CI must install graphviz (.ci/run does)")
        pytest.skip("graphviz's dot is not installed")
    result = run("graph", "base.yaml", "-o", f"out.{suffix}")
    assert result.exit_code == 0, result.output
    assert Path(f"out.{suffix}").read_bytes().startswith(magic)


def test_cli_writes_dot_without_graphviz(workdir):
    result = run("graph", "base.yaml", "-o", "out.dot", env={"PATH": str(workdir)})
    assert result.exit_code == 0
    assert Path("out.dot").read_text().startswith("digraph base {")


def test_cli_image_without_dot_writes_the_source_and_says_how_to_install(workdir):
    result = run("graph", "base.yaml", "-o", "out.svg", env={"PATH": str(workdir)})
    assert result.exit_code == 2
    assert "graphviz's `dot` program was not found: wrote the DOT source to out.dot" in result.output
    assert "apt-get install graphviz" in result.output
    assert Path("out.dot").is_file() and not Path("out.svg").exists()


def test_cli_graph_of_a_set_the_model_cannot_be_built_for(workdir):
    Path("bad.yaml").write_text("format: 1\nstances: 3\n")
    result = run("graph", "bad.yaml", "-o", "x.dot")
    assert result.exit_code == 1
    assert "bad.yaml:" in result.output and "S001" in result.output


def test_cli_graph_unknown_format_is_a_usage_error(workdir):
    result = run("graph", "base.yaml", "-o", "out.bmp")
    assert result.exit_code == 2
    assert "unknown diagram format 'bmp'" in result.output
