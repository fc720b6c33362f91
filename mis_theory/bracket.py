r"""Certified two-sided brackets for :math:`D_\alpha(P\|\Phi)`, Gaussian :math:`P`, mixture :math:`\Phi`.

:func:`renyi_bracket` returns ``lower <= D_alpha(P || Phi) <= upper`` in any dimension:

* **upper**: the harmonic-mean bound of seed Theorem 5.1.1 (eq. (5.3)) and, for a mixture
  target, the variational bound of seed Lemma A.0.1 (for a Gaussian target the Lemma A.0.1
  family is minimised in closed form by (A.71) and equals the harmonic bound, see
  :func:`renyi_bracket`);
* **lower**: the best of

  - :func:`projection_lower_bound`: data processing twice. For a linear map
    :math:`u^\top: \mathbb R^d \to \mathbb R` and a partition of the line into cells
    :math:`c_0, \dots, c_{N+1}` (two of them the tails), the map
    :math:`x \mapsto \text{cell of } u^\top x` is a measurable function, so for every
    :math:`\alpha > 0` (and KL)

    .. math::
        D_\alpha(P\|\Phi) \ge D_\alpha(P u^{-1}\|\Phi u^{-1}) \ge
        D_\alpha\bigl((P(c))_c \,\big\|\, (\Phi(c))_c\bigr)
        = \frac{1}{\alpha-1}\log\sum_c P(c)^\alpha\,\Phi(c)^{1-\alpha}

    (van Erven and Harremoës 2014, Thm 9 and Thm 1). The cell masses are Gaussian CDF
    differences, exact up to floating-point rounding, which is enclosed (each cell mass
    in an interval, :func:`_log_cell_intervals`), so the reported number is a rigorous
    lower bound, tails included (they are cells). The direction is optimised heuristically
    (any direction is valid);
  - :func:`component_lower_bound`: :math:`(a+b)^{1-\beta} \le a^{1-\beta}+b^{1-\beta}`
    for :math:`\beta \in (0, 1)` gives a closed form in the component divergences, and
    :math:`D_\alpha \ge D_\beta` for :math:`\alpha \ge \beta` (monotonicity in the order)
    carries it to every :math:`\alpha`;
  - :func:`kl_jensen_lower_bound` (:math:`\alpha \ge 1`): Jensen on
    :math:`\int p\log\Phi \le \log\int p\,\Phi`;
  - certified infinity: a direction in which every projected component has
    :math:`\alpha\,u^\top\Sigma_k u < (\alpha-1)\,u^\top\Sigma_P u` makes the projected
    divergence, hence :math:`D_\alpha(P\|\Phi)`, infinite (:math:`\alpha > 1`);
  - the exact value when the mixture has a single distinct component.

Rigour. Every lower bound here is a theorem about real numbers evaluated in floating point
with an explicit error radius: log-CDFs (``scipy.special.log_ndtr``), ``exp``/``log`` and
sums are assumed accurate to 64 units in the last place (relative, in the log), the sums'
rounding is bounded by ``(n + 2) eps``, and every step is rounded in the safe direction.
``tests/test_bracket.py`` checks the cell masses against mpmath at 50 digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mis_theory._lazy import LazyModule
from mis_theory._validation import check_alpha
from mis_theory.distributions import Gaussian, GaussianMixture

# imported on first use: ``mis_theory.mixture`` (and so the OPTIMIST agent) imports this module
special: Any = LazyModule("scipy.special")

__all__ = [
    "RenyiBracket",
    "ProjectionBound",
    "renyi_bracket",
    "projection_lower_bound",
    "component_lower_bound",
    "kl_jensen_lower_bound",
]

_EPS = float(np.finfo(np.float64).eps)
_ULP = 64.0 * _EPS  # assumed accuracy (relative, in the log) of log_ndtr, exp, log
_LOG_2PI = math.log(2.0 * math.pi)
_TINY_TERM = 1e-290  # bound on a term lost to underflow (exp(< -667))
#: relative allowance for the floating-point rounding of the Gaussian closed forms
#: (renyi_divergence, the harmonic log-sum-exp) added outward to the upper end and to the
#: exact one-component value
_CLOSED_FORM_RTOL = 1e-12


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class ProjectionBound:
    r"""Data-processing lower bound on :math:`D_\alpha(P\|\Phi)` (:func:`projection_lower_bound`).

    Attributes
    ----------
    D : float
        Rigorous lower bound in nats (``inf`` when certified infinite).
    direction : ndarray, shape (d,)
        The unit vector :math:`u` that attained it.
    n_bins : int
        Interior cells of the final quantisation (plus two tail cells).
    evaluations : int
        Quantised divergences evaluated while searching for :math:`u`.
    certified_infinite : bool
        ``True`` when :math:`D = \infty` is certified by a direction (projected divergence
        infinite).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(-1.0, 1.0), Gaussian(1.0, 1.0)])
    >>> b = projection_lower_bound(Gaussian(0.0, 1.0), phi, 2.0)
    >>> b.D <= renyi_bracket(Gaussian(0.0, 1.0), phi, 2.0).upper, b.certified_infinite
    (True, False)
    """

    D: float
    direction: NDArray[np.float64] = field(repr=False)
    n_bins: int = 0
    evaluations: int = 0
    certified_infinite: bool = False


@dataclass(frozen=True)
class RenyiBracket:
    r"""Certified bracket ``lower <= D_alpha(P || Phi) <= upper`` (nats).

    Attributes
    ----------
    lower, upper : float
        The bracket (``inf`` allowed; ``lower == upper == inf`` when infinity is certified).
    lower_method : str
        ``"projection"``, ``"component"``, ``"kl-jensen"``, ``"exact"`` or ``"zero"``.
    upper_method : str
        ``"harmonic"``, ``"variational"`` or ``"exact"``.
    width : float
        ``upper - lower`` (``0`` when both are ``inf``; ``inf`` when only ``upper`` is).
    alpha : float
        The order.
    harmonic : float
        The harmonic-mean bound (seed eq. (5.3)); for a mixture target the convexity +
        harmonic bound.
    variational : float or None
        The Lemma A.0.1 bound when it was computed (``None`` otherwise).
    lower_bounds : dict
        Every lower bound computed, by method.
    direction : ndarray or None
        The projection direction of the ``"projection"`` bound.
    n_components : int
        Distinct mixture components with positive weight (duplicates merged).

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian(6.0, 1.0), Gaussian(-6.0, 1.0)])
    >>> b = renyi_bracket(Gaussian(0.0, 1.0), phi, 2.0)
    >>> b.lower <= 16.4018 <= b.upper, b.upper_method, b.width > 0
    (True, 'harmonic', True)
    """

    lower: float
    upper: float
    lower_method: str
    upper_method: str
    width: float
    alpha: float
    harmonic: float = math.inf
    variational: float | None = None
    lower_bounds: dict[str, float] = field(default_factory=dict, repr=False)
    direction: NDArray[np.float64] | None = field(default=None, repr=False)
    n_components: int = 0

    @property
    def ratio(self) -> float:
        r""":math:`d_{\rm upper}/d_{\rm lower} = e^{\rm width}` (``inf`` allowed)."""
        return math.inf if self.width > 709.0 else math.exp(self.width)


# ----------------------------------------------------------------------------- arrays
@dataclass
class _Arrays:
    """Mixture as arrays: duplicates merged, zero weights dropped."""

    log_w: NDArray[np.float64]  # (K,)
    means: NDArray[np.float64]  # (K, d)
    var: NDArray[np.float64] | None  # (K, d) when every component is diagonal
    cov: NDArray[np.float64]  # (K, d, d)
    # whitened spectra of a target against the components, by target (_component_divergences)
    spectra: dict[bytes, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def n(self) -> int:
        return int(self.log_w.shape[0])


def _arrays(q: GaussianMixture | Gaussian) -> _Arrays:
    if isinstance(q, Gaussian):
        comps, w = [q], np.ones(1)
    else:
        comps, w = list(q.components), np.asarray(q.weights, dtype=np.float64)
    keep = w > 0
    comps = [c for c, k in zip(comps, keep, strict=True) if k]
    w = w[keep]
    means = np.array([c.mean for c in comps], dtype=np.float64)
    diag = all(c.is_diagonal for c in comps)
    if diag:
        var = np.array([c.variances for c in comps], dtype=np.float64)
        key = np.concatenate([means, var], axis=1)
    else:
        var = None
        cov = np.array([c.cov for c in comps], dtype=np.float64)
        key = np.concatenate([means, cov.reshape(len(comps), -1)], axis=1)
    uniq, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = np.asarray(inv).reshape(-1)
    wsum = np.bincount(inv, weights=w, minlength=uniq.shape[0])
    means = means[first]
    if diag:
        assert var is not None
        var = var[first]
        cov = var[:, :, None] * np.eye(means.shape[1])[None, :, :]
    else:
        cov = cov[first]
    return _Arrays(np.log(wsum / np.sum(wsum)), means, var, cov)


def _component_divergences(p: Gaussian, arr: _Arrays, a: float) -> NDArray[np.float64]:
    r""":math:`D_a(P\|Q_k)` for every component, from one batched whitened spectrum of P
    against the K components (``renyi.whitened_spectra``: batched Cholesky, triangular
    solves and SVD), computed once per target and reused across the orders."""
    from mis_theory.renyi import _spectra_arrays

    key = p.mean.tobytes() + p.cov.tobytes() + bytes([p.is_diagonal])
    spec = arr.spectra.get(key)
    if spec is None:
        chols = None if arr.var is not None else np.asarray(np.linalg.cholesky(arr.cov), np.float64)
        spec = _spectra_arrays(p, arr.means, arr.var, chols)
        arr.spectra[key] = spec
    return np.asarray(spec.divergences(a), dtype=np.float64)


# ----------------------------------------------------------------------------- cell masses
def _log1mexp(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``log(1 - exp(x))`` for ``x <= 0`` (``-inf`` at 0), accurate on both branches."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x > -math.log(2.0), np.log(-np.expm1(x)), np.log1p(-np.exp(x)))


def _log_cell_intervals(
    m: NDArray[np.float64], s: NDArray[np.float64], edges: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Enclosures ``[lo, hi]`` of :math:`\log N(m_k, s_k^2)(c)` for the cells of ``edges``.

    Cells: :math:`(-\infty, e_0], (e_0, e_1], \dots, (e_{E-1}, \infty)`; ``E`` finite,
    strictly increasing edges give ``E + 1`` cells. Returns two ``(K, E + 1)`` arrays with
    ``lo <= log mass <= hi``.

    Value: with :math:`T(z) = \log\Phi(-|z|)` (the smaller tail, one ``log_ndtr`` per edge),
    a cell left of the mean is :math:`\log(F_r - F_l) = T_r + \log(1 - e^{T_l - T_r})`, a
    cell right of it the mirror image, a straddling cell :math:`\log(1 - F_l - S_r)`.
    Radius: the error of :math:`z = (e-m)/s` (:math:`2\epsilon(|e|+|m|)/s + 2\epsilon|z|`)
    times the Mills bound :math:`|d\log\Phi(z)/dz| \le |z| + 1`, plus 64 ulp per
    ``log_ndtr``, propagated through :math:`\log(1-e^\Delta)` with the derivative bound
    :math:`1/(e^{-\Delta}-1)`. Fallback (when the radius exceeds 1, e.g. a cell tiny
    against the component): the density is monotone on each side of :math:`m`, so
    :math:`h\min(\phi(e_l),\phi(e_r)) \le \text{mass} \le h\max_{[e_l,e_r]}\phi`, and
    :math:`0 \le` the mass :math:`\le 1`. The enclosure is the intersection.
    """
    m = m[:, None]
    s = s[:, None]
    e = edges[None, :]
    z = (e - m) / s
    az = np.abs(z)
    T = special.log_ndtr(-az)  # log of the smaller tail at every edge
    dz = 2.0 * _EPS * ((np.abs(e) + np.abs(m)) / s + az)
    rT = _ULP * (1.0 + np.abs(T)) + 1.01 * dz * (az + 1.0)
    neg = z < 0.0
    # log F and log S at every edge (one of them from log1mexp of the tail)
    other = np.log1p(-np.exp(T))  # T <= log(1/2): log of the larger side, radius <= rT
    logF = np.where(neg, T, other)
    logS = np.where(neg, other, T)
    rF = rT + _ULP
    K = m.shape[0]
    E = edges.shape[0]
    val = np.empty((K, E + 1))
    rad = np.empty((K, E + 1))
    val[:, 0] = logF[:, 0]
    rad[:, 0] = rF[:, 0]
    val[:, E] = logS[:, E - 1]
    rad[:, E] = rF[:, E - 1]
    if E > 1:
        Tl, Tr = T[:, :-1], T[:, 1:]
        rl, rr = rT[:, :-1], rT[:, 1:]
        nl, nr = neg[:, :-1], neg[:, 1:]
        left = nr  # both edges left of the mean (z_l < z_r < 0): F_r - F_l
        right = ~nl  # both right of the mean: S_l - S_r
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            delta = np.where(left, Tl - Tr, np.where(right, Tr - Tl, -1.0))
            delta = np.minimum(delta, 0.0)
            big = np.where(left, Tr, Tl)
            v_side = big + _log1mexp(delta)
            # |d log(1 - e^x)/dx| = 1/(e^-x - 1), increasing in x: taken at delta + rd
            rd = rl + rr + 2.0 * _EPS * np.abs(delta)
            amp = np.where(
                delta + rd < 0.0, 1.0 / np.expm1(-np.minimum(delta + rd, -1e-300)), np.inf
            )
            r_side = np.where(left, rr, rl) + amp * rd + _ULP
            x = np.exp(Tl) + np.exp(Tr)  # straddling: F_l + S_r <= 1
            v_mid = np.log1p(-np.minimum(x, 1.0))
            r_mid = (np.exp(Tl) * (rl + _ULP) + np.exp(Tr) * (rr + _ULP)) * 1.01 / (
                1.0 - np.minimum(x, 1.0)
            ) + _ULP
            side = left | right
            val[:, 1:E] = np.where(side, v_side, v_mid)
            rad[:, 1:E] = np.where(side, r_side, r_mid) + _ULP * (1.0 + np.abs(val[:, 1:E]))
    ok = np.isfinite(val) & (rad < 1.0)
    lo = val - rad
    hi = np.minimum(val + rad, 0.0)
    if not np.all(ok):
        fb_lo, fb_hi = _fallback(z, dz, s, edges)
        lo = np.where(ok, np.maximum(lo, fb_lo), fb_lo)
        hi = np.where(ok, np.minimum(hi, fb_hi), fb_hi)
    return lo, np.maximum(hi, lo)


