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

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .level import Level, Point, build_portals, is_convex, polygon_area

AREA_FLAGS = frozenset({"crouch", "no_run", "jump", "walk"})
POINT_FLAGS = frozenset({"crouch", "no_run", "jump", "walk", "stop"})
PASSABLE = frozenset(".GS")
MAX_LEVEL_BYTES = 256 * 1024 * 1024
MAX_GRID_CELLS = 4096 * 4096
MAX_POLYLINE_POINTS = 100_000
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
    path = Path(path)
    if up not in ("y", "z"):
        raise InputError(f"--up must be y or z, not {up!r}")
    text = _read_text(path)
    raw: list[tuple[float, float, float]] = []
    faces: list[tuple[list[int], frozenset[str], int]] = []
    current: frozenset[str] = frozenset()
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            try:
                x, y, z = (float(v) for v in parts[1:4])
            except ValueError:
                raise InputError(f"{path}:{number}:1: a vertex needs three numbers: {line.strip()!r}") from None
            if not all(math.isfinite(v) for v in (x, y, z)):
                raise InputError(f"{path}:{number}:1: vertex is not finite: {line.strip()!r}")
            if not all(abs(v) <= MAX_COORDINATE for v in (x, y, z)):
                raise InputError(f"{path}:{number}:1: vertex coordinate beyond {MAX_COORDINATE:g}: "
                                 f"{line.strip()[:80]!r}")
            raw.append((x, y, z))
        elif tag == "f":
            idx = []
            for token in parts[1:]:
                try:
                    i = int(token.split("/")[0])
                except ValueError:
                    raise InputError(f"{path}:{number}:1: bad face index {token!r}") from None
                i = i - 1 if i > 0 else len(raw) + i
                if not 0 <= i < len(raw):
                    raise InputError(f"{path}:{number}:1: face refers to vertex {token} of {len(raw)}")
                idx.append(i)
            faces.append((idx, current, number))
        elif tag in ("usemtl", "g", "o"):
            names = {p.lower() for p in parts[1:]}
            current = frozenset(names & AREA_FLAGS)
    if not faces:
        raise InputError(f"{path}: no faces: a navmesh OBJ has one 'f' line per walkable polygon")
    verts = np.array([(x, z, y) if up == "y" else (x, y, z) for x, y, z in raw], dtype=np.float64)
    polys: list[tuple[int, ...]] = []
    flags: list[frozenset[str]] = []
    warnings: list[str] = []
    plan = verts[:, :2].tolist()

    def same(i: int, j: int) -> bool:
        return abs(plan[i][0] - plan[j][0]) <= 1e-9 and abs(plan[i][1] - plan[j][1]) <= 1e-9

    for idx, area, number in faces:
        # Drop repeated vertices (consecutive, or by position), then check the polygon.
        clean: list[int] = []
        for i in idx:
            if not clean or not same(i, clean[-1]):
                clean.append(i)
        if len(clean) > 1 and same(clean[0], clean[-1]):
            clean.pop()
        pts: list[Point] = [(plan[i][0], plan[i][1]) for i in clean]
        area_value = polygon_area(pts) if len(pts) >= 3 else 0.0
        if len(pts) < 3 or abs(area_value) < 1e-9:
            warnings.append(f"{path}:{number}: degenerate face (no area in plan) ignored")
            continue
        if area_value < 0:
            clean.reverse()
            pts.reverse()
        if not is_convex(pts, eps=1e-6 * max(1.0, abs(area_value))):
            warnings.append(f"{path}:{number}: face is not convex; it is used as its convex hull's "
                            "fan, which may cut corners")
        polys.append(tuple(clean))
        flags.append(area)
    if not polys:
        raise InputError(f"{path}: every face is degenerate; nothing is walkable")
    level = Level(kind="navmesh", verts=verts, polys=polys, flags=flags, up=up, source=str(path),
                  warnings=warnings)
    build_portals(level)
    return level


def load_grid_map(path: str | Path, *, cell_size: float = 1.0) -> Level:
    path = Path(path)
    if not (cell_size > 0 and math.isfinite(cell_size)):
        raise InputError(f"--cell-size must be a positive number, not {cell_size}")
    lines = _read_text(path).splitlines()
    header: dict[str, str] = {}
    row0 = None
    for number, line in enumerate(lines):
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
    rows = lines[row0:row0 + height]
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
    from .level import Portal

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
