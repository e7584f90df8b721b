"""The nine navigation primitives in hand-built situations: when they fire and where they point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from repertoire.behaviors.primitive import make, names
from repertoire.errors import ParameterError
from repertoire.world.observation import Blob

NINE = [
    "avoid",
    "attract",
    "wander",
    "wander-left",
    "wander-right",
    "wall-attract",
    "wall-attract-left",
    "wall-attract-right",
    "sonar-avoid",
]


def heading(vote: np.ndarray) -> float:
    """Direction of a vote in degrees, CCW from straight ahead."""
    return math.degrees(math.atan2(vote[1], vote[0]))


def test_all_nine_primitives_are_registered_in_paper_order():
    assert names()[: len(NINE)] == NINE


# -- avoid ---------------------------------------------------------------------------------------
def length(vote: np.ndarray) -> float:
    """Length of a vote: the strength of the primitive's field at the robot."""
    return float(np.hypot(vote[0], vote[1]))


def test_avoid_pushes_back_from_a_wall_ahead(scenes):
    avoid = make("avoid")
    obs = scenes.observe(scenes.wall_ahead(0.6))
    assert avoid.precondition(obs)
    # full strength from 0.35 m in, none at 1 m: the nearest hit at 0.6 m pushes with 0.4 / 0.65
    np.testing.assert_allclose(avoid.vote(obs), [-0.4 / 0.65, 0.0], atol=1e-9)


def test_avoid_pushes_harder_as_the_obstacle_comes_closer(scenes):
    avoid = make("avoid")
    lengths = [length(avoid.vote(scenes.observe(scenes.wall_ahead(x)))) for x in (0.9, 0.6, 0.4)]
    assert 0 < lengths[0] < lengths[1] < lengths[2] <= 1.0
    assert length(avoid.vote(scenes.observe(scenes.wall_ahead(0.3)))) == pytest.approx(1.0)


def test_avoid_pushes_right_from_a_wall_on_the_left(scenes):
    avoid = make("avoid")
    obs = scenes.observe(scenes.corridor(left=0.4, right=5.0))
    assert avoid.precondition(obs)
    # the laser sees the wall only ahead of its mount, so the push also points a little back
    assert -150 < heading(avoid.vote(obs)) < -90


def test_avoid_steers_away_from_an_obstacle_ahead_left(scenes):
    obs = scenes.observe(scenes.box(0.7, 0.3, 0.1, 0.1))
    vote = make("avoid").vote(obs)
    assert vote[0] < 0 and vote[1] < 0


def test_avoid_is_inactive_in_open_space_and_beyond_its_distance(scenes):
    assert not make("avoid").precondition(scenes.observe())
    assert not make("avoid", distance=20.0).precondition(scenes.observe())  # max range is no hit
    corridor = scenes.observe(scenes.corridor(left=1.5, right=1.5))
    assert not make("avoid").precondition(corridor)
    np.testing.assert_array_equal(make("avoid").vote(corridor), [0.0, 0.0])


# -- attract -------------------------------------------------------------------------------------
def test_attract_points_at_the_nearest_blob_of_its_colour(scenes):
    blobs = [Blob("green", 0.4, 3.0), Blob("green", -1.0, 5.0), Blob("red", -0.2, 1.0)]
    obs = scenes.observe(blobs=blobs)
    attract = make("attract")
    assert attract.precondition(obs)
    np.testing.assert_allclose(attract.vote(obs), [math.cos(0.4), math.sin(0.4)])
    np.testing.assert_allclose(
        make("attract", color="red").vote(obs), [math.cos(-0.2), math.sin(-0.2)]
    )


def test_attract_is_inactive_without_a_blob_of_its_colour(scenes):
    obs = scenes.observe(blobs=[Blob("red", 0.3, 2.0)])
    assert not make("attract").precondition(obs)
    np.testing.assert_array_equal(make("attract").vote(obs), [0.0, 0.0])


# -- wander --------------------------------------------------------------------------------------
def test_wander_follows_a_corridor(scenes):
    obs = scenes.observe(scenes.corridor(left=1.0, right=1.0))
    wander = make("wander")
    assert wander.precondition(obs)
    assert abs(heading(wander.vote(obs))) < 1.0


def test_wander_prefers_the_more_open_side(scenes):
    obs = scenes.observe(scenes.corridor(left=4.0, right=0.8) + scenes.wall_ahead(3.0))
    assert heading(make("wander").vote(obs)) > 20


def test_wander_left_and_right_seek_their_open_side_at_a_t_junction(scenes):
    obs = scenes.observe(scenes.t_junction(ahead=1.0))
    left, right = make("wander-left"), make("wander-right")
    assert left.precondition(obs) and right.precondition(obs)
    assert 60 < heading(left.vote(obs)) <= 90
    assert -90 <= heading(right.vote(obs)) < -60


def test_wander_sides_ignore_the_other_side(scenes):
    obs = scenes.observe(scenes.corridor(left=0.5, right=50.0) + scenes.wall_ahead(1.0))
    assert not make("wander-left").precondition(obs)
    assert make("wander-right").precondition(obs)
    assert make("wander").precondition(obs)


