"""The climb and sink limits a mission file gives ArduPlane's TECS, flown; and a plan in wind that keeps to them.

ArduPlane's TECS moves its height demand no faster than ``TECS_CLMB_MAX`` up and ``TECS_SINK_MAX`` down
(``AP_TECS::_update_height_demand``), relative to the air; ``mission.param`` writes them from the plan's
climb and dive limits at its airspeed.  A tailwind carries the aircraft faster over the ground, so a path
climbing at the limit over the ground asks for more than the file allows: the flight falls behind it.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from agrifly.flight.aircraft import FixedWing
from agrifly.flight.presets import get_aircraft
from agrifly.flight.vertical import GRADIENT_MARGIN_DEG
from agrifly.flightplan import build_flight_plan
from agrifly.planning.plan import plan, plan_spec
from agrifly.simulation.ardupilot import PlaneParameters
from agrifly.simulation.autopilot import Gains
from agrifly.simulation.mission import file_limits, simulate_mission
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.spray.drift import Weather, Wind
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.geo import GeoReference
from agrifly.terrain.site import Site

CLIMB_RUN_M = 1500.0


def test_the_files_climb_and_sink_limits_are_the_autopilots_only_where_the_file_gives_them():
    gains = Gains(climb_max_mps=3.76, sink_max_mps=3.0)
    assert file_limits(gains, PlaneParameters.from_file_values({})) == gains
    given = file_limits(gains, PlaneParameters.from_file_values({"TECS_CLMB_MAX": 2.7, "TECS_SINK_MAX": 2.0}))
    assert (given.climb_limit_mps, given.sink_max_mps, given.climb_max_mps) == (2.7, 2.0, 3.76)
    assert "TECS_CLMB_MAX" not in PlaneParameters.from_file_values({"TECS_CLMB_MAX": 2.7}).unused  # simulated now


def test_limits_in_a_tailwind_are_the_climb_and_sink_rates_and_the_bank_at_the_ground_speed():
    """The aerosonde (25 m/s, 6 / 4.5 deg, 30 deg bank) in 6 m/s: tan g = 25 sin(6 deg) / (25 cos(6 deg) + 6)
    and R = 31^2 / (g tan(30 deg)), by hand."""
    ac = get_aircraft("aerosonde").aircraft
    assert ac.in_tailwind(0.0) is ac
    wind = ac.in_tailwind(6.0)
    assert math.tan(math.radians(wind.max_climb_deg)) == pytest.approx(
        25 * math.sin(math.radians(6)) / (25 * math.cos(math.radians(6)) + 6), rel=1e-12)
    assert math.tan(math.radians(wind.max_dive_deg)) == pytest.approx(
        25 * math.sin(math.radians(4.5)) / (25 * math.cos(math.radians(4.5)) + 6), rel=1e-12)
    assert (wind.airspeed_mps, wind.max_bank_deg, wind.tailwind_mps) == (25.0, 30.0, 6.0)
    assert wind.r_min_m == pytest.approx(31.0 ** 2 / (9.80665 * math.tan(math.radians(30.0))), rel=1e-12)  # 169.7 m
    assert ac.r_min_m == 25.0 ** 2 / (9.80665 * math.tan(math.radians(30.0)))
    assert FixedWing.from_dict(wind.to_dict()) == wind
    with pytest.raises(ValueError):
        wind.in_tailwind(6.0)  # not twice


def _flat(length_m: float = 6000.0) -> Site:
    terrain = GridTerrain(np.zeros((41, int(length_m / 10) + 1)), origin=(0.0, -200.0), cell=10.0, name="flat")
    return Site(terrain, GeoReference(46.5, 7.5, 600.0), "flat")


def test_a_plans_files_in_a_wind_keep_the_autopilots_limits_to_the_air():
    """The wind shallows the path's limits, not the file's: ``TECS_CLMB_MAX`` is the climb limit at the
    cruise, and every climb and descent the path may fly needs no more than it over the ground speed."""
    ac = get_aircraft("aerosonde").aircraft
    site = _flat()
    spec = MissionSpec(site, start=(500.0, 0.0, 40.0), end=(3000.0, 0.0, 40.0), aircraft=ac,
                       weather=Weather(wind=Wind(6.0, 270.0)), flight_plan=FlightPlanSettings(launch="air"))
    assert spec.air_aircraft.max_climb_deg == 6.0 and spec.flight_aircraft.tailwind_mps == 6.0
    path = np.column_stack([np.linspace(500.0, 3000.0, 51), np.zeros(51), np.full(51, 40.0)])
    params = build_flight_plan(spec, path, np.zeros(51, bool)).parameters
    assert params["TECS_CLMB_MAX"] == 2.7 and params["TECS_SINK_MAX"] == 2.0  # 25 sin(6 deg), 25 sin(4.5 deg), up
    path_ac = spec.flight_aircraft
    for limit, rate in ((path_ac.max_climb_deg, params["TECS_CLMB_MAX"]), (path_ac.max_dive_deg, params["TECS_SINK_MAX"])):
        g = math.radians(limit)
        assert (25.0 * math.cos(g) + 6.0) * math.tan(g) <= rate  # its vertical speed at the ground speed


def test_a_plan_in_a_wind_is_built_and_checked_within_the_limits_over_the_ground():
    still = plan_spec("map1", pop=30, iters=10)
    windy = plan(replace(still, weather=Weather(wind=Wind(4.0, 270.0))))
    limit = FixedWing().in_tailwind(4.0)
    assert windy.problem.aircraft.max_climb_deg == limit.max_climb_deg < 15.0
    assert windy.feasibility.max_climb_limit_deg == limit.max_climb_deg
    assert windy.feasibility.feasible and windy.feasibility.max_climb_deg <= limit.max_climb_deg
    assert windy.summary()["aircraft"]["tailwind_mps"] == 4.0
    assert "tailwind_mps" not in plan(still).summary()["aircraft"]


def _climb_lag(tailwind: float, clmb_max: float | None) -> float:
    """Fly a straight path climbing CLIMB_RUN_M at the aerosonde's still-air path limit (6 - 0.5 deg) from its
    mission file in JSBSim, ``tailwind`` m/s from behind: the most it falls under the planned climb (m)."""
    preset = get_aircraft("aerosonde")
    ac = preset.aircraft.overridden(max_agl_m=1000.0)
    g = math.radians(ac.max_climb_deg - GRADIENT_MARGIN_DEG)
    xs = np.linspace(500.0, 500.0 + 600.0 + CLIMB_RUN_M + 1200.0, 301)
    z = 40.0 + np.clip(xs - 1100.0, 0.0, CLIMB_RUN_M) * math.tan(g)
    path = np.column_stack([xs, np.zeros_like(xs), z])
    wind = Wind(tailwind, 270.0)
    site = _flat()
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), aircraft=ac,
                       flight_plan=FlightPlanSettings(launch="air", finish="none"))  # planned in still air
    plan = build_flight_plan(spec, path, np.zeros(len(path), bool))
    (sortie,) = plan.sorties
    values = dict(plan.parameters)
    if clmb_max is not None:
        values["TECS_CLMB_MAX"] = clmb_max
    sim = simulate_mission(sortie.items, sortie.home, site, params=PlaneParameters.from_file_values(values),
                           aircraft=preset, margin_m=0.0, wind=wind, pump=("servo", 9, 1900, 1100), swath_m=ac.swath_m)
    x, zf = sim.columns["x"], sim.columns["z"]
    out = (np.arange(x.size) <= int(np.argmax(x))) & (x > 1100.0) & (x < 1100.0 + CLIMB_RUN_M + 600.0)
    return float(np.max(np.interp(x[out], xs, z) - zf[out]))


def test_a_climb_the_files_tecs_limit_cannot_make_in_a_tailwind_is_flown_late():
    """5.5 deg over the ground at 31 m/s needs 2.98 m/s of climb; the file's TECS_CLMB_MAX gives 2.7: over
    1.5 km the aircraft falls more than its 10 m tracking allowance behind.  In still air, or with the
    file's limit raised to the airframe's, it keeps within a few metres."""
    pytest.importorskip("jsbsim")
    late = _climb_lag(6.0, None)
    assert late > 10.0
    assert _climb_lag(6.0, 5.0) < 6.0
    assert _climb_lag(0.0, None) < 6.0
