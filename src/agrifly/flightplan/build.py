"""A planned path as the mission an autopilot flies: take-off, speed, waypoints, pump, return; checked.

:func:`build_flight_plan` turns a plan's or a cover mission's sampled path into one mission
per sortie (:class:`Sortie`), each a list of :class:`~agrifly.flightplan.items.Item`:

1. **Take-off** (``launch="ground"``): ``NAV_TAKEOFF`` from the launch point behind the path's
   start: the straight climb on the path's first heading, at the climb limit less half a
   degree, that ends at the path's first sample, so that the whole path is flown as planned.
   The launch point is where that line, followed backwards, meets the ground; it is home.
   Checked: it meets the ground on the terrain read, outside no-fly zones, and keeps the
   whole margin once it is the margin's height above the launch point.  ``launch="air"``:
   the mission begins at the path's first sample; home is the ground under it.
2. ``DO_CHANGE_SPEED`` to the planned airspeed.
3. **Waypoints** thinned from the path (:mod:`.waypoints`), each with a small acceptance
   radius, so that ArduPlane switches legs at each waypoint's finish line and flies every
   leg to its end; between waypoints ArduPlane's altitude slope is linear in the distance
   flown (``ALT_SLOPE_MIN`` 1 m in ``mission.param``).  The pump is switched after the
   waypoints where the sprayer changes (``DO_SET_SERVO``/``DO_SET_RELAY`` on ArduPilot,
   ``DO_SET_ACTUATOR`` on PX4).
4. **Return** (``finish``):
   ``land``: ``DO_LAND_START`` and ``NAV_LAND`` straight ahead of the last sample on its
   heading, the glide at the dive limit less half a degree down to the ground; checked like
   the take-off.
   ``rtl``: ``NAV_RETURN_TO_LAUNCH``, with ``RTL_ALTITUDE`` (above home) the least that keeps
   the margin on the way home (the turn from the path's end towards home, then the straight
   line; climbing at the climb limit, or descending on a slope) and on the loiter circle there.
   ``none``: the mission ends at its last waypoint; ArduPlane then returns to launch, checked
   as ``rtl``.  Every mission's ``mission.param`` carries the checked ``RTL_ALTITUDE``: a
   failsafe return flies home at it (checked from the path's end, not from everywhere).

Lines that leave the planning area read the terrain beyond it where it is known
(:func:`~agrifly.terrain.base.height_beyond`: a preset map's closed form, not a DEM's edge).
A tank mission (several sorties) gets one mission per sortie, each with its own take-off
and return: the aircraft lands to refill between them.  :attr:`FlightPlan.ok` is whether
every check passed; :meth:`FlightPlan.problems` says what did not, one line each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..flight.margin import first_clear
from ..flight.vertical import margin_floor
from ..terrain.base import height_beyond, height_clamped
from . import items as it
from .items import NAN, Item
from .params import ARDUPLANE, ardupilot_params, roll_limit_deg
from .waypoints import max_deviation, sprayer_waypoints

#: Sample step (m) of the take-off and landing lines checked against the terrain.
CHECK_STEP_M = 2.0
#: Farthest a landing may touch down beyond the last waypoint (m).
MAX_LANDING_RUN_M = 5000.0
#: ArduPlane's default loiter radius (WP_LOITER_RAD), the circle an RTL ends on (m).
RTL_LOITER_RADIUS_M = ARDUPLANE["WP_LOITER_RAD"][0]
#: Degrees kept below the climb and dive limits by the take-off and the landing glide.
SLOPE_MARGIN_DEG = 0.5
#: ArduPlane's flare height (LAND_FLARE_ALT, m) and the float after it (s at the approach
#: airspeed, ``0.9`` of the cruise: halfway from AIRSPEED_MIN, 0.8 of it, as TECS_LAND_ARSPD -1):
#: the aircraft touches down up to that far beyond the land point (agrifly's JSBSim flights
#: float 4-8 s).
FLARE_HEIGHT_M = ARDUPLANE["LAND_FLARE_ALT"][0]
FLOAT_S = 8.0


def float_strip_m(cruise_mps: float) -> float:
    """The strip (m) beyond the land point a landing may touch down in: :data:`FLOAT_S` at the
    approach airspeed, 0.9 of the cruise ``cruise_mps``.  The plan checks it and the simulated
    flight is judged by it."""
    return FLOAT_S * 0.9 * cruise_mps

#: PX4's default landing slope limit (FW_LND_ANG, deg): its FeasibilityChecker refuses a landing
#: approach steeper than this plus 0.1 deg.
PX4_LAND_ANGLE_DEG = 5.0
#: How much farther than over flat ground a take-off or landing line may reach before it meets the
#: ground, for the terrain read around the path's ends (:func:`ground_reach_m`): ground falling away
#: behind the start or ahead of the end lengthens the line.
REACH_FACTOR = 1.5


def take_off_slope_rad(aircraft) -> float:
    """The take-off climb: the climb limit less :data:`SLOPE_MARGIN_DEG` (at least 0.5 deg)."""
    return math.radians(max(aircraft.max_climb_deg - SLOPE_MARGIN_DEG, 0.5))


def landing_slope_rad(aircraft, autopilot: str) -> float:
    """The landing glide: the dive limit less :data:`SLOPE_MARGIN_DEG`, on PX4 at most its ``FW_LND_ANG``."""
    deg = aircraft.max_dive_deg - SLOPE_MARGIN_DEG
    if autopilot == "px4":
        deg = min(deg, PX4_LAND_ANGLE_DEG)
    return math.radians(max(deg, 0.5))


def ground_reach_m(aircraft, settings, start_agl_m: float, end_agl_m: float) -> float:
    """How far (m) from the path's ends the mission's take-off and landing may reach: over flat
    ground, the start's height above it over the take-off slope and the end's over the landing
    glide plus the float strip, times :data:`REACH_FACTOR` (0 for an airborne start and no landing).
    The terrain read must hold that much around the ends for the files' checks to see the ground."""
    runs = [0.0]
    if settings.launch == "ground":
        runs.append(max(start_agl_m, 0.0) / math.tan(take_off_slope_rad(aircraft)))
    if settings.finish == "land":
        runs.append(max(end_agl_m, 0.0) / math.tan(landing_slope_rad(aircraft, settings.autopilot))
                    + float_strip_m(aircraft.airspeed_mps))
    return REACH_FACTOR * max(runs)


