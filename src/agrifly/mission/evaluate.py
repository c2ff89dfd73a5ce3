"""The last stage of a cover mission: what the flown path sprays, over the field.

The sprayed runs (:func:`spray_runs`) are laid down in closed form on a grid over the field
(:func:`evaluation_grid`): straight passes (:func:`agrifly.spray.deposit.straight_passes`),
or, under wind, each droplet class drifted (:func:`agrifly.spray.drift.drifted_passes`).
The paper's indicators (CR, OR, U) and the deposit's mean, CV and CU are taken over the
field's cells; flight figures over the path.
"""

from __future__ import annotations

import numpy as np

from ..flight.aircraft import degrees_text, over_ground_text, segment_times_s
from ..flight.vertical import CLEARANCE_MARGIN_M, GRADIENT_MARGIN_DEG, safe_floor
from ..spray.deposit import CoverageGrid, nominal_rate_lpha, straight_passes
from ..spray.drift import drift_report, drifted_passes, mass_balance, release_heights
from ..spray.indicators import deposition_stats, indicators
from ..spray.target import Field
from ..terrain.base import Bounds, height_clamped


def spray_runs(path, spray, phase, indices: bool = False):
    """Start and end (samples, or with ``indices`` their indices) of each run with the sprayer open on a lane."""
    on = np.asarray(spray, bool)[:-1] & (np.asarray(phase)[:-1] == "lane")
    edges = np.diff(np.concatenate([[0], on.astype(np.int8), [0]]))
    first = np.nonzero(edges == 1)[0]
    last = np.nonzero(edges == -1)[0]  # the run's segments are first..last-1: samples first..last
    if indices:
        return first, last
    return path[first, :2], path[last, :2]


def evaluation_grid(spec, field_: Field) -> CoverageGrid:
    """The field's bounding box grown by two swaths (for spray outside it), within the terrain."""
    xmin, ymin, xmax, ymax = field_.geometry.bounds
    g = 2.0 * spec.aircraft.swath_m
    b = spec.site.terrain.bounds
    return CoverageGrid(Bounds(max(b.xmin, xmin - g), min(b.xmax, xmax + g), max(b.ymin, ymin - g),
                               min(b.ymax, ymax + g)), spec.evaluation.cell_m)


def _held_above(spec, x, y, ground, floor_agl) -> tuple[str, str]:
    """Why a run of lane whose safe floor lies above the band is held there: the margin's parts,
    a coarse DEM's cell maxima, or a wire or mast."""
    ac, margin, hz = spec.aircraft, spec.margin, spec.safety.hazards
    top, parts = ac.spray_agl_max_m, f"{margin.total_m:g} m safety margin ({margin.describe(source=False)})"
    if margin.total_m + CLEARANCE_MARGIN_M > top:
        return "margin", f"the {parts} is above the band's {top:g} m top"
    if hz.high_ground is not None:
        excess = float(np.max(height_clamped(hz.high_ground, x, y) - ground))
        if margin.total_m + CLEARANCE_MARGIN_M + excess > top:
            return "coarse cells", (f"the highest node of the DEM's {max(hz.high_ground.cells):.0f} m cells lies up to "
                                    f"{excess:.0f} m above the ground interpolated here, and the {parts} is kept above "
                                    f"it (the floor is {float(floor_agl.max()):.0f} m above ground)")
    return "obstacles", f"a wire or mast (its top and the {hz.margin_m:g} m obstacle margin) holds the path above the band"


def _held_by_profile(spec, seg, agl) -> tuple[str, str]:
    """Why a run of lane above its safe floor leaves the band: the climb and dive limits (or the
    rounding of pull-ups and push-overs), with the gradient the path flies there."""
    ac = spec.flight_aircraft  # the limits the path was built within (over the ground in a wind)
    ds = np.maximum(np.hypot(*np.diff(seg[:, :2], axis=0).T), 1e-9)
    grade = np.degrees(np.arctan(np.diff(seg[:, 2]) / ds))
    high = float(agl.max()) > ac.spray_agl_max_m
    near = GRADIENT_MARGIN_DEG + 0.25
    wind = over_ground_text(ac.tailwind_mps)
    if high and np.mean(grade <= -(ac.max_dive_deg - near)) > 0.5:
        what = (f"descending at the {degrees_text(ac.max_dive_deg)} deg dive limit{wind}, the aircraft cannot follow the "
                "ground down")
    elif np.mean(grade >= ac.max_climb_deg - near) > 0.5:
        limit = f"the {degrees_text(ac.max_climb_deg)} deg climb limit{wind}"
        what = (f"climbing at {limit} for the higher ground ahead" if high else
                f"climbing at {limit}, the aircraft cannot keep up with the ground")
    else:
        what = (f"the profile within the {ac.climb_dive_text()} and its "
                f"rounded pull-ups and push-overs (flying {grade.min():.1f} to {grade.max():.1f} deg here) cannot "
                "follow the ground")
    return "climb/dive limits", what


