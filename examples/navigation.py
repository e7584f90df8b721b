"""Teach the mobile robot to keep left, learn the style, and drive it where it has never been.

    $ python examples/navigation.py                 # writes examples-out/navigation/
    $ python examples/navigation.py --steps 600 --out /tmp/nav

1. A scripted keep-left teacher drives through ``two-corridors`` to the green goal while every
   primitive's precondition and vote is logged (``record_nav``).
2. The particle filter learns fusion weights per precondition context (``learn_fusion``).
3. The learned policy drives in the ``t-junction`` world, which it never saw (``run_policy``):
   a keep-left teacher's policy turns left at the junction.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import repertoire as rp


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("examples-out") / "navigation")
    parser.add_argument("--steps", type=int, default=2500, help="demonstration steps at most")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    demo = rp.record_nav(
        "two-corridors", "keep-left", goal=(18.0, 5.0), steps=args.steps, seed=args.seed
    )
    demo.demonstration.write(args.out / "keep-left.parquet")
    learned = rp.learn_fusion([demo.demonstration], random_state=args.seed)
    learned.save(args.out / "keep-left.json")
    drive = rp.run_policy(
        "t-junction", learned.policy, start=(8.0, 1.5, 1.5708), steps=450, seed=args.seed + 1
    )
    drive.demonstration.write(args.out / "t-junction.parquet")
    rp.plot_demonstration(drive.demonstration, args.out / "t-junction.png")
    summary = {
        "demonstration": demo.summary(),
        "learning": learned.summary(),
        "drive": drive.summary(),
    }
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
