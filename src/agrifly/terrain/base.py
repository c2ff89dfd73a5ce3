"""Terrain models: Gaussian hills (Eq. 1) and gridded heights with bilinear interpolation.

Coordinates are metres in a local east (x) / north (y) frame; heights are metres
above the terrain's datum.  Every terrain offers ``height(x, y)`` over arrays of any
(broadcastable) shape and its ``bounds``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from ..errors import AgriflyInputError, OutsideTerrainError, require_finite, require_positive


@dataclass(frozen=True)
class Bounds:
    """Axis-aligned rectangle ``[xmin, xmax] x [ymin, ymax]`` in metres."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    def __post_init__(self):
        require_finite("bounds", [self.xmin, self.xmax, self.ymin, self.ymax])
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise AgriflyInputError(
                f"bounds must have xmax > xmin and ymax > ymin, got "
                f"({self.xmin}, {self.xmax}, {self.ymin}, {self.ymax})"
            )

    def contains(self, x, y, tol: float = 1e-9) -> np.ndarray:
        """Boolean array: which points ``(x, y)`` lie inside (edges included)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        return (
            (x >= self.xmin - tol) & (x <= self.xmax + tol)
            & (y >= self.ymin - tol) & (y <= self.ymax + tol)
        )

    def reached(self, x, y, what: str, place: str = "terrain") -> np.ndarray:
        """:meth:`contains`, refusing points of which none is inside: ``what`` (``"the path"``) "lies entirely
        outside the ``place``", with its extent (a path scored or flown there would say nothing of it)."""
        inside = self.contains(x, y)
        if not inside.any():
            raise self.wholly_outside(what, place)
        return inside

    def wholly_outside(self, what: str, place: str = "terrain") -> AgriflyInputError:
        """The refusal of something (``what``) that lies entirely outside these bounds, with their extent."""
        return AgriflyInputError(f"{what} lies entirely outside the {place} (x in [{self.xmin:g}, {self.xmax:g}], "
                                 f"y in [{self.ymin:g}, {self.ymax:g}])")

    def distance_outside(self, x, y) -> np.ndarray:
        """Horizontal distance (m) from each point to the rectangle; 0 inside."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.size and x.min() >= self.xmin and x.max() <= self.xmax and y.min() >= self.ymin and y.max() <= self.ymax:
            return np.zeros(np.broadcast_shapes(x.shape, y.shape))  # the common case: all inside
        dx = np.maximum(self.xmin - x, 0.0) + np.maximum(x - self.xmax, 0.0)
        dy = np.maximum(self.ymin - y, 0.0) + np.maximum(y - self.ymax, 0.0)
        return np.hypot(dx, dy)

    def clip(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Points moved to the nearest point of the rectangle."""
        return np.clip(x, self.xmin, self.xmax), np.clip(y, self.ymin, self.ymax)


@runtime_checkable
class Terrain(Protocol):
    """What the planner needs from a terrain."""

    name: str

    @property
    def bounds(self) -> Bounds:  # pragma: no cover - protocol
        ...

    def height(self, x, y) -> np.ndarray:  # pragma: no cover - protocol
        """Terrain height (m) at points ``(x, y)``; arrays broadcast, result has their shape."""
        ...


def require_above_ground(label: str, point, ground: float) -> None:
    """Refuse a point ``(x, y, z)`` (m) under the ground there (``ground``, m): nothing can fly from or to it."""
    x, y, z = (float(v) for v in point[:3])
    if z < ground:
        raise AgriflyInputError(f"the {label} ({x:g}, {y:g}, {z:g}) is under the terrain (ground at {ground:.2f} m there)")


def require_terrain(terrain) -> None:
    """Refuse what is not a :class:`Terrain` (a preset's name, a height array) with one line, not an
    AttributeError from the first height read."""
    if not isinstance(getattr(terrain, "bounds", None), Bounds) or not callable(getattr(terrain, "height", None)):
        raise AgriflyInputError(f"terrain must be a Terrain (GaussianHills, GridTerrain, a DEM's; "
                                f"agrifly.terrain.presets.get_map names a preset), got {type(terrain).__name__}")


