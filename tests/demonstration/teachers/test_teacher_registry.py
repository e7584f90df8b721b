"""Teachers by name: the four styles, ``fusion:PATH``, and one-line errors for bad specs."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from repertoire.demonstration.teachers import PolicyTeacher, make_teacher, teacher_names
from repertoire.errors import ParameterError, PolicyError, UnknownNameError
from repertoire.world.base import CommandSource, describe_source
from repertoire.world.observation import Command

STYLES = ("keep-right", "keep-left", "center", "slalom")


def test_teacher_names_are_the_four_styles() -> None:
    assert teacher_names() == list(STYLES)
    for name in teacher_names():
        teacher = make_teacher(name)
        assert isinstance(teacher, CommandSource)
        assert teacher.name == teacher.spec == describe_source(teacher) == name
        assert "goal_color" in teacher.params()


def test_unknown_teacher_error_is_one_line_naming_the_choices() -> None:
    with pytest.raises(UnknownNameError) as caught:
        make_teacher("keep-middle")
    message = str(caught.value)
    assert "\n" not in message and "'keep-middle'" in message
    for name in (*STYLES, "fusion:PATH"):
        assert name in message


def test_bad_teacher_parameters_are_one_line_errors() -> None:
    with pytest.raises(ParameterError) as caught:
        make_teacher("slalom", wiggle=2.0)
    assert "\n" not in str(caught.value) and "wavelength" in str(caught.value)
    with pytest.raises(ParameterError):
        make_teacher("keep-right", distance=-1.0)
    with pytest.raises(ParameterError):
        make_teacher("keep-left", side="right")  # the spec fixes the side
    assert make_teacher("keep-left", distance=0.8).params()["distance"] == 0.8


def test_fusion_teacher_drives_by_a_policy_file(tmp_path: Path, drive, without_goal) -> None:
    from repertoire.behaviors.policy import hand_tuned_policy

    path = hand_tuned_policy().save(tmp_path / "policy.json")
    teacher = make_teacher(f"fusion:{path}")
    assert isinstance(teacher, PolicyTeacher) and isinstance(teacher, CommandSource)
    assert teacher.spec == f"fusion:{path}" and teacher.params() == {"path": str(path)}
    run = drive(without_goal("two-corridors"), teacher, 100, seed=0)
    assert all(isinstance(c, Command) and all(map(math.isfinite, c)) for c in run.commands)
    assert run.distance > 1.0


def test_fusion_teacher_with_a_missing_or_bad_file_raises_policy_error(tmp_path: Path) -> None:
    with pytest.raises(PolicyError) as caught:
        make_teacher(f"fusion:{tmp_path / 'absent.json'}")
    assert "\n" not in str(caught.value)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(PolicyError):
        make_teacher(f"fusion:{bad}")
    with pytest.raises(PolicyError):
        make_teacher("fusion:")
    with pytest.raises(ParameterError):
        make_teacher(f"fusion:{bad}", cruise=0.3)
