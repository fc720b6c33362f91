"""Tests of mis_theory.bounds against independent computations.

- Lemma 2.5.1 / 4.1.1: exact bias and variance of the (truncated) balance heuristic by
  quadrature for 1-D Gaussian targets and Gaussian mixtures (hypothesis over cases).
- Theorem 4.1.1: the algebra (sympy) and a binomial test of the failure frequency.
- Regret bounds: sympy expressions written from the theorem statements; and the chain
  (A.21) -> statement, evaluated numerically along t = 1..T.
- Schedules: partial sums and the infinite series (sympy); log twins against mpmath.
- tau_schedule: the defining inequality (r-1)^k < t <= r^k, perfect powers, huge ints.
- Lemma 4.4.1: mean absolute scores by quadrature; Lipschitz constants against finite
  differences of exactly integrated payoffs; attainment of the tight constant.
- Section 5.1.2: finiteness of 1-D Gaussian Rényi divergences via mpmath integrals.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from scipy import integrate, optimize, stats

from mis_theory import bounds as B
from mis_theory import estimators as E

LO, HI = -16.0, 16.0


def _quad(g, points=None):
    pts = None if points is None or len(points) == 0 else list(points)
    return integrate.quad(g, LO, HI, points=pts, limit=500, epsabs=1e-13, epsrel=1e-11)[0]


_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def _gl(g, points=(), pieces=96):
    """Composite 16-point Gauss-Legendre on [LO, HI] split into ``pieces`` and at ``points``
    (kinks); ``g`` vectorized.  Error < 1e-12 on the smooth Gaussian integrands used here
    (checked against adaptive quad in test_gl_rule_accuracy)."""
    edges = np.unique(np.concatenate([np.linspace(LO, HI, pieces + 1), np.asarray(points, float)]))
    a, b = edges[:-1, None], edges[1:, None]
    x = 0.5 * (b - a) * _GL_X + 0.5 * (a + b)
    return float(np.sum(0.5 * (b - a) * _GL_W * g(x)))


# ----------------------------------------------------------------------------------------
# constants
# ----------------------------------------------------------------------------------------
def test_constants_against_sympy():
    assert B.C_DEV_UPPER == pytest.approx(float(sp.sqrt(2) + sp.Rational(1, 3)), rel=1e-15)
    assert B.C_DEV_LOWER == pytest.approx(float(sp.sqrt(2) + sp.Rational(4, 3)), rel=1e-15)
    assert B.C_REGRET_SUM == pytest.approx(float(2 * sp.sqrt(2) + sp.Rational(5, 3)), rel=1e-15)
    for eps in (0.1, 0.5, 1.0):
        assert B.c_regret(eps, 2.0) == pytest.approx(
            float((1 + sp.Float(eps)) * (2 * sp.sqrt(2) + sp.Rational(5, 3)) * 2), rel=1e-14
        )


def test_abs_moments_against_mpmath():
    mpmath.mp.dps = 30
    phi = lambda z: mpmath.exp(-(z**2) / 2) / mpmath.sqrt(2 * mpmath.pi)  # noqa: E731
    e_abs = mpmath.quad(lambda z: abs(z) * phi(z), [-mpmath.inf, 0, mpmath.inf])
    e_chi = mpmath.quad(lambda z: abs(z**2 - 1) * phi(z), [-mpmath.inf, -1, 1, mpmath.inf])
    assert B.E_ABS_STD_NORMAL == pytest.approx(float(e_abs), rel=1e-14)
    assert B.E_ABS_CHI2_CENTRED == pytest.approx(float(e_chi), rel=1e-14)


# ----------------------------------------------------------------------------------------
# Lemma 2.5.1 and Lemma 4.1.1: exact bias / variance by quadrature
# ----------------------------------------------------------------------------------------
def _mixture_case(mp, sp_, mqs, sqs, counts, eps, f_inf, a, b):
    P = stats.norm(mp, sp_)
    Qs = [stats.norm(m, s) for m, s in zip(mqs, sqs, strict=True)]
    counts = np.asarray(counts)
    N = counts.sum()

    def phi(z):
        return sum(c / N * q.pdf(z) for c, q in zip(counts, Qs, strict=True))

    def w(z):
        return P.pdf(z) / phi(z)

    def f(z):
        return f_inf * 0.5 * (1.0 + np.sin(a * z + b))

    d_eps = _gl(lambda z: P.pdf(z) ** (1 + eps) * phi(z) ** (-eps))  # = d_{1+eps}^eps
    d_renyi = d_eps ** (1.0 / eps)
    d2 = _gl(lambda z: P.pdf(z) ** 2 / phi(z))
    return P, Qs, counts, N, phi, w, f, d_renyi, d2


def test_gl_rule_accuracy():
    P, Qs, counts, N, phi, w, f, _, _ = _mixture_case(
        0.5, 0.6, [-1.5, 1.0], [0.8, 2.0], [3, 1], 1.0, 1.0, 1.3, 0.2
    )
    for g in (lambda z: P.pdf(z) ** 2 / phi(z), lambda z: phi(z) * np.minimum(2.0, w(z)) * f(z)):
        kinks = _kinks(w, 2.0)
        assert _gl(g, kinks) == pytest.approx(_quad(g, kinks), abs=1e-11)


def _kinks(w, M):
    grid = np.linspace(LO, HI, 6401)
    gv = w(grid) - M
    idx = np.flatnonzero(np.sign(gv[:-1]) * np.sign(gv[1:]) < 0)
    return [optimize.brentq(lambda z: w(z) - M, grid[i], grid[i + 1], xtol=1e-15) for i in idx]


case_strategy = st.fixed_dictionaries(
    {
        "mp": st.floats(-1.0, 1.0),
        "sp_": st.floats(0.5, 1.0),
        "mqs": st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=2),
        "sqs": st.lists(st.floats(0.8, 2.0), min_size=2, max_size=2),
        "counts": st.lists(st.integers(1, 5), min_size=2, max_size=2),
        "eps": st.sampled_from([0.25, 0.5, 1.0]),
        "f_inf": st.floats(0.5, 3.0),
        "a": st.floats(0.2, 2.0),
        "b": st.floats(0.0, 3.0),
    }
)


@given(case=case_strategy, m_scale=st.floats(0.3, 3.0))
def test_lemma_4_1_1_bias_and_variance_hold_exactly(case, m_scale):
    """0 <= mu - E[check mu_BH] <= ||f|| M^-eps d^eps and Var <= ||f||^2 M^(1-eps) d^eps / N.

    Exact E and Var of the truncated BH: E = int Phi min(M, w) f and
    Var = N^-2 sum_k N_k Var_{Q_k}[min(M, w) f] (independent samples), by quadrature.
    """
    P, Qs, counts, N, phi, w, f, d_renyi, _ = _mixture_case(**case)
    eps, f_inf = case["eps"], case["f_inf"]
    M = m_scale * max(1.0, d_renyi) ** 0.5
    kinks = _kinks(w, M)

    def term(z):
        return np.minimum(M, w(z)) * f(z)

    mu = _gl(lambda z: P.pdf(z) * f(z))
    mean_trunc = _gl(lambda z: phi(z) * term(z), kinks)
    var = 0.0
    for c, q in zip(counts, Qs, strict=True):
        m1 = _gl(lambda z, q=q: q.pdf(z) * term(z), kinks)
        m2 = _gl(lambda z, q=q: q.pdf(z) * term(z) ** 2, kinks)
        var += c * (m2 - m1**2)
    var /= N**2
    bias = mu - mean_trunc
    assert bias >= -1e-10
    assert bias <= B.truncated_bh_bias_bound(f_inf, M, d_renyi, eps) + 1e-10
    assert var <= B.truncated_bh_variance_bound(f_inf, M, d_renyi, eps, N) + 1e-10


@given(case=case_strategy)
def test_lemma_2_5_1_and_is_variance_hold_exactly(case):
    """Var[BH] = N^-2 sum_k N_k Var_{Q_k}[w f] <= ||f||^2 d_2(P||Phi)/N (seed eq. (2.44));
    and for one behavioural Q, Var[IS] <= ||f||^2 d_2(P||Q)/N (2.43)."""
    P, Qs, counts, N, phi, w, f, _, d2 = _mixture_case(**case)
    f_inf = case["f_inf"]
    var = 0.0
    for c, q in zip(counts, Qs, strict=True):
        m1 = _gl(lambda z, q=q: q.pdf(z) * w(z) * f(z))
        m2 = _gl(lambda z, q=q: q.pdf(z) * (w(z) * f(z)) ** 2)
        var += c * (m2 - m1**2)
    var /= N**2
    assert var <= B.bh_variance_bound(f_inf, d2, N) + 1e-10
    q = Qs[0]
    d2q = _gl(lambda z: P.pdf(z) ** 2 / q.pdf(z))
    m1 = _gl(lambda z: P.pdf(z) * f(z))
    m2 = _gl(lambda z: P.pdf(z) ** 2 / q.pdf(z) * f(z) ** 2)
    assert (m2 - m1**2) / N <= B.is_variance_bound(f_inf, d2q, N) + 1e-10


def test_variance_bound_reduces_to_lemma_2_5_1_at_eps_1():
    assert B.truncated_bh_variance_bound(2.0, 7.0, 3.0, 1.0, 10) == pytest.approx(
        B.bh_variance_bound(2.0, 3.0, 10), rel=1e-15
    )
    # no truncation -> no bias, even for an infinite divergence
    assert B.truncated_bh_bias_bound(1.0, np.inf, np.inf, 0.5) == 0.0
    assert B.truncated_bh_variance_bound(1.0, np.inf, 2.0, 0.5, 3) == np.inf


# ----------------------------------------------------------------------------------------
# Theorem 4.1.1: algebra and frequency
# ----------------------------------------------------------------------------------------
def test_theorem_4_1_1_algebra_sympy():
    """With M = (N d^eps / L)^(1/(1+eps)) (L = log 1/delta), Bernstein's
    sqrt(2 Var L) + M L/(3N) with Var <= M^(1-eps) d^eps/N equals (sqrt2 + 1/3) x, and the
    bias bound M^-eps d^eps equals x, where x = (d L / N)^(eps/(1+eps))."""
    N, d, L, e = sp.symbols("N d L epsilon", positive=True)
    M = (N * d**e / L) ** (1 / (1 + e))
    x = (d * L / N) ** (e / (1 + e))
    var = M ** (1 - e) * d**e / N
    bern = sp.sqrt(2 * var * L) + M * L / (3 * N)
    bias = M ** (-e) * d**e
    for expr in (
        sp.log(bern) - sp.log((sp.sqrt(2) + sp.Rational(1, 3)) * x),
        sp.log(bias) - sp.log(x),
    ):
        ex = sp.expand_log(sp.powsimp(sp.powdenest(expr, force=True), force=True), force=True)
        # numeric spot checks of the identity (sympy's simplify is slow on this form)
        for vals in ({N: 17, d: 2.5, L: 3.1, e: 0.3}, {N: 1000, d: 40, L: 0.2, e: 1}):
            assert abs(float(ex.subs(vals))) < 1e-12
    # our functions agree with the Bernstein form at M_N
    for n, dd, delta, eps in [(50, 1.7, 0.1, 1.0), (400, 12.0, 0.01, 0.4)]:
        Lv = math.log(1 / delta)
        Mv = E.adaptive_threshold(n, dd, eps, delta)
        varb = B.truncated_bh_variance_bound(1.0, Mv, dd, eps, n)
        bern_v = math.sqrt(2 * varb * Lv) + Mv * Lv / (3 * n)
        assert B.deviation_upper(1.0, dd, n, delta, eps) == pytest.approx(bern_v, rel=1e-12)
        lower_v = bern_v + B.truncated_bh_bias_bound(1.0, Mv, dd, eps)
        assert B.deviation_lower(1.0, dd, n, delta, eps) == pytest.approx(lower_v, rel=1e-12)


@pytest.mark.parametrize("eps", [1.0, 0.5])
def test_theorem_4_1_1_failure_frequency(eps):
    """Each of (4.5), (4.6) fails with probability <= delta.

    R = 1500 replications of the truncated BH (N_1 = N_2 = 25) with the adaptive threshold
    and the exact d_{1+eps}(P||Phi).  Reject if the number of failures c has
    P(Binomial(R, delta) >= c) <= 1e-3 (false-alarm probability <= 1e-3); detects a true
    failure rate >= delta + 0.035 with power > 0.5.
    """
    delta = 0.2
    P = stats.norm(0.3, 1.0)
    Qs = [stats.norm(-0.5, 1.3), stats.norm(1.0, 1.5)]
    counts = np.array([25, 25])
    N = counts.sum()

    def phi(z):
        return 0.5 * (Qs[0].pdf(z) + Qs[1].pdf(z))

    def f(z):
        return 0.5 * (1 + np.tanh(z))

    d_renyi = _quad(lambda z: P.pdf(z) ** (1 + eps) * phi(z) ** (-eps)) ** (1 / eps)
    mu = _quad(lambda z: P.pdf(z) * f(z))
    M = E.adaptive_threshold(N, d_renyi, eps, delta)
    up = B.deviation_upper(1.0, d_renyi, N, delta, eps)
    lo = B.deviation_lower(1.0, d_renyi, N, delta, eps)
    rng = np.random.default_rng(np.random.SeedSequence(4111 + int(eps * 10)))
    R = 1500
    fails_up = fails_lo = 0
    for _ in range(R):
        z = np.concatenate([Qs[0].rvs(25, random_state=rng), Qs[1].rvs(25, random_state=rng)])
        lq = np.stack([Qs[0].logpdf(z), Qs[1].logpdf(z)])
        est = E.truncated_balance_heuristic(P.logpdf(z), lq, counts, f(z), M)
        fails_up += est > mu + up
        fails_lo += est < mu - lo
    crit = stats.binom.isf(1e-3, R, delta) + 1  # P(X >= crit) <= 1e-3
    assert fails_up < crit and fails_lo < crit


# ----------------------------------------------------------------------------------------
# beta_t, bonus, deviation: formula and edge cases
# ----------------------------------------------------------------------------------------
def test_beta_and_bonus_against_mpmath():
    mpmath.mp.dps = 30
    for d, t, li, eps, f in [
        (1.0, 1, 3.0, 1.0, 1.0),
        (5.5, 1000, 25.0, 0.3, 2.0),
        (1e8, 7, 1e4, 0.9, 0.5),
    ]:
        ref = (mpmath.mpf(d) * li / t) ** (mpmath.mpf(eps) / (1 + mpmath.mpf(eps)))
        assert B.beta_t(d, t, li, eps) == pytest.approx(float(ref), rel=1e-13)
        cplus = f * (mpmath.sqrt(2) + mpmath.mpf(4) / 3)
        assert B.exploration_bonus(d, t, li, eps, f) == pytest.approx(float(cplus * ref), rel=1e-13)
    assert B.exploration_bonus(np.inf, 3, 2.0, 1.0) == np.inf
    # vectorized over candidate arms
    out = B.exploration_bonus(np.array([1.0, 2.0, np.inf]), 10, 4.0, 1.0)
    assert out.shape == (3,) and np.all(np.diff(out) > 0)
    # huge log(1/delta_t) stays finite
    assert math.isfinite(B.beta_t(2.0, 10, 1e300, 1.0))


def test_deviation_monotonicity():
    ns = np.array([1, 10, 100, 1000])
    up = B.deviation_upper(1.0, 2.0, ns, 0.1, 1.0)
    assert np.all(np.diff(up) < 0)
    lo = B.deviation_lower(1.0, 2.0, ns, 0.1, 1.0)
    np.testing.assert_allclose(lo / up, B.C_DEV_LOWER / B.C_DEV_UPPER, rtol=1e-14)
    assert np.all(np.diff(B.deviation_upper(1.0, np.array([1.0, 2.0, 4.0]), 10, 0.1, 0.5)) > 0)
    assert np.all(np.diff(B.deviation_upper(1.0, 2.0, 10, np.array([0.5, 0.1, 0.01]), 0.5)) > 0)


# ----------------------------------------------------------------------------------------
# confidence schedules
# ----------------------------------------------------------------------------------------
t_sym = sp.symbols("t", integer=True, positive=True)


def test_delta_discrete_series_sympy_and_partial_sums():
    dl, K = sp.symbols("delta K", positive=True)
    series = sp.summation(K * 3 * dl / (t_sym**2 * sp.pi**2 * K), (t_sym, 1, sp.oo))
    assert sp.simplify(series - dl / 2) == 0
    t = np.arange(1, 200_001)
    for k, delta in [(1, 0.2), (10, 0.05), (1000, 0.5)]:
        vals = B.delta_discrete(t, k, delta)
        ref = np.array([float(3 * delta / (tt**2 * math.pi**2 * k)) for tt in (1, 2, 1000)])
        np.testing.assert_allclose(vals[[0, 1, 999]], ref, rtol=1e-14)
        partial = k * np.cumsum(vals)
        assert np.all(partial <= delta / 2)
        assert partial[-1] == pytest.approx(delta / 2, rel=1e-5)


def test_delta_compact_series_sympy_and_partial_sums():
    dl = sp.symbols("delta", positive=True)
    for d in (1, 2, 3):
        summand = (
            6
            * dl
            / (sp.pi**2 * t_sym**2 * (1 + d**d * t_sym ** (2 * d)))
            * (1 + (d * t_sym**2) ** d)
        )
        series = sp.summation(sp.simplify(summand), (t_sym, 1, sp.oo))
        assert sp.simplify(series - dl) == 0
        t = np.arange(1, 50_001)
        vals = B.delta_compact(t, d, 0.1)
        # (1 + tau_t^d) with tau_t = d t^2 in exact integers, then float
        grid = np.array([float(1 + (d * int(tt) ** 2) ** d) for tt in t])
        partial = np.cumsum(vals * grid)
        assert np.all(partial <= 0.1 * (1 + 1e-12))
        assert partial[-1] == pytest.approx(0.1, rel=1e-4)


@pytest.mark.parametrize("d,kappa", [(1, 2), (2, 2), (3, 3), (4, 2), (2, Fraction(5, 2))])
def test_delta_discretized_partial_sums(d, kappa):
    """sum_t delta_t (1 + tau_t^d) = delta: partial sums <= delta, tail -> delta (Thm 4.4.3)."""
    t = np.arange(1, 50_001)
    vals = B.delta_discretized(t, d, kappa, 0.3)
    tau = B.tau_schedule(t, kappa)
    grid = 1.0 + tau.astype(float) ** d
    partial = np.cumsum(vals * grid)
    assert np.all(partial <= 0.3 * (1 + 1e-12))
    assert partial[-1] == pytest.approx(0.3, rel=1e-4)
    dl = sp.symbols("delta", positive=True)
    assert sp.summation(6 * dl / (sp.pi**2 * t_sym**2), (t_sym, 1, sp.oo)) == dl


def test_log_inv_delta_twins_against_mpmath_for_huge_arguments():
    mpmath.mp.dps = 50
    for t, d, delta in [(1, 1, 0.1), (10**6, 5, 0.01), (10**200, 60, 0.3)]:
        mt = mpmath.mpf(t)
        ref = mpmath.log(
            mpmath.pi**2
            * mt**2
            * (1 + mpmath.mpf(d) ** d * mt ** (2 * d))
            / (6 * mpmath.mpf(delta))
        )
        got = B.log_inv_delta_compact(float(t), d, delta)
        assert math.isfinite(got)
        assert got == pytest.approx(float(ref), rel=1e-13)
        ref_disc = mpmath.log(mt**2 * mpmath.pi**2 * d / (3 * mpmath.mpf(delta)))
        assert B.log_inv_delta_discrete(float(t), d, delta) == pytest.approx(
            float(ref_disc), rel=1e-13
        )
    # discretized: tau exact for a huge integer t
    t = 10**120
    tau = B.tau_schedule(t, 3)
    assert tau == 10**40
    ref = mpmath.log(
        mpmath.pi**2 * mpmath.mpf(t) ** 2 * (1 + mpmath.mpf(tau) ** 7) / (6 * mpmath.mpf("0.2"))
    )
    assert B.log_inv_delta_discretized(float(t), 7, 3, 0.2) == pytest.approx(float(ref), rel=1e-13)
    # the direct schedules underflow to 0, never NaN / warnings
    assert B.delta_compact(1e200, 60, 0.3) == 0.0


def test_schedules_consistent_with_twins():
    t = np.array([1, 2, 5, 100])
    np.testing.assert_allclose(
        B.delta_compact(t, 2, 0.1), 6 * 0.1 / (math.pi**2 * t**2 * (1 + 4.0 * t**4.0)), rtol=1e-13
    )
    np.testing.assert_allclose(
        B.delta_discretized(t, 2, 2, 0.1),
        6 * 0.1 / (math.pi**2 * t**2 * (1 + np.array([1, 2, 3, 10]) ** 2.0)),
        rtol=1e-13,
    )
    np.testing.assert_allclose(
        -np.log(B.delta_discrete(t, 7, 0.1)), B.log_inv_delta_discrete(t, 7, 0.1), rtol=1e-13
    )


# ----------------------------------------------------------------------------------------
# tau_schedule
# ----------------------------------------------------------------------------------------
def test_tau_exact_on_perfect_powers():
    # the floating-point trap the exact version avoids: 3125 ** (1/5) = 5.000000000000001
    assert math.ceil(3125 ** (1 / 5)) == 6
    assert B.tau_schedule(3125, 5) == 5
    assert B.tau_schedule(8, 3) == 2
    for k in (2, 3, 4, 5, 7):
        for r in range(1, 120):
            assert B.tau_schedule(r**k, k) == r
            assert B.tau_schedule(r**k + 1, k) == r + 1
            if r >= 2:
                assert B.tau_schedule(r**k - 1, k) == r
    big = 10**50 + 7
    assert B.tau_schedule(big**3, 3) == big
    assert B.tau_schedule(big**3 + 1, 3) == big + 1


@given(st.integers(1, 10**40), st.integers(1, 9))
def test_tau_defining_inequality(t, k):
    r = B.tau_schedule(t, k)
    assert isinstance(r, int)
    assert (r - 1) ** k < t <= r**k


@given(
    st.integers(1, 10**12), st.sampled_from([Fraction(5, 2), Fraction(7, 3), 2.5, Fraction(4, 3)])
)
def test_tau_rational_kappa(t, kappa):
    fr = Fraction(kappa)
    p, q = fr.numerator, fr.denominator
    r = B.tau_schedule(t, kappa)
    # r = ceil(t^(q/p)): least r with r^p >= t^q
    assert r**p >= t**q and (r - 1) ** p < t**q


def test_tau_vectorized_and_monotone():
    t = np.arange(1, 5001)
    tau = B.tau_schedule(t, 2)
    assert tau.dtype == np.int64 and tau.shape == t.shape
    assert np.all(np.diff(tau) >= 0)
    brute = np.array([next(r for r in range(1, 100) if r * r >= tt) for tt in t])
    np.testing.assert_array_equal(tau, brute)
    assert B.tau_schedule(np.array([[1.0, 27.0]]), 3).tolist() == [[1, 3]]
    huge = B.tau_schedule([2**200], 2)
    assert huge.dtype == object and huge[0] == 2**100
    with pytest.raises(ValueError, match="t must be a positive integer"):
        B.tau_schedule(2.5, 2)
    with pytest.raises(ValueError, match="t must be a positive integer"):
        B.tau_schedule(0, 2)
    with pytest.raises(ValueError, match="huge numerator"):
        B.tau_schedule(10, 4 / 3)
    with pytest.raises(ValueError, match="kappa must be > 0"):
        B.tau_schedule(10, 0)


# ----------------------------------------------------------------------------------------
# regret bounds: statements (sympy) and the proof chain
# ----------------------------------------------------------------------------------------
Ts, Ks, ds, dls, es, vs, Fs, Ls, Ds, kps, D0 = sp.symbols(
    "T K d delta epsilon v F L D kappa Delta0", positive=True
)
C_SYM = (1 + es) * (2 * sp.sqrt(2) + sp.Rational(5, 3)) * Fs
POW = es / (1 + es)
SYM_DISCRETE = (
    D0
    + C_SYM
    * Ts ** (1 / (1 + es))
    * (vs * (2 * sp.log(Ts) + sp.log(sp.pi**2 * Ks / (3 * dls)))) ** POW
)
SYM_COMPACT = (
    D0
    + C_SYM
    * Ts ** (1 / (1 + es))
    * (vs * (2 * (ds + 1) * sp.log(Ts) + ds * sp.log(ds) + sp.log(sp.pi**2 / (3 * dls)))) ** POW
    + sp.pi**2 * Ls * Ds / 6
)
SYM_DISCRETIZED = (
    D0
    + kps / (kps - 1) * Ls * Ds * Ts ** (1 - 1 / kps) * ds
    + C_SYM
    * Ts ** (1 / (1 + es))
    * (vs * ((2 + ds / kps) * sp.log(Ts) + ds * sp.log(2) + sp.log(sp.pi**2 / (3 * dls)))) ** POW
)

reg_params = st.fixed_dictionaries(
    {
        "T": st.integers(1, 10**7),
        "K": st.integers(1, 10**4),
        "d": st.integers(1, 12),
        "delta": st.floats(1e-6, 0.99),
        "eps": st.floats(0.05, 1.0),
        "v": st.floats(1.0, 1e3),
        "F": st.floats(0.1, 10.0),
        "L": st.floats(0.0, 5.0),
        "D": st.floats(0.1, 10.0),
        "kappa": st.floats(1.1, 8.0),
        "D0": st.floats(0.0, 1.0),
    }
)


@given(reg_params)
def test_regret_bounds_equal_sympy_statements(p):
    subs = {Ts: p["T"], Ks: p["K"], ds: p["d"], dls: p["delta"], es: p["eps"], vs: p["v"], Fs: p["F"],
            Ls: p["L"], Ds: p["D"], kps: p["kappa"], D0: p["D0"]}  # fmt: skip
    ref = float(SYM_DISCRETE.evalf(30, subs=subs))
    got = B.regret_bound_discrete(p["T"], p["K"], p["delta"], p["eps"], p["v"], p["F"], p["D0"])
    assert got == pytest.approx(ref, rel=1e-12)
    ref = float(SYM_COMPACT.evalf(30, subs=subs))
    got = B.regret_bound_compact(
        p["T"], p["d"], p["delta"], p["eps"], p["v"], p["F"], p["L"], p["D"], p["D0"]
    )
    assert got == pytest.approx(ref, rel=1e-12)
    ref = float(SYM_DISCRETIZED.evalf(30, subs=subs))
    got = B.regret_bound_discretized(
        p["T"], p["d"], p["kappa"], p["delta"], p["eps"], p["v"], p["F"], p["L"], p["D"], p["D0"]
    )
    assert got == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("eps", [0.2, 0.5, 1.0])
def test_regret_statement_dominates_proof_chain(eps):
    """Delta_0 + (c+ + c-) sum_t beta_t(x_t) (+ discretization terms) with the worst-case
    d = v_eps at every t is <= the theorem statements for every T = 1..20000
    ((A.21)-(A.25), (A.41)-(A.51), (A.56)-(A.67))."""
    T = np.arange(1, 20_001)
    v, F, delta, L, D = 3.0, 1.5, 0.1, 0.7, 2.0
    # discrete
    K = 25
    beta = B.beta_t(v, T, B.log_inv_delta_discrete(T, K, delta), eps)
    chain = B.data_dependent_regret_bound(0.3, beta, F, cumulative=True)
    stmt = B.regret_bound_discrete(T, K, delta, eps, v, F, 0.3)
    assert np.all(chain <= stmt * (1 + 1e-12))
    # compact: hypothetical grid tau_t = d t^2 gives L D d / tau_t = L D / t^2
    for d in (1, 3):
        beta = B.beta_t(v, T, B.log_inv_delta_compact(T, d, delta), eps)
        chain = B.data_dependent_regret_bound(0.0, beta, F, cumulative=True) + L * D * np.cumsum(
            1.0 / T**2
        )
        assert np.all(chain <= B.regret_bound_compact(T, d, delta, eps, v, F, L, D) * (1 + 1e-12))
    # discretized: L D d / tau_t with the exact tau_t
    for d, kappa in [(1, 2), (2, 2), (3, 3)]:
        beta = B.beta_t(v, T, B.log_inv_delta_discretized(T, d, kappa, delta), eps)
        tau = B.tau_schedule(T, kappa).astype(float)
        chain = B.data_dependent_regret_bound(
            0.0, beta, F, cumulative=True
        ) + L * D * d * np.cumsum(1.0 / tau)
        stmt = B.regret_bound_discretized(T, d, kappa, delta, eps, v, F, L, D)
        assert np.all(chain <= stmt * (1 + 1e-12))


def test_erratum_A25_sum_vs_integral():
    """(A.25): sum_{t=1}^T t^-a <= int_1^{T+1} t^-a is false (T = 1, a = 1/2: 1 > 0.828),
    but sum <= T^(1-a)/(1-a) holds (here over a grid of T and a)."""
    a = 0.5
    integral = integrate.quad(lambda t: t**-a, 1, 2)[0]
    assert 1.0 > integral == pytest.approx(2 * (math.sqrt(2) - 1), rel=1e-12)
    T = np.arange(1, 10_001)
    for a in (0.1, 1 / 3, 0.5, 0.9):
        partial = np.cumsum(T**-a)
        assert np.all(partial <= T ** (1 - a) / (1 - a) + 1e-9)


def test_regret_monotonicity_and_data_dependent_shapes():
    T = np.array([10, 100, 1000])
    r = B.regret_bound_discrete(T, 5, 0.1, 1.0, 2.0, 1.0)
    assert np.all(np.diff(r) > 0)
    assert B.regret_bound_discrete(100, 5, 0.01, 1.0, 2.0, 1.0) > B.regret_bound_discrete(
        100, 5, 0.1, 1.0, 2.0, 1.0
    )
    assert B.regret_bound_discrete(100, 5, 0.1, 1.0, 4.0, 1.0) > B.regret_bound_discrete(
        100, 5, 0.1, 1.0, 2.0, 1.0
    )
    assert B.regret_bound_discrete(100, 5, 0.1, 1.0, np.inf, 1.0) == np.inf
    b = np.ones((2, 4))
    assert B.data_dependent_regret_bound(0.0, b).shape == (2,)
    assert B.data_dependent_regret_bound(np.array([0.0, 1.0]), b, cumulative=True).shape == (2, 4)
    assert B.data_dependent_regret_bound(0.5, [0.1, 0.2]) == pytest.approx(
        0.5 + B.C_REGRET_SUM * 0.3
    )


# ----------------------------------------------------------------------------------------
# Lemma 4.4.1
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("sigma", [0.3, 1.0, 2.5])
def test_score_abs_means_by_quadrature(sigma):
    mu = 0.4
    nrm = stats.norm(mu, sigma)
    brk = [mu - sigma, mu, mu + sigma]
    e_mean = integrate.quad(
        lambda x: abs(x - mu) / sigma**2 * nrm.pdf(x), -np.inf, np.inf, points=None
    )[0]
    e_std = sum(
        integrate.quad(lambda x: abs((x - mu) ** 2 / sigma**2 - 1) / sigma * nrm.pdf(x), a, b)[0]
        for a, b in zip([-np.inf, *brk], [*brk, np.inf], strict=True)
    )
    # log-std score: d/ds log N(x; mu, e^{2s}) = (x - mu)^2 / sigma^2 - 1
    e_log = e_std * sigma
    assert B.gaussian_score_abs_mean(sigma, "mean") == pytest.approx(e_mean, rel=1e-9)
    assert B.gaussian_score_abs_mean(sigma, "std") == pytest.approx(e_std, rel=1e-9)
    assert B.gaussian_score_abs_mean(sigma, "log_std") == pytest.approx(e_log, rel=1e-9)
    assert B.gaussian_score_abs_mean(sigma, "log_std") == pytest.approx(
        4 * math.exp(-0.5) / math.sqrt(2 * math.pi)
    )


def _mu_of(xi_mean, log_std, f):
    s = math.exp(log_std)
    return integrate.quad(lambda x: f(x) * stats.norm.pdf(x, xi_mean, s), xi_mean - 12 * s, xi_mean + 12 * s, limit=300,
                          epsabs=1e-13, epsrel=1e-12)[0]  # fmt: skip


@given(
    st.floats(0.3, 2.0),
    st.floats(0.5, 5.0),
    st.floats(-2.0, 2.0),
    st.floats(0.2, 3.0),
    st.floats(-3.0, 3.0),
)
def test_lipschitz_bounded_payoff_holds(sigma, f_inf, mean, a, b):
    """|d mu / d xi| <= f_inf/2 E|score| for f in [0, f_inf]; derivatives by central
    differences (h = 1e-4, truncation error ~ 1e-9) of exactly integrated mu(xi)."""

    def f(x):
        return f_inf * 0.5 * (1 + math.tanh(a * x + b))

    h = 1e-4
    ls = math.log(sigma)
    d_mean = (_mu_of(mean + h, ls, f) - _mu_of(mean - h, ls, f)) / (2 * h)
    d_log = (_mu_of(mean, ls + h, f) - _mu_of(mean, ls - h, f)) / (2 * h)
    assert abs(d_mean) <= B.lipschitz_gaussian_hyperpolicy_bounded(sigma, f_inf, "mean") + 1e-6
    assert abs(d_log) <= B.lipschitz_gaussian_hyperpolicy_bounded(sigma, f_inf, "log_std") + 1e-6


def test_lipschitz_bounded_payoff_is_attained():
    """f = F 1{score > 0} attains the tight constant: d/dmu F P(theta > mu0) = F/(sqrt(2 pi) s)
    and d/dlog s F P(|theta - mu| > s0) = 2 phi(1) F (derivatives by finite differences)."""
    F, sigma, mu0 = 2.0, 0.7, 0.3
    h = 1e-5

    def p_above(mu, s):
        return stats.norm.sf(mu0, mu, s)

    d_mean = F * (p_above(mu0 + h, sigma) - p_above(mu0 - h, sigma)) / (2 * h)
    assert d_mean == pytest.approx(
        B.lipschitz_gaussian_hyperpolicy_bounded(sigma, F, "mean"), rel=1e-7
    )

    def p_outside(log_s):
        s = math.exp(log_s)
        return 2 * stats.norm.sf(mu0 + sigma, mu0, s)

    d_log = F * (p_outside(math.log(sigma) + h) - p_outside(math.log(sigma) - h)) / (2 * h)
    assert d_log == pytest.approx(
        B.lipschitz_gaussian_hyperpolicy_bounded(sigma, F, "log_std"), rel=1e-7
    )
    # the seed's (A.33) constant with J <= f_inf is exactly twice the tight one
    assert B.lipschitz_gaussian_hyperpolicy(sigma, F * (1 - 0.9), 0.9) == pytest.approx(
        2 * B.lipschitz_gaussian_hyperpolicy_bounded(sigma, F, "mean"), rel=1e-14
    )


def test_lipschitz_policy_and_hyperpolicy_formulas():
    e_abs = integrate.quad(lambda x: abs(x) * stats.norm.pdf(x), -np.inf, np.inf)[0]
    # erratum eq-A.30-integrand: int e^{-x^2}|x| = 1, int e^{-x^2/2}|x| = 2
    assert integrate.quad(lambda x: math.exp(-(x**2)) * abs(x), -np.inf, np.inf)[
        0
    ] == pytest.approx(1.0)
    assert integrate.quad(lambda x: math.exp(-(x**2) / 2) * abs(x), -np.inf, np.inf)[
        0
    ] == pytest.approx(2.0)
    phi_max, sigma, r_max, gamma = 3.0, 0.5, 2.0, 0.95
    assert B.lipschitz_gaussian_policy(phi_max, sigma, r_max, gamma) == pytest.approx(
        phi_max * e_abs / sigma * r_max / (1 - gamma) ** 2, rel=1e-9
    )
    assert B.lipschitz_gaussian_hyperpolicy(sigma, r_max, gamma) == pytest.approx(
        e_abs / sigma * r_max / (1 - gamma), rel=1e-9
    )
    H = 20
    assert B.lipschitz_gaussian_hyperpolicy(sigma, r_max, gamma, horizon=H) == pytest.approx(
        e_abs / sigma * r_max * sum(gamma**h for h in range(H)), rel=1e-9
    )
    # element-wise over coordinates
    assert B.lipschitz_gaussian_hyperpolicy(np.array([0.5, 1.0]), 1.0, 0.0).shape == (2,)


# ----------------------------------------------------------------------------------------
# Section 5.1.2 with mpmath Gaussian Rényi integrals
# ----------------------------------------------------------------------------------------
def _mp_renyi_integral(mp_, sp_, mq, sq, alpha, R=None):
    """int p^alpha q^(1-alpha) over R (or [-R, R]) with mpmath; = d_alpha^(alpha - 1)."""
    mpmath.mp.dps = 30

    def logpdf(z, m, s):
        return -((z - m) ** 2) / (2 * s**2) - mpmath.log(s) - mpmath.log(2 * mpmath.pi) / 2

    g = lambda z: mpmath.exp(alpha * logpdf(z, mp_, sp_) + (1 - alpha) * logpdf(z, mq, sq))  # noqa: E731
    lim = [-mpmath.inf, mp_, mpmath.inf] if R is None else [-R, -R / 2, 0, R / 2, R]
    return mpmath.quad(g, lim)


def _closed_form_d(mp_, sp_, mq, sq, alpha):
    """1-D Gaussian d_alpha (Gil et al. 2013 with the correct alpha/2 coefficient)."""
    s_a = alpha * sq**2 + (1 - alpha) * sp_**2
    D = alpha * (mp_ - mq) ** 2 / (2 * s_a) - math.log(
        s_a / (sp_ ** (2 * (1 - alpha)) * sq ** (2 * alpha))
    ) / (2 * (alpha - 1))
    return math.exp(D)


@pytest.mark.parametrize("alpha", [1.25, 1.5, 2.0])
def test_max_std_ratio_boundary(alpha):
    r = B.max_std_ratio(alpha)
    assert r == pytest.approx(math.sqrt(alpha / (alpha - 1)))
    # just inside: finite, matches the closed form
    sq = 0.8
    sp_ = 0.98 * r * sq
    assert B.renyi_finite_condition(sp_, sq, alpha)
    val = _mp_renyi_integral(0.3, sp_, -0.2, sq, alpha)
    assert float(val) ** (1 / (alpha - 1)) == pytest.approx(
        _closed_form_d(0.3, sp_, -0.2, sq, alpha), rel=1e-8
    )
    # just outside: the integral over [-R, R] grows without bound
    sp_out = 1.02 * r * sq
    assert not B.renyi_finite_condition(sp_out, sq, alpha)
    vals = [_mp_renyi_integral(0.3, sp_out, -0.2, sq, alpha, R) for R in (20, 40, 80)]
    assert vals[0] < vals[1] < vals[2]
    assert vals[2] > 1e3 * vals[0]


def test_seed_box_violates_assumption_and_corrected_box_does_not():
    """Seed Sec. 5.1.2: [sigma0, 2 sigma0] at eps = 1: sigma_P = 2 sigma_Q gives d_2 = inf."""
    s0 = 0.5
    assert not B.renyi_finite_condition(2 * s0, s0, 2.0)
    vals = [_mp_renyi_integral(0.0, 2 * s0, 0.0, s0, 2.0, R) for R in (5, 10, 20)]
    assert vals[2] > 1e6 * vals[0]  # divergent: p^2/q ~ exp(z^2 / (4 s0^2)) grows
    lo, hi = B.hyperpolicy_std_box(s0, 2.0, margin=0.05)
    assert lo == s0 and 1 < hi / lo < math.sqrt(2)
    for sp_, sq in [(hi, lo), (lo, hi), (hi, hi)]:
        assert B.renyi_finite_condition(sp_, sq, 2.0)
        assert math.isfinite(float(_mp_renyi_integral(1.0, sp_, -1.0, sq, 2.0)))
    with pytest.raises(ValueError, match="margin must lie in"):
        B.hyperpolicy_std_box(s0, 2.0, margin=0.5)
    with pytest.raises(ValueError, match="no box is needed"):
        B.hyperpolicy_std_box(s0, 1.0)
    assert B.max_std_ratio(0.7) == np.inf and B.max_std_ratio(1.0) == np.inf


def test_renyi_bound_fixed_std_against_mpmath():
    """d_{1+eps}(p_x || Phi) <= exp(2 (1+eps) d D^2 / sigma^2) for fixed-std arms in [-D, D]."""
    D, sigma, eps = 1.0, 0.8, 1.0
    alpha = 1 + eps
    bound = B.renyi_bound_fixed_std(D, sigma, eps)
    # opposite corners: equality
    worst = float(_mp_renyi_integral(D, sigma, -D, sigma, alpha)) ** (1 / eps)
    assert worst == pytest.approx(bound, rel=1e-9)
    # a mixture of behaviours in the box

    def mix_integral():
        mpmath.mp.dps = 30
        ms, ws = [-1.0, 0.2, 0.9], [0.5, 0.3, 0.2]

        def pdf(z, m):
            return mpmath.exp(-((z - m) ** 2) / (2 * sigma**2)) / (
                sigma * mpmath.sqrt(2 * mpmath.pi)
            )

        return mpmath.quad(lambda z: pdf(z, 0.7) ** alpha * sum(w * pdf(z, m) for m, w in zip(ms, ws, strict=True)) ** (1 - alpha), [-mpmath.inf, 0, mpmath.inf])  # fmt: skip

    assert float(mix_integral()) ** (1 / eps) <= bound
    # d dimensions multiply
    assert B.renyi_bound_fixed_std(D, sigma, eps, dim=3) == pytest.approx(bound**3, rel=1e-12)


# ----------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------
def test_validation_messages():
    with pytest.raises(ValueError, match="f_inf must be finite and > 0"):
        B.deviation_upper(0.0, 2.0, 10, 0.1, 1.0)
    with pytest.raises(ValueError, match="d_renyi must be >= 1"):
        B.deviation_upper(1.0, 0.5, 10, 0.1, 1.0)
    with pytest.raises(ValueError, match=r"delta must lie in \(0, 1\)"):
        B.delta_discrete(1, 3, 1.5)
    with pytest.raises(ValueError, match=r"eps must lie in \(0, 1\]"):
        B.regret_bound_discrete(10, 3, 0.1, 0.0, 2.0, 1.0)
    with pytest.raises(ValueError, match="K must be a positive integer"):
        B.delta_discrete(1, 2.5, 0.1)
    with pytest.raises(ValueError, match="t must be finite and >= 1"):
        B.delta_discrete(0, 2, 0.1)
    with pytest.raises(ValueError, match="v_eps must be >= 1"):
        B.regret_bound_discrete(10, 3, 0.1, 1.0, 0.5, 1.0)
    with pytest.raises(ValueError, match="kappa must be finite and > 1"):
        B.regret_bound_discretized(10, 2, 1.0, 0.1, 1.0, 2.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="L must be finite and >= 0"):
        B.regret_bound_compact(10, 2, 0.1, 1.0, 2.0, 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match=r"gamma must lie in \[0, 1\)"):
        B.lipschitz_gaussian_hyperpolicy(1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="coordinate must be"):
        B.gaussian_score_abs_mean(1.0, "var")
    with pytest.raises(ValueError, match="contains NaN"):
        B.beta_t(np.nan, 1, 1.0, 1.0)
    with pytest.raises(TypeError, match="got a bool"):
        B.beta_t(True, 1, 1.0, 1.0)
    with pytest.raises(ValueError, match="alpha must be finite and > 0"):
        B.max_std_ratio(0.0)
    with pytest.raises(ValueError, match="beta_values must be >= 0"):
        B.data_dependent_regret_bound(0.0, [-1.0])


def test_scalar_in_float_out():
    assert isinstance(B.delta_discrete(3, 2, 0.1), float)
    assert isinstance(B.regret_bound_discrete(3, 2, 0.1, 1.0, 2.0, 1.0), float)
    assert isinstance(B.exploration_bonus(2.0, 3, 1.0, 1.0), float)


def test_deviation_bounds_hold_with_an_upper_bound_of_the_divergence():
    """OPTIMIST uses d_bar >= d (Thm 5.1.1) in M and in the radius: with M = M_N(d_bar),
    Bernstein's terms computed with the true d are <= the radii computed with d_bar."""
    for n, d, eps, delta in [(10, 1.3, 1.0, 0.1), (500, 7.0, 0.3, 0.01), (3, 1.0, 0.6, 0.5)]:
        L = math.log(1 / delta)
        for d_bar in (d, 1.5 * d, 40 * d):
            M = E.adaptive_threshold(n, d_bar, eps, delta)
            var_true = M ** (1 - eps) * d**eps / n  # (4.4) with the true d
            bern = math.sqrt(2 * var_true * L) + M * L / (3 * n)
            assert bern <= B.deviation_upper(1.0, d_bar, n, delta, eps) * (1 + 1e-12)
            bias_true = M ** (-eps) * d**eps  # (4.3) with the true d
            assert bern + bias_true <= B.deviation_lower(1.0, d_bar, n, delta, eps) * (1 + 1e-12)


