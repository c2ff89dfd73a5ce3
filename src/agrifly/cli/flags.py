"""Every command's flags in tables of rows ``(flag, default or type, metavar or choices, help)`` (:func:`_flags`).
A type (``float``, ``int``, ``str``, :func:`triple`) means no default, ``False`` a switch, any other value the
default, its type the flag's; a list in the third place is the flag's choices.  The help shows the default from
that value (:class:`~agrifly.cli.parser.Formatter`); a help saying "default ..." describes one that depends on
other input.  One function per command, named as it, called for the command run only (these tables read the
stages' defaults, which load NumPy)."""

from __future__ import annotations

import argparse

from ..errors import comma_numbers
from ..flight.presets import aircraft_names
from ..optimizers import algorithm_names
from ..spec import (ALTITUDE_FRAMES, AUTOPILOTS, DEFAULT_ALGORITHM, DEFAULT_CV_LIMIT, DEFAULT_GIVE_UP, DEFAULT_ITERS,
                    DEFAULT_MIN_COVERAGE, DEFAULT_PATIENCE, DEFAULT_POLISH, DEFAULT_POP, DEFAULT_PUMP_PWM,
                    DEFAULT_RESERVE, DEFAULT_RESTARTS, DEFAULT_SPRAY_AGL_M, DEFAULT_TURN_RADIUS_FACTOR,
                    DEFAULT_WEIGHTS, FINISHES, FORMULATIONS, HELICES, LAUNCHES)
from ..spray.drift import DEFAULT_CLASS, DEFAULT_MAX_WIND, SPRAY_CLASSES
from ..terrain.presets import map_names
from ..terrain.site import DEFAULT_READ_MARGIN_M

PROFILES = ["gaussian", "trapezoid"]


def triple(text: str) -> tuple[float, float, float]:
    """``X,Y,Z`` for argparse's ``type=`` (its own error on a mistake)."""
    values = comma_numbers(text)
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def _flags(p, rows) -> None:
    """Declare each row ``(flag, default or type, metavar or choices, help[, argparse keywords])``."""
    for flag, value, metavar, help_, *more in rows:
        kw = {**(more[0] if more else {}), **({"choices": metavar} if isinstance(metavar, list) else {"metavar": metavar})}
        if value is False:
            p.add_argument(flag, action="store_true", help=help_, **{k: v for k, v in kw.items() if k != "metavar"})
            continue
        if isinstance(value, type) or callable(value):
            default, kind = None, (None if value is str else value)
        else:
            default, kind = value, (type(value) if isinstance(value, (int, float)) else None)
        p.add_argument(flag, default=default, help=help_, **({"type": kind} if kind else {}), **kw)


def _terrain(p) -> None:
    _flags(p, [
        ("--map", str, map_names(), "preset map (default map1 unless --dem)"),
        ("--dem", str, "FILE", "elevation model: .tif (extra geo), .asc, .npy, .npz"),
        ("--dem-cell", float, "M", "cell size of a .npy/.npz DEM that does not say it (degrees for crs 'geographic')"),
        ("--dem-origin", str, "X,Y", "x,y of the first node of a .npy/.npz DEM that does not say it"),
        ("--window", str, "XMIN,YMIN,XMAX,YMAX", "read only this part of the DEM: metres east/north of a geographic "
         "DEM's centre, or a projected one's own coordinates"),
        ("--window-geo", str, "LAT1,LON1,LAT2,LON2", "read only this part of the DEM, two opposite corners in degrees"),
        ("--margin", float, "M", f"read the DEM this far round the route, without a window (default {DEFAULT_READ_MARGIN_M:g}"
         " m, farther where take-off, landing or search need, 1.5 times for a plan not flyable in it)"),
        ("--origin", str, "LAT,LON[,ALT]", "place a preset map on Earth: its (0,0), datum altitude (default 25.0,102.7,1900)")])


def _aircraft(p, simulate: bool = True) -> None:
    _flags(p, [
        ("--aircraft", str, "NAME", "a simulated aircraft whose limits " + ("to plan with (and --simulate flies)" if simulate else "to check against") + ": "
         + ", ".join(aircraft_names()) + "; the flags below override its values"),
        *((flag, float, metavar, f"{what}, or the --aircraft's)") for flag, metavar, what in (
            ("--airspeed", "M/S", "cruise airspeed (default 15 m/s"), ("--max-bank", "DEG", "largest bank (default 35 deg"),
            ("--max-climb", "DEG", "largest climb angle (default 15 deg"), ("--swath", "M", "spray swath (default 20 m"),
            ("--max-dive", "DEG", "largest dive angle (default 15 deg"))),
        ("--min-clearance", float, "M", "safety height above ground (default 5 m)"),
        ("--spray-band", str, "MIN,MAX", "spraying height band above ground (default 8,30 m)"),
        ("--max-agl", float, "M", "ceiling above ground the path may rise to where the terrain demands (default 120 m)"),
        ("--tracking-allowance", float, "M", "height the autopilot may lose against the path, kept on top of the margin "
         "(default the --aircraft's, measured in JSBSim, else 0)"),
        ("--cross-track-allowance", float, "M", "how far beside its track the aircraft may fly: a coarse DEM's cell "
         "maxima are kept that far round it (default the --aircraft's, else 0)"),
        *[("--simulate", False, None, "fly the mission files in JSBSim with --aircraft's model (extra sim): flown.csv, "
           "simulation.json, flight.png; exit 3 when not flown within tolerance")] * simulate])


def _safety(p) -> None:
    _flags(p, [
        ("--dem-accuracy", float, "M", "vertical error of the DEM at 90%% (default: what the file says, else by cell size)"),
        ("--canopy", 0.0, "M", "height of the crop or trees on the ground, added to the clearance"),
        ("--obstacles", str, "FILE", "GeoJSON or KML (longitude/latitude): polygons are no-fly zones, LineStrings with "
         "height_m wires, Points with height_m and radius_m masts"),
        ("--obstacle-margin", float, "M", "kept outside no-fly zones and above wires and masts (default --min-clearance)")])


def _wind(p, limit: bool) -> None:
    _flags(p, [
        ("--wind", str, "SPEED,FROM_DEG", "wind speed (m/s) and the direction it blows from (degrees clockwise from north)"),
        ("--droplet-vmd", DEFAULT_CLASS, "MICRONS|CLASS", "droplet volume median diameter (um) or a spray class: "
         + ", ".join(SPRAY_CLASSES)),
        *[("--max-wind", DEFAULT_MAX_WIND, "M/S", "refuse to plan spraying above this wind")] * limit])


def _exports(p, out: str) -> None:
    _flags(p, [
        ("--export", "all", "FORMATS", "mission files: comma list of plan,waypoints,geojson,kml, or all or none"),
        ("--waypoint-tolerance", 1.0, "M", "thinned waypoints stay this close to the path (their legs above the margin)"),
        ("--out", out, "DIR", "output directory"),
        ("--autopilot", AUTOPILOTS[0], list(AUTOPILOTS), "the firmware the mission files are for"),
        ("--launch", LAUNCHES[0], list(LAUNCHES), "take off from home (ground) or begin airborne (air)"),
        ("--finish", FINISHES[0], list(FINISHES), "land straight ahead of the end, return to launch, or none"),
        ("--altitude-frame", ALTITUDE_FRAMES[0], list(ALTITUDE_FRAMES), "altitudes written above sea level (those "
         "checked), above home, or above terrain (the autopilot's terrain data decides)")])
    _pump(p, px4=True)
    _flags(p, [("--acceptance-radius", 2.0, "M", "each waypoint's acceptance radius; ArduPlane switches legs at its "
                "finish line")])


def _pump(p, px4: bool) -> None:
    _flags(p, [
        ("--pump-servo", int, "N", "ArduPilot: the pump on servo output N, switched by DO_SET_SERVO (default 9)"),
        ("--pump-relay", int, "N", "ArduPilot: the pump on relay N instead"),
        *[("--pump-actuator", int, "N", "PX4: the pump on actuator set N (1-4), by DO_SET_ACTUATOR (default 1)")] * px4,
        ("--pump-pwm", ",".join(map(str, DEFAULT_PUMP_PWM)), "ON,OFF", "the pump servo's PWM on and off (us)")])


def _report(p, figures: str, json_of: str = "the summary") -> None:
    _flags(p, [("--no-figure", False, None, f"skip {figures}"), ("--json", False, None, f"print {json_of} as JSON")])


def _outputs(p, out: str, figures: str, unflyable: str) -> None:
    _exports(p, out)
    _report(p, figures)
    _flags(p, [("--allow-infeasible", False, None, f"exit 0 even when {unflyable} (default: exit 3)")])


def _search(p, transits: bool) -> None:
    what = "optimiser of the transits where no straight line is flyable" if transits else "optimiser"
    _flags(p, [("--algorithm", DEFAULT_ALGORITHM, "NAME", f"{what}; one of: " + ", ".join(algorithm_names())),
               ("--seed", 0, None, "random seed" + " of the transit planner" * transits)])


