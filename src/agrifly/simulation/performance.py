"""Measure an aircraft model's performance in JSBSim: the figures the presets' limits rest on.

Each measurement flies the model with simple hold loops (the preset's inner-loop gains) at
2,000 m above sea level, the altitude of agrifly's preset maps:

* **trim** at the cruise airspeed: throttle, pitch and elevator that hold level flight;
* **climb** at full throttle holding the cruise airspeed with the elevator;
* **sink** at idle holding the cruise airspeed;
* **bank held**: the largest bank (in 5 degree steps) at which the aircraft, at full
  throttle and cruise airspeed, still does not lose height;
* **stall**: the 1-g stall speed from the largest lift coefficient met while the elevator
  is pulled slowly to its stop at idle;
* **cruise draw** in trimmed flight: a piston engine's fuel flow (kg/s), an electric motor's
  power from the battery (W: the PWM controller's output ``throttle x V_max`` times the
  motor current, controller losses not counted), and the endurance the fuel the model carries
  gives at that flow.

Rerun with ``python benchmarks/aircraft_performance.py``.
"""

from __future__ import annotations

import math

from ..flight.presets import Preset
from .autopilot import InnerLoops
from .flight import FT, _jsbsim
from .presets import gains, models_root

ALTITUDE_M = 2000.0
LB = 0.45359237  # kg per pound


