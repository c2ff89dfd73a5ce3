"""Cover missions under wind: compensation of the lanes for the drift.

The drift model is :mod:`agrifly.spray.drift` (a straight run's drifted deposit:
:func:`~agrifly.spray.drift.drifted_passes`).  Compensated lanes are laid out over the
field moved *upwind* by the mean drift of the spray height at its centroid
(:func:`mean_drift`), so that the deposit lands on the field, and each lane is moved again
by the difference between that drift and its own (:func:`per_lane_shift`): every lane is
shifted upwind by its own drift, and the downwind edge lane moves in from the downwind edge.
The sprayer opens where the moved lanes cross the moved field.

Compensation is a choice, never imposed (:func:`wind_direction`): for the still-air lane
direction and those along and across the wind, the uncompensated lanes and the compensated
ones (with the shift halved, down to 1/16, until every lane lies on the field or, flown off
it, has its spray land on it: :func:`lands_on_field`) are each scored by the drift model over
the field, exactly as they would be flown, and the best kept: the smallest shortfall of
coverage below 0.97, then the lower CV.  So a compensated mission is never worse, by that
score, than not compensating in the same wind.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..spray.deposit import nominal_rate_lpha
from ..spray.indicators import deposition_stats, indicators
from ..spray.drift import drift_distances, drifted_passes
from ..spray.target import Field
from .direction import bearing_to_math, math_to_bearing, turns_fault_m
from .evaluate import evaluation_grid
from .lanes import DepositEdge, Lane, layout


def mean_drift(spec, field_: Field) -> np.ndarray:
    """Mass-mean drift vector (m, east/north) of the spray height, at the field's centroid."""
    w = spec.weather
    c = np.array(field_.geometry.centroid.coords[0])
    d = drift_distances(c[None, :], np.array([spec.cover.spray_agl_m]), spec.site.terrain, w.wind, w.spectrum)[:, 0]
    finite = d[np.isfinite(d)]
    return (float(finite.mean()) if finite.size else 0.0) * w.wind.toward


def lane_drifts(spec, lanes: list[Lane], default_m: float) -> np.ndarray:
    """``(N,)`` mean drift (m, downwind) of each lane's spray, computed at its own midpoint over
    the ground its drift crosses (``default_m`` where none lands)."""
    w = spec.weather
    mids = np.array([0.5 * (ln.a + ln.b) for ln in lanes])
    d = drift_distances(mids, np.full(len(lanes), spec.cover.spray_agl_m), spec.site.terrain, w.wind, w.spectrum)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nan_to_num(np.nanmean(np.where(np.isfinite(d), d, np.nan), axis=0), nan=default_m)


def per_lane_shift(spec, lanes: list[Lane], field_shift, factor: float = 1.0) -> list[Lane]:
    """Lanes laid over the field moved upwind by ``factor * field_shift`` (``field_shift`` the mean
    drift at the field's centroid), each moved again so that it lies ``factor`` times its own
    mean drift (:func:`lane_drifts`) upwind of where it would lie without compensation."""
    if not lanes:
        return lanes
    mean = lane_drifts(spec, lanes, float(np.hypot(*field_shift)))
    # the deposit of lane i lands mean_i w away: lay it at (its spot on the moved field) + f (field_shift - mean_i w)
    delta = factor * (np.asarray(field_shift, float)[None, :] - mean[:, None] * spec.weather.wind.toward[None, :])
    return [Lane(ln.a + dv, ln.b + dv, ln.row, ln.cell) for ln, dv in zip(lanes, delta)]


def wind_lanes(spec, field_: Field, angle: float, spacing: float, shift, factor: float) -> list[Lane]:
    """The lanes flown in direction ``angle`` with ``factor`` of the compensation (0: none)."""
    edge = DepositEdge.of(spec)
    lanes = layout(field_.moved(-factor * np.asarray(shift, float)) if factor else field_, angle, spacing, edge)
    return per_lane_shift(spec, lanes, shift, factor) if factor else lanes


def lands_on_field(spec, lanes: list[Lane], field_: Field, shift) -> bool:
    """Whether every lane lies on the field or, flown off it, has its spray land on it: the lane
    moved downwind by its own mean drift crosses the field.  A lane whose spray misses the field
    is never flown."""
    from shapely.geometry import LineString  # lazy: shapely

    if not lanes:
        return True
    toward = spec.weather.wind.toward
    drift = lane_drifts(spec, lanes, float(np.hypot(*shift)))
    return all(field_.geometry.intersects(LineString([ln.a, ln.b]))
               or field_.geometry.intersects(LineString([ln.a + m * toward, ln.b + m * toward]))
               for ln, m in zip(lanes, drift))


