"""``cover(spec)``: a whole-field spray mission, stage by stage.

:func:`cover` turns a :class:`~agrifly.spec.MissionSpec` with cover settings into a
:class:`~agrifly.mission.result.CoverResult`: one sampled 3D path with a phase (``transit``,
``lane``, ``turn``) and a sprayer state per sample, its feasibility report and its
evaluation over the field.  The stages, one module each:

1. the field cut at no-fly zones (:mod:`.zones`); the lane spacing (the effective swath,
   :func:`~agrifly.mission.lanes.effective_swath`, or given); under wind, the field moved
   upwind by the drift (:mod:`.wind`);
2. the lane direction (:mod:`.direction`: every 5 degrees, scored by flight time, lane lost
   to the climb/dive limits and spray outside the field);
3. the lanes, their order and the Dubins turns between them (:mod:`.lanes`);
4. the sorties a tank allows (:mod:`.sorties`); transits from home to the first lane and
   from the last lane to the end point or home, planned over the terrain by
   :func:`agrifly.plan`, joined to the lanes by Dubins paths; links around no-fly zones
   (:mod:`.transit`); the horizontal track (:mod:`.track`);
5. each sortie's vertical profile (:func:`~agrifly.mission.sorties.sortie_profile`, the one
   flyable-profile derivation :func:`agrifly.flight.vertical.flyable_profile`): the floor
   is ``ground + spray height`` on lanes, the planned transit altitude on transits, never
   less than the safe floor;
6. the sprayer: on along a lane's piece inside the field while the height above ground
   lies in the spraying band; off in turns, in transit, on the lead past the lane ends,
   and where the climb or dive limit holds the aircraft outside the band (reported as
   unsprayed parts, with the reason);
7. the evaluation over the field (:mod:`.evaluate`).
"""

from __future__ import annotations

import copy
import time
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ..errors import AgriflyInputError, require_keywords
from ..flight.aircraft import FixedWing, segment_times_s
from ..flight.feasibility import combine_reports
from ..flight.safety import Safety
from ..planning.plan import STRAIGHT_LINE
from ..spec import CoverSettings, MissionSpec, SearchSettings
from ..spray.drift import DEFAULT_MAX_WIND, Spectrum, Weather
from ..spray.deposit import flow_for_rate
from ..spray.evaluate import IrrigationSettings
from ..spray.target import Field
from ..terrain.site import Site
from .direction import bearing_to_math, choose_direction, field_widths, fitted_spacing, math_to_bearing, zone_penalty
from .evaluate import evaluate_cover, unsprayed
from .lanes import DepositEdge, count_reason, effective_swath, joins, layout, order_lanes
from .result import CoverResult
from .sorties import Unreachable, every_metre, sortie_profile, split_for_sorties, sprayed_along, tank_seconds
from .track import PHASES, Track, add_legs, resampled, spraying_segments
from .transit import best_transit, transit_summary, zone_links
from .wind import mean_drift, wind_direction
from .zones import cut_at_zones


