"""Are agrifly's mission files flown within tolerance by a flight dynamics model, and how fast?

    python benchmarks/simulate.py [--missions 10] [--steep 15] [--only-steep] [--write docs/simulate-results.md]

Measures the targets of issues 16 and 23, each run as a user would (``agrifly ... --simulate
--json``: the mission files written, read back and flown by ArduPlane's navigator in JSBSim,
``agrifly.simulation.navigator``), for both aircraft presets, each planned with its tracking
allowance (``benchmarks/tracking.py`` measured it on other missions) and judged against the
margin without it:

1. default plans (``agrifly plan --aircraft P`` with no search flag) on real terrain scaled
   to the aircraft: the USGS 3-arc-second Jacksboro fault DEM (Cumberland Mountains, slopes
   to 36 deg) that matplotlib ships, missions between random points 8-25 R_min apart (0.9-2.8 km
   for the aerosonde, 1.6-4.9 km for the J-3 Cub) at 30 m above ground or the safety margin;
   how many plans are flyable, how many of those have mission files that pass their checks
   (take-off, landing strip, the way home; where the take-off and landing at the end points fail
   on these slopes, the plan's files again with ``--launch air --finish rtl``, the problems of the
   first files kept in the row), how many of those are flown within tolerance
   (95th-percentile cross-track on the waypoint legs <= 10 m, never below the margin from
   take-off to touchdown, every pump switch within a swath of its waypoint, the end reached);
2. ``agrifly cover --aircraft P --simulate`` on the synthetic valley side of
   ``agrifly.terrain.presets.hillside`` (3 km, slopes to 18 deg): 25 ha and 100 ha squares,
   home 750 m from the corner at the margin plus 2 m (the take-off needs room behind it);
3. the DEM fields of ``benchmarks/cover.py`` planned with each preset and flown (its valley-side
   DEMs padded by 1 km of the same slope, :func:`padded_hillside_npz`, so that its homes have room
   for these aircraft's take-off and landing): verdict,
   the pump switches' largest distance from their waypoints, flown over planned coverage;
4. speed: the 100 ha aerosonde mission's first 10 simulated minutes flown by
   :func:`agrifly.simulation.simulate`, wall time against the simulated time;
5. the steep missions of ``benchmarks/ompl_peer.py`` (issue 25: 1-3 km, ends 60 m above ground,
   height differences to 500 m) planned with each preset and flown as in 1 (``--only-steep``
   runs this section alone).

Nothing here is a test: tests never assert timings.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import emit, run_agrifly  # noqa: E402
from cover import field_geojson, hillside_npz, rect  # noqa: E402
from flyable import endpoint_agl, jacksboro_npz  # noqa: E402

PRESETS = ("aerosonde", "j3cub")
#: Each mission flown as one flight: what is measured is how the autopilot flies the file, and the
#: aerosonde's own 2.5 L tank (its default) would split a 100 ha field into some 300 sorties.
ONE_SORTIE = ["--tank", "none"]


def run(command: str, args: list[str]) -> tuple[int, float, dict | None, str]:
    code, wall, summary, err = run_agrifly(command, args)
    return code, wall, summary, err[-1] if err else ""


HEADER = ("| aircraft | mission | plan flyable | files pass their checks | flown ok | cross-track p95 / max m | "
          "lowest en route m (margin) | pump switch max m | flown / planned coverage | wall s | why not |")


def row(name: str, label: str, s: dict | None, wall: float, err: str, note: str = "") -> tuple[str, bool, bool, bool]:
    """The table row of one run and ``(plan flyable, files ok, flown ok)``; a flight counts as flown ok
    only when the plan is flyable and its files pass their checks.  ``note`` opens the last column."""
    feasible = bool(s and s["feasibility"]["feasible"])
    files = bool(s and (s.get("flight_plan") or {}).get("ok"))
    sim = (s or {}).get("simulation")
    ok = bool(feasible and files and sim and sim["flown_ok"])
    xt = (f"{sim['cross_track_m']['p95']:.1f} / {sim['cross_track_m']['max']:.1f}"
          if sim and sim["cross_track_m"]["p95"] is not None else "-")
    low = (f"{sim['min_clearance_en_route_m']:.1f} ({sim['margin_m']:g})"
           if sim and sim.get("min_clearance_en_route_m") is not None else "-")
    sw = f"{sim['pump_switch_error_max_m']:.1f}" if sim and sim.get("pump_switch_error_max_m") is not None else "-"
    ratio = (f"{sim['spray']['coverage_ratio']:.3f}"
             if sim and (sim.get("spray") or {}).get("coverage_ratio") is not None else "-")
    if ok:
        why = ""
    elif s is None:
        why = err[:160]
    elif not feasible:
        why = "plan not flyable"
    elif not files:
        why = "files: " + "; ".join(s["flight_plan"]["problems"])[:150]
    else:
        why = (sim or {}).get("reason", "")[:160]
    why = note + why
    yes = lambda v: "yes" if v else "no"  # noqa: E731
    return (f"| {name} | {label} | {yes(feasible)} | {yes(files)} | {yes(ok)} | {xt} | {low} | {sw} | {ratio} | "
            f"{wall:.1f} | {why} |"), feasible, files, ok


def plan_and_fly(name: str, label: str, args: list[str]) -> tuple[str, tuple[bool, bool, bool]]:
    """``agrifly plan ARGS`` (with ``--simulate``) and its row; where the plan is flyable but its take-off
    or landing at the end points fails on these slopes, planned again starting airborne and returning
    to launch (``--launch air --finish rtl``), the first files' problems kept in the row."""
    code, wall, s, err = run("plan", args)
    ground = ""
    if s and s["feasibility"]["feasible"] and not (s.get("flight_plan") or {}).get("ok"):
        ground = "ground/land files: " + "; ".join(s["flight_plan"]["problems"])[:100] + "; "
        code, wall2, s, err = run("plan", [*args, "--launch", "air", "--finish", "rtl"])
        wall += wall2
        label += " air/rtl"
    if s and (s.get("route") or {}).get("found"):
        label += " route"
    text, *flags = row(name, label, s, wall, err, note=ground)
    return text, (*flags, not ground)  # the last: the files passed with the take-off and landing asked first


