"""The vision and camera primitives: their training files, ports and decisions.

Images are scikit-image photographs pasted into a scene (tests/vision/conftest.py's builder),
so these tests need no renderer; the room runs them end to end in tests/evaluation.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from repertoire.programs.actions import Status, Tick, Training, TrainingError
from repertoire.programs.registry import primitive_class

_spec = importlib.util.spec_from_file_location(
    "vision_scenes", Path(__file__).resolve().parents[1] / "vision" / "conftest.py"
)
assert _spec is not None and _spec.loader is not None
_scenes = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_scenes)
make_scene = _scenes.make_scene


def tick(inputs, workspace=None, robot=None, obs=None, elapsed=0.0):
    return Tick(obs, robot, inputs, elapsed, 0.02, np.random.default_rng(0), workspace)


def trained(name, demonstration, workspace):
    node = primitive_class(name)()
    node.teach(demonstration, workspace, key="n")
    return node


@pytest.fixture
def learnt(tmp_path):
    """An object model file of astronaut learned by differencing, and a new view of it."""
    from repertoire.vision.model_file import model_from_segmentation, save_model

    background, scene, _ = make_scene("rocket", "astronaut")
    path = save_model(model_from_segmentation(background, scene), tmp_path / "astronaut.model")
    _, moved, _ = make_scene("rocket", "astronaut", at=(170, 120), angle=15, seed=3)
    _, other, _ = make_scene("rocket", "hubble_deep_field", seed=4)
    return path, moved, other


def test_learn_object_segments_between_two_images_and_outputs_a_model():
    background, scene, truth = make_scene("rocket", "astronaut")
    step = primitive_class("LEARN_OBJECT")().tick(tick({"background": background, "image": scene}))
    assert step.status is Status.SUCCESS
    model = step.outputs["model"]
    assert len(model) >= 10 and step.outputs["pixels"] == pytest.approx(truth.sum(), rel=0.1)
    assert 1 <= step.outputs["threshold"] <= 150


def test_object_recognition_asks_to_be_shown_the_object_then_finds_only_it(learnt, tmp_path):
    path, moved, other = learnt
    node = primitive_class("OBJECT_RECOGNITION")()
    step = node.tick(tick({"image": moved}))
    assert step.status is Status.NEEDS_DEMONSTRATION
    assert node.demonstration.kind == "show-object"
    node = trained("OBJECT_RECOGNITION", path, tmp_path)
    assert int(node.training.values["keypoints"]) >= 10
    found = node.tick(tick({"image": moved}, tmp_path))
    assert found.status is Status.SUCCESS and found.outputs["found"] is True
    node.start()
    missed = node.tick(tick({"image": other}, tmp_path))
    assert missed.outputs["found"] is False and missed.outputs["inliers"] < 12


def test_a_wired_model_needs_no_training(learnt):
    from repertoire.vision.model_file import load_model

    path, moved, _ = learnt
    node = primitive_class("OBJECT_RECOGNITION")()
    step = node.tick(tick({"image": moved, "model": load_model(path)}))
    assert step.status is Status.SUCCESS and step.outputs["found"] is True


def test_object_similarity_is_higher_for_the_same_object(learnt, tmp_path):
    path, moved, other = learnt
    node = trained("OBJECT_SIMILARITY", path, tmp_path)
    same = node.tick(tick({"image": moved}, tmp_path)).outputs["similarity"]
    node.start()
    different = node.tick(tick({"image": other}, tmp_path)).outputs["similarity"]
    assert same > different and 0.0 <= different <= same <= 1.0


def test_image_similarity_is_trained_by_a_picture(tmp_path):
    from repertoire.vision.image_files import write_png

    background, scene, _ = make_scene("rocket", "astronaut")
    shown = write_png(tmp_path / "view.png", scene)
    node = trained("IMAGE_SIMILARITY", shown, tmp_path)
    assert node.training.values["size"] == "320x240"
    alike = node.tick(tick({"image": scene}, tmp_path)).outputs["similarity"]
    node.start()
    unlike = node.tick(tick({"image": background[::-1].copy()}, tmp_path)).outputs["similarity"]
    assert alike == pytest.approx(1.0) and unlike < alike


def test_training_files_of_the_wrong_kind_are_refused_in_one_line(tmp_path):
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not an image at all")
    for name in ("OBJECT_RECOGNITION", "IMAGE_SIMILARITY", "VISUAL_SERVO", "MOVE_CAMERA"):
        with pytest.raises(TrainingError) as info:
            primitive_class(name)().teach(junk, tmp_path, key="n")
        assert "\n" not in str(info.value)


def test_move_camera_learns_the_direction_the_keys_turned_the_head_to(tmp_path):
    import math

    from repertoire.demonstration.keypresses import KeyPress, write_key_presses
    from repertoire.world.manipulator.room import HEAD_HOME

    keys = [KeyPress(0.5 + 0.3 * i, k) for i, k in enumerate(["left"] * 5 + ["up"] * 2)]
    node = trained("MOVE_CAMERA", write_key_presses(tmp_path / "keys.csv", keys), tmp_path)
    pan, tilt = float(node.training.values["pan"]), float(node.training.values["tilt"])
    assert pan == pytest.approx(HEAD_HOME[0] + math.radians(10), abs=1e-4)
    assert tilt == pytest.approx(HEAD_HOME[1] - math.radians(4), abs=1e-4)  # up: less tilt down


def test_move_arm_relative_replays_the_drag_from_where_the_tool_is(tmp_path):
    from repertoire.programs.arm_actions import MoveArm

    node = MoveArm(Training("x", "0", {"waypoints": "0.5,0,1,0,0,1,0;0.5,0,0.9,0,0,1,0"}))
    node.reset()

    class Obs:
        ee_pos = np.array([0.6, 0.1, 1.0])
        ee_quat = np.array([0.0, 0.0, 1.0, 0.0])
        wrench = np.zeros(6)

    step = node.tick(tick({"relative": "true"}, obs=Obs()))
    assert step.status is Status.RUNNING
    np.testing.assert_allclose(node._path[-1, :3], [0.6, 0.1, 0.9], atol=1e-9)  # shifted
    node = MoveArm(node.training)
    node.reset()
    node.tick(tick({"relative": "false"}, obs=Obs()))
    np.testing.assert_allclose(node._path[-1, :3], [0.5, 0.0, 0.9], atol=1e-9)  # as taught


def test_saved_runs_keep_the_head_and_base_commands():
    from repertoire.programs.checkpoint import _action_from_row, _action_row
    from repertoire.world.manipulator.observation import ManipAction

    action = ManipAction(np.zeros(6), gripper=0.5, head=(0.1, 0.6), base=np.array([0.2, 0, 0.3]))
    again = _action_from_row(_action_row(action), "manipulator")
    assert again.head == (0.1, 0.6) and again.gripper == 0.5
    np.testing.assert_allclose(again.base, [0.2, 0, 0.3])
    old = _action_row(ManipAction(np.zeros(6)))[:13]  # a run saved before the head existed
    assert _action_from_row(old, "manipulator").head is None


def test_pictures_of_the_wrong_size_for_the_camera_are_refused(tmp_path):
    from repertoire.vision.image_files import write_png

    _, scene, _ = make_scene("rocket", "astronaut")
    small = write_png(tmp_path / "small.png", scene)  # 320x240, the hand camera takes 640x480
    with pytest.raises(TrainingError, match="the hand camera takes 640x480"):
        primitive_class("VISUAL_SERVO")().teach(small, tmp_path, key="n")
    node = trained("IMAGE_SIMILARITY", small, tmp_path)
    bigger = np.zeros((480, 640, 3), np.uint8)
    step = node.tick(tick({"image": bigger}, tmp_path))
    assert step.status is Status.FAILURE and "was shown a 320x240" in step.message


def test_saved_runs_keep_pictures_and_object_models_on_the_blackboard(learnt):
    import json

    from repertoire.programs.checkpoint import _load, _store
    from repertoire.vision.model_file import load_model

    path, moved, _ = learnt
    picture = _load(json.loads(json.dumps(_store(moved, "capture.image"))))
    np.testing.assert_array_equal(picture, moved)  # PNG: lossless
    model = load_model(path)
    again = _load(json.loads(json.dumps(_store(model, "learn.model"))))
    np.testing.assert_array_equal(again.descriptors, model.descriptors)
    assert again.bbox == model.bbox and again.threshold == model.threshold
