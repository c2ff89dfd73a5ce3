"""The survey planners agrifly's cover missions are compared with (``benchmarks/cover.py``).

Each builds a mission over the same field as the planner it stands for would, and
returns ``(path (M, 3), spray (M,), phase (M,))`` for :func:`judge`:

* :func:`qgc_survey` — QGroundControl's Survey pattern for a fixed-wing: parallel
  transects at one angle (the one with fewest transects, as a user aligns the grid with
  the field's long side), spaced one swath apart, each extended by a 30 m turnaround
  distance, joined by straight legs between the turnaround points (the autopilot
  flies its own turn), at one altitude above home (QGroundControl's "relative"
  altitude).
* ``qgc_survey(..., terrain_adjust=True)`` — the same with raise-only terrain
  adjustment: every point at least the spray height above the ground under it, as
  QGroundControl's terrain-frame survey raises waypoints (no climb limit applied).
* :func:`flat_boustrophedon` — a ground-vehicle coverage plan as Fields2Cover makes it:
  the angle with fewest swaths (its brute-force swath generator with the swath-count
  objective), boustrophedon order, Dubins turns of the aircraft's R_min in the headland
  (its Dubins curve planner), planned in 2D and flown at one altitude, the field's mean
  ground height plus the spray height.

The sprayer is on along each transect inside the field.  These are re-implementations
of the patterns from the projects' documentation, not the projects' code.
"""

from __future__ import annotations

import math

import numpy as np

from ..flight.feasibility import check_path
from ..terrain.base import height_clamped
from . import dubins
from .direction import math_to_bearing
from .evaluate import evaluate_cover
from .lanes import flown, layout
from .track import SAMPLE_STEP_M, Track, resample_track

QGC_TURNAROUND_M = 30.0


def _fewest_lanes_angle(spec, spacing: float) -> float:
    best = None
    for deg in np.arange(0.0, 180.0, 1.0):
        a = math.radians(deg)
        n = len(layout(spec.cover.field, a, spacing, 0.5 * spacing))
        if best is None or n < best[0]:
            best = (n, a)
    return best[1]


def _boustrophedon(spec, angle: float, spacing: float, lead: float):
    lanes = sorted(layout(spec.cover.field, angle, spacing, 0.5 * spacing),
                   key=lambda ln: (ln.row, ln.a @ [math.cos(angle), math.sin(angle)]))
    return [flown(lanes, i, n % 2 == 0, lead) for n, i in enumerate(range(len(lanes)))], lanes


def _sample(track: Track):
    xy, phase, sprayable, _ = track.arrays()
    # corners (straight joins) must stay corners: keep every vertex, add samples between
    s_new, s_old = resample_track(xy, np.ones(len(xy), bool), SAMPLE_STEP_M)
    seg = np.clip(np.searchsorted(s_old, s_new, side="right") - 1, 0, len(xy) - 2)
    new_xy = np.column_stack([np.interp(s_new, s_old, xy[:, 0]), np.interp(s_new, s_old, xy[:, 1])])
    at = np.isin(s_new, s_old)
    vertex = np.minimum(np.searchsorted(s_old, s_new), len(xy) - 1)
    spray = np.where(at, sprayable[vertex], sprayable[seg] & sprayable[seg + 1])
    return new_xy, phase[seg + 1], spray


def qgc_survey(spec, terrain_adjust: bool = False):
    """QGroundControl-style survey (module docstring)."""
    ac = spec.flight_aircraft
    angle = _fewest_lanes_angle(spec, ac.swath_m)
    legs, _ = _boustrophedon(spec, angle, ac.swath_m, QGC_TURNAROUND_M)
    home = np.asarray(spec.start, float)
    track = Track()
    track.add(np.array([home[:2], legs[0].entry]), "transit")
    for j, leg in enumerate(legs):
        xy = np.array([leg.entry, leg.spray_from, leg.spray_to, leg.exit])
        track.add(xy, "lane", sprayable=np.array([False, True, True, False]))
        if j + 1 < len(legs):
            track.add(np.array([leg.exit, legs[j + 1].entry]), "turn")
    track.add(np.array([legs[-1].exit, home[:2]]), "transit")
    xy, phase, spray = _sample(track)
    ground = height_clamped(spec.site.terrain, xy[:, 0], xy[:, 1])
    home_ground = float(spec.site.terrain.height(*home[:2]))
    z = np.full(len(xy), home_ground + spec.cover.spray_agl_m)
    if terrain_adjust:
        z = np.maximum(z, ground + spec.cover.spray_agl_m)
    z[0] = z[-1] = home[2]
    return np.column_stack([xy, z]), spray, np.array(["transit", "turn", "lane"])[phase], math_to_bearing(angle)


