r"""Exact Rényi divergences between Gaussians.

For :math:`P = \mathcal N(\mu_P, \Sigma_P)`, :math:`Q = \mathcal N(\mu_Q, \Sigma_Q)` and
order :math:`\alpha > 0`, with :math:`\Sigma_\alpha = \alpha \Sigma_Q + (1-\alpha)\Sigma_P`,

.. math::
    D_\alpha(P\|Q) = \frac{\alpha}{2} (\mu_P-\mu_Q)^\top \Sigma_\alpha^{-1} (\mu_P-\mu_Q)
    - \frac{1}{2(\alpha-1)} \log \frac{|\Sigma_\alpha|}{|\Sigma_P|^{1-\alpha} |\Sigma_Q|^{\alpha}}

when :math:`\Sigma_\alpha` is positive definite, and :math:`+\infty` otherwise (only possible
for :math:`\alpha > 1`). :math:`\alpha = 1` is the Kullback-Leibler limit.

Erratum: seed eq. (5.4) prints the quadratic coefficient as :math:`1/\alpha`; the correct one
is :math:`\alpha/2` (Gil et al. 2013). For unit variances and :math:`\alpha = 2` the seed gives
:math:`d_2 = e^{\Delta^2/2}` while :math:`E_Q[(p/q)^2] = e^{\Delta^2}`. See claim
``eq-5.4-gaussian-renyi`` in ``proofs_checks``.

Computation. With :math:`\Sigma_Q = L L^\top` (Cholesky), let
:math:`S = L^{-1}\Sigma_P L^{-\top}` have eigenvalues :math:`\lambda_i` and eigenvectors
:math:`U`, and :math:`y = U^\top L^{-1}(\mu_P-\mu_Q)`. Writing :math:`u = \alpha - 1`,

.. math::
    D_\alpha = \frac{\alpha}{2}\sum_i \frac{y_i^2}{1 - u(\lambda_i - 1)}
    - \frac12 \sum_i \Bigl[\frac{\log(1 + u(1-\lambda_i))}{u} + \log\lambda_i\Bigr],

which is finite iff :math:`1 + u(1-\lambda_i) > 0` for every i. Each bracket is evaluated
without cancellation at every order (:func:`_covariance_terms`): the limit
:math:`\alpha \to 1` (KL) is continuous to machine precision, and as :math:`\alpha \to 0`
the divergence (of order :math:`\alpha`) keeps its relative accuracy (the former
``log1p(u(1-lam))/u + log(lam)`` had an absolute floor of 1.1e-8 nats there, issue 10). Only triangular solves, a Cholesky factor and a symmetric eigendecomposition are
used: never an inverse or a determinant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mis_theory._lazy import solve_triangular
from mis_theory._validation import check_alpha
from mis_theory.distributions import Gaussian, GaussianBatch

__all__ = [
    "renyi_divergence",
    "exp_renyi_divergence",
    "kl_divergence",
    "renyi_divergence_matrix",
    "renyi_divergence_row",
    "renyi_finite",
    "whitened_spectrum",
    "WhitenedSpectra",
    "whitened_spectra",
]


def _check_pair(p: Gaussian, q: Gaussian) -> None:
    if not isinstance(p, Gaussian) or not isinstance(q, Gaussian):
        raise TypeError(
            f"p and q must be Gaussian, got {type(p).__name__} and {type(q).__name__}; "
            "for a mixture q use mis_theory.mixture"
        )
    if p.dim != q.dim:
        raise ValueError(f"p has dimension {p.dim} but q has dimension {q.dim}; they must match")


def whitened_spectrum(p: Gaussian, q: Gaussian) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Eigenvalues :math:`\lambda` of :math:`L_Q^{-1}\Sigma_P L_Q^{-\top}` and the whitened mean gap.

    Returns
    -------
    lam : ndarray, shape (d,)
        Generalised eigenvalues of :math:`(\Sigma_P, \Sigma_Q)`.
    y : ndarray, shape (d,)
        :math:`U^\top L_Q^{-1}(\mu_P - \mu_Q)` in the eigenbasis.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian
    >>> lam, y = whitened_spectrum(Gaussian([1.0, 0.0], [4.0, 1.0]), Gaussian([0.0, 0.0], [1.0, 1.0]))
    >>> np.sort(lam).round(6), np.abs(y).round(6)
    (array([1., 4.]), array([1., 0.]))
    """
    _check_pair(p, q)
    delta = p.mean - q.mean
    if p.is_diagonal and q.is_diagonal:
        with np.errstate(over="ignore", under="ignore"):  # ratios beyond float range: inf / 0
            return p.variances / q.variances, delta / np.sqrt(q.variances)
    lq = q.chol
    a = solve_triangular(lq, p.chol, lower=True, check_finite=False)  # L_Q^{-1} L_P
    # S = A A^T = U diag(s^2) U^T: the singular values of A keep the relative accuracy of the
    # small eigenvalues of S (absolute error eps |A| on s, i.e. eps sqrt(cond S) relative on
    # lambda), where eigh of the formed S loses eps cond(S) (a 5.5e-5 nats error at
    # cond(Sigma_P) = 2e13, issue 10).
    vec, sv, _ = np.linalg.svd(a)
    # the gap scaled to max 1 first: L_Q^{-1} delta may overflow (1e308 / 1e-150), and
    # vec.T @ [inf, ...] would give inf * 0 = NaN; the scaled product is finite
    scale = float(np.max(np.abs(delta)))
    scale = scale if scale > 0.0 else 1.0
    w = solve_triangular(lq, delta / scale, lower=True, check_finite=False)
    order = np.argsort(sv)
    with np.errstate(over="ignore"):
        y = (vec.T @ w) * scale
        lam = sv * sv  # may overflow to inf (variance ratios beyond 1e308): see _log_spectrum
    if np.isnan(lam).any() or np.isnan(y).any():
        raise ValueError(
            "p and q are too far apart in scale for double precision (L_Q^{-1} L_P leaves "
            "float range); rescale both Gaussians by a common affine map (D is invariant)"
        )
    return lam[order], y[order]


