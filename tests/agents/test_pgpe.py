"""Tests of PGPE (seed Algorithm 2.4): gradient, baseline, Fisher, convergence."""

from __future__ import annotations

import numpy as np
import pytest

from mis_theory.agents.base import run_agent
from mis_theory.agents.pgpe import (
    PGPE,
    SEED_LEARNING_RATES,
    optimal_baseline,
    pgpe_gradient,
    search_learning_rate,
)
from proofs_checks.statistical.binomial import rate_test

THETA_STAR = np.array([0.6, -0.3])
SCALE = 8.0


def quadratic_payoff(theta, rng):
    """Concave payoff 1 - ||theta - theta*||^2 / 8 plus N(0, 0.05^2) noise."""
    th = np.asarray(theta, dtype=float)
    return float(1.0 - np.sum((th - THETA_STAR) ** 2) / SCALE + 0.05 * rng.standard_normal())


def test_gradient_unbiased_against_closed_form():
    r"""E[grad_hat] = grad J(mu) = -2 (mu - theta*) / 8 for the quadratic payoff.

    Vanilla estimator, no baseline (exactly unbiased).  2000 batches of N = 20; tolerance
    5 standard errors per coordinate (false alarm < 1.2e-6 for the two coordinates);
    detects a bias of 5 standard errors (about 0.02 here).
    """
    rng = np.random.default_rng(0)
    mu, sd = np.array([0.0, 0.5]), np.array([0.3, 0.2])
    grads = []
    for _ in range(2000):
        th = mu + sd * rng.standard_normal((20, 2))
        r = np.array([quadratic_payoff(t, rng) for t in th])
        grads.append(pgpe_gradient(th, r, mu, sd, baseline="none", natural=False))
    grads = np.array(grads)
    se = grads.std(axis=0, ddof=1) / np.sqrt(len(grads))
    true = -2.0 * (mu - THETA_STAR) / SCALE
    assert np.all(np.abs(grads.mean(axis=0) - true) < 5 * se)


def test_fisher_information_is_diagonal_closed_form():
    """Monte Carlo E[g g^T] of the scores in (mu, log sigma) equals diag(1/sigma^2, 2).

    2e5 draws; each entry compared within 6 standard errors (false alarm < 1e-7 per entry).
    """
    rng = np.random.default_rng(1)
    mu, sd = np.array([1.0, -2.0]), np.array([0.5, 3.0])
    th = mu + sd * rng.standard_normal((200_000, 2))
    z = (th - mu) / sd
    g = np.concatenate([z / sd, z * z - 1.0], axis=1)
    outer = g[:, :, None] * g[:, None, :]
    fisher = outer.mean(axis=0)
    se = outer.std(axis=0, ddof=1) / np.sqrt(len(g))
    expected = np.diag(np.concatenate([1.0 / sd**2, [2.0, 2.0]]))
    assert np.all(np.abs(fisher - expected) <= 6 * se + 1e-12)


def test_optimal_baseline_reduces_variance():
    """The Zhao et al. baseline gives a far smaller total variance than b = 0 on positive
    payoffs (payoff about 0.94, so b = 0 keeps the large constant term).

    Ratio tr Var(optimal) / tr Var(none) over 1000 batches of N = 20: its mean, measured over
    the independent seeds 2..7, is 0.0047 (spread 0.0002); each variance estimate from 1000
    replicates has relative standard error about sqrt(2/999) = 4.5%, the ratio about 6.5%
    (3e-4). The threshold 0.01 is > 15 of these standard errors above the mean: false alarm
    < 1e-9 (normal approximation). A baseline that reduces the variance less than 100-fold
    is detected: b = 0.5 gives 0.21 (measured, seed 2), within 8% of the former threshold 0.2
    (which it only just failed); b = mean(r) gives 0.005 (nearly optimal here) and passes.
    """
    rng = np.random.default_rng(2)
    mu, sd = np.array([0.0, 0.0]), np.array([0.2, 0.2])
    est = {"none": [], "optimal": []}
    for _ in range(1000):
        th = mu + sd * rng.standard_normal((20, 2))
        r = np.array([quadratic_payoff(t, rng) for t in th])
        for b in est:
            est[b].append(pgpe_gradient(th, r, mu, sd, baseline=b, natural=False))
    tr = {b: np.var(np.array(v), axis=0).sum() for b, v in est.items()}
    assert tr["optimal"] < 0.01 * tr["none"]


def test_optimal_baseline_formula_by_brute_force():
    """b* minimises sum_i ||g_i||^2 (R_i - b)^2 (the trace criterion): check by a fine grid."""
    rng = np.random.default_rng(3)
    g = rng.normal(size=(30, 3))
    r = rng.uniform(size=30)
    grid = np.linspace(-1, 2, 30001)
    crit = ((np.sum(g * g, axis=1)[None, :]) * (r[None, :] - grid[:, None]) ** 2).sum(axis=1)
    assert optimal_baseline(g, r) == pytest.approx(grid[np.argmin(crit)], abs=2e-4)
    bj = optimal_baseline(g, r, componentwise=True)
    for j in range(3):
        cj = ((g[:, j] ** 2)[None, :] * (r[None, :] - grid[:, None]) ** 2).sum(axis=1)
        assert bj[j] == pytest.approx(grid[np.argmin(cj)], abs=2e-4)