def flat_boustrophedon(spec):
    """Fields2Cover-style flat plan (module docstring)."""
    ac = spec.flight_aircraft
    angle = _fewest_lanes_angle(spec, ac.swath_m)
    legs, _ = _boustrophedon(spec, angle, ac.swath_m, max(0.5 * ac.swath_m, 5.0))
    home = np.asarray(spec.start, float)
    track = Track()
    r = ac.r_min_m * (1.0 + 1e-3)  # R_min itself, clear of the sampled arcs' rounding
    track.add(np.array([home[:2], legs[0].entry]), "transit")
    for j, leg in enumerate(legs):
        xy = np.array([leg.entry, leg.spray_from, leg.spray_to, leg.exit])
        track.add(xy, "lane", sprayable=np.array([False, True, True, False]))
        if j + 1 < len(legs):
            nxt = legs[j + 1]
            _, w, pc = dubins.shortest(leg.exit, leg.heading, nxt.entry, nxt.heading, r)
            track.add(dubins.sample(leg.exit, leg.heading, int(w), pc, r, SAMPLE_STEP_M)[:, :2], "turn")
    track.add(np.array([legs[-1].exit, home[:2]]), "transit")
    xy, phase, spray = _sample(track)
    x0, y0, x1, y1 = spec.cover.field.geometry.bounds
    X, Y = np.meshgrid(np.linspace(x0, x1, 30), np.linspace(y0, y1, 30))
    inside = spec.cover.field.contains(X, Y)
    mean_ground = float(np.mean(height_clamped(spec.site.terrain, X[inside], Y[inside])))
    z = np.full(len(xy), mean_ground + spec.cover.spray_agl_m)
    z[0] = z[-1] = home[2]
    return np.column_stack([xy, z]), spray, np.array(["transit", "turn", "lane"])[phase], math_to_bearing(angle)


def judge(spec, path, spray, phase, counted_width_m: float) -> dict:
    """The comparison figures of one mission: spray counted only inside the spraying band.

    Judged over the field part, from the first lane's entry to the last lane's exit (the
    baselines have no transit planner; agrifly's transits are judged by ``summary.json``).
    Returns coverage within the band, CV and CU of the deposit over the field, spray outside
    the field, flight time, and each constraint's worst value against its limit.
    """
    ac = spec.flight_aircraft
    phase = np.asarray(phase)
    work = np.nonzero(phase != "transit")[0]
    part = slice(int(work[0]), int(work[-1]) + 1)
    path, spray, phase = np.asarray(path)[part], np.asarray(spray)[part], phase[part]
    agl = path[:, 2] - height_clamped(spec.site.terrain, path[:, 0], path[:, 1])
    in_band = ac.in_spray_band(agl)
    effective = np.asarray(spray, bool).copy()
    effective[:-1] &= in_band[:-1] & in_band[1:]
    ev, _ = evaluate_cover(spec, spec.cover.field, path, effective, phase, counted_width_m)
    f = check_path(path, spec.site.terrain, ac)
    return {
        "coverage_in_band": ev["coverage_rate"],
        "cv": ev["deposition"]["cv"],
        "cu": ev["deposition"]["cu"],
        "sprayed_outside_m2": ev["sprayed_outside_m2"],
        "flight_time_s": ev["flight_time_s"],
        "min_clearance_m": f.min_clearance_m,
        "min_turn_radius_m": f.min_turn_radius_m,
        "max_climb_deg": f.max_climb_deg,
        "max_dive_deg": f.max_dive_deg,
        "inside_map": f.inside_map,
        "violations": [name for name, ok in (("clearance", f.clearance_ok), ("turn radius", f.turn_ok),
                                             ("climb", f.climb_ok), ("dive", f.dive_ok),
                                             ("leaves the map", f.inside_map), ("ceiling", f.ceiling_ok)) if not ok],
    }
