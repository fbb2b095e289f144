"""The scenarios the judge runs: sweeps of distances and corners, zigzags, flagged areas, levels.

A ``Scenario`` is plain data (picklable, sent to worker processes): its ``id`` alone rebuilds it
(``scenario_from_id``), so a failing scenario named in a report can be run again by hand. Ids:

- ``straight/d=3.25/f=90``: a straight path of 3.25 m from the set's default stance, the character
  facing 90 degrees to the left of it (distances 0.25-25 m every 0.25 m; facings 0, 45, 90, 135, 180);
- ``corners/a=35/L``: two 8 m legs meeting at a corner that turns 35 degrees left (``R``: right),
  angles 5-175 every 5;
- ``zigzag/a=90/g=2``: 8 m, a corner of 90 degrees left, 2 m, the same corner to the right, 8 m;
- ``flags/crouch``, ``flags/no_run``, ``flags/jump``: 12 m with the middle 4 m flagged;
  ``flags/start=crouch/d=3``: 3 m of open ground from another stance (one scenario per stance);
- ``levels/NAME/s=SEED/K``: the K-th random start and goal on the level file NAME (walkable points
  drawn from the level's polygons, by area); ``levels/NAME.scen/K``: row K of a Moving AI scenario file.

Synthetic corpora lie on open ground; their walkable area, for clearance, is a hallway
``HALLWAY_HALF_WIDTH_M`` either side of the path (see docs/quality.md).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, UsageError

CORPORA = ("straight", "corners", "zigzag", "flags", "levels")
DEFAULT_CORPORA = ("straight", "corners", "zigzag", "flags")
ATLAS_CORPORA = ("straight", "corners")
"""The corpora the coverage atlas is drawn from."""
MAX_SEED = 2**63 - 1
"""Run when no ``--corpus`` is given (``levels`` needs ``--level``; given a level, it runs too)."""
STRAIGHT_DISTANCES = tuple(round(0.25 * k, 2) for k in range(1, 101))
STRAIGHT_FACINGS = (0, 45, 90, 135, 180)
CORNER_ANGLES = tuple(range(5, 180, 5))
CORNER_LEG_M = 8.0
ZIGZAG_ANGLES = (45, 90, 135)
ZIGZAG_GAPS = (1.0, 2.0, 3.0, 4.0, 6.0)
FLAG_AREAS = ("crouch", "no_run", "jump")
FLAG_LENGTH_M = 12.0
START_STANCE_DISTANCES = (3.0, 8.0)
HALLWAY_HALF_WIDTH_M = 1.0
DEFAULT_LEVEL_SCENARIOS = 20
MAX_SCENARIOS = 100_000


@dataclass(frozen=True)
class Scenario:
    """One path to plan and play, and how the character starts."""

    id: str
    corpus: str
    points: tuple[tuple[float, float], ...]
    flags: tuple[frozenset[str], ...]
    facing: float | None = None
    """Start facing in degrees (None: along the first segment)."""
    start_stance: str | None = None
    """Start stance name (None: the set's default stance)."""
    level: str | None = None
    """The level file of a ``levels`` scenario (its walkable area); None: a hallway around the path."""
    distance: float | None = None
    """Straight corpus: the distance (for the duration regret)."""
    facing_offset: float | None = None
    angle: float | None = None
    """Corners: the signed corner angle (positive left)."""
    tags: tuple[str, ...] = field(default=())

    def path_dict(self) -> dict[str, object]:
        return path_document(self, self.points, self.flags)


def path_document(scenario: Scenario, points: Sequence[tuple[float, float]],
                  flags: Sequence[frozenset[str]]) -> dict[str, object]:
    """The scenario's path as a polyline document: points and flags, and what else the run started
    from, ``start_heading`` (degrees; only when the scenario gives a facing) and ``start_stance``
    (only when not the set's default)."""
    doc: dict[str, object] = {"points": [[round(x, 6), round(y, 6)] for x, y in points],
                              "flags": [sorted(f) for f in flags]}
    if scenario.facing is not None:
        doc["start_heading"] = round(float(scenario.facing), 6) + 0.0
    if scenario.start_stance is not None:
        doc["start_stance"] = scenario.start_stance
    return doc


def _pt(x: float, y: float) -> tuple[float, float]:
    return (round(x, 9) + 0.0, round(y, 9) + 0.0)


def straight(distance: float, facing_offset: float) -> Scenario:
    return Scenario(f"straight/d={distance:g}/f={facing_offset:g}", "straight", ((0.0, 0.0), (float(distance), 0.0)),
                    (frozenset(), frozenset()), facing=float(facing_offset), distance=float(distance),
                    facing_offset=float(facing_offset))


def corner(angle: float, side: str) -> Scenario:
    signed = angle if side == "L" else -angle
    r = math.radians(signed)
    pts = ((0.0, 0.0), (CORNER_LEG_M, 0.0), _pt(CORNER_LEG_M + CORNER_LEG_M * math.cos(r), CORNER_LEG_M * math.sin(r)))
    return Scenario(f"corners/a={angle:g}/{side}", "corners", pts, (frozenset(),) * 3, angle=float(signed))


def zigzag(angle: float, gap: float) -> Scenario:
    r = math.radians(angle)
    p1 = (CORNER_LEG_M, 0.0)
    p2 = _pt(p1[0] + gap * math.cos(r), gap * math.sin(r))
    p3 = _pt(p2[0] + CORNER_LEG_M, p2[1])  # back to the first heading: the opposite corner
    return Scenario(f"zigzag/a={angle:g}/g={gap:g}", "zigzag", ((0.0, 0.0), p1, p2, p3), (frozenset(),) * 4,
                    angle=float(angle))


def flag_area(flag: str) -> Scenario:
    third = FLAG_LENGTH_M / 3
    pts: tuple[tuple[float, float], ...]
    if flag == "jump":  # a jump point in the middle: the traversal's obstacle
        pts = ((0.0, 0.0), (FLAG_LENGTH_M / 2, 0.0), (FLAG_LENGTH_M, 0.0))
        fl: tuple[frozenset[str], ...] = (frozenset(), frozenset({"jump"}), frozenset())
    else:
        pts = ((0.0, 0.0), (third, 0.0), (2 * third, 0.0), (FLAG_LENGTH_M, 0.0))
        fl = (frozenset(), frozenset({flag}), frozenset(), frozenset())
    return Scenario(f"flags/{flag}", "flags", pts, fl)


def start_stance(stance: str, distance: float) -> Scenario:
    return Scenario(f"flags/start={stance}/d={distance:g}", "flags", ((0.0, 0.0), (float(distance), 0.0)),
                    (frozenset(), frozenset()), start_stance=stance, distance=None)


# -- levels -------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ScenRow:
    map_file: str
    start: tuple[float, float]
    goal: tuple[float, float]
    optimal: float


def read_scen(path: Path) -> list[ScenRow]:
    """Rows of a Moving AI ``.scen`` file (version 1): bucket, map, width, height, start x, y, goal x, y,
    optimal length. Cell coordinates become cell centres (x + 0.5, y + 0.5)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None
    rows: list[ScenRow] = []
    for n, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or (n == 1 and line.lower().startswith("version")):
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) < 9:
            raise InputError(f"{path}:{n}:1: a scenario row has 9 fields (bucket, map, width, height, start x, y, "
                             f"goal x, y, optimal length); this one has {len(parts)}")
        try:
            sx, sy, gx, gy = (int(v) for v in parts[4:8])
            optimal = float(parts[8])
        except ValueError:
            raise InputError(f"{path}:{n}:1: start, goal and length must be numbers") from None
        rows.append(ScenRow(parts[1], (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5), optimal))
    if not rows:
        raise InputError(f"{path}: no scenario rows")
    return rows


def scen_map(path: Path, rows: Sequence[ScenRow]) -> Path:
    """The map a ``.scen`` file names, looked for beside it (its folder path is the benchmark's own)."""
    name = Path(rows[0].map_file).name
    candidate = path.parent / name
    if candidate.is_file():
        return candidate
    stem = path.name[:-5] if path.name.endswith(".scen") else path.stem
    if (path.parent / stem).is_file():
        return path.parent / stem
    raise InputError(f"{path}: the map it names ({rows[0].map_file}) is not beside it as {candidate}")


def _seed(*parts: object) -> np.random.Generator:
    """A generator seeded by the parts (a file name is hashed), so that every pair is drawn alone."""
    words = [zlib.crc32(p.encode()) if isinstance(p, str) else int(p) for p in parts  # type: ignore[call-overload]
             ]
    return np.random.default_rng(words)


def random_pair(level: object, name: str, seed: int, k: int, attempt: int = 0,
                ) -> tuple[tuple[float, float], tuple[float, float]]:
    """Start and goal of the ``k``-th random pair on a level (plan metres): points drawn uniformly over
    the walkable area (a polygon by area, a point in it by a triangle fan); ``attempt`` draws again
    when a pair has no route."""
    from ..navigation.level import Level

    assert isinstance(level, Level)
    rng = _seed(name, seed, k, attempt)
    polys = [level.polygon(i) for i in range(len(level.polys))]
    areas = np.array([max(_area(p), 0.0) for p in polys])
    if areas.sum() <= 0:
        raise InputError(f"{name}: no walkable area")
    cum = np.cumsum(areas) / areas.sum()

    def point() -> tuple[float, float]:
        i = int(np.searchsorted(cum, rng.random(), side="right"))
        poly = polys[min(i, len(polys) - 1)]
        tri = [(poly[0], poly[j], poly[j + 1]) for j in range(1, len(poly) - 1)]
        ta = np.array([abs(_area(list(t))) for t in tri])
        j = int(np.searchsorted(np.cumsum(ta) / ta.sum(), rng.random(), side="right")) if ta.sum() > 0 else 0
        a, b, c = tri[min(j, len(tri) - 1)]
        u, v = rng.random(), rng.random()
        if u + v > 1:
            u, v = 1 - u, 1 - v
        return (a[0] + u * (b[0] - a[0]) + v * (c[0] - a[0]), a[1] + u * (b[1] - a[1]) + v * (c[1] - a[1]))

    return point(), point()


def _area(p: Sequence[tuple[float, float]]) -> float:
    return 0.5 * sum(p[i][0] * p[(i + 1) % len(p)][1] - p[(i + 1) % len(p)][0] * p[i][1] for i in range(len(p)))


def level_scenario(level_file: Path, k: int, seed: int, row: ScenRow | None = None) -> Scenario:
    """A ``levels`` scenario before its path is found (``points`` hold only start and goal, in the
    level's own plan coordinates; ``run`` finds and processes the path)."""
    name = level_file.name
    if row is not None:
        return Scenario(f"levels/{name}/{k}", "levels", (row.start, row.goal), (frozenset(), frozenset()),
                        level=str(level_file))
    return Scenario(f"levels/{name}/s={seed}/{k}", "levels", (), (), level=str(level_file), tags=(str(seed), str(k)))


# -- the corpora ----------------------------------------------------------------------------------

def build(corpora: Sequence[str], stances: Sequence[str], default_stance: str, levels: Sequence[Path] = (),
          scenarios: int | None = None, seed: int = 0) -> list[Scenario]:
    """Every scenario of the named corpora, in a fixed order. ``stances`` are the set's stance names
    (the start-stance scenarios use the others); ``scenarios`` is how many pairs per level."""
    unknown = [c for c in corpora if c not in CORPORA]
    if unknown:
        raise UsageError(f"unknown corpus {', '.join(unknown)}; known: {', '.join(CORPORA)}")
    if scenarios is not None and not 1 <= scenarios <= MAX_SCENARIOS:
        raise UsageError(f"--scenarios must be between 1 and {MAX_SCENARIOS:,}")
    if not 0 <= seed <= MAX_SEED:
        raise UsageError(f"--seed must be between 0 and {MAX_SEED:,}")
    out: list[Scenario] = []
    for corpus in corpora:
        if corpus == "straight":
            out += [straight(d, f) for f in STRAIGHT_FACINGS for d in STRAIGHT_DISTANCES]
        elif corpus == "corners":
            out += [corner(a, side) for side in ("L", "R") for a in CORNER_ANGLES]
        elif corpus == "zigzag":
            out += [zigzag(a, g) for a in ZIGZAG_ANGLES for g in ZIGZAG_GAPS]
        elif corpus == "flags":
            out += [flag_area(f) for f in FLAG_AREAS]
            out += [start_stance(s, d) for s in stances if s != default_stance for d in START_STANCE_DISTANCES]
        elif corpus == "levels":
            if not levels:
                raise UsageError("the levels corpus needs --level FILE (a navmesh .obj, a grid .map or a .scen)")
            n = scenarios or DEFAULT_LEVEL_SCENARIOS
            for lf in levels:
                if lf.suffix.lower() == ".scen":
                    rows = read_scen(lf)
                    picks = sorted(set(np.linspace(0, len(rows) - 1, min(n, len(rows))).round().astype(int).tolist()))
                    out += [level_scenario(lf, k, seed, rows[k]) for k in picks]
                else:
                    out += [level_scenario(lf, k, seed) for k in range(n)]
    return out


def scenario_from_id(sid: str, levels: Sequence[Path] = ()) -> Scenario:
    """Rebuild a scenario from its id (levels scenarios need their level among ``levels``)."""
    parts = sid.split("/")
    try:
        kind = parts[0]
        if kind == "straight" and len(parts) == 3:
            return straight(float(parts[1][2:]), float(parts[2][2:]))
        if kind == "corners" and len(parts) == 3 and parts[2] in ("L", "R"):
            return corner(float(parts[1][2:]), parts[2])
        if kind == "zigzag" and len(parts) == 3:
            return zigzag(float(parts[1][2:]), float(parts[2][2:]))
        if kind == "flags" and len(parts) == 2 and parts[1] in FLAG_AREAS:
            return flag_area(parts[1])
        if kind == "flags" and len(parts) == 3 and parts[1].startswith("start="):
            return start_stance(parts[1][6:], float(parts[2][2:]))
        if kind == "levels" and len(parts) >= 3:
            name = parts[1]
            match = [p for p in levels if p.name == name]
            if not match:
                raise UsageError(f"scenario {sid}: give its level with --level {name}")
            if name.endswith(".scen"):
                k = int(parts[2])
                return level_scenario(match[0], k, 0, read_scen(match[0])[k])
            return level_scenario(match[0], int(parts[3]), int(parts[2][2:]))
    except (ValueError, IndexError):
        pass
    raise UsageError(f"'{sid}' is not a scenario id (see docs/quality.md)")


__all__ = ["CORPORA", "DEFAULT_CORPORA", "HALLWAY_HALF_WIDTH_M", "Scenario", "build", "read_scen", "scenario_from_id"]
