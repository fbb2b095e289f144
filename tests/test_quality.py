"""The quality judge (`locomo evaluate`): each metric against a hand-computed case, counts against an
independent count of `locomo simulate --trace` frames, runners that agree, reports, baselines, the
poor example that must fail."""

from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cli import app
from conftest import ANIMSETS, FUZZ, ROOT
from toolkit.compile.compiler import compile_file
from toolkit.execution import Frame
from toolkit.planning.costs import STEER_AFTER_TURN_DEG
from toolkit.planning.model import Action
from toolkit.quality import corpora, evaluate, scenario_from_id
from toolkit.quality.clearance import Hallway, LevelArea, walls
from toolkit.quality.corrections import facts, fields_filled
from toolkit.quality.judge import (
    DEFAULT_THRESHOLDS,
    Threshold,
    baseline_doc,
    check,
    compare,
    find_thresholds,
    parse_thresholds,
    read_baseline,
    summarise,
)
from toolkit.quality.metrics import match_frames, measure, regrets
from toolkit.quality.report import as_json, render_html, render_junit, render_text
from toolkit.quality.run import ScenarioResult, run_scenario

POOR = ROOT / "examples" / "poor" / "shuffler.yaml"
DT = 0.1


@lru_cache(maxsize=4)
def tables(name: str = "soldier"):  # type: ignore[no-untyped-def]
    return compile_file(ANIMSETS / f"{name}.yaml").tables


@dataclass
class FakeSim:
    frames: list[Frame]
    actions: list[Action]
    metrics: dict[str, float] = field(default_factory=lambda: {
        "foot_slide_cm_per_m": 1.5, "foot_slide_after_ik_cm_per_m": 0.0, "max_lateral_deviation_m": 0.2,
        "replans": 0})


def act(kind: str, clip: str, start, end, h_in: float, h_out: float, duration: float = 0.2,
        foot: str | None = None, segment: int = 0) -> Action:
    return Action(kind, clip, start, end, h_in, h_out, 0.0, 1.0, 1.0, duration, segment, foot=foot)


def fr(clip: str, kind: str, x: float, y: float, h: float, left: bool = True, right: bool = True,
       scale: float = 1.0, rate: float = 1.0, phase: float | None = None) -> Frame:
    return Frame(0.0, clip, kind, x, y, h, scale, rate, left, right, phase=phase)


def run_hand(frames, actions, points, flags=None, start=(0.0, 0.0), facing=0.0, area=None, radius=0.35,
             name="soldier"):  # type: ignore[no-untyped-def]
    flags = flags or [frozenset()] * len(points)
    return measure(tables(name), FakeSim(frames, actions), points, flags, start, facing,
                   area or Hallway(points, 1.0), radius, DT)


# -- hand-computed cases ----------------------------------------------------------------------------

def test_turning_clip_played_as_68_degrees_has_a_turn_warp_of_23_and_a_root_warp_of_its_run_out():
    # run_turn_l45 from (0,0) heading 0: planned to the corner (1,0), then 1 m out at 68 degrees.
    out = (1 + math.cos(math.radians(68)), math.sin(math.radians(68)))
    a = [act("transfer", "run_loop", (-1.0, 0.0), (0.0, 0.0), 0, 0),
         act("posttransfer", "run_turn_l45", (0.0, 0.0), out, 0, 68, foot="right", duration=0.3),
         act("transfer", "run_loop", out, (out[0] + 0.5, out[1]), 68, 68)]
    frames = [fr("run_loop", "transfer", -0.5, 0, 0), fr("run_loop", "transfer", 0, 0, 0, left=False, right=True),
              fr("run_turn_l45", "posttransfer", 0.5, 0.1, 30), fr("run_turn_l45", "posttransfer", 1.0, 0.5, 50),
              fr("run_turn_l45", "posttransfer", out[0], out[1], 68),
              fr("run_loop", "transfer", out[0] + 0.5, out[1], 68)]
    m = run_hand(frames, a, [(-1.0, 0.0), (1.0, 0.0), (out[0] + 0.5, out[1])], start=(-1.0, 0.0))
    assert m["turn_warp_deg"] == pytest.approx(23.0)
    assert m["root_warp_deg"] == pytest.approx(23.0)
    # Its own motion: 1 m to the corner, then 1 m at 45 degrees; played at 68: the ends differ by a chord.
    assert m["root_warp_m"] == pytest.approx(2 * math.sin(math.radians(23) / 2), abs=1e-6)
    assert m["wrong_foot_entries"] == 0  # right foot planted in the frame before it
    assert m["stops_where_path_goes_on"] == 0 and m["corners"] == 1
    # 20 degrees in 0.1 s is the largest heading step: 200 deg/s.
    assert m["max_heading_rate_deg_per_s"] == pytest.approx(300.0)  # 0 -> 30 in one frame


def _warped_turn_and_straight_runs() -> tuple[dict[str, float], dict[str, float]]:
    out = (1 + math.cos(math.radians(68)), math.sin(math.radians(68)))
    turn = run_hand([fr("run_loop", "transfer", -0.5, 0, 0), fr("run_loop", "transfer", 0, 0, 0, left=False),
                     fr("run_turn_l45", "posttransfer", 1.0, 0.5, 50),
                     fr("run_turn_l45", "posttransfer", out[0], out[1], 68),
                     fr("run_loop", "transfer", out[0] + 0.5, out[1], 68)],
                    [act("transfer", "run_loop", (-1.0, 0.0), (0.0, 0.0), 0, 0),
                     act("posttransfer", "run_turn_l45", (0.0, 0.0), out, 0, 68, foot="right", duration=0.3),
                     act("transfer", "run_loop", out, (out[0] + 0.5, out[1]), 68, 68)],
                    [(-1.0, 0.0), (1.0, 0.0), (out[0] + 0.5, out[1])], start=(-1.0, 0.0))
    straight = run_hand([fr("run_loop", "transfer", 0.5, 0, 0), fr("run_loop", "transfer", 1.0, 0, 0)],
                        [act("transfer", "run_loop", (0.0, 0.0), (1.0, 0.0), 0, 0)], [(0.0, 0.0), (1.0, 0.0)])
    return turn, straight


def test_a_run_with_no_turning_clip_has_no_turn_warp_and_the_p95_is_over_the_runs_that_turn():
    turn, straight = _warped_turn_and_straight_runs()
    assert turn["turn_warp_deg"] == pytest.approx(23.0)
    assert "turn_warp_deg" not in straight and straight["root_warp_deg"] == 0.0
    # 20 straight runs and one turn warped by 23: the old definition (a 0 per straight run) put the p95
    # at 0 and passed; over the one run that turns it is 23 and fails the 10-degree threshold.
    rs = [ScenarioResult(f"straight/{i}", "s", "straight", {}, dict(straight)) for i in range(20)]
    rs.append(ScenarioResult("corners/a=68/L", "s", "corners", {}, dict(turn)))
    summary = summarise(rs)
    assert summary["s"]["turn_warp_deg"]["n"] == 1 and summary["s"]["turn_warp_deg"]["p95"] == pytest.approx(23.0)
    assert summary["s"]["root_warp_deg"]["n"] == 21
    diluted = [r.metrics.get("turn_warp_deg", 0.0) for r in rs]
    assert float(np.percentile(diluted, 95)) == 0.0
    failed = {f.metric: f for f in check(rs, summary, DEFAULT_THRESHOLDS)}
    assert failed["turn_warp_deg"].value == pytest.approx(23.0)
    assert failed["turn_warp_deg"].scenarios == ["corners/a=68/L"]
    only_straight = summarise(rs[:20])
    assert "turn_warp_deg" not in only_straight["s"]
    assert "turn_warp_deg" not in {f.metric for f in check(rs[:20], only_straight, DEFAULT_THRESHOLDS)}


