"""How far past the land point does each preset touch down? The landing's float, measured in JSBSim.

    python benchmarks/landing_float.py [--slopes 0,1,2,3,5] [--heights 30,60] [--tailwinds 0,2,4,6] [--write FILE]

A landing's check (:func:`agrifly.flightplan.ends.build_landing`) holds the ground beyond the land
point to a strip the aircraft may float over after the flare before it touches down
(:func:`~agrifly.flightplan.ends.float_strip_m`).  The flare begins at ``LAND_FLARE_ALT`` above the
ground under the aircraft and sinks at ``TECS_LAND_SINK``; where the ground falls away beyond the
land point the aircraft follows it down more slowly than it falls, and floats farther.  This flies,
for each preset, a straight mission over flat ground whose landing glide (at the preset's dive limit
less half a degree, from the path's end ``--heights`` above the ground) meets the ground at the land
point, the ground beyond falling at each of ``--slopes`` percent, from its mission items
(:func:`agrifly.simulation.mission.simulate_mission`, ArduPlane's navigator) and reports the
touchdown's distance past the land point, the time from the flare to it, and whether it lies inside
the strip the check allows.  With ``--tailwinds``, the same landings over flat ground in a wind along
the landing's heading (m/s, from behind; negative: a headwind).

Nothing here is a test: it measures the shipped models and navigator.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import emit  # noqa: E402

PRESETS = ("aerosonde", "j3cub")


def fly(preset_name: str, slope_pct: float, height_m: float, step_m: float = 0.0, tailwind_mps: float = 0.0,
        written_params: bool = False) -> dict:
    """One landing of ``preset_name`` whose ground steps down ``step_m`` at the land point and falls at
    ``slope_pct`` percent beyond it, the wind blowing ``tailwind_mps`` along its heading (east) and planned
    for (the glide drawn over the ground as that wind lets the aircraft fly it); with
    ``written_params`` flown with the parameters agrifly writes into ``mission.param`` for it (the
    airspeed range, TECS limits), else with the simulation's defaults (the measurements before 2026-12-24,
    night)."""
    from agrifly.flight.presets import get_aircraft
    from agrifly.flightplan import build_flight_plan
    from agrifly.flightplan.ends import float_strip_m, landing_slope_rad
    from agrifly.simulation.ardupilot import PlaneParameters
    from agrifly.simulation.mission import simulate_mission
    from agrifly.spec import FlightPlanSettings, MissionSpec
    from agrifly.spray.drift import Weather, Wind
    from agrifly.terrain.base import GridTerrain
    from agrifly.terrain.geo import GeoReference
    from agrifly.terrain.site import Site

    preset = get_aircraft(preset_name)
    ac = preset.aircraft
    gamma = landing_slope_rad(ac, "ardupilot", tailwind_mps)  # over the ground, as planned
    x_end = 2000.0
    x_land = x_end + height_m / math.tan(gamma)
    x = np.arange(0.0, x_land + 3000.0, 2.0)
    z = np.where(x > x_land, -step_m - slope_pct / 100.0 * (x - x_land), 0.0)
    terrain = GridTerrain(np.tile(z, (101, 1)), origin=(0.0, -100.0), cell=2.0, name="slope")
    site = Site(terrain, GeoReference(46.5, 7.5, 600.0), "slope")
    n = 101
    path = np.column_stack([np.linspace(500.0, x_end, n), np.zeros(n), np.full(n, height_m)])
    wind = Wind(abs(tailwind_mps), 270.0 if tailwind_mps > 0 else 90.0) if tailwind_mps else None  # from behind: west
    spec = MissionSpec(site, start=tuple(path[0]), end=tuple(path[-1]), aircraft=ac, weather=Weather(wind=wind),
                       flight_plan=FlightPlanSettings(launch="air"))
    plan = build_flight_plan(spec, path, np.zeros(n, bool))
    (sortie,) = plan.sorties
    began = time.perf_counter()
    params = PlaneParameters.from_file_values(plan.parameters) if written_params else None
    sim = simulate_mission(sortie.items, sortie.home, site, params=params, aircraft=preset, margin_m=0.0, wind=wind,
                           planned_wind=wind,
                           pump=("servo", 9, 1900, 1100), swath_m=ac.swath_m)
    td = sim.metrics.get("touchdown") or {}
    events = {e["what"]: e["time_s"] for e in sim.metrics["events"]}
    flare_t = events.get("flare")
    land_t = events.get("touchdown", float(sim.columns["time_s"][-1]))
    strip = float_strip_m(ac.airspeed_mps, tailwind_mps)
    beyond = td.get("beyond_land_point_m")
    return {"preset": preset_name, "slope_pct": slope_pct, "height_m": height_m, "step_m": step_m,
            "tailwind_mps": tailwind_mps,
            "glide_deg": math.degrees(gamma), "beyond_m": beyond,
            "float_s": None if flare_t is None else land_t - flare_t,
            "sink_mps": td.get("sink_mps"), "strip_m": strip,
            "inside": beyond is not None and -0.5 * strip <= beyond <= strip,
            "wall_s": time.perf_counter() - began}


def _row(name: str, r: dict, step: bool = False, wind: bool = False) -> str:
    fmt = lambda v, f="{:.1f}": "-" if v is None else f.format(v)  # noqa: E731
    return (f"| {name} | {r['height_m']:g} | {r['glide_deg']:.1f} | {r['slope_pct']:g} | "
            + (f"{r['step_m']:g} | " if step else "") + (f"{r['tailwind_mps']:g} | " if wind else "") + f"{fmt(r['beyond_m'])} | {fmt(r['float_s'])} | "
            f"{fmt(r['sink_mps'], '{:.2f}')} | {r['strip_m']:.0f} | {'yes' if r['inside'] else 'no'} | {r['wall_s']:.1f} |")


def _within(r: dict) -> bool:
    """Touched down no farther past the land point than 90 % of the strip the check allows."""
    return r["beyond_m"] is not None and r["beyond_m"] <= 0.9 * r["strip_m"]


def _sweep(lines: list, names, heights, values, one, row_kw: dict) -> dict:
    """Fly ``one(name, height, value)`` for every preset, height and value, a table row each (appended to
    ``lines`` and printed); per preset the largest value up to which every landing, at every height,
    touched down within 90 % of its strip (:func:`_within`), or None."""
    out = {}
    for name in names:
        within = {}
        for h in heights:
            for v in values:
                r = one(name, h, v)
                within[v] = within.get(v, True) and _within(r)
                lines.append(_row(name, r, **row_kw))
                print(lines[-1], flush=True)
        ok = [v for v in sorted(values) if all(within[t] for t in sorted(values) if t <= v)]
        out[name] = ok[-1] if ok else None
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slopes", default="0,1,2,3,5", help="ground falling beyond the land point, percent")
    ap.add_argument("--heights", default="30,60", help="the path's end above the ground (m)")
    ap.add_argument("--aircraft", default=",".join(PRESETS))
    ap.add_argument("--steps", default="", help="also: the ground stepping down this far (m) at the land point, "
                                                "then falling at the preset's strip_fall_pct")
    ap.add_argument("--tailwinds", default="", help="also: over flat ground, a wind along the landing's heading (m/s "
                                                    "from behind, negative a headwind), comma list")
    ap.add_argument("--default-params", action="store_true",
                    help="fly with the simulation's default ArduPlane parameters, not those agrifly writes into "
                         "mission.param (the measurements before 2026-12-24, night)")
    ap.add_argument("--write", default=None)
    a = ap.parse_args(argv)
    written = not a.default_params
    slopes = [float(v) for v in a.slopes.split(",")]
    heights = [float(v) for v in a.heights.split(",")]
    steps = [float(v) for v in a.steps.split(",") if v.strip()]
    tailwinds = [float(v) for v in a.tailwinds.split(",") if v.strip()]
    import jsbsim

    from agrifly.flight.presets import get_aircraft
    from agrifly.flightplan.ends import STRIP_DIP_M

    command = " ".join(["python benchmarks/landing_float.py", *(sys.argv[1:] if argv is None else argv)])
    head = ("| aircraft | end height m | glide over the ground deg | ground beyond falls % | {}touchdown past land point m | "
            "flare to touchdown s | sink at touchdown m/s | strip checked m | inside | wall s |")
    lines = [f"# The landing's float, measured (`{command}`, {time.strftime('%Y-%m-%d')}, JSBSim {jsbsim.__version__})",
             "", "Read with `docs/from-plan-to-aircraft.md` (the landing strip over falling ground).", "",
             head.format(""), "|---|---|---|---|---|---|---|---|---|---|"]
    names = a.aircraft.split(",")
    steepest = _sweep(lines, names, heights, slopes, lambda n, h, s: fly(n, s, h, written_params=written), {})
    lines += [""] + [f"* {name}: the steepest fall measured over which every landing touched down within 90 % of the "
                     f"strip: {'none' if v is None else f'{v:g} %'} (the preset carries "
                     f"{get_aircraft(name).aircraft.strip_fall_pct} %)" for name, v in steepest.items()]
    if steps:
        lines += ["", "Stepping down at the land point, then falling at the preset's `strip_fall_pct`:", "",
                  head.format("step down m | "), "|---|---|---|---|---|---|---|---|---|---|---|"]
        deepest = _sweep(lines, names, heights, steps, lambda n, h, st: fly(
            n, get_aircraft(n).aircraft.strip_fall_pct, h, st, written_params=written), {"step": True})
        lines += [""] + [f"* {name}: the deepest step measured over which every landing touched down within 90 % of "
                         f"the strip: {'none' if v is None else f'{v:g} m'} (the check allows {STRIP_DIP_M:g} m)"
                         for name, v in deepest.items()]
    if tailwinds:
        lines += ["", "Over flat ground, in a wind along the landing's heading (positive from behind):", "",
                  head.format("tailwind m/s | "), "|---|---|---|---|---|---|---|---|---|---|---|"]
        strongest = _sweep(lines, names, heights, tailwinds, lambda n, h, w: fly(
            n, 0.0, h, tailwind_mps=w, written_params=written), {"wind": True})
        lines += [""] + [f"* {name}: the strongest tailwind measured in which every landing touched down within 90 % "
                         f"of the strip: {'none' if v is None else f'{v:g} m/s'}" for name, v in strongest.items()]
    emit(lines, a.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
