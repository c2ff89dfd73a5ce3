"""What a path must keep clear of besides the ground itself: no-fly zones, wires, masts, coarse cells.

* polygons are no-fly zones: the path keeps ``margin`` metres outside them horizontally;
* wires or fences run between poles at their vertices: a path segment passing within
  ``margin`` of one (horizontally) must be at least ``margin`` above the line joining the
  pole tops (conservative: a real wire sags below it);
* masts, trees or poles (a point, a height and a radius): a segment passing within
  ``radius + margin`` must be ``margin`` above the top;
* the cell maxima of a coarse DEM (:class:`~agrifly.flight.margin.CellMaxima`): kept the
  whole safety margin (the ``clearance_m`` the queries are given) below the path.

Every query is vectorised over sampled paths ``(..., M)`` and tests the *segments*
between samples, so a thin obstacle cannot slip between two samples.  The files these come
from are read by :mod:`agrifly.io.geofiles`.
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field

import numpy as np

from ..errors import AgriflyInputError, require_finite
from ..terrain.base import height_clamped
from ..terrain.geo import latlon_text
from .geometry import densify_linear

#: Pieces (m) the first and last segment of a sampled track are read in over a coarse DEM's cell maxima.
#: A segment's cells are read as the bounding boxes of cell-long pieces widened by the cross-track reach
#: (:meth:`~agrifly.flight.margin.CellMaxima.over_segments`), which may take in a cell the segment never
#: comes within the reach of, and hold both its samples to it.  Elsewhere the profile rises over that
#: excess; next to an end pinned to the mission's altitude it cannot: on the aerosonde's Jacksboro
#: mission 9 of ``benchmarks/simulate.py`` the start (60 m up) was held to a cell 23 m higher that the
#: first 25 m segment's box touched, so that no profile left the start ("9.6 m higher"), though no
#: point of the segment has that cell within its 14 m reach.  Short pieces' boxes hug the segment, and
#: never see less than it crosses or passes within the reach of.  Applied to every sampled track's first
#: and last segment alike (a raster row's too): cheap, and nowhere less safe.
END_PIECE_M = 2.0


def _point_segment_distance(px, py, ax, ay, bx, by):
    """Distance of points ``(N,)`` to segments ``(S,)``: ``(N, S)``."""
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = ((px[:, None] - ax) * dx + (py[:, None] - ay) * dy) / np.where(l2 > 0, l2, 1.0)
    t = np.clip(np.where(l2 > 0, t, 0.0), 0.0, 1.0)
    return np.hypot(px[:, None] - (ax + t * dx), py[:, None] - (ay + t * dy))


def _segments_cross(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y):
    """Whether segments p (N,) and q (S,) properly intersect: ``(N, S)`` bool."""
    def orient(ax, ay, bx, by, cx, cy):
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)

    d1 = orient(q0x, q0y, q1x, q1y, p0x[:, None], p0y[:, None])
    d2 = orient(q0x, q0y, q1x, q1y, p1x[:, None], p1y[:, None])
    d3 = orient(p0x[:, None], p0y[:, None], p1x[:, None], p1y[:, None], q0x, q0y)
    d4 = orient(p0x[:, None], p0y[:, None], p1x[:, None], p1y[:, None], q1x, q1y)
    return (d1 * d2 <= 0) & (d3 * d4 <= 0)


def _segment_segment_distance(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y):
    """Distance between segments p (N,) and q (S,): ``(N, S)``."""
    d = np.minimum.reduce([
        _point_segment_distance(p0x, p0y, q0x, q0y, q1x, q1y),
        _point_segment_distance(p1x, p1y, q0x, q0y, q1x, q1y),
        _point_segment_distance(q0x, q0y, p0x, p0y, p1x, p1y).T if len(q0x) else np.zeros((len(p0x), 0)),
        _point_segment_distance(q1x, q1y, p0x, p0y, p1x, p1y).T if len(q0x) else np.zeros((len(p0x), 0)),
    ])
    return np.where(_segments_cross(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y), 0.0, d)


@dataclass(frozen=True)
class Zone:
    name: str
    rings: tuple  # (K, 2) arrays, closed; the first the exterior
    geometry: object = None


@dataclass(frozen=True)
class Wire:
    name: str
    vertices: np.ndarray  # (K, 2) pole positions
    height_m: float
    tops: np.ndarray  # (K,) pole-top altitudes (m, the terrain's datum)


@dataclass(frozen=True)
class Mast:
    name: str
    xy: np.ndarray
    height_m: float
    radius_m: float
    top: float


@dataclass(frozen=True)
class Hazards:
    """Everything a path must keep clear of besides the ground itself.

    Parameters
    ----------
    zones, wires, masts : tuples of Zone, Wire, Mast
    margin_m : float
        Obstacle margin (m): outside zones, above wires and masts.
    high_ground : CellMaxima, optional
        The cell maximum surface of a coarse DEM; kept the whole safety margin below the path
        (the ``clearance_m`` each query is given).
    ignored : tuple of str
        Names of the features read that lie wholly outside the terrain (reported, not used).
    """

    zones: tuple = ()
    wires: tuple = ()
    masts: tuple = ()
    margin_m: float = 5.0
    high_ground: object = None
    ignored: tuple = ()
    _edges: np.ndarray = field(init=False, repr=False, default=None)
    _zone_of_edge: np.ndarray = field(init=False, repr=False, default=None)
    _wire_segs: np.ndarray = field(init=False, repr=False, default=None)
    _last: tuple = field(init=False, repr=False, compare=False, default=None)  # x, y, clearance, required, ends

    def __post_init__(self):
        m = float(require_finite("obstacle margin", self.margin_m))
        if m < 0:
            raise AgriflyInputError(f"the obstacle margin must be >= 0 m, got {m:g}")
        edges, owner = [], []
        for k, z in enumerate(self.zones):
            for ring in z.rings:
                r = np.asarray(ring, float)
                edges.append(np.stack([r[:-1], r[1:]], axis=1))
                owner.append(np.full(len(r) - 1, k))
        object.__setattr__(self, "_edges", np.concatenate(edges) if edges else np.zeros((0, 2, 2)))
        object.__setattr__(self, "_zone_of_edge", np.concatenate(owner) if owner else np.zeros(0, int))
        segs = []  # x0, y0, x1, y1, top0, top1, wire index
        for k, w in enumerate(self.wires):
            v, t = np.asarray(w.vertices, float), np.asarray(w.tops, float)
            for i in range(len(v) - 1):
                segs.append([v[i, 0], v[i, 1], v[i + 1, 0], v[i + 1, 1], t[i], t[i + 1], k])
        object.__setattr__(self, "_wire_segs", np.array(segs, float).reshape(-1, 7))

    @property
    def empty(self) -> bool:
        return not (self.zones or self.wires or self.masts) and self.high_ground is None

    # ---- queries on points and sampled paths

    def zone_signed_distance(self, x, y) -> np.ndarray:
        """Horizontal distance (m) of points to the nearest no-fly zone, negative inside one: shape of ``x``."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        if not self.zones:
            return np.full(x.shape, np.inf)
        px, py = x.reshape(-1), y.reshape(-1)
        e = self._edges
        d = _point_segment_distance(px, py, e[:, 0, 0], e[:, 0, 1], e[:, 1, 0], e[:, 1, 1])
        # even-odd rule per zone (holes included)
        ay, by = e[:, 0, 1], e[:, 1, 1]
        crosses = (ay > py[:, None]) != (by > py[:, None])
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = e[:, 0, 0] + (py[:, None] - ay) * (e[:, 1, 0] - e[:, 0, 0]) / (by - ay)
        hit = crosses & (px[:, None] < x_at)
        out = np.full(px.shape, np.inf)
        for k in range(len(self.zones)):
            cols = self._zone_of_edge == k
            inside = (np.count_nonzero(hit[:, cols], axis=1) % 2) == 1
            dk = d[:, cols].min(axis=1)
            out = np.minimum(out, np.where(inside, -dk, dk))
        return out.reshape(x.shape)

    def zone_depth(self, x, y) -> np.ndarray:
        """How far (m) points lie inside a zone's margin (0 outside it): shape of ``x``."""
        if not self.zones:
            return np.zeros(np.shape(x))
        return np.maximum(self.margin_m - self.zone_signed_distance(x, y), 0.0)

    def required(self, x, y, clearance_m: float) -> np.ndarray:
        """Lowest altitude (m) each sample of paths ``(..., M)`` must keep for wires, masts
        and the cell maximum surface, ``clearance_m`` (the safety margin) above the latter
        (``-inf`` where none applies).

        A segment near a wire or mast puts the requirement on both its samples, so that
        the straight segment between them clears it.  The first and last segments are read in
        pieces (:meth:`end_pieces`)."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        last = self._recall(x, y)
        if last is not None and last[2] == clearance_m:
            return last[3].reshape(x.shape).copy()
        req = np.full(x.shape, -np.inf)
        ends = None
        if self.high_ground is not None:
            req = np.maximum(req, height_clamped(self.high_ground, x, y) + clearance_m)
            if x.shape[-1] >= 2:  # the cells a segment crosses between its samples: on both its samples
                seg, ends = self._segments_and_ends(x, y)
                seg = seg + clearance_m
                for i, (_, top) in zip((0, x.shape[-1] - 2), ends):
                    seg[..., i] = np.max(top, axis=-1) + clearance_m
                req[..., :-1] = np.maximum(req[..., :-1], seg)
                req[..., 1:] = np.maximum(req[..., 1:], seg)
        if (self.wires or self.masts) and x.shape[-1] >= 2:
            seg_req = self._segment_requirements(x, y)
            req[..., :-1] = np.maximum(req[..., :-1], seg_req)
            req[..., 1:] = np.maximum(req[..., 1:], seg_req)
        object.__setattr__(self, "_last", (x.copy(), y.copy(), clearance_m, req.copy(), ends))
        return req

    def end_pieces(self, x, y) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """The first and the last segment of tracks ``(..., M)``, ``M >= 2``, each cut into pieces of at most
        :data:`END_PIECE_M`: ``((t, top), (t, top))``, where each piece begins along the segment's direction,
        as a share of it ``(K,)``, and the highest node of every coarse cell it may cross or pass within the
        reach of (:meth:`~agrifly.flight.margin.CellMaxima.over_segments`) ``(..., K)``.  Needs the cell
        maxima (``high_ground``); those :meth:`required` read for the same tracks."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        last = self._recall(x, y)
        if last is not None and last[4] is not None:
            return tuple((t, top.reshape(x.shape[:-1] + top.shape[-1:])) for t, top in last[4])
        return self._segments_and_ends(x, y)[1]

    def _recall(self, x, y):
        """The last query's record if it asked of the same tracks (a search asks twice of each population:
        for its floor, then for its check; row-wise, so the same tracks under other leading axes count)."""
        last = self._last
        if (last is not None and x.ndim and last[0].size == x.size and last[0].shape[-1] == x.shape[-1]
                and np.array_equal(last[0].reshape(x.shape), x) and np.array_equal(last[1].reshape(y.shape), y)):
            return last
        return None

    def _segments_and_ends(self, x, y):
        """The cells every segment crosses (``(..., M - 1)``) and :meth:`end_pieces`, read at once."""
        cut = [self._end_piece_xy(x, y, i) for i in sorted({0, x.shape[-1] - 2})]  # one segment: one end piece read
        seg, *tops = self.high_ground.over_segment_groups([(x, y)] + [(xs, ys) for _, xs, ys in cut])
        ends = tuple((t[:-1], top) for (t, _, _), top in zip(cut, tops))
        return seg, ends if len(ends) == 2 else ends * 2

    def __getstate__(self):  # the last query is not part of the hazards
        return {k: v for k, v in self.__dict__.items() if k != "_last"}

    @staticmethod
    def _end_piece_xy(x, y, i: int):
        """``(t, xs, ys)``: the shares ``(K + 1,)`` and the points ``(..., K + 1)`` cutting segment ``i`` into
        pieces of at most :data:`END_PIECE_M`."""
        length = float(np.max(np.hypot(x[..., i + 1] - x[..., i], y[..., i + 1] - y[..., i]), initial=0.0))
        t = np.linspace(0.0, 1.0, max(1, int(np.ceil(length / END_PIECE_M))) + 1)
        xs = x[..., i, None] + t * (x[..., i + 1, None] - x[..., i, None])
        ys = y[..., i, None] + t * (y[..., i + 1, None] - y[..., i, None])
        return t, xs, ys

    def _segment_requirements(self, x, y) -> np.ndarray:
        """``(..., M-1)``: the altitude each path segment must keep over wires and masts."""
        lead = x.shape[:-1]
        p0x, p0y = x[..., :-1].reshape(-1), y[..., :-1].reshape(-1)
        p1x, p1y = x[..., 1:].reshape(-1), y[..., 1:].reshape(-1)
        out = np.full(p0x.shape, -np.inf)
        m = self.margin_m
        if len(self._wire_segs):
            w = self._wire_segs
            d = _segment_segment_distance(p0x, p0y, p1x, p1y, w[:, 0], w[:, 1], w[:, 2], w[:, 3])
            top = np.maximum(w[:, 4], w[:, 5]) + m  # the higher pole top: a conservative wire height
            out = np.maximum(out, np.max(np.where(d <= m, top, -np.inf), axis=1))
        if self.masts:
            c = np.array([mm.xy for mm in self.masts], float)
            r = np.array([mm.radius_m for mm in self.masts], float)
            top = np.array([mm.top for mm in self.masts], float) + m
            d = _point_segment_distance(c[:, 0], c[:, 1], p0x, p0y, p1x, p1y).T  # (N, K)
            out = np.maximum(out, np.max(np.where(d <= r + m, top, -np.inf), axis=1))
        return out.reshape(lead + (x.shape[-1] - 1,))

    def violation(self, x, y, z, clearance_m: float) -> np.ndarray:
        """``(...)``: sum over samples of the depth inside zone margins plus the shortfall
        below the wires', masts' and cell maxima's required altitudes (m)."""
        v = np.sum(self.zone_depth(x, y), axis=-1)
        req = self.required(x, y, clearance_m)
        return v + np.sum(np.maximum(req - np.asarray(z, float), 0.0), axis=-1)

    # ---- reports

    def report(self, path: np.ndarray, clearance_m: float) -> list[dict]:
        """One entry per obstacle (and the cell maximum surface, ``clearance_m`` below the path):
        how close the path comes, and ok.

        The path is densified to 1 m horizontally first, so the figures hold between
        samples too.
        """
        p = densify_linear(np.asarray(path, float), 1.0)
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        out = []
        m = self.margin_m
        for k, zone in enumerate(self.zones):
            sub = Hazards(zones=(zone,), margin_m=m)
            d = sub.zone_signed_distance(x, y)
            i = int(np.argmin(d))
            out.append({"kind": "no-fly zone", "name": zone.name, "ok": bool(d[i] >= m - 1e-9),
                        "closest_m": float(d[i]), "needed_m": m, "at": [float(x[i]), float(y[i])]})
        for k, wire in enumerate(self.wires):
            sub = Hazards(wires=(wire,), margin_m=m)
            seg = sub._segment_requirements(x[None], y[None])[0]
            near = np.isfinite(seg)
            entry = {"kind": "wire", "name": wire.name, "height_m": wire.height_m, "needed_m": m}
            if near.any():
                above = np.minimum(z[:-1], z[1:]) - (seg - m)
                i = int(np.argmin(np.where(near, above, np.inf)))
                entry.update(ok=bool(above[i] >= m - 1e-9), above_m=float(above[i]), at=[float(x[i]), float(y[i])])
            else:
                entry.update(ok=True, above_m=None, at=None)
            out.append(entry)
        for mast in self.masts:
            sub = Hazards(masts=(mast,), margin_m=m)
            seg = sub._segment_requirements(x[None], y[None])[0]
            near = np.isfinite(seg)
            entry = {"kind": "mast", "name": mast.name, "height_m": mast.height_m, "radius_m": mast.radius_m,
                     "needed_m": m}
            if near.any():
                above = np.minimum(z[:-1], z[1:]) - (seg - m)
                i = int(np.argmin(np.where(near, above, np.inf)))
                entry.update(ok=bool(above[i] >= m - 1e-9), above_m=float(above[i]), at=[float(x[i]), float(y[i])])
            else:
                d = np.hypot(x - mast.xy[0], y - mast.xy[1])
                entry.update(ok=True, above_m=None, closest_m=float(d.min() - mast.radius_m), at=None)
            out.append(entry)
        if self.high_ground is not None:
            above = z - height_clamped(self.high_ground, x, y)
            i = int(np.argmin(above))
            out.append({"kind": "cell maxima", "name": "highest ground of the DEM's coarse cells",
                        "ok": bool(above[i] >= clearance_m - 1e-9), "above_m": float(above[i]),
                        "needed_m": clearance_m, "at": [float(x[i]), float(y[i])]})
        return out

    @staticmethod
    def worst(reports: list[list[dict]]) -> list[dict]:
        """One :meth:`report` of several paths (a cover's sorties) flown past the same hazards: for each,
        the closest approach of any (the least height above it where one passed over it, else the least
        distance from it), and ok only where every path kept it."""
        def margin(e):
            return (0 if e.get("above_m") is not None else 1,
                    e["above_m"] if e.get("above_m") is not None else e.get("closest_m", math.inf))
        out = []
        for entries in zip(*reports):
            worst = min(entries, key=margin)
            out.append({**worst, "ok": all(e["ok"] for e in entries)})
        return out

    def to_dict(self) -> dict:
        used = len(self.zones) + len(self.wires) + len(self.masts)
        return {"margin_m": self.margin_m, "features": {"read": used + len(self.ignored), "used": used,
                                                        "ignored": list(self.ignored)},
                "zones": [z.name for z in self.zones], "wires": [w.name for w in self.wires],
                "masts": [m.name for m in self.masts], "cell_maxima": self.high_ground is not None,
                "zone_rings_m": [[np.round(np.asarray(r), 3).tolist() for r in z.rings] for z in self.zones],
                "wire_vertices_m": [np.round(np.asarray(w.vertices), 3).tolist() for w in self.wires],
                "wire_tops_m": [np.round(np.asarray(w.tops), 3).tolist() for w in self.wires],
                "masts_m": [[float(m.xy[0]), float(m.xy[1]), m.height_m, m.radius_m, m.top] for m in self.masts]}


