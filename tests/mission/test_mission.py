"""Whole-field cover missions: turns, lane spacing and layout, the mission, its checks."""

import json
import math
import platform

import numpy as np
import pytest

from agrifly import FixedWing
from agrifly.errors import AgriflyInputError
from agrifly.flight.hazards import Hazards, Wire
from agrifly.io.geofiles import read_field
from agrifly.mission import cover, cover_spec, dubins
from agrifly.mission.lanes import Leg, effective_swath, lane_count, layout, order_lanes, overlapped_cv, racetrack
from agrifly.mission.sorties import MIN_PIECE_M, Unreachable, split_for_sorties, start_of
from agrifly.mission.track import resample_track
from agrifly.spray.deposit import CoverageGrid, coverage_counts, deposition, straight_passes
from agrifly.spray.target import Field
from agrifly.terrain.base import Bounds
from agrifly.terrain.presets import hillside

SQUARE = "350,350;666,350;666,666;350,666"  # 316 m x 316 m, 9.99 ha


# --------------------------------------------------------------------------- Dubins


def test_every_dubins_word_reaches_its_goal():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(300):
        p0, p1 = rng.uniform(-80, 80, 2), rng.uniform(-80, 80, 2)
        h0, h1 = rng.uniform(-np.pi, np.pi, 2)
        d = np.hypot(*(p1 - p0)) / 25.0
        phi = math.atan2(*(p1 - p0)[::-1])
        t, p, q = dubins._words(np.mod(h0 - phi, 2 * np.pi), np.mod(h1 - phi, 2 * np.pi), np.array(d))
        for w in range(6):
            if np.isnan(t[w]):
                continue
            pts = dubins.sample(p0, h0, w, [t[w], p[w], q[w]], 25.0, 1.0)
            assert np.hypot(*(pts[-1, :2] - p1)) < 1e-6
            assert abs(np.angle(np.exp(1j * (pts[-1, 2] - h1)))) < 1e-6
            checked += 1
        length = dubins.shortest(p0, h0, p1, h1, 25.0)[0]
        assert length <= np.nanmin(t + p + q) * 25.0 + 1e-9
    assert checked > 1000


@pytest.mark.parametrize("gap", [60.0, 100.0])
def test_u_turn_between_lanes_at_least_two_radii_apart(gap):
    # half a circle plus the straight rest: pi R + (gap - 2R)
    length = dubins.shortest([0, 0], np.pi / 2, [gap, 0], -np.pi / 2, 30.0)[0]
    assert length == pytest.approx(np.pi * 30.0 + gap - 60.0)


def test_straight_ahead_is_the_distance():
    assert dubins.shortest([0, 0], 0.3, [40 * math.cos(0.3), 40 * math.sin(0.3)], 0.3, 10.0)[0] == pytest.approx(40.0)


def test_one_arc_is_one_arc_where_rounding_loses_the_straight_piece():
    # a U-turn two radii wide is half a circle (LSL with no straight piece)
    length, word, pieces = dubins.shortest([0, 0], 0.0, [0, 60.0], np.pi, 30.0)
    assert dubins.WORDS[int(word)] == "LSL" and length == pytest.approx(np.pi * 30.0)
    # poses on one circle up to rounding (a tangent point's): the arc, not a word a full turn long
    rng = np.random.default_rng(5)
    for _ in range(400):
        p, g, h = rng.uniform(-300, 300, 2), rng.uniform(-300, 300, 2), rng.uniform(-np.pi, np.pi)
        for t, ht, whole in dubins.tangent_approaches(p, g, h, 30.0):
            arc = whole - np.hypot(*(t - p))
            assert dubins.shortest(t, ht, g, h, 30.0)[0] <= arc + 1e-5


def test_a_tangent_approach_reaches_the_pose_and_no_heading_from_the_point_is_shorter():
    rng = np.random.default_rng(9)
    headings = np.linspace(-np.pi, np.pi, 1441)
    for _ in range(60):
        p, g, h = rng.uniform(-200, 200, 2), rng.uniform(-200, 200, 2), rng.uniform(-np.pi, np.pi)
        ways = dubins.tangent_approaches(p, g, h, 25.0)
        for t, ht, whole in ways:
            line = t - p
            assert abs(np.angle(np.exp(1j * (math.atan2(line[1], line[0]) - ht)))) < 1e-9  # the line's own heading
            arc = whole - np.hypot(*line)
            _, w, pieces = dubins.shortest(t, ht, g, h, 25.0)
            end = dubins.sample(t, ht, int(w), pieces, 25.0, 1.0)[-1]
            assert np.hypot(*(end[:2] - g)) < 1e-6 and abs(np.angle(np.exp(1j * (end[2] - h)))) < 1e-6
            assert float(np.sum(pieces)) * 25.0 <= arc + 1e-5
        if len(ways) == 2:  # outside both circles: the shorter is the shortest of any start heading
            every = dubins.shortest(np.broadcast_to(p, (headings.size, 2)), headings,
                                    np.broadcast_to(g, (headings.size, 2)), np.full(headings.size, h), 25.0)[0]
            assert min(w[2] for w in ways) <= every.min() + 1e-6
            assert min(w[2] for w in ways) >= every.min() - 0.02  # the sweep's 0.25 deg steps


def test_sampled_arcs_keep_the_radius():
    _, w, pc = dubins.shortest([0, 0], np.pi / 2, [60, 0], -np.pi / 2, 30.0)
    pts = dubins.sample([0, 0], np.pi / 2, w, pc, 30.0, 1.0)
    assert np.allclose(np.hypot(pts[:, 0] - 30.0, pts[:, 1]), 30.0)


# --------------------------------------------------------------------------- spacing


def test_overlapped_gaussian_cv_matches_its_fourier_series():
    # Poisson summation: sum_k p(y - k s) = (1/s)(1 + 2 sum_n exp(-2 pi^2 sigma^2 n^2 / s^2) cos(2 pi n y / s))
    w = 20.0
    sigma = w / 2.3548200450309493
    for s in (15.0, 25.0, 30.0, 40.0):
        a = np.exp(-2 * np.pi**2 * sigma**2 * np.arange(1, 20) ** 2 / s**2)
        assert overlapped_cv(s, w) == pytest.approx(math.sqrt(2 * np.sum(a**2)), rel=1e-6, abs=1e-12)


def test_effective_swath_is_where_the_cv_reaches_the_limit():
    eff = effective_swath(20.0)
    assert overlapped_cv(eff, 20.0) == pytest.approx(0.25, abs=1e-6)
    assert overlapped_cv(0.99 * eff, 20.0) < 0.25 < overlapped_cv(1.01 * eff, 20.0)
    # the closed form's first harmonic dominates: sqrt(2) exp(-2 pi^2 sigma^2 / s^2) = 0.25
    sigma = 20.0 / 2.3548200450309493
    assert eff == pytest.approx(math.pi * sigma * math.sqrt(2 / math.log(math.sqrt(2) / 0.25)), rel=1e-3)


