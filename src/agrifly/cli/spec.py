"""Arguments -> :class:`~agrifly.spec.MissionSpec`: the terrain opened, geographic input placed on
it, only the part the mission needs read; then the aircraft, safety, weather, search, evaluation
and, for ``cover``, the field."""

from __future__ import annotations

import os
import warnings

from ..errors import AgriflyInputError, auto_or_number, comma_numbers
from ..flight.aircraft import FixedWing
from ..flight.presets import get_aircraft
from ..flight.safety import Safety
from ..flightplan.ends import Reads, read_for_mission
from ..io.geofiles import mission_safety, read_field
from ..io.missionfiles import parse_formats
from ..io.rundir import require_georeference
from ..simulation.files import FlightSpec, files_around, with_runs
from ..spec import DEFAULT_RESERVE, CoverSettings, FlightPlanSettings, MissionSpec, SearchSettings
from ..spray.drift import Spectrum, Weather, Wind, droplet_vmd
from ..spray.evaluate import IrrigationSettings
from ..terrain.geo import lat_lon_text
from ..terrain.site import GeoPoint, SiteSource, open_source, samples_inside


def source(args) -> SiteSource:
    """The terrain chosen by --map / --dem (with --dem-cell, --dem-origin, --origin), not read yet."""
    dem_only = ("window", "window_geo", "margin", "dem_origin", "dem_cell")
    if not args.dem and any(getattr(args, k) is not None for k in dem_only):
        raise AgriflyInputError("--window, --window-geo, --margin, --dem-origin and --dem-cell apply to --dem only")
    return open_source(args.map, args.dem, dem_cell=args.dem_cell,
                       dem_origin=comma_numbers(args.dem_origin, 2, "--dem-origin") if args.dem_origin else None,
                       origin=lat_lon_text(args.origin, "--origin", with_height=False) if args.origin else None)


def _read(args, src: SiteSource, start, end, ac: FixedWing | None = None, **more):
    """:func:`~agrifly.flightplan.ends.read_for_mission` with --window, --window-geo, --margin and --wind."""
    return read_for_mission(src, *(None if p is None else p[1] for p in (start, end)), ac,
                            flight_plan(args) if ac is not None else None,
                            labels=tuple(p[0] if p else "" for p in (start, end)), margin_m=args.margin,
                            window=comma_numbers(args.window, 4, "--window") if args.window else None,
                            window_geo=comma_numbers(args.window_geo, 4, "--window-geo") if args.window_geo else None,
                            wind_mps=getattr(_wind(getattr(args, "wind", None)), "speed_mps", 0.0), **more)


def _given(args, label: str, default=None, dem: str = ""):
    """``(flag, (x, y, z) or GeoPoint)`` of an end point as given, else ``default`` (refused when ``dem`` is
    set: the end a DEM mission must be given)."""
    local, text = getattr(args, label), getattr(args, f"{label}_geo")
    if local is not None and text is not None:
        raise AgriflyInputError(f"give --{label} or --{label}-geo, not both")
    if text is not None:
        return f"--{label}-geo", GeoPoint(*lat_lon_text(text, f"--{label}-geo", with_height=True))
    if local is None and default is None and dem:
        raise AgriflyInputError(f"with --dem, give --{label} X,Y,Z or --{label}-geo LAT,LON,AGL")
    return (f"--{label}", local) if local is not None else default


def aircraft(args) -> FixedWing:
    """The aircraft as given: --aircraft's limits (or agrifly's defaults), then any flag given."""
    base = get_aircraft(args.aircraft).aircraft if args.aircraft else FixedWing()
    given = {"airspeed_mps": args.airspeed, "max_bank_deg": args.max_bank, "max_climb_deg": args.max_climb,
             "max_dive_deg": args.max_dive, "min_clearance_m": args.min_clearance, "swath_m": args.swath,
             "max_agl_m": args.max_agl, "tracking_m": args.tracking_allowance, "cross_track_m": args.cross_track_allowance}
    if args.spray_band is not None:
        given["spray_agl_min_m"], given["spray_agl_max_m"] = comma_numbers(args.spray_band, 2, "--spray-band")
    if getattr(args, "simulate", False) and not args.aircraft:
        raise AgriflyInputError("--simulate needs --aircraft NAME, the model to fly")
    return base.overridden(**given)


