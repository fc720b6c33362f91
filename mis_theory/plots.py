"""Figures of the LQG experiments (seed Figs 5.1-5.4) and of regret against its bounds.

matplotlib is imported lazily inside each function and only through its object-oriented API
(:class:`matplotlib.figure.Figure` with the Agg canvas), so importing :mod:`mis_theory` never
imports matplotlib and plotting never changes the global pyplot backend of a notebook.

The figures are cheap by construction (one ``mis-theory lqg`` run draws all four in a few
tenths of a second): fixed margins instead of the constrained-layout solver, one artist per
curve family (a :class:`~matplotlib.collections.LineCollection` for many runs, never one
artist per point), curves downsampled to at most :data:`MAX_POINTS` vertices (uniformly in
``t``, or geometrically on log axes; the first and last points are always kept), plain-text
labels (no mathtext layout) and PNGs at 100 dpi.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "MAX_POINTS",
    "downsample_indices",
    "plot_cumulative_regret",
    "plot_selected_arms",
    "plot_arm_means",
    "plot_regret_measures",
    "plot_regret_vs_bounds",
    "png_bytes",
    "save_figure",
]

_LABELS = {"optimist": "OPTIMIST", "optimist2": "OPTIMIST2", "ucb1": "UCB1", "gpucb": "GP-UCB"}

#: most vertices drawn per curve (curves are downsampled beyond)
MAX_POINTS = 400


def downsample_indices(n: int, max_points: int = MAX_POINTS, *, log: bool = False) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples of ``range(n)``, first and last included.

    ``log=True`` spaces them geometrically (for a log-scaled ``t`` axis). Curves of regret are
    monotone and smooth at this resolution, so the drawn line is visually the full one.

    Examples
    --------
    >>> downsample_indices(5, 10).tolist()
    [0, 1, 2, 3, 4]
    >>> idx = downsample_indices(5000, 5)
    >>> idx.tolist()
    [0, 1250, 2500, 3749, 4999]
    >>> downsample_indices(5000, 5, log=True).tolist()
    [0, 7, 70, 594, 4999]
    """
    if n <= max_points:
        return np.arange(n)
    if log:
        idx = np.unique(np.geomspace(1, n, max_points).round().astype(np.intp) - 1)
    else:
        idx = np.unique(np.linspace(0, n - 1, max_points).round().astype(np.intp))
    idx[0], idx[-1] = 0, n - 1
    return np.unique(idx)


def _figure(
    ncols: int = 1, nrows: int = 1, size: tuple[float, float] = (6.4, 4.0)
) -> tuple[Any, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] * ncols, size[1] * nrows))
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    from matplotlib.ticker import MaxNLocator

    for ax in axes.flat:  # few ticks: every tick is several artists and a text layout
        ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
        ax.yaxis.set_major_locator(MaxNLocator(nbins=5))
    # fixed margins (inches): the constrained-layout solver costs ~0.3 s per figure
    w, h = size[0] * ncols, size[1] * nrows
    fig.subplots_adjust(
        left=0.85 / w, right=1 - 0.2 / w, bottom=0.6 / h, top=1 - 0.4 / h, wspace=0.35
    )
    return fig, axes


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 100) -> Path:
    """Save ``fig`` as PNG (atomically: temporary file, then :func:`os.replace`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> fig = plot_arm_means([0.0, 1.0, 2.0], [0.2, 0.9, 0.4])
    >>> out = save_figure(fig, pathlib.Path(tempfile.mkdtemp()) / "arms.png")
    >>> out.read_bytes()[:4]
    b'\\x89PNG'
    """
    from mis_theory.experiments.checkpoint import atomic_write_bytes

    path = Path(path)
    atomic_write_bytes(path, png_bytes(fig, dpi))
    return path


def png_bytes(fig: Any, dpi: int = 100) -> bytes:
    """``fig`` encoded as PNG in memory (what :func:`save_figure` writes).

    Examples
    --------
    >>> png_bytes(plot_arm_means([0.0, 1.0], [0.2, 0.9]))[:4]
    b'\\x89PNG'
    """
    import io

    buf = io.BytesIO()
    # zlib level 1: a few times faster to encode than the default 6, files ~1.5x larger
    fig.savefig(buf, format="png", dpi=dpi, pil_kwargs={"compress_level": 1})
    return buf.getvalue()


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _log_tick(value: float, _pos: object = None) -> str:
    """``10^k`` as plain text with Unicode superscripts (no mathtext parsing)."""
    if value <= 0 or not np.isfinite(value):
        return ""
    k = round(float(np.log10(value)))
    if abs(value - 10.0**k) > 1e-9 * value:
        return f"{value:.3g}"
    return "1" if k == 0 else "10" if k == 1 else "10" + str(k).translate(_SUPERSCRIPT)


