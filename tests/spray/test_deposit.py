import math

import numpy as np
import pytest

from agrifly import AgriflyInputError, Bounds, FixedWing, GaussianHills
from agrifly.spray.deposit import CoverageGrid, coverage_counts, deposition, polygon_mask
from agrifly.spray.indicators import deposition_stats, indicators
from agrifly.spray.evaluate import IrrigationSettings, evaluate_irrigation

GRID = CoverageGrid(Bounds(0, 200, 0, 200), 1.0)
FLAT = GaussianHills(np.zeros((0, 5)), Bounds(0, 200, 0, 200), name="flat")


def line(a, b, n):
    return np.linspace(a, b, n)


@pytest.mark.parametrize("n", [2, 11, 37, 201])
def test_one_straight_pass_covers_its_rectangle_exactly(n):
    # 100 m long, 20 m swath: cell centres x in 10.5..109.5, y in 40.5..59.5
    counts = coverage_counts(line([10, 50], [110, 50], n), GRID, 20.0, "passes")
    assert counts.sum() == 2000 and counts.max() == 1
    assert counts[40:60, 10:110].all()
    r = indicators(counts)
    assert r["coverage_rate"] == 2000 / 40000
    assert r["overlap_ratio"] == 0.0
    assert r["uniformity"] == 1.0


def test_diagonal_pass_counts_the_cell_centres_in_its_rectangle():
    a, b = np.array([30.0, 30.0]), np.array([170.0, 170.0])
    X, Y = GRID.centres()
    u = (b - a) / np.linalg.norm(b - a)
    s = (X - a[0]) * u[0] + (Y - a[1]) * u[1]
    q = (Y - a[1]) * u[0] - (X - a[0]) * u[1]
    brute = np.count_nonzero((s >= 0) & (s <= np.linalg.norm(b - a)) & (np.abs(q) <= 10))
    for n in (2, 7, 50):
        counts = coverage_counts(line(a, b, n), GRID, 20.0)
        assert counts.sum() == brute
    assert brute == pytest.approx(140 * math.sqrt(2) * 20, rel=0.03)  # the area, up to lattice effects


def test_two_parallel_passes_overlapping_by_8_m():
    passes = np.stack([line([10, 50], [110, 50], 21), line([110, 62], [10, 62], 21)])
    counts = coverage_counts(passes, GRID, 20.0).sum(axis=0)  # two spray lines of one mission
    r = indicators(counts, c_ideal=1)
    assert r["covered_cells"] == 100 * (20 + 20 - 8)
    assert r["overlap_ratio"] == 100 * 8 / 40000
    assert r["coverage_rate"] == 3200 / 40000
    mu = (2400 * 1 + 800 * 2) / 3200
    sigma = math.sqrt((2400 * (1 - mu) ** 2 + 800 * (2 - mu) ** 2) / 3200)
    assert r["uniformity"] == pytest.approx(1 - sigma / mu)
    assert indicators(counts, c_ideal=2)["overlap_ratio"] == 0.0


def test_doubling_back_counts_twice_in_passes_mode():
    out = line([10, 50], [110, 50], 26)
    back = np.concatenate([out, out[::-1][1:]])
    counts = coverage_counts(back, GRID, 20.0, "passes")
    assert counts[50, 50] == 2 and counts[45, 30] == 2
    # beyond the turn point the boom sweeps once, continuously
    assert counts[50, 115] == 1
    assert counts.max() == 2


def test_sample_spacing_changes_samples_counts_but_not_passes():
    coarse = line([10, 50], [110, 50], 11)
    fine = line([10, 50], [110, 50], 101)
    assert np.array_equal(coverage_counts(coarse, GRID, 20.0, "passes"), coverage_counts(fine, GRID, 20.0, "passes"))
    c_coarse = coverage_counts(coarse, GRID, 20.0, "samples")
    c_fine = coverage_counts(fine, GRID, 20.0, "samples")
    assert c_fine.max() > c_coarse.max()
    # the cell centred at (60.5, 50.5) has the samples at x = 51..70 within 10 m (1 m spacing),
    # but only those at x = 60 and 70 when they are 10 m apart
    assert c_fine[50, 60] == 20 and c_coarse[50, 60] == 2


