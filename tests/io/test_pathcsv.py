"""path.csv: the path written is the path planned and checked, to the last bit."""

import numpy as np

from agrifly.flight.aircraft import FixedWing
from agrifly.flight.feasibility import check_path
from agrifly.io.pathcsv import path_csv, read_path_csv
from agrifly.planning.plan import plan
from agrifly.spec import MissionSpec
from agrifly.terrain.site import Site


def test_x_y_z_read_back_as_the_floats_written(tmp_path):
    rng = np.random.default_rng(3)
    path = np.column_stack([rng.uniform(-5e3, 5e3, 200), rng.uniform(-1e-7, 1e-7, 200), rng.uniform(0, 3e3, 200)])
    path[0] = [0.1 + 0.2, 1.0 / 3.0, -0.0]
    (tmp_path / "p.csv").write_text(path_csv(path, path[:, 2]))
    back = read_path_csv(tmp_path / "p.csv")
    assert back.shape == path.shape and np.array_equal(back, path)
    assert (tmp_path / "p.csv").read_text().splitlines()[1].startswith("0.30000000000000004,0.3333333333333333,-0.0,")


def test_the_map3_plan_read_back_from_its_file_passes_the_checks_it_was_planned_within(tmp_path):
    """Its path dives at 14.993 deg, by the 15 deg limit; written to 1 mm, one of its short segments read back
    as a dive of 15.005 deg (2026-12-25)."""
    r = plan(MissionSpec(Site.of("map3")))
    assert r.feasibility.feasible and r.feasibility.max_dive_deg > 14.99  # by the limit
    (tmp_path / "path.csv").write_text(path_csv(r.path, r.agl, r.geo))
    back = read_path_csv(tmp_path / "path.csv")
    assert np.array_equal(back, r.path)
    again = check_path(back, Site.of("map3").terrain, FixedWing())
    assert again.feasible and again.max_dive_deg == r.feasibility.max_dive_deg


def test_a_limit_broken_by_a_hair_is_shown_beyond_it():
    """A straight dive of 15.005 deg: the problem shows the excess ("15.01"), not "15.0 deg > 15 deg"."""
    x = np.linspace(0.0, 100.0, 51)
    z = 500.0 - x * np.tan(np.radians(15.005))
    report = check_path(np.column_stack([x, 0.0 * x, z]), Site.of("map1").terrain, FixedWing(max_agl_m=1e4))
    (dive,) = [p for p in report.problems() if p.startswith("dive")]
    assert dive.startswith("dive 15.01 deg > 15 deg at ")


def test_a_geographic_column_that_is_not_a_finite_number_is_refused_by_name(tmp_path):
    import pytest

    from agrifly.errors import AgriflyInputError
    from agrifly.io.pathcsv import PATH_COLUMNS

    (tmp_path / "p.csv").write_text("x,y,z,lat,lon\n0,0,10,25.0,102.7\n1,0,10,nan,102.7\n")
    with pytest.raises(AgriflyInputError, match=r"line 3: expected a number in column lat$"):
        read_path_csv(tmp_path / "p.csv", PATH_COLUMNS)
    (tmp_path / "q.csv").write_text("x,y,z,spray\n0,0,10,1\n1,0,10,0\n")
    path, cols = read_path_csv(tmp_path / "q.csv", PATH_COLUMNS)
    assert cols["spray"].tolist() == [1, 0] and cols["lat"] is None and cols["sortie"] is None


def test_a_sprayer_state_or_sortie_that_is_no_whole_number_is_refused_not_truncated(tmp_path):
    """A spray of 0.6 had been read as 0 (off) and a sortie of 1.9 as 1; a spray of 2 or -1 had been taken."""
    import pytest

    from agrifly.errors import AgriflyInputError
    from agrifly.io.pathcsv import PATH_COLUMNS

    for column, value, what in (("spray", "0.6", "0 or 1"), ("spray", "2", "0 or 1"), ("spray", "-1", "0 or 1"),
                                ("sortie", "1.9", "a whole number >= 0"), ("sortie", "1e30", "a whole number >= 0")):
        (tmp_path / "p.csv").write_text(f"x,y,z,{column}\n0,0,10,1\n1,0,10,{value}\n")
        with pytest.raises(AgriflyInputError, match=rf"line 3: expected {what} in column {column}$"):
            read_path_csv(tmp_path / "p.csv", PATH_COLUMNS)


def test_python_s_own_number_literals_and_a_lat_without_its_lon_are_refused(tmp_path):
    """``float("1_0")`` is 10 in Python, not in a CSV; a lat column without lon had been passed over (a review)."""
    import pytest

    from agrifly.errors import AgriflyInputError
    from agrifly.io.pathcsv import PATH_COLUMNS, check_placed
    from agrifly.terrain.geo import GeoReference

    (tmp_path / "p.csv").write_text("x,y,z\n0,0,10\n1_0,0,10\n")
    with pytest.raises(AgriflyInputError, match="line 3: expected numbers in columns x,y,z"):
        read_path_csv(tmp_path / "p.csv")
    (tmp_path / "q.csv").write_text("x,y,z,lat\n0,0,10,25.0\n10,0,10,25.0\n")
    path, cols = read_path_csv(tmp_path / "q.csv", PATH_COLUMNS)
    with pytest.raises(AgriflyInputError, match="has a lat column without its lon: give both or neither"):
        check_placed(path, cols, GeoReference(25.0, 102.7, 0.0), "q.csv")
