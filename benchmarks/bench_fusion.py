"""Particle steps per second of our fusion-weight particle filter against the `particles` library.

    $ python benchmarks/bench_fusion.py                        # 2000 steps, 2000 particles
    $ python benchmarks/bench_fusion.py --steps 500 --particles 1000 --likelihood paper

Prints one JSON line. Both filters run the same model (paper section IV-B) on the same synthetic
demonstration of 5 always-active primitives with known weights:

    synthetic_demonstration(TRUE_WEIGHTS) --votes (T, N, 2), directions (T, 2)--+--> run_filter
                                                                                |
                                         FusionSSM (StateSpaceModel) --> Bootstrap --> particles.SMC

A particle is a weight vector on the simplex (s_k >= 0, sum s_k = 1), starting Dirichlet(1). Every
step after the first resamples systematically (the `particles` filter with ESSrmin=1, so every
step, not adaptively), diffuses S = |S' + N(0, diffusion^2 I)| / sum (eq. 6), and weighs by the
likelihood of the demonstrated unit direction given the unit fused vote (eqs. 7-8). Accuracy: the
cosine between the true weights and the time average, after a burn-in, of each filter's per-step
posterior mean. Needs ``pip install --no-deps 'particles>=0.4'`` (it declares numpy<2 but
runs on NumPy 2).
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import platform
import sys
import time
from typing import ClassVar

import numpy as np

import repertoire
from repertoire.learning.particle_filter import KAPPA, LIKELIHOODS, likelihood_of, run_filter
from repertoire.learning.synthetic import synthetic_demonstration
from repertoire.world.geometry import unit_rows

TRUE_WEIGHTS = (1.0, 0.6, 0.3, 0.8, 0.2)  # the teacher's fusion weights of the 5 primitives
AMBIGUITY = 0.5  # synthetic_demonstration defaults: how alike the votes of one row are
NOISE = 0.05  # heading noise of the demonstration [rad]
DIFFUSION = 0.05  # std of the eq. 6 random walk (both filters; FusionEstimator defaults to 0.005)
BURN_IN = 0.1  # fraction of the steps left out of the time-averaged posterior mean
WARMUP_STEPS = 50  # untimed steps of each filter first (numba compiles particles' resampler)
DATA_SEED = 0  # the demonstration
FILTER_SEED = 1  # the first timed run of each filter; accuracy seeds follow it


def import_particles():
    """The `particles` package and the modules we use, or exit 2 saying how to install it."""
    try:
        import particles
        from particles import collectors, distributions, state_space_models
    except ImportError:
        print(
            "error: the particles library is not installed; install it with "
            "pip install --no-deps 'particles>=0.4'",
            file=sys.stderr,
        )
        raise SystemExit(2) from None
    return particles, collectors, distributions, state_space_models


# -- the same model, written for `particles` -------------------------------------------------------
def particles_model(distributions, state_space_models, collectors):
    """The classes of our filter's model in `particles`' terms: an SSM and a mean collector.

    X_t is the (N,) weight vector on the simplex and Y_t the demonstrated unit direction (2,).
    PX0 = Dirichlet(1), PX = reflected, renormalised Gaussian random walk, PY = our kernel of
    the angle between Y_t and the unit fused vote of row t (its votes are an attribute of the
    model, indexed by t). `particles` draws its resampling uniforms from NumPy's global
    generator; the diffusion noise comes from the model's ``generator`` (see SimplexWalk).
    """

    class UniformSimplex(distributions.ProbDist):
        """Dirichlet(1, ..., 1): uniform on the simplex, as ``run_filter`` starts."""

        def __init__(self, n):
            self.dim = n

        def rvs(self, size=None):
            return np.random.dirichlet(np.ones(self.dim), size=size)

    class SimplexWalk(distributions.ProbDist):
        """S = |S' + N(0, scale^2 I)| / sum: eq. 6 with ``run_filter``'s reflection and
        renormalisation, vectorised over the particles ``xp`` (M, N). The noise comes from
        ``generator`` (a NumPy Generator, as ours) or, if None, NumPy's global legacy
        generator, as `particles`' own distributions draw."""

        def __init__(self, xp, scale, generator):
            self.xp, self.scale, self.generator, self.dim = xp, scale, generator, xp.shape[1]

        def rvs(self, size=None):
            draw = np.random if self.generator is None else self.generator
            x = self.xp + self.scale * draw.standard_normal(self.xp.shape)
            np.abs(x, out=x)
            x /= x.sum(axis=1, keepdims=True) + 1e-12
            return x

    class DirectionKernel(distributions.ProbDist):
        """log p(y | x): eqs. 7-8 for particles x (M, N) and the votes (N, 2) of one row.

        The same kernel as ``run_filter`` (``likelihood_of`` of the cosine between y and the unit
        fused vote; cosine 0 where the fused vote has no direction).
        """

        dim = 2

        def __init__(self, x, votes, likelihood, kappa):
            self.x, self.votes, self.likelihood, self.kappa = x, votes, likelihood, kappa

        def logpdf(self, y):
            fused = self.x @ self.votes
            norm = np.sqrt(fused[:, 0] * fused[:, 0] + fused[:, 1] * fused[:, 1])
            cosines = np.divide(fused @ y, norm, out=np.zeros(len(norm)), where=norm > 1e-12)
            with np.errstate(divide="ignore"):
                return np.log(likelihood_of(cosines, self.likelihood, self.kappa))

    class FusionSSM(state_space_models.StateSpaceModel):
        """Fusion weights (hidden, on the simplex) behind demonstrated directions (observed)."""

        default_params: ClassVar[dict] = {
            "votes": None,
            "diffusion": DIFFUSION,
            "likelihood": "von-mises",
            "kappa": KAPPA,
            "generator": None,
        }

        def PX0(self):
            return UniformSimplex(self.votes.shape[1])

        def PX(self, t, xp):
            return SimplexWalk(xp, self.diffusion, self.generator)

        def PY(self, t, xp, x):
            return DirectionKernel(x, self.votes[t], self.likelihood, self.kappa)

    class PosteriorMean(collectors.Collector):
        """The weighted particle mean at every step, as ``run_filter``'s "mean" estimate."""

        summary_name = "posterior_mean"

        def fetch(self, smc):
            return smc.W @ smc.X

    return FusionSSM, PosteriorMean


