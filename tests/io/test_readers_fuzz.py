"""Malformed input files give a clear error, never a crash, a hang or a memory blow-up."""

import os
import struct
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agrifly import AgriflyInputError
from agrifly.io.pathcsv import read_path_csv
from agrifly.terrain.dem import load_dem

# deterministic examples in CI; AGRIFLY_HYPOTHESIS_EXAMPLES=N searches N fresh random examples instead
_EXAMPLES = os.environ.get("AGRIFLY_HYPOTHESIS_EXAMPLES")
FUZZ = settings(max_examples=int(_EXAMPLES or 40), deadline=None, derandomize=not _EXAMPLES)


def _only_clear_errors(fn):
    try:
        fn()
    except AgriflyInputError as exc:
        assert str(exc) and "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=2000), st.sampled_from([".asc", ".npz", ".npy", ".tif"]))
def test_garbage_dem_files(tmp_path_factory, data, ext):
    f = tmp_path_factory.mktemp("fz") / f"g{ext}"
    f.write_bytes(data)
    _only_clear_errors(lambda: load_dem(f, cell=1.0, origin=(0.0, 0.0)))


@FUZZ
@given(st.binary(max_size=2000))
def test_garbage_csv_files(tmp_path_factory, data):
    f = tmp_path_factory.mktemp("fz") / "g.csv"
    f.write_bytes(data)
    _only_clear_errors(lambda: read_path_csv(f))


@FUZZ
@given(st.text(alphabet="xyz,0123456789.-e\n naN", max_size=300))
def test_csv_like_text(tmp_path_factory, text):
    f = tmp_path_factory.mktemp("fz") / "t.csv"
    f.write_text(text)
    _only_clear_errors(lambda: read_path_csv(f))


def _asc(tmp_path, header, body):
    f = tmp_path / "a.asc"
    f.write_text(header + body)
    return f


@pytest.mark.parametrize("header, body, fragment", [
    ("ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1 2 3\n4 5 6\n7 8", "holds 8"),  # truncated
    ("ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1 2 3\n4 x 6\n7 8 9", "not a number"),
    ("ncols three\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1", "malformed header"),
    ("ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize -1\n", "1 2 3 4 5 6 7 8 9", "cellsize must be > 0"),
    ("ncols 200000\nnrows 200000\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1", "the limit is"),
    ("ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1", "at least 2 x 2"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n", "-9999 -9999\n-9999 1", "nodata cells"),
    # a review's (2026-12-25): a row past nrows, which had been dropped unsaid (placing the grid a cell off
    # where nrows undercounts), a key given twice or two that contradict (the last or one had won), a key not
    # of the format (it had been reported as a value not a number), a cell size missing (reported as dx)
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n", "1 2\n3 4\n5 6\n", "holds 3 lines of data for the 2 rows"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\ncellsize 2\n", "1 2\n3 4\n", "cellsize twice"),
    ("ncols 2\nnrows 2\nxllcorner 0\nxllcenter 5\nyllcorner 0\ncellsize 1\n", "1 2\n3 4\n", "both xllcorner and xllcenter"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nbyteorder LSBFIRST\n", "1 2\n3 4\n", "'byteorder', which"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\n", "1 2\n3 4\n", "lacks the header field cellsize"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1e-300\n", "1 2\n3 4\n", "cell size 1e-300 m over 2 x 2"),
    ("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1e300\n", "1 2\n3 4\n", "is no place on Earth"),
    ("ncols 2\nnrows 2\nxllcorner inf\nyllcorner 0\ncellsize 1\n", "1 2\n3 4\n", "grid origin must be finite"),
])
def test_malformed_asc(tmp_path, header, body, fragment):
    with pytest.raises(AgriflyInputError, match=fragment):
        load_dem(_asc(tmp_path, header, body))


def test_an_asc_with_blank_lines_round_its_header_or_rows_wrapped_is_read_as_given(tmp_path):
    """A blank line before or inside the header had been taken for data ("a value that is not a number")."""
    z = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])  # south row first
    for text in ("\nncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n4 5 6\n1 2 3\n",
                 "ncols 3\nnrows 2\n\nxllcorner 0\nyllcorner 0\ncellsize 10\n\n4 5\n6 1\n2 3\n"):
        (tmp_path / "b.asc").write_text(text)
        dem = load_dem(tmp_path / "b.asc")
        assert np.array_equal(dem.terrain.heights, z) and (dem.terrain.bounds.xmin, dem.terrain.bounds.xmax) == (5.0, 25.0)


def _npy_bytes(shape, dtype="<f8", payload=b""):
    header = {"descr": dtype, "fortran_order": False, "shape": shape}
    text = repr(header).encode("latin1")
    pad = 64 - (10 + len(text) + 1) % 64
    text = text + b" " * pad + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text + payload


def test_npy_declaring_a_huge_array_is_refused_without_allocating(tmp_path):
    f = tmp_path / "huge.npy"
    f.write_bytes(_npy_bytes((100000, 100000)))
    with pytest.raises(AgriflyInputError, match="the limit is"):
        load_dem(f, cell=1.0, origin=(0, 0))


