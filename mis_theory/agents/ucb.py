r"""UCB1 (Auer, Cesa-Bianchi and Fischer 2002; seed eq. (3.6)).

.. math::

    \mathrm{UCB1}_i(t) = \hat\mu_i(t) + \sqrt{\frac{2\log t}{T_i(t)}},

where ``t`` is the number of pulls so far and ``T_i(t)`` the pulls of arm ``i``; every arm is
played once first (in index order), then the first maximiser is played.  The payoffs must
lie in ``[0, 1]`` (the range of Auer et al.'s analysis, which gives
:math:`\mathbb E[T_i(n)] \le 8\log n/\Delta_i^2 + 1 + \pi^2/3`); out-of-range payoffs raise.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from mis_theory.agents.base import Agent

__all__ = ["UCB1"]


class UCB1(Agent):
    """UCB1 index policy.

    Parameters
    ----------
    arms : GaussianBatch, optional
        Hyperpolicy arms (only used to draw ``theta`` in :func:`~mis_theory.agents.base.run_agent`;
        UCB1 ignores the structure between arms).
    n_arms : int, optional
        Number of arms when ``arms`` is not given.
    rng : numpy.random.Generator, optional
        Unused (deterministic tie-breaking: smallest index).
    """

    def __init__(
        self,
        arms: object | None = None,
        *,
        n_arms: int | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(arms, n_arms=n_arms, rng=rng)
        self.counts = np.zeros(self.n_arms, dtype=np.int64)
        self.sums = np.zeros(self.n_arms)

    def indices(self) -> np.ndarray:
        """Seed eq. (3.6) for played arms, ``inf`` for arms not yet played."""
        out = np.full(self.n_arms, np.inf)
        played = self.counts > 0
        if played.any():
            n = self.counts[played]
            out[played] = self.sums[played] / n + np.sqrt(2.0 * math.log(self.t) / n)
        return out

    def select(self) -> int:
        return int(np.argmax(self.indices()))

    def update(self, arm: int, theta: ArrayLike | None, payoff: float) -> None:
        arm = self._check_arm(arm)
        p = float(payoff)
        if not math.isfinite(p) or p < 0.0 or p > 1.0:
            raise ValueError(
                f"payoff={payoff!r} is outside [0, 1]; UCB1's confidence width assumes payoffs in "
                "[0, 1] (map returns affinely, e.g. LQG.payoff)"
            )
        self.counts[arm] += 1
        self.sums[arm] += p
        self._record(arm, p)
