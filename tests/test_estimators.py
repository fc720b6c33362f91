"""Tests of mis_theory.estimators.

Exact checks integrate *our estimator functions* over the sampling distribution with
scipy quadrature (1-D for IS, a double integral for two behavioural components with
N_k = 1 each) and compare with mu = int p f computed independently.  Monte-Carlo checks
use fixed seeds and state their false-alarm probability.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, optimize, stats
from scipy.special import logsumexp

from mis_theory import estimators as E

LO, HI = -14.0, 14.0  # integration range; all densities below have sd <= 2 (7 sd: mass < 3e-12)


def f_bounded(z):
    """A bounded, non-negative, non-trivial payoff (values in [0, 2])."""
    return 1.0 + np.sin(1.3 * np.asarray(z) + 0.4)


P = stats.norm(0.7, 1.0)
Q1 = stats.norm(-0.5, 1.4)
Q2 = stats.norm(1.5, 1.8)


def mu_exact(p=P, f=f_bounded):
    return integrate.quad(lambda z: p.pdf(z) * f(z), LO, HI, epsabs=1e-13, epsrel=1e-12)[0]


def _kinks(ratio, M, lo=LO, hi=HI):
    """Points where ratio(z) = M (sign changes on a fine grid, refined with brentq)."""
    grid = np.linspace(lo, hi, 4001)
    g = ratio(grid) - M
    idx = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    return np.array(
        [optimize.brentq(lambda z: ratio(z) - M, grid[i], grid[i + 1], xtol=1e-14) for i in idx]
    )


def _quad(g, points=None):
    return integrate.quad(g, LO, HI, points=points, limit=400, epsabs=1e-13, epsrel=1e-12)[0]


# ----------------------------------------------------------------------------------------
# exact unbiasedness: discrete distributions (finite sums, no assumption on the estimator)
# ----------------------------------------------------------------------------------------
# Unbiasedness of (2.37)-(2.40) holds for any P << Q_k, discrete ones included.  With
# finite supports, E[estimator] over the joint law of all samples is a finite sum over
# every possible sample set, evaluated by calling our function on each set: exact up to
# rounding, and it does not assume that the estimator is a sum of per-sample terms.
SUPPORT = np.linspace(-2.0, 3.0, 7)
_rng = np.random.default_rng(99)
PMF_P = _rng.dirichlet(np.ones(7))
PMF_Q = [_rng.dirichlet(np.ones(7)), _rng.dirichlet(np.ones(7))]
# a third behavioural pmf with a hole (zero mass on two points): log q = -inf there
PMF_Q_HOLE = np.where(np.arange(7) % 3 == 1, 0.0, _rng.dirichlet(np.ones(7)))
PMF_Q_HOLE /= PMF_Q_HOLE.sum()
F_DISC = f_bounded(SUPPORT)
MU_DISC = float(PMF_P @ F_DISC)


def _log(x):
    with np.errstate(divide="ignore"):
        return np.log(x)


def _exact_expectation(estimator, pmfs, counts):
    """Sum over all sample sets: sample i of component k(i) takes each support point."""
    comp = np.repeat(np.arange(len(pmfs)), counts)
    total = 0.0
    supports = [np.flatnonzero(pmfs[k] > 0) for k in comp]
    for idx in itertools.product(*supports):
        idx = np.array(idx)
        prob = np.prod([pmfs[k][i] for k, i in zip(comp, idx, strict=True)])
        log_q = np.stack([_log(pm[idx]) for pm in pmfs])
        total += prob * estimator(_log(PMF_P[idx]), log_q, F_DISC[idx], comp)
    return total


@pytest.mark.parametrize("counts", [(1, 1), (2, 1)])
def test_balance_heuristic_unbiased_discrete_exact(counts):
    def est(lp, lq, f, comp):
        return E.balance_heuristic(lp, lq, list(counts), f)

    assert _exact_expectation(est, PMF_Q, counts) == pytest.approx(MU_DISC, abs=1e-14)


def test_balance_heuristic_with_support_hole_unbiased_discrete_exact():
    """Q_2 has zero mass where Q_1 does not: P << Phi still holds, BH stays unbiased."""

    def est(lp, lq, f, comp):
        return E.balance_heuristic(lp, lq, [1, 1], f)

    pmfs = [PMF_Q[0], PMF_Q_HOLE]
    assert _exact_expectation(est, pmfs, (1, 1)) == pytest.approx(MU_DISC, abs=1e-14)


@pytest.mark.parametrize("power", [0.5, 2.0, 3.0])
@pytest.mark.parametrize("counts", [(1, 1), (2, 1)])
def test_mis_power_heuristic_unbiased_discrete_exact(power, counts):
    """MIS (2.38) with power-heuristic weights, including a behavioural with holes."""

    def est(lp, lq, f, comp):
        beta = E.power_heuristic_weights(lq, list(counts), power=power)
        return E.multiple_importance_sampling(lp, lq, f, beta, comp)

    pmfs = [PMF_Q[0], PMF_Q_HOLE]
    assert _exact_expectation(est, pmfs, counts) == pytest.approx(MU_DISC, abs=1e-14)


def test_mis_constant_weights_unbiased_discrete_exact():
    """State-independent weights beta = (0.3, 0.7) with unequal counts."""

    def est(lp, lq, f, comp):
        beta = np.repeat([[0.3], [0.7]], f.size, axis=1)
        return E.multiple_importance_sampling(lp, lq, f, beta, comp)

    assert _exact_expectation(est, PMF_Q, (2, 1)) == pytest.approx(MU_DISC, abs=1e-14)


def test_mis_wrong_normalisation_would_be_detected():
    """Power of the exact test: dropping the 1/N_k of (2.38) moves the mean by > 0.1."""

    def est(lp, lq, f, comp):
        beta = np.repeat([[0.3], [0.7]], f.size, axis=1)
        return 2.0 * E.multiple_importance_sampling(lp, lq, f, beta, comp)

    assert abs(_exact_expectation(est, PMF_Q, (2, 1)) - MU_DISC) > 0.1


@pytest.mark.parametrize("M", [0.3, 0.8, 1.5])
def test_truncated_bh_bias_sign_discrete_exact(M):
    """f >= 0: E[truncated BH] = sum_z Phi(z) min(M, p/Phi) f <= mu (eq. (4.2), Lemma 4.1.1)."""
    counts = (2, 1)

    def est(lp, lq, f, comp):
        return E.truncated_balance_heuristic(lp, lq, list(counts), f, M)

    val = _exact_expectation(est, PMF_Q, counts)
    phi = (2 * PMF_Q[0] + PMF_Q[1]) / 3
    ref = float(np.sum(phi * np.minimum(M, PMF_P / phi) * F_DISC))
    assert val == pytest.approx(ref, abs=1e-14)
    assert val <= MU_DISC + 1e-15


# ----------------------------------------------------------------------------------------
# exact unbiasedness: 1-D Gaussians by quadrature
# ----------------------------------------------------------------------------------------
def test_importance_sampling_unbiased_quadrature():
    """E_{z~Q}[IS(z)] (N = 1) = int q(z) IS(z) dz = mu, with our function in the integrand."""
    q = stats.norm(0.2, 1.6)

    def est(z):
        return E.importance_sampling(P.logpdf([z]), q.logpdf([z]), f_bounded([z]))

    assert _quad(lambda z: q.pdf(z) * est(z)) == pytest.approx(mu_exact(), abs=1e-9)


def test_truncated_is_bias_sign_and_value_quadrature():
    """E[truncated IS] = int q min(M, p/q) f < mu for f >= 0 (seed eq. (4.1))."""
    q = stats.norm(0.2, 1.2)
    M = 1.1

    def est(z):
        return E.truncated_importance_sampling(P.logpdf([z]), q.logpdf([z]), f_bounded([z]), M)

    kinks = _kinks(lambda z: P.pdf(z) / q.pdf(z), M)
    assert kinks.size, "test design: the threshold must actually truncate"
    val = _quad(lambda z: q.pdf(z) * est(z), kinks)
    ref = _quad(lambda z: q.pdf(z) * min(M, P.pdf(z) / q.pdf(z)) * f_bounded(z), kinks)
    assert val == pytest.approx(ref, abs=1e-10)
    assert val < mu_exact() - 1e-3


def _diagonal(estimator, z):
    """Our estimator on the sample set (z, z): one sample from each of Q1, Q2 at z."""
    zz = np.array([z, z])
    log_q = np.stack([Q1.logpdf(zz), Q2.logpdf(zz)])
    return estimator(P.logpdf(zz), log_q, f_bounded(zz))


def _phi(z):
    return 0.5 * (Q1.pdf(z) + Q2.pdf(z))


def test_balance_heuristic_unbiased_quadrature():
    """BH is a sum of terms g(z_i) that do not depend on which Q drew z_i (eq. (2.40)), so
    E[BH] (N_1 = N_2 = 1) = E_Q1 g + E_Q2 g = int Phi(z) BH(z, z) dz; compare with mu and
    with the seed's per-sample form sum_k int q_k p f / sum_j N_j q_j."""

    def bh(lp, lq, f):
        return E.balance_heuristic(lp, lq, [1, 1], f)

    val = _quad(lambda z: _phi(z) * _diagonal(bh, z))
    mu = mu_exact()
    assert val == pytest.approx(mu, abs=1e-9)
    seed_form = sum(
        _quad(lambda z, qk=qk: qk.pdf(z) * P.pdf(z) * f_bounded(z) / (Q1.pdf(z) + Q2.pdf(z)))
        for qk in (Q1, Q2)
    )
    assert seed_form == pytest.approx(mu, abs=1e-9)


