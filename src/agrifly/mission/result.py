"""A finished cover mission: the flown path with its phases and sprayer, its checks and its evaluation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..flight.feasibility import FeasibilityReport, why_not
from ..spec import MissionSpec
from ..spray.target import Field
from ..terrain.geo import geo_summary
from .evaluate import spray_runs


@dataclass
class CoverResult:
    """A finished cover mission.

    Attributes
    ----------
    spec : MissionSpec
        What was asked for.
    field : Field
        The field the lanes were laid over: the spec's, cut at the no-fly zones.
    path : ndarray, shape (M, 3)
        Samples ``x, y, z`` (m).
    agl : ndarray, shape (M,)
    phase : ndarray of str, shape (M,)
        ``transit``, ``turn`` or ``lane``.
    spray : ndarray of bool, shape (M,)
        Sprayer open on the segment that starts at the sample.
    sortie : ndarray of int, shape (M,)
    lanes : list of Lane
    legs : list of Leg
    spacing_m, effective_swath_m, turn_radius_m : float
    feasibility : FeasibilityReport
        Of the whole mission (all sorties).
    sortie_reports : list of FeasibilityReport
    evaluation, direction : dict
    transits, unsprayed : list of dict
    timings_s : dict
    grids : (CoverageGrid, counts, dose, inside)
    end_raises : list of (float, float)
        Per sortie, how much higher its start and end would have to be for a profile within
        the climb and dive limits.
    vertical_radius_m : list of float
        Per sortie, the rounding radius of its pull-ups and push-overs.
    end_headings : dict, optional
        What :func:`~agrifly.flightplan.replan.cover_mission` tried where a take-off or landing failed on the
        heading the first cover's transits flew (``summary.json``'s ``end_headings``).
    lane_angle_rad : float, optional
        The lanes' direction (rad, the layout's convention): with ``lanes``, ``legs``, ``spacing_m`` and
        ``direction``, what a cover flown again on other headings keeps (``cover(..., lanes_of=this)``).
    """

    spec: MissionSpec
    field: Field
    path: np.ndarray
    agl: np.ndarray
    phase: np.ndarray
    spray: np.ndarray
    sortie: np.ndarray
    lanes: list
    legs: list
    spacing_m: float
    effective_swath_m: float
    turn_radius_m: float
    feasibility: FeasibilityReport
    sortie_reports: list
    evaluation: dict
    direction: dict
    transits: list
    unsprayed: list
    timings_s: dict
    grids: tuple = None
    end_raises: list = None
    vertical_radius_m: list = None
    end_headings: dict | None = None
    lane_angle_rad: float | None = None

    @property
    def terrain(self):
        return self.spec.site.terrain

    @property
    def geo(self):
        return self.spec.site.geo

    def why_not_flyable(self) -> str:
        """One line saying which constraint fails and where ("" when the mission is flyable)."""
        if self.feasibility.feasible:
            return ""
        for k, (up_start, up_end) in enumerate(self.end_raises or []):
            if max(up_start, up_end) > 0.01:
                which = f"sortie {k + 1}: " if len(self.end_raises) > 1 else ""
                return which + why_not(self.feasibility, self.spec.flight_aircraft, up_start, up_end, start="home",
                                       end="the end point", route="this route", geo=self.geo)
        return "; ".join(self.feasibility.problems(self.geo))

    @property
    def complete(self) -> bool:
        """The job is done: the deposit covers at least the spec's ``min_coverage`` of the field."""
        return self.evaluation["coverage_rate"] >= self.spec.cover.min_coverage

    def why_incomplete(self) -> str:
        """One line saying how much of the field is sprayed and what held the rest ("" when complete)."""
        if self.complete:
            return ""
        cr, need = self.evaluation["coverage_rate"], self.spec.cover.min_coverage
        head = f"the deposit covers {100 * cr:.1f} % of the field, below the {100 * need:g} % asked for"
        near = self.evaluation.get("no_lanes_near_zones_m2", 0.0)
        if near > 0.01 * self.field.area_m2:  # the lanes' room to turn round the no-fly zones
            head += (f": {near / 1e4:.2f} ha round the no-fly zones has no lanes, left for their ends and turns "
                     f"({self.turn_radius_m:.1f} m radius)")
        by_cause = {}
        for u in self.unsprayed:
            by_cause.setdefault(u["cause"], []).append(u)
        if not by_cause:
            drift = self.evaluation.get("drift")
            carried = f"; the wind carries {100 * drift['carried_off_share']:.0f} % of the liquid off" if drift else ""
            wide = (f" (the lanes lie {self.spacing_m:.1f} m apart, farther than the {self.effective_swath_m:.1f} m "
                    "effective swath)" if self.spacing_m > self.effective_swath_m + 1e-9 else "")
            if near > 0.01 * self.field.area_m2:
                return f"{head}{carried}"
            return (f"{head}: every lane sprays along its length, but the passes do not reach the field's cells"
                    f"{wide}{carried}")
        cause, runs = max(by_cause.items(), key=lambda kv: sum(u["length_m"] for u in kv[1]))
        length = sum(u["length_m"] for u in runs)
        help_ = {"margin": "a higher spraying band or a smaller margin (a stated DEM accuracy if it is better)",
                 "coarse cells": "a finer DEM, a stated DEM accuracy if it is better, or a higher spraying band",
                 "obstacles": "a lane direction or a field boundary that keeps the lanes off the wire or mast",
                 "climb/dive limits": "lanes along the contours or an aircraft with steeper climb and dive limits"}
        longest = max(runs, key=lambda u: u["length_m"])
        return (f"{head}: {length:.0f} m of lane in {len(runs)} run(s) cannot spray (the longest, "
                f"{longest['length_m']:.0f} m: {longest['why']}); "
                f"would help: {help_[cause]}")

    def spray_pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """Start and end points (K, 2) of each straight run with the sprayer open."""
        return spray_runs(self.path, self.spray, self.phase)

    def summary(self) -> dict:
        """JSON-ready summary (the content of ``summary.json``)."""
        spec, c, ev, site = self.spec, self.spec.cover, self.evaluation, self.spec.site
        b = site.terrain.bounds
        return {
            "command": "cover",
            "map": site.name,
            "dem_file": site.dem_file,
            **({"dem_grid": list(site.dem_grid)} if site.dem_grid else {}),
            "terrain_bounds_m": [b.xmin, b.ymin, b.xmax, b.ymax],
            "field": {"source": self.field.source, "polygons": len(self.field.polygons),
                      "holes": sum(len(p.interiors) for p in self.field.polygons),
                      "area_ha": self.field.area_m2 / 1e4, "bounds_m": list(self.field.geometry.bounds),
                      "rings_m": [np.round(r, 3).tolist() for r in self.field.rings()]},
            "home": [float(v) for v in spec.start],
            "end": [float(v) for v in spec.end],
            "spray_agl_m": c.spray_agl_m,
            "lanes": {"count": len(self.lanes), "spacing_m": self.spacing_m,
                      "ends_m": [[np.round(lane.a, 3).tolist(), np.round(lane.b, 3).tolist()] for lane in self.lanes],
                      "effective_swath_m": self.effective_swath_m,
                      "spacing_from": "given" if c.lane_spacing_m is not None else
                      f"effective swath at CV <= {100 * c.cv_limit:g}% ({spec.evaluation.profile} profile), fitted to "
                      "a whole number of lanes",
                      "turn_radius_m": self.turn_radius_m, "direction": self.direction,
                      "vertical_radius_m": self.vertical_radius_m,
                      "cells": len({lane.cell for lane in self.lanes})},
            "sorties": {"count": int(self.sortie.max()) + 1, "tank_l": c.tank_l, "endurance_s": c.endurance_s,
                        "reserve": c.reserve, "usable_s": None if c.endurance_s is None else c.usable_s,
                        "ends_s": c.ends_s,
                        "rate_lpha": c.rate_lpha, "max_flow_lpm": c.max_flow_lpm, "ferry_time_s": ev["ferry_time_s"]},
            "transit": self.transits,
            "evaluation": ev,
            "unsprayed": self.unsprayed,
            "job": {"coverage_rate": self.evaluation["coverage_rate"], "min_coverage": spec.cover.min_coverage,
                    "complete": self.complete, "why_not": self.why_incomplete()},
            "feasibility": {**self.feasibility.to_dict(), "why_not": self.why_not_flyable()},
            "sortie_feasibility": [r.feasible for r in self.sortie_reports],
            "aircraft": spec.flight_aircraft.to_dict(),
            "sprayer": {"flow_lpm": spec.evaluation.flow_lpm, "profile": spec.evaluation.profile},
            "algorithm": spec.search.algorithm if isinstance(spec.search.algorithm, str) else spec.search.algorithm.name,
            "seed": spec.search.seed,
            "timings_s": self.timings_s,
            "safety": spec.safety.to_dict(spec.aircraft),
            "geo": geo_summary(site.geo),
            **({"end_headings": self.end_headings} if self.end_headings is not None else {}),
        }
