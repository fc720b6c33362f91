"""``mis-theory lqg``: the LQG bandit experiments of seed Section 5.2 (Figs 5.1-5.4).

Example::

    mis-theory lqg --agents optimist,ucb1,gpucb --arms 100 --sigma 0.15 --horizon 5000 \\
        --runs 30 --seed 0 --out runs/lqg --jobs 2

writes ``DIR/results.json``, ``DIR/regret.csv``, the PNG figures and one checkpoint per
finished run under ``DIR/checkpoints`` (re-running the same command resumes).

Presets (issue 11): ``--preset theory`` (the default: the theorems' constants and known
bounds) or ``--preset public-code`` (the authors' public code and seed Sec. 5.2); every
factor also has its own flag, which overrides the preset (``--bonus-constant``, ``--f-norm``,
``--start-state``, ``--ucb1-schedule``, ``--gpucb-model``, ``--threshold-delta``; see
:mod:`mis_theory.experiments.lqg`).  Besides the exact regret the command reports the paper's
own measure (realised payoffs against the best arm's mean, ``paper_regret.csv`` and both
curves in ``regret_measures.png``).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from mis_theory.cli._figure_workers import FigureWorkers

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

__all__ = ["add_factor_arguments", "factor_options", "register", "run"]


def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``lqg`` sub-command.

    Examples
    --------
    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="mis-theory").add_subparsers()
    >>> register(sub).prog
    'mis-theory lqg'
    """
    p = subparsers.add_parser(
        "lqg",
        help="LQG bandit experiment of seed Sec. 5.2 (OPTIMIST vs UCB1 vs GP-UCB)",
        description=(
            "Repeated seeded runs of bandit agents on the seed's 1-D LQG (Table 5.1). Regret "
            "is computed from exact arm means. Writes results.json, regret.csv, PNG figures "
            "and per-run checkpoints (re-running resumes)."
        ),
    )
    p.add_argument(
        "--agents",
        default="optimist,ucb1,gpucb",
        help="comma-separated agents among optimist, ucb1, gpucb, optimist2 (default: the first three)",
    )
    p.add_argument(
        "--arms", type=integer(maximum=10**15), default=100, help="number of arms K (default 100)"
    )
    p.add_argument(
        "--sigma",
        type=real(),
        default=0.15,
        help="hyper-policy std (5.2.1) or smallest std (--learn-std); default 0.15",
    )
    p.add_argument(
        "--horizon", type=integer(maximum=10**15), default=5000, help="pulls per run (default 5000)"
    )
    p.add_argument(
        "--runs", type=integer(maximum=10**15), default=30, help="runs per agent (default 30)"
    )
    p.add_argument(
        "--seed",
        type=integer(minimum=0, maximum=2**128 - 1),
        default=0,
        help="master seed (default 0)",
    )
    p.add_argument("--out", default=None, help="output directory (required)")
    p.add_argument(
        "--learn-std",
        action="store_true",
        help="seed 5.2.2: arms on a (mean, log-std) grid with a finite-divergence std box",
    )
    p.add_argument(
        "--std-levels",
        type=integer(minimum=2, maximum=10**15),
        default=5,
        help="log-std levels of the --learn-std grid (arms must be a multiple)",
    )
    p.add_argument(
        "--jobs",
        type=integer(maximum=10**15),
        default=1,
        help="worker processes (loky; -1 = all cores)",
    )
    p.add_argument("--backend", choices=("loky", "dask"), default="loky")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (--backend dask)")
    p.add_argument("--delta", type=real(), default=0.2, help="confidence delta (default 0.2)")
    p.add_argument("--eps", type=real(), default=1.0, help="Rényi order 1 + eps, eps in (0, 1]")
    p.add_argument(
        "--kappa",
        type=real(),
        default=2.0,
        help="OPTIMIST2 grid schedule tau_t = ceil(t^(1/kappa)) (default 2; Thm 4.4.3 asks >= 2)",
    )
    add_factor_arguments(p)
    p.add_argument(
        "--estimator",
        choices=("balance", "martingale"),
        default="balance",
        help="OPTIMIST/OPTIMIST2 index: balance = the seed's (4.8)-(4.9) (default); martingale = "
        "the index proved for adaptively collected samples (mis_theory.adaptive)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--no-figures",
        action="store_true",
        help="skip the PNG figures (by default drawn by 2 forked worker processes while the "
        "runs compute, on Linux; MIS_THEORY_FIGURE_WORKERS=N sets the number, 0 draws them "
        "in this process after the runs)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout")
    p.set_defaults(func=run)
    return p


