"""Compiled tables: what the planner and engine runtimes read instead of designer YAML.

One ``Tables`` object holds numpy columns: states, clips, candidate lists, routes, fail-safes and
derived figures. It serialises to deterministic JSON (``schemas/tables.schema.json``) or to a
deterministic ``.npz`` (fixed zip timestamps, no pickles), and loads back from either.

This module imports neither YAML nor the validator: a runtime needs nothing else.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..kinds import ClipKind, Foot, StateKind, TransferKind

FORMAT = "locomo-tables"
FORMAT_VERSION = 2
CURVE_SAMPLES = 17

# The names of the kind codes, in code order, from the one definition (toolkit/kinds.py).
STATE_KINDS = tuple(k.name.lower() for k in StateKind)
CLIP_KINDS = tuple(k.name.lower() for k in ClipKind)
FEET = tuple(k.label for k in Foot)
TRANSFER_KINDS = tuple(k.name.lower() for k in TransferKind)
ACTION_KINDS = (ClipKind.PRETRANSFER, ClipKind.POSTTRANSFER, ClipKind.STANCE, ClipKind.DIRECT)
"""Clip kinds that move the character between states."""
ROUTE_METRICS = ("time", "space")

# Column name -> dtype, in the order they are written. Indices are -1 where nothing applies.
STATE_COLUMNS: dict[str, str] = {
    "kind": "int8", "stance": "int32", "transfer_kind": "int8", "speed": "float64",
    "cycle_length": "float64", "left_phase": "float64", "right_phase": "float64",
    "speed_scale": "float64", "playback_rate": "float64", "rate_change_per_s": "float64",
    "distance": "float64",
}
CLIP_COLUMNS: dict[str, str] = {
    "kind": "int8", "from": "int32", "to": "int32", "direction": "float64", "turn": "float64",
    "displacement": "float64", "space": "float64", "duration": "float64", "entry_foot": "int8",
    "exit_foot": "int8", "final": "int8", "loop": "int8", "has_curve": "int8", "progress": "float64",
}
PAIR_COLUMNS = {"left_phase", "right_phase", "speed_scale", "playback_rate", "displacement"}


@dataclass
class Csr:
    """A list of index lists: row i is ``items[offsets[i]:offsets[i+1]]``."""

    offsets: np.ndarray
    items: np.ndarray

    def row(self, i: int) -> np.ndarray:
        return self.items[self.offsets[i]:self.offsets[i + 1]]

    @classmethod
    def from_rows(cls, rows: list[list[int]]) -> Csr:
        offsets = np.zeros(len(rows) + 1, dtype=np.int32)
        offsets[1:] = np.cumsum([len(r) for r in rows]) if rows else []
        items = np.array([i for r in rows for i in r], dtype=np.int32)
        return cls(offsets, items)

    def to_json(self) -> dict[str, list[int]]:
        return {"offsets": self.offsets.tolist(), "items": self.items.tolist()}


@dataclass
class Tables:
    """Everything the planner needs, as arrays. Build with the compiler or ``load_tables``."""

    animset: str
    source_file: str
    source_sha256: str
    tool_version: str
    state_names: list[str]
    clip_names: list[str]
    states: dict[str, np.ndarray]
    clips: dict[str, np.ndarray]
    flags: list[str | None]
    """Per state: the path flag that asks for a traversal (None for others)."""
    default_state: int
    candidates: Csr
    """Per state: action clips leaving it, sorted by (kind, space, duration, name)."""
    then: Csr
    """Per clip: the clips that must follow a not-final posttransfer."""
    failsafe_turn: Csr
    failsafe_step: Csr
    route_next: dict[str, np.ndarray]
    """Per metric: [from, to] -> first clip of the best route (-1: none, or from == to)."""
    route_cost: dict[str, np.ndarray]
    """Per metric: [from, to] -> total duration (s) or space (m) of the best route (inf: none)."""
    derived: dict[str, Any]
    _next_lists: dict[str, list[list[int]]] = field(default_factory=dict, repr=False)
    _to_list: list[int] = field(default_factory=list, repr=False)

    # -- look-ups ---------------------------------------------------------------------------
    def state_index(self, name: str, kind: str | None = None) -> int:
        """Index of a state by name (``stance:stand`` or ``stand``)."""
        if ":" in name:
            kind, name = name.split(":", 1)
        for i, n in enumerate(self.state_names):
            if n == name and (kind is None or STATE_KINDS[int(self.states["kind"][i])] == kind):
                return i
        raise KeyError(name)

    def clip_index(self, name: str) -> int:
        return self.clip_names.index(name)

    def route(self, source: int, target: int, by: str = "time") -> list[int]:
        """Clip indices of the best route from state ``source`` to ``target`` ([] if equal).

        Raises ``LookupError`` when there is no route.
        """
        # Plain lists: indexing a numpy matrix one cell at a time is slower than a list of lists.
        table = self._next_lists.get(by)
        if table is None:
            table = self._next_lists[by] = self.route_next[by].tolist()
        if not self._to_list:
            self._to_list = self.clips["to"].tolist()
        to_state = self._to_list
        steps: list[int] = []
        here = source
        while here != target:
            clip = table[here][target]
            if clip < 0:
                raise LookupError(f"no route from {self.state_names[source]} to {self.state_names[target]}")
            steps.append(clip)
            here = to_state[clip]
            if len(steps) > len(self.state_names):
                raise LookupError("route table has a cycle")  # cannot happen for compiled tables
        return steps

    # -- serialisation ------------------------------------------------------------------------
    def header(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "tool": {"name": "locomo", "version": self.tool_version},
            "source": {"file": self.source_file, "sha256": self.source_sha256},
            "animset": self.animset,
            "enums": {"state_kind": list(STATE_KINDS), "clip_kind": list(CLIP_KINDS),
                      "foot": list(FEET), "transfer_kind": list(TRANSFER_KINDS),
                      "route_metric": list(ROUTE_METRICS)},
            "default_state": self.default_state,
            "state_names": self.state_names,
            "clip_names": self.clip_names,
            "flags": self.flags,
            "derived": self.derived,
        }

    def to_json_bytes(self) -> bytes:
        doc = self.header()
        doc["states"] = {k: _jsonable(self.states[k]) for k in STATE_COLUMNS}
        doc["clips"] = {k: _jsonable(self.clips[k]) for k in CLIP_COLUMNS}
        doc["candidates"] = self.candidates.to_json()
        doc["then"] = self.then.to_json()
        doc["failsafe"] = {"turn": self.failsafe_turn.to_json(), "step": self.failsafe_step.to_json()}
        # The n x n route matrices are written by _json_matrix (the same bytes json.dumps writes, in a
        # fraction of the time and memory: 2,000 states are 16 million numbers): placeholders first.
        matrices = [a for m in ROUTE_METRICS for a in (self.route_next[m], self.route_cost[m])]
        doc["routes"] = {m: {"next_clip": f"@@matrix{2 * i}@@", "cost": f"@@matrix{2 * i + 1}@@"}
                         for i, m in enumerate(ROUTE_METRICS)}
        text = json.dumps(doc, indent=1, sort_keys=True, ensure_ascii=False, allow_nan=False) + "\n"
        parts = []
        pieces = text.split('"@@matrix')  # in the order sort_keys wrote them
        parts.append(pieces[0])
        for piece in pieces[1:]:
            number, rest = piece.split('@@"', 1)
            parts.append(_json_matrix(matrices[int(number)], _indent_of(parts[-1])))
            parts.append(rest)
        return "".join(parts).encode()

    def to_npz_bytes(self) -> bytes:
        arrays: dict[str, np.ndarray] = {
            "header": np.array(json.dumps(self.header(), sort_keys=True, allow_nan=False)),
        }
        for k in STATE_COLUMNS:
            arrays[f"states.{k}"] = self.states[k]
        for k in CLIP_COLUMNS:
            arrays[f"clips.{k}"] = self.clips[k]
        for name, csr in (("candidates", self.candidates), ("then", self.then),
                          ("failsafe.turn", self.failsafe_turn), ("failsafe.step", self.failsafe_step)):
            arrays[f"{name}.offsets"] = csr.offsets
            arrays[f"{name}.items"] = csr.items
        for m in ROUTE_METRICS:
            arrays[f"routes.{m}.next_clip"] = self.route_next[m]
            arrays[f"routes.{m}.cost"] = self.route_cost[m]
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name in sorted(arrays):
                member = io.BytesIO()
                np.lib.format.write_array(member, np.ascontiguousarray(arrays[name]), allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                archive.writestr(info, member.getvalue())
        return buffer.getvalue()

    def to_bytes(self, fmt: str) -> bytes:
        return self.to_npz_bytes() if fmt == "npz" else self.to_json_bytes()


def _indent_of(head: str) -> int:
    """The indentation of the last line of ``head`` (where a placeholder's key is written)."""
    line = head.rsplit("\n", 1)[-1]
    return len(line) - len(line.lstrip(" "))


def _json_matrix(array: np.ndarray, depth: int) -> str:
    """A 2-D array as ``json.dumps(array.tolist(), indent=1)`` would write it at indentation
    ``depth`` (infinities as null, as ``_jsonable``); NaN is refused, as ``allow_nan=False`` does."""
    if array.ndim != 2 or array.shape[0] == 0:
        return json.dumps(_jsonable(array), indent=1).replace("\n", "\n" + " " * depth)
    floats = array.dtype.kind == "f"
    if floats and np.isnan(array).any():
        raise ValueError("Out of range float values are not JSON compliant")
    number_sep = ",\n" + " " * (depth + 2)
    rows = []
    for row in array.tolist():
        if not row:
            rows.append("[]")
            continue
        body = number_sep.join(map(repr if floats else str, row))
        if floats:
            body = body.replace("-inf", "null").replace("inf", "null")
        rows.append("[\n" + " " * (depth + 2) + body + "\n" + " " * (depth + 1) + "]")
    inner = "\n" + " " * (depth + 1)
    return "[" + inner + ("," + inner).join(rows) + "\n" + " " * depth + "]"


def _jsonable(array: np.ndarray) -> Any:
    """Arrays as JSON lists; infinities (no route) as null."""
    values = array.tolist()
    if array.dtype.kind == "f" and not np.isfinite(array).all():
        return _nan_to_none(values)
    return values


def _nan_to_none(value: Any) -> Any:
    if isinstance(value, list):
        return [_nan_to_none(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _from_json_floats(value: Any) -> np.ndarray:
    return np.array(_none_to_inf(value), dtype=np.float64)


def _none_to_inf(value: Any) -> Any:
    if isinstance(value, list):
        return [_none_to_inf(v) for v in value]
    return np.inf if value is None else value


def _check_header(header: dict[str, Any], where: str) -> None:
    if not isinstance(header, dict):
        raise InputError(f"{where}: not a locomo tables file")
    if header.get("format") != FORMAT:
        raise InputError(f"{where}: not a locomo tables file (format is {header.get('format')!r})")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise InputError(f"{where}: tables format version {version!r}, this locomo reads version "
                         f"{FORMAT_VERSION}; recompile with `locomo compile`")


def _cast(values: Any, dtype: str) -> np.ndarray:
    """A column as ``dtype``, or ValueError when its values are not of that kind or do not fit it
    (a cast would wrap 2**40 to 0 and read 1.5 as 1)."""
    array = np.asarray(values)
    target = np.dtype(dtype)
    if array.size and array.dtype.kind not in ("iu" if target.kind == "i" else "iuf"):
        raise ValueError(f"a column of {array.dtype} values where {dtype} values belong")
    if target.kind == "i" and array.size:
        info = np.iinfo(target)
        if array.min() < info.min or array.max() > info.max:
            raise ValueError(f"a value out of range for {dtype}")
    return array.astype(target, copy=False)


def _index(value: Any) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise TypeError(f"an index must be an integer, not {value!r}")
    return value


def _build(header: dict[str, Any], columns: dict[str, np.ndarray], where: str) -> Tables:
    try:
        n_states, n_clips = len(header["state_names"]), len(header["clip_names"])
        states = {k: _cast(columns[f"states.{k}"], v) for k, v in STATE_COLUMNS.items()}
        clips = {k: _cast(columns[f"clips.{k}"], v) for k, v in CLIP_COLUMNS.items()}
        for group, table, size in (("states", states, n_states), ("clips", clips, n_clips)):
            for k, col in table.items():
                if col.shape[0] != size:
                    raise InputError(f"{where}: column {group}.{k} has {col.shape[0]} rows, expected {size}")

        def csr(name: str) -> Csr:
            return Csr(_cast(columns[f"{name}.offsets"], "int32"), _cast(columns[f"{name}.items"], "int32"))

        return Tables(
            animset=header["animset"], source_file=header["source"]["file"],
            source_sha256=header["source"]["sha256"], tool_version=header["tool"]["version"],
            state_names=list(header["state_names"]), clip_names=list(header["clip_names"]),
            states=states, clips=clips, flags=list(header["flags"]), default_state=_index(header["default_state"]),
            candidates=csr("candidates"), then=csr("then"), failsafe_turn=csr("failsafe.turn"),
            failsafe_step=csr("failsafe.step"),
            route_next={m: _cast(columns[f"routes.{m}.next_clip"], "int32") for m in ROUTE_METRICS},
            route_cost={m: _cast(columns[f"routes.{m}.cost"], "float64") for m in ROUTE_METRICS},
            derived=dict(header["derived"]),
        )
    except (KeyError, TypeError, ValueError, OverflowError) as exc:
        raise InputError(f"{where}: damaged tables file ({type(exc).__name__}: {exc})") from None


def tables_from_json(data: bytes, where: str = "<tables>") -> Tables:
    from ..io import load_json

    doc = load_json(data, where)  # the one JSON reader: 5,000-digit integers, NaN, overflow refused
    if not isinstance(doc, dict):
        raise InputError(f"{where}: not a locomo tables file")
    _check_header(doc, where)
    try:
        columns: dict[str, Any] = {}
        for k in STATE_COLUMNS:
            columns[f"states.{k}"] = _from_json_floats(doc["states"][k]) if STATE_COLUMNS[k] == "float64" \
                else doc["states"][k]
        for k in CLIP_COLUMNS:
            columns[f"clips.{k}"] = doc["clips"][k]
        for name, node in (("candidates", doc["candidates"]), ("then", doc["then"]),
                           ("failsafe.turn", doc["failsafe"]["turn"]), ("failsafe.step", doc["failsafe"]["step"])):
            columns[f"{name}.offsets"] = node["offsets"]
            columns[f"{name}.items"] = node["items"]
        for m in ROUTE_METRICS:
            columns[f"routes.{m}.next_clip"] = doc["routes"][m]["next_clip"]
            columns[f"routes.{m}.cost"] = _from_json_floats(doc["routes"][m]["cost"])
    except (KeyError, TypeError) as exc:
        raise InputError(f"{where}: damaged tables file (missing {exc})") from None
    except (ValueError, OverflowError) as exc:
        raise InputError(f"{where}: damaged tables file ({exc})") from None
    return _build(doc, columns, where)


def tables_from_npz(data: bytes, where: str = "<tables>") -> Tables:
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            columns = {name: npz[name] for name in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise InputError(f"{where}: not an npz tables file: {exc}") from None
    from ..io import load_json

    try:
        text = str(columns.pop("header").reshape(-1)[0])
    except (KeyError, IndexError):
        raise InputError(f"{where}: not a locomo tables file (no header)") from None
    header = load_json(text, f"{where} (header)")
    _check_header(header, where)
    return _build(header, columns, where)
