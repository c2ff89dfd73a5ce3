"""Stage 3 of a cover mission: transits from home to the lanes and back, and links around no-fly zones.

A transit is the straight line to where it meets the lanes, derived and checked as a planned
path (:func:`~agrifly.planning.plan.straight_plan`), where that is flyable; otherwise it is
planned over the terrain by :func:`agrifly.plan` (the mission's spec with the transit's end
points, :meth:`agrifly.spec.MissionSpec.with_route`).  A Dubins path joins it to the lanes.  Where
it meets them is chosen among candidate junctions (:func:`tangent_junctions`, :func:`junctions`),
each judged in full (:func:`best_transit`): flyable first, then on the terrain, clear of zones,
reachable from home within the climb and dive limits, and shortest.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..errors import AgriflyInputError
from ..flight.geometry import along_track, compass_deg
from ..flight.vertical import CLEARANCE_MARGIN_M, profile_raises, safe_floor
from ..planning.plan import plan, straight_plan
from ..terrain.base import height_clamped
from . import dubins
from .lanes import Leg
from .track import SAMPLE_STEP_M, dubins_samples, heading

#: Junction candidates of :func:`junctions` tried per lane end (besides the tangent points).
JUNCTION_CANDIDATES = 3
#: Distances from home (turn radii) of the meeting points tried on a heading asked (:func:`best_transit`'s
#: ``heading``): from the nearest :func:`_meeting_point` allows to a long approach over rising ground.
HEADING_JUNCTIONS_R = (2.0, 3.0, 4.0, 6.0, 9.0, 13.0)


class HeadingNotFlyable(AgriflyInputError):
    """No straight transit on the heading asked is flyable, on the terrain and out of the no-fly zones."""


def transit_summary(res) -> dict:
    """What ``summary.json`` says of a planned transit."""
    return {"algorithm": res.result.algorithm, "seed": res.result.seed, "length_m": res.length_m,
            "feasible": res.feasibility.feasible, "attempts": res.attempts, "wall_time_s": res.result.wall_time_s}


def _tridiagonal_solve(off: np.ndarray, diag: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``x`` with ``A x = rhs`` for the symmetric tridiagonal ``A`` of diagonal ``diag`` ``(n,)``
    and both off-diagonals ``off`` ``(n - 1,)``; ``rhs`` ``(n, K)``.

    Gaussian elimination in the order and with the operations of LAPACK's ``dgtsv`` (the routine
    SciPy's ``solve_banded`` calls for one band each side): ``f = off_i / d_i``, ``d_{i+1} - f off_i``,
    ``r_{i+1} - f r_i``, then ``x_i = (r_i - off_i x_{i+1}) / d_i``; the same bits as the LAPACK of
    SciPy's x86-64 wheels (tested), within rounding of one built to fuse multiply and add.  ``dgtsv`` swaps rows where a sub-diagonal entry
    outweighs the pivot; a natural spline's system never needs it (its diagonal ``2 (h_{i-1} +
    h_i)`` exceeds the sum of its row's off-diagonals, and elimination keeps that), so there is
    none here.  Plain Python floats (IEEE doubles, as numpy's): the recurrence is sequential.
    """
    n = diag.shape[0]
    d, r = diag.tolist(), rhs.tolist()
    f_off = off.tolist()
    for i in range(n - 1):
        f = f_off[i] / d[i]
        d[i + 1] = d[i + 1] - f * f_off[i]
        r[i + 1] = [b - f * a for a, b in zip(r[i], r[i + 1])]
    x = [None] * n
    x[n - 1] = [b / d[n - 1] for b in r[n - 1]]
    for i in range(n - 2, -1, -1):
        x[i] = [(b - f_off[i] * c) / d[i] for b, c in zip(r[i], x[i + 1])]
    return np.array(x, dtype=float).reshape(rhs.shape)


