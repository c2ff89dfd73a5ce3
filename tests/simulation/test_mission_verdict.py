"""Where the margin applies to a mission's flight: the take-off and landing lines.

The plan's check holds a take-off climb and a landing glide to one rule (:class:`EndLine`): the
margin from where the planned line first clears it (read from its ground end), short of that
0.8 / 3.3 of its height above that end.  The flown mission is held on those lines to what the planned
line keeps (at least that rule) less the tracking allowance, never more than the margin: these are
hand-computed cases over flat ground.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from agrifly.flightplan import build_flight_plan
from agrifly.flightplan import items as it
from agrifly.flightplan.ends import CHECK_STEP_M, CLIMB_OUT_SHARE, end_line
from agrifly.simulation.mission import required_clearance, score_mission
from agrifly.spec import MissionSpec
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.geo import GeoReference
from agrifly.terrain.site import Site

TAN = math.tan(math.radians(14.5))  # the default aircraft's climb and dive limits (15 deg) less half a degree
TAKE_OFF_TAN = math.tan(math.radians(14.0))  # its take-off's, in the whole degrees ArduPlane reads
FLOOR, TRACKING = 5.0, 3.0  # the flight's margin and the plan's tracking allowance above it (m)
PLAN = FLOOR + TRACKING


def flat_site():
    """Flat ground at 0 m, 2 km east-west by 200 m, 1 m cells."""
    terrain = GridTerrain(np.zeros((201, 2001)), origin=(0.0, -100.0), cell=1.0, name="flat")
    return Site(terrain, GeoReference(46.5, 7.5, 600.0), "flat")


def test_an_end_line_over_flat_ground_keeps_a_share_of_its_height_until_it_clears_the_margin():
    """The climb at 14.5 deg from (0, 0, 0) to 20 m up: its clearance is its height, so it first
    clears the 8 m margin 8 / tan(14.5 deg) = 30.9 m out; short of that it must keep 0.8 / 3.3 of
    its height, beyond it the margin."""
    site = flat_site()
    run = 20.0 / TAN
    line = end_line(site.terrain, None, PLAN, (100.0 + run, 0.0, 20.0), np.array([-1.0, 0.0]), math.atan(TAN), run,
                    0.0)
    assert line.along_m[-1] == pytest.approx(run) and np.all(np.diff(line.along_m) > 0)
    np.testing.assert_allclose(line.clearance_m, TAN * line.along_m, atol=1e-9)
    np.testing.assert_allclose(line.climbed_m, line.clearance_m, atol=1e-9)
    k = line.boundary
    assert line.clearance_m[k] >= PLAN > line.clearance_m[k - 1]
    assert line.along_m[k] == pytest.approx(PLAN / TAN, abs=CHECK_STEP_M)
    np.testing.assert_allclose(line.required_m[:k], CLIMB_OUT_SHARE * line.climbed_m[:k], atol=1e-9)
    assert np.all(line.required_m[k:] == PLAN)
    # between samples the lesser of the two; beyond the path's end the margin
    d = 0.5 * (line.along_m[3] + line.along_m[4])
    assert line.at(line.required_m, [d, run + 50.0]).tolist() == [line.required_m[3], PLAN]
    assert line.at(line.clearance_m, [d, -1.0]).tolist() == [line.clearance_m[3], line.clearance_m[0]]


def _mission():
    """A straight mission over flat ground: take-off climbing to 20 m at (500, 0), landing from (900, 0)."""
    site = flat_site()
    path = np.column_stack([np.linspace(500.0, 900.0, 81), np.zeros(81), np.full(81, 20.0)])
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]))
    (sortie,) = build_flight_plan(spec, path, np.zeros(len(path), bool)).sorties
    return site, sortie


def _cols(x, phase, clearance, item):
    x = np.asarray(x, float)
    return {"x": x, "y": np.zeros_like(x), "phase": np.array(phase, dtype=object),
            "clearance_m": np.asarray(clearance, float), "item": np.asarray(item)}


def test_the_flight_keeps_what_the_planned_line_keeps_on_its_ends_less_the_tracking_allowance():
    """Items: take-off (1), speed (2), waypoints at (500, 0) and (900, 0) (3, 4), landing sequence
    (5), land (6); a sample's ``item`` is the NAV item flown, 1-based."""
    site, sortie = _mission()
    launch, touch = sortie.home[0], sortie.items[-1].xyz[0]
    out = PLAN / TAN + 10.0  # beyond where the planned lines first clear the plan's margin
    x = [launch + 10.0, launch + out, 700.0, touch - out, touch - 10.0, launch + 25.0]
    # the last: the take-off complete (ArduPlane: at the first waypoint's height) and the leg to the first
    # waypoint flown, still over the planned climb
    cols = _cols(x, ["takeoff", "takeoff", "auto", "land", "flare", "auto"], np.zeros(6), [1, 1, 4, 6, 6, 3])
    need = required_clearance(cols, sortie.items, sortie.home, site.terrain, None, FLOOR, TRACKING)
    # d m from either ground end over flat ground the planned line keeps d tan(14 deg) on the take-off and
    # d tan(14.5 deg) on the glide (more than the 24 % the check asks), and the flight that less the 3 m allowance
    # (the samples round it, 2 m apart, give the lesser): 10 m out -0.51 m and -0.41 m, 25 m out 3.23 m
    for j, d, tan in ((0, 10.0, TAKE_OFF_TAN), (4, 10.0, TAN), (5, 25.0, TAKE_OFF_TAN)):
        assert need[j] == pytest.approx(tan * d - TRACKING, abs=tan * CHECK_STEP_M)
    assert need[1:4].tolist() == [FLOOR, FLOOR, FLOOR]
    # a flight that climbed clear and sank back to 0.2 m over the climb fails there
    metrics, ok, reason = _score(_cols(x[5:], ["auto"], [0.2], [3]), need[5:])
    assert not ok and "on its take-off climb" in reason


