"""The command line is thin: the decisions it used to make are library functions, called here directly.

Each test pins one decision where it now lives (option checks, documents, the trace, staleness), with
exact values; the CLI tests elsewhere pin that the commands still behave the same.
"""

from __future__ import annotations

import pytest

from toolkit.errors import OptionError, UsageError

# -- option checks live in the functions that take the values ------------------------------------

def test_option_error_names_parameters_and_each_caller_spells_them():
    exc = OptionError("give {budget_ms} or {budget_units} (one of them)", "budget_ms", "budget_units")
    assert str(exc) == "give budget_ms or budget_units (one of them)"
    assert exc.spelled(lambda n: "--" + n.replace("_", "-")) == "give --budget-ms or --budget-units (one of them)"
    assert isinstance(exc, UsageError) and isinstance(exc, ValueError) and exc.exit_code == 2


@pytest.mark.parametrize("dt", [0.0, 1e-300, 9.9e-5, 0.51, float("nan"), float("inf"), -1.0])
def test_a_frame_time_outside_the_documented_range_is_refused(dt):
    from toolkit.execution.executor import check_dt

    with pytest.raises(OptionError, match=r"^dt must be in \[0.0001, 0.5\] seconds"):
        check_dt(dt)


@pytest.mark.parametrize("dt", [1e-4, 1 / 60, 0.5])
def test_a_frame_time_inside_the_range_is_taken(dt):
    from toolkit.execution.executor import check_dt

    check_dt(dt)


@pytest.mark.parametrize("executor", ["Executor", "BatchExecutor"])
def test_both_executors_refuse_a_tiny_dt_before_playing(executor):
    import toolkit.execution.batch
    import toolkit.execution.executor
    from toolkit.compile.compiler import compile_file
    from toolkit.resources import DEFAULT_ANIMSET, bundled_animset

    tables = compile_file(bundled_animset(DEFAULT_ANIMSET)).tables
    module = toolkit.execution.batch if executor == "BatchExecutor" else toolkit.execution.executor
    for dt in (1e-300, float("nan"), 0.51):
        with pytest.raises(OptionError, match=r"^dt must be in \[0.0001, 0.5\] seconds"):
            getattr(module, executor)(tables, dt=dt)


@pytest.mark.parametrize("args, message", [
    ((0, 10, 1.0, None, "batch"), "agents must be between 1 and 100000"),
    ((1, 0, 1.0, None, "batch"), "frames must be between 1 and 1,000,000"),
    ((1, 1_000_001, 1.0, None, "batch"), "frames must be between 1 and 1,000,000"),
    ((1, 10, None, None, "batch"), "give budget_ms or budget_units (one of them)"),
    ((1, 10, 1.0, 2.0, "batch"), "give budget_ms or budget_units (one of them)"),
    ((1, 10, None, -2.0, "batch"), "the budget must be positive"),
    ((1, 10, 1.0, None, "magic"), "stacks must be one of batch, sequential, adaptive, not 'magic'"),
])
def test_a_crowd_that_cannot_run_is_refused_with_its_parameter_named(args, message):
    from toolkit.runtime.crowd import check_crowd

    with pytest.raises(OptionError) as caught:
        check_crowd(*args)
    assert str(caught.value) == message


def test_a_crowd_refuses_a_frame_time_outside_the_range_before_running():
    from conftest import ROOT
    from toolkit.navigation import load_grid_map
    from toolkit.runtime import run_crowd

    arena = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
    with pytest.raises(OptionError, match="dt must be in"):
        run_crowd(_soldier(), arena, agents=1, frames=1, budget_units=1, dt=1e-300)


def test_cli_simulate_with_a_tiny_dt_stops_at_once_with_the_range():
    from typer.testing import CliRunner

    from cli import app

    result = CliRunner().invoke(app, ["simulate", "--dt", "1e-300"])
    assert result.exit_code == 2
    assert result.output.strip() == "locomo: --dt must be in [0.0001, 0.5] seconds, not 1e-300"


# -- compile: the output's name, the format of a file, staleness ---------------------------------

