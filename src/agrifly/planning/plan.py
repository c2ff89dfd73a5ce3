"""``plan(spec)``: one flyable path from a mission's start to its end.

:func:`make_problem` turns a :class:`~agrifly.spec.MissionSpec` into the
:class:`~agrifly.planning.problem.PathProblem` an optimiser sees; :func:`plan_batch` solves it
for several seeds at once (:mod:`agrifly.planning.solve`), polishes each best vector and
:func:`finish` turns it into a :class:`~agrifly.planning.result.PlanResult`.  The keyword form
``plan("map1", start, end, pop=..., ...)`` builds the spec first (:func:`plan_spec`).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Sequence

import numpy as np

from ..errors import AgriflyInputError, require_int_at_least, require_keywords
from ..flight.aircraft import FixedWing
from ..flight.feasibility import check_path
from ..flight.geometry import without_repeats
from ..flight.safety import Safety
from ..optimizers import Result, get_algorithm
from ..optimizers.base import Algorithm, Callback, Stopping, stopped
from ..spec import (DEFAULT_ALGORITHM, DEFAULT_GIVE_UP, DEFAULT_ITERS, DEFAULT_NODES, DEFAULT_PATIENCE, DEFAULT_POLISH,
                    DEFAULT_POP, DEFAULT_RESTARTS, DEFAULT_SAMPLES, MissionSpec, Penalty, SearchSettings, Weights)
from ..terrain.base import height_clamped
from ..terrain.presets import PRESET_END, PRESET_START
from ..terrain.site import Site
from .encoding import CURVE_RADIUS_FACTOR, PathEncoding, TerrainFollowingEncoding
from .helix import HelicalEncoding
from .problem import PathProblem
from .result import PlanResult
from .route import (DETOUR_FACTOR, WIDER_READ_FACTOR, EXPANSIONS_PER_SECOND, FIRST_EXPANSIONS, MAX_EXPANSIONS, ROUTE_SLACK_M, Route,
                    RouteEncoding, RouteSearch, least_length_m, search_route)
from .solve import polish, solve

#: The paper's mission on the preset maps (the keyword API's defaults).
DEFAULT_START, DEFAULT_END = PRESET_START, PRESET_END


def make_problem(spec, start=DEFAULT_START, end=DEFAULT_END, *, route: Route | None = None, **keywords) -> PathProblem:
    """The :class:`PathProblem` that :func:`plan` optimises for ``spec``.

    ``spec`` may also be a terrain (a preset name or a Terrain) with the end points and
    :func:`plan_spec`'s keywords.  With ``route`` (found by
    :func:`~agrifly.planning.route.search_route`) the path follows that track
    (:class:`~agrifly.planning.route.RouteEncoding`), sampled as finely as the direct line.
    """
    spec = _as_spec(spec, start, end, keywords, "make_problem")
    s, aircraft = spec.search, spec.flight_aircraft
    hazards = spec.safety.hazards
    options = dict(n_nodes=s.n_nodes, n_samples=s.n_samples,
                   height_bounds=s.height_bounds or (aircraft.spray_agl_min_m, aircraft.spray_agl_max_m),
                   hazards=None if hazards.empty else hazards)
    terrain = spec.site.terrain
    if route is not None:
        direct = float(np.hypot(*(np.subtract(spec.end[:2], spec.start[:2])))) / (s.n_samples - 1)
        options["n_samples"] = RouteEncoding.samples_for(route, direct, s.n_samples)
        encoding = RouteEncoding(terrain, spec.start, spec.end, aircraft=aircraft, route=route, **options)
    elif s.formulation == "paper":
        encoding = PathEncoding(terrain, spec.start, spec.end, **options)
    else:
        kind = HelicalEncoding if s.helices == "always" else TerrainFollowingEncoding
        encoding = kind(terrain, spec.start, spec.end, aircraft=aircraft, **options)
    return PathProblem(encoding=encoding, aircraft=aircraft, weights=s.weights,
                       kinematic_penalty=bool(s.kinematic_penalty), penalty=s.problem_penalty,
                       band_weight=float(s.band_weight))


def finish(spec: MissionSpec, problem: PathProblem, result: Result, attempts: int = 1,
           route_search: RouteSearch | None = None) -> PlanResult:
    """Turn an optimiser :class:`Result` into a :class:`PlanResult`.

    The objective and its terms are those the search scored, over the encoding's samples; the
    path is those samples with exact repeats dropped (a helical encoding's unused helix samples,
    :mod:`~agrifly.planning.helix`), so that the files, the checks and the figures see the path
    as flown."""
    samples = problem.encoding.decode(result.x)
    path = without_repeats(samples)
    terrain = problem.encoding.terrain
    agl = path[:, 2] - height_clamped(terrain, path[:, 0], path[:, 1])
    terms = {k: float(v) for k, v in problem.terms_of_paths(samples).items()}
    return PlanResult(spec=spec, problem=problem, result=result, path=path, agl=agl, terms=terms,
                      objective=float(problem.objective_of_paths(samples)),
                      feasibility=check_path(path, terrain, problem.aircraft, getattr(problem.encoding, "hazards", None)),
                      attempts=attempts, route_search=route_search)


#: The ``algorithm`` of a :func:`straight_plan`'s result (``summary.json``'s transits say it).
STRAIGHT_LINE = "straight line"


def straight_plan(spec: MissionSpec) -> PlanResult | None:
    """The straight line from the spec's start to its end, as a plan: no cross-track offset at any
    node and the lowest height above ground the search may give each, the profile derived and the
    path checked as every searched path's (:class:`~agrifly.planning.encoding.TerrainFollowingEncoding`,
    :func:`finish`).  None for the paper's formulation, whose path is not derived, and for the
    helical encoding (``helices="always"``), whose vector also places circles.

    No path between two points is shorter over the ground; a cover mission's transit flies it where
    it is flyable (:func:`agrifly.mission.transit.best_transit`).  Its result says
    ``algorithm=STRAIGHT_LINE``, one evaluation, no iterations.
    """
    began = time.perf_counter()
    problem = make_problem(spec)
    enc = problem.encoding
    if type(enc) is not TerrainFollowingEncoding:  # the vector below is its layout: offsets, then heights
        return None
    x = np.concatenate([np.zeros(enc.n_nodes), np.full(enc.n_nodes, float(enc.height_bounds[0]))])
    cost = float(problem.evaluate(x[None, :])[0])
    result = Result(algorithm=STRAIGHT_LINE, seed=spec.search.seed, x=x, cost=cost, curve=np.empty(0),
                    evaluations=1, iterations=0, wall_time_s=time.perf_counter() - began)
    return finish(spec, problem, result)


def _as_spec(spec, start, end, keywords: dict, name: str) -> MissionSpec:
    """A spec given, or the keyword form's (``terrain=`` also names the terrain, as it always has)."""
    if "terrain" in keywords:
        spec = keywords.pop("terrain")
    if isinstance(spec, MissionSpec):
        if keywords:
            raise AgriflyInputError(f"{name}(spec) takes no further arguments when given a MissionSpec, got "
                                    f"{', '.join(keywords)}: set them in the spec")
        if spec.cover is not None:  # its field would be dropped without a word
            raise AgriflyInputError(f"this spec is a cover mission (it holds a field): agrifly.cover(spec) flies it, "
                                    f"not {name}()")
        return spec
    require_keywords(name, keywords, plan_spec)
    return plan_spec(spec, start, end, **keywords)


