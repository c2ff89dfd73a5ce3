"""Closed-loop flight in JSBSim (agrifly.simulation): what a user relies on before trusting a plan."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from agrifly.flight.presets import (
    get_aircraft,  # noqa: E402
    limits_from,  # noqa: E402
)
from agrifly.simulation import simulate  # noqa: E402
from agrifly.simulation.autopilot import Track  # noqa: E402
from agrifly.simulation.performance import measure  # noqa: E402
from agrifly.spray.drift import Wind  # noqa: E402
from agrifly.terrain.base import GridTerrain  # noqa: E402
from support import circle, line


def test_track_projection_and_arc_length():
    t = Track(np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 10.0], [100.0, 100.0, 20.0]]))
    assert t.length == pytest.approx(200.0)
    s, cross, px, py, heading = t.locate(50.0, 5.0, reach=300.0)
    assert (s, cross, px, py) == pytest.approx((50.0, 5.0, 50.0, 0.0))  # left of the path is positive
    assert heading == pytest.approx(0.0)
    assert t.point_at(150.0) == pytest.approx((100.0, 50.0, 15.0))
    s, cross, *_ = t.locate(-20.0, -3.0, reach=300.0)  # before the first sample: the tangent extended
    assert (s, cross) == pytest.approx((-20.0, -3.0))


@pytest.mark.parametrize("name", ["aerosonde", "j3cub"])
def test_straight_path_is_flown_within_two_metres(name):
    sim = simulate(line(), None, aircraft=name)
    c = sim.columns
    settled = c["time_s"] > 5.0
    assert np.abs(c["cross_track_m"][settled]).max() < 2.0
    assert np.abs(c["height_error_m"][settled]).max() < 2.0
    assert sim.flown_ok and sim.metrics["reached_end"]
    # it really flew: the time is the path over the airspeed, within a few percent
    v = get_aircraft(name).aircraft.airspeed_mps
    assert sim.metrics["flight_time_s"] == pytest.approx(2000.0 / v, rel=0.03)


def test_circle_of_twice_the_minimum_radius_is_held():
    p = get_aircraft("aerosonde")
    r = 2 * p.aircraft.r_min_m
    sim = simulate(circle(r), None, aircraft=p)
    assert sim.flown_ok, sim.reason
    c = sim.columns
    settled = c["time_s"] > 20.0
    radius = np.hypot(c["x"][settled], c["y"][settled] - r)
    assert np.abs(radius - r).max() < 5.0
    # the bank of a coordinated turn at that radius, atan(V^2 / (g r)), within 2 deg
    v = p.aircraft.airspeed_mps
    bank = np.degrees(np.arctan(v * v / (9.80665 * r)))
    assert np.median(np.abs(c["bank_deg"][settled])) == pytest.approx(bank, abs=2.0)


def test_zigzag_far_tighter_than_r_min_fails_with_a_large_cross_track_error():
    corners = np.array([(40.0 * i, 40.0 * (i % 2)) for i in range(30)])
    pts = [a + (b - a) * f for a, b in zip(corners[:-1], corners[1:]) for f in np.linspace(0, 1, 10, endpoint=False)]
    pts.append(corners[-1])
    xy = np.array(pts)
    sim = simulate(np.column_stack([xy, np.full(len(xy), 100.0)]), None, aircraft="aerosonde")
    assert not sim.flown_ok
    assert sim.metrics["cross_track_m"]["p95"] > 10.0
    assert "cross-track" in sim.reason


def test_deterministic():
    a = simulate(circle(250.0, turns=0.5), None, aircraft="aerosonde")
    b = simulate(circle(250.0, turns=0.5), None, aircraft="aerosonde")
    for k in ("x", "y", "z", "bank_deg", "throttle"):
        np.testing.assert_array_equal(a.columns[k], b.columns[k])


def test_tailwind_changes_ground_speed_not_the_track():
    path = line(bearing_deg=90.0)  # due east
    still = simulate(path, None, aircraft="aerosonde")
    wind = simulate(path, None, aircraft="aerosonde", wind=Wind(5.0, 270.0))  # from the west: a tailwind
    v = get_aircraft("aerosonde").aircraft.airspeed_mps
    settled = wind.columns["time_s"] > 5.0
    assert np.median(wind.columns["groundspeed_mps"][settled]) == pytest.approx(v + 5.0, abs=0.5)
    assert np.median(wind.columns["airspeed_mps"][settled]) == pytest.approx(v, abs=0.5)
    assert wind.metrics["flight_time_s"] < still.metrics["flight_time_s"] * 0.9
    assert wind.metrics["cross_track_m"]["p95"] < 2.0


def test_crosswind_is_crabbed_into_and_tracked():
    sim = simulate(line(bearing_deg=0.0), None, aircraft="aerosonde", wind=Wind(6.0, 90.0))
    assert sim.flown_ok and sim.metrics["cross_track_m"]["p95"] < 3.0


def test_flying_into_a_hill_is_caught():
    xs = np.linspace(0.0, 3000.0, 61)
    heights = np.where(xs[None, :] > 1500.0, 200.0, 0.0) * np.ones((61, 1))
    terrain = GridTerrain(heights, (0.0, 0.0), 50.0, name="wall")
    path = np.column_stack([np.linspace(100, 2900, 100), np.full(100, 1500.0), np.full(100, 50.0)])
    sim = simulate(path, terrain, aircraft="aerosonde")
    assert not sim.flown_ok and "flew into the ground" in sim.reason


def test_presets_limits_follow_the_models_measured_performance():
    for name in ("aerosonde", "j3cub"):
        p = get_aircraft(name)
        m = measure(p)
        for key in ("climb_angle_deg", "glide_angle_deg", "stall_mps"):
            assert m[key] == pytest.approx(p.measured[key], rel=0.03), (name, key)
        assert m["bank_held_deg"] == p.measured["bank_held_deg"]
        limits = limits_from(m, p.roll_limit_deg)
        assert (p.aircraft.max_climb_deg, p.aircraft.max_dive_deg, p.aircraft.max_bank_deg) == (
            limits["max_climb_deg"], limits["max_dive_deg"], limits["max_bank_deg"])
        assert p.aircraft.airspeed_mps > 1.2 * p.stall_mps


def test_the_presets_endurance_and_cruise_power_are_the_models_measured_draw():
    from agrifly.simulation.performance import cruise_draw

    cub, aerosonde = get_aircraft("j3cub"), get_aircraft("aerosonde")
    draw = cruise_draw(cub)
    assert draw["power_w"] is None and cub.endurance_s == cub.measured["fuel_endurance_s"]
    assert draw["fuel_endurance_s"] == pytest.approx(cub.endurance_s, rel=0.03)
    assert draw["fuel_kg_per_s"] == pytest.approx(cub.measured["fuel_kg_per_s"], rel=0.03)
    draw = cruise_draw(aerosonde, supply_v=44.4)  # the motor file's battery: 12 cells, 44.4 V
    assert draw["fuel_endurance_s"] is None and aerosonde.endurance_s is None  # no capacity in its source
    assert draw["power_w"] == pytest.approx(aerosonde.measured["cruise_power_w"], rel=0.03)
    assert aerosonde.tank_l == 2.5 and cub.tank_l is None  # the model's 2.5 kg of liquid; the Cub carries none


def test_unknown_aircraft_and_slow_airspeed_are_refused():
    from agrifly.errors import AgriflyInputError

    with pytest.raises(AgriflyInputError, match="unknown aircraft"):
        get_aircraft("cessna")
    with pytest.raises(AgriflyInputError, match="stall speed"):
        simulate(line(), None, aircraft="aerosonde", airspeed_mps=10.0)








def test_a_path_leaving_the_terrain_read_is_flown_and_reported_and_a_preset_maps_ground_is_known_beyond_it():
    """A path's flight reads the ground as a mission's does (height_beyond): a preset map's closed form beyond its
    200 m square (a plan starting at its corner had failed as a path and passed as a mission), a grid's edge not."""
    from agrifly import GridTerrain
    from agrifly.terrain.presets import get_map

    path = np.column_stack([np.linspace(100.0, 400.0, 61), np.full(61, 100.0), np.full(61, 150.0)])
    grid = GridTerrain(np.zeros((21, 21)), cell=10.0)  # flat, 200 m square
    sim = simulate(path, grid, aircraft="aerosonde")
    assert not sim.flown_ok and "left the terrain read 100 m along the path" in sim.reason
    assert "left the terrain read" not in simulate(path, get_map("map1"), aircraft="aerosonde").reason


