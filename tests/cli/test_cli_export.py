import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from agrifly.cli import main
from agrifly.flightplan.waypoints import max_deviation, thin
from agrifly.terrain.geo import GeoReference
from qgc_rules import plan_problems, wpl_problems
from support import write_asc


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    assert main(["plan", "--pop", "20", "--iters", "10", "--no-figure", "--allow-infeasible", "--out", str(out),
                 "--origin", "46.5,7.5,600"]) == 0
    header, *rows = (out / "path.csv").read_text().splitlines()
    table = np.array([[float(v) for v in r.split(",")] for r in rows])
    return out, header.split(","), table


def test_thinning_stays_within_the_tolerance():
    rng = np.random.default_rng(0)
    path = np.cumsum(rng.normal(0, 1, (300, 3)), axis=0)
    for tol in (0.2, 1.0, 5.0):
        kept = thin(path, tol)
        assert kept[0] == 0 and kept[-1] == 299
        assert max_deviation(path, kept) <= tol
    straight = np.linspace([0, 0, 0], [100, 50, 10], 50)
    assert thin(straight, 0.01).tolist() == [0, 49]


def test_path_csv_geographic_columns(planned):
    out, header, table = planned
    assert header == ["x", "y", "z", "agl", "lat", "lon", "alt_amsl"]
    geo = GeoReference(46.5, 7.5, 600)
    lat, lon = geo.to_geo(table[:, 0], table[:, 1])
    assert table[:, 4] == pytest.approx(lat, abs=2e-8) and table[:, 5] == pytest.approx(lon, abs=2e-8)  # x, y in mm
    assert table[:, 6] == pytest.approx(table[:, 2] + 600, abs=1e-3)


def test_waypoints_read_by_pymavlink(planned):
    from pymavlink import mavwp

    out, _, table = planned
    text = (out / "mission.waypoints").read_text()
    assert wpl_problems(text) == []
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(out / "mission.waypoints"))
    items = [loader.wp(i) for i in range(1, n)]
    commands = [w.command for w in items]
    # take-off, airspeed, the path's waypoints (pump switches between), the landing sequence from the last one on
    assert commands[:2] == [22, 178] and commands[-1] == 21
    assert commands[commands.index(189) + 1] == 16 and 16 not in commands[commands.index(189) + 2:]
    wps = [w for w in items if w.command == 16]
    assert all(w.frame == 0 for w in wps) and all(w.frame == 2 for w in items if w.command in (178, 183, 189))
    assert (wps[0].x, wps[0].y, wps[0].z) == pytest.approx(tuple(table[0, 4:7]), abs=1e-6)
    assert (wps[-1].x, wps[-1].y, wps[-1].z) == pytest.approx(tuple(table[-1, 4:7]), abs=1e-6)
    assert all(w.param2 == 2.0 for w in wps)  # the acceptance radius: ArduPlane switches at the finish line
    for w in wps:  # every waypoint is a sample of the path (to the file's 8 decimals)
        assert np.min(np.hypot(table[:, 4] - w.x, table[:, 5] - w.y)) <= 1e-7
    # the take-off climbs to the path's first altitude; home is the launch point on the ground, behind the start
    take_off, home = items[0], loader.wp(0)
    assert take_off.z == pytest.approx(table[0, 6], abs=1e-3) and take_off.param1 == 14.0  # whole degrees
    geo = GeoReference(46.5, 7.5, 600)
    hx, hy = geo.from_geo(home.x, home.y)
    assert float(np.hypot(hx - table[0, 0], hy - table[0, 1])) == pytest.approx(table[0, 3] / np.tan(np.radians(14.5)),
                                                                               rel=0.05)
    assert items[1].param2 == 15.0  # DO_CHANGE_SPEED to the planned airspeed


def test_qgc_plan_fields(planned):
    out, _, table = planned
    plan_ = json.loads((out / "mission.plan").read_text())
    assert plan_problems(plan_) == []
    m = plan_["mission"]
    assert m["firmwareType"] == 3 and m["vehicleType"] == 1 and m["cruiseSpeed"] == 15.0
    assert m["globalPlanAltitudeMode"] == 2  # absolute: the altitudes agrifly checked, kept as written
    assert plan_["geoFence"]["polygons"] == [] and plan_["rallyPoints"]["points"] == []
    wps = [i for i in m["items"] if i["command"] == 16]
    assert all(i["AltitudeMode"] == 2 and i["frame"] == 0 and i["params"][6] == i["AMSLAltAboveTerrain"] for i in wps)
    assert wps[0]["params"][4:7] == pytest.approx(list(table[0, 4:7]), abs=1e-6)
    assert wps[-1]["params"][4:7] == pytest.approx(list(table[-1, 4:7]), abs=1e-6)
    # the .plan and the .waypoints hold the same items
    lines = (out / "mission.waypoints").read_text().splitlines()[2:]
    assert [int(ln.split("\t")[3]) for ln in lines] == [i["command"] for i in m["items"]]
    assert (out / "mission.param").read_text().count("\n") > 10