def _algorithm(algorithm) -> Algorithm:
    return algorithm if isinstance(algorithm, Algorithm) else get_algorithm(str(algorithm))


def plan_batch(spec, start=DEFAULT_START, end=DEFAULT_END, *, seeds: Sequence[int] | None = None,
               callback: Callback | None = None, **keywords) -> list[PlanResult]:
    """:func:`plan` for several seeds, advanced together as one ``(runs, pop, dim)`` batch.

    Each seed's plan is identical to ``plan(spec with that seed)`` (unless the time limit
    cuts a search, or :func:`plan` searches its wider read, which this does not).  ``spec`` may be a
    terrain with :func:`plan_spec`'s keywords.  ``seeds`` (default: the spec's own seed) replace the spec's.

    A seed whose path is not flyable is planned again along a track found by the route search
    (:mod:`~agrifly.planning.route`), which may wind and circle anywhere, first with at most
    :data:`~agrifly.planning.route.FIRST_EXPANSIONS`; so is a flyable one that flies more than
    :data:`~agrifly.planning.route.DETOUR_FACTOR` times the least length any path needs
    (:func:`~agrifly.planning.route.least_length_m`) and by more than a circle of the curve
    radius, the shorter flyable path kept; a seed planned along that route and still not flyable is
    planned along a second route, searched keeping :data:`~agrifly.planning.route.ROUTE_SLACK_M`
    inside the margin on its lines out of the start and into the end as well (``end_slack_m``), and
    kept if flyable; with ``helices="auto"`` (the default) a seed still
    not flyable then is planned with the helical encoding (:mod:`~agrifly.planning.helix`),
    from the same seed; and when the first route search stopped at its cap, the route is
    searched once more with up to :data:`~agrifly.planning.route.MAX_EXPANSIONS` for the seeds
    still not flyable or detoured (and again with the slack, as above).  A plan along a route that
    a later stage does not make flyable stays: it says what the route search found.  A search does
    not depend on the seed: it runs once for all
    seeds that need it, its time shared among them.  ``helices="never"``
    (and the paper's formulation) does none of this.  Each result counts every stage's
    evaluations, time and attempts.
    """
    if seeds is not None and "seed" in keywords:
        raise AgriflyInputError("give seed or seeds, not both")
    spec = _as_spec(spec, start, end, keywords, "plan_batch")
    s, callback = spec.search, Stopping.of(callback)
    seeds = [s.seed] if seeds is None else [require_int_at_least("a seed", k, 0) for k in seeds]  # had been (0,)
    if not seeds:
        raise AgriflyInputError("give at least one seed")

    began = time.perf_counter()

    def run(search: SearchSettings, seeds_: list[int], time_limit, earlier=None, found: RouteSearch | None = None,
            ) -> list[PlanResult]:
        return _run(spec, search, seeds_, time_limit, callback, earlier, found)

    def left():
        return None if s.time_limit_s is None else s.time_limit_s - (time.perf_counter() - began)

    def more():  # time left, and not stopped by the caller
        return not stopped(callback) and (left() is None or left() > 0)

    def todo(which) -> list[int]:
        return [k for k, r in enumerate(results) if which(r)]

    def counted(old: PlanResult, new: PlanResult) -> PlanResult:
        """``old`` kept, with the evaluations, time and attempts of the stage that replanned it."""
        return replace(old, attempts=new.attempts, result=replace(old.result, evaluations=new.result.evaluations,
                                                                  wall_time_s=new.result.wall_time_s))

    def routed(most: int, which, end_slack_m: float = 0.0) -> RouteSearch | None:
        """Search a route and plan along it the seeds ``which`` picks; None when it picks none.  With
        ``end_slack_m`` (a second search, for plans along a first route that found no profile over it)
        the earlier plans stay unless the new route's is flyable."""
        ks = todo(which)
        if not ks or not more():
            return None
        cap = most if left() is None else max(1, min(most, int(left() * EXPANSIONS_PER_SECOND)))
        found = search_route(spec.site.terrain, spec.start, spec.end, spec.flight_aircraft, spec.safety.hazards,
                             max_expansions=cap, end_slack_m=end_slack_m)
        if found.route is None:  # its time counts, and the results not flyable say why
            for k in ks:
                r = results[k]
                why = r.route_search if end_slack_m else None if r.feasibility.feasible else found
                results[k] = replace(r, route_search=why, result=replace(
                    r.result, wall_time_s=r.result.wall_time_s + found.seconds / len(ks)))
            return found
        for k, r in zip(ks, run(s, [seeds[k] for k in ks], left(), [results[k] for k in ks], found)):
            old = results[k]
            shorter = r.feasibility.feasible and r.feasibility.length_m < old.feasibility.length_m
            if (old.feasibility.feasible and not shorter) or (end_slack_m and not r.feasibility.feasible):
                r = counted(old, r)  # the detoured plan stays, shorter than the route's; or the first route's
            results[k] = r
        return found

    def along(found: RouteSearch | None):
        """The seeds planned along ``found``'s route and still not flyable."""
        return lambda r: (found is not None and found.route is not None and r.route_search is found
                          and not r.feasibility.feasible)

    def again(stage):
        """Plan the seeds whose path is not yet flyable again in ``stage``; a plan along a searched route
        stays unless the stage's is flyable (it says what the route search found)."""
        ks = todo(lambda r: not r.feasibility.feasible)
        if ks and more():
            for k, r in zip(ks, stage([seeds[k] for k in ks], [results[k] for k in ks])):
                old = results[k]
                on_route = old.route_search is not None and old.route_search.route is not None
                results[k] = counted(old, r) if on_route and not r.feasibility.feasible else r

    results = run(s, seeds, s.time_limit_s)
    if not s.searches_routes or stopped(callback):
        return results
    least = least_length_m(spec.start, spec.end, spec.flight_aircraft)
    circle = 2.0 * math.pi * CURVE_RADIUS_FACTOR * spec.flight_aircraft.r_min_m

    def detoured(r) -> bool:
        length = r.feasibility.length_m
        return length > DETOUR_FACTOR * least and length - least > circle

    # quick: under the ceilings of spraying missions a route is found in 10^2-10^6 expansions; and a flyable
    # plan that flies far more than any path must is planned along a route too, the shorter kept
    first = routed(FIRST_EXPANSIONS, lambda r: not r.feasibility.feasible or detoured(r))
    # a track may arrive along the margin itself, where the derived profile, a metre above it, finds no
    # room: searched again keeping the corridor's slack on the lines out of the start and into the end
    routed(FIRST_EXPANSIONS, along(first), end_slack_m=ROUTE_SLACK_M)
    if s.helices == "auto":  # no circles at stations unless needed: the seeds still not flyable
        again(lambda ks, earlier: run(replace(s, helices="always"), ks, left(), earlier))
    last = first
    if first is not None and first.route is None and not first.exhausted:  # the cap stopped it: in full
        last = routed(MAX_EXPANSIONS, lambda r: not r.feasibility.feasible or detoured(r)) or first
        routed(MAX_EXPANSIONS, along(last), end_slack_m=ROUTE_SLACK_M)
    if last is not None and last.route is None:  # the helical stage's results too say why no route was found
        results = [r if r.feasibility.feasible or r.route_search is not None else replace(r, route_search=last)
                   for r in results]
    return results


