"""The chapter-6 single-axis test bench: one attitude loop of the thesis's comparison,
flown on JSBSim around its support loops, and the controllers compared on it.

The thesis compares four controllers on three loops (docs/thesis.md#table-6): fuzzy PID tuned by
GA, fuzzy PID, GA-tuned PID and classic PID, each closing one loop from an attitude error
to one surface:

============  ===========  =========  ===================================================
axis          signal       surface    other loops flown alongside (classical.json)
============  ===========  =========  ===================================================
``pitch``     theta        elevator   roll attitude, yaw damper, airspeed by throttle
``roll``      phi          aileron    pitch attitude PID, yaw damper, airspeed by throttle
``yaw``       psi          rudder     pitch attitude PID, roll attitude (wings level),
                                      airspeed by throttle
============  ===========  =========  ===================================================

Sign convention: the airframe's and the autopilot's, the one every gain file uses
(``controllers/classical.json``, ``axis_classic.json``, ``tuned/``): surface delta =
+controller(reference, signal). Positive elevator pitches nose down, positive aileron rolls
left, positive rudder yaws left, so the stabilising gains of all three loops are negative.
The thesis prints its Table 6 gains in its controller's sign (surface = -PID, positive
gains); :func:`thesis_specs` negates them once, on reading. The GA's genes are those
positive magnitudes (its bounds, ours or the thesis's [0, 40] initial range, are stated in
them): :func:`gains_from_genes` turns genes into gains. The output is limited to the
surface's travel (elevator 25 deg, aileron 20 deg, rudder 30 deg) with back-calculation
anti-windup. (Negating every gain negates the PID's output exactly, saturation and
anti-windup included, so this is the same flight bit for bit as the thesis's sign.)

Test signals, from the trim at 15 m/s, 150 m (the thesis's): a 0.087 rad step of the
attitude reference held for :data:`STEP_S` seconds, and a +/-5 deg doublet (+5 deg for 2 s,
-5 deg for 2 s, then 0 for 2 s). Step metrics (:func:`jsbcub.metrics.step_metrics`) on the
step; tracking RMS and ITAE on the doublet (step metrics are meaningless on a doublet, as
the thesis's 1e9 % overshoots show). Under turbulence the same signals are flown through a
seeded MIL-F-8785C moderate Dryden field.

GA tuning on this bench is :mod:`jsbcub.tuning`; the comparison table is :mod:`jsbcub.compare`.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .autopilot import Autopilot, Loop, Measurement
from .controllers import PID
from .controllers.fuzzy_pid import FuzzyPID
from .metrics import step_metrics, tracking_metrics
from .resources import _at_import, controllers_dir

__all__ = ["AXES", "Axis", "AxisLoop", "ControllerSpec", "AxisFlight",
           "STEP_RAD", "STEP_S", "DOUBLET_RAD", "DOUBLET_S", "axis_autopilot",
           "step_reference", "doublet_reference", "evaluate_controller", "fly_profile",
           "FlightJob", "TUNED_DIR",
           "load_tuned", "classic_spec", "thesis_specs", "comparison_specs",
           "CONTROLLER_KINDS", "default_fuzzy_scaling", "design_axis_pid", "get_axis",
           "gains_from_genes", "genes_from_gains", "CONTROLLER_BUILDERS",
           "register_controller"]

STEP_RAD = 0.087
STEP_S = 4.0
DOUBLET_RAD = math.radians(5.0)
DOUBLET_S = 6.0
# Controller kinds by name: kind -> factory(spec, axis) -> an object with update(reference,
# measurement, dt) and reset(). A new kind is one function and one register_controller line.
CONTROLLER_BUILDERS: dict[str, Callable[[Any, Any], Any]] = {}
DERIVATIVE_N = 50.0        # derivative filter N (rad/s) of every PID and fuzzy PID here
TUNED_DIR = _at_import("controllers", "tuned")     # jsbcub.resources


@dataclass(frozen=True)
class Axis:
    """One loop of the comparison: `signal` (a Measurement attribute, rad) to `channel`."""

    name: str
    signal: str
    channel: str
    limit_rad: float
    support: tuple[str, ...]
    index: int                     # the signal's index in the 12-state vector
    thesis: Mapping[str, Mapping[str, float | None]] = field(default_factory=dict)


def _thesis(rows: dict[str, tuple]) -> dict[str, dict[str, float | None]]:
    keys = ("kp", "ki", "kd", "rise_time_s", "settling_time_s", "overshoot_pct")
    return {k: dict(zip(keys, v, strict=True)) for k, v in rows.items()}


AXES: Mapping[str, Axis] = {
    "pitch": Axis("pitch", "theta", "elevator", math.radians(25.0),
                  ("roll_attitude", "yaw_damper", "airspeed_hold"), 7, _thesis({
                      "fuzzy_pid_ga": (5.43403, 0.5189, 0.75810, 0.3041, 0.5992, 0.19),
                      "fuzzy_pid": (None, None, None, 0.1947, 0.6770, 0.004),
                      "ga_pid": (38.553050, 0.609689, -21.387, 0.0722, 0.8345, 13.70),
                      "thesis_classic_pid": (2.28, 7.6, 0.171, 0.1384, 1.1843, 18.03)})),
    "roll": Axis("roll", "phi", "aileron", math.radians(20.0),
                 ("pitch_attitude_pid", "yaw_damper", "airspeed_hold"), 6, _thesis({
                     "fuzzy_pid_ga": (44.795164, 99.69615, 0.696616, 0.0235, 0.0923, 2.55),
                     "fuzzy_pid": (None, None, None, 0.1161, 0.2970, 3.53),
                     "ga_pid": (73.78419, 99.7862, 1.700567, 0.0452, 0.4480, 2.86),
                     "thesis_classic_pid": (3.24, 7.44, 0.35235, 0.0429, 0.9695, 5.21)})),
    "yaw": Axis("yaw", "psi", "rudder", math.radians(30.0),
                ("pitch_attitude_pid", "roll_attitude", "airspeed_hold"), 8, _thesis({
                    "fuzzy_pid_ga": (-24.26654, -99.6419, -5.08964, 0.1555, 1.5021, 39.9),
                    "ga_pid": (-18.50308, -98.6151, -5.43244, 0.1724, 2.0592, 36.8),
                    "thesis_classic_pid": (0.506616, 1.5352, 1.5352, 0.2449, 2.1548,
                                           37.2)})),
}
"""The three loops. `thesis`: the thesis's Table 6 rows (gains in its sign, Tr Ts Mp)."""


