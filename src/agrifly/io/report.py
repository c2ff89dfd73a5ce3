"""Reports for people: a plan, a cover mission, an evaluation and a flight as the lines the command
line prints (``summary.json`` holds the same figures for programs)."""

from __future__ import annotations

from ..flight.aircraft import FixedWing, degrees_text, over_ground_text
from ..flight.margin import Margin
from ..flight.presets import aircraft_names
from ..optimizers import algorithm_names, get_algorithm
from ..planning.plan import STRAIGHT_LINE
from ..terrain.presets import MAP_BOUNDS, PRESETS


def drift_line(drift: dict | None) -> str:
    if not drift:
        return ""
    w = drift["wind"]
    mean = "none lands" if drift["mean_drift_m"] is None else f"mean {drift['mean_drift_m']:.1f} m"
    p90 = "" if drift["p90_drift_m"] is None else f", 90th percentile {drift['p90_drift_m']:.1f} m"
    return (f"drift in {w['speed_mps']:g} m/s wind from {w['from_deg']:g} deg (VMD {drift['spectrum']['vmd_um']:g} um): "
            f"{mean}{p90}; {100 * drift['outside_target_share']:.1f}% of the liquid outside the target "
            f"({drift['carried_off_l']:.2f} L carried off, {drift['off_grid_l']:.2f} L beyond the grid)")




def generic_aircraft_line(ac: FixedWing) -> str:
    """Said under a plan or cover made without ``--aircraft`` (docs/simulate.md, "An aircraft at the paper's
    limits"): the limits ``ac`` planned with, the paper's (agrifly's defaults) or those given."""
    paper = FixedWing()
    given = (ac.airspeed_mps, ac.max_climb_deg, ac.max_dive_deg, ac.max_bank_deg)
    whose = ("agrifly's generic limits, the paper's" if given == (paper.airspeed_mps, paper.max_climb_deg,
             paper.max_dive_deg, paper.max_bank_deg) else "agrifly's generic aircraft at the limits given")
    return (f"aircraft: {whose} ({ac.airspeed_mps:g} m/s, {ac.max_climb_deg:g}/{ac.max_dive_deg:g} deg climb/dive, "
            f"{ac.max_bank_deg:g} deg bank); no modelled aircraft flies the paper's limits, and this plan is not checked "
            "against a flight model: --aircraft " + "|".join(aircraft_names()) + " plans for one JSBSim flies")


def _over_ground(summary: dict) -> str:
    """Where the climb and dive limits are over the ground for a wind, the words that say so."""
    return over_ground_text((summary.get("aircraft") or {}).get("tailwind_mps") or 0.0)


def limits_line(f, over_ground: str = "") -> str:
    """A path's clearance, tightest turn and steepest climb and dive against its limits (a
    :class:`~agrifly.flight.feasibility.FeasibilityReport`); ``over_ground`` follows the limits."""
    radius = "straight" if f.min_turn_radius_m is None else f"{f.min_turn_radius_m:.1f} m"
    return (f"min clearance {f.min_clearance_m:.1f} m (limit {f.min_clearance_limit_m:g}), "
            f"tightest turn {radius} (R_min {f.r_min_m:.1f} m), "
            f"max climb {f.max_climb_deg:.1f} deg / dive {f.max_dive_deg:.1f} deg "
            f"(limits {degrees_text(f.max_climb_limit_deg)}/{degrees_text(f.max_dive_limit_deg)}{over_ground})")


def export_text(source: str, f, plan, written: dict, geo=None) -> str:
    """``agrifly export``'s report: its check of the path it was given (``f``, as ``plan`` checks the paths it
    plans), the mission files' line, the files written."""
    verdict = "FLYABLE" if f.feasible else "NOT FLYABLE: " + "; ".join(f.problems(geo))
    return f"the path in {source}: {limits_line(f)}: {verdict}\n{flight_plan_line(plan)}\n{written_line(written)}"


