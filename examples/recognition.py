"""Recognise the behaviors of a household task the recognizer never saw as a whole.

    $ python examples/recognition.py                # writes examples-out/recognition/
    $ python examples/recognition.py --train 1      # one door and one window demonstration

1. A scripted person opens the door and cleans the window with the mobile manipulator, a few
   times each, with other scene layouts and styles (``record_manip``).
2. A recognizer (features, decision-tree selection, SVM) learns the behaviors
   (``learn_recognizer``).
3. It recognises a household demonstration (door, then window) and prints the behavior
   sequence with its frame accuracy against the demonstrated labels (``recognize``); the
   recognised diagram is written as XML, ready for ``repertoire run diagram``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import repertoire as rp


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("examples-out") / "recognition")
    parser.add_argument("--train", type=int, default=3, help="demonstrations per task")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    train = [
        rp.record_manip(task, seed=args.seed + k).demonstration
        for task in ("door", "window")
        for k in range(args.train)
    ]
    learned = rp.learn_recognizer(train, random_state=args.seed)
    learned.save(args.out / "household.model")
    household = rp.record_manip("household", seed=args.seed + 100).demonstration
    found = rp.recognize(learned.model, household)
    found.write_diagram(args.out / "household.xml")
    summary = {"training": learned.summary(), "recognition": found.summary()}
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
