"""The return to a rally point: chosen where no return reaches home, written in the files the ground stations
and pymavlink read, and flown there; and the no-fly zones checked on the plain return to launch."""

import json

import numpy as np
import pytest
from shapely.geometry import Polygon

from agrifly.errors import AgriflyInputError
from agrifly.flight.hazards import Hazards, Zone
from agrifly.flight.safety import Safety
from agrifly.flightplan import build_flight_plan
from agrifly.flightplan import items as it
from agrifly.flightplan.rally import RALLY_REACH_M, rally_sites
from agrifly.flightplan.loiter import rtl_radius
from agrifly.flightplan.returns import build_return
from agrifly.io.missionfiles import mission_files, read_rally
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.geo import GeoReference
from agrifly.terrain.site import Site

from qgc_rules import plan_problems


def flat_site(heights=None):
    """Flat ground at 0 m, 2 km east-west by 200 m, 1 m cells, placed near Bern at 600 m."""
    z = np.zeros((201, 2001)) if heights is None else heights
    return Site(GridTerrain(z, origin=(0.0, -100.0), cell=1.0, name="flat"), GeoReference(46.5, 7.5, 600.0), "flat")


def east(z=20.0):
    """East along y = 0 from x 500 to 900 at ``z``, 5 m apart."""
    return np.column_stack([np.linspace(500.0, 900.0, 81), np.zeros(81), np.full(81, z)])


def zone(x0, y0, x1, y1):
    box = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return Zone("zone", (np.array(box + box[:1]),), Polygon(box))


def spec_of(site, path, hazards=None, **settings):
    safety = Safety(hazards=hazards) if hazards is not None else Safety()
    return MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), safety=safety,
                       flight_plan=FlightPlanSettings(launch="air", finish=settings.pop("finish", "rtl"), **settings))


def a_pit_under_home():
    """A pit 200 m deep under the home circle's south side (home the ground under the path's start, (500, 0)):
    the ceiling over it, 120 m above its bottom, lies 80 m below home, under any altitude the margin needs."""
    z = np.zeros((201, 2001))
    z[30:50, 480:520] = -200.0  # x 480-519, y -70 to -51
    return flat_site(z)


def test_rally_sites_are_where_the_circle_fits_nearest_the_end_first():
    # the 60 m circle fits on the 200 m strip only with its centre within 40 m of y = 0, and the 90 m disc its capture
    # may sweep within 10 m: on y = 0; neither over the pit
    site, path = a_pit_under_home(), east()
    spec = spec_of(site, path)
    radius = rtl_radius(spec.flight_aircraft)
    assert radius == 60.0  # ArduPlane's default WP_LOITER_RAD: more than 1.25 x 32.7 m
    sites = rally_sites(spec, path[-1], 0.0, radius)
    d = np.hypot(sites[:, 0] - 900.0, sites[:, 1])
    # two radii from the end at least (nearer, ArduPlane would begin the loiter from inside its circle), nearest first
    assert sites[0].tolist() == [780.0, 0.0, 0.0] and np.all(np.diff(d) >= 0) and d.min() == 120.0
    assert set(sites[:, 1]) == {0.0} and np.all(d <= RALLY_REACH_M)
    # the grid's places x = 900 + 30 k from 90 to 1910 m, less those whose disc reaches the pit (x 480-519, y -70 to
    # -51; sampled on a 6 m grid, the exact check follows: undecided within 6 m of the disc's edge)
    gap = np.hypot(np.maximum(np.maximum(480.0 - (900.0 + 30.0 * np.arange(-27, 34)), 0.0),
                              (900.0 + 30.0 * np.arange(-27, 34)) - 519.0), 51.0)  # from each place to the pit
    xs = 900.0 + 30.0 * np.arange(-27, 34)
    clear, over = set(xs[(gap > 96.0) & (np.abs(xs - 900.0) >= 120.0)]), set(xs[gap < 84.0])
    assert clear <= set(sites[:, 0]) and not over & set(sites[:, 0]) and over


