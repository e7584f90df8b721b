"""The Program page's endpoints: graph <-> XML through the engine, the batch wire rule, a
database's behaviors and goals, the workspace's program files, and plans."""

import shutil
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from repertoire.programs.actions import Training
from repertoire.programs.database import BehaviorDatabase, Program
from repertoire.web.app import create_app

ROOT = Path(__file__).parents[2]
LIBRARY = ROOT / "src/repertoire/programs/library/manipulation.xml"
KITCHEN = ROOT / "examples/programs/kitchen.xml"


@pytest.fixture
def lab(tmp_path):
    lab = tmp_path / "lab"
    lab.mkdir()
    shutil.copy(LIBRARY, lab / "manipulation.xml")
    shutil.copy(KITCHEN, lab / "kitchen.xml")
    return lab


@pytest.fixture
def client(lab):
    return TestClient(create_app(lab))


def sort_program() -> Program:
    """Fig. 2's sort behavior as a program, with a trained node, a literal and a start state."""
    body = BehaviorDatabase.read(LIBRARY).get("SORT").body
    from repertoire.programs.strips import parse_atoms

    return Program(
        "sort",
        body,
        {"recognise": Training("demos/tea.model", "ab" * 32, {"threshold": "12"})},
        tuple(parse_atoms("(at table)")),
        "sort what is in front of the robot",
    )


def request_body(graph: dict) -> dict:
    """The graph answer as the page sends it back (its ``toBody``): inputs as wires and values."""
    nodes = []
    for n in graph["nodes"]:
        given = [
            {"port": w["target"].rsplit(".", 1)[1], "source": w["source"]}
            for w in graph["wires"]
            if w["target"].rsplit(".", 1)[0] == n["id"]
        ]
        given += [{"port": k, "value": v} for k, v in n["values"].items()]
        nodes.append(
            {
                **{k: n[k] for k in ("id", "primitive", "behavior", "control", "args", "retries")},
                "inputs": given,
            }
        )
    return {**graph, "nodes": nodes}


def test_a_program_becomes_the_editors_graph_and_comes_back_byte_for_byte(client):
    xml = sort_program().to_xml()
    graph = client.post(
        "/api/program/graph", json={"program": xml, "database": "manipulation.xml"}
    ).json()
    nodes = {n["id"]: n for n in graph["nodes"]}
    assert list(nodes) == ["open", "ready", "look", "capture", "recognise", "if", "left", "right"]
    assert graph["start"] == "open" and graph["state"] == "(at table)"
    assert {"source": "if", "target": "left", "when": "true"} in graph["edges"]
    assert graph["wires"] == [
        {"source": "capture.image", "target": "recognise.image"},
        {"source": "recognise.found", "target": "if.condition"},
    ]
    # ports come from the registry, the nested behavior's from its body, the branch's Bool
    assert [p["type"] for p in nodes["recognise"]["inputs"]] == ["Image", "ObjectModel"]
    assert [p["name"] for p in nodes["left"]["outputs"]] == ["released"]
    assert nodes["if"]["inputs"][0]["type"] == "Bool"
    # trainable primitives say whether this program trained them
    assert nodes["recognise"]["trainable"] and nodes["recognise"]["trained"]
    assert nodes["ready"]["trainable"] and not nodes["ready"]["trained"]
    assert not nodes["open"]["trainable"]

    again = client.post("/api/program/xml", json=request_body(graph)).json()["xml"]
    assert again == xml


def test_an_edited_graph_is_saved_as_a_program_the_cli_checks(client, lab):
    graph = {
        "name": "look",
        "nodes": [
            {"id": "shot", "primitive": "CAPTURE_IMAGE"},
            {
                "id": "rec",
                "primitive": "OBJECT_RECOGNITION",
                "inputs": [{"port": "image", "source": "shot.image"}],
            },
            {
                "id": "arm",
                "primitive": "MOVE_ARM",
                "inputs": [{"port": "relative", "value": "true"}],
            },
        ],
        "edges": [{"source": "shot", "target": "rec"}, {"source": "rec", "target": "arm"}],
    }
    xml = client.post("/api/program/xml", json=graph).json()["xml"]
    (lab / "look.xml").write_text(xml)
    from repertoire.program_api import check_program, load_program

    program = load_program(lab / "look.xml")
    assert program.body.start == "shot"
    assert program.body.nodes["arm"].inputs["relative"].value == "true"
    assert check_program(program, BehaviorDatabase()) == []
    checked = client.post("/api/program/check", json={"graph": graph}).json()
    assert checked == {"ok": True, "problems": []}


