"""Figures of the LQG experiments (seed Figs 5.1-5.4) and of regret against its bounds.

matplotlib is imported lazily inside each function and only through its object-oriented API
(:class:`matplotlib.figure.Figure` with the Agg canvas), so importing :mod:`mis_theory` never
imports matplotlib and plotting never changes the global pyplot backend of a notebook.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "plot_cumulative_regret",
    "plot_selected_arms",
    "plot_arm_means",
    "plot_regret_vs_bounds",
    "save_figure",
]

_LABELS = {"optimist": "OPTIMIST", "optimist2": "OPTIMIST2", "ucb1": "UCB1", "gpucb": "GP-UCB"}


def _figure(ncols: int = 1, nrows: int = 1, size: tuple[float, float] = (6.4, 4.0)) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] * ncols, size[1] * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Save ``fig`` as PNG (atomically: temporary file, then :func:`os.replace`)."""
    import io

    from mis_theory.experiments.checkpoint import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    path = Path(path)
    atomic_write_bytes(path, buf.getvalue())
    return path


def _label(name: str) -> str:
    return _LABELS.get(name, name)


def plot_cumulative_regret(
    curves: Mapping[str, ArrayLike],
    path: str | os.PathLike[str] | None = None,
    *,
    title: str = "LQG: cumulative regret (mean and 95% CI)",
) -> Any:
    """Mean cumulative regret with a pointwise Student-t 95% band per agent (seed Figs 5.1, 5.4).

    Parameters
    ----------
    curves : mapping of agent name to array (runs, T)
        Cumulative regret curves from exact arm means.
    path : path, optional
        Where to save the PNG.
    """
    from mis_theory.experiments.stats import mean_ci_curve

    fig, axes = _figure()
    ax = axes[0, 0]
    for name, c in curves.items():
        c = np.asarray(c, dtype=np.float64)
        mean, lo, hi = mean_ci_curve(c)
        t = np.arange(mean.size)
        (line,) = ax.plot(t, mean, label=f"{_label(name)} ({c.shape[0]} runs)")
        ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.25, linewidth=0)
    ax.set_xlabel("iteration t")
    ax.set_ylabel(r"Regret(t) = $\sum_{s\leq t}(\mu^* - \mu(x_s))$")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_selected_arms(
    arm_values: Mapping[str, ArrayLike],
    path: str | os.PathLike[str] | None = None,
    *,
    best: float | None = None,
    ylabel: str = r"hyper-policy mean $\mu$ of the arm played",
) -> Any:
    """Parameter of the arm selected at every iteration, one panel per agent (seed Fig 5.2).

    Parameters
    ----------
    arm_values : mapping of agent name to array (T,)
        For instance the hyper-policy mean of the arm pulled at each step of one run.
    best : float, optional
        Parameter of the best arm (drawn as a dashed line).
    """
    names = list(arm_values)
    fig, axes = _figure(ncols=len(names), size=(4.8, 3.6))
    for ax, name in zip(axes[0], names, strict=True):
        v = np.asarray(arm_values[name], dtype=np.float64)
        ax.plot(np.arange(v.size), v, ".", markersize=1.5, alpha=0.6)
        if best is not None:
            ax.axhline(best, color="k", linestyle="--", linewidth=0.8, label="best arm")
            ax.legend(loc="upper right")
        ax.set_title(_label(name))
        ax.set_xlabel("iteration t")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_arm_means(
    mus: ArrayLike,
    means: ArrayLike,
    path: str | os.PathLike[str] | None = None,
    *,
    sigmas: ArrayLike | None = None,
    ylabel: str = "exact expected payoff",
) -> Any:
    """Exact arm means against the hyper-policy mean (seed Fig 5.3, which averaged 2000
    simulated trajectories; here the values are exact). One curve per std level."""
    mu = np.asarray(mus, dtype=np.float64)
    m = np.asarray(means, dtype=np.float64)
    fig, axes = _figure()
    ax = axes[0, 0]
    if sigmas is None:
        ax.plot(mu, m, ".-")
    else:
        sig = np.asarray(sigmas, dtype=np.float64)
        for s in np.unique(sig):
            sel = sig == s
            ax.plot(mu[sel], m[sel], ".-", label=rf"$\sigma$ = {s:.4g}")
    k = int(np.argmax(m))
    ax.plot([mu[k]], [m[k]], "r*", markersize=12, label=f"best arm (mu = {mu[k]:.4g})")
    ax.legend()
    ax.set_xlabel(r"hyper-policy mean $\mu$")
    ax.set_ylabel(ylabel)
    ax.set_title("LQG: exact arm means")
    ax.grid(alpha=0.3)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_regret_vs_bounds(
    regret_curves: ArrayLike,
    data_dependent: ArrayLike | None = None,
    theorem: tuple[Sequence[float], Sequence[float]] | None = None,
    path: str | os.PathLike[str] | None = None,
    *,
    trivial: float | None = None,
    title: str = "OPTIMIST: realised regret against the bounds",
) -> Any:
    """Realised regret of every run against (A.21) and the theorem's bound, log-log.

    Parameters
    ----------
    regret_curves : array (runs, T)
    data_dependent : array (runs, T), optional
        (A.21) bound of every run as a function of ``t``.
    theorem : (t values, bound values), optional
        Seed Thm 4.4.1 (or 4.4.3) bound at a few horizons; non-finite values are skipped.
    trivial : float, optional
        Maximal gap: the trivial bound ``(t + 1) * max_gap`` is drawn for reference.
    """
    r = np.asarray(regret_curves, dtype=np.float64)
    t = np.arange(1, r.shape[1] + 1)
    fig, axes = _figure()
    ax = axes[0, 0]
    for i, c in enumerate(r):
        ax.plot(
            t,
            np.maximum(c, 1e-12),
            color="C0",
            alpha=0.3,
            linewidth=0.8,
            label="realised regret (runs)" if i == 0 else None,
        )
    if data_dependent is not None:
        d = np.asarray(data_dependent, dtype=np.float64)
        for i, c in enumerate(d):
            ax.plot(
                t,
                c,
                color="C1",
                alpha=0.3,
                linewidth=0.8,
                label="data-dependent bound (A.21)" if i == 0 else None,
            )
    if theorem is not None:
        tt, bb = (np.asarray(v, dtype=np.float64) for v in theorem)
        ok = np.isfinite(bb)
        if ok.any():
            ax.plot(tt[ok], bb[ok], "k-", label="theorem bound")
        else:
            ax.text(0.02, 0.95, "theorem bound = inf", transform=ax.transAxes)
    if trivial is not None:
        ax.plot(t, t * trivial, "k:", label=r"trivial $(t+1)\max\Delta$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("iteration t")
    ax.set_ylabel("regret")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig
