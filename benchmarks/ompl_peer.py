"""agrifly against OMPL's Dubins-airplane planner on the same missions, terrain, margin, limits and budget.

    python benchmarks/ompl_peer.py [--missions 20] [--seeds 3] [--budget 30] [--space owen|vanaowen]
                                   [--no-maps] [--quick] [--save FILE] [--load FILE] [--write docs/ompl-peer.md]

Needs OMPL's Python bindings (``pip install 'agrifly[bench]'``, the ``ompl`` wheel 2.x); without
them it prints one line and exits 2.  OMPL is a benchmark peer only: agrifly never needs it.
docs/ompl-peer.md explains the method at length; in short, for each mission and aircraft:

1. agrifly as a user runs it: ``python -m agrifly plan --dem FILE --start-geo
   LAT,LON,60 --end-geo LAT,LON,60 --aircraft P --json --out DIR`` (default settings otherwise,
   seed 0), one process per plan: exit status, whether the summary says flyable, the path's 3D
   length, the wall time of the whole command and the search time the summary states; and again
   with the length objective (``--weights 1,0,0,0``, OMPL's), the like-for-like row for "shorter";
2. OMPL on the very same problem: the agrifly argument list is parsed by agrifly's own parser
   and turned into the mission by agrifly's own :func:`agrifly.cli.spec.plan_spec` (the same DEM
   read the same way, the same margin, coarse-cell maxima, ceiling and aircraft; where agrifly
   planned again over its wider read, ``summary.json``'s ``wider_read``, OMPL searches that read too), solved
   by ``ompl.base.OwenStateSpace`` (turning radius R_min + 0.1 %, pitch the smaller of the climb
   and dive limits minus 0.5 deg) with ``ompl.geometric.RRT`` (range 120 m, start and goal each at
   8 headings), states valid inside the terrain read between the margin floor (over the bilinear
   ground and the coarse cells' maxima) and the 120 m ceiling, motions checked every 2 m, a fixed
   budget (``--budget``, default 30 s), then OMPL's path simplifier; ``--seeds`` seeds (default 3),
   one process per run so that each seed is reproducible;
3. every OMPL path, sampled at equal 1 m steps, judged by agrifly's own
   :func:`agrifly.flight.feasibility.check_path` with the plan's aircraft and hazards: it passes
   only when that says feasible; paths that fail only the turn-radius check, only where Owen's
   flight-path angle changes at once, are counted apart ("passes but for pitch changes");
4. time to OMPL's first solution (RRT stops at its first exact solution, so a run with agrifly's
   wall time as its budget solves exactly when its first solution plus the simplification came
   within that time: counted from the fixed-budget run);
5. whether a flyable path exists at all: shown when either planner found one that passes, else
   unknown; with the least horizontal distance the height difference needs at the climb or dive
   limit, against the direct distance.

Missions: the USGS 3-arc-second Jacksboro fault DEM that matplotlib ships (``benchmarks/flyable.py``),
``--missions`` seeded missions of 1-3 km between points at 60 m above ground, the height difference
between the end altitudes drawn stratified over 0-500 m, each read with the CLI's default margin
around its ends (1 km, more where the take-off or landing needs the room);
flown with ``--aircraft aerosonde`` and ``--aircraft j3cub``; and ``agrifly plan --map M`` (M in
map1..map3, the default mission, the generic aircraft).

``--quick`` is a smoke run: 3 missions, 1 seed, 5 s budget.  ``--write FILE`` writes the results
below the hand-written method in FILE (kept up to the line ``<!-- results -->``, else this
script's own).  Timings are wall-clock on whatever machine runs this.  Nothing here is a test.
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
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
from _common import write_page  # noqa: E402
from flyable import jacksboro_npz  # noqa: E402

PRESETS = ("aerosonde", "j3cub")
MAPS = ("map1", "map2", "map3")
END_AGL_M = 60.0
MAX_HEIGHT_DIFF_M = 500.0
LENGTH_M = (1000.0, 3000.0)
WINDOW_MARGIN_M = 1000.0  # the CLI's default read margin around the end points
MISSION_SEED = 2026
HEADINGS = 8
RRT_RANGE_M = 120.0
CHECK_STEP_M = 2.0  # OMPL's state checks along a motion
CHECK_BUFFER_M = 0.5  # kept above the floor and under the ceiling by those checked states
SAMPLE_STEP_M = 1.0  # OMPL's path sampled this finely for check_path
FINE_STEP_M = 0.1  # ... from OMPL's own interpolation at this step
PITCH_MARGIN_DEG = 0.5
SPACE = "owen"
RADIUS_FACTOR = 1.001  # sampled arcs of exactly R_min measure R_min cos(step / 2R) < R_min in check_path's fillet test
VANA_RADIUS_FACTOR = 1.01  # Vana-Owen paths bound the curvature of their horizontal and vertical projections, not the 3D one
MARKER = "<!-- results -->"
NEEDS = "ompl_peer: needs OMPL: pip install 'agrifly[bench]'"


# ---------------------------------------------------------------------------------------------------- missions

def draw_missions(dem_path: Path, n: int, seed: int = MISSION_SEED) -> list[dict]:
    """``n`` missions on the DEM: lengths uniform in 1-3 km, the k-th with a height difference
    between its ends in ``[k, k + 1) * 500 / n`` m, both ends 60 m above ground and valid for
    both presets (above the margin over their coarse cells), 1 km from the DEM's edges."""
    import warnings

    from agrifly.errors import AgriflyInputError
    from agrifly.flight.margin import CellMaxima
    from agrifly.flight.presets import get_aircraft
    from agrifly.flight.safety import Safety
    from agrifly.terrain.dem import load_dem

    dem = load_dem(dem_path)
    t, geo, b = dem.terrain, dem.geo, dem.terrain.bounds
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        checks = [(get_aircraft(p).aircraft, Safety.for_site(t, get_aircraft(p).aircraft)) for p in PRESETS]
    cells = CellMaxima(t)
    reach = CHECK_STEP_M / 2 + max(ac.cross_track_m for ac, _ in checks)  # as the OMPL checker's states

    def valid(p) -> bool:
        """agrifly accepts the end, and OMPL's checker too (module docstring: its buffer and reach)."""
        ground = float(t.height(p[0], p[1]))
        z = ground + END_AGL_M
        near = max(float(cells.height(p[0] + dx, p[1] + dy)) for dx in (-reach, reach) for dy in (-reach, reach))
        try:
            for ac, safety in checks:
                safety.check_endpoint("end", (p[0], p[1], z), t, ac)
                if z < max(near, ground) + safety.margin(ac).total_m + CHECK_BUFFER_M:
                    return False
        except AgriflyInputError:
            return False
        return True

    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        lo_dh, hi_dh = k * MAX_HEIGHT_DIFF_M / n, (k + 1) * MAX_HEIGHT_DIFF_M / n
        found = None
        for _ in range(200):  # batches of candidates, the first that fits is taken
            m = 4000
            length = rng.uniform(*LENGTH_M, m)
            ang = rng.uniform(0.0, 2.0 * np.pi, m)
            half = 0.5 * length[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
            room = np.abs(half) + WINDOW_MARGIN_M
            cx = b.xmin + room[:, 0] + rng.uniform(0, 1, m) * np.maximum(b.xmax - b.xmin - 2 * room[:, 0], 0)
            cy = b.ymin + room[:, 1] + rng.uniform(0, 1, m) * np.maximum(b.ymax - b.ymin - 2 * room[:, 1], 0)
            c = np.column_stack([cx, cy])
            p0, p1 = c - half, c + half
            dh = np.abs(t.height(p1[:, 0], p1[:, 1]) - t.height(p0[:, 0], p0[:, 1]))
            for i in np.flatnonzero((dh >= lo_dh) & (dh < hi_dh)):
                if valid(p0[i]) and valid(p1[i]):
                    found = (p0[i], p1[i], float(length[i]), float(dh[i]))
                    break
            if found:
                break
        if found is None:
            raise RuntimeError(f"no mission with a height difference of {lo_dh:.0f}-{hi_dh:.0f} m found")
        p0, p1, length, dh = found
        (la0, lo0), (la1, lo1) = geo.to_geo(*p0), geo.to_geo(*p1)
        argv = ["--dem", str(dem_path), "--start-geo", f"{float(la0):.6f},{float(lo0):.6f},{END_AGL_M:g}",
                "--end-geo", f"{float(la1):.6f},{float(lo1):.6f},{END_AGL_M:g}"]
        out.append({"label": str(k), "argv": argv, "length_m": length, "dh_m": dh})
    return out


# ---------------------------------------------------------------------------------------------------- agrifly

def run_agrifly(argv: list[str], out: Path) -> dict:
    """One ``agrifly plan ... --json --out DIR`` as a user runs it."""
    began = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "agrifly", "plan", *argv, "--json", "--out", str(out)],
                          capture_output=True, text=True)
    wall = time.perf_counter() - began
    try:
        s = json.loads(proc.stdout)
    except json.JSONDecodeError:
        s = None
    err = proc.stderr.strip().splitlines()
    f = (s or {}).get("feasibility") or {}
    return {"exit": proc.returncode, "wall_s": wall, "summary": s is not None,
            "flyable": bool(f.get("feasible")), "length_m": f.get("length_m"),
            "search_s": (s or {}).get("wall_time_s"), "margin_m": ((s or {}).get("safety") or {}).get("margin", {}).get("total_m"),
            "bounds": (s or {}).get("terrain_bounds_m"), "why": f.get("why_not") or "",
            "err": next((e for e in reversed(err) if "warning" not in e), "") if proc.returncode else "",
            "path_csv": str(out / "path.csv") if (out / "path.csv").exists() else None,
            "route": bool(((s or {}).get("route") or {}).get("found")),
            "wider": "wider_read" in (s or {})}  # planned again over the wider read (docs/routes.md)