def _fallback(
    z: NDArray[np.float64],
    dz: NDArray[np.float64],
    s: NDArray[np.float64],
    edges: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Monotone-density bounds ``h min(phi(e_l), phi(e_r)) <= mass <= h max phi`` (logs);
    ``[-inf, 0]`` on the two tail cells."""
    K, E = z.shape
    az = np.abs(z)
    fb_lo = np.full((K, E + 1), -np.inf)
    fb_hi = np.zeros((K, E + 1))
    if E > 1:
        h = np.diff(edges)[None, :]
        logh = np.log(h)
        lpdf = -0.5 * z * z - np.log(s) - 0.5 * _LOG_2PI
        rp = _ULP * (1.0 + np.abs(lpdf)) + dz * (az + 1.0)
        zl, zr = z[:, :-1], z[:, 1:]
        zc = np.where((zl < 0.0) & (zr > 0.0), 0.0, np.minimum(np.abs(zl), np.abs(zr)))
        top = -0.5 * zc * zc - np.log(s) - 0.5 * _LOG_2PI
        low = np.minimum(lpdf[:, :-1] - rp[:, :-1], lpdf[:, 1:] - rp[:, 1:])
        slack = _ULP * (1.0 + np.abs(logh) + np.abs(top)) + np.maximum(rp[:, :-1], rp[:, 1:])
        fb_hi[:, 1:E] = np.minimum(0.0, logh + top + slack)
        fb_lo[:, 1:E] = logh + low - _ULP * (1.0 + np.abs(logh) + np.abs(low))
    return fb_lo, fb_hi


def _lse_rows(x: NDArray[np.float64], log_w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``logsumexp(log_w[:, None] + x, axis=0)`` with ``-inf`` for empty columns (no warnings)."""
    y = log_w[:, None] + x
    top = np.max(y, axis=0)
    safe = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(divide="ignore"):
        out = safe + np.log(np.sum(np.exp(y - safe[None, :]), axis=0))
    return np.where(np.isfinite(top), out, -np.inf)


def _mixture_cell_intervals(
    log_w: NDArray[np.float64],
    m: NDArray[np.float64],
    s: NDArray[np.float64],
    edges: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Enclosure of :math:`\log\sum_k w_k N(m_k, s_k^2)(c)` for every cell (arrays (E + 1,)).

    The fused numba kernel :func:`mis_theory._bracket_kernels.mixture_cell_intervals`
    (same error model as :func:`_log_cell_intervals`, streaming log-sum-exp, summation
    rounding :math:`4(K + 2)\epsilon` relative, terms lost to underflow added back).
    """
    from mis_theory._bracket_kernels import mixture_cell_intervals

    E = edges.shape[0]
    L = np.empty(E + 1)
    H = np.empty(E + 1)
    mixture_cell_intervals(
        np.ascontiguousarray(log_w, dtype=np.float64),
        np.ascontiguousarray(m, dtype=np.float64),
        np.ascontiguousarray(s, dtype=np.float64),
        np.ascontiguousarray(edges, dtype=np.float64),
        L,
        H,
    )
    return L, H


def _cells(
    m: NDArray[np.float64], s: NDArray[np.float64], edges: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-component enclosures (K, E + 1) by the numba kernel (numpy twin:
    :func:`_log_cell_intervals`)."""
    from mis_theory._bracket_kernels import cell_intervals

    K, E = m.shape[0], edges.shape[0]
    lo = np.empty((K, E + 1))
    hi = np.empty((K, E + 1))
    cell_intervals(
        np.ascontiguousarray(m, dtype=np.float64),
        np.ascontiguousarray(s, dtype=np.float64),
        np.ascontiguousarray(edges, dtype=np.float64),
        lo,
        hi,
    )
    return lo, hi


def _divergence_from_cells(
    Plo: NDArray[np.float64], Phi_: NDArray[np.float64], Qhi: NDArray[np.float64], a: float
) -> float:
    r"""Rigorous lower bound on :math:`D_\alpha((P(c))_c\|(\Phi(c))_c)` from cell enclosures.

    With :math:`\log P(c) \in [P^-_c, P^+_c]` and :math:`\log\Phi(c) \le \Phi^+_c`:

    * :math:`\alpha > 1`: :math:`S = \sum_c P(c)^\alpha\Phi(c)^{1-\alpha} \ge
      \sum_c (P^-_c)^\alpha(\Phi^+_c)^{1-\alpha}` and :math:`D = \log S/(\alpha-1)`;
    * :math:`\alpha < 1`: :math:`S \le \sum_c (P^+_c)^\alpha(\Phi^+_c)^{1-\alpha}` and
      :math:`1/(\alpha - 1) < 0` turns it into a lower bound on :math:`D`;
    * KL: :math:`P\log(P/\Phi) \ge P\log(P/\Phi^+_c)`, a convex function of :math:`P`
      minimised over :math:`[P^-_c, P^+_c]` (at :math:`\Phi^+_c/e` if inside).

    Each sum's rounding (:math:`(N + 2)\epsilon` relative, 64 ulp per operation, the
    cancellation inside every term) is subtracted; the result is clipped at 0.
    """
    n = Plo.shape[0]
    if a == 1.0:
        with np.errstate(invalid="ignore", over="ignore"):
            lstar = Qhi - 1.0
            inside = (lstar >= Plo) & (lstar <= Phi_)
            g_lo = np.where(np.isfinite(Plo), np.exp(Plo) * (Plo - Qhi), 0.0)
            g_hi = np.exp(Phi_) * (Phi_ - Qhi)
            g = np.where(inside, -np.exp(lstar), np.minimum(g_lo, g_hi))
        g = np.where(np.isfinite(g), g, 0.0)
        tot = float(np.sum(g))
        # sum rounding, exp rounding, and the cancellation in P - Q (abs. error eps(|P|+|Q|))
        canc = np.exp(Phi_) * (np.abs(Phi_) + np.abs(Qhi))
        err = ((n + 2.0) * _EPS + 4.0 * _ULP) * float(np.sum(np.abs(g))) + 4.0 * _EPS * float(
            np.sum(np.where(np.isfinite(canc), canc, 0.0))
        )
        return float(max(0.0, tot - err - n * _TINY_TERM))
    lp = Plo if a > 1.0 else Phi_
    with np.errstate(invalid="ignore"):
        terms = a * lp + (1.0 - a) * Qhi
    fin = np.isfinite(lp) & np.isfinite(terms)
    if not np.any(fin):
        return 0.0
    terms = terms[fin]
    top = float(np.max(terms))
    logS = top + math.log(float(np.sum(np.exp(terms - top))))
    size = np.abs(a * lp[fin]) + np.abs((1.0 - a) * Qhi[fin])  # cancellation in each term
    rs = (n + 2.0) * _EPS * 1.01 + _ULP * (1.0 + float(np.max(size)))
    if a > 1.0:
        logS_b = logS - rs
    else:
        logS_b = logS + rs + n * math.exp(-740.0)  # terms lost to underflow
    D = logS_b / (a - 1.0)
    D -= _ULP * (1.0 + abs(D))
    return float(max(0.0, D))


def _quantized_lower(
    target: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    comps: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    edges: NDArray[np.float64],
    a: float,
) -> float:
    """Lower bound for 1-D mixtures ``(log_weights, means, sds)`` quantised at ``edges``."""
    Plo, Phi_ = _mixture_cell_intervals(*target, edges)
    _, Qhi = _mixture_cell_intervals(*comps, edges)
    return _divergence_from_cells(Plo, Phi_, Qhi, a)


def _outer_log_sum(
    parts: list[NDArray[np.float64]],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``sum_i parts[i][..., c_i]`` over the product of cells, flattened: value and |.| sum."""
    val = parts[0]
    mag = np.abs(parts[0])
    for q in parts[1:]:
        val = (val[..., :, None] + q[..., None, :]).reshape(*val.shape[:-1], -1)
        mag = (mag[..., :, None] + np.abs(q)[..., None, :]).reshape(*mag.shape[:-1], -1)
    return val, mag


def _log_product_sum(
    cl: list[NDArray[np.float64]], log_w: NDArray[np.float64]
) -> NDArray[np.float64]:
    r"""Upper end of :math:`\log\sum_k w_k\prod_i m_{k,i}(c_i)` for every box, in log space.

    Streaming log-sum-exp over blocks of components; the sum of the per-axis log upper ends
    carries ``ulp * sum |.|``, the K-term sum :math:`4(K + 2)\epsilon` relative, terms lost
    to underflow at most ``K * 1e-300`` relative.
    """
    k = log_w.shape[0]
    rw = _ULP * (1.0 + np.abs(log_w))
    n_cells = int(np.prod([c.shape[1] for c in cl]))
    top = np.full(n_cells, -np.inf)
    acc = np.zeros(n_cells)
    block = max(1, int(2_000_000 // n_cells))
    for s0 in range(0, k, block):
        sl = slice(s0, min(k, s0 + block))
        v, mag = _outer_log_sum([c[sl] for c in cl])
        v = v + (log_w[sl] + rw[sl])[:, None] + _ULP * (1.0 + mag + np.abs(log_w[sl])[:, None])
        bm = np.max(v, axis=0)
        new_top = np.maximum(top, bm)
        with np.errstate(invalid="ignore"):
            acc = acc * np.exp(np.where(np.isfinite(top), top - new_top, -np.inf)) + np.sum(
                np.exp(v - new_top[None, :]), axis=0
            )
        top = new_top
    with np.errstate(divide="ignore"):
        out = top + np.log(acc)
    out = out + 4.0 * (k + 2.0) * _EPS + _ULP * (1.0 + np.abs(out)) + k * 1e-300
    return np.asarray(np.minimum(out, 0.0), dtype=np.float64)


def _product_lower(
    p: Gaussian, comps: _Arrays, a: float, cell_budget: int, centred: bool = False
) -> float:
    r"""Data processing through the axis-aligned product of cells (diagonal families only).

    When :math:`P` and every :math:`Q_k` have diagonal covariances, the mass of a box
    :math:`\prod_i c_i` is :math:`\prod_i` of 1-D masses, so
    :math:`\Phi(\text{box}) = \sum_k\beta_k\prod_i m_{k,i}(c_i)`; splitting the axes in two
    groups this is one matrix product :math:`X^\top\mathrm{diag}(\omega)Y` (BLAS). The map
    :math:`x \mapsto \text{box of } x` is measurable, so the quantised divergence is a lower
    bound (data processing), as in :func:`projection_lower_bound`, but it sees every
    coordinate at once (useful when the divergence is spread over dimensions, e.g. variance
    mismatch in every axis, which one projection sees only in part).

    Rigour of the upper enclosure of :math:`\Phi(\text{box})` in floating point: the log
    upper ends of the 1-D masses are summed with an ``ulp * sum |.|`` allowance, exponents are
    clipped at -700 (``exp(max(x, -700)) >= exp(x)``, never subnormal), every ``exp`` is
    inflated by one 64-ulp factor, the product's rounding is at most :math:`(K+2)\epsilon`
    relative (non-negative terms) and each product that underflows loses less than
    2.3e-308 (added back, :math:`(d + 2)K` of them per entry).

    Cells per axis: fitted to the axis marginals of the log-integrand (``centred=False``) or
    uniform on the target's :math:`\pm 6` sd (``centred=True``; the better choice when every
    component is far from the target in some coordinate: then the box around the target has
    almost no behaviour mass). :func:`renyi_bracket` takes the better of the two.
    """
    d = p.dim
    n_c = int(math.floor(cell_budget ** (1.0 / d) + 1e-9))
    # bound the (K, n_c^ceil(d/2)) factors of the matrix product to about 6e5 entries
    n_c = min(n_c, int(math.floor((4e6 / comps.n) ** (1.0 / (d - d // 2)) + 1e-9)))
    n_c = max(n_c, 3)
    tl, th, cl = [], [], []
    assert comps.var is not None
    for i in range(d):
        mt = p.mean[i : i + 1]
        st = np.sqrt(p.variances[i : i + 1])
        mk = comps.means[:, i]
        sk = np.sqrt(comps.var[:, i])
        if centred:  # cells of the target's own +- 6 sd (far-separated components)
            edges = np.linspace(mt[0] - 6.0 * st[0], mt[0] + 6.0 * st[0], n_c - 1)
        else:
            # fitted on at most 400 evenly spaced components (heuristic: any edges are valid)
            sub = np.unique(np.linspace(0, comps.n - 1, min(comps.n, 400)).astype(np.int64))
            lw_sub = comps.log_w[sub] - special.logsumexp(comps.log_w[sub])
            edges = _edges(mt, st, np.zeros(1), mk[sub], sk[sub], lw_sub, a, n_c - 2, True)
        lo, hi = _cells(mt, st, edges)
        tl.append(lo[0])
        th.append(hi[0])
        _, chi = _cells(mk, sk, edges)
        cl.append(chi)
    # target: exact products in log space, rounded outwards
    vlo, mlo = _outer_log_sum(tl)
    vhi, mhi = _outer_log_sum(th)
    with np.errstate(invalid="ignore"):
        Plo = vlo - _ULP * (1.0 + mlo)
        Phi_ = np.minimum(vhi + _ULP * (1.0 + mhi), 0.0)
    Plo = np.where(np.isfinite(Plo), Plo, -np.inf)
    k = comps.n
    if k * Plo.size <= 2e7:  # exact log-domain sums (no float-range floor)
        Qhi = _log_product_sum(cl, comps.log_w)
        return _divergence_from_cells(Plo, Phi_, Qhi, a)
    # behaviour: X^T diag(omega) Y, X and Y outer products of per-axis exponentials
    h = d // 2
    sides: list[NDArray[np.float64]] = []
    shifts = []
    for group in (cl[:h], cl[h:]):
        x: NDArray[np.float64] | None = None
        sh = np.zeros(k)
        for part in group:
            top = np.max(part, axis=1)
            expo = part - top[:, None] + _ULP * (1.0 + np.abs(part) + np.abs(top)[:, None])
            f = np.exp(np.maximum(expo, -700.0)) * (1.0 + _ULP)
            x = f if x is None else (x[:, :, None] * f[:, None, :]).reshape(k, -1) * (1.0 + _EPS)
            sh = sh + top
        assert x is not None
        sides.append(x)
        shifts.append(sh)
    c = comps.log_w + shifts[0] + shifts[1]
    c = c + _ULP * (1.0 + np.abs(comps.log_w) + np.abs(shifts[0]) + np.abs(shifts[1]))
    C = float(np.max(c))
    omega = np.exp(np.maximum(c - C + _ULP * (1.0 + np.abs(c) + abs(C)), -700.0)) * (1.0 + _ULP)
    M = (sides[0] * omega[:, None]).T @ sides[1]
    M = M * (1.0 + (k + 2.0) * _EPS * 1.01) + (d + 2.0) * k * 2.3e-308
    with np.errstate(divide="ignore"):
        Qhi = C + np.log(M.reshape(-1))
    Qhi = np.minimum(Qhi + _ULP * (1.0 + np.abs(Qhi)), 0.0)
    return _divergence_from_cells(Plo, Phi_, Qhi, a)


# ----------------------------------------------------------------------------- projection
def _project(
    u: NDArray[np.float64],
    means: NDArray[np.float64],
    var: NDArray[np.float64] | None,
    cov: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    m = means @ u
    if var is not None:
        v = var @ (u * u)
    else:
        v = np.einsum("kij,i,j->k", cov, u, u)
    return m, np.sqrt(np.maximum(v, 1e-300))


def _edges(
    mt: NDArray[np.float64],
    st: NDArray[np.float64],
    lwt: NDArray[np.float64],
    mk: NDArray[np.float64],
    sk: NDArray[np.float64],
    lwk: NDArray[np.float64],
    a: float,
    n_bins: int,
    pilot: bool,
    n_pilot: int = 96,
) -> NDArray[np.float64]:
    """Interior cell edges for one direction (heuristic: any edges give a valid bound).

    Range: the target's components +- 10 sd, and (alpha != 1) the modes +- 8 widths of the
    projected envelopes :math:`e^{h_k}` that bound the integrand most (alpha > 1: the
    smallest envelope masses; alpha < 1: the largest). With ``pilot`` the log-integrand is
    evaluated on 768 points of that range and the range is cut to where it is within 40 of
    its maximum (KL: where the target has mass).
    """
    lo = float(np.min(mt - 10.0 * st))
    hi = float(np.max(mt + 10.0 * st))
    if a != 1.0:
        j = int(np.argmax(lwt))
        m0, v0 = float(mt[j]), float(st[j]) ** 2
        lam = a / v0 + (1.0 - a) / (sk * sk)
        ok = lam > 0
        if np.any(ok):
            lamo = lam[ok]
            mode = (a * m0 / v0 + (1.0 - a) * mk[ok] / (sk[ok] ** 2)) / lamo
            width = 1.0 / np.sqrt(lamo)
            hmax = a * (-0.5 * (mode - m0) ** 2 / v0 - 0.5 * math.log(v0)) + (1.0 - a) * (
                lwk[ok] - 0.5 * (mode - mk[ok]) ** 2 / sk[ok] ** 2 - np.log(sk[ok])
            )
            logmass = hmax - np.log(np.sqrt(lamo))
            order = np.argsort(logmass)
            pick = order[:4] if a > 1.0 else order[-4:]
            lo = min(lo, float(np.min(mode[pick] - 8.0 * width[pick])))
            hi = max(hi, float(np.max(mode[pick] + 8.0 * width[pick])))
    if pilot and a != 1.0:
        x = np.linspace(lo, hi, n_pilot)
        lp = _log_mix_pdf(x, lwt, mt, st)
        lq = _log_mix_pdf(x, lwk, mk, sk)
        g = a * lp + (1.0 - a) * lq
        keep = np.flatnonzero(g >= np.max(g) - 40.0)
        i0, i1 = max(int(keep[0]) - 1, 0), min(int(keep[-1]) + 1, x.size - 1)
        lo, hi = float(x[i0]), float(x[i1])
    if not hi > lo:
        hi = lo + 1.0
    e = np.linspace(lo, hi, n_bins + 1)
    return np.asarray(e[np.concatenate([[True], np.diff(e) > 0])], dtype=np.float64)


def _log_mix_pdf(
    x: NDArray[np.float64],
    lw: NDArray[np.float64],
    m: NDArray[np.float64],
    sd: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Log-density (up to the constant -log(2 pi)/2) of a 1-D mixture at points ``x``."""
    y = (lw - np.log(sd))[:, None] - 0.5 * ((x[None, :] - m[:, None]) / sd[:, None]) ** 2
    top = np.max(y, axis=0)
    return np.asarray(top + np.log(np.sum(np.exp(y - top[None, :]), axis=0)), dtype=np.float64)


def _proxy_value(
    target: tuple[Any, Any, Any],
    comps: tuple[Any, Any, Any],
    edges: NDArray[np.float64],
    a: float,
) -> float:
    """Quantised divergence in plain floating point (no enclosure): ranks directions only."""

    def masses(lw: Any, m: Any, sd: Any) -> NDArray[np.float64]:
        z = (edges[None, :] - m[:, None]) / sd[:, None]
        F = special.ndtr(np.minimum(z, 0.0))
        S = special.ndtr(-np.maximum(z, 0.0))
        pos = z > 0
        cdf = np.where(pos, 1.0 - S, F)
        mid = np.diff(cdf, axis=1)
        mid = np.where(pos[:, :-1], S[:, :-1] - S[:, 1:], mid)
        cells = np.concatenate(
            [cdf[:, :1], mid, np.where(pos[:, -1:], S[:, -1:], 1.0 - F[:, -1:])], axis=1
        )
        w = np.exp(lw - np.max(lw))
        return np.asarray(np.maximum((w / w.sum()) @ cells, 1e-300), dtype=np.float64)

    P = masses(*target)
    Q = masses(*comps)
    if a == 1.0:
        return float(np.sum(P * (np.log(P) - np.log(Q))))
    t = a * np.log(P) + (1.0 - a) * np.log(Q)
    top = float(np.max(t))
    return (top + math.log(float(np.sum(np.exp(t - top))))) / (a - 1.0)


class _Projector:
    """Evaluates the quantised bound along directions.

    Ranking values (``proxy=True``) and the pilot that places the cell edges use a
    subsample of at most 400 components (the 200 with the largest ``score`` and 200 drawn at
    random, reweighted to the mass they stand for): both are heuristics. The rigorous value
    always uses every component.
    """

    _SUB = 400

    def __init__(
        self,
        target: _Arrays,
        comps: _Arrays,
        a: float,
        score: NDArray[np.float64] | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.t, self.c, self.a = target, comps, a
        self.evaluations = 0
        self.sub = comps
        if comps.n > self._SUB and score is not None and rng is not None:
            half = self._SUB // 2
            order = np.argsort(-score)
            top, rest = order[:half], order[half:]
            pick = rng.choice(rest, size=half, replace=False)
            w = np.exp(comps.log_w)
            scale = float(np.sum(w[rest])) / float(np.sum(w[pick]))
            idx = np.concatenate([top, pick])
            lw = np.concatenate([comps.log_w[top], comps.log_w[pick] + math.log(scale)])
            self.sub = _Arrays(
                lw - special.logsumexp(lw),
                comps.means[idx],
                None if comps.var is None else comps.var[idx],
                comps.cov[idx],
            )

    def params(self, u: NDArray[np.float64], sub: bool = False) -> tuple[Any, Any]:
        c = self.sub if sub else self.c
        mt, st = _project(u, self.t.means, self.t.var, self.t.cov)
        mk, sk = _project(u, c.means, c.var, c.cov)
        return (self.t.log_w, mt, st), (c.log_w, mk, sk)

    def value(
        self, u: NDArray[np.float64], n_bins: int, pilot: bool = False, proxy: bool = False
    ) -> float:
        nu = float(np.linalg.norm(u))
        if not nu > 0 or not math.isfinite(nu):
            return 0.0
        u = u / nu
        (lwt, mt, st), (lws, ms, ss) = self.params(u, sub=True)
        edges = _edges(
            mt, st, lwt, ms, ss, lws, self.a, n_bins, pilot or proxy, 48 if proxy else 96
        )
        self.evaluations += 1
        if proxy:  # ranking: the better of pilot-fitted and target-centred cells
            centred = np.linspace(
                float(np.min(mt - 6.0 * st)), float(np.max(mt + 6.0 * st)), n_bins + 1
            )
            return max(
                _proxy_value((lwt, mt, st), (lws, ms, ss), edges, self.a),
                _proxy_value((lwt, mt, st), (lws, ms, ss), centred, self.a),
            )
        _, (lwk, mk, sk) = self.params(u)
        return _quantized_lower((lwt, mt, st), (lwk, mk, sk), edges, self.a)

    def proxy_pair(self, u: NDArray[np.float64], n_bins: int) -> tuple[float, float]:
        """Plain-float values on pilot-fitted and on target-centred cells (subsample)."""
        u = u / float(np.linalg.norm(u))
        (lwt, mt, st), (lws, ms, ss) = self.params(u, sub=True)
        edges = _edges(mt, st, lwt, ms, ss, lws, self.a, n_bins, True)
        centred = np.linspace(
            float(np.min(mt - 6.0 * st)), float(np.max(mt + 6.0 * st)), n_bins + 1
        )
        return (
            _proxy_value((lwt, mt, st), (lws, ms, ss), edges, self.a),
            _proxy_value((lwt, mt, st), (lws, ms, ss), centred, self.a),
        )

    def centred(self, u: NDArray[np.float64], n_bins: int) -> float:
        """The rigorous value with cells uniform on the projected target's +- 6 sd."""
        u = u / float(np.linalg.norm(u))
        (lwt, mt, st), (lwk, mk, sk) = self.params(u)
        edges = np.linspace(float(np.min(mt - 6.0 * st)), float(np.max(mt + 6.0 * st)), n_bins + 1)
        self.evaluations += 1
        return _quantized_lower((lwt, mt, st), (lwk, mk, sk), edges, self.a)

    def infinite(self, u: NDArray[np.float64]) -> bool:
        r"""Projected divergence certified infinite: every component has :math:`\alpha
        s_k^2 < (\alpha-1)s_P^2` with a relative margin of 1e-9 (Gaussian target only).

        Then :math:`\Lambda_k = \alpha/s_P^2 - (\alpha-1)/s_k^2 < 0` for all k and
        :math:`p^\alpha\Phi^{1-\alpha} \ge K^{1-\alpha}\min_k e^{h_k}` with every
        :math:`h_k` a strictly convex quadratic: not integrable.
        """
        a = self.a
        if a <= 1.0 or self.t.n != 1:
            return False
        nu = float(np.linalg.norm(u))
        if not nu > 0:
            return False
        u = u / nu
        _, st = _project(u, self.t.means, self.t.var, self.t.cov)
        _, sk = _project(u, self.c.means, self.c.var, self.c.cov)
        vp, vk = float(st[0]) ** 2, sk * sk
        return bool(np.all(a * vk < (a - 1.0) * vp * (1.0 - 1e-9)))


def _candidate_directions(
    p_mean: NDArray[np.float64],
    p_cov: NDArray[np.float64],
    comps: _Arrays,
    score: NDArray[np.float64],
    a: float,
    n_random: int,
    rng: np.random.Generator,
) -> list[NDArray[np.float64]]:
    """Coordinate axes, mean gaps, generalised eigenvectors, Fisher directions, random ones."""
    from scipy.linalg import eigh

    d = p_mean.shape[0]
    dirs: list[NDArray[np.float64]] = [np.eye(d)[i] for i in range(d)]
    w = np.exp(comps.log_w)
    mix_mean = w @ comps.means
    gap = comps.means - mix_mean
    mix_cov = np.einsum("k,kij->ij", w, comps.cov) + np.einsum("k,ki,kj->ij", w, gap, gap)
    dirs.append(p_mean - mix_mean)
    top = np.argsort(-score)[: min(3, comps.n)]
    for k in top:
        dirs.append(p_mean - comps.means[k])
        try:
            dirs.append(np.linalg.solve(comps.cov[k] + p_cov, p_mean - comps.means[k]))
            lam, vec = eigh(p_cov, comps.cov[k])
            dirs.extend([vec[:, 0], vec[:, -1]])
        except (np.linalg.LinAlgError, ValueError):  # pragma: no cover - SPD inputs
            pass
    for B in (mix_cov, (a - 1.0) * p_cov - a * comps.cov[top[0]] if a > 1.0 else None):
        if B is None:
            continue
        try:
            if B is mix_cov:
                lam, vec = eigh(p_cov, B)
            else:
                lam, vec = np.linalg.eigh(B)
            dirs.extend([vec[:, 0], vec[:, -1]])
        except (np.linalg.LinAlgError, ValueError):  # pragma: no cover
            pass
    if d > 1 and n_random > 0:
        dirs.extend(list(rng.standard_normal((n_random, d))))
    out = []
    for u in dirs:
        nu = float(np.linalg.norm(u))
        if nu > 0 and math.isfinite(nu):
            out.append(np.asarray(u, dtype=np.float64) / nu)
    return out


def _target_arrays(p: Gaussian | GaussianMixture) -> _Arrays:
    return _arrays(p)


def projection_lower_bound(
    p: Gaussian | GaussianMixture,
    mixture: GaussianMixture | Gaussian,
    alpha: float,
    *,
    directions: Any = None,
    n_bins: int = 256,
    n_coarse: int = 24,
    n_random: int = 8,
    refine: int = 12,
    seed: int = 20261217,
) -> ProjectionBound:
    r"""Certified lower bound on :math:`D_\alpha(P\|\Phi)` by data processing (any dimension).

    .. math::
        D_\alpha(P\|\Phi) \ge \max_u D_\alpha\bigl((P u^{-1})(c)\,\big\|\,(\Phi u^{-1})(c)\bigr)_{c}

    over unit vectors :math:`u` and a partition of the line into ``n_bins`` uniform cells
    plus the two tails (module docstring: data processing through :math:`x \mapsto u^\top x`
    and then through the cell index; valid for every :math:`\alpha > 0` and KL; tails are
    cells, so nothing is truncated). The projections are 1-D Gaussian (mixtures), the cell
    masses differences of Gaussian CDFs enclosed with their rounding error
    (:func:`_log_cell_intervals`); the reported value is the lower end of the enclosure.

    Search (heuristic; every direction gives a valid bound): the coordinate axes, the gap
    to the mixture mean, for the three components with the largest :math:`\beta_k
    e^{-D_\alpha(P\|Q_k)}` the mean gap, the Fisher direction
    :math:`(\Sigma_P+\Sigma_k)^{-1}(\mu_P-\mu_k)` and the extreme generalised eigenvectors of
    :math:`(\Sigma_P, \Sigma_k)`, those of :math:`(\Sigma_P, \mathrm{Cov}\,\Phi)`, and
    ``n_random`` fixed-seed random directions are ranked with ``n_coarse`` cells; the best is
    improved by ``refine`` random perturbations (scales 0.5 to 0.02), and the best two are
    evaluated with ``n_bins`` cells, the edges fitted to the projected log-integrand.

    For :math:`\alpha > 1` a direction in which every projected component is narrower than
    :math:`\sqrt{(\alpha-1)/\alpha}` times the projected target certifies
    :math:`D = \infty` (:meth:`_Projector.infinite`).

    Parameters
    ----------
    p : Gaussian or GaussianMixture
        Target (a mixture target is allowed: its projection is a 1-D mixture).
    mixture : GaussianMixture or Gaussian
        Behaviour :math:`\Phi`.
    alpha : float
        Order > 0 (1 is KL).
    directions : array_like, shape (n, d), optional
        Extra candidate directions.
    n_bins, n_coarse : int
        Cells of the final and of the ranking quantisation.
    n_random, refine : int
        Random candidate directions and refinement steps.
    seed : int
        Seed of the search (results are deterministic).

    Returns
    -------
    ProjectionBound

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian([0.0, 0.0], [1.0, 1.0])
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian([2.0, 0.0], [1.0, 1.0]),
    ...                                    Gaussian([-2.0, 0.0], [1.0, 1.0])])
    >>> b = projection_lower_bound(p, phi, 2.0)
    >>> print(round(b.D, 3), abs(b.direction.round(3)).tolist())
    1.32 [1.0, 0.0]
    """
    a = check_alpha(alpha)
    if not isinstance(p, (Gaussian, GaussianMixture)):
        raise TypeError(f"p must be a Gaussian or a GaussianMixture, got {type(p).__name__}")
    if not isinstance(mixture, (Gaussian, GaussianMixture)):
        raise TypeError(
            f"mixture must be a GaussianMixture or a Gaussian, got {type(mixture).__name__}"
        )
    if p.dim != mixture.dim:
        raise ValueError(
            f"p has dimension {p.dim} but mixture has dimension {mixture.dim}; they must match"
        )
    for name, v, lo in (("n_bins", n_bins, 2), ("n_coarse", n_coarse, 2)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
    for name, v in (("n_random", n_random), ("refine", refine)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{name} must be a non-negative integer, got {v!r}")
    return _projection(
        p,
        _arrays(mixture),
        a,
        directions,
        int(n_bins),
        int(n_coarse),
        int(n_random),
        int(refine),
        seed,
        score=None,
    )


def _projection(
    p: Gaussian | GaussianMixture,
    comps: _Arrays,
    a: float,
    directions: Any,
    n_bins: int,
    n_coarse: int,
    n_random: int,
    refine: int,
    seed: int,
    score: NDArray[np.float64] | None,
) -> ProjectionBound:
    target = _target_arrays(p)
    d = p.dim
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    if d == 1:
        proj = _Projector(target, comps, a, comps.log_w if score is None else score, rng)
        u = np.ones(1)
        if proj.infinite(u):
            return ProjectionBound(math.inf, u, n_bins, 0, True)
        n_eff = _bins_for(n_bins, comps.n)
        D = max(proj.value(u, n_eff, pilot=True), proj.centred(u, n_eff))
        return ProjectionBound(D, u, n_eff, proj.evaluations, False)
    w = np.exp(target.log_w)
    p_mean = w @ target.means
    gap = target.means - p_mean
    p_cov = np.einsum("k,kij->ij", w, target.cov) + np.einsum("k,ki,kj->ij", w, gap, gap)
    if score is None:
        score = comps.log_w - np.sum((comps.means - p_mean) ** 2, axis=1) / (
            np.trace(p_cov) / d + np.einsum("kii->k", comps.cov) / d
        )
    proj = _Projector(target, comps, a, score, rng)
    cands = _candidate_directions(p_mean, p_cov, comps, score, a, n_random, rng)
    if directions is not None:
        extra = np.atleast_2d(np.asarray(directions, dtype=np.float64))
        if extra.shape[1] != d or not np.all(np.isfinite(extra)):
            raise ValueError(f"directions must be finite with shape (n, {d}), got {extra.shape}")
        cands.extend(list(extra))
    for u in cands:
        if proj.infinite(u):
            return ProjectionBound(math.inf, u / np.linalg.norm(u), n_bins, proj.evaluations, True)
    vals = [proj.value(u, n_coarse, proxy=True) for u in cands]
    order = np.argsort(vals)[::-1]
    best_u, best_v = cands[int(order[0])], float(vals[int(order[0])])
    scales = np.geomspace(0.5, 0.02, max(refine, 1))
    for sc in scales[:refine]:
        trial = best_u + sc * rng.standard_normal(d)
        v = proj.value(trial, n_coarse, proxy=True)
        if v > best_v:
            best_u, best_v = trial / np.linalg.norm(trial), v
    n_eff = _bins_for(n_bins, comps.n)
    if comps.n > 1000:  # one rigorous evaluation: the cell layout the proxy prefers
        pil, cen = proj.proxy_pair(best_u, n_eff)
        D = proj.centred(best_u, n_eff) if cen > pil else proj.value(best_u, n_eff, pilot=True)
    else:
        D = max(proj.value(best_u, n_eff, pilot=True), proj.centred(best_u, n_eff))
    u = best_u
    return ProjectionBound(float(D), u / np.linalg.norm(u), n_eff, proj.evaluations, False)


def _bins_for(n_bins: int, k: int) -> int:
    """Cells of the final quantisation: ``n_bins``, but at most ``max(64, 4e5 / K)``
    (the kernel costs ``K * n_bins`` Gaussian tails)."""
    return int(min(n_bins, max(64, 400_000 // max(k, 1))))


# ----------------------------------------------------------------------------- closed forms
_ORDERS = (0.05, 0.2, 0.5, 0.8, 0.95)


def _component_lower(
    p: Gaussian, comps: _Arrays, a: float, rtol: float = _CLOSED_FORM_RTOL
) -> float:
    orders = [b for b in _ORDERS if b < min(a, 1.0)] + ([a] if a < 1.0 else [])
    best = 0.0
    for b in orders:
        Dk = _component_divergences(p, comps, b)
        # (1/(b-1)) log sum_k beta_k^(1-b) exp((b-1) D_k), in log space, rounded down
        terms = (1.0 - b) * comps.log_w - (1.0 - b) * Dk
        top = float(np.max(terms))
        lse = top + math.log(float(np.sum(np.exp(terms - top))))
        lse += (comps.n + 2.0) * _EPS + _ULP * (1.0 + float(np.max(np.abs(terms))))
        val = -lse / (1.0 - b)
        val -= _ULP * (1.0 + abs(val)) + rtol * (1.0 + abs(val))  # renyi_divergence rounding
        best = max(best, val)
    return best


def _closed_form_rtol(target: _Arrays, comps: _Arrays, a: float) -> float:
    r"""Relative allowance for the floating-point error of the Gaussian closed forms.

    ``renyi_divergence`` (Cholesky, triangular solves, SVD) loses about
    :math:`\epsilon\kappa` relative, :math:`\kappa` the condition number of the covariances
    it factorises: measured 1e-9 relative at :math:`\kappa = 10^8` (review H11,
    docs/handoff/issue-13-H11-review.md, B1'/B3). Allowance: :math:`\max(10^{-12},
    8 d\epsilon\kappa)` with :math:`\kappa` the largest of :math:`\mathrm{cond}(\Sigma_P)`,
    :math:`\mathrm{cond}(\Sigma_k)` and, for :math:`\alpha > 1`, the cancellation ratio
    :math:`\lambda_{\max}(\alpha\Sigma_k + (\alpha-1)\Sigma_P)/\lambda_{\min}(\Sigma_\alpha)`
    over the finite components (for :math:`\beta \le 1`, :math:`\Sigma_\beta` is a convex
    combination, whose condition is at most the larger of the two).
    """
    d = comps.cov.shape[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        ev = np.concatenate([np.linalg.eigvalsh(target.cov), np.linalg.eigvalsh(comps.cov)])
        kappa = float(np.max(ev[:, -1] / ev[:, 0]))
        if a > 1.0:
            for S in target.cov:
                lo = np.linalg.eigvalsh(a * comps.cov - (a - 1.0) * S[None])[:, 0]
                hi = np.linalg.eigvalsh(a * comps.cov + (a - 1.0) * S[None])[:, -1]
                fin = lo > 0.0
                if np.any(fin):
                    kappa = max(kappa, float(np.max(hi[fin] / lo[fin])))
    if not kappa < 1.0 / _EPS:  # inf, NaN or beyond double precision
        kappa = 1.0 / _EPS
    return float(max(_CLOSED_FORM_RTOL, 8.0 * d * _EPS * kappa))


def component_lower_bound(p: Gaussian, mixture: GaussianMixture | Gaussian, alpha: float) -> float:
    r"""Closed-form lower bound from the component divergences (all :math:`\alpha > 0`).

    .. math::
        D_\alpha(P\|\Phi) \ge \max_{\beta \in B,\ \beta \le \min(\alpha, 1),\ \beta < 1}
        \frac{-1}{1-\beta}\log\sum_k \beta_k^{1-\beta} e^{-(1-\beta)D_\beta(P\|Q_k)} .

    Proof. For :math:`\beta \in (0, 1)` the map :math:`t \mapsto t^{1-\beta}` is concave with
    value 0 at 0, hence subadditive: :math:`\Phi^{1-\beta} = (\sum_k\beta_kq_k)^{1-\beta}
    \le \sum_k\beta_k^{1-\beta}q_k^{1-\beta}`. Integrating against :math:`p^\beta`,
    :math:`\int p^\beta\Phi^{1-\beta} \le \sum_k\beta_k^{1-\beta}e^{(\beta-1)D_\beta(P\|Q_k)}`,
    and :math:`1/(\beta-1) < 0` reverses it into the bound on :math:`D_\beta(P\|\Phi)`.
    Rényi divergences are non-decreasing in the order (van Erven and Harremoës 2014, Thm 3),
    so :math:`D_\alpha \ge D_\beta` for :math:`\beta \le \alpha`. ``B`` is
    {0.05, 0.2, 0.5, 0.8, 0.95} plus :math:`\alpha` itself when
    :math:`\alpha < 1`. It is exact for one component at :math:`\alpha < 1` and loses at most
    :math:`\log(\sum_k\beta_k^{1-\beta})/(1-\beta) \le \log K` otherwise: strong when the
    components are far from each other, weak for many overlapping ones.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian([0.0], [1.0])
    >>> phi = GaussianMixture([0.5, 0.5], [Gaussian([6.0], [1.0]), Gaussian([-6.0], [1.0])])
    >>> print(round(component_lower_bound(p, phi, 2.0), 3))
    11.627
    """
    if not isinstance(p, Gaussian):
        raise TypeError(f"p must be a Gaussian, got {type(p).__name__}")
    a = check_alpha(alpha)
    if p.dim != mixture.dim:
        raise ValueError(
            f"p has dimension {p.dim} but mixture has dimension {mixture.dim}; they must match"
        )
    return _component_lower(p, _arrays(mixture), a)


def _kl_jensen(p: Gaussian, comps: _Arrays) -> float:
    d = p.dim
    ent = 0.5 * (d * (1.0 + _LOG_2PI) + p.logdet)
    # log N(mu_P; mu_k, Sigma_P + Sigma_k)
    if comps.var is not None and p.is_diagonal:
        v = comps.var + p.variances[None, :]
        g = comps.means - p.mean[None, :]
        lz = -0.5 * (np.sum(g * g / v, axis=1) + np.sum(np.log(v), axis=1) + d * _LOG_2PI)
    else:
        S = comps.cov + p.cov[None]
        L = np.linalg.cholesky(S)
        g = (p.mean[None, :] - comps.means)[:, :, None]
        y = np.linalg.solve(L, g)[:, :, 0]
        lz = -0.5 * (
            np.sum(y * y, axis=1)
            + 2.0 * np.sum(np.log(np.diagonal(L, axis1=1, axis2=2)), axis=1)
            + d * _LOG_2PI
        )
    terms = comps.log_w + lz
    top = float(np.max(terms))
    lse = top + math.log(float(np.sum(np.exp(terms - top))))
    val = -ent - lse
    scale = abs(ent) + abs(lse) + 1.0
    return max(0.0, val - 1e-12 * scale - (comps.n + 2.0) * _EPS * scale)


def kl_jensen_lower_bound(p: Gaussian, mixture: GaussianMixture | Gaussian) -> float:
    r"""Closed-form lower bound on :math:`\mathrm{KL}(P\|\Phi)`, hence on :math:`D_\alpha` for :math:`\alpha \ge 1`.

    .. math::
        D_\alpha(P\|\Phi) \ge \mathrm{KL}(P\|\Phi) \ge -H(P) -
        \log\sum_k\beta_k\,\mathcal N(\mu_P;\ \mu_k,\ \Sigma_P+\Sigma_k)\qquad(\alpha \ge 1).

    Proof. :math:`\mathrm{KL}(P\|\Phi) = -H(P) - \int p\log\Phi` and, :math:`\log` being
    concave and :math:`p` a density, :math:`\int p\log\Phi \le \log\int p\,\Phi = \log\sum_k
    \beta_k\int p\,q_k`, with :math:`\int p\,q_k = \mathcal N(\mu_P; \mu_k, \Sigma_P+\Sigma_k)`
    (Durrieu, Thiran and Kelly 2012). :math:`D_\alpha \ge \mathrm{KL}` for
    :math:`\alpha \ge 1` by monotonicity in the order. **Not valid for** :math:`\alpha < 1`
    (:func:`renyi_bracket` uses it only for :math:`\alpha \ge 1`). It is never positive for
    :math:`P` equal to a component (it gives :math:`\tfrac d2\log(2/e) < 0`, clipped to 0): a
    bound for well-separated targets.

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian
    >>> print(round(kl_jensen_lower_bound(Gaussian([0.0], [1.0]), Gaussian([5.0], [1.0])), 3))
    6.097
    """
    if not isinstance(p, Gaussian):
        raise TypeError(f"p must be a Gaussian, got {type(p).__name__}")
    if p.dim != mixture.dim:
        raise ValueError(
            f"p has dimension {p.dim} but mixture has dimension {mixture.dim}; they must match"
        )
    return _kl_jensen(p, _arrays(mixture))


# ----------------------------------------------------------------------------- bracket
def renyi_bracket(
    p: Gaussian | GaussianMixture,
    mixture: GaussianMixture | Gaussian,
    alpha: float,
    *,
    variational: bool | None = None,
    n_bins: int = 256,
    n_random: int = 8,
    refine: int = 12,
    seed: int = 20261217,
    cell_budget: int = 65536,
) -> RenyiBracket:
    r"""Certified bracket :math:`[\,\mathrm{lower}, \mathrm{upper}\,] \ni D_\alpha(P\|\Phi)` (nats).

    Upper end: the harmonic-mean bound (seed Thm 5.1.1, eq. (5.3); valid for every
    :math:`\alpha > 0`, see :func:`mis_theory.mixture.harmonic_mean_bound`) and the
    variational bound (seed Lemma A.0.1, :func:`mis_theory.mixture.variational_bound`).
    For a **Gaussian** target the Lemma A.0.1 family has :math:`L = 1`, so
    :math:`\psi_{1k} = \beta_k` is forced and the objective
    :math:`\sum_k c_k\phi_k^\alpha\beta_k^{1-\alpha}` is minimised over the simplex
    (maximised for :math:`\alpha < 1`) by (A.71), :math:`\phi_k \propto \beta_k/d_k`, whose
    value is exactly the harmonic bound: the two coincide, and the variational program is
    only solved (cvxpy) when ``variational=True`` or, for ``None``, for a mixture target with
    at most 40 x 40 components. The upper end is widened by ``rtol (1 + D)`` for the rounding
    of the closed forms, ``rtol = max(1e-12, 8 d eps kappa)`` (:func:`_closed_form_rtol`;
    ``harmonic`` keeps the raw value). Lower end: the best of :func:`projection_lower_bound`,
    :func:`component_lower_bound`, :func:`kl_jensen_lower_bound` (:math:`\alpha \ge 1`
    only), and the exact value when :math:`\Phi` has one distinct component (then the
    harmonic bound is exact as well). All hold for :math:`\alpha < 1` and for KL
    (:math:`\alpha = 1`) with the same direction of the inequalities (each function's
    docstring proves it).

    Parameters
    ----------
    p : Gaussian or GaussianMixture
        Target :math:`P` (a mixture target gets the projection bound and the convexity +
        harmonic / variational upper bounds).
    mixture : GaussianMixture or Gaussian
        Behaviour :math:`\Phi = \sum_k\beta_kQ_k` (identical components are merged).
    alpha : float
        Order > 0; 1 is KL.
    variational : bool, optional
        Force (``True``) or skip (``False``) the cvxpy variational bound.
    n_bins, n_random, refine, seed
        Passed to :func:`projection_lower_bound`.
    cell_budget : int
        Boxes of the product quantisation (:func:`_product_lower`, diagonal families in
        d >= 2; 0 switches it off).

    Returns
    -------
    RenyiBracket

    Examples
    --------
    >>> from mis_theory.distributions import Gaussian, GaussianMixture
    >>> p = Gaussian([0.0, 0.0], [1.0, 1.0])
    >>> phi = GaussianMixture([0.3, 0.7], [Gaussian([1.0, 0.0], [1.0, 1.0]),
    ...                                    Gaussian([-1.0, 0.5], [1.5, 1.0])])
    >>> b = renyi_bracket(p, phi, 2.0)
    >>> print(round(b.lower, 4), round(b.upper, 4), b.lower_method, b.upper_method)
    0.3657 0.8625 product harmonic
    """
    from mis_theory import mixture as mx

    a = check_alpha(alpha)
    if not isinstance(p, (Gaussian, GaussianMixture)):
        raise TypeError(f"p must be a Gaussian or a GaussianMixture, got {type(p).__name__}")
    if not isinstance(mixture, (Gaussian, GaussianMixture)):
        raise TypeError(
            f"mixture must be a GaussianMixture or a Gaussian, got {type(mixture).__name__}"
        )
    if p.dim != mixture.dim:
        raise ValueError(
            f"p has dimension {p.dim} but mixture has dimension {mixture.dim}; they must match"
        )
    if variational is not None and not isinstance(variational, bool):
        raise TypeError(f"variational must be True, False or None, got {variational!r}")
    comps = _arrays(mixture)
    rtol = _closed_form_rtol(_arrays(p), comps, a)  # closed-form rounding (review H11)
    lowers: dict[str, float] = {"zero": 0.0}
    var_D: float | None = None
    direction = None
    if isinstance(p, Gaussian):
        Dk = _component_divergences(p, comps, a)
        with np.errstate(divide="ignore"):
            harm = float(mx.log_harmonic_mean_bound(Dk, np.exp(comps.log_w)))
        if comps.n == 1:
            D0 = float(Dk[0])
            slack = rtol * (1.0 + D0) if math.isfinite(D0) else 0.0
            return RenyiBracket(
                lower=max(0.0, D0 - slack),
                upper=D0 + slack,
                lower_method="exact",
                upper_method="exact",
                width=D0 + slack - max(0.0, D0 - slack) if math.isfinite(D0) else 0.0,
                alpha=a,
                harmonic=harm,
                lower_bounds={"exact": float(Dk[0])},
                n_components=1,
            )
        score = np.where(np.isfinite(Dk), comps.log_w - Dk, -np.inf)
        if not np.any(np.isfinite(score)):
            score = comps.log_w.copy()
        lowers["component"] = _component_lower(p, comps, a, rtol)
        if a >= 1.0:
            lowers["kl-jensen"] = _kl_jensen(p, comps)
        if variational:
            var_D = float(mx.variational_bound(p, mixture, a).D)
        if p.dim >= 2 and p.is_diagonal and comps.var is not None and cell_budget > 0:
            lowers["product"] = max(
                _product_lower(p, comps, a, cell_budget),
                _product_lower(p, comps, a, cell_budget, centred=True),
            )
    else:
        harm = float(mx.mixture_harmonic_bound(p, mixture, a))
        score = None
        L = sum(1 for w in p.weights if w > 0)
        if variational or (variational is None and L * comps.n <= 1600):
            var_D = float(mx.variational_bound(p, mixture, a).D)
    pb = _projection(p, comps, a, None, n_bins, 24, n_random, refine, seed, score)
    lowers["projection"] = pb.D
    direction = pb.direction
    lower_method = max(lowers, key=lambda k: lowers[k])
    lower = lowers[lower_method]
    upper, upper_method = harm, "harmonic"
    if var_D is not None and var_D < harm * (1.0 - 1e-12) - 1e-300:
        upper, upper_method = var_D, "variational"
    if math.isfinite(upper):  # rounding of the closed forms the upper bounds are made of
        upper += rtol * (1.0 + upper)
    if lower > upper:  # cannot happen for correct bounds; refuse to return a wrong bracket
        raise RuntimeError(
            f"internal error: lower bound {lower!r} ({lower_method}) exceeds upper bound "
            f"{upper!r} ({upper_method}); please report this case"
        )
    if math.isinf(lower):
        width = 0.0
    else:
        width = upper - lower
    return RenyiBracket(
        lower=float(lower),
        upper=float(upper),
        lower_method=lower_method,
        upper_method=upper_method,
        width=float(width),
        alpha=a,
        harmonic=harm,
        variational=var_D,
        lower_bounds=lowers,
        direction=direction,
        n_components=comps.n,
    )
