"""What a fusion fit learned, as pictures and a page: posteriors, weights, agreement.

    $ repertoire learn fusion keep-right.parquet --primitives avoid,wander,wall-attract-right \\
          --out policy.json --report report/

    >>> write_fusion_report(estimator, demos, "report/")    # -> report/report.html

- ``posterior.png``: per context, the filter's per-step weight estimates over the context's
  records (the paper's posterior over time), with the posterior spread shaded;
- ``weights.png``: the learned weights of each context, with their spread as error bars;
- ``agreement.png``: per demonstration, the cosine between the learned policy's fused direction
  and the demonstrated command over time (1 = the policy would have steered the same way).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from repertoire.demonstration.dataset import Demonstration
from repertoire.evaluation.report import HtmlReport
from repertoire.files import atomic_path
from repertoire.learning.fusion_estimator import FusionEstimator
from repertoire.world.geometry import unit_rows

MAX_CONTEXTS = 9  # the most frequent contexts get a posterior panel


def _label(context: frozenset[str], names: Sequence[str]) -> str:
    return "{" + ", ".join(n for n in names if n in context) + "}"


def _save(fig: plt.Figure, out: Path) -> Path:
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return out


def _colors(names: Sequence[str]) -> dict[str, Any]:
    cmap = plt.get_cmap("tab10")
    return {name: cmap(i % 10) for i, name in enumerate(names)}


def _ranked(estimator: FusionEstimator) -> list[frozenset[str]]:
    return sorted(estimator.contexts_, key=lambda c: -estimator.contexts_[c].n_samples)


def plot_posterior(estimator: FusionEstimator, out: Path) -> Path | None:
    """Per-step weight estimates of the most frequent contexts; None without a filter trace."""
    posterior = getattr(estimator, "posterior_", {})
    contexts = [c for c in _ranked(estimator) if c in posterior][:MAX_CONTEXTS]
    if not contexts:
        return None
    colors = _colors(estimator.primitives_)
    cols = min(3, len(contexts))
    rows = int(np.ceil(len(contexts) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.8 * rows), dpi=100, squeeze=False)
    ids = {c: f"C{i + 1}" for i, c in enumerate(_ranked(estimator))}
    for ax, context in zip(axes.ravel(), contexts, strict=False):
        trace = posterior[context]
        steps = np.arange(len(trace.estimates))
        for k, name in enumerate(trace.names):
            mean, spread = trace.estimates[:, k], trace.spread[:, k]
            ax.plot(steps, mean, color=colors[name], lw=1.0, label=name)
            ax.fill_between(
                steps, mean - spread, mean + spread, color=colors[name], alpha=0.15, lw=0
            )
        ax.set_title(f"{ids[context]}  ({len(steps)} records)", fontsize=8)
        ax.set_xlabel("record of the context", fontsize=7)
        ax.set_ylabel("weight (simplex)", fontsize=7)
        ax.tick_params(labelsize=6)
        ax.set_ylim(0, 1)
    for ax in axes.ravel()[len(contexts) :]:
        ax.axis("off")
    handles = [plt.Line2D([], [], color=colors[n], label=n) for n in estimator.primitives_]
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=min(5, len(handles)),
        fontsize=7,
        frameon=False,
        bbox_to_anchor=(0.5, 0.0),
    )
    fig.subplots_adjust(bottom=0.12)
    return _save(fig, out)


def plot_weights(estimator: FusionEstimator, out: Path) -> Path:
    """The learned weights per context as grouped bars with spread error bars."""
    names = estimator.primitives_
    contexts = _ranked(estimator)[:12]
    colors = _colors(names)
    width = 0.8 / max(1, len(names))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(contexts) + 2), 3.6), dpi=100)
    x = np.arange(len(contexts))
    for k, name in enumerate(names):
        fits = [estimator.contexts_[c] for c in contexts]
        values = [f.weights.get(name, np.nan) for f in fits]
        errors = [f.spread.get(name, 0.0) for f in fits]
        ax.bar(
            x + (k - (len(names) - 1) / 2) * width,
            values,
            width,
            yerr=errors,
            color=colors[name],
            label=name,
            capsize=1.5,
            error_kw={"lw": 0.6},
        )
    ax.set_xticks(
        x,
        [f"C{i + 1}\nn={estimator.contexts_[c].n_samples}" for i, c in enumerate(contexts)],
        fontsize=7,
    )
    ax.set_ylabel("weight (mean one per context)")
    ax.legend(fontsize=6, ncol=min(5, len(names)))
    ax.set_title("learned fusion weights per context", fontsize=9)
    return _save(fig, out)


def agreement_series(estimator: FusionEstimator, demo: Demonstration) -> np.ndarray:
    """Per row, the cosine between the learned fused direction and the demonstrated one (NaN
    where either has no direction)."""
    predicted = estimator.predict(demo)
    shown = unit_rows(np.column_stack((demo.column("cmd.x"), demo.column("cmd.y"))))
    cosine = np.sum(predicted * shown, axis=1)
    has = (np.linalg.norm(predicted, axis=1) > 0) & (np.linalg.norm(shown, axis=1) > 0)
    moving = (demo.column("cmd.v") != 0) | (demo.column("cmd.omega") != 0)
    return np.where(has & moving, cosine, np.nan)


def plot_agreement(estimator: FusionEstimator, demos: Sequence[Demonstration], out: Path) -> Path:
    """Command agreement over time, one line per demonstration (1 s moving average)."""
    fig, ax = plt.subplots(figsize=(7, 3), dpi=100)
    for demo in demos:
        series = agreement_series(estimator, demo)
        t = demo.column("t")
        window = max(1, round(demo.rate))
        valid = np.nan_to_num(series, nan=0.0)
        counts = np.convolve(np.isfinite(series), np.ones(window), "same")
        smooth = np.convolve(valid, np.ones(window), "same") / np.maximum(counts, 1)
        ax.plot(t, smooth, lw=0.9, label=f"{demo.name}: mean {np.nanmean(series):.3f}")
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("cos(fused, demonstrated)")
    ax.set_title("command agreement of the learned policy", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out)


def write_fusion_report(
    estimator: FusionEstimator, demos: Sequence[Demonstration], out_dir: str | os.PathLike[str]
) -> Path:
    """Write the plots and ``report.html`` for a fitted estimator; returns the page's path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = estimator.primitives_
    report = HtmlReport("Learned behavior fusion")
    meta = estimator.policy_.metadata
    report.paragraph(
        f"Method {estimator.method} ({estimator.likelihood} likelihood, "
        f"{estimator.n_particles} particles, estimator {estimator.estimator}) over "
        f"primitives {', '.join(names)}, from {len(demos)} demonstration(s)."
    )
    rows = []
    for i, context in enumerate(_ranked(estimator)):
        fit = estimator.contexts_[context]
        row: dict[str, Any] = {
            "id": f"C{i + 1}",
            "context": _label(context, names),
            "samples": fit.n_samples,
            "agreement": fit.agreement,
            "holdout_agreement": fit.holdout_agreement,
            "pooled_holdout_agreement": fit.pooled_holdout_agreement,
            "confident": not fit.low_confidence,
            "own_weights": not fit.uses_default,
        }
        row.update({n: fit.weights.get(n) for n in names})
        rows.append(row)
    rows.append(
        {
            "id": "default",
            "context": "unseen, not confident, or pooled",
            "samples": None,
            **estimator.policy_.default,
        }
    )
    report.heading("Weights per context")
    report.table(
        rows,
        caption="each context's estimate, on the mean-one scale; a context "
        "without own_weights (not confident: fewer than min_samples rows; or beaten "
        "out of sample by the default) drives with the default weights; agreement = "
        "mean cosine on the training rows, holdout = on rows left out of the fit",
    )
    report.table(
        [{"demonstration": d.name, "rows": len(d), "agreement": estimator.score(d)} for d in demos],
        caption="command agreement per demonstration",
    )
    report.heading("Figures")
    posterior = plot_posterior(estimator, out_dir / "posterior.png")
    if posterior is not None:
        report.figure(
            posterior, "per-step weight estimates (posterior) of the most frequent contexts"
        )
    report.figure(plot_weights(estimator, out_dir / "weights.png"), "learned weights and spread")
    report.figure(
        plot_agreement(estimator, demos, out_dir / "agreement.png"), "command agreement over time"
    )
    if meta:
        report.heading("Default weights for unseen contexts")
        report.table([{"primitive": n, "weight": estimator.policy_.default.get(n)} for n in names])
    return report.write(out_dir / "report.html")