def get_axis(name: str) -> Axis:
    try:
        return AXES[name]
    except KeyError:
        raise ValueError(f"unknown loop {name!r}; valid loops: {', '.join(AXES)}") from None


def default_fuzzy_scaling(axis: Axis) -> tuple[float, float]:
    """Hand-set K1, K2: the step error maps to the edge of the FIS universe (K1 = 1/0.087)
    and an error rate of 1 rad/s (pitch, yaw) or 2 rad/s (roll, faster) to its edge."""
    return 1.0 / STEP_RAD, (0.5 if axis.name == "roll" else 1.0)


@dataclass(frozen=True)
class ControllerSpec:
    """A controller for one axis, in the airframe's sign (stabilising gains negative, see
    the module docstring): `kind` "pid" or "fuzzy-pid", base gains, setpoint weight b
    (2-DOF PID; 1 = classic), fuzzy scaling k1/k2. Kinds: :data:`CONTROLLER_BUILDERS`."""

    label: str
    kind: str
    kp: float
    ki: float
    kd: float
    b: float = 1.0
    k1: float | None = None
    k2: float | None = None
    source: str = ""

    def __post_init__(self) -> None:
        if self.kind not in CONTROLLER_BUILDERS:
            raise ValueError(f"unknown controller {self.kind!r}; valid: "
                             f"{', '.join(CONTROLLER_BUILDERS)}")
        for k in ("kp", "ki", "kd", "b"):
            if not math.isfinite(getattr(self, k)):
                raise ValueError(f"controller {self.label!r}: {k} must be finite")

    def build(self, axis: Axis) -> Any:
        """The controller object of this spec on `axis` (its kind's registered factory)."""
        return CONTROLLER_BUILDERS[self.kind](self, axis)

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("label", "kind", "kp", "ki", "kd", "b", "k1",
                                             "k2", "source")}


