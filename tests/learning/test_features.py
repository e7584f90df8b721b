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
    table = extract(_synthetic(), window=10, features=["plane", "line", "velocity", "force"])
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
    fast = extract(demo, window=window, features=["plane"]).X[:, 0]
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
    table = extract(_synthetic(n=30), window=10)
    assert table.X.shape == (30, len(table.columns)) and np.all(np.isfinite(table.X))


def test_missing_channels_leave_features_out_and_say_which():
    table = extract(_synthetic(force=False), window=10)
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
    table = extract(frame, window=5, features=["plane", "speed"])
    assert table.features == ["plane", "speed"] and len(table.X) == len(frame)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="window"):
        extract(_synthetic(), window=0)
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
    table = extract(demo, window=1, features=["tool-velocity", "power"])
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
    out = extract(Demonstration(table, demo.meta), window=1, features=["tool-velocity"])
    v = np.column_stack([demo.column(f"ee.v{a}") for a in "xyz"])
    assert np.allclose(out.X, v)
