"""Run a hypothesis property programmatically inside a claim check.

:func:`run_property` drives a ``@given`` function with
``settings(max_examples=budget.hypothesis_examples, derandomize=True, deadline=None,
database=None)``. The property function returns a record (a dict with at least ``"ok"``);
every record is kept (for tightness statistics) and the first record with ``ok = False``
stops the search and is returned as the counter-example, which the check turns into a
``fails`` (or ``erratum``) verdict. Shrinking is skipped to keep checks within their time
budget: the counter-example is the first falsifying example found, not a minimal one.
Exceptions raised by the property itself (bugs) propagate to the caller.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

__all__ = ["PropertyOutcome", "run_property"]


class _Falsified(Exception):
    pass


@dataclass
class PropertyOutcome:
    """Records of all examples and the first counter-example (``None`` if none)."""

    records: list[dict[str, Any]] = field(default_factory=list)
    counterexample: dict[str, Any] | None = None

    @property
    def ok(self) -> bool:
        return self.counterexample is None

    @property
    def n(self) -> int:
        return len(self.records)

    def values(self, key: str) -> list[Any]:
        return [r[key] for r in self.records if key in r]


def run_property(
    strategy: st.SearchStrategy[Any],
    prop: Callable[[Any], dict[str, Any]],
    max_examples: int,
) -> PropertyOutcome:
    """Evaluate ``prop`` on ``max_examples`` derandomized examples of ``strategy``.

    Parameters
    ----------
    strategy : hypothesis strategy
        Draws one case.
    prop : callable
        ``prop(case) -> dict`` with key ``"ok"`` (bool); other keys are free.
    max_examples : int
        Usually ``budget.hypothesis_examples``.
    """
    out = PropertyOutcome()

    @settings(
        max_examples=int(max_examples),
        derandomize=True,
        deadline=None,
        database=None,
        phases=(Phase.explicit, Phase.generate),
        suppress_health_check=list(HealthCheck),
        print_blob=False,
    )
    @given(strategy)
    def _inner(case: Any) -> None:
        if out.counterexample is not None:
            raise _Falsified  # replay of the falsifying example
        rec = prop(case)
        out.records.append(rec)
        if not rec["ok"]:
            out.counterexample = rec
            raise _Falsified

    try:
        _inner()
    except _Falsified:
        pass
    return out
