"""Hostile input: the YAML test suite, mutated animation sets, hostile files for every command."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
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


# == issue 21: the hostile-input corpus ===========================================================
# Each class of the issue: damaged tables, files that are not ours to replace, inputs that are not
# regular files, disclosure, configuration problems, output injection, stdout that cannot be written.

def _base_tables_doc() -> dict:
    from toolkit.compile.compiler import compile_animset
    from toolkit.validate import validate_text as vt

    animset = vt(BASE, "base.yaml").animset
    return json.loads(compile_animset(animset, BASE.encode(), "base.yaml").to_json_bytes())


def table_mutations() -> list[tuple[str, bytes]]:
    """Damaged tables files (JSON and npz): every one must be refused on load ("damaged tables file",
    "not a locomo tables file", ...), none may load. bench/fuzz.py --corpus runs them through `plan`."""
    import copy

    base = _base_tables_doc()
    n, m = len(base["state_names"]), len(base["clip_names"])
    out: list[tuple[str, Any]] = []

    def mutate(name: str, *path: Any, value: Any) -> None:
        doc = copy.deepcopy(base)
        node = doc
        for step in path[:-1]:
            node = node[step]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
        if doc != base:
            out.append((name, doc))

    int_cols = {"states": ["kind", "stance", "transfer_kind"],
                "clips": ["kind", "from", "to", "entry_foot", "exit_foot", "final", "loop", "has_curve"]}
    for group, cols in int_cols.items():
        for col in cols:
            for label, value in (("negative", -5), ("beyond", n + m + 7), ("2^40", 2**40), ("fraction", 1.5),
                                 ("text", "x"), ("400 digits", int("9" * 400))):
                mutate(f"{group}.{col} {label}", group, col, 0 if col not in ("to", "from") else 1, value=value)
    for group, col in (("states", "speed"), ("states", "cycle_length"), ("clips", "duration"), ("clips", "space"),
                       ("states", "rate_change_per_s"), ("states", "distance")):
        row = 1 if group == "states" else 2
        for label, value in (("negative", -1.0), ("NaN", "NaN"), ("infinite", "Infinity")):
            mutate(f"{group}.{col} {label}", group, col, row, value=value)
    mutate("clips.duration zero", "clips", "duration", 0, value=0.0)
    mutate("gait speed zero", "states", "speed", 1, value=0.0)
    mutate("speed_scale inverted", "states", "speed_scale", 1, value=[1.2, 0.8])
    mutate("playback_rate negative", "states", "playback_rate", 1, value=[-1.0, 1.1])
    mutate("phase out of range", "states", "left_phase", 1, value=[0.0, 7.0])
    mutate("turn NaN", "clips", "turn", 3, value="NaN")
    mutate("turn huge", "clips", "turn", 3, value=1e300)
    mutate("displacement infinite", "clips", "displacement", 0, value=["Infinity", 0.0])
    mutate("progress NaN", "clips", "progress", 0, 3, value="NaN")
    mutate("progress short", "clips", "progress", 0, value=[0.0, 1.0])
    mutate("column short", "clips", "duration", value=base["clips"]["duration"][:-1])
    mutate("column long", "states", "speed", value=base["states"]["speed"] + [1.0])
    mutate("column missing", "clips", "turn", value=_DELETE)
    mutate("default_state negative", "default_state", value=-1)
    mutate("default_state beyond", "default_state", value=n)
    mutate("default_state a transfer", "default_state", value=1)
    mutate("default_state text", "default_state", value="0")
    mutate("stance of a stance elsewhere", "states", "stance", 0, value=1)
    mutate("state_names numbers", "state_names", value=[1, 2])
    mutate("state_names empty", "state_names", value=[])
    mutate("flags short", "flags", value=[])
    mutate("derived NaN", "derived", "min_segment_m", value="NaN")
    mutate("derived text", "derived", "largest_space_m", value="big")
    mutate("candidates item beyond", "candidates", "items", 0, value=m + 3)
    mutate("candidates item negative", "candidates", "items", 0, value=-1)
    for name in ("candidates", "then"):
        mutate(f"{name} offsets reversed", name, "offsets", value=base[name]["offsets"][::-1])
        mutate(f"{name} offsets short", name, "offsets", value=base[name]["offsets"][:-1])
    mutate("then items without offsets", "then", "items", value=[m + 3])
    mutate("candidate of another state", "candidates", "items",
           value=[base["candidates"]["items"][-1]] + base["candidates"]["items"][1:])
    mutate("failsafe item beyond", "failsafe", "turn", "items", 0, value=m)
    for metric in ("time", "space"):
        routes = base["routes"][metric]
        mutate(f"{metric} next beyond", "routes", metric, "next_clip", 0, 1, value=m + 1)
        mutate(f"{metric} next -2", "routes", metric, "next_clip", 0, 1, value=-2)
        mutate(f"{metric} next 2^40", "routes", metric, "next_clip", 0, 1, value=2**40)
        mutate(f"{metric} next from elsewhere", "routes", metric, "next_clip", 0, 1,
               value=next(c for c in range(m) if base["clips"]["from"][c] not in (0, -1)))
        mutate(f"{metric} cost negative", "routes", metric, "cost", 0, 1, value=-1.0)
        mutate(f"{metric} cost NaN", "routes", metric, "cost", 0, 1, value="NaN")
        mutate(f"{metric} cost wrong", "routes", metric, "cost", 0, 1, value=routes["cost"][0][1] + 5.0)
        mutate(f"{metric} diagonal", "routes", metric, "cost", 0, 0, value=1.0)
        mutate(f"{metric} no cost for a route", "routes", metric, "cost", 0, 1, value=None)
        mutate(f"{metric} a row short", "routes", metric, "next_clip", value=routes["next_clip"][:-1])
        mutate(f"{metric} missing", "routes", metric, value=_DELETE)
    # a loop: the route from 0 to 1 starts with a clip back into 0's own row
    files: list[tuple[str, bytes]] = []
    for name, doc in out:
        text = json.dumps(doc).replace('"NaN"', "NaN").replace('"Infinity"', "Infinity")
        files.append((name, text.encode()))
    files.append(("deep JSON", b"[" * 100_000 + b"]" * 100_000))
    files.append(("JSON list", b"[1, 2]"))
    files.append(("header a list (npz)", _npz({"header": np.array("[1]")})))
    files.append(("npz 2^40 in an int column", _npz_mutated(base, "clips.from", 2**40)))
    files.append(("npz float where ints belong", _npz_mutated(base, "clips.kind", 1.5)))
    files.append(("npz negative index", _npz_mutated(base, "clips.to", -7)))
    files.append(("npz zip bomb", _zip_bomb(base)))
    return files


class _Delete:
    pass


_DELETE = _Delete()


def _tables_of(doc: dict) -> Any:
    from toolkit.compile.tables import tables_from_json

    return tables_from_json(json.dumps(doc).encode())


def _npz(arrays: dict) -> bytes:
    import io as _io
    import zipfile

    buffer = _io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            member = _io.BytesIO()
            np.lib.format.write_array(member, np.asarray(array), allow_pickle=False)
            archive.writestr(f"{name}.npy", member.getvalue())
    return buffer.getvalue()


def _npz_mutated(base: dict, column: str, value: Any) -> bytes:
    import io as _io
    import zipfile

    good = _tables_of(base).to_npz_bytes()
    arrays = {}
    with zipfile.ZipFile(_io.BytesIO(good)) as archive:
        for name in archive.namelist():
            arrays[name[:-4]] = np.lib.format.read_array(_io.BytesIO(archive.read(name)))
    array = arrays[column].astype(np.float64 if isinstance(value, float) else np.int64)
    array[0] = value
    arrays[column] = array
    return _npz(arrays)


def _zip_bomb(base: dict) -> bytes:
    """Good tables whose directory promises a member of 3 GB (nothing is inflated to refuse it)."""
    import struct

    data = bytearray(_tables_of(base).to_npz_bytes())
    at = data.rfind(b"PK\x01\x02")  # the last central-directory entry: its uncompressed size
    struct.pack_into("<I", data, at + 24, 3_000_000_000)
    return bytes(data)


def test_no_damaged_tables_file_loads(tmp_path):
    from toolkit.compile import load_tables
    from toolkit.errors import InputError

    corpus = table_mutations()
    assert len(corpus) >= 98
    accepted = []
    for i, (name, data) in enumerate(corpus):
        path = tmp_path / f"t{i}.{'npz' if data[:2] == b'PK' else 'json'}"
        path.write_bytes(data)
        try:
            load_tables(path)
        except InputError as exc:
            assert str(exc).startswith(str(path)), (name, exc)
            continue
        accepted.append(name)
    assert accepted == []


def test_sound_tables_load_and_their_json_is_strict(tmp_path):
    from toolkit.compile import load_tables
    from toolkit.compile.compiler import compile_file

    for path in sorted(ANIMSETS.glob("*.yaml")):
        tables = compile_file(path).tables
        for fmt in ("json", "npz"):
            out = tmp_path / f"{path.stem}.{fmt}"
            out.write_bytes(tables.to_bytes(fmt))
            again = load_tables(out)
            assert again.to_bytes(fmt) == tables.to_bytes(fmt)
        json.loads(tables.to_json_bytes(), parse_constant=lambda c: pytest.fail(f"{c} in tables JSON"))


def test_a_damaged_tables_file_plans_nothing(tmp_path):
    base = _base_tables_doc()
    base["clips"]["duration"][2] = -1.0
    path = tmp_path / "t.json"
    path.write_text(json.dumps(base))
    result = run("plan", str(path))
    assert result.exit_code == 2
    assert result.output == f"locomo: {path}: damaged tables file: clips.duration is not positive\n"


def test_a_zip_bomb_is_refused_before_it_is_inflated(tmp_path):
    import resource

    path = tmp_path / "bomb.npz"
    path.write_bytes(_zip_bomb(_base_tables_doc()))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    result = run("plan", str(path))
    assert result.exit_code == 2 and "unpacks to 3,000,0" in result.output and "(a zip bomb?)" in result.output
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100_000  # KiB


# -- outputs: only regular files are replaced ----------------------------------------------------

def test_dev_null_as_output_stays_a_device(tmp_path):
    import stat

    if not stat.S_ISCHR(os.stat("/dev/null").st_mode):
        pytest.skip("/dev/null is no device here: another process (an older locomo?) replaced it")
    (tmp_path / "set.yaml").write_text(BASE)
    assert run("validate", str(tmp_path / "set.yaml"), "-o", "/dev/null").exit_code == 0
    assert run("compile", str(tmp_path / "set.yaml"), "-o", "/dev/null").exit_code == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_symlink_as_output_stays_a_link_and_its_file_is_written(tmp_path):
    (tmp_path / "set.yaml").write_text(BASE)
    (tmp_path / "real.json").write_text("old")
    (tmp_path / "link.json").symlink_to("real.json")
    assert run("compile", str(tmp_path / "set.yaml"), "-o", str(tmp_path / "link.json")).exit_code == 0
    assert (tmp_path / "link.json").is_symlink()
    assert json.loads((tmp_path / "real.json").read_text())["format"] == "locomo-tables"


def test_dev_stdout_as_output_prints_the_tables():
    done = subprocess.run([sys.executable, str(ROOT / "cli.py"), "compile", str(ANIMSETS / "sentry.yaml"), "-o",
                           "/dev/stdout"], capture_output=True, timeout=60)
    assert done.returncode == 0
    assert json.loads(done.stdout.decode().split("\nwrote ")[0])["format"] == "locomo-tables"


def test_dev_full_as_output_is_an_error_not_a_success(tmp_path):
    (tmp_path / "set.yaml").write_text(BASE)
    result = run("compile", str(tmp_path / "set.yaml"), "-o", "/dev/full")
    assert result.exit_code == 2 and result.output == "locomo: /dev/full: cannot write: No space left on device\n"


@pytest.mark.parametrize("command", [["validate", "{set}", "-o", "{set}"], ["compile", "{set}", "-o", "{link}"],
                                     ["validate", "{dir}", "-o", "{set}"]])
def test_an_output_that_is_an_input_is_refused_and_the_input_kept(tmp_path, command):
    (tmp_path / "set.yaml").write_text(BASE)
    (tmp_path / "link.yaml").symlink_to("set.yaml")
    names = {"{set}": str(tmp_path / "set.yaml"), "{link}": str(tmp_path / "link.yaml"), "{dir}": str(tmp_path)}
    result = run(*[names.get(c, c) for c in command])
    assert result.exit_code == 2 and "is also an input of this command" in result.output
    assert (tmp_path / "set.yaml").read_text() == BASE


@pytest.mark.parametrize("target, message", [("folder", "is a folder; give a file name for the output"),
                                             ("fifo", "a pipe that nobody reads; start its reader first")])
def test_folders_and_unread_pipes_as_output_are_refused(tmp_path, target, message):
    (tmp_path / "set.yaml").write_text(BASE)
    out = tmp_path / target
    out.mkdir() if target == "folder" else os.mkfifo(out)
    result = run("compile", str(tmp_path / "set.yaml"), "-o", str(out))
    assert result.exit_code == 2 and result.output == f"locomo: {out}: {message}\n"
    assert out.is_dir() if target == "folder" else out.is_fifo()


def test_a_pipe_with_a_reader_gets_the_output_through_it(tmp_path):
    import threading

    (tmp_path / "set.yaml").write_text(BASE)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()))
    reader.start()
    import time

    time.sleep(0.2)
    result = run("validate", str(tmp_path / "set.yaml"), "-o", str(fifo), "-f", "json")
    reader.join(10)
    assert result.exit_code == 0 and json.loads(got[0])["summary"]["files"] == 1
    assert fifo.is_fifo()


def test_a_read_only_folder_is_a_clear_error(tmp_path, monkeypatch):
    import errno

    import toolkit.io as io_module

    def refuse(**_kw: Any) -> Any:
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(io_module.tempfile, "mkstemp", lambda **kw: refuse(**kw))
    (tmp_path / "set.yaml").write_text(BASE)
    result = run("compile", str(tmp_path / "set.yaml"), "-o", str(tmp_path / "t.json"))
    assert result.exit_code == 2
    assert result.output == f"locomo: {tmp_path / 't.json'}: cannot write: Read-only file system\n"


def test_a_full_disk_while_writing_is_exit_2_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    import errno

    import toolkit.io as io_module

    def full(_fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(io_module.os, "fsync", full)
    (tmp_path / "set.yaml").write_text(BASE)
    result = run("compile", str(tmp_path / "set.yaml"), "-o", str(tmp_path / "t.json"))
    assert result.exit_code == 2 and "cannot write: No space left on device" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["set.yaml"]


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_while_writing_remove_the_temporary_file(tmp_path, monkeypatch, signum):
    import toolkit.io as io_module
    from toolkit.io import Terminated, write_bytes_atomic

    (tmp_path / "t.json").write_text("old")
    monkeypatch.setattr(io_module.os, "fsync", lambda _fd: os.kill(os.getpid(), signum))
    with pytest.raises(Terminated) as caught:
        write_bytes_atomic(tmp_path / "t.json", b"new" * 1000)
    assert caught.value.exit_code == 128 + signum
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json"]
    assert (tmp_path / "t.json").read_text() == "old"
    assert signal.getsignal(signum) is signal.SIG_DFL or callable(signal.getsignal(signum))


# -- inputs: regular files only, never read past a limit, never followed out of a folder ---------

@pytest.mark.parametrize("args", [["plan", "{fifo}"], ["compile", "--check", "{set}", "{fifo}"],
                                  ["validate", "{set}", "--config", "{fifo}"], ["plan", "/dev/zero"],
                                  ["compile", "{fifo}"]])
def test_pipes_and_devices_as_inputs_are_refused_at_once(tmp_path, args):
    (tmp_path / "set.yaml").write_text(BASE)
    os.mkfifo(tmp_path / "p.json")
    names = {"{fifo}": str(tmp_path / "p.json"), "{set}": str(tmp_path / "set.yaml")}
    result = run(*[names.get(a, a) for a in args])
    assert result.exit_code == 2 and "not a regular file" in result.output


def test_a_pipe_as_a_clip_source_is_m002_not_a_hang(tmp_path):
    os.mkfifo(tmp_path / "clip.bvh")
    (tmp_path / "set.yaml").write_text(BASE.replace("  stop_l: {duration: 0.9}", "  stop_l: {duration: 0.9, "
                                                    "source: clip.bvh}"))
    result = run("validate", str(tmp_path / "set.yaml"))
    assert result.exit_code == 1
    assert "error M002 source of clip 'stop_l' cannot be measured: " in result.output
    assert "not a regular file (a pipe)" in result.output


@pytest.mark.parametrize("source, rule, words", [("loop.bvh", "M002", "a loop of symbolic links"),
                                                 ('"a\\0b.bvh"', "S001", "has a control character")])
def test_link_loops_and_nul_bytes_in_sources_are_findings(tmp_path, source, rule, words):
    (tmp_path / "loop.bvh").symlink_to("loop.bvh")
    (tmp_path / "set.yaml").write_text(BASE.replace("  stop_l: {duration: 0.9}", "  stop_l: {duration: 0.9, "
                                                    f"source: {source}}}"))
    result = run("validate", str(tmp_path / "set.yaml"))
    assert result.exit_code == 1 and f"error {rule} " in result.output and words in result.output


def test_a_link_out_of_a_validated_folder_is_not_followed(tmp_path):
    folder = tmp_path / "pr"
    folder.mkdir()
    (folder / "set.yaml").write_text(BASE)
    (folder / "passwd.yaml").symlink_to("/etc/passwd")
    result = run("validate", str(folder))
    assert result.exit_code == 2
    assert f"locomo: {folder / 'passwd.yaml'}: a symbolic link to a file outside {folder}; not followed" \
        in result.output
    assert "root:" not in result.output and "1 file checked" in result.output


def test_a_huge_sparse_set_is_not_read_whole(tmp_path):
    path = tmp_path / "sparse.yaml"
    with open(path, "wb") as fh:
        fh.truncate(20 * 2**30)  # 20 GB of nothing, no disk used
    result = run("validate", str(path))
    assert result.exit_code == 1 and "Y007 file is larger than 64 MiB" in result.output


# -- configuration problems are messages ---------------------------------------------------------

@pytest.mark.parametrize("name, text, message", [
    ("locomo.toml", "disable = 5\n", "'disable' must be a list of rule ids or names, like disable = [\"R005\"], "
     "not 5"),
    ("locomo.toml", 'disable = "R005"\n', "'disable' must be a list of rule ids or names"),
    ("locomo.toml", "[severity]\nR005 = 3\n", "severity of R005 must be error, warning or info, not 3"),
    ("locomo.toml", "a = " + "[" * 3000 + "]" * 3000 + "\n", "invalid TOML"),
    ("locomo.toml", b"disable = ['\xff']\n", "invalid TOML: not UTF-8 text"),
    ("pyproject.toml", "[tool.locomo\n", "invalid TOML"),
])
def test_configuration_problems_are_usage_errors(tmp_path, name, text, message):
    (tmp_path / "set.yaml").write_text(BASE)
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    result = run("validate", str(tmp_path / "set.yaml"))
    assert result.exit_code == 2 and message in result.output, result.output
    assert result.output.startswith(f"locomo: {path}")


# -- numbers and options --------------------------------------------------------------------------

@pytest.mark.parametrize("value", ["1" * 4300, "0x" + "f" * 4300, "!!int " + "1" * 4300])
def test_huge_numbers_are_y006(value):
    findings = validate_text(BASE.replace("  stop_l: {duration: 0.9}", f"  stop_l: {{duration: {value}}}")).findings
    assert [f.rule for f in findings if f.severity.value == "error"] == ["Y006"]


@pytest.mark.parametrize("args", [
    ["crowd", "--level", "{level}", "--budget-ms", "nan"], ["crowd", "--level", "{level}", "--budget-units", "inf"],
    ["crowd", "--level", "{level}", "--budget-ms", "0"], ["crowd", "--level", "{level}", "--budget-units", "-3"],
    ["path", "{level}", "--from", "2,0,2", "--to", "28,0,18", "--min-segment", "nan"],
    ["path", "{level}", "--from", "2,0,2", "--to", "28,0,18", "--min-segment", "-1"],
    ["measure", "x.bvh", "--unit-scale", "0"], ["measure", "x.bvh", "--unit-scale", "inf"],
    ["plan", "--cell-size", "nan"], ["plan", "--level", "{level}", "--from", "1e308,0,0", "--to", "2,0,2"],
])
def test_options_that_are_no_figures_are_usage_errors(args):
    level = str(ROOT / "toolkit" / "levels" / "courtyard.obj")
    result = run(*[a.replace("{level}", level) for a in args])
    assert result.exit_code == 2 and "Invalid value" in result.output


def test_npz_format_into_a_json_name_is_refused(tmp_path):
    (tmp_path / "set.yaml").write_text(BASE)
    result = run("compile", str(tmp_path / "set.yaml"), "--format", "npz", "-o", str(tmp_path / "x.json"))
    assert result.exit_code == 2 and "--format npz and the output name" in result.output
    assert not (tmp_path / "x.json").exists()


# -- output injection -----------------------------------------------------------------------------

FORGED = BASE.replace("clips:\n", 'clips:\n  "x\\nset.yaml:1:1: error R001 forged\\e[2J\\u202e": {duration: 1}\n', 1)


@pytest.mark.parametrize("fmt", ["text", "github", "junit", "sarif", "json"])
def test_names_cannot_forge_lines_or_reach_the_terminal(tmp_path, fmt):
    from xml.etree import ElementTree as ET

    (tmp_path / "set.yaml").write_text(FORGED)
    result = run("validate", str(tmp_path / "set.yaml"), "-f", fmt)
    assert result.exit_code == 1
    assert "\x1b" not in result.output and "\u202e" not in result.output
    assert not any(line.startswith("set.yaml:1:1") for line in result.output.splitlines())
    if fmt == "text":
        assert "'x\\nset.yaml:1:1: error R001 forged\\x1b[2J\\u202e' is not a valid name" in result.output
    if fmt == "junit":
        ET.fromstring(result.stdout)
    if fmt in ("sarif", "json"):
        json.loads(result.stdout)


def test_s002_comes_after_the_errors_it_speaks_of():
    findings = validate_text(BASE.replace("    speed: 1.3", "    speed: fast")).findings
    assert [f.rule for f in findings] == ["S001", "S002"]


def test_a_tab_indent_says_tabs_are_not_allowed():
    findings = validate_text(BASE.replace("\n  stand:", "\n\tstand:", 1)).findings
    assert findings[0].rule == "Y001" and findings[0].message.endswith(
        "this line has a tab: YAML does not allow tabs for indentation, indent with spaces")


# -- standard output that cannot be written --------------------------------------------------------

@pytest.mark.parametrize("args, stdout", [
    *((args, "full") for args in (["rules"], ["explain", "R001"], ["schema"], ["--version"], ["--help"],
                                  ["validate", str(ANIMSETS / "sentry.yaml")])),
    (["rules"], "closed"), (["validate", str(ANIMSETS / "sentry.yaml")], "closed"), (["lsp"], "closed"),
    *((args, "gone") for args in (["rules"], ["--help"], ["--version"], ["validate", str(ANIMSETS / "sentry.yaml")]))])
def test_stdout_full_closed_or_without_reader_is_exit_2_with_a_message(args, stdout):
    command = [sys.executable, str(ROOT / "cli.py"), *args]
    if stdout == "full":
        with open("/dev/full", "w") as full:
            done = subprocess.run(command, stdout=full, stderr=subprocess.PIPE, timeout=60, text=True)
        reason = "No space left on device"
    elif stdout == "gone":  # `locomo rules | head -1` once head has exited: the reader closed the pipe first
        read_end, write_end = os.pipe()
        os.close(read_end)
        try:
            done = subprocess.run(command, stdout=write_end, stderr=subprocess.PIPE, timeout=60, text=True)
        finally:
            os.close(write_end)
        reason = "the reader closed the pipe"
    elif args == ["lsp"]:
        done = subprocess.run(["bash", "-c", 'exec "$@" >&-', "_", *command], stdin=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, timeout=60, text=True)
        assert done.returncode == 2
        assert done.stderr == ("locomo: standard input or output is closed: the language server talks to an "
                               "editor over both (start `locomo lsp` from the editor)\n")
        return
    else:
        done = subprocess.run(["bash", "-c", 'exec "$@" >&-', "_", *command], stderr=subprocess.PIPE, timeout=60,
                              text=True)
        reason = "standard output is closed"
    assert done.returncode == 2
    assert done.stderr == f"locomo: cannot write to standard output: {reason}\n"


def test_a_closed_stderr_changes_no_exit_code():
    """Messages are not the output: with standard error closed a command still exits as it would
    (1 for findings, 2 for an output it could not write), with no traceback and no stray file."""
    broken = ROOT / "examples" / "broken" / "duplicate_clip.yaml"
    command = [sys.executable, str(ROOT / "cli.py"), "validate", str(broken)]
    done = subprocess.run(["bash", "-c", 'exec "$@" 2>&-', "_", *command], capture_output=True, timeout=60, text=True)
    assert done.returncode == 1 and ":28:16: error R004 clip 'stop_l' is already used at line 27" in done.stdout
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run(["bash", "-c", 'exec "$@" 2>&-', "_", *command], stdout=write_end, timeout=60)
    finally:
        os.close(write_end)
    assert done.returncode == 2


def test_a_simulation_longer_than_the_frame_limit_is_refused_before_playing(tmp_path):
    """A 9,000 km polyline (within the coordinate limit) plans a 2.6-million-second run: playing it
    would take hours; it used to be cut short after ~900,000 frames and exit 0 with a final error of
    8,947 km. Now it is refused at once, naming the limit and what to change."""
    path = tmp_path / "far.json"
    path.write_text("[[0, 0], [9000000, 0]]")
    result = run("simulate", "--path", str(path))
    assert result.exit_code == 2
    assert result.output == ("locomo: the plan lasts 2,571,429 s: 154,285,755 frames of --dt 0.0166667 s, more than "
                             "the 300,000 a simulation plays; simulate a shorter path or a longer --dt\n")


def test_a_queries_file_asking_more_than_the_limit_is_refused_before_searching(tmp_path, monkeypatch):
    from toolkit.navigation import request

    monkeypatch.setattr(request, "MAX_QUERIES", 3)
    queries = tmp_path / "q.json"
    queries.write_text(json.dumps([{"from": [2, 0, 2], "to": [28, 0, 18]}] * 4))
    result = run("path", str(ROOT / "toolkit" / "levels" / "courtyard.obj"), "--queries", str(queries))
    assert result.exit_code == 2
    assert result.output == f"locomo: {queries}: 4 queries, more than the 3 one run answers; split the file\n"


# -- property tests for the long fuzz run (bench/fuzz.py): options, tables, levels --------------------

def assert_answered(result) -> None:  # type: ignore[no-untyped-def]
    """A clean answer: exit 0, 1 or 2 and, since an internal error also exits 2, never one."""
    assert result.exit_code in (0, 1, 2), result.output
    assert "internal error" not in result.output, result.output


OPTION_VALUES = st.one_of(st.floats(), st.sampled_from(["nan", "inf", "-inf", "0", "-0", "1e308", "1e-300", "",
                                                        "1,2", "x", "9" * 400]),
                          st.integers(-10**6, 10**6).map(str))


@settings(max_examples=8 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(option=st.sampled_from(["--cell-size", "--min-segment", "--from", "--to"]), value=OPTION_VALUES)
def test_random_option_values_are_answered_cleanly(option, value):
    level = str(ROOT / "tests" / "data" / "levels")
    maps = sorted(Path(level).glob("*.map"))
    target = str(maps[0]) if maps else str(ROOT / "toolkit" / "levels" / "courtyard.obj")
    args = {"--from": "1.5,1.5", "--to": "2.5,2.5", option: str(value)}
    result = run("path", target, *[x for k, v in args.items() for x in (k, v) if k != "--cell-size" or
                                   option == "--cell-size"])
    assert_answered(result)


@settings(max_examples=20 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_randomly_damaged_tables_are_refused_or_plan_cleanly(tmp_path_factory, data):
    """A random number of the tables changed: refused as damaged, or (when still consistent) planned
    with a clean answer; never an exception that is not a locomo error."""
    from toolkit.compile import load_tables
    from toolkit.errors import LocomoError
    from toolkit.planning import plan_path

    doc = _base_tables_doc()
    leaves = [p for p in data_paths(doc) if p and p[0] in ("states", "clips", "routes", "candidates", "default_state")]
    path = data.draw(st.sampled_from(leaves))
    node = doc
    for step in path[:-1]:
        node = node[step]
    if isinstance(node[path[-1]], (list, dict)):
        return
    node[path[-1]] = data.draw(st.one_of(st.integers(-3, 40), st.floats(), st.none(), st.text(max_size=2)))
    out = tmp_path_factory.mktemp("t") / "t.json"
    out.write_text(json.dumps(doc))
    try:
        tables = load_tables(out)
    except LocomoError as exc:
        assert str(exc).startswith(str(out))
        return
    try:
        plan = plan_path(tables, [(0.0, 0.0), (6.0, 0.0), (6.0, 5.0)], [frozenset()] * 3)
    except LocomoError:
        return
    assert all(np.isfinite(a.duration) and a.duration >= 0 for a in plan.actions)


@settings(max_examples=10 * FUZZ, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from([".obj", ".map"]),
       lines=st.lists(st.one_of(st.sampled_from(["v 0 0 0", "v 1 0 0", "v 0 0 1", "v 1e308 0 -1e308", "f 1 2 3",
                                                 "f 1 2 9", "f -1 -2 -3", "usemtl jump", "type octile", "height 3",
                                                 "width 3", "map", "...", ".@.", "width 99999"]),
                                st.text(max_size=12)), max_size=12))
def test_random_level_files_are_answered_cleanly(tmp_path_factory, kind, lines):
    level = tmp_path_factory.mktemp("l") / f"level{kind}"
    level.write_text("\n".join(lines) + "\n")
    result = run("path", str(level), "--from", "0.5,0.5", "--to", "0.6,0.6")
    assert_answered(result)


@pytest.mark.parametrize("text, message", [("[" * 100_000 + "]" * 100_000, "JSON nested too deeply"),
                                           ("[[0, 0], [1" + "0" * 400 + ", 0]]", "has more than 18 digits"),
                                           ("[[0, 0], [NaN, 0]]", "NaN is not a number JSON allows"),
                                           ("[[0, 0], [1e999, 0]]", "overflows to infinity")])
def test_hostile_polyline_json_is_a_clear_error(tmp_path, text, message):
    path = tmp_path / "line.json"
    path.write_text(text)
    result = run("path", str(path))
    assert result.exit_code == 2 and message in result.output


def test_lint_only_animsets_refuses_a_fifo_instead_of_waiting_for_a_writer(tmp_path):
    """The pre-commit path sniffs a named file with the one reader: a FIFO is refused, exit 2."""
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    done = subprocess.run([sys.executable, str(ROOT / "cli.py"), "lint", "--only-animsets", str(pipe)],
                          capture_output=True, text=True, timeout=20, cwd=tmp_path)
    assert done.returncode == 2
    assert f"{pipe}: not a regular file (a pipe)" in done.stderr


@pytest.mark.parametrize("command", [("lint", "--only-animsets"), ("validate",)])
def test_a_named_set_linked_to_a_secret_never_shows_its_text(tmp_path, monkeypatch, command):
    """animsets/x.yaml -> a file outside (like /etc/passwd): the finding says the top level is text, and
    never quotes that text."""
    secret = tmp_path / "outside" / "passwd"
    secret.parent.mkdir()
    secret.write_text("root:x:0:0:SECRET-TOKEN:/root:/bin/bash\ndaemon:x:1:1::/:/bin/false\n")
    (tmp_path / "animsets").mkdir()
    (tmp_path / "animsets" / "x.yaml").symlink_to(secret)
    monkeypatch.chdir(tmp_path)
    result = run(*command, "animsets/x.yaml")
    assert result.exit_code == 1
    assert "SECRET" not in result.output and "root:x" not in result.output
    assert "animsets/x.yaml:1:1: error S001 the top level must be an object, not the text\n" in result.output


@pytest.mark.parametrize("value", ["1e-300", "5e-324", "1e5"])
def test_a_cell_size_no_map_could_mean_is_refused_with_its_range(value):
    # (1e-300 gave "internal error: Maximum allowed dimension exceeded", 5e-324 a float overflow)
    level = sorted((ROOT / "tests" / "data" / "levels").glob("*.map"))[0]
    result = CliRunner().invoke(app, ["path", str(level), "--cell-size", value, "--from", "1,1", "--to", "3,3"])
    assert result.exit_code == 2
    assert "--cell-size must be between 0.001 and 1000 metres" in result.output
