"""A finished plan: the path, its terms and feasibility, the search that found it, and its spec."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..flight.feasibility import FeasibilityReport, why_not
from ..optimizers import Result
from ..spec import MissionSpec
from ..spray.evaluate import evaluate_irrigation
from ..terrain.base import Terrain
from ..terrain.geo import geo_summary
from .encoding import TerrainFollowingEncoding
from .helix import HelicalEncoding
from .problem import PathProblem
from .route import RouteSearch


@dataclass(frozen=True)
class PlanResult:
    """A finished plan.

    Attributes
    ----------
    spec : MissionSpec
        What was planned (site, aircraft, safety, weather, end points, search, evaluation).
    problem : PathProblem
        The problem that was optimised (encoding, the aircraft with the whole margin, weights).
    result : Result
        The optimiser's result (best vector, cost, convergence, evaluations, time).
    path : ndarray, shape (M, 3)
        The best path, sampled; ``x, y, z`` in metres, z above the terrain datum.
    agl : ndarray, shape (M,)
        Height above ground of each sample (m).
    terms : dict
        F1..F4 of the best path (Eq. 2-5).
    objective : float
        Eq. 6, ``sum w_i F_i``, without penalties.
    feasibility : FeasibilityReport
    attempts : int
        Searches run for this seed (restarts included).
    route_search : RouteSearch, optional
        The route search (:mod:`~agrifly.planning.route`) when the plan needed one: the track
        the path follows, or why none was found.
    way_home : dict, optional
        For a mission that returns to launch, what
        :func:`~agrifly.flightplan.replan.plan_with_way_home` did where no return passed from the
        heading the first plan arrived on (``summary.json``'s ``way_home``).
    end_headings : dict, optional
        For a mission that takes off from the ground or lands, what
        :func:`~agrifly.flightplan.replan.plan_mission` did where the take-off or the landing failed on
        the heading the first plan left or arrived on (``summary.json``'s ``end_headings``).
    wider_read : dict, optional
        Where the plan over the DEM's default read was not flyable and
        :func:`~agrifly.planning.plan.plan` searched again over a wider one
        (:data:`~agrifly.planning.route.WIDER_READ_FACTOR`): ``flyable`` (whether that plan is, and
        is the one returned), ``bounds_m`` of the read searched again, and ``first_why_not`` (why the
        first plan was not flyable) or ``why_not`` (why the wider read's was not either)
        (``summary.json``'s ``wider_read``).
    """

    spec: MissionSpec
    problem: PathProblem
    result: Result
    path: np.ndarray
    agl: np.ndarray
    terms: dict
    objective: float
    feasibility: FeasibilityReport
    attempts: int = 1
    route_search: RouteSearch | None = None
    way_home: dict | None = None
    wider_read: dict | None = None
    end_headings: dict | None = None

    @property
    def terrain(self) -> Terrain:
        return self.spec.site.terrain

    @property
    def geo(self):
        return self.spec.site.geo

    @property
    def map_name(self) -> str:
        return self.spec.site.name

    @property
    def pop(self) -> int:
        return self.spec.search.pop

    @property
    def iters(self) -> int:
        return self.spec.search.iters

    @cached_property
    def irrigation_grids(self) -> tuple[dict, tuple]:
        """``(report, (grid, counts, dose, target))`` of
        :func:`agrifly.spray.evaluate.evaluate_irrigation` with the spec's evaluation settings
        and weather, computed once."""
        return evaluate_irrigation(self.path, self.terrain, self.problem.aircraft, self.spec.evaluation,
                                   return_grids=True, weather=self.spec.weather)

    @property
    def irrigation(self) -> dict:
        """The irrigation report (the ``irrigation`` of ``summary.json``)."""
        return self.irrigation_grids[0]

    def why_not_flyable(self) -> str:
        """One line saying which constraint fails and where ("" when the plan is flyable)."""
        if self.feasibility.feasible:
            return ""
        enc = self.problem.encoding
        up_start, up_end = (float(v) for v in enc.end_raises(self.result.x)) \
            if isinstance(enc, TerrainFollowingEncoding) else (0.0, 0.0)
        line = why_not(self.feasibility, self.problem.aircraft, up_start, up_end, start="the start", end="the end",
                       route="the best route found", geo=self.geo)
        found = self.route_search
        if found is not None and found.route is None:
            line += f"; no winding or circling track was found either: {found.why}"
        w = self.wider_read
        if w is not None and not w["flyable"]:
            line += f"; nor over a read {w['factor']:g} times as far round the ends: {w['why_not']}"
        return line

    @property
    def length_m(self) -> float:
        """Geometric 3D length of the sampled path (m); equal to F1."""
        return float(self.terms["F1"])

    def summary(self) -> dict:
        """JSON-ready summary (the content of ``summary.json``)."""
        enc = self.problem.encoding
        site = self.spec.site
        b = self.terrain.bounds
        return {
            "map": site.name,
            "dem_file": site.dem_file,
            **({"dem_grid": list(site.dem_grid)} if site.dem_grid else {}),
            "terrain_bounds_m": [b.xmin, b.ymin, b.xmax, b.ymax],
            "algorithm": self.result.algorithm,
            "seed": self.result.seed,
            "pop": self.pop,
            "iters": self.iters,
            "formulation": enc.formulation,
            "attempts": self.attempts,
            "iterations_run": self.result.iterations,
            "stopped_early": self.result.stopped_early,
            "start": enc.start.tolist(),
            "end": enc.end.tolist(),
            "weights": list(self.problem.weights.as_tuple()),
            "band_weight_per_s": self.problem.band_weight,
            "kinematic_penalty": self.problem.kinematic_penalty,
            "objective": self.objective,
            "cost": self.result.cost,
            "penalised": bool(self.result.cost != self.objective),
            "terms": {k: float(v) for k, v in self.terms.items()},
            "length_m": self.length_m,
            "evaluations": self.result.evaluations,
            "wall_time_s": self.result.wall_time_s,
            # the optimiser's best-so-far cost per iteration, then the polish's per poll: ends at "cost"
            "convergence": [float(c) for c in (*self.result.curve, *self.result.polish_curve)],
            "convergence_parts": {"iterations": len(self.result.curve), "polish_polls": len(self.result.polish_curve)},
            "feasibility": {**self.feasibility.to_dict(), "why_not": self.why_not_flyable()},
            "aircraft": self.problem.aircraft.to_dict(),
            "encoding": {
                "n_nodes": enc.n_nodes,
                "n_samples": enc.n_samples,
                "layout": enc.layout,
            },
            "best_vector": self.result.x.tolist(),
            "irrigation": self.irrigation,
            "safety": self.spec.safety.to_dict(self.spec.aircraft),
            "geo": geo_summary(site.geo),
            **({"helices": self.helices} if self.helices is not None else {}),
            **({"route": self.route_search.to_dict()} if self.route_search is not None else {}),
            **({"way_home": self.way_home} if self.way_home is not None else {}),
            **({"wider_read": self.wider_read} if self.wider_read is not None else {}),
            **({"end_headings": self.end_headings} if self.end_headings is not None else {}),
        }

    @cached_property
    def helices(self) -> list[dict] | None:
        """The path's helical climbs and descents (:meth:`HelicalEncoding.helices`); None when the
        mission was planned without them (its routes could give the height)."""
        enc = self.problem.encoding
        return enc.helices(self.result.x) if isinstance(enc, HelicalEncoding) else None
