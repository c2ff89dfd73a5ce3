"""Particle swarm optimisation (Kennedy & Eberhart 1995) with the paper's Table 4 parameters.

``v <- w v + c1 r1 (p - x) + c2 r2 (g - x)``, ``x <- x + v`` with w = 1, c1 = 1.5,
c2 = 2.0 (Table 4).  With w = 1 the swarm does not damp by itself, so velocities are
clamped to ``[-vmax, vmax]`` per dimension, ``vmax = 0.2 (ub - lb)`` (a common choice,
documented here; the paper gives none).  Velocities start at zero; positions are
clipped to the bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Algorithm, Search


def pso_velocity(velocity, position, personal_best, global_best, r1, r2, w=1.0, c1=1.5, c2=2.0):
    """The velocity update: ``w v + c1 r1 (p - x) + c2 r2 (g - x)``."""
    return w * velocity + c1 * r1 * (personal_best - position) + c2 * r2 * (global_best - position)


@dataclass(frozen=True, repr=False)
class PSO(Algorithm):
    """Particle swarm optimisation (w = 1, c1 = 1.5, c2 = 2.0, vmax = 0.2 of the range)."""

    name: str = "pso"
    w: float = 1.0
    c1: float = 1.5
    c2: float = 2.0
    vmax_fraction: float = 0.2

    def initialize(self, search: Search) -> dict:
        x = search.seeded(search.random_population())
        cost = search.evaluate(x)
        return {"x": x, "v": np.zeros_like(x), "pbest": x.copy(), "pcost": cost}

    def iterate(self, search: Search, state: dict) -> None:
        x, v, pbest, pcost = state["x"], state["v"], state["pbest"], state["pcost"]
        vmax = self.vmax_fraction * search.span
        r1 = search.uniform(search.pop, search.dim)
        r2 = search.uniform(search.pop, search.dim)
        gbest = search.best_x[:, None]
        v[...] = np.clip(pso_velocity(v, x, pbest, gbest, r1, r2, self.w, self.c1, self.c2), -vmax, vmax)
        x[...] = search.clip(x + v)
        cost = search.evaluate(x)
        better = cost < pcost
        pbest[...] = np.where(better[..., None], x, pbest)
        pcost[...] = np.where(better, cost, pcost)
