"""A run's directory: every output file of a plan, a cover mission or a flight, written together.

All contents are produced in memory first and written by :func:`~agrifly.io.atomic.write_files`
(each file atomically; a new directory is removed again if a write fails).  :func:`view_run`
reads a run directory back and redraws its ``mission.html``.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import AgriflyInputError
from ..flight.geometry import sortie_cuts
from ..flight.aircraft import FixedWing
from ..flight.feasibility import check_sorties
from ..flightplan import build_flight_plan
from ..flightplan.params import rtl_loiter_radius
from ..flightplan.items import NAV_WAYPOINT
from ..flightplan.waypoints import thin
from ..spec import FlightPlanSettings
from ..spray.drift import Weather
from ..spray.evaluate import IrrigationSettings, evaluate_irrigation
from ..terrain.base import height_clamped
from ..terrain.dem import load_dem
from ..terrain.geo import geo_from_summary
from ..terrain.presets import get_map
from ..terrain.site import Site
from .atomic import out_directory, write_files
from .figures import flight_png, render_cover_pngs, render_plan_pngs
from .geofiles import GeoPath, cover_geojson, cover_kml, geojson, kml
from .jsonio import summary_json
from .missionfiles import (FILE_NAMES, mission_files, mission_points, read_mission, read_param_file, read_rally, rtl_of,
                           sortie_number)
from .pathcsv import check_placed, flown_csv, path_agl, path_csv, read_path_csv
from .viewer import cover_mission_html, cover_view, mission_figure, mission_html, plan_mission_html


def require_georeference(geo, exports, hint: str = "write no mission files") -> None:
    """Refuse mission exports of a terrain with no geographic reference (one line, ending in ``hint``)."""
    if list(exports) and geo is None:
        raise AgriflyInputError(f"mission exports need a georeferenced DEM; this one has no CRS ({hint})")


def _summary(result, flight_plan) -> dict:
    """``summary.json``: the result's summary and, when mission files are written, its flight plan."""
    summary = result.summary()
    if flight_plan is not None:
        summary["flight_plan"] = flight_plan.to_dict(result.geo)
    return summary


def _no_files_for(settings, exports) -> None:
    """Say so where flight-plan settings other than the defaults shape no file: no mission file is asked for."""
    if not {"plan", "waypoints"} & set(exports) and settings != FlightPlanSettings():
        warnings.warn("the flight-plan settings (autopilot, launch, finish, altitude frame, waypoints, pump) shape "
                      "the mission files, and none is written: they do nothing here")


def write_plan_outputs(result, out_dir: str | os.PathLike, *, figure: bool = True, exports=(), flight_plan=None,
                       figure_worker=None) -> dict[str, Path]:
    """Write a plan's ``path.csv``, ``summary.json``, mission files and (optionally) ``plan.png``,
    ``coverage.png`` and ``mission.html`` into ``out_dir``; the written paths by name.

    ``flight_plan`` (:func:`agrifly.flightplan.flight_plan_of`) is what the mission files hold;
    ``figure_worker`` (:class:`~agrifly.io.figures.FigureWorker`) draws the PNGs in its own process.
    """
    out_dir = out_directory(out_dir)
    exports = list(exports)
    require_georeference(result.geo, exports)
    _no_files_for(result.spec.flight_plan, exports)
    summary = _summary(result, flight_plan)
    contents: dict[str, bytes] = {
        "path.csv": path_csv(result.path, result.agl, result.geo).encode(),
        "summary.json": summary_json(summary).encode(),
    }
    if exports:
        contents.update(mission_files(flight_plan, result.geo, result.terrain, exports))
        gp = GeoPath.of(result.path, result.agl, result.geo)
        props = {k: summary[k] for k in ("map", "algorithm", "seed", "objective", "length_m")}
        props["feasible"] = summary["feasibility"]["feasible"]
        name = f"agrifly {summary['algorithm']} on {summary['map']}"
        if "geojson" in exports:
            contents[FILE_NAMES["geojson"]] = geojson(gp, props).encode()
        if "kml" in exports:
            contents[FILE_NAMES["kml"]] = kml(gp, name, json.dumps(props)).encode()
    if figure:
        kept = _waypoints_shown(flight_plan, result.path)
        if figure_worker is not None:
            figure_worker.submit(result)  # drawn there while mission.html is built here
        contents["mission.html"] = plan_mission_html(result, kept, summary, _mission_shown(flight_plan)).encode()
        contents.update(figure_worker.collect(result) if figure_worker is not None else render_plan_pngs(result))
    return write_files(out_dir, contents)


