"""Running optimisers on the Table 2 test functions (``agrifly bench``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import AgriflyInputError, require_int_at_least
from . import algorithm_names, get_algorithm, run_batch
from .functions import FUNCTIONS, get_function


def derive_seed(base: int, run: int) -> int:
    """Seed of run ``run`` of an experiment seeded ``base``: independent streams per run.

    ``SeedSequence([base, run])`` hashed to one 32-bit integer, so neighbouring bases
    never share runs (``base + run`` would).
    """
    return int(np.random.SeedSequence([int(base), int(run)]).generate_state(1)[0])


@dataclass(frozen=True)
class BenchRecord:
    """One run: function, algorithm, seed, final best value and best-so-far curve."""

    function: str
    algorithm: str
    seed: int
    best: float
    curve: list[float]

    def to_dict(self) -> dict:
        return {"function": self.function, "algorithm": self.algorithm, "seed": self.seed,
                "best": self.best, "curve": self.curve}


#: The most runs per configuration a benchmark or a reproduction takes (their seeds are batched in memory).
MAX_RUNS = 10_000


def _names(value: str, universe: list[str], kind: str, lookup) -> list[str]:
    if value == "all":
        return list(universe)
    out = []
    for part in value.split(","):
        part = part.strip()
        lookup(part)  # raises a clear error for unknown names
        out.append(part.upper() if kind == "function" else part)
        if out[-1] in out[:-1]:  # "F1,F1" had counted each run twice
            raise AgriflyInputError(f"{kind} {part} given twice")
    return out


def run_bench(function="all", algorithm="all", runs=30, pop=30, iters=500, seed=0) -> list[BenchRecord]:
    """Run every (function, algorithm) pair for ``runs`` derived seeds, batched per pair.

    Parameters
    ----------
    function : str
        ``"F1"`` .. ``"F9"``, a comma list, or ``"all"``.
    algorithm : str
        A registered name, a comma list, or ``"all"``.
    runs, pop, iters : int
        Runs per pair (>= 1), population (>= 2), iterations (>= 1).
    seed : int
        Base seed; run k uses :func:`derive_seed` ``(seed, k)``.
    """
    functions = _names(function, list(FUNCTIONS), "function", get_function)
    algorithms = _names(algorithm, algorithm_names(), "algorithm", get_algorithm)
    runs = require_int_at_least("runs", runs, 1)
    if runs > MAX_RUNS:
        raise AgriflyInputError(f"runs must be at most {MAX_RUNS:,}, got {runs:,}")
    seed = require_int_at_least("seed", seed, 0)
    seeds = [derive_seed(seed, k) for k in range(runs)]
    records = []
    for fname in functions:
        problem = get_function(fname)
        for aname in algorithms:
            for res in run_batch(get_algorithm(aname), problem, pop, iters, seeds):
                records.append(BenchRecord(fname, aname, res.seed, res.cost, [float(c) for c in res.curve]))
    return records


def summary_table(records: list[BenchRecord]) -> str:
    """Table 3 style text: per function, best / mean / std of the final values per algorithm."""
    if not records:
        raise AgriflyInputError("no runs to summarise")
    lines = []
    functions = list(dict.fromkeys(r.function for r in records))
    for fname in functions:
        f = FUNCTIONS[fname]
        lines.append(f"{fname} {f.label} (D={f.dim}, [-{f.bound:g}, {f.bound:g}], min {f.minimum:.6g})")
        lines.append(f"  {'algorithm':<10} {'best':>12} {'mean':>12} {'std':>12} {'runs':>5}")
        for aname in dict.fromkeys(r.algorithm for r in records if r.function == fname):
            v = np.array([r.best for r in records if r.function == fname and r.algorithm == aname])
            lines.append(f"  {aname:<10} {v.min():>12.4e} {v.mean():>12.4e} {v.std(ddof=1) if v.size > 1 else 0.0:>12.4e} {v.size:>5}")
    return "\n".join(lines)