def _soldier():  # type: ignore[no-untyped-def]
    from toolkit.compile.compiler import load_or_compile

    return load_or_compile(None)


def test_a_format_the_output_name_contradicts_is_refused_and_others_are_taken():
    from toolkit.compile.output import check_output_name

    with pytest.raises(OptionError) as caught:
        check_output_name("out/x.JSON", "npz")
    assert caught.value.spelled(lambda n: "--" + n) == ("--format npz and the output name out/x.JSON disagree; "
                                                        "name it out/x.npz, or leave --format out")
    for out, fmt in (("x.json", "json"), ("x.tables", "npz"), ("x.npz", None), (None, "npz")):
        check_output_name(out, fmt)


def test_the_format_of_tables_is_read_from_their_bytes():
    from toolkit.compile.output import sniff_format

    tables = _soldier()
    assert sniff_format(tables.to_bytes("npz")) == "npz"
    assert sniff_format(tables.to_bytes("json")) == "json"
    assert sniff_format(b"") == "json"


def test_freshness_of_a_compiled_file(tmp_path):
    from toolkit.compile.output import Freshness, freshness

    tables = _soldier()
    assert freshness(tables, tmp_path / "none.json") is Freshness.MISSING
    npz_named_json = tmp_path / "t.json"  # the bytes decide the format, not the name
    npz_named_json.write_bytes(tables.to_bytes("npz"))
    assert freshness(tables, npz_named_json) is Freshness.CURRENT
    assert freshness(tables, npz_named_json, "json") is Freshness.STALE
    changed = tmp_path / "changed.json"
    changed.write_bytes(tables.to_bytes("json").replace(b'"soldier"', b'"soldier2"', 1))
    assert freshness(tables, changed) is Freshness.STALE


def test_tables_come_from_yaml_compiled_in_memory_or_from_a_tables_file(tmp_path):
    from conftest import ANIMSETS
    from toolkit.compile.compiler import load_or_compile

    tables = load_or_compile(ANIMSETS / "soldier.yaml")
    assert tables.animset == "soldier" and load_or_compile(None).to_bytes("json") == tables.to_bytes("json")
    compiled = tmp_path / "SOLDIER.YML.npz"
    compiled.write_bytes(tables.to_bytes("npz"))
    assert load_or_compile(compiled).to_bytes("json") == tables.to_bytes("json")


# -- findings are printed in one format; the diagram says which it marks -------------------------

def test_a_finding_prints_as_file_line_col_severity_rule_message():
    from toolkit.findings import Finding, Severity

    assert Finding("R001", Severity.ERROR, "unknown clip 'x'", "a.yaml", 3, 7).text() == \
        "a.yaml:3:7: error R001 unknown clip 'x'"


def test_the_diagram_marks_unreachable_traps_and_missing_failsafes_only():
    from toolkit.diagram import highlighted
    from toolkit.findings import Finding, Severity

    found = [Finding(rule, Severity.WARNING, "m") for rule in ("R001", "G001", "F002", "G002", "F001", "G003")]
    assert [f.rule for f in highlighted(found)] == ["G001", "F002", "G002", "F001"]


# -- the JSON documents and the trace, built by the library ----------------------------------------

def _courtyard_run():  # type: ignore[no-untyped-def]
    from toolkit.execution import simulate
    from toolkit.navigation import segment_walkable
    from toolkit.navigation.request import route
    from toolkit.planning import plan_path

    tables = _soldier()
    result, where = route(tables, None, None, None, None)
    path = result.path
    plan = plan_path(tables, path.points, path.flags)
    sim = simulate(tables, plan, path.points, path.flags, walkable=lambda p, q: segment_walkable(result.level, p, q))
    return tables, result, where, plan, sim


def test_route_defaults_to_the_bundled_courtyard_between_its_default_ends():
    from toolkit.resources import DEFAULT_FROM, DEFAULT_TO

    _tables, result, where, _plan, _sim = _courtyard_run()
    assert where == "courtyard.obj"
    first, last = result.level.to_level(result.path.points[0]), result.level.to_level(result.path.points[-1])
    assert [round(v, 6) for v in first] == [float(v) for v in DEFAULT_FROM]
    assert [round(v, 6) for v in last] == [float(v) for v in DEFAULT_TO]


