"""Fusion estimation: learn a ``FusionPolicy`` from demonstrations (paper section IV).

A teacher drives while every primitive votes; ``FusionEstimator`` finds, for each precondition
context, the fusion weights whose weighted sum of votes points where the teacher steered, with
one particle filter per context (``particle_filter``) or a least-squares baseline
(``least_squares``), and builds the policy with the vote coverage of each context
(``coverage``). It is a scikit-learn estimator whose samples are demonstrations. The model, the
rules (pooling, out-of-sample check, coverage) and the measured defaults are explained in
``docs/fusion-estimation.md``.

    >>> from repertoire.demonstration.dataset import Demonstration
    >>> from repertoire.learning.fusion_estimator import FusionEstimator
    >>> demos = [Demonstration.read("keep-right.parquet")]
    >>> estimator = FusionEstimator(random_state=0).fit(demos)
    >>> estimator.policy_.save("keep-right.policy.json")
    >>> estimator.score(Demonstration.read("keep-right-2.parquet"))   # mean cosine, 1 is perfect
    0.98...
    >>> FusionEstimator().get_params()["n_particles"]                  # the defaults, for CLIs
    1000
"""

from __future__ import annotations

import dataclasses
import inspect
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils.validation import check_is_fitted

from repertoire.behaviors.controller import HEADING_GAIN, Controller
from repertoire.behaviors.policy import FusionPolicy
from repertoire.behaviors.primitive import Primitive, make
from repertoire.demonstration.dataset import Demonstration, vote_columns
from repertoire.errors import DemonstrationError, NotFittedError, ParameterError, RepertoireError
from repertoire.files import provenance
from repertoire.learning.coverage import COVERAGE_MARGIN, COVERAGE_SKIP, vote_cones
from repertoire.learning.least_squares import least_squares
from repertoire.learning.particle_filter import (
    ESTIMATORS,
    KAPPA,
    LIKELIHOODS,
    MAX_PARTICLES,
    FilterResult,
    inlier_steps,
    run_filter,
)
from repertoire.learning.segments import segments_of
from repertoire.world.geometry import unit_rows

logger = logging.getLogger(__name__)

#: fewer usable rows than this many times ``min_samples`` is too short a demonstration to learn
SHORT_DEMONSTRATION = 5

METHODS = ("pf", "lsq", "nnls")
#: the most filter passes over a context's rows (the default is 2)
MAX_SWEEPS = 100
#: the fewest filter steps a context gets: one with fewer than MIN_STEPS / sweeps rows is passed
#: over more often (docs/fusion-estimation.md, "Short contexts")
MIN_STEPS = 500
_NO_DIRECTION = 1e-12  # vectors shorter than this have no direction
_HOLDOUT_FOLDS = 5  # groups of a context's segments in the out-of-sample check

#: What ``fit``, ``predict`` and ``score`` take: demonstrations, or one demonstration.
Demonstrations = Demonstration | Sequence[Demonstration]


# -- the model and its measure ---------------------------------------------------------------
def fused_directions(weights: np.ndarray, votes: np.ndarray) -> np.ndarray:
    """unit(sum_k w_k v_k) per row for weights (N,) or (T, N) and votes (T, N, 2)."""
    weights = np.broadcast_to(np.asarray(weights, dtype=float), np.shape(votes)[:2])
    return unit_rows(np.einsum("tn,tnd->td", weights, votes))


def weight_cosine(a: Mapping[str, float], b: Mapping[str, float]) -> float:
    """Cosine between two weight vectors over the union of their names (a missing name is 0).

    Weights matter only up to scale, so this is the measure of how well a learned weight vector
    matches a known one; 0 when either vector is all zeros.
    """
    keys = sorted(set(a) | set(b))
    x = np.array([float(a.get(k, 0.0)) for k in keys])
    y = np.array([float(b.get(k, 0.0)) for k in keys])
    norm = float(np.linalg.norm(x) * np.linalg.norm(y))
    return float(x @ y / norm) if norm > 0.0 else 0.0