def test_a_home_whose_circle_no_altitude_fits_returns_to_a_rally_point_written_and_read_back(tmp_path):
    from pymavlink import mavwp

    site, path = a_pit_under_home(), east()
    px4 = build_flight_plan(spec_of(site, path, autopilot="px4"), path, np.zeros(81, bool))
    (line,) = px4.problems()  # PX4: agrifly writes no safe points, and every return to home is refused
    assert line.startswith("return to launch: the 60 m loiter circle at home needs 5 m above home to keep the margin, "
                           "but the ceiling (120 m above the ground under it and above home) leaves -80 m: no return "
                           "to launch can circle there")
    assert line.endswith("; no rally point is tried: agrifly writes rally points for ArduPilot only "
                         "(--autopilot ardupilot)")
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(81, bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    # the nearest place, 120 m behind the end: ArduPlane circles it at the least multiple of 5 m that keeps the margin
    assert s.rally == (780.0, 0.0, 5.0) and back.figures["rally_tried"] == 1
    assert back.line == ("return to a rally point 120 m from the path's end, at 5 m above home, keeping the margin on "
                         "the way and on the 60 m loiter circle there (ArduPlane's RTL flies to it instead of home)")
    assert [i.command for i in s.items][-1] == it.NAV_RETURN_TO_LAUNCH
    params = fp.parameters
    assert params["RALLY_LIMIT_KM"] == 0 and params["RALLY_INCL_HOME"] == 0 and params["RTL_RADIUS"] == 60.0
    assert "RTL_ALTITUDE" not in params
    summary = fp.to_dict(site.geo)["sorties"][0]["rally_point"]
    assert (summary["x"], summary["y"], summary["z"]) == (780.0, 0.0, 5.0)
    # the files: the .plan's rallyPoints as QGroundControl loads them, the .rally beside the .waypoints as pymavlink
    files = mission_files(fp, site.geo, site.terrain, ["plan", "waypoints"])
    assert sorted(files) == ["mission.param", "mission.plan", "mission.rally", "mission.waypoints"]
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    doc = json.loads(files["mission.plan"])
    assert plan_problems(doc) == []
    lat, lon = site.geo.to_geo(780.0, 0.0)
    assert doc["rallyPoints"] == {"points": [[round(float(lat), 8), round(float(lon), 8), 5.0]], "version": 2}
    loader = mavwp.MAVRallyLoader()
    assert loader.load(str(tmp_path / "mission.rally")) == 1
    p = loader.rally_point(0)
    assert (p.lat, p.lng, p.alt) == (pytest.approx(float(lat) * 1e7, abs=1), pytest.approx(float(lon) * 1e7, abs=1), 5)
    # and read back into the local frame from either file (the altitude above home, home on 0 m ground)
    for name in ("mission.plan", "mission.waypoints"):
        (x, y, z), = read_rally(tmp_path / name, site)
        assert (x, y, z) == (pytest.approx(780.0, abs=0.01), pytest.approx(0.0, abs=0.01), 5.0)
    # malformed: refused in one line naming the file
    (tmp_path / "mission.rally").write_text("RALLY 46.5 7.5 20\n")
    with pytest.raises(AgriflyInputError, match=r"mission.rally.*line 1 is not RALLY lat lon alt break_alt"):
        read_rally(tmp_path / "mission.waypoints", site)
    (tmp_path / "mission.rally").write_text("RALLY 96.5 7.5 20 0 0 0\n")
    with pytest.raises(AgriflyInputError, match="rally point 1 is not a position"):
        read_rally(tmp_path / "mission.waypoints", site)
    doc["rallyPoints"]["points"] = [[46.5, 7.5]]
    (tmp_path / "mission.plan").write_text(json.dumps(doc))
    with pytest.raises(AgriflyInputError, match=r"rally point 1 must be \[lat, lon, alt\]"):
        read_rally(tmp_path / "mission.plan", site)
    (tmp_path / "mission.rally").unlink()
    assert read_rally(tmp_path / "mission.waypoints", site) == []  # no rally file, no rally point


def test_a_home_return_is_kept_where_one_passes_and_a_finish_none_returns_to_the_rally_point_too():
    path = east()
    fp = build_flight_plan(spec_of(flat_site(), path), path, np.zeros(81, bool))
    assert fp.ok and fp.sorties[0].rally is None and "RALLY_LIMIT_KM" not in fp.parameters
    # ending the mission without a return: ArduPlane's RTL at its end flies to the rally point all the same
    site = a_pit_under_home()
    fp = build_flight_plan(spec_of(site, path, finish="none"), path, np.zeros(81, bool))
    assert fp.ok, fp.problems()
    (back,) = [c for c in fp.sorties[0].checks if c.name == "return"]
    assert back.line.startswith("end of the mission, then ArduPlane's return to a rally point 120 m from the path's end")
    assert fp.sorties[0].rally == (780.0, 0.0, 5.0) and fp.sorties[0].items[-1].command != it.NAV_RETURN_TO_LAUNCH


def test_the_plain_return_to_launch_keeps_out_of_no_fly_zones():
    # the aircraft flies east away from home (500, 0): ArduPlane turns round to either side (home lies behind); a
    # zone north of the end, where the left turn at R_min (centre (900, 32.7)) passes, is met by the way home.
    # Before 2026-12-24 the plain return's way and circle were not checked against the zones.
    site, path = flat_site(), east()
    hz = Hazards(zones=(zone(880.0, 55.0, 940.0, 90.0),), margin_m=5.0)
    _, check, _ = build_return(spec_of(site, path, hz).for_files(), path, (500.0, 0.0, 0.0))
    assert not check.ok and check.line == "return to launch: the turn or the straight way home reaches a no-fly zone's margin"
    # the mission flies the path back instead, turning round to the right, clear of it
    fp = build_flight_plan(spec_of(site, path, hz), path, np.zeros(81, bool))
    (back,) = [c for c in fp.sorties[0].checks if c.name == "return"]
    assert fp.ok and back.figures["way_back"]["turn_round"][0] == "R" and fp.sorties[0].rally is None
    way = np.array([i.xyz for i in fp.sorties[0].items if i.what == "way back"])
    assert float(np.max(hz.zone_depth(way[:, 0], way[:, 1]))) == 0.0
    # a zone over the circle at home: no return to launch can circle there, whatever the path
    hz = Hazards(zones=(zone(540.0, -20.0, 560.0, 20.0),), margin_m=5.0)
    (line,) = build_flight_plan(spec_of(site, path, hz, autopilot="px4"), path, np.zeros(81, bool)).problems()
    assert line.startswith("return to launch: the 60 m loiter circle at home reaches a no-fly zone's margin: no return "
                           "to launch can circle there")
    # ArduPilot: to a rally point whose circle and way keep out of the zone (its margin, 5 m)
    fp = build_flight_plan(spec_of(site, path, hz), path, np.zeros(81, bool))
    assert fp.ok, fp.problems()
    x, y, _ = fp.sorties[0].rally
    a = np.linspace(0.0, 2 * np.pi, 721)
    assert float(np.max(hz.zone_depth(x + 60.0 * np.cos(a), y + 60.0 * np.sin(a)))) == 0.0


def test_mission_html_draws_the_return_to_the_rally_point_and_its_circle():
    from agrifly.flightplan.items import Item
    from agrifly.io.missionlines import mission_file_lines

    items = [Item(it.NAV_WAYPOINT, (0.0, 2.0, 0.0, 0.0), (900.0, 0.0, 20.0), "waypoint"),
             Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return to launch")]
    (pts, what), = mission_file_lines([((500.0, 0.0, 0.0), items, None, (900.0, 30.0, 5.0, 60.0))])
    k = what.index("return to the rally point")
    assert pts[k].tolist() == [900.0, 30.0, 5.0] and what[k + 1:] == ["rally point: loiter circle"] * 73
    assert np.hypot(pts[k + 1:, 0] - 900.0, pts[k + 1:, 1] - 30.0) == pytest.approx(60.0)
    assert np.all(pts[k + 1:, 2] == 5.0)
    # a mission that ends at its last waypoint (--finish none): ArduPlane's RTL follows all the same
    (pts, what), = mission_file_lines([((500.0, 0.0, 0.0), items[:1], (50.0, 70.0))])
    k = what.index("end of the mission, then the return to launch")
    assert pts[k].tolist() == [500.0, 0.0, 50.0] and what[k + 1:] == ["return to launch: loiter circle"] * 73
    (pts, what), = mission_file_lines([((500.0, 0.0, 0.0), items[:1], None, (900.0, 30.0, 5.0, 60.0))])
    assert what[-74] == "end of the mission, then the return to the rally point" and pts[-74].tolist() == [900.0, 30.0, 5.0]
    landing = [*items[:1], Item(it.NAV_LAND, (0.0, 0.0, 0.0, 0.0), (1000.0, 0.0, 0.0), "land")]
    (pts, what), = mission_file_lines([((500.0, 0.0, 0.0), landing, (50.0, 70.0))])
    assert what[-1] == "land"  # a landing ends it: no return drawn


def test_a_return_begun_near_its_circle_keeps_the_margin_over_the_disc_the_capture_may_sweep():
    # the path ends 60 m east of home, within two 60 m radii: ArduPlane captures the circle from inside and may swing
    # out to 90 m; a 40 m block 80 m north of home, off the circle and off the way in, is within that disc
    z = np.zeros((201, 2001))
    z[178:186, 495:506] = 40.0  # x 495-505, y 78-85
    site, path = flat_site(z), np.column_stack([np.linspace(500.0, 560.0, 13), np.zeros(13), np.full(13, 20.0)])
    _, check, _ = build_return(spec_of(site, path).for_files(), path, (500.0, 0.0, 0.0))
    # the RTL altitude the disc needs, 45 m, but the return begins at 20 m inside it
    assert not check.ok and check.line == ("return to launch: it begins 60 m from the loiter circle's centre, and "
                                           "ArduPlane may swing out to 1.5 radii capturing it: between 20 and 45 m "
                                           "that disc needs 45 to 120 m")
    path[:, 2] = 50.0  # begun at 50 m, it climbs to nothing: the RTL altitude 45 m is below it, the disc kept
    _, check, alt = build_return(spec_of(site, path).for_files(), path, (500.0, 0.0, 0.0))
    assert check.ok and alt == 45.0
    # from 400 m away a return home is not held to the disc; a return to a rally point always is (its place is chosen
    # where the circle fits, and a simulated J-3 Cub arriving from 515 m swung out to 1.24 radii and hit the slope)
    far = np.column_stack([np.linspace(900.0, 960.0, 13), np.zeros(13), np.full(13, 20.0)])
    spec = spec_of(site, far).for_files()
    _, home, _ = build_return(spec, far, (500.0, 0.0, 0.0))
    _, rally, alt = build_return(spec, far, (500.0, 0.0, 0.0), ref_z=0.0, at="at the rally point")
    assert home.ok and home.figures["rtl_altitude_m"] == 5.0
    assert rally.ok and alt == 45.0  # over the block; the climb at 14.5 deg has reached it where the disc begins
    _, check, _ = build_return(spec_of(flat_site(), path).for_files(), path, (500.0, 0.0, 0.0))
    assert check.ok  # without the block


def test_stale_rally_files_are_removed_and_malformed_rally_points_refused(tmp_path):
    from agrifly.io.atomic import write_files

    write_files(tmp_path, {"mission.waypoints": b"QGC WPL 110\n", "mission.rally": b"RALLY 46.5 7.5 20 0 0 0\n"})
    write_files(tmp_path, {"mission.waypoints": b"QGC WPL 110\n"})  # a later run returning home: no rally file
    assert not (tmp_path / "mission.rally").exists()
    site, path = a_pit_under_home(), east()
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(81, bool))
    doc = json.loads(mission_files(fp, site.geo, site.terrain, ["plan"])["mission.plan"])
    doc["rallyPoints"] = [[46.5, 7.5, 20]]
    (tmp_path / "bad.plan").write_text(json.dumps(doc))
    with pytest.raises(AgriflyInputError, match=r"rallyPoints must be \{version: 2, points"):
        read_rally(tmp_path / "bad.plan", site)


def test_every_sortie_gets_a_rally_file_once_one_has_a_rally_point(tmp_path):
    """ArduPilot keeps rally points between missions: a tank mission's sortie that returns home gets an empty
    mission-N.rally beside its .waypoints, which loaded clears the one an earlier sortie left."""
    from dataclasses import replace

    from pymavlink import mavwp

    site, path = a_pit_under_home(), east()
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(81, bool))
    fp.sorties = [fp.sorties[0], replace(fp.sorties[0], rally=None)]
    files = mission_files(fp, site.geo, site.terrain, ["waypoints"])
    assert sorted(files) == ["mission-1.rally", "mission-1.waypoints", "mission-2.rally", "mission-2.waypoints",
                             "mission.param"]
    counts = []
    for name in ("mission-1.rally", "mission-2.rally"):
        (tmp_path / name).write_bytes(files[name])
        counts.append(mavwp.MAVRallyLoader().load(str(tmp_path / name)))
    assert counts == [1, 0]
    fp.sorties = [replace(fp.sorties[0], rally=None)]
    assert "mission.rally" not in mission_files(fp, site.geo, site.terrain, ["waypoints"])  # none has one: no file


