"""Planning cost follows the route, not the elevation model: a whole SRTM-size tile.

    python benchmarks/dem_tile.py [--keep DIR]

Builds a 3601 x 3601 GeoTIFF at 1 arc-second (EPSG:4326, int16: the size and layout of an
SRTM 1-arc-second tile, about 100 km x 111 km) from real relief: the USGS Jacksboro fault
DEM that matplotlib ships (3 arc-seconds, Cumberland Mountains), interpolated to 1
arc-second and mirrored to fill the tile; and a pre-cut 4 km x 4 km window of it around
the route.  Then runs, as a user would, each as its own process under /usr/bin/time:

    agrifly plan --dem FILE --start-geo LAT,LON,30 --end-geo LAT,LON,30 --out DIR

with end points 2 km apart near the tile's centre and every output (path, summary,
figures, mission files).  Prints wall time and peak resident memory for the whole tile
and the pre-cut window, and their ratio.  Targets (issue 15): whole tile under 3 s and
400 MB; tile and window within 20% of each other.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

N = 3601
ARCSEC = 1.0 / 3600.0


def build_tile(path: Path, lat0: float = 36.0, lon0: float = -85.0) -> None:
    import matplotlib.cbook as cbook
    import rasterio
    from rasterio.transform import from_origin
    from scipy.ndimage import zoom

    d = cbook.get_sample_data("jacksboro_fault_dem.npz")
    z = np.asarray(d["elevation"], dtype=float)  # north row first, 3 arc-seconds
    z = zoom(z, 3, order=1)  # to 1 arc-second
    reps = (int(np.ceil(N / z.shape[0])), int(np.ceil(N / z.shape[1])))
    tiles = [[z[::(-1) ** r, ::(-1) ** c] for c in range(reps[1])] for r in range(reps[0])]
    tile = np.block(tiles)[:N, :N].astype(np.int16)  # mirrored copies join without steps
    transform = from_origin(lon0 - ARCSEC / 2, lat0 + 1 + ARCSEC / 2, ARCSEC, ARCSEC)
    with rasterio.open(path, "w", driver="GTiff", height=N, width=N, count=1, dtype="int16", crs="EPSG:4326",
                       transform=transform, tiled=True, blockxsize=256, blockysize=256, nodata=-32768) as dst:
        dst.write(tile, 1)


def cut_window(src_path: Path, dst_path: Path, lat: float, lon: float, half_m: float) -> None:
    import rasterio
    from rasterio.windows import from_bounds

    dlat = half_m / 111_132.0
    dlon = half_m / (111_320.0 * np.cos(np.radians(lat)))
    with rasterio.open(src_path) as src:
        win = from_bounds(lon - dlon, lat - dlat, lon + dlon, lat + dlat, src.transform).round_offsets().round_lengths()
        data = src.read(1, window=win)
        profile = src.profile | {"height": data.shape[0], "width": data.shape[1],
                                 "transform": src.window_transform(win)}
    with rasterio.open(dst_path, "w", **profile) as dst:
        dst.write(data, 1)


def run(dem: Path, start: str, end: str, out: Path) -> tuple[float, float, int, str]:
    cmd = ["/usr/bin/time", "-f", "%e %M", sys.executable, "-m", "agrifly", "plan", "--dem", str(dem),
           "--start-geo", start, "--end-geo", end, "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall, rss_kb = proc.stderr.strip().splitlines()[-1].split()
    status = next((line for line in proc.stdout.splitlines() if line.startswith(("FEASIBLE", "INFEASIBLE"))), "")
    return float(wall), int(rss_kb) / 1024.0, proc.returncode, status


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", default=None, metavar="DIR", help="build the files here and keep them")
    args = ap.parse_args()
    tmp = tempfile.TemporaryDirectory()
    work = Path(args.keep or tmp.name)
    work.mkdir(parents=True, exist_ok=True)
    tile = work / "tile_1arcsec.tif"
    if not tile.exists():
        t = time.perf_counter()
        build_tile(tile)
        print(f"built {tile} ({tile.stat().st_size / 2**20:.1f} MiB) in {time.perf_counter() - t:.1f} s")
    lat_c, lon_c = 36.5, -84.5
    dlat = 1000.0 / 111_132.0  # end points 2 km apart, north-south through the centre
    start, end = f"{lat_c - dlat:.6f},{lon_c:.6f},30", f"{lat_c + dlat:.6f},{lon_c:.6f},30"
    window = work / "window_4km.tif"
    cut_window(tile, window, lat_c, lon_c, 2000.0)
    run(tile, start, end, work / "warm")  # the numba kernel's first compilation is not measured
    rows = []
    for label, dem in (("whole 3601 x 3601 tile", tile), ("pre-cut 4 km window", window)):
        best = min((run(dem, start, end, work / f"out-{dem.stem}") for _ in range(3)), key=lambda r: r[0])
        rows.append((label, *best))
    print("| DEM | wall s (best of 3) | peak RSS MiB | exit | verdict |\n|---|---|---|---|---|")
    for label, wall, rss, code, status in rows:
        print(f"| {label} | {wall:.2f} | {rss:.0f} | {code} | {status[:60]} |")
    (_, w_tile, m_tile, *_), (_, w_win, m_win, *_) = rows
    print(f"\ntile / window: wall {w_tile / w_win:.2f}x, memory {m_tile / m_win:.2f}x "
          f"(targets: tile < 3 s and < 400 MB; both ratios within 1.2)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
