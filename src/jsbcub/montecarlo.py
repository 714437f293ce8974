"""Monte Carlo over turbulence seeds and parameter uncertainty, on the GA's evaluation
backends (:mod:`jsbcub.ga.evaluators`: in-process, local process pool, Dask).

Targets: a scenario TOML (a file or a bundled name such as ``pitch_step``), or a chapter-6
comparison loop ``compare:pitch|roll|yaw`` whose controllers (the labels of
:func:`jsbcub.axes.comparison_specs`: ``fuzzy_pid_ga``, ``fuzzy_pid``, ``ga_pid``,
``classic_pid``, ``thesis_classic_pid``; all available by default) each fly the step and the
doublet of the bench on the *same* samples, so that they can be compared pairwise.

Sample i is a function of (seed, i) alone: ``numpy.random.SeedSequence([seed, i])`` seeds
one generator that draws, always in this order, the turbulence seed (an integer in
[1, 2^31 - 1]: MIL-F-8785C moderate Dryden, W20 = 30 kt, or the scenario's own turbulence
model re-seeded) and the parameters of :func:`jsbcub.uncertainty.draw_parameters` (mass
+/- 5 %, CG +/- 2 cm, servo bandwidth +/- 20 %, every run-time coefficient uniform in its
documented [min, max]). ``--uncertainty`` keeps what it names (none: the nominal flight,
calm air; turbulence; params; all), the draws are the same whichever it is. Each sample
flies in a fresh Simulator (nothing carried between samples), so the results do not depend
on the backend, the number of workers, or a checkpoint/resume: the JSON of the samples is
the same bytes.

Requirements (pass/fail per sample; a diverged sample or a failed trim fails all): the
scenario's ``[[requirement]]`` entries, else :data:`DEFAULT_REQUIREMENTS` for the bundled
chapter-5 scenarios named there (the requirement texts of controllers/classical.json), else
the step limits of the tracked signals' chapter-5 loops
(:func:`jsbcub.scenario.step_requirements`), else "every tracked signal settles (2 %)
within the flight"; a scenario sample's metrics add ``<signal>.max_abs_error`` (the largest
|signal - reference| of the flight) to the flight's own; for a
comparison loop the step's overshoot and settling limits of the loop's classic design
(pitch: controllers/classical.json pitch_attitude_pid, 10 %, 1.5 s; roll and yaw:
:data:`jsbcub.axes.AXIS_REQUIREMENTS`). p_meet = k/n with the Wilson score 95 % interval.

Outputs (exactly ``--out``): ``samples.json`` (per sample: index, seed pair, turbulence
seed, parameters, metrics, requirement pass/fail, diverged and when/where),
``summary.json``, ``metrics.png`` (histograms, :mod:`jsbcub.montecarlo_plots`),
``worst/*.toml`` (the worst samples of a scenario as scenario files with the turbulence
seed and parameters pinned: ``jsbcub fly worst/<file>.toml`` flies that sample again),
``provenance.json`` and ``montecarlo_checkpoint.json`` (rewritten atomically after every
batch; ``--resume`` continues it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

__all__ = ["UNCERTAINTY_MODES", "DEFAULT_REQUIREMENTS", "CHECKPOINT_NAME", "MonteCarlo",
           "sample_draws", "wilson_interval", "paired_comparison", "run_montecarlo",
           "summarise", "evaluate_requirements", "requirement_unit", "requirement_bound",
           "scenario_toml", "MonteCarloCheckpointError"]

UNCERTAINTY_MODES = ("none", "turbulence", "params", "all")
CHECKPOINT_NAME = "montecarlo_checkpoint.json"
FORMAT = "jsbcub.montecarlo.checkpoint"
VERSION = 1
MAX_SAMPLES = 1_000_000
Z95 = 1.959963984540054

def _req(name: str, metric: str, lo: float | None = None, hi: float | None = None
         ) -> dict[str, Any]:
    return {"name": name, "metric": metric} | ({"min": lo} if lo is not None else {}) | (
        {"max": hi} if hi is not None else {})


# The altitude-hold step limits (controllers/classical.json altitude_hold: "20 m altitude
# step: settling <= 15 s, overshoot <= 3 %, pitch command within +/-20 deg"). The pitch
# command is not judged per sample: jsbcub.autopilot.AltitudeHold saturates it at its
# theta_limit (0.35 rad, 20.05 deg) about trim, so every flight meets it by construction.
_ALT_OVERSHOOT = _req("altitude_overshoot", "altitude.overshoot_pct", hi=3.0)

DEFAULT_REQUIREMENTS: Mapping[str, tuple[dict[str, Any], ...]] = {
    # controllers/classical.json pitch_attitude_pid: settling (2 %) <= 1.5 s, overshoot <= 10 %
    "pitch_step": (_req("theta_settling", "theta.settling_time_s", hi=1.5),
                   _req("theta_overshoot", "theta.overshoot_pct", hi=10.0)),
    # altitude_hold's 20 m step as stated
    "altitude_error_20": (_req("altitude_settling", "altitude.settling_time_s", hi=15.0),
                          _ALT_OVERSHOOT),
    # 70 and 150 m: classical.json states its limits for the 20 m step only. The overshoot
    # limit does not depend on the step's size and applies; the 15 s settling time is
    # stated for 20 m (a 150 m climb at the pitch limit's climb rate takes longer), so these
    # steps keep the default of an unlisted scenario: the altitude settles (2 %) within the
    # flight (60 s).
    "altitude_error_70": (_req("altitude_settles", "altitude.settling_time_s", hi=60.0),
                          _ALT_OVERSHOOT),
    "altitude_error_150": (_req("altitude_settles", "altitude.settling_time_s", hi=60.0),
                           _ALT_OVERSHOOT),
    # the ramp (thesis ch. 5: command following 0 -> 150 m over 100 s, hold, back): no
    # tracking limit is stated anywhere, and its step limits do not apply (no step: the
    # final command is the start). It is judged only on completing the flight (a finite
    # tracking error; a diverged or untrimmed sample fails); its rms_error is in the
    # metrics' distribution.
    "altitude_ramp": (_req("completes", "altitude.rms_error", lo=0.0),),
    # controllers/classical.json altitude_hold_throttle: 20 m step by throttle, settling <=
    # 30 s, overshoot <= 5 %, airspeed within 1 m/s (airspeed.max_abs_error: the largest
    # |airspeed - command| of the flight, recorded by this module's sampler)
    "altitude_throttle_20": (_req("altitude_settling", "altitude.settling_time_s", hi=30.0),
                             _req("altitude_overshoot", "altitude.overshoot_pct", hi=5.0),
                             _req("airspeed_within_1", "airspeed.max_abs_error", hi=1.0)),
    # controllers/classical.json flight_path_hold: 3 deg step, settling <= 4 s, overshoot <= 5 %
    "flight_path_3deg": (_req("gamma_settling", "gamma.settling_time_s", hi=4.0),
                         _req("gamma_overshoot", "gamma.overshoot_pct", hi=5.0)),
    # heading_hold: overshoot <= 3 %, |beta| <= 1.5 deg, settling <= 12 s
    "heading_90": (_req("heading_overshoot", "heading.overshoot_pct", hi=3.0),
                   _req("heading_settling", "heading.settling_time_s", hi=12.0),
                   _req("beta_limit", "max_abs_beta_deg", hi=1.5)),
    # controllers/classical.json yaw_damper: Dutch-roll damping >= 0.5 (on the linear
    # model). Flown: the damping ratio implied by the half-cycle decrement of the Dutch-roll
    # response (jsbcub.scenario's decay output), of the yaw rate and of the sideslip; both
    # must reach 0.5. In turbulence the decrement is also the gusts' (the initial condition
    # is 1 m/s of sideslip velocity), so it is a noisy estimate there.
    "dutch_roll_damper": (_req("damping_r", "decay.r.damping_estimate", lo=0.5),
                          _req("damping_beta", "decay.beta_rad.damping_estimate", lo=0.5)),
}
"""Requirements of the bundled chapter-5 scenarios, from the requirement texts of
controllers/classical.json (one place beside the code that judges them; a scenario's own
``[[requirement]]`` entries take their place)."""


class MonteCarloCheckpointError(InputError):
    """A Monte Carlo checkpoint that is missing, corrupt or of another run (exit 2)."""


# -- the samples ------------------------------------------------------------------------------
def sample_draws(seed: int, index: int, uncertainty: str = "all",
                 aircraft: str = "j3cub") -> dict[str, Any]:
    """What sample `index` of a run seeded `seed` flies: its turbulence seed (None: calm air)
    and parameters ({}: nominal), drawn from ``SeedSequence([seed, index])``."""
    from .uncertainty import draw_parameters
    if uncertainty not in UNCERTAINTY_MODES:
        raise ValueError(f"uncertainty {uncertainty!r}; valid: {', '.join(UNCERTAINTY_MODES)}")
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(index)]))
    turb = int(rng.integers(1, 2**31 - 1))
    params = draw_parameters(rng, aircraft)
    return {"index": int(index), "seed": [int(seed), int(index)],
            "turbulence_seed": turb if uncertainty in ("turbulence", "all") else None,
            "parameters": params if uncertainty in ("params", "all") else {}}


_DIVERGED_AT = re.compile(r"at t = ([0-9.eE+-]+) s")


def _diverged_at(error: str | None) -> float | None:
    m = _DIVERGED_AT.search(error or "")
    return float(m.group(1)) if m else None


def _lookup(result: Mapping[str, Any], path: str) -> Any:
    for root in (result.get("metrics") or {}, result):
        v: Any = root
        for part in path.split("."):
            if not isinstance(v, Mapping) or part not in v:
                v = None
                break
            v = v[part]
        if v is not None:
            return v
    return None


def requirement_unit(metric: str) -> str:
    """The unit of a requirement metric, from its name (SI; max_abs_error or rms_error of
    airspeed m/s, of altitude m, of angles rad), with a leading space; "" if unitless."""
    if metric.endswith("_s"):
        return " s"
    if metric.endswith("_pct"):
        return " %"
    if metric.endswith("_deg"):
        return " deg"
    if metric.endswith("max_abs_error") or metric.endswith("rms_error"):
        return {"airspeed": " m/s", "altitude": " m"}.get(metric.split(".")[0], " rad")
    return ""


def requirement_bound(r: Mapping[str, Any]) -> str:
    """``>= min`` / ``<= max`` of one requirement, with its unit (e.g. "<= 1.5 s")."""
    u = requirement_unit(r["metric"])
    return " and ".join(f"{op} {r[k]:g}{u}" for k, op in (("min", ">="), ("max", "<="))
                        if r.get(k) is not None)


def evaluate_requirements(result: Mapping[str, Any], requirements: Sequence[Mapping[str, Any]]
                          ) -> dict[str, bool]:
    """{name: met} of each requirement on one flight's result (a diverged or failed flight,
    or a missing or non-finite metric, fails)."""
    out = {}
    bad = bool(result.get("diverged") or result.get("failed"))
    for r in requirements:
        v = None if bad else _lookup(result, r["metric"])
        ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        if ok and r.get("max") is not None:
            ok = v <= r["max"]
        if ok and r.get("min") is not None:
            ok = v >= r["min"]
        out[r["name"]] = bool(ok)
    return out


def _violation(result: Mapping[str, Any], requirements: Sequence[Mapping[str, Any]]) -> float:
    """How badly a flight misses its requirements, for ranking the worst: inf for a diverged
    or failed flight or a missing metric, else the largest relative excess over a bound."""
    if result.get("diverged") or result.get("failed"):
        return math.inf
    worst = -math.inf
    for r in requirements:
        v = _lookup(result, r["metric"])
        if not isinstance(v, int | float) or not math.isfinite(v):
            return math.inf
        for key, sign in (("max", 1.0), ("min", -1.0)):
            b = r.get(key)
            if b is not None:
                worst = max(worst, sign * (v - b) / max(abs(b), 1e-9))
    return worst


@dataclasses.dataclass(frozen=True)
class _ScenarioTarget:
    scenario: Any              # jsbcub.scenario.Scenario
    raw: dict[str, Any]        # the TOML as read
    requirements: tuple[dict[str, Any], ...]


@dataclasses.dataclass(frozen=True)
class _CompareTarget:
    axis: str
    specs: tuple[Any, ...]     # jsbcub.axes.ControllerSpec
    requirements: tuple[dict[str, Any], ...]


class SampleRunner:
    """One sample flown: a picklable callable ``runner(index) -> record`` for the
    evaluation backends (a fresh Simulator per flight; no state kept between calls)."""

    def __init__(self, target: _ScenarioTarget | _CompareTarget, seed: int, uncertainty: str,
                 aircraft: str) -> None:
        self.target, self.seed = target, int(seed)
        self.uncertainty, self.aircraft = uncertainty, aircraft

    def __call__(self, index: Any) -> dict[str, Any]:
        i = int(index)
        d = sample_draws(self.seed, i, self.uncertainty, self.aircraft)
        if isinstance(self.target, _ScenarioTarget):
            res = _fly_scenario(self.target, d["turbulence_seed"], d["parameters"],
                                self.aircraft)
            return d | _record(res, self.target.requirements)
        runs = {s.label: _record(_fly_axis(self.target.axis, s, d["turbulence_seed"],
                                           d["parameters"], self.aircraft),
                                 self.target.requirements) for s in self.target.specs}
        return d | {"controllers": runs}


def _record(res: Mapping[str, Any], requirements: Sequence[Mapping[str, Any]]
            ) -> dict[str, Any]:
    err = res.get("error")
    return {"diverged": bool(res.get("diverged")),
            "diverged_at_s": _diverged_at(err) if res.get("diverged") else None,
            "failed": res.get("failed"), "error": err,
            "metrics": dict(res.get("metrics") or {}) | {
                k: v for k, v in res.items() if k not in (
                    "metrics", "diverged", "error", "failed", "scenario", "seed",
                    "turbulence", "turbulence_seed")},
            "requirements": evaluate_requirements(res, requirements)}


def _scenario_with(target: _ScenarioTarget, turbulence_seed: int | None,
                   params: Mapping[str, Any]) -> tuple[Any, bool | int]:
    """The scenario of one sample and the run_scenario turbulence argument: a scenario with
    its own turbulence model gets it re-seeded, others fly moderate Dryden."""
    sc = target.scenario
    env = dict(sc.environment)
    turb: bool | int = False
    own = env.get("turbulence")
    if turbulence_seed is not None:
        if own and own.get("model") != "none":
            env["turbulence"] = dict(own) | {"seed": int(turbulence_seed)}
        else:
            from .kernel import turbulence_config
            env["turbulence"] = turbulence_config(int(turbulence_seed))
    merged = dict(sc.parameters) | dict(params)
    if sc.parameters.get("coefficients") or params.get("coefficients"):
        merged["coefficients"] = dict(sc.parameters.get("coefficients") or {}) | dict(
            params.get("coefficients") or {})
    return dataclasses.replace(sc, environment=env, parameters=merged), turb


def _fly_scenario(target: _ScenarioTarget, turbulence_seed: int | None,
                  params: Mapping[str, Any], aircraft: str) -> dict[str, Any]:
    from .scenario import run_scenario
    from .trim import TrimError
    sc, turb = _scenario_with(target, turbulence_seed, params)
    sc = dataclasses.replace(sc, aircraft=aircraft)
    logs: list[Any] = []
    try:
        res = run_scenario(sc, None, turbulence=turb, on_divergence="report",
                           on_log=logs.append)
    except TrimError as e:
        return {"diverged": False, "failed": "trim", "error": str(e)}
    if logs:
        _add_max_errors(res, sc, logs[0])
    return res


def _add_max_errors(res: dict[str, Any], sc: Any, log: Any) -> None:
    """``metrics.<signal>.max_abs_error``: the largest |signal - its reference| of the
    flight for each tracked signal (SI; heading wrapped to +/- pi), e.g. the airspeed held
    within 1 m/s of altitude_hold_throttle's requirement."""
    sig_of = {"theta": "theta_rad", "altitude": "altitude_m", "airspeed": "airspeed_mps",
              "heading": "psi_rad", "phi": "phi_rad", "beta": "beta_rad"}
    for s in sc.track:
        ref = log.references.get(s)
        m = res.get("metrics", {}).get(s)
        if ref is None or m is None:
            continue
        y = (log.signal("theta_rad") - log.signal("alpha_rad")) if s == "gamma" else \
            log.signal(sig_of[s])
        e = np.asarray(y, float) - np.asarray(ref, float)
        if s == "heading":
            e = (e + math.pi) % (2 * math.pi) - math.pi
        v = float(np.max(np.abs(e))) if e.size else math.nan
        m["max_abs_error"] = v if math.isfinite(v) else None


