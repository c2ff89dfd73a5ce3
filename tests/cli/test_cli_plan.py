import csv
import json
import math

import pytest

from agrifly.cli import build_parser, main
from agrifly.errors import AgriflyInputError
from support import run_cli


def test_the_report_names_the_limits_given_and_a_search_that_gave_up_unflyable(tmp_path):
    """The last line had said "agrifly's generic limits (the paper's 15 m/s ... unless changed)" after --airspeed
    12, and the first "stopped at iteration 16 once flyable" of a search that gave up with nothing flyable (the
    aerosonde's 110 m turns on the 200 m map; a new user's reading of the README)."""
    code, stdout, _ = run_cli("plan", "--map", "map1", "--airspeed", "12", "--pop", "20", "--iters", "5", "--no-figure",
                              "--export", "none", "--allow-infeasible", "--out", str(tmp_path / "a"))
    assert code == 0 and stdout.strip().splitlines()[-1].startswith(
        "aircraft: agrifly's generic aircraft at the limits given (12 m/s, 15/15 deg climb/dive, 35 deg bank)")
    code, stdout, _ = run_cli("plan", "--map", "map1", "--aircraft", "aerosonde", "--start", "0,0,20", "--no-figure",
                              "--export", "none", "--allow-infeasible", "--out", str(tmp_path / "b"))
    first = stdout.splitlines()[0]
    assert code == 0 and "INFEASIBLE" in stdout and ", stopped at iteration 16 with nothing flyable)" in first, first


