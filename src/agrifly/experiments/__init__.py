"""``agrifly reproduce``: re-run the paper's experiments and report ours beside its numbers.

Experiments: ``table3``, ``table5``, ``table7``, ``table8``, ``weights``, ``constraints``
and ``terrain`` (Fig. 1) under the paper's formulation; beyond the paper, ``evaluations``
(the paper's comparison at equal evaluations, with CMA-ES and differential evolution)
and ``flyable`` (every algorithm under agrifly's default terrain-following formulation).  Each writes ``NAME.csv`` and ``NAME.md`` into the output
directory; ``report.md`` and ``report.html`` assemble everything with the figures.
Runs are stored as they finish (``DIR/runs``) and reused on the next invocation.
"""

from __future__ import annotations

import shutil
import time

from ..errors import AgriflyInputError, require_int_at_least
from ..io.atomic import atomic_write_text, out_directory
from ..optimizers.bench import MAX_RUNS
from . import tables
from .configs import code_fingerprint
from .figures import constraints_figure, convergence_figure, paths_figure, terrain_figure, weights_figure
from .report import Section, to_html, to_markdown
from .runner import MAX_JOBS, default_jobs, run_all
from .store import RunStore

EXPERIMENTS = ("table3", "table5", "table7", "table8", "weights", "constraints", "terrain", "evaluations", "flyable")
TITLES = {
    "table3": "Table 3 and Fig. 4: DBO vs MDBO on the test functions",
    "table5": "Table 5 and Figs. 9-10: seven algorithms on three maps",
    "table7": "Table 7 and Figs. 11-12: ablation of the four strategies",
    "table8": "Table 8: irrigation indicators",
    "weights": "Figs. 5-8: single-factor weight study",
    "constraints": "Fig. 3: with and without the kinematic constraints",
    "terrain": "Fig. 1: the terrain",
    "evaluations": "Beyond the paper: equal iterations vs equal evaluations, with CMA-ES and DE",
    "flyable": "Beyond the paper: flyable plans under the terrain-following formulation",
}


def parse_only(text: str | None) -> list[str]:
    """The experiments named in ``text`` (comma-separated; None: all), each once."""
    if text is None:
        return list(EXPERIMENTS)
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:  # "" had run everything, "," nothing
        raise AgriflyInputError(f"only: name the experiments to run, from {', '.join(EXPERIMENTS)}")
    bad = [n for n in names if n not in EXPERIMENTS]
    if bad:
        raise AgriflyInputError(f"unknown experiment {bad[0]!r}; choose from {', '.join(EXPERIMENTS)}")
    return list(dict.fromkeys(names))


def reproduce(out="agrifly-reproduce", *, runs: int | None = None, only: str | None = None, jobs: int | None = None,
              executor: str = "local", scheduler: str | None = None, quick: bool = False,
              progress: bool | None = None) -> dict:
    """Run (or resume) the experiments and write tables, figures and the report.

    Returns ``{"sections": [...], "computed": n, "seconds": t}``.
    """
    names = parse_only(only)
    runs = require_int_at_least("runs", 3 if (quick and runs is None) else (30 if runs is None else runs), 2)
    jobs = default_jobs() if jobs is None else require_int_at_least("jobs", jobs, 1)
    if runs > MAX_RUNS or jobs > MAX_JOBS:  # 1e20 had overflowed in the pool and left a store behind
        raise AgriflyInputError(f"runs must be at most {MAX_RUNS:,} and jobs at most {MAX_JOBS}, got {runs:,} and {jobs:,}")
    if executor not in ("local", "dask"):
        raise AgriflyInputError(f"executor must be local or dask, got {executor!r}")
    if scheduler is not None and executor != "dask":
        raise AgriflyInputError("a scheduler is the dask executor's; the local one has none")
    out = out_directory(out)
    fresh = not out.exists()
    try:
        return _reproduce(out, names, runs, jobs, executor, scheduler, quick, progress)
    except AgriflyInputError:  # refused before any run was stored (a scheduler not reached): nothing left behind
        if fresh and out.exists() and not any(p.stat().st_size for p in (out / "runs").glob("*.jsonl")):
            shutil.rmtree(out)
        raise


