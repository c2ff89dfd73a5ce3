"""``agrifly cover`` from the command line: files, mission commands, refusals."""

import csv
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from qgc_rules import plan_problems
from support import run_cli, with_flags

SMALL = ["--airspeed", "10", "--max-bank", "40", "--swath", "10", "--spray-band", "5,15", "--min-clearance", "3",
         "--spray-agl", "8"]
MAP_FIELD = "115,55;160,55;160,85;115,85"


@pytest.fixture(scope="module")
def map_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cover") / "run"
    # a hill flank: the climb and dive limits keep part of it out of the band (incomplete, accepted here)
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", MAP_FIELD, *SMALL, "--out", str(out),
                                   "--allow-incomplete")
    return code, stdout, stderr, out


def test_cover_writes_its_files(map_run):
    code, stdout, stderr, out = map_run
    assert code == 0, stderr
    assert "lanes" in stdout and "coverage" in stdout and "FEASIBLE" in stdout
    assert sorted(p.name for p in out.iterdir()) == ["cover.png", "mission.html", "mission.param", "mission.plan",
                                                     "mission.waypoints", "path.csv", "path.geojson", "path.kml",
                                                     "summary.json"]
    with open(out / "path.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["x", "y", "z", "agl", "lat", "lon", "alt_amsl", "phase", "spray", "sortie"]
    assert {r["phase"] for r in rows} == {"transit", "turn", "lane"}
    assert {r["spray"] for r in rows} == {"0", "1"}
    assert all(r["phase"] == "lane" for r in rows if r["spray"] == "1")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "cover" and summary["feasibility"]["feasible"]
    assert summary["lanes"]["direction"]["why"]
    assert summary["lanes"]["direction"]["order"]["order"] == "exact (Held-Karp)"
    assert summary["lanes"]["turn_radius_m"] == pytest.approx(1.2 * summary["aircraft"]["r_min_m"])
    assert all("lane(s) across" in why for why in summary["lanes"]["direction"]["lane_count"])
    assert "order: exact (Held-Karp)" in stdout and "lanes: " in stdout
    assert 0 < summary["evaluation"]["coverage_rate"] <= 1
    assert summary["field"]["area_ha"] == pytest.approx(45 * 30 / 1e4)


def test_mission_files_carry_sprayer_commands(map_run):
    from pymavlink import mavutil, mavwp

    *_, out = map_run
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(out / "mission.waypoints"))
    items = [loader.wp(i) for i in range(n)]
    # ArduPlane has no sprayer library: the pump is servo output 9, 1900 us on, 1100 us off
    assert not any(w.command == mavutil.mavlink.MAV_CMD_DO_SPRAYER for w in items)
    pump = [int(w.param2) for w in items if w.command == mavutil.mavlink.MAV_CMD_DO_SET_SERVO]
    assert {int(w.param1) for w in items if w.command == mavutil.mavlink.MAV_CMD_DO_SET_SERVO} == {9}
    with open(out / "path.csv") as fh:
        rows = list(csv.DictReader(fh))
    spray = [r["spray"] == "1" for r in rows]
    runs = sum(1 for a, b in zip([False] + spray, spray) if b and not a)
    assert pump == [1900, 1100] * runs  # opened and closed once per sprayed run, in order
    # each pump item follows the waypoint standing on the sample where the sprayer changes
    for k, w in enumerate(items):
        if w.command == mavutil.mavlink.MAV_CMD_DO_SET_SERVO:
            wp = items[k - 1]
            assert wp.command == mavutil.mavlink.MAV_CMD_NAV_WAYPOINT
            i = int(np.argmin([abs(float(r["lat"]) - wp.x) + abs(float(r["lon"]) - wp.y) for r in rows]))
            assert spray[i] == (w.param2 == 1900) and (i == 0 or spray[i - 1] != spray[i])
    plan = json.loads((out / "mission.plan").read_text())
    mission = plan["mission"]["items"]
    assert [i["params"][1] for i in mission if i["command"] == 183] == pump
    assert plan_problems(plan) == []
    param = (out / "mission.param").read_text()
    assert "SERVO9_FUNCTION,0" in param and "SERVO9_MIN,1100" in param and "SERVO9_MAX,1900" in param


