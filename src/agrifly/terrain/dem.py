"""Digital elevation models: GeoTIFF, ESRI ASCII grid and NumPy files -> :class:`GridTerrain`.

* ``.tif``/``.tiff`` — GeoTIFF through rasterio (extra ``geo``: :func:`agrifly.errors.install_extra`).
* ``.asc`` — ESRI ASCII grid (``ncols``, ``nrows``, ``xllcorner``/``xllcenter``,
  ``yllcorner``/``yllcenter``, ``cellsize``, optional ``NODATA_value``), read without GDAL.
* ``.npy`` — a bare 2-D array: cell size and origin must be given (``cell``, ``origin``).
* ``.npz`` — key ``heights`` (or ``z``/``elevation``/``dem``), and optionally ``cell``
  (or ``cellsize``), ``origin`` (x, y of the first node), ``nodata``, ``crs``
  (``"geographic"`` when the axes are degrees of longitude/latitude).

Row 0 of the returned grid is the southern edge (files that store north first are
flipped).  Heights are metres above mean sea level.

Nodata cells (the file's nodata value, NaN, infinite, or beyond 100 km up or down) are filled from their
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
import zipfile
from dataclasses import dataclass, field

import numpy as np

from ..errors import MAX_ALTITUDE_M, MAX_HORIZONTAL_M, AgriflyInputError, needs_extra, require_finite, require_positive
from .base import Bounds, GridTerrain
from .geo import GeoReference, ProjectedReference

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
    tags: dict = field(default_factory=dict)  # the file's metadata (GeoTIFF tags), e.g. its vertical accuracy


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
        raise AgriflyInputError(f"DEM {name!r} has {ny} x {nx} cells; the limit is {MAX_DEM_CELLS} (read a part of it: a window, or a margin around the route)")


class _Raster:
    """What a DEM file says about itself before its heights are read.

    ``ny, nx`` nodes, node ``(0, 0)`` (the south-west one) at ``(x0, y0)`` in the
    file's units, spacing ``(cx, cy)``; ``read(j0, j1, i0, i1)`` returns the heights of
    rows ``j0..j1`` and columns ``i0..i1`` (inclusive, row 0 the southern one) and the
    nodata mask, reading no more of the file than the format allows.
    """

    def __init__(self, ny, nx, x0, y0, cx, cy, geographic, crs, read, tags=None):
        x0, y0 = (float(v) for v in require_finite("the DEM's grid origin", (x0, y0)))
        unit, least, most = ("degrees", 1e-9, 180.0) if geographic else ("m", 1e-3, MAX_HORIZONTAL_M)
        for c in (cx, cy):  # 1e-300 had left bounds with xmax = xmin, 1e300 a grid wider than the Earth
            if not least <= c <= most or max(nx, ny) * c > (360.0 if geographic else 2 * MAX_HORIZONTAL_M):
                raise AgriflyInputError(f"the DEM's cell size {c:g} {unit} over {nx} x {ny} nodes is no place on Earth "
                                        f"(cells of {least:g} to {most:g} {unit}, the grid within the Earth)")
        self.ny, self.nx, self.x0, self.y0, self.cx, self.cy = ny, nx, x0, y0, cx, cy
        self.geographic, self.crs, self.read = geographic, crs, read
        self.tags = dict(tags or {})


def _open_asc(name: str) -> _Raster:
    header = {}
    keys = {"ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "nodata_value", "dx", "dy"}
    with open(name, "rb") as fh:
        head = fh.read(4096)
        if b"\x00" in head:
            raise AgriflyInputError(f"{name!r} is binary, not an ESRI ASCII grid")
        fh.seek(0)
        start = 0  # the offset of the data: after the header and any blank lines round it
        while True:
            line = fh.readline()
            if not line:
                break
            try:
                parts = line.decode("ascii").split()
            except UnicodeDecodeError:
                raise AgriflyInputError(f"{name!r} is not an ESRI ASCII grid (non-ASCII bytes)") from None
            if not parts:
                start = fh.tell()
                continue
            if len(parts) != 2 or not parts[0][:1].isalpha():
                break
            key = parts[0].lower()
            if key not in keys:  # it had been taken for a value: "holds a value that is not a number"
                raise AgriflyInputError(f"ESRI ASCII grid {name!r} has the header field {parts[0]!r}, which it does "
                                        f"not know (it reads {', '.join(sorted(keys))})")
            if key in header:
                raise AgriflyInputError(f"ESRI ASCII grid {name!r} gives the header field {key} twice")
            header[key], start = parts[1], fh.tell()
        # the data's lines, counted once without parsing them: rows beyond nrows had been dropped unsaid
        fh.seek(start)
        lines = (line for line in fh if line.strip())
        first_values = len(next(lines, b"").split())
        data_lines = (first_values > 0) + sum(1 for _ in lines)
    for a, b in (("xllcorner", "xllcenter"), ("yllcorner", "yllcenter"), ("cellsize", "dx"), ("cellsize", "dy")):
        if a in header and b in header:
            raise AgriflyInputError(f"ESRI ASCII grid {name!r} gives both {a} and {b}: give one")
    try:
        nx = int(header["ncols"])
        ny = int(header["nrows"])
        if "cellsize" in header or not ("dx" in header or "dy" in header):
            cx = cy = float(header["cellsize"])
        else:
            cx, cy = float(header["dx"]), float(header["dy"])
        x0 = float(header["xllcenter"]) if "xllcenter" in header else float(header["xllcorner"]) + cx / 2
        y0 = float(header["yllcenter"]) if "yllcenter" in header else float(header["yllcorner"]) + cy / 2
        nodata = float(header["nodata_value"]) if "nodata_value" in header else None
    except KeyError as exc:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} lacks the header field {exc.args[0]}") from None
    except ValueError:
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} has a malformed header") from None
    if ny < 2 or nx < 2:
        raise AgriflyInputError(f"DEM {name!r} must be at least 2 x 2 cells, got {ny} x {nx}")
    require_positive("cellsize", cx)
    require_positive("cellsize", cy)
    if first_values == nx and data_lines > ny:  # one row per line: no more lines than rows (wrapped rows take more)
        raise AgriflyInputError(f"ESRI ASCII grid {name!r} holds {data_lines} lines of data for the {ny} rows its "
                                "header declares (nrows)")

    def read(j0, j1, i0, i1):
        # the file lists the northern row first: file rows ny-1-j1 .. ny-1-j0.  With one
        # row per line only those lines are parsed, and reading stops after the last.
        first, last = ny - 1 - j1, ny - 1 - j0
        rows = []
        with open(name, "rb") as fh:
            fh.seek(start)
            data_lines = 0
            for line in fh:
                if not line.strip():
                    continue
                if first <= data_lines <= last:
                    rows.append(line)
                data_lines += 1
                if data_lines > last:
                    break
        try:
            block = np.array(b" ".join(rows).split(), dtype=float)
        except ValueError:
            raise AgriflyInputError(f"ESRI ASCII grid {name!r} holds a value that is not a number") from None
        if block.size != (last - first + 1) * nx:  # not one row per line: parse it all
            with open(name, "rb") as fh:
                fh.seek(start)
                try:
                    values = np.array(fh.read().split(), dtype=float)
                except ValueError:
                    raise AgriflyInputError(f"ESRI ASCII grid {name!r} holds a value that is not a number") from None
            if values.size != nx * ny:
                raise AgriflyInputError(f"ESRI ASCII grid {name!r} declares {ny} x {nx} = {nx * ny} values "
                                        f"but holds {values.size}")
            block = values.reshape(ny, nx)[first : last + 1]
        z = block.reshape(-1, nx)[::-1, i0 : i1 + 1]
        bad = ~np.isfinite(z) if nodata is None else (~np.isfinite(z) | (z == nodata))
        return z, bad

    return _Raster(ny, nx, x0, y0, cx, cy, False, "", read)


def _safe_npy_header(fh, name: str):
    """Refuse an .npy stream whose header declares a non-numeric or oversized array (before
    reading it); returns ``(shape, fortran_order, dtype)``."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
    else:
        shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
    if dtype.hasobject:
        raise AgriflyInputError(f"{name!r} holds Python objects, not numbers")
    if int(np.prod(shape, dtype=np.float64)) > 4 * MAX_DEM_CELLS:
        raise AgriflyInputError(f"{name!r} declares an array of shape {shape}; the limit is {MAX_DEM_CELLS} cells")
    return shape, fortran, dtype


