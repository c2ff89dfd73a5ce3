"""The return to launch flown to a rally point: where no return reaches home (on a mountainside the
loiter circle at home may need more than the ceiling leaves), ArduPlane's RTL flies to a rally point
instead, placed where its loiter circle fits and the return reaches it.

ArduPlane's RTL flies to the nearest rally point loaded, not home, when ``RALLY_INCL_HOME`` is 0
(ArduPlane's default) and ``RALLY_LIMIT_KM`` is 0 or more than its distance, at the rally point's
altitude above home, then circles it at ``RTL_RADIUS`` (ArduPilot's ``AP_Rally::calc_best_rally_or_home_location``
and ``Plane::do_RTL``; docs/autopilots.md).  Only an ArduPilot mission gets one: agrifly writes no PX4
safe points.
"""

from __future__ import annotations


import numpy as np

from ..terrain.base import height_beyond
from .items import Check
from .ends import CHECK_STEP_M
from .loiter import CAPTURE_SWEEP, above_home, capture_discs, loiter_circles, rtl_radius, rtl_step
from .returns import build_return, build_searched_return

#: A rally point is looked for within this distance (m) of the path's end, on a grid of half the RTL radius.
RALLY_REACH_M = 3000.0
#: A rally point lies at least this many RTL radii from the path's end: nearer, ArduPlane would begin its
#: loiter from inside the circle, descending to the point's altitude at once over ground the checks of a
#: straight way in do not see (a simulated flight came within 18.7 m of a 21 m margin so, 2026-12-24).
RALLY_MIN_RADII = 2.0
#: Places :func:`build_rally_return` tries ArduPlane's straight return to, at most, nearest the path's end first.
RALLY_TRIES = 400
#: Places examined at once by :func:`rally_sites` (memory: their circles and discs).
RALLY_CHUNK = 512
#: Places it then searches a way to (:func:`~agrifly.flightplan.returns.build_searched_return`), nearest first.
RALLY_SEARCHES = 3


