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
   ``land``: ``NAV_LAND`` straight ahead of the last sample on its heading, the glide at the
   dive limit less half a degree down to the ground; checked like the take-off.  ``DO_LAND_START``
   stands before the path's last waypoint, the glide's top: ArduPlane's jump to it
   (``RTL_AUTOLAND`` 2) then flies to that waypoint and the glide checked, not straight from
   wherever it is down to the touchdown, and PX4 checks the glide from the waypoint before
   ``NAV_LAND`` (``FeasibilityChecker::checkFixedWindLandApproach``: only from an item with a position;
   where the pump is switched off at the last waypoint, a PX4 mission repeats that waypoint after it).
   ``rtl``: ``NAV_RETURN_TO_LAUNCH``, with ``RTL_ALTITUDE`` (above home) the least that keeps
   the margin on the way home (the turn from the path's end towards home, then the straight
   line; climbing at the climb limit, or descending on a slope) and on the loiter circle there.
   Where none does (an end the return cannot climb away from), ``NAV_LOITER_TO_ALT`` on a circle
   beside the end first climbs to the altitude the way home needs, and a ``NAV_WAYPOINT`` over
   home at it precedes the return (:func:`~agrifly.flightplan.returns.build_climb_return`); where no
   circle does either, the mission flies the path back on waypoints of their own altitudes before
   the return (:func:`~agrifly.flightplan.returns.build_retraced_return`); where that fails too, it
   flies a way home searched as the plans' routes are, from the heading it arrives on
   (:func:`~agrifly.flightplan.returns.build_searched_return`).  Where none of these reaches home (on
   a mountainside the loiter circle at home may need more than the ceiling leaves), an ArduPilot
   mission returns to a rally point instead: the nearest place to the path's end where the loiter
   circle fits and ArduPlane's return reaches it
   (:func:`~agrifly.flightplan.rally.build_rally_return`; written in the ``.plan``'s
   ``rallyPoints`` and a ``.rally`` file beside the ``.waypoints``).
   ``none``: the mission ends at its last waypoint; ArduPlane then returns to launch (or to the rally
   point), checked as the plain ``rtl``.  Every mission's ``mission.param`` carries the checked ``RTL_ALTITUDE``: a
   failsafe return flies home at it (checked from the path's end, or from where the mission's own
   return begins after a circle or the path flown back; not from everywhere).

Lines that leave the planning area read the terrain beyond it where it is known
(:func:`~agrifly.terrain.base.height_beyond`: a preset map's closed form, not a DEM's edge).
A tank mission (several sorties) gets one mission per sortie, each with its own take-off
and return: the aircraft lands to refill between them.  :attr:`FlightPlan.ok` is whether
every check passed; :meth:`FlightPlan.problems` says what did not, one line each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..flight.aircraft import segment_times_s
from ..flight.geometry import sortie_cuts
from ..terrain.base import height_beyond, height_clamped
from . import items as it
from .ends import build_landing, build_take_off
from .rally import build_rally_return
from .loiter import rtl_radius
from .returns import build_climb_return, build_retraced_return, build_return, build_searched_return
from .items import NAN, Check, Item, yaw_param
from .params import ardupilot_params
from .waypoints import distance_to_segment, kept_clear, max_deviation, sprayer_commands, sprayer_waypoints


@dataclass
class Sortie:
    """One flight, home to home: its items and its checks."""

    items: list
    checks: list
    waypoint_samples: np.ndarray
    home: tuple  # (x, y, ground z): the launch point, or the ground under the path's start
    take_off: dict | None = None
    landing: dict | None = None
    rally: tuple | None = None  # (x, y, z): the rally point the RTL flies to instead of home, if any
    failsafe: str | None = None  # a landing mission's failsafe RTL from the path's end, as checked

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

    @property
    def failed_checks(self) -> set[str]:
        """The names of the checks that fail, in any sortie (``take-off``, ``landing``, ``return``, ...)."""
        return {c.name for s in self.sorties for c in s.checks if not c.ok}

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
                             **({"rally_point": place(x.rally)} if x.rally else {}),
                             **({"failsafe_rtl": x.failsafe} if x.failsafe else {}),
                             "landing": x.landing and {**x.landing, "ground": place(x.landing.get("ground"))}}
                            for x in self.sorties],
                "parameters": self.parameters}

    @property
    def parameters(self) -> dict:
        """``mission.param``'s values by name."""
        return {name: value for name, value, _ in self.params}


