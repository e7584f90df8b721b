"""The widened demonstrator's sensor effects: rate, F/T noise, bias, drift, low-pass, labels."""

import numpy as np
import pyarrow as pa
import pytest

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.record_manip import label_sequence
from repertoire.demonstration.sensor_effects import SensorEffects, low_pass, resample
from repertoire.errors import DemonstrationError, ParameterError

WRENCH = ("wrench.fx", "wrench.fy", "wrench.fz", "wrench.tx", "wrench.ty", "wrench.tz")


def _demo(seconds=10.0, rate=50.0):
    """A 50 Hz recording: a still wrench, three labelled phases, a turning tool."""
    t = np.arange(int(seconds * rate)) / rate
    angle = 0.3 * t
    cols = {
        "t": t,
        "ee.x": np.sin(t),
        "ee.y": np.zeros_like(t),
        "ee.z": np.zeros_like(t),
        "ee.qw": np.cos(angle / 2),
        "ee.qx": np.zeros_like(t),
        "ee.qy": np.zeros_like(t),
        "ee.qz": np.sin(angle / 2),
        **{name: np.full_like(t, 2.0) for name in WRENCH},
        "label": pa.array(["a"] * 150 + ["b"] * 200 + ["c"] * (len(t) - 350)),
    }
    return Demonstration.from_columns(cols, {"rate": rate, "kind": "manip"})


def test_the_same_seed_draws_the_same_setup_and_records_it():
    a, b = SensorEffects.draw(3), SensorEffects.draw(3)
    assert a == b and SensorEffects.draw(4) != a
    assert 50.0 <= a.rate <= 500.0 and all(abs(x) <= 6.0 for x in a.bias[:3])
    assert SensorEffects.draw(3, rate=200.0).bias == a.bias  # the rate does not move the rest
    real = a.apply(_demo())
    meta = real.meta["sensor_effects"]
    assert meta["seed"] == 3 and meta["bias"] == list(a.bias) and real.rate == a.rate
    again = SensorEffects.draw(3).apply(_demo())
    assert np.array_equal(again.column("wrench.fx"), real.column("wrench.fx"))


@pytest.mark.parametrize("rate", [50.0, 100.0, 200.0, 500.0])
def test_resampling_keeps_the_motion_and_the_labels(rate):
    demo = _demo()
    columns, t = resample(demo, rate)
    assert np.allclose(np.diff(t), 1.0 / rate) and t[-1] <= demo.column("t")[-1] + 1e-9
    assert np.allclose(columns["ee.x"], np.sin(t), atol=2e-3)  # linear interpolation of sin
    q = np.column_stack([columns[n] for n in ("ee.qw", "ee.qx", "ee.qy", "ee.qz")])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    labels = np.asarray(columns["label"].to_pylist())
    assert label_sequence(labels) == ["a", "b", "c"]
    assert t[np.argmax(labels == "b")] == pytest.approx(3.0, abs=1.0 / rate + 1e-9)


def test_the_sensor_is_biased_drifting_noisy_and_filtered():
    effects = SensorEffects(
        rate=100.0,
        noise=0.5,
        cutoff=10.0,
        bias=(4.0, -3.0, 5.0, 0.2, 0.0, -0.1),
        drift=(1.0 / 60.0, 0, 0, 0, 0, 0),
        seed=1,
    )
    real = effects.apply(_demo())
    t = real.column("t")
    fx, fz = real.column("wrench.fx"), real.column("wrench.fz")
    assert np.mean(fz[:200]) == pytest.approx(2.0 + 5.0, abs=0.1)  # true 2 N + bias
    rise = np.mean(fx[-300:]) - np.mean(fx[:300])  # 1 N/min between the two thirds' middles
    assert rise == pytest.approx((t[-150] - t[150]) / 60.0, abs=0.1)
    spread = np.std(fz - np.mean(fz))
    assert 0.05 < spread < 0.5  # 0.5 N white noise, filtered at 10 Hz of a 50 Hz band
    assert np.std(real.column("wrench.tz")) < np.std(fz)  # a tenth on the torques


def test_a_first_order_low_pass_settles_and_lags():
    step = np.r_[np.zeros(100), np.ones(400)]
    out = low_pass(step, cutoff=5.0, step=0.01)
    assert out[99] == 0.0 and out[-1] == pytest.approx(1.0, abs=1e-6)
    tau = 1.0 / (2 * np.pi * 5.0)  # 63 % after one time constant
    assert out[99 + round(tau / 0.01)] == pytest.approx(0.63, abs=0.05)  # row 100: 1st step


def test_label_boundaries_move_by_at_most_the_error_and_keep_their_order():
    demo = _demo()
    for seed in range(20):
        real = SensorEffects(rate=50.0, label_error=0.3, seed=seed).apply(demo)
        labels = np.asarray(real.column("label")).astype(str)
        assert label_sequence(labels) == ["a", "b", "c"]
        shifts = real.meta["sensor_effects"]["label_shifts"]
        assert len(shifts) == 2 and all(abs(s) <= 0.3 for s in shifts)
        start_b = real.column("t")[np.argmax(labels == "b")]
        assert abs(start_b - 3.0) <= 0.3 + 0.02
    clean = SensorEffects(rate=50.0).apply(demo)
    assert np.array_equal(np.asarray(clean.column("label")), np.asarray(demo.column("label")))


def test_bad_input():
    with pytest.raises(ParameterError, match="rate"):
        SensorEffects(rate=0.0).apply(_demo())
    one = Demonstration.from_columns({"t": [0.0], "ee.x": [0.0]}, {"rate": 50.0})
    with pytest.raises(DemonstrationError, match="two rows"):
        SensorEffects().apply(one)
