"""Figures: a plan's vertical profile beside a top view with contours (the 3D view is
``mission.html``'s, :mod:`agrifly.io.viewer`), the coverage map, a cover mission's dose map, a
simulated flight against its plan; and :class:`FigureWorker`, which draws a plan's figures in
a second process while the plan is searched.  matplotlib is imported only when a figure is
drawn."""

from __future__ import annotations

import contextlib
import io
import os
import select
import signal
import sys
import time

import numpy as np

from ..flight.geometry import along_track
from ..terrain.base import Bounds


def pyplot():
    import matplotlib  # lazy: matplotlib, loaded when a figure is drawn

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def terrain_grid(terrain, n: int = 121, bounds=None):
    """``(X, Y, Z)`` arrays of shape (n, n) covering ``bounds`` (default the terrain's), for drawing."""
    b = terrain.bounds if bounds is None else bounds
    xs = np.linspace(b.xmin, b.xmax, n)
    ys = np.linspace(b.ymin, b.ymax, n)
    X, Y = np.meshgrid(xs, ys)
    return X, Y, terrain.height(X, Y)


def plan_figure(result):
    """Matplotlib figure of a :class:`~agrifly.planning.result.PlanResult`."""
    plt = pyplot()
    X, Y, Z = terrain_grid(result.terrain)
    path = result.path
    f = result.feasibility
    fig = plt.figure(figsize=(13, 5.6))
    # the vertical profile along the path (the 3D view is mission.html's)
    axp = fig.add_subplot(1, 2, 1)
    ac = result.problem.aircraft
    along = along_track(path)
    ground = path[:, 2] - result.agl
    axp.fill_between(along, ground.min() - 5, ground, color="#b99a6b", alpha=0.8, label="ground under the path")
    axp.fill_between(along, ground + ac.spray_agl_min_m, ground + ac.spray_agl_max_m, color="tab:blue", alpha=0.15,
                     label=f"spraying band {ac.spray_agl_min_m:g}-{ac.spray_agl_max_m:g} m AGL")
    axp.plot(along, ground + ac.min_clearance_m, color="k", lw=0.8, ls="--", label=f"clearance {ac.min_clearance_m:g} m")
    axp.plot(along, path[:, 2], color="crimson", lw=2.2, label="planned path")
    axp.plot(along[0], path[0, 2], "o", color="green", ms=8)
    axp.plot(along[-1], path[-1, 2], "^", color="black", ms=8)
    axp.set_xlim(0, along[-1])
    axp.set_ylim(ground.min() - 5, max(path[:, 2].max(), (ground + ac.spray_agl_max_m).max()) + 10)
    axp.set_xlabel("horizontal distance along the path (m)")
    axp.set_ylabel("z (m)")
    axp.legend(loc="upper left", fontsize=8)

    ax = fig.add_subplot(1, 2, 2)
    cs = ax.contourf(X, Y, Z, levels=18, cmap="terrain")
    ax.contour(X, Y, Z, levels=18, colors="k", linewidths=0.3, alpha=0.5)
    fig.colorbar(cs, ax=ax, label="terrain height (m)")
    ax.plot(path[:, 0], path[:, 1], color="crimson", lw=2.2)
    enc = result.problem.encoding
    nodes = enc.nodes(result.result.x)
    derived = enc.formulation != "paper"  # the flown track is the nodes' spline smoothed
    ax.plot(nodes[1:-1, 0], nodes[1:-1, 1], "o", ms=4, mfc="white", mec="crimson",
            label="control nodes (before smoothing)" if derived else "control nodes")
    draw_obstacles(ax, (getattr(result, "safety", None) or {}).get("obstacles"))
    ax.plot(*path[0, :2], "o", color="green", ms=8, label="start")
    ax.plot(*path[-1, :2], "^", color="black", ms=8, label="end")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="lower right", fontsize=8)
    status = "feasible" if f.feasible else "INFEASIBLE: " + "; ".join(f.problems())
    fig.suptitle(
        f"{result.map_name or 'terrain'} - {result.result.algorithm}, seed {result.result.seed}: "
        f"objective {result.objective:.1f}, length {result.length_m:.1f} m, "
        f"min clearance {f.min_clearance_m:.1f} m - {status}",
        fontsize=10,
    )
    # fixed margins: tight_layout would draw the figure once more just to measure it
    fig.subplots_adjust(left=0.06, right=0.97, bottom=0.1, top=0.9, wspace=0.15)
    return fig