def rally_sites(spec, end, ref_z: float, radius: float, limit: int | None = None) -> np.ndarray:
    """Where a rally point's loiter circle of ``radius`` fits within :data:`RALLY_REACH_M` of ``end`` (and
    :data:`RALLY_MIN_RADII` radii from it at least): on the
    terrain read, outside the no-fly zones' margins, with a multiple of 5 m above (or below) home's ground ``ref_z``
    between the margin's need on the circle and the ceiling (:func:`~agrifly.flightplan.loiter.loiter_circles`,
    the rule the circle at home is held to, for every place at once).

    Returns ``(K, 3)``: each place's ``x, y`` and the ground there, nearest ``end`` first, at most ``limit``
    (default :data:`RALLY_TRIES`; the places are examined :data:`RALLY_CHUNK` at a time, nearest first).
    """
    limit = RALLY_TRIES if limit is None else limit
    step = 0.5 * radius
    n = int(RALLY_REACH_M // step)
    gx, gy = np.meshgrid(np.arange(-n, n + 1) * step, np.arange(-n, n + 1) * step)
    near = (np.hypot(gx, gy) <= RALLY_REACH_M) & (np.hypot(gx, gy) >= RALLY_MIN_RADII * radius - 1e-9)
    centre = np.column_stack([float(end[0]) + gx[near], float(end[1]) + gy[near]])
    centre = centre[np.argsort(np.hypot(*(centre - np.asarray(end, float)[:2]).T), kind="stable")]
    # the disc's coarse grid: a multiple of the exact check's step, so that its samples are among the exact ones
    coarse = CHECK_STEP_M * max(1, round(radius / 10.0 / CHECK_STEP_M))
    out = []
    for k in range(0, len(centre), RALLY_CHUNK):  # nearest first, until ``limit`` fit
        c = centre[k:k + RALLY_CHUNK]
        g0, known0 = height_beyond(spec.site.terrain, c[:, 0], c[:, 1])
        places = np.column_stack([c, g0])
        need, top, known, zone = loiter_circles(spec, places, radius)  # the rule the circle at home is held to
        fits = known & known0 & ~zone & (ref_z + rtl_step(need, ref_z, rally=True) <= top + 1e-9)
        if fits.any():  # and the disc the capture may sweep (loiter.capture_discs): the exact check follows
            d_need, d_top, d_known = capture_discs(spec, places[fits], radius, step_m=coarse)
            alt = ref_z + rtl_step(np.maximum(need[fits], d_need), ref_z, rally=True)
            fits[np.flatnonzero(fits)] = d_known & (alt <= np.minimum(top[fits], d_top) + 1e-9)
        out.append(places[fits])
        if sum(len(p) for p in out) >= limit:
            break
    return np.vstack(out)[:limit] if out else np.zeros((0, 3))


def build_rally_return(spec, path, home, searches: int | None = None) -> tuple[list, Check, float | None, tuple | None]:
    """The return to launch flown to a rally point, for a home whose loiter circle cannot keep the margin
    under the ceiling (a mountainside) or that no return reaches (ArduPilot missions only).

    The places of :func:`rally_sites`, nearest the path's end first, up to :data:`RALLY_TRIES`, are each
    checked as :func:`~agrifly.flightplan.returns.build_return` checks home (the turn towards it at both
    radii, the climb at the climb limit or the descent on a slope, the margin, the ceiling, the no-fly
    zones, the circle): the first that passes is the rally point, its altitude the least multiple of 5 m
    above home that keeps the margin (below home where the place lies lower; module docstring).

    ``searches``: how many places a way is searched to (default :data:`RALLY_SEARCHES`; 0: straight returns only).

    Returns ``(items, check, altitude above home, rally point (x, y, z))``; the check failed with the
    reason, and no rally point, when no place passes.
    """
    ac, home = spec.flight_aircraft, np.asarray(home, float)
    radius, last, ref = rtl_radius(ac), np.asarray(path[-1], float), float(home[2])
    sites = rally_sites(spec, last, ref, radius)
    if not len(sites):
        return [], Check("return", False, f"return to a rally point: no place within {RALLY_REACH_M / 1000:g} km of "
                         f"the path's end where a {radius:g} m loiter circle, and the {CAPTURE_SWEEP * radius:g} m disc "
                         "its capture may sweep, keep the margin under the ceiling, on the terrain read and outside "
                         "no-fly zones", {"rtl_radius_m": radius}), None, None
    first = searched = None
    searches = RALLY_SEARCHES if searches is None else searches
    tries = [(k, False) for k in range(min(len(sites), RALLY_TRIES))] + [(k, True) for k in range(min(len(sites),
                                                                                                 searches))]
    for k, search in tries:
        site = sites[k]
        build = build_searched_return if search else build_return
        items, check, alt = build(spec, path, site, ref, "at the rally point")
        if check.ok:
            rally = (float(site[0]), float(site[1]), ref + alt)
            d = float(np.hypot(*(site[:2] - last[:2])))
            how = ("along a way searched: " + check.line.removeprefix("return to launch along a way home searched: ")
                   .split(", then ")[0] + ", then" if search else "")
            level = above_home(alt)
            line = (f"return to a rally point {d:.0f} m from the path's end, at {level}, {how} keeping the "
                    f"margin on the way and on the {radius:g} m loiter circle there (ArduPlane's RTL flies to it "
                    "instead of home)").replace(",  keeping", ", keeping")
            figures = {**check.figures, "rally_point": list(rally), "rally_places": int(len(sites)),
                       "rally_tried": k + 1 + (min(len(sites), RALLY_TRIES) if search else 0), "rally_way_searched": search}
            return items, Check("return", True, line, figures), alt, rally
        if search:
            searched = searched or check.line.removeprefix("return to launch along a way home searched: ")
        else:
            first = first or check.line.removeprefix("return to launch: ")
    searched = f"; nor a way searched to the {min(len(sites), searches)} nearest: {searched}" if searches else ""
    return [], Check("return", False, f"return to a rally point: none of the {len(sites)} nearest places where its "
                     f"loiter circle fits passes; the nearest: {first}{searched}",
                     {"rtl_radius_m": radius}), None, None
