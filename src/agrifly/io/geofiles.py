"""Geographic files in and out: the field and the obstacles read from GeoJSON or KML; a path, a
cover mission's field, lanes and sprayed runs written as GeoJSON and KML.

One reader of features (:func:`read_features`) serves both: GeoJSON (RFC 7946: longitude,
latitude on WGS84; a pre-RFC ``crs`` member must name WGS84) and KML 2.2 (longitude,latitude
on WGS84 by the standard), each feature a ``(kind, name, coordinates, properties)`` with
``kind`` one of ``Polygon`` (rings, the exterior first), ``LineString`` and ``Point``.
:func:`read_field` keeps the polygons; :func:`read_obstacles` makes no-fly zones of polygons,
wires of lines with ``height_m`` and masts of points with ``height_m`` and ``radius_m``.
Coordinates are placed on the terrain through its geographic reference.  Every refusal
is one line (:class:`~agrifly.errors.AgriflyInputError`).
"""

from __future__ import annotations

import json
import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from xml.sax.saxutils import escape

import numpy as np

from ..errors import MAX_ALTITUDE_M, AgriflyInputError
from ..flight.hazards import Hazards, Mast, Wire, Zone
from ..flight.safety import Safety
from ..flightplan.ends import MAX_LANDING_RUN_M, Reads
from ..mission.evaluate import spray_runs
from ..spray.target import Field
from ..terrain.base import height_beyond, height_clamped
from ..terrain.geo import swap_fits

#: GeoJSON ``crs`` names that mean longitude/latitude on WGS84 (the pre-RFC 7946 member).
WGS84_NAMES = {"urn:ogc:def:crs:OGC:1.3:CRS84", "urn:ogc:def:crs:OGC::CRS84", "EPSG:4326",
               "urn:ogc:def:crs:EPSG::4326", "urn:ogc:def:crs:EPSG:4326", "CRS84", "WGS84"}


def load_geo_file(name: str, label: str) -> tuple[str, object]:
    """``("geojson", parsed document)`` (its ``crs`` checked to be WGS84) or ``("kml", bytes)``
    of a file named ``.geojson``/``.json`` or ``.kml``; one line for anything else."""
    ext = os.path.splitext(name)[1].lower()
    with open(name, "rb") as fh:
        data = fh.read()
    if ext in (".geojson", ".json"):
        try:
            doc = json.loads(data)
        except (ValueError, UnicodeDecodeError) as exc:
            raise AgriflyInputError(f"{label}: not valid JSON ({exc})") from None
        except RecursionError:  # '[' * 100000 had failed with a traceback
            raise AgriflyInputError(f"{label}: JSON nested too deeply to be a field or obstacles") from None
        _check_crs(doc, label)
        return "geojson", doc
    if ext == ".kml":
        return "kml", data
    raise AgriflyInputError(f"{label}: unknown format {ext or '(none)'}; use .geojson, .json or .kml")


def _check_crs(doc, what: str) -> None:
    crs = doc.get("crs") if isinstance(doc, dict) else None
    if crs is None:
        return
    name = (crs.get("properties") or {}).get("name") if isinstance(crs, dict) else None
    if name not in WGS84_NAMES:
        raise AgriflyInputError(f"{what}: coordinate system {name or crs!r} is not longitude/latitude (WGS84); "
                                "convert the file to EPSG:4326")


