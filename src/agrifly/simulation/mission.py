"""Fly a mission file in JSBSim: ArduPlane's navigator (:mod:`.navigator`) over the autopilot, scored.

:func:`simulate_mission` flies one mission (one sortie) as read from a ``.plan`` or
``.waypoints`` file (:func:`agrifly.io.missionfiles.read_mission`) with the parameters of its
``mission.param``.  The flight starts at the take-off (the aircraft
:data:`~agrifly.simulation.navigator.LAUNCH_HEIGHT_M` above the launch point, at the cruise
airspeed, heading for the first waypoint) or, for a mission without take-off, ``lead_in_s``
before its first waypoint on the first leg's line, in free air until that waypoint.

The verdict (:func:`score_mission`) is the plan's: never below the plan's safety margin less its
tracking allowance (on the take-off and landing lines, what the planned line keeps less the
allowance: :func:`required_clearance`), never on the ground before the
landing, never off the terrain read, never below the stall speed, the 95th-percentile
cross-track error on the waypoint legs within the tolerance, the mission flown to its end (a
touchdown, the RTL circle, or the last waypoint), and every pump switch within one swath of
the waypoint it follows.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ..errors import AgriflyInputError
from ..flight.margin import first_clear
from ..flight.presets import Preset, get_aircraft
from ..flightplan import items as it
from ..flightplan.ends import end_line, float_strip_m, tailwind_mps
from ..flightplan.params import rtl_loiter_radius
from ..terrain.base import height_beyond
from .ardupilot import NAV, PlaneParameters
from .autopilot import Autopilot
from .flight import (
    DEFAULT_XTRACK_LIMIT_M,
    Simulation,
    _aircraft_at,
    _fly,
    _frame,
    _ground,
    _heading_compass_deg,
    _jsbsim,
    _judged_columns,
    _percentile,
    over_ceiling,
)
from .navigator import LAUNCH_HEIGHT_M, MissionGuide
from .presets import gains as preset_gains

#: The flight phases logged (``flown.csv``'s ``phase`` column).
PHASES = ("takeoff", "auto", "loiter", "land", "flare", "rtl")


def _located(items) -> list:
    return [item for item in items if item.command in NAV and item.xyz is not None]


def file_limits(gains, params: PlaneParameters):
    """``gains`` with the climb and sink limits a mission's parameters give (``TECS_CLMB_MAX``,
    ``TECS_SINK_MAX``, as ``mission.param`` writes them: the plan's climb and dive limits at its
    airspeed), so that the flight demands no more than ArduPlane loaded with that file would; the
    preset's own where the file gives none."""
    limits = {"climb_limit_mps": params["TECS_CLMB_MAX"]} if "TECS_CLMB_MAX" in params.given else {}
    if "TECS_SINK_MAX" in params.given:
        limits["sink_max_mps"] = params["TECS_SINK_MAX"]
    return replace(gains, **limits) if limits else gains


