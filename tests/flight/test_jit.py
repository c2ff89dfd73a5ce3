"""numba loaded by agrifly.flight.jit: no SciPy imported for it, and numba code elsewhere in the
process compiled as stock numba would compile it."""

import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("numba")


def _fresh(code: str) -> str:
    """Run ``code`` in a fresh interpreter (sys.modules as a command starts); its stdout."""
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_a_plan_imports_no_scipy_and_numba_keeps_its_blas_answer():
    out = _fresh("""
        import sys
        import agrifly
        result = agrifly.plan("map1")
        import numba.np.arraymath as arraymath
        print(result.feasibility.feasible, "scipy.linalg" in sys.modules, arraymath._HAVE_BLAS)
    """)
    assert out == "True False True"


def test_numba_code_beside_it_compiles_its_linear_algebra():
    out = _fresh("""
        import numpy as np
        from agrifly.flight import jit
        nb = jit.numba()
        cov = nb.njit(lambda a: np.cov(a))
        dot = nb.njit(lambda a, b: np.dot(a, b))
        a = np.arange(12.0).reshape(3, 4) ** 1.5
        print(np.allclose(cov(a), np.cov(a), rtol=1e-12), np.allclose(dot(a, a.T), a @ a.T, rtol=1e-12))
    """)
    assert out == "True True"


def test_njit_compiles_a_kernel():
    from agrifly.flight import jit

    twice = jit.njit(lambda x: 2.0 * x)
    assert twice(1.5) == 3.0
    assert jit.numba() is jit.numba()  # loaded once


def test_where_scipy_is_already_imported_numba_probes_as_it_would():
    out = _fresh("""
        import sys
        import scipy.linalg  # loaded by the caller first: nothing to spare, nothing hidden
        from agrifly.flight import jit
        jit.numba()
        import numba.np.arraymath as arraymath
        print(arraymath._HAVE_BLAS, any(type(f).__name__ == "_HideScipyLinalg" for f in sys.meta_path))
    """)
    assert out == "True False"
