"""The feature pool: the paper's plane, line, velocity and force features and the added ones."""

import numpy as np
import pyarrow as pa
import pytest

from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import DemonstrationError, ParameterError, UnknownNameError
from repertoire.learning.features import FEATURES, extract, feature_names


def _synthetic(n=200, plane=True, force=True, seed=0):
    """A tool sliding on the z = 0 plane along a curve, then lifting off it."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 50.0
    s = np.linspace(0, 2 * np.pi, n)
    cols = {
        "t": t,
        "ee.x": np.cos(s),
        "ee.y": np.sin(2 * s),
        "ee.z": np.zeros(n) if plane else np.linspace(0, 1, n),
        "ee.vx": -np.sin(s),
        "ee.vy": 2 * np.cos(2 * s),
        "ee.vz": np.zeros(n),
    }
    if force:
        cols.update(
            {
                "wrench.fx": rng.normal(0, 1, n),
                "wrench.fy": rng.normal(0, 1, n),
                "wrench.fz": np.full(n, -5.0),
            }
        )
    cols["label"] = pa.array(["plane-move"] * n)
    return Demonstration.from_columns(cols, {"rate": 50.0})


def test_every_feature_declares_channels_and_columns():
    assert feature_names()[:2] == ["plane", "line"]
    for feature in FEATURES.values():
        assert feature.channels and len(feature.columns) == feature.width


def test_plane_feature_is_one_on_a_plane_and_line_follows_the_direction():
    table = extract(_synthetic(), window_s=0.2, features=["plane", "line", "velocity", "force"])
    plane = table.select(["plane"])[:, 0]
    assert np.all(plane[10:] > 0.999)  # eq. 2: successive normals stay parallel
    line = table.select(["line"])[:, 0]
    assert 0.9 < np.median(line) <= 1.0 and np.all(line <= 1.0 + 1e-12)
    assert table.columns[:2] == ["plane", "line"]
    assert table.columns[2:5] == ["velocity.x", "velocity.y", "velocity.z"]
    assert np.allclose(table.select(["force.z"]), -5.0)  # eq. 5 is the raw force


def test_plane_feature_against_a_per_sample_svd():
    demo = _synthetic(plane=False)
    window = 8
    fast = extract(demo, window_s=window / 50.0, features=["plane"]).X[:, 0]
    p = np.column_stack([demo.column(c) for c in ("ee.x", "ee.y", "ee.z")])
    normals = []
    for i in range(len(p)):
        pts = p[max(0, i - window + 1) : i + 1]
        normals.append(np.linalg.svd(pts - pts.mean(0))[2][-1])
    slow = np.ones(len(p))
    slow[1:] = [abs(a @ b) for a, b in zip(normals[1:], normals[:-1], strict=True)]
    well_posed = np.arange(len(p)) >= window  # full windows; short ones are degenerate
    assert np.allclose(fast[well_posed], slow[well_posed], atol=1e-6)


def test_one_row_per_sample_and_no_nan_even_at_the_start():
    table = extract(_synthetic(n=30), window_s=0.2)
    assert table.X.shape == (30, len(table.columns)) and np.all(np.isfinite(table.X))


def test_missing_channels_leave_features_out_and_say_which():
    table = extract(_synthetic(force=False), window_s=0.2)
    assert "force" in table.missing and table.missing["force"] == [
        "wrench.fx",
        "wrench.fy",
        "wrench.fz",
    ]
    assert "plane" in table.features and "velocity" in table.features
    assert not any(c.startswith("force.") for c in table.columns)
    assert "tool-velocity" in table.missing  # no quaternion either


def test_a_pandas_frame_without_metadata_works():
    pd = pytest.importorskip("pandas")
    demo = _synthetic()
    frame = pd.DataFrame({c: demo.column(c) for c in demo.columns})
    table = extract(frame, window_s=0.1, features=["plane", "speed"])
    assert table.features == ["plane", "speed"] and len(table.X) == len(frame)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="window"):
        extract(_synthetic(), window_s=0)
    with pytest.raises(UnknownNameError, match="plane"):
        extract(_synthetic(), features=["planar"])
    demo = _synthetic()
    x = demo.column("ee.x").copy()
    x[7] = np.nan
    bad = demo.table.set_column(demo.table.column_names.index("ee.x"), "ee.x", pa.array(x))
    with pytest.raises(DemonstrationError, match="row 7"):
        extract(Demonstration(bad, demo.meta), features=["plane"])


def test_feature_channels_are_the_manipulation_schema_columns():
    from repertoire.demonstration.columns import MANIP
    from repertoire.learning import features

    declared = set(MANIP.names())
    for feature in FEATURES.values():
        assert set(feature.channels) <= declared, feature.name
    assert features.QUATERNION == ("ee.qw", "ee.qx", "ee.qy", "ee.qz")  # w first, for rotate
    assert features.FORCE == ("wrench.fx", "wrench.fy", "wrench.fz")
    assert features.COMMAND_ANGULAR == ("cmd.wx", "cmd.wy", "cmd.wz")


def _turning_tool(n=120, seed=0):
    """Random positions, velocities, forces and unit orientation quaternions of a tool."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    cols = {
        "t": np.arange(n) / 50.0,
        **{f"ee.{a}": rng.normal(size=n) for a in "xyz"},
        **{f"ee.v{a}": rng.normal(size=n) for a in "xyz"},
        **{f"wrench.f{a}": rng.normal(size=n) for a in "xyz"},
        **{f"ee.q{a}": q[:, k] for k, a in enumerate("wxyz")},
    }
    return Demonstration.from_columns(cols, {"rate": 50.0}), q


