"""Hostile input: the YAML test suite, mutated animation sets, hostile files for every command."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cli import app
from conftest import ANIMSETS, BASE, FUZZ, ROOT, data_paths
from conftest import cli_run as run
from toolkit.animset.yamlload import load_text
from toolkit.validate import validate_text

SUITE = json.loads((Path(__file__).parent / "data" / "yaml-test-suite.json").read_text())["cases"]




# Invalid documents that libyaml (and so PyYAML's C loader) accepts anyway; locomo then reports them
# as not being animation sets (schema errors), still exit 1.
LIBYAML_ACCEPTS = {"9C9N-0", "9JBA-0", "CVW2-0", "DK95-1", "G5U8-0", "QB6E-0", "S98Z-0", "SU5Z-0", "X4QW-0",
                   "Y79Y-3", "YJV2-0"}


def test_every_yaml_test_suite_document_gives_a_message_and_exit_1_or_2(tmp_path):
    assert len(SUITE) == 402
    lax = set()
    for case in SUITE:
        path = tmp_path / f"{case['id']}.yaml"
        path.write_text(case["yaml"], encoding="utf-8")
        result = run("validate", str(path), "-f", "json")
        assert result.exit_code in (1, 2), (case["id"], result.output)
        if result.exit_code == 1:
            doc = json.loads(result.stdout)
            errors = [f for f in doc["findings"] if f["severity"] == "error"]
            assert errors and all(f["line"] >= 1 and f["column"] >= 1 for f in errors), case["id"]
            if case["fail"] and not any(f["rule"].startswith("Y") for f in errors):
                lax.add(case["id"])
        else:
            assert result.output.strip(), case["id"]
    assert lax == LIBYAML_ACCEPTS


# -- mutations of the bundled sets: findings or a clean pass, never an exception ------------------



SETS = {p.stem: load_text(p.read_text(), p.name).data for p in sorted(ANIMSETS.glob("*.yaml"))}
VALUES = st.one_of(st.none(), st.booleans(), st.integers(-1000, 1000), st.floats(allow_nan=False, allow_infinity=False),
                   st.text(max_size=8), st.lists(st.integers(-3, 3), max_size=3),
                   st.dictionaries(st.sampled_from(["stance", "transfer", "clip", "x"]), st.text(max_size=4),
                                   max_size=2))


def _dump(data) -> str:
    return json.dumps(data)  # JSON is YAML: the loader reads it


@settings(max_examples=200 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(SETS)), data=st.data(),
       action=st.sampled_from(["delete", "retype", "rename", "duplicate"]))
def test_mutated_bundled_sets_never_raise(name, data, action):
    import copy

    doc = copy.deepcopy(SETS[name])
    paths = [p for p in data_paths(doc) if p]
    path = data.draw(st.sampled_from(paths))
    parent = doc
    for step in path[:-1]:
        parent = parent[step]
    last = path[-1]
    if action == "delete":
        del parent[last]
    elif action == "retype":
        parent[last] = data.draw(VALUES)
    elif action == "rename":
        if isinstance(parent[last], str):
            parent[last] = parent[last] + "_x"
        elif isinstance(parent, dict):
            parent[f"{last}_x"] = parent.pop(last)
    elif action == "duplicate" and isinstance(parent, list):
        parent.append(copy.deepcopy(parent[last]))
    result = validate_text(_dump(doc), f"{name}.yaml")
    for f in result.findings:
        assert f.line >= 1 and f.column >= 1 and f.message


# -- every command against hostile files ------------------------------------------------------------

HOSTILE = {
    "empty": b"",
    "binary": bytes(range(256)) * 4,
    "latin1": "name: caf\u00e9\n".encode("latin-1"),
    "huge_line": b"a: " + b"x" * 200_000 + b"\n",
    "bomb": (ROOT / "examples" / "broken" / "alias_bomb.yaml").read_bytes(),
    "deep": b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "nan": b"format: .nan\n",
}


@pytest.mark.parametrize("kind", sorted(HOSTILE))
@pytest.mark.parametrize("command", [["validate"], ["lint", "--no-strict"], ["compile"], ["graph", "-o", "g.dot"],
                                     ["plan"]])
def test_every_command_refuses_hostile_sets_cleanly(tmp_path, monkeypatch, kind, command):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "set.yaml").write_bytes(HOSTILE[kind])
    result = run(*command, "set.yaml")
    assert result.exit_code in (1, 2), (kind, command, result.output)
    assert result.output.strip()
    assert not (tmp_path / "set.tables.json").exists()


@pytest.mark.parametrize("content, suffix", [(b"", ".obj"), (b"\x00\x01", ".obj"), (b"v 1 2\n", ".obj"),
                                             (b"f 1 2 3\n", ".obj"), (b"", ".map"), (b"type octile\n", ".map"),
                                             (b"{", ".json"), (b"[[0, 0]]", ".json"), (b"", ".txt")])
@pytest.mark.parametrize("command", ["path", "plan"])
def test_hostile_levels_are_clear_errors(tmp_path, content, suffix, command):
    level = tmp_path / f"level{suffix}"
    level.write_bytes(content)
    args = [command, str(level)] if command == "path" else [command, "--level", str(level)]
    if suffix != ".json":
        args += ["--from", "1,1", "--to", "2,2"]
    elif command == "plan":
        args = [command, "--path", str(level)]
    result = run(*args)
    assert result.exit_code in (1, 2), result.output
    assert result.output.strip()


@pytest.mark.parametrize("content", [b"", b"\x00\x01", b"HIERARCHY\nROOT A\n{\n", b"HIERARCHY\n}\n"])
def test_hostile_bvh_files_are_clear_errors(tmp_path, content):
    path = tmp_path / "clip.bvh"
    path.write_bytes(content)
    result = run("measure", str(path))
    assert result.exit_code == 2 and "clip.bvh" in result.output


def test_debug_shows_the_traceback_of_a_library_error(tmp_path):
    (tmp_path / "set.yaml").write_text(BASE)
    result = CliRunner().invoke(app, ["--debug", "compile", str(tmp_path / "nope.yaml")])
    assert result.exception is not None and not isinstance(result.exception, SystemExit)


def test_a_killed_compile_leaves_the_previous_file_intact(tmp_path):
    """Kill -9 a compile in the middle of writing: the old tables survive, whole."""
    (tmp_path / "set.yaml").write_text(BASE)
    out = tmp_path / "t.json"
    assert run("compile", str(tmp_path / "set.yaml"), "-o", str(out)).exit_code == 0
    before = out.read_bytes()
    (tmp_path / "set.yaml").write_text(BASE.replace("space: 0.65}", "space: 0.7}"))
    # The child writes half of its bytes, then stops itself so that it can be killed mid-write.
    code = f"""
