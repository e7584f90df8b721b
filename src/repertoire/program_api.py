"""The public API of behavior programs: check, run, train, plan, refine, import and export.

    >>> import repertoire as rp
    >>> db = rp.load_database("kitchen.xml")
    >>> program = rp.load_program("sort.xml")
    >>> rp.check_program(program, db)                       # [] : it can run
    >>> run = rp.run_program(program, database=db, world="two-corridors", seed=1)
    >>> run.status, run.request.prompt                      # ('paused', 'drive the robot ...')
    >>> run = rp.train_program(program, run.request.node, "drive.parquet", database=db)
    >>> run.status                                          # 'succeeded': resumed and done
    >>> rp.plan(db, state="(at robot office)", goal="(holding milk)").to_json()["plan"]
    [['go', 'office', 'kitchen'], ['pick', 'milk', 'kitchen']]

A program's training files live in its *workspace*, the folder of the program file
(``training/`` there); a run that pauses for training is saved in ``.runs/`` there, so
``train_program`` (or ``repertoire program train``) can resume it in a new process.
The CLI's ``program``, ``plan`` and ``db`` commands call exactly these functions.
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from repertoire.errors import ParameterError, RepertoireError
from repertoire.files import write_text
from repertoire.programs.actions import Training
from repertoire.programs.checkpoint import restore_run, save_run
from repertoire.programs.database import Behavior, BehaviorDatabase, Program
from repertoire.programs.executor import MAX_SECONDS, MAX_SECONDS_LIMIT, ProgramRun
from repertoire.programs.graph import Problem, validate
from repertoire.programs.instances import RunError, train_node
from repertoire.programs.planner import PLANNERS
from repertoire.programs.strips import Atom, PlanningError, parse_atoms

#: Largest saved run read (256 MiB): it holds the camera pictures and object models inline.
MAX_SAVED_RUN_BYTES = 256 * 1024 * 1024

log = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]
EventSink = Callable[[dict[str, Any]], None]
FEEDBACK_FACTOR = 2.0  # one unit of penalty doubles a behavior's cost; a reward halves it
MIN_COST, MAX_COST = 1e-3, 1e6


def load_database(path: PathLike) -> BehaviorDatabase:
    """Read a behavior database (``<BEHAVIORS>`` XML); errors name the file and line."""
    return BehaviorDatabase.read(path)


def load_program(path: PathLike) -> Program:
    """Read a program (``<PROGRAM>`` XML); errors name the file and line."""
    return Program.read(path)


def check_program(
    program: Program,
    database: BehaviorDatabase | None = None,
    *,
    state: str | list[Atom] | None = None,
) -> list[Problem]:
    """Every problem that would stop ``program`` from running (empty: it can run).

    Beyond the graph (``graph.validate``) and the training files, with a database and a start
    state (``state``, else the program's STATE) it checks each nested behavior's preconditions:
    one that no chain of behaviors can make true from that state (delete relaxation) is an
    unsatisfiable goal, named with the node.
    """
    db = database or BehaviorDatabase()
    problems = validate(program.body, db, where=program.name)
    workspace = program.workspace
    for node, training in sorted(program.training.items()):
        if not (workspace / training.source).is_file():
            problems.append(
                Problem(
                    f"{program.name}/{node}",
                    f"its training file {training.source} is missing from the workspace "
                    f"{workspace}; train the node again",
                )
            )
    facts = _facts(state, "state") if state is not None else list(program.state)
    if not problems and database is not None and facts:
        problems.extend(_unreachable_preconditions(program, database, facts))
    return problems


def _unreachable_preconditions(
    program: Program, database: BehaviorDatabase, facts: list[Atom]
) -> list[Problem]:
    """Behavior nodes of the program whose preconditions no plan can reach from ``facts``."""
    from repertoire.programs.planner import problem_from_facts, unreachable_goals
    from repertoire.programs.strips import format_atoms

    found: list[Problem] = []
    for node in program.body.nodes.values():
        if node.behavior is None:
            continue
        where = f"{program.name}/{node.id}"
        try:
            precond, _ = database.get(node.behavior).signature.grounded(node.args)
            problem = problem_from_facts(database.domain(), facts, precond)
            missing = unreachable_goals(problem)
        except PlanningError as exc:
            found.append(Problem(where, str(exc), node.line))
            continue
        if missing:
            found.append(
                Problem(
                    where,
                    f"unsatisfiable goal: {node.behavior}'s precondition {format_atoms(missing)} "
                    "cannot be reached from the start state; no behavior's effect makes it true",
                    node.line,
                )
            )
    return found


def check_database(database: BehaviorDatabase) -> list[Problem]:
    """Every problem in the database's behavior bodies (empty: every body can run)."""
    problems: list[Problem] = []
    for behavior in database.behaviors.values():
        if behavior.body is not None:
            problems.extend(
                validate(behavior.body, database, where=behavior.name, within=(behavior.name,))
            )
    return problems


def make_robot(world: str | None, task: str | None) -> Any:
    """The robot a program runs on: the mobile robot in ``world`` or the manipulator at ``task``."""
    if (world is None) == (task is None):
        raise ParameterError(
            "give either a world (the mobile robot) or a task (the manipulator)", param="world"
        )
    if world is not None:
        from repertoire.api import load_world
        from repertoire.world.mobile import DiffDriveRobot

        return DiffDriveRobot(load_world(world))
    from repertoire.errors import UnknownNameError
    from repertoire.programs.ports import did_you_mean
    from repertoire.world.manipulator import TASKS, MobileManipulator

    if task not in TASKS:
        raise UnknownNameError(
            f"unknown task {task!r}{did_you_mean(str(task), TASKS)}", param="task"
        )
    return MobileManipulator(task)


def _checkpoint_path(program: Program) -> Path:
    stem = program.path.stem if program.path is not None else program.name
    return program.workspace / ".runs" / f"{stem}.json"


def _facts(state: str | list[Atom] | None, what: str) -> list[Atom] | None:
    if state is None or isinstance(state, list):
        return state
    try:
        return parse_atoms(state, what=what)
    except PlanningError as exc:
        raise PlanningError(str(exc), param=what) from None


def run_program(
    program: Program,
    *,
    database: BehaviorDatabase | None = None,
    world: str | None = None,
    task: str | None = None,
    seed: int = 0,
    state: str | list[Atom] | None = None,
    train_from: PathLike | None = None,
    max_seconds: float = MAX_SECONDS,
    planner: str = "auto",
    restart: bool = False,
    on_event: EventSink | None = None,
    snapshots: bool = True,
) -> ProgramRun:
    """Run ``program`` until it ends or pauses for training; returns the run.

    A paused run of this program saved in its workspace is resumed (``restart=True`` starts
    afresh). With ``train_from`` a folder of demonstrations, each training request is answered
    from it, so a whole taught run goes through in one call: the file for node ``a/b`` is
    ``a.b.parquet`` (or the node's own id, ``b.parquet``).
    """
    from repertoire.api import check_seed

    check_seed(seed)
    if not (
        isinstance(max_seconds, int | float)
        and math.isfinite(max_seconds)
        and 0 < max_seconds <= MAX_SECONDS_LIMIT
    ):
        raise ParameterError(
            f"max_seconds must be in (0, {MAX_SECONDS_LIMIT:g}] seconds of simulated time, "
            f"got {max_seconds!r}",
            param="max_seconds",
        )
    if planner not in PLANNERS:  # else the run would start and fault at its first plan
        raise ParameterError(
            f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}", param="planner"
        )
    folder = Path(train_from) if train_from is not None else None
    if folder is not None and not folder.is_dir():  # checked before the run starts
        raise ParameterError(
            f"--train-from {folder} is not a folder of demonstrations", param="train_from"
        )
    problems = check_program(program, database, state=state)
    if problems:
        _raise_first(problems)
    robot = make_robot(world, task)
    saved = _checkpoint_path(program)
    if saved.is_file() and not restart:
        where = _saved(saved)
        if (where.get("world"), where.get("task")) != (world, task):
            was = f"world {where['world']}" if where.get("world") else f"task {where.get('task')}"
            raise RunError(
                f"a run of {program.name} is paused on the {was}; resume it there, or pass "
                "restart (--restart) to start again"
            )
        run = _restore(program, robot, database, saved, on_event, snapshots)
        log.info("resuming the paused run saved in %s", saved)
        status = run.resume() if run.request is None or _trained(run) else "paused"
    else:
        run = ProgramRun(
            program,
            robot,
            database=database,
            seed=seed,
            state=_facts(state, "state"),
            max_seconds=max_seconds,
            planner=planner,
            on_event=on_event,
            snapshots=snapshots,
        )
        status = run.start()
    while status == "paused" and folder is not None:
        assert run.request is not None
        demo = _demonstration_for(folder, run.request.node)
        if demo is None:
            break
        run.train(run.request.node, demo)
        program.write() if program.path is not None else None
        status = run.resume()
    _save_or_clear(run, saved, {"world": world, "task": task})
    return run