def test_geojson_and_kml_hold_field_lanes_and_path(map_run):
    *_, out = map_run
    doc = json.loads((out / "path.geojson").read_text())
    kinds = {f["properties"]["kind"]: f["geometry"]["type"] for f in doc["features"]}
    assert kinds == {"field": "MultiPolygon", "lanes": "MultiLineString", "sprayer on": "MultiLineString",
                     "path": "LineString"}
    kml = (out / "path.kml").read_text()
    assert "<Polygon>" in kml and "<name>lanes</name>" in kml and "absolute" in kml


def test_kml_carries_the_sprayed_runs_of_the_geojson_at_their_flown_altitudes(map_run):
    import xml.etree.ElementTree as ET

    *_, out = map_run
    runs = next(f for f in json.loads((out / "path.geojson").read_text())["features"]
                if f["properties"]["kind"] == "sprayer on")["geometry"]["coordinates"]
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    mark = next(p for p in ET.parse(out / "path.kml").getroot().iterfind(".//k:Placemark", ns)
                if p.find("k:name", ns).text == "sprayer on")
    lines = [[tuple(map(float, c.split(","))) for c in ls.find("k:coordinates", ns).text.split()]
             for ls in mark.iterfind(".//k:LineString", ns)]
    assert runs and len(lines) == len(runs)
    with open(out / "path.csv") as fh:
        alts = {(round(float(r["lon"]), 6), round(float(r["lat"]), 6)): float(r["alt_amsl"]) for r in csv.DictReader(fh)}
    for line, (a, b) in zip(lines, runs):  # the same ends as the GeoJSON's runs, altitudes from path.csv
        assert line[0][:2] == pytest.approx(tuple(a), abs=1e-7) and line[-1][:2] == pytest.approx(tuple(b), abs=1e-7)
        assert all(alt == pytest.approx(alts[(round(lo, 6), round(la, 6))], abs=1e-3) for lo, la, alt in line)


def test_view_regenerates_a_cover_mission(map_run):
    *_, out = map_run
    before = (out / "mission.html").stat().st_size
    (out / "mission.html").unlink()
    code, stdout, stderr = run_cli("view", str(out), "--no-open")
    assert code == 0, stderr
    html = (out / "mission.html").read_text()
    assert "field outline" in html and "sprayer on" in html
    assert abs(len(html) - before) < 0.2 * before


def test_an_unflyable_mission_exits_3_and_says_why(tmp_path):
    code, stdout, stderr = run_cli("cover", "--map", "map2", "--field", "10,10;60,10;60,35;10,35", *SMALL,
                                   "--out", str(tmp_path / "x"), "--no-figure", "--export", "none")
    assert code == 3
    assert "not flyable" in stderr and len(stderr.strip().splitlines()) == 1


def _hills(x, y):
    return 300 + 120 * np.sin(x / 700.0) * np.cos(y / 900.0) + 25 * np.sin(x / 160 + y / 210)


def _dem(tmp_path, cell: float) -> list[str]:
    """The same hills sampled every ``cell`` metres, from (920, 920) to (2300, 2300): the DEM flags."""
    x = np.arange(920.0, 2300.0 + 1e-9, cell)
    p = tmp_path / f"hills-{cell:g}.npy"
    np.save(p, _hills(*np.meshgrid(x, x)).astype("float32"))
    return ["--dem", str(p), "--dem-cell", f"{cell:g}", "--dem-origin", "920,920"]


HILL_FIELD = ["--field", "1500,1500;1700,1500;1700,1700;1500,1700", "--home", "1480,1480,330", "--spray-agl", "25",
              "--no-figure", "--export", "none"]