def register_controller(kind: str, factory: Callable[[ControllerSpec, Axis], Any] | None = None
                        ) -> Any:
    """Register controller `kind` (also usable as a decorator): `factory(spec, axis)` builds
    it with the spec's gains, limited to the axis's surface travel."""
    def add(f: Callable[[ControllerSpec, Axis], Any]) -> Callable[[ControllerSpec, Axis], Any]:
        if kind in CONTROLLER_BUILDERS:
            raise ValueError(f"controller kind {kind!r} is registered already")
        CONTROLLER_BUILDERS[kind] = f
        return f
    return add if factory is None else add(factory)


@register_controller("pid")
def _pid(spec: ControllerSpec, axis: Axis) -> PID:
    lim = axis.limit_rad
    return PID(spec.kp, spec.ki, spec.kd, n=DERIVATIVE_N, lo=-lim, hi=lim,
               derivative_on="measurement", b=spec.b)


@register_controller("fuzzy-pid")
def _fuzzy_pid(spec: ControllerSpec, axis: Axis) -> FuzzyPID:
    lim = axis.limit_rad
    k1, k2 = default_fuzzy_scaling(axis)
    return FuzzyPID(spec.kp, spec.ki, spec.kd, spec.k1 or k1, spec.k2 or k2,
                    n=DERIVATIVE_N, lo=-lim, hi=lim, b=spec.b)


#: The kinds registered when the module loads (the command line's choices).
CONTROLLER_KINDS = tuple(CONTROLLER_BUILDERS)


class AxisLoop(Loop):
    """The controller under test on one axis: surface delta = +controller(ref, signal)."""

    name = "axis"

    def __init__(self, axis: Axis, controller: Any) -> None:
        self.axis = axis
        self.controller = controller
        self._signal = axis.signal
        self._channel = axis.channel
        self._read = operator.attrgetter(axis.signal)

    def reset(self) -> None:
        self.controller.reset()

    def step(self, m: Measurement, refs: dict[str, float], cmd: dict[str, float],
             dt: float) -> None:
        y = self._read(m)
        cmd[self._channel] += self.controller.update(refs[self._signal], y, dt)


SUPPORT_CHANNELS: Mapping[str, str] = {"roll_attitude": "aileron", "yaw_damper": "rudder",
                                       "pitch_attitude_pid": "elevator",
                                       "airspeed_hold": "throttle"}


def axis_autopilot(axis: Axis, loop: Loop, tr: Any,
                   gains: str | Mapping[str, Mapping[str, float]] = "classical") -> Autopilot:
    """The support loops of `axis` (from the `gains` set, a name or the loaded gains) around
    the loop under test. A loop under test that drives more surfaces than the axis's
    (``loop.spec.channels``, e.g. an ANFIS lateral controller on aileron and rudder)
    replaces the support loops on them."""
    from .loops import LOOP_BUILDERS, load_gains
    g = load_gains(gains) if isinstance(gains, str) else gains
    spec = getattr(loop, "spec", None)
    owned = set(getattr(spec, "channels", ()) or ()) | {axis.channel}
    keep = [n for n in axis.support if SUPPORT_CHANNELS[n] not in owned]
    return Autopilot([LOOP_BUILDERS[n](g, tr) for n in keep] + [loop])


def step_reference(t: float) -> float:
    """Deviation of the step test: 0.087 rad from t = 0."""
    return STEP_RAD


def doublet_reference(t: float) -> float:
    """Deviation of the doublet test: +5 deg for 2 s, -5 deg for 2 s, then 0."""
    return DOUBLET_RAD if t < 2.0 else (-DOUBLET_RAD if t < 4.0 else 0.0)


