"""The particle filter of the fusion weights of one context (paper IV-B, eqs. 5-8).

Particles are weight vectors on the simplex; each row resamples them, lets them diffuse, fuses
the row's votes with each one and weighs it by how well that fused direction matches the
demonstrated one. ``FusionEstimator`` runs one filter per context; the maths and the measured
defaults are in ``docs/fusion-estimation.md``, the compiled inner loop in ``fusion_kernel``.

    >>> import numpy as np
    >>> from repertoire.learning.particle_filter import run_filter
    >>> votes = np.tile([[1.0, 0.0], [0.0, 1.0]], (200, 1, 1))     # (T, N, 2): east and north
    >>> targets = np.tile([np.sqrt(0.75), 0.5], (200, 1))          # steered 30 deg left of east
    >>> result = run_filter(votes, targets, rng=0)
    >>> result.estimates[-1].round(2)                              # tan 30 deg = 0.58 : 1
    array([0.63, 0.37])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from repertoire.errors import ParameterError
from repertoire.learning import fast_normal, fusion_kernel
from repertoire.world.geometry import unit_rows

LIKELIHOODS = ("paper", "von-mises")
ESTIMATORS = ("mean", "max", "robust-mean")
KAPPA = 50.0  # von Mises concentration of the sharper kernel (about 8 deg of heading noise)
_MAD_TO_STD = 1.4826  # median absolute deviation -> standard deviation of a normal


@dataclass(frozen=True)
class FilterResult:
    """Per-step posterior summaries of one filter run, on the simplex."""

    estimates: np.ndarray  # (T, N) the posterior estimate after weighing row t
    spread: np.ndarray  # (T, N) the posterior standard deviation of each weight at row t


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


#: the most particles per filter: 100,000 particles of 9 primitives are ~30 MB of state and a
#: minute per context; beyond that a value is a typo (the paper uses 1,000, the benchmark 2,000)
MAX_PARTICLES = 100_000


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

    Particles start uniform on the simplex (Dirichlet(1)); the step is in
    ``docs/fusion-estimation.md``. With ``sweeps`` > 1 the filter passes over the rows again,
    carrying its particles, and returns the estimates of the last pass. The rows' geometry is
    precomputed for all steps at once in NumPy; the loop over rows (sequential by nature) is
    compiled and vectorised, ``fusion_kernel``, on float32 particles. With 5 primitives and
    2,000 particles it runs about 8.5e7 particle-steps per second on one core with AVX-512, 6e7
    with AVX2 (``benchmarks/bench_fusion.py``).
    """
    votes = np.asarray(votes, dtype=float)
    targets = unit_rows(targets)
    if votes.ndim != 3 or votes.shape[2] != 2 or targets.shape != (votes.shape[0], 2):
        raise ValueError(
            f"votes must be (T, N, 2) and targets (T, 2), got {votes.shape} and {targets.shape}"
        )
    if estimator not in ESTIMATORS:
        raise ParameterError(f"estimator must be one of {', '.join(ESTIMATORS)}, got {estimator!r}")
    likelihood_of(np.ones(1), likelihood, kappa)
    if sweeps < 1:
        raise ParameterError(f"sweeps must be an integer >= 1, got {sweeps!r}")
    if not 1 <= int(n_particles) <= MAX_PARTICLES:
        raise ParameterError(
            f"n_particles must be an integer from 1 to {MAX_PARTICLES:,}, got {n_particles!r}",
            param="n_particles",
        )
    rng = np.random.default_rng(rng)
    steps, n, _ = votes.shape
    # each vote in the frame of its row's target, x along V_r and y across it: the fused vote of a
    # particle S is frames[t] @ S, and cos angle = x / |(x, y)|
    frames = np.einsum(
        "tnd,tde->ten",
        votes,
        np.stack((targets, targets @ np.array([[0.0, 1.0], [-1.0, 0.0]])), axis=2),
    )
    total_steps = steps * int(sweeps)
    start = rng.dirichlet(np.ones(n), size=int(n_particles)).T
    shifts = 1.0 - rng.random(total_steps)  # systematic resampling offsets 1 - u, u in [0, 1)
    estimates, spread = fusion_kernel.filter_rows(
        frames,
        start,
        shifts,
        fast_normal.seed_streams(rng, n_particles),
        diffusion=diffusion,
        paper=likelihood == "paper",
        kappa=kappa,
        estimator=ESTIMATORS.index(estimator),
        total_steps=total_steps,
    )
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