def agrifly_warm_worker(argv: list[str]) -> dict:
    """agrifly's plan of ``argv`` timed as OMPL's solve is, in a process whose libraries and compiled kernels
    are loaded: the plan made twice in one process (the CLI's ``plan_mission``; seeded, the same plan
    both times), the second timed; then the path alone (:func:`agrifly.planning.plan.plan`: OMPL's job,
    start to end over the terrain, with no take-off or landing planned again and no way home), timed."""
    import warnings

    warnings.simplefilter("ignore")
    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec
    from agrifly.flightplan.replan import plan_mission
    from agrifly.planning.plan import plan

    spec = plan_spec(build_parser(["plan"]).parse_args(["plan", *argv, "--export", "none"]))
    first = plan_mission(spec)  # loads numba's kernels (the envelope's; the lattice's where a route is searched)
    began = time.perf_counter()
    again = plan_mission(spec)
    warm = time.perf_counter() - began
    path = plan(spec)
    return {"warm_s": warm, "search_s": again.result.wall_time_s, "same": bool(np.array_equal(first.path, again.path)),
            "path_s": path.result.wall_time_s, "path_flyable": bool(path.feasibility.feasible),
            "path_length_m": float(path.feasibility.length_m)}


def run_agrifly_warm(argv: list[str]) -> dict:
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--agrifly-worker", json.dumps(argv)],
                          capture_output=True, text=True)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    return json.loads(lines[-1]) if lines else {"warm_s": None, "search_s": None, "same": None}


# ---------------------------------------------------------------------------------------------------- OMPL worker

def _surfaces(terrain, high_ground, reach_m: float):
    """Pure-Python ``ground(x, y)`` (agrifly's surface: bilinear grid or Gaussian hills), ``top(x, y)``
    (the highest node of the coarse cell holding the point, or None) and ``top_near(x, y)`` (the highest
    over the cells within ``reach_m`` of it): one state is checked per call, where numpy's per-call cost
    would dominate.  ``ground`` and ``top_near`` at agrifly's own edge reach are compared with agrifly's
    surfaces in :func:`ompl_worker`."""
    from agrifly.terrain.base import GaussianHills, GridTerrain

    if isinstance(terrain, GridTerrain):
        z = np.asarray(terrain.heights, float)
        rows = z.tolist()
        ny, nx = z.shape
        cx, cy = terrain.cells
        ox, oy = terrain.origin

        def ground(x, y):
            u = min(max((x - ox) / cx, 0.0), nx - 1.0)
            v = min(max((y - oy) / cy, 0.0), ny - 1.0)
            i, j = min(int(u), nx - 2), min(int(v), ny - 2)
            fu, fv = u - i, v - j
            r0, r1 = rows[j], rows[j + 1]
            return (r0[i] * (1 - fu) * (1 - fv) + r0[i + 1] * fu * (1 - fv)
                    + r1[i] * (1 - fu) * fv + r1[i + 1] * fu * fv)
    elif isinstance(terrain, GaussianHills):
        peaks = [tuple(map(float, p)) for p in terrain.peaks]
        base = float(terrain.base)

        def ground(x, y):
            return base + sum(h * math.exp(-((x - xc) / xr) ** 2 - ((y - yc) / yr) ** 2) for xc, yc, h, xr, yr in peaks)
    else:  # any other terrain: agrifly's own, one point at a time (slow)
        def ground(x, y):
            return float(terrain.height_unchecked(np.array([x]), np.array([y]))[0])
    if high_ground is None:
        return ground, None, None
    # the cell maxima of the grid agrifly took them from (the DEM's own, where a large read is thinned)
    m = np.asarray(high_ground._z, float)
    mrows = m.tolist()
    my, mx = m.shape
    hx, hy = high_ground.cells
    hox, hoy = high_ground.origin

    def top(x, y):
        i = min(max(math.floor((x - hox) / hx), 0), mx - 1)
        j = min(max(math.floor((y - hoy) / hy), 0), my - 1)
        return mrows[j][i]

    def top_near(x, y):
        u, v = (x - hox) / hx, (y - hoy) / hy
        i, j = min(max(math.floor(u), 0), mx - 1), min(max(math.floor(v), 0), my - 1)
        fu, fv = (u - i) * hx, (v - j) * hy
        i0, i1 = max(i - 1, 0) if fu < reach_m else i, min(i + 1, mx - 1) if hx - fu < reach_m else i
        j0, j1 = max(j - 1, 0) if fv < reach_m else j, min(j + 1, my - 1) if hy - fv < reach_m else j
        if i0 == i1 and j0 == j1:  # the common case: one cell
            return mrows[j][i]
        return max(mrows[jj][ii] for jj in range(j0, j1 + 1) for ii in range(i0, i1 + 1))

    return ground, top, top_near