#: flag -> (factor, help); the choices come from mis_theory.experiments.lqg.FACTORS
_FACTOR_FLAGS: dict[str, tuple[str, str]] = {
    "--bonus-constant": (
        "bonus_constant",
        "OPTIMIST bonus constant: theorem = sqrt2 + 4/3 (seed (4.9)), public = sqrt2 + 1/3",
    ),
    "--f-norm": (
        "f_norm",
        "||f|| in the OPTIMIST bonus: known = 1 (the theorem), max-seen = largest payoff so far",
    ),
    "--start-state": (
        "start_state",
        "per-episode s0 ~ U[-4,4] (seed) or per-run (one s0 per run, the public LQG1D)",
    ),
    "--ucb1-schedule": (
        "ucb1_schedule",
        "UCB1: auer = 2 log t, seed = 2 log(1/delta_t), delta_t = 3 delta/(t^2 pi^2 K)",
    ),
    "--gpucb-model": (
        "gpucb_model",
        "GP-UCB: srinivas (Srinivas beta_t, noise var --gp-noise-var) or public (sklearn "
        "default kernel, alpha 1e-10, beta_t = 2 log(|D|(t pi)^2/6*delta))",
    ),
    "--threshold-delta": (
        "threshold_delta",
        "OPTIMIST threshold M_t with log(1/delta_t) (schedule) or log(1/delta) (constant, what "
        "the public code computes)",
    ),
}


def add_factor_arguments(p: argparse.ArgumentParser) -> None:
    """``--preset`` and one flag per factor (default: the preset's value).

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_factor_arguments(p)
    >>> factor_options(p.parse_args(["--preset", "public-code"]))["bonus_constant"]
    'public'
    """
    from mis_theory.experiments.lqg import FACTORS, PRESETS

    p.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        default="theory",
        help="theory (default: the theorems) or public-code (the authors' code, seed Sec. 5.2)",
    )
    for flag, (factor, text) in _FACTOR_FLAGS.items():
        p.add_argument(
            flag, choices=FACTORS[factor], default=None, help=f"{text} (default: the preset's)"
        )
    p.add_argument(
        "--gp-noise-var",
        type=real(),
        default=0.01,
        help="GP-UCB modelled noise variance with --gpucb-model srinivas (default 0.01)",
    )


def factor_options(args: argparse.Namespace) -> dict[str, str]:
    """The factor values of ``args`` (the preset, overridden by the explicit flags).

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_factor_arguments(p)
    >>> opts = factor_options(p.parse_args([]))
    >>> opts["bonus_constant"], opts["f_norm"]
    ('theorem', 'known')
    """
    from mis_theory.experiments.lqg import preset_options

    overrides = {
        factor: getattr(args, flag[2:].replace("-", "_"))
        for flag, (factor, _) in _FACTOR_FLAGS.items()
    }
    return preset_options(args.preset, **overrides)


