"""Coati optimisation algorithm, Dehghani, Montazeri, Trojovska & Trojovsky (2023),
Knowledge-Based Systems 259, 110011.  (Not the coyote or crayfish algorithms.)

Phase 1, hunting the iguana (exploration): the first half of the coatis climb toward
the iguana, the best member, ``x + r (Iguana - I x)`` (Eq. 4); the iguana then falls to
a random point ``lb + r (ub - lb)`` (Eq. 5) and each coati of the second half moves
toward it if it is better, else away: ``x + r (G - I x)`` or ``x + r (x - G)`` (Eq. 6).
Phase 2, escaping predators (exploitation): a local box ``[lb/t, ub/t]`` shrinking with
the iteration t (Eq. 9-10) and ``x + (1 - 2 r1)(lb/t + r2 (ub/t - lb/t))`` (Eq. 8).
Each phase keeps a move only if it improves (Eq. 7, 11).  r is uniform per element
(the paper's per-element notation; the authors' code draws one r per coati), I in
{1, 2} per coati.  Phase 2 candidates are clipped to the problem bounds as the paper
says (the authors' code clips them to the local box).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Algorithm, Search
from .ngo import greedy


def climb(position, iguana, r, intensity):
    """Eq. 4: ``x + r (Iguana - I x)``."""
    return position + r * (iguana - intensity * position)


def ground_attack(position, cost, iguana, iguana_cost, r, intensity):
    """Eq. 6: toward a better fallen iguana, away from a worse one."""
    return np.where(iguana_cost < cost, position + r * (iguana - intensity * position), position + r * (position - iguana))


def escape(position, lower, upper, t, r1, r2):
    """Eq. 8-10: ``x + (1 - 2 r1)(lb/t + r2 (ub/t - lb/t))``."""
    lo, hi = lower / t, upper / t
    return position + (1.0 - 2.0 * r1) * (lo + r2 * (hi - lo))


@dataclass(frozen=True, repr=False)
class COA(Algorithm):
    """Coati optimisation algorithm (Dehghani et al. 2023)."""

    name: str = "coa"

    def evaluations_per_iteration(self, pop: int) -> int:
        return pop + (pop - pop // 2) + pop

    def iterate(self, search: Search, state: dict) -> None:
        pop, dim = search.pop, search.dim
        half = pop // 2
        x, cost = state["x"], state["cost"]
        # one draw per iteration: r of phase 1, the fallen iguanas, r1 and r2 of phase 2, and I
        draw = search.uniform(4 * pop * dim + pop)
        u = draw[:, : 4 * pop * dim].reshape(search.runs, 4, pop, dim)
        intensity = np.where(draw[:, 4 * pop * dim :] < 0.5, 1.0, 2.0)[..., None]  # I in {1, 2}
        r = u[:, 0]
        cand = np.empty_like(x)
        cand[:, :half] = climb(x[:, :half], search.best_x[:, None], r[:, :half], intensity[:, :half])
        n_ground = pop - half
        fallen = search.lower + u[:, 1, :n_ground] * search.span
        fallen_cost = search.evaluate(fallen)
        cand[:, half:] = ground_attack(x[:, half:], cost[:, half:, None], fallen, fallen_cost[..., None],
                                       r[:, half:], intensity[:, half:])
        cand = search.clip(cand)
        greedy(state, cand, search.evaluate(cand))
        cand = search.clip(escape(state["x"], search.lower, search.upper, search.t, u[:, 2], u[:, 3]))
        greedy(state, cand, search.evaluate(cand))
