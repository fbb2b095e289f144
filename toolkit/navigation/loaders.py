"""Level loaders: navmesh OBJ, Moving AI grid maps, polyline JSON. Each gives a ``Level``.

- OBJ: every face is one convex walkable polygon (as Recast writes them); +Y up by default,
  ``up="z"`` for Z-up files. ``usemtl NAME`` / ``g NAME`` lines whose name is a known area flag
  (crouch, no_run, jump) flag the faces after them. Degenerate faces are dropped with a warning.
- Moving AI ``.map``: ``.``, ``G`` and ``S`` are passable. Passable cells are merged greedily into
  maximal rectangles (convex regions) so that the same polygon machinery serves; a cell is
  ``cell_size`` metres, and coordinates are in cell units (cell (i, j) spans [i, i+1] x [j, j+1]).
- Polyline JSON: a list of points, or ``{"points": [...], "flags": [[...], ...],
  "corridor": [[[x, y], ...], ...]}`` with optional convex corridor polygons.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .level import EPS, Level, Point, Portal, is_convex, polygon_area

AREA_FLAGS = frozenset({"crouch", "no_run", "jump", "walk"})
POINT_FLAGS = frozenset({"crouch", "no_run", "jump", "walk", "stop"})
PASSABLE = frozenset(".GS")
MAX_LEVEL_BYTES = 256 * 1024 * 1024
MAX_GRID_CELLS = 4096 * 4096
MAX_POLYLINE_POINTS = 100_000
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
MAX_GRID_HEADER = 65_536
MIN_CELL_SIZE_M, MAX_CELL_SIZE_M = 1e-3, 1e3
"""A grid cell from a millimetre to a kilometre: smaller or larger sizes put every coordinate out of the
range a level takes (``MAX_COORDINATE``) or underflow it (1e-300 gave 'Maximum allowed dimension
exceeded', 5e-324 a float overflow)."""
"""Characters a Moving AI map's header (the lines before ``map``) may take."""
MAX_GRID_POLYGONS = 300_000
"""Most rectangles a grid map may break into (a 4096 x 4096 map of noise makes 3.5 million, which
would take minutes and gigabytes): beyond it the map is refused as too fragmented."""
MAX_COORDINATE = 1e7
"""Largest coordinate a level may have (10,000 km): beyond it, distances lose their precision."""


def _read_text(path: Path) -> str:
    from ..io import read_input

    data = read_input(path, "level file", MAX_LEVEL_BYTES)
    if b"\x00" in data[:4096]:
        raise InputError(f"{path}: binary file; a level is an OBJ, a .map or a JSON text file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(f"{path}:{line}: not UTF-8 text") from None


def load_level(path: str | Path, *, up: str = "y", cell_size: float = 1.0) -> Level:
    """Load a level, choosing the loader by suffix (.obj, .map, .json)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".obj":
        return load_obj(path, up=up)
    if suffix == ".map":
        return load_grid_map(path, cell_size=cell_size)
    if suffix == ".json":
        return load_polyline(path).level
    raise InputError(f"{path}: unknown level type '{suffix}'; use a navmesh .obj, a Moving AI .map or "
                     "a polyline .json")


def load_obj(path: str | Path, *, up: str = "y") -> Level:
    """A navmesh OBJ: one pass over the lines collects the vertex numbers and face indices as text;
    numpy converts and checks them and computes every face's area and convexity at once (faces
    with repeated vertices take the per-face path), so the time is linear with a small constant."""
    path = Path(path)
    if up not in ("y", "z"):
        raise InputError(f"--up must be y or z, not {up!r}")
    text = _read_text(path)
    # Every break str.splitlines() takes (a file of "\r" alone must not pass as one line), CRLF once.
    lines = sum(text.count(b) for b in "\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029") - text.count("\r\n") + 1
    if lines > MAX_OBJ_LINES:
        raise InputError(f"{path}: {lines:,} lines, more than the {MAX_OBJ_LINES:,} an OBJ level may have")
    coords: list[str] = []
    vertex_lines: list[int] = []
    faces: list[list[str]] = []
    face_lines: list[int] = []
    face_known: list[int] = []  # vertices defined before the face (negative indices count back from there)
    face_flags: list[frozenset[str]] = []
    current: frozenset[str] = frozenset()
    short: tuple[int, str] | None = None
    corners = 0
    for number, line in enumerate(text.splitlines(), start=1):
        parts = (line.split("#", 1)[0] if "#" in line else line).split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            if len(parts) < 4:
                short = short or (number, f"a vertex needs three numbers: {line.strip()[:80]!r}")
                continue  # the file is refused; problems on earlier lines are reported first
            coords += parts[1:4]
            vertex_lines.append(number)
        elif tag == "f":
            faces.append(parts[1:])
            face_lines.append(number)
            face_known.append(len(vertex_lines))
            face_flags.append(current)
            corners += len(parts) - 1
            if len(faces) > MAX_POLYGONS:
                raise InputError(f"{path}:{number}: more than {MAX_POLYGONS:,} faces, the most an OBJ level may "
                                 "have")
            if corners > MAX_CORNERS:
                raise InputError(f"{path}:{number}: the faces have more than {MAX_CORNERS:,} corners in all, the "
                                 "most an OBJ level may have")
        elif tag in ("usemtl", "g", "o"):
            names = {p.lower() for p in parts[1:]}
            current = frozenset(names & AREA_FLAGS)
    raw, bad_vertex = _obj_vertices(coords, vertex_lines, text)
    idx, bad_face = _obj_indices(faces, face_lines, face_known)
    problems = [p for p in (short, bad_vertex, bad_face) if p is not None]
    if problems:  # the first in the file, as a reader going line by line would stop at
        number, message = min(problems)
        raise InputError(f"{path}:{number}:1: {message}")
    if not faces:
        raise InputError(f"{path}: no faces: a navmesh OBJ has one 'f' line per walkable polygon")
    verts = raw[:, [0, 2, 1]] if up == "y" else raw
    verts = np.ascontiguousarray(verts, dtype=np.float64)
    polys, kept, warnings = _obj_polygons(path, verts[:, :2], faces, idx, face_lines)
    if not polys:
        raise InputError(f"{path}: every face is degenerate; nothing is walkable")
    level = Level(kind="navmesh", verts=verts, polys=polys, flags=[face_flags[f] for f in kept], up=up,
                  source=str(path), warnings=warnings)
    build_portals(level)
    return level


MAX_OBJ_LINES = 2_000_000
"""Most lines an OBJ level may have (checked before parsing, so a 256 MiB file of vertices is refused
at once instead of parsed for a minute)."""
MAX_POLYGONS = 100_000
"""Most walkable polygons a navmesh OBJ (its faces) or a polyline's corridor may have: within it the
slowest shapes measured (a strip of 100,000 quads searched end to end, a comb searched in full)
answer in about 12 s of CPU (docs/benchmarks.md, "Large levels")."""
MAX_CORNERS = 400_000
"""Most polygon corners (vertex references of all faces) a level may have: four a polygon on average
at the polygon limit (a Recast mesh has three to six); the setup's and the search's work grow with
the corners, not only the polygons (100,000 faces of six corners: 13.5 s CPU before the command's
start-up)."""


def _obj_vertices(coords: list[str], vertex_lines: list[int], text: str) -> tuple[np.ndarray, tuple[int, str] | None]:
    """(N, 3) vertices as the file writes them, and the first that does not read, is not finite or
    is beyond MAX_COORDINATE (its line and what is wrong), if any."""
    try:
        raw = np.array(coords, dtype=np.float64).reshape(-1, 3)
    except (ValueError, OverflowError):  # numpy reads what float() reads: find the first that does not
        for k, number in enumerate(vertex_lines):
            try:
                [float(v) for v in coords[3 * k:3 * k + 3]]
            except ValueError:
                problem = (number, f"a vertex needs three numbers: {text.splitlines()[number - 1].strip()[:80]!r}")
                raw = np.array(coords[:3 * k], dtype=np.float64).reshape(-1, 3)
                return raw, min(problem, _vertex_range(raw, vertex_lines, text) or problem)
        raise  # pragma: no cover - numpy and float() agree
    return raw, _vertex_range(raw, vertex_lines, text)


def _vertex_range(raw: np.ndarray, vertex_lines: list[int], text: str) -> tuple[int, str] | None:
    """The first vertex that is not finite or is beyond MAX_COORDINATE: its line and the message."""
    bad_finite = np.logical_not(np.isfinite(raw).all(axis=1))
    bad_range = np.logical_not((np.abs(raw) <= MAX_COORDINATE).all(axis=1))
    if not (bad_finite.any() or bad_range.any()):
        return None
    k = int(np.flatnonzero(bad_finite | bad_range)[0])
    number = vertex_lines[k]
    line = text.splitlines()[number - 1].strip()[:80]
    if bad_finite[k]:
        return number, f"vertex is not finite: {line!r}"
    return number, f"vertex coordinate beyond {MAX_COORDINATE:g}: {line!r}"


def _obj_indices(faces: list[list[str]], face_lines: list[int],
                 face_known: list[int]) -> tuple[np.ndarray, tuple[int, str] | None]:
    """Every face's vertex indices, 0-based, flat (face f is ``len(faces[f])`` of them in turn), and
    the first index that does not read or names no vertex defined before its face (its line and
    what is wrong), if any."""
    given_text = list(itertools.chain.from_iterable(faces))
    tokens = [t.split("/", 1)[0] if "/" in t else t for t in given_text]
    sizes = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    known = np.repeat(np.asarray(face_known, dtype=np.int64), sizes)
    unread = np.zeros(len(tokens), dtype=bool)
    try:
        given = np.array(tokens, dtype=np.int64)
    except (ValueError, OverflowError):  # find which do not read (int() takes what numpy takes, and more digits)
        values = []
        for k, token in enumerate(tokens):
            try:
                value = int(token)
            except ValueError:
                value, unread[k] = 0, True
            values.append(value if abs(value) < 2**62 else 2**62)  # past any vertex: "refers to vertex N"
        given = np.array(values, dtype=np.int64)
    idx = np.where(given > 0, given - 1, known + given)
    bad = unread | (idx < 0) | (idx >= known)
    if not bad.any():
        return idx, None
    k = int(np.flatnonzero(bad)[0])
    number = face_lines[int(np.searchsorted(np.cumsum(sizes), k, "right"))]
    if unread[k]:
        return idx, (number, f"bad face index {given_text[k][:20]!r}")
    return idx, (number, f"face refers to vertex {given_text[k][:20]} of {known[k]}")


def _obj_polygons(path: Path, plan: np.ndarray, faces: list[list[str]], idx: np.ndarray,
                  face_lines: list[int]) -> tuple[list[tuple[int, ...]], list[int], list[str]]:
    """The walkable polygons (counter-clockwise), the faces they come from and the warnings, in the
    file's order: repeated vertices dropped (consecutive, or by position), faces without area
    ignored, a face that is not convex kept with a warning."""
    sizes = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    first = np.cumsum(sizes) - sizes
    cleaned: list[tuple[int, ...] | None] = [None] * len(faces)
    concave = np.zeros(len(faces), dtype=bool)
    slow: list[int] = []
    for k in np.unique(sizes).tolist():
        rows = np.flatnonzero(sizes == k)
        if k < 3:
            continue  # no area whatever the vertices
        ring = idx[first[rows][:, None] + np.arange(k)]
        pts = plan[ring]
        after = np.roll(pts, -1, axis=1)
        repeated = (np.abs(pts - after) <= 1e-9).all(axis=2).any(axis=1)
        slow += rows[repeated].tolist()
        rows, ring, pts, after = rows[~repeated], ring[~repeated], pts[~repeated], after[~repeated]
        area = (pts[..., 0] * after[..., 1] - after[..., 0] * pts[..., 1]).sum(axis=1) / 2.0
        flat = np.abs(area) < 1e-9
        rows, ring, pts, area = rows[~flat], ring[~flat], pts[~flat], area[~flat]
        clockwise = area < 0
        ring[clockwise] = ring[clockwise, ::-1]
        pts[clockwise] = pts[clockwise, ::-1]
        b, c = np.roll(pts, -1, axis=1), np.roll(pts, -2, axis=1)
        turn = ((b[..., 0] - pts[..., 0]) * (c[..., 1] - pts[..., 1])
                - (b[..., 1] - pts[..., 1]) * (c[..., 0] - pts[..., 0]))
        concave[rows] = (turn < -1e-6 * np.maximum(1.0, np.abs(area))[:, None]).any(axis=1)
        for r, polygon in zip(rows.tolist(), ring.tolist(), strict=True):
            cleaned[r] = tuple(polygon)
    plan_list = plan.tolist()

    def same(i: int, j: int) -> bool:
        return abs(plan_list[i][0] - plan_list[j][0]) <= 1e-9 and abs(plan_list[i][1] - plan_list[j][1]) <= 1e-9

    for r in slow:
        clean: list[int] = []
        for i in idx[first[r]:first[r] + sizes[r]].tolist():
            if not clean or not same(i, clean[-1]):
                clean.append(i)
        if len(clean) > 1 and same(clean[0], clean[-1]):
            clean.pop()
        pts_list: list[Point] = [(plan_list[i][0], plan_list[i][1]) for i in clean]
        area_value = polygon_area(pts_list) if len(pts_list) >= 3 else 0.0
        if len(pts_list) < 3 or abs(area_value) < 1e-9:
            continue
        if area_value < 0:
            clean.reverse()
            pts_list.reverse()
        concave[r] = not is_convex(pts_list, eps=1e-6 * max(1.0, abs(area_value)))
        cleaned[r] = tuple(clean)
    polys: list[tuple[int, ...]] = []
    kept: list[int] = []
    warnings: list[str] = []
    for f, polygon in enumerate(cleaned):
        if polygon is None:
            warnings.append(f"{path}:{face_lines[f]}: degenerate face (no area in plan) ignored")
            continue
        if concave[f]:
            warnings.append(f"{path}:{face_lines[f]}: face is not convex; it is used as its convex hull's "
                            "fan, which may cut corners")
        polys.append(polygon)
        kept.append(f)
    return polys, kept, warnings


MAX_PORTAL_CANDIDATES = 4_000_000
"""Most pairs of overlapping collinear edges the portal builder looks at (a sane mesh has about one
per shared edge; a million copies of one quad stacked on each other would make 10^12)."""


def build_portals(level: Level, height_tolerance: float = 0.5) -> None:
    """Find neighbours: polygons sharing an edge or a collinear part of one (partial portals).

    Every edge is keyed by its supporting line (direction and offset, quantised); within a line,
    edges sorted by where they start meet those that start before they end — a range of the sorted
    order, so the whole build is a few sorts and array operations (n log n, numpy throughout; a
    strip of 100,000 quads on two long lines costs what any mesh of that size costs). Two edges on
    one line in opposite directions that overlap by more than a hair make a portal, provided their
    heights agree there (overlapping floors do not connect).
    """
    polys = level.polys
    portals: list[list[Portal]] = [[] for _ in polys]
    level.portals = portals
    if not polys:
        return
    sizes = np.fromiter((len(p) for p in polys), dtype=np.int64, count=len(polys))
    a: np.ndarray = np.fromiter(itertools.chain.from_iterable(polys), dtype=np.int64, count=int(sizes.sum()))
    owner: np.ndarray = np.repeat(np.arange(len(polys)), sizes)
    first = np.cumsum(sizes) - sizes
    here = np.arange(len(a))
    b: np.ndarray = a[np.where(here + 1 == first[owner] + sizes[owner], first[owner], here + 1)]
    verts = level.verts
    px: np.ndarray = verts[a, 0]
    py: np.ndarray = verts[a, 1]
    qx: np.ndarray = verts[b, 0]
    qy: np.ndarray = verts[b, 1]
    dx: np.ndarray = qx - px
    dy: np.ndarray = qy - py
    length: np.ndarray = np.fromiter(map(math.hypot, dx.tolist(), dy.tolist()), dtype=np.float64, count=len(a))
    keep = length >= EPS
    owner, a, b, px, py, qx, qy, dx, dy, length = (v[keep] for v in (owner, a, b, px, py, qx, qy, dx, dy, length))
    ux, uy = dx / length, dy / length
    # Canonical undirected line: direction with positive x (or positive y when vertical).
    flip = (ux < -1e-12) | ((np.abs(ux) <= 1e-12) & (uy < 0))
    cx, cy = np.where(flip, -ux, ux), np.where(flip, -uy, uy)
    sign: np.ndarray = np.where(flip, -1, 1)
    x0, y0, x1, y1 = level.plan_bounds()
    scale = max(1e-6, max(x1 - x0, y1 - y0, 1.0))
    tol = 1e-6 * scale
    offset = -cy * px + cx * py  # signed distance of the line from the origin
    t0: np.ndarray = cx * px + cy * py
    t1: np.ndarray = cx * qx + cy * qy
    start: np.ndarray = np.minimum(t0, t1)
    end: np.ndarray = np.maximum(t0, t1)
    k1, k2 = np.rint(cx / 1e-6).astype(np.int64), np.rint(cy / 1e-6).astype(np.int64)
    k3 = np.rint(offset / (1e-5 * scale)).astype(np.int64)
    order = np.lexsort((start, k3, k2, k1))  # stable: ties keep polygon and edge order
    k1, k2, k3 = k1[order], k2[order], k3[order]
    new_line = np.r_[True, (k1[1:] != k1[:-1]) | (k2[1:] != k2[:-1]) | (k3[1:] != k3[:-1])]
    line = np.cumsum(new_line)
    owner, px, py, qx, qy, sign, t0, t1, start, end = (
        v[order] for v in (owner, px, py, qx, qy, sign, t0, t1, start, end))
    # Edge i meets the later edges of its line that start before it ends (a superset: end - tol / 2;
    # the exact test below is the sweep's end - start > tol). Their count, from one merged sort of
    # the starts and the ends by (line, position), starts first on ties.
    n = len(start)
    merged = np.lexsort((np.r_[np.zeros(n), np.ones(n)], np.r_[start, end - tol / 2], np.r_[line, line]))
    is_start = merged < n
    starts_before = np.cumsum(is_start)
    reach = np.empty(n, dtype=np.int64)
    reach[merged[~is_start] - n] = starts_before[~is_start]  # edges (sorted) that start before i ends
    count = np.maximum(reach - np.arange(n) - 1, 0)
    total = int(count.sum())
    if total > MAX_PORTAL_CANDIDATES:
        raise InputError(f"{level.source}: {total:,} pairs of overlapping collinear edges, more than the "
                         f"{MAX_PORTAL_CANDIDATES:,} a level may have (faces stacked on each other?)")
    i = np.repeat(np.arange(n), count)
    j = i + 1 + (np.arange(total) - np.repeat(np.cumsum(count) - count, count))
    lo = np.maximum(start[i], start[j])
    hi = np.minimum(end[i], end[j])
    ok = ((owner[i] != owner[j]) & (sign[i] != sign[j]) & (end[i] - start[j] > tol) & (hi - lo > tol))
    i, j, lo, hi = i[ok], j[ok], lo[ok], hi[ok]
    # The overlap, as points on edge i (running t0 -> t1).
    span = t1[i] - t0[i]
    s, e = (lo - t0[i]) / span, (hi - t0[i]) / span
    s, e = np.minimum(s, e), np.maximum(s, e)
    ex, ey = qx[i] - px[i], qy[i] - py[i]
    p0x, p0y, p1x, p1y = px[i] + ex * s, py[i] + ey * s, px[i] + ex * e, py[i] + ey * e
    if level.kind != "grid" and level.flat_height() is None:
        agree = np.ones(len(i), dtype=bool)
        za0, za1 = level.verts[a[order][i], 2], level.verts[b[order][i], 2]
        zb0, zb1 = level.verts[a[order][j], 2], level.verts[b[order][j], 2]
        span_j = t1[j] - t0[j]
        for t in (lo, hi):  # heights along both edges at each end of the overlap
            ha = za0 + (za1 - za0) * ((t - t0[i]) / span)
            hb = zb0 + (zb1 - zb0) * ((t - t0[j]) / span_j)
            agree &= np.abs(ha - hb) <= height_tolerance
        i, j = i[agree], j[agree]
        p0x, p0y, p1x, p1y = p0x[agree], p0y[agree], p1x[agree], p1y[agree]
    # Both directions, sorted as each polygon's list is kept: by neighbour, then left, then right.
    # Leaving a counter-clockwise polygon through its edge p->q, left is q's side.
    source, target = np.r_[owner[i], owner[j]], np.r_[owner[j], owner[i]]
    lx, ly, rx, ry = np.r_[p1x, p0x], np.r_[p1y, p0y], np.r_[p0x, p1x], np.r_[p0y, p1y]
    rank = np.lexsort((ry, rx, ly, lx, target, source))
    for si, ti, left, right in zip(source[rank].tolist(), target[rank].tolist(),
                                   zip(lx[rank].tolist(), ly[rank].tolist(), strict=True),
                                   zip(rx[rank].tolist(), ry[rank].tolist(), strict=True), strict=True):
        portals[si].append(Portal(ti, left=left, right=right))


def load_grid_map(path: str | Path, *, cell_size: float = 1.0) -> Level:
    path = Path(path)
    if not (MIN_CELL_SIZE_M <= cell_size <= MAX_CELL_SIZE_M):  # false for NaN too
        raise InputError(f"--cell-size must be between {MIN_CELL_SIZE_M:g} and {MAX_CELL_SIZE_M:g} metres, "
                         f"not {cell_size:g}")
    text = _read_text(path)
    # The header is a few short lines; only the rows it announces are split off the rest (at LF, CRLF
    # or CR), so that a file of 200 million line breaks costs no list of 200 million lines.
    head = text[:MAX_GRID_HEADER]
    header: dict[str, str] = {}
    row0 = None
    body_at = 0
    for number, line in enumerate(head.splitlines(keepends=True)):
        body_at += len(line)
        words = line.split()
        if not words:
            continue
        if words[0] == "map":
            row0 = number + 1
            break
        if len(words) >= 2:
            header[words[0]] = words[1]
    if row0 is None:
        raise InputError(f"{path}: not a Moving AI map (no 'map' line after the header)")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise InputError(f"{path}: the header needs 'height N' and 'width N'") from None
    if height <= 0 or width <= 0 or height * width > MAX_GRID_CELLS:
        raise InputError(f"{path}: map size {width} x {height} is out of range")
    rows: list[str] = []
    at = body_at
    for brk in _LINE_BREAK.finditer(text, body_at):
        if len(rows) == height:
            break
        rows.append(text[at:brk.start()])
        at = brk.end()
    else:
        if len(rows) < height and at < len(text):
            rows.append(text[at:])  # a last line without a break
    if len(rows) < height:
        raise InputError(f"{path}: the header says {height} rows but the file has {len(rows)}")
    passable = np.zeros((height, width), dtype=bool)
    table = np.zeros(256, dtype=bool)
    for ch in PASSABLE:
        table[ord(ch)] = True
    for r, row in enumerate(rows):
        if len(row) < width:
            raise InputError(f"{path}:{row0 + r + 1}: row has {len(row)} cells, expected {width}")
        cells = row[:width].encode("utf-8", "replace")
        if len(cells) == width:  # plain ASCII: one byte per cell
            passable[r] = table[np.frombuffer(cells, dtype=np.uint8)]
        else:
            passable[r] = [ch in PASSABLE for ch in row[:width]]
    return grid_level(passable, cell_size=cell_size, source=str(path))


def grid_level(passable: np.ndarray, *, cell_size: float = 1.0, source: str = "") -> Level:
    """A level from a boolean grid (rows, cols): passable runs of each row, merged down the rows
    while they span the same columns (convex rectangles; linear time, numpy throughout)."""
    rows, cols = passable.shape
    xs = np.arange(cols + 1, dtype=np.float64) * cell_size
    ys = np.arange(rows + 1, dtype=np.float64) * cell_size
    level = rect_level(passable, xs, ys, kind="grid", scale=cell_size, source=source)
    level.passable = passable
    return level


def rect_level(free: np.ndarray, xs: np.ndarray, ys: np.ndarray, *, kind: str, scale: float,
               source: str) -> Level:
    """A level of rectangles from a boolean grid whose column c spans [xs[c], xs[c + 1]] and row r
    [ys[r], ys[r + 1]] (metres)."""
    rows, cols = free.shape
    padded = np.zeros((rows, cols + 2), dtype=np.int8)
    padded[:, 1:-1] = free
    step = np.diff(padded, axis=1)
    run_r, run_c0 = np.nonzero(step == 1)
    _, run_c1 = np.nonzero(step == -1)  # row-major order: the ends pair with the starts
    if not len(run_r):
        raise InputError(f"{source}: no passable cell ('.', 'G' or 'S') in the map")
    # Runs spanning the same columns in consecutive rows are one rectangle.
    order = np.lexsort((run_r, run_c1, run_c0))
    r_s, c0_s, c1_s = run_r[order], run_c0[order], run_c1[order]
    new = np.ones(len(order), dtype=bool)
    new[1:] = (c0_s[1:] != c0_s[:-1]) | (c1_s[1:] != c1_s[:-1]) | (r_s[1:] != r_s[:-1] + 1)
    rect_of_sorted = np.cumsum(new) - 1
    count = int(rect_of_sorted[-1]) + 1
    if count > MAX_GRID_POLYGONS:
        raise InputError(f"{source}: the passable cells make {count:,} rectangles, more than the "
                         f"{MAX_GRID_POLYGONS:,} a level may have: the map is too fragmented")
    first = np.flatnonzero(new)
    last = np.append(first[1:], len(order)) - 1
    rc0, rc1, rr0, rr1 = c0_s[first], c1_s[first], r_s[first], r_s[last] + 1
    # Number the rectangles in reading order (top row first, then left to right).
    reading = np.lexsort((rc0, rr0))
    renumber = np.empty(count, dtype=np.int64)
    renumber[reading] = np.arange(count)
    rc0, rc1, rr0, rr1 = rc0[reading], rc1[reading], rr0[reading], rr1[reading]
    owner = np.full((rows, cols), -1, dtype=np.int32)
    run_rect = np.empty(len(order), dtype=np.int64)
    run_rect[order] = renumber[rect_of_sorted]
    # Paint each run with its rectangle: a difference array along the row.
    paint = np.zeros((rows, cols + 1), dtype=np.int64)
    np.add.at(paint, (run_r, run_c0), run_rect + 1)
    np.add.at(paint, (run_r, run_c1), -(run_rect + 1))
    owner[:] = (np.cumsum(paint, axis=1)[:, :cols] - 1).astype(np.int32)
    verts = np.zeros((count * 4, 3))
    x0, x1, y0, y1 = xs[rc0], xs[rc1], ys[rr0], ys[rr1]
    # Counter-clockwise in plan with x = column, y = row.
    verts[0::4, 0], verts[0::4, 1] = x0, y0
    verts[1::4, 0], verts[1::4, 1] = x1, y0
    verts[2::4, 0], verts[2::4, 1] = x1, y1
    verts[3::4, 0], verts[3::4, 1] = x0, y1
    base = np.arange(count) * 4
    polys: list[tuple[int, ...]] = list(zip(base.tolist(), (base + 1).tolist(), (base + 2).tolist(),
                                            (base + 3).tolist(), strict=True))
    no_flags: frozenset[str] = frozenset()
    level = Level(kind=kind, verts=verts, polys=polys, flags=[no_flags] * count, scale=scale, source=source,
                  grid=owner, cell_xs=xs, cell_ys=ys)
    _grid_portals(level, owner, xs, ys)
    return level


def _grid_portals(level: Level, owner: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> None:
    """Portals between rectangles from cell adjacency (exact, linear in the map size)."""
    portals: list[list[Portal]] = [[] for _ in level.polys]
    # Vertical borders between columns c-1 and c, horizontal ones between rows r-1 and r.
    for axis in (1, 0):
        a_ids = owner[:, :-1] if axis == 1 else owner[:-1, :]
        b_ids = owner[:, 1:] if axis == 1 else owner[1:, :]
        mask = (a_ids >= 0) & (b_ids >= 0) & (a_ids != b_ids)
        rr, cc = np.nonzero(mask)
        if not len(rr):
            continue
        a, b = a_ids[rr, cc].astype(np.int64), b_ids[rr, cc].astype(np.int64)
        along = rr if axis == 1 else cc  # the cell index along the shared border
        key = a * (len(level.polys) + 1) + b
        order = np.lexsort((along, key))
        key_s, along_s = key[order], along[order]
        starts = np.flatnonzero(np.r_[True, key_s[1:] != key_s[:-1]])
        ends = np.r_[starts[1:], len(order)] - 1
        pa = (key_s[starts] // (len(level.polys) + 1)).tolist()
        pb = (key_s[starts] % (len(level.polys) + 1)).tolist()
        lo_i, hi_i = along_s[starts], along_s[ends] + 1
        if axis == 1:
            line = xs[cc[order][starts] + 1]  # a is left of b
            lo, hi = ys[lo_i], ys[hi_i]
            for ai, bi, x, l0, h0 in zip(pa, pb, line.tolist(), lo.tolist(), hi.tolist(), strict=True):
                # Facing +x (leaving a), the left side is +y.
                portals[ai].append(Portal(bi, left=(x, h0), right=(x, l0)))
                portals[bi].append(Portal(ai, left=(x, l0), right=(x, h0)))
        else:
            line = ys[rr[order][starts] + 1]  # a has the smaller rows; facing +y, left is -x
            lo, hi = xs[lo_i], xs[hi_i]
            for ai, bi, y, l0, h0 in zip(pa, pb, line.tolist(), lo.tolist(), hi.tolist(), strict=True):
                portals[ai].append(Portal(bi, left=(l0, y), right=(h0, y)))
                portals[bi].append(Portal(ai, left=(h0, y), right=(l0, y)))
    for row in portals:
        row.sort(key=lambda portal: (portal.neighbour, portal.left, portal.right))
    level.portals = portals


@dataclass
class Polyline:
    """A given path: its points (plan, metres), per-point flags, and the level it lies in."""

    points: list[Point]
    flags: list[frozenset[str]]
    level: Level
    has_corridor: bool = False
    warnings: list[str] = field(default_factory=list)


def load_polyline(path: str | Path) -> Polyline:
    path = Path(path)
    from ..io import load_json

    doc = load_json(_read_text(path), str(path))  # deep nesting, NaN and 400-digit numbers are errors too
    if isinstance(doc, list):
        doc = {"points": doc}
    if not isinstance(doc, dict) or not isinstance(doc.get("points"), list):
        raise InputError(f"{path}: a polyline is a list of [x, y] points, or an object with 'points'")
    if len(doc["points"]) > MAX_POLYLINE_POINTS:
        raise InputError(f"{path}: more than {MAX_POLYLINE_POINTS:,} points; split the path")
    points: list[Point] = []
    flags: list[frozenset[str]] = []
    given_flags = doc.get("flags")
    for i, item in enumerate(doc["points"]):
        point_flags: list[str] = []
        if isinstance(item, dict):
            coords = [item.get("x"), item.get("y")]
            point_flags = list(item.get("flags", []))
        else:
            coords = item
        if not isinstance(coords, list) or len(coords) < 2 or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                and abs(v) <= MAX_COORDINATE for v in coords[:2]):
            raise InputError(f"{path}: point {i} must be [x, y] with finite numbers within +-{MAX_COORDINATE:g}, "
                             f"not {str(item)[:80]}")
        if isinstance(given_flags, list) and i < len(given_flags) and isinstance(given_flags[i], list):
            point_flags += given_flags[i]
        unknown = set(point_flags) - POINT_FLAGS
        if unknown:
            raise InputError(f"{path}: point {i} has unknown flag(s) {sorted(unknown)}; known: "
                             f"{', '.join(sorted(POINT_FLAGS))}")
        points.append((float(coords[0]), float(coords[1])))
        flags.append(frozenset(point_flags))
    if len(points) < 2:
        raise InputError(f"{path}: a polyline needs at least two points")
    corridor = doc.get("corridor")
    if corridor is None:
        level = _corridor_around(points, source=str(path))
        return Polyline(points, flags, level, has_corridor=False)
    if not isinstance(corridor, list) or not corridor:
        raise InputError(f"{path}: 'corridor' must be a list of convex polygons [[x, y], ...]")
    if len(corridor) > MAX_POLYGONS:
        raise InputError(f"{path}: a corridor of {len(corridor):,} polygons, more than the {MAX_POLYGONS:,} a level "
                         "may have")
    if sum(len(poly) if isinstance(poly, list) else 0 for poly in corridor) > MAX_CORNERS:
        raise InputError(f"{path}: the corridor's polygons have more than {MAX_CORNERS:,} corners in all, the most "
                         "a level may have")
    verts: list[tuple[float, float, float]] = []
    polys: list[tuple[int, ...]] = []
    for k, poly in enumerate(corridor):
        try:
            pts = [(float(x), float(y)) for x, y in poly]
        except (TypeError, ValueError):
            raise InputError(f"{path}: corridor polygon {k} must be a list of [x, y] points") from None
        area = polygon_area(pts) if len(pts) >= 3 else 0.0
        if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for p in pts for v in p):
            raise InputError(f"{path}: corridor polygon {k} has a coordinate beyond +-{MAX_COORDINATE:g}")
        if abs(area) < 1e-12:
            raise InputError(f"{path}: corridor polygon {k} is degenerate")
        if area < 0:
            pts.reverse()
        if not is_convex(pts):
            raise InputError(f"{path}: corridor polygon {k} is not convex")
        base = len(verts)
        verts += [(x, y, 0.0) for x, y in pts]
        polys.append(tuple(range(base, base + len(pts))))
    level = Level(kind="polyline", verts=np.array(verts), polys=polys, flags=[frozenset()] * len(polys),
                  source=str(path))
    build_portals(level)
    return Polyline(points, flags, level, has_corridor=True)


def _corridor_around(points: list[Point], source: str, margin: float = 1e6) -> Level:
    """Without a corridor the whole plane is walkable: one huge square around the points."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    x0, y0, x1, y1 = min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin
    verts = np.array([(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)])
    level = Level(kind="polyline", verts=verts, polys=[(0, 1, 2, 3)], flags=[frozenset()], source=source)
    level.portals = [[]]
    return level
