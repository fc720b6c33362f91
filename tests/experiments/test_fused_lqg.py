"""The compiled OPTIMIST-on-LQG loop (mis_theory.experiments._fused_lqg) against the plain loop.

The fused loop is an optimisation, so the only acceptable difference from
``run_agent`` + ``LQG.sample_payoff`` is none: every test compares arms, payoffs, parameters,
played means/stds, the agent's final index, its counters, and the state of the environment
stream afterwards, with ``np.array_equal`` (bit for bit).
"""

from __future__ import annotations

import numpy as np
import pytest

from mis_theory.agents import Optimist, run_agent
from mis_theory.agents.optimist import diagonal_batch
from mis_theory.experiments import _fused_lqg as fused
from mis_theory.experiments.lqg import lqg_config
from mis_theory.experiments.runner import build_problem
from mis_theory.tasks.lqg import LQG


def _plain(agent, task, horizon, a_rng, e_rng):
    return run_agent(agent, lambda th, _r: task.sample_payoff(th, e_rng), horizon, a_rng)


def _assert_same_run(make_agent, task, horizon, seed):
    out = []
    for fn in (fused.play_optimist_fused, _plain):
        agent = make_agent()
        a_rng, e_rng = np.random.default_rng(seed), np.random.default_rng(seed + 1000)
        res = fn(agent, task, horizon, a_rng, e_rng)
        out.append((res, agent, e_rng.random(), a_rng.random()))
    (ra, ga, ea, aa), (rb, gb, eb, ab) = out
    assert np.array_equal(ra.arms, rb.arms)
    assert np.array_equal(ra.payoffs, rb.payoffs)
    assert np.array_equal(ra.thetas, rb.thetas)
    for key in ("means", "stds"):
        assert np.array_equal(ra.extras[key], rb.extras[key])
    assert (ea, aa) == (eb, ab)  # both streams consumed identically
    assert ga.t == gb.t == horizon
    assert np.array_equal(ga.counts, gb.counts)
    assert ga.n_evaluated == gb.n_evaluated
    assert np.array_equal(ga.history, gb.history)
    assert np.array_equal(ga.payoff_history, gb.payoff_history)
    assert np.array_equal(ga.indices(), gb.indices())  # the same state after the run
    assert ga.select() == gb.select()
    return ra


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"bonus_constant": "public", "f_norm": "max-seen", "threshold_delta": "constant"},
        {"learn_std": True, "std_levels": 3, "arms": 24},
        {"eps": 0.5, "delta": 0.05},
    ],
)
def test_fused_equals_plain_loop_on_lqg_configurations(kwargs):
    kw = {"arms": 30, "sigma": 0.15, "horizon": 400, **kwargs}
    pb = build_problem(lqg_config(**kw))
    _assert_same_run(
        lambda: pb.make_agent("optimist", 400, np.random.default_rng(0)), pb.task, 400, 3
    )


def test_fused_equals_plain_with_growing_buffers_and_fixed_start():
    # capacity 16 doubles six times by T = 700: each growth is a step handed back to Python
    arms = diagonal_batch(np.linspace(-1.2, -0.2, 7)[:, None], np.full((7, 1), 0.1**2))
    task = LQG.seed_1d(start_state=2.5)
    _assert_same_run(lambda: Optimist(arms, f_inf=1.0, horizon=16), task, 700, 1)


def test_fused_hands_overflowing_bonus_steps_to_the_agent(monkeypatch):
    # sigma = 5e-4: divergences of ~1e6 nats, finite bonuses overflow (issue 10), so the
    # agent's exact log-index path must take those steps
    calls = []
    real = fused.scalar_lqg_return

    def counting(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(fused, "scalar_lqg_return", counting)  # only the Python steps call it
    arms = diagonal_batch(np.linspace(-1.0, -0.4, 40)[:, None], np.full((40, 1), 5e-4**2))
    _assert_same_run(lambda: Optimist(arms, f_inf=1.0, horizon=300), LQG.seed_1d(), 300, 8)
    assert 0 < len(calls) < 300


def test_fused_payoff_outside_range_raises_like_the_plain_loop():
    arms = diagonal_batch(np.array([[-0.8], [-0.5]]), np.full((2, 1), 0.01))
    task = LQG.seed_1d()
    msgs = []
    for fn in (fused.play_optimist_fused, _plain):
        agent = Optimist(arms, f_inf=0.5, horizon=50)  # payoffs of ~0.9 exceed f_inf
        with pytest.raises(ValueError, match="outside") as err:
            fn(agent, task, 50, np.random.default_rng(0), np.random.default_rng(1))
        msgs.append(str(err.value))
    assert msgs[0] == msgs[1]


def test_scalar_episode_equals_lqg_sample_return():
    task = LQG.seed_1d()
    p = np.array([1.0, 1.0, 0.9, 0.9, 0.1, 4.0, 4.0, 0.99, -4.0, 4.0, task.cost_max, 20.0])
    for seed, th in enumerate(np.linspace(-2.0, 0.5, 9)):
        rng = np.random.default_rng(seed)
        want = task.sample_return(th, rng)
        rng = np.random.default_rng(seed)
        unit = rng.random()
        noise = rng.standard_normal(19)
        assert fused.scalar_lqg_return(th, unit, noise, p) == want


def test_lqg_play_uses_the_fused_loop_and_matches_it_off(monkeypatch):
    pb = build_problem(lqg_config(arms=20, sigma=0.15, horizon=300, start_state="per-run"))
    runs = []
    for flag in ("1", "0"):
        monkeypatch.setenv("MIS_THEORY_FUSED", flag)
        runs.append(
            pb.play(
                "optimist",
                300,
                agent_rng=np.random.default_rng(5),
                env_rng=np.random.default_rng(6),
            )
        )
    assert np.array_equal(runs[0].arms, runs[1].arms)
    assert np.array_equal(runs[0].payoffs, runs[1].payoffs)
    assert np.array_equal(runs[0].mu, runs[1].mu)


def test_fused_supported_refuses_what_it_cannot_reproduce(monkeypatch):
    arms = diagonal_batch(np.array([[-0.8], [-0.5]]), np.full((2, 1), 0.01))
    task = LQG.seed_1d()
    assert fused.fused_supported(Optimist(arms, f_inf=1.0), task)
    assert not fused.fused_supported(Optimist(arms, f_inf=1.0, estimator="martingale"), task)
    assert not fused.fused_supported(Optimist(arms, f_inf=1.0, parallel=True), task)
    used = Optimist(arms, f_inf=1.0)
    used.update(0, np.array([-0.8]), 0.5)
    assert not fused.fused_supported(used, task)
    monkeypatch.setenv("MIS_THEORY_FUSED", "0")
    assert not fused.fused_supported(Optimist(arms, f_inf=1.0), task)
    with pytest.raises(ValueError, match="run_agent"):
        fused.play_optimist_fused(used, task, 5, np.random.default_rng(0), np.random.default_rng(1))
