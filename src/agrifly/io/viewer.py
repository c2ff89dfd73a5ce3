"""``mission.html``: an interactive, offline view of a mission (plotly, its JavaScript inlined).

One self-contained file that opens with no network, with two views side by side:

* a 3D view: the terrain as a surface, the flight path coloured by height above ground,
  the sprayer on (inside the spraying band) and off, the field, lanes, obstacles and wind,
  the coverage layer (spray counts draped over the terrain) and the waypoints, with hover
  text (number, latitude/longitude where known, altitude above sea level and above
  ground, speed, sprayer state);
* a top view: the ground's elevation, hillshaded, with the same lines drawn flat and the
  coverage layer, in longitude/latitude when the run has a georeference (else local metres).

Both open framed on the mission (:func:`mission_frame`: the path and the field plus a
margin), not on the whole terrain read, and draw the terrain over that frame only,
decimated for display (at most ``SURFACE_CELLS`` a side in 3D, ``TOP_CELLS`` in the top
view; never the data used for planning).  The waypoints are hidden until their button
or legend entry shows them; a legend entry hides or shows a layer in both views.  Plotly
draws the 3D view with WebGL and the top view with SVG and a 2D canvas (no ``scattergl``),
so without WebGL the top view still works and :data:`NO_WEBGL_NOTE` stands in the 3D
view's place.

Built from a result, or from what a run wrote (``path.csv``, ``summary.json``) and the
terrain (:func:`agrifly.io.rundir.view_run`), so that ``agrifly view RUN_DIR`` can regenerate
it.  This module renders; it reads and writes no file.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..errors import AgriflyInputError
from ..flightplan.waypoints import thin
from ..mission.evaluate import spray_runs
from ..spray.deposit import CoverageGrid, straight_passes
from ..terrain.base import Bounds
from ..terrain.geo import radii_of_curvature
from .figures import decimate_max, terrain_grid
from .missionlines import mission_file_lines, mission_file_traces

#: Largest side of the terrain surface and of the coverage layer as displayed in 3D.
SURFACE_CELLS = 150
#: Largest side of the top view's shaded elevation and coverage (pixels of the frame).
TOP_CELLS = 220
#: Terrain colours: low greens to brown to pale rock (no sea blue: these are fields).
TERRAIN_COLOURS = [[0.0, "#4f7f3a"], [0.35, "#9bbf5a"], [0.65, "#b99a6b"], [0.85, "#8c6d4f"], [1.0, "#f2efe9"]]
#: The margin around the mission in the opening frame: this share of its larger side, at least FRAME_MIN_M.
FRAME_MARGIN = 0.12
FRAME_MIN_M = 20.0
#: What stands in the 3D view's place in a browser without WebGL (instead of plotly's link to get.webgl.org).
NO_WEBGL_NOTE = ("The 3D view needs WebGL, which this browser does not offer (is hardware acceleration off?). "
                 "The top view works without it.")
#: The domains (shares of the page's width) of the 3D view and of the top view.
SCENE_X, TOP_X = (0.0, 0.5), (0.57, 0.93)

# plotly puts a no-webgl div (a link to get.webgl.org) over a 3D scene it cannot draw, at each redraw, in a
# scene container it never sized (the whole figure, over the top view): sized here to the scene's domain
_NO_WEBGL_SCRIPT = """var gd = document.getElementById('{plot_id}');
function agriflyNoWebgl() { gd.querySelectorAll('.no-webgl').forEach(function (d) {
  var c = d.parentNode, L = gd._fullLayout, s = L._size, x = L.scene.domain.x, y = L.scene.domain.y;
  c.onclick = null; d.style.cursor = 'default'; d.style.fontSize = '16px';
  c.style.left = (s.l + x[0] * s.w) + 'px'; c.style.width = ((x[1] - x[0]) * s.w) + 'px';
  c.style.top = (s.t + (1 - y[1]) * s.h) + 'px'; c.style.height = ((y[1] - y[0]) * s.h) + 'px';
  d.firstChild.textContent = __NOTE__; }); }
