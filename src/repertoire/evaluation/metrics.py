"""Metrics of a navigation style, measured the way the behavior-fusion paper judges its results.

The paper (section V) shows a learned style by which side of a corridor the robot keeps to,
which branch it takes at a T-junction, whether it reaches the goal, and how it pulls away from
the wall once it sees the goal. Each function here measures one of these on any run: the
Demonstration a recording left behind, plus the World it ran in.

    >>> from repertoire.demonstration.record import NavLog, Recorder, navigation_repertoire
    >>> from repertoire.demonstration.teachers import make_teacher
    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.world.worlds import load_world
    >>> world = load_world("t-junction")      # stem x 7..9 m, crossbar y 8.2..10.2 m
    >>> recorder = Recorder(DiffDriveRobot(world), NavLog(navigation_repertoire()))
    >>> demo = recorder.record(make_teacher("keep-right"), steps=300, seed=0,
    ...                        start=world.start).demonstration
    >>> side_preference(world.grid, demo.poses())["side"]
    'right'
    >>> turn_choice(demo.poses(), (8.0, 9.2))  # the junction centre: mid-stem, mid-crossbar
    'right'
    >>> score_run(world, demo, junction=(8.0, 9.2))["turn"]
    'right'

Conventions: the lateral offset is positive left of the corridor's centre line, seen in the
direction of travel; turns are positive to the left (counter-clockwise), as everywhere in the
package.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from repertoire.behaviors.policy import FusionPolicy
from repertoire.demonstration.dataset import Demonstration
from repertoire.errors import ParameterError
from repertoire.world.geometry import wrap_angle
from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import PIONEER_3DX, RobotSpec
from repertoire.world.trajectory import goal_distance, min_clearance, path_length
from repertoire.world.worlds import World

log = logging.getLogger(__name__)

# Rays across the corridor fan out this far either side of the perpendicular; the nearest hit
# on each side is the perpendicular wall distance even when the travel direction is this skewed.
_FAN = np.radians(np.arange(-25.0, 25.1, 5.0))
_TANGENT_SPAN = 0.5  # [m] of path either side of a pose that set its direction of travel
_STRAIGHT = math.radians(45.0)  # |turn| up to this is "straight"
_BACK = math.radians(135.0)  # |turn| beyond this is "back" (the robot turned round)
_JUNCTION_RADIUS = 1.5  # [m] circle around a junction centre that counts as in it
_FIRST_TURN = math.radians(30.0)  # a heading change this large is a decision, not a weave
_SIDE_BEAM = math.radians(60.0)  # laser beams at least this far off the axis look at side walls
_ZERO = 1e-9


# -- side of the corridor --------------------------------------------------------------------------
def lateral_offset(
    grid: OccupancyGrid,
    poses: np.ndarray,
    *,
    max_width: float = 4.0,
    probe: float = 0.6,
    width_tolerance: float = 0.1,
) -> np.ndarray:
    """Per pose, the signed offset [m] from the corridor centre line (+ left), NaN off corridors.

    Across the direction of travel (the path's chord over 0.5 m either side of the pose, theta
    where the robot hardly moved) a fan of rays within 25 deg of the perpendicular is cast to
    each side; the nearest hit is the wall distance d_left or d_right, and the offset is
    (d_right - d_left) / 2. A pose counts as in a corridor when the width d_left + d_right is
    below ``max_width`` and the width measured ``probe`` metres ahead and behind along the
    direction of travel differs from it by at most ``width_tolerance``: rooms, halls, junctions
    and doorways opposite the robot give NaN. Near the edge of an opening the fan still finds
    the wall, so the offset there is off by at most ``width_tolerance / 2``. One raycast call
    covers every pose.
    """
    poses = _poses(poses)
    if not len(poses):
        return np.zeros(0)
    heading = _travel_heading(poses)
    along = np.column_stack((np.cos(heading), np.sin(heading)))
    shifts = np.array([0.0, probe, -probe])
    origins = poses[None, :, :2] + shifts[:, None, None] * along[None]  # (3, T, 2)
    sides = np.array([np.pi / 2, -np.pi / 2])
    angles = heading[:, None, None] + sides[None, :, None] + _FAN[None, None, :]  # (T, 2, F)
    ranges = grid.raycast(origins[:, :, None, None, :], angles[None], max_width)  # (3, T, 2, F)
    nearest = ranges.min(axis=-1)
    d_left, d_right = nearest[..., 0], nearest[..., 1]
    width = d_left + d_right
    corridor = (
        (width[0] < max_width)
        & (d_left[0] > 0.0)
        & (d_right[0] > 0.0)
        & (np.ptp(width, axis=0) <= width_tolerance)
    )
    return np.where(corridor, (d_right[0] - d_left[0]) / 2, np.nan)


def side_preference(
    grid: OccupancyGrid, poses: np.ndarray, *, deadband: float = 0.1, max_width: float = 4.0
) -> dict[str, Any]:
    """Which side of the corridor a run keeps to, from its corridor samples (JSON-ready).

    Returns the median ``lateral_offset`` (``median_offset_m``), the fraction of samples right
    of the centre line (``right_fraction``), their number (``samples``) and ``side``: "right"
    when the median is below -``deadband``, "left" above ``deadband``, "center" in between,
    "none" without a single corridor sample.
    """
    offsets = lateral_offset(grid, poses, max_width=max_width)
    offsets = offsets[np.isfinite(offsets)]
    if not len(offsets):
        return {"side": "none", "median_offset_m": None, "right_fraction": None, "samples": 0}
    median = float(np.median(offsets))
    side = "right" if median < -deadband else "left" if median > deadband else "center"
    return {
        "side": side,
        "median_offset_m": median,
        "right_fraction": float(np.mean(offsets < 0.0)),
        "samples": len(offsets),
    }


# -- junctions -------------------------------------------------------------------------------------
def turn_choice(
    poses: np.ndarray,
    junction: tuple[float, float],
    *,
    radius: float = _JUNCTION_RADIUS,
    approach_heading: float | None = None,
) -> str:
    """The branch a run took at ``junction``: "left", "right", "straight", "back" or "none".

    On the first visit to the circle of ``radius`` around the junction, the approach heading
    (``approach_heading``, else the path's direction over its last 0.5 m before entering, else
    theta) is compared with the bearing from the junction to the point where the path leaves
    the circle, or to the final position if the run ends inside. Turned by more than 45 deg
    counter-clockwise is "left", clockwise "right", more than 135 deg either way "back"
    (a U-turn). "none": the path never enters the circle, or ends within a quarter of
    ``radius`` of the junction, undecided. For the "t-junction" world pass (8.0, 9.2).
    """
    poses = _poses(poses)
    centre = np.asarray(junction, dtype=float)
    if not (radius > 0.0 and math.isfinite(radius)) or centre.shape != (2,):
        raise ParameterError(
            f"turn_choice needs a junction (x, y) and a radius > 0 m, got "
            f"{junction!r} and {radius!r}"
        )
    distance = np.hypot(poses[:, 0] - centre[0], poses[:, 1] - centre[1])
    inside = distance <= radius
    if not inside.any():
        return "none"
    entry = int(np.argmax(inside))
    left_at = np.flatnonzero(~inside[entry:])
    if len(left_at):
        leave = entry + int(left_at[0])
    else:
        leave = len(poses) - 1
        if distance[leave] < radius / 4:
            return "none"
    heading_in = _approach(poses, entry) if approach_heading is None else float(approach_heading)
    out = poses[leave, :2] - centre
    turn = wrap_angle(math.atan2(out[1], out[0]) - heading_in)
    if abs(turn) > _BACK:
        return "back"
    if abs(turn) <= _STRAIGHT:
        return "straight"
    return "left" if turn > 0.0 else "right"


def first_turn(poses: np.ndarray, *, threshold: float = _FIRST_TURN) -> str:
    """Which way the robot first turns by more than ``threshold`` from its start heading.

    "left" (counter-clockwise), "right", or "none" if theta never strays that far. A run's
    first decision, which ``turn_choice`` cannot see when the robot decides inside the junction
    circle and then loops: a strong side preference started in the middle of a T turns its way
    and then takes the stem, the next opening on that side, round the stem's corner.
    """
    poses = _poses(poses)
    if not (threshold > 0.0 and math.isfinite(threshold)):
        raise ParameterError(f"first_turn needs a threshold > 0 rad, got {threshold!r}")
    deviation = np.unwrap(poses[:, 2]) - poses[0, 2]
    beyond = np.flatnonzero(np.abs(deviation) > threshold)
    if not len(beyond):
        return "none"
    return "left" if deviation[beyond[0]] > 0.0 else "right"


# -- the goal --------------------------------------------------------------------------------------
def goal_reached(poses: np.ndarray, goal: tuple[float, float], radius: float = 0.5) -> bool:
    """Whether the robot's centre came within ``radius`` [m] of ``goal`` (the recorder's test)."""
    poses = np.asarray(poses, dtype=float)
    if not poses.size:
        return False
    return bool(np.any(goal_distance(poses.reshape(-1, poses.shape[-1]), goal) <= radius))


def pulls_toward_goal(
    demo: Demonstration,
    goal_color: str = "green",
    *,
    window: float = 2.0,
    margin: float = 0.05,
    near: float = 4.0,
) -> dict[str, Any]:
    """Whether the robot leaves the wall and turns to the goal once it sees it (paper Fig. 2).

    At the first row whose camera sees a ``goal_color`` blob (time t0), compares the wall
    clearance (the nearest laser range at least 60 deg off the axis) averaged over
    [t0 - window, t0) with that over the ``window`` seconds up to the robot's first coming within
    ``near`` metres of the goal (over (t0, t0 + window] if it never does): the pull toward a
    goal seen far away builds up on the way, so the second window is where it shows. Also the
    heading error to the goal, |bearing of the goal from the pose|, at t0 and at the end of the
    second window. The goal is the ``goal_color`` target in the metadata nearest the robot,
    else the point the first detection puts it at. ``pulls_away``: clearance grew by more than
    ``margin`` [m]; None when the goal is seen from the first row (no "before").
    """
    empty: dict[str, Any] = {
        "detected": False,
        "t_detect_s": None,
        "wall_clearance_before_m": None,
        "wall_clearance_after_m": None,
        "clearance_gain_m": None,
        "heading_error_at_detection_rad": None,
        "heading_error_after_rad": None,
        "pulls_away": None,
        "turns_toward_goal": None,
    }
    blobs = demo.blobs()
    seen = [next((b for b in row if b["color"] == goal_color), None) for row in blobs]
    first = next((i for i, blob in enumerate(seen) if blob is not None), None)
    if first is None:
        return empty
    t = demo.column("t")
    poses = demo.poses()
    t0 = float(t[first])
    blob = seen[first]
    assert blob is not None  # ``first`` is the first row whose camera sees the goal
    goal = _goal_position(demo, goal_color, poses[first], blob)
    distance = np.hypot(poses[:, 0] - goal[0], poses[:, 1] - goal[1])
    close = np.flatnonzero((t > t0) & (distance <= near))
    t1 = float(t[close[0]]) if len(close) else t0 + window
    side = _side_clearance(demo)
    before = side[(t >= t0 - window) & (t < t0)]
    after = side[(t > max(t0, t1 - window)) & (t <= t1)]
    clearance_before = float(before.mean()) if len(before) else None
    clearance_after = float(after.mean()) if len(after) else None
    gain = (
        clearance_after - clearance_before
        if clearance_before is not None and clearance_after is not None
        else None
    )
    later = int(np.flatnonzero(t <= t1)[-1])
    error_at = _heading_error(poses[first], goal)
    error_after = _heading_error(poses[later], goal) if later > first else None
    return {
        "detected": True,
        "t_detect_s": t0,
        "wall_clearance_before_m": clearance_before,
        "wall_clearance_after_m": clearance_after,
        "clearance_gain_m": gain,
        "heading_error_at_detection_rad": error_at,
        "heading_error_after_rad": error_after,
        "pulls_away": None if gain is None else bool(gain > margin),
        "turns_toward_goal": None if error_after is None else bool(error_after < error_at),
    }


def goal_pull_over_control(
    grid: OccupancyGrid,
    run: Demonstration,
    control: Demonstration,
    goal_color: str = "green",
    *,
    window: float | None = None,
    near: float = 2.0,
    margin: float = 0.1,
) -> dict[str, Any]:
    """How far from the walls the goal draws the robot, against the same run without the goal.

    ``control`` is ``run`` repeated with the goal taken out of the world (same start, same
    seed), so the two coincide until the goal first comes into view at t0, and whatever
    differs after is the goal's doing, not the map's (a door or a corridor's end draws a
    wall follower off the wall too, goal or not). Compares the robot centre's distance to the
    nearest obstacle (``grid.clearance``) averaged over the approach: from t0 until the run
    comes within ``near`` metres of the goal (or ends), at most ``window`` seconds if given.
    ``pulls_away``: the run's clearance exceeds the control's by more than ``margin`` [m]; None
    when the goal is never seen, or is seen from the first row (no "before").
    ``clearance_at_detection_m`` says how near a wall the robot was when it saw the goal, and
    ``paired`` whether the two runs were at the same place (within 1 cm) at t0, as they must be
    for the comparison to mean anything.
    """
    result: dict[str, Any] = {
        "detected": False,
        "t_detect_s": None,
        "paired": None,
        "clearance_at_detection_m": None,
        "clearance_with_goal_m": None,
        "clearance_without_goal_m": None,
        "pull_m": None,
        "pulls_away": None,
    }
    blobs = run.blobs()
    first = next(
        (i for i, row in enumerate(blobs) if any(b["color"] == goal_color for b in row)), None
    )
    if first is None:
        return result
    t = run.column("t")
    t0 = float(t[first])
    result.update(detected=True, t_detect_s=t0)
    if first == 0 or first >= len(control):
        return result
    poses, others = run.poses(), control.poses()
    result["paired"] = bool(np.hypot(*(poses[first, :2] - others[first, :2])) <= 0.01)
    result["clearance_at_detection_m"] = float(grid.clearance(poses[first : first + 1, :2])[0])
    goal = _goal_position(
        run, goal_color, poses[first], next(b for b in blobs[first] if b["color"] == goal_color)
    )
    distance = np.hypot(poses[:, 0] - goal[0], poses[:, 1] - goal[1])
    close = np.flatnonzero((t > t0) & (distance <= near))
    t1 = min(
        math.inf if window is None else t0 + window, float(t[close[0]]) if len(close) else math.inf
    )
    rows = np.flatnonzero((t > t0) & (t <= t1))
    rows = rows[rows < len(control)]
    if not len(rows):
        return result
    with_goal = float(grid.clearance(poses[rows, :2]).mean())
    without = float(grid.clearance(others[rows, :2]).mean())
    result.update(
        clearance_with_goal_m=with_goal,
        clearance_without_goal_m=without,
        pull_m=with_goal - without,
        pulls_away=bool(with_goal - without > margin),
    )
    return result


def collisions(demo: Demonstration) -> int:
    """How many times the robot hit something: runs of True rows in the ``collision`` column.

    Steps spent pushing against the same wall count once, as ``DiffDriveRobot.collisions``
    does; ``collision_steps`` counts the rows. Row i records the step into pose i, so a
    collision on the very last step is not in the table (``Run.collisions`` has it).
    """
    hit = demo.column("collision").astype(bool)
    starts = hit & ~np.concatenate(([False], hit[:-1]))
    return int(np.count_nonzero(starts))


def collision_steps(demo: Demonstration) -> int:
    """How many control steps ended in a collision (True rows of the ``collision`` column)."""
    return int(np.count_nonzero(demo.column("collision")))


# -- the policy against the demonstration ----------------------------------------------------------
def command_agreement(policy: FusionPolicy, demo: Demonstration) -> float:
    """Mean cosine between the policy's fused direction and the demonstrated one, over the run.

    The policy fuses the demonstration's recorded votes and preconditions of its primitives
    (``FusionPolicy.weights_table``, as ``fuse_votes`` does row by row); the demonstrated
    direction is (cmd.x, cmd.y). Rows where the fused vector is zero or the teacher stood still
    (v = omega = 0) have no direction and are skipped; NaN when no row is left. 1 means the
    policy would have steered exactly like the teacher. The votes are the ones recorded, so they
    were made with the recording's primitive parameters; a mismatch with the policy's is logged
    as a warning.
    """
    names = policy.names
    votes = np.stack([demo.votes(name) for name in names], axis=1)  # (T, N, 2)
    active = np.column_stack([demo.active(name) for name in names]).reshape(len(demo), len(names))
    shown = np.column_stack((demo.column("cmd.x"), demo.column("cmd.y")))
    moving = np.any(demo.commands() != 0.0, axis=1)
    _warn_on_parameter_mismatch(policy, demo)
    if not len(demo):
        return float("nan")
    fused = np.einsum("tn,tnk->tk", policy.weights_table(active, votes), votes)
    fused_norm = np.hypot(fused[:, 0], fused[:, 1])
    shown_norm = np.hypot(shown[:, 0], shown[:, 1])
    valid = (fused_norm > _ZERO) & (shown_norm > _ZERO) & moving & np.isfinite(fused_norm)
    if not valid.any():
        log.warning(
            "%s: no row where both the policy and the teacher give a direction; "
            "command agreement is NaN",
            demo.name,
        )
        return float("nan")
    cosine = np.sum(fused[valid] * shown[valid], axis=1) / (fused_norm[valid] * shown_norm[valid])
    return float(np.mean(cosine))


# -- everything at once ----------------------------------------------------------------------------
def score_run(
    world: World,
    demo: Demonstration,
    *,
    junction: tuple[float, float] | None = None,
    goal: tuple[float, float] | None = None,
    policy: FusionPolicy | None = None,
    control: Demonstration | None = None,
    spec: RobotSpec = PIONEER_3DX,
    goal_radius: float = 0.5,
) -> dict[str, Any]:
    """Every metric of one run in a JSON-ready dict (floats rounded to mm / mrad, NaN as None).

    The goal is ``goal``, else the world's targets (reached: any of them); ``reached_goal``
    is None without either. Goal, path length and clearance use the poses plus the pose after
    the last command (``meta["final_pose"]`` when recorded, else dead-reckoned over one control
    period), since the recorder stops right after the step that reaches the goal; so they match
    ``Run.summary()``. ``turn`` appears with ``junction``, and ``first_turn`` too when the run
    starts inside the junction's circle (its decision is then made there);
    ``command_agreement`` with ``policy``; ``goal_pull`` (``pulls_toward_goal``) when the
    camera and laser were logged; ``goal_pull_over_control`` (``goal_pull_over_control``) with
    ``control``, the same run driven without the goal.
    """
    demo.require_rows(1)
    poses = demo.poses()
    path = np.vstack((poses, _end_pose(demo)[None]))
    goals = [(goal[0], goal[1])] if goal is not None else [(t.x, t.y) for t in world.targets]
    side = side_preference(world.grid, poses)
    score: dict[str, Any] = {
        "world": world.name,
        "steps": len(demo),
        "reached_goal": any(goal_reached(path, g, goal_radius) for g in goals) if goals else None,
        "final_goal_distance_m": (
            min(float(goal_distance(path[-1:], g)[0]) for g in goals) if goals else None
        ),
        "collisions": collisions(demo) if demo.has("collision") else None,
        "collision_steps": collision_steps(demo) if demo.has("collision") else None,
        "path_length_m": path_length(path),
        "min_clearance_m": min_clearance(world.grid, path, spec),
        "median_lateral_offset_m": side["median_offset_m"],
        "right_fraction": side["right_fraction"],
        "corridor_samples": side["samples"],
        "side": side["side"],
    }
    if junction is not None:
        score["turn"] = turn_choice(poses, junction)
        if math.dist(poses[0, :2], junction) <= _JUNCTION_RADIUS:  # a start in the junction
            score["first_turn"] = first_turn(poses)
    if policy is not None:
        score["command_agreement"] = command_agreement(policy, demo)
    if demo.has("obs.blobs") and demo.has("obs.laser") and demo.has("t"):
        score["goal_pull"] = pulls_toward_goal(demo, _goal_color(world, demo))
    if control is not None and demo.has("obs.blobs") and demo.has("t"):
        score["goal_pull_over_control"] = goal_pull_over_control(
            world.grid, demo, control, _goal_color(world, demo)
        )
    return _json_ready(score)


# -- helpers ---------------------------------------------------------------------------------------
def _poses(poses: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """``poses`` as a (T, 3) float array, or ParameterError saying what shape is needed."""
    array = np.asarray(poses, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ParameterError(
            f"poses must be a (T, 3) array of x, y, theta rows, got shape "
            f"{array.shape}; pass demo.poses()"
        )
    return array


def _travel_heading(poses: np.ndarray, span: float = _TANGENT_SPAN) -> np.ndarray:
    """Per pose, the direction of the path chord over ``span`` metres either side; theta if static.

    A chord smooths the weave of wall following and slalom, which a single theta would keep.
    """
    xy = poses[:, :2]
    step = np.hypot(*np.diff(xy, axis=0).T) if len(xy) > 1 else np.zeros(0)
    s = np.concatenate(([0.0], np.cumsum(step)))
    ahead = np.minimum(np.searchsorted(s, s + span, side="left"), len(s) - 1)
    behind = np.maximum(np.searchsorted(s, s - span, side="right") - 1, 0)
    chord = xy[ahead] - xy[behind]
    moved = np.hypot(chord[:, 0], chord[:, 1]) > 0.25 * span
    return np.where(moved, np.arctan2(chord[:, 1], chord[:, 0]), poses[:, 2])


def _approach(poses: np.ndarray, entry: int) -> float:
    """Direction of the path over its last 0.5 m up to pose ``entry``; theta without such a path."""
    xy = poses[: entry + 1, :2]
    back = np.hypot(xy[:, 0] - xy[-1, 0], xy[:, 1] - xy[-1, 1])
    far = np.flatnonzero(back >= _TANGENT_SPAN)
    if not len(far):
        return float(poses[entry, 2])
    chord = xy[-1] - xy[far[-1]]
    return math.atan2(chord[1], chord[0])


def _side_clearance(demo: Demonstration) -> np.ndarray:
    """Per row, the nearest laser range [m] among beams at least 60 deg off the robot's axis."""
    laser = demo.laser()
    angles = demo.meta.get("sensors", {}).get("laser", {}).get("angles")
    if angles is None or len(angles) != laser.shape[1]:
        angles = np.linspace(-np.pi / 2, np.pi / 2, laser.shape[1])  # the SICK's 180 deg fan
    angles = np.asarray(angles, dtype=float)
    side = np.abs(angles) >= _SIDE_BEAM
    return laser[:, side].min(axis=1) if side.any() else laser.min(axis=1)


