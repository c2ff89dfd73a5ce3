"""Geographic reference: local metres (x east, y north) <-> WGS84 latitude/longitude.

A :class:`GeoReference` places a local frame on Earth: its origin ``(0, 0)`` is at
``(lat0, lon0)`` and the local datum ``z = 0`` at ``alt0`` metres above mean sea level.
The mapping is the local tangent plane of the WGS84 ellipsoid at the origin
(east = N cos(lat0) dlon, north = M dlat, with M and N the meridional and
prime-vertical radii of curvature): within a few kilometres of the origin it agrees
with a full ellipsoidal computation to better than 0.1 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import MAX_ALTITUDE_M, AgriflyInputError, comma_numbers, needs_extra, require_finite

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)

#: Where the preset Gaussian maps are placed unless ``--origin`` says otherwise:
#: hill farmland near Kunming, Yunnan (25.0 N, 102.7 E), datum 1,900 m above sea level.
DEFAULT_ORIGIN = (25.0, 102.7, 1900.0)


def _checked_lat_lon(lat, lon) -> tuple[np.ndarray, np.ndarray]:
    lat = require_finite("latitude", lat)
    lon = require_finite("longitude", lon)
    if np.any(np.abs(lat) > 90) or np.any(np.abs(lon) > 180):
        k = int(np.argmax((np.abs(np.ravel(lat)) > 90) | (np.abs(np.ravel(lon)) > 180)))
        a, o = float(np.ravel(lat)[k]), float(np.ravel(lon)[k])
        raise AgriflyInputError(f"latitude must lie in [-90, 90] and longitude in [-180, 180] degrees, got {a:g},{o:g}"
                                + (f"; latitude and longitude swapped? ({o:g},{a:g})" if swap_fits(a, o) else ""))
    return lat, lon


def swap_fits(lat, lon) -> bool:
    """Whether latitudes out of range would be in range with longitude: the two read swapped."""
    lat, lon = np.asarray(lat, float), np.asarray(lon, float)
    return bool(np.any(np.abs(lat) > 90) and np.all(np.abs(lon) <= 90) and np.all(np.abs(lat) <= 180))


def lat_lon_text(text: str, what: str, with_height: bool) -> tuple[float, ...]:
    """``LAT,LON`` (optionally ``,ALT``) or, ``with_height``, ``LAT,LON,AGL`` in degrees and metres, refused
    naming ``what`` (a flag)."""
    values = comma_numbers(text)
    if len(values) == 3 or (len(values) == 2 and not with_height):
        if abs(values[0]) > 90:
            raise AgriflyInputError(f"{what}: latitude {values[0]:g} is outside [-90, 90] degrees"
                                    + "; latitude and longitude swapped?" * swap_fits(values[0], values[1]))
        return values
    form = "LAT,LON,AGL" if with_height else "LAT,LON[,ALT]"
    raise AgriflyInputError(f"{what}: expected {form} in degrees (and metres), got {text!r}")


def _wrapped(lon):
    """Degrees of longitude (or their differences) brought into [-180, 180]; those inside are left to the bit."""
    lon = np.asarray(lon, dtype=float)
    return np.where(lon > 180.0, lon - 360.0, np.where(lon < -180.0, lon + 360.0, lon))[()]  # a scalar stays one


def radii_of_curvature(lat_deg: float) -> tuple[float, float]:
    """Meridional (M) and prime-vertical (N) radii of curvature (m) at a latitude."""
    s = math.sin(math.radians(lat_deg))
    w = math.sqrt(1.0 - WGS84_E2 * s * s)
    return WGS84_A * (1.0 - WGS84_E2) / w**3, WGS84_A / w


@dataclass(frozen=True)
class GeoReference:
    """Local frame origin ``(lat0, lon0)`` in degrees and datum altitude ``alt0`` (m AMSL)."""

    lat0: float
    lon0: float
    alt0: float = 0.0

    def __post_init__(self):
        lat, lon, alt = (float(v) for v in require_finite("geographic origin", [self.lat0, self.lon0, self.alt0]))
        if not -85.0 <= lat <= 85.0:
            raise AgriflyInputError(f"origin latitude must lie in [-85, 85] degrees, got {lat:g}")
        if not -180.0 <= lon <= 180.0:
            raise AgriflyInputError(f"origin longitude must lie in [-180, 180] degrees, got {lon:g}")
        if not abs(alt) <= MAX_ALTITUDE_M:  # 1e308 m had been written into the mission files
            raise AgriflyInputError(f"origin altitude must lie within {MAX_ALTITUDE_M:g} m of sea level, got {alt:g}")
        object.__setattr__(self, "lat0", lat)
        object.__setattr__(self, "lon0", lon)
        object.__setattr__(self, "alt0", alt)

    @property
    def metres_per_degree(self) -> tuple[float, float]:
        """(east metres per degree of longitude, north metres per degree of latitude) at the origin."""
        m, n = radii_of_curvature(self.lat0)
        return n * math.cos(math.radians(self.lat0)) * math.pi / 180.0, m * math.pi / 180.0

    def to_geo(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Local metres -> (latitude, longitude) in degrees, the longitude in [-180, 180] across the antimeridian
        (181 degrees had been written, and AP_Mission refuses it)."""
        ex, ny = self.metres_per_degree
        return self.lat0 + np.asarray(y, dtype=float) / ny, _wrapped(self.lon0 + np.asarray(x, dtype=float) / ex)

    def from_geo(self, lat, lon) -> tuple[np.ndarray, np.ndarray]:
        """(latitude, longitude) in degrees -> local metres (x east, y north), the nearer way round the Earth."""
        lat, lon = _checked_lat_lon(lat, lon)
        ex, ny = self.metres_per_degree
        return _wrapped(lon - self.lon0) * ex, (lat - self.lat0) * ny

    def amsl(self, z) -> np.ndarray:
        """Altitude above mean sea level (m) of local heights ``z``."""
        return self.alt0 + np.asarray(z, dtype=float)