agriflyNoWebgl(); gd.on('plotly_afterplot', agriflyNoWebgl);""".replace("__NOTE__", json.dumps(NO_WEBGL_NOTE))


def _plotly():
    try:
        import plotly.io as pio  # lazy: plotly, loaded when mission.html is built
    except ImportError:
        raise AgriflyInputError("mission.html needs plotly, a dependency of agrifly: pip install plotly "
                                "(or draw no figures)") from None
    return pio


def mission_frame(terrain, path: np.ndarray, outlines=None) -> tuple[Bounds, Bounds]:
    """The extent the viewer opens on, and the part of the terrain it draws.

    Parameters
    ----------
    terrain : Terrain
    path : ndarray, shape (M, 2) or (M, 3)
        The path's samples (m, local frame).
    outlines : list of ndarray (K, 2), optional
        The field's rings.

    Returns
    -------
    view : Bounds
        The path's and the field's extent, widened on each side by ``FRAME_MARGIN`` of its
        larger side (at least ``FRAME_MIN_M``), but not past the terrain's edge unless the
        mission itself goes there.
    ground : Bounds
        ``view`` within the terrain (the whole terrain if they do not overlap).
    """
    pts = np.concatenate([np.asarray(path, dtype=float)[:, :2]] + [np.asarray(r, dtype=float)[:, :2]
                                                                    for r in outlines or []])
    pts = pts[np.isfinite(pts).all(axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    margin = max(FRAME_MARGIN * float(np.max(hi - lo)), FRAME_MIN_M)
    b = terrain.bounds
    tlo, thi = np.array([b.xmin, b.ymin]), np.array([b.xmax, b.ymax])
    vlo, vhi = np.maximum(lo - margin, np.minimum(tlo, lo)), np.minimum(hi + margin, np.maximum(thi, hi))
    glo, ghi = np.maximum(vlo, tlo), np.minimum(vhi, thi)
    ground = Bounds(glo[0], ghi[0], glo[1], ghi[1]) if np.all(ghi > glo) else b
    return Bounds(vlo[0], vhi[0], vlo[1], vhi[1]), ground


class TopView:
    """The top view's coordinates: (longitude, latitude) with a georeference, else local metres.

    Parameters
    ----------
    geo : GeoReference or ProjectedReference or None
    centre : (float, float)
        A local point near the mission, where the metres per degree are taken.
    """

    def __init__(self, geo, centre):
        self.geo = geo
        self.per_h = self.per_v = 1.0  # metres per unit of the horizontal and vertical axes
        if geo is not None:
            lat = float(np.asarray(geo.to_geo(*centre)[0]))
            m, n = radii_of_curvature(lat)
            self.per_h, self.per_v = n * math.cos(math.radians(lat)) * math.pi / 180.0, m * math.pi / 180.0
        self.titles = (("longitude (deg)", "latitude (deg)") if geo is not None else
                       ("x east (m, local frame: no georeference)", "y north (m, local frame: no georeference)"))
        self.hover = "lat %{y:.6f}, lon %{x:.6f}" if geo is not None else "x %{x:.1f} m, y %{y:.1f} m"
        self.unit = "m AMSL" if geo is not None else "m"  # of elevations

    def __call__(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Local metres -> the top view's (horizontal, vertical); NaN stays NaN (a break in a line)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if self.geo is None:
            return x, y
        ok = np.isfinite(x) & np.isfinite(y)
        h, v = np.full(x.shape, np.nan), np.full(x.shape, np.nan)
        if ok.any():
            lat, lon = self.geo.to_geo(x[ok], y[ok])
            h[ok], v[ok] = lon, lat
        return h, v

    def local(self, h, v) -> tuple[np.ndarray, np.ndarray]:
        """The top view's (horizontal, vertical) -> local metres."""
        return (np.asarray(h, float), np.asarray(v, float)) if self.geo is None else self.geo.from_geo(v, h)

    def box(self, b: Bounds) -> tuple[float, float, float, float]:
        """``(hmin, hmax, vmin, vmax)`` around a local rectangle (its edges sampled: a projected
        grid's meridians are not quite north)."""
        s = np.linspace(0.0, 1.0, 9)
        x = np.concatenate([b.xmin + s * (b.xmax - b.xmin), np.full(9, b.xmax), b.xmax - s * (b.xmax - b.xmin),
                            np.full(9, b.xmin)])
        y = np.concatenate([np.full(9, b.ymin), b.ymin + s * (b.ymax - b.ymin), np.full(9, b.ymax),
                            b.ymax - s * (b.ymax - b.ymin)])
        h, v = self(x, y)
        return float(h.min()), float(h.max()), float(v.min()), float(v.max())