def ompl_worker(job: dict) -> dict:
    """One OMPL run on the mission an agrifly argument list describes (module docstring, 2-3)."""
    import warnings

    warnings.simplefilter("ignore")
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    from agrifly.cli.parser import build_parser
    from agrifly.cli.spec import plan_spec
    from agrifly.flight.feasibility import check_path
    from agrifly.io.pathcsv import read_path_csv
    from agrifly.flight.margin import EDGE_REACH_M
    from agrifly.terrain.base import height_clamped

    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(int(job["seed"]) + 1)  # OMPL takes 0 as "no seed given"
    spec = plan_spec(build_parser().parse_args(["plan", *job["argv"]]))
    if job.get("wider") and spec.wider_site is not None:  # agrifly's plan searched the wider read too
        spec = spec.widened()
    terrain, ac = spec.site.terrain, spec.flight_aircraft  # its clearance is the whole margin
    hazards = None if spec.safety.hazards.empty else spec.safety.hazards
    if hazards is not None and (hazards.zones or hazards.wires or hazards.masts):
        raise NotImplementedError("obstacles are not modelled in the OMPL validity checker")
    high = hazards.high_ground if hazards is not None else None
    # a state keeps the margin over the cells within half a check step, and within the aircraft's cross-track
    # allowance beyond it as agrifly's cell maxima do (their reach; the 1 mm edge reach of an aircraft without one)
    lateral = high.reach_m if high is not None and high.reach_m > EDGE_REACH_M else 0.0
    ground, top, top_near = _surfaces(terrain, high, CHECK_STEP_M / 2 + lateral)
    b = terrain.bounds
    rng = np.random.default_rng(0)
    qx, qy = rng.uniform(b.xmin, b.xmax, 5000), rng.uniform(b.ymin, b.ymax, 5000)
    err = max(abs(ground(x, y) - g) for x, y, g in zip(qx, qy, height_clamped(terrain, qx, qy)))
    if high is not None:  # agrifly's cell maxima take a point within high.reach_m (1 mm) of an edge as on it
        edge = _surfaces(terrain, high, high.reach_m)[2]
        err = max(err, max(abs(edge(x, y) - g) for x, y, g in zip(qx, qy, height_clamped(high, qx, qy))))
    if err > 1e-6:
        raise AssertionError(f"the OMPL checker's surfaces differ from agrifly's by {err:g} m")
    margin, ceiling = ac.min_clearance_m, ac.max_agl_m
    out = {"margin_m": margin, "bounds": [b.xmin, b.ymin, b.xmax, b.ymax], "r_min_m": ac.r_min_m}
    if job.get("agrifly_path"):  # the same check on agrifly's own path: does it agree with its summary?
        out["agrifly_recheck"] = bool(check_path(read_path_csv(job["agrifly_path"]), terrain, ac, hazards).feasible)

    calls = [0]
    # a motion is checked every CHECK_STEP_M of path, so each point of it lies within half a step of a checked
    # state: the checked state keeps the margin over the coarse cells within that reach, and a buffer under the
    # floor and the ceiling (the map's edge is taken as it is: the preset maps' ends lie on it)
    floor_m, ceiling_m = margin + CHECK_BUFFER_M, ceiling - CHECK_BUFFER_M
    xmin, xmax, ymin, ymax = b.xmin, b.xmax, b.ymin, b.ymax

    def valid(s) -> bool:
        calls[0] += 1
        x, y, z = s[0], s[1], s[2]
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return False
        g = ground(x, y)
        low = max(g, top_near(x, y)) if top_near is not None else g
        return low + floor_m <= z <= g + ceiling_m

    vana = job.get("space", SPACE) == "vanaowen"
    pitch = math.radians(min(ac.max_climb_deg, ac.max_dive_deg) - PITCH_MARGIN_DEG)
    radius = ac.r_min_m * (VANA_RADIUS_FACTOR if vana else RADIUS_FACTOR)
    space = (ob.VanaOwenStateSpace if vana else ob.OwenStateSpace)(radius, pitch)
    if hasattr(terrain, "heights"):
        zmin, zmax = float(np.min(terrain.heights)), float(np.max(terrain.heights))
    else:
        gx, gy = np.meshgrid(np.linspace(b.xmin, b.xmax, 401), np.linspace(b.ymin, b.ymax, 401))
        gz = height_clamped(terrain, gx, gy)
        zmin, zmax = float(gz.min()), float(gz.max()) + 1.0
    bounds = ob.RealVectorBounds(3)
    for i, (lo, hi) in enumerate(((b.xmin, b.xmax), (b.ymin, b.ymax), (zmin + margin, zmax + ceiling))):
        bounds.setLow(i, lo)
        bounds.setHigh(i, hi)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(valid)
    si.setMotionValidator((ob.VanaOwenMotionValidator if vana else ob.OwenMotionValidator)(si))
    si.setStateValidityCheckingResolution(CHECK_STEP_M / space.getMaximumExtent())
    si.setup()
    ss = og.SimpleSetup(si)

    def state(p, yaw):
        s = si.allocState()
        s[0], s[1], s[2] = float(p[0]), float(p[1]), float(p[2])
        s.setYaw(yaw)
        if vana:
            s.setPitch(0.0)  # level at the ends
        return s

    yaws = [-math.pi + 2.0 * math.pi * k / HEADINGS for k in range(HEADINGS)]
    for yaw in yaws:
        ss.addStartState(state(spec.start, yaw))
    goal = ob.GoalStates(si)
    for yaw in yaws:
        goal.addState(state(spec.end, yaw))
    ss.setGoal(goal)
    planner = og.RRT(si)
    planner.setRange(RRT_RANGE_M)
    ss.setPlanner(planner)
    ss.setup()
    status = ss.solve(float(job["budget_s"]))
    out["status"] = status.asString()
    out["solve_s"] = ss.getLastPlanComputationTime()
    out["solved"] = bool(ss.haveExactSolutionPath())
    out["valid_calls"] = calls[0]
    if not out["solved"]:
        return out
    out["raw_length_m"] = ss.getSolutionPath().length()
    ss.simplifySolution(max(float(job["budget_s"]) - out["solve_s"], 0.1))
    out["simplify_s"] = ss.getLastSimplificationTime()
    path = ss.getSolutionPath()
    path.interpolate(math.ceil(path.length() / FINE_STEP_M) + 1)
    fine = np.array([(s[0], s[1], s[2]) for s in path.getStates()], float)
    # uniform samples (equal 3D chords) for check_path: unequal neighbours would shrink its fillet radii
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(fine, axis=0), axis=1))])
    at = np.linspace(0.0, along[-1], max(2, round(along[-1] / SAMPLE_STEP_M) + 1))
    pts = np.column_stack([np.interp(at, along, fine[:, k]) for k in range(3)])
    rep = check_path(pts, terrain, ac, hazards)
    # horizontal turn radius of the fine samples: mean horizontal step over the change of heading
    step = np.hypot(*np.diff(fine[:, :2], axis=0).T)
    keep = step > 1e-9
    heading = np.unwrap(np.arctan2(*np.diff(fine[:, :2], axis=0)[keep][:, ::-1].T))
    bend = np.abs(np.diff(heading))
    mean_step = 0.5 * (step[keep][1:] + step[keep][:-1])
    curved = bend > 1e-12
    horizontal_radius = float(np.min(mean_step[curved] / bend[curved])) if curved.any() else math.inf
    # the largest step in the flight-path angle between neighbouring fine samples (Owen's paths change it at once)
    gamma = np.arctan2(np.diff(fine[:, 2])[keep], step[keep])
    pitch_step = float(np.degrees(np.max(np.abs(np.diff(gamma))))) if gamma.size > 1 else 0.0
    failed = {k for k in ("inside_map", "clearance_ok", "ceiling_ok", "turn_ok", "climb_ok", "dive_ok", "hazards_ok")
              if not getattr(rep, k)}
    out.update(passes=bool(rep.feasible), problems=rep.problems(), length_m=rep.length_m,
               horizontal_m=float(np.sum(np.hypot(*np.diff(pts[:, :2], axis=0).T))),
               turning_deg=float(np.degrees(np.sum(np.abs(np.diff(heading))))),
               min_clearance_m=rep.min_clearance_m, max_agl_m=rep.max_agl_m, min_turn_radius_m=rep.min_turn_radius_m,
               min_horizontal_radius_m=horizontal_radius if math.isfinite(horizontal_radius) else None,
               # the 3D turn check alone fails while every horizontal turn is wide enough: the radius is lost
               # where the flight-path angle changes (at a vertex of the path, or in a turn)
               pitch_change_only=failed == {"turn_ok"} and horizontal_radius >= ac.r_min_m - 1e-9,
               max_pitch_step_deg=pitch_step, max_climb_deg=rep.max_climb_deg, max_dive_deg=rep.max_dive_deg,
               samples=len(pts))
    return out


