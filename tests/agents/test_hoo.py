"""Tests of HOO (Bubeck et al. 2011; seed Algorithm 3.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from mis_theory.agents.base import run_agent
from mis_theory.agents.hoo import HOO
from proofs_checks.statistical.binomial import rate_test

X1 = 0.3701
X2 = np.array([0.62, 0.27])


def mu1(x):
    return 0.9 - 1.5 * abs(float(x[0]) - X1)


def mu2(x):
    return 0.9 - 2.0 * float(np.linalg.norm(np.asarray(x) - X2))


def bernoulli(mu):
    def pay(theta, rng):
        return float(rng.random() < max(0.0, mu(theta)))

    return pay


def test_b_values_match_independent_recursion():
    """U (3.9) and B (3.10) recomputed from the raw history by plain recursion."""
    agent = HOO([[0.0, 1.0], [0.0, 2.0]], nu1=0.7, rho=0.6, rng=np.random.default_rng(0))
    rng = np.random.default_rng(1)
    res = run_agent(agent, bernoulli(lambda x: 0.5 + 0.2 * x[0] - 0.1 * x[1]), 60, rng)
    t = len(res.arms)
    parent = agent._parent[: agent._n]
    depth = agent._depth[: agent._n]
    children = agent._child[: agent._n]

    def in_subtree(node, root):
        while node >= 0:
            if node == root:
                return True
            node = int(parent[node])
        return False

    def b_value(k):
        visits = [r for a, r in zip(res.arms, res.payoffs, strict=True) if in_subtree(int(a), k)]
        if not visits:
            return math.inf
        n = len(visits)
        u = sum(visits) / n + math.sqrt(2 * math.log(t) / n) + 0.7 * 0.6 ** int(depth[k])
        if children[k, 0] < 0:
            return min(u, math.inf)
        return min(u, max(b_value(int(children[k, 0])), b_value(int(children[k, 1]))))

    played = np.flatnonzero(agent._count[: agent._n] > 0)
    ours = agent.indices()
    ref = np.array([b_value(int(k)) for k in played])
    np.testing.assert_allclose(ours, ref, rtol=1e-12)


def test_dyadic_longest_side_split():
    """Every split halves the longest side (first axis on ties), seed Remark 3.1.1."""
    agent = HOO([[0.0, 4.0], [0.0, 1.0]], arm_choice="centre", relative_split=False)
    for _ in range(40):
        k = agent.select()
        agent.update(k, agent.sample_theta(k, np.random.default_rng(0)), 0.5)
    n_checked = 0
    for k in range(agent._n):
        c0, c1 = agent._child[k]
        if c0 < 0:
            continue
        width = agent._hi[k] - agent._lo[k]
        axis = int(np.flatnonzero(width == width.max())[0])
        mid = 0.5 * (agent._lo[k, axis] + agent._hi[k, axis])
        assert agent._hi[c0, axis] == mid and agent._lo[c1, axis] == mid
        other = [j for j in range(2) if j != axis]
        np.testing.assert_array_equal(agent._lo[c0, other], agent._lo[k, other])
        np.testing.assert_array_equal(agent._hi[c1, other], agent._hi[k, other])
        n_checked += 1
    assert n_checked >= 10
    lo, hi, visits = agent.cells()
    assert visits.max() == 40
    widths = {tuple(w) for w in np.round(hi - lo, 12)}
    assert {(4.0, 1.0), (2.0, 1.0), (1.0, 1.0), (0.5, 1.0)} <= widths


def test_relative_split_alternates_on_a_long_box():
    """With relative_split (default) the box [-1, 1] x [0, 20] is cut like the unit square."""
    agent = HOO([[-1.0, 1.0], [0.0, 20.0]], arm_choice="centre")
    for _ in range(7):
        k = agent.select()
        agent.update(k, agent.sample_theta(k, np.random.default_rng(0)), 0.5)
    c0, c1 = agent._child[0]
    np.testing.assert_array_equal(agent._hi[c0], [0.0, 20.0])  # first cut: axis 0 (a tie)
    gc = agent._child[c0, 0]
    np.testing.assert_array_equal(agent._hi[gc], [0.0, 10.0])  # then axis 1


# Behaviour claims are checked on R_RUNS seeded independent runs (SeedSequence(seed).spawn(R),
# one child stream for the agent and one for the payoffs) by exact one-sided binomial tests of
# H0: failure rate <= p0 (proofs_checks.statistical.binomial.rate_test, false alarm 1e-3 each).
# Two designs, because the conditions differ in how often a correct HOO misses them:
#   ROBUST, p0 = 1e-4: every run must pass (critical count 1; false alarm
#       1 - (1 - 1e-4)^10 = 1.0e-3); a failure rate >= 0.206 is detected w.p. 0.9.
#   CONCENTRATION, p0 = 0.2: a correct HOO misses these thresholds in about 1 run in 8 (pilot
#       on 16 other seeds: 2/16 for each problem, the 1-D misses at median distance 0.050 and
#       0.054), so rejecting at >= 7/10 failures (false alarm 8.6e-4); a failure rate >= 0.81
#       is detected w.p. 0.9 (a HOO that does not concentrate fails every run).
R_RUNS = 10
P0_ROBUST, P0_CONC = 1e-4, 0.2


def _check_rate(failed, p0, k_crit, what):
    test = rate_test(int(np.sum(failed)), len(failed), p0, false_alarm=1e-3)
    assert test.k_crit == k_crit, test.summary()
    assert not test.reject, f"{what}: {test.summary()}"


def test_hoo_1d_regret_sublinear():
    """Bernoulli rewards, mean 0.9 - 1.5 |x - 0.3701| on [0, 1], 3000 rounds.

    ROBUST (all 10 runs, H0 rate <= 1e-4, false alarm 1e-3, detects >= 0.206): over an
    8-fold longer horizon the regret grows by less than 8^0.85 = 5.9 (a linear regret grows
    by 8), and the regret is far below half that of uniform play (expected gap 0.35).
    CONCENTRATION (H0 rate <= 0.2, reject at >= 7/10 failures, false alarm 8.6e-4, detects
    >= 0.81): the median distance of the last 500 arms to the maximiser is < 0.05.
    (Was: one seed, no error rate.) Pilot, 16 other seeds: 0/16 and 2/16 failures.
    """
    robust, conc = [], []
    for ss in np.random.SeedSequence(0).spawn(R_RUNS):
        s_agent, s_pay = ss.spawn(2)
        agent = HOO([[0.0, 1.0]], nu1=1.5, rng=np.random.default_rng(s_agent))
        res = run_agent(agent, bernoulli(mu1), 3000, np.random.default_rng(s_pay))
        regret = np.cumsum([0.9 - mu1(x) for x in res.thetas])
        robust.append(not (regret[2999] / regret[374] < 8**0.85 and regret[2999] < 0.35 * 1500))
        conc.append(not np.median(np.abs(res.thetas[-500:, 0] - X1)) < 0.05)
    _check_rate(robust, P0_ROBUST, 1, "HOO 1-D sublinear regret")
    _check_rate(conc, P0_CONC, 7, "HOO 1-D concentration at the maximiser")


def test_hoo_2d_finds_maximiser():
    """2-D cone 0.9 - 2 ||x - x*|| on [0, 1]^2, Bernoulli rewards, nu1 = 1, 3000 rounds.

    (nu1 = 1 is below the worst-case diameter bound 2 sqrt(2) of the theory, and explores
    less.)  ROBUST (all 10 runs, H0 rate <= 1e-4, false alarm 1e-3, detects >= 0.206):
    regret grows by less than 8^0.85 over an 8-fold horizon, and the median of the last
    1000 arms lies within 0.05 of the maximiser. CONCENTRATION (H0 rate <= 0.2, reject at
    >= 7/10 failures, false alarm 8.6e-4, detects >= 0.81): the mean gap of the last 1000
    rounds is below 0.6 times that of the first 1000. (Was: one seed, no error rate.)
    Pilot, 16 other seeds: 0/16 and 2/16 failures.
    """
    robust, conc = [], []
    for ss in np.random.SeedSequence(7).spawn(R_RUNS):
        s_agent, s_pay = ss.spawn(2)
        agent = HOO([[0.0, 1.0], [0.0, 1.0]], nu1=1.0, rng=np.random.default_rng(s_agent))
        res = run_agent(agent, bernoulli(mu2), 3000, np.random.default_rng(s_pay))
        gaps = np.array([0.9 - mu2(x) for x in res.thetas])
        regret = np.cumsum(gaps)
        near = np.linalg.norm(np.median(res.thetas[-1000:], axis=0) - X2) < 0.05
        robust.append(not (regret[2999] / regret[374] < 8**0.85 and near))
        conc.append(not gaps[-1000:].mean() < 0.6 * gaps[:1000].mean())
    _check_rate(robust, P0_ROBUST, 1, "HOO 2-D sublinear regret / median at the maximiser")
    _check_rate(conc, P0_CONC, 7, "HOO 2-D late gap below 0.6 x early gap")


def test_path_update_variant_and_hyperpolicy_sampling():
    """Path-update variant with a Gaussian hyperpolicy: the played means stay in the box and
    the thetas are N(x_t, diag std^2) around them. Sampling check: per coordinate
    sum((theta - x_t)^2 / std^2) ~ chi^2(200), accepted between its 2.5e-4 and 1 - 2.5e-4
    quantiles (two coordinates, two tails: false alarm 1e-3). A std scaled by >= 1.39 or
    <= 0.72 is detected with probability >= 0.999 (a theta equal to x_t gives 0)."""
    agent = HOO(
        [[-1.0, 1.0], [0.0, 20.0]], std=[0.15, 3.0], update="path", rng=np.random.default_rng(3)
    )
    res = run_agent(agent, bernoulli(lambda th: 0.5), 200, np.random.default_rng(4))
    assert res.extras["stds"].shape == (200, 2)
    np.testing.assert_allclose(res.extras["stds"], np.tile([0.15, 3.0], (200, 1)))
    means = res.extras["means"]
    assert np.all(
        (means[:, 0] >= -1) & (means[:, 0] <= 1) & (means[:, 1] >= 0) & (means[:, 1] <= 20)
    )
    np.testing.assert_allclose(means, agent.arms_played)
    # thetas are drawn around the means with the stated std (was: std == 3.0 +- 20%,
    # second coordinate only, no error rate)
    chi2 = np.sum(((res.thetas - means) / np.array([0.15, 3.0])) ** 2, axis=0)
    lo, hi = stats.chi2.ppf(2.5e-4, 200), stats.chi2.isf(2.5e-4, 200)
    assert np.all((chi2 > lo) & (chi2 < hi)), chi2


def test_reproducible_by_seed():
    def run(seed):
        agent = HOO([[0.0, 1.0]], rng=np.random.default_rng(seed))
        return run_agent(agent, bernoulli(mu1), 200, np.random.default_rng(seed + 1)).thetas

    np.testing.assert_array_equal(run(5), run(5))


def test_validation():
    with pytest.raises(ValueError, match="bounds"):
        HOO([[1.0, 0.0]], rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="rho"):
        HOO([[0.0, 1.0]], rho=1.5, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        HOO([[0.0, 1.0]])
    agent = HOO([[0.0, 1.0]], arm_choice="centre")
    k = agent.select()
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        agent.update(k, np.zeros(1), 2.0)
    with pytest.raises(ValueError, match="pending"):
        agent.update(k + 5, np.zeros(1), 0.5)
