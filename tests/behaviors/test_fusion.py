"""Linear fusion, the vote/velocity conversion, the controller and the policy file."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from repertoire.behaviors.fusion import (
    FORMAT,
    HEADING_GAIN,
    Controller,
    FusionPolicy,
    command_vector,
    hand_tuned_policy,
    vector_to_command,
)
from repertoire.behaviors.primitive import make, names
from repertoire.errors import PolicyError
from repertoire.world.observation import Blob, Command

THREE = ["avoid", "attract", "wander"]


def three_policy() -> FusionPolicy:
    """avoid/attract/wander with a default and one listed context."""
    return FusionPolicy(
        [make(n) for n in THREE],
        contexts={frozenset({"avoid", "attract"}): {"avoid": 2.0, "attract": 0.5, "wander": 9.0}},
        default={"avoid": 1.0, "attract": 3.0},  # no wander: it weighs 0 by default
    )


VOTES = np.array([[-1.0, 0.0], [0.0, 1.0], [0.6, 0.8]])


# -- fusion arithmetic ---------------------------------------------------------------------------
def covered_policy(margin: float | None = math.radians(20.0)) -> FusionPolicy:
    """three_policy whose listed context saw avoid's vote only straight behind (+-10 deg)."""
    policy = three_policy()
    return FusionPolicy(policy.primitives, contexts=policy.contexts, default=policy.default,
                        coverage={frozenset({"avoid", "attract"}):
                                  {"avoid": (math.pi, math.radians(10.0))}},
                        coverage_margin=margin)


@pytest.mark.parametrize("bearing, listed", [(180.0, True), (155.0, True), (145.0, False),
                                             (-150.0, True), (-140.0, False), (0.0, False)])
def test_a_vote_outside_its_demonstrated_cone_gets_the_default_weights(bearing, listed):
    policy = covered_policy()
    votes = VOTES.copy()
    votes[0] = [math.cos(math.radians(bearing)), math.sin(math.radians(bearing))]
    active = np.array([True, True, False])
    weights = [2.0, 0.5] if listed else [1.0, 3.0]   # the context's own, or the default
    np.testing.assert_allclose(policy.fuse_votes(active, votes),
                               weights[0] * votes[0] + weights[1] * votes[1])
    table = policy.weights_table(np.stack([active, active]), np.stack([VOTES, votes]))
    np.testing.assert_allclose(table, [[2.0, 0.5, 0.0], [*weights, 0.0]])


def test_coverage_ignores_votes_without_direction_and_can_be_switched_off():
    votes = VOTES.copy()
    votes[0] = [0.0, 0.0]                              # a slack spring points nowhere
    active = np.array([True, True, False])
    np.testing.assert_allclose(covered_policy().fuse_votes(active, votes), 0.5 * votes[1])
    votes[0] = [1.0, 0.0]                              # far outside, but no margin: own weights
    np.testing.assert_allclose(covered_policy(None).fuse_votes(active, votes),
                               2.0 * votes[0] + 0.5 * votes[1])


def test_coverage_round_trips_through_the_file(tmp_path):
    policy = covered_policy()
    loaded = FusionPolicy.load(policy.save(tmp_path / "p.json"))
    assert loaded.coverage_margin == pytest.approx(policy.coverage_margin)
    cone = loaded.coverage[frozenset({"avoid", "attract"})]["avoid"]
    assert cone == pytest.approx((math.pi, math.radians(10.0)))
    raw = json.loads((tmp_path / "p.json").read_text())
    assert raw["coverage"] == {"margin_deg": 20.0}
    assert raw["contexts"][0]["votes"] == {"avoid": {"bearing_deg": 180.0, "half_width_deg": 10.0}}


def test_default_weights_apply_to_unlisted_contexts():
    policy = three_policy()
    fused = policy.fuse_votes(np.array([True, True, True]), VOTES)
    np.testing.assert_allclose(fused, 1.0 * VOTES[0] + 3.0 * VOTES[1] + 0.0 * VOTES[2])


