"""Per-segment and per-vertex geometry of sampled paths, batched over ``(..., M, 3)``.

:class:`Segments` computes the segment components once; the objective
(:mod:`agrifly.cost`) and the feasibility report (:mod:`agrifly.feasibility`) both
derive everything from it, so they judge a path the same way.  Components are kept
as separate ``(..., M-1)`` arrays: reductions then run over the long sample axis,
never over a length-3 axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class Segments:
    """Segment vectors of sampled paths.

    Attributes
    ----------
    dx, dy, dz : ndarray, shape (..., M-1)
        Components of each segment (m).
    horizontal : ndarray, shape (..., M-1)
        ``hypot(dx, dy)`` (m).
    length : ndarray, shape (..., M-1)
        3D length (m).
    """

    dx: np.ndarray
    dy: np.ndarray
    dz: np.ndarray
    horizontal: np.ndarray
    length: np.ndarray

    @classmethod
    def of(cls, path) -> "Segments":
        path = np.asarray(path, dtype=float)
        return cls.of_components(path[..., 0], path[..., 1], path[..., 2])

    @classmethod
    def of_components(cls, x, y, z) -> "Segments":
        """From sample coordinates ``x, y, z`` each shaped ``(..., M)``."""
        dx = x[..., 1:] - x[..., :-1]
        dy = y[..., 1:] - y[..., :-1]
        dz = z[..., 1:] - z[..., :-1]
        horizontal = np.sqrt(dx * dx + dy * dy)
        length = np.sqrt(dx * dx + dy * dy + dz * dz)
        return cls(dx, dy, dz, horizontal, length)

    @cached_property
    def _dot_cross(self) -> tuple[np.ndarray, np.ndarray]:
        """``u.v`` and ``|u x v|`` of consecutive segments u, v: each ``(..., M-2)`` (computed once)."""
        ax, ay, az = self.dx[..., :-1], self.dy[..., :-1], self.dz[..., :-1]
        bx, by, bz = self.dx[..., 1:], self.dy[..., 1:], self.dz[..., 1:]
        dot = ax * bx + ay * by + az * bz
        cx = ay * bz - az * by
        cy = az * bx - ax * bz
        cz = ax * by - ay * bx
        return dot, np.sqrt(cx * cx + cy * cy + cz * cz)

    def turn_cosines(self) -> np.ndarray:
        """Cosine of the angle between consecutive segments: ``(..., M-2)``.

        A zero-length segment counts as no turn (cosine 1).
        """
        dot, _ = self._dot_cross
        denom = self.length[..., :-1] * self.length[..., 1:]
        cos = np.divide(dot, denom, out=np.ones_like(dot), where=denom > 0)
        return np.clip(cos, -1.0, 1.0)

    def turn_radii(self) -> np.ndarray:
        """Largest fillet radius that fits each interior vertex (m): ``(..., M-2)``.

        A turn of angle ``a`` between segments of lengths ``L1``, ``L2`` can be flown on
        a circular fillet of radius ``R`` when ``R tan(a/2) <= min(L1, L2) / 2`` (each
        segment is shared by two fillets), so the vertex allows at most
        ``R = min(L1, L2) / (2 tan(a/2))``.  Straight vertices give ``inf``, a reversal
        0.  For densely sampled smooth curves this tends to the radius of curvature.
        """
        dot, cross = self._dot_cross
        lu, lv = self.length[..., :-1], self.length[..., 1:]
        denom = lu * lv + dot
        # tan(a/2) = |u x v| / (|u||v| + u.v): accurate for small angles, inf for a reversal
        half_tan = np.divide(cross, denom, out=np.full_like(cross, np.inf), where=denom > 0)
        half_tan = np.where((lu == 0) | (lv == 0), 0.0, half_tan)
        shorter = np.minimum(lu, lv)
        return np.divide(shorter, 2.0 * half_tan, out=np.full_like(shorter, np.inf), where=half_tan > 1e-12)

    def climb_angles(self) -> np.ndarray:
        """Flight-path angle ``atan2(dz, hypot(dx, dy))`` of each segment (rad), climbing > 0."""
        return np.arctan2(self.dz, self.horizontal)


def compass_deg(heading: float) -> float:
    """Compass bearing (deg from north, clockwise, to 0.1 deg) of a heading (rad, counter-clockwise from +x)."""
    return round((90.0 - math.degrees(heading)) % 360.0, 1)


def turn_cosines(path) -> np.ndarray:
    """See :meth:`Segments.turn_cosines`."""
    return Segments.of(path).turn_cosines()


def turn_radii(path) -> np.ndarray:
    """See :meth:`Segments.turn_radii`."""
    return Segments.of(path).turn_radii()


def climb_angles(path) -> np.ndarray:
    """See :meth:`Segments.climb_angles`."""
    return Segments.of(path).climb_angles()


def distinct(path) -> np.ndarray:
    """Indices of the vertices of a polyline ``(M, K)`` that do not exactly repeat the one before them."""
    path = np.asarray(path, dtype=float)
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.any(path[1:] != path[:-1], axis=1)
    return np.flatnonzero(keep)


def without_repeats(path) -> np.ndarray:
    """A polyline ``(M, K)`` without the vertices that exactly repeat the one before them."""
    path = np.asarray(path, dtype=float)
    kept = distinct(path)
    return path if len(kept) == len(path) else path[kept]


def sortie_cuts(sortie) -> np.ndarray:
    """Where each sortie after the first begins in a per-sample ``sortie`` column (a run of equal numbers is
    one sortie), for :func:`numpy.split`; none for ``None`` (one sortie)."""
    return np.zeros(0, dtype=int) if sortie is None else np.flatnonzero(np.diff(np.asarray(sortie))) + 1


def along_track(xy) -> np.ndarray:
    """Horizontal distance (m) of each vertex from the first along a polyline ``(..., M, 2+)``: ``(..., M)``."""
    xy = np.asarray(xy, dtype=float)
    step = np.hypot(np.diff(xy[..., 0], axis=-1), np.diff(xy[..., 1], axis=-1))
    return np.concatenate([np.zeros(step.shape[:-1] + (1,)), np.cumsum(step, axis=-1)], axis=-1)


def densify_linear(path: np.ndarray, step: float) -> np.ndarray:
    """A polyline ``(M, K)`` with vertices added on each segment so that none is longer than
    ``step`` horizontally (the given vertices kept; the added ones on the straight segments)."""
    path = np.asarray(path, dtype=float)
    seg = np.hypot(*np.diff(path[:, :2], axis=0).T)
    n = np.maximum(1, np.ceil(seg / step).astype(int))
    k = np.repeat(np.arange(len(seg)), n)
    j = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n) + 1
    t = (j / n[k])[:, None]
    return np.concatenate([path[:1], path[k] + t * (path[k + 1] - path[k])])