#: Said of a return checked for a PX4 mission: the altitude is ArduPlane's model of it, which no PX4 file sets.
_PX4_RTL = "; PX4 returns at its RTL_RETURN_ALT, which agrifly does not write: set it to that altitude"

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


def _sortie(spec, path, spray, tol: float, rtl_at_least_m: float = -math.inf) -> tuple[Sortie, float | None]:
    settings, ac = spec.flight_plan, spec.flight_aircraft
    thinned = sprayer_waypoints(path, spray, tol)
    kept = kept_clear(spec, path, thinned)  # more where a leg cut into the margin (flightplan.waypoints)
    cmd = sprayer_commands(kept, spray)
    checks, out, take_off, landing, rtl_alt, rally = [], [], None, None, None, None
    terrain = spec.site.terrain
    home = (float(path[0, 0]), float(path[0, 1]), float(height_beyond(terrain, path[0, 0], path[0, 1])[0]))
    if settings.launch == "ground":
        items, check, take_off = build_take_off(spec, path)
        out += items
        checks.append(check)
        if "ground" in take_off:
            home = take_off["ground"]
    out.append(Item(it.DO_CHANGE_SPEED, (0.0, float(ac.airspeed_mps), -1.0, 0.0), None, "airspeed"))
    samples = []
    pumping = False
    for n, i in enumerate(kept):
        i = int(i)
        out.append(Item(it.NAV_WAYPOINT, (0.0, float(settings.acceptance_m), 0.0, yaw_param(settings)),
                        tuple(float(v) for v in path[i]), "waypoint", sample=i))
        samples.append(i)
        if cmd[n] in (0, 1) and bool(cmd[n]) != pumping:
            out.append(pump_item(settings, bool(cmd[n])))
            pumping = bool(cmd[n])
    if pumping:
        out.append(pump_item(settings, False))
    # every mission gets a checked RTL_ALTITUDE: a failsafe, or the end of a mission without a landing, is an RTL
    rtl_items, rtl_check, rtl_alt = build_return(spec, path, home, at_least_m=rtl_at_least_m)
    if settings.finish == "land":
        items, check, landing = build_landing(spec, path)
        if items:  # DO_LAND_START before the path's last waypoint, the glide's top (module docstring)
            last = max(k for k, item in enumerate(out) if item.command == it.NAV_WAYPOINT)
            out[last:last] = items[:1]
            if settings.autopilot == "px4" and out[-1].command != it.NAV_WAYPOINT:  # the pump-off after the last
                # not a waypoint of its own (sample -1): the line's and the summary's counts are the check's
                out.append(replace(out[last + 1], what="waypoint (again: PX4 checks the glide from it)", sample=-1))
        out += items[1:]
        checks.append(check)
    elif settings.finish == "rtl":
        # an end the return cannot climb away from: climb on a circle first, where one fits; else fly the path back
        for other, how in ((build_climb_return, "after a climb on a circle"),
                           (build_retraced_return, "along the path flown back"),
                           (build_searched_return, "along a way home searched")):
            if rtl_check.ok:
                break
            items, check, alt = other(spec, path, home)
            if check.ok:
                rtl_items, rtl_check, rtl_alt = items, check, alt
            else:
                rtl_check = replace(rtl_check, line=f"{rtl_check.line}; nor {how}: "
                                    + check.line.removeprefix("return to launch: ").removeprefix(
                                        "return to launch along the path flown back: ").removeprefix(
                                        "return to launch along a way home searched: "))
        rtl_items, rtl_check, rtl_alt, rally = _rally_if_needed(spec, path, home, rtl_items, rtl_check, rtl_alt)
        out += rtl_items
        px4 = settings.autopilot == "px4" and rtl_check.ok  # the altitude it passed at is for the user to set
        checks.append(replace(rtl_check, line=rtl_check.line + _PX4_RTL) if px4 else rtl_check)
    elif settings.autopilot == "px4":  # PX4 loiters round the last waypoint: not the return checked for ArduPlane
        checks.append(Check("end", False, "end of the mission: PX4 loiters round its last waypoint (NAV_LOITER_RAD), "
                            "a circle agrifly does not check; --finish land or rtl gives a checked end"))
    else:  # ArduPlane switches to RTL when the mission ends: the same return, without the item
        _, rtl_check, rtl_alt, rally = _rally_if_needed(spec, path, home, rtl_items, rtl_check, rtl_alt, straight=True)
        checks.append(replace(rtl_check, line="end of the mission, then ArduPlane's " + rtl_check.line))
    failsafe = None
    if settings.finish == "land":  # the return is a failsafe's only: said, not a check the mission fails
        failsafe = rtl_check.line.removeprefix("return to launch").lstrip(": ")
        if not rtl_check.ok:  # no altitude keeps the margin home from the end: mission.param leaves the autopilot's
            rtl_alt = None
            failsafe = (f"not checked safe ({failsafe}); mission.param sets no RTL_ALTITUDE: the autopilot's own "
                        "applies")
        if settings.autopilot == "ardupilot":  # ardupilot_params writes RTL_AUTOLAND 2 beside DO_LAND_START
            failsafe = ("RTL_AUTOLAND 2 flies the landing sequence at once: from wherever the aircraft is to the path's "
                        "end (that line is not checked), then the glide; with RTL_AUTOLAND 1, the return home: "
                        + failsafe)
    endurance = _endurance_check(spec, path, take_off, landing)
    if endurance is not None:
        checks.append(endurance)
    wp = np.array([item.sample for item in out], dtype=int)
    deviation = max_deviation(path, kept)
    added = len(kept) - len(thinned)
    checks.append(Check("waypoints", deviation <= tol + 1e-6,
                        f"waypoints: {len(samples)} within {deviation:.2f} m of the path (tolerance {tol:g} m)"
                        + (f", {added} of them kept where a leg between the others broke the margin, the ceiling or a no-fly "
                           "zone's" if added else ""),
                        {"count": len(samples), "max_deviation_m": deviation, "kept_for_margin": added}))
    accept = _acceptance_check(spec, path[kept], bool(np.any(cmd >= 0)))
    if accept is not None:
        checks.append(accept)
    return Sortie(out, checks, wp, home, take_off, landing, rally, failsafe), (None if rally else rtl_alt)