def hillshade(z: np.ndarray, dx: float, dy: float, azimuth_deg: float = 315.0, altitude_deg: float = 45.0,
              exaggeration: float = 2.0) -> np.ndarray:
    """Lambertian shading in [0, 1] of a height grid lit from ``azimuth_deg`` (clockwise from
    north) and ``altitude_deg`` above the horizon.

    ``z`` has rows going north and columns going east, ``dx`` and ``dy`` apart (m); heights
    are scaled by ``exaggeration`` first, so that a field's gentle slopes still show.  NaN
    heights give NaN shading.
    """
    gy, gx = np.gradient(exaggeration * np.asarray(z, dtype=float), dy, dx)
    az, alt = math.radians(azimuth_deg), math.radians(altitude_deg)
    lx, ly, lz = math.sin(az) * math.cos(alt), math.cos(az) * math.cos(alt), math.sin(alt)
    return np.clip((lz - gx * lx - gy * ly) / np.sqrt(1.0 + gx * gx + gy * gy), 0.0, 1.0)


def _draped(terrain, lines, lift: float = 1.0):
    """x, y, z of polylines laid on the terrain (``lift`` m above it), None-separated for one trace."""
    b = terrain.bounds
    xs, ys, zs = [], [], []
    for line in lines:
        line = np.asarray(line, dtype=float)
        seg = np.hypot(*np.diff(line, axis=0).T)
        n = np.maximum(1, np.ceil(seg / 5.0).astype(int))
        pts = [line[:1]] + [line[k] + (line[k + 1] - line[k]) * (np.arange(1, n[k] + 1) / n[k])[:, None]
                            for k in range(len(seg))]
        pts = np.concatenate(pts)
        px, py = np.clip(pts[:, 0], b.xmin, b.xmax), np.clip(pts[:, 1], b.ymin, b.ymax)
        xs += list(pts[:, 0]) + [None]
        ys += list(pts[:, 1]) + [None]
        zs += list(terrain.height(px, py) + lift) + [None]
    return xs, ys, zs


def summary_wind(summary: dict) -> dict | None:
    """The wind of a run's summary (plan: ``irrigation.drift``; cover: ``evaluation.drift``), or None."""
    for key in ("irrigation", "evaluation"):
        drift = (summary.get(key) or {}).get("drift")
        if drift and drift.get("wind", {}).get("speed_mps", 0) > 0:
            return drift["wind"]
    return None


def _wind_traces(b: Bounds, path, summary: dict) -> list:
    """An arrow the way the wind blows, above the upwind side of the frame ``b``, with its figures."""
    wind = summary_wind(summary)
    if wind is None:
        return []
    w = np.asarray(wind["toward_vector"], float)
    length = 0.15 * max(b.xmax - b.xmin, b.ymax - b.ymin)
    centre = np.array([0.5 * (b.xmin + b.xmax), 0.5 * (b.ymin + b.ymax)])
    tail = np.clip(centre - 0.35 * np.array([b.xmax - b.xmin, b.ymax - b.ymin]) * w, (b.xmin, b.ymin),
                   (b.xmax, b.ymax))
    head = tail + length * w
    z = float(np.nanmax(path[:, 2])) + 10.0
    text = f"wind {wind['speed_mps']:g} m/s from {wind['from_deg']:g} deg"
    return [dict(type="scatter3d", x=[tail[0], head[0]], y=[tail[1], head[1]], z=[z, z], mode="lines",
                 name=text, line=dict(width=10, color="#1f77b4"), hovertext=[text, text], hoverinfo="text"),
            dict(type="cone", x=[head[0]], y=[head[1]], z=[z], u=[w[0]], v=[w[1]], w=[0.0], sizemode="absolute",
                 sizeref=0.3 * length, anchor="tip", showscale=False, colorscale=[[0, "#1f77b4"], [1, "#1f77b4"]],
                 name="wind", hovertext=text, hoverinfo="text")]


def _obstacle_traces(terrain, obstacles: dict | None) -> list:
    """No-fly zones draped on the ground, wires at their pole tops, masts as vertical lines."""
    if not obstacles:
        return []
    out = []
    rings = [r for zone in obstacles.get("zone_rings_m", []) for r in zone]
    if rings:
        zx, zy, zz = _draped(terrain, rings, lift=1.5)
        out.append(dict(type="scatter3d", x=zx, y=zy, z=zz, mode="lines", name="no-fly zone",
                        line=dict(width=6, color="#d62728"), hoverinfo="name"))
    xs, ys, zs = [], [], []
    for v, tops in zip(obstacles.get("wire_vertices_m", []), obstacles.get("wire_tops_m", [])):
        xs += [p[0] for p in v] + [None]
        ys += [p[1] for p in v] + [None]
        zs += list(tops) + [None]
    if xs:
        out.append(dict(type="scatter3d", x=xs, y=ys, z=zs, mode="lines+markers", name="wire",
                        line=dict(width=4, color="black", dash="dash"), marker=dict(size=3, color="black"),
                        hoverinfo="name"))
    masts = obstacles.get("masts_m", [])
    if masts:
        mx, my, mz = [], [], []
        b = terrain.bounds
        for m in masts:
            g = float(terrain.height(np.clip(m[0], b.xmin, b.xmax), np.clip(m[1], b.ymin, b.ymax)))
            mx += [m[0], m[0], None]
            my += [m[1], m[1], None]
            mz += [g, m[4], None]
        out.append(dict(type="scatter3d", x=mx, y=my, z=mz, mode="lines", name="mast",
                        line=dict(width=8, color="#444444"), hoverinfo="name"))
    return out


