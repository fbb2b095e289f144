"""Validation benchmarks (issue 2): start-up against check-jsonschema, scale, alias bombs.

    python bench/bench_validate.py [--rounds 15]

Prints Markdown rows for docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import os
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


def stances_without_starts(n: int) -> str:
    """A set of ``n`` stances without a start clip (G005 for each), chained by stance changes."""
    lines = ["format: 1", f"name: no_starts_{n}", "default_stance: s0", "stances:"]
    clips = []
    for i in range(n):
        lines += [f"  s{i}:", f"    idle: [i{i}]", "    changes:",
                  f"      - {{clip: c{i}, to: s{(i + 1) % n}, space: 0.3}}"]
        clips += [f"  c{i}: {{duration: 0.5}}", f"  i{i}: {{duration: 2.0, loop: true}}"]
    return "\n".join(lines + ["clips:", *clips]) + "\n"


def not_final_chain(n: int) -> str:
    """A gait whose stop starts a chain of ``n`` not-final clips, each naming the next in ``then``;
    the last one is final (every link of the chain is checked by G003)."""
    lines = ["format: 1", f"name: chain_{n}", "default_stance: stand", "stances:", "  stand:",
             "    idle: [idle]", "    pretransfer: [{clip: start, transfer: walk, direction: 0, space: 1.0, "
             "exit_foot: left}]", "transfers:", "  walk:", "    stance: stand", "    loop: [walk_loop]",
             "    speed: 1.4", "    cycle: {length: 1.1, left: [0.0, 0.6], right: [0.5, 0.1]}", "    posttransfer:"]
    clips = ["  idle: {duration: 2.0, loop: true}", "  start: {duration: 0.9}",
             "  walk_loop: {duration: 1.1, loop: true}"]
    for i in range(n):
        last = i == n - 1
        then = "" if last else f", final: false, then: [p{i + 1}]"
        # each link turns back into the gait, where the next one starts (R007); the last one stops
        target = "{stance: stand}" if last else "{transfer: walk}, turn: 90"
        lines.append(f"      - {{clip: p{i}, to: {target}, space: 1.0, entry_foot: left{then}}}")
        clips.append(f"  p{i}: {{duration: 0.5}}")
    return "\n".join(lines + ["clips:", *clips]) + "\n"


def worst_cases() -> None:
    """The issue-21 worst cases of the validator: G005 on 15,000 stances, G003 on a 32,000-clip chain."""
    from toolkit.validate import validate_file

    for label, text in (("15,000 stances without a start (G005 each)", stances_without_starts(15_000)),
                        ("a not-final chain of 32,000 clips (G003)", not_final_chain(32_000))):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "worst.yaml"
            path.write_text(text)
            start, cpu = time.perf_counter(), time.process_time()
            result = validate_file(path)
            took, cpu = time.perf_counter() - start, time.process_time() - cpu
        rules = sorted({f.rule for f in result.findings})
        print(f"| {label} ({len(text) / 1e6:.1f} MB) | library `validate_file` {cpu:.1f} s CPU, {took:.1f} s wall "
              f"(load {os.getloadavg()[0]:.1f}) | findings {len(result.findings):,} ({', '.join(rules)}) |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--worst", action="store_true", help="only the issue-21 worst cases")
    args = parser.parse_args()
    if args.worst:
        worst_cases()
        return
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    alias_bomb()
    startup(args.rounds)
    scale()


if __name__ == "__main__":
    main()