def _geojson_features(doc, what: str) -> list[tuple]:
    out = []

    def listed(obj, key: str) -> list:
        """``obj[key]``, a list (none: empty), else refused: a file of another shape is named, not crashed on."""
        value = obj.get(key)
        if value is not None and not isinstance(value, list):
            raise AgriflyInputError(f"{what}: {obj.get('type')} {key!r} must be a list, got {json.dumps(value)[:40]}")
        return value or []

    def nested(value, depth: int) -> bool:
        """Whether ``value`` is ``depth`` lists round positions, each a list of two or more numbers."""
        if depth == 0:
            return (isinstance(value, list) and len(value) >= 2
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))
        return isinstance(value, list) and all(nested(v, depth - 1) for v in value)

    def geometry(t, name, coords, props):
        if not nested(coords, {"Point": 0, "LineString": 1, "Polygon": 2}[t]):
            raise AgriflyInputError(f"{what}: a {t}'s coordinates must be " + {
                "Point": "a position [longitude, latitude]", "LineString": "a list of positions",
                "Polygon": "a list of rings, each a list of positions"}[t])
        out.append((t, name, coords, props))

    def walk(obj, props, name):
        if not isinstance(obj, dict):
            raise AgriflyInputError(f"{what}: not a GeoJSON object")
        t = obj.get("type")
        if t == "FeatureCollection":
            for f in listed(obj, "features"):
                walk(f, {}, None)
        elif t == "Feature":
            p = obj.get("properties") or {}
            if not isinstance(p, dict):
                raise AgriflyInputError(f"{what}: a Feature's properties must be an object, got {json.dumps(p)[:40]}")
            if obj.get("geometry") is None:  # RFC 7946 3.2: an unlocated feature
                warnings.warn(f"{what}: a Feature without a geometry ({p.get('name') or 'unnamed'}) is passed over")
                return
            walk(obj["geometry"], p, p.get("name"))
        elif t in ("Polygon", "LineString", "Point"):
            geometry(t, name, obj.get("coordinates"), props)
        elif t in ("MultiPolygon", "MultiLineString", "MultiPoint"):
            for c in listed(obj, "coordinates"):
                geometry(t[5:], name, c, props)
        elif t == "GeometryCollection":
            for g in listed(obj, "geometries"):
                walk(g, props, name)
        else:
            raise AgriflyInputError(f"{what}: unknown GeoJSON type {t!r}")

    walk(doc, {}, None)
    return out


def _tag(tag: str) -> str:
    """An element's tag without its XML namespace."""
    return tag.rsplit("}", 1)[-1]


def _kml_coordinates(el) -> list[list[str]]:
    """The first ``coordinates`` below ``el`` as ``[lon, lat(, alt)]`` string lists ([] if none)."""
    return next(iter(_kml_all_coordinates(el)), [])


def _kml_all_coordinates(el) -> list[list[list[str]]]:
    """Every ``coordinates`` below ``el``, each as :func:`_kml_coordinates` gives it."""
    return [[t.split(",") for t in (c.text or "").split()] for c in el.iter() if _tag(c.tag) == "coordinates"]


def _kml_features(data: bytes, what: str) -> list[tuple]:
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise AgriflyInputError(f"{what}: not valid KML ({exc})") from None
    placemark_of = {}
    for pm in (e for e in root.iter() if _tag(e.tag) == "Placemark"):
        name = next((c.text for c in pm if _tag(c.tag) == "name"), None)
        props = {}
        for d in (e for e in pm.iter() if _tag(e.tag) == "Data"):
            props[d.get("name")] = next((c.text for c in d if _tag(c.tag) == "value"), None)
        for sd in (e for e in pm.iter() if _tag(e.tag) == "SimpleData"):
            props[sd.get("name")] = sd.text
        for geom in pm.iter():
            placemark_of[id(geom)] = (name, props)
    out = []
    for geom in root.iter():
        kind = _tag(geom.tag)
        if kind not in ("Polygon", "LineString", "Point"):
            continue
        name, props = placemark_of.get(id(geom), (None, {}))
        if kind == "Polygon":
            outer, inner = None, []
            for child in geom:
                if _tag(child.tag) in ("outerBoundaryIs", "innerBoundaryIs"):
                    rings = _kml_all_coordinates(child)  # an innerBoundaryIs may hold several LinearRings
                    if not rings or not all(rings):
                        raise AgriflyInputError(f"{what}: a LinearRing without coordinates")
                    if _tag(child.tag) == "outerBoundaryIs":
                        outer = rings[0]
                    else:
                        inner += rings
            if outer is None:
                raise AgriflyInputError(f"{what}: a Polygon without an outerBoundaryIs")
            out.append(("Polygon", name, [outer, *inner], props))
        elif kind == "LineString":
            out.append(("LineString", name, _kml_coordinates(geom), props))
        else:
            out.append(("Point", name, (_kml_coordinates(geom) or [[]])[0], props))
    return out


