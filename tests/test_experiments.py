"""Tests of the experiment runner: seeding, determinism across backends, checkpoints/resume,
regret from exact means, output schema. The runner's own unit tests use a tiny fake bandit
(``FakeBandit``) so that they do not depend on the agents; the LQG wiring is tested in
``tests/cli/test_lqg_cli.py``."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

# Functions of this module travel to loky/dask worker processes by value (the test module is
# not importable from a worker's sys.path).
import cloudpickle  # noqa: E402  (installed with joblib/loky)
import numpy as np
import pytest

from mis_theory.experiments import (
    CheckpointMismatchError,
    ExperimentConfig,
    PlayResult,
    cumulative_regret,
    loglog_slope,
    mean_ci_curve,
    run_experiment,
    summarize,
)
from mis_theory.experiments.checkpoint import checkpoint_dir, checkpoint_path
from mis_theory.experiments.seeding import agent_seed_sequence, env_seed_sequence, run_streams

cloudpickle.register_pickle_by_value(sys.modules[__name__])


class FakeBandit:
    """Gaussian bandit with known means; agents ``greedy`` and ``random``.

    ``greedy`` is epsilon-greedy (epsilon = 0.1, exploration coin from the agent stream);
    ``random`` pulls uniformly. Payoff noise comes from the environment stream.
    """

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.arm_means = np.asarray(params["means"], dtype=np.float64)
        self.best_mean = float(self.arm_means.max())
        self.sleep = float(params.get("sleep", 0.0))

    def play(self, agent, horizon, *, agent_rng, env_rng):
        k = self.arm_means.size
        sums, counts = np.zeros(k), np.zeros(k)
        arms = np.empty(horizon, dtype=np.int64)
        pay = np.empty(horizon)
        for t in range(horizon):
            if agent == "random" or agent_rng.random() < 0.1 or t < k:
                a = int(agent_rng.integers(k)) if t >= k or agent == "random" else t
            elif agent == "greedy":
                a = int(np.argmax(sums / np.maximum(counts, 1)))
            else:
                raise ValueError(f"unknown agent {agent!r}")
            y = self.arm_means[a] + 0.1 * env_rng.standard_normal()
            sums[a] += y
            counts[a] += 1
            arms[t], pay[t] = a, y
        if self.sleep:
            time.sleep(self.sleep)
        return PlayResult(arms=arms, payoffs=pay, extras={"counts": counts})


def make_fake(params: Mapping[str, Any]) -> FakeBandit:
    return FakeBandit(params)


def fake_config(horizon: int = 60, sleep: float = 0.0) -> ExperimentConfig:
    return ExperimentConfig(
        name="fake",
        params={"means": [0.1, 0.5, 0.3, 0.45], "sleep": sleep},
        horizon=horizon,
        problem_factory=make_fake,
    )


AGENTS = ["greedy", "random"]


def _numbers(result) -> dict[str, np.ndarray]:
    return {
        a: np.stack([np.concatenate([r.arms, r.payoffs]) for r in result.records[a]])
        for a in AGENTS
    }


def _strip_times(obj: Any) -> Any:
    """results.json without the wall-clock fields (which legitimately differ)."""
    if isinstance(obj, dict):
        return {k: _strip_times(v) for k, v in obj.items() if not k.startswith("wall_time")}
    if isinstance(obj, list):
        return [_strip_times(v) for v in obj]
    return obj


# ----------------------------------------------------------------------------- seeding
def test_streams_are_spawned_children_of_the_master_seed():
    """Spawn key (r, 0) is exactly SeedSequence(seed).spawn(r+1)[r].spawn(1)[0]."""
    seed = 1234
    for r in range(3):
        child = np.random.SeedSequence(seed).spawn(r + 1)[r].spawn(1)[0]
        np.testing.assert_array_equal(
            child.generate_state(4), env_seed_sequence(seed, r).generate_state(4)
        )


def test_environment_stream_shared_by_agents_agent_streams_distinct():
    a1, e1 = run_streams(7, "greedy", 2)
    a2, e2 = run_streams(7, "random", 2)
    _, e3 = run_streams(7, "greedy", 3)
    x1, x2, x3 = e1.standard_normal(5), e2.standard_normal(5), e3.standard_normal(5)
    np.testing.assert_array_equal(x1, x2)  # common random numbers across agents
    assert not np.array_equal(x1, x3)
    assert not np.array_equal(a1.standard_normal(5), a2.standard_normal(5))
    s = agent_seed_sequence(7, "greedy", 2).generate_state(2)
    assert not np.array_equal(s, env_seed_sequence(7, 2).generate_state(2))


# ----------------------------------------------------------------------------- regret
def test_cumulative_regret_from_exact_means_by_hand():
    means = np.array([0.2, 0.7, 0.5])
    arms = np.array([0, 1, 2, 2, 1])
    # gaps 0.5, 0, 0.2, 0.2, 0 -> cumulative 0.5, 0.5, 0.7, 0.9, 0.9
    np.testing.assert_allclose(
        cumulative_regret(means[arms], means.max()), [0.5, 0.5, 0.7, 0.9, 0.9], rtol=0, atol=1e-15
    )
    with pytest.raises(ValueError, match="best_mean"):
        cumulative_regret(means[arms], 0.6)


def test_regret_uses_exact_means_not_payoffs(tmp_path):
    res = run_experiment(fake_config(), AGENTS, runs=2, seed=0, jobs=1)
    means = np.array([0.1, 0.5, 0.3, 0.45])
    for a in AGENTS:
        for rec, curve in zip(res.records[a], res.regret(a), strict=True):
            np.testing.assert_allclose(curve, np.cumsum(0.5 - means[rec.arms]), atol=1e-12)
            assert not np.allclose(curve, np.cumsum(0.5 - rec.payoffs))


# ----------------------------------------------------------------------------- statistics
def test_summarize_matches_scipy_t_interval():
    from scipy import stats

    x = np.array([3.0, 5.0, 4.0, 10.0])
    s = summarize(x)
    lo, hi = stats.t.interval(0.95, df=3, loc=x.mean(), scale=stats.sem(x))
    assert s["mean"] == pytest.approx(5.5)
    assert s["std"] == pytest.approx(np.std(x, ddof=1))
    assert s["ci95"] == pytest.approx([lo, hi], rel=1e-12)
    assert summarize([2.0])["ci95"] is None
    m, clo, chi = mean_ci_curve(np.stack([x, x + 1.0]))
    np.testing.assert_allclose(m, x + 0.5)
    assert np.all(clo < m) and np.all(chi > m)


def test_loglog_slope_recovers_power_laws():
    t = np.arange(4000, dtype=float)
    assert loglog_slope(3.0 * np.sqrt(t)) == pytest.approx(0.5, abs=1e-9)
    assert loglog_slope(0.2 * t) == pytest.approx(1.0, abs=1e-9)
    assert loglog_slope(np.zeros(100)) is None


# ----------------------------------------------------------------------------- backends
def test_loky_two_workers_equals_serial(tmp_path):
    serial = run_experiment(fake_config(), AGENTS, runs=3, seed=5, out_dir=tmp_path / "a", jobs=1)
    loky = run_experiment(
        fake_config(), AGENTS, runs=3, seed=5, out_dir=tmp_path / "b", jobs=2, backend="loky"
    )
    for a in AGENTS:
        np.testing.assert_array_equal(_numbers(serial)[a], _numbers(loky)[a])
    ja = json.loads((tmp_path / "a" / "results.json").read_text())
    jb = json.loads((tmp_path / "b" / "results.json").read_text())
    assert _strip_times(ja) == _strip_times(jb)
    assert (tmp_path / "a" / "regret.csv").read_text() == (
        tmp_path / "b" / "regret.csv"
    ).read_text()


@pytest.mark.parametrize("processes", [False, True])
def test_dask_local_cluster_equals_serial(tmp_path, processes):
    distributed = pytest.importorskip("dask.distributed")
    serial = run_experiment(fake_config(), AGENTS, runs=2, seed=11, jobs=1)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=processes, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        if processes:  # let the worker processes import this test module by reference
            client.run(sys.path.insert, 0, str(Path(__file__).parent))
        dask_res = run_experiment(
            fake_config(), AGENTS, runs=2, seed=11, backend="dask", scheduler=client
        )
    for a in AGENTS:
        np.testing.assert_array_equal(_numbers(serial)[a], _numbers(dask_res)[a])


def test_dask_without_scheduler_is_an_error():
    with pytest.raises(ValueError, match="scheduler"):
        run_experiment(fake_config(), AGENTS, runs=1, seed=0, backend="dask")


def test_different_seed_changes_results():
    a = run_experiment(fake_config(), AGENTS, runs=1, seed=0)
    b = run_experiment(fake_config(), AGENTS, runs=1, seed=1)
    assert not np.array_equal(_numbers(a)["random"], _numbers(b)["random"])


# ----------------------------------------------------------------------------- checkpoints
def test_checkpoints_written_atomically_and_resume_after_deletion(tmp_path):
    full = run_experiment(fake_config(), AGENTS, runs=3, seed=2, out_dir=tmp_path / "full")
    ck = checkpoint_dir(tmp_path / "part")
    run_experiment(fake_config(), AGENTS, runs=3, seed=2, out_dir=tmp_path / "part")
    files = sorted(p.name for p in ck.glob("*.npz"))
    assert files == sorted(f"{a}-{r}.npz" for a in AGENTS for r in range(3))
    assert not list(ck.glob("*.tmp"))
    # Simulate an interruption: three runs never finished.
    for a, r in [("greedy", 1), ("random", 0), ("random", 2)]:
        checkpoint_path(tmp_path / "part", a, r).unlink()
    mtimes = {p.name: p.stat().st_mtime_ns for p in ck.glob("*.npz")}
    resumed = run_experiment(fake_config(), AGENTS, runs=3, seed=2, out_dir=tmp_path / "part")
    assert resumed.resumed == 3
    for name, m in mtimes.items():  # finished runs were not repeated
        assert (ck / name).stat().st_mtime_ns == m
    for a in AGENTS:
        np.testing.assert_array_equal(_numbers(full)[a], _numbers(resumed)[a])
    ja = json.loads((tmp_path / "full" / "results.json").read_text())
    jb = json.loads((tmp_path / "part" / "results.json").read_text())
    assert _strip_times(ja) == _strip_times(jb)


def test_more_runs_extend_an_existing_directory(tmp_path):
    run_experiment(fake_config(), AGENTS, runs=2, seed=4, out_dir=tmp_path)
    ext = run_experiment(fake_config(), AGENTS, runs=3, seed=4, out_dir=tmp_path)
    ref = run_experiment(fake_config(), AGENTS, runs=3, seed=4)
    assert ext.resumed == 4
    for a in AGENTS:
        np.testing.assert_array_equal(_numbers(ext)[a], _numbers(ref)[a])


def test_mismatched_configuration_refuses_to_resume(tmp_path):
    run_experiment(fake_config(horizon=60), AGENTS, runs=1, seed=0, out_dir=tmp_path)
    with pytest.raises(CheckpointMismatchError, match="refusing to resume"):
        run_experiment(fake_config(horizon=61), AGENTS, runs=1, seed=0, out_dir=tmp_path)
    with pytest.raises(CheckpointMismatchError, match="delete"):
        run_experiment(fake_config(horizon=60), AGENTS, runs=1, seed=1, out_dir=tmp_path)


def _corrupt(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncated":
        path.write_bytes(data[: len(data) // 3])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "not-zip":
        path.write_bytes(b"PK\x03\x04 but not really a zip archive" * 4)
    elif how == "npy":
        with open(path, "wb") as fh:
            np.save(fh, np.arange(4))
    else:
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        if how == "pickled":
            arrays["payoffs"] = np.array([object()] * 60, dtype=object)
        elif how == "missing":
            del arrays["arms"]
        elif how == "shape":
            arrays["payoffs"] = arrays["payoffs"][:5]
        elif how == "other-run":
            arrays["run"] = np.asarray(3)
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)


@pytest.mark.parametrize(
    "how", ["truncated", "empty", "not-zip", "npy", "pickled", "missing", "shape", "other-run"]
)
def test_corrupt_checkpoint_is_refused_naming_the_file(tmp_path, how):
    """issue 10: BadZipFile / EOFError / allow_pickle tracebacks -> CorruptCheckpointError
    naming the file; deleting that file recomputes exactly that run (same numbers)."""
    from mis_theory.experiments.checkpoint import CorruptCheckpointError

    first = run_experiment(fake_config(), AGENTS, runs=2, seed=4, out_dir=tmp_path)
    path = checkpoint_path(tmp_path, "random", 1)
    _corrupt(path, how)
    with pytest.raises(CorruptCheckpointError) as info:
        run_experiment(fake_config(), AGENTS, runs=2, seed=4, out_dir=tmp_path)
    assert str(path) in str(info.value) and "delete" in str(info.value)
    assert isinstance(info.value, CheckpointMismatchError)  # callers that refuse keep refusing
    path.unlink()
    again = run_experiment(fake_config(), AGENTS, runs=2, seed=4, out_dir=tmp_path)
    assert again.resumed == 3
    np.testing.assert_array_equal(_numbers(again)["random"], _numbers(first)["random"])


@pytest.mark.parametrize("content", [b"\xff\xfe", b"[1, 2]", b"{not json", b'"text"'])
def test_unreadable_manifest_is_refused(tmp_path, content):
    run_experiment(fake_config(), AGENTS, runs=1, seed=0, out_dir=tmp_path)
    (checkpoint_dir(tmp_path) / "manifest.json").write_bytes(content)
    with pytest.raises(CheckpointMismatchError, match="manifest"):
        run_experiment(fake_config(), AGENTS, runs=1, seed=0, out_dir=tmp_path)


def test_unreachable_dask_scheduler_fails_fast(monkeypatch):
    """issue 10: an OSError after dask's 30 s default -> ConnectionError naming the address."""
    pytest.importorskip("dask.distributed")
    monkeypatch.setenv("MIS_THEORY_DASK_CONNECT_TIMEOUT", "2")
    started = time.perf_counter()
    with pytest.raises(ConnectionError, match="127.0.0.1:1"):
        run_experiment(fake_config(), AGENTS, runs=1, seed=0, backend="dask",
                       scheduler="tcp://127.0.0.1:1")  # fmt: skip
    assert time.perf_counter() - started < 20