def natural_spline(s: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The natural cubic spline through ``(s_i, y_i)`` at ``t``: ``(N,)``, ``(N, K)`` -> ``(len(t), K)``.

    On each interval ``h_i = s_{i+1} - s_i`` the spline is
    ``y_i + b_i u + M_i u^2 / 2 + (M_{i+1} - M_i) u^3 / (6 h_i)`` with ``u = t - s_i``,
    ``b_i = (y_{i+1} - y_i) / h_i - h_i (2 M_i + M_{i+1}) / 6``, and its second derivatives
    ``M`` solve the tridiagonal system
    ``h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1})``,
    ``d_i = (y_{i+1} - y_i) / h_i``, with ``M_0 = M_{N-1} = 0`` (de Boor, "A Practical Guide to
    Splines", 1978, ch. IV).  The same spline as SciPy's ``CubicSpline(bc_type="natural")``
    (the tests compare them), the system solved by :func:`_tridiagonal_solve`: importing
    ``scipy.interpolate`` for it cost a cover mission 0.24 s of its 1.7 s, ``scipy.linalg``
    0.17 s (issue 26).  ``s`` strictly increasing, ``N >= 3``; ``t`` within ``[s_0, s_{N-1}]``.
    """
    h = np.diff(s)
    d = np.diff(y, axis=0) / h[:, None]
    m = np.zeros_like(y)
    m[1:-1] = _tridiagonal_solve(h[1:-1], 2.0 * (h[:-1] + h[1:]), 6.0 * np.diff(d, axis=0))
    i = np.clip(np.searchsorted(s, t, side="right") - 1, 0, len(s) - 2)
    u, hi = (t - s[i])[:, None], h[i][:, None]
    b = d[i] - hi * (2.0 * m[i] + m[i + 1]) / 6.0
    return y[i] + u * (b + u * (0.5 * m[i] + u * (m[i + 1] - m[i]) / (6.0 * hi)))


def densify(path: np.ndarray, step: float) -> np.ndarray:
    """A smooth path resampled every ``step`` m or less: natural cubic splines of x, y, z over
    the horizontal distance, through every sample (:func:`natural_spline`).  Resampling a
    polyline linearly more finely would sharpen its vertices under the fillet model; the spline
    keeps their curvature."""
    s = along_track(path[:, :2])
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    s, path = s[keep], path[keep]
    if len(s) < 3:
        return path
    n = max(1, int(math.ceil(s[-1] / step)))
    return natural_spline(s, path, np.linspace(0.0, s[-1], n + 1))


def planned(spec, start, end, seed: int, reverse: bool, callback=None, straight: bool = False):
    """A planned transit path ``start -> end`` (or planned ``end -> start`` with the climb and dive
    limits swapped, and reversed: the climb out of a valley planned as a descent into it), and its
    plan; with ``straight``, the straight line (:func:`~agrifly.planning.plan.straight_plan`) where it
    is flyable and None where it is not, no search made."""
    aircraft = spec.aircraft
    if reverse:
        aircraft = replace(aircraft, max_climb_deg=aircraft.max_dive_deg, max_dive_deg=aircraft.max_climb_deg)
        start, end = end, start
    route = spec.with_route(start, end, seed=seed, aircraft=aircraft)
    if straight:
        res = straight_plan(route)
        if res is None or not res.feasibility.feasible:
            return None
    else:
        res = plan(route, callback=callback)
    path = densify(res.path[::-1] if reverse else res.path, 0.5)
    return path, res


def meeting_altitude(spec, q) -> float:
    """Where a transit meets the lanes: the spray height, or the safe floor there if higher."""
    ac, terrain = spec.flight_aircraft, spec.site.terrain
    ground = float(terrain.height(*q))
    q = np.asarray(q, float)
    safe = float(safe_floor(q[None, 0], q[None, 1], np.array([ground]), ac.min_clearance_m, spec.safety.hazards)[0])
    return max(ground + spec.cover.spray_agl_m, safe + CLEARANCE_MARGIN_M)


def _join_off_terrain(spec, p0, h0, p1, h1, radius: float) -> tuple[int, float]:
    """Samples (every 5 m) of the Dubins join that leave the terrain, and the join's length (m)."""
    length, word, pieces = dubins.shortest(p0, h0, p1, h1, radius)
    pts = dubins.sample(p0, h0, int(word), pieces, radius, 5.0)
    return int(np.count_nonzero(~spec.site.terrain.bounds.contains(pts[:, 0], pts[:, 1]))), float(length)


def junctions(spec, point, pose_heading: float, other, radius: float, arrive: bool) -> list[np.ndarray]:
    """Candidate points where a transit meets the lanes, best first by estimate: points 2 to 3
    turn radii from a lane end whose Dubins join (toward or from ``other``, home or the end
    point) stays on the terrain, ordered by join length plus the straight distance to ``other``
    (:func:`_meeting_point` says where one may lie).

    ``arrive``: the transit comes from ``other`` and the join leads into the pose;
    otherwise the join leaves the pose and the transit goes on to ``other``.
    """
    p = np.asarray(point, float)
    other = np.asarray(other, float)[:2]
    found = []
    for d in (2.0 * radius, 3.0 * radius):
        for phi in np.radians(np.arange(0.0, 360.0, 30.0)):
            q = p + d * np.array([math.cos(phi), math.sin(phi)])
            if not _meeting_point(spec, q, other, radius):
                continue
            h = heading(other, q) if arrive else heading(q, other)
            pose = (q, h, p, pose_heading) if arrive else (p, pose_heading, q, h)
            off, length = _join_off_terrain(spec, *pose, radius)
            if off > 0:
                continue
            found.append((length + float(np.hypot(*(q - other))), q))
    found.sort(key=lambda t: t[0])
    return [q for _, q in found[:JUNCTION_CANDIDATES]] or [p.copy()]


def home_raise(spec, transit: np.ndarray, join: np.ndarray, arrive: bool) -> float:
    """How much higher home (or the end point) would have to be for a profile within the
    climb and dive limits over the transit and its join (0 when one exists)."""
    ac, terrain = spec.flight_aircraft, spec.site.terrain
    ground = height_clamped(terrain, join[:, 0], join[:, 1])
    join_floor = safe_floor(join[:, 0], join[:, 1], ground, ac.min_clearance_m, spec.safety.hazards)
    lane_end = -1 if arrive else 0  # the join meets the lane there, at the spray height
    join_floor[lane_end] = max(join_floor[lane_end], ground[lane_end] + spec.cover.spray_agl_m)
    if arrive:
        xy = np.concatenate([transit[:, :2], join[1:]])
        floor = np.concatenate([transit[:, 2], join_floor[1:]])
    else:
        xy = np.concatenate([join[:-1], transit[:, :2]])
        floor = np.concatenate([join_floor[:-1], transit[:, 2]])
    up_start, up_end = profile_raises(floor, along_track(xy), ac, floor[0], floor[-1])
    return up_start if arrive else up_end


def tangent_junctions(spec, point, pose_heading: float, other, radius: float, arrive: bool) -> list[np.ndarray]:
    """Where a straight line from ``other`` (home or the end point) meets one of the lane end's turning
    circles at a tangent (:func:`~agrifly.mission.dubins.tangent_approaches`), the shorter way first:
    from there the arc leads into the lane (``arrive``; else out of it, the line then leaving the
    circle); where ``other`` lies outside both circles, no path of the turn radius from it is shorter
    than the better of the two.  Those where :func:`_meeting_point` allows only."""
    reach = pose_heading if arrive else pose_heading + math.pi  # a departure is an arrival flown backwards
    ways = sorted(dubins.tangent_approaches(np.asarray(other, float)[:2], point, reach, radius), key=lambda w: w[2])
    return [t for t, _, _ in ways if _meeting_point(spec, t, other, radius)]


def _meeting_point(spec, q, other, radius: float) -> bool:
    """Whether a transit may meet the lanes at ``q``: on the terrain, outside every no-fly zone's
    margin (a transit cannot end there), and not so near home (``other``) that it could not climb or
    descend (two turn radii)."""
    q = np.asarray(q, float)
    if not bool(spec.site.terrain.bounds.contains(q[0], q[1])):
        return False
    if float(spec.safety.hazards.zone_depth(q[None, 0], q[None, 1])[0]) > 0:
        return False
    return bool(np.hypot(*(q - np.asarray(other, float)[:2])) >= 2.0 * radius)


def best_transit(spec, leg: Leg, other, radius: float, seed: int, arrive: bool, callback=None, straight: bool = True,
                 heading: float | None = None):
    """The transit and Dubins join between ``other`` and a lane end that are shortest and flyable.

    First the straight lines from ``other`` to the meeting points of :func:`tangent_junctions` and
    :func:`junctions` (:func:`~agrifly.planning.plan.straight_plan`, no search); where one of them
    is flyable with a join on the terrain, clear of no-fly zones and within the climb and dive
    limits from home, the best of those is kept.  Otherwise (a hill or a zone in the way) the
    transits to the points of :func:`junctions` are searched (:func:`agrifly.plan`), and the best
    of all kept.

    ``straight=False``: the searches only (no straight line), as :func:`~agrifly.mission.cover.cover`
    asks for a sortie whose straight transits leave its whole profile not flyable.

    ``heading`` (rad, counter-clockwise from +x): the transit leaves ``other`` on it (``arrive``) or
    arrives there on it, a take-off's or landing's direction: its meeting points then lie on that line
    through ``other`` (:data:`HEADING_JUNCTIONS_R` turn radii ahead of it or behind it), the transit is the
    straight line and the Dubins join the whole turn; :class:`HeadingNotFlyable` where no such line is
    flyable with its join on the terrain and out of the no-fly zones.

    Returns ``(transit path, join samples (K, 2), plan result)``; for ``arrive`` the join
    runs from the transit's end into the leg's entry, otherwise from the leg's exit to the
    transit's start.
    """
    point, other = (leg.entry if arrive else leg.exit), np.asarray(other, float)
    if heading is not None:
        return _on_heading(spec, leg, other, radius, seed, arrive, heading)
    found = junctions(spec, point, leg.heading, other, radius, arrive)
    best = None
    for q in (tangent_junctions(spec, point, leg.heading, other, radius, arrive) + found) if straight else []:
        best = _judged(spec, leg, other, q, radius, seed, arrive, best, callback, straight=True)
    # good enough to search no further: flyable, its join on the terrain and out of zones, home raised by
    # at most 1 cm (the key's own threshold; a searched transit with no raise at all is not looked for)
    if best is not None and best[0][:4] == (False, 0, False, False):
        return best[1], best[2], best[3]
    for q in found:
        best = _judged(spec, leg, other, q, radius, seed, arrive, best, callback, straight=False)
    return best[1], best[2], best[3]


def _on_heading(spec, leg: Leg, other: np.ndarray, radius: float, seed: int, arrive: bool, heading: float):
    """:func:`best_transit` on a heading asked (its docstring)."""
    u = np.array([math.cos(heading), math.sin(heading)])
    ahead = 1.0 if arrive else -1.0  # a departure meets the lanes ahead of home, a return comes from behind it
    best = None
    for f in HEADING_JUNCTIONS_R:
        q = other[:2] + ahead * f * radius * u
        if _meeting_point(spec, q, other, radius):
            best = _judged(spec, leg, other, q, radius, seed, arrive, best, None, straight=True)
    if best is None or best[0][:3] != (False, 0, False):
        where = "leaves home" if arrive else "arrives at home" if np.array_equal(other, spec.start) else \
            "arrives at the end point"
        raise HeadingNotFlyable(f"no straight transit that {where} on {compass_deg(heading):.0f} deg is flyable with "
                                "its turn to the lanes on the terrain and out of the no-fly zones")
    return best[1], best[2], best[3]


def _judged(spec, leg: Leg, other, q, radius: float, seed: int, arrive: bool, best, callback, straight: bool):
    """``best`` or the transit to or from meeting point ``q`` with its join, whichever is better:
    ``(key, transit, join, plan)``, the key (not flyable, join samples off the terrain, join in a zone,
    home raised, the raise, length) over the cuts of the transit up to three turn radii from its end."""
    terrain, hz = spec.site.terrain, spec.safety.hazards
    z = meeting_altitude(spec, q)
    if arrive:
        got = planned(spec, other, (q[0], q[1], z), seed, reverse=False, callback=callback, straight=straight)
    else:
        got = planned(spec, (q[0], q[1], z), other, seed, reverse=True, callback=callback, straight=straight)
    if got is None:
        return best
    path, res = got
    # the join may also leave the transit up to 3 turn radii before its end (after its start)
    along = along_track(path[:, :2])
    for cut in (0.0, radius, 2.0 * radius, 3.0 * radius):
        if arrive:
            n = int(np.searchsorted(along, along[-1] - cut, side="right"))
            if n < 2:
                continue
            kept = path[:n]
            pose = (kept[-1, :2], heading(kept[-2, :2], kept[-1, :2]), leg.entry, leg.heading)
        else:
            m = int(np.searchsorted(along, cut, side="left"))
            if m > len(path) - 2:
                continue
            kept = path[m:]
            pose = (leg.exit, leg.heading, kept[0, :2], heading(kept[0, :2], kept[1, :2]))
        join = dubins_samples(*pose, radius, SAMPLE_STEP_M)
        off = int(np.count_nonzero(~terrain.bounds.contains(join[:, 0], join[:, 1])))
        length = float(np.hypot(*np.diff(kept[:, :2], axis=0).T).sum() + np.hypot(*np.diff(join, axis=0).T).sum())
        up = home_raise(spec, kept, join, arrive)
        zone = float(np.sum(hz.zone_depth(join[:, 0], join[:, 1])))
        key = (not res.feasibility.feasible, off, zone > 0, up > 0.01, up, length)
        if best is None or key < best[0]:
            best = (key, kept, join, res)
    return best


def _approach_point(spec, point, pose_heading: float, distance: float) -> np.ndarray:
    """``distance`` ahead of a pose (pulled in while off the terrain)."""
    u = np.array([math.cos(pose_heading), math.sin(pose_heading)])
    for f in (1.0, 0.5, 0.25, 0.0):
        q = np.asarray(point, float) + f * distance * u
        if bool(spec.site.terrain.bounds.contains(q[0], q[1])):
            return q
    return np.asarray(point, float)


def zone_links(spec, lanes: list, radius: float, seed: int, links: list, callback=None):
    """``link`` for :func:`agrifly.mission.track.add_legs`: a turn between two cells that would
    cross a no-fly zone becomes a link planned around it (Dubins out of the lane, a path
    planned by :func:`agrifly.plan` with the hazards, Dubins into the next lane); each planned
    link's summary is appended to ``links``.  None without zones."""
    hz = spec.safety.hazards
    if not hz.zones:
        return None

    def link(j, leg, nxt, turn):
        if lanes[leg.lane].cell == lanes[nxt.lane].cell or not np.any(hz.zone_depth(turn[:, 0], turn[:, 1]) > 0):
            return None
        a = _approach_point(spec, leg.exit, leg.heading, 2.0 * radius)
        b = _approach_point(spec, nxt.entry, nxt.heading + math.pi, 2.0 * radius)
        za, zb = meeting_altitude(spec, a), meeting_altitude(spec, b)
        res = plan(spec.with_route((a[0], a[1], za), (b[0], b[1], zb), seed=seed + j), callback=callback)
        path = densify(res.path, 0.5)
        links.append({"from_lane": leg.lane, "to_lane": nxt.lane, **transit_summary(res)})
        out = dubins_samples(leg.exit, leg.heading, path[0, :2], heading(path[0, :2], path[1, :2]), radius,
                             SAMPLE_STEP_M)
        into = dubins_samples(path[-1, :2], heading(path[-2, :2], path[-1, :2]), nxt.entry, nxt.heading, radius,
                              SAMPLE_STEP_M)
        return [(out, "turn", None), (path[:, :2], "transit", path[:, 2]), (into, "turn", None)]

    return link