def _run(spec: MissionSpec, search: SearchSettings, seeds: list[int], time_limit, callback=None, earlier=None,
         found: RouteSearch | None = None) -> list[PlanResult]:
    """One stage of :func:`plan_batch`: ``spec`` searched with ``search`` for ``seeds`` (along
    ``found``'s route, if given), each best vector polished; ``earlier`` results' evaluations,
    time and attempts counted in."""
    s, callback = spec.search, Stopping.of(callback)
    problem = make_problem(replace(spec, search=search), route=found and found.route)
    solved = solve(problem, _algorithm(s.algorithm), s.pop, s.iters, seeds, restarts=s.restarts,
                   patience=s.patience, time_limit=time_limit, callback=callback, give_up=s.give_up)
    out = []
    for k, (r, attempts) in enumerate(solved):
        r = r if stopped(callback) else polish(problem, r, s.polish)  # a caller's stop stops the polish too
        if earlier:  # the earlier stages count too
            e = earlier[k]
            r = replace(r, evaluations=r.evaluations + e.result.evaluations,
                        wall_time_s=r.wall_time_s + e.result.wall_time_s + (found.seconds / len(seeds) if found else 0.0))
            attempts += e.attempts
        out.append(finish(spec if r.seed == s.seed else replace(spec, search=replace(s, seed=int(r.seed))),
                          problem, r, attempts, found))
    return out