def run_ompl(argv: list[str], seed: int, budget: float, space: str = SPACE, agrifly_path: str | None = None,
             wider: bool = False) -> dict:
    job = {"argv": argv, "seed": seed, "budget_s": budget, "space": space, "agrifly_path": agrifly_path,
           "wider": wider}
    began = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", json.dumps(job)],
                              capture_output=True, text=True, timeout=budget + 300)
    except subprocess.TimeoutExpired:
        return {"solved": False, "status": "worker timed out", "error": "timed out"}
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        return {"solved": False, "status": "worker failed", "error": (proc.stderr.strip().splitlines() or ["?"])[-1]}
    r = json.loads(lines[-1])
    r["process_s"] = time.perf_counter() - began
    return r


# ---------------------------------------------------------------------------------------------------- tables

def _med(values):
    v = [x for x in values if x is not None]
    return float(np.median(v)) if v else None


def _f(v, fmt="{:.2f}", none="-"):
    return none if v is None else fmt.format(v)


def least_horizontal(dh: float, ac) -> float:
    """Least horizontal distance (m) that climbs or dives ``dh`` at the aircraft's limit (the end higher: climb)."""
    limit = ac.max_climb_deg if dh >= 0 else ac.max_dive_deg
    return abs(dh) / math.tan(math.radians(limit))


#: agrifly's objective made OMPL's: the path length alone (Eq. 6's weights 1, 0, 0, 0), the like-for-like row.
LENGTH_OBJECTIVE = ["--weights", "1,0,0,0"]


def evaluate(label: str, argv: list[str], seeds: int, budget: float, space: str, tmp: Path, info: dict) -> dict:
    a = run_agrifly(argv, tmp / f"agrifly-{label}")
    a["warm"] = run_agrifly_warm(argv)
    shortest = run_agrifly([*argv, *LENGTH_OBJECTIVE], tmp / f"agrifly-length-{label}")
    # OMPL searches the terrain agrifly searched: the wider read too where agrifly planned again over it
    runs = [run_ompl(argv, s, budget, space, a["path_csv"] if s == 0 else None, a["wider"]) for s in range(seeds)]
    return {**info, "label": label, "agrifly": a, "agrifly_length": shortest, "ompl": runs}


def _passes(r) -> bool:
    return bool(r.get("solved") and r.get("passes"))


def _nearly(r) -> bool:
    """Passes, or fails only agrifly's turn-radius check, there only where the flight-path angle changes."""
    return bool(r.get("solved") and (r.get("passes") or r.get("pitch_change_only")))


def _ompl_time(r) -> float:
    return r["solve_s"] + (r.get("simplify_s") or 0.0)


HEADER = ("| mission | length km | height diff m | least horizontal / direct | agrifly exit | agrifly flyable | "
          "agrifly length km | agrifly length km, length objective | agrifly wall s (search s; path alone, warm s) | OMPL solved | OMPL passes checks | OMPL passes but for "
          "pitch changes | OMPL length km | OMPL first solution s | OMPL passing within agrifly's wall | "
          "flyable path exists | why OMPL's paths fail |")
RULE = "|" + "|".join(["---"] * (HEADER.count("|") - 1)) + "|"


def _reason(p: str) -> str:
    """A failed check's short name, from :meth:`FeasibilityReport.problems`' line."""
    if p.startswith("only") and "coarse DEM cell" in p:
        return "cell maxima"
    if p.startswith("height above ground"):
        return "ceiling"
    return p.split(" ")[0]