def totals_line(name: str, counts: list[tuple]) -> str:
    n = len(counts)
    fl = sum(c[0] for c in counts)
    fi = sum(c[0] and c[1] for c in counts)
    ok = sum(c[2] for c in counts)
    line = (f"* {name}: {fl} of {n} plans flyable; {fi} of those with mission files that pass their checks; "
            f"{ok} of those {fi} flown within tolerance")
    if counts and len(counts[0]) > 3:  # plans: how many of those files take off and land as asked first
        d = sum(c[0] and c[1] and c[3] for c in counts)
        line += f"; {d} of the {fi} taking off from the start and landing ahead of the end (the default)"
    return line


def plan_missions(n: int) -> list[str]:
    from agrifly.flight.presets import get_aircraft
    from agrifly.terrain.dem import load_dem

    lines = [HEADER, "|---|---|---|---|---|---|---|---|---|---|---|"]
    totals = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "jacksboro.npz"
        jacksboro_npz(path)
        dem = load_dem(path)
        t, geo, b = dem.terrain, dem.geo, dem.terrain.bounds
        for name in PRESETS:
            p = get_aircraft(name)
            r = p.aircraft.r_min_m
            rng = np.random.default_rng(2026)
            counts = []
            for k in range(n):
                length = rng.uniform(8 * r, 25 * r)
                margin = max(1000.0, 3 * r)  # the CLI's default read margin: room for the take-off and landing
                cx = rng.uniform(b.xmin + length / 2 + margin, b.xmax - length / 2 - margin)
                cy = rng.uniform(b.ymin + length / 2 + margin, b.ymax - length / 2 - margin)
                a = rng.uniform(0, 2 * np.pi)
                d = 0.5 * length * np.array([np.cos(a), np.sin(a)])
                p0, p1 = np.array([cx, cy]) - d, np.array([cx, cy]) + d
                lo, hi = np.minimum(p0, p1) - margin, np.maximum(p0, p1) + margin
                (la0, lo0), (la1, lo1) = (geo.to_geo(*q) for q in (p0, p1))
                h0, h1 = (endpoint_agl(t, q, p.aircraft.tracking_m, p.aircraft.cross_track_m) for q in (p0, p1))
                args = ["--aircraft", name, "--dem", str(path),
                        "--window", f"{lo[0]:.1f},{lo[1]:.1f},{hi[0]:.1f},{hi[1]:.1f}",
                        "--start-geo", f"{float(la0):.6f},{float(lo0):.6f},{h0:.1f}",
                        "--end-geo", f"{float(la1):.6f},{float(lo1):.6f},{h1:.1f}",
                        "--simulate", "--no-figure", "--out", str(Path(tmp) / f"{name}-{k}")]
                text, flags = plan_and_fly(name, f"{k} ({length / 1000:.2f} km)", args)
                lines.append(text)
                counts.append(flags)
            totals[name] = counts
    return lines + [""] + [totals_line(name, c) for name, c in totals.items()]


