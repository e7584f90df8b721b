"""Checkers a user runs on their own robot, primitive, policy or demonstration file.

Like Gymnasium's ``env_checker``: each checker exercises the object through the contract the
framework relies on and raises one ``ContractError`` listing everything that is wrong, in terms
a user can act on; it returns quietly when all is well. The tests run them on every built-in.

    >>> from repertoire.checks import check_robot, check_primitive, check_policy
    >>> from repertoire.world.mobile import DiffDriveRobot
    >>> from repertoire.world.observation import Command
    >>> from repertoire.world.worlds import load_world
    >>> check_robot(DiffDriveRobot(load_world("t-junction")), Command(0.3, 0.1))
    >>> check_primitive(MyPrimitive())        # your own subclass of behaviors.primitive.Primitive
    >>> check_policy("policy.json")
    >>> check_demonstration("demo.parquet")

The checkers live above every layer (they build robots, primitives and demonstrations), so this
module sits at the top of the package beside ``api``, not in ``world/``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from repertoire.errors import RepertoireError


class ContractError(RepertoireError):
    """An object breaks the framework's contract; the message lists every problem found."""


class _Problems:
    """Collects what a checker finds, then raises them together."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.items: list[str] = []

    def add(self, problem: str) -> None:
        self.items.append(problem)

    def attempt(self, label: str, call: Callable[..., Any]) -> Any:
        """``call()``; a failure becomes a problem (with ``label``) and the result None.

        ``call`` is called with no arguments; it is typed ``Callable[..., Any]`` so that lambdas
        binding a loop variable as a default argument (``lambda o=obs: ...``) type-check.
        """
        try:
            return call()
        except Exception as err:
            self.add(f"{label} raised {type(err).__name__}: {err}")
            return None

    def raise_any(self) -> None:
        if self.items:
            listed = "; ".join(self.items)
            raise ContractError(
                f"{self.what} breaks the contract ({len(self.items)} "
                f"problem{'s' if len(self.items) > 1 else ''}): {listed}"
            )


def _same(a: Any, b: Any) -> bool:
    """Deep equality of observations: dataclass fields, arrays (NaN equal to NaN), dicts."""
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        if type(a) is not type(b):
            return False
        return all(_same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind in "fc" or b.dtype.kind in "fc":
            return bool(np.array_equal(a, b, equal_nan=True))
        return bool(np.array_equal(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return bool(a == b)


def _rollout(robot: Any, action: Any, steps: int, seed: int | None) -> list[Any]:
    obs = [robot.reset(seed)]
    for _ in range(steps):
        obs.append(robot.step(action))
    return obs


# -- robots -------------------------------------------------------------------------------------
def check_robot(robot: Any, action: Any, *, steps: int = 3) -> None:
    """Check ``robot`` against ``world.base.Robot``: reset, step, rate, and the seeding rule.

    ``action`` is one valid action for the robot (a ``Command`` for the mobile robot, a
    ``ManipAction`` for the manipulator). The robot is reset and stepped a few times: the same
    seed must give the same observations, ``reset()`` without a seed must not depend on OS
    entropy, time must advance by one control period per step.
    """
    problems = _Problems(f"robot {type(robot).__name__}")
    for hook in ("reset", "step"):
        if not callable(getattr(robot, hook, None)):
            problems.add(
                f"it has no {hook}() method; a robot provides reset(seed) -> "
                f"observation and step(action) -> observation"
            )
    rate = getattr(robot, "rate", None)
    if not (isinstance(rate, int | float) and math.isfinite(rate) and rate > 0):
        problems.add(f"rate must be its control rate in Hz (a positive number), got {rate!r}")
    problems.raise_any()

    first = problems.attempt(
        "reset(seed=7) and step(action)", lambda: _rollout(robot, action, steps, 7)
    )
    if first is None:
        problems.raise_any()
    if not dataclasses.is_dataclass(first[0]):
        problems.add(
            f"reset() returned a {type(first[0]).__name__}; an observation is a (frozen) dataclass"
        )
    if any(type(o) is not type(first[0]) for o in first):
        problems.add("step() returned a different observation type from reset()")
    times = [getattr(o, "t", None) for o in first]
    if not all(isinstance(t, int | float) and math.isfinite(t) for t in times):
        problems.add("observations need a finite time t [s]")
    elif rate:
        dt = np.diff(np.asarray(times, dtype=float))
        if not np.allclose(dt, 1.0 / float(rate), rtol=1e-6, atol=1e-9):
            problems.add(
                f"time advanced by {dt.tolist()} s per step; one step is one control "
                f"period, 1/rate = {1.0 / float(rate):g} s"
            )
    again = problems.attempt("a second reset(seed=7)", lambda: _rollout(robot, action, steps, 7))
    if again is not None and not all(_same(a, b) for a, b in zip(first, again, strict=True)):
        problems.add(
            "reset(seed=7) twice gave different observations; draw the layout and "
            "every noise sample from numpy.random.default_rng(seed)"
        )

    def unseeded() -> list[Any]:
        robot.reset(11)
        return _rollout(robot, action, steps, None)

    a = problems.attempt("reset() without a seed", unseeded)
    b = problems.attempt("reset() without a seed", unseeded)
    if a is not None and b is not None and not all(_same(x, y) for x, y in zip(a, b, strict=True)):
        problems.add(
            "reset() without a seed differs between identical histories: it must go "
            "on from the previous reset's generator, never from OS entropy"
        )
    problems.raise_any()


# -- primitives ---------------------------------------------------------------------------------
def sample_observations(count: int = 12, seed: int = 0) -> list[Any]:
    """Mobile-robot observations from random free poses in the built-in worlds."""
    from repertoire.world.mobile import DiffDriveRobot
    from repertoire.world.worlds import load_world, world_names

    rng = np.random.default_rng(seed)
    names = world_names()
    out = []
    for k in range(count):
        robot = DiffDriveRobot(load_world(names[k % len(names)]), sensor_noise=0.01)
        out.append(robot.reset(int(rng.integers(2**31)), start="random"))
    return out


def check_primitive(primitive: Any, observations: Iterable[Any] | None = None) -> None:
    """Check a navigation primitive: name, precondition -> bool, vote -> robot-frame 2-vector of
    length <= 1, JSON-ready params that rebuild it, and no state kept between calls.

    ``observations`` default to a dozen from random poses in the built-in worlds.
    """
    from repertoire.behaviors.primitive import Primitive

    label = getattr(primitive, "name", "") or type(primitive).__name__
    problems = _Problems(f"primitive {label!r}")
    if not isinstance(primitive, Primitive):
        problems.add("it is not a repertoire.behaviors.primitive.Primitive subclass instance")
        problems.raise_any()
    if not isinstance(primitive.name, str) or not primitive.name:
        problems.add("its class needs a non-empty name (name: ClassVar[str] = 'my-primitive')")
    params = problems.attempt("params()", primitive.params)
    if params is not None:
        try:
            json.dumps(params)
        except (TypeError, ValueError):
            problems.add(
                f"params() {params!r} is not JSON-ready; keep parameters numbers or "
                "strings so a policy file can store them"
            )
        rebuilt = problems.attempt("rebuilding it from params()", lambda: type(primitive)(**params))
        if rebuilt is not None and rebuilt != primitive:
            problems.add("rebuilding it from params() gives a different primitive")
    for k, obs in enumerate(observations if observations is not None else sample_observations()):
        pre = problems.attempt(f"precondition(obs {k})", lambda o=obs: primitive.precondition(o))
        if pre is not None and not isinstance(pre, bool | np.bool_):
            problems.add(f"precondition() returned {type(pre).__name__}; return a bool")
        vote = problems.attempt(f"vote(obs {k})", lambda o=obs: primitive.vote(o))
        if vote is None:
            continue
        v = np.asarray(vote, dtype=float)
        if v.shape != (2,) or not np.all(np.isfinite(v)):
            problems.add(
                f"vote() returned {v!r} on obs {k}; return 2 finite numbers (x "
                "forward, y left, robot frame)"
            )
        elif float(np.hypot(*v)) > 1.0 + 1e-9:
            problems.add(
                f"vote() has length {float(np.hypot(*v)):.3f} on obs {k}; a vote's "
                "length is its strength, in [0, 1]"
            )
        again = problems.attempt(f"vote(obs {k}) again", lambda o=obs: primitive.vote(o))
        if again is not None and not np.array_equal(np.asarray(again, dtype=float), v):
            problems.add(
                "vote() gave another answer for the same observation; primitives are stateless"
            )
        if len(problems.items) > 6:
            break
    problems.raise_any()


# -- policies -----------------------------------------------------------------------------------
def check_policy(policy: Any, *, world: str = "t-junction", steps: int = 50) -> None:
    """Check a fusion policy (object or JSON file): it round-trips through its file format,
    names known primitives, has finite weights, and drives a robot with finite commands."""
    from repertoire.behaviors.policy import FusionPolicy
    from repertoire.world.mobile import DiffDriveRobot
    from repertoire.world.worlds import load_world

    if isinstance(policy, str | os.PathLike):
        policy = FusionPolicy.load(policy)  # a file that does not parse fails here, in one line
    problems = _Problems("the fusion policy")
    if not isinstance(policy, FusionPolicy):
        problems.add(f"it is a {type(policy).__name__}, not a FusionPolicy")
        problems.raise_any()
    data = problems.attempt("to_dict()", policy.to_dict)
    if data is not None:
        again = problems.attempt("from_dict(to_dict())", lambda: FusionPolicy.from_dict(data))
        if again is not None and again.to_dict() != data:
            problems.add("to_dict() -> from_dict() does not give the same policy back")
    weights = [w for table in (policy.default, *policy.contexts.values()) for w in table.values()]
    if not np.all(np.isfinite(np.asarray(weights, dtype=float))):
        problems.add("some context weights are not finite; relearn the policy")
    robot = DiffDriveRobot(load_world(world), sensor_noise=0.01)

    def drive() -> list[Any]:
        obs = robot.reset(0)
        policy.reset(0)
        commands = []
        for _ in range(steps):
            command = policy(obs)
            commands.append(command)
            obs = robot.step(command)
        return commands

    commands = problems.attempt(f"driving {steps} steps in {world}", drive)
    if commands is not None and not np.all(np.isfinite(np.asarray(commands, dtype=float))):
        problems.add("it issued non-finite commands")
    problems.raise_any()


# -- demonstrations -----------------------------------------------------------------------------
def check_demonstration(demo: Any) -> None:
    """Check a demonstration (object or Parquet file) a learner is about to read: its schema,
    finite poses and commands, strictly increasing time at the recorded rate, the metadata a
    learner needs, and (navigation) votes and activity for every recorded primitive."""
    from repertoire.demonstration.dataset import Demonstration

    if isinstance(demo, str | os.PathLike):
        demo = Demonstration.read(demo)  # a file that does not parse fails here, in one line
    problems = _Problems(f"demonstration {getattr(demo, 'name', '?')!r}")
    if not isinstance(demo, Demonstration):
        problems.add(f"it is a {type(demo).__name__}, not a Demonstration")
        problems.raise_any()
    problems.attempt("the schema check", demo.validate)
    kind = demo.meta.get("kind")
    if kind not in ("nav", "manip"):
        problems.add(f"metadata kind is {kind!r}; record with repertoire (nav or manip)")
    rate = demo.meta.get("rate")
    if not (isinstance(rate, int | float) and math.isfinite(rate) and rate > 0):
        problems.add(f"metadata rate is {rate!r}; it must be the control rate in Hz")
    if len(demo) < 2:
        problems.add(f"it has {len(demo)} rows; record at least two control steps")
    if demo.has("t") and len(demo) >= 2:
        t = np.asarray(demo.column("t"), dtype=float)
        dt = np.diff(t)
        if not np.all(np.isfinite(t)) or np.any(dt <= 0):
            problems.add("time t is not finite and strictly increasing")
        elif rate and not np.allclose(dt, 1.0 / float(rate), rtol=1e-3, atol=1e-6):
            problems.add(
                f"time steps ({float(np.median(dt)):g} s median) do not match the "
                f"recorded rate {rate} Hz"
            )
    numeric = [c for c in _core_columns(kind) if demo.has(c)]
    for name in numeric:
        values = np.asarray(demo.column(name), dtype=float)
        if not np.all(np.isfinite(values)):
            problems.add(f"column {name} has NaN or infinite values")
    if kind == "nav":
        for primitive in demo.primitives:
            for column in (f"vote.{primitive}.x", f"vote.{primitive}.y", f"active.{primitive}"):
                if not demo.has(column):
                    problems.add(
                        f"primitive {primitive} is listed in the metadata but column "
                        f"{column} is missing"
                    )
    if kind == "manip" and not demo.has("label"):
        problems.add(
            "a manipulator demonstration needs a label column (the demonstrated "
            "behavior) to train a recognizer"
        )
    problems.raise_any()


def _core_columns(kind: Any) -> Sequence[str]:
    if kind == "nav":
        return ("pose.x", "pose.y", "pose.theta", "cmd.v", "cmd.omega")
    if kind == "manip":
        return ("ee.x", "ee.y", "ee.z", "wrench.fx", "wrench.fy", "wrench.fz")
    return ()
