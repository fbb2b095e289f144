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


def test_the_executor_refuses_a_tiny_dt_before_playing():
    from toolkit.compile.compiler import compile_file
    from toolkit.execution import Executor
    from toolkit.resources import DEFAULT_ANIMSET, bundled_animset

    tables = compile_file(bundled_animset(DEFAULT_ANIMSET)).tables
    with pytest.raises(OptionError, match="dt must be in"):
        Executor(tables, dt=1e-300)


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
