"""Wind drift: closed forms of the model, mass balance, symmetry, and missions that compensate."""

import warnings

import numpy as np
import pytest

from agrifly.errors import AgriflyInputError
from agrifly.spray.deposit import CoverageGrid, deposition, straight_passes
from agrifly.spray.drift import (MAX_DRIFT_M, Spectrum, Wind, drift_distances, drifted_deposition, drifted_passes,
                                 droplet_vmd, settling_velocity, stokes_velocity)
from agrifly.spray.evaluate import evaluate_irrigation
from agrifly.terrain.base import Bounds, GridTerrain

FLAT = GridTerrain(np.zeros((61, 61)), origin=(-300.0, -300.0), cell=10.0, name="flat")
GRID = CoverageGrid(Bounds(-300, 300, -300, 300), 2.0)
ONE = Spectrum(vmd_um=300.0, gsd=1.0, bins=1)  # a single droplet size


def _pass(y0=0.0, z=10.0, n=201):
    return np.column_stack([np.linspace(-200, 200, n), np.full(n, y0), np.full(n, z)])  # eastward, 10 m up


def _centroid_y(dose):
    ys = GRID.bounds.ymin + (np.arange(GRID.ny) + 0.5) * GRID.cell_m
    col = dose[:, GRID.nx // 2]
    return float(np.sum(ys * col) / np.sum(col))


def test_settling_velocity_is_stokes_for_small_droplets_and_drag_corrected_above():
    assert settling_velocity(20e-6) == pytest.approx(stokes_velocity(20e-6), rel=0.01)
    assert settling_velocity(500e-6) < 0.3 * stokes_velocity(500e-6)
    # measured terminal velocities of water drops in air (Gunn and Kinzer 1949): 100 um 0.27, 500 um 2.06 m/s
    assert settling_velocity(100e-6) == pytest.approx(0.27, rel=0.1)
    assert settling_velocity(500e-6) == pytest.approx(2.06, rel=0.1)


def test_no_wind_is_exactly_the_still_air_deposit():
    p = _pass()
    still = deposition(p, GRID, 20.0, 18.0, 15.0)
    for wind in (None, Wind(0.0, 90.0)):
        dose, _ = drifted_deposition(p, GRID, 20.0, 18.0, 15.0, FLAT, wind)
        assert np.array_equal(dose, still)


def test_one_droplet_size_lands_wind_times_height_over_settling_downwind():
    v = float(settling_velocity(300e-6))
    dose, fig = drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(2.0, 180.0), ONE)  # from the south
    expected = 2.0 * 10.0 / v
    assert np.allclose(fig["distances"], expected)
    assert _centroid_y(dose) == pytest.approx(expected, abs=0.5)  # moved north by U h / v


def test_rising_ground_shortens_the_drift():
    slope = GridTerrain(np.tile(np.arange(61.0) * 2.0, (61, 1)).T, origin=(-300.0, -300.0), cell=10.0)  # 0.2 up north
    h = 10.0
    flat = drift_distances(np.array([[0.0, 0.0]]), np.array([h]), FLAT, Wind(2.0, 180.0), ONE)[0, 0]
    up = drift_distances(np.array([[0.0, 0.0]]), np.array([h]), slope, Wind(2.0, 180.0), ONE)[0, 0]
    down = drift_distances(np.array([[0.0, 0.0]]), np.array([h]), slope, Wind(2.0, 0.0), ONE)[0, 0]
    v = float(settling_velocity(300e-6))
    assert up == pytest.approx(h / (v / 2.0 + 0.2)) and up < flat
    assert not np.isfinite(down) or down > flat  # downhill the ground falls away faster than the drops


def _ground_speed(wind: Wind, airspeed: float, u=(1.0, 0.0)) -> float:
    """The wind triangle along the unit direction ``u``: g = w.u + sqrt(V^2 - (w x u)^2)."""
    w = wind.velocity
    return float(w @ u + np.sqrt(airspeed ** 2 - (u[0] * w[1] - u[1] * w[0]) ** 2))


