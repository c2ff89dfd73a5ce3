"""A whole mission's feasibility over its sorties: the worst of each figure, the obstacles' too."""

from dataclasses import replace

import numpy as np

from agrifly.flight.aircraft import FixedWing
from agrifly.flight.feasibility import check_path, combine_reports
from agrifly.flight.hazards import Hazards
from agrifly.terrain.site import Site


def test_the_closest_approach_to_each_obstacle_is_that_of_any_sortie():
    """A cover's report had kept sortie 1's obstacle figures: a zone 15.85 m from it, while sortie 10 came
    within 7.68 m (2026-12-25)."""
    base = check_path(np.array([[20.0, 20.0, 80.0], [120.0, 20.0, 80.0]]), Site.of("map1").terrain, FixedWing())
    zone = lambda d, ok=True: {"kind": "no-fly zone", "name": "z", "ok": ok, "closest_m": d, "needed_m": 5.0,  # noqa: E731
                               "at": [0.0, d]}
    wire = lambda a: {"kind": "wire", "name": "w", "ok": True, "above_m": a, "needed_m": 5.0, "at": [1.0, 1.0]}  # noqa: E731
    far = {"kind": "wire", "name": "w", "ok": True, "above_m": None, "needed_m": 5.0, "at": None}
    a = replace(base, hazards=[zone(15.85), far])
    b = replace(base, hazards=[zone(7.68), wire(12.0)])
    c = replace(base, hazards=[zone(9.0), wire(6.0)])
    both = combine_reports([a, b, c], [0.0, 100.0, 200.0])
    assert [e.get("closest_m", e.get("above_m")) for e in both.hazards] == [7.68, 6.0]
    assert both.hazards_ok and all(e["ok"] for e in both.hazards)
    broken = combine_reports([a, replace(base, hazards=[zone(3.0, ok=False), far], hazards_ok=False, feasible=False)],
                             [0.0, 100.0])
    assert not broken.hazards_ok and not broken.feasible and broken.hazards[0] == {**zone(3.0), "ok": False}
    assert Hazards.worst([[far], [far]]) == [far]


def test_a_hairpin_is_a_hairpin_though_its_apex_is_sampled_twice():
    """A repeated sample had made both vertices at a hairpin's apex look straight (a zero-length segment), and
    the path pass its turn check (``agrifly export`` wrote its files, exit 0)."""
    from agrifly.terrain.base import GridTerrain

    flat = GridTerrain(np.zeros((3, 3)), cell=500.0)
    hairpin = np.array([[100.0, 100.0, 20.0], [300.0, 100.0, 20.0], [100.0, 100.5, 20.0]])
    twice = np.insert(hairpin, 2, hairpin[1], axis=0)
    once, r = check_path(hairpin, flat, FixedWing()), check_path(twice, flat, FixedWing())
    assert not r.turn_ok and not r.feasible and r.min_turn_radius_m == once.min_turn_radius_m < 1.0
    assert r.to_dict()["where"]["turn"]["sample"] in (1, 2)  # the apex, either of its two samples