def plan(p) -> None:
    _terrain(p)
    _flags(p, [
        ("--start", triple, "X,Y,Z", "start in local metres, z above the datum (preset maps: default 0,0,10)"),
        ("--end", triple, "X,Y,Z", "end in local metres (preset maps: default 200,200,30)"),
        ("--start-geo", str, "LAT,LON,AGL", "start in degrees, height above ground in m"),
        ("--end-geo", str, "LAT,LON,AGL", "end in degrees, height above ground in m")])
    _search(p, transits=False)
    _flags(p, [
        ("--pop", DEFAULT_POP, None, "population size"),
        ("--iters", DEFAULT_ITERS, None, "iterations per attempt"),
        ("--formulation", "terrain-following", list(FORMULATIONS), "terrain-following: a path derived to be flyable; "
         "paper: the paper's spline"),
        ("--helices", "auto", list(HELICES), "circle to climb or descend: only when no flyable path is found without "
         "(auto), never, or always"),
        ("--restarts", DEFAULT_RESTARTS, None, "further attempts while no flyable path is found"),
        ("--patience", DEFAULT_PATIENCE, None, "stop once flyable and not improving for this many iterations, 0 never"),
        ("--give-up", DEFAULT_GIVE_UP, "N", "restart an attempt that has found nothing flyable by iteration N, 0 never"),
        ("--time-limit", float, "SECONDS", "wall-clock limit on the search, restarts included (default none)"),
        ("--polish", DEFAULT_POLISH, "N", "evaluations of a final compass-search polish of the best path, 0 none"),
        ("--weights", ",".join(f"{w:g}" for w in DEFAULT_WEIGHTS), "W1,W2,W3,W4", "weights of F1..F4"),
        ("--band-weight", 0.0, "W", "added cost per second flown outside the spraying band; 0 is Eq. 6 alone")])
    _aircraft(p)
    _safety(p)
    _wind(p, limit=True)
    _flags(p, [
        ("--cell", 1.0, "M", "cell of the coverage and deposition grids of summary.json and coverage.png"),
        ("--no-kinematic-penalty", False, None, "do not penalise turn radius and climb/dive limits (Fig. 3 'without')")])
    _outputs(p, "agrifly-out", "plan.png, coverage.png and mission.html", "the best path found is infeasible")


def cover(c) -> None:
    _flags(c, [("--field", str, "FIELD", "the field: a GeoJSON or KML file (longitude/latitude; polygons, holes) or "
                "X1,Y1;X2,Y2;... in m", {"required": True})])
    _terrain(c)
    _flags(c, [
        ("--home", triple, "X,Y,Z", "take-off and refill point in local metres, z above the datum (preset maps: "
         "default 0,0,10)"),
        ("--home-geo", str, "LAT,LON,AGL", "home in degrees, height above ground in m"),
        ("--end", triple, "X,Y,Z", "where the mission ends (default home)"),
        ("--end-geo", str, "LAT,LON,AGL", "end point in degrees, height above ground"),
        ("--spray-agl", DEFAULT_SPRAY_AGL_M, "M", "height above ground flown on the lanes"),
        ("--lane-spacing", "auto", "auto|M", "lane spacing: auto (the effective swath at --cv-limit) or metres"),
        ("--cv-limit", DEFAULT_CV_LIMIT, "CV", "CV of overlapped passes that defines the effective swath"),
        ("--angle", "auto", "auto|DEG", "lane direction: auto (chosen for the terrain) or degrees clockwise from north"),
        ("--turn-radius-factor", DEFAULT_TURN_RADIUS_FACTOR, "F", "headland turns on circles of F x R_min, F >= 1"),
        ("--tank", str, "LITRES|none", "tank volume: sorties return home to refill; none: one sortie (default the "
         "--aircraft's, else none)"),
        ("--endurance", float, "MINUTES", "flight time on a full battery or tank (default the --aircraft's, else not "
         "checked)"),
        ("--reserve", float, "SHARE", f"share of the endurance no sortie may use (default {DEFAULT_RESERVE:g})"),
        ("--flow", float, "L/MIN", "boom flow (default 18 L/min)"),
        ("--rate", float, "L/HA", "application rate: sets the flow instead"),
        ("--max-flow", float, "L/MIN", "the pump's largest flow (default: not checked)"),
        ("--profile", "gaussian", PROFILES, "cross-track deposit profile, FWHM = --swath")])
    _search(c, transits=True)
    _aircraft(c)
    _safety(c)
    _wind(c, limit=True)
    _flags(c, [
        ("--cell", 1.0, "M", "cell of the evaluation grid"),
        ("--min-coverage", DEFAULT_MIN_COVERAGE, "SHARE", "share of the field the deposit must cover for the job done"),
        ("--allow-incomplete", False, None, "exit 0 even when the deposit covers less than --min-coverage (default: "
         "exit 3)")])
    _outputs(c, "agrifly-cover", "cover.png and mission.html", "the mission is not flyable")