def test_npz_declaring_a_huge_array_is_refused_without_allocating(tmp_path):
    f = tmp_path / "huge.npz"
    with zipfile.ZipFile(f, "w") as zf:
        zf.writestr("heights.npy", _npy_bytes((200000, 200000)))
    with pytest.raises(AgriflyInputError, match="the limit is"):
        load_dem(f)


@pytest.mark.parametrize("arrays, fragment", [
    ({"heights": np.array(["a", "b", "c", "d"]).reshape(2, 2), "cell": 1.0, "origin": [0, 0]}, "not numbers"),
    ({"heights": np.zeros((2, 2)), "cell": 0.0, "origin": [0, 0]}, "cell size must be > 0"),
    ({"heights": np.zeros((2, 2)), "cell": 1.0, "origin": [0, 0, 0]}, "origin two"),
    ({"heights": np.zeros(5), "cell": 1.0, "origin": [0, 0]}, "2-D"),
    ({"heights": np.full((3, 3), np.inf), "cell": 1.0, "origin": [0, 0]}, "nodata cells"),
])
def test_npz_with_wrong_types(tmp_path, arrays, fragment):
    f = tmp_path / "w.npz"
    np.savez(f, **arrays)
    with pytest.raises(AgriflyInputError, match=fragment):
        load_dem(f)


def test_npy_of_python_objects_is_refused(tmp_path):
    f = tmp_path / "obj.npy"
    np.save(f, np.array([[1, None], [2, 3]], dtype=object), allow_pickle=True)
    with pytest.raises(AgriflyInputError, match="Python objects"):
        load_dem(f, cell=1.0, origin=(0, 0))


def test_truncated_geotiff(tmp_path):
    import rasterio
    from affine import Affine

    f = tmp_path / "t.tif"
    with rasterio.open(f, "w", driver="GTiff", height=50, width=50, count=1, dtype="float64",
                       transform=Affine(1, 0, 0, 0, -1, 50)) as dst:
        dst.write(np.ones((50, 50)), 1)
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 3])
    with pytest.raises(AgriflyInputError, match="GeoTIFF"):
        load_dem(f)


def test_csv_with_a_huge_line_count_limit(tmp_path, monkeypatch):
    import agrifly.io.pathcsv as pf

    monkeypatch.setattr(pf, "MAX_PATH_SAMPLES", 10)
    f = tmp_path / "long.csv"
    f.write_text("x,y,z\n" + "1,2,3\n" * 20)
    with pytest.raises(AgriflyInputError, match="more than 10 samples"):
        read_path_csv(f)


def test_a_path_files_extra_columns_are_read_in_the_same_pass(tmp_path):
    from agrifly.io.pathcsv import read_path_csv

    f = tmp_path / "p.csv"
    f.write_text("x,y,z,phase,spray,sortie\n0,0,10,transit,0,0\n5,0,11,lane,1,0\n9,1,12,lane,0,1\n9,5,12,transit,0,1\n")
    path, cols = read_path_csv(f, columns={"phase": str, "spray": int, "sortie": int, "absent": int})
    assert path.tolist() == [[0, 0, 10], [5, 0, 11], [9, 1, 12], [9, 5, 12]]
    assert cols["phase"].tolist() == ["transit", "lane", "lane", "transit"] and cols["spray"].tolist() == [0, 1, 0, 0]
    assert cols["sortie"].tolist() == [0, 0, 1, 1] and cols["absent"] is None


_JSON = st.recursive(st.none() | st.booleans() | st.integers(-200, 200) | st.floats(-200, 200) | st.text(max_size=4),
                     lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
                     max_leaves=12)
_GEOJSON = st.recursive(
    _JSON,
    lambda inner: st.fixed_dictionaries(
        {"type": st.sampled_from(["FeatureCollection", "Feature", "Polygon", "MultiPolygon", "LineString", "Point",
                                  "MultiPoint", "GeometryCollection"])},
        optional={k: inner for k in ("features", "geometry", "geometries", "coordinates", "properties")}),
    max_leaves=10)


@FUZZ
@given(_GEOJSON)
def test_malformed_geojson_is_refused_by_name_for_fields_and_obstacles(tmp_path_factory, doc):
    """A GeoJSON of any shape (a list where an object belongs, a number for coordinates, ...) gives one clear
    line for --field and --obstacles; ``{"type": "Polygon", "coordinates": 5}`` had been an internal error."""
    import json

    from agrifly.io.geofiles import read_field, read_obstacles
    from agrifly.terrain.site import Site

    f = tmp_path_factory.mktemp("gj") / "f.geojson"
    f.write_text(json.dumps(doc))
    site = Site.of("map1")
    _only_clear_errors(lambda: read_field(f, site.geo))
    _only_clear_errors(lambda: read_obstacles(f, site.geo, site.terrain, 5.0))
