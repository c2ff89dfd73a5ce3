"""The command line's arguments: every flag, its default and its help, by command."""

from __future__ import annotations

import argparse
import difflib

from ..errors import AgriflyInputError
from ..flight.presets import aircraft_names
from ..optimizers import algorithm_names
from ..spec import (ALTITUDE_FRAMES, AUTOPILOTS, DEFAULT_ALGORITHM, DEFAULT_CV_LIMIT, DEFAULT_GIVE_UP, DEFAULT_ITERS,
                    DEFAULT_MIN_COVERAGE, DEFAULT_PATIENCE, DEFAULT_POLISH, DEFAULT_POP, DEFAULT_RESERVE, DEFAULT_RESTARTS,
                    DEFAULT_SPRAY_AGL_M, DEFAULT_TURN_RADIUS_FACTOR, DEFAULT_WEIGHTS, FINISHES, FORMULATIONS, HELICES, LAUNCHES)
from ..spray.drift import DEFAULT_CLASS, DEFAULT_MAX_WIND, SPRAY_CLASSES
from ..terrain.presets import map_names
from ..terrain.site import DEFAULT_READ_MARGIN_M
from .parse import triple

EXIT_USAGE, EXIT_INFEASIBLE = 2, 3  # a user mistake (one line on stderr); an infeasible plan or incomplete job


