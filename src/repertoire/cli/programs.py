"""The ``program``, ``plan`` and ``db`` commands: behavior programs from the shell.

    $ repertoire db import-pddl ../shared/data/pddl/blocksworld/domain.pddl --out blocks.xml
    $ repertoire plan --db blocks.xml --problem problem-2.pddl --json
    $ repertoire program check visit.xml --db db.xml
    $ repertoire program run visit.xml --db db.xml --world two-corridors --json   # exit 3: paused
    $ repertoire program train visit.xml --node a --from drive.parquet            # resumes it
    $ repertoire program feedback --db db.xml --behavior fetch-from-store --penalty 1
    $ repertoire program store visit.xml --db db.xml --node pp1 --as PICK_UP.MILK
    $ repertoire program export-btcpp visit.xml --db db.xml --out tree.xml

``program run`` exits 0 when the program is done, 3 when it paused for training (the request
is printed, with the command that answers it), 1 when it failed (the failing node named), and
2 for bad input, like every command.
"""

from __future__ import annotations

import argparse
import inspect
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from repertoire import program_api
from repertoire.cli.values import seed
from repertoire.errors import ParameterError
from repertoire.files import check_output

EXIT_DONE, EXIT_FAILED, EXIT_PAUSED = 0, 1, 3


def _default(name: str, func: Callable[..., Any] = program_api.run_program) -> Any:
    return inspect.signature(func).parameters[name].default