def _stored_member(name: str, info):
    """A memory map of an uncompressed .npz member's array (read lazily), or None."""
    if info.compress_type != zipfile.ZIP_STORED:
        return None
    with open(name, "rb") as fh:
        fh.seek(info.header_offset)
        local = fh.read(30)
        if local[:4] != b"PK\x03\x04":
            return None
        start = info.header_offset + 30 + int.from_bytes(local[26:28], "little") + int.from_bytes(local[28:30], "little")
        fh.seek(start)
        shape, fortran, dtype = _safe_npy_header(fh, name)
        offset = fh.tell()
    if len(shape) != 2:
        return None
    return np.memmap(name, dtype=dtype, mode="r", offset=offset, shape=tuple(shape), order="F" if fortran else "C")


def _open_npz(name: str, cell, origin, ext: str) -> _Raster:
    try:
        if ext == ".npy":
            with open(name, "rb") as fh:
                _safe_npy_header(fh, name)
            z = np.load(name, allow_pickle=False, mmap_mode="r")  # read lazily
            data = {}
        else:
            with zipfile.ZipFile(name) as zf:  # check every member's declared size first (no zip bombs)
                infos = zf.infolist()
                for info in infos:
                    if info.file_size > 8 * 4 * MAX_DEM_CELLS:
                        raise AgriflyInputError(f"{name!r} holds a member of {info.file_size} bytes; too large")
                    with zf.open(info) as fh:
                        _safe_npy_header(fh, name)
            members = {i.filename[:-4] if i.filename.endswith(".npy") else i.filename: i for i in infos}
            names = [k for k in _NPZ_HEIGHTS if k in members]
            if not names:
                raise AgriflyInputError(f"{name!r} has no 'heights' array (keys: {', '.join(sorted(members)) or 'none'})")
            unknown = sorted(set(members) - set(_NPZ_HEIGHTS) - set(_NPZ_KEYS))
            if len(names) > 1 or "cell" in members and "cellsize" in members or unknown:  # none is dropped unsaid
                raise AgriflyInputError(f"{name!r} holds " + (f"the keys {', '.join(unknown)}, which a DEM .npz does not "
                                        f"have (it has {', '.join([*_NPZ_HEIGHTS[:1], *_NPZ_KEYS])}: names are "
                                        "case-sensitive)" if unknown else "two arrays of one meaning: give one"))
            key = names[0]
            with np.load(name, allow_pickle=False) as f:  # the small members; the heights lazily where stored
                data = {k: f[k] for k in f.files if k != key}
                z = _stored_member(name, members[key])
                if z is None:  # a compressed member has to be inflated whole
                    z = f[key]
    except AgriflyInputError:
        raise
    except Exception as exc:  # numpy and zipfile raise many types for corrupt files
        raise AgriflyInputError(f"{name!r} is not a readable NumPy file ({type(exc).__name__})") from None
    if z.ndim != 2:
        raise AgriflyInputError(f"the heights in {name!r} must be a 2-D array, got shape {z.shape}")
    if not (np.issubdtype(z.dtype, np.integer) or np.issubdtype(z.dtype, np.floating)):  # complex: NumPy's warning
        raise AgriflyInputError(f"the heights in {name!r} are not numbers (dtype {z.dtype})")
    for given, keys, flag in ((cell, ("cell", "cellsize"), "--dem-cell"), (origin, ("origin",), "--dem-origin")):
        own = next((data[k] for k in keys if k in data), None)
        try:
            differs = given is not None and own is not None and not np.allclose(np.asarray(given, float), np.asarray(own, float))
        except (TypeError, ValueError):  # not numbers, or of other shapes: differ
            differs = given is not None and own is not None
        if differs:  # the file's own had been overridden silently
            raise AgriflyInputError(f"{name!r} states its {keys[0]} ({np.asarray(own).tolist()}); {flag} (dem_{keys[0]}) is "
                                    "for a file that does not")
    if cell is None:
        cell = data.get("cell", data.get("cellsize"))
    if origin is None:
        origin = data.get("origin")
    if cell is None or origin is None:
        raise AgriflyInputError(f"{name!r} does not say its cell size and origin; give them")
    crs = str(data["crs"]) if "crs" in data else ""
    geographic = crs.lower() in ("geographic", "epsg:4326", "wgs84")
    if crs and not geographic:  # it had been dropped, and the georeference then said the file had none
        raise AgriflyInputError(f"{name!r} states the CRS {crs!r}: a .npz DEM is read in degrees (crs 'geographic') "
                                "or in local metres (no crs); a projected one is read from a GeoTIFF (extra geo)")
    try:
        nodata = float(data["nodata"]) if "nodata" in data else None
    except (TypeError, ValueError):
        raise AgriflyInputError(f"the nodata value of {name!r} must be a number, got {str(data['nodata'])!r}") from None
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

    def read(j0, j1, i0, i1):
        try:
            block = np.asarray(z[j0 : j1 + 1, i0 : i1 + 1], dtype=float)
        except Exception as exc:  # a truncated file shows only when its pages are read
            raise AgriflyInputError(f"{name!r} is not a readable NumPy file ({type(exc).__name__})") from None
        bad = ~np.isfinite(block)
        if nodata is not None:
            bad |= block == nodata
        return block, bad

    return _Raster(z.shape[0], z.shape[1], ox, oy, cx, cy, geographic, "", read)


