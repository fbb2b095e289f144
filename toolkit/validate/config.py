"""Per-project rule configuration: ``[tool.locomo]`` in pyproject.toml, or a ``locomo.toml``.

::

    [tool.locomo]                  # in locomo.toml the same keys sit at the top level
    disable = ["R005"]             # rule ids or names
    [tool.locomo.severity]
    C003 = "error"                 # or "warning", "info"
    stop-on-each-foot = "error"    # names work too

The nearest such file above the validated file wins (``--config`` overrides the search).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UsageError
from ..findings import Severity
from .rules import rule_id

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@dataclass(frozen=True)
class Config:
    severity: dict[str, Severity] = field(default_factory=dict)
    disabled: frozenset[str] = frozenset()
    source: str | None = None
    allow_sources_outside: bool = False
    """Whether clips may name source files outside their animation set's folder."""

    def effective(self, rule: str, default: Severity) -> Severity | None:
        """The severity of ``rule`` here, or None when it is disabled."""
        if rule in self.disabled:
            return None
        return self.severity.get(rule, default)


MAX_CONFIG_BYTES = 1024 * 1024


def _rule_list(value: Any, source: str) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise UsageError(f"{source}: 'disable' must be a list of rule ids or names, like disable = [\"R005\"], "
                         f"not {_shown(value)}")
    return value


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _parse(table: Any, source: str) -> Config:
    if not isinstance(table, dict):
        raise UsageError(f"{source}: [tool.locomo] must be a table")
    unknown = set(table) - {"disable", "severity", "allow_sources_outside", "evaluate"}  # evaluate: toolkit.quality
    if unknown:
        raise UsageError(f"{source}: unknown key(s) {', '.join(sorted(_shown(k)[1:-1] for k in unknown))} in locomo "
                         "settings; expected 'disable', 'severity' and 'allow_sources_outside'")
    allow = table.get("allow_sources_outside", False)
    if not isinstance(allow, bool):
        raise UsageError(f"{source}: allow_sources_outside must be true or false")
    disabled = set()
    for name in _rule_list(table.get("disable", []), source):
        rid = rule_id(name)
        if rid is None:
            raise UsageError(f"{source}: 'disable' names unknown rule {_shown(name)} (see `locomo rules`)")
        disabled.add(rid)
    severities: dict[str, Severity] = {}
    sev_table = table.get("severity", {})
    if not isinstance(sev_table, dict):
        raise UsageError(f"{source}: 'severity' must be a table of rule = \"error|warning|info\"")
    for name, value in sev_table.items():
        rid = rule_id(str(name))
        if rid is None:
            raise UsageError(f"{source}: 'severity' names unknown rule {_shown(name)} (see `locomo rules`)")
        try:
            if not isinstance(value, str):
                raise ValueError
            severities[rid] = Severity(value)
        except ValueError:
            raise UsageError(f"{source}: severity of {name} must be error, warning or info, "
                             f"not {_shown(value)}") from None
    return Config(severity=severities, disabled=frozenset(disabled), source=source, allow_sources_outside=allow)


def _read_toml(path: Path) -> dict[str, Any]:
    """A TOML file's data, or ``UsageError`` saying why it cannot be read (never skipped silently)."""
    from ..io import read_input

    raw = read_input(path, "configuration file", MAX_CONFIG_BYTES, UsageError)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UsageError(f"{path}: invalid TOML: not UTF-8 text (byte {exc.start + 1})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"{path}: invalid TOML: {exc}") from None
    except RecursionError:
        raise UsageError(f"{path}: invalid TOML: nested too deeply") from None


def load_config(path: str | Path) -> Config:
    """Read a locomo.toml or pyproject.toml; a missing [tool.locomo] gives the defaults."""
    path = Path(path)
    data = _read_toml(path)
    if path.name == "pyproject.toml":
        tool = data.get("tool", {})
        table = tool.get("locomo") if isinstance(tool, dict) else None
        return _parse(table, str(path)) if table is not None else Config(source=str(path))
    return _parse(data, str(path))


def find_config(start: str | Path) -> Path | None:
    """The nearest locomo.toml, or pyproject.toml with [tool.locomo], at or above ``start``.

    A pyproject.toml on the way that is not valid TOML is an error (it may hold the settings)."""
    here = Path(start).resolve()
    if here.is_file():
        here = here.parent
    for folder in (here, *here.parents):
        candidate = folder / "locomo.toml"
        if candidate.is_file():
            return candidate
        pyproject = folder / "pyproject.toml"
        if pyproject.is_file():
            try:
                tool = _read_toml(pyproject).get("tool", {})
            except UsageError as exc:
                raise UsageError(f"{exc}; fix it, or give --config") from None
            if isinstance(tool, dict) and "locomo" in tool:
                return pyproject
    return None
