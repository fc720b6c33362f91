"""Bandit agents over Gaussian hyperpolicies behind one contract (see :mod:`.base`).

* :class:`Optimist`  -- seed Algorithm 4.1 on a finite arm set,
* :class:`Optimist2` -- seed Algorithm 4.2 on an adaptive cell-centre grid of a box,
* :class:`UCB1`      -- Auer et al. (2002), seed eq. (3.6),
* :class:`GPUCB`     -- Srinivas et al. (2010), seed Algorithm 3.4.
"""

from __future__ import annotations

from mis_theory.agents.base import Agent, RunResult, run_agent
from mis_theory.agents.gpucb import GPUCB
from mis_theory.agents.optimist import Optimist, Optimist2
from mis_theory.agents.ucb import UCB1

__all__ = ["Agent", "RunResult", "run_agent", "Optimist", "Optimist2", "UCB1", "GPUCB"]