def _mission_shown(flight_plan) -> list | None:
    """What the mission files fly, for mission.html (:func:`~agrifly.io.missionlines.mission_file_lines`)."""
    if flight_plan is None:
        return None
    rtl, radius = rtl_of(flight_plan.parameters), abs(rtl_loiter_radius(flight_plan.parameters))
    return [(s.home, s.items, rtl, s.rally and (*s.rally, radius)) for s in flight_plan.sorties]



def _waypoints_shown(flight_plan, path) -> np.ndarray:
    """The path samples the mission's waypoints stand on (for mission.html), or every 1 m thinned sample."""
    if flight_plan is None:
        return thin(path, 1.0)
    offset, out = 0, []
    for s in flight_plan.sorties:
        out.append(s.waypoint_samples[s.waypoint_samples >= 0] + offset)
        offset += int(s.waypoint_samples.max()) + 1 if (s.waypoint_samples >= 0).any() else 0
    return np.concatenate(out) if out else thin(path, 1.0)


def cover_files(result, *, figure: bool = True, exports=(), flight_plan=None, figure_worker=None) -> dict[str, bytes]:
    """The contents of every output file of a cover mission, by file name; ``figure_worker``
    (:class:`~agrifly.io.figures.FigureWorker` of :func:`~agrifly.io.figures.render_cover_pngs`)
    draws ``cover.png`` in its own process."""
    geo = result.geo
    exports = list(exports)
    require_georeference(geo, exports)
    _no_files_for(result.spec.flight_plan, exports)
    if figure and figure_worker is not None:
        figure_worker.submit(result)  # first (its grids are computed): drawn there while the rest is made here
    summary = _summary(result, flight_plan)
    extra = {"phase": result.phase, "spray": result.spray.astype(int), "sortie": result.sortie}
    contents = {"path.csv": path_csv(result.path, result.agl, geo, extra).encode(),
                "summary.json": summary_json(summary).encode()}
    if exports:
        contents.update(mission_files(flight_plan, geo, result.terrain, exports))
        gp = GeoPath.of(result.path, result.agl, geo)
        props = {"map": summary["map"], "lanes": len(result.lanes), "feasible": result.feasibility.feasible,
                 "coverage_rate": result.evaluation["coverage_rate"]}
        if "geojson" in exports:
            contents[FILE_NAMES["geojson"]] = cover_geojson(result, geo, gp, props).encode()
        if "kml" in exports:
            contents[FILE_NAMES["kml"]] = cover_kml(result, geo, gp, f"agrifly cover on {summary['map']}").encode()
    if figure:
        contents["mission.html"] = cover_mission_html(result, _waypoints_shown(flight_plan, result.path),
                                                      summary, _mission_shown(flight_plan)).encode()
        contents.update(figure_worker.collect(result) if figure_worker is not None else render_cover_pngs(result))
    return contents


def write_cover_outputs(result, out_dir: str | os.PathLike, **kwargs) -> dict[str, Path]:
    """Write :func:`cover_files` into ``out_dir``; returns the written paths by name."""
    return write_files(out_directory(out_dir), cover_files(result, **kwargs))


def write_simulation_outputs(sims: list, summary: dict, out_dir, *, figure: bool = True) -> dict[str, Path]:
    """``flown.csv`` (with a ``sortie`` column when there are several), ``simulation.json`` (``summary``)
    and ``flight.png``; the written paths by name."""
    contents = {"flown.csv": flown_csv(sims).encode(), "simulation.json": summary_json(summary).encode()}
    if figure:
        contents["flight.png"] = flight_png(sims)
    return write_files(out_directory(out_dir), contents)


