"""The order and direction in which a mission flies its lanes: the shortest tour over the lanes' ends.

Every lane is flown whole, in one of its two directions, from its entry to its exit
(:func:`~agrifly.mission.lanes.flown`); between two lanes the aircraft flies the shortest
Dubins path at the turn radius (:mod:`agrifly.mission.dubins`).  The lanes' own length is
the same in every order, so the mission is shortest when the sum of the joins is, plus the
straight legs from the start to the first lane and from the last lane to the end (the
transits are planned later; their straight-line length stands in for them here).

That is a generalised travelling-salesman problem: a cluster of two directed nodes per lane,
one of them visited.  It is solved

* exactly, for up to :data:`EXACT_LANES` lanes, by Held-Karp dynamic programming over subsets
  of lanes (M. Held and R. M. Karp, "A dynamic programming approach to sequencing problems",
  J. SIAM 10, 1962): ``O(2^n n^2)`` time, vectorised over each layer of subsets of one size;
* above that, by OR-tools' routing solver (the extra ``routing``) with one
  disjunction per lane (visit exactly one of its two directions), guided local search from
  the best racetrack order for a bounded number of solutions (so the same order on every
  machine); without OR-tools, by the racetrack orders alone.

Whatever solves it, the result is never longer than the best racetrack order (the skip
patterns of :func:`~agrifly.mission.lanes.racetrack`, compared by the same cost), so the
choice can only shorten a mission.
"""

from __future__ import annotations

import numpy as np

from ..errors import install_extra
from . import dubins

#: Largest number of lanes ordered exactly (Held-Karp: 2^14 subsets x 28 nodes).
EXACT_LANES = 14
#: Solutions OR-tools' search may visit above :data:`EXACT_LANES` lanes: a count, not a time,
#: so that the order is the same on every machine.
ROUTING_SOLUTIONS = 100
#: Wall-clock cap (s) of that search, a safety net only (reached on a slow machine, the order
#: would depend on its speed).
ROUTING_TIME_CAP_S = 10.0


def join_costs(nodes, radius: float, pair_penalty=None) -> np.ndarray:
    """Dubins length (m) from each directed lane's exit to each other's entry.

    Parameters
    ----------
    nodes : list of Leg, length 2n
        Every lane flown forward and backward, ``nodes[2 i + d]`` (``d`` 0 forward: :attr:`Leg.node`).
    radius : float
        Turn radius (m).
    pair_penalty : callable, optional
        ``pair_penalty([leg_a, leg_b]) -> metres`` added to that join (a turn through a
        no-fly zone's margin).

    Returns
    -------
    ndarray, shape (2n, 2n)
        ``C[2i + d, 2j + e]``: from lane ``i`` flown in direction ``d`` (0 forward) to lane ``j``
        in direction ``e``; infinite from a lane to itself.
    """
    ex = np.array([g.exit for g in nodes])
    en = np.array([g.entry for g in nodes])
    hx = np.array([g.heading for g in nodes])
    m = len(nodes)
    c = dubins.shortest(np.broadcast_to(ex[:, None], (m, m, 2)), np.broadcast_to(hx[:, None], (m, m)),
                        np.broadcast_to(en[None], (m, m, 2)), np.broadcast_to(hx[None], (m, m)), radius)[0]
    if pair_penalty is not None:
        for a in range(m):
            for b in range(m):
                if a // 2 != b // 2:
                    c[a, b] += float(pair_penalty([nodes[a], nodes[b]]))
    lane = np.arange(m) // 2
    c[lane[:, None] == lane[None, :]] = np.inf
    return c


def tour_cost(tour, costs, start, end) -> float:
    """Length (m) of the joins of a tour of directed nodes, with its start and end legs."""
    tour = list(tour)
    inner = sum(float(costs[a, b]) for a, b in zip(tour, tour[1:]))
    return float(start[tour[0]]) + inner + float(end[tour[-1]])


