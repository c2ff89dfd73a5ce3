"""The terrain a mission reads and its safety over it, as an API caller builds them
(:func:`agrifly.flightplan.ends.read_for_mission`, :func:`agrifly.io.geofiles.mission_safety`): the
same calls the command line makes, so that a library plan over a DEM reads what ``agrifly plan`` reads."""

import warnings

import numpy as np
import pytest
from support import geo_npz, obstacle_file

from agrifly.errors import AgriflyInputError
from agrifly.flight.aircraft import FixedWing
from agrifly.flightplan.ends import read_for_mission, room_for_ends
from agrifly.io.geofiles import mission_safety
from agrifly.spec import FlightPlanSettings
from agrifly.terrain.site import GeoPoint, open_source

AC = FixedWing()
GROUND = FlightPlanSettings()  # take off from the start, land ahead of the end: lines that reach farther
START, END = GeoPoint(36.48, -84.02, 60.0), GeoPoint(36.49, -84.00, 60.0)


def test_a_preset_map_is_one_read_and_its_ends_stay_unset():
    reads, start, end = read_for_mission(open_source("map2"), None, None, AC, GROUND, wider=True)
    assert reads.check is reads.search and reads.wider is None and reads.search.preset and reads.search.name == "map2"
    assert start is None and end is None  # the spec's defaults, (0, 0, 10) and (200, 200, 30), apply
    local = read_for_mission(open_source("map1"), (10.0, 20.0, 30.0), (150.0, 160.0, 40.0), AC)
    assert local[1:] == ((10.0, 20.0, 30.0), (150.0, 160.0, 40.0))


def test_geographic_ends_stand_their_height_above_the_ground_read(tmp_path):
    src = open_source(dem=geo_npz(tmp_path))
    reads, start, end = read_for_mission(src, START, END, margin_m=500.0)
    site = reads.search
    for p, q in ((START, start), (END, end)):
        x, y = src.geo.from_geo(p.lat, p.lon)
        assert q[:2] == pytest.approx((float(x), float(y)), abs=1e-9)
        assert q[2] == pytest.approx(float(site.terrain.height(x, y)) + 60.0, abs=1e-9)
    b = site.bounds  # read 500 m round both ends, to the DEM's cells
    assert b.xmin <= min(start[0], end[0]) - 500.0 + 30.0 and b.xmax >= max(start[0], end[0]) + 500.0 - 30.0


def test_a_default_read_makes_room_for_the_ends_and_a_read_given_is_the_callers(tmp_path):
    src = open_source(dem=geo_npz(tmp_path))
    reads, start, end = read_for_mission(src, START, END, AC, GROUND, wider=True)
    around = [(label, src.xy(p, label)) for label, p in (("the start", START), ("the end", END))]
    direct = room_for_ends(src, src.load(around=around), around, AC, GROUND, start, end, wider=True)
    assert [r.bounds for r in reads] == [r.bounds for r in direct]
    assert reads.wider is not None  # the DEM holds a read 1.5 times as far
    given = read_for_mission(src, START, END, AC, GROUND, margin_m=1000.0, wider=True)[0]
    assert given.check is given.search and given.wider is None and given.search.bounds == reads.search.bounds
    b = reads.search.bounds
    window = read_for_mission(src, START, END, AC, GROUND, window=(b.xmin, b.ymin, b.xmax, b.ymax), wider=True)[0]
    assert window.wider is None and window.check is window.search
    assert read_for_mission(src, START, END, None, wider=True)[0].wider is None  # no aircraft: no room to make


def test_obstacles_are_placed_on_the_widest_read(tmp_path):
    """A no-fly zone beyond the search's read, inside the wider one a plan may search again: kept."""
    src = open_source(dem=geo_npz(tmp_path))
    reads, _, _ = read_for_mission(src, START, END, AC, FlightPlanSettings(launch="air", finish="none"), wider=True)
    b, w = reads.search.bounds, reads.wider.bounds
    x, y = (b.xmin + w.xmin) / 2.0, (b.ymin + b.ymax) / 2.0
    square = [(x - 40, y - 40), (x + 40, y - 40), (x + 40, y + 40), (x - 40, y + 40), (x - 40, y - 40)]
    path, _ = obstacle_file(tmp_path, [("Polygon", square, {"name": "barn"})], geo=src.geo)
    safety = mission_safety(reads, AC, obstacles=path)
    assert len(safety.hazards.zones) == 1 and not safety.hazards.ignored
    with warnings.catch_warnings(record=True) as caught:  # over the search's read alone it lies off the terrain
        warnings.simplefilter("always")
        alone = mission_safety(reads.search, AC, obstacles=path)
    assert not alone.hazards.zones and len(alone.hazards.ignored) == 1 and caught
    assert mission_safety(reads, AC).hazards.zones == () and np.isclose(mission_safety(reads, AC, canopy_m=2.0).canopy_m, 2.0)


def test_a_geographic_end_on_a_dem_without_a_crs_is_refused(tmp_path):
    np.savez(tmp_path / "plain.npz", heights=np.zeros((50, 50)), cell=10.0, origin=(0.0, 0.0))
    with pytest.raises(AgriflyInputError, match="needs a georeferenced terrain"):
        read_for_mission(open_source(dem=tmp_path / "plain.npz"), START, (100.0, 100.0, 30.0), AC)


def test_the_checks_read_holds_the_lines_a_tailwind_lengthens_and_the_search_keeps_still_airs(tmp_path):
    """From 60 m over flat ground the generic aircraft's landing glides 60 / tan(14.5 deg) = 232 m in still air;
    a 6 m/s tailwind draws it at atan(13.5 sin 14.5 / (13.5 cos 14.5 + 6)) and floats 8 s at 19.5 m/s: the
    reach, times 1.5, grows from 510 m to 742 m (the take-off's, shorter, is not the largest)."""
    import math

    from agrifly.flightplan.ends import ground_reach_m

    g = math.radians(14.5)
    calm = 60.0 / math.tan(g) + 8.0 * 13.5
    windy = 60.0 / (13.5 * math.sin(g) / (13.5 * math.cos(g) + 6.0)) + 8.0 * 19.5
    assert ground_reach_m(AC, GROUND, 60.0, 60.0) == pytest.approx(1.5 * calm)
    assert ground_reach_m(AC, GROUND, 60.0, 60.0, wind_mps=6.0) == pytest.approx(1.5 * windy)
    src = open_source(dem=geo_npz(tmp_path))
    high = GeoPoint(START.lat, START.lon, 400.0), GeoPoint(END.lat, END.lon, 400.0)  # lines longer than the read
    still = read_for_mission(src, *high, AC, GROUND)[0]
    windy_reads = read_for_mission(src, *high, AC, GROUND, wind_mps=6.0)[0]
    assert windy_reads.search.bounds == still.search.bounds  # the plan does not depend on the wind through its read
    area = lambda b: (b.xmax - b.xmin) * (b.ymax - b.ymin)  # noqa: E731
    assert area(windy_reads.check.bounds) > area(still.check.bounds)
