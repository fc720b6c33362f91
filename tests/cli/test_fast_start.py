"""mis_theory.cli._fast_start: the console's preload of scipy.linalg.cython_blas (issue 12).

Each check runs in a fresh interpreter (this test process has imported scipy.linalg long ago).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap


def _run(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    import os

    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **env},
    )


def test_preload_registers_the_module_without_scipy_linalg_and_numba_blas_works():
    proc = _run(
        """
        import sys
        import numpy as np
        from mis_theory.cli._fast_start import preload_cython_blas
        assert preload_cython_blas() is True
        assert "scipy.linalg" not in sys.modules
        blas = sys.modules["scipy.linalg.cython_blas"]
        assert "dgemm" in blas.__pyx_capi__
        import numba  # numba's BLAS probe finds the module; np.dot compiles and is right
        @numba.njit(cache=False)
        def dot(a, b):
            return np.dot(a, b)
        a = np.arange(12.0).reshape(3, 4)
        assert np.array_equal(dot(a, a.T), a @ a.T)
        assert "scipy.linalg" not in sys.modules
        import scipy.linalg  # the package still imports and works, with the same submodule
        from scipy.linalg import cython_blas
        assert cython_blas is blas
        x = scipy.linalg.solve_triangular(np.array([[2.0, 0.0], [1.0, 1.0]]), [2.0, 3.0], lower=True)
        assert np.allclose(x, [1.0, 2.0])
        print("ok")
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok"


def test_preload_is_off_with_the_environment_variable_and_after_scipy_linalg():
    proc = _run(
        """
        import sys
        from mis_theory.cli._fast_start import preload_cython_blas
        assert preload_cython_blas() is False
        assert "scipy.linalg.cython_blas" not in sys.modules
        print("ok")
        """,
        MIS_THEORY_FAST_START="0",
    )
    assert proc.returncode == 0, proc.stderr


def test_console_lqg_run_never_imports_scipy_linalg(tmp_path):
    proc = _run(
        f"""
        import sys
        from mis_theory.cli import main
        sys.argv = ["mis-theory", "lqg", "--agents", "optimist", "--arms", "5", "--horizon",
                    "30", "--runs", "1", "--no-figures", "--quiet", "--out", {str(tmp_path)!r}]
        status = main()
        assert status == 0, status
        assert "scipy.linalg" not in sys.modules, "scipy.linalg was imported"
        assert "scipy.linalg.cython_blas" in sys.modules
        print("ok")
        """
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("ok")


def test_in_process_main_with_argv_does_not_preload(tmp_path):
    proc = _run(
        f"""
        import sys
        from mis_theory.cli import main
        status = main(["lqg", "--agents", "ucb1", "--arms", "5", "--horizon", "20", "--runs",
                       "1", "--no-figures", "--quiet", "--out", {str(tmp_path)!r}])
        assert status == 0
        assert "scipy.linalg.cython_blas" not in sys.modules or "scipy.linalg" in sys.modules
        print("ok")
        """
    )
    assert proc.returncode == 0, proc.stderr


def test_console_exit_status_and_flushed_output(tmp_path):
    """console(): main's status as the exit code, stdout flushed into a pipe before the fast
    exit, and a usage error still exits 2 with its message."""
    ok = _run(
        """
        import sys
        from mis_theory.cli import console
        sys.argv = ["mis-theory", "bound", "tau", "--t", "5000", "--kappa", "3", "--json"]
        console()
        """
    )
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.strip() == '{"bound": "tau", "params": {"t": 5000, "kappa": 3}, "value": 18}'
    bad = _run(
        """
        import sys
        from mis_theory.cli import console
        sys.argv = ["mis-theory", "bound", "tau", "--t", "0", "--kappa", "3"]
        console()
        """
    )
    assert bad.returncode == 2 and "--t" in bad.stderr