#: The keys of a DEM .npz: the heights under one of these names, and the optional others.
_NPZ_HEIGHTS = ("heights", "z", "elevation", "dem")
_NPZ_KEYS = ["cell", "cellsize", "origin", "crs", "nodata"]


def _open_geotiff(name: str) -> _Raster:
    try:
        import rasterio  # lazy: the extra geo, needed for GeoTIFF only
        from rasterio.windows import Window
    except ImportError:
        raise needs_extra("reading GeoTIFF needs rasterio", "geo") from None
    try:
        with rasterio.open(name) as src:
            height, width, nodata, t, crs = src.height, src.width, src.nodata, src.transform, src.crs
            tags, bands, scale, offset = {**src.tags(), **src.tags(1)}, src.count, src.scales[0], src.offsets[0]
    except Exception as exc:  # rasterio raises its own error types for corrupt files
        raise AgriflyInputError(f"{name!r} is not a readable GeoTIFF ({str(exc).splitlines()[0][:120]})") from None
    if crs is not None and crs.is_projected:  # the local frame is in metres: feet would scale every distance
        unit, factor = crs.linear_units_factor
        if abs(factor - 1.0) > 1e-9:
            raise AgriflyInputError(f"GeoTIFF {name!r} is in {unit} ({factor:g} m), not metres: reproject it to a "
                                    "metric CRS (e.g. gdalwarp -t_srs EPSG:<its UTM zone>)")
    if crs is not None and crs.is_geographic and crs.to_epsg() != 4326:
        warnings.warn(f"GeoTIFF {name!r} is on {crs.to_string()}, not WGS84: its degrees are taken as WGS84's, "
                      "without a datum shift (tens of metres for some datums)")
    if bands > 1:
        warnings.warn(f"GeoTIFF {name!r} has {bands} bands: the heights are read from band 1 only")
    if abs(t.b) > 1e-12 or abs(t.d) > 1e-12:
        raise AgriflyInputError(f"GeoTIFF {name!r} is rotated; only north-up grids are supported")
    if height < 2 or width < 2:
        raise AgriflyInputError(f"DEM {name!r} must be at least 2 x 2 cells, got {height} x {width}")
    cx, cy = abs(t.a), abs(t.e)
    north_first, east_first = t.e < 0, t.a < 0
    # the centre of the first stored pixel; node (0, 0) is the south-west one
    x0 = t.c + t.a / 2 + (t.a * (width - 1) if east_first else 0.0)
    y0 = t.f + t.e / 2 + (t.e * (height - 1) if north_first else 0.0)

    def read(j0, j1, i0, i1):
        rows = (height - 1 - j1, height - 1 - j0) if north_first else (j0, j1)
        cols = (width - 1 - i1, width - 1 - i0) if east_first else (i0, i1)
        try:
            with rasterio.open(name) as src:  # a windowed read: only the blocks it touches
                block = src.read(1, window=Window(cols[0], rows[0], cols[1] - cols[0] + 1, rows[1] - rows[0] + 1),
                                 masked=False).astype(float)
        except Exception as exc:
            raise AgriflyInputError(f"{name!r} is not a readable GeoTIFF ({str(exc).splitlines()[0][:120]})") from None
        if north_first:
            block = block[::-1]
        if east_first:
            block = block[:, ::-1]
        bad = ~np.isfinite(block)
        if nodata is not None and np.isfinite(nodata):
            bad |= block == nodata  # on the values stored, before their scale and offset
        return block * scale + offset, bad  # the band's scale and offset (GDAL's): heights packed in integers

    geographic = bool(crs is not None and crs.is_geographic)
    return _Raster(height, width, x0, y0, cx, cy, geographic, crs.to_string() if crs is not None else "", read, tags)


