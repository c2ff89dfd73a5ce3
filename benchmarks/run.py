"""agrifly's speed, measured side by side: one entry point, a table on stdout and docs/performance.md.

    python benchmarks/run.py [--skip-mealpy] [--skip-reproduce] [--runs-mealpy 10]

Every figure is a ratio against a baseline measured in the same run (these machines are
noisy; absolute times vary by tens of percent from run to run):

1. path-cost evaluations per second for a batch of paths (default sample count, map3)
   against a plain reference implementation that evaluates one path at a time in numpy
   (scipy's CubicSpline, straightforward per-path arithmetic);
2. one plan at the default budget, and 30 plans batched in one call, time per run;
3. PSO, WOA, SSA, NGO and COA against mealpy 3.0.3 (benchmarks/compare_mealpy.py, in its
   own environment) on 30-D F1 and F5, pop 30, 500 iterations;
4. the share of a plan's time spent outside the objective (optimiser overhead), pop 50;
5. the full `agrifly reproduce` time (30 runs, all experiments and figures).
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
from scipy.interpolate import CubicSpline

from agrifly import make_problem, plan
from agrifly.optimizers import Search, get_algorithm, run_batch

ROOT = Path(__file__).resolve().parents[1]


def reference_cost(problem, x) -> float:
    """The path cost of one decision vector, written plainly (the baseline of item 1)."""
    enc, ac, w = problem.encoding, problem.aircraft, problem.weights.as_tuple()
    terrain = enc.terrain
    n = enc.n_nodes
    knots = np.concatenate([[0.0], enc.stations, [1.0]])
    delta = enc.end[:2] - enc.start[:2]
    node_xy = enc.start[:2] + enc.stations[:, None] * delta + x[:n, None] * enc.normal
    node_z = terrain.height_unchecked(*np.clip(node_xy, 0, 200).T) + x[n:]
    s = enc.sample_stations
    cross = CubicSpline(knots, np.concatenate([[0.0], x[:n], [0.0]]), bc_type="natural")(s)
    alt = CubicSpline(knots, np.concatenate([[enc.start[2]], node_z, [enc.end[2]]]), bc_type="natural")(s)
    px = enc.start[0] + s * delta[0] + cross * enc.normal[0]
    py = enc.start[1] + s * delta[1] + cross * enc.normal[1]
    px[0], py[0], alt[0], px[-1], py[-1], alt[-1] = *enc.start, *enc.end
    d = np.diff(np.column_stack([px, py, alt]), axis=0)
    length = np.linalg.norm(d, axis=1)
    f1 = length.sum()
    f2 = np.abs(alt - alt.mean()).sum()
    cosines = np.einsum("ij,ij->i", d[:-1], d[1:]) / (length[:-1] * length[1:])
    f3 = -np.clip(cosines, -1, 1).sum()
    gamma = np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))
    f4 = np.abs(gamma).sum()
    f = w[0] * f1 + w[1] * f2 + w[2] * f3 + w[3] * f4
    b = terrain.bounds
    agl = alt - terrain.height_unchecked(np.clip(px, b.xmin, b.xmax), np.clip(py, b.ymin, b.ymax))
    v = np.maximum(ac.min_clearance_m - agl, 0).sum() + b.distance_outside(px, py).sum()
    cross3 = np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1)
    half_tan = np.where(length[:-1] * length[1:] + np.einsum("ij,ij->i", d[:-1], d[1:]) > 0,
                        cross3 / (length[:-1] * length[1:] + np.einsum("ij,ij->i", d[:-1], d[1:])), np.inf)
    radius = np.where(half_tan > 1e-12, np.minimum(length[:-1], length[1:]) / (2 * half_tan), np.inf)
    v += np.maximum(ac.r_min_m - radius, 0).sum() / ac.r_min_m
    v += np.maximum(gamma - ac.max_climb_rad, 0).sum() + np.maximum(-gamma - ac.max_dive_rad, 0).sum()
    return f + (problem.penalty.constant + problem.penalty.per_unit * v if v > 0 else 0.0)


def timed(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-mealpy", action="store_true")
    ap.add_argument("--skip-reproduce", action="store_true")
    ap.add_argument("--runs-mealpy", type=int, default=10)
    args = ap.parse_args()
    rows = []

    # 1. batched path cost vs the plain one-path-at-a-time reference
    problem = make_problem("map3", formulation="paper")  # the reference below is the paper's cost
    X = problem.lower + np.random.default_rng(0).random((2550, problem.dim)) * (problem.upper - problem.lower)
    ours = problem.evaluate(X)
    ref = np.array([reference_cost(problem, x) for x in X[:200]])
    assert np.allclose(ours[:200], ref, rtol=1e-9), "the reference and the batched cost disagree"
    t_batch = timed(lambda: problem.evaluate(X))
    t_ref = timed(lambda: [reference_cost(problem, x) for x in X[:255]], repeat=2) * 10
    rows.append(("path cost, 2550 paths x 100 samples, map3", f"{2550 / t_batch:,.0f} paths/s",
                 f"reference one at a time: {2550 / t_ref:,.0f} paths/s", f"{t_ref / t_batch:.1f}x", ">= 10x"))

    # 1b. the terrain-following formulation's cost against the paper's, same paths
    derived = make_problem("map3")
    t_derived = timed(lambda: derived.evaluate(X))
    rows.append(("path cost, terrain-following formulation (derivation included)", f"{2550 / t_derived:,.0f} paths/s",
                 f"paper formulation: {2550 / t_batch:,.0f} paths/s", f"{t_batch / t_derived:.2f}x", "-"))

    # 2. one plan; 30 plans batched (the paper's formulation and budget)
    t_one = timed(lambda: run_batch(get_algorithm("mdbo"), problem, 50, 50, [0]), repeat=3)
    t_30 = timed(lambda: run_batch(get_algorithm("mdbo"), problem, 50, 50, list(range(30))), repeat=1)
    t_default = timed(lambda: plan("map3"), repeat=3)
    rows.append(("one plan, map3, paper formulation, MDBO pop 50, 50 iterations", f"{t_one:.3f} s", "-", "-", "-"))
    rows.append(("30 plans batched in one call", f"{t_30 / 30:.3f} s/run", f"single: {t_one:.3f} s/run",
                 f"{t_one / (t_30 / 30):.1f}x", "-"))
    rows.append(("plan('map3') at agrifly plan's defaults (in process)", f"{t_default:.3f} s", "-", "-",
                 "< 2 s incl. start-up and outputs: benchmarks/flyable.py"))

    # 4. optimiser overhead at pop 50: time outside the objective
    class Timed:
        def __init__(self, p):
            self.p, self.lower, self.upper, self.spent = p, p.lower, p.upper, 0.0

        def evaluate(self, Xs):
            t = time.perf_counter()
            out = self.p.evaluate(Xs)
            self.spent += time.perf_counter() - t
            return out

    for name in ("mdbo", "dbo", "pso"):
        tp = Timed(problem)
        t = time.perf_counter()
        Search(get_algorithm(name), tp, 50, 50, [0]).run()
        total = time.perf_counter() - t
        rows.append((f"optimiser overhead, {name}, one plan at pop 50", f"{100 * (1 - tp.spent / total):.0f}% of {total:.3f} s",
                     "objective: " + f"{tp.spent:.3f} s", "-", "< 30%"))

    # 3. peers vs mealpy
    if not args.skip_mealpy:
        with tempfile.TemporaryDirectory() as tmp:
            out_json = Path(tmp) / "mealpy.json"
            subprocess.run([sys.executable, str(ROOT / "benchmarks" / "compare_mealpy.py"), "--runs",
                            str(args.runs_mealpy), "--json", str(out_json)], check=True, stdout=subprocess.DEVNULL)
            for r in json.loads(out_json.read_text()):
                rows.append((f"{r['algorithm'].upper()} vs mealpy, 30-D {r['function']}, pop 30, 500 it",
                             f"{r['ours_single_s']:.4f} s/run (batched {r['ours_batched_s']:.4f})",
                             f"mealpy {r['mealpy_s']:.3f} s/run",
                             f"{r['mealpy_s'] / r['ours_single_s']:.0f}x single, {r['mealpy_s'] / r['ours_batched_s']:.0f}x batched",
                             ">= 20x single, >= 50x batched"))

    # 5. the full reproduction
    if not args.skip_reproduce:
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "agrifly", "reproduce", "--out", tmp], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            rows.append(("agrifly reproduce (all experiments, 30 runs, figures)", f"{time.perf_counter() - t:.1f} s",
                         "2 workers", "-", "<= 60 s"))

    table = ["| measurement | agrifly | baseline | ratio | target |", "|---|---|---|---|---|"]
    table += ["| " + " | ".join(r) + " |" for r in rows]
    text = "\n".join(table)
    print(text)
    doc = ROOT / "docs" / "performance.md"
    doc.write_text("# Performance\n\n    python benchmarks/run.py\n\n" + __doc__.split("\n\n", 2)[2].strip()
                   + f"\n\nMeasured {time.strftime('%Y-%m-%d')} on the 2-core development machine:\n\n" + text + "\n")
    print(f"wrote {doc}")


if __name__ == "__main__":
    main()
