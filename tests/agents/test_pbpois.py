"""Tests of PB-POIS (Metelli et al. 2018): surrogate, gradient, convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mis_theory.agents.base import run_agent
from mis_theory.agents.pbpois import PBPOIS, pbpois_surrogate, pbpois_surrogate_gradient
from proofs_checks.statistical.binomial import rate_test

THETA_STAR = np.array([0.6, -0.3])


def payoff(theta, rng):
    th = np.asarray(theta, dtype=float)
    return float(1.0 - np.sum((th - THETA_STAR) ** 2) / 8.0 + 0.05 * rng.standard_normal())


def exact_j(mu, sd):
    return 1.0 - (np.sum((np.asarray(mu) - THETA_STAR) ** 2) + np.sum(np.asarray(sd) ** 2)) / 8.0


def test_is_part_unbiased_for_target_mean():
    """E[(1/N) sum w R] under nu_mu equals J(mu') in closed form (lambda = 0).

    4000 batches of N = 25, |mu' - mu| within 1 sigma (finite variance of the weights);
    tolerance 5 standard errors (false alarm < 6e-7); detects a bias of about 0.01.
    """
    rng = np.random.default_rng(0)
    mu, sd = np.array([0.0, 0.0]), np.array([0.3, 0.3])
    target = np.array([0.2, -0.1])
    vals = []
    for _ in range(4000):
        th = mu + sd * rng.standard_normal((25, 2))
        r = np.array([payoff(t, rng) for t in th])
        vals.append(pbpois_surrogate(target, th, r, mu, sd, lam=0.0))
    vals = np.array(vals)
    se = vals.std(ddof=1) / math.sqrt(len(vals))
    assert abs(vals.mean() - exact_j(target, sd)) < 5 * se


def test_surrogate_at_behaviour_and_penalty():
    rng = np.random.default_rng(1)
    mu, sd = np.array([0.1, 0.2]), np.array([0.2, 0.5])
    th = mu + sd * rng.standard_normal((16, 2))
    r = rng.uniform(size=16)
    # at mu' = mu: weights 1, d_2 = 1
    assert pbpois_surrogate(mu, th, r, mu, sd, 2.0) == pytest.approx(r.mean() - 2.0 / 4.0)
    # the penalty uses d_2 = exp(sum dmu^2 / sigma^2) (independent closed form)
    new = mu + np.array([0.1, -0.2])
    w = np.exp(-0.5 * np.sum(((th - new) / sd) ** 2 - ((th - mu) / sd) ** 2, axis=1))
    d2 = math.exp(np.sum((new - mu) ** 2 / sd**2))
    ref = np.mean(w * r) - 1.5 * math.sqrt(d2 / 16)
    assert pbpois_surrogate(new, th, r, mu, sd, 1.5) == pytest.approx(ref, rel=1e-12)


def test_gradient_matches_finite_differences():
    rng = np.random.default_rng(2)
    mu, sd = np.array([0.1, 0.2]), np.array([0.2, 0.5])
    th = mu + sd * rng.standard_normal((30, 2))
    r = rng.uniform(size=30)
    x = mu + np.array([0.05, -0.1])
    h = 1e-6
    for est in ("is", "sn"):
        g = pbpois_surrogate_gradient(x, th, r, mu, sd, 0.7, natural=False, estimator=est)
        fd = np.array(
            [
                (pbpois_surrogate(x + h * e, th, r, mu, sd, 0.7, estimator=est)
                 - pbpois_surrogate(x - h * e, th, r, mu, sd, 0.7, estimator=est)) / (2 * h)
                for e in np.eye(2)
            ]
        )  # fmt: skip
        np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-8)
        gn = pbpois_surrogate_gradient(x, th, r, mu, sd, 0.7, natural=True, estimator=est)
        np.testing.assert_allclose(gn, sd**2 * g, rtol=1e-12)


def test_offline_step_increases_surrogate_and_shrinks_with_lambda():
    rng = np.random.default_rng(3)
    sd = np.array([0.2, 0.2])
    steps = {}
    for delta in (0.9, 0.2, 0.01):
        agent = PBPOIS([0.0, 0.0], sd, delta=delta, batch_size=40)
        run_agent(agent, payoff, 40, np.random.default_rng(3))
        steps[delta] = np.linalg.norm(agent.mean_history[1] - agent.mean_history[0])
        # the accepted point is at least as good as staying put (value at mu' = mu)
        assert (
            agent.surrogate_history[0]
            >= np.mean(agent.payoff_history) - agent.lam / math.sqrt(40) - 1e-12
        )
    assert steps[0.9] > steps[0.2] > steps[0.01] > 0
    del rng


def test_pbpois_climbs_concave_quadratic():
    """Self-normalised PB-POIS reaches theta* within 0.1 in 3000 episodes; the plain-IS
    surrogate drifts away, ending > 0.5 from theta* (the reason for the default, see the
    module docstring).

    8 seeded runs (SeedSequence(4).spawn(8)), each running both estimators on the same payoff
    stream; exact one-sided binomial tests (proofs_checks.statistical.binomial.rate_test):
    self-normalised: every run must reach theta* (H0: failure rate <= 1.25e-4, critical
    count 1, false alarm 1 - (1 - 1.25e-4)^8 = 1.0e-3; a failure rate >= 0.25 is detected
    w.p. 0.9). Plain IS: a drift that stays within 0.5 counts as a miss; a correct plain-IS
    agent misses about 1 run in 12 (pilot, 12 other seeds: 1/12, distance 0.38), so H0: miss
    rate <= 0.15, rejected at >= 6/8 misses (false alarm 2.4e-4); a miss rate >= 0.85 (an
    estimator that does not drift) is detected w.p. 0.9. Pilot for self-normalised: 0/12.
    (Was: one seed, no error rate.)
    """
    sn_failed, is_missed = [], []
    for ss in np.random.SeedSequence(4).spawn(8):
        agent = PBPOIS([0.0, 0.0], [0.2, 0.2], delta=0.5, batch_size=20)
        run_agent(agent, payoff, 3000, np.random.default_rng(ss))
        sn_failed.append(not np.linalg.norm(agent.mean - THETA_STAR) < 0.1)
        plain = PBPOIS([0.0, 0.0], [0.2, 0.2], delta=0.5, batch_size=20, estimator="is")
        run_agent(plain, payoff, 3000, np.random.default_rng(ss))
        is_missed.append(not np.linalg.norm(plain.mean - THETA_STAR) > 0.5)
    sn = rate_test(int(np.sum(sn_failed)), 8, 1.25e-4, false_alarm=1e-3)
    assert sn.k_crit == 1 and not sn.reject, f"self-normalised climb: {sn.summary()}"
    plain_test = rate_test(int(np.sum(is_missed)), 8, 0.15, false_alarm=1e-3)
    assert plain_test.k_crit == 6 and not plain_test.reject, f"plain IS: {plain_test.summary()}"


def test_bounds_and_reproducibility():
    def run(seed):
        agent = PBPOIS([0.0, 0.0], 0.2, batch_size=10, bounds=[[-0.2, 0.2], [-0.2, 0.2]])
        res = run_agent(agent, payoff, 300, np.random.default_rng(seed))
        return agent, res

    a1, r1 = run(5)
    a2, r2 = run(5)
    np.testing.assert_array_equal(r1.payoffs, r2.payoffs)
    assert np.all(np.abs(a1.mean_history) <= 0.2 + 1e-15)
    assert a1.mean[0] > 0.1 and a1.mean[1] < 0.0  # moved towards theta* = (0.6, -0.3)


def test_validation():
    with pytest.raises(ValueError, match="delta"):
        PBPOIS([0.0], 1.0, delta=1.5)
    with pytest.raises(ValueError, match="batch_size"):
        PBPOIS([0.0], 1.0, batch_size=0)
