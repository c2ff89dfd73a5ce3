"""How much height does each preset's autopilot lose against its plan? The tracking allowance, measured.

    python benchmarks/tracking.py [--missions 8] [--steep 0] [--aircraft NAME] [--write docs/tracking-results.md]

A flight of a mission file leaves the planned path: ArduPlane's L1 law settles outside a
turn flown as waypoint legs, TECS lags a changing slope, and over sloping ground a lateral
error is a height error.  For each aircraft preset this flies, from their files
(``agrifly plan/cover --simulate``, planned with ``--tracking-allowance 0 --cross-track-allowance 0``):

* ``--missions`` plans on the Jacksboro DEM (the USGS 3-arc-second tile matplotlib ships),
  drawn with seed 7, 8-25 R_min long;
* cover missions over a 16 ha and a 36 ha field on the 2 km synthetic valley side
  (slopes to 18 deg), the fields placed away from ``benchmarks/simulate.py``'s;
* with ``--steep N``, N steep missions drawn as ``benchmarks/ompl_peer.py`` draws its own (1-3 km,
  ends 60 m above ground, height differences to 500 m) but from the next seed, so that they are
  not the missions ``benchmarks/simulate.py --only-steep`` judges; flown from the air and back to
  launch (``--launch air --finish rtl``: a take-off from a mountainside is not what is measured).

The height lost at a flown sample of the waypoint legs is the planned path's height above
the ground at the nearest planned sample of the leg being flown less the flown height above
the ground there (the leg from the take-off to the path's first sample is the take-off's).  The
allowance a preset carries (``measured["tracking_m"]`` in :mod:`agrifly.flight.presets`) is
the largest loss over all its flights, rounded up to 0.5 m; its cross-track allowance
(``measured["cross_track_m"]``) the largest cross-track error on the same legs, likewise: the
coarse cells' maxima are taken that far round every track (``docs/safety.md``).  ``benchmarks/simulate.py``
then judges other missions, planned with that allowance, against the margin without it:
calibrated on these missions, judged on those.

Nothing here is a test: the allowance is a measurement of the shipped models and navigator.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from cover import field_geojson, hillside_npz, rect  # noqa: E402
from flyable import endpoint_agl, jacksboro_npz  # noqa: E402
from _common import read_columns  # noqa: E402

PRESETS = ["aerosonde", "j3cub"]


def _run(command: str, args: list[str]) -> tuple[int, dict | None, str]:
    proc = subprocess.run([sys.executable, "-m", "agrifly", command, *args, "--json", "--tracking-allowance", "0",
                           "--cross-track-allowance", "0", "--allow-infeasible", "--no-figure"],
                          capture_output=True, text=True)
    try:
        summary = json.loads(proc.stdout)
    except json.JSONDecodeError:
        summary = None
    return proc.returncode, summary, (proc.stderr.strip().splitlines() or [""])[-1]


def _item_samples(run: Path, plan: dict) -> dict[int, int]:
    """The planned sample each waypoint of ``mission.waypoints`` stands on, by item number.

    In order along the path, each the first sample after the last one's that the waypoint stands on
    (within 1e-6 degrees, about 0.1 m): a path that circles passes the same point again a turn
    higher, and the nearest of all would be a turn off.  The first waypoint that stands on no later
    sample ends the path's legs: what follows (a landing, a climb on a circle, a way home flown back
    along the path, whose altitudes are not the path's) is not the path, and not measured here."""
    out, start = {}, 0
    for line in (run / "mission.waypoints").read_text().splitlines()[1:]:
        f = line.split("\t")
        if int(f[0]) > 0 and int(f[3]) == 16:
            d = np.hypot(plan["lat"][start:] - float(f[8]), plan["lon"][start:] - float(f[9]))
            on = np.flatnonzero(d < 1e-6)
            if not on.size:
                break
            start += int(on[0])
            out[int(f[0])] = start
    return out


