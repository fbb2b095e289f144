"""Validation benchmarks (issue 2): start-up against check-jsonschema, scale, alias bombs.

    python bench/bench_validate.py [--rounds 15]

Prints Markdown rows for docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine, median, side_by_side  # noqa: E402
from gen_animset import clip_count, generate  # noqa: E402


def startup(rounds: int) -> None:
    locomo = shutil.which("locomo")
    cjs = shutil.which("check-jsonschema")
    if not locomo or not cjs:
        print("locomo or check-jsonschema not on PATH (pip install -e '.[bench]')")
        return
    times = side_by_side({
        "locomo validate": [locomo, "validate", "animsets/soldier.yaml"],
        "check-jsonschema": [cjs, "--schemafile", "schemas/animset.schema.json", "animsets/soldier.yaml"],
    }, rounds)
    a, b = median(times["locomo validate"]), median(times["check-jsonschema"])
    print(f"| start-up, soldier.yaml, median of {rounds} alternating runs | locomo validate {a * 1000:.0f} ms "
          f"| check-jsonschema (schema only) {b * 1000:.0f} ms | ratio {a / b:.2f} |")


def scale() -> None:
    from toolkit.validate import validate_file

    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n, repeats in ((10_000, 3), (100_000, 1)):
            path = Path(tmp) / f"gen_{n}.yaml"
            text = generate(n)
            path.write_text(text)
            warm = []
            for _ in range(repeats):
                start = time.perf_counter()
                result = validate_file(path)
                warm.append(time.perf_counter() - start)
            assert result.ok, result.findings[:3]
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "cli", "validate", str(path)], cwd=ROOT,
                           stdout=subprocess.DEVNULL, check=False)
            cold = time.perf_counter() - start
            results[n] = min(warm)
            print(f"| {clip_count(text):,} clips ({len(text) / 1e6:.1f} MB) | library, best of {repeats}: "
                  f"{min(warm):.2f} s | CLI, whole process: {cold:.2f} s |")
    print(f"| 10x the clips | time ratio (library) {results[100_000] / results[10_000]:.1f}x |")


def alias_bomb() -> None:
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    prev = "a"
    for name in "bcdefghi":
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
        prev = name
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bomb.yaml"
        path.write_text("\n".join(lines) + "\n")
        # VmHWM, not ru_maxrss: on Linux ru_maxrss survives exec and would count this parent.
        code = ("import sys, time; from toolkit.validate import validate_file; "
                "t = time.perf_counter(); r = validate_file(sys.argv[1]); "
                "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1]; "
                "print(time.perf_counter() - t, hwm, [f.rule for f in r.findings])")
        out = subprocess.run([sys.executable, "-c", code, str(path)], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.split(" ", 2)
        seconds, rss_kb = float(out[0]), int(out[1])
        print(f"| billion laughs (9 levels x 9) | refused in {seconds * 1000:.2f} ms | peak RSS of the "
              f"whole process {rss_kb / 1024:.0f} MB | findings {out[2].strip()} |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    alias_bomb()
    startup(args.rounds)
    scale()


if __name__ == "__main__":
    main()
