"""Spray lanes over a field: their spacing, their direction, and the order to fly them.

Spacing.  Passes ``s`` apart lay the profile ``p(y)`` down periodically; the sum
``D(y) = sum_k p(y - k s)`` has a coefficient of variation that grows with ``s``.  The
*effective swath* is the widest spacing at which that CV stays at or below a limit
(25 %, the practice of ASAE S386.2 for pattern tests): :func:`effective_swath`.  For the
Gaussian profile of FWHM ``w`` it is about ``1.43 w``; for the trapezoid, whose ramps
add up flat at ``s = w``, somewhat more than ``w``.

Layout.  For a lane direction ``theta`` the field is swept by lines across it: the fewest,
at most ``s`` apart and centred in the field's extent, whose strips cover it and whose
deposit keeps the CV limit across it, edges included (:func:`lane_count` with a
:class:`DepositEdge`); each line is cut by the field (holes included)
into *pieces*: the sprayed lanes.  Pieces of consecutive lines whose extents overlap one
to one form a *cell* (a boustrophedon decomposition, H. Choset, "Coverage of known
spaces: the boustrophedon cellular decomposition", Autonomous Robots 9, 2000); a
concave field or one with holes has several.

Order.  Each lane is flown straight a lead distance past both ends of its sprayed
piece (sprayer off), so that turns start in the headland.  Lanes are joined by Dubins
paths of radius ``R`` (:mod:`agrifly.mission.dubins`).  When ``2 R`` exceeds the
spacing the adjacent lane cannot be reached by a plain U-turn: either a Dubins
"bulb" (a CCC word) joins them, or lanes are flown out of order, ``k`` apart, in
racetrack blocks of ``2k`` lanes (QGroundControl's "alternate transects"): the
order of each cell is the shortest of every ``k`` from 1 to ``ceil(2R/s) + 1``, from
either side and in either direction.  A cover mission then searches the shortest tour over
every lane's order and direction from that start (:mod:`agrifly.mission.order`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import AgriflyInputError
from ..spec import DEFAULT_CV_LIMIT as CV_LIMIT  # ASAE S386.2 practice
from ..spray.deposit import profile_density
from ..spray.target import Field
from . import dubins
from .order import join_costs, shortest_tour


def overlapped_cv(spacing_m: float, swath_m: float, profile: str = "gaussian") -> float:
    """CV of the deposit of infinitely many parallel passes ``spacing_m`` apart."""
    s = float(spacing_m)
    y = (np.arange(400) + 0.5) / 400 * s
    reach = int(math.ceil(3 * swath_m / s)) + 1
    k = np.arange(-reach, reach + 1)
    d = profile_density(y[:, None] - k[None, :] * s, swath_m, profile).sum(axis=1)
    return float(d.std() / d.mean())


def effective_swath(swath_m: float, profile: str = "gaussian", cv_limit: float = CV_LIMIT) -> float:
    """Widest lane spacing (m) whose overlapped deposit has CV <= ``cv_limit``.

    The first crossing of the limit on a 1 % grid of the swath, refined by bisection.
    """
    if not 0 < cv_limit < 1:
        raise AgriflyInputError(f"the CV limit must lie in (0, 1), got {cv_limit:g}")
    grid = np.arange(0.2, 3.0, 0.01) * swath_m
    cv = np.array([overlapped_cv(s, swath_m, profile) for s in grid])
    over = np.nonzero(cv > cv_limit)[0]
    if over.size == 0:
        return float(grid[-1])
    k = int(over[0])
    if k == 0:
        return float(grid[0])
    lo, hi = grid[k - 1], grid[k]
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if overlapped_cv(mid, swath_m, profile) <= cv_limit else (lo, mid)
    return float(lo)


#: Weight of the approach legs (home to the first lane, the last lane to the end) beside the turns
#: in the lane order: a tie-break.  Their straight-line-and-turn estimate misjudges the transits
#: planned afterwards (on a 300 x 200 m field 60 m from home, weight 1 chose an order whose flight
#: was 70 m longer than the racetrack order's), while the turns are flown as estimated.
APPROACH_WEIGHT = 0.01


@dataclass(frozen=True)
class Lane:
    """One sprayed piece of a sweep line.

    Attributes
    ----------
    a, b : ndarray, shape (2,)
        Its ends (m), ``b - a`` along the lane direction.
    row : int
        Index of its sweep line (0 at the lowest offset).
    cell : int
        Index of its boustrophedon cell.
    """

    a: np.ndarray
    b: np.ndarray
    row: int
    cell: int

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.b - self.a)))


#: Share of the width across the lanes that their counted strips must cover, whatever the
#: mission's --min-coverage below it: the layout aims at a whole field.
LAYOUT_COVERAGE = 0.99


@dataclass(frozen=True)
class DepositEdge:
    """Outer lanes placed by the deposit (:func:`lane_count`): the fewest lanes, at most the
    spacing apart, whose counted strips cover ``coverage`` of the width and whose cross-track
    deposit over the width has a CV of at most ``cv_limit``.

    Parameters
    ----------
    swath_m : float
        FWHM of the deposit profile (m).
    profile : str
        ``gaussian`` or ``trapezoid`` (:func:`~agrifly.spray.deposit.profile_density`).
    cv_limit, coverage : float
        The targets, in (0, 1].
    """

    swath_m: float
    profile: str = "gaussian"
    cv_limit: float = CV_LIMIT
    coverage: float = LAYOUT_COVERAGE

    @classmethod
    def of(cls, spec) -> DepositEdge:
        """The placement of a cover mission: its aircraft's swath, its evaluation's profile, its CV
        limit, and the larger of :data:`LAYOUT_COVERAGE` and its minimum coverage."""
        c = spec.cover
        return cls(spec.aircraft.swath_m, spec.evaluation.profile, c.cv_limit, max(LAYOUT_COVERAGE, c.min_coverage))

    def fewest(self, width_m: float, spacing_m: float) -> int:
        """The fewest lanes whose strips, at most ``spacing_m`` wide, can cover the share asked for."""
        return max(1, int(math.ceil(self.coverage * width_m / spacing_m - 1e-9)))

    def cv(self, width_m: float, n: int, inset_m: float, step_m: float) -> float:
        """CV of the deposit of ``n`` lanes ``step_m`` apart, the first ``inset_m`` in, over ``[0, width_m]``."""
        y = (np.arange(400) + 0.5) / 400 * width_m
        d = profile_density(y[:, None] - (inset_m + step_m * np.arange(n))[None, :], self.swath_m, self.profile)
        d = d.sum(axis=1)
        return float(d.std() / d.mean()) if d.mean() > 0 else math.inf


def lane_count(width_m: float, spacing_m: float, edge) -> tuple[int, float, float]:
    """Lanes across a width: their number, the first lane's inset and their spacing.

    ``edge`` a :class:`DepositEdge`: from the fewest lanes whose strips (each ``min(spacing, width / n)``
    wide, centred on its lane) can cover the share of the width asked for, one more lane at a
    time until the deposit's CV across the width is within its limit; the lanes are centred in
    the width, so the outer ones lie half a strip or more inside its edges.  ``edge`` a number
    (m): the rule of a survey planner, the outer lanes ``min(edge, spacing / 2)`` inside the edges
    and the others evenly between, at most ``spacing`` apart.  A width below twice the inset
    gets one central lane.
    """
    if isinstance(edge, DepositEdge):
        n = edge.fewest(width_m, spacing_m)
        while True:
            inset, step = _centred(width_m, spacing_m, n)
            if step <= 0.2 * spacing_m or edge.cv(width_m, n, inset, step) <= edge.cv_limit:
                return n, inset, step
            n += 1
    inset = min(edge, 0.5 * spacing_m)
    inner = width_m - 2.0 * inset
    if inner <= 0:
        return 1, 0.5 * width_m, spacing_m
    gaps = max(1, int(math.ceil(inner / spacing_m - 1e-9)))
    return gaps + 1, inset, inner / gaps


def _centred(width_m: float, spacing_m: float, n: int) -> tuple[float, float]:
    """Inset of the first of ``n`` lanes centred across a width, and their spacing ``min(spacing, width / n)``."""
    step = min(spacing_m, width_m / n)
    return 0.5 * (width_m - (n - 1) * step), step


def count_reason(width_m: float, spacing_m: float, edge: DepositEdge) -> str:
    """Why :func:`lane_count` lays its number of lanes across ``width_m`` (one sentence)."""
    n, inset, step = lane_count(width_m, spacing_m, edge)
    cv = edge.cv(width_m, n, inset, step)
    head = (f"{n} lane(s) across {width_m:.0f} m, {step:.1f} m apart (at most {spacing_m:.1f} m), the outer ones "
            f"{inset:.1f} m inside the edges: ")
    if n == edge.fewest(width_m, spacing_m):
        if cv > edge.cv_limit:  # the spacing was given, wider than the effective swath
            return head + (f"the fewest whose strips cover {edge.coverage:.0%} of the width; deposit CV {cv:.3f} "
                           f"> {edge.cv_limit:g}: the lanes asked for lie farther apart than the effective swath")
        return head + (f"the fewest whose strips cover {edge.coverage:.0%} of the width; deposit CV {cv:.3f} "
                       f"<= {edge.cv_limit:g}")
    m = n - 1
    cv_m = edge.cv(width_m, m, *_centred(width_m, spacing_m, m))
    return head + (f"{m} would cover the width, but their deposit's CV would be {cv_m:.3f} > {edge.cv_limit:g} "
                   f"(the edges' fall-off); with {n} it is {cv:.3f}")


#: The most lanes agrifly lays across a field: their order is chosen over a (2n, 2n) table of Dubins joins.
MAX_LANES = 1000


def extent_across(field: Field, angle_rad: float) -> float:
    """The field's extent (m) across lanes at this direction, as :func:`_sweep` turns the field."""
    xy = np.concatenate([np.asarray(p.exterior.coords) for p in field.polygons] or [np.zeros((0, 2))])
    return float(np.ptp(xy[:, 1] * math.cos(angle_rad) - xy[:, 0] * math.sin(angle_rad))) if len(xy) else 0.0