def test_quarter_circle_turn_has_no_gaps_and_the_annulus_area():
    a = np.linspace(0, math.pi / 2, 80)
    arc = np.column_stack([100 + 50 * np.cos(a), 100 + 50 * np.sin(a)])
    counts = coverage_counts(arc, GRID, 20.0)
    assert counts.max() == 1
    assert counts.sum() == pytest.approx(math.pi / 4 * (60**2 - 40**2), rel=0.01)


def test_batched_equals_single():
    rng = np.random.default_rng(0)
    paths = np.cumsum(rng.normal(0, 3, (70, 40, 2)), axis=1) + 100  # 70 random walks: threaded path
    batch = coverage_counts(paths, GRID, 12.0)
    for k in (0, 33, 69):
        assert np.array_equal(batch[k], coverage_counts(paths[k], GRID, 12.0))


def test_polygon_target():
    square = [(50, 50), (150, 50), (150, 150), (50, 150)]
    mask = polygon_mask(GRID, square)
    assert mask.sum() == 100 * 100
    counts = coverage_counts(line([0, 100], [200, 100], 41), GRID, 20.0)
    r = indicators(counts, mask)
    assert r["target_cells"] == 10000 and r["coverage_rate"] == 100 * 20 / 10000
    triangle = polygon_mask(GRID, [(0, 0), (200, 0), (0, 200)])
    assert triangle.sum() == pytest.approx(20000, abs=200)


def test_degenerate_inputs():
    counts = coverage_counts(line([300, 300], [400, 300], 5), GRID, 20.0)  # entirely off the map
    r = indicators(counts)
    assert r == {"coverage_rate": 0.0, "overlap_ratio": 0.0, "uniformity": 0.0, "target_cells": 40000,
                 "covered_cells": 0}
    with pytest.raises(AgriflyInputError, match="holds no grid cell"):
        indicators(counts, np.zeros(GRID.shape, bool))
    with pytest.raises(AgriflyInputError, match="counting must be one of passes, samples"):
        coverage_counts(line([0, 0], [1, 1], 3), GRID, 20.0, "cells")
    with pytest.raises(AgriflyInputError, match="at least 3"):
        polygon_mask(GRID, [(0, 0), (1, 1)])
    with pytest.raises(AgriflyInputError, match="too large"):
        CoverageGrid(Bounds(0, 1e5, 0, 1e5), 1.0)


def test_deposition_integral_and_trapezoid_overlap_is_flat():
    q, v = 18.0, 15.0
    dose = deposition(line([10, 100], [190, 100], 60), GRID, 20.0, q, v, "gaussian")
    # across the track, the deposit integrates to Q / V (L/m) -> in L/ha x m: Q/60/V x 1e4
    assert dose[:, 100].sum() * 1.0 == pytest.approx(q / 60 / v * 1e4, rel=1e-3)
    sigma = 20 / 2.3548200450309493  # full width at half maximum = swath
    peak = q / 60 / v * 1e4 / (sigma * math.sqrt(2 * math.pi))
    assert dose[100, 100] == pytest.approx(peak * math.exp(-0.5 * (0.5 / sigma) ** 2), rel=1e-9)  # centre 0.5 m off
    # trapezoid passes exactly one swath apart sum to a flat deposit equal to the nominal rate
    passes = np.stack([line([10, 80], [190, 80], 40), line([10, 100], [190, 100], 40), line([10, 120], [190, 120], 40)])
    total = deposition(passes, GRID, 20.0, q, v, "trapezoid").sum(axis=0)
    nominal = q / 60 / v / 20 * 1e4
    assert total[85:115, 50:150] == pytest.approx(np.full((30, 100), nominal), rel=1e-6)


