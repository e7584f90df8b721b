"""The ``repertoire`` command: record demonstrations, run policies, draw runs, run the demo.

    $ repertoire worlds
    $ repertoire record nav --world two-corridors --teacher keep-right --out demo.parquet
    $ repertoire learn fusion demo.parquet --out policy.json --report report/
    $ repertoire run nav --world corridor-floor --policy policy.json --out run.parquet
    $ repertoire show demo.parquet --out demo.png
    $ repertoire record manip --task door --out door.parquet --seed 3
    $ repertoire show door.parquet                 # channels over time with the label bands
    $ repertoire learn recognizer door.parquet window.parquet --out rec.model
    $ repertoire recognize rec.model household.parquet --json --diagram household.xml
    $ repertoire run diagram household.xml --task household --seed 12
    $ repertoire experiment recognition --out runs/recognition
    $ repertoire demo

Bad input (an unknown name, a malformed file, an impossible pose) prints one line on stderr and
exits with code 2; no output file is left behind.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from repertoire import __version__
from repertoire.errors import ParameterError, PoseError, RepertoireError

log = logging.getLogger("repertoire")


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _floats(text: str, count: int, what: str, example: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise PoseError(f"{what} must be {count} comma-separated numbers like {example}, "
                        f"got {text!r}")
    return values


# learning.fusion_pf.COVERAGE_MARGIN in degrees, as text (argparse converts a text default with
# its type), so that --help needs no import of the learning stack
_COVERAGE_MARGIN_DEG = "20"


def _margin(text: str) -> float | None:
    """``--coverage-margin``: an angle in degrees, 0 to 180, as radians, or "off" (None)."""
    if text.strip().lower() == "off":
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value <= 180.0:
        raise argparse.ArgumentTypeError(f"expected an angle in degrees from 0 to 180, such as "
                                         f"20, or off, got {text!r}")
    return math.radians(value)


def _seeds(text: str) -> list[int]:
    """``--seed`` of an experiment: one integer or a comma-separated list of them."""
    try:
        seeds = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--seed takes an integer or a comma-separated list such as 0,1,2, got {text!r}"
        ) from None
    if any(s < 0 for s in seeds):
        raise argparse.ArgumentTypeError(f"--seed values must be >= 0, got {text!r}")
    return list(dict.fromkeys(seeds))


def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", required=True,
                   help="built-in world name (see `repertoire worlds`) or a ROS map YAML path")
    p.add_argument("--out", required=True, type=Path, help="output Parquet file")
    p.add_argument("--start", help="start pose x,y,theta [m, m, rad]; default: drawn from --seed")
    p.add_argument("--goal", help="place a green goal target at x,y [m]")
    p.add_argument("--steps", type=int, default=3000, help="maximum control steps (10 Hz)")
    p.add_argument("--seed", type=int, default=0, help="seed for start pose and sensor noise")
    p.add_argument("--sensor-noise", type=float, default=0.01,
                   help="sensor noise scale; laser range std [m] (0 = exact readings)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(prog="repertoire", description="Teach a robot tasks by demonstration: "
                     "record teachers, learn fusion policies, drive them, reproduce the paper.")
    parser.add_argument("--version", action="version", version=f"repertoire {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sub.add_parser("worlds", help="list the built-in worlds")

    record = sub.add_parser("record", help="record a demonstration")
    record_kind = record.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    nav = record_kind.add_parser("nav", help="a scripted teacher drives the mobile robot")
    _add_run_options(nav)
    nav.add_argument("--teacher", required=True,
                     help="keep-right, keep-left, center, slalom, or fusion:POLICY.json")

    manip = record_kind.add_parser(
        "manip", help="a scripted person teleoperates the mobile manipulator (door, window)")
    manip.add_argument("--task", required=True,
                       help="door, window or household (the paper's behavior sequences)")
    manip.add_argument("--out", required=True, type=Path, help="output Parquet file")
    manip.add_argument("--seed", type=int, default=0,
                       help="seed of the scene layout and of the demonstrator's style")
    manip.add_argument("--rate", type=float, default=50.0,
                       help="control rate [Hz]: one row per control step (25 Hz up to the "
                            "physics rate, dividing it)")
    manip.add_argument("--physics-rate", type=float, default=500.0,
                       help="MuJoCo physics rate [Hz] (500 or more recommended)")
    manip.add_argument("--max-seconds", type=float, default=240.0,
                       help="stop the recording after this much simulated time [s]")

    run = sub.add_parser("run", help="drive a learned or hand-written policy")
    run_kind = run.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    run_nav = run_kind.add_parser("nav", help="drive the mobile robot by a fusion policy")
    _add_run_options(run_nav)
    run_nav.add_argument("--policy", required=True, type=Path, help="fusion policy JSON file")
    run_diagram = run_kind.add_parser(
        "diagram", help="the mobile manipulator executes a recognised behavior diagram")
    run_diagram.add_argument("diagram", type=Path, help="behavior diagram XML "
                             "(`repertoire recognize ... --diagram D.xml`)")
    run_diagram.add_argument("--task", required=True, help="door, window or household scene")
    run_diagram.add_argument("--seed", type=int, default=0, help="seed of the scene layout")
    run_diagram.add_argument("--out", type=Path, help="write the executed run as Parquet")
    run_diagram.add_argument("--timeout-factor", type=float, default=3.0,
                             help="a segment times out after this many times its "
                                  "demonstrated duration (plus 5 s)")

    learn = sub.add_parser("learn", help="learn from demonstrations")
    learn_kind = learn.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    fusion = learn_kind.add_parser("fusion", help="fusion weights per context (particle filter)")
    fusion.add_argument("demos", nargs="+", type=Path, help="demonstration Parquet files")
    fusion.add_argument("--primitives",
                        help="comma-separated primitives to fuse (default: all recorded ones)")
    fusion.add_argument("--out", required=True, type=Path, help="policy JSON file to write")
    fusion.add_argument("--method", default="pf", choices=("pf", "lsq", "nnls"),
                        help="particle filter (paper) or a least-squares baseline")
    fusion.add_argument("--particles", type=int, default=1000, help="particles per context")
    fusion.add_argument("--likelihood", default="von-mises", choices=("von-mises", "paper"),
                        help="particle likelihood kernel")
    fusion.add_argument("--seed", type=int, default=0, help="seed of the particle filter")
    fusion.add_argument("--coverage-margin", type=_margin, metavar="DEG",
                        default=_COVERAGE_MARGIN_DEG,
                        help="drive a row with the default weights where a vote points more "
                             "than DEG outside the cone its context was shown (default: "
                             f"{_COVERAGE_MARGIN_DEG}; off: every context's weights wherever it "
                             "comes up)")
    fusion.add_argument("--report", type=Path, help="folder for plots and report.html")
    rec = learn_kind.add_parser("recognizer", help="behavior recognizer (features + SVM) from "
                                "labelled manipulator demonstrations")
    rec.add_argument("demos", nargs="*", type=Path, help="labelled demonstration Parquet files")
    rec.add_argument("--out", required=True, type=Path, help="model file to write (.model)")
    rec.add_argument("--svm", default="rbf", choices=("linear", "rbf", "crammer-singer"),
                     help="one-against-all linear or RBF, or the Crammer-Singer multi-class SVM")
    rec.add_argument("--window", type=int, default=10, help="feature window [samples]")
    rec.add_argument("--seed", type=int, default=0, help="random state of selection and CV")
    rec.add_argument("--add", nargs="+", type=Path, default=[],
                     help="new demonstrations to add to the --base model (retrains on the "
                          "merged data, so the old labels keep working)")
    rec.add_argument("--base", type=Path, help="the model to extend with --add")

    recognize = sub.add_parser("recognize", help="recognise the behaviors of a demonstration")
    recognize.add_argument("model", type=Path, help="model from `repertoire learn recognizer`")
    recognize.add_argument("demo", type=Path, help="demonstration Parquet file")
    recognize.add_argument("--window", type=int, default=15, help="vote window [samples]")
    recognize.add_argument("--hits", type=int, default=13,
                           help="votes a behavior needs in the window to take over")
    recognize.add_argument("--max-pause", type=float, default=1.0,
                           help="join a stand-still shorter than this [s] between two segments "
                                "of one behavior with them (a hesitation); 0 keeps every pause")
    recognize.add_argument("--json", action="store_true", help="print one JSON line")
    recognize.add_argument("--plot", type=Path, help="PNG of demonstrated, raw, final labels")
    recognize.add_argument("--diagram", type=Path,
                           help="write the diagram, with learned switching conditions, as XML")

    show = sub.add_parser("show", help="draw a demonstration or run")
    show.add_argument("file", type=Path, help="demonstration Parquet file")
    show.add_argument("--out", type=Path, help="PNG to write (default: beside the file)")
    show.add_argument("--map", help="map to draw under the path (default: the recorded world)")

    experiment = sub.add_parser("experiment", help="reproduce one of the paper's experiments")
    experiment.add_argument("name", help="scenario1, scenario2, scenario3 or recognition")
    experiment.add_argument("--out", type=Path, help="output folder (default runs/<name>-<stamp>/)")
    experiment.add_argument("--seed", type=_seeds, default=[0], metavar="S[,S...]",
                            help="seed of demonstrations, filter and starts; a list such as "
                                 "0,1,2 repeats a scenario per seed and pools the runs")
    experiment.add_argument("--method", default="pf", choices=("pf", "lsq", "nnls"))
    experiment.add_argument("--particles", type=int, default=1000)
    experiment.add_argument("--runs", type=int, help="runs per test (default: each test's own)")
    experiment.add_argument("--coverage-margin", type=_margin, metavar="DEG",
                            default=_COVERAGE_MARGIN_DEG,
                            help="learn the policies with this coverage margin, or off (see "
                                 f"learn fusion; default: {_COVERAGE_MARGIN_DEG})")

    demo = sub.add_parser("demo", help="record, drive and report the whole pipeline")
    demo.add_argument("--out", type=Path, help="output folder (default runs/<timestamp>/)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--steps", type=int, default=2500,
                      help="maximum steps per demonstration")
    demo.add_argument("--runs", type=int, default=10, help="jittered runs per test drive")
    demo.add_argument("--map", type=Path,
                      help="a real ROS map YAML to drive in too (default: willow_garage from "
                           "../shared/data/maps when present)")
    return parser


def _world(spec: str, goal: str | None) -> Any:
    from repertoire.world.worlds import load_world

    world = load_world(spec)
    if goal is not None:
        gx, gy = _floats(goal, 2, "--goal", "12.5,3.0")
        world = world.with_goal(gx, gy)
    return world


def _check_common(args: argparse.Namespace) -> None:
    if args.steps < 1:
        raise ParameterError(f"--steps must be at least 1, got {args.steps}")
    if not (args.sensor_noise >= 0 and math.isfinite(args.sensor_noise)):
        raise ParameterError(f"--sensor-noise must be >= 0, got {args.sensor_noise}")
    if args.out.suffix != ".parquet":
        raise ParameterError(f"--out must be a .parquet file, got {args.out}")


def _drive(args: argparse.Namespace, source: Any, teacher: str) -> dict[str, Any]:
    from repertoire.demonstration.record import Recorder, navigation_repertoire
    from repertoire.world.mobile import DiffDriveRobot

    world = _world(args.world, args.goal)
    robot = DiffDriveRobot(world, sensor_noise=args.sensor_noise)
    start = _floats(args.start, 3, "--start", "2.0,1.5,0.0") if args.start else None
    repertoire = (list(source.primitives) if hasattr(source, "primitives")
                  else navigation_repertoire())
    names = {p.name for p in repertoire}
    repertoire += [p for p in navigation_repertoire() if p.name not in names]
    recorder = Recorder(robot, repertoire)
    with _progress(args.steps, f"{teacher} in {world.name}") as advance:
        run = recorder.record(source, steps=args.steps, seed=args.seed, start=start,
                              meta={"teacher": teacher}, on_step=advance)
    run.demonstration.write(args.out)
    return run.summary()


def _progress(total: int, label: str) -> Any:
    """A rich progress bar on an interactive terminal; a no-op elsewhere."""
    import contextlib

    from rich.console import Console
    from rich.progress import Progress

    @contextlib.contextmanager
    def bar() -> Any:
        console = Console(stderr=True)
        with Progress(console=console, transient=True, disable=not console.is_terminal) as prog:
            task = prog.add_task(label, total=total)
            yield lambda n: prog.update(task, completed=n)

    return bar()


def cmd_worlds(args: argparse.Namespace) -> int:
    """Print the built-in worlds as a table."""
    from repertoire.world.worlds import describe_worlds

    rows = describe_worlds()
    width = max(len(r[0]) for r in rows)
    for name, description, size in rows:
        print(f"{name:<{width}}  {size:<12}  {description}")
    print("\nAny ROS map_server YAML (e.g. ../shared/data/maps/willow_garage/"
          "willow-full-0.05.yaml) is accepted as --world too.")
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    """Record a demonstration with a scripted teacher and print its summary."""
    from repertoire.demonstration.teachers import make_teacher

    if args.kind == "manip":
        return cmd_record_manip(args)
    _check_common(args)
    teacher = make_teacher(args.teacher)
    print(json.dumps(_drive(args, teacher, args.teacher)))
    return 0


def cmd_record_manip(args: argparse.Namespace) -> int:
    """Record a teleoperated manipulator demonstration and print one JSON line of figures."""
    import time

    from repertoire.demonstration.demonstrators import make_demonstrator
    from repertoire.demonstration.record_manip import ManipRecorder, check_rates

    if args.out.suffix != ".parquet":
        raise ParameterError(f"--out must be a .parquet file, got {args.out}")
    if not (args.max_seconds > 0 and math.isfinite(args.max_seconds)):
        raise ParameterError(f"--max-seconds must be > 0, got {args.max_seconds}")
    demonstrator = make_demonstrator(args.task, seed=args.seed)  # an unknown task fails first
    check_rates(args.rate, args.physics_rate)
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=args.task, seed=args.seed, physics_rate=args.physics_rate,
                              control_rate=args.rate)
    recorder = ManipRecorder(robot, max_seconds=args.max_seconds)
    start = time.perf_counter()
    total = math.ceil(args.max_seconds * args.rate)
    with _progress(total, f"{args.task} demonstration, seed {args.seed}") as advance:
        run = recorder.record(demonstrator, seed=args.seed,
                              on_step=lambda n, _total: advance(n))
    wall = time.perf_counter() - start
    run.demonstration.write(args.out)
    summary = run.summary()
    summary["real_time_factor"] = round(run.seconds / wall, 1) if wall > 0 else None
    summary["out"] = str(args.out)
    print(json.dumps(summary))
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """Drive a fusion policy, write the trajectory and print one JSON line of figures."""
    from repertoire.behaviors.fusion import FusionPolicy

    if args.kind == "diagram":
        return cmd_run_diagram(args)
    _check_common(args)
    policy = FusionPolicy.load(args.policy)
    print(json.dumps(_drive(args, policy, f"policy:{args.policy.name}")))
    return 0


def cmd_learn(args: argparse.Namespace) -> int:
    """Learn a fusion policy from demonstrations, save it, and print one JSON line."""
    from repertoire.behaviors.primitive import names as primitive_names
    from repertoire.demonstration.dataset import Demonstration
    from repertoire.errors import UnknownNameError
    from repertoire.learning.fusion_pf import FusionEstimator

    if args.kind == "recognizer":
        return cmd_learn_recognizer(args)
    if args.out.suffix != ".json":
        raise ParameterError(f"--out must be a .json policy file, got {args.out}")
    chosen = None
    if args.primitives:
        chosen = [n.strip() for n in args.primitives.split(",") if n.strip()]
        unknown = [n for n in chosen if n not in primitive_names()]
        if unknown:
            raise UnknownNameError(f"unknown primitive {unknown[0]!r} in --primitives; choose "
                                   f"from: {', '.join(primitive_names())}")
    demos = [Demonstration.read(path) for path in args.demos]
    estimator = FusionEstimator(primitives=chosen, method=args.method,
                                n_particles=args.particles, likelihood=args.likelihood,
                                coverage_margin=args.coverage_margin, random_state=args.seed)
    with _progress(1, "learning fusion weights per context") as advance:
        estimator.fit(demos, progress=lambda done, total: advance(done / total))
    policy_path = estimator.policy_.save(args.out)
    report = None
    if args.report:
        from repertoire.evaluation.fusion_report import write_fusion_report

        report = write_fusion_report(estimator, demos, args.report)
    summary = {
        "policy": str(policy_path), "method": args.method, "primitives": estimator.primitives_,
        "contexts": len(estimator.contexts_),
        "agreement": {d.name: round(estimator.score(d), 4) for d in demos},
        "report": str(report) if report else None,
    }
    print(json.dumps(summary))
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """Draw a recorded run over its map, or a manipulator run's channels with label bands."""
    from repertoire.demonstration.dataset import Demonstration

    demo = Demonstration.read(args.file)
    demo.require_rows(1)
    out = args.out or args.file.with_suffix(".png")
    if out.suffix != ".png":
        raise ParameterError(f"--out must be a .png file, got {out}")
    if demo.meta.get("kind") == "manip":
        from repertoire.demonstration.record_manip import plot_channels

        if args.map:
            raise ParameterError("--map is for navigation runs; a manipulator demonstration "
                                 "has no map, leave it out")
        plot_channels(demo, out)
        print(out)
        return 0
    from repertoire.evaluation.plots import plot_run
    from repertoire.world.worlds import load_world

    grid, targets = None, []
    spec = args.map or _recorded_world(demo)
    if spec is not None:
        try:
            grid = load_world(spec).grid
        except RepertoireError as err:
            if args.map:
                raise
            log.warning("drawing without a map: %s", err)
    targets = [(t["x"], t["y"]) for t in demo.meta.get("targets", [])]
    plot_run(demo, grid, out, targets=targets)
    print(out)
    return 0


