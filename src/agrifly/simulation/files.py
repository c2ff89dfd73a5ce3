"""Mission files read as an autopilot reads them, and flown: one flight per file (per sortie).

:func:`read_flights` reads ``.plan``/``.waypoints`` files (:func:`agrifly.io.missionfiles.read_mission`)
and the ArduPlane parameters beside them (``mission.param``, or the file given);
:func:`fly_files` flies them in order with :func:`~agrifly.simulation.mission.simulate_mission`
(a tank mission's sorties: the aircraft lands, refills and takes off again between them).
Only ArduPlane missions are flown: agrifly's navigator is ArduPlane's; a PX4 mission is refused.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import AgriflyInputError
from ..flightplan import planned_spray
from ..io.missionfiles import mission_points, read_mission, read_param_file, read_rally, sortie_number
from ..io.pathcsv import read_path_csv
from ..spec import FlightPlanSettings
from ..spray.drift import Spectrum
from ..spray.evaluate import IrrigationSettings
from ..terrain.base import height_beyond, require_above_ground
from ..terrain.site import samples_inside
from .ardupilot import FlownMission, PlaneParameters, planned_track
from .autopilot import check_l1, check_xtrack_limit
from .flight import judged_ceiling_m, mission_summary, simulate_sorties
from .mission import simulate_mission
from .presets import gains as preset_gains
from .spray import flown_spray

#: The parameter file looked for beside a mission file when none is given.
PARAM_FILE = "mission.param"


def read_flights(files, site, params_file=None) -> list[FlownMission]:
    """The missions of ``files`` in order, each with the parameters of ``params_file`` (default
    ``mission.param`` beside the first file, if there is one; else ArduPlane's defaults)."""
    files = [os.fspath(f) for f in files]
    if not files:
        raise AgriflyInputError("give a mission file to fly")
    if params_file is None:
        beside = Path(files[0]).resolve().parent / PARAM_FILE
        params_file = str(beside) if beside.is_file() else None
    raw = read_param_file(params_file) if params_file is not None else {}
    params = PlaneParameters.from_file_values(raw)
    out = []
    for name in files:
        firmware, home, items = read_mission(name, site)
        if firmware == "px4":
            raise AgriflyInputError(f"mission file {name!r} is for PX4: agrifly's navigator flies ArduPlane's "
                                    "mission logic only (PX4's is not simulated)")
        out.append(FlownMission(firmware or "ardupilot", home, items, params, name, tuple(read_rally(name, site))))
    return out


def fly_files(missions: list[FlownMission], site, *, aircraft, margin_m: float, pump: tuple, swath_m: float,
              hazards=None, wind=None, gains=None, xtrack_limit_m: float | None = None, **kwargs) -> list:
    """Fly each mission (:func:`read_flights`) in JSBSim; one :class:`~agrifly.simulation.flight.Simulation`
    per mission.  Keyword arguments are :func:`~agrifly.simulation.mission.simulate_mission`'s."""
    extra = {} if xtrack_limit_m is None else {"xtrack_limit_m": xtrack_limit_m}
    return [simulate_mission(m.items, m.home, site, params=m.params, rally=m.rally, aircraft=aircraft, wind=wind,
                             margin_m=margin_m,
                             pump=pump, swath_m=swath_m, hazards=hazards, gains=gains, source=m.source, **extra, **kwargs)
            for m in missions]


@dataclass(frozen=True)
class FlightSpec:
    """A simulated flight, as asked for: built once, by ``agrifly simulate`` or ``--simulate``.

    Parameters
    ----------
    site : Site
        The terrain under the flight.
    preset : Preset
        The aircraft model flown (:mod:`agrifly.flight.presets`).
    aircraft : FixedWing
        Its limits as given (its clearance, the margin's first part; its swath, the pump
        switches' tolerance).
    safety : Safety
        DEM accuracy, canopy, obstacles: with the clearance, the margin the flight must keep.
    weather : Weather
        The wind flown in and the droplets of the flown spray's drift.
    pump : FlightPlanSettings
        The pump's output and PWM, which a mission's servo and relay items are read against.
    evaluation : IrrigationSettings
        How the flown spray is scored (cell, flow, profile).
    field : Field, optional
        The flown spray is scored over it (else over the planned track's corridor).
    params_file : str, optional
        The mission's ArduPlane parameters (default ``mission.param`` beside it).
    airspeed_mps : float, optional
        A path's airspeed (default the aircraft's); a mission's is its own.
    l1_period_s, l1_damping : float, optional
        Override the L1 guidance (a path's default 17 s and 0.75; a mission's its parameters').
    xtrack_limit_m : float
        The largest 95th-percentile cross-track error of a flight within tolerance.
    planned_wind : Wind, optional
        The wind the files were planned in (``--simulate``: the plan's), whose tailwind lengthened the
        landing strip their check held the ground to: a touchdown is judged by that strip.  None: still
        air, what ``agrifly simulate`` assumes of files whatever their wind (the files do not say).
    """

    site: object
    preset: object
    aircraft: object
    safety: object
    weather: object
    pump: object
    evaluation: object = None
    field: object = None
    params_file: str | None = None
    airspeed_mps: float | None = None
    l1_period_s: float | None = None
    l1_damping: float | None = None
    xtrack_limit_m: float = 10.0
    planned_wind: object = None

    def __post_init__(self):
        check_l1(self.l1_period_s, self.l1_damping)
        check_xtrack_limit(self.xtrack_limit_m)
        if self.airspeed_mps is not None and not (math.isfinite(self.airspeed_mps) and self.airspeed_mps > 0):
            raise AgriflyInputError(f"the airspeed must be a number > 0 m/s, got {self.airspeed_mps:g}")
        if self.field is not None:  # one off the terrain had failed later as "bounds must have xmax > xmin"
            from shapely.geometry import box  # lazy: shapely, as the field's geometry

            b = self.site.terrain.bounds
            if not self.field.geometry.intersects(box(b.xmin, b.ymin, b.xmax, b.ymax)):
                raise b.wholly_outside("the field", "terrain read")

    @property
    def margin(self):
        """The plan's margin; a flight must keep its ``floor_m`` (without the tracking allowance)."""
        return self.safety.margin(self.aircraft)

    @property
    def ceiling_m(self) -> float:
        """The height above the ground a flight may not rise over (:func:`~.flight.judged_ceiling_m`)."""
        return judged_ceiling_m(self.aircraft)

    def pump_output(self) -> tuple:
        """``(kind, number, pwm_on, pwm_off)`` of the pump."""
        kind, number = self.pump.pump
        return (kind, number, *self.pump.pump_pwm)

    def gains(self):
        g = preset_gains(self.preset)
        return replace(g, **{k: v for k, v in (("l1_period_s", self.l1_period_s), ("l1_damping", self.l1_damping))
                             if v is not None})


def fly_path_file(spec: FlightSpec, path, sortie=None) -> list:
    """A planned path flown sortie by sortie (:func:`~agrifly.simulation.flight.simulate_sorties`),
    judged against the spec's margin over the ground and its hazards (obstacles, coarse cells)."""
    site = spec.site
    return simulate_sorties(path, sortie, site.terrain, aircraft=spec.preset, wind=spec.weather.wind, geo=site.geo,
                            airspeed_mps=spec.airspeed_mps, min_clearance_m=spec.margin.floor_m,
                            hazards=spec.safety.hazards, gains=spec.gains(), ceiling_m=spec.ceiling_m,
                            xtrack_limit_m=spec.xtrack_limit_m, terrain_name=site.name)


def fly_mission_files(spec: FlightSpec, files) -> tuple[list, list[FlownMission]]:
    """Mission files read (:func:`read_flights`) and flown (:func:`fly_files`) as the spec says:
    ``(flights, missions)``."""
    if spec.airspeed_mps is not None:
        raise AgriflyInputError("--airspeed applies to a path CSV: a mission flies its DO_CHANGE_SPEED and "
                                "AIRSPEED_CRUISE")
    missions = read_flights(files, spec.site, spec.params_file)
    for m in missions:
        m.params = m.params.overridden(NAVL1_PERIOD=spec.l1_period_s, NAVL1_DAMPING=spec.l1_damping)
    sims = fly_files(missions, spec.site, aircraft=spec.preset, margin_m=spec.margin.floor_m,
                     tracking_m=spec.margin.tracking_m,
                     pump=spec.pump_output(), swath_m=spec.aircraft.swath_m, hazards=spec.safety.hazards,
                     wind=spec.weather.wind, xtrack_limit_m=spec.xtrack_limit_m, ceiling_m=spec.ceiling_m,
                     planned_wind=spec.planned_wind)
    return sims, missions


def planned_of(missions, pump: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The missions' legs as written and the pump's state on each, one track (sorties in order)."""
    parts = [planned_track(m.items, m.home, pump) for m in missions]
    xyz = np.concatenate([p for p, _ in parts])
    on = np.concatenate([s for _, s in parts])
    ends = np.cumsum([len(p) for p, _ in parts])[:-1] - 1
    on[ends] = False
    return xyz, on


def flight_spec_of(spec, preset, counted_width_m: float | None = None) -> FlightSpec:
    """The flight ``--simulate`` makes of a planned mission (a :class:`~agrifly.spec.MissionSpec`):
    its terrain, aircraft, safety, weather, pump and evaluation, and its field for a cover mission.

    ``counted_width_m``: the width each pass is counted to treat (a cover mission's lane spacing,
    its ``evaluation.counted_width_m``), so that the flown and planned spray are scored as the
    cover mission's own evaluation scores them; default the aircraft's swath."""
    spec, evaluation = spec.for_files(), spec.evaluation  # the files are flown over the terrain they were checked on
    if counted_width_m is not None:
        evaluation = replace(evaluation or IrrigationSettings(), swath_m=float(counted_width_m))
    return FlightSpec(spec.site, preset, spec.aircraft, spec.safety, spec.weather, spec.flight_plan,
                      evaluation, spec.cover.field if spec.cover is not None else None, planned_wind=spec.weather.wind)


def simulate_files(spec: FlightSpec, files, planned=None) -> tuple[list, dict]:
    """Fly ``files`` as ``spec`` says: ``(flights, simulation.json's summary)``.

    One ``.csv`` is a path, flown by the path guide; ``.plan``/``.waypoints`` files are missions
    (one per sortie), flown by ArduPlane's navigator, their spray scored beside ``planned``
    (``(path (M, 3), sprayer on (M,))``; default the missions' legs as written).  A directory
    stands for the mission files of the run written there (:func:`with_runs`).
    """
    files = with_runs(files)
    if len(files) == 1 and files[0].lower().endswith(".csv"):
        for name, value in (("--params", spec.params_file), ("--field", spec.field)):
            if value is not None:
                raise AgriflyInputError(f"{name} applies to mission files, not to a path CSV")
        if spec.pump != FlightPlanSettings() or spec.weather.spectrum != Spectrum():
            warnings.warn("a path CSV is flown without a pump or its spray scored: the pump settings and the droplet "
                          "spectrum do nothing here (they act on mission files)")
        path, columns = read_path_csv(files[0], columns={"sortie": int})  # each sortie of 2 samples or more
        # as export refuses it (Safety.check_endpoint): nothing can take off from under the ground
        require_above_ground("path's start", path[0], float(height_beyond(spec.site.terrain, *path[0, :2])[0][()]))
        sims = fly_path_file(spec, path, columns["sortie"])
        summary = mission_summary(sims)
    else:
        if any(f.lower().endswith(".csv") for f in files):
            raise AgriflyInputError("fly one path CSV, or mission files (.plan, .waypoints), not both")
        sims, missions = fly_mission_files(spec, files)
        summary = mission_summary(sims)
        pump = spec.pump_output()
        path, on = planned if planned is not None else planned_of(missions, pump)
        summary["spray"] = flown_spray(sims, spec.site.terrain, spec.aircraft, spec.evaluation or IrrigationSettings(),
                                       spec.weather, path, on, spec.field)
        # the planned spray beside it: the plan's own path (--simulate), or the files' track (their waypoints and
        # pump commands, the waypoints thinned): the two may differ a little (a CV of 3.149 against 3.127, a review)
        summary["spray"]["planned_from"] = "the plan's path" if planned is not None else "the mission files' track"
        summary["files"] = files
    margin = spec.margin
    summary["margin_m"] = margin.floor_m
    summary["margin"] = margin.describe() + (f"; the flight may use the {margin.tracking_m:g} m tracking allowance"
                                             if margin.tracking_m else "")
    return sims, summary


def simulate_result(result, preset, written: dict) -> tuple[list, dict]:
    """Fly the mission files written for ``result`` (``--simulate``): ``(flights, simulation.json's summary)``.

    Parameters
    ----------
    result : PlanResult or CoverResult
        The mission planned: its spec (terrain, aircraft, margin, weather, pump, field), its path and
        sprayer as the planned spray the flown one is scored beside; a cover mission's passes are counted
        as wide as its own evaluation counts them (its lane spacing, ``evaluation.counted_width_m``).
    preset : AircraftPreset
        The JSBSim model flown (:func:`agrifly.flight.presets.get_aircraft`).
    written : dict
        The run's files, name -> path (what the run's writer returns); its mission files are flown,
        one per sortie (:func:`mission_files_written`).
    """
    counted = (getattr(result, "evaluation", None) or {}).get("counted_width_m")
    return simulate_files(flight_spec_of(result.spec, preset, counted), mission_files_written(written),
                          planned=(result.path, planned_spray(result)))


def mission_files_written(written: dict, refusal: str = "--simulate flies the mission files: include plan or "
                                                            "waypoints in --export") -> list:
    """The mission files among a run's written files (name -> path), one per sortie in order: the
    ``.waypoints`` (ArduPilot's own format), else the ``.plan`` files; ``refusal`` where there are none."""
    for ext in (".waypoints", ".plan"):
        names = sorted((n for n in written if str(n).endswith(ext)), key=sortie_number)
        if names:
            return [written[n] for n in names]
    raise AgriflyInputError(refusal)


def with_runs(files) -> list[str]:
    """``files`` with each directory among them replaced by the mission files a run wrote there, one per
    sortie in the order flown (``mission-1``, ``mission-2``, ..., ``mission-10``: not a shell glob's order)."""
    out = []
    for f in map(os.fspath, files):
        if not os.path.isdir(f):
            out.append(f)
            continue
        names = {n: os.path.join(f, n) for n in os.listdir(f) if n.startswith("mission")}
        out += mission_files_written(names, f"{f!r} is a directory with no mission files (mission*.waypoints "
                                            "or mission*.plan) in it")
    seen = {}
    for f in out:  # one mission given twice had been flown as two sorties, their tracking errors merged
        key = os.path.splitext(os.path.realpath(f))[0] if f.lower().endswith((".plan", ".waypoints")) else os.path.realpath(f)
        if key in seen:
            same = "given twice" if os.path.realpath(f) == os.path.realpath(seen[key]) else \
                f"and {seen[key]!r} are one mission in two formats: give one"
            raise AgriflyInputError(f"{f!r} {same}")
        seen[key] = f
    return out


def files_around(src, files: list[str]) -> list:
    """``(file, (x, y))`` of every point ``files`` fly to (a path CSV's samples, a mission's positions), for the
    terrain read round them; ``src`` a :class:`~agrifly.terrain.site.SiteSource` (its georeference places them)."""
    if len(files) == 1 and files[0].lower().endswith(".csv"):
        return samples_inside(src, read_path_csv(files[0]), files[0])
    return [(f, xy) for f in files if not f.lower().endswith(".csv") for xy in mission_points(f, src.geo)]