def _fly_axis(axis_name: str, spec: Any, turbulence_seed: int | None,
              params: Mapping[str, Any], aircraft: str) -> dict[str, Any]:
    """The chapter-6 bench (jsbcub.axes: step and doublet from the trim at 15 m/s, 150 m)
    for one controller on this sample's aircraft: trimmed with its parameters, each test in
    a fresh Simulator with them applied (the trim's instance, reset: the same bits), its
    loops inside JSBSim where jsbcub.native has them (a diverged flight is flown again in
    Python, so that its record is the kernel's). Metrics as
    jsbcub.axes.evaluate_controller."""
    from .axes import PROFILES, STEP_RAD, AxisLoop, axis_autopilot, get_axis
    from .kernel import (
        STOP,
        SignalLog,
        offset_references,
        run_flight,
        start_at,
        turbulence_environment,
    )
    from .loops import load_gains
    from .metrics import step_metrics, tracking_metrics
    from .native import available, fly_native, supports
    from .sim import Simulator
    from .trim import TrimError, trim
    from .uncertainty import apply_parameters
    ax = get_axis(axis_name)

    s = Simulator(aircraft=aircraft)

    def sim() -> Any:
        s.reset()                   # exactly a new instance (tests/test_sim.py)
        if params:
            apply_parameters(s, params)
        return s
    try:
        tr = trim(sim(), airspeed=15.0, altitude=150.0)
    except TrimError as e:
        return {"diverged": False, "failed": "trim", "error": str(e)}
    gains = load_gains("classical")
    base = {"theta": tr.theta_rad, "phi": tr.phi_rad, "psi": float(tr.state[8]),
            "airspeed": tr.airspeed_mps, "altitude": tr.altitude_m,
            "heading": float(tr.state[8]), "beta": 0.0}
    sig = ax.signal
    out: dict[str, Any] = {"diverged": False}
    for profile in ("step", "doublet"):
        ref_fn, dur = PROFILES[profile]
        steps = int(round(dur / s.dt))
        log = None
        sim()
        ap = axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr, gains)
        start_at(s, tr.state, tr.inputs)
        if available(s) and supports(ap):
            log, diverged = fly_native(s, ap, base, sig, ref_fn, steps,
                                       None if turbulence_seed is None else
                                       turbulence_environment(turbulence_seed))
            if diverged:            # flown again in Python from the same start
                log = None
                sim()
                ap = axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr, gains)
                start_at(s, tr.state, tr.inputs)
        if log is None:
            res = run_flight(s, steps, loops=ap,
                             references=offset_references(base, ((sig, ref_fn),)),
                             environment=None if turbulence_seed is None else
                             turbulence_environment(turbulence_seed),
                             logger=SignalLog(ax.index, sig, base[sig]), divergence=STOP)
            log = res.log
            if res.diverged or len(log["t"]) < 3:
                return {"diverged": True, "error": f"{profile}: {res.error}"}
        t, r, y = log["t"], log["reference"], log["signal"]
        if ax.name == "yaw":
            y = base[sig] + np.unwrap(y - base[sig])
        tm = tracking_metrics(t, r, y)
        if profile == "step":
            sm = step_metrics(t, y, base[sig] + STEP_RAD, base[sig])
            out.update({k: (float(v) if math.isfinite(v) else None) for k, v in sm.items()
                        if k in ("rise_time_s", "settling_time_s", "overshoot_pct",
                                 "peak_time_s")})
            out["itae"] = float(tm["itae"])
        else:
            out["doublet_rms"] = float(tm["rms_error"])
            out["doublet_itae"] = float(tm["itae"])
    return out


