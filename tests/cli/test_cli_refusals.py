"""Input no command can use, refused in one line with exit 2 and nothing written (each had ended in
"internal error ... this is a bug": found by a review of 2026-12-25)."""

import json

import numpy as np
import pytest

from agrifly.cli import main


def _plan_file(tmp_path):
    out = tmp_path / "run"
    assert main(["plan", "--map", "map1", "--pop", "10", "--iters", "3", "--no-figure", "--export", "plan",
                 "--allow-infeasible", "--out", str(out)]) == 0
    return out / "mission.plan"


def _bad_plan(tmp_path):
    doc = json.loads(_plan_file(tmp_path).read_text())
    doc["mission"]["items"][1]["params"][0] = "a"
    (tmp_path / "bad.plan").write_text(json.dumps(doc))
    return ["simulate", str(tmp_path / "bad.plan"), "--map", "map1", "--no-figure"]


def _npz_nodata(tmp_path):
    np.savez(tmp_path / "nd.npz", heights=np.zeros((50, 50)), cell=10.0, origin=np.array([0.0, 0.0]), nodata="x")
    return ["plan", "--dem", str(tmp_path / "nd.npz"), "--start", "10,10,30", "--end", "300,300,30", "--no-figure"]


def _csv(tmp_path, text, *argv):
    (tmp_path / "p.csv").write_text(text)
    return [argv[0], str(tmp_path / "p.csv"), *argv[1:]]


@pytest.mark.parametrize("make, line", [
    (lambda t: _csv(t, "x,y,z,sortie\n10,10,80,1\n100,100,90,2\n", "simulate", "--map", "map1", "--no-figure"),
     "path file '{t}/p.csv': a sortie of 1 sample; a flight needs at least 2"),
    (lambda t: _csv(t, "x,y,z,sortie\n10,10,80,0\n100,100,90,0\n150,150,30,1\n", "export", "--map", "map1"),
     "path file '{t}/p.csv': a sortie of 1 sample; a flight needs at least 2"),  # had been an internal error
    (lambda t: _csv(t, "x,y,z\n0,0,50\n1e300,0,50\n", "evaluate", "--map", "map1"),
     "path file '{t}/p.csv', line 3: the sample (1e+300, 0, 50) m lies beyond any place on Earth (|x|, |y| <= 2e+07 m, "
     "|z| <= 100000 m)"),
    (lambda t: _csv(t, "x,y,z\n10,10,50\n100,100,50\n", "evaluate", "--map", "map1", "--swath", "1e12"),
     "swath must be at most 500 m (no sprayer is wider), got 1e+12"),
    (_npz_nodata, "the nodata value of '{t}/nd.npz' must be a number, got 'x'"),
    (_bad_plan, "mission file '{t}/bad.plan': item 2: its command, frame and params must be numbers (null for an "
                "unused param)"),
])
def test_input_no_command_can_use_is_refused_in_one_line(tmp_path, capsys, make, line):
    argv = make(tmp_path)
    capsys.readouterr()
    assert main([*argv, *([] if argv[0] == "evaluate" else ["--out", str(tmp_path / "o")])]) == 2
    assert capsys.readouterr().err.strip().splitlines() == ["agrifly: error: " + line.format(t=tmp_path)]
    assert not (tmp_path / "o").exists()


QUICK = ["plan", "--map", "map1", "--pop", "10", "--iters", "3", "--no-figure", "--allow-infeasible"]


