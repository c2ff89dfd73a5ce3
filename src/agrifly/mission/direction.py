"""Stage 1 of a cover mission: the lane direction, scored over the terrain (Fields2Cover's swath objective).

Every :data:`AUTO_STEP_DEG` degrees the lanes are laid out, ordered and turned as
:func:`agrifly.mission.cover.cover` does, and the flyable profile over them
(:func:`agrifly.flight.vertical.flyable_profile`, no transit) says how much lane would be
flown outside the spraying band.  The score adds to the flight time the lane time lost to
the climb/dive limits, the climb on lanes (a preference for level lanes) and the spray
misplaced (footprint outside the field, field outside the footprints); turns off the
terrain or through a no-fly zone rule a direction out.  The profile is derived only for the
directions that can still be among the best four (:func:`best_scores`): the flight time and the
misplaced spray, known before any profile, bound each score from below.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import AgriflyInputError
from ..flight.geometry import along_track, densify_linear
from ..flight.vertical import flyable_profile, safe_floor
from ..spray.target import Field
from ..terrain.base import height_clamped
from .lanes import DepositEdge, Lane, extent_across, lane_count, layout, order_lanes, slabs, too_many_lanes
from .sorties import VERTICAL_RADIUS_FACTORS
from .track import PHASES, SAMPLE_STEP_M, Track, add_legs, dubins_samples, resampled, turn_samples

#: Candidate lane directions for ``angle="auto"`` (degrees, every 5), with the field's longest edges
#: (:func:`edge_bearings`).
AUTO_STEP_DEG = 5.0
#: The field's edges whose directions are candidates too, longest first: lanes parallel to an edge fit it
#: with no wedge of misplaced spray, which a direction 2 deg off it leaves (a 300 x 200 m rectangle turned
#: 12 deg had been flown in 11 lanes across its length, 4,806 m, for the 8 along it, 4,165 m, unturned).
EDGE_CANDIDATES = 8
#: Tolerance (m) of the Douglas-Peucker simplification of a field's outline before its edges are taken.
EDGE_SIMPLIFY_M = 2.0
#: Weight (s per s) of lane time the climb/dive limits keep outside the spraying band, in
#: the direction score: that lane is flown and not sprayed.
STEEP_WEIGHT = 10.0
#: Weight of the height the lanes climb and descend, as seconds of climbing at the climb
#: limit: a preference for level lanes (steady spraying, the height change put into the
#: turns), small beside flight time.
LEVEL_WEIGHT = 0.25
#: Weight of footprint area outside the field or field area outside every footprint, as
#: seconds per second of spraying it would take: both are spray misplaced.
AREA_WEIGHT = 10.0


def bearing_to_math(deg: float) -> float:
    """Compass bearing (degrees clockwise from north) to a mathematical angle (rad from east)."""
    return math.radians(90.0 - deg)


def math_to_bearing(rad: float) -> float:
    """A mathematical angle (rad from east) to a lane bearing (degrees clockwise from north, 0..180)."""
    return (90.0 - math.degrees(rad)) % 180.0


def _lane_gradients(terrain, lanes: list[Lane], step: float = 5.0):
    """Along-lane ground gradients: (lengths of pieces, |gradient| of each piece) over all lanes."""
    lengths, grads = [], []
    for lane in lanes:
        n = max(2, int(math.ceil(lane.length / step)) + 1)
        t = np.linspace(0.0, 1.0, n)
        p = lane.a[None, :] + t[:, None] * (lane.b - lane.a)[None, :]
        h = height_clamped(terrain, p[:, 0], p[:, 1])
        ds = lane.length / (n - 1)
        lengths.append(np.full(n - 1, ds))
        grads.append(np.abs(np.diff(h)) / ds)
    return np.concatenate(lengths), np.concatenate(grads)


def _footprint_errors(field_: Field, lanes: list[Lane], spacing: float) -> tuple[float, float]:
    """Areas (m^2) of the lanes' footprints (``spacing`` wide) outside the field, and of
    the field outside every footprint."""
    import shapely  # lazy: shapely, loaded by the field and zone geometry only
    from shapely.geometry import LineString  # lazy: shapely

    rects = [LineString([ln.a, ln.b]).buffer(0.5 * spacing, cap_style="flat") for ln in lanes if ln.length > 0]
    if not rects:
        return 0.0, field_.area_m2
    # on a millimetre grid: strips that abut exactly (lanes one strip apart) otherwise make GEOS drop
    # whole strips from the union (a 200 x 600 m field, 8 lanes: half of it "missed")
    union = shapely.union_all(rects, grid_size=1e-3)
    return (float(union.difference(field_.geometry, grid_size=1e-3).area),
            float(field_.geometry.difference(union, grid_size=1e-3).area))


def field_widths(field_: Field, angle_rad: float, spacing: float) -> list[float]:
    """Width (m) across lanes at a direction of each part the lanes are laid over: the field's
    polygons, cut into slabs at their inner corners (:func:`~agrifly.mission.lanes.slabs`)."""
    from shapely import affinity  # lazy: shapely

    parts = [part for poly in field_.polygons for part in slabs(poly, angle_rad, spacing)]
    rotated = [affinity.rotate(part, -angle_rad, origin=(0.0, 0.0), use_radians=True) for part in parts]
    return [r.bounds[3] - r.bounds[1] for r in rotated]


def fitted_spacing(field_: Field, angle_rad: float, spacing: float, edge) -> float:
    """The widest lane spacing actually flown at a direction, over the parts of :func:`field_widths`
    (:func:`~agrifly.mission.lanes.lane_count`)."""
    return max(lane_count(w, spacing, edge)[2] for w in field_widths(field_, angle_rad, spacing))


def zone_penalty(spec, radius: float):
    """``legs -> metres``: a prohibitive cost for a cell order whose turns come inside a
    no-fly zone's margin (None without zones)."""
    hz = spec.safety.hazards
    if not hz.zones:
        return None

    def penalty(legs) -> float:
        pts = [dubins_samples(a.exit, a.heading, b.entry, b.heading, radius, 2.0) for a, b in zip(legs, legs[1:])]
        if not pts:
            return 0.0
        p = np.concatenate(pts)
        depth = float(np.sum(hz.zone_depth(p[:, 0], p[:, 1])))
        return 0.0 if depth == 0 else 1e6 + depth

    return penalty


