"""The policy file: JSON round trips, optional sections, a one-line error per malformed file."""

from __future__ import annotations

import json

import pytest

from repertoire.behaviors.controller import Controller
from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
from repertoire.behaviors.policy_file import FORMAT
from repertoire.behaviors.primitive import make, names
from repertoire.errors import PolicyError
from repertoire.world.observation import Blob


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
        broken(
            lambda d: d["contexts"][0].update(
                active=["avoid"],
                weights={"avoid": 1.0},
                votes={"wander": {"bearing_deg": 0, "half_width_deg": 10}},
            )
        ),
        "not active",
    ),
    "vote cone wider than a circle": (
        broken(
            lambda d: d["contexts"][0].update(
                votes={"avoid": {"bearing_deg": 0, "half_width_deg": 400}}
            )
        ),
        "half width",
    ),
    "coverage without a margin": (
        broken(lambda d: d.update(coverage={"margin": 20})),
        "margin_deg",
    ),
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