def _acceptance_check(spec, waypoints: np.ndarray, pumped: bool) -> Check | None:
    """ArduPlane completes a waypoint within its acceptance radius ``r`` (``verify_nav_wp``: ``wp_distance <=
    param2``) and flies on to the next: a waypoint less than ``2 r`` past the one before may be completed at once,
    the aircraft then heading from there for the one after it, off the path by as much as the skipped waypoint
    lies from the line between its neighbours; that is checked against the waypoint tolerance (the path's own
    thinning keeps it within; the last waypoint, whose skip starts the landing or return a few metres early, is
    not judged).  A radius beyond half the swath switches the pump that far early.  None where neither
    happens.  (Until 2026-12-25 a radius beyond half of any leg failed: the default 2 m failed the Jacksboro
    cover's files, where a sprayer's switch waypoint 2 m from a thinned one is on a straight line.)"""
    r, tol = spec.flight_plan.acceptance_m, spec.flight_plan.waypoint_tolerance_m
    legs = np.hypot(*np.diff(waypoints[:, :2], axis=0).T)
    shortest, half_swath = (float(legs.min()) if legs.size else math.inf), 0.5 * spec.aircraft.swath_m
    cuts = [(float(distance_to_segment(waypoints[j:j + 1], waypoints[j - 1], waypoints[j + 1])[0]), j)
            for j in np.nonzero(legs < 2 * r)[0] + 1 if j < len(waypoints) - 1]
    cut, j = max(cuts, default=(0.0, 0))
    why = ([f"more than half the {legs[j - 1]:.1f} m leg to waypoint {j + 1}, which may be reached at once, the "
            f"aircraft then {cut:.1f} m off the path at ({waypoints[j, 0]:.0f}, {waypoints[j, 1]:.0f}), beyond the "
            f"{tol:g} m waypoint tolerance"] if cut > tol + 1e-6 else []) + \
        ([f"beyond half the swath ({half_swath:g} m): the pump switches that far from where it was planned"]
         if pumped and r > half_swath else [])
    if not why:
        return None
    return Check("acceptance", False, f"acceptance radius: {r:g} m is " + "; and ".join(why),
                 {"acceptance_m": r, "shortest_leg_m": shortest, "largest_cut_m": cut})