def test_truncated_bh_bias_sign_quadrature():
    """f >= 0: E[truncated BH] = int Phi min(M, p/Phi) f < mu (N_k = 1, seed eq. (4.2))."""
    M = 1.05

    def tbh(lp, lq, f):
        return E.truncated_balance_heuristic(lp, lq, [1, 1], f, M)

    kinks = _kinks(lambda z: P.pdf(z) / _phi(z), M)
    assert kinks.size >= 1
    val = _quad(lambda z: _phi(z) * _diagonal(tbh, z), kinks)
    ref = _quad(lambda z: _phi(z) * min(M, P.pdf(z) / _phi(z)) * f_bounded(z), kinks)
    assert val == pytest.approx(ref, abs=1e-9)
    assert val < mu_exact() - 1e-3


# ----------------------------------------------------------------------------------------
# Monte-Carlo sanity
# ----------------------------------------------------------------------------------------
def test_balance_heuristic_monte_carlo():
    """N = 40000 (N_1 = 16000, N_2 = 24000): |BH - mu| <= 5 standard errors.

    The standard error is estimated from the per-sample terms (CLT).  False-alarm
    probability ~ 2 * (1 - Phi(5)) = 5.7e-7; detects a bias larger than ~5 SE ~ 0.01.
    """
    rng = np.random.default_rng(20261213)
    n1, n2 = 16000, 24000
    z = np.concatenate([Q1.rvs(n1, random_state=rng), Q2.rvs(n2, random_state=rng)])
    log_q = np.stack([Q1.logpdf(z), Q2.logpdf(z)])
    counts = np.array([n1, n2])
    est = E.balance_heuristic(P.logpdf(z), log_q, counts, f_bounded(z))
    # per-sample terms for the standard error, computed independently of the module
    phi = (n1 * Q1.pdf(z) + n2 * Q2.pdf(z)) / (n1 + n2)
    terms = P.pdf(z) / phi * f_bounded(z)
    var = (n1 * terms[:n1].var(ddof=1) + n2 * terms[n1:].var(ddof=1)) / (n1 + n2) ** 2
    assert abs(est - mu_exact()) <= 5 * math.sqrt(var)
    assert est == pytest.approx(terms.mean(), rel=1e-12)


