"""Safety margins that match the data: margins, coarse cells, no-fly zones, wires, masts."""


import numpy as np
import pytest
from shapely.geometry import Polygon

from agrifly import FixedWing, GridTerrain, check_path, plan
from agrifly.errors import AgriflyInputError
from agrifly.flight.hazards import Hazards, Mast, Wire, Zone
from agrifly.flight.margin import CellMaxima, Margin, default_accuracy, is_coarse
from agrifly.flight.safety import Safety
from agrifly.io.geofiles import read_obstacles
from agrifly.terrain.presets import get_map
from support import blocked_map1_obstacles, obstacle_file

FLAT = GridTerrain(np.zeros((21, 21)), origin=(0.0, 0.0), cell=10.0, name="flat")
AC = FixedWing()


def _zone(x0, y0, x1, y1, name="zone"):
    ring = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], float)
    return Zone(name, (ring,), Polygon(ring))


def _line(a, b, z, n=101):
    t = np.linspace(0, 1, n)[:, None]
    p = np.asarray(a, float) + t * (np.asarray(b, float) - np.asarray(a, float))
    return np.column_stack([p, np.full(n, z)])


def test_margin_parts_add_up_and_warn_about_the_band():
    m = Margin(5.0, 16.0, "SRTM class", 2.0)
    assert m.total_m == 23.0
    assert m.to_dict() == {"min_clearance_m": 5.0, "dem_accuracy_m": 16.0, "dem_accuracy_source": "SRTM class",
                           "canopy_m": 2.0, "total_m": 23.0}
    assert "only 23-30 m is usable" in m.band_warning(8.0, 30.0)
    assert "nothing can be sprayed" in Margin(5.0, 30.0).band_warning(8.0, 30.0)
    assert Margin(5.0, 0.0).band_warning(8.0, 30.0) == ""
    with pytest.raises(AgriflyInputError, match="canopy must be >= 0"):
        Margin(5.0, 0.0, canopy_m=-1.0)


def test_default_accuracy_by_source_and_cell():
    assert default_accuracy(get_map("map1")) == (0.0, "exact (analytic terrain)")
    for cell, value in ((1.0, 0.5), (10.0, 3.0), (30.0, 16.0), (90.0, 16.0)):
        t = GridTerrain(np.zeros((3, 3)), cell=cell)
        assert default_accuracy(t)[0] == value
    assert default_accuracy(GridTerrain(np.zeros((3, 3)), cell=30.0), {"VERTICAL_ACCURACY": "2.5 m"}) == (
        2.5, "file metadata (VERTICAL_ACCURACY)")


