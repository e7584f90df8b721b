"""Style metrics: exact on hand-drawn corridors and paths, and right about the real teachers.

The first half builds grids and poses by hand, so every expected value is known. The second
half records real runs of the scripted teachers and of a fusion policy and checks that the
metrics say what the paper's section V says about them.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
from repertoire.behaviors.primitive import make, names
from repertoire.demonstration.dataset import Demonstration, list_array
from repertoire.demonstration.record import NavLog, Recorder, Run, navigation_repertoire
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import DemonstrationError, ParameterError
from repertoire.evaluation.metrics import (
    collision_steps,
    collisions,
    command_agreement,
    first_turn,
    goal_pull_over_control,
    goal_reached,
    lateral_offset,
    pulls_toward_goal,
    score_run,
    side_preference,
    turn_choice,
)
from repertoire.world.grid import OccupancyGrid
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.worlds import World, load_world

CELL = 0.05
T_JUNCTION = (8.0, 9.2)  # the "t-junction" crossing: stem x 7..9 m meets bar y 8.2..10.2 m


# -- hand-drawn worlds and paths -------------------------------------------------------------------
def corridor_grid() -> OccupancyGrid:
    """A 2 m corridor along x (y 3..5, centre line y = 4) for x < 6, opening into a hall beyond.

    The corridor's north wall has a 1 m side opening at x 2.5..3.5 (a side corridor).
    """
    grid = OccupancyGrid.blank(12.0, 8.0, CELL)
    grid.fill_rect(0.0, 0.0, 6.0, 3.0)
    grid.fill_rect(0.0, 5.0, 2.5, 8.0)
    grid.fill_rect(3.5, 5.0, 6.0, 8.0)
    return grid


def line(
    start: tuple[float, float],
    end: tuple[float, float],
    theta: float | None = None,
    step: float = 0.04,
) -> np.ndarray:
    """Poses every ``step`` metres on a straight segment, heading along it unless ``theta``."""
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    n = max(2, round(float(np.hypot(*(b - a))) / step) + 1)
    xy = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    heading = math.atan2(*(b - a)[::-1]) if theta is None else theta
    return np.column_stack((xy, np.full(n, heading)))


def polyline(*points: tuple[float, float]) -> np.ndarray:
    """Poses along the segments through ``points``."""
    return np.vstack([line(a, b)[:-1] for a, b in itertools.pairwise(points)])


# -- lateral offset --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "y, heading, expected",
    [
        (4.5, 0.0, 0.5),  # heading east, north of the centre line: left of it
        (3.6, 0.0, -0.4),  # heading east, south: right
        (4.5, math.pi, -0.5),  # heading west, north: right, seen in the direction of travel
        (4.0, 0.0, 0.0),
    ],
)
def test_lateral_offset_is_exact_within_a_cell_and_positive_on_the_left(
    y: float, heading: float, expected: float
) -> None:
    xs = (4.0, 5.2) if heading == 0.0 else (5.2, 4.0)
    offsets = lateral_offset(corridor_grid(), line((xs[0], y), (xs[1], y)))
    assert np.all(np.isfinite(offsets))
    np.testing.assert_allclose(offsets, expected, atol=CELL)


def test_lateral_offset_follows_the_path_not_a_wrong_theta() -> None:
    poses = line((4.0, 4.5), (5.2, 4.5), theta=math.pi / 2)  # theta says north, the path goes east
    np.testing.assert_allclose(lateral_offset(corridor_grid(), poses), 0.5, atol=CELL)


def test_lateral_offset_holds_on_a_path_crossing_the_corridor_at_an_angle() -> None:
    poses = line((4.2, 3.7), (5.2, 4.2))  # 27 deg off the corridor axis
    offsets = lateral_offset(corridor_grid(), poses)
    assert np.all(np.isfinite(offsets))
    np.testing.assert_allclose(offsets, poses[:, 1] - 4.0, atol=CELL)


def test_a_single_standing_pose_uses_its_theta() -> None:
    offsets = lateral_offset(corridor_grid(), np.array([[4.5, 3.5, 0.0]]))
    np.testing.assert_allclose(offsets, [-0.5], atol=CELL)


def test_lateral_offset_is_nan_in_open_space_and_at_a_side_opening() -> None:
    grid = corridor_grid()
    hall = lateral_offset(grid, line((8.0, 4.0), (11.0, 4.0)))
    assert np.all(np.isnan(hall))
    path = line((0.5, 4.0), (5.0, 4.0))
    offsets = lateral_offset(grid, path)  # the map edge at x = 0 closes the corridor's end
    assert np.all(np.isnan(offsets[np.abs(path[:, 0] - 3.0) < 0.1]))  # facing the opening
    assert np.all(np.isfinite(offsets[(path[:, 0] > 1.4) & (path[:, 0] < 1.8)]))
    seen = np.isfinite(offsets)  # near its edges the fan still finds the wall
    np.testing.assert_allclose(offsets[seen], 0.0, atol=CELL + 1e-9)


def test_lateral_offset_rejects_poses_without_theta() -> None:
    with pytest.raises(ParameterError, match=r"\(T, 3\)"):
        lateral_offset(corridor_grid(), np.zeros((5, 2)))


def test_side_preference_summarises_corridor_samples() -> None:
    grid = corridor_grid()
    right = side_preference(grid, line((4.0, 3.6), (5.2, 3.6)))
    assert right["side"] == "right" and right["right_fraction"] == 1.0 and right["samples"] > 20
    assert right["median_offset_m"] == pytest.approx(-0.4, abs=CELL)
    assert side_preference(grid, line((4.0, 4.4), (5.2, 4.4)))["side"] == "left"
    assert side_preference(grid, line((4.0, 4.03), (5.2, 4.03)))["side"] == "center"
    assert side_preference(grid, line((8.0, 4.0), (11.0, 4.0))) == {
        "side": "none",
        "median_offset_m": None,
        "right_fraction": None,
        "samples": 0,
    }


# -- turn choice -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "exit_point, expected",
    [
        ((-3.0, 0.0), "left"),
        ((3.0, 0.0), "right"),
        ((0.0, 3.0), "straight"),
        ((0.3, -3.0), "back"),
    ],
)
def test_turn_choice_names_the_branch_taken(exit_point: tuple[float, float], expected: str) -> None:
    poses = polyline((0.0, -4.0), (0.0, 0.0), exit_point)
    assert turn_choice(poses, (0.0, 0.0)) == expected


def test_turn_choice_rounding_a_corner_at_a_wall_following_offset() -> None:
    # keep-right style: 0.5 m right of the stem's axis, then 0.5 m right of the east branch's.
    poses = polyline((0.5, -4.0), (0.5, -0.5), (4.0, -0.5))
    assert turn_choice(poses, (0.0, 0.0)) == "right"
    straight = polyline((0.5, -4.0), (0.5, 4.0))
    assert turn_choice(straight, (0.0, 0.0)) == "straight"


def test_turn_choice_of_a_run_ending_inside_uses_the_final_position() -> None:
    assert turn_choice(polyline((0.0, -4.0), (0.0, 0.0), (-1.0, 0.0)), (0.0, 0.0)) == "left"
    assert turn_choice(polyline((0.0, -4.0), (0.0, -0.1)), (0.0, 0.0)) == "none"


def test_turn_choice_is_none_when_the_junction_is_never_reached() -> None:
    assert turn_choice(line((5.0, -4.0), (5.0, 4.0)), (0.0, 0.0)) == "none"


def test_turn_choice_takes_a_given_approach_heading() -> None:
    poses = line((0.0, 0.0), (-3.0, 0.0))  # starts inside, leaves west
    assert turn_choice(poses, (0.0, 0.0), approach_heading=math.pi / 2) == "left"
    assert turn_choice(poses, (0.0, 0.0), approach_heading=math.pi) == "straight"


def test_first_turn_sees_the_decision_a_loop_in_the_junction_hides() -> None:
    # turns right in the middle of the T, then takes the stem and loops round to the west
    # branch, all inside the junction circle: turn_choice sees the exit, first_turn the decision.
    loop = polyline(
        (0.0, -0.6), (0.0, 0.0), (0.8, -0.2), (0.8, -1.0), (0.0, -1.2), (-0.4, -0.4), (-3.0, 0.0)
    )
    assert turn_choice(loop, (0.0, 0.0)) == "left"
    assert first_turn(loop) == "right"
    assert first_turn(polyline((0.0, -4.0), (0.0, 0.0), (-3.0, 0.0))) == "left"


def test_first_turn_ignores_a_weave_below_the_threshold() -> None:
    weave = line((0.0, 0.0), (4.0, 0.0))
    weave[:, 2] = 0.3 * np.sin(np.linspace(0.0, 6.0 * math.pi, len(weave)))
    assert first_turn(weave) == "none"
    assert first_turn(weave, threshold=0.2) == "left"
    with pytest.raises(ParameterError, match="threshold"):
        first_turn(weave, threshold=-1.0)


def test_turn_choice_rejects_a_bad_radius() -> None:
    with pytest.raises(ParameterError, match="radius"):
        turn_choice(line((0.0, -2.0), (0.0, 2.0)), (0.0, 0.0), radius=0.0)


# -- goal and collisions ---------------------------------------------------------------------------
def test_goal_reached_within_the_radius() -> None:
    poses = line((0.0, 0.0), (2.0, 0.0))
    assert goal_reached(poses, (2.3, 0.0))
    assert not goal_reached(poses, (2.6, 0.0))
    assert goal_reached(poses, (2.6, 0.0), radius=0.7)
    assert not goal_reached(np.zeros((0, 3)), (0.0, 0.0))


def test_collisions_counts_contacts_and_collision_steps_counts_rows() -> None:
    demo = Demonstration.from_columns({"collision": [False, True, True, False, True]}, {})
    assert collisions(demo) == 2 and collision_steps(demo) == 3
    first = Demonstration.from_columns({"collision": [True, True, False]}, {})
    assert collisions(first) == 1 and collision_steps(first) == 2
    assert collisions(Demonstration.from_columns({"collision": pa.array([], pa.bool_())}, {})) == 0


def synthetic_goal_run(detect_at: int = 30) -> Demonstration:
    """60 rows at 10 Hz driving east 0.3 m from a side wall; from row ``detect_at`` the goal
    at (6, 2) is seen and the robot steers for it, its side clearance growing to 0.9 m."""
    n = 60
    t = np.arange(n) / 10.0
    x = 0.04 * np.arange(n)
    theta = np.where(np.arange(n) < detect_at, 0.0, np.arctan2(2.0, 6.0 - x))
    clearance = np.where(np.arange(n) < detect_at, 0.3, 0.9)
    laser = np.full((n, 181), 8.0)
    laser[:, :20] = clearance[:, None]  # right-hand beams see the wall
    blobs = [
        [] if i < detect_at else [{"color": "green", "bearing": 0.1, "range": 5.0}]
        for i in range(n)
    ]
    columns = {
        "t": t,
        "pose.x": x,
        "pose.y": np.zeros(n),
        "pose.theta": theta,
        "obs.laser": list_array(laser),
        "obs.blobs": blobs,
    }
    meta = {"rate": 10.0, "targets": [{"x": 6.0, "y": 2.0, "color": "green"}]}
    return Demonstration.from_columns(columns, meta)


def test_pulls_toward_goal_compares_the_two_seconds_around_the_first_detection() -> None:
    result = pulls_toward_goal(synthetic_goal_run())
    assert result["detected"] and result["t_detect_s"] == pytest.approx(3.0)
    assert result["wall_clearance_before_m"] == pytest.approx(0.3)
    assert result["wall_clearance_after_m"] == pytest.approx(0.9)
    assert result["clearance_gain_m"] == pytest.approx(0.6)
    assert result["heading_error_at_detection_rad"] == pytest.approx(0.0, abs=1e-9)
    assert result["heading_error_after_rad"] == pytest.approx(0.0, abs=1e-9)
    assert result["pulls_away"] is True


def test_pulls_toward_goal_without_a_detection_says_so() -> None:
    result = pulls_toward_goal(synthetic_goal_run(), goal_color="red")
    assert result["detected"] is False and result["pulls_away"] is None


def paired_corridor_runs(pull_to: float) -> tuple[Demonstration, Demonstration]:
    """Two 60-row runs east along goal-corridor's 2 m corridor (walls at y = 2 and 4), 0.3 m
    off its south wall; from row 30 the goal is seen, and the first run moves to y = pull_to
    while the second (the control, without the goal) stays."""
    n = 60
    x = 2.0 + 0.04 * np.arange(n)

    def run(y: np.ndarray, sees: bool) -> Demonstration:
        blobs = [
            [{"color": "green", "bearing": 0.0, "range": 9.0}] if sees and i >= 30 else []
            for i in range(n)
        ]
        columns = {
            "t": np.arange(n) / 10.0,
            "pose.x": x,
            "pose.y": y,
            "pose.theta": np.zeros(n),
            "obs.blobs": blobs,
        }
        return Demonstration.from_columns(
            columns, {"rate": 10.0, "targets": [{"x": 24.0, "y": 3.0, "color": "green"}]}
        )

    wall = np.full(n, 2.3)
    return run(np.where(np.arange(n) < 31, 2.3, pull_to), True), run(wall, False)


def test_goal_pull_over_control_credits_the_goal_with_what_the_control_lacks() -> None:
    grid = load_world("goal-corridor").grid
    result = goal_pull_over_control(grid, *paired_corridor_runs(3.0))
    assert result["detected"] and result["paired"]
    assert result["t_detect_s"] == pytest.approx(3.0)
    assert result["clearance_without_goal_m"] == pytest.approx(0.3, abs=0.05)
    assert result["clearance_with_goal_m"] == pytest.approx(1.0, abs=0.05)
    assert result["pull_m"] == pytest.approx(0.7, abs=0.07) and result["pulls_away"] is True


def test_goal_pull_over_control_is_zero_when_the_goal_changes_nothing() -> None:
    grid = load_world("goal-corridor").grid
    result = goal_pull_over_control(grid, *paired_corridor_runs(2.3))
    assert result["pull_m"] == pytest.approx(0.0, abs=1e-9) and result["pulls_away"] is False


def test_goal_pull_over_control_without_a_detection_or_a_pair_says_so() -> None:
    grid = load_world("goal-corridor").grid
    run, control = paired_corridor_runs(3.0)
    unseen = goal_pull_over_control(grid, run, control, goal_color="red")
    assert unseen["detected"] is False and unseen["pulls_away"] is None
    shifted = control.poses()
    moved = Demonstration.from_columns(
        {
            "t": control.column("t"),
            "pose.x": shifted[:, 0] + 0.5,
            "pose.y": shifted[:, 1],
            "pose.theta": shifted[:, 2],
            "obs.blobs": control.blobs(),
        },
        {"rate": 10.0},
    )
    assert goal_pull_over_control(grid, run, moved)["paired"] is False


def test_a_wall_follower_that_heads_for_a_seen_goal_pulls_off_the_wall_against_its_control() -> (
    None
):
    world = load_world("goal-corridor").with_goal(25.0, 3.0)
    runs = [
        record(w, "keep-right", 600, seed=3).demonstration
        for w in (world, dataclasses.replace(world, targets=[]))
    ]
    result = goal_pull_over_control(world.grid, *runs)
    assert result["detected"] and result["paired"]
    assert result["clearance_without_goal_m"] < 0.6
    assert result["pulls_away"] is True


# -- command agreement -----------------------------------------------------------------------------
def wall_attract_left_policy() -> FusionPolicy:
    """The hand-tuned policy with its right-wall pull moved to the left wall."""
    base = hand_tuned_policy()
    primitives = [p for p in base.primitives if p.name != "wall-attract-right"]
    weights = {n: w for n, w in base.default.items() if n != "wall-attract-right"}
    return FusionPolicy(
        [*primitives, make("wall-attract-left")], default=weights | {"wall-attract-left": 0.35}
    )


@functools.cache
def policy_run(folder: str) -> Demonstration:
    """300 noiseless steps in two-corridors driven by the saved hand-tuned policy, logging its
    primitives with its parameters plus every other primitive."""
    policy = hand_tuned_policy()
    path = policy.save(Path(folder) / "hand-tuned.json")
    world = load_world("two-corridors")
    others = [make(n) for n in names() if n not in policy.names]
    recorder = Recorder(
        DiffDriveRobot(world, sensor_noise=0.0), NavLog([*policy.primitives, *others])
    )
    return recorder.record(
        make_teacher(f"fusion:{path}"), steps=300, seed=0, start=world.start
    ).demonstration


@pytest.fixture(scope="module")
def policy_demo(tmp_path_factory: pytest.TempPathFactory) -> Demonstration:
    return policy_run(str(tmp_path_factory.mktemp("policy")))


def test_the_driving_policy_agrees_with_its_own_demonstration(policy_demo: Demonstration) -> None:
    assert command_agreement(hand_tuned_policy(), policy_demo) == pytest.approx(1.0, abs=1e-9)


def test_a_different_policy_agrees_less(policy_demo: Demonstration) -> None:
    assert command_agreement(wall_attract_left_policy(), policy_demo) < 0.99
    assert command_agreement(FusionPolicy.uniform(["wander"]), policy_demo) < 0.99


def test_a_policy_primitive_missing_from_the_demo_is_a_one_line_error() -> None:
    demo = Demonstration.from_columns(
        {
            "cmd.v": [0.4],
            "cmd.omega": [0.0],
            "cmd.x": [1.0],
            "cmd.y": [0.0],
            "vote.avoid.x": [1.0],
            "vote.avoid.y": [0.0],
            "active.avoid": [True],
        },
        {},
    )
    with pytest.raises(DemonstrationError) as caught:
        command_agreement(FusionPolicy.uniform(["avoid", "wander-left"]), demo)
    assert "\n" not in str(caught.value) and "vote.wander-left.x" in str(caught.value)


# -- real runs of the teachers ---------------------------------------------------------------------
def record(world: World, style: str, steps: int, seed: int = 0) -> Run:
    """One run of a scripted teacher from the world's default start."""
    recorder = Recorder(DiffDriveRobot(world), NavLog(navigation_repertoire()))
    return recorder.record(make_teacher(style), steps=steps, seed=seed, start=world.start)


