"""Compute budgets for the claim checks.

A :class:`Budget` scales every sample size, grid size and Monte-Carlo repetition count of
the checks, so that the same registry runs as a quick smoke test (pytest), a standard
verification (``mis-theory verify``, whole registry in under three minutes on two cores)
or a thorough one.

Randomness: a check never touches a global RNG. It calls :meth:`Budget.rng` (optionally
with string keys that name the sub-stream). The runner hands every check a copy of the
budget whose ``seed`` is derived from the base seed, the claim id and the check index
(:func:`derive_seed`), so results do not depend on the number of workers or on the order
in which claims run.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace

import numpy as np

__all__ = ["Budget", "BUDGETS", "DEFAULT_SEED", "derive_seed", "get_budget", "stable_hash"]

DEFAULT_SEED = 20261213


def stable_hash(key: str) -> int:
    """Process-independent 64-bit hash of ``key`` (``hash()`` is salted per process)."""
    return int.from_bytes(hashlib.sha256(key.encode("utf-8")).digest()[:8], "little")


def derive_seed(seed: int, *keys: str | int) -> int:
    """Derive a child seed from ``seed`` and string/int keys through ``SeedSequence``.

    Parameters
    ----------
    seed : int
        Base seed.
    *keys : str or int
        Keys naming the stream (claim id, check index, ...).

    Returns
    -------
    int
        A 63-bit seed, the same on every machine and for every worker count.
    """
    entropy = [int(seed)] + [stable_hash(k) if isinstance(k, str) else int(k) for k in keys]
    state = np.random.SeedSequence(entropy).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)


@dataclass(frozen=True)
class Budget:
    """How much work a check may do.

    Attributes
    ----------
    name : str
        ``"quick"``, ``"standard"``, ``"thorough"`` or a custom name.
    scale : float
        Multiplier applied by :meth:`n` to every base size (standard = 1).
    hypothesis_examples : int
        Number of random examples for property-style checks.
    seed : int
        Seed of this check's random stream (the runner derives one per check).
    """

    name: str
    scale: float
    hypothesis_examples: int
    seed: int = DEFAULT_SEED

    def __post_init__(self) -> None:
        if not (isinstance(self.scale, int | float) and self.scale > 0):
            raise ValueError(f"scale must be a positive number, got {self.scale!r}")
        if not (isinstance(self.hypothesis_examples, int) and self.hypothesis_examples >= 1):
            raise ValueError(
                f"hypothesis_examples must be a positive int, got {self.hypothesis_examples!r}"
            )

    def n(self, base: int, minimum: int = 1) -> int:
        """Scaled size ``max(minimum, round(base * scale))``.

        Parameters
        ----------
        base : int
            Size at the standard budget.
        minimum : int, default 1
            Lower limit (a check needs at least this many samples to be meaningful).
        """
        if base < 0 or minimum < 0:
            raise ValueError(f"base and minimum must be >= 0, got base={base}, minimum={minimum}")
        return max(int(minimum), int(round(base * self.scale)))

    def rng(self, *keys: str | int) -> np.random.Generator:
        """A fresh ``numpy.random.Generator`` for this check (and optional sub-stream keys)."""
        return np.random.default_rng(derive_seed(self.seed, *keys))

    def for_check(self, claim_id: str, index: int) -> Budget:
        """Copy of this budget whose seed is derived from ``(seed, claim_id, index)``."""
        return replace(self, seed=derive_seed(self.seed, claim_id, index))


BUDGETS: dict[str, Budget] = {
    "quick": Budget("quick", scale=0.1, hypothesis_examples=20),
    "standard": Budget("standard", scale=1.0, hypothesis_examples=100),
    "thorough": Budget("thorough", scale=8.0, hypothesis_examples=1000),
}


def get_budget(name: str | Budget) -> Budget:
    """Look up a budget by name (``quick``, ``standard``, ``thorough``) or pass one through."""
    if isinstance(name, Budget):
        return name
    try:
        return BUDGETS[name]
    except KeyError:
        raise ValueError(
            f"budget must be one of {sorted(BUDGETS)}, got {name!r}; pass e.g. budget='standard'"
        ) from None