def _top_ground(terrain, ground: Bounds, top: TopView, datum: float, coverage) -> list:
    """The top view's ground: elevation (on the 3D view's colour bar), a hillshade over it, and
    the coverage layer, sampled on a regular grid of the top view's own axes."""
    h0, h1, v0, v1 = top.box(ground)
    w, d = (h1 - h0) * top.per_h, (v1 - v0) * top.per_v
    nh, nv = (max(2, round(TOP_CELLS * s / max(w, d))) for s in (w, d))
    hs, vs = np.linspace(h0, h1, nh), np.linspace(v0, v1, nv)
    X, Y = top.local(*np.meshgrid(hs, vs))
    b = terrain.bounds
    inside = b.contains(X, Y)
    Z = np.where(inside, terrain.height(np.clip(X, b.xmin, b.xmax), np.clip(Y, b.ymin, b.ymax)), np.nan)
    shade = hillshade(Z, (hs[1] - hs[0]) * top.per_h, (vs[1] - vs[0]) * top.per_v)
    out = [dict(type="heatmap", x=hs, y=vs, z=(Z + datum).round(1), coloraxis="coloraxis",
                name="ground (top view)",
                hovertemplate=f"{top.hover}<br>ground %{{z:.1f}} {top.unit}<extra></extra>"),
           dict(type="heatmap", x=hs, y=vs, z=shade.round(2), showscale=False, opacity=0.45,
                colorscale=[[0.0, "black"], [1.0, "white"]], zmin=0.0, zmax=1.0, name="hillshade",
                hoverinfo="skip")]
    if coverage is not None:
        grid, counts = coverage
        i = np.floor((X - grid.bounds.xmin) / grid.cell_m).astype(int)
        j = np.floor((Y - grid.bounds.ymin) / grid.cell_m).astype(int)
        ok = (i >= 0) & (i < counts.shape[1]) & (j >= 0) & (j < counts.shape[0])
        c = np.where(ok, np.asarray(counts, dtype=float)[np.clip(j, 0, counts.shape[0] - 1),
                                                          np.clip(i, 0, counts.shape[1] - 1)], 0.0)
        out.append(dict(type="heatmap", x=hs, y=vs, z=np.where(c > 0, c, np.nan),
                        coloraxis="coloraxis3", opacity=0.6, name="coverage layer", legendgroup="coverage layer",
                        showlegend=False, hovertemplate="count %{z:.0f}<extra></extra>"))
    return out


def _flat(trace: dict, top: TopView, **style) -> dict:
    """The top view's counterpart of a 3D line or marker trace: its (x, y) where it has a z,
    drawn flat, in its legend group (one legend entry hides or shows both); ``style``
    overrides what it copies."""
    x, y, z = (np.array(trace[k], dtype=float) for k in "xyz")  # None (a break) -> NaN
    x[~np.isfinite(z)] = np.nan
    h, v = top(x, y)
    digits = 7 if top.geo is not None else 2  # about 1 cm
    out = dict(type="scatter", x=h.round(digits), y=v.round(digits), mode=trace["mode"], name=trace["name"],
               legendgroup=trace["name"], showlegend=False, visible=trace.get("visible", True),
               opacity=trace.get("opacity", 1.0), hoverinfo="skip")
    if "line" in trace:
        out["line"] = {k: trace["line"][k] for k in ("color", "dash") if k in trace["line"]}
        out["line"]["width"] = max(1.5, 0.5 * trace["line"].get("width", 2))
    if "marker" in trace:
        out["marker"] = dict(trace["marker"], size=1.5 * trace["marker"].get("size", 4))
    for k in ("text", "hovertemplate"):
        if k in trace:
            out[k] = trace[k]
    for k, v in style.items():
        if v is None:  # not wanted in the top view
            out.pop(k, None)
        else:
            out[k] = v
    return out