# -- statistics -------------------------------------------------------------------------------
def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (95 % for the default z)."""
    if n <= 0 or not 0 <= k <= n:
        raise ValueError(f"wilson_interval(k={k}, n={n}): valid: 0 <= k <= n, n >= 1")
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    # exact at the ends (the formula gives 0 and 1 there up to rounding)
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def _metric_of(sample: Mapping[str, Any], metric: str, controller: str | None) -> float | None:
    run = sample if controller is None else sample.get("controllers", {}).get(controller, {})
    if run.get("diverged") or run.get("failed"):
        return None
    v = _lookup(run.get("metrics") or {}, metric)
    return float(v) if isinstance(v, int | float) and math.isfinite(v) else None


def paired_comparison(samples_a: Sequence[Mapping[str, Any]],
                      samples_b: Sequence[Mapping[str, Any]], metric: str,
                      controller_a: str | None = None, controller_b: str | None = None,
                      n_boot: int = 10_000, seed: int = 0) -> dict[str, Any]:
    """Per-sample differences a - b of `metric` (a dotted path in each sample's metrics) on
    the samples both flew (same index; pairs where either is missing, diverged or failed are
    dropped and counted), their mean and a seeded percentile-bootstrap 95 % interval of the
    mean (`n_boot` resamples). `controller_a`/`_b`: the controller of a comparison-loop
    sample. Negative differences mean a is lower (better, for an error metric)."""
    by_b = {s["index"]: s for s in samples_b}
    pairs, dropped = [], 0
    for s in samples_a:
        o = by_b.get(s["index"])
        a = _metric_of(s, metric, controller_a)
        b = None if o is None else _metric_of(o, metric, controller_b)
        if a is None or b is None:
            dropped += 1
        else:
            pairs.append((s["index"], a - b))
    out: dict[str, Any] = {"metric": metric, "n": len(pairs), "dropped": dropped,
                           "differences": [{"index": i, "diff": d} for i, d in pairs],
                           "mean_diff": None, "ci95": None, "bootstrap": {
                               "method": "percentile", "resamples": n_boot, "seed": seed}}
    if not pairs:
        return out
    d = np.array([p[1] for p in pairs])
    rng = np.random.default_rng(seed)
    means = np.empty(n_boot)
    for j in range(0, n_boot, 1000):        # bounded memory for large n
        m = min(1000, n_boot - j)
        means[j:j + m] = d[rng.integers(0, len(d), (m, len(d)))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    out.update(mean_diff=float(d.mean()), ci95=[float(lo), float(hi)],
               a_lower_fraction=float(np.mean(d < 0)))
    return out


def _numeric_metrics(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, float]:
    out: dict[str, float] = {}
    for k, v in metrics.items():
        if isinstance(v, Mapping):
            out |= _numeric_metrics(v, f"{prefix}{k}.")
        elif isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            out[f"{prefix}{k}"] = float(v)
    return out


def _req_summary(runs: Sequence[Mapping[str, Any]], names: Sequence[str]) -> dict[str, Any]:
    n = len(runs)
    out = {}
    for name in names:
        k = sum(1 for r in runs if r["requirements"].get(name))
        lo, hi = wilson_interval(k, n)
        out[name] = {"met": k, "p_meet": k / n, "ci95": [lo, hi]}
    return out


def _dist(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    vals: dict[str, list[float]] = {}
    for r in runs:
        for k, v in _numeric_metrics(r["metrics"]).items():
            vals.setdefault(k, []).append(v)
    return {k: {"n": len(v), "mean": float(np.mean(v)), "std": float(np.std(v)),
                "p05": float(np.percentile(v, 5)), "median": float(np.median(v)),
                "p95": float(np.percentile(v, 95)), "min": float(min(v)),
                "max": float(max(v))} for k, v in sorted(vals.items())}


def summarise(samples: Sequence[Mapping[str, Any]], requirements: Sequence[Mapping[str, Any]],
              worst: int = 3) -> dict[str, Any]:
    """The summary of a run's samples: counts, per requirement p_meet and its Wilson 95 %
    interval, metric distributions, the worst samples; for a comparison loop per
    controller, with ``<controller>:<requirement>`` keys in ``requirements`` and paired
    comparisons of the first controller against each other one."""
    names = [r["name"] for r in requirements]
    n = len(samples)
    out: dict[str, Any] = {"samples": n, "interval": "Wilson score, 95 %"}
    if n == 0:
        return out | {"diverged": 0, "requirements": {}}
    if "controllers" not in samples[0]:
        out["diverged"] = sum(1 for s in samples if s["diverged"])
        out["trim_failed"] = sum(1 for s in samples if s.get("failed"))
        out["requirements"] = _req_summary(samples, names)
        out["all_requirements"] = _req_summary(
            [{"requirements": {"all": all(s["requirements"].values())}} for s in samples],
            ["all"])["all"]
        out["metrics"] = _dist(samples)
        # worst first: diverged or untrimmable, then the most requirements missed, then
        # the largest relative excess over a bound (inf: a metric missing, e.g. no settling)
        def badness(s: Mapping[str, Any]) -> tuple[bool, int, float]:
            return (bool(s["diverged"] or s.get("failed")),
                    sum(1 for v in s["requirements"].values() if not v),
                    _violation(s, requirements))
        ranked = sorted(samples, key=lambda s: (tuple(-x for x in badness(s)), s["index"]))
        out["worst"] = [{"index": s["index"], "violation": _enc(_violation(s, requirements)),
                         "missed": badness(s)[1], "diverged": s["diverged"],
                         "failed": s.get("failed")} for s in ranked[:worst]]
        return out
    labels = list(samples[0]["controllers"])
    out["diverged"] = sum(1 for s in samples if any(r["diverged"] for r in
                                                    s["controllers"].values()))
    out["requirements"] = {}
    out["controllers"] = {}
    for c in labels:
        runs = [s["controllers"][c] for s in samples]
        req = _req_summary(runs, names)
        out["requirements"] |= {f"{c}:{k}": v for k, v in req.items()}
        out["controllers"][c] = {"diverged": sum(1 for r in runs if r["diverged"]),
                                 "trim_failed": sum(1 for r in runs if r.get("failed")),
                                 "requirements": req, "metrics": _dist(runs)}
    out["paired"] = []
    for c in labels[1:]:
        for metric in ("itae", "doublet_rms"):
            p = paired_comparison(samples, samples, metric, labels[0], c)
            p.pop("differences")
            out["paired"].append({"a": labels[0], "b": c} | p)
    return out


def _enc(v: float) -> float | str:
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf" if v < 0 else "nan")


# -- the run -----------------------------------------------------------------------------------
def _resolve_target(target: str, controllers: Sequence[str], gains: str | None = None
                    ) -> tuple[Any, dict[str, Any]]:
    """The target object and its identity (for the checkpoint and provenance); `gains`
    replaces a scenario's gain set (its identity then names it)."""
    if gains is not None:
        from .schema import GAIN_SETS
        if target.startswith("compare:"):
            raise InputError(f"--gains applies to scenarios, not to comparison loop {target!r}"
                             f" (its controllers are --controllers)")
        if gains not in GAIN_SETS:
            raise InputError(f"--gains {gains!r}: unknown gain set; valid: "
                             f"{', '.join(GAIN_SETS)}")
    if target.startswith("compare:"):
        from .axes import AXES, AXIS_REQUIREMENTS, comparison_specs, get_axis
        name = target.split(":", 1)[1]
        if name not in AXES:
            raise InputError(f"target {target!r}: unknown comparison loop; valid: "
                             f"{', '.join('compare:' + a for a in AXES)}")
        ax = get_axis(name)
        specs = [s for s, _ in comparison_specs(ax)]
        have = [s.label for s in specs]
        if controllers:
            bad = [c for c in controllers if c not in have]
            if bad or len(set(controllers)) != len(controllers):
                raise InputError(f"--controllers {','.join(controllers)}: unknown or repeated "
                                 f"{', '.join(bad) or 'names'}; valid on loop {name}: "
                                 f"{', '.join(have)}")
            specs = [next(s for s in specs if s.label == c) for c in controllers]
        os_max, ts_max = (10.0, 1.5) if name == "pitch" else AXIS_REQUIREMENTS[name]
        reqs = ({"name": "settling", "metric": "settling_time_s", "max": ts_max},
                {"name": "overshoot", "metric": "overshoot_pct", "max": os_max})
        ident = {"target": target, "controllers": [s.to_dict() for s in specs]}
        return _CompareTarget(name, tuple(specs), reqs), ident
    if controllers:
        raise InputError(f"--controllers applies to comparison loops (compare:LOOP), not to "
                         f"scenario {target!r}")
    from .resources import resolve_scenario
    from .scenario import load_scenario
    from .schema import read_toml
    path = resolve_scenario(target)
    sc = load_scenario(path)
    raw = read_toml(path, "scenario TOML file")
    if gains is not None:         # the worst samples' scenario files fly it too
        sc = dataclasses.replace(sc, gains=gains)
        raw = dict(raw) | {"controller": dict(raw.get("controller") or {}) | {"gains": gains}}
    derived = _step_requirements(sc)
    if sc.requirements:
        reqs = tuple(sc.requirements)
    elif sc.name in DEFAULT_REQUIREMENTS:
        reqs = tuple(dict(r) for r in DEFAULT_REQUIREMENTS[sc.name])
    elif derived:
        reqs = derived
    else:
        reqs = tuple({"name": f"{s}_settles", "metric": f"{s}.settling_time_s",
                      "max": sc.duration_s} for s in sc.track)
    names = [r["name"] for r in reqs]
    if len(set(names)) != len(names):
        raise InputError(f"{path}: requirement: repeated names; valid: one name each")
    ident = {"target": str(path), "scenario_sha256": hashlib.sha256(
        Path(path).read_bytes()).hexdigest()}
    if gains is not None:
        ident["gains"] = gains
    return _ScenarioTarget(sc, raw, reqs), ident


def _step_requirements(sc: Any) -> tuple[dict[str, Any], ...]:
    """The tracked signals' step requirements of their chapter-5 loops
    (jsbcub.scenario.step_requirements, where the scenario runner has it)."""
    from . import scenario
    fn = getattr(scenario, "step_requirements", None)
    if fn is None:
        return ()
    out = []
    for sig, r in fn(sc).items():
        for key, short in (("settling_time_s", "settling"), ("overshoot_pct", "overshoot")):
            if r.get(key) is not None:
                out.append({"name": f"{sig}_{short}", "metric": f"{sig}.{key}",
                            "max": float(r[key])})
    return tuple(out)


@dataclasses.dataclass
class MonteCarlo:
    """A Monte Carlo run: its samples (in index order), summary and requirements."""

    samples: list[dict[str, Any]]
    summary: dict[str, Any]
    requirements: tuple[dict[str, Any], ...]
    run: dict[str, Any]
    complete: bool
    target: Any = None

    def json_summary(self) -> dict[str, Any]:
        """What ``--json`` prints: samples, diverged, requirements (p_meet, ci95), ..."""
        s = self.summary
        out = {"samples": s["samples"], "diverged": s["diverged"],
               "requirements": {k: {"p_meet": v["p_meet"], "ci95": v["ci95"]}
                                for k, v in s["requirements"].items()},
               "interval": s["interval"]}
        for k in ("trim_failed", "all_requirements", "worst", "paired"):
            if k in s:
                out[k] = s[k]
        if "controllers" in s:
            out["controllers"] = {c: {"diverged": v["diverged"], "trim_failed":
                                      v["trim_failed"]} for c, v in s["controllers"].items()}
        return out | {"run": self.run}


def _check_run_args(samples: Any, seed: Any, uncertainty: str, workers: Any) -> None:
    for name, v, lo, hi in (("samples", samples, 1, MAX_SAMPLES), ("seed", seed, 0, 2**32 - 1)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or not lo <= v <= hi:
            raise InputError(f"{name} = {v!r}; valid: an integer in {lo}..{hi}")
    if uncertainty not in UNCERTAINTY_MODES:
        raise InputError(f"uncertainty {uncertainty!r}; valid: {', '.join(UNCERTAINTY_MODES)}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise InputError(f"workers = {workers!r}; valid: an integer >= 1")


def _load_checkpoint(out: Path, run: Mapping[str, Any]) -> list[dict[str, Any]]:
    from .schema import read_json
    path = out / CHECKPOINT_NAME
    if not path.is_file():
        raise MonteCarloCheckpointError(f"{path}: no Monte Carlo checkpoint there; valid: the "
                                        f"--out folder of an interrupted run")
    try:
        data = read_json(path, "Monte Carlo checkpoint")
    except InputError as e:
        raise MonteCarloCheckpointError(str(e)) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT \
            or data.get("version") != VERSION:
        raise MonteCarloCheckpointError(f"{path}: format: not a {FORMAT} version {VERSION} "
                                        f"file; valid: a checkpoint written by jsbcub montecarlo")
    if data.get("run") != dict(run):
        got = data.get("run") if isinstance(data.get("run"), dict) else {}
        diff = "; ".join(f"{k}: checkpoint {got.get(k)!r}, requested {run.get(k)!r}"
                         for k in sorted(set(run) | set(got)) if got.get(k) != run.get(k))
        raise MonteCarloCheckpointError(f"{path}: run: the checkpoint is of another run "
                                        f"({diff}); valid: resume with the options it was "
                                        f"started with, or a fresh --out")
    samples = data.get("samples")
    if not isinstance(samples, list) or any(
            not isinstance(s, dict) or s.get("index") != i for i, s in enumerate(samples)):
        raise MonteCarloCheckpointError(f"{path}: samples: not the samples 0..k-1 in order; "
                                        f"valid: a checkpoint written by jsbcub montecarlo")
    return samples


def _dumps(data: Any) -> str:
    return json.dumps(data, indent=1, allow_nan=False, sort_keys=False) + "\n"


def run_montecarlo(target: str, samples: int, seed: int, *, uncertainty: str = "all",
                   aircraft: str | None = None, controllers: Sequence[str] = (),
                   backend: str = "process", workers: int | None = None,
                   scheduler: str | None = None, out: Path | str | None = None,
                   resume: bool = False, stop_after: int | None = None,
                   progress: Callable[[str], None] | None = None, worst: int = 3,
                   batch: int | None = None, provenance: dict[str, Any] | None = None,
                   gains: str | None = None) -> MonteCarlo:
    """Fly `samples` samples of `target` (a scenario file or name, or ``compare:LOOP``) and
    summarise them. aircraft: the aircraft flown (default: a scenario's own ``aircraft``,
    else j3cub); its coefficient ranges are the ones drawn from. backend: "serial" (this
    process), "process" (local pool of `workers`, default the CPU count) or "dask" (a
    LocalCluster of `workers`, or the `scheduler` tcp://HOST:PORT). With `out`, the
    checkpoint is rewritten after every batch (`batch` samples, default 4 per worker) and
    the outputs are written at the end; `resume` continues the checkpoint in `out` (the
    same options required). `stop_after`: stop once that many samples are done (the
    checkpoint stays; for tests and staged runs). `progress`: a callable receiving one line
    per batch (count, divergences, elapsed, ETA). `gains`: a gain set flown instead of a
    scenario's own (jsbcub.schema.GAIN_SETS, e.g. classical_j3cub_geometry, the autopilot
    adapted to the geometry twin)."""
    from .ga.evaluators import DaskEvaluator, ProcessPoolEvaluator, SerialEvaluator
    from .io import check_out_dir, write_text
    from .resources import check_aircraft
    _check_run_args(samples, seed, uncertainty, workers)
    if aircraft is not None:
        check_aircraft(aircraft)
    if backend not in ("serial", "process", "dask"):
        raise InputError(f"backend {backend!r}; valid: serial, process, dask")
    if scheduler is not None and backend != "dask":
        raise InputError("--scheduler needs the Dask backend (--dask)")
    if resume and out is None:
        raise InputError("--resume needs --out DIR (the folder holding the checkpoint)")
    tgt, ident = _resolve_target(target, controllers, gains)
    if aircraft is None:          # a scenario's own aircraft key, else the default
        aircraft = check_aircraft(getattr(getattr(tgt, "scenario", None), "aircraft",
                                          None) or "j3cub")
    run = {"format_version": VERSION, **ident, "samples": int(samples), "seed": int(seed),
           "uncertainty": uncertainty, "aircraft": aircraft}
    outp = None if out is None else check_out_dir(out)
    done: list[dict[str, Any]] = []
    if outp is not None:
        if resume:
            done = _load_checkpoint(outp, run)
        elif (outp / CHECKPOINT_NAME).exists():
            raise InputError(f"{outp / CHECKPOINT_NAME}: a checkpoint is there already; "
                             f"valid: --resume to continue it, or another --out")
    runner = SampleRunner(tgt, seed, uncertainty, aircraft)
    todo = list(range(len(done), samples))
    if stop_after is not None:
        todo = todo[:max(0, stop_after - len(done))]

    def checkpoint() -> None:
        if outp is not None:
            write_text(outp / CHECKPOINT_NAME, _dumps({"format": FORMAT, "version": VERSION,
                                                       "run": run, "samples": done}))
    t0 = time.monotonic()
    n0 = len(done)
    if todo:
        if backend == "serial":
            ev: Any = SerialEvaluator(runner)
        elif backend == "process":
            ev = ProcessPoolEvaluator(runner, workers)
        else:
            ev = DaskEvaluator(runner, workers, scheduler=scheduler)
        nw = max(1, int(getattr(ev, "workers", 1) or 1))
        size = batch or 4 * nw
        with ev:
            for j in range(0, len(todo), size):
                chunk = todo[j:j + size]
                done.extend(ev.map(chunk))
                checkpoint()
                if progress is not None:
                    el = time.monotonic() - t0
                    k = len(done) - n0
                    eta = el / k * (samples - len(done)) if k else math.nan
                    nd = sum(1 for s in done if s.get("diverged") or any(
                        r.get("diverged") for r in s.get("controllers", {}).values()))
                    progress(f"montecarlo: {len(done)}/{samples} samples, {nd} diverged, "
                             f"{el:.1f} s elapsed, ETA {eta:.0f} s")
    elif not done or len(done) < samples:
        checkpoint()
    complete = len(done) == samples
    summary = summarise(done, tgt.requirements, worst)
    mc = MonteCarlo(done, summary, tgt.requirements, run, complete, tgt)
    if outp is not None and complete:
        _write_outputs(mc, outp, provenance)
    return mc


def _write_outputs(mc: MonteCarlo, out: Path, prov: dict[str, Any] | None) -> None:
    from .io import output_set, write_text
    from .montecarlo_plots import plot_metric_histograms
    from .provenance import provenance, write_provenance
    prov = prov or provenance(seeds={"montecarlo": mc.run["seed"]})
    with output_set(out) as stage:
        write_text(stage / "samples.json", _dumps({"run": mc.run, "samples": mc.samples}))
        write_text(stage / "summary.json", _dumps(mc.summary | {"run": mc.run,
                                                                 "provenance": prov}))
        plot_metric_histograms(mc, stage / "metrics.png")
        if isinstance(mc.target, _ScenarioTarget):
            for w in mc.summary.get("worst", []):
                s = mc.samples[w["index"]]
                name = f"{mc.target.scenario.name}_mc{mc.run['seed']}_{s['index']}"
                write_text(stage / "worst" / f"{name}.toml",
                           scenario_toml(mc.target, s, name, mc.run["aircraft"]))
        write_provenance(stage, prov)


# -- replayable scenario files ---------------------------------------------------------------
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"non-finite number {v!r} cannot be written to a scenario")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)             # a TOML basic string is a JSON string
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _toml(d: Mapping[str, Any], prefix: str = "") -> str:
    lines, tables = [], []
    for k, v in d.items():
        if isinstance(v, Mapping):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v):
            tables.append((k, v))
        else:
            lines.append(f"{_key(k)} = {_toml_value(v)}")
    text = "\n".join(lines) + ("\n" if lines else "")
    for k, v in tables:
        name = f"{prefix}{_key(k)}"
        if isinstance(v, Mapping):
            text += f"\n[{name}]\n" + _toml(v, name + ".")
        else:
            for x in v:
                text += f"\n[[{name}]]\n" + _toml(x, name + ".")
    return text


