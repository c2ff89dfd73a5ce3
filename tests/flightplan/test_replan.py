"""plan_with_way_home: a mission returning to launch whose plan arrives where no way on keeps the
margin is planned again to arrive on a heading a way home leaves the end on."""

import math
from dataclasses import replace

import numpy as np
import pytest

from agrifly.flightplan import build_flight_plan
from agrifly.flightplan.build import band_spray
from agrifly.flightplan.replan import plan_with_way_home
from agrifly.io.report import way_home_line
from agrifly.planning.encoding import CURVE_RADIUS_FACTOR
from agrifly.planning.plan import plan
from agrifly.spec import FlightPlanSettings, MissionSpec
from agrifly.terrain.base import GridTerrain
from agrifly.terrain.site import Site


def wall_spec(finish="rtl"):
    """A plateau at 300 m ending 20 m east of the end point in a wall 300 m high: arriving east (the way
    from the start), the paper's aircraft (R_min 33 m, 15 deg climb) can neither turn nor climb before it."""
    y, x = np.mgrid[-700:701:20.0, -400:1401:20.0]
    terrain = GridTerrain(np.where(x <= 1000.0, 300.0, 600.0), origin=(-400.0, -700.0), cell=20.0, name="wall")
    return MissionSpec(Site.of(terrain), start=(0.0, 0.0, 330.0), end=(980.0, 0.0, 330.0),
                       flight_plan=FlightPlanSettings(launch="air", finish=finish))


def returns(result):
    fp = build_flight_plan(result.spec, result.path, band_spray(result.spec, result.path))
    return fp, next(c for c in fp.sorties[0].checks if c.name == "return")


def test_an_end_before_a_wall_is_arrived_at_on_a_heading_a_way_home_leaves_on():
    spec = wall_spec()
    first = plan(spec)
    _, check = returns(first)
    assert first.feasibility.feasible and not check.ok  # flyable, but no return leaves the wall
    assert "; nor along a way home searched: " in check.line
    r = plan_with_way_home(spec)
    w = r.way_home
    assert w["found"] and w["end_heading_deg"] in w["with_way_home_deg"] and w["planned_again"] >= 1
    assert w["arrived_deg"] == pytest.approx((90.0 - math.degrees(math.atan2(*(first.path[-1, 1::-1]
                                                                               - first.path[-2, 1::-1])))) % 360.0,
                                             abs=0.1)
    fp, check = returns(r)
    assert r.feasibility.feasible and check.ok and fp.ok, fp.problems()
    np.testing.assert_allclose(r.path[-1], spec.end, atol=1e-9)
    # the last chord on the heading asked; on an arc into the end (the route's last piece may turn), off its
    # tangent by half the angle the chord subtends at the curve radius
    d = r.path[-1, :2] - r.path[-2, :2]
    off = math.degrees(math.asin(float(np.hypot(*d)) / (2.0 * CURVE_RADIUS_FACTOR * spec.flight_aircraft.r_min_m)))
    assert _apart(math.degrees(math.atan2(d[0], d[1])), w["end_heading_deg"]) <= off + 0.1
    assert r.summary()["way_home"] == w and r.summary()["route"]["end_heading_deg"] == w["end_heading_deg"]
    assert r.result.evaluations > first.result.evaluations  # both plans count
    assert way_home_line(w) == (f"way home: no return to launch passed from the {w['arrived_deg']:.0f} deg the first "
                                f"plan arrived on; planned again to arrive on {w['end_heading_deg']:.0f} deg, from "
                                "which one leaves the end")


def test_the_ways_home_are_searched_on_the_lattices_headings_first_then_every_5_deg_between():
    from agrifly.flightplan.replan import _way_home_headings

    arrives = math.radians(30.0)
    deg = [round((math.degrees(h - arrives)) % 360.0, 6) for h in _way_home_headings(arrives)]
    assert deg[:15] == [22.5, 337.5, 45.0, 315.0, 67.5, 292.5, 90.0, 270.0, 112.5, 247.5, 135.0, 225.0, 157.5,
                        202.5, 180.0]  # the lattice's, the least change first
    between = sorted(deg[15:])
    assert between == [5.0 * k for k in range(1, 72) if min((5.0 * k) % 22.5, 22.5 - (5.0 * k) % 22.5) > 2.5]
    assert len(between) == 48 and deg[15:17] == [5.0, 355.0] and len(set(deg)) == len(deg)


