"""Benchmark: pairwise Rényi matrix for K = J = 2000 diagonal Gaussians in d = 4.

Target (issue 2): under one second on the 2-core reference machine. The reference is a
plain Python double loop over ``renyi_divergence`` on a 100 x 100 sub-block, scaled up.
Prints one JSON line per case.

    python benchmarks/bench_renyi.py
"""

from __future__ import annotations

import json
import time

import numpy as np

from mis_theory import GaussianBatch, renyi_divergence, renyi_divergence_matrix


def _best_of(fn, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    rng = np.random.default_rng(0)
    K = J = 2000
    d = 4
    targets = GaussianBatch(rng.normal(size=(K, d)), rng.uniform(0.5, 1.5, size=(K, d)))
    behaviours = GaussianBatch(rng.normal(size=(J, d)), rng.uniform(0.5, 1.5, size=(J, d)))
    shared_t = GaussianBatch(rng.normal(size=(K, d)), np.full(d, 0.15**2))
    shared_b = GaussianBatch(rng.normal(size=(J, d)), np.full(d, 0.15**2))
    sub = 100

    def loop() -> None:
        for k in range(sub):
            pk = targets[k]
            for j in range(sub):
                renyi_divergence(pk, behaviours[j], 2.0)

    t_loop = _best_of(loop, 1) * (K * J) / (sub * sub)
    for name, (bt, bb) in {
        "renyi_matrix_diag_2000x2000_d4": (targets, behaviours),
        "renyi_matrix_shared_cov_2000x2000_d4": (shared_t, shared_b),
    }.items():
        seconds = _best_of(lambda bt=bt, bb=bb: renyi_divergence_matrix(bt, bb, 2.0))
        print(
            json.dumps(
                {
                    "case": name,
                    "seconds": round(seconds, 4),
                    "pairs_per_second": round(K * J / seconds),
                    "target_seconds": 1.0,
                    "reference": "python loop over renyi_divergence (extrapolated)",
                    "reference_seconds": round(t_loop, 2),
                    "speedup": round(t_loop / seconds, 1),
                }
            )
        )


if __name__ == "__main__":
    main()
