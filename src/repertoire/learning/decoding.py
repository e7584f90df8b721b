"""Decoding per-sample behavior probabilities with the behavior diagram's transitions and durations.

    >>> from repertoire.learning.decoding import DiagramDecoder, learn_decoding
    >>> decoder = DiagramDecoder().fit([labels_of(d) for d in train], [times_of(d) for d in train])
    >>> calibrator, decoder = learn_decoding(model, train)  # both, for a fitted recognizer
    >>> final = decoder.decode(calibrator.predict_log_proba(scores), t)   # (T,) behavior labels
    >>> DiagramDecoder.from_arrays(decoder.to_arrays())                   # what a model file keeps

The paper turns the SVM's per-sample labels into final labels with a sliding-window vote
(``vote``). This is the alternative the recognition issue asks for: a semi-Markov model of the
task, learned from the training demonstrations' label sequences and time stamps, decoded by
Viterbi over the calibrated per-sample log-probabilities (``calibration.ScoreCalibrator``)::

    training labels, t --segments--> start counts, transition counts (the diagram's edges),
                                      per-behavior durations [s] -> log-normal per behavior
    log p(behavior | x_i), t_i --x dt_i / evidence_time, / prior--> evidence per time bin
      --semi-Markov Viterbi (one segment = one behavior for d bins, d <= max_bins_)--> labels

What makes it rate independent: everything is in seconds. A sample's log-probability counts
``dt / evidence_time`` times (the time it stands for, over the time one independent look at the
behavior takes: the feature windows overlap, so neighbouring samples are not independent
evidence); evidence is summed into fixed bins of ``resolution`` seconds (segment boundaries
lie on bin edges); durations are densities over seconds. The same demonstration sampled at
50 Hz and at 400 Hz therefore gives the same evidence per bin and decodes to the same segments.

Transitions never seen in training keep the probability ``transition_floor`` (penalised, not
forbidden: the household task chains the window and door behaviors in an order no training
demonstration shows); so do start behaviors. Duration spreads (of the log-duration) are shrunk
towards the pooled spread by ``prior_count`` pseudo-segments and floored at ``min_log_sd``, so
a behavior seen in few segments does not get a needle-sharp duration. A segment is at least
``min_bins_`` bins long (the shorter of ``shortest_fraction`` of the shortest one seen and the
0.1 % quantile of its durations) and at most ``max_bins_`` (twice the longest seen, or
``max_duration``); a longer stay is decoded as consecutive pieces of one behavior (the
self-transition has the floor's probability), which join in the labels. Each piece pays its
own duration density, so a ``max_duration`` well below a behavior's usual durations blurs
its boundaries; the default bound only caps the cost.

Cost: O(bins x max_bins x behaviors), a few NumPy calls per bin and behavior; a 10-minute
recording at 500 Hz (30 000 bins of 20 ms, 6-8 behaviors) decodes in 2-6 s
(``benchmarks/check_decoding.py``).
The state is plain arrays (``to_arrays`` / ``from_arrays``) for the recognizer's npz file.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils.validation import check_is_fitted

from repertoire.errors import ModelError, NotFittedError, ParameterError
from repertoire.learning.calibration import ScoreCalibrator, out_of_fold_scores
from repertoire.validation import check_array, check_number

log = logging.getLogger(__name__)

#: the float parameters a decoder's arrays store (``to_arrays``), in ``__init__`` order
_FLOAT_PARAMS = (
    "evidence_time",
    "transition_floor",
    "min_log_sd",
    "prior_count",
    "shortest_fraction",
    "resolution",
)
#: bin index tolerance: a sample at t0 + k * resolution (up to rounding) lies in bin k
_BIN_EPS = 1e-6
#: the longest segment piece: this many times the longest one of its behavior seen in training
_LONGEST_FACTOR = 2.0
#: ... or, for a behavior never seen, this quantile of the pooled durations (z of 0.999)
_QUANTILE_Z = 3.09


class DiagramDecoder(BaseEstimator):
    """Semi-Markov Viterbi decoding of behavior log-probabilities, with durations in seconds.

    Fitted attributes: ``classes_`` (behaviors, the log-probabilities' column order),
    ``log_start_`` (k,), ``log_trans_`` (k, k) (row: from, column: to; the diagonal is the
    continuation of a stay longer than one piece), ``log_prior_`` (k,) (fraction of training
    time), ``duration_mu_`` and ``duration_sigma_`` (k,) (log-normal of the duration [s]),
    ``segment_counts_`` (k,) (training segments per behavior) and ``max_bins_`` (k,) (longest
    segment piece, in bins of ``resolution``).
    """

    def __init__(
        self,
        evidence_time: float = 0.1,
        transition_floor: float = 1e-3,
        min_log_sd: float = 0.3,
        prior_count: float = 2.0,
        shortest_fraction: float = 0.5,
        resolution: float = 0.02,
        max_duration: float | None = None,
        divide_prior: bool = True,
    ) -> None:
        self.evidence_time = evidence_time  # [s] a sample counts dt / evidence_time times
        self.transition_floor = transition_floor  # probability of a transition never seen
        self.min_log_sd = min_log_sd  # floor of the spread of log-durations
        self.prior_count = prior_count  # pseudo-segments shrinking spreads to the pooled one
        self.shortest_fraction = shortest_fraction  # of the shortest segment seen: a minimum
        self.resolution = resolution  # [s] time bin; segment boundaries lie on bin edges
        self.max_duration = max_duration  # [s] longest segment piece; None: from training
        self.divide_prior = divide_prior  # posteriors / training prior (scaled likelihoods)

    def _check_params(self) -> None:
        where = "DiagramDecoder"
        check_number(self.evidence_time, where, "evidence_time", ParameterError, positive=True)
        check_number(
            self.transition_floor,
            where,
            "transition_floor",
            ParameterError,
            positive=True,
            maximum=0.5,
            hint="it is the probability of a transition never seen in training",
        )
        check_number(self.min_log_sd, where, "min_log_sd", ParameterError, positive=True)
        check_number(self.prior_count, where, "prior_count", ParameterError, minimum=0.0)
        check_number(
            self.shortest_fraction,
            where,
            "shortest_fraction",
            ParameterError,
            minimum=0.0,
            maximum=1.0,
        )
        check_number(self.resolution, where, "resolution", ParameterError, positive=True)
        if self.max_duration is not None:
            check_number(self.max_duration, where, "max_duration", ParameterError, positive=True)
            if self.max_duration < self.resolution:
                raise ParameterError(
                    f"max_duration {self.max_duration} s is shorter than one bin "
                    f"({self.resolution} s); use a longer one or None",
                    param="max_duration",
                )
        if not isinstance(self.divide_prior, bool | np.bool_):
            raise ParameterError(
                f"divide_prior must be True or False, got {self.divide_prior!r}",
                param="divide_prior",
            )

    # -- training --------------------------------------------------------------------------------
    def fit(
        self,
        labels: Sequence[Sequence[str] | np.ndarray],
        t: Sequence[Sequence[float] | np.ndarray],
        classes: Sequence[str] | None = None,
    ) -> DiagramDecoder:
        """Learn starts, transitions and durations from labelled demonstrations.

        ``labels``: one per-sample label array per demonstration; ``t``: their time stamps [s]
        (any rate). ``classes``: the behaviors in the order of the log-probabilities' columns
        (the recognizer's ``labels_``); default: the labels in order of first appearance.
        """
        self._check_params()
        if isinstance(labels, np.ndarray) and labels.ndim == 1 and labels.dtype.kind in "US":
            labels = [labels]  # one demonstration's labels
            t = [np.asarray(t, dtype=float)]
        if len(labels) == 0 or len(labels) != len(t):
            raise ParameterError(
                f"{len(labels)} label sequences and {len(t)} time sequences; pass one of each "
                "per training demonstration"
            )
        seqs = [np.asarray(y).astype(str) for y in labels]
        times = [
            _times(tt, len(y), f"t[{i}]") for i, (y, tt) in enumerate(zip(seqs, t, strict=True))
        ]
        seen = list(dict.fromkeys(np.concatenate(seqs).tolist()))
        order = [str(c) for c in classes] if classes is not None else seen
        if len(set(order)) != len(order) or len(order) < 2:
            raise ParameterError(
                f"classes must be two or more distinct behaviors, got {order}; pass the "
                "recognizer's labels_"
            )
        unknown = [c for c in seen if c not in set(order)]
        if unknown:
            raise ParameterError(
                f"the training labels hold {unknown[0]!r}, which is not among the classes "
                f"{', '.join(order)}; pass the recognizer's labels_"
            )
        index = {c: k for k, c in enumerate(order)}
        k = len(order)
        starts, trans = np.zeros(k), np.zeros((k, k))
        time_in = np.zeros(k)
        durations: list[list[float]] = [[] for _ in range(k)]
        for y, tt in zip(seqs, times, strict=True):
            codes = np.array([index[v] for v in y.tolist()], dtype=np.intp)
            change = np.flatnonzero(codes[1:] != codes[:-1]) + 1
            first = np.concatenate([[0], change])
            step = float(np.median(np.diff(tt))) if len(tt) > 1 else float(self.resolution)
            edges = np.concatenate([tt[first], [tt[-1] + step]])
            seg_codes = codes[first]
            starts[seg_codes[0]] += 1
            np.add.at(trans, (seg_codes[:-1], seg_codes[1:]), 1.0)
            for c, d in zip(seg_codes, np.diff(edges), strict=True):
                durations[c].append(float(d))
                time_in[c] += float(d)
        self.classes_ = order
        self.log_start_ = np.log(_floored(starts[None], self.transition_floor, diagonal=False))[0]
        self.log_trans_ = np.log(_floored(trans, self.transition_floor, diagonal=True))
        # a behavior with no training time gets the smallest share seen (dividing by ~0 would
        # make its evidence overwhelming)
        prior = np.where(time_in > 0, time_in, time_in[time_in > 0].min())
        self.log_prior_ = np.log(prior / prior.sum())
        self._fit_durations(durations)
        absent = [c for c, d in zip(order, durations, strict=True) if not d]
        if absent:
            log.warning(
                "no training segment of %s: pooled durations and floor transitions used",
                ", ".join(absent),
            )
        return self

    def _fit_durations(self, durations: list[list[float]]) -> None:
        """Log-normal per behavior, spreads shrunk to the pooled one and floored; piece bounds."""
        logs = [np.log(np.maximum(d, self.resolution)) for d in durations]
        every = np.concatenate([x for x in logs if len(x)])
        pooled_sd = float(np.std(every)) if len(every) > 1 else 1.0
        pooled_mu = float(np.mean(every))
        n = np.array([len(x) for x in logs], dtype=float)
        mu = np.array([float(np.mean(x)) if len(x) else pooled_mu for x in logs])
        ss = np.array([float(np.sum((x - np.mean(x)) ** 2)) if len(x) else 0.0 for x in logs])
        n0 = float(self.prior_count)
        var = (ss + n0 * pooled_sd**2) / np.maximum(n + n0, 1.0)
        var = np.where(n + n0 > 0, var, pooled_sd**2)
        sigma = np.maximum(np.sqrt(var), float(self.min_log_sd))
        longest = np.array([max(d) if d else 0.0 for d in durations])
        bound = np.where(n > 0, _LONGEST_FACTOR * longest, np.exp(mu + _QUANTILE_Z * sigma))
        shortest = np.array([min(d) if d else 0.0 for d in durations])
        lower = np.minimum(
            float(self.shortest_fraction) * shortest, np.exp(mu - _QUANTILE_Z * sigma)
        )
        if self.max_duration is not None:
            bound = np.full_like(bound, float(self.max_duration))
        self.duration_mu_, self.duration_sigma_ = mu, sigma
        self.segment_counts_ = n.astype(np.int64)
        self.max_bins_ = np.maximum(np.ceil(bound / self.resolution), 1).astype(np.int64)
        # at most half the longest piece, so pieces of [min, max] bins tile any longer stay
        self.min_bins_ = np.clip(
            np.floor(lower / self.resolution + _BIN_EPS), 1, (self.max_bins_ + 1) // 2
        ).astype(np.int64)

    # -- decoding --------------------------------------------------------------------------------
    def _check_fitted(self) -> None:
        try:
            check_is_fitted(self, "log_trans_")
        except SklearnNotFittedError:
            raise NotFittedError(
                "this DiagramDecoder is not fitted; call fit(labels, t) or "
                "DiagramDecoder.from_arrays(arrays)"
            ) from None

    def log_duration(self, bins: np.ndarray, minimum: bool = True) -> np.ndarray:
        """(len(bins), k) log duration density [1/s] of a segment of ``bins`` bins, per behavior.

        The log-normal density at ``bins * resolution`` seconds: a density over seconds, not a
        probability per bin, so a segment's cost does not depend on the bin width; -inf below a
        behavior's ``min_bins_`` (unless not ``minimum``) and beyond its ``max_bins_``.
        """
        self._check_fitted()
        h = float(self.resolution)
        d = np.asarray(bins, dtype=float)[:, None] * h
        z = (np.log(d) - self.duration_mu_) / self.duration_sigma_
        logf = -0.5 * z**2 - np.log(d * self.duration_sigma_ * math.sqrt(2 * math.pi))
        bins = np.asarray(bins)[:, None]
        lowest = self.min_bins_ if minimum else 1
        return np.where((bins >= lowest) & (bins <= self.max_bins_), logf, -np.inf)

    def evidence(self, log_proba: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Evidence per bin (bins, k) and the bin of every sample (T,), rate independent.

        Each sample's log-probability (minus the log prior with ``divide_prior``) is weighted by
        the time it stands for (to the next sample; the last: the median step) over
        ``evidence_time``, and summed into bins of ``resolution`` seconds from t[0].
        """
        self._check_fitted()
        k = len(self.classes_)
        log_proba = np.asarray(log_proba, dtype=float)
        if log_proba.ndim != 2 or log_proba.shape[1] != k:
            raise ParameterError(
                f"log_proba must be an array (T, {k}) in the order of classes_ "
                f"({', '.join(self.classes_)}), got shape {log_proba.shape}"
            )
        if len(log_proba) == 0:
            raise ParameterError("log_proba has no rows; decode a demonstration of >= 1 sample")
        if np.any(np.isnan(log_proba)) or np.any(log_proba == np.inf):
            raise ParameterError("log_proba holds NaN or +inf; pass calibrated log-probabilities")
        t = _times(t, len(log_proba), "t")
        step = np.diff(t)
        last = float(np.median(step)) if len(step) else float(self.resolution)
        weight = np.concatenate([step, [last]]) / float(self.evidence_time)
        emit = np.maximum(log_proba, -1e6)  # a zero probability is very unlikely, not -inf
        if self.divide_prior:
            emit = emit - self.log_prior_
        emit = emit * weight[:, None]
        bins = np.floor((t - t[0]) / float(self.resolution) + _BIN_EPS).astype(np.int64)
        first = np.concatenate([[0], np.flatnonzero(np.diff(bins)) + 1])
        per_bin = np.zeros((int(bins[-1]) + 1, k))
        per_bin[bins[first]] = np.add.reduceat(emit, first, axis=0)
        return per_bin, bins

    def decode_bins(self, per_bin: np.ndarray) -> list[tuple[int, int, int]]:
        """The best segmentation of bin evidence: (class index, first bin, end bin) per segment.

        Semi-Markov Viterbi: ``V[j, k]`` is the best score of bins [0, j) whose last segment is
        behavior k ending at j; ``G[i, k]`` the best score of a boundary at i followed by k,
        less k's cumulative evidence up to i, so a segment's evidence is one subtraction.
        """
        self._check_fitted()
        n = len(per_bin)
        spans = [int(min(s, n)) for s in self.max_bins_]
        logf = self.log_duration(np.arange(1, max(spans) + 1)).T  # (k, span)
        segments = _viterbi(per_bin, logf, spans, self.log_start_, self.log_trans_)
        if segments is None:  # shorter than every behavior's shortest segment: drop the minimum
            log.warning("%d bins are too short for the duration minimum; decoding without it", n)
            logf = self.log_duration(np.arange(1, max(spans) + 1), minimum=False).T
            segments = _viterbi(per_bin, logf, spans, self.log_start_, self.log_trans_)
        assert segments is not None  # every duration from 1 bin up is possible now
        return segments

    def decode(self, log_proba: np.ndarray, t: Sequence[float] | np.ndarray) -> np.ndarray:
        """The behavior label of every sample (T,): the Viterbi path of the semi-Markov model.

        ``log_proba`` (T, k): calibrated log-probabilities in ``classes_`` order (a
        ``ScoreCalibrator``'s ``predict_log_proba``); ``t`` (T,): time stamps [s], increasing.
        """
        per_bin, bins = self.evidence(log_proba, np.asarray(t, dtype=float))
        codes = np.empty(len(per_bin), dtype=np.int64)
        for label, begin, end in self.decode_bins(per_bin):
            codes[begin:end] = label
        return np.asarray(self.classes_)[codes[bins]]

    # -- persistence -----------------------------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Parameters and fitted state as NumPy arrays only, for an npz file (no pickle)."""
        self._check_fitted()
        arrays = {name: np.array(float(getattr(self, name))) for name in _FLOAT_PARAMS}
        arrays["max_duration"] = np.array(
            0.0 if self.max_duration is None else float(self.max_duration)
        )  # 0: None
        arrays["divide_prior"] = np.array(int(bool(self.divide_prior)))
        arrays.update(
            {
                "classes": np.asarray(self.classes_, dtype=str),
                "log_start": self.log_start_,
                "log_trans": self.log_trans_,
                "log_prior": self.log_prior_,
                "duration_mu": self.duration_mu_,
                "duration_sigma": self.duration_sigma_,
                "segment_counts": self.segment_counts_,
                "max_bins": self.max_bins_,
                "min_bins": self.min_bins_,
            }
        )
        return arrays

    @classmethod
    def from_arrays(
        cls, arrays: Mapping[str, np.ndarray], source: str = "decoder"
    ) -> DiagramDecoder:
        """A decoder rebuilt from ``to_arrays``; ModelError (one line) naming a bad part."""
        need = (
            *_FLOAT_PARAMS,
            "max_duration",
            "divide_prior",
            "classes",
            "log_start",
            "log_trans",
            "log_prior",
            "duration_mu",
            "duration_sigma",
            "segment_counts",
            "max_bins",
            "min_bins",
        )
        missing = [key for key in need if key not in arrays]
        if missing:
            raise ModelError(f"{source} lacks the array {missing[0]!r}; refit the decoder")
        params: dict[str, Any] = {}
        for name in (*_FLOAT_PARAMS, "max_duration", "divide_prior"):
            params[name] = float(check_array(arrays[name], source, name, ModelError, shape=()))
        params["max_duration"] = params["max_duration"] or None
        params["divide_prior"] = bool(params["divide_prior"])
        model = cls(**params)
        try:
            model._check_params()
        except ParameterError as error:
            raise ModelError(f"{source}: {error}") from None
        classes = check_array(
            arrays["classes"], source, "classes", ModelError, ndim=1, numeric=False
        )
        if (
            classes.dtype.kind != "U"
            or len(classes) < 2
            or len(set(classes.tolist())) < len(classes)
        ):
            raise ModelError(f"{source}: classes must hold two or more distinct behavior names")
        k = len(classes)
        model.classes_ = [str(c) for c in classes]

        def vector(name: str, finite: bool = True) -> np.ndarray:
            return check_array(arrays[name], source, name, ModelError, shape=(k,), finite=finite)

        model.log_start_ = vector("log_start").astype(float)
        model.log_trans_ = check_array(
            arrays["log_trans"], source, "log_trans", ModelError, shape=(k, k)
        ).astype(float)
        model.log_prior_ = vector("log_prior").astype(float)
        model.duration_mu_ = vector("duration_mu").astype(float)
        model.duration_sigma_ = vector("duration_sigma").astype(float)
        if np.any(model.duration_sigma_ <= 0):
            raise ModelError(f"{source}: duration_sigma must be > 0")
        model.segment_counts_ = vector("segment_counts").astype(np.int64)
        model.max_bins_ = vector("max_bins").astype(np.int64)
        model.min_bins_ = vector("min_bins").astype(np.int64)
        if np.any(model.min_bins_ < 1) or np.any(model.max_bins_ < model.min_bins_):
            raise ModelError(f"{source}: max_bins and min_bins must be 1 <= min_bins <= max_bins")
        return model


def learn_decoding(
    recognizer: Any,
    demos: Sequence[Any],
    folds: int = 5,
    refit_params: Mapping[str, Any] | None = None,
    **params: Any,
) -> tuple[ScoreCalibrator, DiagramDecoder]:
    """The calibrator and the decoder of a fitted recognizer, from its training demonstrations.

    The calibrator is fitted on out-of-fold scores (``calibration.out_of_fold_scores``: the
    recognizer refitted ``folds`` times with its chosen parameters), the decoder on the
    demonstrations' labels and time stamps, in the recognizer's ``labels_`` order; ``params``
    are ``DiagramDecoder``'s, ``refit_params`` go to the refitted clones. What
    ``BehaviorRecognizer.fit`` would call to offer ``recognize(..., decoder="diagram")``.
    """
    from repertoire.learning.labelled import as_demonstrations, labels_of, times_of

    demos = as_demonstrations(demos)
    scores, y, _groups = out_of_fold_scores(recognizer, demos, folds, refit_params)
    calibrator = ScoreCalibrator().fit(scores, y, recognizer.labels_)
    decoder = DiagramDecoder(**params).fit(
        [labels_of(d) for d in demos], [times_of(d) for d in demos], recognizer.labels_
    )
    return calibrator, decoder


def _viterbi(
    per_bin: np.ndarray,
    logf: np.ndarray,
    spans: list[int],
    log_start: np.ndarray,
    log_trans: np.ndarray,
) -> list[tuple[int, int, int]] | None:
    """Semi-Markov Viterbi over bins; the segments of the best path, None if there is none.

    ``logf[c, d - 1]``: log-probability of behavior c lasting d bins (d <= spans[c]). ``V[c]``
    is the best score of bins [0, j) whose last segment is c ending at j; ``gate[c, i]`` the
    best score of a boundary at i followed by c, less c's cumulative evidence up to i, so a
    segment's evidence is one subtraction. One row per behavior, contiguous in time.
    """
    n, k = per_bin.shape
    cum = np.hstack([np.zeros((k, 1)), np.cumsum(per_bin.T, axis=1)])
    logf_rev = [logf[c, : spans[c]][::-1].copy() for c in range(k)]  # [r]: d = span - r
    gate = np.full((k, n + 1), -np.inf)
    gate[:, 0] = log_start
    start_of = np.zeros((n + 1, k), dtype=np.int64)
    prev = np.zeros((n + 1, k), dtype=np.int64)
    cols = np.arange(k)
    value = np.empty(k)
    # the shortest possible duration of each behavior: shorter candidates are skipped
    shortest = [int(np.argmax(np.isfinite(logf[c, : spans[c]]))) + 1 for c in range(k)]
    for j in range(1, n + 1):
        for c in range(k):
            lo, hi = max(0, j - spans[c]), j - shortest[c] + 1
            if hi <= lo:
                value[c] = -np.inf
                continue
            cand = gate[c, lo:hi] + logf_rev[c][spans[c] - (j - lo) : spans[c] - shortest[c] + 1]
            best = int(np.argmax(cand))
            value[c] = cand[best]
            start_of[j, c] = lo + best
        value += cum[:, j]
        if j < n:
            step = value[:, None] + log_trans
            prev[j] = np.argmax(step, axis=0)
            gate[:, j] = step[prev[j], cols] - cum[:, j]
    if not np.isfinite(value.max()):
        return None
    segments = []
    label, end = int(np.argmax(value)), n
    while end > 0:
        begin = int(start_of[end, label])
        segments.append((label, begin, end))
        label, end = int(prev[begin, label]), begin
    return segments[::-1]


def _times(t: Any, n: int, name: str) -> np.ndarray:
    """``t`` as n finite, strictly increasing time stamps [s]; ParameterError otherwise."""
    t = np.asarray(t, dtype=float)
    if t.shape != (n,):
        raise ParameterError(
            f"{name} holds {t.size} time stamps for {n} samples; pass one per sample"
        )
    if not np.all(np.isfinite(t)):
        raise ParameterError(f"{name} holds NaN or infinite time stamps")
    if n > 1 and not np.all(np.diff(t) > 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise ParameterError(f"{name} is not increasing at sample {bad}; sort the samples by time")
    return t


def _floored(counts: np.ndarray, floor: float, diagonal: bool) -> np.ndarray:
    """Row-wise probabilities: each option never counted gets ``floor``, the counted share the rest.

    With ``diagonal`` (transitions), the diagonal is the continuation of one stay and gets
    ``floor`` outside the normalisation. A row with no counts is uniform over its options.
    """
    counts = np.asarray(counts, dtype=float).copy()
    rows = counts.shape[0]
    allowed = np.ones_like(counts, dtype=bool)
    if diagonal:
        np.fill_diagonal(counts, 0.0)
        np.fill_diagonal(allowed, False)
    out = np.zeros_like(counts)
    for r in range(rows):
        options = np.flatnonzero(allowed[r])
        seen = options[counts[r, options] > 0]
        unseen = options[counts[r, options] <= 0]
        if len(seen) == 0:
            out[r, options] = 1.0 / len(options)
            continue
        rest = max(1.0 - floor * len(unseen), floor)
        out[r, seen] = rest * counts[r, seen] / counts[r, seen].sum()
        out[r, unseen] = floor
    if diagonal:
        np.fill_diagonal(out, floor)
    return out
