"""Spray coverage and deposition of flown paths on a grid (the paper's Eq. 7-9 and beyond).

Geometry.  The aircraft sprays a swath of width ``w`` across its flight direction.
The footprint of a path segment is its rectangle (points whose projection falls on
the segment, within ``w/2`` across it) plus, at its end vertex, the wedge on the
outer side of the turn that the boom sweeps while turning (points past the end of
this segment and before the start of the next, within ``w/2`` of the vertex).  A
straight pass of length L therefore covers exactly an L x w rectangle, and the
footprints of consecutive segments meet without gaps.  A cell is sprayed by a segment
when the cell's *centre* lies in the segment's footprint.

Counting modes (named in every output):

* ``passes`` (the physical meaning): a cell counts once for each pass over it, a pass
  being a maximal run of consecutive segments whose footprints hold the cell.  A path
  that doubles back over a cell counts it twice; sampling density does not matter.
* ``samples`` (what the paper's figures suggest, docs/design.md, item 13): a cell counts
  once for every path sample within ``w/2`` of its centre.  Denser sampling gives
  higher counts.

Indicators on the target cells (the whole grid, a polygon or a raster mask), Eq. 7-9:
``CR = #(c >= 1) / N``, ``OR = #(c > c_ideal) / N`` and ``U = 1 - std(c) / mean(c)``
over the covered cells.  Degenerate cases are defined: with no covered cell
``CR = OR = 0`` and ``U = 0``.

Deposition (beyond the paper): the boom's flow ``Q`` (L/min) is spread across the
flight direction by a profile ``p(y)`` of unit integral whose full width at half
maximum is the swath (Gaussian, sigma = w / 2.3548; or trapezoid with a flat top of
w/2 and a base of 3w/2).  Flying at speed V over the ground the ground below receives
``Q p(y) / V`` litres per square metre (V the airspeed in still air; in wind each pass's
speed over the ground, :mod:`agrifly.spray.drift`, so that a pass into a headwind leaves more); each cell receives it from the segment whose
along-track slice holds the cell's centre, out to 3.5 half-swaths across the track (the
trapezoid's base; 4.1 sigma of the Gaussian, whose 4e-5 of the mass beyond is dropped).
Reported in L/ha, with the coefficient of variation CV, Christiansen's uniformity coefficient
``CU = 1 - sum|d - mean| / (n mean)`` and the share of target cells dosed below a
threshold (default half of the nominal rate ``Q / (V w)``).  Paths are resampled to
at most half a cell between samples first.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError, require_finite, require_positive
from ..terrain.base import Bounds

COUNTING_MODES = ("passes", "samples")
#: Up to this many paths per thread, ``passes`` scans a square window around each segment
#: (few numpy calls); above it, only the cells near each segment's rectangle (few cells).
SMALL_BATCH = 8
PROFILES = ("gaussian", "trapezoid")
#: How far (grid cells) the along-track ends of a deposit's slices are moved back: off the half-cell grid the
#: slices are cut on, far above float64's rounding (:func:`_dose_block`).
SLICE_SHIFT = 1e-6
#: Candidate cells per block of segments deposited at once (memory against numpy calls).
DOSE_BLOCK_CELLS = 2**20
SWATH_MODELS = ("fixed", "cone")


@dataclass(frozen=True)
class CoverageGrid:
    """A regular grid of square cells over ``bounds``.

    Cell ``(j, i)`` (row j along y, column i along x) has its centre at
    ``(xmin + (i + 0.5) cell, ymin + (j + 0.5) cell)``.  The grid has
    ``nx = ceil(width / cell)`` columns (the last one may extend past xmax).
    """

    bounds: Bounds
    cell_m: float = 1.0
    nx: int = field(init=False)
    ny: int = field(init=False)

    @staticmethod
    def shape_over(bounds: Bounds, cell_m: float) -> tuple[int, int]:
        """``(ny, nx)`` of a grid of ``cell_m`` cells over ``bounds``, without making it."""
        return (int(math.ceil((bounds.ymax - bounds.ymin) / cell_m - 1e-9)),
                int(math.ceil((bounds.xmax - bounds.xmin) / cell_m - 1e-9)))

    def __post_init__(self):
        cell = require_positive("cell size", self.cell_m)
        ny, nx = self.shape_over(self.bounds, cell)
        if nx * ny > 25_000_000:
            raise AgriflyInputError(f"a coverage grid of {nx} x {ny} cells is too large (limit 25 million); "
                                    "use a larger grid cell")
        object.__setattr__(self, "cell_m", cell)
        object.__setattr__(self, "nx", nx)
        object.__setattr__(self, "ny", ny)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell centre coordinates ``(X, Y)``, each shaped ``(ny, nx)`` (m)."""
        xs = self.bounds.xmin + (np.arange(self.nx) + 0.5) * self.cell_m
        ys = self.bounds.ymin + (np.arange(self.ny) + 0.5) * self.cell_m
        return np.meshgrid(xs, ys)

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """Metres -> grid units (cell centres at half-integers)."""
        origin = np.array([self.bounds.xmin, self.bounds.ymin])
        return (np.asarray(xy, dtype=float) - origin) / self.cell_m


