"""Baselines for behavior recognition from the time-series field, on the same feature pool.

    >>> forest = WindowedForest(window_s=0.2, random_state=0).fit([door, window])
    >>> forest.predict(household)          # (T,) behavior labels, one per sample
    >>> hmm = SupervisedHMM(window_s=0.2).fit([door, window]); hmm.predict(household)

Both read the features of ``learning.features.extract`` (the same sliding-window pool the SVM
recognizer selects from) and follow the scikit-learn conventions of ``BehaviorRecognizer``:
``fit(demos) -> self``, fitted attributes end in ``_``, ``predict(demo) -> labels``, and
``NotFittedError`` before ``fit``.

- ``WindowedForest``: a random forest per sample over the windowed features; a strong static
  classifier with no notion of time beyond the window.
- ``SupervisedHMM``: a hidden Markov model whose states are the behaviors: Gaussian emissions
  (diagonal covariance) on the standardised features projected on their first principal
  components, transitions counted from the labelled sequences (with add-one smoothing over the
  transitions seen), decoded by Viterbi, so it smooths over time by itself. Fitted from labels,
  not by EM (hmmlearn would do the same decoding; numpy is enough for a few thousand samples).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils.validation import check_is_fitted

from repertoire.errors import DemonstrationError, NotFittedError, ParameterError

log = logging.getLogger(__name__)


def _labelled(
    demos: Sequence[Any], window_s: float
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[str]]:
    """Stacked features X and labels y of ``demos`` on the feature columns all of them have.

    Also returns the label sequence of each demonstration (the HMM counts its transitions in
    them) and those columns.
    """
    from repertoire.learning.features import extract

    if not demos:
        raise ParameterError("pass at least one labelled demonstration to fit on")
    tables, labels = [], []
    for demo in demos:
        if not demo.has("label"):
            raise DemonstrationError(
                f"{demo.name} has no 'label' column; a baseline learns from labelled demonstrations"
            )
        tables.append(extract(demo, window_s=window_s))
        labels.append(np.asarray(demo.column("label")).astype(str))
    common = [c for c in tables[0].columns if all(c in t.columns for t in tables[1:])]
    if not common:
        raise DemonstrationError(
            "the demonstrations share no feature; record them with `repertoire record manip`"
        )
    if len(set(np.concatenate(labels))) < 2:
        raise DemonstrationError(
            "the label column holds a single behavior; a classifier needs "
            "demonstrations of at least two behaviors"
        )
    X = np.vstack([t.select(common) for t in tables])
    return X, np.concatenate(labels), labels, common


class _Baseline(BaseEstimator):
    """Shared plumbing: window, feature columns, and the features of a new demonstration."""

    def __init__(self, window_s: float = 0.2, random_state: int | None = None) -> None:
        self.window_s = window_s  # feature window [s]
        self.random_state = random_state

    def _features(self, demo: Any) -> np.ndarray:
        """The fitted columns of ``demo``'s features; NotFittedError before ``fit``."""
        from repertoire.learning.features import extract

        try:
            check_is_fitted(self, "columns_")
        except SklearnNotFittedError:
            raise NotFittedError(
                f"this {type(self).__name__} is not trained; call fit(demos) first"
            ) from None

        table = extract(demo, window_s=self.window_s)
        lacking = [c for c in self.columns_ if c not in table.columns]
        if lacking:
            raise DemonstrationError(
                f"{demo.name} lacks the features {', '.join(lacking[:4])} "
                "the baseline was trained on; record its channels"
            )
        return table.select(self.columns_)

    columns_: list[str]  # the feature columns of the training data, set by fit


