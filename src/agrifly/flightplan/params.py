"""``mission.param``: the ArduPlane parameters a flight plan assumes, each with the reason.

Names are ArduPlane 4.5's and later (``ROLL_LIMIT_DEG``, ``AIRSPEED_CRUISE``, ``RTL_ALTITUDE``
in metres; earlier firmware calls them ``LIM_ROLL_CD``, ``TRIM_ARSPD_CM``, ``ALT_HOLD_RTL`` in
centi-units), and the least altitude change sloped under both its names, ``ALT_SLOPE_MIN`` and
``GLIDE_SLOPE_MIN`` (renamed in 2025, after 4.5: each firmware takes the one it knows):
``docs/from-plan-to-aircraft.md`` says which values a user must keep and which are the
airframe's to tune.
"""

from __future__ import annotations

import math
import warnings

from . import items as it

#: ArduPlane's parameters agrifly writes or its simulation reads: name -> (the firmware's default, the old
#: name, the old name's scale); from ArduPlane 4.5's ``Parameters.cpp``, ``AP_L1_Control.cpp``,
#: ``AP_Landing.cpp``, ``AP_TECS.cpp`` and ``AP_Rally.cpp`` (docs/autopilots.md).  The one place these defaults stand.
ARDUPLANE = {
    "WP_RADIUS": (90.0, None, 1.0),
    "WP_LOITER_RAD": (60.0, None, 1.0),
    "RTL_RADIUS": (0.0, None, 1.0),
    "RTL_ALTITUDE": (100.0, "ALT_HOLD_RTL", 0.01),
    "RTL_AUTOLAND": (0.0, None, 1.0),
    "RALLY_LIMIT_KM": (5.0, None, 1.0),
    "RALLY_INCL_HOME": (0.0, None, 1.0),
    "ALT_SLOPE_MIN": (15.0, "GLIDE_SLOPE_MIN", 1.0),
    "ALT_SLOPE_MAXHGT": (5.0, "GLIDE_SLOPE_THR", 1.0),
    "AIRSPEED_CRUISE": (None, "TRIM_ARSPD_CM", 0.01),
    "AIRSPEED_MIN": (None, "ARSPD_FBW_MIN", 1.0),
    "AIRSPEED_MAX": (None, "ARSPD_FBW_MAX", 1.0),
    "NAVL1_PERIOD": (17.0, None, 1.0),
    "NAVL1_DAMPING": (0.75, None, 1.0),
    "ROLL_LIMIT_DEG": (None, "LIM_ROLL_CD", 0.01),
    "LAND_FLARE_ALT": (3.0, None, 1.0),
    "TECS_CLMB_MAX": (None, None, 1.0),  # the firmware's 5 m/s; unset, the simulation flies the preset's own
    "TECS_SINK_MAX": (None, None, 1.0),
    "TECS_LAND_SINK": (0.25, None, 1.0),
    "TECS_LAND_ARSPD": (-1.0, None, 1.0),
    "LEVEL_ROLL_LIMIT": (5.0, None, 1.0),
    "TKOFF_LVL_ALT": (10.0, None, 1.0),
}

#: ArduPlane's default functions of its first four servo outputs (``set_default_function`` in ArduPlane/Parameters.cpp).
_FLIGHT_OUTPUTS = {1: "aileron", 2: "elevator", 3: "throttle", 4: "rudder"}

def rtl_loiter_radius(params) -> float:
    """The radius (m, signed: negative circles counter-clockwise) ArduPlane's RTL circles home or a rally point
    at, from parameter values by name (a ``mission.param``'s, or the navigator's): ``RTL_RADIUS``, else
    ``WP_LOITER_RAD`` (``ModeRTL::navigate``), else its default."""
    def value(name):
        try:
            return params[name]
        except KeyError:
            return None
    return float(value("RTL_RADIUS") or value("WP_LOITER_RAD") or ARDUPLANE["WP_LOITER_RAD"][0])


#: The least AIRSPEED_MIN ArduPlane arms with (m/s; AP_Arming_Plane.cpp, MIN_AIRSPEED_MIN).
MIN_AIRSPEED_MIN = 5

