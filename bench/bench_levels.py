"""Large levels through the real CLI (issue 21): every input within the README's limits answers in
seconds, or is refused by a documented limit.

    python bench/bench_levels.py [--polygons 100000] [--repeat 2] [--case strip ...]

Each case is written to a temporary file by the generators below (deterministic; nothing ships),
then ``locomo path`` runs on it as its own process; the row gives its CPU time (user + system, from
``wait4``), wall time, peak RSS and exit code, with the machine's load. The cases are the shapes
that cost the most per polygon: a strip of quads whose long sides are two lines of collinear edges
(the portal builder's worst case before issue 21), an open field of quads, its triangles, a comb
whose teeth are dead ends searched in full (no route to the goal: the whole component is
expanded), floors stacked on one footprint, and a file of vertices only.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import ROOT, machine  # noqa: E402


def strip(n: int) -> tuple[str, str, str]:
    """n unit quads in a row along x (plan x, z; y up)."""
    lines = [f"v {i} 0 {j}" for i in range(n + 1) for j in (0, 1)]
    lines += [f"f {2 * i + 1} {2 * i + 3} {2 * i + 4} {2 * i + 2}" for i in range(n)]
    return "\n".join(lines) + "\n", "0.5,0,0.5", f"{n - 0.5},0,0.5"


def _field(n: int, triangles: bool) -> tuple[str, str, str]:
    side = max(1, int((n / (2 if triangles else 1)) ** 0.5))
    lines = [f"v {i} 0 {j}" for i in range(side + 1) for j in range(side + 1)]

    def v(i: int, j: int) -> int:
        return i * (side + 1) + j + 1

    for i in range(side):
        for j in range(side):
            a, b, c, d = v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)
            if triangles:
                lines += [f"f {a} {b} {c}", f"f {a} {c} {d}"]
            else:
                lines.append(f"f {a} {b} {c} {d}")
    return "\n".join(lines) + "\n", "0.5,0,0.5", f"{side - 0.5},0,{side - 0.3}"


def field(n: int) -> tuple[str, str, str]:
    return _field(n, triangles=False)


def hexagons(n: int) -> tuple[str, str, str]:
    """The open field with each quad's bottom edge split in three: six corners a face (the corner
    limit's average); the quad below meets it by three partial portals on its whole top edge."""
    side = max(1, int((min(n, 400_000 // 6)) ** 0.5))  # within the corner limit
    lines = [f"v {i / 3} 0 {j}" for i in range(3 * side + 1) for j in range(side + 1)]

    def v(i: int, j: int) -> int:
        return i * (side + 1) + j + 1

    for i in range(side):
        for j in range(side):
            ring = [v(3 * i + k, j) for k in range(4)] + [v(3 * i + 3, j + 1), v(3 * i, j + 1)]
            lines.append("f " + " ".join(map(str, ring)))
    return "\n".join(lines) + "\n", "0.5,0,0.5", f"{side - 0.5},0,{side - 0.3}"


def triangles(n: int) -> tuple[str, str, str]:
    return _field(n, triangles=True)


def comb(n: int) -> tuple[str, str, str]:
    """A spine of quads with a tooth of quads below every other one; the goal is on an island
    apart, so the search expands every polygon before it says there is no route."""
    teeth = max(1, n // 22)
    length = 2 * teeth
    verts: list[tuple[float, float]] = []
    index: dict[tuple[int, int], int] = {}

    def v(x: int, y: int) -> int:
        if (x, y) not in index:
            verts.append((x, y))
            index[(x, y)] = len(verts)
        return index[(x, y)]

    faces = [(v(x, 0), v(x + 1, 0), v(x + 1, 1), v(x, 1)) for x in range(length)]
    for t in range(teeth):
        x = 2 * t
        for k in range(20):
            faces.append((v(x, -k - 1), v(x + 1, -k - 1), v(x + 1, -k), v(x, -k)))
    island = [(length + 5, 0), (length + 6, 0), (length + 6, 1), (length + 5, 1)]
    faces.append(tuple(v(x, y) for x, y in island))
    lines = [f"v {x} 0 {-y}" for x, y in verts]  # plan (x, z) with z = -y keeps faces counter-clockwise
    lines += ["f " + " ".join(str(i) for i in reversed(f)) for f in faces]
    return "\n".join(lines) + "\n", "0.5,0,-0.5", f"{length + 5.5},0,-0.5"


def stacked(n: int) -> tuple[str, str, str]:
    """Floors 3 m apart on one footprint: a strip of quads per floor (portals only within a floor)."""
    floors = 10
    per = max(1, n // floors)
    lines: list[str] = []
    for f in range(floors):
        base = f * 2 * (per + 1)
        lines += [f"v {i} {3 * f} {j}" for i in range(per + 1) for j in (0, 1)]
        lines += [f"f {base + 2 * i + 1} {base + 2 * i + 3} {base + 2 * i + 4} {base + 2 * i + 2}" for i in range(per)]
    return "\n".join(lines) + "\n", "0.5,0,0.5", f"{per - 0.5},0,0.5"


def vertices_only(n: int) -> tuple[str, str, str]:
    """Vertices and no face at all (a careless export): n x 40 of them."""
    rng = random.Random(0)
    lines = [f"v {rng.uniform(-1e3, 1e3):.6f} {rng.uniform(-1e3, 1e3):.6f} {rng.uniform(-1e3, 1e3):.6f}"
             for _ in range(n * 40)]
    return "\n".join(lines) + "\n", "0,0,0", "1,0,1"


def polyline(n: int) -> tuple[str, str, str]:
    """A polyline .json of n points (issue 21's 100,000-point path): a random walk of 2 m steps
    turning up to 60 degrees at each point, which ``path`` shapes (merges, minimum segments)."""
    rng = random.Random(0)
    x = y = heading = 0.0
    points = []
    for _ in range(n):
        points.append(f"[{x:.4f}, {y:.4f}]")
        heading += rng.uniform(-1.05, 1.05)
        x, y = x + 2 * math.cos(heading), y + 2 * math.sin(heading)
    return "[" + ", ".join(points) + "]\n", "", ""


CASES: dict[str, Callable[[int], tuple[str, str, str]]] = {
    "strip": strip, "field": field, "hexagons": hexagons, "triangles": triangles, "comb": comb, "stacked": stacked,
    "vertices only": vertices_only, "polyline": polyline,
}


def run(path: Path, start: str, goal: str, root: Path = ROOT) -> tuple[float, float, int, int, str]:
    """(CPU s, wall s, peak RSS MB, exit code, what it said) of one ``locomo path`` process, reaped
    by ``wait4`` so that the figures are its own."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        wall = time.perf_counter()
        ends = ["--from", start, "--to", goal] if start else []
        proc = subprocess.Popen([sys.executable, str(root / "cli.py"), "path", str(path), *ends], stdout=out,
                                stderr=err, cwd=root)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - wall
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        said = (err.read().decode(errors="replace").strip().splitlines()[-1:]
                or out.read(4096).decode(errors="replace").splitlines()[:1] or [""])
    return usage.ru_utime + usage.ru_stime, wall, usage.ru_maxrss // 1024, proc.returncode, said[0][:140]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--polygons", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--case", action="append", choices=sorted(CASES))
    parser.add_argument("--against", type=Path, help="another tree (/work/main): each run there too, in turn")
    args = parser.parse_args()
    print(f"Machine: {machine()}; load {os.getloadavg()[0]:.1f} at the start")
    print("| case | tree | file | CPU s | wall s | peak RSS | exit | says |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    trees = [("this", ROOT)] + ([("against", args.against.resolve())] if args.against else [])
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.case or list(CASES):
            text, start, goal = CASES[name](args.polygons)
            path = Path(tmp) / f"{name.replace(' ', '_')}.{'json' if name == 'polyline' else 'obj'}"
            path.write_text(text)
            for _ in range(args.repeat):
                for tree, root in trees:
                    cpu, wall, rss, code, said = run(path, start, goal, root)
                    print(f"| {name}, {args.polygons:,} | {tree} | {path.stat().st_size / 2**20:.1f} MiB | {cpu:.1f} "
                          f"| {wall:.1f} | {rss} MB | {code} | {said} |", flush=True)
    print(f"load {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