def test_a_flyable_mission_that_sprays_little_of_its_field_is_incomplete_exit_3(tmp_path):
    # 92 m cells: the margin is kept over each cell's highest node, which lifts the lanes above the band
    dem, out = _dem(tmp_path, 92.0), tmp_path / "coarse"
    code, stdout, stderr = run_cli("cover", *dem, *HILL_FIELD, "--out", str(out), timeout=300)
    assert code == 3 and len([e for e in stderr.splitlines() if not e.startswith("agrifly: warning:")]) == 1
    job = json.loads((out / "summary.json").read_text())["job"]
    assert job["complete"] is False and job["coverage_rate"] < 0.5 and job["min_coverage"] == 0.95
    assert f"covers {100 * job['coverage_rate']:.1f} % of the field, below the 95 % asked for" in stderr
    for part in ("the DEM's 92 m cells", "21 m safety margin (5 m clearance + 16 m DEM accuracy", "a finer DEM",
                 "above the 8-30 m band", "--allow-incomplete"):
        assert part in stderr, part
    assert "FEASIBLE; INCOMPLETE: " in stdout and "not sprayed: " in stdout
    code, stdout, stderr = run_cli("cover", *dem, *HILL_FIELD, "--out", str(out), "--allow-incomplete", timeout=300)
    assert code == 0 and "INCOMPLETE" in stdout and "the job is not done" not in stderr
    code, stdout, stderr = run_cli("cover", *dem, *HILL_FIELD, "--out", str(out), "--min-coverage", "0.1", timeout=300)
    assert code == 0 and "FEASIBLE; COMPLETE" in stdout and "the job is not done" not in stderr  # asked for less


def test_the_same_field_on_a_10_m_dem_is_sprayed_whole(tmp_path):
    out = tmp_path / "fine"
    code, stdout, stderr = run_cli("cover", *_dem(tmp_path, 10.0), *HILL_FIELD, "--out", str(out), timeout=300)
    assert code == 0, stderr
    job = json.loads((out / "summary.json").read_text())["job"]
    assert job["complete"] is True and job["coverage_rate"] >= 0.98 and job["why_not"] == ""
    assert "FEASIBLE; COMPLETE: the deposit covers" in stdout


def _geo_field(tmp_path, rings):
    from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference

    geo = GeoReference(*DEFAULT_ORIGIN)
    coords = []
    for ring in rings:
        a = np.asarray(ring, float)
        lat, lon = geo.to_geo(a[:, 0], a[:, 1])
        coords.append([[float(x), float(y)] for x, y in zip(lon, lat)])
    p = tmp_path / "field.geojson"
    p.write_text(json.dumps({"type": "Polygon", "coordinates": coords}))
    return str(p)