class Parser(argparse.ArgumentParser):
    """argparse that reports a usage mistake as one line and exit status 2, takes options only spelled
    out in full (``--win`` is not ``--window``) and values that start with a minus (``--start -5,0,10``)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):  # noqa: D401 - argparse API
        raise AgriflyInputError(message)

    def parse_args(self, args=None, namespace=None):
        """As argparse's, but an option the command lacks is refused first, by name, with the options it
        abbreviates or the nearest one (argparse would report a required option missing instead); and the
        token after an option that takes a value is its value, even "-5,0,10" (argparse takes it for an option)."""
        args, options = list(args or []), dict(self._option_string_actions)
        for sub in (a for a in self._actions if isinstance(a, argparse._SubParsersAction)):
            command = next((a for a in args if not a.startswith("-")), None)
            options.update(sub.choices[command]._option_string_actions if command in sub.choices else {})
        for flag in (t.split("=", 1)[0] for t in args if t.startswith("--") and len(t) > 2):
            if flag not in options:
                near = sorted(o for o in options if o.startswith(flag))[:4] or difflib.get_close_matches(flag, sorted(options), 1, 0.6)
                raise AgriflyInputError(f"unknown option {flag}" + (f"; did you mean {' or '.join(near)}?" if near else ""))
        joined = []
        for token in args:
            takes_value = joined and joined[-1] in options and options[joined[-1]].nargs is None
            if takes_value and len(token) > 1 and token[0] == "-" and (token[1].isdigit() or token[1] == "."):
                token = f"{joined.pop()}={token}"
            joined.append(token)
        return super().parse_args(joined, namespace)


def _terrain(p) -> None:
    p.add_argument("--map", default=None, choices=map_names(), help="preset map (default map1 unless --dem)")
    p.add_argument("--dem", default=None, metavar="FILE", help="elevation model: .tif (extra geo), .asc, .npy, .npz")
    p.add_argument("--dem-cell", type=float, default=None, metavar="M", help="cell size of a .npy/.npz DEM that does not say it")
    p.add_argument("--dem-origin", default=None, metavar="X,Y", help="x,y of the first node of a .npy/.npz DEM that does not say it")
    p.add_argument("--window", default=None, metavar="XMIN,YMIN,XMAX,YMAX",
                   help="read only this part of the DEM: metres east/north of a geographic DEM's centre, "
                        "or the CRS's own coordinates of a projected one")
    p.add_argument("--window-geo", default=None, metavar="LAT1,LON1,LAT2,LON2",
                   help="read only this part of the DEM, two opposite corners in degrees")
    p.add_argument("--margin", type=float, default=None, metavar="M",
                   help=f"without a window, read the DEM this far around the route (default {DEFAULT_READ_MARGIN_M:g} m)")
    p.add_argument("--origin", default=None, metavar="LAT,LON[,ALT]",
                   help="place a preset map on Earth: its (0,0) and datum altitude (default 25.0,102.7,1900)")


def _aircraft(p, simulate: bool = True) -> None:
    p.add_argument("--aircraft", default=None, metavar="NAME",
                   help="a simulated aircraft whose limits to plan with (and --simulate flies): "
                        + ", ".join(aircraft_names()) + "; the flags below override its values")
    for flag, metavar, what in (("--airspeed", "M/S", "cruise airspeed (default 15 m/s"),
                                ("--max-bank", "DEG", "largest bank angle (default 35 deg"),
                                ("--max-climb", "DEG", "largest climb angle (default 15 deg"),
                                ("--max-dive", "DEG", "largest dive angle (default 15 deg"),
                                ("--swath", "M", "spray swath width (default 20 m")):
        p.add_argument(flag, type=float, default=None, metavar=metavar, help=what + ", or the --aircraft's)")
    p.add_argument("--min-clearance", type=float, default=None, metavar="M", help="safety height above ground (default 5 m)")
    p.add_argument("--spray-band", default=None, metavar="MIN,MAX", help="spraying height band above ground (default 8,30 m)")
    p.add_argument("--max-agl", type=float, default=None, metavar="M",
                   help="ceiling above ground the path may rise to where the terrain demands (default 120 m)")
    p.add_argument("--tracking-allowance", type=float, default=None, metavar="M",
                   help="height the autopilot may lose against the path, kept on top of the margin "
                        "(default the --aircraft's, measured in JSBSim, else 0)")
    if simulate:
        p.add_argument("--simulate", action="store_true",
                       help="fly the result in JSBSim with --aircraft's model (extra sim): flown.csv, simulation.json, "
                            "flight.png; exit 3 when not flown within tolerance")


def _safety(p) -> None:
    p.add_argument("--dem-accuracy", type=float, default=None, metavar="M",
                   help="vertical error of the DEM at 90%% (default: what the file says, else by cell size)")
    p.add_argument("--canopy", type=float, default=0.0, metavar="M",
                   help="height of the crop or trees on the ground, added to the clearance (default 0)")
    p.add_argument("--obstacles", default=None, metavar="FILE",
                   help="GeoJSON or KML (longitude/latitude): polygons are no-fly zones, LineStrings with height_m "
                        "wires, Points with height_m and radius_m masts")
    p.add_argument("--obstacle-margin", type=float, default=None, metavar="M",
                   help="distance kept outside no-fly zones and above wires and masts (default: --min-clearance)")


def _wind(p, limit: bool) -> None:
    p.add_argument("--wind", default=None, metavar="SPEED,FROM_DEG",
                   help="wind speed (m/s) and the direction it blows from (degrees clockwise from north)")
    p.add_argument("--droplet-vmd", default=DEFAULT_CLASS, metavar="MICRONS|CLASS",
                   help="droplet volume median diameter in um, or a spray class: " + ", ".join(SPRAY_CLASSES)
                        + f" (default {DEFAULT_CLASS})")
    if limit:
        p.add_argument("--max-wind", type=float, default=DEFAULT_MAX_WIND, metavar="M/S",
                       help=f"refuse to plan spraying above this wind (default {DEFAULT_MAX_WIND:g} m/s)")


def _exports(p, out: str) -> None:
    p.add_argument("--export", default="all", metavar="FORMATS",
                   help="mission files: comma list of plan,waypoints,geojson,kml, or all (default) or none")
    p.add_argument("--waypoint-tolerance", type=float, default=1.0, metavar="M",
                   help="waypoints thinned from the path stay within this distance of it (default 1 m)")
    p.add_argument("--out", default=out, metavar="DIR", help=f"output directory (default {out})")
    for flag, choices, what in (("--autopilot", AUTOPILOTS, "the firmware the mission files are for"),
                                ("--launch", LAUNCHES, "take off from home (ground) or begin airborne (air)"),
                                ("--finish", FINISHES, "land straight ahead of the end, return to launch, or none"),
                                ("--altitude-frame", ALTITUDE_FRAMES, "altitudes written above sea level (those "
                                 "checked), above home, or above terrain (the autopilot's terrain data decides)")):
        p.add_argument(flag, default=choices[0], choices=choices, help=f"{what} (default {choices[0]})")
    _pump(p, px4=True)
    p.add_argument("--acceptance-radius", type=float, default=2.0, metavar="M",
                   help="each waypoint's acceptance radius: ArduPlane then switches legs at its finish line (default 2 m)")


def _pump(p, px4: bool) -> None:
    p.add_argument("--pump-servo", type=int, default=None, metavar="N",
                   help="ArduPilot: the pump on servo output N, switched by DO_SET_SERVO (default 9)")
    p.add_argument("--pump-relay", type=int, default=None, metavar="N", help="ArduPilot: the pump on relay N instead")
    if px4:
        p.add_argument("--pump-actuator", type=int, default=None, metavar="N",
                       help="PX4: the pump on actuator set N (1-4), switched by DO_SET_ACTUATOR (default 1)")
    p.add_argument("--pump-pwm", default="1900,1100", metavar="ON,OFF", help="the pump servo's PWM on and off (us)")


def _report(p, figures: str, json_of: str = "the summary") -> None:
    p.add_argument("--no-figure", action="store_true", help=f"skip {figures}")
    p.add_argument("--json", action="store_true", help=f"print {json_of} as JSON instead of text")


def _outputs(p, out: str, figures: str, unflyable: str) -> None:
    _exports(p, out)
    _report(p, figures)
    p.add_argument("--allow-infeasible", action="store_true", help=f"exit 0 even when {unflyable} (default: exit 3)")


def _search(p, transits: bool) -> None:
    what = "optimiser of the transits" if transits else "optimiser"
    p.add_argument("--algorithm", default=DEFAULT_ALGORITHM, metavar="NAME",
                   help=f"{what}; one of: " + ", ".join(algorithm_names()) + f" (default {DEFAULT_ALGORITHM})")
    p.add_argument("--seed", type=int, default=0, help=f"random seed{' of the transit planner' * transits} (default 0)")


def _plan(sub) -> None:
    p = sub.add_parser("plan", help="plan one flight and write path.csv, summary.json, figures and mission files")
    _terrain(p)
    p.add_argument("--start", type=triple, default=None, metavar="X,Y,Z",
                   help="start in local metres, z above the datum (preset maps: default 0,0,10)")
    p.add_argument("--end", type=triple, default=None, metavar="X,Y,Z", help="end in local metres (preset maps: default 200,200,30)")
    p.add_argument("--start-geo", default=None, metavar="LAT,LON,AGL", help="start in degrees, height above ground in m")
    p.add_argument("--end-geo", default=None, metavar="LAT,LON,AGL", help="end in degrees, height above ground in m")
    _search(p, transits=False)
    p.add_argument("--pop", type=int, default=DEFAULT_POP, help=f"population size (default {DEFAULT_POP})")
    p.add_argument("--iters", type=int, default=DEFAULT_ITERS, help=f"iterations per attempt (default {DEFAULT_ITERS})")
    p.add_argument("--formulation", default="terrain-following", choices=FORMULATIONS,
                   help="terrain-following: a path derived to be flyable (default); paper: the paper's spline")
    p.add_argument("--helices", default="auto", choices=HELICES,
                   help="circle to climb or descend: only when no flyable path without circles is found (auto, "
                        "default), never, or always")
    p.add_argument("--restarts", type=int, default=DEFAULT_RESTARTS,
                   help=f"further attempts while no flyable path is found (default {DEFAULT_RESTARTS})")
    p.add_argument("--patience", type=int, default=DEFAULT_PATIENCE,
                   help=f"stop once flyable and not improving for this many iterations, 0 never (default {DEFAULT_PATIENCE})")
    p.add_argument("--give-up", type=int, default=DEFAULT_GIVE_UP, metavar="N",
                   help=f"restart an attempt that has found nothing flyable by iteration N, 0 never (default {DEFAULT_GIVE_UP})")
    p.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                   help="wall-clock limit on the search, restarts included (default none)")
    p.add_argument("--polish", type=int, default=DEFAULT_POLISH, metavar="N",
                   help=f"evaluations of a final compass-search polish of the best path, 0 none (default {DEFAULT_POLISH})")
    weights = ",".join(f"{w:g}" for w in DEFAULT_WEIGHTS)
    p.add_argument("--weights", default=weights, metavar="W1,W2,W3,W4", help=f"weights of F1..F4 (default {weights})")
    p.add_argument("--band-weight", type=float, default=0.0, metavar="W",
                   help="added cost per second flown outside the spraying band (default 0: Eq. 6 alone)")
    _aircraft(p)
    _safety(p)
    _wind(p, limit=True)
    p.add_argument("--cell", type=float, default=1.0, metavar="M",
                   help="cell of the coverage and deposition grids of summary.json and coverage.png (default 1 m)")
    p.add_argument("--no-kinematic-penalty", action="store_true",
                   help="do not penalise turn radius and climb/dive limits (Fig. 3 'without')")
    _outputs(p, "agrifly-out", "plan.png, coverage.png and mission.html", "the best path found is infeasible")


def _cover(sub) -> None:
    c = sub.add_parser("cover", help="spray a whole field lane by lane: lanes, turns, transit, evaluation, files")
    c.add_argument("--field", required=True, metavar="FIELD",
                   help="the field: a GeoJSON or KML file (longitude/latitude; polygons, holes) or X1,Y1;X2,Y2;... in m")
    _terrain(c)
    c.add_argument("--home", type=triple, default=None, metavar="X,Y,Z",
                   help="take-off and refill point in local metres, z above the datum (preset maps: default 0,0,10)")
    c.add_argument("--home-geo", default=None, metavar="LAT,LON,AGL", help="home in degrees, height above ground in m")
    c.add_argument("--end", type=triple, default=None, metavar="X,Y,Z", help="where the mission ends (default home)")
    c.add_argument("--end-geo", default=None, metavar="LAT,LON,AGL", help="end point in degrees, height above ground")
    c.add_argument("--spray-agl", type=float, default=DEFAULT_SPRAY_AGL_M, metavar="M",
                   help=f"height above ground flown on the lanes (default {DEFAULT_SPRAY_AGL_M:g} m)")
    c.add_argument("--lane-spacing", default="auto", metavar="auto|M",
                   help="lane spacing: auto (the effective swath at --cv-limit, default) or metres")
    c.add_argument("--cv-limit", type=float, default=DEFAULT_CV_LIMIT, metavar="CV",
                   help=f"CV of overlapped passes that defines the effective swath (default {DEFAULT_CV_LIMIT:g})")
    c.add_argument("--angle", default="auto", metavar="auto|DEG",
                   help="lane direction: auto (chosen for the terrain, default) or degrees clockwise from north")
    c.add_argument("--turn-radius-factor", type=float, default=DEFAULT_TURN_RADIUS_FACTOR, metavar="F",
                   help=f"headland turns on circles of F x R_min, F >= 1 (default {DEFAULT_TURN_RADIUS_FACTOR:g})")
    c.add_argument("--tank", default=None, metavar="LITRES|none",
                   help="tank volume: sorties return home to refill; none: one sortie (default the --aircraft's, else none)")
    c.add_argument("--endurance", type=float, default=None, metavar="MINUTES",
                   help="flight time on a full battery or tank of fuel (default the --aircraft's, else not checked)")
    c.add_argument("--reserve", type=float, default=DEFAULT_RESERVE, metavar="SHARE",
                   help=f"share of the endurance no sortie may use (default {DEFAULT_RESERVE:g})")
    c.add_argument("--flow", type=float, default=None, metavar="L/MIN", help="boom flow (default 18 L/min)")
    c.add_argument("--rate", type=float, default=None, metavar="L/HA", help="application rate: sets the flow instead")
    c.add_argument("--max-flow", type=float, default=None, metavar="L/MIN", help="the pump's largest flow (default: not checked)")
    c.add_argument("--profile", default="gaussian", choices=["gaussian", "trapezoid"],
                   help="cross-track deposit profile, FWHM = --swath (default gaussian)")
    _search(c, transits=True)
    _aircraft(c)
    _safety(c)
    _wind(c, limit=True)
    c.add_argument("--cell", type=float, default=1.0, metavar="M", help="cell of the evaluation grid (default 1 m)")
    c.add_argument("--min-coverage", type=float, default=DEFAULT_MIN_COVERAGE, metavar="SHARE",
                   help=f"share of the field the deposit must cover for the job to be done (default {DEFAULT_MIN_COVERAGE:g})")
    c.add_argument("--allow-incomplete", action="store_true",
                   help="exit 0 even when the deposit covers less than --min-coverage (default: exit 3)")
    _outputs(c, "agrifly-cover", "cover.png and mission.html", "the mission is not flyable")


def _simulate(sub) -> None:
    m = sub.add_parser("simulate", help="fly mission files (.plan, .waypoints) or a path CSV in JSBSim and judge the flight")
    m.add_argument("files", nargs="+", metavar="FILE",
                   help="mission files, one per sortie, flown as ArduPlane's AUTO mode; or one CSV naming x, y, z "
                        "(m), flown as a path (a sortie column splits it into flights)")
    _terrain(m)
    m.add_argument("--aircraft", default="aerosonde", metavar="NAME",
                   help="the model to fly: " + ", ".join(aircraft_names()) + " (default aerosonde)")
    m.add_argument("--airspeed", type=float, default=None, metavar="M/S",
                   help="a path CSV's airspeed (default the aircraft's); a mission's is its own")
    _wind(m, limit=False)
    m.add_argument("--min-clearance", type=float, default=None, metavar="M",
                   help="the aircraft's clearance, the first part of the margin (default the aircraft's)")
    _safety(m)
    m.add_argument("--params", default=None, metavar="FILE",
                   help="ArduPlane parameters of the mission (default mission.param beside the first file, if any)")
    _pump(m, px4=False)
    m.add_argument("--field", default=None, metavar="FIELD",
                   help="score the flown spray over this field (GeoJSON, KML or X1,Y1;X2,Y2;...), beside the planned")
    m.add_argument("--xtrack-limit", type=float, default=10.0, metavar="M",
                   help="largest 95th-percentile cross-track error within tolerance (default 10 m)")
    m.add_argument("--l1-period", type=float, default=None, metavar="S",
                   help="L1 guidance period (default: a mission's NAVL1_PERIOD, else 17 s, ArduPilot's)")
    m.add_argument("--l1-damping", type=float, default=None, metavar="ZETA",
                   help="L1 guidance damping (default: a mission's NAVL1_DAMPING, else 0.75, ArduPilot's)")
    m.add_argument("--out", default="agrifly-sim", metavar="DIR", help="output directory (default agrifly-sim)")
    _report(m, "flight.png", "simulation.json")


def _others(sub) -> None:
    b = sub.add_parser("bench", help="run optimisers on the paper's test functions F1-F9 (Table 2/3)")
    b.add_argument("--function", default="all", metavar="F1..F9|all", help="function(s), comma list or all")
    b.add_argument("--algorithm", default="all", metavar="NAME|all", help="algorithm(s), comma list or all")
    b.add_argument("--runs", type=int, default=30, help="runs per function and algorithm (default 30)")
    b.add_argument("--pop", type=int, default=30, help="population size (default 30)")
    b.add_argument("--iters", type=int, default=500, help="iterations (default 500)")
    b.add_argument("--seed", type=int, default=0, help="base seed; run k uses a seed derived from it (default 0)")
    b.add_argument("--json", action="store_true", help="print records {function, algorithm, seed, best, curve}")
    e = sub.add_parser("evaluate", help="irrigation metrics of an existing path file (CSV with x,y,z)")
    e.add_argument("path_csv", metavar="PATH_CSV", help="CSV file with a header naming x, y and z (m)")
    _terrain(e)
    e.add_argument("--swath", type=float, default=None, metavar="M", help="swath width in m (default: the aircraft's, 20)")
    e.add_argument("--cell", type=float, default=1.0, metavar="M", help="grid cell size in m (default 1)")
    e.add_argument("--counting", default="passes", choices=["passes", "samples"], help="counting mode (default passes)")
    e.add_argument("--c-ideal", type=float, default=1.0, metavar="N", help="ideal spray count of Eq. 8 (default 1)")
    e.add_argument("--swath-model", default="fixed", choices=["fixed", "cone"],
                   help="fixed swath, or one growing with height above ground (default fixed)")
    e.add_argument("--profile", default="gaussian", choices=["gaussian", "trapezoid"],
                   help="cross-track deposit profile (default gaussian)")
    e.add_argument("--polygon", default=None, metavar="X1,Y1;X2,Y2;...",
                   help="target crop area as polygon vertices in m (default: the whole map)")
    _wind(e, limit=False)
    e.add_argument("--json", action="store_true", help="print the irrigation object as JSON")
    x = sub.add_parser("export", help="convert a path CSV (x,y,z) into mission and geometry files")
    x.add_argument("path_csv", metavar="PATH_CSV", help="CSV file with a header naming x, y and z (m)")
    _terrain(x)
    _exports(x, "agrifly-export")
    _aircraft(x, simulate=False)
    _safety(x)
    r = sub.add_parser("reproduce", help="re-run the paper's tables and figures, with statistics, into DIR")
    r.add_argument("--out", default="agrifly-reproduce", metavar="DIR", help="output directory (default agrifly-reproduce)")
    r.add_argument("--runs", type=int, default=None, help="runs per configuration (default 30; 3 with --quick)")
    r.add_argument("--only", default=None, metavar="NAMES",
                   help="comma list of table3,table5,table7,table8,weights,constraints,terrain,evaluations,flyable (default all)")
    r.add_argument("--jobs", type=int, default=None, help="local worker processes (default: the machine's cores)")
    r.add_argument("--executor", default="local", choices=["local", "dask"], help="local process pool or Dask")
    r.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a running Dask scheduler (default: a local cluster)")
    r.add_argument("--quick", action="store_true", help="few runs and a small budget (for tests)")
    _simulate(sub)
    v = sub.add_parser("view", help="regenerate a run's mission.html and open it in the browser")
    v.add_argument("run_dir", metavar="RUN_DIR", help="an output directory of agrifly plan or cover")
    v.add_argument("--no-open", action="store_true", help="print the file's path instead of opening it")
    sub.add_parser("algorithms", help="list the registered optimisers")
    sub.add_parser("maps", help="list the preset maps")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every ``agrifly`` command."""
    parser = Parser(prog="agrifly", description="3D flight planning for fixed-wing irrigation UAVs.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    _plan(sub)
    _cover(sub)
    _others(sub)
    return parser