def _top_traces(traces: list, top: TopView, path, amsl, agl) -> list:
    """The top view's lines and markers, from the 3D view's (the path plain, with its heights
    in the hover text; masts as crosses; the wind with an arrowhead)."""
    out = []
    for t in traces:
        if t["type"] != "scatter3d":
            continue
        name = t["name"]
        if name == "path (colour: m AGL)":
            out.append(_flat(t, top, line=dict(width=1.5, color="#111111"), text=None,
                             customdata=np.column_stack([amsl, agl]).round(1),
                             hovertemplate=f"{top.hover}<br>%{{customdata[0]:.1f}} m AMSL, "
                                           f"%{{customdata[1]:.1f}} m AGL<extra></extra>"))
        elif name == "mast":
            out.append(_flat(t, top, mode="markers", marker=dict(symbol="x", size=10, color="#444444")))
        elif name.startswith("wind "):
            out.append(_flat(t, top, mode="lines+markers", marker=dict(symbol="arrow", angleref="previous",
                                                                        size=[0, 16], color="#1f77b4")))
        else:
            out.append(_flat(t, top))
    # the path and the waypoints over the lanes and the phases, as in 3D
    return sorted(out, key=lambda t: t["name"] in ("path (colour: m AGL)", "waypoints"))


def mission_figure(path: np.ndarray, agl: np.ndarray, terrain, summary: dict, *, geo=None, waypoints=None,
                   coverage=None, spray=None, phase=None, outlines=None, lanes=None, mission=None):
    """The plotly figure of a mission, as a ``{"data", "layout"}`` dict.

    Parameters
    ----------
    path : ndarray, shape (M, 3)
        Samples ``x, y, z`` (m, local frame, z above the terrain datum).
    agl : ndarray, shape (M,)
        Height above ground of the samples (m).
    terrain : Terrain
    summary : dict
        The run's ``summary.json`` (aircraft, map, algorithm, feasibility, geo).
    geo : GeoReference, optional
        For latitudes, longitudes and altitudes above sea level in the hover text, and the
        top view's axes in degrees.
    waypoints : ndarray of int, optional
        Indices of the samples kept as mission waypoints (default: every 10th sample).
    coverage : (CoverageGrid, counts), optional
        The spray counts to drape over the terrain as a layer.
    spray : ndarray of bool, shape (M,), optional
        Sprayer state of each sample (default: on wherever the height above ground is in the band).
    phase : ndarray of str, shape (M,), optional
        ``transit``, ``turn`` or ``lane`` of each sample (shown in the hover text, and as
        one trace per phase).
    outlines : list of ndarray (K, 2), optional
        Field rings to draw on the ground.
    lanes : list of ((x, y), (x, y)), optional
        Sprayed lanes to draw on the ground.
    mission : list, optional
        What the mission files fly (:func:`~agrifly.io.missionlines.mission_file_lines`' argument): their take-off, way
        home and landing drawn beside the path, and inside the view.

    Notes
    -----
    The 3D traces come first (the terrain surface first of all), then the top view's
    (``xaxis``/``yaxis``, SVG and 2D-canvas types only).  The three colour scales are
    layout colour axes, so each colour bar is drawn once, with its title, for both views.
    """
    ac = summary.get("aircraft", {})
    band = ac.get("spray_agl_band_m", [8.0, 30.0])
    speed = float(ac.get("airspeed_mps", 15.0))
    lines = mission_file_lines(mission or [])
    view, ground = mission_frame(terrain, path, list(outlines or []) + [p for p, _ in lines])
    X, Y, Z = terrain_grid(terrain, SURFACE_CELLS, ground)
    datum = float(geo.alt0) if geo is not None and hasattr(geo, "alt0") else 0.0
    # coloured by elevation above sea level, on the top view's colour bar; rounded: display only, a lighter page
    traces = [dict(type="surface", x=X[0], y=Y[:, 0], z=Z.round(2), surfacecolor=(Z + datum).round(1),
                   coloraxis="coloraxis", opacity=0.9, name="terrain", hoverinfo="skip", showlegend=True)]
    if coverage is not None:
        grid, counts = coverage
        shown, k = decimate_max(np.asarray(counts, dtype=float), SURFACE_CELLS)
        cx = grid.bounds.xmin + (np.arange(shown.shape[1]) + 0.5) * k * grid.cell_m
        cy = grid.bounds.ymin + (np.arange(shown.shape[0]) + 0.5) * k * grid.cell_m
        b = terrain.bounds
        CX, CY = np.meshgrid(np.clip(cx, b.xmin, b.xmax), np.clip(cy, b.ymin, b.ymax))
        lift = (terrain.height(CX, CY) + 0.5).round(2)
        traces.append(dict(type="surface", x=cx, y=cy, z=np.where(shown > 0, lift, np.nan), surfacecolor=shown,
                           coloraxis="coloraxis3", name="coverage layer", legendgroup="coverage layer",
                           showlegend=True, visible=True, hovertemplate="count %{surfacecolor:.0f}<extra></extra>"))
    spraying = (agl >= band[0]) & (agl <= band[1]) if spray is None else np.asarray(spray, dtype=bool)
    traces.extend(_obstacle_traces(terrain, (summary.get("safety") or {}).get("obstacles")))
    traces.extend(_wind_traces(view, path, summary))
    if outlines:
        ox, oy, oz = _draped(terrain, outlines)
        traces.append(dict(type="scatter3d", x=ox, y=oy, z=oz, mode="lines", name="field outline",
                           line=dict(width=5, color="#ffd400"), hoverinfo="skip"))
    if lanes:
        lx, ly, lz = _draped(terrain, lanes, lift=0.5)
        traces.append(dict(type="scatter3d", x=lx, y=ly, z=lz, mode="lines", name="lanes (on the ground)",
                           line=dict(width=2, color="#2b6cb0", dash="dash"), hoverinfo="skip", visible="legendonly"))
    traces.extend(mission_file_traces(lines, datum))
    amsl = path[:, 2] + datum
    lat = lon = None
    if geo is not None:
        lat, lon = (np.asarray(v, dtype=float) for v in geo.to_geo(path[:, 0], path[:, 1]))
    text = []
    for i in range(path.shape[0]):
        where = f"lat {lat[i]:.6f}, lon {lon[i]:.6f}<br>" if lat is not None else ""
        what = f", {phase[i]}" if phase is not None else ""
        text.append(f"sample {i}{what}<br>{where}altitude {amsl[i]:.1f} m AMSL, {agl[i]:.1f} m AGL<br>"
                    f"speed {speed:g} m/s, sprayer {'on' if spraying[i] else 'off'}")
    traces.append(dict(type="scatter3d", x=path[:, 0], y=path[:, 1], z=path[:, 2], mode="lines",
                       name="path (colour: m AGL)", line=dict(width=7, color=agl, coloraxis="coloraxis2"),
                       text=text, hovertemplate="%{text}<extra></extra>"))
    if phase is not None:
        for name, colour in (("transit", "#555555"), ("turn", "#d94801")):
            z_ph = np.where(np.asarray(phase) == name, path[:, 2], np.nan)
            traces.append(dict(type="scatter3d", x=path[:, 0], y=path[:, 1], z=z_ph, mode="lines", name=name,
                               line=dict(width=10, color=colour), hoverinfo="skip", opacity=0.6))
    on = np.where(spraying, path[:, 2], np.nan)
    label = "sprayer on" if spray is not None else "sprayer on (in the band)"
    traces.append(dict(type="scatter3d", x=path[:, 0], y=path[:, 1], z=on, mode="lines", name=label,
                       line=dict(width=12, color="rgba(0,170,255,0.55)"), hoverinfo="skip"))
    idx = np.arange(0, path.shape[0], 10) if waypoints is None else np.asarray(waypoints, dtype=int)
    idx = np.unique(np.concatenate([idx, [0, path.shape[0] - 1]]))
    wtext = [f"waypoint {n}<br>" + text[i] for n, i in enumerate(idx, start=1)]
    # hidden until asked for: a mission's hundreds of markers hide the path they stand on
    traces.append(dict(type="scatter3d", x=path[idx, 0], y=path[idx, 1], z=path[idx, 2], mode="markers",
                       name="waypoints", visible="legendonly",
                       marker=dict(size=4, color="white", line=dict(color="black", width=1)),
                       text=wtext, hovertemplate="%{text}<extra></extra>"))
    for t in traces[1:]:
        t.setdefault("legendgroup", t["name"])
    top = TopView(geo, ((view.xmin + view.xmax) / 2, (view.ymin + view.ymax) / 2))
    traces += _top_ground(terrain, ground, top, datum, coverage) + _top_traces(traces, top, path, amsl, agl)
    layout = _layout(_title(summary), traces, view, top, datum, _aspect(view, Z, path), geo is not None)
    return {"data": traces, "layout": layout}


