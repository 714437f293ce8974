"""The chapter-5 scenarios judged by statistics (issue 14 item 4): every classical-autopilot
scenario flown in Monte Carlo on both aircraft, beside today's single-sample numbers.

For each aircraft (j3cub, the calibrated model; j3cub_geometry, the geometry twin) and each
chapter-5 scenario (SCENARIOS: pitch_step, the altitude holds from 20, 70 and 150 m, the
altitude ramp, the altitude hold by throttle, the 3 deg flight-path step, the 90 deg heading
change, the Dutch-roll damper), --samples samples of ``jsbcub montecarlo SCENARIO
--aircraft A --uncertainty MODE`` (sample i: ``SeedSequence([seed, i])`` -> a moderate
Dryden seed and the parameter draw of jsbcub.uncertainty; MODE: ``all`` on j3cub,
``turbulence`` on the twin, for the reason of scripts/robustness_stats.py's UNCERTAINTY),
judged on the scenario's requirements (jsbcub.montecarlo.DEFAULT_REQUIREMENTS: the
requirement texts of controllers/classical.json), and writes
``DIR/robustness_scenarios.json`` (atomically, with its provenance):

* per aircraft and scenario: samples, diverged (count and fraction), trim failures, each
  requirement's p_meet with its Wilson 95 % interval, all requirements together, the
  distribution of each requirement's metric (over the samples that did not diverge), and
  beside them ``nominal``: the single calm-air flight with nominal parameters on that
  aircraft (the sampler's flight with ``--uncertainty none``: on j3cub the flight of
  docs/results/scenarios.json, plus the sampler's ``max_abs_error``), its requirement
  metrics and whether it meets each requirement;
* per aircraft ``fails``: the scenarios whose nominal flight misses a requirement (with the
  metric and its bound) and those meeting all requirements in fewer than half of the
  samples (with the requirement met least often and its metric's median).

The provenance's ``wall_s`` holds the measured throughput (wall time, CPU time of this process
and its workers, flights = samples + the nominal flight per cell, flights/s per core, flown
seconds per wall second); it changes from run to run and jsbcub reproduce does not compare it.

Usage: python scripts/scenario_robustness.py [--out DIR] [--samples N] [--seed S]
       [--workers W] [--aircraft A,B] [--scenarios a,b]
(default out: runs/robustness_scenarios, N = 200, S = 1, W = 2)
"""

from __future__ import annotations

import math
import resource
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from jsbcub.errors import InputError

AIRCRAFT = ("j3cub", "j3cub_geometry")
# As scripts/robustness_stats.py's UNCERTAINTY: the twin's documented coefficient ranges are
# j3cub's widened to take in the AVL values, so drawing them would mostly replace the twin's
# own derivatives by j3cub-like ones; its samples fly turbulence about its nominal model.
UNCERTAINTY = {"j3cub": "all", "j3cub_geometry": "turbulence"}
# The classical-autopilot scenarios of the thesis's chapter 5 (scripts/scenarios/; the
# anfis_* are chapter 7, the schedule_* ours, dutch_roll_open has no autopilot).
SCENARIOS = ("pitch_step", "altitude_error_20", "altitude_error_70", "altitude_error_150",
             "altitude_ramp", "altitude_throttle_20", "flight_path_3deg", "heading_90",
             "dutch_roll_damper")
# "fails in Monte Carlo": all requirements met in fewer than this fraction of the samples
MOSTLY = 0.5


def _cpu_s() -> float:
    t = 0.0
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        r = resource.getrusage(who)
        t += r.ru_utime + r.ru_stime
    return t


def metric_value(record: Mapping[str, Any], metric: str) -> float | None:
    """A requirement's metric (dotted path) in one sample record, None when missing, not
    finite, or the flight diverged or failed to trim."""
    from jsbcub.montecarlo import _lookup
    if record.get("diverged") or record.get("failed"):
        return None
    v = _lookup(record.get("metrics") or {}, metric)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) \
        and math.isfinite(v) else None


def _dist(values: Sequence[float | None]) -> dict[str, Any]:
    import numpy as np
    v = [x for x in values if x is not None]
    out: dict[str, Any] = {"n": len(v), "missing": len(values) - len(v)}
    if v:
        out |= {"p05": float(np.percentile(v, 5)), "median": float(np.median(v)),
                "p95": float(np.percentile(v, 95)), "min": float(min(v)),
                "max": float(max(v))}
    return out