def plan_text(result, written) -> str:
    s = result.summary()
    f = result.feasibility
    t = s["terms"]
    attempts = "" if s["attempts"] == 1 else f", {s['attempts']} attempts"
    early = (f", stopped at iteration {s['iterations_run']} " + ("once flyable" if f.feasible else "with nothing flyable")
             if s["stopped_early"] else "")  # a search gives up (--give-up) or runs out of time unflyable too
    lines = [
        f"{s['algorithm']} on {s['map']} ({s['formulation']} formulation, seed {s['seed']}, pop {s['pop']}, "
        f"iters {s['iters']}{attempts}{early}): {s['evaluations']} evaluations in {s['wall_time_s']:.2f} s",
        f"objective F = {s['objective']:.3f}   (F1 length {t['F1']:.2f} m, F2 altitude {t['F2']:.2f} m, "
        f"F3 turning {t['F3']:.3f}, F4 pitch {t['F4']:.3f} rad)",
        f"path length {s['length_m']:.1f} m, flight time {f.flight_time_s:.1f} s",
        limits_line(f, _over_ground(s)),
        f"outside the spraying band {f.spray_band_m[0]:g}-{f.spray_band_m[1]:g} m AGL: "
        f"{f.distance_outside_spray_band_m:.1f} m ({100 * f.fraction_outside_spray_band:.0f}% of the path)",
        "FEASIBLE" if f.feasible else "INFEASIBLE: " + result.why_not_flyable(),
        "wrote " + ", ".join(str(p) for p in written.values()),
    ]
    drift = drift_line(s["irrigation"].get("drift"))
    if drift:
        lines.insert(-2, drift)
    helices = helix_line(s.get("helices"))
    if helices:
        lines.insert(-2, helices)
    route = route_line(s.get("route"))
    if route:
        lines.insert(-2, route)
    margin = margin_line(s.get("safety"))
    if margin:
        lines.insert(-2, margin)
    if s.get("way_home"):
        lines.insert(-2, way_home_line(s["way_home"]))
    if s.get("end_headings"):
        lines.insert(-2, end_headings_line(s["end_headings"]))
    if s.get("wider_read", {}).get("flyable"):
        w = s["wider_read"]
        lines.insert(-2, f"terrain read: no path over the default read was flyable, so the DEM was read "
                         f"{w['factor']:g} times as far round the ends and searched again")
    return "\n".join(lines)


def way_home_line(w: dict) -> str:
    """What :func:`~agrifly.flightplan.replan.plan_with_way_home` did, in one line."""
    first = f"no return to launch passed from the {w['arrived_deg']:.0f} deg the first plan arrived on"
    if w["found"]:
        return (f"way home: {first}; planned again to arrive on {w['end_heading_deg']:.0f} deg, from which one "
                f"leaves the end")
    if not w["with_way_home_deg"]:
        return f"way home: {first}, and none leaves the end on any of the {w['headings_tried']} other headings searched"
    tried = ("no route of the search arrives on any of them" if not w["planned_again"] else
             f"no route arriving on the {w['planned_again']} tried gave a flyable plan whose return passes")
    return (f"way home: {first}; one leaves the end on {len(w['with_way_home_deg'])} of the {w['headings_tried']} "
            f"other headings searched, but {tried}")


def end_headings_line(e: dict) -> str:
    """What :func:`~agrifly.flightplan.replan.plan_mission` did about a take-off or landing, in one line."""
    first = f"the {' and the '.join(e['failed'])} failed on the heading the first plan flew"
    if e["found"] and e["replanned"] == "both":
        return (f"take-off and landing: {first}; planned again to leave on {e['take_off_flown_deg']:.0f} deg and "
                f"arrive on {e['landing_flown_deg']:.0f} deg, where the files pass")
    if e["found"]:
        verb = "arrive" if e["replanned"] == "landing" else "leave"
        return f"take-off and landing: {first}; planned again to {verb} on {e['heading_deg']:.0f} deg, where the files pass"
    passing = {w: len(e.get(f"{w.replace('-', '_')}_headings_deg", [])) for w in e["failed"]}
    found = "; ".join(f"the {w} passes on {k} of {e.get('headings', 72)} headings" for w, k in passing.items())
    tried = ("no route of the search leaves or arrives on the ones tried" if e["headings_tried"] and
             not e["planned_again"] else f"of the plans made again on them ({e['planned_again']}), none has mission "
             "files that pass")
    none = [w for w, k in passing.items() if not k]
    if none:
        tried = f"no plan made again can pass its {' or '.join(none)}, so none was made"
    return f"take-off and landing: {first}; {found}" + (f"; {tried}" if e["headings_tried"] or none else "")