def _title(summary: dict) -> str:
    """The page's title: what was flown, and on a second line whether it is flyable (and why not)."""
    f = summary.get("feasibility", {})
    status = "flyable" if f.get("feasible") else "NOT flyable: " + str(f.get("why_not", ""))
    if len(status) > 170:
        status = status[:169] + "\u2026"
    if summary.get("command") == "cover":
        ev = summary.get("evaluation", {})
        title = (f"cover on {summary.get('map', '')}: {summary.get('lanes', {}).get('count', 0)} lanes, "
                 f"coverage {ev.get('coverage_rate', 0):.3f}, CV {ev.get('deposition', {}).get('cv', 0):.2f}, "
                 f"{ev.get('flight_time_s', 0):.0f} s")
    else:
        title = (f"{summary.get('map', '')} - {summary.get('algorithm', '')}, seed {summary.get('seed', '')}: "
                 f"{summary.get('length_m', 0):.0f} m, objective {summary.get('objective', 0):.1f}")
    return f"{title[:160]}<br>{status}"


def _toggle(label: str, indices: list, shown: bool, x: float) -> dict:
    """A pair of buttons that show (``visible`` true) or hide (legend entry kept) ``indices``."""
    return dict(type="buttons", direction="right", x=x, y=1.045, xanchor="left", yanchor="bottom", showactive=True,
                active=0 if shown else 1, pad=dict(r=2, t=0, b=0, l=0), font=dict(size=11),
                buttons=[dict(label=f"{label} on", method="restyle", args=[{"visible": True}, indices]),
                         dict(label="off", method="restyle", args=[{"visible": "legendonly"}, indices])])


