import math

import numpy as np
import pytest

from agrifly import AgriflyInputError, Bounds, FixedWing, GaussianHills, PathEncoding, PathProblem, Weights
from agrifly.flight.geometry import climb_angles, turn_radii
from agrifly.planning.problem import altitude_fluctuation, path_length, pitch_cost, turning_cost

FLAT = GaussianHills(np.zeros((0, 5)), Bounds(-100, 300, -100, 300), name="flat")


def straight(n=11, rise=30.0):
    s = np.linspace(0, 1, n)
    return np.column_stack([40 * s, 0 * s, 10 + rise * s])


def test_straight_line_terms_by_hand():
    p = straight(11, rise=30.0)  # 40 m across, 30 m up: 50 m long
    assert path_length(p) == pytest.approx(50.0)
    assert turning_cost(p) == pytest.approx(-9.0)  # -(M - 2) for no turn
    assert pitch_cost(p) == pytest.approx(10 * math.atan2(3, 4))
    z = 10 + 30 * np.linspace(0, 1, 11)
    assert altitude_fluctuation(p) == pytest.approx(np.sum(np.abs(z - 25.0)))
    assert altitude_fluctuation(p) == pytest.approx(3 * (2 + 4 + 6 + 8 + 10) * 2 / 2)


def test_right_angle_turn_by_hand():
    p = np.array([[0.0, 0, 5], [10, 0, 5], [10, 10, 5]])
    assert path_length(p) == pytest.approx(20.0)
    assert turning_cost(p) == pytest.approx(0.0)  # cos(pi/2) - cos(90 deg) = 0
    assert pitch_cost(p) == 0.0
    assert altitude_fluctuation(p) == 0.0
    # fillet: R tan(45 deg) <= 10 / 2  ->  R = 5
    assert turn_radii(p)[0] == pytest.approx(5.0)


def test_u_turn_and_straight_radii():
    p = np.array([[0.0, 0, 0], [10, 0, 0], [0, 0, 0]])
    assert turning_cost(p) == pytest.approx(1.0)  # reversal: -cos(pi) = 1
    assert turn_radii(p)[0] == pytest.approx(0.0, abs=1e-6)
    assert np.isinf(turn_radii(straight())).all()


def test_dense_circle_radius_tends_to_its_radius():
    a = np.linspace(0, np.pi / 2, 400)
    p = np.column_stack([50 * np.cos(a), 50 * np.sin(a), np.zeros_like(a)])
    assert turn_radii(p) == pytest.approx(np.full(398, 50.0), rel=1e-4)


def test_climb_angles_signed():
    p = np.array([[0.0, 0, 0], [10, 0, 10], [20, 0, 0]])
    assert climb_angles(p) == pytest.approx([math.pi / 4, -math.pi / 4])


def test_terms_are_batched():
    p = np.stack([straight(), straight(rise=0.0)])
    assert path_length(p).shape == (2,)
    assert path_length(p)[1] == pytest.approx(40.0)


def problem(**kw):
    enc = PathEncoding(FLAT, (0, 0, 10), (200, 200, 30))
    return PathProblem(enc, **kw)


def test_objective_is_the_weighted_sum():
    prob = problem(weights=Weights(0.3, 0.3, 0.65, 1.0))
    X = np.concatenate([np.zeros(5), np.linspace(10, 30, 7)[1:-1]])  # a straight climb, feasible
    path = prob.encoding.decode(X)
    terms = prob.terms_of_paths(path)
    expected = 0.3 * terms["F1"] + 0.3 * terms["F2"] + 0.65 * terms["F3"] + 1.0 * terms["F4"]
    assert prob.objective_of_paths(path) == pytest.approx(expected)
    assert prob.violation_of_paths(path) == 0.0
    assert prob.evaluate(X) == pytest.approx(expected)
    assert terms["F1"] == pytest.approx(math.sqrt(2 * 200**2 + 20**2), rel=1e-9)


def test_single_term_weights():
    X = np.concatenate([np.zeros(5), np.linspace(10, 30, 7)[1:-1]])
    only_length = problem(weights=Weights(1, 0, 0, 0))
    assert only_length.evaluate(X) == pytest.approx(only_length.terms_of_paths(only_length.encoding.decode(X))["F1"])


