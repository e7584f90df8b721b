"""`repertoire experiment sort` through the command line, with a user's own photographs."""

import json

import numpy as np
import pytest


def _photo(path, name):
    import cv2
    from skimage import data

    image = getattr(data, name)()
    if image.ndim == 2:
        image = np.stack([image] * 3, axis=-1)
    assert cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    return path


def test_sort_with_the_users_photographs_prints_one_json_line(cli, tmp_path):
    first = _photo(tmp_path / "mine.png", "astronaut")
    second = _photo(tmp_path / "other.jpg", "rocket")
    result = cli(
        "experiment", "sort", "--runs", "1", "--seed", "3", "--json", "--out", "out",
        "--object", f"tea={first}", "--object", f"beans={second}",
    )  # fmt: skip
    if result.code and "OpenGL" in result.err:
        pytest.skip(result.err)
    assert result.code == 0, result.err
    summary = json.loads(result.out.strip().splitlines()[-1])
    assert summary["objects"] == ["tea", "beans"]
    assert {"runs", "sorted", "recognised", "taught_pauses", "precise", "rough"} <= set(summary)
    assert summary["runs"] == 1 and summary["taught_pauses"] == 11
    assert (tmp_path / "out" / "report.html").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--object", "rice=coffee"], "two objects or more"),
        (["--object", "rice=no-such.png", "--object", "b=coffee"], "no bundled photo"),
        (["--object", "Rice!=coffee", "--object", "b=coffee"], "name"),
        (["--runs", "0"], "runs must be at least 1"),
        (["--seed", "0,1"], "one seed"),
        (["--fixture", "door"], "no parameter 'fixture'"),
    ],
)
def test_bad_input_is_one_line_and_leaves_nothing(cli, tmp_path, args, message):
    result = cli("experiment", "sort", "--out", "out", *args)
    assert result.code == 2
    assert len(result.err.strip().splitlines()) == 1 and message in result.err
    assert not (tmp_path / "out").exists()
