"""The horizontal track of a sortie: lanes, turns and transits joined into one polyline, resampled.

A :class:`Track` collects pieces with a phase (``transit``, ``turn``, ``lane``), the lane
pieces the sprayer may open on, and the planned altitude of transits;
:func:`resampled` turns it into equally spaced samples (the sprayer's switching points
kept exactly) with the altitude each sample aims at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..flight.geometry import along_track
from ..terrain.base import height_clamped
from . import dubins
from .lanes import Leg

PHASES = ("transit", "turn", "lane")
#: Horizontal sample spacing of the mission path (m).
SAMPLE_STEP_M = 2.0


@dataclass
class Track:
    """Horizontal track under construction: samples with phase and the lane piece they spray."""

    xy: list = field(default_factory=list)
    phase: list = field(default_factory=list)
    sprayable: list = field(default_factory=list)  # on a lane's piece inside the field
    z_floor: list = field(default_factory=list)  # planned transit altitude, NaN elsewhere

    def add(self, xy: np.ndarray, phase: str, sprayable=None, z=None) -> None:
        if self.xy and len(xy) and np.allclose(self.xy[-1][-1], xy[0]):
            xy = xy[1:]  # the joint is already there
            if sprayable is not None:
                sprayable = sprayable[1:]
            if z is not None:
                self.z_floor[-1][-1] = z[0]  # a transit's first altitude is the joint's
                z = z[1:]
        if not len(xy):
            return
        self.xy.append(np.asarray(xy, float))
        self.phase.append(np.full(len(xy), PHASES.index(phase), dtype=np.int8))
        self.sprayable.append(np.zeros(len(xy), bool) if sprayable is None else np.asarray(sprayable, bool))
        self.z_floor.append(np.full(len(xy), np.nan) if z is None else np.asarray(z, float))

    def arrays(self):
        return (np.concatenate(self.xy), np.concatenate(self.phase), np.concatenate(self.sprayable),
                np.concatenate(self.z_floor))


def resample_track(xy: np.ndarray, keep: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples every ``step`` metres along a polyline, plus the vertices flagged in ``keep``.

    Equal steps (at most ``step``, between consecutive kept vertices) keep the fillet
    model of :meth:`~agrifly.flight.geometry.Segments.turn_radii` honest at joints between
    pieces sampled differently, and no sliver segment is left next to a kept vertex; the kept
    vertices (where the sprayer opens or closes, on straight lanes) are exact.

    Returns
    -------
    s_new : ndarray, shape (K,)
        Along-track positions (m) of the new samples.
    s_old : ndarray, shape (M,)
        Along-track positions of the given vertices.
    """
    s_old = along_track(xy)
    breaks = np.unique(np.concatenate([[0.0, s_old[-1]], s_old[keep]]))
    out = [breaks[:1]]
    for a, b in zip(breaks[:-1], breaks[1:]):  # equal steps between kept vertices: no sliver segments
        n = max(1, int(math.ceil((b - a) / step - 1e-9)))
        out.append(np.linspace(a, b, n + 1)[1:])
    s_new = np.concatenate(out)
    return s_new, s_old


def resampled(track: Track, terrain, spray_agl: float):
    """One sortie's track every :data:`SAMPLE_STEP_M` (:func:`resample_track`): xy, phase, sprayable,
    target altitude and ground height of each sample."""
    xy, phase, sprayable, z_transit = track.arrays()
    changes = np.zeros(len(xy), bool)
    changes[1:-1] = sprayable[1:-1] != (sprayable[:-2] & sprayable[2:])  # the piece ends
    changes[[0, -1]] = True
    s_new, s_old = resample_track(xy, changes, SAMPLE_STEP_M)
    seg = np.clip(np.searchsorted(s_old, s_new, side="right") - 1, 0, len(xy) - 2)  # segment of each sample
    new_xy = np.column_stack([np.interp(s_new, s_old, xy[:, 0]), np.interp(s_new, s_old, xy[:, 1])])
    new_phase = phase[seg + 1]  # a segment belongs to the piece that added its end vertex
    seg_spray = sprayable[seg] & sprayable[seg + 1]
    at_vertex = np.isin(s_new, s_old[changes])
    vertex = np.searchsorted(s_old, s_new)
    new_spray = np.where(at_vertex, sprayable[np.minimum(vertex, len(xy) - 1)], seg_spray)
    valid = ~np.isnan(z_transit)
    ground = height_clamped(terrain, new_xy[:, 0], new_xy[:, 1])
    # the spray height on lanes; elsewhere (turns, lead-ins) only the clearance floor applies
    target = np.where(new_phase == PHASES.index("lane"), ground + spray_agl, -np.inf)
    if valid.any():  # the planned transit altitudes (home and end included)
        transit = new_phase == PHASES.index("transit")
        transit[[0, -1]] = True
        target[transit] = np.interp(s_new[transit], s_old[valid], z_transit[valid])
    return new_xy, new_phase, new_spray, target, ground


