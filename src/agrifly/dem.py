"""Digital elevation models: GeoTIFF, ESRI ASCII grid and NumPy files -> :class:`GridTerrain`.

* ``.tif``/``.tiff`` — GeoTIFF through rasterio (extra ``geo``: ``pip install agrifly[geo]``).
* ``.asc`` — ESRI ASCII grid (``ncols``, ``nrows``, ``xllcorner``/``xllcenter``,
  ``yllcorner``/``yllcenter``, ``cellsize``, optional ``NODATA_value``), read without GDAL.
* ``.npy`` — a bare 2-D array: cell size and origin must be given (``cell``, ``origin``).
* ``.npz`` — key ``heights`` (or ``z``/``elevation``/``dem``), and optionally ``cell``
  (or ``cellsize``), ``origin`` (x, y of the first node), ``nodata``, ``crs``
  (``"geographic"`` when the axes are degrees of longitude/latitude).

Row 0 of the returned grid is the southern edge (files that store north first are
flipped).  Heights are metres above mean sea level.

Nodata cells (the file's nodata value, NaN or infinite) are filled from their
neighbours when they are at most 1% of the grid (with a warning saying how many), and
refused when more.  Grids whose axes are degrees (a geographic CRS) are converted to
local metres on the tangent plane at the grid's centre, which also becomes the
:class:`~agrifly.geo.GeoReference`; projected grids are used as they are (metres) and
geo-referenced through pyproj when it is installed.  Grids above 25 million cells are
refused.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from .errors import AgriflyInputError, require_finite, require_positive
from .geo import GeoReference, ProjectedReference
from .terrain import GridTerrain

MAX_DEM_CELLS = 25_000_000
MAX_NODATA_SHARE = 0.01
MAX_DEM_FILE_BYTES = 1 << 30


class NodataWarning(UserWarning):
    """Some DEM cells had no data and were filled from their neighbours."""


@dataclass(frozen=True)
class DEM:
    """A loaded elevation model: the terrain and, when known, its geographic reference."""

    terrain: GridTerrain
    geo: GeoReference | None
    source: str
    filled_cells: int = 0
    crs: str = ""


def fill_nodata(z: np.ndarray, bad: np.ndarray, name: str) -> tuple[np.ndarray, int]:
    """Fill the ``bad`` cells of ``z`` from their valid neighbours, or refuse when too many."""
    n_bad = int(bad.sum())
    if n_bad == 0:
        return z, 0
    share = n_bad / bad.size
    if share > MAX_NODATA_SHARE:
        raise AgriflyInputError(
            f"DEM {name!r} has {n_bad} nodata cells ({100 * share:.1f}%); at most "
            f"{100 * MAX_NODATA_SHARE:g}% can be filled from neighbours"
        )
    z = np.where(bad, 0.0, z).astype(float)
    known = ~bad
    for _ in range(max(z.shape)):  # grow inward from valid cells: mean of valid 8-neighbours
        if known.all():
            break
        padded = np.pad(np.where(known, z, 0.0), 1)
        weight = np.pad(known.astype(float), 1)
        total = np.zeros_like(z)
        count = np.zeros_like(z)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                sl = (slice(1 + dy, 1 + dy + z.shape[0]), slice(1 + dx, 1 + dx + z.shape[1]))
                total += padded[sl]
                count += weight[sl]
        grow = ~known & (count > 0)
        z[grow] = total[grow] / count[grow]
        known = known | grow
    warnings.warn(f"DEM {name!r}: filled {n_bad} nodata cell(s) from their neighbours", NodataWarning, stacklevel=3)
    return z, n_bad


def _check_size(name: str, ny: int, nx: int) -> None:
    if ny < 2 or nx < 2:
        raise AgriflyInputError(f"DEM {name!r} must be at least 2 x 2 cells, got {ny} x {nx}")
    if ny * nx > MAX_DEM_CELLS:
        raise AgriflyInputError(f"DEM {name!r} has {ny} x {nx} cells; the limit is {MAX_DEM_CELLS} (use a window or resample)")


def _read_asc(name: str):
    header = {}
    with open(name, "rb") as fh:
        raw = fh.read()
    if b"\x00" in raw[:4096]:
        raise AgriflyInputError(f"{name!r} is binary, not an ESRI ASCII grid")
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        raise AgriflyInputError(f"{name!r} is not an ESRI ASCII grid (non-ASCII bytes)") from None
    lines = text.splitlines()
    i = 0
    keys = {"ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "nodata_value", "dx", "dy"}
    while i < len(lines):
        parts = lines[i].split()
        if len(parts) == 2 and parts[0].lower() in keys:
            header[parts[0].lower()] = parts[1]
            i += 1
        elif not parts:
            i += 1
        else:
            break
    try:
        nx = int(header["ncols"])
        ny = int(header["nrows"])
        if "cellsize" in header:
            cx = cy = float(header["cellsize"])
        else:
            cx, cy = float(header["dx"]), float(header["dy"])
    except KeyError as exc:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} lacks the header field {exc.args[0]}") from None
    except ValueError:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} has a malformed header") from None
    _check_size(name, ny, nx)
    require_positive("cellsize", cx)
    require_positive("cellsize", cy)
    try:
        if "xllcenter" in header:
            x0 = float(header["xllcenter"])
        else:
            x0 = float(header["xllcorner"]) + cx / 2
        if "yllcenter" in header:
            y0 = float(header["yllcenter"])
        else:
            y0 = float(header["yllcorner"]) + cy / 2
        nodata = float(header["nodata_value"]) if "nodata_value" in header else None
        values = np.array(" ".join(lines[i:]).split(), dtype=float)
    except KeyError as exc:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} lacks the header field {exc.args[0]}") from None
    except ValueError:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} holds a value that is not a number") from None
    if values.size != nx * ny:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} declares {ny} x {nx} = {nx * ny} values but holds {values.size}")
    z = values.reshape(ny, nx)[::-1]  # the file lists the northern row first
    bad = ~np.isfinite(z) if nodata is None else (~np.isfinite(z) | (z == nodata))
    return z, bad, (x0, y0), (cx, cy), False


def _safe_npy_header(fh, name: str) -> None:
    """Refuse an .npy stream whose header declares a non-numeric or oversized array (before reading it)."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
    else:
        shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    if dtype.hasobject:
        raise AgriflyInputError(f"{name!r} holds Python objects, not numbers")
    if int(np.prod(shape, dtype=np.float64)) > 4 * MAX_DEM_CELLS:
        raise AgriflyInputError(f"{name!r} declares an array of shape {shape}; the limit is {MAX_DEM_CELLS} cells")


