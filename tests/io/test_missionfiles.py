"""Mission files as QGroundControl, pymavlink and the autopilots read them; and read back by agrifly."""

import copy
import json
import math

import numpy as np
import pytest

from agrifly.errors import AgriflyInputError
from agrifly.flight.aircraft import FixedWing
from agrifly.flightplan import build_flight_plan, items as it
from agrifly.io.missionfiles import mission_files, param_file, qgc_plan, qgc_wpl, read_mission, read_param_file
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.geo import GeoReference
from agrifly.terrain.site import Site
from qgc_rules import plan_problems, wpl_problems

GEO = GeoReference(46.5, 7.5, 600.0)


@pytest.fixture(scope="module")
def site():
    y, x = np.mgrid[0:201, 0:2001]
    return Site(GridTerrain(10.0 + 0.01 * x + 0.02 * y, origin=(0.0, -100.0), cell=1.0, name="slope"), GEO, "slope")


def plan_for(site, **settings):
    n = 81
    path = np.column_stack([np.linspace(500, 900, n), np.linspace(-20, 20, n), np.zeros(n)])
    path[:, 2] = site.terrain.height(path[:, 0], path[:, 1]) + 20.0
    spray = np.zeros(n, bool)
    spray[20:60] = True
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), flight_plan=FlightPlanSettings(**settings))
    return build_flight_plan(spec, path, spray), path


@pytest.mark.parametrize("settings", [{}, {"altitude_frame": "relative"}, {"altitude_frame": "terrain"},
                                      {"pump_relay": 1, "finish": "rtl"}, {"launch": "air", "finish": "none"},
                                      {"autopilot": "px4"}, {"autopilot": "px4", "altitude_frame": "relative"}])
def test_every_file_keeps_qgroundcontrols_and_the_firmwares_rules(site, settings):
    fp, _ = plan_for(site, **settings)
    doc = json.loads(qgc_plan(fp.sorties[0], fp, GEO, site.terrain))
    assert plan_problems(doc) == []
    assert doc["mission"]["firmwareType"] == (12 if settings.get("autopilot") == "px4" else 3)
    assert wpl_problems(qgc_wpl(fp.sorties[0], fp, GEO, site.terrain), settings.get("autopilot", "ardupilot")) == []


@pytest.mark.parametrize("mutate, fragment", [
    (lambda d: d["mission"]["items"][2].update(AltitudeMode=3), "recomputes the altitude"),
    (lambda d: d["mission"]["items"][2].update(AltitudeMode=1), "rewrites the frame"),
    (lambda d: d["mission"]["items"][2].update(autoContinue=1), "autoContinue is not a boolean"),
    (lambda d: d["mission"]["items"][2]["params"].pop(), "array of 7"),
    (lambda d: d["mission"]["items"][2].update(doJumpId=9), "doJumpId"),
    (lambda d: d["mission"]["items"][1].update(command=216), "DO_SPRAYER"),
    (lambda d: d["mission"]["items"][2]["params"].__setitem__(1, None), "NaN (null) in params 1-3"),
    (lambda d: d["mission"].update(vehicleType=2), "fixed wing"),
    (lambda d: d.update(rallyPoints={}), "rallyPoints"),
    (lambda d: d["mission"]["items"][2].pop("AMSLAltAboveTerrain"), "must come together"),
])
def test_the_rules_catch_what_qgroundcontrol_or_ardupilot_would_change_or_refuse(site, mutate, fragment):
    fp, _ = plan_for(site)
    doc = json.loads(qgc_plan(fp.sorties[0], fp, GEO, site.terrain))
    bad = copy.deepcopy(doc)
    mutate(bad)
    assert any(fragment in p for p in plan_problems(bad)), plan_problems(bad)


