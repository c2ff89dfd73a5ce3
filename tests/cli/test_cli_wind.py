"""Wind drift: closed forms of the model, mass balance, symmetry, and missions that compensate."""



from support import run_cli


def test_spraying_above_the_wind_limit_is_refused_but_evaluate_reports(tmp_path):
    code, _, stderr = run_cli("plan", "--map", "map1", "--wind", "7,270", "--out", str(tmp_path / "never"))
    assert code == 2 and "exceeds the spraying limit 6 m/s" in stderr and not (tmp_path / "never").exists()
    csv = tmp_path / "p.csv"
    csv.write_text("x,y,z\n20,100,15\n180,100,15\n")
    code, stdout, stderr = run_cli("evaluate", str(csv), "--map", "map1", "--wind", "7,270", "--droplet-vmd", "fine")
    assert code == 0, stderr
    assert "drift in 7 m/s wind from 270 deg" in stdout


def test_a_cover_s_times_liquid_and_tank_are_those_flown_over_the_ground_in_the_wind(tmp_path):
    """Lanes north-south across 5 m/s from the east, at 15 m/s to the air: each is flown at sqrt(15^2 - 5^2) =
    14.14 m/s over the ground, not 15.  The times, the liquid and the tank's sorties had been taken at the
    airspeed: 147 s and 44.0 L for what takes 156 s and 46.7 L, and sorties of 10.25 L for a 10 L tank (a review)."""
    import csv
    import json
    import math

    import numpy as np
    import pytest

    from agrifly.cli import main

    np.save(tmp_path / "flat.npy", np.zeros((201, 201)))
    out = tmp_path / "w"
    assert main(["cover", "--dem", str(tmp_path / "flat.npy"), "--dem-cell", "10", "--dem-origin", "0,0", "--home",
                 "400,400,10", "--field", "500,500;800,500;800,700;500,700", "--wind", "5,90", "--angle", "0",
                 "--tank", "10", "--export", "none", "--no-figure", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "path.csv").open()))
    xyz = np.array([[float(r[k]) for k in "xyz"] for r in rows])
    on = np.array([r["spray"] == "1" for r in rows])[:-1] & (np.diff([int(r["sortie"]) for r in rows]) == 0)
    d = np.diff(xyz, axis=0)
    lane = d[on]
    assert np.allclose(lane[:, 0], 0.0, atol=1e-6)  # north-south: the wind straight across
    # each sprayed segment at the horizontal airspeed its slope leaves, crossing the wind
    vh = 15.0 * np.hypot(lane[:, 0], lane[:, 1]) / np.linalg.norm(lane, axis=1)
    expected = float(np.sum(np.abs(lane[:, 1]) / np.sqrt(vh ** 2 - 25.0)))
    s = json.loads((out / "summary.json").read_text())["evaluation"]
    assert s["spray_time_s"] == pytest.approx(expected, rel=1e-9)
    assert s["spray_time_s"] > 1.05 * float(np.linalg.norm(lane, axis=1).sum()) / 15.0
    assert s["liquid_l"] == pytest.approx(18.0 / 60.0 * expected, rel=1e-9)
    assert all(x["liquid_l"] <= 10.0 + 1e-9 for x in s["sorties"])
    assert sum(x["spray_time_s"] for x in s["sorties"]) == pytest.approx(expected, rel=1e-9)
    assert math.isclose(s["flight_time_s"], sum(x["flight_time_s"] for x in s["sorties"]), rel_tol=1e-9)
