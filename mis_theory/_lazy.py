"""Thin wrappers that import scipy on first call.

``import scipy.linalg`` costs about 0.3 s; the distributions and the exact divergences need
only two of its functions, so they call them through these wrappers and ``import mis_theory``
(and the command line) stays fast. The wrappers forward every argument unchanged.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["LazyModule", "cho_solve", "logsumexp", "logsumexp_rows", "solve_triangular"]


class LazyModule:
    """A module imported on first attribute access (``stats = LazyModule("scipy.stats")``).

    ``import scipy.stats`` alone costs about 1 s; modules that need it in a few functions hold
    a ``LazyModule`` instead, so importing them (and the OPTIMIST agent) stays fast.

    Examples
    --------
    >>> stats = LazyModule("scipy.stats")
    >>> stats
    <lazy module 'scipy.stats'>
    >>> round(float(stats.norm.ppf(0.975)), 6)
    1.959964
    """

    def __init__(self, name: str) -> None:
        self._name = name

    def __getattr__(self, attr: str) -> Any:
        import importlib

        module = importlib.import_module(self._name)
        return getattr(module, attr)

    def __repr__(self) -> str:
        return f"<lazy module {self._name!r}>"


def solve_triangular(a: ArrayLike, b: ArrayLike, **kwargs: Any) -> NDArray[np.float64]:
    """:func:`scipy.linalg.solve_triangular`, imported on first use.

    Examples
    --------
    >>> import numpy as np
    >>> solve_triangular(np.array([[2.0, 0.0], [1.0, 1.0]]), np.array([2.0, 3.0]), lower=True)
    array([1., 2.])
    """
    from scipy.linalg import solve_triangular as _solve_triangular

    out: NDArray[np.float64] = _solve_triangular(a, b, **kwargs)
    return out


def cho_solve(c_and_lower: tuple[Any, bool], b: ArrayLike, **kwargs: Any) -> NDArray[np.float64]:
    """:func:`scipy.linalg.cho_solve`, imported on first use.

    Examples
    --------
    >>> import numpy as np
    >>> L = np.linalg.cholesky(np.array([[4.0, 2.0], [2.0, 3.0]]))
    >>> cho_solve((L, True), np.array([6.0, 5.0]))
    array([1., 1.])
    """
    from scipy.linalg import cho_solve as _cho_solve

    out: NDArray[np.float64] = _cho_solve(c_and_lower, b, **kwargs)
    return out


def logsumexp(a: ArrayLike, **kwargs: Any) -> Any:
    """:func:`scipy.special.logsumexp`, imported on first use.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(logsumexp(np.log([1.0, 2.0, 3.0]))), 12)
    1.791759469228
    """
    from scipy.special import logsumexp as _logsumexp

    return _logsumexp(a, **kwargs)


def logsumexp_rows(a: ArrayLike) -> NDArray[np.float64]:
    """``log(sum(exp(a), axis=-1))`` of a real array, in numpy alone (no scipy import).

    The shift by the row maximum keeps every ``exp`` in range; a row of ``-inf`` gives
    ``-inf`` and a row holding ``+inf`` gives ``+inf``, without warnings. The OPTIMIST
    validation of the command line uses it, so that one ``mis-theory lqg`` run does not pay
    ``import scipy.special`` (~0.2 s) for one reduction. Agrees with
    :func:`scipy.special.logsumexp` to rounding (tested).

    Examples
    --------
    >>> import numpy as np
    >>> logsumexp_rows(np.log([[1.0, 2.0, 3.0], [1.0, 1.0, 1.0]])).round(12).tolist()
    [1.791759469228, 1.098612288668]
    >>> logsumexp_rows(np.array([[-np.inf, -np.inf], [1000.0, 1000.0]])).round(8).tolist()
    [-inf, 1000.69314718]
    """
    x = np.asarray(a, dtype=np.float64)
    top = np.max(x, axis=-1, keepdims=True)
    shift = np.where(np.isfinite(top), top, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.log(np.sum(np.exp(x - shift), axis=-1)) + shift[..., 0]
    out = np.where(np.isposinf(top[..., 0]), np.inf, out)
    result: NDArray[np.float64] = out
    return result
