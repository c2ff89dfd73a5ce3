"""A planned path as the mission an autopilot flies: take-off, speed, waypoints, pump, return; checked."""

import math
import re

import numpy as np
import pytest

from agrifly.errors import AgriflyInputError
from agrifly.flight.aircraft import FixedWing
from agrifly.flight.hazards import Hazards
from agrifly.flight.presets import get_aircraft
from agrifly.flightplan import build_flight_plan
from agrifly.flightplan import items as it
from agrifly.flightplan.ends import CHECK_STEP_M, CLIMB_OUT_SHARE, FLOAT_S, strip_fall_limit
from agrifly.flightplan.loiter import rtl_radius
from agrifly.flightplan.params import l1_period
from agrifly.flightplan.waypoints import LEG_STEP_M, kept_clear, legs_flown, sprayer_commands, sprayer_waypoints
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.terrain.base import GaussianHills, GridTerrain, height_beyond
from agrifly.terrain.geo import GeoReference
from agrifly.terrain.site import Site

TAN = math.tan(math.radians(14.5))  # the default aircraft's climb and dive limits (15 deg) less half a degree
# its take-off's: 14.5 deg rounded down to the whole degrees ArduPlane reads NAV_TAKEOFF's pitch in
TAKE_OFF_TAN = math.tan(math.radians(14.0))


def flat_site(heights=None):
    """Flat ground at 0 m, 2 km east-west by 200 m, 1 m cells, placed near Bern at 600 m."""
    z = np.zeros((201, 2001)) if heights is None else heights
    return Site(GridTerrain(z, origin=(0.0, -100.0), cell=1.0, name="flat"), GeoReference(46.5, 7.5, 600.0), "flat")


def straight(x0=500.0, x1=900.0, z=20.0, n=81):
    return np.column_stack([np.linspace(x0, x1, n), np.zeros(n), np.full(n, z)])


def spec_of(site, path, **settings):
    return MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), flight_plan=FlightPlanSettings(**settings))


def commands(sortie):
    return [item.command for item in sortie.items]


def test_a_straight_mission_climbs_from_behind_the_start_and_lands_ahead_of_the_end():
    site, path = flat_site(), straight()
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(len(path), bool))
    (s,) = fp.sorties
    assert fp.ok, fp.problems()
    # the landing sequence from the path's last waypoint, the glide's top: an RTL_AUTOLAND 2 jump flies it first
    assert commands(s) == [it.NAV_TAKEOFF, it.DO_CHANGE_SPEED, it.NAV_WAYPOINT, it.DO_LAND_START, it.NAV_WAYPOINT,
                           it.NAV_LAND]
    run = 20.0 / TAKE_OFF_TAN  # 80.2 m: the climb at 14 deg that ends at the path's first sample
    assert s.home == pytest.approx((500.0 - run, 0.0, 0.0), abs=0.05)
    take_off, speed, first, _, last, land = s.items
    assert take_off.params[0] == 14.0 and take_off.xyz[2] == 20.0
    assert speed.params[:3] == (0.0, 15.0, -1.0)  # airspeed, 15 m/s, throttle unchanged
    assert first.xyz == (500.0, 0.0, 20.0) and last.xyz == (900.0, 0.0, 20.0)
    assert first.params[1] == 2.0  # acceptance radius: ArduPlane switches at the finish line
    assert land.xyz == pytest.approx((900.0 + 20.0 / TAN, 0.0, 0.0), abs=0.05)  # the glide at 14.5 deg
    assert s.landing["strip_m"] == pytest.approx(FLOAT_S * 0.9 * 15.0)
    assert s.take_off["heading_deg"] == pytest.approx(90.0) and s.landing["heading_deg"] == pytest.approx(90.0)


def test_the_pump_is_switched_after_the_waypoints_where_the_sprayer_changes():
    site, path = flat_site(), straight(n=81)
    spray = np.zeros(81, bool)
    spray[20:60] = True  # on from sample 20 to 60
    fp = build_flight_plan(spec_of(site, path), path, spray)
    items = fp.sorties[0].items
    pumps = [(k, item) for k, item in enumerate(items) if item.command == it.DO_SET_SERVO]
    assert [p.params[:2] for _, p in pumps] == [(9.0, 1900.0), (9.0, 1100.0)]
    assert [items[k - 1].sample for k, _ in pumps] == [20, 60]
    relay = build_flight_plan(spec_of(site, path, pump_relay=2), path, spray).sorties[0].items
    assert [i.params[:2] for i in relay if i.command == it.DO_SET_RELAY] == [(1.0, 1.0), (1.0, 0.0)]  # 0-based
    px4 = build_flight_plan(spec_of(site, path, autopilot="px4", pump_actuator=3), path, spray).sorties[0].items
    on = [i for i in px4 if i.command == it.DO_SET_ACTUATOR][0]
    assert math.isnan(on.params[0]) and on.params[2] == 1.0 and on.tail[2] == 0.0  # set 3 to +1, index 0
    assert not any(i.command in (it.DO_SET_SERVO, it.DO_SPRAYER) for i in px4)


def test_px4_refuses_what_it_cannot_fly():
    with pytest.raises(AgriflyInputError, match="terrain"):
        FlightPlanSettings(autopilot="px4", altitude_frame="terrain")
    with pytest.raises(AgriflyInputError, match="actuator"):
        FlightPlanSettings(autopilot="px4", pump_servo=9)
    with pytest.raises(AgriflyInputError, match="servo output or a relay"):
        FlightPlanSettings(pump_actuator=1)


def test_a_hedge_the_climb_comes_back_down_to_is_found():
    z = np.zeros((201, 2001))
    # the climb is 6 m up 23.3 m from the launch point, 54 m before the start: a 3 m hedge there
    launch = 500.0 - 20.0 / TAKE_OFF_TAN
    hedge = int(round(launch + 6.0 / TAKE_OFF_TAN))
    z[:, hedge - 1:hedge + 2] = 3.0
    site, path = flat_site(z), straight()
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(len(path), bool))
    (problem,) = fp.problems()
    assert problem.startswith("take-off:") and "comes back within 3." in problem


def test_a_hill_under_the_climb_out_fails_the_take_off_before_the_line_ever_clears_the_margin():
    """Ground rising under the climb at 0.9 of its slope for 50 m from the launch, then falling away:
    the line is 0.1 TAKE_OFF_TAN s over it (at most 1.3 m, under the 5 m margin), so it never clears the margin
    before the hill's edge, where it has climbed 12.9 m; it must keep min(margin, 0.8 / 3.3 of the
    height climbed), PANS-OPS' obstacle clearance on departure."""
    launch = 500.0 - 20.0 / TAKE_OFF_TAN
    x = np.arange(2001.0)
    hill = np.where((x >= launch) & (x <= launch + 50.0), 0.9 * TAKE_OFF_TAN * (x - launch), 0.0)
    site, path = flat_site(np.tile(hill, (201, 1))), straight()
    (problem,) = build_flight_plan(spec_of(site, path), path).problems()
    got = re.match(r"take-off: the take-off at 14.0 deg passes ([\d.]+) m over the ground or an obstacle ([\d.]+) m "
                   r"from its ground end, ([\d.]+) m above that end", problem)
    clear, away, climbed = (float(v) for v in got.groups())
    # the shortfall min(5, k TAKE_OFF_TAN s) - 0.1 TAKE_OFF_TAN s, k = 0.8 / 3.3, grows over the whole hill (k TAKE_OFF_TAN s reaches
    # 5 m only at 80 m): the worst point is the hill's edge, 50 m out, 12.9 m up, 1.3 m over it
    assert abs(away - 50.0) <= CHECK_STEP_M and clear == pytest.approx(0.1 * climbed, abs=0.1)
    assert climbed == pytest.approx(50.0 * TAKE_OFF_TAN, abs=CHECK_STEP_M * TAKE_OFF_TAN) and clear < CLIMB_OUT_SHARE * climbed
    assert "(5 m), or where lower 24% of its height above that end" in problem
    fine = flat_site()  # the same line over flat ground keeps exactly its height climbed: it passes
    assert build_flight_plan(spec_of(fine, path), path).ok


