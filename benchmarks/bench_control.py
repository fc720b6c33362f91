"""Wall time of the full Continuous Mountain Car comparison of seed Sec. 5.3 (issue 6, item 4).

Usage::

    python benchmarks/bench_control.py [--quick] [--jobs J] [--seed S]

Runs ``mis-theory mountain-car`` with the seed's settings (OPTIMIST2, PGPE with the
learning-rate search over the seed's six rates, PB-POIS; T = 5000 episodes, 5 runs,
kappa = 3, delta = 0.2, std diag(0.15, 3), box [-1, 1] x [0, 20]) into a temporary
directory, with ``--jobs`` loky workers (default 2, the machine's cores), and prints one JSON
line::

    {"case", "seconds", "budget_seconds", "ratio_to_budget", "reference_seconds",
     "speedup", "runs", "horizon", "average_return": {agent: mean}, "quick"}

* ``seconds``: wall clock of the whole command (learning-rate search, 15 runs, figures,
  outputs);
  numba kernels are compiled (or loaded from numba's cache) in a warm-up before the clock.
* ``budget_seconds``: 600 (the issue's 10-minute requirement on 2 cores).
* ``reference_seconds``: 4 h, the seed's time for OPTIMIST2 alone on this task (Remark
  5.3.2, 20 Xeon cores); ``speedup`` = reference / seconds (omitted with ``--quick``).

``--quick`` runs T = 500 and 2 runs (a smoke test of the same path, a few seconds).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time

import numpy as np

BUDGET_SECONDS = 600.0
REFERENCE_SECONDS = 4 * 3600.0


def _warm_up() -> None:
    from mis_theory.agents.optimist import Optimist2
    from mis_theory.tasks.mountain_car import MountainCarContinuous

    task = MountainCarContinuous()
    rng = np.random.default_rng(0)
    task.simulate(np.zeros((2, 2)), rng)
    agent = Optimist2([-1.0, 0.0], [1.0, 20.0], f_inf=1.0, kappa=3, fixed_std=[0.15, 3.0],
                      horizon=20, rng=rng)  # fmt: skip
    for _ in range(10):
        arm = agent.select()
        theta = agent.sample_theta(arm, rng)
        agent.update(arm, theta, task.sample_payoff(theta, rng))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="T = 500, 2 runs")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    horizon, runs = (500, 2) if args.quick else (5000, 5)
    _warm_up()
    from mis_theory.cli import main as cli_main

    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            status = cli_main([
                "mountain-car", "--horizon", str(horizon), "--runs", str(runs), "--seed",
                str(args.seed), "--jobs", str(args.jobs), "--out", out, "--quiet",
            ])  # fmt: skip
        seconds = time.perf_counter() - start
        with open(f"{out}/control.json") as fh:
            report = json.load(fh)
    line = {
        "case": f"mountain_car_optimist2_pgpe_pbpois_T{horizon}_runs{runs}",
        "seconds": seconds,
        "budget_seconds": BUDGET_SECONDS,
        "ratio_to_budget": seconds / BUDGET_SECONDS,
        "reference_seconds": None if args.quick else REFERENCE_SECONDS,
        "speedup": None if args.quick else REFERENCE_SECONDS / seconds,
        "runs": runs,
        "horizon": horizon,
        "jobs": args.jobs,
        "average_return": {a: v["average_return"]["mean"] for a, v in report["agents"].items()},
        "quick": bool(args.quick),
        "status": status,
    }
    print(json.dumps(line))
    return 0 if status == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
