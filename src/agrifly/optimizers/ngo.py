"""Northern goshawk optimisation, Dehghani, Hubalovsky & Trojovsky (2021), IEEE Access 9.

Phase 1, prey identification (exploration, Eq. 4-5): each goshawk picks a random other
member as prey P; ``x + r (P - I x)`` if the prey is better, else ``x + r (x - P)``,
r uniform per element, I in {1, 2} per goshawk; kept if better.
Phase 2, chase (exploitation, Eq. 6-7): ``x + R (2 r - 1) x`` with
``R = 0.02 (1 - t/T)``; kept if better.  Two evaluations per member per iteration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Algorithm, Search


def prey_attack(position, cost, prey, prey_cost, r, intensity):
    """Eq. 4: toward a better prey, away from a worse one."""
    toward = position + r * (prey - intensity * position)
    away = position + r * (position - prey)
    return np.where(prey_cost < cost, toward, away)


def chase(position, r, t, iters, radius=0.02):
    """Eq. 6: ``x + R (2 r - 1) x`` with ``R = 0.02 (1 - t/T)``."""
    return position + radius * (1.0 - t / iters) * (2.0 * r - 1.0) * position


def greedy(state: dict, candidates: np.ndarray, costs: np.ndarray) -> None:
    """Replace positions whose candidate is better (in place)."""
    better = costs < state["cost"]
    state["x"][...] = np.where(better[..., None], candidates, state["x"])
    state["cost"][...] = np.where(better, costs, state["cost"])


@dataclass(frozen=True, repr=False)
class NGO(Algorithm):
    """Northern goshawk optimisation (R = 0.02 (1 - t/T))."""

    name: str = "ngo"
    radius: float = 0.02

    def evaluations_per_iteration(self, pop: int) -> int:
        return 2 * pop

    def iterate(self, search: Search, state: dict) -> None:
        runs, pop, dim = search.runs, search.pop, search.dim
        ar = np.arange(runs)[:, None]
        x, cost = state["x"], state["cost"]
        # one draw per iteration: r of phase 1 and of phase 2, the prey, and I
        u = search.uniform(2 * pop * dim + 2 * pop)
        r1 = u[:, : pop * dim].reshape(runs, pop, dim)
        r2 = u[:, pop * dim : 2 * pop * dim].reshape(runs, pop, dim)
        pick = u[:, 2 * pop * dim :].reshape(runs, 2, pop)
        offset = np.minimum(1 + np.floor(pick[:, 0] * (pop - 1)).astype(np.intp), pop - 1)
        prey_index = (np.arange(pop) + offset) % pop  # a random other member, never itself
        intensity = np.where(pick[:, 1] < 0.5, 1.0, 2.0)[..., None]  # I in {1, 2}
        prey, prey_cost = x[ar, prey_index], cost[ar, prey_index]
        cand = search.clip(prey_attack(x, cost[..., None], prey, prey_cost[..., None], r1, intensity))
        greedy(state, cand, search.evaluate(cand))
        cand = search.clip(chase(state["x"], r2, search.t, search.iters, self.radius))
        greedy(state, cand, search.evaluate(cand))
