"""Behavior recognition: feature selection, a multi-class SVM and vote smoothing -> a diagram.

    $ repertoire record manip --task door --seed 1 --out door1.parquet
    $ repertoire record manip --task window --seed 1 --out window1.parquet
    $ repertoire record manip --task household --seed 5 --out household5.parquet

    >>> from repertoire.learning.recognition import BehaviorRecognizer
    >>> from repertoire.learning.recognition_scores import recognition_scores
    >>> model = BehaviorRecognizer(svm="linear", random_state=0)
    >>> model.fit(["door1.parquet", "window1.parquet"]).score("household5.parquet")  # ~0.97
    >>> result = model.recognize("household5.parquet", window=0.3, hits=13 / 15)  # s, fraction
    >>> result.diagram.sequence[:3], recognition_scores(result, "household5.parquet")
    >>> model.save("household.model"); BehaviorRecognizer.load("household.model")

``BehaviorRecognizer`` is a scikit-learn estimator whose input is demonstrations: ``fit``,
``predict``, ``decision_function`` and ``score`` take one demonstration or a sequence of them
(Demonstration objects, Parquet paths, Arrow tables or DataFrames) and work on all their rows.
Training is the paper's pipeline, per sample::

    demonstrations --features.extract (window_s seconds)--> pool X (T, F), labels, demonstration ids
      Pipeline: TreeSelection (decision tree, entropy splits, C4.5-like importances)
                --> StandardScaler --> multi-class SVM (one-against-all linear or RBF,
                    eqs. 6-7, or the Crammer-Singer joint formulation the paper's structural
                    SVM builds on)
      GridSearchCV(Pipeline, C (and gamma) grid, cv=GroupKFold over the demonstrations)

and recognition adds the post-processing (``vote``)::

    raw labels --vote: sliding-window counts (eqs. 8-9) + hit threshold (eq. 10)--> final labels
      --BehaviorDiagram.from_labels, short pauses joined--> diagram

The selection and the scaler are fitted once on all training rows, then frozen in the searched
pipeline (``sklearn.frozen.FrozenEstimator``), so the folds tune the SVM alone: that is the
paper's order (select with the tree, then train the SVM on the selected features) and it keeps
the grid's RBF widths relative to a fixed number of selected columns.

Labels are data: the label set is whatever the training demonstrations' ``label`` column holds,
in order of first appearance. ``extend`` retrains on the stored training features merged with
new demonstrations (the paper adds the window-cleaning behaviors to the door-opening model this
way), so the old labels keep working. Inference uses the SVM's decision function directly
(weights, or support vectors and dual coefficients in one BLAS product), not scikit-learn's
per-estimator predict, which is what makes it fast; the model file is an ``.npz`` archive with a
JSON header and arrays only (no pickle), so loading cannot run code.
"""

from __future__ import annotations

import json
import logging
import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils.validation import check_is_fitted

from repertoire.errors import DemonstrationError, ModelError, NotFittedError, ParameterError
from repertoire.files import atomic_path, provenance
from repertoire.learning.diagram import BehaviorDiagram
from repertoire.learning.features import FEATURES, WINDOW_S, FeatureTable, extract
from repertoire.learning.labelled import (
    as_demonstration,
    as_demonstrations,
    labels_of,
    sample_rate,
    times_of,
)
from repertoire.learning.tree_selection import TreeSelection
from repertoire.learning.vote import (
    MAX_PAUSE,
    MIN_SEGMENT,
    VOTE_HITS,
    VOTE_WINDOW_S,
    check_vote_seconds,
    diagram_of,
    first_appearance,
    post_process,
    vote_samples,
)
from repertoire.validation import (
    check_array,
    check_fields,
    list_of,
    load_npz,
    number,
    obj,
    optional,
    parse_json,
    read_bytes,
    shown,
    string,
)
from repertoire.version import __version__

log = logging.getLogger(__name__)