def simulate(m) -> None:
    m.add_argument("files", nargs="+", metavar="FILE", help="mission files, one per sortie, flown as ArduPlane's AUTO "
                   "mode, or a run's directory (its mission files in sortie order); or one CSV naming x, y, z (m), "
                   "flown as a path (a sortie column splits it into flights)")
    _terrain(m)
    _flags(m, [
        ("--aircraft", "aerosonde", "NAME", "the model to fly: " + ", ".join(aircraft_names())),
        ("--airspeed", float, "M/S", "a path CSV's airspeed (default the aircraft's); a mission's is its own")])
    _wind(m, limit=False)
    _flags(m, [("--min-clearance", float, "M", "the aircraft's clearance, the margin's first part (default its own)"),
               ("--max-agl", float, "M", "the plan's ceiling above ground, judged with the tracking allowance (default "
                "the aircraft's)")])
    _safety(m)
    _flags(m, [("--params", str, "FILE", "ArduPlane parameters of the mission (default mission.param beside the first "
                "file, if any)")])
    _pump(m, px4=False)
    _flags(m, [
        ("--field", str, "FIELD", "score the flown spray over this field (GeoJSON, KML or X1,Y1;X2,Y2;...) beside the "
         "planned"),
        ("--xtrack-limit", 10.0, "M", "largest 95th-percentile cross-track error within tolerance"),
        ("--l1-period", float, "S", "L1 guidance period (default: a mission's NAVL1_PERIOD, else 17 s, ArduPilot's)"),
        ("--l1-damping", float, "ZETA", "L1 guidance damping (default: a mission's NAVL1_DAMPING, else 0.75, ArduPilot's)"),
        ("--out", "agrifly-sim", "DIR", "output directory")])
    _report(m, "flight.png", "simulation.json")


def bench(b) -> None:
    _flags(b, [
        ("--function", "all", "F1..F9|all", "function(s), comma list or all"),
        ("--algorithm", "all", "NAME|all", "algorithm(s), comma list or all"),
        ("--runs", 30, None, "runs per function and algorithm"),
        ("--pop", 30, None, "population size"),
        ("--iters", 500, None, "iterations"),
        ("--seed", 0, None, "base seed; run k uses a seed derived from it"),
        ("--json", False, None, "print records {function, algorithm, seed, best, curve}")])


def evaluate(e) -> None:
    e.add_argument("path_csv", metavar="PATH_CSV", help="CSV naming x, y, z (m); a spray column (a cover's) is read")
    _terrain(e)
    _flags(e, [
        ("--swath", float, "M", "swath width in m (default: the aircraft's, 20)"),
        ("--airspeed", float, "M/S", "the airspeed the path is flown at, for its dose (default 15 m/s)"),
        ("--cell", 1.0, "M", "grid cell size in m"),
        ("--counting", "passes", ["passes", "samples"], "counting mode"),
        ("--c-ideal", 1.0, "N", "ideal spray count of Eq. 8"),
        ("--swath-model", "fixed", ["fixed", "cone"], "fixed swath, or one growing with height above ground"),
        ("--profile", "gaussian", PROFILES, "cross-track deposit profile"),
        ("--polygon", str, "X1,Y1;X2,Y2;...", "target crop area as polygon vertices in m (default: the whole map)")])
    _wind(e, limit=False)
    _flags(e, [("--json", False, None, "print the irrigation object as JSON")])


def export(x) -> None:
    x.add_argument("path_csv", metavar="PATH_CSV", help="CSV file with a header naming x, y and z (m)")
    _terrain(x)
    _exports(x, "agrifly-export")
    _aircraft(x, simulate=False)
    _safety(x)


def reproduce(r) -> None:
    _flags(r, [
        ("--out", "agrifly-reproduce", "DIR", "output directory"),
        ("--runs", int, None, "runs per configuration (default 30; 3 with --quick)"),
        ("--only", str, "NAMES", "comma list of table3,table5,table7,table8,weights,constraints,terrain,evaluations,"
         "flyable (default all)"),
        ("--jobs", int, None, "local worker processes (default: the machine's cores)"),
        ("--executor", "local", ["local", "dask"], "local process pool or Dask"),
        ("--scheduler", str, "ADDRESS", "a running Dask scheduler (default: a local cluster)"),
        ("--quick", False, None, "few runs and a small budget (for tests)")])


def view(v) -> None:
    v.add_argument("run_dir", metavar="RUN_DIR", help="an output directory of agrifly plan or cover")
    _flags(v, [("--no-open", False, None, "print the file's path instead of opening it")])