@pytest.mark.parametrize("kwargs, message", [
    ({"level_file": "x.obj", "path_file": "p.json"}, "give either path or level, not both"),
    ({"level_file": "x.obj", "start": [1.0, 2.0]}, "give from X,Y[,Z] and to X,Y[,Z] with level"),
])
def test_a_route_with_conflicting_or_missing_ends_is_refused(kwargs, message):
    from pathlib import Path

    from toolkit.navigation.request import route

    args = {"level_file": None, "start": None, "goal": None, "path_file": None} | kwargs
    args = {k: Path(v) if k.endswith("_file") and v else v for k, v in args.items()}
    with pytest.raises(OptionError) as caught:
        route(_soldier(), **args)
    assert str(caught.value) == message


def test_search_settings_default_radius_and_extents_in_level_axes():
    import dataclasses

    from conftest import ROOT
    from toolkit.navigation import load_grid_map, load_obj
    from toolkit.navigation.request import search_settings
    from toolkit.resources import DEFAULT_LEVEL, bundled_level

    tables = _soldier()
    navmesh = load_obj(bundled_level(DEFAULT_LEVEL))
    radius, box = search_settings(navmesh, tables, None, "1,2,3")
    assert radius == 0.0 and (box.x, box.y, box.up) == (1.0, 3.0, 2.0)  # Y up: the level's Y is the height
    grid = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map", cell_size=0.5)
    radius, box = search_settings(grid, tables, None, "1,2,3")
    # the soldier keeps settings.character_radius_m's default, 0.3 m
    assert radius == 0.3 and (box.x, box.y, box.up) == (0.5, 1.0, 1.5)
    wide = dataclasses.replace(tables, derived={**tables.derived, "character_radius_m": 0.3})
    assert search_settings(grid, wide, None, None) == (0.3, None)  # grid maps keep the set's radius
    assert search_settings(navmesh, wide, None, None) == (0.0, None)  # navmeshes were eroded when baked
    for radius, extents, message in ((-1.0, None, "radius must be a finite number >= 0, not -1"),
                                     (None, "1,2", "extents must be X,Y,Z (three numbers), not '1,2'"),
                                     (None, "1,nan,2", "extents must be finite numbers >= 0, not '1,nan,2'")):
        with pytest.raises(OptionError) as caught:
            search_settings(navmesh, tables, radius, extents)
        assert str(caught.value) == message


def test_plan_document_is_in_level_units_with_every_action():
    from toolkit.documents import Layout, dumps, plan_doc

    tables, result, _where, plan, _sim = _courtyard_run()
    doc = plan_doc(tables, result, plan)
    assert list(doc) == ["animset", "path", "actions", "warnings", "duration"]
    assert doc["animset"] == "soldier" and doc["duration"] == round(plan.duration, 4)
    assert doc["path"]["points"][0] == [2.0, 2.0] and doc["path"]["points"][-1] == [28.0, 18.0]
    assert len(doc["actions"]) == len(plan.actions)
    first = plan.actions[0].as_dict() | {"start": [round(v, 4) for v in plan.actions[0].start],
                                         "end": [round(v, 4) for v in plan.actions[0].end]}
    assert doc["actions"][0] == first
    text = dumps(doc, Layout.KEY_PER_LINE)
    assert text.startswith('{\n "animset": "soldier",\n "path": {"points": [[2.0, 2.0], ') and text.endswith("\n}")
    assert len(text.splitlines()) == 2 + len(doc)


def test_simulation_and_crowd_documents():
    import json

    from toolkit.documents import Layout, crowd_doc, dumps, simulation_doc

    _tables, _result, _where, _plan, sim = _courtyard_run()
    doc = simulation_doc(sim)
    assert doc == {"metrics": sim.metrics, "actions": [a.as_dict() for a in sim.actions], "events": sim.events}
    assert dumps(doc, Layout.INDENTED) == json.dumps(doc, indent=1)
    assert crowd_doc({"arrivals": 3}) == {"metrics": {"arrivals": 3}}


