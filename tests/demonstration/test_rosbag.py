"""ROS 2 / ROS 1 bags imported as demonstrations (demonstration.rosbag, demonstration.resample).

The three real Neato bags are read from ../shared/data/logs/neato-comprobo24 beside the clone
(skipped where absent, never copied here); the ROS 1 bag and the MCAP-storage rosbag2 are made
here with rosbags' writers, from the same messages, and must import to the same demonstration.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.resample import grid, hold, interpolate, previous
from repertoire.demonstration.rosbag import (
    import_rosbag,
    import_summary,
    parse_topic_args,
    read_rosbag,
)
from repertoire.errors import DemonstrationError, ParameterError

NEATO = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "logs" / "neato-comprobo24"
BAGS = ["test-bag", "obstacle-avoider", "drive_square"]
TF = "tf2_msgs/msg/TFMessage"


def _neato(name: str) -> Path:
    path = NEATO / name
    if not path.is_dir():
        pytest.skip(f"../shared/data/logs/neato-comprobo24/{name} is not beside the clone")
    return path


# -- the resampling rules ------------------------------------------------------------------------
def test_grid_holds_duration_times_rate_rows_within_one() -> None:
    t = grid(56.77, 10.0)
    assert len(t) == 568 and t[0] == 0.0 and t[-1] == pytest.approx(56.7)
    with pytest.raises(ParameterError):
        grid(1.0, 0.0)


def test_hold_keeps_a_command_until_the_next_and_stops_after_the_timeout() -> None:
    t = np.array([0.0, 0.5, 1.0, 1.2, 2.0, 3.0])
    got = hold(t, np.array([0.9, 1.9]), np.array([[1.0], [2.0]]), timeout=0.5)[:, 0]
    assert got.tolist() == [0.0, 0.0, 1.0, 1.0, 2.0, 0.0]  # zero before, held, stopped after
    never = hold(t, np.array([0.9, 1.9]), np.array([[1.0], [2.0]]), timeout=None)[:, 0]
    assert never.tolist() == [0.0, 0.0, 1.0, 1.0, 2.0, 2.0]


def test_previous_never_looks_into_the_future() -> None:
    assert previous(np.array([0.0, 0.25, 0.5, 0.99]), np.array([0.1, 0.5])).tolist() == [0, 0, 1, 1]


def test_interpolate_unwraps_headings_through_pi() -> None:
    got = interpolate(
        np.array([0.5]), np.array([0.0, 1.0]), np.array([[0.0, 3.0], [1.0, -3.0]]), [1]
    )
    assert got[0, 0] == pytest.approx(0.5)
    assert abs(got[0, 1]) == pytest.approx(math.pi, abs=1e-6)  # through pi, not through 0


# -- scans: cleaning and geometry ----------------------------------------------------------------
def _scan(ranges: list[float]) -> Any:
    from types import SimpleNamespace

    n = len(ranges)
    return SimpleNamespace(
        ranges=np.array(ranges, dtype=np.float32),
        angle_min=-math.pi,
        angle_increment=2 * math.pi / (n - 1),
        range_min=0.1,
        range_max=5.0,
        header=SimpleNamespace(frame_id="laser"),
    )


def test_clean_scans_sets_invalid_ranges_to_max_and_turns_a_backward_laser() -> None:
    from repertoire.demonstration.scans import clean_scans

    mount = np.eye(4)
    mount[:2, :2] = [[-1.0, 0.0], [0.0, -1.0]]  # turned by pi: facing backwards
    mount[:2, 3] = (-0.1, 0.02)
    laser = clean_scans("bag", [_scan([1.0, math.inf, 0.0, 0.05, 9.0])], mount, {})
    assert laser.ranges[0].tolist() == [1.0, 5.0, 5.0, 5.0, 5.0]  # inf, 0, < min, > max
    assert laser.invalid == pytest.approx(0.8)
    np.testing.assert_allclose(
        laser.angles, [0.0, math.pi / 2, math.pi, -math.pi / 2, 0.0], atol=1e-9
    )
    assert laser.origin.tolist() == [-0.1, 0.02]
    with pytest.raises(DemonstrationError, match="one laser geometry"):
        clean_scans("bag", [_scan([1.0] * 5), _scan([1.0] * 7)], None, {})


def test_scan_votes_report_primitives_without_their_sensor_inactive() -> None:
    from repertoire.behaviors.primitive import make
    from repertoire.demonstration.scans import clean_scans, scan_votes

    laser = clean_scans("bag", [_scan([0.5] * 9), _scan([5.0] * 9)], None, {})
    repertoire = [make("avoid"), make("attract"), make("sonar-avoid")]
    rows = np.array([0, 0, 1])
    votes, inactive = scan_votes(
        repertoire, laser, rows, np.arange(3.0), np.zeros((3, 3)), {"laser"}
    )
    assert inactive == [
        {"name": "attract", "needs": "camera"},
        {"name": "sonar-avoid", "needs": "sonar"},
    ]
    assert votes["active.avoid"].tolist() == [True, True, False]  # walls at 0.5 m, then none
    assert not votes["active.attract"].any() and not votes["vote.sonar-avoid.x"].any()


# -- the shared Neato bags -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def neato() -> dict[str, Demonstration]:
    return {name: read_rosbag(_neato(name)) for name in BAGS if (NEATO / name).is_dir()}


def _bag_messages(path: Path, topic: str) -> tuple[np.ndarray, list[Any], int]:
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        got = [(t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages(conns)]
        start = reader.start_time
    return np.array([(t - start) * 1e-9 for t, _ in got]), [m for _, m in got], start


@pytest.mark.parametrize("name", BAGS)
def test_a_shared_bag_imports_with_duration_times_rate_rows(
    name: str, neato: dict[str, Demonstration]
) -> None:
    demo = neato.get(name) or pytest.skip(f"{name} is not beside the clone")
    demo.validate()
    assert abs(len(demo) - demo.meta["source"]["duration"] * demo.rate) <= 1.0
    assert demo.meta["kind"] == "nav" and demo.meta["source"]["storage"] == "sqlite3"
    laser = demo.laser()
    sensor = demo.meta["sensors"]["laser"]
    assert laser.shape == (len(demo), 361) and len(sensor["angles"]) == 361
    assert laser.min() >= sensor["min_range"] - 1e-6 and laser.max() <= sensor["max_range"] + 1e-6
    assert 0.5 < sensor["invalid_share"] < 1.0  # the Neato's scans: most beams invalid
    assert np.all(np.isfinite(demo.poses())) and np.all(np.isfinite(demo.commands()))


@pytest.mark.parametrize("name", BAGS)
def test_held_commands_equal_the_bags_twists(name: str, neato: dict[str, Demonstration]) -> None:
    demo = neato.get(name) or pytest.skip(f"{name} is not beside the clone")
    times, twists, _ = _bag_messages(_neato(name), "/cmd_vel")
    t, cmd = demo.column("t"), demo.commands()
    last = np.searchsorted(times, t, side="right") - 1
    held = (last >= 0) & (t - times[np.maximum(last, 0)] <= 0.5)
    assert held.sum() > 0.3 * len(t)
    want = np.array([(twists[k].linear.x, twists[k].angular.z) for k in last[held]])
    np.testing.assert_allclose(cmd[held], want)
    assert np.all(cmd[~held] == 0.0)  # before the first command and after the timeout: stop


def test_the_laser_mounting_comes_from_tf_static(neato: dict[str, Demonstration]) -> None:
    demo = neato.get("test-bag") or pytest.skip("test-bag is not beside the clone")
    laser = demo.meta["sensors"]["laser"]
    # the bag's /tf_static publishes base_link -> base_laser_link twice; the last one wins
    assert laser["origin"] == pytest.approx([-0.084, 0.0])
    assert laser["mount"]["source"] == "/tf_static" and laser["mount"]["child"] == "base_laser_link"
    assert abs(laser["mount"]["yaw"]) == pytest.approx(math.pi, abs=1e-5)  # mounted backwards
    angles = np.array(laser["angles"])
    assert angles[0] == pytest.approx(0.0, abs=1e-5)  # scan angle -pi points forward
    assert np.all(np.abs(angles) <= math.pi + 1e-9)


def test_votes_are_computed_and_sensorless_primitives_reported_inactive(
    neato: dict[str, Demonstration],
) -> None:
    demo = neato.get("obstacle-avoider") or pytest.skip("obstacle-avoider is not beside the clone")
    assert len(demo.primitives) == 9
    inactive = {p["name"]: p["needs"] for p in demo.meta["inactive_primitives"]}
    assert inactive == {"attract": "camera", "sonar-avoid": "sonar"}
    for name in inactive:
        assert not demo.active(name).any() and not demo.votes(name).any()
    assert 0.05 < demo.active("avoid").mean() < 0.95  # an obstacle avoider meets obstacles
    lengths = np.hypot(*demo.votes("avoid").T)
    assert np.all(lengths[~demo.active("avoid")] == 0.0) and lengths.max() <= 1.0 + 1e-9


def test_votes_equal_those_a_recording_logs_from_the_same_scan(
    neato: dict[str, Demonstration],
) -> None:
    from repertoire.behaviors.primitive import make
    from repertoire.world.observation import Observation

    demo = neato.get("test-bag") or pytest.skip("test-bag is not beside the clone")
    sensor, empty = demo.meta["sensors"]["laser"], np.zeros(0)
    laser = demo.laser()
    for i in range(0, len(demo), 37):
        obs = Observation(
            t=0.0,
            laser=laser[i].astype(np.float64),
            laser_angles=np.array(sensor["angles"]),
            laser_origin=np.array(sensor["origin"]),
            laser_max_range=sensor["max_range"],
            sonar=empty,
            sonar_angles=empty,
            sonar_origins=np.zeros((0, 2)),
            sonar_max_range=0.0,
        )
        for name in ("avoid", "wander", "wander-left", "wall-attract-right"):
            holds, vote = make(name).evaluate(obs)  # what NavLog.row logs
            assert demo.active(name)[i] == holds, (name, i)
            np.testing.assert_allclose(demo.votes(name)[i], vote, atol=1e-5, err_msg=name)


def test_undefined_message_types_are_skipped_with_one_warning(
    caplog: pytest.LogCaptureFixture,
) -> None:
    path = _neato("drive_square")
    with caplog.at_level(logging.WARNING, logger="repertoire.demonstration.rosbag"):
        demo = read_rosbag(path, cmd_timeout=None)
    lines = [r.getMessage() for r in caplog.records if "no definition" in r.getMessage()]
    assert len(lines) == 1 and "/accel" in lines[0] and "/bump" in lines[0]
    assert demo.meta["source"]["skipped_topics"] == [
        "/accel (neato2_interfaces/msg/Accel)",
        "/bump (neato2_interfaces/msg/Bump)",
    ]


def test_a_driver_that_holds_commands_is_noticed(neato: dict[str, Demonstration]) -> None:
    stopped = neato.get("test-bag") or pytest.skip("test-bag is not beside the clone")
    held = read_rosbag(_neato("test-bag"), cmd_timeout=None)
    figures = stopped.meta["source"]["timeout"]
    # the Neato keeps turning through gaps of up to 3.6 s between key presses: the odometry
    # shows it moving in every row the 0.5 s timeout stopped (and the import warns)
    assert figures["stopped_rows"] > 0 and figures["moving_rows"] == figures["stopped_rows"]
    moved = (stopped.commands() == 0).all(axis=1) & (held.commands() != 0).any(axis=1)
    assert moved.sum() == figures["stopped_rows"]
    assert held.meta["source"]["timeout"] == {"stopped_rows": 0}


# -- bags made here: ROS 1 and MCAP ---------------------------------------------------------------
def _header(ts: Any, t: float, frame: str, ros1: bool) -> Any:
    stamp = ts.types["builtin_interfaces/msg/Time"](sec=int(t), nanosec=round(t % 1 * 1e9))
    kwargs = {"seq": 0} if ros1 else {}
    return ts.types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame, **kwargs)


def _vector(ts: Any, x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
    return ts.types["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def _quat(ts: Any, yaw: float) -> Any:
    return ts.types["geometry_msgs/msg/Quaternion"](
        x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
    )


def _messages(ts: Any, ros1: bool) -> list[tuple[str, str, float, Any]]:
    """(topic, type, time [s], message): 4 s of a robot driving with an obstacle ahead
    that recedes from 0.5 to 1.5 m, its heading crossing pi."""
    t_ = ts.types
    out: list[tuple[str, str, float, Any]] = []
    tr = t_["geometry_msgs/msg/TransformStamped"](
        header=_header(ts, 0.0, "base_link", ros1),
        child_frame_id="laser",
        transform=t_["geometry_msgs/msg/Transform"](
            translation=_vector(ts, 0.1, 0.0, 0.2), rotation=_quat(ts, 0.0)
        ),
    )
    out.append(("/tf_static", "tf2_msgs/msg/TFMessage", 0.0, t_["tf2_msgs/msg/TFMessage"]([tr])))
    beams = 181
    for k in range(21):  # 5 Hz scans
        time = 0.01 + 0.2 * k
        ranges = np.full(beams, 3.0, dtype=np.float32)
        ranges[::3] = np.inf  # invalid beams
        ranges[1::7] = 0.0
        ranges[90] = 0.5 + 0.05 * k  # an obstacle ahead
        scan = t_["sensor_msgs/msg/LaserScan"](
            header=_header(ts, time, "laser", ros1),
            angle_min=-math.pi / 2,
            angle_max=math.pi / 2,
            angle_increment=math.pi / 180,
            time_increment=0.0,
            scan_time=0.2,
            range_min=0.05,
            range_max=4.0,
            ranges=ranges,
            intensities=np.zeros(0, dtype=np.float32),
        )
        out.append(("/scan", "sensor_msgs/msg/LaserScan", time, scan))
    for k in range(41):  # 10 Hz odometry
        time = 0.02 + 0.1 * k
        yaw = 3.0 + 0.5 * time  # crosses pi
        pose = t_["geometry_msgs/msg/Pose"](
            position=t_["geometry_msgs/msg/Point"](x=0.1 * time, y=0.0, z=0.0),
            orientation=_quat(ts, yaw),
        )
        cov = np.zeros(36)
        odom = t_["nav_msgs/msg/Odometry"](
            header=_header(ts, time, "odom", ros1),
            child_frame_id="base_link",
            pose=t_["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=cov),
            twist=t_["geometry_msgs/msg/TwistWithCovariance"](
                twist=t_["geometry_msgs/msg/Twist"](
                    linear=_vector(ts, 0.1), angular=_vector(ts, z=0.5)
                ),
                covariance=cov,
            ),
        )
        out.append(("/odom", "nav_msgs/msg/Odometry", time, odom))
    for time, v, w in [(0.5, 0.2, 0.5), (0.53, 0.2, 0.5), (1.0, 0.3, -0.2), (3.0, 0.1, 0.0)]:
        twist = t_["geometry_msgs/msg/Twist"](linear=_vector(ts, v), angular=_vector(ts, z=w))
        out.append(("/cmd_vel", "geometry_msgs/msg/Twist", time, twist))
    return sorted(out, key=lambda m: m[2])


def _write_ros2(path: Path, storage: str = "mcap") -> Path:
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = get_typestore(Stores.ROS2_HUMBLE)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns: dict[str, Any] = {}
        for topic, _, time, msg in _messages(ts, ros1=False):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msg.__msgtype__, typestore=ts)
            data = ts.serialize_cdr(msg, msg.__msgtype__)
            writer.write(conns[topic], int(1_000_000_000_000 + time * 1e9), data)
    return path


def _write_ros1(path: Path) -> Path:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import get_types_from_msg

    ts = get_typestore(Stores.ROS1_NOETIC)  # Noetic's store lacks tf2_msgs: add TFMessage
    ts.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", TF))
    with Writer(path) as writer:
        conns: dict[str, Any] = {}
        for topic, msgtype, time, msg in _messages(ts, ros1=True):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            writer.write(
                conns[topic], int(1_000_000_000_000 + time * 1e9), ts.serialize_ros1(msg, msgtype)
            )
    return path


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bags")
    return {"mcap": _write_ros2(root / "mcap"), "ros1": _write_ros1(root / "run.bag")}


def test_a_ros1_bag_and_an_mcap_rosbag2_import_to_the_same_demonstration(
    made: dict[str, Path],
) -> None:
    mcap = read_rosbag(made["mcap"])
    ros1 = read_rosbag(made["ros1"])
    assert mcap.meta["source"]["storage"] == "mcap" and ros1.meta["source"]["storage"] == "ros1"
    assert mcap.columns == ros1.columns and len(mcap) == len(ros1) == 41  # 4.02 s at 10 Hz
    for name in mcap.columns:
        a, b = mcap.table.column(name).to_pylist(), ros1.table.column(name).to_pylist()
        if isinstance(a[0], float):
            np.testing.assert_allclose(a, b, atol=1e-9, err_msg=name)
        else:
            assert a == b, name
    assert mcap.meta["sensors"] == ros1.meta["sensors"]


def test_a_made_bag_follows_the_resampling_rules(made: dict[str, Path]) -> None:
    demo = read_rosbag(made["mcap"])
    t, cmd = demo.column("t"), demo.commands()
    assert np.all(cmd[t < 0.5] == 0.0)  # no command yet: stand still
    np.testing.assert_allclose(cmd[(t >= 0.5) & (t < 1.0)], [[0.2, 0.5]] * 5)
    np.testing.assert_allclose(cmd[(t >= 1.0) & (t <= 1.5)], [[0.3, -0.2]] * 6)  # held
    assert np.all(cmd[(t > 1.51) & (t < 3.0)] == 0.0)  # more than 0.5 s later: stop
    laser = demo.laser()
    assert laser.max() == pytest.approx(4.0) and laser.min() >= 0.05  # inf and 0 -> range_max
    k = int(np.searchsorted(t, 1.0))  # the scan of t = 0.81 s (nearest previous), not 1.01 s
    assert laser[k, 90] == pytest.approx(0.5 + 0.05 * 4)
    theta = demo.column("pose.theta")
    assert np.all(np.abs(theta) <= math.pi) and np.all(np.abs(np.diff(np.unwrap(theta))) < 0.06)
    assert demo.meta["sensors"]["laser"]["origin"] == pytest.approx([0.1, 0.0])
    # the only near hit is the obstacle ahead, 0.1 m + its range from the centre: avoid (1 m)
    # holds exactly while it is nearer than a metre, as NavLog would log it
    np.testing.assert_array_equal(demo.active("avoid"), 0.1 + laser[:, 90] < 1.0)
    assert 0 < demo.active("avoid").sum() < len(demo)


def test_import_rosbag_writes_a_demonstration_file(made: dict[str, Path], tmp_path: Path) -> None:
    out = tmp_path / "demo.parquet"
    demo = import_rosbag(made["ros1"], out, rate=5.0, mapping=["/scan=obs.laser"])
    back = Demonstration.read(out)
    assert len(back) == len(demo) == 21 and back.meta["rate"] == 5.0
    np.testing.assert_allclose(back.laser(), demo.laser())
    summary = import_summary(back)
    assert summary["rows"] == 21 and summary["storage"] == "ros1"
    assert summary["topics"] == {"cmd": "/cmd_vel", "obs.laser": "/scan", "pose": "/odom"}
    assert summary["inactive_primitives"] == ["attract", "sonar-avoid"]


def test_a_manipulator_bag_gives_tool_pose_wrench_twist_and_label(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = get_typestore(Stores.ROS2_HUMBLE)
    t_ = ts.types
    with Writer(tmp_path / "arm", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        wrench = writer.add_connection("/ft", "geometry_msgs/msg/WrenchStamped", typestore=ts)
        label = writer.add_connection("/phase", "std_msgs/msg/String", typestore=ts)
        tf = writer.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=ts)
        for k in range(101):  # 50 Hz for 2 s
            time = 0.02 * k
            stamp = int(5e9 + time * 1e9)
            w = t_["geometry_msgs/msg/WrenchStamped"](
                header=_header(ts, time, "tool0", False),
                wrench=t_["geometry_msgs/msg/Wrench"](
                    force=_vector(ts, 1.0, 0.0, -2.0 * time), torque=_vector(ts)
                ),
            )
            writer.write(wrench, stamp, ts.serialize_cdr(w, w.__msgtype__))
            tr = t_["geometry_msgs/msg/TransformStamped"](
                header=_header(ts, time, "base_link", False),
                child_frame_id="tool0",
                transform=t_["geometry_msgs/msg/Transform"](
                    translation=_vector(ts, 0.5 + 0.1 * time, 0.0, 0.3), rotation=_quat(ts, 0.2)
                ),
            )
            msg = t_["tf2_msgs/msg/TFMessage"]([tr])
            writer.write(tf, stamp, ts.serialize_cdr(msg, msg.__msgtype__))
            if k in (0, 50):
                s = t_["std_msgs/msg/String"](data="force-following" if k else "stand-still")
                writer.write(label, stamp, ts.serialize_cdr(s, s.__msgtype__))
    demo = read_rosbag(
        tmp_path / "arm",
        rate=20.0,
        kind="manipulator",
        topics={"/ft": "wrench", "/tf:base_link:tool0": "ee", "/phase": "label"},
    )
    assert len(demo) == 41
    np.testing.assert_allclose(demo.column("ee.vx")[5:-5], 0.1, atol=1e-6)  # differentiated
    np.testing.assert_allclose(demo.column("wrench.fz"), -2.0 * demo.column("t"), atol=1e-9)
    labels = demo.table.column("label").to_pylist()
    assert labels[0] == "stand-still" and labels[-1] == "force-following"
    assert demo.meta["labels"] == ["stand-still", "force-following"]
    assert demo.column("ee.qz")[0] == pytest.approx(math.sin(0.1))
    assert "kind" not in demo.meta  # no operator command topic: not a complete manip recording


def test_a_manipulator_bag_with_an_operator_twist_is_a_complete_recording(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = get_typestore(Stores.ROS2_HUMBLE)
    t_ = ts.types
    with Writer(tmp_path / "arm", version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conns = {
            topic: writer.add_connection(topic, kind, typestore=ts)
            for topic, kind in (
                ("/wrench", "geometry_msgs/msg/WrenchStamped"),
                ("/ee_pose", "geometry_msgs/msg/PoseStamped"),
                ("/spacemouse", "geometry_msgs/msg/TwistStamped"),
            )
        }
        for k in range(51):
            time = 0.02 * k
            header = _header(ts, time, "base_link", False)
            msgs = {
                "/wrench": t_["geometry_msgs/msg/WrenchStamped"](
                    header=header,
                    wrench=t_["geometry_msgs/msg/Wrench"](
                        force=_vector(ts, z=3.0), torque=_vector(ts)
                    ),
                ),
                "/ee_pose": t_["geometry_msgs/msg/PoseStamped"](
                    header=header,
                    pose=t_["geometry_msgs/msg/Pose"](
                        position=t_["geometry_msgs/msg/Point"](x=0.0, y=-0.2 * time, z=1.0),
                        orientation=_quat(ts, 0.0),
                    ),
                ),
                "/spacemouse": t_["geometry_msgs/msg/TwistStamped"](
                    header=header,
                    twist=t_["geometry_msgs/msg/Twist"](
                        linear=_vector(ts, y=-0.2), angular=_vector(ts)
                    ),
                ),
            }
            for topic, msg in msgs.items():
                writer.write(
                    conns[topic], int(1e9 + time * 1e9), ts.serialize_cdr(msg, msg.__msgtype__)
                )
    demo = read_rosbag(
        tmp_path / "arm", rate=25.0, kind="manipulator", topics={"/spacemouse": "cmd"}
    )
    demo.validate()
    assert demo.meta["kind"] == "manip" and len(demo) == 26
    np.testing.assert_allclose(demo.column("cmd.vy"), -0.2)
    np.testing.assert_allclose(demo.column("ee.vy")[3:-3], -0.2, atol=1e-6)
    np.testing.assert_allclose(demo.column("wrench.fz"), 3.0)
    assert "label" not in demo.columns  # no /label topic: nothing invented


# -- bad input -----------------------------------------------------------------------------------
def test_a_folder_that_is_not_a_bag_is_refused(tmp_path: Path) -> None:
    with pytest.raises(DemonstrationError, match="not a rosbag2 bag"):
        read_rosbag(tmp_path)
    (tmp_path / "notes.bag").write_text("hello")
    with pytest.raises(DemonstrationError, match="not a readable bag"):
        read_rosbag(tmp_path / "notes.bag")
    with pytest.raises(DemonstrationError, match="does not exist"):
        read_rosbag(tmp_path / "missing")


def test_a_bag_without_the_topics_asked_for_lists_the_topics_it_has(made: dict[str, Path]) -> None:
    with pytest.raises(DemonstrationError) as err:
        read_rosbag(made["mcap"], topics={"/base_scan": "obs.laser"})
    message = str(err.value)
    assert "no topic /base_scan" in message and "\n" not in message
    assert (
        "/scan (sensor_msgs/msg/LaserScan)" in message
        and "/odom (nav_msgs/msg/Odometry)" in message
    )


def test_a_topic_of_the_wrong_type_is_refused(made: dict[str, Path]) -> None:
    with pytest.raises(DemonstrationError, match=r"/odom holds nav_msgs/msg/Odometry, but cmd"):
        read_rosbag(made["mcap"], topics={"/odom": "cmd"})


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ParameterError, match="rate"):
        read_rosbag("whatever", rate=-1.0)
    with pytest.raises(ParameterError, match="no role"):
        read_rosbag("whatever", topics={"/scan": "lidar"})
    with pytest.raises(ParameterError, match="kind"):
        read_rosbag("whatever", kind="boat")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="two topics to cmd"):
        read_rosbag("whatever", topics={"/a": "cmd", "/b": "cmd"})
    with pytest.raises(ParameterError, match="TOPIC=ROLE"):
        parse_topic_args(["/scan"])
    assert parse_topic_args(["/tf:base:tool0=ee"]) == {"/tf:base:tool0": "ee"}
