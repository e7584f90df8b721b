"""Saved runs and program XML built to hurt: one RunError or XmlError each, never a traceback.

Issue 17, classes 5 (a saved run's JSON nested too deep or holding a 5,000-digit integer),
9 (an unknown XML encoding declaration) and 11 (folders, FIFOs and devices as inputs).
"""

import os
import threading

import pytest

from repertoire import program_api
from repertoire.programs.checkpoint import restore_run
from repertoire.programs.instances import RunError
from repertoire.programs.xml_io import MAX_DEPTH, XmlError, parse_xml, read_xml
from repertoire.validation import MAX_INT_DIGITS, MAX_JSON_DEPTH


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[" * 100_000 + "]" * 100_000, f"at most {MAX_JSON_DEPTH}"),
        ('{"seed": ' + "9" * 5000 + "}", f"at most {MAX_INT_DIGITS}"),
        ("{not json", "not valid JSON"),
    ],
)
def test_a_damaged_saved_run(tmp_path, text, needle):
    saved = tmp_path / "p.run.json"
    saved.write_text(text)
    for read in (
        program_api._saved,
        lambda path: program_api._restore(None, None, None, path, None, False),
    ):
        with pytest.raises(RunError) as caught:
            read(saved)
        message = str(caught.value)
        assert needle in message and "--restart" in message and "\n" not in message
        assert "9999999999" not in message


def test_a_saved_run_that_is_a_folder(tmp_path):
    with pytest.raises(RunError, match="is a folder"):
        program_api._saved(tmp_path)


@pytest.mark.parametrize("data", [{}, {"seed": []}, {"seed": "x" * 10_000}])
def test_restore_run_of_the_wrong_shape(data):
    class Program:
        name, path = "p", None

    with pytest.raises(RunError, match="not readable") as caught:
        restore_run(data, Program(), None)
    assert len(str(caught.value)) < 300


def test_an_unknown_encoding_declaration_in_a_program():
    data = b'<?xml version="1.0" encoding="klingon-8"?><PROGRAM/>'
    with pytest.raises(XmlError, match="encoding"):
        parse_xml(data, "p.xml")


def test_xml_nested_deeper_than_the_limit():
    data = b"<A>" + b"<B>" * 100_000 + b"</B>" * 100_000 + b"</A>"
    with pytest.raises(XmlError, match=f"at most {MAX_DEPTH}"):
        parse_xml(data, "p.xml")


def test_a_program_that_is_a_folder_or_a_device(tmp_path):
    with pytest.raises(XmlError, match="is a folder"):
        read_xml(tmp_path, what="program")
    with pytest.raises(XmlError, match="a device"):
        read_xml("/dev/zero", what="program")


def test_a_program_that_is_a_fifo_does_not_hang(tmp_path):
    fifo = tmp_path / "p.xml"
    os.mkfifo(fifo)
    done = []

    def load():
        with pytest.raises(XmlError, match="FIFO"):
            read_xml(fifo, what="program")
        done.append(True)

    worker = threading.Thread(target=load, daemon=True)
    worker.start()
    worker.join(10)
    assert done, "reading a FIFO as a program hung"