def plan_arriving(spec: MissionSpec, heading: float, *, callback: Callback | None = None) -> PlanResult | None:
    """The plan of ``spec`` along a route searched to arrive at the end on ``heading`` (rad,
    counter-clockwise from +x, to the nearest degree: :func:`~agrifly.planning.route.search_route`'s
    ``end_heading``), for an aircraft that flies on from the end (a return to launch, a landing ahead).

    As :func:`plan_batch`'s route stages: searched with up to
    :data:`~agrifly.planning.route.MAX_EXPANSIONS` states, first letting the track arrive along the
    margin, then, if the profile over it is not flyable, with :data:`~agrifly.planning.route.ROUTE_SLACK_M`
    kept at the ends; first arriving on a straight primitive (the path's last chord on the heading),
    then on any.  None when no route arrives on that heading; else the first flyable plan, or the
    last plan made, its ``route_search`` saying what was asked.
    """
    return _plan_on_heading(spec, heading, "end", callback)


def plan_departing(spec: MissionSpec, heading: float, *, callback: Callback | None = None) -> PlanResult | None:
    """As :func:`plan_arriving`, along a route searched to leave the start on ``heading``
    (:func:`~agrifly.planning.route.search_route`'s ``start_heading``): for a take-off that must climb
    out on it."""
    return _plan_on_heading(spec, heading, "start", callback)


