"""ROS 2 and ROS 1 bags as demonstrations, read with the pure-Python ``rosbags`` library.

    >>> from repertoire.demonstration.rosbag import read_rosbag
    >>> demo = read_rosbag("neato-comprobo24/test-bag", rate=10.0)      # a rosbag2 folder
    >>> demo.commands()[:3], demo.laser().shape, demo.meta["sensors"]["laser"]["origin"]
    >>> demo = read_rosbag("arm.bag", kind="manipulator",
    ...                    topics={"/ft_sensor": "wrench", "/tf:base_link:tool0": "ee"})

A bag is a rosbag2 folder (sqlite3 or MCAP storage, with its ``metadata.yaml``) or a ROS 1
``.bag`` file; ``rosbags.highlevel.AnyReader`` reads all three, no ROS installation needed.
Each *role* of the demonstration comes from one topic (``topics`` maps topic -> role and
replaces that role's default topic):

| kind | role | default topic | message types |
|---|---|---|---|
| mobile | ``cmd`` (cmd.v, cmd.omega) | ``/cmd_vel`` | geometry_msgs/Twist, TwistStamped |
| mobile | ``obs.laser`` (+ the votes) | ``/scan`` | sensor_msgs/LaserScan |
| mobile | ``pose`` (pose.x/y/theta) | ``/odom`` | nav_msgs/Odometry, geometry_msgs/PoseStamped |
| manipulator | ``wrench`` (wrench.f*, t*) | ``/wrench`` | geometry_msgs/WrenchStamped |
| manipulator | ``ee`` (ee.x.., ee.qw..) | ``/ee_pose`` | PoseStamped, or ``/tf:PARENT:CHILD`` |
| manipulator | ``label`` (optional) | ``/label`` | std_msgs/String |
| manipulator | ``cmd`` (cmd.vx..wz, only if mapped) | none | geometry_msgs/Twist, TwistStamped |

Every stream is put onto one grid of ``rate`` rows per second spanning the bag, by the rules of
``demonstration.resample`` (commands held, with a ``cmd_timeout`` after which they mean stop;
scans nearest previous; poses, wrenches and tool poses interpolated, angles unwrapped; labels
held). Time is the bag's receive time (every message has one; a Twist has no header).

Laser scans: ranges that are not finite, zero, below ``range_min`` or above ``range_max``
(the Neato's invalid beams read 0 or inf) become ``range_max``, which the primitives read as
"nothing hit". The beam angles are turned into the robot frame with the laser's mounting pose,
looked up in ``/tf_static`` (else ``/tf``) along the chain from the base frame (the odometry's
child frame, else ``base_link``) to the scan's frame, the last transform published winning as in
tf2; they go to ``meta["sensors"]["laser"]``. The votes and preconditions of the navigation
primitives are then computed row by row from an ``Observation`` of the imported scan, exactly
as a recording's ``NavLog`` computes them; a primitive needing a sensor the bag lacks (sonar,
the blob camera) is logged inactive with a zero vote and listed in
``meta["inactive_primitives"]``.

Topics whose message type has no definition in the bag nor in the ROS 2 type store (the Neato's
``/accel``, ``/bump``) are skipped with one warning naming them. Bad input is a one-line
``DemonstrationError`` (not a bag; a topic asked for that the bag lacks, listing the topics it
has with their types; a topic of the wrong type) or ``ParameterError`` (rate, mapping).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pyarrow as pa

from repertoire.behaviors.controller import HEADING_GAIN, command_vector
from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.demonstration.columns import MANIP, NAV
from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.derive import derive_velocities
from repertoire.demonstration.resample import grid, hold, interpolate, previous
from repertoire.demonstration.scans import clean_scans, scan_votes
from repertoire.demonstration.schema import FORMAT, list_array
from repertoire.errors import DemonstrationError, ParameterError
from repertoire.files import provenance
from repertoire.validation import parse_pairs, shown
from repertoire.world.geometry import quaternion_matrix
from repertoire.world.observation import Command

__all__ = [
    "DEFAULT_TOPICS",
    "ROLES",
    "import_rosbag",
    "import_summary",
    "parse_topic_args",
    "read_rosbag",
]

log = logging.getLogger(__name__)

Kind = Literal["mobile", "manipulator"]

#: the highest --rate taken [Hz]
MAX_RATE = 10_000.0
#: [s] default command timeout: a gap longer than this after a command means stop
CMD_TIMEOUT = 0.5
#: measured speeds above these count as "still moving" when checking the command timeout
_MOVING_V, _MOVING_OMEGA = 0.02, 0.05  # [m/s], [rad/s]

_TWIST = ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped")


@dataclass(frozen=True)
class Role:
    """One thing a demonstration takes from a topic: the message types it reads, the kinds
    of demonstration that have it, and whether a bag must hold it."""

    name: str
    types: tuple[str, ...]
    kinds: tuple[Kind, ...]
    required: bool = True
    meaning: str = ""


#: every role a topic may be mapped to (``--map TOPIC=ROLE``)
ROLES: dict[str, Role] = {
    r.name: r
    for r in (
        Role("cmd", _TWIST, ("mobile", "manipulator"), True, "the commands cmd.*"),
        Role("obs.laser", ("sensor_msgs/msg/LaserScan",), ("mobile",), True, "the laser"),
        Role(
            "pose",
            ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped"),
            ("mobile",),
            True,
            "the robot pose pose.*",
        ),
        Role(
            "wrench",
            ("geometry_msgs/msg/WrenchStamped",),
            ("manipulator",),
            True,
            "the wrist wrench wrench.*",
        ),
        Role(
            "ee",
            ("geometry_msgs/msg/PoseStamped",),  # or /tf between two frames (Source.frames)
            ("manipulator",),
            True,
            "the tool pose ee.*",
        ),
        Role("label", ("std_msgs/msg/String",), ("manipulator",), False, "the label"),
    )
}

#: the topic each role is read from unless ``topics`` says otherwise
DEFAULT_TOPICS: dict[Kind, dict[str, str]] = {
    "mobile": {"/cmd_vel": "cmd", "/scan": "obs.laser", "/odom": "pose"},
    "manipulator": {"/wrench": "wrench", "/ee_pose": "ee", "/label": "label"},
}


# -- the mapping ---------------------------------------------------------------------------------
def parse_topic_args(pairs: Sequence[str], flag: str = "--map") -> dict[str, str]:
    """``["/base_scan=obs.laser", "/tf:base_link:tool0=ee"]`` (the CLI's repeated ``--map
    TOPIC=ROLE``) as a dict topic -> role; ParameterError naming the bad pair otherwise."""
    return parse_pairs(pairs, flag, "TOPIC=ROLE", "/base_scan=obs.laser", "topics", split_last=True)


@dataclass(frozen=True)
class Source:
    """Where one role comes from: a topic, or ``/tf`` between two frames (``frames``)."""

    role: str
    topic: str
    frames: tuple[str, str] | None = None
    asked: bool = False  # named by the user (then it must exist, even for an optional role)

    @property
    def label(self) -> str:
        return f"{self.topic}:{self.frames[0]}:{self.frames[1]}" if self.frames else self.topic


def _sources(kind: Kind, topics: Mapping[str, str] | None) -> dict[str, Source]:
    """Role -> source: the kind's defaults, each replaced by the role the user mapped."""
    if kind not in DEFAULT_TOPICS:
        raise ParameterError(
            f"kind must be 'mobile' or 'manipulator', got {shown(kind)}", param="kind"
        )
    out = {role: Source(role, topic) for topic, role in DEFAULT_TOPICS[kind].items()}
    mapped: dict[str, str] = {}
    for spec, role in (topics or {}).items():
        if role in mapped:
            raise ParameterError(
                f"--map maps two topics to {role} ({mapped[role]} and {spec}); give one",
                param="topics",
            )
        mapped[role] = spec
        allowed = [r for r, v in ROLES.items() if kind in v.kinds]
        if role not in allowed:
            raise ParameterError(
                f"--map {spec}={role}: a {kind} demonstration has no role {shown(role)}; map a "
                f"topic to one of {', '.join(allowed)}",
                param="topics",
            )
        if not isinstance(spec, str) or not spec.startswith("/"):
            raise ParameterError(
                f"--map {spec}={role}: a topic name starts with '/', such as /scan",
                param="topics",
            )
        topic, *frames = spec.split(":")
        if frames and (len(frames) != 2 or not all(frames) or role != "ee"):
            raise ParameterError(
                f"--map {spec}={role}: only the tool pose reads frames, as /tf:PARENT:CHILD=ee",
                param="topics",
            )
        out[role] = Source(role, topic, (frames[0], frames[1]) if frames else None, True)
    return out


