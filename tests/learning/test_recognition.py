"""BehaviorRecognizer: training, recognition of an unseen household task, extension, IO, errors."""

import logging

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from repertoire.demonstration.dataset import Demonstration
from repertoire.demonstration.record_manip import label_sequence
from repertoire.errors import (
    DemonstrationError,
    ModelError,
    NotFittedError,
    ParameterError,
    RepertoireError,
)
from repertoire.learning.diagram import segment_edit_distance
from repertoire.learning.recognition import BehaviorRecognizer, ModelVersionWarning, labels_of
from repertoire.learning.recognition_scores import label_scores, recognition_scores
from repertoire.learning.tree_selection import TreeSelection
from repertoire.learning.vote import vote

HOUSEHOLD = [
    "stand-still",
    "force-following",
    "plane-move",
    "moving-back",
    "force-following",
    "turning",
    "pulling",
    "stand-still",
]


def _record(task, seed):
    pytest.importorskip("mujoco")
    from repertoire.demonstration.record_manip import ManipLog, Recorder, steps_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.manipulator.robot import MobileManipulator

    robot = MobileManipulator(task=task, seed=seed, physics_rate=500.0, control_rate=50.0)
    return (
        Recorder(robot, ManipLog())
        .record(make_teacher(task, seed=seed), seed=seed, steps=steps_for(robot, 240.0))
        .demonstration
    )


@pytest.fixture(scope="session")
def demos():
    """Door and window seeds 0-1 (training) and household seed 100 (unseen), recorded once."""
    return {
        "door": [_record("door", s) for s in (0, 1)],
        "window": [_record("window", s) for s in (0, 1)],
        "household": _record("household", 100),
    }


@pytest.fixture(scope="session")
def model(demos):
    return BehaviorRecognizer(svm="linear", random_state=0).fit(demos["door"] + demos["window"])


def _drop(demo, prefix):
    keep = [c for c in demo.columns if not c.startswith(prefix)]
    return Demonstration(demo.table.select(keep), demo.meta)


# -- the vote (eqs. 8-10) ------------------------------------------------------------------------
def test_vote_holds_until_a_class_reaches_the_hits():
    raw = np.array(["a"] * 5 + ["b", "a", "b", "b", "b", "b", "b"] + ["a"])
    final = vote(raw, window=5, hits=4)
    assert list(final[:9]) == ["a"] * 9  # b has 3 of the last 5 at row 8, not 4
    assert list(final[9:12]) == ["b"] * 3 and final[12] == "b"  # one stray a changes nothing


def test_vote_starts_with_the_first_raw_label_and_matches_a_loop():
    rng = np.random.default_rng(0)
    raw = rng.choice(["x", "y", "z"], size=400, p=[0.6, 0.3, 0.1])
    final = vote(raw, window=15, hits=8)
    counts, state, loop = {}, raw[0], []
    for k in range(len(raw)):  # eq. 9, recursively
        counts[raw[k]] = counts.get(raw[k], 0) + 1
        if k >= 15:
            counts[raw[k - 15]] -= 1
        best = max(counts, key=lambda c: (counts[c], -"xyz".index(c)))
        if counts[best] >= 8:
            state = best
        loop.append(state)
    assert list(final) == loop


@pytest.mark.parametrize(
    "window,hits,needle", [(15, 16, "greater than"), (0, 0, ">= 1"), (50, 13, "longer than")]
)
def test_vote_bad_parameters(window, hits, needle):
    with pytest.raises(ParameterError, match=needle):
        vote(["a"] * 20, window=window, hits=hits)


# -- training and recognition --------------------------------------------------------------------
def test_fitted_attributes(model):
    assert model.labels_ == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "plane-move",
        "moving-back",
    ]
    assert model.features_ and set(model.features_) <= set(model.importances_)
    assert model.cv_score_ > 0.8 and "C" in model.params_
    assert model.missing_features_ == {}
    assert model.get_params()["svm"] == "linear"


