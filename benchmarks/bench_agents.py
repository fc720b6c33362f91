"""Speed of the agents on the seed's LQG workloads (issue 4, items 2-3).

Usage::

    python benchmarks/bench_agents.py [--quick] [--cold] [--case NAME] [--seed S]

Prints one JSON line per case::

    {"case", "seconds", "index_terms_per_second", "peak_memory_mb", "reference_seconds",
     "speedup", ...}

* ``seconds``: wall-clock of one full run (agent + LQG episode simulation), numba compilation
  excluded (the kernels are compiled, or loaded from numba's cache, in a warm-up before the
  clock starts; that time is reported separately as ``compile_seconds``).
* ``index_terms_per_second``: OPTIMIST/OPTIMIST2: (arm, sample) terms of the truncated
  balance-heuristic sums, ``sum_t K_t * t``; UCB1: ``sum_t K``; GP-UCB: posterior-covariance
  entries updated, ``sum_t K^2``.
* ``peak_memory_mb``: peak resident set size of the process running the case (each case
  runs in its own subprocess; the interpreter with numpy/scipy/numba is about 100-150 MB).
* ``reference_seconds``: the original public code's time quoted in the issue (5.6 h OPTIMIST,
  22 h GP-UCB, 4 h OPTIMIST2 d = 2, 39 h OPTIMIST2 d = 4); ``speedup`` = reference / seconds.
  With ``--quick`` the d = 4 case runs T = 1500 instead of 5000 and reports no speedup
  (``"quick": true``); the other cases are unchanged.

Workloads: the seed's 1-D LQG (Table 5.1, :meth:`mis_theory.tasks.lqg.LQG.seed_1d`), 100 arms
with means uniformly on [-1, 1] and std 0.15 (seed Sec. 5.2.1), T = 5000, delta = 0.2.
OPTIMIST2 d = 2: (mean, log-std) box [-1, 1] x [log 0.15, log 0.2] (std ratio 1.33 <
sqrt(2)), kappa = 3.  OPTIMIST2 d = 4: a 2-state, 1-action clipped LQG (A = I, B = (1, 0.5)^T,
Q = 0.9 I, R = 0.9, same gamma, H, noise and boxes), gains in [-1, 0.5]^2 and log-stds in
[log 0.15, log 0.2]^2, kappa = 4 (tau = 9, 6561 grid points at the end).

Measured (2-core Intel Xeon VM shared with other jobs, numba 0.68, seed 0; serial kernels;
"load" = 1-minute load average):

* OPTIMIST K = 100: 0.25-0.36 s (before: 2.0-2.8 s at load 6-11; 0.70-1.21 s at load 3-4);
  with 4 extra busy processes 0.58-0.74 s (before: 2.0-2.2 s); target 3 s.
* OPTIMIST2 d = 2, kappa = 3: 0.61-0.69 s at load 1, 1.73 s with 4 busy processes (before
  3.1-3.7 s at load 3-4, 9.6-11.8 s at load 6-11); target 30 s.
* OPTIMIST2 d = 4, kappa = 4: 8.2-8.3 s at load 1, 22.7 s with 4 busy processes (before
  44.6 s at load 4, 123-185 s at load 6-11); target 10 min.  About 4 s of it is the 2-state
  LQG episode simulation.
* GP-UCB 0.22 s, UCB1 0.10-0.14 s (unchanged; before 0.43-0.68 s and 0.18-0.34 s at load
  6-11); targets 10 s and 1 s.

(before = the agents before the branch-and-bound commits; OPTIMIST2 d = 4 was 123-185 s at
load 6-11).  Peak RSS: OPTIMIST 212 MB, OPTIMIST2 d = 2 246 MB, d = 4 636 MB.  Cold numba
compilation of all kernels about 8.5 s, cache load 0.2-0.3 s; ``--quick`` d = 4 (T = 1500)
about 2.5 s (dominated by the 2-state LQG simulation).

Where the time goes (OPTIMIST, phases timed with ``time.perf_counter`` around each call of
the ``run_agent`` loop, load 3): select 0.11-0.17 s, update 0.06-0.10 s, LQG episode
simulation 0.04-0.07 s, sampling 0.015 s.  The truncated balance-heuristic sums are
bandwidth bound, not compute bound: the density matrix (4 MB at T = 5000) exceeds the 2 MB
L2, and the full sample-major kernel ran at 2.7-4 G terms/s (22-32 GB/s) whatever the
unrolling.  What made it faster is reading fewer terms: ``select()`` evaluates only the arms
whose exact upper bound on the index reaches the best exact index (about 20 % of the arm
sums for OPTIMIST, 7-10 % for OPTIMIST2; see
:func:`mis_theory.agents._kernels.optimist_select_lazy`), so ``index_terms_per_second``
(nominal ``sum_t K_t t`` over the wall clock) now exceeds the memory bandwidth.
``parallel=True`` (``prange``) is not used: on this loaded 2-core machine one parallel call
of the full index took 3-8 ms against 0.014-0.2 ms serial (threads wait for a free core).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

import numpy as np

REFERENCE_SECONDS = {
    "optimist_lqg_K100_T5000": 5.6 * 3600,
    "gpucb_lqg_K100_T5000": 22 * 3600,
    "ucb1_lqg_K100_T5000": None,
    "optimist2_lqg_d2_kappa3_T5000": 4 * 3600,
    "optimist2_lqg_d4_kappa4_T5000": 39 * 3600,
}
CASES = list(REFERENCE_SECONDS)


def _warm_up() -> float:
    """Compile (or load from cache) the numba kernels; return the seconds it took."""
    from mis_theory.agents._kernels import (
        diag_gaussian_row,
        index_terms,
        masked_weights_factor,
        optimist_add_sample,
        optimist_select_lazy,
        tbh_index_arms,
        tbh_index_arms_parallel,
    )

    t0 = time.perf_counter()
    phi = np.ones(4)
    f = np.ones(4)
    log_s = np.zeros(3)
    # OPTIMIST (arm-major layout, branch-and-bound selection)
    dens_t = np.ones((3, 4))
    inv = np.empty(4)
    m, bonus = index_terms(log_s, 4, 2.0, 1.0, 1.0)
    masked_weights_factor(phi, f, 4, inv)
    tbh_index_arms(dens_t, inv, f, m, 4)
    tbh_index_arms_parallel(dens_t, inv, f, m, 4)
    optimist_select_lazy(dens_t, inv, f, m, bonus, np.full(3, np.inf), np.zeros(3), 0, 4, 1e-9)
    diag_gaussian_row(np.zeros((3, 1)), np.ones((3, 1)), np.zeros(3), np.zeros(1), np.empty(3))
    s = np.zeros(3)
    optimist_add_sample(dens_t, phi, f, phi.copy(), s, s.copy(), s, s, 0, 0, 0.5, inv, 700.0)
    return time.perf_counter() - t0


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_case(name: str, quick: bool, seed: int) -> dict:
    from mis_theory.agents import GPUCB, UCB1, Optimist, Optimist2, run_agent
    from mis_theory.agents.optimist import diagonal_batch
    from mis_theory.bounds import tau_schedule
    from mis_theory.tasks.lqg import LQG

    compile_s = _warm_up()
    rng = np.random.default_rng(seed)
    T = 5000
    extra: dict = {}
    if name.startswith("optimist2"):
        if "d2" in name:
            task = LQG.seed_1d()
            lo = np.array([-1.0, math.log(0.15)])
            hi = np.array([1.0, math.log(0.2)])
            kappa = 3
        else:
            task = LQG(
                np.eye(2),
                np.array([[1.0], [0.5]]),
                0.9 * np.eye(2),
                0.9,
                gamma=0.99,
                horizon=20,
                noise_std=0.1,
            )
            lo = np.array([-1.0, -1.0, math.log(0.15), math.log(0.15)])
            hi = np.array([0.5, 0.5, math.log(0.2), math.log(0.2)])
            kappa = 4
            if quick:
                T = 1500
                extra["quick"] = True
        agent = Optimist2(lo, hi, f_inf=task.payoff_bound, kappa=kappa, delta=0.2, horizon=T)
        d = lo.size
        terms = sum(int(tau_schedule(t, kappa)) ** d * t for t in range(1, T))
        extra.update(kappa=kappa, d=d, final_grid=int(tau_schedule(T - 1, kappa)) ** d)
    else:
        task = LQG.seed_1d()
        K = 100
        arms = diagonal_batch(np.linspace(-1.0, 1.0, K)[:, None], np.full((K, 1), 0.15**2))
        if name.startswith("optimist"):
            agent = Optimist(arms, f_inf=task.payoff_bound, delta=0.2, horizon=T)
            terms = K * T * (T - 1) // 2
        elif name.startswith("gpucb"):
            agent = GPUCB(arms, length_scale=1.0, noise_var=0.01, delta=0.2)
            terms = K * K * T
        else:
            agent = UCB1(arms)
            terms = K * T
        extra["K"] = K
    t0 = time.perf_counter()
    res = run_agent(agent, task.sample_payoff, T, rng)
    seconds = time.perf_counter() - t0
    ref = REFERENCE_SECONDS[name]
    if extra.get("quick"):
        ref_used = None
    else:
        ref_used = ref
    if isinstance(agent, Optimist2):
        extra.update(new_columns=agent.n_new_columns, reused_columns=agent.n_reused_columns)
    if extra.get("quick"):
        name = name.replace("T5000", f"T{T}_quick")
    return {
        "case": name,
        "T": T,
        "seconds": round(seconds, 3),
        "index_terms_per_second": float(f"{terms / seconds:.4g}"),
        "peak_memory_mb": round(_peak_mb(), 1),
        "reference_seconds": ref_used,
        "speedup": None if ref_used is None else float(f"{ref_used / seconds:.4g}"),
        "compile_seconds": round(compile_s, 3),
        "mean_payoff": round(float(res.payoffs.mean()), 4),
        **extra,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="d = 4 case with T = 1500")
    parser.add_argument("--case", choices=CASES, help="run one case in this process")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--cold",
        action="store_true",
        help="compile the numba kernels from scratch (empty NUMBA_CACHE_DIR per case), so "
        "compile_seconds is a cold compilation rather than a cache load",
    )
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(args.case, args.quick, args.seed)), flush=True)
        return 0
    status = 0
    for name in CASES:
        cmd = [sys.executable, os.path.abspath(__file__), "--case", name, "--seed", str(args.seed)]
        if args.quick:
            cmd.append("--quick")
        env = dict(os.environ)
        if args.cold:
            import tempfile

            env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="bench_agents_numba_")
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if proc.returncode:
            status = 1
            err = proc.stderr.strip().splitlines()[-1:] or [""]
            print(json.dumps({"case": name, "error": err[0]}), flush=True)
        else:
            print(proc.stdout.strip(), flush=True)
    return status


if __name__ == "__main__":
    raise SystemExit(main())