def _endurance_check(spec, path, take_off: dict | None, landing: dict | None) -> Check | None:
    """A tank mission's sortie as its file flies it, take-off climb and landing glide and float included,
    against the time its endurance leaves it, ``(1 - reserve) endurance`` (None without an endurance).  The
    split keeps room for the ends (:func:`~.ends.ends_flight_s`); a return to launch after the last waypoint,
    or whatever the autopilot flies after a mission that ends in the air, is not counted, and the line says so."""
    cover = spec.cover
    if cover is None or cover.endurance_s is None:
        return None
    v, wind = spec.air_aircraft.airspeed_mps, spec.weather.wind
    path_s = float(segment_times_s(path, v, wind.velocity if spec.weather.windy else None).sum())  # over the ground
    ends = (take_off or {}).get("run_m", 0.0) + (landing or {}).get("run_m", 0.0) + (landing or {}).get("strip_m", 0.0)
    flown, usable = path_s + ends / v, (1.0 - cover.reserve) * cover.endurance_s
    ok = flown <= usable + 1e-6
    after = {"rtl": " (the return to launch after it not counted)",
             "none": " (what the autopilot flies after its last waypoint not counted)"}.get(spec.flight_plan.finish, "")
    return Check("endurance", ok, f"endurance: the sortie flies {flown:.0f} s with its take-off and landing{after}, "
                 f"{'within' if ok else 'more than'} the {usable:.0f} s its {cover.endurance_s:.0f} s endurance "
                 f"leaves past the {100 * cover.reserve:g} % reserve", {"flown_s": flown, "usable_s": usable,
                                                                       "ends_s": ends / v})


def _rally_if_needed(spec, path, home, items, check, alt, straight: bool = False):
    """``(items, check, RTL altitude, rally point)``: the return as built, or where it failed, on an ArduPilot
    mission, the return to a rally point (:func:`~agrifly.flightplan.rally.build_rally_return`) when one
    passes; else the failed check with the rally point's reason added.  ``straight``: ArduPlane's straight
    return only (a mission without return items, ``finish="none"``, cannot carry a way searched)."""
    if check.ok:
        return items, check, alt, None
    if spec.flight_plan.autopilot != "ardupilot":  # PX4's safe points are not written: say so, not nothing
        return items, replace(check, line=f"{check.line}; no rally point is tried: agrifly writes rally points "
                              "for ArduPilot only (--autopilot ardupilot)"), alt, None
    r_items, r_check, r_alt, rally = build_rally_return(spec, path, home, searches=0 if straight else None)
    if r_check.ok:
        return r_items, r_check, r_alt, rally
    return items, replace(check, line=f"{check.line}; nor to a rally point: "
                          + r_check.line.removeprefix("return to a rally point: ")), alt, None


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
    spec = spec.for_files()  # the checks read as far as the take-off and landing reach
    ac = spec.flight_aircraft
    if spray is None:
        spray = band_spray(spec, path)
    cuts = sortie_cuts(sortie)
    tol = spec.flight_plan.waypoint_tolerance_m
    parts = [(p, sp) for p, sp in zip(np.split(path, cuts), np.split(np.asarray(spray, bool), cuts)) if len(p) >= 2]
    built = [_sortie(spec, p, sp, tol) for p, sp in parts]
    # one mission.param holds one RTL_ALTITUDE, the highest a sortie needs: every sortie's return is checked at it
    # (a tank mission's had been checked at its own, 5 m lower, and flown at the one written); a higher altitude may
    # need more of another, so until none does
    while len({a for _, a in built if a is not None}) > 1:
        top = max(a for _, a in built if a is not None)
        again = [b if b[1] is None or b[1] >= top else _sortie(spec, p, sp, tol, top) for b, (p, sp) in zip(built, parts)]
        if [a for _, a in again] == [a for _, a in built]:  # a return that sets its own altitude (a climb on a circle)
            break
        built = again
    sorties, rtl_alts = [s for s, _ in built], [a for _, a in built]
    plan = FlightPlan(spec.flight_plan, sorties, [], float(ac.airspeed_mps))
    if spec.flight_plan.autopilot == "ardupilot":
        plan.params = ardupilot_params(spec, plan, max((a for a in rtl_alts if a is not None), default=None),
                                       rtl_radius(ac), rally=any(s.rally for s in sorties))
    return plan
