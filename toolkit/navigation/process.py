"""Path processing: the funnel path shaped for animations.

In order:
1. area entries: where the path enters an area with other flags (crouch, no_run, jump), a point
   is added on the portal it crosses, carrying the new area's flags (and where it leaves a crouch
   or no-run area, a point without them);
2. points closer than ``merge_tolerance`` merge (flags are kept);
3. before each ``jump`` point an *approach point* is added so that the traversal is entered
   straight, along the direction it crosses the obstacle (shortened if the level has no room);
4. segments shorter than ``min_segment`` are removed where a shortcut stays walkable;
5. two opposite sharp turns closer than ``turn_space`` are moved apart along their segments when
   the level has room; otherwise the first is marked ``failsafe`` (stop there, step, start again).

Every change is accepted only when the new segments are walkable on the level (a ray walk through
the polygons' portals), so the processed path never leaves the walkable area.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _process
from .anyangle import UNSURE, WALL, build_mesh, compiled, polygons_at, ray_walk, straight_polys
from .level import Level, Point
from .search import RawPath, heights_along, locate

FLAG_FAILSAFE = "failsafe"
FLAG_APPROACH = "approach"


@dataclass(frozen=True)
class ProcessOptions:
    """Tolerances of path processing; ``from_tables`` takes them from a compiled animation set."""

    merge_tolerance: float = 0.05
    min_segment: float = 0.0
    """Minimum segment length in metres (the animation set's shortest stop)."""
    sharp_turn_deg: float = 60.0
    """Corners turning more than this need a turning clip."""
    turn_space: float = 2.6
    """Space two successive sharp turns need between them (the turning clips' space)."""
    approach_distance: float = 2.0
    """Run-up before a traversal (its takeoff clip's space)."""

    @classmethod
    def from_tables(cls, tables: object, **overrides: float) -> ProcessOptions:
        """Minimum segment = shortest stop; turn space = the largest sharp running turn's space;
        approach = the largest space of a clip that enters a traversal."""
        import numpy as np

        t = tables  # toolkit.compile.Tables (numpy columns only)
        clips, states = t.clips, t.states  # type: ignore[attr-defined]
        sharp = cls.sharp_turn_deg
        post = clips["kind"] == 3
        moving_to = np.isin(clips["to"], np.flatnonzero(states["kind"] == 1))
        turning = post & moving_to & (np.abs(clips["turn"]) > sharp)
        into_traversal = np.isin(clips["to"], np.flatnonzero(states["transfer_kind"] == 1)) & post
        values = {
            "min_segment": float(t.derived["min_segment_m"]),  # type: ignore[attr-defined]
            "turn_space": float(clips["space"][turning].max()) if turning.any() else cls.turn_space,
            "approach_distance": float(clips["space"][into_traversal].max()) if into_traversal.any()
            else cls.approach_distance,
        }
        values.update(overrides)
        return cls(**values)


_NO_FLAGS: frozenset[str] = frozenset()


class _Computed:
    """A ``ProcessedPath`` field computed when first read (``ProcessedPath._compute``), unless given."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.slot = "_" + name

    def __get__(self, obj: ProcessedPath | None, owner: type | None = None) -> list | None:  # type: ignore[type-arg]
        if obj is None:
            return None  # (the field's default: computed)
        value = obj.__dict__.get(self.slot)
        if value is None:
            obj._compute()
            value = obj.__dict__[self.slot]
        return value  # type: ignore[no-any-return]

    def __set__(self, obj: ProcessedPath, value: list | None) -> None:  # type: ignore[type-arg]
        obj.__dict__[self.slot] = value


@dataclass(kw_only=True)
class ProcessedPath:
    """A processed path: its ``points`` (start first), their ``heights`` and ``flags``, the ``corridor``
    of polygons the points run through, the search's ``raw_points`` and the ``notes`` of what
    processing changed.

    Made with ``level`` and without ``heights`` or ``corridor`` (as ``process_path`` makes it), those
    are computed when first read, on the points as they were made (``_corridor`` and
    ``heights_along``: the same lists as computing them at once; a crowd's agent reads the points and
    the flags only, and the corridor walk is the largest part of processing a path)."""

    points: list[Point]
    heights: list[float] = _Computed()  # type: ignore[assignment]
    flags: list[frozenset[str]]
    corridor: list[int] = _Computed()  # type: ignore[assignment]
    raw_points: list[Point]
    notes: list[str] = field(default_factory=list)
    level: Level | None = field(default=None, repr=False, compare=False)
    """The level the heights and the corridor are computed on when not given."""

    def __post_init__(self) -> None:
        lazy = self.__dict__.get("_heights") is None or self.__dict__.get("_corridor") is None
        if lazy and self.level is None:
            raise ValueError("give the heights and the corridor, or the level they are computed on")
        self._shape: tuple[Point, ...] | None = tuple(self.points) if lazy else None
        """The points the corridor and the heights are computed on (a caller that changes ``points``
        afterwards does not change them)."""

    def _compute(self) -> None:
        assert self.level is not None and self._shape is not None
        level, points = self.level, list(self._shape)
        polys = _corridor(level, points)
        if not polys:
            polys = [locate(level, points[0]).poly] if level.polygons_at(points[0]) else []
        if self.__dict__.get("_corridor") is None:
            self.corridor = polys
        if self.__dict__.get("_heights") is None:
            self.heights = heights_along(level, polys, points) if polys else [0.0] * len(points)

    @property
    def length(self) -> float:
        return sum(math.dist(a, b) for a, b in zip(self.points, self.points[1:], strict=False))

    def segments(self) -> list[float]:
        return [math.dist(a, b) for a, b in zip(self.points, self.points[1:], strict=False)]


# -- walkability ----------------------------------------------------------------------------------

def segment_walkable(level: Level, p: Point, q: Point, start_poly: int | None = None) -> bool:
    """Whether the straight segment p -> q stays on the level (crossing only through portals)."""
    return walk_polys(level, p, q, start_poly) is not None


def walk_polys(level: Level, p: Point, q: Point, start_poly: int | None = None) -> list[int] | None:
    """Polygons the segment p -> q passes through, or None when it leaves the level.

    A ray walk through the mesh's edges first (``anyangle.ray_walk``, compiled); where it cannot
    tell (the segment runs exactly through mesh vertices, or starts on a border), the shortest-path
    search bounded by the segment's length."""
    mesh = build_mesh(level)
    if mesh.on_grid:  # the ray walks from each polygon holding p, in one compiled call
        out = mesh.walk_buffer
        count = compiled().segment_polys(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.xs, mesh.ys, mesh.owner, mesh.tol,
                                         -1 if start_poly is None else int(start_poly), float(p[0]), float(p[1]),
                                         float(q[0]), float(q[1]), out, mesh.at)
        if count > 0:
            return out[:count].tolist()
        if count == WALL:
            return None  # through the inside of a wall
        starts = [start_poly] if start_poly is not None else polygons_at(mesh, level, p)
    else:
        starts = [start_poly] if start_poly is not None else level.polygons_at(p)
        unsure = False
        for poly in starts:
            visited = ray_walk(mesh, poly, p, q)
            if isinstance(visited, list):
                return visited
            unsure = unsure or visited == UNSURE
        if not unsure:
            return None  # through the inside of a wall
    ends = polygons_at(mesh, level, q)
    for poly in starts:
        for end in ends:
            found = straight_polys(level, p, poly, q, end)
            if found is not None:
                return found
    return None


def path_walkable(level: Level, points: list[Point]) -> bool:
    return all(segment_walkable(level, a, b) for a, b in zip(points, points[1:], strict=False))


# -- processing -----------------------------------------------------------------------------------

def turn_angle(a: Point, b: Point, c: Point) -> float:
    """Signed heading change at b, in degrees (positive left)."""
    h1 = math.atan2(b[1] - a[1], b[0] - a[0])
    h2 = math.atan2(c[1] - b[1], c[0] - b[0])
    d = math.degrees(h2 - h1)
    return (d + 180.0) % 360.0 - 180.0


def _unit(a: Point, b: Point) -> Point:
    d = math.dist(a, b)
    return ((b[0] - a[0]) / d, (b[1] - a[1]) / d) if d > 1e-12 else (0.0, 0.0)


def _area_entries(level: Level, raw: RawPath, flags: list[frozenset[str]]) -> tuple[list[Point], list[frozenset[str]]]:
    """Add a point where the path crosses into a corridor polygon with different area flags."""
    polys = raw.corridor.polys
    points = list(raw.points)
    if len(polys) < 2 or not any(level.flags[p] for p in polys):
        return points, flags
    out_points = [points[0]]
    out_flags = [flags[0] | level.flags[polys[0]]]
    seg = 0
    for k, (left, right) in enumerate(raw.corridor.portals):
        before, after = level.flags[polys[k]], level.flags[polys[k + 1]]
        while seg < len(points) - 2 and not _crosses(points[seg], points[seg + 1], left, right):
            seg += 1
            out_points.append(points[seg])
            out_flags.append(flags[seg] | level.flags[polys[min(k, len(polys) - 1)]])
        # Entering an area with new flags gets a point; so does leaving a crouch / no-run area
        # (the character may speed up there). Leaving a jump area does not: the traversal lands.
        if (after - before) or ((before - after) - {"jump"}):
            x = _intersection(points[seg], points[seg + 1], left, right)
            if x is not None and math.dist(x, out_points[-1]) > 1e-9:
                out_points.append(x)
                out_flags.append(after)
    for j in range(seg + 1, len(points)):
        out_points.append(points[j])
        out_flags.append(flags[j] | (level.flags[polys[-1]] if j == len(points) - 1 else frozenset()))
    return out_points, out_flags


def _crosses(p: Point, q: Point, a: Point, b: Point) -> bool:
    return _intersection(p, q, a, b) is not None


def _intersection(p: Point, q: Point, a: Point, b: Point) -> Point | None:
    r = (q[0] - p[0], q[1] - p[1])
    s = (b[0] - a[0], b[1] - a[1])
    denom = r[0] * s[1] - r[1] * s[0]
    if abs(denom) < 1e-15:
        return None
    t = ((a[0] - p[0]) * s[1] - (a[1] - p[1]) * s[0]) / denom
    u = ((a[0] - p[0]) * r[1] - (a[1] - p[1]) * r[0]) / denom
    if -1e-9 <= t <= 1 + 1e-9 and -1e-9 <= u <= 1 + 1e-9:
        return (p[0] + r[0] * t, p[1] + r[1] * t)
    return None


def process_path(level: Level, raw: RawPath, options: ProcessOptions,
                 point_flags: list[frozenset[str]] | None = None, *, unchanged: bool | None = None) -> ProcessedPath:
    """Shape a funnel path for animations (see the module docstring for the steps). ``unchanged``:
    what ``keeps_raw_points(level, raw, options)`` gave, when the caller has asked it already."""
    if unchanged is None:
        unchanged = point_flags is None and keeps_raw_points(level, raw, options)
    if unchanged and point_flags is None:
        return unchanged_path(level, raw.points)
    notes: list[str] = []
    flags = list(point_flags) if point_flags is not None else [frozenset()] * len(raw.points)
    points, flags = _area_entries(level, raw, flags)

    # 2. Merge near points (the start and the goal stay where they are).
    merged_p, merged_f = [points[0]], [flags[0]]
    last = len(points) - 1
    for j in range(1, len(points)):
        p, f = points[j], flags[j]
        if math.dist(p, merged_p[-1]) < options.merge_tolerance and (j < last or len(merged_p) > 1):
            merged_f[-1] = merged_f[-1] | f
            if j == last:
                merged_p[-1] = p  # the goal wins over the interior point it swallows
            notes.append(f"merged a point within {options.merge_tolerance:g} m")
            continue
        merged_p.append(p)
        merged_f.append(f)
    points, flags = merged_p, merged_f

    # 3. Approach points before traversals.
    i = 1
    while i < len(points) - 1:
        if "jump" in flags[i] and FLAG_APPROACH not in flags[i - 1]:
            d = _unit(points[i], points[i + 1])
            for distance in (options.approach_distance, options.approach_distance / 2,
                             options.approach_distance / 4):
                a = (points[i][0] - d[0] * distance, points[i][1] - d[1] * distance)
                if math.dist(a, points[i - 1]) > options.merge_tolerance and \
                        segment_walkable(level, points[i - 1], a) and segment_walkable(level, a, points[i]):
                    points.insert(i, a)
                    flags.insert(i, frozenset({FLAG_APPROACH}))
                    notes.append(f"approach point {distance:g} m before the jump at point {i}")
                    i += 1
                    break
            else:
                notes.append(f"no room for an approach point before the jump at point {i}")
        i += 1

    # 4. Minimum segment length: shortcut across short segments where the level allows. One pass
    #    forward, stepping back one segment after a removal (the new segment may be short too).
    if options.min_segment > 0:
        k = 0
        while k < len(points) - 1 and len(points) > 2:
            short = math.dist(points[k], points[k + 1])
            if short >= options.min_segment - 1e-9:
                k += 1
                continue
            removed = False
            # Remove an interior end of the short segment, the far one first.
            for j in (k + 1, k) if k + 1 < len(points) - 1 else (k,):
                if j == 0 or j == len(points) - 1 or flags[j] - {FLAG_FAILSAFE}:
                    continue
                if segment_walkable(level, points[j - 1], points[j + 1]):
                    notes.append(f"removed point {j}: segment of {short:.2f} m is under the minimum "
                                 f"{options.min_segment:g} m")
                    del points[j]
                    del flags[j]
                    removed = True
                    break
            k = max(k - 1, 0) if removed else k + 1

    # 5. Opposite sharp turns too close together.
    k = 1
    t_next: float | None = None  # the turn at point k, when the last step computed it and moved nothing
    while k < len(points) - 2:
        t1 = t_next if t_next is not None else turn_angle(points[k - 1], points[k], points[k + 1])
        t2 = turn_angle(points[k], points[k + 1], points[k + 2])
        t_next = t2
        gap = math.dist(points[k], points[k + 1])
        if abs(t1) > options.sharp_turn_deg and abs(t2) > options.sharp_turn_deg and t1 * t2 < 0 \
                and gap < options.turn_space:
            moved = _spread(level, points, k, options)
            if moved is not None:
                points[k], points[k + 1] = moved
                t_next = None
                notes.append(f"moved the turns at points {k} and {k + 1} apart to "
                             f"{math.dist(*moved):.2f} m")
            else:
                flags[k] = flags[k] | {FLAG_FAILSAFE}
                notes.append(f"turns at points {k} and {k + 1} are {gap:.2f} m apart (need "
                             f"{options.turn_space:g} m) and the level has no room: fail-safe at point {k}")
        k += 1

    return ProcessedPath(points=points, flags=flags, raw_points=list(raw.points), notes=notes, level=level)



def unchanged_path(level: Level, raw_points: list[Point]) -> ProcessedPath:
    """What ``process_path`` gives for a raw path with these points when it keeps them
    (``keeps_raw_points``): the points as they are, no flags, no notes."""
    points = list(raw_points)
    path = ProcessedPath.__new__(ProcessedPath)  # (the fields set as ``__init__`` would, without its calls)
    path.__dict__.update(points=points, _heights=None, flags=[_NO_FLAGS] * len(points), _corridor=None,
                         raw_points=list(points), notes=[], level=level, _shape=tuple(points))
    return path


def keeps_raw_points(level: Level, raw: RawPath, options: ProcessOptions) -> bool:
    """Whether ``process_path`` (without point flags) leaves the raw points as they are, their flags
    empty and no note: no area flags along the corridor (step 1 adds nothing and, without a ``jump``
    flag, step 3 neither), no two points closer than ``merge_tolerance`` (step 2), no segment shorter
    than ``min_segment`` (step 4), no two opposite sharp turns closer than ``turn_space`` (step 5).
    The same tests the steps make, on the same floats (a heading per segment, as ``turn_angle``
    computes them), so that the fast path's result is the full one's, to the bit; the common case
    in a crowd (the full steps run where any of them would change something)."""
    points = raw.points
    polys = raw.corridor.polys
    if len(polys) >= 2:
        level_flags = level.flags
        for poly in polys:
            if level_flags[poly]:
                return False
    n = len(points)
    if n < 2:
        return True
    shortest = shortest_gap(options)
    atan2, dist = math.atan2, math.dist
    gaps = [dist(a, b) for a, b in zip(points, points[1:], strict=False)]
    if min(gaps) < shortest:
        return False
    if n < 4:
        return True
    headings = [atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(points, points[1:], strict=False)]
    sharp, space, degrees = options.sharp_turn_deg, options.turn_space, math.degrees
    t1 = (degrees(headings[1] - headings[0]) + 180.0) % 360.0 - 180.0
    for k in range(1, n - 2):
        t2 = (degrees(headings[k + 1] - headings[k]) + 180.0) % 360.0 - 180.0
        if abs(t1) > sharp and abs(t2) > sharp and t1 * t2 < 0 and gaps[k] < space:
            return False
        t1 = t2
    return True


def shortest_gap(options: ProcessOptions) -> float:
    """The shortest gap between two points that processing leaves as it is: under it step 2 merges
    them or step 4 removes one (``keeps_raw_points``)."""
    shortest = options.merge_tolerance
    if options.min_segment > 0 and options.min_segment - 1e-9 > shortest:
        shortest = options.min_segment - 1e-9
    return shortest


def area_flagged(level: Level) -> np.ndarray:
    """Whether each polygon of ``level`` has area flags (``_process.raw_points_kept``'s ``flagged``)."""
    return np.array([bool(f) for f in level.flags], dtype=np.bool_)


def batch_keeps_raw_points(batch: object, q: int, flagged: np.ndarray, options: ProcessOptions) -> bool | None:
    """``keeps_raw_points`` for query ``q`` of an ``anyangle.QueryBatch`` (found), on its output arrays,
    compiled (``_process.raw_points_kept``); None where the compiled floats cannot tell (a gap or a turn
    within ``_process.SURE`` of what it is compared with): then ask ``keeps_raw_points``."""
    verdict = _process.raw_points_kept(batch.offsets, q, batch.out_xy, batch.out_polys,  # type: ignore[attr-defined]
                                       flagged, shortest_gap(options), options.sharp_turn_deg, options.turn_space)
    return None if verdict == _process.UNSURE else verdict == _process.KEPT


def batch_points(batch: object, q: int) -> list[Point]:
    """Query ``q``'s path points of an ``anyangle.QueryBatch`` (found), start first: ``batch.path(q)[0]``
    without reading its polygons and entries."""
    o = batch.offsets  # type: ignore[attr-defined]
    return list(map(tuple, batch.out_xy[o[q, 0]:o[q + 1, 0]].tolist()))  # type: ignore[attr-defined, arg-type]


def warm_up_batch_checks() -> None:
    """Compile ``batch_keeps_raw_points``'s kernel (or load it from numba's cache) before a frame."""
    _process.warm_up()


def _corridor(level: Level, points: list[Point]) -> list[int]:
    """The polygons the polyline runs through, consecutive repeats merged (a segment that leaves the
    level adds none): on a grid in one compiled call, else (or where a walk cannot tell) segment by
    segment (``walk_polys``)."""
    mesh = build_mesh(level)
    if mesh.on_grid and len(points) >= 2:
        xy = np.array(points, dtype=np.float64)
        count = compiled().corridor_polys(mesh.off, mesh.px, mesh.py, mesh.nb, mesh.xs, mesh.ys, mesh.owner, mesh.tol,
                                          xy, len(points), mesh.corridor_buffer, mesh.walk_buffer, mesh.at)
        if count >= 0:
            return mesh.corridor_buffer[:count].tolist()
    polys: list[int] = []
    for a, b in zip(points, points[1:], strict=False):
        visited = walk_polys(level, a, b) or []
        for poly in visited:
            if not polys or polys[-1] != poly:
                polys.append(poly)
    return polys


def _spread(level: Level, points: list[Point], k: int, options: ProcessOptions) -> tuple[Point, Point] | None:
    a, b, c, d = points[k - 1], points[k], points[k + 1], points[k + 2]
    back = _unit(b, a)
    fwd = _unit(c, d)
    room_back, room_fwd = math.dist(a, b), math.dist(c, d)
    for step in range(1, 21):
        s = options.turn_space * step / 10.0
        if s >= room_back - options.min_segment or s >= room_fwd - options.min_segment:
            break
        nb = (b[0] + back[0] * s, b[1] + back[1] * s)
        nc = (c[0] + fwd[0] * s, c[1] + fwd[1] * s)
        if math.dist(nb, nc) < options.turn_space:
            continue
        if segment_walkable(level, a, nb) and segment_walkable(level, nb, nc) and segment_walkable(level, nc, d):
            return nb, nc
    return None

