"""Runtime benchmarks (issue 7): a crowd under a 2 ms budget; planned versus reactive per-frame cost.

    python bench/bench_runtime.py [--agents 500] [--frames 600]
    python bench/bench_runtime.py --crowd-target [--before REV] [--rounds 3]
    python bench/bench_runtime.py --path-costs [--before REV] [--rounds 3]
    python bench/bench_runtime.py --path-split [--before REV] [--rounds 3]
    python bench/bench_runtime.py --stack-rates [--rounds 3]

``--crowd-target`` is issue 15's crowd row: ``locomo crowd soldier --level <247x167 map> --agents
2000 --frames 300 --budget-ms 4``, on a rooms-and-corridors map made by ``bench/gen_level.py``
(no 247 x 167 Moving AI map is on these machines), the CLI of this tree and of ``REV`` (checked
out with ``git archive`` into a temporary folder) run alternately, then this tree's library with
the budget measured in wall time and in this thread's CPU time, and with each stack planner.
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from common import ROOT, machine  # noqa: E402
from toolkit.compile.compiler import compile_file  # noqa: E402
from toolkit.navigation import load_grid_map  # noqa: E402
from toolkit.runtime import run_crowd  # noqa: E402
from toolkit.runtime.crowd import RandomPoints  # noqa: E402


def reactive_cost(tables, level, agents: int, frames: int) -> float:  # type: ignore[no-untyped-def]
    """A reactive controller: every frame every character re-checks every stop clip of its gait
    against the distance left to its goal (and every running turn against the next corner)."""
    import random

    rng = random.Random(1)
    c = tables.clips
    run = tables.state_index("transfer:run")
    stops = [(float(c["space"][i]), float(c["duration"][i])) for i in range(len(tables.clip_names))
             if c["kind"][i] == 3 and c["from"][i] == run]
    points = RandomPoints(level)
    pos = [points.sample(rng) for _ in range(agents)]
    goals = [points.sample(rng) for _ in range(agents)]
    speed = float(tables.states["speed"][run])
    start = time.perf_counter()
    for _ in range(frames):
        for k in range(agents):
            left = math.dist(pos[k], goals[k])
            best = min(stops, key=lambda s: abs(left - s[0]))  # noqa: B023 - per character, per frame
            if abs(left - best[0]) < speed / 60:
                goals[k] = points.sample(rng)
            x, y = pos[k]
            gx, gy = goals[k]
            step = speed / 60 / max(left, 1e-9)
            pos[k] = (x + (gx - x) * step, y + (gy - y) * step)
    return (time.perf_counter() - start) / (frames * agents)


def decision_costs(tables, level, agents: int = 300):  # type: ignore[no-untyped-def]
    """The locomotion decision alone, per character per frame, side by side on the same running
    characters and paths, each followed from start to goal at running speed (the executor's
    playback, the same in both, left out):

    - planned: every segment planned once by the planner (timed), then each frame the distance run
      is compared with the next action's trigger point;
    - reactive: each frame every stop clip of the gait, and every turning clip when a corner
      follows, is checked: would starting it now end it at the segment's end (within a frame's
      run) on its entry foot?
    Returns (planned, reactive, planning share of planned) in seconds per character per frame."""
    import numpy as np

    from toolkit.navigation import ProcessOptions, path_on_level
    from toolkit.planning import CharacterState, Planner, Segment

    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    free = np.argwhere(level.passable)
    rng = np.random.default_rng(3)
    run = tables.state_index("transfer:run")
    v, cycle = float(tables.states["speed"][run]), float(tables.states["cycle_length"][run])
    feet = (float(tables.states["left_phase"][run][0]), float(tables.states["right_phase"][run][0]))
    c = tables.clips
    posts = [i for i in range(len(tables.clip_names)) if c["kind"][i] == 3 and c["from"][i] == run]
    stops = [(float(c["space"][i]), feet[max(int(c["entry_foot"][i]), 0)]) for i in posts
             if tables.states["kind"][c["to"][i]] == 0]
    turns = [(float(c["turn"][i]), float(c["space"][i]) / 2, feet[max(int(c["entry_foot"][i]), 0)]) for i in posts
             if tables.states["kind"][c["to"][i]] == 1]
    paths: list[list[Segment]] = []
    while len(paths) < agents:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        path = path_on_level(level, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        if len(path.points) >= 3:
            paths.append([Segment(i, path.points[i], path.points[i + 1], path.flags[i], path.flags[i + 1])
                          for i in range(len(path.points) - 1)])
    dt, step = 1.0 / 60.0, v / 60.0
    # planned: plan every segment, then follow the triggers
    start = time.perf_counter()
    triggers = []
    for segments in paths:
        state = CharacterState(tables.default_state, segments[0].start, segments[0].heading, segments[0].heading,
                               False)
        at, marks = 0.0, []
        for i, seg in enumerate(segments):
            plan = planner.plan_segment(state, segments, i)
            marks += [at + a.trigger_at for a in plan.actions]
            at += seg.length
            state = plan.end
        triggers.append(marks)
    planning = time.perf_counter() - start
    frames = [max(1, int(sum(seg.length for seg in segments) / step)) for segments in paths]
    start = time.perf_counter()
    for k in range(agents):
        marks, nxt, run_so_far = triggers[k], 0, 0.0
        for _ in range(frames[k]):
            run_so_far += step
            while nxt < len(marks) and run_so_far >= marks[nxt]:
                nxt += 1
    following = time.perf_counter() - start
    # reactive: re-check every end clip every frame
    start = time.perf_counter()
    for k, segments in enumerate(paths):
        i, into, phase = 0, 0.0, 0.0
        for _ in range(frames[k]):
            seg = segments[i]
            left = seg.length - into
            for space, foot in stops:
                if abs(left - space) < step and abs(((phase - foot) + 0.5) % 1.0 - 0.5) < 0.08:
                    break
            if i + 1 < len(segments):
                alpha = (segments[i + 1].heading - seg.heading + 180.0) % 360.0 - 180.0
                for turn, half, foot in turns:
                    if abs((turn - alpha + 180.0) % 360.0 - 180.0) <= 25.0 and abs(left - half) < step and \
                            abs(((phase - foot) + 0.5) % 1.0 - 0.5) < 0.08:
                        break
            into += step
            phase = (phase + dt / cycle) % 1.0
            if into >= seg.length and i + 1 < len(segments):
                into -= seg.length
                i += 1
    reactive = time.perf_counter() - start
    frames_total = sum(frames)
    return (planning + following) / frames_total, reactive / frames_total, planning / (planning + following)


def crowd_level_and_tree(tmp: Path, before: str) -> tuple[Path, Path]:
    """The crowd target's level (the generated 247 x 167 rooms map, seed 312) and revision ``before``
    unpacked beside it, both in ``tmp``."""
    import subprocess

    from gen_level import generate, write_map

    level = tmp / "rooms247x167.map"
    write_map(level, generate(247, 167, 312))
    old = tmp / "before"
    old.mkdir()
    archive = subprocess.run(["git", "archive", before], cwd=ROOT, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
    return level, old


def batch_requests(tables, level, count: int, seed: int = 5):  # type: ignore[no-untyped-def]
    """``count`` characters on their own random paths, each about to plan its second segment (from
    the state its first left it in: still running after a turning clip, or stopped at a corner)."""
    import numpy as np

    from toolkit.navigation import ProcessOptions, path_on_level
    from toolkit.planning import CharacterState, Planner, Segment

    planner = Planner(tables)
    options = ProcessOptions.from_tables(tables)
    free = np.argwhere(level.passable)
    rng = np.random.default_rng(seed)
    requests: list[tuple[CharacterState, list[Segment], int]] = []
    while len(requests) < count:
        a, b = free[rng.integers(len(free))], free[rng.integers(len(free))]
        path = path_on_level(level, [a[1] + 0.5, a[0] + 0.5], [b[1] + 0.5, b[0] + 0.5], options).path
        if len(path.points) < 3:
            continue
        segments = [Segment(i, path.points[i], path.points[i + 1], path.flags[i], path.flags[i + 1])
                    for i in range(len(path.points) - 1)]
        first = planner.plan_segment(CharacterState(tables.default_state, path.points[0], 0.0, 0.0, False),
                                     segments, 0)
        requests.append((first.end, segments, 1))
    return requests


def batch_planning(tables, requests, label: str, sequential: bool) -> None:  # type: ignore[no-untyped-def]
    """Plan the requests' next segments in one batch and read back what a runtime needs (every
    character's action stack and end state as arrays: ``BatchPlan.stacks()``), against one at a time.
    The arrays are built before the clock starts and the batch planner once per set, as a game keeps
    them (``Planner.batch_planner``; it keeps no results between batches: only its planner's path
    memo, which serves the few characters left to the planner); the first batch is timed apart,
    then the median of 7."""
    import statistics

    from toolkit.planning import Planner
    from toolkit.planning.batch import CharacterBatch, PathTable

    start = time.perf_counter()
    table = PathTable.from_segments([r[1] for r in requests])
    chars = CharacterBatch.from_states([r[0] for r in requests], range(len(requests)), [r[2] for r in requests])
    setup = time.perf_counter() - start
    batcher = Planner(tables).batch_planner
    runs, plans_only, cpu = [], [], []
    for _ in range(8):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = batcher.plan(chars, table)
        middle = time.perf_counter()
        result.stacks()
        runs.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
        plans_only.append(middle - start)
    first, runs, plans_only, cpu = runs[0], runs[1:], plans_only[1:], cpu[1:]
    start = time.perf_counter()
    result.plans()
    read = time.perf_counter() - start
    moving = sum(r[0].moving for r in requests)
    line = (f"| {label}: {len(requests):,} characters' next segment ({moving:,} moving, "
            f"{len(requests) - moving:,} standing; {len(result.others)} left to the planner) | batch and read back "
            f"**{statistics.median(runs) * 1000:.1f} ms** (min {min(runs) * 1000:.1f}; first batch "
            f"{first * 1000:.1f}; planning alone {statistics.median(plans_only) * 1000:.1f}; CPU time median "
            f"**{statistics.median(cpu) * 1000:.1f}**, min {min(cpu) * 1000:.1f}) | arrays built "
            f"{setup * 1000:.0f} ms; read back as objects instead {read * 1000:.0f} ms")
    if sequential:
        one = Planner(tables)
        start = time.perf_counter()
        for r in requests:
            one.plan_segment(*r)
        line += f" | one at a time {(time.perf_counter() - start) * 1000:.0f} ms"
    print(line + " |")


def batch_scaling(tables, requests) -> None:  # type: ignore[no-untyped-def]
    """Where a batch's time goes: its fixed cost (10 characters) against its cost per character
    (100, 1,000, 2,000), for the mixed, moving and standing characters of ``requests``."""
    import statistics

    from toolkit.planning import Planner
    from toolkit.planning.batch import BatchPlanner, CharacterBatch, PathTable

    batcher = BatchPlanner(Planner(tables))
    groups = {"mixed": requests, "moving": [r for r in requests if r[0].moving],
              "standing": [r for r in requests if not r[0].moving]}
    for label, group in groups.items():
        cells = []
        for n in (10, 100, 1000, 2000):
            reqs = group[:n]
            table = PathTable.from_segments([r[1] for r in reqs])
            chars = CharacterBatch.from_states([r[0] for r in reqs], range(len(reqs)), [r[2] for r in reqs])
            runs = []
            for _ in range(7):
                start = time.perf_counter()
                batcher.plan(chars, table)
                runs.append(time.perf_counter() - start)
            cells.append(f"{statistics.median(runs) * 1000:.2f}")
        print(f"| batch scaling, {label} | " + " | ".join(cells) + " |")


def crowd_requests(tables, level, agents: int, frames: int):  # type: ignore[no-untyped-def]
    """The (state, segments, i) requests a crowd run makes of its planner, as it makes them (planned
    one at a time, so that each goes through ``Planner.plan_segment``)."""
    from toolkit.planning import Planner

    asked = []
    plan_segment = Planner.plan_segment

    def recorded(self, state, segments, i, *args, **kwargs):  # type: ignore[no-untyped-def]
        asked.append((state, segments, i))
        return plan_segment(self, state, segments, i, *args, **kwargs)

    Planner.plan_segment = recorded  # type: ignore[method-assign]
    try:
        run_crowd(tables, level, agents, frames, budget_ms=2.0, seed=7, retarget_s=10.0, stacks="sequential")
    finally:
        Planner.plan_segment = plan_segment  # type: ignore[method-assign]
    return asked


def stack_rates(tables, level, rounds: int) -> None:  # type: ignore[no-untyped-def]
    """Each stack planner (``--stacks batch``, ``adaptive``, ``sequential``) answering a frame's stack
    requests, at 1, 2, 5, 20, 100 and 1,000 requests a frame, side by side: CPU time
    (``time.process_time``) per frame, the planners alternating frame by frame on the same requests
    (a crowd's own, as it makes them: some standing at the start of a path, most moving), each
    frame's plans read back as the planner's objects (what the runtime delivers); the median over
    the frames of ``rounds`` rounds."""
    import statistics

    from toolkit.planning import Planner
    from toolkit.runtime.stacks import STACK_PLANNERS, StackRequest

    mixes = {"a crowd's own requests (300 agents on arena, as it makes them)": crowd_requests(tables, level, 300, 400),
             "characters' second segments on arena (bench_runtime's batch requests)": batch_requests(tables, level,
                                                                                                   2000)}
    names = ("batch", "adaptive", "sequential")
    for label, asked in mixes.items():
        standing = sum(not r[0].moving for r in asked)
        print(f"\n{label}: {len(asked):,} requests, {standing:,} standing; CPU ms per frame, median of the "
              f"frames of {rounds} rounds:\n")
        print("| requests a frame | batch | adaptive | sequential | batch / sequential |")
        print("|---:|---:|---:|---:|---:|")
        planners = {name: STACK_PLANNERS[name](Planner(tables), time.process_time) for name in names}
        for n in (1, 2, 5, 20, 100, 1000):
            times: dict[str, list[float]] = {name: [] for name in names}
            frames = max(4, min(40, 2000 // n))
            for r in range(rounds):
                for f in range(frames):
                    lo = (r * frames + f) * n
                    chunk = [asked[(lo + j) % len(asked)] for j in range(n)]
                    for name in (names if f % 2 == 0 else names[::-1]):
                        requests = [StackRequest(k, st, segs, i, lambda _p: None, st.moving)
                                    for k, (st, segs, i) in enumerate(chunk)]
                        start = time.process_time()
                        planners[name].plan(requests)
                        times[name].append(time.process_time() - start)
            med = {name: statistics.median(v) * 1000 for name, v in times.items()}
            print(f"| {n:,} | {med['batch']:.3f} | {med['adaptive']:.3f} | {med['sequential']:.3f} | "
                  f"**{med['batch'] / med['sequential']:.2f}** |")


CROWD_ARGS = ["--agents", "2000", "--frames", "300", "--budget-ms", "4"]


def _crowd_cli(tree: Path, level: Path) -> tuple[dict, float]:  # type: ignore[type-arg]
    import json
    import subprocess

    start = time.perf_counter()
    out = subprocess.run([sys.executable, "cli.py", "crowd", "--level", str(level), *CROWD_ARGS, "-f", "json"],
                         cwd=tree, capture_output=True, text=True, check=True, env={"PYTHONPATH": str(tree),
                                                                                    "PATH": "/usr/bin:/bin"})
    return json.loads(out.stdout)["metrics"], time.perf_counter() - start


def _row(label: str, m: dict, wall: float | None = None) -> str:  # type: ignore[type-arg]
    p, lat = m["planning_ms"], m["request_latency_frames"]
    over = m.get("frames_over_budget", "-")
    extra = (f"{m['unanswered_requests']} unanswered (oldest {m['unanswered_age_frames']['max']:.0f})"
             if "unanswered_requests" in m else "not counted")
    batches = f"{m['batches']} / {m['batched_requests']}" if "batches" in m else "- (one job per stack)"
    return (f"| {label} | {p['p50']:.2f} / {p['p99']:.2f} / **{p['max']:.2f}** | {over} | "
            f"{lat['p50']:.0f} / **{lat['p99']:.0f}** | {extra} | {m['wait_frames']['max']:.0f} | "
            f"{m['forced_stops']} | {m['jobs']} | {batches} |" + (f" {wall:.1f} s |" if wall is not None else " - |"))


CROWD_CHILD = """
import gc, inspect, json, sys, time
import numpy as np
from toolkit.compile.compiler import compile_file
from toolkit.navigation import load_grid_map
from toolkit.runtime import run_crowd
from toolkit.runtime import scheduler as S
kw = {}
if "clock" in inspect.signature(run_crowd).parameters:
    kw["clock"] = time.thread_time
else:  # a runtime without the option: its scheduler's default clock
    d = list(S.Scheduler.__init__.__defaults__)
    d[2] = time.thread_time
    S.Scheduler.__init__.__defaults__ = tuple(d)
if sys.argv[2] != "-":
    kw["stacks"] = sys.argv[2]
tables = compile_file("animsets/soldier.yaml").tables
level = load_grid_map(sys.argv[1])
start = time.thread_time()
r = run_crowd(tables, level, 2000, 300, budget_ms=4.0, **kw)
cpu = time.thread_time() - start
p = np.array(r.planning_ms)
lat = np.array(r.latencies or [0])
print(json.dumps({"p50": float(np.percentile(p, 50)), "p99": float(np.percentile(p, 99)), "max": float(p.max()),
                  "over45": int((p > 4.5).sum()), "answered": len(r.latencies), "requests": r.requests,
                  "lat50": float(np.percentile(lat, 50)), "lat99": float(np.percentile(lat, 99)),
                  "forced": r.forced_stops, "wait": max(r.waits_moving, default=0), "cpu": cpu,
                  "batches": getattr(r, "batches", None), "batched": getattr(r, "batched_requests", None),
                  "paths": len(getattr(r, "path_latencies", [])),
                  "path99": float(np.percentile(getattr(r, "path_latencies", []) or [0], 99)),
                  "path99_all": float(np.percentile((getattr(r, "path_latencies", []) +
                                                     getattr(r, "paths_unanswered", [])) or [0], 99))}))
"""


def _crowd_child(tree: Path, level: Path, stacks: str) -> dict:  # type: ignore[type-arg]

    return _child(CROWD_CHILD, tree, level, stacks)


def _child(script: str, tree: Path, *args: object) -> dict:  # type: ignore[type-arg]
    """``script``'s JSON answer, run on ``tree``'s own toolkit in a fresh interpreter with ``args``."""
    import json
    import subprocess

    out = subprocess.run([sys.executable, "-c", script, *map(str, args)], cwd=tree, capture_output=True,
                         text=True, check=True, env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"})
    return json.loads(out.stdout)  # type: ignore[no-any-return]


PATH_COSTS_CHILD = """
import json, sys, time
from toolkit.compile.compiler import compile_file
from toolkit.navigation import load_grid_map
from toolkit.runtime import run_crowd, paths as RP
from toolkit.runtime import scheduler as S
tables = compile_file("animsets/soldier.yaml").tables
level = load_grid_map(sys.argv[1])
acc = {k: [0, 0.0] for k in ("first", "search", "process", "stacks", "frame")}
run = RP.PathJob.run
def timed(self):
    phase = "first" if self.query is None else ("search" if self.raw is None else "process")
    t = time.thread_time(); r = run(self); acc[phase][0] += 1; acc[phase][1] += time.thread_time() - t
    return r
RP.PathJob.run = timed
stacks = S.Scheduler._run_stacks
def timed_stacks(self, *a, **k):
    t = time.thread_time(); stacks(self, *a, **k); acc["stacks"][0] += 1; acc["stacks"][1] += time.thread_time() - t
S.Scheduler._run_stacks = timed_stacks
frame = S.Scheduler.run_frame
def timed_frame(self):
    t = time.thread_time(); r = frame(self); acc["frame"][0] += 1; acc["frame"][1] += time.thread_time() - t
    return r
S.Scheduler.run_frame = timed_frame
r = run_crowd(tables, level, 2000, int(sys.argv[2]), budget_ms=4.0, clock=time.thread_time, stacks="batch")
print(json.dumps({"paths": r.metrics()["paths"], **{k: v for k, v in acc.items()}}))
"""


def path_costs(before: str, rounds: int, frames: int = 60) -> None:
    """Issue 15's crowd, its first ``frames`` frames (all 2,000 agents asked at frame 0): what a path
    costs in the crowd, slice by slice (first: the ends located, the query set up and its first
    expansions; search: a later slice; process: the path processed and delivered to its agent), what
    the stack batches take a frame, and the rest of the scheduler's frame (outside the planning clock
    too: ``Scheduler.pending``); this tree and ``before`` alternately, CPU time (``time.thread_time``)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        level, old = crowd_level_and_tree(Path(tmp), before)
        print(f"uptime before: {os.getloadavg()}")
        print("\n(A tree whose crowd batches its searches, runtime.paths.PathSearches, runs them as the search slices "
              "of the jobs that ran them: there 'first' and 'later search' count batched slices, not paths.)")
        print(f"\n| run ({frames} frames) | paths delivered | ms a slice: first / later search / processing "
              "(count) | path work per path ms | stacks ms a frame | rest of the frame ms |")
        print("|---|---|---|---|---|---|")
        for r in range(rounds):
            for label, tree in ((f"before ({before[:7]})", old), ("after", ROOT)):
                m = _child(PATH_COSTS_CHILD, tree, level, frames)
                paths = m["paths"]
                each = " / ".join(f"{m[k][1] / max(m[k][0], 1) * 1e3:.3f} ({m[k][0]})"
                                  for k in ("first", "search", "process"))
                work = sum(m[k][1] for k in ("first", "search", "process"))
                rest = (m["frame"][1] - m["stacks"][1] - work) / m["frame"][0]
                print(f"| {label}, run {r + 1} | **{paths}** | {each} | **{work / max(paths, 1) * 1e3:.3f}** | "
                      f"{m['stacks'][1] / m['frame'][0] * 1e3:.2f} | {rest * 1e3:.2f} |")
        print(f"\nuptime after: {os.getloadavg()}")