def test_geojson_and_kml_hold_the_path(planned):
    out, _, table = planned
    fc = json.loads((out / "path.geojson").read_text())
    feature = fc["features"][0]
    assert feature["geometry"]["type"] == "LineString"
    coords = np.array(feature["geometry"]["coordinates"])
    assert coords.shape == (len(table), 3)
    assert coords[:, 0] == pytest.approx(table[:, 5], abs=1e-7) and coords[:, 1] == pytest.approx(table[:, 4], abs=1e-7)
    assert coords[:, 2] == pytest.approx(table[:, 6], abs=1e-3)
    assert feature["properties"]["algorithm"] == "dbo"
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(out / "path.kml").getroot()
    text = root.find(".//k:LineString/k:coordinates", ns).text.split()
    kml = np.array([[float(v) for v in c.split(",")] for c in text])
    assert kml == pytest.approx(coords, abs=1e-6)
    assert root.find(".//k:altitudeMode", ns).text == "absolute"


def test_export_command_and_formats(tmp_path, capsys, planned):
    src, _, _ = planned
    out = tmp_path / "x"
    assert main(["export", str(src / "path.csv"), "--origin", "46.5,7.5,600", "--export", "waypoints,kml",
                 "--waypoint-tolerance", "0.5", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["mission.param", "mission.waypoints", "path.kml"]
    assert "within" in capsys.readouterr().out
    (out / "notes.txt").write_text("mine")  # an export again, of the geometry only: the mission files of the
    assert main(["export", str(src / "path.csv"), "--origin", "46.5,7.5,600", "--export", "geojson",  # one before
                 "--out", str(out)]) == 0  # had stayed beside it, there to be flown by `agrifly simulate DIR`
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "path.geojson"]
    assert main(["export", str(src / "path.csv"), "--export", "gpx", "--out", str(tmp_path / "y")]) == 2
    assert "unknown export format 'gpx'" in capsys.readouterr().err
    assert not (tmp_path / "y").exists()


def test_a_path_exported_onto_other_ground_is_checked_and_refused(tmp_path, capsys):
    """A path planned over map1, exported over map2, flies 72 m under one of map2's hills: the flight plan's
    own checks (take-off, landing, waypoints) all pass, so export had written it with exit 0.  The path is
    checked as plan checks its own: the report says where it fails, stderr says so in one line, exit 3;
    the files are written, as plan writes a path that is not flyable."""
    src = tmp_path / "plan"
    assert main(["plan", "--map", "map1", "--no-figure", "--export", "none", "--out", str(src)]) == 0
    capsys.readouterr()
    assert main(["export", str(src / "path.csv"), "--map", "map1", "--out", str(tmp_path / "same")]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith(f"the path in {str(src / 'path.csv')!r}: min clearance ") and line.endswith(": FLYABLE")
    out = tmp_path / "other"
    assert main(["export", str(src / "path.csv"), "--map", "map2", "--out", str(out)]) == 3
    captured = capsys.readouterr()
    first = captured.out.splitlines()[0]
    assert ": NOT FLYABLE: clearance -72.3 m < 5 m at 218 m along the path (x 75.9, y 186.7; lat " in first
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: the path is not flyable: clearance -72.3 m < 5 m at 218 m")
    assert (out / "mission.plan").is_file() and (out / "mission.waypoints").is_file()


def test_a_covers_path_exported_flies_its_sprayer_and_sorties_as_the_cover_did(tmp_path, capsys):
    """The path.csv of a 2-sortie cover, exported: the pump switched where its spray column says (not in the
    spraying band, which the transit from home crosses) and one mission per sortie, the very files the cover
    wrote (they had come out as one mission, the pump on from the start)."""
    small = ["--airspeed", "10", "--max-bank", "40", "--swath", "10", "--spray-band", "5,15", "--min-clearance", "3"]
    cov = tmp_path / "cover"
    assert main(["cover", "--map", "map1", "--field", "115,55;160,55;160,85;115,85", *small, "--spray-agl", "8",
                 "--tank", "1.5", "--no-figure", "--allow-incomplete", "--out", str(cov)]) == 0
    turn = re.search(r"tightest turn [0-9.]+ m", capsys.readouterr().out).group(0)
    out = tmp_path / "export"
    assert main(["export", str(cov / "path.csv"), *small, "--out", str(out)]) == 0
    # checked sortie by sortie, as the cover was: the sample at home that ends one and begins the next is no
    # reversal (a repeated sample, skipped by the turn check, had hidden it)
    assert turn in capsys.readouterr().out
    names = ["mission-1.plan", "mission-1.waypoints", "mission-2.plan", "mission-2.waypoints", "mission.param"]
    assert sorted(p.name for p in out.glob("mission*")) == names
    for name in names[1::2] + ["mission.param"]:
        assert (out / name).read_bytes() == (cov / name).read_bytes(), name


def test_a_path_placed_elsewhere_on_earth_is_refused_until_its_origin_is_given(tmp_path, capsys):
    """A plan made with --origin 30,100,500 exported without it: the mission files would be written in
    latitude and longitude round the default origin (25.0, 102.7), 617 km from where the path was planned."""
    src = tmp_path / "plan"
    assert main(["plan", "--map", "map1", "--origin", "30,100,500", "--no-figure", "--export", "none",
                 "--out", str(src)]) == 0
    capsys.readouterr()
    assert main(["export", str(src / "path.csv"), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"agrifly: error: path file {str(src / 'path.csv')!r} places its path at 30.00000, 100.00000, 510.0 m "
                   "above sea level (its lat, lon, alt_amsl columns), 617,299 m from where this terrain's georeference "
                   "puts its x, y, z; if it was planned with --origin 30.000000,100.000000,500, give that"]
    assert not (tmp_path / "x").exists()
    assert main(["export", str(src / "path.csv"), "--origin", "30,100,400", "--out", str(tmp_path / "y")]) == 2
    assert "100 m from where" in capsys.readouterr().err and not (tmp_path / "y").exists()  # the datum too
    assert main(["export", str(src / "path.csv"), "--origin", "30,100,500", "--out", str(tmp_path / "z")]) == 0


def test_terrain_frame_and_px4_files_are_read_back_by_view_as_written(tmp_path, capsys):
    """A map1 plan's take-off is launched 38 m south of the map: its terrain-frame altitude was written over
    the preset's ground there (a closed form, known everywhere) and read back refused as "outside the terrain
    read" (view and simulate exited 2 on agrifly's own files); read as the writer took it, every item lies
    where the AMSL file puts it.  A PX4 run's view reads its .plan, which names the firmware (the .waypoints,
    which does not, had been read as ArduPilot's and refused for PX4's DO_SET_ACTUATOR)."""
    from agrifly.io.missionfiles import read_mission
    from agrifly.terrain.geo import GeoReference
    from agrifly.terrain.site import Site

    runs = {}
    for frame in ("amsl", "terrain"):
        runs[frame] = tmp_path / frame
        assert main(["plan", "--map", "map1", "--altitude-frame", frame, "--no-figure", "--out", str(runs[frame])]) == 0
    site = Site.of("map1", geo=GeoReference(25.0, 102.7, 1900.0))
    (_, _, amsl), (_, _, terrain) = (read_mission(runs[f] / "mission.waypoints", site) for f in ("amsl", "terrain"))
    assert [i.command for i in terrain] == [i.command for i in amsl]
    assert min(i.xyz[1] for i in terrain if i.xyz is not None) < 0.0  # the launch point, off the map
    for a, t in zip(amsl, terrain):
        if a.xyz is not None:
            assert t.xyz == pytest.approx(a.xyz, abs=0.01)
    capsys.readouterr()
    assert main(["view", str(runs["terrain"]), "--no-open"]) == 0
    px4 = tmp_path / "px4"
    assert main(["plan", "--map", "map1", "--autopilot", "px4", "--no-figure", "--out", str(px4)]) == 0
    assert main(["view", str(px4), "--no-open"]) == 0


def test_plan_on_a_dem_with_geographic_endpoints(tmp_path, capsys):
    import rasterio
    from affine import Affine

    # a 400 m x 400 m valley in UTM 32N (Switzerland), 10 m cells
    xs = np.arange(41) * 10.0
    z = 500 + 0.002 * (xs[None, :] - 200) ** 2 + 0 * xs[:, None]
    with rasterio.open(tmp_path / "v.tif", "w", driver="GTiff", height=41, width=41, count=1, dtype="float64",
                       crs="EPSG:32632", transform=Affine(10, 0, 400000 - 5, 0, -10, 5200000 + 405)) as dst:
        dst.write(z, 1)
    from agrifly.terrain.dem import load_dem

    dem = load_dem(tmp_path / "v.tif")
    lat_s, lon_s = dem.geo.to_geo(400050.0, 5200050.0)
    lat_e, lon_e = dem.geo.to_geo(400350.0, 5200350.0)
    out = tmp_path / "p"
    code = main(["plan", "--dem", str(tmp_path / "v.tif"), "--start-geo", f"{lat_s},{lon_s},15",
                 "--end-geo", f"{lat_e},{lon_e},20", "--pop", "20", "--iters", "20", "--no-figure",
                 "--allow-infeasible", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["start"][:2] == pytest.approx([400050.0, 5200050.0], abs=0.2)
    assert s["start"][2] == pytest.approx(500 + 0.002 * (400050 - 400000 - 200) ** 2 + 15, abs=0.2)
    assert (out / "mission.plan").exists()


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--dem", "/nonexistent.tif", "--start", "0,0,10", "--end", "5,5,10"], "does not exist"),
        (["--dem", "__ASC__", "--start-geo", "46,7,10", "--end", "1020,2020,150"], "needs a georeferenced terrain"),
        (["--dem", "__ASC__", "--start", "1005,2005,150", "--end", "1030,2025,150"], "mission exports need a georeferenced DEM"),
        (["--dem", "__ASC__"], "give --start"),
        (["--dem", "__ASC__", "--window", "0,0,10,10", "--start", "0,0,1", "--end", "5,5,1"], "not inside the DEM"),
        (["--dem", "__ASC__", "--map", "map1"], "not both"),
        (["--origin", "95,7"], "--origin: latitude 95 is outside [-90, 90] degrees"),
        (["--start-geo", "1,2"], "expected LAT,LON,AGL"),
    ],
)
def test_bad_geo_invocations(tmp_path, capsys, args, fragment):
    asc = write_asc(tmp_path / "d.asc")
    args = [str(asc) if a == "__ASC__" else a for a in args]
    out = tmp_path / "never"
    assert main(["plan", *args, "--pop", "4", "--iters", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err
    assert not out.exists()


def test_plan_on_an_asc_dem_without_exports(tmp_path):
    asc = write_asc(tmp_path / "d.asc")
    out = tmp_path / "ok"
    assert main(["plan", "--dem", str(asc), "--start", "1005,2005,140", "--end", "1035,2025,150", "--export", "none",
                 "--pop", "6", "--iters", "2", "--no-figure", "--allow-infeasible", "--out", str(out)]) == 0
    assert (out / "path.csv").read_text().splitlines()[0] == "x,y,z,agl"


def test_evaluate_and_export_on_a_dem(tmp_path, capsys):
    import rasterio
    from affine import Affine

    z = np.full((41, 81), 700.0)  # 800 m x 400 m, flat at 700 m
    with rasterio.open(tmp_path / "flat.tif", "w", driver="GTiff", height=41, width=81, count=1, dtype="float64",
                       crs="EPSG:32632", transform=Affine(10, 0, 400000 - 5, 0, -10, 5200000 + 405)) as dst:
        dst.write(z, 1)
    csv = tmp_path / "p.csv"
    csv.write_text("x,y,z\n400300,5200200,720\n400400,5200200,720\n")  # 100 m at 20 m AGL
    assert main(["evaluate", str(csv), "--dem", str(tmp_path / "flat.tif"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    # the grid spans the swath corridor: the path's box grown by half the swath and a cell (11 m)
    assert report["grid"]["spans"] == "swath corridor"
    assert report["grid"]["bounds_m"] == [400289.0, 5200189.0, 400411.0, 5200211.0]
    # CR over the terrain read (the whole 800 m x 400 m DEM, within the 1000 m read margin), not the corridor
    assert report["covered_cells"] == 100 * 20 and report["target_cells"] == 800 * 400
    assert report["coverage_rate"] == 2000 / 320000 and report["target"]["area_m2"] == 320000.0
    out = tmp_path / "x"
    assert main(["export", str(csv), "--dem", str(tmp_path / "flat.tif"), "--out", str(out)]) == 0
    plan_ = json.loads((out / "mission.plan").read_text())
    wps = [i for i in plan_["mission"]["items"] if i["command"] == 16]
    assert [i["Altitude"] for i in wps] == [720.0, 720.0]  # AltitudeMode 2: above sea level, as checked
    assert [i["AMSLAltAboveTerrain"] for i in wps] == [720.0, 720.0]
    # the take-off from the ground 20 / tan(14.5 deg) = 77.3 m behind the start, the landing as far beyond the end
    home = plan_["mission"]["plannedHomePosition"]
    assert home[2] == pytest.approx(700.0)
    land = plan_["mission"]["items"][-1]
    assert land["command"] == 21 and land["Altitude"] == pytest.approx(700.0)


X0, Y0 = 500000.0, 4000000.0  # the slope DEM's path start (UTM 16N)


def _slope_dem(path):
    """Ground falling at 10 % west of (X0, Y0) for 1.5 km, then a plain 150 m lower; rising east."""
    import rasterio
    from affine import Affine

    x = np.arange(-6000.0, 3001.0, 20.0)  # metres east of the path's start, node centres
    z = np.tile(1000.0 + 0.1 * np.maximum(x, -1500.0), (301, 1))  # 6 km north-south
    with rasterio.open(path, "w", driver="GTiff", height=301, width=x.size, count=1, dtype="float64",
                       crs="EPSG:32616", transform=Affine(20, 0, X0 - 6000 - 10, 0, -20, Y0 + 3000 + 10)) as dst:
        dst.write(z, 1)
    return path


def test_export_reads_the_dem_as_far_as_its_take_off_over_falling_ground_needs(tmp_path, capsys):
    """The aerosonde's 5 deg take-off (its 6 deg limit less half a degree, in the whole degrees ArduPlane reads)
    climbs at tan 0.0875, less steeply than the ground falls: the
    take-off line from 60 m up meets the plain 210 / 0.0875 = 2,400 m behind the start, beyond the 1 km
    read the path's samples alone ask for: the read grows."""
    import math

    _slope_dem(tmp_path / "slope.tif")
    x0, y0 = X0, Y0
    csv = tmp_path / "p.csv"
    csv.write_text("x,y,z\n" + "\n".join(f"{x0 + d:.1f},{y0:.1f},{1060.0 + 0.1 * d:.1f}" for d in range(0, 801, 20)))
    out = tmp_path / "x"
    assert main(["export", str(csv), "--dem", str(tmp_path / "slope.tif"), "--aircraft", "aerosonde",
                 "--finish", "none", "--out", str(out)]) == 0, capsys.readouterr()
    run = 210.0 / math.tan(math.radians(5.0))
    assert f"a {run:.0f} m climb at 5.0 deg" in capsys.readouterr().out
    home = json.loads((out / "mission.plan").read_text())["mission"]["plannedHomePosition"]
    assert home[2] == pytest.approx(850.0)


def test_a_plan_searches_its_own_read_and_its_files_are_checked_as_far_as_the_take_off_reaches(tmp_path, capsys):
    """The same slope planned: the search reads round its ends as far as its route search's goal reaches,
    8 x 1.5 R_min = 1,325 m for the aerosonde (a wider read would change the plan), the mission files'
    checks read the DEM down to the plain 2,400 m behind the start."""
    import math

    from agrifly.flight.presets import get_aircraft
    from agrifly.planning.route import route_room_m

    room = route_room_m(get_aircraft("aerosonde").aircraft)
    assert room == pytest.approx(8 * 1.5 * get_aircraft("aerosonde").aircraft.r_min_m)

    dem = _slope_dem(tmp_path / "slope.tif")
    out = tmp_path / "p"
    argv = ["plan", "--dem", str(dem), "--start", f"{X0},{Y0},1060", "--end", f"{X0 + 800},{Y0},1140",
            "--aircraft", "aerosonde", "--finish", "none", "--pop", "10", "--iters", "3", "--no-figure",
            "--allow-infeasible", "--json", "--out", str(out)]
    assert main(argv) == 0
    s = json.loads(capsys.readouterr().out)
    xmin, ymin, xmax, ymax = s["terrain_bounds_m"]
    assert xmin == pytest.approx(X0 - room, abs=20) and xmax == pytest.approx(X0 + 800 + room, abs=20)
    (sortie,) = s["flight_plan"]["sorties"]
    take_off = next(c for c in sortie["checks"] if c["name"] == "take-off")
    assert take_off["ok"], take_off["line"]
    # the line back along the path's first heading meets the plain at 850 m, 210 m below the start
    assert take_off["run_m"] == pytest.approx(210.0 / math.tan(math.radians(5.0)), abs=1.0)
    assert sortie["home"]["z"] == pytest.approx(850.0)
