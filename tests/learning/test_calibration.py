"""ScoreCalibrator and out-of-fold scores: calibrated probabilities from SVM decision scores."""

import io

import numpy as np
import pyarrow as pa
import pytest
from sklearn.base import BaseEstimator

from repertoire.demonstration.dataset import FORMAT, Demonstration
from repertoire.errors import ModelError, NotFittedError, ParameterError
from repertoire.learning.calibration import ScoreCalibrator, log_softmax, out_of_fold_scores

CLASSES = ["stand-still", "reach", "push"]


def overconfident(n=3000, seed=0):
    """SVM-like scores: right about 80 % of the time, but with margins that claim ~100 %."""
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 3, n)
    scores = rng.normal(0.0, 1.0, (n, 3))
    scores[np.arange(n), y] += 1.5
    return 8.0 * scores, np.asarray(CLASSES)[y]


def nll(log_p, y):
    codes = np.array([CLASSES.index(v) for v in y])
    return float(-np.mean(log_p[np.arange(len(y)), codes]))


@pytest.mark.parametrize("method", ["logistic", "temperature"])
def test_calibrated_probabilities_are_honest_on_new_rows(method):
    scores, y = overconfident(seed=0)
    calibrator = ScoreCalibrator(method=method).fit(scores, y, CLASSES)
    new_scores, new_y = overconfident(seed=1)
    log_p = calibrator.predict_log_proba(new_scores)
    np.testing.assert_allclose(np.exp(log_p).sum(axis=1), 1.0)
    # far better than the softmax of the raw margins, which is sure and often wrong
    assert nll(log_p, new_y) < 0.5 * nll(log_softmax(new_scores), new_y)
    # reliability: the mean top probability is about the accuracy
    top = np.exp(log_p.max(axis=1))
    right = np.asarray(CLASSES)[np.argmax(log_p, axis=1)] == new_y
    assert abs(top.mean() - right.mean()) < 0.03


def test_temperature_keeps_the_svm_decision():
    scores, y = overconfident()
    calibrator = ScoreCalibrator(method="temperature").fit(scores, y, CLASSES)
    assert calibrator.temperature_ > 2.0  # the margins were blown up 8 times
    log_p = calibrator.predict_log_proba(scores)
    np.testing.assert_array_equal(np.argmax(log_p, axis=1), np.argmax(scores, axis=1))


def test_two_behaviors_calibrate_too():
    scores, y = overconfident()
    keep = y != "push"
    two = ScoreCalibrator().fit(scores[keep][:, :2], y[keep], CLASSES[:2])
    assert two.predict_proba(scores[keep][:, :2]).shape == (int(keep.sum()), 2)
    assert two.log_loss_ < 0.5


def test_arrays_round_trip_through_an_npz_without_pickle():
    scores, y = overconfident()
    calibrator = ScoreCalibrator().fit(scores, y, CLASSES)
    buffer = io.BytesIO()
    np.savez(buffer, **calibrator.to_arrays())
    buffer.seek(0)
    with np.load(buffer, allow_pickle=False) as data:
        loaded = ScoreCalibrator.from_arrays(dict(data))
    assert loaded.classes_ == CLASSES and loaded.get_params() == calibrator.get_params()
    np.testing.assert_array_equal(
        loaded.predict_log_proba(scores), calibrator.predict_log_proba(scores)
    )
    with pytest.raises(ModelError, match="coef"):
        ScoreCalibrator.from_arrays({**calibrator.to_arrays(), "coef": np.zeros((2, 3))})
    with pytest.raises(ModelError, match="intercept"):
        arrays = calibrator.to_arrays()
        del arrays["intercept"]
        ScoreCalibrator.from_arrays(arrays)


def test_bad_input_raises_one_line_errors():
    scores, y = overconfident(n=300)
    with pytest.raises(ParameterError, match="no calibration rows of the behavior 'push'"):
        ScoreCalibrator().fit(scores[y != "push"], y[y != "push"], CLASSES)
    with pytest.raises(ParameterError, match="'jump', which is not among"):
        ScoreCalibrator().fit(scores, np.where(y == "push", "jump", y), CLASSES)
    with pytest.raises(ParameterError, match=r"\(n, 3\)"):
        ScoreCalibrator().fit(scores[:, :2], y, CLASSES)
    with pytest.raises(ParameterError, match="NaN"):
        ScoreCalibrator().fit(np.full_like(scores, np.nan), y, CLASSES)
    with pytest.raises(ParameterError, match="method"):
        ScoreCalibrator(method="isotonic").fit(scores, y, CLASSES)
    with pytest.raises(NotFittedError, match="fit"):
        ScoreCalibrator().predict_log_proba(scores)


FITTED_C = []  # the C of every Memorizer fit, in order


class Memorizer(BaseEstimator):
    """A stand-in recognizer whose score says whether it trained on the row's demonstration."""

    def __init__(self, C=None):
        self.C = C

    def fit(self, demos):
        FITTED_C.append(self.C)
        self.seen_ = {float(d.column("t")[0]) for d in demos}
        self.labels_ = ["b", "a"] if len(demos) % 2 else ["a", "b"]  # an order of its own
        self.params_ = {"C": 1.0}
        return self

    def decision_function(self, demo):
        t0 = float(demo.column("t")[0])
        seen = 1.0 if t0 in self.seen_ else -1.0
        out = np.zeros((len(demo), 2))
        out[:, self.labels_.index("a")] = seen  # column "a": 1 if seen in training
        return out


def tiny(k):
    """A labelled demonstration whose first time stamp identifies it."""
    table = pa.table({"t": 100.0 * k + np.arange(4) / 50.0, "label": ["a", "a", "b", "b"]})
    return Demonstration(table, {"format": FORMAT, "rate": 50.0})


def test_out_of_fold_scores_never_come_from_a_model_that_saw_the_demonstration():
    demos = [tiny(k) for k in range(7)]
    model = Memorizer().fit(demos)
    scores, y, groups = out_of_fold_scores(model, demos, folds=3)
    assert scores.shape == (28, 2) and y.tolist() == ["a", "a", "b", "b"] * 7
    assert groups.tolist() == np.repeat(np.arange(7), 4).tolist()
    assert np.all(scores[:, model.labels_.index("a")] == -1.0)  # columns in the model's order
    assert FITTED_C[-3:] == [1.0, 1.0, 1.0]  # the clones use the chosen params_
    out_of_fold_scores(model, demos, folds=3, refit_params={"C": 7.0})
    assert FITTED_C[-3:] == [7.0, 7.0, 7.0]  # unless told otherwise
    with pytest.raises(ParameterError, match="3 demonstrations cannot be split into 5"):
        out_of_fold_scores(model, demos[:3], folds=5)
