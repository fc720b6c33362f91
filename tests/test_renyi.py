"""Exact Gaussian Rényi divergences against independent references.

References: ``mpmath.quad`` at 50 digits (1-D), ``scipy.integrate.dblquad`` (2-D), Monte
Carlo (d = 3). Properties (hypothesis): non-negativity, zero iff equal, monotonicity in
alpha, the KL limit, invariance under a shared affine map.
"""

from __future__ import annotations

import math
import warnings

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from mis_theory import (
    Gaussian,
    GaussianBatch,
    exp_renyi_divergence,
    kl_divergence,
    renyi_divergence,
    renyi_divergence_matrix,
    renyi_finite,
)


def _mp_renyi_1d(mp_, sp, mq, sq, alpha, dps=50):
    """D_alpha between 1-D normals by mpmath.quad at ``dps`` digits (independent of the code)."""
    with mp.workdps(dps):
        mp_, sp, mq, sq, a = (mp.mpf(str(v)) for v in (mp_, sp, mq, sq, alpha))

        def logn(x, m, s):
            return -((x - m) ** 2) / (2 * s**2) - mp.log(s) - mp.log(2 * mp.pi) / 2

        pts = sorted({mp_ - 30 * sp, mp_, mq, mp_ + 30 * sp})
        pts = [-mp.inf] + pts + [mp.inf]
        if a == 1:
            val = mp.quad(
                lambda x: mp.exp(logn(x, mp_, sp)) * (logn(x, mp_, sp) - logn(x, mq, sq)), pts
            )
            return val
        integral = mp.quad(lambda x: mp.exp(a * logn(x, mp_, sp) + (1 - a) * logn(x, mq, sq)), pts)
        return mp.log(integral) / (a - 1)


@pytest.mark.parametrize(
    ("mp_", "sp", "mq", "sq", "alpha"),
    [
        (0.0, 1.0, 1.0, 1.0, 2.0),
        (0.3, 0.7, -0.4, 1.3, 2.0),
        (0.3, 0.7, -0.4, 1.3, 0.5),
        (1.5, 1.2, 0.0, 1.0, 1.0),
        (1.5, 1.2, 0.0, 1.0, 1.5),
        (-2.0, 0.2, 0.5, 0.9, 3.0),
        (0.0, 1e-3, 0.0, 1.0, 2.0),
        (0.1, 1.0, 0.0, 0.8, 1.0 + 1e-7),
    ],
)
def test_matches_mpmath_quad_1d(mp_, sp, mq, sq, alpha):
    ref = _mp_renyi_1d(mp_, sp, mq, sq, alpha)
    got = renyi_divergence(Gaussian(mp_, sp**2), Gaussian(mq, sq**2), alpha)
    assert abs(got - float(ref)) <= 1e-12 * max(1.0, abs(float(ref)))


def test_seed_eq_5_4_coefficient_is_wrong():
    """Seed eq. (5.4) uses 1/alpha on the quadratic term; quadrature sides with alpha/2."""
    ref = float(_mp_renyi_1d(0.0, 1.0, 1.0, 1.0, 2.0))
    seed_value = (1 / 2.0) * 1.0  # (1/alpha) * dmu^2 / sigma^2, log-det term zero
    assert abs(ref - 1.0) < 1e-30 + 1e-12
    assert abs(seed_value - ref) > 0.4
    assert renyi_divergence(Gaussian(0.0, 1.0), Gaussian(1.0, 1.0), 2.0) == pytest.approx(1.0)


def test_matches_scipy_dblquad_2d_full_covariance():
    p = Gaussian([0.3, -0.2], [[0.8, 0.3], [0.3, 0.6]])
    q = Gaussian([-0.1, 0.4], [[1.2, -0.2], [-0.2, 0.9]])
    for alpha in (0.5, 1.7, 2.0):

        def integrand(y, x, a=alpha):
            z = np.array([x, y])
            return math.exp(a * p.logpdf(z) + (1 - a) * q.logpdf(z))

        val, err = integrate.dblquad(integrand, -12, 12, -12, 12, epsabs=1e-12, epsrel=1e-12)
        ref = math.log(val) / (alpha - 1)
        assert renyi_divergence(p, q, alpha) == pytest.approx(ref, rel=1e-8, abs=1e-10)