def _pump(args) -> dict:
    """The pump's output (--pump-servo, --pump-relay, --pump-actuator) and its PWM on and off."""
    on, off = comma_numbers(args.pump_pwm, 2, "--pump-pwm")
    return {"pump_servo": args.pump_servo, "pump_relay": args.pump_relay,
            "pump_actuator": getattr(args, "pump_actuator", None), "pump_pwm": (on, off)}


def flight_plan(args) -> FlightPlanSettings:
    """--autopilot, --launch, --finish, --altitude-frame, the pump, the waypoints."""
    return FlightPlanSettings(autopilot=args.autopilot, launch=args.launch, finish=args.finish,
                              altitude_frame=args.altitude_frame, waypoint_tolerance_m=args.waypoint_tolerance,
                              acceptance_m=args.acceptance_radius, **_pump(args))


def safety(args, reads, ac: FixedWing, band_warning: bool = True) -> Safety:
    """The margin: clearance, --dem-accuracy, --canopy, --obstacles (:func:`~agrifly.io.geofiles.mission_safety`)."""
    return mission_safety(reads, ac, obstacles=args.obstacles, dem_accuracy_m=args.dem_accuracy, canopy_m=args.canopy,
                          obstacle_margin_m=args.obstacle_margin, band_warning=band_warning, what="--obstacles")


def _wind(text):
    return Wind.parse(text, "--wind SPEED,FROM_DEG (m/s, degrees from north)")


def weather(args, limit: bool) -> Weather:
    """--wind, --droplet-vmd and (for plan and cover) --max-wind."""
    vmd, _ = droplet_vmd(args.droplet_vmd)
    return Weather(_wind(args.wind), Spectrum(vmd_um=vmd), args.max_wind if limit else None)


def _common(args, reads: Reads, ac: FixedWing, with_weather: bool = True) -> dict:
    """What plan and cover take alike besides the reads: aircraft, safety over them, flight plan, weather."""
    formats = parse_formats(args.export)
    require_georeference(reads.search.geo, formats, hint="use --export none")
    if getattr(args, "simulate", False) and not {"plan", "waypoints"} & set(formats):
        raise AgriflyInputError("--simulate flies the mission files: include plan or waypoints in --export")
    if getattr(args, "simulate", False) and args.autopilot == "px4":
        raise AgriflyInputError("--simulate flies ArduPlane's mission logic; PX4 missions are not simulated")
    safe = safety(args, reads, ac)
    if args.cross_track_allowance is not None and safe.hazards.high_ground is None:  # nothing given is ignored
        warnings.warn("--cross-track-allowance keeps a coarse DEM's cell maxima round the track: this terrain has none")
    return {"aircraft": ac, "safety": safe, "flight_plan": flight_plan(args),
            "weather": weather(args, limit=True) if with_weather else Weather()}


def plan_spec(args) -> MissionSpec:
    """The spec of ``agrifly plan``."""
    src = source(args)
    search = SearchSettings(algorithm=args.algorithm, pop=args.pop, iters=args.iters, seed=args.seed,
                            formulation=args.formulation, restarts=args.restarts, patience=args.patience or None,
                            give_up=args.give_up or None, time_limit_s=args.time_limit, polish=args.polish,
                            weights=args.weights, band_weight=args.band_weight,
                            kinematic_penalty=not args.no_kinematic_penalty, helices=args.helices)
    ac, ends = aircraft(args), [_given(args, label, dem=args.dem) for label in ("start", "end")]
    reads, start, end = _read(args, src, *ends, ac, wider=True)
    return MissionSpec.over_reads(reads, start=start, end=end, search=search,
                                  evaluation=IrrigationSettings(cell_m=args.cell), **_common(args, reads, ac))


