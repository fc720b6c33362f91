"""Gaussian, GaussianMixture and GaussianBatch: validation, densities, sampling, interop.

Densities are checked against scipy.stats (independent implementation); sampling against
moments with stated tolerances; determinism by seed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from mis_theory import Gaussian, GaussianBatch, GaussianMixture


def test_logpdf_matches_scipy_full_and_diagonal():
    rng = np.random.default_rng(0)
    cov = np.array([[1.0, 0.4, 0.1], [0.4, 0.8, -0.2], [0.1, -0.2, 1.5]])
    g = Gaussian([0.1, -0.3, 0.5], cov)
    x = rng.normal(size=(20, 3))
    np.testing.assert_allclose(
        g.logpdf(x), stats.multivariate_normal([0.1, -0.3, 0.5], cov).logpdf(x), rtol=1e-12
    )
    gd = Gaussian([0.0, 1.0], [0.5, 2.0])
    xd = rng.normal(size=(5, 2))
    np.testing.assert_allclose(
        gd.logpdf(xd), stats.multivariate_normal([0.0, 1.0], np.diag([0.5, 2.0])).logpdf(xd)
    )
    g1 = Gaussian(0.5, 0.25)
    assert g1.logpdf(0.1) == pytest.approx(stats.norm(0.5, 0.5).logpdf(0.1), rel=1e-13)
    np.testing.assert_allclose(
        g1.logpdf(np.array([0.0, 1.0])), stats.norm(0.5, 0.5).logpdf([0.0, 1.0])
    )


def test_from_scipy_roundtrip():
    g = Gaussian.from_scipy(stats.norm(1.0, 2.0))
    assert g.dim == 1 and g.mean[0] == 1.0 and g.cov[0, 0] == pytest.approx(4.0)
    cov = np.array([[2.0, 0.5], [0.5, 1.0]])
    gm = Gaussian.from_scipy(stats.multivariate_normal([1.0, 2.0], cov))
    np.testing.assert_allclose(gm.cov, cov)
    with pytest.raises(TypeError, match="frozen"):
        Gaussian.from_scipy(stats.expon())


@pytest.mark.parametrize(
    ("mean", "cov", "match"),
    [
        ([0.0, 0.0], [[1.0, 0.5], [0.4, 1.0]], "not symmetric"),
        ([0.0, 0.0], [[1.0, 2.0], [2.0, 1.0]], "not positive definite"),
        ([0.0, 0.0], [1.0, 0.0], "> 0"),
        ([0.0, float("nan")], [1.0, 1.0], "NaN"),
        ([0.0, 0.0], [[1.0, 0.0], [0.0, float("inf")]], "NaN or infinite"),
        ([0.0, 0.0, 0.0], [1.0, 1.0], r"shape \(3,\)"),
        ([0.0, 0.0], 1.0, "scalar"),
    ],
)
def test_validation_errors_name_the_problem(mean, cov, match):
    with pytest.raises(ValueError, match=match):
        Gaussian(mean, cov)


def test_sampling_moments_and_determinism():
    cov = np.array([[1.0, 0.6], [0.6, 2.0]])
    g = Gaussian([1.0, -1.0], cov)
    s1 = g.sample(200_000, np.random.default_rng(5))
    s2 = g.sample(200_000, np.random.default_rng(5))
    np.testing.assert_array_equal(s1, s2)
    # 6 standard errors: false alarm < 1e-8 per coordinate
    se = np.sqrt(np.diag(cov) / s1.shape[0])
    assert np.all(np.abs(s1.mean(axis=0) - g.mean) < 6 * se)
    np.testing.assert_allclose(np.cov(s1.T), cov, atol=0.03)
    with pytest.raises(TypeError, match="Generator"):
        g.sample(3, 0)  # type: ignore[arg-type]


def test_mixture_logpdf_and_sampling():
    comps = [Gaussian(-1.0, 0.25), Gaussian(2.0, 1.0)]
    mix = GaussianMixture([0.3, 0.7], comps)
    x = np.linspace(-4, 5, 11)
    ref = np.log(0.3 * stats.norm(-1, 0.5).pdf(x) + 0.7 * stats.norm(2, 1).pdf(x))
    np.testing.assert_allclose(mix.logpdf(x), ref, rtol=1e-12)
    s = mix.sample(100_000, np.random.default_rng(1))
    mean = 0.3 * -1 + 0.7 * 2
    var = 0.3 * (0.25 + 1) + 0.7 * (1 + 4) - mean**2
    assert abs(s.mean() - mean) < 6 * math.sqrt(var / s.shape[0])
    # far in the tail: logsumexp keeps it finite
    assert np.isfinite(mix.logpdf(np.array([1e3])))


@pytest.mark.parametrize(
    ("weights", "comps", "match", "exc"),
    [
        ([0.5, 0.6], [Gaussian(0.0, 1.0), Gaussian(1.0, 1.0)], "sum to 1", ValueError),
        ([], [], "empty", ValueError),
        ([1.0], [Gaussian([0.0, 0.0], [1.0, 1.0]), Gaussian(0.0, 1.0)], "mismatched", ValueError),
        ([-0.5, 1.5], [Gaussian(0.0, 1.0), Gaussian(1.0, 1.0)], "non-negative", ValueError),
        ([1.0], ["x"], "Gaussian", TypeError),
    ],
)
def test_mixture_validation(weights, comps, match, exc):
    with pytest.raises(exc, match=match):
        GaussianMixture(weights, comps)


def test_batch_logpdf_matches_members():
    rng = np.random.default_rng(2)
    means = rng.normal(size=(9, 2))
    var = rng.uniform(0.1, 2.0, size=(9, 2))
    batch = GaussianBatch(means, var)
    x = rng.normal(size=(13, 2))
    lp = batch.logpdf(x)
    assert lp.shape == (9, 13)
    for k in range(9):
        np.testing.assert_allclose(
            lp[k], stats.multivariate_normal(means[k], np.diag(var[k])).logpdf(x), rtol=1e-12
        )
    shared = GaussianBatch(np.linspace(-1, 1, 100), 0.15**2)
    assert shared.n == 100 and shared.dim == 1 and shared.shared_covariance
    np.testing.assert_allclose(
        shared.logpdf(np.array([0.3]))[:, 0], stats.norm(np.linspace(-1, 1, 100), 0.15).logpdf(0.3)
    )
    full = GaussianBatch(means[:2], np.array([[[1.0, 0.2], [0.2, 1.0]], [[2.0, 0.0], [0.0, 0.5]]]))
    np.testing.assert_allclose(
        full.logpdf(x)[0], stats.multivariate_normal(means[0], [[1.0, 0.2], [0.2, 1.0]]).logpdf(x)
    )
    s = full.sample_member(1, np.random.default_rng(0))
    assert s.shape == (2,)


def test_batch_validation():
    with pytest.raises(ValueError, match="variances"):
        GaussianBatch(np.zeros((3, 2)), np.ones((3, 3)))
    with pytest.raises(ValueError, match="> 0"):
        GaussianBatch(np.zeros((3, 2)), np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="empty"):
        GaussianBatch(np.zeros((0, 2)), np.ones(2))


def test_batch_one_dimensional_per_member_variances():
    batch = GaussianBatch(np.array([0.0, 1.0, 2.0]), np.array([0.5, 1.0, 2.0]))
    assert batch.dim == 1 and not batch.shared_covariance
    np.testing.assert_allclose(batch.variances[:, 0], [0.5, 1.0, 2.0])
    np.testing.assert_allclose(
        batch.logpdf(np.array([0.3]))[:, 0],
        stats.norm([0.0, 1.0, 2.0], np.sqrt([0.5, 1.0, 2.0])).logpdf(0.3),
    )


def test_batch_square_variances_are_per_member_and_diagonal_matrices_fast():
    """(K, d) with K == d is per-member variances; a shared matrix then needs (1, d, d)."""
    b = GaussianBatch(np.zeros((2, 2)), np.array([[2.0, 1.0], [1.0, 2.0]]))
    assert b.is_diagonal
    np.testing.assert_allclose(b.variances, [[2.0, 1.0], [1.0, 2.0]])
    shared = GaussianBatch(np.zeros((2, 2)), np.array([[[2.0, 1.0], [1.0, 2.0]]]))
    assert not shared.is_diagonal
    np.testing.assert_allclose(shared.covariance(1), [[2.0, 1.0], [1.0, 2.0]])
    one = GaussianBatch(np.zeros((1, 1)), np.array([[0.5]]))
    assert one.is_diagonal and one.variances[0, 0] == 0.5
    diag_full = GaussianBatch(np.zeros((3, 2)), np.stack([np.diag([1.0, 2.0])] * 3))
    assert diag_full.is_diagonal
    np.testing.assert_allclose(diag_full.variances, [[1.0, 2.0]] * 3)