def _shortest(c: dict) -> str:
    """The length-objective run's length (km), or why none: not flyable, or not measured."""
    a = c.get("agrifly_length")
    if a is None:
        return "-"
    return _f(a["length_m"] / 1000 if a["length_m"] else None) + ("" if a["flyable"] else " (not flyable)")


def row(c: dict, budget: float) -> str:
    a, runs = c["agrifly"], c["ompl"]
    n = len(runs)
    solved = [r for r in runs if r.get("solved")]
    passing = [r for r in runs if _passes(r)]
    nearly = [r for r in runs if _nearly(r)]
    within = [r for r in passing if _ompl_time(r) <= a["wall_s"]]
    ttfs = sorted(r["solve_s"] for r in solved)
    t_text = (f"{np.median(ttfs):.2f}" if len(ttfs) == n else
              (f"{', '.join(f'{t:.2f}' for t in ttfs)}; {n - len(ttfs)} > {budget:g}" if ttfs else f"> {budget:g}"))
    exists = ("yes" if (a["flyable"] or passing) else
              "but for OMPL's pitch changes" if nearly else "unknown")
    fails = []
    for r in solved:
        if not r.get("passes"):
            why = [_reason(p) for p in r.get("problems", [])]
            if r.get("pitch_change_only"):
                step = r.get("max_pitch_step_deg")
                why = [f"turn {r['min_turn_radius_m']:.0f} m at a pitch change"
                       + (f" (of up to {step:.1f} deg)" if step is not None else "")]
            fails.append(", ".join(why))
    fails += [r["error"] for r in runs if r.get("error")]
    length = _med([r["length_m"] / 1000 for r in passing]) if passing else _med([r["length_m"] / 1000 for r in nearly])
    length_text = _f(length) + (" (p)" if length is not None and not passing else "")
    return (f"| {c['label']} | {c['direct_m'] / 1000:.2f} | {c['dh_m']:.0f} | {_f(c.get('least_ratio'))} | "
            f"{a['exit']} | {'yes' if a['flyable'] else 'no'} | "
            f"{_f(a['length_m'] / 1000 if a['length_m'] else None)} | {_shortest(c)} | "
            f"{a['wall_s']:.1f} ({_f(a['search_s'], '{:.1f}')}; {_f((a.get('warm') or {}).get('path_s'))}) | {len(solved)}/{n} | {len(passing)}/{n} | "
            f"{len(nearly)}/{n} | {length_text} | {t_text} | {len(within)}/{n} | {exists} | "
            f"{'; '.join(fails)[:200]} |")


def _compare(cases: list[dict], ok, which: str = "agrifly") -> tuple:
    """Missions both solve (agrifly's run ``which`` flyable, an OMPL seed ``ok``): median agrifly / OMPL
    length ratio, wall / OMPL time and search / OMPL time (OMPL: the median over its ``ok`` seeds)."""
    both = [c for c in cases if c[which]["flyable"] and any(ok(r) for r in c["ompl"])]

    def o(c, key):
        return _med([key(r) for r in c["ompl"] if ok(r)])

    length = _med([c[which]["length_m"] / o(c, lambda r: r["length_m"]) for c in both])
    wall = _med([c[which]["wall_s"] / o(c, _ompl_time) for c in both])
    search = _med([c[which]["search_s"] / o(c, _ompl_time) for c in both if c[which]["search_s"]])
    warm = _med([c[which]["warm"]["search_s"] / o(c, _ompl_time) for c in both
                 if (c[which].get("warm") or {}).get("search_s")])
    alone = _med([c[which]["warm"]["path_s"] / o(c, _ompl_time) for c in both
                  if (c[which].get("warm") or {}).get("path_s") and c[which]["warm"].get("path_flyable")])
    return both, length, wall, search, warm, alone


def summary(name: str, cases: list[dict], budget: float) -> list[str]:
    n = len(cases)
    runs = [r for c in cases for r in c["ompl"]]
    a_ok = [c for c in cases if c["agrifly"]["flyable"]]
    o_ok = [c for c in cases if any(_passes(r) for r in c["ompl"])]
    o_nearly = [c for c in cases if any(_nearly(r) for r in c["ompl"])]
    exists = [c for c in cases if c["agrifly"]["flyable"] or c in o_ok]
    solved = [r for r in runs if r.get("solved")]
    passing = [r for r in runs if _passes(r)]
    nearly = [r for r in runs if _nearly(r)]
    within = sum(1 for c in cases for r in c["ompl"] if _passes(r) and _ompl_time(r) <= c["agrifly"]["wall_s"])
    pct = lambda k, m: f"{k}/{m} ({100.0 * k / m:.0f} %)" if m else "0/0"  # noqa: E731
    routed = sum(1 for c in a_ok if c["agrifly"].get("route"))
    out = [f"* **{name}**: agrifly flyable on {pct(len(a_ok), n)} missions ({routed} of them along a track of its "
           f"route search; exit 0 on {sum(c['agrifly']['exit'] == 0 for c in cases)}). OMPL: {len(solved)} of {len(runs)} runs solved within "
           f"{budget:g} s, {len(passing)} of them with a path that passes agrifly's checks ({within} of those within "
           f"agrifly's wall time on the mission), {len(nearly)} that pass or fail only the turn radius where the "
           f"flight-path angle changes; missions with a passing OMPL path {pct(len(o_ok), n)}, with one that "
           f"passes but for pitch changes {pct(len(o_nearly), n)}. A flyable path is known to exist on "
           f"{pct(len(exists), n)}."]
    for what, ok, which in (("passes the checks", _passes, o_ok), ("passes but for pitch changes", _nearly, o_nearly)):
        missed = [c["label"] for c in which if not c["agrifly"]["flyable"]]
        both, length, wall, search, warm, alone = _compare(cases, ok)
        out.append(f"  * OMPL's path {what}: agrifly flyable on each of those missions: "
                   f"{'yes' if not missed else 'no (missions ' + ', '.join(missed) + ')'}; on the {len(both)} "
                   f"mission{'' if len(both) == 1 else 's'} both solve, median length agrifly / OMPL {_f(length, '{:.3f}')}, median time agrifly's "
                   f"whole-command wall / OMPL's first solution + simplification {_f(wall)}, agrifly's search alone / "
                   f"the same {_f(search)}, agrifly's search in a warm process / the same {_f(warm)}, agrifly's "
                   f"path alone (no take-off, landing or way home planned again) in a warm process / the same {_f(alone)}.")
    if all("agrifly_length" in c for c in cases):  # measurements saved before this row have none
        short = [c for c in cases if c["agrifly_length"]["flyable"]]
        out.append(f"  * agrifly with the length objective (`{' '.join(LENGTH_OBJECTIVE)}`, OMPL's): flyable on "
                   f"{pct(len(short), n)} missions.")
        for what, ok, which in (("passes the checks", _passes, o_ok), ("passes but for pitch changes", _nearly, o_nearly)):
            missed = [c["label"] for c in which if not c["agrifly_length"]["flyable"]]
            both, length, wall, search, *_ = _compare(cases, ok, "agrifly_length")
            out.append(f"    * OMPL's path {what}: flyable on each of those missions: "
                       f"{'yes' if not missed else 'no (missions ' + ', '.join(missed) + ')'}; on the {len(both)} "
                       f"mission{'' if len(both) == 1 else 's'} both solve, median length agrifly / OMPL "
                       f"{_f(length, '{:.3f}')}, whole command / OMPL {_f(wall)}, search alone / OMPL {_f(search)}.")
    out.append(f"  * median time to OMPL's first solution over its solved runs "
               f"{_f(_med([r['solve_s'] for r in solved]))} s; agrifly's wall time median "
               f"{_f(_med([c['agrifly']['wall_s'] for c in cases]))} s, its search "
               f"{_f(_med([c['agrifly']['search_s'] for c in cases]))} s.")
    reasons = {}
    for r in solved:
        if not r.get("passes"):
            for k in sorted({_reason(p) for p in r.get("problems", [])}):
                reasons[k] = reasons.get(k, 0) + 1
    if reasons:
        out.append(f"  * failed checks of the {len(solved) - len(passing)} OMPL paths that do not pass (runs failing "
                   f"each): " + ", ".join(f"{k} {v}" for k, v in sorted(reasons.items())) + ".")
    recheck = [c["label"] for c in cases if c["ompl"] and "agrifly_recheck" in c["ompl"][0]
               and c["ompl"][0]["agrifly_recheck"] != c["agrifly"]["flyable"]]
    margins = [c["label"] for c in cases if c["ompl"] and c["agrifly"]["margin_m"] is not None
               and abs(c["ompl"][0].get("margin_m", -1) - c["agrifly"]["margin_m"]) > 1e-9]
    if recheck or margins:
        out.append(f"  * CONSISTENCY: agrifly's own path, checked here, disagrees with its summary on missions "
                   f"{recheck}; the OMPL side's margin differs from the summary's on {margins}.")
    return out


