"""The ``repertoire`` command's arguments: one subparser per command, defaults read from the API.

    >>> args = build_parser().parse_args(["record", "nav", "--world", "t-junction",
    ...                                   "--teacher", "keep-left", "--out", "d.parquet"])
    >>> args.steps == inspect.signature(api.record_nav).parameters["steps"].default
    True

Defaults shown in ``--help`` are the public API's (read from its signatures); estimator options
the user leaves out are not passed at all, so the estimator's own defaults apply.
"""

from __future__ import annotations

import argparse
import inspect
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from repertoire import api
from repertoire.cli.programs import add_parsers as add_program_parsers
from repertoire.cli.serve import add_parsers as add_serve_parsers
from repertoire.cli.values import NEGATIVE_VALUE, seed, seeds_list
from repertoire.cli.vision import add_parsers as add_vision_parsers
from repertoire.version import __version__


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2, and takes negative
    numbers and comma-separated lists of them (``-2,-0.5,0``) as option values."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # argparse's own rule takes "-2" or "-0.5" as values but "-2,-0.5,0" as an unknown
        # option; no option of ours starts with a digit, so every such argument is a value
        self._negative_number_matcher = NEGATIVE_VALUE

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _default(func: Callable[..., Any], name: str) -> Any:
    """The default of parameter ``name`` of an API function."""
    return inspect.signature(func).parameters[name].default


def _rates(text: str) -> list[float]:
    """``--rates``: comma-separated rates [Hz] (checked by the API)."""
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be rates in Hz separated by commas, such as 50,100,200,500; got {text!r}"
        ) from None


def _timeout(text: str) -> float | None:
    """``--cmd-timeout``: seconds, or 'none' (every command held until the next)."""
    if text.strip().lower() == "none":
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be seconds or 'none', got {text!r}") from None


def _ablations(text: str) -> list[str]:
    """``--ablation``: a comma-separated list of the scenarios' ablations."""
    from repertoire.evaluation.scenarios import ABLATIONS

    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in ABLATIONS]
    if not names or unknown:
        raise argparse.ArgumentTypeError(
            f"expected a list of {', '.join(ABLATIONS)}, such as reflex-off,coverage-off, "
            f"got {text!r}"
        )
    return names


def _margin(text: str) -> float | None:
    """``--coverage-margin``: an angle in degrees, 0 to 180, as radians, or "off" (None)."""
    if text.strip().lower() == "off":
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 <= value <= 180.0:
        raise argparse.ArgumentTypeError(
            f"expected an angle in degrees from 0 to 180, such as 20, or off, got {text!r}"
        )
    return math.radians(value)


def _add_drive_options(p: argparse.ArgumentParser, func: Callable[..., Any]) -> None:
    p.add_argument(
        "--world",
        required=True,
        help="built-in world name (see `repertoire worlds`) or a ROS map YAML path",
    )
    p.add_argument("--out", required=True, type=Path, help="output Parquet file")
    start = p.add_mutually_exclusive_group()
    start.add_argument(
        "--start", help="start pose x,y,theta [m, m, rad]; default: the world's own start pose"
    )
    start.add_argument(
        "--random-start", action="store_true", help="start at a free pose drawn from --seed instead"
    )
    p.add_argument("--goal", help="place a green goal target at x,y [m]")
    p.add_argument(
        "--steps",
        type=int,
        default=_default(func, "steps"),
        help="maximum control steps (10 Hz; default: %(default)s)",
    )
    p.add_argument(
        "--seed",
        type=seed,
        default=_default(func, "seed"),
        help="seed of the sensor noise and of a random start (default: %(default)s)",
    )
    p.add_argument(
        "--sensor-noise",
        type=float,
        default=_default(func, "sensor_noise"),
        help="laser range std [m], 0 = exact readings (default: %(default)s)",
    )