def test_listed_context_overrides_the_default():
    policy = three_policy()
    fused = policy.fuse_votes(np.array([True, True, False]), VOTES)
    np.testing.assert_allclose(fused, 2.0 * VOTES[0] + 0.5 * VOTES[1])


def test_inactive_primitives_never_count_even_with_a_weight():
    policy = three_policy()
    np.testing.assert_allclose(policy.weights_for({"avoid", "attract"}), [2.0, 0.5, 0.0])
    np.testing.assert_allclose(policy.weights_for({"attract"}), [0.0, 3.0, 0.0])
    np.testing.assert_allclose(policy.weights_for(set()), [0.0, 0.0, 0.0])
    fused = policy.fuse_votes(np.array([False, True, False]), VOTES)
    np.testing.assert_allclose(fused, 3.0 * VOTES[1])


def test_context_is_the_set_of_active_names():
    assert three_policy().context([True, False, True]) == frozenset({"avoid", "wander"})


def test_fuse_sums_the_weighted_votes_of_a_real_observation(scenes):
    policy = three_policy()
    obs = scenes.observe(scenes.corridor(0.5, 1.0), blobs=[Blob("green", 0.3, 4.0)])
    active, votes = policy.evaluate(obs)
    assert active.shape == (3,) and votes.shape == (3, 2)
    assert active.tolist() == [True, True, True]
    np.testing.assert_allclose(policy.fuse(obs), 1.0 * votes[0] + 3.0 * votes[1])


def test_uniform_gives_every_primitive_the_same_default_weight():
    policy = FusionPolicy.uniform(THREE, weight=0.5)
    assert policy.names == THREE
    assert policy.default == {"avoid": 0.5, "attract": 0.5, "wander": 0.5}
    assert policy.contexts == {}


def test_a_policy_is_a_command_source(scenes):
    policy = hand_tuned_policy()
    obs = scenes.observe(scenes.corridor(1.0, 1.0))
    assert policy(obs) == policy.command(obs)
    assert isinstance(policy(obs), Command)
    assert policy.reset(seed=3) is None


# -- votes <-> velocities ------------------------------------------------------------------------
def test_vector_to_command_steers_onto_the_vector():
    ahead = vector_to_command(np.array([2.0, 0.0]), speed=0.4, omega_max=5.0)
    assert ahead == pytest.approx((0.4, 0.0))
    left = vector_to_command(np.array([0.0, 1.0]), speed=0.4, omega_max=5.0)
    assert left.v == pytest.approx(0.0, abs=1e-12)
    assert left.omega == pytest.approx(HEADING_GAIN * math.pi / 2)
    ahead_right = vector_to_command(np.array([1.0, -1.0]), speed=0.4, omega_max=5.0)
    assert ahead_right.v == pytest.approx(0.4 * math.cos(math.pi / 4))
    assert ahead_right.omega == pytest.approx(-HEADING_GAIN * math.pi / 4)


def test_vector_to_command_limits_the_turn_rate_and_stops_on_zero():
    behind = vector_to_command(np.array([-1.0, 1e-3]), speed=0.4, omega_max=1.0)
    assert behind == pytest.approx((0.0, 1.0))
    assert vector_to_command(np.zeros(2), speed=0.4, omega_max=1.0) == (0.0, 0.0)


@pytest.mark.parametrize("phi", np.linspace(-3.1, 3.1, 13))
def test_command_vector_inverts_vector_to_command(phi):
    vector = np.array([math.cos(phi), math.sin(phi)])
    command = vector_to_command(vector, speed=0.4, omega_max=5.24)
    np.testing.assert_allclose(command_vector(command), vector, atol=1e-12)