def _check_inside(terrain, x, y) -> None:
    inside = terrain.bounds.contains(x, y)
    if not np.all(inside):
        xs = np.broadcast_to(np.asarray(x, dtype=float), inside.shape)[~inside]
        ys = np.broadcast_to(np.asarray(y, dtype=float), inside.shape)[~inside]
        b = terrain.bounds
        raise OutsideTerrainError(
            f"point ({xs.flat[0]:.6g}, {ys.flat[0]:.6g}) is outside terrain {terrain.name!r} "
            f"(x in [{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}])"
            + (f"; {xs.size} points outside in all" if xs.size > 1 else "")
        )


@dataclass(frozen=True)
class GaussianHills:
    """Superposition of Gaussian hills, the paper's Eq. 1 with its dropped minus signs.

    ``Z(x, y) = base + sum_i h_i * exp(-((x - x_ic)/x_ir)^2 - ((y - y_ic)/y_ir)^2)``

    Parameters
    ----------
    peaks : array_like, shape (N, 5)
        One row per hill: ``x_ic, y_ic, h_i, x_ir, y_ir`` (centre in m, height in m,
        spreads in m along x and y).
    bounds : Bounds
        The mapped area. Heights are defined everywhere; ``height`` refuses points
        outside the bounds so that plans stay on the map.
    base : float
        Datum offset added everywhere (m), default 0.
    name : str
        Name shown in messages.
    """

    peaks: np.ndarray
    bounds: Bounds
    base: float = 0.0
    name: str = "hills"
    #: Eq. 1 is a closed form: heights beyond the bounds are the same surface, not a guess.
    closed_form: ClassVar[bool] = True

    def __post_init__(self):
        peaks = require_finite(f"peaks of {self.name!r}", self.peaks)
        if peaks.ndim != 2 or peaks.shape[1] != 5:
            raise AgriflyInputError(
                f"peaks must have shape (N, 5) = (x_c, y_c, h, x_r, y_r), got {peaks.shape}"
            )
        if np.any(peaks[:, 3:] <= 0):
            raise AgriflyInputError("hill spreads x_r and y_r must be > 0")
        peaks = peaks.copy()
        peaks.setflags(write=False)
        object.__setattr__(self, "peaks", peaks)
        object.__setattr__(self, "base", float(require_finite("base", self.base)))

    def height(self, x, y) -> np.ndarray:
        """Eq. 1 at ``(x, y)``; raises :class:`OutsideTerrainError` outside the bounds."""
        _check_inside(self, x, y)
        return self.height_unchecked(x, y)

    def height_unchecked(self, x, y) -> np.ndarray:
        """Eq. 1 with no bounds check (the formula is defined everywhere)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        z = np.full(np.broadcast_shapes(x.shape, y.shape), self.base)
        # one term per hill (N is small, the arrays large), in place to spare temporaries
        a = np.empty_like(z)
        b = np.empty_like(z)
        for xc, yc, h, xr, yr in self.peaks:
            np.subtract(x, xc, out=a)
            a /= xr
            a *= a
            np.subtract(y, yc, out=b)
            b /= yr
            b *= b
            a += b
            np.negative(a, out=a)
            np.exp(a, out=a)
            a *= h
            z += a
        return z


@dataclass(frozen=True)
class GridTerrain:
    """Heights on a regular grid, bilinearly interpolated.

    Parameters
    ----------
    heights : array_like, shape (ny, nx)
        ``heights[j, i]`` is the height (m) at ``x = x0 + i * cell_x``,
        ``y = y0 + j * cell_y`` (row 0 is the southern edge).  At least 2 x 2, all finite.
    origin : (float, float)
        ``(x0, y0)``, coordinates (m) of the grid node ``heights[0, 0]``.
    cell : float or (float, float)
        Node spacing (m), one value or ``(cell_x, cell_y)``.
    name : str
        Name shown in messages.

    Notes
    -----
    The bounds are the outermost grid nodes; ``height`` refuses points outside them.
    """

    heights: np.ndarray
    origin: tuple[float, float] = (0.0, 0.0)
    cell: float | tuple[float, float] = 1.0
    name: str = "grid"
    _cells: tuple[float, float] = field(init=False, repr=False)

    def __post_init__(self):
        z = np.asarray(self.heights, dtype=float)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise AgriflyInputError(f"a height grid must be 2-D and at least 2 x 2, got shape {z.shape}")
        if not np.all(np.isfinite(z)):
            bad = int(np.count_nonzero(~np.isfinite(z)))
            raise AgriflyInputError(f"height grid {self.name!r} has {bad} NaN or infinite cells")
        z = z.copy()
        z.setflags(write=False)
        object.__setattr__(self, "heights", z)
        ox, oy = (float(v) for v in require_finite("grid origin", self.origin))
        object.__setattr__(self, "origin", (ox, oy))
        cell = np.atleast_1d(np.asarray(self.cell, dtype=float))
        if cell.size == 1:
            cell = np.repeat(cell, 2)
        if cell.size != 2:
            raise AgriflyInputError(f"cell must be one value or (cell_x, cell_y), got {self.cell!r}")
        cx = require_positive("cell size", cell[0])
        cy = require_positive("cell size", cell[1])
        object.__setattr__(self, "_cells", (cx, cy))

    @property
    def cells(self) -> tuple[float, float]:
        """Node spacing ``(cell_x, cell_y)`` in metres."""
        return self._cells

    @property
    def bounds(self) -> Bounds:
        ny, nx = self.heights.shape
        cx, cy = self._cells
        x0, y0 = self.origin
        return Bounds(x0, x0 + (nx - 1) * cx, y0, y0 + (ny - 1) * cy)

    def height(self, x, y) -> np.ndarray:
        """Bilinear height at ``(x, y)``; raises :class:`OutsideTerrainError` outside."""
        _check_inside(self, x, y)
        return self.height_unchecked(x, y)

    def height_unchecked(self, x, y) -> np.ndarray:
        """Bilinear height with points outside clamped to the nearest edge."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        ny, nx = self.heights.shape
        cx, cy = self._cells
        u = np.clip((x - self.origin[0]) / cx, 0.0, nx - 1)
        v = np.clip((y - self.origin[1]) / cy, 0.0, ny - 1)
        i = np.minimum(np.floor(u).astype(np.intp), nx - 2)
        j = np.minimum(np.floor(v).astype(np.intp), ny - 2)
        fu = u - i
        fv = v - j
        z = self.heights
        return (
            z[j, i] * (1 - fu) * (1 - fv)
            + z[j, i + 1] * fu * (1 - fv)
            + z[j + 1, i] * (1 - fu) * fv
            + z[j + 1, i + 1] * fu * fv
        )