def test_pymavlink_reads_the_waypoints_and_the_parameters(site, tmp_path):
    from pymavlink import mavparm, mavwp

    fp, path = plan_for(site)
    for name, data in mission_files(fp, GEO, site.terrain, ["plan", "waypoints"]).items():
        (tmp_path / name).write_bytes(data)
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(tmp_path / "mission.waypoints"))
    assert n == len(fp.sorties[0].items) + 1  # home first
    home = loader.wp(0)
    assert (home.x, home.y) == pytest.approx(tuple(float(v) for v in GEO.to_geo(*fp.sorties[0].home[:2])), abs=1e-8)
    assert [loader.wp(k).command for k in range(1, n)] == [i.command for i in fp.sorties[0].items]
    params = mavparm.MAVParmDict()
    assert params.load(str(tmp_path / "mission.param"))
    expected = {name: value for name, value, _ in fp.params}
    assert {k: params[k] for k in expected} == pytest.approx(expected)
    assert read_param_file(tmp_path / "mission.param") == pytest.approx(expected)


def test_a_mission_read_back_is_the_mission_written(site, tmp_path):
    fp, _ = plan_for(site, altitude_frame="relative")
    for name, data in mission_files(fp, GEO, site.terrain, ["plan", "waypoints"]).items():
        (tmp_path / name).write_bytes(data)
    written = fp.sorties[0].items
    for name in ("mission.plan", "mission.waypoints"):
        firmware, home, items = read_mission(tmp_path / name, site)
        assert firmware == "ardupilot" and home == pytest.approx(fp.sorties[0].home, abs=2e-3)
        assert [i.command for i in items] == [i.command for i in written]
        for a, b in zip(items, written):
            if b.xyz is not None:  # to the file's precision: 1e-8 deg, 1 mm
                assert a.xyz == pytest.approx(b.xyz, abs=5e-3) and a.frame == it.FRAME_GLOBAL_RELATIVE_ALT
            else:
                assert a.params[:2] == pytest.approx(b.params[:2])


def test_parameter_files_of_every_ground_station_are_read_and_bad_lines_refused(tmp_path):
    f = tmp_path / "p.param"
    f.write_text("# comment\nWP_RADIUS,30\nRTL_ALTITUDE 80\n1\t1\tNAVL1_PERIOD\t12\t9\n\n")
    assert read_param_file(f) == {"WP_RADIUS": 30.0, "RTL_ALTITUDE": 80.0, "NAVL1_PERIOD": 12.0}
    f.write_text("WP_RADIUS,thirty\n")
    with pytest.raises(AgriflyInputError, match="line 1: 'thirty' is not a number"):
        read_param_file(f)
    f.write_text("WP_RADIUS\n")
    with pytest.raises(AgriflyInputError, match="expected NAME,VALUE"):
        read_param_file(f)
    with pytest.raises(AgriflyInputError, match="does not exist"):
        read_param_file(tmp_path / "none.param")


def _plan_doc(items, vehicle=1):
    return {"fileType": "Plan", "version": 1, "groundStation": "x", "geoFence": {}, "rallyPoints": {},
            "mission": {"firmwareType": 3, "vehicleType": vehicle, "plannedHomePosition": [46.5, 7.5, 600],
                        "items": items}}


def _item(command, frame=0, params=(0, 0, 0, 0, 46.5001, 7.5001, 620)):
    return {"type": "SimpleItem", "command": command, "frame": frame, "params": list(params), "autoContinue": True}


