"""An independent, fused numba kernel of one OPTIMIST run on the seed's LQG (the reference of
issue 12's command-line latency check).

    python benchmarks/reference_fused_optimist.py [--arms 100] [--horizon 5000] [--seed 0]
        [--json]

Written from the seed (Algorithm 4.1, eqs. (4.8)-(4.9) as corrected by the library's errata,
the harmonic-mean bound of Thm 5.1.1 and the schedule of Thm 4.4.1) and the LQG of Table 5.1,
*not* from the library's kernels: it recomputes the whole index of every arm at every step
(``O(K t)``, no branch and bound, no incremental tricks beyond the mixture sum), uses plain
densities instead of scaled ones, and has its own Gaussian Rényi divergence, schedule and LQG
episode. Only the experiment's seeding (:func:`mis_theory.experiments.seeding.run_streams`)
and, after the timing, the exact arm means for the regret are taken from the library.

Printed: the time to import numba, to compile the kernel (``cache=False``: a fresh JIT, as a
reference writer would have it), the kernel alone (a second, compiled call), the process
total, and whether the arms it plays equal those of the library's ``mis-theory lqg`` run
(``--compare-with DIR``: the ``--out`` directory of that run). The arms agree unless two
indices tie to within rounding (the sums are taken in another order).
"""

from __future__ import annotations

import argparse
import json
import math
import time

T_START = time.perf_counter()

import numpy as np  # noqa: E402

T_NUMPY = time.perf_counter()
import numba  # noqa: E402

T_NUMBA = time.perf_counter()

# the seed's LQG (Table 5.1): s' = s + a + noise, a = theta s, cost 0.9 s^2 + 0.9 a^2,
# gamma = 0.99, H = 20, noise std 0.1, states and actions clipped to [-4, 4], s0 ~ U[-4, 4]
GAMMA, H, NOISE, BOX, Q, R = 0.99, 20, 0.1, 4.0, 0.9, 0.9
COST_MAX = (Q + R) * BOX**2 * (1.0 - GAMMA**H) / (1.0 - GAMMA)  # largest discounted cost


@numba.njit(cache=False)
def _episode(theta, unit, noise):  # pragma: no cover - compiled
    s = -BOX + 2.0 * BOX * unit
    total, w = 0.0, 1.0
    for h in range(H):
        a = min(max(theta * s, -BOX), BOX)
        total += w * (Q * s * s + R * a * a)
        if h < H - 1:
            s = min(max(s + a + NOISE * noise[h], -BOX), BOX)
            w *= GAMMA
    return 1.0 - total / COST_MAX  # payoff in [0, 1]


@numba.njit(cache=False)
def optimist_run(mus, sigma, z, unit, noise, delta, f_inf, initial):  # pragma: no cover
    """Arms played by OPTIMIST (eps = 1, Renyi order 2) for ``len(z)`` steps."""
    k = mus.size
    horizon = z.size
    c_dev = math.sqrt(2.0) + 4.0 / 3.0
    # exact D_2(N(m_x, s^2) || N(m_j, s^2)) = (m_x - m_j)^2 / s^2 (equal variances)
    e_div = np.empty((k, k))
    for x in range(k):
        for j in range(k):
            e_div[x, j] = math.exp(-((mus[x] - mus[j]) ** 2) / sigma**2)
    dens = np.empty((k, horizon))  # p_x(z_s)
    phi = np.zeros(horizon)  # sum_{j < t} p_{x_j}(z_s)
    f = np.empty(horizon)
    counts = np.zeros(k)
    arms = np.empty(horizon, dtype=np.int64)
    norm = 1.0 / (sigma * math.sqrt(2.0 * math.pi))
    for t in range(horizon):
        if t == 0:
            arm = initial
        else:
            log_inv_delta = math.log(math.pi**2 * t * t * k / (3.0 * delta))  # Thm 4.4.1
            best, arm = -np.inf, -1
            for x in range(k):
                s_x = 0.0
                for j in range(k):
                    s_x += counts[j] * e_div[x, j]
                d = max(t / s_x, 1.0)  # harmonic-mean bound on d_2(p_x || Phi_t), >= 1
                m = math.sqrt(t * d / log_inv_delta)  # threshold M_t, eps = 1
                est = 0.0
                for s in range(t):
                    est += min(t * dens[x, s] / phi[s], m) * f[s]
                index = est / t + f_inf * c_dev * math.sqrt(d * log_inv_delta / t)
                if index > best:
                    best, arm = index, x
        theta = mus[arm] + sigma * z[t]
        f[t] = _episode(theta, unit[t], noise[t])
        for x in range(k):
            dens[x, t] = norm * math.exp(-0.5 * ((theta - mus[x]) / sigma) ** 2)
        for s in range(t):
            phi[s] += dens[arm, s]
        counts[arm] += 1.0
        acc = 0.0
        for x in range(k):
            acc += counts[x] * dens[x, t]
        phi[t] = acc
        arms[t] = arm
    return arms


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arms", type=int, default=100)
    ap.add_argument("--horizon", type=int, default=5000)
    ap.add_argument("--sigma", type=float, default=0.15)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--compare-with", default=None, help="the --out directory of mis-theory lqg")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    from mis_theory.experiments.seeding import run_streams

    agent_rng, env_rng = run_streams(args.seed, "optimist", 0)
    horizon = args.horizon
    z = agent_rng.standard_normal(horizon)
    unit = np.empty(horizon)
    noise = np.empty((horizon, H - 1))
    for e in range(horizon):  # per episode: the start state, then H - 1 noises
        unit[e] = env_rng.random()
        noise[e] = env_rng.standard_normal(H - 1)
    mus = np.linspace(-1.0, 1.0, args.arms)
    call = (mus, args.sigma, z, unit, noise, 0.2, 1.0, args.arms // 2)
    t0 = time.perf_counter()
    arms = optimist_run(*call)  # compile + run
    t1 = time.perf_counter()
    arms2 = optimist_run(*call)  # the kernel alone
    t2 = time.perf_counter()
    assert np.array_equal(arms, arms2)
    out = {
        "import_numpy_s": T_NUMPY - T_START,
        "import_numba_s": T_NUMBA - T_NUMPY,
        "first_call_s (compile + run)": t1 - t0,
        "kernel_alone_s": t2 - t1,
        "fresh_process_s (imports + compile + run)": t1 - T_START,
    }
    from mis_theory.experiments.lqg import lqg_config
    from mis_theory.experiments.runner import build_problem

    pb = build_problem(lqg_config(arms=args.arms, sigma=args.sigma, horizon=horizon))
    out["final_exact_regret"] = float(np.sum(pb.best_mean - pb.arm_means[arms]))
    if args.compare_with:
        import csv
        from pathlib import Path

        with open(Path(args.compare_with) / "regret.csv") as fh:
            rows = list(csv.DictReader(fh))
        lib = float(rows[-1]["optimist_mean"])
        out["library_final_exact_regret"] = lib
        out["same_regret"] = math.isclose(lib, out["final_exact_regret"], rel_tol=1e-9)
    if args.json:
        print(json.dumps(out))
    else:
        for key, value in out.items():
            print(f"{key:<45} {value}")


if __name__ == "__main__":
    main()
