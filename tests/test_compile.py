"""The compiler, the tables format, the runtime loader, and `locomo compile`."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import jsonschema
import networkx as nx
import numpy as np
import pytest

from conftest import ANIMSETS, BASE, ROOT, edit
from conftest import cli_run as run
from toolkit.compile import FORMAT_VERSION, load_tables, tables_from_json, tables_from_npz
from toolkit.compile.compiler import all_pairs_routes, compile_file
from toolkit.errors import FindingsError, InputError

GOLDEN = Path(__file__).parent / "golden"
SCHEMA = json.loads((ROOT / "schemas" / "tables.schema.json").read_text())




@pytest.fixture
def base_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "base.yaml"
    path.write_text(BASE)
    return path


def test_golden_tables_for_the_base_set(base_file):
    data = compile_file(base_file).tables.to_json_bytes()
    golden = GOLDEN / "base.tables.json"
    if os.environ.get("LOCOMO_UPDATE_GOLDEN") == "1":
        golden.write_bytes(data)
    assert data == golden.read_bytes()


def test_base_tables_hold_the_expected_rows(base_file):
    t = compile_file(base_file).tables
    assert t.state_names == ["stand", "walk"]
    assert t.states["kind"].tolist() == [0, 1]
    assert t.states["speed"].tolist() == [0.0, 1.3]
    assert t.states["left_phase"][1].tolist() == [0.0, 0.6]
    stop_r = t.clip_index("stop_r")
    assert t.clips["kind"][stop_r] == 3 and t.clips["entry_foot"][stop_r] == 1
    assert (t.clips["from"][stop_r], t.clips["to"][stop_r]) == (1, 0)
    assert t.clips["space"][stop_r] == 0.8
    start = t.clip_index("start_l90")
    assert t.clips["direction"][start] == 90 and t.clips["exit_foot"][start] == 1
    step = t.clip_index("step_f")
    assert t.clips["displacement"][step].tolist() == [0.55, 0.0]
    # Candidates of the walk: posttransfers sorted by space then duration then name.
    assert [t.clip_names[c] for c in t.candidates.row(1)] == [
        "stop_l", "stop_r", "turn_walk_180", "turn_walk_l90", "turn_walk_r90"]
    assert [t.clip_names[c] for c in t.failsafe_step.row(0)] == ["step_f"]
    assert t.derived["min_segment_m"] == 0.8 and t.derived["min_segment_clip"] == "stop_l"
    assert t.source_sha256 == __import__("hashlib").sha256(BASE.encode()).hexdigest()


@pytest.mark.parametrize("name", ["soldier", "civilian", "sentry"])
def test_bundled_tables_validate_against_their_schema(name):
    doc = json.loads(compile_file(ANIMSETS / f"{name}.yaml").tables.to_json_bytes())
    jsonschema.Draft7Validator(SCHEMA).validate(doc)
    assert doc["format_version"] == FORMAT_VERSION


@pytest.mark.parametrize("fmt", ["json", "npz"])
def test_compiling_twice_gives_identical_bytes_and_round_trips(fmt):
    a = compile_file(ANIMSETS / "soldier.yaml").tables
    b = compile_file(ANIMSETS / "soldier.yaml").tables
    assert a.to_bytes(fmt) == b.to_bytes(fmt)
    loaded = tables_from_npz(a.to_bytes(fmt)) if fmt == "npz" else tables_from_json(a.to_bytes(fmt))
    assert loaded.to_json_bytes() == a.to_json_bytes()
    assert loaded.clips["space"].dtype == np.float64 and loaded.clips["kind"].dtype == np.int8


def test_routes_go_through_a_stance_change_when_there_is_no_direct_clip():
    t = compile_file(ANIMSETS / "soldier.yaml").tables
    crouch, run_ = t.state_index("stance:crouch"), t.state_index("transfer:run")
    assert [t.clip_names[c] for c in t.route(crouch, run_)] == ["crouch_to_stand", "stand_start_run_f"]
    assert t.route_cost["time"][crouch, run_] == pytest.approx(0.7 + 0.9)
    assert t.route(crouch, crouch) == []


def test_routes_by_time_and_by_space_can_differ():
    edges = [(0, 1, 1.0, 0), (1, 2, 1.0, 1), (0, 2, 5.0, 2)]
    cost, nxt = all_pairs_routes(3, edges)
    assert cost[0, 2] == 2.0 and nxt[0, 2] == 0
    cost2, nxt2 = all_pairs_routes(3, [(0, 1, 3.0, 0), (1, 2, 3.0, 1), (0, 2, 5.0, 2)])
    assert cost2[0, 2] == 5.0 and nxt2[0, 2] == 2
    assert np.isinf(cost[2, 0]) and nxt[2, 0] == -1


def test_missing_route_is_a_lookup_error():
    from toolkit.compile.tables import Csr, Tables

    cost, nxt = all_pairs_routes(2, [(0, 1, 1.0, 0)])
    t = Tables(animset="x", source_file="x", source_sha256="0" * 64, tool_version="0", state_names=["a", "b"],
               clip_names=["c"], states={}, clips={"to": np.array([1])}, flags=[None, None], default_state=0,
               candidates=Csr.from_rows([[], []]), then=Csr.from_rows([[]]), failsafe_turn=Csr.from_rows([[], []]),
               failsafe_step=Csr.from_rows([[], []]), route_next={"time": nxt}, route_cost={"time": cost}, derived={})
    assert t.route(0, 1) == [0]
    with pytest.raises(LookupError):
        t.route(1, 0)


@pytest.mark.parametrize("name", ["soldier", "civilian", "sentry"])
@pytest.mark.parametrize("metric, weight", [("time", "duration"), ("space", "space")])
def test_route_costs_match_networkx_for_every_pair(name, metric, weight):
    from toolkit.animset.graph import state_graph
    from toolkit.validate import validate_file

    animset = validate_file(ANIMSETS / f"{name}.yaml").animset
    t = compile_file(ANIMSETS / f"{name}.yaml").tables
    graph = state_graph(animset)
    finals = {p.clip for tr in animset.transfers.values() for p in tr.posts if not p.final}
    graph.remove_edges_from([(u, v, k) for u, v, k in graph.edges(keys=True) if k in finals])
    lengths = dict(nx.all_pairs_dijkstra_path_length(graph, weight=weight))
    for i, a in enumerate(animset.states()):
        for j, b in enumerate(animset.states()):
            expected = lengths[a].get(b, np.inf)
            assert t.route_cost[metric][i, j] == pytest.approx(expected)
            if np.isfinite(expected) and i != j:
                steps = t.route(i, j, metric)
                assert sum(float(t.clips[weight][c]) for c in steps) == pytest.approx(expected)


def test_sets_with_errors_do_not_compile(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(edit(BASE, ("    idle: [idle]", "    idle: [idel]")))
    with pytest.raises(FindingsError) as info:
        compile_file(path)
    assert [f.rule for f in info.value.findings if f.severity.value == "error"] == ["R001"]


def test_loader_refuses_other_versions_and_other_files(tmp_path):
    good = json.loads(compile_file(ANIMSETS / "sentry.yaml").tables.to_json_bytes())
    good["format_version"] = 99
    path = tmp_path / "t.json"
    path.write_text(json.dumps(good))
    with pytest.raises(InputError, match="format version 99, this locomo reads version 2"):
        load_tables(path)
    path.write_text('{"hello": 1}')
    with pytest.raises(InputError, match="not a locomo tables file"):
        load_tables(path)
    path.write_bytes(b"PK\x03\x04garbage")
    with pytest.raises(InputError, match="not an npz tables file"):
        load_tables(path)
    with pytest.raises(InputError, match="no such tables file"):
        load_tables(tmp_path / "nope.json")


def test_loading_tables_imports_neither_yaml_nor_the_validator(tmp_path):
    out = tmp_path / "t.npz"
    tables = compile_file(ANIMSETS / "soldier.yaml").tables
    out.write_bytes(tables.to_npz_bytes())
    code = ("import sys; from toolkit.compile import load_tables; t = load_tables(sys.argv[1]); "
            "bad = [m for m in sys.modules if m == 'yaml' or m.startswith(('yaml.', 'toolkit.validate', "
            "'toolkit.animset', 'jsonschema'))]; print(len(t.clip_names), bad)")
    done = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"{len(tables.clip_names)} []"


# -- CLI -------------------------------------------------------------------------------------


def test_cli_compile_writes_json_then_check_passes_and_fails_after_a_change(base_file):
    result = run("compile", "base.yaml", "-o", "t.json")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("wrote t.json: 2 states, 17 clips")
    first = Path("t.json").read_bytes()
    assert run("compile", "base.yaml", "-o", "t.json").exit_code == 0
    assert Path("t.json").read_bytes() == first
    assert run("compile", "--check", "base.yaml", "t.json").exit_code == 0
    base_file.write_text(edit(BASE, ("space: 0.65}", "space: 0.7}")))
    stale = run("compile", "--check", "base.yaml", "t.json")
    assert stale.exit_code == 1
    assert "t.json: stale; recompile with `locomo compile base.yaml -o t.json`" in stale.stdout
    assert Path("t.json").read_bytes() == first  # --check writes nothing


def test_cli_check_of_a_missing_file_exits_1(base_file):
    result = run("compile", "--check", "base.yaml", "none.json")
    assert result.exit_code == 1 and "none.json: missing" in result.stdout


def test_cli_npz_by_suffix_and_by_option(base_file):
    assert run("compile", "base.yaml", "-o", "t.npz").exit_code == 0
    assert Path("t.npz").read_bytes()[:4] == b"PK\x03\x04"
    assert run("compile", "base.yaml", "--format", "npz", "-o", "u.bin").exit_code == 0
    assert Path("u.bin").read_bytes() == Path("t.npz").read_bytes()
    assert run("compile", "--check", "base.yaml", "t.npz").exit_code == 0
    assert load_tables("t.npz").state_names == ["stand", "walk"]


def test_cli_default_output_name(base_file):
    assert run("compile", "base.yaml").exit_code == 0
    assert Path("base.tables.json").is_file()


def test_cli_compile_of_a_set_with_errors_exits_1_with_findings(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("bad.yaml").write_text(edit(BASE, ("    idle: [idle]", "    idle: [idel]")))
    result = run("compile", "bad.yaml", "-o", "t.json")
    assert result.exit_code == 1
    assert "bad.yaml:6:12: error R001" in result.stdout
    assert not Path("t.json").exists()


def test_cli_compile_missing_input_exits_2(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("compile", "nope.yaml")
    assert result.exit_code == 2 and "nope.yaml: no such file" in result.output


def test_interrupted_compile_leaves_the_previous_file_intact(base_file, monkeypatch):
    assert run("compile", "base.yaml", "-o", "t.json").exit_code == 0
    before = Path("t.json").read_bytes()
    base_file.write_text(edit(BASE, ("space: 0.65}", "space: 0.7}")))

    def crash(_fd):
        raise KeyboardInterrupt  # as if the user pressed Ctrl-C while the bytes were written

    monkeypatch.setattr(os, "fsync", crash)
    result = run("compile", "base.yaml", "-o", "t.json")
    assert result.exit_code == 130
    assert Path("t.json").read_bytes() == before
    assert [p.name for p in Path(".").iterdir() if p.name.endswith(".tmp")] == []


# -- implausible figures in tables: V001's ranges, applied on load (review2 #6) ---------------------------

def _tables_doc() -> dict:
    from toolkit.compile.compiler import compile_animset
    from toolkit.validate import validate_text as vt

    return json.loads(compile_animset(vt(BASE, "base.yaml").animset, BASE.encode(), "base.yaml").to_json_bytes())


def _gait(doc: dict) -> int:
    return next(i for i, (k, t) in enumerate(zip(doc["states"]["kind"], doc["states"]["transfer_kind"], strict=True))
                if k != 0 and t == 0)


@pytest.mark.parametrize("column, value, message", [
    ("speed", 1e-300, "states.speed row {gait} is 1e-300 m/s: implausible for a transfer's speed; "
                      "a character's figures lie between 0.05 and 20 m/s"),
    ("duration", 1e-300, "clips.duration row 0 is 1e-300 s: implausible for a clip's duration"),
    ("duration", 1e300, "clips.duration row 0 is 1e+300 s: implausible for a clip's duration"),
])
def test_tables_with_implausible_figures_are_refused_as_damaged(tmp_path, column, value, message):
    doc = _tables_doc()
    gait = _gait(doc)
    group = "states" if column == "speed" else "clips"
    doc[group][column][gait if group == "states" else 0] = value
    path = tmp_path / "t.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError) as err:
        load_tables(path)
    assert str(err.value).startswith(f"{path}: damaged tables file: {message.format(gait=gait)}")
    result = run("plan", str(path))
    assert result.exit_code == 2 and "damaged tables file" in result.output


def test_tables_with_a_clip_name_twice_are_refused(tmp_path):
    doc = _tables_doc()
    doc["clip_names"][1] = doc["clip_names"][0]
    path = tmp_path / "t.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=f"damaged tables file: clip_names name '{doc['clip_names'][0]}' twice"):
        load_tables(path)


def test_a_5000_digit_integer_in_tables_is_a_clear_error_not_an_internal_one(tmp_path):
    text = json.dumps(_tables_doc()).replace('"default_state": ', '"default_state": ' + "9" * 5000 + "0 * ", 1)
    text = text.replace("0 * ", "", 1)
    path = tmp_path / "t.json"
    path.write_text(text)
    result = run("plan", str(path))
    assert result.exit_code == 2 and "internal error" not in result.output
    assert "has more than 18 digits" in result.output


def test_v001_and_the_tables_check_read_one_table_of_ranges():
    """Each range the tables check applies is one of V001's (the same object's bounds, not a copy)."""
    from toolkit import plausible
    from toolkit.compile.check import TABLE_RANGES
    from toolkit.validate.rules.plausible import RANGES

    shared = {(r.low, r.high, r.unit, r.what) for r in vars(plausible).values() if isinstance(r, plausible.Plausible)}
    used = {(low, high, unit, what) for _w, low, high, _z, unit, what in RANGES}
    assert used == shared
    assert {(r.low, r.high, r.unit, r.what) for _g, _k, r, _z in TABLE_RANGES} <= used


# -- a set's sources and configuration are inputs: never overwritten by -o (review2 #2) ------------------

@pytest.mark.parametrize("command", ["compile", "validate"])
@pytest.mark.parametrize("target", ["walk.bvh", "pyproject.toml"])
def test_output_onto_a_clip_source_or_the_config_is_refused(tmp_path, monkeypatch, command, target):
    import shutil

    shutil.copy(ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh", tmp_path / "walk.bvh")
    (tmp_path / "pyproject.toml").write_text("[tool.locomo]\ndisable = [\"M001\", \"M004\"]\n")
    (tmp_path / "s.yaml").write_text(edit(BASE, ("  walk_loop: {duration: 2.3, loop: true}",
                                                 "  walk_loop: {duration: 2.3, loop: true, source: walk.bvh}")))
    monkeypatch.chdir(tmp_path)
    before = (tmp_path / target).read_bytes()
    result = run(command, "s.yaml", "-o", target)
    assert result.exit_code == 2, result.output
    assert "internal error" not in result.output
    assert (tmp_path / target).read_bytes() == before