# Behaviour claims below are "a run succeeds with probability >= 1 - P0", checked on R seeded
# independent runs (SeedSequence(seed).spawn(R)) by the exact one-sided binomial test of
# H0: failure rate <= P0 (proofs_checks.statistical.binomial.rate_test, false alarm 1e-3).
R_RUNS, P0 = 40, 0.05  # critical count 8 failures; detects a failure rate >= 0.277 w.p. 0.9


def _assert_failure_rate(failed, what):
    test = rate_test(int(np.sum(failed)), len(failed), P0, false_alarm=1e-3)
    assert test.k_crit == 8 and test.min_detectable == pytest.approx(0.277, abs=1e-3)
    assert not test.reject, f"{what}: {test.summary()}"


@pytest.mark.parametrize("natural", [True, False])
def test_pgpe_climbs_concave_quadratic(natural):
    """From mu_0 = 0, PGPE reaches theta* within 0.1 after 3000 episodes (N = 10), and the
    mean distance over the last 50 updates is below 1/4 of the initial one.

    A run fails if either does not hold. 40 seeded runs, exact one-sided binomial test of
    H0: failure rate <= 0.05 (false alarm <= 1e-3; rejects at >= 8 failures); a failure rate
    >= 0.277 is detected with probability >= 0.9 (a PGPE that does not climb fails every run).
    Pilot (40 other seeds): natural 1/40 failures (final distance 0.108), vanilla 0/40.
    (Was: one seed, no error rate.)
    """
    failed = []
    for ss in np.random.SeedSequence(4).spawn(R_RUNS):
        agent = PGPE(
            [0.0, 0.0],
            [0.2, 0.2],
            learning_rate=1.0 if natural else 0.05,
            batch_size=10,
            natural=natural,
        )
        run_agent(agent, quadratic_payoff, 3000, np.random.default_rng(ss))
        d = np.linalg.norm(agent.mean_history - THETA_STAR, axis=1)
        ok = np.linalg.norm(agent.mean - THETA_STAR) < 0.1 and d[-50:].mean() < 0.25 * d[0]
        failed.append(not ok)
    _assert_failure_rate(failed, f"PGPE natural={natural} climb")


def test_pgpe_learns_std_down_near_optimum():
    """Started at theta* with std 0.5, learn_std PGPE (4000 episodes, N = 20) ends with both
    stds below 0.25 and the mean within 0.15 of theta*.

    A run fails if either does not hold. 40 seeded runs, same binomial design as above
    (H0: failure rate <= 0.05; false alarm <= 1e-3; detects a rate >= 0.277 w.p. 0.9).
    Pilot (40 other seeds): 0/40 failures. (Was: one seed, no error rate.)
    """
    failed = []
    for ss in np.random.SeedSequence(5).spawn(R_RUNS):
        agent = PGPE(
            THETA_STAR.copy(), [0.5, 0.5], learning_rate=0.5, batch_size=20, learn_std=True
        )
        run_agent(agent, quadratic_payoff, 4000, np.random.default_rng(ss))
        ok = np.all(agent.std < 0.25) and np.linalg.norm(agent.mean - THETA_STAR) < 0.15
        failed.append(not ok)
    _assert_failure_rate(failed, "PGPE learn_std")


def test_bounds_projection_and_tokens():
    agent = PGPE(
        [0.0, 0.0], 0.1, learning_rate=3.0, batch_size=2, bounds=[[-0.1, 0.1], [-0.1, 0.1]]
    )
    res = run_agent(agent, quadratic_payoff, 200, np.random.default_rng(6))
    assert np.all(np.abs(agent.mean_history) <= 0.1 + 1e-15)
    # the token advances once per batch of 2 episodes
    np.testing.assert_array_equal(res.arms, np.repeat(np.arange(100), 2))
    assert res.extras["means"].shape == (200, 2)
    with pytest.raises(ValueError, match="stale"):
        agent.update(0, np.zeros(2), 0.5)


def test_reproducible_by_seed():
    def run(seed):
        agent = PGPE([0.0, 0.0], [0.2, 0.2], learning_rate=1.0, batch_size=5)
        return run_agent(agent, quadratic_payoff, 300, np.random.default_rng(seed)).payoffs

    np.testing.assert_array_equal(run(7), run(7))
    assert not np.array_equal(run(7), run(8))


def test_search_learning_rate_prefers_useful_rate():
    best, scores = search_learning_rate(
        lambda lr: PGPE([0.0, 0.0], [0.2, 0.2], learning_rate=lr, batch_size=10),
        quadratic_payoff,
        600,
        rates=(1.0, 0.001),
        runs=2,
        seed=0,
    )
    assert best == 1.0 and scores[1.0] > scores[0.001]
    assert SEED_LEARNING_RATES == (3.0, 2.0, 1.0, 0.1, 0.01, 0.001)


def test_validation():
    with pytest.raises(ValueError, match="learning_rate"):
        PGPE([0.0], 1.0, learning_rate=0.0)
    with pytest.raises(ValueError, match="baseline"):
        PGPE([0.0], 1.0, learning_rate=1.0, baseline="bogus")
    with pytest.raises(ValueError, match="std"):
        PGPE([0.0], -1.0, learning_rate=1.0)
    with pytest.raises(ValueError, match="bounds"):
        PGPE([0.0], 1.0, learning_rate=1.0, bounds=[[1.0, 0.0]])