def _laid(spec, field_: Field, angle_rad: float, spacing: float, radius: float, lead: float) -> dict:
    """The lanes at one direction, ordered and turned, with what they cost before any profile:
    flight time and misplaced spray, and ``bound_s``, their part of the score (a lower bound of
    :func:`_scored`'s: every other term is a non-negative addition)."""
    ac = spec.flight_aircraft
    edge = DepositEdge.of(spec)
    across = extent_across(field_, angle_rad)
    if too_many_lanes(across, spacing):  # this direction is left out; refused where every one is
        return {"angle_rad": angle_rad, "bound_s": math.inf, "across_m": across}
    s = fitted_spacing(field_, angle_rad, spacing, edge)
    lanes = layout(field_, angle_rad, spacing, edge)
    if not lanes:
        return {"angle_rad": angle_rad, "bound_s": math.inf}
    legs, info = order_lanes(lanes, s, radius, lead, start_xy=spec.home[:2], turn_penalty=zone_penalty(spec, radius))
    length = sum(ln.length + 2 * lead for ln in lanes) + info["turn_length_m"]
    outside, missed = _footprint_errors(field_, lanes, s)
    time_s = length / ac.airspeed_mps
    area_s = AREA_WEIGHT * (outside + missed) / (s * ac.airspeed_mps)
    return {"angle_rad": angle_rad, "s": s, "lanes": lanes, "legs": legs, "info": info, "length": length,
            "outside": outside, "missed": missed, "time_s": time_s, "area_s": area_s, "bound_s": time_s + area_s}


def _scored(spec, laid: dict, radius: float) -> dict:
    """:func:`score_direction` of lanes :func:`_laid`: the flyable profile over them says how
    much lane the climb and dive limits keep outside the spraying band."""
    if "lanes" not in laid:
        return {"angle_rad": laid["angle_rad"], "score_s": math.inf}
    ac, terrain, c = spec.flight_aircraft, spec.site.terrain, spec.cover
    lanes, legs, info, s = laid["lanes"], laid["legs"], laid["info"], laid["s"]
    seg, grad = _lane_gradients(terrain, lanes)
    track = Track()
    add_legs(track, legs, radius)
    xy, phase, sprayable, target, ground = resampled(track, terrain, c.spray_agl_m)
    sd = along_track(xy)
    floor = np.maximum(target, safe_floor(xy[:, 0], xy[:, 1], ground, ac.min_clearance_m, spec.safety.hazards))
    z, _, _ = flyable_profile(floor, sd, ac, VERTICAL_RADIUS_FACTORS[0] * ac.r_min_m, spacing_m=SAMPLE_STEP_M)
    agl = z - ground
    out_band = sprayable & ((agl < ac.spray_agl_min_m) | (agl > ac.spray_agl_max_m))
    unsprayable = float(np.sum(np.diff(sd)[out_band[:-1] & sprayable[1:]]))
    lane_rise = float(np.sum(np.abs(np.diff(z))[(phase[1:] == PHASES.index("lane"))]))
    off_map, in_zones = _turn_faults(spec, lanes, legs, radius, xy)
    time_s = laid["time_s"]
    climb_time = lane_rise / (ac.airspeed_mps * math.sin(spec.air_aircraft.max_climb_rad))  # its climb rate
    score = time_s + STEEP_WEIGHT * unsprayable / ac.airspeed_mps + LEVEL_WEIGHT * climb_time + laid["area_s"]
    if off_map > 0:  # turns that leave the terrain are not flyable: any other direction first
        score += 1e6 + off_map
    if in_zones > 0:  # nor are turns through a no-fly zone
        score += 1e6 + in_zones
    return {"angle_rad": laid["angle_rad"], "bearing_deg": math_to_bearing(laid["angle_rad"]), "spacing_m": s,
            "lanes": len(lanes), "cells": info["cells"], "flight_time_s": time_s, "unsprayable_lane_m": unsprayable,
            "lane_height_change_m": lane_rise,
            "max_lane_gradient_deg": float(np.degrees(np.arctan(grad.max()))) if grad.size else 0.0,
            "outside_m2": laid["outside"], "missed_m2": laid["missed"], "turns_off_terrain_m": off_map,
            "zone_depth_m": in_zones, "score_s": score}