def _nominal(target: Any, seed: int, aircraft: str) -> dict[str, Any]:
    """The single calm-air flight with nominal parameters (the sampler, uncertainty none)."""
    from jsbcub.montecarlo import SampleRunner
    rec = SampleRunner(target, seed, "none", aircraft)(0)
    return {"diverged": rec["diverged"], "failed": rec.get("failed"),
            "metrics": {r["metric"]: metric_value(rec, r["metric"])
                        for r in target.requirements},
            "requirements": rec["requirements"],
            "all_requirements": bool(rec["requirements"])
            and all(rec["requirements"].values())}


def _misses(cell: Mapping[str, Any], requirements: Sequence[Mapping[str, Any]]
            ) -> dict[str, Any]:
    """Why a scenario fails: the nominal flight's missed requirements (metric value and
    bound) and the requirement met least often in the samples with its metric's median."""
    from jsbcub.montecarlo import requirement_bound as bound_text
    nom = cell["nominal"]
    missed = []
    for r in requirements:
        if not nom["requirements"].get(r["name"]):
            missed.append({"requirement": r["name"], "metric": r["metric"],
                           "value": nom["metrics"].get(r["metric"]),
                           "bound": bound_text(r)})
    worst = min(requirements, key=lambda r: (cell["requirements"][r["name"]]["p_meet"],
                                             r["name"]))
    return {"nominal_missed": missed,
            "least_met": {"requirement": worst["name"], "metric": worst["metric"],
                          "p_meet": cell["requirements"][worst["name"]]["p_meet"],
                          "median": cell["metrics"][worst["metric"]].get("median"),
                          "missing": cell["metrics"][worst["metric"]]["missing"],
                          "bound": bound_text(worst)}}


def scenario_robustness(samples: int = 200, seed: int = 1, workers: int = 2,
                        aircraft: Sequence[str] = AIRCRAFT,
                        scenarios: Sequence[str] = SCENARIOS,
                        progress: Callable[[str], None] | None = None,
                        command: str | None = None) -> dict[str, Any]:
    """The record (module docstring) of `scenarios` on `aircraft`. workers 1: this process;
    more: a local process pool."""
    from jsbcub.montecarlo import _check_run_args, _resolve_target, run_montecarlo
    from jsbcub.provenance import provenance
    from jsbcub.resources import check_aircraft
    _check_run_args(samples, seed, "all", workers)
    for ac in aircraft:
        check_aircraft(ac)
    for sc in scenarios:
        if sc not in SCENARIOS:
            raise InputError(f"scenario {sc!r}; valid: {', '.join(SCENARIOS)}")
    say = progress or (lambda line: None)
    out: dict[str, Any] = {"samples": samples, "seed": seed,
                           "uncertainty": {ac: UNCERTAINTY.get(ac, "all") for ac in aircraft},
                           "interval": "Wilson score, 95 %", "fails_below": MOSTLY,
                           "requirements": {}, "aircraft": {}}
    timing: dict[str, Any] = {"cells": []}
    t_all, c_all, flights_all, flown_all = time.perf_counter(), _cpu_s(), 0, 0.0
    for ac in aircraft:
        unc = UNCERTAINTY.get(ac, "all")
        acd: dict[str, Any] = {"uncertainty": unc, "scenarios": {}}
        out["aircraft"][ac] = acd
        for name in scenarios:
            t0, c0 = time.perf_counter(), _cpu_s()
            target, _ = _resolve_target(name, ())
            reqs = target.requirements
            out["requirements"][name] = [dict(r) for r in reqs]
            mc = run_montecarlo(name, samples, seed, uncertainty=unc, aircraft=ac,
                                backend="serial" if workers == 1 else "process",
                                workers=None if workers == 1 else workers, worst=0)
            s = mc.summary
            cell: dict[str, Any] = {
                "description": target.scenario.description,
                "duration_s": target.scenario.duration_s,
                "samples": s["samples"], "diverged": s["diverged"],
                "diverged_fraction": s["diverged"] / s["samples"],
                "trim_failed": s["trim_failed"], "requirements": s["requirements"],
                "all_requirements": s["all_requirements"],
                "metrics": {r["metric"]: _dist([metric_value(x, r["metric"])
                                                for x in mc.samples]) for r in reqs}}
            cell["nominal"] = _nominal(target, seed, ac)
            cell["why"] = _misses(cell, reqs)
            acd["scenarios"][name] = cell
            wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
            flights = samples + 1
            flown = flights * target.scenario.duration_s
            flights_all += flights
            flown_all += flown
            timing["cells"].append({"aircraft": ac, "scenario": name, "wall_s": wall,
                                    "cpu_s": cpu, "flights": flights, "flown_s": flown,
                                    "flights_per_s_per_core": flights / wall / workers,
                                    "flown_s_per_cpu_s": flown / cpu if cpu > 0 else None})
            a = s["all_requirements"]
            verdict = "meets" if cell["nominal"]["all_requirements"] else "misses"
            say(f"scenario robustness: {ac} {name}: {samples} samples in {wall:.0f} s "
                f"({flights / wall / workers:.2f} flights/s/core); all requirements "
                f"{a['p_meet']:.3f} [{a['ci95'][0]:.3f}, {a['ci95'][1]:.3f}], diverged "
                f"{s['diverged']}, nominal {verdict}")
        acd["fails"] = {
            "nominal": [n for n, c in acd["scenarios"].items()
                        if not c["nominal"]["all_requirements"]],
            "montecarlo": [n for n, c in acd["scenarios"].items()
                           if c["all_requirements"]["p_meet"] < MOSTLY]}
    wall, cpu = time.perf_counter() - t_all, _cpu_s() - c_all
    timing |= {"total_s": wall, "cpu_s": cpu, "flights": flights_all, "flown_s": flown_all,
               "workers": workers, "flights_per_s_per_core": flights_all / wall / workers,
               "flights_per_cpu_s": flights_all / cpu if cpu > 0 else None,
               "flown_s_per_cpu_s": flown_all / cpu if cpu > 0 else None,
               "note": "a flight: one scenario flown once (trim, its duration); per cell "
                       "the samples and the nominal flight. Wall and CPU include "
                       "process-pool start-up."}
    out["provenance"] = provenance(command=command, seeds={"montecarlo": seed}, extra={
        "made_by": "scripts/scenario_robustness.py", "wall_s": timing, "workers": workers,
        "aircraft": list(aircraft), "scenarios": list(scenarios)})
    return out