def test_trapezoid_passes_one_swath_apart_are_flat():
    assert overlapped_cv(20.0, 20.0, "trapezoid") < 1e-12


# --------------------------------------------------------------------------- layout and order


def test_lanes_half_a_swath_inside_and_evenly_spaced():
    assert lane_count(200.0, 28.0, 10.0) == (8, 10.0, 180.0 / 7)
    assert lane_count(15.0, 28.0, 10.0) == (1, 7.5, 28.0)  # narrower than two insets: one central lane
    lanes = layout(read_field("0,0;300,0;300,200;0,200"), 0.0, 28.0, 10.0)
    ys = [l.a[1] for l in lanes]
    assert ys == pytest.approx(10.0 + np.arange(8) * 180.0 / 7)
    assert all(l.a[0] == pytest.approx(0.0) and l.b[0] == pytest.approx(300.0) for l in lanes)


def test_a_hole_cuts_lanes_into_cells():
    from shapely.geometry import MultiPolygon, Polygon

    field = Field(MultiPolygon([Polygon([(0, 0), (300, 0), (300, 300), (0, 300)],
                                        [[(100, 100), (200, 100), (200, 200), (100, 200)]])]))
    lanes = layout(field, 0.0, 25.0, 10.0)
    crossing = [l for l in lanes if 100 < l.a[1] < 200]
    assert crossing and all(l.b[0] <= 100 + 1e-9 or l.a[0] >= 200 - 1e-9 for l in crossing)
    assert len({l.cell for l in lanes}) == 4  # below, left, right, above the hole
    total = sum(l.length for l in lanes)
    assert total == pytest.approx(300 * len({l.row for l in lanes}) - 100 * len({l.row for l in crossing}))


def test_an_inner_corner_cuts_the_field_into_slabs_each_laid_by_its_own_edges():
    from shapely.geometry import Polygon

    from agrifly.mission.lanes import slabs

    ell = Polygon([(0, 0), (300, 0), (300, 120), (120, 120), (120, 300), (0, 300)])
    parts = slabs(ell, 0.0, 28.7)  # lanes east-west: the cut y = 120 through the inner corner (120, 120)
    assert sorted(p.bounds for p in parts) == [(0.0, 0.0, 300.0, 120.0), (0.0, 120.0, 120.0, 300.0)]
    assert slabs(Polygon([(0, 0), (300, 0), (300, 200), (0, 200)]), 0.0, 28.7)[0].equals(
        Polygon([(0, 0), (300, 0), (300, 200), (0, 200)]))  # a convex field is one part
    wiggly = Polygon([(0, 0), (300, 0), (300, 200), (150, 203), (0, 200)])  # reflex, but no edge along the lanes
    assert len(slabs(wiggly, 0.0, 28.7)) == 1


def test_an_l_shaped_field_is_covered_to_its_inner_corner():
    # one lane grid over the whole L left 3.1 % of it, by the inner corner, to the deposit's tail
    # (coverage 0.969, CV 0.285 before the slabs)
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((151, 151)), origin=(-750.0, -750.0), cell=10.0, name="flat")
    r = cover(flat, "0,0;300,0;300,120;120,120;120,300;0,300", home=(-200.0, -200.0, 15.0), lane_spacing_m=28.7)
    assert r.evaluation["coverage_rate"] >= 0.99 and r.evaluation["deposition"]["cv"] <= 0.25


@pytest.mark.parametrize("n,k", [(1, 1), (5, 1), (8, 2), (9, 3), (13, 4), (4, 3)])
def test_racetrack_visits_every_lane_once(n, k):
    order = racetrack(n, k)
    assert sorted(order) == list(range(n))
    if n == 8 and k == 2:
        assert order == [0, 2, 1, 3, 4, 6, 5, 7]


def test_order_alternates_and_prefers_plain_u_turns_when_lanes_are_wide_apart():
    lanes = layout(read_field("0,0;300,0;300,500;0,500"), 0.0, 100.0, 50.0)
    legs, info = order_lanes(lanes, 100.0, 30.0, 5.0)
    assert info["skip"] == [1]
    assert [g.lane for g in legs] == list(range(len(lanes)))
    headings = [round(math.cos(g.heading)) for g in legs]
    assert all(a == -b for a, b in zip(headings, headings[1:]))
    assert info["turn_length_m"] == pytest.approx((len(lanes) - 1) * (math.pi * 30.0 + 100.0 - 60.0), rel=1e-9)


def test_skip_order_is_no_longer_than_flying_lanes_in_turn():
    lanes = layout(read_field("0,0;300,0;300,200;0,200"), 0.0, 20.0, 10.0)
    legs, info = order_lanes(lanes, 20.0, 30.0, 5.0)
    from agrifly.mission.lanes import flown, joins

    sequential = [flown(lanes, i, i % 2 == 0, 5.0) for i in range(len(lanes))]
    assert info["turn_length_m"] <= joins(sequential, 30.0).sum() + 1e-9
    assert info["skip"][0] > 1  # 2 R = 60 m > 20 m: a skip pattern beats bulb turns here


# --------------------------------------------------------------------------- closed-form spray of straight passes


def test_straight_passes_match_the_general_models():
    grid = CoverageGrid(Bounds(0, 200, 0, 100), 1.0)
    p = np.array([[20.3, 40.2], [150.7, 61.9]])
    counts, dose = straight_passes(grid, p[:1], p[1:], 20.0, 20.0, flow_lpm=18, airspeed_mps=15)
    assert np.array_equal(counts, coverage_counts(p, grid, 20.0))
    assert np.allclose(dose, deposition(p, grid, 20.0, 18, 15), atol=2e-3)
    # the deposit's integral across the pass is Q/V: (18/60 L/s)/(15 m/s) = 0.02 L/m, 200 L/ha per metre
    col = straight_passes(CoverageGrid(Bounds(0, 100, -60, 60), 0.5), [[0, 0]], [[100, 0]], 20, 20,
                          flow_lpm=18, airspeed_mps=15)[1][:, 100]
    assert col.sum() * 0.5 == pytest.approx(200.0, rel=1e-3)


# --------------------------------------------------------------------------- track pieces


