"""Hypothesis strategies for 1-D estimator/divergence cases, and their builders.

A *case* is a plain dict of numbers (so that a counter-example prints readably); the
builders turn it into :class:`~proofs_checks.numeric.quadrature.Mixture` objects and a
vectorised function ``f`` with its sup-norm and kinks.

Families of bounded functions ``f``:

* non-negative (Lemma 4.1.1, Thm 4.1.1): ``const`` (A), ``sigmoid`` (A / (1 + e^{-b(z-c)})),
  ``bump`` (A e^{-(z-c)^2 / (2 s^2)}), ``indicator`` (A 1{z > c}); sup-norm A in each case.
* signed (Lemma 2.5.1, (2.43)): the above plus ``tanh`` (A tanh(b(z-c))) and ``cos``
  (A cos(b z + c)); sup-norm A.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from hypothesis import strategies as st
from numpy.typing import NDArray

from proofs_checks.numeric.quadrature import Mixture, gauss1d, mix1d

__all__ = [
    "NONNEG_FAMILIES",
    "SIGNED_FAMILIES",
    "f_strategy",
    "build_f",
    "target_strategy",
    "behaviours_strategy",
    "build_target",
    "build_behaviours",
    "max_sd_ratio",
]

NONNEG_FAMILIES = ("const", "sigmoid", "bump", "indicator")
SIGNED_FAMILIES = NONNEG_FAMILIES + ("tanh", "cos")

Fn = Callable[[NDArray[np.float64]], NDArray[np.float64]]


def max_sd_ratio(alpha: float) -> float:
    r"""Finiteness boundary :math:`\sqrt{\alpha/(\alpha-1)}` of :math:`\sigma_P/\sigma_Q` (1-D)."""
    return math.inf if alpha <= 1 else math.sqrt(alpha / (alpha - 1.0))


def _fl(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def f_strategy(nonneg: bool = True) -> st.SearchStrategy[dict[str, Any]]:
    """Draw ``{"family", "A", "b", "c"}`` describing a bounded ``f``."""
    fam = st.sampled_from(NONNEG_FAMILIES if nonneg else SIGNED_FAMILIES)
    return st.fixed_dictionaries(
        {"family": fam, "A": _fl(0.1, 3.0), "b": _fl(0.3, 4.0), "c": _fl(-2.5, 2.5)}
    )


def build_f(spec: dict[str, Any]) -> tuple[Fn, float, list[float]]:
    """``(f, sup_norm, kinks)`` for a spec drawn by :func:`f_strategy`."""
    fam, A, b, c = spec["family"], float(spec["A"]), float(spec["b"]), float(spec["c"])
    if fam == "const":
        return (lambda z: np.full(np.shape(z), A)), A, []
    if fam == "sigmoid":
        return (lambda z: A * 0.5 * (1.0 + np.tanh(0.5 * b * (z - c)))), A, []
    if fam == "bump":
        return (lambda z: A * np.exp(-0.5 * ((z - c) * b) ** 2)), A, []
    if fam == "indicator":
        return (lambda z: A * (np.asarray(z) > c).astype(float)), A, [c]
    if fam == "tanh":
        return (lambda z: A * np.tanh(b * (z - c))), A, []
    if fam == "cos":
        return (lambda z: A * np.cos(b * z + c)), A, []
    raise ValueError(f"unknown f family {fam!r}")


def target_strategy(max_ratio: float, max_components: int = 2) -> st.SearchStrategy[dict]:
    """Draw a 1-D Gaussian or mixture target whose sds are ``u * max_ratio * sd_min_q``.

    ``u`` in [0.25, 0.95] is stored; the caller fixes ``sd_min_q`` when building, so the
    target satisfies the finiteness hypothesis ``sd_P < max_ratio * sd_Q`` for every
    behaviour by a margin (``max_ratio`` is capped at 3 for numerical range).
    """
    k = st.integers(1, max_components)
    return k.flatmap(
        lambda n: st.fixed_dictionaries(
            {
                "weights": st.lists(_fl(0.2, 1.0), min_size=n, max_size=n),
                "means": st.lists(_fl(-2.5, 2.5), min_size=n, max_size=n),
                "u": st.lists(_fl(0.25, 0.95), min_size=n, max_size=n),
                "max_ratio": st.just(min(3.0, float(max_ratio))),
            }
        )
    )


def behaviours_strategy(max_k: int = 3, max_count: int = 12) -> st.SearchStrategy[dict]:
    """Draw K Gaussian behaviours (means in [-2.5, 2.5], sds in [0.6, 1.8]) and counts."""
    k = st.integers(1, max_k)
    return k.flatmap(
        lambda n: st.fixed_dictionaries(
            {
                "means": st.lists(_fl(-2.5, 2.5), min_size=n, max_size=n),
                "sds": st.lists(_fl(0.6, 1.8), min_size=n, max_size=n),
                "counts": st.lists(st.integers(1, max_count), min_size=n, max_size=n),
            }
        )
    )


def build_behaviours(spec: dict) -> tuple[list[Mixture], list[int]]:
    comps = [gauss1d(m, s) for m, s in zip(spec["means"], spec["sds"], strict=True)]
    return comps, [int(c) for c in spec["counts"]]


def build_target(spec: dict, sd_min_q: float) -> Mixture:
    sds = [u * spec["max_ratio"] * sd_min_q for u in spec["u"]]
    return mix1d(spec["weights"], spec["means"], sds)