def test_a_mission_that_lands_is_planned_as_plan_plans_it():
    spec = wall_spec(finish="land")
    r, first = plan_with_way_home(spec), plan(spec)
    assert r.way_home is None
    np.testing.assert_array_equal(r.path, first.path)


def test_the_report_says_why_no_plan_was_made_again():
    base = {"arrived_deg": 93.7, "headings_tried": 15, "planned_again": 0, "found": False}
    assert way_home_line({**base, "with_way_home_deg": []}) == (
        "way home: no return to launch passed from the 94 deg the first plan arrived on, and none leaves the end on "
        "any of the 15 other headings searched")
    assert way_home_line({**base, "with_way_home_deg": [138.7, 161.2]}) == (
        "way home: no return to launch passed from the 94 deg the first plan arrived on; one leaves the end on 2 of "
        "the 15 other headings searched, but no route of the search arrives on any of them")
    assert way_home_line({**base, "with_way_home_deg": [138.7], "planned_again": 1}).endswith(
        "but no route arriving on the 1 tried gave a flyable plan whose return passes")


def test_the_headings_a_landing_passes_on_are_those_away_from_the_wall():
    """The plateau's end point 30 m up, the wall 20 m east: the paper's aircraft glides at 14.5 deg, 116 m to
    the ground, then floats 108 m (8 s at 0.9 x 15 m/s). Every heading whose glide and float stay west of the
    wall passes; east of north-south, none does."""
    from agrifly.flightplan.ends import passing_headings

    spec = wall_spec(finish="land")
    east = [round(math.degrees(h), 6) for h in passing_headings(spec, "landing")]  # counter-clockwise from east
    reach = 30.0 / math.tan(math.radians(14.5)) + 8.0 * 0.9 * 15.0
    expected = [k * 5.0 for k in range(72) if reach * math.cos(math.radians(k * 5.0)) <= 20.0 - 2.0]
    assert east and set(expected) <= set(east) and 0.0 not in east and all(abs(((a + 180) % 360) - 180) > 80 for a in east)
    assert len(passing_headings(spec, "take-off")) == 72  # the take-off ends at the start, the plateau all round
    assert len(passing_headings(spec, "take-off", 8)) == 8


def test_a_landing_into_a_wall_is_planned_again_to_arrive_on_a_heading_it_passes_on():
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import plan_mission
    from agrifly.io.report import end_headings_line

    spec = wall_spec(finish="land")
    first = plan(spec)
    landing = next(c for c in flight_plan_of(first).sorties[0].checks if c.name == "landing")
    assert first.feasibility.feasible and not landing.ok  # the glide meets the wall
    r = plan_mission(spec)
    e = r.end_headings
    assert e["found"] and e["replanned"] == "landing" and e["failed"] == ["landing"]
    assert e["heading_deg"] in e["landing_headings_deg"] and 1 <= e["planned_again"] <= e["headings_tried"]
    assert r.feasibility.feasible and flight_plan_of(r).ok, flight_plan_of(r).problems()
    chord, off = _chord(r, spec, -1)
    assert _apart(math.degrees(math.atan2(*chord)), e["heading_deg"]) <= off
    assert r.summary()["end_headings"] == e and r.summary()["route"]["end_heading_deg"] == e["heading_deg"]
    assert r.result.evaluations > first.result.evaluations
    assert end_headings_line(e) == ("take-off and landing: the landing failed on the heading the first plan flew; "
                                    f"planned again to arrive on {e['heading_deg']:.0f} deg, where the files pass")