def _turn_faults(spec, lanes: list[Lane], legs, radius: float, xy: np.ndarray) -> tuple[float, float]:
    """How far (m) the track ``xy`` (its lanes and turns resampled) runs off the terrain, and how deep its
    lanes and the turns within a cell reach into no-fly zones' margins (summed at 1 m; a turn between cells
    through a zone is planned around it, not counted)."""
    off_map = float(np.count_nonzero(~spec.site.terrain.bounds.contains(xy[:, 0], xy[:, 1]))) * SAMPLE_STEP_M
    hz = spec.safety.hazards
    if not hz.zones:
        return off_map, 0.0
    local = Track()
    turns = turn_samples(legs, radius, 2 * SAMPLE_STEP_M)
    for j, leg in enumerate(legs):
        local.add(np.array([leg.entry, leg.exit]), "lane")
        if j + 1 < len(legs) and lanes[leg.lane].cell == lanes[legs[j + 1].lane].cell:
            local.add(turns[j], "turn")
    return off_map, float(np.sum(hz.zone_depth(*densify_linear(np.concatenate(local.xy), 1.0).T)))


def turns_fault_m(spec, lanes: list[Lane], spacing: float, radius: float, lead: float) -> float:
    """How far (m) lanes laid otherwise than by direction (moved for the wind, :mod:`.wind`), ordered and
    turned as a direction's are scored, run off the terrain or into no-fly zones (:func:`_turn_faults`);
    0 where they keep clear of both."""
    if not lanes:
        return 0.0
    legs, _ = order_lanes(lanes, spacing, radius, lead, start_xy=spec.home[:2], turn_penalty=zone_penalty(spec, radius))
    track = Track()
    add_legs(track, legs, radius)
    xy = resampled(track, spec.site.terrain, spec.cover.spray_agl_m)[0]
    return sum(_turn_faults(spec, lanes, legs, radius, xy))


def score_direction(spec, field_: Field, angle_rad: float, spacing: float, radius: float, lead: float) -> dict:
    """Flight time, lane that cannot be sprayed in the band, and misplaced spray at one direction
    (module docstring) of the lanes laid over ``field_``."""
    return _scored(spec, _laid(spec, field_, angle_rad, spacing, radius, lead), radius)


def best_scores(spec, field_: Field, angles, spacing: float, radius: float, lead: float, keep: int) -> list[dict]:
    """The ``keep`` lowest :func:`score_direction` of ``angles``, lowest first (ties: the earlier
    angle), scoring in full only the directions that can be among them.

    The profile is most of a score's cost; each direction's lanes, turns and misplaced spray
    (:func:`_laid`) come first, and directions are scored in the order of that lower bound
    until the next bound exceeds the ``keep``-th score found: none after it can reach the
    ``keep`` lowest (floating-point addition of a non-negative term never lowers a sum), so the
    result is that of scoring every one.
    """
    laid = [_laid(spec, field_, a, spacing, radius, lead) for a in angles]
    if all("across_m" in d for d in laid):
        raise AgriflyInputError(too_many_lanes(min(d["across_m"] for d in laid), spacing))
    found: list[tuple[float, int, dict]] = []
    for i in sorted(range(len(laid)), key=lambda k: (laid[k]["bound_s"], k)):
        if len(found) >= keep and laid[i]["bound_s"] > found[keep - 1][0]:
            break
        sc = _scored(spec, laid[i], radius)
        found.append((sc["score_s"], i, sc))
        found.sort(key=lambda t: (t[0], t[1]))
    return [sc for _, _, sc in found[:keep]]


