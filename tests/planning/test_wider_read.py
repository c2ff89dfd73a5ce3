"""A plan whose route search is walled in by the terrain read is searched again over a wider read
(:func:`agrifly.planning.plan.plan`, ``MissionSpec.wider_site``): a cliff across the direct line,
600 m high (no 15 deg climb under a 40 m ceiling gets over it), that ends beyond the first read and
inside the wider one."""

import numpy as np
import pytest

from agrifly.flight.aircraft import FixedWing
from agrifly.planning.plan import plan
from agrifly.planning.route import WIDER_READ_FACTOR
from agrifly.spec import MissionSpec, SearchSettings
from agrifly.terrain.site import open_source

AC = FixedWing(max_agl_m=40.0)  # the generic aircraft: 5 m clearance, R_min 32.7 m
AROUND = [("start", (0.0, 0.0)), ("end", (400.0, 0.0))]
SEARCH = SearchSettings(pop=20, iters=10, restarts=0)


def _cliff(tmp_path, half_length_m: float):
    """Flat ground 100 m above the datum, a 20 m wide cliff 600 m higher across x = 200 for |y| < ``half_length_m``."""
    x, y = np.arange(-1000.0, 1400.1, 10.0), np.arange(-1000.0, 1000.1, 10.0)
    X, Y = np.meshgrid(x, y)
    z = 100.0 + np.where((np.abs(X - 200.0) <= 10.0) & (np.abs(Y) < half_length_m), 600.0, 0.0)
    np.savez(tmp_path / "cliff.npz", heights=z, cell=10.0, origin=(-1000.0, -1000.0))
    return open_source(dem=tmp_path / "cliff.npz")


def _spec(src, wider: bool):
    first = src.load(around=AROUND, margin_m=300.0)
    return MissionSpec(first, aircraft=AC, start=(0.0, 0.0, 125.0), end=(400.0, 0.0, 125.0), search=SEARCH,
                       wider_site=src.load(around=AROUND, margin_m=WIDER_READ_FACTOR * 300.0) if wider else None)


def test_a_route_walled_in_by_the_read_is_found_over_the_wider_read(tmp_path):
    src = _cliff(tmp_path, 400.0)  # ends 100 m beyond the 300 m read, 50 m inside the 450 m one
    alone = plan(_spec(src, wider=False))
    assert not alone.feasibility.feasible and alone.wider_read is None
    assert "no track of the search's lattice reaches the end" in alone.why_not_flyable()
    r = plan(_spec(src, wider=True))
    assert r.feasibility.feasible and r.route_search.route is not None
    assert np.abs(r.path[:, 1]).max() > 400.0  # round the cliff's end, outside the first read
    b = r.spec.site.bounds
    assert (b.ymin, b.ymax) == (-450.0, 450.0) and r.spec.wider_site is None
    s = r.summary()
    assert s["wider_read"]["flyable"] and s["wider_read"]["factor"] == WIDER_READ_FACTOR
    assert s["wider_read"]["bounds_m"] == [-450.0, -450.0, 850.0, 450.0]
    assert "no track of the search's lattice reaches the end" in s["wider_read"]["first_why_not"]
    wide_alone = plan(_spec(src, wider=True).widened())  # the second search, made alone: both count
    assert r.result.evaluations == alone.result.evaluations + wide_alone.result.evaluations
    assert r.attempts == alone.attempts + wide_alone.attempts
    assert np.array_equal(r.path, wide_alone.path)
    assert r.spec.search == SEARCH


def test_a_plan_not_flyable_over_either_read_says_so_and_keeps_the_first(tmp_path):
    src = _cliff(tmp_path, 2000.0)  # across the whole DEM
    r = plan(_spec(src, wider=True))
    assert not r.feasibility.feasible
    assert r.spec.site.bounds.ymax == pytest.approx(300.0)  # the first read's plan, its spec
    assert r.summary()["wider_read"]["flyable"] is False
    assert "; nor over a read 1.5 times as far round the ends: " in r.why_not_flyable()


def test_the_wider_spec_keeps_the_checks_read_only_where_it_holds_the_wider_one(tmp_path):
    src = _cliff(tmp_path, 400.0)
    spec = _spec(src, wider=True)
    assert spec.widened().check_site is None  # no checks' read: the wider read is checked
    far = src.load(around=AROUND, margin_m=600.0)
    from dataclasses import replace
    assert replace(spec, check_site=far).widened().check_site is far
    with pytest.raises(ValueError, match="no wider read"):
        _spec(src, wider=False).widened()


def test_a_time_limit_spent_on_the_first_read_leaves_the_wider_one_unsearched_and_says_so(tmp_path):
    from dataclasses import replace

    spec = _spec(_cliff(tmp_path, 400.0), wider=True)
    r = plan(replace(spec, search=replace(SEARCH, time_limit_s=0.05)))
    assert not r.feasibility.feasible and r.spec.site.bounds.ymax == pytest.approx(300.0)
    assert r.wider_read["why_not"] == "not searched, the time limit spent on the first read"
    assert r.why_not_flyable().endswith("; nor over a read 1.5 times as far round the ends: not searched, the time "
                                        "limit spent on the first read")


def test_a_plan_made_again_for_its_way_home_keeps_the_record_of_its_wider_read(tmp_path, monkeypatch):
    """A return-to-launch mission whose plan over the wider read has no return that passes is planned again
    to arrive on another heading (:func:`~agrifly.flightplan.replan.plan_with_way_home`), over the same wider
    read; its summary still says it was planned over the wider read."""
    from dataclasses import replace

    import agrifly.flightplan.replan as replan
    from agrifly.spec import FlightPlanSettings

    spec = replace(_spec(_cliff(tmp_path, 400.0), wider=True), flight_plan=FlightPlanSettings(launch="air", finish="rtl"))
    calls = []
    real = replan._return_ok

    def first_refused(result, rally=False):  # the first plan's returns refused, every later one judged as built
        calls.append(result)
        ok, home = real(result, rally)
        return ok and len(calls) > 1, home

    monkeypatch.setattr(replan, "_return_ok", first_refused)
    r = replan.plan_with_way_home(spec)
    assert r.way_home is not None and r.way_home["found"], r.way_home
    assert r.spec.site.bounds.ymax == pytest.approx(450.0)
    assert r.wider_read is not None and r.wider_read["flyable"] and "wider_read" in r.summary()


def test_no_wider_read_where_the_dem_ends_inside_the_searchs_read(tmp_path):
    """A DEM tile the first read already holds whole: a wider read would be the same, and no plan is made twice."""
    from agrifly.flightplan.ends import room_for_ends
    from agrifly.spec import FlightPlanSettings

    x = np.arange(-200.0, 600.1, 10.0)
    np.savez(tmp_path / "tile.npz", heights=np.full((41, x.size), 100.0), cell=10.0, origin=(-200.0, -200.0))
    src = open_source(dem=tmp_path / "tile.npz")
    first = src.load(around=AROUND)
    reads = room_for_ends(src, first, AROUND, AC, FlightPlanSettings(launch="air", finish="none"),
                          (0.0, 0.0, 125.0), (400.0, 0.0, 125.0))
    assert reads.search.bounds == src.bounds and reads.wider is None
    assert room_for_ends(src, first, AROUND, AC, FlightPlanSettings(), (0.0, 0.0, 125.0), (400.0, 0.0, 125.0),
                         wider=False).wider is None
