"""The lane order: Held-Karp against brute force, the tour never longer than the racetrack order,
OR-tools above the exact limit, and the lane count placed by the deposit."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from agrifly.mission import order as lane_order
from agrifly.mission.direction import _footprint_errors, bearing_to_math
from agrifly.mission.lanes import DepositEdge, count_reason, flown, lane_count, layout, order_lanes
from agrifly.spray.target import Field


def _brute_force(costs, start, end):
    n = costs.shape[0] // 2
    best = math.inf
    for perm in itertools.permutations(range(n)):
        for dirs in itertools.product((0, 1), repeat=n):
            best = min(best, lane_order.tour_cost([2 * i + d for i, d in zip(perm, dirs)], costs, start, end))
    return best


def _random_instance(rng, n):
    m = 2 * n
    costs = rng.uniform(10, 100, (m, m))
    lane = np.arange(m) // 2
    costs[lane[:, None] == lane[None, :]] = np.inf
    return costs, rng.uniform(0, 50, m), rng.uniform(0, 50, m)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_held_karp_finds_the_brute_force_optimum_and_visits_each_lane_once(n):
    rng = np.random.default_rng(n)
    for _ in range(3):
        costs, start, end = _random_instance(rng, n)
        tour = lane_order.held_karp(costs, start, end) if n > 1 else lane_order.shortest_tour(costs, start, end, [0])[0]
        assert sorted(v // 2 for v in tour) == list(range(n))
        assert lane_order.tour_cost(tour, costs, start, end) == pytest.approx(_brute_force(costs, start, end))


def test_the_tour_is_never_longer_than_the_order_it_starts_from():
    rng = np.random.default_rng(7)
    costs, start, end = _random_instance(rng, 6)
    initial = [0, 2, 4, 6, 8, 10]
    tour, how = lane_order.shortest_tour(costs, start, end, initial)
    assert how.startswith("exact")
    assert lane_order.tour_cost(tour, costs, start, end) <= lane_order.tour_cost(initial, costs, start, end)


def test_above_the_exact_limit_or_tools_returns_a_whole_tour_no_longer_than_the_racetrack_one():
    pytest.importorskip("ortools")
    n = lane_order.EXACT_LANES + 2
    lanes = layout(Field.from_vertices([(0, 0), (400, 0), (400, 20.0 * n), (0, 20.0 * n)]), 0.0, 20.0,
                   DepositEdge(swath_m=20.0))
    assert len(lanes) == n
    legs, info = order_lanes(lanes, 20.0, 30.0, 10.0, start_xy=(-50.0, -50.0), optimise=True)
    assert sorted(g.lane for g in legs) == list(range(n))
    assert info["order"].startswith(("OR-tools", "best racetrack"))
    assert info["turn_length_m"] <= info["racetrack_turn_length_m"] + 1e-6
    # a count of solutions, not a time, bounds the search: the same order again
    again, _ = order_lanes(lanes, 20.0, 30.0, 10.0, start_xy=(-50.0, -50.0), optimise=True)
    assert [g.node for g in again] == [g.node for g in legs]


def test_the_optimised_order_joins_lanes_no_longer_than_the_racetrack_order_on_a_small_field():
    lanes = layout(Field.from_vertices([(0, 0), (300, 0), (300, 200), (0, 200)]), 0.0, 28.7, DepositEdge(swath_m=20.0))
    plain, base = order_lanes(lanes, 25.0, 32.8, 10.0, start_xy=(-50.0, -50.0))
    legs, info = order_lanes(lanes, 25.0, 32.8, 10.0, start_xy=(-50.0, -50.0), optimise=True)
    assert info["order"] == "exact (Held-Karp)"
    assert info["turn_length_m"] <= base["turn_length_m"] + 1e-9
    assert {g.lane for g in legs} == set(range(len(lanes)))
    # every leg is its lane flown in the direction it says
    for g in legs:
        assert np.allclose(g.entry, flown(lanes, g.lane, g.forward, 10.0).entry)


def test_lanes_are_the_fewest_whose_strips_cover_the_width_at_the_spacing():
    # 100 m at most 28.7 m apart: ceil(0.99 * 100 / 28.7) = 4 lanes, 25 m strips, the outer ones 12.5 m in
    n, inset, step = lane_count(100.0, 28.7, DepositEdge(swath_m=20.0))
    assert (n, inset, step) == (4, pytest.approx(12.5), pytest.approx(25.0))
    # 201 m: 7 strips of 28.7 m cover 200.9 m (99.95 %); the gaussian of FWHM 40 m keeps the CV low
    n, inset, step = lane_count(201.0, 28.7, DepositEdge(swath_m=40.0))
    assert (n, step) == (7, pytest.approx(28.7))
    assert inset == pytest.approx(0.5 * (201.0 - 6 * 28.7))


def test_an_extra_lane_is_laid_when_the_edges_fall_off_would_break_the_cv_limit():
    # 200 m at 28.7 m with a 20 m gaussian: 7 lanes give CV 0.266 > 0.25 (the edges), 8 give 0.171
    edge = DepositEdge(swath_m=20.0)
    assert edge.cv(200.0, 7, 0.5 * 200 / 7, 200 / 7) == pytest.approx(0.266, abs=1e-3)
    assert lane_count(200.0, 28.7, edge)[0] == 8
    why = count_reason(200.0, 28.7, edge)
    assert "7 would cover the width" in why and "0.266 > 0.25" in why
    relaxed = DepositEdge(swath_m=20.0, cv_limit=0.27)
    assert lane_count(200.0, 28.7, relaxed)[0] == 7


def test_the_survey_rule_keeps_its_fixed_inset():
    assert lane_count(200.0, 28.7, 10.0) == (8, 10.0, pytest.approx(180.0 / 7))


def test_abutting_footprints_are_not_lost_from_the_union():
    # lanes exactly one strip apart: GEOS dropped half the field from the plain union
    field = Field.from_vertices([(0, 0), (200, 0), (200, 600), (0, 600)])
    lanes = layout(field, bearing_to_math(0.0), 28.7, DepositEdge(swath_m=20.0))
    assert len(lanes) == 8
    outside, missed = _footprint_errors(field, lanes, 25.0)
    assert outside == pytest.approx(0.0, abs=1e-3) and missed == pytest.approx(0.0, abs=1e-3)
