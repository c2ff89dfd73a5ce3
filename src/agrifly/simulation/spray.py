"""What a flown mission sprays, beside what its plan sprays: the same evaluator, the same grid.

:func:`flown_spray` lays the spray of the flown track (its pump log) and of the planned one
(the plan's path with its sprayer, or the mission file's legs with their pump states) on one
grid with :func:`agrifly.spray.evaluate.evaluate_irrigation`: over the field when there is one
(its cells the target, two swaths around it), else over the planned track's swath corridor.
Both are scored by the polyline model (the flown track is not straight), each pass counted to
treat the evaluation's swath: ``--simulate`` of a cover mission counts it at the mission's lane
spacing (``evaluation.counted_width_m``, as its own evaluation does), ``agrifly simulate`` at the
aircraft's swath.  A cover mission's planned figures here can still differ slightly from its
``summary.json``'s, which lays its straight lanes in closed form; the ratio of the two columns is
what the flight changed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..spray.deposit import CoverageGrid
from ..spray.evaluate import evaluate_irrigation
from ..terrain.base import Bounds

#: The flown track is scored at this sample step (s): 2.5 m at 25 m/s, fine against a 1 m cell.
SCORE_STEP_S = 0.1


def _grid(planned: np.ndarray, terrain, field, swath_m: float, cell_m: float):
    """The grid both are scored on and its target cells (None: all)."""
    b = terrain.bounds
    grow = 2.0 * swath_m
    if field is not None:
        xmin, ymin, xmax, ymax = field.geometry.bounds
    else:
        (xmin, ymin), (xmax, ymax) = planned[:, :2].min(axis=0), planned[:, :2].max(axis=0)
    grid = CoverageGrid(Bounds(max(b.xmin, xmin - grow), min(b.xmax, xmax + grow), max(b.ymin, ymin - grow),
                               min(b.ymax, ymax + grow)), cell_m)
    if field is None:
        return grid, None
    X, Y = grid.centres()
    return grid, field.contains(X, Y)


def _figures(report: dict, target) -> dict:
    dep = report.get("deposition", {})
    return {"coverage_rate": report["coverage_rate"], "overlap_ratio": report["overlap_ratio"],
            "uniformity": report["uniformity"], "cv": dep.get("cv"), "mean_lpha": dep.get("mean_lpha"),
            "sprayed_outside_m2": report.get("sprayed_outside_m2")}


def _score(path, spray, terrain, aircraft, settings, weather, grid, target):
    # over a cover's field, under wind, passes are counted where their spray lands, as the cover's own
    # evaluation counts them; a plan's corridor keeps the footprint its summary counts
    report, (g, counts, dose, _) = evaluate_irrigation(
        path, terrain, aircraft, settings, mask=target, return_grids=True, weather=weather, spray=spray, grid=grid,
        count_landed=target is not None)
    out = _figures(report, target)
    outside = ~target if target is not None else np.zeros(counts.shape, bool)
    out["sprayed_outside_m2"] = float(np.count_nonzero((counts >= 1) & outside)) * g.cell_m ** 2
    total = float(dose.sum()) if dose is not None else 0.0
    out["mass_outside_share"] = float(dose[outside].sum()) / total if total > 0 else 0.0
    return out


def flown_spray(sims, terrain, aircraft, settings, weather, planned_path, planned_spray, field=None) -> dict:
    """The spray of the flown sorties beside the planned spray (module docstring).

    Parameters
    ----------
    sims : list of Simulation
        Flights of mission files (their ``pump`` column).
    terrain : Terrain
    aircraft : FixedWing
        Swath and airspeed of the deposit.
    settings : IrrigationSettings
        Cell, flow, profile (the swath model is taken as fixed: the sprayer's state decides).
    weather : Weather
        Wind and droplets of the drift, as planned.
    planned_path : ndarray, shape (M, 3)
    planned_spray : ndarray of bool, shape (M,)
        The sprayer on the segment from each planned sample.
    field : Field, optional

    Returns
    -------
    dict
        ``planned`` and ``flown`` figures (coverage, overlap, uniformity, CV, mean deposit,
        area and share of the liquid outside the field) and ``coverage_ratio`` flown / planned.
    """
    settings = replace(settings, swath_model="fixed")
    grid, target = _grid(np.asarray(planned_path), terrain, field, aircraft.swath_m, settings.cell_m)
    planned = _score(np.asarray(planned_path, float), np.asarray(planned_spray, bool), terrain, aircraft, settings,
                     weather, grid, target)
    parts, sprays = [], []
    for sim in sims:
        c = sim.columns
        if "pump" not in c or c["x"].size < 2:
            continue
        step = max(1, int(round(SCORE_STEP_S / max(float(np.median(np.diff(c["time_s"]))), 1e-9))))
        keep = np.zeros(c["x"].size, bool)
        keep[::step] = True
        keep[-1] = True
        keep[1:] |= c["pump"][1:] != c["pump"][:-1]  # every switch kept
        keep[:-1] |= c["pump"][1:] != c["pump"][:-1]
        parts.append(np.column_stack([c["x"], c["y"], c["z"]])[keep])
        sprays.append(c["pump"][keep].astype(bool))
    if not parts:
        return {"planned": planned, "flown": None, "coverage_ratio": None}
    xyz = np.concatenate(parts)
    on = np.concatenate(sprays)
    ends = np.cumsum([len(p) for p in parts])[:-1] - 1
    on[ends] = False  # nothing sprayed between one sortie's touchdown and the next one's launch
    flown = _score(xyz, on, terrain, aircraft, settings, weather, grid, target)
    ratio = flown["coverage_rate"] / planned["coverage_rate"] if planned["coverage_rate"] > 0 else None
    return {"grid": {"bounds_m": [grid.bounds.xmin, grid.bounds.ymin, grid.bounds.xmax, grid.bounds.ymax],
                     "cell_m": grid.cell_m, "target": "field" if field is not None else "planned swath corridor"},
            "planned": planned, "flown": flown, "coverage_ratio": ratio}
