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

Checkpoint (JSON, one file ``ga_checkpoint.json`` in ``checkpoint_dir``, rewritten atomically
after generation 0 and after every generation): format tag and version, the config, the
generation, the evaluation count, the full generator state (``bit_generator.state``), the
population, its costs and fitness, the history, the best individual, library versions and a
UTC time stamp, and optionally what the run optimises (``run``: e.g. the loop, controller
kind and objective of ``jsbcub tune``), checked on resume like the config. Non-finite
floats are stored as the strings "inf", "-inf", "nan"; finite floats use Python's round-trip
repr, so a resumed run continues bit for bit. ``run()`` does not replace an existing
checkpoint unless told to (``overwrite=True``); ``resume()`` refuses a checkpoint of another
config or run, and one that does not match the declared schema
(:class:`jsbcub.schema.CheckpointFile`). Every input error is raised before the checkpoint
is touched: a refused resume leaves it byte-identical.

Sizes are bounded (:data:`MAX_POP_SIZE`, :data:`MAX_GENERATIONS`) so that a mistyped size
fails at once instead of exhausting memory.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import platform
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..errors import InputError
from ..io import write_json
from .costs import cost_functions, cost_to_fitness, fitness_transforms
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

CHECKPOINT_NAME = "ga_checkpoint.json"
_FORMAT = "jsbcub.ga.checkpoint"
_VERSION = 1

CROSSOVER_NAMES = ("arithXover",)
MUTATION_NAMES = ("unifMutation", "nonUnifMutation", "multiNonUnifMutation")

Bounds = tuple[tuple[float, float], ...]
THESIS_BOUNDS: Bounds = ((-100.0, 100.0),) * 3     # sec. 6.5.3, search
THESIS_INIT_BOUNDS: Bounds = ((0.0, 40.0),) * 3     # sec. 6.5.2, initial population
MAX_POP_SIZE = 10_000
MAX_GENERATIONS = 100_000
MAX_GENES = 64


class CheckpointError(InputError):
    """A checkpoint that cannot be used: missing, corrupt, of another format, or (in
    :class:`CheckpointMismatchError`) of another run (exit 2)."""


class CheckpointMismatchError(CheckpointError):
    """The checkpoint was written by a run with a different configuration."""


def _is_int(v: object) -> bool:
    return isinstance(v, int | np.integer) and not isinstance(v, bool)


@dataclass(frozen=True)
class OperatorSpec:
    """One GAOT operator and its options row: ``name`` applied ``count`` times a generation.

    ``gmax`` and ``b`` are nonUnifMutation/multiNonUnifMutation's [n Gmax b] (gmax None:
    the run's ``generations``; b = 3 is GAOT's default); other operators ignore them.
    """

    name: str
    count: int
    gmax: int | None = None
    b: float = 3.0

    def __post_init__(self) -> None:
        if self.name not in CROSSOVER_NAMES + MUTATION_NAMES:
            raise ValueError(f"unknown GA operator {self.name!r}; valid: "
                             f"{', '.join(CROSSOVER_NAMES + MUTATION_NAMES)}")
        if not _is_int(self.count) or not 0 <= self.count <= MAX_POP_SIZE:
            raise ValueError(f"{self.name} count must be an integer >= 0, got {self.count!r}"
                             f"; valid: 0..{MAX_POP_SIZE}")
        if self.gmax is not None and (not _is_int(self.gmax) or self.gmax < 1):
            raise ValueError(f"{self.name} gmax must be an integer >= 1, got {self.gmax!r}")
        if not (isinstance(self.b, int | float) and math.isfinite(self.b) and self.b > 0):
            raise ValueError(f"{self.name} b must be a finite number > 0, got {self.b!r}")
        object.__setattr__(self, "count", int(self.count))
        object.__setattr__(self, "gmax", None if self.gmax is None else int(self.gmax))
        object.__setattr__(self, "b", float(self.b))

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "count": self.count, "gmax": self.gmax, "b": self.b}

    @classmethod
    def coerce(cls, v: OperatorSpec | Mapping[str, Any] | Iterable[Any]) -> OperatorSpec:
        """An OperatorSpec from itself, a dict of its fields or a tuple (name, count, ...)."""
        if isinstance(v, OperatorSpec):
            return v
        if isinstance(v, Mapping):
            return cls(**v)
        return cls(*v)


GAOT_DEFAULT_MUTATIONS = (OperatorSpec("multiNonUnifMutation", 6),
                          OperatorSpec("nonUnifMutation", 4),
                          OperatorSpec("unifMutation", 4))
"""GAOT's default mutation counts and order (its boundaryMutation, 4, is not implemented)."""


def _as_bounds(name: str, value: Any) -> Bounds:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of (low, high) pairs, got {value!r}"
                         ) from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name} must be a sequence of (low, high) pairs, one per gene; "
                         f"got shape {arr.shape}")
    for i, (lo, hi) in enumerate(arr):
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"{name}[{i}] must be finite, got ({lo}, {hi})")
        if lo > hi:
            raise ValueError(f"{name}[{i}]: low {lo} > high {hi}")
    return tuple((float(lo), float(hi)) for lo, hi in arr)