# -- opening the bag -----------------------------------------------------------------------------
def _open(path: Path) -> Any:
    """An ``AnyReader`` over the bag at ``path``, or a one-line refusal saying what it is."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    hint = (
        "pass a rosbag2 folder (with its metadata.yaml, made by `ros2 bag record`) or a ROS 1 .bag"
    )
    if not path.exists():
        raise DemonstrationError(f"{path} does not exist; {hint}")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise DemonstrationError(
            f"{path} is a folder but not a rosbag2 bag (no metadata.yaml); {hint}"
        )
    if (
        path.is_file()
        and path.suffix in (".db3", ".mcap")
        and (path.parent / "metadata.yaml").is_file()
    ):
        raise DemonstrationError(f"{path} is one file of the bag {path.parent}; pass the folder")
    reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
    try:
        reader.open()
    except (AnyReaderError, OSError, KeyError, ValueError, TypeError, AssertionError) as err:
        reason = str(err).splitlines()[0][:200] if str(err) else type(err).__name__
        raise DemonstrationError(f"{path} is not a readable bag ({reason}); {hint}") from None
    return reader


def _type(msgtype: str) -> str:
    """``geometry_msgs/Twist`` and ``geometry_msgs/msg/Twist`` alike, as the latter."""
    parts = msgtype.split("/")
    return f"{parts[0]}/msg/{parts[-1]}" if len(parts) == 2 else msgtype


def _topics(reader: Any) -> dict[str, str]:
    """The bag's topics and their message types."""
    return {c.topic: _type(c.msgtype) for c in reader.connections}