def test_wander_pulls_harder_the_more_open_its_sector_is(scenes):
    wander = make("wander")
    narrow = length(wander.vote(scenes.observe(scenes.corridor(0.8, 0.8))))
    wide = length(wander.vote(scenes.observe(scenes.corridor(2.5, 2.5))))
    open_space = length(wander.vote(scenes.observe()))
    assert 0 < narrow < wide < open_space == pytest.approx(1.0)


def test_wander_counts_every_branch_deeper_than_open_range_plus_depth_alike(scenes):
    # a T whose right branch is endless and left branch ends 5 m away: both are fully open
    left_end = [((-1.0, 5.0), (1.0, 5.0))]
    obs = scenes.observe(scenes.t_junction(ahead=1.0) + left_end)
    vote = make("wander").vote(obs)
    assert abs(heading(vote)) < 5


def test_wander_ignores_a_room_glimpsed_through_a_door(scenes):
    # a corridor whose right wall has a 1 m door, 0.8 m away, onto an open room
    wall = [((-50.0, -0.8), (0.5, -0.8)), ((1.5, -0.8), (50.0, -0.8))]
    obs = scenes.observe([((-50.0, 1.2), (50.0, 1.2)), *wall])
    assert abs(heading(make("wander").vote(obs))) < 10
    assert heading(make("wander", half_width=0.0).vote(obs)) < -10  # plain rays see the room


def test_wander_is_inactive_when_boxed_in(scenes):
    obs = scenes.observe(scenes.box(0.0, 0.0, 1.5, 1.5))
    for name in ("wander", "wander-left", "wander-right"):
        assert not make(name).precondition(obs)


# -- wall-attract --------------------------------------------------------------------------------
def test_wall_attract_right_points_at_the_right_wall_and_ignores_the_left(scenes):
    obs = scenes.observe(scenes.corridor(left=0.6, right=1.2))
    right = make("wall-attract-right")
    assert right.precondition(obs)
    # the nearest wall point is abeam of the laser (x = 0.17), so not quite at -90 deg
    assert -90 < heading(right.vote(obs)) < -80
    assert 70 < heading(make("wall-attract-left").vote(obs)) < 90


def test_plain_wall_attract_takes_the_nearer_wall(scenes):
    wall = make("wall-attract")
    assert heading(wall.vote(scenes.observe(scenes.corridor(left=0.6, right=1.2)))) > 70
    assert heading(wall.vote(scenes.observe(scenes.corridor(left=1.2, right=0.6)))) < -70


def test_wall_attract_sides_are_inactive_without_their_wall(scenes):
    only_left = scenes.observe(scenes.corridor(left=1.0, right=50.0))
    assert make("wall-attract-left").precondition(only_left)
    assert not make("wall-attract-right").precondition(only_left)
    assert not make("wall-attract").precondition(scenes.observe(scenes.corridor(3.0, 3.0)))
    np.testing.assert_array_equal(make("wall-attract-right").vote(only_left), [0.0, 0.0])


def test_wall_attract_is_a_spring_with_a_rest_length(scenes):
    right = make("wall-attract-right")  # rest 0.4 m, full strength 0.6 m beyond
    at_rest = right.vote(scenes.observe(scenes.corridor(left=5.0, right=0.35)))
    stretched = right.vote(scenes.observe(scenes.corridor(left=5.0, right=0.7)))
    far = right.vote(scenes.observe(scenes.corridor(left=5.0, right=1.5)))
    assert length(at_rest) == 0.0
    # the nearest wall point is abeam of the laser, 0.17 m ahead of the centre
    assert length(stretched) == pytest.approx((math.hypot(0.7, 0.17) - 0.4) / 0.6)
    assert length(far) == pytest.approx(1.0)


def test_a_wall_attract_weight_ratio_is_a_distance_from_the_wall(scenes):
    # with weights 3 (right) : 1 (left) the lateral pulls cancel where the right spring is at
    # a third of full strength, about 0.6 m from the right wall, in a 2 m and a 2.4 m corridor
    left, right = make("wall-attract-left"), make("wall-attract-right")
    for width in (2.0, 2.4):
        lateral = [
            (1.0 * left.vote(obs) + 3.0 * right.vote(obs))[1]
            for obs in (
                scenes.observe(scenes.corridor(left=width - d, right=d)) for d in (0.5, 0.7)
            )
        ]
        assert lateral[0] > 0 > lateral[1]


# -- sonar-avoid ---------------------------------------------------------------------------------
def test_sonar_avoid_pushes_forward_from_an_obstacle_behind(scenes):
    obs = scenes.observe(scenes.box(-0.6, 0.0, 0.1, 0.5))
    sonar_avoid = make("sonar-avoid")
    assert sonar_avoid.precondition(obs)
    assert abs(heading(sonar_avoid.vote(obs))) < 5