def _trained(run: ProgramRun) -> bool:
    assert run.request is not None
    return run.request.node in run.program.training


def _demonstration_for(folder: Path, node: str) -> Path | None:
    for name in (node.replace("/", "."), node.rsplit("/", 1)[-1]):
        candidate = folder / f"{name}.parquet"
        if candidate.is_file():
            return candidate
    return None


def _restore(
    program: Program,
    robot: Any,
    database: BehaviorDatabase | None,
    saved: Path,
    on_event: EventSink | None,
    snapshots: bool,
) -> ProgramRun:
    data = _read_saved(saved, "delete it or pass --restart")
    if not isinstance(data, dict):
        raise RunError(f"the saved run {saved} is not ours; delete it or pass --restart")
    return restore_run(
        data, program, robot, database=database, on_event=on_event, snapshots=snapshots
    )


def _save_or_clear(run: ProgramRun, saved: Path, where: dict[str, Any]) -> None:
    if run.database_changed and run.database.path is not None:
        run.database.write(run.database.path)
    if run.status == "paused":
        write_text(saved, json.dumps({**save_run(run), **where}))
    else:
        saved.unlink(missing_ok=True)


def train_program(
    program: Program,
    node: str,
    demonstration: PathLike,
    *,
    database: BehaviorDatabase | None = None,
    world: str | None = None,
    task: str | None = None,
    resume: bool = True,
    on_event: EventSink | None = None,
    snapshots: bool = True,
) -> ProgramRun | Training:
    """Teach node ``node`` from a demonstration and save the program.

    If a run of this program is paused in its workspace and ``resume`` is true, it is resumed
    from that node and returned (as by ``run_program``); otherwise the new ``Training``.
    """
    saved = _checkpoint_path(program)
    if resume and saved.is_file():
        where = _saved(saved)
        robot = make_robot(world or where.get("world"), task or where.get("task"))
        run = _restore(program, robot, database, saved, on_event, snapshots)
        run.train(node, demonstration)
        _write_program(program)
        if run.request is not None and run.request.node == node:
            run.resume()
        _save_or_clear(run, saved, {"world": where.get("world"), "task": where.get("task")})
        return run
    training = train_node(program, database or BehaviorDatabase(), node, demonstration)
    _write_program(program)
    return training