@pytest.mark.parametrize("content, fragment", [
    (_plan_doc([_item(16), _item(999, 2)]), "item 2: command 999 is not one agrifly flies"),
    (_plan_doc([_item(16), _item(187, 2)]), "item 2 (DO_SET_ACTUATOR): ArduPlane does not execute it on a fixed wing"),
    (_plan_doc([_item(16, frame=4)]), "frame 4 is not one agrifly can fly"),
    (_plan_doc([]), "the mission is empty"),
    (_plan_doc([_item(16)], vehicle=2), "vehicle type 2, not a fixed wing"),
    (_plan_doc([_item(16, params=(math.nan, 0, 0, 0, 46.5, 7.5, 620))]), "param1 is not a number"),
    ({"fileType": "Plan"}, "not a QGroundControl plan"),
    ("{not json", "not valid JSON"),
])
def test_a_mission_file_agrifly_cannot_fly_is_refused_in_one_line(site, tmp_path, content, fragment):
    f = tmp_path / "m.plan"
    f.write_text(content if isinstance(content, str) else json.dumps(content).replace("NaN", "null"))
    with pytest.raises(AgriflyInputError) as exc:
        read_mission(f, site)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("text, fragment", [
    ("QGC WPL 120\n", "begins with the line QGC WPL 110"),
    ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t46.5\t7.5\t600\n", "11 fields, not 12"),
    ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t46.5\t7.5\t600\t1\n", "the mission is empty"),
    ("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t46.5\t7.5\t600\t1\n1\t0\t0\t16\tx\t0\t0\t0\t46.5\t7.5\t600\t1\n",
     "not a number"),
])
def test_a_bad_waypoints_file_is_refused_in_one_line(site, tmp_path, text, fragment):
    f = tmp_path / "m.waypoints"
    f.write_text(text)
    with pytest.raises(AgriflyInputError, match=fragment):
        read_mission(f, site)


def test_the_param_file_says_why_for_every_value(site):
    fp, _ = plan_for(site)
    text = param_file(fp)
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    comments = [ln for ln in text.splitlines()[2:] if ln.startswith("#")]
    assert len(lines) == len(comments) == len(fp.params)
    names = [ln.split(",")[0] for ln in lines]
    assert {"NAVL1_PERIOD", "WP_RADIUS", "AIRSPEED_CRUISE", "TECS_CLMB_MAX", "TECS_SINK_MAX", "ROLL_LIMIT_DEG",
            "SERVO9_FUNCTION", "RTL_AUTOLAND", "ALT_SLOPE_MIN"} <= set(names)


@pytest.mark.parametrize("airspeed, low, high", [(15.0, 12.0, 20.0), (6.0, 5.0, 8.0), (23.7, 18.0, 31.0)])
def test_the_params_are_what_arduplane_stores_and_arms_with(site, airspeed, low, high):
    """AIRSPEED_MIN and AIRSPEED_MAX are AP_Int16 (AP_FixedWing.h): whole m/s, 0.8 v rounded down and 1.3 v up (a
    19.5 would load as 19), and AIRSPEED_MIN at least the 5 m/s AP_Arming_Plane arms with (4.8 had loaded as 4 and
    refused to arm).  The altitude slope goes under both its names, for firmware before and after its 2025 rename."""
    _, path = plan_for(site)
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), aircraft=FixedWing(airspeed_mps=airspeed))
    values = {n: v for n, v, _ in build_flight_plan(spec, path, np.zeros(len(path), bool)).params}
    assert (values["AIRSPEED_MIN"], values["AIRSPEED_MAX"]) == (low, high)
    assert values["ALT_SLOPE_MIN"] == values["GLIDE_SLOPE_MIN"] == 1.0


def test_a_terrain_frame_mission_takes_off_to_a_height_above_home(site, tmp_path):
    """ArduPlane's do_takeoff climbs to ``next_WP_loc.alt - home.alt``, and set_next_WP keeps a terrain-frame
    altitude above the terrain (ArduPlane/commands.cpp, commands_logic.cpp): a take-off written 20 m above the
    terrain would end at once, on the ground.  Its item is written above home; every other one above terrain."""
    fp, _ = plan_for(site, altitude_frame="terrain")
    for name, data in mission_files(fp, GEO, site.terrain, ["plan", "waypoints"]).items():
        (tmp_path / name).write_bytes(data)
    sortie = fp.sorties[0]
    take_off = next(i for i in sortie.items if i.command == it.NAV_TAKEOFF)
    doc = json.loads((tmp_path / "mission.plan").read_text())
    located = [e for e in doc["mission"]["items"] if e.get("AltitudeMode") is not None]
    assert [(e["frame"], e["AltitudeMode"]) for e in located if e["command"] == it.NAV_TAKEOFF] == [(3, 1)]
    assert {(e["frame"], e["AltitudeMode"]) for e in located if e["command"] != it.NAV_TAKEOFF} == {(10, 4)}
    assert [e["Altitude"] for e in located if e["command"] == it.NAV_TAKEOFF] == [
        pytest.approx(take_off.xyz[2] - sortie.home[2], abs=1e-3)]
    for name in ("mission.plan", "mission.waypoints"):  # read back where it was written
        _, _, items = read_mission(tmp_path / name, site)
        back = next(i for i in items if i.command == it.NAV_TAKEOFF)
        assert back.frame == it.FRAME_GLOBAL_RELATIVE_ALT and back.xyz == pytest.approx(take_off.xyz, abs=5e-3)