def write_export(path: np.ndarray, spec, formats, out_dir, *, source: str, columns: dict | None = None):
    """``agrifly export``: the mission and geometry files of a path file, written into ``out_dir``;
    ``(written paths, flight plan, the path's feasibility)``.  ``spec`` is the path's mission (site,
    aircraft, safety, flight plan settings), its start and end the path's own.  The path is checked as
    ``plan`` checks its own (:func:`~agrifly.flight.feasibility.check_sorties`, sortie by sortie, with the mission's margin
    and hazards): the flight plan's checks see only its take-off, landing, waypoints and return, and a
    path planned over other ground had been exported 72 m under a hill with every check passing.
    ``columns`` (:data:`~agrifly.io.pathcsv.PATH_COLUMNS` read from the path file): its sprayer and sorties
    are flown as the file says (a cover's pump switched where its lanes are, its sorties one mission
    each; by default the sprayer is on in the spraying band, one sortie), and a file whose ``lat, lon``
    put it elsewhere than the site's georeference is refused (:func:`~agrifly.io.pathcsv.check_placed`)."""
    if not list(formats):
        raise AgriflyInputError("nothing to export: no format asked for")
    site = spec.site
    if site.geo is None:
        raise AgriflyInputError("exports need a georeferenced terrain; this DEM has no CRS")
    _no_files_for(spec.flight_plan, formats)
    columns = columns or {}
    check_placed(path, columns, site.geo, source)
    agl = path_agl(path, site.terrain, repr(source))
    flight_plan = build_flight_plan(spec, path, _sprayer(columns), columns.get("sortie"))
    contents = mission_files(flight_plan, site.geo, site.terrain, formats)
    gp = GeoPath.of(path, agl, site.geo)
    props = {"source": source, "map": site.name, "waypoint_tolerance_m": spec.flight_plan.waypoint_tolerance_m}
    if "geojson" in formats:
        contents[FILE_NAMES["geojson"]] = geojson(gp, props).encode()
    if "kml" in formats:
        contents[FILE_NAMES["kml"]] = kml(gp, f"agrifly path on {site.name}", json.dumps(props)).encode()
    feasibility = check_sorties(path, columns.get("sortie"), site.terrain, spec.flight_aircraft, spec.safety.hazards)
    return write_files(out_directory(out_dir), contents), flight_plan, feasibility


def _sprayer(columns: dict):
    """A path file's sprayer by sample from its ``spray`` column (any value but 0 on); None without one."""
    return None if columns.get("spray") is None else columns["spray"] != 0


def evaluate_path_file(path: np.ndarray, columns: dict, site: Site, settings: IrrigationSettings, *, source: str,
                       airspeed_mps: float | None = None, polygon=None, weather: Weather | None = None) -> dict:
    """``agrifly evaluate``: the irrigation report (:func:`~agrifly.spray.evaluate.evaluate_irrigation`) of a
    path file's samples ``path`` (M, 3) over ``site``, flown at ``airspeed_mps`` (default the generic aircraft's),
    its sprayer as its ``spray`` column says (on throughout without one).  A file whose ``lat, lon`` put it
    elsewhere than the site's georeference is refused, as :func:`write_export` refuses it; over a target
    ``polygon`` the counts are the landed (drifted) deposit's."""
    check_placed(path, columns, site.geo, source)
    return evaluate_irrigation(path, site.terrain, FixedWing().overridden(airspeed_mps=airspeed_mps), settings, polygon,
                               weather=weather or Weather(), spray=_sprayer(columns), count_landed=polygon is not None)


