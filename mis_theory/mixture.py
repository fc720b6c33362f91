r"""Rényi divergences from a Gaussian (or a Gaussian mixture) to a Gaussian mixture.

OPTIMIST needs :math:`d_\alpha(P\|\Phi)` for a Gaussian target :math:`P` and the mixture
:math:`\Phi = \sum_k \beta_k Q_k` of the behavioural Gaussians (seed Sec. 5.1.1). It has no
closed form. This module gives

* two *upper bounds* that are cheap and rigorous: the harmonic-mean bound of seed Thm 5.1.1
  (eq. (5.3)) and the tightest member of the variational family of seed Lemma A.0.1
  (a convex program solved with cvxpy);
* two *reference values*: adaptive quadrature (d <= 2) or a Gauss-Hermite grid (d = 3) with an
  error estimate, and a Monte-Carlo estimate with an asymptotic confidence interval;
* the effective-sample-size estimate of seed eqs. (5.13)-(5.14), which the seed itself reports
  as unreliable (we measure why).

Conventions: :math:`D_\alpha = \frac{1}{\alpha-1}\log\int p^\alpha \Phi^{1-\alpha}` in nats,
:math:`d_\alpha = e^{D_\alpha}`; :math:`\alpha = 1` is the Kullback-Leibler limit. Every result
is a frozen dataclass with the field ``D`` and the property ``d`` (``inf`` when ``D`` is
``inf`` or ``exp`` would overflow). Everything is computed in log space.

Finiteness (used throughout, proved here once). Write
:math:`h_k = \alpha\log p + (1-\alpha)\log(\beta_k q_k)`, a quadratic with Hessian
:math:`-\Lambda_k`, :math:`\Lambda_k = \alpha\Sigma_P^{-1} + (1-\alpha)\Sigma_k^{-1}`.
For :math:`\alpha > 1`, :math:`1-\alpha < 0` and :math:`\beta_k q_k \le \Phi \le K\max_k\beta_k
q_k` give

.. math::
    K^{1-\alpha}\min_k e^{h_k} \le p^\alpha\Phi^{1-\alpha} \le \min_k e^{h_k}.

Hence the integral is finite iff :math:`\min_k e^{h_k}` is integrable, i.e. (up to the
boundary case) iff :math:`\max_k u^\top\Lambda_k u > 0` for every unit vector :math:`u`. A
single positive-definite :math:`\Lambda_k` (equivalently :math:`\alpha\Sigma_k +
(1-\alpha)\Sigma_P \succ 0`, i.e. :math:`D_\alpha(P\|Q_k) < \infty`) is sufficient. In d = 1
it is also necessary (:math:`\Lambda_k` grows with :math:`\sigma_k`, so the widest component
decides). **In d >= 2 it is not necessary**: for :math:`P = \mathcal N(0, I_2)`,
:math:`\alpha = 2` and three components with :math:`\Sigma_k^{-1} = I + 3 v_k v_k^\top`
(:math:`v_k` at 0, 60 and 120 degrees), every :math:`D_2(P\|Q_k) = \infty` (so the harmonic-
mean bound is :math:`\infty`) while :math:`\max_k u^\top\Lambda_k u \ge 1/4` for all unit
:math:`u`, so :math:`D_2(P\|\Phi) < \infty`; no convex combination of the :math:`\Lambda_k` is
positive definite either (the uniform one is :math:`-I/2`), so the S-lemma certificate fails
too. We decide the sign of :math:`\min_u\max_k u^\top\Lambda_k u` numerically
(:func:`_mixture_order_finite`). For :math:`\alpha < 1` the integral is always finite
(:math:`\Phi^{1-\alpha} \le \sum_k(\beta_k q_k)^{1-\alpha}` and every :math:`\Lambda_k \succ 0`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mis_theory._lazy import LazyModule, cho_solve, solve_triangular
from mis_theory._validation import (
    as_real_array,
    check_alpha,
    check_generator,
    check_memory,
    check_positive_int,
    check_probability,
)
from mis_theory.distributions import Gaussian, GaussianMixture
from mis_theory.renyi import renyi_divergence, renyi_finite

# ``import scipy.special`` costs ~0.2 s (it pulls array-api-compat, numpy.f2py and more); the
# OPTIMIST agent imports this module for the harmonic bound, so it is imported on first use
special: Any = LazyModule("scipy.special")

# imported on first use: scipy.stats alone costs ~1 s at import (mis_theory._lazy)
integrate = LazyModule("scipy.integrate")
optimize = LazyModule("scipy.optimize")
stats = LazyModule("scipy.stats")

__all__ = [
    "MixtureBound",
    "VariationalBound",
    "QuadratureResult",
    "MonteCarloResult",
    "ESSEstimate",
    "harmonic_mean_bound",
    "log_harmonic_mean_bound",
    "mixture_harmonic_bound",
    "variational_bound",
    "renyi_quadrature",
    "renyi_monte_carlo",
    "ess_divergence_estimate",
    "mixture_renyi_finite",
]

_LOG_MAX = 709.0  # exp(709) ~ 8.2e307 < float max
_LOG_2PI = math.log(2.0 * math.pi)
_NEAR_ONE = 0.05  # |alpha - 1| at or below this: Monte Carlo uses the cumulant (KL) form
_QUAD_NEAR_ONE = 1e-2  # |alpha-1| <= this and |log I| < 1: quadrature of p expm1(t w) / t
_QUAD_TOL = 1e-6  # relative error target behind QuadratureResult.converged
_PRUNE = 1e8  # scaled Lemma A.0.1 coefficients above this are held at phi = 0 in the solver


def _exp_or_inf(D: float) -> float:
    if math.isnan(D):  # pragma: no cover - never produced by this module
        raise ValueError("D is NaN")
    if D > _LOG_MAX:
        return math.inf
    return math.exp(D)


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class MixtureBound:
    r"""Harmonic-mean upper bound :math:`D \ge D_\alpha(P\|\Phi)` (seed Thm 5.1.1).

    Attributes
    ----------
    D : float
        The bound in nats (``inf`` when every component divergence is infinite).
    component_D : ndarray, shape (K,)
        :math:`D_\alpha(P\|Q_k)` for each component.
    weights : ndarray, shape (K,)
        The mixture weights :math:`\beta_k`.
    alpha : float
        The order.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> b = harmonic_mean_bound(p, phi, 2.0)
    >>> round(b.D, 6), b.component_D.round(6).tolist(), b.weights.tolist()
    (1.0, [1.0, 1.0], [0.5, 0.5])
    """

    D: float
    component_D: NDArray[np.float64] = field(repr=False)
    weights: NDArray[np.float64] = field(repr=False)
    alpha: float = 2.0

    @property
    def d(self) -> float:
        """:math:`e^D` (``inf`` allowed)."""
        return _exp_or_inf(self.D)


@dataclass(frozen=True)
class VariationalBound:
    r"""Tightest bound of the variational family of seed Lemma A.0.1.

    Attributes
    ----------
    D : float
        Upper bound on :math:`D_\alpha(\Psi\|\Phi)` in nats, evaluated exactly (log space) at
        the returned feasible ``phi``, ``psi``; it is a valid bound whatever the solver
        accuracy.
    phi, psi : ndarray, shape (L, K)
        Variational parameters: ``phi.sum(1) == zeta``, ``psi.sum(0) == beta``.
    status : str
        cvxpy status (``"optimal"``, ...), or ``"infinite"`` when some target component has
        infinite divergence to every behavioural component (the family is then trivial), or
        ``"overflow"`` when :math:`(\alpha-1)D_\alpha(P_l\|Q_k)` exceeds float range (alpha
        ~ 1e155) and the program is not solved. Whatever the status (Clarabel reports
        ``"infeasible"`` or ``"unbounded"`` for some feasible programs at alpha >= 5), ``D``
        is the exact value at the returned feasible point, polished from the (A.71) start.
    solver_D : float
        The bound at the raw solver output (before the exact block-coordinate polish).
    iterations : int
        Polishing sweeps performed.
    log_phi, log_psi : ndarray, shape (L, K)
        Natural logs of ``phi`` and ``psi`` (``-inf`` for zeros); exact where ``phi``/``psi``
        underflow (entries below 1e-308 occur when divergences exceed ~700 nats).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> v = variational_bound(p, phi, 2.0)
    >>> v.status, round(v.D, 4)
    ('optimal', 1.0)
    """

    D: float
    phi: NDArray[np.float64] = field(repr=False)
    psi: NDArray[np.float64] = field(repr=False)
    status: str
    alpha: float
    solver_D: float = math.nan
    iterations: int = 0
    log_phi: NDArray[np.float64] | None = field(default=None, repr=False)
    log_psi: NDArray[np.float64] | None = field(default=None, repr=False)

    @property
    def d(self) -> float:
        """:math:`e^D` (``inf`` allowed)."""
        return _exp_or_inf(self.D)


@dataclass(frozen=True)
class QuadratureResult:
    r"""Numerical-integration reference value of :math:`D_\alpha(P\|\Phi)`.

    Attributes
    ----------
    D : float
        Estimate in nats (``inf`` when the integral diverges, decided analytically).
    error : float
        Estimated absolute error on ``D`` (integration error plus a bound on the truncated
        tails, propagated by :math:`\delta D \approx \delta I / (|\alpha-1| I)`).
    method : str
        ``"quad"`` (d = 1), ``"cubature"`` (d = 2), ``"gauss-hermite"`` (d = 3), ``"analytic"``
        (``inf``).
    log_integral : float
        :math:`\log\int p^\alpha\Phi^{1-\alpha}` (for :math:`\alpha \ne 1`).
    converged : bool
        ``error <= 1e-6 * max(1, |D|)``; False flags a result whose tolerance was not
        reached (``error`` then says by how much).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> r = renyi_quadrature(p, phi, 2.0)
    >>> round(r.D, 8), r.error < 1e-8, r.converged
    (0.20060193, True, True)
    """

    D: float
    error: float
    method: str
    alpha: float
    log_integral: float = math.nan
    converged: bool = True

    @property
    def d(self) -> float:
        """:math:`e^D` (``inf`` allowed)."""
        return _exp_or_inf(self.D)


@dataclass(frozen=True)
class MonteCarloResult:
    r"""Monte-Carlo estimate of :math:`D_\alpha(P\|\Phi)` with an asymptotic interval.

    Attributes
    ----------
    D : float
        Point estimate in nats (biased: see :func:`renyi_monte_carlo`).
    ci : tuple of float
        Asymptotic ``confidence`` interval (delta method on the log scale).
    n : int
        Sample size.
    variance_finite : bool
        Whether the summands have finite variance (else the interval is meaningless).
    sampler : str
        ``"target"`` (z ~ P) or ``"behaviour"`` (z ~ Phi).
    se_log : float
        Standard error of the log of the sample mean (``inf`` when ``D`` is infinite).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> mc = renyi_monte_carlo(p, phi, 2.0, n=20000, rng=np.random.default_rng(0))
    >>> mc.n, mc.variance_finite, mc.ci[0] <= mc.D <= mc.ci[1]
    (20000, True, True)
    """

    D: float
    ci: tuple[float, float]
    n: int
    variance_finite: bool
    sampler: str
    alpha: float
    confidence: float
    se_log: float = math.nan

    @property
    def d(self) -> float:
        """:math:`e^D` (``inf`` allowed)."""
        return _exp_or_inf(self.D)


@dataclass(frozen=True)
class ESSEstimate:
    r"""Effective-sample-size estimate :math:`\hat d_2 = n/\widehat{ESS}` (seed eq. (5.13)).

    Attributes
    ----------
    D : float
        :math:`\log\hat d_2` in nats (always :math:`\le \log n`).
    ess : float
        :math:`\widehat{ESS} = \|w\|_1^2/\|w\|_2^2` (seed eq. (5.14)).
    n : int
        Sample size.
    consistent : bool
        :math:`d_2(P\|\Phi) < \infty` (then :math:`\hat d_2 \to d_2` almost surely).
    variance_finite : bool
        :math:`E_\Phi[w^4] < \infty` (needed for a CLT at rate :math:`n^{-1/2}`).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> e = ess_divergence_estimate(p, phi, n=20000, rng=np.random.default_rng(0))
    >>> e.n, round(e.D, 2), e.variance_finite
    (20000, 0.2, True)
    """

    D: float
    ess: float
    n: int
    consistent: bool
    variance_finite: bool

    @property
    def d(self) -> float:
        """:math:`e^D`."""
        return _exp_or_inf(self.D)


# ----------------------------------------------------------------------------- validation
def _as_mixture(q: Any, name: str) -> GaussianMixture:
    if isinstance(q, GaussianMixture):
        return q
    if isinstance(q, Gaussian):
        return GaussianMixture([1.0], [q])
    raise TypeError(
        f"{name} must be a GaussianMixture (or a Gaussian, a one-component mixture), "
        f"got {type(q).__name__}"
    )


def _check_target(p: Any, name: str = "p") -> Gaussian:
    if not isinstance(p, Gaussian):
        raise TypeError(
            f"{name} must be a Gaussian, got {type(p).__name__}; "
            "for a mixture target use variational_bound"
        )
    return p


def _check_dims(p_dim: int, q: GaussianMixture, pname: str, qname: str) -> None:
    if p_dim != q.dim:
        raise ValueError(
            f"{pname} has dimension {p_dim} but {qname} has dimension {q.dim}; they must match"
        )


# ----------------------------------------------------------------------------- harmonic bound
def _affine_gaussian(g: Gaussian, m: NDArray[np.float64], L: NDArray[np.float64]) -> Gaussian:
    r"""Law of :math:`L^{-1}(X - m)` for :math:`X \sim g` (``L`` lower triangular)."""
    mean = solve_triangular(L, g.mean - m, lower=True)
    if g.is_diagonal and np.count_nonzero(L - np.diag(np.diag(L))) == 0:
        return Gaussian(mean, g.variances / np.diag(L) ** 2)
    B = solve_triangular(L, g.chol, lower=True)  # B B^T = L^{-1} Sigma L^{-T}
    # Cholesky factor of B B^T from a QR of B^T (B^T = Q R gives B B^T = R^T R), without
    # forming B B^T, whose small eigenvalues would lose their relative accuracy.
    R = np.linalg.qr(B.T, mode="r")
    s = np.where(np.diag(R) < 0, -1.0, 1.0)
    return Gaussian._from_cholesky(mean, (s[:, None] * R).T)


def _rotate(p: Gaussian, q: GaussianMixture, theta: float) -> tuple[Gaussian, GaussianMixture]:
    """``(p, q)`` mapped by the rotation of angle ``theta`` (d = 2; identity otherwise)."""
    if p.dim != 2:
        return p, q
    c, s = math.cos(theta), math.sin(theta)
    M = np.array([[c, -s], [s, c]])

    def rot(g: Gaussian) -> Gaussian:
        R = np.linalg.qr((M @ g.chol).T, mode="r")
        sg = np.where(np.diag(R) < 0, -1.0, 1.0)
        return Gaussian._from_cholesky(M @ g.mean, (sg[:, None] * R).T)

    return rot(p), GaussianMixture(q.weights, [rot(c_) for c_ in q.components])


def _whiten(
    p: Gaussian, q: GaussianMixture, m: NDArray[np.float64] | None = None,
    L: NDArray[np.float64] | None = None,
) -> tuple[Gaussian, GaussianMixture]:
    r"""``(p, q)`` mapped by :math:`x \mapsto L^{-1}(x - m)` (default: P's mean and Cholesky
    factor, so that P becomes :math:`\mathcal N(0, I)`).

    Rényi divergences and :math:`\int p^\alpha\Phi^{1-\alpha}` are invariant under this
    bijection (the Jacobians cancel). In the new coordinates the mean differences are formed
    once, exactly as given (means of 1e150 with O(1) offsets keep their offsets), and a
    near-singular P (condition number 1e13) becomes the identity. Falls back to the original
    coordinates when a mapped covariance is not numerically positive definite.
    """
    own = m is None or L is None
    if m is None or L is None:
        m, L = p.mean, p.chol
    try:
        comps = [_affine_gaussian(c, m, L) for c in q.components]
        pw = Gaussian(np.zeros(p.dim), np.ones(p.dim)) if own else _affine_gaussian(p, m, L)
    except ValueError:
        return p, q
    return pw, GaussianMixture(q.weights, comps)


def _logsumexp_neg(a: NDArray[np.float64], axis: int = -1) -> NDArray[np.float64]:
    """``-logsumexp(a, axis)`` returning ``+inf`` (no warning) where every entry is ``-inf``."""
    m = np.max(a, axis=axis, keepdims=True)
    empty = m == -np.inf
    if np.any(empty):
        m = np.where(empty, 0.0, m)
    s = np.sum(np.exp(a - m), axis=axis, keepdims=True)
    with np.errstate(divide="ignore"):
        # s == 0 exactly where the slice is empty: -log 0 = +inf; "+ 0.0" turns -0.0 into 0.0
        out = -(m + np.log(s)) + 0.0
    squeezed: NDArray[np.float64] = np.squeeze(out, axis=axis)
    return squeezed


def log_harmonic_mean_bound(D_components: ArrayLike, weights: ArrayLike) -> NDArray[np.float64]:
    r"""Vectorized harmonic-mean bound :math:`-\log\sum_k \beta_k e^{-D_k}` (seed eq. (5.3)).

    .. math::
        D_\alpha(P\|\Phi) \le -\log \sum_{k} \beta_k\, e^{-D_\alpha(P\|Q_k)}
        \quad\Longleftrightarrow\quad
        d_\alpha(P\|\Phi) \le \Bigl(\sum_k \beta_k / d_\alpha(P\|Q_k)\Bigr)^{-1}.

    Parameters
    ----------
    D_components : array_like, shape (..., K)
        Component divergences :math:`D_\alpha(P\|Q_k)` in nats; ``+inf`` allowed, NaN and
        negative values (``-inf`` included) rejected.
    weights : array_like, shape (K,) or broadcastable to (..., K)
        Non-negative weights summing to one along the last axis (tolerance 1e-9).

    Returns
    -------
    ndarray, shape (...)
        The bound; ``+inf`` where every term with positive weight is infinite.

    Notes
    -----
    Valid for every :math:`\alpha > 0` (see :func:`harmonic_mean_bound`), including the KL case
    :math:`\alpha = 1` with :math:`D_k = \mathrm{KL}(P\|Q_k)`.

    Examples
    --------
    >>> import math
    >>> D = log_harmonic_mean_bound([[1.0, 1.0], [0.5, np.inf]], [0.5, 0.5])
    >>> D.round(6)
    array([1.      , 1.193147])
    >>> math.isclose(D[1], 0.5 + math.log(2))
    True
    """
    D = as_real_array(D_components, "D_components")
    w = as_real_array(weights, "weights")
    if D.ndim == 0:
        raise ValueError("D_components must have a last axis of length K >= 1, got a scalar")
    if D.shape[-1] == 0:
        raise ValueError("D_components is empty: a mixture needs at least one component")
    if not np.all(D >= 0.0):  # one pass: catches NaN, -inf and negative values
        bad = float(D[~(D >= 0.0)].flat[0])
        raise ValueError(
            f"D_components contains {bad!r}: Rényi divergences lie in [0, +inf] (nats); "
            "pass D = log d, never NaN or a negative number"
        )
    if w.ndim == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"weights must be finite, non-negative and of length K, got {w!r}")
    try:
        np.broadcast_shapes(D.shape, w.shape)
    except ValueError:
        raise ValueError(
            f"weights of shape {w.shape} do not broadcast against D_components of shape {D.shape}"
        ) from None
    sums = np.sum(w, axis=-1)
    if np.any(np.abs(sums - 1.0) > 1e-9):
        raise ValueError(
            f"weights must sum to 1 along the last axis (got sums {np.unique(sums)[:4]}); "
            "divide them by their sum"
        )
    with np.errstate(divide="ignore"):
        logw = np.log(w)
    # log w - D is -inf (never NaN) for D = +inf or w = 0, since D > -inf was checked.
    return _logsumexp_neg(logw - D, axis=-1)


def harmonic_mean_bound(
    p: Gaussian, mixture: GaussianMixture | Gaussian, alpha: float
) -> MixtureBound:
    r"""Harmonic-mean upper bound of seed Thm 5.1.1, eq. (5.3), computed in log space.

    .. math::
        d_\alpha(P\|\Phi) \le \frac{1}{\sum_k \beta_k / d_\alpha(P\|Q_k)},\qquad
        D_\alpha(P\|\Phi) \le -\log\sum_k \exp\bigl(\log\beta_k - D_\alpha(P\|Q_k)\bigr).

    Parameters
    ----------
    p : Gaussian
        Target :math:`P`.
    mixture : GaussianMixture or Gaussian
        Behaviour :math:`\Phi = \sum_k \beta_k Q_k`.
    alpha : float
        Order :math:`\alpha > 0` (``1`` is KL).

    Returns
    -------
    MixtureBound
        ``D`` is ``inf`` iff every component divergence is infinite.

    Notes
    -----
    Guarantee. The seed states it for :math:`\alpha \ge 1`. It holds for every
    :math:`\alpha > 0`: for :math:`\alpha \in (0, 1)` the Jensen step (A.68) reverses
    (:math:`x^\alpha` is concave), giving :math:`d^{\alpha-1} \ge \sum\phi^\alpha\beta^{1-\alpha}
    d_k^{\alpha-1}`; the right side is concave in :math:`\phi` and its maximiser over the
    simplex is again (A.71), with the same value :math:`(\sum_k\beta_k/d_k)^{1-\alpha}`; raising
    to :math:`1/(\alpha-1) < 0` reverses the inequality once more, so the same bound holds. At
    :math:`\alpha = 1` it is the Hershey-Olsen variational KL bound
    :math:`\mathrm{KL}(P\|\Phi) \le -\log\sum_k\beta_k e^{-\mathrm{KL}(P\|Q_k)}`. Checked against
    quadrature in ``tests/test_mixture.py`` for :math:`\alpha \in (0, 1)` too.

    The bound is :math:`\infty` as soon as every :math:`D_\alpha(P\|Q_k)` is, even though
    :math:`D_\alpha(P\|\Phi)` can be finite in d >= 2 (module docstring).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> import math
    >>> b = harmonic_mean_bound(p, phi, 2.0)
    >>> round(b.D, 6), math.isclose(b.D, 1.0)
    (1.0, True)
    >>> ref = renyi_quadrature(p, phi, 2.0).D
    >>> round(ref, 6), ref <= b.D
    (0.200602, True)
    """
    p = _check_target(p)
    q = _as_mixture(mixture, "mixture")
    _check_dims(p.dim, q, "p", "mixture")
    a = check_alpha(alpha)
    comp = np.array([renyi_divergence(p, qk, a) for qk in q.components], dtype=np.float64)
    D = float(log_harmonic_mean_bound(comp, q.weights))
    return MixtureBound(D=D, component_D=comp, weights=q.weights.copy(), alpha=a)


def mixture_harmonic_bound(
    target: GaussianMixture | Gaussian, behaviour: GaussianMixture | Gaussian, alpha: float
) -> float:
    r"""Convexity + harmonic bound for a mixture target :math:`\Psi = \sum_l\zeta_l P_l`.

    .. math::
        d_\alpha(\Psi\|\Phi)^{\alpha-1} \le \sum_l \zeta_l\, h_l^{\alpha-1},\qquad
        h_l = \Bigl(\sum_k \beta_k/d_\alpha(P_l\|Q_k)\Bigr)^{-1}

    (for :math:`\alpha>1`; reversed twice for :math:`\alpha<1`; :math:`\alpha = 1`:
    :math:`\sum_l\zeta_l\log h_l`). It is the Lemma A.0.1 member with
    :math:`\psi_{lk} = \zeta_l\beta_k`, :math:`\phi_{lk} = \zeta_l \phi^{(l)}_k` (A.71), hence
    never tighter than :func:`variational_bound`. Returns the bound on :math:`D` in nats.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> target = GaussianMixture([0.5, 0.5], [Gaussian(-0.5, 1.0), Gaussian(0.5, 1.0)])
    >>> ub = mixture_harmonic_bound(target, phi, 2.0)
    >>> round(ub, 6), variational_bound(target, phi, 2.0).D <= ub + 1e-6
    (0.816219, True)
    """
    psi_mix = _as_mixture(target, "target")
    phi_mix = _as_mixture(behaviour, "behaviour")
    _check_dims(psi_mix.dim, phi_mix, "target", "behaviour")
    a = check_alpha(alpha)
    h = np.array([harmonic_mean_bound(pl, phi_mix, a).D for pl in psi_mix.components])
    z = psi_mix.weights
    pos = z > 0
    if a == 1.0:
        return float(np.sum(z[pos] * h[pos]))
    if a > 1.0 and np.any(np.isinf(h[pos])):
        return math.inf
    fin = pos & np.isfinite(h)  # for alpha < 1 an infinite h_l contributes h_l^(alpha-1) = 0
    if not np.any(fin):
        return math.inf
    with np.errstate(divide="ignore"):
        log_z = np.log(z[pos])
    return _log_power_mean(log_z, h[pos], a - 1.0)


# ----------------------------------------------------------------------------- variational bound
def _log_power_mean(log_w: NDArray[np.float64], v: NDArray[np.float64], u: float) -> float:
    r""":math:`\frac1u\log\bigl(\sum_i w_i e^{u v_i}/\sum_i w_i\bigr)` (nats), accurate as
    :math:`u = \alpha - 1 \to 0` and without overflow for :math:`|u v_i|` beyond float range.

    ``log_w`` are finite log weights, ``v`` values in :math:`(-\infty, +\infty]`; for
    :math:`u < 0` an infinite :math:`v_i` contributes :math:`e^{uv_i} = 0`, for :math:`u > 0`
    it makes the result ``inf``. The direct form ``logsumexp(log_w + u v) / u`` loses
    :math:`\epsilon\max_i|\log w_i|/|u|` (0.27 nats at :math:`|u| = 10^{-15}` with weights
    1/2) and overflows once :math:`u v_i > 1.8\cdot10^{308}` (alpha ~ 1e155; issue 10,
    ``tests/fuzz/test_variational_fuzz.py``). Here :math:`v` is shifted by its weighted mean
    :math:`m = \sum\bar w_i v_i` (the :math:`u \to 0` limit), :math:`x_i = u(v_i - m)`, and
    the result is :math:`m + \log S/u`, :math:`S = \sum_i\bar w_i e^{x_i}`, with
    :math:`\log S = \mathrm{log1p}(\sum_i\bar w_i\,\mathrm{expm1}(x_i))`: its absolute error
    is :math:`O(\epsilon\sum_i\bar w_i|v_i - m|)`, the rounding of the KL form itself (a shift
    by :math:`\max v` instead cancels :math:`m + \log S/u` when a tiny-weight :math:`v_i` is
    huge: 1e-7 nats at alpha = 1 + 1e-15 with :math:`v` up to 3e4). When some
    :math:`x_i > 50` (:math:`|u|` times the spread of :math:`v` is large) the shift is
    :math:`\max v` (:math:`\min v` for :math:`u < 0`) and :math:`\log S` a logsumexp of
    non-positive exponents (an overflow there is a zero term). The weights are normalised
    (:math:`\sum\zeta_l = 1` holds only to rounding, which :math:`1/u` would amplify).
    """
    fin = np.isfinite(v)
    if u > 0.0 and not np.all(fin):
        return math.inf
    if not np.any(fin):  # u < 0 and every term is e^{-inf} = 0
        return math.inf
    lwn = log_w - float(special.logsumexp(log_w))
    wf = np.exp(lwn[fin])
    m = math.fsum((wf * v[fin]).tolist()) / math.fsum(wf.tolist())
    with np.errstate(over="ignore"):
        x = np.where(fin, u * (np.where(fin, v, m) - m), -np.inf)
    if float(np.max(x)) <= 50.0:
        s = math.fsum((np.exp(lwn) * np.expm1(x)).tolist())  # expm1(-inf) = -1: a zero term
        y = math.log1p(s) if s >= -0.5 else float(special.logsumexp(lwn + x))
        return m + y / u + 0.0
    m = float(np.max(v[fin])) if u > 0.0 else float(np.min(v[fin]))
    with np.errstate(over="ignore"):  # an overflow is -inf here: a zero term
        x = np.where(fin, u * (np.where(fin, v, m) - m), -np.inf)
    return m + float(special.logsumexp(lwn + x)) / u + 0.0


def _bound_value(
    D: NDArray[np.float64], a: float, log_phi: NDArray[np.float64], log_psi: NDArray[np.float64]
) -> float:
    """Exact Lemma A.0.1 value (nats) at (phi, psi) given in logs; -inf log means zero."""
    active = np.isfinite(log_phi)
    if a == 1.0:
        if np.any(active & ~np.isfinite(log_psi)):
            return math.inf
        phi = np.exp(np.where(active, log_phi, 0.0)) * active
        val = np.where(active, D + log_phi - np.where(active, log_psi, 0.0), 0.0)
        return float(np.sum(phi * val))
    if np.any(active & ~np.isfinite(D)) and a > 1.0:
        return math.inf
    if a > 1.0 and np.any(active & ~np.isfinite(log_psi)):
        return math.inf
    ok = active & np.isfinite(D) & np.isfinite(log_psi)
    if not np.any(ok):
        return math.inf
    # sum phi^a psi^(1-a) c = sum phi e^{(a-1) v}, v = D + log phi - log psi (+inf: a zero term,
    # alpha < 1 only), summed stably near alpha = 1 (_log_power_mean)
    v = np.where(ok, np.where(ok, D, 0.0) + log_phi - np.where(ok, log_psi, 0.0), np.inf)
    return _log_power_mean(log_phi[active], v[active], a - 1.0)


def _log_normalise(
    v: NDArray[np.float64], log_total: NDArray[np.float64], axis: int
) -> NDArray[np.float64]:
    """``log(total * exp(v) / sum(exp(v)))`` along ``axis``; all ``-inf`` slices stay ``-inf``."""
    m = np.max(v, axis=axis, keepdims=True)
    empty = ~np.isfinite(m)
    m_safe = np.where(empty, 0.0, m)
    s = np.sum(np.exp(v - m_safe), axis=axis, keepdims=True)
    log_s = np.log(np.where(empty, 1.0, s))
    ok = np.isfinite(v) & ~empty
    tot = np.broadcast_to(np.expand_dims(log_total, axis), v.shape)
    # (v - m) - log s, not v - (m + log s): with |v| ~ 1e8 (far means at small alpha) the
    # rounded m + log s put the slice sums 4e-9 off their totals (issue 10 fuzz)
    return np.where(
        ok, (np.where(ok, v, 0.0) - m_safe) - log_s + np.where(np.isfinite(tot), tot, 0.0), -np.inf
    ) + np.where(np.isfinite(tot) | ~ok, 0.0, -np.inf)


def _psi_given_phi(
    D: NDArray[np.float64],
    a: float,
    log_phi: NDArray[np.float64],
    log_beta: NDArray[np.float64],
    zeta: NDArray[np.float64],
) -> NDArray[np.float64]:
    r"""Optimal :math:`\psi` for fixed :math:`\phi`: :math:`\psi_{lk} = \beta_k
    a_{lk}^{1/\alpha}/\sum_{l'} a_{l'k}^{1/\alpha}`, :math:`a = c\,\phi^\alpha` (Lagrange).

    A column that no :math:`\phi` uses gets :math:`\psi_{lk} = \zeta_l\beta_k` (any feasible
    split; its terms vanish).
    """
    ok = np.isfinite(log_phi) & np.isfinite(D)
    # (a - 1) (D / a), not ((a - 1) / a) D: for a subnormal alpha (a - 1) / a is -inf and
    # D = 0, whose product was NaN (issue 10); D / a stays finite (D_alpha = O(alpha))
    with np.errstate(over="ignore"):
        Da = np.where(ok, D, 0.0) / a
        ok = ok & np.isfinite(Da)
        u = np.where(ok, (a - 1.0) * np.where(ok, Da, 0.0) + np.where(ok, log_phi, 0.0), -np.inf)
    out = _log_normalise(u, log_beta, axis=0)
    empty = ~np.any(ok, axis=0)
    if np.any(empty):
        with np.errstate(divide="ignore"):
            fill = np.log(zeta)[:, None] + log_beta[None, :]
        out[:, empty] = fill[:, empty]
    return out


def _polish(
    D: NDArray[np.float64],
    a: float,
    log_phi: NDArray[np.float64],
    log_zeta: NDArray[np.float64],
    log_beta: NDArray[np.float64],
    zeta: NDArray[np.float64],
    max_sweeps: int = 2000,
    rtol: float = 1e-14,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    r"""Exact block-coordinate minimisation of the Lemma A.0.1 bound.

    For fixed :math:`\phi` the optimal :math:`\psi` is :func:`_psi_given_phi`; for fixed
    :math:`\psi` the optimal :math:`\phi_{lk} \propto \psi_{lk} e^{-D_{lk}}` over k (both by
    Lagrange; the same formulas hold for :math:`\alpha<1`, where they maximise the concave sum,
    and at :math:`\alpha = 1`, where they are Hershey-Olsen's updates). A sweep is accepted only
    if it lowers the bound, so the result is never worse than the start.
    """
    Dfin = np.where(np.isfinite(D), D, 0.0)

    def phi_of(lpsi: NDArray[np.float64]) -> NDArray[np.float64]:
        ok = np.isfinite(lpsi) & np.isfinite(D)
        v = np.where(ok, np.where(ok, lpsi, 0.0) - Dfin, -np.inf)
        return _log_normalise(v, log_zeta, axis=1)

    log_psi = _psi_given_phi(D, a, log_phi, log_beta, zeta)
    best = _bound_value(D, a, log_phi, log_psi)
    sweeps = 0
    for _ in range(max_sweeps):
        new_phi = phi_of(log_psi)
        if np.any((zeta > 0) & ~np.any(np.isfinite(new_phi), axis=1)):
            break  # a row of psi underflowed to 0 (subnormal alpha): phi would be infeasible
        new_psi = _psi_given_phi(D, a, new_phi, log_beta, zeta)
        val = _bound_value(D, a, new_phi, new_psi)
        if not val < best:
            break
        sweeps += 1
        improvement = best - val
        log_phi, log_psi, best = new_phi, new_psi, val
        if improvement <= rtol * max(1.0, abs(val)):
            break
    return log_phi, log_psi, sweeps


def _cvx_solve(
    D: NDArray[np.float64], a: float, zeta: NDArray[np.float64], beta: NDArray[np.float64]
) -> tuple[NDArray[np.float64] | None, str]:
    import cvxpy as cp

    L, K = D.shape
    finite = np.isfinite(D)
    phi = cp.Variable((L, K), nonneg=True)
    psi = cp.Variable((L, K), nonneg=True)
    cons = [cp.sum(phi, axis=1) == zeta, cp.sum(psi, axis=0) == beta]
    obj: Any
    if a == 1.0:
        obj = cp.Minimize(
            cp.sum(cp.multiply(np.where(finite, D, 0.0), phi)) + cp.sum(cp.rel_entr(phi, psi))
        )
    else:
        with np.errstate(over="ignore"):
            logc = (a - 1.0) * np.where(finite, D, 0.0)
        if not np.all(np.isfinite(logc)):
            # (alpha - 1) D_lk beyond float range (alpha ~ 1e155): no scaling of the c_lk fits
            # a double; the exact polish of the (A.71) start alone gives the (valid) bound
            return None, "overflow"
        ref = float(np.min(logc[finite])) if a > 1.0 else float(np.max(logc[finite]))
        shifted = logc - ref  # >= 0 for a > 1, <= 0 for a < 1
        # Entries whose scaled coefficient exceeds _PRUNE (1e8) are held at phi = 0 in the solver (a
        # restriction: the bound stays valid); the exact polish below re-opens them.
        usable = finite & (shifted <= math.log(_PRUNE))
        if np.any(~usable):
            cons.append(cp.multiply(phi, (~usable).astype(float)) == 0)
        idx = np.flatnonzero(usable.ravel())
        coef = np.exp(shifted.ravel()[idx])
        t = cp.Variable(idx.size)
        phif = cp.reshape(phi, (L * K,), order="C")[idx]
        psif = cp.reshape(psi, (L * K,), order="C")[idx]
        if a > 1.0:
            cons.append(cp.PowCone3D(t, psif, phif, 1.0 / a))  # t >= phi^a psi^(1-a)
            obj = cp.Minimize(coef @ t)
        else:
            cons.append(cp.PowCone3D(phif, psif, t, a))  # t <= phi^a psi^(1-a)
            obj = cp.Maximize(coef @ t)
    prob: Any = cp.Problem(obj, cons)
    # cvxpy's "solution may be inaccurate" UserWarning is reported through ``status`` instead;
    # the returned bound is evaluated exactly at a feasible point either way.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            prob.solve(
                solver=cp.CLARABEL,
                tol_gap_abs=1e-10,
                tol_gap_rel=1e-10,
                tol_feas=1e-10,
                max_iter=400,
            )
        except cp.error.SolverError:  # pragma: no cover - solver-dependent
            try:
                prob.solve(solver=cp.SCS, eps=1e-9, max_iters=200000)
            except cp.error.SolverError:
                return None, "solver_error"
    if phi.value is None:
        return None, str(prob.status)
    return np.asarray(phi.value, dtype=np.float64), str(prob.status)


def variational_bound(
    target: GaussianMixture | Gaussian, behaviour: GaussianMixture | Gaussian, alpha: float
) -> VariationalBound:
    r"""Tightest bound of seed Lemma A.0.1 for mixture targets, as a convex program.

    For :math:`\Psi = \sum_l\zeta_l P_l`, :math:`\Phi = \sum_k\beta_k Q_k` and any
    :math:`\phi, \psi \ge 0` with :math:`\sum_k\phi_{lk} = \zeta_l`,
    :math:`\sum_l\psi_{lk} = \beta_k`,

    .. math::
        d_\alpha(\Psi\|\Phi)^{\alpha-1} \le \sum_{l,k} c_{lk}\,\phi_{lk}^\alpha\psi_{lk}^{1-\alpha},
        \qquad c_{lk} = d_\alpha(P_l\|Q_k)^{\alpha-1}\quad(\alpha > 1).

    We minimise the right side: :math:`t \ge \phi^\alpha\psi^{1-\alpha}` is the power cone
    :math:`t^{1/\alpha}\psi^{1-1/\alpha} \ge |\phi|` (cvxpy ``PowCone3D(t, psi, phi, 1/alpha)``).
    :math:`c_{lk} = \infty` forces :math:`\phi_{lk} = 0`; the :math:`c_{lk}` are scaled in log
    space by the smallest one (they can exceed 1e300).

    For :math:`\alpha \in (0, 1)` Jensen reverses and so does the power :math:`1/(\alpha-1)`:
    :math:`d_\alpha \le (\sum c\,\phi^\alpha\psi^{1-\alpha})^{1/(\alpha-1)}` and we *maximise*
    the concave sum (``PowCone3D(phi, psi, t, alpha)``). :math:`\alpha = 1` is the limit
    :math:`D \to \sum\phi_{lk}(\mathrm{KL}(P_l\|Q_k) + \log(\phi_{lk}/\psi_{lk}))`, the
    Hershey-Olsen (2007) variational KL upper bound, solved with ``rel_entr``.

    Parameters
    ----------
    target : GaussianMixture or Gaussian
        :math:`\Psi` (a Gaussian is a one-component mixture).
    behaviour : GaussianMixture or Gaussian
        :math:`\Phi`.
    alpha : float
        Order :math:`\alpha > 0`.

    Returns
    -------
    VariationalBound
        ``D`` is evaluated exactly at a feasible point, so it is a rigorous upper bound on
        :math:`D_\alpha(\Psi\|\Phi)`; the solver output is polished by exact
        block-coordinate steps (:func:`_polish`), which can only lower it.

    Notes
    -----
    Guarantee: ``D >= D_alpha(target || behaviour)``; for a one-component target it equals the
    harmonic-mean bound (5.3) and ``phi`` is (A.71),
    :math:`\phi_k = (\beta_k/d_k)/\sum_h(\beta_h/d_h)`. It is never above
    :func:`mixture_harmonic_bound`. Erratum (typographic, ``lemma-a.0.1-indices``): the
    seed's statement writes the constraints as :math:`\sum_k\phi_{ij} = \zeta_l`,
    :math:`\sum_l\psi_{ij} = \beta_k` and the proof sums over :math:`i \le n, j \le m`; the
    intended constraints are :math:`\sum_k\phi_{lk} = \zeta_l` and :math:`\sum_l\psi_{lk} =
    \beta_k`.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> v = variational_bound(p, phi, 2.0)
    >>> h = harmonic_mean_bound(p, phi, 2.0).D
    >>> ref = renyi_quadrature(p, phi, 2.0).D
    >>> round(v.D, 4), bool(ref - 1e-6 <= v.D <= h + 1e-6)
    (1.0, True)
    """
    psi_mix = _as_mixture(target, "target")
    phi_mix = _as_mixture(behaviour, "behaviour")
    _check_dims(psi_mix.dim, phi_mix, "target", "behaviour")
    a = check_alpha(alpha)
    L, K = psi_mix.n_components, phi_mix.n_components
    D = np.array(
        [[renyi_divergence(pl, qk, a) for qk in phi_mix.components] for pl in psi_mix.components],
        dtype=np.float64,
    )
    zeta, beta = psi_mix.weights, phi_mix.weights
    with np.errstate(divide="ignore"):
        log_zeta, log_beta = np.log(zeta), np.log(beta)
    # A target component with positive weight and no finite divergence: the family is trivial.
    usable_row = np.any(np.isfinite(D) & (beta[None, :] > 0), axis=1)
    if a > 1.0 and np.any((zeta > 0) & ~usable_row):
        return VariationalBound(
            D=math.inf,
            phi=np.zeros((L, K)),
            psi=np.outer(zeta, beta),
            status="infinite",
            alpha=a,
            solver_D=math.inf,
            iterations=0,
        )
    finite = np.isfinite(D) & (beta[None, :] > 0) & (zeta[:, None] > 0)
    # (A.71) row by row: phi_lk proportional to beta_k exp(-D_lk); a feasible start.
    start = np.where(finite, log_beta[None, :] - np.where(finite, D, 0.0), -np.inf)
    prod = np.exp(_log_normalise(start, log_zeta, axis=1))
    phi_val, status = _cvx_solve(D, a, zeta, beta)
    solver_D = math.nan
    solver_point = None
    if phi_val is None:
        ph = prod
    else:
        ph = np.where(finite, np.clip(phi_val, 0.0, None), 0.0)
        rows = ph.sum(axis=1, keepdims=True)
        # project onto the row constraints (a degenerate all-zero row falls back on (A.71))
        ph = np.where(rows > 0, ph / np.where(rows > 0, rows, 1.0) * zeta[:, None], prod)
        with np.errstate(divide="ignore"):
            lphi_s = np.log(ph)
        lpsi_s = _psi_given_phi(D, a, lphi_s, log_beta, zeta)
        solver_D = _bound_value(D, a, lphi_s, lpsi_s)
        solver_point = (lphi_s, lpsi_s)
        # A 1e-9 admixture of the (A.71) start keeps every usable entry positive, so that the
        # exact block-coordinate polish cannot be trapped on a face of the simplex.
        ph = (1.0 - 1e-9) * ph + 1e-9 * prod
    with np.errstate(divide="ignore"):
        log_phi0 = np.log(ph)
    log_phi, log_psi, sweeps = _polish(D, a, log_phi0, log_zeta, log_beta, zeta)
    value = _bound_value(D, a, log_phi, log_psi)
    if solver_point is not None and solver_D < value:  # keep the better feasible point
        log_phi, log_psi = solver_point
        value = solver_D
    return VariationalBound(
        D=float(max(value, 0.0)) if np.isfinite(value) else math.inf,
        phi=np.exp(log_phi),
        psi=np.exp(log_psi),
        status=status,
        alpha=a,
        solver_D=solver_D,
        iterations=sweeps,
        log_phi=log_phi,
        log_psi=log_psi,
    )


# ----------------------------------------------------------------------------- finiteness
def _whitened_forms(
    p: Gaussian, q: GaussianMixture, a: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    r"""In the coordinates :math:`x = \mu_P + L_P y`, :math:`h_k(y) = a_k + b_k^\top y - \frac12
    y^\top\tilde\Lambda_k y` with :math:`\tilde\Lambda_k = aI + (1-a)M_k`,
    :math:`M_k = (L_k^{-1}L_P)^\top(L_k^{-1}L_P)`. Returns (Lam (K,d,d), b (K,d), a_k (K,))."""
    d = p.dim
    lams, bs, consts = [], [], []
    lp0 = float(p.logpdf(p.mean))
    for wk, qk in zip(q.weights, q.components, strict=True):
        A = solve_triangular(qk.chol, p.chol, lower=True, check_finite=False)
        M = A.T @ A
        lams.append(a * np.eye(d) + (1.0 - a) * 0.5 * (M + M.T))
        r = solve_triangular(qk.chol, p.mean - qk.mean, lower=True, check_finite=False)
        bs.append(-(1.0 - a) * (A.T @ r))
        with np.errstate(divide="ignore"):
            lw = math.log(wk) if wk > 0 else -math.inf
        consts.append(a * lp0 + (1.0 - a) * (lw + float(qk.logpdf(p.mean))))
    return np.array(lams), np.array(bs), np.array(consts)


def _sphere_minimax(lams: NDArray[np.float64]) -> float:
    r""":math:`\min_{\|u\|=1}\max_k u^\top\Lambda_k u` (numerical; exact in d = 1).

    Starts: a dense direction set (a 4096-point half circle in d = 2, a 20000-point Fibonacci
    sphere in d = 3, 20000 directions from a fixed-seed generator beyond) plus every
    eigenvector of every :math:`\Lambda_k`, then Nelder-Mead refinement of the best 8 starts.
    The returned value is an upper estimate of the true minimum (it is attained at a point).
    """
    K, d, _ = lams.shape
    if d == 1:
        return float(np.max(lams[:, 0, 0]))
    if d == 2:
        th = np.linspace(0.0, math.pi, 4096, endpoint=False)
        dirs = np.stack([np.cos(th), np.sin(th)], axis=1)
    elif d == 3:
        n = 20000
        i = np.arange(n) + 0.5
        phi = np.arccos(1.0 - 2.0 * i / n)
        th = math.pi * (1.0 + 5.0**0.5) * i
        dirs = np.stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)], axis=1)
    else:
        g = np.random.default_rng(np.random.SeedSequence(20260613))
        dirs = g.standard_normal((20000, d))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    eig = [np.linalg.eigh(lk)[1].T for lk in lams]
    dirs = np.concatenate([dirs] + eig, axis=0)

    def g_of(u: NDArray[np.float64]) -> NDArray[np.float64]:
        u = np.atleast_2d(u)
        u = u / np.linalg.norm(u, axis=1, keepdims=True)
        g: NDArray[np.float64] = np.max(np.einsum("ni,kij,nj->kn", u, lams, u), axis=0)
        return g

    vals = g_of(dirs)
    best = float(np.min(vals))
    for j in np.argsort(vals)[:8]:
        res = optimize.minimize(
            lambda u: float(g_of(u)[0]) if np.linalg.norm(u) > 0 else math.inf,
            dirs[j],
            method="Nelder-Mead",
            options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 4000},
        )
        if np.isfinite(res.fun):
            best = min(best, float(res.fun))
    return best


def mixture_renyi_finite(p: Gaussian, mixture: GaussianMixture | Gaussian, alpha: float) -> bool:
    r"""Whether :math:`\int p^\alpha\Phi^{1-\alpha} < \infty`, i.e. :math:`D_\alpha(P\|\Phi) < \infty`.

    Decision procedure (proof in the module docstring):

    1. :math:`\alpha \le 1`: always finite.
    2. some :math:`D_\alpha(P\|Q_k) < \infty` (with :math:`\beta_k > 0`): finite (certified).
    3. d = 1: infinite (certified: the widest component has the largest
       :math:`\Lambda_k = \alpha/\sigma_P^2 - (\alpha-1)/\sigma_k^2 \le 0`).
    4. d >= 2: the sign of :math:`m^\star = \min_{\|u\|=1}\max_k u^\top\tilde\Lambda_k u`
       (whitened forms): finite iff :math:`m^\star > 10^{-9}\max_k\|\tilde\Lambda_k\|`. A
       witness :math:`u` with every :math:`u^\top\tilde\Lambda_k u < 0` certifies ``False``;
       ``True`` in this branch rests on the numerical minimax (:func:`_sphere_minimax`). The
       boundary :math:`m^\star = 0` (a null set of parameters) is reported infinite.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> mixture_renyi_finite(p, phi, 2.0)
    True
    >>> mixture_renyi_finite(Gaussian(0.0, 3.0), phi, 2.0)
    False
    """
    p = _check_target(p)
    q = _as_mixture(mixture, "mixture")
    _check_dims(p.dim, q, "p", "mixture")
    a = check_alpha(alpha)
    return _mixture_order_finite(p, q, a)


def _mixture_order_finite(p: Gaussian, q: GaussianMixture, a: float) -> bool:
    if a <= 1.0:
        return True
    pos = [qk for wk, qk in zip(q.weights, q.components, strict=True) if wk > 0]
    if any(renyi_finite(p, qk, a) for qk in pos):
        return True
    if p.dim == 1:
        return False
    sub = GaussianMixture(np.ones(len(pos)) / len(pos), pos)
    lams, _, _ = _whitened_forms(p, sub, a)
    m_star = _sphere_minimax(lams)
    scale = float(np.max(np.abs(lams)))
    return m_star > 1e-9 * scale


# ----------------------------------------------------------------------------- quadrature
class _Integrand:
    """Vectorised log-integrand :math:`\alpha\\log p + (1-\alpha)\\log\\Phi` (or KL integrand).

    In d = 1 a pure-Python scalar twin (``scalar``) avoids the per-call array overhead inside
    ``scipy.integrate.quad`` (0.03 s instead of 0.65 s for a 1-D integral, 3 components).
    """

    def __init__(self, p: Gaussian, q: GaussianMixture, a: float) -> None:
        self.p, self.q, self.a = p, q, a
        if p.dim == 1:
            self._pm, self._pv = float(p.mean[0]), float(p.variances[0])
            self._pc = -0.5 * math.log(2.0 * math.pi * self._pv)
            self._q = [
                (
                    float(c.mean[0]),
                    float(c.variances[0]),
                    math.log(w) - 0.5 * math.log(2.0 * math.pi * float(c.variances[0])),
                )
                for w, c in zip(q.weights, q.components, strict=True)
                if w > 0
            ]

    def logs(self, x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return np.asarray(self.p.logpdf(x), dtype=np.float64), np.asarray(
            self.q.logpdf(x), dtype=np.float64
        )

    def log_f(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        lp, lq = self.logs(x)
        return self.a * lp + (1.0 - self.a) * lq

    def kl_f(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        lp, lq = self.logs(x)
        return np.exp(lp) * (lp - lq)

    def scalar_logs(self, x: float) -> tuple[float, float]:
        lp = self._pc - 0.5 * (x - self._pm) ** 2 / self._pv
        terms = [c - 0.5 * (x - m) ** 2 / v for m, v, c in self._q]
        top = max(terms)
        return lp, top + math.log(math.fsum(math.exp(t - top) for t in terms))


def _envelopes(
    p: Gaussian, q: GaussianMixture, a: float
) -> list[tuple[NDArray[np.float64], NDArray[np.float64], float, float, int]]:
    r"""Gaussian envelopes :math:`e^{h_k}`, :math:`\Lambda_k \succ 0`: (mode, cov, max h_k, log mass, k).

    :math:`h_k = a\log p + (1-a)\log(\beta_k q_k)`; mode :math:`m_k = \Lambda_k^{-1}\eta_k`.
    """
    out = []
    d = p.dim
    eye = np.eye(d)
    Pp = cho_solve((p.chol, True), eye)
    for k, (wk, qk) in enumerate(zip(q.weights, q.components, strict=True)):
        if wk <= 0 or (a > 1.0 and not renyi_finite(p, qk, a)):
            continue
        Pk = cho_solve((qk.chol, True), eye)
        lam = a * Pp + (1.0 - a) * Pk
        lam = 0.5 * (lam + lam.T)
        eta = a * (Pp @ p.mean) + (1.0 - a) * (Pk @ qk.mean)
        try:
            cl = np.linalg.cholesky(lam)
        except np.linalg.LinAlgError:  # pragma: no cover - guarded by renyi_finite
            continue
        mode = cho_solve((cl, True), eta)
        cov = cho_solve((cl, True), eye)
        hmax = float(a * p.logpdf(mode) + (1.0 - a) * (math.log(wk) + qk.logpdf(mode)))
        logmass = hmax + 0.5 * d * _LOG_2PI - float(np.sum(np.log(np.diag(cl))))
        out.append((mode, 0.5 * (cov + cov.T), hmax, logmass, k))
    return out


def _box_and_points(
    p: Gaussian, q: GaussianMixture, a: float, f: _Integrand, T: float = 80.0
) -> tuple[NDArray[np.float64], NDArray[np.float64], list[NDArray[np.float64]], float, float]:
    """Integration box, per-axis breakpoints, the log-scale c and log truncation bound."""
    d = p.dim
    envs = _envelopes(p, q, a)
    centres = [p.mean] + [qk.mean for qk in q.components] + [e[0] for e in envs]
    scales = (
        [np.sqrt(p.variances)]
        + [np.sqrt(qk.variances) for qk in q.components]
        + [np.sqrt(np.diag(e[1])) for e in envs]
    )
    cand = np.array(centres)
    vals = f.log_f(cand)
    j = int(np.argmax(vals))
    res = optimize.minimize(
        lambda x: -float(f.log_f(x[None, :])[0]),
        cand[j],
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 2000},
    )
    c = float(max(vals[j], -res.fun))
    xstar = res.x if -res.fun >= vals[j] else cand[j]
    # Nelder-Mead from the best candidate can stop far below the maximum (alpha = 5, far
    # means: 8100 nats low, and the e^700 clip then lost 1850 nats; issue 10): gradient
    # ascent from every candidate as well, keep the best point.
    lf = _LogF(p, q, a)
    for x0 in cand:
        with np.errstate(over="ignore", invalid="ignore"):
            rb = optimize.minimize(
                lf.neg_value_grad,
                x0,
                jac=True,
                method="BFGS",
                options={"gtol": 1e-9, "maxiter": 300},
            )
        if np.all(np.isfinite(rb.x)) and math.isfinite(rb.fun) and -rb.fun > c:
            c, xstar = float(-rb.fun), rb.x
    log_tail = -math.inf
    if a > 1.0 and envs:
        lo = np.full(d, -np.inf)
        hi = np.full(d, np.inf)
        for mode, cov, hmax, logmass, _k in envs:
            s = max(hmax - c + T, 0.0)  # hmax >= c up to round-off (f <= e^{h_k})
            half = np.sqrt(2.0 * s * np.diag(cov))
            lo, hi = np.maximum(lo, mode - half), np.minimum(hi, mode + half)
            log_tail = np.logaddexp(log_tail, logmass + float(stats.chi2.logsf(2.0 * s, d)))
    elif a > 1.0:  # no single envelope: the ball bound from the sphere minimax
        lams, bs, consts = _whitened_forms(p, q, a)
        m = 0.5 * _sphere_minimax(lams)
        B = float(np.max(np.linalg.norm(bs, axis=1)))
        A = float(np.max(consts))
        R = (B + math.sqrt(B * B + 2.0 * m * max(A - c + T, 0.0))) / m
        half = R * np.sqrt(p.variances)
        lo, hi = p.mean - half, p.mean + half
        log_tail = c - T + math.log(1e6)  # heuristic allowance, documented in renyi_quadrature
    else:
        lo = np.full(d, np.inf)
        hi = np.full(d, -np.inf)
        for mode, cov, hmax, logmass, _k in envs:
            s = hmax - c + T + math.log(len(envs))
            if s <= 0:
                continue
            half = np.sqrt(2.0 * s * np.diag(cov))
            lo, hi = np.minimum(lo, mode - half), np.maximum(hi, mode + half)
            log_tail = np.logaddexp(log_tail, logmass + float(stats.chi2.logsf(2.0 * s, d)))
    pts = []
    for i in range(d):
        cs = [x[i] for x in centres] + [xstar[i]]
        ss = [s[i] for s in scales]
        cand_i = []
        for ci, si in zip(cs, ss + [min(ss)], strict=True):
            # +-10 sd as well: a cell from 6 sd to the next far centre hid the 1e-9 tail
            # of a narrow component from QUADPACK and the cubature alike (issue 10)
            cand_i.extend([ci + k * si for k in (-10.0, -6.0, -2.0, 0.0, 2.0, 6.0, 10.0)])
        arr = np.unique(np.array(cand_i))
        arr = arr[(arr > lo[i]) & (arr < hi[i])]
        if arr.size:
            keep = np.concatenate([[True], np.diff(arr) > 1e-9 * (hi[i] - lo[i])])
            arr = arr[keep]
        pts.append(arr)
    return lo, hi, pts, c, float(log_tail)


def _kl_box(
    p: Gaussian, q: GaussianMixture, widen: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.float64], list[NDArray[np.float64]]]:
    d = p.dim
    sp = np.sqrt(p.variances)
    lo, hi = p.mean - 14.0 * widen * sp, p.mean + 14.0 * widen * sp
    pts = []
    for i in range(d):
        cand_i = [p.mean[i] + k * sp[i] for k in (-6.0, -2.0, 0.0, 2.0, 6.0)]
        for qk in q.components:
            s = math.sqrt(qk.variances[i])
            cand_i.extend([qk.mean[i] + k * s for k in (-6.0, -2.0, 0.0, 2.0, 6.0)])
        arr = np.unique(np.array(cand_i))
        pts.append(arr[(arr > lo[i]) & (arr < hi[i])])
    return lo, hi, pts


def _integrate_box(
    fun: Any,
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
    pts: list[NDArray[np.float64]],
    scalar: Any = None,
    rtol: float = 1e-11,
) -> tuple[float, float]:
    """Integrate a vectorised ``fun`` ((n, d) -> (n,)) over a box split at breakpoints.

    In d = 1 ``scalar`` (float -> float) is integrated with ``scipy.integrate.quad``.
    """
    d = lo.shape[0]
    if d == 1:
        if scalar is None:  # pragma: no cover - all callers pass one

            def scalar(x: float) -> float:
                return float(fun(np.array([[x]]))[0])

        val, err, *_ = integrate.quad(
            scalar,
            float(lo[0]),
            float(hi[0]),
            points=list(pts[0]) or None,
            epsabs=0.0,
            epsrel=1e-12,
            limit=2000,
            full_output=1,
        )
        return float(val), float(err)
    edges = [np.concatenate([[lo[i]], pts[i], [hi[i]]]) for i in range(d)]
    mesh_lo = np.meshgrid(*[e[:-1] for e in edges], indexing="ij")
    mesh_hi = np.meshgrid(*[e[1:] for e in edges], indexing="ij")
    a_ = np.stack([m.ravel() for m in mesh_lo], axis=1)
    b_ = np.stack([m.ravel() for m in mesh_hi], axis=1)
    return _adaptive_tensor_gauss(fun, a_, b_, rtol=rtol)


def _tensor_rule(n: int, d: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    t, w = np.polynomial.legendre.leggauss(n)
    grids = np.meshgrid(*([t] * d), indexing="ij")
    T = np.stack([g.ravel() for g in grids], axis=1)
    W = np.prod(np.stack(np.meshgrid(*([w] * d), indexing="ij"), axis=0).reshape(d, -1), axis=0)
    return T, W


def _adaptive_tensor_gauss(
    fun: Any,
    a_: NDArray[np.float64],
    b_: NDArray[np.float64],
    rtol: float = 1e-11,
    max_points: int = 6_000_000,
) -> tuple[float, float]:
    r"""Vectorised adaptive cubature over the cells ``[a_i, b_i]`` (arrays (M, d)).

    Each cell gets an 8^d and a 16^d Gauss-Legendre tensor rule; their difference is the cell
    error. While the summed error exceeds ``rtol * |total|`` the worst cells (those above the
    mean error share) are split in 2^d and re-evaluated, all cells of a round in one
    vectorised call of ``fun``. Returns (integral, summed error estimate).
    """
    d = a_.shape[1]
    T8, W8 = _tensor_rule(8, d)
    T16, W16 = _tensor_rule(16, d)
    done_val = 0.0
    done_err = 0.0
    used = 0
    while True:
        half = 0.5 * (b_ - a_)
        mid = 0.5 * (b_ + a_)
        vol = np.prod(half, axis=1)
        x8 = mid[:, None, :] + half[:, None, :] * T8[None, :, :]
        x16 = mid[:, None, :] + half[:, None, :] * T16[None, :, :]
        M = a_.shape[0]
        f8 = fun(x8.reshape(-1, d)).reshape(M, -1)
        f16 = fun(x16.reshape(-1, d)).reshape(M, -1)
        used += M * (T8.shape[0] + T16.shape[0])
        i8 = vol * (f8 @ W8)
        i16 = vol * (f16 @ W16)
        err = np.abs(i16 - i8)
        total = done_val + float(np.sum(i16))
        tol = rtol * abs(total)
        if done_err + float(np.sum(err)) <= tol or used >= max_points:
            return total, done_err + float(np.sum(err))
        share = tol / max(M, 1)
        split = err > min(share, float(np.mean(err)))
        done_val += float(np.sum(i16[~split]))
        done_err += float(np.sum(err[~split]))
        a_s, b_s, m_s = a_[split], b_[split], mid[split]
        new_a, new_b = [], []
        for corner in np.ndindex(*([2] * d)):
            c = np.array(corner, dtype=bool)
            new_a.append(np.where(c, m_s, a_s))
            new_b.append(np.where(c, b_s, m_s))
        a_ = np.concatenate(new_a, axis=0)
        b_ = np.concatenate(new_b, axis=0)


def _gauss_hermite(
    fun_log: Any, mean: NDArray[np.float64], cov: NDArray[np.float64], n: int
) -> float:
    r"""log of :math:`\int e^{\mathrm{fun\_log}(x)}dx` on an n^d Gauss-Hermite grid around N(mean, cov)."""
    d = mean.shape[0]
    t, w = special.roots_hermite(n)
    L = np.linalg.cholesky(cov)
    grids = np.meshgrid(*([t] * d), indexing="ij")
    T = np.stack([g.ravel() for g in grids], axis=1)
    W = np.sum(
        np.stack(np.meshgrid(*([np.log(w)] * d), indexing="ij"), axis=0).reshape(d, -1), axis=0
    )
    x = mean + math.sqrt(2.0) * T @ L.T
    log_jac = 0.5 * d * math.log(2.0) + float(np.sum(np.log(np.diag(L))))
    vals = W + np.sum(T * T, axis=1) + fun_log(x) + log_jac
    return float(special.logsumexp(vals))


def renyi_quadrature(
    p: Gaussian, mixture: GaussianMixture | Gaussian, alpha: float
) -> QuadratureResult:
    r"""Reference value of :math:`D_\alpha(P\|\Phi)` by numerical integration, with an error.

    .. math::
        D_\alpha(P\|\Phi) = \frac{1}{\alpha-1}\log\int p^\alpha\Phi^{1-\alpha}\,dx,\qquad
        \mathrm{KL}(P\|\Phi) = \int p\,(\log p - \log\Phi)\,dx .

    The integrand is evaluated as :math:`\exp(\alpha\log p + (1-\alpha)\log\Phi - c)` with
    :math:`c` its maximum (found from the candidate modes by Nelder-Mead), so nothing overflows
    for extreme scales.

    * Divergence (:math:`\alpha > 1`) is decided analytically by :func:`mixture_renyi_finite`
      and returns ``D = inf`` without integrating (module docstring: the integrand is between
      :math:`K^{1-\alpha}\min_k e^{h_k}` and :math:`\min_k e^{h_k}`).
    * Range: for :math:`\alpha>1`, :math:`p^\alpha\Phi^{1-\alpha} \le e^{h_k}` for every k with
      :math:`\Lambda_k \succ 0`; outside the box around the ellipsoid
      :math:`\{h_k \ge c - 80\}` the integrand is below :math:`e^{c-80}` and the neglected mass
      is bounded by the Gaussian tail :math:`e^{\max h_k}|2\pi\Lambda_k^{-1}|^{1/2}
      P(\chi^2_d > 2 s_k)`, added to ``error``. For :math:`\alpha<1`,
      :math:`\Phi^{1-\alpha} \le \sum_k(\beta_k q_k)^{1-\alpha}` and the box is the union of
      the component boxes. For KL the box is :math:`\mu_P \pm 14\sigma_P` per axis (neglected
      :math:`P`-mass below :math:`10^{-43}`). When no single :math:`\Lambda_k` is positive
      definite but the integral is finite (d >= 2 only), a ball from the sphere minimax is
      used and the truncation allowance is heuristic.
    * Breakpoints: every coordinate of the means of P, the :math:`Q_k`, the envelope modes and
      the maximiser, at offsets :math:`0, \pm2, \pm6` standard deviations, so that narrow
      components (sigma 1e-3 next to sigma 1) are never stepped over.
    * d = 1: ``scipy.integrate.quad`` (QUADPACK qagp, rel. tol 1e-12). d = 2:
      a vectorised adaptive tensor Gauss-Legendre cubature (8^2 against 16^2 nodes per cell,
      worst cells split in four) started on the breakpoint grid; every round is one vectorised
      call (0.2-0.7 s on the 2-D test cases, against 6-18 s for one
      ``scipy.integrate.cubature`` call per cell at the same tolerance).
    * d = 3: partition-of-unity Gauss-Hermite (:func:`_gh_partitioned`): :math:`f =
      \sum_k f\,g_k/\sum_j g_j` over the integrable envelopes, each piece on the 56^3 grid of
      its own envelope. ``error`` is the largest change against a 40^3 grid and against a
      56^3 grid 1.5x wider. Measured against the adaptive cubature in 3-D (16^3 nodes per
      cell, rel. err. < 1e-9): overlapping components (``test_gauss_hermite_3d_*`` case,
      alpha = 0.5 and 2) agree to 3e-12 nats; two components of variance 0.6 at
      :math:`\pm 3 e_1` with :math:`P = \mathcal N(0, I)`: alpha = 0.5 off by 7e-5 nats
      (``error`` 1.8e-4, honest), alpha = 2 off by 0.44 nats (``error`` 5.1: flagged). Known
      blind spot: at alpha > 1 a very narrow component with :math:`D_\alpha(P\|Q_k) = \infty`
      (variance 1e-4 I inside :math:`P = \mathcal N(0, I)`) carves a dip of relative size
      ~2e-5 that no grid sees, and ``error`` (1e-15) does not show it. Use
      :func:`renyi_monte_carlo` as a cross-check in d = 3.

    Parameters
    ----------
    p : Gaussian
        Target, dimension d <= 3.
    mixture : GaussianMixture or Gaussian
        Behaviour :math:`\Phi`.
    alpha : float
        Order > 0 (1 is KL).

    Returns
    -------
    QuadratureResult
        ``D`` and ``error`` (absolute, nats); ``error`` is first order in the relative
        integration error.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> r = renyi_quadrature(p, phi, 2.0)
    >>> round(r.D, 8), r.method
    (0.20060193, 'quad')
    >>> r.D <= harmonic_mean_bound(p, phi, 2.0).D
    True
    """
    p = _check_target(p)
    q = _as_mixture(mixture, "mixture")
    _check_dims(p.dim, q, "p", "mixture")
    a = check_alpha(alpha)
    d = p.dim
    if d > 3:
        raise ValueError(
            f"renyi_quadrature supports d <= 3, got d = {d}; use renyi_monte_carlo or the bounds"
        )
    if not _mixture_order_finite(p, q, a):
        return QuadratureResult(
            D=math.inf, error=0.0, method="analytic", alpha=a, log_integral=math.inf
        )
    # Relative rounding of the mapped parameters (and so of log p, log Phi) grows with the
    # conditioning of the maps, ~eps (cond(L_P) + max_k cond(L_k)), cond(L) = sqrt(cond Sigma).
    # The Laplace map acts on the whitened, well-conditioned parameters (no extra factor).
    kappa = _chol_cond(p) + max(_chol_cond(c) for c in q.components)
    p0, q0 = p, q
    p, q = _whiten(p, q)
    if d <= 2:
        # Near alpha = 1 the direct log(I)/(alpha - 1) cancels: it is used only where
        # |log I| >= 1 (then its relative error is that of log I); otherwise the cumulant
        # form of _quad_near_one, whose P-box is right exactly when t * w is small.
        near = a == 1.0
        if not near:
            pw, qw, k_lap = _whiten_integrand(p, q, a)
            first = _quad_log_integral(pw, qw, a, kappa=kappa + k_lap)
            near = abs(a - 1.0) <= _QUAD_NEAR_ONE and abs(first[0]) < 1.0
            near = near and math.isfinite(_near_one_widen(p, q, a))
        if near:
            runs = [_quad_near_one(p, q, a, kappa=kappa)]
            if d == 2:
                runs.append(_quad_near_one(*_rotate(p, q, 0.6), a, 1e-9, kappa=kappa))
            else:
                runs.append(runs[0])
        else:
            runs = [first]
            if d == 2:  # the same integral on a grid rotated by 0.6 rad: an independent check
                runs.append(_quad_log_integral(*_rotate(pw, qw, 0.6), a, 1e-9, kappa + k_lap))
            else:  # P-whitened instead of integrand-whitened coordinates
                runs.append(_quad_log_integral(p, q, a, kappa=kappa))
        # The divergence is finite here (decided analytically above): a run that came back
        # non-finite failed, and the other alone is uncertified (error inf, converged False);
        # never D = inf or a NaN error for a finite divergence (issue 10).
        good = [r for r in runs if math.isfinite(r[0])]
        if not good:
            raise ValueError(
                f"renyi_quadrature: both integrations failed (alpha = {a:g}, d = {d}) although "
                "the divergence is finite; use renyi_monte_carlo or the bounds"
            )
        if len(good) < len(runs):
            runs = [(good[0][0], math.inf), good[0]]
        (v1, e1), (v2, e2) = runs
        err = float(max(e1, abs(v1 - v2)))
        if not err >= 0.0:  # NaN
            err = math.inf
        mapped = [(p, q)] if near else [(p, q), (pw, qw)]
        param_err = _mapping_rounding(p0, q0, mapped, a)
        method = "quad" if d == 1 else "cubature"
        if near:
            D, log_I = v1, (a - 1.0) * v1
        else:
            log_I = v1
            D = log_I / (a - 1.0)
            err = err / abs(a - 1.0)
        err = err + param_err
        return QuadratureResult(
            D=max(D, 0.0),
            error=err,
            method=method,
            alpha=a,
            log_integral=log_I,
            converged=bool(err <= _QUAD_TOL * max(1.0, abs(D))),
        )
    f = _Integrand(p, q, a)
    if abs(a - 1.0) <= _QUAD_NEAR_ONE:
        # KL: E_P[log p - log Phi] on P's own Gauss-Hermite grid; near alpha = 1,
        # log1p(t E_P[expm1(t w) / t]) / t (see _quad_near_one).
        t = a - 1.0
        vals = []
        for n in (40, 56):
            tt, ww = special.roots_hermite(n)
            grids = np.meshgrid(*([tt] * d), indexing="ij")
            T = np.stack([g.ravel() for g in grids], axis=1)
            W = np.prod(
                np.stack(np.meshgrid(*([ww] * d), indexing="ij"), axis=0).reshape(d, -1), axis=0
            )
            x = p.mean + math.sqrt(2.0) * T @ p.chol.T
            lp, lq = f.logs(x)
            w = lp - lq
            J = float(np.sum(W * (w if t == 0.0 else np.expm1(t * w) / t)) / math.pi ** (d / 2))
            vals.append(J if t == 0.0 else math.log1p(t * J) / t)
        err = abs(vals[1] - vals[0])
        return QuadratureResult(
            D=max(vals[1], 0.0),
            error=err,
            method="gauss-hermite",
            alpha=a,
            converged=bool(err <= _QUAD_TOL * max(1.0, abs(vals[1]))),
        )
    envs = _envelopes(p, q, a)
    if not envs:  # finite, but no single envelope (d >= 2 exotic case): one wide grid
        sc = 2.25 * p.cov
        l1 = _gauss_hermite(f.log_f, p.mean, sc, 40)
        l2 = _gauss_hermite(f.log_f, p.mean, sc, 56)
        l3 = _gauss_hermite(f.log_f, p.mean, 4.0 * p.cov, 56)
    else:
        l1 = _gh_partitioned(p, q, a, envs, 40)
        l2 = _gh_partitioned(p, q, a, envs, 56)
        l3 = _gh_partitioned(p, q, a, envs, 56, scale=1.5)
    if not math.isfinite(l2):  # finite divergence (decided above): never D = inf (issue 10)
        raise ValueError(
            f"renyi_quadrature: the Gauss-Hermite integration failed (alpha = {a:g}, d = 3) "
            "although the divergence is finite; use renyi_monte_carlo or the bounds"
        )
    D = l2 / (a - 1.0)
    gaps = [l2 - l1, l2 - l3]
    rel = max(abs(math.expm1(min(g, 700.0))) if g == g else math.inf for g in gaps)
    err = rel / abs(a - 1.0)
    return QuadratureResult(
        D=max(D, 0.0),
        error=err,
        method="gauss-hermite",
        alpha=a,
        log_integral=l2,
        converged=bool(err <= _QUAD_TOL * max(1.0, abs(D))),
    )


def _around(centre: NDArray[np.float64], sd: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """``centre`` and ``centre +- 10 sd_i e_i``: where the integrand's mass lies."""
    pts = [centre]
    for i in range(centre.shape[0]):
        for s in (-10.0, 10.0):
            x = centre.copy()
            x[i] += s * sd[i]
            pts.append(x)
    return pts


def _near_one_widen(p: Gaussian, q: GaussianMixture, a: float) -> float:
    r"""Box widening for :func:`_quad_near_one` in P-whitened coordinates (``inf``: unusable).

    :math:`p e^{tw} = p^{1+t}\Phi^{-t}` decays like the slowest envelope: for :math:`t < 0`
    at least like :math:`p^{1+t}` (factor :math:`(1+t)^{-1/2}`), for :math:`t > 0` like the
    best :math:`\exp(-x^\top\Lambda_k x/2)`, :math:`\Lambda_k = (1+t)I - t\Sigma_k^{-1}`
    (factor :math:`\lambda_{\min}(\Lambda_k)^{-1/2}`).
    """
    t = a - 1.0
    if t <= 0.0:
        return 1.0 / math.sqrt(1.0 + t)
    best = 0.0
    eye = np.eye(p.dim)
    for c in q.components:
        Pk = cho_solve((c.chol, True), eye)
        lam = float(np.linalg.eigvalsh((1.0 + t) * eye - t * 0.5 * (Pk + Pk.T)).min())
        best = max(best, lam)
    return 1.0 / math.sqrt(best) if best > 1e-6 else math.inf


def _mapping_rounding(
    p0: Gaussian, q0: GaussianMixture, mapped: list[tuple[Gaussian, GaussianMixture]], a: float
) -> float:
    r"""Rounding caused by mapping the parameters to new coordinates, measured (nats).

    The divergence is invariant under the maps, but the mapped means and covariances carry
    rounding that an ill-conditioned covariance amplifies (up to :math:`\epsilon\,
    \mathrm{cond}(\Sigma)` relative). Each component's closed-form
    :math:`D_\alpha(P\|Q_k)` is evaluated in the original and in every mapped coordinate
    system, and with the coordinates reversed (a new Cholesky factorisation of every
    covariance: the factor of an ill-conditioned matrix is itself off by ~eps cond); twice
    the largest disagreement is added to ``error`` (an empirical estimate, not a proof).
    Measured: D = 499533.15 (KL, cond(Sigma) = 5e5 and 2.5e6) is off by 2.6e-5 in every
    double-precision evaluation, the closed form included; the a-priori allowance gave 4e-7.
    """
    worst = 0.0
    rev = slice(None, None, -1)

    def flipped(g: Gaussian) -> Gaussian:  # same law, coordinates reversed: new Cholesky
        return Gaussian(g.mean[rev], g.variances[rev] if g.is_diagonal else g.cov[rev, rev])

    pf = flipped(p0) if p0.dim > 1 else None
    for k, c0 in enumerate(q0.components):
        if q0.weights[k] <= 0 or not renyi_finite(p0, c0, a):
            continue
        ref = renyi_divergence(p0, c0, a)
        others = [(pm, qm.components[k]) for pm, qm in mapped]
        if pf is not None:
            others.append((pf, flipped(c0)))
        for pm, cm in others:
            worst = max(worst, abs(renyi_divergence(pm, cm, a) - ref))
    return 2.0 * worst


def _chol_cond(g: Gaussian) -> float:
    """Condition number of the Cholesky factor (sqrt of that of the covariance)."""
    dg = np.abs(np.diag(g.chol))
    if g.is_diagonal or g.dim == 1:
        return float(np.max(dg) / np.min(dg))
    return float(np.linalg.cond(g.chol))


def _rounding_allowance(
    f: _Integrand, pts: list[NDArray[np.float64]], what: str, kappa: float = 1.0
) -> float:
    r"""Absolute rounding error (nats) of the log-integrand near its mass, or a ValueError.

    :math:`\log f = a\log p + (1-a)\log\Phi` is a difference of quadratics; evaluated in
    double precision it carries an absolute error of about
    :math:`4\epsilon(|a\log p| + |(1-a)\log\Phi|)`. Pointwise errors of at most
    :math:`\delta` nats move :math:`\log\int f` by at most :math:`\delta`, so this is added
    to the error. Beyond 0.01 nats the integrand is noise (e.g. means 1e150 apart at unit
    scale: :math:`\log f \approx -10^{299}`) and the quadrature refuses.
    """
    x = np.array(pts)
    lp, lq = f.logs(x)
    with np.errstate(over="ignore", invalid="ignore"):
        terms = np.abs(f.a * lp) + np.abs((1.0 - f.a) * lq)
    top = float(np.max(np.where(np.isfinite(terms), terms, np.inf)))
    delta = 4.0 * np.finfo(float).eps * top * (1.0 + kappa)
    if not delta <= 1e-2:
        raise ValueError(
            f"renyi_quadrature: the log-integrand is about {-top:.3g} nats near its mass, so "
            f"double-precision rounding alone moves it by ~{delta:.2g} nats and no quadrature "
            f"is meaningful ({what}); the means of p and mixture are too far apart for their "
            "scales. Use renyi_divergence (one Gaussian component) or harmonic_mean_bound"
        )
    return delta


def _quad_log_integral(
    p: Gaussian, q: GaussianMixture, a: float, rtol: float = 1e-11, kappa: float = 1.0
) -> tuple[float, float]:
    """``(log I, absolute error on log I)`` for d <= 2, a != 1 (box, breakpoints, tails)."""
    d = p.dim
    f = _Integrand(p, q, a)
    envs = _envelopes(p, q, a)
    if envs:
        mode, cov = max(envs, key=lambda e: e[3])[:2]
        centre, sd = mode, np.sqrt(np.diag(cov))
    else:
        centre, sd = p.mean, np.sqrt(p.variances)
    delta = _rounding_allowance(f, _around(centre, sd), f"alpha = {a:g}", kappa)
    lo, hi, pts, c, log_tail = _box_and_points(p, q, a, f)

    # The e^700 cap keeps an underestimated maximum c from overflowing, but a capped value is
    # wrong: the largest exponent seen is recorded, c is raised to it and the integral redone;
    # still capped after that, the result is uncertified (error inf; issue 10).
    top = [-math.inf]

    def scaled(x: NDArray[np.float64]) -> NDArray[np.float64]:
        e = f.log_f(x) - c
        top[0] = max(top[0], float(np.max(e, initial=-math.inf)))
        return np.exp(np.minimum(e, 700.0))

    def scaled_scalar(x: float) -> float:
        lp, lq = f.scalar_logs(x)
        e = a * lp + (1.0 - a) * lq - c
        top[0] = max(top[0], e)
        return math.exp(min(e, 700.0))

    for _ in range(3):
        top[0] = -math.inf
        val, err = _integrate_box(scaled, lo, hi, pts, scaled_scalar if d == 1 else None, rtol)
        if not top[0] > 700.0:
            break
        c += top[0]
    if not (math.isfinite(val) and math.isfinite(err)) or top[0] > 700.0:
        return (c + math.log(val) if val > 0 and math.isfinite(val) else math.nan), math.inf
    if not val > 0:
        raise ValueError(
            "renyi_quadrature: the integrand vanished on the whole integration box "
            f"(p = {p!r:.120}, alpha = {a:g}); the distributions are too far apart for a "
            "double-precision quadrature; use renyi_divergence or harmonic_mean_bound"
        )
    log_I = c + math.log(val)
    rel = err / val + math.exp(min(log_tail - log_I, 0.0))
    return log_I, rel + delta


def _quad_near_one(
    p: Gaussian, q: GaussianMixture, a: float, rtol: float = 1e-11, kappa: float = 1.0
) -> tuple[float, float]:
    r"""``(D, absolute error)`` for :math:`|\alpha - 1| \le` ``_QUAD_NEAR_ONE`` (KL included).

    With :math:`t = \alpha - 1` and :math:`w = \log p - \log\Phi`,
    :math:`D_\alpha = \mathrm{log1p}(tJ)/t`, :math:`J = \int p\,\mathrm{expm1}(tw)/t`, whose
    integrand tends to the KL integrand :math:`p\,w` as :math:`t \to 0`: no
    :math:`\log I/t` cancellation (which turns a relative error 1e-11 on :math:`I` into 1e4
    nats at :math:`t = 10^{-15}`). Box :math:`\mu_P \pm 14\sigma_P` (P-whitened), as for KL.
    """
    d = p.dim
    t = a - 1.0
    f = _Integrand(p, q, a)
    lo, hi, pts = _kl_box(p, q, _near_one_widen(p, q, a))
    delta = _rounding_allowance(f, _around(p.mean, np.sqrt(p.variances)), f"alpha = {a:g}", kappa)

    def kern(w: Any) -> Any:
        return w if t == 0.0 else np.expm1(t * w) / t

    def vec(x: NDArray[np.float64]) -> NDArray[np.float64]:
        lp, lq = f.logs(x)
        return np.asarray(np.exp(lp) * kern(lp - lq), dtype=np.float64)

    def scal(x: float) -> float:
        lp, lq = f.scalar_logs(x)
        w = lp - lq
        return math.exp(lp) * (w if t == 0.0 else math.expm1(t * w) / t)

    J, err = _integrate_box(vec, lo, hi, pts, scal if d == 1 else None, rtol)
    if t == 0.0:
        return J, err + delta
    x = t * J
    if not x > -1.0:  # pragma: no cover - J > -1/t for an integral of p e^{tw}
        raise ValueError("renyi_quadrature: integration failed near alpha = 1")
    return math.log1p(x) / t, (err + delta) / (1.0 + x)


def _whiten_integrand(
    p: Gaussian, q: GaussianMixture, a: float
) -> tuple[Gaussian, GaussianMixture, float]:
    r"""Second change of coordinates, to the Laplace approximation of the integrand.

    At the local maximum of :math:`\log f = a\log p + (1-a)\log\Phi` with the largest
    Laplace mass, :math:`-\nabla^2\log f = H`; mapping by :math:`x \mapsto C^\top(x - x^*)`,
    :math:`CC^\top = H`, turns that mode into :math:`\mathcal N(0, I)` (exactly the integrand
    for one component), so that the tensor grids of :func:`_integrate_box` are aligned with it
    however P and the components are conditioned. Keeps the coordinates when no strict mode
    is found. Also returns the condition number of the map (for the rounding allowance).
    """
    starts = [p.mean] + [c.mean for c in q.components]
    try:
        modes = _laplace_modes(p, q, a, starts)
    except (ValueError, np.linalg.LinAlgError):  # pragma: no cover - defensive
        return p, q, 1.0
    if not modes:
        return p, q, 1.0
    mode, cov, _ = max(modes, key=lambda m: m[2])
    try:
        L = np.linalg.cholesky(cov).astype(np.float64, copy=False)
    except np.linalg.LinAlgError:  # pragma: no cover - modes have a PD covariance
        return p, q, 1.0
    return (*_whiten(p, q, mode, L), 0.0)


def _gh_partitioned(
    p: Gaussian,
    q: GaussianMixture,
    a: float,
    envs: list[tuple[NDArray[np.float64], NDArray[np.float64], float, float, int]],
    n: int,
    scale: float = 1.0,
) -> float:
    r"""Partition-of-unity Gauss-Hermite: :math:`\log\int f`, :math:`f = p^a\Phi^{1-a}`.

    With the integrable envelopes :math:`g_k = e^{h_k}` (:math:`\Lambda_k \succ 0`) and
    :math:`r_k = g_k/\sum_j g_j`, :math:`f = \sum_k f r_k` and each piece satisfies
    :math:`f r_k \le g_k` (for :math:`a > 1`, :math:`f \le \min_j g_j`; for :math:`a < 1`,
    :math:`f \le \sum_j g_j`), so :math:`f r_k / g_k` is bounded and smooth and the n^d
    Gauss-Hermite rule of the Gaussian :math:`g_k` integrates it accurately even when the
    components are far apart.
    """
    d = p.dim
    t, w = special.roots_hermite(n)
    grids = np.meshgrid(*([t] * d), indexing="ij")
    T = np.stack([g.ravel() for g in grids], axis=1)
    logW = np.sum(
        np.stack(np.meshgrid(*([np.log(w)] * d), indexing="ij"), axis=0).reshape(d, -1), axis=0
    )
    base = logW + np.sum(T * T, axis=1)
    idx = [e[4] for e in envs]
    log_b = np.log(q.weights[idx])
    pieces = []
    for mode, cov, _hmax, _logmass, k in envs:
        L = np.linalg.cholesky(scale * cov)
        x = mode + math.sqrt(2.0) * T @ L.T
        lp = np.asarray(p.logpdf(x), dtype=np.float64)
        lqk = q.component_logpdf(x)  # (K, N)
        lphi = special.logsumexp(
            lqk
            + np.log(np.where(q.weights > 0, q.weights, 1.0))[:, None]
            + np.where(q.weights > 0, 0.0, -np.inf)[:, None],
            axis=0,
        )
        h = a * lp[None, :] + (1.0 - a) * (log_b[:, None] + lqk[idx])
        log_r = h[idx.index(k)] - special.logsumexp(h, axis=0)
        log_f = a * lp + (1.0 - a) * lphi
        log_jac = 0.5 * d * math.log(2.0) + float(np.sum(np.log(np.diag(L))))
        pieces.append(float(special.logsumexp(base + log_f + log_r)) + log_jac)
    return float(special.logsumexp(pieces))


# ----------------------------------------------------------------------------- Monte Carlo
class _LogF:
    r"""Value, gradient and Hessian of :math:`\log f = a\log p + (1-a)\log\Phi` at x (d,).

    :math:`\nabla^2\log\Phi = \sum_k r_k(g_kg_k^\top - P_k) - \bar g\bar g^\top`, with
    responsibilities :math:`r_k`, :math:`g_k = -P_k(x-\mu_k)`, :math:`\bar g = \sum_k r_kg_k`.
    Precision matrices are formed once by Cholesky solves (small d only).
    """

    def __init__(self, p: Gaussian, q: GaussianMixture, a: float) -> None:
        d = p.dim
        eye = np.eye(d)
        self.a = a
        self.mp = p.mean
        self.Pp = cho_solve((p.chol, True), eye)
        self.cp = -0.5 * p.logdet - 0.5 * d * _LOG_2PI
        keep = q.weights > 0
        self.mus = np.array([c.mean for c in q.components])[keep]
        self.Ps = np.array([cho_solve((c.chol, True), eye) for c in q.components])[keep]
        self.cs = np.array(
            [
                math.log(w) - 0.5 * c.logdet - 0.5 * d * _LOG_2PI
                for w, c in zip(q.weights, q.components, strict=True)
                if w > 0
            ]
        )

    def value_grad(self, x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        v, g, _ = self.all(x, hess=False)
        return v, g

    def neg_value_grad(self, x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        """``-log f`` and its gradient (the objective of the maximisers below)."""
        v, g = self.value_grad(x)
        return -v, -g

    def all(
        self, x: NDArray[np.float64], hess: bool = True
    ) -> tuple[float, NDArray[np.float64], NDArray[np.float64] | None]:
        a = self.a
        dp = x - self.mp
        gp = -self.Pp @ dp
        lp = self.cp + 0.5 * float(dp @ gp)
        diff = x[None, :] - self.mus
        gs = -np.einsum("kij,kj->ki", self.Ps, diff)
        lr = self.cs + 0.5 * np.einsum("ki,ki->k", diff, gs)
        top = float(np.max(lr))
        e = np.exp(lr - top)
        lphi = top + math.log(float(np.sum(e)))
        r = e / np.sum(e)
        gbar = r @ gs
        val = a * lp + (1.0 - a) * lphi
        grad = a * gp + (1.0 - a) * gbar
        if not hess:
            return val, grad, None
        H_phi = (
            np.einsum("k,ki,kj->ij", r, gs, gs)
            - np.einsum("k,kij->ij", r, self.Ps)
            - np.outer(gbar, gbar)
        )
        return val, grad, -a * self.Pp + (1.0 - a) * H_phi


def _laplace_modes(
    p: Gaussian, q: GaussianMixture, a: float, starts: list[NDArray[np.float64]]
) -> list[tuple[NDArray[np.float64], NDArray[np.float64], float]]:
    """Distinct local maxima of log f from ``starts``: (mode, Laplace covariance, log mass)."""
    modes: list[tuple[NDArray[np.float64], NDArray[np.float64], float]] = []
    d = p.dim
    lf = _LogF(p, q, a)
    for x0 in starts:
        # at absurd orders (alpha = 1e160) log f overflows along the BFGS line search: such a
        # start gives no mode (no RuntimeWarning; the caller then refuses clearly; issue 10)
        with np.errstate(over="ignore", invalid="ignore"):
            res = optimize.minimize(
                lf.neg_value_grad, x0, jac=True, method="BFGS", options={"gtol": 1e-9, "maxiter": 300}
            )
            x = res.x
            val, _, H = lf.all(x)
        assert H is not None
        if not (np.all(np.isfinite(x)) and math.isfinite(val) and np.all(np.isfinite(H))):
            continue
        try:
            L = np.linalg.cholesky(-0.5 * (H + H.T))
        except np.linalg.LinAlgError:
            continue  # not a strict local maximum
        cov = cho_solve((L, True), np.eye(d))
        if any(np.linalg.norm(L.T @ (x - m[0])) < 1e-3 for m in modes):
            continue
        logmass = val + 0.5 * d * _LOG_2PI - float(np.sum(np.log(np.diag(L))))
        modes.append((x, 0.5 * (cov + cov.T), logmass))
    return modes


def _proposal(p: Gaussian, q: GaussianMixture, a: float) -> GaussianMixture | None:
    r"""Importance density E/M for :math:`f = p^a\Phi^{1-a}` (``None``: no envelope).

    Half of the mass on the Laplace approximations at the local modes of f (covariances
    inflated 1.5^2, weights by Laplace mass), half on the envelope mixture (weights by envelope
    mass). The envelope half bounds the weights (:func:`renyi_monte_carlo`); the modal half
    puts the samples where f has its mass.
    """
    envs = _envelopes(p, q, a)
    if not envs:
        return None
    starts = [p.mean] + [c.mean for c in q.components] + [e[0] for e in envs]
    modes = _laplace_modes(p, q, a, starts)
    le = np.array([e[3] for e in envs])
    we = np.exp(le - le.max())
    we = 0.5 * we / we.sum() if modes else we / we.sum()
    comps = [Gaussian(e[0], e[1]) for e in envs]
    weights = list(we)
    if modes:
        lm = np.array([m[2] for m in modes])
        wm = np.exp(lm - lm.max())
        weights += list(0.5 * wm / wm.sum())
        comps += [Gaussian(m[0], 2.25 * m[1]) for m in modes]
    w = np.array(weights)
    return GaussianMixture(w / w.sum(), comps)


def _adapt(
    p: Gaussian,
    q: GaussianMixture,
    a: float,
    G: GaussianMixture,
    rng: np.random.Generator,
    n0: int,
) -> GaussianMixture:
    r"""One round of moment matching: add :math:`\mathcal N(\hat m, 1.5^2\hat S)` fitted to a
    weighted pilot sample of size ``n0`` from G (pilot discarded), with a third of the mass.

    The envelope components of G keep a positive share, so the weights stay bounded.
    """
    z = G.sample(n0, rng)
    s = a * np.asarray(p.logpdf(z)) + (1.0 - a) * np.asarray(q.logpdf(z)) - np.asarray(G.logpdf(z))
    w = np.exp(s - special.logsumexp(s))
    m = w @ z
    S = (z - m).T @ ((z - m) * w[:, None])
    S = 0.5 * (S + S.T)
    ess = 1.0 / float(np.sum(w * w))
    try:
        np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        return G
    if ess < 2.0 * p.dim + 2.0:
        return G
    return GaussianMixture(
        np.concatenate([G.weights * (2.0 / 3.0), [1.0 / 3.0]]),
        [*G.components, Gaussian(m, 2.25 * S)],
    )


_F = TypeVar("_F", bound=Callable[..., Any])


def _refuse_nan_result(name: str) -> Callable[[_F], _F]:
    """Run under ``np.errstate(all="ignore")``; a NaN in the result becomes a ValueError.

    For pairs beyond double range (variances 1e-300 next to offsets 1e150) the sampler's
    internals overflow; an overflow to inf is reported as such, an undefined value refused.
    """

    def deco(func: _F) -> _F:
        import functools

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            with np.errstate(all="ignore"):
                out = func(*args, **kwargs)
            vals = [getattr(out, f) for f in ("D", "ess", "se_log") if hasattr(out, f)]
            vals += list(getattr(out, "ci", ()))
            if any(isinstance(v, float) and math.isnan(v) for v in vals):
                raise ValueError(
                    f"{name}: p and mixture are too far apart in scale for double precision "
                    "(the sampling weights are undefined); rescale both by a common affine map"
                )
            return out

        return cast(_F, wrapper)

    return deco


@_refuse_nan_result("renyi_monte_carlo")
def renyi_monte_carlo(
    p: Gaussian,
    mixture: GaussianMixture | Gaussian,
    alpha: float,
    n: int,
    rng: np.random.Generator,
    confidence: float = 0.95,
    sampler: str = "defensive",
) -> MonteCarloResult:
    r"""Monte-Carlo estimate of :math:`D_\alpha(P\|\Phi)` with an asymptotic confidence interval.

    :math:`I = \int p^\alpha\Phi^{1-\alpha} = E_G[Y]`, :math:`Y = p^\alpha\Phi^{1-\alpha}/g`
    for a sampling density :math:`g`, estimated by :math:`\bar Y` (``logsumexp``), and
    :math:`\hat D = \log\bar Y/(\alpha-1)`.

    Samplers (``sampler``):

    * ``"defensive"`` (default): a defensive mixture (Hesterberg 1995)
      :math:`g = \tfrac23(\tfrac12 E + \tfrac12 M) + \tfrac13 A`, with E the normalised
      envelopes :math:`e^{h_k}` of the module docstring (:math:`\Lambda_k \succ 0`, weights
      :math:`\propto\int e^{h_k}`), M the Laplace approximations at the local modes of the
      integrand (covariances inflated 1.5^2), and A a Gaussian moment-matched to a weighted
      pilot sample of ``min(n, 4000)`` draws from the rest (pilot discarded; inflated 1.5^2).
      **The weights are bounded** thanks to E: for :math:`\alpha > 1`,
      :math:`p^\alpha\Phi^{1-\alpha} \le e^{h_k}` for each k, so :math:`Y \le
      3\int e^{h_k}/\pi_k`; for :math:`\alpha < 1`, :math:`p^\alpha\Phi^{1-\alpha} \le
      \sum_j e^{h_j}` gives :math:`Y \le 3K\sum_j\int e^{h_j}`. Finite variance always (but
      the bound can be huge relative to I, so the CLT can still be slow). If no single
      :math:`\Lambda_k` is positive definite (possible in d >= 2 only, module docstring) it
      falls back on ``"target"``.
    * ``"target"``: :math:`z \sim P`, :math:`Y = (p/\Phi)^{\alpha-1}`. Finite variance iff the
      order-:math:`(2\alpha-1)` integral is finite (always for :math:`\alpha \le 1`; weaker
      than ``"behaviour"``'s order :math:`2\alpha` for :math:`\alpha > 1`, as
      :math:`D_\alpha` is non-decreasing in :math:`\alpha`).
    * ``"behaviour"``: :math:`z \sim \Phi`, :math:`Y = (p/\Phi)^\alpha`; finite variance iff the
      order-:math:`2\alpha` integral is finite (always for :math:`\alpha \le 1/2`).

    ``"target"``/``"behaviour"`` can fail badly even with finite variance, when the mass of
    :math:`p^\alpha\Phi^{1-\alpha}` sits far in the sampler's tail. Measured (2-D, alpha = 3,
    :math:`P` at (-1.68, 0.99) with sd ~0.7, the integrand peaking at (-11.1, 10.5)): quadrature
    (confirmed on a 1501^2 grid) gives D = 43.82; ``"target"`` gives 21.05, 20.91, 22.44 for
    n = 1e4, 1e5, 1e6 with 95% intervals of width ~1-2 that all exclude the truth;
    ``"defensive"`` gives 43.815, 43.810, 43.817 (n = 1e3, 1e4, 1e5) and covers the truth in
    94 of 100 seeds at n = 1e4 (``tests/test_mixture.py::test_monte_carlo_far_tail_mass``).

    :math:`\alpha = 1` (KL): :math:`z \sim P`, the plain mean of :math:`\log p - \log\Phi`
    (finite variance for Gaussians); ``sampler`` is ignored.

    Interval: delta method on the log scale, :math:`\log\bar Y \pm z_{(1+\gamma)/2}\,
    \hat s/(\bar Y\sqrt n)`, mapped through :math:`x \mapsto x/(\alpha-1)` (end points swapped
    for :math:`\alpha < 1`). Bias: :math:`E\log\bar Y \le \log EY` (Jensen), about
    :math:`-\mathrm{Var}(Y)/(2n(EY)^2)`: :math:`\hat D` is biased low for :math:`\alpha > 1`,
    high for :math:`\alpha < 1`. The interval is asymptotic; with ``variance_finite`` False
    (heavy-tailed :math:`Y`, Gaussian case: the order-:math:`(2\alpha-1)` resp.
    :math:`2\alpha` integral is infinite) the CLT fails and the interval typically undercovers
    badly; it is still returned, flagged. If the order-:math:`\alpha` integral itself diverges,
    :math:`D = \infty` is returned (decided analytically) with ``ci = (inf, inf)``.

    Parameters
    ----------
    p : Gaussian
    mixture : GaussianMixture or Gaussian
    alpha : float
        Order > 0.
    n : int
        Number of samples, >= 2.
    rng : numpy.random.Generator
        Source of randomness (same seed, same result).
    confidence : float
        Level in (0, 1).
    sampler : {"defensive", "target", "behaviour"}
        Sampling density (see above).

    Returns
    -------
    MonteCarloResult
        ``sampler`` reports the density actually used.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> mc = renyi_monte_carlo(p, phi, 2.0, n=20000, rng=np.random.default_rng(0))
    >>> ref = renyi_quadrature(p, phi, 2.0).D
    >>> round(mc.D, 2), round(ref, 2), mc.ci[0] <= ref <= mc.ci[1]
    (0.2, 0.2, True)
    """
    p = _check_target(p)
    q = _as_mixture(mixture, "mixture")
    _check_dims(p.dim, q, "p", "mixture")
    a = check_alpha(alpha)
    n = check_positive_int(n, "n", minimum=2)
    rng = check_generator(rng)
    conf = check_probability(confidence, "confidence")
    if sampler not in ("defensive", "target", "behaviour"):
        raise ValueError(
            f"sampler must be 'defensive' (the default), 'target' or 'behaviour', got {sampler!r}"
        )
    zq = float(stats.norm.ppf(0.5 * (1.0 + conf)))
    check_memory(
        8.0 * n * (p.dim + 4.0 * (q.n_components + 3) + 8.0),
        "n",
        f"renyi_monte_carlo with n = {n} samples in dimension {p.dim}",
    )
    if not _mixture_order_finite(p, q, a):
        return MonteCarloResult(
            D=math.inf,
            ci=(math.inf, math.inf),
            n=n,
            variance_finite=False,
            sampler=sampler,
            alpha=a,
            confidence=conf,
            se_log=math.inf,  # the divergence is infinite: no finite standard error
        )
    p, q = _whiten(p, q)
    t = a - 1.0
    if abs(t) <= _NEAR_ONE:
        return _mc_near_one(p, q, a, n, rng, conf, zq, sampler)
    G = _proposal(p, q, a) if sampler == "defensive" else None
    if sampler == "defensive" and G is None:
        sampler = "target"
    if G is not None:
        G = _adapt(p, q, a, G, rng, min(n, 4000))
        z = G.sample(n, rng)
        lp = np.asarray(p.logpdf(z), dtype=np.float64)
        lq = np.asarray(q.logpdf(z), dtype=np.float64)
        s = a * lp + (1.0 - a) * lq - np.asarray(G.logpdf(z), dtype=np.float64)
        var_finite = True
    else:
        src = p if sampler == "target" else q
        z = src.sample(n, rng)
        lw = np.asarray(p.logpdf(z), dtype=np.float64) - np.asarray(q.logpdf(z), dtype=np.float64)
        if sampler == "target":
            s = (a - 1.0) * lw
            var_finite = a <= 1.0 or _mixture_order_finite(p, q, 2.0 * a - 1.0)
        else:
            s = a * lw
            var_finite = 2.0 * a <= 1.0 or _mixture_order_finite(p, q, 2.0 * a)
    log_mean = float(special.logsumexp(s)) - math.log(n)
    rel = np.exp(s - log_mean)  # Y_i / Ybar, mean exactly 1
    se_log = float(np.std(rel, ddof=1)) / math.sqrt(n)
    lo, hi = (log_mean - zq * se_log) / t, (log_mean + zq * se_log) / t
    return MonteCarloResult(
        D=max(log_mean / t, 0.0),
        ci=(max(min(lo, hi), 0.0), max(lo, hi, 0.0)),
        n=n,
        variance_finite=var_finite,
        sampler=sampler,
        alpha=a,
        confidence=conf,
        se_log=se_log,
    )


def _mc_near_one(
    p: Gaussian,
    q: GaussianMixture,
    a: float,
    n: int,
    rng: np.random.Generator,
    conf: float,
    zq: float,
    sampler: str,
) -> MonteCarloResult:
    r"""Self-normalised estimate for :math:`|\alpha - 1| \le` ``_NEAR_ONE`` (KL included).

    With :math:`t = \alpha - 1`, :math:`w = \log p - \log\Phi` and normalised importance
    weights :math:`\pi_i \propto p(z_i)/g(z_i)` (uniform for :math:`z \sim P`),

    .. math::
        \hat D = \bar w + \frac1t\log\sum_i\pi_i e^{t(w_i - \bar w)},\qquad
        \bar w = \sum_i\pi_i w_i,

    the cumulant form :math:`D = K_w(t)/t` of :math:`D_\alpha = \frac1t\log E_P e^{tw}`.
    The inner log is ``log1p(sum(pi * expm1(t u)))`` while :math:`|tu| < 1`, so no digits are
    lost as :math:`t \to 0` (at :math:`t = 0` it is the KL mean :math:`\bar w`): the plain form
    :math:`\log\bar Y/t` divides the O(n^{-1/2}) noise of :math:`\log\bar Y` by t
    (it gave -1.16e13 at :math:`\alpha = 1 + 10^{-15}`). Standard error by the delta method
    for the ratio, :math:`\mathrm{sd}(n\pi_i\rho_i)/\sqrt n` with
    :math:`\rho_i = \mathrm{expm1}(tu_i - \log E)/t` (:math:`\to u_i` as :math:`t \to 0`).
    ``"defensive"`` and ``"target"`` sample :math:`P` (finite variance iff the order
    :math:`1 + 2t` integral is finite); ``"behaviour"`` samples :math:`\Phi` with
    :math:`\pi \propto p/\Phi` (order :math:`2\alpha`).
    """
    t = a - 1.0
    if sampler == "behaviour":
        z = q.sample(n, rng)
        w = np.asarray(p.logpdf(z), dtype=np.float64) - np.asarray(q.logpdf(z), dtype=np.float64)
        lb = w - float(np.max(w))
        pi = np.exp(lb)
        pi /= float(np.sum(pi))
        var_finite = _mixture_order_finite(p, q, 2.0 * a)
    else:
        sampler = "target"
        z = p.sample(n, rng)
        w = np.asarray(p.logpdf(z), dtype=np.float64) - np.asarray(q.logpdf(z), dtype=np.float64)
        pi = np.full(n, 1.0 / n)
        var_finite = t <= 0.0 or _mixture_order_finite(p, q, 1.0 + 2.0 * t)
    wbar = float(np.sum(pi * w))
    u = w - wbar
    if t == 0.0:
        logE_over_t, rho = 0.0, u
    else:
        tu = t * u
        if float(np.max(np.abs(tu))) < 1.0:
            logE = math.log1p(float(np.sum(pi * np.expm1(tu))))
        else:
            with np.errstate(divide="ignore"):
                logE = float(special.logsumexp(tu, b=pi))
        logE_over_t = logE / t
        with np.errstate(over="ignore"):
            rho = np.expm1(tu - logE) / t
    D = wbar + logE_over_t
    c = n * pi * rho  # mean exactly 0 (up to round-off)
    with np.errstate(over="ignore", invalid="ignore"):
        se = float(np.sqrt(np.sum(c * c) / (n - 1))) / math.sqrt(n)
    if not math.isfinite(se):
        se = math.inf
    lo = D - zq * se if math.isfinite(se) else 0.0
    hi = D + zq * se
    return MonteCarloResult(
        D=max(D, 0.0) if math.isfinite(D) else math.inf,
        ci=(max(lo, 0.0), max(hi, 0.0)),
        n=n,
        variance_finite=var_finite,
        sampler=sampler,
        alpha=a,
        confidence=conf,
        se_log=abs(t) * se,
    )


@_refuse_nan_result("ess_divergence_estimate")
def ess_divergence_estimate(
    p: Gaussian, mixture: GaussianMixture | Gaussian, n: int, rng: np.random.Generator
) -> ESSEstimate:
    r"""Seed eqs. (5.13)-(5.14): :math:`\hat d_2 = n/\widehat{ESS}`, :math:`\widehat{ESS} =
    \|w\|_1^2/\|w\|_2^2`, :math:`w = p/\Phi` at :math:`z_i \sim \Phi`.

    .. math::
        \hat d_2 = \frac{n\sum_i w_i^2}{(\sum_i w_i)^2}
        = \frac{\frac1n\sum w_i^2}{(\frac1n\sum w_i)^2} \xrightarrow{a.s.} E_\Phi[w^2]
        = d_2(P\|\Phi)\quad\text{if } d_2 < \infty .

    Caveats (the seed's own: "very rough due to its high (possibly infinite) variance, and
    turned out to be useless", Sec. 5.5). Structural: :math:`\hat d_2 \le n` always
    (:math:`\|w\|_2 \le \|w\|_1`), so it can never report a divergence larger than the sample
    size. Measured (seeds 0..199, ``default_rng(seed)``): :math:`P = \mathcal N(3, 1)`,
    :math:`\Phi = \mathcal N(0, 1)`, true :math:`d_2 = e^9 \approx 8103`; at n = 1000 the
    median estimate is 85 (5%-95%: 29-354, max 655), two orders of magnitude low; at
    n = 10^5 (40 seeds) the median is still only 672 (5%-95%: 302-4123), because the ratio
    is dominated by rare huge weights (:math:`E_\Phi[w^4] = e^{3 D_4} = e^{54}`) and converges
    extremely slowly. For comparison :func:`renyi_monte_carlo` (z ~ P) at n = 1000 has median
    5647 (5%-95%: 3422-16266) on the same pair.

    Erratum ``sec-5.5-ess-consistency`` (imprecision): the seed says the estimator "is
    consistent with the true Rényi divergence only for close enough target and behavioural
    policies". It is consistent (strong law of large numbers) whenever
    :math:`d_2(P\|\Phi) < \infty`, however far apart; what fails for distant pairs is the
    rate. Measured, :math:`P = \mathcal N(2, 1)`, :math:`\Phi = \mathcal N(0, 1)`,
    :math:`d_2 = e^4 = 54.6`, median over 20 seeds: 17.5 (n = 10^3), 27.0 (10^4), 39.2 (10^5),
    48.5 (10^6): it converges, from below, roughly like a power of log n. ``variance_finite`` flags :math:`E_\Phi w^4 < \infty`.

    Parameters
    ----------
    p : Gaussian
    mixture : GaussianMixture or Gaussian
    n : int
        Sample size >= 2 (the seed's t).
    rng : numpy.random.Generator

    Returns
    -------
    ESSEstimate

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian(0.0, 1.0)
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> e = ess_divergence_estimate(p, phi, n=20000, rng=np.random.default_rng(0))
    >>> round(e.D, 2), round(renyi_quadrature(p, phi, 2.0).D, 2)
    (0.2, 0.2)
    """
    p = _check_target(p)
    q = _as_mixture(mixture, "mixture")
    _check_dims(p.dim, q, "p", "mixture")
    n = check_positive_int(n, "n", minimum=2)
    rng = check_generator(rng)
    check_memory(
        8.0 * n * (p.dim + 4.0 * (q.n_components + 3)),
        "n",
        f"ess_divergence_estimate with n = {n} samples in dimension {p.dim}",
    )
    consistent = _mixture_order_finite(p, q, 2.0)
    variance_finite = _mixture_order_finite(p, q, 4.0)
    p, q = _whiten(p, q)  # same law of the weights; offsets like 1e150 kept exact
    z = q.sample(n, rng)
    lw = np.asarray(p.logpdf(z), dtype=np.float64) - np.asarray(q.logpdf(z), dtype=np.float64)
    lw = lw - float(np.max(lw))  # shift invariance (2 * lw overflows at lw = -1e308)
    log_ess = 2.0 * float(special.logsumexp(lw)) - float(special.logsumexp(2.0 * lw))
    log_ess = min(max(log_ess, 0.0), math.log(n))
    return ESSEstimate(
        D=math.log(n) - log_ess,
        ess=math.exp(log_ess),
        n=n,
        consistent=consistent,
        variance_finite=variance_finite,
    )


# Certified two-sided brackets [lower, upper] (issue 13) live in mis_theory.bracket.
from mis_theory.bracket import RenyiBracket, renyi_bracket  # noqa: E402

__all__ += ["RenyiBracket", "renyi_bracket"]