def _colour_axis(colorscale, title: str, y: float, **extra) -> dict:
    return dict(colorscale=colorscale, **extra,
                colorbar=dict(title=dict(text=title, side="right"), x=1.0, xanchor="left", y=y, yanchor="middle",
                              len=0.3, thickness=14))


def _layout(title, traces, view, top, datum, aspect, georeferenced: bool) -> dict:
    """The page's layout: the 3D scene and the top view side by side, both framed on ``view``."""
    named = [t["name"] for t in traces]
    menus = []
    if "coverage layer" in named:
        menus.append(_toggle("coverage layer", [i for i, n in enumerate(named) if n == "coverage layer"], True, 0.0))
    menus.append(_toggle("waypoints", [i for i, n in enumerate(named) if n == "waypoints"], False,
                         0.18 if menus else 0.0))
    h0, h1, v0, v1 = top.box(view)
    cmax = max([2.0] + [float(np.nanmax(t["surfacecolor"])) for t in traces if t["name"] == "coverage layer"
                        and t["type"] == "surface"])
    zaxis = f"z (m; 0 = {datum:g} m AMSL)" if datum else "z (m)"
    heading = dict(xref="paper", yref="paper", y=1.0, yanchor="bottom", showarrow=False, font=dict(size=12))
    axis = dict(showgrid=False, zeroline=False, ticks="outside", constrain="domain",
                **(dict(tickformat=".4f") if georeferenced else {}))
    return dict(
        title=dict(text=title, font=dict(size=13), x=0.02, xanchor="left", y=0.975, yanchor="top"),
        updatemenus=menus,
        annotations=[dict(heading, x=sum(SCENE_X) / 2, text="3D view (drag to turn, scroll to zoom)"),
                     dict(heading, x=sum(TOP_X) / 2, text="top view (hillshaded ground; drag to zoom)")],
        scene=dict(domain=dict(x=list(SCENE_X), y=[0.0, 1.0]), aspectmode="manual", aspectratio=aspect,
                   # ".0f": a projected CRS's 2,760,750 m, not plotly's "2.76075M"
                   xaxis=dict(title=dict(text="x east (m)"), range=[view.xmin, view.xmax], tickformat=".0f"),
                   yaxis=dict(title=dict(text="y north (m)"), range=[view.ymin, view.ymax], tickformat=".0f"),
                   zaxis=dict(title=dict(text=zaxis), nticks=5)),
        xaxis=dict(axis, domain=list(TOP_X), range=[h0, h1], title=dict(text=top.titles[0])),
        # a metre as long on the screen north as east
        yaxis=dict(axis, domain=[0.0, 1.0], range=[v0, v1], title=dict(text=top.titles[1]), scaleanchor="x",
                   scaleratio=top.per_v / top.per_h),
        coloraxis=_colour_axis(TERRAIN_COLOURS, f"ground elevation ({top.unit})", 0.83),
        coloraxis2=_colour_axis("Plasma", "path height above ground (m)", 0.5),
        coloraxis3=_colour_axis("Viridis", "spray count (passes)", 0.17, cmin=0.0, cmax=cmax),
        legend=dict(orientation="h", x=0.0, y=-0.07, yanchor="top", font=dict(size=11)),
        margin=dict(l=10, r=10, t=120, b=10), height=820, plot_bgcolor="white")