@pytest.mark.parametrize("field,extra,message", [
    ("0,0;100,100;100,0;0,50", [], "not a simple polygon"),
    ("50,50;100,50;150,50", [], "degenerate"),
    ("150,150;250,150;250,250;150,250", [], "not inside the terrain"),
    ("100,100;108,100;108,106;100,106", [], "smaller than one swath"),
    ("missing.kml", [], "no such file"),
    (MAP_FIELD, ["--home", "100,100,5"], "under the terrain"),
    (MAP_FIELD, ["--angle", "north"], "--angle: expected auto or a number"),
    (MAP_FIELD, ["--lane-spacing", "-3"], "lane spacing must be"),
    (MAP_FIELD, ["--spray-agl", "40"], "outside the spraying band"),
    (MAP_FIELD, ["--lane", "20"], "unknown option --lane; did you mean --lane-spacing?"),
    (MAP_FIELD, ["--min-coverage", "1.5"], "the minimum coverage must lie in [0, 1], got 1.5"),
    (MAP_FIELD, ["--turn-radius-factor", "0.9"], "the turn radius factor must lie in [1, 10]"),
    (MAP_FIELD, ["--endurance", "0.5"], "the field is out of the aircraft's reach: a sortie that sprays the lane at"),
    (MAP_FIELD, ["--endurance", "0.3"], "a sortie's take-off and landing alone fly 15.1 s of the 14.4 s its endurance leaves"),
    (MAP_FIELD, ["--tank", "lots"], "--tank: expected none or a number, got 'lots'"),
    (MAP_FIELD, ["--reserve", "1"], "the reserve is a share of the endurance in [0, 1), got 1"),
    (MAP_FIELD, ["--endurance", "0"], "endurance must be"),
    (MAP_FIELD, ["--flow", "5", "--rate", "10"], "give --flow or --rate, not both"),
    (MAP_FIELD, ["--rate", "100", "--max-flow", "20"], "L/min, more than the pump's 20 L/min"),
    (MAP_FIELD, ["--flow", "30", "--max-flow", "20"], "the flow asked for is 30.0 L/min, more than the pump's 20"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, field, extra, message):
    out = tmp_path / "never"
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", field, *with_flags(SMALL, extra), "--out", str(out))
    assert code == 2, stderr
    assert message in stderr and len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr
    assert not out.exists()


def test_a_field_refused_after_a_sortie_was_kept_short_says_why_its_need_meets_the_budget(tmp_path):
    """With 1.7 min of endurance the sortie planned from (582, 462) flew 88 m beyond its straight estimate; split again
    with 89 m kept for it, a metre of its lane and home is over the budget, and the refusal gives the need as the estimate
    and the room (the need and the limit had once read as one number, a review, 2026-12-25).  Flat ground, home 100 m
    from the field's corner: 1.8 min flies it in 11 sorties, where every sortie's budget had been scaled by the worst
    one's miss and it had been refused (so had 1.85 and 1.9 min)."""
    dem = tmp_path / "flat.npy"
    np.save(dem, np.full((101, 101), 100.0))
    argv = ["cover", "--dem", str(dem), "--dem-cell", "10", "--dem-origin", "0,0", "--home", "200,200,110", "--export",
            "none", "--no-figure", "--field", "300,300;600,300;600,500;300,500", "--out", str(tmp_path / "o")]
    code, _, stderr = run_cli(*argv, "--endurance", "1.7")
    assert code == 2 and len(stderr.strip().splitlines()) == 1, stderr
    assert "a sortie that sprays the lane at (582, 462) m needs at least 949 m by its straight estimate and the 89 m " \
           "kept for what the sortie planned from there flew beyond its estimate: about 1038 m of flight (69.2 s at " \
           "15 m/s), more than the 69.1 s a sortie may fly" in stderr  # a metre of the lane and home (a review: the
    # need had been the sortie spraying none of it, which fits, and the refusal had read "79.8 s, more than 79.9 s")
    code, _, stderr = run_cli(*argv, "--endurance", "1.8", "--end", "990,990,110")  # the end, not the field, the limit
    assert code == 2 and stderr.strip() == (
        "agrifly: error: the end point at (990, 990) m is out of the aircraft's reach: a sortie that sprays the last "
        "lane's last metre at (301, 488) m and flies on to it needs at least 1191 m of flight (79.4 s at 15 m/s), more "
        "than the 73.9 s a sortie may fly (108.0 s endurance less the 20 % reserve and 12.5 s of take-off and "
        "landing); an end nearer the field, a longer endurance or a smaller reserve would help")
    assert not (tmp_path / "o").exists()
    code, stdout, stderr = run_cli(*argv, "--endurance", "1.8", "--json")
    assert code == 0, stderr
    s = json.loads(stdout)
    assert s["sorties"]["count"] == 11
    usable = s["sorties"]["usable_s"] - s["sorties"]["ends_s"]
    assert all(x["flight_time_s"] <= usable + 1e-6 for x in s["evaluation"]["sorties"])


@pytest.mark.parametrize("limit, sorties", [(["--endurance", "2"], 4), (["--tank", "9"], 6)])
def test_a_sortie_over_its_limit_is_kept_short_without_cutting_the_others(tmp_path, limit, sorties):
    """Flat ground, a 300 x 200 m field of 8 lanes (2,400 m sprayed, 48 L at 18 L/min and 15 m/s).  With 2 min of
    endurance the first split's sorties flew up to 5 % beyond their straight estimates, and every sortie's budget had
    been scaled by the worst one's miss: 7 sorties, 523 s, where 4 fly it in 312 s.  With a 9 L tank each sortie but
    the last sprays it full: 6 sorties, the fewest 48 L allow (8 L: 7, one spraying 82 m, where the tank had been
    counted at cos 15 deg, as though every lane climbed at the limit; 6 full tanks of 8 L now fly it but for 1e-4 of
    the tank kept back for the estimate's rounding, so 7)."""
    dem = tmp_path / "flat.npy"
    np.save(dem, np.zeros((161, 161)))
    code, stdout, stderr = run_cli("cover", "--dem", str(dem), "--dem-cell", "5", "--dem-origin", "-200,-200", "--home",
                                   "0,0,10", "--field", "50,50;350,50;350,250;50,250", *limit, "--export", "none",
                                   "--no-figure", "--json", "--out", str(tmp_path / "o"))
    assert code == 0, stderr
    s = json.loads(stdout)
    rows = s["evaluation"]["sorties"]
    assert s["sorties"]["count"] == len(rows) == sorties
    assert s["evaluation"]["coverage_rate"] >= 0.99
    if s["sorties"]["tank_l"] is not None:
        assert sorties == math.ceil(s["evaluation"]["liquid_l"] / 9.0)
        assert all(x["liquid_l"] <= 9.0 + 1e-9 for x in rows) and min(x["liquid_l"] for x in rows[:-1]) > 0.99 * 9.0
    else:
        assert all(x["flight_time_s"] <= s["sorties"]["usable_s"] - s["sorties"]["ends_s"] + 1e-6 for x in rows)


def test_a_field_file_with_latitude_first_is_called_swapped_and_placed_in_degrees(tmp_path):
    from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference

    lat, lon = GeoReference(*DEFAULT_ORIGIN).to_geo(np.array([60.0, 120, 120, 60]), np.array([60.0, 60, 120, 120]))
    swapped = tmp_path / "swapped.geojson"  # [lat, lon]: GeoJSON wants [lon, lat]
    swapped.write_text(json.dumps({"type": "Polygon", "coordinates": [[[float(a), float(o)] for a, o in zip(lat, lon)]]}))
    code, _, stderr = run_cli("cover", "--map", "map1", "--field", str(swapped), "--out", str(tmp_path / "x"))
    assert code == 2 and stderr.strip().endswith("latitude and longitude swapped? GeoJSON and KML give longitude first")
    far = tmp_path / "far.geojson"  # right order, 1 km north: told where it is and where the terrain is
    far.write_text(json.dumps({"type": "Polygon", "coordinates": [[[float(o), float(a) + 0.01] for a, o in zip(lat, lon)]]}))
    code, _, stderr = run_cli("cover", "--map", "map1", "--field", str(far), "--out", str(tmp_path / "x"))
    assert code == 2 and "is not inside the terrain" in stderr and "; the field lies at lat 25.01081, lon 102.70089" \
        in stderr and "; the terrain covers lat 25.00000..25.00181, lon 102.70000..102.70198" in stderr
    assert not (tmp_path / "x").exists()


def test_unsprayed_runs_are_placed_in_degrees_too(map_run):
    s = json.loads((map_run[3] / "summary.json").read_text())
    u = s["unsprayed"][0]
    from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference

    lat, lon = GeoReference(*DEFAULT_ORIGIN).to_geo(*u["from_xy"])
    assert u["from_latlon"] == [float(lat), float(lon)]
    assert f"; lat {float(lat):.5f}, lon {float(lon):.5f})" in map_run[1]


def test_field_files_in_an_unknown_crs_or_empty_are_refused(tmp_path):
    p = tmp_path / "utm.geojson"
    p.write_text(json.dumps({"type": "Polygon", "coordinates": [[[500000, 2700000], [500100, 2700000],
                                                                  [500100, 2700100], [500000, 2700000]]]}))
    empty = tmp_path / "empty.geojson"
    empty.write_text(json.dumps({"type": "FeatureCollection", "features": []}))
    for f, message in ((p, "unknown CRS"), (empty, "holds no polygon")):
        code, _, stderr = run_cli("cover", "--map", "map1", "--field", str(f), "--out", str(tmp_path / "n"))
        assert code == 2 and message in stderr
        assert not (tmp_path / "n").exists()


def test_geojson_field_with_a_hole(tmp_path):
    field = _geo_field(tmp_path, [[(110, 50), (165, 50), (165, 90), (110, 90), (110, 50)],
                                  [(130, 65), (140, 65), (140, 75), (130, 75), (130, 65)]])
    out = tmp_path / "run"
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", field, *SMALL, "--out", str(out),
                                   "--no-figure", "--json", "--allow-infeasible", "--allow-incomplete")
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert summary["field"]["holes"] == 1
    assert summary["field"]["area_ha"] == pytest.approx((55 * 40 - 100) / 1e4, rel=1e-3)


def test_sorties_split_where_the_endurance_less_its_reserve_would_run_out(tmp_path):
    out = tmp_path / "short"
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", MAP_FIELD, *SMALL, "--endurance", "1.2",
                                   "--out", str(out), "--no-figure", "--export", "none", "--allow-incomplete")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["sorties"]["endurance_s"] == 72.0 and s["sorties"]["reserve"] == 0.2
    assert s["sorties"]["usable_s"] == pytest.approx(57.6) and s["sorties"]["count"] >= 2
    assert all(x["flight_time_s"] <= 57.6 for x in s["evaluation"]["sorties"])  # home to home, as planned
    assert "endurance 1.2 min less 20 % reserve: 1.0 min a sortie" in stdout


