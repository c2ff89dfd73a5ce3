"""Which headland-turn margin does the autopilot need?  ``--turn-radius-factor``, flown (issue 26).

    python benchmarks/turn_margin.py [--write docs/turn-margin.md] [--quick] [--keep DIR]

``agrifly cover`` flies its headland turns on circles of ``--turn-radius-factor F`` times the
aircraft's minimum turn radius R_min (default F = 1.2, chosen on geometry alone).  This flies
the mission files of one field with each aircraft preset (aerosonde, j3cub) and each F in
1.0, 1.1, 1.2, 1.3, 1.5 in JSBSim (``--simulate``: ArduPlane's navigator, the preset's model)
and reports how the flight tracked the plan, in the turns and on the lanes apart.

Every run is one ``agrifly cover ... --json`` process as a user would start it:

* flat ground: a 4 km x 4 km DEM of zeros (401 x 401 nodes 10 m apart), written as a
  geographic ``.npz`` centred on 25 N, 102.7 E (a mission file needs a georeferenced DEM, and
  a geographic grid's local frame is metres east/north of its centre), read whole
  (``--margin 1900``: with the default 1 km around the field and home, the Cub's long
  take-off line, over 1.1 km from home, can leave the terrain read and fail the mission
  files' checks);
* a 600 m x 400 m field (24 ha) centred on the DEM's centre, lanes north-south
  (``--angle 0``, so that every run of an aircraft lays the same lanes: 22 for the
  aerosonde, 15 for the Cub), home 400 m south of it at
  40 m above the ground;
* ``--spray-agl 20 --tank none`` (one flight), no wind; everything else the preset's and
  the CLI's defaults (tracking allowance, ArduPlane parameters in ``mission.param``).

Each flown sample of the waypoint legs (``flown.csv``'s ``phase == auto``) is given the
phase (transit, turn, lane) of the nearest planned sample of ``path.csv`` on the leg it flies
(between the waypoint before it and the one it flies to; the leg from the take-off to the
path's first sample is transit).  Its cross-track error is the simulator's
(``cross_track_m``: the distance from the line of the leg being flown).  The turns' bank is
``flown.csv``'s ``bank_deg`` on the turn samples; "at roll limit" is the time they spend
within 0.5 deg of ArduPlane's ``ROLL_LIMIT_DEG`` the mission sets.  "Bank needed" is the bank
of a steady level turn on the planned circle in still air, atan(v^2 / (g R)).  "Outward" is
the signed offset of a turn sample from its nearest planned sample across the planned track,
positive away from the centre of the planned turn, over the turn samples whose planned
curvature is above 1/500 m^-1 (the arcs, not a turn's straight pieces).  Per phase too: the
flown height less the navigator's demanded height (``height_error_m``, its 95th percentile)
and the lowest flown height above the ground.

``--quick`` flies only the aerosonde at F = 1.0 and 1.2 (a check of the script).  Nothing
here is a test: the numbers are measurements of the shipped models and navigator.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import read_columns, write_page

PRESETS = ("aerosonde", "j3cub")
FACTORS = (1.0, 1.1, 1.2, 1.3, 1.5)
QUICK = (("aerosonde", (1.0, 1.2)),)
LAT0, LON0 = 25.0, 102.7
DEM_SIZE_M, DEM_CELL_M = 4000.0, 10.0
FIELD = "-300,-200;300,-200;300,200;-300,200"  # 600 m x 400 m, local metres from the DEM's centre
HOME = "0,-600,40"
FLAGS = ["--spray-agl", "20", "--angle", "0", "--margin", "1900", "--tank", "none", "--simulate", "--json",
         "--no-figure"]
TIMEOUT_S = 900
G = 9.80665
MARKER = "<!-- results below are written by benchmarks/turn_margin.py -->"

METHOD = """# Headland-turn margin, flown (issue 26)

`agrifly cover` flies its headland turns on circles of `--turn-radius-factor F` x R_min
(default 1.2). This page measures, in the JSBSim simulation agrifly ships, how closely
ArduPlane's navigator flies those turns for each aircraft preset and each F in 1.0, 1.1, 1.2,
1.3, 1.5. Rerun: `python benchmarks/turn_margin.py --write docs/turn-margin.md`.

## Method

* Flat ground: a 4 km x 4 km DEM of zeros, 10 m nodes, written as a geographic `.npz` centred
  on 25 N, 102.7 E (mission files need a georeferenced DEM); local metres are east/north of
  its centre.
* Field: the 600 m x 400 m rectangle `-300,-200;300,-200;300,200;-300,200` (24 ha);
  home `0,-600,40` (400 m south of the field, 40 m above the ground).