# -- what a fit leaves behind ------------------------------------------------------------------
@dataclass(frozen=True)
class ContextFit:
    """The learned weights of one context and how much to trust them."""

    weights: dict[str, float]  # mean-one scale over the context's active primitives
    spread: dict[str, float]  # posterior std (pf) or standard error (lsq/nnls), same scale
    n_samples: int  # usable rows (the robot moving) the weights were learned from
    agreement: float  # mean cosine of fused and demonstrated direction over those rows
    low_confidence: bool  # fewer than min_samples rows
    holdout_agreement: float | None = None  # the same, out of sample (refit without the rows)
    pooled_holdout_agreement: float | None = None  # the default weights' on those rows
    pooled: bool = False  # the policy drives this context with the default weights

    @property
    def uses_default(self) -> bool:
        """Whether the policy gives this context the default weights instead of its own."""
        return self.low_confidence or self.pooled


@dataclass(frozen=True)
class Posterior:
    """The filter's per-step trace for one context, for plots of convergence."""

    names: tuple[str, ...]  # the context's active primitives: the columns below
    demo: np.ndarray  # (T_c,) index of the demonstration of each step
    row: np.ndarray  # (T_c,) row of that demonstration
    estimates: np.ndarray  # (T_c, N_c) per-step estimates on the simplex
    spread: np.ndarray  # (T_c, N_c) per-step posterior std
    inliers: np.ndarray  # (T_c,) steps kept by the outlier rule


@dataclass
class _Table:
    """All demonstrations' rows stacked, for the primitives being learned."""

    votes: np.ndarray  # (R, N, 2)
    targets: np.ndarray  # (R, 2) unit demonstrated directions, 0 where none
    usable: np.ndarray  # (R,) the row shows a direction
    demo: np.ndarray  # (R,) demonstration index
    row: np.ndarray  # (R,) row within it
    offsets: np.ndarray  # (D + 1,) start of each demonstration in the stacked rows


