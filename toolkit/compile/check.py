"""Compiled tables validated on load: a damaged or hostile tables file never reaches the planner.

``load_tables`` (exported by ``toolkit.compile``) reads the file with the one input reader (a
regular file, at most ``MAX_TABLES_BYTES``), refuses an npz archive whose members would decompress
past ``MAX_UNPACKED_BYTES`` (a zip bomb is refused from the archive's directory, before anything is
inflated), parses it, then ``check_tables`` checks what ``schemas/tables.schema.json`` says and the
invariants the planner relies on:

- sizes: every column has one row per state or clip (pairs two values, curves ``CURVE_SAMPLES``),
  every index list has one row per state or clip, routes are states x states;
- indices in range: a clip's states, a state's stance (a stance), the default state (a stance),
  candidate, ``then`` and fail-safe items (clips), routes' first clips (-1 or a clip leaving the
  row's state); enum codes (kinds, feet, flags) among their values;
- figures finite (no NaN, no infinity except a route's cost where there is no route), durations,
  speeds and cycle lengths of gaits positive, spaces, distances and rates not negative, limits
  ordered (low <= high, both positive), routes' costs 0 on the diagonal and consistent with their
  first clip (the cost of the clip plus the cost of the rest), so that following a route ends;
- figures plausible: V001's ranges (``toolkit.plausible``, one table) on speeds, cycles, distances,
  limits, durations, spaces and angles (a gait speed of 1e-300 would plan a move of 1e301 s);
- names unique (a clip or state name twice would make lookups by name ambiguous).

Any violation is ``InputError("FILE: damaged tables file: WHAT")`` (exit 2). Integer columns that do
not fit their type are refused where they are cast (``tables._cast``), so 2**40 is not read as 0.
"""

from __future__ import annotations

import io
import math
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from .. import plausible as P
from ..errors import InputError
from .tables import (
    ACTION_KINDS,
    CLIP_KINDS,
    CURVE_SAMPLES,
    FEET,
    PAIR_COLUMNS,
    ROUTE_METRICS,
    STATE_KINDS,
    TRANSFER_KINDS,
    Csr,
    Tables,
    tables_from_json,
    tables_from_npz,
)

MAX_TABLES_BYTES = 512 * 1024 * 1024
"""Largest tables file read (JSON or npz)."""
MAX_UNPACKED_BYTES = 1024 * 1024 * 1024
"""Largest total the members of an npz archive may decompress to."""
MAX_MEMBERS = 64
"""An npz tables file has 34 members."""
ROUTE_TOLERANCE = 1e-6
"""Relative slack of a route cost against its first clip plus the rest (rounding of the sums)."""


class Damaged(Exception):
    """One violated invariant; ``load_tables`` turns it into the file's InputError."""


def load_tables(path: str | Path) -> Tables:
    """Load compiled tables (JSON or npz, told apart by content), check their format version and
    validate them: a damaged file is ``InputError`` "FILE: damaged tables file: WHAT"."""
    from ..io import read_input

    path = Path(path)
    where = str(path)
    if not path.exists() and not path.is_symlink():
        raise InputError(f"{path}: no such tables file; compile one with `locomo compile`")
    data = read_input(path, "tables file", MAX_TABLES_BYTES)
    try:
        if data[:4] == b"PK\x03\x04":
            try:
                check_archive(data)
            except InputError as exc:
                raise InputError(f"{where}: {exc}") from None
            tables = tables_from_npz(data, where)
        else:
            tables = tables_from_json(data, where)
    except Damaged as exc:
        raise InputError(f"{where}: damaged tables file: {exc}") from None
    except RecursionError:
        raise InputError(f"{where}: damaged tables file: nested too deeply") from None
    except (OverflowError, MemoryError) as exc:
        raise InputError(f"{where}: damaged tables file: a value out of range ({type(exc).__name__})") from None
    return checked(tables, where)


