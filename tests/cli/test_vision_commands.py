"""``repertoire vision segment | learn-object | match`` as a user runs them, on image files.

The pictures are scikit-image photographs written as PNG to tmp_path by the vision tests'
scene builder: an object (astronaut or hubble_deep_field) pasted on a background (rocket or
retina) with camera noise and a lighting change, so the true object mask is known.
"""

import importlib.util
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location(
    "vision_scenes", Path(__file__).resolve().parents[1] / "vision" / "conftest.py"
)
_scenes = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_scenes)
make_scene = _scenes.make_scene

SIZE = (150, 120)


def write(path, rgb):
    assert cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return path


def relit(rgb, gain=0.85, offset=12.0):
    return np.clip(rgb * gain + offset, 0, 255).astype(np.uint8)


@pytest.fixture
def pair(tmp_path):
    """(background.png, scene.png, true mask) of the astronaut on the rocket background."""
    back, shot, truth = make_scene("rocket", "astronaut", size=SIZE)
    return write(tmp_path / "background.png", back), write(tmp_path / "scene.png", shot), truth


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


@pytest.mark.parametrize("bg, obj", [("rocket", "astronaut"), ("retina", "hubble_deep_field")])
def test_segment_writes_the_mask_and_prints_the_json(cli, tmp_path, bg, obj):
    back, shot, truth = make_scene(bg, obj, size=SIZE)
    write(tmp_path / "b.png", back)
    write(tmp_path / "s.png", shot)
    args = ["b.png", "s.png", "--out", "mask.png", "--json", "--curve", "curve.csv"]
    result = cli("vision", "segment", *args)
    assert result.code == 0, result.err
    summary = json.loads(result.out)
    assert list(summary) == ["threshold", "pixels", "bbox", "score"]
    assert type(summary["threshold"]) is int and type(summary["pixels"]) is int
    assert len(summary["bbox"]) == 4 and all(type(v) is int for v in summary["bbox"])
    assert type(summary["score"]) is float
    mask = cv2.imread(str(tmp_path / "mask.png"), cv2.IMREAD_UNCHANGED)
    assert mask.shape == (240, 320) and mask.dtype == np.uint8
    assert set(np.unique(mask)) == {0, 255}
    assert iou(mask == 255, truth) >= 0.9  # measured 0.99
    assert summary["pixels"] == (mask == 255).sum()
    rows, cols = np.nonzero(mask)
    assert summary["bbox"] == [cols.min(), rows.min(), cols.max() + 1, rows.max() + 1]
    lines = (tmp_path / "curve.csv").read_text().splitlines()
    assert lines[0] == "theta,score" and len(lines) == 151
    curve = {int(t): float(s) for t, s in (line.split(",") for line in lines[1:])}
    assert min(curve.values()) == pytest.approx(curve[summary["threshold"]])
    assert curve[summary["threshold"]] == pytest.approx(summary["score"], rel=1e-9)


def test_segment_without_json_prints_one_line(cli, pair, tmp_path):
    back, shot, _ = pair
    result = cli("vision", "segment", back, shot, "--out", tmp_path / "m.png", "--penalty", "0.2")
    assert result.code == 0, result.err
    assert len(result.out.strip().splitlines()) == 1 and "threshold" in result.out
    assert "m.png" in result.out and (tmp_path / "m.png").exists()


def test_learn_object_then_match_new_views_and_other_photos(cli, pair, tmp_path):
    back, shot, _ = pair
    result = cli("vision", "learn-object", back, shot, "--out", "astronaut.model", "--json")
    assert result.code == 0, result.err
    learned = json.loads(result.out)
    assert learned["keypoints"] >= 10 and learned["pixels"] > 1000  # measured 118, 13976
    assert type(learned["threshold"]) is int
    assert (tmp_path / "astronaut.model").is_file()

    views = {
        "moved.png": make_scene("rocket", "astronaut", size=SIZE, at=(190, 125), angle=12, seed=4),
        "relit.png": make_scene(
            "retina", "astronaut", size=SIZE, at=(120, 100), angle=-8, scale=0.9, seed=6
        ),
    }
    for name, (_, view, _) in views.items():
        write(tmp_path / name, relit(view) if name == "relit.png" else view)
        result = cli("vision", "match", "astronaut.model", name, "--json")
        assert result.code == 0, result.err
        found = json.loads(result.out)
        assert list(found) == ["match", "inliers", "similarity"]
        assert found["match"] is True, name
        assert found["inliers"] >= 12  # measured 69 moved, 51 relit
        assert 0.5 < found["similarity"] <= 1.0  # measured 0.97 moved, 0.70 relit

    _, other, _ = make_scene("rocket", "hubble_deep_field", size=SIZE, seed=5)
    write(tmp_path / "other.png", other)
    coffee = cv2.resize(_scenes.data.coffee(), (320, 240), interpolation=cv2.INTER_AREA)
    write(tmp_path / "coffee.png", coffee)
    for name in ("other.png", "coffee.png"):
        result = cli("vision", "match", "astronaut.model", name, "--json")
        assert result.code == 0, result.err  # a non-match is an answer
        found = json.loads(result.out)
        assert found["match"] is False and found["inliers"] < 12, name
        assert type(found["similarity"]) is float and found["similarity"] < 0.5  # 0.24, 0.27

    result = cli("vision", "match", "astronaut.model", "coffee.png", "--min-inliers", "4")
    assert result.code == 0 and len(result.out.strip().splitlines()) == 1
    assert "inliers" in result.out and "similarity" in result.out