def too_many_lanes(across_m: float, spacing_m: float) -> str:
    """Why lanes ``spacing_m`` apart over ``across_m`` (:func:`extent_across`) are more than :data:`MAX_LANES`
    ("" when they are not)."""
    if across_m <= MAX_LANES * spacing_m:
        return ""
    return (f"lanes {spacing_m:g} m apart across the field's {across_m:.0f} m would be more than the {MAX_LANES} "
            "agrifly lays; give a wider lane spacing or split the field")


def layout(field: Field, angle_rad: float, spacing_m: float, edge, min_length_m: float = 1.0) -> list[Lane]:
    """The lanes of a field at one direction (see the module docstring); ``edge``: see :func:`lane_count`.

    Each polygon of the field (a field cut in two by a no-fly zone is two) is cut into slabs at its
    inner corners (:func:`slabs`), and each slab gets its own sweep, its lanes placed across its own
    extent.  More than :data:`MAX_LANES` across the field are refused before any is laid.
    """
    why = too_many_lanes(extent_across(field, angle_rad), spacing_m)
    if why:
        raise AgriflyInputError(why)
    lanes: list[Lane] = []
    for poly in field.polygons:
        rows, slab = 0, None
        for k, part in slabs(poly, angle_rad, spacing_m, numbered=True):
            cells = 1 + max((lane.cell for lane in lanes), default=-1)
            if k != slab:  # the parts of one slab share its sweep lines
                rows, slab = 1 + max((lane.row for lane in lanes), default=-1), k
            lanes.extend(_sweep(part, angle_rad, spacing_m, edge, min_length_m, cells, rows))
    return lanes


