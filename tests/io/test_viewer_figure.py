"""mission.html's figure, read back from the page a run wrote: the frame it opens on, the
waypoints' button, the colour bars' titles and the top view (its trace types and axes).

The browser side (the page drawn with and without WebGL) is test_viewer_browser.py's.
"""

import base64
import json
import re

import numpy as np
import pytest

from agrifly.cli import main
from support import geo_npz

THREE_D = {"surface", "scatter3d", "cone", "mesh3d"}


def _array(v):
    """A trace's array as plotly wrote it: a list, or a typed array in base64 (``bdata``)."""
    if isinstance(v, dict) and "bdata" in v:
        a = np.frombuffer(base64.b64decode(v["bdata"]), dtype=np.dtype(v["dtype"]))
        return a.reshape([int(s) for s in str(v.get("shape", len(a))).split(",")])
    return np.array(v, dtype=float)


def page_figure(page) -> dict:
    """``{"data", "layout"}`` of the ``Plotly.newPlot`` call in a mission.html."""
    text = page.read_text()
    start = re.search(r'Plotly\.newPlot\(\s*"mission",\s*', text).end()
    decoder = json.JSONDecoder()
    data, end = decoder.raw_decode(text, start)
    layout, _ = decoder.raw_decode(text, text.index("{", end))
    return {"data": data, "layout": layout}


def path_columns(run) -> dict:
    table = np.genfromtxt(run / "path.csv", delimiter=",", names=True, dtype=None, encoding=None)
    return {k: np.asarray(table[k]) for k in table.dtype.names}


@pytest.fixture(scope="module")
def dem_cover(tmp_path_factory):
    """A 220 m x 120 m field on a geographic DEM read 2.3 km wide (--margin's default 1000 m)."""
    base = tmp_path_factory.mktemp("dem-cover")
    out = base / "run"
    assert main(["cover", "--dem", str(geo_npz(base)), "--field", "-100,-60;120,-60;120,60;-100,60", "--home",
                 "-150,-100,330", "--dem-accuracy", "1", "--export", "none", "--out", str(out),
                 "--allow-infeasible"]) in (0, 3)
    return out


@pytest.fixture(scope="module")
def local_cover(tmp_path_factory):
    """A field on a DEM with no georeference (local metres only)."""
    base = tmp_path_factory.mktemp("local-cover")
    y, x = np.mgrid[0:301, 0:301] * 2.0
    dem = base / "local.npz"
    np.savez(dem, heights=20 + 15 * np.tanh((y - 300) / 80) + 3 * np.sin(x / 60), cell=2.0, origin=np.array([0.0, 0.0]))
    out = base / "run"
    assert main(["cover", "--dem", str(dem), "--field", "250,250;360,250;360,330;250,330", "--home", "150,150,25",
                 "--export", "none", "--out", str(out), "--allow-infeasible"]) in (0, 3)
    return out


@pytest.fixture(scope="module")
def map_plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "run"
    assert main(["plan", "--map", "map1", "--pop", "10", "--iters", "3", "--export", "none", "--allow-infeasible",
                 "--out", str(out)]) == 0
    return out