def cover(spec, field=None, *, callback=None, lanes_of=None, **options) -> CoverResult:
    """Plan and evaluate a whole-field spray mission (module docstring).

    Parameters
    ----------
    spec : MissionSpec, or a Terrain or preset map name
        A ready :class:`~agrifly.spec.MissionSpec` with cover settings; or the terrain, with
        ``field`` and the keywords of :func:`cover_spec` (the keyword form).
    callback : callable, optional
        ``callback(search)`` after every iteration of each transit's search (as
        :func:`agrifly.plan`'s): a progress display.
    lanes_of : CoverResult, optional
        An earlier cover of the same field, terrain, aircraft, safety, weather, lane settings and end points,
        whose lanes, order and direction are flown as they are (a :class:`LanePlan` of its own): a cover flown again on
        other transit headings, or with other room for take-off and landing
        (:func:`~agrifly.flightplan.replan.cover_mission`), skips choosing them again.

    Examples
    --------
    >>> from agrifly import cover
    >>> from agrifly.terrain.presets import hillside
    >>> ground = hillside()
    >>> mission = cover(ground, "350,350;666,350;666,666;350,666", home=(100, 100, 10))  # doctest: +SKIP
    >>> mission.evaluation["coverage_rate"]  # doctest: +SKIP
    1.0
    """
    if not isinstance(spec, MissionSpec):
        require_keywords("cover", options, cover_spec)
        spec = cover_spec(spec, field, **options)
    elif field is not None or options:
        raise AgriflyInputError("cover(spec) takes no further arguments when given a MissionSpec: set them in the spec")
    if spec.cover is None:
        raise AgriflyInputError("cover needs a field: the spec has no cover settings")
    t0 = time.perf_counter()
    c, ac = spec.cover, spec.flight_aircraft
    home, end = np.asarray(spec.start, float), np.asarray(spec.end, float)
    lead = max(0.5 * ac.swath_m, 5.0)
    radius = c.turn_radius_factor * ac.r_min_m
    field_, _ = cut_at_zones(c.field, spec.safety.hazards, radius, lead)  # where lanes have room to turn
    # the job: the field but for the zones and their margin, which no one may spray; the band round them that
    # the lanes leave for their turns counts as not covered (it had been cut from the field judged COMPLETE)
    target, excluded = cut_at_zones(c.field, spec.safety.hazards, 0.0, 0.0)
    eff = effective_swath(ac.swath_m, spec.evaluation.profile, c.cv_limit)
    wanted = c.lane_spacing_m if c.lane_spacing_m is not None else eff
    plan = _lane_plan(spec, field_, wanted, radius, lead, home, end) if lanes_of is None else \
        LanePlan(lanes_of.lane_angle_rad, lanes_of.lanes, lanes_of.legs, lanes_of.spacing_m, lanes_of.direction)
    angle, lanes, legs, spacing, direction = plan.angle, plan.lanes, plan.legs, plan.spacing, copy.deepcopy(plan.direction)
    spec = _flow_for(spec, spacing)
    t_lanes = time.perf_counter()
    ends_s = c.ends_s or 0.0  # the take-off and landing fly part of the endurance outside the path
    if ends_s >= c.usable_s - 1e-6:
        raise AgriflyInputError(f"a sortie's take-off and landing alone fly {ends_s:.1f} s of the {c.usable_s:.1f} s its "
                                f"endurance leaves past the {100 * c.reserve:g} % reserve; a longer endurance, a smaller "
                                "reserve or a lower home would help")
    budget = (c.usable_s - ends_s) * ac.airspeed_mps
    wind_v = spec.weather.wind.velocity if spec.weather.windy else None
    tank_s = tank_seconds(c.tank_l, spec.evaluation.flow_lpm)
    sprayed = sprayed_along(spec, legs, radius, wind_v) if np.isfinite(tank_s) else None
    planned = {}

    def fly(room, sprayed):
        """One split and its planned sorties; per sortie where it begins, its estimated flight (m) and tank (s),
        and how far it flies over the budget (m) and sprays over the tank (s), 0 where it keeps them."""
        # the tank less 1e-4 of it: the estimate's and the planned sortie's samples differ (up to 1e-5 of a tank
        # on flat ground), which would otherwise read as a spill and cost a split and 0.2 % of the tank
        split = split_for_sorties(legs, tank_s * (1.0 - 1e-4), budget, home[:2], joins(legs, radius), sprayed, end[:2],
                                  room)
        done = _sorties(spec, split.groups, lanes, radius, callback, planned)
        # each sortie's segments over the ground once: its flight (in air metres, the budget's) and its spraying
        # seconds (a segment sprays when both its ends are sprayable and in the band; a headwind's lane takes longer)
        times = [segment_times_s(path, ac.airspeed_mps, wind_v) for path, *_ in done[1]]
        flown = [float(t.sum()) * ac.airspeed_mps for t in times]
        spent = [float(t[spraying_segments(sprayable, path[:, 2] - ground, ac)].sum())
                 for t, (path, _, sprayable, ground, _) in zip(times, done[1])]
        return done, [(k, e, u, f - budget if f > budget + 1e-6 else 0.0, x - tank_s if x > tank_s + 1e-9 else 0.0)
                      for k, e, u, f, x in zip(split.starts, split.estimates, split.used, flown, spent)]

    # The split's estimates (straight transits, the lanes' profile flown as one sortie) checked against the
    # planned sorties: a sortie that flew over its budget or sprayed over its tank is kept short by that
    # much more, and the mission split again; the sorties before it stay as they were (the split is greedy).
    # A global scale by the worst sortie's miss had cut every sortie (8 one-lane sorties where 7 fly it).
    try:
        room, bound = {}, lambda: every_metre(legs, spec.air_aircraft, wind_v)  # noqa: E731
        flight_only = lambda room: {k: (r[0], 0.0) for k, r in room.items()}  # noqa: E731  (every_metre never spills)
        spilt, spills = set(), 0  # where sorties that spilt more than 1 % of the tank began; splits that spilt
        for attempt in range(SORTIE_ATTEMPTS):
            done, missed = fly(room, sprayed)
            over, spill = any(m[3] for m in missed), any(m[4] for m in missed)
            if not (over or spill):
                break
            room, spills = _more_room(room, missed, budget, tank_s), spills + spill
            now = {m[0] for m in missed if m[4] > 0.01 * tank_s}
            again, spilt = bool(spilt & now), spilt | now
            # a sortie kept short that spilt again (its own transits' profile sprays far more than the estimate: steep
            # limits whose climbs reach across lanes), room for most of a tank, or the last tries: every sprayable metre
            if spill and (again or spills >= TANK_ATTEMPTS or attempt >= SORTIE_ATTEMPTS - 2
                          or any(r[1] > 0.5 * tank_s for r in room.values())):
                sprayed, room = bound(), flight_only(room)
        else:
            if not over:  # a spill on the last try: every sprayable metre then, which never spills
                done, missed = fly(flight_only(room), bound())
                over = any(m[3] for m in missed)
            if over:
                raise Unreachable(budget + max(m[3] for m in missed), None)
        if any(m[4] for m in missed):  # every_metre is a bound: a bug if it spills
            raise RuntimeError(f"a sortie sprays {max(m[4] for m in missed):.3f} s over its tank after the split")
    except Unreachable as far:
        raise AgriflyInputError(_unreachable(c, ac, far)) from None
    transits, parts, raises, reports, offsets, vertical_factors, t_profile_s = done
    t_sorties = time.perf_counter()
    path = np.concatenate([p[0] for p in parts])
    phase_i = np.concatenate([p[1] for p in parts])
    sprayable = np.concatenate([p[2] for p in parts])
    ground = np.concatenate([p[3] for p in parts])
    sortie = np.concatenate([p[4] for p in parts])
    agl = path[:, 2] - ground
    phase = np.array(PHASES)[phase_i]
    in_band = ac.in_spray_band(agl)
    # the sprayer state of a segment is that of its first sample; no segment joins two sorties
    spray = np.zeros(len(path), bool)
    spray[:-1] = spraying_segments(sprayable, agl, ac) & (sortie[:-1] == sortie[1:])
    t_profile = time.perf_counter()
    runs = unsprayed(spec, path, agl, ground, sprayable, in_band)
    # a pass counts as treating its lane's width only as far as its deposit reaches that far: lanes asked for
    # wider apart than the effective swath (a 200 m field under one lane had read "coverage 1.0000, COMPLETE")
    # count the effective swath's strip each
    evaluation, grids = evaluate_cover(spec, target, path, spray, phase, spacing, sortie, counted_m=min(wanted, eff))
    evaluation["unsprayed_lane_m"] = float(sum(u["length_m"] for u in runs))
    evaluation["excluded_by_zones_m2"] = excluded
    evaluation["no_lanes_near_zones_m2"] = target.area_m2 - field_.area_m2
    t_eval = time.perf_counter()
    return CoverResult(spec=spec, field=target, path=path, agl=agl, phase=phase, spray=spray, sortie=sortie, lane_angle_rad=angle,
                       lanes=lanes, legs=legs, spacing_m=spacing, effective_swath_m=eff, turn_radius_m=radius,
                       feasibility=combine_reports(reports, offsets), sortie_reports=reports, evaluation=evaluation,
                       direction=direction, transits=transits, unsprayed=runs, end_raises=raises,
                       vertical_radius_m=[f * ac.r_min_m for f in vertical_factors],
                       timings_s={"lanes": t_lanes - t0, "transit": t_sorties - t_lanes - t_profile_s,
                                  "profile": t_profile_s + t_profile - t_sorties, "evaluation": t_eval - t_profile,
                                  "total": t_eval - t0},
                       grids=grids)


