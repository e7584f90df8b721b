"""Twist devices: spacemouse dead zone and scaling, the keyboard table, the scripted hand."""

import numpy as np
import pytest

from repertoire.demonstration.teleop import KEYMAP, KeyboardTwist, ScriptedTwist, SpaceMouse
from repertoire.errors import ParameterError


def test_spacemouse_dead_zone_and_full_scale():
    mouse = SpaceMouse(max_linear=0.2, max_angular=1.0, dead_zone=0.1)
    mouse.feed([20, -30, 0, 0, 0, 0])  # below 10 % of 350 counts
    assert np.array_equal(mouse.read().twist, np.zeros(6))
    mouse.feed([350, 0, -700, 0, 0, 350], buttons={"1"})
    reading = mouse.read()
    assert reading.twist == pytest.approx([0.2, 0, -0.2, 0, 0, 1.0])  # clipped at full scale
    assert reading.buttons == {"1"}


def test_spacemouse_is_continuous_past_the_dead_zone_and_invertible():
    mouse = SpaceMouse(dead_zone=0.1)
    just_past = mouse.convert(np.array([0.1 * 350 + 1e-6, 0, 0, 0, 0, 0]))
    assert 0 < just_past[0] < 1e-6
    twist = np.array([0.1, -0.05, 0.0, 0.3, 0.0, -0.2])
    assert mouse.convert(mouse.counts(twist)) == pytest.approx(twist)


def test_spacemouse_rejects_bad_reports_and_settings():
    with pytest.raises(ParameterError):
        SpaceMouse().feed([1, 2, 3])
    with pytest.raises(ParameterError):
        SpaceMouse(dead_zone=1.0)


def test_keyboard_table_covers_each_axis_both_ways():
    axes = sorted(KEYMAP.values())
    assert axes == [(i, s) for i in range(6) for s in (-1.0, 1.0)]
    keys = KeyboardTwist(linear_speed=0.1, angular_speed=0.5)
    keys.press("w")
    keys.press("D")
    keys.press("u")
    keys.press(" ")
    reading = keys.read()
    assert reading.twist == pytest.approx([0.1, -0.1, 0, 0, 0, 0.5])
    assert reading.buttons == {"gripper"}
    keys.press("s")  # opposite keys cancel
    assert keys.read().twist[0] == 0.0
    keys.release_all()
    keys.press("?")
    assert np.array_equal(keys.read().twist, np.zeros(6))


def test_scripted_twist_passes_intent_and_jitters_by_seed():
    exact = ScriptedTwist()
    exact.command([0.1, 0, 0, 0, 0, 0.2], buttons={"gripper"})
    assert exact.read().twist == pytest.approx([0.1, 0, 0, 0, 0, 0.2])
    readings = []
    for _ in range(2):
        hand = ScriptedTwist(jitter=0.05, rng=np.random.default_rng(3))
        hand.command([0.1, 0, 0, 0, 0, 0])
        readings.append(np.array([hand.read().twist for _ in range(50)]))
    assert np.array_equal(readings[0], readings[1])
    assert readings[0][:, 0].std() > 0 and abs(readings[0][:, 0].mean() - 0.1) < 0.02
    # tremor at rest stays mostly inside the dead zone
    hand = ScriptedTwist(jitter=0.02, rng=np.random.default_rng(0))
    assert np.mean([np.any(hand.read().twist) for _ in range(100)]) < 0.1