def test_heading_rate_is_held_to_the_gait_s_limit_in_transfers_and_to_a_clip_s_own_rotation():
    from toolkit.quality.metrics import turn_rate_limits

    run = turn_rate_limits(tables())[tables().state_index("run", "transfer")]
    # the soldier's run declares no limits.turn_rate_deg_s: 4 m/s^2 sideways at 3.5 m/s
    assert run == pytest.approx(math.degrees(4.0 / 3.5))
    # A transfer turning 6 then 7 degrees in frames of 0.1 s: 60 deg/s is within 65.5, 70 is over.
    a = [act("transfer", "run_loop", (0.0, 0.0), (2.0, 0.0), 0, 0),
         act("posttransfer", "run_turn_l45", (2.0, 0.0), (3.0, 1.0), 13, 58, foot="right", duration=0.3)]
    frames = [fr("run_loop", "transfer", 0.5, 0, 6), fr("run_loop", "transfer", 1.0, 0, 13, right=True),
              # the turning clip: 45 degrees authored over 0.3 s peaks at 1.5 x 150 = 225 deg/s, plus the
              # run's 65.5 it may steer: 290.5; 0.1 s of 32 degrees (320 deg/s) is over, 13 (130) is not
              fr("run_turn_l45", "posttransfer", 2.5, 0.3, 45), fr("run_turn_l45", "posttransfer", 2.8, 0.7, 58)]
    m = run_hand(frames, a, [(0.0, 0.0), (2.0, 0.0), (3.0, 1.0)])
    assert m["heading_rate_over_limit_frames"] == 2
    assert m["heading_rate_limit_share"] == pytest.approx(320.0 / (225.0 + run), abs=1e-6)
    assert m["max_heading_rate_deg_per_s"] == pytest.approx(320.0)


def test_stop_entered_on_the_foot_that_is_in_the_air_is_a_wrong_foot_entry():
    # the soldier's run: left foot planted over phases [0, 0.35] of a 0.7 s cycle; a frame of 0.1 s
    # is 1/7 of a cycle at playback rate 1
    a = [act("transfer", "run_loop", (0.0, 0.0), (1.0, 0.0), 0, 0),
         act("posttransfer", "run_stop_l", (1.0, 0.0), (3.4, 0.0), 0, 0, foot="left")]

    def entry(phase: float, rate: float = 1.0, left: bool = False) -> float:
        frames = [fr("run_loop", "transfer", 0.5, 0, 0, phase=(phase - 1 / 7) % 1.0, left=left, right=True),
                  fr("run_loop", "transfer", 1.0, 0, 0, left=left, right=True, rate=rate, phase=phase),
                  fr("run_stop_l", "posttransfer", 2.0, 0, 0), fr("run_stop_l", "posttransfer", 3.4, 0, 0)]
        return run_hand(frames, a, [(0.0, 0.0), (3.4, 0.0)])["wrong_foot_entries"]

    assert entry(0.72) == 1  # in the air, it strikes 0.28 cycle (1.96 frames) after the stop starts
    assert entry(0.86) == 0 and entry(0.86, rate=0.85) == 1  # 0.14 cycle: 0.98 frames at rate 1, 1.15 at 0.85
    assert entry(0.9) == 0  # it strikes 0.7 frames after: on time (frame quantisation)
    assert entry(1.0 - 1e-15) == 0  # strikes as the stop starts, rounding left it a hair short of 0
    assert entry(0.2, left=True) == 0  # planted
    # The foot is never seen planted in the transfer (a transfer after a turning clip, shorter than the
    # swing): its phase still says it strikes as the stop starts (den312d row 201, civilian: a 12-frame
    # transfer; counting back how long the foot had been in the air could not see it and counted it).
    assert entry(1.0 - 1e-15, left=False) == 0
    frames = [fr("run_loop", "transfer", 0.5, 0, 0), fr("run_loop", "transfer", 1.0, 0, 0, left=False, right=True),
              fr("run_stop_l", "posttransfer", 2.0, 0, 0), fr("run_stop_l", "posttransfer", 3.4, 0, 0)]
    m = run_hand(frames, a, [(0.0, 0.0), (3.4, 0.0)])
    assert m["wrong_foot_entries"] == 1  # no phase, foot in the air: not on time
    assert m["final_position_error_m"] == 0.0 and m["final_heading_error_deg"] == 0.0
    assert m["duration_s"] == pytest.approx(0.4)
    assert m["distance_m"] == pytest.approx(3.4)


def test_stop_at_a_corner_the_path_goes_on_from_counts_and_a_stop_flag_excuses_it():
    a = [act("transfer", "run_loop", (0.0, 0.0), (1.0, 0.0), 0, 0),
         act("posttransfer", "run_stop_r", (1.0, 0.0), (3.4, 0.0), 0, 0, foot="right"),
         act("pretransfer", "stand_start_run_l90", (3.4, 0.0), (3.4, 2.5), 0, 90, foot="right"),
         act("posttransfer", "run_stop_r", (3.4, 2.5), (3.4, 4.9), 90, 90, foot="right")]
    frames = [fr("run_loop", "transfer", 1.0, 0, 0, left=False), fr("run_stop_r", "posttransfer", 3.4, 0, 0),
              fr("stand_start_run_l90", "pretransfer", 3.4, 1.0, 60),
              fr("stand_start_run_l90", "pretransfer", 3.4, 2.5, 100),
              fr("run_stop_r", "posttransfer", 3.4, 4.9, 90)]
    points = [(0.0, 0.0), (3.4, 0.0), (3.4, 4.9)]
    m = run_hand(frames, a, points)
    assert m["stops_where_path_goes_on"] == 1 and m["corners"] == 1 and m["segments"] == 2
    assert m["start_correction_deg"] == pytest.approx(10.0)  # played +100 against its +90
    assert m["wrong_foot_entries"] == 0  # the start leaves on the right foot, the stop enters on it
    excused = run_hand(frames, a, points, flags=[frozenset(), frozenset({"stop"}), frozenset()])
    assert excused["stops_where_path_goes_on"] == 0


def test_step_stretched_to_075_m_and_failsafe_steps_are_counted_per_run():
    a = [act("direct", "stand_step_f", (0.0, 0.0), (0.75, 0.0), 0, 0),
         act("failsafe", "stand_turn_l90", (0.75, 0.0), (0.75, 0.0), 0, 90),
         act("failsafe", "stand_step_f", (0.75, 0.0), (0.75, 0.45), 90, 90),
         act("failsafe", "stand_step_f", (0.75, 0.45), (0.75, 0.9), 90, 90)]
    frames = [fr("stand_step_f", "direct", 0.75, 0, 0), fr("stand_turn_l90", "failsafe", 0.75, 0, 90),
              fr("stand_step_f", "failsafe", 0.75, 0.2, 90), fr("stand_step_f", "failsafe", 0.75, 0.45, 90),
              fr("stand_step_f", "failsafe", 0.75, 0.7, 90), fr("stand_step_f", "failsafe", 0.75, 0.9, 90)]
    m = run_hand(frames, a, [(0.0, 0.0), (0.75, 0.0), (0.75, 0.9)])
    assert m["step_stretch"] == pytest.approx(0.25)
    assert m["failsafe_step_scale"] == pytest.approx(0.25)  # 0.45 m against 0.6
    assert m["failsafe_clips"] == 3 and m["failsafe_segments"] == 1
    assert m["root_warp_m"] == pytest.approx(0.15)  # the step's own 0.6 m played as 0.75
    assert m["stops_where_path_goes_on"] == 1  # idle at the corner: it turned in place there


