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
    assert r.result.evaluations > alone.result.evaluations  # both reads' searches count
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