def draw_obstacles(ax, obstacles: dict | None) -> None:
    """No-fly zones (hatched red), wires (black, dashed) and masts (crosses with their radius)
    of ``summary.json``'s ``safety.obstacles`` on a top view."""
    if not obstacles:
        return
    from matplotlib.patches import Circle, Polygon  # lazy: matplotlib

    for k, rings in enumerate(obstacles.get("zone_rings_m", [])):
        for ring in rings:
            ax.add_patch(Polygon(np.asarray(ring), closed=True, facecolor="#d62728", alpha=0.25, edgecolor="#d62728",
                                 hatch="//", label="no-fly zone" if k == 0 else None))
    for k, v in enumerate(obstacles.get("wire_vertices_m", [])):
        v = np.asarray(v)
        ax.plot(v[:, 0], v[:, 1], color="k", lw=1.4, ls=(0, (4, 2)), marker="s", ms=3, label="wire" if k == 0 else None)
    for k, m in enumerate(obstacles.get("masts_m", [])):
        ax.plot(m[0], m[1], "kx", ms=7, label="mast" if k == 0 else None)
        ax.add_patch(Circle((m[0], m[1]), max(m[3], 0.5), fill=False, color="k", lw=0.8))


def plan_figure_png(result, dpi: int = 110) -> bytes:
    """The plan figure as PNG bytes."""
    return figure_png(plan_figure(result), dpi)


#: Largest raster side drawn (pixels of the data); larger rasters are decimated for display only.
DISPLAY_CELLS = 800


