"""agrifly: 3D flight planning for fixed-wing irrigation UAVs over mountain terrain.

The public API::

    from agrifly import plan, get_map, FixedWing
    result = plan("map1", algorithm="mdbo", pop=50, iters=50, seed=0)
    result.path          # (100, 3) sampled path, metres
    result.feasibility   # clearance, turn radius, climb and dive vs the aircraft's limits

    from agrifly import MissionSpec, Site, SearchSettings
    spec = MissionSpec(site=Site.of("map2"), search=SearchSettings(seed=3))
    result = plan(spec)  # the same spec the command line builds from its flags

The package is arranged by stage (``docs/architecture.md``): :mod:`.terrain`,
:mod:`.flight`, :mod:`.spray`, :mod:`.optimizers`, :mod:`.spec`, :mod:`.planning`,
:mod:`.mission`, :mod:`.io`, :mod:`.simulation`, :mod:`.experiments`, :mod:`.cli`.
"""

import importlib

_EXPORTS = {  # name -> the module that defines it, imported on first use (PEP 562)
    "AgriflyInputError": ".errors",
    "OutsideTerrainError": ".errors",
    "FixedWing": ".flight.aircraft",
    "FeasibilityReport": ".flight.feasibility",
    "check_path": ".flight.feasibility",
    "Safety": ".flight.safety",
    "cover_mission": ".flightplan.replan",
    "plan_mission": ".flightplan.replan",
    "plan_with_way_home": ".flightplan.replan",
    "read_for_mission": ".flightplan.ends",
    "mission_safety": ".io.geofiles",
    "read_field": ".io.geofiles",
    "read_obstacles": ".io.geofiles",
    "CoverResult": ".mission",
    "cover": ".mission",
    "Result": ".optimizers",
    "Search": ".optimizers",
    "algorithm_names": ".optimizers",
    "get_algorithm": ".optimizers",
    "minimize": ".optimizers",
    "run_batch": ".optimizers",
    "PathEncoding": ".planning.encoding",
    "TerrainFollowingEncoding": ".planning.encoding",
    "make_problem": ".planning.plan",
    "plan": ".planning.plan",
    "plan_batch": ".planning.plan",
    "PathProblem": ".planning.problem",
    "PlanResult": ".planning.result",
    "DEFAULT_WEIGHTS": ".spec",
    "CoverSettings": ".spec",
    "FlightPlanSettings": ".spec",
    "MissionSpec": ".spec",
    "Penalty": ".spec",
    "SearchSettings": ".spec",
    "Weights": ".spec",
    "Spectrum": ".spray.drift",
    "Weather": ".spray.drift",
    "Wind": ".spray.drift",
    "IrrigationSettings": ".spray.evaluate",
    "Field": ".spray.target",
    "Bounds": ".terrain.base",
    "GaussianHills": ".terrain.base",
    "GridTerrain": ".terrain.base",
    "Terrain": ".terrain.base",
    "get_map": ".terrain.presets",
    "map_names": ".terrain.presets",
    "GeoPoint": ".terrain.site",
    "Site": ".terrain.site",
    "open_source": ".terrain.site",
}


def __getattr__(name):
    """The public names, each imported from its stage when first used: ``import agrifly`` then costs
    no numpy, numba or scipy until something is used (a command's start-up, issue 26)."""
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'agrifly' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + list(_EXPORTS))


__version__ = "0.1.0"

__all__ = [
    "AgriflyInputError", "Bounds", "CoverResult", "CoverSettings", "DEFAULT_WEIGHTS", "FeasibilityReport", "Field",
    "FixedWing", "FlightPlanSettings", "GaussianHills", "GeoPoint", "GridTerrain", "IrrigationSettings", "MissionSpec", "OutsideTerrainError",
    "PathEncoding", "PathProblem", "Penalty", "PlanResult", "Result", "Safety", "Search", "SearchSettings", "Site",
    "Spectrum", "Terrain", "TerrainFollowingEncoding", "Weather", "Weights", "Wind", "algorithm_names", "check_path", "cover", "cover_mission",
    "get_algorithm",
    "get_map", "make_problem", "map_names", "minimize", "mission_safety", "open_source", "plan", "plan_batch",
    "plan_mission", "plan_with_way_home", "read_field", "read_for_mission", "read_obstacles", "run_batch",
]