class LanePlan(NamedTuple):
    """Stages 2 and 3 of a cover (module docstring): the lane direction (rad, the layout's convention), the
    lanes, the legs in their flown order, the spacing as laid (m) and ``summary.json``'s ``lanes.direction``.
    They follow from the field, the terrain, the aircraft, the safety, the weather, the lane settings and the
    ends' places, and from nothing a cover flown again changes (the headings its transits leave and arrive
    on, the room its sorties keep for take-off and landing)."""

    angle: float
    lanes: list
    legs: list
    spacing: float
    direction: dict


def _lane_plan(spec, field_: Field, wanted: float, radius: float, lead: float, home, end) -> LanePlan:
    """The lanes over ``field_`` (cut at the zones), ``wanted`` m apart at most, their direction and order."""
    edge = DepositEdge.of(spec)
    angle, direction = choose_direction(spec, field_, wanted, radius, lead)
    if spec.weather.windy:  # lanes turned and moved upwind only where the drifted deposit says so
        still_angle, shift = angle, mean_drift(spec, field_)
        angle, factor, lanes, direction["wind"] = wind_direction(spec, field_, angle, wanted, shift, radius, lead)
        lanes_field = field_.moved(-factor * shift)
        if angle != still_angle:
            direction.update(chosen_by="wind", bearing_deg=math_to_bearing(angle),
                             why=f"under the wind the drift model scores lanes at {math_to_bearing(angle):.0f} deg "
                                 f"better than the still-air choice ({math_to_bearing(still_angle):.0f} deg): "
                                 + direction["why"])
    else:
        lanes_field, lanes = field_, layout(field_, angle, wanted, edge)
    spacing = fitted_spacing(lanes_field, angle, wanted, edge)
    legs, order_info = order_lanes(lanes, spacing, radius, lead, start_xy=home[:2], end_xy=end[:2],
                                   turn_penalty=zone_penalty(spec, radius), optimise=True)
    direction["skip"] = order_info["skip"]
    direction["order"] = {k: order_info[k] for k in ("order", "turn_length_m", "racetrack_turn_length_m")}
    direction["lane_count"] = [count_reason(w, wanted, edge) for w in field_widths(lanes_field, angle, wanted)]
    return LanePlan(angle, lanes, legs, spacing, direction)


