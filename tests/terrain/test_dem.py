import math

import numpy as np
import pytest

from agrifly import AgriflyInputError
from agrifly.terrain.dem import NodataWarning, crop, load_dem
from agrifly.terrain.geo import GeoReference
from support import POINTS, Z, expected, write_asc, write_tif


def test_three_formats_give_the_same_heights(tmp_path):
    np.savez(tmp_path / "d.npz", heights=Z, cell=10.0, origin=(1000.0, 2000.0))
    np.save(tmp_path / "d.npy", Z)
    dems = [
        load_dem(write_asc(tmp_path / "d.asc")),
        load_dem(write_tif(tmp_path / "d.tif")),
        load_dem(tmp_path / "d.npz"),
        load_dem(tmp_path / "d.npy", cell=10.0, origin=(1000.0, 2000.0)),
    ]
    for dem in dems:
        assert dem.terrain.bounds.xmin == 1000 and dem.terrain.bounds.ymax == 2030
        assert dem.terrain.height(*POINTS) == pytest.approx(expected(*POINTS))
    assert dems[1].geo is not None  # projected CRS -> georeferenced through pyproj
    assert dems[0].geo is None  # ESRI ASCII carries no CRS


def test_geotiff_geo_reference_round_trip(tmp_path):
    from pyproj import Transformer

    dem = load_dem(write_tif(tmp_path / "d.tif"))
    lon, lat = Transformer.from_crs("EPSG:32648", "EPSG:4326", always_xy=True).transform(1000.0, 2000.0)
    la, lo = dem.geo.to_geo(1000.0, 2000.0)
    assert la == pytest.approx(lat, abs=2e-7) and lo == pytest.approx(lon, abs=2e-7)


def test_a_geotiff_s_scale_offset_units_bands_and_datum_are_read_or_said(tmp_path):
    """Heights packed in integers with a scale and offset (GDAL's) are unpacked; a CRS in feet is refused (every
    distance would be 3.28 times too long); a second band and a datum other than WGS84 are said (a review found
    the heights 10 times too steep, and the distances in feet, silently)."""
    import warnings

    import rasterio
    from affine import Affine

    packed = tmp_path / "packed.tif"
    with rasterio.open(packed, "w", driver="GTiff", height=5, width=5, count=1, dtype="int16", crs="EPSG:32648",
                       transform=Affine(10, 0, 995, 0, -10, 2045)) as dst:
        dst.write(np.round((Z[::-1] - 100.0) * 10).astype("int16"), 1)
        dst.scales, dst.offsets = (0.1,), (100.0,)
    assert load_dem(packed).terrain.height(*POINTS) == pytest.approx(expected(*POINTS))
    with pytest.raises(AgriflyInputError, match=r"is in US survey foot \(0.3048\d* m\), not metres: reproject"):
        load_dem(write_tif(tmp_path / "feet.tif", crs="EPSG:2229"))
    with rasterio.open(tmp_path / "two.tif", "w", driver="GTiff", height=5, width=5, count=2, dtype="float64",
                       crs="EPSG:32648", transform=Affine(10, 0, 995, 0, -10, 2045)) as dst:
        dst.write(np.stack([Z[::-1], Z[::-1] + 1000.0]))
    with pytest.warns(UserWarning, match="has 2 bands: the heights are read from band 1 only"):
        assert load_dem(tmp_path / "two.tif").terrain.height(*POINTS) == pytest.approx(expected(*POINTS))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        with rasterio.open(tmp_path / "nad27.tif", "w", driver="GTiff", height=5, width=5, count=1, dtype="float64",
                           crs="EPSG:4267", transform=Affine(1e-4, 0, 102.7, 0, -1e-4, 25.0005)) as dst:
            dst.write(Z[::-1], 1)
        load_dem(tmp_path / "nad27.tif")
    assert any("not WGS84: its degrees are taken as WGS84's" in str(w.message) for w in seen)


@pytest.mark.parametrize("arrays, fragment", [
    ({"CRS": "geographic"}, "holds the keys CRS, which a DEM .npz does not have"),  # its degrees had been metres
    ({"nodata_value": 120.0}, "holds the keys nodata_value, which"),
    ({"z": Z}, "two arrays of one meaning"),
    ({"cellsize": 10.0}, "two arrays of one meaning"),
])
def test_an_npz_key_agrifly_would_not_read_is_refused_not_dropped(tmp_path, arrays, fragment):
    np.savez(tmp_path / "d.npz", heights=Z, cell=10.0, origin=(1000.0, 2000.0), **arrays)
    with pytest.raises(AgriflyInputError, match=fragment):
        load_dem(tmp_path / "d.npz")


