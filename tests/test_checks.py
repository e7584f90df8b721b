"""The contract checkers pass every built-in robot, primitive, policy and recording, and name
what is wrong with a broken one."""

import dataclasses
from typing import ClassVar

import numpy as np
import pytest

from repertoire.behaviors.primitive import Primitive, make, names
from repertoire.checks import (
    ContractError,
    check_demonstration,
    check_policy,
    check_primitive,
    check_robot,
    sample_observations,
)
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.observation import Command
from repertoire.world.worlds import load_world


@pytest.fixture(scope="module")
def observations():
    return sample_observations(8)


@pytest.mark.parametrize("world", ["two-corridors", "t-junction", "open-room"])
def test_mobile_robot_passes(world):
    check_robot(DiffDriveRobot(load_world(world), sensor_noise=0.01), Command(0.3, 0.2))


@pytest.mark.parametrize("task", ["door", "window", "household"])
def test_manipulator_passes(task):
    from repertoire.world.manipulator.observation import ManipAction
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=task)
    check_robot(robot, ManipAction(twist=np.array([0.02, 0.0, 0.0, 0.0, 0.0, 0.05])))


class _EntropyRobot:
    """Draws its noise from the OS: what the checker must catch."""

    rate = 10.0

    def reset(self, seed=None):
        self._rng = np.random.default_rng(seed)
        self.t = 0.0
        return _Obs(0.0, self._rng.normal(size=3))

    def step(self, action):
        self.t += 0.1
        return _Obs(self.t, self._rng.normal(size=3))


@dataclasses.dataclass(frozen=True)
class _Obs:
    t: float
    reading: np.ndarray


def test_robot_drawing_os_entropy_fails():
    with pytest.raises(ContractError, match="reset\\(\\) without a seed differs.*OS entropy"):
        check_robot(_EntropyRobot(), None)


def test_robot_without_step_fails():
    class NoStep:
        rate = 10.0

        def reset(self, seed=None):
            return _Obs(0.0, np.zeros(3))

    with pytest.raises(ContractError, match="no step\\(\\) method"):
        check_robot(NoStep(), None)


@pytest.mark.parametrize("name", names())
def test_every_navigation_primitive_passes(name, observations):
    check_primitive(make(name), observations)


@dataclasses.dataclass(frozen=True)
class _TooStrong(Primitive):
    name: ClassVar[str] = ""  # not registered
    gain: float = 3.0

    def precondition(self, obs):
        return 1  # not a bool

    def vote(self, obs):
        return np.array([self.gain, 0.0])


def test_broken_primitive_names_each_problem(observations):
    with pytest.raises(ContractError) as err:
        check_primitive(_TooStrong(), observations[:2])
    message = str(err.value)
    assert "non-empty name" in message
    assert "return a bool" in message
    assert "length 3.000" in message


def test_policies_pass(tmp_path):
    from repertoire.behaviors.policy import hand_tuned_policy

    policy = hand_tuned_policy()
    check_policy(policy)
    check_policy(policy.save(tmp_path / "p.json"))


def test_recordings_pass(tmp_path):
    import repertoire as rp

    nav = rp.record_nav("t-junction", "keep-right", steps=40, seed=0)
    check_demonstration(nav.demonstration)
    check_demonstration(nav.demonstration.write(tmp_path / "nav.parquet"))
    manip = rp.record_manip("door", seed=1, max_seconds=1.0)
    check_demonstration(manip.demonstration)


def test_demonstration_with_time_going_back_fails():
    import pyarrow as pa

    import repertoire as rp
    from repertoire.demonstration.dataset import Demonstration

    demo = rp.record_nav("t-junction", "keep-right", steps=20, seed=0).demonstration
    where = demo.table.schema.get_field_index("t")
    backwards = pa.array(np.asarray(demo.column("t"))[::-1].copy())
    broken = Demonstration(demo.table.set_column(where, "t", backwards), demo.meta)
    with pytest.raises(ContractError, match="strictly increasing"):
        check_demonstration(broken)
