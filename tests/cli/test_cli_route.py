"""A mission only the route search solves, as a user runs it: the aerosonde down 377 m of the
Jacksboro fault DEM over 2.1 km (dive 4.5 deg: 4.8 km at least, under a 120 m ceiling)."""

import json

import numpy as np
import pytest


@pytest.fixture(scope="module")
def jacksboro(tmp_path_factory):
    """The USGS 3-arc-second Jacksboro fault DEM that matplotlib ships, as agrifly reads it (row 0 south)."""
    import matplotlib.cbook as cbook

    d = cbook.get_sample_data("jacksboro_fault_dem.npz")
    path = tmp_path_factory.mktemp("dem") / "jacksboro.npz"
    np.savez(path, heights=np.asarray(d["elevation"], dtype=float)[::-1], cell=np.array([float(d["dx"]), float(d["dy"])]),
             origin=np.array([float(d["xmin"]), float(d["ymax"])]), crs="geographic")
    return path


def test_a_descent_no_offset_route_makes_is_flown_along_a_searched_route(jacksboro, tmp_path, capsys):
    from agrifly.cli import main
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec
    from agrifly.flight.feasibility import check_path
    from agrifly.io.pathcsv import read_path_csv

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.479477,-84.267243,60",
            "--end-geo", "36.472080,-84.289399,60", "--aircraft", "aerosonde", "--export", "none", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "flown along a searched route: " in out and "FEASIBLE" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["route"]["found"] and s["feasibility"]["feasible"]
    assert "along the searched route" in s["encoding"]["layout"]
    least = 377.0 / np.tan(np.radians(4.5))  # the height difference at the dive limit
    assert s["route"]["length_m"] > least and s["feasibility"]["length_m"] > least
    # the path as written, read back and checked against the mission's own margin and hazards
    spec = plan_spec(build_parser().parse_args(argv))
    report = check_path(read_path_csv(tmp_path / "path.csv"), spec.site.terrain, spec.flight_aircraft,
                        spec.safety.hazards)
    assert report.feasible, report.problems()


def test_view_reads_the_dem_as_far_as_the_mission_files_reach(jacksboro, tmp_path):
    """A DEM plan's take-off is launched outside the part of the DEM its search read (``terrain_bounds_m``),
    where its files' checks read further; view read the DEM over the search's part only, and refused the
    terrain-frame take-off's altitude as "outside the terrain read".  It reads as far as the files reach."""
    from agrifly.cli import main
    from agrifly.io.missionfiles import mission_points
    from agrifly.terrain.geo import geo_from_summary

    out = tmp_path / "run"
    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.479477,-84.267243,60", "--end-geo",
            "36.472080,-84.289399,60", "--aircraft", "aerosonde", "--altitude-frame", "terrain", "--export",
            "plan,waypoints", "--no-figure", "--allow-infeasible", "--out", str(out)]
    assert main(argv) == 0
    s = json.loads((out / "summary.json").read_text())
    xmin, ymin, xmax, ymax = s["terrain_bounds_m"]
    pts = np.array(mission_points(out / "mission.plan", geo_from_summary(s["geo"])))
    assert not ((pts[:, 0] >= xmin) & (pts[:, 0] <= xmax) & (pts[:, 1] >= ymin) & (pts[:, 1] <= ymax)).all()
    assert main(["view", str(out), "--no-open"]) == 0


def test_a_long_detour_is_planned_along_a_route_too_and_the_shorter_path_kept(jacksboro, tmp_path):
    from agrifly.cli import main

    # with a 10 m DEM accuracy (the default for these cells is 16 m, with which the offset search's path is the
    # route's, and neither detours), and without routes or circles, the offset search flies far round the ridge
    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.583744,-84.341914,60",
            "--end-geo", "36.606572,-84.339096,60", "--aircraft", "aerosonde", "--dem-accuracy", "10", "--export", "none",
            "--no-figure"]
    assert main([*argv, "--helices", "never", "--out", str(tmp_path / "never")]) == 0
    offsets = json.loads((tmp_path / "never" / "summary.json").read_text())
    assert main([*argv, "--out", str(tmp_path / "auto")]) == 0
    auto = json.loads((tmp_path / "auto" / "summary.json").read_text())
    assert offsets["feasibility"]["feasible"] and auto["feasibility"]["feasible"] and auto["route"]["found"]
    assert auto["feasibility"]["length_m"] < offsets["feasibility"]["length_m"] - 1000.0
    assert "route" not in offsets and auto["evaluations"] > offsets["evaluations"]  # both searches count


