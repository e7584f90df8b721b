"""repertoire: teach a robot tasks by demonstration on top of a behavior-based controller.

    >>> import repertoire as rp
    >>> run = rp.record_nav("two-corridors", "keep-left", steps=300, seed=1)
    >>> policy = rp.learn_fusion([run.demonstration]).policy
    >>> rp.run_policy("t-junction", policy, seed=2).summary()["collisions"]
    0

    $ repertoire demo            # the same from the shell, with a report

The data flows one way, demonstrate -> learn -> compose -> execute, and the subpackages follow
that order: ``world`` (simulators and the robot contract), ``behaviors`` (the primitive
repertoire and its fusion), ``demonstration`` (teachers, recording, the Parquet format),
``learning`` (fusion estimation, recognition), ``programs`` (behavior programs: typed
ports, trainable action primitives, the XML behavior database, planning, the executor),
``evaluation`` (metrics, experiments, reports). The names below are the public API
(``repertoire.api``); they are imported on first use, so ``import repertoire`` stays fast.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from repertoire.version import __version__

#: public name -> the module that defines it
_EXPORTS: dict[str, str] = {
    **dict.fromkeys(
        (
            "load_world",
            "describe_worlds",
            "record_nav",
            "run_policy",
            "learn_fusion",
            "record_manip",
            "learn_recognizer",
            "recognize",
            "execute_diagram",
            "import_rosbag",
            "run_experiment",
            "run_demo",
            "plot_demonstration",
            "LearnedPolicy",
            "LearnedRecognizer",
            "RecognitionRun",
        ),
        "repertoire.api",
    ),
    **dict.fromkeys(
        (
            "load_database",
            "load_program",
            "check_program",
            "check_database",
            "run_program",
            "train_program",
            "plan",
            "feedback",
            "store_behavior",
            "import_pddl",
            "export_pddl",
            "export_btcpp",
        ),
        "repertoire.program_api",
    ),
    "Program": "repertoire.programs.database",
    "BehaviorDatabase": "repertoire.programs.database",
    "ProgramRun": "repertoire.programs.executor",
    "ActionPrimitive": "repertoire.programs.actions",
    "register_primitive": "repertoire.programs.registry",
    "Demonstration": "repertoire.demonstration.dataset",
    "Run": "repertoire.demonstration.record",
    "ManipRun": "repertoire.demonstration.record_manip",
    "ExecutionRun": "repertoire.programs.sequencer",
    "FusionPolicy": "repertoire.behaviors.policy",
    "FusionEstimator": "repertoire.learning.fusion_estimator",
    "BehaviorRecognizer": "repertoire.learning.recognition",
    "BehaviorDiagram": "repertoire.learning.diagram",
    "make_teacher": "repertoire.demonstration.teachers",
    "check_robot": "repertoire.checks",
    "check_primitive": "repertoire.checks",
    "check_policy": "repertoire.checks",
    "check_demonstration": "repertoire.checks",
    "RepertoireError": "repertoire.errors",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'repertoire' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:  # for type checkers and IDEs; at run time __getattr__ imports lazily
    from repertoire.api import (
        LearnedPolicy,
        LearnedRecognizer,
        RecognitionRun,
        describe_worlds,
        execute_diagram,
        learn_fusion,
        learn_recognizer,
        load_world,
        plot_demonstration,
        recognize,
        record_manip,
        record_nav,
        run_demo,
        run_experiment,
        run_policy,
    )
    from repertoire.behaviors.policy import FusionPolicy
    from repertoire.checks import check_demonstration, check_policy, check_primitive, check_robot
    from repertoire.demonstration.dataset import Demonstration
    from repertoire.demonstration.record import Run
    from repertoire.demonstration.record_manip import ManipRun
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.errors import RepertoireError
    from repertoire.learning.diagram import BehaviorDiagram
    from repertoire.learning.fusion_estimator import FusionEstimator
    from repertoire.learning.recognition import BehaviorRecognizer
    from repertoire.program_api import (
        check_database,
        check_program,
        export_btcpp,
        export_pddl,
        feedback,
        import_pddl,
        load_database,
        load_program,
        plan,
        run_program,
        store_behavior,
        train_program,
    )
    from repertoire.programs.actions import ActionPrimitive
    from repertoire.programs.database import BehaviorDatabase, Program
    from repertoire.programs.executor import ProgramRun
    from repertoire.programs.registry import register_primitive
    from repertoire.programs.sequencer import ExecutionRun
