"""Motion capture: BVH import, measurement on generated clips with exact answers, the CMU clip,
malformed files, `locomo measure`, and the validator's check of hand-tweaked figures (M rules)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import BASE, edit
from conftest import cli_run as run
from toolkit.mocap import BvhError, load_bvh, measure, parse_bvh
from toolkit.validate import validate_text

DATA = Path(__file__).parent / "data" / "mocap"

SKELETON = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT LeftHip
  {
    OFFSET 10 0 0
    JOINT LeftLeg
    {
      OFFSET 0 0 0
      CHANNELS 3 Xposition Yposition Zposition
      JOINT LeftFoot
      {
        OFFSET 0 -85 0
        End Site
        {
          OFFSET 0 0 10
        }
      }
    }
  }
  JOINT RightHip
  {
    OFFSET -10 0 0
    JOINT RightLeg
    {
      OFFSET 0 0 0
      CHANNELS 3 Xposition Yposition Zposition
      JOINT RightFoot
      {
        OFFSET 0 -85 0
        End Site
        {
          OFFSET 0 0 10
        }
      }
    }
  }
}
"""


def walk_bvh(frames: int = 31, fps: float = 30.0, speed_cm: float = 150.0, turn_deg: float = 0.0) -> str:
    """Hips move along +z (Y up, centimetres); each foot is set in the world through its leg's
    position channels: left planted frames 0-15 at z=20 and 26-30 at z=140, right 5-20 at z=75."""
    rows = []
    for f in range(frames):
        t = f / (frames - 1)
        hz = speed_cm * t
        yaw = turn_deg * t
        def foot(planted_at: list[tuple[int, int, float]], side_x: float, f: int = f) -> tuple[float, float, float]:
            for a, b, z in planted_at:
                if a <= f <= b:
                    return (side_x, 5.0, z)
            # swinging: lifted, moving between plants (held at the last/next plant at the edges)
            before = max((p for p in planted_at if p[1] < f), default=planted_at[0], key=lambda p: p[1])
            after = min((p for p in planted_at if p[0] > f), default=planted_at[-1], key=lambda p: p[0])
            if before is after:
                return (side_x, 15.0, before[2])
            span = after[0] - before[1]
            k = (f - before[1]) / span
            z = before[2] + (after[2] - before[2]) * min(max((k - 1 / span) / max(1 - 2 / span, 1e-9), 0), 1)
            return (side_x, 15.0, z)
        lf = foot([(0, 15, 20.0), (26, 30, 140.0)], 10.0)
        rf = foot([(5, 20, 75.0)], -10.0)
        hips = (0.0, 90.0, hz)
        # leg position = foot world - hip world - (0, -85, 0)  (the hips do not rotate in the walk)
        lleg = (lf[0] - 10.0, lf[1] - hips[1] + 85, lf[2] - hips[2])
        rleg = (rf[0] + 10.0, rf[1] - hips[1] + 85, rf[2] - hips[2])
        if turn_deg:
            hips = (0.0, 90.0, 0.0)
            lleg = rleg = (0.0, -80.0, 0.0)  # both feet 5 cm above the floor, under the hips
        values = [*hips, 0.0, 0.0, yaw, *lleg, *rleg]
        rows.append(" ".join(f"{v:.6f}" for v in values))
    return SKELETON + f"MOTION\nFrames: {frames}\nFrame Time: {1 / fps:.7f}\n" + "\n".join(rows) + "\n"


def write(tmp_path: Path, text: str, name: str = "clip.bvh") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_forward_kinematics_places_every_joint():
    motion = parse_bvh(walk_bvh())
    assert [j.name for j in motion.joints] == ["Hips", "LeftHip", "LeftLeg", "LeftFoot", "LeftFoot_end",
                                               "RightHip", "RightLeg", "RightFoot", "RightFoot_end"]
    pos = motion.world_positions()
    assert pos.shape == (31, 9, 3)
    np.testing.assert_allclose(pos[0, motion.index("LeftFoot")], [10, 5, 20])
    np.testing.assert_allclose(pos[0, motion.index("LeftFoot_end")], [10, 5, 30])
    np.testing.assert_allclose(pos[30, motion.index("Hips")], [0, 90, 150])