def test_matches_monte_carlo_3d():
    """MC estimate of d_2 = E_Q[(p/q)^2] from 400k samples of Q; 6-sigma tolerance (false
    alarm 2e-9 under the CLT; E_Q[(p/q)^4] is finite since 4 Sigma_q - 3 Sigma_p is PD).
    The standard error is 0.0012 (0.1% of d_2 = 1.170), so an error of (6 + 3.1) SE = 0.011
    in d_2 (0.0095 nats in D_2) is detected with probability >= 0.999."""
    rng = np.random.default_rng(7)
    p = Gaussian([0.2, 0.0, -0.1], [[1.0, 0.2, 0.0], [0.2, 0.9, 0.1], [0.0, 0.1, 1.1]])
    q = Gaussian([0.0, 0.1, 0.0], np.array([1.3, 1.2, 1.4]))
    z = q.sample(400_000, rng)
    w2 = np.exp(2 * (p.logpdf(z) - q.logpdf(z)))
    est, se = w2.mean(), w2.std(ddof=1) / math.sqrt(z.shape[0])
    assert np.all(np.linalg.eigvalsh(4 * q.cov - 3 * p.cov) > 0)
    assert se < 0.0013
    assert abs(est - exp_renyi_divergence(p, q, 2.0)) < 6 * se


def test_kl_closed_form_matches_mpmath():
    ref = _mp_renyi_1d(0.5, 2.0, -1.0, 1.5, 1)
    assert kl_divergence(Gaussian(0.5, 4.0), Gaussian(-1.0, 2.25)) == pytest.approx(
        float(ref), rel=1e-13
    )


def test_infinite_region_returns_inf_without_warnings():
    p, q = Gaussian(0.0, 4.0), Gaussian(0.0, 1.0)  # sigma_p = 2 sigma_q
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert renyi_divergence(p, q, 2.0) == math.inf
        assert exp_renyi_divergence(p, q, 2.0) == math.inf
        assert not renyi_finite(p, q, 2.0)
        # finite just inside sigma_p^2 < alpha/(alpha-1) sigma_q^2 = 2
        assert math.isfinite(renyi_divergence(Gaussian(0.0, 1.99), q, 2.0))
        # alpha < 1 is always finite
        assert math.isfinite(renyi_divergence(p, q, 0.5))


def test_inf_boundary_is_alpha_over_alpha_minus_one():
    q = Gaussian(0.0, 1.0)
    for alpha in (1.5, 2.0, 3.0, 11.0):
        ratio2 = alpha / (alpha - 1)
        assert math.isfinite(renyi_divergence(Gaussian(0.0, ratio2 * (1 - 1e-9)), q, alpha))
        assert renyi_divergence(Gaussian(0.0, ratio2 * (1 + 1e-9)), q, alpha) == math.inf


def test_extreme_scales_and_high_dimension_no_overflow():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d_small = renyi_divergence(Gaussian(0.0, 1e-6), Gaussian(0.0, 1.0), 2.0)
        ref = float(_mp_renyi_1d(0.0, 1e-3, 0.0, 1.0, 2.0))
        assert d_small == pytest.approx(ref, rel=1e-12)
        rng = np.random.default_rng(3)
        a = rng.standard_normal((50, 50))
        cov_p = a @ a.T / 50 + np.eye(50)
        cov_q = 2.0 * cov_p
        p, q = Gaussian(np.zeros(50), cov_p), Gaussian(np.full(50, 0.1), cov_q)
        # lam = 1/2 in every direction; Sigma_alpha = 2 Sigma_q - Sigma_p = 3 Sigma_p
        val = renyi_divergence(p, q, 2.0)
        per_dim = -0.5 * (math.log1p(0.5) + math.log(0.5))
        quad = float(np.full(50, 0.1) @ np.linalg.solve(3.0 * cov_p, np.full(50, 0.1)))
        assert val == pytest.approx(50 * per_dim + quad, rel=1e-10)
        huge = renyi_divergence(
            Gaussian(np.zeros(50), np.full(50, 1e-6)), Gaussian(np.zeros(50), np.ones(50)), 2.0
        )
        assert math.isfinite(huge) and huge > 100
        # d_2 = exp(D) overflows float64 past D ~ 709: the log value stays exact
        tiny = Gaussian(np.zeros(50), np.full(50, 1e-14))
        big = renyi_divergence(tiny, Gaussian(np.zeros(50), np.ones(50)), 2.0)
        assert big == pytest.approx(-25 * (math.log1p(1 - 1e-14) + math.log(1e-14)), rel=1e-12)
        assert exp_renyi_divergence(tiny, Gaussian(np.zeros(50), np.ones(50)), 2.0) == math.inf


