"""The documentation is true: the README's set, code and claims, and every `locomo explain` example."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, edit
from toolkit.validate import RULES, validate_text
from toolkit.validate.rules import rule_section

README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.DOTALL)


SET = next(b for b in _blocks("yaml") if "\nformat: 1" in b)
"""The README's animation-set example: the base every explain example below is applied to."""


def test_the_readme_set_is_complete_and_validates_without_errors_or_warnings(tmp_path: Path) -> None:
    result = validate_text(SET, str(tmp_path / "readme.yaml"))
    assert [(f.rule, f.severity.value) for f in result.findings] == [("D002", "info"), ("D001", "info")]
    assert result.animset is not None and result.animset.settings.failsafe_turn_tolerance_deg == 25


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_each_python_block_of_the_readme_runs_as_written(index: int) -> None:
    code = _blocks("python")[index]
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]


def test_the_readme_json_block_is_json() -> None:
    (block,) = _blocks("json")
    assert json.loads(block)["dependencies"] == {"vscode-languageclient": "^9.0.1"}


def test_the_quick_start_names_the_foot_and_clip_the_soldier_really_stops_with() -> None:
    from toolkit.compile.compiler import compile_file
    from toolkit.navigation import ProcessOptions, load_level, path_on_level
    from toolkit.planning import plan_path
    from toolkit.resources import DEFAULT_FROM, DEFAULT_TO, bundled_animset, bundled_level

    tables = compile_file(bundled_animset()).tables
    level = load_level(bundled_level())
    path = path_on_level(level, DEFAULT_FROM, DEFAULT_TO, ProcessOptions.from_tables(tables)).path
    last = plan_path(tables, path.points, path.flags).actions[-1]
    assert last.kind == "posttransfer"
    claim = re.search(r"stops on the (\w+) foot at the goal, with\s+`(\w+)`", README)
    assert claim is not None
    assert claim.groups() == (last.foot, last.clip)


PRE_COMMIT = next(b for b in _blocks("yaml") if "entry: locomo lint --only-animsets" in b)
"""The README's pre-commit configuration, as a user pastes it."""


def test_the_pre_commit_snippet_is_the_published_hook_run_from_the_installed_locomo() -> None:
    import yaml

    (repo,) = yaml.safe_load(PRE_COMMIT)["repos"]
    (hook,) = repo["hooks"]
    (published,) = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
    assert repo["repo"] == "local" and hook["language"] == "system"  # no rev: nothing to tag first
    assert {k: hook[k] for k in ("id", "name", "entry", "types")} == {
        k: published[k] for k in ("id", "name", "entry", "types")}
    assert "files" not in hook and "files" not in published  # every YAML file, wherever it is


def test_the_pre_commit_snippet_stops_a_commit_of_a_broken_set_outside_animsets(tmp_path: Path) -> None:
    """The README's configuration pasted into a fresh repository, pre-commit itself running it with
    this tree's locomo first on the PATH: a broken set in sets/ fails, a workflow alone passes."""
    import os
    import shutil

    pre_commit = shutil.which("pre-commit")
    assert pre_commit, "pre-commit is a test dependency (pip install '.[test]')"
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "locomo").write_text(f'#!/bin/sh\nexec "{sys.executable}" "{ROOT / "cli.py"}" "$@"\n')
    (bin_dir / "locomo").chmod(0o755)
    repo = tmp_path / "project"
    (repo / "sets").mkdir(parents=True)
    (repo / ".github" / "workflows").mkdir(parents=True)
    (repo / ".pre-commit-config.yaml").write_text(PRE_COMMIT)
    (repo / ".github" / "workflows" / "ci.yml").write_text("on: push\njobs: {}\n")
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
           "PRE_COMMIT_HOME": str(tmp_path / "cache"), "GITHUB_ACTIONS": "", "GIT_CONFIG_GLOBAL": os.devnull,
           "GIT_CONFIG_NOSYSTEM": "1", "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.org"}

    def git(*args: str) -> None:
        subprocess.run(["git", *args], cwd=repo, env=env, check=True, capture_output=True)

    def hook() -> subprocess.CompletedProcess[str]:
        return subprocess.run([pre_commit, "run"], cwd=repo, env=env, capture_output=True, text=True, timeout=120)

    git("init", "-q")
    git("add", ".pre-commit-config.yaml", ".github/workflows/ci.yml")
    clean = hook()
    assert clean.returncode == 0 and "locomo lint (animation sets)" in clean.stdout and "Passed" in clean.stdout, (
        clean.stdout + clean.stderr)
    (repo / "sets" / "broken.yaml").write_text(SET.replace("clip: stand_turn_l90", "clip: stand_turn_l9O", 1))
    git("add", "sets/broken.yaml")
    broken = hook()
    assert broken.returncode == 1 and "Failed" in broken.stdout, broken.stdout + broken.stderr
    assert re.search(r"sets/broken\.yaml:\d+:\d+: error R001 clip 'stand_turn_l9O' is not defined", broken.stdout)


# --- every example of `locomo explain`, applied to the README's set ---------------------------------

