"""The height kept above the ground, and what it is made of: clearance, DEM accuracy, canopy, coarse cells.

The aircraft keeps ``min_clearance + DEM accuracy + canopy`` above the ground
(:class:`Margin`): the vertical error of the elevation model at 90 % (by default what the
file says, else a figure for its cell size, :func:`default_accuracy`), and the height of
the crop or trees standing on the ground.  The planner and every clearance check use the
sum; reports show each part (:meth:`Margin.describe`).

Coarse cells.  A DEM cell larger than the swath can hold a crest that the bilinear
surface cuts off between nodes.  On such DEMs (cells over :data:`COARSE_CELL_FACTOR`
swaths) clearance is also kept above the cell's corner maximum (:class:`CellMaxima`:
the highest of the four nodes of the cell holding the point), not only above the
bilinear surface.  It is the highest ground the DEM's nodes give the cell; ground higher
than every node (a crest between them) is what the DEM accuracy margin is for.
Heights above ground and the spraying band are still measured from the bilinear surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import AgriflyInputError, require_finite
from ..terrain.base import GridTerrain

#: A DEM cell larger than this many swaths counts as coarse (its maximum surface is then cleared too).
COARSE_CELL_FACTOR = 1.0
#: Default vertical accuracy (m at 90 %) by cell size (m), for files that do not say theirs.
#: <= 2 m: airborne lidar (USGS 3DEP quality level 2: RMSEz 10 cm, taken with a wide margin);
#: <= 12 m: national photogrammetric DEMs (3DEP 1/3 arc-second, RMSE 1.55 m, x 1.645 at 90 %);
#: coarser: the SRTM specification, 16 m absolute at 90 % (1 and 3 arc-seconds alike).
ACCURACY_BY_CELL_M = ((2.0, 0.5, "lidar-class cells (<= 2 m)"),
                      (12.0, 3.0, "national photogrammetric DEM class (cells <= 12 m)"),
                      (math.inf, 16.0, "SRTM class (cells > 12 m): its specification, 16 m at 90 %"))
#: GeoTIFF metadata keys read as the vertical accuracy (m), case-insensitive, first found.
ACCURACY_TAGS = ("VERTICAL_ACCURACY", "VERTICAL_ACCURACY_M", "ACCURACY_LE90", "LE90", "VERTICAL_ERROR_90")


@dataclass(frozen=True)
class Margin:
    """The height kept above the ground, in parts (m).

    ``total_m = min_clearance_m + dem_accuracy_m + canopy_m + tracking_m``: what every path
    keeps.  ``floor_m``, the total without the tracking allowance, is what a flown path must
    never go below: the allowance is the autopilot's to use (its height error against the plan).
    """

    min_clearance_m: float
    dem_accuracy_m: float = 0.0
    accuracy_source: str = "exact (analytic terrain)"
    canopy_m: float = 0.0
    tracking_m: float = 0.0

    def __post_init__(self):
        for name in ("min_clearance_m", "dem_accuracy_m", "canopy_m", "tracking_m"):
            v = float(require_finite(name, getattr(self, name)))
            if v < 0:
                raise AgriflyInputError(f"{name.replace('_m', '').replace('_', ' ')} must be >= 0 m, got {v:g}")

    @property
    def floor_m(self) -> float:
        """The least height above the ground (and obstacles) a flight may reach: clearance, DEM accuracy, canopy."""
        return self.min_clearance_m + self.dem_accuracy_m + self.canopy_m

    @property
    def total_m(self) -> float:
        return self.floor_m + self.tracking_m

    def to_dict(self) -> dict:
        return {"min_clearance_m": self.min_clearance_m, "dem_accuracy_m": self.dem_accuracy_m,
                "dem_accuracy_source": self.accuracy_source, "canopy_m": self.canopy_m,
                **({"tracking_m": self.tracking_m, "floor_m": self.floor_m} if self.tracking_m else {}),
                "total_m": self.total_m}

    def describe(self, source: bool = True) -> str:
        """``5 m clearance + 16 m DEM accuracy (its source) + 0 m canopy``."""
        where = f" ({self.accuracy_source})" if source else ""
        tracking = f" + {self.tracking_m:g} m for the autopilot's tracking" if self.tracking_m else ""
        return (f"{self.min_clearance_m:g} m clearance + {self.dem_accuracy_m:g} m DEM accuracy{where} + "
                f"{self.canopy_m:g} m canopy{tracking}")

    def band_warning(self, spray_agl_min_m: float, spray_agl_max_m: float) -> str:
        """One line when the spraying band lies (partly) below the margin, else ``""``."""
        if self.total_m <= spray_agl_min_m:
            return ""
        parts = self.describe(source=False)
        if self.total_m >= spray_agl_max_m:
            return (f"the spraying band {spray_agl_min_m:g}-{spray_agl_max_m:g} m lies below the safety margin "
                    f"{self.total_m:g} m ({parts}): nothing can be sprayed inside it")
        return (f"the spraying band {spray_agl_min_m:g}-{spray_agl_max_m:g} m starts below the safety margin "
                f"{self.total_m:g} m ({parts}): only {self.total_m:g}-{spray_agl_max_m:g} m is usable")


def default_accuracy(terrain, tags: dict | None = None) -> tuple[float, str]:
    """The vertical accuracy (m at 90 %) to assume for a terrain, and where it comes from."""
    for key, value in (tags or {}).items():
        if str(key).upper() in ACCURACY_TAGS:
            try:
                v = float(str(value).split()[0])
            except (ValueError, IndexError):
                continue
            if math.isfinite(v) and v >= 0:
                return v, f"file metadata ({key})"
    if not isinstance(terrain, GridTerrain):
        return 0.0, "exact (analytic terrain)"
    cell = max(terrain.cells)
    for limit, value, what in ACCURACY_BY_CELL_M:
        if cell <= limit:
            return value, f"default for {cell:.0f} m cells: {what}"
    raise AssertionError("unreachable")  # pragma: no cover


def first_clear(clearance, margin_m: float) -> int | None:
    """Index of the first sample at least ``margin_m`` (less 1e-9 m) clear, or None: where the
    margin starts to apply to a take-off climbing out (and, on a landing read backwards from
    touchdown, where it stops applying) -- the one rule the plan's take-off and landing checks
    and the simulated flight's verdict share."""
    reached = np.flatnonzero(np.asarray(clearance, float) >= margin_m - 1e-9)
    return int(reached[0]) if reached.size else None