class FusionEstimator(BaseEstimator):
    """Learns per-context fusion weights from demonstrations (a scikit-learn estimator).

    A sample is a demonstration: ``fit``, ``predict`` and ``score`` take a sequence of
    ``Demonstration``s, or one. Parameters are stored by ``__init__`` and checked by ``fit``
    (``get_params``, ``set_params``, ``clone`` and the repr come from ``BaseEstimator``);
    fitted attributes end in ``_``: ``policy_`` (a FusionPolicy), ``contexts_`` (context ->
    ContextFit), ``posterior_`` (context -> Posterior, particle filter only), ``primitives_``
    (names learned over). Before ``fit``, ``predict`` and ``score`` raise ``NotFittedError``.
    """

    def __init__(
        self,
        primitives: Sequence[str] | None = None,
        method: str = "pf",
        n_particles: int = 1000,
        diffusion: float = 0.005,
        likelihood: str = "von-mises",
        estimator: str = "mean",
        min_samples: int = 20,
        outlier: float = 3.0,
        kappa: float = KAPPA,
        sweeps: int = 2,
        min_steps: int = MIN_STEPS,
        holdout_margin: float | None = 0.01,
        coverage_margin: float | None = COVERAGE_MARGIN,
        coverage_skip: Sequence[str] = COVERAGE_SKIP,
        random_state: int | np.random.Generator | None = None,
    ) -> None:
        self.primitives = primitives  # names to learn weights for; None: the first demo's
        self.method = method  # "pf" (particle filter), "lsq" or "nnls" (baselines)
        self.n_particles = n_particles  # particles per filter
        self.diffusion = diffusion  # std of the eq. 6 random walk on the simplex
        self.likelihood = likelihood  # "paper" (eq. 7, 1 - D/2) or "von-mises"
        self.estimator = estimator  # per-step estimate: "mean", "max" or "robust-mean"
        self.min_samples = min_samples  # usable rows below which a context gets the default
        self.outlier = outlier  # robust deviations beyond which a per-step estimate is dropped
        self.kappa = kappa  # concentration of the von Mises kernel
        self.sweeps = sweeps  # filter passes over a context's rows; estimates from the last
        self.min_steps = min_steps  # fewest filter steps per context: short ones pass more often
        self.holdout_margin = holdout_margin  # pooled beats own out of sample by this: pool
        self.coverage_margin = coverage_margin  # [rad] votes off their demonstrated cone: default
        self.coverage_skip = coverage_skip  # contexts with one of these active get no cones
        self.random_state = random_state  # seed or Generator of the particle filter

    # -- scikit-learn protocol ----------------------------------------------------------------
    def __sklearn_is_fitted__(self) -> bool:
        """Fitted once ``fit`` has built the policy (``check_is_fitted`` asks this)."""
        return hasattr(self, "policy_")

    def check_params(self) -> None:
        """Raise ParameterError naming the first parameter out of its range or above its limit.

        ``fit`` calls it first; a command calls it before it records or reads anything, so a
        bad ``--particles`` fails before any work.
        """
        choices = {"method": METHODS, "likelihood": LIKELIHOODS, "estimator": ESTIMATORS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ParameterError(
                    f"{name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}",
                    param=name,
                )
        rules = {
            "n_particles": (
                self.n_particles,
                lambda v: isinstance(v, int | np.integer) and 1 <= v <= MAX_PARTICLES,
                f"an integer from 1 to {MAX_PARTICLES:,}",
            ),
            "diffusion": (self.diffusion, lambda v: _finite(v) and v >= 0, "a number >= 0"),
            "min_samples": (
                self.min_samples,
                lambda v: isinstance(v, int | np.integer) and v >= 1,
                "an integer >= 1",
            ),
            "outlier": (self.outlier, lambda v: _finite(v) and v > 0, "a number > 0"),
            "kappa": (self.kappa, lambda v: _finite(v) and v > 0, "a number > 0"),
            "sweeps": (
                self.sweeps,
                lambda v: isinstance(v, int | np.integer) and 1 <= v <= MAX_SWEEPS,
                f"an integer from 1 to {MAX_SWEEPS}",
            ),
            "min_steps": (
                self.min_steps,
                lambda v: isinstance(v, int | np.integer) and v >= 0,
                "an integer >= 0 (0: every context gets sweeps passes)",
            ),
            "random_state": (
                self.random_state,
                lambda v: (
                    v is None
                    or isinstance(v, np.random.Generator)
                    or (isinstance(v, int | np.integer) and 0 <= v < 2**32)
                ),
                f"an integer from 0 to {2**32 - 1}, a numpy Generator or None",
            ),
            "holdout_margin": (
                self.holdout_margin,
                lambda v: v is None or _finite(v),
                "a number, or None to skip the out-of-sample check",
            ),
            "coverage_margin": (
                self.coverage_margin,
                lambda v: v is None or (_finite(v) and 0 <= v <= math.pi),
                (
                    "an angle in [0, pi] rad, or None to use every context's "
                    "weights wherever it comes up"
                ),
            ),
            "coverage_skip": (
                self.coverage_skip,
                lambda v: (
                    isinstance(v, list | tuple | set | frozenset)
                    and all(isinstance(n, str) for n in v)
                ),
                "a list of primitive names, such as ['attract']",
            ),
        }
        for name, (value, ok, rule) in rules.items():
            if isinstance(value, bool) or not ok(value):
                raise ParameterError(f"{name} must be {rule}, got {value!r}", param=name)

    # -- fitting ------------------------------------------------------------------------------
    def _warn_if_short(self, demos: list[Demonstration]) -> None:
        """One warning when the demonstrations are too short to teach the teacher's style.

        A context with fewer than ``min_samples`` usable rows drives with the default weights.
        When most usable rows lie in such contexts, or there are fewer than
        ``SHORT_DEMONSTRATION * min_samples`` usable rows in all, the policy has learned little
        of the style; the warning says what to record instead.
        """
        fits = list(self.contexts_.values())
        rows = sum(f.n_samples for f in fits)
        thin = sum(f.n_samples for f in fits if f.low_confidence)
        if rows >= SHORT_DEMONSTRATION * self.min_samples and thin * 2 <= rows:
            return
        logger.warning(
            "%s gave only %d usable rows, %d of them in contexts with fewer than min_samples=%d "
            "rows, which drive with the default weights; record a longer demonstration (a whole "
            "tour to the goal, %d rows or more, through each kind of place several times)",
            ", ".join(d.name for d in demos),
            rows,
            thin,
            self.min_samples,
            SHORT_DEMONSTRATION * self.min_samples,
        )

    def fit(
        self,
        demos: Demonstrations,
        y: None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> FusionEstimator:
        """Learn weights for every context seen in ``demos`` and build ``policy_``.

        Checks the demonstrations (a sequence, or one), segments them where a precondition
        changes, fits each context on its usable rows (all its segments in all demonstrations)
        and builds the policy over the primitives with the parameters the demonstrations
        recorded. ``y`` is ignored: the demonstrated commands are columns of the
        demonstrations; it is there for scikit-learn's ``fit(X, y)``. ``progress(done, total)``
        is called after each context, for progress bars.
        """
        self.check_params()
        demos = _as_demonstrations(demos)
        if not demos:
            raise DemonstrationError(
                "no demonstrations given; pass at least one recorded "
                "demonstration (repertoire record)"
            )
        names = self._primitive_names(demos)
        primitives = _recorded_primitives(demos, names)
        table = _stack(demos, names)
        rng = np.random.default_rng(self.random_state)

        groups: dict[frozenset[str], list[np.ndarray]] = {}
        for seg in segments_of(demos, names):
            if seg.context:
                rows = table.offsets[seg.demo] + np.arange(seg.start, seg.stop)
                groups.setdefault(seg.context, []).append(rows[table.usable[rows]])

        self.contexts_: dict[frozenset[str], ContextFit] = {}
        self.posterior_: dict[frozenset[str], Posterior] = {}
        for done, (context, parts) in enumerate(groups.items(), start=1):
            rows = np.concatenate(parts)
            if rows.size == 0:
                logger.info(
                    "context [%s] has no usable rows (the robot stood still); skipped",
                    ", ".join(_ordered(context, names)),
                )
            else:
                self.contexts_[context] = self._fit_context(context, names, table, rows, rng)
            if progress is not None:
                progress(done, len(groups))
        if not self.contexts_:
            raise DemonstrationError(
                "no usable rows: in every row either no primitive was active or the robot stood "
                f"still (cmd.v = cmd.omega = 0) in {', '.join(d.name for d in demos)}; record "
                "a demonstration in which the robot moves with the repertoire's primitives active"
            )
        self._warn_if_short(demos)
        never = [n for n in names if not any(n in c for c in self.contexts_)]
        for name in never:
            logger.warning(
                "primitive %r was never active in a usable row, so no context teaches "
                "its weight; it gets the neutral default weight 1",
                name,
            )

        self.primitives_ = list(names)
        default = self._default_weights(names)
        if self.holdout_margin is not None:
            for context, parts in groups.items():
                if context in self.contexts_:
                    self.contexts_[context] = self._checked_out_of_sample(
                        self.contexts_[context], context, names, table, parts, default, rng
                    )
        heading_gain = float(demos[0].meta.get("heading_gain", HEADING_GAIN))
        coverage = {}
        if self.coverage_margin is not None:
            for context, parts in groups.items():
                fit = self.contexts_.get(context)
                if (
                    fit is not None
                    and not fit.uses_default
                    and not context & frozenset(self.coverage_skip)
                ):
                    coverage[context] = vote_cones(
                        table.votes[np.concatenate(parts)], context, names
                    )
        self.policy_ = FusionPolicy(
            primitives,
            contexts={c: self._policy_weights(fit, default) for c, fit in self.contexts_.items()},
            default=default,
            controller=Controller(heading_gain=heading_gain),
            metadata=self._metadata(demos, names),
            coverage=coverage,
            coverage_margin=self.coverage_margin,
        )
        logger.info(
            "learned %d contexts over %s with method %s",
            len(self.contexts_),
            ", ".join(names),
            self.method,
        )
        return self

    def _primitive_names(self, demos: Sequence[Demonstration]) -> list[str]:
        """The requested primitives, or those recorded in the first demonstration."""
        names = list(self.primitives) if self.primitives is not None else demos[0].primitives
        if not names:
            raise DemonstrationError(
                f"{demos[0].name} records no primitive votes (no vote.<name>.x columns); record "
                "it with a repertoire of primitives (repertoire record)"
            )
        if len(set(names)) != len(names):
            raise ParameterError(f"primitives lists a name twice: {', '.join(names)}")
        return names

    def _checked_out_of_sample(
        self,
        fit: ContextFit,
        context: frozenset[str],
        names: list[str],
        table: _Table,
        parts: list[np.ndarray],
        default: Mapping[str, float],
        rng: np.random.Generator,
    ) -> ContextFit:
        """``fit`` with its out-of-sample agreement, pooled when the default does better.

        The context's segments are dealt into up to ``_HOLDOUT_FOLDS`` groups; each group is
        scored with weights refitted on the others, and with the default weights. If the
        default's mean cosine beats the refitted one's by more than ``holdout_margin``, the
        context's own weights do not carry to its other occurrences, and the policy pools it.
        """
        margin = self.holdout_margin
        assert margin is not None, "called only when holdout_margin is set"
        parts = [p for p in parts if len(p)]
        if fit.low_confidence or len(context) < 2 or len(parts) < 2:
            return fit
        folds = min(_HOLDOUT_FOLDS, len(parts))
        cols = [k for k, name in enumerate(names) if name in context]
        pooled = np.array([default[names[k]] for k in cols])
        own_sum = pooled_sum = 0.0
        count = 0
        for fold in range(folds):
            test = np.concatenate([p for j, p in enumerate(parts) if j % folds == fold])
            train = np.concatenate([p for j, p in enumerate(parts) if j % folds != fold])
            refit = self._fit_context(context, names, table, train, rng, keep_posterior=False)
            own = np.array([refit.weights[names[k]] for k in cols])
            votes, targets = table.votes[test][:, cols], table.targets[test]
            own_sum += float(np.sum(fused_directions(own, votes) * targets))
            pooled_sum += float(np.sum(fused_directions(pooled, votes) * targets))
            count += len(test)
        own_score, pooled_score = own_sum / count, pooled_sum / count
        pool = pooled_score > own_score + margin
        if pool:
            logger.info(
                "context [%s]: its weights score %.3f out of sample, the default %.3f; "
                "the policy uses the default",
                ", ".join(_ordered(context, names)),
                own_score,
                pooled_score,
            )
        return dataclasses.replace(
            fit, holdout_agreement=own_score, pooled_holdout_agreement=pooled_score, pooled=pool
        )

    def sweeps_for(self, rows: int) -> int:
        """Filter passes over a context of ``rows`` usable rows: ``sweeps``, or as many as make
        ``min_steps`` filter steps (at most ``MAX_SWEEPS``).

        The random walk of eq. 6 moves a particle about ``diffusion`` per step, so a context of
        a few dozen rows passed over twice ends where the prior's equal weights and its first
        rows left it: its weights then depend on the filter's seed more than on its rows.
        """
        if rows <= 0 or self.min_steps <= 0:
            return int(self.sweeps)
        return int(min(max(self.sweeps, math.ceil(self.min_steps / rows)), MAX_SWEEPS))

    def _fit_context(
        self,
        context: frozenset[str],
        names: list[str],
        table: _Table,
        rows: np.ndarray,
        rng: np.random.Generator,
        keep_posterior: bool = True,
    ) -> ContextFit:
        """Weights of one context from its usable rows (and its posterior trace, if kept)."""
        cols = [k for k, name in enumerate(names) if name in context]
        labels = [names[k] for k in cols]
        votes = table.votes[rows][:, cols]
        targets = table.targets[rows]
        if self.method == "pf":
            if len(cols) == 1:
                result = FilterResult(np.ones((len(rows), 1)), np.zeros((len(rows), 1)))
            else:
                result = run_filter(
                    votes,
                    targets,
                    n_particles=self.n_particles,
                    diffusion=self.diffusion,
                    likelihood=self.likelihood,
                    estimator=self.estimator,
                    rng=rng,
                    kappa=self.kappa,
                    sweeps=self.sweeps_for(len(rows)),
                )
            keep = inlier_steps(result.estimates, self.outlier)
            weights = result.estimates[keep].mean(axis=0)
            spread = result.spread[keep].mean(axis=0)
            if keep_posterior:
                self.posterior_[context] = Posterior(
                    tuple(labels),
                    table.demo[rows],
                    table.row[rows],
                    result.estimates,
                    result.spread,
                    keep,
                )
        else:
            weights, spread = least_squares(votes, targets, nonnegative=self.method == "nnls")
        total = float(np.abs(weights).sum())
        if total <= _NO_DIRECTION:
            logger.warning(
                "context [%s]: %s found all-zero weights (no non-negative mix of the "
                "votes points the demonstrated way); using equal weights",
                ", ".join(labels),
                self.method,
            )
            weights, total = np.ones(len(cols)), float(len(cols))
        scale = len(cols) / total
        weights, spread = weights * scale, spread * scale
        agreement = float(np.mean(np.sum(fused_directions(weights, votes) * targets, axis=1)))
        low = len(rows) < self.min_samples
        if low and keep_posterior:
            logger.info(
                "context [%s] has only %d usable rows (< min_samples=%d); its weights "
                "are low-confidence",
                ", ".join(labels),
                len(rows),
                self.min_samples,
            )
        return ContextFit(
            weights={n: float(w) for n, w in zip(labels, weights, strict=True)},
            spread={n: float(s) for n, s in zip(labels, spread, strict=True)},
            n_samples=len(rows),
            agreement=agreement,
            low_confidence=low,
        )

    @staticmethod
    def _policy_weights(fit: ContextFit, default: Mapping[str, float]) -> dict[str, float]:
        """The policy's weights of a context: its own, or the default's (low-confidence or
        pooled after the out-of-sample check)."""
        if fit.uses_default:
            return {name: default[name] for name in fit.weights}
        return dict(fit.weights)

    def _default_weights(self, names: list[str]) -> dict[str, float]:
        """Weights of unseen contexts: each primitive's sample-weighted mean weight over the
        confident contexts where it was active (all contexts if none is confident), 1 if never."""
        fits = [f for f in self.contexts_.values() if not f.low_confidence] or list(
            self.contexts_.values()
        )
        default = {}
        for name in names:
            seen = [(f.weights[name], f.n_samples) for f in fits if name in f.weights]
            if seen:
                values, counts = np.array(seen).T
                default[name] = float(values @ counts / counts.sum())
            else:
                default[name] = 1.0
        return default

    def _metadata(self, demos: Sequence[Demonstration], names: list[str]) -> dict[str, Any]:
        """How the policy was learned, from what, and how well it fits, as JSON-ready data."""
        given = self.get_params(deep=False)  # in the constructor's order, as files always had
        params = {
            k: given[k] for k in inspect.signature(type(self)).parameters if k != "primitives"
        }
        seed = params["random_state"]
        if isinstance(seed, np.integer):
            params["random_state"] = int(seed)
        elif not isinstance(seed, int | type(None)):
            params["random_state"] = repr(seed)  # a Generator: not reproducible from the file
        if self.method != "pf":
            for key in (
                "n_particles",
                "diffusion",
                "likelihood",
                "estimator",
                "kappa",
                "outlier",
                "sweeps",
                "min_steps",
            ):
                params.pop(key)
        return {
            "learned_by": f"{type(self).__module__}.{type(self).__qualname__}",
            "method": self.method,
            "params": params,
            "weight_scale": "mean one: the weights of a context sum (in absolute value) to the "
            "number of its active primitives",
            "default_rule": "per primitive, the sample-weighted mean of its weight over the "
            "confident contexts where it was active; 1 if never active; "
            "used for unseen and low-confidence contexts, and for contexts "
            "whose own weights it beats out of sample by holdout_margin",
            "contexts": [
                {
                    "active": _ordered(context, names),
                    "n_samples": fit.n_samples,
                    "spread": fit.spread,
                    "agreement": round(fit.agreement, 6),
                    "low_confidence": fit.low_confidence,
                    "holdout_agreement": _rounded(fit.holdout_agreement),
                    "pooled_holdout_agreement": _rounded(fit.pooled_holdout_agreement),
                    "uses_default": fit.uses_default,
                }
                for context, fit in self.contexts_.items()
            ],
            "demonstrations": [
                {
                    "name": d.name,
                    "path": str(d.path) if d.path else None,
                    "teacher": d.meta.get("teacher"),
                    "world": d.meta.get("world"),
                    "seed": d.meta.get("seed"),
                    "rows": len(d),
                }
                for d in demos
            ],
            "software": provenance()["software"],
        }

    # -- using the fit ------------------------------------------------------------------------
    def predict(self, demos: Demonstrations) -> np.ndarray:
        """The learned policy's unit fused direction (T, 2) for every row of ``demos``.

        Takes what ``fit`` takes; the rows of several demonstrations are concatenated in order.
        Uses the recorded votes and preconditions; a row where the fused vote has no direction
        (nothing active) gets (0, 0).
        """
        policy = self._fitted()
        return np.concatenate(
            [self._predict_one(policy, demo) for demo in _as_demonstrations(demos)]
        )

    def score(self, demos: Demonstrations, y: None = None) -> float:
        """Command agreement: mean cosine between ``predict`` and the demonstrated direction
        over all the rows of ``demos`` that show one (the robot moving); 1 means every heading
        matches. Takes what ``fit`` takes; ``y`` is ignored, as in ``fit``."""
        policy = self._fitted()
        demos = _as_demonstrations(demos)
        predicted = np.concatenate([self._predict_one(policy, demo) for demo in demos])
        shown = [_directions(demo) for demo in demos]
        targets = np.concatenate([t for t, _ in shown])
        usable = np.concatenate([u for _, u in shown])
        if not usable.any():
            which = (
                f"{demos[0].name} has"
                if len(demos) == 1
                else f"none of {', '.join(d.name for d in demos)} has"
            )
            raise DemonstrationError(
                f"{which} a row in which the robot moves, so there is no "
                "direction to compare with; record a longer run"
            )
        return float(np.mean(np.sum(predicted[usable] * targets[usable], axis=1)))

    def _predict_one(self, policy: FusionPolicy, demo: Demonstration) -> np.ndarray:
        """``predict`` of one demonstration."""
        names = self.primitives_
        _require_columns(demo, names)
        votes = np.stack([demo.votes(n) for n in names], axis=1)
        active = np.column_stack([demo.active(n) for n in names])
        return fused_directions(policy.weights_table(active, votes), votes)

    def _fitted(self) -> FusionPolicy:
        """The fitted policy, or NotFittedError (a RepertoireError) saying to call fit first."""
        try:
            check_is_fitted(self)
        except SklearnNotFittedError:
            raise NotFittedError(
                f"this {type(self).__name__} is not fitted yet; call fit(demos) first"
            ) from None
        return self.policy_


# -- reading demonstrations --------------------------------------------------------------------
def _as_demonstrations(demos: Demonstrations) -> list[Demonstration]:
    """``demos`` as a list: one Demonstration becomes a list of one; anything else is an error."""
    if isinstance(demos, Demonstration):
        return [demos]
    try:
        listed: list[Any] = list(demos)
    except TypeError:  # not a collection: one thing, checked below
        listed = [demos]
    for item in listed:
        if not isinstance(item, Demonstration):
            raise DemonstrationError(
                f"expected demonstrations, got a {type(item).__name__}; pass recorded "
                "demonstrations, e.g. [Demonstration.read(path)]"
            )
    return listed


def _rounded(value: float | None) -> float | None:
    """``value`` to 6 decimals for the metadata; None stays None."""
    return None if value is None else round(value, 6)


def _finite(value: Any) -> bool:
    """True for a finite real number."""
    return isinstance(value, int | float | np.number) and math.isfinite(float(value))


def _ordered(context: frozenset[str], names: Sequence[str]) -> list[str]:
    """The names of ``context`` in repertoire order."""
    return [n for n in names if n in context]


def _require_columns(demo: Demonstration, names: Sequence[str]) -> None:
    """Raise naming the first missing vote or precondition column of ``names``."""
    for name in names:
        for column in vote_columns(name):
            if not demo.has(column):
                raise DemonstrationError(
                    f"{demo.name} has no column {column!r}, so primitive {name!r} cannot be "
                    f"learned from it; record the demonstration with {name!r} in the repertoire "
                    "or leave it out of primitives"
                )


def _directions(demo: Demonstration) -> tuple[np.ndarray, np.ndarray]:
    """Unit demonstrated directions (T, 2) and which rows show one (the robot not stopped)."""
    directions = unit_rows(np.column_stack((demo.column("cmd.x"), demo.column("cmd.y"))))
    usable = np.hypot(directions[:, 0], directions[:, 1]) > 0.5
    if demo.has("cmd.v") and demo.has("cmd.omega"):
        usable &= (demo.column("cmd.v") != 0.0) | (demo.column("cmd.omega") != 0.0)
    return directions, usable


def _stack(demos: Sequence[Demonstration], names: Sequence[str]) -> _Table:
    """Validate every demonstration and stack its rows for ``names``."""
    parts = []
    for index, demo in enumerate(demos):
        demo.require_rows(2)
        _require_columns(demo, names)
        commands = [
            c
            for c in ("cmd.x", "cmd.y", "cmd.v", "cmd.omega")
            if c in ("cmd.x", "cmd.y") or demo.has(c)
        ]
        demo.check_finite(commands + [c for n in names for c in vote_columns(n)[:2]])
        targets, usable = _directions(demo)
        stopped = int(len(demo) - usable.sum())
        if stopped:
            logger.info(
                "%s: dropping %d of %d rows where the robot stood still (cmd.v = "
                "cmd.omega = 0); they show no direction",
                demo.name,
                stopped,
                len(demo),
            )
        votes = np.stack([demo.votes(n) for n in names], axis=1)
        parts.append((votes, targets, usable, np.full(len(demo), index), np.arange(len(demo))))
    votes, targets, usable, demo_index, row = (np.concatenate(c) for c in zip(*parts, strict=True))
    offsets = np.concatenate(([0], np.cumsum([len(d) for d in demos])))
    return _Table(votes, targets, usable, demo_index, row, offsets=offsets)


def _recorded_primitives(demos: Sequence[Demonstration], names: Sequence[str]) -> list[Primitive]:
    """The primitives ``names`` with the parameters recorded in the demonstrations' metadata.

    A primitive the metadata does not list gets its default parameters; two demonstrations
    recording different parameters for one primitive are an error, since one weight cannot
    serve both.
    """
    params: dict[str, tuple[dict[str, Any], str]] = {}
    for demo in demos:
        for entry in demo.meta.get("primitives") or []:
            if not isinstance(entry, Mapping) or entry.get("name") not in names:
                continue
            name, values = entry["name"], dict(entry.get("params") or {})
            if name in params and params[name][0] != values:
                raise DemonstrationError(
                    f"{params[name][1]} and {demo.name} recorded primitive {name!r} with "
                    f"different parameters ({params[name][0]} vs {values}); learn from "
                    "demonstrations recorded with the same repertoire"
                )
            params.setdefault(name, (values, demo.name))
    primitives = []
    for name in names:
        values = params.get(name, ({}, ""))[0]
        try:
            primitives.append(make(name, **values))
        except RepertoireError as error:
            raise DemonstrationError(
                f"cannot rebuild primitive {name!r} from the demonstration metadata: {error}; "
                "record with the built-in primitives"
            ) from None
    return primitives