_ALL_TURNS = "turn: [stand_turn_l45, stand_turn_r45, stand_turn_l90, stand_turn_r90, stand_turn_180]"
_IDLE = "idle: [stand_idle, stand_idle_look_around]"
_STOP_L = "{clip: run_stop_l, to: {stance: stand}, space: 2.4, entry_foot: left}"
_STOP_R = "{clip: run_stop_r, to: {stance: stand}, space: 2.4, entry_foot: right}"
_STEP = "displacement: [0.6, 0.0], space: 0.7"
_LOOK = "stand_idle_look_around: {duration: 6.0}"
_NO_STOP_R = (f"      - {_STOP_R}\n", "")
_NO_SKID = ("      - {clip: run_stop_skid, to: {stance: stand}, space: 1.9, entry_foot: right,\n"
            "         final: false, then: [stand_skid_recover]}   # the planner must play one of `then` next\n", "")

EXAMPLES: dict[tuple[str, str, int], tuple[tuple[str, str], ...]] = {
    ("Y001", "Fails", 0): ((_IDLE, _IDLE[:-1]),),
    ("Y001", "Passes", 0): (),
    ("Y002", "Fails", 0): (("  run_stop_l: {duration: 1.1}\n", "  run_stop_l: {duration: 1.1}\n" * 2),),
    ("Y003", "Fails", 0): (("final: false", "final: no"),),
    ("Y003", "Passes", 0): (),
    ("Y004", "Fails", 0): ((_LOOK, "stand_idle_look_around: {duration: 1:30}"),),
    ("Y004", "Passes", 0): ((_LOOK, "stand_idle_look_around: {duration: 90}"),),
    ("Y006", "Fails", 0): (("direction: 0,   space: 2.2", "direction: 0,   space: .inf"),),
    ("Y006", "Passes", 0): (("direction: 0,   space: 2.2", "direction: 0,   space: 2.5"),),
    ("S001", "Fails", 0): ((_STOP_L, "{clip: run_stop_l, to: {stance: stand}, space: 2.4}"),),
    ("S001", "Passes", 0): (),
    ("R001", "Fails", 0): ((_IDLE, "idle: [stand_idel]"),),
    ("R001", "Passes", 0): ((_IDLE, "idle: [stand_idle]"),),
    ("R004", "Fails", 0): ((_STOP_R, _STOP_R.replace("run_stop_r", "run_stop_l")),),
    ("R004", "Passes", 0): (),
    ("C001", "Fails", 0): (
        ("      - {clip: stand_start_run_r90,  transfer: run, direction: -90, space: 2.5, exit_foot: left}\n", ""),
        ("      - {clip: stand_start_run_b180, transfer: run, direction: 180, space: 3.0, exit_foot: left}\n", "")),
    ("C001", "Passes", 0): (),
    ("C003", "Fails", 0): (_NO_STOP_R, _NO_SKID),
    ("C003", "Passes", 0): (),
    ("F001", "Fails", 0): ((_ALL_TURNS, "turn: [stand_turn_l90]"),
                           ("settings: {failsafe_turn_tolerance_deg: 25}",
                            "settings: {failsafe_turn_tolerance_deg: 25, failsafe_max_turns: 1}")),
    ("F001", "Fails", 1): ((_ALL_TURNS, "turn: [stand_turn_l90, stand_turn_r90, stand_turn_180]"),),
    ("F001", "Passes", 0): (),
    ("P002", "Fails", 0): ((_STEP, "displacement: [1.2, 0.0], space: 0.8"),),
    ("P002", "Passes", 0): ((_STEP, "displacement: [1.2, 0.0], space: 1.3"),),
    ("V001", "Fails", 0): (("speed: 3.5 ", "speed: 1e-300 "),),
    ("V001", "Passes", 0): (("speed: 3.5 ", "speed: 1.4 "),),
}


def _documented() -> dict[tuple[str, str, int], str]:
    """Every example in the rules' documentation: (rule, Fails/Passes, n) -> its first literal."""
    found: dict[tuple[str, str, int], str] = {}
    for rid in RULES:
        counts = {"Fails": 0, "Passes": 0}
        for line in rule_section(rid).splitlines():
            match = re.match(r"(Fails|Passes):\s+(.*)", line)
            if match:
                literal = re.search(r"``(.+?)``", match.group(2))
                assert literal, f"{rid}: an example without a YAML literal: {line}"
                found[(rid, match.group(1), counts[match.group(1)])] = literal.group(1)
                counts[match.group(1)] += 1
    return found


def test_every_explain_example_is_covered_here() -> None:
    assert sorted(_documented()) == sorted(EXAMPLES)


@pytest.mark.parametrize("key", sorted(EXAMPLES))
def test_each_explain_example_fails_or_passes_its_rule_on_the_readme_set(key: tuple[str, str, int],
                                                                          tmp_path: Path) -> None:
    rid, kind, _ = key
    text = edit(SET, *EXAMPLES[key])
    literal = _documented()[key]
    assert literal in text, f"the example's YAML {literal!r} is not what was validated"
    rules = {f.rule for f in validate_text(text, str(tmp_path / "example.yaml")).findings}
    assert (rid in rules) is (kind == "Fails"), sorted(rules)
