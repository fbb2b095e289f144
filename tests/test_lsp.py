"""The language server, driven through a real client over stdio (``python cli.py lsp`` as a subprocess)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import BASE, BROKEN, ROOT, edit
from toolkit.lsp import analysis as an
from toolkit.lsp.client import StdioClient
from toolkit.validate import validate_paths, validate_text

SEVERITY = {"error": 1, "warning": 2, "info": 3}


@pytest.fixture(scope="module")
def client() -> Any:
    with StdioClient([sys.executable, str(ROOT / "cli.py"), "lsp"], cwd=ROOT) as c:
        c.initialize(ROOT)
        yield c


def _key(d: dict[str, Any]) -> tuple[int, int, str, int, str]:
    start = d["range"]["start"]
    return start["line"], start["character"], d["code"], d["severity"], d["message"]


def _apply(text: str, edits: list[dict[str, Any]]) -> str:
    lines = text.split("\n")
    for e in sorted(edits, key=lambda e: (e["range"]["start"]["line"], e["range"]["start"]["character"]),
                    reverse=True):
        s, t = e["range"]["start"], e["range"]["end"]
        assert s["line"] == t["line"]
        row = lines[s["line"]]
        lines[s["line"]] = row[:s["character"]] + e["newText"] + row[t["character"]:]
    return "\n".join(lines)


def test_diagnostics_are_the_validators_findings_for_every_broken_example_and_bundled_set(client: Any) -> None:
    files = sorted(BROKEN.glob("*.yaml")) + sorted((ROOT / "animsets").glob("*.yaml"))
    assert len(files) > 30
    for path in files:
        uri = path.resolve().as_uri()
        client.open(uri, path.read_text(encoding="utf-8"))
        got = sorted(_key(d) for d in client.diagnostics(uri))
        want = sorted((f.line - 1, f.column - 1, f.rule, SEVERITY[f.severity.value], f.message)
                      for f in validate_paths([path]).findings)  # its folder's locomo.toml applies
        assert got == want, path.name


def test_a_typo_typed_into_an_open_set_is_reported_at_its_line_and_goes_when_fixed(client: Any, tmp_path: Path) -> None:
    path = tmp_path / "typing.yaml"
    path.write_text(BASE)
    uri = path.as_uri()
    client.open(uri, BASE)
    assert [d["code"] for d in client.diagnostics(uri) if d["severity"] == 1] == []
    row = BASE.split("\n").index("    idle: [idle]")
    version = client.edit(uri, row, 11, row, 15, "idel")  # incremental: replace "idle" in the list
    found = [d for d in client.diagnostics(uri, version) if d["code"] == "R001"]
    assert [(d["range"]["start"], d["range"]["end"]) for d in found] == [
        ({"line": row, "character": 11}, {"line": row, "character": 15})]
    assert "did you mean 'idle'" in found[0]["message"]
    version = client.edit(uri, row, 11, row, 15, "idle")
    assert [d for d in client.diagnostics(uri, version) if d["code"] == "R001"] == []


def test_a_burst_of_changes_is_validated_once_and_the_last_version_is_what_is_published(
        client: Any, tmp_path: Path) -> None:
    path = tmp_path / "burst.yaml"
    uri = path.as_uri()
    client.open(uri, BASE)
    client.diagnostics(uri, 1)
    versions = [client.change(uri, BASE.replace("speed: 1.3", f"speed: 1.{i}")) for i in range(3, 23)]
    at, last = client.wait_diagnostics(uri, versions[-1])
    assert not [d for d in last if d["code"] == "Y001"]
    seen = []
    while not client.notifications.empty():
        seen.append(client.notifications.get_nowait()[1])
    published = [m["params"]["version"] for m in seen if m["params"].get("uri") == uri]
    assert published == []  # nothing stale arrives after the last version's diagnostics
    assert versions == list(range(2, 22))


def test_hover_on_a_clip_name_shows_its_entry_and_what_plays_it(client: Any, tmp_path: Path) -> None:
    path = tmp_path / "hover.yaml"
    uri = path.as_uri()
    client.open(uri, BASE)
    client.diagnostics(uri)
    row = next(i for i, t in enumerate(BASE.split("\n")) if "clip: stop_r," in t)
    col = BASE.split("\n")[row].index("stop_r") + 2
    result = client.at("textDocument/hover", uri, row, col)
    text = result["contents"]["value"]
    assert "**clip `stop_r`**" in text
    assert "stop_r: {duration: 0.9}" in text
    assert "{clip: stop_r, to: {stance: stand}, space: 0.8, entry_foot: right}" in text
    assert result["range"] == {"start": {"line": row, "character": col - 2},
                               "end": {"line": row, "character": col + 4}}
    assert client.at("textDocument/hover", uri, 0, 0) is None  # "format" is no clip


def test_hover_on_a_clip_with_a_source_shows_the_measured_figures(client: Any, tmp_path: Path) -> None:
    shutil.copy(ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh", tmp_path / "walk.bvh")
    text = edit(BASE, ("  walk_loop: {duration: 2.3, loop: true}",
                       "  walk_loop: {duration: 2.3, loop: true, source: walk.bvh}"))
    uri = (tmp_path / "measured.yaml").as_uri()
    client.open(uri, text)
    client.diagnostics(uri)
    row = text.split("\n").index("    loop: [walk_loop]")
    value = client.at("textDocument/hover", uri, row, 12)["contents"]["value"]
    assert value.startswith("**clip `walk_loop`** — loop of transfer `walk`")
    assert "Measured from `walk.bvh`:" in value
    assert " fps; does not loop\n- distance " in value and "m/s" in value


def test_go_to_definition_of_a_clip_lands_on_its_key_under_clips(client: Any, tmp_path: Path) -> None:
    uri = (tmp_path / "definition.yaml").as_uri()
    client.open(uri, BASE)
    client.diagnostics(uri)
    lines = BASE.split("\n")
    row = next(i for i, t in enumerate(lines) if "{clip: start_l90," in t)
    got = client.at("textDocument/definition", uri, row, lines[row].index("start_l90"))
    target = lines.index("  start_l90: {duration: 1.0}")
    assert got == {"uri": uri, "range": {"start": {"line": target, "character": 2},
                                         "end": {"line": target, "character": 11}}}
    assert client.at("textDocument/definition", uri, row, lines[row].index("walk")) is None  # a transfer


def test_quick_fix_applies_the_did_you_mean_and_the_finding_goes(client: Any) -> None:
    path = BROKEN / "unknown_clip.yaml"
    text = path.read_text(encoding="utf-8")
    uri = path.resolve().as_uri()
    client.open(uri, text)
    (r001,) = [d for d in client.diagnostics(uri) if d["code"] == "R001"]
    start = r001["range"]["start"]
    actions = client.code_actions(uri, start["line"], start["character"], start["line"], start["character"])
    (fix,) = [a for a in actions if a["diagnostics"][0]["code"] == "R001"]
    assert fix["title"] == "Change 'idel' to 'idle'" and fix["kind"] == "quickfix" and fix["isPreferred"]
    fixed = _apply(text, fix["edit"]["changes"][uri])
    assert "    idle: [idle]  # expect: R001" in fixed
    assert not [f for f in validate_text(fixed, str(path)).findings if f.rule == "R001"]


def test_quick_fix_quotes_a_yaml11_boolean_or_writes_the_flag(client: Any) -> None:
    path = BROKEN / "yaml11_boolean.yaml"
    text = path.read_text(encoding="utf-8")
    uri = path.resolve().as_uri()
    client.open(uri, text)
    (y003,) = [d for d in client.diagnostics(uri) if d["code"] == "Y003"]
    row = y003["range"]["start"]["line"]
    actions = client.code_actions(uri, row, 0, row, 10)
    titles = [a["title"] for a in actions]
    assert titles == ["Quote 'no' (a string to every YAML reader)", "Write 'false' (the flag YAML 1.1 readers see)"]
    quoted = _apply(text, actions[0]["edit"]["changes"][uri])
    assert "final: 'no'}" in quoted
    assert not [f for f in validate_text(quoted, str(path)).findings if f.rule == "Y003"]
    flag = _apply(text, actions[1]["edit"]["changes"][uri])
    assert "final: false}" in flag
    assert [f.rule for f in validate_text(flag, str(path)).findings if f.line == row + 1] == ["S001"]  # needs then


def test_quick_fix_corrects_a_misspelt_key_from_the_schema(client: Any, tmp_path: Path) -> None:
    text = edit(BASE, ("entry_foot: right}", "entry_fot: right}"))
    uri = (tmp_path / "key.yaml").as_uri()
    client.open(uri, text)
    (s001,) = [d for d in client.diagnostics(uri) if d["code"] == "S001" and "unknown key" in d["message"]]
    row = s001["range"]["start"]["line"]
    (fix,) = client.code_actions(uri, row, 0, row, 80)
    assert fix["title"] == "Change 'entry_fot' to 'entry_foot'"
    assert _apply(text, fix["edit"]["changes"][uri]) == BASE


def test_columns_are_utf16_code_units_past_characters_outside_the_bmp(client: Any, tmp_path: Path) -> None:
    text = edit(BASE, ("    idle: [idle]", '    idle: ["\U0001F600", 7]'))
    uri = (tmp_path / "wide.yaml").as_uri()
    client.open(uri, text)
    got = {d["message"].split(":")[0].split(" ")[0]: d["range"] for d in client.diagnostics(uri) if d["code"] == "S001"}
    assert got["stances.stand.idle.0"] == {"start": {"line": 5, "character": 11}, "end": {"line": 5, "character": 15}}
    # the number after the emoji: code point 16, UTF-16 unit 17 (the emoji is a surrogate pair)
    assert got["stances.stand.idle.1"] == {"start": {"line": 5, "character": 17}, "end": {"line": 5, "character": 18}}


# --- the analysis on its own ---------------------------------------------------------------------


def test_token_span_covers_quoted_plain_and_flow_scalars() -> None:
    lines = ("  - {clip: a, to: {stance: b}}  # x", "  key: value # c", "  'it''s': 2", "x: [a, b")
    assert an.token_span(lines, 1, 5) == an.Span(0, 4, 0, 30)
    assert an.token_span(lines, 2, 8) == an.Span(1, 7, 1, 12)
    assert an.token_span(lines, 3, 3) == an.Span(2, 2, 2, 9)
    assert an.token_span(lines, 4, 5) == an.Span(3, 4, 3, 5)


_REFERENCES = [("    idle: [idle]", "idle"), ("{clip: stop_l,", "stop_l"), ("{clip: start_l90,", "start_l90"),
               ("[turn_l90, turn_r90,", "turn_l90")]


@settings(max_examples=40, deadline=None)
@given(which=st.sampled_from(_REFERENCES), data=st.data())
def test_a_did_you_mean_fix_always_names_a_defined_clip(which: tuple[str, str], data: st.DataObject) -> None:
    """Whatever one-letter slip is made in a clip reference, the offered fix removes that R001."""
    context, name = which
    i = data.draw(st.integers(0, len(name) - 1))
    slip = data.draw(st.sampled_from(["drop", "swap", "double"]))
    typo = {"drop": name[:i] + name[i + 1:], "swap": name[:i] + "x" + name[i + 1:],
            "double": name[:i] + name[i] + name[i:]}[slip]
    if not typo or typo in {"idle", "walk", "stand"} or typo == name:
        return
    text = edit(BASE, (context, context.replace(name, typo, 1)))
    result = an.analyse(text, "typo.yaml")
    r001 = [f for f in result.findings if f.rule == "R001"]
    if not r001:  # the slip made another defined clip's name
        return
    (finding,) = r001
    offered = [fix for fix in an.fixes(result, an.finding_span(result, finding)) if fix.finding is finding]
    assert offered, f"no fix offered for {typo!r} (meant {name!r})"
    for fix in offered:
        lines = list(result.lines)
        (e,) = fix.edits
        row = lines[e.span.line]
        lines[e.span.line] = row[:e.span.column] + e.new_text + row[e.span.end_column:]
        after = an.analyse("\n".join(lines), "typo.yaml")
        assert not [f for f in after.findings if f.rule == "R001"]


def test_yaml_that_is_not_an_animation_set_gets_no_diagnostics(client: Any, tmp_path: Path) -> None:
    workflow = tmp_path / ".github" / "workflows" / "ci.yml"
    uri = workflow.as_uri()
    client.open(uri, "on: push\njobs: {}\n")
    assert client.diagnostics(uri, 1) == []
    assert client.at("textDocument/hover", uri, 0, 1) is None
    assert client.code_actions(uri, 0, 0, 0, 2) == []
    version = client.change(uri, "# yaml-language-server: $schema=animset.schema.json\non: push\n")
    assert "Y003" in {d["code"] for d in client.diagnostics(uri, version)}  # declared a set: checked


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_any_half_typed_text_gives_findings_hover_definition_and_fixes_without_error(data: st.DataObject) -> None:
    """An editor sends every intermediate text: cut, doubled or replaced characters anywhere."""
    text = BASE
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text) - 1))
        j = data.draw(st.integers(i, min(len(text), i + 12)))
        typed = data.draw(st.sampled_from(["", ":", "{", "[", "'", " ", "\t", "-", "\n", "no", "é"]))
        text = text[:i] + typed + text[j:]
    result = an.analyse(text, "typed.yaml")
    assert [(f.rule, f.line, f.column) for f in result.findings] == \
        [(f.rule, f.line, f.column) for f in validate_text(text, "typed.yaml").findings]
    lines = text.split("\n")
    for f in result.findings:
        span = an.finding_span(result, f)
        assert 0 <= span.line < len(lines) and span.column <= span.end_column <= len(lines[span.line])
    row = data.draw(st.integers(0, len(lines) - 1))
    col = data.draw(st.integers(0, len(lines[row])))
    an.hover(result, row, col)
    target = an.definition(result, row, col)
    assert target is None or lines[target.line][target.column:target.end_column] in result.document.data["clips"]
    for fix in an.fixes(result):
        assert all(0 <= e.span.line < len(lines) for e in fix.edits)


def test_a_malformed_message_is_logged_in_one_line_and_the_server_goes_on_and_exits_cleanly() -> None:
    c = StdioClient([sys.executable, str(ROOT / "cli.py"), "lsp"], cwd=ROOT)
    assert c.process.stdin is not None
    c.process.stdin.write(b"Content-Length: 5\r\n\r\n{bad}")
    c.process.stdin.flush()
    assert "capabilities" in c.initialize(ROOT)
    assert c.close() == 0
    assert c.stderr.splitlines() == ["locomo lsp: ERROR Unable to handle message: JSONDecodeError: Expecting property "
                                     "name enclosed in double quotes: line 1 column 2 (char 1)"]


def test_completion_offers_the_names_of_the_kind_the_key_wants_even_while_the_text_does_not_load(
        client: Any, tmp_path: Path) -> None:
    uri = (tmp_path / "complete.yaml").as_uri()
    client.open(uri, BASE)
    client.diagnostics(uri, 1)
    row = BASE.split("\n").index("    idle: [idle]")
    version = client.edit(uri, row, 10, row, 16, "[st")  # "    idle: [st": an unclosed list, Y001
    assert "Y001" in {d["code"] for d in client.diagnostics(uri, version)}
    got = client.at("textDocument/completion", uri, row, 13)
    clips = [line.split(":")[0].strip() for line in BASE.split("clips:\n")[1].splitlines() if line.strip()]
    assert [i["label"] for i in got["items"]] == sorted(clips)
    assert {i["detail"] for i in got["items"]} == {"clip"}
    assert got["items"][0]["textEdit"]["range"] == {"start": {"line": row, "character": 11},
                                                   "end": {"line": row, "character": 13}}
    lines = BASE.split("\n")
    start = next(i for i, t in enumerate(lines) if "{clip: start_f," in t)
    col = lines[start].index("walk")
    assert [i["label"] for i in client.at("textDocument/completion", uri, start, col + 2)["items"]] == ["walk"]
    assert client.at("textDocument/completion", uri, 0, 8) is None  # after "format: ": no name wanted


def test_a_broken_project_configuration_is_one_diagnostic_at_1_1_with_validates_message(
        client: Any, tmp_path: Path) -> None:
    (tmp_path / "pyproject.toml").write_text('[tool.locomo]\ndisable = "R005"\n')
    (tmp_path / "animsets").mkdir()
    path = tmp_path / "animsets" / "set.yaml"
    path.write_text(BASE)
    uri = path.as_uri()
    client.open(uri, BASE)
    (d,) = client.diagnostics(uri, 1)
    assert d["range"] == {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 0}}
    assert d["severity"] == 1 and d["message"] == (
        f"{tmp_path / 'pyproject.toml'}: 'disable' must be a list of rule ids or names, like "
        "disable = [\"R005\"], not 'R005'")
    assert client.at("textDocument/hover", uri, 0, 1) is None  # no analysis, no crash


def test_lsp_with_stdin_closed_is_a_usage_error_not_a_traceback(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, str(ROOT / "cli.py"), "lsp"], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=20, cwd=tmp_path,
                          preexec_fn=lambda: os.close(0))
    assert done.returncode == 2
    assert done.stderr == ("locomo: standard input or output is closed: the language server talks to an editor "
                           "over both (start `locomo lsp` from the editor)\n")


def test_an_absurd_content_length_is_refused_exit_2_not_an_internal_error(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, str(ROOT / "cli.py"), "lsp"],
                          input=b"Content-Length: 99999999999999999999\r\n\r\n{}", capture_output=True,
                          timeout=20, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.decode() == ("locomo: the client announced a message of 99999999999999999999 bytes "
                                    "(Content-Length), more than 67,108,864; a broken client or not a "
                                    "language-server client\n")


def _hover_of_walk_loop(tmp_path: Path, extra: str) -> str:
    from toolkit.validate.config import Config

    text = edit(BASE, ("  walk_loop: {duration: 2.3, loop: true}",
                       "  walk_loop: {duration: 2.3, loop: true, " + extra + "}"))
    result = an.analyse(text, str(tmp_path / "sets" / "set.yaml"), Config())
    row = text.split("\n").index("    loop: [walk_loop]")
    found = an.hover(result, row, 12)
    assert found is not None
    return found[0]


def test_hover_does_not_measure_a_source_outside_the_sets_folder(tmp_path: Path) -> None:
    """The validator's resolver: M003 for the set, no figures in the hover (it measured /etc/shadow)."""
    (tmp_path / "sets").mkdir()
    shutil.copy(ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh", tmp_path / "outside.bvh")
    value = _hover_of_walk_loop(tmp_path, "source: ../outside.bvh")
    assert "Measured from" not in value
    assert "Source `../outside.bvh` is not measured: it leaves the animation set's folder (M003;" in value


def test_hover_measures_with_the_clips_own_unit_scale_as_the_validator_does(tmp_path: Path) -> None:
    from toolkit.mocap import measure_cached

    (tmp_path / "sets").mkdir()
    bvh = tmp_path / "sets" / "walk.bvh"
    shutil.copy(ROOT / "tests" / "data" / "mocap" / "cmu_131_01.bvh", bvh)
    scaled = measure_cached(str(bvh), None, 0.5, None)
    plain = measure_cached(str(bvh))
    assert f"{scaled.distance_m:.2f}" != f"{plain.distance_m:.2f}"
    value = _hover_of_walk_loop(tmp_path, "source: walk.bvh, unit_scale: 0.5")
    assert f"- distance {scaled.distance_m:.2f} m, space {scaled.space_m:.2f} m" in value