def simulate_mission(items, home, site, *, params: PlaneParameters | None = None, aircraft="aerosonde", wind=None,
                     margin_m: float, pump: tuple, swath_m: float, hazards=None, gains=None,
                     xtrack_limit_m: float = DEFAULT_XTRACK_LIMIT_M, lead_in_s: float = 10.0, dt: float = 0.01,
                     control_every: int = 2, max_time_s: float | None = None, source: str = "",
                     ceiling_m: float | None = None, rally=(), tracking_m: float = 0.0, planned_wind=None) -> Simulation:
    """Fly one mission's items with ArduPlane's navigator in JSBSim and score it (module docstring).

    Parameters
    ----------
    items : list of Item
        The mission without home (:func:`agrifly.io.missionfiles.read_mission`), local metres.
    home : (x, y, z)
        Home; ``z`` is raised to the ground when it lies below it.
    site : Site
        The terrain (and its georeference) under the flight.
    params : PlaneParameters, optional
        ArduPlane's parameters (default: the firmware's defaults where the navigator needs them).
    aircraft : str or Preset
    wind : Wind, optional
        The wind flown in.
    planned_wind : Wind, optional
        The wind the mission was planned in: a touchdown is judged by the strip its landing check held
        (:func:`~agrifly.flightplan.ends.float_strip_m` with its tailwind); None: still air's.
    margin_m : float
        The least height (m) above the ground (and the obstacles) the flight may reach: the plan's
        margin less its tracking allowance.
    pump : (kind, number, pwm_on, pwm_off)
        The pump's output (``("servo", 9, 1900, 1100)``, ``("relay", 1, 0, 0)``).
    swath_m : float
        A pump switch further than this from its waypoint fails the verdict.
    hazards : Hazards, optional
        Obstacles and no-fly zones: the margin is kept above an obstacle's top too.
    gains : Gains, optional
        The aircraft's autopilot (default: the preset's).
    xtrack_limit_m, lead_in_s, dt, control_every, max_time_s
        As :func:`agrifly.simulation.simulate`.
    source : str
        The file flown, for the summary.
    ceiling_m : float, optional
        Height above the ground no airborne sample may rise over
        (:func:`~agrifly.simulation.flight.over_ceiling`; default: not judged).
    rally : sequence of (x, y, z)
        The rally points loaded with the mission (:func:`agrifly.io.missionfiles.read_rally`), default none.
    tracking_m : float
        The plan's tracking allowance (m), the part of its margin above ``margin_m``: on the take-off
        and landing lines the flight keeps the plan's rule less it (:func:`required_clearance`).

    Returns
    -------
    Simulation
        Its ``columns`` add ``pump`` (0/1), ``item`` (the NAV item flown, 1-based) and ``phase``;
        ``metrics`` add ``events`` (take-off, pump switches, landing, ...) and ``notes`` (items
        ArduPlane ignores, parameters not simulated).
    """
    began = time.perf_counter()
    jsbsim = _jsbsim()
    preset = aircraft if isinstance(aircraft, Preset) else get_aircraft(aircraft)
    params = params or PlaneParameters.from_file_values({})
    gains = file_limits(gains or preset_gains(preset), params)
    terrain = site.terrain
    frame = _frame(site.geo)
    ground_amsl = _ground(terrain, frame)  # a path's flight reads the same ground
    ground_local = lambda x, y: ground_amsl(x, y) - frame.alt0  # noqa: E731
    home = (float(home[0]), float(home[1]), max(float(home[2]), ground_local(home[0], home[1])))
    nav = [item for item in items if item.command in NAV]
    if not nav:
        raise AgriflyInputError("the mission has no navigation item to fly")
    take_off = nav[0].command == it.NAV_TAKEOFF
    located = _located(items)
    if not take_off and not located:
        raise AgriflyInputError("a mission without a take-off needs a waypoint to start from")
    guide = MissionGuide(items, home, params, gains, preset.aircraft.airspeed_mps, ground_local,
                         pump, airborne=not take_off, rally=rally)
    v_air = guide.cruise
    if not v_air > preset.stall_mps:
        raise AgriflyInputError(f"the cruise airspeed {v_air:g} m/s is not above the {preset.name}'s stall speed "
                                f"{preset.stall_mps:g} m/s")
    if take_off:
        target = next((item.xyz for item in located if item.command != it.NAV_TAKEOFF), None)
        ux, uy = (target[0] - home[0], target[1] - home[1]) if target is not None else (0.0, 1.0)
        n = math.hypot(ux, uy) or 1.0
        ux, uy = ux / n, uy / n
        start = (home[0], home[1], home[2] + LAUNCH_HEIGHT_M)
    else:
        p0 = located[0].xyz
        p1 = located[1].xyz if len(located) > 1 else (p0[0], p0[1] + 1.0, p0[2])
        ux, uy = p1[0] - p0[0], p1[1] - p0[1]
        n = math.hypot(ux, uy) or 1.0
        ux, uy = ux / n, uy / n
        back = v_air * lead_in_s
        start = (p0[0] - ux * back, p0[1] - uy * back, p0[2])
    plan_xyz = np.array([home] + [item.xyz for item in located], dtype=float)
    length = float(np.hypot(*np.diff(plan_xyz[:, :2], axis=0).T).sum())
    length += max((math.hypot(r[0] - home[0], r[1] - home[1]) for r in rally), default=0.0)  # the way to one and back
    loiter = 2.0 * math.pi * max(abs(rtl_loiter_radius(params)), params["WP_LOITER_RAD"])
    loiter *= 1 + sum(max(item.params[0], 1.0) for item in items if item.command == it.NAV_LOITER_TURNS)
    # a climb on a circle: its height at a shallow 1.5 deg, and one lap more to line up with what follows
    loiter += sum(abs(b.xyz[2] - a.xyz[2]) / math.tan(math.radians(1.5)) + 2.0 * math.pi * abs(b.params[1] or 60.0)
                  for a, b in zip(located, located[1:]) if b.command == it.NAV_LOITER_TO_ALT)
    t_limit = max_time_s if max_time_s is not None else (lead_in_s + 2.0 * (2 * length + loiter) / v_air + 120.0)
    fdm = _aircraft_at(jsbsim, preset, frame, gains, wind, dt, start, _heading_compass_deg(ux, uy), v_air)
    pilot = Autopilot(guide, v_air, gains, dt * control_every)
    guide.start(*start)
    phase_code = {p: k for k, p in enumerate(PHASES)}
    rows, reached = _fly(fdm, pilot, guide, frame, ground_amsl, t_limit, dt, control_every,
                         extra=lambda g: (float(g.pumping), float(g.index + 1),
                                          float(phase_code["flare" if g.flaring else g.mode])))
    data = np.array(rows, dtype=float).reshape(-1, 15)
    names = ("time_s", "x", "y", "z", "airspeed_mps", "groundspeed_mps", "bank_rad", "pitch_rad", "throttle",
             "cross_track_m", "height_error_m", "along_m", "pump", "item", "phase_code")
    cols = {name: data[:, i] for i, name in enumerate(names)}
    cols["bank_deg"] = np.degrees(cols.pop("bank_rad"))
    cols["pitch_deg"] = np.degrees(cols.pop("pitch_rad"))
    cols["pump"] = cols["pump"].astype(int)
    cols["item"] = cols["item"].astype(int)
    cols["phase"] = np.array(PHASES, dtype=object)[cols.pop("phase_code").astype(int)]
    if len(data):
        t0 = cols["time_s"][0]
        cols["time_s"] = cols["time_s"] - t0
        guide.events = [replace(e, time_s=round(e.time_s - t0, 3)) for e in guide.events]  # on flown.csv's clock too
        ground, known = height_beyond(terrain, cols["x"], cols["y"])
        _judged_columns(cols, ground, margin_m, hazards)
        cols["outside"] = ~known
        need = required_clearance(cols, items, home, terrain, hazards, margin_m, tracking_m)
    else:
        need = np.zeros(0)
    if site.geo is not None and len(data) and hasattr(site.geo, "to_geo"):
        cols["lat"], cols["lon"] = (np.asarray(v, dtype=float) for v in site.geo.to_geo(cols["x"], cols["y"]))
    metrics, ok, reason = score_mission(cols, guide, items, home, preset, margin_m, xtrack_limit_m, swath_m,
                                        reached, t_limit, ground_local, ceiling_m, need=need, tracking_m=tracking_m,
                                        planned_wind=planned_wind)
    settings = {"airspeed_mps": v_air, "l1_period_s": guide.period, "l1_damping": guide.damping,
                "roll_limit_deg": round(math.degrees(guide.roll_limit), 3),
                "tecs_time_const_s": gains.tecs_time_const_s, "dt_s": dt,
                "control_hz": round(1.0 / (dt * control_every), 6), "lead_in_s": lead_in_s if not take_off else 0.0,
                "wind": None if wind is None else wind.to_dict(), "min_clearance_m": margin_m,
                "xtrack_limit_m": xtrack_limit_m, "jsbsim_version": jsbsim.__version__, "flown": "mission file",
                "source": source, "parameters": {k: v for k, v in params.values.items() if v is not None},
                "parameters_given": list(params.given), "parameters_not_simulated": list(params.unused),
                "pump": {"kind": pump[0], "number": pump[1], "pwm_on_off": list(pump[2:])}}
    return Simulation(preset, plan_xyz, cols, metrics, ok, reason, time.perf_counter() - began, site.name, settings)


