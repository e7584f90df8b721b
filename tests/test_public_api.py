"""The top-level public API: every name resolves, ``import repertoire`` imports nothing heavy."""

import subprocess
import sys

import pytest

import repertoire


def test_every_public_name_resolves():
    for name in repertoire.__all__:
        assert getattr(repertoire, name) is not None, name


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'record_navigation'"):
        repertoire.record_navigation  # noqa: B018


def test_import_is_lazy():
    """``import repertoire`` must not pull in NumPy, scikit-learn, MuJoCo or numba."""
    code = (
        "import sys, repertoire; heavy = [m for m in ('numpy', 'sklearn', 'mujoco', "
        "'numba', 'pyarrow', 'matplotlib') if m in sys.modules]; print(','.join(heavy))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out == ""


def test_api_functions_document_a_runnable_example():
    from repertoire import api

    for name in (
        "load_world",
        "record_nav",
        "run_policy",
        "learn_fusion",
        "record_manip",
        "learn_recognizer",
        "recognize",
        "execute_diagram",
    ):
        assert ">>> " in (getattr(api, name).__doc__ or ""), name
