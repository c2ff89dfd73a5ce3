"""Does agrifly fly farther than it must because its objective asks it to, or because its search misses
the shorter path?  Each default plan against the straight route through the same encoding (issue 25).

    python benchmarks/straight_route.py [--missions 15] [--weights paper|W1,W2,W3,W4 ...] [--write docs/straight-route.md]

Issue 25 asks agrifly to be "shorter or equal in median" than OMPL where OMPL's path passes the
checks; where it does (`docs/ompl-peer.md`), OMPL flies about the direct distance and agrifly 1.1
times it.  agrifly minimises the paper's objective (Eq. 6, ``w1 F1 + w2 F2 + w3 F3 + w4 F4``:
length, altitude fluctuation, turning, pitch), not the length.  For each mission this benchmark
plans as ``agrifly plan`` does (in process, default settings) and evaluates, with the first-stage
problem of that plan (:func:`agrifly.planning.plan.make_problem`: the terrain-following encoding,
its weights, penalties and ``n_samples``), the **straight route**: every cross-track offset 0,
with the plan's own heights above ground, and with each height at the band's bounds and middle
(8, 19, 30 m for the default band), the best of those four kept.  Both paths are judged by
:func:`agrifly.flight.feasibility.check_path` (the plan's margin and hazards) and scored by Eq. 6
with the same problem (:meth:`~agrifly.planning.problem.PathProblem.objective_of_paths`, on each
path's own samples).  Verdicts:

* **the objective prefers the plan**: the straight route is flyable and scores worse (higher Eq. 6);
* **the search missed it**: the straight route is flyable and scores better than the plan;
* **not flyable straight**: no straight candidate passes the checks (the detour is needed);
* **the same (within 0.1 %)**: both flyable, Eq. 6 within 0.1 %.

Eq. 6 sums over samples (F2, F3): the two values compare where both paths have the same number of
samples (a plan along a searched route or with helices has more).

Missions: the 15 Jacksboro missions of ``benchmarks/ompl_peer.py`` (1-3 km, ends 60 m above ground)
with each preset, and the three preset maps with the generic aircraft.  ``--weights`` plans (and
scores) with other Eq. 6 weights than the paper's (``paper``), e.g. ``1,0,0,0`` for the length
alone; given several times, one table each.  Nothing
is asserted.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import platform
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import write_page  # noqa: E402
from flyable import jacksboro_npz  # noqa: E402
from ompl_peer import PRESETS, draw_missions  # noqa: E402

MARKER = "<!-- results -->"


def compare(argv: list[str]) -> dict:
    """Plan one mission and score the straight route through its first-stage encoding."""
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec
    from agrifly.flight.feasibility import check_path
    from agrifly.planning.plan import make_problem, plan

    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):
        warnings.simplefilter("ignore")
        spec = plan_spec(build_parser().parse_args(["plan", *argv]))
    began = time.perf_counter()
    res = plan(spec)
    wall = time.perf_counter() - began
    problem = make_problem(spec)
    n = problem.encoding.n_nodes
    ac, hz = spec.flight_aircraft, spec.safety.hazards
    lo, hi = problem.lower[n:], problem.upper[n:]
    heights = [lo, 0.5 * (lo + hi), hi]
    if res.problem.dim == problem.dim and res.route_search is None:
        heights.insert(0, np.asarray(res.result.x[n:], float))
    best = None
    for h in heights:
        x = np.concatenate([np.zeros(n), np.clip(h, lo, hi)])
        path = problem.encoding.decode(x[None])[0]
        rep = check_path(path, spec.site.terrain, ac, hz)
        f = float(problem.objective_of_paths(path[None])[0])
        key = (not rep.feasible, f)
        if best is None or key < best[0]:
            best = (key, rep, f)
    _, rep, f = best
    plan_f = float(problem.objective_of_paths(res.path[None])[0])
    if not rep.feasible:
        verdict = "not flyable straight"
    elif not res.feasibility.feasible:
        verdict = "the search missed it (the plan is not flyable)"
    else:
        verdict = ("the same (within 0.1 %)" if abs(f - plan_f) <= 1e-3 * abs(plan_f) else
                   "the objective prefers the plan" if f > plan_f else "the search missed it")
    stage = "route" if res.route_search is not None and res.route_search.route is not None else (
        "helices" if res.problem.dim != problem.dim else "offsets")
    return {"flyable": bool(res.feasibility.feasible), "length_m": float(res.feasibility.length_m), "eq6": plan_f,
            "samples": len(res.path), "stage": stage, "wall_s": wall, "straight_flyable": bool(rep.feasible),
            "straight_length_m": float(rep.length_m), "straight_eq6": f, "straight_samples": problem.encoding.n_samples,
            "verdict": verdict,
            "why_straight": "" if rep.feasible else rep.problems()[0] if rep.problems() else ""}


def table(missions, weights: str | None) -> str:
    """The table and verdict counts of every mission planned with ``weights`` (None: the paper's)."""
    extra = ["--weights", weights] if weights else []
    jobs = [("generic", m, ["--map", m, *extra]) for m in ("map1", "map2", "map3")]
    jobs += [(p, m["label"], m["argv"] + ["--aircraft", p, *extra]) for p in PRESETS for m in missions]
    rows = ["| aircraft | mission | plan flyable (stage) | plan km | plan Eq. 6 (samples) | straight flyable | straight km | "
            "straight Eq. 6 (samples) | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    verdicts: dict[str, list[str]] = {}
    for name, label, argv in jobs:
        c = compare(argv)
        verdicts.setdefault(name, []).append(c["verdict"])
        why = f" ({c['why_straight'][:90]})" if c["why_straight"] else ""
        rows.append(f"| {name} | {label} | {'yes' if c['flyable'] else 'no'} ({c['stage']}) | "
                    f"{c['length_m'] / 1000:.2f} | {c['eq6']:.1f} ({c['samples']}) | "
                    f"{'yes' if c['straight_flyable'] else 'no'} | {c['straight_length_m'] / 1000:.2f} | "
                    f"{c['straight_eq6']:.1f} ({c['straight_samples']}) | {c['verdict']}{why} |")
        print(rows[-1], flush=True)
    lines = [f"* {name}: " + ", ".join(f"{v} {vs.count(v)}" for v in sorted(set(vs))) for name, vs in verdicts.items()]
    title = f"### Weights {weights}" if weights else "### The paper's weights (the default)"
    return title + "\n\n" + "\n".join(rows) + "\n\n" + "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions", type=int, default=15)
    ap.add_argument("--weights", metavar="W1,W2,W3,W4", action="append",
                    help="Eq. 6 weights of the plans, 'paper' for the default; repeat for several tables")
    ap.add_argument("--write", metavar="FILE", help="write the results under the page's marker")
    args = ap.parse_args()
    weights = [None if w == "paper" else w for w in (args.weights or ["paper"])]
    began = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        dem = Path(tmp) / "jacksboro.npz"
        jacksboro_npz(dem)
        missions = draw_missions(dem, args.missions)
        tables = [table(missions, w) for w in weights]
    given = "".join(f" --weights {w or 'paper'}" for w in weights) if args.weights else ""
    head = (f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} on {platform.machine()}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}: `python benchmarks/straight_route.py "
            f"--missions {args.missions}{given}` ({time.perf_counter() - began:.0f} s).\n\n")
    text = head + "\n".join(tables)
    print(text)
    if args.write:
        write_page(args.write, "# The straight route against agrifly's plan\n\n" + __doc__.split("\n\n", 2)[2]
                   .split("\n\n    ")[0] + "\n\n", MARKER, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
