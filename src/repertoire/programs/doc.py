"""The page docs/behavior-programs.md, with its tables rendered from the port types and primitives.

    $ python -m repertoire.programs.doc --out docs/behavior-programs.md

A test renders the page and fails, naming this command, when the committed file differs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from repertoire.programs.ports import PORT_TYPES
from repertoire.programs.registry import primitives

DOC_PATH = "docs/behavior-programs.md"
REGENERATE = f"python -m repertoire.programs.doc --out {DOC_PATH}"

_HEAD = f"""# Behavior programs

<!-- Tables generated from src/repertoire/programs/ports.py and the registered primitives;
     do not edit by hand. Regenerate with: {REGENERATE} -->

The third system of the mission (graphical programming with trainable primitives): a person
wires **action primitives** into **behaviors**, the primitives that need it are trained by
demonstration when the program first reaches them, behaviors live in an **XML behavior
database** with STRIPS preconditions and effects, and a **planner** chains them. The paper's
four control levels map onto our layers: robot behaviors (`world/`, `behaviors/`), action
primitives (`programs/actions.py`, `registry.py` and the `*_actions.py` modules), behaviors
built from them (`programs/graph.py`), and tasks reached by planning over the database
(`programs/planner.py`).

## Files

A **program** (`<PROGRAM>`) holds one body graph, the training of its nodes, and an optional start
`STATE`. A **behavior database** (`<BEHAVIORS>`) declares TYPES, CONSTANTS and PREDICATES and one
`<BEHAVIOR>` per behavior, in the paper's form:

```xml
<BEHAVIOR name="GO_TO_KITCHEN" cost="1.0">
  <VARIABLES>from - place</VARIABLES>
  <PRECOND>at<VARIABLES>from</VARIABLES></PRECOND>
  <EFFECT>!at<VARIABLES>from</VARIABLES></EFFECT>
  <EFFECT>at<VARIABLES>kitchen</VARIABLES></EFFECT>
  <BODY start="drive">
    <OUTPUT name="reached" type="Place" from="drive.reached"/>
    <NODE id="drive" primitive="MOVE_TO"/>
  </BODY>
  <TRAINING>
    <TRAINED node="drive" source="training/drive-3f2a9c1b7d40.parquet" sha256="...">
      <VALUE key="place">6.557,3.435,-0.016</VALUE>
    </TRAINED>
  </TRAINING>
</BEHAVIOR>
```

`src/repertoire/programs/schema/behaviors.rng` is the RELAX NG schema of both files (the tests
validate what we write against it). A body's NODEs are primitives (`primitive=`), nested
behaviors (`behavior=`, with `args=` binding its VARIABLES) or branches (`control="branch"`, on
its Bool input `condition`); each input is a `WIRE` (`from="node.port"`, or `from="$name"` for
the behavior's own INPUT) or a literal `VALUE`; `NEXT` edges are taken on `success` (the
default), `failure` (the recovery path), or a branch's `true` / `false`; `retries="N"` re-runs a
failing node. Files are read with `defusedxml` (no DTD, no entities), every error names its
line, and writing is byte-stable. See [examples/programs/](../examples/programs/), and the
manipulator's behavior library `src/repertoire/programs/library/manipulation.xml`: Fig. 2's
PICK_AND_PLACE and SORT, STATUS_CHECK, and GO_TO_TABLE, FIND_OBJECT, PUT_IN_RIGHT_BIN /
PUT_IN_LEFT_BIN with preconditions and effects for the planner (`repertoire experiment sort`
and `status-check` teach and run them in the `room` task).