def test_matching_frames_splits_identical_clips_evenly_and_gives_empty_transfers_nothing():
    a = [act("failsafe", "stand_step_f", (0, 0), (0.4, 0), 0, 0),
         act("failsafe", "stand_step_f", (0.4, 0), (0.8, 0), 0, 0),
         act("transfer", "run_loop", (0.8, 0), (0.8, 0), 0, 0),
         act("direct", "stand_turn_l90", (0.8, 0), (0.8, 0), 0, 90)]
    frames = [fr("stand_step_f", "failsafe", 0, 0, 0)] * 6 + [fr("stand_turn_l90", "direct", 0, 0, 0)] * 2
    assert match_frames(frames, a) == [(0, 3), (3, 6), (6, 6), (6, 8)]


def test_crouching_on_open_ground_is_an_unrequested_change_and_ends_in_another_stance():
    a = [act("stance", "stand_to_crouch", (0.0, 0.0), (0.0, 0.0), 0, 0),
         act("extra", "crouch_turn_l45", (0.0, 0.0), (0.0, 0.0), 0, 45),
         act("pretransfer", "crouch_start_walk_f", (0.0, 0.0), (0.8, 0.8), 45, 45, foot="left")]
    frames = [fr("stand_to_crouch", "stance", 0, 0, 0), fr("crouch_turn_l45", "extra", 0, 0, 45),
              fr("crouch_start_walk_f", "pretransfer", 0.8, 0.8, 45)]
    m = run_hand(frames, a, [(0.0, 0.0), (0.8, 0.8)], facing=0.0)
    assert m["unrequested_stance_changes"] == 1 and m["ends_in_other_stance"] == 1
    assert m["turns_in_place_before_start"] == 1
    asked = run_hand(frames, a, [(0.0, 0.0), (0.8, 0.8)], flags=[frozenset({"crouch"}), frozenset()])
    assert asked["unrequested_stance_changes"] == 0 and asked["ends_in_other_stance"] == 0
    # Crouching on open ground just before a crouch area anticipates it; two segments before, it does not.
    ahead = run_hand(frames, a, [(0.0, 0.0), (0.4, 0.4), (0.8, 0.8)],
                     flags=[frozenset(), frozenset({"crouch"}), frozenset()])
    assert ahead["unrequested_stance_changes"] == 0 and ahead["ends_in_other_stance"] == 0
    early = run_hand(frames, a, [(0.0, 0.0), (0.2, 0.2), (0.4, 0.4), (0.8, 0.8)],
                     flags=[frozenset(), frozenset(), frozenset({"crouch"}), frozenset()])
    assert early["unrequested_stance_changes"] == 1


def test_speed_scale_and_playback_rate_use_a_share_of_their_declared_limits():
    # run: speed scale [0.85, 1.15], playback rate [0.9, 1.1]
    a = [act("transfer", "run_loop", (0.0, 0.0), (2.0, 0.0), 0, 0)]
    frames = [fr("run_loop", "transfer", 1.0, 0, 0, scale=1.075, rate=0.95),
              fr("run_loop", "transfer", 2.0, 0, 0, scale=0.97, rate=1.0)]
    m = run_hand(frames, a, [(0.0, 0.0), (2.0, 0.0)])
    assert m["speed_scale_limit_share"] == pytest.approx(0.5)
    assert m["playback_rate_limit_share"] == pytest.approx(0.5)
    assert (m["speed_scale_min"], m["speed_scale_max"]) == (0.97, 1.075)
    assert (m["playback_rate_min"], m["playback_rate_max"]) == (0.95, 1.0)


def test_disc_leaving_the_hallway_counts_frames_and_the_deepest_penetration():
    a = [act("transfer", "run_loop", (0.0, 0.0), (3.0, 0.0), 0, 0)]
    frames = [fr("run_loop", "transfer", 1.0, 0.5, 0), fr("run_loop", "transfer", 2.0, 0.8, 0),
              fr("run_loop", "transfer", 3.0, 0.0, 0)]
    m = run_hand(frames, a, [(0.0, 0.0), (3.0, 0.0)], area=Hallway([(0.0, 0.0), (3.0, 0.0)], 1.0), radius=0.35)
    assert m["clearance_violation_frames"] == 1
    assert m["max_penetration_m"] == pytest.approx(0.15)


def test_walls_of_a_level_are_the_edges_no_portal_covers():
    from toolkit.navigation import grid_level

    level = grid_level(np.array([[True, True], [True, False]]))  # an L of three cells: two rectangles
    w = walls(level)
    assert sum(math.dist(*seg) for seg in w) == pytest.approx(8.0)  # the L's perimeter
    area = LevelArea(level)
    pen = area.penetration(np.array([[0.5, 0.5], [1.8, 0.5], [1.5, 1.5]]), 0.35)
    assert pen[0] == pytest.approx(-0.15)  # 0.5 m from the walls
    assert pen[1] == pytest.approx(0.15)   # 0.2 m from the right wall
    assert pen[2] == pytest.approx(0.35 + 0.5)  # the blocked cell: 0.5 m outside


def test_duration_regret_is_time_over_the_quickest_of_the_next_metre():
    assert regrets({1.0: 2.0, 1.25: 1.5, 1.5: 1.8, 2.5: 1.0}) == {1.0: 0.5, 1.25: 0.0, 1.5: 0.8, 2.5: 0.0}


# -- the adapter ------------------------------------------------------------------------------------

def test_adapter_derives_the_planned_turn_warp_and_the_executed_frames_agree():
    t = tables("soldier")
    res, sim = run_scenario("soldier", t, scenario_from_id("corners/a=80/L"), keep=True)
    turns = [facts(a, t, fields_filled(sim.actions)) for a in sim.actions if a.kind == "posttransfer"]
    planned = max(abs(f.turn_warp_deg) for f in turns)
    # run_turn_l70_lf across an 80-degree corner (a 60-degree one is now passed along the run's arc): the
    # clip played as authored, the 10 degrees left steered by the run after it (STEER_AFTER_TURN_DEG)
    assert planned == 0.0
    assert max(abs(facts(a, t, False).turn_warp_deg) for a in sim.actions if a.kind == "posttransfer") == \
        pytest.approx(10.0)  # the geometry: the clip's turn against the corner
    assert res.metrics["turn_warp_deg"] == pytest.approx(planned, abs=0.01)
    # The planner's own fields, once filled, are what the adapter reads; derived from the geometry
    # they are the same figures (checked against the planning branch's fields on 2,148 actions).
    turn = next(a for a in sim.actions if a.kind == "posttransfer")
    marked = turn._replace(end_kind="turn", turn_warp_deg=10.0)
    assert fields_filled([marked])
    defaults = turn._replace(end_kind=None, turn_warp_deg=0.0, start_correction_deg=0.0, step_stretch=1.0)
    assert not fields_filled([defaults])
    assert facts(marked, t, True).turn_warp_deg == 10.0 == pytest.approx(facts(marked, t, False).turn_warp_deg)
    assert facts(marked._replace(turn_warp_deg=99.0), t, True).turn_warp_deg == 99.0  # fields win when filled
    if fields_filled(sim.actions):
        for a in sim.actions:
            f1, f0 = facts(a, t, True), facts(a, t, False)
            assert (f1.start_correction_deg, f1.step_stretch) == pytest.approx(
                (f0.start_correction_deg, f0.step_stretch), abs=1e-9)
            # a turning clip's field is its own warp; the geometry's is that plus what the loop after it steers
            assert abs(f0.turn_warp_deg - f1.turn_warp_deg) <= STEER_AFTER_TURN_DEG + 1e-9