def test_household_recognised_from_door_and_window(model, demos):
    demo = demos["household"]
    result = model.recognize(demo, window=0.3, hits=13 / 15)
    truth = labels_of(demo)
    assert label_sequence(truth) == HOUSEHOLD
    # two demonstrations of each task here; the full target (10 each) is in the README
    assert set(result.diagram.sequence) == set(HOUSEHOLD)
    assert result.diagram.sequence[0] == "stand-still" == result.diagram.sequence[-1]
    assert segment_edit_distance(result.diagram, HOUSEHOLD) <= 12
    assert np.mean(result.final == truth) > 0.85
    assert result.raw.shape == result.final.shape == result.t.shape == (len(demo),)
    assert result.diagram.task == "household"
    assert all(0 <= s.conditions["confidence"] <= 1 for s in result.diagram.segments)


@pytest.mark.parametrize("svm", ["rbf", "crammer-singer"])
def test_other_svms(demos, svm):
    model = BehaviorRecognizer(svm=svm, random_state=0, cv=2, max_samples=1500).fit(
        demos["door"] + demos["window"]
    )
    raw = model.predict(demos["household"])
    assert np.mean(raw == labels_of(demos["household"])) > 0.85


def test_without_force_recognition_runs_and_says_what_is_missing(demos):
    train = [_drop(d, "wrench.") for d in demos["door"] + demos["window"]]
    model = BehaviorRecognizer(random_state=0, cv=2).fit(train)
    assert "force-norm" in model.missing_features_ and "torque-norm" in model.missing_features_
    assert not any(c.startswith(("force", "torque")) for c in model.features_)
    result = model.recognize(_drop(demos["household"], "wrench."))
    assert "force-norm" in result.missing_features
    assert np.mean(result.final == labels_of(demos["household"])) > 0.6


def test_a_test_demonstration_missing_some_channels_still_runs(model, demos, caplog):
    with caplog.at_level(logging.WARNING):
        raw = model.predict(_drop(demos["household"], "wrench.t"))
    assert raw.shape == (len(demos["household"]),) and "training mean" in caplog.text


def test_a_parquet_file_from_another_tool(demos, tmp_path, caplog):
    """Just t, ee.x/y/z, ee.vx/vy/vz, wrench.f* and label, no repertoire metadata."""
    names = [
        "t",
        "ee.x",
        "ee.y",
        "ee.z",
        "ee.vx",
        "ee.vy",
        "ee.vz",
        "wrench.fx",
        "wrench.fy",
        "wrench.fz",
        "label",
    ]
    paths = []
    for k, demo in enumerate(demos["door"] + demos["window"] + [demos["household"]]):
        path = tmp_path / f"plain{k}.parquet"
        pq.write_table(pa.table({n: demo.table.column(n) for n in names}), path)
        paths.append(path)
    with caplog.at_level(logging.WARNING):
        model = BehaviorRecognizer(random_state=0, cv=2).fit(paths[:4])
    assert "no 'repertoire' metadata" in caplog.text
    assert "tool-speed" in model.missing_features_
    assert model.rate_ == pytest.approx(50.0)  # from the t column, not the 10 Hz default
    result = model.recognize(paths[4])
    assert np.mean(result.final == labels_of(demos["household"])) > 0.6


def test_adding_behaviors_keeps_the_old_ones(demos):
    door = BehaviorRecognizer(random_state=0, cv=2).fit(demos["door"])
    assert door.labels_ == ["stand-still", "force-following", "turning", "pulling"]
    both = door.extend(demos["window"])
    assert both.labels_ == [
        "stand-still",
        "force-following",
        "turning",
        "pulling",
        "plane-move",
        "moving-back",
    ]
    result = both.recognize(demos["household"])
    assert set(result.diagram.sequence) == set(HOUSEHOLD)
    assert np.mean(both.predict(demos["door"][0]) == labels_of(demos["door"][0])) > 0.9