def cover_end_headings_line(e: dict) -> str:
    """What :func:`~agrifly.flightplan.replan.cover_mission` did about a take-off or landing, in one line."""
    failed = " and the ".join(e["failed"])
    first = f"the {failed} failed on the heading the first transits flew"
    if e["found"]:
        flown = " and ".join(f"{'leaving home' if w == 'take-off' else 'landing'} on "
                             f"{e[w.replace('-', '_') + '_heading_deg']:.0f} deg" for w in e["failed"])
        split = ("" if e.get("sorties", 1) == e.get("first_sorties", 1) else
                 f" ({e['sorties']} sorties instead of {e['first_sorties']}: the transits are longer)")
        return (f"take-off and landing: {first}; flown again {flown}, where {'they pass' if len(e['failed']) > 1 else 'it passes'}"
                + split)
    found = "; ".join(f"the {w} passes on {len(e[w.replace('-', '_') + '_headings_deg'])} of {e['headings']} headings"
                      for w in e["failed"])
    if not e["tried"]:
        return f"take-off and landing: {first}; {found}, so no cover was flown again"
    flyable = sum(t["flyable"] for t in e["tried"])
    return (f"take-off and landing: {first}; {found}; of the {len(e['tried'])} covers flown again on them "
            f"({flyable} flyable), none has files whose {' and '.join(e['failed'])} pass")


def route_line(route: dict | None) -> str:
    """``flown along a searched route: 7.02 km, 1314 deg of turns (+0.15 turns net) ...`` ("" without one)."""
    if route is None:
        return ""
    if not route["found"]:
        return f"a route was searched, none found: {route['why']}"
    arriving = ("" if route.get("end_heading_deg") is None else  # why: the way home's or take-off and landing's line
                f", arriving on {route['end_heading_deg']:.0f} deg as asked") + (
        "" if route.get("start_heading_deg") is None else f", leaving on {route['start_heading_deg']:.0f} deg as asked")
    return (f"flown along a searched route: {route['length_m'] / 1000:.2f} km, "
            f"{route['turning_deg']:.0f} deg of turns ({route['net_turns']:+.2f} turns net) on a "
            f"{route['curve_radius_m']:.0f} m radius, found in {route['seconds']:.2f} s{arriving}")


def helix_line(helices: list | None) -> str:
    """``circles to climb or descend: 2 turns left at node 3 (49 m radius), 412 -> 598 m; ...`` ("" without helices)."""
    if helices is None:
        return ""
    if not helices:
        return "circles to climb or descend: offered (no flyable path without them was found), none used"
    parts = [f"{h['turns']} turn{'s' * (h['turns'] > 1)} {h['direction']} at {h['station']} "
             f"({h['radius_m']:.0f} m radius), {h['from_z']:.0f} -> {h['to_z']:.0f} m" for h in helices]
    return "circles to climb or descend: " + "; ".join(parts)


def margin_line(safety: dict | None) -> str:
    """``safety margin 21 m = 5 m clearance + 16 m DEM accuracy (...) + 0 m canopy`` and the obstacles."""
    if not safety or not safety.get("margin"):
        return ""
    m = safety["margin"]
    margin = Margin(m["min_clearance_m"], m["dem_accuracy_m"], m["dem_accuracy_source"], m["canopy_m"],
                    m.get("tracking_m", 0.0))  # what the plan keeps, the autopilot's allowance included
    text = f"safety margin {margin.total_m:g} m = {margin.describe()}"
    o = safety.get("obstacles") or {}
    counts = [f"{len(o.get(k, []))} {k}" for k in ("zones", "wires", "masts") if o.get(k)]
    if counts:
        text += f"; obstacles: {', '.join(counts)} (margin {o['margin_m']:g} m)"
    if o.get("cell_maxima"):
        text += "; coarse DEM cells: clearance kept over each cell's highest node"
    return text




def _spray_line(spray: dict | None) -> str:
    if not spray or not spray.get("flown"):
        return ""
    p, f = spray["planned"], spray["flown"]
    where = "the field" if spray["grid"]["target"] == "field" else "the planned corridor"
    if spray["coverage_ratio"] is None:
        return f"\nflown spray over {where}: coverage {f['coverage_rate']:.3f}; the mission plans no spray"
    cv = lambda d: "-" if d["cv"] is None else f"{d['cv']:.3f}"  # noqa: E731
    basis = f", against {spray['planned_from']}" if spray.get("planned_from") else ""  # what 'planned' is
    return (f"\nflown spray over {where}{basis}: coverage {f['coverage_rate']:.3f} (planned {p['coverage_rate']:.3f}, "
            f"{spray['coverage_ratio']:.3f} of it), CV {cv(f)} (planned {cv(p)}), outside "
            f"{f['sprayed_outside_m2']:.0f} m2 (planned {p['sprayed_outside_m2']:.0f} m2)")