# -- against `locomo simulate --trace` ----------------------------------------------------------------

def _trace_counts(trace: Path, t, points) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """Counts from a trace CSV alone (rows, clip names, feet) and the tables: an independent count."""
    rows = list(csv.DictReader(trace.open()))
    runs: list[list[dict[str, str]]] = []
    for r in rows:
        if runs and (runs[-1][0]["clip"], runs[-1][0]["kind"]) == (r["clip"], r["kind"]):
            runs[-1].append(r)
        else:
            runs.append([r])
    c = t.clips
    wrong = 0
    failsafe = 0
    for k, run in enumerate(runs):
        clip = t.clip_index(run[0]["clip"])
        if run[0]["kind"] == "failsafe":
            failsafe += round(len(run) / max(1, round(float(c["duration"][clip]) * 60)))
        if run[0]["kind"] == "posttransfer" and k > 0 and runs[k - 1][0]["kind"] == "transfer":
            foot = "left" if int(c["entry_foot"][clip]) == 0 else "right"
            gait = int(c["from"][clip])
            lo, hi = (float(v) for v in t.states[f"{foot}_phase"][gait])
            last = runs[k - 1][-1]
            # in the air: it must strike within a frame, by the phase the trace gives (6 places)
            to_strike = (lo - float(last["foot_phase"])) % 1.0 * float(t.states["cycle_length"][gait]) / float(
                last["playback_rate"])
            if last[f"{foot}_foot_planted"] != "1" and to_strike > 1 / 60 + 1e-5:
                wrong += 1
    stops = 0
    xs = np.array([float(r["x"]) for r in rows])
    ys = np.array([float(r["y"]) for r in rows])
    after = 0
    for p in points[1:-1]:
        j = after + int(np.argmin(np.hypot(xs[after:] - p[0], ys[after:] - p[1])))
        after = j
        kind, clip = rows[j]["kind"], t.clip_index(rows[j]["clip"])
        into_gait = kind == "posttransfer" and int(t.states["kind"][int(c["to"][clip])]) == 1
        stops += 0 if kind in ("transfer", "pretransfer") or into_gait else 1
    hs = [float(r["heading_deg"]) for r in rows]
    rate = max(abs((b - a + 180) % 360 - 180) for a, b in zip(hs, hs[1:], strict=False)) * 60
    return {"wrong_foot_entries": wrong, "failsafe_clips": failsafe, "stops_where_path_goes_on": stops,
            "frames": len(rows), "max_heading_rate": rate}


@pytest.mark.parametrize("animset,sid", [("civilian", "corners/a=60/L"), ("soldier", "corners/a=130/R"),
                                         ("sentry", "straight/d=1.5/f=0"), ("soldier", "zigzag/a=90/g=2"),
                                         ("civilian", "corners/a=120/R"), ("soldier", "zigzag/a=135/g=3")])
def test_counts_agree_with_an_independent_count_of_simulate_trace_frames(tmp_path, animset, sid):
    t = tables(animset)
    res, _ = run_scenario(animset, t, scenario_from_id(sid))
    path = tmp_path / "path.json"
    path.write_text(json.dumps({"points": res.path["points"], "flags": res.path["flags"]}))
    trace = tmp_path / "trace.csv"
    out = CliRunner().invoke(app, ["simulate", str(ANIMSETS / f"{animset}.yaml"), "--path", str(path), "--trace",
                                   str(trace)])
    assert out.exit_code == 0, out.output
    counts = _trace_counts(trace, t, res.path["points"])
    for key in ("wrong_foot_entries", "failsafe_clips", "stops_where_path_goes_on"):
        assert res.metrics[key] == counts[key], key
    assert res.metrics["duration_s"] == pytest.approx(counts["frames"] / 60, abs=1e-6)
    assert res.metrics["max_heading_rate_deg_per_s"] == pytest.approx(counts["max_heading_rate"], abs=0.1)


# -- corpora -----------------------------------------------------------------------------------------

def test_every_scenario_is_rebuilt_from_its_id():
    built = corpora.build(["straight", "corners", "zigzag", "flags"], ["stand", "crouch"], "stand")
    assert len(built) == 500 + 70 + 15 + 3 + 2
    assert len({s.id for s in built}) == len(built)
    for s in built:
        assert scenario_from_id(s.id) == s


def test_levels_corpus_reads_scen_rows_and_draws_reproducible_pairs(tmp_path):
    grid = tmp_path / "room.map"
    grid.write_text("type octile\nheight 6\nwidth 8\nmap\n........\n........\n...@@...\n...@@...\n........\n"
                    "........\n")
    scen = tmp_path / "room.map.scen"
    scen.write_text("version 1\n0\tmaps/x/room.map\t8\t6\t0\t0\t7\t5\t9.0\n0\tmaps/x/room.map\t8\t6\t7\t0\t0\t5\t9.0\n")
    built = corpora.build(["levels"], ["stand"], "stand", [grid, scen], scenarios=3, seed=5)
    assert [s.id for s in built] == ["levels/room.map/s=5/0", "levels/room.map/s=5/1", "levels/room.map/s=5/2",
                                     "levels/room.map.scen/0", "levels/room.map.scen/1"]
    assert scenario_from_id("levels/room.map.scen/1", [grid, scen]).points == ((7.5, 0.5), (0.5, 5.5))
    t = tables("civilian")
    first = [run_scenario("civilian", t, s)[0] for s in built]
    again = [run_scenario("civilian", t, scenario_from_id(s.id, [grid, scen]))[0] for s in built]
    assert [r.error for r in first] == [None] * 5
    assert [r.path for r in first] == [r.path for r in again]
    assert all(r.metrics["segments"] >= 1 for r in first)


def test_a_bad_scen_row_is_reported_at_its_line(tmp_path):
    scen = tmp_path / "bad.scen"
    scen.write_text("version 1\n0\tx.map\t8\t6\t0\n")
    with pytest.raises(Exception, match=r"bad.scen:2:1: a scenario row has 9 fields"):
        corpora.read_scen(scen)


# -- judge ------------------------------------------------------------------------------------------

def _result(sid: str, **metrics: float) -> ScenarioResult:
    return ScenarioResult(sid, "s", "corners", {}, dict(metrics))


def test_thresholds_name_the_failing_statistic_and_scenarios():
    rs = [_result("a", stops_where_path_goes_on=1, corners=1, turn_warp_deg=30.0),
          _result("b", stops_where_path_goes_on=0, corners=1, turn_warp_deg=0.0),
          _result("c", stops_where_path_goes_on=0, corners=2, turn_warp_deg=4.0)]
    summary = summarise(rs)
    assert summary["s"]["turn_warp_deg"] == {"p50": 4.0, "p95": 27.4, "max": 30.0, "total": 34.0, "n": 3}
    failures = check(rs, summary, DEFAULT_THRESHOLDS)
    by = {f.metric: f for f in failures}
    assert by["stops_where_path_goes_on"].value == 0.25 and by["stops_where_path_goes_on"].scenarios == ["a"]
    assert by["turn_warp_deg"].stat == "p95" and by["turn_warp_deg"].scenarios == ["a"]
    relaxed = parse_thresholds({"turn_warp_deg": {"p95": 30}, "stops_where_path_goes_on": False}, "x.toml")
    assert not check(rs, summary, relaxed)
    assert Threshold("turn_warp_deg", "p95", 30.0) in relaxed


