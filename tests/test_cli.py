"""The command line, through typer's CliRunner: exit codes, options, messages, never a traceback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli import app
from conftest import ANIMSETS, BASE, BROKEN, edit
from conftest import cli_run as run

NO_STOP_R = (("      - {clip: stop_r, to: {stance: stand}, space: 0.8, entry_foot: right}\n", ""),
             ("  stop_r: {duration: 0.9}\n", ""))




@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_bundled_sets_validate_clean():
    result = run("validate", str(ANIMSETS))
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[-1].startswith("3 files checked: 0 error(s), 0 warning(s)")


def test_validate_without_arguments_checks_the_bundled_default():
    result = run("validate")
    assert result.exit_code == 0
    assert "soldier.yaml" in result.stdout


def test_errors_exit_1(workdir):
    (workdir / "a.yaml").write_text(edit(BASE, ("    idle: [idle]", "    idle: [idel]")))
    assert run("validate", "a.yaml").exit_code == 1


def test_warnings_exit_0_and_1_with_strict(workdir):
    (workdir / "w.yaml").write_text(edit(BASE, *NO_STOP_R))
    assert run("validate", "w.yaml").exit_code == 0
    assert run("validate", "w.yaml", "--strict").exit_code == 1


def test_missing_file_is_a_usage_error(workdir):
    result = run("validate", "nope.yaml")
    assert result.exit_code == 2
    assert "nope.yaml: no such file or folder" in result.output


def test_a_bundled_sets_name_is_that_set(workdir):
    """`locomo crowd soldier ...` as issue 15 writes it: a bare name that is no file is the bundled set."""
    plan = run("plan", "sentry", "-f", "json")
    assert plan.exit_code == 0, plan.output
    assert json.loads(plan.stdout)["animset"] == "sentry"
    assert run("validate", "civilian").stdout.splitlines()[-1] == "1 file checked: 0 error(s), 0 warning(s), 2 info(s)"
    assert run("compile", "civilian", "c.json").exit_code == 0 and (workdir / "c.json").is_file()
    arena = str(Path(__file__).parent / "data" / "levels" / "arena.map")
    crowd = run("crowd", "soldier", "--level", arena, "--agents", "3", "--frames", "5", "--budget-ms", "4")
    assert crowd.exit_code == 0, crowd.output


@pytest.mark.parametrize("command", [["plan"], ["simulate"], ["validate"], ["compile"], ["graph"], ["evaluate"],
                                     ["crowd", "--level", "x.map", "--budget-ms", "4"]])
def test_a_bare_name_that_is_no_set_lists_the_bundled_ones(workdir, command):
    result = run(*command[:1], "soldir", *command[1:])
    assert result.exit_code == 2
    assert "soldir: no such file, and no bundled set of that name (bundled: civilian, sentry, soldier)" in result.output


def test_a_file_of_a_bundled_name_wins_and_a_path_is_never_a_name(workdir):
    (workdir / "sentry").write_text("not tables")  # a file named like a bundled set is that file
    assert run("plan", "sentry").output == "locomo: sentry:1:1: invalid JSON: Expecting value\n"
    assert run("plan", "sets/soldier").output == \
        "locomo: sets/soldier: no such tables file; compile one with `locomo compile`\n"


def test_folder_without_yaml_is_a_usage_error(workdir):
    (workdir / "empty").mkdir()
    result = run("validate", "empty")
    assert result.exit_code == 2
    assert "no *.yaml or *.yml files found" in result.output


def test_unreadable_file_exits_2_and_others_are_still_reported(workdir):
    import os

    (workdir / "ok.yaml").write_text(BASE)
    os.mkfifo(workdir / "pipe.yaml")  # opening it would block: it must be refused, not read
    result = run("validate", "ok.yaml", "pipe.yaml")
    assert result.exit_code == 2
    assert "pipe.yaml: not a regular file" in result.output
    assert "1 file checked" in result.output


def test_unknown_option_and_format_are_usage_errors():
    assert run("validate", "--bogus").exit_code == 2
    assert run("validate", "-f", "xml", str(ANIMSETS)).exit_code == 2


def test_folders_are_searched_recursively(workdir):
    (workdir / "sets" / "deep").mkdir(parents=True)
    (workdir / "sets" / "deep" / "a.yaml").write_text(BASE)
    (workdir / "sets" / "b.yml").write_text(BASE)
    (workdir / "sets" / "notes.txt").write_text("not yaml")
    doc = json.loads(run("validate", "sets", "-f", "json").stdout)
    assert doc["files"] == [str(Path("sets/b.yml")), str(Path("sets/deep/a.yaml"))]


@pytest.mark.parametrize("content", [b"", b"\x00\x01\x02\x03", b"a: [1,\n", b"a: 1\na: 2\n",
                                     b"\xff\xfe\x00", b"- just\n- a list\n", b"42\n"])
def test_hostile_files_give_findings_not_tracebacks(workdir, content):
    (workdir / "x.yaml").write_bytes(content)
    result = run("validate", "x.yaml", "-f", "json")
    assert result.exit_code == 1, result.output
    doc = json.loads(result.stdout)
    assert doc["summary"]["errors"] >= 1
    assert all(f["file"] == "x.yaml" and f["line"] >= 1 for f in doc["findings"])


def test_alias_bomb_is_refused(workdir):
    result = run("validate", str(BROKEN / "alias_bomb.yaml"))
    assert result.exit_code == 1
    assert "Y005" in result.stdout


def test_each_broken_example_exits_1():
    for path in sorted(BROKEN.glob("*.yaml")):
        assert run("validate", str(path)).exit_code == 1, path


def test_lint_is_strict_and_uses_github_format_under_actions(workdir):
    (workdir / "w.yaml").write_text(edit(BASE, *NO_STOP_R))
    plain = run("lint", "w.yaml", env={"GITHUB_ACTIONS": ""})
    assert plain.exit_code == 1
    assert plain.stdout.startswith("w.yaml:")
    actions = run("lint", "w.yaml", env={"GITHUB_ACTIONS": "true"})
    assert actions.exit_code == 1
    assert any(line.startswith("::warning file=w.yaml,line=")
               for line in actions.stdout.splitlines())
    assert run("lint", "w.yaml", "--no-strict").exit_code == 0


def test_lint_defaults_to_animsets_folder(workdir):
    (workdir / "animsets").mkdir()
    (workdir / "animsets" / "a.yaml").write_text(BASE)
    result = run("lint", env={"GITHUB_ACTIONS": ""})
    assert result.exit_code == 0
    assert "1 file checked" in result.stdout


def test_project_config_in_locomo_toml_is_found_above_the_file(workdir):
    (workdir / "locomo.toml").write_text('[severity]\nC003 = "error"\n')
    (workdir / "sets").mkdir()
    (workdir / "sets" / "w.yaml").write_text(edit(BASE, *NO_STOP_R))
    result = run("validate", "sets/w.yaml")
    assert result.exit_code == 1
    assert "error C003" in result.stdout


def test_project_config_in_pyproject(workdir):
    (workdir / "pyproject.toml").write_text('[tool.locomo]\ndisable = ["stop-on-each-foot", "D001"]\n')
    (workdir / "w.yaml").write_text(edit(BASE, *NO_STOP_R))
    result = run("validate", "w.yaml", "--strict")
    assert result.exit_code == 0
    assert "C003" not in result.stdout and "D001" not in result.stdout


def test_explicit_config_overrides_the_search(workdir):
    (workdir / "locomo.toml").write_text('[severity]\nC003 = "error"\n')
    (workdir / "other.toml").write_text('disable = ["C003"]\n')
    (workdir / "w.yaml").write_text(edit(BASE, *NO_STOP_R))
    assert run("validate", "w.yaml").exit_code == 1
    assert run("validate", "w.yaml", "--config", "other.toml").exit_code == 0


@pytest.mark.parametrize("config, message", [
    ('[severity]\nZ999 = "error"\n', "unknown rule 'Z999'"),
    ('[severity]\nC003 = "fatal"\n', "must be error, warning or info"),
    ("disable = [\n", "invalid TOML"),
    ('colour = "red"\n', "unknown key(s) colour"),
])
def test_bad_config_is_a_usage_error(workdir, config, message):
    (workdir / "locomo.toml").write_text(config)
    (workdir / "a.yaml").write_text(BASE)
    result = run("validate", "a.yaml")
    assert result.exit_code == 2
    assert message in result.output


def test_rules_lists_every_rule():
    from toolkit.validate import RULES

    out = run("rules").stdout.splitlines()
    assert len(out) == len(RULES)
    assert out[0].split()[:3] == ["Y001", "yaml-syntax", "error"]


def test_explain_by_id_and_name():
    by_id = run("explain", "C003")
    by_name = run("explain", "stop-on-each-foot")
    assert by_id.exit_code == by_name.exit_code == 0
    assert by_id.stdout == by_name.stdout
    assert by_id.stdout.startswith("C003 stop-on-each-foot (warning, family coverage)")
    assert "Passes:" in by_id.stdout


def test_explain_unknown_rule_exits_2():
    result = run("explain", "nope")
    assert result.exit_code == 2
    assert "no rule 'nope'" in result.output


def test_schema_prints_an_existing_path():
    result = run("schema")
    assert result.exit_code == 0
    path = Path(result.stdout.strip())
    assert path.name == "animset.schema.json" and path.is_file()


def test_report_written_atomically_to_output(workdir):
    (workdir / "a.yaml").write_text(BASE)
    result = run("validate", "a.yaml", "-f", "json", "-o", "report.json")
    assert result.exit_code == 0
    assert json.loads((workdir / "report.json").read_text())["summary"]["errors"] == 0
    assert [p.name for p in workdir.iterdir() if p.name.startswith(".")] == []


def test_version():
    result = run("--version")
    assert result.exit_code == 0 and result.stdout.startswith("locomo ")


def test_internal_errors_are_reported_without_traceback(workdir, monkeypatch):
    import toolkit.validate.engine as engine

    def boom(*_args, **_kwargs):
        raise RuntimeError("kaput")

    monkeypatch.setattr(engine, "validate_file", boom)
    (workdir / "a.yaml").write_text(BASE)
    result = run("validate", "a.yaml")
    assert result.exit_code == 2
    assert "internal error: RuntimeError: kaput (run with --debug" in result.output
    debug = CliRunner().invoke(app, ["--debug", "validate", "a.yaml"])
    assert isinstance(debug.exception, RuntimeError)


def test_validating_a_set_without_sources_imports_neither_numpy_nor_the_mocap_reader():
    """Start-up matters for validate-on-save: the heavy stages stay unloaded."""
    import subprocess
    import sys

    from conftest import ROOT

    code = ("import sys; sys.argv = ['locomo', 'validate', sys.argv[1]]; import cli\n"
            "try:\n    cli.main()\nexcept SystemExit:\n    pass\n"
            "heavy = ('numpy', 'toolkit.mocap', 'matplotlib', 'toolkit.planning')\n"
            "print(sorted(m for m in heavy if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code, str(ANIMSETS / "soldier.yaml")], capture_output=True,
                          text=True, cwd=ROOT)
    assert done.stdout.strip().splitlines()[-1] == "[]", done.stdout + done.stderr