@dataclass(frozen=True)
class GAConfig:
    """Everything that determines a run. Defaults: the thesis's GA (sec. 6.5).

    bounds: search bounds per gene (thesis [-100 100]); init_bounds: bounds of the uniform
    initial population (thesis [0 40]), inside the search bounds; pop_size: N (thesis 80,
    250 for plain PID); generations: reproduction cycles (see the module docstring on
    maxGenTerm); select_q: normGeomSelect's q; crossovers, mutations: GAOT's xOverFNs/xOverOps
    and mutFNs/mutOps, in application order; seed: of PCG64; fitness: the cost -> fitness
    transform ("neg" or "inv"); objective: name of the cost function in ``cost_functions``
    the evaluator applies (recorded, validated; None for a custom objective).
    """

    bounds: Bounds = THESIS_BOUNDS
    init_bounds: Bounds = THESIS_INIT_BOUNDS
    pop_size: int = 80
    generations: int = 220
    select_q: float = 0.08
    crossovers: tuple[OperatorSpec, ...] = (OperatorSpec("arithXover", 4),)
    mutations: tuple[OperatorSpec, ...] = (OperatorSpec("unifMutation", 8),)
    seed: int = 0
    fitness: str = "neg"
    objective: str | None = None

    def __post_init__(self) -> None:
        bounds = _as_bounds("bounds", self.bounds)
        init = _as_bounds("init_bounds", self.init_bounds)
        if len(init) != len(bounds):
            raise ValueError(f"init_bounds has {len(init)} genes but bounds has {len(bounds)}")
        for i, ((lo, hi), (ilo, ihi)) in enumerate(zip(bounds, init, strict=True)):
            if ilo < lo or ihi > hi:
                raise ValueError(f"init_bounds[{i}] ({ilo}, {ihi}) lies outside bounds[{i}] "
                                 f"({lo}, {hi})")
        if not _is_int(self.pop_size) or not 2 <= self.pop_size <= MAX_POP_SIZE:
            raise ValueError(f"pop_size must be an integer >= 2, got {self.pop_size!r}; "
                             f"valid: 2..{MAX_POP_SIZE}")
        if not _is_int(self.generations) or not 0 <= self.generations <= MAX_GENERATIONS:
            raise ValueError(f"generations must be an integer >= 0, got {self.generations!r}"
                             f"; valid: 0..{MAX_GENERATIONS}")
        if len(bounds) > MAX_GENES:
            raise ValueError(f"bounds: {len(bounds)} genes; valid: 1..{MAX_GENES}")
        if not (isinstance(self.select_q, int | float) and 0.0 < self.select_q < 1.0):
            raise ValueError(f"select_q (normGeomSelect q) must be in (0, 1), "
                             f"got {self.select_q!r}")
        if not _is_int(self.seed) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        if self.fitness not in fitness_transforms:
            raise ValueError(f"unknown fitness transform {self.fitness!r}; valid: "
                             f"{', '.join(sorted(fitness_transforms))}")
        if self.objective is not None and self.objective not in cost_functions:
            raise ValueError(f"unknown objective {self.objective!r}; valid objectives: "
                             f"{', '.join(sorted(cost_functions))}")
        xo = tuple(OperatorSpec.coerce(o) for o in self.crossovers)
        mu = tuple(OperatorSpec.coerce(o) for o in self.mutations)
        for o in xo:
            if o.name not in CROSSOVER_NAMES:
                raise ValueError(f"{o.name} is not a crossover; crossovers: {CROSSOVER_NAMES}")
        for o in mu:
            if o.name not in MUTATION_NAMES:
                raise ValueError(f"{o.name} is not a mutation; mutations: {MUTATION_NAMES}")
        for k, v in (("bounds", bounds), ("init_bounds", init), ("crossovers", xo),
                     ("mutations", mu), ("pop_size", int(self.pop_size)),
                     ("generations", int(self.generations)), ("seed", int(self.seed)),
                     ("select_q", float(self.select_q))):
            object.__setattr__(self, k, v)

    @property
    def n_genes(self) -> int:
        return len(self.bounds)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (lists for tuples)."""
        return {
            "bounds": [list(b) for b in self.bounds],
            "init_bounds": [list(b) for b in self.init_bounds],
            "pop_size": self.pop_size,
            "generations": self.generations,
            "select_q": self.select_q,
            "crossovers": [o.to_dict() for o in self.crossovers],
            "mutations": [o.to_dict() for o in self.mutations],
            "seed": self.seed,
            "fitness": self.fitness,
            "objective": self.objective,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> GAConfig:
        """Inverse of :meth:`to_dict`; unknown keys -> ValueError."""
        names = {f.name for f in fields(cls)}
        extra = set(d) - names
        if extra:
            raise ValueError(f"unknown GAConfig keys: {sorted(extra)}")
        return cls(**d)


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


def _enc(v: float) -> float | str:
    v = float(v)
    if math.isfinite(v):
        return v
    return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")


def _dec(v: float | str) -> float:
    if isinstance(v, str):
        if v not in ("inf", "-inf", "nan"):
            raise CheckpointError(f"bad float {v!r} in checkpoint")
        return float(v)
    return float(v)


def _enc_list(a: Iterable[float]) -> list[float | str]:
    return [_enc(v) for v in a]


def _dec_array(a: Iterable[float | str]) -> np.ndarray:
    return np.array([_dec(v) for v in a], dtype=float)


def _finite_mean(a: np.ndarray) -> float:
    f = a[np.isfinite(a)]
    return float(np.mean(f)) if f.size else math.nan


def load_checkpoint(checkpoint_dir: Path | str) -> dict[str, Any]:
    """The checkpoint in `checkpoint_dir` as a dict (plain JSON, nothing executed), checked
    against :class:`jsbcub.schema.CheckpointFile`."""
    from ..schema import CheckpointFile, read_json, validate
    path = Path(checkpoint_dir) / CHECKPOINT_NAME
    if not path.is_file():
        raise CheckpointError(f"{path}: no GA checkpoint there; valid: the folder of an "
                              f"interrupted run (it holds {CHECKPOINT_NAME})")
    try:
        data = read_json(path, "GA checkpoint")
    except InputError as exc:
        raise CheckpointError(str(exc)) from None
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        raise CheckpointError(f"{path}: format: not a {_FORMAT} file; valid: a checkpoint "
                              f"written by jsbcub.ga")
    if data.get("version") != _VERSION:
        raise CheckpointError(f"{path}: version: checkpoint version {data.get('version')!r}; "
                              f"valid: {_VERSION} (the version this code reads)")
    try:
        validate(CheckpointFile, data, path)
    except InputError as exc:
        raise CheckpointError(str(exc)) from None
    return data


def _mismatch(path: Path | None, what: str, want: Mapping[str, Any],
              have: Mapping[str, Any]) -> CheckpointMismatchError:
    keys = sorted(set(want) | set(have), key=lambda k: (k not in want, k))
    diff = "; ".join(f"{k}: checkpoint {have.get(k)!r}, requested {want.get(k)!r}"
                     for k in keys if want.get(k) != have.get(k))
    return CheckpointMismatchError(f"{path}: {what}: the checkpoint is of another run "
                                   f"({diff}); valid: resume with the options it was started "
                                   f"with, or a fresh run in another folder")


def verify_checkpoint(checkpoint_dir: Path | str, config: GAConfig,
                      run: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The checkpoint of `checkpoint_dir` if it continues the run of `config` (and, if
    given, of `run`: what the run optimises); CheckpointError or CheckpointMismatchError
    otherwise. Reads only: nothing is written."""
    data = load_checkpoint(checkpoint_dir)
    path = Path(checkpoint_dir) / CHECKPOINT_NAME
    if run is not None:            # what it optimises first: the clearest difference
        got = data.get("run")
        if not isinstance(got, dict):
            raise CheckpointMismatchError(
                f"{path}: run: the checkpoint does not say what it optimises (written before "
                f"jsbcub recorded it); valid: a checkpoint that records {', '.join(run)}, or "
                f"a fresh run in another folder")
        if dict(run) != got:
            raise _mismatch(path, "run", dict(run), got)
    try:
        stored = GAConfig.from_dict(data["config"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CheckpointError(f"{path}: config: unreadable ({exc}); valid: a GAConfig "
                              f"dict") from None
    want, have = config.to_dict(), stored.to_dict()
    if want != have:
        raise _mismatch(path, "config", want, have)
    return data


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
        return self._loop(st, stop_after)

    # -- the loop ----------------------------------------------------------------------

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
            write_json(self.checkpoint_path, self._snapshot(st, fit))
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
            "format": _FORMAT,
            "version": _VERSION,
            "config": self.config.to_dict(),
            **({} if self.run_info is None else {"run": self.run_info}),
            "generation": st.generation,
            "n_evaluations": st.n_evals,
            "rng_state": st.rng.bit_generator.state,
            "population": [_enc_list(row) for row in st.pop],
            "costs": _enc_list(st.costs),
            "fitness": _enc_list(fit),
            "history": {k: (v if k in ("generation", "evaluations") else _enc_list(v))
                        for k, v in st.hist.items()},
            "best": {"x": _enc_list(st.pop[ib]), "cost": _enc(st.costs[ib])},
            "written_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "versions": {"python": platform.python_version(), "numpy": np.__version__},
        }

    def _restore(self, data: dict[str, Any]) -> _State:
        path = self.checkpoint_path
        try:
            rng = np.random.Generator(np.random.PCG64())
            rng.bit_generator.state = data["rng_state"]
            pop = np.array([[_dec(v) for v in row] for row in data["population"]],
                           dtype=float)
            costs = _dec_array(data["costs"])
            st = _State(generation=int(data["generation"]), pop=pop, costs=costs, rng=rng,
                        n_evals=int(data["n_evaluations"]))
            for k in _HIST_KEYS:
                vals = data["history"][k]
                st.hist[k] = ([int(v) for v in vals] if k in ("generation", "evaluations")
                              else [_dec(v) for v in vals])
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