# -- the scikit-learn estimator ------------------------------------------------------------------
SKLEARN_CHECKS = [
    "check_no_attributes_set_in_init",
    "check_get_params_invariance",
    "check_set_params",
    "check_parameters_default_constructible",
    "check_estimator_cloneable",
    "check_estimator_repr",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_mixin_order",
    "check_valid_tag_types",
    "check_estimator_tags_renamed",
]


@pytest.mark.parametrize("check", SKLEARN_CHECKS)
def test_scikit_learn_checks_that_need_no_array_input(check):
    from sklearn.utils import estimator_checks

    getattr(estimator_checks, check)("BehaviorRecognizer", BehaviorRecognizer(random_state=0))


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.SkipTestWarning")  # array-API check
def test_the_selection_step_passes_every_scikit_learn_check():
    from sklearn.utils.estimator_checks import check_estimator

    results = check_estimator(TreeSelection(random_state=0), on_fail=None)
    failed = [r["check_name"] for r in results if r["status"] == "failed"]
    assert len(results) > 30 and not failed


def test_one_demonstration_or_many_and_a_clone(model, demos):
    from sklearn.base import clone

    door, window = demos["door"][0], demos["window"][0]
    both = model.predict([door, window])
    assert list(both) == list(model.predict(door)) + list(model.predict(window))
    assert model.decision_function([door, window]).shape == (len(both), len(model.labels_))
    truth = np.concatenate([labels_of(door), labels_of(window)])
    assert model.score([door, window]) == pytest.approx(np.mean(both == truth))
    assert model.score(door) == pytest.approx(np.mean(model.predict(door) == labels_of(door)))
    fresh = clone(model)
    assert fresh.get_params() == model.get_params() and not hasattr(fresh, "labels_")
    single = BehaviorRecognizer(svm="linear", C=0.1, random_state=0).fit(door)
    assert single.cv_score_ is None and single.labels_[:2] == ["stand-still", "force-following"]


def test_the_fitted_pipeline_predicts_what_the_fast_decision_function_does(model, demos):
    from sklearn.pipeline import Pipeline

    demo = demos["household"]
    assert isinstance(model.pipeline_, Pipeline)
    assert list(model.pipeline_.named_steps) == ["select", "scale", "svm"]
    Z, _ = model.standardized_features(demo)
    sklearn_codes = model.pipeline_.named_steps["svm"].predict(Z)
    assert np.mean(np.asarray(model.labels_)[sklearn_codes] == model.predict(demo)) > 0.999


def test_recognition_scores_are_what_the_cli_prints(model, demos):
    demo = demos["household"]
    result = model.recognize(demo)
    scores = recognition_scores(result, demo)
    assert list(scores) == [
        "frame_accuracy_raw",
        "frame_accuracy_final",
        "true_sequence",
        "segment_edit_distance",
    ]
    truth = labels_of(demo)
    assert scores["frame_accuracy_raw"] == round(float(np.mean(result.raw == truth)), 4)
    assert scores["frame_accuracy_final"] == round(float(np.mean(result.final == truth)), 4)
    assert scores["true_sequence"] == label_sequence(truth) == HOUSEHOLD
    assert scores["segment_edit_distance"] == segment_edit_distance(result.diagram, HOUSEHOLD)
    with pytest.raises(DemonstrationError, match="no 'label' column"):
        recognition_scores(result, _drop(demo, "label"))


def test_label_scores_of_plain_label_arrays():
    truth = ["a", "a", "b", "b", "c"]
    scores = label_scores(truth, ["a", "b", "b", "b", "c"], ["a", "a", "a", "b", "b"])
    assert scores == {
        "frame_accuracy_raw": 0.8,
        "frame_accuracy_final": 0.6,
        "true_sequence": ["a", "b", "c"],
        "segment_edit_distance": 1,
    }
    with pytest.raises(ParameterError, match="one demonstration"):
        label_scores(truth, truth[:2], truth)


