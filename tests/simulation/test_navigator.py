"""ArduPlane's mission logic and L1 laws, flown by a point-mass aircraft (no JSBSim): hand-checkable cases."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from agrifly.errors import AgriflyInputError
from agrifly.flight.aircraft import G
from agrifly.flightplan import items as it
from agrifly.flightplan.items import Item
from agrifly.simulation import l1
from agrifly.simulation.ardupilot import PlaneParameters, planned_track, pump_after
from agrifly.simulation.autopilot import Gains
from agrifly.simulation.navigator import MissionGuide

PUMP = ("servo", 9, 1900, 1100)


def wp(x, y, z, acceptance=2.0):
    return Item(it.NAV_WAYPOINT, (0.0, acceptance, 0.0, 0.0), (float(x), float(y), float(z)), "waypoint")


def servo(pwm, channel=9):
    return Item(it.DO_SET_SERVO, (float(channel), float(pwm), 0.0, 0.0), None, "pump")


def fly(guide, start, heading_deg, v=20.0, dt=0.02, t_max=400.0, climb=3.0, sink=3.0):
    """A point mass: the bank it is asked for at once, the height towards the demand (TECS-like,
    5 s) within the climb and sink rates, the full climb rate at full throttle; returns the
    positions and the demands."""
    x, y, z = start
    psi = math.radians(heading_deg)
    guide.start(x, y, z)
    log = []
    for _ in range(int(t_max / dt)):
        st = SimpleNamespace(x=x, y=y, z=z, ve=v * math.sin(psi), vn=v * math.cos(psi))
        d = guide.step(st, v, dt)
        log.append((x, y, z, d.z, d.phi, guide.pumping, guide.mode))
        if guide.done:
            break
        psi += G * math.tan(d.phi) / v * dt
        z += (climb if d.throttle_max else max(-sink, min(climb, d.climb_ff + (d.z - z) / 5.0))) * dt
        x += v * math.sin(psi) * dt
        y += v * math.cos(psi) * dt
    return np.array([r[:5] for r in log]), log


def guide_of(items, home=(0.0, 0.0, 0.0), **params):
    p = PlaneParameters.from_file_values(params)
    return MissionGuide(items, home, p, Gains(), 20.0, lambda x, y: 0.0, PUMP, airborne=True)


def test_the_l1_laws_closed_forms():
    # on the leg, flying along it: no demand; off it by e (small), still along: K V^2 (e / L1) / L1
    acc, xt, _ = l1.waypoint(0.0, 50.0, 0.0, 20.0, (0.0, 0.0), (0.0, 500.0), 60.0, 2.25, 0.0, 0.0)
    assert acc == pytest.approx(0.0) and xt == pytest.approx(0.0)
    acc, xt, _ = l1.waypoint(3.0, 50.0, 0.0, 20.0, (0.0, 0.0), (0.0, 500.0), 60.0, 2.25, 0.0, 0.0)
    assert xt == pytest.approx(-3.0)  # 3 m right (east) of a northward leg: negative, as ArduPilot's
    assert acc == pytest.approx(-2.25 * 400.0 * (3.0 / 60.0) / 60.0, rel=1e-9)  # turn left, back to it
    # heading hold 90 deg off: 2 V omega_A
    assert l1.heading_hold(20.0, 0.0, 0.0, 17.0) == pytest.approx(-2.0 * 20.0 * 4.4428 / 17.0)
    # on a 100 m clockwise circle at its tangent speed: the centripetal V^2 / R exactly
    acc, err, on = l1.loiter(100.0, 0.0, 0.0, -20.0, (0.0, 0.0), 100.0, 1.0, 60.0, 17.0, 0.75)
    assert on and err == pytest.approx(0.0) and acc == pytest.approx(400.0 / 100.0)
    assert l1.turn_distance(90.0, 60.0, math.radians(45.0)) == pytest.approx(30.0)
    assert l1.turn_distance(90.0, 60.0, math.radians(120.0)) == pytest.approx(60.0)
    assert l1.l1_distance(0.75, 17.0, 20.0) == pytest.approx(0.75 * 17.0 * 20.0 / math.pi, rel=1e-6)


def test_waypoints_are_taken_in_order_and_the_pump_switches_at_its_waypoint():
    items = [wp(0, 300, 50), servo(1900), wp(0, 600, 50), servo(1100), wp(300, 900, 50)]
    guide = guide_of(items)
    track, _ = fly(guide, (0.0, -100.0, 50.0), 0.0)
    events = [e for e in guide.events if e.what.startswith("pump")]
    assert [e.what for e in events] == ["pump on", "pump off"]
    # taken within the 2 m acceptance radius: on the spot, on a straight leg
    assert [math.hypot(e.x - 0.0, e.y - y) <= 2.0 + 0.4 for e, y in zip(events, (300, 600))] == [True, True]
    assert guide.done and guide.mode == "rtl"  # the mission ends: ArduPlane returns to launch


def test_altitude_slopes_follow_ardupilots_rules():
    # above 20 m relative: a 30 m climb over 300 m is a linear slope (ALT_SLOPE_MIN 15 m)
    items = [wp(0, 0, 50), wp(0, 300, 80), wp(0, 600, 80)]
    guide = guide_of(items)
    track, log = fly(guide, (0.0, -200.0, 50.0), 0.0)
    mid = np.argmin(np.abs(track[:, 1] - 150.0))
    assert track[mid, 3] == pytest.approx(65.0, abs=0.5)  # the demand halfway up the leg
    # the same climb below 20 m relative is asked for at once; a change under ALT_SLOPE_MIN is too
    for items, home in (([wp(0, 0, 10), wp(0, 300, 40), wp(0, 600, 40)], (0.0, 0.0, 0.0)),
                        ([wp(0, 0, 50), wp(0, 300, 60), wp(0, 600, 60)], (0.0, 0.0, 0.0))):
        guide = guide_of(items, home)
        track, _ = fly(guide, (0.0, -200.0, items[0].xyz[2]), 0.0)
        first = np.argmax(track[:, 1] > 5.0)
        assert track[first, 3] == pytest.approx(items[1].xyz[2])
    # with ALT_SLOPE_MIN 1 (agrifly's mission.param) the 10 m change is a slope again
    guide = guide_of([wp(0, 0, 50), wp(0, 300, 60), wp(0, 600, 60)], ALT_SLOPE_MIN=1)
    track, _ = fly(guide, (0.0, -200.0, 50.0), 0.0)
    assert track[np.argmin(np.abs(track[:, 1] - 150.0)), 3] == pytest.approx(55.0, abs=0.5)



def test_a_slope_rebuilt_from_above_keeps_the_leg():
    # a 30 m climb over 300 m; the aircraft 10 m above the slope (> ALT_SLOPE_MAXHGT 5 m) a third of
    # the way up: ArduPlane rebuilds the slope from its altitude to the waypoint's (offset divided by
    # the remaining proportion, set_target_altitude_proportion) and keeps the lateral leg
    items = [wp(0, 0, 50), wp(0, 300, 80), wp(0, 600, 80)]
    guide = guide_of(items)
    guide.start(0.0, -1.0, 50.0)
    d = None
    for y in np.arange(-1.0, 100.0, 0.5):  # along the first leg to the first waypoint
        d = guide.step(SimpleNamespace(x=0.0, y=float(y), z=50.0, ve=0.0, vn=20.0), 20.0, 0.025)
    assert guide.index == 1 and guide.leg.a[:2] == (0.0, 0.0)
    d = guide.step(SimpleNamespace(x=0.0, y=100.0, z=70.0, ve=0.0, vn=20.0), 20.0, 0.025)
    assert d.z == pytest.approx(70.0)  # the new slope starts at the aircraft: (80 - 70) / (2/3) = 15 m
    assert guide.leg.a[:2] == (0.0, 0.0) and guide.leg.offset == pytest.approx(15.0)
    d = guide.step(SimpleNamespace(x=0.0, y=200.0, z=75.0, ve=0.0, vn=20.0), 20.0, 0.025)
    assert d.z == pytest.approx(75.0)  # 80 - 15 * (1/3), on the same leg
    # off to the side of the leg, the L1 law still steers back to the leg from (0, 0) to (0, 300)
    d = guide.step(SimpleNamespace(x=20.0, y=250.0, z=95.0, ve=0.0, vn=20.0), 20.0, 0.025)
    assert d.phi < 0 and guide.leg.a[:2] == (0.0, 0.0)

def test_speed_commands_and_other_outputs_are_obeyed_or_noted():
    items = [Item(it.DO_CHANGE_SPEED, (0.0, 18.0, -1.0, 0.0)), Item(it.DO_CHANGE_SPEED, (0.0, 40.0, -1.0, 0.0)),
             servo(1500, channel=5), wp(0, 300, 50)]
    guide = guide_of(items, AIRSPEED_MIN=12, AIRSPEED_MAX=25)
    guide.start(0.0, 0.0, 50.0)
    assert guide.v_dem == 18.0  # 40 m/s lies above AIRSPEED_MAX: ignored, as ArduPlane does
    assert any("40 m/s ignored" in n for n in guide.notes) and any("servo 5" in n for n in guide.notes)


def test_relays_follow_ardupilots_on_off_toggle():
    relay = ("relay", 2, 0, 0)
    on = Item(it.DO_SET_RELAY, (1.0, 1.0, 0.0, 0.0))
    toggle = Item(it.DO_SET_RELAY, (1.0, 2.0, 0.0, 0.0))
    other = Item(it.DO_SET_RELAY, (0.0, 1.0, 0.0, 0.0))
    assert pump_after(on, relay, False) is True and pump_after(toggle, relay, True) is False
    assert pump_after(other, relay, False) is None  # relay 1 (instance 0) is not the pump's relay 2
    xyz, spray = planned_track([wp(0, 0, 10), on, wp(0, 100, 10), toggle, wp(0, 200, 10)], (0, -50, 0), relay)
    assert spray.tolist() == [False, True, False, False]  # on from the first waypoint, toggled off after the second


def test_a_take_off_holds_its_course_and_completes_at_its_height():
    items = [Item(it.NAV_TAKEOFF, (10.0, 0.0, 0.0, 0.0), (0.0, 0.0, 30.0)), wp(0, 800, 30)]
    p = PlaneParameters.from_file_values({})
    guide = MissionGuide(items, (0.0, 0.0, 0.0), p, Gains(), 20.0, lambda x, y: 0.0, PUMP)
    track, log = fly(guide, (0.0, 0.0, 2.0), 30.0, climb=2.0)
    done = next(e for e in guide.events if e.what == "take-off complete")
    assert done.z > 30.0 and guide.events[0].what == "NAV_TAKEOFF started"
    climb = [r for r in log if r[6] == "takeoff"]
    assert all(abs(r[4]) <= math.radians(5.0) + 1e-9 for r in climb if r[2] < 10.0)  # wings level below 10 m


def test_rtl_circles_home_once_and_autoland_jumps_to_the_landing():
    guide = guide_of([wp(0, 300, 60), Item(it.NAV_RETURN_TO_LAUNCH)], RTL_ALTITUDE=60, RTL_RADIUS=80)
    track, _ = fly(guide, (0.0, -100.0, 60.0), 0.0)
    assert guide.done and "circled it once at 60 m" in guide.outcome
    ring = np.hypot(track[-300:, 0], track[-300:, 1])
    assert ring == pytest.approx(80.0, abs=8.0)
    items = [wp(0, 300, 60), Item(it.NAV_RETURN_TO_LAUNCH), Item(it.DO_LAND_START),
             wp(0, -300, 30), Item(it.NAV_LAND, (0, 0, 0, 0), (0.0, 0.0, 0.0))]
    guide = guide_of(items, RTL_AUTOLAND=2)
    guide.start(0.0, -100.0, 60.0)
    fly(guide, (0.0, -100.0, 60.0), 0.0)
    assert any("RTL_AUTOLAND 2" in e.what for e in guide.events) and guide.land is not None


def test_rtl_flies_to_the_rally_point_ardupilot_chooses():
    """``AP_Rally::calc_best_rally_or_home_location``: the nearest rally point (horizontally) from where the RTL
    begins, at its own altitude; home beyond ``RALLY_LIMIT_KM`` (0: no limit), or when ``RALLY_INCL_HOME`` is 1
    and home is nearer."""
    rally = [(0.0, 1000.0, 90.0), (400.0, 300.0, 70.0)]
    items = [wp(0, 300, 60), Item(it.NAV_RETURN_TO_LAUNCH)]

    def guide(**params):
        p = PlaneParameters.from_file_values({"RTL_ALTITUDE": 60, "RTL_RADIUS": 80, **params})
        return MissionGuide(items, (0.0, 0.0, 0.0), p, Gains(), 20.0, lambda x, y: 0.0, PUMP, airborne=True, rally=rally)

    g = guide()  # ArduPlane's defaults: RALLY_LIMIT_KM 5, RALLY_INCL_HOME 0
    assert g.rtl_target(0.0, 300.0, 60.0) == (400.0, 300.0, 70.0)  # 400 m away, the other 700 m
    assert g.rtl_target(0.0, 900.0, 60.0) == (0.0, 1000.0, 90.0)
    assert guide(RALLY_LIMIT_KM=0.3).rtl_target(0.0, 300.0, 60.0) == (0.0, 0.0, 60.0)  # 400 m > 300 m: home
    assert guide(RALLY_LIMIT_KM=0).rtl_target(0.0, 5300.0, 60.0) == (0.0, 1000.0, 90.0)  # no limit
    assert guide(RALLY_INCL_HOME=1).rtl_target(0.0, 300.0, 60.0) == (0.0, 0.0, 60.0)  # home 300 m, nearer
    assert guide(RALLY_INCL_HOME=1).rtl_target(0.0, 900.0, 60.0) == (0.0, 1000.0, 90.0)
    g = guide()
    track, _ = fly(g, (0.0, -100.0, 60.0), 0.0)
    assert g.done and g.outcome == "flew to the rally point and circled it once at 70 m above home"
    ring = np.hypot(track[-300:, 0] - 400.0, track[-300:, 1] - 300.0)
    assert ring == pytest.approx(80.0, abs=8.0) and track[-1, 2] == pytest.approx(70.0, abs=1.0)


def test_commands_the_navigator_cannot_fly_are_refused():
    with pytest.raises(AgriflyInputError, match="DO_SPRAYER does nothing on ArduPlane"):
        guide_of([wp(0, 0, 10), Item(it.DO_SPRAYER, (1.0, 0, 0, 0))])
    with pytest.raises(AgriflyInputError, match="no navigation item"):
        guide_of([servo(1900)])


def test_parameters_under_old_names_and_unknown_ones_are_read_and_reported():
    p = PlaneParameters.from_file_values({"ALT_HOLD_RTL": 8000, "TRIM_ARSPD_CM": 2200, "WP_RADIUS": 30,
                                          "THR_MAX": 80})
    assert p["RTL_ALTITUDE"] == 80.0 and p["AIRSPEED_CRUISE"] == 22.0 and p["WP_RADIUS"] == 30.0
    assert p["ALT_SLOPE_MIN"] == 15.0  # ArduPlane's default where the file is silent
    assert p.unused == ("THR_MAX",) and set(p.given) == {"ALT_HOLD_RTL", "TRIM_ARSPD_CM", "WP_RADIUS"}
    with pytest.raises(AgriflyInputError, match="not a parameter"):
        p.overridden(NOT_ONE=1)
