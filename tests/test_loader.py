"""The strict YAML loader: positions, traps, duplicates, limits, hostile files."""

from __future__ import annotations

import pytest

from toolkit.animset import yamlload
from toolkit.animset.yamlload import Mark, load_file, load_text


def rules(doc):
    return [(f.rule, f.line, f.column) for f in doc.findings]


def test_every_value_keeps_its_line_and_column():
    doc = load_text("a:\n  b: [1, 2.5, x]\n  c: {d: true}\n", "f.yaml")
    assert doc.data == {"a": {"b": [1, 2.5, "x"], "c": {"d": True}}}
    assert doc.mark(("a", "b", 2)) == Mark(2, 15)
    assert doc.mark(("a", "c", "d")) == Mark(3, 10)
    assert doc.mark(("a", "c", "d"), key=True) == Mark(3, 7)
    assert doc.mark(("a",), key=True) == Mark(1, 1)
    assert doc.findings == []


def test_missing_path_falls_back_to_the_nearest_written_ancestor():
    doc = load_text("a:\n  b: 1\n")
    assert doc.mark(("a", "nope", 3)) == Mark(2, 3)


def test_duplicate_key_names_both_lines():
    doc = load_text("a: 1\nb: 2\na: 3\n", "f.yaml")
    (f,) = doc.findings
    assert (f.rule, f.line, f.column) == ("Y002", 3, 1)
    assert "first written at line 1" in f.message
    assert f.related == ((1, 1),)
    assert doc.data == {"a": 1, "b": 2}


@pytest.mark.parametrize("word", ["on", "off", "yes", "no", "Yes", "NO", "On", "OFF"])
def test_yaml11_booleans_are_reported_and_kept_as_text(word):
    doc = load_text(f"to: {word}\n")
    assert rules(doc) == [("Y003", 1, 5)]
    assert doc.data == {"to": word}
    assert ("to",) in doc.trap_paths


def test_yaml11_boolean_as_a_key_is_reported_at_the_key():
    doc = load_text("stances:\n  no: {}\n")
    assert rules(doc) == [("Y003", 2, 3)]


@pytest.mark.parametrize("text", ["1:30", "017", "0b101", "0o17", "1_000"])
def test_yaml11_numbers_are_reported(text):
    doc = load_text(f"x: {text}\n")
    assert rules(doc) == [("Y004", 1, 4)]
    assert doc.data == {"x": text}


@pytest.mark.parametrize("text", [".nan", ".inf", "-.inf", ".NaN", "1e400"])
def test_non_finite_numbers_are_rejected(text):
    doc = load_text(f"space: {text}\n")
    assert rules(doc) == [("Y006", 1, 8)]


def test_quoted_values_are_strings_and_not_traps():
    doc = load_text("a: 'no'\nb: \"1:30\"\nc: '.nan'\n")
    assert doc.findings == []
    assert doc.data == {"a": "no", "b": "1:30", "c": ".nan"}


def test_yaml12_scalars_resolve():
    doc = load_text("a: 1\nb: -2.5\nc: true\nd: ~\ne: null\nf: 0x1F\ng: 1e3\nh: text\ni: .5\n")
    assert doc.data == {"a": 1, "b": -2.5, "c": True, "d": None, "e": None, "f": 31, "g": 1000.0,
                        "h": "text", "i": 0.5}
    assert doc.findings == []


def test_merge_keys_merge_and_explicit_keys_win():
    doc = load_text("base: &b {x: 1, y: 2}\nc:\n  <<: *b\n  y: 3\n")
    assert doc.data["c"] == {"x": 1, "y": 3}
    assert doc.findings == []


def test_billion_laughs_is_refused_fast():
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    prev = "a"
    for name in "bcdefghi":
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
        prev = name
    doc = load_text("\n".join(lines) + "\n")
    assert doc.data is None
    assert [f.rule for f in doc.findings] == ["Y005"]
    assert doc.findings[0].line == 6  # 'f': the first alias whose expansion passes the limit


def test_too_many_aliases_are_refused():
    text = "a: &a 1\nb: [" + ", ".join(["*a"] * (yamlload.MAX_ALIASES + 1)) + "]\n"
    doc = load_text(text)
    assert [f.rule for f in doc.findings] == ["Y005"]


def test_a_few_aliases_are_fine():
    doc = load_text("lim: &lim [0.9, 1.1]\na: *lim\nb: *lim\n")
    assert doc.findings == []
    assert doc.data["b"] == [0.9, 1.1]


@pytest.mark.parametrize("opener, closer", [("[", "]"), ("{x: ", "}")])
def test_deep_nesting_is_refused_at_the_limit(opener, closer):
    # 200,000 levels: libyaml alone would take minutes (and PyYAML's composer would crash).
    text = "a: " + opener * 200_000 + "1" + closer * 200_000 + "\n"
    doc = load_text(text)
    assert [f.rule for f in doc.findings] == ["Y007"]
    assert doc.findings[0].line == 1


def test_syntax_error_has_its_position():
    doc = load_text("a: [1, 2\nb: 3\n", "f.yaml")
    (f,) = doc.findings
    assert f.rule == "Y001" and f.file == "f.yaml"
    assert (f.line, f.column) == (2, 2)


def test_tab_indentation_is_a_syntax_error():
    doc = load_text("a:\n\tb: 1\n")
    assert [f.rule for f in doc.findings] == ["Y001"]
    assert doc.findings[0].line == 2


def test_empty_and_comment_only_files_are_reported():
    for text in ("", "# nothing\n", "---\n"):
        doc = load_text(text)
        assert [f.rule for f in doc.findings] == ["Y008"], text


def test_several_documents_are_reported_at_the_second():
    doc = load_text("a: 1\n---\nb: 2\n")
    assert rules(doc) == [("Y008", 2, 1)]
    assert doc.data == {"a": 1}


def test_unknown_tags_are_reported():
    doc = load_text("a: !!python/object:os.system x\n")
    assert [f.rule for f in doc.findings] == ["Y008"]


def test_complex_keys_are_refused():
    doc = load_text("? [a, b]\n: 1\n")
    assert [f.rule for f in doc.findings] == ["Y008"]


def test_binary_file_is_reported(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_bytes(b"\x00\x01\x02binary")
    doc = load_file(str(path))
    assert [f.rule for f in doc.findings] == ["Y008"]
    assert "binary" in doc.findings[0].message


def test_non_utf8_file_names_the_byte_position(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_bytes(b"a: 1\nb: caf\xe9\n")
    doc = load_file(str(path))
    (f,) = doc.findings
    assert (f.rule, f.line, f.column) == ("Y001", 2, 7)


def test_utf16_with_bom_is_read(tmp_path):
    path = tmp_path / "x.yaml"
    path.write_bytes("a: 1\n".encode("utf-16"))
    doc = load_file(str(path))
    assert doc.data == {"a": 1}


def test_oversized_file_is_refused_without_reading_it_all(tmp_path, monkeypatch):
    monkeypatch.setattr(yamlload, "MAX_FILE_BYTES", 100)
    path = tmp_path / "x.yaml"
    path.write_text("a: 1\n" * 100)
    doc = load_file(str(path))
    assert [f.rule for f in doc.findings] == ["Y007"]
