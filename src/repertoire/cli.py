"""The ``repertoire`` command: record demonstrations, run policies, draw runs, run the demo.

    $ repertoire worlds
    $ repertoire record nav --world two-corridors --teacher keep-right --out demo.parquet
    $ repertoire learn fusion demo.parquet --out policy.json --report report/
    $ repertoire run nav --world corridor-floor --policy policy.json --out run.parquet
    $ repertoire show demo.parquet --out demo.png
    $ repertoire record manip --task door --out door.parquet --seed 3
    $ repertoire show door.parquet                 # channels over time with the label bands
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
    fusion.add_argument("--report", type=Path, help="folder for plots and report.html")

    show = sub.add_parser("show", help="draw a demonstration or run")
    show.add_argument("file", type=Path, help="demonstration Parquet file")
    show.add_argument("--out", type=Path, help="PNG to write (default: beside the file)")
    show.add_argument("--map", help="map to draw under the path (default: the recorded world)")

    experiment = sub.add_parser("experiment", help="reproduce one of the paper's experiments")
    experiment.add_argument("name", help="scenario1, scenario2 or scenario3")
    experiment.add_argument("--out", type=Path, help="output folder (default runs/<name>-<stamp>/)")
    experiment.add_argument("--seed", type=int, default=0)
    experiment.add_argument("--method", default="pf", choices=("pf", "lsq", "nnls"))
    experiment.add_argument("--particles", type=int, default=1000)
    experiment.add_argument("--runs", type=int, help="runs per test (default: each test's own)")

    demo = sub.add_parser("demo", help="record, drive and report the whole pipeline")
    demo.add_argument("--out", type=Path, help="output folder (default runs/<timestamp>/)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--steps", type=int, default=2500,
                      help="maximum steps per demonstration")
    demo.add_argument("--runs", type=int, default=3, help="jittered runs per test drive")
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
                                random_state=args.seed)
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
    from repertoire.evaluation.scenarios import run_scenario, scenario

    scenario(args.name)  # an unknown name fails before any work
    if args.runs is not None and args.runs < 1:
        raise ParameterError(f"--runs must be at least 1, got {args.runs}")
    out = args.out or Path("runs") / f"{args.name}-{dt.datetime.now():%Y%m%d-%H%M%S}"
    with _progress(1, f"{args.name}") as advance:
        def progress(done: int, total: int) -> None:
            advance(done / total)

        result = run_scenario(args.name, out, seed=args.seed, method=args.method,
                              n_particles=args.particles, runs=args.runs, progress=progress)
    print(text_table(result.training, title=f"{result.scenario.title}: learning"))
    print()
    print(text_table(result.rows, title="tests of the learned policies"))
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
            "show": cmd_show, "experiment": cmd_experiment, "demo": cmd_demo}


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
