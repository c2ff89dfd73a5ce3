"""The golden set: a dozen commands whose outputs must not change unless a change means them to.

Each case is a command line run through the real entry point (``python -m agrifly``) in a
fresh directory.  What is compared (:func:`normalised`): ``path.csv``, ``summary.json`` (without
the keys that hold wall-clock times, and with the DEM's file name instead of its absolute
path), the mission files, ``simulation.json``/``flown.csv``, ``reproduce --quick``'s tables and
the printed report (times and the run directory masked).  Figures are not compared: their
bytes follow matplotlib's and plotly's versions, not agrifly's behaviour.

``python tests/golden/record.py`` rewrites ``expected.json`` (the SHA-256 of every normalised
output); a change that alters an output on purpose re-records it and says so in its commit.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
EXPECTED = HERE / "expected.json"
#: Outputs compared, by file name (others, such as figures, are not).
COMPARED = ("path.csv", "summary.json", "mission.plan", "mission.waypoints", "mission.param", "path.geojson",
            "path.kml", "simulation.json", "flown.csv")
#: numpy's AVX-512 loops, off for the golden runs (numpy 2.4's names, and the older ones; unknown names are
#: ignored).  On a CPU that has AVX-512 numpy dispatches some float64 functions to loops whose last bits
#: differ from the AVX2 ones, and a DEM plan's search turns a last bit into another path: the golden set,
#: recorded on AVX2 machines, then differed in 44 outputs on an AVX-512 one (2026-12-24).  With these off,
#: every x86-64 machine with AVX2 computes the same bits.
NUMPY_WITHOUT = "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL"
#: Keys of summary.json / simulation.json that hold wall-clock times.
TIMING_KEYS = {"timings_s", "wall_time_s", "seconds", "time_s"}

FIELD_MAP1 = "115,55;160,55;160,85;115,85"
SMALL_AIRCRAFT = ["--airspeed", "10", "--max-bank", "40", "--swath", "10", "--spray-band", "5,15",
                  "--min-clearance", "3", "--spray-agl", "8"]
#: The geographic test DEM: a synthetic valley side, 2 m cells, on the tangent plane at this point.
GEO_LAT, GEO_LON = 36.40, -84.10


def _hillside_heights(n: int = 401, size_m: float = 800.0) -> np.ndarray:
    xs = np.linspace(0.0, size_m, n)
    X, Y = np.meshgrid(xs, xs)
    return 60.0 * (1.0 + np.tanh((Y - 400.0) / 120.0)) / 2.0 + 3.0 * (1.0 - np.cos(2 * np.pi * X / size_m)) / 2.0


def make_inputs(root: Path) -> dict[str, str]:
    """The input files the cases read, written into ``root``; their paths by name."""
    root.mkdir(parents=True, exist_ok=True)
    z = _hillside_heights()
    dlat = 2.0 / 110_960.0  # about 2 m at this latitude
    dlon = 2.0 / (111_320.0 * math.cos(math.radians(GEO_LAT)))
    geo_dem = root / "valley.npz"
    np.savez(geo_dem, heights=z + 300.0, cell=np.array([dlon, dlat]), origin=np.array([GEO_LON, GEO_LAT]),
             crs="geographic")
    local_dem = root / "valley-local.npz"
    np.savez(local_dem, heights=z, cell=2.0, origin=np.array([0.0, 0.0]))

    def ll(dx, dy):  # metres from the DEM's south-west node to [lon, lat]
        return [GEO_LON + dx / (111_320.0 * math.cos(math.radians(GEO_LAT))), GEO_LAT + dy / 110_960.0]

    obstacles = root / "obstacles.geojson"
    obstacles.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "barn"},
         "geometry": {"type": "Polygon", "coordinates": [[ll(380, 480), ll(440, 480), ll(440, 540), ll(380, 540),
                                                          ll(380, 480)]]}},
        {"type": "Feature", "properties": {"name": "power line", "height_m": 12},
         "geometry": {"type": "LineString", "coordinates": [ll(150, 100), ll(650, 700)]}},
        {"type": "Feature", "properties": {"name": "mast", "height_m": 25, "radius_m": 3},
         "geometry": {"type": "Point", "coordinates": ll(600, 200)}},
    ]}))
    field = root / "field.geojson"
    field.write_text(json.dumps({"type": "Feature", "properties": {"name": "slope"}, "geometry": {
        "type": "Polygon", "coordinates": [[ll(250, 420), ll(560, 420), ll(560, 600), ll(250, 600), ll(250, 420)]]}}))
    return {"geo_dem": str(geo_dem), "local_dem": str(local_dem), "obstacles": str(obstacles), "field": str(field)}


def _geo(dx, dy, agl):
    return (f"{GEO_LAT + dy / 110_960.0:.8f},{GEO_LON + dx / (111_320.0 * math.cos(math.radians(GEO_LAT))):.8f},"
            f"{agl:g}")


def cases(inputs: dict[str, str]) -> list[tuple[str, list[str]]]:
    """``(name, arguments)`` of each case; ``{out}`` and ``{runs}`` are filled in by :func:`run_case`."""
    dem, local, obst, field = inputs["geo_dem"], inputs["local_dem"], inputs["obstacles"], inputs["field"]
    return [
        ("plan-map1", ["plan", "--map", "map1", "--out", "{out}", "--no-figure"]),
        ("plan-map2", ["plan", "--map", "map2", "--seed", "1", "--out", "{out}", "--no-figure"]),
        ("plan-map3-mdbo", ["plan", "--map", "map3", "--algorithm", "mdbo", "--out", "{out}", "--no-figure",
                            "--allow-infeasible"]),
        ("plan-map1-paper", ["plan", "--map", "map1", "--formulation", "paper", "--pop", "30", "--iters", "20",
                             "--out", "{out}", "--no-figure", "--allow-infeasible"]),
        ("plan-dem-obstacles-wind", ["plan", "--dem", dem, "--start-geo", _geo(100, 150, 30),
                                     "--end-geo", _geo(700, 650, 30), "--obstacles", obst, "--wind", "3,250",
                                     "--out", "{out}", "--no-figure", "--allow-infeasible"]),
        ("plan-dem-aerosonde", ["plan", "--dem", dem, "--start-geo", _geo(80, 80, 60), "--end-geo",
                                _geo(720, 720, 60), "--aircraft", "aerosonde", "--out", "{out}", "--no-figure",
                                "--allow-infeasible"]),
        ("cover-map1-wind", ["cover", "--map", "map1", "--field", FIELD_MAP1, *SMALL_AIRCRAFT, "--wind", "2,270",
                             "--out", "{out}", "--no-figure"]),
        ("cover-dem-tank-obstacles", ["cover", "--dem", dem, "--field", field, "--home-geo", _geo(120, 250, 20),
                                      "--tank", "4", "--obstacles", obst, "--out", "{out}", "--no-figure",
                                      "--allow-infeasible"]),
        ("cover-local-dem", ["cover", "--dem", local, "--field", "250,420;560,420;560,600;250,600",
                             "--home", "120,250,25", "--export", "none", "--out", "{out}", "--no-figure",
                             "--allow-infeasible"]),
        ("evaluate-map1", ["evaluate", "{runs}/plan-map1/path.csv", "--map", "map1", "--json"]),
        ("evaluate-dem-wind", ["evaluate", "{runs}/plan-dem-obstacles-wind/path.csv", "--dem", dem, "--wind",
                               "3,250", "--polygon", "0,0;400,0;400,400;0,400"]),
        ("export-dem", ["export", "{runs}/plan-dem-obstacles-wind/path.csv", "--dem", dem, "--out", "{out}",
                        "--waypoint-tolerance", "2"]),
        ("simulate-plan", ["simulate", "{runs}/plan-dem-aerosonde/path.csv", "--dem", dem, "--aircraft",
                           "aerosonde", "--out", "{out}", "--no-figure"]),
        ("simulate-mission", ["simulate", "{runs}/plan-dem-aerosonde/mission.waypoints", "--dem", dem, "--out", "{out}",
                              "--no-figure"]),
        ("reproduce-quick", ["reproduce", "--quick", "--out", "{out}", "--jobs", "2"]),
    ]


def _strip(value, dem_dirs: tuple[str, ...]):
    if isinstance(value, dict):
        return {k: _strip(v, dem_dirs) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_strip(v, dem_dirs) for v in value]
    if isinstance(value, str) and value.startswith(dem_dirs):
        return os.path.basename(value)
    return value


def normalised(name: str, data: bytes, runs: Path, inputs_dir: Path) -> bytes:
    """The bytes of an output as compared (module docstring)."""
    if name.endswith(".json") and name != "path.geojson":
        doc = json.loads(data)
        data = (json.dumps(_strip(doc, (str(inputs_dir),)), indent=1, sort_keys=True) + "\n").encode()
    text = data.decode().replace(str(runs), "<runs>").replace(str(inputs_dir), "<inputs>")
    if name == "stdout":
        text = re.sub(r" *\b\d+(\.\d+)? s\b", " <t> s", text)  # wall-clock times, and the padding of their width
        text = re.sub(r"\d+ runs? computed|\(\d+ computed\)", "<n> computed", text)
    return text.encode()


def run_case(name: str, args: list[str], runs: Path, inputs_dir: Path) -> dict[str, str]:
    """Run one case; SHA-256 of each compared output (and of stdout and the exit status)."""
    out = runs / name
    argv = [a.replace("{out}", str(out)).replace("{runs}", str(runs)) for a in args]
    proc = subprocess.run([sys.executable, "-m", "agrifly", *argv], capture_output=True, timeout=600,
                          env={**os.environ, "MPLBACKEND": "Agg", "AGRIFLY_PROGRESS": "0",
                               "NPY_DISABLE_CPU_FEATURES": NUMPY_WITHOUT})
    got = {"exit": str(proc.returncode),
           "stdout": hashlib.sha256(normalised("stdout", proc.stdout, runs, inputs_dir)).hexdigest()}
    files = {}
    if out.is_dir():
        for p in sorted(out.iterdir()):
            if p.name in COMPARED:
                files[p.name] = p.read_bytes()
        for p in sorted(out.glob("*.csv")):  # reproduce's tables
            files.setdefault(p.name, p.read_bytes())
    for fname, data in files.items():
        got[fname] = hashlib.sha256(normalised(fname, data, runs, inputs_dir)).hexdigest()
    (runs / f"{name}.stdout").write_bytes(proc.stdout + b"\n--- stderr\n" + proc.stderr)
    return got


def run_all(work: Path) -> dict[str, dict[str, str]]:
    """Every case in order (later ones read earlier ones' files), under ``work``."""
    inputs = make_inputs(work / "inputs")
    runs = work / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    return {name: run_case(name, args, runs, work / "inputs") for name, args in cases(inputs)}