def test_geographic_grid_is_converted_to_metres(tmp_path):
    # 0.01 degree nodes around 45 N: north spacing = M(45) * pi/180 * 0.01
    z = np.arange(25.0).reshape(5, 5)
    np.savez(tmp_path / "geo.npz", heights=z, cell=0.01, origin=(7.0, 44.98), crs="geographic")
    dem = load_dem(tmp_path / "geo.npz")
    assert dem.geo.lat0 == pytest.approx(45.0) and dem.geo.lon0 == pytest.approx(7.02)
    cx, cy = dem.terrain.cells
    assert cy == pytest.approx(1111.33, abs=0.05)  # 1 degree of latitude at 45 N is 111,132 m
    assert cx == pytest.approx(788.47, abs=0.05)  # 1 degree of longitude at 45 N is 78,847 m
    assert dem.terrain.bounds.xmin == pytest.approx(-2 * cx) and dem.terrain.bounds.ymax == pytest.approx(2 * cy)
    # a known distance: the grid centre to the node 0.01 degree north
    x, y = dem.geo.from_geo(45.01, 7.02)
    assert math.hypot(x, y) == pytest.approx(1111.3, abs=0.5)


def test_geo_reference_metres_per_degree():
    g = GeoReference(0.0, 0.0)
    ex, ny = g.metres_per_degree
    assert ny == pytest.approx(110574.3, abs=1.0) and ex == pytest.approx(111319.5, abs=1.0)
    lat, lon = g.to_geo(1000.0, -500.0)
    assert g.from_geo(lat, lon) == pytest.approx((1000.0, -500.0))


def test_nodata_few_filled_many_refused(tmp_path):
    big = np.add.outer(np.arange(20.0), np.arange(20.0))
    holed = big.copy()
    holed[5, 5] = -9999
    with pytest.warns(NodataWarning, match="filled 1 nodata cell"):
        dem = load_dem(write_asc(tmp_path / "few.asc", holed, nodata=-9999))
    assert dem.filled_cells == 1
    assert dem.terrain.heights[5, 5] == pytest.approx(big[5, 5])  # mean of the neighbours of a plane
    many = big.copy()
    many[:3, :3] = np.nan
    np.savez(tmp_path / "many.npz", heights=many, cell=1.0, origin=(0.0, 0.0))
    with pytest.raises(AgriflyInputError, match="9 nodata cells .* at most 1%"):
        load_dem(tmp_path / "many.npz")


def test_window(tmp_path):
    dem = load_dem(write_asc(tmp_path / "d.asc"), window=(1010, 2010, 1030, 2030))
    b = dem.terrain.bounds
    assert (b.xmin, b.xmax, b.ymin, b.ymax) == (1010, 1030, 2010, 2030)
    assert dem.terrain.height(1025.0, 2015.0) == pytest.approx(expected(1025.0, 2015.0))
    with pytest.raises(AgriflyInputError, match="not inside the DEM"):
        crop(dem.terrain, (0, 0, 10, 10))


@pytest.mark.parametrize(
    "name, content, fragment",
    [
        ("x.dem", b"1 2 3", "unknown DEM extension '.dem'"),
        ("bad.asc", b"ncols 3\nnrows 2\ncellsize 1\nxllcorner 0\nyllcorner 0\n1 2 3\n4 5\n", "declares 2 x 3 = 6 values but holds 5"),
        ("bad2.asc", b"ncols 3\nnrows 2\n1 2 3\n", "lacks the header field"),
        ("bad3.asc", b"\x00\x01\x02garbage", "binary"),
        ("huge.asc", b"ncols 100000\nnrows 100000\ncellsize 1\nxllcorner 0\nyllcorner 0\n1\n", "the limit is"),
        ("bad.tif", b"not a tiff at all", "not a readable GeoTIFF"),
        ("bad.npz", b"PK\x03\x04garbage", "not a readable NumPy file"),
        ("bad.npy", b"\x93NUMPY garbage", "not a readable NumPy file"),
    ],
)
def test_corrupt_files_refused(tmp_path, name, content, fragment):
    f = tmp_path / name
    f.write_bytes(content)
    with pytest.raises(AgriflyInputError, match=fragment):
        load_dem(f)


def test_missing_file_and_missing_cell(tmp_path):
    with pytest.raises(AgriflyInputError, match="does not exist"):
        load_dem(tmp_path / "none.tif")
    np.save(tmp_path / "bare.npy", Z)
    with pytest.raises(AgriflyInputError, match="does not say its cell size and origin"):
        load_dem(tmp_path / "bare.npy")
    np.savez(tmp_path / "nokey.npz", other=Z)
    with pytest.raises(AgriflyInputError, match="has no 'heights' array"):
        load_dem(tmp_path / "nokey.npz")


# ----- reading by window (issue 15) --------------------------------------------------------
BIG = np.add.outer(np.arange(40) * 10.0, np.arange(50) * 1.0)  # 40 x 50 nodes, a plane