def ferrying(phase, sortie=None) -> np.ndarray:
    """Which segments ferry, shape (M - 1,): the transits, and the turns that join them to the lanes (a run of turn
    segments beside a transit, or at a sortie's start or end; those between two lanes are the headland's). The joins
    had been counted as turns only: an 11-sortie mission reported 154 s of ferrying for 859 s (a review, 2026-12-25)."""
    ph = np.asarray(phase)[:-1]
    n = len(ph)
    cut = np.zeros(n, bool) if sortie is None else np.asarray(sortie)[:-1] != np.asarray(sortie)[1:]
    if n == 0:
        return np.zeros(0, bool)
    start = np.ones(n, bool)  # runs of one phase within a sortie (a segment joining two sorties is one of its own)
    start[1:] = (ph[1:] != ph[:-1]) | cut[1:] | cut[:-1]
    first = np.flatnonzero(start)
    last = np.append(first[1:] - 1, n - 1)
    edge_before = (first == 0) | cut[np.maximum(first - 1, 0)]
    edge_after = (last == n - 1) | cut[last] | cut[np.minimum(last + 1, n - 1)]
    before = np.where(edge_before, "transit", ph[np.maximum(first - 1, 0)])
    after = np.where(edge_after, "transit", ph[np.minimum(last + 1, n - 1)])
    joins = (ph[first] == "turn") & ((before == "transit") | (after == "transit"))
    return (ph == "transit") | np.repeat(joins, last - first + 1)


def unsprayed(spec, path, agl, ground, sprayable, in_band) -> list[dict]:
    """Runs of lane that should spray but cannot, each with the quantity that held it out of the band.

    A run whose safe floor (:func:`~agrifly.flight.vertical.safe_floor`: the margin over the
    ground, a coarse DEM's cell maxima, wires and masts) lies above the band's top is held by
    that floor, and the reason names its part; otherwise the vertical profile's climb and dive
    limits held it (the reason gives the gradient flown).
    """
    ac, hz, geo = spec.aircraft, spec.safety.hazards, spec.site.geo
    bad = sprayable & ~in_band
    edges = np.diff(np.concatenate([[0], bad.astype(np.int8), [0]]))
    out = []
    for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
        # the lane's segments the sprayer is off on (spraying_segments): those into and out of the run too, where the
        # samples beside it are lane (they had been left out, about 2 m a run, and a run of one sample altogether)
        lo, hi = a - int(a > 0 and sprayable[a - 1]), b + int(b < len(path) and sprayable[b])
        if hi - lo < 2:
            continue
        length = float(np.hypot(*np.diff(path[lo:hi, :2], axis=0).T).sum())
        a, b = (a, b) if b - a >= 2 else (lo, hi)  # the samples described: the run's own, or with its neighbours
        seg = path[a:b]
        ds = np.hypot(*np.diff(seg[:, :2], axis=0).T)
        g = np.abs(np.diff(ground[a:b])) / np.maximum(ds, 1e-9)
        floor_agl = safe_floor(seg[:, 0], seg[:, 1], ground[a:b], spec.clearance_m, hz) - ground[a:b]
        high = float(agl[a:b].max()) > ac.spray_agl_max_m
        if high and float(floor_agl.max()) > ac.spray_agl_max_m + 1e-6:
            cause, why = _held_above(spec, seg[:, 0], seg[:, 1], ground[a:b], floor_agl)
        else:
            cause, why = _held_by_profile(spec, seg, agl[a:b])
        band = f"{ac.spray_agl_min_m:g}-{ac.spray_agl_max_m:g} m band"
        out.append({"from_xy": seg[0, :2].tolist(), "to_xy": seg[-1, :2].tolist(), "length_m": length,
                    "agl_range_m": [float(agl[a:b].min()), float(agl[a:b].max())],
                    "steepest_ground_deg": float(np.degrees(np.arctan(g.max()))) if g.size else 0.0,
                    **({"from_latlon": [float(v) for v in geo.to_geo(*seg[0, :2])],
                        "to_latlon": [float(v) for v in geo.to_geo(*seg[-1, :2])]} if geo is not None else {}),
                    "floor_agl_m": float(floor_agl.max()), "cause": cause,
                    "why": f"{why}: the lane is flown {float(agl[a:b].min()):.0f}-{float(agl[a:b].max()):.0f} m above "
                           f"ground, {'above' if high else 'below'} the {band}"})
    return out


