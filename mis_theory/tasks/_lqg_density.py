"""Deterministic numerics behind :mod:`mis_theory.tasks.lqg` (1-D clipped LQG).

Two pieces live here:

* :func:`expected_return_1d` -- the exact expected discounted return :math:`J(\\theta)` of the
  clipped one-dimensional LQG under the deterministic policy ``a = clip(theta * s)``, by
  propagating the law of the state through the horizon (Nystrom discretisation of the
  Chapman-Kolmogorov equation with composite Gauss-Legendre quadrature, atoms at the clipping
  bounds carried explicitly);
* :class:`PiecewiseChebyshev` -- an adaptive piecewise Chebyshev interpolant of a function that
  is analytic between known kinks; it is how :math:`J(\\theta)` is cached over a range of
  :math:`\\theta` so that many arm means cost a few milliseconds.

Neither is public API: :class:`mis_theory.tasks.lqg.LQG` is.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mis_theory._lazy import LazyModule

# scipy.fft and scipy.special cost ~0.2 s to import, and a cached arm-means table needs neither
_fft: Any = LazyModule("scipy.fft")
_special: Any = LazyModule("scipy.special")

__all__ = [
    "Scalar1D",
    "gauss_legendre_panels",
    "expected_return_1d",
    "expected_costs_1d",
    "PiecewiseChebyshev",
]

_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
_KERNEL_CUTOFF = 10.0  # noise standard deviations beyond which the kernel is set to 0


@dataclass(frozen=True)
class Scalar1D:
    """Scalar parameters of a one-dimensional clipped LQG (see :class:`~mis_theory.tasks.lqg.LQG`)."""

    a: float
    b: float
    q: float
    r: float
    gamma: float
    horizon: int
    noise_std: float
    state_bound: float
    action_bound: float
    s0_low: float
    s0_high: float


@functools.lru_cache(maxsize=64)
def _leggauss(order: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return np.polynomial.legendre.leggauss(order)


def gauss_legendre_panels(
    lo: float,
    hi: float,
    breaks: Sequence[float],
    width: float | Callable[[float, float], float],
    order: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Composite Gauss-Legendre rule on ``[lo, hi]``.

    The interval is first cut at every break point strictly inside it (the kinks of the
    integrand), then every piece is cut into equal panels of width at most ``width``, and each
    panel gets an ``order``-point Gauss-Legendre rule. ``width`` may be a callable
    ``width(left, right)`` giving the largest panel width of the piece ``[left, right]``.

    Returns
    -------
    nodes, weights : ndarray
        Both of shape ``(n,)``; ``sum(weights) == hi - lo`` up to rounding.
    """
    cuts = sorted({float(lo), float(hi), *(float(b) for b in breaks if lo < b < hi)})
    xg, wg = _leggauss(order)
    nodes = []
    weights = []
    for left, right in zip(cuts[:-1], cuts[1:], strict=True):
        w_piece = width(left, right) if callable(width) else width
        n_panels = max(1, math.ceil((right - left) / w_piece))
        edges = np.linspace(left, right, n_panels + 1)
        centre = 0.5 * (edges[:-1] + edges[1:])
        half = 0.5 * (edges[1:] - edges[:-1])
        nodes.append((centre[:, None] + half[:, None] * xg[None, :]).ravel())
        weights.append((half[:, None] * wg[None, :]).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


def _kinks_in_state(theta: float, p: Scalar1D) -> list[float]:
    """States where ``|theta * s|`` reaches the action bound (kinks of the dynamics and cost)."""
    if theta == 0.0 or math.isinf(p.action_bound):
        return []
    s_star = p.action_bound / abs(theta)
    return [-s_star, s_star]


def expected_costs_1d(
    theta: float, p: Scalar1D, *, kappa: float = 4.0, order: int = 10
) -> NDArray[np.float64]:
    """Exact expected per-step costs :math:`E[c(s_h, a_h)]`, ``h = 0..H-1`` (undiscounted).

    The law of the clipped state :math:`s_h` (``h >= 1``) is a density :math:`f_h` on
    :math:`(-S, S)` plus two atoms :math:`p_h^{\\pm}` at :math:`\\pm S`. With the
    pre-noise map :math:`m(s) = a s + b\\,\\mathrm{clip}(\\theta s, -U, U)` and
    :math:`\\varphi_\\sigma` the noise density,

    .. math::

        f_{h+1}(y) = \\int_{-S}^{S} f_h(s)\\,\\varphi_\\sigma(y - m(s))\\,ds
            + p_h^{+}\\varphi_\\sigma(y - m(S)) + p_h^{-}\\varphi_\\sigma(y - m(-S)),
            \\qquad |y| < S,

        p_{h+1}^{+} = \\int_{-S}^{S} f_h(s)\\,\\Phi\\!\\left(\\tfrac{m(s) - S}{\\sigma}\\right)ds
            + p_h^{+}\\Phi\\!\\left(\\tfrac{m(S) - S}{\\sigma}\\right)
            + p_h^{-}\\Phi\\!\\left(\\tfrac{m(-S) - S}{\\sigma}\\right),

    and symmetrically for :math:`p_{h+1}^{-}`; :math:`f_0` is the uniform density of
    :math:`s_0` on ``[s0_low, s0_high]`` (no atoms). Then
    :math:`E c_h = \\int f_h c + p_h^{+} c(S) + p_h^{-} c(-S)` with
    :math:`c(s) = q s^2 + r\\,\\mathrm{clip}(\\theta s, -U, U)^2`.

    Every :math:`f_h` (``h >= 1``) is the restriction to :math:`(-S, S)` of a Gaussian
    convolution, hence analytic on the closed interval, so the integrals are discretised with a
    composite Gauss-Legendre rule (cut at the kinks :math:`s = \\pm U/|\\theta|` of :math:`m`
    and :math:`c`; on each piece the panel width is ``kappa * sigma / max(1, |m'|)`` with
    :math:`m' = a + b\\theta` where the action is not clipped and :math:`a` where it is, so
    that the Gaussian kernel, of width :math:`\\sigma/|m'|` in :math:`s`, and the densities,
    of width :math:`\\ge \\sigma`, are resolved; ``order`` nodes per panel) and :math:`f_h` is represented by its values at the nodes (Nystrom method). The
    Gaussian kernel and the atom masses (normal CDF) are evaluated in closed form. The
    convergence is spectral: at the seed's parameters the defaults agree with a rule 16 times
    finer to about 1e-11 in payoff units (tested).

    Parameters
    ----------
    theta : float
        The gain of the deterministic linear policy.
    p : Scalar1D
        Task parameters; ``noise_std > 0`` and a finite ``state_bound`` are required.
    kappa, order : float, int
        Panel width in units of the noise scale and Gauss-Legendre order per panel.

    Returns
    -------
    ndarray, shape (H,)
        :math:`E[c(s_h, a_h)]` for ``h = 0, ..., H-1``.
    """
    a, b, q, r = p.a, p.b, p.q, p.r
    sig, big_s, big_u = p.noise_std, p.state_bound, p.action_bound
    breaks = _kinks_in_state(theta, p)
    inner_slope = abs(a + b * theta)
    s_star = breaks[1] if breaks else math.inf

    def width(left: float, right: float) -> float:
        # slope of the pre-noise map m on the piece (a + b theta inside, a where clipped)
        mid = 0.5 * (left + right)
        slope = inner_slope if abs(mid) < s_star else abs(a)
        return kappa * sig / max(1.0, slope)

    def pre_noise(s: NDArray[np.float64] | float) -> NDArray[np.float64]:
        return a * np.asarray(s) + b * np.clip(theta * np.asarray(s), -big_u, big_u)

    def cost(s: NDArray[np.float64] | float) -> NDArray[np.float64]:
        s = np.asarray(s)
        act = np.clip(theta * s, -big_u, big_u)
        return q * s * s + r * act * act

    costs = np.empty(p.horizon)
    # step 0: uniform start on [s0_low, s0_high]
    x0, w0 = gauss_legendre_panels(p.s0_low, p.s0_high, breaks, width, order)
    mass0 = w0 / (p.s0_high - p.s0_low)
    costs[0] = float(mass0 @ cost(x0))
    if p.horizon == 1:
        return costs

    x, w = gauss_legendre_panels(-big_s, big_s, breaks, width, order)
    m_top = float(pre_noise(big_s))
    m_bot = float(pre_noise(-big_s))
    inv_sig = 1.0 / sig

    def kernel(mx: NDArray[np.float64]) -> NDArray[np.float64]:
        # K[i, j] = phi_sigma(x_i - m(x_j)), computed only where |x_i - m(x_j)| < 10 sigma
        # (the rest is below exp(-50) = 2e-22 relative and set to 0); x is sorted
        reach = _KERNEL_CUTOFF * sig
        first = np.searchsorted(x, mx - reach, side="left")
        count = np.searchsorted(x, mx + reach, side="right") - first
        cols = np.repeat(np.arange(mx.size), count)
        offsets = np.arange(cols.size) - np.repeat(np.cumsum(count) - count, count)
        rows = np.repeat(first, count) + offsets
        z = (x[rows] - mx[cols]) * inv_sig
        out = np.zeros((x.size, mx.size))
        out[rows, cols] = np.exp(-0.5 * z * z) * (_INV_SQRT_2PI * inv_sig)
        return out

    def atom_kernel(m_val: float) -> NDArray[np.float64]:
        z = (x - m_val) * inv_sig
        return np.exp(-0.5 * z * z) * (_INV_SQRT_2PI * inv_sig)

    # probabilities that the pre-clip next state falls beyond +S / -S
    def up(mx: NDArray[np.float64] | float) -> NDArray[np.float64]:
        return _special.ndtr((np.asarray(mx) - big_s) * inv_sig)

    def down(mx: NDArray[np.float64] | float) -> NDArray[np.float64]:
        return _special.ndtr((-big_s - np.asarray(mx)) * inv_sig)

    # transition 0 -> 1 (no atoms at step 0)
    mx0 = pre_noise(x0)
    dens = kernel(mx0) @ mass0
    p_top = float(mass0 @ up(mx0))
    p_bot = float(mass0 @ down(mx0))

    mx = pre_noise(x)
    big_k = kernel(mx)
    k_top, k_bot = atom_kernel(m_top), atom_kernel(m_bot)
    up_x, down_x = up(mx), down(mx)
    tt, tb = float(up(m_top)), float(up(m_bot))  # atom -> top atom
    bt, bb = float(down(m_top)), float(down(m_bot))  # atom -> bottom atom
    cx = cost(x)
    c_top, c_bot = float(cost(big_s)), float(cost(-big_s))
    for h in range(1, p.horizon):
        mass = w * dens
        costs[h] = float(mass @ cx) + p_top * c_top + p_bot * c_bot
        if h == p.horizon - 1:
            break
        dens = big_k @ mass + p_top * k_top + p_bot * k_bot
        p_top, p_bot = (
            float(mass @ up_x) + p_top * tt + p_bot * tb,
            float(mass @ down_x) + p_top * bt + p_bot * bb,
        )
    return costs


def expected_return_1d(theta: float, p: Scalar1D, *, kappa: float = 4.0, order: int = 10) -> float:
    """Exact :math:`J(\\theta) = -\\sum_{h=0}^{H-1} \\gamma^h E[c(s_h, a_h)]` (see
    :func:`expected_costs_1d`)."""
    costs = expected_costs_1d(theta, p, kappa=kappa, order=order)
    disc = p.gamma ** np.arange(p.horizon)
    return -float(disc @ costs)


# --------------------------------------------------------------------------------------------
# piecewise Chebyshev interpolation
# --------------------------------------------------------------------------------------------


def _lobatto(n: int) -> NDArray[np.float64]:
    """Chebyshev-Lobatto points ``cos(pi k / n)``, ``k = 0..n`` (descending from 1 to -1)."""
    return np.cos(np.pi * np.arange(n + 1) / n)


def _cheb_coefficients(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """Chebyshev coefficients of the interpolant through values at :func:`_lobatto` points."""
    n = values.size - 1
    coef = _fft.dct(values, type=1) / n
    coef[0] *= 0.5
    coef[-1] *= 0.5
    return coef


@dataclass
class _Piece:
    lo: float
    hi: float
    coef: NDArray[np.float64]
    error_estimate: float
    n_evaluations: int


class PiecewiseChebyshev:
    """Adaptive piecewise Chebyshev interpolant of ``func`` on ``[lo, hi]`` cut at ``kinks``.

    On each piece the interpolant through ``n + 1`` Chebyshev-Lobatto points is built for
    ``n = n_min, 2 n_min, ...`` (nested points, so every doubling only evaluates the ``n`` new
    points); the loop stops when the interpolant of degree ``n`` predicts the ``n`` new values
    within ``tol`` and the degree-``2n`` interpolant is kept. ``error_estimate`` is that
    largest discrepancy (an upper estimate of the kept interpolant's error for functions
    analytic on the piece, whose Chebyshev error decays geometrically).

    Parameters
    ----------
    func : callable
        Maps an array of points to an array of values of the same shape.
    lo, hi : float
        The covered interval.
    kinks : sequence of float
        Points where ``func`` is not smooth; pieces never straddle one.
    tol : float
        Absolute tolerance.
    n_min, n_max : int
        Smallest degree and largest degree per piece (``RuntimeError`` if not converged).
    max_piece_width : float
        Pieces wider than this are cut further (keeps degrees moderate).
    """

    def __init__(
        self,
        func: Callable[[NDArray[np.float64]], NDArray[np.float64]],
        lo: float,
        hi: float,
        kinks: Sequence[float] = (),
        *,
        tol: float,
        n_min: int = 16,
        n_max: int = 1024,
        max_piece_width: float = 1.0,
    ) -> None:
        if not lo < hi:
            raise ValueError(f"PiecewiseChebyshev needs lo < hi, got lo={lo!r}, hi={hi!r}")
        cuts = sorted({float(lo), float(hi), *(float(k) for k in kinks if lo < k < hi)})
        edges: list[float] = [cuts[0]]
        for left, right in zip(cuts[:-1], cuts[1:], strict=True):
            n_sub = max(1, math.ceil((right - left) / max_piece_width - 1e-12))
            edges.extend(np.linspace(left, right, n_sub + 1)[1:].tolist())
        self.lo = float(lo)
        self.hi = float(hi)
        self.tol = float(tol)
        self.edges = np.asarray(edges)
        self.pieces = [
            self._fit(func, left, right, n_min, n_max)
            for left, right in zip(self.edges[:-1], self.edges[1:], strict=True)
        ]

    def _fit(
        self,
        func: Callable[[NDArray[np.float64]], NDArray[np.float64]],
        left: float,
        right: float,
        n_min: int,
        n_max: int,
    ) -> _Piece:
        mid, half = 0.5 * (left + right), 0.5 * (right - left)
        n = n_min
        values = np.asarray(func(mid + half * _lobatto(n)), dtype=np.float64)
        evaluations = n + 1
        while True:
            coef = _cheb_coefficients(values)
            new_t = np.cos(np.pi * np.arange(1, 2 * n, 2) / (2 * n))
            new_values = np.asarray(func(mid + half * new_t), dtype=np.float64)
            evaluations += n
            err = float(np.max(np.abs(np.polynomial.chebyshev.chebval(new_t, coef) - new_values)))
            merged = np.empty(2 * n + 1)
            merged[0::2] = values
            merged[1::2] = new_values
            values = merged
            n *= 2
            if err <= self.tol:
                return _Piece(left, right, _cheb_coefficients(values), err, evaluations)
            if n >= n_max:
                raise RuntimeError(
                    f"PiecewiseChebyshev did not reach tol={self.tol:g} on [{left}, {right}] "
                    f"with degree {n} (last discrepancy {err:g}); the function may have an "
                    "undeclared kink there"
                )

    @property
    def error_estimate(self) -> float:
        """Largest per-piece error estimate."""
        return max(pc.error_estimate for pc in self.pieces)

    @property
    def n_evaluations(self) -> int:
        """Number of calls' worth of points at which ``func`` was evaluated."""
        return sum(pc.n_evaluations for pc in self.pieces)

    def covers(self, lo: float, hi: float) -> bool:
        """Whether ``[lo, hi]`` lies inside the covered interval."""
        return self.lo <= lo and hi <= self.hi

    def __call__(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Evaluate the interpolant at ``t`` (any shape, inside ``[lo, hi]``)."""
        t = np.asarray(t, dtype=np.float64)
        if t.size and (t.min() < self.lo - 1e-12 or t.max() > self.hi + 1e-12):
            raise ValueError(
                f"points outside the interpolated range [{self.lo}, {self.hi}]: "
                f"[{t.min()}, {t.max()}]"
            )
        flat = t.ravel()
        idx = np.clip(np.searchsorted(self.edges, flat, side="right") - 1, 0, len(self.pieces) - 1)
        out = np.empty_like(flat)
        for k in np.unique(idx):
            pc = self.pieces[k]
            sel = idx == k
            u = (flat[sel] - 0.5 * (pc.lo + pc.hi)) / (0.5 * (pc.hi - pc.lo))
            out[sel] = np.polynomial.chebyshev.chebval(np.clip(u, -1.0, 1.0), pc.coef)
        return out.reshape(t.shape)
