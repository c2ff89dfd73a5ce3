"""Safety margins that match the data: margins, coarse cells, no-fly zones, wires, masts."""

import json

import pytest

from support import blocked_map1_obstacles, obstacle_file, run_cli


def test_the_clearance_limit_is_the_whole_margin(tmp_path):
    out = tmp_path / "run"
    code, stdout, stderr = run_cli("plan", "--map", "map1", "--canopy", "3", "--out", str(out), "--no-figure",
                                   "--export", "none")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["safety"]["margin"]["total_m"] == 8.0 and s["safety"]["margin"]["canopy_m"] == 3.0
    assert s["feasibility"]["min_clearance_limit_m"] == 8.0
    assert s["feasibility"]["min_clearance_m"] >= 8.0


def test_an_end_point_inside_a_no_fly_zone_is_refused(tmp_path):
    p, _ = obstacle_file(tmp_path, [("Polygon", [(-5, -5), (20, -5), (20, 20), (-5, 20), (-5, -5)], {"name": "yard"})])
    code, _, stderr = run_cli("plan", "--map", "map1", "--obstacles", str(p), "--out", str(tmp_path / "never"))
    assert code == 2 and "inside the no-fly zone 'yard'" in stderr and len(stderr.strip().splitlines()) == 1
    assert not (tmp_path / "never").exists()


def test_a_margin_above_the_start_height_is_refused_with_its_parts(tmp_path):
    code, _, stderr = run_cli("plan", "--map", "map1", "--dem-accuracy", "8", "--out", str(tmp_path / "never"))
    assert code == 2
    assert "below the safety margin 13 m (5 m clearance + 8 m DEM accuracy" in stderr


def test_plan_files_show_the_obstacles(tmp_path, blocked_map1):
    _, obstacles = blocked_map1
    out = tmp_path / "run"
    code, stdout, stderr = run_cli("plan", "--map", "map1", "--obstacles", str(obstacles), "--out", str(out),
                                   "--export", "none")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["safety"]["obstacles"]["zones"] == ["village"] and s["safety"]["obstacles"]["wires"] == ["power line"]
    assert {e["kind"] for e in s["feasibility"]["hazards"]} == {"no-fly zone", "wire"}
    html = (out / "mission.html").read_text()
    import re

    names = set(re.findall(r'"name": ?"([a-z -]+)"', html))
    assert {"no-fly zone", "wire"} <= names


def test_cover_takes_obstacles_from_the_command_line(tmp_path):
    p, _ = obstacle_file(tmp_path, [("Point", (137, 70), {"name": "tree", "height_m": 12, "radius_m": 3})])
    out = tmp_path / "run"
    code, stdout, stderr = run_cli("cover", "--map", "map1", "--field", "115,55;160,55;160,85;115,85", "--airspeed",
                                   "10", "--max-bank", "40", "--swath", "10", "--spray-band", "5,15", "--min-clearance",
                                   "3", "--spray-agl", "8", "--obstacles", str(p), "--out", str(out), "--no-figure",
                                   "--export", "none", "--allow-infeasible", "--allow-incomplete")
    assert code == 0, stderr
    s = json.loads((out / "summary.json").read_text())
    tree = next(e for e in s["feasibility"]["hazards"] if e["name"] == "tree")
    assert tree["ok"] == (tree["above_m"] is None or tree["above_m"] >= 3.0)


@pytest.fixture(scope="module")
def blocked_map1(tmp_path_factory):
    return blocked_map1_obstacles(tmp_path_factory.mktemp("obstacles"))


def test_an_obstacle_beyond_a_preset_maps_edge_is_kept_for_the_take_off_and_landing(tmp_path, capsys):
    """A 40 m mast 55 m east of map1's edge, under the default plan's landing glide: it had been ignored as
    "wholly outside the terrain read" and the files passed with the glide through it.  A preset map's ground
    is known beyond its edge, where take-off and landing lines run: the mast is used, the landing keeps it."""
    import json

    from agrifly.cli import main
    from agrifly.terrain.geo import GeoReference

    lat, lon = GeoReference(25.0, 102.7, 1900.0).to_geo(255.0, 218.0)
    mast = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {
        "name": "mast", "height_m": 40, "radius_m": 2}, "geometry": {"type": "Point", "coordinates": [lon, lat]}}]}
    (tmp_path / "mast.geojson").write_text(json.dumps(mast))
    assert main(["plan", "--map", "map1", "--obstacles", str(tmp_path / "mast.geojson"), "--no-figure",
                 "--out", str(tmp_path / "o")]) == 0
    assert "ignored" not in capsys.readouterr().err
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["safety"]["obstacles"]["features"] == {"read": 1, "used": 1, "ignored": []}
    assert s["flight_plan"]["ok"]