def test_a_return_to_launch_before_the_landing_is_not_measured_along_the_glide():
    """A file (not agrifly's) whose RTL comes between the last waypoint and the landing: the approach
    is flown from the loiter at home, not along the glide from that waypoint, so the landing is bounded
    by the flight's own last sample at the margin."""
    site, sortie = _mission()
    items = list(sortie.items)
    items.insert(len(items) - 1, it.Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return"))
    touch = items[-1].xyz[0]
    cols = _cols([touch - 60.0, touch - 40.0, touch - 20.0], ["land"] * 3, [9.0, 4.0, 1.0], [7, 7, 7])
    need = required_clearance(cols, items, sortie.home, site.terrain, None, FLOOR, TRACKING)
    assert need.tolist() == [FLOOR, -np.inf, -np.inf]


def test_without_a_planned_line_the_flights_own_first_and_last_samples_at_the_margin_bound_its_ends():
    site, sortie = _mission()
    items = [i for i in sortie.items if i.command != it.NAV_LAND]  # no touchdown point: no glide to measure along
    cols = _cols([950.0, 960.0, 970.0, 980.0], ["land"] * 4, [9.0, 6.0, 4.0, 1.0], [5] * 4)
    need = required_clearance(cols, items, sortie.home, site.terrain, None, FLOOR, TRACKING)
    assert need.tolist() == [FLOOR, FLOOR, -np.inf, -np.inf]  # exempt after it last had the margin


def _score(cols, need):
    n = cols["x"].size
    cols = {**cols, "time_s": np.arange(n, dtype=float), "z": np.zeros(n), "cross_track_m": np.zeros(n),
            "bank_deg": np.zeros(n), "pitch_deg": np.zeros(n), "airspeed_mps": np.full(n, 15.0),
            "pump": np.zeros(n, int), "agl": np.full(n, 50.0), "outside": np.zeros(n, bool),
            "in_zone": np.zeros(n, bool)}
    guide = SimpleNamespace(events=[], outcome="mission flown to its end", notes=[], touchdown=None, cruise=15.0,
                            items=[], index=0)
    metrics, ok, reason = score_mission(cols, guide, [], (0.0, 0.0, 0.0), SimpleNamespace(stall_mps=10.0), FLOOR,
                                        10.0, 20.0, True, 100.0, None, need=need, tracking_m=TRACKING)
    return metrics, ok, reason


def test_a_take_off_below_the_margin_but_within_the_plans_rule_passes_and_below_the_rule_fails():
    cols = _cols([0.0, 50.0, 100.0], ["takeoff", "auto", "auto"], [2.0, 7.0, 6.0], [1, 3, 3])
    metrics, ok, reason = _score(cols, np.array([1.0, FLOOR, FLOOR]))
    assert ok, reason
    assert metrics["min_clearance_en_route_m"] == 6.0  # the samples held to the whole margin only
    metrics, ok, reason = _score(cols, np.array([2.5, FLOOR, FLOOR]))
    assert not ok
    assert reason == ("came within 2.0 m of the ground or an obstacle on its take-off climb at (0, 0), t = 0.0 s, "
                      "takeoff phase, where the planned line keeps 5.5 m (short of the margin) and the flight that "
                      "less the 3 m tracking allowance")
    cols["clearance_m"][2] = 4.0
    _, ok, reason = _score(cols, np.array([1.0, FLOOR, FLOOR]))
    assert reason == "came within 4.0 m of the ground or an obstacle (margin 5 m) at (100, 0), t = 2.0 s, auto phase"


@pytest.mark.parametrize("wind, ok", [(None, False), ((5.0, 270.0), True), ((5.0, 90.0), False)])
def test_a_touchdown_is_judged_by_the_strip_the_plan_checked_lengthened_by_a_tailwind(wind, ok):
    """A landing east at 30 m/s cruise touching down 240 m past its land point: beyond the still-air strip
    (8 s x 27 m/s = 216 m), within the one a 5 m/s tailwind planned for gives (8 s x 32 m/s = 256 m); a
    headwind is not counted on."""
    from agrifly.spray.drift import Wind

    n = 4
    cols = {**_cols([0.0, 50.0, 100.0, 150.0], ["auto", "auto", "land", "land"], [50.0] * n, [3] * n),
            "time_s": np.arange(n, dtype=float), "z": np.zeros(n), "cross_track_m": np.zeros(n),
            "bank_deg": np.zeros(n), "pitch_deg": np.zeros(n), "airspeed_mps": np.full(n, 30.0),
            "pump": np.zeros(n, int), "agl": np.full(n, 50.0), "outside": np.zeros(n, bool), "in_zone": np.zeros(n, bool)}
    guide = SimpleNamespace(events=[], outcome="landed 240 m beyond the land point", notes=[], cruise=30.0, items=[],
                            index=0, touchdown={"beyond_land_point_m": 240.0, "beside_line_m": 0.0, "flared": True},
                            land_heading=(1.0, 0.0))
    _, flown_ok, reason = score_mission(cols, guide, [], (0.0, 0.0, 0.0), SimpleNamespace(stall_mps=10.0), FLOOR,
                                        10.0, 20.0, True, 100.0, None, need=np.full(n, FLOOR), tracking_m=TRACKING,
                                        planned_wind=None if wind is None else Wind(*wind))
    assert flown_ok is ok, reason
    if not ok:
        assert reason == "floated 240 m past the land point, beyond the 216 m strip the plan checked"


@pytest.mark.parametrize("touchdown, items, reason", [
    ({"beyond_land_point_m": 73.0, "beside_line_m": 210.0, "flared": True}, [],
     "touched down 210 m beside the landing line, more than the 10 m cross-track limit"),
    ({"beyond_land_point_m": -72.0, "beside_line_m": 1.0, "flared": False}, [],
     "touched the ground before its flare, 72 m short of the land point: the ground rose into the glide"),
    ({"beyond_land_point_m": -20.0, "beside_line_m": 1.0, "flared": True},
     [it.Item(it.NAV_WAYPOINT, (0.0,) * 4, (0.0, 0.0, 0.0)), it.Item(it.NAV_LAND, (0.0,) * 4, (100.0, 0.0, 0.0))],
     "its landing's approach waypoint (0, 0) is not above the ground at the land point: no glide to fly or judge"),
])
def test_a_touchdown_beside_the_line_before_the_flare_or_without_a_glide_is_not_a_landing_within_tolerance(
        touchdown, items, reason):
    """Each had been judged FLOWN WITHIN TOLERANCE (a review of 2026-12-25): a touchdown 210 m beside the landing line
    (judged along it only), a hillside struck 72 m short of the land point while climbing (within half the strip),
    a landing whose approach waypoint lay on the ground (no glide line, the old rule let the whole glide off)."""
    n = 4
    cols = {**_cols([0.0, 50.0, 100.0, 150.0], ["auto", "auto", "land", "land"], [50.0] * n, [3] * n),
            "time_s": np.arange(n, dtype=float), "z": np.zeros(n), "cross_track_m": np.zeros(n),
            "bank_deg": np.zeros(n), "pitch_deg": np.zeros(n), "airspeed_mps": np.full(n, 30.0),
            "pump": np.zeros(n, int), "agl": np.full(n, 50.0), "outside": np.zeros(n, bool), "in_zone": np.zeros(n, bool)}
    guide = SimpleNamespace(events=[], outcome="", notes=[], cruise=30.0, items=items, index=0, touchdown=touchdown,
                            land_heading=(1.0, 0.0))
    _, flown_ok, got = score_mission(cols, guide, items, (0.0, 0.0, 0.0), SimpleNamespace(stall_mps=10.0), FLOOR,
                                     10.0, 20.0, True, 100.0, lambda x, y: 0.0, need=np.full(n, FLOOR),
                                     tracking_m=TRACKING)
    assert not flown_ok and got == reason


def test_simulate_judges_files_by_the_still_air_strip_and_simulate_by_the_plans_wind():
    """``--simulate`` flies a plan's own files: their touchdown is judged by the strip checked in the plan's
    wind.  ``agrifly simulate`` flies files whose wind it does not know (the files do not say): still air's."""
    from dataclasses import replace

    from agrifly.flight.presets import get_aircraft
    from agrifly.simulation.files import FlightSpec, flight_spec_of
    from agrifly.spray.drift import Weather, Wind

    site, _ = _mission()
    spec = replace(MissionSpec(site, start=(500.0, 0.0, 20.0), end=(900.0, 0.0, 20.0)),
                   weather=Weather(wind=Wind(4.0, 270.0)))
    assert flight_spec_of(spec, get_aircraft("aerosonde")).planned_wind == Wind(4.0, 270.0)
    assert FlightSpec(site, None, None, None, Weather(wind=Wind(4.0, 270.0)), None).planned_wind is None
