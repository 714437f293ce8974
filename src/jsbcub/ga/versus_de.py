"""The GA against ``scipy.optimize.differential_evolution`` at an equal evaluation budget.

Both optimisers see the same batch evaluator through a recorder that logs every
evaluation, so the budget is counted, not estimated. The GA runs first; its evaluation count
E is the budget. DE (population P = popsize x genes, ``polish=False`` so that no hidden
L-BFGS-B evaluations are spent, ``tol=0`` so that it does not stop early) evaluates
(maxiter + 1) P individuals; maxiter = ceil(E / P) - 1 is the smallest count reaching E, and
DE's figure of merit is its best cost among its first E evaluations. Both start from a
population uniform in the GA's ``init_bounds`` and search its ``bounds``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from .engine import GAConfig, GAResult, GeneticAlgorithm

__all__ = ["Comparison", "compare_with_de"]


class _Recorder:
    """Pass-through batch evaluator that keeps every (x, cost) in evaluation order."""

    def __init__(self, evaluate: Callable[[np.ndarray], np.ndarray]) -> None:
        self.evaluate = evaluate
        self.xs: list[np.ndarray] = []
        self.costs: list[float] = []

    def __call__(self, pop: np.ndarray) -> np.ndarray:
        pop = np.ascontiguousarray(pop, dtype=float)
        c = np.asarray(self.evaluate(pop), dtype=float)
        self.xs.extend(pop.copy())
        self.costs.extend(c.tolist())
        return c

    def trace(self) -> np.ndarray:
        """Best cost so far after each evaluation (NaN counted as +inf)."""
        c = np.array(self.costs, dtype=float)
        return np.minimum.accumulate(np.where(np.isnan(c), math.inf, c))


@dataclass(frozen=True)
class Comparison:
    """GA vs DE. Traces: best cost so far after each evaluation, one entry per evaluation.

    budget: the GA's evaluations; de_best_cost / de_x: DE's best within that budget;
    de_final_cost: DE's best over all its evaluations (de_evaluations >= budget).
    """

    budget: int
    ga: GAResult
    ga_best_cost: float
    de_best_cost: float
    de_x: np.ndarray
    de_final_cost: float
    de_evaluations: int
    de_maxiter: int
    de_population: int
    ga_trace: np.ndarray
    de_trace: np.ndarray

    @property
    def ratio(self) -> float:
        """GA best / DE best at the same budget (<= 1: the GA did at least as well)."""
        return self.ga_best_cost / self.de_best_cost

    def plot(self, path: Path | str, title: str = "") -> Path:
        """Best cost vs evaluations for both, as a PNG."""
        from .plots import plot_comparison
        return plot_comparison(self, path, title=title)


def compare_with_de(evaluate: Callable[[np.ndarray], np.ndarray], config: GAConfig, *,
                    de_popsize: int = 15, de_seed: int | None = None,
                    de_options: Mapping[str, Any] | None = None,
                    checkpoint_dir: Path | str | None = None,
                    progress: bool | TextIO = False) -> Comparison:
    """Run the GA of `config`, then DE at the GA's evaluation budget, on `evaluate`.

    `evaluate` is a batch evaluator (:class:`.evaluators.Evaluator`); DE calls it
    vectorised (``updating="deferred"``). `de_seed` defaults to ``config.seed``;
    `de_options` are passed on to ``differential_evolution`` (e.g. strategy, mutation).
    """
    from scipy.optimize import differential_evolution  # deferred: keeps workers light

    if not isinstance(de_popsize, int) or de_popsize < 1:
        raise ValueError(f"de_popsize must be an integer >= 1, got {de_popsize!r}")
    seed = config.seed if de_seed is None else de_seed
    rec_ga = _Recorder(evaluate)
    ga = GeneticAlgorithm(config, rec_ga, checkpoint_dir=checkpoint_dir, progress=progress)
    res = ga.run()
    budget = res.n_evaluations

    n_pop = de_popsize * config.n_genes
    maxiter = max(1, math.ceil(budget / n_pop) - 1)
    init = np.array(config.init_bounds, dtype=float)
    rng = np.random.Generator(np.random.PCG64(seed))
    x0 = init[:, 0] + rng.random((n_pop, config.n_genes)) * (init[:, 1] - init[:, 0])
    rec_de = _Recorder(evaluate)
    opts: dict[str, Any] = {"tol": 0.0, "atol": 0.0, "polish": False}
    opts.update(de_options or {})
    de = differential_evolution(lambda xt: rec_de(xt.T), list(config.bounds),
                                maxiter=maxiter, init=x0, rng=seed, vectorized=True,
                                updating="deferred", **opts)
    de_trace = rec_de.trace()
    k = min(budget, len(de_trace))
    i_best = int(np.argmin(np.where(np.isnan(rec_de.costs[:k]), math.inf, rec_de.costs[:k])))
    return Comparison(budget=budget, ga=res, ga_best_cost=res.cost,
                      de_best_cost=float(de_trace[k - 1]), de_x=rec_de.xs[i_best].copy(),
                      de_final_cost=float(de.fun), de_evaluations=len(de_trace),
                      de_maxiter=maxiter, de_population=n_pop, ga_trace=rec_ga.trace(),
                      de_trace=de_trace)