def test_rotation_order_is_the_channel_order():
    text = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n JOINT B\n {\n" \
           "  OFFSET 0 0 1\n  End Site\n  {\n   OFFSET 0 0 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n90 90 0\n"
    pos = parse_bvh(text).world_positions()[0]
    # Rz(90) @ Rx(90) applied to (0, 0, 1): Rx(90) gives (0, -1, 0); Rz(90) gives (1, 0, 0).
    np.testing.assert_allclose(pos[1], [1, 0, 0], atol=1e-12)


def test_measuring_a_generated_walk_gives_the_exact_figures(tmp_path):
    m = measure(write(tmp_path, walk_bvh()))
    assert (m.frames, m.fps, m.duration_s) == (31, pytest.approx(30.0, rel=1e-5), pytest.approx(1.0, rel=1e-5))
    assert (m.up, m.unit_scale) == ("y", 0.01)
    assert m.distance_m == pytest.approx(1.5)
    assert m.displacement_m == [pytest.approx(1.5), pytest.approx(0.0)]
    assert m.speed_mps == pytest.approx(1.5, rel=1e-5)
    assert m.heading_change_deg == pytest.approx(0.0)
    assert m.travel_direction_deg == pytest.approx(0.0)
    assert m.space_m == pytest.approx(1.5)
    assert m.contacts == {"left": [[0.0, 0.5], [pytest.approx(26 / 30, abs=1e-4), 1.0]],
                          "right": [[pytest.approx(5 / 30, abs=1e-4), pytest.approx(20 / 30, abs=1e-4)]]}
    assert (m.entry_foot, m.exit_foot) == ("left", "left")
    assert m.kind_guess == "move" and not m.loop


def test_measuring_a_turn_in_place(tmp_path):
    m = measure(write(tmp_path, walk_bvh(turn_deg=90.0)))
    assert m.heading_change_deg == pytest.approx(90.0)
    assert m.distance_m == pytest.approx(0.0, abs=1e-9)
    assert m.kind_guess == "turn"


def test_unit_scale_and_up_axis_can_be_given(tmp_path):
    m = measure(write(tmp_path, walk_bvh()), unit_scale=0.02, up="y")
    assert m.distance_m == pytest.approx(3.0)


def test_the_cmu_clip_is_a_start_walk_stop_that_ends_still():
    m = measure(DATA / "cmu_131_01.bvh")
    assert m.frames == 994 and m.fps == pytest.approx(120, rel=1e-4) and m.up == "y"
    assert 0.05 < m.unit_scale < 0.065  # CMU's own unit, guessed from the hip height
    assert m.kind_guess == "start-stop"
    assert m.end_speed_mps < 0.25 and m.start_speed_mps < 0.25
    assert 2.0 < m.displacement_m[0] < 3.0


@pytest.mark.parametrize("text, message", [
    ("", "expected HIERARCHY"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0\n}\nMOTION\n", ":4: OFFSET needs three finite numbers"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation\n}\n", ":5: CHANNELS says 2 but names 1"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Wrotation\n}\n", "unknown channel 'Wrotation'"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n", "no MOTION section"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n1\n2\n",
     "the header says 3 frames but the file has 2 (cut short?)"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2\n",
     ":10: frame 0 has 2 values, the hierarchy has 1 channels"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\nabc\n",
     ":10: frame 0 has a value that is not a number"),
    ("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: x\nFrame Time: 0.1\n1\n",
     "bad number"),
])
def test_malformed_bvh_files_are_clear_errors(tmp_path, text, message):
    with pytest.raises(BvhError, match=re.escape(message)):
        load_bvh(write(tmp_path, text))