def _start(preset: Preset, v: float, dt: float = 0.01):
    jsbsim = _jsbsim()
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(models_root() if preset.own_model else None)
    fdm.set_debug_level(0)
    fdm.load_model(preset.model)
    fdm.set_dt(dt)
    fdm["ic/lat-geod-deg"] = 25.0
    fdm["ic/long-gc-deg"] = 102.7
    fdm["ic/h-sl-ft"] = ALTITUDE_M / FT
    fdm["ic/terrain-elevation-ft"] = 0.0
    fdm["ic/vt-fps"] = v / FT
    g = gains(preset)
    fdm["ic/alpha-deg"] = g.pitch_trim_deg
    fdm["ic/psi-true-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["fcs/mixture-cmd-norm"] = 1.0
    fdm["fcs/pitch-trim-cmd-norm"] = g.elevator_trim
    fdm["fcs/throttle-cmd-norm"] = g.throttle_trim
    return fdm


def _fly(fdm, preset: Preset, seconds: float, *, throttle=None, v_hold=None, h_hold=None, bank_deg=0.0):
    """Fly with hold loops; return the averages over the last quarter of the flight.

    ``throttle`` fixed (else a PI loop holds ``v_hold`` with the throttle and ``h_hold`` with
    the pitch); with a fixed throttle the pitch holds ``v_hold`` (when given) or ``h_hold``.
    """
    g = gains(preset)
    dt = 0.02
    steps = int(round(dt / fdm.get_delta_t()))
    integ_v = integ_h = 0.0
    inner = InnerLoops(g, dt)
    history = []
    t = 0.0
    while t < seconds:
        v = fdm["velocities/vt-fps"] * FT
        h = fdm["position/h-sl-ft"] * FT
        hdot = -fdm["velocities/v-down-fps"] * FT
        theta, q = fdm["attitude/theta-rad"], fdm["velocities/q-rad_sec"]
        phi, p = fdm["attitude/phi-rad"], fdm["velocities/p-rad_sec"]
        if throttle is None:
            integ_v += (v_hold - v) * dt
            thr = min(1.0, max(0.0, g.throttle_trim + 0.1 * (v_hold - v) + 0.02 * integ_v))
            integ_h += (h_hold - h) * dt
            theta_dem = math.radians(g.pitch_trim_deg) + 0.02 * (h_hold - h) - 0.05 * hdot + 0.002 * integ_h
        else:
            thr = throttle
            if v_hold is not None:
                integ_v += (v_hold - v) * dt
                theta_dem = math.radians(g.pitch_trim_deg) - 0.03 * (v_hold - v) - 0.01 * integ_v
            else:
                integ_h += (h_hold - h) * dt
                theta_dem = math.radians(g.pitch_trim_deg) + 0.02 * (h_hold - h) - 0.05 * hdot + 0.002 * integ_h
        theta_dem = max(-0.5, min(0.5, theta_dem))
        ail, ele, rud = inner.step(math.radians(bank_deg), theta_dem, phi, theta, p, q, fdm["aero/beta-rad"])
        fdm["fcs/aileron-cmd-norm"] = ail
        fdm["fcs/elevator-cmd-norm"] = ele
        fdm["fcs/rudder-cmd-norm"] = rud
        fdm["fcs/throttle-cmd-norm"] = thr
        for _ in range(steps):
            fdm.run()
        t += dt
        row = (t, v, h, hdot, math.degrees(theta), thr, fdm["fcs/elevator-cmd-norm"] + fdm["fcs/pitch-trim-cmd-norm"],
               math.degrees(phi), fdm["aero/alpha-deg"], fdm["propulsion/engine/fuel-flow-rate-pps"],
               _current(fdm))
        history.append(row)
    tail = history[int(0.75 * len(history)):]
    avg = [sum(r[i] for r in tail) / len(tail) for i in range(len(tail[0]))]
    keys = ("t", "airspeed", "h", "hdot", "pitch_deg", "throttle", "elevator", "bank_deg", "alpha_deg", "fuel_pps",
            "current_a")
    return dict(zip(keys, avg))


def _current(fdm) -> float:
    """An electric motor's current (A); 0 for a piston engine, which has none."""
    try:
        return fdm["propulsion/engine/current-amperes"]
    except KeyError:
        return 0.0


def cruise_draw(preset: Preset, v: float | None = None, supply_v: float | None = None) -> dict:
    """What level flight at ``v`` (default cruise) draws, from a 60 s trimmed flight.

    Returns ``fuel_kg_per_s`` and ``fuel_endurance_s`` (the fuel the model starts with over that
    flow; None for an electric model) and ``power_w`` (``throttle x supply_v x current``, the
    battery's output into an ideal PWM controller; None without ``supply_v`` or a motor current).
    """
    v = v or preset.aircraft.airspeed_mps
    fdm = _start(preset, v)
    fuel_lb = fdm["propulsion/total-fuel-lbs"]
    avg = _fly(fdm, preset, 60.0, v_hold=v, h_hold=ALTITUDE_M)
    flow = avg["fuel_pps"] * LB
    return {"fuel_kg_per_s": round(flow, 7),
            "fuel_endurance_s": round(fuel_lb * LB / flow, -1) if flow > 0 else None,
            "power_w": round(avg["throttle"] * supply_v * avg["current_a"], 1) if supply_v and avg["current_a"] else None}


def trim(preset: Preset, v: float | None = None) -> dict:
    """Throttle, pitch (deg), alpha (deg) and elevator of level flight at ``v`` (default cruise)."""
    v = v or preset.aircraft.airspeed_mps
    fdm = _start(preset, v)
    avg = _fly(fdm, preset, 60.0, v_hold=v, h_hold=ALTITUDE_M)
    return {"airspeed_mps": round(avg["airspeed"], 2), "throttle": round(avg["throttle"], 3),
            "pitch_deg": round(avg["pitch_deg"], 2), "alpha_deg": round(avg["alpha_deg"], 2),
            "elevator": round(avg["elevator"], 3)}


def climb_rate(preset: Preset, throttle: float, v: float | None = None, bank_deg: float = 0.0) -> float:
    """Steady climb rate (m/s; negative: sink) at ``throttle`` holding airspeed ``v`` with the pitch."""
    v = v or preset.aircraft.airspeed_mps
    fdm = _start(preset, v)
    avg = _fly(fdm, preset, 40.0, throttle=throttle, v_hold=v, bank_deg=bank_deg)
    return avg["hdot"]


def bank_held(preset: Preset, v: float | None = None) -> float:
    """Largest bank (deg, 5 degree steps) at which full throttle still holds height at airspeed ``v``."""
    best = 0.0
    for bank in range(10, 80, 5):
        if climb_rate(preset, 1.0, v, bank) < 0.0:
            break
        best = float(bank)
    return best


def stall_speed(preset: Preset) -> float:
    """1-g stall speed (m/s true airspeed): ``sqrt(2 W / (rho S C_Lmax))``.

    ``C_Lmax`` is the largest lift coefficient ``L / (qbar S)`` met while the
    elevator is pulled slowly (over 40 s) from trim to full nose-up at idle, wings held level.
    """
    v0 = preset.aircraft.airspeed_mps
    fdm = _start(preset, v0)
    g = gains(preset)
    dt = 0.02
    steps = int(round(dt / fdm.get_delta_t()))
    fdm["fcs/throttle-cmd-norm"] = 0.0
    cl_max = 0.0
    inner = InnerLoops(g, dt)
    for k in range(int(40.0 / dt)):
        f = k * dt / 40.0
        fdm["fcs/elevator-cmd-norm"] = -f * (1.0 + g.elevator_trim)
        ail, _, rud = inner.step(0.0, 0.0, fdm["attitude/phi-rad"], 0.0, fdm["velocities/p-rad_sec"], 0.0,
                                 fdm["aero/beta-rad"])  # wings level; the elevator is pulled by hand
        fdm["fcs/aileron-cmd-norm"] = ail
        fdm["fcs/rudder-cmd-norm"] = rud
        for _ in range(steps):
            fdm.run()
        if fdm["aero/alpha-rad"] > 0:  # JSBSim's C_L^2 (lift over qbar S, squared)
            cl_max = max(cl_max, math.sqrt(fdm["aero/cl-squared"]))
    weight = fdm["inertia/weight-lbs"]
    rho = fdm["atmosphere/rho-slugs_ft3"]
    return math.sqrt(2.0 * weight / (rho * fdm["metrics/Sw-sqft"] * cl_max)) * FT


def measure(preset: Preset) -> dict:
    """Every figure above for ``preset`` at its cruise airspeed."""
    v = preset.aircraft.airspeed_mps
    climb = climb_rate(preset, 1.0, v)
    sink = -climb_rate(preset, 0.0, v)
    return {"airspeed_mps": v, "altitude_m": ALTITUDE_M, "trim": trim(preset, v),
            "climb_full_throttle_mps": round(climb, 3),
            "climb_angle_deg": round(math.degrees(math.asin(max(-1.0, min(1.0, climb / v)))), 2),
            "sink_idle_mps": round(sink, 3),
            "glide_angle_deg": round(math.degrees(math.asin(max(-1.0, min(1.0, sink / v)))), 2),
            "bank_held_deg": bank_held(preset, v), "stall_mps": round(stall_speed(preset), 2)}