def _foreign_options(p: argparse.ArgumentParser) -> None:
    """``--column``, ``--columns`` and ``--rate``: read labelled tables from other tools."""
    p.add_argument(
        "--column",
        dest="column_pairs",
        action="append",
        default=[],
        metavar="OURS=THEIRS",
        help="read the file's column THEIRS as our column OURS (e.g. ee.x=pos_x, "
        "label=phase); repeat per column; units are not converted "
        "(docs/demonstration-format.md lists ours)",
    )
    p.add_argument(
        "--columns",
        dest="column_file",
        type=Path,
        metavar="MAP",
        help="a YAML or JSON file mapping our column names to the file's (ee.x: pos_x); "
        "--column pairs override it",
    )
    p.add_argument(
        "--rate",
        type=float,
        metavar="HZ",
        help="sampling rate of files without a time column 't': t = row / HZ",
    )
    p.add_argument(
        "--no-derive",
        action="store_true",
        help="do not derive tool velocities (ee.vx.., ee.wx..) a CSV or mapped file lacks "
        "from its tool positions and orientations; leave their features out",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(
        prog="repertoire",
        description="Teach a robot tasks by demonstration: "
        "record teachers, learn fusion policies, drive them, reproduce the papers.",
    )
    parser.add_argument("--version", action="version", version=f"repertoire {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sub.add_parser("worlds", help="list the built-in worlds")

    record = sub.add_parser("record", help="record a demonstration")
    record_kind = record.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    nav = record_kind.add_parser("nav", help="a teacher drives the mobile robot")
    _add_drive_options(nav, api.record_nav)
    nav.add_argument(
        "--teacher",
        required=True,
        help="keep-right, keep-left, center, slalom, or fusion:POLICY.json",
    )
    manip = record_kind.add_parser(
        "manip", help="a scripted person teleoperates the mobile manipulator (door, window)"
    )
    manip.add_argument(
        "--task", required=True, help="door, window or household (the paper's behavior sequences)"
    )
    manip.add_argument("--out", required=True, type=Path, help="output Parquet file")
    manip.add_argument(
        "--seed",
        type=seed,
        default=_default(api.record_manip, "seed"),
        help="seed of the scene layout and of the teacher's style",
    )
    manip.add_argument(
        "--rate",
        type=float,
        default=_default(api.record_manip, "rate"),
        help="control rate [Hz]: one row per control step (25 Hz up to the "
        "physics rate, dividing it; default: %(default)s)",
    )
    manip.add_argument(
        "--physics-rate",
        type=float,
        default=_default(api.record_manip, "physics_rate"),
        help="MuJoCo physics rate [Hz] (default: %(default)s)",
    )
    manip.add_argument(
        "--max-seconds",
        type=float,
        default=_default(api.record_manip, "max_seconds"),
        help="stop after this much simulated time [s] (default: %(default)s)",
    )

    run = sub.add_parser("run", help="drive a learned or hand-written policy")
    run_kind = run.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    run_nav = run_kind.add_parser("nav", help="drive the mobile robot by a fusion policy")
    _add_drive_options(run_nav, api.run_policy)
    run_nav.add_argument("--policy", required=True, type=Path, help="fusion policy JSON file")
    run_diagram = run_kind.add_parser(
        "diagram", help="the mobile manipulator executes a recognised behavior diagram"
    )
    run_diagram.add_argument(
        "diagram",
        type=Path,
        help="behavior diagram XML (`repertoire recognize ... --diagram D.xml`)",
    )
    run_diagram.add_argument("--task", required=True, help="door, window or household scene")
    run_diagram.add_argument(
        "--seed",
        type=seed,
        default=_default(api.execute_diagram, "seed"),
        help="seed of the scene layout",
    )
    run_diagram.add_argument("--out", type=Path, help="write the executed run as Parquet")
    run_diagram.add_argument(
        "--timeout-factor",
        type=float,
        default=_default(api.execute_diagram, "timeout_factor"),
        help="a segment times out after this many times its demonstrated "
        "duration, plus 5 s (default: %(default)s)",
    )

    learn = sub.add_parser("learn", help="learn from demonstrations")
    learn_kind = learn.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    fusion = learn_kind.add_parser("fusion", help="fusion weights per context (particle filter)")
    fusion.add_argument("demos", nargs="+", type=Path, help="demonstration Parquet files")
    fusion.add_argument("--out", required=True, type=Path, help="policy JSON file to write")
    fusion.add_argument("--report", type=Path, help="folder for plots and report.html")
    estimator = "default: FusionEstimator's"
    fusion.add_argument(
        "--primitives",
        default=argparse.SUPPRESS,
        help="comma-separated primitives to fuse (default: all recorded ones)",
    )
    fusion.add_argument(
        "--method",
        choices=("pf", "lsq", "nnls"),
        default=argparse.SUPPRESS,
        help=f"particle filter (the paper) or a least-squares baseline ({estimator})",
    )
    fusion.add_argument(
        "--particles",
        dest="n_particles",
        type=int,
        metavar="N",
        default=argparse.SUPPRESS,
        help=f"particles per context ({estimator})",
    )
    fusion.add_argument(
        "--likelihood",
        choices=("von-mises", "paper"),
        default=argparse.SUPPRESS,
        help=f"particle likelihood kernel ({estimator})",
    )
    fusion.add_argument(
        "--seed",
        dest="random_state",
        type=seed,
        metavar="SEED",
        default=argparse.SUPPRESS,
        help=f"seed of the particle filter (default: {api.DEFAULT_SEED})",
    )
    fusion.add_argument(
        "--coverage-margin",
        type=_margin,
        metavar="DEG",
        default=argparse.SUPPRESS,
        help="drive a row with the default weights where a vote points more "
        "than DEG outside the cone its context was shown; off: every "
        f"context's weights wherever it comes up ({estimator})",
    )
    rec = learn_kind.add_parser(
        "recognizer",
        help="behavior recognizer (features + SVM) from labelled manipulator demonstrations",
    )
    rec.add_argument(
        "demos",
        nargs="*",
        type=Path,
        help="labelled demonstration Parquet files (or CSV, other tools' with --column/--rate)",
    )
    rec.add_argument("--out", required=True, type=Path, help="model file to write (.model)")
    recognizer = "default: BehaviorRecognizer's"
    rec.add_argument(
        "--svm",
        choices=("linear", "rbf", "crammer-singer"),
        default=argparse.SUPPRESS,
        help=f"one-against-all linear or RBF, or the Crammer-Singer multi-class SVM ({recognizer})",
    )
    rec.add_argument(
        "--window",
        dest="window_s",
        type=float,
        metavar="SECONDS",
        default=argparse.SUPPRESS,
        help=f"feature window [s], samples from each file's own t ({recognizer}: 0.2)",
    )
    rec.add_argument(
        "--seed",
        dest="random_state",
        type=seed,
        metavar="SEED",
        default=argparse.SUPPRESS,
        help=f"random state of selection and cross-validation (default: {api.DEFAULT_SEED})",
    )
    rec.add_argument(
        "--add",
        nargs="+",
        type=Path,
        default=[],
        help="new demonstrations to add to the --base model (retrains on the "
        "merged data, so the old labels keep working)",
    )
    rec.add_argument("--base", type=Path, help="the model to extend with --add")
    rec.add_argument(
        "--decoder",
        action="store_true",
        help="also learn the diagram decoder for `recognize --decoder diagram` (the scores "
        "calibrated on 5 folds of the demonstrations: 5 more SVM fits)",
    )
    _foreign_options(rec)

    recognize = sub.add_parser("recognize", help="recognise the behaviors of a demonstration")
    recognize.add_argument("model", type=Path, help="model from `repertoire learn recognizer`")
    recognize.add_argument(
        "demo", type=Path, help="demonstration Parquet file (or CSV; see --column, --rate)"
    )
    recognize.add_argument(
        "--window",
        type=float,
        metavar="SECONDS",
        default=_default(api.recognize, "window"),
        help="vote window [s], samples from the file's own t (default: %(default)g)",
    )
    recognize.add_argument(
        "--hits",
        type=float,
        metavar="FRACTION",
        default=_default(api.recognize, "hits"),
        help="fraction of the vote window a behavior needs to take over (default: "
        "%(default).3f, the paper's 13 of 15)",
    )
    recognize.add_argument(
        "--max-pause",
        type=float,
        default=_default(api.recognize, "max_pause"),
        help="join a stand-still shorter than this [s] between two segments "
        "of one behavior with them; 0 keeps every pause "
        "(default: %(default)s)",
    )
    recognize.add_argument(
        "--decoder",
        choices=("vote", "diagram"),
        default=_default(api.recognize, "decoder"),
        help="final labels by the paper's vote, or by the diagram decoder of a model learned "
        "with --decoder (transitions and durations seen in training) (default: %(default)s)",
    )
    recognize.add_argument("--json", action="store_true", help="print one JSON line")
    recognize.add_argument("--plot", type=Path, help="PNG of demonstrated, raw, final labels")
    recognize.add_argument(
        "--diagram", type=Path, help="write the diagram, with learned switching conditions, as XML"
    )
    _foreign_options(recognize)

    show = sub.add_parser("show", help="draw a demonstration or run")
    show.add_argument("file", type=Path, help="demonstration Parquet file")
    show.add_argument("--out", type=Path, help="PNG to write (default: beside the file)")
    show.add_argument("--map", help="map to draw under the path (default: the recorded world)")

    experiment = sub.add_parser("experiment", help="reproduce one of the papers' experiments")
    experiment.add_argument(
        "name", help="scenario1, scenario2, scenario3, recognition, sort or status-check"
    )
    experiment.add_argument("--out", type=Path, help="output folder (default runs/<name>-<stamp>/)")
    experiment.add_argument(
        "--seed",
        type=seeds_list,
        default=[0],
        metavar="S[,S...]",
        help="seed of demonstrations, filter and starts; a list such as "
        "0,1,2 repeats a scenario per seed and pools the runs",
    )
    experiment.add_argument(
        "--method",
        choices=("pf", "lsq", "nnls"),
        default=argparse.SUPPRESS,
        help=f"scenarios: the fusion estimator ({estimator})",
    )
    experiment.add_argument(
        "--particles",
        dest="n_particles",
        type=int,
        metavar="N",
        default=argparse.SUPPRESS,
        help=f"scenarios: particles per context ({estimator})",
    )
    experiment.add_argument("--runs", type=int, help="runs per test (default: each test's own)")
    experiment.add_argument(
        "--coverage-margin",
        type=_margin,
        metavar="DEG",
        default=argparse.SUPPRESS,
        help=f"scenarios: the estimator's coverage margin, or off (see learn fusion; {estimator})",
    )
    experiment.add_argument(
        "--ablation",
        dest="ablations",
        type=_ablations,
        metavar="A[,A...]",
        default=argparse.SUPPRESS,
        help="scenarios: also learn and test the same seeds without a part of the method, one "
        "row per ablation (reflex-off, coverage-off, holdout-off, least-squares, "
        "min-steps-off)",
    )
    experiment.add_argument(
        "--held-out-maps",
        action="store_true",
        default=argparse.SUPPRESS,
        help="scenarios 2 and 3: also tour the shared maps no default was tuned in "
        "(mit_stata_basement, nav2_depot), when ../shared/data/maps is beside the clone",
    )
    experiment.add_argument(
        "--widened",
        action="store_true",
        default=argparse.SUPPRESS,
        help="recognition: train on the widened demonstrator (50-500 Hz, F/T bias, drift, "
        "noise, low-pass, shifted labels, slower and faster people) and test at every --rates",
    )
    experiment.add_argument(
        "--rates",
        type=_rates,
        metavar="HZ[,HZ...]",
        default=argparse.SUPPRESS,
        help="recognition --widened: the rates the held-out settings are logged at "
        "(default: 50,100,200,500)",
    )
    experiment.add_argument(
        "--held-out-first",
        type=seed,
        metavar="SEED",
        default=argparse.SUPPRESS,
        help="recognition --widened: the first held-out household seed (default 100; the "
        "defaults were chosen on validation seeds 200-209)",
    )
    experiment.add_argument(
        "--object",
        dest="objects",
        action="append",
        metavar="NAME=IMAGE",
        default=argparse.SUPPRESS,
        help="sort: an object and its photograph (a PNG or JPEG file, or a photo bundled with "
        "scikit-image such as coffee); give it twice, the first goes to the left bin "
        "(default: rice=coffee raisins=chelsea)",
    )
    experiment.add_argument(
        "--fixture",
        choices=("door", "button"),
        default=argparse.SUPPRESS,
        help="status-check: what to check, the door (open or closed) or the lamp (lit or not)",
    )
    experiment.add_argument(
        "--json", action="store_true", help="print the summary as one JSON line"
    )

    demo = sub.add_parser("demo", help="record, drive and report the whole pipeline")
    demo.add_argument("--out", type=Path, help="output folder (default runs/<timestamp>/)")
    demo.add_argument(
        "--seed",
        type=seed,
        default=_default(api.run_demo, "seed"),
        help="seed of the demonstrations, the filter and the starts (default: %(default)s)",
    )
    demo.add_argument(
        "--steps",
        type=int,
        default=_default(api.run_demo, "steps"),
        help="maximum steps per demonstration (default: %(default)s)",
    )
    demo.add_argument(
        "--runs",
        type=int,
        default=_default(api.run_demo, "runs"),
        help="jittered runs per test drive (default: %(default)s)",
    )
    demo.add_argument(
        "--map",
        type=Path,
        help="a real ROS map YAML to drive in too (default: willow_garage from "
        "../shared/data/maps when present)",
    )
    imp = sub.add_parser("import", help="convert a recording made elsewhere into a demonstration")
    imp_kind = imp.add_subparsers(dest="source", required=True, parser_class=_Parser)
    bag = imp_kind.add_parser(
        "rosbag", help="a ROS 2 bag (folder, sqlite3 or MCAP) or a ROS 1 .bag (docs/rosbag.md)"
    )
    bag.add_argument("bag", type=Path, help="the bag: a rosbag2 folder, an .mcap file or a .bag")
    bag.add_argument("--out", required=True, type=Path, help="output Parquet file")
    bag.add_argument(
        "--rate",
        type=float,
        default=_default(api.import_rosbag, "rate"),
        help="rows per second [Hz] (default: %(default)s)",
    )
    bag.add_argument(
        "--map",
        dest="topics",
        action="append",
        default=[],
        metavar="TOPIC=ROLE",
        help="read ROLE (cmd, obs.laser, pose; wrench, ee, label) from TOPIC, e.g. "
        "/base_scan=obs.laser or /tf:base_link:tool0=ee (repeatable)",
    )
    bag.add_argument(
        "--kind",
        choices=("mobile", "manipulator"),
        default=_default(api.import_rosbag, "kind"),
        help="a mobile base (commands, laser, odometry, votes) or a manipulator "
        "(wrench, tool pose, label) (default: %(default)s)",
    )
    bag.add_argument(
        "--cmd-timeout",
        type=_timeout,
        default=_default(api.import_rosbag, "cmd_timeout"),
        help="seconds after the last command that mean stop, or 'none' to hold every "
        "command until the next (a Neato's driver holds them) (default: %(default)s)",
    )
    add_program_parsers(sub, _Parser)
    add_vision_parsers(sub, _Parser)
    add_serve_parsers(sub, _Parser)
    return parser
