"""ArduPlane's AUTO mode, as much of it as a sprayer mission uses: the guide that flies a mission file.

:class:`MissionGuide` reads a mission's items in order, as ``AP_Mission`` does, and gives
the :class:`~agrifly.simulation.autopilot.Autopilot` its bank, height and airspeed demands
each control step.  What it reproduces, with the source it follows (ArduPilot master;
``docs/autopilots.md`` lists the files):

* **Sequencing** (``AP_Mission``): the DO items after a NAV item run when that NAV item
  completes, all before the next NAV item starts; DO items before the first NAV item run at
  the start.
* **Take-off** (``Plane::do_takeoff``, ``verify_takeoff``, ``takeoff.cpp``): full throttle, the
  item's param1 as the least pitch, in whole degrees (4 deg when 0), the launch course held
  (``update_heading_hold``), bank held within ``LEVEL_ROLL_LIMIT`` (5 deg) below
  ``TKOFF_LVL_ALT`` (10 m) and opened up to the roll limit at 30 m; complete when the height
  above home exceeds the item's; the next leg then starts where the aircraft is.  The launch
  itself (a catapult's or a ground run's) is not simulated: the flight starts at the take-off
  point, :data:`LAUNCH_HEIGHT_M` above the ground, at the cruise airspeed.
* **Waypoints** (``Plane::verify_nav_wp``): the leg from the previous waypoint to the next
  one, flown by the L1 law's ``update_waypoint``; reached within the item's acceptance radius
  (param2) or, when param2 is 0, ArduPlane's turn distance ``min(WP_RADIUS, L1) |turn| / 90``;
  passed at the finish line through the waypoint square to the leg.
* **Altitude** (``altitude.cpp``, ``Mode::update_target_altitude``): on each new leg a slope
  from the previous waypoint's altitude to the next one's, linear in the along-track
  proportion, when the change is at least ``ALT_SLOPE_MIN`` and the aircraft is descending
  or more than 20 m above home; otherwise the next altitude at once.  A climbing slope is
  rebuilt from the aircraft's altitude to the next waypoint's, on the same lateral leg, when it
  is more than ``ALT_SLOPE_MAXHGT`` above it (``set_target_altitude_proportion``).  Terrain-frame
  waypoints interpolate the height above the terrain instead.
* ``DO_CHANGE_SPEED`` (airspeed within ``AIRSPEED_MIN``..``AIRSPEED_MAX``, or -2 for the
  default); ``DO_SET_SERVO``/``DO_SET_RELAY`` on the pump's output switch the sprayer.
* **Loiters** (``update_loiter``): ``NAV_LOITER_TURNS`` and ``NAV_LOITER_TO_ALT`` around their
  point (radius param3/param2, else ``WP_LOITER_RAD``), exit when done and heading within
  10 deg of the next waypoint.
* **Landing** (``AP_Landing_Slope``): ``NAV_LAND``'s approach from the previous waypoint, the
  height on the straight slope to the land point, the aim 200 m beyond it; the flare below
  ``LAND_FLARE_ALT`` at idle, sinking at ``TECS_LAND_SINK``; the flight ends on the ground.
* **RTL** (``NAV_RETURN_TO_LAUNCH`` or the end of the mission, ``mode_rtl.cpp``, ``Plane::do_RTL``):
  home at ``RTL_ALTITUDE`` above it, or the rally point ``AP_Rally::calc_best_rally_or_home_location``
  chooses (the nearest, horizontally, from where the RTL begins, at its own altitude above home;
  home instead when it lies farther than ``RALLY_LIMIT_KM``, 0 no limit, or when ``RALLY_INCL_HOME``
  is 1 and home is nearer); a slope only when descending; then one circle of ``RTL_RADIUS``
  (``WP_LOITER_RAD`` when 0), and the flight ends; ``RTL_AUTOLAND`` 1 or 2 with a
  ``DO_LAND_START`` jumps to the landing sequence instead.

Not modelled: pass-by distances (param3 of a waypoint), ``WP_MAX_RADIUS``, ``DO_JUMP`` and the
commands :data:`FLOWN` does not list (a mission holding one is refused).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import AgriflyInputError
from ..flight.aircraft import G
from ..flightplan import items as it
from ..flightplan.params import rtl_loiter_radius
from . import l1
from .ardupilot import FLOWN, NAV, PlaneParameters, output_of, pump_after
from .autopilot import Demand

#: Height above the ground (m) the flight of a take-off starts at: a catapult's release.
LAUNCH_HEIGHT_M = 2.0
@dataclass
class Event:
    """Something the mission did: an item started or completed, the pump switched, ..."""

    time_s: float
    item: int  # 1-based sequence number in the mission (0: none)
    what: str
    x: float
    y: float
    z: float


@dataclass
class _Leg:
    """A straight leg from ``a`` to ``b`` (x, y, z) with its altitude rule."""

    a: tuple
    b: tuple
    offset: float = 0.0  # the climb (m) of the slope; 0: the next altitude at once
    terrain_b: float | None = None  # height above the terrain of a terrain-frame waypoint
    terrain_a: float | None = None


class MissionGuide:
    """ArduPlane's AUTO mode over a mission's items (module docstring).

    Parameters
    ----------
    items : list of Item
        The mission without home, located items in local metres (``z`` above the datum).
    home : (x, y, z)
        Home, ``z`` on the ground there.
    params : PlaneParameters
    gains : Gains
        The aircraft's autopilot (its L1 period and damping and roll limit are replaced by the
        parameters' when these are given).
    cruise_mps : float
        The airspeed when neither ``AIRSPEED_CRUISE`` nor a ``DO_CHANGE_SPEED`` sets one.
    ground : callable
        ``ground(x, y)`` -> terrain height (m, local datum), for terrain-frame items.
    pump : (kind, number, pwm_on, pwm_off)
        The pump's output: ``("servo", 9, 1900, 1100)`` or ``("relay", 1, 0, 0)``.
    airborne : bool
        The flight starts in the air before the first waypoint (a mission without take-off):
        it is scored from that waypoint on.  Otherwise from the start.
    rally : sequence of (x, y, z)
        The rally points loaded (``z`` above the datum), default none.
    """

    def __init__(self, items, home, params: PlaneParameters, gains, cruise_mps: float, ground, pump,
                 airborne: bool = False, rally=()):
        bad = [(k + 1, item.name) for k, item in enumerate(items) if item.command not in FLOWN]
        if bad and bad[0][1] == "DO_SPRAYER":
            raise AgriflyInputError(f"item {bad[0][0]}: DO_SPRAYER does nothing on ArduPlane, which has no sprayer "
                                    "library: switch the pump with DO_SET_SERVO or DO_SET_RELAY")
        if bad:
            raise AgriflyInputError(f"item {bad[0][0]}: {bad[0][1]} is not one agrifly's ArduPlane navigator flies "
                                    f"(it flies {', '.join(sorted(it.NAMES[c] for c in FLOWN))})")
        if not any(item.command in NAV for item in items):
            raise AgriflyInputError("the mission has no navigation item (waypoint, take-off, landing, loiter or RTL)")
        self.items, self.home, self.p, self.ground = list(items), tuple(float(v) for v in home), params, ground
        self.pump = tuple(pump)
        self.rally = [tuple(float(v) for v in r) for r in rally]
        self.rtl_to_rally = False
        self.pump_kind, self.pump_number, self.pwm_on, self.pwm_off = pump
        self.period = params["NAVL1_PERIOD"] if "NAVL1_PERIOD" in params.given else gains.l1_period_s
        self.damping = params["NAVL1_DAMPING"] if "NAVL1_DAMPING" in params.given else gains.l1_damping
        roll = params["ROLL_LIMIT_DEG"]
        self.roll_limit = math.radians(roll if roll is not None else gains.roll_limit_deg)
        self.k_l1 = 4.0 * self.damping ** 2
        cruise = params["AIRSPEED_CRUISE"]
        self.cruise = float(cruise if cruise is not None else cruise_mps)
        self.v_dem = self.cruise
        self.v_min = params["AIRSPEED_MIN"] if params["AIRSPEED_MIN"] is not None else 0.0
        self.v_max = params["AIRSPEED_MAX"] if params["AIRSPEED_MAX"] is not None else math.inf
        self.pumping = False
        self.events: list[Event] = []
        self.notes: list[str] = []
        self.index = -1  # the NAV item flown (0-based), -1 before the first
        self.mode = "auto"
        self.done = False
        self.outcome = ""
        self.integ_xtrack = 0.0
        self.leg: _Leg | None = None
        self.loiter = None  # (cx, cy, radius, direction) of a loiter being flown
        self.loiter_angle = 0.0
        self.loiter_last = None
        self.loiter_reached = False
        self.t = 0.0
        self.cross = 0.0
        self.z_dem = 0.0
        self.takeoff = None
        self.land = None
        self.touchdown = None
        self.land_heading = None
        self.flaring = False
        self.course_hold = None
        self._pos = (self.home[0], self.home[1], self.home[2])
        self.scored = not airborne
        self.s = 0.0  # ground distance flown since the scoring began (m)

    # ------------------------------------------------------------------ sequencing

    def start(self, x: float, y: float, z: float) -> None:
        """Begin the mission at ``(x, y, z)``: the DO items before the first NAV item, then that item."""
        self._pos = (x, y, z)
        self._advance()

    def _log(self, item: int, what: str) -> None:
        x, y, z = self._pos
        self.events.append(Event(round(self.t, 3), item, what, x, y, z))

    def _do(self, k: int) -> None:
        item = self.items[k]
        c, p = item.command, item.params
        if c == it.DO_CHANGE_SPEED:
            if int(p[0]) == 0 and (p[1] == -2.0 or self.v_min <= p[1] <= self.v_max):
                self.v_dem = self.cruise if p[1] == -2.0 else float(p[1])
                self._log(k + 1, f"airspeed {self.v_dem:g} m/s")
            else:
                self.notes.append(f"item {k + 1}: DO_CHANGE_SPEED type {p[0]:g} to {p[1]:g} m/s ignored, as ArduPlane "
                                  "ignores it (only an airspeed within AIRSPEED_MIN..AIRSPEED_MAX is obeyed)")
        elif c in (it.DO_SET_SERVO, it.DO_SET_RELAY):
            on = pump_after(item, self.pump, self.pumping)
            if on is None:
                kind, number = output_of(item)
                self.notes.append(f"item {k + 1}: {item.name} on {kind} {number}, not the pump's {self.pump_kind} "
                                  f"{self.pump_number}: no effect on the sprayer")
                return
            if on != self.pumping:
                self.pumping = on
                self._log(k + 1, "pump on" if on else "pump off")
        elif c == it.DO_LAND_START:
            self._log(k + 1, "landing sequence")

    def _advance(self) -> None:
        """The current NAV item is done: run the DO items after it, start the next NAV item."""
        if self.index >= 0:
            self.scored = True
        k = self.index + 1
        while k < len(self.items) and self.items[k].command not in NAV:
            self._do(k)
            k += 1
        if k >= len(self.items):
            self._rtl("mission complete")
            return
        self.index = k
        self._begin(k)

    def _begin(self, k: int) -> None:
        item = self.items[k]
        c = item.command
        x, y, z = self._pos
        self._log(k + 1, f"{item.name} started")
        if c == it.NAV_TAKEOFF:
            # whole degrees, 4 for none: AP_Mission keeps param1 in a uint16_t, do_takeoff takes (int16_t)cmd.p1 * 100
            pitch = float(int(item.params[0])) if int(item.params[0]) > 0 else 4.0
            self.mode = "takeoff"
            self.takeoff = {"pitch": math.radians(pitch), "height": item.xyz[2] - self.home[2]}
            self.course_hold = None
        elif c == it.NAV_WAYPOINT:
            self.mode = "auto"
            self._set_leg((x, y, z) if self.leg is None else self.leg.b, item, k)
        elif c == it.NAV_LAND:
            self.mode = "land"
            a = (x, y, z) if self.leg is None else self.leg.b
            self.leg = _Leg(a, item.xyz)
            self.flaring = False
            self.land = {"item": k + 1, "point": item.xyz}
            arspd = self.p["TECS_LAND_ARSPD"]
            if arspd >= 0:
                self.v_dem = arspd
            elif self.p["AIRSPEED_MIN"] is not None:  # -1: halfway between AIRSPEED_MIN and the cruise
                self.v_dem = 0.5 * (self.p["AIRSPEED_MIN"] + self.cruise)
        elif c in (it.NAV_LOITER_TURNS, it.NAV_LOITER_TO_ALT):
            self.mode = "loiter"
            radius = item.params[2] if c == it.NAV_LOITER_TURNS else item.params[1]
            direction = -1.0 if radius < 0 else 1.0  # clockwise (right) by default, as ArduPlane
            r = abs(radius) if abs(radius) > 1.0 else self.p["WP_LOITER_RAD"]
            self._set_leg((x, y, z) if self.leg is None else self.leg.b, item, k)
            self.loiter = (item.xyz[0], item.xyz[1], r, direction)
            self.loiter_angle, self.loiter_last, self.loiter_reached = 0.0, None, False
        elif c == it.NAV_RETURN_TO_LAUNCH:
            self._rtl("NAV_RETURN_TO_LAUNCH")

    def _rtl(self, why: str) -> None:
        landing = [k for k, item in enumerate(self.items) if item.command == it.DO_LAND_START]
        autoland = int(self.p["RTL_AUTOLAND"])
        if landing and autoland == 2 and self.index < landing[0]:
            self._log(self.index + 1, f"{why}: RTL_AUTOLAND 2 jumps to the landing sequence")
            self.index = landing[0]  # the DO_LAND_START itself: _advance runs what follows
            self._advance()
            return
        self.mode = "rtl"
        self._log(self.index + 1, f"{why}: return to launch")
        x, y, z = self._pos
        alt = self.p["RTL_ALTITUDE"]
        tx, ty, target_z = self.rtl_target(x, y, z if alt < 0 else self.home[2] + alt)
        radius = rtl_loiter_radius(self.p)
        descend = z > target_z
        self.leg = _Leg((x, y, z), (tx, ty, target_z), offset=(target_z - z) if descend else 0.0)
        self.loiter = (tx, ty, abs(radius), -1.0 if radius < 0 else 1.0)
        self.loiter_angle, self.loiter_last, self.loiter_reached = 0.0, None, False
        self.rtl_autoland = bool(landing and autoland == 1)

    def rtl_target(self, x: float, y: float, home_z: float) -> tuple[float, float, float]:
        """Where an RTL begun at ``(x, y)`` flies: home at ``home_z``, or the rally point
        ``AP_Rally::calc_best_rally_or_home_location`` chooses (module docstring)."""
        home = (self.home[0], self.home[1], home_z)
        if not self.rally:
            return home
        near = min(self.rally, key=lambda r: math.hypot(r[0] - x, r[1] - y))
        d = math.hypot(near[0] - x, near[1] - y)
        limit = self.p["RALLY_LIMIT_KM"]
        if limit > 0 and d > 1000.0 * limit:
            return home
        if self.p["RALLY_INCL_HOME"] and not d < math.hypot(home[0] - x, home[1] - y):
            return home
        self.rtl_to_rally = True
        return near

    def _set_leg(self, a, item, k: int) -> None:
        """A new leg to ``item``: ArduPlane's ``set_next_WP`` and ``setup_alt_slope``."""
        b = item.xyz
        x, y, z = self._pos
        # already past the finish line: the leg starts where the aircraft is (commands.cpp)
        dx, dy = b[0] - a[0], b[1] - a[1]
        if (x - a[0]) * dx + (y - a[1]) * dy >= dx * dx + dy * dy:
            a = (x, y, z)
        offset = 0.0
        terrain_a = terrain_b = None
        if item.frame in (it.FRAME_GLOBAL_TERRAIN_ALT, 11):  # 11: its _INT twin
            terrain_b = b[2] - self.ground(b[0], b[1])
            terrain_a = z - self.ground(x, y)
        else:
            change = b[2] - a[2]
            relative = z - self.home[2]
            if (relative > 20.0 or z > b[2]) and abs(change) >= self.p["ALT_SLOPE_MIN"] > 0:
                offset = change
        self.leg = _Leg(a, b, offset, terrain_b, terrain_a)
        self.integ_xtrack = 0.0

    # ------------------------------------------------------------------ lateral guidance (AP_L1_Control)

    def _l1(self, vg: float) -> float:
        return l1.l1_distance(self.damping, self.period, vg)

    def _waypoint(self, st, vg: float, dt: float, a, b) -> float:
        acc, self.cross, self.integ_xtrack = l1.waypoint(st.x, st.y, st.ve, st.vn, a, b, self._l1(vg), self.k_l1,
                                                          self.integ_xtrack, dt)
        return acc

    def _loiter(self, st, vg: float) -> float:
        cx, cy, radius, direction = self.loiter
        acc, error, on_circle = l1.loiter(st.x, st.y, st.ve, st.vn, (cx, cy), radius, direction, self._l1(vg),
                                          self.period, self.damping)
        self.cross = -error
        self.loiter_reached = self.loiter_reached or on_circle  # ArduPilot's _WPcircle
        return acc

    # ------------------------------------------------------------------ altitude

    def _proportion(self, st, leg: _Leg) -> float:
        dx, dy = leg.b[0] - leg.a[0], leg.b[1] - leg.a[1]
        d2 = dx * dx + dy * dy
        return 1.0 if d2 < 1e-9 else ((st.x - leg.a[0]) * dx + (st.y - leg.a[1]) * dy) / d2

    def _leg_height(self, st, vg: float, leg: _Leg) -> tuple[float, float]:
        """The target height on a leg and its change over the next second (``set_target_altitude_proportion``)."""
        p = self._proportion(st, leg)
        if leg.terrain_b is not None:
            f = max(0.0, min(1.0, p))
            hat = leg.terrain_a + f * (leg.terrain_b - leg.terrain_a)
            return self.ground(st.x, st.y) + hat, 0.0
        if leg.offset == 0.0 or p >= 1.0:
            return leg.b[2], 0.0
        rest = max(0.0, min(1.0, 1.0 - p))  # ArduPlane's proportion: 1 at the leg's start, 0 at its end
        if leg.offset > 0.0 and self.p["ALT_SLOPE_MAXHGT"] > 0.0 and rest > 0.0:
            if st.z - (leg.b[2] - leg.offset * rest) > self.p["ALT_SLOPE_MAXHGT"]:
                # well above a climbing slope: a new slope from here to the waypoint, on the same leg
                # (set_target_altitude_proportion: the offset rebuilt from the current altitude and divided
                # by the proportion; the lateral leg, prev_WP_loc, is not touched)
                leg.offset = (leg.b[2] - st.z) / rest
        z = leg.b[2] - leg.offset * rest
        # constrain_target_altitude_location: between the leg's two waypoints' altitudes
        lo, hi = sorted((leg.a[2], leg.b[2]))
        z = max(lo, min(hi, z))
        length = math.hypot(leg.b[0] - leg.a[0], leg.b[1] - leg.a[1])
        rate = leg.offset / length * vg if length > 1e-6 else 0.0
        return z, rate

    # ------------------------------------------------------------------ each step

    def step(self, st, vg: float, dt: float) -> Demand:
        """The demand of this control step, the mission advanced (module docstring)."""
        self.t += dt
        if self.scored:
            self.s += math.hypot(st.ve, st.vn) * dt
        self._pos = (st.x, st.y, st.z)
        return self.step_again(st, vg, dt)

    def step_again(self, st, vg: float, dt: float = 0.0) -> Demand:
        """The demand of the item being flown (called again within a step when an item has just started)."""
        mode = self.mode
        if mode == "takeoff":
            return self._step_takeoff(st, vg)
        if mode == "land":
            return self._step_land(st, vg, dt)
        if mode in ("loiter", "rtl"):
            return self._step_loiter(st, vg, dt)
        return self._step_waypoint(st, vg, dt)

    def _bank(self, acc: float, limit: float | None = None) -> float:
        lim = self.roll_limit if limit is None else min(limit, self.roll_limit)
        return max(-lim, min(lim, math.atan(acc / G)))

    def _step_takeoff(self, st, vg: float) -> Demand:
        tk = self.takeoff
        if self.course_hold is None:
            self.course_hold = math.atan2(st.ve, st.vn)
        acc = l1.heading_hold(st.ve, st.vn, self.course_hold, self.period)
        height = st.z - self.home[2]
        lvl = self.p["TKOFF_LVL_ALT"]
        level = math.radians(self.p["LEVEL_ROLL_LIMIT"])
        top = min(3.0 * lvl, tk["height"])
        if height < lvl or top <= lvl:
            limit = level
        else:  # opened up from the level limit to the roll limit between TKOFF_LVL_ALT and 3 x it
            f = min(1.0, (height - lvl) / (top - lvl))
            limit = level + f * (self.roll_limit - level)
        target = self.home[2] + tk["height"]
        self.z_dem = target
        if height > tk["height"]:
            self._log(self.index + 1, "take-off complete")
            self.leg = None
            self._advance()
            return self.step_again(st, vg)
        return Demand(self._bank(acc, limit), target, 0.0, self.v_dem, throttle_max=True, pitch_min=tk["pitch"])

    def _reached(self, st, vg: float) -> bool:
        """``verify_nav_wp``: within the acceptance distance, or past the finish line."""
        item = self.items[self.index]
        leg = self.leg
        acceptance = item.params[1]
        if not acceptance > 0:
            nxt = self._next_located(self.index)
            turn = math.pi / 2  # ArduPlane's next_turn_angle: 90 deg when the next item has no location
            if nxt is not None:
                b1 = math.atan2(leg.b[0] - leg.a[0], leg.b[1] - leg.a[1])
                b2 = math.atan2(nxt[0] - leg.b[0], nxt[1] - leg.b[1])
                turn = l1.wrap_pi(b2 - b1)
            acceptance = l1.turn_distance(self.p["WP_RADIUS"], self._l1(vg), turn)
        if math.hypot(st.x - leg.b[0], st.y - leg.b[1]) <= acceptance:
            return True
        return self._proportion(st, leg) >= 1.0

    def _next_located(self, k: int):
        for item in self.items[k + 1:]:
            if item.command in NAV:
                return item.xyz
        return None

    def _step_waypoint(self, st, vg: float, dt: float) -> Demand:
        if self._reached(st, vg):
            self._log(self.index + 1, "waypoint reached")
            self._advance()
            if self.mode != "auto" or self.done:
                return self.step_again(st, vg)
        leg = self.leg
        acc = self._waypoint(st, vg, dt, leg.a, leg.b)
        z, rate = self._leg_height(st, vg, leg)
        self.z_dem = z
        return Demand(self._bank(acc), z, rate, self.v_dem)

    def _step_land(self, st, vg: float, dt: float) -> Demand:
        leg = self.leg
        a, b = leg.a, leg.b
        ux, uy = b[0] - a[0], b[1] - a[1]
        n = max(math.hypot(ux, uy), 1e-6)
        beyond = (b[0] + 200.0 * ux / n, b[1] + 200.0 * uy / n, b[2])
        acc = self._waypoint(st, vg, dt, a, beyond)
        ground = self.ground(st.x, st.y)
        if not self.flaring and st.z - ground <= self.p["LAND_FLARE_ALT"]:
            self.flaring = True
            self._log(self.index + 1, "flare")
        p = max(0.0, min(1.0, self._proportion(st, leg)))
        slope = (b[2] - a[2]) / n
        z = a[2] + p * (b[2] - a[2]) if not self.flaring else ground
        self.z_dem = z
        if self.flaring:
            return Demand(self._bank(acc, math.radians(self.p["LEVEL_ROLL_LIMIT"])), z, 0.0, self.v_dem, flare=True,
                          sink_mps=self.p["TECS_LAND_SINK"])
        return Demand(self._bank(acc), z, slope * vg, self.v_dem)

    def _step_loiter(self, st, vg: float, dt: float) -> Demand:
        cx, cy = self.loiter[:2]
        leg = self.leg
        if not self.loiter_reached:
            acc = self._loiter(st, vg)
            z, rate = self._leg_height(st, vg, leg)
        else:
            acc = self._loiter(st, vg)
            z, rate = leg.b[2], 0.0
        if self.loiter_reached:
            angle = math.atan2(st.y - cy, st.x - cx)
            if self.loiter_last is not None:
                self.loiter_angle += abs(l1.wrap_pi(angle - self.loiter_last))
            self.loiter_last = angle
        self.z_dem = z
        if self.mode == "rtl":
            if self.loiter_reached and getattr(self, "rtl_autoland", False) and abs(st.z - leg.b[2]) < 10.0:
                landing = [k for k, item in enumerate(self.items) if item.command == it.DO_LAND_START]
                self._log(self.index + 1, "RTL_AUTOLAND 1: the landing sequence")
                self.index = landing[0]
                self.leg = _Leg((st.x, st.y, st.z), (st.x, st.y, st.z))
                self._advance()
                return self.step_again(st, vg)
            if self.loiter_angle >= 2.0 * math.pi:
                self.done = True
                where = "flew to the rally point" if self.rtl_to_rally else "returned home"
                h = leg.b[2] - self.home[2]
                self.outcome = f"{where} and circled it once at {abs(h):.0f} m {'above' if h >= -0.5 else 'below'} home"
                self._log(self.index + 1, "RTL: one circle flown")
        else:
            item = self.items[self.index]
            finished = False
            if item.command == it.NAV_LOITER_TURNS:
                finished = self.loiter_angle >= 2.0 * math.pi * max(item.params[0], 0.0)
            elif self.loiter_reached:
                finished = abs(st.z - leg.b[2]) < 5.0
            if finished:
                nxt = self._next_located(self.index)
                lined_up = nxt is None or abs(l1.wrap_pi(math.atan2(nxt[0] - st.x, nxt[1] - st.y)
                                                      - math.atan2(st.ve, st.vn))) < math.radians(10.0)
                if lined_up:
                    self._log(self.index + 1, "loiter done")
                    self.loiter = None
                    self.leg = None  # the next leg is not cross-tracked: it starts here
                    self._advance()
                    return self.step_again(st, vg)
        return Demand(self._bank(acc), z, rate, self.v_dem)

    # ------------------------------------------------------------------ touchdown

    def touched_down(self, x: float, y: float, climb_mps: float) -> None:
        """The aircraft touches the ground: a landing when on the landing approach, else a crash."""
        self._pos = (x, y, self._pos[2])
        if self.mode == "land":
            self.done = True
            lx, ly, _ = self.land["point"]
            ux, uy = lx - self.leg.a[0], ly - self.leg.a[1]
            n = math.hypot(ux, uy) or 1.0
            beyond = ((x - lx) * ux + (y - ly) * uy) / n
            beside = abs((x - lx) * uy - (y - ly) * ux) / n  # from the landing line, across it
            self.land_heading = (ux / n, uy / n)  # the landing's: its tailwind lengthens the strip judged
            self.touchdown = {"at": (round(x, 2), round(y, 2)), "beyond_land_point_m": round(beyond, 2),
                              "beside_line_m": round(beside, 2), "from_land_point_m": round(math.hypot(x - lx, y - ly), 2),
                              "sink_mps": round(-climb_mps, 3), "flared": self.flaring}
            self.outcome = (f"landed {abs(beyond):.0f} m {'beyond' if beyond >= 0 else 'short of'} the land point at "
                            f"{-climb_mps:.1f} m/s down")
            self._log(self.index + 1, "touchdown")
        else:
            self._log(self.index + 1, "ground contact")