def checked(tables: Tables, where: str = "<tables>") -> Tables:
    """``tables`` if they are sound, else ``InputError`` "WHERE: damaged tables file: ..."."""
    try:
        check_tables(tables)
    except Damaged as exc:
        raise InputError(f"{where}: damaged tables file: {exc}") from None
    return tables


def check_archive(data: bytes) -> None:
    """Refuse an npz whose directory promises too many members or too many bytes."""
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = archive.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise InputError(f"not an npz tables file: {exc}") from None
    if len(members) > MAX_MEMBERS:
        raise Damaged(f"{len(members)} members in the archive; tables have at most {MAX_MEMBERS}")
    total = sum(m.file_size for m in members)
    if total > MAX_UNPACKED_BYTES:
        raise Damaged(f"the archive unpacks to {total:,} bytes, more than {MAX_UNPACKED_BYTES:,} (a zip bomb?)")


# -- the invariants ------------------------------------------------------------------------------

def _need(ok: Any, message: str) -> None:
    if not bool(ok):
        raise Damaged(message)


def _shape(name: str, array: np.ndarray, shape: tuple[int, ...]) -> None:
    _need(array.shape == shape, f"{name} has shape {array.shape}, expected {shape}")


def _finite(name: str, array: np.ndarray) -> None:
    bad = ~np.isfinite(array)
    if bad.any():
        raise Damaged(f"{name} has a value that is not a finite number (row {int(np.argwhere(bad)[0][0])})")


def _within(name: str, array: np.ndarray, low: float, high: float) -> None:
    if array.size:
        lo, hi = array.min(), array.max()
        _need(lo >= low and hi <= high, f"{name} has a value out of range ({lo if lo < low else hi}; "
              f"expected {low} to {high})")


def _plausible(name: str, array: np.ndarray, rng: P.Plausible, zero_ok: bool) -> None:
    """Every value of ``array`` inside the range V001 applies to the same figure of a set."""
    size = np.abs(array)
    bad = ~((size >= rng.low) & (size <= rng.high))
    if zero_ok:
        bad &= size != 0
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        raise Damaged(f"{name} row {row} is {float(array.reshape(array.shape[0], -1)[row].flat[0]):g} "
                      f"{rng.unit}".rstrip() + f": implausible for {rng.what}; a character's figures lie between "
                      f"{rng.low:.3g} and {rng.high:g} {rng.unit}".rstrip())


# The compiled columns V001's ranges apply to: (group, column, range, 0 allowed); a stance has no
# speed, cycle or rate limit (0), a clip of no space 0.
TABLE_RANGES: tuple[tuple[str, str, P.Plausible, bool], ...] = (
    ("states", "speed", P.SPEED, True), ("states", "cycle_length", P.CYCLE, True),
    ("states", "distance", P.DISTANCE, True), ("states", "speed_scale", P.SPEED_SCALE, False),
    ("states", "playback_rate", P.PLAYBACK_RATE, False), ("states", "rate_change_per_s", P.RATE_CHANGE, True),
    ("clips", "duration", P.DURATION, False), ("clips", "space", P.SPACE, True),
    ("clips", "direction", P.ANGLE, True), ("clips", "turn", P.ANGLE, True),
)


def _text(name: str, value: Any) -> None:
    _need(isinstance(value, str), f"{name} is not a string")


def _csr(name: str, csr: Csr, rows: int, items_below: int) -> None:
    _shape(f"{name}.offsets", csr.offsets, (rows + 1,))
    _need(csr.items.ndim == 1, f"{name}.items is not a list")
    offsets = csr.offsets
    _need(offsets[0] == 0 and offsets[-1] == csr.items.shape[0] and bool(np.all(np.diff(offsets) >= 0)),
          f"{name}.offsets do not run from 0 to the number of items in order")
    _within(f"{name}.items", csr.items, 0, items_below - 1)


