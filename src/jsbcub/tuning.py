"""GA tuning of the chapter-6 single-axis loops (:mod:`jsbcub.axes`, the test bench: its
axes, sign convention and test signals).

:class:`AxisCost` is the GA's per-individual objective: genes (Kp, Ki, Kd) -> the cost of
the step response (ITAE by default), one JSBSim instance per process, deterministic (the
same genes give the same cost whatever ran before in that process), so every evaluation
backend gives the same GA run.

The bench's names (``AXES``, ``ControllerSpec``, ``evaluate_controller``, ...) are re-exported
here so that imports from ``jsbcub.tuning`` keep working.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

# the bench, re-exported: older code imports these from jsbcub.tuning
from .axes import (
    AXES,
    CONTROLLER_KINDS,
    DOUBLET_RAD,
    DOUBLET_S,
    STEP_RAD,
    STEP_S,
    TUNED_DIR,
    Axis,
    AxisFlight,
    AxisLoop,
    ControllerSpec,
    _flight,
    axis_autopilot,
    classic_spec,
    comparison_specs,
    default_fuzzy_scaling,
    design_axis_pid,
    doublet_reference,
    evaluate_controller,
    fly_profile,
    gains_from_genes,
    genes_from_gains,
    get_axis,
    load_tuned,
    step_reference,
    thesis_specs,
)

__all__ = ["AXES", "Axis", "AxisLoop", "ControllerSpec", "AxisCost", "AxisFlight",
           "STEP_RAD", "STEP_S", "DOUBLET_RAD", "DOUBLET_S", "axis_autopilot",
           "step_reference", "doublet_reference", "evaluate_controller", "TUNED_DIR",
           "load_tuned", "classic_spec", "thesis_specs", "comparison_specs",
           "CONTROLLER_KINDS", "default_fuzzy_scaling", "LOOP_BOUNDS", "tuning_config",
           "run_tuning", "design_axis_pid", "make_axis_evaluator", "get_axis",
           "gains_from_genes", "genes_from_gains", "robust_seeds", "MAX_ROBUST_SEEDS"]


@dataclass(frozen=True)
class AxisCost:
    """The GA objective: genes (Kp, Ki, Kd) of a `kind` controller on `axis` -> cost of the
    0.087 rad step on JSBSim (`objective`: a name in jsbcub.ga.cost_functions). Diverged
    flights cost +inf. Picklable (a plain frozen dataclass): every backend can run it."""

    axis: str
    kind: str = "pid"
    objective: str = "itae"
    airspeed: float = 15.0
    altitude: float = 150.0
    b: float = 1.0
    k1: float | None = None
    k2: float | None = None
    duration_s: float = STEP_S
    gains: str = "classical"
    aircraft: str = "j3cub"
    reuse_instance: bool = True
    """Fly every evaluation of this process in one JSBSim instance, reset exactly to a new
    one's start (AxisFlight); False: a new instance per evaluation (the same costs)."""
    native: bool = True
    """Fly the loops inside JSBSim where jsbcub.native has them (the pitch PID objective:
    the same costs, bit for bit, as the Python loops; tests/test_native.py)."""
    turbulence_seeds: tuple[int, ...] = ()
    """The robust objective (issue 14 item 4): with seeds, the cost is the mean of the
    single-condition costs over calm air and the step flown through moderate Dryden
    turbulence of each seed (+inf if any diverges); () (default): calm air alone."""

    def __post_init__(self) -> None:
        from .ga import get_cost_function
        get_axis(self.axis)
        get_cost_function(self.objective)
        ControllerSpec("check", self.kind, 0.0, 0.0, 0.0)
        seeds = tuple(self.turbulence_seeds)
        if any(isinstance(s, bool) or not isinstance(s, int | np.integer) or s < 0
               for s in seeds):
            raise ValueError(f"turbulence_seeds {seeds!r}: valid: integers >= 0")
        object.__setattr__(self, "turbulence_seeds", tuple(int(s) for s in seeds))

    def spec(self, x: Sequence[float]) -> ControllerSpec:
        """Genes (|Kp|, |Ki|, |Kd|), or (|Kp|, |Ki|, |Kd|, K1, K2) for a fuzzy PID that
        tunes its scaling gains too (:func:`gains_from_genes`)."""
        k1, k2 = (float(x[3]), float(x[4])) if len(x) == 5 else (self.k1, self.k2)
        return ControllerSpec("candidate", self.kind, *gains_from_genes(x), b=self.b,
                              k1=k1, k2=k2)

    def __call__(self, x: np.ndarray) -> float:
        if not self.turbulence_seeds:
            return self.cost_in(x, None)
        costs = [self.cost_in(x, None)]
        for s in self.turbulence_seeds:
            if not math.isfinite(costs[-1]):
                return math.inf
            costs.append(self.cost_in(x, s))
        c = math.fsum(costs) / len(costs)
        return c if math.isfinite(c) else math.inf

    def cost_in(self, x: np.ndarray, turbulence_seed: int | None = None) -> float:
        """The single-condition cost: calm air (None) or moderate Dryden of that seed."""
        from .ga import get_cost_function
        ax = AXES[self.axis]
        res = _flight(self.airspeed, self.altitude, self.gains, self.aircraft).fly(
            ax, self.spec(x), "step", turbulence_seed=turbulence_seed,
            duration_s=self.duration_s, reuse_instance=self.reuse_instance,
            native=self.native)
        if res["diverged"]:
            return math.inf
        y = res["signal"]
        if ax.name == "yaw":
            y = res["base"] + np.unwrap(y - res["base"])
        e = res["reference"] - y
        c = float(get_cost_function(self.objective)(res["t"], e, y - res["base"]))
        return c if math.isfinite(c) else math.inf


