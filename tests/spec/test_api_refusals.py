"""The library's public functions and classes refuse bad input with one AgriflyInputError line, where they had
accepted it silently, dropped it, or failed deep inside with a TypeError or AttributeError (each case found by a
review of the public API, 2026-12-25)."""

import json
import math

import numpy as np
import pytest

import agrifly as a
from agrifly import AgriflyInputError, FixedWing, MissionSpec, Safety
from agrifly.planning.plan import plan_batch
from agrifly.simulation.flight import simulate
from agrifly.spec import FlightPlanSettings, Penalty, SearchSettings, Weights
from agrifly.spray.drift import Weather, Wind
from agrifly.spray.evaluate import IrrigationSettings, evaluate_irrigation
from agrifly.terrain.presets import get_map, hillside

MAP1 = get_map("map1")
LINE = [[20.0, 100.0, 40.0], [180.0, 100.0, 40.0]]
SQUARE = "350,350;666,350;666,666;350,666"


@pytest.mark.parametrize("make, message", [
    (lambda: SearchSettings(height_bounds=(1, 2, 3)), r"height_bounds \(m above ground\) must be \(low, high\)"),
    (lambda: SearchSettings(height_bounds=(-50, -10)), "low >= 0"),
    (lambda: SearchSettings(algorithm=None), "unknown algorithm None"),
    (lambda: SearchSettings(penalty={}), "penalty must be a Penalty or NoneType, got dict"),
    (lambda: SearchSettings(weights=5), "weights must be four numbers W1,W2,W3,W4, got 5"),
    (lambda: SearchSettings(weights=["a", 1, 1, 1]), "weights must be four numbers"),
    (lambda: Weights(w1="1"), "weight w1 must be a finite number, got '1'"),
    (lambda: Penalty(feasibility_first="no"), "feasibility_first must be True or False, got 'no'"),
    (lambda: FlightPlanSettings(pump_pwm=("a", "b")), "pump PWM must be whole microseconds in 800..2200, got on 'a'"),
    (lambda: FlightPlanSettings(pump_pwm=(1900,)), r"got \(1900,\), not \(on, off\)"),
    (lambda: FlightPlanSettings(acceptance_m=None), "acceptance radius must be a number, got None"),
    (lambda: FlightPlanSettings(pump_servo=True), "the pump servo must be an output number 1..32, got True"),
    (lambda: Safety(hazards=None), "hazards must be a Hazards, got NoneType"),
    (lambda: Weather(wind={"speed": 3}), "wind must be a Wind or NoneType, got dict"),
    (lambda: IrrigationSettings(swath_m=20, cell_m=15), "the grid cell 15 m is wider than half the 20 m swath"),
    (lambda: MissionSpec("map1", evaluation=IrrigationSettings(cell_m=15)), "wider than half the 20 m swath"),
])
def test_settings_refuse_what_they_cannot_use_when_built(make, message):
    with pytest.raises(AgriflyInputError, match=message):
        make()


def test_a_batch_plans_the_specs_own_seed_unless_told_others():
    """``plan_batch`` had planned seed 0 whatever the spec's (``seeds=(0,)``), also for ``plan_batch(..., seed=7)``."""
    spec = MissionSpec("map1", search=SearchSettings(seed=7, pop=10, iters=2, restarts=0))
    assert plan_batch(spec)[0].result.seed == 7
    assert [r.result.seed for r in plan_batch(spec, seeds=[1, 2])] == [1, 2]
    assert plan_batch("map1", seed=7, pop=10, iters=2, restarts=0)[0].result.seed == 7
    with pytest.raises(AgriflyInputError, match="give seed or seeds, not both"):
        plan_batch("map1", seed=5, seeds=[1])
    with pytest.raises(AgriflyInputError, match="a seed must be >= 0"):
        plan_batch(spec, seeds=[-1])