def test_a_rally_point_may_circle_below_a_home_on_a_plateau():
    """Home on a plateau 200 m above the valley the path ends in: the return cannot climb the cliff to home's
    circle, nor circle up over the valley (the ceiling), nor fly the path back up it; a rally point in the valley
    circles 195 m below home (ArduPilot's rally altitude is a signed number of metres above home)."""
    z = np.zeros((201, 2001))
    z[:, :700] = 200.0  # the plateau west of x = 700
    site = flat_site(z)
    n = 81
    x = np.linspace(500.0, 900.0, n)
    path = np.column_stack([x, np.zeros(n), np.where(x < 700.0, 220.0, 20.0)])
    fp = build_flight_plan(spec_of(site, path), path, np.zeros(n, bool))
    assert fp.ok, fp.problems()
    (s,) = fp.sorties
    (back,) = [c for c in s.checks if c.name == "return"]
    assert s.home[2] == 200.0 and s.rally[2] == 5.0 and s.rally[0] >= 760.0  # over the valley, 5 m up
    assert "at 195 m below home" in back.line
    doc = json.loads(mission_files(fp, site.geo, site.terrain, ["plan"])["mission.plan"])
    assert doc["rallyPoints"]["points"][0][2] == -195.0 and plan_problems(doc) == []


