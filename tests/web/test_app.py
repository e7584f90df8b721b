"""The studio's HTTP API: the palette, the engine's wire rule, checks, and the workspace's files."""

import os
import re

import pytest
from fastapi.testclient import TestClient

from repertoire.programs.registry import primitives
from repertoire.web import workspace as workspace_module
from repertoire.web.app import create_app

PROGRAM = """<?xml version="1.0" encoding="UTF-8"?>
<PROGRAM name="look" version="1">
  <BODY start="shot">
    <NODE id="shot" primitive="CAPTURE_HAND_IMAGE"/>
    <NODE id="same" primitive="IMAGE_SIMILARITY"/>
    <NODE id="arm" primitive="MOVE_ARM"/>
    <NEXT from="shot" to="same"/>
    <NEXT from="same" to="arm"/>
  </BODY>
</PROGRAM>
"""


@pytest.fixture
def client(tmp_path):
    return TestClient(create_app(tmp_path / "lab"))


def test_the_palette_is_the_registry_and_the_legend_the_port_types(client):
    body = client.get("/api/palette").json()
    assert [p["name"] for p in body["primitives"]] == sorted(primitives())
    servo = next(p for p in body["primitives"] if p["name"] == "VISUAL_SERVO")
    assert servo["trainable"] and servo["demonstration"]["kind"] == "show-view"
    hand = next(t for t in body["types"] if t["name"] == "HandImage")
    assert hand["parent"] == "Image" and hand["doc"]


def test_a_hand_image_fits_an_image_input_and_not_a_bool_one_with_the_engines_reason(client):
    fits = client.post(
        "/api/wire", json={"program": PROGRAM, "source": "shot.image", "target": "same.image"}
    ).json()
    assert fits == {"fits": True, "reason": None}
    refused = client.post(
        "/api/wire", json={"program": PROGRAM, "source": "shot.image", "target": "arm.relative"}
    ).json()
    assert not refused["fits"]
    assert "HandImage" in refused["reason"] and "Bool" in refused["reason"]


def test_check_names_each_problem_by_node(client):
    body = client.post("/api/check", json={"program": PROGRAM}).json()
    assert not body["ok"]
    assert any("same" in p["where"] and "image" in p["message"] for p in body["problems"])
    wired = PROGRAM.replace(
        '<NODE id="same" primitive="IMAGE_SIMILARITY"/>',
        '<NODE id="same" primitive="IMAGE_SIMILARITY"><WIRE port="image" from="shot.image"/>'
        "</NODE>",
    )
    assert client.post("/api/check", json={"program": wired}).json() == {"ok": True, "problems": []}


def test_a_malformed_program_or_body_is_refused_with_a_reason(client):
    bad = client.post("/api/check", json={"program": "<PROGRAM"})
    assert bad.status_code == 400 and "line" in bad.json()["detail"]
    unknown = client.post("/api/check", json={"program": PROGRAM.replace("MOVE_ARM", "MOVE_ARMS")})
    assert not unknown.json()["ok"]  # a problem of the program, not of the request
    assert any("did you mean MOVE_ARM" in p["message"] for p in unknown.json()["problems"])
    assert client.post("/api/wire", json={"program": PROGRAM}).status_code == 422
    missing_db = client.post("/api/check", json={"program": PROGRAM, "database": "db.xml"})
    assert missing_db.status_code == 404


def test_files_round_trip_inside_the_workspace(client):
    assert client.put("/api/files/programs/look.xml", content=PROGRAM.encode()).status_code == 200
    assert client.get("/api/files/programs/look.xml").content == PROGRAM.encode()
    assert client.get("/api/files").json() == {"files": ["programs/look.xml"]}
    assert client.get("/api/files/programs/none.xml").status_code == 404


@pytest.mark.parametrize(
    "name", ["../outside.txt", "programs/../../outside.txt", "%2Fetc%2Fpasswd"]
)
def test_names_outside_the_workspace_are_forbidden(client, tmp_path, name):
    assert client.put(f"/api/files/{name}", content=b"x").status_code in (403, 404)
    assert client.get(f"/api/files/{name}").status_code in (403, 404)
    assert not (tmp_path / "outside.txt").exists()


def test_a_symlink_out_of_the_workspace_is_forbidden(client, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("not yours")
    os.symlink(secret, tmp_path / "lab" / "link.txt")
    assert client.get("/api/files/link.txt").status_code == 403
    assert client.put("/api/files/link.txt", content=b"x").status_code == 403
    assert secret.read_text() == "not yours"


def test_an_upload_over_the_limit_is_refused_and_writes_nothing(client, tmp_path, monkeypatch):
    monkeypatch.setattr("repertoire.web.app.MAX_UPLOAD", 1000)
    monkeypatch.setattr(workspace_module, "MAX_UPLOAD", 1000)
    reply = client.put("/api/files/big.bin", content=b"0" * 5000)
    assert reply.status_code == 413 and "limit" in reply.json()["detail"]
    assert not (tmp_path / "lab" / "big.bin").exists()


def test_the_studio_page_and_its_scripts_are_served_from_the_committed_bundle(client):
    from repertoire.web.app import STATIC

    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert '<div id="root">' in page.text
    scripts = re.findall(r'(?:src|href)="(/assets/[^"]+)"', page.text)
    assert scripts, "the page names its scripts and styles"
    for script in scripts:
        asset = client.get(script)
        assert asset.status_code == 200
        assert asset.content == (STATIC / script.lstrip("/")).read_bytes()


def test_without_a_built_bundle_the_page_says_how_to_build_it(tmp_path, monkeypatch):
    monkeypatch.setenv("REPERTOIRE_STUDIO_STATIC", str(tmp_path / "nothing-built"))
    page = TestClient(create_app(tmp_path / "lab")).get("/")
    assert page.status_code == 404
    assert "npm ci && npm run build" in page.text


def test_a_restarted_server_keeps_the_workspace(tmp_path):
    first = TestClient(create_app(tmp_path / "lab"))
    for name, data in {
        "demos/left.parquet": b"PAR1...",
        "policies/left.json": b"{}",
        "programs/sort.xml": PROGRAM.encode(),
    }.items():
        assert first.put(f"/api/files/{name}", content=data).status_code == 200
    del first
    again = TestClient(create_app(tmp_path / "lab"))
    assert set(again.get("/api/files").json()["files"]) >= {
        "demos/left.parquet",
        "policies/left.json",
        "programs/sort.xml",
    }
    assert again.get("/api/files/programs/sort.xml").text == PROGRAM