def _check_args(args: argparse.Namespace) -> list[str]:
    from mis_theory.experiments.lqg import AGENT_NAMES

    agents = parse_agent_list(args.agents, AGENT_NAMES)
    if args.out is None:
        raise CLIError("an output directory is required (for example --out runs/lqg)", "--out")
    if args.arms < 2:
        raise CLIError(f"must be >= 2, got {args.arms}", "--arms")
    if not (math.isfinite(args.sigma) and args.sigma > 0):
        raise CLIError(f"must be a finite number > 0, got {args.sigma}", "--sigma")
    if not (SIGMA_MIN <= args.sigma <= SIGMA_MAX):
        raise CLIError(
            f"must lie in [{SIGMA_MIN:g}, {SIGMA_MAX:g}], got {args.sigma:g}: below, the exact "
            "arm means cannot be resolved in floating point around the means in [-1, 1]; "
            "above, computing the exact arm means takes minutes (82 s at 10 for 3 arms)",
            "--sigma",
        )
    if args.horizon < 2:
        raise CLIError(f"must be >= 2, got {args.horizon}", "--horizon")
    if args.runs < 1:
        raise CLIError(f"must be >= 1, got {args.runs}", "--runs")
    if args.seed < 0:
        raise CLIError(f"must be >= 0, got {args.seed}", "--seed")
    if args.jobs == 0 or args.jobs < -1:
        raise CLIError(f"must be a positive integer or -1, got {args.jobs}", "--jobs")
    if args.jobs > MAX_JOBS:
        raise CLIError(f"must be <= {MAX_JOBS} worker processes, got {args.jobs}", "--jobs")
    if not (0.0 < args.delta < 1.0):
        raise CLIError(f"must lie in (0, 1), got {args.delta}", "--delta")
    if not (0.0 < args.eps <= 1.0):
        raise CLIError(f"must lie in (0, 1], got {args.eps}", "--eps")
    if not (math.isfinite(args.kappa) and args.kappa > 1.0):
        raise CLIError(f"must be a finite number > 1, got {args.kappa}", "--kappa")
    if args.kappa > 1e6:
        raise CLIError(
            f"must be <= 1e6, got {args.kappa:g}: OPTIMIST2 computes tau_t = ceil(t^(1/kappa)) "
            "exactly from kappa as a fraction",
            "--kappa",
        )
    if args.backend == "dask" and not args.scheduler:
        raise CLIError(
            "--backend dask needs a scheduler address, e.g. tcp://host:8786", "--scheduler"
        )
    if args.scheduler and args.backend != "dask":
        raise CLIError("only meaningful with --backend dask", "--scheduler")
    if not (math.isfinite(args.gp_noise_var) and args.gp_noise_var > 0):
        raise CLIError(f"must be a finite number > 0, got {args.gp_noise_var}", "--gp-noise-var")
    if "optimist2" in agents and factor_options(args)["start_state"] == "per-run":
        raise CLIError(
            "optimist2 needs --start-state per-episode (the exact means given s0 are computed "
            "for the grid agents only)",
            "--start-state",
        )
    if args.learn_std and (
        args.std_levels < 2 or args.arms % args.std_levels or args.arms // args.std_levels < 2
    ):
        raise CLIError(
            f"with --learn-std, --arms ({args.arms}) must be a multiple of --std-levels "
            f"({args.std_levels} >= 2) with at least 2 means, e.g. --arms 100 --std-levels 5",
            "--std-levels",
        )
    _check_memory(args, agents)
    if args.scheduler and args.backend == "dask":
        check_scheduler(args.scheduler, "--scheduler")
    check_output_dir(args.out, "--out")
    return agents


#: Smallest and largest hyper-policy std accepted: below 1e-8 the composite rule of the exact
#: arm means (nodes mu +- 9 sigma) loses digits to rounding (payoff off by 1e-6 at 1e-14,
#: fails below about 1e-18); ``lqg-means`` takes sigma <= 10 for the same quadrature.
#: Above 1 the exact arm means get slow (16 s at sigma = 1, 82 s at 10, for 3 arms).
SIGMA_MIN, SIGMA_MAX = 1e-8, 1.0
#: Most worker processes (``--jobs``).
MAX_JOBS = 1024


def _check_memory(args: argparse.Namespace, agents: list[str]) -> None:
    """Refuse sizes that cannot fit, before any work: OPTIMIST keeps two K x T float64 tables
    (densities, growing by doubling: 4 K T floats at worst) and every finished run keeps a few
    T-vectors per agent (arms, payoffs, extras; 8 T floats is a margin)."""
    k, t, runs = args.arms, args.horizon, args.runs
    jobs = (os.cpu_count() or 1) if args.jobs == -1 else args.jobs
    workers = max(1, min(jobs, runs * len(agents)))
    per_worker = 8.0 * 8 * k * t if any(a.startswith("optimist") for a in agents) else 8.0 * 8 * k
    records = 8.0 * 8 * t * runs * len(agents)
    field = "--arms" if per_worker * workers > records else "--horizon"
    check_memory(
        per_worker * workers + records,
        field,
        f"--arms {k} x --horizon {t} x --runs {runs} ({len(agents)} agents, {workers} workers)",
    )


