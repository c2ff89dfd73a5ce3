"""The route search (agrifly.planning.route): the track's geometry in closed form, the search on
flat ground and over a height no straight track can make, refusals with their reason, the
encoding along a route, and plans that need one."""

import math

import numpy as np
import pytest

from agrifly import AgriflyInputError, Bounds, GaussianHills, plan
from agrifly.flight.aircraft import FixedWing
from agrifly.flight.feasibility import check_path
from agrifly.flight.geometry import without_repeats
from agrifly.planning.encoding import CURVE_RADIUS_FACTOR
from agrifly.planning.route import (HEADINGS, worst_of_neighbours, ROUTE_GRADIENT_MARGIN_DEG, ROUTE_SLACK_M, Route, RouteEncoding,
                                    find_route, search_route)
from agrifly.terrain.base import GridTerrain

FLAT = GaussianHills(np.zeros((0, 5)), Bounds(-600, 1600, -1100, 1100), name="flat")
#: the paper's aircraft with a 6 deg climb and a ceiling high enough to circle under
AIRCRAFT = FixedWing(max_climb_deg=6.0, max_agl_m=200.0)
START = (0.0, 0.0, 30.0)


def circle(radius=50.0, turns=1):
    piece = 2.0 * math.pi * radius / HEADINGS
    return Route(start=np.zeros(2), heading0=0.0, radius_m=radius, piece_m=piece,
                 turns=np.ones(HEADINGS * turns, dtype=int), tail_turn=1, tail_arc_rad=0.0, tail_straight_m=0.0,
                 expansions=0, seconds=0.0)


def encoding(route, terrain=FLAT, start=START, end=None, aircraft=AIRCRAFT):
    end = end if end is not None else (1000.0, 0.0, 330.0)
    return RouteEncoding(terrain, start, end, aircraft=aircraft, n_nodes=6,
                         n_samples=RouteEncoding.samples_for(route, 10.0, 100),
                         height_bounds=(aircraft.spray_agl_min_m, aircraft.spray_agl_max_m), route=route)


def test_sixteen_left_arcs_are_one_circle_back_to_the_start():
    r = circle(radius=50.0)
    x, y = r.sample(161)
    assert r.length_m == pytest.approx(2 * math.pi * 50.0)
    assert r.turning_deg == pytest.approx(360.0) and r.net_turns == pytest.approx(1.0)
    # every sample on the circle about (0, R) (a left turn from heading +x), the last back at the start
    np.testing.assert_allclose(np.hypot(x, y - 50.0), 50.0, atol=1e-9)
    np.testing.assert_allclose([x[-1], y[-1]], [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose([x[40], y[40]], [50.0, 50.0], atol=1e-9)  # a quarter of the way: a quarter turn


def test_right_turns_count_against_left_ones():
    r = Route(start=np.zeros(2), heading0=0.0, radius_m=50.0, piece_m=2 * math.pi * 50.0 / HEADINGS,
              turns=np.array([1, 1, -1, -1, -1, -1, 0]), tail_turn=-1, tail_arc_rad=math.pi / 2, tail_straight_m=10.0,
              expansions=0, seconds=0.0)
    assert r.net_turns == pytest.approx((2 - 4) / HEADINGS - 0.25)
    assert r.turning_deg == pytest.approx(6 * 22.5 + 90.0)
    assert r.length_m == pytest.approx(7 * r.piece_m + 50.0 * math.pi / 2 + 10.0)


def test_on_flat_ground_the_route_is_the_straight_line():
    route = find_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT)
    assert route is not None
    assert route.length_m == pytest.approx(1000.0, abs=1e-6)
    assert len(route.turns) == 0 and route.tail_arc_rad == pytest.approx(0.0, abs=1e-9)


def test_a_route_from_an_aircraft_already_flying_leaves_on_its_heading():
    # from (0, 0) flying 100 deg (counter-clockwise from +x, between the lattice's 90 and 112.5) to (1000, 0) on
    # flat ground: the shortest way is a right turn at the curve radius, then straight: a Dubins RS path, here
    # found by root-finding the turn after which the straight points at the end (an oracle of its own)
    from scipy.optimize import brentq

    phi, radius = math.radians(100.0), CURVE_RADIUS_FACTOR * AIRCRAFT.r_min_m
    found = search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT, start_heading=phi)
    route = found.route
    assert route is not None and route.heading0 == pytest.approx(phi, abs=1e-12)
    centre = radius * np.array([math.sin(phi), -math.cos(phi)])  # right of the heading

    def after(a):  # position and heading after a right turn through a
        h = phi - a
        return centre + radius * np.array([-math.sin(h), math.cos(h)]), h

    def aim(a):  # cross product of the heading and the way to the end: zero when it points there
        p, h = after(a)
        return math.cos(h) * (0.0 - p[1]) - math.sin(h) * (1000.0 - p[0])

    a = brentq(aim, 0.5, 2.5)
    p, _ = after(a)
    assert route.length_m == pytest.approx(radius * a + math.hypot(1000.0 - p[0], p[1]), abs=1e-6)
    x, y = route.sample(2001)
    assert math.atan2(y[1] - y[0], x[1] - x[0]) == pytest.approx(phi, abs=math.radians(0.5))
    # any of the lattice's headings when none is given: straight to the end
    assert search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT).route.length_m == pytest.approx(1000.0)