def _end_line(items, home, terrain, hazards, plan_margin_m: float, landing: bool):
    """The planned take-off climb (home, the launch point, to the ``NAV_WAYPOINT`` that follows
    ``NAV_TAKEOFF``) or landing glide (the ``NAV_WAYPOINT`` before ``NAV_LAND`` to its point) as the plan
    checked it (:func:`~agrifly.flightplan.ends.end_line`), and the items (0-based, ``first, last``)
    flown along it; None when the file holds no such line (another NAV item between, a loiter or a
    return to launch, is not flown along it)."""
    nav = [k for k, item in enumerate(items) if item.command in NAV]
    if landing:
        found = _landing_items(items)
        if found is None:
            return None
        end, last = found
        ground_end, path_end, flown = items[last].xyz, items[end].xyz, (end + 1, last)
    else:
        if len(nav) < 2 or items[nav[0]].command != it.NAV_TAKEOFF:
            return None
        end = nav[1]
        ground_end, path_end, flown = home, items[end].xyz, (nav[0], end)
    if terrain is None or items[end].command != it.NAV_WAYPOINT or path_end is None:
        return None
    d = np.array([ground_end[0] - path_end[0], ground_end[1] - path_end[1]], float)
    run = float(np.hypot(*d))
    end_z = float(height_beyond(terrain, np.array([ground_end[0]]), np.array([ground_end[1]]))[0][0])
    if not run > 0 or not path_end[2] > end_z:
        return None
    line = end_line(terrain, hazards, plan_margin_m, path_end, d / run, math.atan((path_end[2] - end_z) / run), run,
                    end_z)
    return line, flown