@dataclass(frozen=True)
class Check:
    """One check of a mission: its name, whether it passed, one line for people, its figures."""

    name: str
    ok: bool
    line: str
    figures: dict = field(default_factory=dict)


@dataclass
class Sortie:
    """One flight, home to home: its items and its checks."""

    items: list
    checks: list
    waypoint_samples: np.ndarray
    home: tuple  # (x, y, ground z): the launch point, or the ground under the path's start
    take_off: dict | None = None
    landing: dict | None = None

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)


@dataclass
class FlightPlan:
    """The missions of a plan or a cover mission, one per sortie, and the parameters they assume."""

    settings: object  # FlightPlanSettings
    sorties: list
    params: list  # [(name, value, why)] for mission.param (ArduPilot)
    airspeed_mps: float

    @property
    def ok(self) -> bool:
        return all(s.ok for s in self.sorties)

    def problems(self) -> list[str]:
        """One line per failed check (empty when every check passed)."""
        many = len(self.sorties) > 1
        return [("sortie %d: " % (k + 1) if many else "") + c.line
                for k, s in enumerate(self.sorties) for c in s.checks if not c.ok]

    def to_dict(self, geo=None) -> dict:
        """The ``flight_plan`` object of ``summary.json``."""
        def place(xyz):
            if xyz is None:
                return None
            out = {"x": float(xyz[0]), "y": float(xyz[1]), "z": float(xyz[2])}
            if geo is not None:
                lat, lon = geo.to_geo(xyz[0], xyz[1])
                out.update(lat=float(lat), lon=float(lon), alt_amsl=float(geo.amsl(xyz[2])))
            return out

        s = self.settings
        return {"autopilot": s.autopilot, "launch": s.launch, "finish": s.finish, "altitude_frame": s.altitude_frame,
                "pump": {"kind": s.pump[0], "number": s.pump[1], "pwm_on_off": list(s.pump_pwm)},
                "acceptance_radius_m": s.acceptance_m, "waypoint_tolerance_m": s.waypoint_tolerance_m,
                "ok": self.ok, "problems": self.problems(),
                "sorties": [{"home": place(x.home), "items": len(x.items),
                             "waypoints": int(np.count_nonzero(x.waypoint_samples >= 0)),
                             "checks": [{"name": c.name, "ok": c.ok, "line": c.line, **c.figures} for c in x.checks],
                             "take_off": x.take_off and {**x.take_off, "ground": place(x.take_off.get("ground"))},
                             "landing": x.landing and {**x.landing, "ground": place(x.landing.get("ground"))}}
                            for x in self.sorties],
                "parameters": {name: value for name, value, _ in self.params}}