# ---------------------------------------------------------------------------------------------------- main

METHOD = """# agrifly against OMPL's Dubins-airplane planner

OMPL (the Open Motion Planning Library; the `ompl` wheel on PyPI, its nanobind Python bindings)
is the standard library of sampling-based planners. Its `OwenStateSpace` is the Dubins airplane
of Owen, Beard & McLain ("Implementing Dubins airplane paths on fixed-wing UAVs", 2015): Dubins
curves in the horizontal plane at a minimum turning radius, the altitude changed at a bounded
flight-path angle, with helical turns where a climb needs them. `benchmarks/ompl_peer.py` gives
OMPL the same missions as agrifly, on the same terrain, with the same margin, limits and time,
and judges its paths with agrifly's own checks. OMPL is a benchmark dependency only
(`pip install 'agrifly[bench]'`); agrifly never needs it to plan. Rerun:

    python benchmarks/ompl_peer.py --missions 15 --write docs/ompl-peer.md

(`--quick`: a smoke run of 3 missions, 1 seed, 5 s; `--save FILE` keeps the measurements as
JSON, `--load FILE` renders them again.)

## Method

**Missions.** The USGS 3-arc-second DEM of the Jacksboro fault, Tennessee (75 m x 92 m cells,
236-1,076 m, slopes to 36 deg) that matplotlib ships, written as in `benchmarks/flyable.py`.
Seeded missions of 1-3 km between two points 60 m above the ground; the k-th of N has a height
difference between its end altitudes in [k, k+1) x 500/N m, so the set runs from level to
500 m. Each end is one agrifly accepts for both presets (at least the margin above the highest
node of its coarse cell) and one OMPL's checker accepts (below). Each mission is planned on the
DEM read with the CLI's default margin around its ends (1 km; more where the take-off or landing
line needs it), with `--aircraft aerosonde` and with `--aircraft j3cub`; their
limits (`src/agrifly/flight/presets.py`): aerosonde 25 m/s, bank 30 deg, R_min 110 m, climb
6 deg, dive 4.5 deg, margin 26.5 m (5 m clearance + 16 m DEM accuracy + 5.5 m tracking); J-3
Cub 30 m/s, bank 25 deg, R_min 197 m, climb 2.5 deg, dive 4.5 deg, margin 29 m. Also the three
preset maps (`agrifly plan --map M`: 200 m x 200 m of hills, the default mission from
(0, 0, 10) to (200, 200, 30), the generic aircraft: 15 m/s, R_min 33 m, climb and dive 15 deg,
margin 5 m).

**agrifly** runs as a user runs it: `python -m agrifly plan --dem FILE
--start-geo LAT,LON,60 --end-geo LAT,LON,60 --aircraft P --json --out DIR`, every other setting
at its default (seed 0), one process per plan. Its time is the wall time of that whole command
(start-up, DEM read, search, every output file and figure); the search time its summary states
(`wall_time_s`) is shown in brackets. That search time includes what a fresh process pays once, on
its first plan, to load numba's compiled kernels from their cache (about 0.26 s, `docs/speed.md`), which
OMPL's solve time, taken after its library and state space are set up, does not; so each mission is
also planned twice in one process (`plan_mission` of the same spec, what the command runs, seeded: the same plan) and
the second plan's search time is reported as *agrifly's search in a warm process*. That plan is more
than OMPL's job: where the take-off or landing fails on the heading the path leaves or arrives on,
`plan_mission` plans the mission again on other headings (up to four times per end, `docs/routes.md`),
and where it returns to launch it searches a way home. So the same process then plans the path
alone (`agrifly.planning.plan.plan` of the spec: start to end over the terrain, the route search,
the wider read where the first is not flyable, the checks; nothing planned again for the ends),
timed by its summary's `wall_time_s`: *agrifly's path alone in a warm process*, the like-for-like
time against OMPL's start-to-goal solve. agrifly's default objective is the paper's Eq. 6 (length,
altitude, turning and pitch, weighted), OMPL's the length alone, so each mission is planned a
second time with the length objective (`--weights 1,0,0,0`, every other setting the same): the
like-for-like row for "shorter".

**OMPL gets the same problem by construction.** The same argument list is parsed by agrifly's
own parser and turned into the mission by agrifly's own `agrifly.cli.spec.plan_spec`, so the DEM
is read the same way and the margin, the coarse-cell maxima, the ceiling and the aircraft
are the plan's own (`MissionSpec.flight_aircraft`, `MissionSpec.safety.hazards`). Classes used:

* `ompl.base.OwenStateSpace(R, pitch)`, bounds the terrain read in x and y and the lowest floor
  to the highest ceiling in z; R = the aircraft's R_min + 0.1 % (a circle of exactly R_min
  sampled every metre measures R_min cos(1 m / 2R), a hair under it, in agrifly's fillet test);
  pitch = the smaller of the climb and dive limits minus 0.5 deg (OMPL's pitch bound is
  symmetric: 4 deg for the aerosonde, 2 deg for the J-3 Cub, 14.5 deg for the generic aircraft);
* `ompl.base.SpaceInformation` with a Python state-validity callback,
  `ompl.base.OwenMotionValidator`, motions checked every 2 m of path
  (`setStateValidityCheckingResolution(2 m / extent)`);
* `ompl.geometric.SimpleSetup`, start states at the start with 8 headings (every 45 deg) and
  `ompl.base.GoalStates` at the end with the same 8 (agrifly's ends have no heading);
* `ompl.geometric.RRT`, range 120 m; it stops at its first exact solution; then
  `SimpleSetup.simplifySolution` (OMPL's `PathSimplifier`) for the rest of the budget;
* `ompl.util.RNG.setSeed(seed + 1)`, one process per run, 3 seeds per mission.

A state is valid when it lies inside the terrain read and between the floor and the ceiling: at
least the margin above the bilinear ground and above the highest node of its coarse cell (what
agrifly's checks demand on cells this coarse), at most the 120 m ceiling above the ground. Both
surfaces are agrifly's, evaluated in pure Python (one state per call, where numpy's per-call cost
would dominate) and compared with agrifly's own on 5,000 points in every run. Because motions are
checked at states 2 m apart, each checked state keeps the margin over every coarse cell within
1 m of it (the cell maxima jump at cell edges) and stays 0.5 m inside the floor and the ceiling,
so that the path between checked states holds too; OMPL is that much stricter than the checks.
This is the configuration a colleague found to work in an earlier measurement; without the
ceiling OMPL's paths circle (hundreds of degrees of same-direction turning).

**Budget.** A fixed budget of 30 s per run (`--budget`), for the time to the first solution and
whether OMPL finds a path at all. The budget of agrifly's own time follows from it: RRT stops at
its first exact solution, so a run given agrifly's wall time on that mission solves exactly when
its first solution plus the simplification comes within that time. OMPL's time is measured inside
its process (planning and simplification; not the interpreter's start-up nor the DEM read, which
agrifly's wall time includes).

**Checks.** Every simplified OMPL path is sampled at equal 1 m steps (from OMPL's own
interpolation at 0.1 m) and judged by `agrifly.flight.feasibility.check_path(path, terrain,
aircraft, hazards)` with the plan's aircraft (its clearance the whole margin) and hazards (the
coarse-cell maxima): inside the map, clearance, ceiling, turn radius, climb, dive, hazards. A
path *passes* only when it says feasible. The same call on agrifly's own `path.csv` is compared
with its summary (a line CONSISTENCY appears when they disagree).

**Pitch changes.** Owen's paths hold one flight-path angle on each piece between the path's
vertices and change it at a vertex at once. agrifly's turn check is a 3D one (the largest fillet
that fits each vertex of the sampled path must be at least R_min, pull-ups and push-overs
included), so at 1 m samples such a step in the flight-path angle reads as a turn of a few tens
of metres: on 1 m chords a fillet radius r means a change of direction of 2 atan(1 / 2r) at that
sample (13 m: 4.4 deg; 30 m: 1.9 deg). No aircraft changes its flight-path angle at once, so
these paths are not flyable as they stand, but little is missing: rounding a step of d at R_min
moves the path by R_min (1/cos(d/2) - 1), under 0.3 m for the largest step the aerosonde's
4 deg pitch bound allows (8 deg), 0.12 m for the J-3 Cub's (4 deg) and 1.1 m for the generic
aircraft's (29 deg). The tables therefore also count
paths that *pass but for pitch changes*: they fail only the turn check, and every horizontal turn
(measured from the path's headings) is at least R_min. OMPL's `VanaOwenStateSpace` makes the
flight-path angle part of the state and bounds the curvature, so its paths have no such steps;
in a pilot (seed 0, 30 s, 5 missions x 2 aircraft) it solved 1 of 10 runs, against 5 of 10 for
`OwenStateSpace`, because every distance it computes is an iterative solve
(`--space vanaowen` runs it; its radius is set 1 % over R_min, since it bounds the curvature of
the horizontal and vertical projections rather than the 3D one). Sampling OMPL's path more
coarsely would hide the steps from the fillet test (agrifly's own paths are judged as written:
100 samples over the path); 1 m is chosen so that the test sees the curve OMPL returns.

**Lengths** are 3D: `check_path`'s `length_m` of the path as sampled (agrifly: its 100 samples;
OMPL: 1 m samples). *Flyable* means `check_path` says feasible (for agrifly, its summary's
`feasibility.feasible`; the exit status can still be 3 when only the mission files fail their own
checks, e.g. no room to land on a mountainside). *A flyable path exists* is "yes" when either
planner found one that passes, "but for OMPL's pitch changes" when OMPL's path passes but for
those, and "unknown" otherwise. *Least horizontal / direct* is the horizontal distance the height
difference needs at the climb limit (end higher) or the dive limit, over the direct distance:
above 1, a path must wander or circle to gain or lose the height inside the 120 m ceiling (agrifly's
route search, `agrifly.planning.route`, does; its summary's `route` block says when a plan used it).

**Caveats.** Timings are wall-clock on a 2-core machine whose other core was busy with other
work; the same OMPL run (the identical search: the same number of state checks) took 3.9 s once
and 6.0 s another time, so budget outcomes near the limit are noisy. OMPL's state checks are a
Python callback (20-25 us each, about 7 us of it in the Python surfaces): a C++ checker would make
OMPL several times faster; the times here are those of OMPL's Python bindings with a Python
checker, as a Python user would have it. agrifly's `path.csv` holds coordinates to 1 mm, so
rechecking a written path can flip a verdict at a limit (a dive of 15.0004 deg against a 15 deg
limit on map3 in a smoke run).

"""