def _listing(topics: Mapping[str, str]) -> str:
    return ", ".join(f"{t} ({m})" for t, m in sorted(topics.items())) or "none"


def _check_sources(
    path: Path, topics: Mapping[str, str], sources: Mapping[str, Source]
) -> dict[str, Source]:
    """The sources the bag holds (an optional one it lacks is dropped); refuses a missing
    required topic (listing the bag's topics) and a topic of the wrong type."""
    out: dict[str, Source] = {}
    for role, source in sources.items():
        spec = ROLES[role]
        wanted = [source.topic] + (["/tf_static"] if source.frames else [])
        if not any(t in topics for t in wanted):
            if not spec.required and not source.asked:
                continue
            raise DemonstrationError(
                f"{path} has no topic {source.topic} (read as {role}: {spec.meaning}); its "
                f"topics are {_listing(topics)}; map one with --map TOPIC={role} (Python: "
                "topics={TOPIC: " + repr(role) + "})"
            )
        got = topics.get(source.topic, "tf2_msgs/msg/TFMessage")
        accepted = ("tf2_msgs/msg/TFMessage",) if source.frames else spec.types
        if got not in accepted:
            raise DemonstrationError(
                f"{path}: topic {source.topic} holds {got}, but {role} reads "
                f"{' or '.join(accepted)}; map a topic of that type with --map TOPIC={role}"
                + (" (or /tf:PARENT:CHILD=ee for the tool pose from /tf)" if role == "ee" else "")
            )
        out[role] = source
    return out


def _warn_undefined(path: Path, reader: Any) -> list[str]:
    """One warning naming the topics whose type has no definition: they are skipped."""
    known = reader.typestore.fielddefs
    skipped = sorted(
        {f"{c.topic} ({c.msgtype})" for c in reader.connections if c.msgtype not in known}
    )
    if skipped:
        log.warning(
            "%s: skipped %d topic(s) whose message type has no definition in the bag (nor among "
            "the standard ROS 2 types): %s",
            path,
            len(skipped),
            ", ".join(skipped),
        )
    return skipped