@pytest.mark.parametrize("autopilot", ["ardupilot", "px4"])
def test_the_landing_sequence_begins_at_the_glides_top(site, autopilot):
    """DO_LAND_START before the path's last waypoint: ArduPlane's RTL_AUTOLAND 2 jump flies to that waypoint, then
    the glide checked (from just before NAV_LAND it had glided from anywhere straight to the touchdown, up to 93 m
    under map3's hills), and PX4 checks the glide from the item before NAV_LAND only where that one has a position
    (FeasibilityChecker::checkFixedWindLandApproach; it had been DO_LAND_START, so the check never ran)."""
    fp, path = plan_for(site, autopilot=autopilot)
    items = fp.sorties[0].items
    k = [i.command for i in items].index(it.DO_LAND_START)
    assert [i.command for i in items[k:]] == [it.DO_LAND_START, it.NAV_WAYPOINT, it.NAV_LAND]
    assert items[k + 1].xyz == tuple(float(v) for v in path[-1])  # the path's end, the glide's top
    assert all(i.command != it.NAV_WAYPOINT for i in items[k + 2:])


def test_a_mission_across_the_antimeridian_is_written_in_longitudes_ap_mission_accepts(tmp_path):
    """Local frames near 180 degrees east had been written with longitudes of 180.0003 (a review): AP_Mission's
    ``check_lng`` refuses |lon| > 180, and agrifly's own reader then refused its own file.  The longitudes are now
    wrapped into [-180, 180] and read back onto the same local frame."""
    from pymavlink import mavwp
    from qgc_rules import plan_problems

    from agrifly.cli import main

    geo = GeoReference(-17.0, 179.999, 100.0)
    lat, lon = geo.to_geo(np.array([-200.0, 0.0, 200.0]), np.array([0.0, 0.0, 50.0]))
    assert lon.tolist() == pytest.approx([179.99712181584565, 179.999, -179.99912181584565], abs=1e-9)
    x, y = geo.from_geo(lat, lon)
    assert np.allclose(x, [-200.0, 0.0, 200.0], atol=1e-6) and np.allclose(y, [0.0, 0.0, 50.0], atol=1e-6)
    out = tmp_path / "am"
    assert main(["plan", "--map", "map1", "--origin", "-17.0,179.999,100", "--pop", "10", "--iters", "3",
                 "--restarts", "0", "--polish", "0", "--no-figure", "--allow-infeasible", "--out", str(out)]) == 0
    wp = mavwp.MAVWPLoader()
    wp.load(str(out / "mission.waypoints"))
    lons = [wp.wp(i).y for i in range(wp.count())]
    assert all(-180.0 <= v <= 180.0 for v in lons) and min(lons) < 0 < max(lons)  # both sides of the line
    assert plan_problems(json.loads((out / "mission.plan").read_text())) == []
    _, home, items = read_mission(str(out / "mission.plan"), _site(geo))
    xy = [item.xyz[:2] for item in items if getattr(item, "xyz", None) is not None]
    assert xy and max(max(abs(float(v)) for v in p) for p in xy) < 2000.0  # on the map's frame, not 40,000 km away


def _site(geo):
    from agrifly.terrain.presets import get_map
    from agrifly.terrain.site import Site

    return Site(get_map("map1"), geo, "map1", preset=True)
