"""Input validation shared by every module.

Each validator raises :class:`ValueError` or :class:`TypeError` with a message that names
the argument, shows the offending value and says how to fix it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "check_alpha",
    "check_finite_array",
    "check_positive",
    "check_probability",
    "check_weights",
    "check_generator",
    "check_positive_int",
]


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_alpha(alpha: float, name: str = "alpha") -> float:
    """Validate a Rényi order ``alpha > 0`` (``inf`` is not supported) and return it as float."""
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number > 0, got {_short(alpha)}")
    a = float(alpha)
    if math.isnan(a) or a <= 0.0 or math.isinf(a):
        raise ValueError(
            f"{name} must be a finite real number > 0 (the Rényi order), got {a!r}; "
            "use alpha = 1 for the Kullback-Leibler divergence"
        )
    return a


def check_positive(value: float, name: str, *, allow_zero: bool = False) -> float:
    """Validate a finite positive (or non-negative) scalar."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {_short(value)}")
    v = float(value)
    if math.isnan(v) or math.isinf(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {v!r}")
    return v


def check_positive_int(value: int, name: str, *, minimum: int = 1) -> int:
    """Validate an integer ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer >= {minimum}, got {_short(value)}")
    if int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {int(value)}")
    return int(value)


def check_probability(value: float, name: str) -> float:
    """Validate a probability in the open interval (0, 1) (confidence levels, deltas)."""
    v = check_positive(value, name)
    if v >= 1.0:
        raise ValueError(f"{name} must lie in (0, 1), got {v!r}")
    return v


def check_finite_array(
    value: ArrayLike, name: str, *, ndim: int | tuple[int, ...] | None = None
) -> NDArray[np.float64]:
    """Convert to a float64 array and reject NaN/inf and wrong dimensionality."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of real numbers, got {_short(value)}") from exc
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else ndim
        if arr.ndim not in allowed:
            raise ValueError(
                f"{name} must have {' or '.join(map(str, allowed))} dimension(s), "
                f"got shape {arr.shape}"
            )
    if not np.all(np.isfinite(arr)):
        raise ValueError(
            f"{name} contains NaN or infinite entries: {_short(arr)}; pass finite values"
        )
    return arr


def check_weights(
    weights: ArrayLike, name: str = "weights", *, atol: float = 1e-9
) -> NDArray[np.float64]:
    """Validate mixture weights: non-empty, non-negative, finite, summing to one.

    Weights that sum to one within ``atol`` are renormalised exactly.
    """
    w = check_finite_array(weights, name, ndim=1)
    if w.size == 0:
        raise ValueError(f"{name} is empty: a mixture needs at least one component")
    if np.any(w < 0):
        raise ValueError(f"{name} must be non-negative, got {_short(w)}")
    total = float(w.sum())
    if abs(total - 1.0) > atol:
        raise ValueError(
            f"{name} must sum to 1 (got sum {total!r}); divide them by their sum if they are "
            "unnormalised"
        )
    return w / total


def check_generator(rng: Any, name: str = "rng") -> np.random.Generator:
    """Require an explicit :class:`numpy.random.Generator` (no global RNG)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"{name} must be a numpy.random.Generator (e.g. numpy.random.default_rng(0)), "
            f"got {type(rng).__name__}"
        )
    return rng
