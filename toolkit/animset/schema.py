"""Schema check: every JSON Schema error of a loaded document, each as a finding at its node.

jsonschema finds every error with its path, but walks a 10,000-clip set in seconds. Large sets are
therefore checked entry by entry: a validator compiled by fastjsonschema says whether an entry (a
stance, a transfer, a direct transition, a clip) is valid, and jsonschema explains only the entries
that are not. The top level is checked the same way with the entries themselves left out.
Both paths give the same findings (tests/test_schema_paths.py).
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import lru_cache
from typing import Any

from ..findings import Finding, Severity, closest_name
from ..resources import schema_path
from .yamlload import Document

RULE = "S001"


@lru_cache(maxsize=4)
def load_schema(name: str = "animset") -> dict[str, Any]:
    with open(schema_path(name), encoding="utf-8") as fh:
        schema: dict[str, Any] = json.load(fh)
    return schema


@lru_cache(maxsize=4)
def _validator(name: str) -> Any:
    import jsonschema

    schema = load_schema(name)
    cls = jsonschema.validators.validator_for(schema)
    return cls(schema)


def _resolve(schema: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    seen = 0
    while "$ref" in schema and seen < 10:
        ref = schema["$ref"]
        node: Any = root
        for part in ref.lstrip("#/").split("/"):
            node = node[part]
        schema = node
        seen += 1
    return schema


def _describe(prop_schema: dict[str, Any] | None, root: dict[str, Any]) -> str:
    if not prop_schema:
        return ""
    text = prop_schema.get("description") or _resolve(prop_schema, root).get("description", "")
    return f" ({text.rstrip('.')})" if text else ""


def _suggest(word: str, options: list[str]) -> str:
    close = closest_name(word, options)
    return f"; did you mean '{close}'?" if close else ""


def _where(path: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in path) if path else "the top level"


LARGE_ENTRIES = 300
"""Above this many entries the entry-by-entry path is used."""

# Where the entries of an animation set live: (top-level key, definition of one entry).
_GROUPS = (("stances", "stance"), ("transfers", "transfer"), ("direct", "direct"), ("clips", "clip"))


def entry_count(data: Any) -> int:
    """How many entries (stances, transfers, direct transitions, clips) a document holds."""
    if not isinstance(data, dict):
        return 0
    return sum(len(v) for k, _ in _GROUPS if isinstance(v := data.get(k), (dict, list)))


@lru_cache(maxsize=16)
def _fast(name: str, definition: str | None) -> Any:
    """A compiled yes/no validator for the whole schema without entries, or for one definition."""
    import fastjsonschema

    return fastjsonschema.compile(_subschema(name, definition))


@lru_cache(maxsize=16)
def _detailed(name: str, definition: str | None) -> Any:
    import jsonschema

    sub = _subschema(name, definition)
    return jsonschema.validators.validator_for(load_schema(name))(sub)


def _subschema(name: str, definition: str | None) -> dict[str, Any]:
    root = load_schema(name)
    if definition is not None:
        return {"$schema": root["$schema"], "definitions": root["definitions"],
                "$ref": f"#/definitions/{definition}"}
    shallow = json.loads(json.dumps(root))
    for key, _ in _GROUPS:
        prop = shallow["properties"][key]
        if "additionalProperties" in prop:
            prop["additionalProperties"] = {}
        if "items" in prop:
            prop["items"] = {}
    return shallow


def _errors(name: str, definition: str | None, instance: Any) -> list[Any]:
    import fastjsonschema

    try:
        _fast(name, definition)(instance)
        return []
    except fastjsonschema.JsonSchemaException:
        return list(_detailed(name, definition).iter_errors(instance))


def check(doc: Document, name: str = "animset") -> list[Finding]:
    """All schema errors of ``doc`` as findings with positions (loader-reported paths skipped)."""
    root = load_schema(name)
    if name != "animset" or entry_count(doc.data) <= LARGE_ENTRIES:
        located = [(tuple(e.absolute_path), e) for e in _validator(name).iter_errors(doc.data)]
    else:
        located = [(tuple(e.absolute_path), e) for e in _errors(name, None, doc.data)]
        data = doc.data if isinstance(doc.data, dict) else {}
        for key, definition in _GROUPS:
            group = data.get(key)
            wanted = list if key == "direct" else dict  # the wrong container is a top-level error
            if not isinstance(group, wanted):
                continue
            items = group.items() if isinstance(group, dict) else enumerate(group)
            for entry_key, entry in items:
                for error in _errors(name, definition, entry):
                    located.append(((key, entry_key, *error.absolute_path), error))
    findings: list[Finding] = []
    for path, error in located:
        if path in doc.trap_paths:
            continue
        findings.extend(_to_findings(error, path, doc, root))
    return findings


def _finding(doc: Document, path: tuple[Any, ...], message: str, key: bool = False) -> Finding:
    mark = doc.mark(path, key=key)
    return Finding(rule=RULE, severity=Severity.ERROR, message=message, file=doc.file,
                   line=mark.line, column=mark.column, path=path)


def _to_findings(error: Any, path: tuple[Any, ...], doc: Document,
                 root: dict[str, Any]) -> list[Finding]:
    keyword = error.validator
    schema = _resolve(error.schema, root) if isinstance(error.schema, dict) else {}
    instance = error.instance
    if keyword == "additionalProperties" and isinstance(instance, dict):
        known = list(schema.get("properties", {}))
        extras = [k for k in instance if k not in known]
        return [
            replace(_finding(doc, (*path, k), f"unknown key '{k}' in {_where(path)}; expected one of: "
                             f"{', '.join(known)}{_suggest(str(k), known)}", key=True),
                    suggestion=closest_name(str(k), known))
            for k in extras
        ]
    if keyword == "required":
        missing = error.message.split("'")[1] if "'" in error.message else str(error.validator_value)
        prop = schema.get("properties", {}).get(missing)
        return [_finding(doc, path, f"{_where(path)} is missing '{missing}'"
                         f"{_describe(prop, root)}; add it")]
    if keyword == "propertyNames":
        return [_finding(doc, (*path, instance), f"'{instance}' is not a valid name: use letters, "
                         "digits, '_', '-' or '.', starting with a letter or '_'", key=True)]
    if keyword == "enum":
        options = [str(o) for o in error.validator_value]
        return [replace(_finding(doc, path, f"{_where(path)} is {instance!r}; expected one of: "
                                 f"{', '.join(options)}{_suggest(str(instance), options)}"),
                        suggestion=closest_name(str(instance), options))]
    if keyword == "type":
        expected = error.validator_value
        expected = " or ".join(expected) if isinstance(expected, list) else expected
        article = "an" if str(expected)[0] in "aeiou" else "a"
        shown = _short(instance) if path else ""  # a whole file's text (a link to /etc/passwd) is never quoted
        return [_finding(doc, path, f"{_where(path)} must be {article} {expected}, "
                         f"not {_kind(instance)} {shown}".rstrip())]
    if keyword == "pattern" and path and path[-1] == "source":
        return [_finding(doc, path, f"{_where(path)}: '{instance}' has a control character (a NUL byte, a "
                         "newline, ...); a file name has none")]
    if keyword == "pattern":
        return [_finding(doc, path, f"{_where(path)}: '{instance}' is not a valid name: use letters, "
                         "digits, '_', '-' or '.', starting with a letter or '_'")]
    if keyword in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        bound = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">",
                 "exclusiveMaximum": "<"}[keyword]
        return [_finding(doc, path, f"{_where(path)} is {instance}; it must be {bound} "
                         f"{error.validator_value}")]
    if keyword in ("minItems", "maxItems"):
        count = len(instance) if isinstance(instance, list) else 0
        if keyword == "minItems":
            text = f"needs at least {error.validator_value} item(s), has {count}"
        else:
            text = f"takes at most {error.validator_value} item(s), has {count}"
        return [_finding(doc, path, f"{_where(path)} {text}")]
    if keyword in ("minProperties", "maxProperties") and path and path[-1] in ("to", "from"):
        return [_finding(doc, path, f"{_where(path)} must name exactly one state: "
                         "{stance: NAME} or {transfer: NAME}")]
    if keyword == "minProperties":
        return [_finding(doc, path, f"{_where(path)} must not be empty")]
    return [_finding(doc, path, f"{_where(path)}: {error.message}")]


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "the text"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return "empty (null)"


def _short(value: Any) -> str:
    if isinstance(value, (dict, list)) or value is None:
        return ""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