# -- transforms ----------------------------------------------------------------------------------
def _matrix(transform: Any) -> np.ndarray:
    """A geometry_msgs Transform (or Pose) as a 4x4 homogeneous matrix, parent <- child."""
    p = getattr(transform, "translation", None) or transform.position
    q = getattr(transform, "rotation", None) or transform.orientation
    out = np.eye(4)
    out[:3, :3] = quaternion_matrix(np.array([q.w, q.x, q.y, q.z]))
    out[:3, 3] = (p.x, p.y, p.z)
    return out


class _Frames:
    """The latest transform of every frame to its parent, and chains between frames."""

    def __init__(self) -> None:
        self.edges: dict[str, tuple[str, np.ndarray]] = {}

    def add(self, message: Any) -> set[str]:
        changed = set()
        for tr in message.transforms:
            child = tr.child_frame_id.lstrip("/")
            self.edges[child] = (tr.header.frame_id.lstrip("/"), _matrix(tr.transform))
            changed.add(child)
        return changed

    def _up(self, frame: str) -> list[tuple[str, np.ndarray]]:
        """The chain from ``frame`` to the root: (frame, root <- frame) at each step."""
        chain, pose = [(frame, np.eye(4))], np.eye(4)
        seen = {frame}
        while frame in self.edges:
            frame, link = self.edges[frame][0], self.edges[frame][1]
            pose = link @ pose
            if frame in seen:
                break
            seen.add(frame)
            chain.append((frame, pose))
        return chain

    def lookup(self, parent: str, child: str) -> np.ndarray | None:
        """parent <- child, or None when the frames are not connected."""
        parent, child = parent.lstrip("/"), child.lstrip("/")
        down = dict(self._up(parent))
        for frame, pose in self._up(child):
            if frame in down:
                return np.linalg.inv(down[frame]) @ pose
        return None


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


# -- reading the streams -------------------------------------------------------------------------
@dataclass
class _Stream:
    times: list[float]
    values: list[Any]


def _read(reader: Any, topics: Iterable[str], start: int) -> dict[str, _Stream]:
    """Every message of ``topics``, deserialized, with its receive time [s from ``start``]."""
    wanted = set(topics)
    connections = [c for c in reader.connections if c.topic in wanted]
    out = {t: _Stream([], []) for t in wanted}
    for connection, stamp, raw in reader.messages(connections=connections):
        stream = out[connection.topic]
        stream.times.append((stamp - start) * 1e-9)
        stream.values.append(reader.deserialize(raw, connection.msgtype))
    return out


def _twist(messages: Sequence[Any]) -> np.ndarray:
    """(n, 6) vx, vy, vz, wx, wy, wz of Twist or TwistStamped messages."""
    rows = []
    for m in messages:
        tw = getattr(m, "twist", m)
        rows.append(
            (tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z)
        )
    return np.asarray(rows, dtype=float).reshape(-1, 6)


def _pose_of(message: Any) -> Any:
    """The geometry_msgs/Pose of an Odometry or a PoseStamped."""
    pose = message.pose
    return getattr(pose, "pose", pose)


def _mount(
    reader: Any, start: int, static: _Frames, base: str, frame: str
) -> tuple[np.ndarray | None, dict[str, Any]]:
    """base <- laser from /tf_static, else the first /tf that connects them, else None."""
    found = static.lookup(base, frame)
    source = "/tf_static"
    if found is None and "/tf" in _topics(reader):
        dynamic = _Frames()
        dynamic.edges.update(static.edges)
        for message in _read(reader, ["/tf"], start)["/tf"].values:
            dynamic.add(message)
            found = dynamic.lookup(base, frame)
            if found is not None:
                source = "/tf"
                break
    if found is None:
        log.warning(
            "no transform from %s to the laser frame %s in /tf_static or /tf: the laser is "
            "taken as mounted at the robot centre, facing forward",
            base,
            frame,
        )
        return None, {"parent": base, "child": frame, "source": "assumed (no transform)"}
    yaw = math.atan2(found[1, 0], found[0, 0])
    return found, {
        "parent": base,
        "child": frame,
        "source": source,
        "xyz": [round(float(v), 6) for v in found[:3, 3]],
        "yaw": round(yaw, 6),
    }