def _saved(saved: Path) -> dict[str, Any]:
    data = _read_saved(saved, "delete it or run with --restart")
    return data if isinstance(data, dict) else {}


def _read_saved(saved: Path, fix: str) -> Any:
    """The JSON of a saved run, read through the validation layer (a regular file of at most
    ``MAX_SAVED_RUN_BYTES``, JSON within its nesting and integer limits), or RunError."""
    from repertoire.validation import parse_json, read_text

    text = read_text(
        saved, what="the saved run", error=RunError, limit=MAX_SAVED_RUN_BYTES, hint=fix
    )
    return parse_json(text, source=f"the saved run {saved}", error=RunError, hint=fix)


def _write_program(program: Program) -> None:
    if program.path is not None:
        program.write()


def _raise_first(problems: list[Problem]) -> None:
    from repertoire.programs.graph import GraphError

    more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
    raise GraphError(f"{problems[0]}{more}")


def feedback(
    database: BehaviorDatabase, behavior: str, *, reward: float = 0.0, penalty: float = 0.0
) -> Behavior:
    """Skill refinement: reward or penalise a behavior choice, changing its preference cost.

    cost <- cost * 2 ** (penalty - reward), kept within [1e-3, 1e6]: a penalised behavior
    costs more, so the planner picks a cheaper alternative first next time (the paper's
    kitchen before the store). The database is written back if it has a file.
    """
    for value, name in ((reward, "reward"), (penalty, "penalty")):
        if not math.isfinite(value) or value < 0 or value > 100:
            raise ParameterError(f"{name} must be a number in [0, 100], got {value}", param=name)
    if reward == 0 and penalty == 0:
        raise ParameterError("give a reward or a penalty (e.g. --penalty 1)", param="penalty")
    target = database.get(behavior)
    cost = target.signature.cost * FEEDBACK_FACTOR ** (penalty - reward)
    database.set_cost(target.name, min(max(cost, MIN_COST), MAX_COST))
    if database.path is not None:
        database.write(database.path)
    return target