def read_run(run_dir) -> tuple[dict, np.ndarray, dict, object, object]:
    """A run directory read back: ``(summary, path (M, 3), path.csv's other columns, terrain, geo)``.

    The terrain is the run's: the preset map it names, or the DEM file it was planned on
    (``summary["dem_file"]``, read over the part the run used).
    """
    run = Path(run_dir)
    if not (run / "summary.json").is_file() or not (run / "path.csv").is_file():
        raise AgriflyInputError(f"{str(run)!r} is not a run directory of agrifly plan or cover "
                                "(no summary.json and path.csv)")
    try:
        summary = json.loads((run / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        raise AgriflyInputError(f"cannot read {str(run / 'summary.json')!r}: {exc}") from None
    path, columns = read_path_csv(run / "path.csv", columns={"phase": str, "spray": int, "sortie": int})
    geo = geo_from_summary(summary.get("geo"))
    if summary.get("dem_file"):
        if not Path(summary["dem_file"]).exists():
            raise AgriflyInputError(f"the run's DEM {summary['dem_file']!r} is not there any more")
        grid = summary.get("dem_grid") or None  # a .npy's cell size and first node, as the run was given them
        terrain = load_dem(summary["dem_file"], window=_run_window(run, summary.get("terrain_bounds_m"), geo),
                           cell=grid and grid[:2], origin=grid and grid[2:]).terrain
    else:
        terrain = get_map(summary.get("map") or "map1")
    return summary, path, columns, terrain, geo


def _mission_files(run: Path) -> list[Path]:
    """A run's mission files, one per sortie in order: its ``.plan`` files, which name the firmware, else its
    ``.waypoints``, which do not."""
    return sorted(sorted(run.glob("mission*.plan")) or sorted(run.glob("mission*.waypoints")), key=sortie_number)


def _run_window(run: Path, window, geo):
    """The part of a run's DEM to read: the part its search read (``window``, its ``terrain_bounds_m``), and
    as far as its mission files' home, items and rally points reach (a take-off's launch point, a
    terrain-frame item or a rally point may lie beyond it, where the files' checks read further:
    :meth:`MissionSpec.for_files`)."""
    files = _mission_files(run)
    pts = np.array([xy for f in files for xy in mission_points(f, geo)]) if window and geo and files else None
    if pts is None or not len(pts):
        return window
    # the whole cells round it are read (terrain.dem: a window's nodes), for the bilinear ground at each point
    return (min(window[0], pts[:, 0].min()), min(window[1], pts[:, 1].min()),
            max(window[2], pts[:, 0].max()), max(window[3], pts[:, 1].max()))


def _mission_read(run: Path, terrain, geo) -> list | None:
    """What a run's mission files fly (``mission.plan``, which names the firmware, else ``mission.waypoints``,
    which does not; one per sortie),
    read back as a flight would read them, with ``mission.param``'s return; None without files."""
    files = _mission_files(run)
    if not files or geo is None:
        return None
    params = read_param_file(run / "mission.param") if (run / "mission.param").is_file() else {}
    rtl, radius, site = rtl_of(params), abs(rtl_loiter_radius(params)), Site(terrain, geo, str(run))
    out = []
    for f in files:
        _, home, items = read_mission(f, site)
        rally = read_rally(f, site)
        out.append((home, items, rtl, (*rally[0], radius) if rally else None))
    return out


#: How far (m) a waypoint read back from a mission file may lie from the path sample it was written on: its
#: rounding (1e-7 deg in a .waypoints, about 1 cm; an altitude to 1 mm) and no more.
ON_SAMPLE_M = 0.05


def _waypoints_read(mission: list | None, path: np.ndarray, sortie=None) -> np.ndarray | None:
    """The path samples the waypoints of a mission read back stand on, in order (those a flight plan keeps,
    :func:`_waypoints_shown`; take-off, landing and the ways home lie off the path and are not counted),
    each sortie's file over its own samples (``sortie``: path.csv's column; consecutive sorties meet at
    home); None without mission files."""
    if mission is None:
        return None
    bounds = [0, *sortie_cuts(sortie).tolist(), len(path)]
    out = []
    for (_, items, _, _), start, stop in zip(mission, bounds[:-1], bounds[1:]):
        for item in items:
            if item.command != NAV_WAYPOINT or item.xyz is None:
                continue
            d = np.linalg.norm(path[start:stop] - np.asarray(item.xyz), axis=1)
            k = int(np.argmin(d))
            if d[k] <= ON_SAMPLE_M and (not out or out[-1] != start + k):  # in order along the path (PX4's
                out.append(start + k)  # last waypoint repeated after the pump-off is the same one)
                start += k
    return np.array(out, dtype=int)


def view_run(run_dir) -> Path:
    """Regenerate ``RUN_DIR/mission.html`` from the run's ``path.csv``, ``summary.json`` and mission
    files (what they fly beside the path); its path."""
    summary, path, columns, terrain, geo = read_run(run_dir)
    mission = _mission_read(Path(run_dir), terrain, geo)
    agl = path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
    if summary.get("command") == "cover":
        if columns["phase"] is None or columns["spray"] is None:
            raise AgriflyInputError(f"{str(Path(run_dir) / 'path.csv')!r} has no phase and spray columns "
                                    "(not a cover run)")
        fig = cover_view(path, agl, terrain, summary, geo, columns["phase"], columns["spray"].astype(bool), mission,
                         _waypoints_read(mission, path, columns["sortie"]))
    else:
        irr = summary.get("irrigation", {})
        settings = IrrigationSettings(cell_m=irr.get("cell_m", 1.0), counting=irr.get("counting", "passes"))
        aircraft = FixedWing.from_dict(summary.get("aircraft", {}))
        _, (grid, counts, _, _) = evaluate_irrigation(path, terrain, aircraft, settings, return_grids=True,
                                                      with_deposition=False)
        shown = _waypoints_read(mission, path)
        fig = mission_figure(path, agl, terrain, summary, geo=geo, waypoints=thin(path, 1.0) if shown is None else shown,
                             coverage=(grid, counts), mission=mission)
    return write_files(Path(run_dir), {"mission.html": mission_html(fig).encode()})["mission.html"]