def measure(args) -> dict:
    """Every mission, both planners: the record that :func:`render` turns into Markdown."""
    from agrifly.flight.aircraft import FixedWing
    from agrifly.flight.presets import get_aircraft
    from agrifly.terrain.presets import PRESET_END, PRESET_START

    began = time.perf_counter()
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    dirty = bool(subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True).stdout.strip())
    from importlib.metadata import version

    command = (f"python benchmarks/ompl_peer.py --missions {args.missions} --seeds {args.seeds} --budget {args.budget:g}"
               + (f" --space {args.space}" if args.space != SPACE else "") + (" --no-maps" if args.no_maps else ""))
    sections = []
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        dem = tmp / "jacksboro.npz"
        jacksboro_npz(dem)
        missions = draw_missions(dem, args.missions)
        subprocess.run([sys.executable, "-m", "agrifly", "plan", "--map", "map1", "--json", "--out", str(tmp / "warm")],
                       capture_output=True)  # first run after an install or an edit compiles bytecode and kernels
        for name in PRESETS:
            ac = get_aircraft(name).aircraft
            cases = []
            for m in missions:
                info = {"direct_m": m["length_m"], "dh_m": m["dh_m"],
                        "least_ratio": least_horizontal(m["dh_m"], ac) / m["length_m"]}
                c = evaluate(f"{name}-{m['label']}", m["argv"] + ["--aircraft", name], args.seeds, args.budget,
                             args.space, tmp, info)
                c["label"] = m["label"]
                cases.append(c)
                print(f"{name}: " + row(c, args.budget), file=sys.stderr, flush=True)
            sections.append({"title": f"Jacksboro DEM, `--aircraft {name}`", "cases": cases})
        if not args.no_maps:
            ac = FixedWing()
            p0, p1 = np.array(PRESET_START), np.array(PRESET_END)
            direct = float(np.hypot(*(p1[:2] - p0[:2])))
            dh = float(p1[2] - p0[2])  # the default ends, given above the datum
            cases = []
            for mp in MAPS:
                info = {"direct_m": direct, "dh_m": dh, "least_ratio": least_horizontal(dh, ac) / direct}
                c = evaluate(mp, ["--map", mp], args.seeds, args.budget, args.space, tmp, info)
                cases.append(c)
                print(row(c, args.budget), file=sys.stderr, flush=True)
            sections.append({"title": "preset maps, the generic aircraft (`agrifly plan --map M`)", "cases": cases})
    import hashlib

    import agrifly

    src = Path(agrifly.__file__).resolve().parent
    tree = hashlib.sha256(b"".join(f.read_bytes() for f in sorted(src.rglob("*.py")))).hexdigest()[:12]
    return {"date": time.strftime("%Y-%m-%d"), "machine": platform.machine(), "agrifly_src": str(src),
            "agrifly_tree": tree, "cores": os.cpu_count(),
            "python": platform.python_version(), "ompl": version("ompl"), "commit": commit, "dirty": dirty,
            "command": command, "budget_s": args.budget, "space": args.space, "minutes": (time.perf_counter() - began) / 60,
            "sections": sections}


