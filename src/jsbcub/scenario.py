"""Scenarios as TOML files: trim point, environment, controller set, commands, duration,
seed, outputs; validated strictly (an unknown key or value names itself and what is
allowed), never evaluated as code.

    name = "pitch_step"
    duration_s = 6.0
    seed = 1
    [trim]        airspeed_mps = 15.0, altitude_m = 150.0
    [initial]     offsets from the trim state: altitude_m, airspeed_mps, theta_rad, phi_rad,
                  psi_rad, beta_rad, or "eigenvector" = "dutch_roll" (real part, scaled)
    [controller]  gains = "classical" (controllers/classical.json) | "thesis" |
                  "classical_j3cub_geometry" (the same design on the geometry twin)
                  loops = ["pitch_attitude_pid", "airspeed_hold", ...]
    [environment] passed to jsbcub.environment.Environment.from_dict
    [[command]]   signal = "theta" | "altitude" | "airspeed" | "heading" | "phi" | "beta" |
                  "gamma"; type = "constant" | "step" | "ramp" | "doublet" | "waypoints"
    [outputs]     track = ["theta"], decay = ["r"] (oscillation decay metric)

References are absolute: the trim value of the signal (0 for heading, phi, beta, gamma)
plus the sum of the commands on it. All SI units and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError, ScenarioError
from .kernel import MODERATE_W20_MPS  # noqa: F401 (re-exported for earlier importers)
from .loops import (  # the loop registry; re-exported for earlier importers
    CONTROLLERS_DIR,
    LOOP_BUILDERS,  # noqa: F401
    build_autopilot,
    check_loop_files,
    check_loop_names,
    load_gains,
)

__all__ = ["Scenario", "ScenarioError", "load_scenario", "Command", "build_autopilot",
           "load_gains", "CONTROLLERS_DIR", "SIGNALS", "run_scenario", "step_requirements",
           "figure_title", "REQUIREMENT_LOOPS"]

AIRSPEED_STEP_WINDOW_S = 30.0
SIGNALS = ("theta", "altitude", "airspeed", "heading", "phi", "beta", "gamma")
# smallest change between the start and the final reference that counts as a step (SI)
MIN_STEP = {"theta": 1e-3, "altitude": 0.5, "airspeed": 0.1, "heading": 1e-3, "phi": 1e-3,
            "beta": 1e-3, "gamma": 1e-3}
# the chapter-5 loops whose design requirement (controllers/classical.json) a tracked
# signal's step answers to: the first of them the scenario flies, else the first listed
REQUIREMENT_LOOPS = {"theta": ("pitch_attitude_pid", "pitch_attitude_pi"),
                     "altitude": ("altitude_hold", "altitude_hold_throttle"),
                     "airspeed": ("airspeed_hold",), "heading": ("heading_hold",),
                     "phi": ("roll_attitude",), "gamma": ("flight_path_hold",)}
COMMAND_TYPES = {"constant": {"value"}, "step": {"at_s", "value"},
                 "ramp": {"start_s", "end_s", "value"},
                 "doublet": {"start_s", "half_period_s", "value"},
                 "waypoints": {"times_s", "values"}}
"""Parameters of each command type (the schema, jsbcub.schema.ScenarioFile, checks them)."""


@dataclass
class Command:
    """One command on a reference signal (value in SI, added to the signal's baseline)."""

    signal: str
    type: str
    params: dict[str, Any]

    def __call__(self, t: float) -> float:
        p = self.params
        if self.type == "constant":
            return p["value"]
        if self.type == "step":
            return p["value"] if t >= p["at_s"] else 0.0
        if self.type == "ramp":
            a, b = p["start_s"], p["end_s"]
            return p["value"] * min(1.0, max(0.0, (t - a) / (b - a)))
        if self.type == "doublet":
            a, h = p["start_s"], p["half_period_s"]
            return p["value"] if a <= t < a + h else -p["value"] if a + h <= t < a + 2 * h \
                else 0.0
        return float(np.interp(t, p["times_s"], p["values"]))


@dataclass
class Scenario:
    name: str
    duration_s: float
    seed: int
    airspeed_mps: float
    altitude_m: float
    loops: list[str]
    gains: str
    commands: list[Command]
    initial: dict[str, Any] = field(default_factory=dict)
    environment: dict[str, Any] = field(default_factory=dict)
    track: list[str] = field(default_factory=list)
    decay: list[str] = field(default_factory=list)
    model_following: bool = False
    airspeed_step_cost: bool = False
    description: str = ""
    source: str = ""
    aircraft: str = "j3cub"       # the aircraft flown (aircraft/<name>/, resources.check_aircraft)
    parameters: dict[str, Any] = field(default_factory=dict)   # [parameters], pinned
    requirements: list[dict[str, Any]] = field(default_factory=list)   # [[requirement]]


def load_scenario(path: Path | str) -> Scenario:
    """Read and validate a scenario TOML file (ScenarioError naming the file and key)."""
    from .schema import read_toml
    try:
        d = read_toml(path, "scenario TOML file")
    except InputError as e:
        raise ScenarioError(str(e)) from None
    return parse_scenario(d, str(path))


def parse_scenario(d: dict, source: str = "<dict>") -> Scenario:
    """Validate a scenario given as a plain dict (the parsed TOML) against the declared
    schema (:class:`jsbcub.schema.ScenarioFile`: keys, types, physical ranges, finite
    numbers, a file-name-like `name`), then the environment's own cross-checks."""
    from .schema import ScenarioFile, validate
    try:
        m = validate(ScenarioFile, d, source)
        check_loop_names(m.controller.loops, source)     # the registry knows the names
    except InputError as e:
        raise ScenarioError(str(e)) from None
    env = dict(d.get("environment") or {})     # as written: the schema checked every key
    if env:
        from .environment import Environment
        try:
            Environment.from_dict(env)
        except (TypeError, ValueError) as e:
            raise ScenarioError(f"{source}: environment: {e}; valid: see "
                                f"jsbcub.environment.Environment.from_dict") from None
    cmds = [Command(c.signal, c.type, c.model_dump(exclude={"signal", "type"}))
            for c in m.command]
    return Scenario(name=m.name, duration_s=float(m.duration_s), seed=m.seed,
                    airspeed_mps=float(m.trim.airspeed_mps),
                    altitude_m=float(m.trim.altitude_m), loops=list(m.controller.loops),
                    gains=m.controller.gains, commands=cmds,
                    initial=m.initial.model_dump(exclude_unset=True),
                    environment=env, track=list(m.outputs.track),
                    decay=list(m.outputs.decay), model_following=m.outputs.model_following,
                    airspeed_step_cost=m.outputs.airspeed_step_cost,
                    description=m.description, aircraft=m.aircraft, source=source,
                    parameters=m.parameters.model_dump(exclude_none=True)
                    if m.parameters else {},
                    requirements=[r.model_dump(exclude_none=True) for r in m.requirement])


def step_requirements(sc: Scenario) -> dict[str, dict[str, Any]]:
    """The step requirement of each tracked signal, as the design of its loop states it in
    controllers/classical.json (``requirement``, e.g. "settling (2 %) <= 1.5 s, overshoot
    <= 10 %"): {signal: {"loop", "overshoot_pct", "settling_time_s", "text"}}, a limit
    None where the text gives none; signals of no chapter-5 loop are left out. A
    scenario's own ``[[requirement]]`` on ``<signal>.overshoot_pct`` or
    ``<signal>.settling_time_s`` (a ``max``) takes the place of the loop's."""
    import re

    from .resources import controllers_dir
    from .schema import read_json
    path = controllers_dir() / "classical.json"
    loops = read_json(path, "gain file").get("loops", {}) if path.is_file() else {}
    out: dict[str, dict[str, Any]] = {}
    for s in sc.track:
        cands = REQUIREMENT_LOOPS.get(s, ())
        name = next((lp for lp in cands if lp in sc.loops), cands[0] if cands else None)
        text = (loops.get(name) or {}).get("requirement") if name else None
        if not text:
            continue
        os_ = re.search(r"overshoot\s*<=\s*([0-9.]+)\s*%", text)
        ts = re.search(r"settling(?:\s*\(2\s*%\))?\s*<=\s*([0-9.]+)\s*s", text)
        out[s] = {"loop": name, "text": text,
                  "overshoot_pct": float(os_.group(1)) if os_ else None,
                  "settling_time_s": float(ts.group(1)) if ts else None}
    for r in getattr(sc, "requirements", None) or ():     # the scenario's own, if any
        sig, _, key = str(r.get("metric", "")).partition(".")
        if sig in sc.track and key in ("overshoot_pct", "settling_time_s") \
                and r.get("max") is not None:
            out.setdefault(sig, {"loop": None, "text": "", "overshoot_pct": None,
                                 "settling_time_s": None})[key] = float(r["max"])
    return out


def _environment_text(env_cfg: dict[str, Any]) -> str:
    """The air of a flight in words: calm, or its turbulence (model, seed), wind, shear
    and gust."""
    if not env_cfg:
        return "calm air"
    parts = []
    tb = env_cfg.get("turbulence")
    if tb:
        parts.append(f"{tb.get('model', 'dryden')} turbulence W20 "
                     f"{float(tb.get('w20_mps', MODERATE_W20_MPS)):.3g} m/s, seed "
                     f"{tb.get('seed', '-')}")
    if env_cfg.get("wind"):
        parts.append(f"wind {float(env_cfg['wind'].get('speed_mps', 0.0)):.3g} m/s")
    if env_cfg.get("shear"):
        parts.append(f"wind shear W20 {float(env_cfg['shear'].get('w20_mps', 0.0)):.3g} m/s")
    if env_cfg.get("gust"):
        parts.append(f"1-cosine gust {float(env_cfg['gust'].get('amplitude_mps', 0.0)):.3g}"
                     " m/s")
    return ", ".join(parts) or "calm air"


def figure_title(sc: Scenario, env_cfg: dict[str, Any], aircraft: str) -> str:
    """The title of a scenario's figure: name and description; condition (airspeed,
    altitude), aircraft, controller (gain file and loops) and the air (turbulence seed)."""
    head = sc.name + (f": {sc.description}" if sc.description else "")
    loops = ", ".join(sc.loops) if sc.loops else "open loop"
    return (f"{head}\n{aircraft}, trim {sc.airspeed_mps:g} m/s, {sc.altitude_m:g} m; "
            f"controller {sc.gains} ({loops}); {_environment_text(env_cfg)}")


def run_scenario(sc: Scenario, out_dir: Path | str | None = None,
                 turbulence: bool | int = False,
                 provenance: dict[str, Any] | None = None,
                 on_divergence: str = "raise", figure_format: str = "png",
                 overlays: dict[str, Any] | None = None, figure_label: str = "",
                 on_log: Any = None, observer: Any = None) -> dict:
    """Trim, set the initial condition, fly the scenario and return the metrics dict.

    turbulence: False, the scenario's environment as written; True, MIL-F-8785C moderate
    Dryden turbulence with the scenario's seed; an int, with that seed (a scenario that
    defines its own turbulence keeps it). out_dir: exactly this folder receives
    flight.csv, flight.png, metrics.json (the metrics with `provenance`) and
    provenance.json, all or none (:func:`jsbcub.io.output_set`); `provenance` defaults to
    :func:`jsbcub.provenance.provenance` of this scenario and its seeds.

    on_divergence: "raise" (default) -- a flight whose state goes non-finite raises
    jsbcub.errors.DivergenceError naming the scenario, the time and the states (exit code 3
    from the command line) and writes nothing; "report" -- returns the metrics dict with
    ``diverged`` true and its ``error`` (and writes metrics.json), for surveys that fly
    many cases.

    The figure (:func:`jsbcub.plots.flight_figure`) is ``flight.<figure_format>`` (png, svg,
    pdf): each tracked signal against its reference with its requirement
    (:func:`step_requirements`) and metrics, the title from :func:`figure_title`;
    `overlays` (label -> FlightLog) are other flights drawn dashed on it, this flight's
    lines then named `figure_label`. `on_log(log)` is
    called with the FlightLog of a flight that did not diverge. `observer.wrap(environment)`
    stands in for the flight's environment (None or an Environment), e.g.
    :class:`jsbcub.flightgear.LiveStream` sending every step to FlightGear; it must only
    read the simulator, so that the flight is the same."""
    from .flight import FlightRecorder
    from .io import FIGURE_FORMATS, output_set, write_json
    from .kernel import STOP, Divergence, offset_references, run_flight, start_at, turbulence_config
    from .metrics import step_metrics, tracking_metrics
    from .sim import Simulator
    from .trim import trim
    if on_divergence not in ("raise", "report"):
        raise ValueError(f"on_divergence = {on_divergence!r}; valid: 'raise', 'report'")
    if figure_format not in FIGURE_FORMATS:
        raise ValueError(f"figure_format = {figure_format!r}; valid: "
                         f"{', '.join(FIGURE_FORMATS)}")
    check_loop_files(sc.loops, sc.gains)      # every file the loops read, before any work
    from .resources import check_aircraft
    sim = Simulator(aircraft=check_aircraft(sc.aircraft))
    if sc.parameters:            # [parameters]: mass, CG, servo, coefficients pinned
        from .uncertainty import apply_parameters
        apply_parameters(sim, sc.parameters, where=sc.source or sc.name)
    tr = trim(sim, airspeed=sc.airspeed_mps, altitude=sc.altitude_m)
    x = tr.state.copy()
    ini = sc.initial
    x[2] -= ini.get("altitude_m", 0.0)
    if "airspeed_mps" in ini:
        x[3:6] *= (sc.airspeed_mps + ini["airspeed_mps"]) / sc.airspeed_mps
    x[6] += ini.get("phi_rad", 0.0)
    x[7] += ini.get("theta_rad", 0.0)
    x[8] += ini.get("psi_rad", 0.0)
    if "beta_rad" in ini:
        x[4] += sc.airspeed_mps * math.sin(ini["beta_rad"])
    if ini.get("eigenvector") == "dutch_roll":
        from .linearize import linearize
        from .modes import analyse_modes
        ma = analyse_modes(linearize(sim, tr))
        amp = ini.get("amplitude", 1.0)            # v component, m/s
        for s, (mag, deg) in ma["dutch_roll"].eigenvector.items():
            idx = {"v": 4, "p": 9, "r": 11, "phi": 6}[s]
            x[idx] += amp * mag * math.cos(math.radians(deg))
    start_at(sim, x, tr.inputs)
    ap = build_autopilot(sc.loops, sc.gains, tr) if sc.loops else None
    # every loop finds its reference, trim by default; commands add to it
    base = {"theta": tr.theta_rad, "altitude": sc.altitude_m, "airspeed": sc.airspeed_mps,
            "heading": 0.0, "phi": 0.0, "beta": 0.0, "gamma": 0.0}
    refs = offset_references(base, [(c.signal, c) for c in sc.commands])

    env = None
    env_cfg = dict(sc.environment)
    turb_seed = None
    if turbulence is not False:      # MIL-F-8785C moderate: wind at 20 ft of 30 kt
        turb_seed = sc.seed if turbulence is True else int(turbulence)
        env_cfg.setdefault("turbulence", turbulence_config(turb_seed))
    if env_cfg:
        from .environment import Environment
        env = Environment.from_dict(env_cfg)
    if observer is not None:
        env = observer.wrap(env)
    result: dict[str, Any] = {"scenario": sc.name, "diverged": False, "metrics": {},
                              "seed": sc.seed, "turbulence": turb_seed is not None,
                              "turbulence_seed": turb_seed}

    def write(log: Any = None) -> None:
        if not out_dir:
            return
        prov = provenance
        if prov is None:
            from .provenance import provenance as make_provenance
            src = Path(sc.source) if sc.source and Path(sc.source).is_file() else None
            prov = make_provenance(scenario=src, seeds={"scenario": sc.seed,
                                                        "turbulence": turb_seed})
        from .provenance import write_provenance
        with output_set(out_dir) as stage:
            if log is not None:
                log.to_csv(stage / "flight.csv")
                log.plot(stage / f"flight.{figure_format}",
                         figure_title(sc, env_cfg, sim.aircraft), track=sc.track,
                         metrics=result["metrics"], requirements=step_requirements(sc),
                         step_at_s=steps, overlays=overlays, label=figure_label,
                         wind=bool(env_cfg) or None)
            write_json(stage / "metrics.json", result | {"provenance": prov})
            write_provenance(stage, prov)
    where = sc.source if sc.source and not sc.source.startswith("<") else \
        f"scenario {sc.name}"
    flown = run_flight(sim, int(round(sc.duration_s / sim.dt)), loops=ap,
                       references=refs if ap else None, environment=env,
                       logger=FlightRecorder(2), divergence=STOP if on_divergence == "report"
                       else Divergence(where=where, hint="the scenario is valid but its "
                                       "flight is not (exit code 3)"))
    if flown.diverged:
        result.update(diverged=True, error=str(flown.error))
        write()
        return result
    log = flown.log
    if on_log is not None:
        on_log(log)
    steps: dict[str, float] = {}      # signal -> time of its step (for the figure's bands)
    sig_of = {"theta": "theta_rad", "altitude": "altitude_m", "airspeed": "airspeed_mps",
              "heading": "psi_rad", "phi": "phi_rad", "beta": "beta_rad", "gamma": None}
    t = log.time_s
    for s in sc.track:
        y = log.signal(sig_of[s]) if sig_of[s] else log.signal("theta_rad") - log.signal(
            "alpha_rad")
        ref = log.references.get(s, np.full_like(t, base[s]))
        m = tracking_metrics(t, ref, y)
        final = float(ref[-1])
        st = {}
        if abs(final - float(y[0])) > MIN_STEP[s]:      # step metrics need a step
            st = step_metrics(t, y, final, y0=float(y[0]))
            steps[s] = min((c.params["at_s"] for c in sc.commands
                            if c.signal == s and c.type == "step"), default=0.0)
        result["metrics"][s] = {k: _num(st.get(k, math.nan)) for k in (
            "rise_time_s", "settling_time_s", "overshoot_pct", "peak_time_s")} | {
            "rms_error": _num(m["rms_error"]), "itae": _num(m["itae"])}
    for s in sc.decay:
        y = log.signal(s)
        result.setdefault("decay", {})[s] = _decay(t, y)
    if sc.airspeed_step_cost:
        result["airspeed_step_cost"] = _airspeed_step_costs(sc, t, log.signal("airspeed_mps"),
                                                            base["airspeed"])
    if sc.model_following:
        from .schedule import model_following_error
        result["pitch_model_following_rms_rad"] = model_following_error(
            t, log.signal("ref_theta_rad"), log.signal("theta_rad"))
    result["max_abs_beta_deg"] = float(np.degrees(np.max(np.abs(log.signal("beta_rad")))))
    result["max_alpha_deg"] = float(np.degrees(np.max(log.signal("alpha_rad"))))
    write(log)
    return result


def _airspeed_step_costs(sc: Scenario, t: np.ndarray, v: np.ndarray, v_trim: float
                         ) -> dict[str, Any]:
    """Score of each airspeed step command over its response window (until the next step,
    at most AIRSPEED_STEP_WINDOW_S): the design requirement as one number
    (jsbcub.schedule.airspeed_cost: ITAE x overshoot/settling penalty), and their sum. The
    window keeps other manoeuvres (a level-off after a climb) out of a step's score; the
    whole flight is in the tracking metrics."""
    from .schedule import airspeed_cost
    steps = sorted((c.params["at_s"], c.params["value"]) for c in sc.commands
                   if c.signal == "airspeed" and c.type == "step")
    ref, per = v_trim, []
    for i, (at, dv) in enumerate(steps):
        end = min(steps[i + 1][0] if i + 1 < len(steps) else t[-1],
                  at + AIRSPEED_STEP_WINDOW_S)
        sel = (t >= at) & (t <= end)
        cost, m = airspeed_cost(t[sel], v[sel], ref, ref + dv, t_step=at)
        per.append({"at_s": at, "from_mps": ref, "to_mps": ref + dv, "cost": cost,
                    "overshoot_pct": _num(m["overshoot_pct"]),
                    "settling_time_s": _num(m["settling_time_s"])})
        ref += dv
    return {"total": float(sum(p["cost"] for p in per)), "steps": per}


def _num(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _decay(t: np.ndarray, y: np.ndarray) -> dict[str, float | None]:
    """Oscillation decay of y about its final value: the time after which |y - y_end| stays
    below 10 % of its largest excursion (lower = better suppressed), the RMS excursion over
    the first 3 s, the largest excursion, the half-cycle ratio (next opposite swing over the
    largest) and the damping ratio it implies."""
    d = np.abs(y - y[-1])
    peak = float(d.max())
    out = np.flatnonzero(d > 0.1 * peak) if peak > 0 else np.array([], int)
    # half-cycle decrement: the largest swing against the first opposite swing after it,
    # ratio = exp(-pi zeta / sqrt(1 - zeta^2)) for a second-order mode
    e = y - y[-1]
    k = int(np.argmax(np.abs(e)))
    opp = e[k:] * np.sign(e[k])
    ratio = float(max(0.0, -opp.min()) / abs(e[k])) if abs(e[k]) > 0 else 0.0
    zeta = None
    if ratio > 0:
        dl = math.log(1.0 / ratio)
        zeta = dl / math.sqrt(math.pi**2 + dl * dl)
    return {"decay_10pct_s": float(t[out[-1]] - t[0]) if out.size else 0.0,
            "rms_first_3s": float(np.sqrt(np.mean(d[t - t[0] <= 3.0] ** 2))),
            "peak_abs": peak, "half_cycle_ratio": ratio, "damping_estimate": zeta}
