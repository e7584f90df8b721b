"""MOVE_CAMERA's demonstration: arrow key presses in a t,key CSV, the direction they add up to,
a scripted person pressing them, and the pan/tilt that looks at a point."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from repertoire.demonstration.keypresses import (
    PAN_RANGE,
    TILT_RANGE,
    KeyPress,
    camera_angles,
    pan_tilt_towards,
    point_camera,
    read_key_presses,
    write_key_presses,
)
from repertoire.errors import DemonstrationError, ParameterError

STEP = math.radians(2.0)


def presses(*keys: str, gap: float = 0.25) -> list[KeyPress]:
    return [KeyPress(round(0.5 + gap * k, 3), key) for k, key in enumerate(keys)]


# -- the file ------------------------------------------------------------------------------------


def test_presses_round_trip_through_a_csv_with_a_t_key_header(tmp_path):
    shown = [KeyPress(0.5, "left"), KeyPress(0.7351, "up"), KeyPress(4.0 / 3.0, "down")]
    path = write_key_presses(tmp_path / "look.csv", shown)
    assert path.read_text().splitlines()[0] == "t,key"
    assert read_key_presses(path) == shown  # times come back exactly
    assert [p.name for p in tmp_path.iterdir()] == ["look.csv"]  # no temporary file left


def test_a_file_written_by_hand_reads_with_spaces_crlf_and_blank_lines(tmp_path):
    path = tmp_path / "hand.csv"
    path.write_bytes(b"\xef\xbb\xbft, key\r\n0.4, right\r\n\r\n0.65,right\r\n")
    assert read_key_presses(path) == [KeyPress(0.4, "right"), KeyPress(0.65, "right")]


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("", "is empty"),
        ("\n\n", "is empty"),
        ("t,key\n", "holds no key presses"),
        ("time,key\n0.5,left\n", "the first line must be t,key"),
        ("0.5,left\n", "the first line must be t,key"),
        ("t,key\n0.5,space\n", "unknown key 'space'"),
        ("t,key\n0.5,Left\n", "unknown key 'Left'"),
        ("t,key\n0.5,left\n0.5,up\n", "times must increase"),
        ("t,key\n0.5,left\n0.4,up\n", "times must increase"),
        ("t,key\nnan,left\n", "not a finite number"),
        ("t,key\ninf,left\n", "not a finite number"),
        ("t,key\n-0.1,left\n", "not a finite number"),
        ("t,key\nsoon,left\n", "not a finite number"),
        ("t,key\n0.5,left,extra\n", "has 3 fields"),
    ],
)
def test_a_bad_file_fails_with_one_line_naming_the_problem(tmp_path, text, says):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(DemonstrationError, match=says) as info:
        read_key_presses(path)
    message = str(info.value)
    assert "\n" not in message and "bad.csv" in message


def test_a_missing_file_says_to_record_the_presses_first(tmp_path):
    with pytest.raises(DemonstrationError, match="does not exist; record") as info:
        read_key_presses(tmp_path / "none.csv")
    assert "\n" not in str(info.value)
    with pytest.raises(DemonstrationError, match="cannot read"):
        read_key_presses(tmp_path)  # a folder


@pytest.mark.parametrize(
    ("bad", "says"),
    [
        ([], "no key presses"),
        ([KeyPress(0.5, "jump")], "unknown key"),
        ([KeyPress(0.5, "up"), KeyPress(0.2, "up")], "times must increase"),
        ([KeyPress(math.inf, "up")], "not a finite number"),
    ],
)
def test_writing_bad_presses_fails_and_leaves_no_file(tmp_path, bad, says):
    with pytest.raises(ParameterError, match=says) as info:
        write_key_presses(tmp_path / "out.csv", bad)
    assert "\n" not in str(info.value)
    assert not (tmp_path / "out.csv").exists()


# -- the direction the presses add up to -----------------------------------------------------------


def test_left_pans_positive_up_tilts_positive_one_step_a_press():
    assert camera_angles(presses("left", "left", "up")) == pytest.approx((2 * STEP, STEP))
    assert camera_angles(presses("right", "down", "down")) == pytest.approx((-STEP, -2 * STEP))
    assert camera_angles(presses("left", "right", "up", "down")) == pytest.approx((0.0, 0.0))
    pan, tilt = camera_angles(presses("left"), step_deg=5.0, start=(0.1, -0.2))
    assert (pan, tilt) == pytest.approx((0.1 + math.radians(5.0), -0.2))


def test_the_head_stops_at_its_limits_press_by_press():
    ranges = {"pan_range": (-0.1, 0.1), "tilt_range": (-0.05, 0.3)}
    many_left = presses(*["left"] * 20)
    assert camera_angles(many_left, **ranges) == pytest.approx((0.1, 0.0))
    back = presses(*["left"] * 20, "right")  # one press back from the limit moves at once
    assert camera_angles(back, **ranges)[0] == pytest.approx(0.1 - STEP)
    assert camera_angles(presses(*["down"] * 9), **ranges)[1] == pytest.approx(-0.05)
    assert camera_angles(presses(*["left"] * 200)) == pytest.approx((PAN_RANGE[1], 0.0))
    assert camera_angles(presses(*["up"] * 200))[1] == pytest.approx(TILT_RANGE[1])


def test_camera_angles_checks_its_parameters():
    for bad in (
        {"step_deg": 0.0},
        {"step_deg": math.nan},
        {"start": (2.0, 0.0), "pan_range": (-1.0, 1.0)},
        {"start": (0.0,)},
        {"pan_range": (1.0, -1.0)},
    ):
        with pytest.raises(ParameterError) as info:
            camera_angles(presses("left"), **bad)
        assert "\n" not in str(info.value)
    with pytest.raises(ParameterError, match="unknown key"):
        camera_angles([KeyPress(0.1, "jump")])


# -- the scripted person --------------------------------------------------------------------------


def test_the_person_points_the_camera_within_a_step_of_the_wanted_direction():
    rng = np.random.default_rng(0)
    for seed in range(30):
        current = tuple(rng.uniform(-0.5, 0.5, 2))
        wanted = tuple(rng.uniform(-0.5, 0.5, 2))
        keys = point_camera(current, wanted, seed=seed)
        pan, tilt = camera_angles(keys, start=current)
        assert abs(pan - wanted[0]) <= STEP / 2 + 1e-9 and abs(tilt - wanted[1]) <= STEP / 2 + 1e-9
        times = np.array([p.t for p in keys])
        assert times[0] > 0.0
        gaps = np.diff(times)
        assert np.all(gaps >= 0.15 - 1e-3) and np.all(gaps <= 0.4 + 1e-3)


def test_the_person_sometimes_presses_once_too_many_then_back():
    wanted = (math.radians(20.0), math.radians(-10.0))
    reversals = 0
    for seed in range(20):
        keys = [p.key for p in point_camera((0.0, 0.0), wanted, seed=seed)]
        pairs = {("left", "right"), ("right", "left"), ("up", "down"), ("down", "up")}
        reversals += any((a, b) in pairs for a, b in itertools.pairwise(keys))
        assert keys.count("left") - keys.count("right") == 10
        assert keys.count("down") - keys.count("up") == 5
    assert 2 <= reversals <= 18  # sometimes, not always


def test_a_seed_is_one_person_and_two_seeds_press_differently():
    a = point_camera((0.0, 0.0), (0.3, 0.1), seed=1)
    assert a == point_camera((0.0, 0.0), (0.3, 0.1), seed=1)
    assert [p.t for p in a] != [p.t for p in point_camera((0.0, 0.0), (0.3, 0.1), seed=2)]
    assert point_camera((0.2, 0.1), (0.2 + 0.4 * STEP, 0.1), seed=3) == []  # already there
    with pytest.raises(ParameterError):
        point_camera((0.0, 0.0), (math.nan, 0.0), seed=0)


# -- looking at a point ---------------------------------------------------------------------


def test_pan_tilt_towards_points_ahead_left_and_up_positive():
    pivot = np.array([1.0, 2.0, 1.5])
    assert pan_tilt_towards(pivot, pivot + np.array([1.0, 0, 0]), 0.0) == pytest.approx((0.0, 0.0))
    assert pan_tilt_towards(pivot, pivot + np.array([0, 1.0, 0]), 0.0) == pytest.approx(
        (math.pi / 2, 0)
    )
    assert pan_tilt_towards(pivot, pivot + np.array([1.0, 0, 1.0]), 0.0) == pytest.approx(
        (0, math.pi / 4)
    )
    assert pan_tilt_towards(pivot, pivot + np.array([1.0, 0, -1.0]), 0.0)[1] == pytest.approx(
        -math.pi / 4
    )
    # the base turned left by 90 degrees: world +x is now to the robot's right
    assert pan_tilt_towards(pivot, pivot + np.array([1.0, 0, 0]), math.pi / 2)[0] == pytest.approx(
        -math.pi / 2
    )
    pan, _ = pan_tilt_towards(pivot, pivot + np.array([-1.0, -0.01, 0]), 0.0)  # behind: wrapped
    assert -math.pi <= pan < math.pi and pan == pytest.approx(-math.pi + 0.01, abs=1e-4)
    assert pan_tilt_towards(pivot, pivot + np.array([0, 0, 2.0]), 0.3) == pytest.approx(
        (0, math.pi / 2)
    )
    with pytest.raises(ParameterError, match="pivot itself"):
        pan_tilt_towards(pivot, pivot, 0.0)


def test_a_person_turns_the_head_to_a_cup_and_the_file_says_where_it_looks(tmp_path):
    pivot, cup, yaw = np.array([-0.2, 0.0, 1.45]), np.array([0.9, 0.35, 0.75]), 0.1
    wanted = pan_tilt_towards(pivot, cup, yaw)
    path = write_key_presses(tmp_path / "cup.csv", point_camera((0.0, 0.0), wanted, seed=4))
    pan, tilt = camera_angles(read_key_presses(path))
    assert abs(pan - wanted[0]) <= STEP and abs(tilt - wanted[1]) <= STEP
    assert pan > 0 and tilt < 0  # the cup is to the left and below the head