def plan_between(spec: MissionSpec, leave_on, arrive_on, *, callback: Callback | None = None) -> PlanResult | None:
    """The plan of ``spec`` along a route that leaves the start on one of the headings ``leave_on`` and
    arrives at the end on one of ``arrive_on`` (rad; each within
    :data:`~agrifly.planning.route.ON_HEADING_DEG`): for a mission whose take-off and landing both pass only
    on some headings.  The end with fewer headings is searched on each of its first two in turn
    (:func:`plan_arriving`'s or :func:`plan_departing`'s search, ``arrive_on`` or ``leave_on`` bounding
    the other end's), the first flyable plan returned, else the last made; None when no route is found."""
    leave_on, arrive_on = [float(h) for h in leave_on], [float(h) for h in arrive_on]
    out = None
    if len(arrive_on) <= len(leave_on):
        tries = [(h, "end", {"leave_on": leave_on}) for h in arrive_on[:2]]
    else:
        tries = [(h, "start", {"arrive_on": arrive_on}) for h in leave_on[:2]]
    for heading, at, other in tries:
        made = _plan_on_heading(spec, heading, at, callback, other)
        out = made or out
        if made is not None and made.feasibility.feasible:
            break
    return out


def _plan_on_heading(spec: MissionSpec, heading: float, at: str, callback, other: dict | None = None):
    out, searched = None, 0.0
    for straight in (True, False):
        for slack in (0.0, ROUTE_SLACK_M):
            asked = ({"end_heading": heading, "arrive_straight": straight} if at == "end" else
                     {"start_heading": heading, "leave_straight": straight})
            asked.update(other or {})
            found = search_route(spec.site.terrain, spec.start, spec.end, spec.flight_aircraft, spec.safety.hazards,
                                 max_expansions=MAX_EXPANSIONS, end_slack_m=slack, **asked)
            searched += found.seconds
            if found.route is None:
                break
            out = _run(spec, spec.search, [spec.search.seed], spec.search.time_limit_s, callback, None, found)[0]
            if out.feasibility.feasible:
                break
        if out is not None and out.feasibility.feasible:
            break
    # every route search made counts in the plan's time
    return out and replace(out, result=replace(out.result, wall_time_s=out.result.wall_time_s + searched))


