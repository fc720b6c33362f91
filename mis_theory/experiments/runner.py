r"""Seeded repeated runs of bandit agents with checkpoints, progress and parallel backends.

The runner knows nothing about LQG: a *problem* (built inside each worker from a small,
JSON-able configuration) exposes the exact arm means and plays one run of one agent. Regret is
always computed here, from the **exact** arm means (never from realised returns, never against
a constant):

.. math::
    \mathrm{Regret}(t) = \sum_{s=0}^{t} \bigl(\mu^* - \mu(x_s)\bigr),
    \qquad \mu^* = \max_x \mu(x),

seed eqs. (4.10)-(4.11).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mis_theory.experiments.backends import BACKENDS, iter_records
from mis_theory.experiments.checkpoint import (
    RunRecord,
    atomic_write_text,
    load_record,
    prepare_checkpoint_dir,
    save_record,
)
from mis_theory.experiments.seeding import agent_key, run_streams
from mis_theory.experiments.stats import loglog_slope, mean_ci_curve, summarize

__all__ = [
    "build_problem",
    "ExperimentConfig",
    "ExperimentResult",
    "PlayResult",
    "Problem",
    "execute_run",
    "run_experiment",
    "write_results",
    "results_dict",
    "regret_csv",
    "cumulative_regret",
]


@dataclass(frozen=True)
class PlayResult:
    """What :meth:`Problem.play` returns for one run.

    Examples
    --------
    >>> pr = PlayResult(arms=np.array([0, 2]), payoffs=np.array([0.1, 0.7]))
    >>> pr.arms.tolist(), pr.mu is None
    ([0, 2], True)
    """

    arms: NDArray[np.int64]
    payoffs: NDArray[np.float64]
    extras: dict[str, NDArray[Any]] = field(default_factory=dict)
    mu: NDArray[np.float64] | None = None
    """Exact mean payoff of the hyper-policy played at each step; ``None`` means
    ``problem.arm_means[arms]`` (fixed discrete arm set). Agents whose arm set changes over
    time (OPTIMIST2's growing grid) must fill it in."""


@runtime_checkable
class Problem(Protocol):
    r"""A discrete-armed problem with known exact arm means.

    Attributes
    ----------
    arm_means : ndarray, shape (K,)
        Exact expected payoff of every arm (payoff units).
    best_mean : float
        :math:`\mu^* = \sup_x \mu(x)`; for a fixed discrete arm set ``max(arm_means)``.

    A problem may also define ``best_mean_for(agent) -> float`` when agents search different
    arm sets (OPTIMIST2 searches the continuous box, the others its K-point grid): each agent's
    regret is then measured against the optimum of its own arm set, as in the theorems; and
    ``played_means(agent, record) -> ndarray | None``, the exact means of the arms a record
    played when they are not indices into ``arm_means`` (evaluated in the parent process).

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> isinstance(build_problem(cfg), Problem)
    True
    """

    arm_means: NDArray[np.float64]
    best_mean: float

    def play(
        self,
        agent: str,
        horizon: int,
        *,
        agent_rng: np.random.Generator,
        env_rng: np.random.Generator,
    ) -> PlayResult:
        """Run agent ``agent`` for ``horizon`` iterations."""
        ...


def _qualname(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}:{getattr(obj, '__qualname__', repr(obj))}"


def _jsonable(obj: Any) -> Any:
    """Strict-JSON copy: numpy -> Python, tuples -> lists, non-finite floats -> "inf"/"-inf"/"nan".

    ``results.json`` must be valid JSON (no bare ``Infinity``), yet an infinite divergence or
    a vacuous bound is a legitimate value, so it is written as the string ``"inf"``.
    """
    if isinstance(obj, np.ndarray):
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        if np.isfinite(obj):
            return obj
        return "nan" if np.isnan(obj) else ("inf" if obj > 0 else "-inf")
    raise TypeError(f"value {obj!r} of type {type(obj).__name__} is not JSON-serialisable")


@dataclass(frozen=True)
class ExperimentConfig:
    """A picklable, hashable description of an experiment.

    Parameters
    ----------
    name : str
        Experiment name (for instance ``"lqg"``).
    params : mapping
        JSON-able parameters handed to ``problem_factory`` (arms, sigma, delta, ...).
    horizon : int
        Iterations per run (``T + 1`` pulls, ``t = 0, ..., T``).
    problem_factory : callable
        Module-level function ``params -> Problem`` (pickled by reference, so workers on a
        Dask cluster need ``mis_theory`` installed).

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> cfg.name, cfg.horizon, len(cfg.digest()) > 0
    ('lqg', 50, True)
    """

    name: str
    params: Mapping[str, Any]
    horizon: int
    problem_factory: Callable[[Mapping[str, Any]], Problem]

    def __post_init__(self) -> None:
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, (int, np.integer)):
            raise TypeError(f"horizon must be an integer >= 1, got {self.horizon!r}")
        if int(self.horizon) < 1:
            raise ValueError(f"horizon must be an integer >= 1, got {self.horizon!r}")
        object.__setattr__(self, "params", _jsonable(dict(self.params)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description (what ``results.json`` records under ``"config"``)."""
        from mis_theory import __version__

        return {
            "name": self.name,
            "mis_theory_version": __version__,
            "horizon": int(self.horizon),
            "params": dict(self.params),
            "problem_factory": _qualname(self.problem_factory),
        }

    def digest(self, seed: int | None = None) -> str:
        """SHA-256 of the canonical JSON of the configuration (and the seed, if given)."""
        payload = self.to_dict()
        if seed is not None:
            payload["seed"] = int(seed)
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


_PROBLEM_CACHE: dict[str, Problem] = {}


def build_problem(config: ExperimentConfig) -> Problem:
    """The problem of ``config``, built once per process and cached (it may hold divergence
    matrices and exact arm means).

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> problem = build_problem(cfg)
    >>> problem.n_arms, build_problem(cfg) is problem
    (5, True)
    """
    return _problem(config)


def _problem(config: ExperimentConfig) -> Problem:
    key = config.digest()
    problem = _PROBLEM_CACHE.get(key)
    if problem is None:
        problem = config.problem_factory(config.params)
        if len(_PROBLEM_CACHE) >= 4:
            _PROBLEM_CACHE.clear()
        _PROBLEM_CACHE[key] = problem
    return problem


def execute_run(config: ExperimentConfig, agent: str, run: int, seed: int) -> RunRecord:
    """Play one ``(agent, run)`` with its own random streams (see :mod:`.seeding`).

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> rec = execute_run(cfg, "ucb1", run=0, seed=0)
    >>> rec.agent, rec.arms.shape
    ('ucb1', (50,))
    """
    problem = _problem(config)
    agent_rng, env_rng = run_streams(seed, agent, run)
    start = time.perf_counter()
    result = problem.play(agent, int(config.horizon), agent_rng=agent_rng, env_rng=env_rng)
    wall = time.perf_counter() - start
    arms = np.asarray(result.arms, dtype=np.int64)
    if arms.shape != (config.horizon,):
        raise RuntimeError(
            f"problem.play({agent!r}) returned {arms.shape} arms, expected ({config.horizon},)"
        )
    # For a fixed arm set mu stays None: the parent computes mu = arm_means[arms] from its
    # own copy of the exact means, so the regret of every run is measured against one and the
    # same mu* (a worker that built its problem from a different library build, or on another
    # machine of a Dask cluster, could otherwise differ at the 1e-11 level, which was seen
    # once while the task module was being edited during a run).
    mu = None if result.mu is None else np.asarray(result.mu, dtype=np.float64)
    return RunRecord(
        agent=agent,
        run=int(run),
        arms=arms,
        mu=mu,
        payoffs=np.asarray(result.payoffs, dtype=np.float64),
        wall_time_s=float(wall),
        extras={k: np.asarray(v) for k, v in result.extras.items()},
    )


def cumulative_regret(mu: NDArray[np.float64], best_mean: float) -> NDArray[np.float64]:
    r"""Cumulative regret from exact means, seed eq. (4.10):
    :math:`R(t) = \sum_{s=0}^{t} (\mu^* - \mu(x_s))`.

    Parameters
    ----------
    mu : ndarray, shape (T,)
        Exact mean payoff :math:`\mu(x_s)` of the arm played at each step.
    best_mean : float
        :math:`\mu^*`.

    Examples
    --------
    >>> cumulative_regret(np.array([0.5, 0.9, 1.0]), best_mean=1.0).round(6).tolist()
    [0.5, 0.6, 0.6]
    """
    gaps = float(best_mean) - np.asarray(mu, dtype=np.float64)
    if gaps.size and gaps.min() < -1e-12 * max(1.0, abs(best_mean)):
        raise ValueError(
            f"an arm mean exceeds best_mean={best_mean!r} by {-gaps.min():.3g}; best_mean must "
            "be the supremum of the exact arm means"
        )
    return np.cumsum(np.maximum(gaps, 0.0))


@dataclass
class ExperimentResult:
    """All runs of an experiment, with regret computed from the exact arm means.

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=2, seed=0, progress=False)
    >>> res.runs, res.agents, bool(np.all(np.diff(res.regret("ucb1"), axis=1) >= 0))
    (2, ['ucb1'], True)
    """

    config: ExperimentConfig
    seed: int
    runs: int
    agents: list[str]
    arm_means: NDArray[np.float64]
    best_mean: float
    records: dict[str, list[RunRecord]]
    resumed: int = 0
    validation: dict[str, Any] | None = None
    best_means: dict[str, float] = field(default_factory=dict)
    wall_time_elapsed_s: float = 0.0
    """Wall-clock seconds of this call's runs (resumed runs excluded)."""
    played_means: dict[tuple[str, int], NDArray[np.float64]] = field(default_factory=dict)

    def best_mean_of(self, agent: str) -> float:
        r""":math:`\mu^*` of the arm set searched by ``agent`` (default :attr:`best_mean`)."""
        return float(self.best_means.get(agent, self.best_mean))

    def regret(self, agent: str) -> NDArray[np.float64]:
        """Cumulative regret curves of ``agent``, shape (runs, horizon)."""
        return np.stack(
            [cumulative_regret(self.mu(r), self.best_mean_of(agent)) for r in self.records[agent]]
        )

    def mu(self, record: RunRecord) -> NDArray[np.float64]:
        """Exact mean payoff of the arm played at each step of ``record``."""
        cached = self.played_means.get((record.agent, record.run))
        if cached is not None:
            return cached
        if record.mu is not None:
            return np.asarray(record.mu, dtype=np.float64)
        return self.arm_means[record.arms]

    def arms(self, agent: str) -> NDArray[np.int64]:
        """Arms pulled by ``agent``, shape (runs, horizon)."""
        return np.stack([r.arms for r in self.records[agent]])

    def summary(self) -> dict[str, Any]:
        """Per-agent final-regret statistics, wall times and growth slopes."""
        out: dict[str, Any] = {}
        for agent in self.agents:
            curves = self.regret(agent)
            finals = curves[:, -1]
            walls = np.array([r.wall_time_s for r in self.records[agent]])
            mean_curve = curves.mean(axis=0)
            slopes = [loglog_slope(c) for c in curves]
            out[agent] = {
                "final_regret": summarize(finals),
                "runs": [float(v) for v in finals],
                "wall_time_s": float(walls.sum()),
                "wall_time_per_run_s": summarize(walls),
                "loglog_slope_mean_curve": loglog_slope(mean_curve),
                "loglog_slope_runs": slopes,
            }
        return out


class _NoBar:
    """The stand-in for a disabled progress bar (``import tqdm`` costs ~50 ms)."""

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(show: bool, total: int, initial: int, desc: str) -> Any:
    """A tqdm bar on stderr when ``show``, else a no-op object (tqdm is then not imported)."""
    if not show:
        return _NoBar()
    from tqdm import tqdm  # plain text bar: no ipywidgets needed in notebooks

    return tqdm(total=total, initial=initial, desc=desc, unit="run", file=sys.stderr)


def run_experiment(
    config: ExperimentConfig,
    agents: Sequence[str],
    runs: int,
    seed: int,
    out_dir: str | os.PathLike[str] | None = None,
    jobs: int = 1,
    backend: str = "loky",
    *,
    scheduler: Any = None,
    progress: bool | None = None,
    validate: bool = True,
) -> ExperimentResult:
    """Run every agent ``runs`` times and return (and optionally write) the results.

    Parameters
    ----------
    config : ExperimentConfig
        The problem and the horizon.
    agents : sequence of str
        Agent names understood by the problem's ``play``.
    runs : int
        Independent runs per agent. Run ``r`` of every agent uses the same environment noise
        stream (common random numbers; see :mod:`mis_theory.experiments.seeding`).
    seed : int
        Master seed. Results depend only on ``(config, seed, agent, run)``: they are identical
        for any ``jobs``, any backend and any execution order.
    out_dir : path, optional
        When given, every finished run is checkpointed atomically to
        ``out_dir/checkpoints/<agent>-<run>.npz`` as soon as it completes, existing checkpoints
        of the same configuration are reused (resume), and ``results.json`` and ``regret.csv``
        are written at the end.
    jobs : int
        Worker processes for the ``"loky"`` backend.
    backend : {"loky", "dask", "serial"}
    scheduler : str or dask Client, optional
        Dask scheduler address (``backend="dask"``).
    progress : bool, optional
        Show a tqdm bar on stderr; default: only when stderr is a terminal.
    validate : bool
        Call ``problem.validate(result)`` (when the problem has it) and store its report.

    Raises
    ------
    CheckpointMismatchError
        If ``out_dir`` holds checkpoints of another configuration or seed.

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1", "optimist"], runs=2, seed=0, progress=False)
    >>> res.regret("ucb1").shape, sorted(res.summary())
    ((2, 50), ['optimist', 'ucb1'])
    """
    if not isinstance(config, ExperimentConfig):
        raise TypeError(f"config must be an ExperimentConfig, got {type(config).__name__}")
    agents = list(agents)
    if not agents:
        raise ValueError("agents must name at least one agent, got an empty list")
    if len(set(agents)) != len(agents):
        raise ValueError(f"agents must be distinct, got {agents}")
    keys = [agent_key(a) for a in agents]
    if len(set(keys)) != len(keys):
        raise ValueError(f"agent names {agents} collide on their CRC-32 stream key; rename one")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be an integer >= 1, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs == 0 or jobs < -1:
        raise ValueError(f"jobs must be a positive integer or -1 (all cores), got {jobs!r}")
    runs, seed = int(runs), int(seed)

    chash = config.digest(seed)
    done: dict[tuple[str, int], RunRecord] = {}
    if out_dir is not None:  # refuse a mismatched directory before any expensive work
        prepare_checkpoint_dir(out_dir, chash, {**config.to_dict(), "seed": seed})
        for agent in agents:
            for run in range(runs):
                rec = load_record(out_dir, agent, run, chash)
                if rec is not None:
                    done[(agent, run)] = rec
    resumed = len(done)
    started = time.perf_counter()
    # Interleave agents within a run so that slow agents start early on every worker.
    pending = [(a, r) for r in range(runs) for a in agents if (a, r) not in done]

    if progress is None:
        progress = sys.stderr.isatty()
    bar = _progress_bar(bool(progress), runs * len(agents), resumed, config.name)
    try:
        for rec in iter_records(
            config, pending, seed, backend=backend, jobs=jobs, scheduler=scheduler
        ):
            if out_dir is not None:
                save_record(out_dir, rec, chash)
            done[(rec.agent, rec.run)] = rec
            bar.update(1)
    finally:
        bar.close()
    elapsed = time.perf_counter() - started

    problem = _problem(config)
    result = ExperimentResult(
        config=config,
        seed=seed,
        runs=runs,
        agents=agents,
        arm_means=np.asarray(problem.arm_means, dtype=np.float64),
        best_mean=float(problem.best_mean),
        records={a: [done[(a, r)] for r in range(runs)] for a in agents},
        resumed=resumed,
        wall_time_elapsed_s=elapsed,
        best_means={
            a: float(problem.best_mean_for(a)) for a in agents if hasattr(problem, "best_mean_for")
        },
    )
    if hasattr(problem, "played_means"):
        # exact means of time-varying arms, computed here in the parent so that mu(x_t) and
        # mu* come from one and the same numerical evaluation
        for agent in agents:
            for rec in result.records[agent]:
                mu = problem.played_means(agent, rec)
                if mu is not None:
                    result.played_means[(agent, rec.run)] = np.asarray(mu, dtype=np.float64)
    validation: dict[str, Any] | None = None
    if validate and hasattr(problem, "validate"):
        validation = problem.validate(result)
    result.validation = validation
    if out_dir is not None:
        write_results(result, out_dir, validation=validation)
    return result


def results_dict(result: ExperimentResult, validation: Mapping[str, Any] | None = None) -> dict:
    """The content of ``results.json``.

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> sorted(results_dict(res))[:3]
    ['agents', 'arm_means', 'best_arm']
    """
    return _jsonable(
        {
            "config": {**result.config.to_dict(), "seed": result.seed, "runs": result.runs},
            "wall_time_elapsed_s": result.wall_time_elapsed_s,
            "agents": result.summary(),
            "arm_means": result.arm_means,
            "best_arm": int(np.argmax(result.arm_means)),
            "best_mean": result.best_mean,
            "best_mean_per_agent": {a: result.best_mean_of(a) for a in result.agents},
            "regret_definition": "sum_{s=0}^{t} (max_x mu(x) - mu(x_s)) from exact arm means",
            "validation": dict(validation) if validation is not None else {},
        }
    )


def regret_csv(result: ExperimentResult) -> str:
    """``regret.csv``: ``t`` then ``<agent>_mean, <agent>_ci_lo, <agent>_ci_hi`` per agent.

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> regret_csv(res).splitlines()[0]
    't,ucb1_mean,ucb1_ci_lo,ucb1_ci_hi'
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    header = ["t"]
    cols: list[Any] = []
    for agent in result.agents:
        header += [f"{agent}_mean", f"{agent}_ci_lo", f"{agent}_ci_hi"]
        cols.extend(mean_ci_curve(result.regret(agent)))
    writer.writerow(header)
    table = np.column_stack(cols)
    for t, row in enumerate(table):
        writer.writerow([t, *(repr(float(v)) for v in row)])
    return buf.getvalue()


def write_results(
    result: ExperimentResult,
    out_dir: str | os.PathLike[str],
    validation: Mapping[str, Any] | None = None,
) -> dict[str, Path]:
    """Write ``results.json`` and ``regret.csv`` atomically; return their paths.

    Examples
    --------
    >>> from mis_theory.experiments.lqg import lqg_config
    >>> cfg = lqg_config(arms=5, sigma=0.15, horizon=50)
    >>> import tempfile
    >>> res = run_experiment(cfg, ["ucb1"], runs=1, seed=0, progress=False)
    >>> sorted(write_results(res, tempfile.mkdtemp()))
    ['regret_csv', 'results']
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"results": out / "results.json", "regret_csv": out / "regret.csv"}
    atomic_write_text(
        paths["results"], json.dumps(results_dict(result, validation), indent=2, allow_nan=False)
    )
    atomic_write_text(paths["regret_csv"], regret_csv(result))
    return paths