def lanes_under_wind(spec, field_: Field, lanes: list[Lane], spacing: float) -> dict:
    """Coverage and CV over ``field_`` of lanes flown at the spray height over the terrain (no
    turns, no transit): how a lane layout fares in the spec's wind."""
    w, ac, ev = spec.weather, spec.aircraft, spec.evaluation
    grid = evaluation_grid(spec, field_)
    X, Y = grid.centres()
    inside = field_.contains(X, Y)
    a = np.array([ln.a for ln in lanes])
    b = np.array([ln.b for ln in lanes])
    h = np.full(len(lanes), spec.cover.spray_agl_m)
    counts, dose, _ = drifted_passes(grid, a, b, h, h, spacing, ac.swath_m, terrain=spec.site.terrain, wind=w.wind,
                                     spectrum=w.spectrum, flow_lpm=ev.flow_lpm, airspeed_mps=ac.airspeed_mps,
                                     profile=ev.profile)
    dep = deposition_stats(dose, inside, nominal_rate_lpha(ev.flow_lpm, ac.airspeed_mps, spacing))
    return {"coverage_rate": indicators(counts, inside)["coverage_rate"], "cv": dep["cv"],
            "underdosed_share": dep["underdosed_share"]}


def wind_bearing_for_lanes(wind) -> float:
    """Compass bearing (0..180) of lanes running along the wind."""
    return wind.from_deg % 180.0


#: Shares of the compensating shift tried, largest first, until every lane's spray lands on the field.
COMPENSATION_FACTORS = (1.0, 0.5, 0.25, 0.125, 0.0625)


def wind_direction(spec, field_: Field, angle: float, spacing: float, shift, radius: float,
                   lead: float) -> tuple[float, float, list, dict]:
    """The lane direction and compensation under wind, chosen by the evaluated deposit.

    Candidates: the still-air direction ``angle``, lanes along the wind and across it (``angle`` alone where
    the settings give the direction: the wind then chooses the compensation only), each
    without compensation and with the largest of :data:`COMPENSATION_FACTORS` of the shift under
    which every lane's spray lands on the field (:func:`lands_on_field`) and whose turns (at ``radius``,
    ``lead`` past the lanes' ends) keep to the terrain and out of no-fly zones
    (:func:`~agrifly.mission.direction.turns_fault_m`).  Each is scored by
    :func:`lanes_under_wind` over ``field_`` with the lanes as flown; the best is one whose turns keep clear
    (as the still-air directions are scored: a turn off the terrain is not flown), then the smallest
    coverage shortfall below 0.97, then the lower CV.

    Returns
    -------
    angle : float
        Lane direction (radians, the layout's convention).
    factor : float
        Share of the compensating shift applied (0: none).
    lanes : list of Lane
        The lanes to fly.
    info : dict
        ``summary.json``'s ``lanes.direction.wind``: every candidate's figures, the chosen one's,
        and the still-air plan's in this wind.
    """
    along = bearing_to_math(wind_bearing_for_lanes(spec.weather.wind))
    tried = []
    candidates = (along + 0.5 * np.pi, along, angle) if spec.cover.angle_deg is None else (angle,)  # a given one kept
    directions = {round(math_to_bearing(a), 6): a for a in candidates}  # one per bearing

    def clear(lanes) -> bool:
        return turns_fault_m(spec, lanes, spacing, radius, lead) == 0.0

    for a in directions.values():
        # the largest shift whose spray lands on the field and whose turns keep clear; else the largest that lands
        kept = first = None
        for f in COMPENSATION_FACTORS:
            lanes = wind_lanes(spec, field_, a, spacing, shift, f)
            if not lands_on_field(spec, lanes, field_, shift):
                continue
            ok = clear(lanes)
            first = first or (f, lanes, ok)
            if ok:
                kept = (f, lanes, ok)
                break
        uncompensated = wind_lanes(spec, field_, a, spacing, shift, 0.0)
        for f, lanes, ok in [(0.0, uncompensated, clear(uncompensated))] + ([kept or first] if first else []):
            fig = {**lanes_under_wind(spec, field_, lanes, spacing), "turns_clear": ok}
            tried.append((max(0.97 - fig["coverage_rate"], 0.0), fig["cv"], a, f, lanes, fig))
    best = min(tried, key=lambda t: (not t[5]["turns_clear"], *t[:2]))
    still = next(t for t in tried if t[2] == angle and t[3] == 0.0)
    return best[2], best[3], best[4], {
        "shift_m": best[3] * float(np.hypot(*shift)), "drift_m": float(np.hypot(*shift)),
        "shift_vector_m": [float(v) for v in -best[3] * np.asarray(shift, float)],
        "compensation": best[3], "bearing_deg": math_to_bearing(best[2]),
        "coverage_rate": best[5]["coverage_rate"], "cv": best[5]["cv"],
        "compared": [{"bearing_deg": math_to_bearing(t[2]), "compensation": t[3], **t[5]} for t in tried],
        "still_air_plan_in_this_wind": {"bearing_deg": math_to_bearing(angle), **still[5]}}
