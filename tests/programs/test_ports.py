"""Port types: subtyping, Any, literals and their text forms, unknown names."""

import numpy as np
import pytest

from repertoire.programs.ports import PORT_TYPES, Place, Port, PortError, PortType, Pose, accepts


def test_the_papers_types_are_declared():
    names = {t.name for t in PORT_TYPES}
    for name in (
        "Image",
        "HandImage",
        "Pose",
        "Place",
        "Trajectory",
        "ObjectModel",
        "ImageModel",
        "Bool",
        "Number",
        "Text",
        "Any",
    ):
        assert name in names


def test_a_hand_image_is_an_image_but_not_the_other_way():
    assert PORT_TYPES["HandImage"].is_a("Image")
    assert accepts("Image", "HandImage")
    assert not accepts("HandImage", "Image")
    assert not accepts("Pose", "Image")


def test_any_connects_both_ways():
    assert accepts("Any", "Pose") and accepts("Pose", "Any")


@pytest.mark.parametrize(
    "type_name, text, value",
    [
        ("Bool", "true", True),
        ("Bool", "false", False),
        ("Number", "0.25", 0.25),
        ("Text", "rice", "rice"),
        ("Place", "kitchen:2.0,1.5,0.5", Place(2.0, 1.5, 0.5, "kitchen")),
        ("Place", "2,1", Place(2.0, 1.0, 0.0)),
        ("Pose", "0.6,0,0.9", Pose((0.6, 0.0, 0.9))),
    ],
)
def test_literals_parse_and_round_trip(type_name, text, value):
    port_type = PORT_TYPES[type_name]
    parsed = port_type.parse(text)
    assert parsed == value
    assert port_type.parse(port_type.format(parsed)) == parsed


@pytest.mark.parametrize(
    "type_name, text",
    [("Bool", "maybe"), ("Number", "nan"), ("Place", "1"), ("Pose", "1,2,3,0,0,0,0")],
)
def test_bad_literals_say_what_a_good_one_looks_like(type_name, text):
    with pytest.raises(PortError, match=f"not a {type_name}"):
        PORT_TYPES[type_name].parse(text)


def test_images_have_no_literal_form():
    with pytest.raises(PortError, match="wire it"):
        PORT_TYPES["Image"].parse("x")
    assert PORT_TYPES["Image"].check(np.zeros((4, 4, 3), np.uint8))
    assert not PORT_TYPES["Image"].check(np.zeros((4, 4), np.uint8))


def test_unknown_type_names_get_a_suggestion():
    with pytest.raises(PortError, match="did you mean Image"):
        Port("x", "Imag")


def test_third_party_types_register_under_a_parent():
    registry = type(PORT_TYPES)()
    registry.register(PortType("Any", None, "anything"))
    registry.register(PortType("Scan", "Any", "a laser scan"))
    registry.register(PortType("FrontScan", "Scan", "the front laser"))
    assert registry.accepts("Scan", "FrontScan")
    with pytest.raises(PortError, match="unknown parent"):
        registry.register(PortType("X", "Nope", ""))


def test_the_type_table_is_what_the_editor_shows():
    rows = {row["name"]: row for row in PORT_TYPES.table()}
    assert rows["HandImage"]["parent"] == "Image"
    assert rows["Place"]["literal"] and not rows["Image"]["literal"]