def store_behavior(
    program: Program,
    database: BehaviorDatabase,
    name: str,
    *,
    node: str | None = None,
) -> Behavior:
    """Store a trained behavior under a new name (the paper's PICK_UP.MILK).

    With ``node`` the nested behavior instance at that node is stored, with its
    preconditions, effects and body, and the training the program holds for its nodes; without
    it the whole program becomes a behavior. The new behavior runs without asking for training.
    """
    from dataclasses import replace

    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_.\-]*", name):
        raise ParameterError(
            f"behavior name {name!r} must start with a letter and hold only letters, digits, "
            "'_', '.' and '-' (e.g. PICK_UP.MILK)",
            param="name",
        )
    if name in database.behaviors:
        raise ParameterError(
            f"a behavior called {name} exists already; pick another name", param="name"
        )
    if node is None:
        body, signature_from, prefix = program.body, None, ""
    else:
        target = program.body.nodes.get(node)
        if target is None or target.behavior is None:
            raise RunError(f"node {node} of {program.name} is not a nested behavior")
        source = database.get(target.behavior)
        if source.body is None:
            raise RunError(f"behavior {source.name} has no body to store")
        body, signature_from, prefix = source.body, source, f"{node}/"
    training = {
        path[len(prefix) :]: t for path, t in program.training.items() if path.startswith(prefix)
    }
    if signature_from is not None:
        for rel, t in signature_from.training.items():
            training.setdefault(rel, t)
    from repertoire.programs.strips import Signature

    signature = (
        replace(signature_from.signature, name=name)
        if signature_from is not None
        else Signature(name)
    )
    behavior = database.add(Behavior(signature, body, training, doc=f"trained from {program.name}"))
    if database.path is not None:
        database.write(database.path)
    return behavior


def _require_output(out: PathLike, suffix: str, param: str) -> Path:
    path = Path(out)
    if suffix and path.suffix != suffix:
        raise ParameterError(f"{param} must be a {suffix} file, got {path}", param=param)
    return path


def import_pddl(domain: PathLike, out: PathLike | None = None) -> BehaviorDatabase:
    """A behavior database from a PDDL domain: one untrained, bodiless behavior per action."""
    from repertoire.programs.pddl import read_domain

    target = _require_output(out, ".xml", "out") if out is not None else None
    database = BehaviorDatabase.from_domain(read_domain(Path(domain)))
    if target is not None:
        database.write(target)
    return database


def export_pddl(database: BehaviorDatabase, out: PathLike) -> Path:
    """Write the database's planning domain as ``domain.pddl`` into folder ``out``."""
    from repertoire.programs.pddl import domain_pddl

    folder = Path(out)
    if folder.suffix:
        raise ParameterError(f"--out must be a folder, got {folder}", param="out")
    return write_text(folder / "domain.pddl", domain_pddl(database.domain()))


def export_btcpp(program: Program, database: BehaviorDatabase | None, out: PathLike) -> Path:
    """Write the program as BehaviorTree.CPP v4 XML (with a TreeNodesModel of typed ports)."""
    from repertoire.programs.btcpp import export_btcpp as export

    target = _require_output(out, ".xml", "out")
    db = database or BehaviorDatabase()
    problems = check_program(program, db)
    if problems:
        _raise_first(problems)
    return write_text(target, export(program.body, db, name=program.name))


def _read_problem(path: Path, database: BehaviorDatabase) -> Any:
    """A PDDL problem over the database's domain (written out as PDDL for the reader)."""
    import tempfile

    from repertoire.programs.pddl import domain_pddl, read_problem

    with tempfile.TemporaryDirectory() as tmp:
        domain = Path(tmp) / "domain.pddl"
        domain.write_text(domain_pddl(database.domain()), encoding="utf-8")
        return read_problem(path, domain)


def plan(
    database: BehaviorDatabase,
    *,
    problem: PathLike | None = None,
    state: str | None = None,
    goal: str | None = None,
    planner: str = "auto",
) -> Any:
    """Plan over the database: from a PDDL problem file, or from ``state`` facts to ``goal`` facts.

    Returns a ``PlanResult`` (``.steps``, ``.cost``, ``.valid``, ``.planner``, ``.seconds``);
    an unreachable goal raises a ``PlanningError`` naming the facts no behavior can make true.
    """
    from repertoire.programs.planner import problem_from_facts, solve

    if problem is not None:
        if state is not None or goal is not None:
            raise ParameterError("give a problem file or --state/--goal, not both", param="problem")
        parsed = _read_problem(Path(problem), database)
    else:
        if goal is None:
            raise ParameterError("give --goal FACTS (or --problem FILE)", param="goal")
        init = _facts(state or "", "state") or []
        target = _facts(goal, "goal") or []
        if not target:
            raise ParameterError("the goal holds no facts", param="goal")
        parsed = problem_from_facts(database.domain(), init, target)
    return solve(parsed, planner=planner)


__all__ = [
    "RepertoireError",
    "check_database",
    "check_program",
    "export_btcpp",
    "export_pddl",
    "feedback",
    "import_pddl",
    "load_database",
    "load_program",
    "make_robot",
    "plan",
    "run_program",
    "store_behavior",
    "train_program",
]
