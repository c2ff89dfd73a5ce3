"""Irrigation quality of a flown path: the paper's indicators and deposition, in one report.

:func:`evaluate_irrigation` is what ``agrifly plan`` (the ``irrigation`` object of
``summary.json``) and ``agrifly evaluate`` call.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import AgriflyInputError, as_floats, require_finite, require_positive, require_type
from ..flight.aircraft import FixedWing, require_swath
from ..terrain.base import Bounds, GaussianHills, Terrain, height_clamped, require_terrain
from .deposit import (COUNTING_MODES, PROFILES, SWATH_MODELS, CoverageGrid, coverage_counts, deposition, polygon_vertices,
                      nominal_rate_lpha, polygon_mask)
from .drift import Spectrum, drift_report, drifted_deposition, mass_balance, mean_landing_m, release_distances
from .indicators import deposition_stats, indicators
from .target import Field, parse_vertices


@dataclass(frozen=True)
class IrrigationSettings:
    """How a path's spraying is scored.

    Parameters
    ----------
    swath_m : float, optional
        Swath width (m); default the aircraft's (20 m).
    cell_m : float
        Grid cell size (m); default 1 m (a 200 x 200 grid on the preset maps).
    counting : {"passes", "samples"}
        See :mod:`agrifly.spray`; default ``passes``.
    c_ideal : float
        Ideal count of Eq. 8; cells counted more often are overlap. Default 1.
    swath_model : {"fixed", "cone"}
        ``fixed``: the swath is ``swath_m`` everywhere.  ``cone``: it grows linearly
        with height above ground, ``swath_m * agl / reference_agl_m`` (a spray cone
        whose width is ``swath_m`` at ``reference_agl_m``).
    reference_agl_m : float
        Height above ground at which the cone's width is ``swath_m`` (default 15 m).
    profile : {"gaussian", "trapezoid"}
        Cross-track deposit profile for the deposition figures.
    flow_lpm : float
        Boom flow (L/min); default 18, i.e. 10 L/ha at 15 m/s over a 20 m swath.
    underdose_fraction : float
        A cell is under-dosed below this fraction of the nominal rate (default 0.5).
    """

    swath_m: float | None = None
    cell_m: float = 1.0
    counting: str = "passes"
    c_ideal: float = 1.0
    swath_model: str = "fixed"
    reference_agl_m: float = 15.0
    profile: str = "gaussian"
    flow_lpm: float = 18.0
    underdose_fraction: float = 0.5

    def __post_init__(self):
        if self.swath_m is not None:
            require_swath("swath", self.swath_m)
        require_positive("cell size", self.cell_m)
        require_positive("reference_agl_m", self.reference_agl_m)
        if require_positive("flow_lpm", self.flow_lpm) > 2000:  # an agricultural aeroplane's pump gives ~1000 L/min
            raise AgriflyInputError(f"flow_lpm must be at most 2000 L/min, got {self.flow_lpm:g}")
        c = float(require_finite("c_ideal", self.c_ideal))
        if c < 0:
            raise AgriflyInputError(f"c_ideal must be >= 0, got {c:g}")
        u = float(require_finite("underdose_fraction", self.underdose_fraction))
        if not 0 <= u <= 1:
            raise AgriflyInputError(f"underdose_fraction must lie in [0, 1], got {u:g}")
        if self.swath_m is not None:
            self.check_resolves(self.swath_m)
        for name, value, allowed in (("counting", self.counting, COUNTING_MODES),
                                     ("swath_model", self.swath_model, SWATH_MODELS),
                                     ("profile", self.profile, PROFILES)):
            if value not in allowed:
                raise AgriflyInputError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
        as_floats(self, "swath_m", "cell_m", "c_ideal", "reference_agl_m", "flow_lpm", "underdose_fraction")

    def check_resolves(self, swath_m: float) -> None:
        """Refuse a cell wider than half the swath ``swath_m`` (m): coarser, a pass may cover no cell's centre and
        count nothing (a 150 m cell had scored a 20 m swath's coverage 0.0 on map1, its true share 0.08)."""
        if self.cell_m > 0.5 * swath_m:
            raise AgriflyInputError(f"the grid cell {self.cell_m:g} m is wider than half the {swath_m:g} m swath: a "
                                    "pass could cover no cell's centre; use a cell of at most half the swath")


def target_mask(grid: CoverageGrid, polygon=None, mask=None) -> np.ndarray | None:
    """The target cells: a simple polygon (vertices ``(K, 2)`` in m), a boolean ``(ny, nx)`` mask, or None (all)."""
    if polygon is not None and mask is not None:
        raise AgriflyInputError("give a target polygon or a target mask, not both")
    if polygon is not None:
        from shapely.geometry import Polygon  # lazy: shapely, as the field's geometry

        m = polygon_mask(grid, polygon)  # refuses what is not (K >= 3, 2) finite numbers
        Field.from_polygons([Polygon(np.asarray(polygon, float))], "the target polygon")  # and a self-crossing one
    elif mask is not None:
        m = np.asarray(mask, dtype=bool)
        if m.shape != grid.shape:
            raise AgriflyInputError(f"the target mask must have the grid's shape {grid.shape}, got {m.shape}")
    else:
        return None
    if not m.any():
        raise AgriflyInputError("the target area holds no grid cell")
    return m


def swath_along(path: np.ndarray, terrain: Terrain, settings: IrrigationSettings, aircraft: FixedWing) -> np.ndarray:
    """Swath width at each sample (m), shape (M,)."""
    width = settings.swath_m if settings.swath_m is not None else aircraft.swath_m
    if settings.swath_model == "fixed":
        return np.full(path.shape[0], width)
    agl = path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
    return width * np.maximum(agl, 0.0) / settings.reference_agl_m


GRID_EXTENTS = ("auto", "map", "corridor")


def grid_bounds(path: np.ndarray, terrain: Terrain, swath: np.ndarray, cell_m: float, polygon=None,
                extent: str = "auto") -> tuple[Bounds, str]:
    """The area the coverage and deposition grids span, and what it is.

    * a target polygon: its bounding box (within the terrain) — ``"target polygon"``;
    * ``extent="map"``, or ``"auto"`` on an analytic map (the preset Gaussian hills,
      whose coverage rate the paper defines over the whole 200 m x 200 m map): the
      terrain's bounds — ``"map"``;
    * otherwise (``"corridor"``, or ``"auto"`` on a DEM): the path's bounding box grown
      by half the widest swath and a cell — ``"swath corridor"``, so that the grid's
      cost follows the route and not the elevation model.
    """
    b = terrain.bounds
    if polygon is not None:
        v = polygon_vertices(polygon)
        lo, hi, what = v.min(axis=0), v.max(axis=0), "target polygon"
    elif extent == "map" or (extent == "auto" and isinstance(terrain, GaussianHills)):
        return b, "map"
    else:  # "auto" on a DEM, or "corridor" (evaluate_irrigation refused any other)
        grow = 0.5 * float(np.max(swath)) + cell_m
        lo, hi, what = path[:, :2].min(axis=0) - grow, path[:, :2].max(axis=0) + grow, "swath corridor"
    lo = np.maximum(lo, (b.xmin, b.ymin))
    hi = np.minimum(hi, (b.xmax, b.ymax))
    if not (hi[0] - lo[0] > 0 and hi[1] - lo[1] > 0):
        raise AgriflyInputError(f"the {what} does not overlap the terrain")
    return Bounds(float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])), what