@pytest.mark.parametrize("world_name", ["corridor-floor", "two-corridors"])
@pytest.mark.parametrize("style, side", [("keep-right", "right"), ("keep-left", "left")])
def test_side_preference_tells_keep_right_from_keep_left(
    world_name: str, style: str, side: str
) -> None:
    world = load_world(world_name)
    preference = side_preference(world.grid, record(world, style, 400).demonstration.poses())
    assert preference["samples"] > 50
    assert preference["side"] == side
    sign = -1.0 if side == "right" else 1.0
    assert sign * (0.5 - preference["right_fraction"]) > 0.4


@pytest.mark.parametrize("style, turn", [("keep-right", "right"), ("keep-left", "left")])
def test_wall_followers_turn_onto_their_side_at_the_t_junction(style: str, turn: str) -> None:
    world = load_world("t-junction")
    demo = record(world, style, 300).demonstration
    assert turn_choice(demo.poses(), T_JUNCTION) == turn


def test_the_hand_tuned_policy_pulls_away_from_the_wall_toward_a_seen_goal(
    policy_demo: Demonstration,
) -> None:
    result = pulls_toward_goal(policy_demo)
    assert result["detected"] and result["wall_clearance_before_m"] is not None
    assert result["pulls_away"] and result["turns_toward_goal"]