def check_tables(t: Tables) -> None:
    """Raise ``Damaged`` at the first violated invariant (see the module's docstring)."""
    for name in ("animset", "source_file", "source_sha256", "tool_version"):
        _text(name, getattr(t, name))
    for group in ("state_names", "clip_names"):
        names = getattr(t, group)
        _need(isinstance(names, list) and all(isinstance(n, str) for n in names), f"{group} are not strings")
        seen: set[str] = set()
        for name in names:
            _need(name not in seen, f"{group} name '{name}' twice")
            seen.add(name)
    n, m = len(t.state_names), len(t.clip_names)
    _need(n >= 1, "no states")
    _need(isinstance(t.flags, list) and len(t.flags) == n and all(f is None or isinstance(f, str) for f in t.flags),
          "flags are not one name or null per state")
    _need(isinstance(t.derived, dict), "derived is not a table")
    for key, value in t.derived.items():
        if key.endswith("_clip"):
            _need(value is None or isinstance(value, str), f"derived.{key} is not a clip name")
        elif isinstance(value, list):  # one figure per state (turn_rate_deg_s)
            _need(len(value) == n and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                          and v >= 0 for v in value),
                  f"derived.{key} is not one finite number >= 0 per state")
        else:
            _need(isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
                  and value >= 0, f"derived.{key} is not a finite number >= 0")

    st, cl = t.states, t.clips
    for k, col in st.items():
        _shape(f"states.{k}", col, (n, 2) if k in PAIR_COLUMNS else (n,))
    for k, col in cl.items():
        expected = (m, 2) if k in PAIR_COLUMNS else (m, CURVE_SAMPLES) if k == "progress" else (m,)
        _shape(f"clips.{k}", col, expected)
    for k, col in (*st.items(), *cl.items()):
        if col.dtype.kind == "f":
            _finite(f"{k}", col)

    kind = st["kind"]
    _within("states.kind", kind, 0, len(STATE_KINDS) - 1)
    stances = kind == 0
    transfers = ~stances
    _need(isinstance(t.default_state, int) and 0 <= t.default_state < n and bool(stances[t.default_state]),
          f"default_state {t.default_state} is not a stance")
    _within("states.stance", st["stance"], 0, n - 1)
    _need(bool(np.all(stances[st["stance"]])), "states.stance names a state that is not a stance")
    _need(bool(np.all(st["stance"][stances] == np.flatnonzero(stances))), "a stance's stance is not itself")
    tk = st["transfer_kind"]
    _need(bool(np.all(tk[stances] == -1)), "states.transfer_kind of a stance is not -1")
    _within("states.transfer_kind", tk[transfers], 0, len(TRANSFER_KINDS) - 1)
    gaits = transfers & (tk == 0)
    _need(bool(np.all(st["speed"][gaits] > 0)) and bool(np.all(st["speed"] >= 0)),
          "states.speed is not positive for a gait")
    _need(bool(np.all(st["cycle_length"][gaits] > 0)) and bool(np.all(st["cycle_length"] >= 0)),
          "states.cycle_length is not positive for a gait")
    for k in ("left_phase", "right_phase"):
        _within(f"states.{k}", st[k], 0.0, 1.0)
    for k in ("speed_scale", "playback_rate"):
        pair = st[k]
        _need(bool(np.all(pair > 0)) and bool(np.all(pair[:, 0] <= pair[:, 1])),
              f"states.{k} limits are not positive and ordered (low <= high)")
    for k in ("rate_change_per_s", "distance"):
        _need(bool(np.all(st[k] >= 0)), f"states.{k} is negative")
    for group, k, rng, zero_ok in TABLE_RANGES:
        _plausible(f"{group}.{k}", (st if group == "states" else cl)[k], rng, zero_ok)

    ck = cl["kind"]
    _within("clips.kind", ck, 0, len(CLIP_KINDS) - 1)
    unused = ck == CLIP_KINDS.index("unused")
    for k in ("from", "to"):
        col = cl[k]
        _within(f"clips.{k}", col, -1, n - 1)
        _need(bool(np.all(col[~unused] >= 0)), f"clips.{k} of a used clip is -1")
    _need(bool(np.all(cl["duration"] > 0)), "clips.duration is not positive")
    _need(bool(np.all(cl["space"] >= 0)), "clips.space is negative")
    for k in ("direction", "turn"):
        _within(f"clips.{k}", cl[k], -360.0, 360.0)
    for k in ("entry_foot", "exit_foot"):
        _within(f"clips.{k}", cl[k], -1, len(FEET) - 1)
    for k in ("final", "loop", "has_curve"):
        _within(f"clips.{k}", cl[k], 0, 1)

    _csr("candidates", t.candidates, n, m)
    actions = np.isin(ck, ACTION_KINDS)
    for i in range(n):  # the candidate list of a state holds action clips leaving it
        row = t.candidates.row(i)
        if row.size:
            _need(bool(np.all(actions[row])) and bool(np.all(cl["from"][row] == i)),
                  f"candidates of state {i} name a clip that does not leave it")
    _csr("then", t.then, m, m)
    _csr("failsafe.turn", t.failsafe_turn, n, m)
    _csr("failsafe.step", t.failsafe_step, n, m)

    _need(isinstance(t.route_next, dict) and isinstance(t.route_cost, dict)
          and set(t.route_next) >= set(ROUTE_METRICS) and set(t.route_cost) >= set(ROUTE_METRICS),
          "routes miss a metric")
    for metric in ROUTE_METRICS:
        _check_routes(metric, t.route_next[metric], t.route_cost[metric], cl, n, m,
                      cl["duration"] if metric == "time" else cl["space"])