def test_a_rate_sets_the_flow_over_the_lane_spacing_and_airspeed(tmp_path):
    out = tmp_path / "rate"
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", MAP_FIELD, *SMALL, "--rate", "10",
                                   "--lane-spacing", "8", "--out", str(out), "--no-figure", "--export", "none",
                                   "--allow-incomplete")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["sprayer"]["flow_lpm"] == pytest.approx(10 * 8 * 10 * 60 / 1e4)  # L/ha x m x m/s -> L/min: 4.8
    assert s["sorties"]["rate_lpha"] == 10 and "sorties: 10 L/ha asked: flow 4.80 L/min" in stdout
    assert s["evaluation"]["deposition"]["nominal_lpha"] == pytest.approx(10.0, rel=0.05)


@pytest.mark.filterwarnings("ignore:the spraying band")
@pytest.mark.parametrize("aircraft, tank, endurance", [("aerosonde", 2.5, None), ("j3cub", None, 16160.0),
                                                       (None, None, None)])
def test_the_tank_and_endurance_default_to_the_aircraft_s(aircraft, tank, endurance):
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import cover_spec

    # 17 m: above each preset's margin and the metre over it (5 m clearance + its 10 m tracking allowance)
    argv = ["cover", "--map", "map1", "--field", MAP_FIELD, "--home", "0,0,40", "--spray-agl", "17"] + (
        ["--aircraft", aircraft] * bool(aircraft))
    c = cover_spec(build_parser().parse_args(argv)).cover
    assert (c.tank_l, c.endurance_s, c.reserve) == (tank, endurance, 0.2)
    c = cover_spec(build_parser().parse_args(argv + ["--tank", "7", "--endurance", "30", "--reserve", "0.3"])).cover
    assert (c.tank_l, c.endurance_s, c.reserve) == (7.0, 1800.0, 0.3)  # the flags given win
    assert cover_spec(build_parser().parse_args(argv + ["--tank", "none"])).cover.tank_l is None  # one sortie
    if endurance is None:  # a reserve given with no endurance to apply to is said, not dropped silently
        with pytest.warns(UserWarning, match="--reserve has no endurance to apply to"):
            cover_spec(build_parser().parse_args(argv + ["--reserve", "0.3"]))


