"""One run configuration of the reproduction harness, its fingerprint, and how to execute it.

A :class:`RunConfig` says everything a run depends on besides its seed.  Its
fingerprint hashes the configuration *and* the source of the modules that compute a
run, so stored runs are reused only while both are unchanged.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

_PACKAGE = Path(__file__).resolve().parents[1]
#: Modules whose code decides a run's numbers (report formatting is not among them).
_COMPUTING = ["optimizers", "aircraft.py", "benchmark_functions.py", "cost.py", "feasibility.py", "geometry.py", "profile.py",
              "irrigation.py", "maps.py", "path.py", "planner.py", "spray.py", "terrain.py", "experiments/configs.py"]


def code_fingerprint() -> str:
    """SHA-256 (16 hex digits) of the source files that compute runs."""
    h = hashlib.sha256()
    for rel in _COMPUTING:
        p = _PACKAGE / rel
        files = sorted(p.rglob("*.py")) if p.is_dir() else [p]
        for f in files:
            h.update(str(f.relative_to(_PACKAGE)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class RunConfig:
    """What a run depends on, besides its seed.

    ``kind`` is ``"plan"`` (a path-planning problem on a preset map) or ``"bench"``
    (a Table 2 function).  ``metrics`` adds per-run extras: ``"irrigation"`` stores the
    CR/OR/U of the best path in both counting modes.
    """

    kind: str
    algorithm: str
    pop: int
    iters: int
    problem: str  # map name or function name
    weights: tuple = (0.3, 0.3, 0.65, 1.0)
    kinematic_penalty: bool = True
    start: tuple = (0.0, 0.0, 10.0)
    end: tuple = (200.0, 200.0, 30.0)
    metrics: str = ""
    formulation: str = "paper"
    restarts: int = 0
    patience: int = 0  # 0: every iteration
    give_up: int = 0  # 0: never restart before the last iteration

    def key(self, code: str) -> str:
        """Fingerprint of this configuration under code fingerprint ``code``."""
        payload = json.dumps({**asdict(self), "code": code}, sort_keys=True, default=list)
        return hashlib.sha256(payload.encode()).hexdigest()[:20]

    def to_json(self) -> dict:
        return json.loads(json.dumps(asdict(self), default=list))


def execute(config: RunConfig, seeds: list[int]) -> list[dict]:
    """Run ``config`` for ``seeds`` (batched) and return one record per seed.

    Runs in worker processes: everything it needs comes from its arguments.
    """
    from ..optimizers import get_algorithm, run_batch

    algo = get_algorithm(config.algorithm)
    began = time.perf_counter()
    if config.kind == "bench":
        from ..benchmark_functions import get_function

        results = run_batch(algo, get_function(config.problem), config.pop, config.iters, seeds)
        elapsed = time.perf_counter() - began
        return [{"seed": r.seed, "cost": r.cost, "curve": r.curve.tolist(), "evaluations": r.evaluations,
                 "time_s": elapsed / len(seeds)} for r in results]

    from ..planner import finish

    from ..planner import solve

    problem = _problem(config)
    solved = solve(problem, algo, config.pop, config.iters, seeds, restarts=config.restarts,
                   patience=config.patience or None, give_up=config.give_up or None)
    elapsed = time.perf_counter() - began
    records = []
    for r, attempts in solved:
        plan = finish(problem, r, config.pop, config.iters, config.problem, attempts=attempts)
        f = plan.feasibility
        rec = {
            "seed": r.seed, "cost": r.cost, "objective": plan.objective, "terms": plan.terms,
            "length_m": plan.length_m, "feasible": f.feasible, "min_clearance_m": f.min_clearance_m,
            "min_turn_radius_m": f.min_turn_radius_m, "max_climb_deg": f.max_climb_deg,
            "max_dive_deg": f.max_dive_deg, "curve": r.curve.tolist(), "x": r.x.tolist(),
            "evaluations": r.evaluations, "time_s": elapsed / len(seeds), "attempts": attempts,
            "iterations": r.iterations,
        }
        if config.metrics == "irrigation":
            from ..irrigation import IrrigationSettings, evaluate_irrigation

            for mode in ("passes", "samples"):
                rep = evaluate_irrigation(plan.path, plan.terrain, problem.aircraft, IrrigationSettings(counting=mode),
                                          with_deposition=False)
                rec[f"irrigation_{mode}"] = {k: rep[k] for k in ("coverage_rate", "overlap_ratio", "uniformity")}
        records.append(rec)
    return records


def _problem(config: RunConfig):
    from ..planner import make_problem

    return make_problem(config.problem, config.start, config.end, weights=config.weights,
                        kinematic_penalty=config.kinematic_penalty, formulation=config.formulation)


def decode_path(config: RunConfig, x) -> np.ndarray:
    """The sampled path of a stored plan run's best vector."""
    return _problem(config).encoding.decode(np.asarray(x, dtype=float))
