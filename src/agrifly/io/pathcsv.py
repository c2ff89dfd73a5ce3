"""Path files: ``path.csv`` written (the planned samples, with their geographic coordinates and any
per-sample columns), read back (a header naming at least ``x``, ``y`` and ``z``), and
``flown.csv`` (a simulated flight's time series)."""

from __future__ import annotations

import csv
import io
import math
import os

import numpy as np

from ..errors import AgriflyInputError, on_earth, require_on_earth
from ..flight.geometry import sortie_cuts
from ..terrain.base import height_clamped
from ..terrain.geo import GeoReference

#: Largest path file accepted (bytes) and most samples; beyond these the file is refused.
MAX_PATH_FILE_BYTES = 64 * 1024 * 1024
MAX_PATH_SAMPLES = 1_000_000


def read_path_csv(filename, columns: dict | None = None):
    """The ``(M, 3)`` samples ``x, y, z`` (m) of a path CSV file.

    The header must name ``x``, ``y`` and ``z`` (any order, other columns ignored, e.g.
    ``agl``); every value must be a finite number; at least two samples.  Files over
    64 MiB or a million rows are refused.  With ``columns`` (name -> ``int``, ``float`` (finite) or
    ``str``, e.g. ``{"sortie": int}``), returns ``(samples, {name: values})``: those optional columns
    read in the same pass, each ``None`` when the header does not name it.
    """
    name = os.fspath(filename)
    try:
        size = os.path.getsize(name)
    except FileNotFoundError:
        raise AgriflyInputError(f"path file {name!r} does not exist") from None
    except OSError as exc:
        raise AgriflyInputError(f"cannot read path file {name!r}: {exc.strerror}") from None
    if os.path.isdir(name):
        raise AgriflyInputError(f"path file {name!r} is a directory")
    if size > MAX_PATH_FILE_BYTES:
        raise AgriflyInputError(f"path file {name!r} is {size} bytes; the limit is {MAX_PATH_FILE_BYTES}")
    try:
        with open(name, "rb") as fh:
            raw = fh.read()
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise AgriflyInputError(f"path file {name!r} is not UTF-8 text") from None
    except OSError as exc:
        raise AgriflyInputError(f"cannot read path file {name!r}: {exc.strerror}") from None
    if "\x00" in text:
        raise AgriflyInputError(f"path file {name!r} is binary, not CSV text")
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        raise AgriflyInputError(f"path file {name!r} is empty") from None
    except csv.Error as exc:
        raise AgriflyInputError(f"path file {name!r} is not valid CSV: {exc}") from None
    header_names = [h.strip().lower() for h in header]
    missing = [c for c in ("x", "y", "z") if c not in header_names]
    if missing:
        raise AgriflyInputError(
            f"path file {name!r} needs a header with columns x,y,z; missing {','.join(missing)} "
            f"(header: {','.join(header)[:80]!r})"
        )
    twice = next((h for h in header_names if h and header_names.count(h) > 1), None)
    if twice:  # the second had been ignored
        raise AgriflyInputError(f"path file {name!r}: column {twice} appears twice in the header")
    idx = [header_names.index(c) for c in ("x", "y", "z")]
    wanted = {} if columns is None else {k.lower(): kind for k, kind in columns.items()}
    extra = {k: header_names.index(k) for k in wanted if k in header_names}
    rows, lines, extras = [], [], {k: [] for k in extra}
    try:
        for line_no, row in enumerate(reader, start=2):
            if not row or all(not cell.strip() for cell in row):
                continue
            if len(row) > len(header) and any(cell.strip() for cell in row[len(header):]):  # had been dropped
                raise AgriflyInputError(f"path file {name!r}, line {line_no}: {len(row)} values under a header of "
                                        f"{len(header)} columns")
            if len(rows) >= MAX_PATH_SAMPLES:
                raise AgriflyInputError(f"path file {name!r} has more than {MAX_PATH_SAMPLES} samples")
            try:
                values = [_number(row[i]) for i in idx]
            except (ValueError, IndexError):
                raise AgriflyInputError(
                    f"path file {name!r}, line {line_no}: expected numbers in columns x,y,z, got {row[:4]!r}"
                ) from None
            rows.append(values)
            lines.append(line_no)
            for k, i in extra.items():
                try:
                    value = row[i].strip() if wanted[k] is str else _number(row[i])
                    if wanted[k] is not str and not math.isfinite(value):
                        raise ValueError(value)
                    if wanted[k] is int and not (value == int(value) and 0 <= value <= (1 if k == "spray" else 2**31)):
                        raise ValueError(value)  # a spray of 0.6 had been read as 0 (off), a sortie 1.9 as 1
                    extras[k].append(int(value) if wanted[k] is int else value)
                except (ValueError, IndexError, OverflowError):
                    what = {str: "a value", float: "a number"}.get(wanted[k], "0 or 1" if k == "spray" else "a whole number >= 0")
                    raise AgriflyInputError(f"path file {name!r}, line {line_no}: expected {what} in column {k}") from None
    except csv.Error as exc:
        raise AgriflyInputError(f"path file {name!r} is not valid CSV: {exc}") from None
    samples = np.array(rows, dtype=float).reshape(-1, 3)
    placed = on_earth(samples)  # every sample at once, the first that is not named by its line
    if not placed.all():
        i = int(np.argmin(placed))
        if not np.isfinite(samples[i]).all():
            raise AgriflyInputError(f"path file {name!r}, line {lines[i]}: NaN or infinite coordinate")
        require_on_earth(f"path file {name!r}, line {lines[i]}: the sample", samples[i])
    if len(rows) < 2:
        raise AgriflyInputError(f"path file {name!r} has {len(rows)} sample(s); a path needs at least 2")
    if columns is None:
        return samples
    read = {k: (np.array(extras[k], dtype=wanted[k]) if k in extra else None) for k in wanted}
    if read.get("sortie") is not None:  # each sortie is flown, and checked, alone
        least = min(len(p) for p in np.split(samples, sortie_cuts(read["sortie"])))
        if least < 2:
            raise AgriflyInputError(f"path file {name!r}: a sortie of {least} sample; a flight needs at least 2")
    return samples, read