def _recorded_world(demo: Any) -> str | None:
    source = demo.meta.get("world_source")
    if source and source != "built-in":
        return str(source)
    return demo.meta.get("world")


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run one of the paper's scenarios and print its table."""
    import datetime as dt

    from repertoire.evaluation.report import text_table
    from repertoire.evaluation.scenarios import (
        run_scenario,
        run_scenario_seeds,
        scenario,
    )

    if args.name == "recognition":
        return cmd_experiment_recognition(args)
    scenario(args.name)  # an unknown name fails before any work
    if args.runs is not None and args.runs < 1:
        raise ParameterError(f"--runs must be at least 1, got {args.runs}")
    out = args.out or Path("runs") / f"{args.name}-{dt.datetime.now():%Y%m%d-%H%M%S}"
    seeds = args.seed
    with _progress(1, f"{args.name}, seed{'s' if len(seeds) > 1 else ''} "
                      f"{','.join(map(str, seeds))}") as advance:
        def progress(done: int, total: int) -> None:
            advance(done / total)

        options = {"method": args.method, "n_particles": args.particles, "runs": args.runs,
                   "coverage_margin": args.coverage_margin, "progress": progress}
        if len(seeds) == 1:
            result = run_scenario(args.name, out, seed=seeds[0], **options)
        else:
            pooled = run_scenario_seeds(args.name, out, seeds, **options)
    if len(seeds) == 1:
        print(text_table(result.training, title=f"{result.scenario.title}: learning"))
        print()
        print(text_table(result.rows, title="tests of the learned policies"))
        print(f"\nreport: {result.report}")
        return 0
    for seed, one in zip(seeds, pooled.per_seed):
        print(text_table(one.training, title=f"{pooled.scenario.title}: learning, seed {seed}"))
        print()
    print(text_table(pooled.rows, title=f"tests of the learned policies, runs of seeds "
                                        f"{', '.join(map(str, seeds))} pooled"))
    print(f"\nreport: {pooled.report}")
    return 0