import os, signal, sys
sys.path.insert(0, {str(ROOT)!r})
import toolkit.io as io_module
real = os.fsync
def stall(fd):
    os.kill(os.getpid(), signal.SIGSTOP)
    real(fd)
io_module.os.fsync = stall
from cli import main
sys.argv = ["locomo", "compile", {str(tmp_path / 'set.yaml')!r}, "-o", {str(out)!r}]
main()
"""
    child = subprocess.Popen([sys.executable, "-c", code])
    for _ in range(200):
        status = open(f"/proc/{child.pid}/stat").read().split()[2]
        if status == "T":
            break
        import time

        time.sleep(0.05)
    temps = [p for p in tmp_path.iterdir() if p.name.startswith(".t.json.")]
    assert temps, "the child should be stopped while its temporary file is open"
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    assert out.read_bytes() == before
    assert json.loads(out.read_bytes())["format"] == "locomo-tables"
    _ = random


@pytest.mark.parametrize("command", [["path", "{f}", "--from", "1,1", "--to", "2,2"], ["measure", "{f}"],
                                     ["plan", "--level", "{f}", "--from", "1,1", "--to", "2,2"]])
def test_pipes_are_refused_not_read(tmp_path, command):
    fifo = tmp_path / ("level.obj" if command[0] != "measure" else "clip.bvh")
    os.mkfifo(fifo)
    result = run(*[c.replace("{f}", str(fifo)) for c in command])
    assert result.exit_code == 2 and "not a regular file" in result.output


def test_too_many_entries_is_a_limit_finding(monkeypatch):
    import toolkit.validate.engine as engine

    monkeypatch.setattr(engine, "MAX_ENTRIES", 10)
    findings = validate_text(BASE, "set.yaml").findings
    assert [(f.rule, f.line) for f in findings if f.severity.value == "error"] == [("Y007", 1)]
    assert "more than 10 entries" in findings[0].message


def test_too_long_polylines_and_paths_are_refused(tmp_path, monkeypatch):
    import toolkit.navigation.loaders as loaders
    import toolkit.planning.planner as planner_module
    from toolkit.compile.compiler import compile_file
    from toolkit.planning import Planner, PlanningError

    monkeypatch.setattr(loaders, "MAX_POLYLINE_POINTS", 3)
    path = tmp_path / "p.json"
    path.write_text(json.dumps([[0, 0], [1, 0], [2, 0], [3, 0]]))
    result = run("path", str(path))
    assert result.exit_code == 2 and "more than 3 points" in result.output
    monkeypatch.setattr(planner_module, "MAX_PATH_POINTS", 3)
    with pytest.raises(PlanningError, match="more than 3 points"):
        Planner(compile_file(ANIMSETS / "civilian.yaml").tables).plan([(0, 0), (1, 0), (2, 0), (3, 0)])


@pytest.mark.parametrize("command", [["simulate", "--level", "{f}", "--from", "1,1", "--to", "2,2"],
                                     ["crowd", "--level", "{f}", "--frames", "2", "--budget-ms", "1"]])
@pytest.mark.parametrize("content", [b"", b"\x00\x01", b"v 1 2\n", b"type octile\n"])
def test_simulate_and_crowd_refuse_hostile_levels(tmp_path, command, content):
    level = tmp_path / ("level.map" if content.startswith(b"type") else "level.obj")
    level.write_bytes(content)
    result = run(*[c.replace("{f}", str(level)) for c in command])
    assert result.exit_code in (1, 2) and result.output.strip()


@pytest.mark.parametrize("kind", ["empty", "binary", "bomb"])
def test_simulate_and_crowd_refuse_hostile_sets(tmp_path, monkeypatch, kind):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "set.yaml").write_bytes(HOSTILE[kind])
    for args in (["simulate", "set.yaml"], ["crowd", "set.yaml", "--level", str(ROOT / "tests" / "data" / "levels" /
                                                                               "arena.map"), "--budget-ms", "1"]):
        result = run(*args)
        assert result.exit_code in (1, 2) and result.output.strip(), args