#: An inner corner cuts the field into slabs when one of its edges runs within this angle (deg) of
#: the lanes and is at least half a spacing long: there the field's extent across the lanes changes
#: abruptly, and lanes laid over the whole extent would leave a strip along that edge to the
#: deposit's tail.
SLAB_EDGE_DEG = 10.0


def slabs(polygon, angle_rad: float, spacing_m: float, numbered: bool = False) -> list:
    """The polygon cut into slabs along the lanes at its inner corners (:data:`SLAB_EDGE_DEG`), each
    slab's connected parts as polygons in the field's frame; ``[polygon]`` when no corner cuts it.
    With ``numbered``, ``(slab index, part)`` pairs.

    An L with lanes along one arm: the cut through its inner corner, along the lanes, parts the arm
    from the rest, so that each part's outer lanes lie by its own edges (:func:`lane_count`).  A
    hole's sides along the lanes cut likewise (the band beside the hole becomes two parts).
    """
    import shapely  # lazy: shapely, loaded by the field and zone geometry only
    from shapely import affinity  # lazy: shapely
    from shapely.geometry import box
    from shapely.geometry.polygon import orient

    rot = orient(affinity.rotate(polygon, -angle_rad, origin=(0.0, 0.0), use_radians=True), 1.0)
    xmin, ymin, xmax, ymax = rot.bounds
    flat = math.tan(math.radians(SLAB_EDGE_DEG))
    cuts = []
    for ring in [rot.exterior, *rot.interiors]:  # the field lies left of every edge (orient)
        v = np.asarray(ring.coords)[:-1]
        p, q = np.roll(v, 1, axis=0), np.roll(v, -1, axis=0)
        a, b = v - p, q - v
        reflex = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < -1e-9
        along = lambda e: (np.abs(e[:, 1]) <= flat * np.abs(e[:, 0])) & (np.abs(e[:, 0]) >= 0.5 * spacing_m)  # noqa: E731
        cuts.extend(v[reflex & (along(a) | along(b)), 1])
    ys: list[float] = []
    for y in sorted(cuts):
        if ymin + 0.5 * spacing_m < y < ymax - 0.5 * spacing_m and (not ys or y - ys[-1] > 0.25 * spacing_m):
            ys.append(float(y))
    if not ys:
        return [(0, polygon)] if numbered else [polygon]
    bands = [box(xmin - 1.0, lo, xmax + 1.0, hi) for lo, hi in zip([ymin, *ys], [*ys, ymax])]
    parts = []
    for k, piece in enumerate(shapely.intersection(bands, rot)):
        for g in getattr(piece, "geoms", [piece]):
            if g.geom_type == "Polygon" and g.area > 1e-6:
                parts.append((k, affinity.rotate(g, angle_rad, origin=(0.0, 0.0), use_radians=True)))
    return parts if numbered else [g for _, g in parts]