def cover_spec(args) -> MissionSpec:
    """The spec of ``agrifly cover``: the field read once, in the georeference of the terrain it lies on."""
    src, ac = source(args), aircraft(args)
    field = read_field(args.field, src.geo, what="--field")
    home = _given(args, "home", dem=args.dem)
    reads, home, end = _read(args, src, home, _given(args, "end", home), ac,  # no wider read: the transits keep to it
                             more_around=[("--field", tuple(xy)) for ring in field.rings() for xy in ring])
    if args.flow is not None and args.rate is not None:
        raise AgriflyInputError("give --flow or --rate, not both")
    preset = get_aircraft(args.aircraft) if args.aircraft else None
    endurance = 60.0 * args.endurance if args.endurance is not None else preset and preset.endurance_s
    cover = CoverSettings(field=field, spray_agl_m=args.spray_agl,
                          lane_spacing_m=auto_or_number(args.lane_spacing, "--lane-spacing"),
                          angle_deg=auto_or_number(args.angle, "--angle"), cv_limit=args.cv_limit,
                          min_coverage=args.min_coverage, turn_radius_factor=args.turn_radius_factor,
                          tank_l=preset.tank_l if args.tank is None and preset else
                          auto_or_number(args.tank or "none", "--tank", "none"),
                          endurance_s=endurance, reserve=DEFAULT_RESERVE if args.reserve is None else args.reserve,
                          rate_lpha=args.rate, max_flow_lpm=args.max_flow)
    if args.reserve is not None and endurance is None:  # after the settings refused a wrong value
        warnings.warn("--reserve has no endurance to apply to (give --endurance): sorties are not checked for time")
    flow = {} if args.flow is None else {"flow_lpm": args.flow}
    return MissionSpec.over_reads(reads, start=home, end=end, search=SearchSettings(algorithm=args.algorithm,
                                  seed=args.seed), evaluation=IrrigationSettings(cell_m=args.cell, profile=args.profile,
                                  **flow), cover=cover, **_common(args, reads, ac))


def path_site(args, path, ac: FixedWing | None = None):
    """The site of a path file's commands (evaluate, export): the terrain around its samples (for
    export, with the aircraft ``ac``, farther where its take-off or landing line needs it)."""
    src = source(args)
    return _read(args, src, ("the path's start", path[0]), ("the path's end", path[-1]), ac,
                 around=samples_inside(src, path, os.fspath(args.path_csv)))[0].check


def flight_spec(args) -> FlightSpec:
    """The flight of ``agrifly simulate``: the terrain under its files, the aircraft flown, its margin
    (clearance, DEM accuracy, canopy, obstacles) and ceiling, the wind, the pump's output, the field."""
    src = source(args)
    site_ = _read(args, src, None, None, around=files_around(src, with_runs(args.files)))[0].search
    preset = get_aircraft(args.aircraft)
    ac = preset.aircraft.overridden(min_clearance_m=args.min_clearance, max_agl_m=args.max_agl)
    field = read_field(args.field, site_.geo, what="--field") if args.field else None
    return FlightSpec(site_, preset, ac, safety(args, site_, ac, band_warning=False), weather(args, limit=False),
                      FlightPlanSettings(**_pump(args)), IrrigationSettings(), field, args.params, args.airspeed,
                      args.l1_period, args.l1_damping, args.xtrack_limit)


def export_spec(args, path) -> MissionSpec:
    """The mission of ``agrifly export``: the path file's own start and end on its site."""
    ac = aircraft(args)
    reads = Reads.one(path_site(args, path, ac))
    return MissionSpec.over_reads(reads, start=tuple(path[0]), end=tuple(path[-1]), **_common(args, reads, ac, False))