def test_deposition_reaches_3_5_half_swaths_across_whatever_the_heading():
    """The Gaussian deposit stops 3.5 half-swaths (4.1 sigma) across the track in every direction: a
    pass's total is Q / V times its length less the tails' 2 (1 - Phi(4.12)) = 3.8e-5 of the mass,
    the same east-west and at 30 degrees (a square window of cells once made it depend on the heading)."""
    q, v, w = 18.0, 15.0, 20.0
    tail = math.erfc(3.5 * 10 / (w / 2.3548200450309493) / math.sqrt(2))  # both tails beyond 35 m
    c, sn = math.cos(math.radians(30)), math.sin(math.radians(30))
    for a, b in (((20, 100), (180, 100)), ((100 - 80 * c, 100 - 80 * sn), (100 + 80 * c, 100 + 80 * sn))):
        dose = deposition(line(a, b, 50), GRID, w, q, v, "gaussian")
        litres = dose.sum() * 1e-4  # L/ha over 1 m^2 cells
        assert litres == pytest.approx(q / 60 / v * 160 * (1 - tail), rel=1e-3)
        x, y = np.meshgrid(np.arange(200) + 0.5, np.arange(200) + 0.5)
        across = np.abs((x - 100) * (b[1] - a[1]) - (y - 100) * (b[0] - a[0])) / 160
        along = np.abs((x - 100) * (b[0] - a[0]) + (y - 100) * (b[1] - a[1])) / 160
        assert dose[across > 35 + 1e-6].max() == 0.0 and dose[(across < 34) & (along < 79)].min() > 0


def test_deposition_does_not_depend_on_the_block_of_segments(monkeypatch):
    """Segments are deposited in blocks; each cell receives its segments' deposits in the path's order
    whatever the block, so the sums are the same to the last bit (and a segment of no length adds nothing)."""
    from agrifly.spray import deposit

    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(0, 2, (300, 2)), axis=0) + 100
    path[50] = path[49]
    swath = rng.uniform(5, 25, 300)
    whole = deposition(path, GRID, swath, 18.0, 15.0)
    assert np.isfinite(whole).all() and whole.sum() > 0
    for cells in (1, 5000):  # one segment, then a few, per block
        monkeypatch.setattr(deposit, "DOSE_BLOCK_CELLS", cells)
        assert np.array_equal(deposition(path, GRID, swath, 18.0, 15.0), whole)


def test_deposition_stats_by_hand():
    s = deposition_stats(np.array([[2.0, 2.0], [2.0, 2.0]]), nominal_lpha=2.0)
    assert s["cv"] == 0.0 and s["cu"] == 1.0 and s["underdosed_share"] == 0.0
    s = deposition_stats(np.array([0.0, 2.0, 1.0, 1.0]), nominal_lpha=2.0)
    assert s["mean_lpha"] == 1.0
    assert s["cu"] == pytest.approx(1 - (1 + 1 + 0 + 0) / 4)
    assert s["cv"] == pytest.approx(math.sqrt(0.5))
    assert s["underdosed_share"] == 0.25  # below 1.0 = half the nominal
    zero = deposition_stats(np.zeros(4))
    assert zero["cv"] == 0.0 and zero["cu"] == 0.0 and zero["underdosed_share"] == 1.0


def test_irrigation_report_and_cone_swath():
    path3 = np.column_stack([line([10, 100], [110, 100], 21), np.full(21, 15.0)])
    fixed = evaluate_irrigation(path3, FLAT, FixedWing())
    assert fixed["coverage_rate"] == 2000 / 40000 and fixed["counting"] == "passes"
    for key in ("coverage_rate", "overlap_ratio", "uniformity", "counting", "swath_m", "cell_m", "c_ideal"):
        assert key in fixed
    assert fixed["deposition"]["nominal_lpha"] == pytest.approx(10.0)
    high = path3.copy()
    high[:, 2] = 30.0  # twice the cone's reference height: twice the swath
    cone = evaluate_irrigation(high, FLAT, FixedWing(), IrrigationSettings(swath_model="cone", reference_agl_m=15))
    assert cone["covered_cells"] == 4000
    samples = evaluate_irrigation(path3, FLAT, FixedWing(), IrrigationSettings(counting="samples"))
    assert samples["counting"] == "samples" and samples["overlap_ratio"] > 0
    with pytest.raises(AgriflyInputError, match="c_ideal must be >= 0"):
        IrrigationSettings(c_ideal=-1)
    with pytest.raises(AgriflyInputError, match="swath must be > 0"):
        IrrigationSettings(swath_m=0)


