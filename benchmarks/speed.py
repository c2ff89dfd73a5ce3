"""End-to-end speed of the command line against a baseline commit: start-up, plan and cover (issue 26).

    python benchmarks/speed.py [--baseline 14b4b3f] [--repeat 5] [--hill] [--dem-plans] [--keep]
                               [--worktree DIR] [--no-pycache] [--write docs/speed.md]

Issue 26's targets: ``agrifly plan --map map1`` median <= 0.8 s end to end (start-up, search,
every file); ``agrifly --help`` <= 0.3 s; ``agrifly cover`` of a 10 ha field <= 1.5 s, of a
100 ha field <= 4 s; each also as a ratio to today's code in the same run.

"Today's" is the baseline commit (``--baseline REV``, default 14b4b3f, the commit before the
start-up work), checked out with ``git worktree add --detach`` in a temporary directory (removed
at the end unless ``--keep``; ``--worktree DIR`` puts it, or finds an existing one, there).  The
current code is this working tree's ``src`` (uncommitted changes included).  Both trees run with
the same interpreter and installed packages: every command is its own process, as a user runs it,
``python -m agrifly ...`` with ``PYTHONPATH=<tree>/src`` and its working directory a temporary
directory.  Commands:

1. ``agrifly --help``;
2. ``agrifly plan --map map1 --out DIR``: every default output (path, summary, mission files,
   GeoJSON, KML, mission.html, plan.png, coverage.png), a fresh DIR each run;
3. ``agrifly cover`` on flat ground: a 2 km x 2 km .npy DEM of zeros (``--dem FILE --dem-cell 10
   --dem-origin 0,0``), a 400 x 250 m field (10 ha) and a 1000 x 1000 m field (100 ha), home
   100 m off their south-west corner 10 m up, ``--export none`` (a .npy DEM has no georeference,
   so the mission files, which need one, are refused without it), every other output (path,
   summary, cover.png, mission.html);
4. with ``--hill``: cover of map1's field "115,55;160,55;160,85;115,85" with the small sprayer
   of benchmarks/cover.py (10 m/s, 40 deg bank, 10 m swath, band 5-15 m, clearance 3 m, lanes
   at 8 m) and ``--allow-incomplete``; no target;
5. with ``--dem-plans``: ``agrifly plan --dem jacksboro.npz --aircraft aerosonde`` on missions 0, 2 and 7
   of ``benchmarks/ompl_peer.py`` (the Jacksboro DEM matplotlib ships; 2.3 km and 5 m up, 1.9 km and 74 m,
   1.7 km and 248 m: the two where OMPL's path passes every check, and one only a searched route
   flies), every default output; exit 3 is expected (their take-off or landing files fail), the
   plan is flyable; no target (issue 25 sets these plans against OMPL's time).

For each command: one unmeasured warm-up in each tree (bytecode and numba's cache are written
then), then ``--repeat`` runs (default 5) interleaved baseline, current, baseline, current, ...;
the median and least wall time of each, the ratio of the medians current / baseline and the
verdict against the absolute target.  The in-process time each run reports in its summary.json
(plan's ``wall_time_s``, the search; cover's ``timings_s.total``) is shown beside it: the rest is
start-up, imports and writing the files.

Bytecode: this machine's environment sets PYTHONDONTWRITEBYTECODE=1, so every process would
compile agrifly from source, which an installed agrifly never does.  The benchmark lifts it for
its child processes and points PYTHONPYCACHEPREFIX (and NUMBA_CACHE_DIR) at its temporary
directory, so that neither tree's source directory is written to; ``--no-pycache`` runs with the
environment as it is.

Then, for the current tree, where a default plan's time goes: ``python -X importtime`` totals
(the top-level cumulative times summed) of ``import agrifly.cli`` and of every import a default
plan makes in its process (the figure worker, a second spawned process, not counted), their
heaviest packages, and numba's share: ``from agrifly.flight.vertical import upper_envelope``, then
a first call on a (50, 200) array (importing numba and loading its compiled kernel) against a
second.  The machine and the date are recorded.  Nothing is asserted: it is a benchmark.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_BASELINE = "14b4b3f"
DEM_NODES, DEM_CELL_M = 201, 10.0  # 2 km x 2 km of flat ground
HOME = "400,400,10"
FIELD_10HA = "500,500;900,500;900,750;500,750"  # 400 x 250 m
FIELD_100HA = "500,500;1500,500;1500,1500;500,1500"  # 1000 x 1000 m
HILL_FIELD = "115,55;160,55;160,85;115,85"
SMALL = ["--airspeed", "10", "--max-bank", "40", "--swath", "10", "--spray-band", "5,15", "--min-clearance", "3",
         "--spray-agl", "8"]
MARK = "@@agrifly-speed-mark@@"


@dataclass
class Case:
    name: str
    argv: list[str]  # after "python -m agrifly"; "{out}" replaced by a fresh directory
    target_s: float | None
    summary: str | None = None  # which in-process time summary.json gives: "plan", "cover" or None
    runs: dict = field(default_factory=lambda: {"baseline": [], "current": []})


#: Missions of benchmarks/ompl_peer.py timed with --dem-plans (the aerosonde's).
DEM_PLAN_MISSIONS = (0, 2, 7)


def cases(tmp: Path, hill: bool, dem_plans: bool = False) -> list[Case]:
    dem = tmp / "flat-2km.npy"
    np.save(dem, np.zeros((DEM_NODES, DEM_NODES)))
    flat = ["--dem", str(dem), "--dem-cell", f"{DEM_CELL_M:g}", "--dem-origin", "0,0", "--home", HOME,
            "--export", "none", "--out", "{out}"]
    out = [Case("agrifly --help", ["--help"], 0.3),
           Case("agrifly plan --map map1", ["plan", "--map", "map1", "--out", "{out}"], 0.8, "plan"),
           Case("agrifly cover, flat, 10 ha", ["cover", "--field", FIELD_10HA, *flat], 1.5, "cover"),
           Case("agrifly cover, flat, 100 ha", ["cover", "--field", FIELD_100HA, *flat], 4.0, "cover")]
    if hill:
        out.append(Case("agrifly cover, map1 hill field (small sprayer)",
                        ["cover", "--map", "map1", "--field", HILL_FIELD, *SMALL, "--allow-incomplete",
                         "--out", "{out}"], None, "cover"))
    if dem_plans:
        sys.path.insert(0, str(ROOT / "benchmarks"))
        from flyable import jacksboro_npz
        from ompl_peer import draw_missions

        jacksboro = tmp / "jacksboro.npz"
        jacksboro_npz(jacksboro)
        missions = draw_missions(jacksboro, 15)
        for k in DEM_PLAN_MISSIONS:
            m = missions[k]
            out.append(Case(f"agrifly plan, Jacksboro DEM, aerosonde, mission {k} ({m['length_m'] / 1000:.1f} km, "
                            f"{m['dh_m']:.0f} m)", ["plan", "--dem", str(jacksboro), *m["argv"][2:],
                                                    "--aircraft", "aerosonde", "--out", "{out}"], None, "plan"))
    return out


def git(*a: str, cwd: Path = ROOT) -> str:
    try:
        return subprocess.run(["git", "-C", str(cwd), *a], check=False, capture_output=True, text=True,
                              timeout=60).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def make_worktree(rev: str, where: Path | None) -> tuple[Path, bool]:
    """A checkout of ``rev``: (its directory, whether this run created it)."""
    full = git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    if not full:
        sys.exit(f"speed.py: {rev!r} is no commit of {ROOT}")
    if where is not None and (where / "src" / "agrifly").is_dir():
        have = git("rev-parse", "HEAD", cwd=where)
        if have != full:
            sys.exit(f"speed.py: {where} holds {have[:10] or 'no checkout'}, not {rev} ({full[:10]})")
        return where, False
    path = where if where is not None else Path(tempfile.mkdtemp(prefix="agrifly-speed-")) / "base"
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), full],
                          check=False, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"speed.py: git worktree add failed: {proc.stderr.strip()}")
    return path, True


def remove_worktree(path: Path) -> None:
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)],
                          check=False, capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"speed.py: could not remove the worktree {path}: {proc.stderr.strip()}", file=sys.stderr)
    elif path.name == "base" and path.parent.name.startswith("agrifly-speed-"):
        shutil.rmtree(path.parent, ignore_errors=True)


def child_env(tree: Path, cache: Path | None) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    if cache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(cache / "pycache")
        env["NUMBA_CACHE_DIR"] = str(cache / "numba")
    return env


def check_tree(tree: Path, env: dict, cwd: Path) -> None:
    """Exit unless ``env`` imports agrifly from ``tree`` (PYTHONPATH ahead of the installed one)."""
    p = subprocess.run([sys.executable, "-c", "import agrifly; print(agrifly.__file__)"], cwd=cwd, env=env,
                       check=False, capture_output=True, text=True)
    got = Path(p.stdout.strip() or "?").resolve()
    if not got.is_relative_to((tree / "src").resolve()):
        sys.exit(f"speed.py: PYTHONPATH={tree / 'src'} imports agrifly from {got}, not from that tree")


def run_once(case: Case, env: dict, cwd: Path, out: Path) -> dict:
    argv = [a.replace("{out}", str(out)) for a in case.argv]
    began = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "agrifly", *argv], cwd=cwd, env=env, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, check=False)
    wall = time.perf_counter() - began
    run = {"wall_s": wall, "exit": proc.returncode, "stderr": proc.stderr.strip()[-300:], "inner_s": None,
           "files": []}
    if out.is_dir():
        run["files"] = sorted(p.name for p in out.iterdir())
        try:
            s = json.loads((out / "summary.json").read_text())
            run["inner_s"] = s["wall_time_s"] if case.summary == "plan" else s["timings_s"]["total"]
        except (OSError, ValueError, KeyError, TypeError):
            pass
        shutil.rmtree(out, ignore_errors=True)
    return run


def measure(all_cases: list[Case], trees: dict, envs: dict, work: Path, repeat: int) -> None:
    n = 0
    for case in all_cases:
        for tree in trees:  # warm-up, not measured
            n += 1
            w = run_once(case, envs[tree], work, work / f"run-{n}")
            print(f"  {case.name}, {tree}, warm-up: {w['wall_s']:.2f} s (exit {w['exit']})", file=sys.stderr,
                  flush=True)
        for i in range(repeat):
            for tree in trees:  # baseline, current, baseline, current, ...
                n += 1
                r = run_once(case, envs[tree], work, work / f"run-{n}")
                case.runs[tree].append(r)
                print(f"  {case.name}, {tree}, run {i + 1}: {r['wall_s']:.2f} s (exit {r['exit']})",
                      file=sys.stderr, flush=True)


def import_log(stderr: str) -> list[tuple[int, str, float, float]]:
    """(nesting level, module, self s, cumulative s) of every import ``-X importtime`` logged after MARK."""
    text = stderr.split(MARK, 1)[1] if MARK in stderr else stderr
    out = []
    for line in text.splitlines():
        if not line.startswith("import time:"):
            continue
        parts = line[len("import time:"):].split("|")
        if len(parts) != 3:
            continue
        try:
            own, cumulative = int(parts[0]), int(parts[1])
        except ValueError:  # the header line
            continue
        name = parts[2][1:]  # the log writes " | " before the name, indented two spaces a level
        level = (len(name) - len(name.lstrip(" "))) // 2
        out.append((level, name.strip(), own / 1e6, cumulative / 1e6))
    return out


def import_summary(log: list[tuple[int, str, float, float]], top: int) -> dict:
    """The total (top-level cumulative times summed), the module count and the heaviest packages
    (self times summed over each top-level package's modules, so that nothing is counted twice)."""
    by: dict[str, float] = {}
    for _, name, own, _ in log:
        root = name.split(".")[0]
        by[root] = by.get(root, 0.0) + own
    return {"total_s": sum(c for level, _, _, c in log if level == 0), "modules": len(log),
            "by_package": sorted(by.items(), key=lambda x: -x[1])[:top], "all_packages": by}


IMPORT_CLI = f"import sys\nsys.stderr.write({MARK!r} + '\\n'); sys.stderr.flush()\nimport agrifly.cli\n"
IMPORT_PLAN = ("import sys\n"
               "del sys._xoptions['importtime']  # the figure worker, a spawned process, would log too\n"
               f"sys.stderr.write({MARK!r} + '\\n'); sys.stderr.flush()\n"
               "from agrifly.cli import main\n"
               "sys.exit(main(sys.argv[1:]))\n")
NUMBA_SHARE = """import json, sys, time
import numpy as np
t0 = time.perf_counter()
from agrifly.flight.vertical import upper_envelope
t1 = time.perf_counter()
loaded = "numba" in sys.modules
z = np.random.default_rng(0).normal(0.0, 5.0, (50, 200))
s = np.linspace(0.0, 2000.0, 200)
upper_envelope(z, s, 30.0, 20)
t2 = time.perf_counter()
upper_envelope(z, s, 30.0, 20)
t3 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "numba_at_import": loaded, "first_s": t2 - t1, "second_s": t3 - t2}))
"""


def breakdown(env: dict, work: Path) -> dict:
    """Where a default plan's time goes, in the current tree."""
    res = {}
    res["python_s"] = min(_timed([sys.executable, "-c", "pass"], env, work) for _ in range(3))
    p = subprocess.run([sys.executable, "-X", "importtime", "-c", IMPORT_CLI], cwd=work, env=env,
                       check=False, capture_output=True, text=True)
    res["cli"] = import_summary(import_log(p.stderr), 6)
    out = work / "importtime-plan"
    began = time.perf_counter()
    p = subprocess.run([sys.executable, "-X", "importtime", "-c", IMPORT_PLAN, "plan", "--map", "map1", "--out",
                        str(out)], cwd=work, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                       check=False)
    res["plan_wall_s"] = time.perf_counter() - began
    res["plan_exit"] = p.returncode
    res["plan"] = import_summary(import_log(p.stderr), 10)
    res["plan_numba_s"] = sum(res["plan"]["all_packages"].get(k, 0.0) for k in ("numba", "llvmlite"))
    try:
        res["plan_search_s"] = json.loads((out / "summary.json").read_text())["wall_time_s"]
    except (OSError, ValueError, KeyError):
        res["plan_search_s"] = None
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run([sys.executable, "-c", NUMBA_SHARE], cwd=work, env=env, check=False, capture_output=True,
                       text=True)
    try:
        res["numba"] = json.loads(p.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        res["numba"] = {"error": p.stderr.strip()[-300:]}
    return res


def _timed(cmd: list[str], env: dict, cwd: Path) -> float:
    began = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=env, check=False)
    return time.perf_counter() - began


def stats(runs: list[dict]) -> dict:
    walls = [r["wall_s"] for r in runs]
    inner = [r["inner_s"] for r in runs if r["inner_s"] is not None]
    return {"median": statistics.median(walls) if walls else float("nan"), "min": min(walls, default=float("nan")),
            "inner": statistics.median(inner) if inner else None,
            "failed": [r for r in runs if r["exit"] != 0]}


def verdict(case: Case, current: float) -> str:
    if case.target_s is None:
        return "(no target)"
    if current <= case.target_s:
        return f"met (<= {case.target_s:g} s)"
    return f"not met (<= {case.target_s:g} s; {current / case.target_s:.1f}x over)"


def render(record: dict, all_cases: list[Case], bd: dict | None, command: str) -> str:
    m = record
    head = (f"Measured {m['date']} on {m['platform']} ({m['machine']}), {m['cores']} cores, Python {m['python']} "
            f"({m['executable']}); load average {m['load_before']} before, {m['load_after']} after "
            f"(other work was running on the machine). Baseline: {m['baseline']} ({m['baseline_subject']}). Current: "
            f"the working tree at {m['commit']}{' with uncommitted changes' if m['dirty'] else ''} (its src .py files "
            f"hash to {m['tree']}). {m['repeat']} interleaved runs per tree after one warm-up each; "
            f"bytecode {'cached (PYTHONPYCACHEPREFIX)' if m['pycache'] else 'as the environment has it'}; "
            f"{m['elapsed_s']:.0f} s in all. `{command}`")
    rows = [("| command | baseline median (min) s | current median (min) s | current / baseline | "
             "in-process s, baseline / current | target |"), "|---|---|---|---|---|---|"]
    notes = []
    for case in all_cases:
        b, c = stats(case.runs["baseline"]), stats(case.runs["current"])
        inner = ("-" if b["inner"] is None and c["inner"] is None else
                 f"{_f(b['inner'])} / {_f(c['inner'])}")
        rows.append(f"| `{case.name}` | {b['median']:.2f} ({b['min']:.2f}) | {c['median']:.2f} ({c['min']:.2f}) | "
                    f"{c['median'] / b['median']:.2f} | {inner} | {verdict(case, c['median'])} |")
        for tree, s in (("baseline", b), ("current", c)):
            said = {}  # each failure once, with the runs that gave it
            for r in s["failed"]:
                last = r["stderr"].splitlines()[-1] if r["stderr"] else ""
                said[(r["exit"], last)] = said.get((r["exit"], last), 0) + 1
            notes += [f"* {case.name}, {tree}: exit {code} ({k} of {len(case.runs[tree])} runs): {last}"
                      for (code, last), k in said.items()]
        fb = case.runs["baseline"][0]["files"] if case.runs["baseline"] else []
        fc = case.runs["current"][0]["files"] if case.runs["current"] else []
        if fb or fc:
            same = "the same" if fb == fc else f"baseline: {', '.join(fb)}"
            notes.append(f"* {case.name}: files written, current: {', '.join(fc) or 'none'} ({same})")
    out = [head, "", *rows, "", *notes]
    if bd:
        n = bd["numba"]
        out += ["", "### Where a default plan's time goes (current tree)", "",
                "| part | s |", "|---|---|",
                f"| interpreter start-up (`python -c pass`, least of 3) | {bd['python_s']:.3f} |",
                (f"| `import agrifly.cli` (`-X importtime`, top-level cumulative summed; {bd['cli']['modules']} "
                 f"modules) | {bd['cli']['total_s']:.3f} |"),
                (f"| every import of `plan --map map1` in its process (the same; {bd['plan']['modules']} modules) | "
                 f"{bd['plan']['total_s']:.3f} |"),
                f"| of which numba and llvmlite (their modules' self times) | {bd['plan_numba_s']:.3f} |",
                f"| the search (summary.json `wall_time_s`) of that run | {_f(bd['plan_search_s'])} |",
                f"| that run end to end (under `-X importtime`, exit {bd['plan_exit']}) | {bd['plan_wall_s']:.3f} |"]
        if "error" in n:
            out.append(f"| numba share | failed: {n['error']} |")
        else:
            out += [(f"| `from agrifly.flight.vertical import upper_envelope` (numba loaded: "
                     f"{'yes' if n['numba_at_import'] else 'no'}) | {n['import_s']:.3f} |"),
                    (f"| first `upper_envelope` call, (50, 200) array (numba imported, its kernel loaded from the "
                     f"cache) | {n['first_s']:.3f} |"),
                    f"| second call | {n['second_s']:.4f} |",
                    f"| numba's share of a run (first call - second call) | {n['first_s'] - n['second_s']:.3f} |"]
        out += ["", "Heaviest packages (self times of their modules summed, s) of `import agrifly.cli`: "
                + ", ".join(f"{k} {t:.3f}" for k, t in bd["cli"]["by_package"]) + "; of a default plan: "
                + ", ".join(f"{k} {t:.3f}" for k, t in bd["plan"]["by_package"]) + "."]
    return "\n".join(out) + "\n"


def _f(x) -> str:
    return "-" if x is None else f"{x:.2f}"


METHOD = """# Speed of the command line (issue 26)

`benchmarks/speed.py` times the commands a user types, each as its own process, in the current
working tree and in a baseline commit checked out beside it, in the same run. Issue 26's targets:
`agrifly plan --map map1` median <= 0.8 s end to end (start-up, search, every file); `agrifly
--help` <= 0.3 s; `agrifly cover` of a 10 ha field <= 1.5 s and of a 100 ha field <= 4 s; each also
as a ratio to today's code. Rerun:

    python benchmarks/speed.py --write docs/speed.md

(`--baseline REV` another baseline, default 14b4b3f; `--repeat N` runs per tree, default 5;
`--hill` adds a small hill-field cover, `--dem-plans` three plans over a DEM; `--keep` keeps the baseline worktree, `--worktree DIR`
puts it, or reuses one, there; `--no-pycache` runs with the environment's bytecode setting; see
below.) About four minutes on 2 cores, more when the machine is busy (the results say how long).

## What is measured

**The two trees.** *Baseline*: commit {baseline} ({default_note}).
It is checked out with `git worktree add --detach` in a temporary directory and removed at the
end. *Current*: this working tree's `src`, uncommitted changes included. Both run
with the same interpreter and installed packages: `python -m agrifly ...` with
`PYTHONPATH=<tree>/src` (ahead of the editable install on `sys.path`; each tree's `agrifly.__file__`
is checked before anything is timed), the working directory a temporary directory, stdout
discarded, the wall time of the whole process measured from the parent (start-up, imports,
search, every file written, the figure worker joined).

**The commands.**

1. `agrifly --help`.
2. `agrifly plan --map map1 --out DIR`: every default output (path.csv, summary.json, the mission
   files, path.geojson, path.kml, mission.html, plan.png, coverage.png), a fresh DIR each run.
3. `agrifly cover --field F --dem flat.npy --dem-cell 10 --dem-origin 0,0 --home 400,400,10
   --export none --out DIR` on flat ground: a 201 x 201 .npy DEM of zeros (2 km x 2 km, 10 m
   cells), F a 400 x 250 m field (`500,500;900,500;900,750;500,750`, 10 ha) or a 1000 x 1000 m one
   (`500,500;1500,500;1500,1500;500,1500`, 100 ha), home 100 m off their south-west corner 10 m up,
   the default aircraft and sprayer. A .npy DEM has no georeference: the mission files (which
   give latitude and longitude) are refused without `--export none`, so these runs write path.csv,
   summary.json, cover.png and mission.html only.
4. With `--hill` only: `agrifly cover --map map1 --field "115,55;160,55;160,85;115,85" --airspeed 10
   --max-bank 40 --swath 10 --spray-band 5,15 --min-clearance 3 --spray-agl 8 --allow-incomplete`,
   the small sprayer of benchmarks/cover.py on a hill flank, every output; no target.
5. With `--dem-plans` only: `agrifly plan --dem jacksboro.npz --start-geo ... --end-geo ... --aircraft
   aerosonde --out DIR` on missions 0, 2 and 7 of `benchmarks/ompl_peer.py` (matplotlib's Jacksboro
   DEM; 2.3 km and 5 m up, 1.9 km and 74 m, 1.7 km and 248 m: the two missions where OMPL's path passes
   every check, and one that only a searched route flies), every default output; their plans are
   flyable and their take-off or landing files fail (exit 3, as in `docs/ompl-peer.md`); no target.

**The interleaving.** For each command one unmeasured warm-up in each tree (the bytecode and
numba's compiled kernel are cached then, as after any first run), then the repetitions
interleaved baseline, current, baseline, current, ... so that both trees see the same load. The
table gives the median and the least wall time of each, the ratio of the medians current /
baseline, and the verdict of the current median against the absolute target. The machine is
shared and its load varies: the ratio, measured under the same load, is the steadier figure.
*In-process s* is the median time the run reports itself in summary.json (plan: `wall_time_s`,
the search with its restarts and polish; cover: `timings_s.total`, lanes, transits, profile and
evaluation): the rest of the end-to-end time is start-up, imports and the outputs.

**Bytecode.** The environment of this machine sets `PYTHONDONTWRITEBYTECODE=1`: every process
would compile agrifly's modules from source, which an installed agrifly never does. The benchmark
removes it from its children's environment and sets `PYTHONPYCACHEPREFIX` and `NUMBA_CACHE_DIR`
to its temporary directory, so that the bytecode and numba's cache are kept for both trees
without writing into either source directory. `--no-pycache` keeps the environment as it is.

**Where a default plan's time goes** (current tree only): the interpreter's own start-up
(`python -c pass`); `python -X importtime -c "import agrifly.cli"`, the top-level cumulative times
summed (what every command pays before its arguments parse); the same over a whole default plan
run in-process (`agrifly.cli.main(["plan", "--map", "map1", ...])`: every module the plan imports
in its process; the figure worker, a second process spawned to draw the PNGs, is not logged), with
numba's part and the plan's search time; and numba's share measured directly in a fresh process:
`from agrifly.flight.vertical import upper_envelope`, a first call on a (50, 200) array (which
imports numba and loads the compiled kernel from its cache), and a second call. `-X importtime`
adds its own overhead; these figures are a breakdown, not the benchmark.

Nothing is asserted: tests never assert timings.

"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=DEFAULT_BASELINE, metavar="REV",
                    help=f"the commit compared against (default {DEFAULT_BASELINE})")
    ap.add_argument("--repeat", type=int, default=5, metavar="N", help="measured runs per command and tree (default 5)")
    ap.add_argument("--hill", action="store_true", help="also cover a small field on map1's hills (no target)")
    ap.add_argument("--dem-plans", action="store_true", help="also plan three Jacksboro DEM missions (no target)")
    ap.add_argument("--worktree", default=None, metavar="DIR", type=Path,
                    help="check the baseline out here (or reuse the checkout already here)")
    ap.add_argument("--keep", action="store_true", help="keep the baseline worktree")
    ap.add_argument("--no-pycache", action="store_true",
                    help="run with the environment's bytecode setting (no PYTHONPYCACHEPREFIX, no NUMBA_CACHE_DIR)")
    ap.add_argument("--no-breakdown", action="store_true", help="skip where a default plan's time goes")
    ap.add_argument("--write", default=None, metavar="FILE", help="write the page (method and results) to FILE")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    t0 = time.perf_counter()
    command = ("python benchmarks/speed.py " + " ".join(sys.argv[1:])).strip()
    src = ROOT / "src" / "agrifly"
    record = {"date": time.strftime("%Y-%m-%d %H:%M %Z"), "platform": platform.platform(),
              "machine": platform.machine(), "cores": os.cpu_count(), "python": platform.python_version(),
              "executable": sys.executable, "load_before": _load(), "repeat": args.repeat,
              "commit": git("rev-parse", "--short", "HEAD"),
              "dirty": bool(git("status", "--porcelain", "--untracked-files=no")),
              "tree": hashlib.sha256(b"".join(f.read_bytes() for f in sorted(src.rglob("*.py")))).hexdigest()[:12],
              "baseline": git("rev-parse", "--short", args.baseline),
              "baseline_subject": git("log", "-1", "--format=%s", args.baseline)[:90] + "...",
              "pycache": not args.no_pycache}
    base, created = make_worktree(args.baseline, args.worktree)
    print(f"baseline {record['baseline']} at {base}", file=sys.stderr, flush=True)
    try:
        with tempfile.TemporaryDirectory(prefix="agrifly-speed-run-") as tmp:
            work = Path(tmp)
            cache = None if args.no_pycache else work / "cache"
            trees = {"baseline": base, "current": ROOT}
            envs = {k: child_env(v, cache) for k, v in trees.items()}
            for k, v in trees.items():
                check_tree(v, envs[k], work)
            all_cases = cases(work, args.hill, args.dem_plans)
            measure(all_cases, trees, envs, work, args.repeat)
            bd = None if args.no_breakdown else breakdown(envs["current"], work)
    finally:
        if created and not args.keep:
            remove_worktree(base)
        elif created:
            print(f"kept the baseline worktree at {base} (git -C {ROOT} worktree remove --force {base})",
                  file=sys.stderr)
    record["load_after"] = _load()
    record["elapsed_s"] = time.perf_counter() - t0
    text = render(record, all_cases, bd, command)
    print(text)
    if args.write:
        note = ("the commit before the start-up work, \"today's\" of the issue" if record["baseline"]
                == git("rev-parse", "--short", DEFAULT_BASELINE) else f"given by --baseline {args.baseline}")
        method = METHOD.replace("{baseline}", record["baseline"]).replace("{default_note}", note)
        Path(args.write).write_text(method + "## Results\n\n" + text)
    return 0


def _load() -> str:
    try:
        return ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


if __name__ == "__main__":
    sys.exit(main())