def _aspect(b: Bounds, Z, path) -> dict:
    """The 3D scene's proportions: ``b``'s, its height at least a quarter of its larger side."""
    width, depth = b.xmax - b.xmin, b.ymax - b.ymin
    height = max(float(np.nanmax(path[:, 2])), float(np.max(Z))) - float(np.min(Z))
    side = max(width, depth)
    return dict(x=width / side, y=depth / side, z=max(0.25, min(1.0, 2.0 * height / side)))


def mission_html(fig: dict) -> str:
    """The figure as one self-contained HTML page (plotly's JavaScript inlined, no network).

    The figure is a plain ``{"data", "layout"}`` dict written without plotly's
    validators (which cost more than the rest of the page)."""
    pio = _plotly()
    html = pio.to_html(fig, include_plotlyjs=True, full_html=True, div_id="mission", validate=False,
                       config={"displaylogo": False, "responsive": True}, post_script=_NO_WEBGL_SCRIPT)
    return html.replace("<head>", "<head><title>agrifly mission</title>", 1)


def plan_mission_html(result, kept=None, summary: dict | None = None, mission=None) -> str:
    """``mission.html`` of a :class:`~agrifly.planning.result.PlanResult` (``summary``: its
    ``summary()`` if already built; ``mission``: what its files fly, :func:`~agrifly.io.missionlines.mission_file_lines`)."""
    report, (grid, counts, _, _) = result.irrigation_grids
    fig = mission_figure(result.path, result.agl, result.terrain, summary or result.summary(), geo=result.geo,
                         waypoints=kept, coverage=(grid, counts), mission=mission)
    return mission_html(fig)


def cover_mission_html(result, waypoints=None, summary: dict | None = None, mission=None) -> str:
    """``mission.html`` of a :class:`~agrifly.mission.result.CoverResult` (``waypoints``: the
    indices kept as mission waypoints; ``summary``: its ``summary()`` if already built;
    ``mission``: what its files fly, :func:`~agrifly.io.missionlines.mission_file_lines`)."""
    grid, counts, _, _ = result.grids
    fig = mission_figure(result.path, result.agl, result.terrain, summary or result.summary(), geo=result.geo,
                         waypoints=waypoints, coverage=(grid, counts), spray=result.spray, phase=result.phase,
                         outlines=result.field.rings(), lanes=[(lane.a, lane.b) for lane in result.lanes],
                         mission=mission)
    return mission_html(fig)


def cover_view(path, agl, terrain, summary: dict, geo, phase, spray, mission=None, waypoints=None) -> dict:
    """The figure of a cover run from its files (:func:`agrifly.io.rundir.view_run`): phases and
    sprayer from ``path.csv``, the field and lanes from ``summary.json``, the coverage recounted
    from the sprayed runs; ``mission``: what its mission files fly (:func:`~agrifly.io.missionlines.mission_file_lines`);
    ``waypoints``: the samples their waypoints stand on (default every 1 m thinned sample)."""
    ev = summary.get("evaluation", {})
    g = ev.get("grid", {}).get("bounds_m")
    coverage = None
    if g:
        grid = CoverageGrid(Bounds(g[0], g[2], g[1], g[3]), ev.get("cell_m", 1.0))
        a, b = spray_runs(path, spray, phase)
        ac = summary.get("aircraft", {})
        counts, _ = straight_passes(grid, a, b, ev.get("counted_width_m", 20.0),
                                    ac.get("swath_m", 20.0), flow_lpm=1.0, airspeed_mps=1.0)
        coverage = (grid, counts)
    field = summary.get("field", {})
    lanes = summary.get("lanes", {}).get("ends_m")
    waypoints = thin(path, 1.0) if waypoints is None else waypoints
    return mission_figure(path, agl, terrain, summary, geo=geo, waypoints=waypoints, coverage=coverage,
                          spray=spray, phase=phase, outlines=[np.asarray(r) for r in field.get("rings_m", [])],
                          lanes=lanes, mission=mission)