# -- the two kinds -------------------------------------------------------------------------------
def _rate(rate: Any) -> float:
    if (
        isinstance(rate, bool)
        or not isinstance(rate, int | float | np.integer | np.floating)
        or not math.isfinite(rate)
        or not 0 < rate <= MAX_RATE
    ):
        raise ParameterError(
            f"rate must be a number of rows per second in (0, {MAX_RATE:g}] Hz, got {shown(rate)}",
            param="rate",
        )
    return float(rate)


def _timeout_check(
    path: Path,
    topic: str,
    t: np.ndarray,
    cmd_times: np.ndarray,
    commands: np.ndarray,
    odom: _Stream | None,
    timeout: float | None,
) -> dict[str, Any]:
    """How many rows the timeout stopped, and in how many of them the odometry says the robot
    was still moving (then its driver holds commands: one warning)."""
    if timeout is None or not len(cmd_times):
        return {"stopped_rows": 0}
    held = hold(t, cmd_times, commands)
    stopped = np.any(held != 0.0, axis=1) & np.all(
        hold(t, cmd_times, commands, timeout) == 0.0, axis=1
    )
    figures: dict[str, Any] = {"stopped_rows": int(stopped.sum())}
    if odom is None or not stopped.any() or not hasattr(odom.values[0], "twist"):
        return figures
    measured = _twist([m.twist.twist for m in odom.values])
    speed = measured[previous(t, np.asarray(odom.times)), :]
    moving = (np.abs(speed[:, 0]) > _MOVING_V) | (np.abs(speed[:, 5]) > _MOVING_OMEGA)
    figures["moving_rows"] = int((stopped & moving).sum())
    if figures["moving_rows"] > 0.5 * figures["stopped_rows"]:
        log.warning(
            "%s: %d rows fall more than %g s after the last %s command and were set to stop, "
            "but the odometry shows the robot moving in %d of them: its driver holds the last "
            "command; import with cmd_timeout=None (--cmd-timeout none) to hold it",
            path,
            figures["stopped_rows"],
            timeout,
            topic,
            figures["moving_rows"],
        )
    return figures


def _mobile(
    path: Path,
    reader: Any,
    sources: Mapping[str, Source],
    rate: float,
    cmd_timeout: float | None,
    repertoire: Sequence[Primitive],
    heading_gain: float,
) -> tuple[dict[str, Any], dict[str, Any]]:
    start = reader.start_time
    cmd, scan, odom = (sources[r].topic for r in ("cmd", "obs.laser", "pose"))
    wanted = {cmd, scan, odom} | ({"/tf_static"} & set(_topics(reader)))
    streams = _read(reader, wanted, start)
    for role in ("obs.laser", "pose"):
        if not streams[sources[role].topic].times:
            raise DemonstrationError(
                f"{path}: topic {sources[role].topic} ({role}) holds no messages; record it "
                f"or map another topic with --map TOPIC={role}"
            )
    static = _Frames()
    for message in streams.get("/tf_static", _Stream([], [])).values:
        static.add(message)
    first_odom = streams[odom].values[0]
    base = (getattr(first_odom, "child_frame_id", "") or "base_link").lstrip("/")
    laser_frame = streams[scan].values[0].header.frame_id
    mount, how = _mount(reader, start, static, base, laser_frame)
    laser = clean_scans(str(path), streams[scan].values, mount, how)

    t = grid((reader.end_time - start) * 1e-9, rate)
    cmd_times = np.asarray(streams[cmd].times)
    twists = _twist(streams[cmd].values)
    commands = twists[:, [0, 5]]
    held = hold(t, cmd_times, commands, cmd_timeout)
    figures = _timeout_check(path, cmd, t, cmd_times, commands, streams[odom], cmd_timeout)
    scan_rows = previous(t, np.asarray(streams[scan].times))
    odom_poses = [_pose_of(m) for m in streams[odom].values]
    xyt = np.array([(p.position.x, p.position.y, _yaw(p.orientation)) for p in odom_poses])
    poses = interpolate(t, np.asarray(streams[odom].times), xyt, angles=[2])

    votes, inactive = scan_votes(repertoire, laser, scan_rows, t, poses, {"laser"})
    direction = np.array([command_vector(Command(v, w), heading_gain) for v, w in held])
    columns: dict[str, Any] = {
        "t": t,
        "pose.x": poses[:, 0],
        "pose.y": poses[:, 1],
        "pose.theta": poses[:, 2],
        "cmd.v": held[:, 0],
        "cmd.omega": held[:, 1],
        "cmd.x": direction[:, 0],
        "cmd.y": direction[:, 1],
        **votes,
        "obs.laser": list_array(laser.ranges[scan_rows].astype(np.float32)),
    }
    scan_times = np.asarray(streams[scan].times)
    meta = {
        "kind": NAV.kind,
        "robot": "unknown",
        "world": str(getattr(first_odom.header, "frame_id", "") or "odom"),
        "world_source": str(path),
        "targets": [],
        "heading_gain": heading_gain,
        "primitives": [{"name": p.name, "params": p.params()} for p in repertoire],
        "inactive_primitives": inactive,
        "sensors": {
            "laser": {
                "origin": [float(v) for v in laser.origin],
                "angles": [float(a) for a in laser.angles],
                "max_range": laser.max_range,
                "min_range": laser.min_range,
                "frame": laser.frame,
                "mount": laser.mount,
                "rate": float((len(scan_times) - 1) / max(scan_times[-1] - scan_times[0], 1e-9)),
                "invalid_share": round(laser.invalid, 4),
            }
        },
        "final_pose": [float(v) for v in poses[-1]],
    }
    lead = {
        role: round(max(streams[sources[role].topic].times[0], 0.0), 6)
        if streams[sources[role].topic].times
        else None
        for role in ("cmd", "obs.laser", "pose")
    }
    source = {"lead_in": lead, "cmd_timeout": cmd_timeout, "timeout": figures}
    return {"columns": columns, "schema": NAV.bind(primitive=[p.name for p in repertoire])}, {
        **meta,
        "rosbag": source,
    }


