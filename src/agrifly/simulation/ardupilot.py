"""What the simulation reads from an ArduPlane mission: its parameters, its pump items, the mission as written.

* :class:`PlaneParameters`: the ArduPlane parameters the navigator (:mod:`.navigator`) uses,
  read from a ``.param`` file under ArduPlane 4.5's names or their older ones, with the
  firmware's defaults for those not given (:data:`PARAMETERS`: ``Parameters.cpp``,
  ``AP_L1_Control.cpp``, ``AP_Landing.cpp``, ``AP_TECS.cpp``).
* :func:`pump_after`: a ``DO_SET_SERVO`` or ``DO_SET_RELAY`` read against the pump's output
  (``AP_ServoRelayEvents``: a relay is on at 1, off at 0, toggled otherwise).
* :func:`planned_track`: the mission's legs as written, with the pump's state on each.
* :class:`FlownMission`: one mission file as read for a flight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError
from ..flightplan import items as it
from ..flightplan.params import ARDUPLANE
from .autopilot import check_l1

#: The navigation commands (the others are DO items, run between them).
NAV = {it.NAV_WAYPOINT, it.NAV_TAKEOFF, it.NAV_LAND, it.NAV_RETURN_TO_LAUNCH, it.NAV_LOITER_TURNS,
       it.NAV_LOITER_TO_ALT}
#: The commands the navigator flies.
FLOWN = NAV | {it.DO_CHANGE_SPEED, it.DO_SET_SERVO, it.DO_SET_RELAY, it.DO_LAND_START}


#: ArduPlane's parameters the guide reads (:data:`agrifly.flightplan.params.ARDUPLANE`, the one table).
PARAMETERS = ARDUPLANE


@dataclass(frozen=True)
class PlaneParameters:
    """The ArduPlane parameters a flight of a mission file uses (names in :data:`PARAMETERS`).

    ``values`` holds every one, the firmware's default where no file gave it (``None``: the
    aircraft's own, e.g. its cruise airspeed); ``given`` the names a file set; ``unused`` the
    names a file set that the simulation does not model (reported, not silently dropped).
    """

    values: dict
    given: tuple = ()
    unused: tuple = ()

    @classmethod
    def from_file_values(cls, raw: dict | None) -> "PlaneParameters":
        """From ``{NAME: value}`` as read from a ``.param`` file (new names win over old ones)."""
        raw = {str(k).upper(): float(v) for k, v in (raw or {}).items()}
        values, given = {}, []
        used = set()
        for name, (default, old, scale) in PARAMETERS.items():
            if name in raw:
                values[name] = raw[name]
                given.append(name)
            elif old is not None and old in raw:
                values[name] = raw[old] * scale
                given.append(old)
            else:
                values[name] = default
            used.update({name, old})
        bad = [k for k, v in values.items() if v is not None and not math.isfinite(v)]
        if bad:
            raise AgriflyInputError(f"parameter {bad[0]} is {values[bad[0]]:g}, not a number")
        check_l1(values["NAVL1_PERIOD"], source=" (NAVL1_PERIOD)")
        check_l1(damping=values["NAVL1_DAMPING"], source=" (NAVL1_DAMPING)")
        return cls(values, tuple(given), tuple(sorted(k for k in raw if k not in used)))

    def __getitem__(self, name: str):
        return self.values[name]

    def overridden(self, **values) -> "PlaneParameters":
        """These parameters with some set (None: left as they are), as if the file had given them."""
        given = {k: v for k, v in values.items() if v is not None}
        unknown = set(given) - set(PARAMETERS)
        if unknown:
            raise AgriflyInputError(f"not a parameter the navigator reads: {', '.join(sorted(unknown))}")
        return PlaneParameters({**self.values, **given}, tuple(dict.fromkeys((*self.given, *given))), self.unused)


def output_of(item) -> tuple[str, int]:
    """``(kind, number)`` of the output a ``DO_SET_SERVO`` or ``DO_SET_RELAY`` drives (relays are
    0-based in the item, 1-based in ArduPilot's parameter names)."""
    if item.command == it.DO_SET_SERVO:
        return "servo", int(item.params[0])
    return "relay", int(item.params[0]) + 1


def pump_after(item, pump: tuple, pumping: bool) -> bool | None:
    """The pump's state after a servo or relay item (None: the item drives another output).

    ``pump`` is ``(kind, number, pwm_on, pwm_off)``; a servo's PWM switches the pump on when it
    is nearer the on value; a relay is on at 1, off at 0 and toggles at any other value
    (``AP_ServoRelayEvents``)."""
    kind, number = output_of(item)
    if (kind, number) != (pump[0], pump[1]):
        return None
    if kind == "servo":
        return abs(item.params[1] - pump[2]) < abs(item.params[1] - pump[3])
    return (not pumping) if item.params[1] not in (0.0, 1.0) else item.params[1] == 1.0


def planned_track(items, home, pump: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The mission as written: home and its located items in order ``(K, 3)``, and the pump's
    state on the leg from each (the DO items after a waypoint act from it on)."""
    xyz, spray = [tuple(home)], [False]
    on = False
    for item in items:
        if item.command in (it.DO_SET_SERVO, it.DO_SET_RELAY):
            after = pump_after(item, pump, on)
            on = on if after is None else after
            spray[-1] = on
        elif item.command in NAV and item.xyz is not None:
            xyz.append(tuple(item.xyz))
            spray.append(on)
    return np.array(xyz, dtype=float), np.array(spray, dtype=bool)



@dataclass
class FlownMission:
    """A mission file as read for a flight: home, items, the parameters beside it and its rally points."""

    firmware: str
    home: tuple
    items: list
    params: PlaneParameters = field(default_factory=lambda: PlaneParameters.from_file_values({}))
    source: str = ""
    rally: tuple = ()  # the rally points loaded with it, local (x, y, z)