def field_aspect(terrain, field_: Field) -> tuple[float, float]:
    """Mean ground slope over the field (degrees) and the contour bearing (degrees, 0..180)."""
    xmin, ymin, xmax, ymax = field_.geometry.bounds
    xs, ys = np.meshgrid(np.linspace(xmin, xmax, 40), np.linspace(ymin, ymax, 40))
    inside = field_.contains(xs, ys)
    if not inside.any():
        return 0.0, 0.0
    e = 0.5
    x, y = xs[inside], ys[inside]
    gx = (height_clamped(terrain, x + e, y) - height_clamped(terrain, x - e, y)) / (2 * e)
    gy = (height_clamped(terrain, x, y + e) - height_clamped(terrain, x, y - e)) / (2 * e)
    g = np.array([gx.mean(), gy.mean()])
    slope = float(np.degrees(np.arctan(np.hypot(*g))))
    contour = math.atan2(g[0], -g[1])  # perpendicular to the mean gradient
    return slope, math_to_bearing(contour)


def edge_bearings(field_: Field, grid: np.ndarray, most: int = EDGE_CANDIDATES) -> list[float]:
    """Bearings (degrees, [0, 180)) of the ``most`` longest edges of the field's outer rings, each ring
    simplified to :data:`EDGE_SIMPLIFY_M` first (a boundary digitised every few metres is one edge per side,
    not dozens of short ones whose noise fills every place), longest first, leaving out any within 0.25 deg
    of one in ``grid`` or of a longer edge's."""
    edges = []
    for poly in field_.polygons:
        xy = np.asarray(poly.simplify(EDGE_SIMPLIFY_M, preserve_topology=False).exterior.coords)[:, :2]
        d = np.diff(xy, axis=0)
        edges += [(float(np.hypot(*v)), math_to_bearing(math.atan2(v[1], v[0]))) for v in d if np.hypot(*v) > 0]
    taken, out = [float(b) for b in grid], []
    for _, bearing in sorted(edges, key=lambda e: -e[0]):
        if len(out) < most and all(abs((bearing - t + 90.0) % 180.0 - 90.0) > 0.25 for t in taken):
            taken.append(bearing)
            out.append(bearing)
    return out


def _public(score: dict) -> dict:
    return {k: v for k, v in score.items() if k != "angle_rad"}


def choose_direction(spec, field_: Field, spacing: float, radius: float, lead: float) -> tuple[float, dict]:
    """The lane direction (rad) over ``field_`` and why: the given one, or the lowest score over
    every :data:`AUTO_STEP_DEG` and the field's longest edges (:func:`edge_bearings`)."""
    c = spec.cover
    if c.angle_deg is not None:
        a = bearing_to_math(c.angle_deg)
        sc = score_direction(spec, field_, a, spacing, radius, lead)
        return a, {"chosen_by": "given", **_public(sc), "why": f"given as {c.angle_deg:g} deg"}
    grid = np.arange(0.0, 180.0, AUTO_STEP_DEG)
    edges = edge_bearings(field_, grid)
    bearings = np.concatenate([grid, edges])
    scores = best_scores(spec, field_, [bearing_to_math(b) for b in bearings], spacing, radius, lead, keep=4)
    best = scores[0]
    slope, contour = field_aspect(spec.site.terrain, field_)
    off = abs((best["bearing_deg"] - contour + 90.0) % 180.0 - 90.0)
    ac = spec.flight_aircraft
    among = f"every {AUTO_STEP_DEG:g} deg" + (f" and along the field's {len(edges)} longest edges" if edges else "")
    why = (f"lowest score of {len(bearings)} directions ({among}): {best['flight_time_s']:.0f} s of flight, "
           f"{best['unsprayable_lane_m']:.0f} m of lane the {ac.climb_dive_text()} "
           f"keep outside the spraying band (steepest lane {best['max_lane_gradient_deg']:.1f} deg, "
           f"{best['lane_height_change_m']:.0f} m of climb and descent on lanes), "
           f"{best['outside_m2']:.0f} m^2 of footprint outside the field and {best['missed_m2']:.0f} m^2 of field "
           f"outside the footprints; the field slopes {slope:.1f} deg on average and the lanes run "
           f"{off:.0f} deg off its contour ({contour:.0f} deg)")
    return best["angle_rad"], {"chosen_by": "auto", **_public(best), "why": why, "mean_slope_deg": slope,
                               "contour_bearing_deg": contour,
                               "runners_up": [_public(s) for s in scores[1:4]]}