def evaluate_cover(spec, field_: Field, path, spray, phase, spacing: float, sortie=None,
                   counted_m: float | None = None) -> tuple[dict, tuple]:
    """The evaluation over the field (see ``summary.json``'s ``evaluation``).

    ``spacing`` is the lanes' spacing as laid (at most the effective swath or the given lane spacing): the width of
    the nominal rate
    ``Q / (V spacing)``, and the width each pass is counted to treat unless ``counted_m`` says
    otherwise (:func:`~agrifly.mission.cover.cover` counts no pass wider than the effective swath).
    Lanes flown closer than that to fit the field count as overlap.
    """
    counted = spacing if counted_m is None else counted_m
    ac, ev_settings, terrain, weather = spec.aircraft, spec.evaluation, spec.site.terrain, spec.weather
    flow, profile = ev_settings.flow_lpm, ev_settings.profile
    grid = evaluation_grid(spec, field_)
    X, Y = grid.centres()
    inside = field_.contains(X, Y)
    ia, ib = spray_runs(path, spray, phase, indices=True)
    a, b = path[ia, :2], path[ib, :2]
    drift = None
    if weather.windy:
        ha, hb = release_heights(path, terrain, ia, ib)
        counts, dose, fig = drifted_passes(grid, a, b, ha, hb, counted, ac.swath_m, terrain=terrain,
                                           wind=weather.wind, spectrum=weather.spectrum, flow_lpm=flow,
                                           airspeed_mps=ac.airspeed_mps, profile=profile)
        drift = {"wind": weather.wind.to_dict(), "spectrum": weather.spectrum.to_dict(),
                 **drift_report(fig["distances"]), "carried_off_share": fig["carried_off_share"]}
    else:
        counts, dose = straight_passes(grid, a, b, counted, ac.swath_m, flow_lpm=flow, airspeed_mps=ac.airspeed_mps,
                                       profile=profile)
    rep = indicators(counts, inside)
    nominal = nominal_rate_lpha(flow, ac.airspeed_mps, spacing)
    dep = deposition_stats(dose, inside, nominal)
    cell_area = grid.cell_m ** 2
    total = float(dose.sum())
    seg3 = np.linalg.norm(np.diff(path, axis=0), axis=1)
    wind_v = weather.wind.velocity if weather.windy else None
    times = segment_times_s(path, ac.airspeed_mps, wind_v)  # over the ground: a headwind takes longer
    if sortie is not None:  # no flight between one sortie's end and the next one's start
        same = sortie[:-1] == sortie[1:]
        seg3, times = seg3 * same, np.where(same, times, 0.0)
    sprayed = spray[:-1]
    spray_time = float(times[sprayed].sum())
    transit = ferrying(phase, sortie)
    ev = {
        "coverage_rate": rep["coverage_rate"],
        "overlap_ratio": rep["overlap_ratio"],
        "uniformity": rep["uniformity"],
        "counted_width_m": counted,
        "field_cells": rep["target_cells"],
        "cell_m": grid.cell_m,
        "deposition": {"profile": profile, "flow_lpm": flow, "nominal_lpha": nominal, **dep},
        "sprayed_outside_m2": float(np.count_nonzero((counts >= 1) & ~inside)) * cell_area,
        "mass_outside_share": float(dose[~inside].sum()) / total if total > 0 else 0.0,
        "flight_length_m": float(seg3.sum()),
        "flight_time_s": float(times.sum()),
        "spray_time_s": spray_time,
        "liquid_l": flow / 60.0 * spray_time,
        "ferry_time_s": float(times[transit].sum()),
        "lane_length_m": float(seg3[phase[:-1] == "lane"].sum()),
        "turn_length_m": float(seg3[phase[:-1] == "turn"].sum()),
        "grid": {"bounds_m": [grid.bounds.xmin, grid.bounds.ymin, grid.bounds.xmax, grid.bounds.ymax],
                 "cells": [grid.nx, grid.ny]},
    }
    ev["sorties"] = sortie_figures(path, spray, sortie, flow, spacing, times)
    hours = ev["flight_time_s"] / 3600.0
    ev["work_rate_ha_per_h"] = field_.area_m2 / 1e4 / hours if hours > 0 else 0.0
    if drift is not None:
        drift.update(mass_balance(dose, grid, inside, ev["liquid_l"], drift["carried_off_share"], 0.5 * nominal))
        ev["drift"] = drift
    return ev, (grid, counts, dose, inside)


def sortie_figures(path, spray, sortie, flow_lpm: float, spacing_m: float, times: np.ndarray) -> list[dict]:
    """Per sortie (home to home): flight time (s, the sum of ``times``, each segment's over the ground,
    :func:`~agrifly.flight.aircraft.segment_times_s`, 0 between sorties), spraying time (s), liquid (L, flow x
    spraying time) and the area its sprayed runs treat (ha: their horizontal length x the lane spacing)."""
    sortie = np.zeros(len(path), dtype=int) if sortie is None else np.asarray(sortie)
    same = sortie[:-1] == sortie[1:]  # no flight between one sortie's end and the next one's start
    seg2 = np.hypot(*np.diff(path[:, :2], axis=0).T) * same
    on = np.asarray(spray, bool)[:-1]
    out = []
    for k in range(int(sortie.max()) + 1):
        mine = sortie[:-1] == k
        spray_s = float(times[mine & on].sum())
        out.append({"sortie": k + 1, "flight_time_s": float(times[mine].sum()), "spray_time_s": spray_s,
                    "liquid_l": flow_lpm / 60.0 * spray_s, "treated_ha": float(seg2[mine & on].sum()) * spacing_m / 1e4})
    return out
