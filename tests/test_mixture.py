"""Tests for mis_theory.mixture: bounds, quadrature, Monte Carlo and ESS estimates.

Every value is checked against an independent computation: mpmath.quad at 40 digits,
scipy.integrate on an independently written integrand, Monte Carlo with a stated tolerance,
or brute-force search over the feasible set of Lemma A.0.1.
"""

from __future__ import annotations

import contextlib
import math
import warnings

import mpmath as mp
import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

from mis_theory.distributions import Gaussian, GaussianMixture
from mis_theory.mixture import (
    ess_divergence_estimate,
    harmonic_mean_bound,
    log_harmonic_mean_bound,
    mixture_harmonic_bound,
    mixture_renyi_finite,
    renyi_monte_carlo,
    renyi_quadrature,
    variational_bound,
)
from mis_theory.renyi import renyi_divergence

ALPHAS = [0.3, 0.7, 1.0, 1.5, 2.0, 3.0]


@contextlib.contextmanager
def _no_warnings():
    """Turn every warning (RuntimeWarning, IntegrationWarning, ...) into an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# ----------------------------------------------------------------------------- strategies
@st.composite
def mixtures_1d(draw, max_k: int = 3):
    k = draw(st.integers(1, max_k))
    means = [draw(st.floats(-2.0, 2.0)) for _ in range(k)]
    sds = [draw(st.floats(0.3, 2.0)) for _ in range(k)]
    raw = np.array([draw(st.floats(0.1, 1.0)) for _ in range(k)])
    w = raw / raw.sum()
    return GaussianMixture(w, [Gaussian(m, s * s) for m, s in zip(means, sds, strict=True)])


@st.composite
def gaussians_1d(draw):
    return Gaussian(draw(st.floats(-2.0, 2.0)), draw(st.floats(0.3, 1.5)) ** 2)


@st.composite
def gaussians_2d(draw):
    m = [draw(st.floats(-1.5, 1.5)) for _ in range(2)]
    s1, s2 = draw(st.floats(0.4, 1.5)), draw(st.floats(0.4, 1.5))
    r = draw(st.floats(-0.6, 0.6))
    cov = [[s1 * s1, r * s1 * s2], [r * s1 * s2, s2 * s2]]
    return Gaussian(m, cov)


# ----------------------------------------------------------------------------- harmonic bound
def test_log_harmonic_mean_bound_matches_direct_formula():
    """-logsumexp(log w - D) equals 1/sum(w/d) computed directly (moderate values) and
    with mpmath (values where exp(-D) underflows in double precision)."""
    D = np.array([[0.1, 0.7, 2.0], [3.0, 0.2, 0.05]])
    w = np.array([0.2, 0.5, 0.3])
    direct = np.log(1.0 / np.sum(w / np.exp(D), axis=1))
    np.testing.assert_allclose(log_harmonic_mean_bound(D, w), direct, rtol=1e-14)
    big = np.array([800.0, 900.0, 1200.0])
    mp.mp.dps = 40
    ref = -mp.log(sum(mp.mpf(wi) * mp.exp(-mp.mpf(di)) for wi, di in zip(w, big, strict=True)))
    assert abs(float(log_harmonic_mean_bound(big, w)) - float(ref)) < 1e-12


def test_log_harmonic_mean_bound_infinite_entries():
    with _no_warnings():
        out = log_harmonic_mean_bound(np.array([[np.inf, np.inf], [np.inf, 1.0]]), [0.4, 0.6])
    assert out[0] == np.inf
    assert out[1] == pytest.approx(1.0 - math.log(0.6), rel=1e-14)
    # zero weights are ignored, even against an infinite divergence
    assert float(log_harmonic_mean_bound([np.inf, 0.5], [0.0, 1.0])) == pytest.approx(0.5)


def test_harmonic_bound_single_component_is_exact():
    p, q = Gaussian([0.2, -0.1], [1.0, 0.5]), Gaussian([0.0, 0.3], [1.3, 0.9])
    for a in ALPHAS:
        assert harmonic_mean_bound(p, q, a).D == pytest.approx(renyi_divergence(p, q, a), rel=1e-14)


@settings(max_examples=20)
@given(p=gaussians_1d(), q=mixtures_1d(), alpha=st.sampled_from(ALPHAS))
def test_harmonic_ge_quadrature_ge_zero_1d(p, q, alpha):
    """Thm 5.1.1 (and its extension to alpha in (0, 1)): bound >= quadrature >= 0."""
    with _no_warnings():
        h = harmonic_mean_bound(p, q, alpha)
        r = renyi_quadrature(p, q, alpha)
    assert r.D >= 0.0
    if math.isinf(r.D):
        assert math.isinf(h.D)
        return
    assert r.error < 1e-8
    assert h.D >= r.D - 1e-9 - r.error
    v = variational_bound(p, q, alpha)  # one-component target: equals the harmonic bound
    if math.isfinite(h.D):
        assert v.D == pytest.approx(h.D, rel=1e-9, abs=1e-11)


@settings(max_examples=6)
@given(
    p=gaussians_2d(),
    q1=gaussians_2d(),
    q2=gaussians_2d(),
    w=st.floats(0.2, 0.8),
    alpha=st.sampled_from([0.5, 1.0, 2.0]),
)
def test_harmonic_ge_quadrature_2d(p, q1, q2, w, alpha):
    q = GaussianMixture([w, 1.0 - w], [q1, q2])
    with _no_warnings():
        h = harmonic_mean_bound(p, q, alpha)
        r = renyi_quadrature(p, q, alpha)
    assert r.D >= 0.0
    if math.isfinite(r.D):
        assert r.error < 1e-8
        assert h.D >= r.D - 1e-9


def test_harmonic_bound_high_dimension_no_overflow():
    """d = 50: the bound stays finite when every d_k overflows a double, and it matches an
    mpmath evaluation of 1/sum(beta_k/d_k); it also lies above a Monte-Carlo estimate."""
    rng = np.random.default_rng(3)
    d = 50
    p = Gaussian(np.zeros(d), np.full(d, 1.0))
    comps = [Gaussian(rng.normal(0.0, 6.0, d), np.full(d, 1.2)) for _ in range(4)]
    w = np.array([0.1, 0.2, 0.3, 0.4])
    q = GaussianMixture(w, comps)
    with _no_warnings():
        h = harmonic_mean_bound(p, q, 2.0)
    assert np.all(h.component_D > 709)  # exp overflows
    mp.mp.dps = 30
    ref = -mp.log(
        sum(
            mp.mpf(wi) * mp.exp(-mp.mpf(float(dk))) for wi, dk in zip(w, h.component_D, strict=True)
        )
    )
    assert h.D == pytest.approx(float(ref), rel=1e-13)
    assert h.d == math.inf
    # a near pair in d = 50: bound above the Monte-Carlo interval's lower end
    q2 = GaussianMixture(
        [0.5, 0.5],
        [Gaussian(np.full(d, 0.05), np.full(d, 1.1)), Gaussian(np.full(d, -0.05), np.full(d, 1.0))],
    )
    b = harmonic_mean_bound(p, q2, 2.0)
    m = renyi_monte_carlo(p, q2, 2.0, 20000, np.random.default_rng(0), confidence=0.999)
    assert m.variance_finite
    assert b.D >= m.ci[0]


# ----------------------------------------------------------------------------- quadrature
def _mp_D(p_mu, p_var, w, mus, vars_, alpha, dps):
    mp.mp.dps = dps

    def N(x, m, v):
        return mp.exp(-((x - m) ** 2) / (2 * v)) / mp.sqrt(2 * mp.pi * v)

    a = mp.mpf(alpha)

    def f(x):
        phi = sum(
            mp.mpf(wk) * N(x, mp.mpf(mk), mp.mpf(vk))
            for wk, mk, vk in zip(w, mus, vars_, strict=True)
        )
        return N(x, mp.mpf(p_mu), mp.mpf(p_var)) ** a * phi ** (1 - a)

    pts = sorted({p_mu, *mus})
    I = mp.quad(f, [-mp.inf, *[mp.mpf(t) for t in pts], mp.inf])
    return mp.log(I) / (a - 1)


def test_quadrature_agrees_with_mpmath():
    """1-D reference at 40 digits (mpmath.quad, checked against 50 digits to 1e-30); our
    double-precision quadrature agrees to 1e-12 and within its own error estimate."""
    case = (0.3, 0.8, [0.25, 0.75], [-1.0, 1.2], [1.5, 0.6])
    for alpha in (0.5, 2.0, 3.5):
        ref40 = _mp_D(*case, alpha, 40)
        if alpha == 2.0:
            assert abs(ref40 - _mp_D(*case, alpha, 50)) < mp.mpf("1e-30")
        p = Gaussian(case[0], case[1])
        q = GaussianMixture(
            case[2], [Gaussian(m, v) for m, v in zip(case[3], case[4], strict=True)]
        )
        r = renyi_quadrature(p, q, alpha)
        diff = abs(r.D - float(ref40))
        assert diff < 1e-12
        assert diff <= 10 * r.error + 1e-15


def test_quadrature_extreme_scales():
    """sigma 1e-3 against sigma 1 (and a 1e-3 component far away): no overflow, no warning,
    1-D against mpmath and 2-D against the product structure."""
    p = Gaussian(0.0, 1e-6)
    q = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(3.0, 1e-6)])
    for alpha in (0.5, 2.0):
        with _no_warnings():
            r = renyi_quadrature(p, q, alpha)
            h = harmonic_mean_bound(p, q, alpha)
            v = variational_bound(p, q, alpha)
            m = renyi_monte_carlo(p, q, alpha, 20_000, np.random.default_rng(7), confidence=0.999)
        ref = _mp_D(0.0, 1e-6, [0.5, 0.5], [0.0, 3.0], [1.0, 1e-6], alpha, 30)
        assert r.D == pytest.approx(float(ref), rel=1e-10)
        assert h.D >= r.D - 1e-10
        assert v.D == pytest.approx(h.D, rel=1e-10)
        assert m.variance_finite and m.ci[0] <= r.D <= m.ci[1]  # false alarm ~1e-3 (CLT)
    # the narrow component sits on the target: quadrature must not step over it
    p2 = Gaussian(0.0, 1.0)
    q2 = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1e-6), Gaussian(0.5, 1.0)])
    with _no_warnings():
        r2 = renyi_quadrature(p2, q2, 0.5)
    ref2 = _mp_D(0.0, 1.0, [0.5, 0.5], [0.0, 0.5], [1e-6, 1.0], 0.5, 30)
    assert r2.D == pytest.approx(float(ref2), rel=1e-9)
    # 2-D, diagonal: a product of 1-D quantities only when the mixture has one component
    p3 = Gaussian([0.0, 0.0], [1e-6, 1.0])
    q3 = Gaussian([1e-3, 0.5], [2e-6, 1.5])
    with _no_warnings():
        r3 = renyi_quadrature(p3, GaussianMixture([1.0], [q3]), 2.0)
    assert r3.D == pytest.approx(renyi_divergence(p3, q3, 2.0), rel=1e-9)


def test_quadrature_infinite_cases_without_warnings():
    # 1-D: the target is wider than sqrt(alpha/(alpha-1)) times every component
    p = Gaussian(0.0, 4.0)
    q = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(1.0, 1.5)])
    with _no_warnings():
        assert renyi_quadrature(p, q, 2.0).D == math.inf
        assert renyi_quadrature(p, q, 2.0).d == math.inf
        assert harmonic_mean_bound(p, q, 2.0).D == math.inf
        assert variational_bound(p, q, 2.0).D == math.inf
        m = renyi_monte_carlo(p, q, 2.0, 100, np.random.default_rng(0))
    assert m.D == math.inf and not m.variance_finite
    assert not mixture_renyi_finite(p, q, 2.0)
    # boundary of the 1-D criterion: sigma_P^2 = alpha/(alpha-1) sigma_Q^2 is infinite
    assert not mixture_renyi_finite(Gaussian(0.0, 2.0), Gaussian(0.0, 1.0), 2.0)
    assert mixture_renyi_finite(Gaussian(0.0, 1.99), Gaussian(0.0, 1.0), 2.0)


def _exotic():
    vs = [np.array([math.cos(t), math.sin(t)]) for t in (0.0, math.pi / 3, 2 * math.pi / 3)]
    comps = []
    for v in vs:
        prec = np.eye(2) + 3.0 * np.outer(v, v)
        comps.append(Gaussian([0.0, 0.0], np.linalg.solve(prec, np.eye(2))))
    return Gaussian.standard(2), GaussianMixture([1 / 3] * 3, comps)


def test_mixture_finite_although_every_component_is_infinite():
    """Module docstring counterexample: in d = 2 every D_2(P||Q_k) is infinite (harmonic
    bound inf) yet D_2(P||Phi) is finite. The value is checked against an independent polar
    quadrature (scipy.quad in r inside scipy.quad in theta)."""
    p, q = _exotic()
    assert all(math.isinf(renyi_divergence(p, qk, 2.0)) for qk in q.components)
    assert harmonic_mean_bound(p, q, 2.0).D == math.inf
    assert mixture_renyi_finite(p, q, 2.0)
    r = renyi_quadrature(p, q, 2.0)
    assert math.isfinite(r.D)

    precs = [np.linalg.inv(c.cov) for c in q.components]  # test-side only
    half_logdets = [0.5 * math.log(np.linalg.det(P)) for P in precs]
    log2pi = math.log(2 * math.pi)

    def inner(th):
        u = np.array([math.cos(th), math.sin(th)])
        quad_k = [float(u @ P @ u) for P in precs]

        def ray(rr):
            r2 = rr * rr
            comps = [
                math.log(1 / 3) - 0.5 * a * r2 - log2pi + h
                for a, h in zip(quad_k, half_logdets, strict=True)
            ]
            top = max(comps)
            logphi = top + math.log(sum(math.exp(c - top) for c in comps))
            return math.exp(-r2 - 2 * log2pi - logphi) * rr

        return integrate.quad(ray, 0.0, np.inf, epsrel=1e-11, limit=200)[0]

    cuts = [k * math.pi / 6 for k in range(1, 12)]
    I = integrate.quad(inner, 0.0, 2 * math.pi, epsrel=1e-10, limit=200, points=cuts)[0]
    assert r.D == pytest.approx(math.log(I), rel=1e-7)


def test_mixture_finite_1d_matches_widest_component():
    q = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 0.5), Gaussian(2.0, 1.0)])
    for var_p in (1.5, 1.99, 2.01, 3.0):
        p = Gaussian(0.3, var_p)
        expect = 2.0 * 1.0 - var_p > 0  # alpha Sigma_widest + (1 - alpha) Sigma_P > 0 at alpha 2
        assert mixture_renyi_finite(p, q, 2.0) is expect


def test_gauss_hermite_3d_against_monte_carlo():
    """d = 3 Gauss-Hermite reference against a 2e5-sample Monte-Carlo 99.9% interval
    (false alarm about 1e-3 per alpha under the CLT; the MC variance is finite here)."""
    p = Gaussian([0.0, 0.5, 0.0], [1.0, 0.8, 1.2])
    q = GaussianMixture(
        [0.4, 0.6], [Gaussian([0, 0, 0], [1.5, 1.0, 1.0]), Gaussian([1, 1, 0], [0.9, 0.8, 1.3])]
    )
    for alpha, seed in ((0.5, 11), (2.0, 12)):
        r = renyi_quadrature(p, q, alpha)
        assert r.method == "gauss-hermite"
        assert r.error < 1e-7
        m = renyi_monte_carlo(p, q, alpha, 200_000, np.random.default_rng(seed), confidence=0.999)
        assert m.variance_finite
        assert m.ci[0] <= r.D <= m.ci[1]
        assert harmonic_mean_bound(p, q, alpha).D >= r.D


# ----------------------------------------------------------------------------- variational
def test_variational_single_target_equals_harmonic_and_a71():
    p = Gaussian(0.3, 1.0)
    q = GaussianMixture(
        [0.3, 0.5, 0.2], [Gaussian(0.0, 1.5), Gaussian(2.0, 0.8), Gaussian(-1.0, 1.2)]
    )
    for alpha in (0.5, 1.0, 2.0, 3.0):
        v = variational_bound(p, q, alpha)
        h = harmonic_mean_bound(p, q, alpha)
        assert v.status == "optimal"
        assert v.D == pytest.approx(h.D, rel=1e-12)
        if alpha <= 2.0:  # no coefficient pruned: the cvxpy solution itself is optimal
            assert v.solver_D == pytest.approx(h.D, rel=1e-8)
        else:  # c_2/c_1 = 2.3e9 > 1e8 is held at phi = 0 by the solver; polish re-opens it
            assert h.D <= v.solver_D <= h.D + 1e-4
        Dk = h.component_D
        a71 = q.weights * np.exp(-Dk) / np.sum(q.weights * np.exp(-Dk))
        np.testing.assert_allclose(v.phi[0], a71, rtol=1e-9)
        np.testing.assert_allclose(v.psi[0], q.weights, rtol=1e-12)


def _lemma_value(D, alpha, log_phi, log_psi):
    """Direct (test-side, mpmath) evaluation of the Lemma A.0.1 right-hand side, in nats,
    from log phi and log psi; terms with phi = 0 vanish (whatever c or psi)."""
    mp.mp.dps = 30
    a = mp.mpf(alpha)
    terms = []
    for dl, fl, sl in zip(np.ravel(D), np.ravel(log_phi), np.ravel(log_psi), strict=True):
        if fl == -np.inf:
            continue
        f, g, dd = mp.mpf(float(fl)), mp.mpf(float(sl)), mp.mpf(float(dl))
        if alpha == 1.0:
            terms.append(mp.exp(f) * (dd + f - g))
        else:
            terms.append(mp.exp((a - 1) * dd + a * f + (1 - a) * g))
    if alpha == 1.0:
        return float(mp.fsum(terms))
    return float(mp.log(mp.fsum(terms)) / (a - 1))


def test_variational_mixture_target_sandwich_and_optimality():
    """quadrature <= variational <= convexity+harmonic bound, and no random feasible
    (phi, psi) of the Lemma beats the returned optimum (500 Dirichlet draws)."""
    psi_mix = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(1.0, 0.5)])
    q = GaussianMixture([0.3, 0.7], [Gaussian(0.0, 1.5), Gaussian(2.0, 0.8)])
    rng = np.random.default_rng(5)
    for alpha in (0.5, 1.0, 2.0):
        v = variational_bound(psi_mix, q, alpha)

        def f(x, a=alpha):
            psi = 0.5 * stats.norm.pdf(x, 0, 1) + 0.5 * stats.norm.pdf(x, 1, math.sqrt(0.5))
            phi = 0.3 * stats.norm.pdf(x, 0, math.sqrt(1.5)) + 0.7 * stats.norm.pdf(
                x, 2, math.sqrt(0.8)
            )
            if a == 1.0:
                return psi * math.log(psi / phi) if psi > 0 else 0.0
            return psi**a * phi ** (1 - a)

        I = integrate.quad(f, -30, 30, points=[0, 1, 2], epsabs=0, epsrel=1e-12, limit=500)[0]
        true = I if alpha == 1.0 else math.log(I) / (alpha - 1)
        assert true <= v.D + 1e-12
        assert v.D <= mixture_harmonic_bound(psi_mix, q, alpha) + 1e-12
        np.testing.assert_allclose(v.phi.sum(axis=1), psi_mix.weights, rtol=1e-12)
        np.testing.assert_allclose(v.psi.sum(axis=0), q.weights, rtol=1e-12)
        D = np.array(
            [[renyi_divergence(pl, qk, alpha) for qk in q.components] for pl in psi_mix.components]
        )
        assert _lemma_value(D, alpha, v.log_phi, v.log_psi) == pytest.approx(v.D, rel=1e-10)
        for _ in range(500):
            phi = rng.dirichlet(np.ones(2), size=2) * psi_mix.weights[:, None]
            psi = rng.dirichlet(np.ones(2), size=2).T * q.weights[None, :]
            assert _lemma_value(D, alpha, np.log(phi), np.log(psi)) >= v.D - 1e-9


def test_variational_huge_and_infinite_coefficients():
    """c_lk spanning 1e-300 .. inf: the log-space scaling keeps the solver sane."""
    psi_mix = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(40.0, 1.0)])
    q = GaussianMixture(
        [0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(40.0, 0.3)]
    )  # D(P_2||Q_2) = inf at alpha 2
    with _no_warnings():
        v = variational_bound(psi_mix, q, 2.0)
    D = np.array(
        [[renyi_divergence(pl, qk, 2.0) for qk in q.components] for pl in psi_mix.components]
    )
    assert math.isinf(D[1, 1]) and D[1, 0] > 700
    assert math.isfinite(v.D)
    assert v.phi[1, 1] == 0.0
    # the only finite route for P_2 is Q_1, so the bound must be at least ~D[1,0]/2 nats
    assert v.D <= mixture_harmonic_bound(psi_mix, q, 2.0) + 1e-9
    assert v.D == pytest.approx(_lemma_value(D, 2.0, v.log_phi, v.log_psi), rel=1e-12)
    # P_2 = N(40, 1) can only use Q_1 = N(0, 1), D_2 = 1600: the bound is 1600 - log 2 + O(1e-9)
    assert v.D == pytest.approx(1600.0 - math.log(2.0), abs=1e-6)


# ----------------------------------------------------------------------------- Monte Carlo
def test_monte_carlo_ci_coverage():
    """200 seeds, n = 4000, nominal 95% interval against the quadrature value, two orders
    (alpha = 0.4 with z ~ P, alpha = 2 with the default defensive sampler).
    We require at least 177 covers per order: under nominal coverage
    P(Bin(200, 0.95) < 177) = 7.2e-5 (1.0e-3 even at a true coverage of 0.94), so the
    false-alarm probability is <= 1.5e-4 for the test; a true coverage of 0.85 is caught with
    probability 0.90 per order."""
    p = Gaussian(0.3, 1.0)
    q = GaussianMixture([0.3, 0.7], [Gaussian(0.0, 1.5), Gaussian(2.0, 0.8)])
    assert stats.binom.cdf(176, 200, 0.95) < 1e-4
    assert stats.binom.sf(176, 200, 0.85) < 0.1
    seeds = np.random.SeedSequence(2024).spawn(200)
    for alpha, sampler in ((0.4, "target"), (2.0, "defensive")):
        ref = renyi_quadrature(p, q, alpha).D
        covers = 0
        for s in seeds:
            m = renyi_monte_carlo(p, q, alpha, 4000, np.random.default_rng(s), sampler=sampler)
            covers += m.ci[0] <= ref <= m.ci[1]
        assert m.variance_finite
        assert covers >= 177, (alpha, covers)


def test_monte_carlo_deterministic_and_kl():
    p = Gaussian([0.0, 0.2], [1.0, 0.7])
    q = GaussianMixture(
        [0.5, 0.5], [Gaussian([0.0, 0.0], [1.2, 1.0]), Gaussian([1.0, 0.0], [1.0, 1.0])]
    )
    a = renyi_monte_carlo(p, q, 2.0, 500, np.random.default_rng(9))
    b = renyi_monte_carlo(p, q, 2.0, 500, np.random.default_rng(9))
    assert a == b
    e1 = ess_divergence_estimate(p, q, 500, np.random.default_rng(9))
    e2 = ess_divergence_estimate(p, q, 500, np.random.default_rng(9))
    assert e1 == e2
    m = renyi_monte_carlo(p, q, 1.0, 100_000, np.random.default_rng(4), confidence=0.999)
    r = renyi_quadrature(p, q, 1.0)
    assert m.ci[0] <= r.D <= m.ci[1]  # false alarm ~1e-3 (CLT)


def test_monte_carlo_variance_flag():
    """Var[(p/q)^(alpha-1)] under P is finite iff (2a-1) s_q^2 + (2-2a) s_p^2 > 0
    (at alpha = 2: s_p^2 < 1.5 s_q^2)."""
    q = Gaussian(0.0, 1.0)
    kw = {"sampler": "target"}
    m1 = renyi_monte_carlo(Gaussian(0.0, 1.4), q, 2.0, 100, np.random.default_rng(0), **kw)
    m2 = renyi_monte_carlo(Gaussian(0.0, 1.6), q, 2.0, 100, np.random.default_rng(0), **kw)
    assert m1.variance_finite and not m2.variance_finite
    assert math.isfinite(m2.D)
    # z ~ Phi: order 2 alpha = 4 needs 4 - 3 * 1.4 > 0: infinite already at 1.4
    m3 = renyi_monte_carlo(
        Gaussian(0.0, 1.4), q, 2.0, 100, np.random.default_rng(0), sampler="behaviour"
    )
    assert not m3.variance_finite
    # the default defensive sampler has bounded weights
    assert renyi_monte_carlo(
        Gaussian(0.0, 1.6), q, 2.0, 100, np.random.default_rng(0)
    ).variance_finite


# ----------------------------------------------------------------------------- ESS
def test_ess_estimate_is_unreliable():
    """Seed Sec. 5.5 reports d_2 = t/ESS as useless; measured: for P = N(3, 1),
    Phi = N(0, 1) (true d_2 = e^9 = 8103) the median over 100 seeds at n = 1000 is below
    true/50 (measured ~85: two orders of magnitude low), and the estimate can never exceed n,
    while renyi_monte_carlo (z ~ P) on the same budget has its median within a factor 2."""
    p, q = Gaussian(3.0, 1.0), Gaussian(0.0, 1.0)
    true = math.exp(renyi_divergence(p, q, 2.0))
    assert true == pytest.approx(math.exp(9.0), rel=1e-12)
    ests = [ess_divergence_estimate(p, q, 1000, np.random.default_rng(s)).d for s in range(100)]
    assert max(ests) <= 1000 + 1e-9
    assert np.median(ests) < true / 50
    mc = [
        renyi_monte_carlo(p, q, 2.0, 1000, np.random.default_rng(s), sampler="target").d
        for s in range(100)
    ]
    assert true / 2 < np.median(mc) < true * 2
    # and it is consistent for a close pair: d_2 = e^{0.01}; 2e5 samples within 6
    # delta-method standard errors of mean(w^2)/mean(w)^2, from the closed-form moments
    # E_Phi[w^k] = exp(k(k-1) m^2 / 2) (SE 3.2e-5; false alarm 2e-9 under the CLT; an error
    # of (6 + 3.1) SE = 3.0e-4 is detected w.p. >= 0.999). The former tolerance (1%) also
    # accepted d = 1, i.e. an estimator blind to the 0.01-nat divergence.
    m = 0.1
    e = ess_divergence_estimate(Gaussian(m, 1.0), q, 200_000, np.random.default_rng(1))
    assert e.consistent and e.variance_finite
    mom = [math.exp(k * (k - 1) * m**2 / 2) for k in range(5)]
    d2 = mom[2]
    var = (mom[4] - mom[2] ** 2) + 4 * d2**2 * (mom[2] - 1) - 4 * d2 * (mom[3] - mom[2])
    se = math.sqrt(var / e.n)
    assert abs(e.d - d2) < 6 * se
    assert abs(1.0 - d2) > 9.1 * se  # the test can tell d_2 from 1


# ----------------------------------------------------------------------------- validation
def test_input_validation():
    p = Gaussian(0.0, 1.0)
    q = GaussianMixture([0.5, 0.5], [Gaussian(0.0, 1.0), Gaussian(1.0, 1.0)])
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="alpha"):
            harmonic_mean_bound(p, q, bad)
        with pytest.raises(ValueError, match="alpha"):
            renyi_quadrature(p, q, bad)
    with pytest.raises(ValueError, match="dimension"):
        harmonic_mean_bound(Gaussian([0.0, 0.0], [1.0, 1.0]), q, 2.0)
    with pytest.raises(ValueError, match="dimension"):
        variational_bound(p, Gaussian([0.0, 0.0], [1.0, 1.0]), 2.0)
    with pytest.raises(ValueError, match="empty"):
        GaussianMixture([], [])
    with pytest.raises(ValueError, match="sum to 1"):
        GaussianMixture([0.5, 0.6], [Gaussian(0.0, 1.0), Gaussian(1.0, 1.0)])
    with pytest.raises(ValueError, match="sum to 1"):
        log_harmonic_mean_bound([0.1, 0.2], [0.5, 0.6])
    with pytest.raises(ValueError, match="NaN"):
        log_harmonic_mean_bound([0.1, float("nan")], [0.5, 0.5])
    with pytest.raises(ValueError, match="empty"):
        log_harmonic_mean_bound(np.zeros((2, 0)), np.zeros(0))
    with pytest.raises(TypeError, match="mixture"):
        harmonic_mean_bound(p, [0.5, 0.5], 2.0)
    with pytest.raises(TypeError, match="Gaussian"):
        renyi_quadrature(q, q, 2.0)
    with pytest.raises(ValueError, match="d <= 3"):
        renyi_quadrature(Gaussian.standard(4), Gaussian.standard(4), 2.0)
    with pytest.raises(ValueError, match="n"):
        renyi_monte_carlo(p, q, 2.0, 1, np.random.default_rng(0))
    with pytest.raises(TypeError, match="Generator"):
        renyi_monte_carlo(p, q, 2.0, 10, 0)
    with pytest.raises(ValueError, match="confidence"):
        renyi_monte_carlo(p, q, 2.0, 10, np.random.default_rng(0), confidence=1.5)


def test_monte_carlo_far_tail_mass():
    """A 2-D case (found by a random stress run) where the integrand peaks ~14 target standard
    deviations from P's mean: sampling from P gives intervals that exclude the truth, the
    default defensive sampler covers it. Reference: quadrature, checked against an
    independent 1201^2 Riemann sum over the quadrature box (the integrand is smooth; the
    Riemann sum converges geometrically)."""
    p = Gaussian(
        [-1.6793880577262934, 0.992841036081797],
        [[0.4995265539131553, -0.08718640067275599], [-0.08718640067275599, 0.5257982350961862]],
    )
    q = GaussianMixture(
        [0.93859541441042, 0.061404585589579855],
        [
            Gaussian(
                [0.9083858911106355, -0.14074496535609793],
                [
                    [0.4232121432080198, -0.02464305759447077],
                    [-0.02464305759447077, 0.5021829950825811],
                ],
            ),
            Gaussian(
                [0.5010587302152065, -0.21644972138483265],
                [
                    [4.621851069933464, 0.2878080319081879],
                    [0.2878080319081879, 0.27765832272135493],
                ],
            ),
        ],
    )
    r = renyi_quadrature(p, q, 3.0)
    xs, ys = np.linspace(-27.2, -0.8, 1201), np.linspace(-3.3, 19.8, 1201)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], axis=1)
    lf = 3.0 * p.logpdf(pts) - 2.0 * q.logpdf(pts)
    top = lf.max()
    riemann = (top + math.log(np.sum(np.exp(lf - top)) * (xs[1] - xs[0]) * (ys[1] - ys[0]))) / 2.0
    assert r.D == pytest.approx(riemann, abs=1e-8)
    assert harmonic_mean_bound(p, q, 3.0).D >= r.D
    bad = renyi_monte_carlo(p, q, 3.0, 100_000, np.random.default_rng(1), sampler="target")
    assert bad.variance_finite and bad.ci[1] < r.D - 15.0  # finite variance, yet 20 nats off
    good = renyi_monte_carlo(p, q, 3.0, 20_000, np.random.default_rng(2), confidence=0.999)
    assert good.sampler == "defensive"
    assert good.ci[0] <= r.D <= good.ci[1]  # false alarm ~1e-3 (CLT; 94/100 at 95% measured)


@pytest.mark.parametrize(
    ("D", "w", "match"),
    [
        ([-0.5, 2.0], [0.5, 0.5], r"D_components contains -0\.5"),
        ([-np.inf, 2.0], [0.5, 0.5], "D_components contains -inf"),
        ([np.nan, 2.0], [0.5, 0.5], "NaN"),
        ([1.0, 2.0, 3.0], [0.5, 0.5], "do not broadcast"),
        ([1.0, 2.0], [1.5, -0.5], "non-negative"),
        ([1.0, 2.0], [0.5, 0.6], "sum to 1"),
    ],
)
def test_log_harmonic_mean_bound_rejects_bad_divergences(D, w, match):
    """A negative 'divergence' would give a bound below 0 (was accepted silently)."""
    with pytest.raises(ValueError, match=match):
        log_harmonic_mean_bound(D, w)


def test_log_harmonic_mean_bound_accepts_zero_and_inf():
    """Boundary values are legal: D = 0 (equal distributions) and +inf (no overlap); the
    value is checked against the direct formula -log sum_k w_k exp(-D_k)."""
    out = log_harmonic_mean_bound([0.0, np.inf, 1.0], [0.25, 0.25, 0.5])
    assert float(out) == pytest.approx(-math.log(0.25 + 0.5 * math.exp(-1.0)), rel=1e-14)
    assert float(log_harmonic_mean_bound([np.inf, np.inf], [0.5, 0.5])) == math.inf


def test_monte_carlo_sampler_error_names_the_accepted_values():
    """The message listed 'envelope', which is not accepted; the default is 'defensive'."""
    p = Gaussian(0.0, 1.0)
    with pytest.raises(ValueError, match="'defensive' \\(the default\\), 'target' or 'behaviour'"):
        renyi_monte_carlo(p, p, 2.0, 10, np.random.default_rng(0), sampler="envelope")


def test_harmonic_bound_of_identical_distributions_is_plus_zero():
    """D(P||P) = 0 exactly, printed as 0.0 (was -0.0 from -logsumexp([0]))."""
    p = Gaussian(0.3, 2.0)
    D = harmonic_mean_bound(p, GaussianMixture([1.0], [p]), 2.0).D
    assert D == 0.0 and math.copysign(1.0, D) == 1.0


# ----------------------------------------------------------------------------- issue 10 sweeps
# Independent high-precision references: the Gaussian-to-Gaussian closed form evaluated in
# mpmath (60 digits) from the exact float inputs, and, for mixtures in 1-D, mpmath.quad of
# the integrand written here. Covariances with condition numbers up to 1e8 (eigenvalue
# ratio), alpha log-uniform in [1e-3, 1e3] plus 1 and 1 +- 1e-15.
_SPECIAL_ALPHAS = [1.0, 1.0 + 1e-15, 1.0 - 1e-15, 1.0 + 1e-4, 1.0 - 0.04, 1.01]
_N_EX = settings.default.max_examples  # 25 in the ci profile, 500 in thorough
_NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)  # slow cases: report, don't shrink


def _alphas() -> st.SearchStrategy[float]:
    return st.one_of(
        st.sampled_from(_SPECIAL_ALPHAS),
        st.floats(-3.0, 3.0).map(lambda u: float(10.0**u)),
    )


@st.composite
def _spd(draw: st.DrawFn, d: int) -> np.ndarray:
    """Random SPD matrix: log10 scale in [-2, 2], log10 condition number in [0, 8]."""
    scale = 10.0 ** draw(st.floats(-2.0, 2.0))
    if d == 1:
        return np.array([[scale]])
    cond = 10.0 ** draw(st.floats(0.0, 8.0))
    th = draw(st.floats(0.0, math.pi))
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    S = R @ np.diag([scale, scale / cond]) @ R.T
    return 0.5 * (S + S.T)


def _mp_closed_form(mp_: np.ndarray, Sp: np.ndarray, mq: np.ndarray, Sq: np.ndarray, a: float):
    """D_alpha(N(mp, Sp) || N(mq, Sq)) at 60 digits from the exact float inputs (mpmath)."""
    with mp.workdps(60):
        k = len(mp_)
        P = mp.matrix([[mp.mpf(float(x)) for x in r] for r in Sp])
        Q = mp.matrix([[mp.mpf(float(x)) for x in r] for r in Sq])
        dm = mp.matrix([mp.mpf(float(x)) - mp.mpf(float(y)) for x, y in zip(mq, mp_, strict=True)])
        A = mp.mpf(a)
        if A == 1:
            Qi = Q**-1
            tr = sum((Qi * P)[i, i] for i in range(k))
            return float((tr + (dm.T * Qi * dm)[0] - k + mp.log(mp.det(Q) / mp.det(P))) / 2)
        Sa = A * Q + (1 - A) * P
        if min(mp.eigsy(Sa)[0]) <= 0:
            return math.inf
        t = A - 1
        # log |Sa| - (1-A) log|P| - A log|Q| = log|I + t (I - Q^{-1/2} P Q^{-1/2})|-type
        # expression; evaluated directly at 60 digits (cancellation is harmless there)
        val = A / 2 * (dm.T * Sa**-1 * dm)[0] - (
            mp.log(mp.det(Sa)) - (1 - A) * mp.log(mp.det(P)) - A * mp.log(mp.det(Q))
        ) / (2 * t)
        return float(val)


def _quad_ok(res, ref: float) -> None:
    """The quadrature value lies within its own error bar of the reference (slack: 4 ulps)."""
    if math.isinf(ref):
        assert math.isinf(res.D), (res, ref)
        return
    assert math.isfinite(res.D) and math.isfinite(res.error) and res.error >= 0.0
    slack = 4.0 * np.finfo(float).eps * max(1.0, abs(ref))
    assert abs(res.D - ref) <= res.error + slack, (res, ref)


@settings(max_examples=_N_EX)
@given(a=_alphas(), data=st.data())
def test_quadrature_within_its_error_1d_closed_form(a, data):
    """1-D, one component: |D - mpmath closed form| <= error (variance ratios up to 1e8)."""
    sp, sq = data.draw(_spd(1)), data.draw(_spd(1))
    mp_, mq = [data.draw(st.floats(-3, 3))], [data.draw(st.floats(-3, 3))]
    ref = _mp_closed_form(np.array(mp_), sp, np.array(mq), sq, a)
    with _no_warnings():
        res = renyi_quadrature(Gaussian(mp_, sp), Gaussian(mq, sq), a)
    _quad_ok(res, ref)


@settings(max_examples=max(8, _N_EX // 3), phases=_NO_SHRINK)
@given(a=_alphas(), data=st.data())
def test_quadrature_within_its_error_2d_closed_form(a, data):
    """2-D, one component, condition numbers up to 1e8 in both P and Q, random rotations."""
    Sp, Sq = data.draw(_spd(2)), data.draw(_spd(2))
    mp_ = np.array([data.draw(st.floats(-2, 2)), data.draw(st.floats(-2, 2))])
    mq = np.array([data.draw(st.floats(-2, 2)), data.draw(st.floats(-2, 2))])
    ref = _mp_closed_form(mp_, Sp, mq, Sq, a)
    with _no_warnings():
        res = renyi_quadrature(Gaussian(mp_, Sp), Gaussian(mq, Sq), a)
    _quad_ok(res, ref)
    if math.isfinite(ref):  # the closed form of the library, too (SVD spectrum)
        assert abs(renyi_divergence(Gaussian(mp_, Sp), Gaussian(mq, Sq), a) - ref) <= 1e-7 * max(
            1.0, ref
        )


def test_quadrature_issue_10_ill_conditioned_example():
    """The issue's example: 6.631 +- 0.0043 before (exact 14.938), now within its error."""
    r = 0.9999999999999
    Sp = np.array([[1.0, r], [r, 1.0]])
    Sq = np.array([[1.0, 0.3], [0.3, 0.8]])
    mq = np.array([0.5, -0.2])
    ref = _mp_closed_form(np.zeros(2), Sp, mq, Sq, 2.0)
    assert abs(ref - 14.938074032842483) < 1e-12
    res = renyi_quadrature(Gaussian([0.0, 0.0], Sp), Gaussian(mq, Sq), 2.0)
    _quad_ok(res, ref)
    # the value is within 3e-14 of mpmath; the error bar (2.6e-6) includes the measured
    # sensitivity of double-precision evaluations to the factorisation of the inputs
    assert res.converged and res.error < 1e-5