def test_erratum_truncation_can_increase_variance():
    """Seed remark after Lemma 4.1.1: "truncation can only reduce the variance" is false.

    Q uniform on {a, b}, p = (0.9, 0.1): w = (1.8, 0.2); f = (1/9, 1) in [0, 1] makes w f
    = 0.2 constant, so Var[IS] = 0 (N = 1), while with M = 1 the truncated terms are
    (1/9, 0.2): variance ((0.2 - 1/9)/2)^2 = 0.00198 > 0.  The bound (4.4) = d_2 = 1.64 holds.
    """
    q = np.array([0.5, 0.5])
    p = np.array([0.9, 0.1])
    f = np.array([1 / 9, 1.0])
    log_q, log_p = np.log(q), np.log(p)
    vals_full = [E.importance_sampling(log_p[[i]], log_q[[i]], f[[i]]) for i in range(2)]
    vals_tr = [
        E.truncated_importance_sampling(log_p[[i]], log_q[[i]], f[[i]], 1.0) for i in range(2)
    ]
    var_full = float(q @ np.square(vals_full) - (q @ vals_full) ** 2)
    var_tr = float(q @ np.square(vals_tr) - (q @ vals_tr) ** 2)
    assert var_full == pytest.approx(0.0, abs=1e-15)
    assert var_tr == pytest.approx(((0.2 - 1 / 9) / 2) ** 2, rel=1e-12)
    d2 = float(np.sum(p**2 / q))
    assert var_tr <= B.truncated_bh_variance_bound(1.0, 1.0, d2, 1.0, 1)