* Each run: `python -m agrifly cover --aircraft NAME --dem flat.npz --field ... --home 0,-600,40
  --spray-agl 20 --angle 0 --margin 1900 --turn-radius-factor F --tank none --simulate --json
  --no-figure --out DIR` (lanes held north-south so that every run lays the same lanes; the
  whole DEM read, so that the Cub's take-off line, over 1.1 km long, stays on the terrain read;
  one flight; no wind; all else the preset's and the CLI's defaults). `--simulate` flies the written
  `mission.waypoints` with ArduPlane's navigator over the preset's JSBSim model, take-off to
  landing.
* Phase of a flown sample: the phase (transit, turn, lane) of the nearest planned sample of
  `path.csv` on the waypoint leg it was flying. Cross-track error: the simulator's
  `cross_track_m` (distance from the line of the leg flown), over the waypoint legs
  (`phase == auto`; take-off and landing excluded, as in the verdict). Tolerance: the flight
  verdict's (95th-percentile cross-track on the waypoint legs <= 10 m, margin kept, mission
  flown to its end, pump switches within a swath).
* "Bank needed": atan(v^2 / (g R)) for the planned circle R at the cruise airspeed v in still air;
  "at roll limit": seconds of the turns flown within 0.5 deg of the mission's `ROLL_LIMIT_DEG`.
* "Outward": the signed offset of a flown turn sample from its nearest planned sample, across the
  planned track, positive away from the planned turn's centre, over the turn samples on arcs
  (planned curvature above 1/500 per m); its median and 95th percentile.
* Height error: the flown height less the navigator's demanded height (`flown.csv`'s
  `height_error_m`); min AGL: the lowest flown height above the ground in the phase (the plan
  flies the lanes at 20 m).
* Flown coverage: the share of the field the flown spray covers (`simulation.spray.flown`).

