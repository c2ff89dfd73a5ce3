"""Sorties of a cover mission: the legs split where the tank runs dry or the endurance would not
bring the aircraft home, and each sortie's vertical profile.

A tank lasts ``tank / flow`` seconds of spraying (:func:`tank_seconds`), spent on what each lane's
flyable profile sprays at its ground speed (:func:`sprayed_along`; :func:`every_metre` bounds it), and
:func:`split_for_sorties` cuts the ordered legs into sorties of at most that much spraying and
at most the usable endurance's flight, a leg cut there resumed exactly there by the next sortie.  Each sortie's
altitudes are the flyable profile (:func:`agrifly.flight.vertical.flyable_profile`) over
its track, pull-ups and push-overs rounded to the first of :data:`VERTICAL_RADIUS_FACTORS`
whose sortie passes the feasibility check (:func:`sortie_profile`).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..flight.aircraft import segment_times_s
from ..flight.feasibility import check_path
from ..flight.geometry import along_track
from ..flight.vertical import flyable_profile, safe_floor
from .lanes import Leg
from .track import Track, add_legs, resampled

#: Vertical rounding radii tried, in R_min, first to last: the first whose sortie passes the
#: feasibility check is kept.  With turns of 1.2 R_min a vertical radius of 2 R_min keeps the
#: combined 3D radius at 1.03 R_min where both are at their limit together; the larger ones
#: leave more margin for that, the smaller one climbs sooner after a crest.
VERTICAL_RADIUS_FACTORS = (2.0, 3.0, 4.0, 1.5)


def tank_seconds(tank_l: float | None, flow_lpm: float) -> float:
    """Seconds of spraying a tank of ``tank_l`` litres lasts at ``flow_lpm`` (inf without a tank)."""
    return math.inf if tank_l is None else tank_l / (flow_lpm / 60.0)


def every_metre(legs: list[Leg], aircraft, wind_velocity=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per leg, the spraying seconds :func:`split_for_sorties` counts when every sprayable metre is sprayed and
    flown at the steeper of the climb and dive limits in the wind ``wind_velocity`` ``(2,)`` (m/s; None: still
    air): the slowest a leg's ground can pass (the horizontal airspeed ``V cos(limit)`` the least any slope
    leaves, the ground speed falling with it whatever the wind), so a split by it never spills
    (``aircraft``'s limits to the air)."""
    slope = math.tan(math.radians(max(aircraft.max_climb_deg, aircraft.max_dive_deg)))
    out = []
    for leg in legs:
        u = leg.spray_to - leg.spray_from
        n = float(np.hypot(*u))
        step = np.array([[0.0, 0.0, 0.0], [*(u / max(n, 1e-12)), slope]])  # one horizontal metre at the limit
        per_m = float(segment_times_s(step, aircraft.airspeed_mps, wind_velocity)[0])
        out.append((np.array([0.0, n]), np.array([0.0, n * per_m])))
    return out


class Unreachable(Exception):
    """No sortie can spray a metre of the next lane and return (or, ``end_xy`` given, spray the last lane's last
    metre and fly on to the mission's end there): its flight is ``needed_m`` (the straight estimate of
    :func:`split_for_sorties` and ``room_m``, the flight that sortie was kept short by, where an earlier split's
    sortie had flown longer than its estimate)."""

    def __init__(self, needed_m: float, lane_xy, room_m: float = 0.0, end_xy=None):
        super().__init__(needed_m)
        self.needed_m, self.lane_xy, self.room_m, self.end_xy = needed_m, lane_xy, room_m, end_xy


def _length(a, b) -> float:
    return float(np.hypot(*(np.asarray(b, float) - np.asarray(a, float))))


#: The shortest piece of a lane a sortie is given: a cut within this of a leg's end moves back so that the
#: next sortie's piece is this long, and one within this of its start gives this sortie none of the leg (a
#: tank that ran dry microns before a lane's end had left the next sortie a leg of microns, whose heading
#: the turn check read as a 0 m radius).
MIN_PIECE_M = 1.0


def start_of(leg: Leg) -> tuple:
    """Where a sortie that begins with ``leg`` begins: its lane, direction and spraying start (rounded to a
    micron), the key of :func:`split_for_sorties`'s ``room``."""
    return (leg.lane, leg.forward, *np.round(np.asarray(leg.spray_from, float), 6).tolist())


class Split(NamedTuple):
    """:func:`split_for_sorties`'s sorties: per sortie its legs, estimated flight (m), what it sprays of its
    tank (``capacity``'s unit; nan without a tank) and where it begins (:func:`start_of`)."""

    groups: list
    estimates: list
    used: list
    starts: list