def test_score_run_matches_the_recorder_summary_and_is_json() -> None:
    world = load_world("corridor-floor").with_goal(6.4, 13.0)
    run = record(world, "keep-right", 250, seed=2)
    assert run.reached_goal
    score = score_run(world, run.demonstration, junction=(6.0, 19.0))
    summary = run.summary()
    assert score["reached_goal"] is True
    assert score["collisions"] == summary["collisions"] == 0
    assert score["path_length_m"] == pytest.approx(summary["path_length_m"], abs=0.02)
    assert score["min_clearance_m"] == pytest.approx(summary["min_clearance_m"], abs=0.02)
    assert score["side"] == "right" and score["right_fraction"] > 0.9
    assert score["turn"] == "none"
    json.dumps(score, allow_nan=False)


def test_score_run_without_a_goal_leaves_reached_goal_unset() -> None:
    world = load_world("t-junction")
    score = score_run(
        world,
        record(world, "keep-left", 300).demonstration,
        junction=T_JUNCTION,
        policy=FusionPolicy.uniform(names()),
    )
    assert score["reached_goal"] is None and score["turn"] == "left"
    assert -1.0 <= score["command_agreement"] <= 1.0
    json.dumps(score, allow_nan=False)


def test_score_run_on_an_empty_demonstration_is_a_one_line_error() -> None:
    demo = Demonstration.from_columns({"pose.x": pa.array([], pa.float64())}, {})
    with pytest.raises(DemonstrationError) as caught:
        score_run(load_world("t-junction"), demo)
    assert "\n" not in str(caught.value)