def _gaussians(d: int):
    mean = st.lists(st.floats(-3, 3), min_size=d, max_size=d)
    var = st.lists(st.floats(0.2, 3.0), min_size=d, max_size=d)
    corr = st.floats(-0.6, 0.6)
    return st.tuples(mean, var, corr)


def _build(spec):
    mean, var, rho = spec
    d = len(mean)
    s = np.sqrt(var)
    c = np.diag(var)
    if d >= 2:
        c[0, 1] = c[1, 0] = rho * s[0] * s[1]
    return Gaussian(np.array(mean), c)


@given(_gaussians(2), _gaussians(2), st.floats(0.1, 5.0))
def test_nonnegative_and_zero_iff_equal(ps, qs, alpha):
    p, q = _build(ps), _build(qs)
    assert renyi_divergence(p, q, alpha) >= 0.0
    assert renyi_divergence(p, p, alpha) == pytest.approx(0.0, abs=1e-12)


@given(_gaussians(2), _gaussians(2), st.floats(0.1, 4.0), st.floats(0.01, 2.0))
def test_non_decreasing_in_alpha(ps, qs, alpha, step):
    p, q = _build(ps), _build(qs)
    lo, hi = renyi_divergence(p, q, alpha), renyi_divergence(p, q, alpha + step)
    if math.isinf(lo):
        assert math.isinf(hi)
    else:
        assert hi >= lo - 1e-10 * max(1.0, abs(lo))


@given(_gaussians(2), _gaussians(2))
def test_alpha_to_one_limit_is_kl(ps, qs):
    p, q = _build(ps), _build(qs)
    kl = kl_divergence(p, q)
    # Independent KL formula: 0.5 [tr(Sq^-1 Sp) + dmu' Sq^-1 dmu - d + log|Sq|/|Sp|] via solve
    dm = p.mean - q.mean
    ref = 0.5 * (
        np.trace(np.linalg.solve(q.cov, p.cov))
        + dm @ np.linalg.solve(q.cov, dm)
        - 2
        + np.linalg.slogdet(q.cov)[1]
        - np.linalg.slogdet(p.cov)[1]
    )
    assert kl == pytest.approx(ref, rel=1e-9, abs=1e-11)
    for eps in (1e-4, -1e-4):
        assert renyi_divergence(p, q, 1 + eps) == pytest.approx(kl, rel=1e-2, abs=1e-3)


@given(_gaussians(2), _gaussians(2), st.floats(0.2, 3.0), st.integers(0, 10_000))
def test_invariant_under_shared_affine_map(ps, qs, alpha, seed):
    p, q = _build(ps), _build(qs)
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((2, 2)) + 2 * np.eye(2)
    b = rng.standard_normal(2)
    ta = lambda g: Gaussian(a @ g.mean + b, a @ g.cov @ a.T)  # noqa: E731
    d0, d1 = renyi_divergence(p, q, alpha), renyi_divergence(ta(p), ta(q), alpha)
    if math.isinf(d0):
        assert math.isinf(d1)
    else:
        assert d1 == pytest.approx(d0, rel=1e-7, abs=1e-9)