def scenario_toml(target: _ScenarioTarget, sample: Mapping[str, Any], name: str,
                  aircraft: str | None = None) -> str:
    """The scenario of one sample as a TOML file: the original scenario with its name,
    the sample's turbulence (as an explicit [environment.turbulence] table) and
    parameters pinned, and its requirements."""
    sc, _ = _scenario_with(target, sample["turbulence_seed"], sample["parameters"])
    d = dict(target.raw)
    d["name"] = name
    if aircraft is not None and (aircraft != "j3cub" or "aircraft" in d):
        d["aircraft"] = aircraft
    d["description"] = (f"Monte Carlo sample {sample['index']} (seed {sample['seed'][0]}) of "
                        f"{target.scenario.name}: {target.scenario.description}")[:2000]
    if sc.environment:
        d["environment"] = sc.environment
    if sc.parameters:
        d["parameters"] = sc.parameters
    d["requirement"] = [dict(r) for r in target.requirements]
    head = (f"# Generated by jsbcub montecarlo: sample {sample['index']} of "
            f"{target.scenario.name}, seed {sample['seed'][0]}; fly it with jsbcub fly FILE\n")
    return head + _toml(d)


def progress_to_stderr(line: str) -> None:
    """Progress line on stderr (the CLI's default progress)."""
    print(line, file=sys.stderr, flush=True)
