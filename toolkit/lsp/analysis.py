"""What the language server knows about one animation-set text, independent of the protocol.

Diagnostics are the validator's findings for the text as typed (the same engine, rules, positions
and codes as ``locomo validate``); a clip name under the cursor gets its entry, the entries that
play it and, where it names a ``source``, the figures measured from that BVH file; its definition is
its key under ``clips:``; quick fixes apply the name a finding proposes (did-you-mean) or quote a
value that YAML 1.1 readers would take for a boolean or a number. Positions here are 0-based lines
and columns in code points; the server converts them to the client's encoding.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..animset.yamlload import Document, load_text
from ..findings import Finding, Severity
from ..validate.config import Config, find_config, load_config
from ..validate.discover import declares_animset
from ..validate.engine import FileResult, validate_document

NAME_CHARS = re.compile(r"[A-Za-z0-9_.\-]")
"""Characters of a name (clip, stance, transfer), as the schema's name pattern allows them."""

YAML11_RULES = ("Y003", "Y004")
"""Findings about plain scalars that YAML 1.1 readers resolve differently; quoting fixes them."""

_YAML11_TRUE = frozenset({"yes", "on"})
"""What a YAML 1.1 boolean means (the others of Y003 mean false), for the true/false fix."""


@dataclass(frozen=True, slots=True)
class Span:
    """A range of text: 0-based lines, columns in code points, end exclusive."""

    line: int
    column: int
    end_line: int
    end_column: int


@dataclass(frozen=True, slots=True)
class Edit:
    span: Span
    new_text: str


@dataclass(frozen=True, slots=True)
class Fix:
    """A quick fix for one finding: a title for the menu and the edits it makes."""

    title: str
    finding: Finding
    edits: tuple[Edit, ...]
    preferred: bool = False


@dataclass(frozen=True, slots=True)
class Analysis:
    """One version of a document: its text, the loaded YAML (for positions) and the findings."""

    text: str
    lines: tuple[str, ...]
    document: Document
    result: FileResult

    @property
    def findings(self) -> list[Finding]:
        return self.result.findings


def config_for(file: str) -> Config:
    """The project configuration ``locomo validate`` would use for ``file`` (its nearest one)."""
    found = find_config(Path(file).resolve().parent)
    return load_config(found) if found else Config()


def analyse(text: str, file: str, config: Config | None = None) -> Analysis:
    """Validate ``text`` as the contents of ``file`` (sources resolve beside ``file``)."""
    document = load_text(text, file)
    result = validate_document(document, config if config is not None else config_for(file))
    return Analysis(text=text, lines=tuple(text.split("\n")), document=document, result=result)


def is_animset(text: str, file: str) -> bool:
    """Whether the server should check this text at all: the test ``locomo lint`` finds sets by."""
    return declares_animset(file, text)


# --- positions -------------------------------------------------------------------------------


def token_span(lines: tuple[str, ...], line: int, column: int) -> Span:
    """The scalar written at a finding's 1-based ``line``/``column``: quoted, or a plain token.

    A finding about the file as a whole (1:1 on an empty or comment line) spans nothing.
    """
    row, col = line - 1, column - 1
    if not lines:
        return Span(0, 0, 0, 0)
    if not 0 <= row < len(lines):  # past the end (a syntax error at end of file): the end of the text
        row = min(max(row, 0), len(lines) - 1)
        col = len(lines[row].rstrip("\r"))
    text = lines[row].rstrip("\r")
    col = min(max(col, 0), len(text))
    if col < len(text) and text[col] in "'\"":
        quote = text[col]
        end = col + 1
        while end < len(text):
            if text[end] == quote:
                if quote == "'" and end + 1 < len(text) and text[end + 1] == "'":
                    end += 2  # '' is an escaped quote in single-quoted scalars
                    continue
                end += 1
                break
            end += 2 if quote == '"' and text[end] == "\\" else 1
        return Span(row, col, row, min(end, len(text)))
    if col < len(text) and text[col] in "[{":  # a flow collection: to its closing bracket on the line
        depth, end = 0, col
        while end < len(text):
            depth += {"[": 1, "{": 1, "]": -1, "}": -1}.get(text[end], 0)
            end += 1
            if depth == 0:
                break
        return Span(row, col, row, end)
    end = col
    while end < len(text):
        ch = text[end]
        if ch in ",[]{}\t" or (ch == ":" and (end + 1 == len(text) or text[end + 1] in " \t")) or \
                (ch == "#" and end > 0 and text[end - 1] in " \t"):
            break
        end += 1
    while end > col and text[end - 1] == " ":
        end -= 1
    return Span(row, col, row, end)