def cmd_run_diagram(args: argparse.Namespace) -> int:
    """Execute a behavior diagram on the manipulator and print one JSON line of figures."""
    from repertoire.demonstration.demonstrators import make_demonstrator
    from repertoire.learning.diagram import BehaviorDiagram
    from repertoire.programs.sequencer import DiagramExecutor

    if args.out is not None and args.out.suffix != ".parquet":
        raise ParameterError(f"--out must be a .parquet file, got {args.out}")
    make_demonstrator(args.task)  # an unknown task fails before any work
    diagram = BehaviorDiagram.from_xml(args.diagram)
    needs = {"turning": "door", "pulling": "door", "plane-move": "window"}
    scenes = {"door": {"door"}, "window": {"window"}, "household": {"door", "window"}}
    for label in diagram.sequence:
        if label in needs and needs[label] not in scenes[args.task]:
            raise ParameterError(f"the diagram has a {label} segment but the {args.task!r} "
                                 f"scene has no {needs[label]}; pick --task "
                                 f"{'household' if args.task != 'household' else needs[label]}")
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=args.task, seed=args.seed)
    executor = DiagramExecutor(diagram, robot, timeout_factor=args.timeout_factor)
    with _progress(1, f"executing {args.diagram.name} on {args.task} seed {args.seed}") as adv:
        run = executor.run(on_step=lambda n, total: adv(n / total))
    summary = run.summary()
    if args.out is not None:
        run.demonstration.write(args.out)
        summary["out"] = str(args.out)
    print(json.dumps(summary))
    return 0