def test_a_launch_in_a_coarse_cell_whose_highest_node_stands_above_it_counts_the_climb_out_from_there():
    """A 100 m DEM, flat at 0 m but for one node 4 m up beside the line: the cell maxima keep the
    launch point 4 m *under* their surface, so the line's clearance starts at -4 m.  The climb-out
    share is counted from that start (over the flat cells its clearance gains all it climbs, more
    than the 24 % asked); counted from zero its first 20 m would fail, though no launch there is higher."""
    from agrifly.flight.margin import CellMaxima
    from agrifly.flight.safety import Safety

    z = np.zeros((3, 21))
    z[2, 4] = 4.0  # the node (400, 100): the highest of the two cells over x in [300, 500] along y = 0
    ground = GridTerrain(z, origin=(0.0, -100.0), cell=100.0, name="coarse")
    site = Site(ground, GeoReference(46.5, 7.5, 600.0), "coarse")
    path = straight()
    safety = Safety(hazards=Hazards(high_ground=CellMaxima(ground)))
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), safety=safety,
                       flight_plan=FlightPlanSettings())
    fp = build_flight_plan(spec, path)
    assert fp.ok, fp.problems()
    launch = fp.sorties[0].home
    assert launch == pytest.approx((500.0 - 20.0 / TAKE_OFF_TAN, 0.0, 0.0), abs=0.05)  # 419.8 m east: in those cells
    assert fp.sorties[0].take_off["least_clearance_m"] == pytest.approx(5.0, abs=CHECK_STEP_M * TAKE_OFF_TAN)


def test_a_take_off_off_the_terrain_read_fails_and_a_closed_form_terrain_is_read_beyond_its_square():
    site, path = flat_site(), straight(x0=50.0)  # the launch point would lie 27 m west of the DEM
    assert "leaves the terrain read" in build_flight_plan(spec_of(site, path), path).problems()[0]
    hills = GaussianHills(np.array([[100.0, 100.0, 20.0, 30.0, 30.0]]), bounds=flat_site().terrain.bounds)
    z, known = height_beyond(hills, np.array([-500.0]), np.array([0.0]))
    assert known.all() and z[0] == pytest.approx(0.0, abs=1e-9)
    grid_z, grid_known = height_beyond(site.terrain, np.array([-5.0, 5.0]), np.array([0.0, 0.0]))
    assert grid_known.tolist() == [False, True]


def test_rising_ground_in_the_landing_strip_fails_the_landing_but_the_file_keeps_it():
    z = np.zeros((201, 2001))
    z[:, 1020:] = 10.0  # a 10 m step 43 m past the touchdown at 977 m
    site, path = flat_site(z), straight()
    fp = build_flight_plan(spec_of(site, path), path)
    assert any("the ground rises 10.0 m" in p for p in fp.problems())
    # the sequence from the path's last waypoint, its pump switched off there, then the landing
    assert commands(fp.sorties[0])[-4:] == [it.DO_LAND_START, it.NAV_WAYPOINT, it.DO_SET_SERVO, it.NAV_LAND]


def _falling_beyond(slope: float):
    """Flat ground to the default landing's touchdown at 900 + 20 / tan(14.5 deg) = 977.35 m, then falling at
    ``slope`` (m per m): 1 m cells, so the fall is exact at the nodes."""
    touch = 900.0 + 20.0 / TAN
    x = np.arange(2001.0)
    return flat_site(np.tile(np.where(x > touch, -slope * (x - touch), 0.0), (201, 1))), touch


def test_ground_falling_away_past_the_land_point_faster_than_the_flare_sinks_fails_the_landing():
    """The default aircraft (15 m/s, not flown in JSBSim) may land where the ground beyond falls no faster
    than ArduPlane's flare sinks (TECS_LAND_SINK, 0.25 m/s) at the approach speed, 0.9 x 15 m/s: 1.85 %."""
    assert strip_fall_limit(FixedWing()) == pytest.approx(0.25 / 13.5)
    path = straight()
    site, _ = _falling_beyond(0.01)
    assert build_flight_plan(spec_of(site, path), path).ok
    site, _ = _falling_beyond(0.03)
    fp = build_flight_plan(spec_of(site, path), path)
    (problem,) = fp.problems()
    got = re.fullmatch(r"landing: the ground falls ([\d.]+) m within (\d+) m past the land point, more than 0.1 m and "
                       r"the 1.85 % fall over which the aircraft touches down within the 108 m strip \(its float would "
                       r"follow the ground on past it\)", problem)
    fall, within = float(got.group(1)), float(got.group(2))
    assert fall == pytest.approx(0.03 * within, abs=0.06)  # the ground 3 % down where it lies farthest under 1.85 %
    assert fp.sorties[0].landing["strip_fall_limit_pct"] == pytest.approx(100 * 0.25 / 13.5)
    # a step down of STRIP_DIP_M (0.1 m) just past the land point is allowed, more is not
    for step, ok in ((0.09, True), (0.2, False)):  # 0.2 m 1.65 m out: more than 0.1 m + 1.85 % of 1.65 m
        z = np.zeros((201, 2001))
        z[:, int(900.0 + 20.0 / TAN) + 2:] = -step
        assert build_flight_plan(spec_of(flat_site(z), path), path).ok is ok
    # a preset's own, measured in JSBSim (benchmarks/landing_float.py): the aerosonde touches down within its strip
    # over ground falling at 3 %
    aerosonde = get_aircraft("aerosonde").aircraft
    assert strip_fall_limit(aerosonde) == 0.03
    assert FixedWing.from_dict(aerosonde.to_dict()).strip_fall_pct == 3.0
    with pytest.raises(AgriflyInputError, match="strip_fall_pct must be >= 0"):
        FixedWing(strip_fall_pct=-1.0)