def decimate_max(a: np.ndarray, limit: int = DISPLAY_CELLS) -> tuple[np.ndarray, int]:
    """``(b, k)``: ``a`` reduced for display by the maximum over ``k x k`` blocks, ``k`` the
    smallest factor that brings both sides to at most ``limit`` (``k = 1``: ``a`` itself;
    the last blocks are padded with zeros).  The maximum keeps a swath a few cells wide
    visible; the data behind the figures is never changed."""
    k = int(np.ceil(max(a.shape) / limit))
    if k <= 1:
        return a, 1
    ny, nx = (-(-a.shape[0] // k)) * k, (-(-a.shape[1] // k)) * k
    padded = np.zeros((ny, nx), dtype=a.dtype)
    padded[: a.shape[0], : a.shape[1]] = a
    return padded.reshape(ny // k, k, nx // k, k).max(axis=(1, 3)), k


def coverage_figure(terrain, path, counts, grid, report: dict, title: str = "", obstacles: dict | None = None):
    """Heat map of spray counts over the terrain contours, with the path (and the obstacles)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.2, 6.2))
    b = grid.bounds
    X, Y, Z = terrain_grid(terrain, bounds=b)
    counts, k = decimate_max(counts)
    extent = (b.xmin, b.xmin + counts.shape[1] * k * grid.cell_m, b.ymin, b.ymin + counts.shape[0] * k * grid.cell_m)
    shown = np.ma.masked_equal(counts, 0)
    im = ax.imshow(shown, origin="lower", extent=extent, cmap="viridis", interpolation="nearest",
                   vmin=1, vmax=max(2, int(counts.max())))
    ax.contour(X, Y, Z, levels=12, colors="0.35", linewidths=0.5)
    ax.plot(path[:, 0], path[:, 1], color="crimson", lw=1.4, label="path")
    draw_obstacles(ax, obstacles)
    cb = fig.colorbar(im, ax=ax, shrink=0.85)
    cb.set_label(f"spray count ({report['counting']})")
    ax.set_xlim(b.xmin, b.xmax)
    ax.set_ylim(b.ymin, b.ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(
        (title + "\n" if title else "")
        + f"CR {report['coverage_rate']:.3f}  OR {report['overlap_ratio']:.3f}  U {report['uniformity']:.3f}  "
        f"(swath {report['swath_m']:g} m, cell {report['cell_m']:g} m, c_ideal {report['c_ideal']:g})",
        fontsize=9,
    )
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.08, top=0.9)
    return fig


def figure_png(fig, dpi: int = 110) -> bytes:
    """PNG bytes of a figure (the figure is closed)."""
    plt = pyplot()
    import matplotlib  # lazy: matplotlib
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        # what tight_layout leaves behind: savefig would draw the laid-out figure once more first
        # (with the rc settings off: None would otherwise mean a layout engine again)
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def cover_figure(result):
    """Figure of a :class:`~agrifly.mission.result.CoverResult`: the dose over the field with the
    outline, the lanes, turns and transit (left), and a 3D view of the mission (right)."""
    plt = pyplot()
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401 - registers the 3d projection

    grid, counts, dose, inside = result.grids
    ev = result.evaluation
    fig = plt.figure(figsize=(14, 6.2))
    ax = fig.add_subplot(1, 2, 1)
    shown, k = decimate_max(dose, DISPLAY_CELLS)
    b = grid.bounds
    extent = (b.xmin, b.xmin + shown.shape[1] * k * grid.cell_m, b.ymin, b.ymin + shown.shape[0] * k * grid.cell_m)
    im = ax.imshow(shown, origin="lower", extent=extent, cmap="YlGnBu", interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.8, label="deposit (L/ha)")
    for ring in result.field.rings():
        ax.plot(ring[:, 0], ring[:, 1], color="#d62728", lw=1.6)
    p, ph = result.path, result.phase
    for name, colour, lw in (("transit", "0.35", 1.0), ("turn", "#ff7f0e", 1.0), ("lane", "0.1", 0.6)):
        ax.plot(np.where(ph == name, p[:, 0], np.nan), np.where(ph == name, p[:, 1], np.nan), color=colour, lw=lw,
                label=name)
    a, e = result.spray_pieces()
    for s0, s1 in zip(a, e):
        ax.plot([s0[0], s1[0]], [s0[1], s1[1]], color="#2ca02c", lw=1.4)
    ax.plot([], [], color="#2ca02c", lw=1.4, label="sprayer on")
    ax.plot([], [], color="#d62728", lw=1.6, label="field")
    ax.plot(*result.path[0, :2], "k^", ms=8, label="home")
    fx0, fy0, fx1, fy1 = result.field.geometry.bounds
    draw_obstacles(ax, result.spec.safety.hazards.to_dict())
    wind = result.spec.weather.wind
    if wind is not None and wind.speed_mps > 0:
        w = wind.toward
        x0, y0 = fx0 - 0.5 * result.turn_radius_m, fy1 + 0.5 * result.turn_radius_m
        arrow = 0.25 * max(fx1 - fx0, fy1 - fy0)
        ax.annotate("", xy=(x0 + arrow * w[0], y0 + arrow * w[1]), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", color="#1f77b4", lw=2.5))
        ax.text(x0, y0, f" wind {wind.speed_mps:g} m/s from {wind.from_deg:g} deg", color="#1f77b4", fontsize=8)
    pad = 3 * result.turn_radius_m
    ax.set_xlim(min(fx0 - pad, b.xmin), max(fx1 + pad, b.xmax))
    ax.set_ylim(min(fy0 - pad, b.ymin), max(fy1 + pad, b.ymax))
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.legend(loc="upper right", fontsize=7)
    dep = ev["deposition"]
    ax.set_title(f"coverage {ev['coverage_rate']:.3f}, CV {dep['cv']:.2f}, CU {dep['cu']:.2f}, "
                 f"{ev['sprayed_outside_m2']:.0f} m$^2$ sprayed outside", fontsize=10)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    tb = result.terrain.bounds
    lo = np.minimum(p[:, :2].min(axis=0), (fx0, fy0)) - 20
    hi = np.maximum(p[:, :2].max(axis=0), (fx1, fy1)) + 20
    view = Bounds(max(tb.xmin, lo[0]), min(tb.xmax, hi[0]), max(tb.ymin, lo[1]), min(tb.ymax, hi[1]))
    X, Y, Z = terrain_grid(result.terrain, 80, view)
    ax3.plot_surface(X, Y, Z, cmap="terrain", alpha=0.55, linewidth=0, antialiased=False)
    on = result.spray
    ax3.plot(p[:, 0], p[:, 1], p[:, 2], color="0.25", lw=0.8)
    ax3.plot(np.where(on, p[:, 0], np.nan), np.where(on, p[:, 1], np.nan), np.where(on, p[:, 2], np.nan),
             color="#2ca02c", lw=1.5)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    status = "flyable" if result.feasibility.feasible else "NOT flyable"
    ax3.set_title(f"{len(result.lanes)} lanes, {ev['flight_time_s']:.0f} s, {status}", fontsize=10)
    fig.tight_layout()
    return fig


def flight_png(sims) -> bytes:
    """Planned vs flown track, in plan and in profile along the path (one or several sorties)."""
    plt = pyplot()
    sims = [sims] if not isinstance(sims, (list, tuple)) else list(sims)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.4]})
    offset = 0.0
    for k, sim in enumerate(sims):
        c, p = sim.columns, sim.path
        first = k == 0
        ax1.plot(p[:, 0], p[:, 1], color="0.3", lw=1.5, label="planned" if first else None)
        ax1.plot(c["x"], c["y"], color="tab:red", lw=1.0, label="flown" if first else None)
        s_plan = along_track(p) + offset
        ax2.plot(s_plan, p[:, 2], color="0.3", lw=1.5, label="planned" if first else None)
        ax2.plot(c["along_m"] + offset, c["z"], color="tab:red", lw=1.0, label="flown" if first else None)
        if "agl" in c and c["x"].size:
            ground = c["z"] - c["agl"]
            ax2.fill_between(c["along_m"] + offset, ground, ground.min() - 5, color="tab:brown", alpha=0.35,
                             label="ground under the aircraft" if first else None)
        offset = s_plan[-1]
    ax1.set_aspect("equal")
    ax1.set_xlabel("x east (m)")
    ax1.set_ylabel("y north (m)")
    ax1.legend(loc="best")
    ax1.set_title(f"{sims[0].preset.name}: plan view")
    ax2.set_xlabel("distance along the path (m)")
    ax2.set_ylabel("height z (m)")
    verdict = "flown within tolerance" if all(s.flown_ok for s in sims) else "NOT within tolerance"
    ax2.set_title(f"profile: {verdict}")
    ax2.legend(loc="best")
    fig.tight_layout()
    return figure_png(fig)


def _coverage_png(result) -> bytes:
    report, (grid, counts, _, _) = result.irrigation_grids  # the counts behind summary.json
    title = f"{result.map_name or 'terrain'} - {result.result.algorithm}, seed {result.result.seed}"
    return figure_png(coverage_figure(result.terrain, result.path, counts, grid, report, title,
                                      result.spec.safety.hazards.to_dict()))


#: Seconds the worker waits for a forked child's figure before it kills the child and draws it itself.
CHILD_TIMEOUT_S = 60.0


def _forked(draw, result):
    """``(pid, read end)`` of a child process drawing ``draw(result)`` into a pipe, or None where
    forking is not safe enough to rely on (the parent then draws it itself): on Linux only, as macOS
    system libraries may not survive a fork and Windows has none."""
    if not (sys.platform.startswith("linux") and hasattr(os, "fork")):
        return None
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child: draw, send, leave without the parent's clean-up
        code = 1
        try:
            with os.fdopen(w, "wb") as out:
                out.write(draw(result))
            code = 0
        finally:
            os._exit(code)
    os.close(w)
    return pid, r


def _joined(child, draw, result) -> bytes:
    """The PNG a :func:`_forked` child drew, or ``draw(result)`` here when it could not."""
    if child is not None:
        pid, r = child
        chunks, deadline = [], time.monotonic() + CHILD_TIMEOUT_S
        with os.fdopen(r, "rb", buffering=0) as inp:  # read before waiting: the PNG is larger than a pipe's buffer
            while time.monotonic() < deadline:
                if select.select([inp], [], [], max(deadline - time.monotonic(), 0.0))[0]:
                    chunk = inp.read(1 << 16)
                    if not chunk:
                        break
                    chunks.append(chunk)
            else:  # a child that hangs (a fork's inherited lock) is killed, its figure drawn here
                os.kill(pid, signal.SIGKILL)
                chunks = None
        if os.waitpid(pid, 0)[1] == 0 and chunks is not None:
            return b"".join(chunks)
    return draw(result)


def _render(result, figures: dict, fork: bool) -> dict[str, bytes]:
    """``{name: PNG bytes}`` of ``figures`` (name -> function of the result); with ``fork``, every
    figure after the first is drawn at the same time by a forked child (POSIX), for the cores that
    would otherwise wait.  The same bytes either way: each figure is drawn from the same result."""
    first, *rest = figures.items()
    children = [(name, draw, _forked(draw, result) if fork else None) for name, draw in rest]
    out = {first[0]: first[1](result)}
    out.update({name: _joined(child, draw, result) for name, draw, child in children})
    return out


def render_plan_pngs(result, fork: bool = False) -> dict[str, bytes]:
    """``plan.png`` and ``coverage.png`` of a plan, as bytes (``fork``: :func:`_render`)."""
    return _render(result, {"plan.png": plan_figure_png, "coverage.png": _coverage_png}, fork)


def _cover_png(result) -> bytes:
    return figure_png(cover_figure(result))


def render_cover_pngs(result, fork: bool = False) -> dict[str, bytes]:
    """``cover.png`` of a cover mission, as bytes (:func:`_render`)."""
    return _render(result, {"cover.png": _cover_png}, fork)


def _warm_up() -> None:  # pragma: no cover - runs in the worker process
    """Draw a small figure of the artists the real ones use (text, a legend, filled and line
    contours, a colour bar, a PNG), discarded: matplotlib loads its fonts and builds its caches
    on a first draw, ~0.1 s that would otherwise follow the search."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(2, 2))
    z = np.add.outer(np.arange(8.0), np.arange(8.0))
    fig.colorbar(ax.contourf(z, levels=4, cmap="terrain"), ax=ax, label="m")
    ax.contour(z, levels=4, colors="k", linewidths=0.3)
    ax.fill_between([0, 1], [0, 1], alpha=0.5, label="a")
    ax.plot([0, 1], [1, 0], "o-", label="b")
    ax.legend(fontsize=8)
    fig.suptitle("warm-up", fontsize=10)
    figure_png(fig, dpi=30)


def _figure_worker(conn, render) -> None:  # pragma: no cover - runs in the worker process
    import matplotlib  # lazy: matplotlib, loaded when a figure is drawn

    matplotlib.use("Agg")
    try:
        _warm_up()
    except Exception:  # a warm-up only: the figures are drawn, and checked, as before
        pass
    try:
        result = conn.recv()
    except EOFError:
        return
    try:
        conn.send(("ok", render(result, fork=True)))
    except Exception as exc:  # reported to the parent, which then draws them itself
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    conn.close()
    # Leave at once: tearing down matplotlib and NumPy takes ~0.1 s that the parent would wait
    # for in close(), and this process holds nothing that needs it (the figures are sent).
    os._exit(0)


class FigureWorker:
    """Draws a plan's (or, with ``render=render_cover_pngs``, a cover mission's) PNG figures in a
    second process, started before the search.

    Importing matplotlib and drawing take about as long as planning itself; started
    early (``spawn``: a fresh interpreter, nothing inherited), the worker imports
    matplotlib while the search runs and draws while the parent writes the other
    outputs, on the machine's second core.  If the worker cannot start or fails, the
    figures are drawn in this process as before: the result is the same bytes.
    """

    def __init__(self, render=render_plan_pngs):
        import multiprocessing  # lazy: only when a figure worker is started

        self._render = render
        try:
            ctx = multiprocessing.get_context("spawn")
            self._conn, child = ctx.Pipe()
            self._proc = ctx.Process(target=_figure_worker, args=(child, render), daemon=True)
            self._proc.start()
            child.close()
        except Exception:  # no processes here (a sandbox, an odd platform): draw in-process
            self._proc = None

    @classmethod
    def unless(cls, skip: bool, render=render_plan_pngs):
        """A worker as a context manager that closes it, or (``skip``: no figures) one that yields None."""
        return contextlib.nullcontext() if skip else cls(render)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def submit(self, result) -> None:
        """Send ``result`` to the worker to draw (nothing happens if it is not running)."""
        if self._proc is not None:
            try:
                self._conn.send(result)
            except Exception:  # unpicklable or a broken pipe: draw in-process at collect
                self.close()

    def collect(self, result, timeout: float = 120.0) -> dict[str, bytes]:
        """The PNGs of ``result``: the worker's when it drew them, else drawn here."""
        try:
            if self._proc is not None and self._conn.poll(timeout):
                status, payload = self._conn.recv()
                if status == "ok":
                    return payload
        except (OSError, EOFError):
            pass
        finally:
            self.close()
        return self._render(result)

    def close(self) -> None:
        if self._proc is not None:
            try:
                self._conn.close()
            except OSError:
                pass
            self._proc.join(timeout=1.0)
            if self._proc.is_alive():
                self._proc.terminate()
            self._proc = None