"""


def flat_npz(path: Path) -> None:
    """The flat DEM: zeros, ``DEM_CELL_M`` apart over ``DEM_SIZE_M``, geographic, centred on LAT0, LON0."""
    n = round(DEM_SIZE_M / DEM_CELL_M) + 1
    dlat = DEM_CELL_M / 110_574.0
    dlon = DEM_CELL_M / (111_320.0 * math.cos(math.radians(LAT0)))
    np.savez(path, heights=np.zeros((n, n)), cell=np.array([dlon, dlat]),
             origin=np.array([LON0 - dlon * (n - 1) / 2, LAT0 - dlat * (n - 1) / 2]), crs="geographic")


def run_cover(name: str, factor: float, dem: Path, out: Path) -> dict:
    """One ``agrifly cover`` process: exit code, summary (None if none), last stderr line, wall time."""
    cmd = [sys.executable, "-m", "agrifly", "cover", "--aircraft", name, "--dem", str(dem), f"--field={FIELD}",
           "--home", HOME, "--turn-radius-factor", f"{factor:g}", *FLAGS, "--out", str(out)]
    began = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return {"code": None, "summary": None, "stderr": f"timed out after {TIMEOUT_S} s",
                "wall_s": time.perf_counter() - began}
    try:
        summary = json.loads(proc.stdout)
    except json.JSONDecodeError:
        summary = None
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("agrifly: warning")]
    return {"code": proc.returncode, "summary": summary, "stderr": lines[-1] if lines else "",
            "wall_s": time.perf_counter() - began}


def _waypoint_samples(run: Path, plan: dict) -> dict[int, int]:
    """The planned sample each NAV_WAYPOINT of ``mission.waypoints`` stands on, by item number
    (searched forward along the path: the waypoints are in its order)."""
    out, start = {}, 0
    for line in (run / "mission.waypoints").read_text().splitlines()[1:]:
        f = line.split("\t")
        if int(f[0]) > 0 and int(f[3]) == 16:
            d = np.hypot(plan["lat"][start:] - float(f[8]), plan["lon"][start:] - float(f[9]))
            start += int(np.argmin(d))
            out[int(f[0])] = start
    return out


def flown_phases(run: Path) -> tuple[dict, np.ndarray, np.ndarray]:
    """``(flown columns, planned phase of each flown sample, outward offset of each)``.  The phase
    is "" off the waypoint legs (take-off, landing) and "transit" on the leg from the take-off to
    the path's first sample; the outward offset (m, module docstring) is NaN except on the arcs
    of the turns."""
    plan, flown = read_columns(run / "path.csv"), read_columns(run / "flown.csv")
    at = _waypoint_samples(run, plan)
    items = sorted(at)
    where = {item: j for j, item in enumerate(items)}
    xy = np.c_[plan["x"], plan["y"]]
    step = np.diff(xy, axis=0)
    length = np.hypot(*step.T)
    curvature = np.zeros(len(xy))  # signed (left positive), from the turn between the samples' neighbours
    cross = step[:-1, 0] * step[1:, 1] - step[:-1, 1] * step[1:, 0]
    curvature[1:-1] = cross / np.maximum(length[:-1] * length[1:] * 0.5 * (length[:-1] + length[1:]), 1e-12)
    tangent = np.gradient(xy, axis=0)
    tangent /= np.maximum(np.hypot(*tangent.T), 1e-12)[:, None]
    phase = np.full(flown["x"].shape, "", dtype=object)
    outward = np.full(flown["x"].shape, np.nan)
    for k in np.flatnonzero(flown["phase"] == "auto"):
        j = where.get(int(flown["item"][k]))
        if j is None:
            continue
        if j == 0:
            phase[k] = "transit"
            continue
        lo, hi = max(0, at[items[j - 1]] - 2), min(len(xy), at[items[j]] + 3)
        d = np.hypot(xy[lo:hi, 0] - flown["x"][k], xy[lo:hi, 1] - flown["y"][k])
        i = lo + int(np.argmin(d))
        phase[k] = plan["phase"][i]
        if phase[k] == "turn" and abs(curvature[i]) > 1 / 500:
            left = (flown["x"][k] - xy[i, 0]) * -tangent[i, 1] + (flown["y"][k] - xy[i, 1]) * tangent[i, 0]
            outward[k] = -math.copysign(1.0, curvature[i]) * left
    return flown, phase, outward


def measure(name: str, factor: float, dem: Path, out: Path) -> dict:
    r = run_cover(name, factor, dem, out)
    s = r["summary"]
    row = {"aircraft": name, "factor": factor, "code": r["code"], "wall_s": r["wall_s"], "stderr": r["stderr"]}
    if s is None:
        return row
    sim = s.get("simulation") or {}
    v = s["aircraft"]["airspeed_mps"]
    radius = s["lanes"]["turn_radius_m"]
    row.update(feasible=s["feasibility"]["feasible"], why_not=s["feasibility"].get("why_not", ""),
               r_min=s["aircraft"]["r_min_m"], radius=radius, plan_bank=s["aircraft"]["max_bank_deg"],
               bank_needed=math.degrees(math.atan(v * v / (G * radius))), turn_length=s["evaluation"]["turn_length_m"],
               lane_length=s["evaluation"]["lane_length_m"], coverage_planned=s["evaluation"]["coverage_rate"],
               flown_ok=sim.get("flown_ok"), reason=sim.get("reason", ""), xt=sim.get("cross_track_m"),
               max_bank=sim.get("max_bank_deg"), roll_limit=(sim.get("settings") or {}).get("roll_limit_deg"),
               coverage_flown=((sim.get("spray") or {}).get("flown") or {}).get("coverage_rate"),
               flight_time=sim.get("flight_time_s"), min_clear=sim.get("min_clearance_en_route_m"),
               margin=sim.get("margin_m"))
    if sim and (out / "flown.csv").exists():
        flown, phase, outward = flown_phases(out)
        xt = np.abs(flown["cross_track_m"])
        bank = np.abs(flown["bank_deg"])
        dt = float(np.median(np.diff(flown["time_s"])))
        for p in ("turn", "lane", "transit"):
            m = phase == p
            row[p] = ({"n": int(m.sum()), "p95": float(np.percentile(xt[m], 95)), "max": float(xt[m].max()),
                       "bank_max": float(bank[m].max()), "agl_min": float(flown["agl"][m].min()),
                       "height_p95": float(np.percentile(np.abs(flown["height_error_m"][m]), 95))}
                      if m.any() else None)
        if row["turn"] and row["roll_limit"] is not None:
            row["turn"]["at_limit_s"] = float(np.sum(bank[phase == "turn"] >= row["roll_limit"] - 0.5)) * dt
        arcs = outward[np.isfinite(outward)]
        if row["turn"] and arcs.size:
            row["turn"]["outward_p50"] = float(np.percentile(arcs, 50))
            row["turn"]["outward_p95"] = float(np.percentile(arcs, 95))
    return row


def _f(v, fmt="{:.1f}"):
    return "-" if v is None else fmt.format(v)


def _yes(v):
    return "-" if v is None else ("yes" if v else "no")


def tables(rows: list[dict]) -> str:
    a = [("| aircraft | F | R_min m | turn radius m | turn length m | lane length m | plan feasible | exit "
          "| flown within tolerance | flight time s | flown coverage | wall s |"),
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    b = [("| aircraft | F | all p95 | all max | turn p95 | turn max | turn outward p50 | turn outward p95 "
          "| lane p95 | lane max | transit max |"),
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    c = [("| aircraft | F | roll limit deg | bank needed deg | max bank deg (all) | turn max bank deg "
          "| turn at roll limit s | turn height error p95 m | turn min AGL m | lane min AGL m |"),
         "|---|---|---|---|---|---|---|---|---|---|"]
    notes = []
    for r in rows:
        head = f"| {r['aircraft']} | {r['factor']:g} |"
        if "radius" not in r:
            a.append(head + " - | - | - | - | - | " + f"{r['code']} | - | - | - | {r['wall_s']:.0f} |")
            notes.append(f"* {r['aircraft']} F = {r['factor']:g}: no summary (exit {r['code']}): {r['stderr']}")
            continue
        xt, turn, lane, tr = r.get("xt") or {}, r.get("turn") or {}, r.get("lane") or {}, r.get("transit") or {}
        a.append(head + f" {r['r_min']:.1f} | {r['radius']:.1f} | {r['turn_length']:.0f} | {r['lane_length']:.0f} | "
                 f"{_yes(r['feasible'])} | {r['code']} | {_yes(r['flown_ok'])} | {_f(r['flight_time'], '{:.0f}')} | "
                 f"{_f(r['coverage_flown'], '{:.3f}')} | {r['wall_s']:.0f} |")
        m2 = "{:.2f}"
        b.append(head + " " + " | ".join(_f(v, m2) for v in (
            xt.get("p95"), xt.get("max"), turn.get("p95"), turn.get("max"), turn.get("outward_p50"),
            turn.get("outward_p95"), lane.get("p95"), lane.get("max"), tr.get("max"))) + " |")
        c.append(head + f" {_f(r['roll_limit'], '{:g}')} | {r['bank_needed']:.1f} | {_f(r['max_bank'])} | "
                 f"{_f(turn.get('bank_max'))} | {_f(turn.get('at_limit_s'))} | {_f(turn.get('height_p95'))} | "
                 f"{_f(turn.get('agl_min'))} | {_f(lane.get('agl_min'))} |")
        why = ([f"plan not feasible: {r['why_not']}"] if not r["feasible"] else []) + \
            ([f"not flown within tolerance: {r['reason']}"] if r["flown_ok"] is False else [])
        if not why and r["code"] != 0:
            why = [r["stderr"] or "(no message)"]
        if why:
            notes.append(f"* {r['aircraft']} F = {r['factor']:g} (exit {r['code']}): " + "; ".join(why))
    out = ["### Plan and verdict", "", *a, "", "### Cross-track error (m), by planned phase", "", *b, "",
           "### Bank and height, by planned phase", "", *c, ""]
    if notes:
        out += ["### Runs that did not pass", "", *notes, ""]
    return "\n".join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", default=None, help="write the results page here (e.g. docs/turn-margin.md)")
    ap.add_argument("--quick", action="store_true", help="only the aerosonde at F = 1.0 and 1.2")
    ap.add_argument("--keep", default=None, help="keep each run's output directory under this directory")
    a = ap.parse_args()
    import jsbsim

    began = time.perf_counter()
    plan = QUICK if a.quick else tuple((name, FACTORS) for name in PRESETS)
    rows = []
    with tempfile.TemporaryDirectory() as tmp_name:
        base = Path(a.keep) if a.keep else Path(tmp_name)
        base.mkdir(parents=True, exist_ok=True)
        dem = base / "flat.npz"
        flat_npz(dem)
        for name, factors in plan:
            for factor in factors:
                row = measure(name, factor, dem, base / f"{name}-{factor:g}")
                rows.append(row)
                print(f"{name} F={factor:g}: exit {row['code']}, {row['wall_s']:.0f} s", file=sys.stderr, flush=True)
    total = time.perf_counter() - began
    command = "python benchmarks/turn_margin.py" + (" --quick" if a.quick else "") + \
        (f" --write {a.write}" if a.write else "")
    when = (f"Measured {time.strftime('%Y-%m-%d %H:%M %Z')} on {platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}, JSBSim {jsbsim.__version__}: `{command}` "
            f"({len(rows)} runs, {total:.0f} s in all, wall clock).")
    text = "\n".join([when, "", tables(rows)]) + "\n"
    print(text)
    if a.write:
        write_page(a.write, METHOD, MARKER, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