def where_text(x: float, y: float, geo=None) -> str:
    """``(x 12.0, y 34.0)``, with latitude and longitude when the terrain has a georeference."""
    return f"(x {x:.1f}, y {y:.1f}" + (f"; {latlon_text(geo, x, y)})" if geo is not None else ")")


def problems(report: list[dict], geo=None) -> list[str]:
    """Reasons, one per failing entry of :meth:`Hazards.report` (places also in degrees with ``geo``)."""
    out = []
    for e in report:
        if e["ok"]:
            continue
        at = f" at {where_text(*e['at'], geo)}" if e.get("at") else ""
        if e["kind"] == "no-fly zone":
            where = "enters" if e["closest_m"] < 0 else "passes"
            out.append(f"{where} no-fly zone {e['name']!r}: {e['closest_m']:.1f} m from its edge, "
                       f"{e['needed_m']:g} m needed outside{at}")
        elif e["kind"] == "cell maxima":
            out.append(f"only {e['above_m']:.1f} m above the highest ground of a coarse DEM cell, "
                       f"{e['needed_m']:g} m needed{at}")
        else:
            out.append(f"crosses {e['kind']} {e['name']!r} ({e['height_m']:g} m high) {e['above_m']:.1f} m above it, "
                       f"{e['needed_m']:g} m needed{at}")
    return out
