"""The way home: a return to launch, and where it cannot keep the margin, a climb on a circle, the
path flown back or a way home searched first.

Each is built and checked against the terrain read, the margin, the ceiling and the no-fly zones
(:mod:`.build`'s docstring says what a mission holds; these are its last items):
:func:`build_return` (``NAV_RETURN_TO_LAUNCH`` and the ``RTL_ALTITUDE`` that keeps the margin home)
and, where it cannot, :func:`build_climb_return` (a climb on a circle first) and
:func:`build_retraced_return` (the path flown back first) and :func:`build_searched_return` (a way
home searched as the plans' routes are); where none passes, :mod:`.rally`'s return to a rally point.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..flight.geometry import along_track, densify_linear
from ..flight.vertical import CLEARANCE_MARGIN_M, flyable_profile, margin_floor
from ..mission.dubins import WORDS, every_word, sample, tangent_angle
from ..planning.encoding import CURVE_RADIUS_FACTOR
from ..planning.route import FIRST_EXPANSIONS, ROUTE_SLACK_M, RouteSearch, search_route
from ..terrain.base import height_beyond
from . import items as it
from .ends import CHECK_STEP_M, climb_slope_rad, path_heading
from .items import Check, Item, yaw_param
from .loiter import CAPTURE_RADII, CAPTURE_SWEEP, above_home, capture_disc, capture_refused, circle_refused, home_circle, rtl_radius, rtl_step
from .params import roll_limit_deg
from .waypoints import kept_clear, legs_flown, thin


def climb_over_ground(spec) -> float:
    """The gradient over the ground (rise per metre) a return is checked climbing at: the climb limit
    less the margin the take-off keeps (:func:`~.ends.climb_slope_rad`) as shallow as a tailwind of the whole wind speed makes it: a return turns through every heading on its circles and towards home,
    any of them downwind."""
    wind = spec.weather.wind
    return math.tan(climb_slope_rad(spec.air_aircraft, 0.0 if wind is None else wind.speed_mps))


def turn_home(end, heading, home, radius: float, side: float) -> tuple[np.ndarray, np.ndarray]:
    """The way home from ``end`` flying ``heading``: a turn of ``radius`` to ``side`` (1 left, -1
    right) until the aircraft points at ``home``, then straight to it.

    Returns the horizontal samples ``(K, 2)``, at most :data:`CHECK_STEP_M` apart, and their distance
    flown from ``end`` ``(K,)``.  The turn ends at the tangent point from home to the circle on the
    side the aircraft flies (exact, not a step's approximation); when home lies inside the turning
    circle, where no course points at it, the turn is a full circle and the line runs from the end.
    """
    end, home = np.asarray(end, float)[:2], np.asarray(home, float)[:2]
    u = np.asarray(heading, float)[:2] / max(float(np.hypot(*heading[:2])), 1e-12)
    centre = end + side * radius * np.array([-u[1], u[0]])
    a0 = math.atan2(end[1] - centre[1], end[0] - centre[0])
    # of the two tangent points, the one where the course (side-wise along the circle) points at home
    a_leave = tangent_angle(centre, radius, home, -side)
    turned = 2 * math.pi if a_leave is None else (side * (a_leave - a0)) % (2 * math.pi)
    n = max(int(math.ceil(turned * radius / CHECK_STEP_M)), 1)
    a = a0 + side * np.linspace(0.0, turned, n + 1)
    arc = centre + radius * np.column_stack([np.cos(a), np.sin(a)])
    p = arc[-1]
    d = float(np.hypot(*(home - p)))
    s_line = np.linspace(0.0, d, max(2, int(math.ceil(d / CHECK_STEP_M)) + 1))[1:]
    line = p[None, :] + (s_line / max(d, 1e-9))[:, None] * (home - p)[None, :]
    s_arc = np.linspace(0.0, turned * radius, n + 1)
    return np.vstack([arc, line]), np.concatenate([s_arc, s_arc[-1] + s_line])


def _low_ground(terrain, xy: np.ndarray, ground: np.ndarray, reach_m: float) -> np.ndarray:
    """The lowest ground (m) within ``reach_m`` of each sample ``(K, 2)`` (its own, ``ground``, and eight
    points round it): what the ceiling is kept over where the aircraft may fly beside the track."""
    if reach_m <= 0:
        return ground
    a = np.arange(8)[:, None] * (math.pi / 4)  # the eight points round every sample, read at once
    around = height_beyond(terrain, xy[None, :, 0] + reach_m * np.cos(a), xy[None, :, 1] + reach_m * np.sin(a))[0]
    return np.minimum(ground, around.min(axis=0))


def _range_within(way: np.ndarray, z: np.ndarray, centre, reach_m: float, target: float) -> tuple[float, float]:
    """The lowest and highest altitude (m) the way's samples ``(K, 2)`` at ``z`` ``(K,)`` fly within ``reach_m`` of
    ``centre`` and the circle's ``target``: what the disc its capture may sweep must keep the margin under (the
    lowest) and the ceiling over (the highest)."""
    inside = np.hypot(way[:, 0] - float(centre[0]), way[:, 1] - float(centre[1])) <= reach_m
    zs = np.append(z[inside], target)
    return float(zs.min()), float(zs.max())


#: The capture discs computed for a spec (by the spec's identity, dropped with it), by centre and radius: the
#: returns tried for one mission share them.
_DISCS: dict = {}


def _capture_disc(spec, centre, radius: float) -> tuple[float, float, bool]:
    """:func:`~.loiter.capture_disc`, computed once per spec, centre and radius."""
    if id(spec) not in _DISCS:
        try:
            weakref.finalize(spec, _DISCS.pop, id(spec), None)
        except TypeError:  # pragma: no cover - a spec that takes no weak reference: computed each time
            return capture_disc(spec, centre, radius)
        _DISCS[id(spec)] = {}
    memo = _DISCS[id(spec)]
    key = (float(centre[0]), float(centre[1]), float(radius))
    if key not in memo:
        memo[key] = capture_disc(spec, centre, radius)
    return memo[key]


def build_return(spec, path, home, ref_z: float | None = None, at: str = "at home",
                 at_least_m: float = -math.inf) -> tuple[list, Check, float]:
    """The return to launch, and the RTL altitude (m above home, a multiple of 5 m) that keeps the margin.

    ArduPlane turns from the path's end towards home (:func:`turn_home`), flies straight to it and
    circles it at ``RTL_RADIUS``: below the RTL altitude it climbs at once (here at the climb limit
    less :data:`SLOPE_MARGIN_DEG`, as shallow over the ground as a wind makes it: :func:`climb_over_ground`),
    above it it descends on a straight slope to home.  The turn is
    checked at the two radii the autopilot may fly it at, the aircraft's turn radius at the mission's
    ``ROLL_LIMIT_DEG`` and its planning R_min, each to the side L1 turns (the side home is on; both
    when home is nearly behind).  The least altitude whose way home and circle keep the margin is
    chosen (``at_least_m`` or more: the altitude another sortie's return needs, which one mission.param
    holds for all); the check fails when none up to the ceiling above home does, when the way at that
    altitude rises over the ceiling above the ground under it (a valley between the end and home:
    a higher altitude would only rise further), when the way or the circle reaches a no-fly zone's
    margin, or when the way leaves the terrain read.

    ``home`` is where the return circles, ``z`` the ground there; the altitude is counted from ``ref_z``
    (default that ground): for a rally point (:func:`~agrifly.flightplan.rally.build_rally_return`),
    home's ground, as ArduPlane counts a rally point's altitude; ``at`` names the circle in the line.
    """
    terrain, hz, margin, ac = spec.site.terrain, spec.safety.hazards, spec.clearance_m, spec.flight_aircraft
    home = np.asarray(home, float)
    ref = float(home[2]) if ref_z is None else float(ref_z)
    to = "home" if at == "at home" else "the rally point"
    way_to = "way home" if at == "at home" else "way to the rally point"
    last = path[-1]
    heading = path_heading(path, first=False)
    to_home = home[:2] - last[:2]
    cross = float(heading[0] * to_home[1] - heading[1] * to_home[0])
    behind = float(heading[:2] @ to_home) < -math.cos(math.radians(30.0)) * float(np.hypot(*to_home))
    sides = (1.0, -1.0) if behind or abs(cross) < 1e-9 else ((1.0,) if cross > 0 else (-1.0,))
    tight = ac.airspeed_mps ** 2 / (9.80665 * math.tan(math.radians(roll_limit_deg(ac))))
    ways = [turn_home(last, heading, home, r, side) for r in (tight, ac.r_min_m) for side in sides]
    way = np.vstack([w for w, _ in ways])
    s = np.concatenate([d for _, d in ways])
    d = float(np.hypot(*(home[:2] - last[:2])))
    radius = rtl_radius(ac)
    need_c, top_c, known_c, zone_c = home_circle(spec, home, radius)
    ground_way, known_way = height_beyond(terrain, way[:, 0], way[:, 1])
    # each way on its own: the hazards are required along a polyline, and the ways are separate ones
    grounds = np.split(ground_way, np.cumsum([len(w) for w, _ in ways])[:-1])
    need_way = np.concatenate([margin_floor(w[:, 0], w[:, 1], g, margin, hz) for (w, _), g in zip(ways, grounds)])
    climb = climb_over_ground(spec)
    top = home[2] + ac.max_agl_m
    figures = {"rtl_radius_m": radius, "distance_m": d, "turn_radii_m": [tight, ac.r_min_m]}
    # a descent follows the slope of the straight leg from where the RTL began (ArduPlane's proportion)
    proportion = np.clip(((way - last[:2]) @ (home[:2] - last[:2])) / max(d * d, 1e-9), 0.0, 1.0)

    def least_from(alt):
        """``(ok, alt, z, k)``: the least altitude from ``alt`` up whose way keeps the margin."""
        z, k = None, 0
        while ref + alt <= top + 1e-9:
            target = ref + alt
            rise = target - float(last[2])
            z = float(last[2]) + (np.minimum(s * climb, rise) if rise > 0 else rise * proportion)
            short = need_way - z
            if float(short.max()) <= 1e-6:
                return True, alt, z, k
            k = int(np.argmax(short))
            if rise > 0 and s[k] * climb < rise and z[k] < target:  # still climbing where it falls short: higher cannot help
                break
            alt += 5.0
        return False, alt, z, k

    rally = at != "at home"
    ok, alt, z, k = least_from(max(rtl_step(need_c, ref, rally=rally), at_least_m))
    # a return begun near its circle's centre, or to a rally point, may sweep the disc capturing it (loiter.py):
    # computed once the way passes, and its need raises the altitude
    disc = _capture_disc(spec, home, radius) if ok and (rally or d < CAPTURE_RADII * radius) else None
    if disc and disc[2] and ref + alt < disc[0] - 1e-9:
        ok, alt, z, k = least_from(max(rtl_step(max(need_c, disc[0]), ref, rally=rally), at_least_m))
    figures["rtl_altitude_m"] = alt
    # the ceiling along the way: ArduPlane holds RTL_ALTITUDE above home over whatever lies below (a valley),
    # over the lowest ground within the cross-track allowance (the turn it flies lies between the radii checked)
    over = z - _low_ground(terrain, way, ground_way, ac.cross_track_m) - ac.max_agl_m if ok else np.zeros(1)
    if not (known_way.all() and known_c):
        line, ok = f"return to launch: the {way_to} or the loiter circle leaves the terrain read", False
    elif (circling := circle_refused(spec, home, radius, need_c, top_c, zone_c, ref, at)) is not None:  # any path
        line, ok = "return to launch: " + circling, False
    elif hz.zones and float(np.max(hz.zone_depth(way[:, 0], way[:, 1]))) > 0:
        line, ok = f"return to launch: the turn or the straight {way_to} reaches a no-fly zone's margin", False
    elif ok and disc and (captured := capture_refused(disc, d, *_range_within(way, z, home, CAPTURE_SWEEP * radius,
                                                                           ref + alt))) is not None:
        line, ok = f"return to launch: {captured}", False
    elif ok and ref + alt > top_c + 1e-9:
        line, ok = (f"return to launch: at {above_home(alt)}, the least that keeps the margin on the way, the "
                    f"{radius:g} m loiter circle {at} rises more than the ceiling above the ground under it"), False
    elif ok and float(over.max()) > 1e-6:
        j = int(np.argmax(over))
        line, ok = (f"return to launch: at {above_home(alt)}, the least that keeps the margin, the {way_to} rises "
                    f"{float(over[j]):.0f} m over the ceiling ({ac.max_agl_m:g} m above the ground) {s[j]:.0f} m from "
                    f"the path's end (at {way[j, 0]:.0f}, {way[j, 1]:.0f})"), False
    elif ok:
        line = (f"return to launch at {above_home(alt)}, keeping the margin on the way ({d:.0f} m) and on the "
                f"{radius:g} m loiter circle")
    elif ref + alt > top + 1e-9:
        line = (f"return to launch: the {way_to} needs more than the ceiling, {ac.max_agl_m:g} m above "
                + ("home" if at == "at home" else "the ground there"))
    else:
        line = (f"return to launch: the turn and climb towards {to} at the climb limit come within the margin "
                f"{s[k]:.0f} m from the path's end (at {way[k, 0]:.0f}, {way[k, 1]:.0f})")
    return [Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return to launch")], \
        Check("return", ok, line, figures), alt




#: ArduPlane leaves a loiter for the next waypoint once its course is within this of the bearing to
#: it (``ModeLoiter::isHeadingLinedUp``), and at once when that waypoint lies within
#: :data:`LINED_UP_RADII` loiter radii of the centre (it can never line up from the circle).
LINED_UP_DEG = 10.0
LINED_UP_RADII = 1.05


def climb_lap(end, heading, radius: float, side: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One lap of the circle of ``radius`` tangent to the path's end on ``side`` (1 left, -1 right),
    flown from the end in the direction of flight.

    Returns the samples ``(K, 2)`` (the first at the end, :data:`CHECK_STEP_M` of arc apart),
    their unit directions of flight ``(K, 2)`` and the centre ``(2,)``.
    """
    end = np.asarray(end, float)[:2]
    u = np.asarray(heading, float)[:2] / max(float(np.hypot(*heading[:2])), 1e-12)
    centre = end + side * radius * np.array([-u[1], u[0]])
    k = max(int(math.ceil(2 * math.pi * radius / CHECK_STEP_M)), 16)
    a = math.atan2(end[1] - centre[1], end[0] - centre[0]) + side * np.arange(k) * (2 * math.pi / k)
    radial = np.column_stack([np.cos(a), np.sin(a)])
    return centre + radius * radial, side * np.column_stack([-radial[:, 1], radial[:, 0]]), centre