# -- the runs --------------------------------------------------------------------------------------
def cosine(a: np.ndarray, b: np.ndarray) -> float:
    """Cosine of the angle between weight vectors a and b."""
    return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))


def run_ours(votes, targets, n_particles, likelihood, seed) -> tuple[float, np.ndarray]:
    """Seconds of one ``run_filter`` run and its per-step posterior means (T, N)."""
    t0 = time.perf_counter()
    result = run_filter(
        votes,
        targets,
        n_particles=n_particles,
        diffusion=DIFFUSION,
        likelihood=likelihood,
        estimator="mean",
        rng=np.random.default_rng(seed),
        kappa=KAPPA,
    )
    elapsed = time.perf_counter() - t0
    return elapsed, np.asarray(getattr(result, "estimates", result))


def run_particles(
    lib, model, votes, targets, n_particles, likelihood, seed, global_rng: bool = False
) -> tuple[float, np.ndarray, int]:
    """Seconds of one bootstrap filter run in `particles`, its per-step posterior means (T, N)
    and on how many steps after the first it resampled.

    The diffusion noise is drawn from a PCG64 Generator as in ``run_filter``, or with
    ``global_rng`` from NumPy's global legacy generator, the way `particles`' own distributions
    draw (its normals are slower)."""
    particles, state_space_models = lib
    fusion_ssm, posterior_mean = model
    generator = None if global_rng else np.random.default_rng(seed)
    ssm = fusion_ssm(
        votes=votes, diffusion=DIFFUSION, likelihood=likelihood, kappa=KAPPA, generator=generator
    )
    np.random.seed(seed)
    t0 = time.perf_counter()
    pf = particles.SMC(
        fk=state_space_models.Bootstrap(ssm=ssm, data=targets),
        N=n_particles,
        resampling="systematic",
        ESSrmin=1.0,
        collect=[posterior_mean()],
    )
    pf.run()
    elapsed = time.perf_counter() - t0
    resampled = int(np.sum(pf.summaries.rs_flags[1:]))
    return elapsed, np.asarray(pf.summaries.posterior_mean), resampled


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="demonstration rows T")
    parser.add_argument("--particles", type=int, default=2000, help="particles M of both filters")
    parser.add_argument(
        "--likelihood",
        choices=LIKELIHOODS,
        default="von-mises",
        help="eq. 7 kernel of both filters (default: FusionEstimator's)",
    )
    parser.add_argument(
        "--repeats",
        type=int,
        default=5,
        help="timed runs of each filter, one seed each; rates are from the "
        "fastest run, cosines the mean over the runs",
    )
    args = parser.parse_args(argv)
    if args.steps < 20 or args.particles < 2 or args.repeats < 1:
        parser.error("--steps must be at least 20, --particles at least 2, --repeats at least 1")
    particles, collectors, distributions, state_space_models = import_particles()
    lib = (particles, state_space_models)
    model = particles_model(distributions, state_space_models, collectors)

    weights = np.array(TRUE_WEIGHTS)
    demo = synthetic_demonstration(
        weights, args.steps, ambiguity=AMBIGUITY, noise=NOISE, rng=np.random.default_rng(DATA_SEED)
    )
    votes = np.stack([demo.votes(name) for name in demo.primitives], axis=1)
    targets = unit_rows(np.column_stack((demo.column("cmd.x"), demo.column("cmd.y"))))
    steps, n_primitives, _ = votes.shape
    burn = int(BURN_IN * steps)

    warm = min(WARMUP_STEPS, steps)
    run_ours(votes[:warm], targets[:warm], args.particles, args.likelihood, 0)
    run_particles(lib, model, votes[:warm], targets[:warm], args.particles, args.likelihood, 0)

    runs: dict[str, list[tuple[float, float]]] = {"ours": [], "particles": [], "global": []}
    resampled = []
    for r in range(args.repeats):  # interleaved, so drifting machine load hits all
        seed = FILTER_SEED + r
        seconds, means = run_ours(votes, targets, args.particles, args.likelihood, seed)
        runs["ours"].append((seconds, cosine(weights, means[burn:].mean(axis=0))))
        for key in ("particles", "global"):
            seconds, means, k = run_particles(
                lib,
                model,
                votes,
                targets,
                args.particles,
                args.likelihood,
                seed,
                global_rng=key == "global",
            )
            runs[key].append((seconds, cosine(weights, means[burn:].mean(axis=0))))
            resampled.append(k)
    best = {key: min(s for s, _ in values) for key, values in runs.items()}
    median = {key: float(np.median([s for s, _ in values])) for key, values in runs.items()}
    cosines = {key: [c for _, c in values] for key, values in runs.items()}
    particle_steps = steps * args.particles

    report = {
        "particle_steps_per_s": round(particle_steps / best["ours"]),
        "particles_lib_particle_steps_per_s": round(particle_steps / best["particles"]),
        "speedup_vs_particles": round(best["particles"] / best["ours"], 2),
        "speedup_vs_particles_median": round(median["particles"] / median["ours"], 2),
        "cosine_ours": round(float(np.mean(cosines["ours"])), 4),
        "cosine_particles": round(float(np.mean(cosines["particles"])), 4),
        "particles_lib_global_rng_particle_steps_per_s": round(particle_steps / best["global"]),
        "speedup_vs_particles_global_rng": round(best["global"] / best["ours"], 2),
        "cosine_particles_global_rng": round(float(np.mean(cosines["global"])), 4),
        "cosine_ours_runs": [round(c, 4) for c in cosines["ours"]],
        "cosine_particles_runs": [round(c, 4) for c in cosines["particles"]],
        "seconds_ours": [round(s, 4) for s, _ in runs["ours"]],
        "seconds_particles": [round(s, 4) for s, _ in runs["particles"]],
        "seconds_particles_global_rng": [round(s, 4) for s, _ in runs["global"]],
        "steps_per_s": round(steps / best["ours"], 1),
        "particles_lib_steps_per_s": round(steps / best["particles"], 1),
        "particles_lib_resampled_steps": min(resampled),
        "n_steps": steps,
        "n_particles": args.particles,
        "n_primitives": n_primitives,
        "repeats": args.repeats,
        "true_weights": list(TRUE_WEIGHTS),
        "likelihood": args.likelihood,
        "kappa": KAPPA if args.likelihood == "von-mises" else None,
        "diffusion": DIFFUSION,
        "ambiguity": AMBIGUITY,
        "noise_rad": NOISE,
        "burn_in_steps": burn,
        "warmup_steps": warm,
        "particles_resampling": "systematic, ESSrmin=1 (every step)",
        "repertoire_version": repertoire.__version__,
        "particles_version": importlib.metadata.version("particles"),
        "numpy_version": np.__version__,
        "numba_version": importlib.metadata.version("numba"),
        "python_version": platform.python_version(),
    }
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