def _yaw(settings) -> float:
    """Param 4 (yaw) of located items: a fixed wing ignores it; PX4's "unchanged" is NaN, and
    ArduPilot's ground stations write 0, which every reader of a ``.waypoints`` line accepts."""
    return NAN if settings.autopilot == "px4" else 0.0


def _heading(path: np.ndarray, first: bool) -> np.ndarray:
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


def _least_clearance_once_clear(clearance: np.ndarray, margin_m: float) -> float:
    """The least of ``clearance`` (from the ground end of a take-off or landing line) once it has
    first reached the margin: a climb may not come back within the margin after leaving it, a
    glide may not dip into it before its final descent (``inf`` when it never reaches the margin)."""
    k = first_clear(clearance, margin_m)
    return math.inf if k is None else float(np.min(clearance[k:]))


def _to_ground(spec, p, u, gamma: float, what: str):
    """The straight line from ``p`` (x, y, z) along ``u`` descending at ``gamma`` to the ground, checked.

    A take-off is this line from the path's first sample backwards (flown the other way, as a
    climb), a landing the line from the last sample ahead.  Returns ``(figures, problems)``:
    ``run_m`` (horizontal length), ``ground`` (x, y, z where it meets the terrain),
    ``least_clearance_m`` over the part more than the margin above that ground, and why it
    fails, if it does: it leaves the known terrain, it does not reach the ground within
    :data:`MAX_LANDING_RUN_M`, it comes within the margin, it meets a no-fly zone's margin.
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
    on = s[:k + 1] <= run
    xs, ys = xy[:k + 1][on, 0], xy[:k + 1][on, 1]
    floor = margin_floor(xs, ys, ground[:k + 1][on], margin, hz)
    least = _least_clearance_once_clear((z[:k + 1][on] - floor + margin)[::-1], margin)
    figures.update(run_m=run, ground=end, least_clearance_m=least, height_m=float(p[2]) - end[2])
    problems = []
    if least < margin - 1e-6:
        problems.append(f"the {what} at {math.degrees(gamma):.1f} deg comes back within {least:.1f} m of the ground "
                        f"or an obstacle after clearing the margin ({margin:g} m)")
    if hz.zones and float(hz.zone_depth(np.array([end[0]]), np.array([end[1]]))[0]) > 0:
        problems.append(f"the {what} point lies inside a no-fly zone's margin")
    return figures, problems


def _take_off(spec, path) -> tuple[list, Check, dict]:
    """``NAV_TAKEOFF`` from the launch point behind the path's start: the straight climb on the
    path's first heading at the climb limit less :data:`SLOPE_MARGIN_DEG` that ends at the
    path's first sample, so that the whole path is flown as planned."""
    ac = spec.flight_aircraft
    gamma = take_off_slope_rad(ac)
    u = _heading(path, first=True)
    figures, problems = _to_ground(spec, path[0], -u, gamma, "take-off")
    figures["heading_deg"] = bearing_deg(u)
    start = path[0]
    if problems:  # the file still holds the take-off when its launch point is known: it is what was asked for
        items = [] if "ground" not in figures else [
            Item(it.NAV_TAKEOFF, (figures["slope_deg"], 0.0, 0.0, _yaw(spec.flight_plan)),
                 (figures["ground"][0], figures["ground"][1], float(start[2])), "take-off")]
        return items, Check("take-off", False, "take-off: " + "; ".join(problems),
                            {k: v for k, v in figures.items() if k != "ground"}), figures
    launch = figures["ground"]
    line = (f"take-off: launch at ({launch[0]:.0f}, {launch[1]:.0f}) heading {figures['heading_deg']:03.0f} deg, a "
            f"{figures['run_m']:.0f} m climb at {figures['slope_deg']:.1f} deg to the path's start "
            f"{figures['height_m']:.1f} m up, at least {figures['least_clearance_m']:.1f} m clear once clear of the margin")
    items = [Item(it.NAV_TAKEOFF, (figures["slope_deg"], 0.0, 0.0, _yaw(spec.flight_plan)),
                  (launch[0], launch[1], float(start[2])), "take-off")]
    return items, Check("take-off", True, line, {k: v for k, v in figures.items() if k != "ground"}), figures