def _goal_position(
    demo: Demonstration, color: str, pose: np.ndarray, blob: dict[str, Any]
) -> np.ndarray:
    """The goal: the metadata's ``color`` target nearest ``pose``, else where ``blob`` puts it."""
    targets = [(t["x"], t["y"]) for t in demo.meta.get("targets", []) if t.get("color") == color]
    if targets:
        points = np.asarray(targets, dtype=float)
        return points[np.argmin(np.hypot(*(points - pose[:2]).T))]
    bearing = pose[2] + float(blob["bearing"])
    return pose[:2] + float(blob["range"]) * np.array([math.cos(bearing), math.sin(bearing)])


def _goal_color(world: World, demo: Demonstration) -> str:
    """The colour the recorded ``attract`` primitive looked for, else the world's goal colour."""
    for primitive in demo.meta.get("primitives", []):
        if primitive.get("name") == "attract" and primitive.get("params", {}).get("color"):
            return str(primitive["params"]["color"])
    return world.targets[0].color if world.targets else "green"


def _heading_error(pose: np.ndarray, goal: np.ndarray) -> float:
    """|angle| [rad] between the robot's heading and the direction to ``goal``."""
    return abs(wrap_angle(math.atan2(goal[1] - pose[1], goal[0] - pose[0]) - float(pose[2])))


