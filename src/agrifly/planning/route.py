"""Route search: a track that may wind and circle where the height demands it (hybrid A*).

The encodings of :mod:`.encoding` and :mod:`.helix` place a path by offsets across the
start-end line, so their tracks cannot double back: a route up a slope steeper than the
aircraft climbs, or down into a valley deeper than it can dive into over the distance, has no
answer there unless a circle at one of the helix stations fits.  This module searches tracks
directly over position, heading and altitude with **hybrid A*** (Dolgov, Thrun, Montemerlo &
Diebel, "Path planning for autonomous vehicles in unknown semi-structured environments",
IJRR 29(5), 2010): states are continuous, and a grid of bins keeps one state per bin.

* **Motion primitives** are those of the Dubins airplane (Owen, Beard & McLain, "Implementing
  Dubins airplane paths on fixed-wing UAVs", Handbook of UAVs, 2015): an arc of the curve radius
  ``R = 1.5 R_min`` (:data:`~agrifly.planning.encoding.CURVE_RADIUS_FACTOR`, the radius every
  derived track turns on) to the left or right through ``2 pi / HEADINGS``, or a straight piece of
  the same length ``l = 2 pi R / HEADINGS``; each at the climb limit, level or at the dive limit
  (both less the derivation's :data:`~agrifly.flight.vertical.GRADIENT_MARGIN_DEG` and
  :data:`ROUTE_GRADIENT_MARGIN_DEG` more, so that the profile derived afterwards has room).
  A sequence of arcs is a circle, a sequence of climbing arcs a helix: the search circles or winds
  wherever the terrain lets it.
* **Bins**: ``l / 2`` in x and y, one per heading, and :func:`_bin_height` in height above the
  floor.  A state is dropped when its bin holds one reached by a shorter track.
* **Corridor** (:class:`Corridor`): the floor (the margin over the ground and the hazards,
  :func:`~agrifly.flight.vertical.margin_floor`) and the ceiling (``max_agl_m`` over the ground)
  on a raster, widened to the worst value within one raster step (so that a state checked at a
  raster node holds between nodes); no-fly zones and their margin, and the edge of the terrain
  read, are walls.  Every sample of a primitive (spaced one raster step) lies between them.
* **The ends** (:func:`_end_masks`): a mission's end point may lie only just above its margin,
  where the corridor's widening closes, or on the terrain's edge; the first primitive out of the
  start and the last primitive's length into the end (a line at the dive or the climb limit) are
  therefore checked exactly instead (samples 1 m apart against the checks' own margin; in a second
  search, ``end_slack_m``, :data:`ROUTE_SLACK_M` inside it), once per heading before the search.
* **Goal**: from each state expanded within :data:`GOAL_REACH_FACTOR` ``x R`` of the end, the
  Dubins connection with a free final heading (an arc, then a straight line of at least one
  primitive to the end point, either way round) is tried, its altitudes propagated as the
  interval every profile within the limits can reach (:func:`.lattice._tail_py`); the first whose interval
  holds the start of a certified line into the end ends the search.
* **Cost** is horizontal length, turns weighted by ``1 + TURN_COST`` so that among equal lengths
  the straighter track wins; the heuristic is the larger of the distance to the end and the
  horizontal distance the height difference needs at the limit, weighted by :data:`WEIGHT`.

The state space is widest where nothing bounds the height: in open sky (a ceiling far above
the ground) every depth of a climb is a new altitude bin, and a climb of hundreds of metres over
a short distance can exhaust :data:`MAX_EXPANSIONS`; the helical encoding (:mod:`.helix`), tried
first, answers that case.  Under the 120 m ceilings of spraying missions the band is narrow and a
search expands 10^2-10^6 states (0.1-3 s on the Jacksboro missions of ``benchmarks/ompl_peer.py``).

The search returns a track only (:class:`Route`): its altitudes are derived by the one flyable
profile (:func:`~agrifly.flight.vertical.flyable_profile`) and checked by every check, as any
other path's, by :class:`RouteEncoding`, whose decision vector is the wanted heights above ground
at ``n_nodes`` stations along the route.  The kernel (:mod:`.lattice`) is compiled by numba (a dependency; loaded
on first use), with the same code run by Python when numba is missing.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import AgriflyInputError
from ..flight.aircraft import FixedWing
from ..flight.geometry import compass_deg
from ..flight.vertical import margin_floor
from ..terrain.base import Terrain, height_clamped
from .encoding import CURVE_RADIUS_FACTOR, TerrainFollowingEncoding, apply_basis
from .lattice import HEADINGS, kernel

METHOD = "hybrid A* over position, heading and altitude (agrifly.planning.route)"
#: The climb and dive limits the search flies, below the aircraft's by this much more than the
#: derivation's own margin, so that the profile derived over the track finds room (deg).
ROUTE_GRADIENT_MARGIN_DEG = 0.25
#: Metres kept above the floor and below the ceiling by every checked state, besides the raster's widening.
ROUTE_SLACK_M = 2.0
#: Weight of the heuristic (> 1 trades optimality, at most that factor, for fewer expansions).
WEIGHT = 1.5
#: Added cost of a turning primitive, as a share of its length.
TURN_COST = 0.05
#: The goal connection is tried from states within this many curve radii of the end ...
GOAL_REACH_FACTOR = 8.0
#: ... or within this distance (m), if farther.
GOAL_REACH_MIN_M = 1500.0
#: States expanded before the search gives up (a search of the default missions expands 10^3-10^5; the
#: J-3 Cub's steep mission 4 of ``benchmarks/ompl_peer.py`` finds its 11.6 km route after 3.65 million,
#: 23 s; the arrays are sized by it, at most 62 bytes a state, paged in as used).
MAX_EXPANSIONS = 4_000_000
#: States a plan's first route search expands at most (about two seconds; the Jacksboro missions of
#: ``benchmarks/ompl_peer.py`` need up to 0.7 million), before it tries helices at stations, which
#: answer in open sky, where this search's state space is widest (module docstring).
FIRST_EXPANSIONS = 750_000
#: A flyable plan longer than this many times :func:`least_length_m`, and by more than a full circle
#: of the curve radius, is planned along a searched route too, and the shorter kept: a detour that
#: long is the offset encodings' (whose tracks cannot double back), not the terrain's.  The default
#: plans of map1-map3 fly 1.12-1.27 times it (30 seeds measured), and short missions (a cover's
#: transits) fly less than a circle more: neither is searched again.
DETOUR_FACTOR = 1.4
#: States a search expands per second, at the least (0.3-0.7 million measured on the Jacksboro
#: missions, 2-core x86_64): a plan's time limit caps the expansions at this rate.
EXPANSIONS_PER_SECOND = 300_000
#: Raster nodes of the corridor at most (the raster step grows on large windows).
MAX_RASTER_NODES = 400_000
#: Bins at most (their x-y size grows on large windows).
MAX_BINS = 60_000_000


def worst_of_neighbours(a: np.ndarray, pick) -> np.ndarray:
    """Each node's worst value within one step, ``pick`` (``np.maximum`` or ``np.minimum``) of the 3 x 3
    nodes around it, the edges repeated: ``(ny, nx) -> (ny, nx)``.

    SciPy's ``ndimage.maximum_filter(a, size=3, mode="nearest")`` (and ``minimum_filter``), the same
    values (a maximum is exact; tested against it), without importing ``scipy.ndimage``, which cost a
    route search in a fresh process 0.1 s of about 1 s (issue 26).
    """
    padded = np.pad(a, 1, mode="edge")
    ny, nx = a.shape
    rows = pick(pick(padded[:, :nx], padded[:, 1:nx + 1]), padded[:, 2:])  # along x, then along y
    return pick(pick(rows[:ny], rows[1:ny + 1]), rows[2:])


@dataclass(frozen=True)
class Corridor:
    """The floor and ceiling a track's states must lie between, on a raster.

    Attributes
    ----------
    x0, y0 : float
        Position of raster node ``[0, 0]`` (m).
    step : float
        Raster step (m).
    floor, ceiling : ndarray, shape (ny, nx)
        Lowest and highest altitude (m) at each node, each the worst within one step of it;
        ``+inf`` / ``-inf`` at walls (no-fly zones with their margin and a step).  Beyond the
        outermost nodes (the terrain read, less what a last step does not reach) is a wall too.
    """

    x0: float
    y0: float
    step: float
    floor: np.ndarray
    ceiling: np.ndarray

    @classmethod
    def of(cls, terrain: Terrain, aircraft: FixedWing, hazards=None, step: float = 15.0) -> "Corridor":
        """The corridor over ``terrain`` for ``aircraft`` (its ``min_clearance_m`` the whole margin)."""
        b = terrain.bounds
        area = (b.xmax - b.xmin) * (b.ymax - b.ymin)
        step = max(float(step), math.sqrt(area / MAX_RASTER_NODES))
        xs = np.arange(b.xmin, b.xmax + 1e-9, step)
        ys = np.arange(b.ymin, b.ymax + 1e-9, step)
        gx, gy = np.meshgrid(xs, ys)
        ground = height_clamped(terrain, gx, gy)
        floor = margin_floor(gx, gy, ground, aircraft.min_clearance_m, hazards)
        ceiling = ground + aircraft.max_agl_m
        # each node's value the worst within one step: a state checked at its nearest node holds
        # wherever it lies in that node's cell (the ground is bilinear between far coarser DEM nodes)
        floor = worst_of_neighbours(floor, np.maximum) + ROUTE_SLACK_M
        ceiling = worst_of_neighbours(ceiling, np.minimum) - ROUTE_SLACK_M
        if hazards is not None and getattr(hazards, "zones", ()):
            wall = hazards.zone_signed_distance(gx, gy) < hazards.margin_m + step
            floor[wall], ceiling[wall] = np.inf, -np.inf
        return cls(float(xs[0]), float(ys[0]), step, floor, ceiling)


@dataclass(frozen=True)
class Route:
    """A track found by :func:`find_route`: arcs and straights of equal length, then a Dubins tail.

    Attributes
    ----------
    start : ndarray, shape (2,)
        Horizontal start (m).
    heading0 : float
        Heading at the start (rad, counter-clockwise from +x).
    radius_m, piece_m : float
        Curve radius of the arcs and length of every primitive (m).
    turns : ndarray of int, shape (K,)
        Each primitive's turn: +1 left, -1 right, 0 straight.
    tail_turn : int
        Direction of the tail's arc (+1 left, -1 right).
    tail_arc_rad, tail_straight_m : float
        Angle of the tail's arc and length of its straight (m), which ends at the end point.
    expansions : int
        States the search expanded.
    seconds : float
        Wall time of the search (s), the corridor included.
    backwards : bool
        The track was searched from the mission's end back to its start (an arrival heading asked,
        :func:`search_route`'s ``end_heading``): ``start`` and ``heading0`` are then the end's and the
        reverse of the arrival heading, and the track is flown the other way, :meth:`sample` running
        from the tail's end to ``start``.
    """

    start: np.ndarray
    heading0: float
    radius_m: float
    piece_m: float
    turns: np.ndarray
    tail_turn: int
    tail_arc_rad: float
    tail_straight_m: float
    expansions: int
    seconds: float
    backwards: bool = False

    @property
    def length_m(self) -> float:
        """Horizontal length of the track (m)."""
        return self.piece_m * len(self.turns) + self.radius_m * self.tail_arc_rad + self.tail_straight_m

    @property
    def turning_deg(self) -> float:
        """Turning of every arc, left and right alike (deg)."""
        per = 360.0 / HEADINGS
        return float(per * np.count_nonzero(self.turns) + math.degrees(self.tail_arc_rad))

    @property
    def net_turns(self) -> float:
        """Left turning less right turning, in full turns (a circle to climb counts one), as flown."""
        per = 1.0 / HEADINGS
        net = float(per * np.sum(self.turns) + self.tail_turn * self.tail_arc_rad / (2.0 * math.pi))
        return -net if self.backwards else net  # a left turn flown the other way is a right one

    def _pieces(self):
        """``(x, y, heading, turn, length)`` of each piece in order: primitives, the tail's arc, its straight."""
        x, y, phi = float(self.start[0]), float(self.start[1]), float(self.heading0)
        out = []
        for t in self.turns:
            out.append((x, y, phi, int(t), self.piece_m))
            x, y, phi = _advance(x, y, phi, int(t), self.piece_m, self.radius_m)
        out.append((x, y, phi, self.tail_turn, self.radius_m * self.tail_arc_rad))
        x, y, phi = _advance(x, y, phi, self.tail_turn, self.radius_m * self.tail_arc_rad, self.radius_m)
        out.append((x, y, phi, 0, self.tail_straight_m))
        return out

    def sample(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``x, y`` (each ``(n,)``) at ``n`` equal steps of horizontal length along the track as flown,
        from the mission's start to its end (the search's start to the tail's end, or the reverse for
        a track searched :attr:`backwards`)."""
        pieces = self._pieces()
        lengths = np.array([p[4] for p in pieces])
        ends = np.cumsum(lengths)
        s = np.linspace(0.0, float(ends[-1]), int(n))
        which = np.minimum(np.searchsorted(ends, s, side="right"), len(pieces) - 1)
        x, y = np.empty(s.size), np.empty(s.size)
        for k, (px, py, phi, t, _) in enumerate(pieces):
            sel = which == k
            if np.any(sel):
                x[sel], y[sel], _h = _advance(px, py, phi, t, s[sel] - (ends[k] - lengths[k]), self.radius_m)
        return (x[::-1].copy(), y[::-1].copy()) if self.backwards else (x, y)

    def to_dict(self) -> dict:
        return {"method": METHOD,
                "length_m": self.length_m, "turning_deg": self.turning_deg, "net_turns": self.net_turns,
                "curve_radius_m": self.radius_m, "expansions": self.expansions, "seconds": self.seconds}


def _advance(x, y, phi, t: int, s, radius: float):
    """Position and heading after ``s`` metres (float or array) from ``(x, y, phi)`` on an arc of
    ``radius`` turning ``t`` (+1 left, -1 right) or straight (``t = 0``)."""
    if t == 0:
        return x + s * np.cos(phi), y + s * np.sin(phi), phi + 0.0 * s
    cx, cy = x - t * radius * math.sin(phi), y + t * radius * math.cos(phi)
    psi = phi + t * np.asarray(s) / radius
    return cx + t * radius * np.sin(psi), cy - t * radius * np.cos(psi), psi


def _bin_height(piece_m: float, tan_c: float, tan_d: float) -> float:
    """Height bin (m): two thirds of the least height one primitive changes, at least 2 m."""
    return max(2.0, piece_m * min(tan_c, tan_d) / 1.5)


def _clear(terrain: Terrain, aircraft: FixedWing, hazards, x, y, z, slack=0.0) -> np.ndarray:
    """Whether each track of samples ``(..., M)`` (1 m apart) at altitudes ``z`` keeps the margin
    the checks measure (:func:`~agrifly.flight.vertical.margin_floor`) and the ceiling, ``slack``
    (m, per sample) inside both, inside the terrain and out of every no-fly zone's margin: ``(...)`` bool."""
    ground = height_clamped(terrain, x, y)
    tol = 1e-6  # an end point may lie exactly on the margin: the mission's own validation allows it
    ok = ((z - slack >= margin_floor(x, y, ground, aircraft.min_clearance_m, hazards) - tol)
          & (z + slack <= ground + aircraft.max_agl_m + tol))
    ok &= terrain.bounds.contains(x, y, tol=0.0)
    if hazards is not None and hazards.zones:
        ok &= hazards.zone_signed_distance(x, y) >= hazards.margin_m
    return np.all(ok, axis=-1)