# ----------------------------------------------------------------------------------------
# equivalences and truncation
# ----------------------------------------------------------------------------------------
@pytest.fixture
def sample_set():
    rng = np.random.default_rng(7)
    comp = rng.integers(0, 3, size=50)
    comp[:3] = [0, 1, 2]
    qs = [stats.norm(-1, 1.5), stats.norm(0.5, 1.0), stats.norm(2.0, 2.0)]
    z = np.array([qs[c].rvs(random_state=rng) for c in comp])
    log_q = np.stack([q.logpdf(z) for q in qs])
    targets = [stats.norm(m, s) for m, s in [(0, 1), (1, 0.8), (-1, 1.2), (2.5, 0.6)]]
    log_p = np.stack([t.logpdf(z) for t in targets])
    return z, comp, log_q, log_p


def test_mis_with_balance_weights_equals_bh(sample_set):
    z, comp, log_q, log_p = sample_set
    counts = E.component_counts(comp, 3)
    beta = E.balance_heuristic_weights(log_q, counts)
    np.testing.assert_allclose(beta.sum(axis=0), 1.0, rtol=0, atol=1e-12)
    mis = E.multiple_importance_sampling(log_p, log_q, f_bounded(z), beta, comp)
    bh = E.balance_heuristic(log_p, log_q, counts, f_bounded(z))
    np.testing.assert_allclose(mis, bh, rtol=1e-12)