def _write_all(tmp_path, z=BIG):
    files = {"asc": write_asc(tmp_path / "w.asc", z), "tif": write_tif(tmp_path / "w.tif", z)}
    np.savez(tmp_path / "stored.npz", heights=z, cell=10.0, origin=(1000.0, 2000.0))
    np.savez_compressed(tmp_path / "packed.npz", heights=z, cell=10.0, origin=(1000.0, 2000.0))
    np.save(tmp_path / "w.npy", z)
    files.update(stored=tmp_path / "stored.npz", packed=tmp_path / "packed.npz", npy=tmp_path / "w.npy")
    return files


@pytest.mark.parametrize("kind", ["asc", "tif", "stored", "packed", "npy"])
def test_a_window_read_equals_the_crop_of_the_whole(tmp_path, kind):
    from agrifly.terrain.dem import open_dem

    path = _write_all(tmp_path)[kind]
    kw = dict(cell=10.0, origin=(1000.0, 2000.0)) if kind == "npy" else {}
    window = (1072.0, 2131.0, 1333.0, 2248.0)
    part = open_dem(path, **kw).load(window).terrain
    whole = crop(load_dem(path, **kw).terrain, window)
    assert np.array_equal(part.heights, whole.heights) and part.origin == whole.origin
    assert part.heights.shape == (13, 28)  # the nodes of whole cells around the window: rows 13-25, columns 7-34
    assert part.height(1200.0, 2200.0) == pytest.approx(20 * 10 + 20)


def test_stored_npz_members_are_memory_mapped_compressed_ones_are_not(tmp_path):
    import zipfile

    from agrifly.terrain.dem import _stored_member

    files = _write_all(tmp_path)
    with zipfile.ZipFile(files["stored"]) as zf:
        mm = _stored_member(str(files["stored"]), zf.getinfo("heights.npy"))
    assert isinstance(mm, np.memmap) and np.array_equal(mm, BIG)
    with zipfile.ZipFile(files["packed"]) as zf:
        assert _stored_member(str(files["packed"]), zf.getinfo("heights.npy")) is None


def test_ascii_window_parses_only_the_rows_it_needs(tmp_path):
    from agrifly.terrain.dem import open_dem

    path = write_asc(tmp_path / "w.asc", BIG)
    lines = path.read_text().splitlines()
    # spoil the northernmost data row (file row 0 = grid row 39) and the southernmost (grid row 0)
    lines[5] = " ".join(["oops"] * 50)
    lines[-1] = " ".join(["oops"] * 50)
    path.write_text("\n".join(lines) + "\n")
    part = open_dem(path).load((1000.0, 2100.0, 1100.0, 2200.0)).terrain  # rows 10-20 only
    assert part.height(1050.0, 2150.0) == pytest.approx(15 * 10 + 5)
    with pytest.raises(AgriflyInputError, match="not a number"):
        load_dem(path)


def test_window_around_points_and_its_margin(tmp_path):
    from agrifly.terrain.dem import open_dem

    f = open_dem(_write_all(tmp_path)["tif"])
    assert f.window_around([(1100, 2100), (1200, 2150)], 50) == (1050, 2050, 1250, 2200)
    assert f.window_around([(1100, 2100)], 10_000) == (1000, 2000, 1490, 2390)  # clipped to the grid
    with pytest.raises(AgriflyInputError, match="read margin must be >= 0"):
        f.window_around([(1100, 2100)], -1)


def test_the_cell_limit_applies_to_what_is_read_not_to_the_file(tmp_path, monkeypatch):
    import agrifly.terrain.dem as dem

    path = _write_all(tmp_path)["tif"]
    monkeypatch.setattr(dem, "MAX_DEM_CELLS", 500)
    with pytest.raises(AgriflyInputError, match="the limit is 500"):
        dem.load_dem(path)  # 2000 nodes
    assert dem.load_dem(path, window=(1000, 2000, 1100, 2100)).terrain.heights.shape == (11, 11)


def test_a_npz_dem_whose_crs_or_heights_cannot_be_read_as_stated_is_refused(tmp_path):
    """A projected CRS had been dropped (the georeference then said the file had none); complex heights had been
    taken with NumPy's "discards the imaginary part" warning (a review of the command line, 2026-12-25)."""
    import pytest

    from agrifly.errors import AgriflyInputError

    np.savez(tmp_path / "utm.npz", heights=np.zeros((20, 20)), cell=30.0, origin=(500000.0, 4000000.0), crs="EPSG:32617")
    with pytest.raises(AgriflyInputError, match="states the CRS 'EPSG:32617': a .npz DEM is read in degrees"):
        load_dem(tmp_path / "utm.npz")
    np.savez(tmp_path / "c.npz", heights=np.zeros((20, 20), complex), cell=30.0, origin=(0.0, 0.0))
    with pytest.raises(AgriflyInputError, match="are not numbers"):
        load_dem(tmp_path / "c.npz")