MAX_ROBUST_SEEDS = 100
"""Largest K of a robust tuning run (``jsbcub tune --robust K``)."""


def robust_seeds(seed: int, k: int) -> tuple[int, ...]:
    """The K turbulence seeds of a robust tuning run with GA seed `seed`: integers in
    [1, 2^31 - 1) drawn from ``SeedSequence([seed, 14])`` (14: this issue; independent of
    the GA's own stream and of the Monte Carlo's ``SeedSequence([seed, i])`` samples)."""
    if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_ROBUST_SEEDS:
        from .errors import InputError
        raise InputError(f"--robust {k!r}; valid: an integer in 0..{MAX_ROBUST_SEEDS}")
    if k == 0:
        return ()
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 14]))
    return tuple(int(v) for v in rng.integers(1, 2**31 - 1, size=k))


def _operator_sets() -> Mapping[str, tuple]:
    """Mutation sets by name: "thesis" (unifMutation 8, the thesis's setting) and "gaot"
    (GAOT's default multiNonUnif 6, nonUnif 4, unif 4)."""
    from .ga import GAOT_DEFAULT_MUTATIONS, OperatorSpec
    return {"thesis": (OperatorSpec("unifMutation", 8),), "gaot": GAOT_DEFAULT_MUTATIONS}


def installed_tuned_dir() -> Path:
    """The tuned-controller folder `--install` writes (controllers/tuned of the data root)."""
    try:
        from .resources import controllers_dir
        return Path(controllers_dir()) / "tuned"
    except ImportError:
        return TUNED_DIR


LOOP_BOUNDS: Mapping[str, tuple[tuple[float, float], ...]] = {
    "pitch": ((0.0, 50.0), (0.0, 150.0), (0.0, 5.0)),
    "roll": ((0.0, 20.0), (0.0, 50.0), (0.0, 2.0)),
    "yaw": ((0.0, 40.0), (0.0, 40.0), (0.0, 10.0)),
}
"""Default GA search bounds of the genes (|Kp|, |Ki|, |Kd|) per loop; the initial population is
uniform in them. Each covers about 5x our classic gain of that loop (axis_classic.json,
classical.json) in the stabilising sign. The thesis's [-100, 100] (initial [0, 40]) for
every gene (``bounds="thesis"``) spends half its volume on destabilising signs and gives Kd
the range of Kp, while Kd's useful range here is ~50x smaller: with it a population of 40
held no individual better than ITAE 0.045 on the pitch loop and never left that plateau,
and on the roll loop (which limit-cycles above Kp ~ 8) the GA ended 20x worse than our
classic PID."""


