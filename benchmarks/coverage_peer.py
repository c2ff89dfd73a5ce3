"""Coverage on flat fields: agrifly's lanes and turns against boustrophedon, the exact lane-order optimum and Fields2Cover.

    python benchmarks/coverage_peer.py [--fields NAME,...] [--quick] [--max-exact 14] [--self-check]
                                       [--write docs/coverage-peer.md]

Issue 26, item 3.  Flat ground (a 1.5 km square at 0 m), the default aircraft
(``agrifly.FixedWing()``), lanes 28.7 m apart on every field; the fields (local metres):
rectangles 300 x 200 (the issue's case), 600 x 100 and 200 x 600, a 100 x 100 square, an L,
a 300 x 300 square with a 60 x 60 hole in the middle, a strip 40 m wide and 500 m long, and the
300 x 200 rectangle turned 12 deg (its long edges on no 5-deg bearing).

For each field, ``agrifly.cover`` runs twice in this process, with ``turn_radius_factor=1.0``
(headland turns at R_min, the radius every peer uses) and at its default (1.2 R_min).  Measured
from agrifly's own path samples, from the first lane's entry to the last lane's exit (the
transits from and to home left out): the lane length (the samples on the flown legs, lead-ins
included) and the turn length (every other sample in between); its lane count, coverage rate,
deposit CV and spray outside the field from its evaluation; the wall time of ``cover()``.

The peers, over the very lanes agrifly laid (same count, same positions, same lead past each
end) and at the same turn radius, joined by shortest Dubins paths (``agrifly.mission.dubins``,
a bulb turn where 2 R exceeds the spacing):

* (a) boustrophedon: lanes in row order, alternating direction (per boustrophedon cell; a field
  of one cell is flown 0, 1, 2, ...; the best of the 4 start variants);
* (b) the exact optimum of the lane-order problem: every lane's order and direction chosen to
  minimise the Dubins joins, by Held-Karp dynamic programming over subsets (state: subset,
  last lane, its direction), written here as an independent oracle (agrifly's optimiser is not
  used); ``--max-exact`` lanes at most (default 14), "n/a" above;
* (c) Fields2Cover's route patterns, re-implemented from its source (Fields2Cover is not
  installable here: no distribution in the package index this machine reaches, and its CMake
  build downloads OR-tools): SnakeOrder and SpiralOrder (size 6, its tutorial's) over the same
  lanes, and an "F2C-like own layout": its swath angle (brute force, NSwathModified objective)
  and the swaths its generator lays (lines at 0.5 w, 1.5 w, ... from the field's edge while they
  fit: ceil(H / w) of them), no lead past the swath ends (its path planner turns from a swath's
  end point to the next one's start), boustrophedon order, Dubins at R_min.  The 3,319 m of the issue for the 300 x 200 m rectangle (Fields2Cover 2.1,
  7 swaths, boustrophedon, Dubins turns at R_min) is quoted, not measured.

Verdicts (agrifly rows): lanes + turns <= boustrophedon (0.1 % allowed for the path sampling),
within 2 % of the exact optimum, coverage >= 0.99, CV <= 0.25 and, for the 300 x 200 m rectangle
at R_min, total <= 3,319 m.  Nothing is asserted; the self-checks (Held-Karp against brute force,
the Fields2Cover orders against its unit tests, Dubins against closed forms and Fields2Cover's
documented turn) run at start-up and, at length, with ``--self-check``.  ``--quick``: the
300 x 200 m rectangle and the strip only.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from _common import write_page
from agrifly.mission.lanes import Lane as Piece  # a straight sprayed piece: a, b, row, cell

SPACING_M = 28.7
HOME = (-150.0, -150.0, 10.0)
F2C_PUBLISHED_M = 3319.0  # the figure: Fields2Cover 2.1, 300 x 200 m, 7 swaths, boustrophedon, Dubins at R_min
F2C_SPIRAL_SIZE = 6  # the size in Fields2Cover's route-planning tutorial
F2C_REPO = "Fields2Cover/Fields2Cover"
F2C_COMMIT = "92b9f2fcf72d26c44202f9d2ab54fbf25ed87426"  # the snapshot read (its package.xml says 2.0.0)
SAMPLING_TOL = 1e-3  # agrifly's sampled total may exceed an analytic peer by this share and still count as <=
QUICK_FIELDS = ("rect-300x200", "strip-40x500")
MARKER = "<!-- results below are written by benchmarks/coverage_peer.py -->"


def _rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _turned(points, degrees: float):
    """``points`` turned ``degrees`` anticlockwise about the origin (its vertices to 0.01 m)."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return [(round(c * x - s * y, 2), round(s * x + c * y, 2)) for x, y in points]


# name: (description, exterior, holes)
FIELDS = {
    "rect-300x200": ("rectangle 300 x 200 m (the issue's case)", _rect(0, 0, 300, 200), []),
    "rect-600x100": ("rectangle 600 x 100 m", _rect(0, 0, 600, 100), []),
    "rect-200x600": ("rectangle 200 x 600 m", _rect(0, 0, 200, 600), []),
    "square-100": ("square 100 x 100 m", _rect(0, 0, 100, 100), []),
    "L": ("L, 300 x 300 m, arms 120 m wide", [(0, 0), (300, 0), (300, 120), (120, 120), (120, 300), (0, 300)], []),
    "hole": ("square 300 x 300 m, a 60 x 60 m hole in the middle", _rect(0, 0, 300, 300), [_rect(120, 120, 180, 180)]),
    "strip-40x500": ("strip 40 x 500 m", _rect(0, 0, 500, 40), []),
    "rect-300x200-turned": ("rectangle 300 x 200 m turned 12 deg (its long edges on no 5-deg bearing)",
                            _turned(_rect(0, 0, 300, 200), 12.0), []),
}


# --------------------------------------------------------------------------------------------
# Lanes as flown, and the Dubins joins between them

def states(pieces, lead):
    """Entry, exit, heading and flown length of each lane in each direction: state ``2 i + d``
    (``d = 0`` from ``a`` to ``b``), the lane extended ``lead`` (m; one value or one per lane)
    past both ends."""
    entry, exit_, heading, length = [], [], [], []
    leads = np.broadcast_to(np.asarray(lead, float), (len(pieces),))
    for p, ld in zip(pieces, leads):
        u = (p.b - p.a) / max(p.length, 1e-12)
        for a, b, v in ((p.a, p.b, u), (p.b, p.a, -u)):
            entry.append(a - ld * v)
            exit_.append(b + ld * v)
            heading.append(math.atan2(v[1], v[0]))
            length.append(p.length + 2.0 * ld)
    return np.array(entry), np.array(exit_), np.array(heading), np.array(length)