def test_a_geotiff_states_its_accuracy(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import from_origin

    from agrifly.terrain.dem import load_dem

    p = tmp_path / "dem.tif"
    with rasterio.open(p, "w", driver="GTiff", height=20, width=20, count=1, dtype="float32", crs="EPSG:32648",
                       transform=from_origin(500000, 2800000, 30, 30)) as dst:
        dst.write(np.zeros((1, 20, 20), "float32"))
        dst.update_tags(VERTICAL_ACCURACY="4.0")
    dem = load_dem(p)
    assert default_accuracy(dem.terrain, dem.tags) == (4.0, "file metadata (VERTICAL_ACCURACY)")




def test_coarse_cells_catch_a_ridge_the_bilinear_surface_cuts_off():
    z = np.zeros((5, 5))
    z[2, 2] = 40.0  # one crest node
    t = GridTerrain(z, cell=100.0)
    assert is_coarse(t, 20.0) and not is_coarse(GridTerrain(z, cell=10.0), 20.0)
    top = CellMaxima(t)
    # in the middle of a cell next to the crest: bilinear 10 m, the cell's highest node 40 m
    assert t.height(150.0, 150.0) == pytest.approx(10.0)
    assert top.height(150.0, 150.0) == 40.0
    path = _line((0, 150), (400, 150), 25.0)  # 15 m over the bilinear ground everywhere
    plain = check_path(path, t, AC)
    assert plain.feasible
    hz = Hazards(high_ground=top)  # kept the aircraft's 5 m clearance below the path
    rep = check_path(path, t, AC, hz)
    assert not rep.feasible and not rep.hazards_ok
    assert any("coarse DEM cell" in p for p in rep.problems())
    assert check_path(_line((0, 150), (400, 150), 46.0), t, AC, hz).feasible


def test_a_point_on_a_cell_edge_or_node_takes_the_highest_cell_it_touches():
    z = np.zeros((5, 5))
    z[1, 1] = 40.0  # the node at (100, 100): the highest of cell (1, 1) only, which has the node (200, 200) as a corner
    t = GridTerrain(z, cell=100.0)
    top = CellMaxima(t)
    for d in (0.0, 1e-9, -1e-9, 1e-12 * 111e3):  # the node itself, and a rounding change either way
        assert top.height(200.0 + d, 200.0 - d) == 40.0
        assert top.height(200.0 + d, 150.0) == 40.0  # on the edge between cells (1, 1) and (2, 1)
    assert top.height(200.01, 200.01) == 0.0 and top.height(250.0, 250.0) == 0.0 and top.height(150.0, 150.0) == 40.0
    safety = Safety(hazards=Hazards(high_ground=top))
    verdicts = []
    for x in (200.0, 200.0 + 1e-9):  # 30 m above the ground, 10 m below the touching cell's 40 m node + 5 m
        try:
            safety.check_endpoint("end", (x, 200.0, 30.0), t, AC)
            verdicts.append("accepted")
        except AgriflyInputError as exc:
            verdicts.append(str(exc))
    assert verdicts[0] == verdicts[1] and "above the highest node of its DEM cell" in verdicts[0]


def test_a_path_through_a_no_fly_zone_is_infeasible_and_around_it_feasible():
    hz = Hazards(zones=(_zone(80, 80, 120, 120, "school"),), margin_m=5.0)
    through = _line((10, 100), (190, 100), 10.0)
    rep = check_path(through, FLAT, AC, hz)
    assert not rep.feasible
    assert rep.hazards[0]["closest_m"] == pytest.approx(-20.0)
    assert "enters no-fly zone 'school'" in "; ".join(rep.problems())
    beside = _line((10, 130), (190, 130), 10.0)  # 10 m outside, margin 5
    rep = check_path(beside, FLAT, AC, hz)
    assert rep.feasible and rep.hazards[0]["closest_m"] == pytest.approx(10.0)
    grazing = _line((10, 123), (190, 123), 10.0)  # 3 m outside: inside the margin
    assert not check_path(grazing, FLAT, AC, hz).feasible


def test_a_wire_is_crossed_at_least_the_margin_above_it():
    wire = Wire("line", np.array([[100.0, 0.0], [100.0, 200.0]]), 15.0, np.array([15.0, 15.0]))
    hz = Hazards(wires=(wire,), margin_m=5.0)
    assert not check_path(_line((10, 100), (190, 100), 18.0), FLAT, AC, hz).feasible  # 3 m above
    assert check_path(_line((10, 100), (190, 100), 20.5), FLAT, AC, hz).feasible
    # two samples 60 m apart on either side of the wire: the segment between them is caught
    sparse = np.array([[70.0, 100.0, 18.0], [130.0, 100.0, 18.0]])
    assert np.all(hz.required(sparse[:, 0], sparse[:, 1], 5.0) == 20.0)
    assert hz.violation(sparse[:, 0], sparse[:, 1], sparse[:, 2], 5.0) == pytest.approx(4.0)


def test_a_mast_is_cleared_or_avoided():
    hz = Hazards(masts=(Mast("mast", np.array([100.0, 100.0]), 30.0, 2.0, 30.0),), margin_m=5.0)
    assert not check_path(_line((10, 101), (190, 101), 20.0), FLAT, AC, hz).feasible
    assert check_path(_line((10, 101), (190, 101), 35.0), FLAT, AC, hz).feasible
    assert check_path(_line((10, 110), (190, 110), 20.0), FLAT, AC, hz).feasible  # 10 m away: 2 + 5 needed


def test_obstacles_are_read_from_geojson_and_kml(tmp_path):
    p, geo = obstacle_file(tmp_path, [
        ("Polygon", [(80, 80), (120, 80), (120, 120), (80, 120), (80, 80)], {"name": "village"}),
        ("LineString", [(0, 150), (200, 150)], {"name": "power line", "height_m": 12}),
        ("Point", (150, 50), {"name": "mast", "height_m": 30, "radius_m": 2})])
    t = get_map("map1")
    hz = read_obstacles(p, geo, t, 5.0)
    assert [z.name for z in hz.zones] == ["village"] and hz.zones[0].geometry.area == pytest.approx(1600, rel=1e-6)
    assert hz.wires[0].height_m == 12 and np.allclose(hz.wires[0].tops, t.height(np.array([0, 200.0]),
                                                                                 np.array([150, 150.0])) + 12)
    assert hz.masts[0].radius_m == 2 and hz.masts[0].top == pytest.approx(float(t.height(150, 50)) + 30)
    kml = tmp_path / "o.kml"
    lat, lon = geo.to_geo(np.array([0.0, 200.0]), np.array([150.0, 150.0]))
    kml.write_text('<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark>'
                   '<name>fence</name><ExtendedData><Data name="height_m"><value>3</value></Data></ExtendedData>'
                   f"<LineString><coordinates>{lon[0]},{lat[0]},0 {lon[1]},{lat[1]},0</coordinates></LineString>"
                   "</Placemark></Document></kml>")
    k = read_obstacles(kml, geo, t, 5.0)
    assert k.wires[0].name == "fence" and k.wires[0].height_m == 3.0
    bad, _ = obstacle_file(tmp_path, [("LineString", [(0, 150), (200, 150)], {"name": "w"})], "bad.geojson")
    with pytest.raises(AgriflyInputError, match="needs a height_m property"):
        read_obstacles(bad, geo, t, 5.0)






def test_the_default_plan_respects_a_zone_and_a_wire(blocked_map1):
    hz, _ = blocked_map1
    direct = _line((0, 0), (200, 200), 60.0)
    assert not check_path(direct, get_map("map1"), AC, hz).hazards_ok  # the direct route crosses the zone
    r = plan("map1", seed=3, hazards=hz)
    assert r.feasibility.feasible, r.why_not_flyable()
    kinds = {e["kind"]: e for e in r.feasibility.hazards}
    assert kinds["no-fly zone"]["closest_m"] >= 5.0
    assert kinds["wire"]["above_m"] >= 5.0


def test_cover_cuts_lanes_at_a_no_fly_zone():
    from agrifly.mission import cover
    from agrifly.terrain.presets import hillside

    ground = hillside()
    hz = Hazards(zones=(_zone(480, 480, 540, 540, "barn"),), margin_m=5.0)
    r = cover(ground, "350,350;666,350;666,666;350,666", home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0),
              hazards=hz)
    assert r.feasibility.feasible, r.why_not_flyable()
    grow = 5.0 + 10.0 + 2 * 1.2 * FixedWing().r_min_m  # margin, lead, two turn radii
    grown = lambda d: 60 * 60 + 4 * 60 * d + np.pi * d**2  # noqa: E731 (the barn grown by d, m^2)
    # no one may spray the barn and its margin; the band the lanes leave round it for their turns is the job's
    # too, and not covered (since 2026-12-25: it had been cut from the field judged)
    assert r.evaluation["excluded_by_zones_m2"] == pytest.approx(grown(5.0), rel=1e-3)
    assert r.evaluation["no_lanes_near_zones_m2"] == pytest.approx(grown(grow) - grown(5.0), rel=1e-3)
    assert r.field.area_m2 == pytest.approx(316 * 316 - grown(5.0), rel=1e-3)
    x, y = r.path[:, 0], r.path[:, 1]
    assert np.all(hz.zone_signed_distance(x, y) >= 5.0 - 1e-6)
    laid = (r.field.area_m2 - r.evaluation["no_lanes_near_zones_m2"]) / r.field.area_m2
    # of the field laid with lanes nearly all is covered (straight lanes cut at the keep-out's rounded corners
    # leave gaps there), the band not: the job is incomplete
    assert 0.9 * laid <= r.evaluation["coverage_rate"] <= laid + 0.05 and not r.complete


