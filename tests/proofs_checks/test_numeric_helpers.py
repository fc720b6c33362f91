"""Unit tests of the numeric and statistical helpers of ``proofs_checks``.

Every quadrature routine is compared with an independent computation: closed forms derived by
hand in this file, ``mpmath``/``scipy.integrate``, or brute Monte Carlo with a stated
tolerance. The binomial helpers are compared with ``scipy.stats.binomtest``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import strategies as st
from scipy.stats import binom, binomtest

from proofs_checks.numeric.property import run_property
from proofs_checks.numeric.quadrature import (
    behaviour_mixture,
    bh_moments,
    exp_renyi_quad,
    expectation,
    gauss,
    gauss1d,
    log_renyi_integral,
    mix1d,
    renyi_dblquad_2d,
    renyi_grid_2d,
    renyi_mpmath_1d,
    renyi_quad,
)
from proofs_checks.numeric.summary import format_tightness, tightness
from proofs_checks.statistical.binomial import (
    binomial_sf_pvalue,
    clopper_pearson,
    clopper_pearson_upper,
    critical_count,
    min_detectable_rate,
    power_at,
    rate_test,
)


def _renyi_gauss_1d(mp, sp, mq, sq, a):
    """Hand-derived 1-D Gaussian D_alpha (alpha != 1), Gil et al. (2013)."""
    va = a * sq**2 + (1 - a) * sp**2
    if va <= 0:
        return math.inf
    return a * (mp - mq) ** 2 / (2 * va) - math.log(va / (sp ** (2 * (1 - a)) * sq ** (2 * a))) / (
        2 * (a - 1)
    )


# ------------------------------------------------------------------------------------------
# mixtures and quadrature
# ------------------------------------------------------------------------------------------
def test_mixture_logpdf_matches_scipy():
    from scipy.stats import norm

    m = mix1d([0.3, 0.7], [-1.0, 2.0], [0.5, 1.5])
    z = np.linspace(-5, 6, 101)
    ref = np.log(0.3 * norm.pdf(z, -1, 0.5) + 0.7 * norm.pdf(z, 2, 1.5))
    np.testing.assert_allclose(m.logpdf(z), ref, rtol=1e-12)
    assert expectation(m, lambda u: np.ones_like(u)) == pytest.approx(1.0, abs=1e-13)
    assert expectation(m, lambda u: u) == pytest.approx(0.3 * -1 + 0.7 * 2, abs=1e-12)


@pytest.mark.parametrize(
    "mp,sp,mq,sq,a",
    [
        (1.0, 1.0, 0.0, 1.0, 2.0),
        (0.3, 1.2, -0.5, 1.0, 1.5),
        (0.7, 0.6, 0.1, 1.3, 0.4),
        (-1.0, 0.8, 1.0, 1.1, 3.0),
    ],
)
def test_renyi_quad_and_mpmath_vs_closed_form(mp, sp, mq, sq, a):
    ref = _renyi_gauss_1d(mp, sp, mq, sq, a)
    assert renyi_quad(gauss1d(mp, sp), gauss1d(mq, sq), a) == pytest.approx(ref, rel=1e-10)
    assert renyi_mpmath_1d(mp, sp, mq, sq, a, dps=30) == pytest.approx(ref, rel=1e-12)


def test_kl_and_infinite_cases():
    # KL(N(1, 2^2) || N(0, 1)) = log(1/2) + (4 + 1)/2 - 1/2
    kl = math.log(0.5) + (4 + 1) / 2 - 0.5
    assert renyi_quad(gauss1d(1.0, 2.0), gauss1d(0.0, 1.0), 1.0) == pytest.approx(kl, rel=1e-12)
    assert renyi_mpmath_1d(1.0, 2.0, 0.0, 1.0, 1.0, dps=30) == pytest.approx(kl, rel=1e-12)
    # sd ratio 2 at alpha = 2: alpha sq^2 + (1 - alpha) sp^2 = 2 - 4 < 0
    assert math.isinf(log_renyi_integral(gauss1d(0, 2), gauss1d(0, 1), 2.0))
    assert math.isinf(exp_renyi_quad(gauss1d(0, 2), gauss1d(0, 1), 2.0))
    assert math.isinf(renyi_mpmath_1d(0, 2, 0, 1, 2.0))


def test_mixture_renyi_vs_mpmath():
    import mpmath

    p = gauss1d(0.4, 0.9)
    q = mix1d([0.4, 0.6], [-1.0, 1.0], [1.0, 0.8])
    a = 2.0

    def integrand(z):
        pz = mpmath.npdf(z, 0.4, 0.9)
        qz = 0.4 * mpmath.npdf(z, -1.0, 1.0) + 0.6 * mpmath.npdf(z, 1.0, 0.8)
        return pz**2 / qz

    ref = float(mpmath.log(mpmath.quad(integrand, [-mpmath.inf, -1, 0, 1, mpmath.inf])))
    assert renyi_quad(p, q, a) == pytest.approx(ref, rel=1e-10)


def test_2d_references_agree_with_closed_form():
    mp_, cp = np.array([0.3, 0.1]), np.array([[1.2, 0.3], [0.3, 0.9]])
    mq, cq = np.zeros(2), np.eye(2)
    a = 2.0
    # closed form (alpha/2 coefficient), from the definition with numpy linear algebra
    sa = a * cq + (1 - a) * cp
    dm = mp_ - mq
    ref = a / 2 * dm @ np.linalg.solve(sa, dm) - (
        np.linalg.slogdet(sa)[1] - (1 - a) * np.linalg.slogdet(cp)[1] - a * np.linalg.slogdet(cq)[1]
    ) / (2 * (a - 1))
    assert renyi_dblquad_2d(mp_, cp, mq, cq, a) == pytest.approx(ref, rel=1e-8)
    assert renyi_grid_2d(gauss(mp_, cp), gauss(mq, cq), a) == pytest.approx(ref, rel=1e-10)


# ------------------------------------------------------------------------------------------
# exact moments of the (truncated) balance heuristic vs brute Monte Carlo
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("M", [math.inf, 2.0, 0.7])
def test_bh_moments_vs_monte_carlo(M):
    """Exact mean and variance vs R = 200000 seeded repetitions.

    Tolerance: 5 Monte-Carlo standard errors for the mean and for the variance (the standard
    error of the sample variance is estimated from the squared deviations), a two-sided false
    alarm of about 6e-7 per comparison under the normal approximation.
    """
    p = mix1d([0.6, 0.4], [0.5, -1.0], [1.0, 0.7])
    qs = [gauss1d(0.0, 1.0), gauss1d(1.5, 0.8)]
    counts = [3, 2]

    def f(z):
        return 0.5 * (1 + np.tanh(z - 0.3))

    mom = bh_moments(p, qs, counts, f, M=M, eps=0.5)
    rng = np.random.default_rng(12345)
    R = 200_000
    phi = behaviour_mixture(qs, counts)
    z = np.concatenate(
        [
            q.means[0, 0] + q.sds[0] * rng.standard_normal((R, n))
            for q, n in zip(qs, counts, strict=True)
        ],
        axis=1,
    )
    w = np.exp(p.logpdf(z) - phi.logpdf(z))
    est = np.mean(np.minimum(M, w) * f(z), axis=1)
    se_mean = est.std() / math.sqrt(R)
    dev2 = (est - est.mean()) ** 2
    se_var = dev2.std() / math.sqrt(R)
    assert abs(est.mean() - mom.mean) <= 5 * se_mean
    assert abs(est.var() - mom.variance) <= 5 * se_var
    assert mom.bias == pytest.approx(mom.mu - mom.mean, abs=1e-12)
    if math.isinf(M):
        assert mom.mean == pytest.approx(mom.mu, rel=1e-12)  # BH is unbiased
    else:
        assert mom.bias > 0
    # d_{1+eps}(P||Phi)^eps = exp(eps D_{1+eps})
    assert mom.d_eps == pytest.approx(math.exp(0.5 * renyi_quad(p, phi, 1.5)), rel=1e-10)


def test_bh_moments_signed_f_and_indicator_breakpoint():
    p, q = gauss1d(0.3, 1.0), gauss1d(0.0, 1.2)

    def f(z):
        return np.where(z > 0.5, 1.0, -1.0)

    mom = bh_moments(p, [q], [4], f, M=3.0, f_breaks=[0.5])
    # mu = P(Z > 0.5) - P(Z <= 0.5) for Z ~ N(0.3, 1)
    from scipy.stats import norm

    assert mom.mu == pytest.approx(1 - 2 * norm.cdf(0.2), abs=1e-13)


# ------------------------------------------------------------------------------------------
# binomial helpers vs scipy.stats.binomtest
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("k,n", [(0, 50), (7, 50), (50, 50), (3, 20000), (1040, 20000)])
def test_clopper_pearson_vs_binomtest(k, n):
    lo, hi = clopper_pearson(k, n, 0.95)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    assert lo == pytest.approx(ci.low, abs=1e-9)
    assert hi == pytest.approx(ci.high, abs=1e-9)
    up = clopper_pearson_upper(k, n, 0.999)
    ci1 = binomtest(k, n, alternative="less").proportion_ci(confidence_level=0.999, method="exact")
    assert up == pytest.approx(ci1.high, abs=1e-9)


@pytest.mark.parametrize("k,n,p0", [(0, 100, 0.05), (12, 100, 0.05), (1040, 20000, 0.05)])
def test_pvalue_vs_binomtest(k, n, p0):
    ref = binomtest(k, n, p0, alternative="greater").pvalue
    assert binomial_sf_pvalue(k, n, p0) == pytest.approx(ref, rel=1e-10, abs=1e-300)


@pytest.mark.parametrize("n,p0", [(2000, 0.05), (20000, 0.01), (10000, 0.2), (30, 0.5)])
def test_critical_count_and_power(n, p0):
    a = 1e-3
    k = critical_count(n, p0, a)
    assert binom.sf(k - 1, n, p0) <= a < binom.sf(k - 2, n, p0)
    r1 = min_detectable_rate(n, p0, a, 0.9)
    assert r1 > p0
    assert power_at(n, r1, k) == pytest.approx(0.9, abs=1e-8)
    assert power_at(n, r1 * 0.99, k) < 0.9


def test_rate_test_decisions_and_validation():
    t = rate_test(3, 20000, 0.05)
    assert not t.reject and t.p_value == pytest.approx(1.0)
    t2 = rate_test(1200, 20000, 0.05)
    assert t2.reject and t2.p_value < 1e-3
    assert "delta" in t.summary()
    with pytest.raises(ValueError, match="k must be"):
        rate_test(5, 4, 0.1)
    with pytest.raises(ValueError, match="p0"):
        rate_test(1, 10, 1.5)


# ------------------------------------------------------------------------------------------
# hypothesis driver and tightness summaries
# ------------------------------------------------------------------------------------------
def test_run_property_finds_counterexample_and_keeps_records():
    out = run_property(st.floats(0, 10), lambda x: {"ok": x < 9.0, "x": x}, 200)
    assert out.counterexample is not None and out.counterexample["x"] >= 9.0
    assert not out.ok and out.n >= 1
    ok = run_property(st.floats(0, 1), lambda x: {"ok": True, "x": x}, 30)
    assert ok.ok and ok.n == 30


def test_run_property_propagates_bugs():
    def bad(x):
        raise ZeroDivisionError("bug")

    with pytest.raises(ZeroDivisionError):
        run_property(st.integers(0, 3), bad, 5)


def test_tightness_summary():
    t = tightness([1.0, 2.0, 4.0, math.inf])
    assert t == {"n": 3, "n_nonfinite": 1, "min": 1.0, "median": 2.0, "max": 4.0}
    assert "median 2" in format_tightness(t)
    assert "no finite" in format_tightness(tightness([math.inf]))


def test_renyi_quad_continuous_at_alpha_one():
    """The reference stays accurate for alpha within 1e-16..1e-3 of 1 (no cancellation)."""
    from mis_theory import Gaussian, renyi_divergence
    from proofs_checks.numeric.quadrature import gauss1d, renyi_quad

    p, q = gauss1d(0.3, 0.8), gauss1d(-0.5, 1.2)
    for a in (1.0, 1.0 + 2e-16, 1.0 + 1e-9, 1.0 - 1e-7, 1.0 + 5e-4, 1.002):
        ref = renyi_divergence(Gaussian(0.3, 0.64), Gaussian(-0.5, 1.44), a)
        assert abs(renyi_quad(p, q, a) - ref) < 1e-9
