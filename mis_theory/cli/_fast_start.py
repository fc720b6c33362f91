"""Start-up of the agent commands without numba's import of all of :mod:`scipy.linalg`.

The first compiled kernel a process loads makes numba set up its CPU target, and that
imports ``numba.np.arraymath``, whose BLAS probe runs ``import scipy.linalg.cython_blas``
(numba only needs that module's C function pointers, and only to compile ``np.dot`` and
friends). Importing it the normal way executes the whole ``scipy/linalg/__init__.py``: every
decomposition, and scipy's array-API layer, which clones numpy's namespace and so imports
``numpy.f2py``, ``numpy.testing`` and ``numpy.ma``. On the project's 2-core machine that is
0.25-0.4 s of the 1.5 s budget of one ``mis-theory lqg`` run (issue 12).

:func:`preload_cython_blas` loads the extension module ``scipy.linalg.cython_blas`` on its
own, from scipy's own file, and registers it under its name; it is the same module object a
normal import would give (its capsules, ``__pyx_capi__``, are what numba reads; this is
tested by compiling a numba ``np.dot`` after the preload). A later ``import scipy.linalg``
runs the package as usual and finds the submodule in :data:`sys.modules`.

It is used only by the ``mis-theory`` console entry point (:func:`mis_theory.cli.main`
called without ``argv``) for the commands that run agents, never on ``import mis_theory``;
any failure (a scipy without the file, an import error) leaves :data:`sys.modules` as it was
and the normal import happens later. ``MIS_THEORY_FAST_START=0`` turns it off.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys

__all__ = ["AGENT_COMMANDS", "preload_cython_blas"]

#: sub-commands that load numba kernels (the preload is applied to these only)
AGENT_COMMANDS = frozenset({"lqg", "mountain-car", "cartpole", "reproduce", "adaptive"})

_NAME = "scipy.linalg.cython_blas"


def preload_cython_blas() -> bool:
    """Register ``scipy.linalg.cython_blas`` without importing :mod:`scipy.linalg`.

    Returns whether it did (``False``: already imported, turned off, or not possible; then
    nothing changed).

    Examples
    --------
    >>> import sys
    >>> import scipy.linalg  # already imported here: nothing to do
    >>> preload_cython_blas()
    False
    >>> sys.modules["scipy.linalg.cython_blas"].__name__
    'scipy.linalg.cython_blas'
    """
    if os.environ.get("MIS_THEORY_FAST_START", "1") == "0":
        return False
    if _NAME in sys.modules or "scipy.linalg" in sys.modules:
        return False
    try:
        scipy_spec = importlib.util.find_spec("scipy")
        if scipy_spec is None or not scipy_spec.submodule_search_locations:
            return False
        folder = os.path.join(list(scipy_spec.submodule_search_locations)[0], "linalg")
        path = None
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            candidate = os.path.join(folder, "cython_blas" + suffix)
            if os.path.isfile(candidate):
                path = candidate
                break
        if path is None:
            return False
        spec = importlib.util.spec_from_file_location(_NAME, path)
        if spec is None or spec.loader is None:
            return False
        module = importlib.util.module_from_spec(spec)
        sys.modules[_NAME] = module
        spec.loader.exec_module(module)
    except Exception:  # any surprise: undo, and let the normal import happen later
        sys.modules.pop(_NAME, None)
        return False
    return True
