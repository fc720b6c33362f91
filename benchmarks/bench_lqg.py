"""Benchmarks of :mod:`mis_theory.tasks.lqg`; one JSON line per case on stdout.

Run: ``python benchmarks/bench_lqg.py [--quick]``.

Cases
-----
* ``arm_means_100_cold``: exact means of the seed's 100 arms (mu in linspace(-1, 1, 100),
  sigma 0.15) from an empty cache (builds the piecewise Chebyshev interpolant of J);
  reference: the same quadrature over theta with J computed directly at every node (timed on
  a subset of arms and scaled), printed as ``speedup_vs_direct``.
* ``arm_means_100_warm``: the same call again (interpolant cached).
* ``expected_return_single``: one exact J(theta) by density propagation.
* ``mc_throughput_1d``: vectorized Monte Carlo, 10^6 episodes; reference: the scalar
  per-episode loop (``sample_return``), printed as ``speedup_vs_scalar``.
* ``sample_payoff_scalar``: per-episode cost of the agents' one-episode path.
* ``mc_throughput_2d``: the generic n-D path (two decoupled copies of the seed task).

Both wall-clock and process CPU times are printed: on a shared machine the CPU time is the
more stable figure.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from mis_theory.tasks import LQG
from mis_theory.tasks import lqg as lqg_module
from mis_theory.tasks._lqg_density import expected_return_1d


def _timed(fn: Callable[[], Any], repeat: int = 1) -> tuple[float, float, Any]:
    best_wall, best_cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best_wall, best_cpu, out


def _emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller Monte Carlo workloads")
    args = parser.parse_args()
    task = LQG.seed_1d()
    mus = np.linspace(-1.0, 1.0, 100)
    n_mc = 200_000 if args.quick else 1_000_000

    lqg_module._INTERPOLANTS.clear()
    wall, cpu, means = _timed(lambda: task.arm_means(mus, 0.15))
    interp = next(iter(lqg_module._INTERPOLANTS.values()))
    p = task._scalar_params()
    j_wall, j_cpu, _ = _timed(lambda: expected_return_1d(-0.6, p), repeat=5)
    nodes_per_arm = lqg_module._gaussian_rule(-0.6, 0.15, task.theta_breakpoints())[0].size
    direct_cpu = 100 * nodes_per_arm * j_cpu
    best = int(np.argmax(means.raw_return))
    _emit(
        case="arm_means_100_cold",
        seconds=wall,
        cpu_seconds=cpu,
        j_evaluations=interp.n_evaluations,
        error_bound_payoff=means.error_bound / task.cost_max,
        best_index=best,
        best_mu=float(mus[best]),
        best_payoff=float(means.payoff[best]),
        reference="direct quadrature, J at every node (estimated)",
        reference_cpu_seconds=direct_cpu,
        speedup_vs_direct=direct_cpu / cpu,
    )
    wall, cpu, _ = _timed(lambda: task.arm_means(mus, 0.15), repeat=3)
    _emit(case="arm_means_100_warm", seconds=wall, cpu_seconds=cpu)
    _emit(case="expected_return_single", theta=-0.6, seconds=j_wall, cpu_seconds=j_cpu)

    rng = np.random.default_rng(0)
    thetas = np.full(n_mc, -0.6)
    wall, cpu, _ = _timed(lambda: task.simulate(thetas, rng), repeat=2)
    n_scalar = 20_000
    s_wall, s_cpu, _ = _timed(
        lambda: [task.sample_return(-0.6, rng) for _ in range(n_scalar)], repeat=2
    )
    _emit(
        case="mc_throughput_1d",
        episodes=n_mc,
        seconds=wall,
        cpu_seconds=cpu,
        episodes_per_second=n_mc / wall,
        reference="scalar per-episode loop (sample_return)",
        reference_episodes_per_second=n_scalar / s_wall,
        speedup_vs_scalar=(n_mc / wall) / (n_scalar / s_wall),
    )
    p_wall, p_cpu, _ = _timed(
        lambda: [task.sample_payoff(np.array([-0.6]), rng) for _ in range(n_scalar)], repeat=2
    )
    _emit(
        case="sample_payoff_scalar",
        episodes=n_scalar,
        microseconds_per_episode=1e6 * p_wall / n_scalar,
        cpu_microseconds_per_episode=1e6 * p_cpu / n_scalar,
    )
    two = LQG(np.eye(2), np.eye(2), 0.9 * np.eye(2), 0.9 * np.eye(2), noise_std=0.1)
    th2 = np.tile(np.array([-0.6, 0.0, 0.0, -0.6]), (n_mc // 2, 1))
    wall, cpu, _ = _timed(lambda: two.simulate(th2, rng))
    _emit(
        case="mc_throughput_2d",
        episodes=th2.shape[0],
        seconds=wall,
        cpu_seconds=cpu,
        episodes_per_second=th2.shape[0] / wall,
    )


if __name__ == "__main__":
    main()