def _log_axes(ax: Any) -> None:
    """Log-log axes with plain-text decade labels and unlabelled minor ticks.

    matplotlib's default log formatter writes every label as mathtext, whose parser costs
    about as much as drawing the rest of the figure.
    """
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10.0, numticks=6))
        axis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0), numticks=6))
        axis.set_major_formatter(FuncFormatter(_log_tick))
        axis.set_minor_formatter(NullFormatter())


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
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> runs = np.cumsum(np.random.default_rng(0).uniform(size=(3, 5000)), axis=1)
    >>> fig = plot_cumulative_regret({"optimist": runs})
    >>> [len(line.get_xdata()) for line in fig.axes[0].get_lines()]  # downsampled
    [400]
    """
    from mis_theory.experiments.stats import mean_ci_curve

    fig, axes = _figure()
    ax = axes[0, 0]
    for name, c in curves.items():
        c = np.asarray(c, dtype=np.float64)
        mean, lo, hi = mean_ci_curve(c)
        idx = downsample_indices(mean.size)
        t = idx.astype(np.float64)
        (line,) = ax.plot(t, mean[idx], label=f"{_label(name)} ({c.shape[0]} runs)")
        if np.isfinite(lo).any():
            ax.fill_between(t, lo[idx], hi[idx], color=line.get_color(), alpha=0.25, linewidth=0)
    ax.set_xlabel("iteration t")
    ax.set_ylabel("Regret(t) = \u03a3_{s \u2264 t} (\u03bc* \u2212 \u03bc(x_s))")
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
    ylabel: str = "hyper-policy mean \u03bc of the arm played",
) -> Any:
    """Parameter of the arm selected at every iteration, one panel per agent (seed Fig 5.2).

    Parameters
    ----------
    arm_values : mapping of agent name to array (T,)
        For instance the hyper-policy mean of the arm pulled at each step of one run.
    path : path, optional
        Where to save the PNG.
    best : float, optional
        Parameter of the best arm (drawn as a dashed line).
    ylabel : str, optional
        Label of the vertical axis.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Beyond ``4 * MAX_POINTS`` iterations the points are thinned uniformly in ``t`` (one
    marker artist per panel in any case).

    Examples
    --------
    >>> import numpy as np
    >>> arms = np.random.default_rng(0).choice([-0.6, -0.3, 0.0], size=5000)
    >>> fig = plot_selected_arms({"ucb1": arms, "optimist": arms}, best=-0.3)
    >>> [ax.get_title() for ax in fig.axes]
    ['UCB1', 'OPTIMIST']
    """
    names = list(arm_values)
    fig, axes = _figure(ncols=len(names), size=(4.8, 3.6))
    for ax, name in zip(axes[0], names, strict=True):
        v = np.asarray(arm_values[name], dtype=np.float64)
        idx = downsample_indices(v.size, 4 * MAX_POINTS)
        ax.plot(idx, v[idx], ".", markersize=1.5, alpha=0.6)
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
    simulated trajectories; here the values are exact). One curve per std level.

    Parameters
    ----------
    mus : array_like, shape (K,)
        Hyper-policy means of the arms.
    means : array_like, shape (K,)
        Exact arm means (payoffs).
    path : path, optional
        Where to save the PNG.
    sigmas : array_like, shape (K,), optional
        Hyper-policy standard deviations: one curve per distinct value.
    ylabel : str, optional
        Label of the vertical axis.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_arm_means([-1.0, -0.5, 0.0], [0.1, 0.8, 0.3])
    >>> fig.axes[0].get_legend_handles_labels()[1]
    ['best arm (mu = -0.5)']
    """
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
            ax.plot(mu[sel], m[sel], ".-", label=f"\u03c3 = {s:.4g}")
    k = int(np.argmax(m))
    ax.plot([mu[k]], [m[k]], "r*", markersize=12, label=f"best arm (mu = {mu[k]:.4g})")
    ax.legend()
    ax.set_xlabel("hyper-policy mean \u03bc")
    ax.set_ylabel(ylabel)
    ax.set_title("LQG: exact arm means")
    ax.grid(alpha=0.3)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_regret_vs_bounds(
    regret_curves: ArrayLike,
    data_dependent: ArrayLike | None = None,
    theorem: tuple[ArrayLike, ArrayLike] | None = None,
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
    path : path, optional
        Where to save the PNG.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    The runs are drawn as one :class:`~matplotlib.collections.LineCollection` per family
    (realised regret, data-dependent bound), each curve downsampled geometrically in ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> runs = np.cumsum(np.full((20, 5000), 0.1), axis=1)
    >>> fig = plot_regret_vs_bounds(runs, 2 * runs, ([10.0, 5000.0], [1e3, np.inf]), trivial=1.0)
    >>> len(fig.axes[0].collections)  # 20 runs x 2 families in 2 artists
    2
    """
    from matplotlib.collections import LineCollection

    r = np.asarray(regret_curves, dtype=np.float64)
    if r.ndim == 1:
        r = r[None, :]
    n = r.shape[1]
    idx = downsample_indices(n, log=True)
    t = (idx + 1).astype(np.float64)
    fig, axes = _figure()
    ax = axes[0, 0]

    def family(curves: NDArray[np.float64], color: str, label: str) -> None:
        y = np.maximum(curves[:, idx], 1e-12)
        segs = np.stack([np.broadcast_to(t, y.shape), y], axis=-1)
        ax.add_collection(LineCollection(list(segs), colors=color, alpha=0.3, linewidths=0.8))
        ax.plot([], [], color=color, alpha=0.6, label=label)  # legend entry only

    family(r, "C0", "realised regret (runs)")
    ymin, ymax = float(np.min(np.maximum(r[:, idx], 1e-12))), float(np.max(r[:, idx]))
    if data_dependent is not None:
        d = np.asarray(data_dependent, dtype=np.float64)
        if d.ndim == 1:
            d = d[None, :]
        family(d, "C1", "data-dependent bound (A.21)")
        dfin = d[:, idx][np.isfinite(d[:, idx])]
        if dfin.size:
            ymax = max(ymax, float(dfin.max()))
    if theorem is not None:
        tt, bb = (np.asarray(v, dtype=np.float64) for v in theorem)
        ok = np.isfinite(bb)
        if ok.any():
            ax.plot(tt[ok], bb[ok], "k-", label="theorem bound")
            ymax = max(ymax, float(bb[ok].max()))
        else:
            ax.text(0.02, 0.95, "theorem bound = inf", transform=ax.transAxes)
    if trivial is not None:
        ax.plot(t, t * trivial, "k:", label="trivial (t+1) max \u0394")
        ymax = max(ymax, float(t[-1] * trivial))
    _log_axes(ax)
    ax.set_xlim(1.0, float(t[-1]))
    ax.set_ylim(max(ymin, 1e-12) / 2.0, max(ymax, ymin) * 2.0)
    ax.set_xlabel("iteration t")
    ax.set_ylabel("regret")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_regret_measures(
    exact: Mapping[str, ArrayLike],
    paper: Mapping[str, ArrayLike],
    path: str | os.PathLike[str] | None = None,
    *,
    title: str = "LQG: exact regret vs the paper's measure (95% CI)",
) -> Any:
    """Both regret measures of every agent, mean and pointwise Student-t 95% band.

    The exact regret sums :math:`\\mu^* - \\mu(x_t)` over the exact arm means; the paper's
    measure (seed Fig. 5.1) sums :math:`\\mu^* - r_t` over the realised payoffs. One colour
    per agent, solid for the exact regret and dashed for the paper's measure; curves
    downsampled to :data:`MAX_POINTS` vertices, no band for a single run.

    Parameters
    ----------
    exact : mapping of agent name to array (runs, T)
        Cumulative regret from the exact arm means.
    paper : mapping of agent name to array (runs, T)
        Cumulative paper measure, same agents and shapes.
    path : path, optional
        Where to save the PNG.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> runs = np.cumsum(np.random.default_rng(0).uniform(size=(3, 5000)), axis=1)
    >>> fig = plot_regret_measures({"optimist": runs}, {"optimist": runs + 1.0})
    >>> [len(line.get_xdata()) for line in fig.axes[0].get_lines()]  # downsampled
    [400, 400]
    """
    from mis_theory.experiments.stats import mean_ci_curve

    missing = set(exact) ^ set(paper)
    if missing:
        raise ValueError(
            f"exact and paper must name the same agents; only one names {sorted(missing)}"
        )
    fig, axes = _figure(size=(6.4, 4.2))
    ax = axes[0, 0]
    for i, name in enumerate(exact):
        colour = f"C{i % 10}"
        for c, style, label in (
            (exact[name], "-", "exact regret (arm means)"),
            (paper[name], "--", "paper measure (realised payoffs)"),
        ):
            c = np.asarray(c, dtype=np.float64)
            mean, lo, hi = mean_ci_curve(c)
            idx = downsample_indices(mean.size)
            t = (idx + 1).astype(np.float64)
            ax.plot(t, mean[idx], style, color=colour, lw=1.2, label=f"{_label(name)}: {label}")
            if c.shape[0] > 1:
                ax.fill_between(t, lo[idx], hi[idx], color=colour, alpha=0.15, linewidth=0)
    ax.set_xlabel("t")
    ax.set_ylabel("cumulative regret (payoff units)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig
