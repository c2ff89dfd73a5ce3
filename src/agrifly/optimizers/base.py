"""The optimiser base: batched populations, one generator per run, step()/run(), one result type.

An :class:`Algorithm` is an immutable configuration (its name and parameters).  A
:class:`Search` is one use of it on a problem for a batch of independent runs: it
owns the random generators, the state arrays shaped ``(runs, pop, dim)``, the
evaluation counts and the best-so-far record.  Nothing survives from one
:class:`Search` to the next.

A run's result depends only on (problem, algorithm, pop, iters, seed): every random
draw comes from that run's own generator with a shape that does not depend on the
other runs of the batch.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from ..errors import AgriflyInputError, require_finite, require_int_at_least


class Problem(Protocol):
    """What an optimiser needs: box bounds and a batched objective to minimise."""

    @property
    def lower(self) -> np.ndarray:  # pragma: no cover - protocol
        """Lower bounds, shape (D,)."""

    @property
    def upper(self) -> np.ndarray:  # pragma: no cover - protocol
        """Upper bounds, shape (D,)."""

    def evaluate(self, X: np.ndarray) -> np.ndarray:  # pragma: no cover - protocol
        """Costs of decision vectors: ``(..., D) -> (...)``."""


@dataclass(frozen=True)
class Result:
    """The outcome of one run.

    Attributes
    ----------
    algorithm : str
        Registered name of the algorithm.
    seed : int
        The run's seed.
    x : ndarray, shape (D,)
        Best decision vector found.
    cost : float
        Its cost.
    curve : ndarray, shape (iterations,)
        Best-so-far cost after each iteration (non-increasing).
    evaluations : int
        Objective evaluations spent by this run (points, not calls).
    iterations : int
        Iterations completed.
    wall_time_s : float
        Wall time of the :class:`Search` that produced it (shared by all runs
        batched together; see ``runs_in_batch``).
    runs_in_batch : int
        How many runs were advanced together.
    stopped_early : bool
        True if a callback stopped the run before ``iters``.
    polish_curve : ndarray, shape (polls,)
        Best-so-far cost after each poll of a polish that followed the run (empty without one);
        its last value, when there is one, is ``cost``.
    """

    algorithm: str
    seed: int
    x: np.ndarray
    cost: float
    curve: np.ndarray
    evaluations: int
    iterations: int
    wall_time_s: float
    runs_in_batch: int = 1
    stopped_early: bool = False
    polish_curve: np.ndarray = field(default_factory=lambda: np.empty(0))


class Algorithm:
    """Base of every optimiser.  Subclasses implement :meth:`iterate` and, when a
    uniform random start is not what they need, :meth:`initialize`.

    Both receive the :class:`Search` (bounds, random draws, evaluation); ``iterate``
    also receives the algorithm's own state, the ``dict`` of arrays that
    ``initialize`` returned.  Algorithms hold only their (immutable) parameters.
    """

    #: Registered name; set by the instance.
    name: str = "algorithm"
    #: Smallest population the algorithm works with.
    min_pop: int = 2

    @property
    def description(self) -> str:
        """One line saying what the algorithm is (``agrifly algorithms`` prints it)."""
        doc = (type(self).__doc__ or type(self).__name__).strip()
        return doc.splitlines()[0]

    def evaluations_per_iteration(self, pop: int) -> int:
        """Objective evaluations one iteration spends (the initial population costs ``pop``)."""
        return pop

    def initialize(self, search: "Search") -> dict:
        """Default start: a uniform random population and its costs, ``{"x", "cost"}``."""
        x = search.seeded(search.random_population())
        return {"x": x, "cost": search.evaluate(x)}

    def iterate(self, search: "Search", state: dict) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"


def round_half_up(value: float) -> int:
    """MATLAB's ``round`` (halves away from zero for the non-negative counts used here)."""
    return int(math.floor(value + 0.5))


#: A callback receives the search after each iteration; returning True stops it.
Callback = Callable[["Search"], "bool | None"]