def _end_masks(terrain, aircraft, hazards, start, end, radius, piece, tan_c, tan_d, slack_m=0.0, phi0=0.0):
    """The ways out of the start and into the end that keep the margin, checked on samples 1 m apart.

    The corridor's widening (a raster step each way, over coarse cells' maxima) closes around
    an end point that lies, as a mission's may, only just above its margin; near the ends the
    search therefore asks these exact masks instead.  ``slack_m``: kept inside the margin and the
    ceiling by every sample but the end point itself (:func:`search_route`'s ``end_slack_m``).  The
    lattice's headings are ``phi0 + 2 pi h / HEADINGS``.

    Returns
    -------
    start_ok : ndarray of bool, shape (HEADINGS, 3, 3)
        Whether the first primitive on each heading, turning right, straight or left, diving,
        level or climbing (indices ``turn + 1``, ``grade + 1``) keeps the margin from the start.
    end_ok : ndarray of bool, shape (2, 360)
        Whether a straight of one primitive's length arriving on each whole degree of heading
        keeps the margin and the ceiling descending into the end at the dive limit (row 0:
        ``end + s tan_d``, ``s`` metres back) or climbing into it at the climb limit (row 1:
        ``end - s tan_c``).  Both neighbouring degrees must pass as well, for the headings in between.
    """
    s = np.linspace(0.0, piece, int(math.ceil(piece)) + 1)
    room = np.where(s > 0.0, slack_m, 0.0)
    x0, y0 = float(start[0]), float(start[1])
    tracks = np.array([[_advance(x0, y0, phi0 + 2.0 * math.pi * h / HEADINGS, t, s, radius)[:2]
                        for t in (-1, 0, 1)] for h in range(HEADINGS)])  # (HEADINGS, 3 turns, 2, samples)
    x, y = (np.broadcast_to(tracks[:, :, None, k], (HEADINGS, 3, 3, s.size)) for k in (0, 1))
    z = start[2] + np.array([-tan_d, 0.0, tan_c])[:, None] * s  # (3 grades, samples)
    start_ok = _clear(terrain, aircraft, hazards, x, y, np.broadcast_to(z, x.shape), room)  # one pass over all 144
    a = np.radians(np.arange(360.0))[:, None]
    x, y = end[0] - s * np.cos(a), end[1] - s * np.sin(a)  # (360, samples): the arrival line, end first
    raw = np.stack([_clear(terrain, aircraft, hazards, x, y, end[2] + tan_d * s, room),
                    _clear(terrain, aircraft, hazards, x, y, end[2] - tan_c * s, room)])
    return start_ok, raw & np.roll(raw, 1, axis=1) & np.roll(raw, -1, axis=1)


