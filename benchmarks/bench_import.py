"""How long ``import repertoire`` takes (target: under 0.3 s), against the interpreter alone.

    $ python benchmarks/bench_import.py                 # 15 fresh interpreters each
    $ python benchmarks/bench_import.py --repeats 40

Prints one JSON line: the median wall time of a fresh ``python -c "import repertoire"``, of a
fresh ``python -c "pass"`` (the reference, measured in the same run), their difference (the
package's own import cost) and the cost of the first heavy call (``repertoire.load_world``,
which imports NumPy and the world layer), so a regression in the lazy API shows at once.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import subprocess
import sys
import time


def _median_seconds(code: str, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args(argv)
    bare = _median_seconds("pass", args.repeats)
    package = _median_seconds("import repertoire", args.repeats)
    first_call = _median_seconds(
        "import repertoire; repertoire.load_world('t-junction')", max(3, args.repeats // 3)
    )
    figures = {
        "python_s": round(bare, 4),
        "import_repertoire_s": round(package, 4),
        "import_cost_s": round(package - bare, 4),
        "ratio_to_bare_python": round(package / bare, 2),
        "first_load_world_s": round(first_call, 4),
        "target_s": 0.3,
        "python": platform.python_version(),
    }
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