def join_matrix(pieces, lead, radius: float):
    """``C[i, j]``: shortest Dubins length (m) from state i's exit to state j's entry (inf on one lane),
    and the flown length of each state."""
    from agrifly.mission import dubins

    entry, exit_, heading, length = states(pieces, lead)
    s = len(heading)
    p0 = np.broadcast_to(exit_[:, None, :], (s, s, 2))
    p1 = np.broadcast_to(entry[None, :, :], (s, s, 2))
    h0 = np.broadcast_to(heading[:, None], (s, s))
    h1 = np.broadcast_to(heading[None, :], (s, s))
    c = np.array(dubins.shortest(p0, h0, p1, h1, radius)[0], float)
    lane = np.arange(s) // 2
    c[lane[:, None] == lane[None, :]] = np.inf
    return c, length


def route_cost(seq, c, length) -> tuple[float, float]:
    """(lane m, turn m) of flying the states ``seq`` in turn."""
    seq = list(seq)
    return float(length[seq].sum()), float(sum(c[i, j] for i, j in itertools.pairwise(seq)))


# --------------------------------------------------------------------------------------------
# (b) the exact lane-order optimum: Held-Karp over subsets, and brute force for the self-check

def held_karp(c: np.ndarray) -> tuple[float, list[int]]:
    """Least sum of joins over every order and direction of n lanes (an open path, free ends).

    ``c`` is ``(2n, 2n)``: state ``2 i + d`` is lane i flown in direction d.  ``dp[m, j]`` is the
    least join length of a path covering the lanes of mask ``m`` and ending in state j; it is
    built a layer of masks (by lane count) at a time, every mask of the layer at once (pull
    form: ``dp[m, j] = min_i dp[m - lane(j), i] + c[i, j]``).  Returns the cost and the states.
    """
    s = c.shape[0]
    n = s // 2
    lane_bit = 1 << (np.arange(s) // 2)
    full = 1 << n
    dp = np.full((full, s), np.inf)
    parent = np.full((full, s), -1, dtype=np.int16)
    dp[lane_bit, np.arange(s)] = 0.0
    popcount = np.array([m.bit_count() for m in range(full)])
    ct = c.T  # ct[j, i] = c[i, j]
    for k in range(2, n + 1):
        masks = np.nonzero(popcount == k)[0]
        prev = masks[:, None] ^ lane_bit[None, :]  # (M, s): the mask before state j was added
        has = (masks[:, None] & lane_bit[None, :]) != 0  # j's lane in the mask
        tot = dp[np.where(has, prev, 0)] + ct[None, :, :]  # (M, s_j, s_i)
        best_i = np.argmin(tot, axis=2)
        best = np.take_along_axis(tot, best_i[:, :, None], axis=2)[:, :, 0]
        dp[masks] = np.where(has, best, np.inf)
        parent[masks] = np.where(has, best_i, -1)
    j = int(np.argmin(dp[full - 1]))
    cost = float(dp[full - 1, j])
    seq, m = [j], full - 1
    while True:
        i = int(parent[m, j])
        if i < 0:
            break
        m ^= int(lane_bit[j])
        seq.append(i)
        j = i
    return cost, seq[::-1]


def brute_force(c: np.ndarray) -> tuple[float, list[int]]:
    n = c.shape[0] // 2
    best = (np.inf, [])
    for perm in itertools.permutations(range(n)):
        for dirs in itertools.product((0, 1), repeat=n):
            seq = [2 * p + d for p, d in zip(perm, dirs)]
            cost = float(sum(c[i, j] for i, j in itertools.pairwise(seq)))
            if cost < best[0] - 1e-12:
                best = (cost, seq)
    return best


# --------------------------------------------------------------------------------------------
# (a) and (c): orders within a cell, Fields2Cover's re-implemented from its source

def _rotate(seq: list, first: int, middle: int, last: int) -> None:
    """``std::rotate(first, middle, last)`` on a Python list."""
    seq[first:last] = seq[middle:last] + seq[first:middle]


def f2c_boustrophedon(n: int) -> list[int]:
    """Fields2Cover's BoustrophedonOrder::sortSwaths is empty: the swaths in their generated order."""
    return list(range(n))


def f2c_snake(n: int) -> list[int]:
    """Fields2Cover's SnakeOrder::sortSwaths (src/fields2cover/route_planning/snake_order.cpp), step by step."""
    s = list(range(n))
    if n < 3:  # n = 2: the code leaves the order; n < 2 would read past the end in C++
        return s
    i = 1
    while i < (n - 1) // 2 + 1:
        _rotate(s, i, i + 1, n)
        i += 1
    s[i + 1:] = s[i + 1:][::-1]
    if n % 2 == 1:
        _rotate(s, i, i + 1, n)
    return s


def f2c_spiral(n: int, size: int = F2C_SPIRAL_SIZE) -> list[int]:
    """Fields2Cover's SpiralOrder::sortSwaths (src/fields2cover/route_planning/spiral_order.cpp), step by step."""
    s = list(range(n))
    size = max(2, int(size))

    def spiral(offset: int, m: int) -> None:
        for j in range((offset + 1) % 2, m, 2):
            _rotate(s, offset + j, offset + m - 1, offset + m)

    count = n // size
    for k in range(count):
        spiral(k * size, size)
    left = n - count * size
    if left > 1:
        spiral(count * size, left)
    return s


def cell_variants(members: list[int], order) -> list[list[int]]:
    """The 4 variants of Fields2Cover's SingleCellSwathsOrderBase::genSortedSwaths over one cell's
    lanes (in row order): the list reversed or not before ``order`` permutes it, the first lane
    flown either way, each next lane opposite to the one before (Swaths::reverseDirOddSwaths)."""
    out = []
    for seq in (members, members[::-1]):
        flown = [seq[p] for p in order(len(seq))]
        for first in (0, 1):
            out.append([2 * lane + (first if k % 2 == 0 else 1 - first) for k, lane in enumerate(flown)])
    return out


def by_cells(pieces) -> list[list[int]]:
    cells: dict[int, list[int]] = {}
    for i, p in enumerate(pieces):
        cells.setdefault(p.cell, []).append(i)
    out = []
    for cid in sorted(cells):
        u = pieces[cells[cid][0]].b - pieces[cells[cid][0]].a
        out.append(sorted(cells[cid], key=lambda i: (pieces[i].row, float(pieces[i].a @ u))))
    return out


def ordered(pieces, c, length, order) -> tuple[float, float, list[int]]:
    """Lanes and turns (m) of flying each cell in ``order`` (best of its 4 variants), the cells
    chained greedily (nearest next cell and variant) from the best first cell and variant."""
    per_cell = [cell_variants(m, order) for m in by_cells(pieces)]
    inner = [[route_cost(v, c, length)[1] for v in vs] for vs in per_cell]
    best = None
    for c0, vs in enumerate(per_cell):
        for v0, first in enumerate(vs):
            seq, left = list(first), set(range(len(per_cell))) - {c0}
            while left:
                _, cid, vid = min((c[seq[-1], per_cell[k][v][0]] + inner[k][v], k, v)
                                  for k in left for v in range(len(per_cell[k])))
                seq += per_cell[cid][vid]
                left.discard(cid)
            lane_m, turn_m = route_cost(seq, c, length)
            if best is None or turn_m < best[1]:
                best = (lane_m, turn_m, seq)
    return best


# --------------------------------------------------------------------------------------------
# Fields2Cover's swath generator (src/fields2cover/swath_generator/swath_generator_base.cpp)

def f2c_swaths(field, angle: float, width: float) -> list[Piece]:
    """Lines at ``0.5 w, 1.5 w, ...`` above the (rotated) polygon's lowest point while
    ``H > y_prev + 0.5 w`` (``allow_overlap`` false, its default): ceil(H / w) lines, each cut
    by the polygon (holes included); pieces grouped into cells as a boustrophedon
    decomposition would (a piece continues the cell of the one piece below it that it alone
    overlaps), for the order."""
    import shapely
    from shapely import affinity
    from shapely.geometry import LineString

    out: list[Piece] = []
    c, s = math.cos(angle), math.sin(angle)
    for poly in field.polygons:
        rot = affinity.rotate(poly, -angle, origin=(0.0, 0.0), use_radians=True)
        xmin, ymin, xmax, ymax = rot.bounds
        ys, y = [], -0.5 * width
        while ymax - ymin > y + 0.5 * width:
            y += width
            ys.append(ymin + y)
        rows = []
        for yy in ys:
            cut = shapely.intersection(LineString([(xmin - 1.0, yy), (xmax + 1.0, yy)]), rot)
            pieces = []
            for g in getattr(cut, "geoms", [cut]):
                if not g.is_empty and g.geom_type == "LineString":
                    xs = [p[0] for p in g.coords]
                    if max(xs) - min(xs) > 1e-6:
                        pieces.append((min(xs), max(xs)))
            rows.append((yy, sorted(pieces)))
        first_cell = 1 + max((p.cell for p in out), default=-1)
        first_row = 1 + max((p.row for p in out), default=-1)
        cell_of, n_cells = [], first_cell
        for r, (_, pieces) in enumerate(rows):
            below = rows[r - 1][1] if r > 0 else []
            ids = []
            for lo, hi in pieces:
                over = [k for k, (l2, h2) in enumerate(below) if min(hi, h2) > max(lo, l2)]
                if len(over) == 1 and sum(min(below[over[0]][1], h3) > max(below[over[0]][0], l3)
                                          for l3, h3 in pieces) == 1:
                    ids.append(cell_of[r - 1][over[0]])
                else:
                    ids.append(n_cells)
                    n_cells += 1
            cell_of.append(ids)

        def back(x, yy):
            return np.array([x * c - yy * s, x * s + yy * c])

        out += [Piece(back(lo, yy), back(hi, yy), first_row + r, cell_of[r][k])
                for r, (yy, pieces) in enumerate(rows) for k, (lo, hi) in enumerate(pieces)]
    return out


def f2c_angle(field, width: float) -> float:
    """The swath direction (rad) Fields2Cover's BruteForce picks with its default objective:
    ``NSwathModified`` (src/fields2cover/objectives/sg_obj/n_swath_modified.cpp), the sum over
    every ring edge of ``|e| |sin(angle - angle(e))| / (2 w)`` (about the swath count), tried
    every 1 deg over the full turn (src/fields2cover/swath_generator/brute_force.cpp), the first
    minimum kept.  Each ring edge is counted once here (its loop's ``(i - 1) % size`` on an
    unsigned index may count one edge twice for some vertex counts)."""
    angles = np.radians(np.arange(360.0))
    cost = np.zeros_like(angles)
    for ring in field.rings():
        e = np.diff(np.asarray(ring, float), axis=0)
        cost += (np.hypot(e[:, 0], e[:, 1])[None, :]
                 * np.abs(np.sin(angles[:, None] - np.arctan2(e[:, 1], e[:, 0])[None, :]))).sum(axis=1)
    cost /= 2.0 * width
    return float(angles[int(np.argmin(cost + 1e-9 * np.arange(len(cost))))])


def bearing_of(angle: float) -> float:
    """Compass bearing (deg, 0-180) of a lane direction given as a mathematical angle (rad)."""
    return (90.0 - math.degrees(angle)) % 180.0


def judge_path(spec, pieces, seq, radius: float, lead) -> dict:
    """agrifly's evaluation of a peer's flight: each leg sprayed over its piece, Dubins turns
    sampled every 2 m, at the spray height over the flat ground."""
    from agrifly.mission import dubins
    from agrifly.mission.evaluate import evaluate_cover

    entry, exit_, heading, _ = states(pieces, lead)
    leads = np.broadcast_to(np.asarray(lead, float), (len(pieces),))
    xy, phase, spray = [], [], []
    for k, st in enumerate(seq):
        u = np.array([math.cos(heading[st]), math.sin(heading[st])])
        on_from, on_to = entry[st] + leads[st // 2] * u, exit_[st] - leads[st // 2] * u
        xy += [entry[st], on_from, on_to, exit_[st]]
        phase += ["lane"] * 4
        spray += [False, True, False, False]
        if k + 1 < len(seq):
            nxt = seq[k + 1]
            _, w, pc = dubins.shortest(exit_[st], heading[st], entry[nxt], heading[nxt], radius)
            turn = dubins.sample(exit_[st], heading[st], int(w), pc, radius, 2.0)[1:-1, :2]
            xy += list(turn)
            phase += ["turn"] * len(turn)
            spray += [False] * len(turn)
    xy = np.array(xy)
    z = np.asarray(spec.site.terrain.height(xy[:, 0], xy[:, 1]), float) + spec.cover.spray_agl_m
    ev, _ = evaluate_cover(spec, spec.cover.field, np.column_stack([xy, z]), np.array(spray), np.array(phase),
                           SPACING_M)
    return ev


# --------------------------------------------------------------------------------------------
# agrifly

def flat_terrain():
    from agrifly.terrain.base import GridTerrain

    return GridTerrain(np.zeros((151, 151)), origin=(-750.0, -750.0), cell=10.0, name="flat 1.5 km")


def make_field(name: str):
    from shapely.geometry import Polygon

    from agrifly.spray.target import Field

    _, outer, holes = FIELDS[name]
    return Field.from_polygons([Polygon(outer, holes)], name)


def _seg_point_dist(p, a, b):
    """Distance (M, L) of points p (M, 2) to segments a -> b (L, 2)."""
    ab = b - a
    t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12)[None], 0, 1)
    q = a[None] + t[..., None] * ab[None]
    return np.hypot(*(p[:, None, :] - q).transpose(2, 0, 1))