def _gene_bounds(axis: str, bounds: str | Sequence[float] | None
                 ) -> tuple[tuple, tuple]:
    from .ga import THESIS_BOUNDS, THESIS_INIT_BOUNDS
    if bounds is None or (isinstance(bounds, str) and bounds == "loop"):
        return LOOP_BOUNDS[axis], LOOP_BOUNDS[axis]
    if isinstance(bounds, str):
        if bounds != "thesis":
            raise ValueError(f"bounds {bounds!r}: give 'thesis', 'loop', LOW HIGH or six "
                             f"numbers (LOW HIGH for Kp, Ki, Kd)")
        return THESIS_BOUNDS, THESIS_INIT_BOUNDS
    v = [float(x) for x in bounds]
    if len(v) == 2:
        b = ((v[0], v[1]),) * 3
    elif len(v) == 6:
        b = ((v[0], v[1]), (v[2], v[3]), (v[4], v[5]))
    else:
        raise ValueError(f"bounds: {len(v)} numbers given; give LOW HIGH (every gain) or "
                         f"six numbers (LOW HIGH for Kp, Ki, Kd)")
    lim = 1e4                    # jsbcub.schema.LIMITS["gain_abs"]: no gain file holds more
    if not all(math.isfinite(x) and abs(x) <= lim for x in v):
        from .errors import InputError
        raise InputError(f"bounds {' '.join(f'{x:g}' for x in v)}: a gain bound outside "
                         f"[-{lim:g}, {lim:g}]; valid: |bound| <= {lim:g}")
    return b, b


SCALING_BOUNDS = ((0.5, 50.0), (0.01, 5.0))
"""GA bounds of the fuzzy PID's K1 (1/rad) and K2 (s/rad) when they are tuned too."""


MAX_EVALUATIONS = 1_000_000
"""Largest GA budget of a tuning run, pop x (generations + 1) JSBSim flights (about 1.5 h
per core at 5 ms a flight; the thesis's run is 80 x 221 = 17 680)."""


def _check_budget(pop: Any, gens: Any) -> None:
    from .errors import InputError
    if isinstance(pop, int) and isinstance(gens, int) and pop >= 0 and gens >= 0 \
            and pop * (gens + 1) > MAX_EVALUATIONS:
        raise InputError(f"--pop {pop} x (--gens {gens} + 1) = {pop * (gens + 1)} "
                         f"evaluations; valid: at most {MAX_EVALUATIONS}")


def tuning_config(axis: str, kind: str, *, pop: int = 80, gens: int = 220, seed: int = 0,
                  objective: str = "itae", bounds: str | Sequence[float] | None = None,
                  operators: str = "gaot", tune_scaling: bool = False):
    """The GAConfig of a tuning run (3 genes Kp, Ki, Kd), validated. bounds: None or "loop"
    (:data:`LOOP_BOUNDS`), "thesis" ([-100, 100], initial [0, 40]), (low, high) for every
    gene or six numbers; the initial population is uniform in the search bounds except for
    "thesis". tune_scaling: two more genes, the fuzzy PID's K1 and K2 (:data:`SCALING_BOUNDS`).
    """
    from .ga import GAConfig, OperatorSpec
    get_axis(axis)
    _check_budget(pop, gens)
    ControllerSpec("check", kind, 0.0, 0.0, 0.0)
    sets = _operator_sets()
    if operators not in sets:
        raise ValueError(f"unknown operator set {operators!r}; valid: {', '.join(sets)}")
    b, ib = _gene_bounds(axis, bounds)
    if tune_scaling:
        if kind != "fuzzy-pid":
            raise ValueError("tune_scaling (K1, K2 genes) applies to the fuzzy-pid controller")
        b, ib = tuple(b) + SCALING_BOUNDS, tuple(ib) + SCALING_BOUNDS
    return GAConfig(pop_size=pop, generations=gens, seed=seed, objective=objective,
                    mutations=sets[operators], crossovers=(OperatorSpec("arithXover", 4),),
                    bounds=b, init_bounds=ib)


def make_axis_evaluator(cost: AxisCost, workers: int = 2, scheduler: str | None = None,
                        backend: str | None = None, scheduler_timeout_s: float = 10.0):
    """The evaluation backend: "dask" when a scheduler address is given (or backend
    "dask": a local cluster), else "process" (default) or "serial"."""
    from .ga import make_evaluator
    if scheduler is not None:
        backend = "dask"
    backend = backend or ("serial" if workers == 1 else "process")
    opts: dict[str, Any] = {}
    if backend in ("process", "dask"):
        opts["workers"] = workers
    if backend == "dask" and scheduler is not None:
        opts["scheduler"] = scheduler
        opts["timeout_s"] = scheduler_timeout_s
    return make_evaluator(cost, backend, **opts), backend


