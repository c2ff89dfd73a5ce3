"""Is every default plan flyable, fast, and as good as the best paper-formulation run?

    python benchmarks/flyable.py [--seeds 10] [--dem-missions 20] [--skip-quality] [--write docs/flyable.md]

Measures the targets of issue 11, each against what it is compared with in the same run:

1. ``agrifly plan --map M --seed S`` with no other flag, M in map1..map3, S in 0..seeds-1:
   exit status, flyable or not, and the wall time of the whole command (a subprocess:
   start-up, planning, every output file and figure), after one unmeasured run (the
   first run after an install or an edit compiles bytecode and the numba kernel);
2. quality: the median objective (Eq. 6) of those default plans against the median over
   flyable runs of each registered optimiser under the paper's formulation (no polish,
   no restart) at the same number of evaluations as the default plans spent (their
   median: search, restarts and polish), pop 50, 30 seeds, on each map where that
   optimiser has at least 5 flyable runs;
3. real terrain: the USGS 3-arc-second DEM of the Jacksboro fault, Tennessee (Cumberland
   Mountains; 236-1,076 m, cells 75 m x 92 m, slopes up to 36 degrees) that matplotlib
   ships as sample data, written as an .npz with a geographic CRS: missions of 0.3-3 km
   between random points at 30 m above ground (higher where the default safety margin of
   ``agrifly.safety``, 21 m on these cells, asks more above the end point's coarse cell),
   each planned on a window around its end
   points for seeds 0-2 with ``agrifly plan --dem FILE --window ... --start-geo ...
   --end-geo ...``; flyable count, one-line reasons, wall time.

Timings are wall-clock on whatever machine runs this; the numbers in docs/flyable.md say
which machine and day.  Nothing here is a test: tests never assert timings.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MAPS = ("map1", "map2", "map3")


def run_cli(args: list[str]) -> tuple[int, float, dict | None, str]:
    with tempfile.TemporaryDirectory() as tmp:
        began = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "agrifly", "plan", *args, "--out", tmp],
                              capture_output=True, text=True)
        wall = time.perf_counter() - began
        summary_file = Path(tmp) / "summary.json"
        summary = json.loads(summary_file.read_text()) if summary_file.exists() else None
    return proc.returncode, wall, summary, proc.stderr.strip()


def default_plans(seeds: int) -> tuple[list[str], dict]:
    lines = ["| map | flyable | exit 0 | median objective | wall median s | wall max s | attempts > 1 |",
             "|---|---|---|---|---|---|---|"]
    objectives = {}
    run_cli(["--map", "map1", "--seed", "99"])  # warm-up, not measured: first-run bytecode and kernel caches
    for m in MAPS:
        rows = [run_cli(["--map", m, "--seed", str(s)]) for s in range(seeds)]
        ok = [r for r in rows if r[2] and r[2]["feasibility"]["feasible"]]
        objectives[m] = ([r[2]["objective"] for r in rows], int(np.median([r[2]["evaluations"] for r in rows])))
        walls = [r[1] for r in rows]
        lines.append(f"| {m} | {len(ok)}/{seeds} | {sum(r[0] == 0 for r in rows)}/{seeds} | "
                     f"{np.median(objectives[m][0]):.1f} | {np.median(walls):.2f} | {max(walls):.2f} | "
                     f"{sum(r[2]['attempts'] > 1 for r in rows if r[2])} |")
        for r in rows:
            if r[0] != 0:
                lines.append(f"|  | exit {r[0]}: {r[3][:200]} | | | | | |")
    return lines, objectives


def quality(objectives: dict) -> list[str]:
    from agrifly import plan_batch
    from agrifly.experiments.tables import ALL_ALGORITHMS
    from agrifly.optimizers import get_algorithm

    lines = ["| map | default plans: median objective | their median evaluations | best paper-formulation "
             "optimiser (>= 5 flyable of 30) at those evaluations | its flyable | its median objective (flyable) | "
             "default no worse |", "|---|---|---|---|---|---|---|"]
    for m in MAPS:
        best = None
        values, evaluations = objectives[m]
        for a in ALL_ALGORITHMS:
            per = get_algorithm(a).evaluations_per_iteration(50)
            iters = max(1, round((evaluations - 50) / per))
            runs = plan_batch(m, seeds=range(30), algorithm=a, pop=50, iters=iters, formulation="paper",
                              restarts=0, patience=None, polish_evaluations=0)
            ok = [r.objective for r in runs if r.feasibility.feasible]
            if len(ok) >= 5 and (best is None or np.median(ok) < best[2]):
                best = (a, len(ok), float(np.median(ok)))
        ours = float(np.median(values))
        if best is None:
            lines.append(f"| {m} | {ours:.1f} | {evaluations} | none has 5 flyable runs | | | (no comparison) |")
        else:
            lines.append(f"| {m} | {ours:.1f} | {evaluations} | {best[0]} | {best[1]}/30 | {best[2]:.1f} | "
                         f"{'yes' if ours <= best[2] else 'NO'} |")
    return lines


def jacksboro_npz(path: Path) -> None:
    import matplotlib.cbook as cbook

    d = cbook.get_sample_data("jacksboro_fault_dem.npz")
    # the file's first row is its northern edge (its 'ymin' 36.733 N names the top row);
    # agrifly's row 0 is the southern one
    z = np.asarray(d["elevation"], dtype=float)[::-1]
    np.savez(path, heights=z, cell=np.array([float(d["dx"]), float(d["dy"])]),
             origin=np.array([float(d["xmin"]), float(d["ymax"])]), crs="geographic")


def endpoint_agl(terrain, p, extra_m: float = 0.0, reach_m: float = 0.0) -> float:
    """30 m above the ground, or higher where the safety margin demands it at the end point:
    the default margin (5 m clearance + the SRTM-class 16 m accuracy of these 75-92 m cells +
    ``extra_m``, an aircraft's tracking allowance) above the highest node of the coarse cells
    within ``reach_m`` (its cross-track allowance) of the end point, plus 1 m."""
    from agrifly.flight.margin import CellMaxima, default_accuracy

    accuracy, _ = default_accuracy(terrain)
    top = float(CellMaxima(terrain, reach_m=reach_m).height(p[0], p[1]))
    return max(30.0, top - float(terrain.height(p[0], p[1])) + 5.0 + accuracy + extra_m + 1.0)


def dem_missions(n: int, seeds: int = 3) -> list[str]:
    from agrifly.terrain.dem import load_dem

    lines = ["| mission | length km | window relief m | flyable seeds | exit codes | wall max s | reason when not |",
             "|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "jacksboro.npz"
        jacksboro_npz(path)
        dem = load_dem(path)
        t, geo, b = dem.terrain, dem.geo, dem.terrain.bounds
        rng = np.random.default_rng(2026)
        total = flyable = 0
        for k in range(n):
            length = rng.uniform(300, 3000)
            margin = 500.0
            cx = rng.uniform(b.xmin + length / 2 + margin, b.xmax - length / 2 - margin)
            cy = rng.uniform(b.ymin + length / 2 + margin, b.ymax - length / 2 - margin)
            ang = rng.uniform(0, 2 * np.pi)
            p0 = np.array([cx - length / 2 * np.cos(ang), cy - length / 2 * np.sin(ang)])
            p1 = np.array([cx + length / 2 * np.cos(ang), cy + length / 2 * np.sin(ang)])
            lo, hi = np.minimum(p0, p1) - margin, np.maximum(p0, p1) + margin
            sub = t.heights[(np.arange(t.heights.shape[0]) * t.cells[1] + t.origin[1] >= lo[1])
                            & (np.arange(t.heights.shape[0]) * t.cells[1] + t.origin[1] <= hi[1])][
                :, (np.arange(t.heights.shape[1]) * t.cells[0] + t.origin[0] >= lo[0])
                & (np.arange(t.heights.shape[1]) * t.cells[0] + t.origin[0] <= hi[0])]
            (la0, lo0), (la1, lo1) = geo.to_geo(*p0), geo.to_geo(*p1)
            h0, h1 = (endpoint_agl(t, p) for p in (p0, p1))
            args = ["--dem", str(path), "--window", f"{lo[0]:.1f},{lo[1]:.1f},{hi[0]:.1f},{hi[1]:.1f}",
                    "--start-geo", f"{float(la0):.6f},{float(lo0):.6f},{h0:.1f}",
                    "--end-geo", f"{float(la1):.6f},{float(lo1):.6f},{h1:.1f}"]
            rows = [run_cli(args + ["--seed", str(s)]) for s in range(seeds)]
            ok = sum(bool(r[2] and r[2]["feasibility"]["feasible"]) for r in rows)
            total += seeds
            flyable += ok
            reason = next((r[3].splitlines()[-1][:160] for r in rows if r[0] != 0 and r[3]), "")
            lines.append(f"| {k} | {length / 1000:.2f} | {np.ptp(sub):.0f} | {ok}/{seeds} | "
                         f"{','.join(str(r[0]) for r in rows)} | {max(r[1] for r in rows):.2f} | {reason} |")
        lines.append(f"| all | | | {flyable}/{total} | | | |")
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--dem-missions", type=int, default=20)
    ap.add_argument("--skip-quality", action="store_true")
    ap.add_argument("--write", default=None, metavar="FILE", help="also write the tables as Markdown")
    args = ap.parse_args()
    import platform

    out = [f"Measured {time.strftime('%Y-%m-%d')} on {platform.machine()}, {__import__('os').cpu_count()} cores, "
           f"Python {platform.python_version()}: `python benchmarks/flyable.py --seeds {args.seeds} "
           f"--dem-missions {args.dem_missions}`.", "", "## 1. `agrifly plan --map M --seed S`, no other flag", ""]
    lines, objectives = default_plans(args.seeds)
    out += lines
    if not args.skip_quality:
        out += ["", "## 2. Quality against the paper's formulation at equal evaluations", ""] + quality(objectives)
    if args.dem_missions:
        out += ["", "## 3. Real terrain: Jacksboro fault DEM (USGS, 3 arc-seconds), missions at 30 m AGL or the margin", ""]
        out += dem_missions(args.dem_missions)
    text = "\n".join(out) + "\n"
    print(text)
    if args.write:
        Path(args.write).write_text("# Flyable plans: measured\n\n" + text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