def steep_missions(n: int) -> list[str]:
    """The missions of ``benchmarks/ompl_peer.py`` (1-3 km, ends 60 m above ground, height differences
    of 0-500 m), planned with each preset as a user would and flown from their files; where the files
    of a flyable plan fail their take-off or landing checks on these slopes, planned again with
    ``--launch air --finish rtl`` as in section 1."""
    from ompl_peer import draw_missions

    lines = [HEADER, "|---|---|---|---|---|---|---|---|---|---|---|"]
    totals = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "jacksboro.npz"
        jacksboro_npz(path)
        missions = draw_missions(path, n)
        for name in PRESETS:
            counts = []
            for m in missions:
                args = [*m["argv"], "--aircraft", name, "--simulate", "--no-figure",
                        "--out", str(Path(tmp) / f"steep-{name}-{m['label']}")]
                text, flags = plan_and_fly(name, f"{m['label']} ({m['length_m'] / 1000:.2f} km, {m['dh_m']:.0f} m)",
                                           args)
                lines.append(text)
                counts.append(flags)
                print(text, flush=True)
            totals[name] = counts
    return lines + [""] + [totals_line(name, c) for name, c in totals.items()]


def cover_missions() -> tuple[list[str], Path | None]:
    from agrifly.flight.presets import get_aircraft
    from agrifly.terrain.dem import load_dem

    lines = [HEADER, "|---|---|---|---|---|---|---|---|---|---|---|"]
    tmp = Path(tempfile.mkdtemp())
    dem_path = tmp / "hillside-3km.npz"
    hillside_npz(dem_path, 3000.0, 300)
    d = load_dem(dem_path)
    x0, y0 = d.terrain.bounds.xmin, d.terrain.bounds.ymin
    big_run = None
    counts = []
    for name in PRESETS:
        a = get_aircraft(name).aircraft
        margin = 5.0 + 3.0 + a.tracking_m  # 5 m clearance + 3 m for these 10 m cells + the tracking allowance
        for label, ring in (("25 ha square", rect(1250, 1250, 1750, 1750)),
                            ("100 ha square", rect(1000, 1000, 2000, 2000))):
            f = tmp / f"{name}-{label.split()[0]}.geojson"
            field_geojson(f, d.geo, [[(x + x0, y + y0) for x, y in ring]])
            lat, lon = d.geo.to_geo(x0 + 750.0, y0 + 750.0)
            out = tmp / f"cover-{name}-{label.split()[0]}"
            code, wall, s, err = run("cover", ["--aircraft", name, "--dem", str(dem_path), "--field", str(f),
                                               "--spray-agl", f"{max(15.0, math.ceil(margin + 2.0)):g}",
                                               "--home-geo", f"{float(lat):.7f},{float(lon):.7f},{margin + 2.0:g}",
                                               *ONE_SORTIE, "--simulate", "--no-figure", "--out", str(out)])
            text, *flags = row(name, label, s, wall, err)
            lines.append(text)
            counts.append((name, tuple(flags)))
            if name == "aerosonde" and label.startswith("100") and (out / "path.csv").exists():
                big_run = (out, dem_path)
    lines += [""] + [totals_line(n, [c for m, c in counts if m == n]) for n in PRESETS]
    return lines, big_run


#: cover.py's valley-side DEMs: size (m) and cells.
HILLSIDES = {"hillside-1km.npz": (1000.0, 200), "hillside-2km.npz": (2000.0, 200)}
#: Room (m) added around them: cover.py's homes lie 100 m from a corner, too near the edge for the
#: take-off and landing of aircraft that climb at 2.5-6 deg.
PAD_M = 1000.0


def padded_hillside_npz(path: Path, size_m: float, cells: int) -> None:
    """cover.py's valley side of ``size_m`` with :data:`PAD_M` more of it on every side, placed so
    that the same latitudes and longitudes lie over the same ground: the slope (its centre and
    steepness) is the same; the 4 m cross-slope swell repeats over the larger extent instead."""
    step = size_m / cells
    lat0, lon0 = 25.0, 102.7  # cover.hillside_npz's corner
    hillside_npz(path, size_m + 2 * PAD_M, cells + int(round(2 * PAD_M / step)),
                 lat0=lat0 - PAD_M / 110_574.0, lon0=lon0 - PAD_M / (111_320.0 * np.cos(np.radians(lat0))))