def _flow_for(spec, spacing: float):
    """``spec`` with the flow an application rate asks for over the lanes as laid, ``spacing`` m apart (it had been
    sized for the nominal spacing: lanes fitted 25 m apart to a field sprayed 11.5 L/ha for the 10 asked, a review of
    2026-12-25), refused beyond the pump's largest flow."""
    c, ac = spec.cover, spec.flight_aircraft
    if c.rate_lpha is not None:
        flow = flow_for_rate(c.rate_lpha, ac.airspeed_mps, spacing)
        if spec.evaluation.flow_lpm not in (IrrigationSettings.flow_lpm, flow):  # a flow given beside it had been dropped
            raise AgriflyInputError("give a flow or an application rate, not both: the rate sets the flow")
        spec = replace(spec, evaluation=replace(spec.evaluation, flow_lpm=flow))
    if c.max_flow_lpm is not None and spec.evaluation.flow_lpm > c.max_flow_lpm:
        asked = (f"{c.rate_lpha:g} L/ha over {spacing:.1f} m lanes at {ac.airspeed_mps:g} m/s needs"
                 if c.rate_lpha is not None else "the flow asked for is")
        raise AgriflyInputError(f"{asked} {spec.evaluation.flow_lpm:.1f} L/min, more than the pump's "
                                f"{c.max_flow_lpm:g} L/min; a lower rate, narrower lanes or a slower aircraft would help")
    return spec