def test_resampling_keeps_marked_vertices_and_has_no_slivers():
    xy = np.array([[0, 0], [10.3, 0], [10.31, 0], [30, 0]], float)
    keep = np.array([True, True, False, True])
    s_new, _ = resample_track(xy, keep, 2.0)
    assert 10.3 in s_new and s_new[0] == 0 and s_new[-1] == pytest.approx(30.0)
    steps = np.diff(s_new)
    assert steps.max() <= 2.0 + 1e-12 and steps.min() > 1.0


def test_tank_splits_lanes_where_the_liquid_runs_out_and_resumes_there():
    legs = [Leg(i, np.array([-5.0, 10 * i]), np.array([105.0, 10 * i]), 0.0, np.array([0.0, 10 * i]),
                np.array([100.0, 10 * i])) for i in range(5)]
    sorties, _, used, _ = split_for_sorties(legs, 230.0)
    sprayed = [sum(float(np.hypot(*(g.spray_to - g.spray_from))) for g in s) for s in sorties]
    assert sprayed == pytest.approx([230.0, 230.0, 40.0]) == used
    flat = [g for s in sorties for g in s]
    assert sum(float(np.hypot(*(g.spray_to - g.spray_from))) for g in flat) == pytest.approx(500.0)
    assert np.allclose(sorties[0][-1].spray_to, sorties[1][0].spray_from)  # resumes where it stopped


def _eastward_legs(n: int) -> list[Leg]:
    """Lanes sprayed from x = 0 to 100 at y = 0, 10, ..., flown east with 5 m lead-ins."""
    return [Leg(i, np.array([-5.0, 10 * i]), np.array([105.0, 10 * i]), 0.0, np.array([0.0, 10 * i]),
                np.array([100.0, 10 * i])) for i in range(n)]


def test_endurance_cuts_a_lane_where_the_rest_of_the_flight_would_not_bring_the_aircraft_home():
    # home at the first entry (-5, 0), joins of 50 m, 400 m of flight a sortie: lanes 0 and 1 fly 110 + 50 + 110 m
    # and 110.45 m home (380.45 m); lane 2 adds 50 + 5 + s + 5 and sqrt((s + 10)^2 + 20^2) home, which reaches
    # 400 m at s + sqrt((s + 10)^2 + 400) = 70, s = 27.5 m
    groups, estimates, _, _ = split_for_sorties(_eastward_legs(3), math.inf, 400.0, (-5.0, 0.0), [50.0, 50.0])
    assert [len(g) for g in groups] == [3, 1]
    assert groups[0][-1].spray_to == pytest.approx([27.5, 20.0], abs=1e-9)
    assert groups[1][0].spray_from == pytest.approx([27.5, 20.0], abs=1e-9)  # resumed where it stopped
    assert estimates[0] == pytest.approx(400.0, abs=1e-6)
    assert estimates[1] == pytest.approx(math.hypot(27.5, 20.0) + 82.5 + math.hypot(110.0, 20.0))


def test_the_last_sortie_is_estimated_to_the_end_point_not_home():
    """The last sortie flies to the mission's end: estimated home, an end 750 m beyond it had made the split's
    estimate miss the flight by a third and shrink every sortie's budget (9 sorties where 5 do, a review)."""
    legs, joins_m = _eastward_legs(3), [50.0, 50.0]
    end = (105.0, 20.0)  # the last lane's exit: nothing to fly after it
    groups, estimates, _, _ = split_for_sorties(legs, math.inf, 400.0, (-5.0, 0.0), joins_m, end_xy=end)
    assert [len(g) for g in groups] == [3, 1]  # cut where the way home runs out, as before
    assert estimates[1] == pytest.approx(math.hypot(27.5, 20.0) + 82.5)  # then on to the end, 0 m past the lane
    # 110 + 50 + 110 + 50 + 110 m of lanes and joins, and no way back: one sortie at 431 m, two when it had to go home
    assert [len(g) for g in split_for_sorties(legs, math.inf, 431.0, (-5.0, 0.0), joins_m, end_xy=end)[0]] == [3]
    assert len(split_for_sorties(legs, math.inf, 431.0, (-5.0, 0.0), joins_m)[0]) == 2


def test_a_lane_no_sortie_can_reach_and_return_from_is_unreachable():
    with pytest.raises(Unreachable) as far:
        split_for_sorties(_eastward_legs(2), math.inf, 1000.0, (-600.0, 0.0), [50.0])
    assert far.value.needed_m == pytest.approx(595.0 + 1.0 + 10.0 + 606.0)  # there, a metre, both lead-ins, back
    assert far.value.end_xy is None
    assert far.value.lane_xy == pytest.approx([0.0, 0.0])


def test_the_tank_and_the_endurance_cut_where_the_first_runs_out():
    groups = split_for_sorties(_eastward_legs(2), 60.0, 10_000.0, (-5.0, 0.0), [50.0]).groups  # the tank first
    assert [float(g[-1].spray_to[0]) for g in groups] == pytest.approx([60.0, 20.0, 80.0, 100.0])


def test_room_kept_for_a_sortie_s_start_shortens_that_sortie_alone():
    """Room of 50 m for a sortie from the first lane's start: it is cut where 350 m of flight run out, on lane 1 at
    s + sqrt((s + 10)^2 + 10^2) = 180 (s = 36000 / 380 - 10 m, as the split with a 350 m budget cuts it), and the
    next sortie, which begins there, has the whole 400 m; room for a start no sortie begins at changes nothing.
    30 of the tank kept in the first of 230 m tanks: 200, 230, 70 sprayed."""
    legs, joins_m = _eastward_legs(3), [50.0, 50.0]
    split = split_for_sorties(legs, math.inf, 400.0, (-5.0, 0.0), joins_m, room={start_of(legs[0]): (50.0, 0.0)})
    short = split_for_sorties(legs, math.inf, 350.0, (-5.0, 0.0), joins_m)
    cut = 36000.0 / 380.0 - 10.0
    assert split.groups[0][-1].spray_to == pytest.approx([cut, 10.0], abs=1e-9)
    assert split.groups[0][-1].spray_to == pytest.approx(short.groups[0][-1].spray_to, abs=1e-12)
    assert split.estimates[0] == pytest.approx(350.0, abs=1e-6) == short.estimates[0]
    assert split.starts == [start_of(legs[0]), (1, True, pytest.approx(cut, abs=1e-6), 10.0)]
    assert [len(g) for g in split.groups] == [2, 2]
    assert split.estimates[1] == pytest.approx(math.hypot(cut, 10.0) + (100.0 - cut) + 10.0 + 50.0 + 110.0
                                               + math.hypot(110.0, 20.0))
    elsewhere = split_for_sorties(legs, math.inf, 400.0, (-5.0, 0.0), joins_m, room={(1, True, 0.0, 10.0): (50.0, 0.0)})
    assert elsewhere.estimates == pytest.approx(split_for_sorties(legs, math.inf, 400.0, (-5.0, 0.0), joins_m).estimates)
    used = split_for_sorties(_eastward_legs(5), 230.0, room={start_of(_eastward_legs(1)[0]): (0.0, 30.0)}).used
    assert used == pytest.approx([200.0, 230.0, 70.0])