def test_on_a_dem_cr_and_or_are_shares_of_the_terrain_not_of_the_swath_corridor():
    from agrifly import GridTerrain
    from agrifly.terrain.presets import get_map

    flat = GridTerrain(np.zeros((21, 21)), cell=10.0)  # a flat 200 m square
    one = np.column_stack([np.linspace(0, 200, 101), np.full(101, 100.0), np.full(101, 15.0)])
    r = evaluate_irrigation(one, flat)
    # a 20 m swath over 200 m: 4,000 of the square's 40,000 m^2 (it reported 0.909, the corridor's share)
    assert r["coverage_rate"] == 0.1 and r["overlap_ratio"] == 0.0 and r["uniformity"] == 1.0
    assert r["grid"]["spans"] == "swath corridor" and r["grid"]["cells"] == [200, 22]  # the grid stays sparse
    assert r["target"]["cells"] == 40_000 and r["target"]["area_m2"] == 40_000.0
    assert r["target"]["area"].startswith("the terrain read")
    back = np.vstack([one, one[::-1]])  # there and back: every sprayed cell twice
    r2 = evaluate_irrigation(back, flat)
    assert r2["coverage_rate"] == 0.1 and r2["overlap_ratio"] == 0.1
    # a polygon target keeps its own area; the preset maps their whole map (Table 8 unchanged)
    poly = evaluate_irrigation(one, flat, polygon=[(0, 80), (200, 80), (200, 120), (0, 120)])
    assert poly["target"]["area"] == "the target polygon" and poly["coverage_rate"] == 0.5
    assert evaluate_irrigation(one, get_map("map1"))["target"]["area"] == "the map"


def test_a_path_wholly_off_the_terrain_is_refused_not_scored_zero():
    """The library had scored it coverage 0.0, where ``agrifly evaluate`` refuses it (found by a review helper)."""
    from agrifly.spray.evaluate import evaluate_irrigation
    from agrifly.terrain.presets import get_map

    path = np.array([[300.0, 10.0, 20.0], [400.0, 10.0, 20.0]])  # map1 is 200 m square
    with pytest.raises(AgriflyInputError, match="the path lies entirely outside the terrain"):
        evaluate_irrigation(path, get_map("map1"))


def test_a_target_polygon_is_taken_in_the_command_lines_form_and_a_self_crossing_one_refused():
    """``evaluate_irrigation`` had scored a bow-tie by the even-odd rule (two triangles, the user's field
    nowhere) and refused the ``"X1,Y1;X2,Y2;..."`` text that ``agrifly evaluate --polygon`` takes."""
    from agrifly import GridTerrain

    flat = GridTerrain(np.zeros((21, 21)), cell=10.0)
    one = np.column_stack([np.linspace(0, 200, 101), np.full(101, 100.0), np.full(101, 15.0)])
    as_text = evaluate_irrigation(one, flat, polygon="0,80;200,80;200,120;0,120")
    assert as_text["coverage_rate"] == 0.5 and as_text["target"]["area"] == "the target polygon"
    with pytest.raises(AgriflyInputError, match=r"the target polygon is not a simple polygon \(Self-intersection"):
        evaluate_irrigation(one, flat, polygon=[(0, 0), (200, 200), (200, 0), (0, 200)])
    with pytest.raises(AgriflyInputError, match="the target polygon needs at least three X,Y vertices"):
        evaluate_irrigation(one, flat, polygon="0,0;1,1")


def test_a_segment_whose_end_lies_on_the_half_cell_grid_deposits_what_its_neighbour_in_exact_numbers_does():
    """In float32 a cell centre on the end two slices share had fallen outside both: the segment from
    (-137.5, -95.99999999999999) to (-137.5, -93.99999999999999) deposited nothing, typed as -96 and -94 it covered
    142 cells, and a cover's lane evaluated from its path.csv lost its deposit over 124 m (a review, 2026-12-25)."""
    from agrifly.terrain.base import Bounds

    grid = CoverageGrid(Bounds(-200, 100, -100, 100), 1.0)
    exact = deposition(np.array([[[-137.5, -96.0], [-137.5, -94.0]]]), grid, 20.0, 18.0, 15.0)
    rounded = deposition(np.array([[[-137.5, -95.99999999999999], [-137.5, -93.99999999999999]]]), grid, 20.0, 18.0, 15.0)
    assert (exact > 0).sum() == (rounded > 0).sum() == 142
    assert math.isclose(rounded.sum(), exact.sum(), rel_tol=1e-12)
