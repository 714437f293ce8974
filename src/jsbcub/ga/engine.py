"""The GA loop of GAOT's ``ga.m`` (float GA, elitist), seeded and checkpointed.

Conventions: individuals are real vectors, one gene per row of ``bounds`` ([low, high]);
the user supplies costs (to minimise) through a batch ``evaluate(pop) -> costs``
(:mod:`.evaluators`); the GA maximises fitness = transform(cost) (:mod:`.costs`). A NaN cost
is taken as +inf (the worst). Randomness comes from one ``numpy.random.Generator(PCG64(seed))``
and nowhere else, so one seed gives one bit-identical run, interrupted or not.

One generation G = 1, 2, ..., ``generations`` (exactly this order of random draws):

1. ``best`` = the individual of highest fitness (first on ties), kept aside;
2. normGeomSelect(q): N sorted uniforms -> the N selected copies;
3. crossovers, in ``config.crossovers`` order, each applied ``count`` times:
   parent indices a, b (two ``integers(N)`` draws), then the operator's own draws;
   the children overwrite rows a and b;
4. mutations, in ``config.mutations`` order, each ``count`` times: row a (one draw), then the
   operator's draws; the mutant overwrites row a;
5. the rows whose genes differ from their selected copy are evaluated, in one batch in row
   order (GAOT evaluates each child as it is made; as operators do not look at fitness the
   run is the same, with fewer evaluations when a row is touched twice);
6. elitism: ``best`` overwrites the individual of lowest fitness (first on ties);
7. history, checkpoint, progress.

Generation 0 is the initial population, uniform in ``init_bounds`` (GAOT's initializega).
Operator outputs are clipped to the search bounds, which only ever removes 1-ulp rounding
excursions (every operator stays inside its bounds in exact arithmetic).

``generations`` counts reproduction cycles. By our reading of GAOT's ``ga.m`` its generation
counter starts at 1 and maxGenTerm(n) stops when it reaches n, i.e. after n - 1 cycles: to
mirror the thesis's ``termOps=220`` literally, pass ``generations=219``.

The run's settings and their checks are :mod:`.config` (:class:`GAConfig`); the checkpoint
file written after every generation, from which a resumed run continues bit for bit, is
:mod:`.checkpoint`. Both are re-exported here.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import platform
import sys
from collections.abc import Callable, Iterator, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..io import write_json
from .checkpoint import (
    CHECKPOINT_NAME,
    FORMAT,
    VERSION,
    CheckpointError,
    CheckpointMismatchError,
    decode_float,
    decode_floats,
    encode_float,
    encode_floats,
    load_checkpoint,
    verify_checkpoint,
)
from .config import (
    CROSSOVER_NAMES,
    GAOT_DEFAULT_MUTATIONS,
    MAX_GENERATIONS,
    MAX_POP_SIZE,
    MUTATION_NAMES,
    THESIS_BOUNDS,
    THESIS_INIT_BOUNDS,
    GAConfig,
    OperatorSpec,
    _is_int,
)
from .costs import cost_to_fitness
from .operators import (
    arith_xover,
    multi_non_unif_mutation,
    non_unif_mutation,
    norm_geom_select,
    unif_mutation,
)

__all__ = [
    "CHECKPOINT_NAME",
    "CROSSOVER_NAMES",
    "CheckpointError",
    "CheckpointMismatchError",
    "GAConfig",
    "GAHistory",
    "GAOT_DEFAULT_MUTATIONS",
    "GAResult",
    "GeneticAlgorithm",
    "MUTATION_NAMES",
    "OperatorSpec",
    "THESIS_BOUNDS",
    "THESIS_INIT_BOUNDS",
    "MAX_GENERATIONS",
    "MAX_POP_SIZE",
    "load_checkpoint",
    "resume",
    "verify_checkpoint",
]


@dataclass(frozen=True)
class GAHistory:
    """Per generation (index 0 = initial population): cumulative evaluations, best and
    mean cost, best and mean fitness of the population after elitism. Means are over the
    finite values (NaN if none)."""

    generation: np.ndarray
    evaluations: np.ndarray
    best_cost: np.ndarray
    mean_cost: np.ndarray
    best_fitness: np.ndarray
    mean_fitness: np.ndarray


@dataclass(frozen=True)
class GAResult:
    """Outcome of a run (or of the part run so far, ``completed`` False).

    x, cost, fitness: best individual of the final population; population, costs: the final
    population (after elitism); rng_state: the generator's state at the end.
    """

    x: np.ndarray
    cost: float
    fitness: float
    generation: int
    n_evaluations: int
    population: np.ndarray
    costs: np.ndarray
    history: GAHistory
    config: GAConfig
    completed: bool
    rng_state: dict[str, Any]
    checkpoint_path: Path | None = None

    def plot(self, path: Path | str, title: str = "") -> Path:
        """Best/mean cost vs generation and best cost vs evaluations, as a PNG."""
        from .plots import plot_history
        return plot_history(self, path, title=title)


_HIST_KEYS = ("generation", "evaluations", "best_cost", "mean_cost", "best_fitness",
              "mean_fitness")


@dataclass
class _State:
    generation: int
    pop: np.ndarray
    costs: np.ndarray
    rng: np.random.Generator
    n_evals: int
    hist: dict[str, list[float]] = field(default_factory=lambda: {k: [] for k in _HIST_KEYS})



def _finite_mean(a: np.ndarray) -> float:
    f = a[np.isfinite(a)]
    return float(np.mean(f)) if f.size else math.nan



class GeneticAlgorithm:
    """GAOT's real-coded elitist GA on a batch evaluator.

    evaluate: ``(n, genes) array -> (n,) costs`` (any :class:`.evaluators.Evaluator`);
    checkpoint_dir: where ``ga_checkpoint.json`` is written after every generation (None:
    no checkpoint); progress: a one-line text progress bar on stderr (or on the given
    stream), False for none.
    """

    def __init__(self, config: GAConfig, evaluate: Callable[[np.ndarray], np.ndarray], *,
                 checkpoint_dir: Path | str | None = None,
                 progress: bool | TextIO = True,
                 run: Mapping[str, Any] | None = None) -> None:
        if not isinstance(config, GAConfig):
            raise ValueError(f"config must be a GAConfig, got {type(config).__name__}")
        if not callable(evaluate):
            raise ValueError(f"evaluate must be callable, got {evaluate!r}")
        if checkpoint_dir is not None:
            checkpoint_dir = Path(checkpoint_dir)
            if checkpoint_dir.exists() and not checkpoint_dir.is_dir():
                raise ValueError(f"checkpoint_dir {checkpoint_dir} exists and is not a "
                                 f"directory")
        self.config = config
        self.evaluate = evaluate
        self.checkpoint_dir = checkpoint_dir
        self.run_info = None if run is None else json.loads(json.dumps(dict(run)))
        self._stream: TextIO | None = (sys.stderr if progress is True else
                                       None if progress is False else progress)
        self._bounds = np.array(config.bounds, dtype=float)
        self._lo, self._hi = self._bounds[:, 0], self._bounds[:, 1]
        self._writer: ThreadPoolExecutor | None = None
        self._pending: Future[Path] | None = None

    @property
    def checkpoint_path(self) -> Path | None:
        return None if self.checkpoint_dir is None else self.checkpoint_dir / CHECKPOINT_NAME

    # -- public -------------------------------------------------------------------------

    def run(self, *, stop_after: int | None = None, overwrite: bool = False) -> GAResult:
        """A fresh run from ``config.seed``.

        ``stop_after``: stop after that generation (resumable), None: run to
        ``config.generations``. An existing checkpoint in ``checkpoint_dir`` is an error
        (:class:`CheckpointError`: continue it with :meth:`resume`) unless ``overwrite``;
        even then it is only replaced once generation 0 has been evaluated.
        """
        self._check_stop(stop_after)
        path = self.checkpoint_path
        if path is not None and path.exists() and not overwrite:
            raise CheckpointError(f"{path} exists: resume() continues that run, "
                                  f"run(overwrite=True) starts a new one")
        cfg = self.config
        rng = np.random.Generator(np.random.PCG64(cfg.seed))
        init = np.array(cfg.init_bounds, dtype=float)
        ilo, ihi = init[:, 0], init[:, 1]
        pop = np.minimum(ilo + rng.random((cfg.pop_size, cfg.n_genes)) * (ihi - ilo), ihi)
        st = _State(generation=0, pop=pop, costs=np.empty(0), rng=rng, n_evals=0)
        with self._checkpointing():
            st.costs = self._evaluate(st, pop)
            self._end_generation(st)
            return self._loop(st, stop_after)

    def resume(self, *, stop_after: int | None = None) -> GAResult:
        """Continue the run checkpointed in ``checkpoint_dir``; its config must equal this
        one (:class:`CheckpointMismatchError` otherwise, checkpoint left untouched)."""
        self._check_stop(stop_after)
        if self.checkpoint_dir is None:
            raise ValueError("resume needs a checkpoint_dir")
        st = self._restore(verify_checkpoint(self.checkpoint_dir, self.config,
                                             self.run_info))
        with self._checkpointing():
            return self._loop(st, stop_after)

    # -- the loop ----------------------------------------------------------------------

    @contextmanager
    def _checkpointing(self) -> Iterator[None]:
        """A run's checkpoint writer: one background thread writes each generation's
        checkpoint (JSON, fsync, atomic replace) while the evaluator works on the next one,
        so the workers do not wait for the disk. The writes go in order, one at a time; on
        leaving, the last has landed (its error, if any, is raised; after an error of the
        run itself, the last write still completes)."""
        if self.checkpoint_dir is None:
            yield
            return
        self._writer = ThreadPoolExecutor(1, thread_name_prefix="jsbcub-ga-checkpoint")
        try:
            yield
            self._wait_checkpoint()
        finally:
            self._writer.shutdown(wait=True)
            self._writer = self._pending = None

    def _wait_checkpoint(self) -> None:
        pending, self._pending = self._pending, None
        if pending is not None:
            pending.result()

    @staticmethod
    def _check_stop(stop_after: int | None) -> None:
        if stop_after is not None and (not _is_int(stop_after) or stop_after < 0):
            raise ValueError(f"stop_after must be an integer >= 0 or None, got {stop_after!r}")

    def _loop(self, st: _State, stop_after: int | None) -> GAResult:
        target = self.config.generations
        if stop_after is not None:
            target = min(target, stop_after)
        while st.generation < target:
            self._generation(st)
            self._end_generation(st)
        if self._stream is not None:
            self._stream.write("\n")
            self._stream.flush()
        return self._result(st)

    def _fitness(self, costs: np.ndarray) -> np.ndarray:
        return cost_to_fitness(costs, self.config.fitness)

    def _evaluate(self, st: _State, rows: np.ndarray) -> np.ndarray:
        rows = np.array(rows, dtype=float, order="C")     # a copy the evaluator may keep
        n = len(rows)
        out = np.asarray(self.evaluate(rows), dtype=float)
        if out.shape != (n,):
            raise ValueError(f"evaluate returned shape {out.shape} for {n} individuals; "
                             f"expected ({n},)")
        st.n_evals += n
        return np.where(np.isnan(out), math.inf, out)

    def _clip(self, x: np.ndarray) -> np.ndarray:
        return np.minimum(np.maximum(x, self._lo), self._hi)

    def _generation(self, st: _State) -> None:
        cfg, rng = self.config, st.rng
        g = st.generation + 1
        n = cfg.pop_size
        fit = self._fitness(st.costs)
        ib = int(np.argmax(fit))
        best_x, best_c = st.pop[ib].copy(), st.costs[ib]
        sel = norm_geom_select(fit, cfg.select_q, rng)
        pop, costs = st.pop[sel], st.costs[sel]
        selected = pop.copy()
        for op in cfg.crossovers:        # only arithXover so far
            for _ in range(op.count):
                a, b = rng.integers(n), rng.integers(n)
                c1, c2 = arith_xover(pop[a], pop[b], rng)
                pop[a], pop[b] = self._clip(c1), self._clip(c2)
        for op in cfg.mutations:
            gmax = op.gmax if op.gmax is not None else cfg.generations
            for _ in range(op.count):
                a = rng.integers(n)
                if op.name == "unifMutation":
                    m = unif_mutation(pop[a], self._bounds, rng)
                elif op.name == "nonUnifMutation":
                    m = non_unif_mutation(pop[a], self._bounds, g, gmax, op.b, rng)
                else:
                    m = multi_non_unif_mutation(pop[a], self._bounds, g, gmax, op.b, rng)
                pop[a] = self._clip(m)
        changed = np.flatnonzero(np.any(pop != selected, axis=1))
        if changed.size:
            costs[changed] = self._evaluate(st, pop[changed])
        iw = int(np.argmin(self._fitness(costs)))
        pop[iw], costs[iw] = best_x, best_c
        st.pop, st.costs, st.generation = pop, costs, g

    def _end_generation(self, st: _State) -> None:
        fit = self._fitness(st.costs)
        h = st.hist
        h["generation"].append(st.generation)
        h["evaluations"].append(st.n_evals)
        h["best_cost"].append(float(np.min(st.costs)))
        h["mean_cost"].append(_finite_mean(st.costs))
        h["best_fitness"].append(float(np.max(fit)))
        h["mean_fitness"].append(_finite_mean(fit))
        if self.checkpoint_dir is not None:
            snapshot = self._snapshot(st, fit)          # plain lists: not shared with st
            self._wait_checkpoint()
            self._pending = self._writer.submit(write_json, self.checkpoint_path, snapshot)
        if self._stream is not None:
            total = self.config.generations
            done = int(20 * st.generation / total) if total else 20
            self._stream.write(f"\rGA gen {st.generation:>4d}/{total} [{'#' * done:<20}] "
                               f"best {h['best_cost'][-1]:.6g} mean {h['mean_cost'][-1]:.6g} "
                               f"evals {st.n_evals}")
            self._stream.flush()

    # -- checkpoint --------------------------------------------------------------------

    def _snapshot(self, st: _State, fit: np.ndarray) -> dict[str, Any]:
        ib = int(np.argmax(fit))
        return {
            "format": FORMAT,
            "version": VERSION,
            "config": self.config.to_dict(),
            **({} if self.run_info is None else {"run": self.run_info}),
            "generation": st.generation,
            "n_evaluations": st.n_evals,
            "rng_state": st.rng.bit_generator.state,
            "population": [encode_floats(row) for row in st.pop],
            "costs": encode_floats(st.costs),
            "fitness": encode_floats(fit),
            "history": {k: (list(v) if k in ("generation", "evaluations")
                            else encode_floats(v)) for k, v in st.hist.items()},
            "best": {"x": encode_floats(st.pop[ib]), "cost": encode_float(st.costs[ib])},
            "written_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "versions": {"python": platform.python_version(), "numpy": np.__version__},
        }

    def _restore(self, data: dict[str, Any]) -> _State:
        path = self.checkpoint_path
        try:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = data["rng_state"]
            pop = np.array([[decode_float(v) for v in row] for row in data["population"]],
                           dtype=float)
            costs = decode_floats(data["costs"])
            st = _State(generation=int(data["generation"]), pop=pop, costs=costs, rng=rng,
                        n_evals=int(data["n_evaluations"]))
            for k in _HIST_KEYS:
                vals = data["history"][k]
                st.hist[k] = ([int(v) for v in vals] if k in ("generation", "evaluations")
                              else [decode_float(v) for v in vals])
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{path}: unreadable state ({exc}); valid: a checkpoint "
                                  f"written by jsbcub.ga") from None
        cfg = self.config
        if (pop.shape != (cfg.pop_size, cfg.n_genes) or costs.shape != (cfg.pop_size,)
                or len(st.hist["generation"]) != st.generation + 1):
            raise CheckpointError(f"{path}: population: sizes do not match the config; "
                                  f"valid: {cfg.pop_size} x {cfg.n_genes} individuals, "
                                  f"history of generation + 1 entries")
        return st

    def _result(self, st: _State) -> GAResult:
        fit = self._fitness(st.costs)
        ib = int(np.argmax(fit))
        hist = GAHistory(**{k: np.array(v, dtype=int if k in ("generation", "evaluations")
                                        else float) for k, v in st.hist.items()})
        return GAResult(x=st.pop[ib].copy(), cost=float(st.costs[ib]), fitness=float(fit[ib]),
                        generation=st.generation, n_evaluations=st.n_evals,
                        population=st.pop.copy(), costs=st.costs.copy(), history=hist,
                        config=self.config,
                        completed=st.generation >= self.config.generations,
                        rng_state=st.rng.bit_generator.state,
                        checkpoint_path=self.checkpoint_path)


def resume(checkpoint_dir: Path | str, evaluate: Callable[[np.ndarray], np.ndarray],
           config: GAConfig | None = None, *, stop_after: int | None = None,
           progress: bool | TextIO = True, run: Mapping[str, Any] | None = None) -> GAResult:
    """Continue the run checkpointed in `checkpoint_dir`.

    `config`: the run you mean to continue (checked against the checkpoint, a mismatch
    raises :class:`CheckpointMismatchError`); None: take the checkpoint's own config.
    `run`: what the run optimises, checked against the checkpoint's ``run`` the same way.
    """
    if config is None:
        try:
            config = GAConfig.from_dict(load_checkpoint(checkpoint_dir)["config"])
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, CheckpointError):
                raise
            raise CheckpointError(f"{checkpoint_dir}: unreadable config ({exc})") from exc
    ga = GeneticAlgorithm(config, evaluate, checkpoint_dir=checkpoint_dir, progress=progress,
                          run=run)
    return ga.resume(stop_after=stop_after)