def _mission_extent(run):
    """Lower and upper corners of the path and the field (m), and the larger side."""
    cols = path_columns(run)
    pts = [np.column_stack([cols["x"], cols["y"]])]
    summary = json.loads((run / "summary.json").read_text())
    pts += [np.asarray(r, float)[:, :2] for r in summary.get("field", {}).get("rings_m", [])]
    pts = np.concatenate(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return lo, hi, float(np.max(hi - lo))


def test_a_field_mission_on_a_large_dem_opens_framed_on_the_field(dem_cover):
    fig = page_figure(dem_cover / "mission.html")
    lo, hi, side = _mission_extent(dem_cover)
    summary = json.loads((dem_cover / "summary.json").read_text())
    t = summary["terrain_bounds_m"]  # xmin, ymin, xmax, ymax
    assert min(t[2] - t[0], t[3] - t[1]) > 5 * side  # the terrain read is far wider than the mission
    scene = fig["layout"]["scene"]
    for k, axis in enumerate(("xaxis", "yaxis")):
        a, b = scene[axis]["range"]
        assert a < lo[k] and b > hi[k]  # all of the mission in view
        assert lo[k] - a <= 0.2 * side and b - hi[k] <= 0.2 * side  # with a modest margin
    surface = next(tr for tr in fig["data"] if tr["name"] == "terrain")
    sx, sy = _array(surface["x"]), _array(surface["y"])
    assert scene["xaxis"]["range"][0] - 1 <= sx.min() and sx.max() <= scene["xaxis"]["range"][1] + 1
    assert scene["yaxis"]["range"][0] - 1 <= sy.min() and sy.max() <= scene["yaxis"]["range"][1] + 1
    # the top view, in degrees, frames the same: its margins in metres are as modest
    cols = path_columns(dem_cover)
    per_lon = np.polyfit(cols["lon"], cols["x"], 1)[0]  # metres per degree
    per_lat = np.polyfit(cols["lat"], cols["y"], 1)[0]
    for axis, deg, per in (("xaxis", cols["lon"], per_lon), ("yaxis", cols["lat"], per_lat)):
        a, b = fig["layout"][axis]["range"]
        assert a < deg.min() and b > deg.max()
        assert (deg.min() - a) * per <= 0.2 * side and (b - deg.max()) * per <= 0.2 * side


def test_the_frame_of_a_regenerated_page_is_the_same(dem_cover, tmp_path):
    import shutil

    run = tmp_path / "run"
    shutil.copytree(dem_cover, run)
    written = page_figure(run / "mission.html")["layout"]
    assert main(["view", str(run), "--no-open"]) == 0
    again = page_figure(run / "mission.html")["layout"]
    for key in ("xaxis", "yaxis"):
        assert np.allclose(again["scene"][key]["range"], written["scene"][key]["range"], atol=0.5)
        assert np.allclose(again[key]["range"], written[key]["range"], atol=1e-5)


@pytest.mark.parametrize("run", ["dem_cover", "map_plan"])
def test_waypoints_are_hidden_until_their_button_shows_them(run, request):
    fig = page_figure(request.getfixturevalue(run) / "mission.html")
    data = fig["data"]
    wp = [i for i, t in enumerate(data) if t["name"] == "waypoints"]
    assert [data[i]["type"] for i in wp] == ["scatter3d", "scatter"]  # in both views
    assert all(data[i]["visible"] == "legendonly" for i in wp)  # off, its legend entry kept
    assert len({data[i]["legendgroup"] for i in wp}) == 1  # one legend click for both views
    menu = next(m for m in fig["layout"]["updatemenus"] if any(b["args"][1] == wp for b in m["buttons"]))
    on, off = menu["buttons"]
    assert on["method"] == "restyle" and on["args"] == [{"visible": True}, wp]
    assert off["args"] == [{"visible": "legendonly"}, wp]
    assert menu["active"] == 1  # the "off" button shown pressed, as the waypoints are
    # the coverage layer keeps its buttons, for both views
    cov = [i for i, t in enumerate(data) if t["name"] == "coverage layer"]
    assert len(cov) == 2 and any(b["args"] == [{"visible": True}, cov] for m in fig["layout"]["updatemenus"]
                                 for b in m["buttons"])


def _colour_axes(trace) -> set:
    return {d["coloraxis"] for d in (trace, trace.get("line", {}), trace.get("marker", {})) if "coloraxis" in d}


@pytest.mark.parametrize("run, elevation", [("dem_cover", "ground elevation (m AMSL)"),
                                            ("local_cover", "ground elevation (m)"),
                                            ("map_plan", "ground elevation (m AMSL)")])
def test_every_colour_bar_says_what_it_encodes(run, elevation, request):
    fig = page_figure(request.getfixturevalue(run) / "mission.html")
    used = set().union(*(_colour_axes(t) for t in fig["data"]))
    titles = {ax: fig["layout"][ax]["colorbar"]["title"]["text"] for ax in used}
    assert titles == {"coloraxis": elevation, "coloraxis2": "path height above ground (m)",
                      "coloraxis3": "spray count (passes)"}
    for t in fig["data"]:  # no trace draws an untitled colour bar of its own
        if not _colour_axes(t) and ("colorscale" in t or "colorscale" in t.get("line", {})):
            assert t.get("showscale") is False, t["name"]
    by_axis = {ax: {t["name"] for t in fig["data"] if ax in _colour_axes(t)} for ax in used}
    assert {"terrain", "ground (top view)"} <= by_axis["coloraxis"]  # one elevation scale for both views
    assert by_axis["coloraxis2"] == {"path (colour: m AGL)"}
    assert by_axis["coloraxis3"] == {"coverage layer"}


@pytest.mark.parametrize("run", ["dem_cover", "local_cover", "map_plan"])
def test_the_top_view_is_drawn_without_webgl(run, request):
    fig = page_figure(request.getfixturevalue(run) / "mission.html")
    top = [t for t in fig["data"] if t["type"] not in THREE_D]
    assert {t["type"] for t in top} <= {"heatmap", "scatter"}  # SVG and a 2D canvas, never scattergl
    assert not [t["type"] for t in fig["data"] if "gl" in t["type"]]
    assert all(t.get("xaxis", "x") == "x" and t.get("yaxis", "y") == "y" for t in top)
    names = {t["name"] for t in top}
    assert {"ground (top view)", "hillshade", "coverage layer", "path (colour: m AGL)", "waypoints"} <= names
    if run != "map_plan":
        assert {"field outline", "lanes (on the ground)", "sprayer on", "turn", "transit"} <= names
    shade = _array(next(t for t in top if t["name"] == "hillshade")["z"])
    assert np.nanmin(shade) >= 0 and np.nanmax(shade) <= 1 and np.nanstd(shade) > 0
    # the layout puts the two views side by side
    scene_x, top_x = fig["layout"]["scene"]["domain"]["x"], fig["layout"]["xaxis"]["domain"]
    assert scene_x[1] < top_x[0]


def test_the_top_view_is_in_degrees_with_a_georeference(dem_cover):
    fig = page_figure(dem_cover / "mission.html")
    cols = path_columns(dem_cover)
    path = next(t for t in fig["data"] if t["type"] == "scatter" and t["name"] == "path (colour: m AGL)")
    assert np.allclose(_array(path["x"]), cols["lon"], atol=2e-7)
    assert np.allclose(_array(path["y"]), cols["lat"], atol=2e-7)
    layout = fig["layout"]
    assert "longitude" in layout["xaxis"]["title"]["text"] and "latitude" in layout["yaxis"]["title"]["text"]
    # a metre north as long on the screen as a metre east
    per_lon = np.polyfit(cols["lon"], cols["x"], 1)[0]
    per_lat = np.polyfit(cols["lat"], cols["y"], 1)[0]
    assert layout["yaxis"]["scaleanchor"] == "x"
    assert layout["yaxis"]["scaleratio"] == pytest.approx(per_lat / per_lon, rel=1e-3)


def test_the_top_view_is_in_local_metres_without_one(local_cover):
    fig = page_figure(local_cover / "mission.html")
    cols = path_columns(local_cover)
    path = next(t for t in fig["data"] if t["type"] == "scatter" and t["name"] == "path (colour: m AGL)")
    assert np.allclose(_array(path["x"]), cols["x"], atol=0.01)
    layout = fig["layout"]
    for axis in ("xaxis", "yaxis"):
        assert "m, local frame" in layout[axis]["title"]["text"]
    assert layout["yaxis"]["scaleratio"] == 1.0
    lo, hi, side = _mission_extent(local_cover)
    a, b = layout["xaxis"]["range"]
    assert a < lo[0] and b > hi[0] and (lo[0] - a) <= 0.2 * side


def test_mission_frame_widens_the_mission_but_not_past_the_terrain():
    from agrifly import GridTerrain
    from agrifly.io.viewer import FRAME_MARGIN, mission_frame

    terrain = GridTerrain(np.zeros((201, 201)), cell=10.0, name="flat")  # 2 km x 2 km
    path = np.array([[900.0, 950.0, 20.0], [1100.0, 1000.0, 20.0]])
    ring = np.array([[950.0, 900.0], [1000.0, 900.0], [1000.0, 1050.0]])
    view, ground = mission_frame(terrain, path, [ring])
    m = FRAME_MARGIN * 200.0
    assert (view.xmin, view.xmax, view.ymin, view.ymax) == pytest.approx((900 - m, 1100 + m, 900 - m, 1050 + m))
    assert ground == view
    # at the terrain's edge the frame stops there, unless the path goes beyond it
    edge = np.array([[0.0, 0.0, 20.0], [200.0, 100.0, 20.0], [-30.0, 50.0, 20.0]])
    view, ground = mission_frame(terrain, edge)
    assert view.xmin == -30.0 and view.ymin == 0.0 and ground.xmin == 0.0 and ground.ymin == 0.0
    assert view.xmax == pytest.approx(200 + FRAME_MARGIN * 230) and view.ymax == pytest.approx(100 + FRAME_MARGIN * 230)


def test_hillshade_lights_slopes_facing_the_northwest():
    from agrifly.io.viewer import hillshade

    x = np.arange(20.0)
    flat = hillshade(np.zeros((10, 20)), 1.0, 1.0)
    assert np.allclose(flat, np.sin(np.radians(45.0)))
    facing_west = hillshade(np.tile(0.3 * x, (10, 1)), 1.0, 1.0)  # rising to the east
    facing_east = hillshade(np.tile(-0.3 * x, (10, 1)), 1.0, 1.0)
    assert facing_west.mean() > flat.mean() > facing_east.mean()
    assert np.isnan(hillshade(np.full((3, 3), np.nan), 1.0, 1.0)).all()


def test_the_mission_files_own_legs_are_drawn_from_home_round_each_circle_and_home():
    """A hand-made sortie: home, a take-off to (0, 100, 30), a waypoint, a 60 m circle to the left climbing
    to 80 m, the return to launch at RTL_ALTITUDE 50 m round its 70 m circle."""
    from agrifly.flightplan import items as it
    from agrifly.flightplan.items import Item
    from agrifly.io.missionlines import mission_file_lines

    items = [Item(it.NAV_TAKEOFF, (0.0, 0.0, 0.0, 0.0), (0.0, 100.0, 30.0), "take-off"),
             Item(it.DO_CHANGE_SPEED, (0.0, 15.0, -1.0, 0.0), None, "airspeed"),
             Item(it.NAV_WAYPOINT, (0.0, 2.0, 0.0, 0.0), (0.0, 400.0, 30.0), "waypoint"),
             Item(it.NAV_LOITER_TO_ALT, (1.0, -60.0, 0.0, 0.0), (-60.0, 400.0, 80.0), "climb on a circle"),
             Item(it.NAV_RETURN_TO_LAUNCH, (0.0, 0.0, 0.0, 0.0), None, "return to launch")]
    ((pts, what),) = mission_file_lines([((0.0, 0.0, 5.0), items, (50.0, 70.0))])
    assert what[:3] == ["home", "take-off", "waypoint"] and pts[:3].tolist() == [[0, 0, 5], [0, 100, 30], [0, 400, 30]]
    circle = pts[np.array(what) == "climb on a circle"]
    assert np.allclose(np.hypot(circle[:, 0] + 60.0, circle[:, 1] - 400.0), 60.0)  # round its centre at its radius
    assert circle[0, :2] == pytest.approx([0.0, 400.0]) and circle[1, 1] > 400.0  # from the waypoint, counter-clockwise
    assert circle[0, 2] == pytest.approx(30.0) and circle[-1, 2] == pytest.approx(80.0)  # climbing to 80 m
    k = what.index("return to launch")
    assert pts[k].tolist() == [0.0, 0.0, 55.0]  # over home at RTL_ALTITUDE above it
    loiter = pts[np.array(what) == "return to launch: loiter circle"]
    assert np.allclose(np.hypot(loiter[:, 0], loiter[:, 1]), 70.0) and np.allclose(loiter[:, 2], 55.0)


def test_mission_html_draws_what_the_files_fly_and_view_reads_it_back_from_them(tmp_path):
    out = tmp_path / "run"
    assert main(["plan", "--map", "map1", "--pop", "10", "--iters", "3", "--export", "plan,waypoints",
                 "--allow-infeasible", "--out", str(out)]) in (0, 3)
    name = "mission file (take-off, return)"
    (written,) = [t for t in page_figure(out / "mission.html")["data"] if t["name"] == name and t["type"] == "scatter3d"]
    summary = json.loads((out / "summary.json").read_text())
    (sortie,) = summary["flight_plan"]["sorties"]
    take_off, landing = sortie["take_off"]["ground"], sortie["landing"]["ground"]
    x, y, z = (_array(written[k]) for k in "xyz")
    assert [x[0], y[0], z[0]] == pytest.approx([take_off["x"], take_off["y"], take_off["z"]], abs=0.01)  # from home
    assert [x[-1], y[-1], z[-1]] == pytest.approx([landing["x"], landing["y"], landing["z"]], abs=0.01)  # to touchdown
    (out / "mission.html").unlink()
    assert main(["view", str(out), "--no-open"]) == 0
    (again,) = [t for t in page_figure(out / "mission.html")["data"] if t["name"] == name and t["type"] == "scatter3d"]
    for k in "xyz":  # read back from mission.waypoints: positions to the file's 1e-7 deg, altitudes to its cm
        assert np.allclose(_array(again[k]), _array(written[k]), atol=0.05)


def test_view_refuses_a_run_whose_mission_file_it_cannot_read(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["plan", "--map", "map2", "--pop", "10", "--iters", "3", "--no-figure", "--export", "waypoints",
                 "--allow-infeasible", "--out", str(out)]) in (0, 3)
    (out / "mission.waypoints").write_text("not a mission\n")
    capsys.readouterr()
    assert main(["view", str(out), "--no-open"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: error: mission file") and "mission.waypoints" in err[0]
    assert not (out / "mission.html").exists()  # nothing half-written


def test_the_page_is_the_same_whichever_json_engine_plotly_writes_it_with(monkeypatch):
    pytest.importorskip("orjson")  # a dependency: plotly's faster engine (issue 26)
    import plotly.io as pio

    from agrifly import plan
    from agrifly.io.viewer import plan_mission_html

    r = plan("map2", pop=10, iters=3, restarts=0, polish_evaluations=0)
    pages = {}
    for engine in ("json", "orjson"):
        monkeypatch.setattr(pio.json.config, "default_engine", engine)
        pages[engine] = plan_mission_html(r)
    assert pages["json"] == pages["orjson"]
