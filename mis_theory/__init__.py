"""mis-theory: the OPTIMIST thesis (optimistic policy search via multiple importance
sampling) as importable, checked code.

Top-level names are the distributions and the exact Gaussian Rényi divergences; the other
parts live in their modules: :mod:`mis_theory.mixture`, :mod:`mis_theory.estimators`,
:mod:`mis_theory.bounds`, :mod:`mis_theory.tasks`, :mod:`mis_theory.agents`,
:mod:`mis_theory.experiments`.
"""

from __future__ import annotations

from mis_theory.distributions import Gaussian, GaussianBatch, GaussianMixture
from mis_theory.renyi import (
    exp_renyi_divergence,
    kl_divergence,
    renyi_divergence,
    renyi_divergence_matrix,
    renyi_finite,
)

__version__ = "0.1.0"

__all__ = [
    "Gaussian",
    "GaussianBatch",
    "GaussianMixture",
    "exp_renyi_divergence",
    "kl_divergence",
    "renyi_divergence",
    "renyi_divergence_matrix",
    "renyi_finite",
    "__version__",
]