@pytest.mark.parametrize("call, message", [
    (lambda: a.plan("map1", popsize=10), "plan\\(\\) takes no keyword 'popsize'; did you mean 'pop'\\?"),
    (lambda: a.plan(MissionSpec("map1"), pop=10), r"plan\(spec\) takes no further arguments .* got pop"),
    (lambda: a.cover(hillside(), SQUARE, home=(100, 100, 10.5), swath_m=10), "cover\\(\\) takes no keyword 'swath_m'"),
    (lambda: a.cover(hillside(), SQUARE, home=(100, 100, 10.5), flow_lpm=10, rate_lpha=5),
     "give flow_lpm or rate_lpha, not both"),
])
def test_keywords_a_call_cannot_take_are_refused_by_name(call, message):
    with pytest.raises(AgriflyInputError, match=message):
        call()


def test_a_cover_spec_given_to_plan_is_refused_not_planned_without_its_field():
    field = a.Field.from_vertices([(20, 20), (180, 20), (180, 180)])
    spec = MissionSpec("map1", cover=a.CoverSettings(field=field), end=(200, 200, 30))
    with pytest.raises(AgriflyInputError, match=r"a cover mission .* agrifly.cover\(spec\) flies it"):
        a.plan(spec)


def test_a_cover_refuses_a_flow_beside_the_rate_that_would_replace_it():
    field = a.Field.from_vertices([(350, 350), (666, 350), (666, 666), (350, 666)])
    spec = MissionSpec(hillside(), start=(100, 100, 10.5), cover=a.CoverSettings(field=field, rate_lpha=5.0),
                       evaluation=IrrigationSettings(flow_lpm=10.0))
    with pytest.raises(AgriflyInputError, match="give a flow or an application rate, not both"):
        a.cover(spec)


@pytest.mark.parametrize("path, terrain, aircraft, message", [
    ([[0, 0, 50], [10, 10, np.nan]], MAP1, FixedWing(), "the path must be finite"),
    ([["0", "0", "50"], ["100", "0", "50"]], MAP1, FixedWing(), "the path must be numbers"),
    ([[5, 5, 50]] * 3, MAP1, FixedWing(), "a path needs at least two distinct samples"),
    ([[0, 0, 50]], MAP1, FixedWing(), r"a path is an \(M >= 2, 3\) array"),
    (LINE, "map1", FixedWing(), "terrain must be a Terrain .* got str"),
    (LINE, MAP1, None, "aircraft must be a FixedWing, got NoneType"),
])
def test_check_path_refuses_what_is_no_path(path, terrain, aircraft, message):
    """A NaN sample had given a report of NaN climbs; one point repeated had been reported feasible, 0 m long."""
    with pytest.raises(AgriflyInputError, match=message):
        a.check_path(path, terrain, aircraft)


def test_a_refusal_of_an_array_stays_on_one_line():
    with pytest.raises(AgriflyInputError) as err:
        a.check_path([[0, 0, 50], [10, 10, np.nan]], MAP1, FixedWing())
    assert "\n" not in str(err.value)


def test_the_evaluation_refuses_a_cell_too_coarse_for_the_swath_and_arguments_it_would_ignore():
    """A 150 m cell had scored the line's coverage 0.0 (its share of the map is 160 x 20 / 200^2 = 0.08)."""
    assert evaluate_irrigation(LINE, MAP1, settings=IrrigationSettings(cell_m=10))["coverage_rate"] == 0.08
    with pytest.raises(AgriflyInputError, match="the grid cell 150 m is wider than half the 20 m swath"):
        evaluate_irrigation(LINE, MAP1, settings=IrrigationSettings(cell_m=150))
    with pytest.raises(AgriflyInputError, match="extent must be one of auto, map, corridor, got 'foo'"):
        evaluate_irrigation(LINE, MAP1, polygon=[(0, 0), (200, 0), (200, 200)], extent="foo")
    with pytest.raises(AgriflyInputError, match="the sprayer states must be True/False or 1/0"):
        evaluate_irrigation(LINE, MAP1, spray=["no", "no"])
    with pytest.warns(UserWarning, match="does nothing in still air"):
        evaluate_irrigation(LINE, MAP1, spectrum=a.Spectrum(vmd_um=400.0))