def test_bh_is_is_with_mixture_and_direct_formula(sample_set):
    z, comp, log_q, log_p = sample_set
    counts = E.component_counts(comp, 3)
    q = np.exp(log_q)
    direct = (np.exp(log_p) / (counts[:, None] * q).sum(axis=0) * f_bounded(z)).sum(axis=-1)
    np.testing.assert_allclose(
        E.balance_heuristic(log_p, log_q, counts, f_bounded(z)), direct, rtol=1e-12
    )
    log_phi = E.log_mixture_density(log_q, counts)
    np.testing.assert_allclose(np.exp(log_phi), (counts[:, None] * q).sum(0) / z.size, rtol=1e-12)


def test_single_component_mis_equals_is():
    rng = np.random.default_rng(1)
    z = rng.normal(size=30)
    lq = stats.norm.logpdf(z)
    lp = stats.norm(0.3, 1.1).logpdf(z)
    f = f_bounded(z)
    mis = E.multiple_importance_sampling(lp, lq[None], f, np.ones((1, 30)), np.zeros(30, dtype=int))
    assert mis == pytest.approx(E.importance_sampling(lp, lq, f), rel=1e-13)
    assert E.balance_heuristic(lp, lq[None], [30], f) == pytest.approx(mis, rel=1e-13)


def test_truncation_limits_and_direct_formula(sample_set):
    z, comp, log_q, log_p = sample_set
    counts = E.component_counts(comp, 3)
    f = f_bounded(z)
    bh = E.balance_heuristic(log_p, log_q, counts, f)
    np.testing.assert_allclose(E.truncated_balance_heuristic(log_p, log_q, counts, f, np.inf), bh)
    np.testing.assert_allclose(E.truncated_balance_heuristic(log_p, log_q, counts, f, 1e300), bh)
    # per-target thresholds, against the direct numpy formula (4.2)
    M = np.array([0.5, 1.0, 2.0, np.inf])
    phi = (counts[:, None] * np.exp(log_q)).sum(0) / z.size
    w = np.exp(log_p) / phi
    direct = (np.minimum(M[:, None], w) * f).mean(axis=-1)
    np.testing.assert_allclose(
        E.truncated_balance_heuristic(log_p, log_q, counts, f, M), direct, rtol=1e-12
    )
    # threshold below every weight (per target): estimate = M * mean(f)
    m_low = 0.5 * w.min(axis=-1)
    np.testing.assert_allclose(
        E.truncated_balance_heuristic(log_p, log_q, counts, f, m_low), m_low * f.mean(), rtol=1e-12
    )


def test_truncated_monotone_in_threshold(sample_set):
    z, comp, log_q, log_p = sample_set
    counts = E.component_counts(comp, 3)
    Ms = np.geomspace(1e-3, 1e3, 30)
    vals = np.array(
        [E.truncated_balance_heuristic(log_p, log_q, counts, f_bounded(z), m) for m in Ms]
    )
    assert np.all(np.diff(vals, axis=0) >= -1e-15)