def _manipulator(
    path: Path, reader: Any, sources: Mapping[str, Source], rate: float, cmd_timeout: float | None
) -> tuple[dict[str, Any], dict[str, Any]]:
    start = reader.start_time
    ee = sources["ee"]
    wanted = {s.topic for r, s in sources.items() if r != "ee" or not s.frames}
    if ee.frames:
        wanted |= {"/tf", "/tf_static"} & set(_topics(reader))
    streams = _read(reader, wanted, start)
    t = grid((reader.end_time - start) * 1e-9, rate)
    columns: dict[str, Any] = {"t": t}
    # the tool pose: PoseStamped, or the chain PARENT <- CHILD at every /tf that moves it
    if ee.frames:
        frames, stamps, mats = _Frames(), [], []
        events = [
            (time, topic, k)
            for topic in ("/tf_static", "/tf")
            if topic in streams
            for k, time in enumerate(streams[topic].times)
        ]
        for time, topic, k in sorted(events, key=lambda e: e[0]):
            frames.add(streams[topic].values[k])
            found = frames.lookup(*ee.frames)
            if found is not None:
                stamps.append(time)
                mats.append(found)
        if not stamps:
            raise DemonstrationError(
                f"{path}: /tf and /tf_static never connect {ee.frames[0]} to {ee.frames[1]}; "
                "name two frames of the bag's tree in --map /tf:PARENT:CHILD=ee"
            )
        times = np.asarray(stamps)
        mat = np.asarray(mats)
        from scipy.spatial.transform import Rotation

        quat = Rotation.from_matrix(mat[:, :3, :3]).as_quat(scalar_first=True)
        position = mat[:, :3, 3]
    else:
        stream = streams[ee.topic]
        if not stream.times:
            raise DemonstrationError(f"{path}: topic {ee.topic} (ee) holds no messages")
        times = np.asarray(stream.times)
        poses = [m.pose for m in stream.values]
        position = np.array([(p.position.x, p.position.y, p.position.z) for p in poses])
        quat = np.array(
            [(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z) for p in poses]
        )
    flips = np.ones(len(quat))  # one hemisphere, so interpolation takes the short way
    flips[1:] = np.where(np.einsum("td,td->t", quat[1:], quat[:-1]) < 0, -1.0, 1.0)
    quat = quat * np.cumprod(flips)[:, None]
    pos = interpolate(t, times, position)
    q = interpolate(t, times, quat)
    q /= np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
    channels = {f"ee.{a}": pos[:, k] for k, a in enumerate("xyz")}
    channels.update({f"ee.q{a}": q[:, k] for k, a in enumerate("wxyz")})
    derived, notes = derive_velocities(t, channels)
    columns.update(channels)
    columns.update(derived)
    if "cmd" in sources:
        stream = streams[sources["cmd"].topic]
        twist = hold(t, np.asarray(stream.times), _twist(stream.values), cmd_timeout)
        for k, name in enumerate(("vx", "vy", "vz", "wx", "wy", "wz")):
            columns[f"cmd.{name}"] = twist[:, k]
    stream = streams[sources["wrench"].topic]
    if not stream.times:
        raise DemonstrationError(
            f"{path}: topic {sources['wrench'].topic} (wrench) holds no messages"
        )
    w = np.array(
        [
            (
                m.wrench.force.x,
                m.wrench.force.y,
                m.wrench.force.z,
                m.wrench.torque.x,
                m.wrench.torque.y,
                m.wrench.torque.z,
            )
            for m in stream.values
        ]
    )
    wrench = interpolate(t, np.asarray(stream.times), w)
    for k, name in enumerate(("fx", "fy", "fz", "tx", "ty", "tz")):
        columns[f"wrench.{name}"] = wrench[:, k]
    wrench_frame = stream.values[0].header.frame_id
    if "label" in sources and streams[sources["label"].topic].times:
        stream = streams[sources["label"].topic]
        index = np.searchsorted(np.asarray(stream.times), t, side="right") - 1
        texts = [m.data for m in stream.values]
        labels = [texts[i] if i >= 0 else None for i in index]
        columns["label"] = pa.array(labels, pa.string())
        sequence = [
            x for k, x in enumerate(labels) if x is not None and (k == 0 or labels[k - 1] != x)
        ]
    order = [c.name for c in MANIP.columns() if c.name in columns]
    meta: dict[str, Any] = {
        "robot": "unknown",
        "units": {"length": "m", "angle": "rad", "time": "s", "force": "N", "torque": "N m"},
        "sensors": {"wrist_ft": {"frame": wrench_frame, "topic": sources["wrench"].topic}},
        "derived": notes,
    }
    if "label" in columns:
        meta["labels"] = sequence  # the recorded label sequence, repeats collapsed
    if all(c.name in columns for c in MANIP.columns() if c.required):
        meta["kind"] = MANIP.kind
    return {"columns": {n: columns[n] for n in order}, "schema": MANIP}, meta


