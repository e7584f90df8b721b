"""Calibrated behavior probabilities from SVM decision scores, fitted on out-of-fold scores.

    >>> from repertoire.learning.calibration import ScoreCalibrator, out_of_fold_scores
    >>> scores, y = out_of_fold_scores(model, train_demos, folds=5)   # (n, k) and (n,) labels
    >>> calibrator = ScoreCalibrator().fit(scores, y, model.labels_)
    >>> log_p = calibrator.predict_log_proba(model.decision_function(test_demo))  # (T, k)
    >>> ScoreCalibrator.from_arrays(calibrator.to_arrays())          # what a model file keeps

The recognizer's SVM gives one decision score per behavior and sample (eq. 7's f_i(x)); a
decoder that weighs those against the behavior diagram's transitions and durations needs
probabilities instead. ``ScoreCalibrator`` maps the (n, k) scores to class probabilities with a
multinomial logistic regression on the scores (``method="logistic"``, scikit-learn's
``LogisticRegression``: Platt scaling generalised to k classes), or by a single temperature of
the softmax (``method="temperature"``, which keeps the SVM's argmax).

Scores of the rows an SVM was trained on are over-confident (they sit beyond the margin), so
the calibrator must be fitted on scores of rows the SVM did not see: ``out_of_fold_scores``
refits the recognizer (with its chosen C and gamma, so no new search) on all but every
``folds``-th demonstration and scores the held-out ones. The calibrator keeps its state as plain
NumPy arrays (``to_arrays`` / ``from_arrays``), so the recognizer's npz model file can hold it
without pickle.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils.validation import check_is_fitted

from repertoire.errors import ModelError, NotFittedError, ParameterError
from repertoire.validation import check_array, check_number, check_string

log = logging.getLogger(__name__)

METHODS = ("logistic", "temperature")
#: the method codes a calibrator's arrays store (``to_arrays``)
_METHOD_CODE = {name: k for k, name in enumerate(METHODS)}


def log_softmax(z: np.ndarray) -> np.ndarray:
    """Row-wise log of the softmax of ``z`` (n, k), computed stably."""
    z = z - z.max(axis=1, keepdims=True)
    return z - np.log(np.exp(z).sum(axis=1, keepdims=True))


class ScoreCalibrator(BaseEstimator):
    """Per-sample decision scores (n, k) -> calibrated class log-probabilities (n, k).

    Fitted attributes: ``classes_`` (the behaviors, the scores' column order), ``coef_`` (k, k)
    and ``intercept_`` (k,) of the linear map whose softmax is the probability (for
    ``temperature``: the identity over the temperature, zero intercept), ``temperature_``
    (1.0 for ``logistic``) and ``log_loss_`` (mean negative log-likelihood on the fitted rows).
    """

    def __init__(self, method: str = "logistic", C: float = 1.0) -> None:
        self.method = method  # "logistic" (multinomial, k x k weights) | "temperature" (one scalar)
        self.C = C  # inverse L2 strength of the logistic regression (scikit-learn's C)

    def _check_params(self) -> None:
        check_string(self.method, "ScoreCalibrator", "method", ParameterError, choices=METHODS)
        check_number(self.C, "ScoreCalibrator", "C", ParameterError, positive=True)

    def fit(
        self, scores: np.ndarray, y: Sequence[str] | np.ndarray, classes: Sequence[str]
    ) -> ScoreCalibrator:
        """Fit on out-of-fold ``scores`` (n, k), their true labels ``y`` and the column names.

        Every class must have rows in ``y``: a behavior the calibration never saw would get no
        probability at all.
        """
        self._check_params()
        classes = [str(c) for c in classes]
        scores = _scores(scores, len(classes), "scores")
        y = np.asarray(y).astype(str)
        if y.shape != (len(scores),):
            raise ParameterError(
                f"y holds {y.size} labels for {len(scores)} score rows; pass one label per row"
            )
        index = {c: k for k, c in enumerate(classes)}
        unknown = sorted(set(y.tolist()) - set(index))
        if unknown:
            raise ParameterError(
                f"y holds the label {unknown[0]!r}, which is not among the classes "
                f"{', '.join(classes)}; pass the recognizer's labels_ as classes"
            )
        codes = np.array([index[v] for v in y.tolist()], dtype=np.intp)
        absent = [c for k, c in enumerate(classes) if not np.any(codes == k)]
        if absent:
            raise ParameterError(
                f"no calibration rows of the behavior {absent[0]!r}; calibrate on scores of "
                "demonstrations that show every behavior"
            )
        k = len(classes)
        if self.method == "logistic":
            from sklearn.linear_model import LogisticRegression

            lr = LogisticRegression(C=float(self.C), max_iter=2000).fit(scores, codes)
            coef, intercept = lr.coef_.astype(float), lr.intercept_.astype(float)
            if k == 2:  # scikit-learn's binary form: one row for class 1
                coef = np.vstack([-coef / 2, coef / 2])
                intercept = np.array([-intercept[0] / 2, intercept[0] / 2])
            temperature = 1.0
        else:
            temperature = _temperature(scores, codes)
            coef, intercept = np.eye(k) / temperature, np.zeros(k)
        self.classes_ = classes
        self.coef_, self.intercept_, self.temperature_ = coef, intercept, float(temperature)
        log_p = log_softmax(scores @ coef.T + intercept)
        self.log_loss_ = float(-np.mean(log_p[np.arange(len(codes)), codes]))
        log.info(
            "calibrated %d behaviors on %d rows (%s): log loss %.3f",
            k,
            len(codes),
            self.method,
            self.log_loss_,
        )
        return self

    def _check_fitted(self) -> None:
        try:
            check_is_fitted(self, "coef_")
        except SklearnNotFittedError:
            raise NotFittedError(
                "this ScoreCalibrator is not fitted; call fit(scores, y, classes) or "
                "ScoreCalibrator.from_arrays(arrays)"
            ) from None

    def predict_log_proba(self, scores: np.ndarray) -> np.ndarray:
        """Calibrated log-probabilities (n, k) of decision ``scores`` (n, k), classes_ order."""
        self._check_fitted()
        scores = _scores(scores, len(self.classes_), "scores")
        return log_softmax(scores @ self.coef_.T + self.intercept_)

    def predict_proba(self, scores: np.ndarray) -> np.ndarray:
        """Calibrated probabilities (n, k); each row sums to 1."""
        return np.exp(self.predict_log_proba(scores))

    # -- persistence ---------------------------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """The fitted state as NumPy arrays only (numbers and strings), for an npz file."""
        self._check_fitted()
        return {
            "method": np.array(_METHOD_CODE[self.method]),
            "C": np.array(float(self.C)),
            "classes": np.asarray(self.classes_, dtype=str),
            "coef": self.coef_,
            "intercept": self.intercept_,
            "temperature": np.array(self.temperature_),
            "log_loss": np.array(self.log_loss_),
        }

    @classmethod
    def from_arrays(
        cls, arrays: Mapping[str, np.ndarray], source: str = "calibrator"
    ) -> ScoreCalibrator:
        """A calibrator rebuilt from ``to_arrays``; ModelError (one line) naming a bad part."""
        need = ("method", "C", "classes", "coef", "intercept", "temperature", "log_loss")
        missing = [key for key in need if key not in arrays]
        if missing:
            raise ModelError(f"{source} lacks the array {missing[0]!r}; refit the calibrator")
        classes = check_array(
            arrays["classes"], source, "classes", ModelError, ndim=1, numeric=False
        )
        if classes.dtype.kind != "U" or len(classes) < 2:
            raise ModelError(f"{source}: classes must hold two or more behavior names")
        k = len(classes)
        code = check_array(arrays["method"], source, "method", ModelError, shape=())
        if int(code) not in range(len(METHODS)) or code != int(code):
            raise ModelError(f"{source}: method code {code} is none of 0..{len(METHODS) - 1}")
        model = cls(method=METHODS[int(code)], C=float(arrays["C"]))
        try:
            model._check_params()
        except ParameterError as error:
            raise ModelError(f"{source}: {error}") from None
        model.classes_ = [str(c) for c in classes]
        model.coef_ = check_array(arrays["coef"], source, "coef", ModelError, shape=(k, k))
        model.coef_ = model.coef_.astype(float)
        model.intercept_ = check_array(
            arrays["intercept"], source, "intercept", ModelError, shape=(k,)
        ).astype(float)
        model.temperature_ = float(
            check_array(arrays["temperature"], source, "temperature", ModelError, shape=())
        )
        model.log_loss_ = float(
            check_array(arrays["log_loss"], source, "log_loss", ModelError, shape=())
        )
        return model


def _scores(scores: Any, k: int, name: str) -> np.ndarray:
    """``scores`` as a finite float array (n, k); ParameterError naming the mismatch."""
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or scores.shape[1] != k:
        raise ParameterError(
            f"{name} must be an array (n, {k}): one decision score per sample and behavior, "
            f"got shape {scores.shape}"
        )
    if not np.all(np.isfinite(scores)):
        raise ParameterError(f"{name} holds NaN or infinite values; pass finite SVM scores")
    return scores


def _temperature(scores: np.ndarray, codes: np.ndarray) -> float:
    """The softmax temperature minimising the negative log-likelihood (a 1-D search in log T)."""
    from scipy.optimize import minimize_scalar

    rows = np.arange(len(codes))

    def nll(log_t: float) -> float:
        return float(-np.mean(log_softmax(scores / np.exp(log_t))[rows, codes]))

    best = minimize_scalar(nll, bounds=(-6.0, 6.0), method="bounded")
    return float(np.exp(best.x))


def out_of_fold_scores(
    recognizer: Any,
    demos: Sequence[Any],
    folds: int = 5,
    refit_params: Mapping[str, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Decision scores of every training row from a recognizer that did not see its demonstration.

    Demonstration ``i`` is held out in fold ``i % folds`` (so a list ordered door 0-9, window
    0-9 holds out two of each per fold). Each fold refits a clone of the fitted ``recognizer``
    with its chosen SVM parameters (``params_``: no new search) on the other demonstrations.
    Returns the scores (n, k) in ``recognizer.labels_`` order, the true labels (n,) and the
    demonstration index of every row (n,). A behavior a fold's model never saw scores below
    every other there. ``refit_params`` override parameters of the refitted clones (say, to
    switch off a calibration of their own when the recognizer's ``fit`` calls this).
    """
    from repertoire.learning.labelled import as_demonstrations, labels_of

    demos = as_demonstrations(demos)
    if isinstance(folds, bool) or not isinstance(folds, int | np.integer) or folds < 2:
        raise ParameterError(f"folds must be a whole number >= 2, got {folds!r}", param="folds")
    if len(demos) < folds:
        raise ParameterError(
            f"{len(demos)} demonstrations cannot be split into {folds} folds; pass at least "
            f"{folds} demonstrations or fewer folds",
            param="folds",
        )
    labels = list(recognizer.labels_)
    params = {
        **recognizer.get_params(),
        **{k: float(v) for k, v in recognizer.params_.items()},
        **dict(refit_params or {}),
    }
    fold_of = np.arange(len(demos)) % int(folds)
    parts: list[np.ndarray | None] = [None] * len(demos)
    for fold in range(int(folds)):
        held = np.flatnonzero(fold_of == fold)
        train = [d for d, f in zip(demos, fold_of, strict=True) if f != fold]
        model = clone(recognizer).set_params(**params).fit(train)
        for i in held:
            raw = model.decision_function(demos[i])
            out = np.full((len(raw), len(labels)), raw.min() - 1.0)
            for j, name in enumerate(model.labels_):
                out[:, labels.index(name)] = raw[:, j]
            parts[i] = out
        log.info("out-of-fold scores: fold %d of %d done", fold + 1, folds)
    scores = np.vstack([p for p in parts if p is not None])
    y = np.concatenate([labels_of(d) for d in demos])
    groups = np.concatenate([np.full(len(d), k) for k, d in enumerate(demos)])
    return scores, y, groups