def test_mass_is_conserved():
    big = CoverageGrid(Bounds(-300, 300, -300, 300), 2.0)
    p = _pass()
    for wind in (None, Wind(3.0, 200.0)):
        # litres over 400 m at 15 m/s to the air: 15.76 m/s over the ground eastward with 3 m/s from 200 deg
        released = 18.0 / 60.0 * 400.0 / (15.0 if wind is None else _ground_speed(wind, 15.0))
        r = evaluate_irrigation(p, FLAT, wind=wind, extent="map")
        dose, _ = drifted_deposition(p, big, 20.0, 18.0, 15.0, FLAT, wind)
        assert float(dose.sum()) * big.cell_m**2 / 1e4 == pytest.approx(released, rel=0.02)
        if wind is not None:
            d = r["drift"]
            assert d["released_l"] == pytest.approx(released)
            total = d["in_target_l"] + d["outside_target_on_grid_l"] + d["off_grid_l"] + d["carried_off_l"]
            assert total == pytest.approx(released, rel=1e-9)


def test_crosswinds_from_either_side_mirror_each_other():
    a, _ = drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(3.0, 180.0))
    b, _ = drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(3.0, 0.0))
    assert np.allclose(a, b[::-1, :], atol=1e-4 * a.max())  # up to the puffs' cut-off at 5 sigma


def test_a_tailwind_changes_nothing_across_the_pass_but_the_dose_at_its_ground_speed():
    still = deposition(_pass(), GRID, 20.0, 18.0, 15.0)
    tail, fig = drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(3.0, 270.0))  # from the west
    head, _ = drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(3.0, 90.0))
    mid = GRID.nx // 2
    # Q p(y) / V with V the speed over the ground: 18 m/s with the wind, 12 against it
    assert np.allclose(tail[:, mid], still[:, mid] * 15.0 / 18.0, rtol=0.02, atol=0.002 * still.max())
    assert np.allclose(head[:, mid], still[:, mid] * 15.0 / 12.0, rtol=0.02, atol=0.002 * still.max())
    assert fig["spray_s"] == pytest.approx(400.0 / 18.0)