def plan(spec="map1", start=DEFAULT_START, end=DEFAULT_END, *, callback: Callback | None = None,
         **keywords) -> PlanResult:
    """Plan one flight from the mission's start to its end: :func:`plan_batch` for the spec's seed, and
    where that plan is not flyable and the spec holds a wider read of its DEM (``wider_site``), again
    over that read (within what ``time_limit_s`` leaves), the flyable one kept (``wider_read`` says
    what was done).

    Parameters
    ----------
    spec : MissionSpec, or a preset map's name or a Terrain
        A ready :class:`~agrifly.spec.MissionSpec`; or the terrain, with ``start``, ``end``
        and the keywords of :func:`plan_spec` (the keyword form).
    callback : callable, optional
        Called with the :class:`~agrifly.optimizers.Search` after every iteration;
        returning True stops the plan: the search running then, and no later stage starts.

    Returns
    -------
    PlanResult

    Examples
    --------
    >>> from agrifly import plan
    >>> result = plan("map1", iters=5, pop=10, seed=1)
    >>> result.path.shape
    (100, 3)
    """
    spec, callback = _as_spec(spec, start, end, keywords, "plan"), Stopping.of(callback)
    began = time.perf_counter()
    first = plan_batch(spec, seeds=[spec.search.seed], callback=callback)[0]
    s = spec.search
    if first.feasibility.feasible or spec.wider_site is None or not s.searches_routes or stopped(callback):
        return first
    wider = spec.widened()
    b = wider.site.bounds
    record = {"factor": WIDER_READ_FACTOR, "flyable": False, "bounds_m": [b.xmin, b.ymin, b.xmax, b.ymax]}
    left = None if s.time_limit_s is None else s.time_limit_s - (time.perf_counter() - began)
    if left is not None and left <= 0:
        return replace(first, wider_read={**record, "why_not": "not searched, the time limit spent on the first read"})
    # the route search's walls are the read's edges: searched again over a wider read of the same DEM
    again = plan_batch(wider if left is None else replace(wider, search=replace(s, time_limit_s=left)),
                       seeds=[s.seed], callback=callback)[0]
    if again.feasibility.feasible:  # the wider read's plan, with the search settings asked
        keep, record = replace(again, spec=replace(again.spec, search=s)), {
            **record, "flyable": True, "first_why_not": first.why_not_flyable()}
    else:
        keep, record = first, {**record, "why_not": again.why_not_flyable()}
    return replace(keep, attempts=first.attempts + again.attempts, wider_read=record, result=replace(  # both count
        keep.result, evaluations=first.result.evaluations + again.result.evaluations,
        wall_time_s=first.result.wall_time_s + again.result.wall_time_s))