def add_parsers(sub: Any, parser_class: type[argparse.ArgumentParser]) -> None:
    """Add the ``program``, ``plan`` and ``db`` subcommands to ``sub``."""
    program = sub.add_parser("program", help="check, run, train and export behavior programs")
    actions = program.add_subparsers(dest="action", required=True, parser_class=parser_class)

    check = actions.add_parser("check", help="validate a program against the database")
    check.add_argument("program", type=Path)
    check.add_argument("--db", type=Path, help="the behavior database (XML)")
    check.add_argument("--state", help="start facts (default: the program's STATE)")

    run = actions.add_parser("run", help="run a program; pauses (exit 3) where one needs training")
    run.add_argument("program", type=Path)
    run.add_argument("--db", type=Path, help="the behavior database (XML)")
    robot = run.add_mutually_exclusive_group(required=True)
    robot.add_argument("--world", help="run on the mobile robot in this world (name or map YAML)")
    robot.add_argument(
        "--task", help="run on the mobile manipulator in this scene (door, window, ...)"
    )
    run.add_argument(
        "--seed", type=seed, default=_default("seed"), help="seed of the run (default: %(default)s)"
    )
    run.add_argument(
        "--state", help="start facts, e.g. '(at robot office)' (default: the program's STATE)"
    )
    run.add_argument(
        "--train-from",
        type=Path,
        help="a folder of demonstrations answering training requests (NODE.parquet)",
    )
    run.add_argument(
        "--max-seconds",
        type=float,
        default=_default("max_seconds"),
        help="simulated time limit (default: %(default)s)",
    )
    run.add_argument(
        "--planner",
        default=_default("planner"),
        help="auto, fast-downward, fast-downward-opt or pyperplan",
    )
    run.add_argument(
        "--restart", action="store_true", help="start afresh even if a paused run is saved"
    )
    run.add_argument("--json", action="store_true", help="print every event as a JSON line")
    run.add_argument(
        "--snapshots", action="store_true", help="with --json, also print tree snapshots"
    )

    train = actions.add_parser(
        "train", help="teach one node from a demonstration; resumes a paused run"
    )
    train.add_argument("program", type=Path)
    train.add_argument("--node", required=True, help="the node's path, e.g. pp1/arm")
    train.add_argument(
        "--from", dest="demonstration", type=Path, required=True, help="the demonstration (Parquet)"
    )
    train.add_argument("--db", type=Path, help="the behavior database (XML)")
    train.add_argument(
        "--no-resume", action="store_true", help="only train; leave a paused run paused"
    )
    train.add_argument("--json", action="store_true", help="print every event as a JSON line")

    fb = actions.add_parser(
        "feedback", help="reward or penalise a behavior choice (skill refinement)"
    )
    fb.add_argument("--db", type=Path, required=True, help="the behavior database (XML), updated")
    fb.add_argument("--behavior", required=True, help="the behavior chosen")
    fb.add_argument(
        "--reward", type=float, default=0.0, help="lower its cost (each unit halves it)"
    )
    fb.add_argument(
        "--penalty", type=float, default=0.0, help="raise its cost (each unit doubles it)"
    )

    store = actions.add_parser("store", help="store a trained behavior under a new name")
    store.add_argument("program", type=Path)
    store.add_argument(
        "--db", type=Path, required=True, help="the behavior database (XML), updated"
    )
    store.add_argument(
        "--node", help="the nested behavior node to store (default: the whole program)"
    )
    store.add_argument(
        "--as", dest="name", required=True, help="the new behavior's name, e.g. PICK_UP.MILK"
    )

    bt = actions.add_parser("export-btcpp", help="write BehaviorTree.CPP v4 XML (Groot2 opens it)")
    bt.add_argument("program", type=Path)
    bt.add_argument("--db", type=Path, help="the behavior database (XML)")
    bt.add_argument("--out", type=Path, required=True, help="the tree file (.xml)")

    plan = sub.add_parser("plan", help="plan a sequence of behaviors that reaches a goal")
    plan.add_argument("--db", type=Path, required=True, help="the behavior database (XML)")
    plan.add_argument("--problem", type=Path, help="a PDDL problem file")
    plan.add_argument("--state", help="start facts, e.g. '(at robot office)'")
    plan.add_argument("--goal", help="goal facts, e.g. '(holding milk)'")
    plan.add_argument("--planner", default=_default("planner", program_api.plan))
    plan.add_argument("--json", action="store_true", help="print the plan as one JSON line")

    db = sub.add_parser("db", help="import, export and check behavior databases")
    db_actions = db.add_subparsers(dest="action", required=True, parser_class=parser_class)
    imp = db_actions.add_parser("import-pddl", help="a database from a PDDL domain")
    imp.add_argument("domain", type=Path)
    imp.add_argument("--out", type=Path, required=True, help="the database (.xml)")
    exp = db_actions.add_parser("export-pddl", help="domain.pddl from a database")
    exp.add_argument("database", type=Path)
    exp.add_argument("--out", type=Path, required=True, help="a folder")
    dbc = db_actions.add_parser("check", help="validate a database and every behavior body")
    dbc.add_argument("database", type=Path)


def _database(path: Path | None) -> Any:
    return program_api.load_database(path) if path is not None else None


def _printer(as_json: bool, snapshots: bool = False) -> Callable[[dict[str, Any]], None]:
    def show(event: dict[str, Any]) -> None:
        kind = event["event"]
        if as_json:
            if kind != "snapshot" or snapshots:
                print(json.dumps(event), flush=True)
            return
        t = f"{event['timestamp']:7.2f} s"
        if kind == "node_finished":
            outputs = ", ".join(f"{k}={v}" for k, v in event.get("outputs", {}).items())
            message = f" ({event['message']})" if event.get("message") else ""
            shown = f"  {outputs}" if outputs else ""
            print(f"{t}  {event['node']}: {event['status']}{message}{shown}")
        elif kind == "plan":
            steps = " ; ".join(" ".join(s) for s in event["plan"]) or "nothing to do"
            print(f"{t}  {event['node']}: planned {steps} ({event['planner']})")
        elif kind in ("fault", "retry", "recovery", "trained"):
            detail = event.get("message") or event.get("to") or event.get("source") or ""
            print(f"{t}  {event['node']}: {kind} {detail}".rstrip())

    return show