def test_a_take_off_over_a_cliff_is_planned_again_to_leave_on_a_heading_it_passes_on():
    """The plateau ends 90 m west of the start in a cliff 300 m deep: the take-off climbing east to the start
    30 m up (116 m of climb behind it) would begin in the valley, its line far over the 120 m ceiling; one
    climbing west, over the plateau east of the start, passes."""
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import plan_mission

    y, x = np.mgrid[-700:701:20.0, -600:1201:20.0]
    terrain = GridTerrain(np.where(x >= -90.0, 300.0, 0.0), origin=(-600.0, -700.0), cell=20.0, name="edge")
    spec = MissionSpec(Site.of(terrain), start=(0.0, 0.0, 330.0), end=(900.0, 0.0, 330.0),
                       flight_plan=FlightPlanSettings(launch="ground", finish="none"))
    first = plan(spec)
    take_off = next(c for c in flight_plan_of(first).sorties[0].checks if c.name == "take-off")
    assert first.feasibility.feasible and not take_off.ok
    r = plan_mission(spec)
    e = r.end_headings
    assert e["found"] and e["replanned"] == "take-off", e
    assert flight_plan_of(r).ok and r.summary()["route"]["start_heading_deg"] == e["heading_deg"]
    chord, off = _chord(r, spec, 0)
    assert _apart(math.degrees(math.atan2(*chord)), e["heading_deg"]) <= off