def test_collision_penalty_ranks_by_depth():
    hill = GaussianHills(np.array([[100, 100, 60, 30, 30.0]]), Bounds(0, 200, 0, 200))
    enc = PathEncoding(hill, (0, 0, 10), (200, 200, 30), n_nodes=1)
    prob = PathProblem(enc, kinematic_penalty=False)
    # one node on the hill top, h above ground; paths below the hill's flanks collide
    straight_line = np.array([[0.0, 0, 10], [200, 200, 30]])
    flat_low = np.linspace(straight_line[0], straight_line[1], 50)
    deeper = flat_low.copy()
    deeper[:, 2] -= 5
    v_low, v_deep = prob.violation_of_paths(np.stack([flat_low, deeper]))
    assert 0 < v_low < v_deep
    c_low, c_deep = prob.cost_of_paths(np.stack([flat_low, deeper]))
    assert 1e4 < c_low < c_deep


def test_kinematic_penalty_switch():
    # a sharp zig-zag on flat ground: clear of the terrain but tighter than R_min
    enc = PathEncoding(FLAT, (0, 0, 10), (200, 200, 30))
    zigzag = np.array([60.0, -60, 60, -60, 60, 20, 20, 20, 20, 20])
    on = PathProblem(enc, kinematic_penalty=True)
    off = PathProblem(enc, kinematic_penalty=False)
    assert off.violation_of_paths(enc.decode(zigzag)) == 0.0
    assert on.violation_of_paths(enc.decode(zigzag)) > 0.0
    assert on.evaluate(zigzag) > off.evaluate(zigzag) + 1e4


def test_weights_validation():
    assert Weights.parse("0.3,0.3,0.65,1").as_tuple() == (0.3, 0.3, 0.65, 1.0)
    with pytest.raises(AgriflyInputError, match="w2 must lie in \\[0, 1e6\\]"):
        Weights(0.3, -0.1, 0.65, 1.0)
    with pytest.raises(AgriflyInputError, match="w4 must be a finite number"):
        Weights(0.3, 0.3, 0.65, float("nan"))
    with pytest.raises(AgriflyInputError, match="at least one weight"):
        Weights(0, 0, 0, 0)
    with pytest.raises(AgriflyInputError, match="four numbers"):
        Weights.parse("1,2,3")
    with pytest.raises(AgriflyInputError, match="four numbers"):
        Weights.parse("a,b,c,d")


def test_evaluate_batched_equals_single():
    prob = problem(aircraft=FixedWing())
    rng = np.random.default_rng(5)
    X = prob.lower + rng.random((3, 4, prob.dim)) * (prob.upper - prob.lower)
    batch = prob.evaluate(X)
    assert batch.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            assert batch[i, j] == prob.evaluate(X[i, j])


def test_band_time_by_hand_and_its_weight():
    from agrifly import Bounds, GaussianHills, make_problem
    from agrifly.flight.geometry import Segments
    from agrifly.planning.problem import band_time

    flat = GaussianHills(np.zeros((0, 5)), Bounds(0, 200, 0, 200), name="flat")
    path = np.array([[0.0, 0, 20], [50, 0, 20], [100, 0, 20], [150, 0, 40], [200, 0, 40]])
    ac = FixedWing()  # band 8-30 m, 15 m/s
    # segment mid-heights 20, 20, 30 (inside: the band is closed), 40 (outside, 50 m long)
    assert band_time(path[:, 2], Segments.of(path), ac) == pytest.approx(50 / 15)
    plain = make_problem(flat, (0, 0, 20), (200, 0, 40))
    weighted = make_problem(flat, (0, 0, 20), (200, 0, 40), band_weight=3.0)
    assert weighted.objective_of_paths(path) == pytest.approx(plain.objective_of_paths(path) + 3.0 * 50 / 15)
    with pytest.raises(AgriflyInputError, match="band_weight must lie in \\[0, 1e6\\]"):
        make_problem(flat, (0, 0, 20), (200, 0, 40), band_weight=-1)
