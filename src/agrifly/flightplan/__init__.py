"""Stage 6: the planned path as the mission an autopilot flies, and the checks of what goes to it.

:mod:`.items` (MAVLink commands and frames, what ArduPlane and PX4 execute),
:mod:`.waypoints` (waypoints thinned from the path, the sprayer's switching points kept),
:mod:`.ends` (the take-off and the landing, each checked against the terrain), :mod:`.returns`
(the way home: a return to launch, after a climb on a circle, along the path flown back or along
a way home searched), :mod:`.build` (take-off, speed, waypoints, pump, landing or return to
launch, one mission per sortie, checked against the climb and dive limits and the margin),
:mod:`.params` (``mission.param``), :mod:`.replan` (a plan that returns to launch, planned again
to arrive on a heading a way home leaves the end on where none leaves on its own).  The files are written and read by :mod:`agrifly.io.missionfiles`.

May import: errors, terrain, flight, spray, optimizers, spec, planning, mission.
"""

from .build import FlightPlan, Sortie, band_spray, build_flight_plan, pump_item
from .items import Check


def planned_spray(result):
    """The sprayer on the segment from each sample of a result: a cover mission's own, a plan's
    in its spraying band (:func:`~agrifly.flightplan.build.band_spray`); shape (M,)."""
    spray = getattr(result, "spray", None)
    return band_spray(result.spec, result.path) if spray is None else spray


def flight_plan_of(result):
    """The flight plan of a :class:`~agrifly.planning.result.PlanResult` (the sprayer on in the
    spraying band) or a :class:`~agrifly.mission.result.CoverResult` (its sprayer and sorties)."""
    return build_flight_plan(result.spec, result.path, planned_spray(result), getattr(result, "sortie", None))


__all__ = ["Check", "FlightPlan", "Sortie", "band_spray", "build_flight_plan", "flight_plan_of", "planned_spray",
           "pump_item"]