def held_karp(costs, start, end) -> list[int]:
    """The shortest tour visiting every lane once, in one direction each (exact).

    Parameters
    ----------
    costs : ndarray, shape (2n, 2n)
        :func:`join_costs`.
    start, end : ndarray, shape (2n,)
        Cost of beginning at and of finishing after each directed node.

    Returns
    -------
    list of int
        Directed nodes ``2 i + d`` in flying order.
    """
    m = costs.shape[0]
    n = m // 2
    lane_bit = 1 << (np.arange(m) // 2)
    full = (1 << n) - 1
    masks = np.arange(1 << n)
    count = np.zeros(1 << n, dtype=np.int64)
    for i in range(n):
        count += (masks >> i) & 1
    best = np.full((1 << n, m), np.inf)
    parent = np.full((1 << n, m), -1, dtype=np.int64)
    best[lane_bit, np.arange(m)] = start
    into = costs.T  # into[v, u]: from u to v
    for k in range(2, n + 1):
        layer = masks[count == k]
        has = (layer[:, None] & lane_bit[None, :]) != 0  # (L, m): node v's lane is in the subset
        prev = layer[:, None] ^ lane_bit[None, :]  # the subset before v
        cand = best[prev] + into[None]  # (L, m_v, m_u)
        u = np.argmin(cand, axis=2)
        val = np.take_along_axis(cand, u[..., None], axis=2)[..., 0]
        val[~has] = np.inf
        best[layer] = val
        parent[layer] = np.where(has, u, -1)
    last = int(np.argmin(best[full] + end))
    tour, mask = [last], full
    while True:
        p = int(parent[mask, tour[-1]])
        if p < 0:
            break
        mask ^= int(lane_bit[tour[-1]])
        tour.append(p)
    return tour[::-1]


def routed(costs, start, end, initial, solutions: int = ROUTING_SOLUTIONS) -> list[int] | None:
    """A tour by OR-tools' routing solver from ``initial``; None without OR-tools or a solution."""
    try:
        from ortools.constraint_solver import pywrapcp, routing_enums_pb2  # lazy: optional extra "routing"
    except ImportError:
        return None
    m = costs.shape[0]
    depot = m  # a virtual node: start and end costs are the depot's arcs
    scale = 100.0  # centimetres: the solver takes integer arc costs
    big = int(1e9)
    arc = np.full((m + 1, m + 1), 0, dtype=np.int64)
    finite = np.where(np.isfinite(costs), costs, big / scale)
    arc[:m, :m] = np.rint(finite * scale).astype(np.int64)
    arc[depot, :m] = np.rint(np.asarray(start) * scale).astype(np.int64)
    arc[:m, depot] = np.rint(np.asarray(end) * scale).astype(np.int64)
    manager = pywrapcp.RoutingIndexManager(m + 1, 1, depot)
    routing = pywrapcp.RoutingModel(manager)
    # a matrix, not a Python callback: the search asks for arc costs millions of times
    routing.SetArcCostEvaluatorOfAllVehicles(routing.RegisterTransitMatrix(arc.tolist()))
    for lane in range(m // 2):  # one direction of each lane; dropping both would cost more than any tour
        routing.AddDisjunction([manager.NodeToIndex(2 * lane), manager.NodeToIndex(2 * lane + 1)], big, 1)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    params.solution_limit = int(solutions)
    params.time_limit.FromMilliseconds(int(1000 * ROUTING_TIME_CAP_S))
    routing.CloseModel()
    first = routing.ReadAssignmentFromRoutes([[manager.NodeToIndex(v) for v in initial]], True)
    solution = (routing.SolveFromAssignmentWithParameters(first, params) if first
                else routing.SolveWithParameters(params))
    if solution is None:
        return None
    tour, index = [], routing.Start(0)
    while not routing.IsEnd(index):
        node = manager.IndexToNode(index)
        if node != depot:
            tour.append(node)
        index = solution.Value(routing.NextVar(index))
    return tour if len(tour) == m // 2 else None


def shortest_tour(costs, start, end, initial) -> tuple[list[int], str]:
    """The tour :func:`held_karp` finds (up to :data:`EXACT_LANES` lanes) or :func:`routed`, never
    longer than ``initial``; and how it was found."""
    n = costs.shape[0] // 2
    if n <= 1:
        tour, how = [int(np.argmin(np.asarray(start) + np.asarray(end)))], "exact"
    elif n <= EXACT_LANES:
        tour, how = held_karp(costs, start, end), "exact (Held-Karp)"
    else:
        tour, how = routed(costs, start, end, initial), "OR-tools routing (guided local search)"
        if tour is None:
            tour, how = list(initial), f"best racetrack order ({install_extra('routing')} to optimise it)"
    if tour_cost(initial, costs, start, end) < tour_cost(tour, costs, start, end):
        tour, how = list(initial), "best racetrack order"
    return tour, how
