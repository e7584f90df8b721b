"""The paper's milk example: pour milk, let the planner fetch it, teach the drives, refine.

    $ python examples/pour_milk.py                  # writes examples-out/pour-milk/
    $ python examples/pour_milk.py --out /tmp/milk

1. A person drives the robot twice through ``two-corridors``: once to the kitchen (a short
   drive), once to the store room (a longer one). Here a scripted keep-left driver stands in
   for the person; in the studio it is you with the arrow keys.
2. The program ``pour.xml`` is one node, POUR_MILK, whose precondition is that the robot holds
   the milk. It does not, so the executor plans from the database (``kitchen.xml``):
   GO_TO_KITCHEN, FETCH_MILK_IN_KITCHEN. GO_TO_KITCHEN's MOVE_TO has never been taught, so the
   run pauses with a training request; the kitchen drive answers it and the run goes on.
3. Skill refinement: the person penalises the kitchen (``feedback``). The next run plans via the
   store, pauses once for the store's drive, and completes.
4. The program is exported as BehaviorTree.CPP v4 XML (``tree.xml``) for Groot2.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import repertoire as rp

HERE = Path(__file__).resolve().parent / "programs"


def teach_and_run(program: rp.Program, db: rp.BehaviorDatabase, drives: dict, seed: int) -> dict:
    """Run until done, answering each training request with the drive to that place."""
    plans: list[list[str]] = []

    def on_event(event: dict) -> None:
        if event["event"] == "plan":
            plans.append([step[0] for step in event["plan"]])

    run = rp.run_program(
        program, database=db, world="two-corridors", seed=seed, on_event=on_event, snapshots=False
    )
    taught = []
    while run.status == "paused":
        behavior = run.request.node.split("/")[-2].split("-", 1)[-1]  # "1-GO_TO_KITCHEN"
        taught.append(behavior)
        run = rp.train_program(program, run.request.node, drives[behavior], database=db)
    return {"status": run.status, "plans": plans, "taught": taught, "t": run.summary()["t"]}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("examples-out") / "pour-milk")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in ("kitchen.xml", "pour.xml"):
        shutil.copy(HERE / name, args.out / name)

    drives = {}
    for behavior, steps in (("GO_TO_KITCHEN", 150), ("GO_TO_STORE", 300)):
        drive = rp.record_nav("two-corridors", "keep-left", steps=steps, seed=args.seed)
        drives[behavior] = drive.demonstration.write(args.out / f"{behavior.lower()}.parquet")

    db = rp.load_database(args.out / "kitchen.xml")
    program = rp.load_program(args.out / "pour.xml")
    first = teach_and_run(program, db, drives, args.seed)
    rp.feedback(db, "GO_TO_KITCHEN", penalty=1)
    refined = teach_and_run(program, db, drives, args.seed + 1)
    rp.export_btcpp(program, db, args.out / "tree.xml")
    summary = {"first": first, "after_penalty": refined}
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
