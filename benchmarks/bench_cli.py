"""Command-line latency: import, ``--help`` and one end-to-end ``mis-theory lqg`` run.

    python benchmarks/bench_cli.py [--repeat 5] [--serial-figures] [--no-reference] [--json]

Each command runs as a fresh process, ``--repeat`` times after one warm-up (so the OS file
cache, numba's on-disk compile cache and the on-disk arm-means cache are warm, as for a user's
second command; the bytecode cache too: ``PYTHONDONTWRITEBYTECODE`` is dropped for the
measured processes); the table gives the best and the median wall time and the CPU time (user +
sys) of the best run. Targets (issue 12, on this project's 2-core machine): ``import
mis_theory`` <= 0.3 s, ``mis-theory --help`` <= 0.5 s, one OPTIMIST LQG run with K = 100,
T = 5000, figures included, <= 1.5 s end to end.

The reference printed with the LQG row is the same run inside a warm process
(``run_experiment`` of the same configuration, no figures, best of ``--repeat``): the
difference is the command line's own overhead (interpreter start, imports, problem set-up from
the caches, checkpoint and result files, and whatever of the five PNG figures is not hidden
behind the run). On Linux the command draws the figures in two forked worker processes that
import matplotlib while the run computes (:mod:`mis_theory.cli._figure_workers`), so only
about half of the drawing is left after the run; ``--serial-figures`` adds the same command
with ``MIS_THEORY_FIGURE_WORKERS=0`` (every figure drawn in the main process after the run)
for comparison.

The second reference is issue 12's check: an independent fused numba kernel of the same
OPTIMIST run (``benchmarks/reference_fused_optimist.py``: the whole index of every arm at every
step, its own divergence, schedule and episode), timed in a fresh process (numba import, JIT,
run) and alone (a second, compiled call); it must play the same arms as the command line
(checked through the final regret), and the command line, figures included, must not be slower
than the kernel alone.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
MIS_THEORY = str(BIN / "mis-theory") if (BIN / "mis-theory").exists() else None

LQG_ARGS = ["lqg", "--agents", "optimist", "--runs", "1", "--horizon", "5000", "--quiet"]


def _cli(*args: str) -> list[str]:
    if MIS_THEORY:
        return [MIS_THEORY, *args]
    return [sys.executable, "-m", "mis_theory.cli", *args]


# Warm caches include Python's bytecode cache: a user's interpreter writes __pycache__, so the
# warm-up run must be allowed to (this development environment sets PYTHONDONTWRITEBYTECODE,
# which makes every process recompile every module of mis_theory from source).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _time(
    cmd: list[str], repeat: int, fresh_dir: bool = False, env: dict[str, str] | None = None
) -> dict[str, float]:
    walls, cpus = [], []
    for i in range(repeat + 1):  # the first run warms the caches and is not counted
        extra = []
        if fresh_dir:
            extra = ["--out", tempfile.mkdtemp(prefix="bench-cli-")]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd + extra, check=True, stdout=subprocess.DEVNULL, cwd=ROOT, env=env or ENV)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if i:
            walls.append(wall)
            cpus.append(cpu)
    best = min(range(len(walls)), key=walls.__getitem__)
    return {"best_s": walls[best], "median_s": statistics.median(walls), "cpu_s": cpus[best]}


def _in_process_run(repeat: int) -> float:
    """The same OPTIMIST run inside one warm process (no figures, no files)."""
    code = f"""
import time
from mis_theory.experiments import run_experiment
from mis_theory.experiments.lqg import lqg_config
cfg = lqg_config(arms=100, sigma=0.15, horizon=5000)
run_experiment(cfg, ["optimist"], runs=1, seed=0, progress=False)  # warm: compile, caches
best = float("inf")
for _ in range({repeat}):
    t = time.perf_counter()
    run_experiment(cfg, ["optimist"], runs=1, seed=0, progress=False)
    best = min(best, time.perf_counter() - t)
print(best)
"""
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, cwd=ROOT, env=ENV
    )
    return float(out.stdout.strip().splitlines()[-1])


def _reference_kernel() -> dict[str, float]:
    """One run of the independent fused kernel, checked against one command-line run."""
    out_dir = tempfile.mkdtemp(prefix="bench-cli-ref-")
    subprocess.run(
        _cli(*LQG_ARGS, "--no-figures", "--out", out_dir),
        check=True,
        stdout=subprocess.DEVNULL,
        cwd=ROOT,
        env=ENV,
    )
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "reference_fused_optimist.py"), "--json",
         "--compare-with", out_dir],
        check=True, capture_output=True, text=True, cwd=ROOT, env=ENV,
    )  # fmt: skip
    result: dict[str, float] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--serial-figures",
        action="store_true",
        help="also time the LQG run with MIS_THEORY_FIGURE_WORKERS=0 (figures after the run)",
    )
    ap.add_argument(
        "--no-reference",
        action="store_true",
        help="skip the independent fused numba kernel (benchmarks/reference_fused_optimist.py)",
    )
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    env_note = f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}"
    rows = {
        'python -c "import mis_theory"': (
            _time([sys.executable, "-c", "import mis_theory"], args.repeat),
            0.3,
        ),
        "mis-theory --help": (_time(_cli("--help"), args.repeat), 0.5),
        "mis-theory " + " ".join(LQG_ARGS) + " --out DIR (figures included)": (
            _time(_cli(*LQG_ARGS), args.repeat, fresh_dir=True),
            1.5,
        ),
    }
    lqg_row = list(rows)[-1]
    if args.serial_figures:
        serial_env = {**ENV, "MIS_THEORY_FIGURE_WORKERS": "0"}
        rows[lqg_row.replace("(figures included)", "(figures, MIS_THEORY_FIGURE_WORKERS=0)")] = (
            _time(_cli(*LQG_ARGS), args.repeat, fresh_dir=True, env=serial_env),
            1.5,
        )
    reference = _in_process_run(args.repeat)
    kernel = None if args.no_reference else _reference_kernel()
    if args.json:
        print(
            json.dumps(
                {
                    "machine": env_note,
                    "rows": {k: {**v, "target_s": t} for k, (v, t) in rows.items()},
                    "in_process_run_s": reference,
                    "reference_kernel": kernel,
                },
                indent=2,
            )
        )
        return 0
    print(f"# command-line latency ({env_note}; best of {args.repeat} after a warm-up)")
    width = max(len(name) for name in rows)
    print(f"{'command':<{width}} {'best s':>7} {'median s':>9} {'cpu s':>7} {'target':>7}")
    for name, (r, target) in rows.items():
        flag = "" if r["best_s"] <= target else "  (over target)"
        print(
            f"{name:<{width}} {r['best_s']:>7.3f} {r['median_s']:>9.3f} {r['cpu_s']:>7.3f} "
            f"{target:>7.2f}{flag}"
        )
    e2e = rows[lqg_row][0]["best_s"]
    print(
        f"same OPTIMIST run inside a warm process: {reference:.3f} s; command-line overhead "
        f"{e2e - reference:.3f} s"
    )
    if kernel is not None:
        print(
            "independent fused numba kernel of the same run (reference_fused_optimist.py): "
            f"{kernel['fresh_process_s (imports + compile + run)']:.3f} s in a fresh process "
            f"(imports + JIT + run), {kernel['kernel_alone_s']:.3f} s the kernel alone; "
            f"same arms as the command line: {kernel['same_regret']}; command line / kernel "
            f"alone = {e2e / kernel['kernel_alone_s']:.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