#: ArduPlane's L1 navigation defaults (NAVL1_PERIOD, NAVL1_DAMPING).
L1_PERIOD_S = ARDUPLANE["NAVL1_PERIOD"][0]
L1_DAMPING = ARDUPLANE["NAVL1_DAMPING"][0]


def _up(v: float, step: float = 0.1) -> float:
    return round(math.ceil(v / step - 1e-9) * step, 3)


#: The steady offset (m) of a turn at the least radius flown as waypoint legs the period is chosen for.
L1_TURN_OFFSET_M = 7.0
#: The shortest period written (s).
L1_PERIOD_MIN_S = 5.0


def l1_period(aircraft) -> float:
    """``NAVL1_PERIOD`` (s, to 0.1 s) for an aircraft's turns: the period at which a turn of its
    least radius, flown as waypoint legs, settles :data:`L1_TURN_OFFSET_M` outside the plan; at
    most ArduPlane's default 17 s.

    On a turn flown as short legs ArduPlane's L1 law aims along the current leg, not along the
    curve, and the aircraft turns only once it is off the leg by ``e``: the lateral acceleration
    ``4 damping^2 V^2 sin(eta) / L1`` with ``sin(eta) = e / L1`` must equal ``V^2 / R``, so
    ``e = L1^2 / (4 damping^2 R)``.  With the default 17 s (``L1 = 4 V``) a 25 m/s aircraft's
    110 m turn is flown 40 m wide; ``L1 = sqrt(4 damping^2 R e)`` keeps it to ``e``.
    ``docs/from-plan-to-aircraft.md`` says what a shorter period asks of the airframe.
    """
    l1 = math.sqrt(4.0 * L1_DAMPING ** 2 * aircraft.r_min_m * L1_TURN_OFFSET_M)
    period = math.pi * l1 / (L1_DAMPING * aircraft.airspeed_mps)
    return round(min(L1_PERIOD_S, max(L1_PERIOD_MIN_S, period)), 1)


def roll_limit_deg(aircraft) -> float:
    """The autopilot's bank limit the mission assumes (``ROLL_LIMIT_DEG``): the plan's bank and 15 deg
    more for corrections, at most 65 deg."""
    return float(min(aircraft.max_bank_deg + 15.0, 65.0))


