"""The area to spray: a field's polygons (with holes) in the terrain's local metres.

:class:`Field` is what ``agrifly cover`` lays lanes over and what the evaluation counts its
coverage over.  Files in longitude/latitude are read into it by :mod:`agrifly.io.geofiles`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import AgriflyInputError
from ..terrain.geo import latlon_text, outside_hint
from .deposit import polygon_vertices


@dataclass(frozen=True)
class Field:
    """A field in local metres.

    Attributes
    ----------
    geometry : shapely.MultiPolygon
        The area to spray; holes are areas not to spray (outcrops, buildings).
    source : str
        Where it came from (a file name or ``"vertices"``).
    """

    geometry: object
    source: str = "vertices"

    @property
    def area_m2(self) -> float:
        return float(self.geometry.area)

    @property
    def polygons(self) -> list:
        return list(self.geometry.geoms)

    def rings(self) -> list[np.ndarray]:
        """Every exterior and interior ring as an ``(K, 2)`` array of vertices (closed)."""
        out = []
        for poly in self.polygons:
            out.append(np.asarray(poly.exterior.coords)[:, :2])
            out.extend(np.asarray(r.coords)[:, :2] for r in poly.interiors)
        return out

    def contains(self, x, y) -> np.ndarray:
        """Which points ``(x, y)`` lie inside the field (boundary included)."""
        import shapely  # lazy: shapely, loaded by the field and zone geometry only

        return shapely.intersects_xy(self.geometry, np.asarray(x, float), np.asarray(y, float))

    def check_on(self, terrain, swath_m: float, geo=None) -> None:
        """Refuse a field off the terrain or smaller than one swath (one line each); with the
        terrain's georeference ``geo``, the message gives the field and the terrain in degrees too
        and says when swapping latitude and longitude would put the field on the terrain."""
        b = terrain.bounds
        xmin, ymin, xmax, ymax = self.geometry.bounds
        if not (xmin >= b.xmin and xmax <= b.xmax and ymin >= b.ymin and ymax <= b.ymax):
            hint = ""
            if geo is not None:
                xy = np.concatenate(self.rings())
                lat, lon = geo.to_geo(xy[:, 0], xy[:, 1])
                hint = f"; the field lies at {latlon_text(geo, *self.geometry.centroid.coords[0])}" + \
                    outside_hint(geo, b, lat, lon)
            raise AgriflyInputError(
                f"the field (x {xmin:.1f}..{xmax:.1f}, y {ymin:.1f}..{ymax:.1f} m) is not inside the terrain "
                f"(x {b.xmin:.1f}..{b.xmax:.1f}, y {b.ymin:.1f}..{b.ymax:.1f} m){hint}")
        rect = np.asarray(self.geometry.minimum_rotated_rectangle.exterior.coords)
        sides = np.hypot(*np.diff(rect[:3], axis=0).T)
        if sides.max() < swath_m:
            raise AgriflyInputError(f"the field ({sides.max():.1f} x {sides.min():.1f} m) is smaller than one swath "
                                    f"({swath_m:g} m); spray it with one pass of agrifly plan")

    @classmethod
    def from_polygons(cls, shapes: list, label: str, source: str = "vertices") -> "Field":
        """A field from shapely polygons (local metres), each refused with one line when empty,
        degenerate or self-crossing; their union is the field."""
        import shapely  # lazy: shapely, loaded by the field and zone geometry only
        from shapely.geometry import MultiPolygon, Polygon  # lazy: shapely

        for k, poly in enumerate(shapes):
            which = label if len(shapes) == 1 else f"{label} polygon {k + 1}"
            if poly.is_empty or not np.all(np.isfinite(np.asarray(poly.exterior.coords))):
                raise AgriflyInputError(f"{which} is empty or has non-finite vertices")
            # a crossing first: a symmetric bow-tie's two halves cancel to zero area, and is no line
            if not poly.area > 1e-6 and (poly.is_valid or not poly.convex_hull.area > 1e-6):
                raise AgriflyInputError(f"{which} is degenerate (zero area)")
            if not poly.is_valid:
                reason = shapely.is_valid_reason(poly)
                raise AgriflyInputError(f"{which} is not a simple polygon ({reason}); its edges must not cross")
        geom = shapely.union_all(shapes) if shapes else MultiPolygon()
        if isinstance(geom, Polygon):
            geom = MultiPolygon([geom])
        if not isinstance(geom, MultiPolygon) or geom.is_empty:
            raise AgriflyInputError(f"{label}: the polygons do not form an area")
        return cls(geom, source)

    @classmethod
    def from_vertices(cls, vertices, what: str = "the field") -> "Field":
        """A field of one polygon: local vertices ``[(x, y), ...]`` or the text ``"X1,Y1;X2,Y2;..."`` (m)."""
        from shapely.geometry import Polygon  # lazy: shapely

        if isinstance(vertices, str):
            vertices = parse_vertices(vertices, what)
        else:  # shapely's own error had named a linear ring; a number had raised a TypeError
            vertices = [tuple(v) for v in polygon_vertices(vertices).tolist()]
        return cls.from_polygons([Polygon(vertices)], what)

    def moved(self, vector) -> "Field":
        """The field translated by ``vector`` (m)."""
        from shapely import affinity  # lazy: shapely

        return Field(affinity.translate(self.geometry, float(vector[0]), float(vector[1])), self.source)


def parse_vertices(text: str, what: str) -> list[tuple[float, float]]:
    """``"X1,Y1;X2,Y2;..."`` (local metres) to a vertex list."""
    try:
        vertices = [tuple(float(v) for v in pair.split(",")) for pair in text.split(";") if pair.strip()]
    except ValueError:
        raise AgriflyInputError(f"{what}: expected X1,Y1;X2,Y2;... in metres, got {text!r}") from None
    if len(vertices) < 3 or any(len(v) != 2 for v in vertices):
        raise AgriflyInputError(f"{what} needs at least three X,Y vertices, got {text!r}")
    if not all(math.isfinite(c) for v in vertices for c in v):  # nan had reached shapely, and its warning the user
        raise AgriflyInputError(f"{what}: every vertex must be finite, got {text!r}")
    return vertices