PROFILES: Mapping[str, tuple[Callable[[float], float], float]] = {
    "step": (step_reference, STEP_S), "doublet": (doublet_reference, DOUBLET_S)}


class AxisFlight:
    """A trim point (straight and level, solved once) from which single-axis tests fly.

    Every flight runs in this AxisFlight's one JSBSim instance, put back by
    :meth:`jsbcub.sim.Simulator.reset` where a new instance starts (0.3 ms instead of the
    3 ms of loading the aircraft) and then at the trimmed state. The reset is exact: a
    flight flies bit for bit as in a new instance (tests/test_sim.py,
    tests/test_fast_loop.py), so a flight depends only on its arguments and every
    evaluation backend gives the same GA run. ``reuse_instance=False`` flies a new
    instance instead (the reference; an instance that diverged is replaced anyway)."""

    def __init__(self, airspeed: float = 15.0, altitude: float = 150.0,
                 gains: str = "classical", aircraft: str = "j3cub") -> None:
        from .loops import load_gains
        from .sim import Simulator
        from .trim import trim
        self.aircraft = aircraft
        self.sim = Simulator(aircraft=aircraft)
        self.trim = trim(self.sim, airspeed=airspeed, altitude=altitude)
        self.gains = gains
        self._gains = load_gains(gains)     # read once: every GA evaluation builds loops
        self._reused: Any = None            # the instance every flight resets and flies
        self._reference_values: dict[tuple, list[float]] = {}   # per (profile, steps, signal)

    def fly(self, axis: Axis, spec: ControllerSpec | Loop, profile: str = "step",
            turbulence_seed: int | None = None, duration_s: float | None = None,
            reuse_instance: bool = True, native: bool = True) -> dict[str, Any]:
        """Fly `profile` ("step" or "doublet") with the controller `spec` (or a ready
        Loop) on `axis`. Returns t, reference and signal arrays (absolute, rad) and
        `diverged` (the flight stops at the first non-finite state; arrays up to there).
        reuse_instance: fly this AxisFlight's one instance, reset (class docstring);
        False: a new instance (the same numbers).
        native: fly the loops inside JSBSim where :mod:`jsbcub.native` has them (the pitch
        bench's support loops, and its controller if a PID: the same numbers as the Python
        loops; there a flight stops at the first non-finite theta); False: always the
        Python loops."""
        from .kernel import STOP, SignalLog, offset_references, run_flight, start_at
        from .kernel import turbulence_environment as turbulence
        from .native import available, fly_native, reference_values, supports
        from .sim import Simulator
        if profile not in PROFILES:
            raise ValueError(f"unknown test profile {profile!r}; valid: {', '.join(PROFILES)}")
        ref_fn, dur = PROFILES[profile]
        dur = duration_s or dur
        if not (math.isfinite(dur) and 0 < dur <= 3600.0):     # arrays allocated up front
            raise ValueError(f"duration_s = {duration_s!r}; valid: (0, 3600] s")
        tr = self.trim
        if reuse_instance:
            sim = self._reused
            if sim is None:
                sim = self._reused = Simulator(aircraft=self.aircraft)
            else:
                sim.reset()
        else:
            sim = Simulator(aircraft=self.aircraft)
        loop = AxisLoop(axis, spec.build(axis)) if isinstance(spec, ControllerSpec) else spec
        ap = axis_autopilot(axis, loop, tr, self._gains)
        start_at(sim, tr.state, tr.inputs)
        base = {"theta": tr.theta_rad, "phi": tr.phi_rad, "psi": float(tr.state[8]),
                "airspeed": tr.airspeed_mps, "altitude": tr.altitude_m, "heading":
                float(tr.state[8]), "beta": 0.0}
        sig = axis.signal
        steps = int(round(dur / sim.dt))
        env = None if turbulence_seed is None else turbulence(turbulence_seed)
        if native and available(sim) and supports(ap):
            key = (profile, steps, sig)
            values = self._reference_values.get(key)
            if values is None:              # the profiles are pure: the same every flight
                values = self._reference_values[key] = reference_values(
                    base[sig], ref_fn, steps, sim.dt)
            log, diverged = fly_native(sim, ap, base, sig, ref_fn, steps, env, values)
            if diverged and reuse_instance:
                self._reused = None
            return {**log, "diverged": diverged, "base": base[sig]}
        res = run_flight(sim, steps, loops=ap,
                         references=offset_references(base, ((sig, ref_fn),)),
                         environment=env,
                         logger=SignalLog(axis.index, sig, base[sig]), divergence=STOP)
        if res.diverged and reuse_instance:
            self._reused = None             # a non-finite instance is not flown again
        return {**res.log, "diverged": res.diverged, "base": base[sig]}