# ----------------------------------------------------------------------------------------
# shapes, broadcasting, log-space stability
# ----------------------------------------------------------------------------------------
def test_shapes_and_broadcasting():
    rng = np.random.default_rng(3)
    N = 12
    log_p = rng.normal(size=(2, 3, N)) - 1.0
    log_q = rng.normal(size=N) - 1.0
    f = rng.uniform(size=N)
    out = E.importance_sampling(log_p, log_q, f)
    assert out.shape == (2, 3)
    loop = np.array(
        [[E.importance_sampling(log_p[i, j], log_q, f) for j in range(3)] for i in range(2)]
    )
    np.testing.assert_allclose(out, loop, rtol=1e-13)
    M = np.array([[0.5], [2.0]])  # (2, 1) broadcasts over (2, 3)
    tr = E.truncated_importance_sampling(log_p, log_q, f, M)
    assert tr.shape == (2, 3)
    np.testing.assert_allclose(
        tr[1, 2], E.truncated_importance_sampling(log_p[1, 2], log_q, f, 2.0)
    )
    # f per target
    f2 = rng.uniform(size=(3, N))
    assert E.importance_sampling(log_p, log_q, f2).shape == (2, 3)
    # scalar output for a single target
    assert np.ndim(E.importance_sampling(log_p[0, 0], log_q, f)) == 0
    # BH over (2, 3) targets, J = 4
    log_qm = rng.normal(size=(4, N))
    assert E.balance_heuristic(log_p, log_qm, [3, 3, 3, 3], f).shape == (2, 3)
    with pytest.raises(ValueError, match="M of shape"):
        E.truncated_importance_sampling(log_p, log_q, f, np.ones(5))


def test_log_space_stability_constant_shift():
    """Adding c to every log-density multiplies p/q by 1: estimates unchanged, no overflow."""
    rng = np.random.default_rng(4)
    z = rng.normal(size=20)
    lp = stats.norm(0.5, 1).logpdf(z)
    lq = stats.norm.logpdf(z)
    ref = E.importance_sampling(lp, lq, f_bounded(z))
    for c in (-5000.0, 800.0, 5000.0):
        assert E.importance_sampling(lp + c, lq + c, f_bounded(z)) == pytest.approx(ref, rel=1e-12)
    # huge weights: log w = 750 overflows exp() but the estimate is representable
    lw_big = np.full(4, 750.0)
    val = E.importance_sampling(lw_big, np.zeros(4), np.full(4, 1e-300))
    assert val == pytest.approx(math.exp(750.0 + math.log(1e-300)), rel=1e-12)
    # zero target density -> zero weight, not NaN
    assert E.importance_sampling(np.full(3, -np.inf), np.zeros(3), np.ones(3)) == 0.0


def test_negative_f_allowed_in_untruncated():
    z = np.array([-1.0, 0.0, 2.0])
    lp = stats.norm.logpdf(z)
    lq = stats.norm(0, 2).logpdf(z)
    f = np.array([-1.0, 0.5, -3.0])
    direct = np.mean(np.exp(lp - lq) * f)
    assert E.importance_sampling(lp, lq, f) == pytest.approx(direct, rel=1e-13)


# ----------------------------------------------------------------------------------------
# adaptive threshold (Theorem 4.1.1)
# ----------------------------------------------------------------------------------------
def test_adaptive_threshold_against_mpmath():
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 40
    for n, d, eps, delta in [(10, 1.0, 1.0, 0.1), (1000, 3.7, 0.5, 0.01), (7, 120.0, 0.2, 0.9)]:
        ref = (mpmath.mpf(n) * mpmath.mpf(d) ** eps / mpmath.log(1 / mpmath.mpf(delta))) ** (
            1 / (1 + mpmath.mpf(eps))
        )
        assert E.adaptive_threshold(n, d, eps, delta) == pytest.approx(float(ref), rel=1e-13)


def test_adaptive_threshold_vectorized_and_log_variant():
    n = np.array([1, 10, 100])
    M = E.adaptive_threshold(n[:, None], np.array([1.0, 2.0, np.inf]), 1.0, 0.05)
    assert M.shape == (3, 3)
    assert np.all(np.isinf(M[:, 2]))
    assert np.all(np.diff(M[:, :2], axis=0) > 0)  # increasing in n
    # log variant stays finite where the direct one overflows
    lm = E.log_adaptive_threshold(1e300, 1e5, 1.0, 1e-300)
    assert math.isfinite(lm)
    assert lm == pytest.approx((math.log(1e300) + 1e5 - math.log(1e-300)) / 2, rel=1e-14)