def test_no_sortie_is_given_a_sliver_of_a_lane():
    """A tank 1e-6 m short of two whole lanes had left the next sortie a lane of microns (its turn read as a 0 m
    radius): the cut moves back to leave it MIN_PIECE_M; and a tank that reaches microns into a lane sprays none
    of it."""
    groups = split_for_sorties(_eastward_legs(4), 200.0 - 1e-6).groups
    assert float(groups[0][-1].spray_to[0]) == pytest.approx(100.0 - MIN_PIECE_M)
    assert float(groups[1][0].spray_from[0]) == pytest.approx(100.0 - MIN_PIECE_M)
    groups = split_for_sorties(_eastward_legs(3), 200.0 + 1e-6).groups
    assert [len(g) for g in groups] == [2, 1] and float(groups[1][0].spray_from[0]) == 0.0


def test_a_sortie_that_missed_is_kept_shorter_than_its_own_estimate():
    """A sortie its tank cut at an estimated 300 m of a 400 m budget flew 410 m: its budget becomes 289 m (its
    estimate less the 10 m over and 1 m), not 389 m, which would not have bound it; a sortie that sprayed 2 s over
    a 10 s tank with 9.5 s estimated gets 9.5 - 2 - 0.02 s; sorties that kept both are left as they were."""
    from agrifly.mission.cover import _more_room

    room = _more_room({"a": (5.0, 0.0)}, [("a", 380.0, 4.0, 0.0, 0.0), ("b", 300.0, 9.5, 10.0, 2.0)], 400.0, 10.0)
    assert room["a"] == (5.0, 0.0)
    assert room["b"] == pytest.approx((400.0 - 289.0, 10.0 - (9.5 - 2.0 - 0.02)))


def test_every_sprayable_metre_bounds_the_spray_at_the_limit_in_the_wind():
    """A 100 m lane at the default 15 deg limit: 100 / (15 cos 15 deg) s in still air; into 5 m/s, 100 / (15 cos
    15 deg - 5) s, the slowest any slope can pass (at 15 m/s less the wind it was counted 10.35 s, 10.54 s flown)."""
    from agrifly.mission.sorties import every_metre

    leg = _eastward_legs(1)
    ac = FixedWing()
    c = 15.0 * math.cos(math.radians(15.0))
    assert every_metre(leg, ac)[0][1][-1] == pytest.approx(100.0 / c, rel=1e-12)
    assert every_metre(leg, ac, np.array([-5.0, 0.0]))[0][1][-1] == pytest.approx(100.0 / (c - 5.0), rel=1e-12)


# --------------------------------------------------------------------------- the mission


@pytest.fixture(scope="module")
def ten_hectares():
    ground = hillside()
    return cover(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))


def test_a_ten_hectare_hillside_field_is_covered_and_flyable(ten_hectares):
    r = ten_hectares
    assert r.feasibility.feasible, r.why_not_flyable()
    ev = r.evaluation
    assert ev["coverage_rate"] >= 0.99
    assert ev["deposition"]["cv"] <= 0.25
    assert r.field.area_m2 == pytest.approx(316**2)
    assert r.direction["chosen_by"] == "auto" and "lowest score" in r.direction["why"]


def test_lanes_follow_the_contour_where_the_slope_exceeds_the_climb_limit():
    ground = hillside(max_slope_deg=30.0)  # steeper than the 15 deg climb limit: lanes up it cannot hold the band
    r = cover(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    assert r.direction["bearing_deg"] in (80.0, 85.0, 90.0, 95.0, 100.0)
    assert abs(r.direction["bearing_deg"] - r.direction["contour_bearing_deg"]) <= 10.0


def test_a_cover_flown_again_on_another_heading_keeps_the_lanes_without_choosing_them_again(monkeypatch):
    """cover_mission flies a cover again on other transit headings, or with more room for the ends; each had chosen
    the lanes' direction again (0.7 s of a 10 ha field's 1 s, four times), to the same lanes."""
    import sys
    from dataclasses import replace

    cover_module = sys.modules["agrifly.mission.cover"]  # the module: the package's ``cover`` is the function
    ground = hillside(max_slope_deg=1e-9)
    spec = cover_spec(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    first = cover(spec)
    again = replace(spec, cover=replace(spec.cover, take_off_heading_deg=45.0))
    fresh = cover(again)
    monkeypatch.setattr(cover_module, "choose_direction", lambda *a: pytest.fail("chose the direction again"))
    kept = cover(again, lanes_of=first)
    assert [(ln.a.tolist(), ln.b.tolist()) for ln in kept.lanes] == [(ln.a.tolist(), ln.b.tolist()) for ln in fresh.lanes]
    assert kept.direction == fresh.direction and kept.direction is not first.direction  # its own copy
    assert np.array_equal(kept.path, fresh.path) and kept.evaluation == fresh.evaluation


def test_a_turned_field_is_sprayed_along_its_long_edges_as_the_same_field_unturned():
    """Every 5 deg, a 300 x 200 m rectangle turned 12 deg has no direction along its long edges (78 deg): it had
    been flown in 11 lanes across its length (4,806 m) for the 8 along it unturned (benchmarks/coverage_peer.py).
    Its edges' bearings are candidates too."""
    from agrifly.mission.direction import edge_bearings
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((151, 151)), origin=(-750.0, -750.0), cell=10.0, name="flat")
    c, s = math.cos(math.radians(12.0)), math.sin(math.radians(12.0))
    corners = [(0, 0), (300, 0), (300, 200), (0, 200)]
    turned = Field.from_vertices([(c * x - s * y, s * x + c * y) for x, y in corners])
    assert edge_bearings(turned, np.arange(0.0, 180.0, 5.0)) == pytest.approx([78.0, 168.0])
    assert edge_bearings(Field.from_vertices(corners), np.arange(0.0, 180.0, 5.0)) == []  # on the grid already
    # digitised every 10 m along its long sides and 20 m along its short ones, 0.3 m of noise across: its sides'
    # bearings, not those of the longest short pieces (which had all been near the short sides', a review)
    rng = np.random.default_rng(1)
    ring = []
    for (x0, y0), (x1, y1), n in zip(corners, corners[1:] + corners[:1], (30, 10, 30, 10)):
        t = np.arange(n) / n
        normal = np.array([-(y1 - y0), x1 - x0]) / math.hypot(x1 - x0, y1 - y0)
        pts = np.column_stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)])
        pts[1:] += rng.normal(0.0, 0.3, n - 1)[:, None] * normal
        ring += [(c * x - s * y, s * x + c * y) for x, y in pts]
    assert edge_bearings(Field.from_vertices(ring), np.arange(0.0, 180.0, 5.0)) == pytest.approx([78.0, 168.0], abs=0.2)
    home = (-100.0, -100.0, 10.0)
    r, unturned = (cover(flat, f, home=home, lane_spacing_m=28.7) for f in (turned, Field.from_vertices(corners)))
    assert r.direction["bearing_deg"] == pytest.approx(78.0) and "field's 2 longest edges" in r.direction["why"]
    assert len(r.lanes) == len(unturned.lanes) == 8
    assert r.evaluation["lane_length_m"] == pytest.approx(unturned.evaluation["lane_length_m"], rel=1e-3)


