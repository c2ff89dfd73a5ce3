"""The mission spec: built once, checked when built, the one place defaults and refusals come from."""

import math

import numpy as np
import pytest

from agrifly import (AgriflyInputError, CoverSettings, Field, FixedWing, GridTerrain, MissionSpec, Safety,
                     SearchSettings, Site, Weather, Wind)
from agrifly.flight.hazards import Hazards
from agrifly.terrain.presets import PRESET_END, PRESET_START

FLAT = Site.of(GridTerrain(np.zeros((11, 11)), cell=20.0, name="flat"))
SQUARE = Field.from_vertices("40,40;160,40;160,160;40,160")


def test_preset_maps_default_to_the_papers_mission_and_other_terrain_needs_end_points():
    spec = MissionSpec(site="map1")
    assert spec.start == PRESET_START and spec.end == PRESET_END and spec.site.name == "map1"
    with pytest.raises(AgriflyInputError, match="give the start point"):
        MissionSpec(site=FLAT)
    with pytest.raises(AgriflyInputError, match="give the end point"):
        MissionSpec(site=FLAT, start=(10, 10, 20))


def test_a_cover_mission_ends_at_home_unless_told():
    spec = MissionSpec(site=FLAT, start=(10, 10, 20), cover=CoverSettings(SQUARE))
    assert spec.end == (10.0, 10.0, 20.0)


def test_the_margin_is_the_aircrafts_clearance_plus_its_parts_stored_once():
    spec = MissionSpec(site=FLAT, start=(10, 10, 30), end=(190, 190, 30), aircraft=FixedWing(min_clearance_m=4.0),
                       safety=Safety(dem_accuracy_m=3.0, accuracy_source="test", canopy_m=1.5))
    assert spec.clearance_m == 8.5
    assert spec.flight_aircraft.min_clearance_m == 8.5 and spec.aircraft.min_clearance_m == 4.0
    assert spec.margin.describe() == "4 m clearance + 3 m DEM accuracy (test) + 1.5 m canopy"


@pytest.mark.parametrize("start, fragment", [
    ((10, 10, 5), "below the safety margin 8 m"),
    ((10, 10, -1), "under the terrain"),
    ((500, 10, 30), "is outside the map"),
    ((10, np.nan, 30), "must be finite"),
])
def test_end_points_are_judged_once_with_the_whole_margin(start, fragment):
    with pytest.raises(AgriflyInputError, match=fragment):
        MissionSpec(site=FLAT, start=start, end=(190, 190, 30), safety=Safety(dem_accuracy_m=3.0))


def test_an_end_point_in_a_no_fly_zone_is_refused():
    from shapely.geometry import Polygon

    from agrifly.flight.hazards import Zone

    ring = np.array([(0, 0), (30, 0), (30, 30), (0, 30), (0, 0)], float)
    zones = (Zone("yard", (ring,), Polygon(ring)),)
    with pytest.raises(AgriflyInputError, match="inside the no-fly zone 'yard'"):
        MissionSpec(site=FLAT, start=(10, 10, 30), end=(190, 190, 30), safety=Safety(hazards=Hazards(zones=zones)))


def test_search_settings_refuse_what_cannot_be_searched():
    assert SearchSettings(patience=None, give_up=None).patience is None
    for kwargs, fragment in [({"pop": 1}, "pop"), ({"restarts": -1}, "restarts"), ({"time_limit_s": 0}, "time limit"),
                             ({"algorithm": "nope"}, "unknown algorithm"), ({"formulation": "x"}, "formulation"),
                             ({"weights": (0, 0, 0, 0)}, "at least one weight")]:
        with pytest.raises(AgriflyInputError, match=fragment):
            SearchSettings(**kwargs)