def _check_routes(metric: str, nxt: np.ndarray, cost: np.ndarray, cl: dict[str, np.ndarray], n: int, m: int,
                  weight: np.ndarray) -> None:
    name = f"routes.{metric}"
    _shape(f"{name}.next_clip", nxt, (n, n))
    _shape(f"{name}.cost", cost, (n, n))
    _within(f"{name}.next_clip", nxt, -1, m - 1)
    _need(not np.isnan(cost).any() and bool(np.all(cost >= 0)) and not np.isneginf(cost).any(),
          f"{name}.cost has a negative or NaN cost")
    _need(bool(np.all(np.diagonal(cost) == 0)) and bool(np.all(np.diagonal(nxt) == -1)),
          f"{name}: a state's route to itself is not empty")
    has = nxt >= 0
    off = ~np.eye(n, dtype=bool)
    _need(bool(np.all(np.isfinite(cost[has]))) and bool(np.all(np.isinf(cost[~has & off]))),
          f"{name}: a route's cost and its first clip disagree (a route without a cost or a cost without a route)")
    rows, cols = np.nonzero(has)
    first = nxt[rows, cols]
    _need(bool(np.all(cl["from"][first] == rows)), f"{name}: a route's first clip does not leave its state")
    after = cl["to"][first]
    # The cost of a route is its first clip's plus the cost of the rest: a route cannot loop.
    rest = cost[after, cols]
    total = weight[first] + rest
    _need(bool(np.all(np.isfinite(rest))) and bool(np.all(np.abs(total - cost[rows, cols]) <= ROUTE_TOLERANCE
                                                           * np.maximum(1.0, cost[rows, cols]))),
          f"{name}: a route's cost is not its first clip's plus the rest")
    _need(bool(np.all(weight[first] > 0)) or _walks_end(nxt, cl["to"], rows, cols),
          f"{name}: following a route does not end")


def _walks_end(nxt: np.ndarray, to: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> bool:
    """Zero-cost steps (clips of no space): following every route ends within n steps."""
    n = nxt.shape[0]
    here = rows.copy()
    for _ in range(n + 1):
        moving = here != cols
        if not moving.any():
            return True
        step = nxt[here[moving], cols[moving]]
        if (step < 0).any():
            return False
        here[moving] = to[step]
    return False