#: The columns of a path file that say more than its samples: the sprayer on the segment from each
#: sample, its sortie, and where agrifly placed it on Earth (``path_csv``'s).
PATH_COLUMNS = {"spray": int, "sortie": int, "lat": float, "lon": float, "alt_amsl": float}
#: How far (m) a path file's ``lat,lon,alt_amsl`` may lie from where a georeference puts its ``x,y,z``:
#: far more than their rounding (1e-8 deg, about 1 mm; 1 mm), far less than any other place.
PLACED_TOLERANCE_M = 0.5


def _number(text: str) -> float:
    """A CSV cell's number; not Python's own literals beyond a number's (``float("1_0")`` is 10)."""
    if "_" in text:
        raise ValueError(text)
    return float(text)


def check_placed(path: np.ndarray, columns: dict, geo, name: str) -> None:
    """Refuse a path file whose ``lat,lon`` (and ``alt_amsl``) columns put it elsewhere than ``geo`` puts
    its ``x,y,z``: a path planned with another ``--origin`` (or over another DEM) would be flown there
    (mission files are written in latitude and longitude), hundreds of kilometres from where it was planned.
    Files without those columns (hand-made paths) are taken as given."""
    lat, lon, alt = (columns.get(k) for k in ("lat", "lon", "alt_amsl"))
    if (lat is None) != (lon is None):  # one of the two places nothing: it had been passed over unsaid
        raise AgriflyInputError(f"path file {name!r} has a {'lat' if lon is None else 'lon'} column without its "
                                f"{'lon' if lon is None else 'lat'}: give both or neither")
    if geo is None or lat is None or lon is None:
        return
    x, y = geo.from_geo(lat, lon)
    off = float(np.max(np.hypot(x - path[:, 0], y - path[:, 1])))
    dz = float(np.max(np.abs(geo.amsl(path[:, 2]) - alt))) if alt is not None else 0.0
    if off <= PLACED_TOLERANCE_M and dz <= PLACED_TOLERANCE_M:
        return
    where = f"at {lat[0]:.5f}, {lon[0]:.5f}" + (f", {alt[0]:.1f} m above sea level" if alt is not None else "")
    hint = ""
    if isinstance(geo, GeoReference):  # a preset map's local plane: the origin putting the first sample there
        lat0, lon0 = float(lat[0]), float(lon[0])
        for _ in range(3):
            ex, ny = GeoReference(lat0, lon0).metres_per_degree
            lat0, lon0 = float(lat[0]) - path[0, 1] / ny, float(lon[0]) - path[0, 0] / ex
        alt0 = float(alt[0] - path[0, 2]) if alt is not None else geo.alt0
        hint = f"; if it was planned with --origin {lat0:.6f},{lon0:.6f},{alt0:g}, give that"
    raise AgriflyInputError(f"path file {name!r} places its path {where} (its lat, lon{', alt_amsl' * (alt is not None)} columns), "
                            f"{max(off, dz):,.0f} m from where this terrain's georeference puts its x, y, z{hint}")


