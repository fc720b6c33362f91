"""Machine checks of the OPTIMIST thesis' claims (the "seed").

``proofs_checks`` imports ``mis_theory``; never the reverse. The registry
(:mod:`proofs_checks.registry`) holds the claims and their checks; the runner
(:mod:`proofs_checks.runner`) runs them and :mod:`proofs_checks.report` renders the results.
Claims live in ``proofs_checks/claims_*.py`` and in the subpackages ``symbolic``,
``numeric`` and ``statistical``.
"""

from __future__ import annotations

from proofs_checks.budget import BUDGETS, Budget, get_budget
from proofs_checks.registry import (
    CheckResult,
    Claim,
    Method,
    Verdict,
    aggregate,
    all_claims,
    claim,
    get_claim,
    run_check,
)

__all__ = [
    "BUDGETS",
    "Budget",
    "get_budget",
    "CheckResult",
    "Claim",
    "Method",
    "Verdict",
    "aggregate",
    "all_claims",
    "claim",
    "get_claim",
    "run_check",
]