def split_for_sorties(legs: list[Leg], capacity: float, budget_m: float = math.inf, home_xy=None,
                      join_m=None, sprayed=None, end_xy=None, room=None) -> Split:
    """Legs grouped into sorties that each spray at most ``capacity`` and fly at most ``budget_m``.

    Parameters
    ----------
    legs : list of Leg
        In flying order.
    capacity : float
        What a tank lasts, in the unit of ``sprayed``'s amounts (seconds of spraying, :func:`tank_seconds`;
        without ``sprayed``, sprayed horizontal metres); inf: no tank.
    budget_m : float
        Flight length a sortie may fly, home to home (the usable endurance times the airspeed;
        inf: no limit).  A sortie's length is estimated as the straight line from home to its
        first entry, its legs (lead-ins included), the Dubins joins between them (``join_m[i]``
        from leg ``i`` to ``i + 1``, :func:`agrifly.mission.lanes.joins`) and the straight line home.
    home_xy : (2,) array, required with a finite budget
    end_xy : (2,) array, optional
        Where the last sortie ends (the mission's end point; default home): the sortie that flies the last
        leg to its end is estimated back to it (it had been estimated home, and with an end farther away
        the miss had shrunk every sortie's budget).
    sprayed : list of (ndarray, ndarray), optional
        Per leg, distances ``t`` (m, from its ``spray_from``) and what is sprayed up to each
        (:func:`sprayed_along`, seconds; :func:`every_metre`, its bound): the tank is then spent on what
        the profile sprays, not on the whole sprayable length.
    room : dict, optional
        By where a sortie begins (:func:`start_of`), the flight (m) and the tank (``capacity``'s unit) kept
        back from its budget and capacity: what the sortie planned from there needed beyond its estimate
        (:func:`agrifly.mission.cover.cover` learns them).  Keyed by the start, not the sortie's number: a
        sortie from the same place with the same room is the same sortie (the split is greedy), while the
        sortie numbered as it may begin elsewhere after a re-split.

    Returns
    -------
    Split
        A leg that empties the tank, or would leave too little flight to return, is cut there
        and resumed exactly there by the next sortie (no piece shorter than :data:`MIN_PIECE_M`).  The split
        is greedy, each sortie as long as its budget and capacity allow: a sortie depends only on where it
        begins.

    Raises
    ------
    Unreachable
        When a sortie from home cannot spray any of the next lane and return within the budget.
    """
    if math.isinf(capacity) and math.isinf(budget_m):
        return Split([legs], [math.nan], [math.nan], [start_of(legs[0])] if legs else [])
    home = np.zeros(2) if home_xy is None else np.asarray(home_xy, float)[:2]
    end = home if end_xy is None else np.asarray(end_xy, float)[:2]
    join_m = np.zeros(max(len(legs) - 1, 0)) if join_m is None else np.asarray(join_m, float)
    room = room or {}
    groups, estimates, used, starts, current, flown, left, kept = [], [], [], [], [], 0.0, capacity, (0.0, 0.0)
    for i, leg in enumerate(legs):
        start = leg.spray_from
        if sprayed is None:  # the tank spent on every sprayable metre
            spent = lambda a, b: b - a  # noqa: E731
            reach = lambda a, amount: a + amount  # noqa: E731
        else:
            t, cum = sprayed[i]
            spent = lambda a, b, t=t, cum=cum: float(np.interp(b, t, cum) - np.interp(a, t, cum))  # noqa: E731
            reach = lambda a, amount, t=t, cum=cum: _first_reaching(t, cum, float(np.interp(a, t, cum)) + amount)  # noqa: E731
        while True:
            if not current:  # a sortie begins here: its room, if one planned from here missed
                kept = room.get(start_of(leg), (0.0, 0.0))
                left = capacity - kept[1]
            budget = budget_m - kept[0]
            approach = float(join_m[i - 1]) if current else _length(home, leg.entry)
            u = leg.spray_to - leg.spray_from
            length = float(np.hypot(*u))
            lead = _length(leg.entry, leg.spray_from)
            o = _length(start, leg.spray_from)  # how far along the whole leg this piece begins
            whole = flown + approach + length + 2.0 * lead
            back = end if i == len(legs) - 1 else home  # the leg's whole rest flown: the last one's sortie ends there
            if spent(o, o + length) <= left + 1e-9 and whole + _length(leg.exit, back) <= budget + 1e-9:
                if not current:
                    starts.append(start_of(leg))
                current.append(leg)
                flown, left = whole, left - spent(o, o + length)
                break
            d = u / max(length, 1e-12)
            trip = lambda s: flown + approach + s + 2.0 * lead + _length(leg.spray_from + (s + lead) * d, home)  # noqa: E731
            cut = min(reach(o, left) - o, length) if left > 1e-9 else 0.0  # an empty tank flies no further
            if trip(cut) > budget:  # the most of this leg that still leaves the way home (trip grows with s)
                lo, hi = 0.0, cut
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if trip(mid) <= budget else (lo, mid)
                cut = lo if trip(lo) <= budget else -1.0
            cut = min(cut, length - MIN_PIECE_M)  # no sliver left for the next sortie ...
            cut = cut if cut >= MIN_PIECE_M else 0.0  # ... nor sprayed by this one
            if cut <= 0.0 and not current and i == len(legs) - 1 and length <= MIN_PIECE_M + 1e-9:  # the end is the limit
                raise Unreachable(whole + _length(leg.exit, end) + kept[0], leg.spray_from, kept[0], end)
            if cut <= 0.0 and not current:  # a metre of this lane and home: over the budget (a cut under one is none)
                raise Unreachable(trip(min(MIN_PIECE_M, length)) + kept[0], leg.spray_from, kept[0])
            if cut > 0.0:
                if not current:
                    starts.append(start_of(leg))
                point = leg.spray_from + cut * d
                current.append(replace(leg, exit=point + lead * d, spray_to=point))
                flown, left = trip(cut) - _length(point + lead * d, home), left - spent(o, o + cut)
            groups.append(current)
            estimates.append(flown + _length(current[-1].exit, home))
            used.append(capacity - kept[1] - left)
            current, flown = [], 0.0
            if cut > 0.0:
                leg = replace(leg, entry=point - lead * d, spray_from=point)
    if current:  # the last sortie: it flies the last leg to its end, then to the end point
        groups.append(current)
        estimates.append(flown + _length(current[-1].exit, end))
        used.append(capacity - kept[1] - left)
    return Split(groups, estimates, used, starts)


