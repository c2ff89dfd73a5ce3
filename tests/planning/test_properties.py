"""Property-based tests (hypothesis): for any valid input, outputs are finite, shaped right,
invariant where they must be, and deterministic."""

import os

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from agrifly import Bounds, FixedWing, GaussianHills, PathEncoding, PathProblem, check_path
from agrifly.flight.geometry import turn_radii
from agrifly.planning.problem import altitude_fluctuation, path_length, pitch_cost, turning_cost
from agrifly.spray.deposit import CoverageGrid, coverage_counts
from agrifly.spray.indicators import indicators

# millimetre resolution: segments far above the float resolution (sub-1e-20 m segments vanish when
# translated, a floating-point fact, not a property of the model)
coord = st.integers(-1_000_000, 1_000_000).map(lambda v: v / 1000.0)
paths = arrays(np.float64, st.tuples(st.integers(3, 40), st.just(3)), elements=coord)
FLAT = GaussianHills(np.zeros((0, 5)), Bounds(-2000, 2000, -2000, 2000), name="flat")
# deterministic examples in CI; AGRIFLY_HYPOTHESIS_EXAMPLES=N searches N fresh random examples instead
_EXAMPLES = os.environ.get("AGRIFLY_HYPOTHESIS_EXAMPLES")
SETTINGS = settings(max_examples=int(_EXAMPLES or 60), deadline=None, derandomize=not _EXAMPLES)


@SETTINGS
@given(paths)
def test_terms_are_finite_and_bounded(p):
    f1, f2, f3, f4 = path_length(p), altitude_fluctuation(p), turning_cost(p), pitch_cost(p)
    assert all(np.isfinite(v) for v in (f1, f2, f3, f4))
    assert f1 >= 0 and f2 >= 0 and f4 >= 0
    assert -(len(p) - 2) - 1e-9 <= f3 <= len(p) - 2 + 1e-9
    assert f4 <= (len(p) - 1) * np.pi / 2 + 1e-9
    assert np.all(turn_radii(p) >= 0)


@SETTINGS
@given(paths, coord, coord, coord)
def test_translation_moves_nothing_in_the_costs(p, dx, dy, dz):
    q = p + np.array([dx, dy, dz])
    for fn in (path_length, altitude_fluctuation, turning_cost, pitch_cost):
        assert np.isclose(fn(p), fn(q), rtol=1e-7, atol=1e-6)


@SETTINGS
@given(paths)
def test_reversing_a_path_keeps_length_and_turning(p):
    r = p[::-1]
    assert np.isclose(path_length(p), path_length(r), rtol=1e-9, atol=1e-9)
    assert np.isclose(turning_cost(p), turning_cost(r), rtol=1e-9, atol=1e-9)
    assert np.isclose(pitch_cost(p), pitch_cost(r), rtol=1e-9, atol=1e-9)


@st.composite
def missions(draw):
    start = (draw(st.floats(0, 200)), draw(st.floats(0, 200)), draw(st.floats(10, 50)))
    end = (draw(st.floats(0, 200)), draw(st.floats(0, 200)), draw(st.floats(10, 50)))
    if np.hypot(end[0] - start[0], end[1] - start[1]) < 1:
        end = (200 - start[0] + 1, 200 - start[1] + 1, end[2])
        end = (min(end[0], 200), min(end[1], 200), end[2])
    return start, end, draw(st.integers(1, 8)), draw(st.integers(3, 60))


@SETTINGS
@given(missions(), st.integers(0, 2**31 - 1))
def test_encoding_endpoints_shapes_and_finite_costs(mission, seed):
    start, end, nodes, samples = mission
    hills = GaussianHills(np.array([[100, 100, 60, 30, 30.0]]), Bounds(0, 200, 0, 200))
    try:
        enc = PathEncoding(hills, start, end, n_nodes=nodes, n_samples=samples)
    except ValueError:
        return  # start and end too close horizontally: refused, as documented
    X = enc.lower + np.random.default_rng(seed).random((4, enc.dim)) * (enc.upper - enc.lower)
    path = enc.decode(X)
    assert path.shape == (4, samples, 3)
    assert np.array_equal(path[:, 0], np.broadcast_to(enc.start, (4, 3)))
    assert np.array_equal(path[:, -1], np.broadcast_to(enc.end, (4, 3)))
    costs = PathProblem(enc).evaluate(X)
    assert costs.shape == (4,) and np.all(np.isfinite(costs))
    assert np.array_equal(costs, PathProblem(enc).evaluate(X))  # deterministic
    report = check_path(path[0], hills, FixedWing())
    assert np.isfinite(report.min_clearance_m) and report.max_climb_deg >= 0 and report.max_dive_deg >= 0


@st.composite
def ground_tracks(draw):
    n = draw(st.integers(2, 25))
    pts = draw(arrays(np.float64, (n, 2), elements=st.floats(-20, 220, allow_nan=False)))
    return pts


@SETTINGS
@given(ground_tracks(), st.floats(1, 40), st.sampled_from(["passes", "samples"]))
def test_spray_metrics_are_finite_and_in_range(track, swath, counting):
    grid = CoverageGrid(Bounds(0, 200, 0, 200), 4.0)
    counts = coverage_counts(track, grid, swath, counting)
    assert counts.shape == (50, 50) and counts.min() >= 0
    r = indicators(counts)
    assert 0 <= r["coverage_rate"] <= 1 and 0 <= r["overlap_ratio"] <= r["coverage_rate"]
    assert np.isfinite(r["uniformity"]) and r["uniformity"] <= 1


@SETTINGS
@given(ground_tracks(), st.floats(1, 40))
def test_reversing_a_track_keeps_its_coverage(track, swath):
    grid = CoverageGrid(Bounds(0, 200, 0, 200), 4.0)
    a = coverage_counts(track, grid, swath, "passes")
    b = coverage_counts(track[::-1], grid, swath, "passes")
    # the same cells are sprayed; a cell on the exact boundary of a footprint may flip
    assert abs(int((a > 0).sum()) - int((b > 0).sum())) <= max(2, 0.01 * (a > 0).sum())
