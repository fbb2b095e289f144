"""The schema editors complete against, the bundled files, and a non-editable install."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import zipfile

import jsonschema
import pytest

from conftest import ANIMSETS, BROKEN, ROOT
from toolkit.animset.yamlload import load_file

SCHEMA = ROOT / "schemas" / "animset.schema.json"


def _walk(node, root, where="#"):
    """Yield (where, property schema) for every property the schema declares."""
    if isinstance(node, dict):
        for name, prop in node.get("properties", {}).items():
            yield f"{where}/properties/{name}", prop
        for key, value in node.items():
            if isinstance(value, (dict, list)):
                yield from _walk(value, root, f"{where}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _walk(value, root, f"{where}/{i}")


def _described(prop, root) -> bool:
    seen = 0
    while True:
        if prop.get("description"):
            return True
        if "$ref" not in prop or seen > 5:
            return False
        target = root
        for part in prop["$ref"].lstrip("#/").split("/"):
            target = target[part]
        prop, seen = target, seen + 1


def test_schema_is_valid_draft_07():
    schema = json.loads(SCHEMA.read_text())
    assert schema["$schema"] == "http://json-schema.org/draft-07/schema#"
    jsonschema.Draft7Validator.check_schema(schema)


def test_every_property_has_a_description():
    schema = json.loads(SCHEMA.read_text())
    missing = [where for where, prop in _walk(schema, schema)
               if where.split("/")[-3:-1] != ["if", "properties"] and not _described(prop, schema)]
    assert missing == []


def test_schema_has_defaults_and_enums():
    text = SCHEMA.read_text()
    assert text.count('"default"') >= 15
    schema = json.loads(text)
    assert schema["definitions"]["foot"]["enum"] == ["left", "right"]
    assert schema["definitions"]["transfer"]["properties"]["kind"]["enum"] == ["gait", "traversal"]


@pytest.mark.parametrize("path", sorted(ANIMSETS.glob("*.yaml")) + sorted(BROKEN.glob("*.yaml")),
                         ids=lambda p: p.name)
def test_every_set_names_the_schema_in_its_modeline(path):
    first = path.read_text().splitlines()[0]
    match = re.fullmatch(r"# yaml-language-server: \$schema=(\S+)", first)
    assert match, first
    assert (path.parent / match.group(1)).resolve() == SCHEMA.resolve()


@pytest.mark.parametrize("path", sorted(ANIMSETS.glob("*.yaml")), ids=lambda p: p.name)
def test_bundled_sets_pass_the_plain_schema(path):
    doc = load_file(str(path))
    jsonschema.Draft7Validator(json.loads(SCHEMA.read_text())).validate(doc.data)


def test_soldier_has_what_the_default_set_promises():
    from toolkit.validate import validate_file

    a = validate_file(ANIMSETS / "soldier.yaml").animset
    assert a is not None
    assert set(a.stances) == {"stand", "crouch"}
    assert {"walk", "run", "crouch_walk"} <= set(a.transfers)
    run_starts = sorted(s.direction for s in a.stances["stand"].starts if s.transfer == "run")
    assert run_starts == [-135, -90, -45, 0, 45, 90, 135, 180]
    stops = {p.entry_foot for p in a.transfers["run"].posts if p.to.kind == "stance"}
    assert stops == {"left", "right"}
    turns = sorted(abs(p.turn) for p in a.transfers["run"].posts if p.to.name == "run")
    assert {45, 90, 135, 180} <= set(turns)
    assert any(not p.final for t in a.transfers.values() for p in t.posts)
    assert any(t.kind == "traversal" and t.flag == "jump" for t in a.transfers.values())
    assert a.stances["crouch"].changes and a.stances["stand"].changes


def test_readme_test_command_is_what_ci_runs():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    command = re.search(r"<!-- test-command -->\n```(?:bash|sh)?\n(.+?)\n```", readme).group(1)
    assert command in ci


@pytest.mark.slow
def test_wheel_ships_schemas_and_sets_and_runs_from_elsewhere(tmp_path):
    """A non-editable build: the wheel holds the data and works from another folder."""
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path / "dist"), str(ROOT)], check=True,
                   capture_output=True)
    (wheel,) = (tmp_path / "dist").glob("locomo-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "cli.py" in names
    assert "toolkit/schemas/animset.schema.json" in names
    assert "toolkit/animsets/soldier.yaml" in names
    assert {"toolkit/view/assets/viewer.js", "toolkit/view/assets/viewer.css"} <= set(names)  # the plan page's viewer
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import toolkit, cli; "
            "assert toolkit.__file__.startswith(sys.argv[1]), toolkit.__file__; "
            "sys.argv = ['locomo', 'validate']; cli.main()")
    done = subprocess.run([sys.executable, "-c", code, str(site)], cwd=elsewhere,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "soldier.yaml" in done.stdout and "0 error(s)" in done.stdout