@pytest.fixture(scope="module")
def blocked_map1(tmp_path_factory):
    return blocked_map1_obstacles(tmp_path_factory.mktemp("obstacles"))


def test_the_safety_of_a_site_takes_the_files_accuracy_and_clears_coarse_cells():
    from agrifly.flight.safety import Safety

    coarse = GridTerrain(np.zeros((5, 5)), cell=100.0, name="coarse")
    s = Safety.for_site(coarse, AC)
    assert s.dem_accuracy_m == 16.0 and s.hazards.high_ground is not None  # SRTM class, cells over a swath
    s = Safety.for_site(coarse, AC, {"VERTICAL_ACCURACY": "2.5 m"})
    assert s.dem_accuracy_m == 2.5 and s.accuracy_source == "file metadata (VERTICAL_ACCURACY)"
    assert Safety.for_site(coarse, AC, dem_accuracy_m=1.0).margin(AC).total_m == 6.0
    assert Safety.for_site(FLAT, AC).hazards.high_ground is None  # 10 m cells: finer than the 20 m swath
    with pytest.raises(AgriflyInputError, match="reaches the ceiling"):
        Safety.for_site(coarse, AC, dem_accuracy_m=200.0)
    with pytest.warns(UserWarning, match="nothing can be sprayed inside it"):
        Safety.for_site(coarse, AC, dem_accuracy_m=30.0)