def flight_line(flight: dict) -> str:
    xt = flight["cross_track_m"]
    agl = "" if flight.get("min_agl_m") is None else f", lowest {flight['min_agl_m']:.1f} m above ground"
    if flight.get("min_clearance_en_route_m") is not None:
        agl = f", lowest {flight['min_clearance_en_route_m']:.1f} m above ground or obstacle between take-off and landing"
    settings = flight["settings"]
    verdict = "FLOWN WITHIN TOLERANCE" if flight["flown_ok"] else "NOT FLOWN WITHIN TOLERANCE: " + flight["reason"]
    flown = ("the mission file" + ("s" if len(flight.get("files", [])) > 1 else "") + ", ArduPlane's navigator"
             if flight.get("files") else "the path")
    p95 = "-" if xt["p95"] is None else f"{xt['mean']:.1f} / 95th percentile {xt['p95']:.1f} / max {xt['max']:.1f}"
    outcome = f"; {flight['outcome']}" if flight.get("outcome") else ""
    bank = "" if flight.get("max_bank_deg") is None else f", bank up to {flight['max_bank_deg']:.0f} deg"  # none flown
    return (f"flown in JSBSim ({flight['aircraft']}, {flown}, L1 period {settings['l1_period_s']:g} s, damping "
            f"{settings['l1_damping']:g}): {flight['flight_time_s']:.0f} s, cross-track mean {p95} m{agl} "
            f"(margin {flight.get('margin_m', 0):g} m){bank}{outcome}; " + verdict + _spray_line(flight.get("spray")))




def transits_line(transits: list, algorithm: str) -> str:
    """How a cover mission's transits were made: straight lines, or searched by the optimiser."""
    made = [t[k]["algorithm"] for t in transits for k in ("to_field", "from_field")]
    links = sum(len(t["around_zones"]) for t in transits)
    straight = made.count(STRAIGHT_LINE)
    searched = len(made) - straight + links
    lines = f"{straight} straight line{'s' * (straight != 1)}"
    if not searched:
        return f"transits: {lines}, none searched (the optimiser, {algorithm}, was not needed)"
    return (f"transits: {lines}, {searched} searched by {algorithm}"
            + (f" ({links} round no-fly zones between lanes)" if links else ""))


def sortie_limits_line(sprayer: dict, sorties: dict, flown: list) -> str:
    """What bounds each sortie: the tank and the endurance, each stated or "not checked"."""
    rate = f"{sorties['rate_lpha']:g} L/ha asked: " if sorties.get("rate_lpha") is not None else ""
    tank = (f"tank {sorties['tank_l']:g} L (fullest sortie {max(x['liquid_l'] for x in flown):.2f} L)"
            if sorties["tank_l"] is not None else "tank not checked (no --tank; the aircraft states none)")
    if sorties["endurance_s"] is None:
        endurance = "endurance not checked (no --endurance; the aircraft states none)"
    else:
        ends = sorties.get("ends_s") or 0.0
        endurance = (f"endurance {sorties['endurance_s'] / 60:.1f} min less {100 * sorties['reserve']:g} % reserve: "
                     f"{sorties['usable_s'] / 60:.1f} min a sortie" + (f", {ends:.0f} s of it kept for the take-off and "
                     "landing" if ends else "") + f" (the longest sortie's path {max(x['flight_time_s'] for x in flown) / 60:.1f} "
                     "min)")
    return f"sorties: {rate}flow {sprayer['flow_lpm']:.2f} L/min; {tank}; {endurance}"