def _read_labelled(paths: Sequence[Path], window: int) -> list[Any]:
    """Demonstrations to train on, each long enough for the feature window."""
    from repertoire.demonstration.dataset import Demonstration

    demos = []
    for path in paths:
        demo = Demonstration.read(path)
        demo.require_rows(1)
        if window > len(demo):
            raise ParameterError(f"--window {window} is larger than {path} ({len(demo)} "
                                 f"samples); use a window of at most {len(demo)}")
        demos.append(demo)
    return demos


def cmd_learn_recognizer(args: argparse.Namespace) -> int:
    """Train (or extend) a behavior recognizer, save it, and print one JSON line."""
    from repertoire.learning.recognition import BehaviorRecognizer

    if args.out.suffix != ".model":
        raise ParameterError(f"--out must be a .model file, got {args.out}")
    if args.window < 2:
        raise ParameterError(f"--window must be at least 2 samples, got {args.window}")
    if bool(args.add) != (args.base is not None):
        raise ParameterError("--add and --base go together: --base MODEL --add NEW.parquet "
                             "retrains MODEL on its data merged with the new demonstrations")
    if not args.demos and not args.add:
        raise ParameterError("pass at least one labelled demonstration (or --base and --add)")
    with _progress(1, "training the behavior recognizer") as advance:
        if args.base is not None:
            model = BehaviorRecognizer.load(args.base)
            new = _read_labelled([*args.demos, *args.add], int(model.window))
            model.extend(new)
        else:
            new = _read_labelled(args.demos, args.window)
            model = BehaviorRecognizer(svm=args.svm, window=args.window,
                                       random_state=args.seed).fit(new)
        advance(1)
    path = model.save(args.out)
    print(json.dumps({
        "model": str(path), "svm": model.svm, "window": int(model.window),
        "labels": list(model.labels_), "features": list(model.features_),
        "cv_score": None if model.cv_score_ is None else round(float(model.cv_score_), 4),
        "missing_features": model.missing_features_,
        "demonstrations": [d.name for d in new], "extended": args.base is not None}))
    return 0


