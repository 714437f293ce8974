"""Benchmark of the JSBSim adapter, measured side by side in one run.

raw:      `fdm.run()` alone, steps/s
adapter:  one closed-loop step as the flight kernel takes it (jsbcub.kernel.run_flight):
          write the 4 inputs, `run()`, read the 12-state vector (SI, Python floats) with the
          non-finite check (Simulator.set_inputs + Simulator.advance), steps/s
ratio:    adapter / raw (target >= 0.8). step_array_ratio: the same with Simulator.step(),
          which also builds the state's numpy array (what the kernel paid before advance)
trim_s, linearize_s: wall time of `trim` at 15 m/s, 150 m and of the full 12-state
          linearization (32 evaluations with a settled engine) (target: sum < 0.3 s)
loop_pid_ratio, loop_fuzzy_ratio: bare JSBSim time (960 `fdm.run()` from the pitch trim,
          the 4 s step at 1/240 s) over the time of one evaluation of the GA's pitch
          objective as the GA flies it (`AxisCost("pitch", kind)(genes)`: the process's
          one JSBSim instance reset exactly to a new one's start and put at the trim,
          then the 960 closed-loop steps; the PID's loops inside JSBSim, jsbcub.native,
          the fuzzy PID's in Python) with a PID / the fuzzy PID, interleaved with the
          bare runs; target >= 0.5. instance_s: a new instance (Simulator() and
          start_at), what every evaluation paid before the exact reset.
          loop_pid_before_ratio, loop_fuzzy_before_ratio: the same objectives flown as
          before (a new instance per evaluation, every loop in Python:
          AxisCost(reuse_instance=False, native=False)); the same costs bit for bit.
tune_pitch_pid_s, tune_pitch_fuzzy_s: wall time of the thesis-sized tuning run (pop 80,
          220 generations, 2 worker processes, seed 0) of the pitch loop (jsbcub.tuning.
          run_tuning: GA, verification flights, files), measured on --tune-fraction of the
          generations (default 1: the full run; a fraction f < 1 flies 220 f generations
          and scales the GA's part, workers' start-up included, by (220 + 1) / (g + 1):
          an overestimate, ~1.5x at 0.1); tune_fraction and the measured
          tune_pitch_*_measured_s say so; --tune-fraction 0 skips it (null).
          tune_pitch_*_tail_s: the part after the GA (verification flights on the
          workers, the history plot, the files), not scaled.
          Targets <= 20 s (PID), <= 25 s (fuzzy PID) on 2 idle cores.
scenario_flights_per_s: run_scenario of heading_90 flown for 60 s (trim, 7 loops, the
          scenario's full log every 2 steps), flights per second on one core.

Usage: python scripts/bench_core.py [--json] [--steps N] [--repeat R] [--tune-fraction F]
Each figure is the best of R repeats (least disturbed by the machine's other load); the
machine's load average over the run is in `load_avg_1min`, and `cpu_steal_frac` is the
share of the CPU time over the run that a virtual machine's host took (/proc/stat's
steal; null where there is none to read): the load average does not show it, and the
wall times above grow with it.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

from jsbcub.axes import AXES, _flight, default_fuzzy_scaling
from jsbcub.kernel import start_at
from jsbcub.linearize import linearize
from jsbcub.scenario import parse_scenario, run_scenario
from jsbcub.sim import Simulator
from jsbcub.trim import trim
from jsbcub.tuning import AxisCost, run_tuning

ROOT = Path(__file__).resolve().parent
GENES = np.array([20.0, 60.0, 1.5])        # a stable pitch PID (|Kp|, |Ki|, |Kd|)


def _cpu_times() -> tuple[int, int] | None:
    """(steal, total) jiffies of all CPUs from /proc/stat, or None if unreadable."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu" or len(fields) < 9:
        return None
    v = [int(x) for x in fields[1:9]]       # user nice system idle iowait irq softirq steal
    return v[7], sum(v)


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tune-fraction", type=float, default=1.0,
                    help="fraction of the 220 generations the tuning runs fly (0 skips)")
    args = ap.parse_args()
    if not 0.0 <= args.tune_fraction <= 1.0:
        ap.error(f"--tune-fraction {args.tune_fraction}; valid: 0..1")
    n = args.steps
    cpu0 = _cpu_times()
    sim = Simulator()
    tr = trim(sim)
    fdm = sim.fdm
    u = [0.0, 0.0, 0.0, 0.0]

    def raw() -> None:
        run = fdm.run
        for _ in range(n):
            run()

    def adapter() -> None:
        # code without Simulator.advance (a "before" run): the kernel's step was step()
        set_inputs, advance = sim.set_inputs, getattr(sim, "advance", sim.step)
        for _ in range(n):
            set_inputs(u)
            advance()

    def step_array() -> None:
        set_inputs, step = sim.set_inputs, sim.step
        for _ in range(n):
            set_inputs(u)
            step()

    def reset() -> None:
        sim.set_state(tr.state, tr.inputs)
        sim.set_trims(tr.inputs)
        sim.set_inputs(u)
        sim.start_flight()

    t_raw = t_ad = t_arr = float("inf")
    for _ in range(args.repeat):         # interleaved so all see the same machine load
        reset()
        t_raw = min(t_raw, best(raw, 1))
        reset()
        t_ad = min(t_ad, best(adapter, 1))
        reset()
        t_arr = min(t_arr, best(step_array, 1))
    t_trim = best(lambda: trim(sim), args.repeat)
    tr = trim(sim)
    t_lin = best(lambda: linearize(sim, tr), args.repeat)
    out = {"raw_steps_per_s": n / t_raw, "adapter_steps_per_s": n / t_ad,
           "ratio": t_raw / t_ad, "step_array_ratio": t_raw / t_arr, "trim_s": t_trim,
           "linearize_s": t_lin}
    out.update(loop_ratios(args.repeat))
    out.update(scenario_speed(args.repeat))
    out.update(tune_times(args.tune_fraction))
    out["load_avg_1min"] = os.getloadavg()[0]
    cpu1 = _cpu_times()
    out["cpu_steal_frac"] = (None if cpu0 is None or cpu1 is None or cpu1[1] <= cpu0[1]
                             else (cpu1[0] - cpu0[0]) / (cpu1[1] - cpu0[1]))
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"raw fdm.run()            {out['raw_steps_per_s']:>12,.0f} steps/s")
        print(f"adapter (4 in, 12 out)   {out['adapter_steps_per_s']:>12,.0f} steps/s")
        print(f"ratio adapter/raw        {out['ratio']:>12.3f}   (target >= 0.8)")
        print(f"trim                     {t_trim * 1e3:>12.1f} ms")
        print(f"linearize (12 states)    {t_lin * 1e3:>12.1f} ms")
        print(f"trim + linearize         {(t_trim + t_lin) * 1e3:>12.1f} ms  (target < 300 ms)")
        for k in ("loop_pid_ratio", "loop_fuzzy_ratio", "loop_pid_before_ratio",
                  "loop_fuzzy_before_ratio", "bare_960_s", "objective_pid_s",
                  "objective_fuzzy_s", "instance_s", "scenario_flights_per_s",
                  "tune_pitch_pid_s", "tune_pitch_fuzzy_s", "tune_fraction", "load_avg_1min",
                  "cpu_steal_frac"):
            print(f"{k:<24} {out[k]!r:>12}")