def cover_text(result, written) -> str:
    s = result.summary()
    ev, lanes, f = s["evaluation"], s["lanes"], result.feasibility
    dep = ev["deposition"]
    d = lanes["direction"]
    sorties = s["sorties"]
    lines = [
        f"field {s['field']['area_ha']:.2f} ha on {s['map']}: {lanes['count']} lanes {lanes['spacing_m']:.1f} m apart "
        f"(effective swath {lanes['effective_swath_m']:.1f} m), bearing {d['bearing_deg']:.0f} deg ({d['chosen_by']}), "
        f"turns of {lanes['turn_radius_m']:.1f} m radius; order: {d['order']['order']}, "
        f"{d['order']['turn_length_m']:.0f} m of turns (best racetrack {d['order']['racetrack_turn_length_m']:.0f} m)",
        f"direction: {d['why']}",
        *(f"lanes: {why}" for why in d["lane_count"]),
        f"coverage {ev['coverage_rate']:.4f}, overlap {ev['overlap_ratio']:.4f}, uniformity {ev['uniformity']:.3f}; "
        f"deposit mean {dep['mean_lpha']:.2f} L/ha (nominal {dep['nominal_lpha']:.2f}), CV {dep['cv']:.3f}, "
        f"CU {dep['cu']:.3f}",
        f"sprayed outside the field {ev['sprayed_outside_m2']:.0f} m^2 ({100 * ev['mass_outside_share']:.1f}% of the "
        f"deposit on the grid); unsprayable lane {ev['unsprayed_lane_m']:.0f} m",
        f"flight {ev['flight_length_m']:.0f} m, {ev['flight_time_s']:.0f} s ({sorties['count']} sortie(s), ferrying "
        f"{sorties['ferry_time_s']:.0f} s); spraying {ev['spray_time_s']:.0f} s, {ev['liquid_l']:.1f} L; "
        f"{ev['work_rate_ha_per_h']:.1f} ha/h"
        + ("; " + ", ".join(f"sortie {x['sortie']}: {x['flight_time_s']:.0f} s, {x['liquid_l']:.1f} L, "
                            f"{x['treated_ha']:.2f} ha" for x in ev["sorties"]) if len(ev["sorties"]) > 1 else ""),
        sortie_limits_line(s["sprayer"], sorties, ev["sorties"]),
        transits_line(s["transit"], s["algorithm"]),
        *([cover_end_headings_line(s["end_headings"])] if s.get("end_headings") else []),
        limits_line(f, _over_ground(s)),
        ("FEASIBLE" if f.feasible else "INFEASIBLE: " + result.why_not_flyable()) + "; "
        + (f"COMPLETE: the deposit covers {100 * ev['coverage_rate']:.1f} % of the field (at least "
           f"{100 * s['job']['min_coverage']:g} % asked for)" if result.complete else "INCOMPLETE: " + result.why_incomplete()),
    ]
    margin = margin_line(s.get("safety"))
    if margin:
        lines.append(margin)
    if ev.get("drift"):
        lines.append(drift_line(ev["drift"]))
        comp = d.get("wind", {})
        still = comp.get("still_air_plan_in_this_wind", {})
        moved = (f"lanes moved {comp['shift_m']:.1f} m upwind ({100 * comp['compensation']:g} % of the "
                 f"{comp['drift_m']:.1f} m drift)" if comp.get("compensation") else
                 f"lanes not moved (moving them for the {comp.get('drift_m', 0):.1f} m drift scores worse)")
        lines.append(f"wind compensation: {moved}, bearing {comp.get('bearing_deg', 0):.0f} deg: lanes' deposit coverage "
                     f"{comp.get('coverage_rate', 0):.3f}, CV {comp.get('cv', 0):.3f}; the still-air plan in this "
                     f"wind: coverage {still.get('coverage_rate', 0):.3f}, CV {still.get('cv', 0):.3f}")
    for u in s["unsprayed"][:5]:
        ends = [f"({xy[0]:.0f}, {xy[1]:.0f}" + (f"; lat {ll[0]:.5f}, lon {ll[1]:.5f})" if ll else ")")
                for xy, ll in ((u["from_xy"], u.get("from_latlon")), (u["to_xy"], u.get("to_latlon")))]
        lines.append(f"not sprayed: {u['length_m']:.0f} m of lane from {ends[0]} to {ends[1]}: {u['why']}")
    if len(s["unsprayed"]) > 5:
        lines.append(f"... and {len(s['unsprayed']) - 5} more unsprayed runs (summary.json)")
    lines.append(f"done in {s['timings_s']['total']:.2f} s; wrote " + ", ".join(str(p) for p in written.values()))
    return "\n".join(lines)