def _reproduce(out, names, runs, jobs, executor, scheduler, quick, progress) -> dict:
    budget = tables.Budget.quick() if quick else tables.Budget()
    store = RunStore(out, code_fingerprint())
    seeds = list(range(runs))
    began = time.perf_counter()
    sections, computed = [], 0
    opts = dict(jobs=jobs, executor=executor, scheduler=scheduler, progress=progress)
    for name in names:
        t0 = time.perf_counter()
        section = Section(name, TITLES[name], indicative=", ".join(
            (["quick budget"] if quick else []) + ([f"{runs} runs, not the paper's 30"] if runs < 30 else [])))
        n_done = 0
        if name == "terrain":
            section.figure(terrain_figure(out), "Fig. 1: map1, map2 and map3 (docs/maps.md lists every hill)")
        elif name == "table3":
            cfgs = tables.table3_configs(budget)
            got, n_done = run_all(store, cfgs, seeds, label=name, **opts)
            res = tables.table3(got, seeds, budget, out, section)
            section.figure(convergence_figure(res["curves"], tables.FUNCTIONS, ("dbo", "mdbo"), out, "fig4_convergence.png",
                                              "Fig. 4: convergence on F1-F9", log=True), "Fig. 4: convergence curves")
        elif name in ("table5", "table7"):
            algorithms = tables.PEERS if name == "table5" else tables.ABLATIONS
            cfgs = tables.compare_configs(budget, algorithms)
            got, n_done = run_all(store, cfgs, seeds, label=name, **opts)
            builder = tables.table5 if name == "table5" else tables.table7
            res = builder(got, seeds, budget, out, section)
            figs = ("fig9_paths.png", "fig10_convergence.png") if name == "table5" else ("fig11_paths.png", "fig12_convergence.png")
            section.figure(paths_figure(got, res["best"], lambda a, m: tables.plan_config(budget, a, m), algorithms, out,
                                        figs[0], "best path of each algorithm"), f"{figs[0][:-4]}: best paths")
            section.figure(convergence_figure(res["curves"], tables.MAPS, algorithms, out, figs[1],
                                              "best-so-far cost per iteration (log scale; above 1e4: not flyable)",
                                              log=True), f"{figs[1][:-4]}: convergence")
        elif name == "table8":
            got, n_done = run_all(store, tables.table8_configs(budget), seeds, label=name, **opts)
            tables.table8(got, seeds, budget, out, section)
        elif name == "weights":
            got, n_done = run_all(store, tables.weights_configs(budget), seeds, label=name, **opts)
            res = tables.weights_table(got, seeds, budget, out, section)
            for i in range(4):
                section.figure(weights_figure(res["data"], i, tables.WEIGHT_VALUES, out), f"Fig. {5 + i}: weight w{i + 1}")
        elif name == "evaluations":
            got, n_done = run_all(store, tables.evaluations_configs(budget), seeds, label=name, **opts)
            tables.evaluations_table(got, seeds, budget, out, section)
        elif name == "flyable":
            got, n_done = run_all(store, tables.flyable_configs(budget), seeds, label=name, **opts)
            tables.flyable_table(got, seeds, budget, out, section)
        elif name == "constraints":
            cfgs = tables.constraints_configs(budget)
            got, n_done = run_all(store, cfgs, seeds, label=name, **opts)
            tables.constraints_table(got, seeds, budget, out, section)
            section.figure(constraints_figure(got, cfgs, seeds[0], out), "Fig. 3: without (a) and with (b) constraints")
        section.seconds = time.perf_counter() - t0
        section.runs_computed = n_done
        section.runs_total = 0 if name == "terrain" else len(seeds) * _n_configs(name, budget)
        computed += n_done
        tables.write_md(out, section)
        sections.append(section)
    total = time.perf_counter() - began
    mode = "quick" if quick else "full"
    intro = (f"agrifly reproduction ({mode} budget), {runs} runs per configuration, executor {executor}, {jobs} job(s). "
             f"{computed} runs computed in this invocation, {total:.1f} s in all"
             + (f"; {store.broken_lines} damaged store line(s) found and rerun" if store.broken_lines else "") + ".")
    timing = "\n".join(f"| {s.name} | {s.runs_total} | {s.runs_computed} | {s.seconds:.1f} |" for s in sections)
    header = (f"# agrifly: reproduction of the paper\n\n{intro}\n\n| experiment | runs | computed now | seconds |\n"
              f"|---|---|---|---|\n{timing}\n")
    atomic_write_text(out / "report.md", to_markdown(sections, header))
    atomic_write_text(out / "report.html", to_html(sections, "agrifly: reproduction of the paper", intro, out))
    return {"sections": sections, "computed": computed, "seconds": total, "broken_lines": store.broken_lines}


def _n_configs(name: str, budget) -> int:
    return len(set({
        "table3": tables.table3_configs,
        "table5": lambda b: tables.compare_configs(b, tables.PEERS),
        "table7": lambda b: tables.compare_configs(b, tables.ABLATIONS),
        "table8": tables.table8_configs,
        "weights": tables.weights_configs,
        "constraints": tables.constraints_configs,
        "evaluations": tables.evaluations_configs,
        "flyable": tables.flyable_configs,
    }[name](budget)))
