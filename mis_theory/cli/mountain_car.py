"""``mis-theory mountain-car``: the Continuous Mountain Car comparison of seed Sec. 5.3.

Example (the seed's settings, Table 5.2)::

    mis-theory mountain-car --agents optimist2,pgpe,pbpois --horizon 5000 --runs 5 \\
        --seed 0 --out runs/mountain-car --jobs 2

It writes ``DIR/results.json`` (the runner's), ``DIR/returns.csv`` (mean and 95% CI of the
running average return per agent), ``DIR/control.json`` (average return after ``T`` episodes
per agent, next to the seed's numbers; PGPE's learning-rate search), the figures
(cumulative return with CIs as seed Fig. 5.6, KDE maps of the hyperpolicy means played as
Fig. 5.7, hyperparameters over time) and one checkpoint per finished run (re-running resumes).

This module also holds the machinery shared with ``mis-theory cartpole``
(:class:`ControlProblem`, :func:`control_config`, :func:`control_summary`,
:func:`write_control_figures`).

Regret.  The exact mean payoff of a hyperpolicy is not known in closed form for these tasks,
so the runner's ``regret`` (in ``results.json``/``regret.csv``) is here the *shortfall to the
payoff bound*, :math:`\\sum_s (1 - f_s)` with the realised payoffs :math:`f_s \\in [0, 1]` --
an affine function of the cumulative return, not a regret against the best arm.  The
numbers to read are the returns (``returns.csv``, ``control.json``).

Presets (issue 11).  ``--preset theory`` (default) or ``--preset public-code``; the
OPTIMIST2 factors the authors' public ``optimist.py`` determines are also flags:
``--bonus-constant`` (``public``: :math:`\\sqrt2 + 1/3`), ``--f-norm`` (``max-seen``: the largest
payoff so far, ``return_abs_max``) and ``--threshold-delta`` (``constant``: the threshold
:math:`M_t` with :math:`\\log(1/\\delta)`).  What the public code does *not* determine (its
command lines are not in the repository) or what the library does not reproduce: the value
of ``k`` (:math:`\\kappa`; the code's default is 2, the seed says 3), the mean box (the code's
``generate_grid`` builds a square ``[mu_min, mu_max]^d``, so the seed's
:math:`[-1, 1] \\times [0, 20]` needs an edited grid), its vertex grid ``linspace`` (the library
uses cell centres, erratum ``thm-4.4.2-grid-spacing``), the payoff (the public code feeds the
raw discounted return, ``rescale_ep_return`` raises for Mountain Car; the library's payoff
is the affine map to [0, 1]), the episode length and discount.  PGPE and PB-POIS are not
affected by the preset.

Agent contract.  PGPE, PB-POIS and HOO have no finite arm set; they follow the token
extension documented in :mod:`mis_theory.agents.pgpe` (``select()`` returns an integer token,
``arm_parameters(token)`` the hyperpolicy ``(mean, std)`` it stands for), so the same loop
drives all agents.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mis_theory.cli.common import (
    CLIError,
    check_memory,
    check_output_dir,
    check_scheduler,
    emit_json,
    integer,
    parse_agent_list,
    real,
)

__all__ = [
    "AGENT_NAMES",
    "SEED_REPORTED_MC",
    "ControlProblem",
    "control_problem",
    "control_config",
    "control_summary",
    "make_task",
    "write_control_figures",
    "register",
    "run",
]

AGENT_NAMES = ("optimist2", "pgpe", "pbpois", "hoo")

#: Average return after 5000 episodes reported for seed Fig. 5.6 (5 runs, mean +- 95% CI).
SEED_REPORTED_MC = {
    "optimist2": (68.6, 1.4),
    "pgpe": (88.0, 2.7),
    "pbpois": (81.0, 7.2),
}


# ==========================================================================================
# shared machinery
# ==========================================================================================
def make_task(params: Mapping[str, Any]) -> Any:
    """Build the task named by ``params["task"]`` from its JSON-able parameters.

    Examples
    --------
    >>> make_task({"task": "mountain_car", "task_kwargs": {"horizon": 50}}).horizon
    50
    """
    name = params["task"]
    kwargs = dict(params.get("task_kwargs", {}))
    if name == "mountain_car":
        from mis_theory.tasks.mountain_car import MountainCarContinuous

        return MountainCarContinuous(**kwargs)
    if name == "cartpole":
        from mis_theory.tasks.cartpole import CartPoleSwingUp

        return CartPoleSwingUp(**kwargs)
    raise ValueError(f"unknown task {name!r}; use 'mountain_car' or 'cartpole'")


class ControlProblem:
    """A :class:`mis_theory.experiments.Problem` over a control task and a box of means.

    ``arm_means`` is ``[1.0]`` and ``best_mean`` is 1, the payoff bound (see the module
    docstring); ``play`` returns the realised payoffs as ``mu``.

    Examples
    --------
    >>> cfg = control_config("demo", task="mountain_car", task_kwargs={"horizon": 50}, lo=[-1.0, 0.0], hi=[1.0, 20.0], std=[0.3, 3.0], horizon=20, kappa=3, delta=0.2, eps=1.0, pgpe_lr=1.0, batch_size=5, pbpois_delta=0.2, hoo_nu1=1.0)
    >>> from mis_theory.experiments.runner import build_problem
    >>> problem = build_problem(cfg)
    >>> type(problem).__name__
    'ControlProblem'
    """

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = dict(params)
        self.task = make_task(params)
        self.lo = np.asarray(params["lo"], dtype=float)
        self.hi = np.asarray(params["hi"], dtype=float)
        self.std = np.asarray(params["std"], dtype=float)
        self.dim = self.lo.size
        self.arm_means = np.array([1.0])
        self.best_mean = 1.0

    # ------------------------------------------------------------------ agents
    def make_agent(self, name: str, horizon: int, rng: np.random.Generator) -> Any:
        p = self.params
        centre = 0.5 * (self.lo + self.hi)
        bounds = np.column_stack([self.lo, self.hi])
        if name == "optimist2":
            from mis_theory.agents.optimist import Optimist2

            return Optimist2(
                self.lo, self.hi, f_inf=1.0, kappa=p["kappa"], delta=p["delta"], eps=p["eps"],
                fixed_std=self.std, horizon=horizon, rng=rng, **optimist_index_options(p),
            )  # fmt: skip
        if name == "pgpe":
            from mis_theory.agents.pgpe import PGPE

            return PGPE(
                centre, self.std, learning_rate=p["pgpe_lr"], batch_size=p["batch_size"],
                natural=True, baseline="optimal", rng=rng,
            )  # fmt: skip
        if name == "pbpois":
            from mis_theory.agents.pbpois import PBPOIS

            return PBPOIS(
                centre, self.std, delta=p["pbpois_delta"], batch_size=p["batch_size"], rng=rng
            )
        if name == "hoo":
            from mis_theory.agents.hoo import HOO

            return HOO(bounds, nu1=p["hoo_nu1"], rho=p.get("hoo_rho"), std=self.std, rng=rng)
        raise ValueError(f"unknown agent {name!r}; choose from {AGENT_NAMES}")

    # ------------------------------------------------------------------ one run
    def play(
        self,
        agent: str,
        horizon: int,
        *,
        agent_rng: np.random.Generator,
        env_rng: np.random.Generator,
    ) -> Any:
        """One run: ``horizon`` episodes of ``agent`` (one per iteration)."""
        from mis_theory.experiments import PlayResult

        ag = self.make_agent(agent, horizon, agent_rng)
        record_terms = agent == "optimist2" and bool(self.params.get("record_bonus", False))
        arms = np.empty(horizon, dtype=np.int64)
        payoffs = np.empty(horizon)
        means = np.empty((horizon, self.dim))
        thetas = np.empty((horizon, self.dim))
        estimate = np.full(horizon, np.nan)
        bonus = np.full(horizon, np.nan)
        for t in range(horizon):
            arm = int(ag.select())
            if record_terms and ag.t > 0:
                bonus[t] = ag.thresholds_and_bonuses()[1][arm]
                estimate[t] = ag.estimates()[arm]
            mean, _ = ag.arm_parameters(arm)
            theta = ag.sample_theta(arm, agent_rng)
            f = self.task.sample_payoff(theta, env_rng)
            ag.update(arm, theta, f)
            arms[t], payoffs[t], means[t], thetas[t] = arm, f, mean, theta
        extras: dict[str, np.ndarray] = {
            "means": means,
            "thetas": thetas,
            "raw_returns": self.task.raw_from_payoff(payoffs),
        }
        if record_terms:
            extras["estimate"] = estimate
            extras["bonus"] = bonus
        return PlayResult(arms=arms, payoffs=payoffs, extras=extras, mu=payoffs.copy())


def control_problem(params: Mapping[str, Any]) -> ControlProblem:
    """Module-level factory (picklable by reference) for the runner.

    Examples
    --------
    >>> cfg = control_config("demo", task="mountain_car", task_kwargs={"horizon": 50}, lo=[-1.0, 0.0], hi=[1.0, 20.0], std=[0.3, 3.0], horizon=20, kappa=3, delta=0.2, eps=1.0, pgpe_lr=1.0, batch_size=5, pbpois_delta=0.2, hoo_nu1=1.0)
    >>> problem = control_problem(cfg.params)
    >>> isinstance(problem, ControlProblem)
    True
    """
    return ControlProblem(params)


def control_config(
    name: str,
    *,
    task: str,
    task_kwargs: Mapping[str, Any],
    lo: list[float],
    hi: list[float],
    std: list[float],
    horizon: int,
    kappa: float,
    delta: float,
    eps: float,
    pgpe_lr: float,
    batch_size: int,
    pbpois_delta: float,
    hoo_nu1: float | None,
    record_bonus: bool = False,
    optimist_options: Mapping[str, str] | None = None,
) -> Any:
    """An :class:`mis_theory.experiments.ExperimentConfig` for a control experiment.

    ``optimist_options`` holds OPTIMIST2's factors (``bonus_constant``, ``f_norm``,
    ``threshold_delta``; :data:`MC_FACTORS`); ``None`` keeps the theorem's choices.

    Examples
    --------
    >>> cfg = control_config("demo", task="mountain_car", task_kwargs={"horizon": 50}, lo=[-1.0, 0.0], hi=[1.0, 20.0], std=[0.3, 3.0], horizon=20, kappa=3, delta=0.2, eps=1.0, pgpe_lr=1.0, batch_size=5, pbpois_delta=0.2, hoo_nu1=1.0)
    >>> cfg.name, cfg.horizon
    ('demo', 20)
    """
    from mis_theory.experiments import ExperimentConfig

    params = {
        "task": task,
        "task_kwargs": dict(task_kwargs),
        "lo": list(lo),
        "hi": list(hi),
        "std": list(std),
        "kappa": kappa,
        "delta": delta,
        "eps": eps,
        "pgpe_lr": pgpe_lr,
        "batch_size": batch_size,
        "pbpois_delta": pbpois_delta,
        # None: HOO's default 2^((d-1)/d) (mis_theory.agents.hoo), recorded as the value used
        "hoo_nu1": 2.0 ** ((len(lo) - 1) / len(lo)) if hoo_nu1 is None else hoo_nu1,
        "record_bonus": bool(record_bonus),
    }
    if optimist_options is not None:
        for key, value in optimist_options.items():
            if key not in MC_FACTORS or value not in MC_FACTORS[key]:
                raise ValueError(f"unknown OPTIMIST2 option {key}={value!r}; see MC_FACTORS")
            params[key] = value
    return ExperimentConfig(
        name=name, params=params, horizon=horizon, problem_factory=control_problem
    )


#: OPTIMIST2 factors of the control experiments: ``name -> (theory, public-code)`` (issue 11)
MC_FACTORS: dict[str, tuple[str, str]] = {
    "bonus_constant": ("theorem", "public"),
    "f_norm": ("known", "max-seen"),
    "threshold_delta": ("schedule", "constant"),
}
MC_PRESETS: dict[str, dict[str, str]] = {
    "theory": {k: v[0] for k, v in MC_FACTORS.items()},
    "public-code": {k: v[1] for k, v in MC_FACTORS.items()},
}


def optimist_index_options(params: Mapping[str, Any]) -> dict[str, Any]:
    """Keyword options of :class:`~mis_theory.agents.optimist.Optimist2` from ``params``.

    Examples
    --------
    >>> optimist_index_options({"f_norm": "max-seen"})["bonus_scale"]
    'max_seen'
    """
    from mis_theory.bounds import C_DEV_LOWER, C_DEV_UPPER

    return {
        "bonus_constant": C_DEV_UPPER
        if params.get("bonus_constant", "theorem") == "public"
        else C_DEV_LOWER,
        "bonus_scale": "max_seen" if params.get("f_norm", "known") == "max-seen" else "known",
        "threshold_delta": str(params.get("threshold_delta", "schedule")),
    }


def _raw(result: Any, agent: str) -> np.ndarray:
    return np.stack([r.extras["raw_returns"] for r in result.records[agent]])


def control_summary(
    result: Any, seed_reported: Mapping[str, tuple[float, float]] | None = None
) -> dict:
    """Average return over all ``T`` episodes and over the last 10%, per agent (mean, CI).

    Examples
    --------
    >>> cfg = control_config("demo", task="mountain_car", task_kwargs={"horizon": 50}, lo=[-1.0, 0.0], hi=[1.0, 20.0], std=[0.3, 3.0], horizon=20, kappa=3, delta=0.2, eps=1.0, pgpe_lr=1.0, batch_size=5, pbpois_delta=0.2, hoo_nu1=1.0)
    >>> from mis_theory.experiments import run_experiment
    >>> res = run_experiment(cfg, ["pgpe"], runs=2, seed=0, progress=False)
    >>> sorted(control_summary(res)["pgpe"])
    ['average_return', 'average_return_last_10pct', 'wall_time_s']
    """
    from mis_theory.experiments import summarize

    out: dict[str, Any] = {}
    for agent in result.agents:
        raw = _raw(result, agent)
        tail = max(1, raw.shape[1] // 10)
        entry = {
            "average_return": summarize(raw.mean(axis=1)),
            "average_return_last_10pct": summarize(raw[:, -tail:].mean(axis=1)),
            "wall_time_s": float(sum(r.wall_time_s for r in result.records[agent])),
        }
        if seed_reported and agent in seed_reported:
            m, h = seed_reported[agent]
            entry["seed_reported_average_return"] = {"mean": m, "ci_halfwidth": h}
        out[agent] = entry
    return out


def returns_csv(result: Any) -> str:
    """Running average return: ``t`` then ``<agent>_mean, _ci_lo, _ci_hi`` per agent."""
    from mis_theory.experiments import mean_ci_curve

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    header: list[str] = ["t"]
    cols: list[Any] = []
    for agent in result.agents:
        raw = _raw(result, agent)
        running = np.cumsum(raw, axis=1) / np.arange(1, raw.shape[1] + 1)
        header += [f"{agent}_mean", f"{agent}_ci_lo", f"{agent}_ci_hi"]
        cols.extend(mean_ci_curve(running))
    w.writerow(header)
    for t, row in enumerate(np.column_stack(cols)):
        w.writerow([t, *(repr(float(v)) for v in row)])
    return buf.getvalue()


def write_control_figures(result: Any, out_dir: str | Path, *, labels: list[str]) -> dict[str, str]:
    """Figures: cumulative return with 95% CIs (Fig. 5.6), KDE of the means played (Fig. 5.7),
    hyperparameters over time (Fig. 5.9) and OPTIMIST2's estimate vs bonus (Fig. 5.10).

    Examples
    --------
    >>> cfg = control_config("demo", task="mountain_car", task_kwargs={"horizon": 50}, lo=[-1.0, 0.0], hi=[1.0, 20.0], std=[0.3, 3.0], horizon=20, kappa=3, delta=0.2, eps=1.0, pgpe_lr=1.0, batch_size=5, pbpois_delta=0.2, hoo_nu1=1.0)
    >>> import tempfile
    >>> from mis_theory.experiments import run_experiment
    >>> res = run_experiment(cfg, ["pgpe"], runs=2, seed=0, progress=False)
    >>> sorted(write_control_figures(res, tempfile.mkdtemp(), labels=["position gain", "velocity gain"]))
    ['cumulative_return', 'hyperparameters', 'kde']
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    from mis_theory.experiments import mean_ci_curve

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, str] = {}

    fig, ax = plt.subplots(figsize=(6, 4))
    for agent in result.agents:
        cum = np.cumsum(_raw(result, agent), axis=1)
        m, lo, hi = mean_ci_curve(cum)
        t = np.arange(1, m.size + 1)
        ax.plot(t, m, label=agent)
        ax.fill_between(t, lo, hi, alpha=0.25)
    ax.set_xlabel("episode")
    ax.set_ylabel("cumulative return")
    ax.set_title(f"{result.config.name}: cumulative return ({result.runs} runs, 95% CI)")
    ax.legend()
    fig.tight_layout()
    paths["cumulative_return"] = str(out / "cumulative_return.png")
    fig.savefig(paths["cumulative_return"], dpi=120)
    plt.close(fig)

    problem = ControlProblem(result.config.params)
    if problem.dim == 2:
        n = len(result.agents)
        fig, axes = plt.subplots(1, n, figsize=(4 * n, 3.6), squeeze=False)
        gx, gy = np.meshgrid(
            np.linspace(problem.lo[0], problem.hi[0], 80),
            np.linspace(problem.lo[1], problem.hi[1], 80),
        )
        for ax, agent in zip(axes[0], result.agents, strict=True):
            pts = np.concatenate([r.extras["means"] for r in result.records[agent]])
            if np.ptp(pts, axis=0).min() > 0:
                dens = gaussian_kde(pts.T)(np.vstack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
                ax.contourf(gx, gy, dens, levels=20)
            ax.set_title(f"{agent}: KDE of means played")
            ax.set_xlabel(labels[0])
            ax.set_ylabel(labels[1])
        fig.tight_layout()
        paths["kde"] = str(out / "kde_arms.png")
        fig.savefig(paths["kde"], dpi=120)
        plt.close(fig)

    fig, axes = plt.subplots(problem.dim, 1, figsize=(6, 2.2 * problem.dim), squeeze=False)
    for j in range(problem.dim):
        ax = axes[j, 0]
        for agent in result.agents:
            ax.plot(result.records[agent][0].extras["means"][:, j], lw=0.6, label=agent)
        ax.set_ylabel(labels[j])
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("episode (run 0)")
    fig.tight_layout()
    paths["hyperparameters"] = str(out / "hyperparameters.png")
    fig.savefig(paths["hyperparameters"], dpi=120)
    plt.close(fig)

    if "optimist2" in result.agents and "bonus" in result.records["optimist2"][0].extras:
        ex = result.records["optimist2"][0].extras
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
        axes[0].plot(ex["estimate"], lw=0.6)
        axes[0].set_title("truncated MIS estimate of x_t (payoff units)")
        axes[1].semilogy(ex["bonus"], lw=0.6)
        axes[1].set_title("exploration bonus of x_t")
        for ax in axes:
            ax.set_xlabel("iteration (run 0)")
        fig.tight_layout()
        paths["estimate_vs_bonus"] = str(out / "estimate_vs_bonus.png")
        fig.savefig(paths["estimate_vs_bonus"], dpi=120)
        plt.close(fig)
    return paths


def add_common_arguments(p: argparse.ArgumentParser, *, horizon: int, runs: int) -> None:
    """Arguments shared by ``mountain-car`` and ``cartpole`` (same runner as ``lqg``)."""
    p.add_argument(
        "--horizon",
        type=integer(maximum=10**15),
        default=horizon,
        help=f"episodes per run (default {horizon})",
    )
    p.add_argument(
        "--runs",
        type=integer(maximum=10**15),
        default=runs,
        help=f"runs per agent (default {runs})",
    )
    p.add_argument(
        "--seed",
        type=integer(minimum=0, maximum=2**128 - 1),
        default=0,
        help="master seed (default 0)",
    )
    p.add_argument("--out", default=None, help="output directory (required)")
    p.add_argument(
        "--jobs",
        type=integer(maximum=10**15),
        default=1,
        help="worker processes (loky; -1 = all cores)",
    )
    p.add_argument("--backend", choices=("loky", "dask", "serial"), default="loky")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (--backend dask)")
    p.add_argument("--delta", type=real(), default=0.2, help="OPTIMIST2 confidence delta")
    p.add_argument("--eps", type=real(), default=1.0, help="Rényi order 1 + eps, eps in (0, 1]")
    p.add_argument(
        "--pgpe-lr",
        default="search",
        help="PGPE learning rate, or 'search' over the seed's {3,2,1,0.1,0.01,0.001}",
    )
    p.add_argument(
        "--lr-search-runs",
        type=integer(maximum=10**15),
        default=3,
        help="runs per rate in the search",
    )
    p.add_argument(
        "--batch-size",
        type=integer(maximum=10**15),
        default=10,
        help="episodes per PGPE/PB-POIS step",
    )
    p.add_argument("--pbpois-delta", type=real(), default=0.4, help="PB-POIS confidence delta")
    p.add_argument(
        "--hoo-nu1",
        type=real(),
        default=None,
        help="HOO nu_1 (default 2^((d-1)/d), the smallest value that meets HOO's cell-diameter "
        "condition for dyadic splitting of the d-dimensional box; 1 meets it only for d = 1)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout")


def check_common(args: argparse.Namespace) -> list[str]:
    agents = parse_agent_list(args.agents, AGENT_NAMES)
    if args.out is None:
        raise CLIError("an output directory is required (for example --out runs/mc)", "--out")
    for field, value, low in (("--horizon", args.horizon, 2), ("--runs", args.runs, 1),
                              ("--batch-size", args.batch_size, 1),
                              ("--lr-search-runs", args.lr_search_runs, 1)):  # fmt: skip
        if value < low:
            raise CLIError(f"must be >= {low}, got {value}", field)
    if args.seed < 0:
        raise CLIError(f"must be >= 0, got {args.seed}", "--seed")
    if args.jobs == 0 or args.jobs < -1:
        raise CLIError(f"must be a positive integer or -1, got {args.jobs}", "--jobs")
    if args.jobs > 1024:
        raise CLIError(f"must be <= 1024 worker processes, got {args.jobs}", "--jobs")
    if args.batch_size > args.horizon and ({"pgpe", "pbpois"} & set(agents)):
        raise CLIError(
            f"must be <= --horizon ({args.horizon}): PGPE/PB-POIS would never update, "
            f"got {args.batch_size}",
            "--batch-size",
        )
    for field, value in (("--delta", args.delta), ("--pbpois-delta", args.pbpois_delta)):
        if not (0.0 < value < 1.0):
            raise CLIError(f"must lie in (0, 1), got {value}", field)
    if not (0.0 < args.eps <= 1.0):
        raise CLIError(f"must lie in (0, 1], got {args.eps}", "--eps")
    if args.hoo_nu1 is not None and not (math.isfinite(args.hoo_nu1) and args.hoo_nu1 >= 0):
        raise CLIError(f"must be a finite number >= 0, got {args.hoo_nu1}", "--hoo-nu1")
    if args.pgpe_lr != "search":
        try:
            lr = float(args.pgpe_lr)
        except ValueError:
            raise CLIError(
                f"must be a number or 'search', got {args.pgpe_lr!r}", "--pgpe-lr"
            ) from None
        if not (math.isfinite(lr) and lr > 0):
            raise CLIError(f"must be > 0, got {lr}", "--pgpe-lr")
    if args.backend == "dask" and not args.scheduler:
        raise CLIError("--backend dask needs a scheduler address", "--scheduler")
    if args.scheduler and args.backend != "dask":
        raise CLIError("only meaningful with --backend dask", "--scheduler")
    return agents


def check_resources(args: argparse.Namespace, agents: list[str], dim: int) -> None:
    """Refuse sizes that cannot fit (estimated first), an unreachable scheduler and an output
    directory that cannot be written -- before any run starts.

    Memory: every run keeps about ``4 dim + 8`` float64 values per episode (means, thetas,
    payoffs, returns, bonus); OPTIMIST2 holds two ``n_arms x T`` float64 tables of its grid of
    ``ceil(T^(1/kappa))^dim`` arms (4 copies at worst while growing).
    """
    t, runs = args.horizon, args.runs
    kappa = float(getattr(args, "kappa", 1.0))
    jobs = (os.cpu_count() or 1) if args.jobs == -1 else args.jobs
    workers = max(1, min(jobs, runs * len(agents)))
    need = 8.0 * (4 * dim + 8) * t * runs * len(agents)
    field = "--horizon"
    if "optimist2" in agents:
        grid = math.ceil(t ** (1.0 / kappa)) ** dim
        opt = 8.0 * 4 * grid * t * workers
        need += opt
        if opt > need / 2:
            field = "--kappa" if kappa < 2 else "--horizon"
    what = f"--horizon {t} x --runs {runs} ({len(agents)} agents"
    what += f", OPTIMIST2 grid at --kappa {kappa:g})" if "optimist2" in agents else ")"
    check_memory(need, field, what)
    if args.scheduler and args.backend == "dask":
        check_scheduler(args.scheduler, "--scheduler")
    check_output_dir(args.out, "--out")


def resolve_pgpe_lr(args: argparse.Namespace, task: Any, lo: np.ndarray, hi: np.ndarray,
                    std: np.ndarray, agents: list[str]) -> tuple[float, dict | None]:  # fmt: skip
    """The PGPE learning rate: given, or searched over the seed's set (seed Sec. 5.3).

    The search uses its own seeds (``SeedSequence(seed + 10_000)``), not the experiment's.
    """
    if args.pgpe_lr != "search":
        return float(args.pgpe_lr), None
    if "pgpe" not in agents:
        return 1.0, None
    from mis_theory.agents.pgpe import PGPE, SEED_LEARNING_RATES, search_learning_rate

    centre = 0.5 * (lo + hi)
    best, scores = search_learning_rate(
        lambda lr: PGPE(centre, std, learning_rate=lr, batch_size=args.batch_size),
        task.sample_payoff,
        args.horizon,
        rates=SEED_LEARNING_RATES,
        runs=args.lr_search_runs,
        seed=args.seed + 10_000,
    )
    raw_scores = {str(k): float(task.raw_from_payoff(v)) for k, v in scores.items()}
    return best, {"best": best, "mean_return_by_rate": raw_scores, "runs": args.lr_search_runs}


def execute(args: argparse.Namespace, config: Any, extra: dict[str, Any], *, labels: list[str],
            seed_reported: Mapping[str, tuple[float, float]] | None, title: str,
            post: Any = None) -> int:  # fmt: skip
    """Run, write ``returns.csv``/``control.json``/figures and report.

    ``post(result)`` may return a JSON-able summary stored under ``"bonus_vs_estimate"``.
    """
    from mis_theory.experiments import CheckpointMismatchError, run_experiment
    from mis_theory.experiments.checkpoint import atomic_write_text

    agents = check_common(args) if not hasattr(args, "_agents") else args._agents
    try:
        result = run_experiment(
            config, agents, runs=args.runs, seed=args.seed, out_dir=args.out, jobs=args.jobs,
            backend=args.backend, scheduler=args.scheduler,
            progress=False if args.quiet else None,
        )  # fmt: skip
    except CheckpointMismatchError as exc:
        raise CLIError(str(exc), "--out") from None
    except ConnectionError as exc:
        raise CLIError(str(exc), "--scheduler") from None
    summary = control_summary(result, seed_reported)
    if post is not None:
        extra = {**extra, "bonus_vs_estimate": post(result)}
    out = Path(args.out)
    atomic_write_text(out / "returns.csv", returns_csv(result))
    report = {"config": result.config.to_dict(), "seed": args.seed, "runs": args.runs,
              "agents": summary, **extra}  # fmt: skip
    from mis_theory.cli.common import jsonable

    atomic_write_text(out / "control.json", json.dumps(jsonable(report), indent=2, allow_nan=False))
    figures = {} if args.no_figures else write_control_figures(result, out, labels=labels)
    if args.json:
        emit_json({"out": str(out), "resumed_runs": result.resumed, "agents": summary,
                   "figures": figures, **extra})  # fmt: skip
        return 0
    print(f"{title}: {args.runs} runs x {args.horizon} episodes, seed {args.seed} -> {out}")
    print(
        f"{'agent':<10} {'avg return':>11} {'95% CI':>20} {'last 10%':>9} {'seed':>13} {'wall s':>8}"
    )
    for a, s in summary.items():
        ar = s["average_return"]
        ci = ar["ci95"]
        ci_txt = f"[{ci[0]:.1f}, {ci[1]:.1f}]" if ci else "-"
        sr = s.get("seed_reported_average_return")
        sr_txt = f"{sr['mean']:.1f}+-{sr['ci_halfwidth']:.1f}" if sr else "-"
        print(f"{a:<10} {ar['mean']:>11.2f} {ci_txt:>20} "
              f"{s['average_return_last_10pct']['mean']:>9.2f} {sr_txt:>13} {s['wall_time_s']:>8.1f}")  # fmt: skip
    for key, value in extra.items():
        print(f"{key}: {json.dumps(jsonable(value))}")
    return 0


# ==========================================================================================
# mountain-car sub-command
# ==========================================================================================
def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``mountain-car`` sub-command.

    Examples
    --------
    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="mis-theory").add_subparsers()
    >>> register(sub).prog
    'mis-theory mountain-car'
    """
    p = subparsers.add_parser(
        "mountain-car",
        help="Continuous Mountain Car comparison of seed Sec. 5.3 (OPTIMIST2, PGPE, PB-POIS)",
        description=(
            "Seeded repeated runs on gymnasium's MountainCarContinuous-v0 dynamics with a linear "
            "controller; hyperpolicy means in [-1, 1] x [0, 20] (the seed prints the degenerate "
            "[-1, -1] x [0, 20]), std diag(0.15, 3), kappa 3, delta 0.2 (Table 5.2)."
        ),
    )
    p.add_argument("--agents", default="optimist2,pgpe,pbpois",
                   help=f"comma-separated agents among {', '.join(AGENT_NAMES)}")  # fmt: skip
    add_common_arguments(p, horizon=5000, runs=5)
    p.add_argument("--kappa", type=real(), default=3.0, help="OPTIMIST2 kappa (default 3)")
    p.add_argument("--action-cost", type=real(), default=0.1,
                   help="c in r = 100 [goal] - c a^2 (gymnasium 0.1; the seed's wording: 1)")  # fmt: skip
    add_mc_factor_arguments(p)
    p.set_defaults(func=run)
    return p


def add_mc_factor_arguments(p: argparse.ArgumentParser) -> None:
    """``--preset`` and the OPTIMIST2 factor flags (default: the preset's value)."""
    p.add_argument("--preset", choices=sorted(MC_PRESETS), default="theory",
                   help="theory (default) or public-code (OPTIMIST2 as the authors' code)")  # fmt: skip
    p.add_argument("--bonus-constant", choices=MC_FACTORS["bonus_constant"], default=None,
                   help="theorem = sqrt2 + 4/3, public = sqrt2 + 1/3 (default: the preset's)")  # fmt: skip
    p.add_argument("--f-norm", choices=MC_FACTORS["f_norm"], default=None,
                   help="known = 1 or max-seen = largest payoff so far (default: the preset's)")  # fmt: skip
    p.add_argument("--threshold-delta", choices=MC_FACTORS["threshold_delta"], default=None,
                   help="M_t with log(1/delta_t) or log(1/delta) (default: the preset's)")  # fmt: skip


def mc_factor_options(args: argparse.Namespace) -> dict[str, str]:
    """The preset's OPTIMIST2 factors overridden by the explicit flags."""
    out = dict(MC_PRESETS[args.preset])
    for key in MC_FACTORS:
        value = getattr(args, key, None)
        if value is not None:
            out[key] = value
    return out


def run(args: argparse.Namespace) -> int:
    """Run the Mountain Car comparison; exit status 0.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.cli import main
    >>> main(["mountain-car", "--runs", "0", "--out", tempfile.mkdtemp()])
    2
    """
    agents = check_common(args)
    if not (math.isfinite(args.action_cost) and args.action_cost >= 0):
        raise CLIError(f"must be a finite number >= 0, got {args.action_cost}", "--action-cost")
    if not 1 <= args.kappa <= 1e6:
        raise CLIError(f"must lie in [1, 1e6], got {args.kappa:g}", "--kappa")
    check_resources(args, agents, dim=2)
    args._agents = agents
    from mis_theory.tasks.mountain_car import SEED_MEAN_BOX, SEED_STD, MountainCarContinuous

    task_kwargs: dict[str, Any] = {"action_cost": float(args.action_cost)}
    task = MountainCarContinuous(**task_kwargs)
    lo = np.array([b[0] for b in SEED_MEAN_BOX])
    hi = np.array([b[1] for b in SEED_MEAN_BOX])
    std = np.array(SEED_STD)
    lr, search = resolve_pgpe_lr(args, task, lo, hi, std, agents)
    config = control_config(
        "mountain-car", task="mountain_car", task_kwargs=task_kwargs, lo=lo.tolist(),
        hi=hi.tolist(), std=std.tolist(), horizon=args.horizon, kappa=args.kappa,
        delta=args.delta, eps=args.eps, pgpe_lr=lr, batch_size=args.batch_size,
        pbpois_delta=args.pbpois_delta, hoo_nu1=args.hoo_nu1,
        optimist_options=mc_factor_options(args),
    )  # fmt: skip
    extra = {"pgpe_learning_rate": lr, "preset": args.preset, "factors": mc_factor_options(args)}
    if search is not None:
        extra["pgpe_learning_rate_search"] = search
    seed_ref = SEED_REPORTED_MC if args.horizon == 5000 and args.action_cost == 0.1 else None
    return execute(args, config, extra, labels=["position gain", "velocity gain"],
                   seed_reported=seed_ref, title="Mountain Car")  # fmt: skip