def losses(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """Height lost (m) at each flown sample on the waypoint legs against the nearest planned sample
    of the leg being flown (between the waypoint before it and the one it flies to), and the
    sample's cross-track error (m, unsigned: its distance from the leg, the navigator's own)."""
    plan, flown = read_columns(run / "path.csv"), read_columns(run / "flown.csv")
    at = _item_samples(run, plan)
    items = sorted(at)
    out, cross = [], []
    for k in np.flatnonzero(flown["phase"] == "auto"):
        item = int(flown["item"][k])
        if item not in at:
            continue
        j = items.index(item)
        if j == 0:
            continue  # the leg to the path's first sample: the end of the take-off, checked as the take-off line
        lo = at[items[j - 1]]
        hi = at[item]
        span = slice(max(0, lo - 2), hi + 3)
        d = np.hypot(plan["x"][span] - flown["x"][k], plan["y"][span] - flown["y"][k])
        out.append(plan["agl"][span][int(np.argmin(d))] - flown["agl"][k])
        cross.append(abs(float(flown["cross_track_m"][k])))
    return np.array(out), np.array(cross)


def plan_runs(n: int, tmp: Path):
    from agrifly.flight.presets import get_aircraft
    from agrifly.terrain.dem import load_dem

    dem_path = tmp / "jacksboro.npz"
    jacksboro_npz(dem_path)
    dem = load_dem(dem_path)
    t, geo, b = dem.terrain, dem.geo, dem.terrain.bounds
    for name in PRESETS:
        r = get_aircraft(name).aircraft.r_min_m
        rng = np.random.default_rng(7)
        for k in range(n):
            length = rng.uniform(8 * r, 25 * r)
            margin = max(700.0, 3 * r)
            cx = rng.uniform(b.xmin + length / 2 + margin, b.xmax - length / 2 - margin)
            cy = rng.uniform(b.ymin + length / 2 + margin, b.ymax - length / 2 - margin)
            a = rng.uniform(0, 2 * np.pi)
            d = 0.5 * length * np.array([np.cos(a), np.sin(a)])
            p0, p1 = np.array([cx, cy]) - d, np.array([cx, cy]) + d
            lo, hi = np.minimum(p0, p1) - margin, np.maximum(p0, p1) + margin
            (la0, lo0), (la1, lo1) = (geo.to_geo(*q) for q in (p0, p1))
            h0, h1 = (endpoint_agl(t, q) for q in (p0, p1))
            out = tmp / f"plan-{name}-{k}"
            code, s, err = _run("plan", ["--aircraft", name, "--dem", str(dem_path),
                                         "--window", f"{lo[0]:.1f},{lo[1]:.1f},{hi[0]:.1f},{hi[1]:.1f}",
                                         "--start-geo", f"{float(la0):.6f},{float(lo0):.6f},{h0:.1f}",
                                         "--end-geo", f"{float(la1):.6f},{float(lo1):.6f},{h1:.1f}",
                                         "--simulate", "--out", str(out)])
            yield name, f"plan {k} ({length / 1000:.1f} km)", out, s, err


def steep_runs(n: int, tmp: Path):
    from ompl_peer import MISSION_SEED, draw_missions

    dem_path = tmp / "jacksboro.npz"
    if not dem_path.exists():
        jacksboro_npz(dem_path)
    for m in draw_missions(dem_path, n, seed=MISSION_SEED + 1):
        for name in PRESETS:
            out = tmp / f"steep-{name}-{m['label']}"
            _, s, err = _run("plan", [*m["argv"], "--aircraft", name, "--launch", "air", "--finish", "rtl",
                                         "--simulate", "--out", str(out)])
            yield name, f"steep {m['label']} ({m['length_m'] / 1000:.1f} km, {m['dh_m']:.0f} m)", out, s, err


def cover_runs(tmp: Path):
    from agrifly.terrain.dem import load_dem

    dem_path = tmp / "hillside-2km.npz"
    hillside_npz(dem_path, 2000.0, 200)
    d = load_dem(dem_path)
    x0, y0 = d.terrain.bounds.xmin, d.terrain.bounds.ymin
    for name in PRESETS:
        for label, ring, home in (("16 ha", rect(600, 1100, 1000, 1500), (700, 900)),
                                  ("36 ha", rect(1000, 400, 1600, 1000), (1300, 1300))):
            f = tmp / f"{name}-{label.split()[0]}.geojson"
            field_geojson(f, d.geo, [[(x + x0, y + y0) for x, y in ring]])
            lat, lon = d.geo.to_geo(x0 + home[0], y0 + home[1])
            out = tmp / f"cover-{name}-{label.split()[0]}"
            code, s, err = _run("cover", ["--aircraft", name, "--dem", str(dem_path), "--field", str(f),
                                          "--home-geo", f"{float(lat):.7f},{float(lon):.7f},25",
                                          "--tank", "none", "--simulate", "--out", str(out)])  # one flight
            yield name, f"cover {label}", out, s, err


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--missions", type=int, default=8)
    ap.add_argument("--steep", type=int, default=0, metavar="N")
    ap.add_argument("--aircraft", choices=PRESETS, default=None, help="one preset only (default both)")
    ap.add_argument("--write", default=None)
    a = ap.parse_args()
    if a.aircraft:
        PRESETS[:] = [a.aircraft]
    began = time.perf_counter()
    lines = ["| aircraft | mission | flown | samples | loss p50 m | loss p99 m | loss max m | cross-track p99 m | "
             "cross-track max m | note |", "|---|---|---|---|---|---|---|---|---|---|"]
    worst = {name: [] for name in PRESETS}
    wide = {name: [] for name in PRESETS}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for name, label, out, s, err in [*plan_runs(a.missions, tmp), *cover_runs(tmp), *steep_runs(a.steep, tmp)]:
            sim = (s or {}).get("simulation")
            if s is not None and not s["feasibility"]["feasible"]:
                lines.append(f"| {name} | {label} | no | - | - | - | - | - | - | plan not flyable: not a tracking measurement |")
                continue
            if sim is None or not (out / "flown.csv").exists():
                lines.append(f"| {name} | {label} | no | - | - | - | - | - | - | {err[:120]} |")
                continue
            loss, cross = losses(out)
            if not loss.size:
                lines.append(f"| {name} | {label} | yes | 0 | - | - | - | - | - | no waypoint legs flown |")
                continue
            worst[name].append(float(loss.max()))
            wide[name].append(float(cross.max()))
            note = "" if sim["flown_ok"] else sim["reason"][:120]
            lines.append(f"| {name} | {label} | yes | {loss.size} | {np.percentile(loss, 50):.2f} | "
                         f"{np.percentile(loss, 99):.2f} | {loss.max():.2f} | {np.percentile(cross, 99):.2f} | "
                         f"{cross.max():.2f} | {note} |")
    lines.append("")
    for name, w in worst.items():
        if w:
            lines.append(f"* {name}: largest loss {max(w):.2f} m over {len(w)} flights: tracking allowance "
                         f"{math.ceil(2 * max(w)) / 2:g} m; largest cross-track error {max(wide[name]):.2f} m: "
                         f"cross-track allowance {math.ceil(2 * max(wide[name])) / 2:g} m")
    import jsbsim

    text = "\n".join([f"# Tracking allowance (measured {time.strftime('%Y-%m-%d')}, JSBSim {jsbsim.__version__})", "",
                      f"`python benchmarks/tracking.py --missions {a.missions}"
                      + (f" --steep {a.steep}" if a.steep else "") + (f" --aircraft {a.aircraft}" if a.aircraft else "")
                      + "`", "", *lines, "",
                      f"(benchmark total {time.perf_counter() - began:.0f} s)"]) + "\n"
    print(text)
    if a.write:
        Path(a.write).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
