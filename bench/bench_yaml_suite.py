"""The YAML test suite through `locomo validate` (issue 9): exit codes and time per document.

    python bench/bench_yaml_suite.py [--processes 25]

Every document is validated in-process (exit code, no traceback, time); the ``--processes`` largest
ones are also run as a whole `locomo validate` process each, start-up included.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from typer.testing import CliRunner  # noqa: E402

from cli import app  # noqa: E402
from common import machine  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--processes", type=int, default=25)
    args = parser.parse_args()
    cases = json.loads((ROOT / "tests" / "data" / "yaml-test-suite.json").read_text())["cases"]
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    runner = CliRunner()
    times, codes, tracebacks = [], {}, 0
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for case in cases:
            path = Path(tmp) / f"{case['id']}.yaml"
            path.write_text(case["yaml"], encoding="utf-8")
            paths.append(path)
            start = time.perf_counter()
            result = runner.invoke(app, ["validate", str(path)])
            times.append(time.perf_counter() - start)
            codes[result.exit_code] = codes.get(result.exit_code, 0) + 1
            tracebacks += "Traceback" in result.output
        largest = sorted(paths, key=lambda p: p.stat().st_size, reverse=True)[: args.processes]
        whole = []
        for path in largest:
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "cli", "validate", str(path)], cwd=ROOT, capture_output=True)
            whole.append(time.perf_counter() - start)
    invalid = sum(c["fail"] for c in cases)
    print(f"| {len(cases)} documents ({invalid} invalid) | exit codes {dict(sorted(codes.items()))}, "
          f"tracebacks {tracebacks} | in-process: max {max(times) * 1000:.1f} ms | whole process for the "
          f"{len(whole)} largest: max {max(whole):.2f} s |")


if __name__ == "__main__":
    main()