def write_record(out_dir: Path | str, data: Mapping[str, Any]) -> Path:
    """``out_dir/robustness_scenarios.json``, atomically (jsbcub.io.output_set)."""
    from jsbcub.io import output_set, write_json
    with output_set(out_dir) as stage:
        write_json(stage / "robustness_scenarios.json", dict(data))
    return Path(out_dir) / "robustness_scenarios.json"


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
    ap = script_parser(__doc__, default_out="runs/robustness_scenarios")
    ap.add_argument("--samples", default="200", help="samples per scenario and aircraft (200)")
    ap.add_argument("--seed", default="1", help="Monte Carlo seed (1)")
    ap.add_argument("--workers", default="2", help="processes (2; 1: this process)")
    ap.add_argument("--aircraft", default=",".join(AIRCRAFT), help="comma-separated")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS), help="comma-separated")
    a = ap.parse_args(argv)
    try:
        samples = _int(a.samples, "samples", 1, 1_000_000)
        seed = _int(a.seed, "seed", 0, 2**32 - 1)
        workers = _int(a.workers, "workers", 1, 256)
        out = check_out_dir(a.out)
        data = scenario_robustness(samples, seed, workers,
                                   tuple(x for x in a.aircraft.split(",") if x),
                                   tuple(x for x in a.scenarios.split(",") if x),
                                   progress=lambda line: print(line, file=sys.stderr,
                                                               flush=True))
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    path = write_record(out, data)
    t = data["provenance"]["wall_s"]
    print(f"{path}: {t['flights']} flights in {t['total_s']:.0f} s, "
          f"{t['flights_per_s_per_core']:.3f} flights/s/core "
          f"({t['flights_per_cpu_s']:.3f} per CPU s, {t['flown_s_per_cpu_s']:.1f} flown s "
          f"per CPU s)")
    for ac, acd in data["aircraft"].items():
        for name, c in acd["scenarios"].items():
            req = ", ".join(f"{k} {r['p_meet']:.3f} [{r['ci95'][0]:.3f}, {r['ci95'][1]:.3f}]"
                            for k, r in c["requirements"].items())
            a_ = c["all_requirements"]
            print(f"{ac:<15}{name:<21}diverged {c['diverged_fraction']:.3f}  {req}  all "
                  f"{a_['p_meet']:.3f}  nominal "
                  f"{'meets' if c['nominal']['all_requirements'] else 'misses'}")
        print(f"{ac:<15}fails nominal: {', '.join(acd['fails']['nominal']) or 'none'}; "
              f"all met in < {MOSTLY:g} of the samples: "
              f"{', '.join(acd['fails']['montecarlo']) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