def test_plan_writes_its_files(tmp_path):
    out = tmp_path / "run"
    code, stdout, stderr = run_cli("plan", "--map", "map1", "--pop", "20", "--iters", "10", "--out", str(out),
                                   "--patience", "0", "--allow-infeasible")
    assert code == 0, stderr
    assert "objective F =" in stdout and "wrote" in stdout
    # no --aircraft: the report says that no modelled aircraft flies these limits
    assert stdout.strip().splitlines()[-1].startswith("aircraft: agrifly's generic limits")
    assert "not checked against a flight model" in stdout
    assert sorted(p.name for p in out.iterdir()) == ["coverage.png", "mission.html", "mission.param", "mission.plan",
                                                     "mission.waypoints", "path.csv", "path.geojson", "path.kml",
                                                     "plan.png", "summary.json"]
    with open(out / "path.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["x", "y", "z", "agl", "lat", "lon", "alt_amsl"]
    assert len(rows) == 101
    assert [float(v) for v in rows[1][:3]] == [0.0, 0.0, 10.0]
    assert [float(v) for v in rows[-1][:3]] == [200.0, 200.0, 30.0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["algorithm"] == "dbo" and summary["seed"] == 0 and summary["pop"] == 20
    assert summary["formulation"] == "terrain-following" and summary["attempts"] >= 1
    assert summary["iters"] == 10 and summary["convergence_parts"]["iterations"] == 10
    assert len(summary["convergence"]) == 10 + summary["convergence_parts"]["polish_polls"]
    assert summary["convergence"][-1] == summary["cost"]
    assert set(summary["terms"]) == {"F1", "F2", "F3", "F4"}
    assert summary["length_m"] == pytest.approx(summary["terms"]["F1"])
    assert (out / "plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_json_output_matches_the_file(tmp_path):
    out = tmp_path / "j"
    code, stdout, _ = run_cli("plan", "--pop", "10", "--iters", "3", "--seed", "5", "--out", str(out),
                              "--json", "--no-figure", "--allow-infeasible")
    assert code == 0
    printed = json.loads(stdout)
    assert printed == json.loads((out / "summary.json").read_text())
    assert printed["seed"] == 5
    assert not (out / "plan.png").exists() and not (out / "mission.html").exists()


def test_same_seed_same_files(tmp_path):
    args = ["plan", "--map", "map2", "--pop", "10", "--iters", "5", "--no-figure", "--allow-infeasible"]
    assert main(args + ["--out", str(tmp_path / "a")]) == 0
    assert main(args + ["--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "a" / "path.csv").read_text() == (tmp_path / "b" / "path.csv").read_text()


def test_weights_and_no_kinematic_penalty_reach_the_plan(tmp_path):
    out = tmp_path / "w"
    assert main(["plan", "--weights", "1,0,0,0", "--no-kinematic-penalty", "--pop", "10", "--iters", "3",
                 "--no-figure", "--allow-infeasible", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["weights"] == [1.0, 0.0, 0.0, 0.0] and s["kinematic_penalty"] is False


def test_infeasible_plan_exits_3(tmp_path, capsys):
    # map3 with a tiny budget and no restart: the best path found is not flyable
    code = main(["plan", "--map", "map3", "--pop", "4", "--iters", "1", "--restarts", "0", "--no-figure",
                 "--out", str(tmp_path / "x")])
    assert code == 3
    err = capsys.readouterr().err.strip()
    assert "not flyable" in err and len(err.splitlines()) == 1
    assert (tmp_path / "x" / "summary.json").exists()  # written, but not presented as good


def test_no_flyable_path_is_explained_in_one_line(tmp_path, capsys):
    # 40 m to lose 53 m of height: steeper than the 15 deg dive limit over any route without circles
    code = main(["plan", "--map", "map1", "--start", "100,20,80", "--end", "100,60,27", "--no-figure",
                 "--export", "none", "--helices", "never", "--out", str(tmp_path / "x")])
    assert code == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "15 deg dive limit" in err[0] and "the end would have to be" in err[0] and "along the path" in err[0]
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert not summary["feasibility"]["feasible"] and "dive" in summary["feasibility"]["where"]
    assert summary["attempts"] == 5  # the default 4 restarts were spent


def test_a_descent_too_steep_for_any_route_is_flown_in_circles(tmp_path, capsys):
    # the same mission with circles allowed (the default): 53 m down over 40 m, it circles on a searched route
    code = main(["plan", "--map", "map1", "--start", "100,20,80", "--end", "100,60,27", "--no-figure",
                 "--export", "none", "--out", str(tmp_path / "x")])
    out = capsys.readouterr().out
    summary = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert code == 0 and summary["feasibility"]["feasible"]
    route = summary["route"]
    assert route["found"] and route["turning_deg"] >= 270.0 and route["length_m"] >= 53.0 / math.tan(math.radians(15))
    assert "flown along a searched route: " in out and summary["attempts"] > 5  # the search without circles counts


@pytest.mark.parametrize("args, fragment", [
    (["--time-limit", "0"], "the time limit must be > 0 seconds"),
    (["--restarts", "-1"], "restarts must be >= 0"),
    (["--formulation", "spline"], "invalid choice: 'spline'"),
    (["--band-weight", "-2"], "band_weight must lie in [0, 1e6]"),
    (["--max-agl", "3"], "max_agl_m (3) must exceed min_clearance_m"),
])
def test_search_options_refused_clearly(args, fragment, tmp_path, capsys):
    assert main(["plan", *args, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and fragment in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("typo", ["--win", "--seed=1 --iter", "--no-fig", "--windo"])
def test_abbreviated_or_unknown_options_are_refused(typo, capsys):
    code = main(["plan", *typo.split(), "3"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"agrifly: error: unknown option {typo.split()[-1]}; did you mean --")  # the full ones


def test_values_that_start_with_a_minus_are_values_of_every_option_that_takes_one():
    args = build_parser().parse_args(["plan", "--start", "-5,0,10", "--end", "-.5,2,3", "--weights", "-1,1,1,1",
                                      "--seed", "-3", "--wind", "-2,90", "--no-figure"])
    assert (args.start, args.end, args.weights, args.seed, args.wind) == ((-5.0, 0.0, 10.0), (-0.5, 2.0, 3.0),
                                                                          "-1,1,1,1", -3, "-2,90")
    with pytest.raises(AgriflyInputError, match="unrecognized arguments: -5"):  # a flag takes no value
        build_parser().parse_args(["plan", "--no-figure", "-5"])


@pytest.mark.parametrize("formats, files", [("geojson", {"path.geojson"}), ("kml,geojson", {"path.kml", "path.geojson"}),
                                             ("waypoints", {"mission.waypoints", "mission.param"})])
def test_each_export_format_alone_writes_just_its_files(tmp_path, formats, files):
    out = tmp_path / "x"
    assert main(["plan", "--pop", "6", "--iters", "2", "--no-figure", "--export", formats, "--out", str(out),
                 "--allow-infeasible"]) == 0
    assert {p.name for p in out.iterdir()} == {"path.csv", "summary.json"} | files


def test_listings():
    code, out, _ = run_cli("algorithms")
    names = [line.split("\t")[0] for line in out.splitlines()]
    assert code == 0 and {"dbo", "mdbo", "dbo123", "dbo124", "dbo134", "dbo234"} <= set(names)
    code, out, _ = run_cli("maps")
    assert code == 0 and [line.split("\t")[0] for line in out.splitlines()] == ["map1", "map2", "map3"]



def test_the_command_list_loads_no_numpy_and_each_command_gets_all_its_flags():
    import subprocess
    import sys

    from agrifly.cli import flags
    from agrifly.cli.parser import COMMANDS

    code = ("import sys, contextlib, io\nfrom agrifly.cli import main\nwith contextlib.redirect_stdout(io.StringIO()):\n"
            "    try: main(['--help'])\n    except SystemExit: pass\nprint(sorted(m for m in sys.modules if m.split('.')[0] "
            "in ('numpy', 'scipy', 'numba')))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"  # issue 26: `agrifly --help` at Python's start-up cost
    every = build_parser()._subparsers._group_actions[0].choices
    for name in COMMANDS:  # the parser of a command run alone holds every flag of that command
        alone = build_parser([name])._subparsers._group_actions[0].choices[name]
        assert sorted(alone._option_string_actions) == sorted(every[name]._option_string_actions)
        assert (len(alone._option_string_actions) > 2) == hasattr(flags, name)  # -h and --help
    assert {f for f in vars(flags) if callable(getattr(flags, f)) and f in COMMANDS} | {"algorithms", "maps"} == set(COMMANDS)


def test_the_agrifly_command_is_console_which_returns_the_status_and_freezes_what_is_left():
    import subprocess
    import sys
    from importlib.metadata import entry_points

    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "agrifly"]
    assert script.value == "agrifly.__main__:console"
    code = ("import gc, contextlib, io\nfrom agrifly.__main__ import console\nwith contextlib.redirect_stdout(io.StringIO()):\n"
            "    status = console(['maps'])\nprint(status, gc.get_freeze_count() > 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["0", "True"]
    code, _, err = run_cli("plan", "--pop", "1")  # python -m agrifly: the same function, the same statuses
    assert code == 2 and err.startswith("agrifly: error:")


BAD = [
    (["plan", "--pop", "1"], "pop (population size) must be >= 2, got 1"),
    (["plan", "--iters", "0"], "iters (iterations) must be >= 1, got 0"),
    (["plan", "--algorithm", "nope"], "unknown algorithm 'nope'"),
    (["plan", "--map", "map9"], "invalid choice: 'map9'"),
    (["plan", "--start", "300,0,10"], "start (300, 0) is outside the map"),
    (["plan", "--start", "-5,0,10"], "start (-5, 0) is outside the map"),
    (["plan", "--start", "100,100,20"], "is under the terrain"),
    (["plan", "--start", "0,0,2"], "only 2.00 m above the terrain"),
    (["plan", "--weights", "-1,0.3,0.65,1"], "weight w1 must lie in [0, 1e6], got -1"),
    (["plan", "--weights", "0.3,0.3"], "weights must be four numbers"),
    (["plan", "--weights", "nan,0.3,0.65,1"], "w1 must be a finite number"),
    (["plan", "--start", "1,2"], "expected three numbers X,Y,Z"),
    (["plan", "--pop", "ten"], "invalid int value: 'ten'"),
    (["frobnicate"], "unknown command 'frobnicate'"),
    (["plan", "--end", "100,100,30"], "end (100, 100, 30) is under the terrain (ground at 60.06 m there)"),
    (["plan", "--start", "0,0,4.9"], "start (0, 0, 4.9) is only 4.90 m above the terrain; the aircraft needs at least 5 m"),
    (["plan", "--start", "0,0,10", "--end", "0,0,30"], "start and end must differ horizontally"),
    (["plan", "--airspeed", "nan"], "airspeed_mps must be finite, got nan"),
    (["plan", "--airspeed", "-3"], "airspeed_mps must be > 0, got -3"),
    (["plan", "--max-bank", "95"], "max_bank_deg must lie in (0, 90) degrees, got 95"),
    (["plan", "--spray-band", "30,8"], "spray_agl_max_m (8) must exceed spray_agl_min_m (30)"),
    (["plan", "--spray-band", "8"], "--spray-band: expected 2 comma-separated numbers"),
    (["plan", "--swath", "0"], "swath_m must be > 0, got 0"),
    (["plan", "--weights", "0,0,0,0"], "at least one weight must be > 0"),
    (["plan", "--weights", "inf,0,0,1"], "w1 must be a finite number, got inf"),
    (["plan", "--start", "nan,0,10"], "start must be finite"),
    (["plan", "--seed", "-1"], "seed must be >= 0, got -1"),
    (["plan", "--export", "gpx"], "unknown export format 'gpx'"),
    (["plan", "--dem", "/no/such.tif", "--start", "0,0,1", "--end", "1,1,1"], "DEM file '/no/such.tif' does not exist"),
    (["plan", "--dem", "x.xyz", "--start", "0,0,1", "--end", "1,1,1"], "does not exist"),
    (["plan", "--window", "0,0,10,10"], "--window, --window-geo, --margin, --dem-origin and --dem-cell apply to --dem only"),
    (["plan", "--origin", "0,200"], "origin longitude must lie in [-180, 180] degrees, got 200"),
    (["evaluate", "/no/path.csv"], "path file '/no/path.csv' does not exist"),
    (["export", "/no/path.csv"], "path file '/no/path.csv' does not exist"),
    (["bench", "--function", "F0"], "unknown function 'F0'"),
    (["reproduce", "--only", "fig99"], "unknown experiment 'fig99'"),
    (["plan", "--pop", "1", "--json"], "pop (population size) must be >= 2, got 1"),
    # a misspelt option is named with the nearest one, before the required ones are missed
    (["cover", "--map", "map1", "--feild", "1,1;2,1;2,2"], "unknown option --feild; did you mean --field?"),
    (["plan", "--pops", "3"], "unknown option --pops; did you mean --pop?"),
    (["plan", "--win=0,0,1,1"], "unknown option --win; did you mean --wind or --window or --window-geo?"),
    (["simulate", "x.waypoints", "--xyzzy"], "unknown option --xyzzy"),
    # geographic input: degrees in the message, and the hint when latitude and longitude look swapped
    (["plan", "--start-geo", "102.7,25.0,20", "--end-geo", "25.001,102.701,30"],
     "--start-geo: latitude 102.7 is outside [-90, 90] degrees; latitude and longitude swapped?"),
    (["plan", "--start-geo", "25.0003,102.7005,20", "--end-geo", "25.021,102.701,30"],
     "--end-geo 25.021,102.701 is outside the terrain (local x 101.0, y 2326.2 m); the terrain covers "
     "lat 25.00000..25.00181, lon 102.70000..102.70198"),
]


@pytest.mark.parametrize("args, fragment", BAD)
def test_bad_invocations_one_line_exit_2_no_output_dir(tmp_path, args, fragment):
    out = tmp_path / "never"
    code, stdout, stderr = run_cli(*args, "--out", str(out)) if args[0] in ("plan", "export", "reproduce") else run_cli(*args)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("agrifly: error: ")
    assert fragment in lines[0]
    assert "Traceback" not in stderr
    assert not out.exists()


def test_output_path_that_is_a_file(tmp_path, capsys):
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    assert main(["plan", "--pop", "4", "--iters", "1", "--no-figure", "--out", str(target)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err
    assert target.read_text() == "keep me"


def test_internal_errors_are_not_user_errors(monkeypatch, capsys):
    import agrifly.cli.commands

    def broken(*a, **k):
        raise RuntimeError("boom")

    monkeypatch.setattr(agrifly.cli.commands, "plan_mission", broken)
    assert main(["plan"]) == 1
    err = capsys.readouterr().err
    assert "internal error" in err and "Traceback" not in err
    assert main(["--debug", "plan"]) == 1
    assert "Traceback" in capsys.readouterr().err


def test_a_reader_that_leaves_the_pipe_ends_the_command_quietly(tmp_path):
    """`agrifly plan ... | head -1`: once the reader has gone, writing stdout raises BrokenPipeError; the
    command ends with 141 (128 + SIGPIPE, as a shell reports it) and says nothing, its files written
    (it had said "internal error ... this is a bug")."""
    import os
    import subprocess
    import sys

    out = tmp_path / "run"
    read, write = os.pipe()
    os.close(read)  # the reader gone before the first line
    proc = subprocess.run([sys.executable, "-m", "agrifly", "plan", "--map", "map1", "--pop", "10", "--iters", "3",
                           "--no-figure", "--export", "none", "--allow-infeasible", "--out", str(out)],
                          stdout=write, stderr=subprocess.PIPE, text=True)
    os.close(write)
    assert (proc.returncode, proc.stderr) == (141, "")
    assert (out / "path.csv").is_file() and (out / "summary.json").is_file()


def test_view_regenerates_mission_html(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["plan", "--map", "map2", "--pop", "10", "--iters", "3", "--no-figure", "--export", "none",
                 "--allow-infeasible", "--out", str(out)]) == 0
    assert not (out / "mission.html").exists()
    capsys.readouterr()
    assert main(["view", str(out), "--no-open"]) == 0
    assert capsys.readouterr().out.strip() == str(out / "mission.html")
    text = (out / "mission.html").read_text()
    assert "Plotly.newPlot" in text and '"name":"waypoints"' in text and "sprayer on" in text
    assert main(["view", str(tmp_path / "nothing")]) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_a_plan_for_a_modelled_aircraft_does_not_say_it_is_unchecked(tmp_path):
    code, stdout, stderr = run_cli("plan", "--map", "map1", "--aircraft", "aerosonde", "--start", "0,0,16", "--pop", "10",
                                   "--iters", "2", "--restarts", "0", "--helices", "never", "--no-figure", "--export", "none",
                                   "--allow-infeasible", "--out", str(tmp_path / "a"))
    assert code == 0, stderr
    assert "objective F =" in stdout and "generic limits" not in stdout