def test_passes_are_dosed_at_their_ground_speed_and_a_wind_that_outruns_the_aircraft_is_refused():
    lanes = dict(starts=[[-200.0, -20.0], [200.0, 20.0]], ends=[[200.0, -20.0], [-200.0, 20.0]])  # east, then west
    kw = dict(terrain=FLAT, wind=Wind(3.0, 270.0), spectrum=ONE, flow_lpm=18.0, airspeed_mps=15.0)
    _, dose, fig = drifted_passes(GRID, **lanes, agl_start=np.full(2, 3.0), agl_end=np.full(2, 3.0),
                                  count_width_m=20.0, swath_m=20.0, **kw)
    litres = dose.sum(axis=1) * GRID.cell_m ** 2 / 1e4  # by row: the two lanes apart
    south, north = litres[GRID.ny // 2 - 20:GRID.ny // 2].sum(), litres[GRID.ny // 2:GRID.ny // 2 + 20].sum()
    assert fig["carried_off_share"] == 0.0
    assert south == pytest.approx(18.0 / 60.0 * 400.0 / 18.0, rel=0.02)  # eastward, with the wind
    assert north == pytest.approx(18.0 / 60.0 * 400.0 / 12.0, rel=0.02)  # westward, against it
    _, d = straight_passes(GRID, [[-200.0, 0.0]] * 2, [[200.0, 0.0]] * 2, 20.0, 20.0, flow_lpm=18.0,
                           airspeed_mps=[10.0, 20.0])
    _, one = straight_passes(GRID, [[-200.0, 0.0]], [[200.0, 0.0]], 20.0, 20.0, flow_lpm=18.0, airspeed_mps=10.0)
    assert np.allclose(d, one * 1.5)  # 1/10 + 1/20 of the flow per metre, against 1/10
    with pytest.raises(AgriflyInputError, match="16 m/s wind outruns the aircraft on part of the path: the 15 m/s"):
        drifted_deposition(_pass(), GRID, 20.0, 18.0, 15.0, FLAT, Wind(16.0, 90.0))


def test_droplets_too_fine_for_the_fall_are_carried_off():
    d = drift_distances(np.array([[0.0, 0.0]]), np.array([30.0]), FLAT, Wind(5.0, 0.0), Spectrum(20.0, 1.0, 1))
    assert np.isinf(d[0, 0])  # 20 um: 5 * 30 / 0.012 m, beyond MAX_DRIFT_M
    assert 5.0 * 30.0 / float(settling_velocity(20e-6)) > MAX_DRIFT_M


def test_wind_and_droplet_arguments_are_parsed_and_refused():
    w = Wind.parse("3,270")
    assert w.speed_mps == 3.0 and np.allclose(w.toward, [1.0, 0.0])  # from the west, toward the east
    assert droplet_vmd("medium")[0] == 275.0 and droplet_vmd("180")[0] == 180.0
    for bad in ("3", "a,b", "-1,90"):
        with pytest.raises(AgriflyInputError):
            Wind.parse(bad)
    with pytest.raises(AgriflyInputError, match="droplet VMD"):
        droplet_vmd("drizzle")




def test_cover_compensates_a_wind_along_its_lanes():
    from agrifly.mission import cover
    from agrifly.terrain.presets import hillside

    # 12 deg at its steepest: in 3 m/s the default aircraft's climb and dive limits over the ground are 12.5 deg
    # (FixedWing.in_tailwind), so the lanes follow the ground and what is tested is the drift's compensation
    ground = hillside(max_slope_deg=12.0)
    home = (100.0, 100.0, float(ground.height(100, 100)) + 10.0)
    r = cover(ground, "350,350;666,350;666,666;350,666", home=home, wind=Wind(3.0, 90.0))
    ev, w = r.evaluation, r.direction["wind"]
    assert r.feasibility.feasible, r.why_not_flyable()
    assert ev["coverage_rate"] >= 0.97 and ev["deposition"]["cv"] <= 0.25
    still = w["still_air_plan_in_this_wind"]
    assert still["coverage_rate"] < 0.97 or still["cv"] > 0.25  # the still-air plan fails in this wind
    assert w["shift_m"] > 0 and w["shift_vector_m"][0] > 0  # moved upwind: east, where an east wind comes from


def test_under_wind_no_lanes_are_chosen_whose_turns_leave_the_terrain():
    """A field 40 m from the DEM's east edge in 5 m/s from the north: lanes east-west, moved 82 m upwind, scored best
    by the deposit, turned off the DEM (to x 1142 of 1000), and the mission was refused as leaving the map where
    north-south lanes fly (a review, 2026-12-25).  The still-air directions' turns off the terrain had always been
    ruled out; the wind's candidates now are too."""
    from agrifly.mission import cover

    dem = GridTerrain(np.full((101, 101), 100.0), origin=(0.0, 0.0), cell=10.0, name="flat")
    r = cover(dem, "700,300;960,300;960,500;700,500", home=(500.0, 500.0, 110.0), wind=Wind(5.0, 0.0))
    assert r.feasibility.feasible, r.why_not_flyable()
    w = r.direction["wind"]
    assert w["bearing_deg"] == 0.0 and all(c["turns_clear"] for c in w["compared"] if c["bearing_deg"] == 0.0)
    assert not next(c for c in w["compared"] if c["bearing_deg"] == 90.0 and c["compensation"] > 0)["turns_clear"]


@pytest.mark.parametrize("wind", [Wind(5.0, 45.0), Wind(5.0, 200.0)])
def test_wind_compensation_is_never_worse_than_none_and_no_lane_sprays_wholly_off_the_field(wind):
    from shapely.geometry import LineString

    from agrifly.mission import cover
    from agrifly.mission.wind import lane_drifts
    from agrifly.terrain.presets import hillside

    ground = hillside()
    home = (100.0, 100.0, float(ground.height(100, 100)) + 10.0)
    r = cover(ground, "350,350;666,350;666,666;350,666", home=home, wind=wind)
    w = r.direction["wind"]

    def score(fig):  # the choice's key: the coverage shortfall below 0.97, then the CV
        return (max(0.97 - fig["coverage_rate"], 0.0), fig["cv"])

    chosen = (max(0.97 - w["coverage_rate"], 0.0), w["cv"])
    assert all(chosen <= score(c) for c in w["compared"])
    assert chosen <= score(w["still_air_plan_in_this_wind"])  # never worse than not compensating
    assert {c["compensation"] for c in w["compared"]} >= {0.0}  # the uncompensated lanes were scored too
    # every lane flies over the field, or flies off it upwind and its spray, carried by its own drift, lands on it
    drift, toward = lane_drifts(r.spec, r.lanes, w["drift_m"]), wind.toward
    assert all(r.field.geometry.intersects(LineString([ln.a, ln.b]))
               or r.field.geometry.intersects(LineString([ln.a + m * toward, ln.b + m * toward]))
               for ln, m in zip(r.lanes, drift))
    assert w["shift_m"] == pytest.approx(w["compensation"] * w["drift_m"])


def test_a_sprayer_switched_off_under_wind_deposits_only_where_it_was_on():
    """A path whose sprayer is off on its second half (the planned and flown spray of ``--simulate`` under
    ``--wind``): the deposit is exactly that of the first half alone, the liquid released is the first
    half's, and no zero-width puff divides by zero (the off segments once came out inf and NaN)."""
    path, wind = _pass(n=41), Wind(4.0, 0.0)
    spray = path[:, 0] <= 0.0
    last_on = int(np.flatnonzero(spray)[-1]) + 1  # the segment from the last "on" sample ends there
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning fails the test
        masked, (_, _, dose, _) = evaluate_irrigation(path, FLAT, spray=spray, wind=wind, spectrum=ONE, grid=GRID,
                                                      return_grids=True)
    half, (_, _, alone, _) = evaluate_irrigation(path[:last_on + 1], FLAT, wind=wind, spectrum=ONE, grid=GRID,
                                                 return_grids=True)
    assert np.all(np.isfinite(dose)) and dose.sum() > 0
    np.testing.assert_array_equal(dose, alone)
    assert masked["drift"]["released_l"] == half["drift"]["released_l"]  # flow x the sprayed half's time
    assert masked["drift"]["mean_drift_m"] == pytest.approx(half["drift"]["mean_drift_m"], rel=1e-12)


def test_a_sprayer_never_on_under_wind_releases_and_carries_off_nothing():
    path = _pass(n=41)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        report, (_, _, dose, _) = evaluate_irrigation(path, FLAT, spray=np.zeros(41, bool), wind=Wind(4.0, 0.0),
                                                      spectrum=ONE, grid=GRID, return_grids=True)
    assert not dose.any()
    d = report["drift"]
    assert (d["released_l"], d["carried_off_share"], d["carried_off_l"], d["mean_drift_m"]) == (0.0, 0.0, 0.0, None)


def test_passes_can_be_counted_where_their_spray_lands():
    """One eastward pass 10 m up, a single droplet size, 4 m/s from the north: its spray lands
    ``4 x 10 / v`` m south (the closed form above).  Counted where it lands (``count_landed``, as a cover
    mission's evaluation counts its lanes), the covered cells are centred that far south; by default they
    stay the footprint under the pass."""
    wind = Wind(4.0, 0.0)
    d = 4.0 * 10.0 / float(ONE.settling_mps[0])
    centre = {}
    for landed in (False, True):
        _, (_, counts, _, _) = evaluate_irrigation(_pass(), FLAT, wind=wind, spectrum=ONE, grid=GRID,
                                                   return_grids=True, count_landed=landed)
        ys = GRID.bounds.ymin + (np.arange(GRID.ny) + 0.5) * GRID.cell_m
        col = counts[:, GRID.nx // 2]
        centre[landed] = float(np.sum(ys * col) / np.sum(col))
    assert centre[False] == pytest.approx(0.0, abs=1e-9)
    assert centre[True] == pytest.approx(-d, abs=GRID.cell_m)


@pytest.mark.parametrize("kw, fragment", [
    ({"vmd_um": float("nan")}, "between 10 and 2000 um, got nan"), ({"vmd_um": 0.001}, "between 10 and 2000 um"),
    ({"bins": 2.5}, "whole number of classes"), ({"bins": float("nan")}, "whole number of classes"),
    ({"gsd": "2"}, "gsd must be a number"), ({"gsd": 0.5}, ">= 1"),
])
def test_a_spectrum_is_checked_for_every_caller_as_the_command_line_checks_it(kw, fragment):
    """A library caller's NaN or 0.001 um VMD had scored 0 L/ha with no drift; 2.5 classes a bare TypeError."""
    with pytest.raises(AgriflyInputError, match=fragment):
        Spectrum(**kw)


def test_a_spectrums_settling_velocities_cannot_be_changed_under_it():
    """``v = sp.settling_mps; v *= 100`` had changed every later evaluation with ``sp`` (mean drift 75 -> 0.5 m)."""
    sp = Spectrum()
    with pytest.raises(ValueError, match="read-only"):
        sp.settling_mps[0] = 1.0
    assert Spectrum(bins=3.0).bins == 3 and len(Spectrum(bins=3.0).fractions) == 3


def test_a_run_whose_ends_drift_apart_lands_the_litres_it_releases():
    """A run along the wind whose ends are released at 5 and 15 m lands stretched (or shrunk, the other way): its
    deposit had been laid at the stretched length over the run's time, 2.156 L landing of 1.852 released (a
    review, 2026-12-25)."""
    flat = GridTerrain(np.zeros((101, 101)), origin=(0.0, 0.0), cell=10.0, name="flat")
    grid = CoverageGrid(Bounds(0, 1000, 0, 1000), 2.0)
    released = 10.0 / 60.0 * 200.0 / 18.0  # 200 m with the 3 m/s wind at 15 m/s: 18 m/s over the ground
    for ha, hb in [(8.0, 8.0), (5.0, 15.0), (15.0, 5.0)]:
        _, dose, fig = drifted_passes(grid, np.array([[200.0, 500.0]]), np.array([[400.0, 500.0]]), np.array([ha]),
                                      np.array([hb]), 20.0, 20.0, terrain=flat, wind=Wind(3.0, 270.0),
                                      spectrum=Spectrum(), flow_lpm=10.0, airspeed_mps=15.0)
        assert fig["carried_off_share"] == 0.0
        assert float(dose.sum()) * grid.cell_m ** 2 / 1e4 == pytest.approx(released, rel=2e-3)


def test_the_share_carried_off_is_of_the_litres_released_each_pass_at_its_own_speed():
    """Two 1 km passes into and with a 6 m/s wind, the slow one low (nothing carried off), the fast one 300 m up
    (the finer classes carried off): the share is of the litres, which the slow pass releases 21/9 times as many
    of; a plain mean over the samples had weighed both alike (7.94 L carried off for 4.76, a review)."""
    flat = GridTerrain(np.zeros((401, 401)), origin=(0.0, 0.0), cell=10.0, name="flat")
    x = np.arange(1000, 2001, 2.0)
    out = np.column_stack([x, np.full_like(x, 1500.0), np.full_like(x, 8.0)])  # eastward into the wind, low
    back = np.column_stack([x[::-1], np.full_like(x, 3500.0), np.full_like(x, 300.0)])  # westward with it, high
    path, spray = np.vstack([out, back]), np.ones(2 * len(x))
    spray[len(x) - 1] = 0  # not the link between
    spectrum = Spectrum()
    _, fig = drifted_deposition(path, CoverageGrid(Bounds(0, 4000, 0, 4000), 10.0), 20.0, 18.0, 15.0, flat,
                                Wind(6.0, 90.0), spectrum, spray=spray)
    lost_high = float(np.sum(spectrum.fractions[np.isinf(fig["distances"][:, -1])]))  # every sample of it alike
    assert np.isfinite(fig["distances"][:, :len(x)]).all()
    slow, fast = 1000.0 / 9.0, 1000.0 / 21.0
    assert fig["spray_s"] == pytest.approx(slow + fast, rel=1e-3)
    assert fig["carried_off_share"] == pytest.approx(lost_high * fast / (slow + fast), rel=1e-3)


def test_a_sprayer_never_on_covers_nothing_in_still_air_or_wind():
    """A cover's path.csv with its spray column all 0 had scored coverage 0.035 (still air) and 0.040 (wind): the
    counting step counted the cells the track passes over, at zero swath (a review)."""
    p = _pass()
    off = np.zeros(len(p))
    for wind in (None, Wind(3.0, 200.0)):
        r = evaluate_irrigation(p, FLAT, wind=wind, extent="map", spray=off)
        assert r["coverage_rate"] == 0.0 and r["deposition"]["mean_lpha"] == 0.0
