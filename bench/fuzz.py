"""The long fuzz run (issue 9): the property tests with many more examples.

    python bench/fuzz.py [--scale 20]

It runs the hypothesis tests of the validator (mutated bundled sets, schema paths), of navigation
(random grid levels and paths) and of the planner (random paths and start states) with their example
counts multiplied by --scale, and reports how long it took.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TESTS = [
    "tests/test_hostile.py::test_mutated_bundled_sets_never_raise",
    "tests/test_schema_paths.py::test_entry_path_matches_whole_document_path",
    "tests/test_navigation.py::test_processed_paths_stay_inside_the_walkable_area",
    "tests/test_planner.py::test_random_paths_and_start_states_always_reach_the_goal",
]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scale", type=int, default=20)
    args = parser.parse_args()
    env = dict(os.environ, LOCOMO_FUZZ_SCALE=str(args.scale))
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *TESTS], cwd=ROOT,
                          env=env)
    print(f"fuzz x{args.scale}: exit {done.returncode} in {time.perf_counter() - start:.0f} s")
    sys.exit(done.returncode)


if __name__ == "__main__":
    main()
