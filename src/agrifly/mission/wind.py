"""Cover missions under wind: compensation of the lanes for the drift.

The drift model is :mod:`agrifly.spray.drift` (a straight run's drifted deposit:
:func:`~agrifly.spray.drift.drifted_passes`).  Compensated lanes are laid out over the
field moved *upwind* by the mean drift of the spray height at its centroid
(:func:`mean_drift`), so that the deposit lands on the field, and each lane is moved again
by the difference between that drift and its own (:func:`per_lane_shift`): every lane is
shifted upwind by its own drift, and the downwind edge lane moves in from the downwind edge.
The sprayer opens where the moved lanes cross the moved field.

Compensation is a choice, never imposed (:func:`wind_direction`): for the still-air lane
direction and the one along the wind, the uncompensated lanes and the compensated ones
(with the shift halved, down to 1/16, until no lane lies wholly off the field) are
each scored by the drift model over the field, exactly as they would be flown on the lanes,
and the best kept: the smallest shortfall of coverage below 0.97, then the lower CV.  So a
compensated mission is never worse, by that score, than not compensating in the same wind.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..spray.deposit import deposition_stats, indicators, nominal_rate_lpha
from ..spray.drift import drift_distances, drifted_passes
from ..spray.target import Field
from .direction import bearing_to_math, math_to_bearing
from .evaluate import evaluation_grid
from .lanes import Lane, layout


def mean_drift(spec, field_: Field) -> np.ndarray:
    """Mass-mean drift vector (m, east/north) of the spray height, at the field's centroid."""
    w = spec.weather
    c = np.array(field_.geometry.centroid.coords[0])
    d = drift_distances(c[None, :], np.array([spec.cover.spray_agl_m]), spec.site.terrain, w.wind, w.spectrum)[:, 0]
    finite = d[np.isfinite(d)]
    return (float(finite.mean()) if finite.size else 0.0) * w.wind.toward


def per_lane_shift(spec, lanes: list[Lane], field_shift, factor: float = 1.0) -> list[Lane]:
    """Lanes laid over the field moved upwind by ``factor * field_shift`` (``field_shift`` the mean
    drift at the field's centroid), each moved again so that it lies ``factor`` times its own
    mean drift upwind of where it would lie without compensation; its drift computed at its own
    midpoint over the ground the drift crosses."""
    if not lanes:
        return lanes
    w = spec.weather
    mids = np.array([0.5 * (ln.a + ln.b) for ln in lanes])
    d = drift_distances(mids, np.full(len(lanes), spec.cover.spray_agl_m), spec.site.terrain, w.wind, w.spectrum)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nan_to_num(np.nanmean(np.where(np.isfinite(d), d, np.nan), axis=0),
                             nan=float(np.hypot(*field_shift)))
    # the deposit of lane i lands mean_i w away: lay it at (its spot on the moved field) + f (field_shift - mean_i w)
    delta = factor * (np.asarray(field_shift, float)[None, :] - mean[:, None] * w.wind.toward[None, :])
    return [Lane(ln.a + dv, ln.b + dv, ln.row, ln.cell) for ln, dv in zip(lanes, delta)]


def wind_lanes(spec, field_: Field, angle: float, spacing: float, shift, factor: float) -> list[Lane]:
    """The lanes flown in direction ``angle`` with ``factor`` of the compensation (0: none)."""
    edge = 0.5 * spec.aircraft.swath_m
    lanes = layout(field_.moved(-factor * np.asarray(shift, float)) if factor else field_, angle, spacing, edge)
    return per_lane_shift(spec, lanes, shift, factor) if factor else lanes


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


#: Shares of the compensating shift tried, largest first, until no lane lies wholly off the field.
COMPENSATION_FACTORS = (1.0, 0.5, 0.25, 0.125, 0.0625)


def _all_on_field(lanes: list[Lane], field_: Field) -> bool:
    from shapely.geometry import LineString  # lazy: shapely

    return all(field_.geometry.intersects(LineString([ln.a, ln.b])) for ln in lanes)


def wind_direction(spec, field_: Field, angle: float, spacing: float, shift) -> tuple[float, float, dict]:
    """The lane direction and compensation under wind, chosen by the evaluated deposit.

    Candidates: the still-air direction ``angle`` and lanes along the wind, each without
    compensation and with the largest of :data:`COMPENSATION_FACTORS` of the shift that keeps
    every lane on the field.  Each is scored by :func:`lanes_under_wind` over ``field_`` with
    the lanes as flown; the best is the smallest coverage shortfall below 0.97, then the lower CV.

    Returns
    -------
    angle : float
        Lane direction (radians, the layout's convention).
    factor : float
        Share of the compensating shift applied (0: none).
    info : dict
        ``summary.json``'s ``lanes.direction.wind``: every candidate's figures, the chosen one's,
        and the still-air plan's in this wind.
    """
    along = bearing_to_math(wind_bearing_for_lanes(spec.weather.wind))
    tried = []
    for a in dict.fromkeys([angle, along]):
        for f in (0.0, next((f for f in COMPENSATION_FACTORS
                             if _all_on_field(wind_lanes(spec, field_, a, spacing, shift, f), field_)), None)):
            if f is None:
                continue
            fig = lanes_under_wind(spec, field_, wind_lanes(spec, field_, a, spacing, shift, f), spacing)
            tried.append((max(0.97 - fig["coverage_rate"], 0.0), fig["cv"], a, f, fig))
    best = min(tried, key=lambda t: t[:2])
    still = next(t for t in tried if t[2] == angle and t[3] == 0.0)
    return best[2], best[3], {
        "shift_m": best[3] * float(np.hypot(*shift)), "drift_m": float(np.hypot(*shift)),
        "shift_vector_m": [float(v) for v in -best[3] * np.asarray(shift, float)],
        "compensation": best[3], "bearing_deg": math_to_bearing(best[2]), "coverage_rate": best[4]["coverage_rate"],
        "cv": best[4]["cv"],
        "compared": [{"bearing_deg": math_to_bearing(t[2]), "compensation": t[3], **t[4]} for t in tried],
        "still_air_plan_in_this_wind": {"bearing_deg": math_to_bearing(angle), **still[4]}}