def cmd_recognize(args: argparse.Namespace) -> int:
    """Recognise the behaviors of a demonstration: sequence, segments, and scores when labelled."""
    from repertoire.demonstration.dataset import Demonstration
    from repertoire.demonstration.record_manip import label_sequence
    from repertoire.learning.diagram import segment_edit_distance
    from repertoire.learning.recognition import BehaviorRecognizer, check_vote

    for flag, path, suffix in (("--plot", args.plot, ".png"), ("--diagram", args.diagram,
                                                               ".xml")):
        if path is not None and path.suffix != suffix:
            raise ParameterError(f"{flag} must be a {suffix} file, got {path}")
    check_vote(args.window, args.hits)  # hits > window fails before any reading
    model = BehaviorRecognizer.load(args.model)
    demo = Demonstration.read(args.demo)
    demo.require_rows(1)
    check_vote(args.window, args.hits, len(demo))
    if not args.max_pause >= 0:
        raise ParameterError(f"--max-pause must be >= 0 s, got {args.max_pause}; 0 keeps every "
                             "pause")
    result = model.recognize(demo, window=args.window, hits=args.hits, max_pause=args.max_pause)
    diagram = result.diagram
    summary: dict[str, Any] = {
        "sequence": diagram.sequence,
        "segments": [{"label": s.label, "start": round(s.start, 3), "end": round(s.end, 3)}
                     for s in diagram.segments],
    }
    if demo.has("label"):
        import numpy as np

        truth = np.asarray(demo.column("label")).astype(str)
        true_sequence = label_sequence(truth)
        summary.update(
            frame_accuracy_raw=round(float(np.mean(result.raw == truth)), 4),
            frame_accuracy_final=round(float(np.mean(result.final == truth)), 4),
            true_sequence=true_sequence,
            segment_edit_distance=int(segment_edit_distance(diagram.sequence, true_sequence)))
    if result.missing_features:
        summary["missing_features"] = result.missing_features
    if args.plot is not None:
        diagram.plot(args.plot, result.t,
                     demonstrated=demo.column("label") if demo.has("label") else None,
                     raw=result.raw, final=result.final)
        summary["plot"] = str(args.plot)
    if args.diagram is not None:
        from repertoire.learning.switching import learn_conditions

        learn_conditions(diagram, demo).to_xml(args.diagram)
        summary["diagram"] = str(args.diagram)
    if args.json:
        print(json.dumps(summary))
        return 0
    print(" -> ".join(summary["sequence"]))
    for seg in summary["segments"]:
        print(f"  {seg['label']:<16} {seg['start']:8.2f} s .. {seg['end']:8.2f} s")
    if "true_sequence" in summary:
        print(f"frame accuracy raw {summary['frame_accuracy_raw']:.3f}, final "
              f"{summary['frame_accuracy_final']:.3f}; segment edit distance "
              f"{summary['segment_edit_distance']} to {' -> '.join(summary['true_sequence'])}")
    for key in ("plot", "diagram"):
        if key in summary:
            print(f"{key}: {summary[key]}")
    return 0