class ProjectedReference:
    """Geographic reference of a grid in a projected CRS (metres), through pyproj.

    The local frame is the CRS's own easting/northing; heights are metres above mean
    sea level (``alt0 = 0``).  Same interface as :class:`GeoReference`.
    """

    alt0 = 0.0

    def __init__(self, crs: str):
        try:
            from pyproj import (
                Transformer,  # lazy: the extra geo, for projected DEMs only
            )
        except ImportError:  # pragma: no cover - depends on the environment
            raise needs_extra("geographic output for a projected DEM needs pyproj", "geo") from None
        self.crs = crs
        self._to_geo = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        self._from_geo = Transformer.from_crs("EPSG:4326", crs, always_xy=True)

    def to_geo(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        lon, lat = self._to_geo.transform(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return np.asarray(lat), np.asarray(lon)

    def from_geo(self, lat, lon) -> tuple[np.ndarray, np.ndarray]:
        lat, lon = _checked_lat_lon(lat, lon)
        x, y = self._from_geo.transform(lon, lat)
        return np.asarray(x), np.asarray(y)

    def amsl(self, z) -> np.ndarray:
        return np.asarray(z, dtype=float)

    @property
    def lat0(self) -> float:
        return float("nan")

    def __repr__(self) -> str:
        return f"ProjectedReference({self.crs!r})"


def geo_summary(geo) -> dict | None:
    """The ``geo`` object of ``summary.json``: the origin of a local frame, or a projected CRS."""
    if geo is None:
        return None
    if isinstance(geo, GeoReference):
        return {"lat0": geo.lat0, "lon0": geo.lon0, "alt0_m": geo.alt0}
    return {"crs": getattr(geo, "crs", "")}


def geo_from_summary(d: dict | None):
    """The georeference of a :func:`geo_summary` record (None when it has none)."""
    d = d or {}
    if "lat0" in d:
        return GeoReference(d["lat0"], d["lon0"], d.get("alt0_m", 0.0))
    if d.get("crs"):
        return ProjectedReference(d["crs"])
    return None


# --------------------------------------------------------------------------- messages in degrees


def latlon_text(geo, x, y) -> str:
    """``"lat 36.63500, lon -98.20000"`` of a local point, or ``""`` without a georeference."""
    if geo is None:
        return ""
    lat, lon = geo.to_geo(np.asarray(x, float), np.asarray(y, float))
    return f"lat {float(np.ravel(lat)[0]):.5f}, lon {float(np.ravel(lon)[0]):.5f}"


def extent_text(geo, bounds) -> str:
    """``"lat 36.60000..36.70000, lon -98.25000..-98.15000"``: a terrain's extent in degrees (its
    edges sampled, so that a projected CRS's curved meridians are covered), or ``""`` without one."""
    if geo is None:
        return ""
    t = np.linspace(0.0, 1.0, 9)
    x = np.concatenate([bounds.xmin + t * (bounds.xmax - bounds.xmin), np.full(9, bounds.xmax),
                        bounds.xmin + t * (bounds.xmax - bounds.xmin), np.full(9, bounds.xmin)])
    y = np.concatenate([np.full(9, bounds.ymin), bounds.ymin + t * (bounds.ymax - bounds.ymin),
                        np.full(9, bounds.ymax), bounds.ymin + t * (bounds.ymax - bounds.ymin)])
    lat, lon = geo.to_geo(x, y)
    return f"lat {np.min(lat):.5f}..{np.max(lat):.5f}, lon {np.min(lon):.5f}..{np.max(lon):.5f}"


def outside_hint(geo, bounds, lat, lon) -> str:
    """What to say after "... is outside the terrain" for points given in degrees (arrays of the
    same shape): the terrain's extent in degrees and, when swapping every point's latitude and
    longitude would put them all on it, that hint.  ``""`` without a georeference."""
    if geo is None:
        return ""
    text = f"; the terrain covers {extent_text(geo, bounds)}"
    lat, lon = np.atleast_1d(np.asarray(lat, float)), np.atleast_1d(np.asarray(lon, float))
    if np.all(np.abs(lon) <= 90.0):
        try:
            x, y = geo.from_geo(lon, lat)
        except AgriflyInputError:
            return text
        if np.all(bounds.contains(x, y)):
            text += f"; latitude and longitude swapped? ({float(lon[0]):g},{float(lat[0]):g} lies on it)"
    return text