def test_numpy_scalars_are_kept_as_floats_so_that_a_summary_is_written_as_json():
    """``FixedWing(airspeed_mps=np.float32(15))`` had computed R_min in single precision, and ``json.dumps`` of a
    summary holding a NumPy scalar failed with a TypeError."""
    ac = FixedWing(airspeed_mps=np.float32(15), max_agl_m=np.int64(120))
    assert type(ac.airspeed_mps) is float and type(ac.max_agl_m) is float
    assert ac.r_min_m == FixedWing().r_min_m
    json.dumps({"w": Wind(np.int64(3), 90).speed_mps, "c": Safety(canopy_m=np.int64(1)).canopy_m,
                "cell": IrrigationSettings(cell_m=np.int64(2)).cell_m})
    assert math.isclose(Weights(np.float32(0.5)).w1, 0.5)


@pytest.mark.parametrize("given, message", [
    ({"ceiling_m": math.nan}, "the ceiling must be finite"),
    ({"ceiling_m": -5}, "the ceiling must be a height above ground over the clearance"),
    ({"airspeed_mps": "22"}, "the airspeed must be a number, got '22'"),
    ({"dt": "0.01"}, "dt must be a number, got '0.01'"),
    ({"lead_in_s": None}, "lead_in_s must be a number, got None"),
])
def test_simulate_refuses_settings_that_are_no_numbers_before_flying(given, message):
    path = np.column_stack([np.linspace(20, 180, 50), np.full(50, 100.0), np.full(50, 60.0)])
    with pytest.raises(AgriflyInputError, match=message):
        simulate(path, MAP1, **given)


@pytest.mark.parametrize("call, message", [
    (lambda: a.cover(hillside(), [[0, 0], [1, 1]], home=(100, 100, 10.5)), r"at least 3 \(x, y\) vertices, got shape \(2, 2\)"),
    (lambda: a.cover(hillside(), 5, home=(100, 100, 10.5)), r"at least 3 \(x, y\) vertices"),
    (lambda: a.cover(hillside(), SQUARE, home=(100, 100, 10.5), angle_deg="45"), "the lane angle .* must be a number"),
    (lambda: a.read_field(None), "polygon vertices must be a number, got None"),
    (lambda: evaluate_irrigation(LINE, MAP1, polygon=[[0, 0, 0], [100, 0, 0], [0, 100, 0]]),
     r"at least 3 \(x, y\) vertices, got shape \(3, 3\)"),
    (lambda: a.plan("map1", pop=10, iters=2, callback=lambda search: np.array([True])),
     "a callback returns True to stop the search, else False or None; got ndarray"),
    (lambda: a.plan("map1", pop=10, iters=2, callback=5), "the callback must be a function of the search, got int"),
])
def test_fields_polygons_and_callbacks_of_the_wrong_kind_are_refused_by_name(call, message):
    """Each had failed with shapely's "linearring requires at least 4 coordinates", a TypeError, a reshape
    ValueError or NumPy's "truth value of an array is ambiguous"."""
    with pytest.raises(AgriflyInputError, match=message):
        call()


def test_the_text_forms_of_numbers_and_places_are_read_and_refused_naming_what():
    from agrifly.errors import auto_or_number, comma_numbers
    from agrifly.terrain.geo import lat_lon_text

    assert comma_numbers("1,-2.5,3e2") == (1.0, -2.5, 300.0) and comma_numbers("a,1") == ()
    with pytest.raises(AgriflyInputError, match=r"^--x: expected 2 comma-separated numbers, got '1,2,3'$"):
        comma_numbers("1,2,3", 2, "--x")
    assert auto_or_number("auto", "--a") is None and auto_or_number("none", "--t", "none") is None
    assert auto_or_number("25", "--a") == 25.0
    for bad, why in (("inf", "a finite number"), ("wide", "a number")):
        with pytest.raises(AgriflyInputError, match=f"^--a: expected auto or {why}, got '{bad}'$"):
            auto_or_number(bad, "--a")
    assert lat_lon_text("36.3,-84.2", "--o", with_height=False) == (36.3, -84.2)
    assert lat_lon_text("36.3,-84.2,60", "--s", with_height=True) == (36.3, -84.2, 60.0)
    with pytest.raises(AgriflyInputError, match="swapped"):
        lat_lon_text("102.7,25.0", "--o", with_height=False)  # a longitude first
    with pytest.raises(AgriflyInputError, match=r"^--s: expected LAT,LON,AGL"):
        lat_lon_text("36.3,-84.2", "--s", with_height=True)  # no height