def _read_npz(name: str, cell, origin, ext: str):
    import zipfile

    try:
        if ext == ".npy":
            with open(name, "rb") as fh:
                _safe_npy_header(fh, name)
            z = np.load(name, allow_pickle=False, mmap_mode="r")
            data = {}
        else:
            with zipfile.ZipFile(name) as zf:  # check every member's declared size first (no zip bombs)
                for info in zf.infolist():
                    if info.file_size > 8 * 4 * MAX_DEM_CELLS:
                        raise AgriflyInputError(f"{name!r} holds a member of {info.file_size} bytes; too large")
                    with zf.open(info) as fh:
                        _safe_npy_header(fh, name)
            with np.load(name, allow_pickle=False) as f:
                data = {k: f[k] for k in f.files}
            key = next((k for k in ("heights", "z", "elevation", "dem") if k in data), None)
            if key is None:
                raise AgriflyInputError(f"{name!r} has no 'heights' array (keys: {', '.join(sorted(data)) or 'none'})")
            z = data[key]
    except AgriflyInputError:
        raise
    except Exception as exc:  # numpy and zipfile raise many types for corrupt files
        raise AgriflyInputError(f"{name!r} is not a readable NumPy file ({type(exc).__name__})") from None
    if z.ndim != 2:
        raise AgriflyInputError(f"the heights in {name!r} must be a 2-D array, got shape {z.shape}")
    _check_size(name, *z.shape)
    if not np.issubdtype(z.dtype, np.number):
        raise AgriflyInputError(f"the heights in {name!r} are not numbers (dtype {z.dtype})")
    z = np.asarray(z, dtype=float)
    if cell is None:
        cell = data.get("cell", data.get("cellsize"))
    if origin is None:
        origin = data.get("origin")
    if cell is None or origin is None:
        raise AgriflyInputError(f"{name!r} does not say its cell size and origin; give them (--dem-cell, --dem-origin)")
    geographic = str(data.get("crs", "")).lower() in ("geographic", "epsg:4326", "wgs84")
    bad = ~np.isfinite(z)
    if "nodata" in data:
        bad |= z == float(data["nodata"])
    try:
        cells = np.atleast_1d(np.asarray(cell, dtype=float)).reshape(-1)
        org = np.asarray(origin, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise AgriflyInputError(f"the cell size and origin of {name!r} must be numbers") from None
    if cells.size not in (1, 2) or org.size != 2:
        raise AgriflyInputError(f"{name!r}: cell must be one or two numbers and origin two, got {cells.size} and {org.size}")
    cx = require_positive("cell size", cells[0])
    cy = require_positive("cell size", cells[-1])
    ox, oy = (float(v) for v in require_finite("grid origin", org))
    return z, bad, (ox, oy), (cx, cy), geographic


def _read_geotiff(name: str):
    try:
        import rasterio
    except ImportError:
        raise AgriflyInputError("reading GeoTIFF needs rasterio: pip install 'agrifly[geo]'") from None
    try:
        with rasterio.open(name) as src:
            _check_size(name, src.height, src.width)
            z = src.read(1, masked=False).astype(float)
            nodata = src.nodata
            t = src.transform
            crs = src.crs
    except AgriflyInputError:
        raise
    except Exception as exc:  # rasterio raises its own error types for corrupt files
        raise AgriflyInputError(f"{name!r} is not a readable GeoTIFF ({str(exc).splitlines()[0][:120]})") from None
    if abs(t.b) > 1e-12 or abs(t.d) > 1e-12:
        raise AgriflyInputError(f"GeoTIFF {name!r} is rotated; only north-up grids are supported")
    cx, cy = abs(t.a), abs(t.e)
    # centre of the first stored pixel, then flip so that row 0 is the southern edge
    x0 = t.c + t.a / 2
    y_first = t.f + t.e / 2
    if t.e < 0:
        z = z[::-1]
        y0 = y_first + t.e * (z.shape[0] - 1)
    else:
        y0 = y_first
    if t.a < 0:
        z = z[:, ::-1]
        x0 = x0 + t.a * (z.shape[1] - 1)
    bad = ~np.isfinite(z)
    if nodata is not None and np.isfinite(nodata):
        bad |= z == nodata
    geographic = bool(crs is not None and crs.is_geographic)
    return z, bad, (x0, y0), (cx, cy), geographic, (crs.to_string() if crs is not None else "")


def _projected_reference(crs: str):
    """Geographic reference of a projected grid through pyproj, or None without pyproj."""
    try:
        return ProjectedReference(crs)
    except AgriflyInputError:
        return None


def load_dem(filename, *, cell=None, origin=None, window=None) -> DEM:
    """Load an elevation model as local-metre terrain.

    Parameters
    ----------
    filename : path
        ``.tif``/``.tiff``, ``.asc``, ``.npy`` or ``.npz``.
    cell, origin : optional
        Cell size (m, or degrees for a geographic ``.npz``) and the first node's
        ``(x, y)``, for ``.npy`` files (and ``.npz`` files that lack them).
    window : (xmin, ymin, xmax, ymax), optional
        Keep only this part, in the local metres of the loaded grid.

    Returns
    -------
    DEM
        For projected grids the local frame is the file's own (metres); the geographic
        reference (pyproj) is its origin.  For geographic grids the local frame has its
        origin at the grid's centre.
    """
    name = os.fspath(filename)
    if not os.path.exists(name):
        raise AgriflyInputError(f"DEM file {name!r} does not exist")
    if os.path.isdir(name):
        raise AgriflyInputError(f"DEM file {name!r} is a directory")
    if os.path.getsize(name) > MAX_DEM_FILE_BYTES:
        raise AgriflyInputError(f"DEM file {name!r} is larger than 1 GiB")
    ext = os.path.splitext(name)[1].lower()
    crs = ""
    if ext in (".tif", ".tiff"):
        z, bad, (x0, y0), (cx, cy), geographic, crs = _read_geotiff(name)
    elif ext == ".asc":
        z, bad, (x0, y0), (cx, cy), geographic = _read_asc(name)
    elif ext in (".npy", ".npz"):
        z, bad, (x0, y0), (cx, cy), geographic = _read_npz(name, cell, origin, ext)
    else:
        raise AgriflyInputError(f"unknown DEM extension {ext or '(none)'!r} of {name!r}; use .tif, .asc, .npy or .npz")
    z, filled = fill_nodata(z, bad, name)
    geo = None
    if geographic:
        ny, nx = z.shape
        lat_c = y0 + cy * (ny - 1) / 2
        lon_c = x0 + cx * (nx - 1) / 2
        geo = GeoReference(lat_c, lon_c, 0.0)
        ex, nyd = geo.metres_per_degree
        x0, y0 = (x0 - lon_c) * ex, (y0 - lat_c) * nyd
        cx, cy = cx * ex, cy * nyd
        crs = crs or "geographic"
    terrain = GridTerrain(z, origin=(x0, y0), cell=(cx, cy), name=os.path.basename(name))
    if window is not None:
        terrain = crop(terrain, window)
    if geo is None and crs and not geographic:
        geo = _projected_reference(crs)
    return DEM(terrain=terrain, geo=geo, source=name, filled_cells=filled, crs=crs)


def crop(terrain: GridTerrain, window) -> GridTerrain:
    """The part of a grid inside ``window = (xmin, ymin, xmax, ymax)`` (m), whole cells."""
    w = require_finite("window", window).reshape(-1)
    if w.size != 4 or not (w[2] > w[0] and w[3] > w[1]):
        raise AgriflyInputError(f"a window is XMIN,YMIN,XMAX,YMAX with XMAX > XMIN and YMAX > YMIN, got {list(window)}")
    b = terrain.bounds
    if w[0] < b.xmin - 1e-9 or w[1] < b.ymin - 1e-9 or w[2] > b.xmax + 1e-9 or w[3] > b.ymax + 1e-9:
        raise AgriflyInputError(
            f"window ({w[0]:g}, {w[1]:g}, {w[2]:g}, {w[3]:g}) is not inside the DEM "
            f"(x in [{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}])"
        )
    cx, cy = terrain.cells
    x0, y0 = terrain.origin
    i0 = int(math.floor((w[0] - x0) / cx + 1e-9))
    i1 = int(math.ceil((w[2] - x0) / cx - 1e-9))
    j0 = int(math.floor((w[1] - y0) / cy + 1e-9))
    j1 = int(math.ceil((w[3] - y0) / cy - 1e-9))
    if i1 - i0 < 1 or j1 - j0 < 1:
        raise AgriflyInputError("the window is smaller than one DEM cell")
    z = terrain.heights[j0 : j1 + 1, i0 : i1 + 1]
    return GridTerrain(z, origin=(x0 + i0 * cx, y0 + j0 * cy), cell=(cx, cy), name=terrain.name)
