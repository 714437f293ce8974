"""Controllers judged by statistics (issue 14 item 4): the chapter-6 comparison loops flown in
Monte Carlo on both aircraft, beside today's single-sample (calm-air) numbers.

For each aircraft (j3cub, the calibrated model; j3cub_geometry, the geometry twin), each loop
(compare:pitch, compare:roll, compare:yaw) and each controller of the comparison
(jsbcub.axes.comparison_specs: fuzzy_pid_ga, fuzzy_pid, ga_pid, classic_pid,
thesis_classic_pid), --samples samples of ``jsbcub montecarlo compare:LOOP --uncertainty all``
(sample i: ``SeedSequence([seed, i])`` -> a moderate Dryden seed and the parameter draw of
jsbcub.uncertainty; every controller flies the same samples), and writes
``DIR/robustness.json`` (atomically, with its provenance):

* per aircraft, loop and controller: samples, diverged (count and fraction), trim failures,
  each requirement's p_meet with its Wilson 95 % interval (the loop's step limits, as
  jsbcub.montecarlo: pitch settling <= 1.5 s and overshoot <= 10 %; roll and yaw
  jsbcub.axes.AXIS_REQUIREMENTS), all requirements together, the distributions of the step
  ITAE and the doublet RMS, and beside them ``calm_air``: the single flight of
  jsbcub.compare.compare_loop (calm air, nominal parameters) with its metrics and whether it
  meets each requirement;
* per aircraft and loop ``paired``: the GA-tuned fuzzy PID minus our classic PID on the step
  ITAE over the samples both flew (mean difference, percentile-bootstrap 95 % interval, seed
  0, 10 000 resamples) and the verdict: "fuzzy PID + GA better" when the interval lies below
  zero, "classic PID better" when above, "no difference resolved" when it contains zero;
* ``--extra LOOP=FILE`` (repeatable): a tuned-controller record (jsbcub tune's JSON) flown on
  that loop's samples as one more controller, labelled by the record's label unless
  ``LOOP=LABEL:FILE``, and paired against our classic PID the same way (``paired_extra``);
  the labels ``fuzzy_pid_ga_robust`` and ``ga_pid_robust`` are kept for a fuzzy PID and a
  PID record GA-tuned on the robust objective (``jsbcub tune --robust K``, whose own label
  is that one);
* per aircraft and loop ``tuned_vs_classic``: the four-way comparison, each GA-tuned
  controller minus our classic PID on the step ITAE as ``paired``, by label: the calm-air
  objective's ``fuzzy_pid_ga`` and ``ga_pid`` (the comparison's) and the robust objective's
  ``fuzzy_pid_ga_robust`` and ``ga_pid_robust`` (extras), each with ``kind``, ``objective``
  and ``beats_classic_pid`` (true only when the whole interval lies below zero); a label
  not flown is listed in ``not_flown``; the top-level ``verdicts`` repeats every verdict,
  {aircraft: {loop: {label: verdict}}};
* ``--controllers a,b``: only these controllers of the comparison (default all).

The provenance's ``wall_s`` holds the measured throughput (wall time, CPU time of this process
and its workers, flights = samples x controllers x 2 tests, flights/s per core); it changes
from run to run and jsbcub reproduce does not compare it.

Usage: python scripts/robustness_stats.py [--out DIR] [--samples N] [--seed S] [--workers W]
       [--aircraft A,B] [--loops pitch,roll,yaw] [--controllers A,B]
       [--extra LOOP=[LABEL:]FILE]
(default out: runs/robustness, N = 200, S = 1, W = 2)
"""

from __future__ import annotations

import dataclasses
import resource
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from jsbcub.errors import InputError