#: A plan over a DEM read by default (:func:`~agrifly.flightplan.ends.room_for_ends`) that is not flyable
#: is planned again over a read this many times as far round the ends (:func:`~agrifly.planning.plan.plan`):
#: the route search's walls are the read's edges, and on the Jacksboro missions of ``benchmarks/simulate.py``
#: with the J-3 Cub (2.4 km read) four steep missions found a flyable route only over a 3.5 km read
#: (``docs/routes.md``).  Only on failure: over a wider read the search finds other routes, not always
#: better ones (one aerosonde mission flyable over its 1.3 km read was not over a 1.95 km one).
WIDER_READ_FACTOR = 1.5


def route_room_m(aircraft: FixedWing) -> float:
    """How far (m) around a mission's ends the terrain is read by default for the route search:
    :data:`GOAL_REACH_FACTOR` curve radii, the reach of its goal connection (which
    :func:`search_route` widens to :data:`GOAL_REACH_MIN_M`, the read not): 2.4 km for the J-3 Cub,
    1.3 km for the aerosonde preset (:func:`~agrifly.flightplan.ends.room_for_ends`).  A read
    narrower than the circles a route winds on walls the search in: with the default 1 km the J-3
    Cub's searches on three steep missions found no track that a read this wide holds."""
    return GOAL_REACH_FACTOR * (CURVE_RADIUS_FACTOR * aircraft.r_min_m)


