"""Small sympy helpers shared by the symbolic checks.

``is_zero(expr)`` tries several canonicalisations (``simplify``, ``expand_log`` with
``force=True`` under positive symbols, ``powsimp``) and returns ``True`` only when sympy
reduces the expression to exactly zero; ``numeric_zero`` evaluates at random points with
mpmath (50 digits), which is the fallback when sympy cannot decide (then ``proved=False``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["is_zero", "numeric_max_abs", "sym_positive", "verdict_from"]


def sym_positive(names: str) -> Any:
    """``sympy.symbols(names, positive=True)``."""
    import sympy as sp

    return sp.symbols(names, positive=True)


def is_zero(expr: Any) -> bool:
    """True iff sympy reduces ``expr`` to the literal 0 (a proof of the identity)."""
    import sympy as sp

    candidates = [expr]
    try:
        candidates.append(sp.simplify(expr))
        candidates.append(sp.simplify(sp.expand_log(sp.expand(expr), force=True)))
        candidates.append(
            sp.simplify(sp.powsimp(sp.expand_power_base(expr, force=True), force=True))
        )
        candidates.append(sp.nsimplify(sp.simplify(sp.logcombine(expr, force=True))))
    except Exception:  # noqa: BLE001 - any sympy failure just means "not proved this way"
        pass
    return any(c == 0 for c in candidates)


def numeric_max_abs(
    expr: Any,
    symbols: Sequence[Any],
    ranges: Iterable[tuple[float, float]],
    rng: np.random.Generator,
    n: int = 200,
    dps: int = 50,
) -> float:
    """Max of ``|expr|`` over ``n`` random points (uniform in ``ranges``), with mpmath."""
    import mpmath
    import sympy as sp

    f = sp.lambdify(symbols, expr, modules="mpmath")
    ranges = list(ranges)
    worst = 0.0
    with mpmath.workdps(dps):
        for _ in range(n):
            pt = [mpmath.mpf(float(rng.uniform(lo, hi))) for lo, hi in ranges]
            worst = max(worst, float(abs(f(*pt))))
    return worst


def verdict_from(ok: bool) -> str:
    return "holds" if ok else "fails"
