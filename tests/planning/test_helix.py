"""Helical climbs and descents (agrifly.planning.helix): exact geometry on flat ground, the checks on
the helix, plans that need them and plans that do not."""

import math

import numpy as np
import pytest

from agrifly import AgriflyInputError, Bounds, GaussianHills, plan
from agrifly.flight.aircraft import FixedWing
from agrifly.flight.feasibility import check_path
from agrifly.flight.geometry import without_repeats
from agrifly.planning.encoding import TerrainFollowingEncoding
from agrifly.planning.helix import HelicalEncoding
from agrifly.spec import SearchSettings

FLAT = GaussianHills(np.zeros((0, 5)), Bounds(-600, 1600, -1100, 1100), name="flat")
#: the paper's aircraft with a 6 deg climb and a ceiling the helices may use: a 1 km route climbs
#: at most 1000 tan(5.5 deg) = 96 m, so a 300 m climb needs circles
AIRCRAFT = FixedWing(max_climb_deg=6.0, max_agl_m=400.0)
START, HIGH_END = (0.0, 0.0, 30.0), (1000.0, 0.0, 330.0)


def helical(end=HIGH_END, **kw):
    return HelicalEncoding(FLAT, START, end, aircraft=AIRCRAFT, **kw)


def vector(enc, turns):
    """The direct line at the bottom of the height range, with the given turns per node."""
    n = enc.n_nodes
    return np.concatenate([np.zeros(n), np.full(n, enc.height_bounds[0]), np.asarray(turns, float)])


def node_turns(per_node, at_start=0, at_end=0):
    return [at_start, *per_node, at_end]


def test_a_helix_is_a_circle_of_the_curve_radius_back_to_its_tangent_point():
    enc = helical()
    path = enc.decode(vector(enc, node_turns([0, 0, 2, 0, 0])))
    assert path.shape == (enc.samples_per_path, 3)
    (h,) = enc.helices(vector(enc, node_turns([0, 0, 2, 0, 0])))
    assert h["station"] == "node 3" and h["turns"] == 2 and h["direction"] == "left"
    r = enc.helix_radius_m
    assert r == pytest.approx(1.5 * AIRCRAFT.r_min_m)
    _, track_pos, slot_pos = enc._layout
    i = enc._layout[0][3]
    tangent = path[track_pos[i]]
    # the direct line runs east: a left circle is centred one radius north of the tangent point
    assert h["centre"] == pytest.approx([tangent[0], tangent[1] + r], abs=1e-9)
    ring = path[slot_pos[3]]
    assert np.hypot(ring[:, 0] - h["centre"][0], ring[:, 1] - h["centre"][1]) == pytest.approx(r, abs=1e-9)
    assert ring[-1, :2] == pytest.approx(tangent[:2], abs=1e-9)  # two full turns end where they began
    # the climb happens on the circle: the altitude rises along it within the limit less its margin
    assert ring[-1, 2] - tangent[2] == pytest.approx(h["climb_m"]) and h["climb_m"] > 100.0


def test_unused_helices_repeat_their_tangent_point_and_leave_the_terrain_following_path():
    enc = helical(end=(1000.0, 0.0, 60.0))
    plain = TerrainFollowingEncoding(FLAT, START, (1000.0, 0.0, 60.0), aircraft=AIRCRAFT)
    X = vector(enc, node_turns([0] * 5))
    path = without_repeats(enc.decode(X))
    assert path.shape == (enc.n_samples, 3)
    assert path == pytest.approx(plain.decode(X[: plain.dim]), abs=1e-9)
    assert enc.helices(X) == []


def test_the_ground_under_a_population_is_each_samples_own_whether_computed_or_repeated():
    """The heights are computed for the track and the looped stations only, the rest taken from
    their tangent point: bit for bit what computing every sample gives."""
    from agrifly.terrain.base import height_clamped
    from agrifly.terrain.presets import get_map

    hills = get_map("map3")
    enc = HelicalEncoding(hills, (0.0, 0.0, 10.0), (200.0, 200.0, 30.0), aircraft=AIRCRAFT)
    rng = np.random.default_rng(3)
    X = rng.uniform(enc.lower, enc.upper, (40, enc.dim))
    X[:30, 2 * enc.n_nodes:] *= rng.random((30, enc.n_nodes + 2)) < 0.2  # most stations without a loop
    x, y, *_, ground = enc._derive_rows(X)
    assert ground.shape == (40, enc.samples_per_path)
    assert np.array_equal(ground, height_clamped(hills, x, y))


def test_a_climb_too_steep_for_the_route_is_flown_in_circles_that_pass_every_check():
    enc = helical()
    plain = TerrainFollowingEncoding(FLAT, START, HIGH_END, aircraft=AIRCRAFT)
    up_start, _ = plain.end_raises(vector(enc, node_turns([0] * 5))[: plain.dim])
    assert up_start > 150.0  # the start would have to be that much higher without circles
    # 2 pi 49 m per turn at tan(5.5 deg): 30 m of climb each; 96 m on the route: 8 turns give the 300 m
    X = vector(enc, node_turns([2, 2, 2, 1, 0], at_start=2))
    assert enc.end_raises(X)[0] == 0.0
    report = check_path(without_repeats(enc.decode(X)), FLAT, AIRCRAFT)
    assert report.feasible, report.problems()
    assert report.min_turn_radius_m >= AIRCRAFT.r_min_m and report.max_climb_deg <= AIRCRAFT.max_climb_deg


def test_plan_circles_only_when_the_height_demands_it():
    flown = plan(FLAT, START, HIGH_END, aircraft=AIRCRAFT, seed=0)
    assert flown.feasibility.feasible, flown.why_not_flyable()
    assert flown.helices and sum(h["climb_m"] for h in flown.helices) > 100.0
    assert flown.summary()["helices"] == flown.helices
    never = plan(FLAT, START, HIGH_END, aircraft=AIRCRAFT, seed=0, helices="never", restarts=0)
    assert not never.feasibility.feasible and "climb limit leaves the start" in never.why_not_flyable()
    gentle = plan(FLAT, START, (1000.0, 0.0, 60.0), aircraft=AIRCRAFT, seed=0)
    assert gentle.helices is None and "helices" not in gentle.summary()


def test_bad_helix_settings_are_refused():
    with pytest.raises(AgriflyInputError, match="helices must be one of auto, never, always"):
        SearchSettings(helices="sometimes")
    with pytest.raises(AgriflyInputError, match="max_turns"):
        helical(max_turns=0)


def test_the_helix_step_keeps_the_entry_kink_above_the_turn_radius():
    # a short mission samples its track densely: the helix is sampled finer so that the kink where the
    # track meets the circle (half a step) still allows a fillet of R_min on a track segment
    enc = helical(end=(400.0, 0.0, 160.0))
    spacing = 400.0 / (enc.n_samples - 1)
    step = 2 * math.pi * enc.max_turns / enc.slot_samples
    assert spacing / (2 * math.tan(step / 4)) >= AIRCRAFT.r_min_m