def test_rtl_altitude_is_the_least_that_keeps_the_margin_home_and_on_the_circle():
    site, path = flat_site(), straight()
    fp = build_flight_plan(spec_of(site, path, finish="rtl"), path)
    (s,) = fp.sorties
    assert commands(s)[-1] == it.NAV_RETURN_TO_LAUNCH and fp.ok
    params = dict((name, value) for name, value, _ in fp.params)
    assert params["RTL_ALTITUDE"] == 5.0 and params["RTL_RADIUS"] == 60.0  # flat: the 5 m margin, rounded to 5 m
    # east along y = -30, then north: the way home cuts the corner, over a 30 m hill the path never meets
    east, north = straight(800.0, 1200.0, n=41), straight(-30.0, 40.0, n=8)
    east[:, 1] = -30.0
    north = np.column_stack([np.full(8, 1200.0), north[:, 0], north[:, 2]])
    path = np.concatenate([east, north[1:]])
    hill = np.zeros((201, 2001))
    hill[100:121, 950:971] = 30.0  # x 950-970, y 0-20: on the way from (1200, 40) to home (723, -30)
    fp = build_flight_plan(spec_of(flat_site(hill), path, finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok and dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 35.0  # 30 m + the 5 m margin


def test_a_return_to_launch_over_a_valley_deeper_than_the_ceiling_is_refused_and_another_way_flown():
    # the corner-cutting mission above, with a pit 140 m deep under the way home (x 900-1000, y -28 to 100):
    # at the 5 m RTL altitude that keeps the margin the way passes 145 m and more above the pit's floor, over the
    # 120 m ceiling (ArduPlane holds RTL_ALTITUDE above home whatever lies below; higher only rises further); so
    # do the lines home from a circle beside the end; the path flown back (along y = -30) keeps out of the pit
    east, north = straight(800.0, 1200.0, n=41), straight(-30.0, 40.0, n=8)
    east[:, 1] = -30.0
    north = np.column_stack([np.full(8, 1200.0), north[:, 0], north[:, 2]])
    path = np.concatenate([east, north[1:]])
    pit = np.zeros((201, 2001))
    pit[72:, 900:1001] = -140.0
    spec = spec_of(flat_site(pit), path, finish="rtl")
    from agrifly.flightplan.returns import build_climb_return, build_return

    _, plain, _ = build_return(spec, path, np.array([723.0, -30.0, 0.0]))
    assert not plain.ok and re.search(r"at 5 m above home, the least that keeps the margin, the way home rises "
                                      r"\d+ m over the ceiling \(120 m above the ground\)", plain.line), plain.line
    _, climbed, _ = build_climb_return(spec, path, np.array([723.0, -30.0, 0.0]))
    assert not climbed.ok and re.search(r"the way home from the (left|right) circle rises more than 120 m above the "
                                        r"ground", climbed.line), climbed.line
    fp = build_flight_plan(spec, path, np.zeros(len(path), bool))
    (back,) = [c for c in fp.sorties[0].checks if c.name == "return"]
    assert fp.ok and "along the path flown back" in back.line, fp.problems()  # it flies round the pit


def test_a_loiter_circle_at_home_over_a_pit_deeper_than_the_ceiling_refuses_every_return():
    # home at (400, 0) on flat ground; a pit 130 m deep under the east of its 60 m RTL circle (x 455-465): the
    # margin needs 5 m above home, the ceiling over the pit's floor leaves -10 m: no RTL_ALTITUDE can circle there
    from agrifly.flightplan.returns import build_retraced_return, build_return

    pit = np.zeros((201, 2001))
    pit[95:106, 455:466] = -130.0
    path = straight()
    spec = spec_of(flat_site(pit), path, finish="rtl")
    home = np.array([400.0, 0.0, 0.0])
    why = ("the 60 m loiter circle at home needs 5 m above home to keep the margin, but the ceiling (120 m above the "
           "ground under it and above home) leaves -10 m: no return to launch can circle there")
    _, plain, _ = build_return(spec, path, home)
    assert not plain.ok and plain.line == "return to launch: " + why
    _, back, _ = build_retraced_return(spec, path, home)  # whatever the way home, it ends on that circle
    assert not back.ok and back.line.endswith(why)
    _, flat, _ = build_return(spec_of(flat_site(), path, finish="rtl"), path, home)
    assert flat.ok


def test_a_take_off_line_over_a_valley_deeper_than_the_ceiling_is_refused():
    # the take-off climbs at 14 deg to the path's start 20 m up, 80 m back; a pit 130 m deep under its last
    # 20 m (x 480-495) puts the line 130 m and more above the pit's floor, over the 120 m ceiling
    pit = np.zeros((201, 2001))
    pit[95:106, 480:496] = -130.0
    path = straight()
    fp = build_flight_plan(spec_of(flat_site(pit), path), path, np.zeros(len(path), bool))
    assert any(re.fullmatch(r"take-off: the take-off line rises 1[34]\d m above the ground \d+ m from its ground end, "
                            r"over the ceiling \(120 m\)", p) for p in fp.problems()), fp.problems()
    assert build_flight_plan(spec_of(flat_site(), path), path, np.zeros(len(path), bool)).ok


def test_rtl_checks_the_turn_round_from_the_paths_end():
    # east at 20 m with home behind: ArduPlane turns round before it heads home. An 18 m hill beyond the
    # end, where a left turn at R_min (32.7 m, centre (900, 32.7)) passes (932.7, 32.7), is off the
    # straight line home; with the turn checked the RTL altitude must climb over it: 25 m, not 5 m
    path = straight()
    hill = np.zeros((201, 2001))
    hill[120:146, 925:941] = 18.0  # x 925-940, y 20-45
    fp = build_flight_plan(spec_of(flat_site(hill), path, finish="rtl"), path, np.zeros(len(path), bool))
    (s,) = fp.sorties
    assert fp.ok, fp.problems()
    assert dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 25.0  # 20 m at the end, climbing 5 m on the turn
    ac = FixedWing()
    tight = 15.0 ** 2 / (9.80665 * math.tan(math.radians(50.0)))  # at ROLL_LIMIT_DEG, 35 + 15 deg
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.figures["turn_radii_m"] == pytest.approx([tight, ac.r_min_m])
    # a 30 m hill on the right (y -45 to -20) cannot be cleared by a climb of 14.5 deg begun at the end, nor can a
    # 60 m circle beside the end be flown first (it leaves the 200 m wide terrain); the path flown back can: the
    # shortest turns round that begin to the right are refused, one that begins to the left is flown
    hill[:] = 0.0
    hill[55:81, 925:941] = 30.0
    fp = build_flight_plan(spec_of(flat_site(hill), path, finish="rtl"), path, np.zeros(len(path), bool))
    (back,) = [c for c in fp.sorties[0].checks if c.name == "return"]
    assert fp.ok, fp.problems()
    refused, chosen = back.figures["way_back"]["refused"], back.figures["way_back"]["turn_round"]
    assert refused and all(r.startswith("R") for r in refused) and chosen[0] == "L"
    # a 100 m path is too short to turn round on (1.5 R_min) and follow back, and the circles leave the terrain:
    # a way home is searched, leaving east as the aircraft flies, turning round to the left (clear of the hill)
    # within the 200 m width, down to the margin's 5 m (and the profile's 1 m and the tolerance's 1 m) and home
    path = straight(800.0, 900.0, n=21)
    site = flat_site(hill)
    fp = build_flight_plan(spec_of(site, path, finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.line.startswith("return to launch along a way home searched: ")
    way = np.array([item.xyz for item in s.items if item.what == "way back"])
    assert way[0, 0] > 900.0 and abs(way[0, 1]) < 5.0  # on east first
    assert np.all(way[:, 1] > -20.0) and way[:, 1].max() > 90.0  # round to the left, north of the hill
    assert way[-1] == pytest.approx([*s.home[:2], 7.0], abs=0.5)
    assert back.figures["way_searched"]["turn_radius_m"] == pytest.approx(1.5 * ac.r_min_m)
    assert_legs_keep(site, np.vstack([path[-1], way]), 5.0, 120.0)
    assert commands(s)[-len(way) - 1:] == [it.NAV_WAYPOINT] * len(way) + [it.NAV_RETURN_TO_LAUNCH]
    # the same path a metre above its 5 m margin, as a plan's end may be: no first primitive keeps the search's
    # 2 m slack inside the margin, so the way leaves along the margin itself first (and keeps it, checked)
    path = straight(800.0, 900.0, z=6.0, n=21)
    fp = build_flight_plan(spec_of(site, path, finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    way = np.array([item.xyz for item in s.items if item.what == "way back"])
    assert_legs_keep(site, np.vstack([path[-1], way]), 5.0, 120.0)
    # half a metre lower the lowest profile over the way would have to leave 1 m higher: refused, and why
    # (PX4, which agrifly writes no rally points for)
    path = straight(800.0, 900.0, z=5.5, n=21)
    (line,) = build_flight_plan(spec_of(site, path, finish="rtl", autopilot="px4"), path,
                                np.zeros(len(path), bool)).problems()
    assert line.endswith("nor along a way home searched: the way found (314 m): it would have to leave the end 1.0 m "
                         "higher to keep the margin ahead within the climb limit; no rally point is tried: agrifly "
                         "writes rally points for ArduPilot only (--autopilot ardupilot)")
    # an ArduPilot mission returns to a rally point instead, the nearest place to the end where the 60 m circle
    # keeps the 5 m margin within the 200 m of terrain and ArduPlane's return reaches it
    fp = build_flight_plan(spec_of(site, path, finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.line.startswith("return to a rally point ") and s.rally is not None
    assert back.figures["rally_point"] == list(s.rally) and commands(s)[-1] == it.NAV_RETURN_TO_LAUNCH
    assert s.rally[2] - s.home[2] == back.figures["rtl_altitude_m"] and s.rally[2] % 5.0 == 0.0  # home on 0 m ground
    assert abs(s.rally[1]) <= 100.0 - 60.0 + 1e-9  # its circle on the terrain read
    params = dict((n, v) for n, v, _ in fp.params)
    assert params["RALLY_LIMIT_KM"] == 0.0 and params["RALLY_INCL_HOME"] == 0.0 and params["RTL_RADIUS"] == 60.0
    assert "RTL_ALTITUDE" not in params  # the RTL flies to the rally point at its own altitude


def assert_legs_keep(site, legs, margin, ceiling):
    """Every metre of the legs ``(K, 3)`` ArduPlane flies, altitude linear along each, at least ``margin`` above
    the ground and at most ``ceiling``, read from the terrain itself."""
    for a, b in zip(legs[:-1], legs[1:]):
        q = a + np.linspace(0.0, 1.0, int(np.hypot(*(b - a)[:2])) + 2)[:, None] * (b - a)
        agl = q[:, 2] - site.terrain.height(q[:, 0], q[:, 1])
        assert agl.min() >= margin - 1e-6 and agl.max() <= ceiling


def wide_site(heights):
    """``heights`` (401, 2001) on 1 m cells, x 0-2000 m, y -200-200 m."""
    return Site(GridTerrain(heights, origin=(0.0, -200.0), cell=1.0, name="wide"), GeoReference(46.5, 7.5, 600.0), "wide")


def test_where_the_return_cannot_turn_home_it_circles_beside_the_end_first():
    # the 30 m hill of the last test, on a terrain wide enough for a circle: ArduPlane's own return turns over
    # it, a 60 m loiter circle to the left (centre (900, 60)) passes outside it at the end's 20 m
    path, hill = straight(), np.zeros((401, 2001))
    hill[220:246, 925:941] = 30.0
    fp = build_flight_plan(spec_of(wide_site(hill), path, finish="rtl"), path, np.zeros(len(path), bool))
    (s,) = fp.sorties
    assert fp.ok, fp.problems()
    assert commands(s)[-3:] == [it.NAV_LOITER_TO_ALT, it.NAV_WAYPOINT, it.NAV_RETURN_TO_LAUNCH]
    loiter, over_home, _ = s.items[-3:]
    assert loiter.params[:2] == (1.0, -60.0)  # heading required; negative radius: counter-clockwise, to the left
    assert loiter.xyz == pytest.approx((900.0, 60.0, 20.0))
    assert over_home.xyz == pytest.approx((*s.home[:2], 20.0))  # straight over home at the circle's altitude
    assert dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 20.0
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.figures["climb_circle"]["climb_m"] == 0.0


def test_an_end_below_a_ridge_climbs_on_the_circle_to_the_height_the_way_home_needs():
    # a 100 m ridge across the way home (x 780-820), open only where the path came through at 20 m (|y| < 10):
    # ArduPlane's return, turning round and climbing at 14.5 deg, cannot clear it; on the circle the aircraft
    # climbs the 85 m to 105 m (the ridge and the 5 m margin) in 85 / tan(14.5 deg) = 329 m, 0.87 of a lap
    path, ridge = straight(), np.zeros((401, 2001))
    ridge[:, 780:821] = 100.0
    ridge[190:211, 780:821] = 0.0
    fp = build_flight_plan(spec_of(wide_site(ridge), path, launch="air", finish="rtl"), path, np.zeros(len(path), bool))
    (s,) = fp.sorties
    assert fp.ok, fp.problems()
    loiter = s.items[-3]
    assert loiter.command == it.NAV_LOITER_TO_ALT and loiter.xyz == pytest.approx((900.0, 60.0, 105.0))
    assert loiter.params[0] == 1.0 and loiter.params[3] == 1.0  # leave headed for home, the leg from the exit point
    assert dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 105.0
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.figures["climb_circle"]["laps"] == pytest.approx(85.0 / TAN / (2 * math.pi * 60.0), abs=0.01)
    assert "85 m up to 105 m above home" in back.line
    # 30 m higher, the way home needs 135 m above home: over the 120 m ceiling, and on the circles; nor can the path
    # be flown back (the turn round to it, 4 radii back, crosses the ridge); a way home is searched: on east, round
    # and back through the gap the path came through, at the margin's height (5 m, the profile's 1 m and the
    # tolerance's 1 m)
    ridge[ridge > 0] = 130.0
    site = wide_site(ridge)
    fp = build_flight_plan(spec_of(site, path, launch="air", finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    assert back.line.startswith("return to launch along a way home searched: ")
    way = np.array([item.xyz for item in s.items if item.what == "way back"])
    assert way[0, 0] > 900.0 and way[-1] == pytest.approx([500.0, 0.0, 7.0], abs=0.5)
    legs = np.vstack([path[-1], way])
    assert_legs_keep(site, legs, 5.0, 120.0)
    dense = np.vstack([a + np.linspace(0.0, 1.0, 200)[:, None] * (b - a) for a, b in zip(legs[:-1], legs[1:])])
    assert np.all(np.abs(dense[(dense[:, 0] >= 779.0) & (dense[:, 0] <= 821.0), 1]) < 10.0)  # through the gap
    assert dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 5.0


def test_finish_none_ends_at_the_last_waypoint_and_checks_ardupilots_own_return():
    site, path = flat_site(), straight()
    fp = build_flight_plan(spec_of(site, path, finish="none"), path, np.zeros(len(path), bool))
    (s,) = fp.sorties
    assert commands(s)[-1] == it.NAV_WAYPOINT
    assert any(c.line.startswith("end of the mission, then ArduPlane's return to launch") for c in s.checks)
    assert "RTL_ALTITUDE" in [name for name, _, _ in fp.params]


def test_an_air_launch_begins_at_the_path_and_homes_on_the_ground_under_it():
    site, path = flat_site(), straight()
    fp = build_flight_plan(spec_of(site, path, launch="air"), path)
    (s,) = fp.sorties
    assert commands(s)[:2] == [it.DO_CHANGE_SPEED, it.NAV_WAYPOINT] and s.home == (500.0, 0.0, 0.0)


def test_a_tank_mission_gets_a_take_off_and_a_landing_per_sortie():
    site = flat_site()
    a, b = straight(500, 700, n=41), straight(700, 500, n=41)
    path = np.concatenate([a, b])
    sortie = np.repeat([0, 1], 41)
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(len(path), bool), sortie)
    assert len(fp.sorties) == 2
    assert [commands(s)[0] for s in fp.sorties] == [it.NAV_TAKEOFF] * 2
    assert [commands(s)[-1] for s in fp.sorties] == [it.NAV_LAND] * 2
    assert fp.sorties[0].home[0] < 500 < 700 < fp.sorties[1].home[0]  # each launched behind its own start


def test_waypoints_stay_within_the_tolerance_and_keep_the_switching_samples():
    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(0, 1, (400, 3)), axis=0)
    spray = rng.random(400) < 0.5
    kept = sprayer_waypoints(path, spray, 0.5)
    cmd = sprayer_commands(kept, spray)
    changes = np.nonzero(np.diff(spray[:-1].astype(int)))[0] + 1
    assert set(changes) <= set(kept.tolist())
    assert all(bool(spray[i]) == bool(c) for i, c in zip(kept, cmd) if c >= 0)


def test_the_l1_period_keeps_a_tight_turn_flown_as_legs_7_m_wide_of_the_plan():
    ac = FixedWing(airspeed_mps=25.0, max_bank_deg=30.0)
    l1 = 0.3183099 * 0.75 * l1_period(ac) * 25.0  # ArduPilot's L1 distance
    assert l1 ** 2 / (4 * 0.75 ** 2 * ac.r_min_m) == pytest.approx(7.0, rel=0.02)  # e = L1^2 / (4 z^2 R)
    assert l1_period(FixedWing(airspeed_mps=20.0, max_bank_deg=2.0)) == 17.0  # at most ArduPlane's default
    assert l1_period(FixedWing(airspeed_mps=10.0, max_bank_deg=60.0)) == 5.0  # at least 5 s
    assert rtl_radius(FixedWing()) == 60.0 and rtl_radius(FixedWing(airspeed_mps=40.0, max_bank_deg=20.0)) == 565.0


def test_altitude_frames_write_what_the_autopilot_reads():
    import json

    from agrifly.io.missionfiles import qgc_plan

    site, path = flat_site(), straight(z=20.0)
    for frame, mode, mav in (("amsl", 2, 0), ("relative", 1, 3), ("terrain", 4, 10)):
        fp = build_flight_plan(spec_of(site, path, altitude_frame=frame), path)
        doc = json.loads(qgc_plan(fp.sorties[0], fp, site.geo, site.terrain))
        wps = [i for i in doc["mission"]["items"] if i["command"] == 16]
        assert {(i["AltitudeMode"], i["frame"]) for i in wps} == {(mode, mav)}
        assert wps[0]["Altitude"] == {"amsl": 620.0, "relative": 20.0, "terrain": 20.0}[frame]


def around_a_hill(block=False):
    """A 200 m hill (radius 300 m, centre (1000, 0)) on flat ground, 2 m cells, x 0-2000 m, y -200-1000 m, and
    a path at 20 m round it on a semicircle of 800 m from (200, 0) to (1800, 0), arriving heading south;
    ``block``: a 50 m wall south of the end (x 1700-1900, y -100 to -20), where the aircraft turns round."""
    x, y = np.meshgrid(np.arange(0.0, 2001.0, 2.0), np.arange(-200.0, 1001.0, 2.0))
    z = np.where(np.hypot(x - 1000.0, y) < 300.0, 200.0, 0.0)
    if block:
        z[(x >= 1700) & (x <= 1900) & (y >= -100) & (y <= -20)] = 50.0
    site = Site(GridTerrain(z, origin=(0.0, -200.0), cell=2.0, name="hill"), GeoReference(46.5, 7.5, 600.0), "hill")
    t = np.linspace(0.0, math.pi, 2001)
    return site, np.column_stack([1000.0 - 800.0 * np.cos(t), 800.0 * np.sin(t), np.full(t.size, 20.0)])


def test_an_end_behind_a_hill_higher_than_the_ceiling_flies_the_path_back_round_it():
    # the way home from (1800, 0) crosses the hill, 205 m with the 5 m margin: over the 120 m ceiling, on a circle
    # too; the path flown back keeps to the flat ground: a Dubins turn round (radius 1.5 R_min, the derived path's
    # own) leaving the end at its 20 m and rejoining the path 4 turn radii back along it, then down to the lowest
    # the margin allows (5 m clearance, 1 m of the derived profiles, 1 m of waypoint tolerance: 7 m) and home,
    # where the return circles at the margin's 5 m
    site, path = around_a_hill()
    fp = build_flight_plan(spec_of(site, path, launch="air", finish="rtl"), path, np.zeros(len(path), bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    radius = 1.5 * FixedWing().r_min_m
    assert back.line.startswith("return to launch along the path flown back: a turn round (") and \
        f"radius {radius:.0f} m" in back.line
    assert back.figures["way_back"]["turn_radius_m"] == pytest.approx(radius)
    way = [item for item in s.items if item.what == "way back"]
    assert commands(s)[-len(way) - 1:] == [it.NAV_WAYPOINT] * len(way) + [it.NAV_RETURN_TO_LAUNCH]
    xyz = np.array([item.xyz for item in way])
    along = 800.0 * (math.pi - np.arctan2(xyz[:, 1], 1000.0 - xyz[:, 0]))  # back along the arc from the end, m
    rejoined = (xyz[:, 1] > 0.0) & (along > 4.0 * radius + 2.0)  # past the turn round, which dips south of the end
    assert rejoined.sum() >= 10 and np.all(np.abs(np.hypot(xyz[rejoined, 0] - 1000.0, xyz[rejoined, 1]) - 800.0) <= 1.0)
    assert xyz[-1] == pytest.approx([200.0, 0.0, 7.0], abs=0.5)
    # the legs ArduPlane flies, from the path's end (its last waypoint) on, altitude linear along each: every metre
    # of them at least the 5 m margin above the ground and under the 120 m ceiling, read from the terrain itself
    assert_legs_keep(site, np.vstack([path[-1], xyz]), 5.0, 120.0)
    assert dict((n, v) for n, v, _ in fp.params)["RTL_ALTITUDE"] == 5.0
    why = dict((n, w) for n, _, w in fp.params)["RTL_ALTITUDE"]
    assert "a failsafe RTL from anywhere else is not checked" in why  # behind the hill, 5 m is not safe
    # a wall where the aircraft turns round at the end, whichever way: no return passes, each says why
    site, path = around_a_hill(block=True)
    fp = build_flight_plan(spec_of(site, path, launch="air", finish="rtl"), path, np.zeros(len(path), bool))
    assert not fp.ok
    (line,) = fp.problems()
    assert line.startswith("return to launch: the way home needs more than the ceiling, 120 m above home")
    # each turn round's word, shortest first, meets the wall (57 m with the margins) before it can climb to it;
    # so does every first primitive of the way home searched, leaving south at the end's 20 m
    back, searched = line.split("; nor along the path flown back: ")[1].split("; nor along a way home searched: ")
    searched, rally = searched.split("; nor to a rally point: ")
    words = back.split(" / ")
    assert sorted(part.split(":")[0] for part in words) == ["LSL", "LSR", "RSL", "RSR"]
    assert all("higher to keep the margin ahead within the climb limit" in part for part in words)
    assert searched == "every way on from the path's end breaks the margin or the ceiling within one primitive"
    # nor can the return climb over the wall to any place where a rally point's circle fits, the nearest first
    assert re.fullmatch(r"none of the 400 nearest places where its loiter circle fits passes; the nearest: "
                        r"the turn and climb towards the rally point at the climb limit come within the margin .*; nor a "
                        r"way searched to the 3 nearest: every way on from the path's end breaks the margin or the "
                        r"ceiling within one primitive", rally), rally


def test_the_terrain_is_read_as_far_as_a_take_off_over_ground_falling_away_needs(tmp_path, monkeypatch):
    """Ground falling at 10 % west of the start (the 14 deg climb is steeper, tan 0.249; the 6 deg
    climb of the aerosonde-like aircraft below is not, tan 0.105) down to a plain 150 m lower, 1.5 km west:
    the take-off line from 60 m up meets the plain (1060 - 850) / 0.105 = 1,998 m behind the start,
    beyond the default 1 km read.  The site is read again, farther, until it holds the line."""
    from agrifly.flightplan.ends import room_for_ends, take_off_slope_rad
    from agrifly.terrain.site import open_source

    x = np.arange(-6000.0, 3001.0, 20.0)
    z = 1000.0 + 0.1 * np.maximum(x, -1500.0)
    dem = tmp_path / "slope.npz"
    np.savez(dem, heights=np.tile(z, (101, 1)), cell=20.0, origin=(-6000.0, -1000.0))
    ac = FixedWing(airspeed_mps=20.0, max_climb_deg=6.6, max_dive_deg=6.0)  # a 6 deg take-off (whole degrees)
    path = np.column_stack([np.linspace(0.0, 800.0, 41), np.zeros(41), 1000.0 + 0.1 * np.linspace(0.0, 800.0, 41) + 60.0])
    src = open_source(dem=dem)
    around = [("path", (0.0, 0.0)), ("path", (800.0, 0.0))]
    first = src.load(around=around)
    assert first.terrain.bounds.xmin == pytest.approx(-1000.0, abs=20.0)
    settings = FlightPlanSettings(finish="none")
    spec = MissionSpec(first, start=tuple(path[0]), end=tuple(path[-1]), aircraft=ac, flight_plan=settings)
    assert "the take-off line leaves the terrain read" in build_flight_plan(spec, path).problems()[0]
    search, wide, wider = room_for_ends(src, first, around, ac, settings, path[0], path[-1])
    # the search keeps the 1 km read (flat ground's reach, 60 / 0.105 x 1.5 = 856 m): a wider one would change
    # the plan; the checks read as far as the take-off needs
    run = 210.0 / math.tan(take_off_slope_rad(ac))
    assert search is first and run == pytest.approx(1998.1, abs=1.0) and wide.terrain.bounds.xmin < -run
    fp = build_flight_plan(MissionSpec(first, start=tuple(path[0]), end=tuple(path[-1]), aircraft=ac,
                                       flight_plan=settings, check_site=wide), path)
    assert fp.ok, fp.problems()
    assert fp.sorties[0].take_off["run_m"] == pytest.approx(run, abs=0.5)
    # the wider read a plan not flyable searches again reaches 1.5 times the search's 1 km (east, the DEM ends at 3 km)
    assert wider.terrain.bounds.xmin == pytest.approx(-1500.0, abs=20.0)
    assert wider.terrain.bounds.xmax == pytest.approx(800.0 + 1500.0, abs=20.0)
    # an airborne start and no landing need no room: the first read is kept for both
    air = FlightPlanSettings(launch="air", finish="none")
    assert room_for_ends(src, first, around, ac, air, path[0], path[-1])[:2] == (first, first)
    # a read the DEM's cell limit refuses is not made: the checks then say the line leaves the read
    import agrifly.terrain.dem as dem_module
    monkeypatch.setattr(dem_module, "MAX_DEM_CELLS", first.terrain.heights.size + 1)
    assert room_for_ends(src, first, around, ac, settings, path[0], path[-1]) == (first, first, None)


def test_a_tailwind_draws_the_take_off_and_the_landing_as_shallow_as_the_climb_and_sink_fly_them_over_the_ground():
    """Flying east with 5 m/s from the west (behind): the take-off's climb at 14 deg to the air at 15 m/s rises
    ``15 sin(14)`` m for every ``15 cos(14) + 5`` m over the ground (a return's, at 14.5 deg, likewise); the glide, at the approach airspeed
    0.9 x 15 m/s, ``13.5 sin(14.5)`` for ``13.5 cos(14.5) + 5``; the float strip 8 s at 13.5 + 5 m/s.  A
    headwind changes nothing (not counted on), a crosswind neither."""
    from dataclasses import replace

    from agrifly.flightplan.ends import float_strip_m, over_ground_rad, tailwind_mps
    from agrifly.spray.drift import Weather, Wind

    g, t = math.radians(14.5), math.radians(14.0)
    up = lambda v, w, g=g: v * math.sin(g) / (v * math.cos(g) + w)  # noqa: E731
    assert math.tan(over_ground_rad(g, 15.0, 5.0)) == pytest.approx(up(15.0, 5.0), rel=1e-12)
    assert over_ground_rad(g, 15.0, 0.0) == over_ground_rad(g, 15.0, -4.0) == pytest.approx(g, rel=1e-15)
    assert float_strip_m(15.0, 5.0) == pytest.approx(8.0 * 18.5) and float_strip_m(15.0, -3.0) == float_strip_m(15.0)
    west = Wind(5.0, 270.0)
    assert tailwind_mps(west, (1.0, 0.0)) == pytest.approx(5.0) and tailwind_mps(west, (-2.0, 0.0)) == pytest.approx(-5.0)
    assert tailwind_mps(west, (0.0, 1.0)) == pytest.approx(0.0, abs=1e-12) and tailwind_mps(None, (1.0, 0.0)) == 0.0
    site, path = flat_site(), straight()
    calm = spec_of(site, path)
    for wind, climb, glide, strip in ((west, up(15.0, 5.0, t), up(13.5, 5.0), 8.0 * 18.5),
                                      (Wind(5.0, 90.0), TAKE_OFF_TAN, TAN, 8.0 * 13.5),  # a headwind
                                      (Wind(5.0, 0.0), TAKE_OFF_TAN, TAN, 8.0 * 13.5)):  # from the north: across
        fp = build_flight_plan(replace(calm, weather=Weather(wind=wind)), path, np.zeros(len(path), bool))
        (s,) = fp.sorties
        assert fp.ok, fp.problems()
        take_off, land = s.items[0], s.items[-1]
        assert s.home == pytest.approx((500.0 - 20.0 / climb, 0.0, 0.0), abs=0.05)
        assert take_off.params[0] == 14.0  # NAV_TAKEOFF's pitch: the climb to the air, in whole degrees
        assert land.xyz == pytest.approx((900.0 + 20.0 / glide, 0.0, 0.0), abs=0.05)
        assert s.landing["strip_m"] == pytest.approx(strip)
        # the flare's sink per second, over the ground the float crosses in one: 0.25 m/s over 13.5 (+ 5) m/s
        assert s.landing["strip_fall_limit_pct"] == pytest.approx(100.0 * 0.25 / (strip / 8.0))
    # a return turns through every heading: it is checked climbing as a tailwind of the whole wind speed lets it
    from agrifly.flightplan.returns import climb_over_ground

    assert climb_over_ground(calm) == pytest.approx(TAN, rel=1e-12)
    assert climb_over_ground(replace(calm, weather=Weather(wind=Wind(5.0, 0.0)))) == pytest.approx(up(15.0, 5.0))
    assert "a 108 m climb at 10.5 deg over the ground, with 5.0 m/s from behind to the path's start" in \
        build_flight_plan(replace(calm, weather=Weather(wind=west)), path, np.zeros(len(path), bool)).sorties[0].checks[0].line


def test_every_sorties_return_is_checked_at_the_one_rtl_altitude_written():
    """mission.param holds one RTL_ALTITUDE, the highest any sortie needs; a tank mission's sorties had been checked
    and reported at their own (10 m) and flown at the 15 m written (found by a review helper)."""
    from dataclasses import replace

    from agrifly.mission import cover

    small = FixedWing(airspeed_mps=10.0, max_bank_deg=40.0, swath_m=10.0, spray_agl_min_m=5.0, spray_agl_max_m=15.0,
                      min_clearance_m=3.0)
    r = cover("map1", "115,55;160,55;160,85;115,85", aircraft=small, spray_agl_m=8.0, tank_l=0.3)
    spec = replace(r.spec, flight_plan=FlightPlanSettings(finish="rtl"))
    fp = build_flight_plan(spec, r.path, r.spray, r.sortie)
    assert len(fp.sorties) > 2
    written = fp.parameters["RTL_ALTITUDE"]
    lines = [c.line for s in fp.sorties for c in s.checks if c.name == "return"]
    assert all(f"{written:g} m above home" in line for line in lines), lines


def test_a_px4_landing_follows_a_waypoint_even_where_the_pump_is_switched_off_at_the_last_one():
    """PX4's FeasibilityChecker::checkFixedWindLandApproach checks the glide only when the item before NAV_LAND has
    a position; the pump-off item after the last waypoint had stood there, so PX4 never checked the glide."""
    site, path = flat_site(), straight(n=81)
    spray = np.ones(81, bool)  # sprayed to the path's end: the pump goes off at the last waypoint
    items = build_flight_plan(spec_of(site, path, autopilot="px4", pump_actuator=3), path, spray).sorties[0].items
    land = next(k for k, i in enumerate(items) if i.command == it.NAV_LAND)
    before, pump_off, last = items[land - 1], items[land - 2], items[land - 3]
    assert before.command == it.NAV_WAYPOINT and before.xyz == last.xyz == (900.0, 0.0, 20.0)
    assert pump_off.command == it.DO_SET_ACTUATOR and pump_off.params[2] == -1.0  # off, then the repeat
    assert [i.command for i in items].count(it.DO_LAND_START) == 1 and items[land - 4].command == it.DO_LAND_START
    fp = build_flight_plan(spec_of(site, path, autopilot="px4", pump_actuator=3), path, spray)
    counted = next(c for c in fp.sorties[0].checks if c.name == "waypoints").figures["count"]
    # the repeat is not a waypoint of its own: the summary's and the line's counts are the check's (one more before)
    assert fp.to_dict(site.geo)["sorties"][0]["waypoints"] == counted == sum(i.command == it.NAV_WAYPOINT
                                                                             for i in items) - 1
    from agrifly.io.report import flight_plan_line
    assert f"1 sortie(s), {counted} waypoints," in flight_plan_line(fp)
    ardupilot = build_flight_plan(spec_of(site, path), path, spray).sorties[0].items  # ArduPlane: from prev_WP
    land = next(k for k, i in enumerate(ardupilot) if i.command == it.NAV_LAND)
    assert ardupilot[land - 1].command == it.DO_SET_SERVO and ardupilot[land - 2].xyz == (900.0, 0.0, 20.0)


def test_the_mission_files_line_of_several_sorties_says_whose_figures_it_shows():
    """With several sorties the line showed the first sortie's checks ("49 within 1.00 m") as if they were the
    mission's 248 waypoints' (a review of 2026-12-25)."""
    from agrifly.io.report import flight_plan_line

    site, path = flat_site(), straight(n=81)
    sortie = np.repeat([1, 2], [40, 41])
    fp = build_flight_plan(spec_of(site, path, launch="air", finish="none"), path, np.zeros(81, bool), sortie=sortie)
    assert len(fp.sorties) == 2 and fp.ok, fp.problems()
    line = flight_plan_line(fp)
    assert "(2 sortie(s), " in line and ": every sortie's checks passed; sortie 1 of 2: " in line
    assert line.endswith("; summary.json's flight_plan.sorties has each")


def test_a_px4_mission_s_end_is_not_checked_as_ardupilot_s_and_a_flight_output_taken_for_the_pump_is_said():
    """A PX4 mission ending in the air loiters round its last waypoint (PX4's mission mode), not ArduPlane's
    return to launch, which had been checked and passed for it; a PX4 return is flown at its RTL_RETURN_ALT, which
    no file agrifly writes sets; a pump on servo 3 takes ArduPlane's throttle (a review, 2026-12-25)."""
    import warnings

    site, path = flat_site(), straight()
    none = build_flight_plan(spec_of(site, path, autopilot="px4", finish="none", launch="air"), path,
                             np.zeros(len(path), bool))
    end = next(c for c in none.sorties[0].checks if c.name == "end")
    assert not end.ok and "PX4 loiters round its last waypoint" in end.line and not none.ok
    rtl = build_flight_plan(spec_of(site, path, autopilot="px4", finish="rtl", launch="air"), path,
                            np.zeros(len(path), bool))
    ret = next(c for c in rtl.sorties[0].checks if c.name == "return")
    assert ret.line.endswith("PX4 returns at its RTL_RETURN_ALT, which agrifly does not write: set it to that altitude")
    ardu = build_flight_plan(spec_of(site, path, finish="none", launch="air"), path, np.zeros(len(path), bool))
    assert next(c for c in ardu.sorties[0].checks if c.name == "return").line.startswith("end of the mission, then "
                                                                                           "ArduPlane's return")
    with pytest.warns(UserWarning, match=r"servo output 3: ArduPlane's default for it is the throttle"):
        build_flight_plan(spec_of(site, path, pump_servo=3), path, np.zeros(len(path), bool))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # servo 9, the default: nothing to say
        build_flight_plan(spec_of(site, path), path, np.zeros(len(path), bool))


# Waypoints thinned from a path: their legs, as the autopilot flies them, keep the margin the path keeps.

def test_legs_are_flown_with_the_altitude_linear_along_each_and_measured_against_the_margin():
    site = flat_site()
    spec = spec_of(site, np.array([[500.0, 0, 10], [600, 0, 20]]))
    legs = legs_flown(spec, np.array([[500.0, 0, 10], [600, 0, 20], [600, 30, 20]]))
    assert len(legs.xyz) == 1 + 50 + 15  # 100 m and 30 m in 2 m steps
    assert legs.leg.tolist() == [0] * 51 + [1] * 15  # the first sample starts leg 0; a junction ends its leg
    assert np.nonzero(legs.at_waypoint)[0].tolist() == [0, 50, 65]
    assert legs.agl_m[25] == pytest.approx(15.0)  # half way up the climb: flat ground at 0 m
    assert legs.short_m == pytest.approx(spec.clearance_m - legs.xyz[:, 2])
    assert legs.along_m[-1] == pytest.approx(130.0)  # measured horizontally
    assert legs.known.all() and not legs.in_zone.any() and LEG_STEP_M == 2.0


def ridge():
    """Flat ground with a ridge across it at x = 700 m, 10 m high, flanks 1 in 20 from 500 to 900 m; a path 0.5 m above the margin
    over it, a sample every 5 m."""
    x = np.arange(2001.0)
    heights = np.broadcast_to(np.maximum(0.0, 10.0 - np.abs(x - 700.0) / 20.0), (201, 2001)).copy()
    site = flat_site(heights)
    xs = np.linspace(500.0, 900.0, 81)
    spec = spec_of(site, np.array([[500.0, 0, 20], [900, 0, 20]]))  # for its margin
    path = np.column_stack([xs, np.zeros(81), np.maximum(0.0, 10.0 - np.abs(xs - 700.0) / 20.0) + spec.clearance_m + 0.5])
    return site, path


def test_a_leg_that_cuts_across_a_ridge_keeps_the_sample_on_its_crest():
    site, path = ridge()
    spec = spec_of(site, path, waypoint_tolerance_m=20.0)
    # Douglas-Peucker at 20 m keeps the ends only: the crest is 10 m from their chord, which passes 9.5 m into the
    # margin over it (10 m of ridge less the path's 0.5 m above the margin)
    assert legs_flown(spec, path[[0, 80]]).short_m.max() == pytest.approx(9.5)
    kept = kept_clear(spec, path, np.array([0, 80]))
    assert kept.tolist() == [0, 40, 80]  # the crest: the flanks are straight, so its two legs are the path
    assert legs_flown(spec, path[kept]).short_m.max() == pytest.approx(-0.5)
    (sortie,) = build_flight_plan(spec, path, np.zeros(len(path), bool)).sorties
    assert [int(i) for i in sortie.waypoint_samples if i >= 0] == [0, 40, 80]
    check = next(c for c in sortie.checks if c.name == "waypoints")
    assert check.figures["kept_for_margin"] == 1
    assert check.line == ("waypoints: 3 within 0.00 m of the path (tolerance 20 m), 1 of them kept where a leg between "
                          "the others broke the margin, the ceiling or a no-fly zone's")


def test_a_leg_of_one_segment_is_the_path_itself_and_a_clear_leg_is_left_alone():
    site, path = ridge()
    spec = spec_of(site, path)
    low = path.copy()
    low[40:42, 2] -= 3.0  # the path itself 2.5 m into the margin on its crest: no waypoint can mend that
    kept = kept_clear(spec, low, np.arange(0, 81, 1))
    assert kept.tolist() == list(range(81))
    # nor can more waypoints mend a leg over it: it is left as thinned (refined, its waypoints had ended 2 m apart,
    # closer than the acceptance radius allows, on an unflyable cover of map1), 9.5 m into the margin over the crest
    assert kept_clear(spec, low, np.array([0, 80])).tolist() == [0, 80]
    assert kept_clear(spec, path, np.array([0, 80])).tolist() == [0, 40, 80]  # where the path keeps it, refined
    assert kept_clear(spec, path, np.array([0, 40, 80])).tolist() == [0, 40, 80]
    (sortie,) = build_flight_plan(spec, path, np.zeros(len(path), bool)).sorties  # 1 m: the flanks' chords
    assert next(c for c in sortie.checks if c.name == "waypoints").figures["kept_for_margin"] == 0


def test_a_waypoint_reached_at_once_fails_the_acceptance_check_only_where_it_takes_the_aircraft_off_the_path():
    """ArduPlane completes a waypoint within its acceptance radius r and heads for the next: a waypoint less than 2 r
    past the one before may be completed at once.  On a straight line that costs nothing (a sprayer's switch
    waypoint 2 m from a thinned one had failed the Jacksboro cover's files at the default 2 m); round a corner it
    puts the aircraft off the path by as much as the skipped waypoint lies from its neighbours' line."""
    site = flat_site()
    line = straight(n=201)  # 2 m samples, 500 to 900 m
    spray = np.zeros(201, bool)
    spray[1:150] = True  # switched on 2 m after the start: waypoints 2 m apart on a straight line
    fp = build_flight_plan(spec_of(site, line), line, spray)
    assert "acceptance" not in {c.name for c in fp.sorties[0].checks}, fp.problems()
    # a dog-leg: 3 m east, then 1.5 m north, then on east; the waypoint at the kink lies 1.2 m off its neighbours' line
    corner = np.array([[500.0, 0, 20], [600, 0, 20], [603, 0, 20], [604, 1.5, 20], [700, 1.5, 20], [800, 1.5, 20]])
    spray = np.zeros(len(corner), bool)
    spray[1:4] = True  # every kink a switch: each a waypoint
    spec = spec_of(site, corner, acceptance_m=2.0, waypoint_tolerance_m=1.0)
    (check,) = [c for c in build_flight_plan(spec, corner, spray).sorties[0].checks if c.name == "acceptance"]
    def off(a, p, b):  # the distance of p from the line a-b: |(b - a) x (a - p)| / |b - a|
        return float(np.linalg.norm(np.cross(b - a, a - p)) / np.linalg.norm(b - a))

    # waypoints 3 (3 m past 2) and 4 (1.8 m past 3) may be reached at once: 1.05 and 1.48 m off their neighbours' lines
    cuts = [off(*corner[1:4]), off(*corner[2:5])]
    assert cuts == pytest.approx([4.5 / math.hypot(4, 1.5), 144.0 / math.hypot(97, 1.5)])
    assert check.figures["largest_cut_m"] == pytest.approx(max(cuts))
    assert "the 1.8 m leg to waypoint 4, which may be reached at once, the aircraft then 1.5 m off the path" in check.line
    roomy = spec_of(site, corner, acceptance_m=2.0, waypoint_tolerance_m=1.5)  # within the tolerance: passes
    assert "acceptance" not in {c.name for c in build_flight_plan(roomy, corner, spray).sorties[0].checks}
    wide = build_flight_plan(spec_of(site, line, acceptance_m=11.0), line, np.ones(201, bool))
    assert "beyond half the swath (10 m)" in next(c.line for c in wide.sorties[0].checks if c.name == "acceptance")
