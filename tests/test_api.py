"""The public API end to end on small runs: what a user scripting repertoire checks first."""

import doctest
import json

import numpy as np
import pytest

import repertoire as rp
from repertoire import api
from repertoire.errors import ParameterError, PoseError, UnknownNameError


@pytest.fixture(scope="module")
def keep_left():
    return rp.record_nav("two-corridors", "keep-left", goal=(18.0, 5.0), steps=600, seed=1)


def test_record_nav_starts_at_the_worlds_start(keep_left):
    world = rp.load_world("two-corridors")
    demo = keep_left.demonstration
    assert demo.poses()[0] == pytest.approx(world.start)
    assert keep_left.collisions == 0 and keep_left.steps == len(demo)
    assert json.loads(json.dumps(keep_left.summary()))["steps"] == keep_left.steps


def test_record_nav_random_start_comes_from_the_seed():
    a = rp.record_nav("open-room", "center", start="random", steps=5, seed=4)
    b = rp.record_nav("open-room", "center", start="random", steps=5, seed=4)
    c = rp.record_nav("open-room", "center", start="random", steps=5, seed=5)
    assert np.array_equal(a.demonstration.poses(), b.demonstration.poses())
    assert not np.array_equal(a.demonstration.poses()[0], c.demonstration.poses()[0])


def test_record_nav_logs_every_primitive(keep_left):
    from repertoire.behaviors.primitive import names

    assert set(keep_left.demonstration.primitives) == set(names())


def test_run_policy_writes_what_the_cli_writes(keep_left, tmp_path):
    """A policy run from Python logs the same primitives as a teacher's recording."""
    learned = rp.learn_fusion([keep_left.demonstration], n_particles=200, random_state=0)
    path = learned.save(tmp_path / "p.json")
    from_object = rp.run_policy("t-junction", learned.policy, steps=60, seed=2)
    from_file = rp.run_policy("t-junction", path, steps=60, seed=2)
    assert from_object.demonstration.columns == from_file.demonstration.columns
    assert np.array_equal(from_object.demonstration.poses(), from_file.demonstration.poses())
    assert set(from_file.demonstration.primitives) == set(keep_left.demonstration.primitives)


def test_learn_fusion_summary_and_defaults(keep_left):
    learned = rp.learn_fusion(keep_left.demonstration, n_particles=200)
    summary = learned.summary()
    assert summary["method"] == "pf" and summary["contexts"] >= 1
    assert 0.5 < summary["agreement"][keep_left.demonstration.name] <= 1.0


def test_learn_fusion_refuses_an_unknown_parameter(keep_left):
    with pytest.raises(ParameterError, match="no parameter 'particles'.*n_particles"):
        rp.learn_fusion(keep_left.demonstration, particles=10)
    with pytest.raises(UnknownNameError, match="unknown primitive 'avoidd'"):
        rp.learn_fusion(keep_left.demonstration, primitives=["avoidd"])


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"steps": 0}, ParameterError, "steps must be an integer from 1"),
        ({"steps": 10**12}, ParameterError, "steps must be an integer from 1"),
        ({"seed": -1}, ParameterError, "a seed is an integer from 0"),
        ({"seed": 2**32}, ParameterError, "a seed is an integer from 0"),
        ({"start": (1.0, 2.0)}, PoseError, "start must be 3 numbers"),
        ({"start": "middle"}, ParameterError, "start must be a pose"),
        ({"goal": (1.0, float("nan"))}, PoseError, "goal must be 2 numbers"),
        ({"sensor_noise": -0.1}, ParameterError, "sensor noise must be a number >= 0"),
    ],
)
def test_record_nav_refuses_bad_parameters(kwargs, error, match):
    with pytest.raises(error, match=match):
        rp.record_nav("two-corridors", "keep-left", **{"steps": 5, **kwargs})


def test_unknown_teacher_and_world():
    with pytest.raises(UnknownNameError, match="unknown teacher"):
        rp.record_nav("two-corridors", "keep-up", steps=5)
    with pytest.raises(rp.RepertoireError):
        rp.record_nav("no-such-world", "keep-left", steps=5)


def test_describe_worlds_lists_the_built_ins():
    names = [row[0] for row in rp.describe_worlds()]
    assert {"corridor-floor", "two-corridors", "t-junction"} <= set(names)


def test_run_experiment_refuses_unknown_names_before_work(tmp_path):
    with pytest.raises(rp.RepertoireError, match="scenario"):
        rp.run_experiment("scenario9", tmp_path / "x")
    with pytest.raises(ParameterError, match="one seed"):
        rp.run_experiment("recognition", tmp_path / "y", seeds=[0, 1])
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_api_docstring_examples_run():
    """Every example in the API's docstrings runs and prints what it shows."""
    failures, tried = doctest.testmod(api, optionflags=doctest.ELLIPSIS)
    assert tried > 10 and failures == 0