def _report(run: Any, program: Path, as_json: bool) -> int:
    summary = run.summary()
    if not as_json:
        if run.status == "paused":
            request = run.request
            print(
                f"paused: node {request.node} ({request.primitive}) needs a demonstration: "
                f"{request.prompt}\n  then: repertoire program train {program} --node "
                f"{request.node} --from DEMONSTRATION.parquet"
            )
        elif run.status == "failed":
            print(
                f"failed at {summary.get('failed_node')}: {summary.get('failure')}", file=sys.stderr
            )
        else:
            print(f"done in {summary['t']} s ({summary['steps']} steps)")
    return {"succeeded": EXIT_DONE, "paused": EXIT_PAUSED}.get(run.status, EXIT_FAILED)


def cmd_program(args: argparse.Namespace) -> int:
    """Dispatch ``repertoire program ACTION``."""
    if args.action == "feedback":
        database = program_api.load_database(args.db)
        behavior = program_api.feedback(
            database, args.behavior, reward=args.reward, penalty=args.penalty
        )
        print(json.dumps({"behavior": behavior.name, "cost": behavior.signature.cost}))
        return 0
    if args.action == "export-btcpp":
        check_output(args.out, ".xml", "--out")
    database = _database(args.db)
    program = program_api.load_program(args.program)
    if args.action == "check":
        problems = program_api.check_program(program, database, state=args.state)
        if problems:
            more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
            raise ParameterError(f"{args.program}: {problems[0]}{more}")
        print(f"{args.program}: ok ({len(program.body.nodes)} nodes)")
        return 0
    if args.action == "run":
        run = program_api.run_program(
            program,
            database=database,
            world=args.world,
            task=args.task,
            seed=args.seed,
            state=args.state,
            train_from=args.train_from,
            max_seconds=args.max_seconds,
            planner=args.planner,
            restart=args.restart,
            on_event=_printer(args.json, args.snapshots),
            snapshots=args.json and args.snapshots,
        )
        return _report(run, args.program, args.json)
    if args.action == "train":
        result = program_api.train_program(
            program,
            args.node,
            args.demonstration,
            database=database,
            resume=not args.no_resume,
            on_event=_printer(args.json),
            snapshots=False,
        )
        if hasattr(result, "status"):
            return _report(result, args.program, args.json)
        print(
            json.dumps(
                {"node": args.node, "source": result.source, "values": sorted(result.values)}
            )
        )
        return 0
    if args.action == "store":
        if database is None:
            raise ParameterError("--db is required")
        behavior = program_api.store_behavior(program, database, args.name, node=args.node)
        print(json.dumps({"stored": behavior.name, "trained_nodes": sorted(behavior.training)}))
        return 0
    if args.action == "export-btcpp":
        out = program_api.export_btcpp(program, database, args.out)
        print(out)
        return 0
    raise ParameterError(f"unknown program action {args.action}")


def cmd_plan(args: argparse.Namespace) -> int:
    """Plan from a problem file or from facts; print the plan."""
    database = program_api.load_database(args.db)
    result = program_api.plan(
        database, problem=args.problem, state=args.state, goal=args.goal, planner=args.planner
    )
    if args.json:
        print(json.dumps(result.to_json()))
    else:
        for step in result.steps:
            print("(" + " ".join(step) + ")")
        print(f"; cost = {result.cost:g}, valid = {result.valid}, planner = {result.planner}")
    return 0


def cmd_db(args: argparse.Namespace) -> int:
    """Dispatch ``repertoire db ACTION``."""
    if args.action == "import-pddl":
        check_output(args.out, ".xml", "--out")
        database = program_api.import_pddl(args.domain, args.out)
        print(json.dumps({"out": str(args.out), "behaviors": len(database.behaviors)}))
        return 0
    if args.action == "export-pddl":
        check_output(args.out, None, "--out")
    database = program_api.load_database(args.database)
    if args.action == "export-pddl":
        print(program_api.export_pddl(database, args.out))
        return 0
    problems = program_api.check_database(database)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise ParameterError(f"{args.database}: {problems[0]}{more}")
    print(f"{args.database}: ok ({len(database.behaviors)} behaviors)")
    return 0
