"""Demonstration schemas as data: names, groups, families, validation and the generated doc."""

from pathlib import Path

import pyarrow as pa
import pytest

from repertoire.demonstration.columns import MANIP, NAV, SCHEMAS, find_column, schema_for
from repertoire.demonstration.format_doc import REGENERATE, markdown
from repertoire.errors import DemonstrationError

DOC = Path(__file__).resolve().parents[2] / "docs" / "demonstration-format.md"


def test_the_committed_doc_is_the_rendered_schema():
    assert DOC.read_text(encoding="utf-8") == markdown(), (
        f"docs/demonstration-format.md is out of date with demonstration/columns.py; "
        f"regenerate it with `{REGENERATE}`"
    )


def test_every_column_is_documented_with_its_type_and_unit():
    text = markdown()
    for schema in SCHEMAS.values():
        for group in schema.template_groups():
            for column in group.columns:
                name = column.name.replace("{primitive}", "<primitive>")
                assert f"`{name}`" in text, name
                assert column.meaning, name
    assert "| `wrench.tx`, `wrench.ty`, `wrench.tz` | float64 | N m |" in text


def test_manip_columns_are_todays_in_order_and_types():
    names = MANIP.names()
    assert len(names) == 41 and names[:4] == ["t", "ee.x", "ee.y", "ee.z"]
    assert names[-5:] == ["grasped", "label", "door.angle", "handle.angle", "window.wiped"]
    floats = [c.name for c in MANIP.columns() if c.dtype == pa.float64()]
    assert len(floats) == 39
    assert MANIP.column("grasped").dtype == pa.string() and MANIP.column("grasped").nullable


def test_names_filter_by_group_unit_and_prefix():
    assert MANIP.names(unit="N") == ["wrench.fx", "wrench.fy", "wrench.fz"]
    assert MANIP.names(group="cmd", unit="rad/s") == ["cmd.wx", "cmd.wy", "cmd.wz"]
    assert MANIP.names(group="ee.orientation") == ["ee.qw", "ee.qx", "ee.qy", "ee.qz"]
    assert MANIP.names(prefix="joint.") == [f"joint.{k}" for k in range(6)]
    with pytest.raises(KeyError, match=r"no group 'ee\.pos'"):
        MANIP.names(group="ee.pos")


def test_a_family_expands_member_by_member():
    bound = NAV.bind(primitive=["avoid", "wall-attract-left"])
    assert bound.names(group="vote") == [
        "vote.avoid.x",
        "vote.avoid.y",
        "vote.wall-attract-left.x",
        "vote.wall-attract-left.y",
    ]
    assert bound.names()[8:14] == [
        "vote.avoid.x",
        "vote.avoid.y",
        "active.avoid",
        "vote.wall-attract-left.x",
        "vote.wall-attract-left.y",
        "active.wall-attract-left",
    ]
    assert "vote.avoid.x" not in NAV.names()  # unbound: no family columns
    assert NAV.find("active.sonar-avoid").dtype == pa.bool_()
    assert find_column("vote.wander.y").unit == "1" and find_column("nope") is None


def test_group_values_fill_a_row_by_name_and_check_the_length():
    group = MANIP.group("ee.position")
    assert group.values([1.0, 2.0, 3.0]) == {"ee.x": 1.0, "ee.y": 2.0, "ee.z": 3.0}
    with pytest.raises(ValueError, match=r"ee\.position has 3 columns"):
        group.values([1.0, 2.0])


def test_schema_for_binds_the_primitives_of_the_metadata_or_the_table():
    meta = {"kind": "nav", "primitives": [{"name": "avoid", "params": {}}]}
    assert schema_for(meta).names(group="active") == ["active.avoid"]
    seen = schema_for({"kind": "nav"}, ["t", "vote.attract.x", "vote.attract.y"])
    assert seen.names(group="vote") == ["vote.attract.x", "vote.attract.y"]
    assert schema_for({}) is None and schema_for({"kind": "manip"}).names() == MANIP.names()


def test_check_names_the_missing_column_of_a_manip_file():
    fields = [
        pa.field(n, c.dtype) for n, c in ((c.name, c) for c in MANIP.columns()) if n != "wrench.fz"
    ]
    with pytest.raises(DemonstrationError, match=r"'wrench\.fz'.*re-record") as err:
        MANIP.check(pa.schema(fields), "door.parquet")
    assert str(err.value).startswith("door.parquet: ")


def test_the_module_prints_the_doc(capsys, tmp_path):
    from repertoire.demonstration.format_doc import main

    assert main([]) == 0 and capsys.readouterr().out == markdown()
    assert main(["--out", str(tmp_path / "f.md")]) == 0
    assert (tmp_path / "f.md").read_text(encoding="utf-8") == markdown()