def test_a_cub_route_whose_first_track_leaves_no_room_at_the_end_is_searched_again_and_flown(jacksboro, tmp_path):
    """J-3 Cub down 341 m over 2.8 km: the first route's derived profile found no room in its last 84 m
    (its line into the end was certified along the margin itself); the second search, with the
    corridor's slack on that line, gives a flyable plan (before 2026-12-24 this mission was refused)."""
    from agrifly.cli import main

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.538142,-84.379432,60",
            "--end-geo", "36.537443,-84.347918,60", "--aircraft", "j3cub", "--export", "none", "--no-figure",
            "--out", str(tmp_path)]
    assert main(argv) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["feasibility"]["feasible"] and s["route"]["found"]
    assert s["route"]["length_m"] > 341.0 / np.tan(np.radians(4.5 - 0.75))  # the descent at the route's gradient


def test_an_air_launched_cub_mission_reads_the_dem_as_far_as_its_route_search_reaches(jacksboro, tmp_path):
    """With no take-off or landing line to read for, the read round the ends is the route search's goal
    reach, 8 curve radii of 1.5 R_min (2.4 km for the Cub), not the default 1 km, in which the Cub's
    routes on steep missions found no track (this one: 180 m over 2.6 km, flown along a route)."""
    from agrifly.cli import main
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec
    from agrifly.flight.presets import get_aircraft
    from agrifly.planning.route import route_room_m

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.623101,-84.226597,60",
            "--end-geo", "36.617831,-84.198617,60", "--aircraft", "j3cub", "--launch", "air", "--finish", "rtl",
            "--export", "none", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["feasibility"]["feasible"] and s["route"]["found"]
    spec = plan_spec(build_parser().parse_args(argv))
    b, room = spec.site.terrain.bounds, route_room_m(get_aircraft("j3cub").aircraft)
    ends = np.array([spec.start[:2], spec.end[:2]])
    assert room == pytest.approx(2361.7, abs=0.1)
    assert b.xmin <= ends[:, 0].min() - room + 100 and b.xmax >= ends[:, 0].max() + room - 100  # a 92 m grid
    assert b.ymin <= ends[:, 1].min() - room + 100 and b.ymax >= ends[:, 1].max() + room - 100


def test_a_return_to_launch_that_cannot_leave_the_end_on_the_plans_heading_is_planned_to_arrive_on_another(
        jacksboro, tmp_path, capsys):
    """The J-3 Cub 74 m up over 1.9 km, air-launched, returning to launch: no return passes from the heading
    the path the plan first finds arrives on; planned again to arrive on a heading a way home leaves the end
    on, the files pass, the path flown back from there. (The mission of this test until 2026-12-24, 52 m up the fault over 2.6 km, is refused
    since: the Cub's 250 m loiter circle at its home needs 45 m above home for the margin, and the ceiling
    over the lowest ground under that circle leaves 19 m, whatever the path.)"""
    from pymavlink import mavutil, mavwp

    from agrifly.cli import main

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.651407,-84.190709,60",
            "--end-geo", "36.667464,-84.198246,60", "--aircraft", "j3cub", "--launch", "air", "--finish", "rtl",
            "--export", "plan,waypoints", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    s = json.loads((tmp_path / "summary.json").read_text())
    w = s["way_home"]
    assert w["found"] and w["planned_again"] >= 1 and w["end_heading_deg"] in w["with_way_home_deg"]
    assert w["end_heading_deg"] != w["arrived_deg"] and s["route"]["end_heading_deg"] == w["end_heading_deg"]
    assert (f"way home: no return to launch passed from the {w['arrived_deg']:.0f} deg the first plan arrived on; "
            f"planned again to arrive on {w['end_heading_deg']:.0f} deg") in out
    assert s["feasibility"]["feasible"] and s["flight_plan"]["ok"], s["flight_plan"]["problems"]
    # the path as written arrives on that heading (compass), on an arc or a straight: its last chord off the
    # tangent by at most half the angle it subtends at the curve radius (1.5 R_min); the way home leaves on the chord's
    path = np.loadtxt(tmp_path / "path.csv", delimiter=",", skiprows=1)
    d = path[-1, :2] - path[-2, :2]
    off = np.degrees(np.arcsin(np.hypot(*d) / (2.0 * s["route"]["curve_radius_m"])))
    assert np.degrees(np.arctan2(d[0], d[1])) % 360.0 == pytest.approx(w["end_heading_deg"], abs=off + 0.1)
    # the mission file, read back by pymavlink: the way home's waypoints, then the return to launch
    wp = mavwp.MAVWPLoader()
    wp.load(str(tmp_path / "mission.waypoints"))
    cmds = [wp.wp(i).command for i in range(wp.count())]
    assert cmds[-1] == mavutil.mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH
    (ret,) = [c for c in s["flight_plan"]["sorties"][0]["checks"] if c["name"] == "return"]
    assert ret["ok"] and ret["line"].startswith("return to launch along the path flown back: ")  # from the new heading


