"""Exceptions raised at agrifly's boundaries.

Every mistake a user can make (a bad number, a point outside the map, an unknown
algorithm) raises :class:`AgriflyInputError`, a subclass of :class:`ValueError`.
The command line turns it into one line on stderr and exit status 2.
"""

from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np


class AgriflyInputError(ValueError):
    """Bad input from the user: a value, a file or a combination that cannot work."""


class OutsideTerrainError(AgriflyInputError):
    """A point lies outside the area a terrain is defined on."""


def require_finite(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array, refusing NaN or infinite entries.

    Parameters
    ----------
    name : str
        What the value is, for the error message.
    value : array_like
        Number or array of numbers.
    """
    import numpy as np  # here, not above: the command line imports this module, and `agrifly --help` needs no NumPy

    if np.asarray(value).dtype.kind in "USO":  # NumPy reads "15" as 15.0: the string would be kept, then fail in use
        raise AgriflyInputError(f"{name} must be {'a number' if np.ndim(value) == 0 else 'numbers'}, got {_show(value)}")
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise AgriflyInputError(f"{name} must be finite, got {_show(value)}")
    return arr


def require_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, refusing anything not finite and > 0."""
    v = float(require_finite(name, value))
    if not v > 0:
        raise AgriflyInputError(f"{name} must be > 0, got {_show(value)}")
    return v


def require_type(name: str, value, kind) -> None:
    """Refuse ``value`` unless an instance of ``kind`` (a class or a tuple of them): a spec's part given as
    None or a dict would otherwise be kept and fail far from where it was given."""
    if not isinstance(value, kind):
        names = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
        raise AgriflyInputError(f"{name} must be a {names}, got {type(value).__name__}")


def require_int_at_least(name: str, value, minimum: int) -> int:
    """Return ``value`` as an int, refusing non-integers and values below ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):  # NumPy's integers are Integral
        if isinstance(value, float) and math.isfinite(value) and value == int(value):
            value = int(value)
        else:
            raise AgriflyInputError(f"{name} must be an integer, got {_show(value)}")
    if value < minimum:
        raise AgriflyInputError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _show(value) -> str:
    import numpy as np  # as in require_finite

    arr = np.asarray(value)
    if arr.ndim == 0:
        return repr(value)
    text = np.array2string(arr, threshold=8, precision=4)
    return text


#: Largest local coordinates (m) of a place agrifly flies: half the Earth's circumference across, 100 km up.
#: Beyond, a number is a mistake (a sample at 1e300 m had overflowed the evaluation's grids).
MAX_HORIZONTAL_M, MAX_ALTITUDE_M = 2.0e7, 1.0e5


def on_earth(xyz):
    """Whether each local point ``(..., 3)`` (m) lies within :data:`MAX_HORIZONTAL_M` across and
    :data:`MAX_ALTITUDE_M` up or down (False where not finite): ``(...)`` bool."""
    import numpy as np  # here, not above: as require_finite's

    p = np.asarray(xyz, dtype=float)
    with np.errstate(invalid="ignore"):
        return (np.maximum(np.abs(p[..., 0]), np.abs(p[..., 1])) <= MAX_HORIZONTAL_M) & (np.abs(p[..., 2]) <= MAX_ALTITUDE_M)


def require_on_earth(name: str, xyz) -> tuple[float, float, float]:
    """``xyz`` (m, local) as three floats, refused unless finite and :func:`on_earth`."""
    p = require_finite(name, xyz).reshape(-1)
    if p.size != 3:
        raise AgriflyInputError(f"{name} must be three numbers x, y, z (m), got {_show(xyz)}")
    x, y, z = (float(v) for v in p)
    if not on_earth((x, y, z)):
        raise AgriflyInputError(f"{name} ({x:g}, {y:g}, {z:g}) m lies beyond any place on Earth (|x|, |y| <= "
                                f"{MAX_HORIZONTAL_M:g} m, |z| <= {MAX_ALTITUDE_M:g} m)")
    return x, y, z