@pytest.mark.parametrize("slope", [0.0, 12.0, 30.0])
def test_the_direction_search_scores_in_full_only_what_can_win_and_finds_what_scoring_all_finds(slope):
    from agrifly.mission import direction

    ground = hillside(max_slope_deg=slope) if slope else hillside(max_slope_deg=1e-9)
    spec = cover_spec(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    ac = spec.flight_aircraft
    radius, lead = 1.2 * ac.r_min_m, max(0.5 * ac.swath_m, 5.0)
    spacing = 0.9 * ac.swath_m
    angles = [direction.bearing_to_math(b) for b in np.arange(0.0, 180.0, direction.AUTO_STEP_DEG)]
    every = [direction.score_direction(spec, spec.cover.field, a, spacing, radius, lead) for a in angles]
    want = sorted(every, key=lambda d: d["score_s"])[:4]  # the stable sort: ties to the earlier angle
    scored = []
    full = direction._scored
    try:
        direction._scored = lambda *a: scored.append(a[1]["angle_rad"]) or full(*a)
        got = direction.best_scores(spec, spec.cover.field, angles, spacing, radius, lead, keep=4)
    finally:
        direction._scored = full
    assert got == want
    if slope == 0.0:  # on level ground the profile adds little: the lanes' own time rules most out
        assert len(scored) < len(angles) // 2


def test_the_sprayer_opens_only_on_lanes_inside_the_band(ten_hectares):
    r = ten_hectares
    ac = r.spec.aircraft
    on = r.spray[:-1]
    assert set(np.unique(r.phase)) == {"transit", "turn", "lane"}
    assert np.all(r.phase[:-1][on] == "lane")
    assert np.all((r.agl[:-1][on] >= ac.spray_agl_min_m - 1e-9) & (r.agl[:-1][on] <= ac.spray_agl_max_m + 1e-9))
    a, b = r.spray_pieces()
    assert np.all(r.field.contains(0.5 * (a[:, 0] + b[:, 0]), 0.5 * (a[:, 1] + b[:, 1])))
    # liquid = flow x spraying time
    assert r.evaluation["liquid_l"] == pytest.approx(18.0 / 60.0 * r.evaluation["spray_time_s"])


def test_cover_is_deterministic(ten_hectares):
    ground = hillside()
    again = cover(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    assert np.array_equal(again.path, ten_hectares.path)
    assert np.array_equal(again.spray, ten_hectares.spray)


def test_a_tank_splits_the_mission_into_flyable_sorties(ten_hectares):
    ground = hillside()
    full = ten_hectares.evaluation["liquid_l"]
    r = cover(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0), tank_l=0.6 * full)
    assert r.summary()["sorties"]["count"] == 2
    assert all(rep.feasible for rep in r.sortie_reports)
    per = [18.0 / 60.0 * np.sum(np.linalg.norm(np.diff(r.path[r.sortie == k], axis=0), axis=1)[r.spray[r.sortie == k][:-1]])
           / 15.0 for k in range(2)]
    assert max(per) <= 0.6 * full + 1e-6
    assert r.evaluation["coverage_rate"] >= 0.99
    assert r.evaluation["ferry_time_s"] > ten_hectares.evaluation["ferry_time_s"]


def test_the_tank_is_spent_on_what_the_profile_sprays_not_on_lanes_held_out_of_the_band():
    # 3 deg climb and dive limits keep about two thirds of the lanes out of the band; spending the tank
    # on every sprayable metre sent 11 sorties of 1.6-5.7 L for a 7.4 L tank (before), the sprayed length 5
    ground, ac = hillside(), FixedWing(max_climb_deg=3.0, max_dive_deg=3.0)
    home = (100.0, 100.0, float(ground.height(100, 100)) + 10.0)
    r = cover(ground, SQUARE, home=home, aircraft=ac, tank_l=7.4, angle_deg=0.0)
    litres = [x["liquid_l"] for x in r.evaluation["sorties"]]
    assert all(0.5 < v <= 7.4 + 1e-9 for v in litres), litres
    assert len(litres) <= math.ceil(sum(litres) / 7.4) + 1


def test_a_field_narrower_than_two_turn_radii_is_covered():
    ground = hillside()
    ac = FixedWing()
    assert 50.0 < 2 * ac.r_min_m
    r = cover(ground, "300,400;700,400;700,450;300,450", home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    assert r.feasibility.feasible, r.why_not_flyable()
    assert r.evaluation["coverage_rate"] >= 0.99


def test_a_concave_field_is_covered():
    ground = hillside()
    r = cover(ground, "300,300;700,300;700,450;450,450;450,700;300,700",
              home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0))
    assert r.feasibility.feasible, r.why_not_flyable()
    assert r.evaluation["coverage_rate"] >= 0.99 and r.evaluation["deposition"]["cv"] <= 0.25


def test_steep_ground_is_reported_not_sprayed():
    # on map1 a field on a hill flank: the climb limits keep part of it out of the band
    small = FixedWing(airspeed_mps=10.0, max_bank_deg=40.0, swath_m=10.0, spray_agl_min_m=5.0, spray_agl_max_m=15.0,
                      min_clearance_m=3.0)
    r = cover("map1", "70,15;130,15;130,45;70,45", aircraft=small, spray_agl_m=8.0)
    assert r.unsprayed and r.evaluation["unsprayed_lane_m"] > 0
    for u in r.unsprayed:  # the profile held them, not the floor: no margin or obstacle is blamed
        assert u["cause"] == "climb/dive limits" and u["floor_agl_m"] < small.spray_agl_max_m
        assert u["why"].endswith("above the 5-15 m band") and "15 deg" in u["why"]
    assert r.evaluation["coverage_rate"] < 0.99 and not r.complete
    assert r.why_incomplete().startswith(f"the deposit covers {100 * r.evaluation['coverage_rate']:.1f} % of the field")


def test_a_wire_over_the_field_is_named_as_what_holds_its_lanes_above_the_band():
    ground = hillside()
    z = lambda x, y: float(ground.height(x, y))  # noqa: E731
    wire = Wire("power line", np.array([[300.0, 500.0], [700.0, 500.0]]), 28.0,  # across the north-south lanes
                np.array([z(300, 500) + 28.0, z(700, 500) + 28.0]))
    r = cover(ground, SQUARE, home=(100.0, 100.0, z(100, 100) + 10.0), hazards=Hazards(wires=(wire,), margin_m=5.0),
              angle_deg=0.0)
    assert r.feasibility.feasible, r.why_not_flyable()
    held = [u for u in r.unsprayed if u["cause"] == "obstacles"]
    # every lane is held up where it passes under the wire (and before it, by the climb and dive limits)
    assert len(held) >= 10 and all(min(u["from_xy"][1], u["to_xy"][1]) < 495 < 505 < max(u["from_xy"][1], u["to_xy"][1])
                                   for u in held)
    assert all(u["floor_agl_m"] > 30.0 and "a wire or mast" in u["why"] for u in held)


# --------------------------------------------------------------------------- fields and refusals


def _geojson(tmp_path, doc, name="field.geojson"):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


def test_geojson_fields_with_holes_are_placed_on_the_terrain(tmp_path):
    from agrifly.terrain.geo import GeoReference

    geo = GeoReference(25.0, 102.7, 1900.0)
    ring = [(50, 50), (150, 50), (150, 150), (50, 150), (50, 50)]
    hole = [(90, 90), (110, 90), (110, 110), (90, 110), (90, 90)]

    def ll(points):
        lat, lon = geo.to_geo(np.array([p[0] for p in points], float), np.array([p[1] for p in points], float))
        return [[float(b), float(a)] for a, b in zip(lat, lon)]

    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ll(ring), ll(hole)]}}]}
    f = read_field(_geojson(tmp_path, doc), geo)
    assert f.area_m2 == pytest.approx(100 * 100 - 20 * 20, rel=1e-6)
    kml = tmp_path / "field.kml"
    coords = lambda pts: " ".join(f"{lo},{la},0" for lo, la in ll(pts))  # noqa: E731
    kml.write_text('<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><Polygon>'
                   f"<outerBoundaryIs><LinearRing><coordinates>{coords(ring)}</coordinates></LinearRing></outerBoundaryIs>"
                   f"<innerBoundaryIs><LinearRing><coordinates>{coords(hole)}</coordinates></LinearRing></innerBoundaryIs>"
                   "</Polygon></Placemark></kml>")
    assert read_field(kml, geo).area_m2 == pytest.approx(f.area_m2, rel=1e-9)