def measured(r) -> dict:
    """Lanes and turns (m) of agrifly's path samples from the first lane entry to the last lane exit:
    a segment is lane when both its ends lie on a flown leg (within 1 mm), turn otherwise."""
    path, phase = np.asarray(r.path), np.asarray(r.phase)
    on = np.nonzero(phase == "lane")[0]
    first, last = r.legs[0].entry, r.legs[-1].exit
    lo = max(0, int(on[0]) - 3)
    i0 = lo + int(np.argmin(np.hypot(*(path[lo:on[0] + 4, :2] - first).T)))
    i1 = int(on[-1]) + int(np.argmin(np.hypot(*(path[on[-1]:on[-1] + 4, :2] - last).T)))
    xy = path[i0:i1 + 1, :2]
    seg = np.hypot(*np.diff(xy, axis=0).T)
    a = np.array([g.entry for g in r.legs])
    b = np.array([g.exit for g in r.legs])
    d = _seg_point_dist(xy, a, b) <= 1e-3
    on_leg = (d[:-1] & d[1:]).any(axis=1)
    on_point = d.any(axis=1)
    agl = np.asarray(r.agl)[i0:i1 + 1]
    inner_phases = set(phase[i0:i1 + 1].tolist())
    return {"lane_m": float(seg[on_leg].sum()), "turn_m": float(seg[~on_leg].sum()),
            "total_3d_m": float(np.linalg.norm(np.diff(path[i0:i1 + 1], axis=0), axis=1).sum()),
            "agl_m": (float(agl[~on_point].min()) if (~on_point).any() else None, float(agl[on_point].min())),
            "ends_off_m": float(max(np.hypot(*(path[i0, :2] - first)), np.hypot(*(path[i1, :2] - last)))),
            "transit_inside": "transit" in inner_phases}


