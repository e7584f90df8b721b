"""The time-series baselines: a windowed random forest and a supervised HMM."""

import numpy as np
import pyarrow as pa
import pytest

from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError
from repertoire.learning.baselines import SupervisedHMM, WindowedForest


def _demo(seed, n=300):
    """Two behaviors: still, then a straight move pressed by a steady force (synthetic)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 50.0
    moving = np.arange(n) >= n // 2
    v = np.where(moving, 0.05, 0.0) + rng.normal(0, 0.002, n)
    x = np.cumsum(v) / 50.0
    cols = {
        "t": t,
        "ee.x": x,
        "ee.y": rng.normal(0, 1e-4, n),
        "ee.z": rng.normal(0, 1e-4, n),
        "ee.vx": v,
        "ee.vy": rng.normal(0, 0.002, n),
        "ee.vz": rng.normal(0, 0.002, n),
        "wrench.fx": np.where(moving, 8.0, 0.0) + rng.normal(0, 0.3, n),
        "wrench.fy": rng.normal(0, 0.3, n),
        "wrench.fz": rng.normal(0, 0.3, n),
        "label": pa.array(np.where(moving, "force-following", "stand-still")),
    }
    return Demonstration.from_columns(cols, {"kind": "manip", "rate": 50.0})


@pytest.mark.parametrize("cls", [WindowedForest, SupervisedHMM])
def test_baseline_separates_two_behaviors(cls):
    model = cls(window_s=0.2, random_state=0).fit([_demo(0), _demo(1)])
    test = _demo(2)
    pred = model.predict(test)
    assert pred.shape == (len(test),)
    assert np.mean(pred == test.column("label").astype(str)) > 0.9
    assert set(model.labels_) == {"stand-still", "force-following"}


def test_single_class_labels_are_refused():
    demo = _demo(0)
    table = demo.table.set_column(
        demo.table.column_names.index("label"), "label", pa.array(["stand-still"] * len(demo))
    )
    with pytest.raises(DemonstrationError, match="single behavior"):
        WindowedForest().fit([Demonstration(table, demo.meta)])


def test_a_demonstration_without_the_features_is_refused():
    model = SupervisedHMM(window_s=0.2).fit([_demo(0)])
    bare = Demonstration.from_columns(
        {"t": np.arange(50) / 50.0, "other": np.zeros(50)}, {"rate": 50.0}
    )
    with pytest.raises(DemonstrationError):
        model.predict(bare)
