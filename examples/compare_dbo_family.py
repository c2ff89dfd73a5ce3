"""DBO, MDBO and the ablations on the three preset maps under the paper's protocol.

    python examples/compare_dbo_family.py [RUNS]

Pop 50, 50 iterations, start (0,0,10), end (200,200,30), default aircraft and weights,
RUNS seeds (default 30).  Prints per map and algorithm: feasible runs, median and
best objective of the feasible runs, median geometric length of the feasible runs,
and a one-sided Mann-Whitney p-value of "MDBO cost < other cost" (needs scipy).
The full reproduction harness (tables, statistics, figures) is a later issue.
"""

from __future__ import annotations

import sys

import numpy as np

from agrifly import make_problem
from agrifly.optimizers import DBO, get_algorithm, run_batch


def main(runs: int = 30) -> None:
    from scipy.stats import mannwhitneyu

    names = ["random", "dbo", "dbo123", "dbo124", "dbo134", "dbo234", "mdbo"]
    algorithms = {n: get_algorithm(n) for n in names}
    algorithms["mdbo-pull"] = DBO(name="mdbo-pull", chaotic_init=True, golden_sine=True,
                                  dynamic_weight=True, gauss_cauchy=True, steal_form="pull")
    seeds = list(range(runs))
    print("| map | algorithm | feasible | median objective (feasible) | best objective | "
          "median length m (feasible) | p(MDBO < it) |")
    print("|---|---|---|---|---|---|---|")
    for map_name in ("map1", "map2", "map3"):
        problem = make_problem(map_name)
        costs, rows = {}, []
        for name, algo in algorithms.items():
            results = run_batch(algo, problem, 50, 50, seeds)
            cost = np.array([r.cost for r in results])
            feas = cost < problem.penalty.constant  # the penalty constant marks infeasible runs
            paths = problem.encoding.decode(np.array([r.x for r in results]))
            objective = problem.objective_of_paths(paths)
            length = problem.terms_of_paths(paths)["F1"]
            costs[name] = cost
            med = f"{np.median(objective[feas]):.1f}" if feas.any() else "-"
            best = f"{objective[feas].min():.1f}" if feas.any() else "-"
            mlen = f"{np.median(length[feas]):.1f}" if feas.any() else "-"
            rows.append((name, f"{feas.sum()}/{runs}", med, best, mlen))
        for name, feas, med, best, mlen in rows:
            p = "" if name == "mdbo" else f"{mannwhitneyu(costs['mdbo'], costs[name], alternative='less').pvalue:.3g}"
            print(f"| {map_name} | {name} | {feas} | {med} | {best} | {mlen} | {p} |")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 30)