class WindowedForest(_Baseline):
    """A random forest over the windowed features, one decision per sample."""

    def __init__(
        self,
        window_s: float = 0.2,
        n_estimators: int = 150,
        max_depth: int | None = 12,
        random_state: int | None = None,
    ) -> None:
        super().__init__(window_s, random_state)
        self.n_estimators = n_estimators
        self.max_depth = max_depth

    def fit(self, demos: Sequence[Any]) -> WindowedForest:
        """Train on every labelled sample of ``demos``."""
        from sklearn.ensemble import RandomForestClassifier

        X, y, _, self.columns_ = _labelled(demos, self.window_s)
        self.model_ = RandomForestClassifier(
            n_estimators=self.n_estimators,
            max_depth=self.max_depth,
            n_jobs=1,
            class_weight="balanced",
            random_state=self.random_state,
        ).fit(X, y)
        self.labels_ = [str(c) for c in self.model_.classes_]
        self.importances_ = dict(
            zip(self.columns_, map(float, self.model_.feature_importances_), strict=True)
        )
        return self

    def predict(self, demo: Any) -> np.ndarray:
        """The behavior label of every sample."""
        return np.asarray(self.model_.predict(self._features(demo))).astype(str)


class SupervisedHMM(_Baseline):
    """An HMM with one state per behavior, fitted from labels and decoded by Viterbi."""

    def __init__(
        self,
        window_s: float = 0.2,
        components: int = 12,
        min_var: float = 1e-2,
        random_state: int | None = None,
    ) -> None:
        super().__init__(window_s, random_state)
        self.components = components
        self.min_var = min_var

    def fit(self, demos: Sequence[Any]) -> SupervisedHMM:
        """Estimate emissions per behavior and transitions from the labelled sequences."""
        X, y, labels, self.columns_ = _labelled(demos, self.window_s)
        self.mean_, self.scale_ = X.mean(axis=0), X.std(axis=0) + 1e-9
        Z = (X - self.mean_) / self.scale_
        _, _, vt = np.linalg.svd(Z - Z.mean(axis=0), full_matrices=False)
        self.basis_ = vt[: min(self.components, vt.shape[0])].T
        P = Z @ self.basis_
        self.labels_ = sorted(set(y))
        k = len(self.labels_)
        index = {lab: i for i, lab in enumerate(self.labels_)}
        self.means_ = np.array([P[y == lab].mean(axis=0) for lab in self.labels_])
        self.vars_ = np.array([P[y == lab].var(axis=0) for lab in self.labels_]) + self.min_var
        counts = np.zeros((k, k))
        start = np.ones(k)
        for seq in labels:
            s = np.array([index[v] for v in seq])
            np.add.at(counts, (s[:-1], s[1:]), 1.0)
            start[s[0]] += 10.0
        seen = counts > 0
        counts = counts + seen  # add-one smoothing over the transitions ever seen
        counts[~seen] = 1e-6  # never seen: all but impossible (not forbidden)
        self.transmat_ = counts / counts.sum(axis=1, keepdims=True)
        self.startprob_ = start / start.sum()
        return self

    def _log_emission(self, P: np.ndarray) -> np.ndarray:
        """(T, K) Gaussian log densities of each sample under each behavior."""
        diff = P[:, None, :] - self.means_[None]
        return -0.5 * (
            np.sum(diff**2 / self.vars_[None], axis=2)
            + np.sum(np.log(2 * np.pi * self.vars_), axis=1)[None]
        )

    def predict(self, demo: Any) -> np.ndarray:
        """The Viterbi path of behaviors over the whole demonstration."""
        P = ((self._features(demo) - self.mean_) / self.scale_) @ self.basis_
        emit = self._log_emission(P)
        log_a = np.log(self.transmat_)
        T, K = emit.shape
        score = np.log(self.startprob_) + emit[0]
        back = np.zeros((T, K), dtype=np.int64)
        for i in range(1, T):
            cand = score[:, None] + log_a
            back[i] = np.argmax(cand, axis=0)
            score = cand[back[i], np.arange(K)] + emit[i]
        path = np.zeros(T, dtype=np.int64)
        path[-1] = int(np.argmax(score))
        for i in range(T - 1, 0, -1):
            path[i - 1] = back[i, path[i]]
        return np.array(self.labels_, dtype=object)[path].astype(str)


BASELINES: dict[str, type[_Baseline]] = {"forest": WindowedForest, "hmm": SupervisedHMM}