def _landing(spec, path) -> tuple[list, Check, dict]:
    """``DO_LAND_START`` and ``NAV_LAND`` straight ahead of the path's last sample, the glide at
    the dive limit less :data:`SLOPE_MARGIN_DEG` (on PX4 at most its ``FW_LND_ANG``, whose
    feasibility check refuses a steeper approach)."""
    ac = spec.flight_aircraft
    gamma = landing_slope_rad(ac, spec.flight_plan.autopilot)
    u = _heading(path, first=False)
    figures, problems = _to_ground(spec, path[-1], u, gamma, "landing")
    figures["heading_deg"] = bearing_deg(u)
    if "ground" not in figures:
        return [], Check("landing", False, "landing: " + "; ".join(problems),
                         {"slope_deg": figures["slope_deg"]}), figures
    touch = figures["ground"]
    strip = float_strip_m(ac.airspeed_mps)
    s = np.arange(0.0, strip + CHECK_STEP_M, CHECK_STEP_M)
    xy = np.asarray(touch[:2])[None, :] + s[:, None] * u[None, :]
    ground, known = height_beyond(spec.site.terrain, xy[:, 0], xy[:, 1])
    rise = float(np.max(ground - touch[2]))
    figures.update(strip_m=strip, strip_rise_m=rise)
    if not known.all():
        problems.append(f"the {strip:.0f} m the aircraft may float past the land point leave the terrain read")
    elif rise > FLARE_HEIGHT_M:
        problems.append(f"the ground rises {rise:.1f} m within the {strip:.0f} m the aircraft may float past the land "
                        f"point (more than the {FLARE_HEIGHT_M:g} m flare height)")
    hz = spec.safety.hazards
    if hz.zones and float(np.max(hz.zone_depth(xy[:, 0], xy[:, 1]))) > 0:
        problems.append(f"the {strip:.0f} m the aircraft may float past the land point reach a no-fly zone's margin")
    items = [Item(it.DO_LAND_START, (0.0, 0.0, 0.0, 0.0), None, "landing sequence"),
             Item(it.NAV_LAND, (0.0, 0.0, 0.0, _yaw(spec.flight_plan)), touch, "landing")]
    if problems:  # the file still holds the landing asked for; the check says why it fails
        return items, Check("landing", False, "landing: " + "; ".join(problems),
                            {k: v for k, v in figures.items() if k != "ground"}), figures
    line = (f"landing: a {figures['run_m']:.0f} m glide at {figures['slope_deg']:.1f} deg heading "
            f"{figures['heading_deg']:03.0f} deg, touching down at ({touch[0]:.0f}, {touch[1]:.0f}), keeping "
            f"{figures['least_clearance_m']:.1f} m clear until its final descent into the margin; a {strip:.0f} m strip "
            f"beyond it to float and touch down on (rising {max(rise, 0.0):.1f} m)")
    return items, Check("landing", True, line, {k: v for k, v in figures.items() if k != "ground"}), figures


def rtl_radius(aircraft) -> float:
    """The RTL loiter circle's radius (m): ArduPlane's default 60 m, or a quarter more than the
    aircraft's least turn radius rounded up to 5 m, whichever is larger."""
    return max(RTL_LOITER_RADIUS_M, 5.0 * math.ceil(1.25 * aircraft.r_min_m / 5.0))