# -- persistence ---------------------------------------------------------------------------------
def test_save_and_load_round_trip(model, demos, tmp_path):
    path = model.save(tmp_path / "household.model")
    assert path.is_file() and not list(tmp_path.glob(".household.model*"))
    back = BehaviorRecognizer.load(path)
    assert back.labels_ == model.labels_ and back.features_ == model.features_
    assert list(back.predict(demos["household"])) == list(model.predict(demos["household"]))
    back.extend(demos["window"][:1])  # the stored training data travels with the model
    assert back.labels_ == model.labels_


def test_a_model_of_another_version_warns(model, tmp_path, monkeypatch):
    from repertoire.learning import recognition

    path = model.save(tmp_path / "m.model")
    monkeypatch.setattr(recognition, "__version__", "9.9.9")
    with pytest.warns(ModelVersionWarning, match="retrain"):
        BehaviorRecognizer.load(path)


@pytest.mark.parametrize("content", [b"not a model at all", b"PK\x03\x04broken zip"])
def test_a_file_that_is_not_a_model(tmp_path, content):
    path = tmp_path / "x.model"
    path.write_bytes(content)
    with pytest.raises(ModelError, match=r"BehaviorRecognizer\.save") as err:
        BehaviorRecognizer.load(path)
    assert "\n" not in str(err.value)


def test_a_model_of_another_format_says_to_retrain(model, tmp_path):
    import json

    path = model.save(tmp_path / "m.model")
    with np.load(path) as archive:
        arrays = dict(archive)
    header = json.loads(str(arrays["header"][()]))
    with (tmp_path / "future.model").open("wb") as handle:
        np.savez(
            handle,
            **{
                **arrays,
                "header": np.array(json.dumps({**header, "format": "repertoire.recognizer/0"})),
            },
        )
    del arrays["dual"]
    with (tmp_path / "partial.model").open("wb") as handle:
        np.savez(handle, **arrays)
    for name in ("future", "partial"):
        with pytest.raises(
            ModelError, match="retrain it with `repertoire learn recognizer`"
        ) as err:
            BehaviorRecognizer.load(tmp_path / f"{name}.model")
        assert "\n" not in str(err.value)
    back = BehaviorRecognizer.load(path)
    assert back.pipeline_ is None and back.cv_score_ == model.cv_score_


def test_an_npz_that_is_not_ours(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, weights=np.zeros(3))
    with pytest.raises(ModelError, match="not a behavior-recognition model"):
        BehaviorRecognizer.load(path)
    with pytest.raises(ModelError, match="does not exist"):
        BehaviorRecognizer.load(tmp_path / "missing.model")


# -- bad input -----------------------------------------------------------------------------------
def test_a_demonstration_without_any_channel_the_model_needs(model):
    bare = Demonstration.from_columns(
        {"t": np.arange(50) / 50.0, "joint.0": np.zeros(50)}, {"rate": 50.0}
    )
    with pytest.raises(DemonstrationError, match="none of the channels the model needs"):
        model.predict(bare)


def test_a_single_class_label_column(demos):
    demo = demos["door"][0]
    table = demo.table.set_column(
        demo.table.column_names.index("label"), "label", pa.array(["stand-still"] * len(demo))
    )
    with pytest.raises(DemonstrationError, match="single behavior"):
        BehaviorRecognizer().fit([Demonstration(table, demo.meta)])


def test_recognize_window_and_hits_are_checked(model, demos):
    short = Demonstration(demos["door"][0].table.slice(0, 10), demos["door"][0].meta)
    with pytest.raises(ParameterError, match="longer than"):
        model.recognize(short, window=0.3, hits=0.8)  # 15 samples, 10 rows
    with pytest.raises(ParameterError, match=r"fraction.*--hits 0\.867"):
        model.recognize(demos["door"][0], window=15, hits=13)  # the old samples
    with pytest.raises(ParameterError, match="in seconds"):
        model.recognize(demos["door"][0], window=15, hits=0.8)
    with pytest.raises(ParameterError, match="fraction"):
        model.recognize(demos["door"][0], window=0.3, hits=0)


