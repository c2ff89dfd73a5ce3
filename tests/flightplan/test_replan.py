"""plan_with_way_home: a mission returning to launch whose plan arrives where no way on keeps the
margin is planned again to arrive on a heading a way home leaves the end on."""

import math

import numpy as np
import pytest

from agrifly.flightplan import build_flight_plan
from agrifly.flightplan.build import band_spray
from agrifly.flightplan.replan import plan_with_way_home
from agrifly.io.report import way_home_line
from agrifly.planning.encoding import CURVE_RADIUS_FACTOR
from agrifly.planning.plan import plan
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.site import Site


def wall_spec(finish="rtl"):
    """A plateau at 300 m ending 20 m east of the end point in a wall 300 m high: arriving east (the way
    from the start), the paper's aircraft (R_min 33 m, 15 deg climb) can neither turn nor climb before it."""
    y, x = np.mgrid[-700:701:20.0, -400:1401:20.0]
    terrain = GridTerrain(np.where(x <= 1000.0, 300.0, 600.0), origin=(-400.0, -700.0), cell=20.0, name="wall")
    return MissionSpec(Site.of(terrain), start=(0.0, 0.0, 330.0), end=(980.0, 0.0, 330.0),
                       flight_plan=FlightPlanSettings(launch="air", finish=finish))


def returns(result):
    fp = build_flight_plan(result.spec, result.path, band_spray(result.spec, result.path))
    return fp, next(c for c in fp.sorties[0].checks if c.name == "return")


def test_an_end_before_a_wall_is_arrived_at_on_a_heading_a_way_home_leaves_on():
    spec = wall_spec()
    first = plan(spec)
    _, check = returns(first)
    assert first.feasibility.feasible and not check.ok  # flyable, but no return leaves the wall
    assert "; nor along a way home searched: " in check.line
    r = plan_with_way_home(spec)
    w = r.way_home
    assert w["found"] and w["end_heading_deg"] in w["with_way_home_deg"] and w["planned_again"] >= 1
    assert w["arrived_deg"] == pytest.approx((90.0 - math.degrees(math.atan2(*(first.path[-1, 1::-1]
                                                                               - first.path[-2, 1::-1])))) % 360.0,
                                             abs=0.1)
    fp, check = returns(r)
    assert r.feasibility.feasible and check.ok and fp.ok, fp.problems()
    np.testing.assert_allclose(r.path[-1], spec.end, atol=1e-9)
    # the last chord on the heading asked; on an arc into the end (the route's last piece may turn), off its
    # tangent by half the angle the chord subtends at the curve radius
    d = r.path[-1, :2] - r.path[-2, :2]
    off = math.degrees(math.asin(float(np.hypot(*d)) / (2.0 * CURVE_RADIUS_FACTOR * spec.flight_aircraft.r_min_m)))
    assert math.degrees(math.atan2(d[0], d[1])) % 360.0 == pytest.approx(w["end_heading_deg"], abs=off + 0.1)
    assert r.summary()["way_home"] == w and r.summary()["route"]["end_heading_deg"] == w["end_heading_deg"]
    assert r.result.evaluations > first.result.evaluations  # both plans count
    assert way_home_line(w) == (f"way home: no return to launch passed from the {w['arrived_deg']:.0f} deg the first "
                                f"plan arrived on; planned again to arrive on {w['end_heading_deg']:.0f} deg, from "
                                "which one leaves the end")


def test_a_mission_that_lands_is_planned_as_plan_plans_it():
    spec = wall_spec(finish="land")
    r, first = plan_with_way_home(spec), plan(spec)
    assert r.way_home is None
    np.testing.assert_array_equal(r.path, first.path)


def test_the_report_says_why_no_plan_was_made_again():
    base = {"arrived_deg": 93.7, "headings_tried": 15, "planned_again": 0, "found": False}
    assert way_home_line({**base, "with_way_home_deg": []}) == (
        "way home: no return to launch passed from the 94 deg the first plan arrived on, and none leaves the end on "
        "any of the 15 other headings searched")
    assert way_home_line({**base, "with_way_home_deg": [138.7, 161.2]}) == (
        "way home: no return to launch passed from the 94 deg the first plan arrived on; one leaves the end on 2 of "
        "the 15 other headings searched, but no route of the search arrives on any of them")
    assert way_home_line({**base, "with_way_home_deg": [138.7], "planned_again": 1}).endswith(
        "but no route arriving on the 1 tried gave a flyable plan whose return passes")