def test_a_way_home_between_the_lattices_headings_is_found_on_the_finer_ones(jacksboro, tmp_path, capsys):
    """Aerosonde 207 m up over 2.1 km (mission 6 of benchmarks/ompl_peer.py), air-launched, returning to
    launch: no loiter circle fits at its mountainside home, and the valley round the end passes an aircraft
    through it both ways on about 90-108 and 270-288 deg only (a way to the rally place leaving, a route
    arriving), between the route search's headings turned to the first arrival (244 deg: 266.6, 289.1).  On
    the finer headings tried after those, planned again to arrive on one 5 deg step off them; the files pass."""
    from agrifly.cli import main
    from agrifly.planning.lattice import HEADINGS

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.474018,-84.307464,60",
            "--end-geo", "36.490707,-84.319167,60", "--aircraft", "aerosonde", "--launch", "air", "--finish", "rtl",
            "--export", "plan", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    w = s["way_home"]
    assert w["found"] and w["end_heading_deg"] in w["with_way_home_deg"] and w["headings_tried"] > HEADINGS - 1
    lattice = 360.0 / HEADINGS
    off = (w["end_heading_deg"] - w["arrived_deg"]) % lattice
    assert min(off, lattice - off) > 2.5  # not one of the lattice's headings turned to the arrival
    assert 262.0 <= w["end_heading_deg"] <= 290.0 and s["route"]["end_heading_deg"] == w["end_heading_deg"]
    assert s["feasibility"]["feasible"] and s["flight_plan"]["ok"], s["flight_plan"]["problems"]
    (ret,) = [c for c in s["flight_plan"]["sorties"][0]["checks"] if c["name"] == "return"]
    assert ret["ok"] and "rally point" in ret["line"]


def test_the_cross_track_allowance_is_the_aircrafts_or_the_one_given(jacksboro, capsys):
    """On the coarse Jacksboro cells the margin is kept over the cells within the allowance of the track:
    the aerosonde's measured 14 m, the one --cross-track-allowance gives, none without a preset."""
    from agrifly.cli import main
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.583744,-84.341914,60",
            "--end-geo", "36.606572,-84.339096,60", "--no-figure"]
    reach = lambda *extra: plan_spec(build_parser().parse_args([*argv, *extra])).safety.hazards.high_ground.reach_m  # noqa: E731
    assert reach("--aircraft", "aerosonde") == 14.0
    assert reach("--aircraft", "aerosonde", "--cross-track-allowance", "3") == 3.0
    assert reach() == pytest.approx(1e-3)  # the edge reach only: an aircraft without a flight model
    assert main([*argv, "--aircraft", "aerosonde", "--cross-track-allowance", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["agrifly: error: cross_track_m must be >= 0, got -1"]


def test_the_landing_strips_fall_is_the_aircrafts_at_its_own_cruise_only():
    """The aerosonde's 3 % was measured at its 25 m/s cruise (docs/landing-float.md): at another airspeed no
    fall is allowed (not measured there; the flare's-sink rule is not a bound); an aircraft that never carried
    a measured fall keeps that rule."""
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import aircraft
    from agrifly.flightplan.ends import strip_fall_limit

    got = lambda *extra: aircraft(build_parser().parse_args(["plan", "--aircraft", "aerosonde", *extra]))  # noqa: E731
    assert strip_fall_limit(got()) == 0.03 and strip_fall_limit(got("--airspeed", "25")) == 0.03
    assert got("--airspeed", "30").strip_fall_pct == 0.0 and strip_fall_limit(got("--airspeed", "30")) == 0.0
    bare = aircraft(build_parser().parse_args(["plan", "--airspeed", "20"]))
    assert bare.strip_fall_pct is None and strip_fall_limit(bare) == pytest.approx(0.25 / 18.0)


def test_a_plan_walled_in_by_the_default_read_is_searched_again_over_a_wider_one(tmp_path, capsys):
    """A 600 m cliff across the direct line that ends 1.6 km to each side: beyond the aerosonde's 1.3 km read
    (its route search's reach), inside the 1.95 km one.  ``--margin`` fixes the read: then no wider one."""
    from agrifly.cli import main
    from agrifly.planning.route import WIDER_READ_FACTOR, route_room_m
    from agrifly.flight.presets import get_aircraft

    room = route_room_m(get_aircraft("aerosonde").aircraft)
    assert 1300.0 < room < 1600.0 < WIDER_READ_FACTOR * room
    x, y = np.arange(-2500.0, 3500.1, 30.0), np.arange(-2500.0, 2500.1, 30.0)
    X, Y = np.meshgrid(x, y)
    dem = tmp_path / "cliff.npz"
    np.savez(dem, heights=100.0 + np.where((np.abs(X - 500.0) <= 30.0) & (np.abs(Y) < 1600.0), 600.0, 0.0),
             cell=30.0, origin=(-2500.0, -2500.0))
    argv = ["plan", "--dem", str(dem), "--aircraft", "aerosonde", "--start", "0,0,140", "--end", "1000,0,140",
            "--max-agl", "60", "--dem-accuracy", "1", "--restarts", "0", "--iters", "10", "--pop", "20",
            "--export", "none", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path / "wide")]) == 0
    assert "so the DEM was read 1.5 times as far round the ends and searched again" in capsys.readouterr().out
    s = json.loads((tmp_path / "wide" / "summary.json").read_text())
    assert s["feasibility"]["feasible"] and s["wider_read"]["flyable"] and s["route"]["found"]
    assert s["terrain_bounds_m"] == s["wider_read"]["bounds_m"] and s["terrain_bounds_m"][1] < -1600.0
    assert main([*argv, "--margin", f"{room:.0f}", "--out", str(tmp_path / "given")]) == 3
    err = capsys.readouterr().err
    assert "no track of the search's lattice reaches the end" in err and "nor over a read" not in err
    assert "wider_read" not in json.loads((tmp_path / "given" / "summary.json").read_text())


