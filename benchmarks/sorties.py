"""How a cover mission is split into sorties by its tank and endurance, in this tree and a baseline commit.

    python benchmarks/sorties.py [--baseline REV] [--write docs/sorties.md]

Each case is one ``agrifly cover ... --json --export none --no-figure`` process per tree, run as a user
would (``PYTHONPATH=<tree>/src``; the baseline checked out with ``git worktree add --detach`` beside this
one, as ``benchmarks/speed.py`` does).  Reported per case and tree: the exit status, the number of
sorties, the mission's flight time, the fullest and the emptiest sortie's liquid, the longest sortie's
flight against the time a sortie may fly (the usable endurance less the take-off and landing), and the
first line of a refusal.  Fields:

* flat ground (local metres, 5 m cells), a 300 x 200 m field 50 m from home, the default aircraft
  (15 m/s, 20 m swath, 18 L/min): tanks of 5, 8 and 9 L (one tank sprays 250, 400 and 450 m of lane) and
  endurances of 2, 2.5 and 3 min;
* flat ground, a 6 ha field 140 m from home: endurances of 1.7-2.0 min (sorties of 69-79 s of flight), one
  in a 4 m/s wind and one ending at a point 700 m east and north of the origin (home at 200, 200);
* the synthetic valley side of the tests (``agrifly.terrain.presets.hillside``, slopes up to 18 deg) and
  its 10 ha square, with climb and dive limits of 3 and 2 deg and a 7.4 L tank (the profile holds two
  thirds of the lanes out of the band: the tank is spent on what it sprays);
* flat geographic ground, the aerosonde preset (its 2.5 L tank, 25 m/s) on a 9 ha field 350 m from home
  with 3 min of endurance (a sortie's take-off and landing fly 33 s of its 144 s).

Nothing here is a test: tests never assert timings.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import emit  # noqa: E402
from speed import ROOT, child_env, git, make_worktree, remove_worktree  # noqa: E402

RECT = "50,50;350,50;350,250;50,250"


def grounds(tmp: Path) -> dict[str, list[str]]:
    """The DEM flags of each ground, its files written into ``tmp``."""
    from agrifly.terrain.presets import hillside

    np.save(tmp / "flat.npy", np.zeros((161, 161)))
    np.save(tmp / "flat100.npy", np.full((101, 101), 100.0))
    np.save(tmp / "hillside.npy", np.asarray(hillside().heights))
    np.savez(tmp / "geo.npz", heights=np.zeros((301, 301)), cell=np.array([0.0001, 0.0001]),
             origin=np.array([-84.3, 36.5]), crs="geographic")
    return {"flat": ["--dem", str(tmp / "flat.npy"), "--dem-cell", "5", "--dem-origin", "-200,-200", "--home", "0,0,10"],
            "flat100": ["--dem", str(tmp / "flat100.npy"), "--dem-cell", "10", "--dem-origin", "0,0", "--home",
                        "200,200,110"],
            "hillside": ["--dem", str(tmp / "hillside.npy"), "--dem-cell", "5", "--dem-origin", "0,0"],
            "geo": ["--dem", str(tmp / "geo.npz"), "--home", "-400,-400,25", "--aircraft", "aerosonde",
                    "--spray-agl", "22"]}


def cases(g: dict[str, list[str]]) -> list[tuple[str, list[str]]]:
    out = [(f"flat 6 ha, tank {t} L", [*g["flat"], "--field", RECT, "--tank", t]) for t in ("5", "8", "9")]
    out += [(f"flat 6 ha, endurance {e} min", [*g["flat"], "--field", RECT, "--endurance", e]) for e in ("2", "2.5", "3")]
    far = [*g["flat100"], "--field", "300,300;600,300;600,500;300,500"]
    out += [(f"flat 6 ha 140 m away, endurance {e} min", [*far, "--endurance", e]) for e in ("1.7", "1.8", "1.85", "1.9",
                                                                                              "2.0")]
    out += [("flat 6 ha 140 m away, endurance 2.2 min, wind 4 m/s from the east",
             [*far, "--endurance", "2.2", "--wind", "4,90"]),
            ("flat 6 ha 140 m away, endurance 2 min, the end 700 m east and north", [*far, "--endurance", "2", "--end",
                                                                                    "700,700,110"])]
    hill_home = ["--home", "100,100,10.5"]  # 10 m above the valley floor at (100, 100), as the tests
    out += [(f"hillside 10 ha, {d} deg limits, tank 7.4 L", [*g["hillside"], *hill_home, "--field",
             "350,350;666,350;666,666;350,666", "--max-climb", d, "--max-dive", d, "--tank", "7.4", "--angle", "0"])
            for d in ("3", "2")]
    out += [("aerosonde 9 ha, endurance 3 min", [*g["geo"], "--field", "-150,-150;150,-150;150,150;-150,150",
                                                 "--endurance", "3"])]
    return out


def run(tree: Path, args: list[str], cwd: Path) -> dict:
    began = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "agrifly", "cover", *args, "--json", "--export", "none", "--no-figure",
                        "--out", str(cwd / "out")], cwd=cwd, env=child_env(tree, None), capture_output=True, text=True)
    row = {"code": p.returncode, "wall_s": time.perf_counter() - began,
           "why": next((line for line in p.stderr.splitlines() if line.startswith("agrifly: error")), "")}
    if p.returncode in (0, 3) and p.stdout.strip():
        s = json.loads(p.stdout)
        ev, so = s["evaluation"], s["sorties"]
        litres = [x["liquid_l"] for x in ev["sorties"]]
        row.update(sorties=so["count"], flight_s=ev["flight_time_s"], full_l=max(litres), empty_l=min(litres),
                   longest_s=max(x["flight_time_s"] for x in ev["sorties"]),
                   may_fly_s=None if so["usable_s"] is None else so["usable_s"] - (so["ends_s"] or 0.0))
    return row


def cell(r: dict) -> str:
    if "sorties" not in r:
        return f"exit {r['code']}: refused in {r['wall_s']:.1f} s"
    fly = f", longest {r['longest_s']:.0f} of {r['may_fly_s']:.0f} s" if r["may_fly_s"] is not None else ""
    return (f"{r['sorties']} sorties, {r['flight_s']:.0f} s; {r['empty_l']:.2f}-{r['full_l']:.2f} L{fly}"
            + (f" (exit {r['code']})" if r["code"] else "") + f"; planned in {r['wall_s']:.1f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="9a27b62", metavar="REV", help="the commit compared against (default 9a27b62, "
                    "before sorties were kept short one by one)")
    ap.add_argument("--write", default=None, metavar="FILE", help="also write the report there")
    args = ap.parse_args()
    base, created = make_worktree(args.baseline, None)
    try:
        with tempfile.TemporaryDirectory(prefix="agrifly-sorties-") as tmp:
            tmp = Path(tmp)
            rows = []
            for name, flags in cases(grounds(tmp)):
                got = {tree: run(path, flags, tmp) for tree, path in (("baseline", base), ("current", ROOT))}
                rows.append((name, got))
                print(f"{name}: baseline {cell(got['baseline'])} | current {cell(got['current'])}", file=sys.stderr)
    finally:
        if created:
            remove_worktree(base)
    head = git("rev-parse", "--short", "HEAD")
    lines = ["# Cover sorties: how the tank and the endurance split a mission", "",
             "`python benchmarks/sorties.py [--baseline REV]`: each case is one `agrifly cover ... --json --export none "
             "--no-figure` per tree; the cases and what is reported are in the script's docstring, the rule in "
             "`docs/cover.md` (Sorties). A cell reads: sorties, the mission's flight time; the emptiest and the fullest "
             "sortie's liquid; the longest sortie's flight of the time a sortie may fly (endurance less the reserve, "
             "the take-off and the landing); the command's wall time (one run, the machine's other core often busy).",
             "", f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by `python benchmarks/sorties.py` "
             f"(current: {head} and its working tree; baseline: {args.baseline}); {sys.platform}, Python "
             f"{sys.version.split()[0]}.", "",
             "| case | baseline | current | refusal (baseline / current) |", "|---|---|---|---|"]
    for name, got in rows:
        why = " / ".join(r["why"].removeprefix("agrifly: error: ")[:90] or "-" for r in got.values())
        lines.append(f"| {name} | {cell(got['baseline'])} | {cell(got['current'])} | {why} |")
    emit(lines, args.write)


if __name__ == "__main__":
    main()
