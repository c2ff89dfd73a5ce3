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
    touchdown, where it stops applying): the boundary of :class:`~agrifly.flightplan.ends.EndLine`,
    the rule the plan's take-off and landing checks and the simulated flight's verdict share."""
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
        :data:`EDGE_REACH_M`): the aircraft's cross-track allowance
        (:attr:`~agrifly.flight.aircraft.FixedWing.cross_track_m`), so that the surface at a point
        is the highest node of every cell within that distance of it along either axis (a square
        round it).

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
        self.reach_m = EDGE_REACH_M if reach_m is None else max(float(reach_m), EDGE_REACH_M)
        self.name = f"{terrain.name} (cell maxima)"

    def at_point(self) -> "CellMaxima":
        """The same surface without the cross-track reach (the :data:`EDGE_REACH_M` of an edge only):
        what a point itself stands over, by which a flown position is judged."""
        out = object.__new__(CellMaxima)
        out.__dict__.update(self.__dict__, reach_m=EDGE_REACH_M)
        return out

    def _ranges(self, xa, ya, xb, yb):
        """Index ranges ``(i0, i1, j0, j1)`` of the cells meeting each box ``[xa, xb] x [ya, yb]`` widened
        by the reach, clipped to the grid."""
        ny, nx = self._z.shape
        (ox, oy), (cx, cy), r = self.origin, self.cells, self.reach_m
        i0, i1 = (np.clip(np.floor((v - ox) / cx).astype(np.intp), 0, nx - 1) for v in (xa - r, xb + r))
        j0, j1 = (np.clip(np.floor((v - oy) / cy).astype(np.intp), 0, ny - 1) for v in (ya - r, yb + r))
        return i0, i1, j0, j1

    def _block_max(self, i0, i1, j0, j1) -> np.ndarray:
        """The highest node of the cells ``i0..i1`` x ``j0..j1`` (inclusive) of each entry."""
        z = self._z[j0, i0]
        for di in range(int(np.max(i1 - i0, initial=0)) + 1):
            for dj in range(int(np.max(j1 - j0, initial=0)) + 1):
                if di or dj:  # a range shorter than the longest reads its last cell again: harmless
                    z = np.maximum(z, self._z[np.minimum(j0 + dj, j1), np.minimum(i0 + di, i1)])
        return z

    def height_unchecked(self, x, y) -> np.ndarray:
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        i0, i1, j0, j1 = self._ranges(x, y, x, y)
        z = np.array(self._z[j0, i0])
        near = (i1 != i0) | (j1 != j0)
        if near.any():  # only points within the reach of an edge or a node look at the cells beyond it
            z[near] = self._block_max(i0[near], i1[near], j0[near], j1[near])
        return z

    height = height_unchecked

    def over_segments(self, x, y) -> np.ndarray:
        """The highest node of every cell each segment between consecutive samples may cross, or pass
        within the reach of.

        Parameters
        ----------
        x, y : ndarray, shape (..., M)
            Samples of tracks (m), ``M >= 2``.

        Returns
        -------
        ndarray, shape (..., M - 1)

        Notes
        -----
        Each segment is cut into pieces no longer than a cell along either axis, and each piece's
        bounding box, widened by the reach, is read whole: every cell it meets.  The result is
        never below the cells the segment crosses or passes within the reach of (the probes of the
        check, 1 m apart, see a subset of them), above them only where a piece's box reaches a
        cell corner the piece itself does not come near.
        """
        return self.over_segment_groups([(x, y)])[0]

    def over_segment_groups(self, groups) -> list[np.ndarray]:
        """:meth:`over_segments` of each ``(x, y)`` of ``groups``, the cells read once for all (the same values)."""
        boxes = [self._piece_boxes(np.asarray(x, dtype=float), np.asarray(y, dtype=float)) for x, y in groups]
        flat = [np.concatenate([b[k].reshape(-1) for b in boxes]) for k in range(4)]
        z = self._block_max(*self._ranges(*flat)) if flat[0].size else flat[0]
        out, at = [], 0
        for b in boxes:
            n = b[0].size
            out.append(np.max(z[at:at + n].reshape(b[0].shape), axis=-2) if n else
                       np.empty(b[0].shape[:-2] + b[0].shape[-1:]))
            at += n
        return out

    def _piece_boxes(self, x, y):
        """``(x0, y0, x1, y1)``, each ``(..., pieces, M - 1)``: the bounding boxes of the pieces, no longer than a
        cell along either axis, of every segment (clipped to the grid)."""
        dx, dy = np.diff(x, axis=-1), np.diff(y, axis=-1)
        if dx.size == 0:
            return (np.empty(dx.shape[:-1] + (1,) + dx.shape[-1:]),) * 4
        pieces = max(1, int(np.ceil(max(np.max(np.abs(dx)) / self.cells[0], np.max(np.abs(dy)) / self.cells[1]))))
        t = np.linspace(0.0, 1.0, pieces + 1)[:, None]
        px = x[..., None, :-1] + t * dx[..., None, :]  # (..., pieces + 1, M - 1)
        py = y[..., None, :-1] + t * dy[..., None, :]
        b = self.bounds
        px, py = np.clip(px, b.xmin, b.xmax), np.clip(py, b.ymin, b.ymax)
        x0, x1 = np.minimum(px[..., :-1, :], px[..., 1:, :]), np.maximum(px[..., :-1, :], px[..., 1:, :])
        y0, y1 = np.minimum(py[..., :-1, :], py[..., 1:, :]), np.maximum(py[..., :-1, :], py[..., 1:, :])
        return x0, y0, x1, y1


def cell_maximum_surface(terrain, cross_track_m: float = 0.0) -> CellMaxima:
    """The cell-maximum surface of a grid terrain (module docstring), each point reaching the cells
    within ``cross_track_m`` of it (the aircraft's cross-track allowance)."""
    return CellMaxima(terrain, reach_m=cross_track_m)


def is_coarse(terrain, swath_m: float) -> bool:
    return isinstance(terrain, GridTerrain) and max(terrain.cells) > COARSE_CELL_FACTOR * swath_m
