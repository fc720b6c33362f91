"""Seeded repeated experiments: runner, checkpoints, backends, validation (seed Section 5.2).

See :func:`run_experiment` for the entry point and :mod:`.seeding` for how random streams are
assigned (results do not depend on the number of workers or on the backend).
"""

from __future__ import annotations

from mis_theory.experiments.checkpoint import CheckpointMismatchError, RunRecord
from mis_theory.experiments.runner import (
    ExperimentConfig,
    ExperimentResult,
    PlayResult,
    Problem,
    cumulative_regret,
    execute_run,
    results_dict,
    run_experiment,
    write_results,
)
from mis_theory.experiments.seeding import run_streams
from mis_theory.experiments.stats import loglog_slope, mean_ci_curve, summarize

__all__ = [
    "CheckpointMismatchError",
    "ExperimentConfig",
    "ExperimentResult",
    "PlayResult",
    "Problem",
    "RunRecord",
    "cumulative_regret",
    "execute_run",
    "loglog_slope",
    "mean_ci_curve",
    "results_dict",
    "run_experiment",
    "run_streams",
    "summarize",
    "write_results",
]