_FLIGHTS: dict[tuple, AxisFlight] = {}


def _flight(airspeed: float, altitude: float, gains: str,
            aircraft: str = "j3cub") -> AxisFlight:
    """This process's AxisFlight for the trim point (built once per process)."""
    key = (airspeed, altitude, gains, aircraft)
    if key not in _FLIGHTS:
        _FLIGHTS[key] = AxisFlight(airspeed, altitude, gains, aircraft)
    return _FLIGHTS[key]


def _metrics(axis: Axis, res: Mapping[str, Any], profile: str) -> dict[str, float | None]:
    t, r, y = res["t"], res["reference"], res["signal"]
    if res["diverged"] or len(t) < 3:
        return {"diverged": True}
    if axis.name == "yaw":
        y = res["base"] + np.unwrap(y - res["base"])
    tm = tracking_metrics(t, r, y)
    out: dict[str, float | None] = {"diverged": False, "itae": tm["itae"],
                                    "rms_error": tm["rms_error"]}
    if profile == "step":
        sm = step_metrics(t, y, res["base"] + STEP_RAD, res["base"])
        out.update({k: (float(v) if math.isfinite(v) else None) for k, v in sm.items()
                    if k in ("rise_time_s", "settling_time_s", "overshoot_pct",
                             "peak_time_s", "settling_min", "settling_max")})
    return out


FlightJob = tuple[Axis, ControllerSpec | Loop, str, int | None, float, float, str, str]
"""One flight of :func:`evaluate_controller`: (axis, controller, profile, turbulence seed,
airspeed, altitude, gains, aircraft)."""


def fly_profile(job: FlightJob) -> dict[str, Any]:
    """One flight of :func:`evaluate_controller` in this process (its AxisFlight for the
    trim point, :meth:`AxisFlight.fly`): a module-level function of picklable arguments, so
    that an evaluation backend's workers can fly it (``ev.map(jobs, fn=fly_profile)``)."""
    ax, spec, profile, seed, airspeed, altitude, gains, aircraft = job
    return _flight(airspeed, altitude, gains, aircraft).fly(ax, spec, profile, seed)


def evaluate_controller(axis: Axis | str, spec: ControllerSpec | Loop,
                        turbulence_seed: int | None = None, airspeed: float = 15.0,
                        altitude: float = 150.0, gains: str = "classical",
                        traces: dict[str, Any] | None = None,
                        aircraft: str = "j3cub",
                        run_flights: Callable[[list[FlightJob]], list[dict[str, Any]]]
                        | None = None) -> dict[str, Any]:
    """Step and doublet metrics of one controller on one axis (nonlinear JSBSim);
    `traces`, when given, receives the two flights (``"step"``, ``"doublet"``: t,
    reference, signal arrays, rad) for figures. `run_flights` flies the two jobs
    (:data:`FlightJob`), results in order (default: :func:`fly_profile` here, one after the
    other); ``lambda jobs: ev.map(jobs, fn=fly_profile)`` flies them on an evaluation
    backend's workers (the same numbers: a flight does not depend on the process)."""
    ax = get_axis(axis) if isinstance(axis, str) else axis
    profiles = ("step", "doublet")
    jobs: list[FlightJob] = [(ax, spec, p, turbulence_seed, airspeed, altitude, gains,
                              aircraft) for p in profiles]
    results = [fly_profile(j) for j in jobs] if run_flights is None else run_flights(jobs)
    flown = dict(zip(profiles, results, strict=True))
    if traces is not None:
        traces.update(flown)
    step = _metrics(ax, flown["step"], "step")
    doublet = _metrics(ax, flown["doublet"], "doublet")
    row: dict[str, Any] = {k: step.get(k) for k in ("rise_time_s", "settling_time_s",
                                                    "overshoot_pct", "peak_time_s",
                                                    "settling_min", "settling_max", "itae")}
    row["doublet_rms"] = doublet.get("rms_error")
    row["doublet_itae"] = doublet.get("itae")
    row["diverged"] = bool(step.get("diverged") or doublet.get("diverged"))
    return row