def test_sonar_avoid_pushes_forward_left_from_an_obstacle_behind_right(scenes):
    vote = make("sonar-avoid").vote(scenes.observe(scenes.box(-0.55, -0.35, 0.1, 0.1)))
    assert vote[0] > 0 and vote[1] > 0


def test_sonar_avoid_ignores_front_and_side_echoes(scenes):
    sonar_avoid = make("sonar-avoid")
    assert not sonar_avoid.precondition(scenes.observe(scenes.box(0.45, 0.0, 0.1, 0.5)))
    # indices 8 and 15 sit on the rear ring but look sideways (-90 and +90 deg)
    assert not sonar_avoid.precondition(scenes.observe(sonar={8: 0.1, 15: 0.1, 0: 0.1}))
    assert sonar_avoid.precondition(scenes.observe(sonar={11: 0.3}))


def test_sonar_avoid_finds_rear_sonars_by_angle_not_index(scenes):
    obs = scenes.observe(scenes.box(-0.6, 0.2, 0.1, 0.3))
    order = np.random.default_rng(0).permutation(16)
    shuffled = type(obs)(
        **{
            **obs.__dict__,
            "sonar": obs.sonar[order],
            "sonar_angles": obs.sonar_angles[order],
            "sonar_origins": obs.sonar_origins[order],
        }
    )
    np.testing.assert_allclose(make("sonar-avoid").vote(shuffled), make("sonar-avoid").vote(obs))


# -- every primitive -----------------------------------------------------------------------------
def situations(scenes):
    """A handful of observations that exercise every primitive."""
    green = [Blob("green", 0.2, 3.0)]
    return [
        scenes.observe(),
        scenes.observe(scenes.corridor(0.6, 1.2), blobs=green),
        scenes.observe(scenes.t_junction(ahead=0.8)),
        scenes.observe(scenes.wall_ahead(0.5) + scenes.box(-0.5, 0.0, 0.1, 0.4)),
        scenes.observe(scenes.box(0.0, 0.0, 1.0, 0.8), blobs=green),
    ]


@pytest.mark.parametrize("name", NINE)
def test_votes_have_lengths_in_0_1_when_active_and_are_zero_when_not(name, scenes):
    primitive = make(name)
    seen_active = False
    for obs in situations(scenes):
        active, vote = primitive.evaluate(obs)
        assert vote.shape == (2,)
        if active:
            seen_active = True
            assert 0.0 <= length(vote) <= 1.0 + 1e-12
            if name == "attract":
                assert length(vote) == pytest.approx(1.0)
        else:
            np.testing.assert_array_equal(vote, [0.0, 0.0])
    assert seen_active, f"{name} never fired in the test situations"


@pytest.mark.parametrize("name", NINE)
def test_params_round_trip_through_make(name):
    primitive = make(name)
    assert make(name, **primitive.params()) == primitive
    changed = {
        k: (v * 0.9 if isinstance(v, float) else "blue") for k, v in primitive.params().items()
    }
    rebuilt = make(name, **changed)
    assert rebuilt.params() == changed
    assert make(name, **rebuilt.params()) == rebuilt


def test_primitives_work_with_any_laser_rig(scenes):
    coarse = np.linspace(-math.pi / 2, math.pi / 2, 37)
    obs = scenes.observe(scenes.corridor(1.0, 1.0), laser_angles=coarse)
    assert abs(heading(make("wander").vote(obs))) < 1.0
    assert heading(make("wall-attract-right").vote(obs)) < -75
    near_wall = scenes.observe(scenes.wall_ahead(0.6), laser_angles=coarse)
    np.testing.assert_allclose(make("avoid").vote(near_wall), [-0.4 / 0.65, 0.0], atol=1e-9)


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("avoid", {"distance": 0.0}),
        ("wander", {"open_range": -1.0}),
        ("wander-left", {"half_width": -0.1}),
        ("wall-attract", {"inner_angle": 2.0}),
        ("wall-attract-right", {"rest": 3.0}),
        ("sonar-avoid", {"distance": -0.5}),
        ("attract", {"color": ""}),
    ],
)
def test_invalid_parameters_are_rejected_with_the_field_named(name, params):
    with pytest.raises(ParameterError, match=next(iter(params))):
        make(name, **params)


def test_wander_sides_pull_fully_toward_a_branch_at_the_edge_of_the_scan():
    from repertoire.world.mobile import DiffDriveRobot
    from repertoire.world.worlds import load_world

    # middle of the t-junction world's T, facing the left branch: the right branch shows only
    # in the last beams on the right
    robot = DiffDriveRobot(load_world("t-junction"), sensor_noise=0.0)
    obs = robot.reset(seed=0, start=np.array([8.0, 8.6, np.pi / 2 + 0.35]))
    right, left = make("wander-right").vote(obs), make("wander-left").vote(obs)
    assert length(right) > 0.9 and heading(right) < -80
    assert length(left) > 0.9 and 0 < heading(left) < 90
    # the plain wander still weighs the share of the scan that is open
    assert length(make("wander").vote(obs)) < 0.5
