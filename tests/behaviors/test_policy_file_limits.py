"""Policy files that are not policies: one PolicyError each, never a traceback or a hang.

Issue 17, classes 5 (JSON nested deeper than Python recurses, integers over 4,300 digits),
11 (/dev/zero and FIFOs as the policy) and 13 (bad values reaching the robot unnoticed).
"""

import json
import os
import threading

import pytest

from repertoire.behaviors.policy import FusionPolicy, hand_tuned_policy
from repertoire.errors import PolicyError
from repertoire.validation import MAX_INT_DIGITS, MAX_JSON_DEPTH, MAX_SHOWN_CHARS


def _refused(path, *needles):
    with pytest.raises(PolicyError) as caught:
        FusionPolicy.load(path)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 500, message
    for needle in needles:
        assert needle in message, message
    return message


@pytest.fixture
def good(tmp_path):
    return json.loads(hand_tuned_policy().save(tmp_path / "good.json").read_text())


def _write(tmp_path, data, name="p.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def test_deeply_nested_arrays(tmp_path):
    path = _write(tmp_path, "[" * 100_000 + "]" * 100_000)
    _refused(path, "p.json", f"at most {MAX_JSON_DEPTH}")


def test_nesting_inside_metadata(tmp_path, good):
    text = json.dumps({**good, "metadata": {"x": 0}}).replace("0}", "[" * 5000 + "]" * 5000 + "}")
    _refused(_write(tmp_path, text), "nests")


def test_an_integer_of_5000_digits(tmp_path, good):
    text = json.dumps(good).replace('"speed": 0.4', '"speed": ' + "9" * 5000)
    message = _refused(_write(tmp_path, text), "5000 digits", f"at most {MAX_INT_DIGITS}")
    assert "999999999999" not in message


def test_a_nan_weight(tmp_path, good):
    good["default"]["weights"]["avoid"] = float("nan")
    _refused(_write(tmp_path, json.dumps(good)), "weight", "avoid", "finite")


def test_a_string_controller_setting_is_named(tmp_path, good):
    good["controller"]["speed"] = "fast" * 1000
    message = _refused(_write(tmp_path, good), "speed")
    assert "fast" * 20 not in message


def test_an_unknown_primitive_name_of_10k_characters_is_shortened(tmp_path, good):
    good["default"]["weights"]["x" * 10_000] = 1.0
    message = _refused(_write(tmp_path, good), "is not one of the policy's primitives")
    assert "x" * (MAX_SHOWN_CHARS + 1) not in message


def test_an_unknown_primitive_parameter(tmp_path, good):
    good["primitives"][0]["params"] = {"teleport_distance": 3.0}
    _refused(_write(tmp_path, good), "teleport_distance", "unknown parameter")


def test_not_utf8(tmp_path):
    path = tmp_path / "p.json"
    path.write_bytes(b'{"format": "\xff\xfe"}')
    _refused(path, "UTF-8")


def test_a_folder(tmp_path):
    message = _refused(tmp_path, "is a folder")
    assert "does not exist" not in message


def test_dev_zero_is_not_read():
    _refused("/dev/zero", "a device")


def test_a_fifo_does_not_hang(tmp_path):
    fifo = tmp_path / "p.json"
    os.mkfifo(fifo)
    done = []
    worker = threading.Thread(target=lambda: done.append(_refused(fifo, "FIFO")), daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a policy hung"


def test_a_policy_larger_than_the_limit(tmp_path, good, monkeypatch):
    from repertoire.behaviors import policy_file

    monkeypatch.setattr(policy_file, "MAX_POLICY_BYTES", 1000)
    _refused(_write(tmp_path, good), "larger than the limit")


@pytest.mark.parametrize("value", ["1e400", "-1e400", "NaN"])
def test_a_primitive_parameter_that_is_not_finite(tmp_path, good, value):
    """``"distance": 1e400`` parses as infinity: an avoid that is always on, silently."""
    entry = next(p for p in good["primitives"] if p.get("params"))
    key = next(iter(entry["params"]))
    entry["params"][key] = 12345.0
    text = json.dumps(good).replace("12345.0", value)
    _refused(_write(tmp_path, text), entry["name"], key, "finite")