def test_matrix_matches_pairwise_and_handles_inf():
    rng = np.random.default_rng(0)
    means_t, means_b = rng.normal(size=(7, 3)), rng.normal(size=(5, 3))
    var_t, var_b = rng.uniform(0.2, 2.5, size=(7, 3)), rng.uniform(0.2, 2.5, size=(5, 3))
    bt, bb = GaussianBatch(means_t, var_t), GaussianBatch(means_b, var_b)
    for alpha in (0.5, 1.0, 2.0):
        mat = renyi_divergence_matrix(bt, bb, alpha)
        for k in range(7):
            for j in range(5):
                ref = renyi_divergence(bt[k], bb[j], alpha)
                assert mat[k, j] == pytest.approx(ref, rel=1e-12) or (
                    math.isinf(ref) and math.isinf(mat[k, j])
                )
    assert np.isinf(renyi_divergence_matrix(bt, bb, 2.0)).any()


def test_matrix_shared_covariance_fast_path():
    rng = np.random.default_rng(1)
    bt = GaussianBatch(rng.normal(size=(6, 2)), np.array([0.3, 0.5]))
    bb = GaussianBatch(rng.normal(size=(4, 2)), np.array([0.3, 0.5]))
    mat = renyi_divergence_matrix(bt, bb, 2.0)
    ref = np.array([[renyi_divergence(bt[k], bb[j], 2.0) for j in range(4)] for k in range(6)])
    np.testing.assert_allclose(mat, ref, rtol=1e-12)


