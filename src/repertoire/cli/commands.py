"""The ``repertoire`` commands: each calls one API function and prints its result.

Every parameter and every output path is checked before any work, so a refused command leaves
no file behind; a command with several outputs (``learn fusion --report``, ``recognize --plot
--diagram``) stages them and writes all of them or none (``repertoire.files.Outputs``).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from repertoire import api
from repertoire.cli.programs import cmd_db, cmd_plan, cmd_program
from repertoire.cli.serve import cmd_serve
from repertoire.cli.vision import cmd_vision
from repertoire.errors import ParameterError, PoseError
from repertoire.files import Outputs, check_output, removed_on_failure


def _output(path: Path | None, suffix: str | None, flag: str) -> None:
    """Refuse an output path of the wrong kind, or in a missing or unwritable folder, before
    any work is done (``suffix`` None: an output folder)."""
    check_output(path, suffix, flag)


@contextlib.contextmanager
def _progress(label: str) -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar on an interactive terminal (a no-op elsewhere): yields progress."""
    from rich.console import Console
    from rich.progress import Progress

    console = Console(stderr=True)
    with Progress(console=console, transient=True, disable=not console.is_terminal) as bar:
        task = bar.add_task(label, total=1)

        def advance(done: int, total: int) -> None:
            bar.update(task, completed=done, total=max(total, 1))

        yield advance


def _given(args: argparse.Namespace, *names: str) -> dict[str, Any]:
    """The options among ``names`` the user gave (the rest keep the API's defaults)."""
    return {n: getattr(args, n) for n in names if hasattr(args, n)}


def cmd_worlds(args: argparse.Namespace) -> int:
    """Print the built-in worlds as a table."""
    rows = api.describe_worlds()
    width = max(len(r[0]) for r in rows)
    for name, description, size in rows:
        print(f"{name:<{width}}  {size:<12}  {description}")
    print(
        "\nAny ROS map_server YAML (e.g. ../shared/data/maps/willow_garage/"
        "willow-full-0.05.yaml) is accepted as --world too."
    )
    return 0


