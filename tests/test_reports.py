"""Output formats: golden files for each, SARIF checked against the SARIF 2.1.0 schema."""

from __future__ import annotations

import json
import os
from pathlib import Path
from xml.etree import ElementTree as ET

import jsonschema
import pytest
from typer.testing import CliRunner

from cli import app
from conftest import BASE, edit

GOLDEN = Path(__file__).parent / "golden"
DATA = Path(__file__).parent / "data"
UPDATE = os.environ.get("LOCOMO_UPDATE_GOLDEN") == "1"

# One error (unknown clip), one warning (no stop on the right foot), two infos.
SAMPLE = edit(BASE, ("    idle: [idle]", "    idle: [idel]"),
              ("      - {clip: stop_r, to: {stance: stand}, space: 0.8, entry_foot: right}\n", ""),
              ("  stop_r: {duration: 0.9}\n", ""), ("  idle: {duration: 5.0, loop: true}\n", ""))


@pytest.fixture
def sample_dir(tmp_path, monkeypatch):
    (tmp_path / "set.yaml").write_text(SAMPLE)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run(*args: str, env: dict[str, str] | None = None):
    return CliRunner().invoke(app, list(args), env=env)


@pytest.mark.parametrize("fmt, suffix", [("text", "txt"), ("json", "json"), ("github", "github"),
                                         ("sarif", "sarif"), ("junit", "xml")])
def test_format_matches_golden(sample_dir, fmt, suffix):
    result = run("validate", "set.yaml", "--format", fmt)
    assert result.exit_code == 1, result.output
    golden = GOLDEN / f"report.{suffix}"
    if UPDATE:
        golden.write_text(result.stdout)
    assert result.stdout == golden.read_text()


def test_text_lines_read_file_line_col_severity_rule_message(sample_dir):
    lines = run("validate", "set.yaml").stdout.splitlines()
    assert lines[0] == ("set.yaml:6:12: error R001 clip 'idel' is not defined under clips:; add it "
                        "there with its duration")
    assert lines[-1] == "1 file checked: 1 error(s), 1 warning(s), 2 info(s)"


def test_json_shape(sample_dir):
    doc = json.loads(run("validate", "set.yaml", "-f", "json").stdout)
    assert doc["files"] == ["set.yaml"]
    assert doc["summary"] == {"files": 1, "errors": 1, "warnings": 1, "infos": 2}
    first = doc["findings"][0]
    assert first == {"file": "set.yaml", "line": 6, "column": 12, "rule": "R001",
                     "severity": "error", "message": first["message"]}
    assert all(f["line"] >= 1 and f["column"] >= 1 for f in doc["findings"])


def test_sarif_validates_against_the_sarif_schema(sample_dir):
    doc = json.loads(run("validate", "set.yaml", "-f", "sarif").stdout)
    schema = json.loads((DATA / "sarif-schema-2.1.0.json").read_text())
    jsonschema.Draft4Validator(schema).validate(doc)
    results = doc["runs"][0]["results"]
    assert [r["ruleId"] for r in results][:2] == ["R001", "D002"]
    region = results[0]["locations"][0]["physicalLocation"]["region"]
    assert region == {"startLine": 6, "startColumn": 12}
    rules = doc["runs"][0]["tool"]["driver"]["rules"]
    assert rules[results[0]["ruleIndex"]]["id"] == "R001"


def test_github_annotations(sample_dir):
    out = run("validate", "set.yaml", "-f", "github").stdout.splitlines()
    assert out[0].startswith("::error file=set.yaml,line=6,col=12,title=R001::clip 'idel'")
    assert any(line.startswith("::warning file=set.yaml,") and "title=C003" in line for line in out)
    assert any(line.startswith("::notice ") for line in out)


def test_junit_counts_failures(sample_dir):
    root = ET.fromstring(run("validate", "set.yaml", "-f", "junit").stdout)
    assert root.tag == "testsuites"
    assert root.get("failures") == "1"
    (suite,) = root
    assert suite.get("name") == "set.yaml"
    failures = suite.findall("testcase/failure")
    assert [f.get("type") for f in failures] == ["R001"]


def test_clean_file_is_one_passing_junit_case(tmp_path, monkeypatch):
    (tmp_path / "ok.yaml").write_text(BASE)
    monkeypatch.chdir(tmp_path)
    result = run("validate", "ok.yaml", "-f", "junit")
    assert result.exit_code == 0
    root = ET.fromstring(result.stdout)
    assert root.get("tests") == "1" and root.get("failures") == "0"