def test_a_path_flight_is_judged_against_obstacles_and_no_fly_zones_too():
    from shapely.geometry import Polygon

    from agrifly.flight.hazards import Hazards, Wire, Zone

    flat = GridTerrain(np.zeros((31, 31)), cell=100.0, origin=(-500.0, -500.0))
    path = line()  # 2 km at 100 m, bearing 37 deg, from (0, 0)
    u = np.array([np.sin(np.radians(37.0)), np.cos(np.radians(37.0))])
    mid, across = 1000.0 * u, np.array([u[1], -u[0]])
    wire = Wire("line", np.array([mid - 200 * across, mid + 200 * across]), 105.0, np.array([105.0, 105.0]))
    box = [tuple(1600.0 * u + a * across + b * u) for a, b in ((-50, -20), (50, -20), (50, 20), (-50, 20))]
    zone = Zone("school", (np.array(box + box[:1]),), Polygon(box))
    clear = simulate(path, flat, aircraft="aerosonde")
    assert clear.flown_ok, clear.reason
    sim = simulate(path, flat, aircraft="aerosonde", hazards=Hazards(wires=(wire,), zones=(zone,), margin_m=5.0))
    assert not sim.flown_ok
    assert "above the ground or an obstacle" in sim.reason and "entered a no-fly zone" in sim.reason
    assert sim.columns["clearance_m"].min() < 0 < sim.columns["agl"].min()  # under the wire, high above the ground


@pytest.mark.parametrize("kw, fragment", [
    ({"min_clearance_m": float("nan")}, "clearance must be a number >= 0"), ({"min_clearance_m": -5.0}, "clearance"),
    ({"lead_in_s": float("nan")}, "lead_in_s must be finite"), ({"lead_in_s": -1.0}, "lead_in_s >= 0"), ({"max_time_s": -1.0}, "max_time_s > 0"),
    ({"control_every": 1.5}, "control_every a whole number"),
])
def test_a_flight_asked_with_limits_it_cannot_judge_by_is_refused(kw, fragment):
    """A NaN or negative clearance had turned the clearance verdict off (flown_ok with 3 m over the ground)."""
    from agrifly.errors import AgriflyInputError

    with pytest.raises(AgriflyInputError, match=fragment):
        simulate(line(length=100.0, z=120.0), **kw)
