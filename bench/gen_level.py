"""A deterministic rooms-and-corridors grid map in the Moving AI format (like den312d, any size).

    python bench/gen_level.py OUT.map [--width 247] [--height 167] [--seed 312]

The Moving AI benchmark maps are not all on this machine; the runtime's crowd target names a
247 x 167 map of Dragon Age rooms and corridors. This writes one of that size and kind: rooms of
5-22 cells placed without overlap, some with pillars, joined by a spanning tree of one- to
three-cell corridors plus a few loops, all inside a blocked border (``@``, passable ``.``). The
same arguments always give the same file.
"""

from __future__ import annotations

import argparse
import random
import sys
from pathlib import Path


def generate(width: int = 247, height: int = 167, seed: int = 312) -> list[str]:
    """The map's rows (``.`` passable, ``@`` blocked), ``height`` rows of ``width`` cells."""
    if width < 16 or height < 16:
        raise ValueError("a rooms-and-corridors map needs at least 16 x 16 cells")
    rng = random.Random(seed)
    grid = [["@"] * width for _ in range(height)]
    rooms: list[tuple[int, int, int, int]] = []  # x0, y0, x1, y1 (exclusive)
    target = max(4, width * height // 500)
    for _ in range(target * 40):
        if len(rooms) >= target:
            break
        w, h = rng.randint(5, min(22, width // 3)), rng.randint(5, min(22, height // 3))
        x0, y0 = rng.randint(1, width - w - 1), rng.randint(1, height - h - 1)
        if any(x0 < b[2] + 2 and b[0] < x0 + w + 2 and y0 < b[3] + 2 and b[1] < y0 + h + 2 for b in rooms):
            continue
        rooms.append((x0, y0, x0 + w, y0 + h))
    for x0, y0, x1, y1 in rooms:
        for y in range(y0, y1):
            for x in range(x0, x1):
                grid[y][x] = "."
        if x1 - x0 >= 10 and y1 - y0 >= 10 and rng.random() < 0.5:  # pillars
            for y in range(y0 + 3, y1 - 3, 4):
                for x in range(x0 + 3, x1 - 3, 4):
                    grid[y][x] = "@"
    centres = [((x0 + x1) // 2, (y0 + y1) // 2) for x0, y0, x1, y1 in rooms]
    # Prim's spanning tree over the rooms' centres (Manhattan distance), then a few loops.
    joined, edges = {0}, []
    while len(joined) < len(rooms):
        a, b = min(((a, b) for a in joined for b in range(len(rooms)) if b not in joined),
                   key=lambda e: abs(centres[e[0]][0] - centres[e[1]][0]) + abs(centres[e[0]][1] - centres[e[1]][1]))
        edges.append((a, b))
        joined.add(b)
    for _ in range(len(rooms) // 4):
        edges.append((rng.randrange(len(rooms)), rng.randrange(len(rooms))))
    for a, b in edges:
        (ax, ay), (bx, by) = centres[a], centres[b]
        half = rng.choice((0, 0, 1))  # one or three cells wide
        corner = (bx, ay) if rng.random() < 0.5 else (ax, by)
        for (px, py), (qx, qy) in (((ax, ay), corner), (corner, (bx, by))):
            for x in range(min(px, qx) - half, max(px, qx) + half + 1):
                for y in range(min(py, qy) - half, max(py, qy) + half + 1):
                    if 0 < x < width - 1 and 0 < y < height - 1:
                        grid[y][x] = "."
    return ["".join(row) for row in grid]


def write_map(path: Path, rows: list[str]) -> None:
    text = f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n"
    path.write_text(text, encoding="ascii")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--width", type=int, default=247)
    parser.add_argument("--height", type=int, default=167)
    parser.add_argument("--seed", type=int, default=312)
    args = parser.parse_args(argv)
    write_map(args.out, generate(args.width, args.height, args.seed))
    print(f"wrote {args.out} ({args.width} x {args.height}, seed {args.seed})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
