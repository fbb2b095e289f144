"""What the commands print and which files lint picks: lint discovery, the pre-commit hook, explain,
numbers without a negative zero, crowd and simulate metrics, the crowd progress bar, no placeholder
addresses."""

from __future__ import annotations

import json
import os
import pty
import re
import select
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from conftest import BASE, BROKEN, ROOT, edit
from conftest import cli_run as run
from toolkit.text import decimals, metric_lines
from toolkit.validate.discover import discover, looks_like_animset


@pytest.fixture
def repo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A repository without animsets/: a broken set in sets/, and the YAML a repository also holds."""
    monkeypatch.chdir(tmp_path)
    files = {
        ".github/workflows/ci.yml": "on: push\njobs: {}\n",
        ".venv/lib/python3.11/site-packages/pkg/data.yaml": "on: x\n",
        "venv2/pyvenv.cfg": "home = /usr\n",
        "venv2/lib/data.yaml": "yes: no\n",
        "build/lib/sample.yaml": "on: x\n",
        "node_modules/pkg/config.yml": "off: on\n",
        "compose.yaml": "services:\n  web: {image: nginx}\n",
        "sets/broken.yaml": (BROKEN / "unknown_clip.yaml").read_text(),
        "sets/no_modeline.yaml": edit(BASE, ("    idle: [idle]", "    idle: [idle")),  # a syntax error
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    return tmp_path


def test_lint_without_animsets_folder_checks_only_the_animation_sets(repo: Path) -> None:
    result = run("lint", env={"GITHUB_ACTIONS": ""})
    assert result.exit_code == 1
    files = {line.split(":")[0] for line in result.stdout.splitlines() if ":" in line and "checked" not in line}
    assert files == {"sets/broken.yaml", "sets/no_modeline.yaml"}
    assert "2 files checked" in result.stdout
    assert "Y001" in result.stdout and "R001" in result.stdout
    assert "skipped 1 YAML file(s) that are not animation sets" in result.stderr
    assert "compose.yaml" in result.stderr
    assert "ci.yml" not in result.output and "site-packages" not in result.output and "build" not in result.output


def test_discovery_skips_hidden_virtualenv_and_build_folders_but_keeps_animsets_folders(repo: Path) -> None:
    (repo / "tools" / "animsets").mkdir(parents=True)
    (repo / "tools" / "animsets" / "plain.yaml").write_text("name: x\n")  # under animsets/: taken as given
    found = discover([Path(".")])
    assert sorted(found.files) == ["sets/broken.yaml", "sets/no_modeline.yaml", "tools/animsets/plain.yaml"]
    assert found.skipped == ["compose.yaml"]


@pytest.mark.parametrize("text, expected", [
    ("# yaml-language-server: $schema=../schemas/animset.schema.json\nname: x\n", True),
    ("format: 1\nstances: {}\n", True),
    ("stances: {}\nclips: {}\n", True),
    ("format: 1\n", False),  # format: alone is too common a key
    ("on: push\njobs: {}\n", False),
    ("services:\n  clips: {}\n  stances: {}\n", False),  # not at the top level
])
def test_looks_like_animset(text: str, expected: bool) -> None:
    assert looks_like_animset(text) is expected


def test_lint_only_animsets_is_what_pre_commit_runs_and_stops_a_broken_set_anywhere(repo: Path) -> None:
    hooks = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
    (hook,) = hooks
    assert hook["entry"] == "locomo lint --only-animsets" and hook["types"] == ["yaml"] and "files" not in hook
    staged_others = ["compose.yaml", ".github/workflows/ci.yml"]
    clean = run("lint", "--only-animsets", *staged_others, env={"GITHUB_ACTIONS": ""})
    assert clean.exit_code == 0 and clean.stdout == ""
    broken = run("lint", "--only-animsets", *staged_others, "sets/broken.yaml", env={"GITHUB_ACTIONS": ""})
    assert broken.exit_code == 1
    assert "sets/broken.yaml:10:12: error R001" in broken.stdout
    assert "ci.yml" not in broken.stdout


def test_lint_of_a_folder_without_sets_is_a_usage_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ci.yml").write_text("on: push\n")
    result = run("lint")
    assert result.exit_code == 2
    assert "no animation sets found in ." in result.output


def test_explain_prints_just_its_rule_as_plain_text() -> None:
    out = run("explain", "F001").stdout
    assert out.startswith("F001 failsafe-turn (error, family failsafe)\n\nA stance's fail-safe turns")
    assert "``" not in out and "F002" not in out and "failsafe-step" not in out
    assert "Passes: turn: [stand_turn_l45, stand_turn_r45, stand_turn_l90, stand_turn_r90, stand_turn_180] at\n" \
           "    failsafe_turn_tolerance_deg: 25" in out
    for rule in ("Y001", "S001", "R004", "M001", "D002"):
        text = run("explain", rule).stdout
        assert "``" not in text
        others = set(re.findall(r"\b[YSRGFCPMD]\d{3}\b", text)) - {rule, "S002"}
        assert not others, (rule, others)


@given(st.floats(-1e6, 1e6, allow_nan=False), st.integers(0, 4), st.booleans())
def test_decimals_never_prints_a_negative_zero(value: float, digits: int, sign: bool) -> None:
    text = decimals(value, digits, sign)
    assert float(text) == round(value, digits) or float(text) == 0.0
    assert not re.fullmatch(r"-0(\.0*)?", text)
    assert text.startswith("+") or not sign or text.startswith("-")


def test_plan_prints_no_negative_zero() -> None:
    text = run("plan").stdout
    assert "-0.00" not in text and " -0.0" not in text  # the take-off's trigger was -0.00
    # A start whose direction correction is a hair below zero (it printed "corrected -0.0 deg").
    level = str(ROOT / "toolkit" / "levels" / "courtyard.obj")
    plan = run("plan", "--level", level, "--from", "21.201563412331513,0,13.801451854515033",
               "--to", "27.22033643038487,0,8.597925999305474", "--format", "json")
    notes = [a["note"] for a in json.loads(plan.stdout)["actions"]]
    assert "direction +0, corrected +0.0 deg" in notes
    assert not [n for n in notes if "-0.0 deg" in n]


def test_crowd_text_shows_metrics_as_figures_not_dicts() -> None:
    level = str(ROOT / "toolkit" / "levels" / "courtyard.obj")
    out = run("crowd", "--level", level, "--agents", "4", "--frames", "120", "--budget-units", "4").stdout
    assert "{" not in out and "'" not in out
    line = next(t for t in out.splitlines() if t.strip().startswith("planning_ms"))
    assert re.fullmatch(r"  planning_ms +p50 [\d.]+, p99 [\d.]+, max [\d.]+", line)


def test_metric_lines_align_names_and_flatten_percentiles() -> None:
    assert metric_lines({"a": 1.0, "wait_frames": {"p50": 0.0, "max": 12}, "x": -1e-9}) == [
        "  a            1", "  wait_frames  p50 0, max 12", "  x            0"]


def test_crowd_progress_bar_names_what_it_counts() -> None:
    """In a terminal, the bar of a long crowd run says frames; 'validating' was a copy of validate's."""
    parent, child = pty.openpty()
    level = str(ROOT / "toolkit" / "levels" / "courtyard.obj")
    proc = subprocess.Popen([sys.executable, str(ROOT / "cli.py"), "crowd", "--level", level, "--agents", "2",
                             "--frames", "900", "--budget-units", "4"], stdout=subprocess.DEVNULL, stderr=child,
                            env={**os.environ, "COLUMNS": "100", "TERM": "xterm"})
    os.close(child)
    seen = b""
    while True:
        ready, _, _ = select.select([parent], [], [], 60)
        if not ready:
            break
        try:
            chunk = os.read(parent, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    os.close(parent)
    assert proc.wait(timeout=60) == 0
    assert b"crowd: frames" in seen
    assert b"validating" not in seen


def test_no_placeholder_addresses_in_the_schemas_or_sarif() -> None:
    for name in ("animset", "tables"):
        schema = json.loads((ROOT / "schemas" / f"{name}.schema.json").read_text())
        assert schema["$id"].startswith(f"urn:locomo:schema:{name}:")
    from toolkit.compile.tables import FORMAT_VERSION

    assert json.loads((ROOT / "schemas" / "tables.schema.json").read_text())["$id"].endswith(
        f"format-version-{FORMAT_VERSION}")
    sarif = run("validate", "--format", "sarif", str(BROKEN / "unknown_clip.yaml")).stdout
    assert ".invalid" not in sarif and "helpUri" not in sarif and "informationUri" not in sarif
    rules = json.loads(sarif)["runs"][0]["tool"]["driver"]["rules"]
    r001 = next(r for r in rules if r["id"] == "R001")
    assert r001["help"]["text"] == run("explain", "R001").stdout.rstrip("\n")
    assert "R002" not in r001["fullDescription"]["text"]


def test_lint_does_not_follow_a_link_out_of_the_folder(repo: Path, tmp_path_factory: pytest.TempPathFactory) -> None:
    secret = tmp_path_factory.mktemp("outside") / "secret.yaml"
    secret.write_text("format: 1\nstances: {private: {}}\n")
    (repo / "sets" / "link.yaml").symlink_to(secret)
    result = run("lint", "sets", env={"GITHUB_ACTIONS": ""})
    assert result.exit_code == 2
    assert "sets/link.yaml: a symbolic link to a file outside sets; not followed" in result.stderr
    assert "private" not in result.output
    assert "sets/broken.yaml:10:12: error R001" in result.stdout  # the rest is still checked