def test_a_slope_steeper_than_the_climb_is_climbed_on_a_longer_route_that_passes_every_check():
    # the ground rises 25 % to the east and the ceiling is 120 m above it: straight up the slope the
    # aircraft (6 deg) falls under the margin, so the route must wind across it
    aircraft = FixedWing(max_climb_deg=6.0)
    y, x = np.mgrid[-1100:1101:20.0, -600:1601:20.0]
    ramp = GridTerrain(0.25 * x, origin=(-600.0, -1100.0), cell=20.0, name="ramp")
    start, end = (0.0, 0.0, 60.0), (1000.0, 0.0, 310.0)
    found = search_route(ramp, start, end, aircraft)
    assert found.route is not None and found.why == ""
    least = 250.0 / math.tan(math.radians(aircraft.max_climb_deg - ROUTE_GRADIENT_MARGIN_DEG - 0.5))
    assert found.route.length_m >= least
    assert found.route.radius_m == pytest.approx(CURVE_RADIUS_FACTOR * aircraft.r_min_m)
    enc = encoding(found.route, terrain=ramp, start=start, end=end, aircraft=aircraft)
    path = without_repeats(enc.decode(enc.seed_routes()[0]))
    np.testing.assert_allclose(path[0], start)
    np.testing.assert_allclose(path[-1], end)
    report = check_path(path, ramp, aircraft)
    assert report.feasible, report.problems()


def test_an_end_at_the_bottom_of_a_pit_is_refused_with_its_reason():
    # the ground rises 150 m within 40 m of the end in every direction: no way in keeps the margin
    y, x = np.mgrid[0:81, 0:81] * 20.0
    ground = np.minimum(150.0, 3.75 * np.hypot(x - 1200.0, y - 800.0))
    terrain = GridTerrain(ground, cell=20.0, name="pit")
    found = search_route(terrain, (200.0, 800.0, 220.0), (1200.0, 800.0, 60.0), AIRCRAFT)
    assert found.route is None and found.exhausted
    assert found.why == "every straight way into the end breaks the margin or the ceiling"
    assert found.to_dict()["found"] is False


def test_the_second_search_keeps_the_corridors_slack_on_the_line_into_the_end():
    """An end 1 m above its 5 m margin over flat ground: the first search may arrive along the margin
    (the line descending into the end at the dive limit stays above it), the second keeps
    ROUTE_SLACK_M inside the margin on every sample of that line but the end itself, and finds no
    way in: the line is 1 + s tan(14.25 deg) m above the margin, under 2 m for the first 3.9 m.  An
    end 4 m above the margin is reached by both."""
    start = (0.0, 0.0, 60.0)
    low = (1000.0, 0.0, 6.0)
    assert search_route(FLAT, start, low, AIRCRAFT).route is not None
    strict = search_route(FLAT, start, low, AIRCRAFT, end_slack_m=ROUTE_SLACK_M)
    assert strict.route is None and strict.why == "every straight way into the end breaks the margin or the ceiling"
    assert search_route(FLAT, start, (1000.0, 0.0, 9.0), AIRCRAFT, end_slack_m=ROUTE_SLACK_M).route is not None


