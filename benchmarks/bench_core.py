"""Speed of the planner core, as ratios against baselines measured in the same run.

    python benchmarks/bench_core.py

* batched path cost (2,550 paths on map3, one call) vs the same paths one at a time;
* 30 MDBO runs batched as one (runs, pop, dim) array vs 30 runs one after the other;
* one default plan (pop 50, iters 50) on map3, and the CLI start-up + plan wall time.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np

from agrifly import make_problem, plan
from agrifly.optimizers import get_algorithm, minimize, run_batch


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    problem = make_problem("map3", formulation="paper")
    rng = np.random.default_rng(0)
    X = problem.lower + rng.random((2550, problem.dim)) * (problem.upper - problem.lower)
    batched = best_of(lambda: problem.evaluate(X))
    single = best_of(lambda: [problem.evaluate(x) for x in X[:255]], repeat=2) * 10
    print(f"path cost, 2550 paths of 100 samples: batched {batched * 1e3:.1f} ms, "
          f"one at a time {single * 1e3:.0f} ms  -> ratio {single / batched:.1f}x "
          f"({2550 / batched:,.0f} paths/s)")

    algo = get_algorithm("mdbo")
    seeds = list(range(30))
    t_batch = best_of(lambda: run_batch(algo, problem, 50, 50, seeds), repeat=1)
    t_serial = best_of(lambda: [minimize(algo, problem, 50, 50, s) for s in seeds], repeat=1)
    print(f"30 MDBO runs on map3 (pop 50, iters 50): batched {t_batch:.2f} s ({t_batch / 30 * 1e3:.0f} ms/run), "
          f"serial {t_serial:.2f} s ({t_serial / 30 * 1e3:.0f} ms/run) -> ratio {t_serial / t_batch:.1f}x")

    t_plan = best_of(lambda: plan("map3"), repeat=3)
    print(f"plan('map3') default budget, in process: {t_plan:.3f} s")
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "agrifly", "plan", "--map", "map3", "--out", "/tmp/agrifly-bench",
                    "--allow-infeasible"], check=True, capture_output=True)
    print(f"agrifly plan --map map3 (start-up, plan, three files incl. PNG): {time.perf_counter() - t:.2f} s wall")


if __name__ == "__main__":
    main()
