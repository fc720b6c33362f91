"""``mis-theory adaptive``: the price of validity of the adaptive-sample OPTIMIST index.

Example::

    mis-theory adaptive --runs 30 --horizon 5000 --seed 0 --jobs 2 --out runs/adaptive

runs OPTIMIST (LQG, K = 100) and OPTIMIST2 (LQG mean and log-std, d = 2, kappa = 3) with the
seed's index and with the index proved for adaptive samples (:mod:`mis_theory.adaptive`), and
writes ``adaptive_comparison.md`` and ``adaptive_comparison.json`` to ``--out`` (see
:mod:`mis_theory.experiments.adaptive_compare`).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from mis_theory.cli.common import CLIError, check_output_dir, emit_json, integer

__all__ = ["register", "run"]


def register(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``adaptive`` sub-command.

    Examples
    --------
    >>> import argparse
    >>> sub = argparse.ArgumentParser(prog="mis-theory").add_subparsers()
    >>> register(sub).prog
    'mis-theory adaptive'
    """
    p: argparse.ArgumentParser = subparsers.add_parser(
        "adaptive",
        help="regret, time and bounds of the seed's OPTIMIST index vs the adaptive-sample one",
        description=(
            "Runs OPTIMIST (seed Sec. 5.2) and OPTIMIST2 (Sec. 5.2.2, d = 2, kappa = 3) with the "
            "seed's index (4.8)-(4.9) and with the index proved for adaptively collected "
            "samples (mis_theory.adaptive, Theorem M), and reports regret with 95%% CIs, time "
            "per run, and the fraction of runs within the seed's and the repaired regret "
            "bounds (and whether each bound is vacuous)."
        ),
    )
    p.add_argument("--runs", type=integer(minimum=1, maximum=10_000), default=30)
    p.add_argument("--horizon", type=integer(minimum=2, maximum=1_000_000), default=5000)
    p.add_argument("--seed", type=integer(minimum=0), default=0)
    p.add_argument("--jobs", type=integer(minimum=1, maximum=512), default=1)
    p.add_argument(
        "--tasks",
        default="optimist,optimist2",
        help="comma-separated subset of optimist,optimist2 (default both)",
    )
    p.add_argument("--out", required=True, help="output directory (checkpoints and results)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the JSON summary on stdout")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Run the comparison; returns the exit status.

    Examples
    --------
    >>> import tempfile
    >>> from mis_theory.cli import main
    >>> main(["adaptive", "--runs", "0", "--out", tempfile.mkdtemp()])
    2
    """
    from mis_theory.experiments.adaptive_compare import TASKS, compare_estimators

    tasks = tuple(t.strip() for t in str(args.tasks).split(",") if t.strip())
    bad = [t for t in tasks if t not in TASKS]
    if not tasks or bad:
        raise CLIError(
            f"must be a comma-separated subset of {','.join(TASKS)}, got {args.tasks!r}", "--tasks"
        )
    out = check_output_dir(args.out, "--out")
    result = compare_estimators(
        runs=args.runs,
        horizon=args.horizon,
        seed=args.seed,
        jobs=args.jobs,
        out_dir=out,
        tasks=tasks,
        progress=False if args.quiet else None,
    )
    if args.json:
        emit_json(result)
    else:
        sys.stdout.write((out / "adaptive_comparison.md").read_text())
    return 0
