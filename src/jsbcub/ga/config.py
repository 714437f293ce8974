"""The settings of a GA run (:class:`GAConfig`, its operators :class:`OperatorSpec`) and
their checks: everything that determines a run, validated before it starts.

Sizes are bounded (:data:`MAX_POP_SIZE`, :data:`MAX_GENERATIONS`, :data:`MAX_GENES`) so that
a mistyped size fails at once instead of exhausting memory.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .costs import cost_functions, fitness_transforms

__all__ = [
    "Bounds",
    "CROSSOVER_NAMES",
    "GAConfig",
    "GAOT_DEFAULT_MUTATIONS",
    "MAX_GENERATIONS",
    "MAX_GENES",
    "MAX_POP_SIZE",
    "MUTATION_NAMES",
    "OperatorSpec",
    "THESIS_BOUNDS",
    "THESIS_INIT_BOUNDS",
]

CROSSOVER_NAMES = ("arithXover",)
MUTATION_NAMES = ("unifMutation", "nonUnifMutation", "multiNonUnifMutation")

Bounds = tuple[tuple[float, float], ...]
THESIS_BOUNDS: Bounds = ((-100.0, 100.0),) * 3     # sec. 6.5.3, search
THESIS_INIT_BOUNDS: Bounds = ((0.0, 40.0),) * 3     # sec. 6.5.2, initial population
MAX_POP_SIZE = 10_000
MAX_GENERATIONS = 100_000
MAX_GENES = 64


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
    250 for plain PID); generations: reproduction cycles (see :mod:`.engine` on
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
