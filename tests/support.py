"""Helpers the tests share: running the real command line."""

import json
import math
import os
import subprocess
import sys

import numpy as np

from agrifly.io.geofiles import read_obstacles
from agrifly.terrain.geo import DEFAULT_ORIGIN, GeoReference
from agrifly.terrain.presets import get_map


def run_cli(*args, cwd=None, timeout=120):
    """Run the real console entry point in a subprocess: (exit status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "agrifly", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env={**os.environ, "MPLBACKEND": "Agg"})
    return proc.returncode, proc.stdout, proc.stderr


def with_flags(base: list, extra: list) -> list:
    """``base + extra`` with each ``--flag VALUE`` of ``base`` that ``extra`` gives again left out (the command line
    refuses a flag given twice)."""
    given = {a for a in extra if a.startswith("--")}
    out, skip = [], False
    for k, a in enumerate(base):
        if skip:
            skip = False
            continue
        if a in given:
            skip = k + 1 < len(base) and not base[k + 1].startswith("--")
            continue
        out.append(a)
    return out + list(extra)


def obstacle_file(tmp_path, features, name="obstacles.geojson", geo=None):
    """An obstacle GeoJSON of ``(kind, local points, properties)`` features placed by ``geo`` (default a preset
    map's origin)."""
    geo = geo or GeoReference(*DEFAULT_ORIGIN)

    def ll(points):
        a = np.asarray(points, float)
        lat, lon = geo.to_geo(a[:, 0], a[:, 1])
        return [[float(o), float(t)] for t, o in zip(np.atleast_1d(lat), np.atleast_1d(lon))]

    feats = []
    for kind, pts, props in features:
        coords = {"Polygon": lambda: [ll(pts)], "LineString": lambda: ll(pts), "Point": lambda: ll([pts])[0]}[kind]()
        feats.append({"type": "Feature", "properties": props, "geometry": {"type": kind, "coordinates": coords}})
    p = tmp_path / name
    p.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    return p, geo


def blocked_map1_obstacles(directory):
    """map1 with a no-fly zone across the direct route and a wire across the rest."""
    c, u, v = np.array([100.0, 100.0]), np.array([1, -1]) / np.sqrt(2), np.array([1, 1]) / np.sqrt(2)
    zone = [c + 45 * u + 12 * v, c - 45 * u + 12 * v, c - 45 * u - 12 * v, c + 45 * u - 12 * v]
    p, geo = obstacle_file(directory, [
        ("Polygon", zone + [zone[0]], {"name": "village"}),
        ("LineString", [(2, 198), (198, 2)], {"name": "power line", "height_m": 15})])
    return read_obstacles(p, geo, get_map("map1"), 5.0), p


def geo_npz(tmp_path):
    # 301 x 301 nodes at 1 arc-second (about 9 km x 7.5 km at 36 N), gentle hills
    y, x = np.mgrid[0:301, 0:301]
    z = 300 + 40 * np.sin(x / 23.0) * np.cos(y / 31.0)
    path = tmp_path / "geo.npz"
    np.savez(path, heights=z, cell=1 / 3600, origin=(-84.05, 36.45), crs="geographic")
    return path


def line(length=2000.0, bearing_deg=37.0, z=100.0, n=201):
    s = np.linspace(0.0, length, n)
    a = math.radians(bearing_deg)
    return np.column_stack([s * math.sin(a), s * math.cos(a), np.full(n, z)])


def circle(radius, turns=1.25, z=100.0, n=800):
    a = np.linspace(0.0, 2 * np.pi * turns, n)
    return np.column_stack([radius * np.sin(a), radius * (1 - np.cos(a)), np.full(n, z)])


# a 4 x 5 grid, row 0 = south, nodes 10 m apart, first node at (1000, 2000)
Z = np.array([[100.0, 101, 102, 103, 104],
              [110, 111, 112, 113, 114],
              [120, 121, 122, 123, 124],
              [130, 131, 132, 133, 134]])
POINTS = (np.array([1000.0, 1025.0, 1040.0, 1013.0]), np.array([2000.0, 2015.0, 2030.0, 2022.5]))


def expected(x, y):
    return 100 + (x - 1000) / 10 + (y - 2000)  # the grid is a plane: 1 m per 10 m in x, 10 m per 10 m in y


def write_asc(path, z=Z, nodata=None):
    rows = "\n".join(" ".join(f"{v:g}" for v in row) for row in z[::-1])  # north first
    extra = f"NODATA_value {nodata}\n" if nodata is not None else ""
    path.write_text(f"ncols {z.shape[1]}\nnrows {z.shape[0]}\nxllcorner 995\nyllcorner 1995\ncellsize 10\n{extra}{rows}\n")
    return path


def write_tif(path, z=Z, crs="EPSG:32648", nodata=None):
    import rasterio
    from affine import Affine

    transform = Affine(10, 0, 995, 0, -10, 1995 + 10 * z.shape[0])  # west edge 995, south edge 1995, 10 m pixels
    with rasterio.open(path, "w", driver="GTiff", height=z.shape[0], width=z.shape[1], count=1, dtype="float64",
                       crs=crs, transform=transform, nodata=nodata) as dst:
        dst.write(z[::-1], 1)
    return path
