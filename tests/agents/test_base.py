"""The agent contract and the generic interaction loop ``run_agent``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mis_theory.agents import GPUCB, UCB1, Agent, Optimist, Optimist2, RunResult, run_agent
from mis_theory.agents.optimist import diagonal_batch


def _arms(k=5):
    return diagonal_batch(np.linspace(-1, 1, k)[:, None], np.full((k, 1), 0.09))


def _pay(theta, rng):
    return float(np.clip(1 - theta[0] ** 2 + 0.1 * rng.normal(), 0.0, 1.0))


@pytest.mark.parametrize(
    "make",
    [
        lambda: Optimist(_arms(), f_inf=1.0),
        lambda: UCB1(_arms()),
        lambda: GPUCB(_arms(), length_scale=0.5),
        lambda: Optimist2([-1.0], [1.0], f_inf=1.0, kappa=2, fixed_std=0.3),
    ],
)
def test_contract(make):
    agent = make()
    assert isinstance(agent, Agent)
    res = run_agent(agent, _pay, 30, np.random.default_rng(0))
    assert isinstance(res, RunResult)
    assert res.arms.shape == (30,) and res.payoffs.shape == (30,) and res.thetas.shape == (30, 1)
    assert np.array_equal(agent.history, res.arms)
    assert np.array_equal(agent.payoff_history, res.payoffs)
    assert agent.t == 30
    idx = agent.indices()
    assert idx.shape == (agent.n_arms,) and not np.isnan(idx).any()
    a = agent.select()
    assert isinstance(a, int) and 0 <= a < agent.n_arms
    assert res.extras["means"].shape == (30, 1) and np.all(res.extras["stds"] > 0)


def test_optimist2_arms_are_the_current_grid():
    agent = Optimist2([-1.0, -1.0], [1.0, 1.0], f_inf=1.0, kappa=2, fixed_std=0.3, horizon=50)
    run_agent(agent, lambda th, rng: float(np.exp(-th @ th)), 30, np.random.default_rng(1))
    tau = math.ceil(30**0.5)  # 30 is not a perfect square
    assert agent.tau == tau and agent.n_arms == tau**2 and agent.arms.n == tau**2
    np.testing.assert_allclose(agent.arms.means, agent.grid_points(), rtol=0, atol=0)


def test_parallel_run_identical_to_serial():
    arms = _arms(40)
    runs = [
        run_agent(Optimist(arms, f_inf=1.0, parallel=p), _pay, 120, np.random.default_rng(3))
        for p in (False, True)
    ]
    assert np.array_equal(runs[0].arms, runs[1].arms)
    assert np.array_equal(runs[0].payoffs, runs[1].payoffs)


def test_run_agent_validation():
    with pytest.raises(TypeError, match="rng"):
        run_agent(UCB1(_arms()), _pay, 3, rng=0)
    with pytest.raises(ValueError, match="horizon"):
        run_agent(UCB1(_arms()), _pay, 0, np.random.default_rng(0))
    with pytest.raises(TypeError, match="rng"):
        UCB1(n_arms=2, rng=1)
    with pytest.raises(ValueError, match="n_arms"):
        UCB1(_arms(), n_arms=3)
    with pytest.raises(ValueError, match="no hyperpolicy"):
        UCB1(n_arms=2).sample_theta(0, np.random.default_rng(0))
