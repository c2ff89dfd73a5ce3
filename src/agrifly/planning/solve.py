"""The search for one plan: runs over seeds as one batch, restarts, the anytime stop, the polish.

:func:`solve` advances every seed's run together (``(runs, pop, dim)`` arrays, one generator
per run), stops each run on its own (:class:`Anytime`) and restarts the runs that end with
nothing flyable; :func:`polish` refines a run's best vector by a batched compass search.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Sequence

import numpy as np

from ..optimizers import Result, Search
from ..optimizers.base import Algorithm, Callback, Stopping, stopped
from .problem import PathProblem


class Anytime:
    """Per-run early stop for a batch: a run is done once its best is flyable and has
    not improved (relatively by more than ``1e-9``) for ``patience`` iterations, or when
    it has found nothing flyable by iteration ``give_up`` (so that it restarts sooner);
    its result is taken at that iteration, as if it had run alone.  All runs stop at
    the deadline (``time.perf_counter()`` value) if one is given.
    """

    def __init__(self, problem, patience: int | None, deadline: float | None, callback: Callback | None,
                 give_up: int | None = None):
        self.problem, self.patience, self.deadline, self.callback = problem, patience, deadline, callback
        self.give_up = give_up
        self.done: dict[int, Result] = {}
        self.last_best: np.ndarray | None = None
        self.since: np.ndarray | None = None

    def __call__(self, search: Search) -> bool:
        stop = bool(self.callback(search)) if self.callback is not None else False
        if self.deadline is not None and time.perf_counter() > self.deadline:
            return True
        if self.give_up is not None and search.t == self.give_up:
            self._end(search, [r for r in range(search.runs) if r not in self.done], flyable=False)
        if self.patience is None:
            return stop or len(self.done) == search.runs
        best = search.best_cost
        if self.last_best is None:
            self.last_best, self.since = best.copy(), np.zeros(search.runs, dtype=int)
        improved = best < self.last_best - 1e-9 * np.abs(self.last_best)
        self.since = np.where(improved, 0, self.since + 1)
        self.last_best = np.where(improved, best, self.last_best)
        self._end(search, [r for r in range(search.runs) if r not in self.done and self.since[r] >= self.patience],
                  flyable=True)
        return stop or len(self.done) == search.runs

    def _end(self, search: Search, runs: list[int], flyable: bool) -> None:
        """Take the results of those ``runs`` whose best is (``flyable``) or is not flyable now."""
        if not runs:
            return
        ok = self.problem.violation(search.best_x[runs]) <= 0
        snapshot = search.results()
        for r, good in zip(runs, ok):
            if bool(good) == flyable:
                self.done[r] = replace(snapshot[r], stopped_early=True)


def solve(problem: PathProblem, algorithm: Algorithm, pop: int, iters: int, seeds: Sequence[int], *,
          restarts: int = 0, patience: int | None = None, time_limit: float | None = None,
          callback: Callback | None = None, give_up: int | None = None) -> list[tuple[Result, int]]:
    """Run ``algorithm`` on ``problem`` for each seed, restarting runs that end unflyable.

    Parameters
    ----------
    restarts : int
        Further attempts for a seed whose best path is still infeasible after
        ``iters`` iterations, each from a new population drawn from the generator
        ``default_rng([seed, k])`` (attempt ``k``).  The best attempt is kept (flyable
        first, then lower cost); its result counts the evaluations of every attempt.
    patience : int, optional
        Stop a run once its best is flyable and has not improved for this many
        iterations (the anytime budget).  None: always run ``iters`` iterations.
    give_up : int, optional
        While restarts remain, end an attempt that has found nothing flyable by this
        iteration (and restart it); the last attempt always runs ``iters``.
    time_limit : float, optional
        Wall-clock seconds for the whole call: no restart starts after it, and a
        running search stops at it.  Only when this limit cuts a search does a
        run's result depend on the machine's speed; otherwise every seed's result is the
        same alone or batched.

    Returns
    -------
    list of (Result, attempts)
        One per seed, in order.
    """
    deadline = None if time_limit is None else time.perf_counter() + float(time_limit)
    callback = Stopping.of(callback)
    seeds = list(seeds)
    best: list[Result | None] = [None] * len(seeds)
    flyable = [False] * len(seeds)
    spent = [0] * len(seeds)
    attempts = [0] * len(seeds)
    todo = list(range(len(seeds)))
    for k in range(int(restarts) + 1):
        if not todo or stopped(callback) or (k > 0 and deadline is not None and time.perf_counter() > deadline):
            break
        watch = Anytime(problem, patience, deadline, callback, give_up if k < int(restarts) else None)
        search = Search(algorithm, problem, pop, iters, [seeds[i] for i in todo], watch, restart=k)
        results = search.run()
        results = [watch.done.get(r, res) for r, res in enumerate(results)]
        ok = problem.violation(np.array([res.x for res in results])) <= 0
        for i, res, good in zip(todo, results, ok):
            spent[i] += res.evaluations
            attempts[i] += 1
            if best[i] is None or (good and not flyable[i]) or (good == flyable[i] and res.cost < best[i].cost):
                best[i], flyable[i] = res, bool(good)
        todo = [i for i in todo if not flyable[i]]
    return [(replace(b, evaluations=spent[i]), attempts[i]) for i, b in enumerate(best)]


def polish(problem: PathProblem, result: Result, evaluations: int, step: float = 0.05) -> Result:
    """Refine a run's best vector by a batched compass search, keeping it only if better.

    Compass (coordinate pattern) search, Kolda, Lewis & Torczon (2003), "Optimization by
    direct search", SIAM Review 45: from the best vector, evaluate the ``2 D`` points
    ``x +- d (upper - lower) e_i`` as one batch; move to the best of them if it improves,
    otherwise halve ``d`` (starting at ``step``), until ``evaluations`` are spent or
    ``d < 1e-4``.  The best-so-far cost after each poll is the result's ``polish_curve``.
    Every poll is one batched call of the objective, which is why this hand-written loop is
    used rather than SciPy's Nelder-Mead (one point per call: the same quality on the preset
    maps at about 8 times the time).  Deterministic; the
    evaluations are counted in the result.  Under Deb's rules a flyable vector is never
    exchanged for an unflyable one.
    """
    if evaluations <= 0:
        return result
    lower, upper = problem.lower, problem.upper
    span = upper - lower
    directions = np.vstack([np.eye(lower.size), -np.eye(lower.size)])
    x, cost, d, used, trail = np.asarray(result.x, dtype=float), float(result.cost), float(step), 0, []
    while used + len(directions) <= evaluations and d >= 1e-4:
        candidates = np.clip(x + d * directions * span, lower, upper)
        costs = problem.evaluate(candidates)
        used += len(directions)
        best = int(np.argmin(costs))
        if costs[best] < cost:
            x, cost = candidates[best], float(costs[best])
        else:
            d *= 0.5
        trail.append(cost)
    return replace(result, x=x, cost=cost, evaluations=result.evaluations + used, polish_curve=np.array(trail))
