"""Write the corpus of malformed input files into tests/data/malformed/ (committed).

    python tests/data/make_malformed.py        # rewrites every file; each is a few KB

Each file is one kind of bad input from issue 17, made from a small valid file of its kind
(``tests/fuzz/valid_files.py``). ``tests/cli/test_malformed_files.py`` runs each through the
command that reads it and asserts the CLI's promise: exit 2, one line on stderr naming the
problem, no traceback, no new file, an existing output untouched. ``CORPUS`` below lists each
file with that command and a word its error line must contain. FIFOs and /dev/zero are made
by the test itself, not committed.
"""

from __future__ import annotations

import io
import json
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

HERE = Path(__file__).resolve().parent
OUT = HERE / "malformed"
sys.path.insert(0, str(HERE.parent / "fuzz"))

from valid_files import (  # noqa: E402
    MAP_YAML,
    recognizer_bytes,
    recognizer_parts,
    write_diagram,
    write_map,
    write_nav_demonstration,
    write_object_model,
    write_policy,
)

#: file -> (command, with {file}, {good_demo}, {view} and {out} filled in by the test; a word
#: its error line must contain). {out} is an existing output file the command must not touch.
CORPUS: dict[str, tuple[str, str]] = {
    "map-alias-bomb.yaml": ("record nav --world {file} --teacher center --out {out}", "aliases"),
    "map-huge-resolution.yaml": (
        "record nav --world {file} --teacher center --out {out}",
        "digits",
    ),
    "map-float-overflow.yaml": (
        "record nav --world {file} --teacher center --out {out}",
        "resolution",
    ),
    "map-deep.yaml": ("record nav --world {file} --teacher center --out {out}", "YAML"),
    "map-30000x30000.yaml": (
        "record nav --world {file} --teacher center --out {out}",
        "at most",
    ),
    "policy-deep.json": (
        "run nav --world t-junction --policy {file} --steps 5 --out {out}",
        "nests",
    ),
    "policy-5000-digits.json": (
        "run nav --world t-junction --policy {file} --steps 5 --out {out}",
        "digits",
    ),
    "policy-nan-weight.json": (
        "run nav --world t-junction --policy {file} --steps 5 --out {out}",
        "finite",
    ),
    "policy-long-name.json": (
        "run nav --world t-junction --policy {file} --steps 5 --out {out}",
        "primitives",
    ),
    "demo-list-metadata.parquet": ("learn fusion {file} --out {out}", "JSON object"),
    "demo-string-metadata.parquet": ("learn fusion {file} --out {out}", "JSON object"),
    "demo-targets-without-y.parquet": ("show {file} --out {out}", "targets"),
    "demo-kind-contradicts.parquet": ("learn fusion {file} --out {out}", "kind"),
    "demo-posex-strings.parquet": ("learn fusion {file} --out {out}", "pose.x"),
    "demo-active-yes-no.parquet": ("learn fusion {file} --out {out}", "active.avoid"),
    "demo-deep-metadata.parquet": ("show {file} --out {out}", "nests"),
    "demo-5000-digit-metadata.parquet": ("learn fusion {file} --out {out}", "digits"),
    "demo-null-poses.parquet": ("learn fusion {file} --out {out}", "pose.x"),
    "model-wrong-rank.model": ("recognize {file} {good_demo} --diagram {out}", "support"),
    "model-unknown-feature.model": (
        "recognize {file} {good_demo} --diagram {out}",
        "telepathy",
    ),
    "model-string-mean.model": ("recognize {file} {good_demo} --diagram {out}", "mean"),
    "model-nan-mean.model": ("recognize {file} {good_demo} --diagram {out}", "NaN"),
    "model-zero-scale.model": ("recognize {file} {good_demo} --diagram {out}", "scale"),
    "model-deep-header.model": ("recognize {file} {good_demo} --diagram {out}", "nests"),
    "object-nan-points.model": ("vision match {file} {view}", "NaN"),
    "object-claims-10e12.model": ("vision match {file} {view}", "claims"),
    "object-deep-header.model": ("vision match {file} {view}", "not an object model"),
    "diagram-nan-switching.xml": (
        "run diagram {file} --task door --seed 12 --out {out}",
        "finite",
    ),
    "diagram-negative-switching.xml": (
        "run diagram {file} --task door --seed 12 --out {out}",
        ">= 0",
    ),
    "diagram-infinite-switching.xml": (
        "run diagram {file} --task door --seed 12 --out {out}",
        "finite",
    ),
    "diagram-unknown-encoding.xml": (
        "run diagram {file} --task door --seed 12 --out {out}",
        "encoding",
    ),
    "diagram-meta-list.xml": (
        "run diagram {file} --task door --seed 12 --out {out}",
        "META",
    ),
    "program-unknown-encoding.xml": ("program check {file}", "encoding"),
    "program-deep.xml": ("program check {file}", "nest"),
}