def test_unknown_svm(demos):
    with pytest.raises(ParameterError, match="crammer-singer"):
        BehaviorRecognizer(svm="poly").fit(demos["door"])


@pytest.mark.parametrize(
    "method",
    ["predict", "decision_function", "score", "recognize", "standardized_features", "extend"],
)
def test_an_untrained_model_raises_not_fitted(demos, method, tmp_path):
    from sklearn.exceptions import NotFittedError as SklearnNotFittedError

    with pytest.raises(NotFittedError, match="not trained; call fit") as err:
        getattr(BehaviorRecognizer(), method)(demos["door"][0])
    assert isinstance(err.value, SklearnNotFittedError) and isinstance(err.value, RepertoireError)
    with pytest.raises(NotFittedError):
        BehaviorRecognizer().save(tmp_path / "never-written.model")
    assert not list(tmp_path.iterdir())


def test_compensation_moves_changes_back_by_the_vote_delay():
    raw = np.array(["a"] * 20 + ["b"] * 20)
    plain = vote(raw, window=5, hits=4)
    shifted = vote(raw, window=5, hits=4, compensate=True)
    assert np.flatnonzero(plain == "b")[0] == 23 and np.flatnonzero(shifted == "b")[0] == 20
    assert list(shifted) == list(raw)


# -- seconds, rates and a real sensor ------------------------------------------------------------
def _with_wrench(demo, bias, drift_per_min):
    """The demonstration as an unzeroed, drifting F/T sensor would log it."""
    t = demo.column("t") - demo.column("t")[0]
    table = demo.table
    for axis in ("wrench.fx", "wrench.fy", "wrench.fz"):
        values = demo.column(axis) + bias + drift_per_min / 60.0 * t
        table = table.set_column(table.column_names.index(axis), axis, pa.array(values))
    return Demonstration(table, demo.meta)


def test_a_biased_drifting_force_sensor_gets_the_same_predictions(model, demos):
    clean = demos["household"]
    biased = _with_wrench(clean, bias=5.0, drift_per_min=1.0)  # +5 N and 1 N/min on every axis
    assert np.all(np.abs(biased.column("wrench.fz") - clean.column("wrench.fz")) >= 5.0)
    same_raw = np.mean(model.predict(biased) == model.predict(clean))
    a, b = model.recognize(clean), model.recognize(biased)
    assert same_raw > 0.98 and np.mean(a.final == b.final) > 0.99
    assert b.diagram.sequence == a.diagram.sequence


def test_the_same_motion_at_another_rate_is_recognised_alike(model, demos):
    from repertoire.demonstration.sensor_effects import resample

    demo = demos["household"]
    columns, _ = resample(demo, 200.0)
    fast = Demonstration.from_columns(columns, {**demo.meta, "rate": 200.0})
    slow, quick = model.recognize(demo), model.recognize(fast)
    at = np.searchsorted(quick.t, slow.t).clip(0, len(quick.t) - 1)  # the 50 Hz instants
    assert np.mean(quick.final[at] == slow.final) > 0.97
    assert segment_edit_distance(quick.diagram.sequence, slow.diagram.sequence) <= 2


def test_the_vote_counts_seconds_whatever_the_rate():
    from repertoire.learning.vote import post_process, vote_samples

    t50, t500 = np.arange(200) / 50.0, np.arange(2000) / 500.0
    assert vote_samples(t50) == (15, 13) and vote_samples(t500) == (150, 130)
    raw50 = np.array(["a"] * 100 + ["b"] * 3 + ["a"] * 17 + ["b"] * 80)  # a 0.06 s flicker
    raw500 = np.repeat(raw50, 10)
    f50, d50 = post_process(raw50, t50, labels=["a", "b"], min_segment=0.0)  # the vote alone
    f500, d500 = post_process(raw500, t500, labels=["a", "b"], min_segment=0.0)
    assert d50.sequence == d500.sequence == ["a", "b"]  # 30 samples at 500 Hz: still a flicker
    assert np.mean(f500[::10] == f50) > 0.98
    assert [s.start for s in d50.segments] == pytest.approx(
        [s.start for s in d500.segments], abs=0.03
    )


