"""Strict YAML loading: plain data plus the line and column of every key and value.

The loader walks libyaml's event stream itself instead of composing PyYAML nodes: it is several
times faster on large sets, it never recurses (deep nesting is refused at the limit, before libyaml
gets slow on it), and it sees every alias, so that an alias bomb is refused after a few events.

Scalars are resolved with the YAML 1.2 core schema. Where YAML 1.1 readers (PyYAML, many engine
importers) would read the same text differently — ``on``/``off``/``yes``/``no`` as booleans,
``1:30`` as 90, ``017`` as 15 — the value is kept as the text and a finding says so; the designer
must quote it or write what they mean. Non-finite numbers (``.nan``, ``.inf``) are findings too.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import yaml

from ..findings import Finding, Path, Severity

# Limits (documented in the README). Each has its own finding and message.
MAX_FILE_BYTES = 64 * 1024 * 1024
MAX_DEPTH = 64
MAX_ALIASES = 100
MAX_ALIAS_EXPANSION = 100_000
"""Nodes that aliases may add to the document, over the nodes actually written."""
MAX_ENTRIES = 250_000
"""Clips, stances, transfers and direct transitions in one set, together."""

Y_SYNTAX = "Y001"
Y_DUPLICATE = "Y002"
Y_BOOL11 = "Y003"
Y_NUMBER11 = "Y004"
Y_ALIAS = "Y005"
Y_NONFINITE = "Y006"
Y_LIMIT = "Y007"
Y_UNSUPPORTED = "Y008"

_NULLS = frozenset({"", "~", "null", "Null", "NULL"})
_TRUE = frozenset({"true", "True", "TRUE"})
_FALSE = frozenset({"false", "False", "FALSE"})
_BOOL11 = frozenset(
    "yes Yes YES no No NO on On ON off Off OFF".split()
)
_INT = re.compile(r"[-+]?[0-9]+\Z")
_HEX = re.compile(r"0x[0-9a-fA-F]+\Z")
_INT_LEADING_ZERO = re.compile(r"[-+]?0[0-9]+\Z")
_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?\Z")
_NONFINITE = re.compile(r"[-+]?\.(?:inf|Inf|INF)\Z|\.(?:nan|NaN|NAN)\Z")
_NUMBER11 = re.compile(
    r"[-+]?(?:0b[01_]+|0o[0-7_]+|[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?"
    r"|[0-9][0-9_]*_[0-9_]*(?:\.[0-9_]*)?)\Z"
)
_NUMERIC_START = frozenset("0123456789-+.")
_WORD_START = frozenset("tTfFyYnNoO~")

_TAG = "tag:yaml.org,2002:"


@dataclass(frozen=True, slots=True)
class Mark:
    """A 1-based line and column."""

    line: int
    column: int


class SourceMap:
    """Where each key and value of the loaded data was written.

    Positions are kept per container (by identity), so building the map costs one small tuple per
    entry and a look-up walks only the path asked for.
    """

    __slots__ = ("_maps", "_seqs", "_keep", "root")

    def __init__(self) -> None:
        self._maps: dict[int, dict[str, tuple[int, int, int, int]]] = {}
        self._seqs: dict[int, list[tuple[int, int]]] = {}
        self._keep: list[Any] = []  # containers stay alive so that their ids stay unique
        self.root = Mark(1, 1)

    def _add_map(self, obj: dict[str, Any], marks: dict[str, tuple[int, int, int, int]]) -> None:
        self._maps[id(obj)] = marks
        self._keep.append(obj)

    def _add_seq(self, obj: list[Any], marks: list[tuple[int, int]]) -> None:
        self._seqs[id(obj)] = marks
        self._keep.append(obj)

    def _walk(self, data: Any, path: Path) -> tuple[Mark, Mark | None]:
        """Value mark of the deepest reachable element of ``path``, and its key mark."""
        value = self.root
        key: Mark | None = None
        node = data
        for step in path:
            if isinstance(node, dict):
                marks = self._maps.get(id(node))
                if marks is None or step not in marks:
                    break
                kl, kc, vl, vc = marks[step]
                key, value = Mark(kl, kc), Mark(vl, vc)
                node = node[step]
            elif isinstance(node, list) and isinstance(step, int):
                seq = self._seqs.get(id(node))
                if seq is None or not 0 <= step < len(seq):
                    break
                key = None
                value = Mark(*seq[step])
                node = node[step]
            else:
                break
        return value, key

    def value(self, data: Any, path: Path) -> Mark:
        """Where the value at ``path`` starts (or its nearest written ancestor)."""
        return self._walk(data, path)[0]

    def key(self, data: Any, path: Path) -> Mark:
        """Where the key of the entry at ``path`` is written (the value's place for list items)."""
        value, key = self._walk(data, path)
        return key or value


@dataclass(slots=True)
class Document:
    """One loaded YAML file: its data, where everything was written, and what went wrong."""

    file: str
    data: Any
    source_map: SourceMap
    findings: list[Finding] = field(default_factory=list)
    trap_paths: set[Path] = field(default_factory=set)
    """Paths whose value the loader already reported (the schema check stays quiet there)."""

    @property
    def ok(self) -> bool:
        return not any(f.severity is Severity.ERROR for f in self.findings)

    def mark(self, path: Path, key: bool = False) -> Mark:
        return self.source_map.key(self.data, path) if key else self.source_map.value(self.data, path)


class _Abort(Exception):
    """Loading stops: the finding explains why (a limit, a syntax error)."""

    def __init__(self, finding: Finding) -> None:
        super().__init__(finding.message)
        self.finding = finding


def _finding(rule: str, message: str, line: int, column: int, path: Path | None = None,
             severity: Severity = Severity.ERROR,
             related: tuple[tuple[int, int], ...] = ()) -> Finding:
    return Finding(rule=rule, severity=severity, message=message, line=line, column=column,
                   path=path, related=related)


def resolve_plain(text: str) -> tuple[Any, str | None, str]:
    """Resolve a plain scalar: (value, rule id of a trap or None, explanation)."""
    if not text or text in _NULLS:
        return None, None, ""
    first = text[0]
    if first in _WORD_START:
        if text in _TRUE:
            return True, None, ""
        if text in _FALSE:
            return False, None, ""
        if text in _BOOL11:
            return text, Y_BOOL11, (
                f"'{text}' is a boolean to YAML 1.1 readers and a string to YAML 1.2 ones; "
                f"write '{text}' in quotes for a name, or true/false for a flag"
            )
        return text, None, ""
    if first in _NUMERIC_START or first == "." :
        if _NONFINITE.match(text):
            return text, Y_NONFINITE, (
                f"'{text}' is not a finite number; locomo needs real figures (metres, seconds, degrees)"
            )
        if _INT.match(text):
            if _INT_LEADING_ZERO.match(text):
                return text, Y_NUMBER11, (
                    f"'{text}' is octal to YAML 1.1 readers and decimal to YAML 1.2 ones; "
                    f"drop the leading zero or quote it"
                )
            if len(text) > 18:
                return text, Y_NONFINITE, f"'{text[:24]}…' is out of range for a number here"
            return int(text), None, ""
        if _FLOAT.match(text):
            value = float(text)
            if not math.isfinite(value):
                return text, Y_NONFINITE, f"'{text[:24]}' overflows to infinity; use a smaller figure"
            return value, None, ""
        if _HEX.match(text):
            if len(text) > 17:  # 0x and 15 digits: what a 64-bit engine field holds, with room
                return text, Y_NONFINITE, f"'{text[:24]}…' is out of range for a number here"
            return int(text, 16), None, ""
        if _NUMBER11.match(text):
            return text, Y_NUMBER11, (
                f"'{text}' is a number to YAML 1.1 readers (sexagesimal, binary, octal or with "
                f"underscores) and a string to YAML 1.2 ones; write the plain decimal figure, "
                f"or quote it if it is a name"
            )
    return text, None, ""


def _resolve_tagged(tag: str, text: str) -> tuple[Any, str | None, str]:
    short = tag[len(_TAG):] if tag.startswith(_TAG) else tag
    if short in ("str", "!"):
        return text, None, ""
    if short in ("int", "float"):
        value, rule, why = resolve_plain(text)
        if rule is None and isinstance(value, (int, float)) and not isinstance(value, bool):
            return (float(value) if short == "float" else value), None, ""
        return text, rule or Y_UNSUPPORTED, why or f"'{text}' is not a valid !!{short}"
    if short == "bool":
        if text in _TRUE:
            return True, None, ""
        if text in _FALSE:
            return False, None, ""
        return text, Y_BOOL11, f"'{text}' is not true or false"
    if short == "null":
        return None, None, ""
    return text, Y_UNSUPPORTED, f"the tag '{tag}' is not supported in animation sets; remove it"


def _read(file: str) -> bytes:
    from ..io import read_bounded

    return read_bounded(file, MAX_FILE_BYTES)  # past the limit: Y007, below


def decode(raw: bytes) -> tuple[str | None, Finding | None]:
    """Bytes to text, or a finding that says why the file is not a text file we can read."""
    if len(raw) > MAX_FILE_BYTES:
        return None, _finding(Y_LIMIT, f"file is larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB; "
                              "split the animation set or check that this is the right file", 0, 0)
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            return raw.decode("utf-16"), None
        except UnicodeDecodeError as exc:
            return None, _finding(Y_SYNTAX, f"not valid UTF-16: {exc.reason}", 0, 0)
    if b"\x00" in raw[:8192]:
        return None, _finding(Y_UNSUPPORTED, "this is a binary file, not YAML text", 0, 0)
    try:
        return raw.decode("utf-8-sig"), None
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        return None, _finding(Y_SYNTAX, f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the file "
                              "as UTF-8", line, column)


def load_file(file: str) -> Document:
    """Load ``file``; problems become findings on the document. Raises ``InputError`` if unreadable
    (missing, a folder, a pipe or device, a loop of links)."""
    raw = _read(file)
    text, problem = decode(raw)
    if text is None:
        doc = Document(file=file, data=None, source_map=SourceMap())
        assert problem is not None
        doc.findings.append(problem)
        return doc
    return load_text(text, file)


def load_text(text: str, file: str = "<string>") -> Document:
    """Load YAML text. Never raises on bad input: every problem is a finding."""
    smap = SourceMap()
    doc = Document(file=file, data=None, source_map=smap)
    try:
        doc.data = _build(text, smap, doc)
    except _Abort as abort:
        doc.data = None
        doc.findings.append(abort.finding)
    for i, f in enumerate(doc.findings):
        doc.findings[i] = f.at(file, f.line, f.column) if not f.file else f
    return doc


def _syntax_finding(exc: yaml.YAMLError, text: str) -> Finding:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    if mark is not None:
        line, column = mark.line + 1, mark.column + 1
    else:
        position = getattr(exc, "position", None)
        if isinstance(position, int):
            line = text.count("\n", 0, position) + 1
            column = position - (text.rfind("\n", 0, position) + 1) + 1
        else:
            line, column = 0, 0
    message = f"YAML syntax error: {problem}"
    if context:
        context_mark = getattr(exc, "context_mark", None)
        where = f" (line {context_mark.line + 1})" if context_mark is not None else ""
        message += f", {context}{where}"
    lines = text.splitlines()
    if 0 < line <= len(lines) and "\t" in lines[line - 1][:max(column, 1)]:
        message += "; this line has a tab: YAML does not allow tabs for indentation, indent with spaces"
    return _finding(Y_SYNTAX, message, line, column)


def _events(text: str) -> Any:
    """libyaml's events, pulled straight from its parser (PyYAML's own generator costs 15%)."""
    if not yaml.__with_libyaml__:  # pragma: no cover - pure-Python PyYAML
        yield from yaml.parse(text, Loader=yaml.SafeLoader)
        return
    parser = yaml.CSafeLoader(text)
    get = parser.get_event
    end = yaml.StreamEndEvent
    try:
        while True:
            event = get()
            if event is None or event.__class__ is end:
                return
            yield event
    finally:
        parser.dispose()


class _Frame:
    """An open mapping or list while its events arrive."""

    __slots__ = ("container", "marks", "is_map", "key", "kline", "kcol", "anchor", "size", "path",
                 "line", "column", "merged")

    def __init__(self, is_map: bool, anchor: str | None, path: Path, line: int, column: int) -> None:
        self.is_map = is_map
        self.container: Any = {} if is_map else []
        self.marks: Any = {} if is_map else []
        self.key: Any = None
        self.kline = self.kcol = 0
        self.anchor = anchor
        self.size = 1
        self.path = path
        self.line = line
        self.column = column
        self.merged: set[str] | None = None

    def child_path(self) -> Path:
        return (*self.path, self.key if self.is_map else len(self.container))


def _build(text: str, smap: SourceMap, doc: Document) -> Any:
    """Turn the event stream into data, recording positions and findings as it goes."""
    # This loop is the loader's hot path: names are local, the common case comes first.
    ScalarEvent = yaml.ScalarEvent
    MappingStartEvent = yaml.MappingStartEvent
    SequenceStartEvent = yaml.SequenceStartEvent
    MappingEndEvent = yaml.MappingEndEvent
    SequenceEndEvent = yaml.SequenceEndEvent
    AliasEvent = yaml.AliasEvent
    DocumentStartEvent = yaml.DocumentStartEvent
    word_start = _WORD_START
    special_start = _WORD_START | _NUMERIC_START  # plain scalars that may not be plain text
    findings = doc.findings
    traps = doc.trap_paths

    stack: list[_Frame] = []
    top: _Frame | None = None
    anchors: dict[str, tuple[Any, int]] = {}
    root: Any = None
    have_root = False
    documents = aliases = written = expanded = 0

    def attach(value: Any, size: int, line: int, column: int) -> None:
        """Attach a finished value to the open container (or make it the root)."""
        nonlocal root, have_root
        if top is None:
            root, have_root = value, True
            smap.root = Mark(line, column)
            return
        top.size += size
        if not top.is_map:
            top.container.append(value)
            top.marks.append((line, column))
            return
        key = top.key
        top.key = None
        if key is _MERGE:
            _merge(top, value, line, column)
            return
        container = top.container
        if key in container and not (top.merged and key in top.merged):
            kl, kc, _, _ = top.marks[key]
            findings.append(_finding(
                Y_DUPLICATE,
                f"duplicate key '{key}' (first written at line {kl}); YAML readers disagree on "
                f"which one wins — keep one",
                top.kline, top.kcol, (*top.path, key), related=((kl, kc),)))
            return
        container[key] = value
        if top.merged:
            top.merged.discard(key)
        top.marks[key] = (top.kline, top.kcol, line, column)

    def _merge(frame: _Frame, value: Any, line: int, column: int) -> None:
        sources = value if isinstance(value, list) else [value]
        for source in sources:
            if not isinstance(source, dict):
                findings.append(_finding(Y_UNSUPPORTED, "a merge key '<<' needs a mapping (or a list "
                                         "of mappings) to merge", line, column, frame.path))
                return
            marks = smap._maps.get(id(source), {})
            for key, item in source.items():
                if key not in frame.container:
                    frame.container[key] = item
                    frame.marks[key] = marks.get(key, (line, column, line, column))
                    if frame.merged is None:
                        frame.merged = set()
                    frame.merged.add(key)

    try:
        for event in _events(text):
            cls = event.__class__
            if cls is ScalarEvent:
                mark = event.start_mark
                line = mark.line + 1
                column = mark.column + 1
                value = event.value
                tag = event.tag
                plain = tag is None and not event.style
                if top is not None and top.is_map and top.key is None:
                    # A key: names are strings as written; YAML 1.1 booleans are reported.
                    if plain and value and value[0] in word_start and value in _BOOL11:
                        _, rule, why = resolve_plain(value)
                        findings.append(_finding(rule or Y_BOOL11, why, line, column, (*top.path, value)))
                    top.key = _MERGE if plain and value == "<<" else value
                    top.kline, top.kcol = line, column
                    continue
                if plain:
                    if not value:
                        value, rule = None, None
                    elif value[0] in special_start:
                        value, rule, why = resolve_plain(value)
                    else:
                        rule = None
                elif tag is None or tag == "!":
                    rule = None
                else:
                    value, rule, why = _resolve_tagged(tag, value)
                if rule is not None:
                    path = top.child_path() if top is not None else ()
                    findings.append(_finding(rule, why, line, column, path))
                    traps.add(path)
                if event.anchor is not None:
                    anchors[event.anchor] = (value, 1)
                if top is None:
                    attach(value, 1, line, column)
                elif not top.is_map:
                    top.size += 1
                    top.container.append(value)
                    top.marks.append((line, column))
                else:
                    key = top.key
                    container = top.container
                    if key is _MERGE or key in container:
                        attach(value, 1, line, column)  # merges and duplicates: the slow path
                    else:
                        top.size += 1
                        top.key = None
                        container[key] = value
                        top.marks[key] = (top.kline, top.kcol, line, column)
            elif cls is MappingStartEvent or cls is SequenceStartEvent:
                mark = event.start_mark
                line, column = mark.line + 1, mark.column + 1
                written += 1
                if top is not None and top.is_map and top.key is None:
                    raise _Abort(_finding(Y_UNSUPPORTED, "a mapping or list used as a key is not "
                                          "supported; keys are names", line, column))
                if len(stack) >= MAX_DEPTH:
                    raise _Abort(_finding(Y_LIMIT, f"nesting is deeper than {MAX_DEPTH} levels; an "
                                          "animation set needs fewer than ten", line, column))
                if event.tag not in (None, "!", _TAG + "map", _TAG + "seq"):
                    findings.append(_finding(Y_UNSUPPORTED, f"the tag '{event.tag}' is not supported "
                                             "in animation sets; remove it", line, column))
                path = top.child_path() if top is not None else ()
                top = _Frame(cls is MappingStartEvent, event.anchor, path, line, column)
                stack.append(top)
            elif cls is MappingEndEvent or cls is SequenceEndEvent:
                frame = stack.pop()
                top = stack[-1] if stack else None
                if frame.is_map:
                    smap._add_map(frame.container, frame.marks)
                else:
                    smap._add_seq(frame.container, frame.marks)
                if frame.anchor is not None:
                    anchors[frame.anchor] = (frame.container, frame.size)
                attach(frame.container, frame.size, frame.line, frame.column)
            elif cls is AliasEvent:
                mark = event.start_mark
                line, column = mark.line + 1, mark.column + 1
                aliases += 1
                if aliases > MAX_ALIASES:
                    raise _Abort(_finding(Y_ALIAS, f"more than {MAX_ALIASES} aliases; write the values "
                                          "out or split the set", line, column))
                if event.anchor not in anchors:
                    raise _Abort(_finding(Y_SYNTAX, f"alias *{event.anchor} names no anchor defined "
                                          "before it", line, column))
                value, size = anchors[event.anchor]
                expanded += size
                if expanded > MAX_ALIAS_EXPANSION + written:
                    raise _Abort(_finding(Y_ALIAS, f"aliases expand this document past "
                                          f"{MAX_ALIAS_EXPANSION:,} extra nodes (an alias bomb?); "
                                          "refused", line, column))
                if top is not None and top.is_map and top.key is None:
                    raise _Abort(_finding(Y_UNSUPPORTED, "an alias used as a key is not supported",
                                          line, column))
                attach(value, size, line, column)
            elif cls is DocumentStartEvent:
                documents += 1
                if documents > 1:
                    mark = event.start_mark
                    findings.append(_finding(Y_UNSUPPORTED, "more than one YAML document in the file; "
                                             "an animation set is one document (the rest is ignored)",
                                             mark.line + 1, mark.column + 1))
                    break
    except yaml.YAMLError as exc:
        finding = _syntax_finding(exc, text)
        if "nesting depth" in finding.message:  # newer libyaml refuses deep nesting itself
            finding = _finding(Y_LIMIT, f"nesting is deeper than {MAX_DEPTH} levels; an animation set needs "
                               "fewer than ten", finding.line, finding.column)
        raise _Abort(finding) from None
    if not have_root or (root is None and documents <= 1):
        raise _Abort(_finding(Y_UNSUPPORTED, "the file is empty; an animation set starts with "
                              "'format: 1' and names its stances", 0, 0))
    return root


class _MergeKey:
    __slots__ = ()

    def __repr__(self) -> str:
        return "<<"


_MERGE: Any = _MergeKey()
