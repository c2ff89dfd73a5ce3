"""Mission items, the MAVLink commands agrifly writes, and what each firmware executes.

The command numbers and frames are MAVLink's (``message_definitions/v1.0/common.xml``). Which
of them each firmware executes on a fixed wing, read from its source (``docs/autopilots.md``
cites the files):

* **ArduPlane** executes ``NAV_WAYPOINT``, ``NAV_TAKEOFF``, ``NAV_LAND``, ``NAV_LOITER_TO_ALT``,
  ``NAV_LOITER_TURNS``, ``NAV_RETURN_TO_LAUNCH``, ``DO_CHANGE_SPEED``, ``DO_LAND_START``,
  ``DO_SET_SERVO`` and ``DO_SET_RELAY``.  It *accepts* ``DO_SPRAYER`` but does nothing with it:
  the sprayer library is built into Copter and Rover only, so a Plane mission must switch the
  pump by ``DO_SET_SERVO`` or ``DO_SET_RELAY``.
* **PX4** (fixed wing) accepts ``NAV_WAYPOINT``, ``NAV_TAKEOFF``, ``NAV_LAND``,
  ``NAV_LOITER_TO_ALT``, ``NAV_RETURN_TO_LAUNCH``, ``DO_CHANGE_SPEED``, ``DO_LAND_START`` and
  ``DO_SET_ACTUATOR``; it refuses ``DO_SPRAYER``, ``DO_SET_SERVO``, ``NAV_LOITER_TURNS`` and the
  terrain frame, and an unsupported item aborts the whole upload.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

NAV_WAYPOINT = 16
NAV_LOITER_TURNS = 18
NAV_RETURN_TO_LAUNCH = 20
NAV_LAND = 21
NAV_TAKEOFF = 22
NAV_LOITER_TO_ALT = 31
DO_CHANGE_SPEED = 178
DO_SET_RELAY = 181
DO_SET_SERVO = 183
DO_SET_ACTUATOR = 187
DO_LAND_START = 189
DO_SPRAYER = 216

NAMES = {NAV_WAYPOINT: "NAV_WAYPOINT", NAV_LOITER_TURNS: "NAV_LOITER_TURNS", NAV_RETURN_TO_LAUNCH: "NAV_RETURN_TO_LAUNCH",
         NAV_LAND: "NAV_LAND", NAV_TAKEOFF: "NAV_TAKEOFF", NAV_LOITER_TO_ALT: "NAV_LOITER_TO_ALT",
         DO_CHANGE_SPEED: "DO_CHANGE_SPEED", DO_SET_RELAY: "DO_SET_RELAY", DO_SET_SERVO: "DO_SET_SERVO",
         DO_SET_ACTUATOR: "DO_SET_ACTUATOR", DO_LAND_START: "DO_LAND_START", DO_SPRAYER: "DO_SPRAYER"}
#: Commands that carry a location (the others are written in the MISSION frame).
WITH_LOCATION = {NAV_WAYPOINT, NAV_LOITER_TURNS, NAV_LAND, NAV_TAKEOFF, NAV_LOITER_TO_ALT}
#: What each firmware executes on a fixed wing (module docstring); DO_SPRAYER is accepted by
#: ArduPlane and ignored (kept so that such a file can be read, and flown as ArduPlane would).
EXECUTED = {"ardupilot": {NAV_WAYPOINT, NAV_LOITER_TURNS, NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF,
                          NAV_LOITER_TO_ALT, DO_CHANGE_SPEED, DO_SET_RELAY, DO_SET_SERVO, DO_LAND_START, DO_SPRAYER},
            "px4": {NAV_WAYPOINT, NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF, NAV_LOITER_TO_ALT, DO_CHANGE_SPEED,
                    DO_SET_ACTUATOR, DO_LAND_START}}

FRAME_GLOBAL = 0
FRAME_MISSION = 2
FRAME_GLOBAL_RELATIVE_ALT = 3
FRAME_GLOBAL_TERRAIN_ALT = 10
#: The frame of located items for each altitude frame agrifly writes.
FRAME_OF = {"amsl": FRAME_GLOBAL, "relative": FRAME_GLOBAL_RELATIVE_ALT, "terrain": FRAME_GLOBAL_TERRAIN_ALT}
MAV_AUTOPILOT = {"ardupilot": 3, "px4": 12}  # MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_PX4
MAV_TYPE_FIXED_WING = 1

NAN = math.nan


@dataclass(frozen=True)
class Item:
    """One mission item.

    Attributes
    ----------
    command : int
        MAVLink command number.
    params : tuple of 4 floats
        param1..param4 (NaN where the command leaves one unused and the firmware accepts that).
    xyz : (x, y, z) or None
        Local position (m, z above the terrain's datum) of a located item; None otherwise.
    what : str
        What it is for, in words ("take-off", "pump on", "waypoint").
    sample : int
        The path sample a waypoint stands on (-1 for items that are not on the planned path).
    tail : tuple of 3 floats
        param5..param7 of an item without a location (``DO_SET_ACTUATOR``'s values 5-6 and index).
    frame : int
        The MAVLink frame a located item was read in (-1: written by agrifly, in the plan's frame).
    """

    command: int
    params: tuple = (0.0, 0.0, 0.0, 0.0)
    xyz: tuple | None = None
    what: str = ""
    sample: int = -1
    tail: tuple = (0.0, 0.0, 0.0)
    frame: int = -1

    @property
    def name(self) -> str:
        return NAMES.get(self.command, str(self.command))


@dataclass(frozen=True)
class Check:
    """One check of a mission: its name, whether it passed, one line for people, its figures."""

    name: str
    ok: bool
    line: str
    figures: dict = field(default_factory=dict)


def yaw_param(settings) -> float:
    """Param 4 (yaw) of located items: a fixed wing ignores it; PX4's "unchanged" is NaN, and
    ArduPilot's ground stations write 0, which every reader of a ``.waypoints`` line accepts."""
    return NAN if settings.autopilot == "px4" else 0.0