def run_agrifly(terrain, field, factor: float):
    from agrifly import cover

    t0 = time.perf_counter()
    r = cover(terrain, field, home=HOME, lane_spacing_m=SPACING_M, turn_radius_factor=factor)
    wall = time.perf_counter() - t0
    return r, wall


def lanes_of(r) -> tuple[list[Piece], np.ndarray]:
    """agrifly's lanes, and the lead it flies past both ends of each (from its legs)."""
    lead_of = {int(g.lane): float(np.hypot(*(g.spray_from - g.entry))) for g in r.legs}
    default = float(np.median(list(lead_of.values())))
    pieces = [Piece(np.asarray(ln.a, float), np.asarray(ln.b, float), int(ln.row), int(getattr(ln, "cell", 0)))
              for ln in r.lanes]
    return pieces, np.array([lead_of.get(i, default) for i in range(len(pieces))])


def agrifly_row(label, r, wall) -> dict:
    from agrifly.mission import dubins

    m = measured(r)
    ev = r.evaluation
    # agrifly's own flown order, recomputed from its legs: a cross-check of the sampled lengths
    legs = r.legs
    legs_m = float(sum(np.hypot(*(g.exit - g.entry)) for g in legs))
    joins = float(sum(dubins.shortest(g.exit, g.heading, h.entry, h.heading, r.turn_radius_m)[0]
                      for g, h in itertools.pairwise(legs)))
    return {"planner": label, "lanes": len(r.lanes), "lane_m": m["lane_m"], "turn_m": m["turn_m"],
            "total_m": m["lane_m"] + m["turn_m"], "coverage": ev["coverage_rate"], "cv": ev["deposition"]["cv"],
            "outside_m2": ev["sprayed_outside_m2"], "outside_share": ev["mass_outside_share"], "wall_s": wall,
            "analytic_m": legs_m + joins, "total_3d_m": m["total_3d_m"], "ends_off_m": m["ends_off_m"], "agl_m": m["agl_m"],
            "transit_inside": m["transit_inside"], "radius_m": r.turn_radius_m, "spacing_m": r.spacing_m,
            "order": [g.lane for g in legs], "skip": r.direction.get("skip"),
            "bearing": r.direction.get("bearing_deg"), "agrifly": True}


def peer_rows(r, max_exact: int, tag: str, with_f2c: bool) -> list[dict]:
    """Peers over agrifly's lanes at its turn radius; with ``with_f2c`` also the Fields2Cover rows."""
    pieces, lead = lanes_of(r)
    radius = r.turn_radius_m
    rows = []
    t0 = time.perf_counter()
    c, length = join_matrix(pieces, lead, radius)
    t_matrix = time.perf_counter() - t0
    same = {"coverage": None, "cv": None, "outside_m2": None, "lanes": len(pieces)}

    def row(label, lane_m, turn_m, wall, **extra):
        return {"planner": label, "lane_m": lane_m, "turn_m": turn_m, "total_m": lane_m + turn_m,
                "wall_s": wall, **same, **extra}

    t0 = time.perf_counter()
    lane_m, turn_m, seq = ordered(pieces, c, length, f2c_boustrophedon)
    rows.append(row(f"(a) boustrophedon + Dubins, {tag}", lane_m, turn_m, t_matrix + time.perf_counter() - t0,
                    key="bous", seq=seq))
    if len(pieces) <= max_exact:
        t0 = time.perf_counter()
        cost, seq = held_karp(c)
        rows.append(row(f"(b) exact lane-order optimum, {tag}", float(length[::2].sum()), cost,
                        t_matrix + time.perf_counter() - t0, key="opt", seq=seq))
    else:
        rows.append({"planner": f"(b) exact lane-order optimum, {tag}", "key": "opt", "na": True,
                     "lanes": len(pieces), "why": f"n/a ({len(pieces)} lanes > {max_exact})"})
    if not with_f2c:
        return rows
    for key, label, order in (("snake", "(c) F2C SnakeOrder", f2c_snake),
                              ("spiral", f"(c) F2C SpiralOrder({F2C_SPIRAL_SIZE})", f2c_spiral)):
        t0 = time.perf_counter()
        lane_m, turn_m, seq = ordered(pieces, c, length, order)
        rows.append(row(f"{label}, {tag}", lane_m, turn_m, t_matrix + time.perf_counter() - t0, key=key, seq=seq))
    # F2C-like own layout: its angle and swaths, no lead, boustrophedon, Dubins at this radius
    t0 = time.perf_counter()
    angle = f2c_angle(r.spec.cover.field, SPACING_M)
    own = f2c_swaths(r.spec.cover.field, angle, SPACING_M)
    c2, length2 = join_matrix(own, 0.0, radius)
    lane_m, turn_m, seq = ordered(own, c2, length2, f2c_boustrophedon)
    wall = time.perf_counter() - t0
    ev = judge_path(r.spec, own, seq, radius, 0.0)
    label = f"{len(own)} swath{'s' if len(own) != 1 else ''} at bearing {bearing_of(angle):.0f} deg"
    rows.append({"planner": f"(c) F2C-like own layout: {label}, boustrophedon, {tag}", "key": "f2c_own",
                 "lanes": len(own), "lane_m": lane_m, "turn_m": turn_m, "total_m": lane_m + turn_m,
                 "coverage": ev["coverage_rate"], "cv": ev["deposition"]["cv"], "outside_m2": ev["sprayed_outside_m2"],
                 "outside_share": ev["mass_outside_share"], "wall_s": wall})
    return rows