@pytest.mark.parametrize("doc,message", [
    ({"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [1, 0], [0, 1], [0, 0]]],
      "crs": {"type": "name", "properties": {"name": "EPSG:32648"}}}, "not longitude/latitude"),
    ({"type": "Polygon", "coordinates": [[[500000, 2700000], [500100, 2700000], [500100, 2700100], [500000, 2700000]]]},
     "unknown CRS"),
    ({"type": "FeatureCollection", "features": []}, "holds no polygon"),
])
def test_unusable_field_files_are_refused(tmp_path, doc, message):
    from agrifly.terrain.geo import GeoReference

    with pytest.raises(AgriflyInputError, match=message):
        read_field(_geojson(tmp_path, doc), GeoReference(25.0, 102.7, 1900.0))


@pytest.mark.parametrize("text,message", [
    ("0,0;100,100;100,0;0,50", "not a simple polygon"),
    ("0,0;100,100;100,0;0,100", "not a simple polygon"),  # a bow-tie, whose halves cancel to zero area
    ("0,0;100,0;200,0", "degenerate"),
    ("0,0;100,0", "at least three"),
    ("missing.geojson", "no such file"),
])
def test_bad_vertices_are_refused(text, message):
    with pytest.raises(AgriflyInputError, match=message):
        read_field(text)


def test_fields_off_the_terrain_or_smaller_than_a_swath_are_refused():
    ground = hillside()
    with pytest.raises(AgriflyInputError, match="not inside the terrain"):
        read_field("900,900;1100,900;1100,1100;900,1100").check_on(ground, 20.0)
    with pytest.raises(AgriflyInputError, match="smaller than one swath"):
        read_field("500,500;512,500;512,509;500,509").check_on(ground, 20.0)


def test_home_inside_a_hill_is_refused():
    ground = hillside()
    with pytest.raises(AgriflyInputError, match="under the terrain"):
        cover(ground, SQUARE, home=(500.0, 800.0, 10.0))


def test_spray_height_outside_the_band_is_refused():
    with pytest.raises(AgriflyInputError, match="outside the spraying band"):
        cover_spec(hillside(), SQUARE, home=(100, 100, 11), spray_agl_m=40.0)


def test_each_sortie_reports_its_time_liquid_and_area_and_the_mission_its_work_rate():
    ground = hillside()
    r = cover(ground, SQUARE, home=(100.0, 100.0, float(ground.height(100, 100)) + 10.0), tank_l=40.0)
    ev, rows = r.evaluation, r.evaluation["sorties"]
    assert len(rows) == int(r.sortie.max()) + 1 >= 2 and [x["sortie"] for x in rows] == list(range(1, len(rows) + 1))
    for key in ("flight_time_s", "spray_time_s", "liquid_l"):  # the sorties add up to the mission
        assert sum(x[key] for x in rows) == pytest.approx(ev[key], rel=1e-12)
    assert all(x["liquid_l"] <= 40.0 + 1e-9 for x in rows)  # no sortie sprays more than the tank holds
    # the treated area: sprayed length x spacing, about the field's area for a field sprayed whole
    assert sum(x["treated_ha"] for x in rows) == pytest.approx(r.field.area_m2 / 1e4, rel=0.1)
    assert ev["work_rate_ha_per_h"] == pytest.approx(r.field.area_m2 / 1e4 / (ev["flight_time_s"] / 3600.0))