def ardupilot_params(spec, plan, rtl_altitude_m: float | None, rtl_radius_m: float,
                     rally: bool = False) -> list[tuple[str, float, str]]:
    """``[(name, value, why)]`` of ``mission.param`` for a flight plan (module docstring)."""
    ac, fp = spec.air_aircraft, spec.flight_plan  # the autopilot's limits are to the air
    v = ac.airspeed_mps
    out = [
        ("AIRSPEED_CRUISE", round(v, 2), "the planned airspeed (m/s); DO_CHANGE_SPEED sets it too"),
        # whole m/s: both are AP_Int16 (AP_FixedWing.h), 19.5 would load as 19; and at least the 5 m/s
        # AP_Arming_Plane refuses to arm below (MIN_AIRSPEED_MIN)
        ("AIRSPEED_MIN", float(max(math.floor(0.8 * v), MIN_AIRSPEED_MIN)),
         "below the planned airspeed, so that DO_CHANGE_SPEED is obeyed (whole m/s, at least 5: ArduPlane's arming "
         "check)"),
        ("AIRSPEED_MAX", float(math.ceil(1.3 * v)), "above the planned airspeed, so that DO_CHANGE_SPEED is obeyed "
                                                    "(whole m/s)"),
        ("ROLL_LIMIT_DEG", roll_limit_deg(ac),
         f"the plan turns at up to {ac.max_bank_deg:g} deg of bank; 15 deg more for corrections"),
        ("NAVL1_PERIOD", l1_period(ac), f"keep it: a {ac.r_min_m:.0f} m turn flown as waypoint legs settles "
                                        f"{L1_TURN_OFFSET_M:g} m outside the plan (17 s: much wider)"),
        ("NAVL1_DAMPING", L1_DAMPING, "ArduPlane's default"),
        ("WP_RADIUS", 90.0, f"not used: every waypoint carries its own acceptance radius ({fp.acceptance_m:g} m)"),
        ("WP_MAX_RADIUS", 0.0, "keep 0: a waypoint is passed at its finish line"),
        ("TECS_CLMB_MAX", _up(v * math.sin(ac.max_climb_rad)),
         f"the plan climbs at up to {ac.max_climb_deg:g} deg at {v:g} m/s"),
        ("TECS_SINK_MAX", _up(v * math.sin(ac.max_dive_rad)),
         f"the plan descends at up to {ac.max_dive_deg:g} deg at {v:g} m/s"),
        ("ALT_SLOPE_MIN", 1.0, "altitude slopes on every leg that changes by 1 m or more, as planned"),
        ("GLIDE_SLOPE_MIN", 1.0, "the same under its name before 2025 (ArduPilot cf68e52a99): firmware of either "
                                 "age takes the one it has and leaves the other unknown"),
        ("ALT_SLOPE_MAXHGT", 5.0, "ArduPlane's default"),
    ]
    kind, number = fp.pump
    if kind == "servo" and number in _FLIGHT_OUTPUTS:  # SERVOn_FUNCTION 0 would take it from the autopilot
        warnings.warn(f"the pump on servo output {number}: ArduPlane's default for it is the {_FLIGHT_OUTPUTS[number]} "
                      f"(ArduPlane/Parameters.cpp), and mission.param sets SERVO{number}_FUNCTION 0; check the "
                      "aircraft's outputs before loading it")
    if kind == "servo":
        on, off = fp.pump_pwm
        out += [(f"SERVO{number}_FUNCTION", 0.0, "the pump's output, driven by DO_SET_SERVO in the mission"),
                (f"SERVO{number}_MIN", float(min(on, off)), "the pump's PWM range"),
                (f"SERVO{number}_MAX", float(max(on, off)), "the pump's PWM range")]
    else:
        out += [(f"RELAY{number}_FUNCTION", 1.0, "the pump's relay, driven by DO_SET_RELAY; set its RELAY"
                                                 f"{number}_PIN to the pin it is wired to")]
    commands = {item.command for s in plan.sorties for item in s.items}
    if it.DO_LAND_START in commands:
        out += [("RTL_AUTOLAND", 2.0, "the mission has DO_LAND_START: ArduPlane refuses to arm with 0; 2 lands at "
                                      "once from an RTL"),
                ("LAND_FLARE_ALT", ARDUPLANE["LAND_FLARE_ALT"][0], "ArduPlane's default flare height (m)")]
    if rtl_altitude_m is not None:
        ends_first = {item.what for s in plan.sorties for item in s.items} & {"way back", "climb on a circle"}
        why = ("" if fp.finish == "rtl" and not ends_first else
               "; for a failsafe RTL: checked from the path's end only, not from anywhere along it" if not ends_first
               else "; checked from where the mission's own return begins (after the path flown back or the climb "
               "on a circle): a failsafe RTL from anywhere else is not checked")
        landing = " (used with RTL_AUTOLAND 1 only: the 2 written lands at once)" if it.DO_LAND_START in commands else ""
        out += [("RTL_ALTITUDE", float(rtl_altitude_m), "above home (m): keeps the margin on the way home and on the "
                                                       "loiter circle" + why + landing),
                ("RTL_RADIUS", float(rtl_radius_m), "the loiter circle the RTL altitude was checked on (m)")]
    if rally:
        out += [("RALLY_LIMIT_KM", 0.0, "the RTL flies to the mission's rally point however far it is (5 km: home "
                                        "beyond it)"),
                ("RALLY_INCL_HOME", 0.0, "the RTL flies to the rally point, not home, even where home is nearer "
                                         "(ArduPlane's default)")]
        if rtl_altitude_m is None:
            out.append(("RTL_RADIUS", float(rtl_radius_m), "the loiter circle the rally point was checked on (m)"))
    if fp.altitude_frame == "terrain":
        out.append(("TERRAIN_ENABLE", 1.0, "the altitudes are above the terrain: the autopilot's terrain data decides"))
    return out
