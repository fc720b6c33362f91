"""Statistical helpers for the claim checks.

* :mod:`proofs_checks.statistical.binomial` -- exact one-sided binomial tests of
  ``H0: failure rate <= delta``, Clopper-Pearson intervals, critical counts and the smallest
  violation detectable with a given power.

These modules register no claims; the claims live in ``proofs_checks/claims_*.py``.
"""

from __future__ import annotations

__all__: list[str] = []