def turn_home(end, heading, home, radius: float, side: float) -> tuple[np.ndarray, np.ndarray]:
    """The way home from ``end`` flying ``heading``: a turn of ``radius`` to ``side`` (1 left, -1
    right) until the aircraft points at ``home``, then straight to it.

    Returns the horizontal samples ``(K, 2)``, :data:`CHECK_STEP_M` apart, and their distance
    flown from ``end`` ``(K,)``.  When home lies inside the turning circle the turn goes on until
    it points home from the circle's far side (a full circle at most).
    """
    end, home = np.asarray(end, float)[:2], np.asarray(home, float)[:2]
    u = np.asarray(heading, float)[:2] / max(float(np.hypot(*heading[:2])), 1e-12)
    n = side * np.array([-u[1], u[0]])  # towards the turn's centre
    centre = end + radius * n
    a0 = math.atan2(end[1] - centre[1], end[0] - centre[0])
    step = CHECK_STEP_M / radius
    turned = 0.0
    pts = [end]
    while turned < 2 * math.pi:
        p = pts[-1]
        tangent = side * np.array([-(p[1] - centre[1]), p[0] - centre[0]]) / radius  # direction of flight
        to_home = home - p
        if float(np.hypot(*to_home)) > 1e-9 and float(tangent @ to_home) >= 0 and \
                abs(float(tangent[0] * to_home[1] - tangent[1] * to_home[0])) <= radius * step * 1.01 + 1e-9:
            break  # pointing at home (within one step)
        turned += step
        a = a0 + side * turned
        pts.append(centre + radius * np.array([math.cos(a), math.sin(a)]))
    p = pts[-1]
    d = float(np.hypot(*(home - p)))
    s_line = np.linspace(0.0, d, max(2, int(math.ceil(d / CHECK_STEP_M)) + 1))[1:]
    line = p[None, :] + (s_line / max(d, 1e-9))[:, None] * (home - p)[None, :]
    arc = np.array(pts)
    s_arc = np.arange(len(arc)) * radius * step
    return np.vstack([arc, line]), np.concatenate([s_arc, s_arc[-1] + s_line])