@pytest.mark.parametrize("table,message", [({"nonsense": {"max": 1}}, "unknown metric 'nonsense'"),
                                           ({"turn_warp_deg": {"p99": 1}}, "unknown statistic 'p99'"),
                                           ({"corners": {"share": 1}}, "a share needs of"),
                                           ({"turn_warp_deg": 3}, "must be a table")])
def test_bad_threshold_configuration_is_a_usage_error(table, message):
    from toolkit.errors import UsageError

    with pytest.raises(UsageError, match=message):
        parse_thresholds(table, "pyproject.toml")


def test_baseline_fails_only_beyond_the_band_and_keeps_timings_apart():
    rs = [_result("a", turn_warp_deg=5.0, planning_us_per_segment=100.0)]
    doc = baseline_doc(rs)
    assert doc["scenarios"] == {"s|a": {"turn_warp_deg": 5.0}}
    assert doc["timings"] == {"s|a": {"planning_us_per_segment": 100.0}}
    assert compare(rs, doc) == []
    assert compare([_result("a", turn_warp_deg=5.0000005, planning_us_per_segment=240.0)], doc) == []
    worse = compare([_result("a", turn_warp_deg=6.0, planning_us_per_segment=400.0)], doc)
    assert [(f.metric, f.kind, f.scenarios) for f in worse] == [("turn_warp_deg", "regression", ["a"]),
                                                                ("planning_us_per_segment", "timing", [])]


# -- the whole judge, its runners and reports ---------------------------------------------------------

def _strip(ev):  # type: ignore[no-untyped-def]
    return [(r.animset, r.id, {k: v for k, v in r.metrics.items() if k != "planning_us_per_segment"}, r.path)
            for r in ev.results]


def test_local_processes_give_the_same_results_in_the_same_order():
    sets = [("soldier", tables("soldier")), ("civilian", tables("civilian"))]
    one = evaluate(sets, ["zigzag", "flags"], jobs=1)
    two = evaluate(sets, ["zigzag", "flags"], jobs=2)
    assert _strip(one) == _strip(two)
    assert [(f.animset, f.metric, f.scenarios) for f in one.failures] == \
        [(f.animset, f.metric, f.scenarios) for f in two.failures]