def _exact(values: np.ndarray) -> np.ndarray:
    """Each float as the shortest text that reads back as the same float (Python's ``repr``)."""
    return np.array([repr(v) for v in np.asarray(values, dtype=float).ravel().tolist()]).reshape(np.shape(values))


def path_csv(path: np.ndarray, agl: np.ndarray, geo=None, extra: dict | None = None) -> str:
    """CSV text, one row per sample: ``x,y,z`` in metres, written so that they read back as the very
    floats planned and checked (a path derived to a limit, rounded to 1 mm, had read back as a dive of
    15.005 deg against the 15 deg it was checked within: the map3 plan, 2026-12-25), and ``agl``
    (mm), plus ``lat,lon,alt_amsl`` (degrees to 1e-8, metres to 1 mm) when a geographic reference is
    given, plus the ``extra`` columns (name -> array of strings or integers, e.g. ``phase``, ``spray``)."""
    columns = ["x", "y", "z", "agl"]
    cells = [_exact(path[:, :3]), np.char.mod("%.3f", np.asarray(agl, dtype=float))[:, None]]
    if geo is not None:
        lat, lon = geo.to_geo(path[:, 0], path[:, 1])
        columns += ["lat", "lon", "alt_amsl"]
        cells += [np.char.mod("%.8f", np.column_stack([lat, lon])), np.char.mod("%.3f", geo.amsl(path[:, 2]))[:, None]]
    for name, values in (extra or {}).items():
        columns.append(name)
        values = np.asarray(values)
        cells.append((values.astype(int).astype(str) if values.dtype.kind in "biu" else values.astype(str))[:, None])
    table = np.concatenate(cells, axis=1)
    buf = io.StringIO()
    buf.write(",".join(columns) + "\n")
    buf.write("\n".join(",".join(row) for row in table))
    buf.write("\n")
    return buf.getvalue()


def flown_csv(sims) -> str:
    """``flown.csv`` of one flight or several sorties (then a leading ``sortie`` column, 1-based):
    time, x, y, z, agl, airspeed, ground speed, bank, pitch, throttle, errors, along (+ lat, lon; a mission's
    flight adds the pump's state, the NAV item flown and the phase: takeoff, auto, loiter, land, flare, rtl)."""
    sims = [sims] if not isinstance(sims, (list, tuple)) else list(sims)
    names = [n for n in ("time_s", "x", "y", "z", "agl", "airspeed_mps", "groundspeed_mps", "bank_deg", "pitch_deg",
                         "throttle", "cross_track_m", "height_error_m", "along_m", "lat", "lon", "pump", "item", "phase")
             if n in sims[0].columns]
    fmt = {"lat": "%.8f", "lon": "%.8f", "throttle": "%.4f", "pump": "%d", "item": "%d", "phase": "%s"}
    cells = [np.char.mod(fmt.get(n, "%.3f"), np.concatenate([sim.columns[n] for sim in sims]))[:, None]
             if n != "phase" else np.concatenate([sim.columns[n] for sim in sims]).astype(str)[:, None]
             for n in names]
    if len(sims) > 1:
        names = ["sortie", *names]
        cells.insert(0, np.concatenate([np.full(sim.columns["x"].size, i + 1) for i, sim in enumerate(sims)])
                     .astype(str)[:, None])
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    for row in np.concatenate(cells, axis=1):
        buf.write(",".join(row) + "\n")
    return buf.getvalue()


def path_agl(path: np.ndarray, terrain, label: str = "the path") -> np.ndarray:
    """Height above ground (m) of every sample of a path that must lie on the terrain."""
    inside = terrain.bounds.contains(path[:, 0], path[:, 1])
    if not inside.all():
        k = int(np.argmin(inside))
        raise AgriflyInputError(f"sample {k + 1} of {label} ({path[k, 0]:g}, {path[k, 1]:g}) is outside the terrain")
    return path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
