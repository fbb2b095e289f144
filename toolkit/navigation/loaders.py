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
    for idx, area, number in faces:
        # Drop repeated vertices (consecutive, or by position), then check the polygon.
        clean: list[int] = []
        for i in idx:
            if not clean or not np.allclose(verts[i, :2], verts[clean[-1], :2], atol=1e-9):
                clean.append(i)
        if len(clean) > 1 and np.allclose(verts[clean[0], :2], verts[clean[-1], :2], atol=1e-9):
            clean.pop()
        pts: list[Point] = [(float(verts[i, 0]), float(verts[i, 1])) for i in clean]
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
    for r, row in enumerate(rows):
        if len(row) < width:
            raise InputError(f"{path}:{row0 + r + 1}: row has {len(row)} cells, expected {width}")
        passable[r] = [ch in PASSABLE for ch in row[:width]]
    return grid_level(passable, cell_size=cell_size, source=str(path))


def grid_level(passable: np.ndarray, *, cell_size: float = 1.0, source: str = "") -> Level:
    """A level from a boolean grid (rows, cols): maximal rectangles of passable cells."""
    rows, cols = passable.shape
    owner = np.full((rows, cols), -1, dtype=np.int32)
    rects: list[tuple[int, int, int, int]] = []  # col0, row0, col1 (exclusive), row1 (exclusive)
    free = passable.copy()
    for r in range(rows):
        c = 0
        row = free[r]
        while c < cols:
            if not row[c]:
                c += 1
                continue
            c1 = c
            while c1 < cols and row[c1]:
                c1 += 1
            r1 = r + 1
            while r1 < rows and free[r1, c:c1].all():
                r1 += 1
            rid = len(rects)
            rects.append((c, r, c1, r1))
            owner[r:r1, c:c1] = rid
            free[r:r1, c:c1] = False
            c = c1
    verts: list[tuple[float, float, float]] = []
    polys: list[tuple[int, ...]] = []
    for c0, r0, c1, r1 in rects:
        base = len(verts)
        # Counter-clockwise in plan with x = column, y = row.
        verts += [(c0 * cell_size, r0 * cell_size, 0.0), (c1 * cell_size, r0 * cell_size, 0.0),
                  (c1 * cell_size, r1 * cell_size, 0.0), (c0 * cell_size, r1 * cell_size, 0.0)]
        polys.append((base, base + 1, base + 2, base + 3))
    level = Level(kind="grid", verts=np.array(verts, dtype=np.float64).reshape(-1, 3), polys=polys,
                  flags=[frozenset()] * len(polys), scale=cell_size, source=source, grid=owner,
                  passable=passable)
    if not polys:
        raise InputError(f"{source}: no passable cell ('.', 'G' or 'S') in the map")
    _grid_portals(level, rects, owner, cell_size)
    return level


def _grid_portals(level: Level, rects: list[tuple[int, int, int, int]], owner: np.ndarray,
                  cell_size: float) -> None:
    """Portals between rectangles from cell adjacency (exact, and linear in the map size)."""
    from .level import Portal

    rows, cols = owner.shape
    spans: dict[tuple[int, int, str], list[int]] = {}
    # Vertical borders between column c-1 and c; horizontal borders between row r-1 and r.
    left, right = owner[:, :-1], owner[:, 1:]
    for r, c in zip(*np.nonzero((left >= 0) & (right >= 0) & (left != right)), strict=True):
        spans.setdefault((int(left[r, c]), int(right[r, c]), "v"), []).append(int(r))
    top, bottom = owner[:-1, :], owner[1:, :]
    for r, c in zip(*np.nonzero((top >= 0) & (bottom >= 0) & (top != bottom)), strict=True):
        spans.setdefault((int(top[r, c]), int(bottom[r, c]), "h"), []).append(int(c))
    portals: list[list[Portal]] = [[] for _ in rects]
    for (a, b, kind), cells in spans.items():
        lo, hi = min(cells) * cell_size, (max(cells) + 1) * cell_size
        if kind == "v":
            x = rects[a][2] * cell_size  # a is left of b
            # Plan x is the column and y the row; the rectangles are counter-clockwise in that
            # frame, so facing +x (leaving a) the left side is +y.
            portals[a].append(Portal(b, left=(x, hi), right=(x, lo)))
            portals[b].append(Portal(a, left=(x, lo), right=(x, hi)))
        else:
            y = rects[a][3] * cell_size  # a has the smaller rows; facing +y, left is -x
            portals[a].append(Portal(b, left=(lo, y), right=(hi, y)))
            portals[b].append(Portal(a, left=(hi, y), right=(lo, y)))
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
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in coords[:2]):
            raise InputError(f"{path}: point {i} must be [x, y] with finite numbers, not {item!r}")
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
        if abs(area) < 1e-12 or not all(math.isfinite(v) for p in pts for v in p):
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