PATH_SPLIT_CHILD = """
import json, sys, time
from toolkit.compile.compiler import compile_file
from toolkit.navigation import load_grid_map
from toolkit.runtime import run_crowd, paths as RP, agent as A
from toolkit.runtime import scheduler as S
tables = compile_file("animsets/soldier.yaml").tables
level = load_grid_map(sys.argv[1])
run_crowd(tables, level, 20, 5, budget_ms=4.0, clock=time.thread_time, stacks="batch")  # (numba compiles per tree)
acc = {}
inner = [0.0]  # time of the timed calls inside the one running (each key counts its own time only)
def wrap(owner, name, key):
    f = getattr(owner, name, None)
    if f is None:  # (an older tree without it)
        return
    def g(*a, **k):
        outer = inner[0]; inner[0] = 0.0
        t = time.thread_time(); r = f(*a, **k); d = time.thread_time() - t
        c = acc.setdefault(key, [0, 0.0]); c[0] += 1; c[1] += d - inner[0]
        inner[0] = outer + d
        return r
    setattr(owner, name, g)
wrap(getattr(RP, "QueryBatch", None), "run", "search")
wrap(getattr(RP, "PathSearches", None), "_begin", "begin")
wrap(getattr(RP, "PathSearches", None), "_read_back", "read_back")
wrap(RP, "keeps_raw_points", "keeps")
wrap(RP, "batch_keeps_raw_points", "keeps")
wrap(RP, "process_path", "process")
wrap(A.Agent, "_path_found", "deliver")
wrap(RP.PathJob, "run", "path_slices")
wrap(S.Scheduler, "_run_stacks", "stacks")
wrap(S.Scheduler, "run_frame", "frame")
r = run_crowd(tables, level, 2000, int(sys.argv[2]), budget_ms=4.0, clock=time.thread_time, stacks="batch")
print(json.dumps({"paths": r.metrics()["paths"], **acc}))
"""


