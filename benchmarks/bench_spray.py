"""Speed of the spray evaluation: 1,000 paths of 200 samples on a 200 x 200 grid.

    python benchmarks/bench_spray.py

Baseline in the same run: the same coverage counted one path at a time (batch of 1),
so the ratio shows what batching over paths buys.  Target (issue 4): the batch under
2 s on the 2-core development machine.
"""

from __future__ import annotations

import time

import numpy as np

from agrifly import make_problem
from agrifly.spray.deposit import CoverageGrid, coverage_counts
from agrifly.spray.indicators import indicators


def main() -> None:
    problem = make_problem("map1", n_samples=200)
    rng = np.random.default_rng(0)  # 1000 random paths of the encoding: varied, long, curvy
    X = problem.lower + rng.random((1000, problem.dim)) * (problem.upper - problem.lower)
    paths = problem.encoding.decode(X)
    grid = CoverageGrid(problem.encoding.terrain.bounds, 1.0)
    for counting in ("passes", "samples"):
        t = time.perf_counter()
        counts = coverage_counts(paths, grid, 20.0, counting)
        reports = [indicators(c) for c in counts]
        batch = time.perf_counter() - t
        t = time.perf_counter()
        for p in paths[:50]:
            indicators(coverage_counts(p, grid, 20.0, counting))
        single = (time.perf_counter() - t) * 20
        print(f"{counting}: 1000 paths x 200 samples on 200 x 200 cells: batched {batch:.2f} s "
              f"(one path at a time, extrapolated from 50: {single:.2f} s, ratio {single / batch:.1f}x); "
              f"mean CR {np.mean([r['coverage_rate'] for r in reports]):.3f}")


if __name__ == "__main__":
    main()