def _source(record: dict) -> str:
    if "agrifly_tree" not in record:
        return ""
    where = "" if Path(record["agrifly_src"]) == ROOT / "src" / "agrifly" else f" read from {record['agrifly_src']}"
    return f" (its .py files hash to {record['agrifly_tree']}{where})"


def render(record: dict) -> str:
    budget = record["budget_s"]
    out = [f"Measured {record['date']} on {record['machine']}, {record['cores']} cores (the benchmark runs one "
           f"process at a time), Python {record['python']}, ompl {record['ompl']}, agrifly at commit "
           f"{record['commit']}{' with uncommitted changes in the working tree' if record['dirty'] else ''}"
           f"{_source(record)}, "
           f"OMPL state space `{ 'VanaOwenStateSpace' if record['space'] == 'vanaowen' else 'OwenStateSpace'}`: "
           f"`{record['command']}` ({record['minutes']:.0f} min).", "", "### Summary", ""]
    for sec in record["sections"]:
        out += summary(sec["title"], sec["cases"], budget)
    for sec in record["sections"]:
        out += ["", f"### {sec['title']}", "", HEADER, RULE] + [row(c, budget) for c in sec["cases"]]
        odd = [(c["label"], c["agrifly"]["exit"], c["agrifly"]["err"]) for c in sec["cases"] if c["agrifly"]["exit"]]
        if odd:
            out += ["", "agrifly's non-zero exits:", ""] + [f"* {k}: exit {code}: {e[:240]}" for k, code, e in odd]
    out += ["", "Columns: *least horizontal / direct* the horizontal distance the height difference needs at the "
            "climb (end higher) or dive limit, over the direct distance; *OMPL solved* the seeds with an exact "
            "solution within the fixed budget; *passes checks* those whose simplified path agrifly's `check_path` "
            "calls feasible; *passes but for pitch changes* those, and those that fail only the turn-radius check "
            "and only where the flight-path angle changes (every horizontal turn is wide enough); *OMPL length* the "
            "median over the passing seeds, or, marked (p), over those passing but for pitch changes; *first "
            "solution* the median over the seeds (each solved seed listed when some did not solve); *within "
            "agrifly's wall* the passing seeds whose first solution plus simplification came within agrifly's "
            "whole-command wall time on that mission; *why OMPL's paths fail* one entry per solved seed that does "
            "not pass (the failed checks; for a pitch change the 3D turn radius `check_path` measured there)."]
    return "\n".join(out) + "\n"


def main() -> int:
    if len(sys.argv) >= 3 and sys.argv[1] == "--agrifly-worker":
        print(json.dumps(agrifly_warm_worker(json.loads(sys.argv[2]))), flush=True)
        return 0
    if len(sys.argv) >= 3 and sys.argv[1] == "--worker":
        result = ompl_worker(json.loads(sys.argv[2]))
        print(json.dumps(result), flush=True)
        os._exit(0)  # skip the bindings' teardown, which reports leaked objects on stderr
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions", type=int, default=20, help="Jacksboro missions (default 20)")
    ap.add_argument("--seeds", type=int, default=3, help="OMPL seeds per mission (default 3)")
    ap.add_argument("--budget", type=float, default=30.0, help="OMPL's fixed budget per run, s (default 30)")
    ap.add_argument("--space", choices=("owen", "vanaowen"), default=SPACE,
                    help="OMPL state space: OwenStateSpace (default) or VanaOwenStateSpace")
    ap.add_argument("--no-maps", action="store_true", help="skip map1-map3")
    ap.add_argument("--quick", action="store_true", help="smoke run: 3 missions, 1 seed, 5 s budget")
    ap.add_argument("--write", default=None, metavar="FILE", help="write the results below the method in FILE")
    ap.add_argument("--save", default=None, metavar="FILE", help="also save the measurements as JSON")
    ap.add_argument("--load", default=None, metavar="FILE", help="render saved measurements instead of measuring")
    args = ap.parse_args()
    if args.load is None:
        try:
            import ompl  # noqa: F401
            from ompl import base, geometric  # noqa: F401
        except ImportError:
            print(NEEDS, file=sys.stderr)
            return 2
    if args.quick:
        args.missions, args.seeds, args.budget = 3, 1, 5.0
    record = json.loads(Path(args.load).read_text()) if args.load else measure(args)
    if args.save:
        Path(args.save).write_text(json.dumps(record, indent=1))
    text = render(record)
    print(text)
    if args.write:
        write_page(args.write, METHOD, MARKER, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