_CHILD = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    import test_experiments as te
    te.run_experiment(te.fake_config(sleep=0.3), te.AGENTS, runs=6, seed=9, out_dir={out!r})
    """
)


def test_killed_experiment_resumes_to_identical_results(tmp_path):
    """A real interruption: SIGKILL a child process once some checkpoints exist, resume."""
    out = tmp_path / "killed"
    code = _CHILD.format(tests=str(Path(__file__).parent), out=str(out))
    proc = subprocess.Popen([sys.executable, "-c", code], env={**os.environ})
    ck = checkpoint_dir(out)
    deadline = time.monotonic() + 120  # generous: the machine may be loaded
    try:
        while time.monotonic() < deadline and len(list(ck.glob("*.npz"))) < 3:
            if proc.poll() is not None:
                break
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    n_done = len(list(ck.glob("*.npz")))
    assert 3 <= n_done < 12, f"child finished {n_done} runs before the kill"
    resumed = run_experiment(fake_config(sleep=0.3), AGENTS, runs=6, seed=9, out_dir=out)
    assert resumed.resumed == n_done
    ref = run_experiment(fake_config(sleep=0.0), AGENTS, runs=6, seed=9)
    for a in AGENTS:
        np.testing.assert_array_equal(_numbers(resumed)[a], _numbers(ref)[a])


# ----------------------------------------------------------------------------- outputs
def test_results_json_and_regret_csv_schema(tmp_path):
    res = run_experiment(fake_config(horizon=50), AGENTS, runs=3, seed=3, out_dir=tmp_path)
    data = json.loads((tmp_path / "results.json").read_text())
    assert set(data) >= {"config", "agents", "validation"}
    assert data["config"]["seed"] == 3 and data["config"]["runs"] == 3
    assert data["config"]["horizon"] == 50
    for a in AGENTS:
        entry = data["agents"][a]
        fr = entry["final_regret"]
        assert set(fr) >= {"mean", "std", "ci95"}
        assert len(entry["runs"]) == 3
        assert fr["mean"] == pytest.approx(np.mean(entry["runs"]))
        assert fr["ci95"][0] <= fr["mean"] <= fr["ci95"][1]
        assert entry["wall_time_s"] >= 0
        np.testing.assert_allclose(entry["runs"], res.regret(a)[:, -1])
    with open(tmp_path / "regret.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "t"
    assert header[1:] == [f"{a}_{s}" for a in AGENTS for s in ("mean", "ci_lo", "ci_hi")]
    assert len(rows) == 1 + 50
    body = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(body[:, 0], np.arange(50))
    np.testing.assert_allclose(body[:, 1], res.regret("greedy").mean(axis=0), rtol=1e-15)
    assert np.all(np.diff(body[:, 1]) >= 0)  # cumulative regret never decreases


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"runs": 0}, "runs"),
        ({"seed": -1}, "seed"),
        ({"jobs": 0}, "jobs"),
        ({"backend": "spark"}, "backend"),
        ({"agents": []}, "agents"),
        ({"agents": ["greedy", "greedy"]}, "distinct"),
    ],
)
def test_invalid_arguments_name_the_field(kwargs, match):
    args = {"agents": AGENTS, "runs": 1, "seed": 0, **kwargs}
    with pytest.raises(ValueError, match=match):
        run_experiment(fake_config(), **args)


# ----------------------------------------------------------------------------- LQG validation
@pytest.fixture(scope="module")
def small_lqg():
    from mis_theory.experiments.lqg import lqg_config, make_lqg_bandit

    cfg = lqg_config(arms=12, sigma=0.3, horizon=60)
    return cfg, make_lqg_bandit(cfg.params)


def test_realised_beta_matches_agent_and_an_explicit_mixture(small_lqg):
    """beta_t(x_t) recomputed from the arms equals (i) the agent's own incremental harmonic
    bound at every step and (ii) mixture.harmonic_mean_bound on an explicit GaussianMixture of
    the past behaviours (an independent code path)."""
    from mis_theory.agents.base import run_agent
    from mis_theory.bounds import beta_t, log_inv_delta_discrete
    from mis_theory.distributions import Gaussian, GaussianMixture
    from mis_theory.experiments.lqg import realised_beta
    from mis_theory.mixture import harmonic_mean_bound

    cfg, pb = small_lqg
    agent = pb.make_agent("optimist", cfg.horizon, np.random.default_rng(0))
    seen: list[float] = []
    original_select = agent.select

    def spy_select():
        arm = original_select()
        if agent.t > 0:
            seen.append(float(agent.log_renyi_bounds()[arm]))
        return arm

    agent.select = spy_select
    env = np.random.default_rng(1)
    res = run_agent(
        agent, lambda th, _r: pb.task.sample_payoff(th, env), cfg.horizon, np.random.default_rng(2)
    )
    beta, log_d, lid = realised_beta(res.arms, pb.divergences, pb.n_arms, pb.delta, pb.eps)
    np.testing.assert_allclose(log_d, seen, rtol=1e-12, atol=1e-12)
    for t in (1, 7, 30, cfg.horizon - 1):
        past = res.arms[:t]
        comps = [Gaussian(pb.mus[j], pb.sigmas[j] ** 2) for j in past]
        mix = GaussianMixture(np.full(t, 1.0 / t), comps)
        x = res.arms[t]
        hb = harmonic_mean_bound(Gaussian(pb.mus[x], pb.sigmas[x] ** 2), mix, 1.0 + pb.eps)
        assert log_d[t - 1] == pytest.approx(hb.D, rel=1e-10, abs=1e-10)
        assert lid[t - 1] == pytest.approx(
            2 * np.log(t) + np.log(np.pi**2 * pb.n_arms / (3 * pb.delta))
        )
        assert beta[t - 1] == pytest.approx(
            float(beta_t(np.exp(hb.D), t, log_inv_delta_discrete(t, pb.n_arms, pb.delta), pb.eps)),
            rel=1e-10,
        )


def test_log10_theorem_excess_matches_bounds_module():
    from mis_theory.bounds import regret_bound_discrete
    from mis_theory.experiments.lqg import log10_theorem_excess

    for T, K, log_v, eps in [(100, 10, 3.0, 1.0), (5000, 100, 50.0, 0.5), (2, 2, 0.0, 0.2)]:
        ref = float(regret_bound_discrete(T, K, 0.2, eps, np.exp(log_v), 1.0, delta0=0.0))
        assert log10_theorem_excess(T, K, 0.2, eps, log_v, 1.0) == pytest.approx(
            np.log10(ref), rel=1e-12
        )


def test_validation_flags_a_run_outside_the_bounds(small_lqg):
    from mis_theory.experiments.lqg import validate_optimist_run

    _cfg, pb = small_lqg
    arms = np.full(40, int(np.argmin(pb.arm_means)))
    gaps = pb.best_mean - pb.arm_means[arms]
    honest = validate_optimist_run(pb, arms, np.cumsum(gaps), theorem_bound=1e9)
    assert honest["within_theorem"]
    inflated = validate_optimist_run(pb, arms, np.cumsum(gaps) + 1e6, theorem_bound=1e3)
    assert not inflated["within_theorem"]
    assert not inflated["within_data_dependent_all_t"]


def test_optimist2_beta_matches_agent_and_box_constants(small_lqg):
    """OPTIMIST2: recomputed beta equals the agent's own harmonic bound at every step; the
    box optimum dominates every played and random point; v_eps is a sup over random pairs."""
    from mis_theory.agents.base import run_agent
    from mis_theory.bounds import log_inv_delta_discretized, renyi_bound_fixed_std
    from mis_theory.distributions import Gaussian
    from mis_theory.experiments.lqg import realised_beta
    from mis_theory.renyi import renyi_divergence

    cfg, pb = small_lqg
    agent = pb.make_agent("optimist2", cfg.horizon, np.random.default_rng(0))
    seen: list[float] = []
    original_select = agent.select

    def spy_select():
        arm = original_select()
        if agent.t > 0:
            seen.append(float(agent.log_renyi_bounds()[arm]))
        return arm

    agent.select = spy_select
    env = np.random.default_rng(1)
    res = run_agent(
        agent, lambda th, _r: pb.task.sample_payoff(th, env), cfg.horizon, np.random.default_rng(2)
    )
    xm, xs = res.extras["means"][:, 0], res.extras["stds"][:, 0]
    pairs = np.column_stack([xm, xs])
    uniq, ids = np.unique(pairs, axis=0, return_inverse=True)
    div = np.array(
        [
            [
                renyi_divergence(Gaussian(a[0], a[1] ** 2), Gaussian(b[0], b[1] ** 2), 2.0)
                for b in uniq
            ]
            for a in uniq
        ]
    )
    t = np.arange(1, cfg.horizon)
    lid = log_inv_delta_discretized(t, 1, 2.0, pb.delta)
    _beta, log_d, _ = realised_beta(np.ravel(ids), div, uniq.shape[0], pb.delta, pb.eps, lid)
    np.testing.assert_allclose(log_d, seen, rtol=1e-10, atol=1e-10)

    best = pb.box_best_mean()
    assert best >= pb.best_mean
    rng = np.random.default_rng(5)
    pts = rng.uniform(pb.box_lo[0], pb.box_hi[0], 300)
    assert np.all(pb.exact_means(pts, np.full(300, pb.sigmas[0])) <= best + 1e-12)
    assert np.all(pb.exact_means(xm, xs) <= best + 1e-12)
    c = pb.optimist2_constants()
    assert c["log_v_eps"] == pytest.approx(
        np.log(float(renyi_bound_fixed_std(c["D"], pb.sigmas[0], pb.eps))), rel=1e-12
    )
    a, b = rng.uniform(pb.box_lo[0], pb.box_hi[0], (2, 200))
    s = pb.sigmas[0] ** 2
    assert (
        max(
            renyi_divergence(Gaussian(x, s), Gaussian(y, s), 2.0) for x, y in zip(a, b, strict=True)
        )
        <= (c["log_v_eps"])
    )


def test_realised_beta_infinite_divergence_is_inf_without_warnings():
    """An arm with D = inf to every past behaviour gets beta = inf (never NaN, no warning);
    by hand: t = 2, x_2 = 1, past (0, 1): d_hat = 2 / e^{-0} = 2, log(1/delta_2) = 2 log 2 +
    log(pi^2 * 2 / 0.6)."""
    from mis_theory.experiments.lqg import realised_beta

    div = np.array([[0.0, np.inf], [np.inf, 0.0]])
    beta, log_d, lid = realised_beta(np.array([0, 1, 1]), div, 2, 0.2, 1.0)
    assert np.isposinf(beta[0]) and np.isposinf(log_d[0])
    assert log_d[1] == pytest.approx(np.log(2.0))
    assert lid[1] == pytest.approx(2 * np.log(2) + np.log(np.pi**2 * 2 / 0.6))
    assert beta[1] == pytest.approx(np.sqrt(2.0 * lid[1] / 2.0))


def test_log10_theorem_excess_huge_v_against_mpmath():
    """The point of the log-space twins is log v_eps >> 709 (v_eps overflows float64);
    there the float bounds module gives inf, so the reference is the theorem statements
    (Thm 4.4.1 and 4.4.3, Delta_0 = 0) evaluated in mpmath at 40 digits."""
    import mpmath

    from mis_theory.experiments.lqg import (
        log10_theorem_excess,
        log10_theorem_excess_discretized,
    )

    mpmath.mp.dps = 40
    T, K, delta, eps, log_v, f_inf = 5000, 100, 0.2, 0.5, 900.0, 1.0
    e = mpmath.mpf(eps)
    c2 = (1 + e) * (2 * mpmath.sqrt(2) + mpmath.mpf(5) / 3) * f_inf
    v = mpmath.exp(log_v)
    inner = v * (2 * mpmath.log(T) + mpmath.log(mpmath.pi**2 * K / (3 * mpmath.mpf(delta))))
    ref = c2 * mpmath.mpf(T) ** (1 / (1 + e)) * inner ** (e / (1 + e))
    got = log10_theorem_excess(T, K, delta, eps, log_v, f_inf)
    assert got == pytest.approx(float(mpmath.log10(ref)), rel=1e-12)
    d, kappa, L, D = 2, 3.0, 1.5, 1.0
    k = mpmath.mpf(kappa)
    inner = v * (
        (2 + d / k) * mpmath.log(T) + d * mpmath.log(2) + mpmath.log(mpmath.pi**2 / (3 * delta))
    )
    ref = k / (k - 1) * L * D * d * mpmath.mpf(T) ** (1 - 1 / k) + c2 * mpmath.mpf(T) ** (
        1 / (1 + e)
    ) * inner ** (e / (1 + e))
    got = log10_theorem_excess_discretized(T, d, kappa, delta, eps, log_v, f_inf, L, D)
    assert got == pytest.approx(float(mpmath.log10(ref)), rel=1e-12)


# ---------------------------------------------------------------- presets and factors (issue 11)
def _components(pb) -> dict[str, Any]:
    """What each factor is allowed to change, read off the agents the problem builds."""
    rng = np.random.default_rng(0)
    opt = pb.make_agent("optimist", 10, rng)
    ucb = pb.make_agent("ucb1", 10, rng)
    gp = pb.make_agent("gpucb", 10, rng)
    return {
        "bonus_constant": opt.bonus_constant,
        "f_norm": opt.bonus_scale,
        "threshold_delta": opt.threshold_delta,
        "ucb1_schedule": ucb.schedule,
        "gpucb_model": (gp.beta_rule, gp.noise_var),
        "start_state": pb.fixed_start,
    }


def test_presets_and_each_factor_changes_only_its_component():
    from mis_theory.bounds import C_DEV_LOWER, C_DEV_UPPER
    from mis_theory.experiments.lqg import FACTORS, PRESETS, lqg_config, make_lqg_bandit

    assert PRESETS["theory"] == {k: v[0] for k, v in FACTORS.items()}
    assert lqg_config().params["bonus_constant"] == "theorem"  # the default is theory
    base = _components(make_lqg_bandit(lqg_config(arms=6, horizon=10).params))
    assert base == {
        "bonus_constant": C_DEV_LOWER,
        "f_norm": "known",
        "threshold_delta": "schedule",
        "ucb1_schedule": "auer",
        "gpucb_model": ("srinivas", 0.01),
        "start_state": False,
    }
    public = {
        "bonus_constant": C_DEV_UPPER,
        "f_norm": "max_seen",
        "threshold_delta": "constant",
        "ucb1_schedule": "seed",
        "gpucb_model": ("public", 1e-10),
        "start_state": True,
    }
    for factor, (_, value) in FACTORS.items():
        pb = make_lqg_bandit(lqg_config(arms=6, horizon=10, **{factor: value}).params)
        comp = _components(pb)
        changed = {k for k in comp if comp[k] != base[k]}
        assert changed == {factor}, (factor, changed)
        assert comp[factor] == public[factor]
    with pytest.raises(ValueError, match="f_norm"):
        lqg_config(f_norm="largest")


def test_per_run_start_state_and_exact_means_given_it():
    """start_state='per-run': s0 is the first draw of the run's environment stream, every
    episode starts there (episodes reproduced from the same stream), and the regret uses the
    exact arm means given s0; paper_regret is the realised-payoff measure."""
    from mis_theory.experiments.lqg import lqg_config, make_lqg_bandit, paper_regret
    from mis_theory.tasks.lqg import LQG

    cfg = lqg_config(arms=6, horizon=40, start_state="per-run")
    res = run_experiment(cfg, ["ucb1"], runs=2, seed=5, progress=False, validate=False)
    pb = make_lqg_bandit(cfg.params)
    for rec in res.records["ucb1"]:
        env = np.random.default_rng(env_seed_sequence(5, rec.run))
        s0 = float(env.uniform(-4.0, 4.0))
        assert float(rec.extras["s0"][0]) == s0
        task = LQG.seed_1d(start_state=s0)
        agent_rng = np.random.default_rng(agent_seed_sequence(5, "ucb1", rec.run))
        agent = pb.make_agent("ucb1", 40, agent_rng)
        for t in range(40):  # replay: same arms, same payoffs from the fixed start
            arm = agent.select()
            assert arm == rec.arms[t]
            theta = agent.sample_theta(arm, agent_rng)
            f = task.sample_payoff(theta, env)
            assert f == rec.payoffs[t]
            agent.update(arm, theta, f)
        means = task.arm_means(pb.mus, pb.sigmas, tol=1e-9 * task.cost_max).payoff
        gaps = means.max() - means[rec.arms]
        np.testing.assert_allclose(res.regret("ucb1")[rec.run], np.cumsum(gaps), atol=1e-5)
        np.testing.assert_allclose(
            paper_regret(res, "ucb1")[rec.run], np.cumsum(means.max() - rec.payoffs), atol=1e-6
        )
    # the start states differ between runs and from the per-episode means
    assert res.records["ucb1"][0].extras["s0"][0] != res.records["ucb1"][1].extras["s0"][0]


def test_atomic_writes_give_ordinary_file_modes(tmp_path):
    """Results, checkpoints and figures are group/other-readable like any new file (umask
    0o022 here: 0o644), not 0o600 as mkstemp's temporary file would leave them."""
    import stat

    from mis_theory.experiments.checkpoint import atomic_write_text

    old = os.umask(0o022)
    try:
        import mis_theory.experiments.checkpoint as ck

        saved, ck._UMASK = ck._UMASK, None
        try:
            atomic_write_text(tmp_path / "a.json", "{}")
        finally:
            ck._UMASK = saved
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.json").stat().st_mode) == 0o644