def test_obstacles_are_placed_on_the_widest_read_a_search_or_a_check_makes(jacksboro, tmp_path):
    """A no-fly zone beyond the J-3 Cub's search read but inside the wider read its plan may search again
    is kept, not ignored as off the terrain."""
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.600000,-84.330000,60",
            "--end-geo", "36.620000,-84.345000,60", "--aircraft", "j3cub", "--launch", "air", "--finish", "rtl",
            "--export", "none"]
    bare = plan_spec(build_parser().parse_args(argv))
    assert bare.check_site is None  # no take-off or landing line: the wider read is the widest
    b, w = bare.site.bounds, bare.wider_site.bounds
    x, y = (b.xmin + w.xmin) / 2.0, (b.ymin + b.ymax) / 2.0  # between the two reads' west edges
    ring = [bare.site.geo.to_geo(x + dx, y + dy) for dx, dy in ((-50, -50), (50, -50), (50, 50), (-50, 50), (-50, -50))]
    zone = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "barn"}, "geometry": {
        "type": "Polygon", "coordinates": [[[float(lon), float(lat)] for lat, lon in ring]]}}]}
    (tmp_path / "zone.geojson").write_text(json.dumps(zone))
    spec = plan_spec(build_parser().parse_args([*argv, "--obstacles", str(tmp_path / "zone.geojson")]))
    assert len(spec.safety.hazards.zones) == 1 and not spec.safety.hazards.ignored
    assert len(spec.widened().safety.hazards.zones) == 1


def test_files_whose_take_off_and_landing_the_terrain_refuses_name_the_options_that_leave_them_out(
        jacksboro, tmp_path, capsys):
    """A steep Jacksboro mission (benchmarks/ompl_peer.py's mission 2): the aerosonde's plan is flyable, but its
    take-off comes back within the margin and its landing strip rises 27.6 m on the heading planned, and the plans
    made again to arrive or leave where they pass (the landing on 180 deg alone) fail too: exit 3, and the refusal
    names --launch air and --finish rtl; with both, the files pass."""
    from agrifly.cli import main

    argv = ["plan", "--dem", str(jacksboro), "--start-geo", "36.651407,-84.190709,60", "--end-geo",
            "36.667464,-84.198246,60", "--aircraft", "aerosonde", "--export", "plan", "--no-figure"]
    assert main([*argv, "--out", str(tmp_path / "land")]) == 3
    err = capsys.readouterr().err
    assert "the mission files fail their checks: take-off: the take-off at 5.0 deg comes back within" in err
    assert "landing: the landing at 4.0 deg" in err
    assert "where the terrain allows no take-off or landing there, --launch air or --finish rtl leaves it out" in err
    assert main([*argv, "--launch", "air", "--finish", "rtl", "--out", str(tmp_path / "rtl")]) == 0