def polygon_vertices(vertices) -> np.ndarray:
    """A polygon's corners as a ``(K >= 3, 2)`` float array (m), refused with one line otherwise."""
    v = require_finite("polygon vertices", vertices)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise AgriflyInputError(f"a polygon needs at least 3 (x, y) vertices, got shape {v.shape}")
    return v


def polygon_mask(grid: CoverageGrid, vertices) -> np.ndarray:
    """Boolean ``(ny, nx)`` mask of the cells whose centre lies inside a polygon.

    Parameters
    ----------
    vertices : array_like, shape (K, 2)
        Polygon corners in metres, K >= 3, in order (either orientation); even-odd rule.
    """
    v = polygon_vertices(vertices)
    X, Y = grid.centres()
    inside = np.zeros(X.shape, dtype=bool)
    x0, y0 = v[:, 0], v[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    for ax, ay, bx, by in zip(x0, y0, x1, y1):  # one edge at a time, all cells at once
        crosses = (ay > Y) != (by > Y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = ax + (Y - ay) * (bx - ax) / (by - ay)
        inside ^= crosses & (X < x_at)
    return inside


def _resample(xy: np.ndarray, max_step: float) -> np.ndarray:
    """Resample polylines ``(P, M, k)`` so that no horizontal step (the first two
    columns) exceeds ``max_step``; further columns are interpolated linearly.

    Every original vertex is kept; each segment is split into the same number of
    pieces across the batch (the largest needed), so shapes stay rectangular.
    """
    seg = np.diff(xy, axis=1)
    length = np.hypot(seg[..., 0], seg[..., 1])
    pieces = max(1, int(np.ceil(np.max(length, initial=0.0) / max_step)))
    if pieces == 1:
        return xy
    frac = (np.arange(pieces) / pieces)[None, None, :, None]
    body = xy[:, :-1, None, :] + frac * seg[:, :, None, :]
    return np.concatenate([body.reshape(xy.shape[0], -1, xy.shape[2]), xy[:, -1:, :]], axis=1)


def _window(radius_cells: float, extent_cells: float) -> tuple[np.ndarray, np.ndarray]:
    size = int(math.ceil(2 * radius_cells + extent_cells)) + 2
    oy, ox = np.mgrid[0:size, 0:size]
    return ox.ravel(), oy.ravel()


def _rectangle_candidates(a, d, r, ext, nx, ny):
    """Cells whose centres may lie in the segment's rectangle extended by ``ext`` past its end.

    For each path the cells are enumerated line by line along the grid axis closest to
    the segment's normal (rows for a mostly east-west segment, columns otherwise); on
    each line the extended rectangle cuts an interval of at most ``sqrt(2) (L + ext)``,
    so only a few cells per line are candidates.  Returns ``(ix, iy, valid)`` shaped
    ``(P, K)``; intervals are padded by 1e-3 cell so that the exact test decides every
    borderline cell.
    """
    P = a.shape[0]
    length = np.hypot(d[:, 0], d[:, 1])
    safe = np.where(length > 0, length, 1.0)
    u = d / safe[:, None]
    rows = np.abs(u[:, 0]) >= np.abs(u[:, 1])  # lines are rows (constant y)
    A = np.where(rows, 1, 0)  # index of the line axis
    B = 1 - A
    ar = np.arange(P)
    aA, aB = a[ar, A], a[ar, B]
    uA, uB = u[ar, A], u[ar, B]
    nA, nB = (np.where(rows, u[:, 0], -u[:, 1]), np.where(rows, -u[:, 1], u[:, 0]))  # n = (-u_y, u_x) in (A, B)
    S = length + ext
    corners = aA[:, None] + np.stack([0 * S, S, 0 * S, S], 1) * uA[:, None] + np.stack([-r, -r, r, r], 1) * nA[:, None]
    pad = 1e-3
    j0 = np.ceil(corners.min(1) - 0.5 - pad).astype(np.intp)
    j1 = np.floor(corners.max(1) - 0.5 + pad).astype(np.intp)
    n_lines = int(np.max(j1 - j0 + 1, initial=1))
    lines = j0[:, None] + np.arange(n_lines)  # (P, n_lines)
    cA = lines + 0.5 - aA[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        s_lo = (0.0 - cA * uA[:, None]) / uB[:, None]
        s_hi = (S[:, None] - cA * uA[:, None]) / uB[:, None]
        q_lo = (-r[:, None] - cA * nA[:, None]) / nB[:, None]
        q_hi = (r[:, None] - cA * nA[:, None]) / nB[:, None]
    big = 1e9
    s_lo, s_hi = np.minimum(s_lo, s_hi), np.maximum(s_lo, s_hi)
    flat_q = np.abs(nB)[:, None] < 1e-12
    q_lo, q_hi = np.where(flat_q, -big, np.minimum(q_lo, q_hi)), np.where(flat_q, big, np.maximum(q_lo, q_hi))
    b_lo = np.maximum(s_lo, q_lo) + aB[:, None]
    b_hi = np.minimum(s_hi, q_hi) + aB[:, None]
    i0 = np.ceil(b_lo - 0.5 - pad).astype(np.intp)
    i1 = np.floor(b_hi - 0.5 + pad).astype(np.intp)
    ok_line = (lines <= j1[:, None]) & (i1 >= i0)
    width = int(np.max(np.where(ok_line, i1 - i0 + 1, 0), initial=1))
    width = max(width, 1)
    cols = i0[:, :, None] + np.arange(width)  # (P, n_lines, width)
    valid = ok_line[:, :, None] & (cols <= i1[:, :, None])
    line_idx = np.broadcast_to(lines[:, :, None], cols.shape)
    ix = np.where(rows[:, None, None], cols, line_idx).reshape(P, -1)
    iy = np.where(rows[:, None, None], line_idx, cols).reshape(P, -1)
    return ix, iy, valid.reshape(P, -1)


def _in_frame(a, d, length, ix, iy):
    """Cells ``(ix, iy)`` in the frames of segments from ``a`` along ``d`` (length ``length``, 0
    allowed): ``cx, cy`` from the segment's start, ``s`` along it, ``q`` across it (left
    positive), all float32 grid units, exact for grids below ~10^5 cells a side at the
    resolution that matters (cell centres against lines)."""
    safe = np.where(length > 0, length, 1.0)
    ux = (d[:, 0] / safe).astype(np.float32)[:, None]
    uy = (d[:, 1] / safe).astype(np.float32)[:, None]
    cx = (ix + 0.5 - a[:, 0:1]).astype(np.float32)
    cy = (iy + 0.5 - a[:, 1:2]).astype(np.float32)
    return cx, cy, cx * ux + cy * uy, cy * ux - cx * uy


def _segment_pass(counts, last, xy, j, r, ox, oy, nx, ny, next_d):
    """Count segment j of every path (in place): ``passes`` counts.

    Works in the segment's frame (:func:`_in_frame`).  ``next_d`` is the next segment's vector
    ``(P, 2)``, or None for the last segment.
    """
    P = xy.shape[0]
    a = xy[:, j]
    d = xy[:, j + 1] - a
    length = np.hypot(d[:, 0], d[:, 1])
    safe = np.where(length > 0, length, 1.0)
    if ox is not None:  # a square window of fixed offsets: fewest operations, for few paths
        lo = np.floor(np.minimum(a, a + d) - r[:, None]).astype(np.intp)  # window corner (P, 2)
        ix = lo[:, 0:1] + ox
        iy = lo[:, 1:2] + oy
        valid = True
    else:  # candidates line by line: fewest cells, for large batches
        if next_d is None:
            ext = np.zeros(P)
        else:  # the outer-turn wedge reaches r sin(turn angle) past the end (r beyond 90 degrees)
            nl = np.hypot(next_d[:, 0], next_d[:, 1])
            with np.errstate(divide="ignore", invalid="ignore"):
                cos_a = (d[:, 0] * next_d[:, 0] + d[:, 1] * next_d[:, 1]) / (safe * np.where(nl > 0, nl, 1.0))
            sin_a = np.sqrt(np.clip(1.0 - cos_a * cos_a, 0.0, 1.0))
            ext = np.where(cos_a <= 0, r, r * sin_a) + 1e-3
        ix, iy, valid = _rectangle_candidates(a, d, r, ext, nx, ny)
    cx, cy, s, q = _in_frame(a, d, length, ix, iy)
    L = length.astype(np.float32)[:, None]
    rc = r.astype(np.float32)[:, None]
    inside = valid & (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny) & (L > 0)
    # the segment's rectangle ...
    within = (s >= 0.0) & (s <= L) & (np.abs(q) <= rc)
    if next_d is not None:
        # ... and the joint wedge at its end, on the outer side of the turn: past the
        # end of this segment, before the start of the next, within r of the vertex
        nxt = next_d.astype(np.float32)
        ex = cx - d[:, 0:1].astype(np.float32)
        ey = cy - d[:, 1:2].astype(np.float32)
        within |= (s > L) & (ex * nxt[:, 0:1] + ey * nxt[:, 1:2] < 0.0) & (ex * ex + ey * ey <= rc * rc)
    within &= inside & (rc > 0)  # a segment with the sprayer off (zero swath) counts nothing, as it deposits nothing
    pidx, k = np.nonzero(within)
    flat = pidx * (ny * nx) + iy[pidx, k] * nx + ix[pidx, k]
    lastf = last.reshape(-1)
    new = lastf[flat] != j - 1
    countsf = counts.reshape(-1)
    countsf[flat] += new
    lastf[flat] = j


def _sample_disc(counts, xy, i, r, ox, oy, nx, ny):
    P = xy.shape[0]
    a = xy[:, i]
    lo = np.floor(a - r[:, None]).astype(np.intp)
    ix = lo[:, 0:1] + ox
    iy = lo[:, 1:2] + oy
    cx = ix + 0.5 - a[:, 0:1]
    cy = iy + 0.5 - a[:, 1:2]
    within = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny) & (cx * cx + cy * cy <= (r * r)[:, None]) & (r > 0)[:, None]
    flat = (np.arange(P)[:, None] * (ny * nx) + iy * nx + ix)[within]
    counts.reshape(-1)[flat] += 1


def _as_batch(paths) -> tuple[np.ndarray, tuple]:
    p = require_finite("path", paths)
    if p.ndim < 2 or p.shape[-1] not in (2, 3) or p.shape[-2] < 2:
        raise AgriflyInputError(f"paths must be shaped (..., M >= 2, 2 or 3), got {p.shape}")
    lead = p.shape[:-2]
    return p.reshape((-1,) + p.shape[-2:]), lead


def _swath_per_sample(swath, batch: np.ndarray) -> np.ndarray:
    """Swath width per sample ``(P, M)`` from a scalar or an array shaped like the samples."""
    w = np.asarray(swath, dtype=float)
    if w.ndim == 0:
        w = np.full(batch.shape[:2], float(w))
    else:
        w = w.reshape(batch.shape[:2])
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise AgriflyInputError("swath widths must be finite and >= 0")
    return w


def _threads(n_paths: int) -> int:
    return 2 if n_paths >= 64 else 1


def coverage_counts(paths, grid: CoverageGrid, swath_m, counting: str = "passes") -> np.ndarray:
    """Spray counts per cell.

    Parameters
    ----------
    paths : array_like, shape (..., M, 2 or 3)
        Horizontal path samples in metres (z ignored).
    grid : CoverageGrid
    swath_m : float or array_like shaped (..., M)
        Swath width (m), one value or one per sample (segments use the mean of
        their two samples).
    counting : {"passes", "samples"}

    Returns
    -------
    ndarray of int32, shape (..., ny, nx)
    """
    if counting not in COUNTING_MODES:
        raise AgriflyInputError(f"counting must be one of {', '.join(COUNTING_MODES)}, got {counting!r}")
    batch, lead = _as_batch(paths)
    w = _swath_per_sample(swath_m, batch) / grid.cell_m
    xy = grid.to_cells(batch[..., :2])
    P, M = xy.shape[:2]
    counts = np.zeros((P, grid.ny, grid.nx), dtype=np.int32)

    def work(sl: slice) -> None:
        sub, wsub = xy[sl], w[sl]
        if counting == "samples":
            ox, oy = _window(float(np.max(wsub, initial=0.0)) / 2, 0.0)
            for i in range(M):
                _sample_disc(counts[sl], sub, i, wsub[:, i] / 2, ox, oy, grid.nx, grid.ny)
            return
        seg = np.diff(sub, axis=1)
        r_seg = 0.25 * (wsub[:, 1:] + wsub[:, :-1])  # half the mean swath of the two samples
        ox = oy = None  # large batches enumerate their candidate cells line by line
        if sub.shape[0] <= SMALL_BATCH:
            ox, oy = _window(float(np.max(r_seg, initial=0.0)), float(np.max(np.abs(seg), initial=0.0)))
        last = np.full((sub.shape[0], grid.ny, grid.nx), -2, dtype=np.int16 if M < 30000 else np.int32)
        for j in range(M - 1):
            _segment_pass(counts[sl], last, sub, j, r_seg[:, j], ox, oy, grid.nx, grid.ny,
                          next_d=seg[:, j + 1] if j < M - 2 else None)

    _run_chunks(work, P)
    return counts.reshape(lead + grid.shape)


def _run_chunks(work, n: int) -> None:
    k = _threads(n)
    if k == 1:
        work(slice(0, n))
        return
    bounds = np.linspace(0, n, k + 1).astype(int)
    with ThreadPoolExecutor(max_workers=k) as pool:  # numpy releases the GIL in the kernels
        list(pool.map(work, [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]))


def _gaussian(y, r):
    if np.any(np.asarray(r) <= 0):  # a segment with the sprayer off (zero swath) deposits nothing
        r = np.asarray(r, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(r > 0, _gaussian(y, np.where(r > 0, r, 1.0)), 0.0)
    sigma = (2 * r) / 2.3548200450309493  # FWHM = swath = 2 r (grid units)
    return np.exp(-0.5 * (y / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))


def _trapezoid(y, r):
    if np.any(np.asarray(r) <= 0):  # the sprayer off: nothing
        r = np.asarray(r, float)
        return np.where(r > 0, _trapezoid(y, np.where(r > 0, r, 1.0)), 0.0)
    w = 2 * r
    top, base = 0.5 * w, 1.5 * w  # FWHM = (top + base) / 2 = w; area = (top + base) / 2 * height
    height = 1.0 / w
    ramp = (base / 2 - y) / ((base - top) / 2)
    return height * np.clip(ramp, 0.0, 1.0)


def deposition(paths, grid: CoverageGrid, swath_m, flow_lpm: float, airspeed_mps: float,
               profile: str = "gaussian") -> np.ndarray:
    """Deposit per cell (L/ha) of paths flown at ``airspeed_mps`` spraying ``flow_lpm``.

    Parameters
    ----------
    paths : array_like, shape (..., M, 2 or 3)
    grid : CoverageGrid
    swath_m : float or array_like shaped (..., M)
        Swath width (full width at half maximum of the profile), m.
    flow_lpm : float
        Boom flow (L/min).
    airspeed_mps : float
    profile : {"gaussian", "trapezoid"}

    Returns
    -------
    ndarray, shape (..., ny, nx), L/ha.  See the module docstring for the model.
    """
    if profile not in PROFILES:
        raise AgriflyInputError(f"profile must be one of {', '.join(PROFILES)}, got {profile!r}")
    flow = require_positive("flow_lpm", flow_lpm)
    speed = require_positive("airspeed_mps", airspeed_mps)
    batch, lead = _as_batch(paths)
    w = _swath_per_sample(swath_m, batch) / grid.cell_m
    # resample (with the swath) so that slices are at most half a cell long (limits aliasing in turns)
    fine = _resample(np.concatenate([grid.to_cells(batch[..., :2]), w[..., None]], axis=-1), 0.5)
    xy, r_samples = fine[..., :2], fine[..., 2] / 2
    P, M = xy.shape[:2]
    r_seg = 0.5 * (r_samples[:, 1:] + r_samples[:, :-1])
    kernel = _gaussian if profile == "gaussian" else _trapezoid
    # litres per m^2 = Q p(y) / V with p in 1/cell -> divide by the cell size; x 1e4 for L/ha
    scale = flow / 60.0 / speed / grid.cell_m * 1e4
    dose = np.zeros((P, grid.ny, grid.nx))
    spread = 1.5 if profile == "trapezoid" else 3.5  # beyond: p(y) = 0 (trapezoid) or 4e-5 of the mass (Gaussian, 4.1 sigma)
    reach = float(np.max(r_seg, initial=0.0)) * spread
    block = max(1, int(DOSE_BLOCK_CELLS / (8.0 * (reach + 2.0))))  # a slice's rectangle: ~2 sqrt(2) reach cells

    def work(sl: slice) -> None:
        for j in range(0, M - 1, block):
            _dose_block(dose[sl], xy[sl, j:j + block + 1], r_seg[sl, j:j + block], reach, scale, kernel)

    _run_chunks(work, P)
    return dose.reshape(lead + grid.shape)


def _dose_block(dose, xy, r_seg, reach: float, scale: float, kernel) -> None:
    """Add the deposit of consecutive segments of every path (in place).

    Parameters
    ----------
    dose : ndarray, shape (P, ny, nx)
        Deposit so far (L/ha).
    xy : ndarray, shape (P, K + 1, 2)
        The segments' end points (grid units).
    r_seg : ndarray, shape (P, K)
        Half the swath of each segment (grid units).
    reach, scale : float
        Cross-track distance (grid units) past which nothing is deposited; L/ha per unit of profile.

    Each cell whose centre lies in a segment's along-track slice ``[-e, L - e)`` (``e`` =
    :data:`SLICE_SHIFT` cells) and within ``reach`` across it receives ``scale p(q)``: computed in
    float64 and the slices' ends moved off the half-cell grid, so that a centre on the end shared by
    two slices lies in exactly one (in float32 a centre at 4.5 had fallen at ``s = L`` of one slice and
    ``s < 0`` of the next, and a lane's deposit had lost 124 m, 2026-12-25).  The (path, segment) pairs are one batch, path-major with the
    segments in order, so that every cell receives its segments' deposits in the path's order (the sum
    does not depend on the block size).
    """
    P, K = r_seg.shape
    ny, nx = dose.shape[1:]
    d = np.diff(xy, axis=1).reshape(-1, 2)
    length = np.hypot(d[:, 0], d[:, 1])
    keep = np.flatnonzero(length > 0)  # a segment of no length deposits nothing (and has no direction)
    a, d, length, path_of = xy[:, :-1].reshape(-1, 2)[keep], d[keep], length[keep], keep // K
    r = r_seg.reshape(-1)[keep]
    n = a.shape[0]
    if n == 0:
        return
    ix, iy, valid = _rectangle_candidates(a, d, np.full(n, reach), np.zeros(n), nx, ny)
    ux, uy = (d[:, 0] / length)[:, None], (d[:, 1] / length)[:, None]
    cx, cy = ix + 0.5 - a[:, 0:1], iy + 0.5 - a[:, 1:2]
    s, q = cx * ux + cy * uy, np.abs(cy * ux - cx * uy)
    L = length[:, None]
    ok = (valid & (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny) & (s >= -SLICE_SHIFT) & (s < L - SLICE_SHIFT)
          & (q <= reach))
    row, k = np.nonzero(ok)
    flat = path_of[row] * (ny * nx) + iy[row, k] * nx + ix[row, k]
    np.add.at(dose.reshape(-1), flat, kernel(q[row, k].astype(float), r[row]) * scale)


def nominal_rate_lpha(flow_lpm: float, airspeed_mps: float, width_m: float) -> float:
    """The application rate (L/ha) of a boom flow ``Q`` spread over a swath ``w`` at airspeed ``V``:
    ``Q / (V w)``, with ``Q`` in L/min."""
    return flow_lpm / 60.0 / airspeed_mps / width_m * 1e4


def flow_for_rate(rate_lpha: float, airspeed_mps: float, width_m: float) -> float:
    """The boom flow ``Q = rate w V 60 / 10^4`` (L/min) that applies ``rate_lpha`` (L/ha) over lanes ``w``
    apart at airspeed ``V``: the inverse of :func:`nominal_rate_lpha`."""
    return rate_lpha * width_m * airspeed_mps * 60.0 / 1e4


def profile_density(y, swath_m: float, profile: str = "gaussian") -> np.ndarray:
    """Cross-track deposit profile ``p(y)`` (1/m, unit integral, FWHM = ``swath_m``)."""
    if profile not in PROFILES:
        raise AgriflyInputError(f"profile must be one of {', '.join(PROFILES)}, got {profile!r}")
    kernel = _gaussian if profile == "gaussian" else _trapezoid
    return kernel(np.abs(np.asarray(y, dtype=float)), 0.5 * float(swath_m))


def straight_passes(grid: CoverageGrid, starts, ends, count_width_m: float, swath_m: float, *,
                    flow_lpm: float, airspeed_mps: float, profile: str = "gaussian") -> tuple[np.ndarray, np.ndarray]:
    """Counts and deposit of straight spray passes, in closed form.

    A pass from ``A`` to ``B`` (length L, unit direction u, unit normal n) counts on a
    cell whose centre ``c`` has ``0 <= (c - A).u <= L`` and ``|(c - A).n| <= count_width / 2``,
    and doses it ``Q p((c - A).n) / V`` (L/ha), the model of :func:`coverage_counts` and
    :func:`deposition` for a straight polyline (whose along-track slices tile ``[0, L]``).
    Passes are processed one at a time over the cells of their bounding box, so the cost
    follows the sprayed area, not the sample count.

    Parameters
    ----------
    grid : CoverageGrid
    starts, ends : array_like, shape (K, 2)
        Pass end points (m).
    count_width_m : float
        Width of the counted footprint (m).
    swath_m : float or array_like, shape (K,)
        FWHM of the deposit profile (m), one for all passes or one per pass.
    flow_lpm : float
    airspeed_mps : float or array_like, shape (K,)
        The speed each pass is flown at over the ground (m/s): the airspeed in still air, one per pass in wind.
    profile : {"gaussian", "trapezoid"}

    Returns
    -------
    counts : ndarray of int32, shape (ny, nx)
    dose : ndarray, shape (ny, nx), L/ha
    """
    A = np.asarray(starts, dtype=float).reshape(-1, 2)
    B = np.asarray(ends, dtype=float).reshape(-1, 2)
    flow = require_positive("flow_lpm", flow_lpm)
    speeds = np.broadcast_to(np.asarray(airspeed_mps, dtype=float), (len(A),))
    for v in np.unique(speeds):
        require_positive("airspeed_mps", float(v))
    counts = np.zeros(grid.shape, dtype=np.int32)
    dose = np.zeros(grid.shape)
    scales = flow / 60.0 / speeds * 1e4  # L/ha per (1/m) of profile
    widths = np.broadcast_to(np.asarray(swath_m, dtype=float), (len(A),))
    b, c = grid.bounds, grid.cell_m
    for a, e, swath_m, scale in zip(A, B, widths, scales):
        reach = max(0.5 * count_width_m, (1.75 if profile == "gaussian" else 0.75) * swath_m)
        d = e - a
        length = float(np.hypot(*d))
        if length == 0:
            continue
        u = d / length
        n = np.array([-u[1], u[0]])
        lo = np.minimum(a, e) - reach
        hi = np.maximum(a, e) + reach
        i0 = max(0, int(np.floor((lo[0] - b.xmin) / c)))
        i1 = min(grid.nx, int(np.ceil((hi[0] - b.xmin) / c)) + 1)
        j0 = max(0, int(np.floor((lo[1] - b.ymin) / c)))
        j1 = min(grid.ny, int(np.ceil((hi[1] - b.ymin) / c)) + 1)
        if i0 >= i1 or j0 >= j1:
            continue
        xs = b.xmin + (np.arange(i0, i1) + 0.5) * c - a[0]
        ys = b.ymin + (np.arange(j0, j1) + 0.5) * c - a[1]
        t = xs[None, :] * u[0] + ys[:, None] * u[1]
        y = xs[None, :] * n[0] + ys[:, None] * n[1]
        along = (t >= 0) & (t <= length)
        counts[j0:j1, i0:i1] += along & (np.abs(y) <= 0.5 * count_width_m)
        dose[j0:j1, i0:i1] += np.where(along, scale * profile_density(y, swath_m, profile), 0.0)
    return counts, dose
