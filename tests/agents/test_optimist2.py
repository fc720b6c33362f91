"""OPTIMIST2 (seed Algorithm 4.2): adaptive cell-centre grid, cached density columns."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest

from mis_theory.agents import Optimist2, run_agent
from mis_theory.agents.optimist import _reappears, diagonal_batch
from mis_theory.bounds import exploration_bonus, log_inv_delta_discretized
from mis_theory.estimators import adaptive_threshold, truncated_balance_heuristic
from mis_theory.mixture import log_harmonic_mean_bound
from mis_theory.renyi import renyi_divergence_matrix


def _ceil_root_bruteforce(t: int, kappa: int) -> int:
    r = 1
    while r**kappa < t:
        r += 1
    return r


def _grid(lo, hi, tau):
    """Independent cell-centre grid: lo + (hi - lo) (i + 1/2) / tau on every axis."""
    axes = [lo[i] + (hi[i] - lo[i]) * (np.arange(tau) + 0.5) / tau for i in range(len(lo))]
    return np.array(list(itertools.product(*axes)))


def _to_gauss(points, n_mean, fixed_std):
    if fixed_std is None:
        return points[:, :n_mean], np.exp(2 * points[:, n_mean:])
    return points, np.full(points.shape, fixed_std**2)


def _payoff(theta, rng):
    return float(np.exp(-np.sum((theta + 0.4) ** 2)) * rng.uniform(0.6, 1.0))


@pytest.mark.parametrize(
    ("lo", "hi", "kappa", "fixed_std", "eps"),
    [
        # (mean, log-std) box, std ratio exp(0.3) = 1.35 < sqrt(2)
        (np.array([-1.0, math.log(0.3)]), np.array([1.0, math.log(0.3) + 0.3]), 2, None, 1.0),
        # two means with a fixed std, eps = 1/2
        (np.array([-1.0, -1.0]), np.array([1.0, 0.5]), 2, 0.4, 0.5),
    ],
)
def test_cached_columns_and_index_equal_full_recomputation(lo, hi, kappa, fixed_std, eps):
    """At every step: grid = cell centres with tau_t = ceil(t^(1/kappa)); cached density
    columns = recomputed log-densities; index = slow reference from library formulas."""
    delta, f_inf, T = 0.2, 1.0, 40
    agent = Optimist2(
        lo, hi, f_inf=f_inf, kappa=kappa, delta=delta, eps=eps, fixed_std=fixed_std, horizon=T
    )
    n_mean = agent.n_mean
    d = lo.size
    rng = np.random.default_rng(7)
    thetas, beh = [], []
    pays = []
    for step in range(T):
        if step:
            t = step
            tau = _ceil_root_bruteforce(t, kappa)
            assert agent.tau == tau
            pts = _grid(lo, hi, tau)
            np.testing.assert_allclose(agent.grid_points(), pts, rtol=0, atol=1e-15)
            grid = diagonal_batch(*_to_gauss(pts, n_mean, fixed_std))
            th = np.array(thetas)
            log_p = grid.logpdf(th)  # (K, t)
            np.testing.assert_allclose(agent.log_density_columns().T, log_p, rtol=0, atol=1e-11)
            uniq, inv = np.unique(np.array(beh), axis=0, return_inverse=True)
            counts = np.bincount(inv.ravel(), minlength=len(uniq))
            behaviours = diagonal_batch(*_to_gauss(uniq, n_mean, fixed_std))
            log_q = behaviours.logpdf(th)
            np.testing.assert_allclose(
                agent.mixture_density(),
                np.log(np.exp(log_q).T @ (counts / t)),
                rtol=0,
                atol=1e-12,
            )
            D = renyi_divergence_matrix(grid, behaviours, 1 + eps)
            log_d = log_harmonic_mean_bound(D, counts / t)
            L = log_inv_delta_discretized(t, d, kappa, delta)
            M = adaptive_threshold(t, np.exp(log_d), eps, math.exp(-L))
            mu = truncated_balance_heuristic(log_p, log_q, counts, pays, M)
            ref = mu + exploration_bonus(np.exp(log_d), t, L, eps, f_inf)
            np.testing.assert_allclose(agent.indices(), ref, rtol=1e-12, atol=0)
            assert agent.select() == int(np.argmax(ref))
        arm = agent.select()
        beh.append(agent.grid_points()[arm])
        theta = agent.sample_theta(arm, rng)
        pay = _payoff(theta, rng)
        agent.update(arm, theta, pay)
        thetas.append(theta)
        pays.append(pay)
    # columns of points shared between grids (tau = 1 -> 3 -> 5, tau = 2 -> 6) were reused
    taus = sorted({_ceil_root_bruteforce(t, kappa) for t in range(1, T + 1)})
    assert agent.n_reused_columns > 0
    assert agent.n_new_columns < sum(tau**d for tau in taus)


def test_reappearance_rule_matches_bruteforce():
    """A cell centre of the tau-grid is a centre of the tau'-grid iff 2 tau'/q is odd."""
    for tau in range(1, 8):
        for i in range(tau):
            key = (Fraction(2 * i + 1, 2 * tau),)
            for tau2 in range(tau + 1, 30):
                brute = key[0] in {Fraction(2 * j + 1, 2 * tau2) for j in range(tau2)}
                assert _reappears(key, tau2 - 1, tau2) == brute


def test_std_box_validation():
    """sigma_P < sqrt(alpha/(alpha-1)) sigma_Q over the whole box (erratum to seed 5.1.2)."""
    s0 = 0.2
    # the seed's suggested box [sigma0, 2 sigma0] violates Assumption 4.4.1 at eps = 1
    with pytest.raises(ValueError, match="std ratio"):
        Optimist2([-1, math.log(s0)], [1, math.log(2 * s0)], f_inf=1.0)
    with pytest.raises(ValueError, match="std ratio"):
        Optimist2([-1, math.log(s0)], [1, math.log(math.sqrt(2) * s0)], f_inf=1.0)
    Optimist2([-1, math.log(s0)], [1, math.log(1.4 * s0)], f_inf=1.0)
    # eps = 1/2 (alpha = 3/2) allows ratios up to sqrt(3)
    Optimist2([-1, math.log(s0)], [1, math.log(1.7 * s0)], f_inf=1.0, eps=0.5)
    with pytest.raises(ValueError, match="even dimension"):
        Optimist2([-1, 0, 0], [1, 1, 0.1], f_inf=1.0)
    with pytest.raises(ValueError, match="lo < hi"):
        Optimist2([1.0], [1.0], f_inf=1.0, fixed_std=0.1)
    with pytest.raises(ValueError, match="kappa"):
        Optimist2([0.0], [1.0], f_inf=1.0, fixed_std=0.1, kappa=0.5)


def test_finds_good_region_and_is_deterministic():
    """1-D means in [-1, 1], fixed std 0.15, payoff peaked at -0.4: late pulls are near it.

    Deterministic check of a fixed seed (no statistical claim); smallest violation detected:
    a policy whose last 100 pulls have a median mean further than 0.3 from the optimum.
    """
    runs = []
    for _ in range(2):
        agent = Optimist2([-1.0], [1.0], f_inf=1.0, kappa=2, fixed_std=0.15, horizon=400)
        runs.append(run_agent(agent, _payoff, 400, np.random.default_rng(11)))
    assert np.array_equal(runs[0].extras["means"], runs[1].extras["means"])
    late = runs[0].extras["means"][-100:, 0]
    assert abs(np.median(late) + 0.4) < 0.3


def test_custom_initial_point_then_cell_centres():
    agent = Optimist2([-1.0], [1.0], f_inf=1.0, kappa=2, fixed_std=0.2, initial_point=[0.7])
    assert agent.select() == 0
    np.testing.assert_array_equal(agent.grid_points(), [[0.7]])
    mean, std = agent.arm_parameters(0)
    assert mean[0] == 0.7 and std[0] == pytest.approx(0.2, rel=1e-15)
    agent.update(0, np.array([0.65]), 0.4)
    # t = 1: tau_1 = 1, the single cell centre; the x0 column is not reused
    np.testing.assert_array_equal(agent.grid_points(), [[0.0]])
    log_p = diagonal_batch(np.array([[0.0]]), np.array([[0.04]])).logpdf(np.array([[0.65]]))
    np.testing.assert_allclose(agent.log_density_columns(), log_p.T, rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match="initial_point"):
        Optimist2([-1.0], [1.0], f_inf=1.0, fixed_std=0.2, initial_point=[1.5])


@pytest.mark.parametrize(
    ("lo", "hi", "kappa", "fixed_std"),
    [
        (np.array([-1.0, -1.0]), np.array([1.0, 0.5]), 2, 0.3),
        (np.array([-1.0, math.log(0.3)]), np.array([1.0, math.log(0.3) + 0.3]), 2, None),
    ],
)
def test_branch_and_bound_select_equals_argmax_of_full_index(lo, hi, kappa, fixed_std):
    """select() (branch and bound, bounds carried across regrids) == argmax(indices()).

    ``lazy`` only calls select(); ``full`` receives the same samples and computes the whole
    index.  The bound is exact in real arithmetic, so any disagreement is a bug; the pruning
    assertion detects a bound that never prunes (at most 60 % of the K_t evaluations).
    """
    kw = dict(f_inf=1.0, kappa=kappa, fixed_std=fixed_std, horizon=16)
    lazy, full = Optimist2(lo, hi, **kw), Optimist2(lo, hi, **kw)
    rng = np.random.default_rng(21)
    possible = 0
    for _ in range(400):
        arm = lazy.select()
        if full.t:
            assert arm == int(np.argmax(full.indices()))
            possible += full.n_arms
        theta = lazy.sample_theta(arm, rng)
        pay = _payoff(theta, rng)
        lazy.update(arm, theta, pay)
        full.update(arm, theta, pay)
    assert lazy.n_regrids == full.n_regrids >= 4
    assert np.array_equal(lazy.indices(), full.indices())
    assert lazy.n_evaluated < 0.6 * possible