# -- the entry points ----------------------------------------------------------------------------
def read_rosbag(
    path: str | os.PathLike[str],
    rate: float = 10.0,
    topics: Mapping[str, str] | None = None,
    kind: Kind = "mobile",
    *,
    cmd_timeout: float | None = CMD_TIMEOUT,
    primitives: Sequence[Primitive] | None = None,
    heading_gain: float = HEADING_GAIN,
) -> Demonstration:
    """Read a rosbag2 folder (sqlite3 or MCAP) or a ROS 1 ``.bag`` as a demonstration.

    ``rate`` [Hz] is the row rate; ``topics`` maps a topic to the role it fills (replacing
    that role's default, see the module docstring); ``kind`` is ``"mobile"`` (a navigation
    demonstration with every primitive's votes) or ``"manipulator"``. ``cmd_timeout`` [s]: a
    row more than this after the last command takes zero (None: commands held until the
    next). ``primitives`` (default: the nine navigation primitives) are those whose votes are
    computed from the scans; ``heading_gain`` maps ``cmd.omega`` to ``cmd.x/y``.
    """
    rate = _rate(rate)
    if cmd_timeout is not None and (
        isinstance(cmd_timeout, bool)
        or not isinstance(cmd_timeout, int | float)
        or not math.isfinite(cmd_timeout)
        or cmd_timeout < 0
    ):
        raise ParameterError(
            f"cmd_timeout must be a number of seconds >= 0 or None, got {shown(cmd_timeout)}",
            param="cmd_timeout",
        )
    sources = _sources(kind, topics)
    path = Path(path)
    reader = _open(path)
    try:
        available = _topics(reader)
        sources = _check_sources(path, available, sources)
        skipped = _warn_undefined(path, reader)
        for source in sources.values():
            if (
                source.topic in available
                and available[source.topic] not in reader.typestore.fielddefs
            ):
                raise DemonstrationError(
                    f"{path}: topic {source.topic} has the type {available[source.topic]}, "
                    "which the bag does not define; record the bag with its type definitions"
                )
        if reader.message_count == 0:
            raise DemonstrationError(f"{path} holds no messages; record a longer bag")
        repertoire = list(primitives) if primitives is not None else [make(n) for n in names()]
        if kind == "mobile":
            built, meta = _mobile(
                path, reader, sources, rate, cmd_timeout, repertoire, heading_gain
            )
        else:
            built, meta = _manipulator(path, reader, sources, rate, cmd_timeout)
        storage = _storage(path)
        extra = meta.pop("rosbag", {})
        meta = {
            "format": FORMAT,
            "rate": rate,
            # a recording's teacher: a name (navigation), an object with a name (manipulator)
            "teacher": f"rosbag:{path.name}"
            if kind == "mobile"
            else {"name": f"rosbag:{path.name}"},
            "seed": None,
            **meta,
            "source": {
                "path": str(path),
                "storage": storage,
                "start_time_ns": int(reader.start_time),
                "duration": (reader.end_time - reader.start_time) * 1e-9,
                "topics": {r: s.label for r, s in sources.items()},
                "skipped_topics": skipped,
                "clock": "bag receive time",
                **extra,
            },
            **provenance(),
        }
        if kind == "mobile":
            meta.setdefault("units", {"length": "m", "angle": "rad", "time": "s"})
    finally:
        reader.close()
    demo = Demonstration.from_columns(built["columns"], meta, built["schema"])
    demo.validate()
    log.info("%s: imported %d rows at %g Hz from %s", path, len(demo), rate, storage)
    return demo