def _fmt(x: Any) -> str:
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def run(args: argparse.Namespace) -> int:
    """Run the experiment; exit status 0, or 1 when a validation fraction is below 1 - delta.

    Examples
    --------
    >>> import contextlib, io, json, tempfile
    >>> from mis_theory.cli import main
    >>> buf = io.StringIO()
    >>> with contextlib.redirect_stdout(buf):
    ...     status = main(["lqg", "--agents", "ucb1", "--arms", "5", "--horizon", "50",
    ...                    "--runs", "2", "--no-figures", "--quiet", "--json",
    ...                    "--out", tempfile.mkdtemp()])
    >>> status, sorted(json.loads(buf.getvalue())["agents"])
    (0, ['ucb1'])
    """
    agents = _check_args(args)
    workers = None
    if not args.no_figures:  # fork the figure workers before the experiment's heavy imports
        from mis_theory.cli._figure_workers import FigureWorkers
        from mis_theory.experiments._lqg_figures import LQGFigures, figure_names

        try:
            workers = FigureWorkers.start(
                LQGFigures(args.out, agents=len(agents), runs=args.runs), figure_names(agents)
            )
        except ValueError as exc:  # MIS_THEORY_FIGURE_WORKERS is not a count
            raise CLIError(str(exc)) from None
    try:
        return _run(args, agents, workers)
    finally:
        if workers is not None:
            workers.close()