def _sweep(geometry, angle_rad: float, spacing_m: float, edge, min_length_m: float, first_cell: int,
           first_row: int) -> list[Lane]:
    """The lanes of one polygon (cells and rows numbered from ``first_cell``, ``first_row``)."""
    import shapely  # lazy: shapely, loaded by the field and zone geometry only
    from shapely import affinity  # lazy: shapely
    from shapely.geometry import LineString  # lazy: shapely

    c, s = math.cos(angle_rad), math.sin(angle_rad)
    rot = affinity.rotate(geometry, -angle_rad, origin=(0.0, 0.0), use_radians=True)
    xmin, ymin, xmax, ymax = rot.bounds
    n, inset, step = lane_count(ymax - ymin, spacing_m, edge)
    offsets = ymin + inset + step * np.arange(n)
    lines = [LineString([(xmin - 1.0, y), (xmax + 1.0, y)]) for y in offsets]
    cuts = shapely.intersection(lines, rot)
    rows: list[list[tuple[float, float]]] = []
    for cut in cuts:
        parts = getattr(cut, "geoms", [cut])
        pieces = []
        for g in parts:
            if g.is_empty or g.geom_type != "LineString":
                continue
            xs = [p[0] for p in g.coords]
            lo, hi = min(xs), max(xs)
            if hi - lo >= min_length_m:
                pieces.append((lo, hi))
        rows.append(sorted(pieces))
    # boustrophedon cells: a piece continues the cell of the one piece it overlaps on the row below,
    # when that one overlaps only it
    cell_of: list[list[int]] = []
    n_cells = first_cell
    for r, pieces in enumerate(rows):
        ids = []
        below = rows[r - 1] if r > 0 else []
        for lo, hi in pieces:
            over = [k for k, (l2, h2) in enumerate(below) if min(hi, h2) > max(lo, l2)]
            joined = False
            if len(over) == 1:
                l2, h2 = below[over[0]]
                ups = [1 for (l3, h3) in pieces if min(h2, h3) > max(l2, l3)]
                if len(ups) == 1:
                    ids.append(cell_of[r - 1][over[0]])
                    joined = True
            if not joined:
                ids.append(n_cells)
                n_cells += 1
        cell_of.append(ids)

    def back(x, y):
        return np.array([x * c - y * s, x * s + y * c])

    return [Lane(back(lo, offsets[r]), back(hi, offsets[r]), first_row + r, cell_of[r][k])
            for r, pieces in enumerate(rows) for k, (lo, hi) in enumerate(pieces)]


