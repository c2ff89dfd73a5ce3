"""A site: the terrain chosen, opened, placed on Earth, and only the part a mission needs read."""

import numpy as np
import pytest

from agrifly import AgriflyInputError
from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference
from agrifly.terrain.site import Site, open_source, samples_inside


def _npz(tmp_path):
    z = np.arange(101 * 101, dtype=float).reshape(101, 101) * 0.01
    path = tmp_path / "g.npz"
    np.savez(path, heights=z, cell=10.0, origin=(0.0, 0.0))
    return path


def test_a_preset_site_lies_at_the_default_origin_or_where_told():
    site = open_source("map2").load()
    assert site.preset and site.name == "map2" and site.geo == GeoReference(*DEFAULT_ORIGIN)
    assert open_source("map1", origin=(46.0, 7.0)).load().geo == GeoReference(46.0, 7.0, 0.0)
    assert Site.of("map3").preset and not Site.of(site.terrain).preset


def test_only_the_neighbourhood_of_the_points_is_read(tmp_path):
    src = open_source(dem=_npz(tmp_path))
    site = src.load(around=[("a", (200.0, 300.0)), ("b", (260.0, 320.0))], margin_m=100.0)
    b = site.terrain.bounds
    assert (b.xmin, b.ymin, b.xmax, b.ymax) == (100.0, 200.0, 360.0, 420.0)
    assert site.dem_file.endswith("g.npz") and not site.preset
    whole = src.load()
    assert whole.terrain.heights.shape == (101, 101)


def test_points_off_the_dem_and_contradictory_choices_are_refused(tmp_path):
    src = open_source(dem=_npz(tmp_path))
    with pytest.raises(AgriflyInputError, match="b lies outside the DEM"):
        src.load(around=[("a", (10.0, 10.0)), ("b", (5000.0, 10.0))])
    with pytest.raises(AgriflyInputError, match="not both"):
        open_source("map1", dem=_npz(tmp_path))
    with pytest.raises(AgriflyInputError, match="places a preset map"):
        open_source(dem=_npz(tmp_path), origin=(46.0, 7.0))
    with pytest.raises(AgriflyInputError, match="needs a georeferenced terrain"):
        src.local_xy(46.0, 7.0, "the start")


def test_a_point_in_degrees_is_placed_at_its_height_above_ground():
    site = Site.of("map1")
    lat, lon = site.geo.to_geo(50.0, 60.0)
    x, y, z = site.point(float(lat), float(lon), 12.0)
    assert (x, y) == pytest.approx((50.0, 60.0)) and z == pytest.approx(float(site.terrain.height(50.0, 60.0)) + 12.0)


def test_a_paths_read_window_holds_its_samples_on_the_dem(tmp_path):
    src = open_source(dem=_npz(tmp_path))
    path = np.array([[100.0, 100.0, 5.0], [400.0, 150.0, 5.0], [5000.0, 5000.0, 5.0]])
    corners = samples_inside(src, path, "p.csv")
    assert corners == [("p.csv", (100.0, 100.0)), ("p.csv", (400.0, 150.0))]
    with pytest.raises(AgriflyInputError, match=r"the path in 'p.csv' lies entirely outside the map \(x in \[0, "):
        samples_inside(src, path[2:], "p.csv")


def test_a_point_in_degrees_off_the_terrain_is_told_in_degrees_with_the_swap_hint():
    site = open_source("map1", origin=(30.0, 30.0)).load()  # map1's 200 m square: lat 30..30.0018, lon 30..30.0021
    with pytest.raises(AgriflyInputError) as e:
        site.point(30.0019, 30.001, 20.0, "--end-geo")
    msg = str(e.value)
    assert msg.startswith("--end-geo 30.0019,30.001 is outside the terrain (local x ")
    assert "; the terrain covers lat 30.00000..30.00180, lon 30.00000..30.00207" in msg  # 200 m of each
    assert msg.endswith("; latitude and longitude swapped? (30.001,30.0019 lies on it)")
    with pytest.raises(AgriflyInputError) as e:  # nowhere near, even swapped: no hint
        site.point(30.01, 30.02, 20.0, "--end-geo")
    assert "the terrain covers lat" in str(e.value) and "swapped" not in str(e.value)


def test_a_latitude_out_of_range_that_fits_as_a_longitude_is_called_swapped():
    geo = GeoReference(*DEFAULT_ORIGIN)
    with pytest.raises(AgriflyInputError, match=r"got 102.7,25; latitude and longitude swapped\? \(25,102.7\)"):
        geo.from_geo(102.7, 25.0)
    with pytest.raises(AgriflyInputError) as e:
        geo.from_geo(100.0, 200.0)
    assert "swapped" not in str(e.value)


def test_a_window_in_degrees_is_refused_in_the_degrees_it_was_given(tmp_path):
    """A window of no height, or reaching past the DEM, had been refused in local metres the user never gave."""
    np.savez(tmp_path / "geo.npz", heights=np.zeros((41, 41)), cell=1e-4, origin=(102.7, 25.0), crs="geographic")
    src = open_source(dem=str(tmp_path / "geo.npz"))
    with pytest.raises(AgriflyInputError, match=r"with LAT1 != LAT2 and LON1 != LON2, got 25.0005,102.7005,25.0005,"):
        src.load(window_geo=(25.0005, 102.7005, 25.0005, 102.7035))
    with pytest.raises(AgriflyInputError, match=r"the window 24.9,102.7005 to 25.0035,102.7035 reaches beyond the DEM, "
                                                 r"which spans latitude 25.00000 to 25.00400 and longitude 102.70000"):
        src.load(window_geo=(24.9, 102.7005, 25.0035, 102.7035))
    inside = src.load(window_geo=(25.001, 102.701, 25.003, 102.703)).terrain.bounds
    assert inside.xmax - inside.xmin >= 0.002 * 111_320 * np.cos(np.radians(25.002)) - 11.0