def test_dask_cluster_on_the_loopback_gives_the_same_results():
    distributed = pytest.importorskip("distributed", reason="Dask distributed is not installed (extra: cluster)")
    sets = [("sentry", tables("sentry"))]
    local = evaluate(sets, ["zigzag"], jobs=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        remote = evaluate(sets, ["zigzag"], scheduler=cluster.scheduler_address)
    assert _strip(local) == _strip(remote)


def test_unreachable_scheduler_is_a_usage_error(monkeypatch):
    pytest.importorskip("distributed", reason="Dask distributed is not installed (extra: cluster)")
    from toolkit.quality import parallel

    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT_S", 1.0)
    result = CliRunner().invoke(app, ["evaluate", str(ANIMSETS / "sentry.yaml"), "--corpus", "zigzag",
                                      "--scheduler", "tcp://127.0.0.1:9"])
    assert result.exit_code == 2 and "cannot reach the Dask scheduler" in result.output


def test_the_poor_example_validates_and_the_judge_fails_it_saying_why(tmp_path):
    runner = CliRunner()
    assert runner.invoke(app, ["validate", "--strict", str(POOR)]).exit_code == 0
    out = tmp_path / "r.json"
    result = runner.invoke(app, ["evaluate", str(POOR), "--corpus", "corners", "-j", "1", "-f", "json", "-o", str(out)])
    assert result.exit_code == 1, result.output
    doc = json.loads(out.read_text())
    failed = {f["metric"] for f in doc["failures"]}
    # (turn warp no longer: its 90-degree turns are played as authored within 12 degrees of a corner, the
    # walk after them steering the rest, and warped by no more than 3 degrees up to the limit's 15)
    assert {"clearance_violation_frames", "stops_where_path_goes_on"} <= failed
    clearance = next(f for f in doc["failures"] if f["metric"] == "clearance_violation_frames")
    assert "corners/a=90/L" in clearance["scenarios"]
    text = runner.invoke(app, ["evaluate", str(POOR), "--corpus", "corners", "-j", "1"])
    assert text.exit_code == 1
    assert "FAIL clearance_violation_frames" in text.output and "corners/a=90/L" in text.output
    assert "add a walk turn near" in text.output  # the atlas' shot list


def test_json_has_the_documented_shape_and_junit_one_case_per_scenario(tmp_path):
    # (the thin set: the soldier passes these corpora since its sharp turns and both-foot flowing ones)
    ev = evaluate([("poor", compile_file(POOR).tables)], ["zigzag", "corners"], jobs=1)
    doc = as_json(ev)
    assert set(doc) >= {"animsets", "scenarios", "summary", "thresholds", "failures"}
    s = doc["scenarios"][0]
    assert set(s) == {"id", "animset", "corpus", "path", "metrics", "failures"}
    assert set(doc["failures"][0]) >= {"animset", "metric", "value", "threshold", "scenarios"}
    assert set(s["path"]) == {"points", "flags"}
    root = ET.fromstring(render_junit(ev))
    cases = root.findall(".//testcase")
    assert [c.get("name") for c in cases] == [r.id for r in ev.results]
    failed = {c.get("name") for c in cases if c.find("failure") is not None}
    assert failed == {r.id for r in ev.results if ev.marks[("poor", r.id)]}
    html = render_html(ev)
    assert "<svg" in html and "coverage atlas" in html and "worst scenarios" in html
    assert "src=" not in html and "href=" not in html and "<script" not in html  # nothing fetched
    assert render_text(ev).splitlines()[-1].startswith("FAIL: 85 scenarios on 1 set(s)")


def test_cli_baseline_round_trip_and_a_worsened_set_names_metric_and_scenario(tmp_path, monkeypatch):
    """The baseline is left as written; the set is made worse (its 90 degree running turns, flowing and
    sharp, authored as 60 degree ones: no clip is within its warp of a 90 degree corner after a short leg, and the
    sentry stops there)."""
    runner = CliRunner()
    base = tmp_path / "base.json"
    sentry = str(ANIMSETS / "sentry.yaml")
    first = runner.invoke(app, ["evaluate", sentry, "--corpus", "zigzag", "-j", "1", "--write-baseline", str(base)])
    assert first.exit_code in (0, 1)
    written = base.read_text()
    (tmp_path / "locomo.toml").write_text("[evaluate]\n" + "\n".join(f"{t.metric} = false" for t in DEFAULT_THRESHOLDS))
    text = (ANIMSETS / "sentry.yaml").read_text()
    worse_text = text.replace("turn: 90,  space: 3.0", "turn: 60,  space: 3.0").replace(
        "turn: -90, space: 3.0", "turn: -60, space: 3.0").replace(  # (and the sharp 90s)
        "turn: 90, space: 1.6", "turn: 60, space: 1.6").replace("turn: -90, space: 1.6", "turn: -60, space: 1.6")
    assert worse_text.count("60,  space: 3.0") == 1 and worse_text.count("-60, space: 3.0") == 1
    worse_set = tmp_path / "sentry.yaml"
    worse_set.write_text(worse_text.replace("$schema=../schemas/", f"$schema={ROOT}/schemas/"))
    monkeypatch.chdir(tmp_path)
    same = runner.invoke(app, ["evaluate", sentry, "--corpus", "zigzag", "-j", "1", "--baseline", str(base)])
    assert same.exit_code == 0, same.output
    worse = runner.invoke(app, ["evaluate", str(worse_set), "--corpus", "zigzag", "-j", "1", "--baseline", str(base)])
    assert base.read_text() == written
    assert worse.exit_code == 1, worse.output
    (line,) = [x for x in worse.output.splitlines() if x.startswith("  FAIL stops_where_path_goes_on")]
    assert line == ("  FAIL stops_where_path_goes_on: 2 > 1e-06 (regression: worse than the baseline in "
                    "2 scenario(s)); 2 scenario(s): zigzag/a=90/g=4, zigzag/a=90/g=6")


def test_a_baseline_without_the_run_s_scenarios_fails_and_says_how_many():
    rs = [_result("a", turn_warp_deg=5.0), _result("b", turn_warp_deg=1.0)]
    doc = baseline_doc([rs[0]])
    assert [(f.metric, f.kind, f.scenarios, f.value) for f in compare(rs, doc)] == [
        ("baseline", "baseline", ["b"], 1.0)]
    other = baseline_doc([ScenarioResult("x", "other", "corners", {}, {"turn_warp_deg": 0.0})])
    (f,) = compare(rs, other)
    assert f.kind == "baseline" and f.detail.startswith("2 of 2 scenario(s) are not in the baseline")


def _evaluate_cli(tmp_path, *args):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(app, ["evaluate", str(tmp_path / "s.yaml"), "--corpus", "zigzag", "-j", "1", *args])


@pytest.mark.parametrize("option", ["-o", "--write-baseline", "--atlas", "--html"])
def test_evaluate_refuses_to_overwrite_its_own_set_before_running(tmp_path, option):
    (tmp_path / "s.yaml").write_text((ANIMSETS / "sentry.yaml").read_text())
    target = tmp_path / "s.yaml"
    if option == "--html":
        target = tmp_path / "s.html"
        target.symlink_to(tmp_path / "s.yaml")
    before = (tmp_path / "s.yaml").read_text()
    result = _evaluate_cli(tmp_path, option, str(target), "--corpus", "corners")
    assert result.exit_code == 2 and "is also an input of this command" in result.output, result.output
    assert (tmp_path / "s.yaml").read_text() == before


def test_evaluate_refuses_to_overwrite_its_baseline(tmp_path):
    (tmp_path / "s.yaml").write_text((ANIMSETS / "sentry.yaml").read_text())
    base = tmp_path / "b.json"
    base.write_text(json.dumps(baseline_doc([])))
    result = _evaluate_cli(tmp_path, "--baseline", str(base), "--write-baseline", str(base))
    assert result.exit_code == 2 and "is also an input" in result.output, result.output


@pytest.mark.parametrize("content,message", [
    (None, "not a regular file (a pipe)"),
    ('{"format": "locomo-evaluate-baseline", "version": 1, "scenarios": {}, "timings": ' + "9" * 5000 + "}",
     "has more than 18 digits"),
    ('{"format": "locomo-evaluate-baseline", "version": 1, "scenarios": {}, "timings": 5}',
     "'timings' must be an object"),
    ('{"format": "locomo-evaluate-baseline", "version": 1, "scenarios": {"s|a": {"x": "y"}}}',
     "must map metric names to numbers"),
    ("[" * 100_000, "nested too deeply")])
def test_bad_baselines_are_input_errors_before_the_run(tmp_path, content, message):
    import os

    (tmp_path / "s.yaml").write_text((ANIMSETS / "sentry.yaml").read_text())
    base = tmp_path / "b.json"
    if content is None:
        os.mkfifo(base)
    else:
        base.write_text(content)
    result = _evaluate_cli(tmp_path, "--baseline", str(base), "-o", str(tmp_path / "r.txt"))
    assert result.exit_code == 2 and message in result.output and "internal" not in result.output, result.output
    assert not (tmp_path / "r.txt").exists()  # refused before anything ran


def test_a_device_baseline_is_refused():
    from toolkit.errors import InputError

    with pytest.raises(InputError, match="not a regular file"):
        read_baseline(Path("/dev/zero"))


@pytest.mark.parametrize("name,text,message", [
    ("pyproject.toml", "[tool]\nlocomo = 5\n", "[tool.locomo] must be a table"),
    ("locomo.toml", b"[evaluate]\nturn_warp_deg = {p95 = 8.0} # \xff\n", "not UTF-8"),
    ("locomo.toml", "x = " + "[" * 5000 + "]" * 5000 + "\n", "invalid TOML"),
    ("locomo.toml", '[evaluate]\nturn_warp_deg = {of = "corners"}\n', "names no statistic"),
    ("locomo.toml", '[evaluate]\nturn_warp_deg = {p95 = 8.0, of = "corners"}\n', "belongs to a share")])
def test_threshold_configuration_errors_are_usage_errors(tmp_path, name, text, message):
    from toolkit.errors import UsageError

    f = tmp_path / name
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(UsageError, match=message.replace("[", r"\[").replace(".", r"\.")):
        find_thresholds(tmp_path)


def test_thresholds_come_from_the_validator_s_configuration(tmp_path):
    (tmp_path / "pyproject.toml").write_text("[tool.locomo.evaluate]\nturn_warp_deg = {p95 = 8.0}\n")
    (tmp_path / "sub").mkdir()
    thresholds, source = find_thresholds(tmp_path / "sub")
    assert source == str(tmp_path / "pyproject.toml")
    assert [t for t in thresholds if t.metric == "turn_warp_deg"] == [Threshold("turn_warp_deg", "p95", 8.0)]
    (tmp_path / "sub" / "pyproject.toml").write_text("[tool.locomo]\ndisable = []\n")
    assert find_thresholds(tmp_path / "sub") == (DEFAULT_THRESHOLDS, None)


def test_a_negative_seed_is_a_usage_error():
    result = CliRunner().invoke(app, ["evaluate", str(ANIMSETS / "sentry.yaml"), "--corpus", "levels", "--level",
                                      str(ROOT / "tests" / "data" / "levels" / "arena.map"), "--seed", "-1"])
    assert result.exit_code == 2 and "--seed must be between 0 and" in result.output, result.output


def test_atlas_without_its_corpora_is_refused_before_anything_is_written(tmp_path):
    (tmp_path / "s.yaml").write_text((ANIMSETS / "sentry.yaml").read_text())
    result = _evaluate_cli(tmp_path, "--atlas", str(tmp_path / "a.svg"), "-o", str(tmp_path / "r.txt"),
                           "--write-baseline", str(tmp_path / "b.json"))
    assert result.exit_code == 2 and "--atlas needs the straight or corners corpus" in result.output
    assert not any(p.name != "s.yaml" for p in tmp_path.iterdir())


def test_the_atlas_of_several_sets_is_one_svg_document():
    from toolkit.quality.atlas import build_atlas, svg_all

    rs = [ScenarioResult("corners/a=90/L", n, "corners", {}, {"turn_warp_deg": 1.0}, None,
                         ["posttransfer:x"]) for n in ("a", "b")]
    doc = svg_all([build_atlas("a", rs), build_atlas("b", rs)])
    root = ET.fromstring(doc)
    assert root.tag == "{http://www.w3.org/2000/svg}svg" and "<html" not in doc
    assert [e.get("y") for e in root if e.tag.endswith("svg")] == ["0", "330"]


def test_the_text_report_escapes_names_from_the_user_s_files():
    from toolkit.quality.evaluate import Evaluation

    name = "lv\x1b[2J\nFAIL: x.map"
    ev = Evaluation([name], [], [ScenarioResult(f"levels/{name}/0", name, "levels", {}, {}, "bad\rlevel")], {},
                    (), [])
    text = render_text(ev)
    assert "\x1b" not in text and "\r" not in text
    assert [line for line in text.splitlines() if line.startswith("FAIL")] == []
    assert "lv\\x1b[2J\\nFAIL: x.map: 1 scenarios" in text


def test_scenario_paths_carry_the_start_heading_and_stance():
    assert corpora.straight(3.25, 90.0).path_dict()["start_heading"] == 90.0
    assert corpora.straight(3.25, 0.0).path_dict()["start_heading"] == 0.0
    assert "start_heading" not in corpora.corner(35, "L").path_dict()
    flagged = corpora.start_stance("crouch", 3.0).path_dict()
    assert flagged["start_stance"] == "crouch" and "start_heading" not in flagged
    tables = compile_file(ANIMSETS / "sentry.yaml").tables
    result, _ = run_scenario("sentry", tables, corpora.straight(2.0, 135.0), DT)
    assert result.path["start_heading"] == 135.0 and result.path["points"] == [[0.0, 0.0], [2.0, 0.0]]


@pytest.mark.parametrize("args,message", [(["--corpus", "mountains"], "unknown corpus mountains"),
                                          (["--jobs", "0"], "--jobs must be at least 1"),
                                          (["--corpus", "levels"], "needs --level"),
                                          (["--baseline", "nope.json"], "no such baseline"),
                                          (["--seed", "-3"], "--seed must be between 0"),
                                          (["--scenarios", "0", "--level", "x.map"], "no such level file")])
def test_usage_errors_exit_2_with_a_message(args, message):
    result = CliRunner().invoke(app, ["evaluate", str(ANIMSETS / "sentry.yaml"), *args])
    assert result.exit_code == 2 and message in result.output, result.output


# -- properties over generated paths --------------------------------------------------------------------

@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.sampled_from(["soldier", "civilian", "sentry"]),
       st.lists(st.tuples(st.floats(0.8, 9.0), st.floats(-170, 170)), min_size=1, max_size=4),
       st.sampled_from([None, 0.0, 90.0, -135.0]))
