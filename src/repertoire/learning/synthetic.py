"""Demonstrations with known fusion weights, made without a simulator, to test learners.

Each row draws one vote per primitive and demonstrates the direction the known weights give
(eq. 1), plus heading noise; ``compare_methods`` fits every learner on such data and measures how
well each recovers the weights as the repertoire grows.

    >>> import numpy as np
    >>> from repertoire.learning.synthetic import synthetic_demonstration, compare_methods
    >>> demo = synthetic_demonstration([1.0, 0.5, 0.2], 300, rng=np.random.default_rng(0))
    >>> demo.primitives
    ['avoid', 'attract', 'wander']
    >>> rows = compare_methods(range(2, 5), n_steps=200, seeds=2, n_particles=500)
    >>> sorted({r["method"] for r in rows})
    ['lsq', 'nnls', 'pf-paper', 'pf-von-mises']

Primitive names default to the first N built-in navigation primitives, so a policy learned from
synthetic data is a real policy file (the weights, not the primitives' meaning, are synthetic).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from repertoire.behaviors.controller import HEADING_GAIN
from repertoire.behaviors.primitive import names as primitive_names
from repertoire.demonstration.dataset import Demonstration, vote_columns
from repertoire.errors import ParameterError
from repertoire.files import provenance
from repertoire.learning.fusion_estimator import FusionEstimator, weight_cosine
from repertoire.world.geometry import unit_rows

logger = logging.getLogger(__name__)

SPEED = 0.4  # [m/s] cruise speed of the synthetic commands, as the default Controller


def demonstration_from_votes(
    votes: np.ndarray,
    directions: np.ndarray,
    names: Sequence[str],
    *,
    active: np.ndarray | None = None,
    meta: Mapping[str, Any] | None = None,
    heading_gain: float = HEADING_GAIN,
) -> Demonstration:
    """A demonstration in the standard format from votes (T, N, 2) and directions (T, 2).

    The commands invert ``command_vector``: phi = atan2(y, x), omega = heading_gain * phi,
    v = SPEED * max(0, cos phi), and cmd.x/cmd.y = (cos phi, sin phi); a zero direction is a
    stopped row (v = omega = 0). Poses are zeros; ``active`` defaults to all true.
    """
    votes = np.asarray(votes, dtype=float)
    directions = unit_rows(directions)
    steps, n, _ = votes.shape
    if len(names) != n:
        raise ParameterError(f"{n} primitives need {n} names, got {len(names)}")
    active = np.ones((steps, n), dtype=bool) if active is None else np.asarray(active, dtype=bool)
    moving = np.hypot(directions[:, 0], directions[:, 1]) > 0.5
    phi = np.arctan2(directions[:, 1], directions[:, 0])
    columns: dict[str, Any] = {
        "t": np.arange(steps) / 10.0,
        "pose.x": np.zeros(steps),
        "pose.y": np.zeros(steps),
        "pose.theta": np.zeros(steps),
        "cmd.v": np.where(moving, SPEED * np.maximum(np.cos(phi), 0.0), 0.0),
        "cmd.omega": np.where(moving, heading_gain * phi, 0.0),
        "cmd.x": np.where(moving, np.cos(phi), 1.0),
        "cmd.y": np.where(moving, np.sin(phi), 0.0),
    }
    for k, name in enumerate(names):
        x, y, a = vote_columns(name)
        columns[x], columns[y], columns[a] = votes[:, k, 0], votes[:, k, 1], active[:, k]
    metadata = {
        "kind": "nav",
        "rate": 10.0,
        "robot": "synthetic",
        "world": "synthetic",
        "teacher": "synthetic",
        "heading_gain": heading_gain,
        "primitives": [{"name": name, "params": {}} for name in names],
        **provenance(),
        **dict(meta or {}),
    }
    return Demonstration.from_columns(columns, metadata)


def synthetic_demonstration(
    weights: Mapping[str, float] | Sequence[float] | np.ndarray,
    n_steps: int,
    *,
    ambiguity: float = 0.5,
    noise: float = 0.05,
    rng: np.random.Generator | int | None = None,
) -> Demonstration:
    """A demonstration whose teacher fused N always-active primitives with known ``weights``.

    Per row: a common heading a ~ U(-pi, pi); vote k points at a + (1 - ambiguity) u_k with
    u_k ~ U(-pi, pi), so ambiguity 0 gives independent uniform votes and 1 identical ones (the
    weights then cannot be told apart). The demonstrated heading is that of sum_k w_k v_k plus
    N(0, noise^2) [rad]. ``weights`` as a mapping names the primitives; as a sequence they are
    the first N built-in primitives.
    """
    if isinstance(weights, Mapping):
        names, values = list(weights), np.array([float(w) for w in weights.values()])
    else:
        values = np.asarray(weights, dtype=float).reshape(-1)
        known = primitive_names()
        if len(values) > len(known):
            raise ParameterError(
                f"{len(values)} weights but only {len(known)} built-in "
                "primitives; pass a mapping of name -> weight"
            )
        names = known[: len(values)]
    if not 0.0 <= ambiguity <= 1.0:
        raise ParameterError(f"ambiguity must be in [0, 1], got {ambiguity!r}")
    if not (noise >= 0.0 and np.isfinite(noise)):
        raise ParameterError(f"noise must be a finite angle >= 0 rad, got {noise!r}")
    rng = np.random.default_rng(rng)
    n = len(values)
    common = rng.uniform(-np.pi, np.pi, (n_steps, 1))
    angles = common + (1.0 - ambiguity) * rng.uniform(-np.pi, np.pi, (n_steps, n))
    votes = np.stack((np.cos(angles), np.sin(angles)), axis=-1)
    fused = np.einsum("n,tnd->td", values, votes)
    heading = np.arctan2(fused[:, 1], fused[:, 0]) + noise * rng.standard_normal(n_steps)
    directions = np.column_stack((np.cos(heading), np.sin(heading)))
    directions[np.hypot(fused[:, 0], fused[:, 1]) < 1e-12] = 0.0
    meta = {
        "teacher": "synthetic",
        "weights": dict(zip(names, values.tolist(), strict=True)),
        "ambiguity": ambiguity,
        "noise": noise,
    }
    return demonstration_from_votes(votes, directions, names, meta=meta)


#: The learners ``compare_methods`` runs: label -> FusionEstimator parameters.
METHODS: dict[str, dict[str, Any]] = {
    "pf-paper": {"method": "pf", "likelihood": "paper"},
    "pf-von-mises": {"method": "pf", "likelihood": "von-mises"},
    "lsq": {"method": "lsq"},
    "nnls": {"method": "nnls"},
}


def compare_methods(
    n_primitives_range: Iterable[int] = range(2, 10),
    *,
    n_steps: int = 300,
    ambiguity: float = 0.5,
    noise: float = 0.05,
    seeds: int | Sequence[int] = 3,
    n_particles: int = 1000,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """Fit every learner of ``METHODS`` on synthetic demonstrations with random known weights.

    For each N and each trial (``seeds`` trials drawn from ``seed``, or one per seed listed):
    weights ~ U(0, 1)^N, a training and a held-out demonstration of ``n_steps`` rows each. One
    row per (N, method): the mean cosine between learned and true weights, the mean held-out
    command agreement (``score``) and the mean fit time [s].
    """
    rows = []
    for n in n_primitives_range:
        results: dict[str, list[tuple[float, float, float]]] = {label: [] for label in METHODS}
        trials = (
            np.random.SeedSequence(seed).spawn(seeds)
            if isinstance(seeds, int)
            else [np.random.SeedSequence(s) for s in seeds]
        )
        for trial in trials:
            rng = np.random.default_rng(trial)
            truth = rng.uniform(0.0, 1.0, n)
            train = synthetic_demonstration(
                truth, n_steps, ambiguity=ambiguity, noise=noise, rng=rng
            )
            held_out = synthetic_demonstration(
                truth, n_steps, ambiguity=ambiguity, noise=noise, rng=rng
            )
            known = train.meta["weights"]
            for label, params in METHODS.items():
                estimator = FusionEstimator(n_particles=n_particles, random_state=rng, **params)
                start = time.perf_counter()
                estimator.fit([train])
                elapsed = time.perf_counter() - start
                (fit,) = estimator.contexts_.values()
                results[label].append(
                    (weight_cosine(fit.weights, known), estimator.score(held_out), elapsed)
                )
        for label, values in results.items():
            cosine, agreement, seconds = np.mean(values, axis=0)
            rows.append(
                {
                    "n_primitives": n,
                    "method": label,
                    "weight_cosine": float(cosine),
                    "agreement": float(agreement),
                    "fit_s": float(seconds),
                }
            )
            logger.info(
                "N=%d %-13s weight cosine %.3f, agreement %.3f, %.2f s",
                n,
                label,
                cosine,
                agreement,
                seconds,
            )
    return rows
