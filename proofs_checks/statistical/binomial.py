r"""Exact binomial tests for "the bound fails with probability at most delta".

A concentration claim "with probability at least :math:`1-\delta`, X <= b" is checked by
counting failures ``k`` in ``n`` independent seeded repetitions and testing
:math:`H_0: \rho \le \delta` against :math:`H_1: \rho > \delta` (:math:`\rho` the true failure
rate). The exact one-sided test rejects when :math:`P(\mathrm{Bin}(n, \delta) \ge k) \le a`
(``a`` = false-alarm probability, 1e-3 by default). Its power against :math:`\rho_1` is
:math:`P(\mathrm{Bin}(n, \rho_1) \ge k^*)`, with :math:`k^*` the critical count; the
*smallest detectable violation* is the least :math:`\rho_1` with power >= 0.9.

All functions use ``scipy.stats.binom`` / ``scipy.stats.beta`` (exact, no normal
approximation).
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy.optimize import brentq
from scipy.stats import beta, binom

__all__ = [
    "clopper_pearson",
    "clopper_pearson_upper",
    "binomial_sf_pvalue",
    "critical_count",
    "power_at",
    "min_detectable_rate",
    "RateTest",
    "rate_test",
]


def _check(k: int, n: int) -> None:
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n must be an int >= 1, got {n!r}")
    if not (isinstance(k, int) and 0 <= k <= n):
        raise ValueError(f"k must be an int in [0, n={n}], got {k!r}")


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    r"""Two-sided Clopper-Pearson interval for a binomial proportion.

    .. math:: [B^{-1}(a/2; k, n-k+1),\; B^{-1}(1-a/2; k+1, n-k)], \quad a = 1 - \text{confidence}.
    """
    _check(k, n)
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def clopper_pearson_upper(k: int, n: int, confidence: float = 0.999) -> float:
    r"""One-sided upper Clopper-Pearson bound: :math:`B^{-1}(\text{confidence}; k+1, n-k)`."""
    _check(k, n)
    return 1.0 if k == n else float(beta.ppf(confidence, k + 1, n - k))


def binomial_sf_pvalue(k: int, n: int, p0: float) -> float:
    r"""Exact one-sided p-value :math:`P(\mathrm{Bin}(n, p_0) \ge k)` (H1: rate > p0)."""
    _check(k, n)
    return float(binom.sf(k - 1, n, p0))


def critical_count(n: int, p0: float, false_alarm: float = 1e-3) -> int:
    r"""Smallest :math:`k^*` with :math:`P(\mathrm{Bin}(n, p_0) \ge k^*) \le` ``false_alarm``.

    Returns ``n + 1`` if even ``k = n`` is not significant (the test can never reject).
    """
    k = int(binom.isf(false_alarm, n, p0)) + 1  # isf gives the largest k with sf(k) > a
    while k > 0 and binom.sf(k - 2, n, p0) <= false_alarm:
        k -= 1
    while k <= n and binom.sf(k - 1, n, p0) > false_alarm:
        k += 1
    return k


def power_at(n: int, p1: float, k_crit: int) -> float:
    r"""Power :math:`P(\mathrm{Bin}(n, p_1) \ge k^*)`."""
    if k_crit > n:
        return 0.0
    return float(binom.sf(k_crit - 1, n, p1))


def min_detectable_rate(n: int, p0: float, false_alarm: float = 1e-3, power: float = 0.9) -> float:
    r"""Least failure rate :math:`\rho_1` rejected with probability >= ``power``.

    Solves :math:`P(\mathrm{Bin}(n, \rho_1) \ge k^*) = ` ``power`` (monotone in
    :math:`\rho_1`) by ``brentq``; ``1.0`` if not reachable.
    """
    k = critical_count(n, p0, false_alarm)
    if k > n:
        return 1.0
    if power_at(n, 1.0 - 1e-15, k) < power:
        return 1.0
    return float(brentq(lambda r: power_at(n, r, k) - power, p0, 1.0 - 1e-15, xtol=1e-12))


@dataclass(frozen=True)
class RateTest:
    """Outcome of :func:`rate_test`.

    Attributes
    ----------
    k, n : int
        Failures and repetitions.
    p0 : float
        Nominal rate under H0 (delta).
    rate : float
        ``k / n``.
    p_value : float
        :math:`P(\\mathrm{Bin}(n, p_0) \\ge k)`.
    reject : bool
        ``p_value <= false_alarm``.
    k_crit : int
        Critical count.
    min_detectable : float
        Smallest rate detected with probability ``power``.
    upper : float
        One-sided (1 - false_alarm) Clopper-Pearson upper bound on the rate.
    false_alarm, power : float
    """

    k: int
    n: int
    p0: float
    rate: float
    p_value: float
    reject: bool
    k_crit: int
    min_detectable: float
    upper: float
    false_alarm: float
    power: float

    def summary(self) -> str:
        return (
            f"{self.k}/{self.n} failures (rate {self.rate:.3g} vs delta {self.p0:.3g}, "
            f"CP{1 - self.false_alarm:.3g} upper {self.upper:.3g}), exact binomial p={self.p_value:.2g}"
            f" ({'reject' if self.reject else 'keep'} H0 at {self.false_alarm:g}; detects rate >= "
            f"{self.min_detectable:.3g} = delta + {self.min_detectable - self.p0:.2g} w.p. {self.power:g})"
        )

    def as_dict(self) -> dict[str, float | int | bool]:
        return {
            "failures": self.k,
            "reps": self.n,
            "delta": self.p0,
            "rate": self.rate,
            "p_value": self.p_value,
            "reject": self.reject,
            "k_crit": self.k_crit,
            "min_detectable_rate": self.min_detectable,
            "cp_upper": self.upper,
        }


def rate_test(k: int, n: int, p0: float, false_alarm: float = 1e-3, power: float = 0.9) -> RateTest:
    r"""Exact one-sided binomial test of :math:`H_0: \rho \le p_0` from ``k`` failures in ``n``.

    The false-alarm probability is at most ``false_alarm`` for every :math:`\rho \le p_0`
    (the tail :math:`P(\mathrm{Bin}(n,\rho) \ge k^*)` increases with :math:`\rho`).
    """
    _check(int(k), int(n))
    if not (0.0 < p0 < 1.0):
        raise ValueError(f"p0 must lie in (0, 1), got {p0}")
    k, n = int(k), int(n)
    pv = binomial_sf_pvalue(k, n, p0)
    kc = critical_count(n, p0, false_alarm)
    return RateTest(
        k=k,
        n=n,
        p0=float(p0),
        rate=k / n,
        p_value=pv,
        reject=bool(pv <= false_alarm),
        k_crit=kc,
        min_detectable=min_detectable_rate(n, p0, false_alarm, power),
        upper=clopper_pearson_upper(k, n, 1.0 - false_alarm),
        false_alarm=float(false_alarm),
        power=float(power),
    )
