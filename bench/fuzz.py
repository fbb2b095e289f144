"""The long fuzz run (issues 9 and 21): the property tests with many more examples, and the hostile corpus.

    python bench/fuzz.py [--scale 20]        # property tests, example counts times --scale
    python bench/fuzz.py --corpus            # the issue-21 corpus through the real CLI, counted

The property tests: the validator (mutated bundled sets, schema paths), navigation (random grid
levels and paths), the planner (random paths and start states), CLI options (random values for every
numeric option), compiled tables (random damage), levels (random OBJ and map files) and OBJ portals
(random meshes against a brute-force oracle).

``--corpus`` runs every hostile input of tests/test_hostile.py's classes as a separate ``locomo``
process with a 20 s limit and counts what the issue's targets count: tracebacks, hangs, files
replaced that were not regular outputs (a device, a link, a pipe, a folder, an input), and plans
made from damaged tables. It exits 1 when any count is not 0.
"""

from __future__ import annotations

import argparse
import os
import stat
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TESTS = [
    "tests/test_hostile.py::test_mutated_bundled_sets_never_raise",
    "tests/test_schema_paths.py::test_entry_path_matches_whole_document_path",
    "tests/test_navigation.py::test_processed_paths_stay_inside_the_walkable_area",
    "tests/test_planner.py::test_random_paths_and_start_states_always_reach_the_goal",
    "tests/test_hostile.py::test_random_option_values_are_answered_cleanly",
    "tests/test_hostile.py::test_randomly_damaged_tables_are_refused_or_plan_cleanly",
    "tests/test_hostile.py::test_random_level_files_are_answered_cleanly",
    "tests/test_obj_loader.py::test_portals_are_every_facing_overlap_of_edges_and_nothing_else",
]
LIMIT_S = 20.0


def run(argv: list[str], cwd: Path, stdout: int | None = None) -> tuple[int | None, str, float]:
    """(exit code or None on a hang, stderr + stdout, seconds) of one locomo process."""
    start = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, str(ROOT / "cli.py"), *argv], cwd=cwd, timeout=LIMIT_S,
                              stdout=stdout if stdout is not None else subprocess.PIPE, stderr=subprocess.PIPE,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return None, "", time.perf_counter() - start
    text = (done.stderr or b"").decode(errors="replace") + (done.stdout or b"").decode(errors="replace")
    return done.returncode, text, time.perf_counter() - start


