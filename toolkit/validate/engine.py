"""The validation engine: load, check the schema, build the model, run every rule family.

Rules yield findings; the engine places them, applies the project configuration (severity
overrides, disabled rules) and per-clip / per-state suppressions, and sorts them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..animset import schema as schema_check
from ..animset.model import AnimSet, build
from ..animset.yamlload import MAX_ENTRIES, Y_DUPLICATE, Document, load_file, load_text
from ..errors import InputError, UsageError
from ..findings import Finding, Severity, printable
from .config import Config, find_config, load_config
from .rules import FAMILIES, RULES, Context, rule_id

YAML_SUFFIXES = (".yaml", ".yml")
NOT_CHECKED = "S002"


@dataclass
class FileResult:
    file: str
    findings: list[Finding]
    animset: AnimSet | None = None
    suppressed: int = 0
    inputs: list[str] = field(default_factory=list)
    """The files read for this result: the set, its project configuration, its clips' sources
    (``sources.inputs``); an output written for it may be none of them."""
    allow_sources_outside: bool = False

    def count(self, severity: Severity) -> int:
        return sum(1 for f in self.findings if f.severity is severity)

    @property
    def ok(self) -> bool:
        return self.count(Severity.ERROR) == 0


@dataclass
class Report:
    files: list[FileResult] = field(default_factory=list)
    unreadable: list[str] = field(default_factory=list)
    """Messages for files that could not be read at all (exit 2)."""

    @property
    def findings(self) -> list[Finding]:
        return [f for r in self.files for f in r.findings]

    def count(self, severity: Severity) -> int:
        return sum(r.count(severity) for r in self.files)

    def summary(self) -> dict[str, int]:
        return {"files": len(self.files), "errors": self.count(Severity.ERROR),
                "warnings": self.count(Severity.WARNING), "infos": self.count(Severity.INFO)}

    def exit_code(self, strict: bool = False) -> int:
        if self.unreadable:
            return 2
        if self.count(Severity.ERROR):
            return 1
        if strict and self.count(Severity.WARNING):
            return 1
        return 0


def _semantic_ready(doc: Document, schema_findings: list[Finding]) -> bool:
    if doc.data is None or schema_findings:
        return False
    return all(f.rule == Y_DUPLICATE or f.severity is not Severity.ERROR for f in doc.findings)


def _suppressions(animset: AnimSet) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    by_clip: dict[str, set[str]] = {}
    for info in animset.clips.values():
        if info.suppress:
            by_clip.setdefault(info.name, set()).update(info.suppress)
    for action in animset.actions():
        if action.suppress:
            by_clip.setdefault(action.clip, set()).update(action.suppress)
    by_state: dict[str, set[str]] = {}
    for stance in animset.stances.values():
        if stance.suppress:
            by_state[f"stance:{stance.name}"] = set(stance.suppress)
    for transfer in animset.transfers.values():
        if transfer.suppress:
            by_state[f"transfer:{transfer.name}"] = set(transfer.suppress)

    def normalise(table: dict[str, set[str]]) -> dict[str, set[str]]:
        return {k: {rule_id(r) or r for r in v} for k, v in table.items()}

    return normalise(by_clip), normalise(by_state)


def validate_document(doc: Document, config: Config | None = None) -> FileResult:
    """Every finding about one loaded document."""
    config = config or Config()
    findings = list(doc.findings)
    animset: AnimSet | None = None
    if doc.data is not None and schema_check.entry_count(doc.data) > MAX_ENTRIES:
        findings.append(Finding(rule="Y007", severity=Severity.ERROR, file=doc.file, line=1, column=1,
                                message=f"more than {MAX_ENTRIES:,} entries (clips, stances, transfers and direct "
                                "transitions together); split the set"))
    if doc.data is not None and not any(f.rule in ("Y005", "Y007") for f in findings):
        schema_findings = schema_check.check(doc)
        findings.extend(schema_findings)
        if _semantic_ready(doc, schema_findings):
            animset = build(doc.data, file=doc.file, default_name=Path(doc.file).stem)
            ctx = Context(doc=doc, animset=animset, allow_sources_outside=config.allow_sources_outside)
            for family in FAMILIES:
                if family.check is not None:
                    findings.extend(family.check(ctx))
        else:
            findings.append(Finding(rule=NOT_CHECKED, severity=Severity.INFO, file=doc.file, line=0,
                                    column=0, message="semantic checks (references, reachability, "
                                    "fail-safes, coverage, space) run once the errors above are "
                                    "fixed"))
    by_clip, by_state = _suppressions(animset) if animset else ({}, {})
    kept: list[Finding] = []
    suppressed = 0
    file = printable(doc.file)
    for f in findings:
        rule = RULES.get(f.rule)
        severity = config.effective(f.rule, rule.severity if rule else f.severity)
        if severity is None:
            continue
        if (f.clip and f.rule in by_clip.get(f.clip, ())) or \
                (f.state and f.rule in by_state.get(f.state, ())):
            suppressed += 1
            continue
        # Every output format shows names from the file: control characters are escaped here, once.
        # Whole-file findings are placed at 1:1, as editors and SARIF expect. replace() keeps every
        # other field (the suggestion a quick fix applies, related places).
        kept.append(replace(f, severity=severity, message=printable(f.message),
                            file=printable(f.file) if f.file else file, line=f.line or 1, column=f.column or 1))
    # S002 speaks of "the errors above": it comes after them.
    kept.sort(key=lambda f: (f.rule == NOT_CHECKED, f.sort_key()))
    from .sources import inputs

    read = inputs(doc.file, doc.data, config.source) if doc.file and not doc.file.startswith("<") else []
    return FileResult(file=file, findings=kept, animset=animset, suppressed=suppressed, inputs=read,
                      allow_sources_outside=config.allow_sources_outside)


def validate_text(text: str, file: str = "<string>", config: Config | None = None) -> FileResult:
    return validate_document(load_text(text, file), config)


def validate_file(file: str | os.PathLike[str], config: Config | None = None) -> FileResult:
    """Validate one file. Raises ``InputError`` when it cannot be read at all."""
    name = str(file)
    doc = load_file(name)  # the size limit is a finding (Y007), so the loader reads the file
    return validate_document(doc, config)


def collect(paths: Iterable[str | os.PathLike[str]]) -> tuple[list[str], list[str]]:
    """Files to validate (files as given, folders searched recursively for *.yaml / *.yml), and
    messages for what a folder holds but is not read: a symbolic link to a file outside that
    folder is not followed (validating a pull request's folder must not print other files)."""
    files: list[str] = []
    refused: list[str] = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            root = path.resolve()
            for f in sorted(path.rglob("*"), key=str):
                if f.suffix not in YAML_SUFFIXES:
                    continue
                try:
                    real = f.resolve()
                    is_file = f.is_file()
                except (OSError, RuntimeError):  # a loop of links
                    refused.append(f"{f}: a loop of symbolic links; not read")
                    continue
                if root not in real.parents:
                    refused.append(f"{f}: a symbolic link to a file outside {p}; not followed")
                elif is_file:
                    files.append(str(f))
        elif path.exists() or path.is_symlink():
            files.append(str(path))
        else:
            raise UsageError(f"{p}: no such file or folder")
    return files, refused


def collect_files(paths: Iterable[str | os.PathLike[str]]) -> list[str]:
    """The files ``collect`` finds."""
    return collect(paths)[0]


def validate_paths(paths: Iterable[str | os.PathLike[str]], config: Config | None = None,
                   progress: Callable[[str], None] | None = None) -> Report:
    """Validate files and folders. Each file uses ``config`` or else its nearest project config."""
    report = Report()
    configs: dict[Path, Config] = {}
    files, report.unreadable = collect(paths)
    for file in files:
        cfg = config
        if cfg is None:
            folder = Path(file).resolve().parent
            if folder not in configs:
                found = find_config(folder)
                configs[folder] = load_config(found) if found else Config()
            cfg = configs[folder]
        try:
            report.files.append(validate_file(file, cfg))
        except InputError as exc:
            report.unreadable.append(str(exc))
        if progress is not None:
            progress(file)
    return report


def load_animset(file: str | os.PathLike[str], config: Config | None = None) -> FileResult:
    """Validate a file for a later stage; the result's ``animset`` is None when it has errors.

    Without ``config`` the nearest project configuration applies, as for ``locomo validate``.
    """
    if config is None:
        found = find_config(Path(file).resolve().parent)
        config = load_config(found) if found else Config()
    result = validate_file(file, config)
    if not result.ok:
        result.animset = None
    return result