def test_metrics_hold_their_invariants_on_generated_paths(name, legs, facing):
    points = [(0.0, 0.0)]
    heading = 0.0
    for length, turn in legs:
        heading += turn
        r = math.radians(heading)
        points.append((points[-1][0] + length * math.cos(r), points[-1][1] + length * math.sin(r)))
    s = corpora.Scenario("generated", "generated", tuple(points), (frozenset(),) * len(points), facing=facing)
    res, sim = run_scenario(name, tables(name), s, keep=True)
    if res.error:
        return
    m = res.metrics
    ranges = match_frames(sim.frames, sim.actions)
    covered = [k for lo, hi in ranges for k in range(lo, hi)]
    assert covered == list(range(len(sim.frames)))  # every frame belongs to exactly one action, in order
    assert 0 <= m["stops_where_path_goes_on"] <= m["corners"] == len(res.path["points"]) - 2
    assert m["failsafe_segments"] <= m["failsafe_clips"]
    assert 0 <= m["clearance_violation_frames"] <= len(sim.frames)
    # the planner and the playback keep every frame within the heading rate of what plays in it
    assert m["heading_rate_over_limit_frames"] == 0 and m["heading_rate_limit_share"] <= 1.0 + 1e-9
    # a turning clip's warp and a start's correction are parts of the root's turn beyond its own
    assert m.get("turn_warp_deg", 0.0) <= m["root_warp_deg"] + 1e-6
    assert m["start_correction_deg"] <= m["root_warp_deg"] + 1e-6
    assert m["duration_s"] == pytest.approx(len(sim.frames) / 60)
    assert all(v >= 0 for k, v in m.items() if not k.startswith(("speed_scale_m", "playback_rate_m")))


def test_thresholds_come_from_tool_locomo_evaluate_and_validate_accepts_the_table(tmp_path):
    (tmp_path / "pyproject.toml").write_text("[tool.locomo]\ndisable = []\n[tool.locomo.evaluate]\n"
                                             "turn_warp_deg = {p95 = 30.0}\nwrong_foot_entries = false\n")
    (tmp_path / "sets").mkdir()
    found, source = find_thresholds(tmp_path / "sets")
    assert source == str(tmp_path / "pyproject.toml")
    assert Threshold("turn_warp_deg", "p95", 30.0) in found
    assert not any(t.metric == "wrong_foot_entries" for t in found)
    assert len(found) == len(DEFAULT_THRESHOLDS) - 1
    target = tmp_path / "sets" / "civilian.yaml"
    target.write_text((ANIMSETS / "civilian.yaml").read_text())
    assert CliRunner().invoke(app, ["validate", str(target)]).exit_code == 0