def required_clearance(cols, items, home, terrain, hazards, margin_m: float, tracking_m: float) -> np.ndarray:
    """The clearance (m) each sample of a flight must keep: the margin ``margin_m``; from the take-off
    until the first waypoint is reached, and from the last waypoint on to the touchdown, what the
    planned line keeps there less the tracking allowance (a flight within the allowance of its plan
    keeps it), at the sample's distance along the planned line from its ground end, and never more
    than the margin.  What the planned line keeps is its clearance, at least the rule the plan's check
    holds it to (:class:`~agrifly.flightplan.ends.EndLine`, at the plan's margin ``margin_m +
    tracking_m``: a plan that breaks the rule does not lower what its flight must keep): beyond where
    the line first clears the plan's margin that is the margin itself; short of it the line's own
    clearance, at least a share of its height above its ground end.  Where the file holds no line to
    measure along, the flight's own first (on a landing, last) sample at the margin is taken for the
    boundary, over the take-off (landing and flare) phase."""
    phase, clearance, item = cols["phase"], cols["clearance_m"], cols["item"] - 1
    need = np.full(phase.shape, float(margin_m))
    for landing, phased in ((False, phase == "takeoff"), (True, (phase == "land") | (phase == "flare"))):
        found = _end_line(items, home, terrain, hazards, margin_m + tracking_m, landing)
        if found is None:
            idx = np.flatnonzero(phased)
            k = first_clear(clearance[idx][::-1] if landing else clearance[idx], margin_m)
            exempt = idx if k is None else (idx[idx.size - k:] if landing else idx[:k])
            need[exempt] = -np.inf
            continue
        line, (first, last) = found
        idx = np.flatnonzero((item >= first) & (item <= last))
        along = line.along(cols["x"][idx], cols["y"][idx])
        kept = np.maximum(line.at(line.clearance_m, along), line.at(line.required_m, along))
        need[idx] = np.minimum(kept - tracking_m, margin_m)
    return need


def _landing_items(items) -> tuple[int, int] | None:
    """``(approach, land)``: the indices of the mission's last located ``NAV_LAND`` and of the NAV item before it,
    the glide's top; None without one."""
    nav = [k for k, item in enumerate(items) if item.command in NAV]
    land = [j for j, k in enumerate(nav) if items[k].command == it.NAV_LAND]
    if not land or not land[-1] or items[nav[land[-1]]].xyz is None:
        return None
    return nav[land[-1] - 1], nav[land[-1]]


def _approach_not_above(items, ground) -> str:
    """The reason a landing cannot be flown as planned where the waypoint before ``NAV_LAND`` (:func:`_landing_items`)
    is not above the ground at the land point (``ground(x, y)``, local m): there is no glide to fly down, nor one to
    judge the flight by (a file agrifly writes always has one); "" otherwise."""
    found = _landing_items(items)
    if found is None:
        return ""
    before, land = (items[k] for k in found)
    if before.command != it.NAV_WAYPOINT or before.xyz is None or before.xyz[2] > float(ground(*land.xyz[:2])):
        return ""
    return (f"its landing's approach waypoint ({before.xyz[0]:.0f}, {before.xyz[1]:.0f}) is not above the ground at "
            "the land point: no glide to fly or judge")