def _mp_mixture_1d(mp_: float, vp: float, comps, a: float) -> float:
    """D_alpha(P || Phi) in 1-D by mpmath.quad at 30 digits, split at every mean +- k sd.

    Near alpha = 1 (|t| < 1e-3) the identity D = log1p(t J)/t, J = int p expm1(t w)/t,
    avoids the 1/t cancellation at the reference's own precision."""
    with mp.workdps(30):
        P = (mp.mpf(mp_), mp.mpf(vp))
        C = [(mp.mpf(w), mp.mpf(m), mp.mpf(v)) for w, m, v in comps]

        def logn(x, m, v):
            return -((x - m) ** 2) / (2 * v) - mp.log(2 * mp.pi * v) / 2

        def logphi(x):
            return mp.log(mp.fsum(w * mp.exp(logn(x, m, v)) for w, m, v in C if w > 0))

        A = mp.mpf(a)
        t = A - 1
        near = abs(t) < mp.mpf("1e-3")

        def f(x):
            lp = logn(x, *P)
            if near:
                w = lp - logphi(x)
                return mp.exp(lp) * (w if t == 0 else mp.expm1(t * w) / t)
            return mp.exp(A * lp + (1 - A) * logphi(x))

        pts = set()
        for m, v in [P] + [(m, v) for _, m, v in C]:
            s = mp.sqrt(v)
            pts.update(m + k * s for k in (-40, -12, -6, -3, -1, 0, 1, 3, 6, 12, 40))
        pts = sorted(pts)
        val = mp.quad(f, [-mp.inf] + pts + [mp.inf])
        if near:
            return float(val if t == 0 else mp.log1p(t * val) / t)
        return float(mp.log(val) / t)