def test_an_unreadable_level_is_a_usage_error_before_anything_runs(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("garbage\n")
    result = CliRunner().invoke(app, ["evaluate", str(ANIMSETS / "sentry.yaml"), "--level", str(bad)])
    assert result.exit_code == 2 and "not a Moving AI map" in result.output


def test_html_option_writes_the_viewer_page_of_each_failures_worst_scenario(tmp_path):
    from toolkit.quality.report import view_document, worst

    ev = evaluate([("poor", compile_file(POOR).tables)], ["zigzag"], jobs=1)  # (the soldier passes zigzag)
    doc = view_document(ev)
    assert doc["kind"] == "evaluate"
    assert [s["name"] for s in doc["scenarios"]] == [f"poor: {sid}" for sid in worst(ev, "poor")]
    assert all(s["document"]["kind"] == "simulation" for s in doc["scenarios"])
    first = doc["scenarios"][0]
    assert set(first["summary"]) == set(ev.marks[("poor", first["name"].split(": ", 1)[1])])
    page = tmp_path / "ev.html"
    result = CliRunner().invoke(app, ["evaluate", str(POOR), "--corpus", "zigzag", "-j", "1",
                                      "--html", str(page)])
    assert result.exit_code == 1 and page.read_text().startswith("<!DOCTYPE html>")
    bad = CliRunner().invoke(app, ["evaluate", "--corpus", "zigzag", "--html", str(tmp_path / "ev.txt")])
    assert bad.exit_code == 2


def test_atlas_corner_clips_leave_out_the_start_s_in_place_turn():
    from toolkit.quality.atlas import build_atlas

    r = ScenarioResult("corners/a=20/L", "s", "corners", {}, {"turn_warp_deg": 1.0}, None,
                       ["extra:stand_turn_l45", "pretransfer:start_f", "transfer:walk", "posttransfer:turn_l45",
                        "transfer:walk", "posttransfer:stop"])
    assert build_atlas("s", [r]).corners["L"][0].clips == ["turn_l45"]


def test_corrections_use_the_executor_s_turn_corner():
    from toolkit.execution import playback
    from toolkit.quality import corrections

    assert corrections.turn_control is playback.turn_control and not hasattr(corrections, "_corner")


def test_the_character_radius_is_a_set_setting_compiled_into_the_tables_and_judged_with(tmp_path):
    from toolkit.navigation import character_radius, load_level
    from toolkit.quality.run import radius_of

    assert tables("civilian").derived["character_radius_m"] == 0.3  # the setting's default
    text = (ANIMSETS / "sentry.yaml").read_text().replace("  max_accel_mps2: 8\n",
                                                          "  max_accel_mps2: 8\n  character_radius_m: 0.45\n")
    (tmp_path / "sentry.yaml").write_text(text)
    wide = compile_file(tmp_path / "sentry.yaml").tables
    assert wide.derived["character_radius_m"] == 0.45
    assert character_radius(wide) == 0.45 and radius_of(wide) == 0.45
    # a level scenario searches its path with that clearance and judges the disc of that radius
    level = ROOT / "tests" / "data" / "levels" / "arena.map"
    scenario = corpora.level_scenario(level, 0, 3)
    area = LevelArea(load_level(level))
    for t, radius in ((tables("sentry"), 0.3), (wide, 0.45)):
        result, replay = run_scenario("sentry", t, scenario, keep=True)
        points = np.array(result.path["points"], dtype=np.float64)
        assert (area.penetration(points, radius) <= 1e-9).all()  # the path keeps the disc inside
        xy = np.array([(f.x, f.y) for f in replay.frames])
        # and so do the executed frames (corners passed or turned only where their curve has room)
        assert (area.penetration(xy, radius) <= 1e-9).all() and result.metrics["clearance_violation_frames"] == 0


@settings(max_examples=25 * FUZZ, deadline=None)
@given(st.sampled_from(["soldier", "sentry", "civilian"]), st.integers(0, 2**32 - 1))
def test_the_planner_evaluate_keeps_plans_what_a_new_planner_plans(name, seed):
    """``kept_planner``: one planner a set, its caches warm from earlier scenarios; the plans are a new
    planner's, action for action (so the judge's figures do not depend on the order it runs them)."""
    from toolkit.errors import NavigationError
    from toolkit.planning import Planner
    from toolkit.quality.run import kept_planner
    from toolkit.routing import route

    tables = _kept_tables(name)
    rng = np.random.default_rng(seed)
    arena = ROOT / "tests" / "data" / "levels" / "arena.map"
    try:
        found, _ = route(tables, arena, list(rng.uniform(2, 47, 2)), list(rng.uniform(2, 47, 2)), None)
    except NavigationError:
        return
    flags = list(found.path.flags)
    kept = kept_planner(tables)
    assert kept is kept_planner(tables)
    assert kept.plan(found.points, flags, room=found.room).actions == \
        Planner(tables).plan(found.points, flags, room=found.room).actions


@lru_cache(maxsize=3)
def _kept_tables(name):  # type: ignore[no-untyped-def]
    return compile_file(ANIMSETS / f"{name}.yaml").tables


def _stops(sid: str, group: str, stops: int, corners: int, warp: float = 0.0) -> ScenarioResult:
    return ScenarioResult(sid, "s", "levels", {}, {"stops_where_path_goes_on": float(stops), "corners": float(corners),
                                                   "turn_warp_deg": warp}, group=group)


def test_a_share_holds_on_each_level_apart_not_only_pooled_over_the_run():
    """R1 at 296a6e3: the sentry stopped at 11 of 239 corners (4.6%, passed), 5 of 46 on arena alone (11%)."""
    stop_t = [t for t in DEFAULT_THRESHOLDS if t.metric == "stops_where_path_goes_on"]
    arena = [_stops(f"levels/arena.map/s=1/{i}", "levels/arena.map", 1 if i < 5 else 0, 2) for i in range(23)]
    den = [_stops(f"levels/den312d.map/s=1/{i}", "levels/den312d.map", 1 if i < 6 else 0, 4) for i in range(48)]
    rs = arena + den
    summary = summarise(rs)
    assert summary["s"]["stops_where_path_goes_on"]["total"] / summary["s"]["corners"]["total"] == 11 / 238
    [f] = check(rs, summary, stop_t)
    assert (f.group, f.value, f.detail) == ("levels/arena.map", round(5 / 46, 6),
                                            "stops_where_path_goes_on per corners <= 0.05 on levels/arena.map")
    assert f.scenarios == [f"levels/arena.map/s=1/{i}" for i in range(5)]
    from toolkit.quality.evaluate import Evaluation

    assert as_json(Evaluation(["s"], [], rs, summary, tuple(stop_t), [f]))["failures"][0]["group"] == "levels/arena.map"
    assert "FAIL stops_where_path_goes_on: 0.108696 > 0.05 (threshold: stops_where_path_goes_on per corners <= 0.05 " \
        "on levels/arena.map); 5 scenario(s)" in \
        render_text(Evaluation(["s"], [], rs, summary, tuple(stop_t), [f]))
    # a level too small to be judged apart (1 stop of 19 corners: one event alone would fail it) is not,
    # and a run of one group is judged once
    small = [_stops("levels/tiny.map/0", "levels/tiny.map", 1, 19)] + den
    assert check(small, summarise(small), stop_t) == []
    assert check(arena, summarise(arena), stop_t)[0].group == ""
    # a percentile too: p95 over 20 scenarios of one level, not over fewer
    warp_t = [t for t in DEFAULT_THRESHOLDS if t.metric == "turn_warp_deg"]
    warped = [_stops(f"levels/a.map/{i}", "levels/a.map", 0, 1, 12.0 if i < 3 else 0.0) for i in range(20)]
    calm = [_stops(f"levels/b.map/{i}", "levels/b.map", 0, 1) for i in range(60)]
    fails = check(warped + calm, summarise(warped + calm), warp_t)
    assert [(f.group, f.value) for f in fails] == [("levels/a.map", 12.0)]
    assert check(warped[1:] + calm, summarise(warped[1:] + calm), warp_t) == []


def test_the_evaluate_page_draws_a_level_scenario_on_its_level_as_loaded_and_its_corridor_searched():
    """``evaluate --html``: the scenario's corridor indexes the level searched (shrunk by the clearance);
    drawn on the loaded level's polygons it tinted cells the path never crossed (review, 14 of 40 samples)."""
    from toolkit.quality.report import view_document

    sentry = compile_file(ANIMSETS / "sentry.yaml").tables
    arena = ROOT / "tests" / "data" / "levels" / "arena.map"
    ev = evaluate([("sentry", sentry)], ["levels"], levels=[arena], scenarios=20, seed=1, jobs=1)
    assert ev.failures, "arena's sentry fails the per-level stops share: a page to draw"
    doc = view_document(ev, n=1)["scenarios"][0]["document"]
    sid = doc["title"].split(": ", 1)[1]
    res, replay = run_scenario("sentry", sentry, next(s for s in ev.scenarios if s.id == sid), keep=True)
    assert replay is not None and replay.route is not None
    lv = doc["level"]
    assert len(lv["polygons"]) == len(replay.route.source.polys)
    searched = replay.route.result.level
    assert lv["corridor_polygons"] == [[round(float(v), 3) + 0.0 for p in searched.polygon(i) for v in p]
                                       for i in sorted(set(replay.path.corridor))]
    assert lv["limit_radius"] == 0.3
