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

import time

import numpy as np

from ..errors import AgriflyInputError
from ..flight.aircraft import FixedWing
from ..flight.feasibility import combine_reports
from ..flight.safety import Safety
from ..spec import CoverSettings, MissionSpec, SearchSettings
from ..spray.drift import Spectrum, Weather
from ..spray.evaluate import IrrigationSettings
from ..spray.target import Field
from ..terrain.site import Site
from .direction import choose_direction, field_widths, fitted_spacing, math_to_bearing, zone_penalty
from .evaluate import evaluate_cover, unsprayed
from .lanes import DepositEdge, count_reason, effective_swath, layout, order_lanes
from .result import CoverResult
from .sorties import sortie_profile, split_for_tank, tank_capacity_m
from .track import PHASES, Track, add_legs, resampled
from .transit import best_transit, transit_summary, zone_links
from .wind import mean_drift, wind_direction
from .zones import cut_at_zones


def cover(spec, field=None, *, callback=None, **options) -> CoverResult:
    """Plan and evaluate a whole-field spray mission (module docstring).

    Parameters
    ----------
    spec : MissionSpec, or a Terrain or preset map name
        A ready :class:`~agrifly.spec.MissionSpec` with cover settings; or the terrain, with
        ``field`` and the keywords of :func:`cover_spec` (the keyword form).
    callback : callable, optional
        ``callback(search)`` after every iteration of each transit's search (as
        :func:`agrifly.plan`'s): a progress display.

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
        spec = cover_spec(spec, field, **options)
    elif field is not None or options:
        raise TypeError("cover(spec) takes no further arguments when given a MissionSpec")
    if spec.cover is None:
        raise AgriflyInputError("cover needs a field: the spec has no cover settings")
    t0 = time.perf_counter()
    c, ac, terrain = spec.cover, spec.flight_aircraft, spec.site.terrain
    home, end = np.asarray(spec.start, float), np.asarray(spec.end, float)
    lead = max(0.5 * ac.swath_m, 5.0)
    radius = c.turn_radius_factor * ac.r_min_m
    field_, excluded = cut_at_zones(c.field, spec.safety.hazards, radius, lead)
    eff = effective_swath(ac.swath_m, spec.evaluation.profile, c.cv_limit)
    wanted = c.lane_spacing_m if c.lane_spacing_m is not None else eff
    edge = DepositEdge.of(spec)
    angle, direction = choose_direction(spec, field_, wanted, radius, lead)
    if spec.weather.windy:  # lanes turned and moved upwind only where the drifted deposit says so
        still_angle, shift = angle, mean_drift(spec, field_)
        angle, factor, lanes, direction["wind"] = wind_direction(spec, field_, angle, wanted, shift)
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
    direction["lane_count"] = [count_reason(w, wanted, edge) for w in field_widths(lanes_field, angle)]
    t_lanes = time.perf_counter()
    groups = split_for_tank(legs, tank_capacity_m(c.tank_l, spec.evaluation.flow_lpm, ac))
    seed = spec.search.seed
    transits, pieces = [], []
    for k, group in enumerate(groups):
        stop = end if k == len(groups) - 1 else home
        p_in, join_in, r_in = best_transit(spec, group[0], home, radius, seed + 2 * k, arrive=True,
                                              callback=callback)
        p_out, join_out, r_out = best_transit(spec, group[-1], stop, radius, seed + 2 * k + 1, arrive=False,
                                                 callback=callback)
        links = []
        track = Track()
        track.add(p_in[:, :2], "transit", z=p_in[:, 2])
        track.add(join_in, "turn")
        add_legs(track, group, radius, zone_links(spec, lanes, radius, seed + 1000 * (k + 1), links, callback))
        track.add(join_out, "turn")
        track.add(p_out[:, :2], "transit", z=p_out[:, 2])
        transits.append({"sortie": k, "to_field": transit_summary(r_in), "from_field": transit_summary(r_out),
                         "around_zones": links})
        pieces.append(resampled(track, terrain, c.spray_agl_m))
    t_transit = time.perf_counter()
    reports, offsets, along = [], [], 0.0
    parts, raises, vertical_factors = [], [], []
    for k, (xy, phase_i, sprayable, target, ground) in enumerate(pieces):
        piece, up, rep, factor = sortie_profile(spec, xy, ground, target)
        raises.append(up)
        reports.append(rep)
        vertical_factors.append(factor)
        offsets.append(along)
        along += float(np.hypot(*np.diff(xy, axis=0).T).sum())
        parts.append((piece, phase_i, sprayable, ground, np.full(len(xy), k, dtype=np.int32)))
    path = np.concatenate([p[0] for p in parts])
    phase_i = np.concatenate([p[1] for p in parts])
    sprayable = np.concatenate([p[2] for p in parts])
    ground = np.concatenate([p[3] for p in parts])
    sortie = np.concatenate([p[4] for p in parts])
    agl = path[:, 2] - ground
    phase = np.array(PHASES)[phase_i]
    in_band = ac.in_spray_band(agl)
    # the sprayer state of a segment is that of its first sample; a segment sprays when both ends may
    spray = np.zeros(len(path), bool)
    ok = sprayable & in_band
    spray[:-1] = ok[:-1] & ok[1:] & (sortie[:-1] == sortie[1:])
    t_profile = time.perf_counter()
    runs = unsprayed(spec, path, agl, ground, sprayable, in_band)
    evaluation, grids = evaluate_cover(spec, field_, path, spray, phase, wanted, sortie)
    evaluation["unsprayed_lane_m"] = float(sum(u["length_m"] for u in runs))
    evaluation["excluded_by_zones_m2"] = excluded
    t_eval = time.perf_counter()
    return CoverResult(spec=spec, field=field_, path=path, agl=agl, phase=phase, spray=spray, sortie=sortie,
                       lanes=lanes, legs=legs, spacing_m=spacing, effective_swath_m=eff, turn_radius_m=radius,
                       feasibility=combine_reports(reports, offsets), sortie_reports=reports, evaluation=evaluation,
                       direction=direction, transits=transits, unsprayed=runs, end_raises=raises,
                       vertical_radius_m=[f * ac.r_min_m for f in vertical_factors],
                       timings_s={"lanes": t_lanes - t0, "transit": t_transit - t_lanes,
                                  "profile": t_profile - t_transit, "evaluation": t_eval - t_profile,
                                  "total": t_eval - t0},
                       grids=grids)


def cover_spec(terrain, field, *, home=None, end=None, aircraft: FixedWing | None = None, spray_agl_m=None,
               lane_spacing_m=None, angle_deg=None, tank_l=None, flow_lpm=18.0, profile="gaussian", cv_limit=None,
               min_coverage=None, turn_radius_factor=None, cell_m=1.0, algorithm="dbo", seed=0, geo=None, hazards=None, wind=None, spectrum=None,
               max_wind_mps=6.0) -> MissionSpec:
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
    if field is None:
        raise AgriflyInputError("cover needs a field")
    if not isinstance(field, Field):
        field = Field.from_vertices(field)
    settings = {k: v for k, v in (("spray_agl_m", spray_agl_m), ("cv_limit", cv_limit), ("min_coverage", min_coverage),
                                  ("turn_radius_factor", turn_radius_factor)) if v is not None}
    return MissionSpec(
        site=site, aircraft=aircraft or FixedWing(), start=home, end=end,
        safety=Safety() if hazards is None else Safety(hazards=hazards),
        weather=Weather(wind=wind, spectrum=spectrum or Spectrum(), max_wind_mps=max_wind_mps),
        search=SearchSettings(algorithm=algorithm, seed=seed),
        evaluation=IrrigationSettings(cell_m=cell_m, flow_lpm=flow_lpm, profile=profile),
        cover=CoverSettings(field=field, lane_spacing_m=lane_spacing_m, angle_deg=angle_deg, tank_l=tank_l,
                            **settings))

