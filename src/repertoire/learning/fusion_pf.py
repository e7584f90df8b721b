"""Behavior fusion estimation: learn a ``FusionPolicy`` from demonstrations (paper section IV).

A teacher drives while every primitive votes; the learner finds, for each precondition context,
the fusion weights whose weighted sum of votes points where the teacher steered. The default
method is the paper's particle filter; least squares and non-negative least squares are the
baselines it is compared with.

    >>> from repertoire.demonstration.dataset import Demonstration
    >>> from repertoire.learning.fusion_pf import FusionEstimator
    >>> demos = [Demonstration.read("keep-right.parquet")]
    >>> estimator = FusionEstimator(random_state=0).fit(demos)
    >>> estimator.policy_.save("keep-right.policy.json")
    >>> estimator.score(Demonstration.read("keep-right-2.parquet"))   # mean cosine, 1 is perfect
    0.98...

The model (eq. 1): on every row t the demonstrated direction is V_r = unit(sum_k s_k v_k) over
the primitives k active on that row, with one weight vector s per context (IV-A). Only the
direction is observed, so s is identifiable up to a positive scale; this module works with

* particles on the simplex: s_k >= 0, sum_k s_k = 1 (a particle is renormalised after every
  diffusion step, and a negative coordinate is reflected, s_k -> |s_k|, so no mass piles up on
  the boundary);
* weights reported (``contexts_``, ``policy_``) on the "mean one" scale: sum_k |s_k| = N_c over
  the N_c active primitives, so a weight above 1 pulls more than the context's average.

The particle filter (IV-B), one per context, ``run_filter``; per row t::

    resample        j_i ~ systematic(alpha^{t-1})                     (importance sampling)
    diffuse         S_i = |S_{j_i} + N(0, diffusion^2 I)|, S_i /= sum S_i          (eq. 6)
    fuse            V_hat_i = sum_k S_{i,k} v_k / |sum_k S_{i,k} v_k|              (eq. 8)
    weigh           alpha_i = p(V_r | V_hat_i)                                    (eq. 7)
    estimate        mean: sum_i alpha_i S_i;  max: S_argmax alpha;
                    robust-mean: the alpha-weighted mean of the particles within one
                    posterior standard deviation |spread_t| of the max particle

Eq. 7 reads "2 - D(V_r, V_hat)/2" in the source text, with D the Euclidean distance of two unit
vectors, so D in [0, 2]. We read it as alpha = (2 - D) / 2 = 1 - D / 2, a score in [0, 1] that is
1 when the directions agree and 0 when they are opposite (``likelihood="paper"``; the other
reading, 2 - D / 2 in [1, 2], only flattens it further). The sharper kernel
``likelihood="von-mises"`` is alpha = exp(kappa (cos angle - 1)) = exp(-kappa D^2 / 2), a von
Mises density of the heading error with concentration ``kappa`` (default 50, about 8 deg).

The filter of a context runs over the concatenation, in demonstration and time order, of all the
rows of that context (all its segments in all demonstrations), carrying the particles from one
segment to the next: the paper assumes a context's weights are the same whenever it recurs, and a
short segment (a few rows near a door) alone would leave the posterior near its prior. It passes
over those rows ``sweeps`` times (default 2) and keeps the per-step estimates of the last pass,
so the average below does not include the walk away from the prior. The weights of a context
are the mean of its per-step estimates after dropping outliers: steps farther than ``outlier``
robust deviations (1.4826 * median absolute deviation) from the median in any weight.

Rows where the robot stands still (cmd.v = cmd.omega = 0) carry no direction and are dropped.
Unseen contexts use the ``default`` weights: for each primitive, the sample-weighted mean of its
(mean-one scale) weight over the confident contexts where it was active (all contexts if none
is confident), and 1 for a primitive never active. A context seen with fewer than
``min_samples`` usable rows is low-confidence: its own estimate stays in ``contexts_`` and
``posterior_`` (and is flagged in the policy metadata), but the policy gives it the default
weights too. A few rows leave the posterior near its prior, and such a context comes up where
the demonstration only passed through, so the prior's equal weights are the wrong guess there:
scenario 2's narrow-corridor keep-right policy, given a 6-row context's near-equal weights for
the moment it leaves the T-junction's stem, turned left there in 5 of 10 runs, and 0 of 10 with
the pooled weights.

A confident context seen in two or more segments is also checked out of sample: its segments
are dealt into up to 5 groups, each group is scored (mean cosine) with weights refitted on the
others and with the default weights, and when the default scores better by more than
``holdout_margin`` (0.01) the policy pools the context too. That catches weights that fit one
stretch of rows but not the context's other occurrences: in scenario 3, keep-left's context of
a wall ahead with no open space on the right scores 0.79 out of sample (0.88 in sample) against
the default's 0.82, because its large weight on a nearly slack wall spring only fits the rows
where the spring is slack. ``holdout_margin=None`` skips the check.

Weights fitted on a context's rows know only the vote directions those rows showed, and a
context (a set of active primitives) can come up where its votes point elsewhere. So every
context that drives with its own weights carries, per active primitive, the cone of its
demonstrated votes (``vote_cones``: the circular mean bearing and the largest bearing off it),
and the policy drives a row with the default weights when a vote points more than
``coverage_margin`` (``COVERAGE_MARGIN`` = 20 deg) outside its cone. In scenario 2 the context
of both wall springs with avoid off is learned in the open start of the wide corridor, where
both springs pull sideways; at a junction past the corner the right spring points ahead at the
branch's far wall, and with the context's own weights lower keep-right went straight in 12 of
110 runs over three demonstrations, in none of 90 with the rule. No out-of-sample check on the
demonstration can see this: split into blocks, that context's own weights score 0.997 on its
held-out rows. Contexts with a primitive of ``coverage_skip`` active (``attract``) get no
cones: a teacher heading for a goal keeps it ahead and passes whatever wall stands where it
first saw the goal, so those cones say where the goal happened to be seen, and a goal seen
elsewhere would lose the weights that make the robot go to it (in scenario 1, with cones on
those contexts, keep-right reached a goal seen through a door in 1 of 10 runs instead of 4, and
pulled off its wall toward a goal ahead by 0.10 m instead of 0.23 m).
``coverage_margin=None`` switches the rule off.

Defaults, as measured (weight cosine = cosine between learned and true weight vectors):

* likelihood: von Mises beats the paper's kernel. On synthetic data (300 rows, 5 trials per
  size) the weight cosine at N = 9 primitives is 0.997 against 0.984 at ambiguity 0.8, 0.974
  against 0.920 at ambiguity 0.95, and 0.998 against 0.994 at ambiguity 0.5 with 0.2 rad of
  heading noise; on the recordings of a known policy in the tests both reach >= 0.99 in every
  context with >= 20 rows.
* diffusion 0.005: on those recordings a diffusion of 0.05 (with kappa 20) lets the posterior
  wander along weakly identified directions, so the context where votes nearly cancel (avoid
  against wall-attract-right) came out at weight cosine 0.87 and fresh-run agreement 0.93;
  0.005 gives >= 0.99 in every context and 0.994. The price: a teacher whose weights change is
  followed more slowly (about 0.05 of random-walk drift on the simplex per 100 rows).
* least squares (``method="lsq"``/``"nnls"``) does as well on independent synthetic votes
  (0.998 at N = 9, ambiguity 0.5; 0.982 at ambiguity 0.95, where the filter gets 0.974), so the
  paper's "least squares degrades as primitives grow" does not show there. It suffers where
  real votes stay collinear for long stretches: on the recordings its worst context with >= 20
  rows reaches 0.80 where the filter gets 0.997, and its fresh-run agreement is 0.988-0.990
  against 0.994.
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
import scipy.linalg
import scipy.optimize

from repertoire.behaviors.fusion import HEADING_GAIN, Controller, FusionPolicy
from repertoire.behaviors.primitive import Primitive, make
from repertoire.demonstration.dataset import Demonstration, vote_columns
from repertoire.errors import DemonstrationError, ParameterError, RepertoireError
from repertoire.files import provenance
from repertoire.learning import fast_normal, fusion_kernel
from repertoire.learning.segments import segments_of

logger = logging.getLogger(__name__)

METHODS = ("pf", "lsq", "nnls")
LIKELIHOODS = ("paper", "von-mises")
ESTIMATORS = ("mean", "max", "robust-mean")
KAPPA = 50.0  # von Mises concentration of the sharper kernel (about 8 deg of heading noise)
_MAD_TO_STD = 1.4826  # median absolute deviation -> standard deviation of a normal
_NO_DIRECTION = 1e-12  # vectors shorter than this have no direction
_HOLDOUT_FOLDS = 5  # groups of a context's segments in the out-of-sample check
COVERAGE_MARGIN = math.radians(20.0)  # the default coverage_margin, as measured (module docstring)
COVERAGE_SKIP = ("attract",)  # contexts with these active are not checked (module docstring)


# -- the particle filter -----------------------------------------------------------------------
@dataclass(frozen=True)
class FilterResult:
    """Per-step posterior summaries of one filter run, on the simplex."""

    estimates: np.ndarray  # (T, N) the posterior estimate after weighing row t
    spread: np.ndarray  # (T, N) the posterior standard deviation of each weight at row t


def unit_rows(vectors: np.ndarray) -> np.ndarray:
    """Each row of (..., 2) ``vectors`` scaled to length 1; rows with no direction become 0."""
    vectors = np.asarray(vectors, dtype=float)
    norm = np.hypot(vectors[..., 0], vectors[..., 1])[..., None]
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > _NO_DIRECTION)


def likelihood_of(cosines: np.ndarray, kind: str, kappa: float = KAPPA) -> np.ndarray:
    """p(V_r | V_hat) from cos(angle between them): paper 1 - D/2, or von Mises.

    With unit vectors D = |V_r - V_hat| = sqrt(2 - 2 cos); "paper": 1 - D / 2 (eq. 7);
    "von-mises": exp(kappa (cos - 1)).
    """
    if kind == "paper":
        return 1.0 - 0.5 * np.sqrt(np.maximum(2.0 - 2.0 * cosines, 0.0))
    if kind == "von-mises":
        return np.exp(kappa * (cosines - 1.0))
    raise ParameterError(f"likelihood must be one of {', '.join(LIKELIHOODS)}, got {kind!r}")


def run_filter(
    votes: np.ndarray,
    targets: np.ndarray,
    *,
    n_particles: int = 1000,
    diffusion: float = 0.005,
    likelihood: str = "von-mises",
    estimator: str = "mean",
    rng: np.random.Generator | int | None = None,
    kappa: float = KAPPA,
    sweeps: int = 1,
) -> FilterResult:
    """The particle filter of eqs. 5-8 over T rows of N votes (T, N, 2) and directions (T, 2).

    Particles start uniform on the simplex (Dirichlet(1)); see the module docstring for the
    step. With ``sweeps`` > 1 the filter passes over the rows again, carrying its particles,
    and returns the estimates of the last pass. The rows' geometry is precomputed for all steps
    at once in NumPy; the loop over rows (sequential by nature) is compiled and vectorised,
    ``fusion_kernel``, on float32 particles. With 5 primitives and 2,000 particles it runs about
    8.5e7 particle-steps per second on one core with AVX-512, 6e7 with AVX2
    (``benchmarks/bench_fusion.py``).
    """
    votes = np.asarray(votes, dtype=float)
    targets = unit_rows(targets)
    if votes.ndim != 3 or votes.shape[2] != 2 or targets.shape != (votes.shape[0], 2):
        raise ValueError(f"votes must be (T, N, 2) and targets (T, 2), got {votes.shape} and "
                         f"{targets.shape}")
    if estimator not in ESTIMATORS:
        raise ParameterError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    likelihood_of(np.ones(1), likelihood, kappa)
    if sweeps < 1:
        raise ParameterError(f"sweeps must be an integer >= 1, got {sweeps!r}")
    rng = np.random.default_rng(rng)
    steps, n, _ = votes.shape
    # each vote in the frame of its row's target, x along V_r and y across it: the fused vote of a
    # particle S is frames[t] @ S, and cos angle = x / |(x, y)|
    frames = np.einsum("tnd,tde->ten", votes,
                       np.stack((targets, targets @ np.array([[0.0, 1.0], [-1.0, 0.0]])), axis=2))
    total_steps = steps * int(sweeps)
    start = rng.dirichlet(np.ones(n), size=int(n_particles)).T
    shifts = 1.0 - rng.random(total_steps)  # systematic resampling offsets 1 - u, u in [0, 1)
    estimates, spread = fusion_kernel.filter_rows(
        frames, start, shifts, fast_normal.seed_streams(rng, n_particles), diffusion=diffusion,
        paper=likelihood == "paper", kappa=kappa, estimator=ESTIMATORS.index(estimator),
        total_steps=total_steps)
    return FilterResult(estimates, spread)


def inlier_steps(estimates: np.ndarray, outlier: float) -> np.ndarray:
    """Rows of (T, N) ``estimates`` within ``outlier`` robust deviations of the median in every
    weight; the robust deviation is 1.4826 * median(|x - median|), and a weight whose deviation is
    0 never marks an outlier."""
    median = np.median(estimates, axis=0)
    deviation = _MAD_TO_STD * np.median(np.abs(estimates - median), axis=0)
    far = np.abs(estimates - median) > outlier * deviation
    far &= deviation > 0.0
    keep = ~far.any(axis=1)
    return keep if keep.any() else np.ones(len(estimates), dtype=bool)


# -- the least-squares baselines ---------------------------------------------------------------
def least_squares(votes: np.ndarray, targets: np.ndarray, *,
                  nonnegative: bool) -> tuple[np.ndarray, np.ndarray]:
    """Weights s (N,) minimising sum_t |V_r^t - sum_k s_k v_k^t|^2, and their standard errors.

    The x and y rows of every step are stacked into A (2T, N), b (2T,); ``nonnegative`` solves
    with scipy.optimize.nnls, else scipy.linalg.lstsq. Standard errors: sqrt(diag(sigma^2
    pinv(A^T A))) with sigma^2 the residual variance.
    """
    votes = np.asarray(votes, dtype=float)
    a = votes.transpose(0, 2, 1).reshape(-1, votes.shape[1])
    b = unit_rows(targets).reshape(-1)
    if nonnegative:
        weights, _ = scipy.optimize.nnls(a, b)
    else:
        weights = scipy.linalg.lstsq(a, b)[0]
    residual = a @ weights - b
    sigma2 = float(residual @ residual) / max(len(b) - len(weights), 1)
    spread = np.sqrt(np.maximum(np.diag(sigma2 * np.linalg.pinv(a.T @ a)), 0.0))
    return weights, spread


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


def vote_cones(table: _Table, rows: np.ndarray, context: frozenset[str],
               names: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Per active primitive of ``context``, the cone (centre bearing, half width) [rad] of its
    votes over ``rows``: the circular mean of the bearings, and the largest bearing off it.
    Votes without a direction (a slack spring) are left out; so is a primitive with none."""
    cones = {}
    for k, name in enumerate(names):
        if name not in context:
            continue
        vote = table.votes[rows, k]
        vote = vote[np.hypot(vote[:, 0], vote[:, 1]) > _NO_DIRECTION]
        if not len(vote):
            continue
        bearing = np.arctan2(vote[:, 1], vote[:, 0])
        centre = math.atan2(float(np.sin(bearing).sum()), float(np.cos(bearing).sum()))
        off = np.abs(np.angle(np.exp(1j * (bearing - centre))))
        cones[name] = (centre, float(off.max()))
    return cones