def _log_spectrum(p: Gaussian, q: Gaussian) -> NDArray[np.float64] | None:
    """``log lambda`` computed without forming lambda (None where lambda is representable)."""
    if p.is_diagonal and q.is_diagonal:
        return np.log(p.variances) - np.log(q.variances)
    a = solve_triangular(q.chol, p.chol, lower=True, check_finite=False)
    sv = np.linalg.svd(a, compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.sort(2.0 * np.log(sv))


_TINY = float(np.finfo(np.float64).tiny)
_NEAR = 0.25  # |v| <= 1/4: series for log1p(v) - v (|w| <= 1/7); beyond, log1p(v) - v


def _log1p_minus(v: NDArray[np.float64]) -> NDArray[np.float64]:
    r""":math:`\log(1 + v) - v` to a few ulps relative, for every :math:`v > -1`.

    ``log1p(v) - v`` cancels for small :math:`|v|` (the value is :math:`-v^2/2`). On
    :math:`|v| \le 1/4`, with :math:`w = v/(2 + v) \in [-1/7, 1/9]`,
    :math:`\log(1+v) = 2\operatorname{artanh} w` and :math:`v = 2w/(1-w)`, so

    .. math:: \log(1+v) - v = 2\,(\operatorname{artanh} w - w) - v w
       = 2 w^3 \sum_{k \ge 0} \frac{w^{2k}}{2k+3} - v w,

    whose two terms have opposite signs only for :math:`v > 0`, and there the first is at most
    :math:`1/27` of the second; the series is summed until its tail is below
    :math:`2^{-56}` of its first term (at most 10 terms). Outside that interval
    ``log1p(v) - v`` cancels by at most a factor 9.3 (at :math:`v = 1/4`).
    """
    v = np.asarray(v, dtype=np.float64)
    near = np.abs(v) <= _NEAR
    if not near.any():
        with np.errstate(divide="ignore"):  # v = -1: log 0 = -inf, intended
            return np.asarray(np.log1p(v) - v, dtype=np.float64)
    out = np.empty_like(v)
    far = ~near
    with np.errstate(divide="ignore"):
        out[far] = np.log1p(v[far]) - v[far]
    vn = v[near]
    w = vn / (2.0 + vn)
    w2 = w * w
    top = float(np.max(w2))
    n = 1 if top == 0.0 else max(1, min(10, math.ceil(-39.0 / math.log(top))))  # top^n < 2^-56
    s = np.full_like(w, 1.0 / (2 * n + 3))
    for k in range(n - 1, -1, -1):
        s *= w2
        s += 1.0 / (2 * k + 3)
    s *= w2
    s *= 2.0 * w
    s -= vn * w
    out[near] = s
    return out


def _covariance_terms(
    lam: NDArray[np.float64], loglam: NDArray[np.float64], alpha: float, ok: NDArray[np.bool_]
) -> NDArray[np.float64]:
    r"""Per eigenvalue, twice the covariance part of :math:`D_\alpha`, without cancellation:

    .. math:: t(\lambda) = \frac{\log(\alpha + (1-\alpha)\lambda) - (1-\alpha)\log\lambda}
       {1-\alpha}, \qquad t = \lambda - 1 - \log\lambda \ \ (\alpha = 1),

    so that :math:`D_\alpha = \tfrac\alpha2\sum_i y_i^2/(\alpha + (1-\alpha)\lambda_i)
    + \tfrac12\sum_i t(\lambda_i)`. With :math:`\varphi(c, z) = \log(1 + cz) - c\log(1+z)`,
    the numerator is :math:`\varphi(\alpha, 1/\lambda - 1)` (as :math:`\alpha + (1-\alpha)
    \lambda = \lambda(1 + \alpha(1/\lambda - 1))`) and also :math:`\varphi(1-\alpha,
    \lambda - 1)`. The first form is used for :math:`\alpha \le 1/2`, the second (divided by
    :math:`c = 1-\alpha`, exact) above, so the weight c is at most 1/2. For
    :math:`|z| \le 1/4`, :math:`\varphi = r(cz) - c\,r(z)` with :math:`r(v) = \log(1+v)
    - v` from :func:`_log1p_minus`: two terms of the same sign for :math:`c < 0`, and for
    :math:`0 < c \le 1/2` the first is at most about c times the second. Elsewhere
    ``log1p(c z) - c log(1+z)`` (with :math:`\log(1+z) = \pm\log\lambda`) cancels by at most a
    factor 37 (at :math:`c = 1/2`, :math:`z = 1/4`; a grid over c and z), about 1e-14 relative. The former evaluation, ``log1p((alpha-1)(1-lam))/(alpha-1) + log(lam)``, formed
    :math:`\alpha + (1-\alpha)\lambda` as 1 plus a number near -1 when :math:`\alpha \to 0`
    and :math:`\lambda \ll 1`, an absolute error :math:`\epsilon/\lambda` in the logarithm:
    1.1e-8 nats at :math:`\alpha = 10^{-20}`, for a divergence of 2.8e-12 (issue 10).

    ``loglam`` is :math:`\log\lambda` (exact where :math:`\lambda` overflows to inf or
    underflows to 0); entries where ``ok`` is False (:math:`\Sigma_\alpha` not positive
    definite) come out as 0.
    """
    lam, loglam, ok = np.broadcast_arrays(lam, loglam, ok)
    a = alpha
    out = np.zeros(lam.shape)
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        if a <= 0.5:
            m = 1.0 / lam - 1.0  # lam = 0 (underflow): inf; lam = inf: -1, and log1p(-a) is exact
            near = ok & (np.abs(m) <= _NEAR)
            far = ok & ~near & np.isfinite(m)
            zero = ok & np.isinf(m)
            mn = m[near]
            out[near] = _log1p_minus(a * mn) - a * _log1p_minus(mn)
            out[far] = np.log1p(a * m[far]) + a * loglam[far]
            # 1 + a (1/lam - 1) with 1/lam beyond float range: from log(1/lam) = -log(lam)
            out[zero] = np.logaddexp(math.log1p(-a), math.log(a) - loglam[zero]) + a * loglam[zero]
            return out / (1.0 - a)
        c = 1.0 - a
        z = lam - 1.0  # lam = inf: inf, finite only for c > 0 (below)
        near = ok & (np.abs(z) <= _NEAR)
        big = ok & np.isinf(z)
        far = ok & ~near & ~big
        zn = z[near]
        if c == 0.0:  # the KL limit: lam - 1 - log(lam)
            out[near] = -_log1p_minus(zn)
            out[far] = z[far] - loglam[far]
            out[big] = np.inf
            return out
        out[near] = _log1p_minus(c * zn) / c - _log1p_minus(zn)
        out[far] = np.log1p(c * z[far]) / c - loglam[far]
        if c > 0.0:  # log(a + c lam) = log(c) + log(lam) + O(1/lam), lam > 1e308
            out[big] = (math.log(c) + a * loglam[big]) / c
        else:
            out[big] = np.inf  # not reached: ok is False where lam = inf and alpha > 1
    return out


def _divergence_from_spectrum(
    lam: NDArray[np.float64],
    y2: NDArray[np.float64],
    alpha: float,
    axis: int = -1,
    loglam: NDArray[np.float64] | None = None,
    log_y2: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    r"""Vectorised core: lam and y2 (squared whitened gaps) broadcast; reduce over ``axis``.

    ``loglam`` (optional) is :math:`\log\lambda` computed without forming :math:`\lambda`
    (for diagonal pairs, ``log var_P - log var_Q``), exact where :math:`\lambda` itself
    overflows to ``inf`` or underflows to 0 (variance ratios beyond 1e308). The covariance
    part is :func:`_covariance_terms` (no cancellation at any order).
    """
    u = alpha - 1.0
    # overflow means a term beyond float range (the divergence is then +inf, or the term is
    # masked below); log 0 = -inf is intended
    with np.errstate(over="ignore", divide="ignore"):
        if loglam is None:
            loglam = np.log(lam)
        # Sigma_alpha in the whitened basis: alpha + (1 - alpha) lam. Below alpha = 1 a sum of
        # two positive terms (1 - u (lam - 1) formed it as 1 plus a number near -1 at small
        # alpha and lam: relative error eps / lam); above, as before (the finiteness test
        # of renyi_finite).
        if u < 0.0:
            denom = alpha + (-u) * lam
        else:
            denom = np.ones_like(lam) if u == 0.0 else 1.0 - u * (lam - 1.0)
        ok = denom > 0.0
        finite = np.all(ok, axis=axis)
        safe = np.where(ok, denom, 1.0)
        both = np.isinf(y2) & np.isinf(safe)
        if np.any(both):
            # a gap and a variance ratio both beyond float range: y2 / denom from the logs,
            # log denom = log(1 - alpha) + log lam (alpha < 1); without log_y2, inf (as before)
            if log_y2 is not None and u < 0.0:
                ratio = np.exp(log_y2 - (math.log(-u) + loglam))
            else:
                ratio = np.full(np.shape(y2), np.inf)
            terms = np.where(both, ratio, y2 / np.where(both, 1.0, safe))
        else:
            terms = y2 / safe
        quad = 0.5 * alpha * np.sum(terms, axis=axis)
        cov = 0.5 * np.sum(_covariance_terms(lam, loglam, alpha, ok), axis=axis)
        out = quad + cov
    # Round-off can make a true zero come out as -1e-17; the divergence is non-negative.
    out = np.maximum(out, 0.0)
    return np.where(finite, out, np.inf)


def renyi_divergence(p: Gaussian, q: Gaussian, alpha: float) -> float:
    r"""Exact :math:`D_\alpha(P\|Q)` in nats between two Gaussians (seed eq. (5.4), corrected).

    Parameters
    ----------
    p, q : Gaussian
        Target and behavioural distribution, of the same dimension.
    alpha : float
        Order :math:`\alpha > 0`; ``alpha == 1`` gives the KL divergence.

    Returns
    -------
    float
        :math:`D_\alpha(P\|Q) \in [0, +\infty]`; ``inf`` exactly when
        :math:`\alpha\Sigma_Q + (1-\alpha)\Sigma_P` is not positive definite.

    Notes
    -----
    The seed's eq. (5.4) has the quadratic coefficient :math:`1/\alpha`; the correct one is
    :math:`\alpha/2` (erratum ``eq-5.4-gaussian-renyi``).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian
    >>> p, q = Gaussian(0.0, 1.0), Gaussian(1.0, 1.0)
    >>> renyi_divergence(p, q, alpha=2.0)
    1.0
    >>> renyi_divergence(Gaussian(0.0, 4.0), q, 2.0)
    inf
    >>> round(renyi_divergence(Gaussian([0.0, 1.0], [1.0, 2.0]), Gaussian([0.5, 0.0], [1.5, 1.0]), 0.5), 6)
    0.295969
    """
    a = check_alpha(alpha)
    lam, y = whitened_spectrum(p, q)
    loglam = _log_spectrum(p, q) if not np.all(np.isfinite(lam) & (lam > 0)) else None
    with np.errstate(over="ignore"):  # a gap beyond float range: y^2 = inf
        y2 = y * y
    log_y2 = None
    if np.isinf(y2).any() and p.is_diagonal and q.is_diagonal:
        with np.errstate(divide="ignore"):
            log_y2 = 2.0 * np.log(np.abs(p.mean - q.mean)) - np.log(q.variances)
    with np.errstate(invalid="ignore", over="ignore"):
        out = float(_divergence_from_spectrum(lam, y2, a, loglam=loglam, log_y2=log_y2))
    if math.isnan(out):
        raise ValueError(
            "renyi_divergence: p and q are too far apart in scale for double precision (the "
            "whitened spectrum or gap leaves float range: inf - inf); rescale both Gaussians "
            "by a common affine map (the divergence is invariant)"
        )
    return out


def exp_renyi_divergence(p: Gaussian, q: Gaussian, alpha: float) -> float:
    r""":math:`d_\alpha(P\|Q) = \exp D_\alpha(P\|Q)` (seed eq. (2.42)); may be ``inf``.

    Overflow of ``exp`` for huge but finite divergences also returns ``inf``; use
    :func:`renyi_divergence` for log values.

    Examples
    --------
    >>> import math
    >>> from mis_theory.distributions import Gaussian
    >>> d = exp_renyi_divergence(Gaussian(0.0, 1.0), Gaussian(1.0, 1.0), 2.0)
    >>> round(d, 6), math.isclose(d, math.e)
    (2.718282, True)
    """
    D = renyi_divergence(p, q, alpha)
    return math.inf if D > 709.0 else math.exp(D)


def kl_divergence(p: Gaussian, q: Gaussian) -> float:
    r"""Kullback-Leibler divergence :math:`\mathrm{KL}(P\|Q) = \lim_{\alpha\to1} D_\alpha`.

    .. math::
        \mathrm{KL}(P\|Q) = \tfrac12\bigl[\operatorname{tr}(\Sigma_Q^{-1}\Sigma_P)
        + \Delta\mu^\top\Sigma_Q^{-1}\Delta\mu - d + \log\tfrac{|\Sigma_Q|}{|\Sigma_P|}\bigr],

    the :math:`\alpha \to 1` limit of seed eq. (2.41) (and of the corrected (5.4)).

    Examples
    --------
    >>> import math
    >>> from mis_theory.distributions import Gaussian
    >>> p, q = Gaussian(0.0, 1.0), Gaussian(1.0, 2.0)
    >>> kl = kl_divergence(p, q)
    >>> round(kl, 6), math.isclose(kl, 0.5 * (1 / 2 + 1 / 2 - 1 + math.log(2)))
    (0.346574, True)
    >>> math.isclose(kl, renyi_divergence(p, q, 1.0))
    True
    """
    return renyi_divergence(p, q, 1.0)


def renyi_finite(p: Gaussian, q: Gaussian, alpha: float) -> bool:
    r"""True iff :math:`D_\alpha(P\|Q) < \infty`, i.e. :math:`\alpha\Sigma_Q + (1-\alpha)\Sigma_P \succ 0`.

    .. math:: \Sigma_\alpha = \alpha\Sigma_Q + (1-\alpha)\Sigma_P \succ 0

    is the condition under which the integral of seed eq. (2.41) converges (the
    :math:`\Sigma_\alpha` of seed eq. (5.4)).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian
    >>> renyi_finite(Gaussian(0.0, 1.9), Gaussian(0.0, 1.0), 2.0), renyi_finite(Gaussian(0.0, 2.0), Gaussian(0.0, 1.0), 2.0)
    (True, False)
    """
    a = check_alpha(alpha)
    if a <= 1.0:  # alpha Sigma_Q + (1 - alpha) Sigma_P is a positive combination
        _check_pair(p, q)
        return True
    lam, _ = whitened_spectrum(p, q)
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.all(1.0 - (a - 1.0) * (lam - 1.0) > 0.0))


@dataclass(frozen=True)
class WhitenedSpectra:
    r"""Whitened spectra of one target :math:`P` against K Gaussians :math:`Q_k`.

    Row k holds what :func:`whitened_spectrum` gives for :math:`(P, Q_k)`: the eigenvalues
    ``lam[k]`` (ascending) of :math:`L_k^{-1}\Sigma_P L_k^{-\top}` and the squared whitened
    mean gaps ``y2[k]``; ``loglam`` is :math:`\log\lambda` computed without forming
    :math:`\lambda` (exact where it overflows), ``log_y2`` the log gaps of diagonal pairs
    (None unless a gap leaves float range). One spectrum serves every order: see
    :meth:`divergences`.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianBatch
    >>> q = GaussianBatch(np.array([[1.0], [0.0]]), np.array([[[1.0]], [[2.0]]]))
    >>> spec = whitened_spectra(Gaussian(0.0, 1.0), q)
    >>> spec.lam.round(3).tolist(), spec.y2.round(3).tolist()
    ([[1.0], [0.5]], [[1.0], [0.0]])
    """

    lam: NDArray[np.float64]  # (K, d)
    y2: NDArray[np.float64]  # (K, d)
    loglam: NDArray[np.float64]  # (K, d)
    log_y2: NDArray[np.float64] | None

    def divergences(self, alpha: float) -> NDArray[np.float64]:
        r""":math:`D_\alpha(P\|Q_k)` for every k, shape (K,), as :func:`renyi_divergence`.

        Examples
        --------
        >>> from mis_theory.distributions import Gaussian, GaussianBatch
        >>> q = GaussianBatch(np.array([[1.0], [0.0]]), np.array([[[1.0]], [[2.0]]]))
        >>> spec = whitened_spectra(Gaussian(0.0, 1.0), q)
        >>> spec.divergences(2.0).round(6), spec.divergences(1.0).round(6)
        (array([1.      , 0.143841]), array([0.5     , 0.096574]))
        """
        a = check_alpha(alpha)
        with np.errstate(invalid="ignore", over="ignore"):
            out = _divergence_from_spectrum(
                self.lam, self.y2, a, loglam=self.loglam, log_y2=self.log_y2
            )
        if np.isnan(out).any():
            raise ValueError(
                "renyi_divergence_row: p and q are too far apart in scale for double precision "
                "(target p and some behaviour q_k: the whitened spectrum or gap leaves float "
                "range, inf - inf); rescale all Gaussians by a common affine map (the "
                "divergence is invariant)"
            )
        return np.asarray(out, dtype=np.float64)


def _forward_substitution(
    chols: NDArray[np.float64], rhs: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``L_k^{-1} B_k`` for lower-triangular ``chols`` (K, d, d) and ``rhs`` (K, d, m).

    Column-oriented forward substitution (reference BLAS ``dtrsm`` order: divide by the
    diagonal, then subtract the multiple from the rows below), vectorised over k. scipy's
    batched ``solve_triangular`` loops in Python (0.66 s for K = 5000, d = 4, against about
    2 ms here); the d steps here are whole-array operations. Backward stable, as LAPACK.
    """
    x = np.array(rhs, dtype=np.float64, copy=True)
    d = chols.shape[1]
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range ratios: checked later
        for i in range(d):
            x[:, i, :] /= chols[:, i, i, None]
            if i + 1 < d:
                x[:, i + 1 :, :] -= chols[:, i + 1 :, i, None] * x[:, i, None, :]
    return x


def _spectra_arrays(
    p: Gaussian,
    means: NDArray[np.float64],
    var: NDArray[np.float64] | None,
    chols: NDArray[np.float64] | None,
) -> WhitenedSpectra:
    """:class:`WhitenedSpectra` from arrays: ``var`` (K, d) for diagonal behaviours, else
    their Cholesky factors ``chols`` (K, d, d). The same operations as
    :func:`whitened_spectrum` and :func:`renyi_divergence`, batched over k (numpy's
    SVD runs LAPACK slice by slice; the triangular solves are :func:`_forward_substitution`)."""
    delta = p.mean[None, :] - means
    if p.is_diagonal and var is not None:
        with np.errstate(over="ignore", under="ignore", divide="ignore"):
            lam = p.variances[None, :] / var
            y = delta / np.sqrt(var)
            rep = np.all(np.isfinite(lam) & (lam > 0.0), axis=1, keepdims=True)
            exact = np.log(p.variances)[None, :] - np.log(var)
            loglam = np.where(rep, np.log(np.where(rep, lam, 1.0)), exact)
            y2 = y * y
            log_y2 = 2.0 * np.log(np.abs(delta)) - np.log(var) if np.isinf(y2).any() else None
        return WhitenedSpectra(lam, y2, loglam, log_y2)
    if chols is None:
        assert var is not None
        chols = np.sqrt(var)[:, :, None] * np.eye(var.shape[1])[None, :, :]
    K, d = means.shape
    a = _forward_substitution(chols, np.broadcast_to(p.chol, (K, d, d)))  # L_k^{-1} L_P
    vec, sv, _ = np.linalg.svd(a)
    scale = np.max(np.abs(delta), axis=1, keepdims=True)
    scale = np.where(scale > 0.0, scale, 1.0)
    w = _forward_substitution(chols, (delta / scale)[:, :, None])
    order = np.argsort(sv, axis=1)
    with np.errstate(over="ignore", divide="ignore"):
        y = (np.swapaxes(vec, 1, 2) @ w)[:, :, 0] * scale
        lam = sv * sv
        y = np.take_along_axis(y, order, axis=1)
        lam = np.take_along_axis(lam, order, axis=1)
        # log lam as renyi_divergence takes it: log(lam) where the whole row is representable,
        # 2 log(sv) (sorted) otherwise
        rep = np.all(np.isfinite(lam) & (lam > 0.0), axis=1, keepdims=True)
        loglam = np.where(rep, np.log(np.where(rep, lam, 1.0)), np.sort(2.0 * np.log(sv), axis=1))
        y2 = y * y
    if np.isnan(lam).any() or np.isnan(y).any():
        raise ValueError(
            "p and q are too far apart in scale for double precision (target p and some "
            "behaviour q_k: L_k^{-1} L_P leaves float range); rescale all Gaussians (behaviours "
            "included) by a common affine map (D is invariant)"
        )
    return WhitenedSpectra(lam, y2, loglam, None)


def whitened_spectra(p: Gaussian, behaviours: GaussianBatch) -> WhitenedSpectra:
    r"""Whitened spectra of one target against every member of a batch, all at once.

    Batched form of :func:`whitened_spectrum`: one batched triangular solve
    :math:`L_k^{-1} L_P` and one batched SVD on a (K, d, d) array, instead of K Python-level
    pair computations (full covariances, K = 5000, d = 4: about 20 s pair by pair, review
    H11 P1, against a few hundredths of a second here). The divergences of every order
    follow from it with :meth:`WhitenedSpectra.divergences`.

    Parameters
    ----------
    p : Gaussian
        The target.
    behaviours : GaussianBatch
        K Gaussians of the same dimension (diagonal or full).

    Returns
    -------
    WhitenedSpectra

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianBatch
    >>> q = GaussianBatch(np.zeros((2, 2)), np.array([[[1.0, 0.5], [0.5, 1.0]], [[2.0, 0.0], [0.0, 1.0]]]))
    >>> spec = whitened_spectra(Gaussian([1.0, 0.0], [4.0, 1.0]), q)
    >>> lam, _ = whitened_spectrum(Gaussian([1.0, 0.0], [4.0, 1.0]), q[0])
    >>> bool(np.allclose(spec.lam[0], lam)), spec.lam.shape
    (True, (2, 2))
    """
    if not isinstance(p, Gaussian) or not isinstance(behaviours, GaussianBatch):
        raise TypeError(
            "p must be a Gaussian and behaviours a GaussianBatch, got "
            f"{type(p).__name__} and {type(behaviours).__name__}"
        )
    if p.dim != behaviours.dim:
        raise ValueError(
            f"p has dimension {p.dim} but behaviours {behaviours.dim}; they must match"
        )
    if behaviours.is_diagonal:
        return _spectra_arrays(p, behaviours.means, behaviours.variances, None)
    return _spectra_arrays(p, behaviours.means, None, behaviours._chols)


def renyi_divergence_row(
    p: Gaussian, behaviours: GaussianBatch, alpha: float
) -> NDArray[np.float64]:
    r""":math:`D_\alpha(P\|Q_k)` for one target against K Gaussians (seed eq. (5.4),
    corrected quadratic coefficient :math:`\alpha/2`: erratum ``eq-5.4-gaussian-renyi``).

    Equal, entry by entry, to :func:`renyi_divergence` (``inf`` exactly where
    :math:`\alpha\Sigma_k + (1-\alpha)\Sigma_P` is not positive definite), computed from
    one batched spectrum (:func:`whitened_spectra`); for several orders keep the spectrum
    and call :meth:`WhitenedSpectra.divergences` per order.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianBatch
    >>> q = GaussianBatch(np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[[1.0, 0.3], [0.3, 1.0]], [[1.0, 0.0], [0.0, 1.0]]]))
    >>> p = Gaussian([0.0, 0.0], [[2.0, 0.0], [0.0, 1.0]])
    >>> row = renyi_divergence_row(p, q, 0.5)
    >>> bool(np.isclose(row[0], renyi_divergence(p, q[0], 0.5))), renyi_divergence_row(p, q, 2.0)[1]
    (True, np.float64(inf))
    """
    return whitened_spectra(p, behaviours).divergences(alpha)


def _no_nan_matrix(out: NDArray[np.float64]) -> NDArray[np.float64]:
    if np.isnan(out).any():
        raise ValueError(
            "renyi_divergence_matrix: some pair of targets and behaviours is too far apart in "
            "scale for double precision; rescale all Gaussians by a common affine map"
        )
    return out


def renyi_divergence_matrix(
    targets: GaussianBatch, behaviours: GaussianBatch, alpha: float
) -> NDArray[np.float64]:
    r"""Pairwise :math:`D_\alpha(P_k\|Q_j)` for K targets and J behaviours (seed eq. (5.4),
    corrected quadratic coefficient :math:`\alpha/2`: erratum ``eq-5.4-gaussian-renyi``).

    Parameters
    ----------
    targets : GaussianBatch
        K Gaussians :math:`P_k`.
    behaviours : GaussianBatch
        J Gaussians :math:`Q_j` of the same dimension.
    alpha : float
        Order > 0.

    Returns
    -------
    ndarray, shape (K, J)
        Entries in :math:`[0, +\infty]`.

    Notes
    -----
    Diagonal batches use a vectorised path (a K x J x d array, in row blocks): about 0.2 s for
    K = J = 2000 in d = 4 (``benchmarks/bench_renyi.py``). Shared-covariance batches reduce to
    a scaled Mahalanobis distance. Full covariances: one batched spectrum per target
    (:func:`whitened_spectra`), each entry as :func:`renyi_divergence` computes it.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianBatch
    >>> arms = GaussianBatch(np.array([[0.0], [1.0], [2.0]]), np.full((3, 1), 0.25))
    >>> D = renyi_divergence_matrix(arms, arms, 2.0)
    >>> D.round(3)
    array([[ 0.,  4., 16.],
           [ 4.,  0.,  4.],
           [16.,  4.,  0.]])
    >>> bool(np.isclose(D[0, 2], renyi_divergence(arms[0], arms[2], 2.0)))
    True
    """
    a = check_alpha(alpha)
    if not isinstance(targets, GaussianBatch) or not isinstance(behaviours, GaussianBatch):
        raise TypeError(
            "targets and behaviours must be GaussianBatch instances (GaussianBatch(means, covs)), "
            f"got {type(targets).__name__} and {type(behaviours).__name__}"
        )
    if targets.dim != behaviours.dim:
        raise ValueError(
            f"targets have dimension {targets.dim} but behaviours {behaviours.dim}; they must match"
        )
    K, J = targets.n, behaviours.n
    out = np.empty((K, J))
    if targets.is_diagonal and behaviours.is_diagonal:
        # a term that overflows is a divergence beyond float range: +inf, without a warning
        with np.errstate(over="ignore"):
            return _no_nan_matrix(_matrix_diagonal(targets, behaviours, a, out))
    for k in range(K):  # one batched spectrum per target (whitened_spectra)
        out[k] = whitened_spectra(targets[k], behaviours).divergences(a)
    return _no_nan_matrix(out)


def _matrix_diagonal(
    targets: GaussianBatch, behaviours: GaussianBatch, a: float, out: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Diagonal fast path of :func:`renyi_divergence_matrix` (fills and returns ``out``)."""
    K, J, d = targets.n, behaviours.n, targets.dim
    vp, vq = targets.variances, behaviours.variances
    same = (
        targets.shared_covariance and behaviours.shared_covariance and np.array_equal(vp[0], vq[0])
    )
    block = max(1, int(2_000_000 // max(1, J * d)))
    if same:
        half_a, var = 0.5 * a, vq[0]  # divide last: 0 gap / tiny variance is 0, never 0 * inf
        for s in range(0, K, block):
            e = min(K, s + block)
            diff = targets.means[s:e, None, :] - behaviours.means[None, :, :]
            out[s:e] = np.sum(diff * diff * half_a / var, axis=-1)
        return out
    # per element log(lam) and _covariance_terms, as renyi_divergence: splitting off
    # sum_i log(lam_i) = log|Sigma_P| - log|Sigma_Q| cancelled at small alpha (issue 10)
    u = a - 1.0
    inv_vq = 1.0 / vq
    log_vp, log_vq = np.log(vp), np.log(vq)
    # variance ratios beyond float range (lam = inf): the slow, overflow-safe path
    extreme = float(np.max(vp)) * float(np.max(inv_vq)) > 1e300 or not np.isfinite(inv_vq).all()
    if extreme:
        return _matrix_pairwise(targets, behaviours, a)
    for s in range(0, K, block):
        e = min(K, s + block)
        lam = vp[s:e, None, :] * inv_vq[None, :, :]
        with np.errstate(divide="ignore"):
            loglam = np.log(lam)
        sub = lam < _TINY  # subnormal or 0: log from the variances
        if sub.any():
            loglam = np.where(sub, log_vp[s:e, None, :] - log_vq[None, :, :], loglam)
        diff = targets.means[s:e, None, :] - behaviours.means[None, :, :]
        # alpha + (1 - alpha) lam, as _divergence_from_spectrum forms it
        denom = a + (-u) * lam if u < 0.0 else 1.0 - u * (lam - 1.0)
        ok = denom > 0.0
        finite = np.all(ok, axis=-1)
        safe = np.where(ok, denom, 1.0)
        quad = (0.5 * a) * np.einsum("kjd,kjd->kj", diff * diff, inv_vq[None, :, :] / safe)
        cov = 0.5 * np.sum(_covariance_terms(lam, loglam, a, ok), axis=-1)
        block_out = np.maximum(quad + cov, 0.0)
        out[s:e] = np.where(finite, block_out, np.inf)
    return out


def _matrix_pairwise(
    targets: GaussianBatch, behaviours: GaussianBatch, a: float
) -> NDArray[np.float64]:
    """Pair by pair with :func:`renyi_divergence` (overflow-safe, slow): for diagonal batches
    whose variance ratios leave float range."""
    return np.array([[renyi_divergence(pk, qj, a) for qj in behaviours] for pk in targets])