def test_cover_settings_and_the_spray_height_are_checked_against_the_band_and_margin():
    with pytest.raises(AgriflyInputError, match="outside the spraying band"):
        MissionSpec(site=FLAT, start=(10, 10, 20), cover=CoverSettings(SQUARE, spray_agl_m=40.0))
    with pytest.raises(AgriflyInputError, match="below the safety margin 11 m plus 1 m"):
        MissionSpec(site=FLAT, start=(10, 10, 20), safety=Safety(dem_accuracy_m=6.0),
                    cover=CoverSettings(SQUARE, spray_agl_m=11.5))
    with pytest.raises(AgriflyInputError, match="CV limit"):
        CoverSettings(SQUARE, cv_limit=1.0)
    for bad in (-1.0, float("nan")):
        with pytest.raises(AgriflyInputError, match="take-off and landing time"):
            CoverSettings(SQUARE, ends_s=bad)
    with pytest.raises(AgriflyInputError, match="not inside the terrain"):
        MissionSpec(site=FLAT, start=(10, 10, 20), cover=CoverSettings(Field.from_vertices("150,150;300,150;300,300")))


def test_the_wind_limit_is_kept_by_the_weather():
    assert Weather(Wind(7.0, 90.0), max_wind_mps=None).windy
    with pytest.raises(AgriflyInputError, match="exceeds the spraying limit 6 m/s"):
        Weather(Wind(7.0, 90.0))


def test_a_transit_spec_keeps_the_mission_and_changes_the_route():
    spec = MissionSpec(site=FLAT, start=(10, 10, 20), cover=CoverSettings(SQUARE), search=SearchSettings(seed=4))
    t = spec.with_route((20, 20, 25), (100, 30, 25), seed=9)
    assert (t.start, t.end, t.search.seed, t.cover) == ((20.0, 20.0, 25.0), (100.0, 30.0, 25.0), 9, None)
    assert t.site is spec.site and t.safety is spec.safety and math.isclose(t.clearance_m, spec.clearance_m)


def test_search_settings_keep_their_own_copy_and_refuse_a_switch_that_is_no_boolean():
    """``height_bounds`` had been kept by reference: a list changed after the spec was built changed the next plan;
    ``kinematic_penalty="no"`` had been taken as True (found by a review of 2026-12-25)."""
    from agrifly.spec import SearchSettings

    hb = [10.0, 20.0]
    s = SearchSettings(height_bounds=hb)
    hb[1] = 11.0
    assert s.height_bounds == (10.0, 20.0)
    with pytest.raises(AgriflyInputError, match="kinematic_penalty must be True or False, got 'no'"):
        SearchSettings(kinematic_penalty="no")


@pytest.mark.parametrize("given, message", [
    ({"search": None}, "search must be a SearchSettings, got NoneType"),
    ({"weather": None}, "weather must be a Weather, got NoneType"),
    ({"aircraft": {"airspeed_mps": 15}}, "aircraft must be a FixedWing, got dict"),
    ({"cover": "field.geojson"}, "cover must be a CoverSettings or NoneType, got str"),
    ({"start": (0, 0)}, r"the start must be three numbers x, y, z \(m\), got \[0 0\]"),
    ({"end": (0, 0, "10")}, "the end must be numbers, got"),
])
def test_a_spec_refuses_a_part_of_the_wrong_kind_when_built(given, message):
    """A spec built with ``search=None`` or ``weather=None`` had been accepted and failed inside ``plan()`` with an
    AttributeError; ``start=(0, 0)`` with a ValueError about unpacking (found by a review of 2026-12-25)."""
    with pytest.raises(AgriflyInputError, match=message):
        MissionSpec("map1", **given)


@pytest.mark.parametrize("make, message", [
    (lambda: FixedWing(airspeed_mps="15"), "airspeed_mps must be a number, got '15'"),
    (lambda: Safety(dem_accuracy_m="3"), "dem_accuracy_m must be a number, got '3'"),
    (lambda: FixedWing(max_bank_deg="35"), "max_bank_deg must be a number"),
])
def test_a_number_given_as_text_is_refused_not_kept(make, message):
    """NumPy reads ``"15"`` as 15.0, so the check passed and the string was kept: ``FixedWing(airspeed_mps="15")``
    then failed in the first sum with a TypeError."""
    with pytest.raises(AgriflyInputError, match=message):
        make()
