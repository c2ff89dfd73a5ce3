"""Waypoints thinned from a sampled path, the sprayer's switching points kept exactly.

Douglas-Peucker in 3D with a tolerance (default 1 m): every dropped sample lies within the
tolerance of the straight leg between the kept waypoints around it, so the thinned polyline
never departs from the sampled path by more than the tolerance.  A mission's path is thinned
run by run between the samples where the sprayer changes (and where a sortie ends), which
are always waypoints: the sprayer commands then sit exactly where the sprayer opens and
closes.
"""

from __future__ import annotations

import numpy as np

from ..errors import require_positive


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points ``p (K, 3)`` to the segment ``a``-``b``."""
    ab = b - a
    l2 = float(ab @ ab)
    t = np.zeros(len(p)) if l2 == 0 else np.clip((p - a) @ ab / l2, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def thin(points: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of the samples kept by Douglas-Peucker in 3D (first and last always kept).

    Parameters
    ----------
    points : ndarray, shape (M, 3)
    tolerance : float
        Largest allowed distance (m) of a dropped sample from its leg.
    """
    tol = require_positive("waypoint tolerance", tolerance)
    pts = np.asarray(points, dtype=float)
    keep = np.zeros(len(pts), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(pts) - 1)]
    while stack:  # iterative, so long paths do not hit the recursion limit
        a, b = stack.pop()
        if b - a < 2:
            continue
        d = distance_to_segment(pts[a + 1 : b], pts[a], pts[b])
        k = int(np.argmax(d))
        if d[k] > tol:
            m = a + 1 + k
            keep[m] = True
            stack.extend(((a, m), (m, b)))
    return np.nonzero(keep)[0]


def max_deviation(path: np.ndarray, kept: np.ndarray) -> float:
    """Largest distance of any sample of ``path`` from the thinned polyline through ``kept``."""
    worst = 0.0
    for a, b in zip(kept[:-1], kept[1:]):
        if b - a > 1:
            worst = max(worst, float(distance_to_segment(path[a + 1 : b], path[a], path[b]).max()))
    return worst


def thin_between(path: np.ndarray, breaks, tolerance: float) -> np.ndarray:
    """:func:`thin` run by run between the sample indices ``breaks`` (each of which is kept)."""
    b = np.unique(np.concatenate([[0, len(path) - 1], np.asarray(breaks, dtype=int)]))
    return np.unique(np.concatenate([a + thin(path[a:c + 1], tolerance) for a, c in zip(b[:-1], b[1:])]))


def sprayer_waypoints(path: np.ndarray, spray: np.ndarray, tolerance: float):
    """Waypoint indices of one sortie's path and the sprayer command after each (1 open, 0 close, -1 none).

    ``spray[i]`` is the sprayer's state on the segment from sample ``i``; the samples where it
    changes are waypoints.
    """
    spray = np.asarray(spray, bool)
    change = np.nonzero(np.diff(spray[:-1].astype(np.int8)) != 0)[0] + 1
    idx = thin_between(path, change, tolerance)
    cmd = np.full(len(idx), -1, dtype=int)
    for n, i in enumerate(idx):
        if i == len(spray) - 1:
            continue
        before = bool(spray[i - 1]) if i > 0 else False
        if bool(spray[i]) != before:
            cmd[n] = int(spray[i])
    return idx, cmd