def _projected_reference(crs: str):
    """Geographic reference of a projected grid through pyproj, or None without pyproj."""
    try:
        return ProjectedReference(crs)
    except AgriflyInputError:
        return None


@dataclass(frozen=True)
class DEMFile:
    """An elevation model opened but not yet read: its extent and georeference.

    The local frame is the file's whole grid: for geographic grids, metres on the
    tangent plane at the centre of the *whole* grid; for projected grids, the file's
    own metres.  A ``window`` given to :meth:`load` is in that frame, whichever part
    of the file is read.

    Attributes
    ----------
    bounds : Bounds
        The grid's outermost nodes in local metres.
    geo : GeoReference or ProjectedReference or None
    shape : (ny, nx)
    cells_m : (cx, cy)
        Node spacing in local metres.
    """

    source: str
    raster: object
    bounds: Bounds
    geo: object
    crs: str
    shape: tuple
    origin_m: tuple
    cells_m: tuple

    def window_around(self, points, margin_m: float) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``: the points' bounding box grown by ``margin_m``, within the grid."""
        pts = require_finite("points", points).reshape(-1, 2)
        margin = float(require_finite("margin", margin_m))
        if margin < 0:
            raise AgriflyInputError(f"the read margin must be >= 0 m, got {margin:g}")
        b = self.bounds
        lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
        w = (max(lo[0], b.xmin), max(lo[1], b.ymin), min(hi[0], b.xmax), min(hi[1], b.ymax))
        if not (w[2] > w[0] and w[3] > w[1]):
            raise AgriflyInputError("the points lie outside the DEM")
        return w

    def load(self, window=None, fill: bool = True) -> DEM:
        """Read the heights inside ``window`` (local metres; default all) as a :class:`DEM`."""
        r = self.raster
        ny, nx = self.shape
        j0, j1, i0, i1 = 0, ny - 1, 0, nx - 1
        if window is not None:
            j0, j1, i0, i1 = _window_nodes(self, window)
        _check_size(self.source, j1 - j0 + 1, i1 - i0 + 1)
        z, bad = r.read(j0, j1, i0, i1)
        with np.errstate(invalid="ignore"):
            bad = bad | (np.abs(z) > MAX_ALTITUDE_M)  # a height beyond any on Earth is a nodata cell, not ground
        if fill:
            z, filled = fill_nodata(z, bad, self.source)
        else:
            filled = 0
        (x0, y0), (cx, cy) = self.origin_m, self.cells_m
        terrain = GridTerrain(z, origin=(x0 + i0 * cx, y0 + j0 * cy), cell=(cx, cy), name=os.path.basename(self.source))
        return DEM(terrain=terrain, geo=self.geo, source=self.source, filled_cells=filled, crs=self.crs,
                   tags=getattr(r, "tags", {}))


