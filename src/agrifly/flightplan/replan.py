"""A plan whose mission files can fly it: ``plan_mission(spec)`` (``plan_with_way_home(spec)``, then the
take-off and the landing).

A mission that returns to launch (``finish="rtl"``) flies on from the path's end.  The plan
(:func:`~agrifly.planning.plan.plan`) knows nothing of that, and on a mountainside its path may
arrive on a heading on which every way on breaks the margin or the ceiling: over a drop deeper
than the ceiling allows, or at a slope steeper than the climb limit, with no room to turn.  Then
no return of :mod:`.returns` passes, though one may leave the end on another heading.  This
module plans such a mission again to arrive on that heading.

It lives here, not in :mod:`agrifly.planning`, because only the flight plan knows which return
the autopilot will fly (:func:`~agrifly.flightplan.build.build_flight_plan`'s chain); the plan
stays the planning stage's own, searched afresh with the heading asked
(:func:`~agrifly.planning.plan.plan_arriving`), never patched.

The same holds for a take-off from the ground and a landing ahead of the end (:mod:`.ends`): each is a
straight line on the heading the path leaves or arrives on, and on a mountainside it may meet the
ground on that heading and clear it on another.  :func:`plan_mission` then plans again to leave or
arrive on a heading where it passes (:func:`~agrifly.planning.plan.plan_departing`,
:func:`~agrifly.planning.plan.plan_arriving`); :func:`cover_mission` flies a whole-field mission again with
its transits leaving home or arriving on such a heading.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from ..errors import AgriflyInputError
from ..flight.geometry import compass_deg
from ..mission import cover
from ..optimizers.base import Stopping, stopped
from ..planning.lattice import HEADINGS
from ..planning.plan import plan, plan_arriving, plan_between, plan_departing
from . import flight_plan_of
from .ends import ends_flight_s, passing_headings, path_heading, tailwind_mps
from .rally import rally_sites
from .loiter import rtl_radius
from .returns import search_way_home, way_home_goal

#: Plans made again along routes arriving on headings with a way home (or for a take-off or landing that
#: passes, for each), at most.
MAX_REPLANS = 4
#: Headings a take-off and a landing are tried on (every 5 deg).
END_HEADINGS = 72
#: A tailwind (m/s) up to which :func:`_ordered` counts a heading as into the wind (a crosswind's share).
CALM_TAILWIND_MPS = 0.5


def _return_ok(result, rally: bool = False) -> tuple[bool, tuple]:
    """Whether a return of ``result``'s flight plan passes (one to a rally point only when ``rally``: the last
    resort, unless no return can circle at home), and its home ``(x, y, z)``."""
    sortie = flight_plan_of(result).sorties[0]
    ok = all(c.ok for c in sortie.checks if c.name == "return") and (rally or sortie.rally is None)
    return ok, sortie.home


def _counted(kept, first, began: float, evaluations: int, **fields):
    """``kept`` (the first plan, or one made again) with ``fields`` set and every search counted: the first
    plan's time and the wall time (s) since ``began`` (the ways home searched, the plans made again, their
    checks), and ``evaluations`` (the first plan's and every plan made again's)."""
    return replace(kept, **fields, result=replace(kept.result, evaluations=evaluations,
                                                  wall_time_s=first.result.wall_time_s + time.perf_counter() - began))


def _turn(a: float, b: float) -> float:
    """The angle (rad, in [0, pi]) between headings ``a`` and ``b``."""
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)


def _ordered(headings: list, path, which: str, apart_deg: float = 0.0, wind=None) -> list:
    """The ``headings`` (rad) a take-off or landing passes on, in the order to try them: those whose
    neighbours (``360 / END_HEADINGS`` deg either side) pass too first (a route may arrive or leave a few
    degrees off the heading asked, on an arc half the angle its chord subtends), then those with no more
    than :data:`CALM_TAILWIND_MPS` of ``wind`` from behind (into the wind, as pilots take off and land and
    as INAV's automatic fixed-wing landing chooses its direction), then the least change from the heading
    ``path`` leaves on (``which="take-off"``) or arrives on; with ``apart_deg``, none within that angle of
    one before it."""
    at = path_heading(path, first=which == "take-off")
    flown = math.atan2(at[1], at[0])
    step = 2.0 * math.pi / END_HEADINGS
    have = {round(h / step) for h in headings}
    inside = lambda h: {(round(h / step) + d) % END_HEADINGS for d in (-1, 1)} <= have  # noqa: E731
    downwind = lambda h: tailwind_mps(wind, (math.cos(h), math.sin(h))) > CALM_TAILWIND_MPS  # noqa: E731
    out = []
    for h in sorted(headings, key=lambda h: (not inside(h), downwind(h), _turn(h, flown))):
        if all(_turn(h, o) >= math.radians(apart_deg) - 1e-9 for o in out):
            out.append(h)
    return out


def plan_with_way_home(spec, *, callback=None):
    """:func:`~agrifly.planning.plan.plan` of ``spec``, with a way home where the mission returns to launch.

    Where ``spec.flight_plan.finish`` is ``"rtl"``, the plan is flyable, and no return of its flight
    plan passes (:mod:`.returns`: ArduPlane's, after a climb on a circle, along the path flown back,
    along a way home searched from the heading the path arrives on), a way home is searched from the
    end (:func:`~.returns.search_way_home`) leaving on each of the route search's
    :data:`~agrifly.planning.lattice.HEADINGS` headings turned to the one the path arrives on, the
    least change of heading first, then every 5 deg between them (:func:`_way_home_headings`); for each
    with a way home (at most :data:`MAX_REPLANS`, half a lattice heading apart at least), the
    mission is planned again along a route arriving on that heading
    (:func:`~agrifly.planning.plan.plan_arriving`), and the first such plan that is flyable with a
    return home that passes is returned (a first plan whose only return that passes flies to a rally
    point, :func:`~.rally.build_rally_return`, is planned again too, and kept where none returns home).
    Where no return can circle at home whatever the path (its loiter circle over a mountainside), the
    ways are searched to the nearest place a rally point's circle fits (:func:`~.rally.rally_sites`),
    and a plan made again whose return to a rally point passes is returned.
    Otherwise (and for the paper's formulation, or ``helices="never"``, which search no routes) the
    first plan is returned as it is, its flight plan saying why no return passes.

    Parameters
    ----------
    spec : MissionSpec
    callback : callable, optional
        As :func:`~agrifly.planning.plan.plan`'s, for every search.

    Returns
    -------
    PlanResult
        The replanned one says so: its ``route_search`` holds the heading asked (``end_heading``,
        ``summary.json``'s ``route.end_heading_deg``).
    """
    callback = Stopping.of(callback)  # a caller's stop stops the plans made again too
    first = plan(spec, callback=callback)
    spec = first.spec  # over the wider read, where the first read's plan was not flyable
    s = spec.search
    if spec.flight_plan.finish != "rtl" or not s.searches_routes or not first.feasibility.feasible or stopped(callback):
        return first
    ok, home = _return_ok(first)
    if ok:
        return first
    files, tried, began, evaluations = spec.for_files(), 0, time.perf_counter(), first.result.evaluations
    target, rally = way_home_goal(files, home), False
    if isinstance(target, str) and spec.flight_plan.autopilot == "ardupilot":
        # no return can circle at home, from any heading: the ways are searched to the nearest rally point's place
        places = rally_sites(files, spec.end, float(home[2]), rtl_radius(files.flight_aircraft))
        if not len(places):
            return first
        target, rally = way_home_goal(files, places[0], float(home[2]), "at the rally point"), True
        if _return_ok(first, rally)[0]:
            return first
    if isinstance(target, str):
        return first  # no way home ends at home, from any heading (the first plan's return says why)
    arrives = path_heading(first.path, first=False)
    arrives = math.atan2(arrives[1], arrives[0])
    record = {"arrived_deg": compass_deg(arrives), "headings_tried": 0, "with_way_home_deg": [], "planned_again": 0,
              "found": False}
    planned: list[float] = []
    for heading in _way_home_headings(arrives):
        way = search_way_home(files, spec.end, target[0], heading)
        record["headings_tried"] += 1
        if way.route is None:
            continue
        record["with_way_home_deg"].append(compass_deg(heading))
        if tried == MAX_REPLANS or any(_turn(heading, h) < math.pi / HEADINGS - 1e-9 for h in planned):
            continue  # the ways home are still counted; plans made again lie half a lattice heading apart at least
        if stopped(callback):
            break
        again = plan_arriving(spec, heading, callback=callback)
        if again is None:  # no route arrives on it: a quick refusal, not counted
            continue
        tried += 1
        planned.append(heading)
        record["planned_again"] = tried
        evaluations += again.result.evaluations
        if again.feasibility.feasible and _return_ok(again, rally)[0]:
            record.update(found=True, end_heading_deg=compass_deg(heading))
            return _counted(again, first, began, evaluations, attempts=again.attempts + first.attempts,
                            way_home=record, wider_read=first.wider_read)
    return _counted(first, first, began, evaluations, way_home=record)


def _way_home_headings(arrives: float) -> list[float]:
    """The headings (rad) :func:`plan_with_way_home` searches a way home on, in order: the route search's
    :data:`~agrifly.planning.lattice.HEADINGS` turned to the one the path ``arrives`` on, the least change
    first; then those every 360 / :data:`END_HEADINGS` deg between them (more than half that step from any
    of the first), the least change first.  An end in a valley may pass an aircraft through it both ways on
    a few degrees only: aerosonde mission 6 of ``benchmarks/ompl_peer.py`` has a way home and a route in on
    90-108 and 270-288 deg, between the lattice's headings turned to its arrival (266.6 and 289.1 deg)."""
    coarse = [arrives + 2.0 * math.pi * k / HEADINGS for k in sorted(range(1, HEADINGS), key=lambda k: min(k, HEADINGS - k))]
    step = 2.0 * math.pi / END_HEADINGS
    fine = [arrives + step * k for k in sorted(range(1, END_HEADINGS), key=lambda k: min(k, END_HEADINGS - k))]
    return coarse + [h for h in fine if min(_turn(h, c) for c in [arrives, *coarse]) > 0.5 * step + 1e-9]


def plan_mission(spec, *, callback=None):
    """:func:`plan_with_way_home` of ``spec``, with a take-off and a landing that pass where it asks for them.

    Where the mission takes off from the ground (``launch="ground"``) or lands (``finish="land"``), the
    plan is flyable and the take-off or the landing of its flight plan fails on the heading the path
    leaves or arrives on, the headings on which it passes are found
    (:func:`~.ends.passing_headings`, every 5 deg: :data:`END_HEADINGS`) and the mission is planned again
    along a route leaving (:func:`~agrifly.planning.plan.plan_departing`) or arriving
    (:func:`~agrifly.planning.plan.plan_arriving`) on each, those whose neighbours pass too first (a route
    may arrive a few degrees off the heading asked), then the least change of heading, at most
    :data:`MAX_REPLANS` plans for each end: the landing's first, then the take-off's (none where a failing
    end passes on no heading: every plan made again would fail it).  Where both fail, first along routes
    that leave on a heading where the take-off passes and arrive on one where the landing does
    (:func:`~agrifly.planning.plan.plan_between`; the first two of each, at most :data:`MAX_REPLANS`
    pairs): a plan made again for one end leaves the other's heading to chance.  The first plan
    made again that is flyable and whose mission files pass every check is returned; otherwise the
    first plan, as it is, its flight plan saying why its files fail.  Either way ``end_headings``
    records what was tried (``summary.json``'s ``end_headings``).  Not for the paper's formulation or
    ``helices="never"``, which search no routes; a search time limit, once spent, stops it.

    Returns
    -------
    PlanResult
    """
    callback = Stopping.of(callback)
    first = plan_with_way_home(spec, callback=callback)
    spec = first.spec
    fp = spec.flight_plan
    if not (fp.launch == "ground" or fp.finish == "land") or not spec.search.searches_routes \
            or not first.feasibility.feasible or stopped(callback):
        return first
    failed = flight_plan_of(first).failed_checks
    failing = [name for name in ("landing", "take-off") if name in failed]
    if not failing:
        return first
    files, limit, began, evaluations = spec.for_files(), spec.search.time_limit_s, time.perf_counter(), \
        first.result.evaluations
    record = {"failed": failing, "headings": END_HEADINGS, "headings_tried": 0, "planned_again": 0, "found": False}
    passing = {which: passing_headings(files, which, END_HEADINGS) for which in failing}
    for which, headings in passing.items():
        record[f"{which.replace('-', '_')}_headings_deg"] = [compass_deg(h) for h in headings]
    if not all(passing.values()):  # an end that passes on no heading fails every plan made again
        return _counted(first, first, began, evaluations, end_headings=record)
    wind = spec.weather.wind
    order = {which: _ordered(passing[which], first.path, which, wind=wind) for which in failing}
    if len(failing) == 2:  # both fail: a plan made again on one end's heading leaves the other's to chance
        again = plan_between(spec, order["take-off"], order["landing"], callback=callback)
        record["headings_tried"] += 1
        if again is not None:
            record["planned_again"] += 1
            evaluations += again.result.evaluations
            if again.feasibility.feasible and flight_plan_of(again).ok:
                flown = {w: path_heading(again.path, first=w == "take-off") for w in ("take-off", "landing")}
                record.update(found=True, replanned="both", **{f"{w.replace('-', '_')}_flown_deg": compass_deg(
                    math.atan2(u[1], u[0])) for w, u in flown.items()})
                return _counted(again, first, began, evaluations, attempts=again.attempts + first.attempts,
                                end_headings=record, wider_read=first.wider_read)
    for which in failing:
        for heading in order[which][:MAX_REPLANS]:
            if stopped(callback) or limit is not None and first.result.wall_time_s + time.perf_counter() - began >= limit:
                break
            make = plan_arriving if which == "landing" else plan_departing
            again = make(spec, heading, callback=callback)
            record["headings_tried"] += 1
            if again is None:  # no route leaves or arrives on it
                continue
            record["planned_again"] += 1
            evaluations += again.result.evaluations
            if again.feasibility.feasible and flight_plan_of(again).ok:
                record.update(found=True, replanned=which, heading_deg=compass_deg(heading))
                return _counted(again, first, began, evaluations, attempts=again.attempts + first.attempts,
                                end_headings=record, wider_read=first.wider_read)
    return _counted(first, first, began, evaluations, end_headings=record)


#: Least angle between two headings :func:`cover_mission` flies again on: a cover's transit on a heading is a
#: straight line, exactly on it, so the next heading tried should differ in what it meets, not by 5 deg.
COVER_HEADINGS_APART_DEG = 30.0


#: Splits made again with the take-off and landing a cover's files measured, where a sortie outlasts its endurance.
ENDS_RESPLITS = 2


def _room_for_ends(spec, result, callback):
    """``(result, its spec, its flight plan or None)``: where a sortie's files fail their endurance check and its
    take-off and landing flew longer than the ``ends_s`` kept for them (its heading lies between those
    :func:`~.ends.ends_flight_s` sampled), the cover split again keeping the longest its files measured, at most
    :data:`ENDS_RESPLITS` times (a split no sortie reaches keeps the one before)."""
    plan = None
    for _ in range(ENDS_RESPLITS):
        if spec.cover.endurance_s is None or stopped(callback):
            break
        plan = flight_plan_of(result)
        checks = [ch for sortie in plan.sorties for ch in sortie.checks if ch.name == "endurance"]
        measured = max((ch.figures["ends_s"] for ch in checks), default=0.0)
        if all(ch.ok for ch in checks) or measured <= (spec.cover.ends_s or 0.0) + 1e-9:
            break
        again = replace(spec, cover=replace(spec.cover, ends_s=measured))
        try:
            result, spec, plan = cover(again, callback=callback, lanes_of=result), again, None  # the same lanes
        except AgriflyInputError:  # no sortie reaches a lane with that much kept
            break
    return result, spec, plan


def cover_mission(spec, *, callback=None):
    """:func:`~agrifly.mission.cover.cover` of ``spec``, with a take-off and a landing that pass where it asks
    for them: :func:`plan_mission`'s rule for a whole-field mission.

    Where the mission takes off from the ground (``launch="ground"``) or lands (``finish="land"``), the
    cover is flyable, its settings leave that heading free, and the take-off or landing of a sortie fails on
    the heading its transit leaves home or arrives on, the headings on which it passes are found
    (:func:`~.ends.passing_headings`: a landing at home and at the end point, on the headings both pass on,
    where the sorties land at both) and the mission is flown again with its transits leaving or arriving
    on one (:class:`~agrifly.spec.CoverSettings`' ``take_off_heading_deg`` and ``landing_heading_deg``: the
    transit's first or last piece a straight line on it), those of :func:`_ordered` first, at least
    :data:`COVER_HEADINGS_APART_DEG` apart, at most :data:`MAX_REPLANS` (a take-off and a landing both
    failing are tried together, the n-th heading of each; a search time limit, once spent, stops it).  A
    cover flown again keeps the first one's lanes and order, but its longer transit may split the sorties
    otherwise (or leave a field no sortie reaches, which is recorded and passed over): of those flyable whose
    take-off and landing pass and whose files fail no check the first one's passed, the first with the first
    one's number of sorties is returned at once, else the one with the fewest sorties, then the shortest
    flight; otherwise the first, as it is.  Either way ``end_headings`` records what was tried
    (``summary.json``'s ``end_headings``).  With an endurance, the sorties are split with room for their
    take-off and landing: ``ends_s`` of :func:`~.ends.ends_flight_s` unless the settings give it, and split
    again with the ends measured where a sortie's files still fail their endurance check (:func:`_room_for_ends`).

    Returns
    -------
    CoverResult
    """
    callback = Stopping.of(callback)
    fp, c = spec.flight_plan, spec.cover
    if c.ends_s is None and c.endurance_s is not None:  # the sorties split with room for their ends
        stops = {tuple(spec.start), tuple(spec.end)}
        spec = replace(spec, cover=replace(c, ends_s=ends_flight_s(spec.for_files(), stops, END_HEADINGS)))
        c = spec.cover
    first, spec, files_plan = _room_for_ends(spec, cover(spec, callback=callback), callback)
    c = spec.cover
    if not (fp.launch == "ground" or fp.finish == "land") or not first.feasibility.feasible or stopped(callback):
        return first
    failed = (files_plan or flight_plan_of(first)).failed_checks
    free = {"take-off": c.take_off_heading_deg is None, "landing": c.landing_heading_deg is None}
    failing = [w for w in ("landing", "take-off") if w in failed and free[w]]
    if not failing:
        return first
    began, files, sorties = time.perf_counter(), spec.for_files(), int(first.sortie.max()) + 1
    stops = [spec.end] + ([spec.start] if sorties > 1 and tuple(spec.end) != tuple(spec.start) else [])
    passing = {w: passing_headings(files, w, END_HEADINGS) if w == "take-off" else  # every landing place's
               sorted(set.intersection(*(set(passing_headings(replace(files, end=tuple(p)), w, END_HEADINGS))
                                         for p in stops)))
               for w in failing}
    record = {"failed": failing, "headings": END_HEADINGS, "tried": [], "found": False,
              **{f"{w.replace('-', '_')}_headings_deg": [compass_deg(h) for h in hs] for w, hs in passing.items()}}
    limit = spec.search.time_limit_s
    kept = None  # ((sorties, flight m), cover, headings asked) of the best cover flown again that passes
    if all(passing.values()):  # an end that passes on no heading fails every cover flown again
        order = {w: _ordered(passing[w], first.path, w, COVER_HEADINGS_APART_DEG, spec.weather.wind) for w in failing}
        for k in range(min(MAX_REPLANS, max(len(o) for o in order.values()))):
            if stopped(callback) or limit is not None and first.timings_s["total"] + time.perf_counter() - began >= limit:
                break
            asked = {f"{w.replace('-', '_')}_heading_deg": compass_deg(o[min(k, len(o) - 1)]) for w, o in order.items()}
            tried = {**asked, "flyable": False, "passes": False}
            record["tried"].append(tried)
            try:
                again = cover(replace(spec, cover=replace(c, **asked)), callback=callback, lanes_of=first)
            except AgriflyInputError as why:  # no straight transit on it; a longer one no sortie split reaches
                tried["why"] = str(why)
                continue
            left = flight_plan_of(again).failed_checks
            tried.update(flyable=again.feasibility.feasible, passes=not (set(failing) & left) and left <= failed,
                         sorties=int(again.sortie.max()) + 1, flight_m=again.evaluation["flight_length_m"])
            if tried["flyable"] and tried["passes"]:
                cost = (tried["sorties"], tried["flight_m"])
                if kept is None or cost < kept[0]:
                    kept = (cost, again, asked)
                if tried["sorties"] == sorties:  # the first's split: no other need be tried
                    break
    if kept is not None:  # the fewest sorties, then the shortest flight
        record.update(found=True, **kept[2], sorties=kept[0][0], first_sorties=sorties)
        return _timed(kept[1], first, began, record)
    return _timed(first, first, began, record)


def _timed(kept, first, began: float, record: dict):
    """``kept`` (the first cover, or one flown again) with ``end_headings`` set and its total time counting
    the first cover's and every check and cover since ``began``."""
    total = first.timings_s["total"] + time.perf_counter() - began
    return replace(kept, end_headings=record, timings_s={**kept.timings_s, "total": total})