def test_a_feature_window_in_samples_is_refused(demos):
    with pytest.raises(ParameterError, match="in seconds, not samples"):
        BehaviorRecognizer(window_s=10).fit(demos["door"])


def test_an_old_model_file_loads_with_its_window_in_seconds(model, tmp_path):
    import json

    path = model.save(tmp_path / "m.model")
    with np.load(path) as archive:
        arrays = dict(archive)
    header = json.loads(str(arrays["header"][()]))
    assert header["format"] == "repertoire.recognizer/2"
    params = {k: v for k, v in header["params"].items() if k != "window_s"}
    old = {**header, "format": "repertoire.recognizer/1", "params": {**params, "window": 10}}
    for name, head in (("old", old), ("norate", {**old, "rate": "unknown"})):
        with (tmp_path / f"{name}.model").open("wb") as handle:
            np.savez(handle, **{**arrays, "header": np.array(json.dumps(head))})
    back = BehaviorRecognizer.load(tmp_path / "old.model")
    assert back.window_s == pytest.approx(10 / model.rate_)
    with pytest.raises(ModelError, match="seconds without its training rate") as err:
        BehaviorRecognizer.load(tmp_path / "norate.model")
    assert "\n" not in str(err.value)


def test_a_short_flicker_is_given_to_the_neighbour_its_raw_labels_favour():
    from repertoire.learning.vote import absorb_short

    t = np.arange(300) / 100.0
    final = np.array(["a"] * 100 + ["b"] * 30 + ["c"] * 170)  # b lasts 0.3 s
    raw = final.copy()
    raw[100:130] = ["c"] * 20 + ["b"] * 10  # its raw labels lean to c
    out = absorb_short(final, raw, t, 0.5)
    assert list(out[:100]) == ["a"] * 100 and list(out[100:]) == ["c"] * 200
    between = np.array(["a"] * 100 + ["b"] * 30 + ["a"] * 170)
    assert set(absorb_short(between, between, t, 0.5)) == {"a"}  # joins the two a
    tail = np.array(["a"] * 280 + ["b"] * 20)
    assert set(absorb_short(tail, tail, t, 0.5)) == {"a"}  # at the end: the only neighbour
    assert list(absorb_short(final, raw, t, 0.0)) == list(final)  # 0 keeps every segment
    assert list(absorb_short(final, raw, t, 0.2)) == list(final)  # 0.3 s is long enough


def test_the_diagram_decoder_recognises_and_is_kept_in_the_model_file(model, demos, tmp_path):
    import copy

    train = demos["door"] + demos["window"]
    decoding = copy.deepcopy(model).learn_decoder(train, folds=2)
    demo = demos["household"]
    result = decoding.recognize(demo, decoder="diagram")
    truth = labels_of(demo)
    assert result.diagram.meta["decoder"] == "diagram"
    assert np.mean(result.final == truth) > 0.85
    assert result.diagram.sequence[0] == "stand-still" == result.diagram.sequence[-1]
    # the vote is still the default, and gives its own labels
    assert decoding.recognize(demo).diagram.meta["decoder"] == "vote"
    again = BehaviorRecognizer.load(decoding.save(tmp_path / "decoding.model"))
    assert np.array_equal(again.recognize(demo, decoder="diagram").final, result.final)
    with pytest.raises(ParameterError, match="no diagram decoder; learn it with --decoder"):
        model.recognize(demo, decoder="diagram")
    with pytest.raises(ParameterError, match="unknown decoder 'hmm'; use one of vote, diagram"):
        model.recognize(demo, decoder="hmm")
