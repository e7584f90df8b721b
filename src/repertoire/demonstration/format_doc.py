"""The page docs/demonstration-format.md, rendered from the column declarations.

    $ python -m repertoire.demonstration.format_doc --out docs/demonstration-format.md

A test renders the page and fails, naming this command, when the committed file differs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from repertoire.demonstration.columns import SCHEMAS
from repertoire.demonstration.schema import FORMAT

DOC_PATH = "docs/demonstration-format.md"
REGENERATE = f"python -m repertoire.demonstration.format_doc --out {DOC_PATH}"

_HEAD = f"""# The demonstration format (`{FORMAT}`)

<!-- Generated from src/repertoire/demonstration/columns.py; do not edit by hand.
     Regenerate with: {REGENERATE} -->

A demonstration is **one Parquet file**, one row per control step (10 Hz for the mobile robot,
50 Hz for the manipulator, unless the metadata says otherwise). Row *i* holds the observation
taken at step *i* and the command the teacher (or policy) issued from it; the next row is the
result of that command. Every learner reads this one table, and files written by other tools
(pyarrow, pandas) are accepted as long as they carry the columns a learner needs.

Column names are flat and dotted. SI units (`1`: a dimensionless number), angles in radians
wrapped to (-pi, pi], the robot frame has x forward and y to the left. A list column's type ends
in its length: a number, a size the metadata fixes (`beams`: one per laser beam), or `*` when it
varies from row to row. Columns marked required must be present in a file of that kind (the
metadata's `kind`) for it to be read; a column of ours in a file must hold the right kind of
values (float64 columns also read from float32 or integers). `Demonstration.read` checks both
and names the column and the fix when a file fails.
"""

_TAIL = f"""## Metadata

The Parquet schema metadata key `repertoire` holds one JSON object: the keys listed above for
each kind, always with `format` (`"{FORMAT}"`), `kind` and `rate`. A file without this key is
still read (nothing is required then): it gets a 10 Hz rate, and a warning says the defaults
were assumed.

## Reading one

```python
from repertoire.demonstration.dataset import Demonstration

demo = Demonstration.read("keep-right.parquet")
demo.poses()          # (T, 3)
demo.votes("avoid")   # (T, 2)
demo.active("avoid")  # (T,) bool
demo.laser()          # (T, 181)
demo.meta["sensors"]["laser"]["angles"]

door = Demonstration.read("door.parquet")
door.column("wrench.fz"), door.column("label"), door.meta["behaviors"]["turning"]
```

or with pandas: `pandas.read_parquet("keep-right.parquet")` and
`json.loads(pyarrow.parquet.read_schema(path).metadata[b"repertoire"])`.

The columns are declared once, as data, in `repertoire/demonstration/columns.py` (`NAV`,
`MANIP`): the recorders' rows, this page, the reader's checks and the learners' channel names
all come from that declaration.
"""


def markdown() -> str:
    """The whole of docs/demonstration-format.md, rendered from the schemas."""
    return "\n".join([_HEAD, *(s.markdown() for s in SCHEMAS.values()), _TAIL])


def main(argv: Sequence[str] | None = None) -> int:
    """Print the format documentation, or write it atomically with ``--out``."""
    parser = argparse.ArgumentParser(
        prog="python -m repertoire.demonstration.format_doc",
        description="Render docs/demonstration-format.md.",
    )
    parser.add_argument(
        "--out", help="write the documentation here (atomically) instead of printing it"
    )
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