def _switching(guide, items) -> list[dict]:
    """Each pump switch: where it fired, the waypoint it follows, the distance between."""
    out = []
    for e in guide.events:
        if e.what not in ("pump on", "pump off"):
            continue
        k = e.item - 1
        wp = next((items[j] for j in range(k - 1, -1, -1) if items[j].command in NAV and items[j].xyz is not None), None)
        if wp is None:
            continue
        out.append({"item": e.item, "on": e.what == "pump on", "time_s": e.time_s, "at": [round(e.x, 2), round(e.y, 2)],
                    "waypoint": [round(wp.xyz[0], 2), round(wp.xyz[1], 2)],
                    "error_m": round(math.hypot(e.x - wp.xyz[0], e.y - wp.xyz[1]), 3)})
    return out


def score_mission(cols, guide, items, home, preset, margin_m, xtrack_limit, swath_m, reached, t_limit,
                  ground_local, ceiling_m=None, *, need, tracking_m: float = 0.0,
                  planned_wind=None) -> tuple[dict, bool, str]:
    """``(metrics, flown_ok, reason)`` of a mission's flight (module docstring); ``need`` is each
    sample's required clearance (:func:`required_clearance`); ``planned_wind`` the plan's, whose tailwind
    along the landing lengthened the strip the plan's check held the ground to."""
    n = cols["x"].size
    reasons = []
    auto = cols["phase"] == "auto" if n else np.zeros(0, bool)
    xt = np.abs(cols["cross_track_m"][auto]) if n else np.zeros(0)
    switching = _switching(guide, items)
    events = [{"time_s": e.time_s, "item": e.item, "what": e.what, "at": [round(e.x, 2), round(e.y, 2), round(e.z, 2)]}
              for e in guide.events if "waypoint reached" not in e.what and "started" not in e.what]
    m = {
        "planned_length_m": None,
        "flight_time_s": round(float(cols["time_s"][-1]), 2) if n else 0.0,
        "reached_end": bool(reached),
        "outcome": guide.outcome or ("mission flown to its end" if reached else ""),
        "cross_track_m": {"mean": round(float(xt.mean()), 3) if xt.size else None,
                          "p95": round(_percentile(xt, 95), 3) if xt.size else None,
                          "max": round(float(xt.max()), 3) if xt.size else None},
        "max_bank_deg": round(float(np.abs(cols["bank_deg"]).max()), 2) if n else None,
        "max_pitch_deg": round(float(cols["pitch_deg"].max()), 2) if n else None,
        "min_pitch_deg": round(float(cols["pitch_deg"].min()), 2) if n else None,
        "airspeed_mps": {"min": round(float(cols["airspeed_mps"].min()), 2) if n else None,
                         "max": round(float(cols["airspeed_mps"].max()), 2) if n else None},
        "stall_mps": preset.stall_mps,
        "min_agl_m": None,
        "max_agl_m": None,
        "min_clearance_en_route_m": None,
        "margin_m": margin_m,
        "pump_switches": switching,
        "pump_switch_error_max_m": max((s["error_m"] for s in switching), default=None),
        "spray_time_s": round(float(np.sum(np.diff(cols["time_s"]) * cols["pump"][:-1])), 2) if n > 1 else 0.0,
        "events": events,
        "notes": list(guide.notes),
    }
    if not n:
        return m, False, "the aircraft never reached the mission's first waypoint"
    agl = cols["agl"]
    m["min_agl_m"] = round(float(agl.min()), 3)
    m["touchdown"] = guide.touchdown
    airborne = np.ones(n, bool)
    if guide.touchdown is not None:
        airborne[-1] = False  # the touchdown sample
    contact = any(e.what == "ground contact" for e in guide.events)
    below = airborne & (agl < 0) & (cols["phase"] != "flare")  # a flare ends on the ground
    if contact or below.any():
        i = int(np.argmax(below)) if below.any() else n - 1
        reasons.append(f"flew into the ground at ({cols['x'][i]:.0f}, {cols['y'][i]:.0f}), t = {cols['time_s'][i]:.1f} s, "
                       f"{cols['phase'][i]} phase")
    top, over = over_ceiling(cols, airborne, ceiling_m)
    m["max_agl_m"] = None if top is None else round(top, 3)
    reasons += [over] if over else []
    clear = cols["clearance_m"]
    # held to the whole margin between take-off and landing (the glide's taper had been counted as en route)
    en_route = airborne & (need >= margin_m - 1e-9) & ~np.isin(cols["phase"], ("takeoff", "land", "flare"))
    if en_route.any():
        m["min_clearance_en_route_m"] = round(float(clear[en_route].min()), 3)
    short = np.where(airborne, need - clear, -np.inf)
    if not (contact or below.any()) and short.max() > 1e-6:
        i = int(np.argmax(short))
        where = (f"at ({cols['x'][i]:.0f}, {cols['y'][i]:.0f}), t = {cols['time_s'][i]:.1f} s, "
                 f"{cols['phase'][i]} phase")
        if need[i] >= margin_m - 1e-9:
            reasons.append(f"came within {clear[i]:.1f} m of the ground or an obstacle (margin {margin_m:g} m) {where}")
        else:
            line = "landing glide" if cols["phase"][i] in ("land", "flare") else "take-off climb"
            reasons.append(f"came within {clear[i]:.1f} m of the ground or an obstacle on its {line} {where}, where "
                           f"the planned line keeps {need[i] + tracking_m:.1f} m (short of the margin) and the "
                           f"flight that less the {tracking_m:g} m tracking allowance")
    if cols["outside"].any():
        i = int(np.argmax(cols["outside"]))
        reasons.append(f"left the terrain read at ({cols['x'][i]:.0f}, {cols['y'][i]:.0f})")
    if cols["in_zone"].any():
        i = int(np.argmax(cols["in_zone"]))
        reasons.append(f"entered a no-fly zone's margin at ({cols['x'][i]:.0f}, {cols['y'][i]:.0f}), "
                       f"t = {cols['time_s'][i]:.1f} s")
    p95 = m["cross_track_m"]["p95"]
    if p95 is not None and p95 > xtrack_limit:
        reasons.append(f"95th-percentile cross-track error on the waypoint legs {p95:.1f} m exceeds "
                       f"{xtrack_limit:g} m (max {m['cross_track_m']['max']:.1f} m)")
    if cols["airspeed_mps"].min() < preset.stall_mps:
        reasons.append(f"airspeed fell to {cols['airspeed_mps'].min():.1f} m/s, below the stall speed "
                       f"{preset.stall_mps:g} m/s")
    td = guide.touchdown
    if td is not None:
        tail = 0.0 if planned_wind is None else tailwind_mps(planned_wind, guide.land_heading)
        strip = float_strip_m(guide.cruise, tail)  # the plan's strip, at the mission's cruise
        if td["beyond_land_point_m"] > strip:
            reasons.append(f"floated {td['beyond_land_point_m']:.0f} m past the land point, beyond the {strip:.0f} m "
                           "strip the plan checked")
        elif td["beyond_land_point_m"] < -0.5 * strip:
            reasons.append(f"touched down {-td['beyond_land_point_m']:.0f} m short of the land point")
        if td["beside_line_m"] > xtrack_limit:  # judged along the line only, one 210 m beside it had passed
            reasons.append(f"touched down {td['beside_line_m']:.0f} m beside the landing line, more than the "
                           f"{xtrack_limit:g} m cross-track limit")
        if not td["flared"]:  # a hillside struck on the glide had been called a landing
            reasons.append(f"touched the ground before its flare, {abs(td['beyond_land_point_m']):.0f} m "
                           f"{'short of' if td['beyond_land_point_m'] < 0 else 'beyond'} the land point: the ground "
                           "rose into the glide")
    flat = _approach_not_above(items, ground_local)
    if flat:
        reasons.append(flat)
    worst = m["pump_switch_error_max_m"]
    if worst is not None and worst > swath_m:
        reasons.append(f"a pump switch fired {worst:.1f} m from its waypoint, more than a swath ({swath_m:g} m)")
    if not reached and not (contact or below.any()):  # a crash ends the flight: no time-out to report beside it
        where = guide.items[guide.index].name if guide.index >= 0 else "the start"
        reasons.append(f"did not finish the mission within {t_limit:.0f} s (flying item {guide.index + 1}, {where})")
    return m, not reasons, "; ".join(reasons)