def test_a_segment_clipping_a_cells_corner_keeps_the_margin_over_that_cell():
    # 3 x 3 cells of 100 m, the north-east one 50 m high, the rest flat at 0
    z = np.zeros((4, 4))
    z[3, 3] = 50.0
    cells = CellMaxima(GridTerrain(z, cell=100.0))
    # a 20 m segment passing 0.5 m inside the corner (200, 200) of the high cell: 6 probes miss it
    x = np.array([190.0, 210.0])
    y = np.array([210.5, 190.5])
    assert float(cells.over_segments(x, y)[0]) == 50.0
    # along a row: exactly the cells it crosses
    assert float(cells.over_segments(np.array([10.0, 290.0]), np.array([50.0, 50.0]))[0]) == 0.0
    assert float(cells.over_segments(np.array([10.0, 290.0]), np.array([250.0, 250.0]))[0]) == 50.0
    # a long diagonal is cut into pieces no longer than a cell: only the cells near its line count
    assert float(cells.over_segments(np.array([10.0, 290.0]), np.array([10.0, 150.0]))[0]) == 0.0


def test_the_cell_maxima_are_taken_within_the_aircrafts_cross_track_allowance_of_the_track():
    """3 x 3 cells of 100 m, the middle column's nodes at x = 200 m standing 50 m high: cells west of
    x = 100 m top at 0, the two columns east of it at 50.  A track flown 5 m west of that edge stands over
    0 m; an aircraft that may fly 8 m beside it may stand over the 50 m cells, one allowed 4 m may not."""
    z = np.zeros((4, 4))
    z[:, 2] = 50.0
    terrain = GridTerrain(z, cell=100.0)
    x, y = np.array([95.0, 95.0]), np.array([20.0, 280.0])  # a leg along the edge, 5 m west of it
    for reach, top in ((0.0, 0.0), (4.0, 0.0), (8.0, 50.0)):
        cells = CellMaxima(terrain, reach_m=reach)
        assert float(cells.height(x[:1], y[:1])[0]) == top
        assert float(cells.over_segments(x, y)[0]) == top
        assert float(cells.at_point().height(x[:1], y[:1])[0]) == 0.0  # where the aircraft is, by which it is judged
    # a diagonal leg 5 m off the edge at its nearest is cut into pieces short enough for the reach to hold
    assert float(CellMaxima(terrain, reach_m=8.0).over_segments(np.array([10.0, 95.0]), np.array([10.0, 290.0]))[0]) \
        == 50.0
    # the aircraft's allowance is the reach of a coarse DEM's cell maxima, kept over a wider read
    ac = FixedWing(cross_track_m=8.0)
    safety = Safety.for_site(terrain, ac, dem_accuracy_m=1.0)
    assert safety.hazards.high_ground.reach_m == 8.0 and safety.over(terrain).hazards.high_ground.reach_m == 8.0
    # level at 55 m along that leg with a 6 m margin: 5 m over the 50 m cells beside it, too low for the
    # aircraft allowed 8 m off its track; 55 m over the ground beneath it for one allowed none
    leg = np.column_stack([np.full(27, 95.0), np.linspace(20.0, 280.0, 27), np.full(27, 55.0)])
    for reach, ok in ((8.0, False), (0.0, True)):
        hz = Hazards(high_ground=CellMaxima(terrain, reach_m=reach))
        assert check_path(leg, terrain, FixedWing(min_clearance_m=6.0), hz).feasible is ok
    # a reach wider than half a cell reads every cell it spans: 120 m round x = 95 m reaches x = 215 m,
    # the third column (whose nodes at x = 200 m stand 50 m high too)
    z3 = np.zeros((4, 6))
    z3[:, 3] = 50.0  # nodes at x = 300 m: the cells from x = 200 m to 400 m top at 50
    far = GridTerrain(z3, cell=100.0)
    assert float(CellMaxima(far, reach_m=120.0).height(x[:1], y[:1])[0]) == 50.0
    assert float(CellMaxima(far, reach_m=100.0).height(x[:1], y[:1])[0]) == 0.0