def test_matrix_full_covariance_path():
    covs = np.array([[[1.0, 0.3], [0.3, 0.8]], [[0.5, -0.1], [-0.1, 0.4]]])
    bt = GaussianBatch(np.array([[0.0, 0.0], [1.0, -1.0]]), covs)
    mat = renyi_divergence_matrix(bt, bt, 1.5)
    assert mat[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert mat[0, 1] == pytest.approx(renyi_divergence(bt[0], bt[1], 1.5), rel=1e-12)


@pytest.mark.parametrize("alpha", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        renyi_divergence(Gaussian(0.0, 1.0), Gaussian(0.0, 1.0), alpha)


def test_mismatched_dimensions_and_types():
    with pytest.raises(ValueError, match="dimension"):
        renyi_divergence(Gaussian([0.0, 0.0], [1.0, 1.0]), Gaussian(0.0, 1.0), 2.0)
    with pytest.raises(TypeError, match="Gaussian"):
        renyi_divergence(Gaussian(0.0, 1.0), 3.0, 2.0)  # type: ignore[arg-type]


def test_matrix_near_alpha_one_is_continuous():
    """log1p keeps (alpha - 1) -> 0 free of cancellation in the vectorised path too."""
    rng = np.random.default_rng(4)
    bt = GaussianBatch(rng.normal(size=(3, 2)), rng.uniform(0.3, 2.0, size=(3, 2)))
    bb = GaussianBatch(rng.normal(size=(4, 2)), rng.uniform(0.3, 2.0, size=(4, 2)))
    kl = renyi_divergence_matrix(bt, bb, 1.0)
    near = renyi_divergence_matrix(bt, bb, 1.0 + 1e-12)
    np.testing.assert_allclose(near, kl, rtol=1e-9)


_P1, _P2 = Gaussian(0.0, 1.0), Gaussian([0.0, 0.0], [1.0, 1.0])
_B1 = GaussianBatch([0.0, 1.0], 1.0)
BAD_INPUTS = [
    ("alpha-str", lambda: renyi_divergence(_P1, _P1, "2"), TypeError, "alpha must"),
    ("alpha-array", lambda: renyi_divergence(_P1, _P1, np.array([2.0])), TypeError, "alpha must"),
    ("alpha-bool", lambda: renyi_divergence(_P1, _P1, True), TypeError, "alpha must"),
    ("exp-alpha-0", lambda: exp_renyi_divergence(_P1, _P1, 0.0), ValueError, "alpha must"),
    ("kl-type", lambda: kl_divergence(_P1, None), TypeError, "Gaussian"),
    ("kl-dims", lambda: kl_divergence(_P1, _P2), ValueError, "dimension"),
    ("finite-alpha", lambda: renyi_finite(_P1, _P1, -2.0), ValueError, "alpha must"),
    ("finite-dims", lambda: renyi_finite(_P1, _P2, 2.0), ValueError, "dimension"),
    ("matrix-alpha", lambda: renyi_divergence_matrix(_B1, _B1, 0.0), ValueError, "alpha must"),
    (
        "matrix-dims",
        lambda: renyi_divergence_matrix(_B1, GaussianBatch(np.zeros((2, 2)), 1.0), 2.0),
        ValueError,
        "dimension",
    ),
    ("matrix-type", lambda: renyi_divergence_matrix(_P1, _P1, 2.0), TypeError, "GaussianBatch"),
]


@pytest.mark.parametrize(
    ("call", "exc", "match"), [c[1:] for c in BAD_INPUTS], ids=[c[0] for c in BAD_INPUTS]
)
def test_bad_inputs_raise_naming_the_argument(call, exc, match):
    """Bad orders, types and dimensions raise ValueError/TypeError naming the argument."""
    with pytest.raises(exc, match=match):
        call()


def _mp_closed_form_1d(dm, vp, vq, alpha, dps=50):
    """1-D Gaussian D_alpha at ``dps`` digits from the variances themselves (the corrected
    seed eq. (5.4), independent of the whitened-spectrum code path)."""
    with mp.workdps(dps):
        vp, vq, a, dm = mp.mpf(vp), mp.mpf(vq), mp.mpf(alpha), mp.mpf(dm)
        if a == 1:
            return 0.5 * (vp / vq + dm**2 / vq - 1 + mp.log(vq / vp))
        sa = a * vq + (1 - a) * vp
        if sa <= 0:
            return mp.inf
        return a * dm**2 / (2 * sa) - mp.log(sa / (vp ** (1 - a) * vq**a)) / (2 * (a - 1))


@pytest.mark.parametrize(
    ("vp", "vq", "alpha"),
    [
        (1e12, 1e-300, 0.5),  # ratio 1e312 overflows: was NaN with a RuntimeWarning
        (1e300, 1e-12, 0.5),
        (1e300, 1e-300, 0.9),  # ratio 1e600: was NaN
        (1e-300, 1e12, 2.0),  # ratio 1e-312 is subnormal (log taken from the variances)
        (1e-300, 1.0, 1.0),
        (1e300, 1e-300, 2.0),  # genuinely infinite
        (1.0, 1e-300, 1e9),
    ],
)
def test_variance_ratios_beyond_float_range(vp, vq, alpha):
    """Variance ratios beyond 1e308: no NaN, no RuntimeWarning, and the value of the mpmath
    closed form (inf only where it is infinite or beyond float range)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = renyi_divergence(Gaussian(0.0, vp), Gaussian(1.0, vq), alpha)
    ref = _mp_closed_form_1d(-1.0, vp, vq, alpha)
    if mp.isinf(ref) or ref > 1.7e308:
        assert got == math.inf
    else:
        assert got == pytest.approx(float(ref), rel=1e-12)


def test_matrix_extreme_variances_no_nan_no_warning():
    """Diagonal matrix paths at variance ratios beyond float range: entries equal the scalar
    function (itself checked against mpmath above), no warning; the shared-covariance path
    gave NaN for a zero gap at a tiny variance and a huge order (0 * inf), the general path
    inf instead of the finite D (358.5 nats for var 1e12 vs 1e-300 at alpha 0.5)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        shared = renyi_divergence_matrix(
            GaussianBatch([0.0, 1.0], 1e-300), GaussianBatch([0.0, -1.0], 1e-300), 1e9
        )
        assert shared[0, 0] == 0.0 and np.all(np.isinf([shared[0, 1], shared[1, 0]]))
        bt = GaussianBatch([0.0, 1.0], [1e12, 2e12])
        bb = GaussianBatch([0.0, -1.0, 3.0], [1e-300, 2e-300, 1.0])
        for alpha in (0.5, 1.0, 2.0):
            mat = renyi_divergence_matrix(bt, bb, alpha)
            ref = [[renyi_divergence(bt[k], bb[j], alpha) for j in range(3)] for k in range(2)]
            np.testing.assert_allclose(mat, ref, rtol=1e-12)
    ref = _mp_closed_form_1d(0.0, 1e12, 1e-300, 0.5)
    assert renyi_divergence_matrix(bt, bb, 0.5)[0, 0] == pytest.approx(float(ref), rel=1e-12)


def _mp_closed_form_full(mu_p, cov_p, mu_q, cov_q, alpha, dps=40):
    """D_alpha between d-dim Gaussians at ``dps`` digits from the covariances themselves
    (corrected seed eq. (5.4): mpmath determinants and solve, no whitening, no spectrum)."""
    with mp.workdps(dps):
        sp, sq = mp.matrix(cov_p.tolist()), mp.matrix(cov_q.tolist())
        dm = mp.matrix((mu_p - mu_q).tolist())
        if alpha == 1.0:
            tr = sum(mp.lu_solve(sq, sp[:, i])[i] for i in range(sp.rows))
            quad = (dm.T * mp.lu_solve(sq, dm))[0]
            return (tr + quad - sp.rows + mp.log(mp.det(sq) / mp.det(sp))) / 2
        a = mp.mpf(alpha)
        s_a = a * sq + (1 - a) * sp
        if min(mp.eigsy(s_a)[0]) <= 0:
            return mp.inf
        quad = (dm.T * mp.lu_solve(s_a, dm))[0]
        logratio = mp.log(mp.det(s_a)) - (1 - a) * mp.log(mp.det(sp)) - a * mp.log(mp.det(sq))
        return a / 2 * quad - logratio / (2 * (a - 1))


def test_row_full_covariances_matches_pairwise_and_mpmath():
    """Batched one-target path (``whitened_spectra`` / ``renyi_divergence_row``, used by the
    mixture bracket and ``renyi_divergence_matrix`` for full covariances) against the
    pair-by-pair ``renyi_divergence``: random full covariances with condition numbers 1e1,
    1e4 and 1e8 (target and behaviours), orders from 0.05 to 10 including the KL limit and
    alpha = 1 +- 1e-3, behaviours scaled 0.3x-3x so that alpha > 1 has finite and infinite
    entries. Same inf pattern, no NaN, no warning, relative agreement 1e-12; a few pairs are
    also checked against the mpmath closed form from the covariances (independent of both
    paths), and diagonal and mixed batches against the scalar function."""
    from mis_theory.renyi import renyi_divergence_row, whitened_spectra

    rng = np.random.default_rng(np.random.SeedSequence(1314))
    d, K = 4, 12  # pair-by-pair references cost ~3 ms each (scipy solve_triangular)
    alphas = (0.05, 0.5, 0.999, 1.0, 1.001, 2.0, 10.0)

    def rcov(cond, scale=1.0):
        q, _ = np.linalg.qr(rng.standard_normal((d, d)))
        ev = np.exp(rng.uniform(0.0, math.log(cond), d))
        ev[0], ev[-1] = 1.0, cond
        c = (q * ev) @ q.T * scale
        return (c + c.T) / 2

    n_inf = n_fin_big = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for cond in (1e1, 1e4, 1e8):
            cov_p = rcov(cond)
            # behaviours: the target's covariance scaled (inf at alpha > 1 below 1/alpha)
            # plus independent random ones
            covs = [cov_p * s for s in rng.uniform(0.3, 3.0, K // 2)]
            covs += [rcov(cond, s) for s in rng.uniform(0.3, 3.0, K - K // 2)]
            covs.append(0.4 * cov_p)  # alpha = 2: Sigma_alpha = -0.2 Sigma_P, exactly infinite
            means = rng.standard_normal((len(covs), d))
            batch = GaussianBatch(means, np.array(covs))
            p = Gaussian(rng.standard_normal(d), cov_p)
            spec = whitened_spectra(p, batch)
            for alpha in alphas:
                row = spec.divergences(alpha)
                assert np.array_equal(row, renyi_divergence_row(p, batch, alpha))
                ref = np.array([renyi_divergence(p, q, alpha) for q in batch])
                assert not np.isnan(row).any()
                fin = np.isfinite(ref)
                assert np.array_equal(fin, np.isfinite(row)), (cond, alpha)
                np.testing.assert_allclose(row[fin], ref[fin], rtol=1e-12, atol=0.0)
                n_inf += int(np.sum(~fin))
                n_fin_big += int(np.sum(fin)) if alpha > 1.0 else 0
                if alpha == 2.0:
                    assert row[-1] == math.inf
                if cond == 1e1:
                    for k in (0, K // 2, K - 1):
                        mp_ref = _mp_closed_form_full(p.mean, cov_p, means[k], covs[k], alpha)
                        if mp.isinf(mp_ref):
                            assert row[k] == math.inf
                        else:
                            assert row[k] == pytest.approx(float(mp_ref), rel=1e-11)
            mat = renyi_divergence_matrix(GaussianBatch(p.mean[None], cov_p[None]), batch, 2.0)
            np.testing.assert_allclose(mat[0], spec.divergences(2.0), rtol=1e-12)
        assert n_inf > 10 and n_fin_big > 10  # both regimes exercised for alpha > 1
        # diagonal target against the full batch, and a diagonal batch (scalar-function rows)
        pd_ = Gaussian(rng.standard_normal(d), rng.uniform(0.5, 2.0, d))
        dbatch = GaussianBatch(rng.standard_normal((K, d)), rng.uniform(0.3, 3.0, (K, d)))
        for b in (batch, dbatch):
            for alpha in alphas:
                ref = np.array([renyi_divergence(pd_, q, alpha) for q in b])
                row = renyi_divergence_row(pd_, b, alpha)
                fin = np.isfinite(ref)
                assert np.array_equal(fin, np.isfinite(row))
                np.testing.assert_allclose(row[fin], ref[fin], rtol=1e-12, atol=0.0)


# --------------------------------------------------------------- issue 10: alpha -> 0 floor
_EPS = float(np.finfo(np.float64).eps)
# The fuzzer's pair (tests/fuzz/test_variational_fuzz.py), condition numbers ~1e5: the former
# evaluation had an absolute floor ~1.1e-8 nats as alpha -> 0 (D = 2.76e-12 at 1e-20).
_FLOOR_P = np.array([[3.5039129392879813, -0.1158108506749281],
                     [-0.1158108506749281, 0.0038628801056714724]])
_FLOOR_Q = np.array([[3424.2414433015524, 8032.527089838445],
                     [8032.527089838445, 18844.012949956494]])


def _documented_rtol(cov_p, cov_q, alpha):
    """The allowance of bracket._closed_form_rtol, restated: max(1e-12, 8 d eps kappa), kappa
    the larger condition number, and for alpha > 1 also lambda_max(alpha Sq + (alpha-1) Sp) /
    lambda_min(Sigma_alpha)."""
    d = cov_p.shape[0]
    kappa = max(np.linalg.cond(cov_p), np.linalg.cond(cov_q))
    if alpha > 1.0:
        lo = np.linalg.eigvalsh(alpha * cov_q - (alpha - 1.0) * cov_p)[0]
        hi = np.linalg.eigvalsh(alpha * cov_q + (alpha - 1.0) * cov_p)[-1]
        if lo > 0.0:
            kappa = max(kappa, hi / lo)
    return max(1e-12, 8.0 * d * _EPS * min(kappa, 1.0 / _EPS))


def _mp_closed_form_50(mu_p, cov_p, mu_q, cov_q, alpha):
    return _mp_closed_form_full(mu_p, cov_p, mu_q, cov_q, alpha, dps=50)


@pytest.mark.parametrize(
    ("alpha", "expected"),
    [(1e-20, 2.7592718124428573e-12), (1e-15, 2.7592710510926097e-7),
     (1e-10, 0.02685826017391077), (1e-5, 4.3079761318290485), (0.5, 10.057048944088828)],
)
def test_small_alpha_no_absolute_floor(alpha, expected):
    """The fuzzer's pair against the mpmath closed form at 50 digits (recomputed here; the
    literal is that value to 17 digits): relative error within the documented allowance
    (3.6e-10 here) at every order; the former code was off by 1.1e-8 nats absolute (4e3
    relative at alpha = 1e-20). The single-pair, row and matrix paths all agree."""
    from mis_theory.renyi import renyi_divergence_row

    zero = np.zeros(2)
    exact = float(_mp_closed_form_50(zero, _FLOOR_P, zero, _FLOOR_Q, alpha))
    assert exact == pytest.approx(expected, rel=1e-15)
    tol = _documented_rtol(_FLOOR_P, _FLOOR_Q, alpha)
    p, q = Gaussian(zero, _FLOOR_P), Gaussian(zero, _FLOOR_Q)
    assert abs(renyi_divergence(p, q, alpha) - exact) <= tol * exact
    batch = GaussianBatch(np.zeros((2, 2)), np.array([_FLOOR_Q, _FLOOR_Q]))
    assert np.all(np.abs(renyi_divergence_row(p, batch, alpha) - exact) <= tol * exact)
    mat = renyi_divergence_matrix(GaussianBatch(zero[None], _FLOOR_P[None]), batch, alpha)
    assert np.all(np.abs(mat - exact) <= tol * exact)


@pytest.mark.parametrize("alpha", [1e-20, 1e-12, 1e-6, 0.3, 0.7, 1.0, 1.0 + 1e-9, 2.0, 1e3])
def test_diagonal_matrix_path_small_variance_ratios(alpha):
    """Diagonal matrix path (its own vectorised code) against mpmath at 50 digits: variance
    ratios 1e-9 .. 1e3, where 1 - (alpha-1)(lam-1) cancelled at small alpha."""
    vp = np.array([[1e-9, 2.0], [0.5, 1.0]])
    vq = np.array([[1.0, 1.5], [3e-3, 1e3], [1.2, 0.9]])
    mt, mb = np.array([[0.1, -0.2], [0.0, 0.3]]), np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 0.1]])
    mat = renyi_divergence_matrix(GaussianBatch(mt, vp), GaussianBatch(mb, vq), alpha)
    for k in range(2):
        for j in range(3):
            cp, cq = np.diag(vp[k]), np.diag(vq[j])
            exact = _mp_closed_form_50(mt[k], cp, mb[j], cq, alpha)
            if mp.isinf(exact):
                assert mat[k, j] == math.inf
                continue
            exact = float(exact)
            assert abs(mat[k, j] - exact) <= _documented_rtol(cp, cq, alpha) * exact, (k, j)
            assert mat[k, j] == pytest.approx(renyi_divergence(
                Gaussian(mt[k], vp[k]), Gaussian(mb[j], vq[j]), alpha), rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 3),
    st.floats(0.0, 8.0),
    st.floats(0.0, 8.0),
    st.floats(-20.0, 3.0),
    st.booleans(),
)
def test_documented_allowance_every_order(seed, d, log_cond_p, log_cond_q, log_alpha, gap):
    """Random full covariances (condition numbers 10^0 .. 10^8, scales 1e-3 .. 1e3, one seed
    for both, so never equal), orders log-uniform in [1e-20, 1e3], with or without a mean gap:
    renyi_divergence and the batched row are within the documented allowance (relative to D)
    of the mpmath closed form at 50 digits, and inf exactly where it is."""
    from mis_theory.renyi import renyi_divergence_row

    rng = np.random.default_rng(np.random.SeedSequence(seed))
    alpha = 10.0**log_alpha

    def rcov(log_cond):
        o, _ = np.linalg.qr(rng.standard_normal((d, d)))
        ev = 10.0 ** rng.uniform(0.0, log_cond, d)
        ev[0], ev[-1] = 1.0, 10.0**log_cond
        c = (o * ev) @ o.T * 10.0 ** rng.uniform(-3.0, 3.0)
        return (c + c.T) / 2

    cp, cq = rcov(log_cond_p), rcov(log_cond_q)
    mu_p = rng.standard_normal(d) * (10.0 ** rng.uniform(-3.0, 2.0) if gap else 0.0)
    mu_q = np.zeros(d)
    exact = _mp_closed_form_50(mu_p, cp, mu_q, cq, alpha)
    p = Gaussian(mu_p, cp)
    got = renyi_divergence(p, Gaussian(mu_q, cq), alpha)
    row = renyi_divergence_row(p, GaussianBatch(mu_q[None], cq[None]), alpha)[0]
    if mp.isinf(exact):
        assert got == math.inf and row == math.inf
        return
    exact = float(exact)
    tol = _documented_rtol(cp, cq, alpha) * exact
    assert abs(got - exact) <= tol, (got, exact, alpha)
    assert abs(row - exact) <= tol, (row, exact, alpha)