def test_truncated_real_file_is_a_clear_error(tmp_path):
    text = (DATA / "cmu_131_01.bvh").read_text()
    cut = write(tmp_path, text[: len(text) // 2])
    with pytest.raises(BvhError, match="cut short"):
        load_bvh(cut)


# -- CLI --------------------------------------------------------------------------------------------



def test_cli_measure_json_fields(tmp_path):
    write(tmp_path, walk_bvh(), "walk.bvh")
    result = run("measure", str(tmp_path), "-f", "json")
    assert result.exit_code == 0, result.output
    (doc,) = json.loads(result.stdout)
    for key in ("file", "duration_s", "fps", "frames", "distance_m", "displacement_m", "speed_mps",
                "heading_change_deg", "travel_direction_deg", "space_m", "contacts", "kind_guess"):
        assert key in doc
    assert doc["speed_mps"] == pytest.approx(1.5, rel=1e-4)


def test_cli_measure_yaml_and_plot(tmp_path):
    path = write(tmp_path, walk_bvh(), "walk.bvh")
    result = run("measure", str(path), "-f", "yaml", "--plot", str(tmp_path / "m.svg"))
    assert result.exit_code == 0, result.output
    assert "clips:\n  walk: {duration: 1, loop: false, source: " in result.stdout
    assert (tmp_path / "m.svg").read_bytes().startswith(b"<?xml")


def test_cli_measure_errors(tmp_path):
    assert run("measure", str(tmp_path / "none.bvh")).exit_code == 2
    bad = write(tmp_path, "HIERARCHY\nROOT A\n", "bad.bvh")
    result = run("measure", str(bad))
    assert result.exit_code == 2 and "bad.bvh" in result.output


# -- the validator's link ---------------------------------------------------------------------------

def with_source(text: str, clip: str, source: str) -> str:
    return edit(text, (f"  {clip}: {{duration: ", f"  {clip}: {{source: {source}, duration: "))


def test_hand_speed_far_from_the_measured_loop_is_reported_at_the_speed_line(tmp_path):
    write(tmp_path, walk_bvh(), "walk.bvh")  # 1.5 m/s
    text = with_source(edit(BASE, ("    speed: 1.3", "    speed: 3.0")), "walk_loop", "walk.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    findings = [f for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M001"]
    assert [(f.line, f.severity.value) for f in findings] == [(text.splitlines().index("    speed: 3.0") + 1,
                                                                "warning")]
    assert "measures 1.50 m/s" in findings[0].message


def test_hand_speed_close_to_the_measurement_passes(tmp_path):
    write(tmp_path, walk_bvh(), "walk.bvh")
    text = with_source(BASE, "walk_loop", "walk.bvh")  # 1.3 vs 1.5: within 25 %
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    assert [f for f in validate_file(tmp_path / "set.yaml").findings if f.rule.startswith("M")] == []


def test_hand_space_and_turn_are_checked(tmp_path):
    write(tmp_path, walk_bvh(turn_deg=90.0), "turn.bvh")
    text = with_source(BASE, "turn_l45", "turn.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    found = [f.message for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M001"]
    assert any("turns +45 deg but its source turns +90.0 deg" in m for m in found)


def test_missing_and_outside_sources(tmp_path):
    from toolkit.validate import validate_file

    (tmp_path / "sets").mkdir()
    write(tmp_path, walk_bvh(), "walk.bvh")
    outside = with_source(BASE, "walk_loop", "../walk.bvh")
    (tmp_path / "sets" / "a.yaml").write_text(outside)
    rules = [f.rule for f in validate_file(tmp_path / "sets" / "a.yaml").findings]
    assert "M003" in rules
    missing = with_source(BASE, "walk_loop", "nope.bvh")
    (tmp_path / "sets" / "b.yaml").write_text(missing)
    found = [f for f in validate_file(tmp_path / "sets" / "b.yaml").findings if f.rule == "M002"]
    assert found and "no such BVH file" in found[0].message
    (tmp_path / "sets" / "locomo.toml").write_text("allow_sources_outside = true\n")
    result = run("validate", str(tmp_path / "sets" / "a.yaml"))
    assert "M003" not in result.stdout


def test_validate_text_without_a_folder_still_runs_the_rule():
    text = with_source(BASE, "walk_loop", "nowhere/walk.bvh")
    rules = {f.rule for f in validate_text(text, "set.yaml").findings}
    assert "M002" in rules



def test_compiled_tables_carry_the_measured_root_curve_and_the_executor_follows_it(tmp_path):
    from toolkit.compile.compiler import compile_file
    from toolkit.execution import BatchExecutor, Executor
    from toolkit.planning import Planner

    write(tmp_path, walk_bvh(), "walk.bvh")  # constant speed: the measured curve is a straight ramp
    (tmp_path / "set.yaml").write_text(with_source(BASE, "start_f", "walk.bvh"))
    tables = compile_file(tmp_path / "set.yaml").tables
    i = tables.clip_index("start_f")
    assert tables.clips["has_curve"][i] == 1 and tables.clips["has_curve"].sum() == 1
    np.testing.assert_allclose(tables.clips["progress"][i], np.linspace(0, 1, 17), atol=1e-6)
    plan = Planner(tables).plan([(0.0, 0.0), (10.0, 0.0)])
    start = plan.actions[0]
    assert start.clip == "start_f"
    sim = Executor(tables).run(plan, [(0.0, 0.0), (10.0, 0.0)])
    frames = [f for f in sim.frames if f.clip == "start_f"]
    middle = frames[len(frames) // 2 - 1]
    u = len(frames) // 2 / len(frames)
    assert middle.x == pytest.approx(start.start[0] + (start.end[0] - start.start[0]) * u, abs=1e-9)
    batch = BatchExecutor(tables).run([plan], [(10.0, 0.0)])
    assert batch.frames[0] == len(sim.frames)
    assert batch.metrics[0]["distance_m"] == pytest.approx(sim.metrics["distance_m"], abs=1e-9)