def read_features(name: str, what: str) -> list[tuple]:
    """``(kind, name, coordinates, properties)`` of every feature of a GeoJSON or KML file (module
    docstring); coordinates as the file gives them (longitude, latitude)."""
    kind, payload = load_geo_file(name, what)
    return _geojson_features(payload, what) if kind == "geojson" else _kml_features(payload, what)


def _lonlat(items, what: str, at_least: int = 0) -> np.ndarray:
    """``(K, 2)`` longitude, latitude of a feature's coordinates, refused outside their range."""
    try:
        a = np.array([(float(c[0]), float(c[1])) for c in items], dtype=float).reshape(-1, 2)
    except (TypeError, ValueError, IndexError):
        raise AgriflyInputError(f"{what}: coordinates must be [longitude, latitude] pairs") from None
    if len(a) < at_least:
        raise AgriflyInputError(f"{what}: a ring needs at least three vertices, got {len(a)}")
    if not np.isfinite(a).all():
        raise AgriflyInputError(f"{what}: a coordinate is not a finite number (NaN or infinite)")
    if not (np.all(np.abs(a[:, 0]) <= 180) and np.all(np.abs(a[:, 1]) <= 90)):
        if swap_fits(a[:, 1], a[:, 0]):
            raise AgriflyInputError(f"{what}: latitudes outside [-90, 90] (first point {a[0, 0]:g},{a[0, 1]:g}); "
                                    "latitude and longitude swapped? GeoJSON and KML give longitude first")
        raise AgriflyInputError(f"{what}: coordinates outside longitude/latitude range; the file is in an unknown "
                                "CRS (convert it to EPSG:4326)")
    return a


def _local(lonlat: np.ndarray, geo) -> np.ndarray:
    x, y = geo.from_geo(lonlat[:, 1], lonlat[:, 0])
    return np.column_stack([np.atleast_1d(x), np.atleast_1d(y)]).astype(float)


def read_field(source, geo=None, *, what: str = "the field") -> Field:
    """A field from a GeoJSON or KML file (longitude/latitude) or from local vertices.

    Parameters
    ----------
    source : str, os.PathLike or sequence of (x, y)
        A ``.geojson``/``.json`` or ``.kml`` file; a string ``"X1,Y1;X2,Y2;..."`` of local
        metres; or a sequence of local vertices.
    geo : GeoReference or ProjectedReference, optional
        Places geographic files on the terrain; required for them.
    what : str
        How messages name the field.
    """
    from shapely.geometry import Polygon  # lazy: shapely

    if not (isinstance(source, (str, os.PathLike)) and os.path.isfile(source)):
        if isinstance(source, (str, os.PathLike)):
            text = os.fspath(source)
            if text.lower().endswith((".geojson", ".json", ".kml")) or ";" not in text:
                raise AgriflyInputError(f"{what}: no such file {text!r}")
            source = text
        return Field.from_vertices(source, what)
    name = os.fspath(source)
    label = f"{what} {name!r}"
    features = read_features(name, label)
    polys = [coords for kind, _, coords, _ in features if kind == "Polygon"]
    if not polys:
        raise AgriflyInputError(f"{label} holds no polygon")
    others = sorted({kind for kind, *_ in features if kind != "Polygon"})
    if others:  # nothing in the file is dropped unsaid
        warnings.warn(f"{label}: its {' and '.join(k + 's' for k in others)} are not part of the field (its polygons are)")
    rings = [[_lonlat(r, label, at_least=3) for r in (rs or [])] for rs in polys]
    if geo is None:
        raise AgriflyInputError(f"{label} is in longitude/latitude and this terrain has no geographic "
                                "reference; give the field as X1,Y1;X2,Y2;... in metres")
    shapes = [Polygon(_local(rs[0], geo), [_local(r, geo) for r in rs[1:]]) for rs in rings if rs]
    return Field.from_polygons(shapes, label, name)


