"""Sparrow search algorithm, Xue & Shen (2020), Systems Science & Control Eng. 8(1), 22-34.

The population is ranked by fitness each iteration.

* Producers (the best ``PD`` share, Eq. 3): with the alarm value ``R2 < ST``,
  ``X exp(-i / (alpha T))`` (i the rank, alpha uniform in (0, 1]); otherwise
  ``X + Q L`` (Q standard normal, L a row of ones).
* Scroungers (the rest, Eq. 4): the worse half (rank ``i > n/2``) fly off,
  ``Q exp((X_worst - X) / i^2)``; the others feed near the best producer X_P,
  ``X_P + |X - X_P| A^+ L`` with A a row of random +-1 and ``A^+ = A^T (A A^T)^-1``,
  which makes every dimension move by the same ``mean_j(A_j |X_j - X_P,j|)``.
* Scouts (a random ``SD`` share, Eq. 5): if ``f > f_best``,
  ``X_best + beta |X - X_best|`` (beta standard normal per element); otherwise
  ``X + K |X - X_worst| / ((f - f_worst) + eps)``, K uniform in [-1, 1].

ST = 0.8, PD = 0.2, SD = 0.2 (the authors' defaults).  As in the paper, the rules act
on the current positions with no greedy personal-best memory (the authors' code keeps
personal bests); scouts are evaluated again after the others, as in the code, so an
iteration costs ``pop + SD pop`` evaluations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Algorithm, Search, round_half_up


def producer_safe(position, rank, alpha, iters):
    """Eq. 3, no predator: ``X exp(-i / (alpha T))``."""
    return position * np.exp(-rank / (alpha * iters))


def scrounger_starving(position, worst, rank, q):
    """Eq. 4, worse half: ``Q exp((X_worst - X) / i^2)``."""
    return q * np.exp((worst - position) / rank**2)


def scrounger_feeding(position, best_producer, signs):
    """Eq. 4, better half: ``X_P + |X - X_P| A^+ L`` = ``X_P + mean_j(A_j |X_j - X_P,j|)``."""
    step = np.mean(np.abs(position - best_producer) * signs, axis=-1, keepdims=True)
    return best_producer + step


def scout(position, cost, best, best_cost, worst, worst_cost, beta, k, eps=1e-50):
    """Eq. 5, aware of danger: toward the best from the edge, a random step at the centre."""
    edge = best + beta * np.abs(position - best)
    centre = position + k * np.abs(position - worst) / ((cost - worst_cost) + eps)
    return np.where(cost > best_cost, edge, centre)


@dataclass(frozen=True, repr=False)
class SSA(Algorithm):
    """Sparrow search algorithm (ST = 0.8, PD = 0.2, SD = 0.2)."""

    name: str = "ssa"
    st: float = 0.8
    pd: float = 0.2
    sd: float = 0.2

    def evaluations_per_iteration(self, pop: int) -> int:
        return pop + max(1, round_half_up(self.sd * pop))

    def iterate(self, search: Search, state: dict) -> None:
        runs, pop, dim = search.runs, search.pop, search.dim
        ar = np.arange(runs)[:, None]
        n_prod = max(1, round_half_up(self.pd * pop))
        n_scout = max(1, round_half_up(self.sd * pop))
        order = np.argsort(state["cost"], axis=1, kind="stable")
        X = state["x"][ar, order]  # ranked positions (runs, pop, D), best first
        F = state["cost"][ar, order]
        worst, worst_cost = X[:, -1:], F[:, -1:, None]
        best, best_cost = search.best_x[:, None], search.best_cost[:, None, None]
        rank = np.arange(1, pop + 1, dtype=float)[:, None]  # 1-based rank (pop, 1)

        # producers, Eq. 3
        alarm = search.uniform(1)[:, :, None]
        alpha = 1.0 - search.uniform(n_prod)[..., None]  # in (0, 1]
        q = search.normal(n_prod)[..., None]
        Xp = X[:, :n_prod]
        prod = np.where(alarm < self.st, producer_safe(Xp, rank[:n_prod], alpha, search.iters), Xp + q)
        Y, G = X.copy(), F.copy()
        Y[:, :n_prod] = search.clip(prod)
        G[:, :n_prod] = search.evaluate(Y[:, :n_prod])
        best_producer = Y[ar, np.argmin(G[:, :n_prod], axis=1)[:, None]]  # (runs, 1, D)

        # scroungers, Eq. 4
        n_scr = pop - n_prod
        if n_scr:
            Xs = X[:, n_prod:]
            rs = rank[n_prod:]
            signs = np.where(search.uniform(n_scr, dim) < 0.5, -1.0, 1.0)
            q = search.normal(n_scr)[..., None]
            starving = rs > pop / 2.0
            scr = np.where(starving, scrounger_starving(Xs, worst, rs, q), scrounger_feeding(Xs, best_producer, signs))
            Y[:, n_prod:] = search.clip(scr)
            G[:, n_prod:] = search.evaluate(Y[:, n_prod:])

        # scouts, Eq. 5: a random subset, computed from the positions at the start
        chosen = np.argsort(search.uniform(pop), axis=1)[:, :n_scout]
        Xc, Fc = X[ar, chosen], F[ar, chosen][..., None]
        beta = search.normal(n_scout, dim)
        k = 2.0 * search.uniform(n_scout)[..., None] - 1.0
        sc = search.clip(scout(Xc, Fc, best, best_cost, worst, worst_cost, beta, k))
        Y[ar, chosen] = sc
        G[ar, chosen] = search.evaluate(sc)
        state["x"], state["cost"] = Y, G