**Teaching on the manipulator** (what each request's file is): `drag-arm` a manipulator
recording of the gripper dragged by hand (`ee.*` columns; in the room the robot yields to the
hand by admittance on its gravity-compensated wrist wrench); `point-camera` a `t,key` CSV of
arrow keys (left, right, up, down; each turns the head 2 degrees from its home);
`show-object` an object model file (`repertoire vision learn-object BACKGROUND SCENE --out
X.model`, the paper's background-then-object segmentation); `show-image` a PNG of the view to
remember; `show-view` a PNG from the hand camera where the grasp starts (VISUAL_SERVO aims for
it); `drive` a recording whose base moved (`pose.*` or `base.*`).

**Wires** follow BehaviorTree.CPP's blackboard rule: an output is an entry whose type is fixed by
its first typed user (the output itself unless it is `Any`); a later user whose type does not fit
is refused naming both types and both ports. `repertoire program check` names every problem by
node and port: type mismatch, control cycle, dangling edge or wire, a wire from a node that does
not run before, a missing mandatory input, an unknown primitive or behavior ("did you mean").

**Training** belongs to the node instance: a program keeps one `TRAINED` record per node path
(`left/arm` and `right/arm` are two instances of one behavior's MOVE_ARM), each referring to its
own copy of the demonstration in the program's workspace (`training/` beside the program file).
A behavior the planner inserts learns for every plan that uses it (its record goes into the
database). `repertoire program store --node N --as NAME` stores a trained behavior under a new
name (the paper's PICK_UP.MILK), which then runs without asking.

## Running

`repertoire program run PROG.xml --db DB.xml --world W` (mobile robot) or `--task T`
(manipulator) exits 0 when done, **3 when it paused** for a demonstration (the request names the
node, the primitive and what to show, and the command that answers it), 1 when it failed
(naming the node), 2 for bad input. `repertoire program train PROG.xml --node N --from DEMO`
trains the node and resumes the paused run from it: the run was saved in `.runs/` beside the
program and is rebuilt by replaying the actions it sent on a robot reset with the same seed.
`--train-from DIR` answers every request from `DIR/<node path with dots>.parquet`.

Before a nested behavior runs, its grounded PRECOND is checked against the symbolic state (the
program's STATE, then every EFFECT as behaviors succeed); if it does not hold, the planner chains
behaviors that make it hold and runs them first (FETCH_MILK from POUR_MILK). A FAILURE runs the
node's `failure` edge if it has one; else a failed behavior with effects is replanned (another
way to its effects, without it); else the run stops naming the failing node. `--json` prints
every event as a JSON line: `run_started`, `node_started`, `node_finished` (status, outputs),
`training_requested`, `trained`, `plan`, `retry`, `recovery`, `fault`, `run_finished`, and with
`--snapshots` py_trees_js-shaped `snapshot`s (`timestamp`, `visited_path`, `behaviours`).

## Planning and interoperability

`repertoire plan --db DB.xml --problem P.pddl --json` or `--state FACTS --goal FACTS` prints
`{{"plan": [...], "valid": true, "planner": ..., "cost": ..., "seconds": ...}}`. Problems go to
unified-planning; Fast Downward plans (its satisficing configuration respects action costs),
pyperplan is the fallback where it applies, and every plan is checked by unified-planning's
plan validator. An unreachable goal names the facts no behavior's effect can reach.
`repertoire program feedback --db DB.xml --behavior B --penalty 1` (or `--reward 1`) doubles (or
halves) a behavior's cost, so the alternative is planned first next time (skill refinement).
`repertoire db import-pddl DOMAIN.pddl --out DB.xml` turns each PDDL action into an untrained,
bodiless behavior (`(either ...)` types included); `repertoire db export-pddl DB.xml --out DIR`
writes `domain.pddl`; `repertoire program export-btcpp PROG.xml --out tree.xml` writes
BehaviorTree.CPP v4 XML with a `TreeNodesModel` of typed ports, which Groot2 opens and py_trees
reads.
"""


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|")


def _ports(ports: list[dict[str, object]]) -> str:
    if not ports:
        return "-"
    parts = []
    for p in ports:
        optional = "" if p["required"] else "?"
        default = f"={p['default']}" if p.get("default") else ""
        parts.append(f"`{p['name']}{optional}: {p['type']}{default}`")
    return ", ".join(parts)


def markdown() -> str:
    """The whole page."""
    lines = [_HEAD, "## Port types", "", "| type | is a | literal | meaning |", "|---|---|---|---|"]
    for row in PORT_TYPES.table():
        literal = (
            f"`{row['example']}`"
            if row["literal"] and row["example"]
            else ("yes" if row["literal"] else "-")
        )
        lines.append(
            f"| `{row['name']}` | {row['parent'] or '-'} | {literal} | {_cell(row['doc'])} |"
        )
    lines += [
        "",
        "## Built-in primitives",
        "",
        "`?` marks an optional input. Third-party primitives register through the "
        "`repertoire.primitives` entry point group.",
        "",
        "| primitive | robot | inputs | outputs | training |",
        "|---|---|---|---|---|",
    ]
    for cls in primitives().values():
        if not cls.__module__.startswith("repertoire."):
            continue
        info = cls.describe()
        demo = info["demonstration"]
        training = f"{demo['kind']}: {demo['prompt']}" if demo else "none"
        lines.append(
            f"| `{info['name']}` | {info['robot'] or 'any'} | {_ports(info['inputs'])} | "
            f"{_ports(info['outputs'])} | {_cell(training)} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help=f"write the page here (e.g. {DOC_PATH}); default stdout")
    args = parser.parse_args(argv)
    text = markdown()
    if args.out:
        from repertoire.files import write_text

        write_text(args.out, text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