def _number(props: dict, key: str, what: str) -> float:
    if isinstance(props.get(key), bool):  # float(True) is 1.0: a mast 1 m high nobody meant
        raise AgriflyInputError(f"{what}: {key} must be a number, got {json.dumps(props[key])}")
    try:
        v = float(props[key])
    except KeyError:
        raise AgriflyInputError(f"{what} needs a {key} property") from None
    except (TypeError, ValueError):
        raise AgriflyInputError(f"{what}: {key} must be a number, got {props[key]!r}") from None
    if not math.isfinite(v) or not 0 <= v <= MAX_ALTITUDE_M:  # a mast 1e300 m high is a mistake, not a mast
        raise AgriflyInputError(f"{what}: {key} must be a number in 0..{MAX_ALTITUDE_M:g} m, got {v:g}")
    return v


def _highest_ground(terrain, geometry) -> float:
    """The highest ground (m) under a geometry's part on the terrain, sampled at about a cell (or
    1 m) apart: what an obstacle standing off the terrain is taken to stand on."""
    import shapely  # lazy: shapely
    from shapely.geometry import MultiPoint  # lazy: shapely

    step = max(1.0, min(getattr(terrain, "cells", (1.0, 1.0))))
    if geometry.geom_type in ("Polygon", "MultiPolygon"):
        x0, y0, x1, y1 = geometry.bounds
        gx, gy = np.meshgrid(np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        inside = grid[shapely.covers(geometry, shapely.points(grid))]
        geometry = geometry.boundary.union(MultiPoint(inside)) if len(inside) else geometry.boundary
    pts = []
    for g in getattr(geometry, "geoms", [geometry]):
        if g.geom_type == "Point" or g.length == 0:
            pts.extend(np.asarray(g.coords, float)[:, :2])
        else:
            pts.extend(np.asarray(g.interpolate(d).coords[0][:2]) for d in np.linspace(0.0, g.length, int(g.length / step) + 2))
    xy = np.array(pts, float).reshape(-1, 2)
    return float(np.max(height_clamped(terrain, xy[:, 0], xy[:, 1])))


def _ground_under(terrain, xy: np.ndarray, on_terrain) -> np.ndarray:
    """Ground (m) under points: the terrain's where it is known, else the highest ground of the
    obstacle's part on the terrain (``on_terrain``, a shapely geometry), so that its top is never
    taken lower than it can be."""
    z, known = height_beyond(terrain, xy[:, 0], xy[:, 1])
    return np.where(known, z, _highest_ground(terrain, on_terrain) if not known.all() else 0.0)


def read_obstacles(filename, geo, terrain, margin_m: float, *, what: str = "the obstacles") -> Hazards:
    """No-fly zones, wires and masts from a GeoJSON or KML file in longitude/latitude.

    Every feature is used or reported: one that reaches the terrain read (a zone or a wire that
    crosses it whatever its vertices, a mast whose radius and margin reach it) is used; one
    wholly outside is ignored with a warning and listed in ``Hazards.ignored`` (on a preset map, whose
    ground is known beyond its edge, "the terrain read" reaches :data:`~agrifly.flightplan.ends.MAX_LANDING_RUN_M`
    beyond it, where take-off and landing lines may run).  A pole or mast
    standing off the terrain is taken to stand on the highest ground of its part on it.

    Parameters
    ----------
    filename : str or os.PathLike
    geo : GeoReference or ProjectedReference
        Places the file on the terrain (required).
    terrain : Terrain
        Gives the ground under poles and masts.
    margin_m : float
        The obstacle margin.
    """
    from shapely.geometry import LineString, Point, Polygon, box  # lazy: shapely

    name = os.fspath(filename)
    what = f"{what} {name!r}"
    if not os.path.isfile(name):
        raise AgriflyInputError(f"{what}: no such file")
    if geo is None:
        raise AgriflyInputError(f"{what} is in longitude/latitude and this terrain has no geographic reference")
    features = read_features(name, what)
    if not features:
        raise AgriflyInputError(f"{what} holds no obstacle")
    zones, wires, masts, ignored = [], [], [], []
    b = terrain.bounds
    # a preset map's ground is known beyond its edge, where its take-off and landing lines run, as far as a
    # landing may roll (a mast under a glide 55 m past map1's edge had been ignored, and the landing flew through it)
    beyond = MAX_LANDING_RUN_M if getattr(terrain, "closed_form", False) else 0.0
    area = box(b.xmin - beyond, b.ymin - beyond, b.xmax + beyond, b.ymax + beyond)
    for k, (kind, label, coords, props) in enumerate(features):
        label = str(label) if label else f"{kind.lower()} {k + 1}"
        item = f"{what}, {label!r}"
        if kind == "Polygon":
            rings = [_local(_lonlat(r, item), geo) for r in (coords or [])]
            if not rings or any(len(r) < 3 for r in rings):  # its holes too: shapely raises on fewer
                raise AgriflyInputError(f"{item}: a no-fly zone needs rings (and holes) of at least three vertices")
            rings = [np.vstack([r, r[:1]]) if not np.allclose(r[0], r[-1]) else r for r in rings]
            poly = Polygon(rings[0], rings[1:])
            if not poly.is_valid or poly.area <= 0:
                raise AgriflyInputError(f"{item}: the no-fly zone is not a simple polygon with an area")
            if not poly.intersects(area):
                ignored.append(label)
                continue
            zones.append(Zone(label, tuple(rings), poly))
        elif kind == "LineString":
            v = _local(_lonlat(coords or [], item), geo)
            if len(v) < 2:
                raise AgriflyInputError(f"{item}: a wire needs at least two points")
            h = _number(props, "height_m", item)
            line = LineString(v)
            if not line.intersects(area):
                ignored.append(label)
                continue
            wires.append(Wire(label, v, h, _ground_under(terrain, v, line.intersection(area)) + h))
        elif kind == "Point":
            v = _local(_lonlat([coords], item), geo)
            h = _number(props, "height_m", item)
            r = _number(props, "radius_m", item)
            reach = Point(v[0]).buffer(r + margin_m)
            if not reach.intersects(area):
                ignored.append(label)
                continue
            top = float(_ground_under(terrain, v, reach.intersection(area))[0]) + h
            masts.append(Mast(label, v[0], h, r, top))
    if ignored:
        warnings.warn(f"{what}: {len(ignored)} of {len(features)} features lie wholly outside the terrain read "
                      f"and are ignored: " + ", ".join(repr(n) for n in ignored), stacklevel=2)
    return Hazards(zones=tuple(zones), wires=tuple(wires), masts=tuple(masts), margin_m=margin_m,
                   ignored=tuple(ignored))


# --------------------------------------------------------------------------- writing


def mission_safety(reads, aircraft, *, obstacles=None, dem_accuracy_m: float | None = None, canopy_m: float = 0.0,
                   obstacle_margin_m: float | None = None, band_warning: bool = True,
                   what: str = "the obstacles") -> Safety:
    """A mission's safety margin (:meth:`~agrifly.flight.safety.Safety.for_site`) over the terrain it
    searches, with the obstacles of the file ``obstacles`` placed on the widest of its reads
    (:class:`~agrifly.flightplan.ends.Reads`, or one :class:`~agrifly.terrain.site.Site`): a take-off or
    landing line, or a search over the wider read, reaches beyond the search's, and a zone there must
    not be left out."""
    reads = reads if isinstance(reads, Reads) else Reads.one(reads)
    site = reads.search
    if obstacles is None and obstacle_margin_m is not None:
        warnings.warn(f"an obstacle margin of {obstacle_margin_m:g} m without obstacles does nothing")
    hazards = None if obstacles is None else read_obstacles(
        obstacles, site.geo, reads.widest.terrain, Safety.obstacle_margin(aircraft, obstacle_margin_m), what=what)
    return Safety.for_site(site.terrain, aircraft, site.tags, dem_accuracy_m=dem_accuracy_m, canopy_m=canopy_m,
                           hazards=hazards, obstacle_margin_m=obstacle_margin_m, band_warning=band_warning)


@dataclass(frozen=True)
class GeoPath:
    """A path with its geographic coordinates.

    Attributes (arrays of shape (M,))
    ----------
    x, y, z, agl : local metres, z above the local datum, agl above the terrain
    lat, lon : degrees (WGS84)
    alt_amsl : metres above mean sea level
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    agl: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    alt_amsl: np.ndarray

    @classmethod
    def of(cls, path: np.ndarray, agl: np.ndarray, geo) -> "GeoPath":
        lat, lon = geo.to_geo(path[:, 0], path[:, 1])
        return cls(path[:, 0], path[:, 1], path[:, 2], np.asarray(agl, float), lat, lon, geo.amsl(path[:, 2]))

    def take(self, idx) -> "GeoPath":
        return GeoPath(*(getattr(self, f)[idx] for f in ("x", "y", "z", "agl", "lat", "lon", "alt_amsl")))


def geojson(gp: GeoPath, properties: dict) -> str:
    """GeoJSON Feature: a LineString of ``[lon, lat, alt_amsl]`` and the summary as properties."""
    coords = [[round(float(lo), 8), round(float(la), 8), round(float(al), 3)]
              for lo, la, al in zip(gp.lon, gp.lat, gp.alt_amsl)]
    feature = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords}, "properties": properties}
    ]}
    return json.dumps(feature, indent=1) + "\n"


def kml_document(name: str, styles: str, body: str) -> str:
    """A KML 2.2 document: ``<Document>`` named ``name`` holding ``styles`` then ``body``."""
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<kml xmlns="http://www.opengis.net/kml/2.2">\n'
            f"<Document><name>{escape(name)}</name>\n{styles}{body}</Document></kml>\n")


def kml_coordinates(gp: GeoPath) -> str:
    """``lon,lat,alt_amsl`` triples of a path, space-separated."""
    return " ".join(f"{lo:.8f},{la:.8f},{al:.3f}" for lo, la, al in zip(gp.lon, gp.lat, gp.alt_amsl))


def kml(gp: GeoPath, name: str, description: str = "") -> str:
    """KML document with the path as an absolute-altitude LineString (lon,lat,alt)."""
    return kml_document(
        name, '<Style id="path"><LineStyle><color>ff0000ff</color><width>3</width></LineStyle></Style>\n',
        f"<Placemark><name>{escape(name)}</name><description>{escape(description)}</description>"
        "<styleUrl>#path</styleUrl>\n"
        "<LineString><extrude>0</extrude><tessellate>0</tessellate><altitudeMode>absolute</altitudeMode>\n"
        f"<coordinates>{kml_coordinates(gp)}</coordinates></LineString></Placemark>\n")


def _lonlat_of(geo, xy: np.ndarray) -> list:
    lat, lon = geo.to_geo(xy[:, 0], xy[:, 1])
    return [[round(float(a), 8), round(float(b), 8)] for a, b in zip(np.atleast_1d(lon), np.atleast_1d(lat))]


def cover_geojson(result, geo, gp: GeoPath, properties: dict) -> str:
    """FeatureCollection: the field (MultiPolygon), the lanes (MultiLineString), the sprayed
    runs and the flown path (LineStrings with AMSL altitudes), in longitude/latitude."""
    polys = [[_lonlat_of(geo, np.asarray(p.exterior.coords)[:, :2])]
             + [_lonlat_of(geo, np.asarray(r.coords)[:, :2]) for r in p.interiors] for p in result.field.polygons]
    lanes = [_lonlat_of(geo, np.array([lane.a, lane.b])) for lane in result.lanes]
    a, b = result.spray_pieces()
    runs = [_lonlat_of(geo, np.array([s, e])) for s, e in zip(a, b)]
    path = [[round(float(lo), 8), round(float(la), 8), round(float(al), 3)]
            for lo, la, al in zip(gp.lon, gp.lat, gp.alt_amsl)]
    feats = [
        {"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": polys},
         "properties": {"kind": "field", "area_ha": result.field.area_m2 / 1e4}},
        {"type": "Feature", "geometry": {"type": "MultiLineString", "coordinates": lanes},
         "properties": {"kind": "lanes", "count": len(lanes), "spacing_m": result.spacing_m}},
        {"type": "Feature", "geometry": {"type": "MultiLineString", "coordinates": runs},
         "properties": {"kind": "sprayer on"}},
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": path},
         "properties": {"kind": "path", **properties}},
    ]
    return json.dumps({"type": "FeatureCollection", "features": feats}, indent=1) + "\n"


def cover_kml(result, geo, gp: GeoPath, name: str) -> str:
    """KML: the field (clamped to the ground), the lanes, the sprayed runs and the path at absolute altitude."""
    def ring(xy):
        return " ".join(f"{lo:.8f},{la:.8f}" for lo, la in _lonlat_of(geo, xy))

    polys = []
    for p in result.field.polygons:
        inner = "".join(f"<innerBoundaryIs><LinearRing><coordinates>{ring(np.asarray(r.coords)[:, :2])}"
                        "</coordinates></LinearRing></innerBoundaryIs>" for r in p.interiors)
        polys.append(f"<Polygon><outerBoundaryIs><LinearRing><coordinates>{ring(np.asarray(p.exterior.coords)[:, :2])}"
                     f"</coordinates></LinearRing></outerBoundaryIs>{inner}</Polygon>")
    lanes = "".join(f"<LineString><coordinates>{ring(np.array([lane.a, lane.b]))}</coordinates></LineString>"
                    for lane in result.lanes)
    first, last = spray_runs(result.path, result.spray, result.phase, indices=True)
    runs = "".join("<LineString><altitudeMode>absolute</altitudeMode><coordinates>"
                   + " ".join(f"{gp.lon[k]:.8f},{gp.lat[k]:.8f},{gp.alt_amsl[k]:.3f}" for k in range(i, j + 1))
                   + "</coordinates></LineString>" for i, j in zip(first, last))
    styles = ('<Style id="field"><LineStyle><color>ff0000ff</color><width>2</width></LineStyle>'
              "<PolyStyle><color>4000ff00</color></PolyStyle></Style>\n"
              '<Style id="spray"><LineStyle><color>ff00ff00</color><width>5</width></LineStyle></Style>\n'
              '<Style id="path"><LineStyle><color>ffff0000</color><width>2</width></LineStyle></Style>\n')
    return kml_document(name, styles,
                        f"<Placemark><name>field</name><styleUrl>#field</styleUrl><MultiGeometry>{''.join(polys)}"
                        "</MultiGeometry></Placemark>\n"
                        f"<Placemark><name>lanes</name><MultiGeometry>{lanes}</MultiGeometry></Placemark>\n"
                        f"<Placemark><name>sprayer on</name><description>{len(first)} sprayed runs at their flown "
                        f"altitudes</description><styleUrl>#spray</styleUrl><MultiGeometry>{runs}</MultiGeometry>"
                        "</Placemark>\n"
                        "<Placemark><name>path</name><styleUrl>#path</styleUrl><LineString><altitudeMode>absolute"
                        f"</altitudeMode><coordinates>{kml_coordinates(gp)}</coordinates></LineString></Placemark>\n")
