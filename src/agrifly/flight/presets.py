"""Aircraft that planning and simulation share.

Each preset names a JSBSim model and carries the limits the planner uses
(:class:`~agrifly.flight.aircraft.FixedWing`) and what the autopilot needs to fly it (its
measured trim and energy rates, its roll limit and inner-loop gains; the simulation turns
them into :class:`~agrifly.simulation.autopilot.Gains`).  The limits are taken from the
model's own performance, measured in JSBSim by :func:`agrifly.simulation.performance.measure`
(rerun: ``python benchmarks/aircraft_performance.py``); the figures they rest on are kept
beside them in :attr:`Preset.measured` and checked by the tests against a fresh measurement.

Each preset also says what one sortie can carry and last, where a source gives it, and is None
where none does (agrifly does not guess: ``--tank`` and ``--endurance`` supply them):

* ``tank_l``: the spray liquid the model's mass includes (its limits were measured carrying it);
* ``endurance_s``: the fuel the model starts with over its fuel flow in trimmed cruise
  (:func:`agrifly.simulation.performance.cruise_draw`).  An electric model has no battery
  capacity in its source; its cruise power is measured instead (``measured["cruise_power_w"]``),
  so that a user who knows the pack's energy E (Wh) gives ``--endurance`` as ``60 E / P`` minutes.

Each preset also carries a tracking allowance (``FixedWing.tracking_m``): the height its autopilot,
flying agrifly's mission files in JSBSim, lost against the plan (``benchmarks/tracking.py``);
paths keep it on top of the safety margin.  And a cross-track allowance (``FixedWing.cross_track_m``),
the largest distance it flew beside its legs on the same flights: on a coarse DEM the cells'
maxima are taken that far round every track.

* ``aerosonde`` -- the Aerosonde-class UAV of Beard & McLain's *Small Unmanned Aircraft*
  (2nd ed., Appendix E), written for agrifly as a JSBSim model
  (``simulation/models/aircraft/aerosonde``): 13.5 kg with 2.5 kg of liquid, 2.9 m span,
  cruise 25 m/s.  Swath 20 m (agrifly's default).  Tank 2.5 L (the model's liquid, water's
  density); endurance unknown (the book's 12-cell 44.4 V battery has no stated capacity;
  cruise draws 380 W).
* ``j3cub`` -- JSBSim's stock Piper J-3 Cub (10.7 m span), a full-size light aircraft: a
  reference for what a real airframe does with agrifly's plans, and a stand-in for crewed
  aerial application.  Cruise 30 m/s.  Swath 30 m (a light crop-duster's).  The model flies at
  439 kg (967 lb: 765 lb empty, a 137 lb pilot, 65 lb of fuel); an earlier docstring said
  553 kg, which is not the model's weight.  Endurance 4 h 29 min (65 lb of fuel at the model's
  cruise flow, 6.6 kg/h; not checked against the real aircraft).  No tank: the model carries no
  hopper, and its limits were measured without one (filled to the J-3's 1,220 lb gross weight,
  115 kg more, its full-throttle climb falls from 3.5 to 2.0 deg, ``docs/cover.md``); give
  ``--tank`` and a ``--max-climb`` for the load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import AgriflyInputError
from .aircraft import FixedWing


@dataclass(frozen=True)
class Preset:
    """A simulated aircraft and the limits the planner uses for it.

    Parameters
    ----------
    name, description : str
    model : str
        JSBSim model name.
    own_model : bool
        True when the model ships with agrifly (``simulation/models``), False for JSBSim's
        stock aircraft.
    aircraft : FixedWing
        Planning limits (airspeed, bank, climb, dive, clearance, spray band, swath).
    measured : dict
        The performance figures the limits rest on (see module docstring).
    roll_limit_deg : float
        The autopilot's bank limit (the planning bank stays 15 deg under it).
    inner_loop : dict
        Inner-loop gains that differ from the autopilot's defaults.
    tank_l, endurance_s : float or None
        Spray liquid one sortie carries (L) and flight time at cruise on the fuel carried (s),
        from the sources of the module docstring; None where none gives them.
    """

    name: str
    description: str
    model: str
    own_model: bool
    aircraft: FixedWing
    measured: dict
    roll_limit_deg: float = 45.0
    inner_loop: dict = field(default_factory=dict)
    tank_l: float | None = None
    endurance_s: float | None = None

    @property
    def stall_mps(self) -> float:
        """1-g stall speed measured in the model (m/s, true airspeed at 2,000 m)."""
        return self.measured["stall_mps"]


PRESETS: dict[str, Preset] = {}


def get_aircraft(name: str) -> Preset:
    """The preset called ``name`` (case-insensitive); a clear error naming the choices."""
    key = str(name).strip().lower()
    if key not in PRESETS:
        raise AgriflyInputError(f"unknown aircraft {name!r}; choose one of: {', '.join(PRESETS)}")
    return PRESETS[key]


def aircraft_names() -> list[str]:
    """Names of the aircraft presets."""
    return list(PRESETS)


def limits_from(measured: dict, roll_limit_deg: float) -> dict:
    """The planner's limits from measured performance, with the margins agrifly keeps.

    * climb: 3/4 of the full-throttle climb angle at cruise (TECS keeps a quarter of the
      thrust to correct height and speed errors), rounded down to 0.5 deg;
    * dive: the idle glide angle at cruise (steeper, the aircraft must speed up), rounded down
      to 0.5 deg;
    * bank: 2/3 of the bank held at full throttle, rounded down to 5 deg, and at least 15 deg
      under the autopilot's roll limit (headroom for corrections and wind).
    """
    half_down = lambda v: math.floor(2.0 * v) / 2.0  # noqa: E731
    return {"max_climb_deg": half_down(0.75 * measured["climb_angle_deg"]),
            "max_dive_deg": half_down(measured["glide_angle_deg"]),
            "max_bank_deg": float(min(5.0 * math.floor(measured["bank_held_deg"] * 2.0 / 3.0 / 5.0),
                                      roll_limit_deg - 15.0))}


def _build(name: str, description: str, model: str, own_model: bool, measured: dict, swath_m: float,
           roll_limit_deg: float, tank_l: float | None = None, **inner_loop) -> Preset:
    aircraft = FixedWing(airspeed_mps=measured["airspeed_mps"], swath_m=swath_m, tracking_m=measured.get("tracking_m", 0.0),
                         cross_track_m=measured.get("cross_track_m", 0.0), strip_fall_pct=measured.get("strip_fall_pct"),
                         **limits_from(measured, roll_limit_deg))
    return Preset(name, description, model, own_model, aircraft, measured, roll_limit_deg, inner_loop, tank_l,
                  measured.get("fuel_endurance_s"))


# measured by benchmarks/aircraft_performance.py (JSBSim 1.3.3, 2,000 m above sea level); tracking_m, the
# height the autopilot flying the mission files lost against the plan, by benchmarks/tracking.py
# (docs/tracking-results.md: the largest loss over 29 aerosonde and 16 J-3 Cub flights, steep missions among them,
# rounded up to 0.5 m; 5.5 and 8 m before 2026-12-23, measured on fewer and gentler flights; the aerosonde's 9.5 m
# before 2026-12-24); cross_track_m, the largest cross-track error on the same legs, likewise; the
# cruise draw by agrifly.simulation.performance.cruise_draw (the aerosonde's at the motor file's 44.4 V);
# strip_fall_pct by benchmarks/landing_float.py (docs/from-plan-to-aircraft.md): the steepest fall of the ground
# beyond the land point, in steps of 0.25 %, over which every landing flown (ends 20-120 m up) touched down within
# 90 % of the strip the landing check allows, flown with the parameters agrifly writes into mission.param (since
# 2026-12-24, night: the J-3 Cub's 1.25 % had been measured with the simulation's default parameters, under which
# it floats less; with those it writes, it floated 221-308 m over 1-1.75 % falls, past its 216 m strip; the
# aerosonde's 3 % holds, 5 % measured)
PRESETS["aerosonde"] = _build(
    "aerosonde", "Aerosonde-class UAV (Beard & McLain, Appendix E), 13.5 kg, 25 m/s; agrifly's JSBSim model",
    "aerosonde", True, swath_m=20.0, roll_limit_deg=45.0, tank_l=2.5,
    measured={"airspeed_mps": 25.0, "trim": {"throttle": 0.798, "pitch_deg": 5.74, "elevator": -0.503},
              "climb_full_throttle_mps": 3.761, "climb_angle_deg": 8.65, "sink_idle_mps": 2.015,
              "glide_angle_deg": 4.62, "bank_held_deg": 60.0, "stall_mps": 19.53, "tracking_m": 10.0,
              "cross_track_m": 14.0, "strip_fall_pct": 3.0,
              "cruise_power_w": 380.2},
)
PRESETS["j3cub"] = _build(
    "j3cub", "JSBSim's stock Piper J-3 Cub, 439 kg, 30 m/s; a full-size reference", "J3Cub", False,
    swath_m=30.0, roll_limit_deg=45.0, k_roll=2.0, k_roll_rate=0.3, k_pitch=3.0, k_pitch_rate=0.5,
    measured={"airspeed_mps": 30.0, "trim": {"throttle": 0.648, "pitch_deg": 0.22, "elevator": 0.071},
              "climb_full_throttle_mps": 1.834, "climb_angle_deg": 3.51, "sink_idle_mps": 2.387,
              "glide_angle_deg": 4.56, "bank_held_deg": 40.0, "stall_mps": 20.8, "tracking_m": 10.0,
              "cross_track_m": 11.0, "strip_fall_pct": 0.25,
              "fuel_kg_per_s": 0.0018248, "fuel_endurance_s": 16160.0},
)