def leg_samples(leg: Leg, step: float):
    """Samples of a leg every ``step`` m or less, with the sprayed piece's ends among them, and
    which samples lie on the sprayed piece."""
    length = float(np.hypot(*(leg.exit - leg.entry)))
    n = max(2, int(math.ceil(length / step)) + 1)
    t = np.linspace(0.0, length, n)
    u = (leg.exit - leg.entry) / max(length, 1e-12)
    a = float((leg.spray_from - leg.entry) @ u)
    b = float((leg.spray_to - leg.entry) @ u)
    # the piece's own ends are samples, so the sprayer opens and closes exactly there
    t = np.unique(np.concatenate([t, [a, b]]))
    xy = leg.entry[None, :] + t[:, None] * u[None, :]
    return xy, (t >= a - 1e-9) & (t <= b + 1e-9)


def dubins_samples(p0, h0, p1, h1, radius: float, step: float) -> np.ndarray:
    """``(K, 2)`` samples of the shortest Dubins path between two poses."""
    _, word, pieces = dubins.shortest(p0, h0, p1, h1, radius)
    return dubins.sample(p0, h0, int(word), pieces, radius, step)[:, :2]


def turn_samples(legs: list[Leg], radius: float, step: float) -> list[np.ndarray]:
    """``(K, 2)`` samples of the Dubins turn from each leg's exit to the next leg's entry (the
    shortest paths found in one vectorised call), ``len(legs) - 1`` of them."""
    if len(legs) < 2:
        return []
    p0 = np.array([g.exit for g in legs[:-1]])
    h0 = np.array([g.heading for g in legs[:-1]])
    _, word, pieces = dubins.shortest(p0, h0, np.array([g.entry for g in legs[1:]]),
                                      np.array([g.heading for g in legs[1:]]), radius)
    return [dubins.sample(p0[j], h0[j], int(word[j]), pieces[j], radius, step)[:, :2] for j in range(len(legs) - 1)]


def heading(a, b) -> float:
    """Direction (rad from east) from ``a`` to ``b``."""
    d = np.asarray(b, float) - np.asarray(a, float)
    return math.atan2(d[1], d[0])


def add_legs(track: Track, legs: list[Leg], radius: float, link=None) -> None:
    """The lanes of ``legs`` and the Dubins turns between them, onto ``track``.

    ``link(j, leg, next_leg, turn)``, when given, may replace a turn (its samples ``turn``) by
    other pieces: a list of ``(xy, phase, z)`` (a link planned around a no-fly zone), or None
    to keep the turn.
    """
    turns = turn_samples(legs, radius, SAMPLE_STEP_M)
    for j, leg in enumerate(legs):
        xy, sprayable = leg_samples(leg, SAMPLE_STEP_M)
        track.add(xy, "lane", sprayable=sprayable)
        if j + 1 < len(legs):
            nxt, turn = legs[j + 1], turns[j]
            pieces = None if link is None else link(j, leg, nxt, turn)
            if pieces is None:
                track.add(turn, "turn")
            else:
                for piece, phase, z in pieces:
                    track.add(piece, phase, z=z)


def spraying_segments(sprayable, agl, aircraft) -> np.ndarray:
    """Which segments of a sampled track spray, shape (M - 1,): both ends sprayable and in the
    spraying band (``FixedWing.in_spray_band``) -- the sprayer rule of a cover mission."""
    ok = np.asarray(sprayable, bool) & aircraft.in_spray_band(agl)
    return ok[:-1] & ok[1:]