def name_at(lines: tuple[str, ...], line: int, column: int) -> tuple[str, Span] | None:
    """The name under the 0-based ``line``/``column`` (the cursor may sit just after it)."""
    if not 0 <= line < len(lines):
        return None
    text = lines[line]
    start = min(column, len(text))
    if (start == len(text) or not NAME_CHARS.match(text[start])) and start > 0 and NAME_CHARS.match(text[start - 1]):
        start -= 1
    if start >= len(text) or not NAME_CHARS.match(text[start]):
        return None
    end = start
    while start > 0 and NAME_CHARS.match(text[start - 1]):
        start -= 1
    while end < len(text) and NAME_CHARS.match(text[end]):
        end += 1
    return text[start:end], Span(line, start, line, end)


def finding_span(analysis: Analysis, finding: Finding) -> Span:
    return token_span(analysis.lines, finding.line, finding.column)


# --- clips: hover and definition -----------------------------------------------------------


def _clips(analysis: Analysis) -> dict[str, Any]:
    data = analysis.document.data
    clips = data.get("clips") if isinstance(data, dict) else None
    return clips if isinstance(clips, dict) else {}


def definition(analysis: Analysis, line: int, column: int) -> Span | None:
    """Where the clip named under the cursor is defined: its key under ``clips:``."""
    hit = name_at(analysis.lines, line, column)
    if hit is None or hit[0] not in _clips(analysis):
        return None
    mark = analysis.document.source_map.key(analysis.document.data, ("clips", hit[0]))
    return Span(mark.line - 1, mark.column - 1, mark.line - 1, mark.column - 1 + len(hit[0]))


def _entry_text(analysis: Analysis, path: tuple[Any, ...]) -> str:
    """The source lines of the entry at ``path`` (a flow entry is one line; a block one, its lines)."""
    mark = analysis.document.source_map.key(analysis.document.data, path)
    first = mark.line - 1
    if not 0 <= first < len(analysis.lines):
        return ""
    indent = len(analysis.lines[first]) - len(analysis.lines[first].lstrip())
    out = [analysis.lines[first].strip()]
    for text in analysis.lines[first + 1:first + 40]:
        stripped = text.strip()
        if stripped and (len(text) - len(text.lstrip())) <= indent and not stripped.startswith("#"):
            break
        if stripped:
            out.append(text[indent:].rstrip())
    return "\n".join(out)


def _roles(analysis: Analysis, name: str) -> tuple[list[str], list[str]]:
    """What clip ``name`` is (idle of a stance, loop of a transfer) and the entries that play it, as
    written (from the model, when the set has one)."""
    animset = analysis.result.animset
    if animset is None:
        return [], []
    roles = [f"idle of stance `{s.name}`" for s in animset.stances.values() if name in s.idle]
    roles += [f"loop of transfer `{t.name}`" for t in animset.transfers.values() if name in t.loop]
    roles += [f"fail-safe of stance `{s.name}`" for s in animset.stances.values()
              if name in s.failsafe_turn or name in s.failsafe_step]
    entries = [_entry_text(analysis, action.path) for action in animset.actions() if action.clip == name]
    return roles, entries


def _measured(analysis: Analysis, name: str, entry: dict[str, Any]) -> str | None:
    """What the validator measures from a clip's source (the one resolver: M003 containment, the
    entry's ``up``/``unit_scale``/``root``); None when the entry names no source."""
    from ..errors import UsageError
    from ..mocap import BvhError  # numpy and the BVH reader only for clips with a source
    from ..validate.sources import SourceProblem, entry_source

    found = entry_source(analysis.document.file, name, entry, analysis.result.allow_sources_outside)
    if found is None:
        return None
    source = found.written
    if found.problem is SourceProblem.OUTSIDE:
        return (f"Source `{source}` is not measured: it leaves the animation set's folder (M003; "
                "allow_sources_outside = true in the project's [tool.locomo] allows it)")
    try:
        m = found.measure()
    except (BvhError, OSError, ValueError, UsageError) as exc:
        return f"Source `{source}` cannot be measured: {exc}"
    return "\n".join([
        f"Measured from `{source}`:",
        f"- {m.duration_s:.2f} s, {m.frames} frames at {m.fps:g} fps; {'loops' if m.loop else 'does not loop'}",
        f"- distance {m.distance_m:.2f} m, space {m.space_m:.2f} m, speed {m.speed_mps:.2f} m/s",
        f"- turn {m.heading_change_deg:+.0f} deg, travel direction {m.travel_direction_deg:+.0f} deg",
        f"- entry foot {m.entry_foot or '-'}, exit foot {m.exit_foot or '-'}; the motion of a {m.kind.value}",
        *(f"- note: {w}" for w in m.warnings),
    ])