def _rtl(spec, path, home) -> tuple[list, Check, float]:
    """The return to launch, and the RTL altitude (m above home, a multiple of 5 m) that keeps the margin.

    ArduPlane turns from the path's end towards home (:func:`turn_home`), flies straight to it and
    circles it at ``RTL_RADIUS``: below the RTL altitude it climbs at once (here at the climb limit
    less :data:`SLOPE_MARGIN_DEG`), above it it descends on a straight slope to home.  The turn is
    checked at the two radii the autopilot may fly it at, the aircraft's turn radius at the mission's
    ``ROLL_LIMIT_DEG`` and its planning R_min, each to the side L1 turns (the side home is on; both
    when home is nearly behind).  The least altitude whose way home and circle keep the margin is
    chosen; the check fails when none up to the ceiling does, or the way leaves the terrain read.
    """
    terrain, hz, margin, ac = spec.site.terrain, spec.safety.hazards, spec.clearance_m, spec.flight_aircraft
    home = np.asarray(home, float)
    last = path[-1]
    heading = _heading(path, first=False)
    to_home = home[:2] - last[:2]
    cross = float(heading[0] * to_home[1] - heading[1] * to_home[0])
    behind = float(heading[:2] @ to_home) < -math.cos(math.radians(30.0)) * float(np.hypot(*to_home))
    sides = (1.0, -1.0) if behind or abs(cross) < 1e-9 else ((1.0,) if cross > 0 else (-1.0,))
    tight = ac.airspeed_mps ** 2 / (9.80665 * math.tan(math.radians(roll_limit_deg(ac))))
    ways = [turn_home(last, heading, home, r, side) for r in (tight, ac.r_min_m) for side in sides]
    way = np.vstack([w for w, _ in ways])
    s = np.concatenate([d for _, d in ways])
    d = float(np.hypot(*(home[:2] - last[:2])))
    a = np.linspace(0.0, 2 * math.pi, 181)
    radius = rtl_radius(ac)
    circle = home[None, :2] + radius * np.column_stack([np.cos(a), np.sin(a)])
    ground_way, known_way = height_beyond(terrain, way[:, 0], way[:, 1])
    ground_c, known_c = height_beyond(terrain, circle[:, 0], circle[:, 1])
    # each way on its own: the hazards are required along a polyline, and the ways are separate ones
    grounds = np.split(ground_way, np.cumsum([len(w) for w, _ in ways])[:-1])
    need_way = np.concatenate([margin_floor(w[:, 0], w[:, 1], g, margin, hz) for (w, _), g in zip(ways, grounds)])
    need_c = margin_floor(circle[:, 0], circle[:, 1], ground_c, margin, hz)
    climb = math.tan(take_off_slope_rad(ac))
    top = home[2] + ac.max_agl_m
    alt = max(5.0 * math.ceil((float(need_c.max()) - home[2]) / 5.0), 5.0)
    figures = {"rtl_radius_m": radius, "distance_m": d, "turn_radii_m": [tight, ac.r_min_m]}
    # a descent follows the slope of the straight leg from where the RTL began (ArduPlane's proportion)
    proportion = np.clip(((way - last[:2]) @ (home[:2] - last[:2])) / max(d * d, 1e-9), 0.0, 1.0)
    ok = False
    while home[2] + alt <= top + 1e-9:
        target = home[2] + alt
        rise = target - float(last[2])
        z = float(last[2]) + (np.minimum(s * climb, rise) if rise > 0 else rise * proportion)
        short = need_way - z
        if float(short.max()) <= 1e-6:
            ok = True
            break
        k = int(np.argmax(short))
        if rise > 0 and s[k] * climb < rise and z[k] < target:  # still climbing where it falls short: higher cannot help
            break
        alt += 5.0
    figures["rtl_altitude_m"] = alt
    if not (known_way.all() and known_c.all()):
        line, ok = "return to launch: the way home or the loiter circle leaves the terrain read", False
    elif ok:
        line = (f"return to launch at {alt:g} m above home, keeping the margin on the way ({d:.0f} m) and on the "
                f"{radius:g} m loiter circle")
    elif home[2] + alt > top + 1e-9:
        line = f"return to launch: the way home needs more than the ceiling, {ac.max_agl_m:g} m above home"
    else:
        line = (f"return to launch: the turn and climb towards home at the climb limit come within the margin "
                f"{s[k]:.0f} m from the path's end (at {way[k, 0]:.0f}, {way[k, 1]:.0f})")
    return [Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return to launch")], \
        Check("return", ok, line, figures), alt


def pump_item(settings, on: bool) -> Item:
    """The firmware's pump command, on or off: ``DO_SET_SERVO`` (output, PWM), ``DO_SET_RELAY``
    (ArduPilot's 0-based relay instance, 1/0) or ``DO_SET_ACTUATOR`` (actuator set ``k`` of 1-4 to
    +1/-1, sets 1-4 else NaN, "unchanged"; sets 5 and 6 travel as MISSION_ITEM_INT's x and y, scaled
    integers that cannot be NaN, so they are 0: leave them unassigned; index 0)."""
    kind, number = settings.pump
    what = "pump on" if on else "pump off"
    if kind == "servo":
        return Item(it.DO_SET_SERVO, (float(number), float(settings.pump_pwm[0 if on else 1]), 0.0, 0.0), None, what)
    if kind == "relay":
        return Item(it.DO_SET_RELAY, (float(number - 1), 1.0 if on else 0.0, 0.0, 0.0), None, what)
    values = [NAN] * 4
    values[number - 1] = 1.0 if on else -1.0
    return Item(it.DO_SET_ACTUATOR, tuple(values), None, what, tail=(0.0, 0.0, 0.0))


def _sortie(spec, path, spray, tol: float) -> tuple[Sortie, float | None]:
    settings, ac = spec.flight_plan, spec.flight_aircraft
    kept, cmd = sprayer_waypoints(path, spray, tol)
    checks, out, take_off, landing, rtl_alt = [], [], None, None, None
    terrain = spec.site.terrain
    home = (float(path[0, 0]), float(path[0, 1]), float(height_beyond(terrain, path[0, 0], path[0, 1])[0]))
    if settings.launch == "ground":
        items, check, take_off = _take_off(spec, path)
        out += items
        checks.append(check)
        if "ground" in take_off:
            home = take_off["ground"]
    out.append(Item(it.DO_CHANGE_SPEED, (0.0, float(ac.airspeed_mps), -1.0, 0.0), None, "airspeed"))
    samples = []
    pumping = False
    for n, i in enumerate(kept):
        i = int(i)
        out.append(Item(it.NAV_WAYPOINT, (0.0, float(settings.acceptance_m), 0.0, _yaw(settings)),
                        tuple(float(v) for v in path[i]), "waypoint", sample=i))
        samples.append(i)
        if cmd[n] in (0, 1) and bool(cmd[n]) != pumping:
            out.append(pump_item(settings, bool(cmd[n])))
            pumping = bool(cmd[n])
    if pumping:
        out.append(pump_item(settings, False))
    # every mission gets a checked RTL_ALTITUDE: a failsafe, or the end of a mission without a landing, is an RTL
    rtl_items, rtl_check, rtl_alt = _rtl(spec, path, home)
    if settings.finish == "land":
        items, check, landing = _landing(spec, path)
        out += items
        checks.append(check)
    elif settings.finish == "rtl":
        out += rtl_items
        checks.append(rtl_check)
    else:  # ArduPlane switches to RTL when the mission ends: the same return, without the item
        checks.append(replace(rtl_check, line="end of the mission, then ArduPlane's " + rtl_check.line))
    if settings.finish == "land" and not rtl_check.ok:
        rtl_alt = None  # no altitude keeps the margin home from the end: mission.param says so
    wp = np.array([item.sample for item in out], dtype=int)
    deviation = max_deviation(path, kept)
    checks.append(Check("waypoints", deviation <= tol + 1e-6,
                        f"waypoints: {len(samples)} within {deviation:.2f} m of the path (tolerance {tol:g} m)",
                        {"count": len(samples), "max_deviation_m": deviation}))
    return Sortie(out, checks, wp, home, take_off, landing), rtl_alt


def band_spray(spec, path: np.ndarray) -> np.ndarray:
    """The sprayer of a plan (which has none of its own): on along each segment whose two samples
    lie in the aircraft's spraying band, as ``mission.html`` shows it; shape (M,)."""
    ac = spec.aircraft
    agl = path[:, 2] - height_clamped(spec.site.terrain, path[:, 0], path[:, 1])
    spray = ac.in_spray_band(agl)
    return spray & np.concatenate([spray[1:], [False]])


def build_flight_plan(spec, path: np.ndarray, spray: np.ndarray | None = None,
                      sortie: np.ndarray | None = None) -> FlightPlan:
    """The missions of a planned path (module docstring).

    Parameters
    ----------
    spec : MissionSpec
        Its ``flight_plan`` settings, aircraft, margin and hazards.
    path : ndarray, shape (M, 3)
        The planned samples (local metres).
    spray : ndarray of bool, shape (M,), optional
        The sprayer's state on the segment from each sample (default: on wherever the height
        above ground lies in the spraying band, as ``mission.html`` shows a plan).
    sortie : ndarray of int, shape (M,), optional
        The sortie of each sample (a tank mission); default one sortie.
    """
    path = np.asarray(path, dtype=float)
    ac = spec.flight_aircraft
    if spray is None:
        spray = band_spray(spec, path)
    sortie = np.zeros(len(path), int) if sortie is None else np.asarray(sortie)
    cuts = np.flatnonzero(np.diff(sortie)) + 1
    sorties, rtl_alts = [], []
    tol = spec.flight_plan.waypoint_tolerance_m
    for part, sp in zip(np.split(path, cuts), np.split(np.asarray(spray, bool), cuts)):
        if len(part) >= 2:
            s, alt = _sortie(spec, part, sp, tol)
            sorties.append(s)
            rtl_alts.append(alt)
    plan = FlightPlan(spec.flight_plan, sorties, [], float(ac.airspeed_mps))
    if spec.flight_plan.autopilot == "ardupilot":
        plan.params = ardupilot_params(spec, plan, max((a for a in rtl_alts if a is not None), default=None),
                                       rtl_radius(ac))
    return plan