def corpus() -> int:
    sys.path.insert(0, str(ROOT / "tests"))
    sys.path.insert(0, str(ROOT))
    from test_hostile import FORGED, table_mutations

    from conftest import BASE

    counts = {"runs": 0, "tracebacks": 0, "internal errors": 0, "hangs": 0, "replaced": 0,
              "plans from damaged tables": 0, "escapes or forged lines": 0, "stdout failures not exit 2": 0}
    slowest = (0.0, "")
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        (tmp / "set.yaml").write_text(BASE)
        (tmp / "forged.yaml").write_text(FORGED)
        (tmp / "real.json").write_text("{}")
        (tmp / "link.json").symlink_to("real.json")
        (tmp / "folder").mkdir()
        os.mkfifo(tmp / "fifo")
        os.mkfifo(tmp / "fifo.json")
        (tmp / "loop.bvh").symlink_to("loop.bvh")
        (tmp / "pr").mkdir()
        (tmp / "pr" / "set.yaml").write_text(BASE)
        (tmp / "pr" / "passwd.yaml").symlink_to("/etc/passwd")
        (tmp / "fifo_source.yaml").write_text(BASE.replace("  stop_l: {duration: 0.9}",
                                                           "  stop_l: {duration: 0.9, source: fifo}"))
        (tmp / "loop_source.yaml").write_text(BASE.replace("  stop_l: {duration: 0.9}",
                                                           "  stop_l: {duration: 0.9, source: loop.bvh}"))
        (tmp / "huge.yaml").write_text(BASE.replace("  stop_l: {duration: 0.9}",
                                                    "  stop_l: {duration: 0x" + "f" * 4300 + "}"))
        (tmp / "implausible.yaml").write_text(BASE.replace("    speed: 1.3", "    speed: 1e-300"))
        (tmp / "locomo_bad").mkdir()
        (tmp / "locomo_bad" / "set.yaml").write_text(BASE)
        (tmp / "locomo_bad" / "locomo.toml").write_text('disable = "R005"\n')
        with open(tmp / "sparse.yaml", "wb") as fh:
            fh.truncate(20 * 2**30)
        level = str(ROOT / "toolkit" / "levels" / "courtyard.obj")
        # Large and careless levels (issue 21, third wave): past each OBJ limit, CR-only breaks,
        # faces stacked on one footprint, a map header followed by millions of line breaks, a
        # polyline within the coordinate limit that would take hours to simulate.
        quad = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n"
        (tmp / "faces.obj").write_text(quad + "f 1 2 3 4\n" * 100_001)
        (tmp / "corners.obj").write_text(quad + ("f " + " ".join(["1 2 3 4"] * 26) + "\n") * 4_000)
        (tmp / "lines.obj").write_text("v 0 0 0\n" * 2_000_001)
        (tmp / "cr.obj").write_text("v 0 0 0\r" * 2_000_001)
        beside = "v 1 0 0\nv 2 0 0\nv 2 0 1\nv 1 0 1\n"
        (tmp / "stacked.obj").write_text(quad + beside + "f 1 2 3 4\nf 5 6 7 8\n" * 3_000)
        (tmp / "breaks.map").write_text("type octile\nheight 4096\nwidth 4096\nmap\n" + "\n" * 20_000_000)
        (tmp / "far.json").write_text("[[0, 0], [9000000, 0]]")
        protected = {p: os.lstat(p).st_mode for p in ("/dev/null", tmp / "link.json", tmp / "folder", tmp / "fifo",
                                                      tmp / "set.yaml")}
        before_set = (tmp / "set.yaml").read_bytes()
        cases: list[list[str]] = [
            ["validate", "set.yaml", "-o", "/dev/null"], ["compile", "set.yaml", "-o", "/dev/null"],
            ["compile", "set.yaml", "-o", "/dev/stdout"], ["compile", "set.yaml", "-o", "/dev/full"],
            ["compile", "set.yaml", "-o", "link.json"], ["compile", "set.yaml", "-o", "folder"],
            ["compile", "set.yaml", "-o", "fifo"], ["compile", "set.yaml", "-o", ""],
            ["compile", "set.yaml", "-o", "set.yaml"], ["validate", "set.yaml", "-o", "set.yaml"],
            ["validate", ".", "-o", "set.yaml"], ["compile", "set.yaml", "--format", "npz", "-o", "x.json"],
            ["validate", "fifo_source.yaml"], ["lint", "fifo_source.yaml"], ["compile", "fifo_source.yaml"],
            ["validate", "loop_source.yaml"], ["validate", "pr"], ["validate", "sparse.yaml"],
            ["validate", "huge.yaml"], ["validate", "implausible.yaml"], ["compile", "implausible.yaml"],
            ["validate", "locomo_bad/set.yaml"], ["validate", "set.yaml", "--config", "fifo"],
            ["compile", "--check", "set.yaml", "fifo.json"], ["plan", "fifo.json"], ["plan", "/dev/zero"],
            ["plan", "/dev/urandom"], ["validate", "forged.yaml"], ["validate", "forged.yaml", "-f", "junit"],
            ["validate", "forged.yaml", "-f", "github"], ["validate", "forged.yaml", "-f", "sarif"],
            *(["crowd", "--level", level, option, value, "--agents", "2", "--frames", "2"]
              for option in ("--budget-ms", "--budget-units") for value in ("nan", "inf", "0", "-1")),
            *(["path", level, "--from", "2,0,2", "--to", "28,0,18", "--min-segment", value] for value in ("nan", "-1")),
            ["measure", "x.bvh", "--unit-scale", "0"],
            *(["path", name, "--from", "0.5,0,0.5", "--to", "0.6,0,0.6"]
              for name in ("faces.obj", "corners.obj", "lines.obj", "cr.obj", "stacked.obj", "breaks.map")),
            ["simulate", "--path", "far.json"], ["plan", "--path", "far.json", "-f", "json"],
            ["plan", "--level", level, "--from", "1e308,0,0", "--to", "2,0,2"],
        ]
        for argv in cases:
            code, text, took = run(argv, tmp)
            counts["runs"] += 1
            counts["hangs"] += code is None
            counts["tracebacks"] += "Traceback" in text
            counts["internal errors"] += "internal error" in text
            counts["escapes or forged lines"] += "\x1b" in text or "\nset.yaml:1:1" in text
            slowest = max(slowest, (took, " ".join(argv)))
        for argv in (["rules"], ["explain", "R001"], ["schema"], ["--version"], ["--help"], ["validate", "set.yaml"],
                     ["plan", "-f", "json"], ["path", level, "--from", "2,0,2", "--to", "28,0,18"], ["lsp"]):
            for stdout in ("full", "gone"):  # a full device; a pipe whose reader has gone (`| head -1`)
                if stdout == "full":
                    with open("/dev/full", "w") as full:
                        code, text, took = run(argv, tmp, stdout=full.fileno())
                else:
                    read_end, write_end = os.pipe()
                    os.close(read_end)
                    code, text, took = run(argv, tmp, stdout=write_end)
                    os.close(write_end)
                counts["runs"] += 1
                counts["hangs"] += code is None
                counts["tracebacks"] += "Traceback" in text
                counts["internal errors"] += "internal error" in text
                counts["stdout failures not exit 2"] += code != 2 and argv != ["lsp"]
        for path, mode in protected.items():
            now = os.lstat(path).st_mode
            if stat.S_IFMT(now) != stat.S_IFMT(mode):
                counts["replaced"] += 1
        counts["replaced"] += (tmp / "set.yaml").read_bytes() != before_set
        for i, (name, data) in enumerate(table_mutations()):
            path = tmp / f"t{i}.{'npz' if data[:2] == b'PK' else 'json'}"
            path.write_bytes(data)
            code, text, took = run(["plan", path.name], tmp)
            counts["runs"] += 1
            counts["hangs"] += code is None
            counts["tracebacks"] += "Traceback" in text
            counts["internal errors"] += "internal error" in text
            counts["plans from damaged tables"] += code == 0
            slowest = max(slowest, (took, f"plan {name}"))
    print(" | ".join(f"{k} {v}" for k, v in counts.items()) + f" | slowest {slowest[0]:.1f} s ({slowest[1]})")
    return 0 if all(v == 0 for k, v in counts.items() if k != "runs") else 1


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scale", type=int, default=20)
    parser.add_argument("--corpus", action="store_true", help="run the issue-21 hostile corpus and count")
    args = parser.parse_args()
    if args.corpus:
        sys.exit(corpus())
    env = dict(os.environ, LOCOMO_FUZZ_SCALE=str(args.scale))
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *TESTS], cwd=ROOT,
                          env=env)
    print(f"fuzz x{args.scale}: exit {done.returncode} in {time.perf_counter() - start:.0f} s")
    sys.exit(done.returncode)


if __name__ == "__main__":
    main()