def load_tuned(axis: str, kind: str, directory: Path | str = TUNED_DIR
               ) -> tuple[ControllerSpec, dict[str, Any]] | None:
    """The GA-tuned controller controllers/tuned/<axis>_<kind>.json, or None if not tuned."""
    path = Path(directory) / f"{axis}_{kind.replace('-', '_')}.json"
    if not path.is_file():
        return None
    from .errors import InputError
    from .schema import TunedFile, read_json, validate
    d = read_json(path, "tuned controller file")
    m = validate(TunedFile, d, path)
    if m.loop != axis or m.controller.kind != kind:
        raise InputError(f"{path}: loop/controller.kind: the file holds a {m.controller.kind} "
                         f"of the {m.loop} loop; valid: a {kind} of the {axis} loop")
    c = m.controller
    spec = ControllerSpec(c.label, c.kind, c.kp, c.ki, c.kd, c.b, c.k1, c.k2,
                          c.source or str(path))
    return spec, d


def gains_from_genes(x: Sequence[float]) -> tuple[float, float, float]:
    """(Kp, Ki, Kd) of the GA's genes: the genes are the stabilising magnitudes, the gains
    in the airframe's sign are their negatives (module docstring)."""
    return -float(x[0]), -float(x[1]), -float(x[2])


def genes_from_gains(spec: ControllerSpec) -> np.ndarray:
    """The GA's genes of a controller: the inverse of :func:`gains_from_genes`."""
    return np.array([-spec.kp, -spec.ki, -spec.kd])


def classic_spec(axis: Axis) -> ControllerSpec:
    """Our classic PID for the axis, gains as stored: pitch from controllers/classical.json
    (scripts/design_classical.py), roll and yaw from controllers/axis_classic.json
    (scripts/design_axis_pid.py)."""
    from .loops import load_gains
    if axis.name == "pitch":
        g = load_gains("classical")["pitch_attitude_pid"]
        return ControllerSpec("classic_pid", "pid", g["kp"], g["ki"], g["kd"],
                              g.get("b", 1.0),
                              source="controllers/classical.json pitch_attitude_pid")
    path = controllers_dir() / "axis_classic.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: run scripts/design_axis_pid.py")
    from .errors import InputError
    from .schema import GainFile, read_json, validate
    loops = validate(GainFile, read_json(path, "gain file"), path).loops
    if axis.name not in loops:
        raise InputError(f"{path}: loops.{axis.name}: missing; valid: the gains of the "
                         f"{axis.name} loop (scripts/design_axis_pid.py)")
    g = loops[axis.name].gains
    return ControllerSpec("classic_pid", "pid", g["kp"], g["ki"], g["kd"], g.get("b", 1.0),
                          source=f"controllers/axis_classic.json {axis.name}")


def thesis_specs(axis: Axis) -> list[ControllerSpec]:
    """The thesis's classic PID of this loop (Table 6): printed in its controller's sign
    (surface = -PID), negated here into ours, the only place that converts."""
    th = axis.thesis["thesis_classic_pid"]
    return [ControllerSpec("thesis_classic_pid", "pid", -th["kp"], -th["ki"], -th["kd"],
                           source="thesis Table 6 classic PID (printed signs negated)")]


