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


def install_extra(extra: str) -> str:
    """How to install agrifly's optional ``extra``: from its source directory, agrifly not being on PyPI
    (``pip install 'agrifly[geo]'`` would look for it there and fail)."""
    return f"install agrifly's extra '{extra}': pip install '.[{extra}]' in agrifly's source directory"


def needs_extra(what: str, extra: str) -> AgriflyInputError:
    """The one-line error of a feature whose optional dependency is missing: ``what`` needs it, and the
    extra that installs it (:func:`install_extra`)."""
    return AgriflyInputError(f"{what}; {install_extra(extra)}")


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

    kind = np.asarray(value).dtype.kind  # NumPy reads "15" as 15.0: the string would be kept, then fail in use
    real = isinstance(value, numbers.Real) or (isinstance(value, numbers.Number) and not isinstance(value, numbers.Complex))
    if kind in "US" or (kind == "O" and not real):  # a Fraction or a Decimal is a number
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


def require_bool(name: str, value) -> None:
    """Refuse anything but True or False (``"no"`` had been taken as True)."""
    import numpy as np  # as in require_finite

    if not isinstance(value, (bool, np.bool_)):
        raise AgriflyInputError(f"{name} must be True or False, got {value!r}")


def as_floats(obj, *names: str) -> None:
    """Store the fields ``names`` of the frozen dataclass ``obj``, validated already, as Python floats (None kept): a
    NumPy scalar kept had made a result's summary unwritable as JSON, and a float32 computed in single precision."""
    for name in names:
        if getattr(obj, name) is not None:
            object.__setattr__(obj, name, float(getattr(obj, name)))


def require_range(name: str, value, minimum: float = -math.inf) -> tuple[float, float]:
    """``(low, high)`` as two floats, refused unless finite, ``minimum <= low < high``."""
    v = require_finite(name, value).reshape(-1)
    if v.size != 2 or not minimum <= v[0] < v[1]:
        at_least = f", low >= {minimum:g}" if minimum > -math.inf else ""
        raise AgriflyInputError(f"{name} must be (low, high) with high > low{at_least}, got {_show(value)}")
    return float(v[0]), float(v[1])


def require_keywords(name: str, given, function) -> None:
    """Refuse a keyword ``function`` does not take with one line naming the nearest it does (Python's own
    TypeError would name none, and say nothing of what a mistyped ``popsize=`` should have been)."""
    import difflib
    import inspect

    taken = [k for k, p in inspect.signature(function).parameters.items() if p.kind is p.KEYWORD_ONLY
             or p.kind is p.POSITIONAL_OR_KEYWORD]
    for key in given:
        if key not in taken:
            near = difflib.get_close_matches(key, taken, 1, 0.6)
            raise AgriflyInputError(f"{name}() takes no keyword {key!r}" + (f"; did you mean {near[0]!r}?" if near else ""))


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


def comma_numbers(text: str, n: int | None = None, what: str = "the value") -> tuple[float, ...]:
    """The comma-separated numbers of ``text`` (``n`` of them when given), refused naming ``what`` (a flag)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if n is not None and len(values) != n:
        raise AgriflyInputError(f"{what}: expected {n} comma-separated numbers, got {text!r}")
    return values


def auto_or_number(text: str, what: str, word: str = "auto") -> float | None:
    """``word`` (``auto``) -> None, else the finite number ``text`` says, refused naming ``what``."""
    if text == word:
        return None
    try:
        value = float(text)
    except ValueError:
        raise AgriflyInputError(f"{what}: expected {word} or a number, got {text!r}") from None
    if not math.isfinite(value):
        raise AgriflyInputError(f"{what}: expected {word} or a finite number, got {text!r}")
    return value


def _show(value) -> str:
    import numpy as np  # as in require_finite

    arr = np.asarray(value)
    if arr.ndim == 0:  # a NumPy scalar as the number it is: "0.0", not "np.float64(0.0)"
        return repr(value.item() if isinstance(value, np.generic) else value)
    return " ".join(np.array2string(arr, threshold=8, precision=4).split())  # one line: a 2-D array's rows had broken it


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