def evaluate_text(name, samples: int, terrain_name: str, report: dict) -> str:
    """``agrifly evaluate``'s report of a path file."""
    dep = report["deposition"]
    lines = [f"{name}: {samples} samples on {terrain_name}; counting {report['counting']}, "
             f"swath {report['swath_m']:g} m ({report['swath_model']}), cell {report['cell_m']:g} m, "
             f"c_ideal {report['c_ideal']:g}, {report['target_cells']} target cells ({report['target']['area']})",
             f"coverage rate {report['coverage_rate']:.4f}  overlap ratio {report['overlap_ratio']:.4f}  "
             f"uniformity {report['uniformity']:.4f}",
             f"deposition ({dep['profile']}, {dep['flow_lpm']:g} L/min, nominal {dep['nominal_lpha']:.2f} L/ha): "
             f"mean {dep['mean_lpha']:.2f} L/ha, CV {dep['cv']:.3f}, CU {dep['cu']:.3f}, "
             f"under-dosed {100 * dep['underdosed_share']:.1f}% (< {dep['underdose_threshold_lpha']:.2f} L/ha)"]
    if report.get("drift"):
        lines.append(drift_line(report["drift"]))
    return "\n".join(lines)


def written_line(written: dict) -> str:
    return "wrote " + ", ".join(str(p) for p in written.values())


def reproduce_text(res: dict, out) -> str:
    """``agrifly reproduce``'s report: each experiment's runs, time and verdicts."""
    lines = []
    for s in res["sections"]:
        verdicts = [b for b in s.blocks if b[0] == "verdict"]
        lines.append(f"{s.name:<12} {s.runs_total:>5} runs ({s.runs_computed} computed) {s.seconds:6.1f} s"
                     + "".join(f"\n    {v[2].upper()}: {v[1]}" for v in verdicts))
    lines.append(f"{res['computed']} runs computed in {res['seconds']:.1f} s; wrote {out}/report.md and report.html")
    return "\n".join(lines)


def flight_plan_line(plan) -> str:
    """The mission files' line: what goes to the autopilot, and whether its checks passed."""
    s = plan.settings
    wp = sum(int((x.waypoint_samples >= 0).sum()) for x in plan.sorties)
    kind, number = s.pump
    head = (f"mission files for {s.autopilot} ({len(plan.sorties)} sortie(s), {wp} waypoints, launch {s.launch}, "
            f"finish {s.finish}, {s.altitude_frame} altitudes, pump on {kind} {number})")
    checks = [c.line for x in plan.sorties[:1] for c in x.checks]
    failsafe = [f"failsafe RTL: {x.failsafe}" for x in plan.sorties[:1] if x.failsafe]
    n = len(plan.sorties)  # the first sortie's figures, said to be its own (they had read as the mission's)
    first = f"every sortie's checks passed; sortie 1 of {n}: " if n > 1 else ""
    return head + ": " + (first + "; ".join(checks) if plan.ok else "FAILED: " + "; ".join(plan.problems())) + \
        "".join(f"; {f}" for f in failsafe) + ("; summary.json's flight_plan.sorties has each" if n > 1 else "")


def mission_faults(result, what: str, plan=None) -> list[str]:
    """Why a plan or cover is not to be flown as it is: not flyable (``what`` says which), its mission
    files (``plan``) failing their checks, and, where the terrain allows no take-off or landing, the
    flag that leaves it out."""
    failed = plan.failed_checks if plan else set()
    leave = [f for name, f in (("take-off", "--launch air"), ("landing", "--finish rtl")) if name in failed]
    return ([f"{what}: {result.why_not_flyable()}"] if not result.feasibility.feasible else []) + \
        (["the mission files fail their checks: " + "; ".join(plan.problems())] if plan and not plan.ok else []) + \
        ([f"where the terrain allows no take-off or landing there, {' or '.join(leave)} leaves it out"] if leave else [])


def export_faults(f, plan, geo) -> list[str]:
    """Why ``agrifly export``'s path (its check ``f``) or its mission files (``plan``) are not to be flown."""
    return ([f"the path is not flyable: {'; '.join(f.problems(geo))}"] if not f.feasible else []) + \
        ([f"the mission file fails its checks: {'; '.join(plan.problems())}"] if not plan.ok else [])


def algorithms_text() -> str:
    """``agrifly algorithms``: each registered optimiser and what it is, a line each."""
    return "\n".join(f"{name}\t{get_algorithm(name).description}" for name in algorithm_names())


def maps_text() -> str:
    """``agrifly maps``: each preset map, its size and what it is, a line each."""
    size = f"{MAP_BOUNDS.xmax - MAP_BOUNDS.xmin:g} x {MAP_BOUNDS.ymax - MAP_BOUNDS.ymin:g} m"
    return "\n".join(f"{name}\t{size}, {what}" for name, (what, _) in PRESETS.items())