def plan_spec(terrain="map1", start=DEFAULT_START, end=DEFAULT_END, *, algorithm=DEFAULT_ALGORITHM,
              pop: int = DEFAULT_POP, iters: int = DEFAULT_ITERS, seed: int = 0, formulation: str = "terrain-following",
              restarts: int = DEFAULT_RESTARTS, patience: int | None = DEFAULT_PATIENCE,
              time_limit: float | None = None, polish_evaluations: int = DEFAULT_POLISH,
              give_up: int | None = DEFAULT_GIVE_UP, weights=None, band_weight: float = 0.0,
              kinematic_penalty: bool = True, aircraft: FixedWing | None = None, n_nodes: int = DEFAULT_NODES,
              n_samples: int = DEFAULT_SAMPLES, height_bounds: tuple[float, float] | None = None,
              penalty: Penalty | None = None, geo=None, hazards=None, helices: str = "auto") -> MissionSpec:
    """The :class:`~agrifly.spec.MissionSpec` of the keyword form of :func:`plan`.

    Parameters
    ----------
    terrain : str or Terrain
        A preset name (``"map1"``, ``"map2"``, ``"map3"``) or any
        :class:`~agrifly.terrain.base.Terrain`.
    start, end : (float, float, float)
        Mission end points ``(x, y, z)`` in metres, z above the terrain datum.
        Defaults ``(0, 0, 10)`` and ``(200, 200, 30)`` (the paper's).  Both must lie on
        the map, at least ``aircraft.min_clearance_m`` above the ground.
    algorithm : str or Algorithm
        A registered name (see :func:`agrifly.algorithm_names`), default ``"dbo"``
        (basic DBO: under the terrain-following formulation it is flyable more often
        than MDBO, ``docs/results.md``).
    pop, iters : int
        Population size (>= 2) and iterations per attempt (>= 1); defaults 100 and 25
        (2,600 evaluations, about the paper's 50 x 50).
    seed : int
        Seed of the run's random generator (>= 0).
    formulation : {"terrain-following", "paper"}
        ``"terrain-following"`` (default): the path is derived from the decision
        variables so that it is flyable by construction where the terrain allows
        (:class:`~agrifly.planning.encoding.TerrainFollowingEncoding`), with Deb's
        feasibility-first comparison.  ``"paper"``: the paper's spline through the
        nodes with penalties (what ``agrifly reproduce`` uses for the paper's tables).
    restarts : int
        Further attempts, each from a fresh population, while the best path is not
        flyable (default 4).
    patience : int or None
        Stop once the best path is flyable and has not improved for this many
        iterations (default 10); None runs every iteration.
    time_limit : float, optional
        Wall-clock limit in seconds on the search (restarts included); results then
        depend on the machine's speed only when the limit cuts a search.
    polish_evaluations : int
        Evaluations of a final compass-search polish of the best path
        (:func:`~agrifly.planning.solve.polish`; default 600, 0 for none).
    give_up : int or None
        While restarts remain, restart an attempt that has found nothing flyable by
        this iteration (default 16; None: every attempt runs ``iters``).
    weights : sequence of 4 floats or str, optional
        Eq. 6 weights w1..w4; default ``(0.3, 0.3, 0.65, 1.0)``.
    band_weight : float
        Added cost per second flown outside the spraying band (default 0: Eq. 6 alone;
        :func:`agrifly.planning.problem.band_time`).
    kinematic_penalty : bool
        Penalise turns tighter than R_min and climbs/dives beyond the limits.
    aircraft : FixedWing, optional
        Aircraft parameters; default :class:`FixedWing()`.  Its ``min_clearance_m`` is the
        whole clearance kept (no DEM accuracy or canopy is added in this form).
    n_nodes, n_samples : int
        Control nodes (decision dimension ``2 n_nodes``) and path samples.
    height_bounds : (float, float), optional
        Range of node heights above ground; default the aircraft's spraying band.
    penalty : Penalty, optional
        Size of the constraint penalties.
    geo : GeoReference, optional
        Where the local frame lies on Earth (for geographic outputs). Preset maps
        default to :data:`agrifly.terrain.geo.DEFAULT_ORIGIN`; other terrains have none.
    hazards : agrifly.flight.hazards.Hazards, optional
        No-fly zones to route around, wires and masts to clear, coarse cells' maxima.
        The start and end may not lie inside a zone.
    helices : {"auto", "never", "always"}
        Whether a path not flyable along the offset routes may follow a searched route that
        winds and circles anywhere (:mod:`agrifly.planning.route`) and circle at stations
        (:mod:`agrifly.planning.helix`), as :func:`plan_batch` says (default ``"auto"``);
        ``"never"`` does neither, ``"always"`` offers circles from the first search.
    """
    search = SearchSettings(algorithm=algorithm, pop=pop, iters=iters, seed=seed, formulation=formulation,
                            restarts=restarts, patience=patience, give_up=give_up, time_limit_s=time_limit,
                            polish=polish_evaluations, weights=Weights() if weights is None else Weights.parse(weights),
                            band_weight=band_weight, kinematic_penalty=kinematic_penalty, n_nodes=n_nodes,
                            n_samples=n_samples, height_bounds=height_bounds, penalty=penalty, helices=helices)
    safety = Safety() if hazards is None else Safety(hazards=hazards)
    return MissionSpec(site=Site.of(terrain, geo), aircraft=aircraft or FixedWing(), safety=safety,
                       start=start, end=end, search=search)
