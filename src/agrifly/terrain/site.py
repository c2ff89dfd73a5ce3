"""Where a mission flies: a terrain, its place on Earth, and the file it was read from.

Two steps, so that what a mission needs from the terrain is known before the heights are
read: :func:`open_source` picks a preset map or opens a DEM file (its extent and
georeference, no heights), and :meth:`SiteSource.load` reads the part the mission needs
(a window, or the neighbourhood of the points it must hold) as a :class:`Site`.  A caller
can place geographic input on the terrain (:meth:`SiteSource.local_xy`) between the two.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import AgriflyInputError
from .base import Terrain
from .dem import open_dem
from .geo import DEFAULT_ORIGIN, GeoReference, latlon_text, outside_hint
from .presets import MAP_BOUNDS, get_map

#: How far around a mission's points (end points, a field, a path's samples) a DEM is read (m).
DEFAULT_READ_MARGIN_M = 1000.0


class GeoPoint(NamedTuple):
    """A point given in degrees with its height above the ground (m), placed on the terrain once it
    is read (:meth:`Site.place`); a local point is an ``(x, y, z)`` tuple, z above the datum."""

    lat: float
    lon: float
    agl: float


@dataclass(frozen=True)
class Site:
    """The terrain a mission is planned over.

    Attributes
    ----------
    terrain : Terrain
    geo : GeoReference or ProjectedReference or None
        Where the local frame lies on Earth (None: a DEM without a CRS).
    name : str
        Shown in reports: the preset's name or the DEM file's.
    dem_file : str
        Absolute path of the DEM read ("" for a preset map or a terrain given in code).
    tags : dict
        The DEM file's metadata (a vertical accuracy it states, :mod:`agrifly.flight.margin`).
    preset : bool
        A preset map (:mod:`agrifly.terrain.presets`): its default end points apply.
    dem_grid : tuple
        A ``.npy``/``.npz`` DEM's cell size and first node as read, ``(cx, cy, x0, y0)`` in its own units
        (those a bare ``.npy`` was given): what reading it again needs (``agrifly view``); else ``()``.
    """

    terrain: Terrain
    geo: object = None
    name: str = ""
    dem_file: str = ""
    tags: dict = field(default_factory=dict)
    preset: bool = False
    dem_grid: tuple = ()

    @classmethod
    def of(cls, terrain, geo=None, name: str = "") -> "Site":
        """A site from a preset map's name or a :class:`~agrifly.terrain.base.Terrain` (the
        keyword API); preset maps lie at :data:`~agrifly.terrain.geo.DEFAULT_ORIGIN` unless
        ``geo`` says otherwise."""
        if isinstance(terrain, Site):
            return terrain
        if isinstance(terrain, str):
            return cls(get_map(terrain), geo or GeoReference(*DEFAULT_ORIGIN), name or terrain, preset=True)
        if not hasattr(terrain, "height") or not hasattr(terrain, "bounds"):
            raise AgriflyInputError(f"terrain must be a map name or a Terrain, got {terrain!r}")
        return cls(terrain, geo, name or getattr(terrain, "name", ""))

    @property
    def bounds(self):
        return self.terrain.bounds

    def point(self, lat: float, lon: float, agl: float, label: str = "the point") -> tuple[float, float, float]:
        """Local ``(x, y, z)`` of a point given in degrees with a height above ground (m)."""
        if self.geo is None:
            raise AgriflyInputError(f"{label} needs a georeferenced terrain (this one has no geographic reference)")
        x, y = self.geo.from_geo(lat, lon)
        if not bool(self.terrain.bounds.contains(x, y)):
            raise AgriflyInputError(f"{label} {lat:g},{lon:g} is outside the terrain (local x {float(x):.1f}, "
                                    f"y {float(y):.1f} m){outside_hint(self.geo, self.terrain.bounds, lat, lon)}")
        return float(x), float(y), float(self.terrain.height(x, y)) + float(agl)

    def place(self, point, label: str = "the point") -> tuple[float, float, float]:
        """Local ``(x, y, z)`` of a local point (as it is) or a :class:`GeoPoint`."""
        return self.point(*point, label) if isinstance(point, GeoPoint) else tuple(float(v) for v in point)


@dataclass(frozen=True)
class SiteSource:
    """A terrain chosen but not read yet: a preset map, or an opened DEM file (:func:`open_source`)."""

    preset_name: str = ""
    dem: object = None  # agrifly.terrain.dem.DEMFile
    origin: tuple | None = None  # a preset map's (lat, lon[, alt])

    @property
    def geo(self):
        if self.dem is not None:
            return self.dem.geo
        return GeoReference(*(self.origin or DEFAULT_ORIGIN))

    @property
    def bounds(self):
        if self.dem is not None:
            return self.dem.bounds
        return MAP_BOUNDS

    def local_xy(self, lat: float, lon: float, label: str) -> tuple[float, float]:
        """Local metres of a point in degrees (refused when the terrain has no CRS)."""
        if self.geo is None:
            raise AgriflyInputError(f"{label} needs a georeferenced terrain (this DEM has no CRS)")
        x, y = self.geo.from_geo(lat, lon)
        return float(x), float(y)

    def xy(self, point, label: str) -> tuple[float, float]:
        """Local ``(x, y)`` of a local point or a :class:`GeoPoint`, before the terrain is read."""
        return self.local_xy(point.lat, point.lon, label) if isinstance(point, GeoPoint) else tuple(point[:2])

    def load(self, window=None, window_geo=None, around=None, margin_m: float | None = None) -> Site:
        """Read the terrain as a :class:`Site`.

        Parameters
        ----------
        window : (xmin, ymin, xmax, ymax), optional
            Read only this part of a DEM, local metres of its whole grid
            (:class:`~agrifly.terrain.dem.DEMFile`).
        window_geo : (lat1, lon1, lat2, lon2), optional
            The same as two opposite corners in degrees.
        around : list of (label, (x, y)), optional
            Without a window, read the DEM ``margin_m`` around these points (each must lie
            on the DEM); None or fewer than one point: the whole file.
        margin_m : float, optional
            Default :data:`DEFAULT_READ_MARGIN_M`.
        """
        if self.dem is None:
            if window is not None or window_geo is not None or margin_m is not None:
                raise AgriflyInputError("a read window or margin applies to a DEM, not to a preset map")
            name = self.preset_name or "map1"
            return Site(get_map(name), GeoReference(*(self.origin or DEFAULT_ORIGIN)), name, preset=True)
        dem = self.dem
        if window is not None and window_geo is not None:
            raise AgriflyInputError("give a read window in metres or in degrees, not both")
        if window_geo is not None:
            lat1, lon1, lat2, lon2 = window_geo
            if dem.geo is None:
                raise AgriflyInputError("a window in degrees needs a georeferenced DEM (this one has no CRS)")
            if lat1 == lat2 or lon1 == lon2:  # refused below in metres the user never gave
                raise AgriflyInputError(f"a window in degrees is two opposite corners LAT1,LON1,LAT2,LON2 with "
                                        f"LAT1 != LAT2 and LON1 != LON2, got {lat1},{lon1},{lat2},{lon2}")
            x1, y1 = dem.geo.from_geo(lat1, lon1)
            x2, y2 = dem.geo.from_geo(lat2, lon2)
            window = (min(float(x1), float(x2)), min(float(y1), float(y2)),
                      max(float(x1), float(x2)), max(float(y1), float(y2)))
            b = dem.bounds
            if not (b.contains(window[0], window[1]) and b.contains(window[2], window[3])):
                (s_, w_), (n_, e_) = dem.geo.to_geo(b.xmin, b.ymin), dem.geo.to_geo(b.xmax, b.ymax)
                raise AgriflyInputError(f"the window {lat1},{lon1} to {lat2},{lon2} reaches beyond the DEM, "
                                        f"which spans latitude {s_:.5f} to {n_:.5f} and longitude {w_:.5f} to {e_:.5f}")
        elif window is None and around:
            b = dem.bounds
            for label, p in around:
                if not bool(b.contains(*p)):
                    at = f", {latlon_text(dem.geo, *p)}" if dem.geo is not None else ""
                    lat, lon = dem.geo.to_geo(*p) if dem.geo is not None else (0.0, 0.0)
                    raise AgriflyInputError(f"{label} lies outside the DEM (local x {p[0]:.1f}, y {p[1]:.1f} m{at}; "
                                            f"x in [{b.xmin:.1f}, {b.xmax:.1f}], y in [{b.ymin:.1f}, {b.ymax:.1f}]"
                                            f"{outside_hint(dem.geo, b, lat, lon)})")
            window = dem.window_around([p for _, p in around],
                                       DEFAULT_READ_MARGIN_M if margin_m is None else margin_m)
        loaded = dem.load(window)
        r = dem.raster
        grid = (r.cx, r.cy, r.x0, r.y0) if dem.source.lower().endswith((".npy", ".npz")) else ()
        return Site(loaded.terrain, loaded.geo, loaded.terrain.name, os.path.abspath(dem.source), loaded.tags,
                    dem_grid=tuple(float(v) for v in grid))


def open_source(map_name: str | None = None, dem: str | os.PathLike | None = None, *, dem_cell=None,
                dem_origin=None, origin=None) -> SiteSource:
    """A preset map (``map_name``, default ``map1``; ``origin`` places it on Earth) or an opened DEM."""
    if dem is not None and map_name is not None:
        raise AgriflyInputError("give a preset map or a DEM, not both")
    if dem is None:
        if dem_cell is not None or dem_origin is not None:
            raise AgriflyInputError("a DEM's cell size and origin apply to a DEM only")
        get_map(map_name or "map1")  # an unknown name is refused here, before anything is read
        return SiteSource(preset_name=map_name or "map1", origin=None if origin is None else tuple(origin))
    if origin is not None:
        raise AgriflyInputError("an origin places a preset map; a DEM carries its own georeference")
    return SiteSource(dem=open_dem(dem, cell=dem_cell, origin=dem_origin))


def samples_inside(source: SiteSource, path: np.ndarray, label: str) -> list:
    """``around`` for :meth:`SiteSource.load` of a path: the corners of its samples on the DEM (the
    samples off it are refused or reported by whoever flies the path); a path with no sample on it is
    refused, naming the terrain's extent."""
    inside = source.bounds.reached(path[:, 0], path[:, 1], f"the path in {label!r}", "map")
    xy = path[inside, :2]
    return [(label, tuple(float(v) for v in xy.min(axis=0))), (label, tuple(float(v) for v in xy.max(axis=0)))]
