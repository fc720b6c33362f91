"""Interleaved end-to-end timing (issue 12): figure workers, serial figures, the tree before.

    git archive 1db62a8 | tar -x -C /tmp/base      # the tree before the figure workers
    .venv/bin/python docs/handoff/issue-12-figure-workers-interleave.py 5
"""
import os, subprocess, sys, tempfile, time, statistics
rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
BIN = "/work/main/.venv/bin/mis-theory"
ARGS = ["lqg", "--agents", "optimist", "--runs", "1", "--horizon", "5000", "--quiet"]
env0 = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
modes = {
    "workers": ({**env0}, "/work/main"),
    "serial": ({**env0, "MIS_THEORY_FIGURE_WORKERS": "0"}, "/work/main"),
    "baseline": ({**env0, "PYTHONPATH": "/tmp/base"}, "/tmp/base"),
    "no-figures": ({**env0}, "/work/main"),
}
times = {m: [] for m in modes}
for r in range(rounds + 1):
    for m, (env, cwd) in modes.items():
        extra = ["--no-figures"] if m == "no-figures" else []
        t = time.perf_counter()
        subprocess.run([BIN, *ARGS, *extra, "--out", tempfile.mkdtemp()], check=True, stdout=subprocess.DEVNULL, env=env, cwd=cwd)
        if r:
            times[m].append(time.perf_counter() - t)
    print(f"round {r} load {os.getloadavg()[0]:.2f} " + " ".join(f"{m}={v[-1]:.2f}" for m, v in times.items() if v), flush=True)
for m, v in times.items():
    print(f"{m:<11} best {min(v):.3f}  median {statistics.median(v):.3f}")