def test_path_answers_one_per_query_with_errors_in_place():
    import json

    from toolkit.documents import Layout, dumps, path_doc, queries_doc
    from toolkit.navigation import ProcessOptions, load_obj, path_on_level
    from toolkit.resources import DEFAULT_LEVEL, bundled_level

    tables = _soldier()
    options = ProcessOptions.from_tables(tables)
    level_file = bundled_level(DEFAULT_LEVEL)
    doc = queries_doc(level_file, [([2, 0, 2], [28, 0, 18]), ([2, 0, 2], [900, 0, 900])], tables, options)
    one = path_doc(path_on_level(load_obj(level_file), [2, 0, 2], [28, 0, 18], options), options)
    assert doc["results"][0] == one and list(doc["results"][1]) == ["error"]
    assert one["points"][0] == [2.0, 0.0, 2.0] and one["points"][-1] == [28.0, 0.0, 18.0]
    assert one["min_segment_m"] == options.min_segment and one["radius_m"] == 0.0
    lines = dumps(doc, Layout.RESULT_PER_LINE).splitlines()
    assert lines[0] == '{"results": [' and lines[-1] == "]}" and json.loads(lines[1].rstrip(",")) == one


def test_queries_file_is_read_or_refused_at_its_place(tmp_path):
    from toolkit.errors import InputError
    from toolkit.navigation.request import read_queries

    good = tmp_path / "q.json"
    good.write_text('[{"from": [1, 2], "to": [3, 4, 5]}]')
    assert read_queries(good) == [([1.0, 2.0], [3.0, 4.0, 5.0])]
    for text, message in (('[{"from": [1, 2], "to": [true, 4]}]', r"query 0: 'to' must be \[x, y\] or \[x, y, z\]"),
                          ("[1,\n 2", ":2:3: invalid JSON"), ('{"from": 1}', "a queries file is a JSON list")):
        good.write_text(text)
        with pytest.raises(InputError, match=message):
            read_queries(good)


def test_trace_has_a_row_a_frame_in_level_units():
    from toolkit.execution.trace import TRACE_COLUMNS, trace_csv

    _tables, _result, _where, _plan, sim = _courtyard_run()
    rows = trace_csv(sim.frames, scale=2.0).splitlines()
    assert rows[0] == ",".join(TRACE_COLUMNS) and len(rows) == 1 + len(sim.frames)
    f = sim.frames[1]
    assert rows[2] == (f"{f.t:.4f},{f.clip},{f.kind},{f.x / 2:.4f},{f.y / 2:.4f},{f.heading:.3f},"
                       f"{f.speed_scale:.4f},{f.playback_rate:.4f},{int(f.left)},{int(f.right)},"
                       + ("" if f.phase is None else f"{f.phase:.6f}"))


# -- measure: which files, and one unreadable file among many ------------------------------------

def test_clip_files_are_each_folders_bvh_files_then_files_as_given(tmp_path):
    from toolkit.mocap.scaffold import clip_files

    (tmp_path / "set" / "b").mkdir(parents=True)
    for name in ("set/b/2.BVH", "set/1.bvh", "set/notes.txt", "loose.bvh"):
        (tmp_path / name).write_text("x")
    assert clip_files([tmp_path / "loose.bvh", tmp_path / "set"]) == [
        tmp_path / "loose.bvh", tmp_path / "set" / "1.bvh", tmp_path / "set" / "b" / "2.BVH"]
    with pytest.raises(UsageError, match="nothing.bvh: no such file or folder"):
        clip_files([tmp_path / "nothing.bvh"])


def test_an_unreadable_clip_among_several_is_returned_and_alone_is_raised(tmp_path):
    from conftest import ROOT
    from toolkit.mocap import BvhError
    from toolkit.mocap.measure import measure_files

    good = ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh"
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nnot a skeleton\n")
    results, errors = measure_files([bad, good])
    assert [r.file for r in results] == [str(good)] and len(errors) == 1 and isinstance(errors[0], BvhError)
    with pytest.raises(BvhError):
        measure_files([bad])