def loop_ratios(repeat: int) -> dict[str, float | None]:
    """Bare 960 fdm.run() from the pitch trim against one GA pitch objective evaluation
    (PID, fuzzy PID) as the GA flies it, and as the landed code of issue 13 flew it (a new
    instance per evaluation, the PID's loops in Python), interleaved, best of `repeat`."""
    fl = _flight(15.0, 150.0, "classical")
    tr = fl.trim
    k1, k2 = default_fuzzy_scaling(AXES["pitch"])
    pid, fuzzy = AxisCost("pitch", "pid"), AxisCost("pitch", "fuzzy-pid", k1=k1, k2=k2)
    try:
        pid_old = AxisCost("pitch", "pid", reuse_instance=False, native=False)
        fuzzy_old = AxisCost("pitch", "fuzzy-pid", k1=k1, k2=k2, reuse_instance=False)
    except TypeError:                   # code without the options (a "before" run)
        pid_old = fuzzy_old = None
    steps = int(round(4.0 / fl.sim.dt))

    def bare() -> float:
        sim = Simulator()
        start_at(sim, tr.state, tr.inputs)
        run = sim.fdm.run
        t = time.perf_counter()
        for _ in range(steps):
            run()
        return time.perf_counter() - t

    def timed(f) -> float:
        t = time.perf_counter()
        f()
        return time.perf_counter() - t

    def instance() -> None:
        start_at(Simulator(), tr.state, tr.inputs)

    pid(GENES), fuzzy(GENES)                  # warm: surfaces, gains, trim, instance built
    tb = tp = tf = ti = tpo = tfo = float("inf")
    for _ in range(max(repeat, 3)):
        tb = min(tb, bare())
        tp = min(tp, timed(lambda: pid(GENES)))
        tb = min(tb, bare())
        tf = min(tf, timed(lambda: fuzzy(GENES)))
        ti = min(ti, timed(instance))
        if pid_old is not None:
            tb = min(tb, bare())
            tpo = min(tpo, timed(lambda: pid_old(GENES)))
            tfo = min(tfo, timed(lambda: fuzzy_old(GENES)))
    old = pid_old is not None
    return {"loop_pid_ratio": tb / tp, "loop_fuzzy_ratio": tb / tf, "bare_960_s": tb,
            "objective_pid_s": tp, "objective_fuzzy_s": tf, "instance_s": ti,
            "loop_pid_before_ratio": tb / tpo if old else None,
            "loop_fuzzy_before_ratio": tb / tfo if old else None}