def path_split(before: str, rounds: int, frames: int = 60) -> None:
    """Issue 15's crowd, its first ``frames`` frames: a path's work split by function, CPU time
    (``time.thread_time``) per path delivered: the batched search (``QueryBatch.run``), its ends
    located and begun, the read-back, the check whether processing keeps the raw points
    (``keeps_raw_points``, compiled or not), the processing (``process_path``), the agent's delivery
    (its segments and its stack request), the path slices' own overhead (what ``PathJob.run`` takes
    beyond those), the stack batches and the scheduler's rest of the frame. Each function's own
    time (the timed functions it calls are counted under theirs, wherever they are called from);
    each pays its wrapper (~1 us a call). ``before`` and this tree alternately."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        level, old = crowd_level_and_tree(Path(tmp), before)
        print(f"uptime before: {os.getloadavg()}")
        print(f"\n| run ({frames} frames) | paths | us a path: search / begin / read-back / keeps check / processing "
              "/ delivery / path slices' rest / stacks / scheduler's rest | all |")
        print("|---|---|---|---|")
        for r in range(rounds):
            for label, tree in ((f"before ({before[:7]})", old), ("after", ROOT)):
                m = _child(PATH_SPLIT_CHILD, tree, level, frames)
                n = max(m["paths"], 1)
                keys = ("search", "begin", "read_back", "keeps", "process", "deliver", "path_slices", "stacks", "frame")
                us = {k: 0.0 for k in keys}
                us.update({k: v[1] / n * 1e6 for k, v in m.items() if k != "paths"})
                print(f"| {label}, run {r + 1} | {m['paths']} | {' / '.join(f'{us[k]:.1f}' for k in keys)} | "
                      f"**{sum(us.values()):.1f}** |")
        print(f"\nuptime after: {os.getloadavg()}")


def crowd_target(before: str, rounds: int, cli: bool = True) -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        level, old = crowd_level_and_tree(Path(tmp), before)
        print(f"uptime before: {os.getloadavg()}")
        print("\nThe CLI, budget in wall time:\n")
        print("| run | planning ms p50 / p99 / max | frames over 4 ms | request latency frames p50 / p99 | "
              "still waiting at the end | moving stack wait max | forced stops | jobs | batches / batched requests "
              "| wall |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for r in range(rounds if cli else 0):
            for label, tree in ((f"before ({before[:7]})", old), ("after", ROOT)):
                m, wall = _crowd_cli(tree, level)
                print(_row(f"{label}, run {r + 1}", m, wall))
        print("\nThe library, budget in this thread's CPU time (time.thread_time: what the other processes on "
              "the machine take is left out):\n")
        print("| run | planning ms p50 / p99 / max | frames over 4.5 ms | requests answered (of all made) | "
              "request latency (first clip) frames p50 / p99 | paths delivered | "
              "path latency p99 / with the unanswered | moving stack wait max | forced stops | "
              "batches / batched requests | CPU |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for r in range(rounds):
            for label, tree, stacks in ((f"before ({before[:7]})", old, "-"), ("after, --stacks batch", ROOT, "batch"),
                                        ("after, --stacks adaptive", ROOT, "adaptive"),
                                        ("after, --stacks sequential", ROOT, "sequential")):
                m = _crowd_child(tree, level, stacks)
                batches = f"{m['batches']} / {m['batched']}" if m["batches"] is not None else "-"
                print(f"| {label}, run {r + 1} | {m['p50']:.2f} / {m['p99']:.2f} / **{m['max']:.2f}** | "
                      f"{m['over45']} | **{m['answered']}** ({m['requests']}) | {m['lat50']:.0f} / {m['lat99']:.0f} | "
                      f"**{m['paths']}** | {m['path99']:.0f} / **{m['path99_all']:.0f}** | "
                      f"{m['wait']} | {m['forced']} | {batches} | {m['cpu']:.1f} s |")
    print(f"\nuptime after: {os.getloadavg()}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--agents", type=int, default=500)
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--batch-only", action="store_true", help="only the batch planning rows")
    parser.add_argument("--crowd-target", action="store_true", help="issue 15's crowd row, before and after")
    parser.add_argument("--library-only", action="store_true", help="with --crowd-target: skip the CLI rows")
    parser.add_argument("--before", default="de8fc81", help="the revision the crowd target is compared with")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--stack-rates", action="store_true",
                        help="the stack planners side by side at 1-1,000 requests a frame")
    parser.add_argument("--path-costs", action="store_true", help="with --before: what a path costs in the crowd")
    parser.add_argument("--path-split", action="store_true",
                        help="with --before: a path's work in the crowd split by function")
    args = parser.parse_args()
    if args.path_split:
        print(f"machine: {machine()}")
        print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
        path_split(args.before, args.rounds)
        return
    if args.path_costs:
        print(f"machine: {machine()}")
        print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
        path_costs(args.before, args.rounds)
        return
    if args.stack_rates:
        print(f"machine: {machine()}")
        print(f"date: {time.strftime('%Y-%m-%d %H:%M')}; load {os.getloadavg()}")
        stack_rates(compile_file(ROOT / "animsets" / "soldier.yaml").tables,
                    load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map"), args.rounds)
        print(f"\nload after: {os.getloadavg()}")
        return
    if args.crowd_target:
        print(f"machine: {machine()}")
        print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
        crowd_target(args.before, args.rounds, cli=not args.library_only)
        return
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M')}")
    tables = compile_file(ROOT / "animsets" / "soldier.yaml").tables
    level = load_grid_map(ROOT / "tests" / "data" / "levels" / "arena.map")
    if args.batch_only:
        mixed = batch_requests(tables, level, 10_000)
        for _ in range(3):
            batch_planning(tables, mixed[:1000], "batch planning", sequential=False)
            batch_planning(tables, mixed, "batch planning", sequential=False)
        return
    start = time.perf_counter()
    result = run_crowd(tables, level, args.agents, args.frames, budget_ms=2.0, seed=7, retarget_s=10.0)
    wall = time.perf_counter() - start
    m = result.metrics()
    print(f"| {args.agents} agents re-targeting (every ~10 s), {args.frames} frames, budget 2 ms | planning per frame "
          f"{m['planning_ms']} ms | overrun beyond one job: max {m['overrun_beyond_one_job_ms_max']} ms "
          f"(overrun {m['budget_overrun_ms_max']} ms) |")
    print(f"| same | moving-character stacks waited {m['wait_frames']} frames; request latency "
          f"{m['request_latency_frames']} frames; forced stops {m['forced_stops']}; arrivals {m['arrivals']}; "
          f"jobs {m['jobs']}, requests {m['requests']} | wall {wall:.1f} s |")
    # Planned execution per frame: the agents' update (planning excluded: that is the budget above).
    frames_total = args.frames * args.agents
    planning_total = sum(result.planning_ms) / 1000.0
    per_frame_planned = (wall - planning_total) / frames_total
    per_frame_reactive = reactive_cost(tables, level, args.agents, 120)
    mixed = batch_requests(tables, level, 13_000)
    batch_planning(tables, mixed[:1000], "batch planning", sequential=True)
    batch_planning(tables, mixed[:10_000], "batch planning", sequential=True)
    moving = [r for r in mixed if r[0].moving]
    batch_planning(tables, moving[:1000], "moving only", sequential=False)
    batch_planning(tables, moving[:10_000], "moving only", sequential=False)
    batch_scaling(tables, mixed)
    asked = crowd_requests(tables, level, args.agents, args.frames)
    batch_planning(tables, asked[:1000], "the crowd's own requests", sequential=True)
    del mixed, moving, asked  # the 14,000 requests above would slow the collector in what follows
    gc.collect()
    planned, reactive, share = decision_costs(tables, level)
    print(f"| per character per frame, the decision alone (300 characters, each start to goal) | planned "
          f"{planned * 1e6:.2f} us (of which planning {share:.0%}) | reactive {reactive * 1e6:.2f} us | "
          f"ratio reactive/planned {reactive / planned:.2f} |")
    print(f"| per character per frame, execution | planned (play the stack, incl. the AI) "
          f"{per_frame_planned * 1e6:.1f} us | reactive (re-check every stop every frame) "
          f"{per_frame_reactive * 1e6:.1f} us | ratio reactive/planned {per_frame_reactive / per_frame_planned:.2f} |")


if __name__ == "__main__":
    main()
