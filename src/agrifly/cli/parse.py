"""Every "text -> value" rule of the command line, each refusing a mistake with one line naming its flag."""

from __future__ import annotations

import argparse
import math

from ..errors import AgriflyInputError
from ..spray.drift import Wind
from ..terrain.geo import swap_fits

def _floats(text: str) -> tuple[float, ...]:
    """Comma-separated numbers, or ``()`` when any is not one."""
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        return ()


def triple(text: str) -> tuple[float, float, float]:
    """``X,Y,Z`` for argparse's ``type=`` (its own error on a mistake)."""
    values = _floats(text)
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def numbers(text: str, n: int, flag: str) -> tuple[float, ...]:
    """``n`` comma-separated numbers."""
    values = _floats(text)
    if len(values) != n:
        raise AgriflyInputError(f"{flag}: expected {n} comma-separated numbers, got {text!r}")
    return values


def lat_lon(text: str, flag: str, with_height: bool) -> tuple[float, ...]:
    """``LAT,LON`` (optionally ``,ALT``) or ``LAT,LON,AGL``, degrees and metres."""
    values = _floats(text)
    if len(values) == 3 or (len(values) == 2 and not with_height):
        if abs(values[0]) > 90:
            raise AgriflyInputError(f"{flag}: latitude {values[0]:g} is outside [-90, 90] degrees"
                                    + "; latitude and longitude swapped?" * swap_fits(values[0], values[1]))
        return values
    form = "LAT,LON,AGL" if with_height else "LAT,LON[,ALT]"
    raise AgriflyInputError(f"{flag}: expected {form} in degrees (and metres), got {text!r}")


def auto_or_number(text: str, flag: str, word: str = "auto") -> float | None:
    """``word`` (``auto``) -> None, else a finite number."""
    if text == word:
        return None
    try:
        value = float(text)
    except ValueError:
        raise AgriflyInputError(f"{flag}: expected {word} or a number, got {text!r}") from None
    if not math.isfinite(value):
        raise AgriflyInputError(f"{flag}: expected {word} or a finite number, got {text!r}")
    return value


def wind(text: str | None) -> Wind | None:
    """``SPEED,FROM_DEG`` (m/s, degrees clockwise from north) -> :class:`~agrifly.spray.drift.Wind`."""
    if text is None:
        return None
    speed, direction = numbers(text, 2, "--wind SPEED,FROM_DEG (m/s, degrees from north)")
    return Wind(speed, direction % 360.0 if math.isfinite(direction) else direction)