#: Splits tried before a mission whose planned transits keep a sortie over its usable endurance is refused: each
#: split keeps the sorties before the first that missed and that one shorter, so a mission whose sorties' transits
#: each outrun their estimates takes about one split per such sortie (a 6 ha field at 1.85 min: 7 splits).
SORTIE_ATTEMPTS = 30
#: Splits whose sorties spilt before the tank is spent on every sprayable metre (each takes a whole mission's profiles).
TANK_ATTEMPTS = 4


class _Sortie(NamedTuple):
    """One sortie flown by :func:`_sorties`: its transit record, horizontal track ``xy`` ``(M, 2)`` with
    phases, sprayable flags and ground, the derived path ``(M, 3)``, its end raises, feasibility report and
    vertical rounding factor, the seconds its profile took, and whether a transit flies a straight line."""

    record: dict
    xy: np.ndarray
    phase_i: np.ndarray
    sprayable: np.ndarray
    ground: np.ndarray
    path: np.ndarray
    raise_m: tuple
    report: object
    factor: float
    profile_s: float
    straight: bool


def _sorties(spec, groups, lanes, radius: float, callback, planned: dict):
    """Stages 4-5 for the sorties ``groups``: each one's transits, track and vertical profile.

    ``planned`` keeps the transits and sorties planned by earlier splits of the same mission (a transit
    is a function of its lane end, its other end and its seed, a sortie of its legs, its index and whether
    it is the last), so that a re-split plans only what changed.  A sortie whose transits fly straight lines (:func:`best_transit`) and
    whose whole profile is then not flyable (the straight line's own checks pass, but its join with
    the lanes may ask a climb or a curve the limits refuse) is flown again with searched transits,
    and that one kept where it is flyable.  Returns the transit records, per sortie ``(path (M, 3),
    phase index, sprayable, ground, sortie index)``, the end raises, feasibility reports,
    along-track offsets, vertical rounding factors and the seconds spent deriving profiles.
    """
    c, terrain, seed = spec.cover, spec.site.terrain, spec.search.seed
    home, end = np.asarray(spec.start, float), np.asarray(spec.end, float)
    leave, land = (None if h is None else bearing_to_math(h) for h in (c.take_off_heading_deg, c.landing_heading_deg))

    def transit(leg, other, k: int, arrive: bool, straight: bool, heading):
        point = leg.entry if arrive else leg.exit
        straight = straight or heading is not None  # a transit on a heading is its straight line, searched or not
        key = (arrive, *np.round(point, 9), round(leg.heading, 12), *np.round(other, 9), k, straight, heading)
        if key not in planned:
            planned[key] = best_transit(spec, leg, other, radius, k, arrive=arrive, callback=callback,
                                        straight=straight, heading=heading)
        return planned[key]

    def flown(k: int, group, straight: bool) -> _Sortie:
        key = ("sortie", k, k == len(groups) - 1, straight, *((g.lane, g.forward, g.heading, *np.round(np.concatenate(
            [g.entry, g.exit, g.spray_from, g.spray_to]), 9)) for g in group))
        if key not in planned:  # a sortie a re-split left as it was (every one before the first it changed)
            planned[key] = flown_anew(k, group, straight)
            derived_s.append(planned[key].profile_s)  # the profiles this split derived (not those it reused)
        return planned[key]

    def flown_anew(k: int, group, straight: bool) -> _Sortie:
        stop = end if k == len(groups) - 1 else home
        p_in, join_in, r_in = transit(group[0], home, seed + 2 * k, True, straight, leave)
        p_out, join_out, r_out = transit(group[-1], stop, seed + 2 * k + 1, False, straight, land)
        links = []
        track = Track()
        track.add(p_in[:, :2], "transit", z=p_in[:, 2])
        track.add(join_in, "turn")
        add_legs(track, group, radius, zone_links(spec, lanes, radius, seed + 1000 * (k + 1), links, callback))
        track.add(join_out, "turn")
        track.add(p_out[:, :2], "transit", z=p_out[:, 2])
        record = {"sortie": k, "to_field": transit_summary(r_in), "from_field": transit_summary(r_out),
                  "around_zones": links}
        xy, phase_i, sprayable, target, ground = resampled(track, terrain, c.spray_agl_m)
        began = time.perf_counter()
        piece, up, rep, factor = sortie_profile(spec, xy, ground, target)
        return _Sortie(record, xy, phase_i, sprayable, ground, piece, up, rep, factor, time.perf_counter() - began,
                       STRAIGHT_LINE in (r_in.result.algorithm, r_out.result.algorithm))

    transits, reports, offsets, along, parts, raises, factors, derived_s = [], [], [], 0.0, [], [], [], []
    for k, group in enumerate(groups):
        tried = [flown(k, group, straight=True)]
        if not tried[0].report.feasible and tried[0].straight:
            tried.append(flown(k, group, straight=False))
        got = tried[-1] if tried[-1].report.feasible else tried[0]
        transits.append(got.record)
        raises.append(got.raise_m)
        reports.append(got.report)
        factors.append(got.factor)
        offsets.append(along)
        along += float(np.hypot(*np.diff(got.xy, axis=0).T).sum())
        parts.append((got.path, got.phase_i, got.sprayable, got.ground, np.full(len(got.xy), k, dtype=np.int32)))
    return transits, parts, raises, reports, offsets, factors, sum(derived_s)