@settings(max_examples=max(6, _N_EX // 4), phases=_NO_SHRINK)
@given(a=st.one_of(st.sampled_from([1.0, 1 + 1e-15, 1 - 1e-15, 2.0, 0.5]), _alphas()), data=st.data())
def test_quadrature_within_its_error_1d_mixture(a, data):
    """1-D mixtures of 1-3 components (sd ratios up to 1e4, i.e. variance ratios 1e8) against
    mpmath.quad; alpha > 1 with a divergent integral must give inf (checked analytically)."""
    K = data.draw(st.integers(1, 3))
    w = np.array([data.draw(st.floats(0.05, 1.0)) for _ in range(K)])
    w = w / w.sum()
    comps = [
        (float(w[k]), data.draw(st.floats(-3, 3)), float(10.0 ** data.draw(st.floats(-4, 4))))
        for k in range(K)
    ]
    mp_, vp = data.draw(st.floats(-2, 2)), float(10.0 ** data.draw(st.floats(-2, 2)))
    q = GaussianMixture(w, [Gaussian(m, v) for _, m, v in comps])
    p = Gaussian(mp_, vp)
    finite = a <= 1.0 or any(a * v + (1 - a) * vp > 0 for _, _, v in comps)
    with _no_warnings():
        res = renyi_quadrature(p, q, a)
    if not finite:
        assert math.isinf(res.D)
        return
    ref = _mp_mixture_1d(mp_, vp, comps, a)
    _quad_ok(res, ref)


@settings(max_examples=max(8, _N_EX // 3), phases=_NO_SHRINK)
@given(a=_alphas(), d=st.sampled_from([1, 2]), data=st.data())
def test_monte_carlo_sweep_never_negative_and_consistent(a, d, data):
    """Monte Carlo over the same random pairs: D >= 0, no NaN, no warning, inf exactly when
    the closed form is inf, D inside its own interval, and (finite variance) within 8
    standard errors of the mpmath value: under the CLT a false alarm has probability
    ~1e-15 per example (<= 1e-13 for 500 examples); it detects a bias of 8 se (the
    alpha = 1 + 1e-15 estimate of -1.16e13 is 1e14 se away)."""
    Sp, Sq = data.draw(_spd(d)), data.draw(_spd(d))
    mp_ = np.array([data.draw(st.floats(-2, 2)) for _ in range(d)])
    mq = np.array([data.draw(st.floats(-2, 2)) for _ in range(d)])
    ref = _mp_closed_form(mp_, Sp, mq, Sq, a)
    seed = data.draw(st.integers(0, 2**32 - 1))
    with _no_warnings():
        res = renyi_monte_carlo(
            Gaussian(mp_, Sp), Gaussian(mq, Sq), a, 4000, np.random.default_rng(seed)
        )
    assert not math.isnan(res.D) and res.D >= 0.0
    assert res.ci[0] >= 0.0 and res.ci[0] <= res.ci[1]
    if math.isinf(ref):
        assert math.isinf(res.D)
        return
    assert res.ci[0] <= res.D <= res.ci[1]
    if res.variance_finite and math.isfinite(res.ci[1]):
        half = res.ci[1] - res.D  # z_{0.975} se (before clipping at 0)
        se = max(half, res.D - res.ci[0]) / stats.norm.ppf(0.975)
        assert abs(res.D - ref) <= 8.0 * se + 1e-12 * max(1.0, ref), (res, ref)


def test_monte_carlo_near_one_coverage():
    """CI coverage at alpha = 1 + 1e-15, 1 - 1e-15 and 1.01 (2-D, exact 0.3076..).

    200 seeds (SeedSequence(10).spawn), n = 2000, nominal 95%: we require >= 177 covers per
    order. At the nominal 0.95, P(Bin(200, 0.95) < 177) = 7.2e-5 per order, so the
    false-alarm probability of the test (3 orders) is <= 2.2e-4.
    A true coverage of 0.85 is detected with probability >= 0.90 per order. Before issue 10
    the coverage at 1 + 1e-15 was 0 (D = -1.16e13)."""
    p = Gaussian([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]])
    q = Gaussian([0.5, -0.2], [[1.0, 0.3], [0.3, 0.8]])
    assert stats.binom.cdf(176, 200, 0.95) < 1e-4
    assert stats.binom.sf(176, 200, 0.85) < 0.1
    seeds = np.random.SeedSequence(10).spawn(200)
    for a in (1.0 + 1e-15, 1.0 - 1e-15, 1.01):
        ref = _mp_closed_form(p.mean, p.cov, q.mean, q.cov, a)
        covers = 0
        for s in seeds:
            m = renyi_monte_carlo(p, q, a, 2000, np.random.default_rng(s))
            assert m.D >= 0.0
            covers += m.ci[0] <= ref <= m.ci[1]
        assert covers >= 177, (a, covers)


# ----------------------------------------------------------------------------- issue 10: far means
# Two renyi_quadrature defects found by the variational fuzzer (tests/fuzz): P and three
# components whose means are 60-3000 P-standard deviations apart (1-D, variances as covariances).
_FAR_P = Gaussian(-248.22309171110945, 3.5305856304085927)
_FAR_Q = [
    Gaussian(-57.8032273725901, 0.011644223751767876),
    Gaussian(1547.5997776976105, 2.6701957668594583),
    Gaussian(-4621.938692034305, 54.99075661406077),
]


def _far_logs(x, weights, comps):
    """Independent log p and log Phi (numpy, written here) at the points x (1-D)."""
    vp, mp_ = float(_FAR_P.variances[0]), float(_FAR_P.mean[0])
    lp = -0.5 * (x - mp_) ** 2 / vp - 0.5 * math.log(2 * math.pi * vp)
    terms = [
        math.log(w) - 0.5 * (x - float(c.mean[0])) ** 2 / float(c.variances[0])
        - 0.5 * math.log(2 * math.pi * float(c.variances[0]))
        for w, c in zip(weights, comps, strict=True)
    ]
    top = np.max(terms, axis=0)
    return lp, top + np.log(np.sum(np.exp(np.array(terms) - top), axis=0))


def _check_certified(r):
    """The invariant: finite D with a finite error, or converged False with error inf."""
    assert r.error == r.error and r.D == r.D, r  # never NaN
    assert math.isfinite(r.D), r
    assert math.isfinite(r.error) or (r.error == math.inf and not r.converged), r


def test_quadrature_issue_10_far_means_alpha_5():
    """alpha = 5: D_5(P||Q_3) < inf so the divergence is finite, but the maximiser stopped
    8100 nats below the maximum of log f (x = 9.59), the e^700 cap then lost mass and the
    integrand-whitened run returned D = inf with error NaN. Reference: trapezoid rule of
    exp(log f - max) on 600001 points of [-50, 70] (step 2e-4, 12 points per standard
    deviation 2.4e-3 of the peak: spectrally accurate; log f < max - 4000 at both ends)."""
    w = [0.036415790347966916, 0.5371627693326871, 0.426421440319346]
    mix = GaussianMixture(w, _FAR_Q)
    x = np.linspace(-50.0, 70.0, 600_001)
    lp, lq = _far_logs(x, w, _FAR_Q)
    lf = 5.0 * lp - 4.0 * lq
    top = float(np.max(lf))
    assert lf[0] < top - 4000.0 and lf[-1] < top - 4000.0
    ref = (top + math.log(np.trapezoid(np.exp(lf - top), x))) / 4.0
    with _no_warnings():
        r = renyi_quadrature(_FAR_P, mix, 5.0)
    _check_certified(r)
    assert r.converged and abs(r.D - ref) <= r.error + 1e-9 * ref, (r, ref)
    assert abs(r.D - 183276.9858) < 1e-3


def test_quadrature_issue_10_capped_exponent_never_silent(monkeypatch):
    """With the gradient ascent disabled (the old Nelder-Mead-only maximiser), the e^700 cap
    is detected and the maximum raised: same value. A run that fails outright leaves the other
    one uncertified: finite D, error inf, converged False (never NaN, never D = inf)."""
    import mis_theory.mixture as M

    w = [0.036415790347966916, 0.5371627693326871, 0.426421440319346]
    mix = GaussianMixture(w, _FAR_Q)
    monkeypatch.setattr(M._LogF, "value_grad", lambda self, x: (-1e300, np.zeros_like(x)))
    r = M.renyi_quadrature(_FAR_P, mix, 5.0)
    _check_certified(r)
    assert abs(r.D - 183276.9858) < 1e-3 and r.converged
    monkeypatch.undo()
    real = M._quad_log_integral
    calls = []

    def first_fails(*args, **kw):
        calls.append(1)
        return (math.inf, math.nan) if len(calls) == 1 else real(*args, **kw)

    monkeypatch.setattr(M, "_quad_log_integral", first_fails)
    r = M.renyi_quadrature(_FAR_P, mix, 5.0)
    _check_certified(r)
    assert r.error == math.inf and not r.converged and abs(r.D - 183276.9858) < 1e-3


def _small_alpha_reference(weights, comps, a):
    """D_a by the cumulant form D = log1p(a K)/(a - 1), K = int Phi expm1(a v)/a, v = log p -
    log Phi (no 1 - I cancellation), trapezoid on 40001 points of mu_k +- 40 sd_k per
    component (the windows are disjoint: asserted; Phi-mass outside them < 1e-300)."""
    win = sorted((float(c.mean[0]), 40.0 * math.sqrt(float(c.variances[0]))) for c in comps)
    assert all(m1 + s1 < m2 - s2 for (m1, s1), (m2, s2) in zip(win[:-1], win[1:], strict=True))
    K = 0.0
    for m, s in win:
        x = np.linspace(m - s, m + s, 40_001)
        lp, lq = _far_logs(x, weights, comps)
        K += float(np.trapezoid(np.exp(lq) * np.expm1(a * (lp - lq)) / a, x))
    return math.log1p(a * K) / (a - 1.0)


def test_quadrature_issue_10_small_alpha_far_means():
    """alpha in [1e-15, 1e-3], mixture of the two first components (weights 0.9996, 3.9e-4):
    D ~ 5300 alpha. The breakpoints stopped 6 sd beyond each centre, so one cell ran from
    6 sd of the narrow component to the next centre 8000 sd away and QUADPACK never saw that
    component's 9.9e-10 tail (log I off by 1e-9, error 3.5e-13; at alpha = 1e-15 D = 9.9e-10
    against 5.3e-12). References: 40-digit mpmath.quad of p^a Phi^(1-a) at alpha = 1e-12
    (the fuzzer's case) and the cumulant-form trapezoid above at every alpha; the harmonic
    bound (an upper bound) must not be exceeded beyond the error."""
    w = [0.9996083146075878, 0.0003916853924121879]
    comps = _FAR_Q[:2]
    mix = GaussianMixture(w, comps)
    with mp.workdps(40):
        a = mp.mpf(1e-12)

        def lpdf(x, m, v):
            return -((x - m) ** 2) / (2 * v) - mp.log(2 * mp.pi * v) / 2

        def f(x):
            lq = mp.log(mp.fsum(wk * mp.exp(lpdf(x, c.mean[0], c.variances[0]))
                                for wk, c in zip(w, comps, strict=True)))
            return mp.exp(a * lpdf(x, _FAR_P.mean[0], _FAR_P.variances[0]) + (1 - a) * lq)

        pts = sorted({float(c.mean[0]) + k * math.sqrt(float(c.variances[0]))
                      for c in [_FAR_P, *comps] for k in (-40, -10, -3, 0, 3, 10, 40)})
        mp_ref = float(mp.log(mp.quad(f, [-mp.inf, *pts, mp.inf])) / (a - 1))
    r = renyi_quadrature(_FAR_P, mix, 1e-12)
    assert abs(r.D - mp_ref) <= r.error, (r, mp_ref)
    assert abs(_small_alpha_reference(w, comps, 1e-12) - mp_ref) < 1e-6 * mp_ref
    for a_ in (1e-15, 1e-13, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3):
        with _no_warnings():
            r = renyi_quadrature(_FAR_P, mix, a_)
        _check_certified(r)
        ref = _small_alpha_reference(w, comps, a_)
        h = harmonic_mean_bound(_FAR_P, mix, a_).D
        assert abs(r.D - ref) <= r.error + 1e-9 * ref, (a_, r, ref)
        assert r.D - r.error <= h, (a_, r, h)
