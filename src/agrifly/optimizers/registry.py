"""The one registry of algorithms, looked up by name.  Duplicate names are refused."""

from __future__ import annotations

from ..errors import AgriflyInputError
from .base import Algorithm

_REGISTRY: dict[str, Algorithm] = {}


def register(algorithm: Algorithm) -> Algorithm:
    """Add ``algorithm`` under ``algorithm.name``; a name already taken raises ValueError."""
    if not isinstance(algorithm, Algorithm):
        raise TypeError(f"only Algorithm instances can be registered, got {algorithm!r}")
    name = algorithm.name
    if not name or name != name.strip().lower():
        raise ValueError(f"algorithm names are lower-case words, got {name!r}")
    if name in _REGISTRY:
        raise ValueError(f"an algorithm named {name!r} is already registered")
    _REGISTRY[name] = algorithm
    return algorithm


def get_algorithm(name: str) -> Algorithm:
    """The registered algorithm called ``name``."""
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):  # TypeError: a name that is no string (a list)
        raise AgriflyInputError(
            f"unknown algorithm {name!r}; choose one of {', '.join(algorithm_names())}"
        ) from None


def algorithm_names() -> list[str]:
    """Registered names, in registration order."""
    return list(_REGISTRY)