AIRCRAFT = ("j3cub", "j3cub_geometry")
# What each aircraft's samples draw. The geometry twin's documented coefficient ranges are
# j3cub's widened to take in the AVL values (aircraft/j3cub_geometry/coefficients.toml), so
# drawing them mostly replaces the twin's own derivatives by j3cub-like ones: its samples
# then fly turbulence about its nominal model, and the parameter draw only on j3cub.
UNCERTAINTY = {"j3cub": "all", "j3cub_geometry": "turbulence"}
LOOPS = ("pitch", "roll", "yaw")
FUZZY_GA, CLASSIC = "fuzzy_pid_ga", "classic_pid"
# The four-way comparison: label -> (kind, objective, its verdict when it beats classic_pid).
TUNED = {
    FUZZY_GA: ("fuzzy-pid", "calm air", "fuzzy PID + GA better"),
    "ga_pid": ("pid", "calm air", "GA PID better"),
    "fuzzy_pid_ga_robust": ("fuzzy-pid", "robust", "fuzzy PID + GA (robust) better"),
    "ga_pid_robust": ("pid", "robust", "GA PID (robust) better"),
}
ROBUST_LABELS = {k: lab for lab, (k, obj, _) in TUNED.items() if obj == "robust"}
OBJECTIVES = {"calm air": "the GA's cost in calm air (jsbcub tune)",
              "robust": "the mean GA cost over calm air and K moderate Dryden seeds "
                        "(jsbcub tune --robust K)"}
VERDICTS = ("fuzzy PID + GA better", "no difference resolved", "classic PID better")
SUMMARY_METRICS = ("itae", "doublet_rms", "settling_time_s", "overshoot_pct")


def verdict(ci95: Sequence[float] | None, better: str = VERDICTS[0],
            worse: str = VERDICTS[2]) -> str:
    """The verdict of a paired difference a - b of an error metric from its 95 % interval:
    `better` (a lower) when the interval lies below zero, `worse` when above, else
    "no difference resolved" (and "no pairs" without an interval)."""
    if ci95 is None:
        return "no pairs"
    lo, hi = ci95
    if hi < 0.0:
        return better
    if lo > 0.0:
        return worse
    return VERDICTS[1]


def _cpu_s() -> float:
    t = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        r = resource.getrusage(who)
        t += r.ru_utime + r.ru_stime
    return t


