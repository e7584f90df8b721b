"""The public Python API: every operation the CLI, the studio and the examples stand on.

Each function takes plain values (names, paths, seeds) or the library's own objects, does one
whole job, and returns a typed result whose ``summary()`` is the JSON line the CLI prints. The
``repertoire`` command is a thin shell over these functions: it parses, calls one, prints.

    >>> import repertoire as rp
    >>> run = rp.record_nav("two-corridors", "keep-left", steps=300, seed=1)
    >>> learned = rp.learn_fusion([run.demonstration], n_particles=200)
    >>> drive = rp.run_policy("t-junction", learned.policy, steps=200, seed=2)
    >>> sorted(drive.summary())[:3]
    ['collisions', 'final_pose', 'min_clearance_m']

Navigation (the fusion paper): ``load_world``, ``record_nav``, ``learn_fusion``,
``run_policy``. Manipulation (the recognition paper): ``record_manip``, ``learn_recognizer``,
``recognize``, ``execute_diagram``. Experiments and pictures: ``run_experiment``, ``run_demo``,
``plot_demonstration``, ``describe_worlds``.

Progress: every long function takes ``progress(done, total)``, called as work advances.
Bad input raises a ``repertoire.errors.RepertoireError`` subclass naming the problem and the fix.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from repertoire.errors import ParameterError, PoseError, UnknownNameError
from repertoire.files import Outputs, check_output, removed_on_failure
from repertoire.world.base import describe_source

if TYPE_CHECKING:
    from repertoire.behaviors.policy import FusionPolicy
    from repertoire.demonstration.dataset import Demonstration
    from repertoire.demonstration.foreign import ColumnMap
    from repertoire.demonstration.record import Run
    from repertoire.demonstration.record_manip import ManipRun
    from repertoire.learning.diagram import BehaviorDiagram
    from repertoire.learning.fusion_estimator import FusionEstimator
    from repertoire.learning.recognition import BehaviorRecognizer, Recognition
    from repertoire.programs.sequencer import ExecutionRun
    from repertoire.world.worlds import World

PathLike = str | os.PathLike[str]
Progress = Callable[[int, int], None]

#: the seed of the learners when none is given: the same call learns the same model
DEFAULT_SEED = 0
#: the upper limits of a run's parameters; beyond them a run is a mistake, not an experiment.
#: Each is checked before any work, and named with its value in the error message.
MAX_STEPS = (
    1_000_000  # control steps of one run (a day at 10 Hz; rows are streamed, not preallocated)
)
MAX_RUNS = 1_000  # runs per test of an experiment or of the demo
MAX_SENSOR_NOISE = 1.0  # [m] laser range std; beyond it the laser sees nothing of the world
MAX_PHYSICS_RATE = 10_000.0  # [Hz] MuJoCo steps per simulated second (the default is 500)
MAX_TIMEOUT_FACTOR = 100.0  # a diagram segment's timeout, in times its demonstrated duration


# -- worlds -------------------------------------------------------------------------------------
def load_world(world: World | PathLike, *, goal: Sequence[float] | None = None) -> World:
    """A built-in world by name, or a ROS map_server YAML by path; ``goal`` adds a green target.

    >>> load_world("t-junction").name
    't-junction'
    >>> load_world("two-corridors", goal=(12.5, 3.0)).targets[-1].x
    12.5
    """
    from repertoire.world.worlds import World as _World
    from repertoire.world.worlds import load_world as _load

    loaded = world if isinstance(world, _World) else _load(world)
    if goal is not None:
        gx, gy = _finite(goal, 2, "goal", "12.5,3.0", param="goal")
        loaded = loaded.with_goal(gx, gy)
    return loaded


def describe_worlds() -> list[tuple[str, str, str]]:
    """(name, description, size) of each built-in world, for listing.

    >>> [row[0] for row in describe_worlds()][:2]
    ['corridor-floor', 'two-corridors']
    """
    from repertoire.world.worlds import describe_worlds as _describe

    return _describe()


# -- navigation ---------------------------------------------------------------------------------
def record_nav(
    world: World | PathLike,
    teacher: Any,
    *,
    start: Sequence[float] | Literal["random"] | None = None,
    steps: int = 3000,
    seed: int = 0,
    goal: Sequence[float] | None = None,
    sensor_noise: float = 0.01,
    progress: Progress | None = None,
) -> Run:
    """A teacher drives the mobile robot; every primitive's precondition and vote is logged.

    ``teacher`` is a name (``keep-left``, ``keep-right``, ``center``, ``slalom``,
    ``fusion:POLICY.json``) or any command source (``reset(seed)``, ``source(obs) -> Command``).
    Without ``start`` the run starts at the world's own start pose; ``start="random"`` draws a
    free pose from ``seed``. The run stops early when the robot reaches a goal target.

        >>> run = record_nav("two-corridors", "keep-right", steps=100, seed=1)
        >>> run.steps, run.collisions
        (100, 0)
    """
    from repertoire.demonstration.teachers import make_teacher

    source = make_teacher(teacher) if isinstance(teacher, str) else teacher
    label = teacher if isinstance(teacher, str) else describe_source(source)
    return _drive(
        world,
        source,
        label,
        start=start,
        steps=steps,
        seed=seed,
        goal=goal,
        sensor_noise=sensor_noise,
        progress=progress,
    )


def run_policy(
    world: World | PathLike,
    policy: FusionPolicy | PathLike,
    *,
    start: Sequence[float] | Literal["random"] | None = None,
    steps: int = 3000,
    seed: int = 0,
    goal: Sequence[float] | None = None,
    sensor_noise: float = 0.01,
    progress: Progress | None = None,
) -> Run:
    """A fusion policy (an object or a policy JSON file) drives the robot by itself.

    The run is logged exactly as ``record_nav`` logs a teacher (the policy's primitives with
    its parameters, plus every other navigation primitive), so a run is also a demonstration.

        >>> from repertoire.behaviors.policy import hand_tuned_policy
        >>> run_policy("t-junction", hand_tuned_policy(), steps=50, seed=0).steps
        50
    """
    from repertoire.behaviors.policy import FusionPolicy as _Policy

    if isinstance(policy, _Policy):
        source, label = policy, "policy"
    else:
        source, label = _Policy.load(policy), f"policy:{Path(policy).name}"
    return _drive(
        world,
        source,
        label,
        start=start,
        steps=steps,
        seed=seed,
        goal=goal,
        sensor_noise=sensor_noise,
        progress=progress,
    )


def _drive(
    world: World | PathLike,
    source: Any,
    label: str,
    *,
    start: Sequence[float] | Literal["random"] | None,
    steps: int,
    seed: int,
    goal: Sequence[float] | None,
    sensor_noise: float,
    progress: Progress | None,
) -> Run:
    """Record ``source`` driving in ``world``: the one recording rule of both functions above."""
    from repertoire.demonstration.record import NavLog, Recorder, repertoire_for
    from repertoire.world.mobile import DiffDriveRobot

    check_steps(steps)
    check_seed(seed)
    if not (
        isinstance(sensor_noise, int | float)
        and math.isfinite(sensor_noise)
        and 0 <= sensor_noise <= MAX_SENSOR_NOISE
    ):
        raise ParameterError(
            f"sensor noise must be a number >= 0 and at most {MAX_SENSOR_NOISE:g} m "
            f"(0 = exact readings), got {sensor_noise!r}",
            param="sensor_noise",
        )
    where = load_world(world, goal=goal)
    pose: Any = start
    if start is not None and not isinstance(start, str):
        pose = _finite(start, 3, "start", "2.0,1.5,0.0", param="start")
    elif isinstance(start, str) and start != "random":
        raise ParameterError(
            f"start must be a pose (x, y, theta) or 'random', got {start!r}", param="start"
        )
    robot = DiffDriveRobot(where, sensor_noise=float(sensor_noise))
    recorder = Recorder(robot, NavLog(repertoire_for(source)))
    return recorder.record(
        source, steps=steps, seed=seed, start=pose, meta={"teacher": label}, on_step=progress
    )


@dataclass
class LearnedPolicy:
    """A fusion policy learned from demonstrations, with the estimator that learned it."""

    policy: FusionPolicy
    estimator: FusionEstimator
    demonstrations: list[Demonstration]
    agreement: dict[str, float]  # per demonstration: mean cosine of fused and shown direction

    def save(self, path: PathLike) -> Path:
        """Write the policy JSON atomically; the file alone can drive a robot."""
        return self.policy.save(path)

    def write_report(self, folder: PathLike) -> Path:
        """Posterior plots, weights per context and ``report.html`` in ``folder``."""
        from repertoire.evaluation.fusion_report import write_fusion_report

        return Path(write_fusion_report(self.estimator, self.demonstrations, folder))

    def summary(self) -> dict[str, Any]:
        """The figures a user checks first, JSON-ready."""
        est = self.estimator
        return {
            "method": est.method,
            "primitives": list(est.primitives_),
            "contexts": len(est.contexts_),
            "agreement": self.agreement,
        }


def learn_fusion(
    demos: Sequence[Demonstration | PathLike] | Demonstration | PathLike,
    *,
    progress: Progress | None = None,
    **estimator_params: Any,
) -> LearnedPolicy:
    """Fusion weights per precondition context from demonstrations (the particle filter).

    ``estimator_params`` are ``FusionEstimator``'s (``primitives``, ``method``,
    ``n_particles``, ``likelihood``, ``coverage_margin``, ``random_state``, ...), with its
    defaults where left out, except ``random_state``, which is ``DEFAULT_SEED`` (0) unless
    given, so that the same call learns the same policy.

        >>> run = record_nav("two-corridors", "keep-left", steps=300, seed=1)
        >>> learned = learn_fusion(run.demonstration, n_particles=200)
        >>> learned.summary()["method"]
        'pf'
    """
    estimator = fusion_estimator(estimator_params, "learn_fusion")  # checked before any reading
    table = _demonstrations(demos)
    estimator.fit(table, progress=progress)
    agreement = {d.name: round(float(estimator.score(d)), 4) for d in table}
    return LearnedPolicy(estimator.policy_, estimator, table, agreement)


def fusion_estimator(params: dict[str, Any], caller: str) -> FusionEstimator:
    """A ``FusionEstimator`` of ``params`` (seeded with ``DEFAULT_SEED`` unless given), every
    parameter checked: an unknown name, a value out of range or above its limit fails here,
    before any demonstration is read or recorded."""
    from repertoire.learning.fusion_estimator import FusionEstimator as _Estimator

    unknown = sorted(set(params) - set(_Estimator().get_params()))
    if unknown:
        raise ParameterError(
            f"{caller} has no parameter {unknown[0]!r}; the estimator's "
            f"parameters are: {', '.join(sorted(_Estimator().get_params()))}",
            param=unknown[0],
        )
    primitives = params.get("primitives")
    if primitives is not None:
        _check_primitives(primitives)
    seed = params.get("random_state", DEFAULT_SEED)
    if seed is not None and not hasattr(seed, "bit_generator"):  # a Generator is fine too
        check_seed(seed)
    estimator = _Estimator(**{"random_state": DEFAULT_SEED, **params})
    estimator.check_params()
    return estimator


def _check_primitives(primitives: Sequence[str]) -> None:
    from repertoire.behaviors.primitive import names

    known = names()
    unknown = [n for n in primitives if n not in known]
    if unknown:
        raise UnknownNameError(
            f"unknown primitive {unknown[0]!r}; choose from: {', '.join(known)}", param="primitives"
        )


# -- manipulation -------------------------------------------------------------------------------
def record_manip(
    task: str,
    *,
    seed: int = 0,
    rate: float = 50.0,
    physics_rate: float = 500.0,
    max_seconds: float = 240.0,
    progress: Progress | None = None,
) -> ManipRun:
    """A scripted person teleoperates the mobile manipulator through ``task`` (door, window,
    household); every channel and the demonstrated behavior label are logged.

        >>> run = record_manip("door", seed=3, max_seconds=2.0)
        >>> run.demonstration.meta["task"]
        'door'
    """
    from repertoire.demonstration.record_manip import ManipLog, Recorder, check_rates, steps_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.manipulator.robot import MobileManipulator

    check_seed(seed)
    from repertoire.demonstration.teachers.manipulation import TEACHERS

    if task not in TEACHERS:  # the tasks a scripted person demonstrates
        raise UnknownNameError(
            f"unknown manipulator task {task!r}; choose one of: {', '.join(TEACHERS)}",
            param="task",
        )
    teacher = make_teacher(task, seed=seed)  # the task's scripted person
    if isinstance(physics_rate, int | float) and physics_rate > MAX_PHYSICS_RATE:
        raise ParameterError(
            f"the physics rate must be at most {MAX_PHYSICS_RATE:,.0f} Hz, got {physics_rate:g}; "
            "500 Hz (the default) is what the controllers were tuned at",
            param="physics_rate",
        )
    check_rates(rate, physics_rate)
    if not (
        isinstance(max_seconds, int | float)
        and math.isfinite(max_seconds)
        and 0 < max_seconds * rate <= MAX_STEPS
    ):
        raise ParameterError(
            f"max seconds must be > 0 and at most {MAX_STEPS:,} control steps "
            f"at {rate:g} Hz, got {max_seconds!r}",
            param="max_seconds",
        )
    robot = MobileManipulator(task=task, physics_rate=physics_rate, control_rate=rate)
    recorder = Recorder(robot, ManipLog())
    began = time.perf_counter()
    run = recorder.record(teacher, steps=steps_for(robot, max_seconds), seed=seed, on_step=progress)
    wall = time.perf_counter() - began
    run.extra["real_time_factor"] = round(run.seconds / wall, 1) if wall > 0 else None
    return run


@dataclass
class LearnedRecognizer:
    """A trained behavior recognizer and what it was trained on."""

    model: BehaviorRecognizer
    demonstrations: list[str]
    extended: bool = False

    def save(self, path: PathLike) -> Path:
        """Write the model file atomically (``.model``)."""
        return self.model.save(path)

    def summary(self) -> dict[str, Any]:
        """The figures a user checks first, JSON-ready."""
        m = self.model
        return {
            "svm": m.svm,
            "window_s": float(m.window_s),
            "labels": list(m.labels_),
            "features": list(m.features_),
            "cv_score": None if m.cv_score_ is None else round(float(m.cv_score_), 4),
            "missing_features": m.missing_features_,
            "demonstrations": self.demonstrations,
            "extended": self.extended,
        }


def learn_recognizer(
    demos: Sequence[Demonstration | PathLike] | Demonstration | PathLike,
    *,
    base: BehaviorRecognizer | PathLike | None = None,
    columns: ColumnMap | None = None,
    rate: float | None = None,
    derive: bool = True,
    decoder: bool = False,
    **params: Any,
) -> LearnedRecognizer:
    """Train a behavior recognizer on labelled manipulator demonstrations.

    With ``base`` (a recognizer or a ``.model`` file), the new demonstrations are added to the
    base model's training data and the model is retrained on the merge, so the old behaviors
    keep being recognised (the paper's way of adding a behavior). ``params`` are
    ``BehaviorRecognizer``'s (``svm``, ``window_s`` [s], ``random_state``, ...), with its defaults
    where left out, except ``random_state``, which is ``DEFAULT_SEED`` (0) unless given.

    Files from other tools: ``columns`` maps our column names to a file's (``{"ee.x":
    "pos_x", "label": "phase"}``, or a YAML / JSON file of that mapping) and ``rate`` [Hz]
    builds ``t`` for files without one; each file path is then read by
    ``demonstration.foreign.read_foreign`` (a ``.csv`` always is). Features whose channels a
    file lacks are left out and listed in ``missing_features``; units are not converted.
    ``decoder=True`` also learns the diagram decoder (``recognize(..., decoder="diagram")``;
    five more SVM fits on the training demonstrations, at least five of them).

        >>> door = record_manip("door", seed=1).demonstration
        >>> learn_recognizer([door], svm="linear").summary()["labels"][:2]
        ['stand-still', 'force-following']
    """
    from repertoire.learning.recognition import BehaviorRecognizer as _Recognizer

    if params.get("random_state") is not None and not hasattr(params["random_state"], "rand"):
        params["random_state"] = check_seed(params["random_state"])  # a RandomState is fine
    table = _demonstrations(demos, columns, rate, manip=True, derive=derive)
    if base is not None:
        if params:
            raise ParameterError(
                f"an extended model keeps its base's parameters; leave out "
                f"{', '.join(sorted(params))} or train a new model",
                param=sorted(params)[0],
            )
        model = base if isinstance(base, _Recognizer) else _Recognizer.load(base)
        _check_window(table, float(model.window_s))
        model.extend(table)
        if decoder:
            model.learn_decoder(_decoder_demos(model, table))
        return LearnedRecognizer(model, [d.name for d in table], extended=True)
    unknown = sorted(set(params) - set(_Recognizer().get_params()))
    if unknown:
        raise ParameterError(
            f"learn_recognizer has no parameter {unknown[0]!r}; the "
            f"recognizer's parameters are: "
            f"{', '.join(sorted(_Recognizer().get_params()))}",
            param=unknown[0],
        )
    model = _Recognizer(**{"random_state": DEFAULT_SEED, **params})
    model._check_params()  # a window in samples is refused here, naming --window
    _check_window(table, float(model.window_s))
    if decoder and len(table) < 5:
        raise ParameterError(
            f"the diagram decoder is calibrated on 5 folds of the training demonstrations; "
            f"pass at least 5 (got {len(table)}) or leave out --decoder",
            param="decoder",
        )
    model.fit(table)
    if decoder:
        model.learn_decoder(table)
    return LearnedRecognizer(model, [d.name for d in table])


def _decoder_demos(model: BehaviorRecognizer, added: Sequence[Demonstration]) -> Any:
    """An extended model's decoder is learned from the demonstrations just added: the base's
    own training files are not kept, only their feature rows."""
    if len(added) < 5:
        raise ParameterError(
            f"the diagram decoder of an extended model is learned from the added "
            f"demonstrations; pass at least 5 with --add (got {len(added)}) or leave out "
            "--decoder",
            param="decoder",
        )
    return added


def _check_window(demos: Sequence[Demonstration], window_s: float) -> None:
    """ParameterError unless the feature window [s] fits in every demonstration."""
    from repertoire.learning.features import time_step, window_samples

    for demo in demos:
        samples = window_samples(window_s, time_step(demo))
        if samples > len(demo):
            raise ParameterError(
                f"the feature window of {window_s:g} s ({samples} samples) is longer than "
                f"{demo.name} ({len(demo)} samples); use a shorter --window or a longer "
                "demonstration",
                param="window_s",
            )


@dataclass
class RecognitionRun:
    """What recognition found in one demonstration, and its scores when the demo is labelled."""

    demonstration: Demonstration
    recognition: Recognition
    scores: dict[str, Any] | None  # frame accuracies and edit distance against the labels

    @property
    def diagram(self) -> BehaviorDiagram:
        """The recognised behavior diagram."""
        return self.recognition.diagram

    def plot(self, path: PathLike) -> Path:
        """Draw the demonstrated, raw and final labels over time (PNG, atomically)."""
        demo, rec = self.demonstration, self.recognition
        labels = demo.column("label") if demo.has("label") else None
        return Path(
            rec.diagram.plot(path, rec.t, demonstrated=labels, raw=rec.raw, final=rec.final)
        )

    def write_diagram(self, path: PathLike) -> Path:
        """Write the diagram with its learned switching conditions as XML, ready to execute."""
        from repertoire.learning.switching import learn_conditions

        return Path(learn_conditions(self.diagram, self.demonstration).to_xml(path))

    def summary(self) -> dict[str, Any]:
        """Sequence, segments and (for a labelled demonstration) the scores, JSON-ready."""
        diagram = self.diagram
        out: dict[str, Any] = {
            "sequence": diagram.sequence,
            "segments": [
                {"label": s.label, "start": round(s.start, 3), "end": round(s.end, 3)}
                for s in diagram.segments
            ],
        }
        if self.scores is not None:
            out.update(self.scores)
        if self.recognition.missing_features:
            out["missing_features"] = self.recognition.missing_features
        return out


def recognize(
    model: BehaviorRecognizer | PathLike,
    demo: Demonstration | PathLike,
    *,
    window: float = 0.3,
    hits: float = 13 / 15,
    max_pause: float = 2.0,
    columns: ColumnMap | None = None,
    rate: float | None = None,
    derive: bool = True,
    decoder: str = "vote",
) -> RecognitionRun:
    """Recognise the behaviors of one demonstration: raw labels, the vote, the diagram.

    ``window`` [s] / ``hits`` (a fraction): a behavior takes over when it holds ``hits`` of the
    per-sample votes of the last ``window`` seconds (samples from the file's own ``t``; the
    defaults are the paper's 13 of 15 at 50 Hz); an old-style whole number of hits is refused
    with its equivalent fraction; stand-stills shorter than ``max_pause`` seconds between two
    segments of one behavior are joined with them (0 keeps every pause), and segments shorter
    than ``vote.MIN_SEGMENT`` (0.5 s) are given to a neighbour. ``columns`` and ``rate`` read a
    file from another tool, as in ``learn_recognizer`` (pass the training's mapping).
    ``decoder="diagram"`` decides the final labels by the diagram decoder instead of the vote
    (a model learned with ``decoder=True``; see docs/decoding.md).

        >>> door = record_manip("door", seed=1).demonstration
        >>> model = learn_recognizer([door], svm="linear").model
        >>> recognize(model, door).summary()["sequence"][0]
        'stand-still'
    """
    from repertoire.learning.recognition import BehaviorRecognizer as _Recognizer
    from repertoire.learning.recognition import times_of
    from repertoire.learning.recognition_scores import recognition_scores
    from repertoire.learning.vote import check_vote_seconds, vote_samples

    check_vote_seconds(window, hits)  # bad or old-style values fail before any reading
    if decoder not in ("vote", "diagram"):
        raise ParameterError(f"unknown decoder {decoder!r}; use vote or diagram", param="decoder")
    if not (isinstance(max_pause, int | float) and max_pause >= 0 and math.isfinite(max_pause)):
        raise ParameterError(
            f"max pause must be >= 0 s, got {max_pause!r}; 0 keeps every pause", param="max_pause"
        )
    recognizer = model if isinstance(model, _Recognizer) else _Recognizer.load(model)
    (table,) = _demonstrations(demo, columns, rate, manip=True, derive=derive)
    samples, _ = vote_samples(times_of(table), window, hits)
    if samples > len(table):
        raise ParameterError(
            f"the vote window of {window:g} s ({samples} samples) is longer than {table.name} "
            f"({len(table)} samples); use a shorter --window",
            param="window",
        )
    result = recognizer.recognize(
        table, window=window, hits=hits, max_pause=max_pause, decoder=decoder
    )
    scores = recognition_scores(result, table) if table.has("label") else None
    return RecognitionRun(table, result, scores)


def execute_diagram(
    diagram: BehaviorDiagram | PathLike,
    task: str,
    *,
    seed: int = 0,
    timeout_factor: float = 3.0,
    progress: Progress | None = None,
) -> ExecutionRun:
    """The mobile manipulator executes a recognised behavior diagram by itself.

    ``task`` picks the scene (door, window, household) and ``seed`` its layout; a segment
    times out after ``timeout_factor`` times its demonstrated duration plus 5 s.

        >>> from repertoire.learning.diagram import BehaviorDiagram
        >>> run = execute_diagram(BehaviorDiagram.from_labels([0.0, 0.5], ["stand-still"] * 2),
        ...                       "door", seed=12)
        >>> run.summary()["completed"]
        True
    """
    from repertoire.learning.diagram import BehaviorDiagram as _Diagram
    from repertoire.programs.sequencer import DiagramExecutor, check_scene
    from repertoire.world.manipulator.robot import MobileManipulator

    check_seed(seed)
    if not (
        isinstance(timeout_factor, int | float)
        and not isinstance(timeout_factor, bool)
        and math.isfinite(timeout_factor)
        and 0 < timeout_factor <= MAX_TIMEOUT_FACTOR
    ):
        raise ParameterError(
            f"the timeout factor must be a number above 0 and at most {MAX_TIMEOUT_FACTOR:g} "
            f"(times a segment's demonstrated duration), got {timeout_factor!r}",
            param="timeout_factor",
        )
    loaded = diagram if isinstance(diagram, _Diagram) else _Diagram.from_xml(diagram)
    check_scene(loaded, task)  # an unknown task, or a fixture the scene lacks, fails first
    executor = DiagramExecutor(
        loaded, MobileManipulator(task=task, seed=seed), timeout_factor=timeout_factor
    )
    return executor.run(on_step=progress, seed=seed)


def import_rosbag(
    bag: PathLike,
    out: PathLike | None = None,
    *,
    rate: float = 10.0,
    topics: Mapping[str, str] | Sequence[str] | None = None,
    kind: Literal["mobile", "manipulator"] = "mobile",
    cmd_timeout: float | None = 0.5,
) -> Demonstration:
    """Read a ROS 2 bag (a folder, sqlite3 or MCAP storage, or an .mcap) or a ROS 1 .bag as a
    demonstration, written to ``out`` (Parquet) when given.

    ``topics`` maps TOPIC -> ROLE (or the CLI's ``["TOPIC=ROLE"]``); the defaults read a
    mobile base's ``/cmd_vel``, ``/scan`` and ``/odom``. Commands are held between messages
    and ``cmd_timeout`` seconds without one mean stop (``None``: held until the next, as a
    Neato's driver does); see docs/rosbag.md for every rule.

        >>> demo = import_rosbag("../shared/data/logs/neato-comprobo24/test-bag")  # doctest: +SKIP
        >>> len(demo)  # doctest: +SKIP
        568
    """
    from repertoire.demonstration import rosbag

    if topics is not None and not isinstance(topics, Mapping):
        topics = rosbag.parse_topic_args(list(topics))
    if out is None:
        return rosbag.read_rosbag(bag, rate=rate, topics=topics, kind=kind, cmd_timeout=cmd_timeout)
    check_output(out, ".parquet", param="out")
    return rosbag.import_rosbag(bag, out, rate, topics, kind, cmd_timeout=cmd_timeout)


# -- experiments, the demo, pictures ------------------------------------------------------------
def run_experiment(
    name: str,
    out: PathLike,
    *,
    seeds: Sequence[int] = (0,),
    runs: int | None = None,
    progress: Progress | None = None,
    **learning: Any,
) -> Any:
    """Reproduce one of the papers' experiments into ``out`` (report.html, results.json).

    ``name`` is ``scenario1``..``scenario3`` (the fusion paper; several ``seeds`` pool their
    runs), ``recognition`` (the recognition paper; one seed), or ``sort`` and
    ``status-check`` (the programs paper's tasks; one seed; ``objects`` is a list of
    ``ObjectSpec`` for sort, ``fixture`` "door" or "button" for status-check). ``learning``
    passes ``method``, ``n_particles`` and ``coverage_margin`` to the scenarios' estimator,
    and ``ablations`` (such as ``["reflex-off", "least-squares"]``) to the scenarios: the same
    seeds learned and tested once more per ablation, with an ``ablation`` column; and
    ``held_out_maps=True`` adds tours of the shared maps no default was tuned in.
    Returns the scenario's, the pooled or the recognition result (each with ``rows`` and
    ``report``).
    """
    seeds = [check_seed(s) for s in seeds]
    if not seeds:
        raise ParameterError("seeds is empty; pass at least one seed, such as 0", param="seeds")
    if runs is not None:
        check_runs(runs)
    if name in MANIPULATION_EXPERIMENTS:
        return _run_manipulation(name, Path(out), seeds, runs, progress, learning)
    if name == "recognition":
        from repertoire.evaluation.recognition_report import run_recognition

        if len(seeds) != 1:
            raise ParameterError(
                f"the recognition experiment takes one seed, got "
                f"{','.join(map(str, seeds))}; run it once per seed",
                param="seeds",
            )
        widened = {
            k: learning.pop(k) for k in ("widened", "rates", "held_out_first") if k in learning
        }
        if learning:
            raise ParameterError(
                f"the recognition experiment has no parameter "
                f"{sorted(learning)[0]!r}; it learns no fusion policy",
                param=sorted(learning)[0],
            )
        rates = _rates(widened.get("rates"))
        check_output(out, None, param="out")
        found: Any
        with Outputs() as outputs:
            staged = outputs.folder(out)
            if widened.get("widened"):
                from repertoire.evaluation.recognition_report import HELD_OUT_SEEDS, run_widened

                found = run_widened(
                    staged,
                    rates=rates,
                    seed=seeds[0],
                    progress=progress,
                    held_out_first=check_seed(widened.get("held_out_first", HELD_OUT_SEEDS[0])),
                )
            else:
                if "rates" in widened or "held_out_first" in widened:
                    raise ParameterError(
                        "--rates and --held-out-first belong to the widened experiment; "
                        "add --widened",
                        param="widened",
                    )
                found = run_recognition(staged, seed=seeds[0], runs=runs or 5, progress=progress)
        return _moved(found, staged, Path(out))
    from repertoire.evaluation.scenarios import SCENARIOS, run_scenario, run_scenario_seeds

    if name not in SCENARIOS:  # an unknown name fails before any work
        raise UnknownNameError(
            f"unknown experiment {name!r}; choose one of: "
            f"{', '.join([*SCENARIOS, 'recognition', *MANIPULATION_EXPERIMENTS])}"
        )
    allowed = {"method", "n_particles", "coverage_margin", "ablations", "held_out_maps"}
    unknown = sorted(set(learning) - allowed)
    if unknown:
        raise ParameterError(
            f"run_experiment has no parameter {unknown[0]!r}; the scenarios "
            f"take {', '.join(sorted(allowed))}",
            param=unknown[0],
        )
    if "ablations" in learning:  # an unknown ablation fails before any work
        from repertoire.evaluation.scenarios import check_ablations

        check_ablations(learning["ablations"])
    estimator_params = {
        k: v for k, v in learning.items() if k not in ("ablations", "held_out_maps")
    }
    fusion_estimator(estimator_params, "run_experiment")  # a bad --particles fails first
    check_output(out, None, param="out")
    with Outputs() as outputs:  # the whole folder appears at the end, or nothing does
        staged = outputs.folder(out)
        result: Any
        if len(seeds) == 1:
            result = run_scenario(
                name, staged, seed=seeds[0], runs=runs, progress=progress, **learning
            )
        else:
            result = run_scenario_seeds(
                name, staged, seeds, runs=runs, progress=progress, **learning
            )
    return _moved(result, staged, Path(out))


def _rates(rates: Sequence[float] | None) -> list[float]:
    """The widened recognition experiment's rates [Hz], checked: 10 to 10,000 each."""
    from repertoire.evaluation.recognition_report import RATES

    found = list(RATES if rates is None else rates)
    if not found:
        raise ParameterError("rates is empty; pass rates such as 50,100,200,500", param="rates")
    for rate in found:
        if not (isinstance(rate, int | float) and math.isfinite(rate) and 10 <= rate <= 10_000):
            raise ParameterError(
                f"rate {rate!r} Hz is out of range; use rates from 10 to 10000 Hz",
                param="rates",
            )
    return [float(r) for r in found]


def _moved(result: Any, staged: Path, out: Path) -> Any:
    """``result`` with every path into the staging folder ``staged`` pointing into ``out``."""
    if isinstance(result, Path):
        try:
            return out / result.relative_to(staged)
        except ValueError:
            return result
    if isinstance(result, list):
        return [_moved(r, staged, out) for r in result]
    if isinstance(result, tuple):
        return tuple(_moved(r, staged, out) for r in result)
    if dataclasses.is_dataclass(result) and not isinstance(result, type):
        for field in dataclasses.fields(result):
            value = getattr(result, field.name)
            if isinstance(value, Path | list | tuple) or dataclasses.is_dataclass(value):
                object.__setattr__(result, field.name, _moved(value, staged, out))
    return result


#: the programs paper's tasks on the mobile manipulator, and their own parameters
MANIPULATION_EXPERIMENTS = {"sort": ("objects",), "status-check": ("fixture",)}


def _run_manipulation(
    name: str,
    out: Path,
    seeds: Sequence[int],
    runs: int | None,
    progress: Progress | None,
    options: dict[str, Any],
) -> Any:
    """The sort and status-check experiments (one seed each; their own options only)."""
    if len(seeds) != 1:
        raise ParameterError(
            f"the {name} experiment takes one seed, got {','.join(map(str, seeds))}; run it "
            "once per seed",
            param="seeds",
        )
    allowed = MANIPULATION_EXPERIMENTS[name]
    unknown = sorted(k for k, v in options.items() if k not in allowed and v is not None)
    if unknown:
        raise ParameterError(
            f"the {name} experiment has no parameter {unknown[0]!r}"
            + (f"; it takes {', '.join(allowed)}" if allowed else ""),
            param=unknown[0],
        )
    given = {k: v for k, v in options.items() if v is not None}
    check_output(out, None, param="out")
    # the workspace's files name each other by path, so this folder is not staged; a failed
    # run removes it when it made it
    with removed_on_failure(out):
        if name == "sort":
            from repertoire.evaluation.sort_task import run_sort

            return run_sort(out, seed=seeds[0], runs=runs or 10, progress=progress, **given)
        from repertoire.evaluation.status_task import run_status_check

        return run_status_check(out, seed=seeds[0], runs=runs or 10, progress=progress, **given)


def run_demo(
    out: PathLike | None = None,
    *,
    seed: int = 0,
    steps: int = 2500,
    runs: int = 10,
    real_map: PathLike | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """The end-to-end demo (``repertoire demo``): two styles demonstrated, learned and driven
    in worlds they never saw; returns the summary it writes to ``out/summary.json``."""
    from repertoire.demo import run_demo as _run

    check_seed(seed)
    check_steps(steps)
    check_runs(runs)
    if real_map is not None:
        if not Path(real_map).is_file():
            raise ParameterError(
                f"the map {real_map} does not exist; pass a ROS map YAML file", param="real_map"
            )
        load_world(real_map)  # a map given on purpose is refused when bad, never skipped
    if out is not None:
        check_output(out, None, param="out")
    return _run(
        out=None if out is None else Path(out),
        seed=seed,
        steps=steps,
        real_map=None if real_map is None else Path(real_map),
        runs=runs,
        progress=progress,
    )


def plot_demonstration(
    demo: Demonstration | PathLike, out: PathLike, *, map: PathLike | None = None
) -> Path:
    """Draw a demonstration or run: a navigation path over its map, or a manipulator
    demonstration's channels over time with its label bands. Returns the PNG written.

    ``map`` draws a navigation run over another map (default: the world it was recorded in).
    """
    import logging

    from repertoire.errors import RepertoireError

    (table,) = _demonstrations(demo)
    table.require_rows(1)
    if table.meta.get("kind") == "manip":
        from repertoire.demonstration.record_manip import plot_channels

        if map is not None:
            raise ParameterError(
                "a map is for navigation runs; a manipulator demonstration "
                "has no map, leave it out",
                param="map",
            )
        return Path(plot_channels(table, out))
    from repertoire.evaluation.plots import plot_run

    grid = None
    spec = map if map is not None else _recorded_world(table)
    if spec is not None:
        try:
            grid = load_world(spec).grid
        except RepertoireError as err:
            if map is not None:
                raise
            logging.getLogger(__name__).warning("drawing without a map: %s", err)
    targets = [(t["x"], t["y"]) for t in table.meta.get("targets", [])]
    return Path(plot_run(table, grid, out, targets=targets))


def _recorded_world(demo: Demonstration) -> str | None:
    source = demo.meta.get("world_source")
    if source and source != "built-in":
        return str(source)
    world = demo.meta.get("world")
    return None if world is None else str(world)


# -- argument checks shared by every entry point -------------------------------------------------
def check_seed(seed: Any) -> int:
    """``seed`` as an int, or ParameterError: seeds are integers from 0 to 2**32 - 1."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ParameterError(
            f"a seed is an integer from 0 to {2**32 - 1}, got {seed!r}", param="seed"
        )
    return int(seed)


def check_runs(runs: Any) -> int:
    """``runs`` (per test) as an int from 1 to ``MAX_RUNS``, or ParameterError."""
    if isinstance(runs, bool) or not isinstance(runs, int) or not 1 <= runs <= MAX_RUNS:
        raise ParameterError(
            f"runs must be at least 1 and at most {MAX_RUNS:,}, got {runs!r}", param="runs"
        )
    return int(runs)


def check_steps(steps: Any) -> int:
    """``steps`` as an int from 1 to ``MAX_STEPS``, or ParameterError."""
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= MAX_STEPS:
        raise ParameterError(
            f"steps must be an integer from 1 to {MAX_STEPS:,}, got {steps!r}", param="steps"
        )
    return int(steps)


def _finite(
    values: Sequence[float] | str, count: int, what: str, example: str, *, param: str | None = None
) -> list[float]:
    """``count`` finite numbers from a sequence or a comma-separated text, or PoseError."""
    try:
        parts = values.split(",") if isinstance(values, str) else list(values)
        numbers = [float(v) for v in parts]
    except (TypeError, ValueError):
        numbers = []
    if len(numbers) != count or not all(math.isfinite(v) for v in numbers):
        raise PoseError(
            f"{what} must be {count} numbers like {example}, got {values!r}", param=param
        )
    return numbers


def _demonstrations(
    demos: Any,
    columns: ColumnMap | None = None,
    rate: float | None = None,
    *,
    manip: bool = False,
    derive: bool = True,
) -> list[Demonstration]:
    """A list of Demonstrations from one or many Demonstrations or Parquet / CSV paths.

    With a column mapping or a rate (or, for the manipulator's learners, ``manip``, a CSV), a
    path is read by ``read_foreign`` as a manipulator demonstration; a
    Demonstration object is taken as it is, so a mapping or rate given with one is refused.
    """
    from repertoire.demonstration.dataset import Demonstration as _Demo
    from repertoire.demonstration.foreign import column_map, is_foreign, read_foreign

    items = [demos] if isinstance(demos, _Demo | str | os.PathLike) else list(demos)
    if not items:
        raise ParameterError(
            "no demonstrations given; pass at least one Parquet file", param="demos"
        )
    foreign = columns is not None or rate is not None
    if foreign and any(isinstance(d, _Demo) for d in items):
        raise ParameterError(
            "columns and rate apply to files read from disk; pass paths, or read the "
            "table with demonstration.foreign.read_foreign first",
            param="columns" if columns is not None else "rate",
        )
    mapping = column_map(columns) if foreign else {}  # a bad mapping fails before any reading
    table = [
        d
        if isinstance(d, _Demo)
        else read_foreign(d, mapping, rate, derive=derive)
        if foreign or (manip and is_foreign(d))
        else _Demo.read(d)
        for d in items
    ]
    for d in table:
        d.require_rows(1)
    return table
