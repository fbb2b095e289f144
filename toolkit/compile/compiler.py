"""The compiler: a validated animation set becomes the planner's tables.

States (stances, then transfers, in file order) and clips (in ``clips:`` order) become numeric
columns; each state gets its candidate list sorted for the planner's search; best routes between
every pair of states are precomputed by time and by space (Dijkstra from every state, then the
first clip of a least route, ties broken by clip order, so the result is deterministic); fail-safe
lists and derived figures are copied.

Not-final posttransfers are left out of the routes: a route must be playable clip after clip, and
a not-final clip is only playable with its follow-up, which the planner chooses itself.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import __version__
from ..animset.derived import largest_space, min_segment_length
from ..animset.model import AnimSet, Direct, Post, StanceChange, Start, StateRef, action_source, action_target
from ..errors import FindingsError, InputError
from .tables import CLIP_KINDS, CURVE_SAMPLES, FEET, ROUTE_METRICS, STATE_KINDS, TRANSFER_KINDS, Csr, Tables

_KIND = {name: i for i, name in enumerate(CLIP_KINDS)}
_FOOT = {name: i for i, name in enumerate(FEET)}


def _action_kind(action: object) -> int:
    if isinstance(action, Start):
        return _KIND["pretransfer"]
    if isinstance(action, Post):
        return _KIND["posttransfer"]
    if isinstance(action, StanceChange):
        return _KIND["stance"]
    assert isinstance(action, Direct)
    return _KIND["direct"]


MAX_STATES = 2048
"""Most states a set may have to compile: the tables hold a route between every pair of states
(2,048 states: 4.2 million pairs per metric, about 200 MB of JSON; measured in docs/benchmarks.md)."""
ROUTE_SLACK = 1e-9
"""Relative slack within which two route costs are equal (sums of the same clips in another order)."""


def all_pairs_routes(n: int, edges: list[tuple[int, int, float, int]]) -> tuple[np.ndarray, np.ndarray]:
    """Best routes between all pairs of ``n`` states.

    ``edges`` are (from, to, weight, clip), weights positive. Returns (cost, next_clip): cost[i, j]
    is the least total weight from i to j (inf when unreachable, 0 on the diagonal); next_clip[i, j]
    the first clip of such a route (-1 when none or i == j): among the clips that start a least
    route, the one of lowest index, so the result is deterministic.

    Costs come from Dijkstra's search from every state (scipy, O(n E log n)); the first clips from
    one pass over each state's clips against the cost matrix (O(E n)). Floyd-Warshall, O(n^3), took
    136 s and 2.3 GB for 2,000 states.
    """
    cost = np.full((n, n), np.inf)
    nxt = np.full((n, n), -1, dtype=np.int32)
    best: dict[tuple[int, int], tuple[float, int]] = {}
    for u, v, w, clip in edges:
        if u != v and ((u, v) not in best or (w, clip) < best[(u, v)]):
            best[(u, v)] = (w, clip)
    np.fill_diagonal(cost, 0.0)
    if not best:
        return cost, nxt
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    pairs = sorted(best.items(), key=lambda item: item[1][1])  # by clip index
    src = np.array([u for (u, _v), _ in pairs], dtype=np.int64)
    dst = np.array([v for (_u, v), _ in pairs], dtype=np.int64)
    weight = np.array([w for _, (w, _c) in pairs], dtype=np.float64)
    first = np.array([c for _, (_w, c) in pairs], dtype=np.int32)
    graph = csr_matrix((weight, (src, dst)), shape=(n, n))
    cost = np.asarray(dijkstra(graph, directed=True), dtype=np.float64)
    order = np.argsort(src, kind="stable")  # each state's clips, in clip order
    bounds = np.searchsorted(src[order], np.arange(n + 1))
    for i in range(n):
        mine = order[bounds[i]:bounds[i + 1]]
        if mine.size == 0:
            continue
        through = weight[mine, None] + cost[dst[mine], :]  # clip first, then the best from where it ends
        target = cost[i]
        starts = through <= target + ROUTE_SLACK * np.maximum(1.0, target)
        starts &= np.isfinite(through)
        found = starts.any(axis=0)
        found[i] = False
        nxt[i, found] = first[mine[np.argmax(starts[:, found], axis=0)]]
    return cost, nxt


def compile_animset(animset: AnimSet, source_bytes: bytes, source_name: str,
                    folder: str | os.PathLike[str] | None = None, allow_sources_outside: bool = False) -> Tables:
    """Tables for a validated set. ``source_bytes`` is hashed into the output; with the set's
    ``folder``, clips that name a motion-capture source get their measured root-motion curve (sources
    resolved as the validator does: outside the folder only if the project allows it, M003)."""
    states = animset.states()
    index = {s: i for i, s in enumerate(states)}
    n = len(states)
    if n > MAX_STATES:
        raise InputError(f"{source_name}: {n:,} states (stances and transfers); compiled tables hold a route "
                         f"between every pair of states and are limited to {MAX_STATES:,} states")
    clip_names = list(animset.clips)
    clip_index = {c: i for i, c in enumerate(clip_names)}
    m = len(clip_names)

    st: dict[str, np.ndarray] = {
        "kind": np.array([STATE_KINDS.index(s.kind) for s in states], dtype=np.int8),
        "stance": np.full(n, -1, dtype=np.int32),
        "transfer_kind": np.full(n, -1, dtype=np.int8),
        "speed": np.zeros(n), "cycle_length": np.zeros(n),
        "left_phase": np.zeros((n, 2)), "right_phase": np.zeros((n, 2)),
        "speed_scale": np.ones((n, 2)), "playback_rate": np.ones((n, 2)),
        "rate_change_per_s": np.zeros(n), "distance": np.zeros(n),
    }
    flags: list[str | None] = [None] * n
    for s, i in index.items():
        if s.kind == "stance":
            st["stance"][i] = i
            continue
        t = animset.transfers[s.name]
        st["stance"][i] = index[StateRef("stance", t.stance)]
        st["transfer_kind"][i] = TRANSFER_KINDS.index(t.kind)
        st["speed"][i] = t.speed
        st["cycle_length"][i] = t.cycle.length
        st["left_phase"][i] = t.cycle.left
        st["right_phase"][i] = t.cycle.right
        st["speed_scale"][i] = t.limits.speed_scale
        st["playback_rate"][i] = t.limits.playback_rate
        st["rate_change_per_s"][i] = t.limits.rate_change_per_s
        st["distance"][i] = t.distance or 0.0
        flags[i] = t.flag

    cl: dict[str, np.ndarray] = {
        "kind": np.full(m, _KIND["unused"], dtype=np.int8),
        "from": np.full(m, -1, dtype=np.int32), "to": np.full(m, -1, dtype=np.int32),
        "direction": np.zeros(m), "turn": np.zeros(m), "displacement": np.zeros((m, 2)),
        "space": np.zeros(m), "duration": np.array([animset.clips[c].duration for c in clip_names]),
        "entry_foot": np.full(m, -1, dtype=np.int8), "exit_foot": np.full(m, -1, dtype=np.int8),
        "final": np.ones(m, dtype=np.int8),
        "loop": np.array([int(animset.clips[c].loop) for c in clip_names], dtype=np.int8),
        "has_curve": np.zeros(m, dtype=np.int8),
        "progress": np.tile(np.linspace(0.0, 1.0, CURVE_SAMPLES), (m, 1)),
    }
    if folder is not None:  # root-motion curves measured from the clips' motion capture
        from ..errors import UsageError
        from ..mocap import BvhError
        from ..validate.sources import resolve

        for c, name in enumerate(clip_names):
            info = animset.clips[name]
            if not info.source:
                continue
            # The validator's resolver: a source outside the folder (M003) is never measured here either.
            source = resolve(source_name, name, str(info.source), info.up, info.unit_scale, info.root,
                             allow_sources_outside, folder=Path(folder))
            if not source.measurable:
                continue
            try:
                measured = source.measure()
            except (BvhError, OSError, UsageError):
                continue  # the validator reports it (M002)
            cl["has_curve"][c] = 1
            cl["progress"][c] = measured.progress
    for stance in animset.stances.values():
        i = index[StateRef("stance", stance.name)]
        for name in stance.idle:
            c = clip_index[name]
            cl["kind"][c], cl["from"][c], cl["to"][c] = _KIND["idle"], i, i
    for transfer in animset.transfers.values():
        i = index[StateRef("transfer", transfer.name)]
        for name in transfer.loop:
            c = clip_index[name]
            cl["kind"][c], cl["from"][c], cl["to"][c] = _KIND["loop"], i, i
    then_rows: list[list[int]] = [[] for _ in range(m)]
    for action in animset.actions():
        c = clip_index[action.clip]
        cl["kind"][c] = _action_kind(action)
        cl["from"][c] = index[action_source(action)]
        cl["to"][c] = index[action_target(action)]
        cl["space"][c] = action.space
        if isinstance(action, Start):
            cl["direction"][c] = action.direction
            cl["exit_foot"][c] = _FOOT[action.exit_foot]
        elif isinstance(action, Post):
            cl["turn"][c] = action.turn
            cl["entry_foot"][c] = _FOOT[action.entry_foot]
            cl["final"][c] = int(action.final)
            then_rows[c] = [clip_index[t] for t in action.then]
        elif isinstance(action, StanceChange):
            cl["turn"][c] = action.turn
        else:
            cl["turn"][c] = action.turn
            cl["displacement"][c] = action.displacement

    action_kinds = {_KIND[k] for k in ("pretransfer", "posttransfer", "stance", "direct")}
    candidate_rows: list[list[int]] = [[] for _ in range(n)]
    for c in range(m):
        if int(cl["kind"][c]) in action_kinds:
            candidate_rows[int(cl["from"][c])].append(c)
    for row in candidate_rows:
        row.sort(key=lambda c: (int(cl["kind"][c]), float(cl["space"][c]), float(cl["duration"][c]),
                                clip_names[c]))

    turn_rows: list[list[int]] = [[] for _ in range(n)]
    step_rows: list[list[int]] = [[] for _ in range(n)]
    for stance in animset.stances.values():
        i = index[StateRef("stance", stance.name)]
        turn_rows[i] = [clip_index[c] for c in stance.failsafe_turn]
        step_rows[i] = [clip_index[c] for c in stance.failsafe_step]

    route_next: dict[str, np.ndarray] = {}
    route_cost: dict[str, np.ndarray] = {}
    for metric in ROUTE_METRICS:
        column = cl["duration"] if metric == "time" else cl["space"]
        edges = [(int(cl["from"][c]), int(cl["to"][c]), float(column[c]), c) for c in range(m)
                 if int(cl["kind"][c]) in action_kinds and cl["final"][c]]
        route_cost[metric], route_next[metric] = all_pairs_routes(n, edges)

    seg = min_segment_length(animset)
    big = largest_space(animset)
    derived = {
        "min_segment_m": seg.value if seg else 0.0,
        "min_segment_clip": seg.clip if seg else None,
        "largest_space_m": big.value if big else 0.0,
        "largest_space_clip": big.clip if big else None,
        "failsafe_turn_tolerance_deg": animset.settings.failsafe_turn_tolerance_deg,
        "failsafe_step_max_m": animset.settings.failsafe_step_max_m,
        "turn_warp_deg": animset.settings.turn_warp_deg,
        "character_radius_m": animset.settings.character_radius_m,
        "stop_warp": animset.settings.stop_warp,
        "turn_rate_deg_s": [0.0 if s.kind == "stance" or animset.transfers[s.name].limits.turn_rate_deg_s is None
                            else animset.transfers[s.name].limits.turn_rate_deg_s for s in states],
    }
    return Tables(
        animset=animset.name, source_file=source_name,
        source_sha256=hashlib.sha256(source_bytes).hexdigest(), tool_version=__version__,
        state_names=[s.name for s in states], clip_names=clip_names, states=st, clips=cl, flags=flags,
        default_state=index[StateRef("stance", animset.default_stance)],
        candidates=Csr.from_rows(candidate_rows), then=Csr.from_rows(then_rows),
        failsafe_turn=Csr.from_rows(turn_rows), failsafe_step=Csr.from_rows(step_rows),
        route_next=route_next, route_cost=route_cost, derived=derived,
    )


@dataclass
class Compiled:
    tables: Tables
    warnings: list
    inputs: list[str] = field(default_factory=list)
    """The files the tables were made from (the set, its configuration, its sources): never an output."""


def compile_file(path: str | os.PathLike[str]) -> Compiled:
    """Validate and compile one file. Raises ``FindingsError`` (exit 1) when the set has errors."""
    from ..findings import Severity
    from ..validate import load_animset

    result = load_animset(path)
    if result.animset is None:
        errors = [f for f in result.findings if f.severity is Severity.ERROR]
        raise FindingsError(f"{path}: {len(errors)} error(s); the set does not compile", result.findings)
    from ..animset.yamlload import MAX_FILE_BYTES
    from ..io import read_input

    source = read_input(path, "animation set", MAX_FILE_BYTES)
    warnings = [f for f in result.findings if f.severity is Severity.WARNING]
    from ..validate.sources import set_folder

    tables = compile_animset(result.animset, source, Path(path).name, folder=set_folder(path),
                             allow_sources_outside=result.allow_sources_outside)
    return Compiled(tables, warnings, result.inputs)


def load_or_compile(path: str | os.PathLike[str] | None) -> Tables:
    """The tables a command runs on: compiled in memory from a YAML set (``.yaml``/``.yml``), else read
    from a compiled tables file; ``None`` is the bundled default set, a bare name that is no file a
    bundled set (``resources.animset_argument``)."""
    from ..resources import DEFAULT_ANIMSET, animset_argument, bundled_animset
    from .check import load_tables

    if path is None:
        return compile_file(bundled_animset(DEFAULT_ANIMSET)).tables
    path = animset_argument(path)
    if Path(path).suffix.lower() in (".yaml", ".yml"):
        return compile_file(path).tables
    return load_tables(Path(path))


def output_format(path: str | os.PathLike[str] | None, fmt: str | None) -> str:
    """The table format: as asked, else from the output's suffix, else JSON."""
    if fmt:
        return fmt
    return "npz" if path is not None and str(path).endswith(".npz") else "json"
