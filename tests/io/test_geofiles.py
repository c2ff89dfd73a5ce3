"""The field and obstacle readers on files a review wrote by hand (2026-12-25): each read as given, or
refused or passed over in one line that says so."""

import json
import warnings

import pytest

from agrifly import AgriflyInputError
from agrifly.io.geofiles import read_field, read_obstacles
from agrifly.terrain.site import Site

MAP1 = Site.of("map1")  # local (0, 0) at 25.0 N, 102.7 E
SQUARE = [[102.7002, 25.0002], [102.7012, 25.0002], [102.7012, 25.0012], [102.7002, 25.0012], [102.7002, 25.0002]]
HOLE = [[102.7005, 25.0005], [102.7008, 25.0005], [102.7008, 25.0008], [102.7005, 25.0008], [102.7005, 25.0005]]
HOLE2 = [[102.7009, 25.0009], [102.7011, 25.0009], [102.7011, 25.0011], [102.7009, 25.0011], [102.7009, 25.0009]]


def _geojson(tmp_path, *features, name="f.geojson"):
    path = tmp_path / name
    path.write_text(json.dumps({"type": "FeatureCollection", "features": list(features)}))
    return str(path)


def _feature(kind, coordinates, **props):
    return {"type": "Feature", "properties": props, "geometry": {"type": kind, "coordinates": coordinates}}


def _kml_polygon(outer, *inner_groups):
    ring = lambda r: "<LinearRing><coordinates>" + " ".join(f"{x},{y}" for x, y in r) + "</coordinates></LinearRing>"  # noqa: E731
    inner = "".join(f"<innerBoundaryIs>{''.join(ring(r) for r in group)}</innerBoundaryIs>" for group in inner_groups)
    return ('<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><name>z</name><Polygon>'
            f"<outerBoundaryIs>{ring(outer)}</outerBoundaryIs>{inner}</Polygon></Placemark></kml>")


def test_a_kml_boundary_holding_two_rings_keeps_both_holes(tmp_path):
    (tmp_path / "one.kml").write_text(_kml_polygon(SQUARE, [HOLE, HOLE2]))  # one innerBoundaryIs, two rings
    (tmp_path / "two.kml").write_text(_kml_polygon(SQUARE, [HOLE], [HOLE2]))  # two innerBoundaryIs
    one, two = (read_field(str(tmp_path / f), MAP1.geo) for f in ("one.kml", "two.kml"))
    holes = lambda f: sum(len(p.interiors) for p in getattr(f.geometry, "geoms", [f.geometry]))  # noqa: E731
    assert holes(one) == holes(two) == 2
    assert one.geometry.area == pytest.approx(two.geometry.area, rel=1e-12)


def test_points_lines_and_unlocated_features_of_a_field_file_are_said_not_dropped(tmp_path):
    f = _geojson(tmp_path, _feature("Polygon", [SQUARE]), _feature("Point", SQUARE[0]),
                 {"type": "Feature", "properties": {"name": "gate"}, "geometry": None})
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        field = read_field(f, MAP1.geo, what="--field")
    said = [str(w.message) for w in seen]
    assert any("its Points are not part of the field (its polygons are)" in m for m in said)
    assert any("a Feature without a geometry (gate) is passed over" in m for m in said)
    assert field.geometry.area == pytest.approx(read_field(_geojson(tmp_path, _feature("Polygon", [SQUARE]),
                                                                    name="g.geojson"), MAP1.geo).geometry.area)


@pytest.mark.parametrize("feature, fragment", [
    (_feature("Polygon", [SQUARE, HOLE[:1]]), "a no-fly zone needs rings (and holes) of at least three vertices"),
    (_feature("Polygon", [SQUARE, []]), "a no-fly zone needs rings (and holes) of at least three vertices"),
    (_feature("Point", [102.7005, 25.0005], height_m=True, radius_m=5), "height_m must be a number, got true"),
    (_feature("Point", [float("nan"), 25.0005], height_m=20, radius_m=5), "a coordinate is not a finite number"),
])
def test_obstacles_the_readers_had_crashed_on_or_misread_are_refused_in_one_line(tmp_path, feature, fragment):
    with pytest.raises(AgriflyInputError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        read_obstacles(_geojson(tmp_path, feature), MAP1.geo, MAP1.terrain, margin_m=5.0)
