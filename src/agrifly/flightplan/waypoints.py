"""Waypoints thinned from a sampled path, the sprayer's switching points kept exactly.

Douglas-Peucker in 3D with a tolerance (default 1 m): every dropped sample lies within the
tolerance of the straight leg between the kept waypoints around it, so the thinned polyline
never departs from the sampled path by more than the tolerance.  A mission's path is thinned
run by run between the samples where the sprayer changes (and where a sortie ends), which
are always waypoints: the sprayer commands then sit exactly where the sprayer opens and
closes.

The tolerance bounds the legs' distance from the path, not their height over the ground: a leg cut
across a slope, a ridge or a no-fly zone's corner can come closer to the ground than any sample.  So
the legs as the autopilot flies them (altitude linear along each, :func:`legs_flown`) are checked
against the margin, the ceiling and the no-fly zones, and where one breaks them, the sample farthest
from it is kept too (:func:`kept_clear`), leg by leg, until none does where the path itself does not.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..errors import require_positive
from ..flight.geometry import along_track, densify_linear
from ..flight.vertical import margin_floor
from ..terrain.base import height_beyond

#: Sample step (m) of the legs checked between waypoints (as the take-off and landing lines are).
LEG_STEP_M = 2.0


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


def sprayer_waypoints(path: np.ndarray, spray: np.ndarray, tolerance: float) -> np.ndarray:
    """Waypoint indices of one sortie's path, thinned to ``tolerance``: ``spray[i]`` is the sprayer's state
    on the segment from sample ``i``, and the samples where it changes are waypoints."""
    spray = np.asarray(spray, bool)
    change = np.nonzero(np.diff(spray[:-1].astype(np.int8)) != 0)[0] + 1
    return thin_between(path, change, tolerance)


def sprayer_commands(idx: np.ndarray, spray: np.ndarray) -> np.ndarray:
    """The sprayer command after each waypoint ``idx`` (1 open, 0 close, -1 none) for ``spray``
    (:func:`sprayer_waypoints`)."""
    spray = np.asarray(spray, bool)
    cmd = np.full(len(idx), -1, dtype=int)
    for n, i in enumerate(idx):
        if i == len(spray) - 1:
            continue
        before = bool(spray[i - 1]) if i > 0 else False
        if bool(spray[i]) != before:
            cmd[n] = int(spray[i])
    return cmd


class Legs(NamedTuple):
    """The legs between waypoints sampled as flown (:func:`legs_flown`), each array ``(L,)`` but ``xyz``."""

    xyz: np.ndarray  #: (L, 3) samples, altitude linear along each leg
    leg: np.ndarray  #: the leg of each sample (its first: the leg it starts), int
    along_m: np.ndarray  #: horizontal distance along the legs (m)
    short_m: np.ndarray  #: how far below the margin (negative: above it)
    agl_m: np.ndarray  #: height above the ground
    known: np.ndarray  #: ground under it known (within the terrain read), bool
    in_zone: np.ndarray  #: within a no-fly zone's margin, bool
    at_waypoint: np.ndarray  #: the sample is a waypoint, bool

    def faults(self, ceiling_m: float) -> np.ndarray:
        """Each sample that breaks the margin or ``ceiling_m`` above the ground, enters a no-fly zone's
        margin or leaves the terrain read, bool ``(L,)``."""
        return (self.short_m > 1e-6) | (self.agl_m > ceiling_m + 1e-6) | self.in_zone | ~self.known


def legs_flown(spec, points: np.ndarray, step: float = LEG_STEP_M) -> Legs:
    """The legs between the waypoints ``points`` ``(K, 3)`` as ArduPlane flies them, altitude linear along
    each, sampled every ``step`` m, measured against ``spec``'s margin (its clearance and hazards,
    :func:`~agrifly.flight.vertical.margin_floor`) and no-fly zones."""
    points = np.asarray(points, dtype=float)
    seg = np.hypot(*np.diff(points[:, :2], axis=0).T)
    n = np.maximum(1, np.ceil(seg / step).astype(int))  # as densify_linear splits each leg
    xyz = densify_linear(points, step)
    leg = np.concatenate([[0], np.repeat(np.arange(len(seg)), n)])
    at_waypoint = np.zeros(len(xyz), bool)
    at_waypoint[np.concatenate([[0], np.cumsum(n)])] = True
    ground, known = height_beyond(spec.site.terrain, xyz[:, 0], xyz[:, 1])
    hz = spec.safety.hazards
    short = margin_floor(xyz[:, 0], xyz[:, 1], ground, spec.clearance_m, hz) - xyz[:, 2]
    zone = hz.zone_depth(xyz[:, 0], xyz[:, 1]) > 0 if hz.zones else np.zeros(len(xyz), bool)
    return Legs(xyz, leg, along_track(xyz), short, xyz[:, 2] - ground, known, zone, at_waypoint)


def kept_clear(spec, path: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """The waypoint indices ``kept`` of ``path`` ``(M, 3)`` with samples added where a leg between them,
    as flown (:func:`legs_flown`), breaks the margin, the ceiling or a no-fly zone's margin: the sample of
    the leg's span farthest from it (Douglas-Peucker's split), round by round, until no leg over more than
    one of the path's segments does.  A leg of one segment is the path itself, checked as the path; a leg over
    samples of the path that break them itself is left as it is (the path is not flyable there)."""
    kept = np.asarray(kept, dtype=int)
    ceiling = spec.flight_aircraft.max_agl_m
    # where the path's own samples break them, the path is not flyable there (its check says so): a leg across them
    # is left as thinned, since more waypoints would not mend it (and had ended 2 m apart, closer than the
    # acceptance radius allows, on an unflyable cover of map1's steepest ground)
    own = np.concatenate([[0], np.cumsum(legs_flown(spec, path, step=math.inf).faults(ceiling))])
    for _ in range(len(path)):  # each round adds a sample: at most every one
        legs = legs_flown(spec, path[kept])
        bad = np.zeros(len(kept) - 1, bool)
        bad[legs.leg[legs.faults(ceiling) & ~legs.at_waypoint]] = True  # one at a waypoint is the path's own sample's
        bad &= (np.diff(kept) > 1) & (own[kept[1:] + 1] == own[kept[:-1]])  # and the path clear over the leg's span
        if not bad.any():
            return kept
        split = [a + 1 + int(np.argmax(distance_to_segment(path[a + 1:b], path[a], path[b])))
                 for a, b in zip(kept[:-1][bad], kept[1:][bad])]
        kept = np.union1d(kept, split)
    return kept
