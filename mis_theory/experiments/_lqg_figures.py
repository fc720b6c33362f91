"""The PNG figures of one LQG experiment (seed Figs 5.1-5.4), one function per figure.

:func:`mis_theory.experiments.lqg.write_figures` and ``mis-theory lqg`` draw them. Each figure
reads an :class:`~mis_theory.experiments.runner.ExperimentResult` and a :class:`FigureProblem`,
the few numpy arrays of an :class:`~mis_theory.experiments.lqg.LQGBandit` that the figures
use. A :class:`FigureProblem` pickles without importing the agents (the bandit itself holds
the OPTIMIST kernels), so that the figure workers of the command line
(:mod:`mis_theory.cli._figure_workers`) can receive it cheaply. :class:`LQGFigures` is the
figure set those workers draw: ``arm_means`` depends on the problem only and is rendered
before the results arrive.

matplotlib is imported lazily, through :mod:`mis_theory.plots` (object-oriented API, Agg
canvas, no global backend change).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from mis_theory.experiments.lqg import LQGBandit
    from mis_theory.experiments.runner import ExperimentResult

__all__ = [
    "FIGURES",
    "ArmTable",
    "FigureJob",
    "FigureProblem",
    "LQGFigures",
    "figure_names",
    "render",
    "write_figures",
]

#: figure name -> file name, in the order the figures are drawn (the keys of ``--json``'s
#: ``"figures"``)
FIGURES: dict[str, str] = {
    "regret": "regret.png",
    "selected_arms": "selected_arms.png",
    "arm_means": "arm_means.png",
    "regret_bounds": "regret_bounds.png",
    "regret_measures": "regret_measures.png",
}


def _cost(name: str, agents: int, runs: int) -> float:
    """Rough seconds to draw ``name`` once the results are known (fitted at K = 100,
    T = 5000 with 1-3 agents and 1-8 runs on a 2-core machine; ``arm_means`` is rendered
    before the results arrive)."""
    if name == "regret":
        return 0.13 + 0.01 * agents
    if name == "selected_arms":
        return 0.1 * agents  # one panel per agent
    if name == "regret_bounds":
        return 0.17 + 0.03 * runs  # realised_beta of every OPTIMIST run
    if name == "regret_measures":
        return 0.1 + 0.03 * agents + (0.05 * agents if runs > 1 else 0.0)  # bands
    return 0.0


@dataclass(frozen=True)
class ArmTable:
    """The arms and their exact means: all that ``arm_means.png`` (seed Fig 5.3) shows.

    Examples
    --------
    >>> import numpy as np
    >>> table = ArmTable(np.array([-1.0, 0.0]), np.full(2, 0.15), np.array([0.2, 0.9]), False)
    >>> table.mus.size
    2
    """

    mus: NDArray[np.float64]
    sigmas: NDArray[np.float64]
    arm_means: NDArray[np.float64]
    learn_std: bool


@dataclass(frozen=True)
class FigureProblem:
    """The arrays and constants of an :class:`~mis_theory.experiments.lqg.LQGBandit` that the
    figures read (numpy only: unpickling it imports neither numba nor the agents).

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> from mis_theory.experiments.runner import build_problem
    >>> fp = FigureProblem.from_problem(build_problem(lqg_config(arms=5, sigma=0.15, horizon=50)))
    >>> fp.n_arms, fp.divergences.shape, fp.arms.learn_std
    (5, (5, 5), False)
    """

    arms: ArmTable
    best_mean: float
    divergences: NDArray[np.float64]
    delta: float
    eps: float
    f_inf: float
    initial_arm: int

    @property
    def n_arms(self) -> int:
        """Number of arms K."""
        return int(self.arms.mus.size)

    @classmethod
    def from_problem(cls, problem: LQGBandit) -> FigureProblem:
        """The figure data of ``problem`` (arrays copied out of the bandit)."""
        return cls(
            arms=ArmTable(
                mus=np.asarray(problem.mus, dtype=np.float64),
                sigmas=np.asarray(problem.sigmas, dtype=np.float64),
                arm_means=np.asarray(problem.arm_means, dtype=np.float64),
                learn_std=problem.std_box is not None,
            ),
            best_mean=float(problem.best_mean),
            divergences=np.asarray(problem.divergences, dtype=np.float64),
            delta=float(problem.delta),
            eps=float(problem.eps),
            f_inf=float(problem.f_inf),
            initial_arm=int(problem.initial_arm),
        )


@dataclass(frozen=True)
class FigureJob:
    """What every figure needs once the runs are done: the results and the problem.

    Examples
    --------
    >>> FigureJob.__dataclass_fields__.keys()
    dict_keys(['result', 'problem'])
    """

    result: ExperimentResult
    problem: FigureProblem


def figure_names(agents: Sequence[str], *, measures: bool = True) -> tuple[str, ...]:
    """The figures of an experiment with ``agents``, in drawing order.

    ``regret_bounds`` needs OPTIMIST; ``measures=False`` leaves out ``regret_measures`` (the
    set of :func:`mis_theory.experiments.lqg.write_figures`).

    Examples
    --------
    >>> figure_names(["ucb1"])
    ('regret', 'selected_arms', 'arm_means', 'regret_measures')
    >>> figure_names(["optimist"], measures=False)
    ('regret', 'selected_arms', 'arm_means', 'regret_bounds')
    """
    names = [n for n in FIGURES if n != "regret_bounds" or "optimist" in agents]
    return tuple(n for n in names if measures or n != "regret_measures")


def _render_arm_means(arms: ArmTable) -> Any:
    from mis_theory import plots

    return plots.plot_arm_means(
        arms.mus, arms.arm_means, sigmas=arms.sigmas if arms.learn_std else None
    )


def _render_regret(job: FigureJob) -> Any:
    from mis_theory import plots

    result = job.result
    tag = "5.4" if job.problem.arms.learn_std else "5.1"
    return plots.plot_cumulative_regret(
        {a: result.regret(a) for a in result.agents},
        title=f"LQG (seed Fig {tag}): cumulative regret, mean and 95% CI",
    )


def _render_selected_arms(job: FigureJob) -> Any:
    from mis_theory import plots

    result, arms = job.result, job.problem.arms
    best = int(np.argmax(arms.arm_means))
    return plots.plot_selected_arms(
        {
            a: (
                np.asarray(result.records[a][0].extras["x_mean"])
                if a == "optimist2"
                else arms.mus[result.records[a][0].arms]
            )
            for a in result.agents
        },
        best=float(arms.mus[best]),
    )


def _render_regret_bounds(job: FigureJob) -> Any:
    from mis_theory import plots
    from mis_theory.bounds import data_dependent_regret_bound, regret_bound_discrete
    from mis_theory.experiments.lqg import realised_beta

    result, p = job.result, job.problem
    means = p.arms.arm_means
    regs = result.regret("optimist")
    dds = []
    for rec in result.records["optimist"]:
        beta, _, _ = realised_beta(rec.arms, p.divergences, p.n_arms, p.delta, p.eps)
        d0 = float(p.best_mean - means[rec.arms[0]])
        dds.append(
            np.concatenate([[d0], data_dependent_regret_bound(d0, beta, p.f_inf, cumulative=True)])
        )
    horizon = regs.shape[1]
    tt = np.unique(np.geomspace(1, max(horizon - 1, 1), 30).round())
    log_v = float(np.max(p.divergences))
    v = math.exp(log_v) if log_v < 700 else math.inf
    d0 = float(p.best_mean - means[p.initial_arm])
    thm = np.asarray(
        regret_bound_discrete(tt, p.n_arms, p.delta, p.eps, v, p.f_inf, delta0=d0),
        dtype=np.float64,
    )
    return plots.plot_regret_vs_bounds(
        regs, np.stack(dds), (tt + 1, thm), trivial=float(p.best_mean - means.min())
    )


def _render_regret_measures(job: FigureJob) -> Any:
    from mis_theory import plots
    from mis_theory.experiments.lqg import paper_regret

    result = job.result
    return plots.plot_regret_measures(
        {a: result.regret(a) for a in result.agents},
        {a: paper_regret(result, a) for a in result.agents},
        title=f"LQG, {result.runs} runs: exact regret vs the paper's measure (95% CI)",
    )


def render(name: str, job: FigureJob) -> bytes:
    """The PNG bytes of figure ``name`` (a key of :data:`FIGURES`).

    Examples
    --------
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> job = FigureJob(res, FigureProblem.from_problem(build_problem(cfg)))
    >>> render("regret", job)[:4]
    b'\\x89PNG'
    """
    from mis_theory import plots

    if name == "arm_means":
        fig = _render_arm_means(job.problem.arms)
    elif name == "regret":
        fig = _render_regret(job)
    elif name == "selected_arms":
        fig = _render_selected_arms(job)
    elif name == "regret_bounds":
        fig = _render_regret_bounds(job)
    elif name == "regret_measures":
        fig = _render_regret_measures(job)
    else:
        raise ValueError(f"name must be one of {sorted(FIGURES)}, got {name!r}")
    return plots.png_bytes(fig)


def write_figures(
    job: FigureJob, out_dir: str | os.PathLike[str], names: Sequence[str]
) -> dict[str, str]:
    """Draw the figures ``names`` in this process; figure name -> path written.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> job = FigureJob(res, FigureProblem.from_problem(build_problem(cfg)))
    >>> sorted(write_figures(job, tempfile.mkdtemp(), ["arm_means", "regret"]))
    ['arm_means', 'regret']
    """
    figures = LQGFigures(out_dir)
    return {name: figures.draw(name, job) for name in names}


class LQGFigures:
    """The figures of one ``mis-theory lqg`` run as a figure set of
    :class:`mis_theory.cli._figure_workers.FigureWorkers`.

    Parameters
    ----------
    out_dir : path
        Where the PNGs go (the names of :data:`FIGURES`; written atomically).
    agents, runs : int, optional
        Number of agents and of runs per agent: the drawing costs (:meth:`cost`) grow with
        them, and with several runs :meth:`warm` also imports the confidence-band code.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.experiments import run_experiment
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> from mis_theory.experiments.runner import build_problem
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> problem = FigureProblem.from_problem(build_problem(cfg))
    >>> figures = LQGFigures(tempfile.mkdtemp())
    >>> figures.prepare(["arm_means"], problem.arms)  # before the results
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> figures.draw("arm_means", FigureJob(res, problem)).endswith("arm_means.png")
    True
    """

    def __init__(self, out_dir: str | os.PathLike[str], *, agents: int = 1, runs: int = 1) -> None:
        self.out_dir = Path(out_dir)
        self.agents = int(agents)
        self.runs = int(runs)
        self._ready: dict[str, bytes] = {}

    def warm(self) -> None:
        """Import what drawing needs (matplotlib's Agg canvas, the plots, the bounds; and
        scipy.special for the confidence bands when there are several runs)."""
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.collections  # noqa: F401
        import matplotlib.figure  # noqa: F401
        import matplotlib.ticker  # noqa: F401

        import mis_theory.bounds  # noqa: F401
        import mis_theory.experiments.stats  # noqa: F401
        import mis_theory.plots  # noqa: F401

        if self.runs > 1:
            import scipy.special  # noqa: F401  (Student-t bands of mean_ci_curve)

    def cost(self, name: str) -> float:
        """Estimated seconds to draw ``name`` once the results are known."""
        if name not in FIGURES:
            raise ValueError(f"name must be one of {sorted(FIGURES)}, got {name!r}")
        return _cost(name, self.agents, self.runs)

    def prepare(self, names: Sequence[str], context: ArmTable) -> None:
        """Before the results: render the figures of ``names`` that need only ``context``."""
        if "arm_means" in names:
            from mis_theory import plots

            self._ready["arm_means"] = plots.png_bytes(_render_arm_means(context))

    def draw(self, name: str, job: FigureJob) -> str:
        """Write figure ``name`` (rendered now unless :meth:`prepare` did); its path."""
        from mis_theory.experiments.checkpoint import atomic_write_bytes

        png = self._ready.pop(name, None)
        if png is None:
            png = render(name, job)
        path = self.out_dir / FIGURES[name]
        atomic_write_bytes(path, png)
        return str(path)