def cmd_experiment_recognition(args: argparse.Namespace) -> int:
    """The behavior-recognition experiment: tables on stdout, report.html in --out."""
    import datetime as dt

    from repertoire.evaluation.recognition_report import run_recognition
    from repertoire.evaluation.report import text_table

    if args.runs is not None and args.runs < 1:
        raise ParameterError(f"--runs must be at least 1, got {args.runs}")
    if len(args.seed) != 1:
        raise ParameterError(f"the recognition experiment takes one --seed, got "
                             f"{','.join(map(str, args.seed))}; run it once per seed")
    out = args.out or Path("runs") / f"recognition-{dt.datetime.now():%Y%m%d-%H%M%S}"
    with _progress(1, "recognition experiment") as advance:
        result = run_recognition(out, seed=args.seed[0], runs=args.runs or 5,
                                 progress=lambda done, total: advance(done / total))
    print(text_table(result.rows, title="recognition on held-out seeds and styles"))
    print()
    print(text_table(result.importances, title="per-behavior feature importances"))
    print()
    print(text_table(result.execution, title="executing recognised diagrams on new seeds"))
    print(f"\nreport: {result.report}")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the end-to-end demonstration and write its report."""
    from repertoire.demo import run_demo

    if args.steps < 1 or args.runs < 1:
        raise ParameterError(f"--steps and --runs must be at least 1, got {args.steps} and "
                             f"{args.runs}")
    if args.map is not None and not args.map.is_file():
        raise ParameterError(f"--map {args.map} does not exist; pass a ROS map YAML file")
    with _progress(1, "demo") as advance:
        summary = run_demo(out=args.out, seed=args.seed, steps=args.steps, real_map=args.map,
                           runs=args.runs, progress=lambda done, total: advance(done / total))
    print(json.dumps(summary))
    return 0


COMMANDS = {"worlds": cmd_worlds, "record": cmd_record, "run": cmd_run, "learn": cmd_learn,
            "show": cmd_show, "experiment": cmd_experiment, "demo": cmd_demo,
            "recognize": cmd_recognize}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``repertoire`` console script."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return COMMANDS[args.command](args)
    except RepertoireError as err:
        print(f"repertoire: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # an output folder that cannot be created, a full disk, ...
        where = f"{err.filename}: " if err.filename else ""
        print(f"repertoire: error: cannot write {where}{err.strerror or err}; check the path "
              "and its permissions", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("repertoire: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