def test_learn_object_without_json_prints_a_summary(cli, pair, tmp_path):
    back, shot, _ = pair
    result = cli("vision", "learn-object", back, shot, "--out", tmp_path / "o.model")
    assert result.code == 0, result.err
    line = result.out.strip()
    assert "\n" not in line and "threshold" in line and "keypoints" in line and "pixels" in line


def _clean_failure(result, needle, out=None):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert "Traceback" not in result.err
    assert needle in lines[0], lines[0]
    assert result.out == ""
    if out is not None:
        assert not out.exists()
        assert not out.parent.exists() or not list(out.parent.glob(f".{out.name}*"))


@pytest.fixture
def files(pair, tmp_path):
    """Good and bad inputs side by side in tmp_path."""
    _, shot, _ = pair
    (tmp_path / "text.png").write_text("not a picture\n")
    png = (tmp_path / "scene.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(png[: len(png) // 3])
    small = cv2.imread(str(shot))[:200, :300]
    cv2.imwrite(str(tmp_path / "small.png"), small)
    (tmp_path / "fake.model").write_bytes(png)
    return tmp_path


B, S = "background.png", "scene.png"
BAD = [
    (("segment", "text.png", S, "--out", "m.png"), "not an image", "m.png"),
    (("segment", B, "cut.png", "--out", "m.png"), "not an image", "m.png"),
    (("segment", B, "gone.png", "--out", "m.png"), "does not exist", "m.png"),
    (("segment", B, "small.png", "--out", "m.png"), "300x200", "m.png"),
    (("segment", B, S, "--out", "no/m.png"), "does not exist", "no/m.png"),
    (("segment", B, S, "--out", "m.jpg"), ".png file", "m.jpg"),
    (("segment", B, S, "--out", "m.png", "--curve", "c.txt"), ".csv", "m.png"),
    (("segment", B, B, "--out", "m.png"), "empty segmentation", "m.png"),
    (("segment", B, S, "--out", "m.png", "--penalty", "-1"), "--penalty", "m.png"),
    (("learn-object", B, S, "--out", "o.npz"), ".model file", "o.npz"),
    (("learn-object", B, "small.png", "--out", "o.model"), "same size", "o.model"),
    (("learn-object", "text.png", S, "--out", "o.model"), "not an image", "o.model"),
    (("learn-object", B, S, "--out", "x/o.model"), "x does not exist", "x/o.model"),
    (("learn-object", B, S), "--out", None),
    (("match", "fake.model", S), "not an object model", None),
    (("match", "cup.model", S), "no object model at cup.model", None),
    (("match", S, S, "--json"), "not an object model", None),
]


@pytest.mark.parametrize("args, needle, out", BAD, ids=lambda v: v if isinstance(v, str) else None)
def test_bad_input_is_one_line_and_exit_2(cli, files, args, needle, out):
    _clean_failure(cli("vision", *args), needle, None if out is None else files / out)


def test_match_refuses_a_bad_image_and_bad_options(cli, pair, tmp_path):
    back, shot, _ = pair
    assert cli("vision", "learn-object", back, shot, "--out", "o.model").code == 0
    (tmp_path / "text.png").write_text("not a picture\n")
    _clean_failure(cli("vision", "match", "o.model", "text.png"), "not an image")
    _clean_failure(cli("vision", "match", "o.model", shot, "--ratio", "1.5"), "--ratio")
    _clean_failure(cli("vision", "match", "o.model", shot, "--min-inliers", "2"), "--min-inliers")
    data = (tmp_path / "o.model").read_bytes()
    (tmp_path / "cut.model").write_bytes(data[: len(data) // 2])
    _clean_failure(cli("vision", "match", "cut.model", shot), "truncated or corrupt")
