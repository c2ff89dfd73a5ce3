import json

import pytest

from agrifly.cli import main
from agrifly.io.pathcsv import read_path_csv


def write_line(tmp_path, rows, header="x,y,z"):
    f = tmp_path / "p.csv"
    f.write_text(header + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return f


def test_evaluate_json_on_a_hand_made_pass(tmp_path, capsys):
    f = write_line(tmp_path, [(10, 100, 20), (60, 100, 20), (110, 100, 20)])
    assert main(["evaluate", str(f), "--map", "map1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["coverage_rate"] == 2000 / 40000
    assert report["counting"] == "passes" and report["swath_m"] == 20 and report["cell_m"] == 1
    assert set(report["deposition"]) >= {"cv", "cu", "underdosed_share", "mean_lpha"}


def test_evaluate_options_reach_the_report(tmp_path, capsys):
    f = write_line(tmp_path, [(10, 100, 20), (110, 100, 20)])
    assert main(["evaluate", str(f), "--swath", "10", "--cell", "2", "--counting", "samples", "--c-ideal", "3",
                 "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert (r["swath_m"], r["cell_m"], r["counting"], r["c_ideal"]) == (10, 2, "samples", 3)
    assert r["target_cells"] == 100 * 100


def test_evaluate_reads_a_plan_output(tmp_path, capsys):
    out = tmp_path / "plan"
    assert main(["plan", "--pop", "10", "--iters", "3", "--no-figure", "--allow-infeasible", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(out / "path.csv"), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    summary = json.loads((out / "summary.json").read_text())
    assert evaluated["coverage_rate"] == pytest.approx(summary["irrigation"]["coverage_rate"], abs=2e-4)


def test_evaluate_human_output(tmp_path, capsys):
    f = write_line(tmp_path, [(10, 100, 20), (110, 100, 20)], header="agl,z,y,x")
    f.write_text("agl,z,y,x\n5,20,100,10\n5,20,100,110\n")
    assert main(["evaluate", str(f), "--polygon", "0,90;200,90;200,110;0,110"]) == 0
    out = capsys.readouterr().out
    assert "coverage rate 0.5000" in out and "4000 target cells" in out


@pytest.mark.parametrize(
    "content, fragment",
    [
        ("x,y\n1,2\n3,4\n", "needs a header with columns x,y,z; missing z"),
        ("x,y,z\n1,2,3\n", "has 1 sample(s)"),
        ("x,y,z\n1,2,3\na,b,c\n", "line 3: expected numbers"),
        ("x,y,z\n1,2,3\n4,nan,6\n", "line 3: NaN or infinite"),
        ("", "is empty"),
        ("x,y,z\n500,500,3\n600,600,3\n", "entirely outside the map"),
        ("x,y,z\n50,50,20\n50,50,20\n", "a path needs at least two distinct samples, got one point repeated"),
    ],
)
def test_evaluate_bad_files(tmp_path, capsys, content, fragment):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    assert main(["evaluate", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_evaluate_binary_and_missing(tmp_path, capsys):
    f = tmp_path / "bin.csv"
    f.write_bytes(b"\x00\x01\x02\xff\xfe")
    assert main(["evaluate", str(f)]) == 2
    assert "is not UTF-8 text" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path / "none.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_evaluate_bad_numbers(tmp_path, capsys):
    f = write_line(tmp_path, [(10, 100, 20), (110, 100, 20)])
    for args, fragment in ((["--swath", "-1"], "swath must be > 0"), (["--cell", "0"], "cell size must be > 0"),
                           (["--c-ideal", "-2"], "c_ideal must be >= 0"), (["--polygon", "1,2;3"], "--polygon"),
                           (["--polygon", "0,0;200,200;200,0;0,200"], "the target polygon is not a simple polygon")):
        assert main(["evaluate", str(f), *args]) == 2
        assert fragment in capsys.readouterr().err


def test_read_path_csv_extra_columns(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("\ufeffX, Y ,z,agl\n0,0,10,10\n\n1,2,3,4\n")
    assert read_path_csv(f).tolist() == [[0, 0, 10], [1, 2, 3]]


def test_evaluate_reproduces_the_irrigation_of_the_plan_and_the_cover_that_wrote_the_path(tmp_path, capsys):
    """A plan flown at 10 m/s: evaluate --airspeed 10 gives its summary's coverage and dose (it had assumed
    15 m/s: nominal 10 L/ha, not 15).  A cover's path.csv: its spray column is read, so the lane pieces it
    leaves unsprayed are not counted (evaluate had said coverage 1.000 against the cover's 0.739)."""
    from agrifly.cli import main

    plan = tmp_path / "plan"
    assert main(["plan", "--map", "map1", "--airspeed", "10", "--no-figure", "--export", "none", "--out", str(plan)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(plan / "path.csv"), "--map", "map1", "--airspeed", "10", "--json"]) == 0
    got, want = json.loads(capsys.readouterr().out), json.loads((plan / "summary.json").read_text())["irrigation"]
    assert got["coverage_rate"] == want["coverage_rate"]
    assert got["deposition"]["nominal_lpha"] == want["deposition"]["nominal_lpha"] == 15.0
    assert got["deposition"]["mean_lpha"] == want["deposition"]["mean_lpha"]
    cov, field = tmp_path / "cover", "115,55;160,55;160,85;115,85"
    assert main(["cover", "--map", "map1", "--field", field, "--airspeed", "10", "--max-bank", "40", "--swath", "10",
                 "--spray-band", "5,15", "--min-clearance", "3", "--spray-agl", "8", "--allow-incomplete", "--no-figure",
                 "--export", "none", "--out", str(cov)]) == 0
    ev = json.loads((cov / "summary.json").read_text())["evaluation"]
    assert 0.5 < ev["coverage_rate"] < 0.9  # pieces of lane the band leaves unsprayed
    capsys.readouterr()
    assert main(["evaluate", str(cov / "path.csv"), "--map", "map1", "--swath", repr(ev["counted_width_m"]),
                 "--airspeed", "10", "--polygon", field, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["coverage_rate"] == ev["coverage_rate"]


def test_evaluate_over_a_field_in_a_wind_counts_the_spray_where_it_lands(tmp_path, capsys):
    """A cover flown in 3 m/s from the east, its lanes moved upwind so that the spray lands on the field: its
    evaluation counts each pass where its spray lands.  evaluate over the field had counted it under the
    aircraft (coverage 0.840 against the cover's 0.983); over a --polygon it now counts it where it lands, as
    the cover and simulate over a field do (their grids and release heights differ by a little)."""
    import numpy as np

    from agrifly.cli import main

    np.savez(tmp_path / "g.npz", heights=np.zeros((301, 301)), cell=np.array([0.0001, 0.0001]),
             origin=np.array([-84.3, 36.5]), crs="geographic")
    field = "-150,-150;150,-150;150,150;-150,150"
    cov = tmp_path / "cover"
    assert main(["cover", "--dem", str(tmp_path / "g.npz"), "--home", "-400,-400,25", "--field", field, "--wind", "3,90",
                 "--no-figure", "--export", "none", "--out", str(cov)]) == 0
    ev = json.loads((cov / "summary.json").read_text())["evaluation"]
    capsys.readouterr()
    assert main(["evaluate", str(cov / "path.csv"), "--dem", str(tmp_path / "g.npz"), "--swath", repr(ev["counted_width_m"]),
                 "--wind", "3,90", "--polygon", field, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["coverage_rate"] == pytest.approx(ev["coverage_rate"], abs=0.01)


def test_a_path_spraying_off_the_terrain_is_said_to_lose_that_spray(tmp_path, capsys):
    """Half of this pass lies beyond map1's east edge (x 200): the grid ends with the terrain, so its spray there
    is not counted, and evaluate had said nothing of it (a review, 2026-12-25).  With the sprayer off beyond the
    edge nothing is lost, and nothing is said."""
    f = write_line(tmp_path, [(100, 100, 20), (200, 100, 20), (300, 100, 20)])
    assert main(["evaluate", str(f), "--json"]) == 0
    err = capsys.readouterr().err
    assert "1 of 3 samples of the path spray off the terrain (x in [0, 200], y in [0, 200])" in err
    f.write_text("x,y,z,spray\n100,100,20,1\n200,100,20,0\n300,100,20,0\n")
    assert main(["evaluate", str(f), "--json"]) == 0
    assert "off the terrain" not in capsys.readouterr().err