def test_the_rtl_loiter_radius_is_rtl_radius_else_wp_loiter_rad_as_ardupilot_reads_them():
    """``ModeRTL::navigate``: RTL_RADIUS, or WP_LOITER_RAD where it is 0; the sign is the direction (negative:
    counter-clockwise); a parameter file that gives neither: ArduPlane's 60 m default. The navigator and the
    viewer read the same rule."""
    from agrifly.flightplan.params import rtl_loiter_radius
    from agrifly.simulation.ardupilot import PlaneParameters

    assert rtl_loiter_radius({"RTL_RADIUS": 140.0, "WP_LOITER_RAD": 80.0}) == 140.0
    assert rtl_loiter_radius({"RTL_RADIUS": 0.0, "WP_LOITER_RAD": -80.0}) == -80.0
    assert rtl_loiter_radius({"WP_LOITER_RAD": 75.0}) == 75.0 and rtl_loiter_radius({}) == 60.0
    assert rtl_loiter_radius(PlaneParameters.from_file_values({"WP_LOITER_RAD": 90})) == 90.0


def test_a_landing_missions_failsafe_rtl_is_said_checked_or_not():
    """With --finish land the return is a failsafe's only (and ArduPlane's RTL_AUTOLAND 2, written beside the
    mission's DO_LAND_START, flies the landing sequence at once instead): not a check the mission fails, but said in
    the report and summary.json, and where no altitude keeps the margin home, no RTL_ALTITUDE is written."""
    from agrifly.io.report import flight_plan_line

    path = east()
    fp = build_flight_plan(spec_of(flat_site(), path, finish="land"), path, np.zeros(81, bool))
    # the jump to DO_LAND_START, before the path's last waypoint: the line to it from anywhere is said unchecked
    assert fp.sorties[0].failsafe == ("RTL_AUTOLAND 2 flies the landing sequence at once: from wherever the aircraft is "
                                      "to the path's end (that line is not checked), then the glide; with RTL_AUTOLAND "
                                      "1, the return home: at 5 m above home, keeping the margin on the way (400 m) and on the "
                                      "60 m loiter circle")
    assert fp.parameters["RTL_AUTOLAND"] == 2.0
    assert fp.parameters["RTL_ALTITUDE"] == 5.0 and flight_plan_line(fp).endswith("; failsafe RTL: " + fp.sorties[0].failsafe)
    site = a_pit_under_home()
    fp = build_flight_plan(spec_of(site, path, finish="land"), path, np.zeros(81, bool))
    assert fp.ok and fp.sorties[0].rally is None and "RTL_ALTITUDE" not in fp.parameters
    assert fp.sorties[0].failsafe.startswith("RTL_AUTOLAND 2 flies the landing sequence at once: from wherever the "
                                             "aircraft is to the path's end (that line is not checked), then the glide; "
                                             "with RTL_AUTOLAND 1, the return home: not checked safe (the 60 m loiter circle at home needs 5 m")
    assert fp.sorties[0].failsafe.endswith("mission.param sets no RTL_ALTITUDE: the autopilot's own applies")
    assert fp.to_dict(site.geo)["sorties"][0]["failsafe_rtl"] == fp.sorties[0].failsafe