#: the J-3 Cub's route search reaches 8 curve radii of 1.5 R_min (196.8 m) round the ends: 2,362 m
CUB_ROUTE_ROOM = 8 * 1.5 * 196.81096281182698


@pytest.mark.parametrize("extra, reach", [([], 1.5 * 60 / np.tan(np.radians(2.0))),  # the Cub's 2 deg take-off
                                          (["--launch", "air", "--finish", "none"], CUB_ROUTE_ROOM),  # no line
                                          (["--margin", "600"], 600.0)])  # a margin given is the user's
def test_the_dem_is_read_far_enough_for_the_take_off_and_landing_lines(tmp_path, extra, reach):
    # the Cub climbs out at 2 deg: from 60 m above flat ground its take-off line runs 1,718 m from home, 2,577 m
    # with the read's 1.5 times; the default 1 km read around the field and home left it off the terrain read
    # (the files then failed).  Without a take-off or landing the read holds the route search's reach.
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import cover_spec

    dem = tmp_path / "flat.npy"
    np.save(dem, np.zeros((801, 801)))
    argv = ["cover", "--dem", str(dem), "--dem-cell", "10", "--dem-origin", "0,0", "--aircraft", "j3cub",
            "--field", "3800,3800;4200,3800;4200,4100;3800,4100", "--home", "4000,3500,60", "--spray-agl", "20",
            "--export", "none", *extra]
    b = cover_spec(build_parser().parse_args(argv)).site.terrain.bounds
    assert b.ymin == pytest.approx(3500.0 - reach, abs=10.0) and b.ymax == pytest.approx(4100.0 + reach, abs=10.0)