def scenario_speed(repeat: int) -> dict[str, float]:
    """heading_90 flown for 60 s through run_scenario, flights/s (best of `repeat`)."""
    with open(ROOT / "scenarios" / "heading_90.toml", "rb") as f:
        d = tomllib.load(f)
    d["duration_s"] = 60.0
    sc = parse_scenario(d, "heading_90 (60 s)")
    best_s = float("inf")
    for _ in range(max(1, min(repeat, 3))):
        t = time.perf_counter()
        run_scenario(sc)
        best_s = min(best_s, time.perf_counter() - t)
    return {"scenario_flights_per_s": 1.0 / best_s}


def tune_times(fraction: float) -> dict[str, float | None]:
    """The thesis-sized pitch tuning (pop 80 x 220 generations, 2 workers) on `fraction`
    of the generations, scaled by generations to 220."""
    out: dict[str, float | None] = {"tune_fraction": fraction}
    if fraction == 0:
        return out | {"tune_pitch_pid_s": None, "tune_pitch_fuzzy_s": None}
    gens = max(1, int(round(220 * fraction)))
    for kind, key in (("pid", "pid"), ("fuzzy-pid", "fuzzy")):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            rec = run_tuning("pitch", kind, pop=80, gens=gens, seed=0, workers=2,
                             run_dir=Path(tmp) / "run", progress=False, command="bench_core")
            wall = time.perf_counter() - t
        ga = rec["provenance"]["wall_s_this_session"]     # workers' start and the GA
        out[f"tune_pitch_{key}_measured_s"] = wall
        out[f"tune_pitch_{key}_tail_s"] = wall - ga     # verification, plot, files
        # the GA's part scales with the generations, the verification flights and the
        # written files do not (the workers' start-up is scaled too: an overestimate)
        out[f"tune_pitch_{key}_s"] = (wall - ga) + ga * 221 / (gens + 1)
    return out


if __name__ == "__main__":
    main()
