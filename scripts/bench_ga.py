"""Benchmark of the GA's evaluation backends, measured side by side in one run.

Objective: the PID-tuning surrogate (`jsbcub.ga.PIDSurrogate`) padded to --cost-ms (default
2 ms) per evaluation by busy-waiting, i.e. CPU-bound like a JSBSim run. GA: the thesis's
settings (N 80, normGeomSelect 0.08, arithXover 4, unifMutation 8) for --generations.

serial_s:      wall time per generation, in-process backend
pool1_s:       the same, process pool with 1 worker (warm)
pool2_s:       the same, process pool with 2 workers (warm)
efficiency_2:  serial_s / (2 pool2_s), parallel efficiency of 2 workers against in-process
efficiency_2_vs_pool1: pool1_s / (2 pool2_s), the pool's own scaling
dask1_s, dask2_s: the same, Dask local cluster of 1 and 2 single-threaded worker processes
               (warm; one task per evaluation)
dask_efficiency_2: serial_s / (2 dask2_s); dask_efficiency_2_vs_dask1: dask1_s / (2 dask2_s)
evals_per_generation: mean evaluations per generation (only changed individuals are
               evaluated: at most 2 x 4 + 8 = 16)
identical:     all five backends produced bit-identical runs
loadavg_1min:  the machine's 1-minute load average at the end (other processes compete for
               the cores: on 2 cores a load above ~1 makes efficiency_2 meaningless)

Time per generation = (run of G generations - run of generation 0 alone) / G, each the best
of --repeat repeats, backends interleaved so that they share the machine's load.

With --jsbsim the objective is the real one of `jsbcub tune pitch` (a JSBSim flight per
evaluation, ~70 ms); use e.g. --generations 5 --repeat 1 there.

Usage: python scripts/bench_ga.py [--json] [--generations G] [--cost-ms MS] [--repeat R]
       [--jsbsim]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from jsbcub.ga import (
    DaskEvaluator,
    GAConfig,
    GeneticAlgorithm,
    PaddedObjective,
    PIDSurrogate,
    ProcessPoolEvaluator,
    SerialEvaluator,
)


def timed_run(cfg: GAConfig, evaluate) -> tuple[float, object]:
    t = time.perf_counter()
    res = GeneticAlgorithm(cfg, evaluate, progress=False).run()
    return time.perf_counter() - t, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--generations", type=int, default=20)
    ap.add_argument("--cost-ms", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jsbsim", action="store_true",
                    help="the real objective instead: the 0.087 rad pitch step on JSBSim "
                         "(jsbcub.tuning.AxisCost); --cost-ms is then measured, not set")
    args = ap.parse_args()
    if args.jsbsim:
        from jsbcub.tuning import AxisCost
        fn = AxisCost("pitch")
        t = time.perf_counter()
        for x in ((2.0, 5.0, 0.2), (10.0, 30.0, 0.5), (20.0, 10.0, 1.0)):
            fn(np.array(x))
        args.cost_ms = (time.perf_counter() - t) / 3 * 1e3
    else:
        fn = PaddedObjective(PIDSurrogate(), args.cost_ms / 1000.0)
    cfg = GAConfig(generations=args.generations, seed=0, objective="itae")
    cfg0 = GAConfig(generations=0, seed=0, objective="itae")
    best: dict[str, float] = {}
    results = {}
    with (ProcessPoolEvaluator(fn, workers=1) as p1, ProcessPoolEvaluator(fn, workers=2) as p2,
          DaskEvaluator(fn, workers=1) as d1, DaskEvaluator(fn, workers=2) as d2):
        backends = {"serial": SerialEvaluator(fn), "pool1": p1, "pool2": p2, "dask1": d1,
                    "dask2": d2}
        warm = np.zeros((4, 3))
        for ev in (p1, p2, d1, d2):
            ev(warm)                                  # workers started before timing
        for _ in range(args.repeat):
            for name, ev in backends.items():
                t_g, res = timed_run(cfg, ev)
                t_0, _ = timed_run(cfg0, ev)
                per_gen = (t_g - t_0) / args.generations
                best[name] = min(best.get(name, float("inf")), per_gen)
                results[name] = res
    ref = results["serial"]
    identical = all(np.array_equal(r.population, ref.population)
                    and np.array_equal(r.costs, ref.costs) for r in results.values())
    evals_per_gen = (ref.n_evaluations - cfg.pop_size) / args.generations
    out = {
        "serial_s": best["serial"],
        "pool1_s": best["pool1"],
        "pool2_s": best["pool2"],
        "efficiency_2": best["serial"] / (2 * best["pool2"]),
        "efficiency_2_vs_pool1": best["pool1"] / (2 * best["pool2"]),
        "dask1_s": best["dask1"],
        "dask2_s": best["dask2"],
        "dask_efficiency_2": best["serial"] / (2 * best["dask2"]),
        "dask_efficiency_2_vs_dask1": best["dask1"] / (2 * best["dask2"]),
        "evals_per_generation": evals_per_gen,
        "cost_ms": args.cost_ms,
        "generations": args.generations,
        "identical": identical,
        "loadavg_1min": os.getloadavg()[0],
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"GA generation, {evals_per_gen:.1f} evaluations of {args.cost_ms:g} ms "
              f"(best of {args.repeat}):")
        print(f"  in-process      {out['serial_s'] * 1e3:8.2f} ms")
        print(f"  pool, 1 worker  {out['pool1_s'] * 1e3:8.2f} ms")
        print(f"  pool, 2 workers {out['pool2_s'] * 1e3:8.2f} ms")
        print(f"  dask, 1 worker  {out['dask1_s'] * 1e3:8.2f} ms")
        print(f"  dask, 2 workers {out['dask2_s'] * 1e3:8.2f} ms")
        print(f"  parallel efficiency at 2 workers: pool {out['efficiency_2']:.2f} vs "
              f"in-process, {out['efficiency_2_vs_pool1']:.2f} vs 1 worker; dask "
              f"{out['dask_efficiency_2']:.2f} vs in-process, "
              f"{out['dask_efficiency_2_vs_dask1']:.2f} vs 1 worker")
        print(f"  identical runs: {identical}; load average {out['loadavg_1min']:.2f}")


if __name__ == "__main__":
    main()