def test_the_report_says_the_transits_flew_straight_and_the_optimiser_asked_for_was_not_needed(tmp_path):
    dem = tmp_path / "flat.npy"
    np.save(dem, np.zeros((121, 121)))
    code, stdout, stderr = run_cli("cover", "--dem", str(dem), "--dem-cell", "10", "--dem-origin", "0,0",
                                   "--field", "500,500;800,500;800,700;500,700", "--home", "400,400,10",
                                   "--algorithm", "pso", "--export", "none", "--no-figure", "--out", str(tmp_path / "o"))
    assert code == 0, stderr
    assert "transits: 2 straight lines, none searched (the optimiser, pso, was not needed)" in stdout
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert [t["to_field"]["algorithm"] for t in summary["transit"]] == ["straight line"]


def _edge_dem(tmp_path, bowl: bool = False) -> list[str]:
    """A geographic DEM 300 m above the datum (1 arc second cells, about 4.97 x 6.18 km) and a 6 ha field
    400 m east of a home 100 m from its west edge, 10 m up; with ``bowl``, home 20 m up at the bottom of a
    bowl rising 15 m within 100 m of it on every side (the 31 m cells' highest nodes 6 m above it).  The DEM's accuracy is given as 3 m (the margin 8 m)."""
    lat0, lon0, n = 36.45, -84.05, 201
    step_x = 111_320.0 * np.cos(np.radians(lat0 + 100 / 3600)) / 3600  # m per cell east at the DEM's centre
    west = -(n - 1) / 2 * step_x
    home_x = west + 100.0
    y, x = (np.mgrid[0:n, 0:n] - (n - 1) / 2) * np.array([[[111_000.0 / 3600]], [[step_x]]])
    heights = 300.0 + (np.minimum(0.15 * np.hypot(x - home_x, y), 15.0) if bowl else 0.0 * x)
    dem = tmp_path / ("bowl.npz" if bowl else "edge.npz")
    np.savez(dem, heights=heights, cell=1 / 3600, origin=(lon0, lat0), crs="geographic")
    f = home_x + 400.0
    return ["--dem", str(dem), "--field", f"{f:.1f},-100;{f + 300:.1f},-100;{f + 300:.1f},100;{f:.1f},100",
            "--home", f"{home_x:.1f},0,{320 if bowl else 310}", "--dem-accuracy", "3", "--export", "plan", "--no-figure"]


def test_a_cover_whose_landing_would_leave_the_terrain_lands_on_a_heading_where_its_files_pass(tmp_path):
    out = tmp_path / "edge"
    code, stdout, stderr = run_cli("cover", *_edge_dem(tmp_path), "--out", str(out))
    assert code == 0, stderr
    e = json.loads((out / "summary.json").read_text())["end_headings"]
    assert e["found"] and e["failed"] == ["landing"]
    assert (f"take-off and landing: the landing failed on the heading the first transits flew; flown again landing on "
            f"{e['landing_heading_deg']:.0f} deg, where it passes") in stdout
    assert f"heading {e['landing_heading_deg']:03.0f} deg, touching down at" in stdout  # the landing flies it
    assert plan_problems(json.loads((out / "mission.plan").read_text())) == []


def test_a_cover_from_a_bowl_no_landing_leaves_says_so_and_exits_3(tmp_path):
    code, stdout, stderr = run_cli("cover", *_edge_dem(tmp_path, bowl=True), "--out", str(tmp_path / "bowl"))
    assert code == 3
    assert "the landing passes on 0 of 72 headings, so no cover was flown again" in stdout
    assert "where the terrain allows no take-off or landing there, --finish rtl leaves it out" in stderr


