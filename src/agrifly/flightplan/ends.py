"""The lines between the path and the ground: take-off and landing, and the terrain they need read.

Each is built and checked against the terrain read, the margin and the no-fly zones
(:mod:`.build`'s docstring says what a mission holds; these are its first and last items):
:func:`build_take_off` (``NAV_TAKEOFF`` on the climb that ends at the path's first sample) and
:func:`build_landing` (``DO_LAND_START``, ``NAV_LAND`` on the glide ahead of its last one);
:func:`room_for_ends` reads the terrain as far as they reach.  The way home is :mod:`.returns`.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..errors import AgriflyInputError
from ..flight.aircraft import over_ground_rad
from ..flight.margin import first_clear
from ..flight.vertical import margin_floor
from ..planning.route import WIDER_READ_FACTOR, route_room_m
from ..spec import FlightPlanSettings
from ..terrain.base import height_beyond
from ..terrain.site import DEFAULT_READ_MARGIN_M
from . import items as it
from .items import Check, Item, yaw_param
from .params import ARDUPLANE

#: Sample step (m) of the take-off and landing lines checked against the terrain.
CHECK_STEP_M = 2.0
#: Before a take-off line first clears the margin, the share of its height above the launch point it gains
#: over the ground and obstacles (a landing's the same, above the touchdown): ICAO PANS-OPS departures
#: (Doc 8168, Vol. II) climb at 3.3 % over an obstacle identification surface of 2.5 %, a clearance of
#: 0.8 % of the distance flown, 0.8 / 3.3 of the height gained.
CLIMB_OUT_SHARE = 0.8 / 3.3
#: Farthest a landing may touch down beyond the last waypoint (m).
MAX_LANDING_RUN_M = 5000.0
#: ArduPlane's default loiter radius (WP_LOITER_RAD), the circle an RTL ends on (m).
RTL_LOITER_RADIUS_M = ARDUPLANE["WP_LOITER_RAD"][0]
#: Degrees kept below the climb and dive limits by the take-off and the landing glide.
SLOPE_MARGIN_DEG = 0.5
#: ArduPlane's flare height (LAND_FLARE_ALT, m) and the float after it (s at the approach
#: airspeed, ``0.9`` of the cruise: halfway from AIRSPEED_MIN, 0.8 of it, as TECS_LAND_ARSPD -1):
#: the aircraft touches down up to that far beyond the land point (agrifly's JSBSim flights
#: float 4-8 s; a J-3 Cub landing on a mountainside heading floated 9.6 s, docs/steep-flights.md: not a bound).
FLARE_HEIGHT_M = ARDUPLANE["LAND_FLARE_ALT"][0]
FLOAT_S = 8.0
#: The landing's approach airspeed over the cruise (halfway from AIRSPEED_MIN, 0.8 of it, as
#: TECS_LAND_ARSPD -1 flies).
APPROACH_SHARE = 0.9
#: How far (m) the ground past the land point may lie below the line of :func:`strip_fall_limit` from it:
#: a step of this much at the land point, then the limit's fall, kept both presets' touchdowns within 90 % of
#: their strips in JSBSim (``benchmarks/landing_float.py --steps``, docs/landing-float.md), so that a DEM's
#: few centimetres of noise just past the land point do not refuse a landing.
STRIP_DIP_M = 0.1


def float_strip_m(cruise_mps: float, tailwind: float = 0.0) -> float:
    """The strip (m) beyond the land point a landing may touch down in: :data:`FLOAT_S` at the
    approach ground speed, 0.9 of the cruise ``cruise_mps`` plus the ``tailwind`` (m/s along the
    landing's heading, :func:`tailwind_mps`; a headwind is not counted on, a wind may drop).  The plan
    checks it and the simulated flight is judged by it."""
    return FLOAT_S * (APPROACH_SHARE * cruise_mps + max(0.0, tailwind))


def tailwind_mps(wind, u) -> float:
    """The component (m/s) of ``wind`` (:class:`~agrifly.spray.drift.Wind` or None) along the horizontal
    heading ``u`` ``(east, north[, up])``: positive from behind, negative a headwind, 0 without a wind."""
    if wind is None or not wind.speed_mps:
        return 0.0
    u = np.asarray(u, float)[:2]
    return float(np.dot(wind.velocity, u)) / max(float(np.hypot(*u)), 1e-12)


def strip_fall_limit(aircraft, tailwind: float = 0.0) -> float:
    """The steepest fall (a gradient, m per m) of the ground beyond the land point, a line from it,
    over which ``aircraft`` touches down within its strip, in still air: the measured
    :attr:`~agrifly.flight.aircraft.FixedWing.strip_fall_pct` where it has one, else the flare's sink
    (``TECS_LAND_SINK``) over the approach speed, 0.9 of the cruise (ground falling faster than the
    flare sinks is never met).  That rule is necessary, not sufficient: it was called a bound until
    2026-12-24, when the J-3 Cub, flown with the parameters agrifly writes, floated past its strip over
    a 1 % fall, below its 0.93 % (``docs/landing-float.md``: measured 0.25 %; the aerosonde's 3 % lies
    above its 1.1 %).  It stands for the aircraft no flight model checks.  With a ``tailwind`` (m/s from
    behind) the limit is scaled by the approach airspeed over the ground speed: the same sink a second
    over more ground (not measured; a headwind is not counted on)."""
    v = APPROACH_SHARE * aircraft.airspeed_mps
    still = aircraft.strip_fall_pct / 100.0 if aircraft.strip_fall_pct is not None else ARDUPLANE["TECS_LAND_SINK"][0] / v
    return still if tailwind <= 0.0 else still * v / (v + tailwind)

#: PX4's default landing slope limit (FW_LND_ANG, deg): its FeasibilityChecker refuses a landing
#: approach steeper than this plus 0.1 deg.
PX4_LAND_ANGLE_DEG = 5.0
#: How much farther than over flat ground a take-off or landing line may reach before it meets the
#: ground, for the terrain read around the path's ends (:func:`ground_reach_m`): ground falling away
#: behind the start or ahead of the end lengthens the line.
REACH_FACTOR = 1.5


def climb_slope_rad(aircraft, tailwind: float = 0.0) -> float:
    """A climb at the climb limit less :data:`SLOPE_MARGIN_DEG` (at least 0.5 deg), to the air; over the
    ground with a ``tailwind`` (m/s from behind) at the cruise (:func:`over_ground_rad`)."""
    return over_ground_rad(math.radians(max(aircraft.max_climb_deg - SLOPE_MARGIN_DEG, 0.5)), aircraft.airspeed_mps,
                           tailwind)


def take_off_pitch_deg(aircraft) -> float:
    """``NAV_TAKEOFF``'s least pitch (param1, deg): the climb limit less :data:`SLOPE_MARGIN_DEG` rounded down
    to whole degrees, at least 1.  ArduPlane reads whole degrees: AP_Mission keeps param1 in a ``uint16_t``
    and ``do_takeoff`` takes ``(int16_t)cmd.p1 * 100`` centidegrees, 4 deg for 0 (ArduPlane/commands_logic.cpp),
    so a 14.5 written is a 14 deg climb."""
    return float(max(math.floor(aircraft.max_climb_deg - SLOPE_MARGIN_DEG), 1))


def take_off_slope_rad(aircraft, tailwind: float = 0.0) -> float:
    """The take-off climb: :func:`take_off_pitch_deg`, to the air; over the ground with a ``tailwind`` (m/s
    from behind) at the cruise (:func:`over_ground_rad`)."""
    return over_ground_rad(math.radians(take_off_pitch_deg(aircraft)), aircraft.airspeed_mps, tailwind)


def landing_slope_rad(aircraft, autopilot: str, tailwind: float = 0.0) -> float:
    """The landing glide: the dive limit less :data:`SLOPE_MARGIN_DEG`, on PX4 at most its ``FW_LND_ANG``, to
    the air; over the ground with a ``tailwind`` (m/s from behind) at the approach airspeed
    (:func:`over_ground_rad`)."""
    deg = aircraft.max_dive_deg - SLOPE_MARGIN_DEG
    if autopilot == "px4":
        deg = min(deg, PX4_LAND_ANGLE_DEG)
    return over_ground_rad(math.radians(max(deg, 0.5)), APPROACH_SHARE * aircraft.airspeed_mps, tailwind)


def ground_reach_m(aircraft, settings, start_agl_m: float, end_agl_m: float, wind_mps: float = 0.0) -> float:
    """How far (m) from the path's ends the mission's take-off and landing may reach: over flat
    ground, the start's height above it over the take-off slope and the end's over the landing
    glide plus the float strip, each as a tailwind of ``wind_mps`` (m/s) draws them
    (:func:`over_ground_rad`, :func:`float_strip_m`; the heading is not known yet), times
    :data:`REACH_FACTOR` (0 for an airborne start and no landing).  The terrain read must hold that
    much around the ends for the files' checks to see the ground."""
    runs = [0.0]
    if settings.launch == "ground":
        runs.append(max(start_agl_m, 0.0) / math.tan(take_off_slope_rad(aircraft, wind_mps)))
    if settings.finish == "land":
        runs.append(max(end_agl_m, 0.0) / math.tan(landing_slope_rad(aircraft, settings.autopilot, wind_mps))
                    + float_strip_m(aircraft.airspeed_mps, wind_mps))
    return REACH_FACTOR * max(runs)


#: Reads of the terrain at most, each farther, for :func:`room_for_ends`.
ROOM_READS = 3


def _lowest_near(terrain, p, margin_m: float) -> float:
    """The lowest ground read (m) within ``margin_m`` (a square) of ``p``, sampled on a 101 x 101 grid."""
    g = np.linspace(-margin_m, margin_m, 101)
    x, y = np.meshgrid(float(p[0]) + g, float(p[1]) + g)
    z, known = height_beyond(terrain, x.ravel(), y.ravel())
    return float(np.min(z[known], initial=float(p[2])))


class Reads(NamedTuple):
    """The reads of one DEM a mission needs (:func:`room_for_ends`)."""

    search: object  #: Site: the terrain the plan searches
    check: object  #: Site: the terrain the mission files' checks read (``search`` where it holds the lines)
    wider: object  #: Site or None: the search's read :data:`~agrifly.planning.route.WIDER_READ_FACTOR` times as far

    @classmethod
    def one(cls, site) -> "Reads":
        """A single read for all three uses (a read given, a preset map): no wider one."""
        return cls(site, site, None)

    @property
    def widest(self):
        """The read of largest area: the one a mission's obstacles are placed on, so that none a check
        or a search reaches is left out."""
        def area(site):
            b = site.bounds
            return (b.xmax - b.xmin) * (b.ymax - b.ymin)
        return max((r for r in self if r is not None), key=area)


def room_for_ends(source, site, around, aircraft, settings, start, end, wider: bool = True,
                  wind_mps: float = 0.0) -> Reads:
    """The terrain a mission searches, the terrain its files' checks read, and the wider read the plan
    searches again where no path over the first is flyable: ``site`` read again farther while a take-off
    or landing line may reach beyond it.

    A line from an end at the take-off slope or the landing glide meets the ground no farther than
    :func:`ground_reach_m` of the end's height above the ground it passes over.  The search's read
    holds flat ground's reach (the height above the ground under the end): a wider search area
    would change the plan, not only its checks; and at least the route search's goal reach
    (:func:`~agrifly.planning.route.route_room_m`), for a route that must wind or circle near the
    ends.  The checks' read holds the reach down to the
    lowest ground read around the end, on whatever heading the path leaves or reaches it, read
    again while that is farther than the read, at most :data:`ROOM_READS` times and not past the
    :data:`MAX_LANDING_RUN_M` (and float strip) the checks look along, and as a tailwind of the whole
    ``wind_mps`` lengthens the lines (the search's read keeps still air's lines, and the route search's goal
    reach in that wind: its circles are wider, :meth:`~agrifly.flight.aircraft.FixedWing.in_tailwind`); a read larger than the DEM's
    cell limit is not made (the checks then say that the line leaves the terrain read).  The wider
    read is none where it is not asked for (``wider=False``: a cover's transits, an export), where
    the DEM's cell limit refuses it, or where it would hold no more than the search's (a DEM tile
    the search's read already covers whole).

    Parameters
    ----------
    source : SiteSource
        The DEM, read around ``around`` (:meth:`~agrifly.terrain.site.SiteSource.load`).
    site : Site
        Its read with the default margin.
    start, end : (x, y, z)
        The mission's ends (m).

    Returns
    -------
    Reads
        ``(search, check, wider)``: ``site`` itself where it holds the lines.
    """
    cap = MAX_LANDING_RUN_M + float_strip_m(aircraft.airspeed_mps, wind_mps)
    margin, search, searched_m = DEFAULT_READ_MARGIN_M, None, DEFAULT_READ_MARGIN_M
    for falling in (False,) + (True,) * ROOM_READS:
        below = [_lowest_near(site.terrain, p, margin) if falling else float(site.terrain.height(p[0], p[1]))
                 for p in (start, end)]
        heights = (float(p[2]) - g for p, g in zip((start, end), below))
        need = min(ground_reach_m(aircraft, settings, *heights, wind_mps=wind_mps if falling else 0.0), cap)
        need = need if falling else max(need, route_room_m(aircraft.in_tailwind(wind_mps)))
        if need > margin + 1e-6:
            try:
                site, margin = source.load(around=around, margin_m=need), need
            except AgriflyInputError:  # more cells than a read may hold: keep the last read
                break
        elif falling:
            break
        if search is None:
            search, searched_m = site, margin
    search = search or site
    more = None
    if wider:
        try:
            more = source.load(around=around, margin_m=WIDER_READ_FACTOR * searched_m)
        except AgriflyInputError:  # more cells than a read may hold
            more = None
        if more is not None and more.bounds == search.bounds:  # the DEM ends within the search's read
            more = None
    return Reads(search, site, more)


def read_for_mission(source, start, end, aircraft=None, settings=None, *, window=None, window_geo=None,
                     margin_m: float | None = None, around=None, more_around=(), wider: bool = False,
                     labels=("the start", "the end"), wind_mps: float = 0.0):
    """The terrain a mission reads, and its end points on it: one call for the command line and the API.

    A preset map is read whole.  A DEM is read within ``window`` or ``window_geo`` when given, else
    ``margin_m`` (default :data:`~agrifly.terrain.site.DEFAULT_READ_MARGIN_M`) round ``around`` (default the
    end points given, and ``more_around``).  Over a read by default, with both ends and the ``aircraft``,
    :func:`room_for_ends` reads farther where a take-off, landing or route search needs; a read the caller
    fixed (a window or a margin) is theirs, neither widened nor searched again wider.

    Parameters
    ----------
    source : SiteSource
        :func:`~agrifly.terrain.site.open_source`'s terrain, not read yet.
    start, end : (x, y, z), GeoPoint or None
        The mission's ends, local metres (z above the datum) or degrees with a height above ground
        (:class:`~agrifly.terrain.site.GeoPoint`); None: not given (a preset map's defaults apply).
    aircraft : FixedWing, optional
        Without it, no farther read (a path evaluated).
    settings : FlightPlanSettings, optional
        The take-off and landing the mission files fly (default ``FlightPlanSettings()``).
    around : list of (label, (x, y)), optional
        The points a DEM is read round, instead of the ends (a path's samples).
    more_around : list of (label, (x, y))
        Points read round besides the ends (a field's vertices).
    wider : bool
        Also make the wider read a plan searches again where it is not flyable (``Reads.wider``).
    labels : (str, str)
        The ends' names in messages.
    wind_mps : float
        The wind's speed (m/s): the checks' read holds the take-off and landing lines a tailwind of it
        lengthens, and the search's read the wider circles a route winds on in it.

    Returns
    -------
    (Reads, start, end)
        The reads, and the ends in local ``(x, y, z)`` (None where not given).
    """
    if margin_m is not None and (window is not None or window_geo is not None):
        raise AgriflyInputError("a read margin applies without a window; a window fixes what is read")
    given = [(label, p) for label, p in zip(labels, (start, end)) if p is not None]
    if around is None:
        around = list(more_around) + [(label, source.xy(p, label)) for label, p in given]
    if source.dem is None:
        site = source.load()
    else:
        site = source.load(window=window, window_geo=window_geo, around=around, margin_m=margin_m)
    start, end = (None if p is None else site.place(p, label) for label, p in zip(labels, (start, end)))
    fixed = source.dem is None or window is not None or window_geo is not None or margin_m is not None
    if fixed or not around or aircraft is None or start is None or end is None:
        return Reads.one(site), start, end
    settings = FlightPlanSettings() if settings is None else settings
    return room_for_ends(source, site, around, aircraft, settings, start, end, wider, wind_mps), start, end


def path_heading(path: np.ndarray, first: bool) -> np.ndarray:
    """Unit horizontal direction of the path's first (or last) leg longer than a metre."""
    p = path if first else path[::-1]
    d = p[1:, :2] - p[0, :2]
    far = np.nonzero(np.hypot(d[:, 0], d[:, 1]) > 1.0)[0]
    v = d[far[0]] if far.size else d[-1]
    u = v / max(float(np.hypot(*v)), 1e-12)
    return u if first else -u


def bearing_deg(u) -> float:
    """Compass bearing (deg from north, clockwise) of a horizontal direction ``(east, north)``."""
    return math.degrees(math.atan2(u[0], u[1])) % 360.0


class EndLine(NamedTuple):
    """A take-off's climb or a landing's glide, sampled every :data:`CHECK_STEP_M` and read from its
    ground end (the launch or touchdown point) to the path's end it joins: arrays ``(n,)``.

    ``required_m`` is the one rule for where the margin applies on such a line, which the plan's
    check holds the planned line to and the simulated flight's verdict holds the flown one to, less
    the tracking allowance (:func:`agrifly.simulation.mission.score_mission`): from the first sample
    that clears the margin (``boundary``, :func:`~agrifly.flight.margin.first_clear`) the margin;
    short of it :data:`CLIMB_OUT_SHARE` of the height above the ground end, gained over the
    clearance the ground end has (below zero where a coarse cell's highest node or an obstacle
    stands above it), and never more than the margin.
    """

    along_m: np.ndarray  # horizontal distance from the ground end (m), increasing
    x: np.ndarray
    y: np.ndarray
    climbed_m: np.ndarray  # height above the ground end (m)
    clearance_m: np.ndarray  # above the ground, a coarse cell's maxima and the obstacles (m)
    agl_m: np.ndarray  # above the (bilinear) ground (m)
    required_m: np.ndarray  # what the rule asks of the planned line (m)
    boundary: int | None  # the first sample at least the margin clear, None if none is
    margin_m: float
    u: np.ndarray  # (2,) unit horizontal direction from the path's end towards the ground end

    def along(self, x, y) -> np.ndarray:
        """Horizontal distance (m) from the ground end of points ``(x, y)`` projected on the line."""
        return self.along_m[-1] - ((np.asarray(x, float) - self.x[-1]) * self.u[0]
                                   + (np.asarray(y, float) - self.y[-1]) * self.u[1])

    def at(self, values: np.ndarray, along_m) -> np.ndarray:
        """``values`` (one per sample, e.g. :attr:`required_m` or :attr:`clearance_m`) at horizontal
        distances ``along_m`` from the ground end: the lesser of the two samples around each, the first
        sample's short of it; the margin beyond the path's end (the last sample), where the path's own
        margin applies."""
        d = np.asarray(along_m, float)
        hi = np.clip(np.searchsorted(self.along_m, d), 0, self.along_m.size - 1)
        lo = np.maximum(hi - 1, 0)
        return np.where(d > self.along_m[-1], self.margin_m, np.minimum(values[lo], values[hi]))


def end_line(terrain, hazards, margin_m: float, p, u, gamma: float, run_m: float, end_z: float,
             ground=None) -> EndLine:
    """The line from ``p`` (x, y, z) along the unit ``u`` descending at ``gamma`` to its ground end
    ``run_m`` farther at height ``end_z``, sampled from ``p`` every :data:`CHECK_STEP_M` and returned
    from the ground end (:class:`EndLine`), with its clearance over :func:`~agrifly.flight.vertical.margin_floor`
    and the rule's requirement at margin ``margin_m``.  ``ground``: the terrain's heights at those samples
    from ``p`` on where the caller has read them already (any longer run is cut), else read here."""
    s = np.arange(0.0, MAX_LANDING_RUN_M, CHECK_STEP_M)
    s = s[s <= run_m]
    xs, ys = float(p[0]) + s * u[0], float(p[1]) + s * u[1]
    ground = height_beyond(terrain, xs, ys)[0] if ground is None else np.asarray(ground, float)[: s.size]
    z = float(p[2]) - math.tan(gamma) * s
    clear = (z - margin_floor(xs, ys, ground, margin_m, hazards) + margin_m)[::-1]
    climbed = (z - end_z)[::-1]
    k = first_clear(clear, margin_m)
    below = min(0.0, float(clear[0] - climbed[0])) if clear.size else 0.0
    required = np.minimum(margin_m, below + CLIMB_OUT_SHARE * climbed)
    if k is not None:
        required[k:] = margin_m
    return EndLine((run_m - s)[::-1], xs[::-1], ys[::-1], climbed, clear, (z - ground)[::-1], required, k,
                   float(margin_m), np.asarray(u, float))


def _to_ground(spec, p, u, gamma: float, what: str):
    """The straight line from ``p`` (x, y, z) along ``u`` descending at ``gamma`` to the ground, checked.

    A take-off is this line from the path's first sample backwards (flown the other way, as a
    climb), a landing the line from the last sample ahead.  Returns ``(figures, problems)``:
    ``run_m`` (horizontal length), ``ground`` (x, y, z where it meets the terrain),
    ``least_clearance_m`` over the part more than the margin above that ground, and why it
    fails, if it does: it leaves the known terrain, it does not reach the ground within
    :data:`MAX_LANDING_RUN_M`, it comes within the margin after clearing it, before clearing it it
    passes lower over the ground or an obstacle than :data:`CLIMB_OUT_SHARE` of its height above
    its ground end (a hill under the climb-out), it rises over the ceiling above the ground (a
    valley under it), it meets a no-fly zone's margin.
    """
    terrain, hz, margin = spec.site.terrain, spec.safety.hazards, spec.clearance_m
    s = np.arange(0.0, MAX_LANDING_RUN_M, CHECK_STEP_M)
    xy = np.asarray(p[:2], float)[None, :] + s[:, None] * u[None, :]
    ground, known = height_beyond(terrain, xy[:, 0], xy[:, 1])
    z = float(p[2]) - math.tan(gamma) * s
    down = np.nonzero(z <= ground)[0]
    figures = {"slope_deg": math.degrees(gamma)}
    if not down.size or not known[: down[0] + 1].all():
        why = (f"the {what} line leaves the terrain read before it reaches the ground" if down.size or not known.all()
               else f"the {what} line does not reach the ground within {MAX_LANDING_RUN_M:.0f} m")
        return figures, [why]
    k = int(down[0])
    if k > 0:  # where it meets the ground, between the last sample above it and the first at or below
        above, below = z[k - 1] - ground[k - 1], z[k] - ground[k]
        run = float(s[k - 1] + above / (above - below) * (s[k] - s[k - 1]))
    else:
        run = 0.0
    end_xy = np.asarray(p[:2], float) + run * u
    end = (float(end_xy[0]), float(end_xy[1]), float(height_beyond(terrain, *end_xy)[0]))
    line = end_line(terrain, hz, margin, p, u, gamma, run, end[2], ground=ground)  # the heights read above
    clear = line.clearance_m
    least = math.inf if line.boundary is None else float(np.min(clear[line.boundary:]))
    figures.update(run_m=run, ground=end, least_clearance_m=least, height_m=float(p[2]) - end[2])
    problems = []
    short = line.required_m - clear  # a climb back into the margin, or a hill under the climb-out
    if least < margin - 1e-6:
        problems.append(f"the {what} at {math.degrees(gamma):.1f} deg comes back within {least:.1f} m of the ground "
                        f"or an obstacle after clearing the margin ({margin:g} m)")
    elif short.size and float(short.max()) > 1e-6:
        j = int(np.argmax(short))
        away = float(line.along_m[j])
        problems.append(f"the {what} at {math.degrees(gamma):.1f} deg passes {clear[j]:.1f} m over the ground or an "
                        f"obstacle {away:.0f} m from its ground end, {line.climbed_m[j]:.1f} m above that end: it keeps "
                        f"the margin ({margin:g} m), or where lower {CLIMB_OUT_SHARE:.0%} of its height above that end")
    agl = line.agl_m  # over a valley the straight line may rise over the ceiling
    ceiling = spec.flight_aircraft.max_agl_m
    if agl.size and float(agl.max()) > ceiling + 1e-6:
        j = int(np.argmax(agl))
        away = float(line.along_m[j])
        problems.append(f"the {what} line rises {agl[j]:.0f} m above the ground {away:.0f} m from its ground end, "
                        f"over the ceiling ({ceiling:g} m)")
    if hz.zones and float(hz.zone_depth(np.array([end[0]]), np.array([end[1]]))[0]) > 0:
        problems.append(f"the {what} point lies inside a no-fly zone's margin")
    return figures, problems


def _on_headings(spec, which: str, n: int):
    """``(heading, check, figures)`` of ``spec``'s take-off (``which="take-off"``, a climb out of the start flying
    that heading) or landing (``"landing"``, a glide from the end) on every ``360 / n`` deg (rad, counter-clockwise
    from +x): :func:`build_take_off` and :func:`build_landing` of a path leaving or arriving on it, which is all
    they read of a path (its first or last chord and sample)."""
    for k in range(n):
        h = 2.0 * math.pi * k / n
        u = 50.0 * np.array([math.cos(h), math.sin(h), 0.0])
        if which == "take-off":
            _, check, figures = build_take_off(spec, np.stack([spec.start, np.asarray(spec.start) + u]))
        else:
            _, check, figures = build_landing(spec, np.stack([np.asarray(spec.end) - u, spec.end]))
        yield h, check, figures


def passing_headings(spec, which: str, n: int = 72) -> list[float]:
    """The headings (rad, counter-clockwise from +x) on which ``spec``'s take-off or landing passes its check
    (:func:`_on_headings`)."""
    return [h for h, check, _ in _on_headings(spec, which, n) if check.ok]


def ends_flight_s(spec, stops, n: int = 72) -> float:
    """The longest a sortie of ``spec`` flies outside its path (s, at the airspeed): the take-off's climb out of
    home (``launch="ground"``) and the landing's glide and float at any of ``stops`` (``finish="land"``; a cover's
    sorties land at home, its last at the end point), each on the heading of ``n`` where it is longest among those
    it passes on (0 where none does), an estimate made before the sorties' headings are known: a sortie's own
    heading lies between these, and :func:`~.replan.cover_mission` splits again with the ends its files measured
    where one fails its endurance check.  What that check adds to the sortie's path (:mod:`agrifly.flightplan.build`)."""
    fp, runs = spec.flight_plan, []
    if fp.launch == "ground":
        runs.append(max((f["run_m"] for _, check, f in _on_headings(spec, "take-off", n) if check.ok), default=0.0))
    if fp.finish == "land":
        runs.append(max((f["run_m"] + f["strip_m"] for p in stops for _, check, f in
                         _on_headings(replace(spec, end=tuple(p)), "landing", n) if check.ok), default=0.0))
    return sum(runs) / spec.air_aircraft.airspeed_mps


def _wind_note(tail: float) -> str:
    """`` over the ground, with 3.0 m/s from behind`` where a tailwind made the line shallower ("" where none)."""
    return f" over the ground, with {tail:.1f} m/s from behind" if tail > 0.05 else ""


def build_take_off(spec, path) -> tuple[list, Check, dict]:
    """``NAV_TAKEOFF`` from the launch point behind the path's start: the straight climb on the
    path's first heading at the take-off pitch (:func:`take_off_pitch_deg`) that ends at the
    path's first sample, so that the whole path is flown as planned; under a tailwind the line is the
    shallower one that climb makes over the ground (:func:`over_ground_rad`)."""
    ac = spec.air_aircraft  # its lines start from the limits to the air
    u = path_heading(path, first=True)
    pitch = take_off_pitch_deg(ac)  # NAV_TAKEOFF's: the climb to the air
    tail = tailwind_mps(spec.weather.wind, u)
    figures, problems = _to_ground(spec, path[0], -u, take_off_slope_rad(ac, tail), "take-off")
    figures.update(heading_deg=bearing_deg(u), tailwind_mps=tail)
    start = path[0]
    if problems:  # the file still holds the take-off when its launch point is known: it is what was asked for
        items = [] if "ground" not in figures else [
            Item(it.NAV_TAKEOFF, (pitch, 0.0, 0.0, yaw_param(spec.flight_plan)),
                 (figures["ground"][0], figures["ground"][1], float(start[2])), "take-off")]
        return items, Check("take-off", False, "take-off: " + "; ".join(problems),
                            {k: v for k, v in figures.items() if k != "ground"}), figures
    launch = figures["ground"]
    line = (f"take-off: launch at ({launch[0]:.0f}, {launch[1]:.0f}) heading {figures['heading_deg']:03.0f} deg, a "
            f"{figures['run_m']:.0f} m climb at {figures['slope_deg']:.1f} deg{_wind_note(tail)} to the path's start "
            f"{figures['height_m']:.1f} m up, at least {figures['least_clearance_m']:.1f} m clear once clear of the margin")
    items = [Item(it.NAV_TAKEOFF, (pitch, 0.0, 0.0, yaw_param(spec.flight_plan)),
                  (launch[0], launch[1], float(start[2])), "take-off")]
    return items, Check("take-off", True, line, {k: v for k, v in figures.items() if k != "ground"}), figures


def build_landing(spec, path) -> tuple[list, Check, dict]:
    """``DO_LAND_START`` and ``NAV_LAND`` straight ahead of the path's last sample, the glide at
    the dive limit less :data:`SLOPE_MARGIN_DEG` (on PX4 at most its ``FW_LND_ANG``, whose
    feasibility check refuses a steeper approach); under a tailwind the shallower glide that makes over
    the ground at the approach airspeed (:func:`over_ground_rad`), and a float strip as much longer as
    the tailwind carries it in :data:`FLOAT_S` (:func:`float_strip_m`)."""
    ac = spec.air_aircraft  # its lines start from the limits to the air
    u = path_heading(path, first=False)
    tail = tailwind_mps(spec.weather.wind, u)
    figures, problems = _to_ground(spec, path[-1], u, landing_slope_rad(ac, spec.flight_plan.autopilot, tail), "landing")
    figures.update(heading_deg=bearing_deg(u), tailwind_mps=tail)
    if "ground" not in figures:
        return [], Check("landing", False, "landing: " + "; ".join(problems),
                         {"slope_deg": figures["slope_deg"]}), figures
    touch = figures["ground"]
    strip = float_strip_m(ac.airspeed_mps, tail)
    s = np.arange(0.0, strip + CHECK_STEP_M, CHECK_STEP_M)
    xy = np.asarray(touch[:2])[None, :] + s[:, None] * u[None, :]
    ground, known = height_beyond(spec.site.terrain, xy[:, 0], xy[:, 1])
    rise = float(np.max(ground - touch[2]))
    fall_limit = strip_fall_limit(ac, tail)
    under = touch[2] - STRIP_DIP_M - fall_limit * s - ground  # below the steepest fall the float follows
    figures.update(strip_m=strip, strip_rise_m=rise, strip_fall_limit_pct=100.0 * fall_limit)
    if not known.all():
        problems.append(f"the {strip:.0f} m the aircraft may float past the land point leave the terrain read")
    elif rise > FLARE_HEIGHT_M:
        problems.append(f"the ground rises {rise:.1f} m within the {strip:.0f} m the aircraft may float past the land "
                        f"point (more than the {FLARE_HEIGHT_M:g} m flare height)")
    elif float(under.max()) > 1e-6:
        j = int(np.argmax(under))
        problems.append(f"the ground falls {touch[2] - ground[j]:.1f} m within {s[j]:.0f} m past the land point, "
                        f"more than {STRIP_DIP_M:g} m and the {100.0 * fall_limit:.3g} % fall over which the aircraft "
                        f"touches down within the {strip:.0f} m strip (its float would follow the ground on past it)")
    hz = spec.safety.hazards
    if hz.zones and float(np.max(hz.zone_depth(xy[:, 0], xy[:, 1]))) > 0:
        problems.append(f"the {strip:.0f} m the aircraft may float past the land point reach a no-fly zone's margin")
    items = [Item(it.DO_LAND_START, (0.0, 0.0, 0.0, 0.0), None, "landing sequence"),
             Item(it.NAV_LAND, (0.0, 0.0, 0.0, yaw_param(spec.flight_plan)), touch, "landing")]
    if problems:  # the file still holds the landing asked for; the check says why it fails
        return items, Check("landing", False, "landing: " + "; ".join(problems),
                            {k: v for k, v in figures.items() if k != "ground"}), figures
    line = (f"landing: a {figures['run_m']:.0f} m glide at {figures['slope_deg']:.1f} deg{_wind_note(tail)} heading "
            f"{figures['heading_deg']:03.0f} deg, touching down at ({touch[0]:.0f}, {touch[1]:.0f}), keeping "
            f"{figures['least_clearance_m']:.1f} m clear until its final descent into the margin; a {strip:.0f} m strip "
            f"beyond it to float and touch down on (rising {max(rise, 0.0):.1f} m)")
    return items, Check("landing", True, line, {k: v for k, v in figures.items() if k != "ground"}), figures