MODEL_FORMAT = "repertoire.recognizer/2"
#: How ``recognize`` turns per-sample scores into final labels: the paper's vote (the default),
#: or the semi-Markov decoder of the behavior diagram (``learn_decoder``).
DECODERS = ("vote", "diagram")
#: the format before the windows were in seconds (its feature window is in samples)
OLD_FORMAT = "repertoire.recognizer/1"
SVM_KINDS = ("linear", "rbf", "crammer-singer")
#: feature column -> the pool feature that makes it
COLUMN_FEATURE = {c: f.name for f in FEATURES.values() for c in f.columns}
#: parameter grids searched by cross-validation when C (or gamma) is None
C_GRID = {
    "linear": (0.01, 0.1, 1.0, 10.0),
    "crammer-singer": (0.01, 0.1, 1.0, 10.0),
    "rbf": (1.0, 10.0, 100.0),
}
GAMMA_GRID = (0.3, 1.0, 3.0)  # times 1 / n_features (scikit-learn's "auto" on standardized X)
#: signed per-axis features whose sign follows the direction of travel or the world layout
#: (a door opening left or right); the default pool uses their invariant forms instead
#: (norms, tool-axial and tool-lateral parts), after the paper's rule that features must not
#: depend on absolute environmental information
DIRECTIONAL = (
    "velocity",
    "force",
    "torque",
    "angular-velocity",
    "velocity-mean",
    "force-window",
    "torque-window",
    "tool-velocity",
    "tool-angular-velocity",
    "command",
)
DEFAULT_POOL = tuple(name for name in FEATURES if name not in DIRECTIONAL)
#: [s] feature windows are shorter than this (a longer one is an old-style window in samples)
MAX_WINDOW_S = 1.0
RETRAIN = "retrain it with `repertoire learn recognizer` (BehaviorRecognizer.fit(...).save)"


class ModelVersionWarning(UserWarning):
    """A model file was written by another version of the software."""


@dataclass
class Recognition:
    """What recognition found in one demonstration: per-sample labels and the diagram."""

    raw: np.ndarray  # SVM label per sample
    final: np.ndarray  # after the vote
    t: np.ndarray
    diagram: BehaviorDiagram
    missing_features: dict[str, list[str]] = field(default_factory=dict)


# -- input handling ------------------------------------------------------------------------------
def balanced_rows(y: np.ndarray, cap: int) -> np.ndarray:
    """At most ``cap`` evenly spaced rows per class (consecutive rows are near duplicates)."""
    keep = []
    for code in np.unique(y):
        rows = np.flatnonzero(y == code)
        if len(rows) > cap:
            rows = rows[np.linspace(0, len(rows) - 1, cap).round().astype(int)]
        keep.append(rows)
    return np.sort(np.concatenate(keep))