class FusionEstimator:
    """Learns per-context fusion weights from demonstrations (scikit-learn style estimator).

    Parameters are stored by ``__init__`` and checked by ``fit``; fitted attributes end in
    ``_``: ``policy_`` (a FusionPolicy), ``contexts_`` (context -> ContextFit), ``posterior_``
    (context -> Posterior, particle filter only), ``primitives_`` (names learned over).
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
        self.holdout_margin = holdout_margin  # pooled beats own out of sample by this: pool
        self.coverage_margin = coverage_margin  # [rad] votes off their demonstrated cone: default
        self.coverage_skip = coverage_skip  # contexts with one of these active get no cones
        self.random_state = random_state  # seed or Generator of the particle filter

    # -- scikit-learn protocol ----------------------------------------------------------------
    @classmethod
    def _param_names(cls) -> list[str]:
        """The constructor's parameter names, which are the estimator's parameters."""
        return [p for p in inspect.signature(cls.__init__).parameters if p != "self"]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor parameters and their current values."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> FusionEstimator:
        """Change parameters (checked at the next ``fit``) and return self."""
        known = self._param_names()
        for name, value in params.items():
            if name not in known:
                raise ParameterError(
                    f"FusionEstimator has no parameter {name!r}; its parameters are: "
                    f"{', '.join(known)}")
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        defaults = {p.name: p.default for p in
                    inspect.signature(type(self).__init__).parameters.values()}
        changed = [f"{k}={v!r}" for k, v in self.get_params().items() if v != defaults[k]]
        return f"FusionEstimator({', '.join(changed)})"

    def _check_params(self) -> None:
        """Raise ParameterError naming the first parameter out of its range."""
        choices = {"method": METHODS, "likelihood": LIKELIHOODS, "estimator": ESTIMATORS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ParameterError(f"{name} must be one of {', '.join(allowed)}, got "
                                     f"{getattr(self, name)!r}")
        rules = {
            "n_particles": (self.n_particles, lambda v: isinstance(v, int | np.integer) and v >= 1,
                            "an integer >= 1"),
            "diffusion": (self.diffusion, lambda v: _finite(v) and v >= 0, "a number >= 0"),
            "min_samples": (self.min_samples, lambda v: isinstance(v, int | np.integer) and v >= 1,
                            "an integer >= 1"),
            "outlier": (self.outlier, lambda v: _finite(v) and v > 0, "a number > 0"),
            "kappa": (self.kappa, lambda v: _finite(v) and v > 0, "a number > 0"),
            "sweeps": (self.sweeps, lambda v: isinstance(v, int | np.integer) and v >= 1,
                       "an integer >= 1"),
            "holdout_margin": (self.holdout_margin, lambda v: v is None or _finite(v),
                               "a number, or None to skip the out-of-sample check"),
            "coverage_margin": (self.coverage_margin,
                                lambda v: v is None or (_finite(v) and 0 <= v <= math.pi),
                                ("an angle in [0, pi] rad, or None to use every context's "
                                 "weights wherever it comes up")),
            "coverage_skip": (self.coverage_skip,
                              lambda v: isinstance(v, list | tuple | set | frozenset)
                              and all(isinstance(n, str) for n in v),
                              "a list of primitive names, such as ['attract']"),
        }
        for name, (value, ok, rule) in rules.items():
            if isinstance(value, bool) or not ok(value):
                raise ParameterError(f"{name} must be {rule}, got {value!r}")

    # -- fitting ------------------------------------------------------------------------------
    def fit(self, demos: Sequence[Demonstration],
            progress: Callable[[int, int], None] | None = None) -> FusionEstimator:
        """Learn weights for every context seen in ``demos`` and build ``policy_``.

        Checks the demonstrations, segments them where a precondition changes, fits each
        context on its usable rows (all its segments in all demonstrations) and builds the
        policy over the primitives with the parameters the demonstrations recorded.
        ``progress(done, total)`` is called after each context, for progress bars.
        """
        self._check_params()
        demos = list(demos)
        if not demos:
            raise DemonstrationError("no demonstrations given; pass at least one recorded "
                                     "demonstration (repertoire record)")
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
                logger.info("context [%s] has no usable rows (the robot stood still); skipped",
                            ", ".join(_ordered(context, names)))
            else:
                self.contexts_[context] = self._fit_context(context, names, table, rows, rng)
            if progress is not None:
                progress(done, len(groups))
        if not self.contexts_:
            raise DemonstrationError(
                "no usable rows: in every row either no primitive was active or the robot stood "
                f"still (cmd.v = cmd.omega = 0) in {', '.join(d.name for d in demos)}; record "
                "a demonstration in which the robot moves with the repertoire's primitives active")
        never = [n for n in names if not any(n in c for c in self.contexts_)]
        for name in never:
            logger.warning("primitive %r was never active in a usable row, so no context teaches "
                           "its weight; it gets the neutral default weight 1", name)

        self.primitives_ = list(names)
        default = self._default_weights(names)
        if self.holdout_margin is not None:
            for context, parts in groups.items():
                if context in self.contexts_:
                    self.contexts_[context] = self._checked_out_of_sample(
                        self.contexts_[context], context, names, table, parts, default, rng)
        heading_gain = float(demos[0].meta.get("heading_gain", HEADING_GAIN))
        coverage = {}
        if self.coverage_margin is not None:
            for context, parts in groups.items():
                fit = self.contexts_.get(context)
                if (fit is not None and not fit.uses_default
                        and not context & frozenset(self.coverage_skip)):
                    coverage[context] = vote_cones(table, np.concatenate(parts), context, names)
        self.policy_ = FusionPolicy(
            primitives,
            contexts={c: self._policy_weights(fit, default) for c, fit in self.contexts_.items()},
            default=default,
            controller=Controller(heading_gain=heading_gain),
            metadata=self._metadata(demos, names),
            coverage=coverage,
            coverage_margin=self.coverage_margin,
        )
        logger.info("learned %d contexts over %s with method %s", len(self.contexts_),
                    ", ".join(names), self.method)
        return self

    def _primitive_names(self, demos: Sequence[Demonstration]) -> list[str]:
        """The requested primitives, or those recorded in the first demonstration."""
        names = list(self.primitives) if self.primitives is not None else demos[0].primitives
        if not names:
            raise DemonstrationError(
                f"{demos[0].name} records no primitive votes (no vote.<name>.x columns); record "
                "it with a repertoire of primitives (repertoire record)")
        if len(set(names)) != len(names):
            raise ParameterError(f"primitives lists a name twice: {', '.join(names)}")
        return names

    def _checked_out_of_sample(self, fit: ContextFit, context: frozenset[str], names: list[str],
                               table: _Table, parts: list[np.ndarray], default: Mapping[str, float],
                               rng: np.random.Generator) -> ContextFit:
        """``fit`` with its out-of-sample agreement, pooled when the default does better.

        The context's segments are dealt into up to ``_HOLDOUT_FOLDS`` groups; each group is
        scored with weights refitted on the others, and with the default weights. If the
        default's mean cosine beats the refitted one's by more than ``holdout_margin``, the
        context's own weights do not carry to its other occurrences, and the policy pools it.
        """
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
        pool = pooled_score > own_score + self.holdout_margin
        if pool:
            logger.info("context [%s]: its weights score %.3f out of sample, the default %.3f; "
                        "the policy uses the default", ", ".join(_ordered(context, names)),
                        own_score, pooled_score)
        return dataclasses.replace(fit, holdout_agreement=own_score,
                                   pooled_holdout_agreement=pooled_score, pooled=pool)

    def _fit_context(self, context: frozenset[str], names: list[str], table: _Table,
                     rows: np.ndarray, rng: np.random.Generator,
                     keep_posterior: bool = True) -> ContextFit:
        """Weights of one context from its usable rows (and its posterior trace, if kept)."""
        cols = [k for k, name in enumerate(names) if name in context]
        labels = [names[k] for k in cols]
        votes = table.votes[rows][:, cols]
        targets = table.targets[rows]
        if self.method == "pf":
            if len(cols) == 1:
                result = FilterResult(np.ones((len(rows), 1)), np.zeros((len(rows), 1)))
            else:
                result = run_filter(votes, targets, n_particles=self.n_particles,
                                    diffusion=self.diffusion, likelihood=self.likelihood,
                                    estimator=self.estimator, rng=rng, kappa=self.kappa,
                                    sweeps=self.sweeps)
            keep = inlier_steps(result.estimates, self.outlier)
            weights = result.estimates[keep].mean(axis=0)
            spread = result.spread[keep].mean(axis=0)
            if keep_posterior:
                self.posterior_[context] = Posterior(tuple(labels), table.demo[rows],
                                                     table.row[rows], result.estimates,
                                                     result.spread, keep)
        else:
            weights, spread = least_squares(votes, targets, nonnegative=self.method == "nnls")
        total = float(np.abs(weights).sum())
        if total <= _NO_DIRECTION:
            logger.warning("context [%s]: %s found all-zero weights (no non-negative mix of the "
                           "votes points the demonstrated way); using equal weights",
                           ", ".join(labels), self.method)
            weights, total = np.ones(len(cols)), float(len(cols))
        scale = len(cols) / total
        weights, spread = weights * scale, spread * scale
        agreement = float(np.mean(np.sum(fused_directions(weights, votes) * targets, axis=1)))
        low = len(rows) < self.min_samples
        if low and keep_posterior:
            logger.info("context [%s] has only %d usable rows (< min_samples=%d); its weights "
                        "are low-confidence", ", ".join(labels), len(rows), self.min_samples)
        return ContextFit(
            weights={n: float(w) for n, w in zip(labels, weights, strict=True)},
            spread={n: float(s) for n, s in zip(labels, spread, strict=True)},
            n_samples=len(rows), agreement=agreement, low_confidence=low)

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
            self.contexts_.values())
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
        params = {k: v for k, v in self.get_params().items() if k != "primitives"}
        seed = params["random_state"]
        if isinstance(seed, np.integer):
            params["random_state"] = int(seed)
        elif not isinstance(seed, int | type(None)):
            params["random_state"] = repr(seed)  # a Generator: not reproducible from the file
        if self.method != "pf":
            for key in ("n_particles", "diffusion", "likelihood", "estimator", "kappa", "outlier",
                        "sweeps"):
                params.pop(key)
        return {
            "learned_by": "repertoire.learning.fusion_pf.FusionEstimator",
            "method": self.method,
            "params": params,
            "weight_scale": "mean one: the weights of a context sum (in absolute value) to the "
                            "number of its active primitives",
            "default_rule": "per primitive, the sample-weighted mean of its weight over the "
                            "confident contexts where it was active; 1 if never active; "
                            "used for unseen and low-confidence contexts, and for contexts "
                            "whose own weights it beats out of sample by holdout_margin",
            "contexts": [
                {"active": _ordered(context, names), "n_samples": fit.n_samples,
                 "spread": fit.spread, "agreement": round(fit.agreement, 6),
                 "low_confidence": fit.low_confidence,
                 "holdout_agreement": _rounded(fit.holdout_agreement),
                 "pooled_holdout_agreement": _rounded(fit.pooled_holdout_agreement),
                 "uses_default": fit.uses_default}
                for context, fit in self.contexts_.items()
            ],
            "demonstrations": [
                {"name": d.name, "path": str(d.path) if d.path else None,
                 "teacher": d.meta.get("teacher"), "world": d.meta.get("world"),
                 "seed": d.meta.get("seed"), "rows": len(d)}
                for d in demos
            ],
            "software": provenance()["software"],
        }

    # -- using the fit ------------------------------------------------------------------------
    def predict(self, demo: Demonstration) -> np.ndarray:
        """The learned policy's unit fused direction (T, 2) for every row of ``demo``.

        Uses the recorded votes and preconditions; a row where the fused vote has no direction
        (nothing active) gets (0, 0).
        """
        policy = self._fitted()
        names = self.primitives_
        _require_columns(demo, names)
        votes = np.stack([demo.votes(n) for n in names], axis=1)
        active = np.column_stack([demo.active(n) for n in names])
        return fused_directions(policy.weights_table(active, votes), votes)

    def score(self, demo: Demonstration) -> float:
        """Command agreement: mean cosine between ``predict`` and the demonstrated direction
        over the rows that show one (the robot moving); 1 means every heading matches."""
        predicted = self.predict(demo)
        targets, usable = _directions(demo)
        if not usable.any():
            raise DemonstrationError(f"{demo.name} has no row in which the robot moves, so there "
                                     "is no direction to compare with; record a longer run")
        return float(np.mean(np.sum(predicted[usable] * targets[usable], axis=1)))

    def _fitted(self) -> FusionPolicy:
        """The fitted policy, or an error saying to call fit first."""
        if not hasattr(self, "policy_"):
            raise RuntimeError("this FusionEstimator is not fitted yet; call fit(demos) first")
        return self.policy_


# -- reading demonstrations --------------------------------------------------------------------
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
                    "or leave it out of primitives")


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
        commands = [c for c in ("cmd.x", "cmd.y", "cmd.v", "cmd.omega")
                    if c in ("cmd.x", "cmd.y") or demo.has(c)]
        demo.check_finite(commands + [c for n in names for c in vote_columns(n)[:2]])
        targets, usable = _directions(demo)
        stopped = int(len(demo) - usable.sum())
        if stopped:
            logger.info("%s: dropping %d of %d rows where the robot stood still (cmd.v = "
                        "cmd.omega = 0); they show no direction", demo.name, stopped, len(demo))
        votes = np.stack([demo.votes(n) for n in names], axis=1)
        parts.append((votes, targets, usable, np.full(len(demo), index), np.arange(len(demo))))
    columns = [np.concatenate(c) for c in zip(*parts, strict=True)]
    offsets = np.concatenate(([0], np.cumsum([len(d) for d in demos])))
    return _Table(*columns, offsets=offsets)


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
                    "demonstrations recorded with the same repertoire")
            params.setdefault(name, (values, demo.name))
    primitives = []
    for name in names:
        values = params.get(name, ({}, ""))[0]
        try:
            primitives.append(make(name, **values))
        except RepertoireError as error:
            raise DemonstrationError(
                f"cannot rebuild primitive {name!r} from the demonstration metadata: {error}; "
                "record with the built-in primitives") from None
    return primitives
