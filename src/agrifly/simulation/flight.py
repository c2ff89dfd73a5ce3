"""Fly a planned path in JSBSim with :mod:`agrifly.simulation.autopilot` and score it.

The loop: JSBSim integrates the aircraft at ``dt`` (default 0.01 s); every ``control_every``
steps (default 2: a 50 Hz autopilot, ArduPilot's navigation rate) the autopilot reads the
state and sets aileron, elevator, rudder and throttle.  Positions go between agrifly's local
metres and JSBSim's geodetic latitude/longitude through the local tangent plane of
:class:`agrifly.geo.GeoReference` both ways.  The ground under the aircraft is given to JSBSim
(``position/terrain-elevation-asl-ft``, 10 times a second) so that its height above ground,
ground effect and contact are the planned terrain's.  Wind enters JSBSim's atmosphere as a
steady north/east wind.

The flight starts ``lead_in_s`` seconds (default 10) before the path's first sample, on the
backward extension of its first tangent at the first sample's height, at the planned
airspeed and heading, in free air (no ground under the lead-in): the autopilot settles the trim there (JSBSim's own trim does not
converge with its brushless-motor model) and the aircraft crosses the first sample in steady
flight.  Only what is flown from the first sample on is scored.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import AgriflyInputError, needs_extra, require_finite
from ..flight.geometry import sortie_cuts
from ..flight.presets import Preset, get_aircraft
from ..flight.vertical import margin_floor
from ..terrain.base import height_beyond, require_terrain
from ..terrain.geo import DEFAULT_ORIGIN, GeoReference
from .autopilot import Autopilot, Gains, State, Track, check_xtrack_limit
from .presets import gains as preset_gains
from .presets import models_root

FT = 0.3048
#: Default tolerances of the verdict: 95th-percentile cross-track error (m).
DEFAULT_XTRACK_LIMIT_M = 10.0


def _jsbsim():
    try:
        import jsbsim  # lazy: the extra sim, loaded when a flight starts
    except ImportError:  # pragma: no cover - depends on the environment
        raise needs_extra("flight simulation needs JSBSim", "sim") from None
    return jsbsim


@dataclass
class Simulation:
    """A flown path: the time series and the figures the verdict rests on.

    Attributes
    ----------
    preset : Preset
    columns : dict of str -> ndarray, each shape (K,)
        ``time_s, x, y, z, agl, airspeed_mps, groundspeed_mps, bank_deg, pitch_deg, throttle,
        cross_track_m, height_error_m, along_m`` at the control rate, from the first sample
        on (the lead-in is not kept); ``lat, lon`` when the terrain is georeferenced.
    metrics : dict
        What ``simulation.json`` holds.
    flown_ok : bool
    reason : str
        Why not flown within tolerance ("" when it was).
    """

    preset: Preset
    path: np.ndarray
    columns: dict
    metrics: dict
    flown_ok: bool
    reason: str
    wall_time_s: float = 0.0
    terrain_name: str = ""
    settings: dict = field(default_factory=dict)

    def summary(self) -> dict:
        return {"aircraft": self.preset.name, "model": self.preset.model, "terrain": self.terrain_name,
                "flown_ok": self.flown_ok, "reason": self.reason, **self.metrics,
                "settings": self.settings, "wall_time_s": round(self.wall_time_s, 3)}


def _heading_compass_deg(dx: float, dy: float) -> float:
    return math.degrees(math.atan2(dx, dy)) % 360.0


def _frame(geo):
    """The tangent-plane reference JSBSim is placed on, and the datum altitude of z = 0."""
    if isinstance(geo, GeoReference):
        return geo
    lat0 = getattr(geo, "lat0", None)
    if lat0 is not None and getattr(geo, "lon0", None) is not None:
        return GeoReference(float(lat0), float(geo.lon0), float(getattr(geo, "alt0", 0.0)))
    if geo is not None:  # a projected DEM: heights are above sea level, placement is nominal
        return GeoReference(DEFAULT_ORIGIN[0], DEFAULT_ORIGIN[1], 0.0)
    return GeoReference(*DEFAULT_ORIGIN)


def simulate(path, terrain=None, *, aircraft="aerosonde", wind=None, geo=None, airspeed_mps: float | None = None,
             gains: Gains | None = None, min_clearance_m: float | None = None, hazards=None,
             xtrack_limit_m: float = DEFAULT_XTRACK_LIMIT_M, lead_in_s: float = 10.0, dt: float = 0.01,
             control_every: int = 2, max_time_s: float | None = None, terrain_name: str = "",
             ceiling_m: float | None = None) -> Simulation:
    """Fly ``path`` in JSBSim with the autopilot and score the flight.

    Parameters
    ----------
    path : array_like, shape (M, 3)
        Planned samples ``x, y, z`` (m, local frame: x east, y north, z above the datum).
    terrain : Terrain, optional
        The ground the plan used; without it heights above ground are not scored.
    aircraft : str or Preset
        ``"aerosonde"`` (default) or ``"j3cub"``, or a :class:`Preset`.
    wind : agrifly.spray.drift.Wind, optional
        Steady wind (speed, direction it blows from).
    geo : GeoReference or ProjectedReference, optional
        Where the local frame is on Earth (JSBSim's air density follows the altitude).
    airspeed_mps : float, optional
        Airspeed to hold (default: the preset's cruise).
    gains : Gains, optional
        Autopilot parameters (default: the preset's).
    min_clearance_m : float, optional
        Height above ground the flight must never go below (default: the preset's clearance).
    hazards : Hazards, optional
        Wires, masts, no-fly zones and a coarse DEM's cell maxima: the clearance is kept above
        them too (:func:`~agrifly.flight.vertical.margin_floor`), and a zone may not be entered.
    xtrack_limit_m : float
        Largest 95th-percentile cross-track error of a flight within tolerance (default 10 m).
    lead_in_s : float
        Seconds flown before the first sample to settle the trim (default 10; not scored).
    dt : float
        JSBSim time step (s, default 0.01).
    control_every : int
        JSBSim steps per autopilot step (default 2: 50 Hz).
    max_time_s : float, optional
        Give up after this much flight (default: twice the path's time at the airspeed + 60 s).
    ceiling_m : float, optional
        Height above the ground the flight may not rise over (:func:`over_ceiling`; default: not judged).

    Returns
    -------
    Simulation
    """
    began = time.perf_counter()
    jsbsim = _jsbsim()
    preset = aircraft if isinstance(aircraft, Preset) else get_aircraft(aircraft)
    path = require_finite("path", path)
    if path.ndim != 2 or path.shape[1] != 3:
        raise AgriflyInputError(f"the path must be an (M, 3) array of x, y, z, got shape {path.shape}")
    gains = gains or preset_gains(preset)
    v_air = float(require_finite("the airspeed", airspeed_mps if airspeed_mps is not None else preset.aircraft.airspeed_mps))
    if not v_air > preset.stall_mps:
        raise AgriflyInputError(f"the airspeed {v_air:g} m/s is not above the {preset.name}'s stall speed "
                                f"{preset.stall_mps:g} m/s")
    clearance = preset.aircraft.min_clearance_m if min_clearance_m is None else float(min_clearance_m)
    if not (math.isfinite(clearance) and clearance >= 0):  # a NaN or negative one had judged nothing
        raise AgriflyInputError(f"the clearance must be a number >= 0 m, got {min_clearance_m!r}")
    check_xtrack_limit(xtrack_limit_m)
    if ceiling_m is not None and not float(require_finite("the ceiling", ceiling_m)) > clearance:
        raise AgriflyInputError(f"the ceiling must be a height above ground over the clearance {clearance:g} m, "
                                f"got {ceiling_m:g}")
    for name, v in (("dt", dt), ("lead_in_s", lead_in_s), ("max_time_s", 1.0 if max_time_s is None else max_time_s)):
        require_finite(name, v)  # a number: "0.01" had failed in the comparison below with a TypeError
    if (isinstance(control_every, bool) or not isinstance(control_every, (int, np.integer)) or control_every < 1
            or not dt > 0 or not lead_in_s >= 0 or (max_time_s is not None and not max_time_s > 0)):
        raise AgriflyInputError("dt must be > 0 s, control_every a whole number >= 1, lead_in_s >= 0 s and "
                                "max_time_s > 0 s")
    track = Track(path)
    if terrain is not None:
        require_terrain(terrain)
        terrain.bounds.reached(track.path[:, 0], track.path[:, 1], "the path")
    frame = _frame(geo)
    t_limit = max_time_s if max_time_s is not None else lead_in_s + 2.0 * track.length / v_air + 60.0

    p0, p1 = track.path[0], track.path[1]
    ux, uy = (p1[0] - p0[0]), (p1[1] - p0[1])
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    back = v_air * lead_in_s
    fdm = _aircraft_at(jsbsim, preset, frame, gains, wind, dt, (p0[0] - ux * back, p0[1] - uy * back, p0[2]),
                       _heading_compass_deg(ux, uy), v_air)
    control_dt = dt * control_every
    pilot = Autopilot(track, v_air, gains, control_dt)
    rows, reached = _fly(fdm, pilot, pilot.guide, frame, _ground(terrain, frame), t_limit, dt, control_every)
    data = np.array(rows, dtype=float).reshape(-1, 12)
    names = ("time_s", "x", "y", "z", "airspeed_mps", "groundspeed_mps", "bank_rad", "pitch_rad", "throttle",
             "cross_track_m", "height_error_m", "along_m")
    cols = {n: data[:, i] for i, n in enumerate(names)}
    if len(data):
        cols["time_s"] = cols["time_s"] - cols["time_s"][0]
    cols["bank_deg"] = np.degrees(cols.pop("bank_rad"))
    cols["pitch_deg"] = np.degrees(cols.pop("pitch_rad"))
    if terrain is not None and len(data):  # the ground beyond the map where it is known, as a mission's flight reads it
        ground, known = height_beyond(terrain, cols["x"], cols["y"])
        _judged_columns(cols, ground, clearance, hazards)
        cols["outside"] = ~known
    if geo is not None and len(data) and hasattr(geo, "to_geo"):
        cols["lat"], cols["lon"] = (np.asarray(v, dtype=float) for v in geo.to_geo(cols["x"], cols["y"]))
    metrics, ok, reason = _score(cols, track, preset, v_air, clearance, xtrack_limit_m, reached, t_limit, ceiling_m)
    settings = {"airspeed_mps": v_air, "l1_period_s": gains.l1_period_s, "l1_damping": gains.l1_damping,
                "roll_limit_deg": gains.roll_limit_deg, "tecs_time_const_s": gains.tecs_time_const_s,
                "dt_s": dt, "control_hz": round(1.0 / control_dt, 6), "lead_in_s": lead_in_s,
                "wind": None if wind is None else wind.to_dict(), "min_clearance_m": clearance,
                "xtrack_limit_m": xtrack_limit_m, "jsbsim_version": jsbsim.__version__}
    return Simulation(preset, track.path, cols, metrics, ok, reason, time.perf_counter() - began,
                      terrain_name or getattr(terrain, "name", ""), settings)


def _aircraft_at(jsbsim, preset, frame, gains, wind, dt, xyz, heading_deg, v_air):
    """A JSBSim aircraft of ``preset`` in level flight at ``xyz`` (local m), heading ``heading_deg``
    (compass), airspeed ``v_air``, in free air (the terrain 1,000 m below), engine running, trimmed
    by the autopilot's trim."""
    jsbsim.FGJSBBase().debug_lvl = 0  # no banner on stdout
    fdm = jsbsim.FGFDMExec(models_root() if preset.own_model else None)
    fdm.set_debug_level(0)
    if not fdm.load_model(preset.model):  # pragma: no cover - shipped models load
        raise RuntimeError(f"JSBSim could not load the model {preset.model!r}")
    fdm.set_dt(dt)
    x0, y0, z0 = xyz
    lat0, lon0 = frame.to_geo(x0, y0)
    fdm["ic/lat-geod-deg"] = float(lat0)
    fdm["ic/long-gc-deg"] = float(lon0)
    fdm["ic/h-sl-ft"] = float(frame.amsl(z0)) / FT
    fdm["ic/terrain-elevation-ft"] = (frame.amsl(z0) - 1000.0) / FT
    fdm["ic/psi-true-deg"] = heading_deg
    fdm["ic/vt-fps"] = v_air / FT
    fdm["ic/alpha-deg"] = gains.pitch_trim_deg
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()
    if wind is not None:  # after run_ic, which resets the atmosphere; NED: the velocity of the air
        we, wn = (float(v) for v in wind.velocity)
        fdm["atmosphere/wind-north-fps"] = wn / FT
        fdm["atmosphere/wind-east-fps"] = we / FT
    fdm["propulsion/set-running"] = -1
    fdm["fcs/mixture-cmd-norm"] = 1.0
    fdm["fcs/pitch-trim-cmd-norm"] = gains.elevator_trim
    fdm["fcs/throttle-cmd-norm"] = gains.throttle_trim
    return fdm


def _fly(fdm, pilot, guide, frame, ground, t_limit, dt, control_every, extra=None):
    """The control loop: ``(rows, reached)``.  Each row is ``time, x, y, z, airspeed, groundspeed,
    bank, pitch, throttle, cross-track, height error, along`` (+ ``extra(guide)``), logged once the
    guide is ``scored``; the ground is given to JSBSim 10 times a second from then on (free air
    before); the flight ends when the guide is ``done``, or at the ground (``guide.touched_down``
    when the guide has one, else a crash)."""
    pm = fdm.get_property_manager()
    node = lambda name: pm.get_node(name, False)  # noqa: E731
    n_lat, n_lon, n_h = node("position/lat-geod-deg"), node("position/long-gc-deg"), node("position/h-sl-ft")
    n_vn, n_ve, n_vd = node("velocities/v-north-fps"), node("velocities/v-east-fps"), node("velocities/v-down-fps")
    n_vt, n_phi, n_theta = node("velocities/vt-fps"), node("attitude/phi-rad"), node("attitude/theta-rad")
    n_p, n_q, n_beta = node("velocities/p-rad_sec"), node("velocities/q-rad_sec"), node("aero/beta-rad")
    n_ail, n_ele, n_rud = node("fcs/aileron-cmd-norm"), node("fcs/elevator-cmd-norm"), node("fcs/rudder-cmd-norm")
    n_thr, n_terrain = node("fcs/throttle-cmd-norm"), node("position/terrain-elevation-asl-ft")
    east_per_deg, north_per_deg = frame.metres_per_degree
    la0, lo0, alt0 = frame.lat0, frame.lon0, frame.alt0
    touch = getattr(guide, "touched_down", None)
    n_contact = node("forces/fbz-gear-lbs")  # the ground's reaction on any contact point (gear or structure)
    rows = []
    t = 0.0
    k = 0
    control_dt = dt * control_every
    reached = False
    while t < t_limit:
        x = (n_lon.get_double_value() - lo0) * east_per_deg
        y = (n_lat.get_double_value() - la0) * north_per_deg
        z = n_h.get_double_value() * FT - alt0
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            break  # the flight model diverged (a tumble after a stall): the flight ends, short of its end
        crashed = False
        if k % 5 == 0:
            if guide.scored:
                h_ground = ground(x, y)
                n_terrain.set_double_value(h_ground / FT)
                crashed = z + alt0 < h_ground  # the impact is logged, then the flight ends
            else:  # the lead-in is flown in free air: it may cross ground the plan never flies over
                n_terrain.set_double_value((z + alt0 - 1000.0) / FT)
        if touch is not None and guide.scored and n_contact.get_double_value() != 0.0:
            crashed = True  # a mission's flight ends at its first contact: a touchdown, or a crash
        st = State(x, y, z, n_vn.get_double_value() * FT, n_ve.get_double_value() * FT,
                   n_vd.get_double_value() * FT, n_vt.get_double_value() * FT, n_phi.get_double_value(),
                   n_theta.get_double_value(), n_p.get_double_value(), n_q.get_double_value(),
                   n_beta.get_double_value())
        ail, ele, rud, thr = pilot.step(st)
        if guide.scored:
            row = (t, x, y, z, st.airspeed, math.hypot(st.vn, st.ve), st.phi, st.theta, thr,
                   pilot.cross, z - pilot.z_dem, pilot.s)
            rows.append(row if extra is None else row + extra(guide))
        if crashed:
            if touch is not None:
                touch(x, y, -st.vd)
                reached = guide.done
            break
        if guide.done:
            reached = True
            break
        n_ail.set_double_value(ail)
        n_ele.set_double_value(ele)
        n_rud.set_double_value(rud)
        n_thr.set_double_value(thr)
        for _ in range(control_every):
            fdm.run()
        t += control_dt
        k += 1
    return rows, reached


def _ground(terrain, frame):
    """``ground(x, y)`` -> terrain height above sea level (m), beyond the map where it is known (a preset's closed
    form; a grid's edge beyond it), as a mission's flight reads it; far below without terrain."""
    if terrain is None:
        return lambda x, y: frame.alt0 - 10000.0  # far below: no contact, no ground effect
    def ground(x, y):
        return float(height_beyond(terrain, np.array([x]), np.array([y]))[0][0]) + frame.alt0

    return ground


def _judged_columns(cols: dict, ground, margin_m: float, hazards) -> None:
    """A flight's ``agl``, ``clearance_m`` (above the ground or what the hazards require, whichever
    is higher: what the margin is compared with, :func:`~agrifly.flight.vertical.margin_floor`) and
    ``in_zone`` columns, added to ``cols``."""
    x, y, z = cols["x"], cols["y"], cols["z"]
    cols["agl"] = z - ground
    if hazards is not None and hazards.high_ground is not None:  # where the aircraft is, not a cross-track off it
        hazards = replace(hazards, high_ground=hazards.high_ground.at_point())
    cols["clearance_m"] = z - margin_floor(x, y, ground, margin_m, hazards) + margin_m
    cols["in_zone"] = ((hazards.zone_depth(x, y) > 0) if hazards is not None and hazards.zones
                       else np.zeros(x.shape, bool))


def _percentile(values: np.ndarray, q: float) -> float:
    return float(np.percentile(values, q)) if values.size else float("nan")


def judged_ceiling_m(aircraft) -> float:
    """The height above the ground a flight of a plan for ``aircraft`` may not rise over: the plan's
    ceiling plus the tracking allowance the flight may also use below the margin."""
    return aircraft.max_agl_m + aircraft.tracking_m


def over_ceiling(cols: dict, judged: np.ndarray, ceiling_m: float | None) -> tuple[float | None, str]:
    """``(highest height above the ground flown on the samples judged, why it is over the ceiling)``.

    ``ceiling_m`` is the plan's ceiling plus its tracking allowance (the height error the
    autopilot may make against a path planned up to the ceiling, as it may below the margin);
    None judges nothing, "" is within it."""
    if not judged.any():
        return None, ""
    agl = cols["agl"][judged]
    top = float(agl.max())
    if ceiling_m is None or top <= ceiling_m + 1e-6:
        return top, ""
    i = int(np.flatnonzero(judged)[int(np.argmax(agl))])
    where = f", {cols['phase'][i]} phase" if "phase" in cols else ""
    return top, (f"rose to {top:.1f} m above the ground, over the {ceiling_m:g} m the plan's ceiling and tracking "
                 f"allowance leave, at ({cols['x'][i]:.0f}, {cols['y'][i]:.0f}), t = {cols['time_s'][i]:.1f} s{where}")


def _score(cols, track, preset, v_air, clearance, xtrack_limit, reached, t_limit, ceiling_m=None):
    """(metrics, flown_ok, reason) of a flight."""
    xt = np.abs(cols["cross_track_m"])
    he = cols["height_error_m"]
    reasons = []
    m = {
        "planned_length_m": round(track.length, 2),
        "flight_time_s": round(float(cols["time_s"][-1]) if xt.size else 0.0, 2),
        "reached_end": bool(reached),
        "cross_track_m": {"mean": round(float(xt.mean()), 3) if xt.size else None,
                          "p95": round(_percentile(xt, 95), 3) if xt.size else None,
                          "max": round(float(xt.max()), 3) if xt.size else None},
        "height_error_m": {"mean": round(float(he.mean()), 3) if he.size else None,
                           "p95_abs": round(_percentile(np.abs(he), 95), 3) if he.size else None,
                           "max_abs": round(float(np.abs(he).max()), 3) if he.size else None},
        "max_bank_deg": round(float(np.abs(cols["bank_deg"]).max()), 2) if xt.size else None,
        "max_pitch_deg": round(float(cols["pitch_deg"].max()), 2) if xt.size else None,
        "min_pitch_deg": round(float(cols["pitch_deg"].min()), 2) if xt.size else None,
        "airspeed_mps": {"min": round(float(cols["airspeed_mps"].min()), 2) if xt.size else None,
                         "max": round(float(cols["airspeed_mps"].max()), 2) if xt.size else None},
        "stall_mps": preset.stall_mps,
        "min_agl_m": None,
        "max_agl_m": None,
    }
    if not xt.size:
        return m, False, "the aircraft never reached the path's first sample"
    crashed = "agl" in cols and cols["agl"].min() < 0  # the flight ended there: no time-out to report beside it
    if "agl" in cols:
        agl = cols["agl"]
        m["min_agl_m"] = round(float(agl.min()), 3)
        top, over = over_ceiling(cols, np.ones(agl.size, bool), ceiling_m)
        m["max_agl_m"] = round(top, 3)
        reasons += [over] if over else []
        if crashed:
            i = int(np.argmax(agl < 0))
            reasons.append(f"flew into the ground {cols['along_m'][i]:.0f} m along the path "
                           f"(t = {cols['time_s'][i]:.1f} s)")
        elif cols["clearance_m"].min() < clearance - 1e-6:
            i = int(np.argmin(cols["clearance_m"]))
            reasons.append(f"went down to {cols['clearance_m'][i]:.1f} m above the ground or an obstacle (clearance "
                           f"{clearance:g} m) {cols['along_m'][i]:.0f} m along the path")
        if cols["in_zone"].any():
            i = int(np.argmax(cols["in_zone"]))
            reasons.append(f"entered a no-fly zone {cols['along_m'][i]:.0f} m along the path")
        if cols["outside"].any():
            i = int(np.argmax(cols["outside"]))
            reasons.append(f"left the terrain read {cols['along_m'][i]:.0f} m along the path (the ground beyond it is "
                           "not known)")
    p95 = m["cross_track_m"]["p95"]
    if p95 > xtrack_limit:
        reasons.append(f"95th-percentile cross-track error {p95:.1f} m exceeds {xtrack_limit:g} m "
                       f"(max {m['cross_track_m']['max']:.1f} m)")
    if cols["airspeed_mps"].min() < preset.stall_mps:
        reasons.append(f"airspeed fell to {cols['airspeed_mps'].min():.1f} m/s, below the stall speed "
                       f"{preset.stall_mps:g} m/s")
    if not reached and not crashed:
        reasons.append(f"did not reach the end of the path within {t_limit:.0f} s")
    return m, not reasons, "; ".join(reasons)


def simulate_sorties(path, sortie, terrain=None, **kwargs) -> list[Simulation]:
    """Fly each sortie of a mission (consecutive samples with the same ``sortie`` number) on its own.

    A tank mission lands to refill between sorties; each is flown from its first sample.
    Keyword arguments are those of :func:`simulate`.
    """
    path = np.asarray(path, dtype=float)
    return [simulate(part, terrain, **kwargs) for part in np.split(path, sortie_cuts(sortie)) if len(part) >= 2]


def _legs(cols) -> np.ndarray:
    """The samples a flight's cross-track figures are taken over: a mission's waypoint legs (its ``auto`` phase; the
    take-off's samples, logged at 0, had lowered a tank mission's pooled figures), a path's every sample."""
    return cols["phase"] == "auto" if "phase" in cols else np.ones(len(cols["cross_track_m"]), bool)


def mission_summary(sims: list[Simulation]) -> dict:
    """One ``simulation.json`` for one or several sorties: the verdict of all, each sortie's figures."""
    first = sims[0].summary()
    if len(sims) == 1:
        return first
    reasons = [f"sortie {i + 1}: {s.reason}" for i, s in enumerate(sims) if not s.flown_ok]
    xt = np.concatenate([np.abs(s.columns["cross_track_m"][_legs(s.columns)]) for s in sims])
    agl = [s.metrics["min_agl_m"] for s in sims if s.metrics["min_agl_m"] is not None]
    top = [s.metrics["max_agl_m"] for s in sims if s.metrics.get("max_agl_m") is not None]
    clear = [s.metrics["min_clearance_en_route_m"] for s in sims if s.metrics.get("min_clearance_en_route_m") is not None]
    return {"aircraft": first["aircraft"], "model": first["model"], "terrain": first["terrain"],
            "flown_ok": not reasons, "reason": "; ".join(reasons),
            "flight_time_s": round(sum(s.metrics["flight_time_s"] for s in sims), 2),
            "cross_track_m": {"mean": round(float(xt.mean()), 3), "p95": round(float(np.percentile(xt, 95)), 3),
                              "max": round(float(xt.max()), 3)},
            "min_agl_m": min(agl) if agl else None, "max_agl_m": max(top) if top else None,
            **({"min_clearance_en_route_m": min(c for c in clear)} if clear else {}),
            "outcome": "; ".join(f"sortie {i + 1}: {s.metrics['outcome']}" for i, s in enumerate(sims)
                                 if s.metrics.get("outcome")),
            "max_bank_deg": max(s.metrics["max_bank_deg"] for s in sims),
            "sorties": [s.summary() for s in sims], "settings": first["settings"],
            "wall_time_s": round(sum(s.wall_time_s for s in sims), 3)}


def fly_mission(spec, path, sortie=None, aircraft: str | Preset = "aerosonde", **kwargs) -> list[Simulation]:
    """Fly a planned mission of ``spec`` (a :class:`~agrifly.spec.MissionSpec`) sortie by sortie
    (:func:`simulate_sorties`): its terrain, georeference and wind, the planned airspeed, the
    aircraft's own clearance as the floor of the verdict and its ceiling plus tracking allowance as
    the top (:func:`judged_ceiling_m`).  ``kwargs`` go to :func:`simulate`."""
    site, ac = spec.site, spec.aircraft
    kwargs.setdefault("ceiling_m", judged_ceiling_m(ac))
    return simulate_sorties(path, sortie, site.terrain, aircraft=aircraft, wind=spec.weather.wind, geo=site.geo,
                            airspeed_mps=ac.airspeed_mps, min_clearance_m=ac.min_clearance_m,
                            terrain_name=site.name, **kwargs)