def test_the_transits_natural_spline_is_scipys_and_exact_on_a_cubic_and_a_line():
    from scipy.interpolate import CubicSpline

    from agrifly.mission.transit import densify, natural_spline

    rng = np.random.default_rng(7)
    for n in (3, 4, 9, 120):  # SciPy's CubicSpline(bc_type="natural") as the oracle
        s = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 40.0, n - 1))])
        y = rng.normal(0.0, 60.0, (n, 3))
        t = np.linspace(0.0, s[-1], 501)
        want = CubicSpline(s, y, axis=0, bc_type="natural")(t)
        assert np.allclose(natural_spline(s, y, t), want, rtol=0, atol=1e-9 * np.abs(y).max())
    s = np.array([0.0, 1.0, 2.5, 4.0])  # a line is its own natural spline; so is a cubic whose ends bend 0
    line = np.stack([3.0 * s - 2.0, -s, np.full(4, 7.0)], axis=1)
    t = np.linspace(0.0, 4.0, 17)
    assert np.allclose(natural_spline(s, line, t), np.stack([3.0 * t - 2.0, -t, np.full(17, 7.0)], axis=1), atol=1e-12)
    path = np.array([[0.0, 0.0, 10.0], [30.0, 0.0, 10.0], [60.0, 0.0, 10.0]])
    dense = densify(path, 0.5)
    assert dense.shape == (121, 3) and np.allclose(dense[:, 0], np.arange(121) * 0.5) and np.all(dense[:, 2] == 10.0)


def test_the_splines_tridiagonal_solve_is_lapacks_to_the_last_bit():
    from scipy.linalg import solve_banded

    from agrifly.mission.transit import _tridiagonal_solve

    rng = np.random.default_rng(11)
    for n in (1, 2, 7, 500):  # n + 2 samples: a natural spline's system, as densify builds it
        h = rng.uniform(0.05, 40.0, n + 1)
        off, diag = h[1:-1], 2.0 * (h[:-1] + h[1:])
        rhs = rng.normal(0.0, 50.0, (n, 3))
        bands = np.zeros((3, n))
        bands[0, 1:], bands[1], bands[2, :-1] = off, diag, off
        want = solve_banded((1, 1), bands, rhs, check_finite=False)  # LAPACK's dgtsv
        got = _tridiagonal_solve(off, diag, rhs)
        if platform.machine() in ("x86_64", "AMD64"):  # a LAPACK built without fused multiply-add
            assert np.array_equal(got, want)
        assert np.allclose(got, want, rtol=1e-13, atol=0)


def test_on_level_ground_the_transits_are_straight_lines_onto_a_lane_ends_turning_circle():
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((151, 151)), origin=(0.0, 0.0), cell=10.0)
    r = cover(flat, "500,500;900,500;900,750;500,750", home=(400.0, 400.0, 10.0))
    assert r.feasibility.feasible
    assert [(t["to_field"]["algorithm"], t["from_field"]["algorithm"]) for t in r.transits] == [("straight line",) * 2]
    # home to the first lane: no path of the turn radius is shorter (the line, then the arc into the lane)
    first = r.legs[0]
    lane = int(np.argmax(r.phase == "lane"))
    flown = float(np.hypot(*np.diff(r.path[: lane + 1, :2], axis=0).T).sum())
    radius = r.spec.cover.turn_radius_factor * r.spec.flight_aircraft.r_min_m
    least = min(w[2] for w in dubins.tangent_approaches(r.path[0, :2], first.entry, first.heading, radius))
    assert least - 0.01 <= flown <= least + 0.5
    # and the last lane home: the way onto it flown backwards
    last = r.legs[-1]
    out = len(r.phase) - 1 - int(np.argmax(r.phase[::-1] == "lane"))
    flown = float(np.hypot(*np.diff(r.path[out:, :2], axis=0).T).sum())
    least = min(w[2] for w in dubins.tangent_approaches(r.path[-1, :2], last.exit, last.heading + np.pi, radius))
    assert least - 0.01 <= flown <= least + 0.5


def test_where_a_no_fly_zone_stands_in_the_way_the_transit_is_searched_round_it():
    from shapely.geometry import Polygon

    from agrifly.flight.hazards import Zone
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((151, 151)), origin=(0.0, 0.0), cell=10.0)
    ring = np.array([(380.0, 150.0), (470.0, 150.0), (470.0, 500.0), (380.0, 500.0), (380.0, 150.0)])
    zone = Zone("barn", (ring,), Polygon(ring))  # between home and the field's west end
    r = cover(flat, "500,300;800,300;800,450;500,450", home=(250.0, 330.0, 10.0),
              hazards=Hazards(zones=(zone,), margin_m=5.0))
    assert r.feasibility.feasible, r.why_not_flyable()
    algorithms = [t[k]["algorithm"] for t in r.transits for k in ("to_field", "from_field")]
    assert "dbo" in algorithms, algorithms
    transit = r.path[r.phase == "transit"]
    assert not np.any(r.spec.safety.hazards.zone_depth(transit[:, 0], transit[:, 1]) > 0)
    # no meeting point inside the zone or its margin (there a transit would end in the zone)
    from agrifly.mission.transit import _meeting_point, junctions, tangent_junctions

    spec, home = r.spec, np.array([250.0, 330.0])
    assert not _meeting_point(spec, (470.0 + 4.0, 330.0), home, 39.0)  # 4 m outside: within the 5 m margin
    assert _meeting_point(spec, (470.0 + 6.0, 330.0), home, 39.0)
    for leg in r.legs:
        for arrive in (True, False):
            end = leg.entry if arrive else leg.exit
            for q in junctions(spec, end, leg.heading, home, 39.0, arrive) + \
                    tangent_junctions(spec, end, leg.heading, home, 39.0, arrive):
                assert spec.safety.hazards.zone_depth(np.array([q[0]]), np.array([q[1]]))[0] == 0 or \
                    np.allclose(q, end)  # junctions' fallback: the lane end itself


def test_a_sortie_its_straight_transits_leave_unflyable_is_flown_with_searched_ones(monkeypatch):
    # map2's hill flank with the small sprayer of benchmarks/cover.py: the straight line home -> field
    # passes its own checks, but joined with the lanes it asks a climb steeper than the limit
    import importlib

    cover_module = importlib.import_module("agrifly.mission.cover")  # the module, not the function
    asked, best_transit = [], cover_module.best_transit
    monkeypatch.setattr(cover_module, "best_transit", lambda *a, **k: asked.append(k["straight"]) or best_transit(*a, **k))
    small = FixedWing(airspeed_mps=10.0, max_bank_deg=40.0, swath_m=10.0, spray_agl_min_m=5.0, spray_agl_max_m=15.0,
                      min_clearance_m=3.0)
    r = cover("map2", "85,145;130,145;130,175;85,175", aircraft=small, spray_agl_m=8.0)
    assert asked == [True, True, False, False]  # the straight lines first, then the searches
    assert r.feasibility.feasible, r.why_not_flyable()
    assert [(t["to_field"]["algorithm"], t["from_field"]["algorithm"]) for t in r.transits] == [("dbo", "dbo")]


