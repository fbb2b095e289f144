"""The reactive controller (toolkit.runtime.reactive): an engine-style state machine, no plan."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from toolkit.compile.compiler import compile_file
from toolkit.runtime.reactive import ReactiveController, ReactiveOptions


@pytest.fixture(scope="module")
def soldier():  # type: ignore[no-untyped-def]
    return compile_file("animsets/soldier.yaml").tables


@pytest.fixture(scope="module")
def sentry():  # type: ignore[no-untyped-def]
    return compile_file("animsets/sentry.yaml").tables


def test_long_straight_runs_and_stops_within_a_frame_of_its_stop_space(soldier) -> None:  # type: ignore[no-untyped-def]
    run = ReactiveController(soldier).play([(0.0, 0.0), (10.0, 0.0)])
    assert run.clips[0] == "stand_start_run_f" and run.clips[-1] in ("run_stop_l", "run_stop_r")
    assert run.arrival_error_m <= 3.5 / 60 + 1e-9
    assert run.stops_where_path_goes_on == 0 and run.failsafe_segments == 0


def test_a_right_angle_corner_is_taken_with_the_ninety_degree_turning_clip(soldier) -> None:  # type: ignore[no-untyped-def]
    run = ReactiveController(soldier).play([(0.0, 0.0), (8.0, 0.0), (8.0, 8.0)])
    assert run.clips == ["stand_start_run_f", "run_turn_l90", run.clips[-1]]
    assert run.warp_deg == pytest.approx(0.0, abs=1e-9) and run.corners == 1


def test_a_corner_no_turning_clip_covers_is_a_stop_where_the_path_goes_on() -> None:
    """The thin set (examples/poor) turns only 90/180 while walking: a 45-degree corner is a stop,
    a turn in place and a new start."""
    thin = compile_file("examples/poor/shuffler.yaml").tables
    h = math.radians(45)
    run = ReactiveController(thin).play([(0.0, 0.0), (8.0, 0.0), (8.0 + 8 * math.cos(h), 8 * math.sin(h))])
    assert run.clips == ["civ_start_walk_f", "civ_walk_stop_l", "civ_turn_l45", "civ_start_walk_f", "civ_walk_stop_l"]
    assert run.stops_where_path_goes_on == 1 and run.turns_in_place == 1


def test_a_short_move_is_a_step_not_a_start(soldier) -> None:  # type: ignore[no-untyped-def]
    run = ReactiveController(soldier).play([(0.0, 0.0), (1.2, 0.0)])
    assert run.clips == ["stand_two_steps_f"] and run.arrival_error_m == pytest.approx(0.0, abs=1e-9)


def test_waiting_for_the_entry_foot_trades_a_wrong_foot_entry_for_an_overshoot(soldier) -> None:  # type: ignore[no-untyped-def]
    pts = [(0.0, 0.0), (8.0, 0.0)]
    eager = ReactiveController(soldier, ReactiveOptions(max_foot_wait_m=0.0)).play(pts)
    patient = ReactiveController(soldier).play(pts)
    assert (eager.wrong_foot_entries, patient.wrong_foot_entries) == (1, 0)
    assert eager.arrival_error_m == pytest.approx(0.0417, abs=1e-3)
    assert patient.arrival_error_m == pytest.approx(0.275, abs=1e-3)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.25, 25.0))
def test_every_straight_distance_arrives_or_reports_its_miss(soldier, d: float) -> None:  # type: ignore[no-untyped-def]
    """Whatever the distance, the run ends standing with an arrival error no larger than its warp."""
    run = ReactiveController(soldier).play([(0.0, 0.0), (d, 0.0)])
    assert run.clips and 0.0 <= run.arrival_error_m <= run.warp_m + 1e-9
    assert run.segments == 1 and run.corners == 0


def test_turned_away_it_turns_in_place_to_the_start_that_then_fits(soldier) -> None:  # type: ignore[no-untyped-def]
    """The civilian has starts at 0, +-90 and 180: facing 135 degrees away from a 6 m path it turns
    45 degrees in place, then starts backward, as an engine's turn-to-start rule would."""
    civilian = compile_file("animsets/civilian.yaml").tables
    run = ReactiveController(civilian).play([(0.0, 0.0), (6.0, 0.0)], facing=135.0)
    assert run.clips[:2] == ["civ_turn_l45", "civ_start_walk_b180"]
    assert run.turns_in_place == 1 and run.failsafe_segments == 0 and run.warp_deg == pytest.approx(0.0, abs=1e-9)
