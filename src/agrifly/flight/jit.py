"""numba, loaded once and lazily for the compiled kernels (the flyable profile's envelope, the
route search), or None where it is not installed (the kernels' Python forms then run).

Loading numba's cache costs a command about half of its start-up, so it is loaded only by the
first kernel called, and without one probe that agrifly does not need: on loading its lowering
registries, numba's ``numba.np.arraymath`` imports ``scipy.linalg`` (0.17 s of a 0.9 s
``agrifly plan --map map1``, profiled 2026-12-24) to learn whether ``np.cov`` and
``np.corrcoef`` may call BLAS; no agrifly kernel calls BLAS or a linear-algebra function, and
nothing else in a plan imports SciPy.  That module is imported here with ``scipy.linalg``
hidden from it, and its answer (``_HAVE_BLAS``) then set to what the probe would have found,
read from the installed packages without importing them, so that numba code elsewhere in the
process compiles as it would have (numba's ``np.dot`` and ``np.linalg`` ask for SciPy again
when they compile).  Where SciPy's linear algebra or that numba module is already imported, or
the installed numba's module does not hold that probe (its source is read to see), nothing is
hidden.

May import: nothing of agrifly.
"""

from __future__ import annotations

import importlib.util
import sys

_numba = None  # not loaded yet; False: not installed


class _HideScipyLinalg:
    """A meta-path finder that refuses ``scipy.linalg`` (see the module docstring)."""

    def find_spec(self, name, path=None, target=None):
        if name == "scipy.linalg" or name.startswith("scipy.linalg."):
            raise ImportError("hidden from numba's BLAS probe by agrifly.flight.jit")
        return None


def _installed(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def _probes_blas() -> bool:
    """Whether the installed numba's ``numba.np.arraymath`` holds the probe answered here (its source
    read, not imported): another numba is loaded as it is, its probe untouched."""
    try:
        spec = importlib.util.find_spec("numba.np.arraymath")
        with open(spec.origin, encoding="utf-8") as f:
            return "_HAVE_BLAS = _check_blas()" in f.read()
    except (ImportError, AttributeError, OSError, TypeError, ValueError):
        return False


def numba():
    """The numba module, its registries' BLAS probe answered without importing SciPy; None
    without numba."""
    global _numba
    if _numba is None:
        try:
            import numba as nb  # lazy: ~0.17 s, only where a kernel runs
        except ImportError:  # pragma: no cover - numba has wheels wherever agrifly is tested
            _numba = False
            return None
        if "scipy.linalg" not in sys.modules and "numba.np.arraymath" not in sys.modules and _probes_blas():
            blas = _installed("scipy.linalg")  # imports scipy's light __init__ only (None without SciPy)
            # hidden for this one import, process-wide: a thread importing scipy.linalg meanwhile would
            # see it refused (agrifly loads its kernels from the thread that plans)
            hide = _HideScipyLinalg()
            sys.meta_path.insert(0, hide)
            try:
                import numba.np.arraymath as arraymath  # its probe finds no SciPy
            finally:
                sys.meta_path.remove(hide)
            arraymath._HAVE_BLAS = blas
        _numba = nb
    return _numba or None


def njit(function):
    """``function`` compiled by numba (its cache kept on disk, the GIL released), or None
    without numba."""
    nb = numba()
    return None if nb is None else nb.njit(cache=True, nogil=True)(function)