def cover_py_fields() -> list[str]:
    """The DEM fields of ``benchmarks/cover.py``, planned with each preset and flown from their files."""
    from agrifly.flight.presets import get_aircraft
    from cover import cases

    lines = [HEADER, "|---|---|---|---|---|---|---|---|---|---|---|"]
    tmp = Path(tempfile.mkdtemp())
    counts = []
    padded = {}
    for name, cli, dem, _ in cases(tmp):
        if not str(dem).endswith(".npz"):
            continue  # the preset-map fields are for a small sprayer, not for these aircraft
        args0 = list(cli)
        size = HILLSIDES.get(Path(dem).name)
        if size is not None:  # the same valley side with room around it for these aircraft's take-off and landing
            if dem not in padded:
                padded[dem] = tmp / f"padded-{Path(dem).name}"
                padded_hillside_npz(padded[dem], *size)
            args0[args0.index("--dem") + 1] = str(padded[dem])
        for preset in PRESETS:
            a = get_aircraft(preset).aircraft
            args = list(args0)
            k = args.index("--home-geo")
            lat, lon, agl = args[k + 1].split(",")  # cover.py's home keeps its margin; add the tracking allowance
            args[k + 1] = f"{lat},{lon},{float(agl) + a.tracking_m + 2.0:.1f}"
            spray = max(15.0, math.ceil(5.0 + 3.0 + a.tracking_m + 2.0))
            code, wall, s, err = run("cover", [*args, "--aircraft", preset, "--spray-agl", f"{spray:g}", *ONE_SORTIE,
                                               "--simulate",
                                               "--no-figure", "--out", str(tmp / f"{preset}-{len(lines)}")])
            text, *flags = row(preset, name, s, wall, err)
            lines.append(text)
            counts.append((preset, tuple(flags)))
    return lines + [""] + [totals_line(n, [c for m, c in counts if m == n]) for n in PRESETS]


def speed(big_run) -> list[str]:
    from agrifly.io.pathcsv import read_path_csv
    from agrifly.simulation import simulate
    from agrifly.terrain.dem import load_dem

    if big_run is None:
        return ["no 100 ha mission to time"]
    out, dem_path = big_run
    d = load_dem(dem_path)
    path, columns = read_path_csv(out / "path.csv", columns={"sortie": int})
    sortie = columns["sortie"]
    first = path if sortie is None else path[sortie == sortie[0]]
    simulate(first[:50], d.terrain, aircraft="aerosonde", geo=d.geo)  # warm-up: imports, model parsing
    began = time.perf_counter()
    sim = simulate(first, d.terrain, aircraft="aerosonde", geo=d.geo, max_time_s=610.0)
    wall = time.perf_counter() - began
    flown = sim.metrics["flight_time_s"]
    return [f"100 ha aerosonde mission, first {flown:.0f} s flown (+10 s lead-in) in {wall:.2f} s wall time: "
            f"{(flown + 10) / wall:.0f} times faster than real time (target: 10 minutes in < 5 s)"]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--missions", type=int, default=10)
    ap.add_argument("--write", default=None)
    ap.add_argument("--steep", type=int, default=15, metavar="N",
                    help="missions of benchmarks/ompl_peer.py flown in section 5 (default 15, 0 none)")
    ap.add_argument("--only-steep", action="store_true", help="section 5 alone")
    a = ap.parse_args()
    began = time.perf_counter()
    if a.only_steep:
        out = ["# Simulated flights of the steep missions (issue 25)", "",
               f"Measured by `python benchmarks/simulate.py --only-steep --steep {a.steep}` on "
               f"{time.strftime('%Y-%m-%d')}; JSBSim {__import__('jsbsim').__version__}.", ""]
        emit(out + steep_missions(a.steep) + ["", f"(benchmark total {time.perf_counter() - began:.0f} s)"], a.write)
        return 0
    out = ["# Simulated flights of the mission files (issues 16 and 23)", "",
           f"Measured by `python benchmarks/simulate.py --missions {a.missions}` on "
           f"{time.strftime('%Y-%m-%d')}; JSBSim {__import__('jsbsim').__version__}.", "",
           "## 1. Default plans on the Jacksboro DEM, flown", ""]
    out += plan_missions(a.missions)
    out += ["", "## 2. Cover missions on the 3 km valley side, flown", ""]
    lines, big = cover_missions()
    out += lines
    out += ["", "## 3. The fields of benchmarks/cover.py, flown from their files", ""] + cover_py_fields()
    out += ["", "## 4. Speed", ""] + speed(big)
    if a.steep:
        out += ["", "## 5. The steep missions of benchmarks/ompl_peer.py, flown", ""] + steep_missions(a.steep)
    emit(out + ["", f"(benchmark total {time.perf_counter() - began:.0f} s)"], a.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