def test_tool_frame_features_rotate_by_the_orientation():
    demo, q = _turning_tool()
    w, x, y, z = q.T  # R(q), world <- tool, from the textbook formula
    R = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )
    v = np.column_stack([demo.column(f"ee.v{a}") for a in "xyz"])
    f = np.column_stack([demo.column(f"wrench.f{a}") for a in "xyz"])
    table = extract(demo, window_s=0.02, features=["tool-velocity", "power"])
    tool_v = np.einsum("tji,tj->ti", R, v)  # R^T v: world velocity in the tool frame
    assert np.allclose(
        table.select(["tool-velocity.x", "tool-velocity.y", "tool-velocity.z"]), tool_v, atol=1e-12
    )
    power = np.einsum("td,td->t", np.einsum("tij,tj->ti", R, f), v)  # (R f) . v
    assert np.allclose(table.select(["power"])[:, 0], power, atol=1e-12)


def test_an_all_zero_orientation_counts_as_identity():
    demo, _ = _turning_tool(n=20)
    table = demo.table
    for a in "wxyz":
        table = table.set_column(
            table.column_names.index(f"ee.q{a}"), f"ee.q{a}", pa.array(np.zeros(len(demo)))
        )
    out = extract(Demonstration(table, demo.meta), window_s=0.02, features=["tool-velocity"])
    v = np.column_stack([demo.column(f"ee.v{a}") for a in "xyz"])
    assert np.allclose(out.X, v)


# -- seconds, rates, a real sensor, planar recordings -----------------------------------------
def _task(rate, bias=0.0, drift=0.0, duration=6.0):
    """A tool standing still for 1 s, pressing while sliding in a circle, then standing still,
    sampled at ``rate`` Hz from the same analytic motion; the force sensor reads ``bias`` [N]
    plus ``drift`` [N/s] on every axis."""
    t = np.arange(int(duration * rate)) / rate
    moving = (t > 1.0) & (t < duration - 1.0)
    s = np.where(moving, t - 1.0, np.where(t >= duration - 1.0, duration - 2.0, 0.0))
    cols = {
        "t": t,
        "ee.x": 0.1 * np.cos(s),
        "ee.y": 0.1 * np.sin(s) + 0.02 * s,
        "ee.z": 0.01 * np.sin(3 * s),
        "ee.vx": np.where(moving, -0.1 * np.sin(s), 0.0),
        "ee.vy": np.where(moving, 0.1 * np.cos(s) + 0.02, 0.0),
        "ee.vz": np.where(moving, 0.03 * np.cos(3 * s), 0.0),
    }
    press = np.where(moving, 10.0 + 3.0 * np.sin(2 * s), 0.0)
    offset = bias + drift * t
    cols.update(
        {"wrench.fx": offset, "wrench.fy": 0.3 * press + offset, "wrench.fz": press + offset}
    )
    return Demonstration.from_columns(cols, {"rate": float(rate)})


SECOND_FEATURES = [
    "plane",
    "line",
    "flatness",
    "extent",
    "speed-mean",
    "force-mean",
    "force-window",
    "force-axial",
    "force-change",
    "motion-history",
]


def test_features_mean_the_same_at_50_and_500_hz():
    slow, fast = (
        extract(_task(50), features=SECOND_FEATURES),
        extract(_task(500), features=SECOND_FEATURES),
    )
    at = np.arange(len(slow.X)) * 10  # the 500 Hz rows at the 50 Hz instants
    assert slow.columns == fast.columns
    for k, column in enumerate(slow.columns):
        a, b = slow.X[15:-15, k], fast.X[at][15:-15, k]  # past the first window
        scale = max(np.percentile(np.abs(a), 95), 1e-3)
        assert np.median(np.abs(a - b)) / scale < 0.05, column
        if column in ("plane", "line"):  # cosines near 1: their departure from 1 must match too
            assert 0.5 < np.median(1 - b) / np.median(1 - a) < 2.0, column


def test_a_constant_bias_and_a_slow_drift_leave_the_force_features_alone():
    from repertoire.learning.features import wrench_baseline

    names = ["force-mean", "force-window", "force-axial", "force-change", "force-norm"]
    clean = extract(_task(100), features=names)
    real = extract(_task(100, bias=5.0, drift=1.0 / 60.0), features=names)  # +5 N, 1 N/min
    assert np.abs(real.X - clean.X).max() < 0.2
    biased = _task(100, bias=5.0)
    t, f = biased.column("t"), biased.column("wrench.fx")
    speed = np.abs(biased.column("ee.vx")) + np.abs(biased.column("ee.vy"))
    baseline, info = wrench_baseline(t, f[:, None], speed)
    assert info["method"] == "start and end" and np.allclose(baseline, 5.0)
    _, none = wrench_baseline(t[100:], f[100:, None], speed[100:])  # moving from the first row
    assert none["method"].startswith("none")


def test_a_contact_held_to_the_end_is_not_taken_for_drift():
    from repertoire.learning.features import wrench_baseline

    t = np.arange(600) / 100.0
    speed = np.where((t > 1) & (t < 4), 0.1, 0.0)
    force = np.where(t > 2, 12.0, 0.0)[:, None] + 3.0  # bias 3 N, pressing 12 N to the end
    baseline, info = wrench_baseline(t, force, speed)
    assert info["method"] == "start" and np.allclose(baseline, 3.0)


def test_a_planar_recording_gets_the_xy_features_and_the_rest_are_missing():
    demo = _task(400)
    planar = Demonstration(demo.table.select(["t", "ee.x", "ee.y", "ee.vx", "ee.vy"]), demo.meta)
    table = extract(planar)
    assert {"line-xy", "straightness-xy", "extent-xy", "speed-xy", "motion-history-xy"} <= set(
        table.features
    )
    assert table.missing["plane"] == ["ee.z"] and "force-mean" in table.missing
    assert np.all(np.isfinite(table.X))