def _node_range(window, bounds, origin, cells, shape, frame: str = "") -> tuple[int, int, int, int]:
    """Rows ``j0..j1`` and columns ``i0..i1`` of the grid nodes covering ``window`` (whole cells).

    ``window = (xmin, ymin, xmax, ymax)`` must lie inside ``bounds``; ``frame`` names the
    coordinates' origin in the refusal."""
    w = require_finite("window", window).reshape(-1)
    if w.size != 4 or not (w[2] > w[0] and w[3] > w[1]):
        raise AgriflyInputError(f"a window is XMIN,YMIN,XMAX,YMAX with XMAX > XMIN and YMAX > YMIN, got {list(window)}")
    b = bounds
    if w[0] < b.xmin - 1e-6 or w[1] < b.ymin - 1e-6 or w[2] > b.xmax + 1e-6 or w[3] > b.ymax + 1e-6:
        raise AgriflyInputError(
            f"window ({w[0]:g}, {w[1]:g}, {w[2]:g}, {w[3]:g}) is not inside the DEM "
            f"(x in [{b.xmin:g}, {b.xmax:g}], y in [{b.ymin:g}, {b.ymax:g}]{frame})"
        )
    (x0, y0), (cx, cy), (ny, nx) = origin, cells, shape
    i0 = max(0, int(math.floor((w[0] - x0) / cx + 1e-9)))
    i1 = min(nx - 1, int(math.ceil((w[2] - x0) / cx - 1e-9)))
    j0 = max(0, int(math.floor((w[1] - y0) / cy + 1e-9)))
    j1 = min(ny - 1, int(math.ceil((w[3] - y0) / cy - 1e-9)))
    if i1 - i0 < 1 or j1 - j0 < 1:
        raise AgriflyInputError("the window is smaller than one DEM cell")
    return j0, j1, i0, i1