def _run(args: argparse.Namespace, agents: list[str], workers: FigureWorkers | None) -> int:
    """The experiment and its outputs; ``workers`` (None with ``--no-figures``) draw the
    figures, started by :func:`run` before the experiment's imports."""
    from mis_theory.experiments import CheckpointMismatchError, run_experiment
    from mis_theory.experiments._lqg_figures import FigureJob, FigureProblem
    from mis_theory.experiments.lqg import LQGBandit, lqg_config
    from mis_theory.experiments.runner import build_problem

    options = factor_options(args)
    config = lqg_config(
        arms=args.arms,
        sigma=args.sigma,
        horizon=args.horizon,
        learn_std=args.learn_std,
        std_levels=args.std_levels,
        delta=args.delta,
        eps=args.eps,
        kappa=args.kappa,
        gp_noise_var=args.gp_noise_var,
        estimator=args.estimator,
        bonus_constant=options["bonus_constant"],
        f_norm=options["f_norm"],
        start_state=options["start_state"],
        ucb1_schedule=options["ucb1_schedule"],
        gpucb_model=options["gpucb_model"],
        threshold_delta=options["threshold_delta"],
    )
    figure_problem = None
    if workers is not None:
        problem = build_problem(config)  # cached: the experiment below reuses it
        if not isinstance(problem, LQGBandit):  # lqg_config's factory always builds one
            raise TypeError(f"lqg_config built a {type(problem).__name__}, not an LQGBandit")
        figure_problem = FigureProblem.from_problem(problem)
        workers.send_context(figure_problem.arms)  # arm_means.png is drawn meanwhile
    try:
        result = run_experiment(
            config,
            agents,
            runs=args.runs,
            seed=args.seed,
            out_dir=args.out,
            jobs=args.jobs,
            backend=args.backend,
            scheduler=args.scheduler,
            progress=False if args.quiet else None,
        )
    except CheckpointMismatchError as exc:
        raise CLIError(str(exc), "--out") from None
    except ConnectionError as exc:
        raise CLIError(str(exc), "--scheduler") from None
    figures: dict[str, str] = {}
    job = None
    if workers is not None and figure_problem is not None:
        job = FigureJob(result, figure_problem)
        workers.submit(job)  # the workers draw while paper_regret.csv is written
    paper = write_paper_measure(result, args.out)
    if workers is not None and job is not None:
        figures = workers.finish(job)
    summary = result.summary()
    validation = result.validation or {}
    opt = validation.get("optimist")
    opt2 = validation.get("optimist2")
    status = 0 if all(v is None or v.get("ok", True) for v in (opt, opt2)) else 1
    if args.json:
        emit_json(
            {
                "out": str(args.out),
                "resumed_runs": result.resumed,
                "preset": args.preset,
                "factors": options,
                "agents": {
                    a: {
                        "final_regret": s["final_regret"],
                        "final_regret_paper_measure": paper[a],
                        "wall_time_s": s["wall_time_s"],
                    }
                    for a, s in summary.items()
                },
                "validation": {
                    name: {k: v for k, v in block.items() if k != "runs"}
                    for name, block in (("optimist", opt), ("optimist2", opt2))
                    if block is not None
                },
                "figures": figures,
            }
        )
        return status
    out = sys.stdout
    print(
        f"LQG experiment: {args.runs} runs x {args.horizon} pulls, K = {args.arms}, "
        f"seed {args.seed} -> {args.out}",
        file=out,
    )
    print(f"preset {args.preset}: " + ", ".join(f"{k}={v}" for k, v in options.items()), file=out)
    print(
        f"{'agent':<10} {'exact regret':>13} {'95% CI':>20} {'paper measure':>14} "
        f"{'95% CI':>20} {'wall s':>8}",
        file=out,
    )
    for a, s in summary.items():
        fr, pm = s["final_regret"], paper[a]
        cells = []
        for block in (fr, pm):
            ci = block["ci95"]
            cells.append(f"[{ci[0]:.1f}, {ci[1]:.1f}]" if ci else "-")
        print(
            f"{a:<10} {fr['mean']:>13.2f} {cells[0]:>20} {pm['mean']:>14.2f} {cells[1]:>20} "
            f"{s['wall_time_s']:>8.1f}",
            file=out,
        )
    print(
        "exact regret: sum_t (mu* - mu(x_t)) from exact arm means; paper measure: "
        "sum_t (mu* - realised payoff_t) (seed Fig. 5.1); payoff units = the paper's",
        file=out,
    )
    for name, block, thm in (("OPTIMIST", opt, "4.4.1"), ("OPTIMIST2", opt2, "4.4.3")):
        if block is None:
            continue
        print(
            f"{name} validation: within Thm {thm} {_fmt(block['fraction_within_theorem'])} "
            f"(log10 bound {_fmt(block['log10_theorem_bound_minus_delta0'])}, vacuous: "
            f"{block['theorem_vacuous']}); within the data-dependent bound at every t "
            f"{_fmt(block['fraction_within_data_dependent'])}; required >= "
            f"{_fmt(block['required_fraction'])}" + ("" if block["ok"] else "  ** FLAGGED **"),
            file=out,
        )
    return status


def write_paper_measure(result: Any, out_dir: Any) -> dict[str, Any]:
    """``paper_regret.csv`` (mean and 95% CI per agent) and the final-value summaries."""
    from pathlib import Path

    from mis_theory.experiments import mean_ci_curve, summarize
    from mis_theory.experiments.checkpoint import atomic_write_text
    from mis_theory.experiments.lqg import paper_regret

    header: list[str] = ["t"]
    cols: list[np.ndarray] = []
    finals: dict[str, Any] = {}
    for agent in result.agents:
        curves = paper_regret(result, agent)
        finals[agent] = summarize(curves[:, -1])
        header += [f"{agent}_mean", f"{agent}_ci_lo", f"{agent}_ci_hi"]
        cols.extend(mean_ci_curve(curves))
    table = np.column_stack(cols)
    lines = [",".join(header)]
    lines += [",".join([str(t), *(repr(float(v)) for v in row)]) for t, row in enumerate(table)]
    atomic_write_text(Path(out_dir) / "paper_regret.csv", "\n".join(lines) + "\n")
    return finals