@pytest.mark.parametrize("extra, line", [
    (["--droplet-vmd", "coarse"], "the droplet spectrum (VMD 365 um) does nothing in still air: droplets drift only "
                                  "in a wind"),
    (["--wind", "0,90", "--droplet-vmd", "coarse"], "the droplet spectrum (VMD 365 um) does nothing in still air: "
                                                    "droplets drift only in a wind"),
    (["--max-wind", "3"], "the wind limit of 3 m/s does nothing without a wind"),
    (["--obstacle-margin", "7"], "an obstacle margin of 7 m without obstacles does nothing"),
    (["--pump-relay", "2", "--pump-pwm", "1800,1000"], "a pump on a relay is switched on and off, not by PWM: the pump "
                                                       "PWM 1800,1000 does nothing"),
    (["--export", "none", "--finish", "rtl"], "the flight-plan settings (autopilot, launch, finish, altitude frame, "
                                              "waypoints, pump) shape the mission files, and none is written: they do "
                                              "nothing here"),
    (["--export", "geojson,kml", "--autopilot", "px4", "--pump-actuator", "1"],
     "the flight-plan settings (autopilot, launch, finish, altitude frame, waypoints, pump) shape the mission files, "
     "and none is written: they do nothing here"),
])
def test_a_flag_that_does_nothing_in_its_company_is_said_to(tmp_path, capsys, extra, line):
    """Nothing the user gave is silently ignored: each of these had run, exit 0, its outputs those without it."""
    assert main([*QUICK, *extra, "--out", str(tmp_path / "o")]) == 0
    assert f"agrifly: warning: {line}" in capsys.readouterr().err.splitlines()


def test_no_warning_for_the_defaults_nor_where_the_flags_act(tmp_path, capsys):
    assert main([*QUICK, "--out", str(tmp_path / "a")]) == 0
    assert main([*QUICK, "--wind", "3,90", "--droplet-vmd", "coarse", "--max-wind", "5", "--finish", "rtl",
                 "--out", str(tmp_path / "b")]) == 0
    assert "does nothing" not in capsys.readouterr().err


@pytest.mark.parametrize("argv, line", [
    ([*QUICK, "--formulation", "paper", "--helices", "always"],
     "helices apply to the terrain-following formulation; the paper's spline has none"),
    ([*QUICK, "--wind", "1,0", "--max-wind", "-1"], "the wind limit must be >= 0 m/s, got -1"),
    (["reproduce", "--only", "table3", "--executor", "local", "--scheduler", "tcp://127.0.0.1:1", "--quick"],
     "a scheduler is the dask executor's; the local one has none"),
    ([*QUICK, "--wind", "3,inf"], "wind direction must be finite, got inf"),
    ([q if q != "10" else "100000000" for q in QUICK], "pop (population size) must be at most 100,000, got 100,000,000"),
])
def test_a_flag_that_cannot_act_in_its_company_is_refused(tmp_path, capsys, argv, line):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"agrifly: error: {line}"]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, line", [
    ([*QUICK, "--out", ""], "the output directory is empty; give one"),
    # AP_Mission keeps a waypoint's acceptance radius in a uint16_t: 0.5 had been written and flown as 0 (WP_RADIUS)
    ([*QUICK, "--acceptance-radius", "0.5"], "the acceptance radius must lie in (0, 255] m, whole metres for ArduPilot, "
                                             "got 0.5"),
    (["reproduce", "--only", "terrain", "--quick", "--out", ""], "the output directory is empty; give one"),
    (["plan", "--dem", "{t}/flat.asc", "--dem-cell", "2", "--start", "100,100,30", "--end", "500,500,30"],
     "a cell size and origin are given for a .npy or .npz DEM that lacks them; '{t}/flat.asc' states its own"),
    (["plan", "--dem", "{t}/flat.asc", "--start", "100,100,30", "--end", "500,500,30", "--window", "0,0,900,900",
      "--margin", "50"], "a read margin applies without a window; a window fixes what is read"),
])
def test_flags_that_contradict_or_say_nothing_are_refused(tmp_path, capsys, argv, line):
    """An empty --out had written into the working directory; an .asc's --dem-cell and a window's --margin
    had been dropped for the file's header and the window."""
    (tmp_path / "flat.asc").write_text("ncols 101\nnrows 101\nxllcorner 0\nyllcorner 0\ncellsize 10\n"
                                       + "0 " * 101 * 101 + "\n")
    argv = [a.format(t=tmp_path) for a in argv]
    out = [] if "--out" in argv else ["--out", str(tmp_path / "o")]
    assert main([*argv, *out]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"agrifly: error: {line.format(t=tmp_path)}"]
    assert not (tmp_path / "o").exists()


