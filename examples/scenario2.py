"""The fusion paper's scenario 2 from Python: keep-left and keep-right styles carried to
corridors and junctions the policies never saw.

    $ python examples/scenario2.py                  # all of the paper's runs (minutes)
    $ python examples/scenario2.py --runs 2         # a quick look

Prints the test table (one row per learned policy and test) and writes the report with the
paper-style figures to ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import repertoire as rp
from repertoire.evaluation.report import text_table


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("examples-out") / "scenario2")
    parser.add_argument("--runs", type=int, default=None, help="runs per test")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    result = rp.run_experiment("scenario2", args.out, seeds=[args.seed], runs=args.runs)
    print(text_table(result.training, title="learning"))
    print(text_table(result.rows, title="tests of the learned policies"))
    print(f"report: {result.report}")
    return result.rows


if __name__ == "__main__":
    main()