def test_a_plan_that_finds_no_route_says_so():
    y, x = np.mgrid[0:81, 0:81] * 20.0
    terrain = GridTerrain(np.minimum(150.0, 3.75 * np.hypot(x - 1200.0, y - 800.0)), cell=20.0, name="pit")
    result = plan(terrain, (200.0, 800.0, 220.0), (1200.0, 800.0, 60.0), aircraft=AIRCRAFT, pop=10, iters=2,
                  restarts=0, polish_evaluations=0)
    assert not result.feasibility.feasible
    assert result.summary()["route"]["found"] is False
    assert result.why_not_flyable().endswith("no winding or circling track was found either: "
                                             "every straight way into the end breaks the margin or the ceiling")


def test_a_plan_without_circles_searches_no_route():
    y, x = np.mgrid[0:81, 0:81] * 20.0
    terrain = GridTerrain(np.minimum(150.0, 3.75 * np.hypot(x - 1200.0, y - 800.0)), cell=20.0, name="pit")
    result = plan(terrain, (200.0, 800.0, 220.0), (1200.0, 800.0, 60.0), aircraft=AIRCRAFT, pop=10, iters=2,
                  restarts=0, polish_evaluations=0, helices="never")
    assert result.route_search is None and "route" not in result.summary()


def test_the_route_encoding_places_heights_along_the_track():
    route = circle(radius=50.0)
    enc = encoding(route, end=(1.0, 0.0, 60.0))
    assert enc.dim == enc.n_nodes == 6
    np.testing.assert_array_equal(enc.lower, np.full(6, AIRCRAFT.spray_agl_min_m))
    nodes = enc.nodes(np.full(6, 20.0))
    assert nodes.shape == (8, 3)
    np.testing.assert_allclose(np.hypot(nodes[1:-1, 0], nodes[1:-1, 1] - 50.0), 50.0, atol=1e-9)  # on the circle
    np.testing.assert_allclose(nodes[1:-1, 2], 20.0)  # flat ground at 0 m: the heights themselves
    assert "along the searched route" in enc.layout
    with pytest.raises(AgriflyInputError, match="dimension 6"):
        enc.decode(np.zeros(5))
    with pytest.raises(AgriflyInputError, match="needs the route"):
        RouteEncoding(FLAT, START, (1000.0, 0.0, 60.0), aircraft=AIRCRAFT)


def test_the_route_samples_match_the_direct_lines_spacing():
    assert RouteEncoding.samples_for(circle(radius=50.0), 10.0, 100) == 100  # 314 m at 10 m: 33, at least 100
    assert RouteEncoding.samples_for(circle(radius=500.0), 10.0, 100) == math.ceil(2 * math.pi * 500 / 10) + 1
    assert RouteEncoding.samples_for(circle(radius=5000.0), 1.0, 100) == 4000


def test_a_route_asked_to_arrive_on_a_heading_is_searched_backwards_with_the_climb_and_dive_exchanged():
    # 80 m up over 1 km of flat ground with a 3 deg climb and a 10 deg dive: flown forwards the track needs
    # at least 80 / tan(3 - 0.75 deg) = 2,036 m of climbing; searched from the end backwards it descends, so
    # the search must dive at the (exchanged) 3 deg: with the limits left as they are it would dive at 10 deg
    # and go straight, a track too short for the climb
    aircraft = FixedWing(max_climb_deg=3.0, max_dive_deg=10.0, max_agl_m=200.0)
    start, end, north = (0.0, 0.0, 30.0), (1000.0, 0.0, 110.0), math.pi / 2
    found = search_route(FLAT, start, end, aircraft, end_heading=north, arrive_straight=True)
    route = found.route
    assert route is not None and route.backwards and found.end_heading == north
    assert found.to_dict()["end_heading_deg"] == 0.0  # compass: north
    least = 80.0 / math.tan(math.radians(3.0 - ROUTE_GRADIENT_MARGIN_DEG - 0.5))
    assert route.length_m >= least
    x, y = route.sample(4001)
    np.testing.assert_allclose([x[0], y[0], x[-1], y[-1]], [0.0, 0.0, 1000.0, 0.0], atol=1e-6)  # as flown
    assert math.atan2(y[-1] - y[-2], x[-1] - x[-2]) == pytest.approx(north, abs=1e-9)  # a straight last piece
    # the net turning as flown: the heading's change along the samples, in turns
    h = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    assert route.net_turns == pytest.approx((h[-1] - h[0]) / (2 * math.pi), abs=0.01)
    enc = encoding(route, start=start, end=end, aircraft=aircraft)
    path = without_repeats(enc.decode(enc.seed_routes()[0]))
    report = check_path(path, FLAT, aircraft)
    assert report.feasible and report.max_climb_deg <= 3.0, report.problems()
    # on an arc into the end, the tangent there is the heading asked
    x, y = search_route(FLAT, start, end, aircraft, end_heading=north).route.sample(40001)
    assert math.atan2(y[-1] - y[-2], x[-1] - x[-2]) == pytest.approx(north, abs=math.radians(0.1))
    with pytest.raises(ValueError, match="a start_heading or an end_heading, not both"):
        search_route(FLAT, start, end, aircraft, start_heading=0.0, end_heading=north)