def hover(analysis: Analysis, line: int, column: int) -> tuple[str, Span] | None:
    """Markdown for the clip named under the cursor: its entry, what plays it, what was measured."""
    hit = name_at(analysis.lines, line, column)
    clips = _clips(analysis)
    if hit is None or hit[0] not in clips:
        return None
    name, span = hit
    roles, entries = _roles(analysis, name)
    title = f"**clip `{name}`**" + (" — " + "; ".join(roles) if roles else "")
    parts = [title, "```yaml\n" + _entry_text(analysis, ("clips", name)) + "\n```"]
    if entries:
        parts.append("Played by:\n```yaml\n" + "\n".join(entries) + "\n```")
    entry = clips[name]
    measured = _measured(analysis, name, entry) if isinstance(entry, dict) else None
    if measured is not None:
        parts.append(measured)
    return "\n\n".join(parts), span


# --- quick fixes -----------------------------------------------------------------------------


def fixes(analysis: Analysis, span: Span | None = None) -> list[Fix]:
    """Quick fixes for the findings whose place overlaps ``span`` (all findings when None)."""
    out: list[Fix] = []
    for f in analysis.findings:
        where = finding_span(analysis, f)
        if span is not None and not (where.line <= span.end_line and span.line <= where.end_line):
            continue
        written = analysis.lines[where.line][where.column:where.end_column] if where.line < len(analysis.lines) else ""
        if f.suggestion is not None and written and written != f.suggestion:
            out.append(Fix(f"Change '{written}' to '{f.suggestion}'", f, (Edit(where, f.suggestion),),
                           preferred=True))
        elif f.rule in YAML11_RULES and written and written[0] not in "'\"":
            out.append(Fix(f"Quote '{written}' (a string to every YAML reader)", f,
                           (Edit(where, f"'{written}'"),), preferred=True))
            if f.rule == "Y003" and f.path is not None and f.path and f.path[-1] != written:
                meaning = "true" if written.lower() in _YAML11_TRUE else "false"
                out.append(Fix(f"Write '{meaning}' (the flag YAML 1.1 readers see)", f, (Edit(where, meaning),)))
    return out


def severity_rank(severity: Severity) -> int:
    """LSP's DiagnosticSeverity number for a finding's severity."""
    return {Severity.ERROR: 1, Severity.WARNING: 2, Severity.INFO: 3}[severity]


# --- completion of names ----------------------------------------------------------------------

CLIP_KEYS = frozenset({"clip", "idle", "loop", "turn", "step", "then"})
"""Keys whose values name clips (a flow list's items included)."""

_VALUE_AT = re.compile(r"(?:^|[\s{,\[])([A-Za-z_]+)\s*:\s*(?:\[(?:[^\]\[]*,)?)?\s*([A-Za-z0-9_.\-]*)$")


def _names(data: Any, group: str) -> list[str]:
    names = data.get(group) if isinstance(data, dict) else None
    return sorted(str(k) for k in names) if isinstance(names, dict) else []


def completion(analysis: Analysis, line: int, column: int,
               names_from: Analysis | None = None) -> tuple[str, list[str], Span] | None:
    """The kind of name wanted at the cursor (``clip``, ``stance``, ``transfer``), the names of that
    kind defined in the text, and the span of the part already typed; None where no name is wanted.

    A text being typed often does not load (an unclosed ``[``): ``names_from``, an earlier analysis
    of the same document that did, then supplies the names."""
    if not 0 <= line < len(analysis.lines):
        return None
    before = analysis.lines[line][:column]
    match = _VALUE_AT.search(before)
    if match is None:
        return None
    key, typed = match.group(1), match.group(2)
    if key in CLIP_KEYS:
        kind, group = "clip", "clips"
    elif key in ("stance", "default_stance") or (key == "to" and "{" not in before[match.start(1):]):
        kind, group = "stance", "stances"
    elif key == "transfer":
        kind, group = "transfer", "transfers"
    else:
        return None
    data = analysis.document.data
    if not isinstance(data, dict) and names_from is not None:
        data = names_from.document.data
    return kind, _names(data, group), Span(line, column - len(typed), line, column)
