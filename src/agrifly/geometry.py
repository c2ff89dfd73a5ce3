"""Per-segment and per-vertex geometry of sampled paths, batched over ``(..., M, 3)``.

These primitives are shared by the objective (:mod:`agrifly.cost`) and the
feasibility report (:mod:`agrifly.feasibility`), so both judge a path the same way.
"""

from __future__ import annotations

import numpy as np


def segments(path: np.ndarray) -> np.ndarray:
    """Segment vectors ``(dx, dy, dz)``: shape ``(..., M-1, 3)``."""
    return np.diff(np.asarray(path, dtype=float), axis=-2)


def segment_lengths(path: np.ndarray) -> np.ndarray:
    """3D segment lengths (m): shape ``(..., M-1)``."""
    d = segments(path)
    return np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2 + d[..., 2] ** 2)


def turn_cosines(path: np.ndarray) -> np.ndarray:
    """Cosine of the angle between consecutive segments: shape ``(..., M-2)``.

    A zero-length segment counts as no turn (cosine 1).
    """
    d = segments(path)
    length = np.sqrt(np.sum(d * d, axis=-1))
    dot = np.sum(d[..., :-1, :] * d[..., 1:, :], axis=-1)
    denom = length[..., :-1] * length[..., 1:]
    cos = np.divide(dot, denom, out=np.ones_like(dot), where=denom > 0)
    return np.clip(cos, -1.0, 1.0)


def turn_radii(path: np.ndarray) -> np.ndarray:
    """Largest fillet radius that fits each interior vertex (m): shape ``(..., M-2)``.

    A turn of angle ``a`` between segments of lengths ``L1``, ``L2`` can be flown on
    a circular fillet of radius ``R`` when ``R tan(a/2) <= min(L1, L2) / 2`` (each
    segment is shared by two fillets), so the vertex allows at most
    ``R = min(L1, L2) / (2 tan(a/2))``.  Straight vertices give ``inf``.
    For densely sampled smooth curves this tends to the local radius of curvature.
    """
    d = segments(path)
    u, v = d[..., :-1, :], d[..., 1:, :]
    lu = np.sqrt(np.sum(u * u, axis=-1))
    lv = np.sqrt(np.sum(v * v, axis=-1))
    cross = np.linalg.norm(np.cross(u, v), axis=-1)
    denom = lu * lv + np.sum(u * v, axis=-1)
    # tan(a/2) = |u x v| / (|u||v| + u.v): accurate for small angles, inf for a reversal
    half_tan = np.divide(cross, denom, out=np.full_like(cross, np.inf), where=denom > 0)
    half_tan = np.where((lu == 0) | (lv == 0), 0.0, half_tan)
    shorter = np.minimum(lu, lv)
    return np.divide(shorter, 2.0 * half_tan, out=np.full_like(shorter, np.inf), where=half_tan > 1e-12)


def climb_angles(path: np.ndarray) -> np.ndarray:
    """Flight-path angle of each segment, ``atan2(dz, hypot(dx, dy))`` (rad): ``(..., M-1)``.

    Positive climbing, negative descending.
    """
    d = segments(path)
    return np.arctan2(d[..., 2], np.hypot(d[..., 0], d[..., 1]))