def _first_reaching(t: np.ndarray, cum: np.ndarray, amount: float) -> float:
    """The first distance at which the sprayed length ``cum`` (non-decreasing over ``t``) reaches ``amount``
    (beyond the last sample when it never does)."""
    k = int(np.searchsorted(cum, amount - 1e-9, side="left"))
    if k >= len(t):
        return math.inf
    if k == 0:
        return float(t[0])
    a, b = cum[k - 1], cum[k]
    return float(t[k - 1] + (t[k] - t[k - 1]) * (amount - a) / (b - a)) if b > a else float(t[k])


def sprayed_along(spec, legs: list[Leg], radius: float, wind_velocity=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """What the flyable profile of the legs flown as one sortie (no transits) sprays along each leg.

    Returns per leg the distances ``t`` (m from its ``spray_from``) of its samples and the seconds
    sprayed up to each, each segment flown along the profile at its ground speed in the wind
    ``wind_velocity`` ``(2,)`` (m/s; None: still air): a segment sprays when both its ends are sprayable
    and in the band, the rule of :func:`agrifly.mission.cover`.  An estimate for :func:`split_for_sorties`:
    a sortie's ends (its transits) may change the profile near them, which the caller checks afterwards.
    """
    ac, terrain = spec.flight_aircraft, spec.site.terrain
    track = Track()
    add_legs(track, legs, radius)
    xy, _, sprayable, target, ground = resampled(track, terrain, spec.cover.spray_agl_m)
    target[[0, -1]] = ground[[0, -1]] + spec.cover.spray_agl_m  # lane ends stand in for the transits' altitudes
    path, *_ = sortie_profile(spec, xy, ground, target)
    ok = sprayable & ac.in_spray_band(path[:, 2] - ground)
    out = []
    for leg in legs:
        u = leg.spray_to - leg.spray_from
        length = float(np.hypot(*u))
        d = u / max(length, 1e-12)
        rel = xy - leg.spray_from
        t = rel @ d
        mine = (np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]) < 1e-3) & (t >= -1e-6) & (t <= length + 1e-6)
        idx = np.flatnonzero(mine)
        idx = idx[np.argsort(t[idx], kind="stable")]
        ts, on = t[idx], ok[idx]
        seg = segment_times_s(path[idx], ac.airspeed_mps, wind_velocity) * (on[:-1] & on[1:])
        out.append((np.concatenate([[0.0], ts, [length]]) if len(ts) else np.array([0.0, length]),
                    np.concatenate([[0.0, 0.0], np.cumsum(seg), [seg.sum()]]) if len(ts) else np.zeros(2)))
    return out


def sortie_profile(spec, xy: np.ndarray, ground: np.ndarray, target: np.ndarray):
    """The altitudes of one sortie over its horizontal track, and how they were found.

    The floor is ``max(target, safe floor)`` (:func:`~agrifly.flight.vertical.safe_floor`), the
    ends pinned to the target's (home or the end point, planned transit altitudes); the
    first rounding radius of :data:`VERTICAL_RADIUS_FACTORS` whose sortie is feasible is kept,
    else the one with the fewest problems.

    Returns
    -------
    path : ndarray, shape (M, 3)
    raises : (float, float)
        How much higher the sortie's start and end would have to be for a profile within the
        climb and dive limits to exist (0 when one does).
    report : FeasibilityReport
    factor : float
        The rounding radius kept, in R_min.
    """
    ac, terrain, hazards = spec.flight_aircraft, spec.site.terrain, spec.safety.hazards
    s = along_track(xy)
    floor = np.maximum(target, safe_floor(xy[:, 0], xy[:, 1], ground, ac.min_clearance_m, hazards))
    best = None
    for factor in VERTICAL_RADIUS_FACTORS:
        z, up_start, up_end = flyable_profile(floor, s, ac, factor * ac.r_min_m, z_start=target[0], z_end=target[-1],
                                              track=(xy[:, 0], xy[:, 1], ac.min_clearance_m, hazards))
        piece = np.column_stack([xy, z])
        rep = check_path(piece, terrain, ac, hazards)
        if best is None or len(rep.problems()) < len(best[2].problems()):
            best = (piece, (float(up_start), float(up_end)), rep, factor)
        if rep.feasible:
            break
    return best
