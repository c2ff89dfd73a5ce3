"""Closed-loop flight in JSBSim (agrifly.simulation): what a user relies on before trusting a plan."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from agrifly.cli import main  # noqa: E402
from agrifly.flight.presets import get_aircraft  # noqa: E402
from support import line


def test_cli_simulate_writes_files_and_exits_by_verdict(tmp_path, capsys):
    src = tmp_path / "line.csv"
    p = line(length=250.0, bearing_deg=45.0, z=120.0) + np.array([10.0, 10.0, 0.0])
    src.write_text("x,y,z\n" + "\n".join(f"{a:.3f},{b:.3f},{c:.3f}" for a, b, c in p) + "\n")
    out = tmp_path / "sim"
    code = main(["simulate", str(src), "--map", "map1", "--out", str(out), "--json"])
    assert code == 0
    s = json.loads(capsys.readouterr().out)
    assert s["flown_ok"] and s["aircraft"] == "aerosonde" and s["reason"] == ""
    assert {"flown.csv", "simulation.json", "flight.png"} <= {f.name for f in out.iterdir()}
    header = (out / "flown.csv").read_text().splitlines()[0].split(",")
    for col in ("time_s", "x", "y", "z", "agl", "airspeed_mps", "bank_deg", "pitch_deg", "throttle"):
        assert col in header
    assert json.loads((out / "simulation.json").read_text())["cross_track_m"]["p95"] < 2.0

    zig = tmp_path / "zig.csv"
    xy = [(20 + 15.0 * i, 20 + 15.0 * (i % 2)) for i in range(12)]
    zig.write_text("x,y,z\n" + "\n".join(f"{a},{b},120" for a, b in xy) + "\n")
    assert main(["simulate", str(zig), "--map", "map1", "--out", str(tmp_path / "zig")]) == 3
    assert "not flown within tolerance" in capsys.readouterr().err


def test_a_flight_over_the_ceiling_is_not_within_tolerance(tmp_path, capsys):
    # the line above 30 m higher, over map1's low ground (0-80 m): up to 150 m above it, over the aerosonde's
    # 120 m ceiling plus its 10 m tracking allowance, which a flight may use above the ceiling as below the margin
    src = tmp_path / "high.csv"
    p = line(length=250.0, bearing_deg=45.0, z=150.0) + np.array([10.0, 10.0, 0.0])
    src.write_text("x,y,z\n" + "\n".join(f"{a:.3f},{b:.3f},{c:.3f}" for a, b, c in p) + "\n")
    assert main(["simulate", str(src), "--map", "map1", "--out", str(tmp_path / "high"), "--json"]) == 3
    s = json.loads(capsys.readouterr().out)
    assert not s["flown_ok"] and s["max_agl_m"] > 130.0
    assert re.search(r"rose to 1\d\d\.\d m above the ground, over the 130 m the plan's ceiling and tracking allowance "
                     r"leave", s["reason"]), s["reason"]
    # a plan made with a higher ceiling is judged against it when simulate is told
    assert main(["simulate", str(src), "--map", "map1", "--max-agl", "150", "--out", str(tmp_path / "h2"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["flown_ok"]
    assert main(["simulate", str(src), "--map", "map1", "--max-agl", "-5", "--out", str(tmp_path / "h3")]) == 2
    assert capsys.readouterr().err.startswith("agrifly: error:")


@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "PATH", "--aircraft", "cessna"], "unknown aircraft"),
    (["simulate", "PATH", "--wind", "5"], "--wind"),
    (["simulate", "PATH", "--l1-period", "0"], "L1 period"),
    (["simulate", "PATH", "--xtrack-limit", "-1"], "cross-track limit"),
    (["plan", "--simulate"], "--simulate needs --aircraft"),
    (["plan", "--aircraft", "b52"], "unknown aircraft"),
])
def test_cli_mistakes_exit_2(tmp_path, capsys, argv, fragment):
    src = tmp_path / "p.csv"
    src.write_text("x,y,z\n20,20,80\n150,150,80\n")
    argv = [str(src) if a == "PATH" else a for a in argv] + ["--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def mission_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("mission")
    assert main(["plan", "--map", "map1", "--aircraft", "aerosonde", "--start", "0,0,30", "--end", "200,200,50",
                 "--pop", "10", "--iters", "3", "--no-figure", "--export", "waypoints", "--allow-infeasible",
                 "--out", str(out)]) == 0
    return out / "mission.waypoints"


@pytest.mark.parametrize("extra, params, line", [
    (["--l1-period", "-1"], None, "the L1 period must be a number > 0 s, got -1"),
    (["--l1-period", "nan"], None, "the L1 period must be a number > 0 s, got nan"),
    (["--l1-damping", "inf"], None, "the L1 damping must lie in [0.1, 2], got inf"),
    (["--xtrack-limit", "nan"], None, "the cross-track limit must be a number > 0 m, got nan"),
    (["--xtrack-limit", "-1"], None, "the cross-track limit must be a number > 0 m, got -1"),
    ([], "NAVL1_PERIOD,nan", "parameter NAVL1_PERIOD is nan, not a number"),
    ([], "NAVL1_PERIOD,-5", "the L1 period (NAVL1_PERIOD) must be a number > 0 s, got -5"),
    ([], "NAVL1_DAMPING,0", "the L1 damping (NAVL1_DAMPING) must lie in [0.1, 2], got 0"),
])
def test_a_mission_flown_with_guidance_it_cannot_have_is_refused_before_flying(tmp_path, capsys, mission_file, extra,
                                                                              params, line):
    """A mission file's flight had taken a NaN cross-track limit (and been judged within it), a negative or
    infinite L1 period or damping (and flown 400 s with it); a .param file's NaN had crashed it after
    writing flown.csv.  Refused in one line, exit 2, nothing written, as a path CSV's are."""
    if params is not None:
        (tmp_path / "m.param").write_text(params + "\n")
        extra = [*extra, "--params", str(tmp_path / "m.param")]
    capsys.readouterr()
    assert main(["simulate", str(mission_file), "--map", "map1", "--aircraft", "aerosonde", *extra, "--no-figure",
                 "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"agrifly: error: {line}"]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("pwm", ["nan,1100", "inf,1100", "1900.5,1100", "1900,700"])
def test_a_pump_pwm_that_is_not_whole_microseconds_in_range_is_refused(tmp_path, capsys, pwm):
    assert main(["plan", "--map", "map1", "--pump-pwm", pwm, "--pop", "10", "--iters", "3", "--no-figure",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("agrifly: error: pump PWM must be whole microseconds in 800..2200, got on ")
    assert not (tmp_path / "o").exists()


def test_plan_with_a_preset_uses_its_limits_and_flies(tmp_path, capsys):
    code = main(["plan", "--aircraft", "aerosonde", "--map", "map1", "--start", "0,0,16", "--out", str(tmp_path / "p"),
                 "--json",
                 "--no-figure", "--export", "none", "--iters", "5", "--restarts", "0", "--polish", "0",
                 "--allow-infeasible"])
    s = json.loads(capsys.readouterr().out)
    a = get_aircraft("aerosonde").aircraft
    assert s["aircraft"]["airspeed_mps"] == a.airspeed_mps and s["aircraft"]["max_climb_deg"] == a.max_climb_deg
    margin = s["safety"]["margin"]
    assert margin["tracking_m"] == a.tracking_m == 10.0 and margin["floor_m"] == 5.0
    assert code in (0, 3)


STEEP = ["plan", "--aircraft", "aerosonde", "--map", "map3", "--start", "0,0,16", "--end", "200,200,120", "--iters", "3",
         "--pop", "6", "--restarts", "0", "--helices", "never", "--polish", "0", "--simulate", "--no-figure"]


@pytest.mark.parametrize("extra", [[], ["--json"], ["--launch", "air", "--finish", "rtl"], ["--allow-infeasible"]])
def test_simulate_an_unflyable_plan_that_crashes_reports_it_and_exits_3(tmp_path, capsys, extra):
    # the aerosonde climbs 6 deg: a 105 m rise over 280 m cannot be flown, and JSBSim flies it into the hill
    out = tmp_path / "s"
    code = main([*STEEP, "--out", str(out), *extra])
    cap = capsys.readouterr()
    assert code == 3, cap.err
    errors = [e for e in cap.err.splitlines() if e.startswith("agrifly:") and "warning" not in e]
    assert len(errors) == 1 and "internal error" not in cap.err
    sim = json.loads((out / "simulation.json").read_text())
    assert sim["flown_ok"] is False and "flew into the ground" in sim["reason"]
    if "--json" in extra:
        assert json.loads(cap.out)["simulation"]["flown_ok"] is False
    else:
        assert "NOT FLOWN WITHIN TOLERANCE: flew into the ground" in cap.out
    # unflyable and not flown: the plan's verdict speaks first; with --allow-infeasible the flight's
    assert ("not flown within tolerance in JSBSim" in errors[0]) == ("--allow-infeasible" in extra)


def test_a_run_directory_is_flown_as_its_mission_files(tmp_path, capsys, mission_file):
    """``agrifly simulate RUN_DIR`` flies the run's mission files with its mission.param, as naming them does
    (the README's cover example names the directory: a tank mission's files are mission-1, mission-2, ...)."""
    flights = []
    for name, target in (("dir", mission_file.parent), ("file", mission_file)):
        assert main(["simulate", str(target), "--map", "map1", "--json", "--no-figure", "--out", str(tmp_path / name)]) in (0, 3)
        flights.append(json.loads(capsys.readouterr().out))
    for f in flights:
        f.pop("wall_time_s")
    assert flights[0]["files"] == [str(mission_file)] and flights[0] == flights[1]
    (tmp_path / "empty").mkdir()
    assert main(["simulate", str(tmp_path / "empty"), "--map", "map1", "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == (f"agrifly: error: {str(tmp_path / 'empty')!r} is a directory with no mission "
                                       "files (mission*.waypoints or mission*.plan) in it\n")
    assert not (tmp_path / "o").exists()


def test_a_runs_sorties_are_flown_in_their_order_not_a_globs(tmp_path):
    from agrifly.simulation.files import with_runs

    for n in (1, 2, 10):
        (tmp_path / f"mission-{n}.waypoints").write_text("")
        (tmp_path / f"mission-{n}.plan").write_text("")
    assert with_runs([tmp_path]) == [str(tmp_path / f"mission-{n}.waypoints") for n in (1, 2, 10)]
    assert with_runs(["a.plan", "b.plan"]) == ["a.plan", "b.plan"]  # files as given