def sprayed_samples(path: np.ndarray, swath: np.ndarray, spray) -> tuple[np.ndarray, np.ndarray]:
    """The samples and per-sample swath of a path whose sprayer is off on some segments.

    The spray and deposit kernels give a segment the mean swath of its two samples; so that a
    segment with the sprayer off sprays nothing and one with it on sprays the whole swath,
    each sample where the sprayer changes is doubled (a zero-length segment between), the
    first copy with the swath of the segment before it, the second with the one after.

    Parameters
    ----------
    path : ndarray, shape (M, 3)
    swath : ndarray, shape (M,)
        The swath (m) where the sprayer is on.
    spray : array_like of bool, shape (M,)
        The sprayer's state on the segment from each sample (the last is ignored).
    """
    given = np.asarray(spray)
    if given.dtype.kind not in "biuf" or not np.isin(given, (0, 1)).all():  # ["no", "no"] had been read as on
        raise AgriflyInputError(f"the sprayer states must be True/False or 1/0, got {given.dtype.name} values")
    on = given.astype(bool)
    if on.shape != (len(path),):
        raise AgriflyInputError(f"the sprayer states must be one per sample ({len(path)}), got shape {on.shape}")
    on[-1] = on[-2] if len(on) > 1 else on[-1]
    before = np.concatenate([[on[0]], on[:-1]])  # the state of the segment ending at each sample
    doubled = on != before
    idx = np.repeat(np.arange(len(path)), np.where(doubled, 2, 1))
    first = np.concatenate([[True], idx[1:] != idx[:-1]])  # the first copy of each sample
    state = np.where(first & doubled[idx], before[idx], on[idx])
    return path[idx], np.where(state, swath[idx], 0.0)