def build_climb_return(spec, path, home) -> tuple[list, Check, float]:
    """A climb on a circle beside the path's end before the return, for an end from which
    ArduPlane's return cannot climb on its way (an end deep in a valley).

    ``NAV_LOITER_TO_ALT`` on the circle of :func:`rtl_radius` tangent to the end (:func:`climb_lap`)
    climbs at the climb limit less :data:`SLOPE_MARGIN_DEG` (over the ground: :func:`climb_over_ground`) to an
    altitude ``A``; ArduPlane then
    circles on until its course points at the next waypoint, within :data:`LINED_UP_DEG`; a
    ``NAV_WAYPOINT`` over home at ``A`` takes it straight there, and ``NAV_RETURN_TO_LAUNCH`` circles
    home at ``RTL_ALTITUDE = A`` above home.  Checked, for each side: the helix and one more lap at
    ``A`` keep the margin, the ceiling above the ground and stay out of no-fly zones; so does the
    line to home at ``A`` from every point of the lap where the aircraft may leave it (every point
    when home lies within :data:`LINED_UP_RADII` radii of the centre); the RTL circle at home keeps
    the margin, and so does the disc ArduPlane may sweep capturing it from over home
    (:func:`~.loiter.capture_refused`).
    ``A`` is the least multiple of 5 m above home that passes, up to the ceiling above home; the
    side with the lower ``A`` is flown.

    Returns ``(items, check, rtl_altitude_m)``, the check failed (and no items) when no side passes.
    """
    terrain, hz, margin, ac = spec.site.terrain, spec.safety.hazards, spec.clearance_m, spec.flight_aircraft
    home, last = np.asarray(home, float), np.asarray(path[-1], float)
    heading = path_heading(path, first=False)
    radius, climb, top = rtl_radius(ac), climb_over_ground(spec), home[2] + ac.max_agl_m
    need_home, top_home, known_c, zone_c = home_circle(spec, home, radius)
    disc = _capture_disc(spec, home, radius)  # the RTL begins over home, at its circle's centre
    top = min(top, top_home)  # the RTL circles home at A
    if not known_c or zone_c:
        why = "leaves the terrain read" if not known_c else "reaches a no-fly zone's margin"
        return [], Check("return", False, f"return to launch: the loiter circle at home {why}",
                         {"rtl_radius_m": radius}), None
    best, why = None, []
    for side in (1.0, -1.0):
        name = "left" if side > 0 else "right"
        lap, tangent, centre = climb_lap(last, heading, radius, side)
        closed = np.vstack([lap, lap[:1]])
        ground, known = height_beyond(terrain, closed[:, 0], closed[:, 1])
        floor = margin_floor(closed[:, 0], closed[:, 1], ground, margin, hz)[:-1]
        ground = ground[:-1]
        if not known.all():
            why.append(f"the {name} circle leaves the terrain read")
            continue
        if hz.zones and float(np.max(hz.zone_depth(lap[:, 0], lap[:, 1]))) > 0:
            why.append(f"the {name} circle reaches a no-fly zone's margin")
            continue
        to_home = home[None, :2] - lap
        if float(np.hypot(*(home[:2] - centre))) < LINED_UP_RADII * radius:
            exits = np.arange(len(lap))
        else:
            err = np.arctan2(tangent[:, 0] * to_home[:, 1] - tangent[:, 1] * to_home[:, 0],
                             np.sum(tangent * to_home, axis=1))
            exits = np.flatnonzero(np.abs(err) <= math.radians(LINED_UP_DEG))
        lines = [lap[j] + np.linspace(0.0, 1.0, max(2, int(math.ceil(np.hypot(*to_home[j]) / CHECK_STEP_M)) + 1)
                 )[:, None] * to_home[j] for j in exits]
        grounds = [height_beyond(terrain, w[:, 0], w[:, 1]) for w in lines]  # each line's ground read once
        need_lines = max((float(margin_floor(w[:, 0], w[:, 1], g, margin, hz).max()) for w, (g, _) in zip(lines, grounds)),
                         default=-math.inf)
        if not all(known_w.all() for _, known_w in grounds):
            why.append(f"the way home from the {name} circle leaves the terrain read")
            continue
        if hz.zones and any(float(np.max(hz.zone_depth(w[:, 0], w[:, 1]))) > 0 for w in lines):
            why.append(f"the way home from the {name} circle crosses a no-fly zone's margin")
            continue
        alt = rtl_step(max(need_home, need_lines, float(floor.max()), float(last[2]), disc[0]), float(home[2]))
        if home[2] + alt > top + 1e-9:
            why.append(f"the {name} circle and the way home from it need {alt:g} m above home, more than the "
                       f"ceiling ({ac.max_agl_m:g} m above home and above the lowest ground under the loiter circle "
                       f"there) leaves")
            continue
        if home[2] + alt - float(ground.min()) > ac.max_agl_m + 1e-9:
            why.append(f"at {alt:g} m above home the {name} circle rises more than {ac.max_agl_m:g} m above the ground")
            continue
        if home[2] + alt - min((float(g.min()) for g, _ in grounds), default=math.inf) > ac.max_agl_m + 1e-9:
            why.append(f"at {alt:g} m above home the way home from the {name} circle rises more than "
                       f"{ac.max_agl_m:g} m above the ground")
            continue
        # the RTL begins over home, at its loiter circle's centre: the disc ArduPlane may sweep capturing it, at A
        if (captured := capture_refused(disc, 0.0, home[2] + alt, home[2] + alt)) is not None:
            why.append(f"at {alt:g} m above home the return to launch from over home: {captured}")
            continue
        # the climb, lap after lap until A, against the floor under it
        s = np.arange(int(math.ceil((home[2] + alt - last[2]) / (climb * CHECK_STEP_M))) + 1) * CHECK_STEP_M
        j = np.arange(len(s)) % len(lap)
        short = floor[j] - np.minimum(last[2] + s * climb, home[2] + alt)
        if float(short.max()) > 1e-6:
            k = int(np.argmax(short))
            why.append(f"the climb on the {name} circle comes within the margin {s[k]:.0f} m from the path's end "
                       f"(at {lap[j[k], 0]:.0f}, {lap[j[k], 1]:.0f})")
            continue
        if best is None or alt < best[0]:
            best = (alt, side, centre, float(s[-1]))
    if best is None:
        return [], Check("return", False, "return to launch: " + "; ".join(why), {"rtl_radius_m": radius}), None
    alt, side, centre, climbed = best
    z = float(home[2] + alt)
    figures = {"rtl_radius_m": radius, "rtl_altitude_m": alt, "climb_circle": {
        "side": "left" if side > 0 else "right", "centre": [float(centre[0]), float(centre[1])], "radius_m": radius,
        "climb_m": z - float(last[2]), "laps": climbed / (2 * math.pi * radius)}}
    how = (f"a climb on a {radius:g} m circle to the {figures['climb_circle']['side']} of the end, "
           f"{z - float(last[2]):.0f} m up to {alt:g} m above home ({figures['climb_circle']['laps']:.1f} laps)"
           if z - float(last[2]) >= 0.5 else
           f"a {radius:g} m circle to the {figures['climb_circle']['side']} of the end at {alt:g} m above home")
    line = (f"return to launch after {how}, keeping the margin on the circle, on the way home and on the loiter "
            f"circle there")
    # ArduPlane: a negative loiter radius circles counter-clockwise (to the left); param1 1: leave once headed for
    # the next item; param4 1: the next leg runs from where the circle is left (MAVLink's "xtrack location", read by
    # AP_Mission as loiter_xtrack), as checked and flown here, not from the circle's centre (0), a radius beside it
    items = [Item(it.NAV_LOITER_TO_ALT, (1.0, -radius if side > 0 else radius, 0.0, 1.0), (float(centre[0]),
                  float(centre[1]), z), "climb on a circle"),
             Item(it.NAV_WAYPOINT, (0.0, float(spec.flight_plan.acceptance_m), 0.0, yaw_param(spec.flight_plan)),
                  (float(home[0]), float(home[1]), z), "over home"),
             Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return to launch")]
    return items, Check("return", True, line, figures), alt


#: The way back turns round on circles of the derived path's own curve radius, and rounds its pull-ups
#: to it (:data:`~agrifly.planning.encoding.CURVE_RADIUS_FACTOR` R_min: both curvatures at once stay
#: within R_min), and rejoins the path :data:`REJOIN_RADII` of those radii back.
TURN_ROUND_FACTOR = CURVE_RADIUS_FACTOR
REJOIN_RADII = 4.0


def _distinct(xy: np.ndarray) -> np.ndarray:
    """A polyline without its repeated vertices (zero-length segments have no heading)."""
    return xy[np.concatenate([[True], np.hypot(*np.diff(xy[:, :2], axis=0).T) > 1e-9])]


def build_retraced_return(spec, path, home) -> tuple[list, Check, float | None]:
    """The way home along the path flown back, for an end from which the straight way home cannot
    keep the margin under the ceiling (a hill higher than the ceiling between the end and home).

    The aircraft turns round on the shortest path of bounded curvature (Dubins, radius
    :data:`TURN_ROUND_FACTOR` R_min, the derived path's own; each of the words, shortest first,
    until one passes) to the path :data:`REJOIN_RADII` of those radii back from its end, heading
    back along it, then follows the path's track backwards, on waypoints of altitudes of their own
    (:func:`_way_home`): a path flown back climbs where it descended and descends where it climbed,
    so an aircraft whose limits differ may fly it higher.  As the plan's own path, the way is checked
    on the curve planned; the autopilot's tracking error is the margin's tracking allowance.  Not
    rounded: the join at the end, where the way back's first slope meets the slope the path arrives
    on; rounded at the turn radius ``R`` the flight there would run at most ``R (1 / cos(dg / 2) - 1)`` off the legs, ``dg`` at most the climb plus the
    dive limit (1.7 m for agrifly's generic aircraft, 0.7 m for the aerosonde, 0.6 m for the J-3 Cub).

    Returns ``(items, check, rtl_altitude_m)``; the check failed with the reasons, and no items,
    when no turn round passes.
    """
    ac = spec.flight_aircraft
    path = np.asarray(path, float)
    last, heading = path[-1], path_heading(path, first=False)
    radius = TURN_ROUND_FACTOR * ac.r_min_m

    def refused(why: str):
        return [], Check("return", False, "return to launch along the path flown back: " + why, {}), None

    over_home = _over_home(spec, home)
    if isinstance(over_home, str):
        return refused(over_home)
    back = densify_linear(_distinct(path[::-1, :2]), CHECK_STEP_M)
    s_back = along_track(back)
    if s_back[-1] < 2.0 * REJOIN_RADII * radius:
        return refused(f"the path ({s_back[-1]:.0f} m) is too short to turn round on and follow back")
    j0 = int(np.searchsorted(s_back, REJOIN_RADII * radius))
    h0 = math.atan2(heading[1], heading[0])
    h1 = math.atan2(back[j0 + 1, 1] - back[j0, 1], back[j0 + 1, 0] - back[j0, 0])
    lengths, *pieces = every_word(last[:2], h0, back[j0], h1, radius)
    why = []
    for w in np.argsort(lengths):
        if not np.isfinite(lengths[w]):
            break
        turn = sample(last[:2], h0, int(w), [float(p[w]) for p in pieces], radius, CHECK_STEP_M)[:, :2]
        way = _way_home(spec, np.vstack([turn, back[j0 + 1:]]), last, home, over_home, radius)
        if isinstance(way, str):
            why.append(f"{WORDS[w]}: {way}")
            continue
        items, rtl_items, rtl_check, alt, figures = way
        line = (f"return to launch along the path flown back: a turn round ({WORDS[w]}, radius {radius:.0f} m), "
                f"{len(items)} waypoints over {figures['length_m']:.0f} m keeping the margin (at most "
                f"{figures['highest_agl_m']:.0f} m above the ground), then "
                + rtl_check.line.removeprefix("return to launch "))
        figures = {"turn_round": WORDS[w], "turn_radius_m": radius, **figures, "refused": why}
        return items + rtl_items, Check("return", True, line, {**rtl_check.figures, "way_back": figures}), alt
    return refused(" / ".join(why) or "no turn round reaches the path")


def _over_home(spec, home, ref_z: float | None = None, at: str = "at home") -> float | str:
    """The altitude (m) a way home arrives at over ``home``: the RTL's loiter altitude there (the least
    multiple of 5 m above home, at least 5 m, that keeps the margin on its circle, :func:`~.loiter.home_circle`,
    and where the ceiling allows on the disc its capture from the centre may sweep); or why none can (that
    circle needs more than the ceiling: no return to launch can circle there)."""
    home, radius = np.asarray(home, float), rtl_radius(spec.flight_aircraft)
    ref = float(home[2]) if ref_z is None else float(ref_z)
    need_home, top_home, _, zone = home_circle(spec, home, radius)
    circling = circle_refused(spec, home, radius, need_home, top_home, zone, ref, at)
    if circling is not None:
        return circling
    alt = ref + rtl_step(need_home, ref, rally=at != "at home")
    # a way that ends over the circle's centre begins its RTL there, and the capture may sweep the disc (loiter.py):
    # aimed at the disc's need where the ceiling over it allows; else the return is begun from an earlier waypoint
    need_disc, top_disc, known_disc = _capture_disc(spec, home, radius)
    higher = ref + rtl_step(max(need_home, need_disc), ref, rally=at != "at home")
    return higher if known_disc and higher <= min(top_home, top_disc) + 1e-9 else alt


def _way_home(spec, track, last, home, over_home: float, radius: float, ref_z: float | None = None,
              at: str = "at home"):
    """The way home along ``track`` ``(K, 2)`` (its first sample the path's end ``last``, its last home) on
    waypoints of their own altitudes, checked, then the return to launch from the last one.

    The altitudes: the lowest profile over the margin under the track (plus
    :data:`~agrifly.flight.vertical.CLEARANCE_MARGIN_M` and the waypoint tolerance) that leaves the end
    at its altitude and arrives no lower than ``over_home`` where the ceiling allows, within the climb
    and dive limits less their margins, pull-ups rounded at ``radius``
    (:func:`~agrifly.flight.vertical.flyable_profile`).  Thinned to the waypoint tolerance; the legs
    between the waypoints, altitude linear along each as ArduPlane flies them, checked at 2 m against
    the margin, the ceiling and the no-fly zones; then :func:`build_return` from the last waypoint.

    Returns ``(waypoint items, RTL items, RTL check, RTL altitude, figures)``, or why not (a str).
    """
    terrain, hz, margin, ac = spec.site.terrain, spec.safety.hazards, spec.clearance_m, spec.flight_aircraft
    tol = spec.flight_plan.waypoint_tolerance_m
    s = along_track(track)
    ground, known = height_beyond(terrain, track[:, 0], track[:, 1])
    if not known.all():
        return "the way leaves the terrain read"
    floor = margin_floor(track[:, 0], track[:, 1], ground, margin, hz) + CLEARANCE_MARGIN_M + tol
    # leave at the end's altitude; arrive at the RTL's loiter altitude where the ceiling allows (else it climbs)
    floor[0], floor[-1] = float(last[2]), max(floor[-1], min(over_home, float(ground[-1]) + ac.max_agl_m))
    z = flyable_profile(floor, s, ac, radius, spacing_m=CHECK_STEP_M)[0]
    if float(z[0]) > float(last[2]) + 0.5:
        return (f"it would have to leave the end {float(z[0]) - float(last[2]):.1f} m higher to keep the margin "
                "ahead within the climb limit")
    z[0] = float(last[2])  # where the aircraft is: the first leg is checked from there
    profile = np.column_stack([track, z])
    points = profile[kept_clear(spec, profile, thin(profile, tol))]
    legs = legs_flown(spec, points, CHECK_STEP_M)  # as ArduPlane flies them: altitude linear along each
    d, agl, xy = legs.along_m, legs.agl_m, legs.xyz
    if not legs.known.all():
        return "its legs leave the terrain read"
    if float(legs.short_m.max()) > 1e-6:
        k = int(np.argmax(legs.short_m))
        return (f"it comes {legs.short_m[k]:.1f} m within the margin {d[k]:.0f} m along the way "
                f"(at {xy[k, 0]:.0f}, {xy[k, 1]:.0f})")
    if float(agl.max()) > ac.max_agl_m + 1e-6:
        k = int(np.argmax(agl))
        return (f"it rises more than the ceiling, {ac.max_agl_m:g} m above the ground, {d[k]:.0f} m along the way "
                f"(at {xy[k, 0]:.0f}, {xy[k, 1]:.0f})")
    if legs.in_zone.any():
        return "it reaches a no-fly zone's margin"
    # the return to launch from the last waypoint; else from the latest earlier one whose return passes (its
    # turn at home, tangent to the heading the way arrives on, may not keep the margin where a straight run in does)
    first_line = None
    for k in range(len(points), max(len(points) - RTL_CUTS, 1), -1):
        rtl_items, rtl_check, alt = build_return(spec, points[:k], home, ref_z, at)  # from the last leg flown
        if rtl_check.ok:
            break
        first_line = first_line or rtl_check.line
    else:
        return f"from its last waypoint, {first_line}"
    flown = points[:k]
    length = float(along_track(flown)[-1])  # the legs flown: those checked above, up to the k-th waypoint
    items = [Item(it.NAV_WAYPOINT, (0.0, float(spec.flight_plan.acceptance_m), 0.0, yaw_param(spec.flight_plan)),
                  tuple(float(v) for v in p), "way back") for p in flown[1:]]
    return items, rtl_items, rtl_check, alt, {"waypoints": len(items), "length_m": length,
                                              "highest_agl_m": float(agl[d <= length + 1e-6].max())}


#: Waypoints of a way home, from its last, from which its return to launch is tried (:func:`_way_home`).
RTL_CUTS = 12


#: States the search of a way home expands at most: it runs only where no return above passes.
WAY_HOME_EXPANSIONS = FIRST_EXPANSIONS


def way_home_goal(spec, home, ref_z: float | None = None,
                  at: str = "at home") -> tuple[tuple[float, float, float], float] | str:
    """Where a searched way home ends: over ``home`` at the RTL's loiter altitude (:func:`_over_home`),
    kept :data:`~agrifly.planning.route.ROUTE_SLACK_M` inside the margin and the ceiling there; with that
    loiter altitude.  Or why no way home can end there (the loiter circle needs more than the ceiling).
    """
    ac, home = spec.flight_aircraft, np.asarray(home, float)
    over_home = _over_home(spec, home, ref_z, at)
    if isinstance(over_home, str):
        return over_home
    ground = float(height_beyond(spec.site.terrain, home[:1], home[1:2])[0][0])
    floor = float(margin_floor(home[:1], home[1:2], np.array([ground]), spec.clearance_m, spec.safety.hazards)[0])
    z = min(max(over_home, floor + CLEARANCE_MARGIN_M + ROUTE_SLACK_M), ground + ac.max_agl_m - ROUTE_SLACK_M)
    return (float(home[0]), float(home[1]), z), over_home


def search_way_home(spec, end, goal, heading: float | None = None, end_slack_m: float = 0.0) -> RouteSearch:
    """The route search (:func:`~agrifly.planning.route.search_route`) of a way home from ``end``
    ``(3,)`` to ``goal`` (:func:`way_home_goal`), leaving on ``heading`` (rad, counter-clockwise from +x;
    None: any of the lattice's), within :data:`WAY_HOME_EXPANSIONS` states.  ``end_slack_m`` as the
    route search's: 0 lets the first primitive leave along the margin itself (an end a metre above it,
    as a plan's may be, has no way out that keeps 2 m inside it),
    :data:`~agrifly.planning.route.ROUTE_SLACK_M` keeps that room.
    """
    return search_route(spec.site.terrain, np.asarray(end, float), goal, spec.flight_aircraft, spec.safety.hazards,
                        max_expansions=WAY_HOME_EXPANSIONS, end_slack_m=end_slack_m, start_heading=heading)


def build_searched_return(spec, path, home, ref_z: float | None = None, at: str = "at home"
                          ) -> tuple[list, Check, float | None]:
    """The way home searched, for an end from which neither ArduPlane's return, nor a climb on a circle,
    nor the path flown back keeps the margin under the ceiling (an end in a valley narrower than a turn
    round, or a path that flown back would climb where the aircraft glides).

    The route search of the plans (:func:`~agrifly.planning.route.search_route`: hybrid A* over
    position, heading and altitude, arcs of 1.5 R_min that may wind and circle) from the path's end,
    leaving on the heading the aircraft arrives on, to the RTL's loiter altitude over home, within
    :data:`WAY_HOME_EXPANSIONS` states; its track is then flown as :func:`_way_home` says (waypoints of
    their own altitudes, checked), and the return to launch from its last waypoint.  ``home``, ``ref_z``
    and ``at`` as :func:`build_return`'s (a rally point's place, and home's ground).

    Returns ``(items, check, rtl_altitude_m)``; the check failed with the reason, and no items, when
    the search finds no way or its way fails a check.
    """
    path, home = np.asarray(path, float), np.asarray(home, float)
    last, heading = path[-1], path_heading(path, first=False)

    def refused(why: str):
        return [], Check("return", False, "return to launch along a way home searched: " + why, {}), None

    target = way_home_goal(spec, home, ref_z, at)
    if isinstance(target, str):
        return refused(target)
    goal, over_home = target
    first_why = None
    # first letting the way leave along the margin itself; where the profile over it then finds no room near
    # the end, searched again keeping the route search's slack there (as the plans' second route search)
    for slack in (0.0, ROUTE_SLACK_M):
        found = search_way_home(spec, last, goal, math.atan2(heading[1], heading[0]), end_slack_m=slack)
        if found.route is None:
            return refused(first_why or found.why.replace("out of the start", "on from the path's end"))
        route = found.route
        x, y = route.sample(max(int(math.ceil(route.length_m / CHECK_STEP_M)) + 1, 2))
        way = _way_home(spec, np.column_stack([x, y]), last, home, over_home, route.radius_m, ref_z, at)
        if not isinstance(way, str):
            break
        first_why = first_why or f"the way found ({route.length_m:.0f} m): {way}"
    else:
        return refused(first_why)
    items, rtl_items, rtl_check, alt, figures = way
    line = (f"return to launch along a way home searched: {len(items)} waypoints over {figures['length_m']:.0f} m "
            f"({route.turning_deg:.0f} deg of turns) keeping the margin (at most {figures['highest_agl_m']:.0f} m "
            "above the ground), then " + rtl_check.line.removeprefix("return to launch "))
    figures = {**figures, "turning_deg": route.turning_deg, "turn_radius_m": route.radius_m,
               "expansions": found.expansions, "search_s": found.seconds}
    return items + rtl_items, Check("return", True, line, {**rtl_check.figures, "way_searched": figures}), alt
