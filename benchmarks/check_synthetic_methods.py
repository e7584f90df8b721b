"""Recover known fusion weights from synthetic demonstrations: the filter against least squares.

    $ python benchmarks/check_synthetic_methods.py --out results/synthetic-methods.json

For each setting (number of primitives N, ambiguity of the votes) ``learning.synthetic.
compare_methods`` draws random true weights, a training and a held-out demonstration of 300
rows (5 trials), and fits every learner: the particle filter with the paper's kernel and with
the von Mises kernel, least squares and NNLS. Prints one JSON line per setting and writes every
row, with the provenance, to ``--out`` (``docs/readme_tables.py`` renders the table from it).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from repertoire.files import provenance, write_text
from repertoire.learning.synthetic import compare_methods

#: (N, ambiguity) settings of the results table.
SETTINGS = [(2, 0.5), (5, 0.5), (9, 0.5), (9, 0.8), (9, 0.95)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="rows per demonstration")
    parser.add_argument("--trials", type=int, default=5, help="trials per setting")
    parser.add_argument("--particles", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="results JSON file")
    args = parser.parse_args(argv)
    rows = []
    for n, ambiguity in SETTINGS:
        found = compare_methods(
            [n],
            n_steps=args.steps,
            ambiguity=ambiguity,
            seeds=args.trials,
            n_particles=args.particles,
            seed=args.seed,
        )
        for row in found:
            row["ambiguity"] = ambiguity
        rows += found
        print(json.dumps({"n_primitives": n, "ambiguity": ambiguity, "rows": found}), flush=True)
    if args.out:
        settings = {"steps": args.steps, "trials": args.trials, "particles": args.particles}
        results = {"settings": {**settings, "seed": args.seed}, "rows": rows}
        results["provenance"] = provenance()
        write_text(args.out, json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
