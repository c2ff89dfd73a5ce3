"""Sorties of a cover mission: the legs split where the tank runs dry, and each sortie's vertical profile.

A tank lasts ``tank / flow`` of spraying; :func:`tank_capacity_m` is the horizontal lane
length that takes even if every sprayed metre climbed or dived at the limit, and
:func:`split_for_tank` cuts the ordered legs into sorties of at most that much spraying,
a leg that empties the tank resumed exactly there by the next sortie.  Each sortie's
altitudes are the flyable profile (:func:`agrifly.flight.vertical.flyable_profile`) over
its track, pull-ups and push-overs rounded to the first of :data:`VERTICAL_RADIUS_FACTORS`
whose sortie passes the feasibility check (:func:`sortie_profile`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..flight.feasibility import check_path
from ..flight.geometry import along_track
from ..flight.vertical import flyable_profile, safe_floor
from .lanes import Leg

#: Vertical rounding radii tried, in R_min, first to last: the first whose sortie passes the
#: feasibility check is kept.  With turns of 1.2 R_min a vertical radius of 2 R_min keeps the
#: combined 3D radius at 1.03 R_min where both are at their limit together; the larger ones
#: leave more margin for that, the smaller one climbs sooner after a crest.
VERTICAL_RADIUS_FACTORS = (2.0, 3.0, 4.0, 1.5)


def tank_capacity_m(tank_l: float | None, flow_lpm: float, aircraft) -> float:
    """Sprayed horizontal length (m) a tank lasts, even if every sprayed metre climbed or dived at
    the limit (infinite without a tank)."""
    if tank_l is None:
        return math.inf
    steepest = math.radians(max(aircraft.max_climb_deg, aircraft.max_dive_deg))
    return tank_l / (flow_lpm / 60.0) * aircraft.airspeed_mps * math.cos(steepest)


def split_for_tank(legs: list[Leg], capacity_m: float) -> list[list[Leg]]:
    """Legs grouped into sorties of at most ``capacity_m`` of sprayed length each; a leg
    that empties the tank is cut there and resumed by the next sortie."""
    if math.isinf(capacity_m):
        return [legs]
    sorties, current, left = [], [], capacity_m
    for leg in legs:
        while True:
            u = leg.spray_to - leg.spray_from
            length = float(np.hypot(*u))
            if length <= left + 1e-9:
                current.append(leg)
                left -= length
                break
            cut = leg.spray_from + (left / length) * u
            lead = float(np.hypot(*(leg.spray_from - leg.entry)))
            d = u / length
            if left > 1e-6:
                current.append(replace(leg, exit=cut + lead * d, spray_to=cut))
            sorties.append(current)
            current, left = [], capacity_m
            leg = replace(leg, entry=cut - lead * d, spray_from=cut)
    if current:
        sorties.append(current)
    return sorties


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
        z, up_start, up_end = flyable_profile(floor, s, ac, factor * ac.r_min_m, z_start=target[0], z_end=target[-1])
        piece = np.column_stack([xy, z])
        rep = check_path(piece, terrain, ac, hazards)
        if best is None or len(rep.problems()) < len(best[2].problems()):
            best = (piece, (float(up_start), float(up_end)), rep, factor)
        if rep.feasible:
            break
    return best
