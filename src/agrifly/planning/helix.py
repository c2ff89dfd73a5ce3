"""Helical climbs and descents: the terrain-following encoding with a loop count per node.

A fixed-wing aircraft that must climb or descend more than its route allows circles (ArduPlane's
``NAV_LOITER_TO_ALT``; the high-altitude case of Dubins-airplane paths, Owen, Beard & McLain,
"Implementing Dubins Airplane Paths on Fixed-Wing UAVs", Handbook of Unmanned Aerial Vehicles,
Springer 2015).  :class:`HelicalEncoding` adds signed loop counts to the decision vector, one per
*helix station*: the second sample (just after the start), each control node's sample, and the
last but one (just before the end).  ``l_k`` gives ``n_k = round(|l_k|)`` full turns (at most
``max_turns``) on a circle tangent to the track at the station, to the left for ``l_k > 0``, to
the right for ``l_k < 0``.  The
circle's radius is the track's curve radius, ``CURVE_RADIUS_FACTOR R_min``, so that the rule that
keeps the derived path's 3D turns within ``R_min`` (horizontal and vertical curvature together)
holds on the helix too.

The helix is part of the sampled path, not a side note: each station owns ``S`` samples, placed on
its circle at ``n_k`` turns (angle ``2 pi n_k j / S``, ``j = 1..S``; the last one back at the
tangent point) and, when ``n_k = 0``, all at the tangent point (repeated samples: zero-length
segments, which every check and cost counts as no turn).  The floor under the circle (its ground,
the margin, the hazards), the one flyable-profile derivation
(:func:`agrifly.flight.vertical.flyable_profile`) over the whole sample sequence, and every check
(clearance, ceiling, turn radius, gradient, no-fly zones, the terrain's bounds) are then the same
as on the rest of the path: exact at the samples, as everywhere.  The altitude changes along the
helix at the profile's gradient, within the climb and dive limits less their margin.

The angular step ``2 pi max_turns / S`` is small enough that the kink where the track meets the
circle (half a step) keeps the fillet radius of :meth:`agrifly.flight.geometry.Segments.turn_radii`
above ``R_min`` on track segments as short as the mission's sample spacing.

:func:`agrifly.planning.plan.plan_batch` uses this encoding only for the seeds whose search
without circles found no flyable path (``helices="auto"``), so that missions that can be flown
without circling are planned exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError, require_int_at_least
from ..terrain.base import height_clamped
from .encoding import TerrainFollowingEncoding, apply_basis

#: Default largest number of full turns at one node.
DEFAULT_MAX_TURNS = 2
#: Largest angular step (deg) between helix samples.
MAX_STEP_DEG = 15.0


@dataclass(frozen=True)
class HelicalEncoding(TerrainFollowingEncoding):
    """Terrain-following paths that may circle at their nodes (module docstring).

    Decision vector layout (``D = 3 n_nodes + 2``): ``[c_1 .. c_n, h_1 .. h_n, l_0 .. l_{n+1}]``,
    the offsets and heights of :class:`TerrainFollowingEncoding`, then the signed loop counts of
    the ``n + 2`` stations (after the start, at each node, before the end) in
    ``[-(max_turns + 0.49), max_turns + 0.49]``.

    Parameters
    ----------
    max_turns : int
        Largest number of full turns at one node (>= 1, default 2).
    Other parameters as :class:`TerrainFollowingEncoding`.

    Attributes
    ----------
    slot_samples : int
        Samples ``S`` each station's helix owns; a decoded path has ``n_samples + (n_nodes + 2) S``.
    helix_radius_m : float
        Horizontal radius of every helix (m).
    """

    max_turns: int = DEFAULT_MAX_TURNS
    slot_samples: int = field(init=False, repr=False)
    _layout: tuple = field(init=False, repr=False)

    def __post_init__(self):
        super().__post_init__()
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        turns = require_int_at_least("max_turns", self.max_turns, 1)
        set_("max_turns", turns)
        n = self.n_nodes
        reach = turns + 0.49
        set_("lower", np.concatenate([self.lower, np.full(n + 2, -reach)]))
        set_("upper", np.concatenate([self.upper, np.full(n + 2, reach)]))
        # the step at which the entry kink (half a step) keeps the fillet radius above R_min on a
        # track segment of the mission's sample spacing d: d >= 2 R_min tan(step / 4), with 20 % to spare
        kink = 0.8 * 4.0 * math.atan(self.sample_spacing_m / (2.0 * self.aircraft.r_min_m))
        step = min(math.radians(MAX_STEP_DEG), kink)
        set_("slot_samples", int(math.ceil(turns * 2.0 * math.pi / step)))
        m, s = self.n_samples, self.slot_samples
        at = np.concatenate([[1], np.rint(self.stations * (m - 1)).astype(int), [m - 2]])
        if np.unique(at).size != at.size or np.any(np.diff(at) <= 0):
            raise AgriflyInputError(f"{n} nodes over {m} samples put two helices on one sample: use more samples")
        # where each track sample and each station's helix samples go in the decoded sequence
        track_pos = np.arange(m) + s * np.searchsorted(at, np.arange(m), side="left")
        slot_pos = [at[k] + 1 + k * s + np.arange(s) for k in range(at.size)]
        set_("_layout", (at, track_pos, slot_pos))

    @property
    def dim(self) -> int:
        """Decision dimension ``D = 3 n_nodes + 2``."""
        return 3 * self.n_nodes + 2

    @property
    def formulation(self) -> str:
        return "terrain-following"

    @property
    def layout(self) -> str:
        return ("cross-track offsets c_1..c_n (m, left of start->end), heights above ground h_1..h_n (m), then signed "
                "loop counts l_0..l_{n+1} (turns, + left) after the start, at each node and before the end")

    @property
    def helix_radius_m(self) -> float:
        return self.curve_radius_m

    @property
    def samples_per_path(self) -> int:
        return self.n_samples + (self.n_nodes + 2) * self.slot_samples

    def turns(self, X) -> np.ndarray:
        """Signed full turns at each station, ``(..., n_nodes + 2)`` integers (> 0 left, < 0 right)."""
        loops = np.asarray(X, dtype=float)[..., 2 * self.n_nodes:]
        return (np.sign(loops) * np.minimum(np.rint(np.abs(loops)), self.max_turns)).astype(int)

    def seed_routes(self) -> np.ndarray:
        """Structured starting points: the terrain-following seeds with no loops; the direct line
        with one and with ``max_turns`` turns at each station alone, with ``max_turns`` at every
        station, and with the turns the direct line lacks (its start's raise over the climb per turn,
        taken from the first station on; its end's over the descent per turn, from the last back),
        each on either side (``23 + 4 (n_nodes + 2) + 4`` rows)."""
        base = super().seed_routes()
        n, most, k_all = self.n_nodes, self.max_turns, self.n_nodes + 2
        X = np.concatenate([base, np.zeros((len(base), k_all))], axis=1)
        shapes = [np.eye(k_all)[k] * turns for k in range(k_all) for turns in sorted({1, most})]
        shapes.append(np.full(k_all, float(most)))
        up_start, up_end = (float(v) for v in self.end_raises(X[0]))
        per_turn = 2.0 * np.pi * self.helix_radius_m
        climb, dive = (math.tan(math.radians(a - 0.5)) for a in (self.aircraft.max_climb_deg, self.aircraft.max_dive_deg))
        lack = np.zeros(k_all)
        for raise_m, tan_, order in ((up_start, climb, range(k_all)), (up_end, dive, range(k_all - 1, -1, -1))):
            left = math.ceil(raise_m / max(tan_ * per_turn, 1e-9)) if raise_m > 0 else 0
            for k in order:
                take = min(most - lack[k], left)
                lack[k] += take
                left -= take
        shapes.append(lack)
        extra = []
        for shape in shapes:
            for side in (1.0, -1.0):
                row = X[0].copy()
                row[2 * n:] = side * shape
                extra.append(row)
        return np.clip(np.vstack([X, np.array(extra)]), self.lower, self.upper)

    def _derive_rows(self, X):
        """``x, y, z, raise_start, raise_end, ground`` of vectors ``(B, D)``, each path ``samples_per_path`` long."""
        X = np.asarray(X, dtype=float)
        x, y = self._smoothed_track(self._split(X)[0])
        at, track_pos, slot_pos = self._layout
        rows, m = x.shape
        total = self.samples_per_path
        xf, yf = np.empty((rows, total)), np.empty((rows, total))
        xf[:, track_pos], yf[:, track_pos] = x, y
        turns = self.turns(X)
        looped = turns != 0  # (B, stations): most stations of a population carry no loop
        r = self.helix_radius_m
        j = np.arange(1, self.slot_samples + 1) / self.slot_samples
        for k, i in enumerate(at):
            # no loop: the station's samples repeat the tangent point exactly (most stations of a population)
            xf[:, slot_pos[k]], yf[:, slot_pos[k]] = x[:, i, None], y[:, i, None]
            loop = looped[:, k]
            if not np.any(loop):
                continue
            xl, yl, tl = x[loop], y[loop], turns[loop, k]
            hx, hy = xl[:, i + 1] - xl[:, i - 1], yl[:, i + 1] - yl[:, i - 1]  # the track's heading at the node
            norm = np.maximum(np.hypot(hx, hy), 1e-12)
            ux, uy = hx / norm, hy / norm
            side = np.where(tl < 0, -1.0, 1.0)
            cx, cy = xl[:, i] - side * r * uy, yl[:, i] + side * r * ux  # centre on the left (side 1) or right
            theta = side[:, None] * 2.0 * np.pi * np.abs(tl)[:, None] * j  # counter-clockwise for left
            ox, oy = xl[:, i] - cx, yl[:, i] - cy
            c, s = np.cos(theta), np.sin(theta)
            xf[np.ix_(loop, slot_pos[k])] = cx[:, None] + c * ox[:, None] - s * oy[:, None]
            yf[np.ix_(loop, slot_pos[k])] = cy[:, None] + s * ox[:, None] + c * oy[:, None]
        wanted_track = apply_basis(self.basis, self.nodes(X)[..., 2])
        wanted = np.empty((rows, total))
        wanted[:, track_pos] = wanted_track
        for k, i in enumerate(at):
            wanted[:, slot_pos[k]] = wanted_track[:, i, None]
        return (xf, yf, *self._profile(xf, yf, wanted, self._ground(xf, yf, looped)))

    def _ground(self, xf, yf, looped):
        """The heights under decoded samples ``(B, samples_per_path)``, each computed once: a station
        without a loop repeats its tangent point, and its samples take that point's height (most
        stations have none, and Eq. 1's hills cost a helix stage a third of its time)."""
        at, track_pos, slot_pos = self._layout
        own = np.zeros(xf.shape, dtype=bool)
        own[:, track_pos] = True
        for k in range(at.size):
            own[np.ix_(looped[:, k], slot_pos[k])] = True
        ground = np.empty(xf.shape)
        ground[own] = height_clamped(self.terrain, xf[own], yf[own])
        for k, i in enumerate(at):
            done = ~looped[:, k]
            ground[np.ix_(done, slot_pos[k])] = ground[done, track_pos[i], None]
        return ground

    def helices(self, X, path=None) -> list[dict]:
        """The helices of one decision vector ``(D,)``: station (``start``, ``node k``, ``end``), turns,
        direction, centre, radius and
        the altitudes at which each is entered and left (from ``path``, its decoded samples)."""
        X = np.asarray(X, dtype=float).reshape(-1)
        path = self.decode(X) if path is None else path
        at, track_pos, slot_pos = self._layout
        out = []
        for k, t in enumerate(self.turns(X)):
            if t == 0:
                continue
            i = at[k]
            p = path[track_pos[i]]
            first, last = p, path[slot_pos[k][-1]]
            # the centre: the tangent point moved one radius across the heading
            a, b = path[track_pos[i - 1]], path[track_pos[i + 1]]
            u = (b[:2] - a[:2]) / max(float(np.hypot(*(b[:2] - a[:2]))), 1e-12)
            side = 1.0 if t > 0 else -1.0
            centre = p[:2] + side * self.helix_radius_m * np.array([-u[1], u[0]])
            where = "start" if k == 0 else "end" if k == len(at) - 1 else f"node {k}"
            out.append({"station": where, "turns": int(abs(t)), "direction": "left" if t > 0 else "right",
                        "centre": [float(centre[0]), float(centre[1])], "radius_m": self.helix_radius_m,
                        "from_z": float(first[2]), "to_z": float(last[2]),
                        "climb_m": float(last[2] - first[2])})
        return out
