"""Nothing half-written: outputs appear whole or not at all."""

import os

import pytest

import agrifly.io.atomic as atomic
from agrifly import AgriflyInputError, plan
from agrifly.io.atomic import atomic_write_bytes
from agrifly.io.pathcsv import path_csv
from agrifly.io.rundir import write_plan_outputs


@pytest.fixture(scope="module")
def result():
    return plan("map1", pop=6, iters=2, seed=0)


def test_atomic_write_leaves_old_content_when_interrupted(tmp_path, monkeypatch):
    target = tmp_path / "f.txt"
    target.write_text("old")

    def interrupted(fd, *a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fsync", interrupted)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(target, b"new content")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["f.txt"]  # no temporary file left


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_get_the_mode_of_the_users_umask(tmp_path, umask, mode, result):
    old = os.umask(umask)
    try:
        written = write_plan_outputs(result, tmp_path / "out", figure=False, exports=("geojson",))
    finally:
        os.umask(old)
    assert written and {name: p.stat().st_mode & 0o777 for name, p in written.items()} == dict.fromkeys(written, mode)
    assert os.umask(old) == old  # the umask itself is left as it was


def fail_on_write(monkeypatch, n: int, error: OSError) -> None:
    """Make the n-th atomic write of a run's files fail with ``error``."""
    calls = []
    real = atomic.atomic_write_bytes

    def failing(path, data):
        calls.append(path)
        if len(calls) == n:
            raise error
        real(path, data)

    monkeypatch.setattr(atomic, "atomic_write_bytes", failing)


def test_failed_plan_output_leaves_no_new_directory(tmp_path, monkeypatch, result):
    fail_on_write(monkeypatch, 2, OSError(28, "No space left on device"))
    out = tmp_path / "new"
    with pytest.raises(AgriflyInputError, match="No space left on device"):
        write_plan_outputs(result, out, figure=False)
    assert not out.exists()


def test_existing_directory_keeps_whole_files(tmp_path, monkeypatch, result):
    out = tmp_path / "old"
    write_plan_outputs(result, out, figure=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    fail_on_write(monkeypatch, 2, OSError(5, "Input/output error"))
    other = plan("map1", pop=6, iters=2, seed=1)
    with pytest.raises(AgriflyInputError, match="Input/output error"):
        write_plan_outputs(other, out, figure=False)
    assert sorted(p.name for p in out.iterdir()) == ["path.csv", "summary.json"]  # no temporary files
    # path.csv is the complete new file, summary.json the complete old one: never a truncated file
    assert (out / "path.csv").read_text() == path_csv(other.path, other.agl, other.geo)
    assert (out / "summary.json").read_bytes() == before["summary.json"]


def test_display_decimation_keeps_thin_features_and_is_exact_when_small():
    import numpy as np

    from agrifly.io.figures import decimate_max

    a = np.zeros((1601, 10))
    a[1600, 3] = 5.0  # one cell in the last, padded block
    b, k = decimate_max(a)
    assert k == 3 and b.shape == (534, 4) and b[-1, 1] == 5.0 and b.sum() == 5.0
    small = np.arange(12.0).reshape(3, 4)
    same, one = decimate_max(small)
    assert one == 1 and same is small


def test_mission_html_of_a_large_mission_stays_light(tmp_path):
    import json
    import re

    import numpy as np

    from agrifly import GridTerrain, plan
    from agrifly.io.rundir import write_plan_outputs
    from agrifly.io.viewer import SURFACE_CELLS

    # 1.2 km x 1.2 km at 2 m cells (361,201 nodes): 144 ha, a field-sized DEM window
    y, x = np.mgrid[0:601, 0:601] * 2.0
    dem = GridTerrain(300 + 30 * np.sin(x / 150) * np.cos(y / 110), cell=2.0, name="big")
    r = plan(dem, (50, 50, 340), (1150, 1150, 340), pop=12, iters=3, restarts=0, polish_evaluations=0)
    write_plan_outputs(r, tmp_path / "run", exports=[])
    text = (tmp_path / "run" / "mission.html").read_text()
    assert len(text.encode()) < 15e6
    data = json.loads(re.search(r'Plotly.newPlot\(\s*"mission",\s*(\[.*?\]),\s*\{"', text, flags=re.S).group(1))
    z = next(t for t in data if t["name"] == "terrain")["z"]
    shape = [int(v) for v in z["shape"].split(",")] if isinstance(z, dict) else [len(z), len(z[0])]
    assert max(shape) <= SURFACE_CELLS


def test_figures_drawn_by_the_worker_process_equal_those_drawn_here(tmp_path):
    from agrifly import plan
    from agrifly.io.figures import FigureWorker
    from agrifly.io.rundir import write_plan_outputs

    r = plan("map2", pop=10, iters=3, restarts=0, polish_evaluations=0)
    here = write_plan_outputs(r, tmp_path / "here", exports=[])
    worker = FigureWorker()
    there = write_plan_outputs(r, tmp_path / "there", exports=[], figure_worker=worker)
    for name in ("plan.png", "coverage.png", "mission.html"):
        assert here[name].read_bytes() == there[name].read_bytes(), name
    broken = FigureWorker()
    broken.close()  # a worker that is gone: the figures are drawn in this process
    again = write_plan_outputs(r, tmp_path / "again", exports=[], figure_worker=broken)
    assert again["plan.png"].read_bytes() == here["plan.png"].read_bytes()


def test_figures_drawn_by_forked_children_equal_those_drawn_one_after_another(monkeypatch):
    import os

    from agrifly import plan
    from agrifly.io import figures

    r = plan("map2", pop=10, iters=3, restarts=0, polish_evaluations=0)
    alone = figures.render_plan_pngs(r)
    assert list(alone) == ["plan.png", "coverage.png"] and all(v.startswith(b"\x89PNG") for v in alone.values())
    assert figures.render_plan_pngs(r, fork=True) == alone
    parent = os.getpid()
    drawn_here = []

    def fails_in_a_child(result):
        if os.getpid() != parent:
            raise RuntimeError("a child that cannot draw")
        drawn_here.append(True)
        return b"drawn by the parent"

    # a child that fails exits non-zero, and the parent draws its figure itself
    out = figures._render(r, {"plan.png": figures.plan_figure_png, "x.png": fails_in_a_child}, fork=True)
    assert out["x.png"] == b"drawn by the parent" and drawn_here == [True]
    # a child that hangs is killed after CHILD_TIMEOUT_S and its figure drawn by the parent
    import time

    def hangs_in_a_child(result):
        if os.getpid() != parent:
            time.sleep(60)
        return b"drawn by the parent"

    monkeypatch.setattr(figures, "CHILD_TIMEOUT_S", 0.5)
    began = time.monotonic()
    out = figures._render(r, {"plan.png": figures.plan_figure_png, "x.png": hangs_in_a_child}, fork=True)
    assert out["x.png"] == b"drawn by the parent" and time.monotonic() - began < 20
    monkeypatch.delattr(os, "fork")  # no fork on this platform: drawn one after another
    assert figures.render_plan_pngs(r, fork=True) == alone


def test_a_run_removes_the_mission_files_of_an_earlier_run_it_does_not_rewrite(tmp_path):
    from agrifly.io.atomic import write_files

    (tmp_path / "mission-2.plan").write_text("old sortie")
    (tmp_path / "mission.waypoints").write_text("old")
    (tmp_path / "notes.txt").write_text("mine")
    write_files(tmp_path, {"mission.plan": b"new", "mission.waypoints": b"new"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mission.plan", "mission.waypoints", "notes.txt"]
    assert (tmp_path / "mission.waypoints").read_text() == "new"


def test_a_tight_figure_is_saved_with_one_draw_and_the_same_bytes():
    import io

    import numpy as np

    from agrifly.io.figures import figure_png, pyplot

    plt = pyplot()

    def tight_figure():
        fig, ax = plt.subplots(figsize=(3, 2))
        fig.colorbar(ax.imshow(np.arange(12.0).reshape(3, 4)), ax=ax, label="m")
        ax.set_title("tight")
        fig.tight_layout()  # leaves a placeholder layout engine, for which savefig draws once more
        return fig

    fig = tight_figure()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    fig = tight_figure()
    draws = []
    fig.canvas.mpl_connect("draw_event", lambda event: draws.append(event))
    assert figure_png(fig) == buf.getvalue() and len(draws) == 1


def test_view_shows_the_waypoints_the_mission_files_fly(tmp_path):
    """mission.html regenerated by view marks the samples the files' waypoints stand on, as the plan's own
    mission.html does (view had drawn every 1 m thinned sample, ignoring the pump's breaks and the
    --waypoint-tolerance: 11 waypoints where the files have 12); a 2-sortie cover's too."""
    from agrifly.flight.aircraft import FixedWing
    from agrifly.flightplan import flight_plan_of
    from agrifly.flightplan.replan import cover_mission, plan_mission
    from agrifly.flightplan.waypoints import thin
    from agrifly.io.rundir import _mission_read, _waypoints_read, _waypoints_shown, read_run, write_cover_outputs
    from agrifly.mission import cover_spec
    from agrifly.spec import FlightPlanSettings, MissionSpec
    from agrifly.terrain.site import Site

    plan = plan_mission(MissionSpec(Site.of("map1"), flight_plan=FlightPlanSettings(waypoint_tolerance_m=0.5)))
    small = FixedWing(airspeed_mps=10.0, max_bank_deg=40.0, swath_m=10.0, spray_agl_min_m=5.0, spray_agl_max_m=15.0,
                      min_clearance_m=3.0)
    spec = cover_spec("map1", "115,55;160,55;160,85;115,85", aircraft=small, spray_agl_m=8.0, tank_l=1.5)
    cover = cover_mission(spec)
    assert int(cover.sortie.max()) == 1  # two sorties
    for result, write in ((plan, write_plan_outputs), (cover, write_cover_outputs)):
        fp = flight_plan_of(result)
        run = tmp_path / write.__name__
        write(result, run, figure=False, exports=["plan", "waypoints"], flight_plan=fp)
        _, path, columns, terrain, geo = read_run(run)
        shown = _waypoints_read(_mission_read(run, terrain, geo), path, columns["sortie"])
        assert shown.tolist() == _waypoints_shown(fp, result.path).tolist()
        assert shown.tolist() != thin(result.path, 1.0).tolist()


def test_a_run_removes_every_output_of_an_earlier_run_it_does_not_write_again(tmp_path):
    """A map1 plan, then a map2 plan with --export none and no figures into the same directory: the map1
    mission files (and its figures, GeoJSON, KML, flight) had stayed beside the map2 path, there to be flown."""
    from agrifly.cli import main

    assert main(["plan", "--map", "map1", "--pop", "10", "--iters", "3", "--allow-infeasible", "--out", str(tmp_path)]) == 0
    (tmp_path / "flown.csv").write_text("old flight")
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["plan", "--map", "map2", "--pop", "10", "--iters", "3", "--allow-infeasible", "--export", "none",
                 "--no-figure", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "path.csv", "summary.json"]


def test_view_redraws_a_run_over_a_bare_npy_dem(tmp_path):
    """A .npy DEM states no cell size or origin: view had refused every such run ("give them", with no flag
    to give them by).  The run's summary keeps what it was given (dem_grid), and view reads the DEM with it."""
    import json

    import numpy as np

    from agrifly.cli import main

    y, x = np.mgrid[0:301, 0:301]
    np.save(tmp_path / "hill.npy", 20.0 * np.exp(-((x - 150.0) ** 2 + (y - 150.0) ** 2) / 2000.0))
    run = tmp_path / "run"
    assert main(["plan", "--dem", str(tmp_path / "hill.npy"), "--dem-cell", "10", "--dem-origin", "5,7", "--start",
                 "200,200,40", "--end", "2500,2500,40", "--export", "none", "--no-figure", "--pop", "10", "--iters",
                 "3", "--allow-infeasible", "--out", str(run)]) == 0
    assert json.loads((run / "summary.json").read_text())["dem_grid"] == [10.0, 10.0, 5.0, 7.0]
    assert main(["view", str(run), "--no-open"]) == 0 and (run / "mission.html").is_file()


def test_the_viewer_counts_px4s_repeated_last_waypoint_once():
    """PX4's last waypoint is written again after the pump-off item (its glide check needs a position before
    NAV_LAND): the viewer had marked it twice, one more than the mission's 'waypoints' check."""
    import numpy as np

    from agrifly.flightplan import items as it
    from agrifly.io.rundir import _waypoints_read

    path = np.column_stack([np.linspace(0.0, 100.0, 11), np.zeros(11), np.full(11, 20.0)])
    wp = [it.Item(it.NAV_WAYPOINT, (0.0, 2.0, 0.0, 0.0), tuple(path[i]), "waypoint") for i in (0, 5, 10, 10)]
    assert _waypoints_read([(None, wp, None, None)], path).tolist() == [0, 5, 10]