@pytest.mark.parametrize("shape", [(1, 1), (1, 5), (4, 1), (7, 9)])
def test_the_corridors_worst_of_neighbours_is_scipys_3x3_filter_value_for_value(shape):
    ndimage = pytest.importorskip("scipy.ndimage")
    a = np.random.default_rng(3).normal(size=shape) * 50.0
    a[0, 0] = np.inf  # a wall
    assert np.array_equal(worst_of_neighbours(a, np.maximum), ndimage.maximum_filter(a, size=3, mode="nearest"))
    assert np.array_equal(worst_of_neighbours(a, np.minimum), ndimage.minimum_filter(a, size=3, mode="nearest"))
    tiny = np.array([[1.0, 5.0, 2.0], [0.0, 3.0, 9.0]])  # by hand: each node's 3 x 3 around it, edges repeated
    assert worst_of_neighbours(tiny, np.maximum).tolist() == [[5.0, 9.0, 9.0], [5.0, 9.0, 9.0]]
    assert worst_of_neighbours(tiny, np.minimum).tolist() == [[0.0, 0.0, 2.0], [0.0, 0.0, 2.0]]


def _ends_deg(route) -> tuple[float, float]:
    """The route's first and last headings as flown (deg, counter-clockwise from +x, in [0, 360)); a route
    searched backwards samples as flown too."""
    x, y = route.sample(4001)
    first, last = math.atan2(y[1] - y[0], x[1] - x[0]), math.atan2(y[-1] - y[-2], x[-1] - x[-2])
    return math.degrees(first) % 360.0, math.degrees(last) % 360.0


@pytest.mark.parametrize("fixed", ["start", "end"])
def test_a_route_with_one_ends_heading_fixed_keeps_the_other_within_the_headings_asked(fixed):
    """From (0, 0) to (1000, 0) on flat ground, leaving east and arriving north (or, fixed at the end,
    arriving north and leaving east): both ends on the headings asked, the bounded one within 2.5 deg."""
    from agrifly.planning.route import ON_HEADING_DEG

    east, north = 0.0, math.pi / 2
    asked = ({"start_heading": east, "arrive_on": [north]} if fixed == "start" else
             {"end_heading": north, "leave_on": [east], "arrive_straight": True})
    found = search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT, **asked)
    assert found.route is not None, found.why
    first, last = _ends_deg(found.route)
    tol = 0.5 if fixed == "start" else ON_HEADING_DEG
    assert min(first, 360.0 - first) <= tol + 0.1  # east
    tol = ON_HEADING_DEG if fixed == "start" else 0.5
    assert abs(last - 90.0) <= tol + 0.1  # north
    # without the bound the shortest way arrives heading east: the bound changed the track
    free = search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT, start_heading=east).route
    assert _ends_deg(free)[1] == pytest.approx(0.0, abs=0.5) and free.length_m < found.route.length_m


def test_bounding_both_ends_of_the_same_search_is_refused():
    with pytest.raises(ValueError):
        search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT, end_heading=0.0, arrive_on=[0.0])
    with pytest.raises(ValueError):
        search_route(FLAT, (0.0, 0.0, 60.0), (1000.0, 0.0, 60.0), AIRCRAFT, start_heading=0.0, leave_on=[0.0])