def verdicts(a: dict, peers: list[dict], field: str, at_rmin: bool) -> str:
    by = {p["key"]: p for p in peers}
    out = []
    b = by["bous"]
    d = (a["total_m"] - b["total_m"]) / b["total_m"]
    out.append(f"<= bous: {'yes' if d <= SAMPLING_TOL else 'NO'} ({100 * d:+.1f} %)")
    o = by["opt"]
    if o.get("na"):
        out.append("opt: n/a")
    else:
        d = (a["total_m"] - o["total_m"]) / o["total_m"]
        out.append(f"within 2 % of opt: {'yes' if d <= 0.02 else 'NO'} ({100 * d:+.1f} %)")
    out.append(f"cov >= 0.99: {'yes' if a['coverage'] >= 0.99 else 'NO'}")
    out.append(f"CV <= 0.25: {'yes' if a['cv'] <= 0.25 else 'NO'}")
    if field == "rect-300x200" and at_rmin:
        out.append(f"<= 3,319 m: {'yes' if a['total_m'] <= F2C_PUBLISHED_M else 'NO'} ({a['total_m']:,.0f} m)")
    return "; ".join(out)


# --------------------------------------------------------------------------------------------
# Self-checks

def self_check(thorough: bool = False) -> list[str]:
    """Failures (empty when all pass) of: Held-Karp against brute force; Fields2Cover's orders
    against its unit tests; Dubins against closed forms and Fields2Cover's documented turn."""
    from agrifly import FixedWing
    from agrifly.mission import dubins

    bad = []
    rng = np.random.default_rng(26)
    trials = 40 if thorough else 6
    for t in range(trials):
        n = 3 + t % 2 if not thorough else 3 + t % 3
        if t % 3 == 2:  # any asymmetric cost matrix: the DP's bookkeeping alone
            c = rng.uniform(1.0, 100.0, (2 * n, 2 * n))
            lane = np.arange(2 * n) // 2
            c[lane[:, None] == lane[None, :]] = np.inf
        else:  # parallel lanes of random extents and gaps, Dubins joins at a random radius
            ys = np.cumsum(rng.uniform(5.0, 60.0, n))
            x0 = rng.uniform(-50.0, 50.0, n)
            pieces = [Piece(np.array([x0[i], ys[i]]), np.array([x0[i] + rng.uniform(20, 300), ys[i]]), i, 0)
                      for i in range(n)]
            c, _ = join_matrix(pieces, rng.uniform(0, 15), rng.uniform(10, 60))
        hk, seq = held_karp(c)
        bf, _ = brute_force(c)
        again = float(sum(c[i, j] for i, j in itertools.pairwise(seq)))
        if not (abs(hk - bf) <= 1e-9 * max(1.0, bf) and abs(again - hk) <= 1e-9 * max(1.0, hk)
                and sorted(np.array(seq) // 2) == list(range(n))):
            bad.append(f"Held-Karp {hk:.6f} (its order {again:.6f}) != brute force {bf:.6f} on {n} lanes, trial {t}")
    # Fields2Cover's unit tests (tests/cpp/route_planning/*_order_test.cpp), ids 1..n there
    def one(seq):
        return [k + 1 for k in seq]

    for n in (10, 99):  # swaths 1 m long, 1 m apart: DirectDistPathObj = n lengths + the gaps = 3 (n - 1)
        s = one(f2c_snake(n))
        direct = n + sum(abs(a - b) for a, b in itertools.pairwise(s))
        if s[:3] != [1, 3, 5] or s[-1] != 2 or sorted(s) != list(range(1, n + 1)) or direct != 3 * (n - 1):
            bad.append(f"snake order of {n}: {s[:5]}...{s[-2:]}, direct distance {direct} != {3 * (n - 1)}")
    expect = {(10, 6): [1, 6, 2, 5, 3, 4, 7, 10, 8, 9], (10, 5): [1, 5, 2, 4, 3, 10, 6, 9, 7, 8],
              (10, 2): list(range(1, 11)), (10, 10): [1, 10, 2, 9, 3, 8, 4, 7, 5, 6]}
    for (n, size), want in expect.items():
        got = one(f2c_spiral(n, size))
        if got != want:
            bad.append(f"spiral order of {n}, size {size}: {got} != {want}")
    tut = one(f2c_spiral(12, 6))
    if tut[:10] != [1, 6, 2, 5, 3, 4, 7, 12, 8, 11]:  # docs/source/tutorials/route_planning.rst
        bad.append(f"spiral order (tutorial): {tut}")
    # Dubins: Fields2Cover's documented turn (objective_functions.rst: swaths 1 apart, r 0.5: pi/2)
    got = float(dubins.shortest([0.0, 1.0], math.pi / 2, [1.0, 1.0], -math.pi / 2, 0.5)[0])
    if abs(got - math.pi / 2) > 1e-9:
        bad.append(f"Dubins U-turn, 1 m apart at r 0.5: {got} != pi/2 (Fields2Cover's tutorial)")
    r = FixedWing().r_min_m
    for s in (2 * r, 2 * r + 37.0):  # spacing >= 2R: a semicircle and the straight between
        got = float(dubins.shortest([0.0, 0.0], 0.0, [0.0, s], math.pi, r)[0])
        if abs(got - (math.pi * r + s - 2 * r)) > 1e-6:
            bad.append(f"Dubins U-turn {s:.1f} m apart at R {r:.1f}: {got:.4f} != {math.pi * r + s - 2 * r:.4f}")
    # the swath generator: ceil(H / w) lines
    from agrifly.spray.target import Field
    for h in (200.0, 40.0, 100.0, 57.4):
        f = Field.from_vertices(_rect(0, 0, 300, h))
        ys = sorted({round(float(p.a[1]), 6) for p in f2c_swaths(f, 0.0, SPACING_M)})
        want = [y for y in (SPACING_M * (k + 0.5) for k in range(math.ceil(h / SPACING_M - 1e-12))) if y < h]
        if not np.allclose(ys, want):
            bad.append(f"F2C swaths over {h} m: {ys} != {want}")
    return bad


# --------------------------------------------------------------------------------------------
# Report

def fmt(v, spec="{:.0f}"):
    return "" if v is None else spec.format(v)


HEADER = ("| planner | lanes | lane m | turn m | total m | coverage | CV | off-field spray m^2 (liquid) | wall s | "
          "verdict |")
RULE = "|---|---|---|---|---|---|---|---|---|---|"


def table_row(p: dict, verdict: str = "") -> str:
    if p.get("na"):
        return f"| {p['planner']} | {p['lanes']} | | | {p['why']} | | | | | |"
    if p.get("published"):
        return (f"| {p['planner']} | {p['lanes']} | | | {p['total_m']:,.0f} | | | | | "
                f"published, not measured |")
    same = p["coverage"] is None
    cov = "= agrifly (same lanes)" if same else f"{p['coverage']:.4f}"
    cv = "" if same else f"{p['cv']:.3f}"
    out = "" if same else f"{p['outside_m2']:,.0f} ({100 * p['outside_share']:.1f} %)"
    return (f"| {p['planner']} | {p['lanes']} | {p['lane_m']:,.0f} | {p['turn_m']:,.0f} | {p['total_m']:,.0f} | "
            f"{cov} | {cv} | {out} | {p['wall_s']:.3f} | {verdict} |")


def measure(names: list[str], max_exact: int) -> dict:
    from agrifly import FixedWing

    terrain = flat_terrain()
    ac = FixedWing()
    results = []
    warm = make_field("square-100")
    run_agrifly(terrain, warm, 1.0)  # warm-up, not measured (imports, caches)
    for name in names:
        field = make_field(name)
        r1, w1 = run_agrifly(terrain, field, 1.0)
        a1 = agrifly_row("agrifly, turns at R_min (factor 1.0)", r1, w1)
        p1 = peer_rows(r1, max_exact, "R_min", with_f2c=True)
        r2, w2 = run_agrifly(terrain, field, 1.2)
        a2 = agrifly_row("agrifly, default turns (factor 1.2)", r2, w2)
        p2 = peer_rows(r2, max_exact, "1.2 R_min, its lanes", with_f2c=False)
        case = {"name": name, "description": FIELDS[name][0], "area_ha": field.area_m2 / 1e4,
                "agrifly_rmin": a1, "peers_rmin": p1, "agrifly_default": a2, "peers_default": p2,
                "verdict_rmin": verdicts(a1, p1, name, True), "verdict_default": verdicts(a2, p2, name, False)}
        results.append(case)
        print(f"{name}: agrifly {a1['total_m']:,.0f} m ({a1['lanes']} lanes) at R_min, {a2['total_m']:,.0f} m at "
              f"1.2 R_min; " + ", ".join(f"{p['key']} {p['total_m']:,.0f}" for p in p1 if not p.get("na"))
              + f"; {case['verdict_rmin']}", file=sys.stderr, flush=True)
    src = ROOT / "src" / "agrifly"
    tree = hashlib.sha256(b"".join(f.read_bytes() for f in sorted(src.rglob("*.py")))).hexdigest()[:12]

    def git(*a):
        try:
            return subprocess.run(["git", "-C", str(ROOT), *a], check=False, capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    return {"date": time.strftime("%Y-%m-%d"), "machine": platform.machine(), "cores": os.cpu_count(),
            "python": platform.python_version(), "commit": git("rev-parse", "--short", "HEAD"),
            "dirty": bool(git("status", "--porcelain", "--untracked-files=no")), "tree": tree,
            "r_min_m": ac.r_min_m, "swath_m": ac.swath_m, "cases": results}


def render(record: dict, command: str) -> str:
    head = (f"Measured {record['date']} on {record['machine']}, {record['cores']} cores, Python {record['python']}, "
            f"agrifly at commit {record['commit']}"
            f"{' with uncommitted changes in the working tree' if record['dirty'] else ''} (its src .py files hash "
            f"to {record['tree']}): `{command}`.  Default aircraft: R_min {record['r_min_m']:.2f} m, swath "
            f"{record['swath_m']:g} m; lanes {SPACING_M} m apart (agrifly fits them to at most that).")
    columns = ("| field | agrifly lanes | agrifly @R_min | (a) boustrophedon | (b) exact optimum | F2C snake | "
               "F2C spiral | F2C-like own layout (swaths) | agrifly @1.2 R_min | verdict at R_min |")
    out = [head, "", "### Summary (lanes + turns, m; peers over agrifly's lanes at the same radius)", "", columns,
           "|---|---|---|---|---|---|---|---|---|---|"]
    for case in record["cases"]:
        by = {p["key"]: p for p in case["peers_rmin"]}

        def t(key, by=by):
            p = by[key]
            return "n/a" if p.get("na") else f"{p['total_m']:,.0f}"

        own = by["f2c_own"]
        a1, a2 = case["agrifly_rmin"], case["agrifly_default"]
        out.append(f"| {case['name']} | {a1['lanes']} | {a1['total_m']:,.0f} | {t('bous')} | {t('opt')} | "
                   f"{t('snake')} | {t('spiral')} | {own['total_m']:,.0f} ({own['lanes']}) | {a2['total_m']:,.0f} | "
                   f"{case['verdict_rmin']} |")
    out += ["", "### Targets missed", ""]
    missed = []
    for case in record["cases"]:
        for which, key in (("at R_min", "verdict_rmin"), ("at 1.2 R_min", "verdict_default")):
            miss = [v for v in case[key].split("; ") if ": NO" in v]
            if miss:
                missed.append(f"* {case['name']} {which}: " + "; ".join(m.replace(": NO", "") for m in miss))
    out += missed or ["* none"]
    for case in record["cases"]:
        if case["name"] == "rect-300x200":
            own = {p["key"]: p for p in case["peers_rmin"]}["f2c_own"]
            share = 100 * (own["total_m"] - F2C_PUBLISHED_M) / F2C_PUBLISHED_M
            out += ["", (f"The F2C-like own layout of the 300 x 200 m rectangle ({own['lanes']} swaths, boustrophedon, "
                         f"Dubins at R_min, computed here) comes to {own['total_m']:,.1f} m, against the issue's "
                         f"{F2C_PUBLISHED_M:,.0f} m for Fields2Cover 2.1 ({share:+.2f} %).")]
    for case in record["cases"]:
        a1, a2 = case["agrifly_rmin"], case["agrifly_default"]
        out += ["", f"### {case['name']}: {case['description']}, {case['area_ha']:.1f} ha", "", HEADER, RULE,
                table_row(a1, case["verdict_rmin"])]
        out += [table_row(p) for p in case["peers_rmin"]]
        if case["name"] == "rect-300x200":
            out.append(table_row({"planner": "(c) Fields2Cover 2.1: 7 swaths, boustrophedon, Dubins at R_min "
                                             "(the issue's figure)", "lanes": 7, "total_m": F2C_PUBLISHED_M,
                                  "published": True}))
        out.append(table_row(a2, case["verdict_default"]))
        out += [table_row(p) for p in case["peers_default"]]
        notes = []
        for a in (a1, a2):
            notes.append(f"agrifly at {a['radius_m']:.1f} m: lane spacing {a['spacing_m']:.2f} m, lane bearing "
                         f"{fmt(a['bearing'], '{:.0f}')} deg, flown order {a['order']} (skip {a['skip']}); its "
                         f"legs and Dubins joins recomputed: {a['analytic_m']:,.1f} m against {a['total_m']:,.1f} m "
                         f"from the samples (3D {a['total_3d_m']:,.1f} m; lowest height above ground "
                         f"{fmt(a['agl_m'][0], '{:.1f}')} m in the turns, {a['agl_m'][1]:.1f} m on the legs)"
                         + ("; a transit lies between its lanes" if a["transit_inside"] else "")
                         + (f"; its path misses the first entry or last exit by {a['ends_off_m']:.2f} m"
                            if a["ends_off_m"] > 0.5 else ""))
        out += [""] + [f"* {n}" for n in notes]
    return "\n".join(out) + "\n"


METHOD = """# Coverage on flat fields: agrifly against boustrophedon, the exact lane-order optimum and Fields2Cover

Issue 26, item 3. `benchmarks/coverage_peer.py` plans whole-field spray missions (`agrifly cover`)
on flat fields and sets the part that covers the field, from the first lane's entry to the last
lane's exit, against three peers flying the same lanes at the same turn radius. Rerun:

    python benchmarks/coverage_peer.py --write docs/coverage-peer.md

(`--fields rect-300x200,hole` a subset; `--quick` the 300 x 200 m rectangle and the strip;
`--max-exact N` the most lanes the exact optimum is computed for, default 14; `--self-check`
only the self-checks.) Under a minute on 2 cores.

## What is measured

**Ground, aircraft, fields.** A flat 1.5 km square at 0 m (`GridTerrain`, 10 m nodes), home at
(-150, -150) 10 m up, the default aircraft (`agrifly.FixedWing()`: 15 m/s, 35 deg bank, R_min
32.77 m, 20 m swath), lanes at most 28.7 m apart on every field (`lane_spacing_m=28.7`; agrifly
fits the spacing to the field, at most that). Fields in local metres: rectangles 300 x 200 (the
issue's case), 600 x 100 and 200 x 600, a 100 x 100 square, an L (300 x 300, arms 120 m wide), a
300 x 300 square with a 60 x 60 hole in the middle, a strip 40 m wide and 500 m long.

**agrifly** runs in the benchmark's process as `agrifly.cover(terrain, field, home=...,
lane_spacing_m=28.7, turn_radius_factor=F)`, once with F = 1.0 (headland turns at R_min, the
radius every peer uses: the like-for-like row) and once at its default F = 1.2, after one
unmeasured warm-up. From its path samples between the first lane entry and the last lane exit
(the transits from and to home left out): *lane m* the samples on its flown legs (the lane and
the lead past both ends, both ends of a segment within 1 mm of a leg), *turn m* every other
segment in between (horizontal lengths, as the peers' are; the 3D length, longer because
agrifly's vertical profile leaves the spray height in the turns, is in the notes with the lowest
height flown); *lanes* its lane count; *coverage* (the coverage rate), *CV* (of the deposit over
the field) and *off-field spray* (area sprayed outside the field and the share of the liquid
landing there) from its own evaluation; *wall s* the wall time of `cover()` (transit planning and the
evaluation included). The notes under each table recompute agrifly's flown order from its legs
and Dubins joins as a check on the sampled lengths.

**Peers, over agrifly's lanes.** The lanes agrifly laid (`CoverResult.lanes`: the same count and
positions), each flown straight the same lead past both ends (`CoverResult.legs`), joined by the
shortest Dubins path at the same radius (`agrifly.mission.dubins.shortest`: a loop or "bulb" CCC
turn where 2 R exceeds the spacing). Lane m is the legs, turn m the joins; coverage, CV and
off-field spray are agrifly's (the same sprayed pieces); wall s is the peer's computation.

* **(a) boustrophedon with Dubins loop turns**: the lanes in row order, each opposite to the one
  before. A field of one boustrophedon cell is flown 0, 1, 2, ...; the field with the hole has
  four cells (below, left, right, above the hole), each flown in row order, chained nearest cell
  first from the best start. Of the 4 start variants (from either end, first lane either way)
  the shortest.
* **(b) the exact optimum of the lane-order problem**: every lane's place in the order and its
  direction chosen to minimise the sum of the Dubins joins (the lanes are a constant), an open
  path with free ends. Solved exactly by Held-Karp dynamic programming over subsets (state:
  subset of lanes flown, last lane, its direction; 2^n x 2n states, each layer of subsets
  vectorised with numpy), written in the benchmark as an independent oracle (agrifly's own lane
  optimiser is not used). Up to `--max-exact` lanes (14: 2^14 x 28 states); "n/a" above. At every
  start the solver is checked against brute force over all permutations x directions on 3-4
  lanes (random parallel lanes with Dubins joins, and random cost matrices). It is the best
  order of the lanes agrifly laid, not of every layout: fewer or other lanes can be shorter (the
  F2C-like own layout below shows one).
* **(c) Fields2Cover** (Gonzalo Mier et al., Wageningen University; github.com/Fields2Cover/Fields2Cover,
  read at commit 92b9f2fc, whose `package.xml` says 2.0.0; PyPI lists 2.1.0). It could not be run
  here: the package index this machine reaches has no distribution of it, and its CMake build
  downloads OR-tools. Its route patterns are re-implemented step by step from its source, and the
  self-check reproduces the expected orders of its unit tests:
  * `src/fields2cover/route_planning/boustrophedon_order.cpp`: `sortSwaths` is empty, the swaths
    are flown in their generated order;
  * `src/fields2cover/route_planning/snake_order.cpp`: `SnakeOrder::sortSwaths`, a sequence of
    `std::rotate` and `std::reverse` giving 0, 2, 4, ... and back along the odd ones (for 10
    swaths: 0 2 4 6 8 9 7 5 3 1; `tests/cpp/route_planning/snake_order_test.cpp`);
  * `src/fields2cover/route_planning/spiral_order.cpp`: `SpiralOrder(size)`, blocks of `size`
    swaths flown outside in (1, 6, 2, 5, 3, 4, 7, 12, 8, 11, ... for size 6, the tutorial's,
    `docs/source/tutorials/route_planning.rst`; the default size 2 is boustrophedon; the rest
    after the last full block is one more spiral; `tests/cpp/route_planning/spiral_order_test.cpp`);
  * `src/fields2cover/route_planning/single_cell_swaths_order_base.cpp`: `genSortedSwaths` sorts
    the swaths, applies one of 4 start variants (list reversed, first swath reversed), the
    pattern, then `Swaths::reverseDirOddSwaths` (`src/fields2cover/types/Swaths.cpp`: each swath
    opposite to the one before). The benchmark takes the shortest of the 4 variants. These
    patterns are single-cell; on the field with the hole they are applied per cell and the cells
    chained as in (a);
  * `src/fields2cover/swath_generator/swath_generator_base.cpp`: `generateSwaths` puts lines at
    0.5 w, 1.5 w, ... from the rotated field's lowest point while `H > y + 0.5 w` (`allow_overlap`
    false by default): ceil(H / w) lines, each cut by the cell (holes included). A last line
    beyond the field yields no swath (the 40 m strip gets one 28.7 m swath);
  * `src/fields2cover/swath_generator/brute_force.cpp` and
    `src/fields2cover/objectives/sg_obj/n_swath_modified.cpp`: the swath angle is tried every
    1 deg over the full turn, the default objective `NSwathModified` being the sum over every
    ring edge of `|e| |sin(angle - angle(e))| / (2 w)` (about the swath count), the first
    minimum kept.
  * `src/fields2cover/path_planning/path_planning.cpp`: `planPath` joins each swath's end point
    to the next one's start with the turn planner (Dubins by default), with no lead;
  * `src/fields2cover.cpp`, `include/fields2cover.h`: the one-call `planCovPath` defaults to a
    constant headland 3 swath widths wide, the brute-force angle with the `N_SWATH_MOD`
    objective, the `SHORTEST_ROUTE` route planner and Dubins turns; that route planner
    (`src/fields2cover/route_planning/route_planner_base.cpp`) asks OR-tools for the best order
    on a graph whose swath-to-swath costs are shortest distances along the headland ring, not
    the Dubins turns flown afterwards. It is not reproduced here; (b) is the exact optimum of
    the flown lengths instead.
  * Documented lengths: the tutorial `docs/source/tutorials/objective_functions.rst` gives a
    Dubins turn of pi/2 between two 1 m swaths 1 m apart at radius 0.5 ("3.57166 =~= 3.5708");
    the self-check reproduces it. No documented path length exists for these fields; the
    3,319 m for the 300 x 200 m rectangle (Fields2Cover 2.1, 7 swaths, boustrophedon, Dubins
    turns at R_min) is the issue's figure, quoted and marked "published, not measured".

  Rows: F2C SnakeOrder and F2C SpiralOrder(6) over agrifly's lanes, and the **F2C-like own
  layout**: the swaths its generator lays at its own angle (`NSwathModified`; no headland, as in
  the issue's figure), no lead past the swath ends, boustrophedon, Dubins at R_min; its coverage,
  CV and off-field spray are agrifly's evaluation of that flight (sprayer on along every swath,
  counted over 28.7 m lanes). It is not a like-for-like length: its lanes differ in number,
  direction and ends, and the table shows what that costs in coverage and CV.

**Verdicts** (agrifly rows; the issue's targets): lanes + turns at most the boustrophedon's over
the same lanes at the same radius (0.1 % allowed for the path sampling), within 2 % of the exact
optimum where computed, coverage >= 0.99, CV <= 0.25, and for the 300 x 200 m rectangle at R_min
a total of at most 3,319 m. The default-radius row (1.2 R_min) is judged against the same peers
at 1.2 R_min over its own lanes. Nothing is asserted: the table says where agrifly loses.

"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fields", default=None, help=f"comma-separated subset of: {','.join(FIELDS)}")
    ap.add_argument("--quick", action="store_true", help=f"smoke run: {', '.join(QUICK_FIELDS)}")
    ap.add_argument("--max-exact", type=int, default=14, help="most lanes for the exact optimum (default 14)")
    ap.add_argument("--self-check", action="store_true", help="run the self-checks at length and exit")
    ap.add_argument("--write", default=None, metavar="FILE", help="write the page (method and tables) to FILE")
    args = ap.parse_args()
    t0 = time.perf_counter()
    bad = self_check(thorough=args.self_check)
    if args.self_check:
        print("self-check: " + ("all passed" if not bad else "FAILED:\n  " + "\n  ".join(bad))
              + f" ({time.perf_counter() - t0:.1f} s)")
        return 1 if bad else 0
    if bad:
        print("self-check FAILED, nothing measured:\n  " + "\n  ".join(bad), file=sys.stderr)
        return 1
    names = list(QUICK_FIELDS) if args.quick else list(FIELDS)
    if args.fields:
        names = [n.strip() for n in args.fields.split(",") if n.strip()]
        unknown = [n for n in names if n not in FIELDS]
        if unknown:
            ap.error(f"unknown field(s) {', '.join(unknown)}; known: {', '.join(FIELDS)}")
    command = "python benchmarks/coverage_peer.py " + " ".join(sys.argv[1:])
    record = measure(names, args.max_exact)
    text = render(record, command.strip())
    print(text)
    print(f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    if args.write:
        write_page(args.write, METHOD, MARKER, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