# ----------------------------------------------------------------------------------------
# effective sample size (5.13)-(5.14)
# ----------------------------------------------------------------------------------------
def test_ess_equal_weights_is_n():
    for n in (1, 5, 1000):
        assert E.effective_sample_size(np.full(n, -3.2)) == pytest.approx(n, rel=1e-12)
        assert E.renyi_from_ess(np.zeros(n)) == pytest.approx(1.0, rel=1e-12)


def test_ess_one_dominant_weight():
    lw = np.array([0.0, -1e4, -1e4, -np.inf])
    assert E.effective_sample_size(lw) == pytest.approx(1.0, rel=1e-12)


@given(
    st.lists(st.floats(-50, 50), min_size=1, max_size=40),
    st.floats(-1e4, 1e4),
)
def test_ess_invariant_to_constant_and_in_range(lw, c):
    lw = np.asarray(lw)
    ess = E.effective_sample_size(lw)
    assert 1.0 - 1e-9 <= ess <= lw.size * (1 + 1e-9)
    assert E.effective_sample_size(lw + c) == pytest.approx(ess, rel=1e-9)
    w = np.exp(lw - lw.max())
    assert ess == pytest.approx(w.sum() ** 2 / (w**2).sum(), rel=1e-9)


def test_renyi_from_ess_consistent_monte_carlo():
    """d_2(N(m,1) || N(0,1)) = exp(m^2); the ESS estimate N sum w^2 / (sum w)^2 from
    N = 200000 draws of Q lies within 6 delta-method standard errors.

    With w = p/q and m = 0.5, E_Q[w^k] = exp(k(k-1) m^2 / 2), so the delta-method variance
    of mean(w^2) / mean(w)^2 is Var(w^2) + 4 d^2 Var(w) - 4 d Cov(w^2, w) with d = e^{m^2}
    (= 0.428 at m = 0.5, relative standard error 0.11%; computed below from these moments,
    not from the library). False alarm 2 * (1 - Phi(6)) = 2e-9 (CLT); a relative bias of
    (6 + 3.1) SE = 1.0% is detected with probability >= 0.999. (The tolerance was 5%,
    44 standard errors.)
    """
    rng = np.random.default_rng(11)
    z = rng.normal(size=200_000)
    m = 0.5
    log_w = stats.norm(m, 1).logpdf(z) - stats.norm.logpdf(z)
    mom = [math.exp(k * (k - 1) * m**2 / 2) for k in range(5)]  # E_Q[w^k]
    d2 = mom[2]
    var = (mom[4] - mom[2] ** 2) + 4 * d2**2 * (mom[2] - 1) - 4 * d2 * (mom[3] - mom[2])
    se = math.sqrt(var / z.size)
    assert abs(E.renyi_from_ess(log_w) - d2) < 6 * se
    # batched: two targets at once
    lw2 = np.stack([log_w, np.zeros_like(log_w)])
    out = E.renyi_from_ess(lw2)
    assert out.shape == (2,) and out[1] == pytest.approx(1.0)