def _numbers(text: str | None, count: int, flag: str, example: str) -> list[float] | None:
    """``count`` comma-separated finite numbers of an option, or a PoseError naming it."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise PoseError(
            f"{flag} must be {count} comma-separated numbers like {example}, got {text!r}"
        )
    return values


def _drive_args(args: argparse.Namespace) -> dict[str, Any]:
    start = _numbers(args.start, 3, "--start", "2.0,1.5,0.0")
    return {
        "start": "random" if args.random_start else start,
        "steps": args.steps,
        "seed": args.seed,
        "goal": _numbers(args.goal, 2, "--goal", "12.5,3.0"),
        "sensor_noise": args.sensor_noise,
    }


def cmd_record(args: argparse.Namespace) -> int:
    """Record a demonstration and print its summary as one JSON line."""
    _output(args.out, ".parquet", "--out")
    if args.kind == "manip":
        with _progress(f"{args.task} demonstration, seed {args.seed}") as progress:
            manip = api.record_manip(
                args.task,
                seed=args.seed,
                rate=args.rate,
                physics_rate=args.physics_rate,
                max_seconds=args.max_seconds,
                progress=progress,
            )
        manip.demonstration.write(args.out)
        print(json.dumps({**manip.summary(), "out": str(args.out)}))
        return 0
    with _progress(f"{args.teacher} in {args.world}") as progress:
        run = api.record_nav(args.world, args.teacher, progress=progress, **_drive_args(args))
    run.demonstration.write(args.out)
    print(json.dumps(run.summary()))
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """Drive a fusion policy, or execute a behavior diagram; print one JSON line of figures."""
    if args.kind == "diagram":
        _output(args.out, ".parquet", "--out")
        with _progress(f"executing {args.diagram.name} on {args.task} seed {args.seed}") as bar:
            executed = api.execute_diagram(
                args.diagram,
                args.task,
                seed=args.seed,
                timeout_factor=args.timeout_factor,
                progress=bar,
            )
        summary = executed.summary()
        if args.out is not None:
            executed.demonstration.write(args.out)
            summary["out"] = str(args.out)
        print(json.dumps(summary))
        return 0
    _output(args.out, ".parquet", "--out")
    with _progress(f"policy {args.policy.name} in {args.world}") as progress:
        run = api.run_policy(args.world, args.policy, progress=progress, **_drive_args(args))
    run.demonstration.write(args.out)
    print(json.dumps(run.summary()))
    return 0


def cmd_learn(args: argparse.Namespace) -> int:
    """Learn a fusion policy or a recognizer, save it, and print one JSON line."""
    if args.kind == "recognizer":
        return _learn_recognizer(args)
    _output(args.out, ".json", "--out")
    _output(args.report, None, "--report")
    params = _given(args, "method", "n_particles", "likelihood", "random_state", "coverage_margin")
    if hasattr(args, "primitives"):
        params["primitives"] = [n.strip() for n in args.primitives.split(",") if n.strip()]
        if not params["primitives"]:
            raise ParameterError(
                f"--primitives names no primitive, got {args.primitives!r}; give a "
                "comma-separated list such as avoid,attract,wander"
            )
    with _progress("learning fusion weights per context") as progress:
        learned = api.learn_fusion(args.demos, progress=progress, **params)
    report = None
    with Outputs() as outputs:  # the policy and the report are written together, or neither
        learned.save(outputs.file(args.out))
        if args.report is not None:
            staged = outputs.folder(args.report)
            report = args.report / learned.write_report(staged).relative_to(staged)
    print(
        json.dumps(
            {
                "policy": str(args.out),
                **learned.summary(),
                "report": str(report) if report else None,
            }
        )
    )
    return 0


def _foreign(args: argparse.Namespace) -> dict[str, Any]:
    """``columns`` and ``rate`` for the API from ``--columns MAP``, ``--column OURS=THEIRS``
    (which override the file's pairs) and ``--rate``; empty when none was given."""
    from repertoire.demonstration.foreign import column_map, parse_column_args

    out: dict[str, Any] = {}
    pairs = parse_column_args(getattr(args, "column_pairs", None) or [])
    column_file = getattr(args, "column_file", None)
    if column_file is not None or pairs:
        out["columns"] = {**column_map(column_file), **column_map(pairs)}
    if getattr(args, "rate", None) is not None:
        out["rate"] = args.rate
    if getattr(args, "no_derive", False):
        out["derive"] = False
    return out


def _learn_recognizer(args: argparse.Namespace) -> int:
    _output(args.out, ".model", "--out")
    foreign = _foreign(args)
    if bool(args.add) != (args.base is not None):
        raise ParameterError(
            "--add and --base go together: --base MODEL --add NEW.parquet "
            "retrains MODEL on its data merged with the new demonstrations"
        )
    demos = [*args.demos, *args.add]
    if not demos:
        raise ParameterError("pass at least one labelled demonstration (or --base and --add)")
    with _progress("training the behavior recognizer") as progress:
        learned = api.learn_recognizer(
            demos,
            base=args.base,
            decoder=args.decoder,
            **foreign,
            **_given(args, "svm", "window_s", "random_state"),
        )
        progress(1, 1)
    path = learned.save(args.out)
    print(json.dumps({"model": str(path), **learned.summary()}))
    return 0


def cmd_recognize(args: argparse.Namespace) -> int:
    """Recognise the behaviors of a demonstration: sequence, segments, scores when labelled."""
    _output(args.plot, ".png", "--plot")
    _output(args.diagram, ".xml", "--diagram")
    found = api.recognize(
        args.model,
        args.demo,
        window=args.window,
        hits=args.hits,
        max_pause=args.max_pause,
        decoder=args.decoder,
        **_foreign(args),
    )
    summary = found.summary()
    with Outputs() as outputs:  # the plot and the diagram are written together, or neither
        if args.plot is not None:
            found.plot(outputs.file(args.plot))
            summary["plot"] = str(args.plot)
        if args.diagram is not None:
            found.write_diagram(outputs.file(args.diagram))
            summary["diagram"] = str(args.diagram)
    if args.json:
        print(json.dumps(summary))
        return 0
    print(" -> ".join(summary["sequence"]))
    for seg in summary["segments"]:
        print(f"  {seg['label']:<16} {seg['start']:8.2f} s .. {seg['end']:8.2f} s")
    if "true_sequence" in summary:
        print(
            f"frame accuracy raw {summary['frame_accuracy_raw']:.3f}, final "
            f"{summary['frame_accuracy_final']:.3f}; segment edit distance "
            f"{summary['segment_edit_distance']} to {' -> '.join(summary['true_sequence'])}"
        )
    for key in ("plot", "diagram"):
        if key in summary:
            print(f"{key}: {summary[key]}")
    return 0


def cmd_show(args: argparse.Namespace) -> int:
    """Draw a recorded run over its map, or a manipulator run's channels with label bands."""
    out = args.out or args.file.with_suffix(".png")
    _output(out, ".png", "--out")
    print(api.plot_demonstration(args.file, out, map=args.map))
    return 0


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run one of the papers' experiments and print its tables."""
    import datetime as dt

    from repertoire.evaluation.report import text_table

    _output(args.out, None, "--out")
    out = args.out or Path("runs") / f"{args.name}-{dt.datetime.now():%Y%m%d-%H%M%S}"
    seeds = args.seed
    label = f"{args.name}, seed{'s' if len(seeds) > 1 else ''} {','.join(map(str, seeds))}"
    options = _given(
        args,
        "method",
        "n_particles",
        "coverage_margin",
        "ablations",
        "held_out_maps",
        "objects",
        "fixture",
        "widened",
        "rates",
        "held_out_first",
    )
    if "objects" in options:
        from repertoire.world.manipulator.photos import parse_object

        options["objects"] = [parse_object(text) for text in options["objects"]]
    with removed_on_failure("runs") if args.out is None else contextlib.nullcontext():
        if args.out is None:
            Path("runs").mkdir(exist_ok=True)  # the default's folder; removed again on failure
        with _progress(label) as progress:
            result = api.run_experiment(
                args.name, out, seeds=seeds, runs=args.runs, progress=progress, **options
            )
    if args.name in api.MANIPULATION_EXPERIMENTS:
        if args.json:
            print(json.dumps(result.summary))
        else:
            print(text_table(_summary_rows(result.summary), title=f"{args.name}: test runs"))
            print(f"\nreport: {result.report}")
        return 0
    if getattr(args, "widened", False):
        if args.json:
            print(json.dumps({"results": str(result.path), "rows": result.rows}, default=str))
        else:
            print(text_table(result.rows, title="recognition at every rate, held-out settings"))
            print(f"\nresults: {result.path}")
        return 0
    if args.json:
        print(json.dumps({"report": str(result.report), "rows": result.rows}, default=str))
        return 0
    if args.name == "recognition":
        print(text_table(result.rows, title="recognition on held-out seeds and styles"))
        print()
        print(text_table(result.importances, title="per-behavior feature importances"))
        print()
        print(text_table(result.execution, title="executing recognised diagrams on new seeds"))
    elif len(seeds) == 1:
        print(text_table(result.training, title=f"{result.scenario.title}: learning"))
        print()
        print(text_table(result.rows, title="tests of the learned policies"))
    else:
        for seed, one in zip(seeds, result.per_seed, strict=True):
            print(text_table(one.training, title=f"{result.scenario.title}: learning, seed {seed}"))
            print()
        print(
            text_table(
                result.rows,
                title=f"tests of the learned policies, runs of seeds "
                f"{', '.join(map(str, seeds))} pooled",
            )
        )
    print(f"\nreport: {result.report}")
    return 0


def cmd_import(args: argparse.Namespace) -> int:
    """Convert a bag into a demonstration file; print what was read as one JSON line."""
    from repertoire.demonstration.rosbag import import_summary

    _output(args.out, ".parquet", "--out")
    demo = api.import_rosbag(
        args.bag,
        args.out,
        rate=args.rate,
        topics=args.topics,
        kind=args.kind,
        cmd_timeout=args.cmd_timeout,
    )
    print(json.dumps({**import_summary(demo), "out": str(args.out)}))
    return 0


def _summary_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """An experiment summary as table rows: one per nested part (such as a placement kind),
    and one of the top-level figures."""
    parts = [{"part": k, **v} for k, v in summary.items() if isinstance(v, dict)]
    top = {k: v for k, v in summary.items() if not isinstance(v, dict | list)}
    return [*parts, {"part": "all", **top}]


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the end-to-end demonstration and write its report."""
    _output(args.out, None, "--out")
    with _progress("demo") as progress:
        summary = api.run_demo(
            args.out,
            seed=args.seed,
            steps=args.steps,
            runs=args.runs,
            real_map=args.map,
            progress=progress,
        )
    print(json.dumps(summary))
    return 0


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "worlds": cmd_worlds,
    "record": cmd_record,
    "run": cmd_run,
    "learn": cmd_learn,
    "show": cmd_show,
    "experiment": cmd_experiment,
    "demo": cmd_demo,
    "recognize": cmd_recognize,
    "program": cmd_program,
    "plan": cmd_plan,
    "db": cmd_db,
    "vision": cmd_vision,
    "serve": cmd_serve,
    "import": cmd_import,
}