def _storage(path: Path) -> str:
    """``ros1`` for a ROS 1 bag, ``mcap`` for a bare MCAP file, else the rosbag2 storage
    plugin named in the folder's metadata.yaml (``sqlite3``, ``mcap``)."""
    if path.is_file():
        return "mcap" if path.suffix == ".mcap" else "ros1"
    try:
        text = (path / "metadata.yaml").read_text(errors="replace")
    except OSError:
        return "rosbag2"
    for line in text.splitlines():
        if "storage_identifier:" in line:
            return line.split(":", 1)[1].strip().strip("'\"") or "rosbag2"
    return "rosbag2"


def import_rosbag(
    bag: str | os.PathLike[str],
    out: str | os.PathLike[str],
    rate: float = 10.0,
    mapping: Mapping[str, str] | Sequence[str] | None = None,
    kind: Kind = "mobile",
    *,
    cmd_timeout: float | None = CMD_TIMEOUT,
) -> Demonstration:
    """``repertoire import rosbag``: read ``bag`` and write it to ``out`` (Parquet).

    ``mapping`` is topic -> role, or the CLI's ``["TOPIC=ROLE", ...]``.
    """
    if mapping is not None and not isinstance(mapping, Mapping):
        mapping = parse_topic_args(list(mapping))
    demo = read_rosbag(bag, rate=rate, topics=mapping, kind=kind, cmd_timeout=cmd_timeout)
    demo.write(out)
    return demo


def import_summary(demo: Demonstration) -> dict[str, Any]:
    """What ``repertoire import rosbag`` prints: rows, rate, the bag's span and storage, the
    topic of each role, what was skipped, and (mobile) the inactive primitives."""
    source = demo.meta.get("source", {})
    out: dict[str, Any] = {
        "rows": len(demo),
        "rate": demo.rate,
        "duration_s": round(float(source.get("duration", 0.0)), 3),
        "storage": source.get("storage"),
        "topics": source.get("topics", {}),
        "skipped_topics": source.get("skipped_topics", []),
    }
    if "inactive_primitives" in demo.meta:
        out["inactive_primitives"] = [p["name"] for p in demo.meta["inactive_primitives"]]
    if "timeout" in source:
        out["cmd_timeout"] = source.get("cmd_timeout")
        out["stopped_rows"] = source["timeout"].get("stopped_rows", 0)
    return out
