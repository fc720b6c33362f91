"""End-to-end tests of ``mis-theory lqg`` (small: horizon 200, 2 runs)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mis_theory.cli import main

SMALL = ["--arms", "20", "--horizon", "200", "--runs", "2", "--seed", "3", "--quiet"]


def _strip_times(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _strip_times(v) for k, v in obj.items() if not k.startswith("wall_time")}
    if isinstance(obj, list):
        return [_strip_times(v) for v in obj]
    return obj


def _run(argv: list[str]) -> int:
    return main(["lqg", *argv])


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("lqg") / "j1"
    assert _run([*SMALL, "--out", str(out), "--jobs", "1"]) in (0, 1)
    return out


def test_outputs_exist_and_schema(small_run):
    data = json.loads((small_run / "results.json").read_text())
    assert data["config"]["params"]["arms"] == 20 and data["config"]["horizon"] == 200
    assert set(data["agents"]) == {"optimist", "ucb1", "gpucb"}
    for entry in data["agents"].values():
        fr = entry["final_regret"]
        assert len(entry["runs"]) == 2
        assert fr["mean"] == pytest.approx(np.mean(entry["runs"]))
        assert fr["ci95"][0] <= fr["mean"] <= fr["ci95"][1]
        assert all(0.0 <= r <= 200.0 for r in entry["runs"])
    means = np.array(data["arm_means"])
    assert means.shape == (20,) and np.all((means >= 0) & (means <= 1))
    val = data["validation"]
    assert {"v_eps", "T", "K", "slopes", "optimist"} <= set(val)
    opt = val["optimist"]
    for key in ("fraction_within_theorem", "fraction_within_data_dependent"):
        assert 0.0 <= opt[key] <= 1.0
    assert len(opt["runs"]) == 2
    for r in opt["runs"]:
        # (A.21) dominates the theorem's form evaluated with the realised v (same proof steps)
        assert r["data_dependent_final"] <= r["theorem_bound_realised_v"] * (1 + 1e-9)
    with open(small_run / "regret.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t"] + [
        f"{a}_{s}" for a in ("optimist", "ucb1", "gpucb") for s in ("mean", "ci_lo", "ci_hi")
    ]
    assert len(rows) == 201
    body = np.array(rows[1:], dtype=float)
    final = {a: data["agents"][a]["final_regret"]["mean"] for a in ("optimist", "ucb1", "gpucb")}
    assert body[-1, 1] == pytest.approx(final["optimist"])
    for name in ("regret.png", "selected_arms.png", "arm_means.png", "regret_bounds.png"):
        png = small_run / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(list((small_run / "checkpoints").glob("*.npz"))) == 6


def test_jobs_2_identical_to_jobs_1(small_run, tmp_path):
    out = tmp_path / "j2"
    assert _run([*SMALL, "--out", str(out), "--jobs", "2", "--no-figures"]) in (0, 1)
    a = json.loads((small_run / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert _strip_times(a) == _strip_times(b)
    assert (small_run / "regret.csv").read_text() == (out / "regret.csv").read_text()


def test_dask_local_cluster_identical_to_loky(small_run, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        code = _run(
            [
                *SMALL,
                "--out",
                str(out),
                "--backend",
                "dask",
                "--scheduler",
                cluster.scheduler_address,
                "--no-figures",
            ]
        )
    assert code in (0, 1)
    a = json.loads((small_run / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert _strip_times(a) == _strip_times(b)


def test_resume_after_losing_checkpoints(small_run, tmp_path):
    import shutil

    out = tmp_path / "resume"
    shutil.copytree(small_run, out)
    (out / "results.json").unlink()
    for name in ("optimist-1.npz", "gpucb-0.npz"):
        (out / "checkpoints" / name).unlink()
    assert _run([*SMALL, "--out", str(out), "--no-figures", "--json"]) in (0, 1)
    a = json.loads((small_run / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert _strip_times(a) == _strip_times(b)


def test_mismatched_config_refuses_with_exit_2(small_run, tmp_path, capsys):
    import shutil

    out = tmp_path / "mismatch"
    shutil.copytree(small_run / "checkpoints", out / "checkpoints")
    code = _run([*SMALL[:-1], "--sigma", "0.2", "--quiet", "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err
    assert "--out" in err and "refusing to resume" in err


def test_json_summary_is_one_object(small_run, capsys):
    capsys.readouterr()
    assert _run([*SMALL, "--out", str(small_run), "--json", "--no-figures"]) in (0, 1)
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    payload = json.loads(out[0])
    assert payload["resumed_runs"] == 6
    assert set(payload["agents"]) == {"optimist", "ucb1", "gpucb"}


def test_learn_std_grid_and_optimist2_on_the_box(tmp_path):
    """5.2.2 grid with the corrected std box; OPTIMIST2 searches the (mu, log-std) box and its
    regret is measured from the exact means of the hyper-policies it played against the box
    optimum (>= the best grid arm)."""
    from mis_theory.experiments.lqg import lqg_config, make_lqg_bandit

    out = tmp_path / "std"
    argv = [
        "--arms",
        "20",
        "--std-levels",
        "4",
        "--learn-std",
        "--horizon",
        "120",
        "--runs",
        "2",
        "--agents",
        "optimist,optimist2,gpucb",
        "--quiet",
        "--no-figures",
        "--out",
        str(out),
    ]
    assert _run(argv) in (0, 1)
    data = json.loads((out / "results.json").read_text())
    lo, hi = data["validation"]["std_box"]
    assert 1.0 < hi / lo < np.sqrt(2.0)  # sigma_max / sigma_min < sqrt(alpha/(alpha-1)), alpha=2
    # v_eps is finite (the corrected box), though exp(max D) may exceed float64
    assert np.isfinite(data["validation"]["log_v_eps"])
    best = data["best_mean_per_agent"]
    assert best["optimist2"] >= best["optimist"] == best["gpucb"] == data["best_mean"]
    pb = make_lqg_bandit(lqg_config(arms=20, std_levels=4, learn_std=True, horizon=120).params)
    for run in range(2):
        with np.load(out / "checkpoints" / f"optimist2-{run}.npz") as ck:
            mu = pb.exact_means(ck["extra__x_mean"], ck["extra__x_std"])
            assert np.all(
                (ck["extra__x_std"] >= lo * (1 - 1e-12)) & (ck["extra__x_std"] <= hi * (1 + 1e-12))
            )
        expected = np.cumsum(best["optimist2"] - mu)[-1]
        assert data["agents"]["optimist2"]["runs"][run] == pytest.approx(expected, rel=1e-9)
    o2 = data["validation"]["optimist2"]
    assert o2["theorem"] == "4.4.3" and o2["d"] == 2
    assert 0.0 <= o2["fraction_within_data_dependent"] <= 1.0


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["--agents", "optimist,foo"], "--agents"),
        (["--runs", "0"], "--runs"),
        (["--eps", "1.5"], "--eps"),
        (["--delta", "1.0"], "--delta"),
        (["--sigma", "-0.1"], "--sigma"),
        (["--backend", "dask"], "--scheduler"),
        (["--learn-std", "--arms", "101"], "--std-levels"),
        (["--jobs", "0"], "--jobs"),
        (["--kappa", "1.0"], "--kappa"),
        (["--scheduler", "tcp://x:1"], "--scheduler"),
    ],
)
def test_usage_errors_exit_2_and_name_the_field(argv, field, tmp_path, capsys):
    code = _run([*argv, "--out", str(tmp_path / "x")])
    assert code == 2
    assert field in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_missing_out_is_a_usage_error(capsys):
    assert _run(["--runs", "1"]) == 2
    assert "--out" in capsys.readouterr().err
