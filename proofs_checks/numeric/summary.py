"""Tightness summaries: how far a bound is above the true value it bounds."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = ["tightness", "format_tightness"]


def tightness(ratios: Iterable[float]) -> dict[str, float | int]:
    """Summary of ``bound / true`` ratios: ``n``, ``min``, ``median``, ``max``.

    Non-finite ratios (true value 0, or an infinite bound) are counted in ``n_nonfinite``
    and left out of the order statistics.
    """
    r = np.asarray(list(ratios), dtype=float)
    fin = r[np.isfinite(r)]
    out: dict[str, float | int] = {"n": int(fin.size), "n_nonfinite": int(r.size - fin.size)}
    if fin.size:
        out.update(
            min=float(fin.min()),
            median=float(np.median(fin)),
            max=float(fin.max()),
        )
    else:
        out.update(min=math.nan, median=math.nan, max=math.nan)
    return out


def format_tightness(t: dict[str, float | int], what: str = "bound/true") -> str:
    """One-line rendering of :func:`tightness` (``"bound/true min 1.02, median 3.1, max 88"``)."""
    if not t["n"]:
        return f"{what}: no finite ratios"
    return f"{what} min {t['min']:.3g}, median {t['median']:.3g}, max {t['max']:.3g} (n={t['n']})"
