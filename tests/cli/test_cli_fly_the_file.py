"""Fly the file: the mission files agrifly writes, read back as ArduPlane reads them and flown in JSBSim."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from agrifly.cli import main  # noqa: E402
from agrifly.terrain.dem import load_dem  # noqa: E402

ACCURACY = ["--dem-accuracy", "1"]  # a flat DEM: 1 m, not the 16 m its 30 m cells would default to


@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    """Flat ground at 300 m above sea level, 201 x 201 nodes of 1 arc-second (about 5 km x 6 km at 36 N)."""
    root = tmp_path_factory.mktemp("flat")
    dem = root / "flat.npz"
    np.savez(dem, heights=np.full((201, 201), 300.0), cell=1 / 3600, origin=(-84.05, 36.45), crs="geographic")
    terrain = load_dem(dem).terrain
    b = terrain.bounds
    cx, cy = 0.5 * (b.xmin + b.xmax), 0.5 * (b.ymin + b.ymax)
    n = 121
    path = np.column_stack([np.linspace(cx - 600, cx + 600, n), np.full(n, cy), np.full(n, 325.0)])  # 25 m AGL
    csv = root / "path.csv"
    csv.write_text("x,y,z\n" + "\n".join(f"{a:.3f},{b:.3f},{c:.3f}" for a, b, c in path) + "\n")
    out = root / "files"
    assert main(["export", str(csv), "--dem", str(dem), *ACCURACY, "--aircraft", "aerosonde", "--out", str(out)]) == 0
    return dem, csv, out, path


def test_an_exported_mission_is_flown_from_take_off_to_touchdown(flat, tmp_path, capsys):
    dem, _, files, path = flat
    capsys.readouterr()
    out = tmp_path / "sim"
    assert main(["simulate", str(files / "mission.waypoints"), "--dem", str(dem), *ACCURACY, "--out", str(out),
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["flown_ok"], s["reason"]
    assert s["files"] == [str(files / "mission.waypoints")] and s["settings"]["parameters_given"]  # mission.param read
    assert s["outcome"].startswith("landed") and s["touchdown"]["flared"]
    assert [e["what"] for e in s["events"]][:2] == ["take-off complete", "airspeed 25 m/s"]
    # the pump goes on at the first waypoint and off at the last: within a few metres of them
    switches = s["pump_switches"]
    assert [w["on"] for w in switches] == [True, False] and max(w["error_m"] for w in switches) < 5.0
    assert s["cross_track_m"]["p95"] < 2.0 and s["min_clearance_en_route_m"] >= s["margin_m"]
    assert s["spray"]["coverage_ratio"] == pytest.approx(1.0, abs=0.05)
    assert s["spray"]["planned_from"] == "the mission files' track"  # not the plan's path, which it does not have
    header = (out / "flown.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["pump", "item", "phase"]
    phases = {line.split(",")[-1] for line in (out / "flown.csv").read_text().splitlines()[1:]}
    assert {"takeoff", "auto", "land", "flare"} <= phases


def test_the_plan_file_flies_as_the_waypoints_file(flat, tmp_path, capsys):
    dem, _, files, _ = flat
    runs = {}
    for name in ("mission.plan", "mission.waypoints"):
        capsys.readouterr()
        assert main(["simulate", str(files / name), "--dem", str(dem), *ACCURACY, "--out", str(tmp_path / name),
                     "--json", "--no-figure"]) == 0
        runs[name] = json.loads(capsys.readouterr().out)
    a, b = runs["mission.plan"], runs["mission.waypoints"]
    assert a["flight_time_s"] == pytest.approx(b["flight_time_s"], abs=0.05)
    assert a["cross_track_m"]["max"] == pytest.approx(b["cross_track_m"]["max"], abs=0.05)


def test_the_plan_commands_simulate_fly_their_written_files(flat, tmp_path, capsys):
    dem, csv, _, path = flat
    from agrifly.terrain.dem import load_dem as load

    d = load(dem)
    (la0, lo0), (la1, lo1) = d.geo.to_geo(*path[0, :2]), d.geo.to_geo(*path[-1, :2])
    out = tmp_path / "p"
    code = main(["plan", "--aircraft", "aerosonde", "--dem", str(dem), *ACCURACY, "--start-geo", f"{float(la0)},{float(lo0)},25",
                 "--end-geo", f"{float(la1)},{float(lo1)},25", "--simulate", "--json", "--no-figure", "--out", str(out),
                 "--iters", "10", "--pop", "30"])
    s = json.loads(capsys.readouterr().out)
    assert s["simulation"]["files"] == [str(out / "mission.waypoints")]
    assert "spray" in s["simulation"] and code == (0 if s["simulation"]["flown_ok"] and s["feasibility"]["feasible"]
                                                    else 3)


def test_a_cover_missions_flown_spray_is_scored_as_its_plan_is(flat, tmp_path, capsys):
    # the flown and planned spray are both counted at the mission's lane spacing (its counted width), so
    # the planned column agrees with the cover mission's own evaluation, not only with the flown one
    dem, _, _, path = flat
    d = load_dem(dem)
    cx, cy = path[60, :2]
    ring = [(cx - 150, cy - 100), (cx + 150, cy - 100), (cx + 150, cy + 100), (cx - 150, cy + 100), (cx - 150, cy - 100)]
    lat, lon = d.geo.to_geo(np.array([p[0] for p in ring]), np.array([p[1] for p in ring]))
    field = tmp_path / "field.geojson"
    field.write_text(json.dumps({"type": "Polygon", "coordinates": [[[float(b), float(a)] for a, b in zip(lat, lon)]]}))
    hl, ho = d.geo.to_geo(cx - 400, cy - 300)
    code = main(["cover", "--aircraft", "aerosonde", "--dem", str(dem), *ACCURACY, "--field", str(field),
                 "--home-geo", f"{float(hl)},{float(ho)},20", "--spray-agl", "17", "--simulate", "--json",
                 "--tank", "none",  # one flight: the aerosonde's 2.5 L would make some 18 sorties of this 6 ha
                 "--no-figure", "--out", str(tmp_path / "c")])
    s = json.loads(capsys.readouterr().out)
    sim, ev = s["simulation"], s["evaluation"]
    assert code == 0 and sim["flown_ok"], sim["reason"]
    assert sim["spray"]["grid"]["target"] == "field" and sim["spray"]["planned_from"] == "the plan's path"
    assert sim["spray"]["planned"]["coverage_rate"] == pytest.approx(ev["coverage_rate"], abs=0.03)
    assert sim["spray"]["coverage_ratio"] >= 0.97


@pytest.mark.parametrize("argv, fragment", [
    (["--export", "geojson"], "--simulate flies the mission files"),
    (["--autopilot", "px4"], "PX4 missions are not simulated"),
])
def test_simulate_refuses_what_it_cannot_fly_before_planning(tmp_path, capsys, argv, fragment):
    out = tmp_path / "never"
    assert main(["plan", "--aircraft", "aerosonde", "--simulate", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0] and not out.exists()


def test_bad_mission_flights_are_refused_in_one_line(flat, tmp_path, capsys):
    dem, csv, files, _ = flat
    px4 = tmp_path / "px4"
    assert main(["export", str(csv), "--dem", str(dem), *ACCURACY, "--aircraft", "aerosonde", "--autopilot", "px4",
                 "--out", str(px4)]) == 0
    sprayer = json.loads((files / "mission.plan").read_text())
    sprayer["mission"]["items"].insert(3, {"type": "SimpleItem", "command": 216, "frame": 2, "autoContinue": True,
                                           "params": [1, 0, 0, 0, 0, 0, 0], "doJumpId": 99})
    (tmp_path / "sprayer.plan").write_text(json.dumps(sprayer))
    rally = dict(json.loads((files / "mission.plan").read_text()), rallyPoints={"points": [[36.5, -84.0]], "version": 2})
    (tmp_path / "rally.plan").write_text(json.dumps(rally))
    (tmp_path / "bad.waypoints").write_text((files / "mission.waypoints").read_text())
    (tmp_path / "bad.rally").write_text("RALLY 36.5 -84.0 20\n")  # four fields, not seven
    cases = [
        ([str(tmp_path / "rally.plan")], "rally point 1 must be [lat, lon, alt]"),
        ([str(tmp_path / "bad.waypoints")], "line 1 is not RALLY lat lon alt break_alt land_dir flags"),
        ([str(px4 / "mission.plan")], "is for PX4"),
        ([str(tmp_path / "sprayer.plan")], "DO_SPRAYER does nothing on ArduPlane"),
        ([str(files / "mission.waypoints"), "--params", str(tmp_path / "none.param")], "does not exist"),
        ([str(files / "mission.waypoints"), "--airspeed", "20"], "--airspeed applies to a path CSV"),
        ([str(csv), "--params", str(files / "mission.param")], "--params applies to mission files"),
        ([str(csv), str(files / "mission.plan")], "not both"),
        ([str(tmp_path / "missing.plan")], "does not exist"),
    ]
    for args, fragment in cases:
        capsys.readouterr()
        out = tmp_path / "o"
        assert main(["simulate", *args, "--dem", str(dem), *ACCURACY, "--out", str(out)]) == 2, fragment
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and fragment in err[0], (fragment, err)
        assert not out.exists()


def test_a_mission_that_sprays_nothing_is_flown_and_says_so(flat, tmp_path, capsys):
    dem, _, _, path = flat
    high = tmp_path / "high.csv"  # 40 m above the ground: over the 8-30 m spraying band, so the pump stays off
    high.write_text("x,y,z\n" + "\n".join(f"{a:.3f},{b:.3f},{c + 15:.3f}" for a, b, c in path) + "\n")
    files = tmp_path / "files"
    assert main(["export", str(high), "--dem", str(dem), *ACCURACY, "--aircraft", "aerosonde", "--out", str(files)]) == 0
    capsys.readouterr()
    assert main(["simulate", str(files / "mission.waypoints"), "--dem", str(dem), *ACCURACY, "--out",
                 str(tmp_path / "s"), "--no-figure"]) == 0
    out = capsys.readouterr().out
    assert "FLOWN WITHIN TOLERANCE" in out and "the mission plans no spray" in out


def exported_air_rtl(tmp_path, dem, csv, capsys):
    """``agrifly export`` of ``csv`` over ``dem`` for the aerosonde, air-launched, returning to launch:
    ``(files dir, simulation dir, the terrain and aircraft flags, the report)``."""
    files, sim = tmp_path / "files", tmp_path / "sim"
    common = ["--dem", str(dem), "--dem-accuracy", "3", "--aircraft", "aerosonde"]
    assert main(["export", str(csv), *common, "--launch", "air", "--finish", "rtl", "--out", str(files)]) == 0
    return files, sim, common, capsys.readouterr().out


def plain_and_path(tmp_path, name, relief):
    """A geographic DEM of 4 m cells, 4 km east-west by 1.6 km, at 36.7 N: a plain at 300 m plus ``relief(x, y)``
    (local metres from its centre); and a path east along y = 0 from x -700 to 500 m at 340 m."""
    step, lat0 = 4.0, 36.7
    xx, yy = np.meshgrid((np.arange(1001) - 500) * step, (np.arange(401) - 200) * step)
    dem = tmp_path / f"{name}.npz"
    np.savez(dem, heights=300.0 + relief(xx, yy), origin=np.array([-84.3, lat0]), crs="geographic",
             cell=np.array([step / (111_320.0 * np.cos(np.radians(lat0))), step / 110_574.0]))
    csv = tmp_path / "path.csv"
    csv.write_text("x,y,z\n" + "\n".join(f"{v:g},0,340" for v in np.arange(-700.0, 501.0, 10.0)) + "\n")
    return dem, csv


def test_an_end_behind_a_ridge_climbs_on_a_circle_before_it_returns_and_is_flown_so(tmp_path, capsys):
    """A 100 m ridge between the end and home, open only where the path came through: ArduPlane's return
    cannot climb over it on its way, so the file climbs on a circle beside the end first
    (NAV_LOITER_TO_ALT), flies over home at that altitude and returns; JSBSim flies it over the ridge."""
    dem, csv = plain_and_path(tmp_path, "ridge", lambda xx, yy: np.where((xx >= 300) & (xx <= 340) & (np.abs(yy) >= 40),
                                                                          100.0, 0.0))
    files, sim, common, out = exported_air_rtl(tmp_path, dem, csv, capsys)
    # margin 18 m (5 + 3 + the aerosonde's 10 m tracking allowance): 118 m over home's 300 m, rounded to 120
    assert "after a climb on a 140 m circle to the left of the end, 80 m up to 120 m above home" in out
    from pymavlink import mavwp
    loader = mavwp.MAVWPLoader()
    loader.load(str(files / "mission.waypoints"))
    cmds = [loader.wp(k).command for k in range(loader.count())]
    assert cmds[-3:] == [31, 16, 20]  # NAV_LOITER_TO_ALT, NAV_WAYPOINT over home, NAV_RETURN_TO_LAUNCH
    climb = loader.wp(loader.count() - 3)
    # param4 1: the leg home runs from where the circle is left, as checked (MAVLink's xtrack location; AP_Mission
    # reads it as loiter_xtrack), not from the circle's centre 140 m beside that line
    assert (climb.param1, climb.param2, climb.param4, climb.z) == (1.0, -140.0, 1.0, pytest.approx(420.0))
    assert main(["simulate", str(files / "mission.plan"), *common, "--no-figure", "--json", "--out", str(sim)]) == 0
    flight = json.loads(capsys.readouterr().out)
    assert flight["flown_ok"], flight["reason"]
    assert "returned home and circled it once at 120 m above home" in flight["outcome"]


def test_an_end_behind_a_hill_over_the_ceiling_flies_the_path_back_and_is_flown_so(tmp_path, capsys):
    """A 300 m hill between the end and home (the 120 m ceiling forbids crossing it), the path round it on a
    semicircle: the file flies the path back (a turn round, then waypoints down to the margin's height over the
    plain) and returns; JSBSim flies it round the hill."""
    step, lat0 = 4.0, 36.7
    x = (np.arange(501) - 250) * step
    y = (np.arange(351) - 175) * step
    xx, yy = np.meshgrid(x, y)  # the local frame of a geographic DEM: metres from its centre
    heights = 300.0 + np.where(np.hypot(xx, yy) < 200.0, 300.0, 0.0)
    dem = tmp_path / "hill.npz"
    np.savez(dem, heights=heights, cell=np.array([step / (111_320.0 * np.cos(np.radians(lat0))), step / 110_574.0]),
             origin=np.array([-84.3, lat0]), crs="geographic")
    t = np.linspace(0.0, np.pi, 189)
    csv = tmp_path / "path.csv"
    csv.write_text("x,y,z\n" + "\n".join(f"{-600 * np.cos(a):.3f},{600 * np.sin(a):.3f},340" for a in t) + "\n")
    files, sim, common, out = exported_air_rtl(tmp_path, dem, csv, capsys)
    assert "return to launch along the path flown back: a turn round (" in out, out
    from pymavlink import mavwp
    loader = mavwp.MAVWPLoader()
    loader.load(str(files / "mission.waypoints"))
    cmds = [loader.wp(k).command for k in range(loader.count())]
    # the outbound semicircle's 33 waypoints, then the way back's (the turn round, the semicircle again), the return
    assert out.splitlines()[1].startswith("mission files for ardupilot (1 sortie(s), 33 waypoints") and cmds[-1] == 20
    assert cmds.count(16) >= 33 + 30
    last = loader.wp(loader.count() - 2)  # the way back's last waypoint: over the path's start, west of the hill
    cell_lon, cell_lat = step / (111_320.0 * np.cos(np.radians(lat0))), step / 110_574.0  # local (-600, 0): node
    assert (last.command, last.x, last.y) == (16, pytest.approx(lat0 + 175 * cell_lat, abs=2e-5),  # (100, 175)
                                              pytest.approx(-84.3 + 100 * cell_lon, abs=2e-5))
    assert main(["simulate", str(files / "mission.plan"), *common, "--no-figure", "--json", "--out", str(sim)]) == 0
    flight = json.loads(capsys.readouterr().out)
    assert flight["flown_ok"], flight["reason"]
    assert flight["outcome"].startswith("returned home and circled it")


def test_a_home_no_loiter_circle_fits_over_returns_to_a_rally_point_and_is_flown_there(tmp_path, capsys):
    """A pit 200 m deep under the 140 m loiter circle round home: the ceiling over it (120 m above its bottom)
    lies under the margin over home, so no return to launch can circle there, whatever the path. The file
    returns to a rally point (in the .plan's rallyPoints, in mission.rally beside the .waypoints) where its
    circle fits, the nearest the end two radii from it; JSBSim flies there and circles it."""
    dem, csv = plain_and_path(tmp_path, "pit", lambda xx, yy: np.where((np.abs(xx + 700) <= 20) & (np.abs(yy + 140) <= 20),
                                                                      -200.0, 0.0))
    files, sim, common, out = exported_air_rtl(tmp_path, dem, csv, capsys)
    # margin 18 m over the 300 m plain: the rally point's circle at 20 m above home, the least multiple of 5 m
    assert "return to a rally point 280 m from the path's end, at 20 m above home" in out, out
    from pymavlink import mavwp
    rally = mavwp.MAVRallyLoader()
    assert rally.load(str(files / "mission.rally")) == 1 and rally.rally_point(0).alt == 20
    params = (files / "mission.param").read_text()
    assert "RALLY_LIMIT_KM,0" in params and "RALLY_INCL_HOME,0" in params and "RTL_RADIUS,140" in params
    for mission in ("mission.plan", "mission.waypoints"):
        assert main(["simulate", str(files / mission), *common, "--no-figure", "--json", "--out", str(sim)]) == 0
        flight = json.loads(capsys.readouterr().out)
        assert flight["flown_ok"], flight["reason"]
        assert flight["outcome"] == "flew to the rally point and circled it once at 20 m above home"
    # without the rally file beside it the .waypoints' RTL flies home (at the default 100 m: no RTL_ALTITUDE is
    # written), over the pit, higher above its bottom than the ceiling
    (files / "mission.rally").unlink()
    assert main(["simulate", str(files / "mission.waypoints"), *common, "--no-figure", "--json", "--out", str(sim)]) == 3
    flight = json.loads(capsys.readouterr().out)
    assert not flight["flown_ok"] and "returned home" in flight["outcome"], flight["reason"]
    assert "above the ground" in flight["reason"], flight["reason"]
