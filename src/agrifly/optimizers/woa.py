"""Whale optimisation algorithm, Mirjalili & Lewis (2016), Adv. Eng. Software 95, 51-67.

Per whale and iteration: ``A = 2 a r1 - a``, ``C = 2 r2`` (Eq. 2.3-2.4), ``a`` falling
linearly from 2 toward 0, ``p`` and ``l`` uniform.  With ``p < 0.5`` the whale encircles
the best (``|A| < 1``, Eq. 2.1-2.2) or searches around a random whale (``|A| >= 1``,
Eq. 2.7-2.8); otherwise it follows the spiral ``|X* - X| e^{b l} cos(2 pi l) + X*``
(Eq. 2.5) with b = 1.  ``l`` is uniform in [-1, 1] as the paper says (the authors' code
draws it from a shrinking interval).  A and C are one scalar per whale, as in the
authors' code: the paper's single test ``|A| < 1`` presumes a scalar.  No greedy
selection (the paper has none); the leader is the best point found so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import Algorithm, Search


def encircle(best, position, A, C):
    """Eq. 2.1-2.2: ``X* - A |C X* - X|`` (also Eq. 2.7-2.8 with a random whale as X*)."""
    return best - A * np.abs(C * best - position)


def spiral(best, position, l, b=1.0):
    """Eq. 2.5: ``|X* - X| e^{b l} cos(2 pi l) + X*``."""
    return np.abs(best - position) * np.exp(b * l) * np.cos(2.0 * math.pi * l) + best


@dataclass(frozen=True, repr=False)
class WOA(Algorithm):
    """Whale optimisation algorithm (a: 2 -> 0, spiral b = 1)."""

    name: str = "woa"
    b: float = 1.0

    def iterate(self, search: Search, state: dict) -> None:
        x = state["x"]
        runs, pop = search.runs, search.pop
        a = 2.0 * (1.0 - (search.t - 1) / search.iters)  # 2 at the first iteration, 2/T at the last
        u = search.uniform(4, pop, 1)  # one draw per whale for r1, r2, p and l
        A = 2.0 * a * u[:, 0] - a
        C = 2.0 * u[:, 1]
        p = u[:, 2]
        l = 2.0 * u[:, 3] - 1.0
        partner = search.integers(0, pop, pop)
        best = search.best_x[:, None]
        random_whale = x[np.arange(runs)[:, None], partner]
        # |A| < 1: encircle the best (Eq. 2.1-2.2); otherwise a random whale (Eq. 2.7-2.8)
        towards = encircle(np.where(np.abs(A) < 1.0, best, random_whale), x, A, C)
        x[...] = search.clip(np.where(p < 0.5, towards, spiral(best, x, l, self.b)))
        search.evaluate(x)