def _more_room(room: dict, missed: list, budget_m: float, tank_s: float) -> dict:
    """``room`` (by where a sortie begins: flight m and tank s kept back from ``budget_m`` and ``tank_s``) grown
    where a planned sortie missed: ``missed`` holds per sortie where it began, its estimated flight (m) and tank
    (s), and how far its planned flight went over the budget and sprayed over the tank (0 where it kept them).
    Such a sortie is estimated that much shorter than it was, and a hair (1 m, 0.2 % of the tank) so that
    rounding does not make the same miss again: measured from its estimate, not from the budget, so that a
    sortie its tank had cut is kept shorter by its endurance too (room off the budget would not bind until it
    exceeded the sortie's slack)."""
    grown = dict(room)
    for start, estimate, used, over, spill in missed:
        flight, tank = grown.get(start, (0.0, 0.0))
        grown[start] = (max(flight, budget_m - (estimate - over - 1.0)) if over else flight,
                        max(tank, tank_s - (used - spill - 0.002 * tank_s)) if spill else tank)
    return grown


def _unreachable(c: CoverSettings, ac: FixedWing, far: Unreachable) -> str:
    """The one line refusing a field no sortie can reach and return from."""
    need_s, limit_s = far.needed_m / ac.airspeed_mps, c.usable_s - (c.ends_s or 0.0)

    def span(seconds: float) -> str:  # tenths where whole seconds could show the need and the budget equal
        return f"{seconds:.1f} s" if seconds < 120 else f"{seconds / 60:.2f} min"

    what = (f"a sortie that sprays the lane at ({far.lane_xy[0]:.0f}, {far.lane_xy[1]:.0f}) m needs at least"
            if far.lane_xy is not None else "a planned sortie flies")
    subject, nearer = "the field", "a home nearer the field"
    if far.end_xy is not None:  # the last lane's last metre reached from home, but not the end from there
        subject, nearer = f"the end point at ({far.end_xy[0]:.0f}, {far.end_xy[1]:.0f}) m", "an end nearer the field"
        what = (f"a sortie that sprays the last lane's last metre at ({far.lane_xy[0]:.0f}, {far.lane_xy[1]:.0f}) m "
                "and flies on to it needs at least")
    if far.room_m > 0.0:  # the need is the straight estimate and the room kept for the sortie planned from there
        what = (f"{what} {far.needed_m - far.room_m:.0f} m by its straight estimate and the {far.room_m:.0f} m kept "
                "for what the sortie planned from there flew beyond its estimate: about")
    ends = f" and {span(c.ends_s)} of take-off and landing" if c.ends_s else ""
    return (f"{subject} is out of the aircraft's reach: {what} {far.needed_m:.0f} m of flight "
            f"({span(need_s)} at {ac.airspeed_mps:g} m/s), {'just ' * (span(need_s) == span(limit_s))}more than the "
            f"{span(limit_s)} a sortie may fly ({span(c.endurance_s)} endurance less the {100 * c.reserve:g} % reserve"
            f"{ends}); {nearer}, a longer endurance or a smaller reserve would help")


