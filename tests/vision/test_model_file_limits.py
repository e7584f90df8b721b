"""Object model files built to hurt: zip bombs, arrays claiming 10^12 values, NaN keypoints,
headers nested too deep, FIFOs. Each is one ModelError (issue 17, classes 5, 10 and 11)."""

import io
import json
import os
import threading
import zipfile

import numpy as np
import pytest

from repertoire.errors import ModelError
from repertoire.validation import MAX_JSON_DEPTH
from repertoire.vision.features import ObjectModel
from repertoire.vision.model_file import FORMAT, VERSION, load_model, model_bytes


def _good_members():
    rng = np.random.default_rng(0)
    model = ObjectModel(
        rng.uniform(0, 40, (12, 2)).astype(np.float32),
        rng.uniform(0, 1, (12, 128)).astype(np.float32),
    )
    with np.load(io.BytesIO(model_bytes(model))) as archive:
        return {name: archive[name] for name in archive.files}


def _archive(members, header=None):
    if header is not None:
        members = {"header": np.frombuffer(header.encode(), dtype=np.uint8), **members}
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **members)
    return buffer.getvalue()


def _refused(tmp_path, data, *needles):
    path = tmp_path / "m.model"
    path.write_bytes(data)
    with pytest.raises(ModelError) as caught:
        load_model(path)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 500, message
    for needle in needles:
        assert needle in message, message


def test_the_good_archive_loads(tmp_path):
    path = tmp_path / "m.model"
    path.write_bytes(_archive(_good_members()))
    assert len(load_model(path)) == 12


def test_a_header_nested_too_deep(tmp_path):
    members = _good_members()
    del members["header"]
    _refused(tmp_path, _archive(members, "[" * 100_000 + "]" * 100_000), "not an object model")


def test_a_header_with_a_5000_digit_integer(tmp_path):
    members = _good_members()
    del members["header"]
    header = f'{{"format": "{FORMAT}", "version": {"1" * 5000}}}'
    _refused(tmp_path, _archive(members, header), "not an object model")


def test_a_member_whose_npy_header_claims_10_to_the_12_values(tmp_path):
    members = _good_members()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zipped:
        for name, array in members.items():
            out = io.BytesIO()
            if name == "points":  # the header claims 10^12 points; 96 bytes follow
                header = {"descr": "<f4", "fortran_order": False, "shape": (10**12, 2)}
                np.lib.format.write_array_header_1_0(out, header)
                out.write(array.tobytes())
            else:
                np.save(out, array)
            zipped.writestr(f"{name}.npy", out.getvalue())
    _refused(tmp_path, buffer.getvalue(), "claims", "values")


def test_a_zip_that_unpacks_to_more_than_the_limit(tmp_path):
    members = _good_members()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as zipped:
        for name, array in members.items():
            out = io.BytesIO()
            np.save(out, array)
            zipped.writestr(f"{name}.npy", out.getvalue())
        zipped.writestr("padding.txt", b"\0" * 3_000_000)
    data = buffer.getvalue()
    from repertoire import validation

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(validation, "MAX_UNPACKED_BYTES", 1_000_000)
        from repertoire.vision import model_file

        patch.setattr(model_file, "MAX_UNPACKED_BYTES", 1_000_000)
        _refused(tmp_path, data, "unpacks to", "limit")


@pytest.mark.parametrize("name", ["points", "descriptors"])
def test_nan_keypoints(tmp_path, name):
    members = _good_members()
    members[name] = members[name].copy()
    members[name][0, 0] = np.nan
    _refused(tmp_path, _archive(members), name, "NaN")


def test_points_of_the_wrong_rank(tmp_path):
    members = _good_members()
    members["points"] = members["points"].ravel()
    _refused(tmp_path, _archive(members), "points", "expected")


def test_a_long_version_is_shortened(tmp_path):
    members = _good_members()
    del members["header"]
    header = json.dumps({"format": FORMAT, "version": "v" * 10_000})
    _refused(tmp_path, _archive(members, header), "version")
    assert VERSION == 1


def test_a_folder(tmp_path):
    with pytest.raises(ModelError, match="is a folder"):
        load_model(tmp_path)


def test_dev_zero():
    with pytest.raises(ModelError, match="a device"):
        load_model("/dev/zero")


def test_a_fifo_does_not_hang(tmp_path):
    fifo = tmp_path / "m.model"
    os.mkfifo(fifo)
    done = []

    def load():
        with pytest.raises(ModelError, match="FIFO"):
            load_model(fifo)
        done.append(True)

    worker = threading.Thread(target=load, daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as an object model hung"
    assert MAX_JSON_DEPTH > 0