# -- the recognizer ------------------------------------------------------------------------------
class BehaviorRecognizer(BaseEstimator):
    """Per-sample behavior classifier over the feature pool, with the paper's post-processing.

    Fitted attributes: ``labels_`` (behaviors, in order of first appearance), ``features_``
    (the selected feature columns), ``importances_`` (tree importance of every pool column),
    ``params_`` (the SVM's C and gamma), ``cv_score_`` (grouped cross-validation accuracy of
    those, None without a search), ``rate_`` [Hz], ``missing_features_`` (features left out
    for lack of channels), and ``pipeline_``: the fitted scikit-learn Pipeline of the last
    ``fit`` (None for a model read from a file, which keeps the decision function as arrays).
    """

    def __init__(
        self,
        svm: str = "rbf",
        window_s: float = WINDOW_S,
        C: float | None = None,
        gamma: float | None = None,
        cv: int = 3,
        select: bool = True,
        random_state: int | None = None,
        max_samples: int = 4000,
        min_importance: float = 0.0,
        pool: Sequence[str] | None = None,
    ) -> None:
        self.svm = svm  # "linear" | "rbf" (one-against-all, eqs. 6-7) | "crammer-singer"
        self.window_s = window_s  # feature window [s], samples from each demonstration's t
        self.C = C  # SVM penalty; None: chosen by cross-validation
        self.gamma = gamma  # RBF width on standardized features; None: chosen by CV
        self.cv = cv  # folds, grouped by demonstration (< 2: no CV, defaults C=1, gamma=1/F)
        self.select = select  # decision-tree feature selection (else every pool column)
        self.random_state = random_state
        self.max_samples = max_samples  # training rows (balanced per class, evenly spaced)
        self.min_importance = min_importance  # select columns whose tree importance exceeds it
        self.pool = pool  # features to select from; None: DEFAULT_POOL (the whole pool: FEATURES)

    def __sklearn_tags__(self) -> Any:
        """Inputs are demonstrations (their label columns are the targets), not arrays."""
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        return tags

    # -- training --------------------------------------------------------------------------------
    def fit(self, demos: Any) -> BehaviorRecognizer:
        """Learn from labelled demonstrations; the label set is what their label columns hold.

        ``demos``: one demonstration or a sequence of them (Demonstration, Parquet path, Arrow
        table or DataFrame). Each is one group of the cross-validation.
        """
        self._check_params()
        X, y, groups, columns, missing, rates = self._tables(demos)
        self._train_X, self._train_y, self._train_groups = X, y, groups
        self._train_columns = columns
        self.missing_features_ = missing
        self.rate_ = float(np.median(rates))
        self._train(first_appearance(y))
        return self

    def extend(self, demos: Any) -> BehaviorRecognizer:
        """Retrain on the stored training data merged with new demonstrations (new behaviors)."""
        self._check_fitted()
        X, y, groups, columns, missing, _rates = self._tables(demos)
        shared = [c for c in self._train_columns if c in set(columns)]
        if not shared:
            raise DemonstrationError(
                "the new demonstrations share no feature column with the "
                "model's training data; record them with the same channels"
            )
        dropped = [c for c in self._train_columns if c not in set(columns)]
        if dropped:
            log.warning(
                "new demonstrations lack %d feature columns of the model (%s); "
                "retraining without them",
                len(dropped),
                ", ".join(dropped[:6]),
            )
        old = [self._train_columns.index(c) for c in shared]
        new = [columns.index(c) for c in shared]
        start = int(self._train_groups.max()) + 1 if len(self._train_groups) else 0
        self._train_X = np.vstack([self._train_X[:, old], X[:, new]])
        self._train_y = np.concatenate([self._train_y, y])
        self._train_groups = np.concatenate([self._train_groups, groups + start])
        self._train_columns = shared
        for name, chans in missing.items():
            self.missing_features_[name] = sorted(
                set(self.missing_features_.get(name, [])) | set(chans)
            )
        self._train(first_appearance(y, self.labels_))
        return self

    def _check_params(self) -> None:
        if self.svm not in SVM_KINDS:
            raise ParameterError(
                f"unknown svm {shown(self.svm)}; pick one of {', '.join(SVM_KINDS)}", param="svm"
            )
        if not _real(self.window_s) or not 0 < self.window_s < MAX_WINDOW_S:
            raise ParameterError(
                f"feature window must be a number of seconds in (0, {MAX_WINDOW_S:g}), got "
                f"{shown(self.window_s)}; it is in seconds, not samples: the paper's 10 samples "
                f"at 50 Hz are {WINDOW_S:g}",
                param="window_s",
            )
        for name in ("C", "gamma"):
            value = getattr(self, name)
            if value is not None and not (_real(value) and value > 0):
                raise ParameterError(
                    f"{name} must be a positive number or None (chosen by "
                    f"cross-validation), got {shown(value)}",
                    param=name,
                )
        if not _real(self.max_samples) or self.max_samples < 10:
            raise ParameterError(
                f"max_samples must be >= 10, got {shown(self.max_samples)}", param="max_samples"
            )

    def _tables(
        self, demos: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], dict[str, list[str]], list[float]]:
        """Pool features of every demonstration on their shared columns, labels and groups."""
        demos = as_demonstrations(demos)
        if not demos:
            raise DemonstrationError(
                "no demonstrations to train on; pass at least one labelled demonstration"
            )
        tables: list[FeatureTable] = []
        labels: list[np.ndarray] = []
        missing: dict[str, list[str]] = {}
        rates: list[float] = []
        pool = list(self.pool) if self.pool is not None else DEFAULT_POOL
        for demo in demos:
            labels.append(labels_of(demo))
            table = extract(demo, window_s=float(self.window_s), features=pool)
            if not table.columns:
                raise DemonstrationError(
                    f"{demo.name} has none of the channels any feature needs (e.g. ee.x/y/z, "
                    "ee.vx/vy/vz, wrench.fx/fy/fz); record it with `repertoire record manip`"
                )
            tables.append(table)
            rates.append(sample_rate(demo))
            for name, chans in table.missing.items():
                missing[name] = sorted(set(missing.get(name, [])) | set(chans))
        columns = [c for c in tables[0].columns if all(c in t.columns for t in tables[1:])]
        for name in {COLUMN_FEATURE[c] for t in tables for c in t.columns} - {
            COLUMN_FEATURE[c] for c in columns
        }:
            missing.setdefault(name, ["(absent from some demonstrations)"])
        if missing:
            log.warning(
                "features unavailable (missing channels): %s",
                "; ".join(f"{n}: {', '.join(c)}" for n, c in missing.items()),
            )
        if max(rates) > 1.1 * min(rates):
            log.info(
                "training demonstrations have different rates (%s Hz); the feature "
                "window is in seconds, so they share one model",
                ", ".join(f"{r:g}" for r in rates),
            )
        X = np.vstack([t.select(columns) for t in tables]).astype(np.float32)
        y = np.concatenate(labels)
        groups = np.concatenate([np.full(len(t.X), k) for k, t in enumerate(tables)])
        return X, y, groups, columns, missing, rates

    def _svm(self) -> Any:
        """The unfitted scikit-learn SVM for ``self.svm`` (C and gamma are set by the search)."""
        from sklearn.multiclass import OneVsRestClassifier
        from sklearn.svm import SVC, LinearSVC

        if self.svm == "rbf":
            return OneVsRestClassifier(SVC(kernel="rbf", class_weight="balanced", cache_size=500))
        multi = "crammer_singer" if self.svm == "crammer-singer" else "ovr"
        return LinearSVC(
            multi_class=multi,
            class_weight="balanced",
            max_iter=5000,
            dual="auto",
            random_state=self.random_state,
        )

    def _svm_key(self, name: str) -> str:
        """The pipeline parameter of the SVM's ``C`` or ``gamma``."""
        return f"svm__estimator__{name}" if self.svm == "rbf" else f"svm__{name}"

    def _grid(self, width: int) -> list[dict[str, float]]:
        """The (C, gamma) candidates: the C_GRID x GAMMA_GRID / width, or the values given."""
        c_grid = (self.C,) if self.C is not None else C_GRID[self.svm]
        g_grid = (
            ((self.gamma,) if self.gamma is not None else tuple(g / width for g in GAMMA_GRID))
            if self.svm == "rbf"
            else (None,)
        )
        return [
            {"C": float(c), **({"gamma": float(g)} if g is not None else {})}
            for c in c_grid
            for g in g_grid
        ]

    def _train(self, labels: list[str]) -> None:
        """Select, standardize, search the SVM's parameters and fit it, on the stored data."""
        if len(labels) < 2:
            raise DemonstrationError(
                f"the training labels hold a single behavior ({labels[0]!r}); add "
                "demonstrations of at least one other behavior"
            )
        from sklearn.frozen import FrozenEstimator
        from sklearn.pipeline import Pipeline
        from sklearn.preprocessing import StandardScaler

        code = {name: k for k, name in enumerate(labels)}
        y = np.array([code[v] for v in self._train_y])
        rows = balanced_rows(y, max(1, int(self.max_samples) // len(labels)))
        X = self._train_X[rows].astype(float)
        y, groups = y[rows], self._train_groups[rows]
        columns = self._train_columns
        selection = TreeSelection(
            self.min_importance, select=self.select, random_state=self.random_state
        ).fit(X, y)
        self.importances_ = {
            c: float(v) for c, v in zip(columns, selection.feature_importances_, strict=True)
        }
        self.features_ = [columns[k] for k in np.flatnonzero(selection.support_)]
        self.labels_ = labels
        scaler = StandardScaler().fit(selection.transform(X))
        pipeline = Pipeline(
            [
                ("select", FrozenEstimator(selection)),
                ("scale", FrozenEstimator(scaler)),
                ("svm", self._svm()),
            ]
        )
        self.params_, self.cv_score_ = self._search(pipeline, X, y, groups)
        pipeline.set_params(**{self._svm_key(k): v for k, v in self.params_.items()})
        pipeline.fit(X, y)
        self.pipeline_ = pipeline
        self._mean, self._scale = scaler.mean_, scaler.scale_
        self._decision_from(pipeline.named_steps["svm"], pipeline[:-1].transform(X))
        log.info(
            "trained %s SVM on %d rows, %d of %d feature columns, labels %s, params %s, cv %.3f",
            self.svm,
            len(y),
            len(self.features_),
            len(columns),
            labels,
            self.params_,
            self.cv_score_ if self.cv_score_ is not None else float("nan"),
        )

    def _search(
        self, pipeline: Any, X: np.ndarray, y: np.ndarray, groups: np.ndarray
    ) -> tuple[dict[str, float], float | None]:
        """The SVM's parameters by cross-validation grouped by demonstration, and its accuracy.

        A single candidate (C, and for RBF gamma, given) needs no search; fewer than two
        demonstrations (or ``cv`` < 2) cannot be split, and C = 1, gamma = 1 / width are used.
        """
        width = len(self.features_)
        grid = self._grid(width)
        folds = min(int(self.cv), len(np.unique(groups)))
        if len(grid) == 1:
            return grid[0], None
        if folds < 2:
            default = {"C": float(self.C or 1.0)}
            if self.svm == "rbf":
                default["gamma"] = float(self.gamma or 1.0 / width)
            return default, None
        from sklearn.model_selection import GridSearchCV, GroupKFold

        # one single-point grid per candidate, so they are tried (and ties broken) in order
        candidates = [{self._svm_key(k): [v] for k, v in p.items()} for p in grid]
        search = GridSearchCV(
            pipeline, candidates, cv=GroupKFold(n_splits=folds), refit=False, error_score="raise"
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # convergence chatter of the weak grid corners
            search.fit(X, y, groups=groups)
        best = int(search.best_index_)
        return grid[best], float(search.cv_results_["mean_test_score"][best])

    def _decision_from(self, estimator: Any, Z: np.ndarray) -> None:
        """Keep the decision function as arrays: W, b, or support vectors and dual coefficients."""
        if self.svm == "rbf":
            support = np.unique(np.concatenate([e.support_ for e in estimator.estimators_]))
            where = {int(r): k for k, r in enumerate(support)}
            dual = np.zeros((len(support), len(estimator.estimators_)))
            for j, e in enumerate(estimator.estimators_):
                dual[[where[int(r)] for r in e.support_], j] = e.dual_coef_[0]
            self._support = Z[support]
            self._dual = dual
            self._bias = np.array([float(e.intercept_[0]) for e in estimator.estimators_])
            self._gamma = float(estimator.estimators_[0].gamma)
        else:
            self._support = None
            self._dual = estimator.coef_.T.copy()
            self._bias = estimator.intercept_.astype(float).copy()
            self._gamma = 0.0

    # -- inference -------------------------------------------------------------------------------
    def _check_fitted(self) -> None:
        """NotFittedError (scikit-learn's, and a RepertoireError) unless trained or loaded."""
        try:
            check_is_fitted(self, "labels_")
        except SklearnNotFittedError:
            raise NotFittedError(
                f"this {type(self).__name__} is not trained; call fit(demos) "
                "or BehaviorRecognizer.load(path)"
            ) from None

    def standardized_features(self, demo: Any) -> tuple[np.ndarray, dict[str, list[str]]]:
        """Standardized selected features (T, len(features_)) of one demonstration.

        Also returns the features whose channels the demonstration lacks; their columns sit at
        the training mean (0), so recognition still runs on the others.
        """
        self._check_fitted()
        demo = as_demonstration(demo)
        needed = list(dict.fromkeys(COLUMN_FEATURE[c] for c in self.features_))
        table = extract(demo, window_s=float(self.window_s), features=needed)
        present = [c for c in self.features_ if c in set(table.columns)]
        if not present:
            chans = sorted({ch for n in needed for ch in FEATURES[n].channels})
            raise DemonstrationError(
                f"{demo.name} has none of the channels the model needs ({', '.join(chans)}); "
                "record it with those channels or train a model on the ones it has"
            )
        Z = np.zeros((len(demo), len(self.features_)))  # a missing column sits at its mean
        index = {c: k for k, c in enumerate(table.columns)}
        for k, column in enumerate(self.features_):
            if column in index:
                Z[:, k] = (table.X[:, index[column]] - self._mean[k]) / self._scale[k]
        if table.missing:
            log.warning(
                "%s lacks channels of the model's features %s; those columns are held "
                "at their training mean (train on matching demonstrations to do better)",
                demo.name,
                ", ".join(table.missing),
            )
        return Z, table.missing

    def decision_from_features(self, Z: np.ndarray) -> np.ndarray:
        """SVM scores (T, n_labels) of standardized features (eq. 7's f_i(x)), vectorized."""
        self._check_fitted()
        if self._support is None:
            scores = Z @ self._dual + self._bias
        else:
            scores = np.empty((len(Z), self._dual.shape[1]))
            sv_sq = np.einsum("sd,sd->s", self._support, self._support)
            for lo in range(0, len(Z), 2048):
                block = Z[lo : lo + 2048]
                dist = (
                    np.einsum("td,td->t", block, block)[:, None]
                    + sv_sq
                    - 2.0 * block @ self._support.T
                )
                scores[lo : lo + 2048] = (
                    np.exp(-self._gamma * np.maximum(dist, 0.0)) @ self._dual + self._bias
                )
        if scores.shape[1] == 1:  # two labels: one binary decision
            scores = np.hstack([-scores, scores])
        return scores

    def _labels_from(self, scores: np.ndarray) -> np.ndarray:
        """The label of the largest decision function per row (eq. 7)."""
        return np.asarray(self.labels_)[np.argmax(scores, axis=1)]

    def decision_function(self, demos: Any) -> np.ndarray:
        """SVM scores (rows, n_labels) of every row of the demonstrations, concatenated."""
        self._check_fitted()
        return np.vstack(
            [
                self.decision_from_features(self.standardized_features(d)[0])
                for d in as_demonstrations(demos)
            ]
        )

    def predict(self, demos: Any) -> np.ndarray:
        """Raw per-sample labels of one demonstration or several (concatenated in order)."""
        return self._labels_from(self.decision_function(demos))

    def score(self, demos: Any) -> float:
        """Frame accuracy of the raw labels over every row of labelled demonstrations."""
        self._check_fitted()
        demos = as_demonstrations(demos)
        truth = np.concatenate([labels_of(d) for d in demos])
        return float(np.mean(self.predict(demos) == truth))

    def recognize(
        self,
        demo: Any,
        window: float = VOTE_WINDOW_S,
        hits: float = VOTE_HITS,
        compensate: bool = True,
        max_pause: float = MAX_PAUSE,
        min_segment: float = MIN_SEGMENT,
        decoder: str = "vote",
    ) -> Recognition:
        """Raw labels, voted final labels and the behavior diagram of one demonstration.

        ``window`` [s] and ``hits`` (a fraction of the window, the paper's 13/15 by default) are
        the vote's; they become samples from the demonstration's own ``t`` (``vote_samples``).
        The raw labels are post-processed by ``post_process``. ``compensate`` undoes the vote's
        delay (see ``vote``); a whole recorded demonstration is recognised offline, so it is on
        by default; pass False for the online behaviour. After the vote, a stand-still shorter
        than ``max_pause`` [s] between two segments of the same behavior is a hesitation inside
        that behavior, not a step of the task, and is joined with them; 0 keeps every pause,
        which is the paper's post-processing alone. Before that, a final segment shorter than
        ``min_segment`` [s] is given to a neighbour (``vote.absorb_short``; 0 keeps them all).

        ``decoder="diagram"`` decides the final labels instead by the semi-Markov decoder of
        the behavior diagram (``learn_decoder`` first; ``learning.decoding``): the calibrated
        scores, the transitions and the durations seen in training; pauses are then joined as
        after the vote. The vote stays the default: on held-out demonstrations the decoder
        was not better (docs/decoding.md).
        """
        self._check_fitted()
        if decoder not in DECODERS:
            raise ParameterError(
                f"unknown decoder {shown(decoder)}; use one of {', '.join(DECODERS)}",
                param="decoder",
            )
        if decoder == "diagram" and getattr(self, "decoder_", None) is None:
            raise ParameterError(
                "this recognizer has no diagram decoder; learn it with --decoder "
                "(BehaviorRecognizer.learn_decoder), or use the vote",
                param="decoder",
            )
        demo = as_demonstration(demo)
        check_vote_seconds(window, hits)
        samples, hit_samples = vote_samples(times_of(demo), window, hits)
        if samples > len(demo):
            raise ParameterError(
                f"vote window {window:g} s ({samples} samples) is longer than {demo.name} "
                f"({len(demo)} samples); use a shorter --window",
                param="window",
            )
        Z, missing = self.standardized_features(demo)
        scores = self.decision_from_features(Z)
        raw = self._labels_from(scores)
        t = times_of(demo)
        if decoder == "diagram":
            decoded = self.decoder_.decode(self.calibrator_.predict_log_proba(scores), t)
            final, diagram = diagram_of(raw, decoded, t, max_pause, demo.meta.get("task"))
        else:
            final, diagram = post_process(
                raw,
                t,
                window,
                hits,
                self.labels_,
                compensate,
                max_pause,
                demo.meta.get("task"),
                min_segment=min_segment,
            )
        diagram.meta.update(
            {
                "decoder": decoder,
                "svm": self.svm,
                "vote_window_s": float(window),
                "hits": round(float(hits), 4),
                "vote_samples": f"{hit_samples}/{samples}",
                "compensated": bool(compensate),
                "labels": list(self.labels_),
                "source": demo.name,
                **provenance(),
                "max_pause": float(max_pause),
                "min_segment": float(min_segment),
            }
        )
        return Recognition(
            raw=raw,
            final=final,
            t=t,
            diagram=diagram,
            missing_features={**self.missing_features_, **missing},
        )

    def learn_decoder(self, demos: Any, folds: int = 5) -> BehaviorRecognizer:
        """Learn the diagram decoder (``recognize(..., decoder="diagram")``) from ``demos``.

        ``demos`` are the training demonstrations: the scores are calibrated out of fold (the
        recognizer refitted ``folds`` times with its chosen parameters, so it costs ``folds``
        more SVM fits) and the transitions and durations are read from their labels and ``t``
        (``decoding.learn_decoding``). Kept in the model file.
        """
        from repertoire.learning.decoding import learn_decoding

        self._check_fitted()
        self.calibrator_, self.decoder_ = learn_decoding(self, as_demonstrations(demos), folds)
        return self

    # -- persistence -----------------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the model (parameters, decision function, training data) atomically as npz."""
        self._check_fitted()
        header = {
            "format": MODEL_FORMAT,
            **provenance(),
            "params": self.get_params(),
            "labels": self.labels_,
            "features": self.features_,
            "missing_features": self.missing_features_,
            "importances": self.importances_,
            "cv_score": self.cv_score_,
            "svm_params": self.params_,
            "rate": self.rate_,
            "gamma": self._gamma,
            "train_columns": self._train_columns,
        }
        arrays = {
            "header": np.array(json.dumps(header)),
            "mean": self._mean,
            "scale": self._scale,
            "dual": self._dual,
            "bias": self._bias,
            "train_X": self._train_X,
            "train_y": self._train_y.astype(str),
            "train_groups": self._train_groups,
        }
        if self._support is not None:
            arrays["support"] = self._support
        if getattr(self, "decoder_", None) is not None:
            arrays |= {f"calibrator.{k}": v for k, v in self.calibrator_.to_arrays().items()}
            arrays |= {f"decoder.{k}": v for k, v in self.decoder_.to_arrays().items()}
        path = Path(path)
        with atomic_path(path) as tmp, tmp.open("wb") as handle:
            np.savez_compressed(handle, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> BehaviorRecognizer:
        """Read a model written by ``save``; ModelError (one line, saying what to do) if not.

        The format is ``repertoire.recognizer/2`` (windows in seconds); a ``/1`` file (feature
        window in samples) still loads, its window converted to seconds with the rate it records
        (``_upgraded``). A file of another format, or one with parts missing, raises ModelError
        asking to retrain.
        """
        path = Path(path)
        hint = "pass a model written by BehaviorRecognizer.save"
        data = read_bytes(
            path,
            what="model file",
            error=ModelError,
            limit=MAX_MODEL_BYTES,
            hint="train one with BehaviorRecognizer.fit(...).save(path)",
        )
        try:
            arrays = load_npz(data, source=str(path), error=ModelError)
        except ModelError:
            raise ModelError(f"{path} is not a behavior-recognition model; {hint}") from None
        raw = arrays.pop("header", None)
        if raw is None or raw.dtype.kind != "U" or raw.ndim != 0:
            raise ModelError(f"{path} is not a behavior-recognition model; {hint}")
        text = str(raw[()])
        if len(text) > MAX_HEADER_CHARS:
            raise ModelError(
                f"{path}: the model header is {len(text)} characters, at most "
                f"{MAX_HEADER_CHARS}; {RETRAIN}"
            )
        header = parse_json(text, source=f"{path}: the model header", error=ModelError)
        if isinstance(header, dict) and header.get("format") == OLD_FORMAT:
            header = _upgraded(header, str(path))
        if not isinstance(header, dict) or header.get("format") != MODEL_FORMAT:
            found = shown(header.get("format")) if isinstance(header, dict) else "?"
            raise ModelError(
                f"{path} is not a {MODEL_FORMAT} model (format {found}); {hint}, or {RETRAIN}"
            )
        parts = {
            prefix: {k[len(prefix) :]: arrays.pop(k) for k in list(arrays) if k.startswith(prefix)}
            for prefix in ("calibrator.", "decoder.")
        }
        model = _model_from(cls, header, arrays, str(path))
        if parts["decoder."] or parts["calibrator."]:
            from repertoire.learning.calibration import ScoreCalibrator
            from repertoire.learning.decoding import DiagramDecoder

            model.calibrator_ = ScoreCalibrator.from_arrays(
                parts["calibrator."], source=f"{path}: the calibrator"
            )
            model.decoder_ = DiagramDecoder.from_arrays(
                parts["decoder."], source=f"{path}: the diagram decoder"
            )
        software = header.get("software")
        if software != f"robot-repertoire {__version__}":
            warnings.warn(
                f"{path} was written by {shown(software)}, this is robot-repertoire "
                f"{__version__}; retrain it if recognition looks wrong",
                ModelVersionWarning,
                stacklevel=2,
            )
        return model


def _real(value: Any) -> bool:
    """A finite real number (not a boolean, not a string)."""
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool)
        and math.isfinite(value)
    )


#: Largest recognition model file read (1 GiB): models with their training data are a few MB.
MAX_MODEL_BYTES = 1024 * 1024 * 1024
#: Longest model header (16 MiB of JSON): ours is a few KB.
MAX_HEADER_CHARS = 16 * 1024 * 1024

_HEADER_CHECKS = {
    "params": obj(),
    "labels": list_of(string()),
    "features": list_of(string()),
    "missing_features": obj(),
    "importances": obj(),
    "cv_score": optional(number()),
    "svm_params": obj(),
    "rate": number(positive=True),
    "gamma": number(minimum=0.0),
    "train_columns": list_of(string()),
    "software": optional(string()),
}


def _model_from(
    cls: type[BehaviorRecognizer], header: dict[str, Any], arrays: dict[str, np.ndarray], path: str
) -> BehaviorRecognizer:
    """A recognizer rebuilt from a model file's header and arrays, each checked first.

    ModelError (one line, naming the field) for a missing part, a wrong type, an unknown
    feature name, an array of the wrong rank or length, non-finite numbers or zero scales.
    """
    where = f"{path}: header"
    missing = [key for key in _HEADER_CHECKS if key != "software" and key not in header]
    if missing:
        raise ModelError(
            f"{path} is an incomplete {MODEL_FORMAT} model (no {missing[0]!r}); {RETRAIN}"
        )
    try:
        check_fields(header, _HEADER_CHECKS, where, ModelError)
    except ModelError as error:
        raise ModelError(f"{error}; {RETRAIN}") from None
    params = header["params"]
    known = cls().get_params()
    for key in params:
        if key not in known:
            raise ModelError(f"{where}: params holds an unknown parameter {shown(key)}; {RETRAIN}")
    model = cls(**params)
    try:
        model._check_params()
        if model.pool is not None:
            unknown = [f for f in model.pool if not isinstance(f, str) or f not in FEATURES]
            if unknown:
                raise ParameterError(f"pool names an unknown feature {shown(unknown[0])}")
    except (ParameterError, TypeError, ValueError, OverflowError) as error:
        reason = str(error)[:120] if isinstance(error, ParameterError) else "not a number"
        raise ModelError(f"{where}: params: {reason}; {RETRAIN}") from None
    labels, features = header["labels"], header["features"]
    if not labels or len(set(labels)) != len(labels):
        raise ModelError(
            f"{where}: labels must be distinct behavior names, at least one; {RETRAIN}"
        )
    for name in features:
        if name not in COLUMN_FEATURE:
            raise ModelError(
                f"{where}: features names {shown(name)}, which is no feature column of this "
                f"software; {RETRAIN}"
            )
    for name in ("mean", "scale", "dual", "bias", "train_X", "train_y", "train_groups"):
        if name not in arrays:
            raise ModelError(
                f"{path} is an incomplete {MODEL_FORMAT} model (no {name!r}); {RETRAIN}"
            )
    n_features, n_labels = len(features), len(labels)
    try:
        mean = check_array(arrays["mean"], path, "mean", ModelError, shape=(n_features,))
        scale = check_array(
            arrays["scale"], path, "scale", ModelError, shape=(n_features,), nonzero=True
        )
        dual = check_array(arrays["dual"], path, "dual", ModelError, ndim=2)
        if dual.shape[1] not in (n_labels, 1) or (n_labels > 2 and dual.shape[1] != n_labels):
            raise ModelError(f"{path}: dual has {dual.shape[1]} columns for {n_labels} labels")
        bias = check_array(arrays["bias"], path, "bias", ModelError, shape=(dual.shape[1],))
        support = arrays.get("support")
        if support is not None:
            support = check_array(
                support, path, "support", ModelError, shape=(dual.shape[0], n_features)
            )
            if not header["gamma"] > 0:
                raise ModelError(f"{path}: header gamma must be > 0 for an RBF model")
        elif dual.shape[0] != n_features:
            raise ModelError(
                f"{path}: dual has {dual.shape[0]} rows for {n_features} features (and no "
                "support vectors)"
            )
        train_X = check_array(
            arrays["train_X"],
            path,
            "train_X",
            ModelError,
            shape=(None, len(header["train_columns"])),
        )
        rows = len(train_X)
        train_y = check_array(
            arrays["train_y"], path, "train_y", ModelError, shape=(rows,), numeric=False
        )
        if train_y.dtype.kind != "U":
            raise ModelError(f"{path}: train_y must hold label strings, got {train_y.dtype}")
        groups = check_array(
            arrays["train_groups"], path, "train_groups", ModelError, shape=(rows,)
        )
        if groups.dtype.kind not in "iu":
            raise ModelError(f"{path}: train_groups must hold integers, got {groups.dtype}")
    except ModelError as error:
        raise ModelError(f"{error}; {RETRAIN}") from None
    model.labels_ = list(labels)
    model.features_ = list(features)
    model.missing_features_ = dict(header["missing_features"])
    model.importances_ = dict(header["importances"])
    model.cv_score_ = header["cv_score"]
    model.params_ = dict(header["svm_params"])
    model.rate_ = float(header["rate"])
    model.pipeline_ = None
    model._gamma = float(header["gamma"])
    model._train_columns = list(header["train_columns"])
    model._mean, model._scale = mean.astype(float), scale.astype(float)
    model._dual, model._bias = dual.astype(float), bias.astype(float)
    model._support = None if support is None else support.astype(float)
    model._train_X, model._train_y, model._train_groups = train_X, train_y, groups
    return model


def _upgraded(header: dict[str, Any], path: str) -> dict[str, Any]:
    """A ``repertoire.recognizer/1`` header as a ``/2`` one: its feature window in samples
    becomes seconds at the training rate the file records; ModelError if it records none."""
    header = {**header, "format": MODEL_FORMAT}
    if not isinstance(header.get("params"), dict):
        return header  # the field checks of _model_from name what is wrong
    params = dict(header["params"])
    rate: Any = header.get("rate")
    if "window" in params:
        window: Any = params.pop("window")
        if not (_real(rate) and rate > 0 and _real(window) and window > 0):
            raise ModelError(
                f"{path} is a {OLD_FORMAT} model whose feature window ({shown(window)} samples) "
                f"cannot be turned into seconds without its training rate; {RETRAIN}"
            )
        params["window_s"] = float(window) / float(rate)
    header["params"] = params
    header["format"] = MODEL_FORMAT
    return header