def test_lanes_asked_for_wider_apart_than_the_effective_swath_count_only_what_their_deposit_reaches():
    """A 200 x 100 m flat field, --lane-spacing 1000: one lane.  Each pass had been counted to treat its lane's
    whole width, so the cover read coverage 1.000, COMPLETE, and its lanes line "deposit CV 2.375 <= 0.25".
    A pass now counts no wider than the effective swath (28.7 m of the default 20 m Gaussian at CV 0.25): the
    coverage is that strip's share of the 200 m width, the job incomplete, and the lanes line says why."""
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((101, 101)), origin=(0.0, 0.0), cell=10.0, name="flat")
    r = cover(cover_spec(flat, "300,300;500,300;500,400;300,400", home=(100.0, 100.0, 10.0), lane_spacing_m=1000.0))
    eff = effective_swath(20.0)
    assert len(r.lanes) == 1 and r.evaluation["counted_width_m"] == pytest.approx(eff)
    assert r.evaluation["coverage_rate"] == pytest.approx(eff / 200.0, abs=0.01)  # the 1 m cells the strip covers
    assert not r.complete and r.why_incomplete().endswith(
        f"(the lanes lie 200.0 m apart, farther than the {eff:.1f} m effective swath)")
    (why,) = r.direction["lane_count"]
    assert why.endswith("deposit CV 2.375 > 0.25: the lanes asked for lie farther apart than the effective swath")


def test_a_no_fly_zone_in_the_field_counts_the_band_its_lanes_leave_as_not_covered():
    """A 300 m square field on flat ground with a 60 m no-fly zone in its middle: the lanes keep out of the
    zone, its margin, their lead and two turn radii round it.  That band had been cut from the field the job
    was judged on ("field 3.64 ha ... COMPLETE" of a 9 ha field); the field judged is now the given one but
    for the zone and its margin, the band counted as not covered, and the reason said."""
    from agrifly.flight.hazards import Hazards, Zone
    from agrifly.terrain.base import GridTerrain
    from shapely.geometry import Polygon

    flat = GridTerrain(np.zeros((121, 121)), origin=(-600.0, -600.0), cell=10.0, name="flat")
    spec = cover_spec(flat, "-150,-150;150,-150;150,150;-150,150", home=(-400.0, -400.0, 25.0))
    ring = np.array([[-30.0, -30.0], [30.0, -30.0], [30.0, 30.0], [-30.0, 30.0], [-30.0, -30.0]])
    from dataclasses import replace

    zones = Hazards(zones=(Zone("z", (ring,), Polygon(ring)),), margin_m=5.0)
    spec = replace(spec, safety=replace(spec.safety, hazards=zones))
    r = cover(spec)
    margin_area = Polygon(ring).buffer(5.0).area
    assert r.field.area_m2 == pytest.approx(300.0 ** 2 - margin_area, rel=1e-3)
    assert r.evaluation["excluded_by_zones_m2"] == pytest.approx(margin_area, rel=1e-3)
    band = r.evaluation["no_lanes_near_zones_m2"]
    assert band > 3e4 and r.evaluation["coverage_rate"] < 0.7 and not r.complete
    assert f"{band / 1e4:.2f} ha round the no-fly zones has no lanes" in r.why_incomplete()


def test_more_lanes_than_agrifly_lays_are_refused_and_left_out_of_the_direction_search():
    """A 0.001 m spacing had asked for 89,100 lanes and a 59 GiB table of joins (MemoryError: "internal error").
    A direction across which lanes would be too many is left out of the search; where every one is, refused."""
    from agrifly.mission.lanes import MAX_LANES, extent_across, too_many_lanes

    strip = Field.from_vertices([(0.0, 0.0), (2000.0, 0.0), (2000.0, 10.0), (0.0, 10.0)])
    assert extent_across(strip, 0.0) == pytest.approx(10.0) and extent_across(strip, math.pi / 2) == pytest.approx(2000.0)
    assert too_many_lanes(10.0, 0.01) == "" and too_many_lanes(10.0 * MAX_LANES + 1, 10.0) != ""
    with pytest.raises(AgriflyInputError, match="lanes 1 m apart across the field's 2000 m would be more than the 1000"):
        layout(strip, math.pi / 2, 1.0, 0.5)
    flat = "map1"
    sq = [(115.0, 55.0), (160.0, 55.0), (160.0, 85.0), (115.0, 85.0)]
    with pytest.raises(AgriflyInputError, match=r"lanes 0.001 m apart across the field's 30 m would be more than"):
        cover(flat, sq, aircraft=FixedWing(airspeed_mps=10.0, max_bank_deg=40.0, swath_m=10.0, spray_agl_min_m=5.0,
                                           spray_agl_max_m=15.0, min_clearance_m=3.0),
              lane_spacing_m=0.001, spray_agl_m=8.0)


def test_an_unsprayable_run_counts_every_lane_segment_the_sprayer_is_off_on():
    """A segment sprays only with both its ends in the band: a run of samples out of it turns off the segments into
    and out of it too. They had been left out (about 2 m a run), and a run of one sample altogether (a review of
    2026-12-25): on this straight 1 m-spaced lane, samples 3-5 and 8 out of the band turn off 4 + 2 segments."""
    from agrifly.mission.evaluate import unsprayed
    from agrifly.spec import MissionSpec

    spec = MissionSpec("map1")
    n = 12
    path = np.column_stack([50.0 + np.arange(n), np.full(n, 100.0), np.full(n, 60.0)])
    ground = np.zeros(n)
    in_band = np.ones(n, bool)
    in_band[[3, 4, 5, 8]] = False
    runs = unsprayed(spec, path, path[:, 2] - ground, ground, np.ones(n, bool), in_band)
    assert [r["length_m"] for r in runs] == [4.0, 2.0]


def test_the_turns_joining_the_transits_to_the_lanes_ferry_and_those_between_lanes_do_not():
    """The joins had been counted as turns only: an 11-sortie mission reported 154 s of ferrying for the 859 s its
    transits and their joins fly (a review of 2026-12-25)."""
    from agrifly.mission.evaluate import ferrying

    one = np.array(["transit", "transit", "turn", "turn", "lane", "lane", "turn", "lane", "turn", "turn", "transit",
                    "transit"])
    assert ferrying(one).astype(int).tolist() == [1, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1]
    two = np.array(["transit", "turn", "lane", "lane", "turn", "turn", "turn", "lane", "lane", "turn", "transit",
                    "transit"])  # two sorties, samples 0-5 and 6-11: each joins its transits to its lanes
    assert ferrying(two, np.repeat([1, 2], 6)).astype(int).tolist() == [1, 1, 0, 0, 1, 1, 1, 0, 0, 1, 1]