def comparison_specs(axis: Axis, tuned_dir: Path | str = TUNED_DIR
                     ) -> list[tuple[ControllerSpec, str]]:
    """The controllers compared on one axis, in the thesis's order, with a note for those
    not available (not tuned yet)."""
    classic = classic_spec(axis)
    rows: list[tuple[ControllerSpec, str]] = []
    t = load_tuned(axis.name, "fuzzy-pid", tuned_dir)
    if t:
        rows.append((t[0], ""))
    rows.append((ControllerSpec("fuzzy_pid", "fuzzy-pid", classic.kp, classic.ki, classic.kd,
                                classic.b, source="classic PID base gains, hand-set K1 K2"),
                 ""))
    t = load_tuned(axis.name, "pid", tuned_dir)
    if t:
        rows.append((t[0], ""))
    rows.append((classic, ""))
    rows.extend((s, "") for s in thesis_specs(axis))
    return rows


AXIS_REQUIREMENTS: Mapping[str, tuple[float, float]] = {
    "roll": (5.0, 1.0), "yaw": (10.0, 3.0)}
"""Our classic single-loop PID requirements for the 0.087 rad step on the linear model:
(overshoot %, 2 % settling s). Roll as fast as the bank loop of classical.json; yaw by
rudder alone is slow (the sideslip it makes is what turns the flight path)."""


def design_axis_pid(axis: Axis | str, x0: Sequence[float] = (1.0, 1.0, 0.1),
                    maxfev: int = 400) -> tuple[ControllerSpec, dict[str, Any]]:
    """Our classic PID of a single-axis loop: minimum ITAE with penalties where the
    overshoot or settling requirement (:data:`AXIS_REQUIREMENTS`) is violated, on the linear
    model at 15 m/s, 150 m with the same support loops and surface limit as the nonlinear
    flight (jsbcub.linear_sim runs the same autopilot code)."""
    from scipy.optimize import minimize

    from .linear_sim import LinearSimulation
    from .linearize import linearize
    from .metrics import requirement_cost
    ax = get_axis(axis) if isinstance(axis, str) else axis
    max_os, max_ts = AXIS_REQUIREMENTS[ax.name]
    fl = _flight(15.0, 150.0, "classical")
    ls = LinearSimulation(linearize(fl.sim, fl.trim), fl.trim, dt=0.01, engine_tau_s=0.3)
    tr = fl.trim
    base = {"theta": tr.theta_rad, "phi": tr.phi_rad, "psi": float(tr.state[8]),
            "airspeed": tr.airspeed_mps, "altitude": tr.altitude_m}

    def run(z: np.ndarray) -> tuple[float, dict]:
        spec = ControllerSpec("design", "pid", *gains_from_genes(z))
        ap = axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr)
        refs = dict(base)
        refs[ax.signal] = base[ax.signal] + STEP_RAD
        log = ls.fly(ap, lambda t: refs, STEP_S)
        y = log.signal(ax.signal)
        return requirement_cost(log.time_s, y, base[ax.signal] + STEP_RAD, base[ax.signal],
                                max_os, max_ts, 2 * STEP_S)

    scale = np.array([1.0, 1.0, 0.1])
    res = minimize(lambda z: run(np.abs(z) * scale)[0], np.asarray(x0, float) / scale,
                   method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-8,
                                                  "maxfev": maxfev})
    z = np.abs(res.x) * scale
    cost, m = run(z)
    spec = ControllerSpec("classic_pid", "pid", *gains_from_genes(z),
                          source=f"scripts/design_axis_pid.py ({ax.name})")
    return spec, {"requirement": f"0.087 rad step on the linear model: overshoot <= "
                                 f"{max_os} %, settling <= {max_ts} s",
                  "method": "PID (airframe sign), minimum ITAE with requirement penalties, "
                            "Nelder-Mead", "cost": cost,
                  "achieved_linear": {k: (float(v) if math.isfinite(v) else None)
                                      for k, v in m.items()}}