def test_tau_vectorized_fast_path_agrees_with_exact_integers():
    """Array inputs take a float path with exact integer fix-ups near integers; compare with
    the scalar integer path on perfect powers +- 1 up to 2^53 and on random t."""
    rng = np.random.default_rng(8)
    for k in (2, 3, 5, Fraction(5, 2)):
        fr = Fraction(k)
        p, q = fr.numerator, fr.denominator
        rmax = int((2**53 - 2) ** (q / p)) if q == 1 else 10**4
        r = np.unique(np.concatenate([np.arange(1, 200), rng.integers(2, rmax, 300)]))
        if q == 1:
            pw = np.array([int(x) ** p for x in r], dtype=object)
            t = np.array(
                [v + dv for v in pw for dv in (-1, 0, 1) if 1 <= v + dv < 2**53], dtype=np.int64
            )
        else:
            t = rng.integers(1, 2**40, 2000)
        got = B.tau_schedule(t, k)
        assert got.dtype == np.int64
        assert all(int(g) == B.tau_schedule(int(x), k) for g, x in zip(got, t, strict=True))


# ----------------------------------------------------------------------------- bad inputs
_NAN = float("nan")
BAD_INPUTS = [
    ("is-var-n0", lambda: B.is_variance_bound(1.0, 2.0, 0), "n must"),
    ("is-var-d2-below-1", lambda: B.is_variance_bound(1.0, 0.5, 10), "d2 must be >= 1"),
    ("is-var-f-negative", lambda: B.is_variance_bound(-1.0, 2.0, 10), "f_inf must"),
    ("is-var-f-nan", lambda: B.is_variance_bound(_NAN, 2.0, 10), "f_inf contains NaN"),
    ("bh-var-d2-nan", lambda: B.bh_variance_bound(1.0, _NAN, 10), "d2 contains NaN"),
    ("deviation-delta-0", lambda: B.deviation_upper(1.0, 2.0, 10, 0.0, 1.0), "delta must"),
    ("deviation-delta-1.5", lambda: B.deviation_lower(1.0, 2.0, 10, 1.5, 1.0), "delta must"),
    ("deviation-eps-0", lambda: B.deviation_lower(1.0, 2.0, 10, 0.5, 0.0), "eps must"),
    ("deviation-n-0", lambda: B.deviation_lower(1.0, 2.0, 0, 0.5, 1.0), "n must"),
    (
        "deviation-shapes",
        lambda: B.deviation_lower(1.0, [2.0, 3.0], [10, 20, 30], 0.5, 1.0),
        r"deviation_lower: .*d_renyi \(2,\), n \(3,\)",
    ),
    (
        "regret-shapes",
        lambda: B.regret_bound_discrete([10, 20], [3, 4, 5], 0.1, 1.0, 2.0, 1.0),
        r"regret_bound_discrete: .*T \(2,\), K \(3,\)",
    ),
    ("bonus-t-0", lambda: B.exploration_bonus(2.0, 0, 1.0, 1.0, 1.0), "t must"),
    ("bonus-log-inv-delta", lambda: B.exploration_bonus(2.0, 10, -1.0, 1.0, 1.0), "log_inv_delta"),
    ("delta-discrete-K-0", lambda: B.delta_discrete(10, 0, 0.2), "K must"),
    ("delta-compact-d-0", lambda: B.delta_compact(10, 0, 0.2), "d must"),
    ("delta-discretized-kappa-nan", lambda: B.delta_discretized(10, 2, _NAN, 0.2), "kappa"),
    ("log-inv-delta-delta-1", lambda: B.log_inv_delta_discrete(10, 5, 1.0), "delta must"),
    ("tau-t-0", lambda: B.tau_schedule(0, 3), "t must"),
    ("tau-t-float", lambda: B.tau_schedule(2.5, 3), "t must"),
    ("tau-kappa-0", lambda: B.tau_schedule(10, 0), "kappa must"),
    ("tau-kappa-negative", lambda: B.tau_schedule(10, -2), "kappa must"),
    ("regret-T-0", lambda: B.regret_bound_discrete(0, 10, 0.2, 1.0, 2.0, 1.0), "T must"),
    ("regret-delta0", lambda: B.regret_bound_discrete(9, 3, 0.2, 1.0, 2.0, 1.0, -1.0), "delta0"),
    ("regret-K-0", lambda: B.regret_bound_discrete(100, 0, 0.2, 1.0, 2.0, 1.0), "K must"),
    ("max-std-ratio-nan", lambda: B.max_std_ratio(_NAN), "alpha contains NaN"),
    ("finite-cond-sigma", lambda: B.renyi_finite_condition(-1.0, 1.0, 2.0), "sigma_p must"),
    ("finite-cond-alpha", lambda: B.renyi_finite_condition(1.0, 1.0, 0.0), "alpha must"),
    ("std-box-alpha-1", lambda: B.hyperpolicy_std_box(0.15, 1.0), "alpha=1.0 <= 1"),
    ("std-box-sigma", lambda: B.hyperpolicy_std_box(-0.15, 2.0), "sigma0 must"),
    ("std-box-margin", lambda: B.hyperpolicy_std_box(0.15, 2.0, margin=1.5), "margin must"),
    ("score-sigma", lambda: B.gaussian_score_abs_mean(-1.0), "sigma must"),
    ("c-regret-eps", lambda: B.c_regret(0.0), "eps must"),
    ("fixed-std-sigma", lambda: B.renyi_bound_fixed_std(1.0, 0.0, 1.0), "sigma must"),
]


@pytest.mark.parametrize(
    ("call", "match"), [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS]
)
def test_bad_inputs_raise_naming_the_argument(call, match):
    """Every bad input is a ValueError naming the argument (shape mismatches used to surface
    as numpy's 'operands could not be broadcast', naming no argument)."""
    with pytest.raises(ValueError, match=match):
        call()