#: Valid files the commands need beside the malformed one.
GOOD = {"good_demo": "good-nav.parquet", "view": "view.png"}


def _demo_variants(folder: Path) -> dict[str, bytes]:
    """The malformed demonstrations, each a 3-row slice of a short recording."""
    table = pq.read_table(write_nav_demonstration(folder, steps=4)).slice(0, 3)
    meta = json.loads(table.schema.metadata[b"repertoire"])
    # kept small: no sensor geometry, no laser, sonar or camera columns (none is required)
    meta.pop("sensors")
    table = table.drop_columns(["obs.laser", "obs.sonar", "obs.blobs"])
    n = table.num_rows

    def parquet(t: pa.Table, raw: bytes | None) -> bytes:
        buffer = io.BytesIO()
        pq.write_table(
            t.replace_schema_metadata(None if raw is None else {b"repertoire": raw}),
            buffer,
            compression="zstd",
            write_statistics=False,
        )
        return buffer.getvalue()

    def column(name: str, values: pa.Array) -> pa.Table:
        return table.set_column(table.schema.get_field_index(name), name, values)

    good = json.dumps(meta).encode()
    return {
        "good-nav.parquet": parquet(table, good),
        "demo-list-metadata.parquet": parquet(table, b"[1, 2, 3]"),
        "demo-string-metadata.parquet": parquet(table, b'"hello"'),
        "demo-targets-without-y.parquet": parquet(
            table, json.dumps({**meta, "targets": [{"x": 1.0, "color": "green"}]}).encode()
        ),
        "demo-kind-contradicts.parquet": parquet(
            table, json.dumps({**meta, "kind": "manip"}).encode()
        ),
        "demo-posex-strings.parquet": parquet(
            column("pose.x", pa.array([str(i) for i in range(n)])), good
        ),
        "demo-active-yes-no.parquet": parquet(
            column("active.avoid", pa.array(["yes", "no", "yes"][:n])), good
        ),
        "demo-deep-metadata.parquet": parquet(
            table, b'{"kind": "nav", "x": ' + b"[" * 2000 + b"]" * 2000 + b"}"
        ),
        "demo-5000-digit-metadata.parquet": parquet(
            table, b'{"kind": "nav", "rate": ' + b"7" * 5000 + b"}"
        ),
        "demo-null-poses.parquet": parquet(column("pose.x", pa.nulls(n, pa.float64())), good),
    }


def _recognizer_variants() -> dict[str, bytes]:
    out = {}
    header, arrays = recognizer_parts("rbf")
    arrays["support"] = arrays["support"].ravel()
    out["model-wrong-rank.model"] = recognizer_bytes(header, arrays)
    header, arrays = recognizer_parts()
    header["features"][1] = "telepathy"
    out["model-unknown-feature.model"] = recognizer_bytes(header, arrays)
    header, arrays = recognizer_parts()
    arrays["mean"] = np.array(["a", "b", "c"])
    out["model-string-mean.model"] = recognizer_bytes(header, arrays)
    header, arrays = recognizer_parts()
    arrays["mean"] = np.array([0.0, np.nan, 0.0])
    out["model-nan-mean.model"] = recognizer_bytes(header, arrays)
    header, arrays = recognizer_parts()
    arrays["scale"] = np.zeros(3)
    out["model-zero-scale.model"] = recognizer_bytes(header, arrays)
    header, arrays = recognizer_parts()
    deep = json.dumps(header).replace('"cv_score": null', '"cv_score": ' + "[" * 2000 + "]" * 2000)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, header=np.array(deep), **arrays)
    out["model-deep-header.model"] = buffer.getvalue()
    return out


def _object_variants(folder: Path) -> dict[str, bytes]:
    with np.load(write_object_model(folder)) as archive:
        members = {name: archive[name] for name in archive.files}

    def npz(changed: dict[str, np.ndarray]) -> bytes:
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **changed)
        return buffer.getvalue()

    points = members["points"].copy()
    points[0, 0] = np.nan
    claims = io.BytesIO()
    with zipfile.ZipFile(claims, "w", zipfile.ZIP_DEFLATED) as zipped:
        for name, array in members.items():
            raw = io.BytesIO()
            if name == "points":  # a header claiming 10^12 points, followed by 96 bytes
                header = {"descr": "<f4", "fortran_order": False, "shape": (10**12, 2)}
                np.lib.format.write_array_header_1_0(raw, header)
                raw.write(array.tobytes())
            else:
                np.save(raw, array)
            zipped.writestr(f"{name}.npy", raw.getvalue())
    deep = np.frombuffer(("[" * 2000 + "]" * 2000).encode(), dtype=np.uint8)
    return {
        "object-nan-points.model": npz({**members, "points": points}),
        "object-claims-10e12.model": claims.getvalue(),
        "object-deep-header.model": npz(
            {"header": deep, **{k: v for k, v in members.items() if k != "header"}}
        ),
    }


