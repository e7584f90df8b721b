"""A saved fusion policy as a teacher (``fusion:PATH``), to test that a learned style recovers.

A learned policy is a command source like any teacher, so it can drive the recorder in a
teacher's place: a learner fitted to the policy's own demonstrations should get its weights back.

    >>> teacher = PolicyTeacher("keep-right.policy.json")
    >>> teacher.reset(seed=0)
    >>> command = teacher(obs)                       # the policy's Command for one observation
    >>> teacher.spec, teacher.params()
    ('fusion:keep-right.policy.json', {'path': 'keep-right.policy.json'})
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from repertoire.behaviors.policy import FusionPolicy
from repertoire.world.observation import Command, Observation


class PolicyTeacher:
    """``fusion:PATH``: drives by a saved fusion policy, to test that a learned style recovers."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.policy = FusionPolicy.load(self.path)
        self.name = self.spec = f"fusion:{self.path}"

    def reset(self, seed: int | None = None) -> None:
        """Reset the policy (fusion policies are stateless)."""
        self.policy.reset(seed)

    def __call__(self, obs: Observation) -> Command:
        """The policy's command for this observation."""
        return self.policy(obs)

    def params(self) -> dict[str, Any]:
        """The policy file, for demonstration metadata."""
        return {"path": str(self.path)}