#: How close to a DEM cell's edge (m) a point touches the cell beyond it (:class:`CellMaxima`): far above
#: the rounding of coordinates (1e-12 degree is 1e-7 m), far below a cell.
EDGE_REACH_M = 1e-3


class CellMaxima:
    """The highest node of the DEM cells each point touches: piecewise constant per cell.

    Parameters
    ----------
    terrain : GridTerrain
    reach_m : float
        A point this close to a cell edge (m) touches the cell beyond it too (default
        :data:`EDGE_REACH_M`).

    Notes
    -----
    ``height(x, y)`` is the ``max`` of the four nodes of the cell that holds ``(x, y)``, so it
    is never below the bilinear surface there and catches a crest node the bilinear
    surface cuts off between nodes.  A point on an edge or a node (within ``reach_m``) takes
    the maximum over every cell it touches, so that a rounding change of its coordinates
    (``36.635`` against ``36.635000000000005`` degrees) never flips a verdict.
    """

    def __init__(self, terrain, reach_m: float | None = None):
        z = np.asarray(terrain.heights, dtype=float)
        self._z = np.maximum(np.maximum(z[:-1, :-1], z[:-1, 1:]), np.maximum(z[1:, :-1], z[1:, 1:]))
        self.origin, self.cells, self.bounds = terrain.origin, terrain.cells, terrain.bounds
        self.reach_m = EDGE_REACH_M if reach_m is None else float(reach_m)
        self.name = f"{terrain.name} (cell maxima)"

    def height_unchecked(self, x, y) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        ny, nx = self._z.shape
        fx, fy = (x - self.origin[0]) / self.cells[0], (y - self.origin[1]) / self.cells[1]
        i, j = np.floor(fx), np.floor(fy)
        rx, ry = self.reach_m / self.cells[0], self.reach_m / self.cells[1]
        ii, jj = np.clip(i.astype(np.intp), 0, nx - 1), np.clip(j.astype(np.intp), 0, ny - 1)
        z = np.asarray(self._z[jj, ii])
        near = (fx - i < rx) | (fx - i > 1.0 - rx) | (fy - j < ry) | (fy - j > 1.0 - ry)
        if near.any():  # rare: only points on an edge or a node look at the cells beyond it
            fx, fy = fx[near], fy[near]
            i0, i1 = (np.clip(np.floor(fx + d).astype(np.intp), 0, nx - 1) for d in (-rx, rx))
            j0, j1 = (np.clip(np.floor(fy + d).astype(np.intp), 0, ny - 1) for d in (-ry, ry))
            z[near] = np.maximum(np.maximum(self._z[j0, i0], self._z[j0, i1]),
                                 np.maximum(self._z[j1, i0], self._z[j1, i1]))
        return z

    height = height_unchecked

    def over_segments(self, x, y) -> np.ndarray:
        """The highest node of every cell each segment between consecutive samples may cross.

        Parameters
        ----------
        x, y : ndarray, shape (..., M)
            Samples of tracks (m), ``M >= 2``.

        Returns
        -------
        ndarray, shape (..., M - 1)

        Notes
        -----
        Each segment is cut into pieces no longer than a cell along either axis, so that a
        piece's bounding box spans at most two cells each way and the four cells at its corners
        are every cell it can touch.  The result is the maximum over those: never below the
        cells the segment crosses (the probes of the check, 1 m apart, see a subset of them),
        above them only where a piece passes near a cell corner it does not cross.
        """
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        dx, dy = np.diff(x, axis=-1), np.diff(y, axis=-1)
        if dx.size == 0:
            return np.empty(dx.shape)
        pieces = max(1, int(np.ceil(max(np.max(np.abs(dx)) / self.cells[0], np.max(np.abs(dy)) / self.cells[1]))))
        t = np.linspace(0.0, 1.0, pieces + 1)[:, None]
        px = x[..., None, :-1] + t * dx[..., None, :]  # (..., pieces + 1, M - 1)
        py = y[..., None, :-1] + t * dy[..., None, :]
        x0, x1 = np.minimum(px[..., :-1, :], px[..., 1:, :]), np.maximum(px[..., :-1, :], px[..., 1:, :])
        y0, y1 = np.minimum(py[..., :-1, :], py[..., 1:, :]), np.maximum(py[..., :-1, :], py[..., 1:, :])
        z = np.maximum(np.maximum(self._clamped(x0, y0), self._clamped(x0, y1)),
                       np.maximum(self._clamped(x1, y0), self._clamped(x1, y1)))
        return np.max(z, axis=-2)

    def _clamped(self, x, y) -> np.ndarray:
        b = self.bounds
        return self.height_unchecked(np.clip(x, b.xmin, b.xmax), np.clip(y, b.ymin, b.ymax))


def cell_maximum_surface(terrain) -> CellMaxima:
    """The cell-maximum surface of a grid terrain (module docstring)."""
    return CellMaxima(terrain)


def is_coarse(terrain, swath_m: float) -> bool:
    return isinstance(terrain, GridTerrain) and max(terrain.cells) > COARSE_CELL_FACTOR * swath_m