def test_command_vector_is_unit_length_and_clips_fast_turns():
    assert np.hypot(*command_vector(Command(0.3, 0.7))) == pytest.approx(1.0)
    np.testing.assert_allclose(command_vector(Command(0.0, 100.0)), [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(command_vector(Command(0.0, 0.0)), [1.0, 0.0])


# -- controller ----------------------------------------------------------------------------------
def test_controller_slows_near_a_wall_ahead(scenes):
    controller = Controller()
    ahead = np.array([1.0, 0.0])
    far = controller.command(ahead, scenes.observe(scenes.wall_ahead(5.0)))
    near = controller.command(ahead, scenes.observe(scenes.wall_ahead(0.17 + 0.5)))
    assert far.v == pytest.approx(0.4)
    assert near.v == pytest.approx(0.4 * 0.5 / 0.6)
    assert controller.slowdown(scenes.observe(scenes.wall_ahead(0.17 + 0.01))) == 0.2


def test_reflex_never_drives_the_footprint_into_a_seen_wall(scenes):
    controller = Controller()  # footprint 0.455 m long: its front edge is 0.23 m ahead
    ahead = np.array([1.0, 0.0])
    for gap in (0.4, 0.3, 0.1, 0.03):  # from the front edge to the wall
        obs = scenes.observe(scenes.wall_ahead(0.2275 + gap))
        command = controller.command(ahead, obs)
        assert command.v * controller.horizon <= max(gap - controller.margin, 0.0) + 1e-9


def test_reflex_backs_away_from_a_wall_it_cannot_turn_in_front_of(scenes):
    controller = Controller()
    # 2 cm from the body's front edge: every forward arc and a turn in place (the front
    # corners swing out to 0.3 m) would touch it, and the way back is clear
    obs = scenes.observe(scenes.wall_ahead(0.25))
    command = controller.command(np.array([1.0, 0.05]), obs)
    assert command.v < 0.0


def test_reflex_turns_in_place_to_the_free_heading_nearest_the_fused_one(scenes):
    controller = Controller()
    # a box right ahead of the body, open space elsewhere: the wanted arc to the left clips
    # the box, and so does the path along the fused direction; the robot turns further left
    obs = scenes.observe(scenes.box(0.45, 0.1, 0.1, 0.12))
    wanted = vector_to_command(np.array([1.0, 0.6]), speed=0.4, omega_max=5.24)
    command = controller.reflex(wanted, obs)
    assert command.v == 0.0
    assert command.omega > wanted.omega > 0.0


def test_reflex_drives_on_straight_at_speed_when_only_the_turn_is_blocked(scenes):
    controller = Controller()
    # a box beside the front left corner: every arc to the left clips it, and the free heading
    # nearest the fused one is straight ahead, clear for far more than the horizon's path, so
    # the robot drives past at cruise speed instead of creeping toward the turn it cannot take
    obs = scenes.observe(scenes.box(0.3, 0.35, 0.08, 0.08))
    wanted = vector_to_command(np.array([math.cos(0.35), math.sin(0.35)]), speed=0.4,
                               omega_max=5.24)
    assert controller.reflex(wanted, obs) == Command(controller.speed, 0.0)


def test_reflex_lets_a_clear_command_through_and_can_be_switched_off(scenes):
    obs = scenes.observe(scenes.corridor(1.0, 1.0))
    vector = np.array([1.0, -0.3])
    plain = vector_to_command(vector, speed=0.4, omega_max=5.24)
    assert Controller().command(vector, obs) == pytest.approx(plain)
    blocked = scenes.observe(scenes.wall_ahead(0.25))
    assert Controller().command(np.array([1.0, 0.0]), blocked).v <= 0.0
    assert Controller(horizon=0.0).command(np.array([1.0, 0.0]), blocked).v > 0.0


def test_reflex_does_not_steer_a_robot_already_close_to_a_wall_closer(scenes):
    controller = Controller()
    # the right wall 2 cm from the body's side: turning toward it is vetoed, along it is not
    obs = scenes.observe(scenes.corridor(left=1.5, right=0.19 + 0.02))
    toward = controller.command(np.array([1.0, -0.4]), obs)
    along = controller.command(np.array([1.0, 0.0]), obs)
    assert toward.v == 0.0 or toward.omega >= 0.0
    assert along == pytest.approx(Controller(horizon=0.0).command(np.array([1.0, 0.0]), obs))


def test_reflex_takes_a_side_echo_as_coming_from_anywhere_in_the_sonar_beam(scenes):
    controller = Controller()
    # only the sonar pointing left hears something, 0.3 m out, where the laser does not look:
    # on the beam's axis the echo clears the left arc, but the beam's forward edge (82.5 deg)
    # lies in the path the front corner sweeps
    obs = scenes.observe(laser=np.full(181, 8.0), sonar={0: 0.3})
    arc = Command(0.2, 2.0)
    assert controller.reflex(arc, dataclasses.replace(obs, sonar_cone=0.0)) == arc
    assert controller.reflex(arc, obs).v < arc.v


def test_controller_ignores_walls_beside_and_behind(scenes):
    controller = Controller()
    obs = scenes.observe(scenes.corridor(0.6, 0.6) + scenes.box(-0.5, 0.0, 0.1, 0.1))
    assert controller.command(np.array([1.0, 0.0]), obs).v == pytest.approx(0.4)


# -- the hand-tuned demo policy ------------------------------------------------------------------
def test_hand_tuned_policy_drives_forward_and_a_little_right_in_a_corridor(scenes):
    policy = hand_tuned_policy()
    centred = policy(scenes.observe(scenes.corridor(1.0, 1.0)))
    assert centred.v > 0.3
    assert -1.0 < centred.omega < 0.0


def test_hand_tuned_policy_turns_away_from_a_close_right_wall(scenes):
    policy = hand_tuned_policy()
    close = policy(scenes.observe(scenes.corridor(left=1.6, right=0.4)))
    assert close.omega > 0.0


def test_hand_tuned_policy_heads_for_a_visible_goal(scenes):
    policy = hand_tuned_policy()
    command = policy(scenes.observe(scenes.corridor(1.0, 1.0), blobs=[Blob("green", 0.4, 3.0)]))
    assert command.omega > 0.0
    assert command.v > 0.2


# -- the policy file -----------------------------------------------------------------------------
def test_json_round_trip_keeps_everything(tmp_path, scenes):
    policy = hand_tuned_policy()
    policy.metadata["seed"] = 7
    path = policy.save(tmp_path / "sub" / "policy.json")
    raw = json.loads(path.read_text())
    assert raw["format"] == FORMAT
    assert "robot-repertoire" in raw["provenance"]["software"]
    loaded = FusionPolicy.load(path)
    assert loaded.to_dict() == policy.to_dict()
    assert loaded.primitives == policy.primitives
    obs = scenes.observe(scenes.corridor(0.8, 1.1), blobs=[Blob("green", -0.2, 2.0)])
    assert loaded(obs) == policy(obs)
    assert list(tmp_path.joinpath("sub").iterdir()) == [path]  # no temp file left behind


def test_params_and_optional_sections_may_be_omitted():
    policy = FusionPolicy.from_dict(
        {
            "format": FORMAT,
            "primitives": [{"name": "avoid"}, {"name": "attract", "params": {"color": "red"}}],
        }
    )
    assert policy.primitives == [make("avoid"), make("attract", color="red")]
    assert policy.contexts == {} and policy.default == {}
    assert policy.controller == Controller()


def test_controller_settings_load_from_the_file():
    data = hand_tuned_policy().to_dict() | {"controller": {"speed": 0.25, "omega_max": 2.0}}
    assert FusionPolicy.from_dict(data).controller == Controller(speed=0.25, omega_max=2.0)


def good() -> dict:
    """A valid policy dict to break one thing at a time."""
    return {
        "format": FORMAT,
        "primitives": [{"name": "avoid", "params": {"distance": 0.8}}, {"name": "wander"}],
        "contexts": [{"active": ["avoid", "wander"], "weights": {"avoid": 1.0, "wander": 0.5}}],
        "default": {"weights": {"avoid": 1.0, "wander": 1.0}},
    }


def broken(change) -> dict:
    data = good()
    change(data)
    return data


BROKEN_FILES = {
    "wrong format": (broken(lambda d: d.update(format="repertoire.fusion-policy/9")), "format"),
    "missing format": (broken(lambda d: d.pop("format")), "format"),
    "not an object": ([1, 2], "object"),
    "unknown primitive": (
        broken(lambda d: d["primitives"].append({"name": "fly"})),
        "wall-attract-right",
    ),
    "unknown parameter": (
        broken(lambda d: d["primitives"][0].update(params={"radius": 1})),
        "radius",
    ),
    "wrong parameter type": (
        broken(lambda d: d["primitives"][0].update(params={"distance": "far"})),
        "distance",
    ),
    "bad parameter value": (
        broken(lambda d: d["primitives"][0].update(params={"distance": -1})),
        "distance",
    ),
    "context names a stranger": (
        broken(lambda d: d["contexts"][0]["active"].append("attract")),
        "attract",
    ),
    "weight names a stranger": (
        broken(lambda d: d["default"]["weights"].update(attract=1.0)),
        "attract",
    ),
    "non-numeric weight": (broken(lambda d: d["default"]["weights"].update(avoid="high")), "avoid"),
    "boolean weight": (broken(lambda d: d["contexts"][0]["weights"].update(wander=True)), "wander"),
    "non-finite weight": (
        broken(lambda d: d["default"]["weights"].update(avoid=float("inf"))),
        "number",
    ),
    "duplicate context": (
        broken(lambda d: d["contexts"].append({"active": ["wander", "avoid"], "weights": {}})),
        "twice",
    ),
    "duplicate primitive": (broken(lambda d: d["primitives"].append({"name": "wander"})), "twice"),
    "no primitives": (broken(lambda d: d.update(primitives=[])), "primitives"),
    "unknown top-level key": (broken(lambda d: d.update(weights={})), "weights"),
    "unknown controller setting": (broken(lambda d: d.update(controller={"turbo": 1})), "turbo"),
    "bad controller value": (broken(lambda d: d.update(controller={"speed": -1})), "speed"),
    "context without weights": (broken(lambda d: d["contexts"][0].pop("weights")), "weights"),
    "vote cone without a width": (
        broken(lambda d: d["contexts"][0].update(votes={"avoid": {"bearing_deg": 180}})),
        "half_width_deg",
    ),
    "vote cone of an inactive primitive": (
        broken(lambda d: d["contexts"][0].update(
            active=["avoid"], weights={"avoid": 1.0},
            votes={"wander": {"bearing_deg": 0, "half_width_deg": 10}})),
        "not active",
    ),
    "vote cone wider than a circle": (
        broken(lambda d: d["contexts"][0].update(
            votes={"avoid": {"bearing_deg": 0, "half_width_deg": 400}})),
        "half width",
    ),
    "coverage without a margin": (broken(lambda d: d.update(coverage={"margin": 20})),
                                  "margin_deg"),
}


@pytest.mark.parametrize("case", list(BROKEN_FILES))
def test_every_malformed_policy_file_raises_a_one_line_policy_error(case, tmp_path):
    data, hint = BROKEN_FILES[case]
    path = tmp_path / "policy.json"
    path.write_text(json.dumps(data))
    with pytest.raises(PolicyError) as error:
        FusionPolicy.load(path)
    message = str(error.value)
    assert "\n" not in message
    assert str(path) in message
    assert hint in message


def test_unknown_primitive_lists_the_known_ones(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(broken(lambda d: d["primitives"].append({"name": "fly"}))))
    with pytest.raises(PolicyError, match="'fly'") as error:
        FusionPolicy.load(path)
    assert all(name in str(error.value) for name in names())


def test_nan_weight_written_by_hand_is_rejected(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps(good()).replace('"wander": 0.5', '"wander": NaN'))
    with pytest.raises(PolicyError, match="finite number"):
        FusionPolicy.load(path)


def test_missing_and_unparsable_files_raise_policy_errors(tmp_path):
    with pytest.raises(PolicyError, match="does not exist"):
        FusionPolicy.load(tmp_path / "nope.json")
    path = tmp_path / "bad.json"
    path.write_text('{"format": ')
    with pytest.raises(PolicyError, match="not valid JSON") as error:
        FusionPolicy.load(path)
    assert "\n" not in str(error.value)


def test_building_an_inconsistent_policy_in_code_fails_early():
    with pytest.raises(PolicyError, match="attract"):
        FusionPolicy([make("avoid")], default={"attract": 1.0})
    with pytest.raises(PolicyError, match="attract"):
        FusionPolicy([make("avoid")], contexts={frozenset({"attract"}): {}})
