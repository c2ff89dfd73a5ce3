"""Speed of the deposit computation (``agrifly.spray.deposit.deposition``) against a baseline commit.

    python benchmarks/deposit.py [--baseline fb7650e] [--repeat 5]

Every plan's ``summary.json`` and every simulated flight's spray report compute the deposit of
the path on a 1 m grid (``irrigation.deposition``).  Three cases, the same inputs for both trees:

1. ``map1``: the path of a default ``agrifly plan --map map1`` (345 m, 20 m swath, 200 x 200 cells);
2. ``dem-2.5km``: a 2.5 km winding path with a 30 m swath over a 1,100 x 2,000 cell grid, the size
   of a Jacksboro DEM mission's swath corridor with the J-3 Cub preset;
3. ``batch-70``: 70 random 60-sample paths, swaths varying 5-25 m per sample, on 200 x 150 cells
   (two threads).

Each tree runs in its own process (``PYTHONPATH=<tree>/src``, the baseline checked out with
``git worktree add --detach`` in a temporary directory, removed at the end), one unmeasured call
then ``--repeat`` timed calls per case, trees interleaved; the median and the ratio current /
baseline, and the largest difference between the two trees' deposits relative to the largest
deposit.  Nothing is asserted: it is a benchmark.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def cases() -> dict:
    """name -> (paths (P, M, 2) m, swath m (scalar or (P, M)), grid bounds (xmin, xmax, ymin, ymax) m)."""
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 400)
    dem = np.column_stack([900 * np.sin(5 * t) + 100 * t, 2000 * t, 0 * t])  # ~2.5 km, winding
    walks = []
    for _ in range(70):
        u = np.linspace(0.0, 1.0, 60)
        walks.append(np.column_stack([20 + 160 * u, 75 + 50 * np.sin(6 * u + rng.uniform(0, 6)), 10 + 0 * u]))
    return {"map1": (None, 20.0, (0.0, 200.0, 0.0, 200.0)),
            "dem-2.5km": (dem[None], 30.0, (-950.0, 1150.0, -20.0, 2020.0)),
            "batch-70": (np.stack(walks), rng.uniform(5, 25, (70, 60)), (0.0, 200.0, 0.0, 150.0))}


def worker(out: Path, repeat: int) -> None:
    """In the tree on PYTHONPATH: time each case, save its deposit, print the times as JSON."""
    from agrifly import plan
    from agrifly.spray.deposit import CoverageGrid, deposition
    from agrifly.terrain.base import Bounds

    times = {}
    for name, (paths, swath, bounds) in cases().items():
        if paths is None:
            paths = plan("map1").path[None]
        grid = CoverageGrid(Bounds(*bounds), 1.0)
        dose = deposition(paths, grid, swath, 18.0, 15.0)
        runs = []
        for _ in range(repeat):
            t = time.perf_counter()
            deposition(paths, grid, swath, 18.0, 15.0)
            runs.append(time.perf_counter() - t)
        np.save(out / f"{name}.npy", dose)
        times[name] = runs
    print(json.dumps(times))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="fb7650e", help="the commit to compare with (default fb7650e)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="agrifly-deposit-") as tmp:
        tmp = Path(tmp)
        base = tmp / "baseline-tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet", str(base), args.baseline],
                       check=True)
        try:
            trees = {"baseline": base / "src", "current": ROOT / "src"}
            times = {}
            for label in trees:
                (tmp / f"out-{label}").mkdir()
            for _round in range(2):  # interleaved: baseline, current, baseline, current
                for label, src in trees.items():
                    env = {**os.environ, "PYTHONPATH": str(src)}
                    proc = subprocess.run([sys.executable, __file__, "--worker", str(tmp / f"out-{label}"), str(args.repeat)],
                                          env=env, capture_output=True, text=True, check=True)
                    for name, runs in json.loads(proc.stdout.strip().splitlines()[-1]).items():
                        times.setdefault(label, {}).setdefault(name, []).extend(runs)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=False)
        print(f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} on {platform.machine()}, "
              f"{os.cpu_count()} cores, Python {platform.python_version()}; baseline {args.baseline}, current the "
              f"working tree; {2 * args.repeat} timed calls per case and tree. "
              f"`python benchmarks/deposit.py --baseline {args.baseline} --repeat {args.repeat}`\n")
        print("| case | baseline median s | current median s | current / baseline | largest difference / largest deposit |")
        print("|---|---|---|---|---|")
        for name in cases():
            b, c = (statistics.median(times[k][name]) for k in ("baseline", "current"))
            db, dc = (np.load(tmp / f"out-{k}" / f"{name}.npy") for k in ("baseline", "current"))
            rel = float(np.max(np.abs(db - dc)) / np.max(np.abs(db)))
            print(f"| {name} | {b:.3f} | {c:.4f} | {c / b:.3f} | {rel:.1e} |")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "--worker":
        worker(Path(sys.argv[2]), int(sys.argv[3]))
    else:
        main()