def racetrack(n: int, k: int) -> list[int]:
    """Lane order ``0, k, 1, k+1, ..., k-1, 2k-1, 2k, 3k, ...`` in blocks of ``2k`` lanes.

    The last block, if shorter than ``2k``, uses the largest skip it can hold.
    """
    order: list[int] = []
    start = 0
    while start < n:
        m = min(2 * k, n - start)
        kk = max(1, m // 2)
        block = []
        for j in range(kk):
            block.extend([start + j, start + j + kk])
        block = [b for b in block if b < start + m]
        block += [i for i in range(start, start + m) if i not in block]
        order.extend(block)
        start += m
    return order


@dataclass(frozen=True)
class Leg:
    """A lane as flown: from ``entry`` to ``exit`` with heading ``heading`` (rad)."""

    lane: int
    entry: np.ndarray
    exit: np.ndarray
    heading: float
    spray_from: np.ndarray  # where the sprayer opens
    spray_to: np.ndarray  # and closes
    forward: bool = True  # flown from the lane's ``a`` to its ``b``

    @property
    def node(self) -> int:
        """Its directed node in :mod:`agrifly.mission.order`: ``2 lane + (0 forward, 1 backward)``."""
        return 2 * self.lane + (0 if self.forward else 1)


def flown(lanes: list[Lane], index: int, forward: bool, lead_m: float) -> Leg:
    lane = lanes[index]
    a, b = (lane.a, lane.b) if forward else (lane.b, lane.a)
    u = (b - a) / max(lane.length, 1e-12)
    return Leg(index, a - lead_m * u, b + lead_m * u, math.atan2(u[1], u[0]), a, b, forward)


def joins(legs: list[Leg], radius: float) -> np.ndarray:
    """Dubins lengths (m) from each leg's exit to the next leg's entry, shape (len(legs) - 1,)."""
    if len(legs) < 2:
        return np.zeros(0)
    p0 = np.array([g.exit for g in legs[:-1]])
    p1 = np.array([g.entry for g in legs[1:]])
    h0 = np.array([g.heading for g in legs[:-1]])
    h1 = np.array([g.heading for g in legs[1:]])
    return dubins.shortest(p0, h0, p1, h1, radius)[0]


def order_lanes(lanes: list[Lane], spacing_m: float, radius: float, lead_m: float,
                start_xy=None, turn_penalty=None, end_xy=None, optimise: bool = False) -> tuple[list[Leg], dict]:
    """The legs of every lane in flying order, and how the order was chosen.

    Cells are visited greedily, nearest entry first from ``start_xy`` (default the first
    lane); within a cell the shortest racetrack order (module docstring).  With ``optimise``,
    that order is the start of the shortest-tour search of :mod:`agrifly.mission.order` over
    every lane's order and direction, from ``start_xy`` to ``end_xy`` (default ``start_xy``).

    Returns
    -------
    legs : list of Leg
    info : dict
        ``skip`` (the ``k`` of each cell of the racetrack order), ``turn_length_m`` (sum of the
        joins), ``order`` (how the order was found), ``racetrack_turn_length_m``.
    """
    if not lanes:
        raise AgriflyInputError("no lane fits in the field")
    cells: dict[int, list[int]] = {}
    for i, lane in enumerate(lanes):
        cells.setdefault(lane.cell, []).append(i)
    nodes = [flown(lanes, i, forward, lead_m) for i in range(len(lanes)) for forward in (True, False)]
    costs = join_costs(nodes, radius)
    kmax = int(math.ceil(2 * radius / spacing_m)) + 1
    variants_of = {}
    for cid, members in cells.items():
        members = sorted(members, key=lambda i: lanes[i].row)
        best = []
        for k in range(1, kmax + 1):
            base = [members[j] for j in racetrack(len(members), k)]
            for seq in (base, base[::-1]):
                for first in (True, False):
                    tour = [2 * i + (0 if (first if n % 2 == 0 else not first) else 1) for n, i in enumerate(seq)]
                    legs = [nodes[v] for v in tour]
                    extra = 0.0 if turn_penalty is None else float(turn_penalty(legs))
                    best.append((float(costs[tour[:-1], tour[1:]].sum()) + extra, k, legs))
        variants_of[cid] = best
    here = np.asarray(start_xy, float) if start_xy is not None else None
    order: list[Leg] = []
    skips = []
    remaining = set(cells)
    while remaining:
        choice = None
        for cid in remaining:
            for inner, k, legs in variants_of[cid]:
                if order:
                    enter = float(costs[order[-1].node, legs[0].node])
                elif here is not None:
                    enter = float(np.hypot(*(legs[0].entry - here)))
                else:
                    enter = 0.0
                cost = enter + inner
                if choice is None or cost < choice[0]:
                    choice = (cost, cid, k, legs)
        _, cid, k, legs = choice
        order.extend(legs)
        skips.append(k)
        remaining.discard(cid)
    info = {"cells": len(cells), "skip": skips, "order": "best racetrack order, cells nearest first",
            "racetrack_turn_length_m": float(joins(order, radius).sum())}
    if optimise:
        if turn_penalty is not None:
            costs = join_costs(nodes, radius, turn_penalty)
        there = here if end_xy is None else np.asarray(end_xy, float)
        start, end = (APPROACH_WEIGHT * a for a in _approach(nodes, here, there, radius))
        tour, info["order"] = shortest_tour(costs, start, end, [g.node for g in order])
        order = [nodes[v] for v in tour]
    info["turn_length_m"] = float(joins(order, radius).sum())
    return order, info


def _approach(legs: list[Leg], start_xy, end_xy, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Length (m) from ``start_xy`` onto each leg and from each leg to ``end_xy``: a straight line
    towards the lane, then the Dubins turn onto its heading (as a transit arrives), and back
    (zeros without the point)."""
    entry = np.array([g.entry for g in legs])
    exit_ = np.array([g.exit for g in legs])
    h = np.array([g.heading for g in legs])
    out = []
    for point, ends, arriving in ((start_xy, entry, True), (end_xy, exit_, False)):
        if point is None:
            out.append(np.zeros(len(legs)))
            continue
        p = np.broadcast_to(np.asarray(point, float), ends.shape)
        d = ends - p
        towards = np.arctan2(d[:, 1], d[:, 0])
        out.append(dubins.shortest(p, towards, ends, h, radius)[0] if arriving
                   else dubins.shortest(ends, h, p, towards, radius)[0])
    return out[0], out[1]