def _diagram_variants(folder: Path) -> dict[str, str]:
    good = write_diagram(folder).read_text()
    goal = '<CONDITION name="goal" value="1.0" />'
    assert goal in good and "<META>" in good
    start, end = good.index("<META>") + len("<META>"), good.index("</META>")
    declaration = good[: good.index("?>") + 2]
    return {
        "diagram-nan-switching.xml": good.replace(
            goal, '<CONDITION name="door_angle" value="nan" />'
        ),
        "diagram-negative-switching.xml": good.replace(
            goal, '<CONDITION name="contact_force" value="-9.0" />'
        ),
        "diagram-infinite-switching.xml": good.replace(
            goal, '<CONDITION name="duration" value="inf" />'
        ),
        "diagram-unknown-encoding.xml": good.replace(
            declaration, '<?xml version="1.0" encoding="klingon-8"?>'
        ),
        "diagram-meta-list.xml": good[:start] + "[1, 2, 3]" + good[end:],
    }


def _program_variants() -> dict[str, bytes]:
    return {
        "program-unknown-encoding.xml": b'<?xml version="1.0" encoding="klingon-8"?>\n<PROGRAM/>\n',
        "program-deep.xml": b"<PROGRAM>" + b"<A>" * 1000 + b"</A>" * 1000 + b"</PROGRAM>\n",
    }


def _map_variants(folder: Path) -> dict[str, bytes]:
    write_map(folder)
    pgm = (folder / "map.pgm").read_bytes()
    lines = ["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for prev, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    lines.append("image: *i")
    return {
        "map.pgm": pgm,
        "map-alias-bomb.yaml": ("\n".join(lines) + "\n").encode(),
        "map-huge-resolution.yaml": MAP_YAML.replace("0.05", "9" * 5000).encode(),
        "map-float-overflow.yaml": MAP_YAML.replace("0.05", "1.0e999").encode(),
        "map-deep.yaml": MAP_YAML.replace("map.pgm", "[" * 2000 + "]" * 2000).encode(),
        "map-30000x30000.pgm": b"P5\n30000 30000\n255\n" + bytes(64),
        "map-30000x30000.yaml": MAP_YAML.replace("map.pgm", "map-30000x30000.pgm").encode(),
    }


def _policy_variants(folder: Path) -> dict[str, bytes]:
    good = json.loads(write_policy(folder).read_text())
    deep = json.dumps({**good, "metadata": {"x": "HOLE"}}).replace(
        '"HOLE"', "[" * 3000 + "]" * 3000
    )
    digits = json.dumps(good).replace('"speed": 0.4', '"speed": ' + "9" * 5000)
    nan = json.loads(json.dumps(good))
    nan["default"]["weights"]["avoid"] = float("nan")
    long = json.loads(json.dumps(good))
    long["default"]["weights"]["x" * 3000] = 1.0
    return {
        "policy-deep.json": deep.encode(),
        "policy-5000-digits.json": digits.encode(),
        "policy-nan-weight.json": json.dumps(nan).encode(),
        "policy-long-name.json": json.dumps(long).encode(),
    }


def _view() -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.random.default_rng(0).integers(0, 255, (40, 50, 3), dtype=np.uint8)).save(
        buffer, format="PNG"
    )
    return buffer.getvalue()


def build() -> dict[str, bytes]:
    """Every corpus file's name and content."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        files: dict[str, bytes | str] = {
            **_map_variants(folder),
            **_policy_variants(folder),
            **_demo_variants(folder),
            **_recognizer_variants(),
            **_object_variants(folder),
            **_diagram_variants(folder),
            **_program_variants(),
            "view.png": _view(),
        }
    return {
        name: data if isinstance(data, bytes) else data.encode() for name, data in files.items()
    }


def main() -> None:
    OUT.mkdir(exist_ok=True)
    for old in OUT.iterdir():
        old.unlink()
    for name, data in sorted(build().items()):
        (OUT / name).write_bytes(data)
        print(f"{len(data):7d}  {name}")
    missing = sorted(set(CORPUS) - {p.name for p in OUT.iterdir()})
    assert not missing, missing


if __name__ == "__main__":
    main()