def evaluate_irrigation(path, terrain: Terrain, aircraft: FixedWing | None = None,
                        settings: IrrigationSettings | None = None, polygon=None, mask=None,
                        return_grids: bool = False, with_deposition: bool = True, extent: str = "auto",
                        wind=None, spectrum=None, spray=None, grid: CoverageGrid | None = None,
                        count_landed: bool = False, weather=None):
    """The ``irrigation`` report of one sampled path.

    Parameters
    ----------
    path : array_like, shape (M, 3)
        Samples ``x, y, z`` (m), z above the terrain datum.
    terrain : Terrain
        Gives the height above ground and bounds the grid (:func:`grid_bounds`).
    aircraft : FixedWing, optional
        Airspeed and default swath.
    settings : IrrigationSettings, optional
    polygon, mask : optional
        Target crop area (see :func:`target_mask`): a simple polygon, ``(K, 2)`` vertices in m or
        ``"X1,Y1;X2,Y2;..."``, or a mask; default every cell of the grid.
        A mask must have the shape of the grid over the whole terrain.
    return_grids : bool
        Also return ``(grid, counts, dose, target)`` for plotting.
    with_deposition : bool
        Compute the deposition figures (the costlier part); without them the report
        has no ``deposition`` entry and ``dose`` is None.
    extent : {"auto", "map", "corridor"}
        What the grid spans without a polygon (:func:`grid_bounds`).
    wind : agrifly.spray.drift.Wind, optional
        Drift the deposit (:mod:`agrifly.spray.drift`); the report gains ``drift`` (mass
        balance, mean and 90th-percentile drift distance, liquid outside the target).
        The counts (coverage, overlap, uniformity) stay the still-air footprint's, unless ``count_landed``.
    spectrum : agrifly.spray.drift.Spectrum, optional
        The droplet spectrum (default medium, VMD 275 um); one given in still air is warned of.
    weather : agrifly.spray.drift.Weather, optional
        The wind and the spectrum of a mission's weather instead, which warned of a spectrum in still air
        when it was made (once: the command line had printed the warning twice).
    spray : array_like of bool, shape (M,), optional
        The sprayer's state on the segment from each sample (default on everywhere): a flown
        track with its pump log (:func:`sprayed_samples`).
    grid : CoverageGrid, optional
        The grid to score on (default chosen by ``polygon`` and ``extent``), so that two paths
        can be scored alike; ``mask`` then has this grid's shape.
    count_landed : bool
        Under ``wind``, count each pass where its spray lands: every sample moved downwind by the mean
        drift of its droplet classes, as a cover mission's evaluation counts its lanes
        (:func:`~agrifly.spray.drift.drifted_passes`), so that the flown and planned spray of a cover are
        scored as its own evaluation scores them.

    Returns
    -------
    dict
        ``coverage_rate``, ``overlap_ratio``, ``uniformity``, ``counting``, ``swath_m``,
        ``cell_m``, ``c_ideal``, ``swath_model``, ``target_cells``, ``covered_cells``,
        ``grid`` {``spans``, ``bounds_m`` [xmin, ymin, xmax, ymax], ``cells`` [nx, ny]}
        and ``deposition`` {``profile``, ``flow_lpm``, ``nominal_lpha``, ``mean_lpha``,
        ``cv``, ``cu``, ``underdosed_share``, ``underdose_threshold_lpha``}.
    """
    aircraft = aircraft or FixedWing()
    settings = settings or IrrigationSettings()
    require_terrain(terrain)
    require_type("aircraft", aircraft, FixedWing)
    require_type("settings", settings, IrrigationSettings)
    settings.check_resolves(settings.swath_m if settings.swath_m is not None else aircraft.swath_m)
    path = require_finite("path", path)
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 2:
        raise AgriflyInputError(f"a path needs at least two x,y,z samples, got shape {path.shape}")
    if np.all(path == path[0]):  # one point repeated: every figure 0, as if it were a result (export refuses it)
        raise AgriflyInputError("a path needs at least two distinct samples, got one point repeated")
    inside = terrain.bounds.reached(path[:, 0], path[:, 1], "the path")  # had scored coverage 0.0, as if a result
    given = None if spray is None else np.asarray(spray)
    usable = given is not None and given.shape == inside.shape and given.dtype.kind in "biuf"  # else refused below
    off = ~inside & (given != 0) if usable else ~inside
    if off.any():  # the grid ends with the terrain: the spray released beyond it is not counted
        b = terrain.bounds
        warnings.warn(f"{int(off.sum())} of {len(path)} samples of the path spray off the terrain (x in "
                      f"[{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}]): their spray is not counted")
    if extent not in GRID_EXTENTS:
        raise AgriflyInputError(f"extent must be one of {', '.join(GRID_EXTENTS)}, got {extent!r}")
    if isinstance(polygon, str):  # the command line's form
        polygon = parse_vertices(polygon, "the target polygon")
    swath = swath_along(path, terrain, settings, aircraft)
    sprayed = None  # the sprayer's state on the segment from each sample of ``path`` (None: on throughout)
    if spray is not None:
        path, swath = sprayed_samples(path, swath, spray)
        sprayed = np.append((swath[:-1] > 0) & (swath[1:] > 0), False)
    if grid is not None:
        bounds, spans = grid.bounds, "given grid"
    elif mask is not None:
        bounds, spans = terrain.bounds, "map"
    else:
        bounds, spans = grid_bounds(path, terrain, swath, settings.cell_m, polygon, extent)
    grid = grid or CoverageGrid(bounds, settings.cell_m)
    target = target_mask(grid, polygon, mask)
    if weather is not None and (wind is not None or spectrum is not None):
        raise AgriflyInputError("give a weather or a wind and a spectrum, not both")
    wind, spectrum, given = (weather.wind, weather.spectrum, False) if weather is not None else (wind, spectrum, True)
    windy = wind is not None and wind.speed_mps > 0
    if given and spectrum is not None and spectrum != Spectrum() and not windy:  # as Weather says: nothing is ignored
        warnings.warn(f"the droplet spectrum (VMD {spectrum.vmd_um:g} um) does nothing in still air: droplets drift "
                      "only in a wind")
    spectrum = spectrum or Spectrum()
    dist = release_distances(path, terrain, wind, spectrum) if windy and (count_landed or with_deposition) else None
    counted = path
    if windy and count_landed:  # each sample where its spray lands, as drifted_passes counts a cover's lanes
        counted = path.copy()
        counted[:, :2] += mean_landing_m(dist)[:, None] * np.asarray(wind.toward, float)
    counts = coverage_counts(counted, grid, swath, settings.counting)
    width = settings.swath_m if settings.swath_m is not None else aircraft.swath_m
    # the paper's CR and OR are shares of the target area: on a corridor grid, the terrain's
    # cells beyond it are target cells no pass reaches
    beyond = math.prod(CoverageGrid.shape_over(terrain.bounds, grid.cell_m)) - grid.nx * grid.ny \
        if spans == "swath corridor" else 0
    report = indicators(counts, target, settings.c_ideal, unsprayed_cells=beyond)
    what = {"target polygon": "the target polygon", "map": "the map", "given grid": "the given grid",
            "swath corridor": "the terrain read (gridded only along the path's swath corridor)"}[spans]
    report.update(counting=settings.counting, swath_m=width, swath_model=settings.swath_model,
                  cell_m=settings.cell_m, c_ideal=settings.c_ideal,
                  target={"area": what, "cells": report["target_cells"],
                          "area_m2": report["target_cells"] * settings.cell_m ** 2,
                          "counting": "CR, OR: shares of these cells; U over the cells sprayed at least once; "
                                      "deposit statistics over the gridded cells"},
                  grid={"spans": spans, "bounds_m": [bounds.xmin, bounds.ymin, bounds.xmax, bounds.ymax],
                        "cells": [grid.nx, grid.ny]})
    dose = None
    if with_deposition:
        nominal = nominal_rate_lpha(settings.flow_lpm, aircraft.airspeed_mps, width)
        if wind is None:
            dose = deposition(path, grid, swath, settings.flow_lpm, aircraft.airspeed_mps, settings.profile)
        else:
            dose, fig = drifted_deposition(path, grid, swath, settings.flow_lpm, aircraft.airspeed_mps, terrain, wind,
                                           spectrum, settings.profile, spray=sprayed, distances=dist)
            seconds = fig["spray_s"]  # spraying, over the ground: a headwind's lanes take longer and release more
            report["drift"] = {"wind": wind.to_dict(), "spectrum": spectrum.to_dict(),
                               **drift_report(fig["distances"], sprayed),
                               **mass_balance(dose, grid, target, settings.flow_lpm / 60.0 * seconds,
                                              fig["carried_off_share"], nominal * settings.underdose_fraction)}
        report["deposition"] = {"profile": settings.profile, "flow_lpm": settings.flow_lpm, "nominal_lpha": nominal,
                                **deposition_stats(dose, target, nominal, settings.underdose_fraction)}
    if return_grids:
        return report, (grid, counts, dose, target)
    return report