def _window_nodes(dem: "DEMFile", window) -> tuple[int, int, int, int]:
    """:func:`_node_range` of a :class:`DEMFile`'s whole grid."""
    frame = " m from its " + ("centre" if isinstance(dem.geo, GeoReference) else "CRS origin")
    return _node_range(window, dem.bounds, dem.origin_m, dem.cells_m, dem.shape, frame)


def open_dem(filename, *, cell=None, origin=None) -> DEMFile:
    """Open an elevation model: its header and georeference, no heights yet.

    Parameters as :func:`load_dem`.  ``DEMFile.load(window)`` then reads only the
    window: GeoTIFF by a rasterio windowed read, ``.npy`` and uncompressed ``.npz``
    through a memory map, ESRI ASCII parsing only the rows it needs (one row per line)
    and stopping after them; a compressed ``.npz`` member is inflated whole.
    """
    name = os.fspath(filename)
    if not os.path.exists(name):
        raise AgriflyInputError(f"DEM file {name!r} does not exist")
    if os.path.isdir(name):
        raise AgriflyInputError(f"DEM file {name!r} is a directory")
    if os.path.getsize(name) > MAX_DEM_FILE_BYTES:
        raise AgriflyInputError(f"DEM file {name!r} is larger than 1 GiB")
    ext = os.path.splitext(name)[1].lower()
    if ext not in (".npy", ".npz") and (cell is not None or origin is not None):
        raise AgriflyInputError(f"a cell size and origin are given for a .npy or .npz DEM that lacks them; {name!r} "
                                "states its own")
    if ext in (".tif", ".tiff"):
        r = _open_geotiff(name)
    elif ext == ".asc":
        r = _open_asc(name)
    elif ext in (".npy", ".npz"):
        r = _open_npz(name, cell, origin, ext)
    else:
        raise AgriflyInputError(f"unknown DEM extension {ext or '(none)'!r} of {name!r}; use .tif, .asc, .npy or .npz")
    if r.ny < 2 or r.nx < 2:
        raise AgriflyInputError(f"DEM {name!r} must be at least 2 x 2 cells, got {r.ny} x {r.nx}")
    x0, y0, cx, cy, crs, geo = r.x0, r.y0, r.cx, r.cy, r.crs, None
    if r.geographic:
        lat_c = y0 + cy * (r.ny - 1) / 2
        lon_c = x0 + cx * (r.nx - 1) / 2
        geo = GeoReference(lat_c, lon_c, 0.0)
        ex, nyd = geo.metres_per_degree
        x0, y0 = (x0 - lon_c) * ex, (y0 - lat_c) * nyd
        cx, cy = cx * ex, cy * nyd
        crs = crs or "geographic"
    elif crs:
        geo = _projected_reference(crs)
    bounds = Bounds(x0, x0 + (r.nx - 1) * cx, y0, y0 + (r.ny - 1) * cy)
    return DEMFile(source=name, raster=r, bounds=bounds, geo=geo, crs=crs, shape=(r.ny, r.nx),
                   origin_m=(x0, y0), cells_m=(cx, cy))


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
        Read only this part, in the local metres of the whole grid (see
        :class:`DEMFile`): for a geographic grid, metres east and north of the
        grid's centre; for a projected grid, the CRS's own coordinates.

    Returns
    -------
    DEM
        For projected grids the local frame is the file's own (metres); the geographic
        reference (pyproj) is its origin.  For geographic grids the local frame has its
        origin at the grid's centre.
    """
    return open_dem(filename, cell=cell, origin=origin).load(window)


def crop(terrain: GridTerrain, window) -> GridTerrain:
    """The part of a grid inside ``window = (xmin, ymin, xmax, ymax)`` (m), whole cells."""
    j0, j1, i0, i1 = _node_range(window, terrain.bounds, terrain.origin, terrain.cells, terrain.heights.shape)
    (x0, y0), (cx, cy) = terrain.origin, terrain.cells
    z = terrain.heights[j0 : j1 + 1, i0 : i1 + 1]
    return GridTerrain(z, origin=(x0 + i0 * cx, y0 + j0 * cy), cell=(cx, cy), name=terrain.name)