# ----------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------
def test_validation_errors():
    z = np.zeros(3)
    lq = np.zeros((2, 3))
    with pytest.raises(ValueError, match="log_p contains NaN"):
        E.importance_sampling([0.0, np.nan, 0.0], z, z)
    with pytest.raises(ValueError, match=r"log_q contains -inf"):
        E.importance_sampling(z, [0.0, -np.inf, 0.0], z)
    with pytest.raises(ValueError, match=r"log_p contains \+inf"):
        E.importance_sampling([np.inf, 0, 0], z, z)
    with pytest.raises(ValueError, match="f contains inf"):
        E.importance_sampling(z, z, [0, np.inf, 0])
    with pytest.raises(ValueError, match="shapes do not broadcast"):
        E.importance_sampling(np.zeros(3), np.zeros(4), np.zeros(3))
    with pytest.raises(ValueError, match="M must be > 0"):
        E.truncated_importance_sampling(z, z, z, 0.0)
    with pytest.raises(ValueError, match="counts sum to 4"):
        E.balance_heuristic(z, lq, [2, 2], z)
    with pytest.raises(ValueError, match=r"counts must have shape \(2,\)"):
        E.balance_heuristic(z, lq, [3], z)
    with pytest.raises(ValueError, match="non-negative integers"):
        E.balance_heuristic(z, lq, [3.5, -0.5], z)
    with pytest.raises(ValueError, match=r"log_q must have shape \(J, N\)"):
        E.balance_heuristic(z, np.zeros(3), [3], z)
    with pytest.raises(ValueError, match="mixture density is zero at sample 1"):
        E.balance_heuristic(z, np.array([[0.0, -np.inf, 0.0], [0.0, 0.0, 0.0]]), [3, 0], z)
    comp = np.array([0, 0, 1])
    with pytest.raises(ValueError, match="beta must sum to 1"):
        E.multiple_importance_sampling(z, lq, z, np.full((2, 3), 0.4), comp)
    with pytest.raises(ValueError, match="drew no sample"):
        E.multiple_importance_sampling(z, lq, z, np.full((2, 3), 0.5), np.array([0, 0, 0]))
    with pytest.raises(ValueError, match=r"component values must lie in \[0, 1\]"):
        E.multiple_importance_sampling(z, lq, z, np.full((2, 3), 0.5), np.array([0, 2, 1]))
    with pytest.raises(TypeError, match="integer array"):
        E.multiple_importance_sampling(z, lq, z, np.full((2, 3), 0.5), np.array([0.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match=r"beta must have shape \(\.\.\., 2, 3\)"):
        E.multiple_importance_sampling(z, lq, z, np.full((3, 3), 1 / 3), comp)
    with pytest.raises(ValueError, match="d_renyi must be >= 1"):
        E.adaptive_threshold(10, 0.5, 1.0, 0.1)
    with pytest.raises(ValueError, match=r"eps must lie in \(0, 1\]"):
        E.adaptive_threshold(10, 2.0, 1.5, 0.1)
    with pytest.raises(ValueError, match=r"delta must lie in \(0, 1\)"):
        E.adaptive_threshold(10, 2.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="n must be"):
        E.adaptive_threshold(0, 2.0, 1.0, 0.5)
    with pytest.raises(ValueError, match="all weights of a batch are zero"):
        E.effective_sample_size([-np.inf, -np.inf])
    with pytest.raises(ValueError, match="no samples"):
        E.importance_sampling(np.zeros(0), np.zeros(0), np.zeros(0))
    with pytest.raises(ValueError, match="power must be"):
        E.power_heuristic_weights(lq, [2, 1], power=0)


def test_component_counts():
    np.testing.assert_array_equal(E.component_counts(np.array([0, 2, 2, 0, 0]), 4), [3, 0, 2, 0])
    with pytest.raises(ValueError, match="n_components must be >= 1"):
        E.component_counts(np.array([0]), 0)


def test_zero_count_component_ignored_in_bh():
    """A component with N_j = 0 does not enter Phi (seed Lemma 2.5.1's mixture)."""
    rng = np.random.default_rng(5)
    z = rng.normal(size=8)
    lq = np.stack([stats.norm.logpdf(z), stats.norm(3, 0.1).logpdf(z)])
    lp = stats.norm(0.2, 1).logpdf(z)
    a = E.balance_heuristic(lp, lq, [8, 0], f_bounded(z))
    b = E.importance_sampling(lp, lq[0], f_bounded(z))
    assert a == pytest.approx(b, rel=1e-13)
    assert logsumexp(lq[:1], axis=0) == pytest.approx(E.log_mixture_density(lq, [8, 0]))


# ----------------------------------------------------------------------------- bad inputs
_NAN = float("nan")
_LQ = np.zeros((2, 4))
_CNT = np.array([2, 2])
_Z4 = np.zeros(4)
BAD_INPUTS = [
    ("is-log-p-str", lambda: E.importance_sampling("a", [0.0], [1.0]), TypeError, "log_p must"),
    ("is-log-q-nan", lambda: E.importance_sampling(_Z4, [0, _NAN, 0, 0], _Z4), ValueError, "log_q"),
    (
        "is-f-nan",
        lambda: E.importance_sampling(_Z4, _Z4, [0, _NAN, 0, 0]),
        ValueError,
        "f contains",
    ),
    ("is-scalar", lambda: E.importance_sampling(0.0, 0.0, 1.0), ValueError, "log_p must have"),
    ("tis-M-nan", lambda: E.truncated_importance_sampling(_Z4, _Z4, _Z4, _NAN), ValueError, "M "),
    (
        "tis-M-negative",
        lambda: E.truncated_importance_sampling(_Z4, _Z4, _Z4, -1.0),
        ValueError,
        "M must",
    ),
    ("counts-negative", lambda: E.log_mixture_density(_LQ, [-1, 5]), ValueError, "counts must"),
    ("counts-fraction", lambda: E.log_mixture_density(_LQ, [1.5, 2.5]), ValueError, "counts must"),
    ("counts-shape", lambda: E.log_mixture_density(_LQ, [1, 1, 2]), ValueError, "counts must"),
    ("log-q-nan", lambda: E.log_mixture_density(np.full((2, 4), _NAN), _CNT), ValueError, "log_q"),
    ("component-negative", lambda: E.component_counts([-1, 1], 2), ValueError, "component"),
    ("component-float", lambda: E.component_counts([0.5, 1], 2), TypeError, "component"),
    ("bh-counts-sum", lambda: E.balance_heuristic_weights(_LQ, [1, 1]), ValueError, "counts sum"),
    (
        "tbh-M-0",
        lambda: E.truncated_balance_heuristic(_Z4, _LQ, _CNT, _Z4, 0.0),
        ValueError,
        "M must",
    ),
    (
        "mis-beta-negative",
        lambda: E.multiple_importance_sampling(
            _Z4, _LQ, _Z4, np.array([[1.5] * 4, [-0.5] * 4]), np.array([0, 0, 1, 1])
        ),
        ValueError,
        "beta must be finite and non-negative",
    ),
    ("power-nan", lambda: E.power_heuristic_weights(_LQ, _CNT, _NAN), ValueError, "power must"),
    ("threshold-delta-nan", lambda: E.adaptive_threshold(10, 2.0, 1.0, _NAN), ValueError, "delta"),
    (
        "threshold-delta-0",
        lambda: E.adaptive_threshold(10, 2.0, 1.0, 0.0),
        ValueError,
        "delta must",
    ),
    (
        "threshold-eps-negative",
        lambda: E.adaptive_threshold(10, 2.0, -1.0, 0.5),
        ValueError,
        "eps must",
    ),
    ("threshold-d-nan", lambda: E.adaptive_threshold(10, _NAN, 1.0, 0.5), ValueError, "d_renyi"),
    ("threshold-n-negative", lambda: E.adaptive_threshold(-3, 2.0, 1.0, 0.5), ValueError, "n must"),
    (
        "threshold-n-nan",
        lambda: E.adaptive_threshold(_NAN, 2.0, 1.0, 0.5),
        ValueError,
        "n contains",
    ),
    (
        "log-threshold-D-negative",
        lambda: E.log_adaptive_threshold(10, -0.5, 1.0, 0.5),
        ValueError,
        "log_d_renyi must",
    ),
    (
        "log-threshold-log-inv-delta",
        lambda: E.log_adaptive_threshold(10, 0.5, 1.0, 0.0),
        ValueError,
        "log_inv_delta must",
    ),
    ("ess-nan", lambda: E.effective_sample_size([_NAN, 0.0]), ValueError, "log_w contains NaN"),
    (
        "ess-plus-inf",
        lambda: E.effective_sample_size([np.inf, 0.0]),
        ValueError,
        r"log_w contains \+inf",
    ),
    ("ess-empty", lambda: E.effective_sample_size([]), ValueError, "log_w has no samples"),
    ("renyi-from-ess-nan", lambda: E.renyi_from_ess([_NAN, 0.0]), ValueError, "log_w contains NaN"),
]


@pytest.mark.parametrize(
    ("call", "exc", "match"), [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS]
)
def test_bad_inputs_raise_naming_the_argument(call, exc, match):
    """Every bad input raises ValueError/TypeError naming the argument (never a silent NaN)."""
    with pytest.raises(exc, match=match):
        call()