def height_clamped(terrain: Terrain, x, y) -> np.ndarray:
    """Terrain height with points outside the bounds moved onto the nearest edge first.

    Used inside the objective, where a sampled spline may overshoot the map a little;
    the overshoot itself is penalised separately.
    """
    b = terrain.bounds
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size and (x.min() < b.xmin or x.max() > b.xmax or y.min() < b.ymin or y.max() > b.ymax):
        x, y = b.clip(x, y)
    xc, yc = x, y
    unchecked = getattr(terrain, "height_unchecked", None)
    if unchecked is not None:
        return unchecked(xc, yc)
    return terrain.height(xc, yc)


def height_beyond(terrain: Terrain, x, y) -> tuple[np.ndarray, np.ndarray]:
    """Terrain heights for checks that may leave the planning area, and where they are known.

    A closed-form terrain (``closed_form = True``, the preset maps) is known everywhere; a
    grid only within its bounds, and its heights beyond them are the nearest edge's, which a
    check must not trust.

    Returns
    -------
    z : ndarray
        Heights (m), the broadcast shape of ``x`` and ``y``.
    known : ndarray of bool
        Where ``z`` is the terrain's and not the nearest edge's.
    """
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    if getattr(terrain, "closed_form", False):
        return terrain.height_unchecked(x, y), np.ones(x.shape, bool)
    return height_clamped(terrain, x, y), terrain.bounds.contains(x, y)