def _controller_summary(runs: Sequence[Mapping[str, Any]],
                        requirements: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    from jsbcub.montecarlo import _dist, _req_summary
    n = len(runs)
    names = [r["name"] for r in requirements]
    div = sum(1 for r in runs if r["diverged"])
    allreq = _req_summary([{"requirements": {"all": all(r["requirements"].values())}}
                           for r in runs], ["all"])["all"]
    dist = _dist(runs)
    return {"samples": n, "diverged": div, "diverged_fraction": div / n,
            "trim_failed": sum(1 for r in runs if r.get("failed")),
            "requirements": _req_summary(runs, names), "all_requirements": allreq,
            "metrics": {k: dist[k] for k in SUMMARY_METRICS if k in dist}}


def _paired(samples: Sequence[Mapping[str, Any]], a: str, b: str, better: str,
            worse: str) -> dict[str, Any]:
    from jsbcub.montecarlo import paired_comparison
    p = paired_comparison(samples, samples, "itae", a, b, n_boot=10_000, seed=0)
    p.pop("differences")
    return {"a": a, "b": b} | p | {"verdict": verdict(p["ci95"], better, worse)}


def tuned_vs_classic(samples: Sequence[Mapping[str, Any]], labels: Sequence[str]
                     ) -> dict[str, Any]:
    """The four-way comparison of one loop (module docstring): each of TUNED's labels among
    `labels` minus our classic PID, paired on the samples' step ITAE."""
    out: dict[str, Any] = {}
    missing = [t for t in TUNED if t not in labels or CLASSIC not in labels]
    for t, (kind, objective, better) in TUNED.items():
        if t in missing:
            continue
        p = _paired(samples, t, CLASSIC, better, VERDICTS[2])
        out[t] = {"kind": kind, "objective": objective} | p | {
            "beats_classic_pid": p["ci95"] is not None and p["ci95"][1] < 0.0}
    if missing:
        out["not_flown"] = missing
    return out


def _calm_air(loop: str, aircraft: str, requirements: Sequence[Mapping[str, Any]],
              extra: Sequence[Any]) -> dict[str, dict[str, Any]]:
    """Today's single-sample numbers: jsbcub.compare.compare_loop in calm air."""
    from jsbcub.compare import ROW_KEYS, compare_loop
    from jsbcub.montecarlo import evaluate_requirements
    res = compare_loop(loop, None, [(s.label, s) for s in extra], aircraft=aircraft)
    out = {}
    for row in res["rows"]:
        m = {k: row.get(k) for k in ROW_KEYS[1:]}
        out[row["controller"]] = m | {"requirements": evaluate_requirements(m, requirements)}
    return out


def _evaluator(runner: Any, workers: int) -> Any:
    from jsbcub.ga.evaluators import ProcessPoolEvaluator, SerialEvaluator
    return SerialEvaluator(runner) if workers == 1 else ProcessPoolEvaluator(runner, workers)


def load_extra(text: str) -> tuple[str, Any]:
    """``LOOP=[LABEL:]FILE`` -> (loop, ControllerSpec) of a tuned-controller record."""
    from jsbcub.axes import ControllerSpec
    from jsbcub.schema import TunedFile, read_json, validate
    loop, sep, rest = text.partition("=")
    if not sep or loop not in LOOPS or not rest:
        raise InputError(f"--extra {text!r}: valid: LOOP=[LABEL:]FILE with LOOP one of "
                         f"{', '.join(LOOPS)}")
    label, sep, file = rest.partition(":")
    if not sep:
        label, file = "", rest
    path = Path(file)
    m = validate(TunedFile, read_json(path, "tuned controller file"), path)
    label = label or m.controller.label
    if m.loop != loop:
        raise InputError(f"{path}: loop: the file holds a {m.loop} controller; valid: a "
                         f"{loop} controller for --extra {loop}=...")
    c = m.controller
    if label in ROBUST_LABELS.values() and (c.kind, c.label) != (TUNED[label][0], label):
        raise InputError(f"{path}: controller.label: {c.label!r} ({c.kind}); valid for "
                         f"--extra {loop}={label}:FILE: a {TUNED[label][0]} record tuned on "
                         f"the robust objective (label {label!r})")
    return loop, ControllerSpec(label, c.kind, c.kp, c.ki, c.kd, c.b, c.k1, c.k2, str(path))


def robustness_stats(samples: int = 200, seed: int = 1, workers: int = 2,
                     aircraft: Sequence[str] = AIRCRAFT, loops: Sequence[str] = LOOPS,
                     extra: Mapping[str, Sequence[Any]] | None = None,
                     progress: Callable[[str], None] | None = None,
                     command: str | None = None, controllers: Sequence[str] = ()
                     ) -> dict[str, Any]:
    """The robustness record (module docstring) of `loops` on `aircraft`; `extra`: {loop:
    [ControllerSpec]} flown too; `controllers`: the comparison's controllers flown (default
    all). workers 1: this process; more: a local process pool."""
    from jsbcub.montecarlo import (
        SampleRunner,
        _check_run_args,
        _resolve_target,
        run_montecarlo,
    )
    from jsbcub.provenance import provenance
    from jsbcub.resources import check_aircraft
    _check_run_args(samples, seed, "all", workers)
    for ac in aircraft:
        check_aircraft(ac)
    for lp in loops:
        if lp not in LOOPS:
            raise InputError(f"loop {lp!r}; valid: {', '.join(LOOPS)}")
    extra = {k: tuple(v) for k, v in (extra or {}).items()}
    say = progress or (lambda line: None)
    out: dict[str, Any] = {"samples": samples, "seed": seed,
                           "uncertainty": {ac: UNCERTAINTY.get(ac, "all") for ac in aircraft},
                           "interval": "Wilson score, 95 %",
                           "paired_metric": "itae (step, 0.087 rad, 4 s)",
                           "objectives": OBJECTIVES,
                           "requirements": {}, "aircraft": {}, "verdicts": {}}
    timing: dict[str, Any] = {"cells": []}
    t_all, c_all, flights_all = time.perf_counter(), _cpu_s(), 0
    for ac in aircraft:
        acd: dict[str, Any] = {"uncertainty": UNCERTAINTY.get(ac, "all"), "loops": {}}
        out["aircraft"][ac] = acd
        for lp in loops:
            t0, c0 = time.perf_counter(), _cpu_s()
            mc = run_montecarlo(f"compare:{lp}", samples, seed,
                                uncertainty=UNCERTAINTY.get(ac, "all"),
                                aircraft=ac, backend="serial" if workers == 1 else "process",
                                workers=None if workers == 1 else workers, worst=0,
                                controllers=tuple(controllers))
            reqs = mc.requirements
            out["requirements"][lp] = [dict(r) for r in reqs]
            labels = list(mc.samples[0]["controllers"])
            ctrl = {c: _controller_summary([s["controllers"][c] for s in mc.samples], reqs)
                    for c in labels}
            n_ctrl = len(labels)
            paired_extra = []
            if extra.get(lp):
                base, _ = _resolve_target(f"compare:{lp}", ())
                tgt = dataclasses.replace(base, specs=tuple(extra[lp]))
                with _evaluator(SampleRunner(tgt, seed, UNCERTAINTY.get(ac, "all"), ac),
                                workers) as ev:
                    more = ev.map(list(range(samples)))
                for s, m in zip(mc.samples, more, strict=True):
                    s["controllers"].update(m["controllers"])
                for spec in extra[lp]:
                    ctrl[spec.label] = _controller_summary(
                        [s["controllers"][spec.label] for s in mc.samples], reqs)
                    if CLASSIC in labels:
                        paired_extra.append(_paired(mc.samples, spec.label, CLASSIC,
                                                    f"{spec.label} better",
                                                    "classic PID better"))
                n_ctrl += len(extra[lp])
            calm = _calm_air(lp, ac, reqs, extra.get(lp, ()))
            for c, v in ctrl.items():
                v["calm_air"] = calm.get(c)
            cell: dict[str, Any] = {"controllers": ctrl}
            if FUZZY_GA in labels and CLASSIC in labels:
                cell["paired"] = _paired(mc.samples, FUZZY_GA, CLASSIC, VERDICTS[0],
                                         VERDICTS[2])
            else:
                cell["paired"] = None
                cell["not_paired"] = f"needs {FUZZY_GA} and {CLASSIC}; have {labels}"
            if paired_extra:
                cell["paired_extra"] = paired_extra
            cell["tuned_vs_classic"] = tuned_vs_classic(mc.samples, list(ctrl))
            out["verdicts"].setdefault(ac, {})[lp] = {
                t: v["verdict"] for t, v in cell["tuned_vs_classic"].items()
                if t != "not_flown"}
            acd["loops"][lp] = cell
            wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
            flights = samples * n_ctrl * 2
            flights_all += flights
            timing["cells"].append({"aircraft": ac, "loop": lp, "wall_s": wall, "cpu_s": cpu,
                                    "flights": flights,
                                    "flights_per_s_per_core": flights / wall / workers,
                                    "flights_per_cpu_s": flights / cpu if cpu > 0 else None})
            say(f"robustness: {ac} {lp}: {samples} samples x {n_ctrl} controllers in "
                f"{wall:.0f} s ({flights / wall / workers:.2f} flights/s/core); "
                + ("; ".join(f"{t} - classic_pid itae {p['mean_diff']:.3e} "
                             f"[{p['ci95'][0]:.3e}, {p['ci95'][1]:.3e}]: {p['verdict']}"
                             for t, p in cell["tuned_vs_classic"].items()
                             if t != "not_flown" and p["ci95"])
                   or "no paired comparison"))
    wall, cpu = time.perf_counter() - t_all, _cpu_s() - c_all
    timing |= {"total_s": wall, "cpu_s": cpu, "flights": flights_all, "workers": workers,
               "flights_per_s_per_core": flights_all / wall / workers,
               "flights_per_cpu_s": flights_all / cpu if cpu > 0 else None,
               "note": "a flight: one controller's step (4 s) or doublet (6 s) test of one "
                       "sample; per sample also one trim. Wall and CPU include the "
                       "calm-air single flights and process-pool start-up."}
    out["provenance"] = provenance(command=command, seeds={"montecarlo": seed}, extra={
        "made_by": "scripts/robustness_stats.py", "wall_s": timing, "workers": workers,
        "aircraft": list(aircraft), "loops": list(loops), "controllers": list(controllers),
        "extra": {k: [s.to_dict() for s in v] for k, v in extra.items()}})
    return out


def write_robustness(out_dir: Path | str, data: Mapping[str, Any]) -> Path:
    """``out_dir/robustness.json``, atomically (jsbcub.io.output_set)."""
    from jsbcub.io import output_set, write_json
    with output_set(out_dir) as stage:
        write_json(stage / "robustness.json", dict(data))
    return Path(out_dir) / "robustness.json"


def _int(text: str, name: str, lo: int, hi: int) -> int:
    try:
        v = int(text)
    except ValueError:
        v = lo - 1
    if not lo <= v <= hi:
        raise InputError(f"--{name} {text!r}; valid: an integer in {lo}..{hi}")
    return v


def main(argv: Sequence[str] | None = None) -> int:
    from jsbcub.io import check_out_dir
    from jsbcub.scriptargs import script_parser
    ap = script_parser(__doc__, default_out="runs/robustness")
    ap.add_argument("--samples", default="200", help="samples per loop and aircraft (200)")
    ap.add_argument("--seed", default="1", help="Monte Carlo seed (1)")
    ap.add_argument("--workers", default="2", help="processes (2; 1: this process)")
    ap.add_argument("--aircraft", default=",".join(AIRCRAFT), help="comma-separated")
    ap.add_argument("--loops", default=",".join(LOOPS), help="comma-separated")
    ap.add_argument("--controllers", default="",
                    help="comma-separated comparison controllers (default all)")
    ap.add_argument("--extra", action="append", default=[], metavar="LOOP=[LABEL:]FILE",
                    help="a tuned-controller record flown as one more controller")
    a = ap.parse_args(argv)
    try:
        samples = _int(a.samples, "samples", 1, 1_000_000)
        seed = _int(a.seed, "seed", 0, 2**32 - 1)
        workers = _int(a.workers, "workers", 1, 256)
        extra: dict[str, list[Any]] = {}
        for e in a.extra:
            lp, spec = load_extra(e)
            extra.setdefault(lp, []).append(spec)
        out = check_out_dir(a.out)
        data = robustness_stats(samples, seed, workers,
                                tuple(x for x in a.aircraft.split(",") if x),
                                tuple(x for x in a.loops.split(",") if x), extra,
                                progress=lambda line: print(line, file=sys.stderr,
                                                            flush=True),
                                controllers=tuple(x for x in a.controllers.split(",") if x))
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    path = write_robustness(out, data)
    t = data["provenance"]["wall_s"]
    print(f"{path}: {t['flights']} flights in {t['total_s']:.0f} s, "
          f"{t['flights_per_s_per_core']:.2f} flights/s/core "
          f"({t['flights_per_cpu_s']:.2f} per CPU s)")
    for ac, acd in data["aircraft"].items():
        for lp, cell in acd["loops"].items():
            for c, v in cell["controllers"].items():
                req = ", ".join(f"{k} {r['p_meet']:.3f} [{r['ci95'][0]:.3f}, "
                                f"{r['ci95'][1]:.3f}]" for k, r in v["requirements"].items())
                print(f"{ac:<15}{lp:<6}{c:<22}diverged {v['diverged_fraction']:.3f}  {req}")
            for t, p in cell["tuned_vs_classic"].items():
                if t != "not_flown" and p["ci95"]:
                    print(f"{ac:<15}{lp:<6}paired itae {p['a']} - {p['b']}: "
                          f"{p['mean_diff']:.4e} [{p['ci95'][0]:.4e}, {p['ci95'][1]:.4e}] "
                          f"n={p['n']}: {p['verdict']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