def run_tuning(axis: str, kind: str, *, pop: int = 80, gens: int = 220, seed: int = 0,
               objective: str = "itae", bounds: str | Sequence[float] | None = None,
               operators: str = "gaot", workers: int = 2, scheduler: str | None = None,
               backend: str | None = None, run_dir: Path | str | None = None,
               resume: bool = False, out_dir: Path | str | None = None,
               progress: bool = True, stop_after: int | None = None,
               scheduler_timeout_s: float = 10.0, tune_scaling: bool = False,
               install: bool = False, command: str | None = None,
               aircraft: str = "j3cub", robust: int = 0) -> dict[str, Any]:
    """GA-tune the (Kp, Ki, Kd) of a `kind` controller on `axis` on JSBSim, checkpointing
    every generation in `run_dir` (default ``runs/tune/<axis>_<kind>_seed<seed>``); with
    `resume` continue the run checkpointed there.

    Every input is checked (config, loop, controller, backend and its scheduler) before a
    checkpoint is touched. Each session writes ``history.csv`` (plain numbers),
    ``history.png`` and ``provenance.json`` into `run_dir`; a completed run is verified on
    the step and doublet and written to ``out_dir/<axis>_<kind>.json`` (default `out_dir`:
    `run_dir`, exactly) with its provenance; each folder's files all or none
    (:func:`jsbcub.io.output_set`). Only ``install=True`` also writes the record to the
    committed ``controllers/tuned/<axis>_<kind>.json`` (:func:`installed_tuned_dir`).
    `command`: the command line for the provenance (default sys.argv). Returns the record.

    tune_scaling: a fuzzy PID's K1, K2 become genes 4 and 5 (default: the thesis's three
    genes, K1 K2 hand-set by :func:`default_fuzzy_scaling`). Measured on the pitch loop: the
    five-gene GA reaches calm-air ITAE 0.00181 (three genes 0.00234) with K2 at 4.97 s/rad,
    so that any error rate above 0.2 rad/s saturates the FIS input; in moderate turbulence
    the adaptation then chases the gusts (ITAE 0.153 against our classic PID's 0.022, seed
    12). Tuned in calm air, the hand-set scaling is the robust choice.

    robust: K > 0 tunes on the robust objective, the mean cost over calm air and K
    moderate-Dryden seeds (:func:`robust_seeds` of `seed`; AxisCost.turbulence_seeds), each
    evaluation K + 1 flights; the controller is labelled ``..._robust``. Not with
    `install` (controllers/tuned/ holds the calm-air GA's controllers)."""
    import time

    from .ga import GeneticAlgorithm
    from .ga import resume as ga_resume
    from .io import check_out_dir, output_set, write_json, write_text
    from .provenance import provenance, write_provenance
    cfg = tuning_config(axis, kind, pop=pop, gens=gens, seed=seed, objective=objective,
                        bounds=bounds, operators=operators, tune_scaling=tune_scaling)
    ax = AXES[axis]
    seeds = robust_seeds(seed, robust)
    if seeds and install:
        from .errors import InputError
        raise InputError("--install with --robust: controllers/tuned/ holds the calm-air "
                         "GA's controllers; valid: --robust with --out DIR")
    k1, k2 = default_fuzzy_scaling(ax) if kind == "fuzzy-pid" else (None, None)
    cost = AxisCost(axis, kind, objective, k1=k1, k2=k2, aircraft=aircraft,
                    turbulence_seeds=seeds)
    run_dir = Path(run_dir) if run_dir is not None else \
        Path("runs") / "tune" / f"{axis}_{kind}_seed{seed}"
    # what the checkpoint must have optimised to be resumed, beside the GA config
    run_info = {"loop": axis, "controller": kind, "objective": objective,
                "tune_scaling": bool(tune_scaling)}
    if aircraft != "j3cub":              # (records of j3cub runs keep their keys)
        run_info["aircraft"] = aircraft
    if seeds:                            # (calm-air runs keep their keys)
        run_info["turbulence_seeds"] = list(seeds)
    if resume:           # refused before any worker starts or any file is written
        from .ga import verify_checkpoint
        verify_checkpoint(run_dir, cfg, run_info)
    if not resume and (run_dir / "ga_checkpoint.json").is_file():
        from .ga import CheckpointError
        raise CheckpointError(f"{run_dir / 'ga_checkpoint.json'} exists: pass --resume "
                              f"{run_dir} to continue it, or choose another --out")
    t0 = time.perf_counter()
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    out_dir = check_out_dir(run_dir if out_dir is None else out_dir)
    ev, backend_used = make_axis_evaluator(cost, workers, scheduler, backend,
                                           scheduler_timeout_s)
    with ev:
        if resume:
            res = ga_resume(run_dir, ev, cfg, stop_after=stop_after, progress=progress,
                            run=run_info)
        else:
            res = GeneticAlgorithm(cfg, ev, checkpoint_dir=run_dir, progress=progress,
                                   run=run_info).run(stop_after=stop_after)
        wall = time.perf_counter() - t0
        h = res.history
        lines = ["generation,evaluations,best_cost,mean_cost"]
        # repr of a Python float: the shortest text that reads back to the same double
        lines += [f"{int(g)},{int(e)},{float(b)!r},{float(m)!r}" for g, e, b, m in
                  zip(h.generation, h.evaluations, h.best_cost, h.mean_cost, strict=True)]
        if tune_scaling:
            k1, k2 = float(res.x[3]), float(res.x[4])
        label = f"{kind.replace('-', '_')}_ga" if kind == "fuzzy-pid" else "ga_pid"
        fname = f"{axis}_{kind.replace('-', '_')}.json"
        spec = ControllerSpec(label + ("_robust" if seeds else ""), kind, *gains_from_genes(res.x),
                              k1=k1, k2=k2, source=f"jsbcub tune {axis} --controller {kind} "
                              f"--robust {len(seeds)} --seed {seed}" if seeds else
                              f"controllers/tuned/{fname}")
        record: dict[str, Any] = {
            "controller": spec.to_dict(),
            "loop": axis,
            "best_cost": res.cost,
            "completed": res.completed,
            "generation": res.generation,
            "evaluations": res.n_evaluations,
            "provenance": provenance(command=command, seeds={"ga": seed}, extra={
                "made_by": f"jsbcub tune {axis} --controller {kind}",
                "seed": seed, "objective": objective, "operators": operators,
                "bounds": "loop" if bounds is None else bounds,
                "genes": ["kp", "ki", "kd"] + (["k1", "k2"] if tune_scaling else []),
                "ga_config": cfg.to_dict(),
                "budget": {"pop": pop, "generations": gens, "evaluations": res.n_evaluations},
                "test": f"{STEP_RAD} rad step of the {ax.signal} reference, {STEP_S} s, "
                        f"JSBSim at 15 m/s, 150 m (jsbcub.tuning.AxisCost)" + (
                            f", the mean over calm air and moderate Dryden seeds "
                            f"{', '.join(map(str, seeds))} (--robust {len(seeds)})"
                            if seeds else ""),
                **({"turbulence_seeds": list(seeds)} if seeds else {}),
                "backend": backend_used, "workers": workers, "wall_s_this_session": wall,
                "run_dir": str(run_dir),
            }),
        }
        name = f"{axis}_{kind.replace('-', '_')}.json"
        same = out_dir.resolve() == run_dir.resolve()
        with output_set(run_dir) as stage:
            write_text(stage / "history.csv", "\n".join(lines) + "\n")
            # the verification's step and doublet fly on the GA's workers (each has the trim
            # and instance built; the same numbers as here) while this process draws the plot
            with ThreadPoolExecutor(1) as side:
                verified = side.submit(evaluate_controller, ax, spec, aircraft=aircraft,
                                       run_flights=partial(ev.map, fn=fly_profile)
                                       ) if res.completed else None
                res.plot(stage / "history.png", f"GA {kind} on the {axis} loop (seed {seed})")
                if verified is not None:
                    record["verified_nonlinear"] = verified.result()
            if res.completed and same:
                write_json(stage / name, record)
            write_provenance(stage, record["provenance"])
    if res.completed and not same:
        with output_set(out_dir) as stage:
            write_json(stage / name, record)
            write_provenance(stage, record["provenance"])
    if res.completed and install:
        write_json(installed_tuned_dir() / name, record)
    return record