def cover_spec(terrain, field, *, home=None, end=None, aircraft: FixedWing | None = None, spray_agl_m=None,
               lane_spacing_m=None, angle_deg=None, tank_l=None, flow_lpm=None, profile="gaussian", cv_limit=None,
               min_coverage=None, turn_radius_factor=None, endurance_s=None, reserve=None, rate_lpha=None,
               max_flow_lpm=None, cell_m=1.0, algorithm="dbo", seed=0, geo=None, hazards=None, wind=None, spectrum=None,
               max_wind_mps=DEFAULT_MAX_WIND) -> MissionSpec:
    """The :class:`~agrifly.spec.MissionSpec` of the keyword form of :func:`cover`.

    ``terrain`` is a preset name or a Terrain; ``field`` a :class:`~agrifly.spray.target.Field`
    (:func:`agrifly.read_field` reads one from a GeoJSON or KML file), ``"X1,Y1;X2,Y2;..."`` or a
    vertex list (local metres).  ``home`` defaults to ``(0, 0, 10)``
    on the preset maps; ``aircraft.min_clearance_m`` is the whole clearance kept.  The other
    keywords are those of :class:`~agrifly.spec.CoverSettings`, the evaluation's
    (``flow_lpm``, ``profile``, ``cell_m``), the transits' search (``algorithm``, ``seed``)
    and the weather (``wind``, ``spectrum``, ``max_wind_mps``).
    """
    site = Site.of(terrain, geo)
    if flow_lpm is not None and rate_lpha is not None:
        raise AgriflyInputError("give flow_lpm or rate_lpha, not both: the rate sets the flow")
    if field is None:
        raise AgriflyInputError("cover needs a field")
    if not isinstance(field, Field):
        field = Field.from_vertices(field)
    settings = {k: v for k, v in (("spray_agl_m", spray_agl_m), ("cv_limit", cv_limit), ("min_coverage", min_coverage),
                                  ("turn_radius_factor", turn_radius_factor), ("endurance_s", endurance_s),
                                  ("reserve", reserve), ("rate_lpha", rate_lpha), ("max_flow_lpm", max_flow_lpm))
                if v is not None}
    return MissionSpec(
        site=site, aircraft=aircraft or FixedWing(), start=home, end=end,
        safety=Safety() if hazards is None else Safety(hazards=hazards),
        weather=Weather(wind=wind, spectrum=spectrum or Spectrum(), max_wind_mps=max_wind_mps),
        search=SearchSettings(algorithm=algorithm, seed=seed),
        evaluation=IrrigationSettings(cell_m=cell_m, profile=profile, **({} if flow_lpm is None else {"flow_lpm": flow_lpm})),
        cover=CoverSettings(field=field, lane_spacing_m=lane_spacing_m, angle_deg=angle_deg, tank_l=tank_l,
                            **settings))