def test_pump_flags_for_a_path_csv_flight_are_said_to_do_nothing(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    (tmp_path / "p.csv").write_text("x,y,z\n20,20,80\n150,150,80\n")
    assert main(["simulate", str(tmp_path / "p.csv"), "--map", "map1", "--pump-relay", "2", "--no-figure",
                 "--out", str(tmp_path / "o")]) in (0, 3)
    assert ("agrifly: warning: a path CSV is flown without a pump or its spray scored: the pump settings and the "
            "droplet spectrum do nothing here (they act on mission files)") in capsys.readouterr().err.splitlines()


def _mast(tmp_path, height):
    doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"height_m": height, "radius_m": 2},
                                                      "geometry": {"type": "Point", "coordinates": [102.7005, 25.0005]}}]}
    (tmp_path / "mast.geojson").write_text(json.dumps(doc))
    return [*QUICK, "--obstacles", str(tmp_path / "mast.geojson")]


@pytest.mark.parametrize("make, line", [
    (lambda t: [*QUICK, "--start", "0,0,1e300"], "the start (0, 0, 1e+300) m lies beyond any place on Earth (|x|, |y| "
                                                 "<= 2e+07 m, |z| <= 100000 m)"),
    (lambda t: [*QUICK, "--spray-band", "8,1e300"], "spray_agl_max_m must be at most 100000 m, got 1e+300"),
    (lambda t: _mast(t, 1e300), "'point 1': height_m must be a number in 0..100000 m, got 1e+300"),
])
def test_numbers_beyond_any_place_on_earth_are_refused(tmp_path, capsys, make, line):
    """A height of 1e300 m had been planned with (exit 3 or 0, numbers of 300 digits in the messages, NumPy's
    overflow warnings on stderr)."""
    assert main([*make(tmp_path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: error: ") and err[0].endswith(line), err
    assert not (tmp_path / "o").exists()


def test_a_dem_height_beyond_any_on_earth_is_a_nodata_cell(tmp_path, capsys):
    z = np.zeros((101, 101))
    z[50, 50] = 1e308
    (tmp_path / "h.asc").write_text("ncols 101\nnrows 101\nxllcorner 0\nyllcorner 0\ncellsize 10\n"
                                    + "\n".join(" ".join(f"{v:g}" for v in row) for row in z) + "\n")
    assert main(["plan", "--dem", str(tmp_path / "h.asc"), "--start", "100,100,30", "--end", "900,900,30", "--pop", "10",
                 "--iters", "3", "--no-figure", "--export", "none", "--allow-infeasible", "--out", str(tmp_path / "o")]) == 0
    assert f"agrifly: warning: DEM {str(tmp_path / 'h.asc')!r}: filled 1 nodata cell(s) from their neighbours" in \
        capsys.readouterr().err.splitlines()


def test_a_damaged_run_store_is_refused_in_one_line(tmp_path, capsys):
    """reproduce into a DIR whose runs/ is a file had ended in 'internal error: FileExistsError'."""
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "runs").write_text("x")
    assert main(["reproduce", "--quick", "--only", "table3", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"agrifly: error: cannot keep the runs in {str(tmp_path / 'r' / 'runs')!r}")


@pytest.mark.parametrize("command", ["evaluate", "export", "simulate"])
def test_a_path_wholly_off_the_map_is_refused_alike_by_every_command_that_reads_one(tmp_path, capsys, command):
    (tmp_path / "off.csv").write_text("x,y,z\n5000,5000,30\n5100,5000,30\n")  # map1 is 200 m square
    out = ["--out", str(tmp_path / "o")] if command != "evaluate" else []
    assert main([command, str(tmp_path / "off.csv"), "--map", "map1", *out]) == 2
    assert capsys.readouterr().err == (f"agrifly: error: the path in {str(tmp_path / 'off.csv')!r} lies entirely "
                                       "outside the map (x in [0, 200], y in [0, 200])\n")
    assert not (tmp_path / "o").exists()


def _npz_with_cell(tmp_path):
    np.savez(tmp_path / "c.npz", heights=np.zeros((50, 50)), cell=10.0, origin=np.array([0.0, 0.0]))
    return ["plan", "--dem", str(tmp_path / "c.npz"), "--dem-cell", "5", "--start", "10,10,30", "--end", "300,300,30",
            "--no-figure"]


def _nested_json(tmp_path):
    (tmp_path / "deep.geojson").write_text("[" * 100_000)
    return ["cover", "--map", "map1", "--field", str(tmp_path / "deep.geojson"), "--no-figure"]


@pytest.mark.parametrize("make, line", [
    (lambda t: QUICK + ["--airspeed", "1e5"], "airspeed_mps must be at most 150 m/s (no sprayer flies faster), got 100000"),
    (lambda t: QUICK + ["--max-bank", "0.001"], "the least turn radius 1.31e+06 m (airspeed 15 m/s, bank 0.001 deg) "
                                                 "exceeds 5000 m: raise the bank limit"),
    (lambda t: QUICK + ["--origin", "0,0,1e308"], "origin altitude must lie within 100000 m of sea level, got 1e+308"),
    (lambda t: QUICK + ["--acceptance-radius", "nan"], "acceptance radius must be finite, got nan"),
    (lambda t: QUICK + ["--weights", "1e308,1e308,1,1"], "weight w1 must lie in [0, 1e6], got 1e+308"),
    (lambda t: QUICK + ["--pump-pwm", "1000,1000"], "pump PWM on and off must differ, got 1000 for both"),
    (lambda t: QUICK + ["--seed", "3", "--seed", "4"], "--seed given twice"),
    (lambda t: QUICK + ["--export", "all,none"], "export format all stands alone, not in a list: 'all,none'"),
    (lambda t: ["pla", "--map", "map1"], "unknown command 'pla'; choose one of plan, cover, bench, evaluate, export, "
                                         "reproduce, simulate, view, algorithms, maps"),
    (lambda t: [], "give a command: plan, cover, bench, evaluate, export, reproduce, simulate, view, algorithms, maps "
                   "(agrifly --help says what each does)"),
    (lambda t: ["cover", "--map", "map1", "--field", "50,50;150,50;150,150;50,150", "--turn-radius-factor", "1e308"],
     "the turn radius factor must lie in [1, 10] (turns no tighter than R_min), got 1e+308"),
    (lambda t: ["cover", "--map", "map1", "--field", "50,50;150,50;nan,150"],
     "--field: every vertex must be finite, got '50,50;150,50;nan,150'"),
    (_nested_json, "--field '{t}/deep.geojson': JSON nested too deeply to be a field or obstacles"),
    (_npz_with_cell, "'{t}/c.npz' states its cell (10.0); --dem-cell (dem_cell) is for a file that does not"),
    (lambda t: ["bench", "--function", "F1,F1", "--runs", "1", "--iters", "1"], "function F1 given twice"),
    (lambda t: ["bench", "--function", "F1", "--runs", "1", "--iters", "1", "--pop", "99999999999999999999"],
     "pop (population size) must be at most 100,000, got 99,999,999,999,999,999,999"),
    (lambda t: ["reproduce", "--jobs", "99999999999999999999"],
     "runs must be at most 10,000 and jobs at most 256, got 30 and 99,999,999,999,999,999,999"),
    (lambda t: ["reproduce", "--only", ","], "only: name the experiments to run, from table3, table5, table7, "
                                             "table8, weights, constraints, terrain, evaluations, flyable"),
    (lambda t: _csv(t, "x,y,z\n20,100,-50\n180,100,-50\n", "simulate", "--map", "map1", "--no-figure"),
     "the path's start (20, 100, -50) is under the terrain (ground at 0.47 m there)"),
    (lambda t: _csv(t, "x,y,z\n10,10,50\n10,10,50\n", "export", "--map", "map1"), "a path needs at least two distinct samples"),
    (lambda t: _csv(t, "x,y,z,x\n10,10,50,1\n100,10,50,2\n", "evaluate", "--map", "map1"),
     "path file '{t}/p.csv': column x appears twice in the header"),
    (lambda t: _csv(t, "x,y,z\n10,10,50,5\n100,10,50\n", "evaluate", "--map", "map1"),
     "path file '{t}/p.csv', line 2: 4 values under a header of 3 columns"),
])
def test_absurd_numbers_repeats_and_ignored_input_are_refused_in_one_line(tmp_path, capsys, make, line):
    """Each had run out of memory, ended in an internal error, written 1e308 m altitudes, or been ignored without a
    word (a review of the command line, 2026-12-25)."""
    argv = make(tmp_path)
    capsys.readouterr()
    out = [] if not argv or argv[0] in ("evaluate", "bench", "pla") else ["--out", str(tmp_path / "o")]
    assert main([*argv, *out]) == 2
    assert capsys.readouterr().err.strip().splitlines() == ["agrifly: error: " + line.format(t=tmp_path)]
    assert not (tmp_path / "o").exists()


def test_one_mission_given_twice_or_in_two_formats_is_refused_not_flown_twice(tmp_path, capsys):
    """``simulate mission.plan mission.waypoints`` had flown one mission as two sorties, their cross-track errors
    merged (a mean of 194.9 m)."""
    plan = _plan_file(tmp_path)
    wp = tmp_path / "run2"
    assert main(["export", "--map", "map1", str(tmp_path / "run" / "path.csv"), "--export", "waypoints",
                 "--out", str(wp)]) in (0, 3)
    (tmp_path / "run" / "mission.waypoints").write_bytes((wp / "mission.waypoints").read_bytes())
    capsys.readouterr()
    for files, line in (([plan, plan], f"'{plan}' given twice"),
                        ([plan, tmp_path / "run" / "mission.waypoints"],
                         f"'{tmp_path / 'run' / 'mission.waypoints'}' and '{plan}' are one mission in two formats: give one")):
        assert main(["simulate", *map(str, files), "--map", "map1", "--no-figure", "--out", str(tmp_path / "o")]) == 2
        assert capsys.readouterr().err.strip().splitlines() == ["agrifly: error: " + line]
    assert not (tmp_path / "o").exists()


def test_the_cross_track_allowance_on_terrain_without_coarse_cells_is_said_to_do_nothing(tmp_path, capsys):
    assert main([*QUICK, "--cross-track-allowance", "30", "--export", "none", "--out", str(tmp_path / "o")]) == 0
    assert ("agrifly: warning: --cross-track-allowance keeps a coarse DEM's cell maxima round the track: this terrain "
            "has none") in capsys.readouterr().err


def test_a_field_far_from_the_terrain_of_a_simulated_flight_is_refused_by_what_it_is(tmp_path, capsys):
    """It had failed as "bounds must have xmax > xmin ... got (16729501.07, ...)" (a review of 2026-12-25)."""
    plan = _plan_file(tmp_path)
    ring = [[10.0, 40.0], [10.01, 40.0], [10.01, 40.01], [10.0, 40.01], [10.0, 40.0]]
    (tmp_path / "far.geojson").write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    capsys.readouterr()
    assert main(["simulate", str(plan), "--map", "map1", "--field", str(tmp_path / "far.geojson"), "--no-figure",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: error: the field lies entirely outside the terrain read")
    assert not (tmp_path / "o").exists()