def test_no_rally_point_where_no_circle_and_capture_disc_fit_says_so():
    # a strip 100 m wide: the 60 m circle at home leaves it, and no 90 m capture disc fits anywhere on it
    site = Site(GridTerrain(np.zeros((101, 2001)), origin=(0.0, -50.0), cell=1.0, name="strip"),
                GeoReference(46.5, 7.5, 600.0), "strip")
    path = east()
    (line,) = build_flight_plan(spec_of(site, path), path, np.zeros(81, bool)).problems()
    assert line.endswith("nor to a rally point: no place within 3 km of the path's end where a 60 m loiter circle, "
                         "and the 90 m disc its capture may sweep, keep the margin under the ceiling, on the terrain "
                         "read and outside no-fly zones")


def test_a_descent_into_the_capture_disc_keeps_the_ceiling_at_the_altitude_it_enters_at():
    # the path ends 60 m from home at 110 m: the return descends to 5 m, and may sweep the 90 m disc at any altitude
    # between; a hollow 30 m deep 70-80 m west of home, off the circle, puts the ceiling there at 90 m
    z = np.zeros((201, 2001))
    z[95:106, 420:433] = -30.0
    site = flat_site(z)
    path = np.column_stack([np.linspace(500.0, 560.0, 13), np.zeros(13), np.full(13, 110.0)])
    _, check, _ = build_return(spec_of(site, path).for_files(), path, (500.0, 0.0, 0.0))
    assert not check.ok and check.line.endswith("between 5 and 110 m that disc needs 5 to 90 m"), check.line
    _, check, _ = build_return(spec_of(flat_site(), path).for_files(), path, (500.0, 0.0, 0.0))
    assert check.ok
