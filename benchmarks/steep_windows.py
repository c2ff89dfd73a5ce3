"""The steepest windows of the Jacksboro DEM, planned with the generic aircraft (issue 25).

    python benchmarks/steep_windows.py [--seeds 10] [--windows 2] [--write FILE]

The windows: of every 20 x 20-cell window of the USGS 3-arc-second Jacksboro fault DEM that
matplotlib ships (``benchmarks/flyable.py``), the ``--windows`` with the largest relief (highest
node less lowest; ties by the lowest row, then column), none overlapping an earlier one. In each, one mission from 2 cells inside the
window's lowest corner to 2 cells inside the opposite corner (the diagonal that climbs most), both
ends 60 m above the ground; planned as a user would, ``agrifly plan --dem FILE --window ...
--start-geo LAT,LON,60 --end-geo LAT,LON,60 --seed S --json`` with the generic aircraft (15 m/s,
15 deg climb and dive, the default margin: 5 m + 16 m for these SRTM-class cells, over the coarse
cells' highest nodes) and every other setting at its default, for seeds 0..N-1.  Reported: flyable
seeds, exit codes, whether the plan used helices or a searched route, the path's length and the
whole command's wall time.

Nothing here is a test: tests never assert timings.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import emit, run_agrifly  # noqa: E402
from flyable import jacksboro_npz  # noqa: E402

CELLS = 20
INSET = 2
END_AGL_M = 60.0


def steepest_windows(heights: np.ndarray, n: int) -> list[tuple[int, int, float]]:
    """``(row, column, relief)`` of the ``n`` non-overlapping ``CELLS x CELLS``-cell windows of most relief."""
    from numpy.lib.stride_tricks import sliding_window_view

    win = sliding_window_view(heights, (CELLS + 1, CELLS + 1))
    relief = win.max(axis=(-1, -2)) - win.min(axis=(-1, -2))
    taken: list[tuple[int, int, float]] = []
    # most relief first, ties by the lowest row then column: an argsort's order among equal reliefs is
    # not specified (it changed the windows between runs: (29, 221) and (2, 207) on 2026-12-23)
    for flat in np.lexsort((np.arange(relief.size), -relief.ravel())):
        i, j = np.unravel_index(flat, relief.shape)
        if all(abs(i - a) > CELLS or abs(j - b) > CELLS for a, b, _ in taken):
            taken.append((int(i), int(j), float(relief[i, j])))
        if len(taken) == n:
            break
    return taken


def mission(dem, i: int, j: int) -> tuple[list[str], float, float]:
    """The window's argument list, the mission's horizontal length (m) and height difference (m)."""
    t, geo = dem.terrain, dem.geo
    (cx, cy), (x0, y0) = t.cells, t.origin
    lo = np.array([x0 + j * cx, y0 + i * cy])
    hi = lo + CELLS * np.array([cx, cy])
    corners = [lo + INSET * np.array([cx, cy]) * np.array(s) + (hi - lo) * np.array(c)
               for s, c in (((1, 1), (0, 0)), ((-1, -1), (1, 1)), ((1, -1), (0, 1)), ((-1, 1), (1, 0)))]
    pairs = [(corners[0], corners[1]), (corners[2], corners[3])]
    a, b = max(pairs, key=lambda p: abs(float(t.height(*p[1]) - t.height(*p[0]))))
    if t.height(*a) > t.height(*b):
        a, b = b, a
    (la0, lo0), (la1, lo1) = geo.to_geo(*a), geo.to_geo(*b)
    argv = ["--window", f"{lo[0]:.1f},{lo[1]:.1f},{hi[0]:.1f},{hi[1]:.1f}",
            "--start-geo", f"{float(la0):.6f},{float(lo0):.6f},{END_AGL_M:g}",
            "--end-geo", f"{float(la1):.6f},{float(lo1):.6f},{END_AGL_M:g}"]
    return argv, float(np.hypot(*(b - a))), float(t.height(*b) - t.height(*a))


def run(argv: list[str], out: Path) -> dict:
    code, wall, s, err = run_agrifly("plan", [*argv, "--no-figure", "--out", str(out)])
    f = (s or {}).get("feasibility") or {}
    how = "route" if ((s or {}).get("route") or {}).get("found") else ("helices" if (s or {}).get("helices") else "offsets")
    err = [e for e in err if "warning" not in e]
    return {"exit": code, "flyable": bool(f.get("feasible")), "length_m": f.get("length_m"),
            "wall_s": wall, "how": how if s else "-", "why": (err[-1] if err else "")[:200]}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--windows", type=int, default=2)
    ap.add_argument("--write", default=None, metavar="FILE")
    a = ap.parse_args()
    from agrifly.terrain.dem import load_dem

    began = time.perf_counter()
    lines = [f"Measured by `python benchmarks/steep_windows.py --seeds {a.seeds} --windows {a.windows}` on "
             f"{time.strftime('%Y-%m-%d')}.", "",
             "| window (row, column) | relief m | mission km | climb m | flyable seeds | exit codes | planned by | "
             "median length km | median wall s | reason when not |", "|---|---|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "jacksboro.npz"
        jacksboro_npz(path)
        dem = load_dem(path)
        for i, j, relief in steepest_windows(np.asarray(dem.terrain.heights), a.windows):
            argv, length, climb = mission(dem, i, j)
            rows = [run(["--dem", str(path), *argv, "--seed", str(s)], Path(tmp) / f"w{i}-{j}-{s}")
                    for s in range(a.seeds)]
            ok = [r for r in rows if r["flyable"]]
            how = ", ".join(sorted({r["how"] for r in rows}))
            med = lambda v: f"{np.median(v):.2f}" if v else "-"  # noqa: E731
            why = next((r["why"] for r in rows if r["exit"] != 0 and r["why"]), "")
            lines.append(f"| {i}, {j} | {relief:.0f} | {length / 1000:.2f} | {climb:.0f} | {len(ok)}/{len(rows)} | "
                         f"{','.join(str(r['exit']) for r in rows)} | {how} | "
                         f"{med([r['length_m'] / 1000 for r in ok])} | {med([r['wall_s'] for r in rows])} | {why} |")
            print(lines[-1], flush=True)
    emit(lines + ["", f"(benchmark total {time.perf_counter() - began:.0f} s)"], a.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