def test_the_same_safety_over_a_wider_read_takes_that_reads_cell_maxima_and_keeps_the_rest():
    """A 100 m cell DEM read over 400 m, then over 800 m with a 300 m ridge cell beyond the first read:
    over the wider read the coarse cells' maxima see the ridge; accuracy, canopy and zones stay."""
    near = GridTerrain(np.zeros((5, 5)), cell=100.0, name="near")
    wide_z = np.zeros((9, 9))
    wide_z[4, 7:] = 300.0
    wide = GridTerrain(wide_z, cell=100.0, name="wide")
    zone = _zone(0.0, 0.0, 50.0, 50.0, "pen")
    s = Safety.for_site(near, AC, dem_accuracy_m=1.0, canopy_m=0.5, hazards=Hazards(zones=(zone,), margin_m=5.0))
    o = s.over(wide)
    assert (o.dem_accuracy_m, o.accuracy_source, o.canopy_m, o.hazards.zones) == (1.0, "given", 0.5, (zone,))
    top = lambda h, x, y: float(h.high_ground.height_unchecked(np.array([x]), np.array([y]))[0])  # noqa: E731
    assert top(s.hazards, 350.0, 350.0) == 0.0 and top(o.hazards, 650.0, 410.0) == 300.0
    assert Safety.for_site(FLAT, AC).over(wide).hazards.high_ground is None  # no cell maxima: none over it either


def test_the_segments_next_to_a_tracks_ends_are_read_in_short_pieces_so_a_box_corner_does_not_pin_an_end():
    """3 x 3 cells of 100 m, only the node (200, 200) 50 m high: the cell (100-200, 100-200) and those beyond
    it top at 50, the cells round the origin at 0.  A 35 m segment from (70, 95) to (95, 70) passes 24.7 m
    from the corner (100, 100) of the high cell (|100 + 100 - 165| / sqrt 2); its closest point, (82.5, 82.5),
    lies 17.5 m from the cell along each axis, beyond the 14 m reach (a square round each point);
    read as one cell-long piece, its box widened by the reach, [56, 109] square, takes that cell in.  As a
    track's first (or last) segment, where the profile is pinned to the mission's end, it is read in 2 m
    pieces: 0 m.  Inside a track the box's reading stays (the profile rises over it)."""
    from agrifly.flight.hazards import END_PIECE_M

    z = np.zeros((4, 4))
    z[2, 2] = 50.0
    cells = CellMaxima(GridTerrain(z, cell=100.0), reach_m=14.0)
    hz = Hazards(high_ground=cells)
    x, y = np.array([70.0, 95.0]), np.array([95.0, 70.0])
    assert float(cells.over_segments(x, y)[0]) == 50.0  # the box's corner
    assert END_PIECE_M == 2.0
    assert hz.required(x, y, 6.0).tolist() == [6.0, 6.0]  # the track is this one segment: both ends
    # the same segment between two others: read whole, as before; the first and last are the short pieces'
    xs, ys = np.array([40.0, 70.0, 95.0, 120.0]), np.array([125.0, 95.0, 70.0, 45.0])
    assert hz.required(xs, ys, 6.0).tolist() == [6.0, 56.0, 56.0, 6.0]
    # a segment that does pass within the reach of the high cell (7.1 m from its corner) keeps it, in short pieces too
    assert hz.required(np.array([92.0, 98.0]), np.array([98.0, 92.0]), 6.0).tolist() == [56.0, 56.0]