def least_length_m(start, end, aircraft: FixedWing) -> float:
    """The least 3D length (m) of any path from ``start`` to ``end`` within the climb and dive limits:
    the horizontal distance, or the distance the height difference needs at the limit if longer,
    combined with the height difference."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    dz = float(end[2] - start[2])
    flat = float(np.hypot(*(end[:2] - start[:2])))
    need = dz / math.tan(aircraft.max_climb_rad) if dz > 0 else -dz / math.tan(aircraft.max_dive_rad)
    return math.hypot(max(flat, need), dz)


@dataclass(frozen=True)
class RouteSearch:
    """What one :func:`search_route` did.

    Attributes
    ----------
    route : Route or None
        The track found, or None.
    expansions : int
        States expanded.
    exhausted : bool
        No route found and no state left to expand: every track of the lattice (its primitives,
        bins and corridor) was tried.  False when the search stopped at ``max_expansions``.
    seconds : float
        Wall time (s).
    why : str
        Why none was found ("" when one was).
    end_heading, start_heading : float or None
        The heading the track was asked to arrive on, or to leave the start on (rad, counter-clockwise
        from +x), if any.
    """

    route: Route | None
    expansions: int
    exhausted: bool
    seconds: float
    why: str = ""
    end_heading: float | None = None
    start_heading: float | None = None

    def to_dict(self) -> dict:
        asked = {**({} if self.end_heading is None else {"end_heading_deg": compass_deg(self.end_heading)}),
                 **({} if self.start_heading is None else {"start_heading_deg": compass_deg(self.start_heading)})}
        if self.route is not None:
            return {"found": True, **self.route.to_dict(), **asked}
        return {"found": False, "method": METHOD, "expansions": self.expansions, "exhausted": self.exhausted,
                "seconds": self.seconds, "why": self.why, **asked}


def find_route(terrain: Terrain, start, end, aircraft: FixedWing, hazards=None, **options) -> Route | None:
    """The route of :func:`search_route`, or None."""
    return search_route(terrain, start, end, aircraft, hazards, **options).route


#: How far (deg) :func:`search_route` may arrive or leave off ``arrive_on`` or ``leave_on``: half the 5 deg the
#: ends' headings are tried at (``flightplan.replan.END_HEADINGS``), so that together they cover the arcs between.
ON_HEADING_DEG = 2.5


def search_route(terrain: Terrain, start, end, aircraft: FixedWing, hazards=None, *,
                 weight: float = WEIGHT, max_expansions: int = MAX_EXPANSIONS, end_slack_m: float = 0.0,
                 start_heading: float | None = None, end_heading: float | None = None,
                 leave_straight: bool = False, arrive_straight: bool = False,
                 arrive_on=None, leave_on=None) -> RouteSearch:
    """Search a track from ``start`` to ``end`` over which a profile within the aircraft's limits
    keeps the margin and the ceiling (module docstring).

    Parameters
    ----------
    terrain : Terrain
    start, end : array_like, shape (3,)
        ``(x, y, z)`` (m), z above the terrain datum.
    aircraft : FixedWing
        Its ``min_clearance_m`` is the whole margin (as :attr:`MissionSpec.flight_aircraft`'s),
        ``max_agl_m`` the ceiling, ``r_min_m`` and the climb and dive limits the motion's.
    hazards : agrifly.flight.hazards.Hazards, optional
        No-fly zones (walls), wires, masts and coarse cells' maxima (in the floor).
    end_slack_m : float
        Metres the first primitive out of the start and the line into the end keep inside the
        margin and the ceiling (but at the end points themselves), as the rest of the track keeps
        :data:`ROUTE_SLACK_M`.  0 (the first search) lets a track arrive along the margin itself,
        where the profile derived over it, which keeps
        :data:`~agrifly.flight.vertical.CLEARANCE_MARGIN_M` above it, may find no room;
        :func:`~agrifly.planning.plan.plan_batch` then searches again with :data:`ROUTE_SLACK_M`.
    start_heading : float, optional
        The heading (rad, counter-clockwise from +x) the track must leave the start on (an aircraft
        already flying, :func:`~agrifly.flightplan.returns.build_searched_return`); the lattice's
        headings are then turned to it.  Default: any of the lattice's :data:`HEADINGS`.
    end_heading : float, optional
        The heading (rad, counter-clockwise from +x) the track must arrive at the end on: one from
        which the aircraft can fly on (:func:`~agrifly.flightplan.replan.plan_with_way_home`).  The
        goal connection (an arc and a straight) cannot end on a heading given, so the track is
        searched backwards, from the end leaving on the reverse heading to the start, for an
        aircraft whose climb and dive limits are exchanged (a climb flown backwards is a dive), and
        returned as flown (:attr:`Route.backwards`).  Not with ``start_heading``.  Default: any.
    arrive_on, leave_on : sequence of float, optional
        Headings (rad): with ``start_heading``, the line into the end lies within :data:`ON_HEADING_DEG` of
        one of ``arrive_on``; with ``end_heading``, the track leaves the start so near one of ``leave_on``
        (:func:`~agrifly.planning.plan.plan_between`: one end's heading fixed, the other's bounded).
    leave_straight, arrive_straight : bool
        The first primitive out of the start (the last into the end, with ``end_heading``) is a
        straight one, so that the path's first (last) chord, from which the flight plan takes the
        heading the aircraft flies on (:func:`~agrifly.flightplan.ends.path_heading`), lies on the
        heading given rather than a few degrees off it on an arc.

    Returns
    -------
    RouteSearch
    """
    began = time.perf_counter()
    start, end = np.asarray(start, dtype=float).reshape(3), np.asarray(end, dtype=float).reshape(3)
    if end_heading is not None:
        if start_heading is not None or arrive_on is not None:
            raise ValueError("search_route takes a start_heading or an end_heading, not both (with arrive_on or "
                             "leave_on to bound the other end)")
        back = search_route(terrain, end, start, replace(aircraft, max_climb_deg=aircraft.max_dive_deg,
                                                         max_dive_deg=aircraft.max_climb_deg), hazards,
                            weight=weight, max_expansions=max_expansions, end_slack_m=end_slack_m,
                            start_heading=float(end_heading) + math.pi, leave_straight=arrive_straight,
                            arrive_on=None if leave_on is None else [float(h) + math.pi for h in leave_on])
        route = back.route and replace(back.route, backwards=True, seconds=time.perf_counter() - began)
        return replace(back, route=route, seconds=time.perf_counter() - began, end_heading=float(end_heading),
                       start_heading=None,
                       why=back.why.replace("the start", "the end (flown backwards)").replace(
                           "into the end", "out of the start") if back.why else "")
    radius = CURVE_RADIUS_FACTOR * aircraft.r_min_m
    piece = 2.0 * math.pi * radius / HEADINGS
    hazards = None if hazards is None or hazards.empty else hazards
    corridor = Corridor.of(terrain, aircraft, hazards,
                           step=min(15.0, piece / 3.0))
    margin = math.radians(ROUTE_GRADIENT_MARGIN_DEG + 0.5)
    tan_c = math.tan(max(aircraft.max_climb_rad - margin, 0.5 * aircraft.max_climb_rad))
    tan_d = math.tan(max(aircraft.max_dive_rad - margin, 0.5 * aircraft.max_dive_rad))
    b = terrain.bounds
    bxy = 0.5 * piece
    bz = _bin_height(piece, tan_c, tan_d)
    nbz = max(1, int(math.ceil((aircraft.max_agl_m - aircraft.min_clearance_m) / bz)) + 2)
    per_xy = HEADINGS * nbz
    bxy = max(bxy, math.sqrt((b.xmax - b.xmin) * (b.ymax - b.ymin) * per_xy / MAX_BINS))
    nbx, nby = int((b.xmax - b.xmin) / bxy) + 1, int((b.ymax - b.ymin) / bxy) + 1
    reach = max(route_room_m(aircraft), GOAL_REACH_MIN_M)
    phi0 = 0.0 if start_heading is None else float(start_heading) % (2.0 * math.pi)
    start_ok, end_ok = _end_masks(terrain, aircraft, hazards, start, end, radius, piece, tan_c, tan_d,
                                  end_slack_m, phi0)
    if start_heading is not None:
        start_ok[1:] = False  # the lattice's heading 0 is the one given
    if leave_on is not None:
        raise ValueError("leave_on goes with an end_heading")
    if arrive_on is not None:  # the arrival's whole degrees near one of the headings asked
        off = (np.arange(end_ok.shape[1])[:, None] - np.degrees(np.asarray(arrive_on, float))[None, :] + 180.0) % 360.0
        end_ok[:, ~np.any(np.abs(off - 180.0) <= ON_HEADING_DEG + 1e-9, axis=1)] = False
    if leave_straight:
        start_ok[:, [0, 2]] = False  # turn index: right, straight, left
    asked = {"start_heading": None if start_heading is None else float(start_heading)}
    if not start_ok.any():
        return RouteSearch(None, 0, True, time.perf_counter() - began,
                           "every way out of the start breaks the margin or the ceiling within one primitive", **asked)
    if not end_ok.any():
        return RouteSearch(None, 0, True, time.perf_counter() - began,
                           "every straight way into the end breaks the margin or the ceiling", **asked)
    search = kernel()
    capacity = min(9 * max_expansions + HEADINGS, 40_000_000)
    goal, tail_turn, tail_arc, tail_len, expansions, parent, turn, head = search(
        corridor.floor, corridor.ceiling, corridor.x0, corridor.y0, corridor.step, b.xmin, b.ymin, bxy, nbx, nby,
        bz, nbz, start[0], start[1], start[2], end[0], end[1], end[2], radius, tan_c, tan_d, piece, reach,
        float(weight), TURN_COST, int(max_expansions), int(capacity), start_ok, end_ok, phi0)
    if goal < 0:
        exhausted = expansions < max_expansions and expansions >= 0
        why = (f"no track of the search's lattice reaches the end ({abs(expansions):,} states expanded, none left)"
               if exhausted else f"the search gave up after {abs(expansions):,} states")
        return RouteSearch(None, int(abs(expansions)), exhausted, time.perf_counter() - began, why, **asked)
    turns = []
    i = int(goal)
    while parent[i] >= 0:
        turns.append(int(turn[i]))
        i = int(parent[i])
    seconds = time.perf_counter() - began
    route = Route(start=start[:2].copy(), heading0=phi0 + float(head[i]) * 2.0 * math.pi / HEADINGS, radius_m=radius,
                  piece_m=piece, turns=np.array(turns[::-1], dtype=int), tail_turn=int(tail_turn),
                  tail_arc_rad=float(tail_arc), tail_straight_m=float(tail_len), expansions=int(expansions),
                  seconds=seconds)
    return RouteSearch(route, int(expansions), False, seconds, **asked)


@dataclass(frozen=True)
class RouteEncoding(TerrainFollowingEncoding):
    """Terrain-following paths along a fixed track found by :func:`find_route`.

    The track is the route's, sampled at ``n_samples`` equal steps; the decision vector is the
    wanted heights above ground ``[h_1 .. h_n]`` (``D = n_nodes``) at even stations along it, and
    the path's altitudes are derived from them as in :class:`TerrainFollowingEncoding` (steps 2-4:
    the floor, the one flyable profile, the ends pinned).

    Parameters
    ----------
    route : Route
    Other parameters as :class:`TerrainFollowingEncoding`; ``n_samples`` is the route's sample count.
    """

    route: Route | None = None
    track_xy: np.ndarray = field(init=False, repr=False, default=None)

    def __post_init__(self):
        if self.route is None:
            raise AgriflyInputError("a RouteEncoding needs the route found by find_route")
        super().__post_init__()
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 (frozen dataclass)
        x, y = self.route.sample(self.n_samples)
        x[0], y[0], x[-1], y[-1] = self.start[0], self.start[1], self.end[0], self.end[1]
        set_("track_xy", np.stack([x, y]))
        n = self.n_nodes
        set_("lower", np.full(n, self.height_bounds[0]))
        set_("upper", np.full(n, self.height_bounds[1]))

    @staticmethod
    def samples_for(route: Route, direct_spacing_m: float, least: int) -> int:
        """Samples of a route at the spacing of the direct line's (at least ``least``, at most 4,000)."""
        return int(min(4000, max(least, math.ceil(route.length_m / max(direct_spacing_m, 1e-6)) + 1)))

    @property
    def dim(self) -> int:
        """Decision dimension ``D = n_nodes``."""
        return self.n_nodes

    @property
    def layout(self) -> str:
        return "heights above ground h_1..h_n (m) at even stations along the searched route"

    @property
    def sample_spacing_m(self) -> float:
        return self.route.length_m / (self.n_samples - 1)

    def _split(self, X):
        X = np.asarray(X, dtype=float)
        if X.shape[-1:] != (self.dim,):
            raise AgriflyInputError(f"decision vectors must end in dimension {self.dim}, got shape {X.shape}")
        return np.zeros(X.shape[:-1] + (self.n_nodes,)), X

    def nodes(self, X) -> np.ndarray:
        """Control nodes ``(..., n_nodes + 2, 3)``: the start, the route at the stations (ground + height), the end."""
        _, heights = self._split(X)
        m = self.n_samples
        xy = self.track_xy[:, np.rint(self.stations * (m - 1)).astype(int)].T  # (n, 2)
        z = height_clamped(self.terrain, xy[:, 0], xy[:, 1]) + heights
        inner = np.concatenate([np.broadcast_to(xy, heights.shape + (2,)), z[..., None]], axis=-1)
        lead = inner.shape[:-2]
        return np.concatenate([np.broadcast_to(self.start, lead + (1, 3)), inner,
                               np.broadcast_to(self.end, lead + (1, 3))], axis=-2)

    def seed_routes(self) -> np.ndarray:
        """The lowest wanted profile (the derivation's lowest flyable one), the band's middle and top."""
        lo, hi = self.height_bounds
        return np.array([np.full(self.n_nodes, h) for h in (lo, 0.5 * (lo + hi), hi)])

    def _derive_rows(self, X):
        rows = np.asarray(X).shape[0]
        x = np.broadcast_to(self.track_xy[0], (rows, self.n_samples)).copy()
        y = np.broadcast_to(self.track_xy[1], (rows, self.n_samples)).copy()
        return (x, y, *self._profile(x, y, apply_basis(self.basis, self.nodes(X)[..., 2])))
