"""How fast `locomo lsp` answers a change with diagnostics (target: under 300 ms for a 200-clip set).

A real client (toolkit.lsp.client, Content-Length framed JSON-RPC over the server's stdin/stdout)
opens a generated set, then changes one figure at a time and waits for the diagnostics of that
version. The time is from sending the didChange to the publishDiagnostics arriving: the debounce
pause (toolkit.lsp.server.DEBOUNCE_S) plus validation plus both framings. Side by side, in the same
run, validate_text on the same texts in this process shows what the validation alone costs. A
second case types ten keystrokes 40 ms apart and times from the last one.

    python bench/bench_lsp.py [--clips 200] [--changes 30] [--runs 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from gen_animset import clip_count, generate  # noqa: E402
from toolkit.lsp.client import StdioClient  # noqa: E402
from toolkit.lsp.server import DEBOUNCE_S  # noqa: E402
from toolkit.validate import validate_text  # noqa: E402


def _ms(values: list[float]) -> str:
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]
    return f"median {statistics.median(ordered):.0f} ms, p95 {p95:.0f} ms, max {ordered[-1]:.0f} ms"


def run(clips: int, changes: int) -> dict[str, list[float]]:
    text = generate(clips)
    folder = Path(tempfile.mkdtemp(prefix="bench_lsp_"))
    path = folder / "set.yaml"
    path.write_text(text)
    uri = path.as_uri()
    lines = text.split("\n")
    row = next(i for i, t in enumerate(lines) if "speed: 1.4" in t)
    col = lines[row].index("1.4")
    out: dict[str, list[float]] = {"change": [], "validate": [], "typing": []}
    with StdioClient([sys.executable, str(ROOT / "cli.py"), "lsp"], cwd=ROOT) as client:
        client.initialize(folder)
        client.open(uri, text)
        found = client.diagnostics(uri, 1, timeout=60)
        assert not [d for d in found if d["severity"] == 1], found[:3]
        value = "1.4"
        for i in range(changes):
            new = f"1.{4 + (i % 5)}"
            sent = time.perf_counter()
            version = client.edit(uri, row, col, row, col + len(value), new)
            at, _ = client.wait_diagnostics(uri, version, timeout=60)
            out["change"].append((at - sent) * 1000)
            lines[row] = lines[row][:col] + new + lines[row][col + len(value):]
            value = new
            start = time.perf_counter()
            validate_text("\n".join(lines), str(path))
            out["validate"].append((time.perf_counter() - start) * 1000)
            time.sleep(0.05)
        for _ in range(max(3, changes // 6)):  # ten keystrokes 40 ms apart: time from the last one
            for _key in range(10):
                new = f"1.{4 + (_key % 5)}"
                sent = time.perf_counter()
                version = client.edit(uri, row, col, row, col + len(value), new)
                value = new
                time.sleep(0.04)
            at, _ = client.wait_diagnostics(uri, version, timeout=60)
            out["typing"].append((at - sent) * 1000)
            while not client.notifications.empty():  # earlier keystrokes' publications, if any
                client.notifications.get_nowait()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clips", type=int, default=200)
    parser.add_argument("--changes", type=int, default=30)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    print(f"set: {clip_count(generate(args.clips))} clips; debounce {DEBOUNCE_S * 1000:.0f} ms")
    for n in range(args.runs):
        r = run(args.clips, args.changes)
        print(f"run {n + 1}: change -> diagnostics {_ms(r['change'])}; validate_text alone {_ms(r['validate'])}; "
              f"last of 10 keystrokes -> diagnostics {_ms(r['typing'])}")


if __name__ == "__main__":
    main()