#: The largest population a search takes: its members are evaluated at once (100,000 paths of the default 100
#: samples took 1.6 GB and 14 s for one iteration of a map1 plan, 2026-12-25; 1e20 had failed in NumPy).
MAX_POP = 100_000


def require_pop(pop, minimum: int = 2) -> int:
    """A population size: a whole number in [``minimum``, :data:`MAX_POP`]."""
    pop = require_int_at_least("pop (population size)", pop, minimum)
    if pop > MAX_POP:
        raise AgriflyInputError(f"pop (population size) must be at most {MAX_POP:,}, got {pop:,}")
    return pop


class Stopping:
    """A callback that, once it has returned True, keeps returning True and says so (``stopped``): a plan's
    later stages (restarts, the polish, route searches, plans made again) check it and do not start, so that
    a caller's True stops the whole plan, not only the search running then."""

    def __init__(self, callback: Callback):
        self.callback, self.stopped = callback, False

    def __call__(self, search) -> bool:
        said = self.callback(search)
        if said is not None and not isinstance(said, (bool, np.bool_)):  # an array had raised "truth value ambiguous"
            raise AgriflyInputError(f"a callback returns True to stop the search, else False or None; got "
                                    f"{type(said).__name__}")
        self.stopped = self.stopped or bool(said)
        return self.stopped

    @classmethod
    def of(cls, callback: Callback | None) -> "Stopping | None":
        """``callback`` wrapped (once: a Stopping is kept as it is), None for None."""
        if callback is not None and not callable(callback):
            raise AgriflyInputError(f"the callback must be a function of the search, got {type(callback).__name__}")
        return callback if callback is None or isinstance(callback, cls) else cls(callback)


def stopped(callback) -> bool:
    """Whether ``callback`` is a :class:`Stopping` that has stopped."""
    return bool(getattr(callback, "stopped", False))