def test_one_dragged_source_gets_every_inputs_verdict_from_the_engine(client):
    graph = client.post(
        "/api/program/graph",
        json={"program": sort_program().to_xml(), "database": "manipulation.xml"},
    ).json()
    answer = client.post(
        "/api/program/wires",
        json={
            "graph": request_body(graph),
            "source": "capture.image",
            "targets": ["recognise.image", "if.condition", "ready.relative", "open.image"],
            "database": "manipulation.xml",
        },
    ).json()["targets"]
    assert answer["recognise.image"] == {"fits": True, "reason": None}
    assert answer["if.condition"]["reason"] == (
        "type mismatch: if.condition is a Bool but capture.image is a Image"
    )
    # an input before the source runs cannot take its value, whatever its type
    assert "does not run before ready" in answer["ready.relative"]["reason"]
    assert "has no input 'image'" in answer["open.image"]["reason"]


def test_a_database_lists_its_behaviors_controls_and_goals(client):
    lib = client.get("/api/program/behaviors", params={"database": "kitchen.xml"}).json()
    names = [b["name"] for b in lib["behaviors"]]
    assert "GO_TO_KITCHEN" in names and "POUR_MILK" in names
    go = next(b for b in lib["behaviors"] if b["name"] == "GO_TO_KITCHEN")
    assert go["outputs"][0]["type"] == "Place" and go["effect"] == [
        "(not (at ?from))",
        "(at kitchen)",
    ]
    assert go["body"]["nodes"][0]["primitive"] == "MOVE_TO"
    assert lib["controls"][0]["name"] == "branch"
    assert lib["goals"] == ["(at kitchen)", "(at store)", "(holding milk)", "(poured)"]
    assert client.get("/api/program/behaviors").json()["behaviors"] == []


def test_the_workspace_programs_and_databases_are_told_apart(client, lab):
    (lab / "progs").mkdir()
    (lab / "progs/sort.xml").write_text(sort_program().to_xml())
    (lab / "notes.xml").write_text("<NOTES/>")
    (lab / "broken.xml").write_text("<PROGRAM")
    assert client.get("/api/program/files").json() == {
        "programs": ["progs/sort.xml"],
        "databases": ["kitchen.xml", "manipulation.xml"],
    }


def test_a_plan_for_a_goal_comes_with_its_graph(client):
    answer = client.post(
        "/api/plan", json={"database": "kitchen.xml", "goal": "(poured)", "state": "(at office)"}
    ).json()
    assert answer["plan"] == [["GO_TO_KITCHEN", "office"], ["FETCH_MILK_IN_KITCHEN"], ["POUR_MILK"]]
    assert answer["valid"]
    nodes = answer["graph"]["nodes"]
    assert [n["id"] for n in nodes] == ["1-GO_TO_KITCHEN", "2-FETCH_MILK_IN_KITCHEN", "3-POUR_MILK"]
    assert nodes[0]["args"] == ["office"]


def test_bad_requests_get_one_line_reasons(client):
    unreachable = client.post(
        "/api/plan", json={"database": "kitchen.xml", "goal": "(holding rice)"}
    )
    assert unreachable.status_code == 400 and "\n" not in unreachable.json()["detail"]
    assert (
        client.post("/api/plan", json={"database": "none.xml", "goal": "(poured)"}).status_code
        == 404
    )
    outside = client.get("/api/program/behaviors", params={"database": "../kitchen.xml"})
    assert outside.status_code == 403
    assert client.post("/api/program/xml", json={"nodes": []}).status_code == 400
    twice = {"nodes": [{"id": "a", "primitive": "WAIT"}, {"id": "a", "primitive": "WAIT"}]}
    assert "used twice" in client.post("/api/program/xml", json=twice).json()["detail"]
    bad_state = {"nodes": [{"id": "a", "primitive": "WAIT"}], "state": "(at"}
    assert client.post("/api/program/xml", json=bad_state).status_code == 400
    assert client.post("/api/program/wires", json={"source": "a.b"}).status_code == 422
    assert client.post("/api/program/graph", json={"program": "<BEHAVIORS/>"}).status_code == 400
    huge = {"nodes": [{"id": "a" * 300, "primitive": "WAIT"}]}
    assert client.post("/api/program/xml", json=huge).status_code == 422