def _apart(a: float, b: float) -> float:
    """How far apart two headings (deg) are, the short way round: 0.7 and 355 are 5.7 apart."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _chord(r, spec, at: int):
    """The first (``at=0``) or last chord ``(east, north)`` and how far (deg) off the route's heading there it may
    lie: on an arc into or out of the end, by half the angle the chord subtends at the curve radius."""
    d = r.path[1, :2] - r.path[0, :2] if at == 0 else r.path[-1, :2] - r.path[-2, :2]
    off = math.degrees(math.asin(float(np.hypot(*d)) / (2.0 * CURVE_RADIUS_FACTOR * spec.flight_aircraft.r_min_m)))
    return (d[0], d[1]), off + 0.1


def test_a_plan_whose_files_pass_or_that_searches_no_routes_is_not_planned_again():
    from agrifly.flightplan.replan import plan_mission
    from agrifly.spec import SearchSettings

    spec = MissionSpec(Site.of("map1"))
    r = plan_mission(spec)
    assert r.end_headings is None and np.array_equal(r.path, plan(spec).path)
    never = MissionSpec(wall_spec(finish="land").site, start=(0.0, 0.0, 330.0), end=(980.0, 0.0, 330.0),
                        flight_plan=FlightPlanSettings(launch="air", finish="land"), search=SearchSettings(helices="never"))
    assert plan_mission(never).end_headings is None


def test_the_report_says_why_no_take_off_or_landing_was_planned_again():
    from agrifly.io.report import end_headings_line

    base = {"failed": ["landing", "take-off"], "found": False}
    none = {**base, "headings_tried": 0, "planned_again": 0, "landing_headings_deg": [], "take_off_headings_deg": []}
    assert end_headings_line(none) == ("take-off and landing: the landing and the take-off failed on the heading the "
                                       "first plan flew; the landing passes on 0 of 72 headings; the take-off passes "
                                       "on 0 of 72 headings; no plan made again can pass its landing or take-off, so "
                                       "none was made")
    tried = {**none, "landing_headings_deg": [180.0], "take_off_headings_deg": [10.0, 20.0], "headings_tried": 2,
             "planned_again": 2}
    assert end_headings_line(tried).endswith("the take-off passes on 2 of 72 headings; of the plans made again on "
                                             "them (2), none has mission files that pass")
    assert end_headings_line({**tried, "planned_again": 0}).endswith(
        "no route of the search leaves or arrives on the ones tried")


def test_a_landing_that_passes_on_no_heading_is_not_planned_again():
    """The end 30 m over the top of a cone falling at 20 % all round: on every heading the 14.5 deg glide meets
    the cone 500 m out, where the ground beyond falls far steeper than the 1.85 % the paper's aircraft's flare
    follows (docs/landing-float.md). No plan made again can pass its landing, so none is made."""
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import plan_mission
    from agrifly.io.report import end_headings_line

    y, x = np.mgrid[-1000:1001:10.0, -1600:1001:10.0]
    cone = np.maximum(0.0, 150.0 - 0.2 * np.hypot(x, y))
    terrain = GridTerrain(cone, origin=(-1600.0, -1000.0), cell=10.0, name="cone")
    spec = MissionSpec(Site.of(terrain), start=(-1100.0, 0.0, 30.0), end=(0.0, 0.0, 180.0),
                       flight_plan=FlightPlanSettings(launch="air", finish="land"))
    r = plan_mission(spec)
    e = r.end_headings
    assert r.feasibility.feasible and not flight_plan_of(r).ok
    assert e == {"failed": ["landing"], "headings": 72, "headings_tried": 0, "planned_again": 0, "found": False,
                 "landing_headings_deg": []}
    alone = plan_with_way_home(spec)
    np.testing.assert_array_equal(r.path, alone.path)
    assert r.result.evaluations == alone.result.evaluations  # no plan made again, none counted
    assert end_headings_line(e) == ("take-off and landing: the landing failed on the heading the first plan flew; the "
                                    "landing passes on 0 of 72 headings; no plan made again can pass its landing, so "
                                    "none was made")


# ----- cover_mission: a whole-field mission flown again to land (or take off) on a heading that passes -----

def edge_cover_spec(home=(100.0, 400.0, 10.0), **cover):
    """Flat ground 1.2 x 0.8 km (10 m cells), a 6 ha field east of home, home 100 m from the west edge, 10 m up:
    the transit home arrives heading about west, and the landing's 38 m glide and 108 m float then leave the
    terrain; on a heading within about 43 deg of north or south they stay on it."""
    from dataclasses import replace

    from agrifly.mission import cover_spec

    terrain = GridTerrain(np.zeros((81, 121)), origin=(0.0, 0.0), cell=10.0, name="flat")
    spec = cover_spec(terrain, "500,300;800,300;800,500;500,500", home=home)
    return replace(spec, cover=replace(spec.cover, **cover)) if cover else spec


def last_bearing(path, first=False) -> float:
    a, b = (path[0], path[1]) if first else (path[-2], path[-1])
    return math.degrees(math.atan2(b[0] - a[0], b[1] - a[1])) % 360.0


def test_a_cover_whose_landing_leaves_the_terrain_is_flown_again_landing_on_a_heading_where_it_passes():
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import cover_mission
    from agrifly.io.report import cover_end_headings_line
    from agrifly.mission import cover

    spec = edge_cover_spec()
    first = cover(spec)
    checks = {c.name: c for c in flight_plan_of(first).sorties[0].checks}
    assert first.feasibility.feasible and checks["take-off"].ok and not checks["landing"].ok
    assert "leave the terrain read" in checks["landing"].line
    r = cover_mission(spec)
    e = r.summary()["end_headings"]
    assert e["found"] and e["failed"] == ["landing"] and not any(t["passes"] for t in e["tried"][:-1])
    heading = e["landing_heading_deg"]
    assert heading in e["landing_headings_deg"]  # one of the headings the landing passes on (every 5 deg)
    assert abs(math.sin(math.radians(heading))) <= 100.0 / (108.0 + 38.0) + 0.02  # the float stays on the terrain
    assert r.spec.cover.landing_heading_deg == heading  # the result's spec is what flew: it flies the same again
    assert np.array_equal(cover(r.spec).path, r.path)
    assert last_bearing(r.path) == pytest.approx(heading, abs=1e-6)  # the last chord lies on it
    assert flight_plan_of(r).ok
    # the lanes and their spray are the first cover's; only the way home changed
    assert [(lg.entry.tolist(), lg.exit.tolist()) for lg in r.legs] == [(lg.entry.tolist(), lg.exit.tolist())
                                                                         for lg in first.legs]
    assert r.evaluation["coverage_rate"] == first.evaluation["coverage_rate"]
    assert cover_end_headings_line(e) == ("take-off and landing: the landing failed on the heading the first "
                                          f"transits flew; flown again landing on {heading:.0f} deg, where it passes")
    # a cover whose files pass is returned as it is
    assert cover_mission(edge_cover_spec(landing_heading_deg=heading)).summary().get("end_headings") is None


def test_a_cover_asked_to_leave_and_land_on_headings_flies_its_transits_straight_on_them():
    from agrifly.mission import cover

    r = cover(edge_cover_spec(take_off_heading_deg=10.0, landing_heading_deg=200.0))
    assert last_bearing(r.path, first=True) == pytest.approx(10.0, abs=1e-6)
    assert last_bearing(r.path) == pytest.approx(200.0, abs=1e-6)
    assert [t["to_field"]["algorithm"] for t in r.transits] == [t["from_field"]["algorithm"] for t in r.transits] \
        == ["straight line"]


def test_a_heading_with_no_flyable_straight_transit_is_refused_and_a_heading_must_be_a_number():
    from agrifly import AgriflyInputError
    from agrifly.mission import cover
    from agrifly.mission.transit import HeadingNotFlyable

    # home 30 m from the west edge, landing heading east: the transit would meet the lanes two turn radii
    # (79 m) or more behind home, off the terrain
    with pytest.raises(HeadingNotFlyable, match="no straight transit that arrives at home on 90 deg is flyable"):
        cover(edge_cover_spec(home=(30.0, 400.0, 10.0), landing_heading_deg=90.0))
    with pytest.raises(HeadingNotFlyable, match="no straight transit that leaves home on 270 deg"):
        cover(edge_cover_spec(home=(30.0, 400.0, 10.0), take_off_heading_deg=270.0))
    with pytest.raises(AgriflyInputError, match="take-off heading"):
        edge_cover_spec(take_off_heading_deg=float("nan"))


@pytest.mark.parametrize("record, line", [
    ({"failed": ["landing"], "headings": 72, "tried": [], "found": False, "landing_headings_deg": []},
     "the landing passes on 0 of 72 headings, so no cover was flown again"),
    ({"failed": ["landing", "take-off"], "headings": 72, "found": False, "landing_headings_deg": [0.0, 5.0],
      "take_off_headings_deg": [90.0], "tried": [{"flyable": True, "passes": False}, {"flyable": False, "passes": False}]},
     "the landing passes on 2 of 72 headings; the take-off passes on 1 of 72 headings; of the 2 covers flown again "
     "on them (1 flyable), none has files whose landing and take-off pass")])
def test_the_report_says_why_no_cover_flown_again_was_kept(record, line):
    from agrifly.io.report import cover_end_headings_line

    first = "the " + " and the ".join(record["failed"]) + " failed on the heading the first transits flew; "
    assert cover_end_headings_line(record) == "take-off and landing: " + first + line


def test_a_cover_flown_again_may_split_its_sorties_otherwise_and_one_no_sortie_reaches_is_passed_over():
    """With 146 s of endurance (117 s a sortie, 12 s of it kept for the take-off and landing) the longer transits
    of every heading tried leave a lane no sortie reaches: the first cover stays, each refusal recorded; with
    149 s, 4 sorties become 5 where the landing passes, and the report says so (8 when every sortie's budget was
    scaled by the worst one's miss)."""
    from agrifly.flightplan.replan import cover_mission
    from agrifly.io.report import cover_end_headings_line

    r = cover_mission(edge_cover_spec(endurance_s=146.0))
    e = r.summary()["end_headings"]
    assert not e["found"] and len(e["tried"]) == 4 and r.spec.cover.landing_heading_deg is None
    assert all(t["why"].startswith("the field is out of the aircraft's reach") for t in e["tried"])
    r = cover_mission(edge_cover_spec(endurance_s=149.0))
    e = r.summary()["end_headings"]
    assert e["found"] and (e["first_sorties"], e["sorties"]) == (4, 5) == (4, int(r.sortie.max()) + 1)
    assert cover_end_headings_line(e).endswith("where it passes (5 sorties instead of 4: the transits are longer)")


def test_the_headings_tried_again_go_into_the_wind_before_the_least_turn():
    """A landing arriving east (0 rad) passes on 55-65 and 295-305 deg (counter-clockwise from east) and on
    175-185: still air tries the least turn first (300, then 60, each with both neighbours passing, then the
    reverse); 5 m/s from the north-east (blowing towards the south-west) puts 60 deg (north-north-east, into
    it) first, and 300 deg (south-south-east, 1.3 m/s of it from behind) after it."""
    from agrifly.flightplan.replan import _ordered
    from agrifly.spray.drift import Wind

    path = np.array([[0.0, 0.0, 50.0], [100.0, 0.0, 50.0]])
    step = 2.0 * math.pi / 72
    headings = [k * step for k in (59, 60, 61, 11, 12, 13, 35, 36, 37)]
    deg = lambda hs: [round(math.degrees(h)) for h in hs]  # noqa: E731
    assert deg(_ordered(headings, path, "landing"))[:3] == [300, 60, 180]
    assert deg(_ordered(headings, path, "landing", wind=Wind(5.0, 45.0)))[:3] == [60, 300, 180]
    assert deg(_ordered(headings, path, "landing", apart_deg=30.0, wind=Wind(5.0, 45.0))) == [60, 300, 180]


def test_a_take_off_over_a_cliff_and_a_landing_into_a_wall_are_planned_again_together():
    """The plateau ends 90 m west of the start in a cliff and 20 m east of the end in a wall: flown east, the
    take-off would begin in the valley and the landing run into the wall.  A plan made again for one end
    leaves the other on the heading its route happens to take (on this ground both fail again, every time);
    one route that leaves where the take-off passes and arrives where the landing does passes both."""
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import plan_mission
    from agrifly.io.report import end_headings_line
    from agrifly.planning.route import ON_HEADING_DEG

    y, x = np.mgrid[-700:701:20.0, -600:1401:20.0]
    terrain = GridTerrain(np.where(x < -90.0, 0.0, np.where(x <= 1000.0, 300.0, 600.0)), origin=(-600.0, -700.0),
                          cell=20.0, name="cliff and wall")
    spec = MissionSpec(Site.of(terrain), start=(0.0, 0.0, 330.0), end=(980.0, 0.0, 330.0),
                       flight_plan=FlightPlanSettings(launch="ground", finish="land"))
    first = plan(spec)
    assert first.feasibility.feasible and flight_plan_of(first).failed_checks == {"take-off", "landing"}
    r = plan_mission(spec)
    e = r.end_headings
    assert e["found"] and e["replanned"] == "both" and e["planned_again"] == 1, e
    assert r.feasibility.feasible and flight_plan_of(r).ok, flight_plan_of(r).problems()
    for which in ("take-off", "landing"):  # each end flown within ON_HEADING_DEG of a heading where it passes
        flown, passing = e[f"{which.replace('-', '_')}_flown_deg"], e[f"{which.replace('-', '_')}_headings_deg"]
        assert min(abs((flown - h + 180.0) % 360.0 - 180.0) for h in passing) <= ON_HEADING_DEG + 0.5
    assert end_headings_line(e) == (
        "take-off and landing: the landing and the take-off failed on the heading the first plan flew; planned again "
        f"to leave on {e['take_off_flown_deg']:.0f} deg and arrive on {e['landing_flown_deg']:.0f} deg, where the "
        "files pass")


def test_the_flight_a_sortie_s_ends_add_is_the_longest_take_off_and_landing_that_pass():
    """On the plateau the landing glides 30 / tan(14.5 deg) m and floats 8 s at 0.9 x 15 m/s on every heading
    that passes (the wall refuses the rest); an airborne start adds no take-off, a mission without a landing
    no landing, and a ground launch the climb to the start, 30 m up, at the take-off slope."""
    from agrifly.flightplan.ends import ends_flight_s, take_off_slope_rad

    spec = wall_spec(finish="land")
    glide = 30.0 / math.tan(math.radians(14.5)) + 8.0 * 0.9 * 15.0
    assert ends_flight_s(spec, [spec.end]) == pytest.approx(glide / 15.0, rel=1e-3)
    assert ends_flight_s(wall_spec(finish="none"), [spec.end]) == 0.0
    ground = replace(spec, flight_plan=FlightPlanSettings(launch="ground", finish="none"))
    climb = 30.0 / math.tan(take_off_slope_rad(spec.air_aircraft))
    assert ends_flight_s(ground, [spec.end]) == pytest.approx(climb / 15.0, rel=1e-3)
    both = replace(spec, flight_plan=FlightPlanSettings(launch="ground", finish="land"))
    assert ends_flight_s(both, [spec.end, spec.start], 8) == pytest.approx((climb + glide) / 15.0, rel=1e-3)