class Search:
    """One batch of independent runs of an algorithm on a problem.

    Parameters
    ----------
    algorithm : Algorithm
    problem : Problem
    pop : int
        Population size (>= ``algorithm.min_pop``, at least 2).
    iters : int
        Iterations (>= 1).
    seeds : int or sequence of int
        One seed per run; ``numpy.random.default_rng(seed)`` is that run's generator.
    callback : callable, optional
        ``callback(search)`` after every iteration; a true return value stops all runs.
    restart : int
        0 (default): run ``r`` draws from ``default_rng(seed_r)``.  ``k > 0``: from
        ``default_rng([seed_r, k])``, an independent stream for the k-th restart of
        the same seed.

    Attributes
    ----------
    t : int
        Iterations completed so far.
    best_x : ndarray, shape (runs, D)
        Best point evaluated so far in each run.
    best_cost : ndarray, shape (runs,)
    evaluations : int
        Evaluations spent by each run so far (all runs advance in lockstep).
    """

    def __init__(
        self,
        algorithm: Algorithm,
        problem: Problem,
        pop: int,
        iters: int,
        seeds: int | Sequence[int] = 0,
        callback: Callback | None = None,
        restart: int = 0,
    ):
        if not isinstance(algorithm, Algorithm):
            raise AgriflyInputError(f"not an algorithm: {algorithm!r}")
        self.algorithm = algorithm
        self.problem = problem
        self.pop = require_pop(pop, max(2, algorithm.min_pop))
        self.iters = require_int_at_least("iters (iterations)", iters, 1)
        seed_list = [seeds] if np.ndim(seeds) == 0 else list(seeds)
        if not seed_list:
            raise AgriflyInputError("at least one seed is needed")
        self.seeds = [require_int_at_least("seed", s, 0) for s in seed_list]
        self.restart = require_int_at_least("restart", restart, 0)
        self.rngs = [np.random.default_rng(s if self.restart == 0 else [s, self.restart]) for s in self.seeds]
        self.lower = require_finite("lower bounds", problem.lower).reshape(-1)
        self.upper = require_finite("upper bounds", problem.upper).reshape(-1)
        if self.lower.shape != self.upper.shape or np.any(self.upper <= self.lower):
            raise AgriflyInputError("every upper bound must exceed its lower bound")
        self.dim = self.lower.size
        self.callback = callback
        self.t = 0
        self.best_x = np.zeros((self.runs, self.dim))
        self.best_cost = np.full(self.runs, np.inf)
        self.evaluations = 0  # per run: runs advance in lockstep
        self._ar = np.arange(self.runs)
        self._stochastic = bool(getattr(problem, "stochastic", False))
        self.curve: list[np.ndarray] = []
        self.stopped_early = False
        self._elapsed = 0.0
        self._state: dict | None = None

    # ----- shape and randomness helpers -------------------------------------------
    @property
    def runs(self) -> int:
        return len(self.seeds)

    @property
    def span(self) -> np.ndarray:
        """``upper - lower``, shape (D,)."""
        return self.upper - self.lower

    def _draw(self, method: str, shape: tuple) -> np.ndarray:
        if self.runs == 1:  # the common case: no stacking
            return getattr(self.rngs[0], method)(shape)[None]
        out = np.empty((self.runs,) + shape)
        if method == "standard_cauchy":  # the only draw without an out= argument
            for r, rng in enumerate(self.rngs):
                out[r] = rng.standard_cauchy(shape)
        else:
            for r, rng in enumerate(self.rngs):
                getattr(rng, method)(out=out[r])
        return out

    def uniform(self, *shape: int) -> np.ndarray:
        """U[0, 1) draws, shape ``(runs, *shape)``, each run from its own generator."""
        return self._draw("random", shape)

    def normal(self, *shape: int) -> np.ndarray:
        """Standard normal draws, shape ``(runs, *shape)``."""
        return self._draw("standard_normal", shape)

    def cauchy(self, *shape: int) -> np.ndarray:
        """Standard Cauchy draws, shape ``(runs, *shape)``."""
        return self._draw("standard_cauchy", shape)

    def integers(self, low: int, high: int, *shape: int) -> np.ndarray:
        """Integers in ``[low, high)``, shape ``(runs, *shape)``.

        ``low + floor(u (high - low))`` from uniform draws: many times cheaper per call
        than ``Generator.integers`` for the small arrays optimisers draw.
        """
        u = self._draw("random", shape)
        return np.minimum(low + np.floor(u * (high - low)).astype(np.intp), high - 1)

    def random_population(self, n: int | None = None) -> np.ndarray:
        """Uniform points in the box, shape ``(runs, n, D)`` (n defaults to pop)."""
        n = self.pop if n is None else n
        return self.lower + self.uniform(n, self.dim) * self.span

    def seeded(self, X: np.ndarray) -> np.ndarray:
        """An initial population with the problem's own starting points in its first rows.

        A problem may offer ``initial_points() -> (k, D)`` (structured starts such as
        the planner's seed routes); they replace rows ``0..k-1`` of ``X`` in every run
        (at most ``pop // 2`` of them, so that half the population stays random).
        ``X`` is changed in place and returned.
        """
        get = getattr(self.problem, "initial_points", None)
        points = None if get is None else get()
        if points is not None and len(points):
            k = min(len(points), self.pop // 2)
            X[:, :k] = self.clip(np.asarray(points, dtype=float)[:k])
        return X

    def clip(self, X: np.ndarray) -> np.ndarray:
        """Points moved back into the box (a new array)."""
        return np.minimum(np.maximum(X, self.lower), self.upper)

    # ----- evaluation --------------------------------------------------------------
    def evaluate(self, X: np.ndarray) -> np.ndarray:
        """Costs of ``X`` shaped ``(runs, k, D)``; counts ``k`` evaluations per run and
        updates the best-so-far record.  Returns shape ``(runs, k)``; NaN costs count
        as ``+inf`` (they never win)."""
        if X.ndim != 3 or X.shape[0] != self.runs or X.shape[2] != self.dim:
            raise ValueError(f"expected points shaped (runs={self.runs}, k, D={self.dim}), got {X.shape}")
        return self.record(X, self._objective(X))

    def objective_of_run(self, run: int, X: np.ndarray) -> np.ndarray:
        """Costs of one run's points ``(k, D) -> (k,)``, *not* recorded: for libraries
        that evaluate run by run; pass what they evaluated to :meth:`record`."""
        X = np.asarray(X, dtype=float)
        if self._stochastic:
            return np.asarray(self.problem.evaluate(X[None], rngs=[self.rngs[run]]), dtype=float)[0]
        return np.asarray(self.problem.evaluate(X), dtype=float)

    def record(self, X: np.ndarray, costs: np.ndarray) -> np.ndarray:
        """Count ``k`` evaluations per run of points ``X (runs, k, D)`` with ``costs
        (runs, k)`` and update the best-so-far record; returns the costs (NaN -> inf)."""
        costs = np.asarray(costs, dtype=float)
        if costs.shape != X.shape[:2]:
            raise ValueError(f"objective returned shape {costs.shape}, expected {X.shape[:2]}")
        if np.isnan(costs.min()):  # min propagates NaN: one reduction in the common case
            costs = np.where(np.isnan(costs), np.inf, costs)
        self.evaluations += X.shape[1]
        idx = costs.argmin(axis=1)
        cand = costs[self._ar, idx]
        better = cand < self.best_cost
        if better.any():
            self.best_cost[better] = cand[better]
            self.best_x[better] = X[self._ar[better], idx[better]]
        return costs

    def _objective(self, X: np.ndarray) -> np.ndarray:
        if self._stochastic:  # noise from each run's own generator
            return np.asarray(self.problem.evaluate(X, rngs=self.rngs), dtype=float)
        return np.asarray(self.problem.evaluate(X), dtype=float)

    # ----- iteration ---------------------------------------------------------------
    @property
    def done(self) -> bool:
        return self.stopped_early or self.t >= self.iters

    def step(self) -> bool:
        """Advance one iteration (initialising first if needed).  Returns False once done."""
        if self.done:
            return False
        began = time.perf_counter()
        if self._state is None:
            self._state = self.algorithm.initialize(self)
        self.t += 1
        self.algorithm.iterate(self, self._state)
        self.curve.append(self.best_cost.copy())
        self._elapsed += time.perf_counter() - began
        if self.callback is not None and self.callback(self):
            self.stopped_early = True
        return not self.done

    def run(self) -> list[Result]:
        """Iterate until ``iters`` or a stop, and return one :class:`Result` per seed."""
        while self.step():
            pass
        return self.results()

    def results(self) -> list[Result]:
        """The results so far, one per seed."""
        curve = np.array(self.curve).reshape(len(self.curve), self.runs)
        return [
            Result(
                algorithm=self.algorithm.name,
                seed=seed,
                x=self.best_x[r].copy(),
                cost=float(self.best_cost[r]),
                curve=curve[:, r].copy(),
                evaluations=int(self.evaluations),
                iterations=self.t,
                wall_time_s=self._elapsed,
                runs_in_batch=self.runs,
                stopped_early=self.stopped_early,
            )
            for r, seed in enumerate(self.seeds)
        ]


def minimize(
    algorithm: Algorithm,
    problem: Problem,
    pop: int = 30,
    iters: int = 100,
    seed: int = 0,
    callback: Callback | None = None,
) -> Result:
    """Run one seed of ``algorithm`` on ``problem`` and return its :class:`Result`."""
    return Search(algorithm, problem, pop, iters, [seed], callback).run()[0]


def run_batch(
    algorithm: Algorithm,
    problem: Problem,
    pop: int,
    iters: int,
    seeds: Sequence[int],
    callback: Callback | None = None,
) -> list[Result]:
    """Run several seeds advanced together as one ``(runs, pop, dim)`` array."""
    return Search(algorithm, problem, pop, iters, seeds, callback).run()