def _end_pose(demo: Demonstration) -> np.ndarray:
    """The pose after the last command: recorded in the metadata, else one unicycle arc on."""
    final = demo.meta.get("final_pose")
    if final is not None and len(final) == 3:
        return np.asarray(final, dtype=float)
    if not (demo.has("cmd.v") and demo.has("cmd.omega")):
        return demo.poses()[-1]
    x, y, th = demo.poses()[-1]
    v, w = demo.commands()[-1]
    dt = 1.0 / demo.rate
    if abs(w) < _ZERO:
        return np.array([x + v * dt * math.cos(th), y + v * dt * math.sin(th), th])
    th1 = th + w * dt
    return np.array(
        [
            x + v / w * (math.sin(th1) - math.sin(th)),
            y - v / w * (math.cos(th1) - math.cos(th)),
            wrap_angle(th1),
        ]
    )


def _warn_on_parameter_mismatch(policy: FusionPolicy, demo: Demonstration) -> None:
    """Log when the recording's primitives had other parameters than the policy's."""
    recorded = {p.get("name"): p.get("params", {}) for p in demo.meta.get("primitives", [])}
    for primitive in policy.primitives:
        params = recorded.get(primitive.name)
        if params is not None and params != primitive.params():
            log.warning(
                "%s: primitive %r was recorded with parameters %s, the policy uses %s; "
                "its recorded votes may differ from the policy's",
                demo.name,
                primitive.name,
                params,
                primitive.params(),
            )


def _json_ready(value: Any) -> Any:
    """``value`` with floats rounded to 3 decimals, NaN and infinities as None, numpy as Python."""
    if isinstance(value, dict):
        return {key: _json_ready(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(item) for item in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return round(float(value), 3) if math.isfinite(value) else None
    return value
