"""Motion capture: BVH import, measurement on generated clips with known answers (three root
layouts, Y and Z up, four units) and on the CMU clip, malformed and hostile files, `locomo measure`,
`locomo scaffold`, and the validator's check of hand-tweaked figures (M rules).

The CMU clip (tests/data/mocap/cmu_131_01.bvh) is from the CMU Graphics Lab Motion Capture Database
(mocap.cs.cmu.edu), free for all uses. No Bandai Namco clip is used here (CC BY-NC); they are
checked by bench/check_mocap.py where present."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import BASE, edit, line_of
from conftest import cli_run as run
from toolkit.errors import UsageError
from toolkit.kinds import ClipKind
from toolkit.mocap import BvhError, MotionKind, RootLayout, load_bvh, measure, measure_cached, parse_bvh
from toolkit.mocap.measure import classify, measure_motion
from toolkit.mocap.scaffold import build, clip_names, scaffold
from toolkit.mocap.synth import (
    LAYOUTS,
    ClipSpec,
    Phase,
    idle,
    moving_turn,
    start,
    step,
    stop,
    synth_bvh,
    turn_in_place,
    walk_loop,
)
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


# -- measuring generated clips: every layout, up axis and unit ----------------------------------------

UNITS = [("y", 0.01, "cm"), ("z", 1.0, "m"), ("y", 0.0254, "inch"), ("z", 0.0254 / 0.45, "cmu"), ("y", 0.001, "mm")]
KINDS = [("loop", walk_loop(), MotionKind.LOOP), ("start", start(), MotionKind.START),
         ("stop", stop(), MotionKind.STOP), ("turn", turn_in_place(90), MotionKind.TURN),
         ("moving-turn", moving_turn(-90), MotionKind.MOVING_TURN), ("step", step(0.5), MotionKind.STEP),
         ("idle", idle(), MotionKind.IDLE), ("start-left", start(turn_deg=90), MotionKind.START),
         ("start-stop", ClipSpec((Phase(0.4), Phase(1.2, 0.0, 1.3), Phase(1.0, 1.3, 1.3), Phase(1.2, 1.3, 0.0),
                                  Phase(0.4))), MotionKind.START_STOP),
         ("move", ClipSpec((Phase(1.0, 1.3, 1.3), Phase(1.0, 1.3, 2.0), Phase(0.5, 2.0, 2.0)), walk_speed=2.0),
          MotionKind.MOVE)]


def measured(spec: ClipSpec, **kw) -> tuple[object, object]:  # type: ignore[no-untyped-def]
    s = synth_bvh(spec, **kw)
    return s, measure_motion(parse_bvh(s.text))


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("up, unit_m, unit", UNITS)
@pytest.mark.parametrize("name, spec, kind", KINDS, ids=[k[0] for k in KINDS])
def test_generated_clips_measure_their_kind_axis_unit_distance_and_turn(layout, up, unit_m, unit, name, spec, kind):
    s, m = measured(spec, layout=layout, up=up, unit_m=unit_m, noise_m=0.001, seed=3)
    assert (m.up, m.unit, m.kind) == (up, unit, kind)
    assert m.unit_scale == pytest.approx(unit_m)
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.02, abs=0.05)
    assert m.heading_change_deg == pytest.approx(s.heading_change_deg, abs=3.0)
    assert m.confidence["up"] > 0.95 and m.confidence["unit"] > 0.75 and m.warnings == []


@pytest.mark.parametrize("layout, expected, joint", [("ground-root", RootLayout.GROUND_ROOT, "joint_Root"),
                                                     ("static-root", RootLayout.HIPS, "Hips"),
                                                     ("hips-root", RootLayout.HIPS, "Hips")])
def test_the_root_motion_is_on_the_joint_that_travels(layout, expected, joint):
    _, m = measured(walk_loop(), layout=layout)
    assert (m.layout, m.root_joint, m.confidence["layout"]) == (expected, joint, pytest.approx(1.0, abs=0.01))


@pytest.mark.parametrize("names", ["bandai", "mixamo", "mixamorig"])
def test_joint_naming_conventions_are_read(names):
    s, m = measured(moving_turn(75), names=names, layout="hips-root", up="z", unit_m=0.01)
    assert (m.up, m.unit, m.kind, m.warnings) == ("z", "cm", MotionKind.MOVING_TURN, [])
    assert m.heading_change_deg == pytest.approx(75, abs=1.0)
    assert m.entry_foot is not None and m.exit_foot is not None


def test_a_static_ground_root_at_the_origin_does_not_turn_the_up_axis():
    # The issue's misreading: the static joint_Root was the lowest joint, making z up and 0.002 m units.
    s, m = measured(ClipSpec((Phase(6.0, 1.2, 1.2),)), layout="static-root", up="y", unit_m=0.01)
    assert (m.up, m.unit, m.layout) == ("y", "cm", RootLayout.HIPS)
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.005) and m.distance_m == pytest.approx(7.2, rel=0.01)


def test_a_loop_reads_its_whole_speed_at_both_ends():
    _, m = measured(walk_loop(speed=1.4), layout="hips-root")
    assert m.loop and m.kind is MotionKind.LOOP
    assert m.start_speed_mps == pytest.approx(1.4, rel=0.02) and m.end_speed_mps == pytest.approx(1.4, rel=0.02)
    assert m.speed_mps == pytest.approx(1.4, rel=0.01)


def test_feet_contacts_follow_the_generated_plants():
    s, m = measured(walk_loop(cycles=3), layout="ground-root", fps=60.0)
    n = len(s.planted["left"])
    for side in ("left", "right"):
        got = np.zeros(n, dtype=bool)
        for a, b in m.contacts[side]:
            got[int(round(a * (n - 1))): int(round(b * (n - 1))) + 1] = True
        assert (got == s.planted[side]).mean() > 0.99, side


def test_entry_and_exit_feet_are_read_from_the_contacts():
    # A stop from phase 0 begins with the left foot just landed (the right about to lift); from
    # phase 0.5 the right has just landed. A start leaves on the foot planted at its end.
    from dataclasses import replace

    _, left = measured(stop())
    _, right = measured(replace(stop(), start_phase=0.5))
    assert (left.entry_foot, right.entry_foot) == ("left", "right")
    s, st = measured(start())
    down = [side for side in ("left", "right") if s.planted[side][-1]]
    assert st.exit_foot in down


def test_a_still_body_has_both_feet_planted():
    _, m = measured(idle(2.0), layout="hips-root", noise_m=0.002)
    assert m.contacts == {"left": [[0.0, 1.0]], "right": [[0.0, 1.0]]}


def test_the_cmu_clip_reads_its_own_unit_and_plants_the_still_end():
    m = measure(DATA / "cmu_131_01.bvh")
    assert m.frames == 994 and m.fps == pytest.approx(120, rel=1e-4)
    assert (m.up, m.unit, m.layout, m.root_joint) == ("y", "cmu", RootLayout.HIPS, "Hips")
    assert m.unit_scale == pytest.approx(0.0254 / 0.45) and m.confidence["unit"] > 0.9
    assert m.kind is MotionKind.START_STOP and m.start_speed_mps < 0.25 and m.end_speed_mps < 0.25
    # The last 1.4 s stand still: both feet are planted to the end.
    still_from = 1 - 1.4 / m.duration_s
    for side in ("left", "right"):
        a, b = m.contacts[side][-1]
        assert a <= still_from + 0.02 and b == 1.0, (side, m.contacts[side][-1])
    assert m.warnings == []


def test_overrides_win_over_detection(tmp_path):
    path = write(tmp_path, synth_bvh(walk_loop(), layout="ground-root").text)
    m = measure(path, unit_scale=0.02, up="y", root="Hips")
    assert (m.unit, m.unit_scale, m.root_joint, m.layout) == ("given", 0.02, "Hips", RootLayout.HIPS)
    assert m.confidence == {"up": 1.0, "unit": 1.0, "layout": 1.0}
    assert m.distance_m == pytest.approx(2 * measure(path).distance_m, rel=0.01)


@pytest.mark.parametrize("kw, message", [({"unit_scale": float("nan")}, "unit scale must be a finite number above 0"),
                                         ({"unit_scale": 0.0}, "unit scale must be a finite number above 0"),
                                         ({"up": "w"}, "up axis must be one of x, y, z, -x, -y, -z, not 'w'"),
                                         ({"root": "Tail"}, "no joint named 'Tail' (joints: joint_Root, Hips,")])
def test_bad_overrides_are_usage_errors(tmp_path, kw, message):
    path = write(tmp_path, synth_bvh(walk_loop()).text)
    with pytest.raises(UsageError, match=re.escape(message)):
        measure(path, **kw)


def test_a_body_no_unit_fits_is_scaled_with_a_warning(tmp_path):
    m = measure(write(tmp_path, synth_bvh(walk_loop(), unit_m=0.2).text))  # 0.2 m per unit: a stature of 8.8 units
    assert m.unit == "fitted" and m.confidence["unit"] == 0.0 and m.stature_m == pytest.approx(1.7)
    assert m.warnings and "no known unit gives a human stature" in m.warnings[0]


def test_a_skeleton_without_head_or_feet_names_warns_about_its_up_axis():
    text = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT B\n {\n" \
           "  OFFSET 0 -90 0\n  End Site\n  {\n   OFFSET 0 0 0\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n" \
           "0 90 0\n0 90 10\n"
    m = measure_motion(parse_bvh(text))
    assert m.up == "y" and m.confidence["up"] == 0.5
    assert any("up axis y is uncertain" in w for w in m.warnings)


@pytest.mark.parametrize("figures, kind", [
    ((0.1, 0.2, 10.0, False, 0.0, 0.0), MotionKind.IDLE),
    ((0.1, 0.2, 90.0, False, 0.0, 0.0), MotionKind.TURN),
    ((0.6, 0.7, 90.0, False, 0.0, 0.0), MotionKind.STEP),  # turns but moves 0.6 m: a step
    ((2.0, 2.0, 0.0, True, 1.3, 1.3), MotionKind.LOOP),
    ((2.0, 2.0, 45.0, True, 1.3, 1.3), MotionKind.MOVING_TURN),  # a loop that turns is a moving turn
    ((2.0, 2.0, 29.0, False, 1.3, 1.3), MotionKind.MOVE),
    ((1.5, 1.5, 0.0, False, 0.1, 1.0), MotionKind.START),
    ((1.5, 1.5, 0.0, False, 1.0, 0.1), MotionKind.STOP),
    ((0.9, 0.9, 0.0, False, 0.1, 0.1), MotionKind.STEP),
    ((1.1, 1.1, 0.0, False, 0.1, 0.1), MotionKind.START_STOP),
    ((1.5, 1.5, 0.0, False, 0.3, 1.0), MotionKind.MOVE),  # begins neither still nor moving
])
def test_kind_rules(figures, kind):
    assert classify(*figures) is kind


def test_kinds_map_onto_the_shared_clip_kinds():
    assert MotionKind.START.clip_kind is ClipKind.PRETRANSFER and MotionKind.STOP.clip_kind is ClipKind.POSTTRANSFER
    assert MotionKind.MOVING_TURN.clip_kind is ClipKind.POSTTRANSFER and MotionKind.STEP.clip_kind is ClipKind.DIRECT
    assert {k: k.clip_kind for k in MotionKind} == {
        MotionKind.IDLE: ClipKind.IDLE, MotionKind.TURN: ClipKind.DIRECT, MotionKind.LOOP: ClipKind.LOOP,
        MotionKind.MOVING_TURN: ClipKind.POSTTRANSFER, MotionKind.START: ClipKind.PRETRANSFER,
        MotionKind.STOP: ClipKind.POSTTRANSFER, MotionKind.STEP: ClipKind.DIRECT,
        MotionKind.START_STOP: ClipKind.UNUSED, MotionKind.MOVE: ClipKind.UNUSED}


NAMING = ["bandai", "mixamo", "mixamorig", "character1", "biped", "lower", "none"]
"""The joint namings synth writes (sides: Bandai, Mixamo, Character1_, Biped, lower case; none)."""

try:
    from hypothesis import given, settings
    from hypothesis import strategies as st
except ImportError:  # pragma: no cover
    given = None

if given is not None:
    from conftest import FUZZ

    @settings(max_examples=25 * FUZZ, deadline=None)
    @given(speed=st.floats(0.8, 2.2), turn=st.floats(-170, 170), layout=st.sampled_from(LAYOUTS),
           units=st.sampled_from(UNITS), seed=st.integers(0, 1000))
    def test_moving_turns_measure_within_the_targets(speed, turn, layout, units, seed):
        up, unit_m, unit = units
        s, m = measured(moving_turn(turn, speed), layout=layout, up=up, unit_m=unit_m, noise_m=0.001, seed=seed)
        assert (m.up, m.unit) == (up, unit)
        assert m.distance_m == pytest.approx(s.distance_m, rel=0.02)
        assert m.heading_change_deg == pytest.approx(turn, abs=5.0)
        # A straight one may happen to hold whole gait cycles: then it is a loop. Within the heading's
        # tolerance of the 30-degree rule, either side is right.
        turning, straight = {MotionKind.MOVING_TURN}, {MotionKind.MOVE, MotionKind.LOOP}
        assert m.kind in (turning if abs(turn) >= 35 else straight if abs(turn) < 25 else turning | straight)

    @settings(max_examples=25 * FUZZ, deadline=None)
    @given(speed=st.floats(0.8, 2.2), turn=st.floats(-170, 170), still=st.floats(0.2, 1.0),
           layout=st.sampled_from(LAYOUTS), stopping=st.booleans())
    def test_starts_and_stops_are_told_apart_with_their_turn(speed, turn, still, layout, stopping):
        moving = (Phase(0.6, speed, speed),)
        spec = ClipSpec((Phase(still), Phase(1.2, 0.0, speed, turn), *moving)) if not stopping else \
            ClipSpec((*moving, Phase(1.2, speed, 0.0, turn), Phase(still)))
        s, m = measured(spec, layout=layout)
        assert m.kind is (MotionKind.STOP if stopping else MotionKind.START)
        assert m.heading_change_deg == pytest.approx(turn, abs=5.0)
        assert m.distance_m == pytest.approx(s.distance_m, rel=0.02)

    @settings(max_examples=12 * FUZZ, deadline=None)
    @given(turn=st.floats(-170, 170), names=st.sampled_from(NAMING), layout=st.sampled_from(LAYOUTS),
           units=st.sampled_from(UNITS), rotations=st.booleans(), mirror=st.booleans(),
           posture=st.sampled_from(["stand", "crouch"]), seed=st.integers(0, 1000))
    def test_any_naming_layout_posture_and_channels_measure_alike(turn, names, layout, units, rotations, mirror,
                                                                  posture, seed):
        # The figures do not depend on how the skeleton is named, driven or written, nor on the posture.
        up, unit_m, unit = units
        s, m = measured(moving_turn(turn, 1.2), names=names, layout=layout, up=up, unit_m=unit_m, noise_m=0.001,
                        seed=seed, rotations=rotations, mirror=mirror and names != "none", posture=posture)
        assert (m.up, m.unit) == (up, unit)
        assert m.distance_m == pytest.approx(s.distance_m, rel=0.02)
        assert m.heading_change_deg == pytest.approx(turn, abs=5.0)
        assert m.mirrored == (mirror and names != "none")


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


# -- hostile BVH input ------------------------------------------------------------------------------

@pytest.mark.parametrize("frame_time", ["1e-300", "0", "-0.1", "11", "1e308"])
def test_a_frame_time_that_is_no_clips_is_a_clear_error(tmp_path, frame_time):
    text = synth_bvh(idle(0.5)).text.replace("Frame Time: 0.03333333", f"Frame Time: {frame_time}")
    path = write(tmp_path, text)
    with pytest.raises(BvhError, match=r"clip\.bvh:\d+: Frame Time .* s is not a clip's \(expected 0.0001 to 10 s"):
        load_bvh(path)
    result = run("measure", str(path))
    assert result.exit_code == 2 and "Frame Time" in result.output and "internal error" not in result.output


def test_a_huge_sparse_bvh_is_refused_by_its_size_before_reading(tmp_path):
    path = tmp_path / "huge.bvh"
    with open(path, "wb") as fh:
        fh.truncate(20 * 2**30)  # 20 GB of holes: reading or hashing it would take minutes and memory
    for job in (lambda: load_bvh(path), lambda: measure_cached(str(path))):
        with pytest.raises(BvhError, match="larger than 128 MiB"):
            job()


def test_coordinates_no_body_reaches_are_a_clear_error(tmp_path):
    text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\n" \
           "Frames: 2\nFrame Time: 0.1\n1e300 1e300 1e300\n-1e300 -1e300 -1e300\n"
    path = write(tmp_path, text)
    with pytest.raises(BvhError, match=r"clip\.bvh: joints reach 1e\+300 file units from the origin"):
        measure(path)
    result = run("measure", str(path))
    assert result.exit_code == 2 and "not the motion of a body" in result.output


def test_a_device_as_bvh_is_refused():
    with pytest.raises(BvhError, match="not a regular file"):
        measure_cached("/dev/zero")


# -- CLI: measure -------------------------------------------------------------------------------------

def test_cli_measure_json_fields(tmp_path):
    write(tmp_path, synth_bvh(walk_loop(speed=1.5)).text, "walk.bvh")
    result = run("measure", str(tmp_path), "-f", "json")
    assert result.exit_code == 0, result.output
    (doc,) = json.loads(result.stdout)
    assert {"file", "duration_s", "fps", "frames", "distance_m", "displacement_m", "speed_mps", "heading_change_deg",
            "travel_direction_deg", "end_direction_deg", "space_m", "contacts", "kind", "unit", "up", "layout",
            "root_joint", "confidence", "warnings", "stature_m"} <= set(doc)
    assert (doc["kind"], doc["layout"], doc["unit"]) == ("loop", "ground-root", "cm")
    assert doc["speed_mps"] == pytest.approx(1.5, rel=1e-3)


def test_cli_measure_yaml_is_valid_yaml_with_sources_relative_to_the_set(tmp_path, monkeypatch):
    import yaml

    clips = tmp_path / "sets" / "mocap"
    clips.mkdir(parents=True)
    for name in ("no", "walk: 1 #x", "1st"):  # a YAML 1.1 boolean, YAML syntax, a leading digit
        write(clips, synth_bvh(walk_loop()).text, f"{name}.bvh")
    monkeypatch.chdir(tmp_path)
    result = run("measure", str(clips), "-f", "yaml", "--relative-to", str(tmp_path / "sets"))
    assert result.exit_code == 0, result.output
    doc = yaml.safe_load(result.stdout)
    assert list(doc["clips"]) == ["_1st", "no", "walk__1__x"]
    assert {c["source"] for c in doc["clips"].values()} == {"mocap/1st.bvh", "mocap/no.bvh", "mocap/walk: 1 #x.bvh"}
    default = yaml.safe_load(run("measure", str(clips / "no.bvh"), "-f", "yaml").stdout)
    assert default["clips"]["no"]["source"] == "sets/mocap/no.bvh"  # the current folder
    # Pasted into a set in sets/, the sources resolve (no M002).
    entry = yaml.safe_dump({"walk_loop": doc["clips"]["no"]}, default_flow_style=True).strip()[1:-1]
    text = edit(BASE, ("  walk_loop: {duration: 2.3, loop: true}", f"  {entry}"))
    (tmp_path / "sets" / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    assert [f.rule for f in validate_file(tmp_path / "sets" / "set.yaml").findings if f.rule.startswith("M")] == []


def test_cli_measure_text_and_plot(tmp_path):
    path = write(tmp_path, synth_bvh(stop(), layout="static-root").text, "stop.bvh")
    result = run("measure", str(path), "--plot", str(tmp_path / "m.svg"))
    assert result.exit_code == 0, result.output
    assert "stop.bvh: stop, " in result.stdout and "root motion on Hips (hips)" in result.stdout
    assert (tmp_path / "m.svg").read_bytes().startswith(b"<?xml")


def test_cli_measure_options_are_checked(tmp_path):
    path = write(tmp_path, synth_bvh(walk_loop()).text)
    for args, message in ((["--unit-scale", "nan"], "must be a finite number above 0"),
                          (["--unit-scale", "-1"], "must be a finite number above 0"),
                          (["--up", "w"], "must be one of x, y, z, -x, -y, -z"),
                          (["--root", "Tail"], "no joint named 'Tail'")):
        result = run("measure", str(path), *args)
        assert result.exit_code == 2 and message in result.output, (args, result.output)


def test_cli_measure_errors(tmp_path):
    assert run("measure", str(tmp_path / "none.bvh")).exit_code == 2
    bad = write(tmp_path, "HIERARCHY\nROOT A\n", "bad.bvh")
    result = run("measure", str(bad))
    assert result.exit_code == 2 and "bad.bvh" in result.output


# -- scaffold -------------------------------------------------------------------------------------------

FULL = {"walk_loop": walk_loop(), "walk_start_f": start(), "walk_start_l90": start(turn_deg=90),
        "walk_start_r90": start(turn_deg=-90), "walk_start_180": start(turn_deg=180), "walk_stop_l": stop(),
        "turn_l45": turn_in_place(45), "turn_r45": turn_in_place(-45), "turn_l90": turn_in_place(90),
        "turn_r90": turn_in_place(-90), "turn_180": turn_in_place(180), "walk_turn_l90": moving_turn(90),
        "walk_turn_r90": moving_turn(-90), "walk_turn_180": moving_turn(180), "step_f": step(0.5),
        "stand_idle": idle()}


def clip_folder(root: Path, specs: dict[str, ClipSpec], **kw) -> Path:  # type: ignore[no-untyped-def]
    folder = root / "clips"
    folder.mkdir()
    for name, spec in specs.items():
        write(folder, synth_bvh(spec, **kw).text, f"{name}.bvh")
    return folder


def test_scaffold_places_every_generated_clip_and_the_set_validates(tmp_path):
    from dataclasses import replace

    import yaml

    specs = {**FULL, "walk_stop_r": replace(stop(), start_phase=0.5)}
    folder = clip_folder(tmp_path, specs, layout="static-root", up="z", unit_m=0.0254)
    result = run("scaffold", str(folder), "-o", str(tmp_path / "set.yaml"))
    assert result.exit_code == 0, result.output
    doc = yaml.safe_load((tmp_path / "set.yaml").read_text())
    stand = doc["stances"]["stand"]
    assert stand["idle"] == ["stand_idle"]
    assert {(s["clip"], s["direction"], s["exit_foot"] in ("left", "right")) for s in stand["pretransfer"]} == {
        ("walk_start_f", 0, True), ("walk_start_l90", 90, True), ("walk_start_r90", -90, True),
        ("walk_start_180", 180, True)}
    walk = doc["transfers"]["walk"]
    assert walk["loop"] == ["walk_loop"] and walk["speed"] == pytest.approx(1.3, rel=0.01)
    assert walk["cycle"]["length"] == pytest.approx(doc["clips"]["walk_loop"]["duration"] / 2, abs=1e-3)
    posts = {p["clip"]: p for p in walk["posttransfer"]}
    assert (posts["walk_stop_l"]["entry_foot"], posts["walk_stop_r"]["entry_foot"]) == ("left", "right")
    assert (posts["walk_turn_l90"]["turn"], posts["walk_turn_r90"]["turn"], posts["walk_turn_180"]["turn"]) == \
        (90, -90, 180)
    assert posts["walk_turn_l90"]["to"] == {"transfer": "walk"}
    assert sorted(stand["failsafe"]["turn"]) == ["turn_180", "turn_l45", "turn_l90", "turn_r45", "turn_r90"]
    assert stand["failsafe"]["step"] == ["step_f"]
    assert doc["clips"]["walk_loop"]["source"] == "clips/walk_loop.bvh" and doc["clips"]["walk_loop"]["loop"]
    checked = run("validate", str(tmp_path / "set.yaml"))
    assert checked.exit_code == 0 and "0 error(s), 0 warning(s)" in checked.stdout, checked.stdout


def test_scaffold_findings_say_what_is_missing(tmp_path):
    specs = {k: v for k, v in FULL.items() if k not in ("turn_l45", "turn_r45", "walk_turn_180")}
    folder = clip_folder(tmp_path, specs)
    draft = scaffold(folder, tmp_path / "set.yaml")
    assert sorted({(f.rule, f.severity.value) for f in draft.findings if f.severity.value != "info"}) == [
        ("C002", "warning"), ("C003", "warning"), ("F001", "error")]
    c003 = next(f for f in draft.findings if f.rule == "C003")
    assert "no stop entered on the right foot" in c003.message
    assert draft.notes == [] and draft.roles["walk_stop_l"] is ClipKind.POSTTRANSFER


def test_scaffold_notes_clips_it_cannot_place(tmp_path):
    folder = clip_folder(tmp_path, {"walk_start": start(), "long_walk": ClipSpec((Phase(2.0, 1.3, 1.3),
                                                                                 Phase(1.0, 1.3, 2.0)))})
    draft = scaffold(folder, tmp_path / "set.yaml")
    assert [(n.severity.value, n.message) for n in draft.notes] == [
        ("error", "no idle clip: stance 'stand' needs one under idle: (a clip that stands still and turns less than "
                  "20 degrees)"),
        ("error", "start 'walk_start' not placed: no loop clip of stance 'stand' to be its transfer"),
        ("warning", "clip 'long_walk' is a move: no place in a set by itself (cut it into a start, a loop and a stop)")]
    assert draft.roles == {"long_walk": ClipKind.UNUSED, "walk_start": ClipKind.UNUSED}
    # The schema error for the missing idle does not hide the rest of what is missing.
    assert sorted(f.rule for f in draft.findings) == ["F001", "F002", "G005", "R005", "R005", "S001"]
    assert not any("_missing_idle" in f.message for f in draft.findings)
    result = run("scaffold", str(folder), "-o", str(tmp_path / "set.yaml"))
    assert result.exit_code == 1 and "error scaffold: no idle clip" in result.stdout
    assert f"wrote {tmp_path / 'set.yaml'}: 0 of 2 clips placed" in result.stderr


def test_scaffold_never_replaces_a_file_without_force(tmp_path):
    folder = clip_folder(tmp_path, {"stand_idle": idle()})
    out = tmp_path / "set.yaml"
    out.write_text("mine\n")
    result = run("scaffold", str(folder), "-o", str(out))
    assert result.exit_code == 2 and "exists; give --force" in result.output and out.read_text() == "mine\n"
    assert run("scaffold", str(folder), "-o", str(out), "--force").exit_code in (0, 1)
    assert out.read_text().startswith("# Draft animation set")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clips", "set.yaml"]  # no temporary file left


def test_scaffold_refuses_to_write_over_one_of_its_clips(tmp_path):
    folder = clip_folder(tmp_path, {"stand_idle": idle()})
    before = (folder / "stand_idle.bvh").read_bytes()
    result = run("scaffold", str(folder), "-o", str(folder / "stand_idle.bvh"), "--force")
    assert result.exit_code == 2 and "is one of the clips to measure" in result.output
    assert (folder / "stand_idle.bvh").read_bytes() == before


def test_scaffold_of_an_empty_or_missing_folder_is_a_usage_error(tmp_path):
    assert run("scaffold", str(tmp_path / "nope"), "-o", str(tmp_path / "s.yaml")).exit_code == 2
    result = run("scaffold", str(tmp_path), "-o", str(tmp_path / "s.yaml"))
    assert result.exit_code == 2 and "no .bvh files found" in result.output
    assert not (tmp_path / "s.yaml").exists()


if given is not None:
    _TEXTS: dict[str, str] = {}

    @settings(max_examples=8 * FUZZ, deadline=None)
    @given(chosen=st.sets(st.sampled_from(sorted(FULL)), min_size=1))
    def test_any_folder_scaffolds_to_a_set_with_every_clip_once(chosen):
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp) / "clips"
            folder.mkdir()
            for name in chosen:
                text = _TEXTS.setdefault(name, synth_bvh(FULL[name]).text)
                (folder / f"{name}.bvh").write_text(text)
            draft = scaffold(folder, Path(tmp) / "set.yaml")
        rules = {f.rule for f in draft.findings}
        # Never a set the loader or the reference checks reject: only missing things are reported.
        assert not rules & {"Y001", "R001", "R002", "R003", "R004", "P002", "M001", "M002", "M003"}, rules
        assert ("S001" in rules) == ("stand_idle" not in chosen)
        assert set(draft.roles) == chosen
        placed = {c for c, role in draft.roles.items() if role is not ClipKind.UNUSED}
        if "walk_loop" not in chosen:
            assert not placed & {c for c in chosen if c.startswith("walk_")}


def test_clips_are_grouped_into_stances_by_their_names(tmp_path):
    from dataclasses import replace

    specs = {**FULL, "walk_stop_r": replace(stop(), start_phase=0.5)}
    crouched = {f"crouch_{k}": v for k, v in specs.items()}
    folder = clip_folder(tmp_path, {**specs, **crouched, "stand_to_crouch": step(0.2),
                                    "crouch_to_stand": step(0.2)})
    draft = scaffold(folder, tmp_path / "set.yaml")
    import yaml

    doc = yaml.safe_load(draft.text)
    assert doc["default_stance"] == "stand" and sorted(doc["stances"]) == ["crouch", "stand"]
    assert doc["stances"]["stand"]["changes"] == [{"clip": "stand_to_crouch", "to": "crouch", "space": 0.2}]
    assert doc["stances"]["crouch"]["changes"] == [{"clip": "crouch_to_stand", "to": "stand", "space": 0.2}]
    assert doc["stances"]["crouch"]["idle"] == ["crouch_stand_idle"]
    assert doc["transfers"]["crouch_walk"]["stance"] == "crouch"
    assert doc["transfers"]["crouch_walk"]["loop"] == ["crouch_walk_loop"]
    posts = doc["transfers"]["crouch_walk"]["posttransfer"]
    assert {p["clip"]: p["to"] for p in posts}["crouch_walk_stop_l"] == {"stance": "crouch"}
    assert draft.roles["stand_to_crouch"] is ClipKind.STANCE
    assert [f.rule for f in draft.findings if f.severity.value != "info"] == []


def test_clip_names_are_valid_and_unique():
    assert clip_names([Path("a b.bvh"), Path("a_b.bvh"), Path("9x.bvh"), Path("ü.bvh")]) == \
        ["a_b", "a_b_2", "_9x", "_"]


def test_a_loop_cycle_is_read_from_its_contacts():
    _, m = measured(walk_loop(cycles=2))
    doc, roles, notes = build([("walk_loop", m)], Path("set.yaml"))
    cyc = doc["transfers"]["walk"]["cycle"]
    assert cyc["length"] == pytest.approx(m.duration_s / 2, abs=1e-4)
    left, right = cyc["left"], cyc["right"]
    assert left[0] == pytest.approx(0.0, abs=0.04) and right[0] == pytest.approx(0.5, abs=0.04)
    duty = (left[1] - left[0]) % 1.0
    assert duty == pytest.approx(0.6, abs=0.06)
    assert roles == {"walk_loop": ClipKind.LOOP}


# -- the validator's link ---------------------------------------------------------------------------

def with_source(text: str, clip: str, source: str) -> str:
    return edit(text, (f"  {clip}: {{duration: ", f"  {clip}: {{source: {source}, duration: "))


def test_hand_speed_far_from_the_measured_loop_is_reported_at_the_speed_line(tmp_path):
    write(tmp_path, synth_bvh(walk_loop(speed=1.5)).text, "walk.bvh")  # 1.5 m/s
    text = with_source(edit(BASE, ("    speed: 1.3", "    speed: 3.0")), "walk_loop", "walk.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    findings = [f for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M001"]
    assert [(f.line, f.severity.value) for f in findings] == [(text.splitlines().index("    speed: 3.0") + 1,
                                                                "warning")]
    assert "measures 1.50 m/s" in findings[0].message


def test_hand_speed_close_to_the_measurement_passes(tmp_path):
    write(tmp_path, synth_bvh(walk_loop(speed=1.5)).text, "walk.bvh")
    text = with_source(BASE, "walk_loop", "walk.bvh")  # 1.3 vs 1.5: within 25 %
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    assert [f for f in validate_file(tmp_path / "set.yaml").findings if f.rule.startswith("M")] == []


def test_hand_space_and_turn_are_checked(tmp_path):
    write(tmp_path, synth_bvh(turn_in_place(90.0)).text, "turn.bvh")
    text = with_source(BASE, "turn_l45", "turn.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    found = [f.message for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M001"]
    assert any(re.search(r"turns \+45 deg but its source turns \+9\d\.\d deg", m) for m in found), found


def test_a_half_turn_matches_round_the_circle(tmp_path):
    write(tmp_path, synth_bvh(turn_in_place(-179.0)).text, "turn.bvh")  # measured about -179: hand 180 agrees
    text = with_source(BASE, "turn_180", "turn.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    found = [f.message for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M001"]
    assert not any("turns +180 deg" in m for m in found), found


def test_a_source_measured_with_doubts_is_reported_at_its_line(tmp_path):
    write(tmp_path, synth_bvh(walk_loop(), unit_m=0.2).text, "walk.bvh")  # no known unit fits
    text = with_source(BASE, "walk_loop", "walk.bvh")
    (tmp_path / "set.yaml").write_text(text)
    from toolkit.validate import validate_file

    found = [f for f in validate_file(tmp_path / "set.yaml").findings if f.rule == "M004"]
    assert [(f.line, f.severity.value) for f in found] == [(line_of(text, "walk_loop: {source:"), "warning")]
    assert "no known unit gives a human stature" in found[0].message and "may be off" in found[0].message


def test_missing_and_outside_sources(tmp_path):
    from toolkit.validate import validate_file

    (tmp_path / "sets").mkdir()
    write(tmp_path, synth_bvh(walk_loop()).text, "walk.bvh")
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

    write(tmp_path, synth_bvh(walk_loop()).text, "walk.bvh")  # constant speed: the measured curve is a ramp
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


# -- second wave (review of issue 19): each test failed before its fix --------------------------------------


def test_a_clip_shorter_than_the_smoothing_window_is_measured():
    s, m = measured(ClipSpec((Phase(0.05, 1.3, 1.3),)), fps=120.0)  # 7 frames, smoothing over 12
    assert m.frames == 7 and len(m.speed_profile) == 7
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.02)


def test_scaffold_of_a_folder_with_a_short_clip_writes_the_set(tmp_path):
    folder = clip_folder(tmp_path, {"idle": idle(), "blip": ClipSpec((Phase(0.05, 1.3, 1.3),))}, fps=120.0)
    result = run("scaffold", str(folder), "-o", str(tmp_path / "set.yaml"))
    assert result.exit_code in (0, 1) and (tmp_path / "set.yaml").is_file(), result.output


@pytest.mark.parametrize("names", NAMING)
@pytest.mark.parametrize("layout", LAYOUTS)
def test_the_skeleton_is_read_from_its_structure_in_any_naming(names, layout):
    # Biped (Bip01 L Thigh), Character1_LeftFoot, l_foot and names that say nothing of sides.
    s, m = measured(moving_turn(90, speed=1.3), names=names, layout=layout, up="y", unit_m=0.01)
    assert (m.up, m.unit, m.kind, m.warnings) == ("y", "cm", MotionKind.MOVING_TURN, [])
    assert m.heading_change_deg == pytest.approx(90, abs=1.0)
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.01)
    assert m.entry_foot is not None and m.contacts["left"] and m.contacts["right"]


@pytest.mark.parametrize("names", NAMING)
def test_left_and_right_are_told_apart_in_any_naming(names):
    from dataclasses import replace

    _, left = measured(stop(), names=names)
    _, right = measured(replace(stop(), start_phase=0.5), names=names)
    assert (left.entry_foot, right.entry_foot) == ("left", "right")


def test_a_biped_walk_on_a_ground_root_is_not_an_idle():
    s, m = measured(walk_loop(cycles=5), names="biped", layout="static-root", up="y", unit_m=0.01)
    assert (m.up, m.unit, m.kind, m.root_joint) == ("y", "cm", MotionKind.LOOP, "Bip01 Pelvis")
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.01)


@pytest.mark.parametrize("posture", ["crouch", "prone"])
@pytest.mark.parametrize("up", ["y", "z"])
@pytest.mark.parametrize("name, spec, kind", [("loop", walk_loop(speed=0.8), MotionKind.LOOP),
                                              ("idle", idle(), MotionKind.IDLE),
                                              ("stop", stop(0.8), MotionKind.STOP),
                                              ("start", start(0.8, turn_deg=90), MotionKind.START)])
def test_crouched_and_prone_clips_read_their_unit_from_the_bones(posture, up, name, spec, kind):
    # Heights say nothing of the unit of a crouched or lying body; its bones' lengths do.
    s, m = measured(spec, posture=posture, up=up, unit_m=0.01, fps=60.0, noise_m=0.001)
    assert (m.up, m.unit, m.kind) == (up, "cm", kind)
    assert m.stature_m == pytest.approx(1.96, abs=0.05)  # the generated body's bones
    if s.distance_m > 0:
        assert m.distance_m == pytest.approx(s.distance_m, rel=0.02)
    assert m.heading_change_deg == pytest.approx(s.heading_change_deg, abs=2.0)
    # A standing body is read as upright with confidence; a lying one says its up axis is a guess.
    assert (m.confidence["up"] >= 0.75) == (posture == "crouch")


@pytest.mark.parametrize("fps, noise", [(120.0, 0.002), (240.0, 0.002), (30.0, 0.001)])
@pytest.mark.parametrize("layout", ["hips-root", "static-root"])
def test_a_loop_with_mocap_jitter_is_a_loop(fps, noise, layout):
    # Single-frame velocities read 4 (120 fps, 2 mm) and 1 (240 fps) of 10 such loops as loops.
    kinds = {measured(walk_loop(), fps=fps, noise_m=noise, seed=seed, layout=layout)[1].kind for seed in range(6)}
    assert kinds == {MotionKind.LOOP}


def test_a_clip_that_speeds_up_is_not_a_loop():
    _, m = measured(ClipSpec((Phase(2.0, 1.3, 1.3), Phase(1.0, 1.3, 2.0))))
    assert not m.loop and m.kind is MotionKind.MOVE


@pytest.mark.parametrize("fps", [30.0, 60.0, 100.0, 240.0])
def test_generated_feet_stay_within_a_legs_reach_and_a_perfect_loop_is_a_loop(fps):
    s = synth_bvh(walk_loop(), fps=fps)
    motion = parse_bvh(s.text)
    P = motion.world_positions() * 0.01
    hips = P[:, motion.index("Hips")]
    for foot in ("Foot_L", "Foot_R"):
        apart = P[:, motion.index(foot)] - hips
        assert np.linalg.norm(apart[:, [0, 2]], axis=1).max() < 0.5  # was 1.0-1.3 m after the last plant
    assert measure_motion(motion).kind is MotionKind.LOOP


@pytest.mark.parametrize("spec", [walk_loop(), start(turn_deg=60), moving_turn(90), stop()],
                         ids=["loop", "start", "moving-turn", "stop"])
@pytest.mark.parametrize("up", ["y", "z"])
def test_rotation_driven_clips_place_every_joint_as_the_position_driven_ones(spec, up):
    flat = parse_bvh(synth_bvh(spec, up=up, fps=60.0).text)
    turned = parse_bvh(synth_bvh(spec, up=up, fps=60.0, rotations=True).text)
    rotating = [j.name for j in turned.joints if any(c.endswith("rotation") for c in j.channels)]
    assert len(rotating) == 15 and turned.frames > 60
    assert np.abs(turned.data[:, turned.channel_index[turned.index("Hips")]]).max() > 1.0  # rotates for real
    assert np.abs(turned.world_positions() - flat.world_positions()).max() < 1e-3  # cm, every joint, every frame
    a, b = measure_motion(flat), measure_motion(turned)
    assert (a.kind, a.distance_m, a.heading_change_deg, a.contacts) == (b.kind, b.distance_m, b.heading_change_deg,
                                                                        b.contacts)


def test_a_mirrored_file_is_measured_mirrored_back_with_a_warning():
    _, plain = measured(start(turn_deg=60))
    _, mirrored = measured(start(turn_deg=60), mirror=True)
    assert mirrored.heading_change_deg == pytest.approx(plain.heading_change_deg, abs=0.5)
    assert mirrored.travel_direction_deg == pytest.approx(plain.travel_direction_deg, abs=0.5)
    assert mirrored.end_direction_deg == pytest.approx(plain.end_direction_deg, abs=0.5)
    assert plain.warnings == [] and any("mirrored" in w for w in mirrored.warnings)


def test_ground_axes_are_right_handed_with_up_out_of_the_ground():
    from toolkit.mocap.measure import UP_AXES, ground_axes

    for up in UP_AXES:
        a, b, k, sign = ground_axes(up)
        e = np.eye(3)
        assert np.allclose(np.cross(e[a], e[b]), sign * e[k]), up


def test_an_upside_down_file_is_measured_with_a_negative_up_axis(tmp_path):
    s = synth_bvh(walk_loop(), up="z")
    flipped = flip_axes(s.text, [1, 2])  # y and z negated: a proper rotation, z down
    m = measure(write(tmp_path, flipped))
    assert (m.up, m.unit, m.kind) == ("-z", "cm", MotionKind.LOOP)
    assert m.distance_m == pytest.approx(s.distance_m, rel=0.01) and m.stature_m > 0
    given = measure(write(tmp_path, flipped), up="-z")
    assert (given.distance_m, given.confidence["up"]) == (m.distance_m, 1.0)
    result = run("measure", str(tmp_path / "clip.bvh"), "--up", "-z")
    assert result.exit_code == 0 and "-z up" in result.output


def flip_axes(text: str, axes: list[int]) -> str:
    """Negate file axes in a position-channel BVH (every OFFSET and every position channel)."""
    motion = parse_bvh(text)
    out, in_motion = [], False
    cols = [c for j, joint in enumerate(motion.joints) for name, c in zip(joint.channels, motion.channel_index[j],
                                                                           strict=True)
            if name.endswith("position") and "XYZ".index(name[0]) in axes]
    for line in text.splitlines():
        words = line.split()
        if words and words[0] == "OFFSET":
            v = [float(x) for x in words[1:4]]
            for a in axes:
                v[a] = -v[a] + 0.0
            line = line[: len(line) - len(line.lstrip())] + "OFFSET " + " ".join(f"{x:.6f}" for x in v)
        elif line == "MOTION":
            in_motion = True
        elif in_motion and words and not line.startswith("Frame"):
            vals = np.array([float(x) for x in words])
            vals[cols] *= -1.0
            line = " ".join(f"{x:.6f}" for x in vals)
        out.append(line)
    return "\n".join(out) + "\n"


def test_a_lying_clip_read_wrong_is_corrected_in_the_set(tmp_path):
    # A still body lying face down: its up is a guess (M004). Saying up: in the clip's entry settles it.
    write(tmp_path, synth_bvh(idle(), posture="prone", up="z").text, "walk.bvh")
    text = with_source(BASE, "walk_loop", "walk.bvh")
    from toolkit.validate import validate_text

    (tmp_path / "set.yaml").write_text(text)
    before = [f.rule for f in validate_text(text, str(tmp_path / "set.yaml")).findings if f.rule.startswith("M")]
    assert "M004" in before
    fixed = edit(text, ("walk_loop: {source: walk.bvh, ", "walk_loop: {source: walk.bvh, up: z, unit_scale: 0.01, "))
    after = [f.rule for f in validate_text(fixed, str(tmp_path / "set.yaml")).findings if f.rule.startswith("M")]
    assert "M004" not in after
    bad_root = edit(text, ("walk_loop: {source: walk.bvh, ", "walk_loop: {source: walk.bvh, root: Tail, "))
    found = [f for f in validate_text(bad_root, str(tmp_path / "set.yaml")).findings if f.rule == "M002"]
    assert len(found) == 1 and "no joint named 'Tail'" in found[0].message


def test_the_override_keys_are_checked_by_the_schema(tmp_path):
    from toolkit.validate import validate_text

    text = edit(with_source(BASE, "walk_loop", "walk.bvh"), ("walk_loop: {source: walk.bvh, ",
                                                             "walk_loop: {source: walk.bvh, up: w, "))
    assert "S001" in {f.rule for f in validate_text(text, str(tmp_path / "set.yaml")).findings}


def test_scaffold_writes_the_axis_and_unit_it_is_given(tmp_path):
    import yaml

    folder = clip_folder(tmp_path, {"idle": idle(), "walk_loop": walk_loop()}, up="z", unit_m=0.0254)
    result = run("scaffold", str(folder), "-o", str(tmp_path / "set.yaml"), "--up", "z", "--unit-scale", "0.0254")
    assert result.exit_code == 1 and "M004" not in result.output, result.output  # errors: no stop, no fail-safes
    doc = yaml.safe_load((tmp_path / "set.yaml").read_text())
    assert {name: (c["up"], c["unit_scale"]) for name, c in doc["clips"].items()} == {
        "idle": ("z", 0.0254), "walk_loop": ("z", 0.0254)}
    assert run("scaffold", str(folder), "-o", str(tmp_path / "b.yaml"), "--up", "w").exit_code == 2


def test_an_unreadable_clip_is_left_out_with_a_note(tmp_path):
    folder = clip_folder(tmp_path, {"idle": idle(), "walk_loop": walk_loop()})
    good = (folder / "walk_loop.bvh").read_text()
    (folder / "broken.bvh").write_text(good[: len(good) // 2])
    draft = scaffold(folder, tmp_path / "set.yaml")
    assert set(draft.roles) == {"idle", "walk_loop"}
    assert [(n.severity.value, n.clip) for n in draft.notes] == [("error", "broken")]
    assert "cut short" in draft.notes[0].message
    result = run("scaffold", str(folder), "-o", str(tmp_path / "set.yaml"))
    assert result.exit_code == 1 and (tmp_path / "set.yaml").is_file()
    result = run("measure", str(folder), "-f", "json")
    assert result.exit_code == 1 and "broken.bvh" in result.stderr
    assert [Path(r["file"]).name for r in json.loads(result.stdout)] == ["idle.bvh", "walk_loop.bvh"]


def test_a_set_outside_its_clips_folder_gets_one_note_not_an_error_per_clip(tmp_path):
    folder = clip_folder(tmp_path, {"idle": idle(), "walk_loop": walk_loop(), "walk_stop": stop()})
    draft = scaffold(folder, tmp_path / "elsewhere" / "set.yaml")
    assert [f.rule for f in draft.findings if f.rule == "M003"] == []
    assert draft.notes[0].severity.value == "error" and "not in or above" in draft.notes[0].message
    inside = scaffold(folder, tmp_path / "set.yaml")
    assert not any("not in or above" in n.message for n in inside.notes)


def test_measure_yaml_entries_carry_the_overrides_given(tmp_path):
    import yaml

    path = write(tmp_path, synth_bvh(walk_loop(), up="z").text, "walk.bvh")
    result = run("measure", str(path), "-f", "yaml", "--up", "z", "--unit-scale", "0.01", "--relative-to",
                 str(tmp_path))
    assert result.exit_code == 0
    assert yaml.safe_load(result.stdout)["clips"]["walk"] == {"duration": 2.2333, "loop": True, "source": "walk.bvh",
                                                              "up": "z", "unit_scale": 0.01}


def test_measure_text_never_says_minus_zero(tmp_path):
    path = write(tmp_path, synth_bvh(walk_loop(), noise_m=0.001, seed=3).text)
    result = run("measure", str(path))
    import re

    assert result.exit_code == 0 and "heading change +" in result.stdout
    assert not re.search(r"(^|[\s(])-0\.0+(?![0-9])", result.stdout), result.stdout
