"""Numeric helpers for the claim checks (independent of :mod:`mis_theory`).

* :mod:`proofs_checks.numeric.quadrature` -- 1-D Gaussian mixtures written from scratch
  (``scipy.stats``-free log-densities), composite Gauss-Legendre quadrature with breakpoints,
  exact moments of the (truncated) balance-heuristic estimator, Rényi divergences by
  quadrature (numpy, ``mpmath`` at 50 digits, ``scipy.integrate.dblquad`` in 2-D).
* :mod:`proofs_checks.numeric.summary` -- tightness summaries (bound / true value).
* :mod:`proofs_checks.numeric.property` -- run a hypothesis property programmatically inside a
  check and turn a falsifying example into a verdict.

These modules register no claims; the claims live in ``proofs_checks/claims_*.py``.
"""

from __future__ import annotations

__all__: list[str] = []