def test_the_sorties_leave_room_for_their_take_off_and_landing_within_the_endurance(tmp_path, capsys):
    """The sorties had been split on their paths alone ("take-off and landing not counted"): with a 2.35 min
    endurance one had flown 143 s of the 141 s with its take-off and landing, FEASIBLE, files passing, and then
    its files failed their endurance check.  Each sortie's budget now keeps the longest take-off and landing
    off it (flat ground: ``h / tan(slope)`` of each line and the float strip, at the airspeed); the files' check
    still holds a sortie split without that room (``ends_s=0``), which ``cover_mission`` then splits again with the
    ends measured.  A return to launch after the sortie is not counted, and the check's line says so."""
    import math

    from agrifly.cli import main
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import cover_spec
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.ends import float_strip_m, landing_slope_rad, take_off_slope_rad
    from agrifly.flightplan.replan import cover_mission
    from agrifly.mission import cover

    np.savez(tmp_path / "g.npz", heights=np.zeros((301, 301)), cell=np.array([0.0001, 0.0001]),
             origin=np.array([-84.3, 36.5]), crs="geographic")
    argv = ["cover", "--dem", str(tmp_path / "g.npz"), "--home", "-400,-400,25", "--aircraft", "aerosonde",
            "--spray-agl", "22", "--field", "-150,-150;150,-150;150,150;-150,150", "--no-figure", "--export", "plan"]
    assert main([*argv, "--endurance", "1.9", "--out", str(tmp_path / "a")]) == 2
    assert "and 32.9 s of take-off and landing); a home nearer the field" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()
    assert main([*argv, "--endurance", "3", "--out", str(tmp_path / "b")]) == 0
    assert "2.4 min a sortie, 33 s of it kept for the take-off and landing" in capsys.readouterr().out
    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    spec = cover_spec(build_parser().parse_args([*argv, "--endurance", "3"]))
    v = spec.air_aircraft.airspeed_mps  # 25 m/s; the path's start and end 25 m above the flat ground
    ends = (25.0 / math.tan(take_off_slope_rad(spec.air_aircraft)) + float_strip_m(v)
            + 25.0 / math.tan(landing_slope_rad(spec.air_aircraft, "ardupilot"))) / v
    assert s["sorties"]["ends_s"] == pytest.approx(ends, rel=1e-3) and s["sorties"]["count"] > 1
    assert all(x["flight_time_s"] <= 144.0 - ends + 1e-6 for x in s["evaluation"]["sorties"])
    checks = [c for x in s["flight_plan"]["sorties"] for c in x["checks"] if c["name"] == "endurance"]
    assert len(checks) == s["sorties"]["count"] and all(c["ok"] and c["flown_s"] <= 144.0 for c in checks)
    tight = replace(spec, cover=replace(spec.cover, ends_s=0.0))  # split on the paths alone: the check catches it
    failed = [c for x in flight_plan_of(cover(tight)).sorties for c in x.checks if c.name == "endurance" and not c.ok]
    assert failed and all(c.figures["flown_s"] > 144.0 and c.figures["ends_s"] == pytest.approx(ends) for c in failed)
    again = cover_mission(tight)  # split again with the ends its files measured
    assert again.spec.cover.ends_s == pytest.approx(ends, rel=1e-6)
    assert all(c.ok for x in flight_plan_of(again).sorties for c in x.checks if c.name == "endurance")
    from agrifly.flightplan.build import _endurance_check

    rtl = replace(again.spec, flight_plan=replace(again.spec.flight_plan, finish="rtl"))
    assert "landing (the return to launch after it not counted), " in _endurance_check(rtl, again.path, None, None).line


def test_a_rate_is_applied_over_the_lanes_as_laid_not_over_the_nominal_spacing(tmp_path):
    """Eight lanes fitted 25 m apart across a 200 m wide field had been given the flow for the 28.7 m effective
    swath: 11.5 L/ha applied for the 10 asked (a review of 2026-12-25)."""
    np.savez(tmp_path / "flat.npz", heights=np.zeros((101, 101)), cell=10.0, origin=np.array([0.0, 0.0]))
    out = tmp_path / "rate"
    code, stdout, stderr = run_cli("cover", "--dem", str(tmp_path / "flat.npz"), "--home", "450,300,20", "--field",
                                   "300,400;600,400;600,600;300,600", "--angle", "90", "--rate", "10", "--tank", "none",
                                   "--out", str(out), "--no-figure", "--export", "none", "--allow-incomplete")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    spacing, v = s["lanes"]["spacing_m"], s["aircraft"]["airspeed_mps"]
    assert spacing < 28.0  # fitted to the field, closer than the effective swath
    assert s["sprayer"]["flow_lpm"] == pytest.approx(10 * spacing * v * 60 / 1e4)  # L/ha x m x m/s -> L/min
    assert s["evaluation"]["deposition"]["nominal_lpha"] == pytest.approx(10.0)
    assert s["evaluation"]["deposition"]["mean_lpha"] == pytest.approx(10.0, rel=0.03)