def test_a_pinned_ends_segment_is_held_high_enough_to_clear_a_cell_it_crosses_part_way():
    """3 x 3 cells of 100 m, the nodes of column x = 200 m at 50 m, the rest 0: the cells east of x = 100 m top at
    50.  A track starts pinned at z0 = 10 m at x = 70 and its first sample after the start is at x = 120: the
    segment crosses into the 50 m cells at x = 100, a share t = 30 / 50 = 0.6 of the way (to within a 2 m piece:
    the piece beginning at x = 98 is the first to meet the cell, t = 28 / 50 = 0.56).  With a 6 m margin and the
    derivation's 1 m, the straight segment must be at 57 m from there on: the second sample at
    10 + (57 - 10) / 0.56 = 93.9 m at least.  The last segment, pinned at the far end over the low cells, needs
    nothing; nor does a track with no coarse cells."""
    from agrifly.flight.vertical import CLEARANCE_MARGIN_M, pinned_floor

    z = np.zeros((4, 4))
    z[:, 2] = 50.0
    hz = Hazards(high_ground=CellMaxima(GridTerrain(z, cell=100.0)))
    x, y = np.array([70.0, 120.0, 150.0, 60.0, 40.0]), np.full(5, 150.0)
    floor = np.full(5, 20.0)
    out = pinned_floor(floor, x, y, 6.0, hz, 10.0, 12.0)
    need = 10.0 + (50.0 + 6.0 + CLEARANCE_MARGIN_M - 10.0) / (28.0 / 50.0)
    assert out[1] == pytest.approx(need) and out[1] == pytest.approx(93.93, abs=0.01)
    assert out[[0, 2, 3, 4]].tolist() == [20.0, 20.0, 20.0, 20.0]  # the last segment (60 -> 40 m) stays west
    assert floor.tolist() == [20.0] * 5  # not changed in place
    # batched rows, each pinned at its own altitude; and the analytic terrain's none
    rows = pinned_floor(np.full((2, 5), 20.0), np.stack([x, x]), np.stack([y, y]), 6.0, hz, np.array([10.0, 57.0]), 12.0)
    assert rows[0, 1] == pytest.approx(need) and rows[1, 1] == 20.0  # a start at 57 m already clears it
    assert pinned_floor(floor, x, y, 6.0, Hazards(), 10.0, 12.0).tolist() == [20.0] * 5
    # the same track flown the other way: its last segment (120 -> 70 m) pinned at 10 m at the end, the same need
    back = pinned_floor(floor, x[::-1], y, 6.0, hz, 12.0, 10.0)
    assert back[-2] == pytest.approx(need) and back[[0, 1, 2, 4]].tolist() == [20.0] * 4


def test_a_query_asked_again_is_answered_as_a_fresh_one():
    """``Hazards.required`` keeps its last answer for a search's second question of the same population (its
    check after its floor): the same tracks under another leading axis get the same values; tracks changed in
    place, another clearance or other tracks are computed afresh; a pickled copy carries no answer."""
    import pickle

    rng = np.random.default_rng(3)
    z = rng.uniform(0.0, 80.0, (12, 12))
    cells = CellMaxima(GridTerrain(z, cell=90.0), reach_m=14.0)
    x, y = rng.uniform(50.0, 900.0, (6, 40)), rng.uniform(50.0, 900.0, (6, 40))
    fresh = lambda *a: Hazards(high_ground=cells).required(*a)  # noqa: E731
    hz = Hazards(high_ground=cells)
    first = hz.required(x, y, 21.0)
    assert np.array_equal(first, fresh(x, y, 21.0))
    again = hz.required(x[None], y[None], 21.0)
    assert again.shape == (1, 6, 40) and np.array_equal(again[0], first)
    again[0, 0, 0] = -1.0  # the answer handed out is the caller's to change
    assert np.array_equal(hz.required(x, y, 21.0), first)
    assert np.array_equal(hz.required(x, y, 25.0), first + 4.0)
    x[2, 7] += 30.0  # changed in place after the question
    assert np.array_equal(hz.required(x, y, 21.0), fresh(x, y, 21.0))
    (t0, top0), (t1, top1) = hz.end_pieces(x, y)
    (u0, fresh0), (u1, fresh1) = Hazards(high_ground=cells).end_pieces(x, y)
    assert np.array_equal(t0, u0) and np.array_equal(top0, fresh0) and np.array_equal(top1, fresh1)
    assert np.array_equal(hz.required(x[:3], y[:3], 21.0), fresh(x[:3], y[:3], 21.0))
    copy = pickle.loads(pickle.dumps(hz))
    assert "_last" not in copy.__dict__ and copy._last is None
    assert np.array_equal(copy.required(x, y, 21.0), fresh(x, y, 21.0))
