"""ANFIS flight controllers (thesis chapter 7): each learns the surface command of classical
loops from three chosen inputs, and flies in their place.

Every controller is a :class:`~jsbcub.autopilot.Loop` wrapping one trained
:class:`~jsbcub.anfis.ANFIS` per surface it drives (3 inputs x 3 Gaussian MFs = 27 rules,
first order, as the thesis). The teacher is the classical autopilot of
``controllers/classical.json`` flown on the nonlinear JSBSim model
(:mod:`jsbcub.anfis.data` records it); the target is the command the replaced loops wrote,
a delta from trim in rad, taken before the loops' own output saturation (the controller
applies the same saturation: elevator 0.40, aileron 0.30, rudder 0.35 rad).

A static map cannot hold a PID's integral state (nor a filter's). So the loop keeps those
states itself, in :class:`Features`, run beside the teacher when recording and the same
in flight, and the ANFIS is the static map after them. Two ways are used, as the thesis's
inputs allow: the error integral as an input (``pitch``, ``lateral_bank_sideslip``), or an
outer integrator outside the map, its term ``Ki * integral`` (the teacher's Ki) added to
the ANFIS output (the sideslip integral of variants 2 and 3, whose three inputs the thesis
fixes). Integrators use the teacher's back-calculation anti-windup on the controller's
own saturation excess.

==============================  ==========================================  ====================
controller (thesis variant)     inputs -> output                            replaces
==============================  ==========================================  ====================
``pitch`` (longitudinal)        e_theta_w, de_theta, int_e_theta -> elevator pitch_attitude_pid
``lateral_bank_sideslip`` (1)   e_phi, int_e_phi, p -> aileron;             roll_attitude,
                                e_beta, int_e_beta, r_washout -> rudder     sideslip_hold,
                                                                            yaw_damper
``lateral_yaw_rudder`` (2)      r_cmd, phi, r -> rudder (+ outer sideslip   sideslip_hold,
                                integrator)                                 yaw_damper
``lateral_roll_sideslip`` (3)   p, e_phi, beta -> aileron;                  roll_attitude,
                                phi, e_phi, beta -> rudder (+ outer         sideslip_hold
                                sideslip integrator)
==============================  ==========================================  ====================

* ``pitch``: the thesis's "error, change of error and a third input". The error is the
  teacher's set-point-weighted error ``e_theta_w = b (theta_ref - theta_trim) - (theta -
  theta_trim)`` (b of its 2-DOF PID): with the plain error the command would also depend
  on theta_ref alone, a fourth input. Its rate ``de_theta`` is -dtheta/dt through the
  teacher's derivative filter (the rate of the error for a constant reference). The third
  input is the error integral ``int_e_theta``: without it the map has no integral action
  and leaves a steady error. The teacher is linear in these three, so the ANFIS
  reproduces it to round-off.
* ``lateral_bank_sideslip``: bank and sideslip control, the whole lateral autopilot learnt
  from the states of the teacher's roll loop (bank error, its integral, roll rate) and of
  its sideslip PI plus yaw damper (sideslip error, its integral, yaw rate through the
  teacher's washout s/(s + cutoff)). The rudder is linear in its inputs (learnt to
  round-off); the aileron holds the roll loop's roll-rate-command limit, a nonlinearity
  the three MFs per input only approximate.
* ``lateral_yaw_rudder``: the thesis's inputs "yaw command, roll angle, yaw rate", with
  the yaw command the yaw rate of a level coordinated turn at the commanded bank,
  ``r_cmd = g sin(phi_ref) / V``. The teacher's rudder feeds back sideslip and the yaw
  damper's filter state, which are not inputs: the imitation is structurally poor
  (training RMSE about 2/3 of the target's RMS). The sideslip integral is kept outside
  the map so that steady sideslip still goes to zero. (Using the present bank instead of
  the commanded one puts the inputs on a curve that moves with airspeed; flown at 20 m/s
  that model let the sideslip reach 17-20 deg.)
* ``lateral_roll_sideslip``: the thesis's "roll angle, roll error, sideslip" for both
  surfaces, with two measured changes. The aileron takes the roll rate instead of the roll
  angle: the teacher's aileron does not depend on the roll angle but damps with roll rate,
  and with (phi, e_phi, beta) the learnt aileron overshot a 20 deg bank step by 430 %
  (rolled over). The yaw damper stays classical, as the inner damper of the thesis's roll
  autopilot, and the sideslip integral is outside the map: with the thesis's inputs and no
  yaw damping the heading step became a +/-8 deg lateral limit cycle.

Files: ``controllers/anfis/<name>.json`` holds one controller: its inputs, feature
parameters and, for each output, the outer integrator (or null) and the model document
that :meth:`ANFIS.save` writes (:meth:`ANFIS.from_dict` reads it), with the provenance of
the training (data file and its SHA-256, seed, epochs, training and checking RMSE, date,
git commit). :func:`build_anfis_loop` loads it by name; a scenario names it
``"anfis:<name>"`` (this module registers the family with :mod:`jsbcub.loops`).
:mod:`jsbcub.anfis.train` trains the controllers and writes the scenarios that fly them.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..autopilot import Loop, Measurement
from ..controllers import washout
from ..loops import register_family
from ..resources import _at_import, controllers_dir
from .model import ANFIS

__all__ = ["ANFISController", "ControllerSpec", "Features", "FEATURES", "FEATURE_PARAMS",
           "INTEGRAL_CHANNEL", "OutputSpec",
           "SPECS", "CHANNEL_LIMITS", "THESIS_RMSE", "MODELS_DIR", "build_anfis_loop",
           "load_controller", "available_controllers", "trained_controllers",
           "controller_path", "get_spec", "models_dir"]

MODELS_DIR = _at_import("controllers", "anfis")     # jsbcub.resources
FORMAT_NAME = "jsbcub.anfis_controller"
FORMAT_VERSION = 1
G = 9.80665
#: Output saturation of each surface, rad: the limits of the teacher loops.
CHANNEL_LIMITS = {"elevator": 0.40, "aileron": 0.30, "rudder": 0.35}
#: Training RMSE the thesis reports (sec. 7.4.1, 7.4.2; units not stated there).
THESIS_RMSE = {"longitudinal": 4.0796e-5, "lateral": 7.2742e-4}

#: Every input a controller may use: name -> description (SI units, rad).
FEATURES: dict[str, str] = {
    "e_theta_w": "set-point-weighted pitch error b (theta_ref - theta_trim) - "
                 "(theta - theta_trim), rad",
    "de_theta": "rate of the pitch error for a constant reference, -dtheta/dt through the "
                "teacher's derivative filter N/(s + N), rad/s",
    "int_e_theta": "integral of the pitch error theta_ref - theta (with the teacher's "
                   "anti-windup), rad s",
    "q": "pitch rate, rad/s",
    "e_phi": "bank error phi_ref - phi, rad",
    "int_e_phi": "integral of the bank error, rad s",
    "p": "roll rate, rad/s",
    "e_beta": "sideslip error beta_ref - beta, rad",
    "int_e_beta": "integral of the sideslip error (with the teacher's anti-windup), rad s",
    "r_washout": "yaw rate through the teacher's washout s/(s + cutoff), rad/s",
    "r_cmd": "yaw command: yaw rate of a level coordinated turn at the commanded bank, "
             "g sin(phi_ref) / V, rad/s",
    "phi": "bank angle, rad",
    "r": "yaw rate, rad/s",
    "beta": "sideslip angle, rad",
}
#: Which surface drives the anti-windup of which integral.
INTEGRAL_CHANNEL = {"int_e_theta": "elevator", "int_e_phi": "aileron",
                    "int_e_beta": "rudder"}
#: Parameters of :class:`Features` (taken from the teacher when recording, stored in the
#: controller file).
FEATURE_PARAMS = ("b_theta", "n_derivative_radps", "washout_cutoff_radps",
                  "aw_int_e_theta", "aw_int_e_phi", "aw_int_e_beta")


@dataclass(frozen=True)
class OutputSpec:
    """One ANFIS model: the surface it drives and its inputs (names of :data:`FEATURES`).
    ``outer_integral``: an error integral (``int_e_*``) kept outside the map, its term
    ``Ki I`` (the teacher's Ki) added to the ANFIS output; the ANFIS then learns the
    teacher's command minus that term."""

    channel: str
    inputs: tuple[str, ...]
    outer_integral: str | None = None


@dataclass(frozen=True)
class ControllerSpec:
    """What a controller learns, from which teacher, and how its data are excited.

    ``teacher_loops``: the classical loops flown while recording (outer to inner, names of
    :data:`jsbcub.loops.LOOP_BUILDERS`); ``replaces``: those whose surface commands the
    controller learns and takes over. ``excite``: reference signals excited in the data
    (``"theta"``, ``"phi"``, ``"beta"``); ``inject``: surfaces on which a small multisine is
    added to the teacher's command while recording (it moves the states independently of
    the references, so the data fill more of the input space; it is not in the target).
    ``both_roll_modes``: the teacher's roll loop flies a random half of the flights with
    the roll-rate limit it has under heading hold (0.25 rad/s) instead of its own 1.5
    rad/s (for a controller that leaves the aileron to that loop, so that its data hold
    slow roll-ins too). ``axis``: ``"longitudinal"`` or ``"lateral"`` (which thesis RMSE
    it is compared with)."""

    name: str
    description: str
    axis: str
    outputs: tuple[OutputSpec, ...]
    teacher_loops: tuple[str, ...]
    replaces: tuple[str, ...]
    excite: tuple[str, ...]
    inject: tuple[str, ...] = ()
    both_roll_modes: bool = False
    n_flights: int = 12
    n_check: int = 3
    flight_duration_s: float = 20.0

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(o.channel for o in self.outputs)

    @property
    def features(self) -> tuple[str, ...]:
        """The distinct inputs (and outer integrals) of all outputs, in first-use order:
        the columns of the controller's dataset."""
        out: list[str] = []
        for o in self.outputs:
            out += [n for n in (*o.inputs, o.outer_integral) if n and n not in out]
        return tuple(out)

    def loops(self, outer: Sequence[str] = ()) -> list[str]:
        """The teacher's loop list with the replaced loops swapped for ``anfis:<name>``
        (at the place of the first one), preceded by ``outer`` loops (e.g. heading_hold)."""
        out = list(outer)
        for lp in self.teacher_loops:
            if lp in self.replaces:
                if f"anfis:{self.name}" not in out:
                    out.append(f"anfis:{self.name}")
            else:
                out.append(lp)
        return out


_LONG_TEACHER = ("pitch_attitude_pid", "airspeed_hold", "roll_attitude", "yaw_damper")
_LAT_TEACHER = ("roll_attitude", "sideslip_hold", "yaw_damper", "altitude_hold",
                "pitch_attitude_pid", "airspeed_hold")

SPECS: dict[str, ControllerSpec] = {s.name: s for s in (
    ControllerSpec(
        "pitch", "longitudinal pitch-attitude controller: (weighted pitch error, its "
        "rate, its integral) -> elevator", "longitudinal",
        (OutputSpec("elevator", ("e_theta_w", "de_theta", "int_e_theta")),),
        _LONG_TEACHER, ("pitch_attitude_pid",), ("theta",), flight_duration_s=20.0),
    ControllerSpec(
        "lateral_bank_sideslip", "bank and sideslip control (thesis variant 1): (bank "
        "error, its integral, roll rate) -> aileron; (sideslip error, its integral, "
        "washed-out yaw rate) -> rudder", "lateral",
        (OutputSpec("aileron", ("e_phi", "int_e_phi", "p")),
         OutputSpec("rudder", ("e_beta", "int_e_beta", "r_washout"))),
        _LAT_TEACHER, ("roll_attitude", "sideslip_hold", "yaw_damper"), ("phi", "beta"),
        ("aileron", "rudder"), flight_duration_s=24.0),
    ControllerSpec(
        "lateral_yaw_rudder", "thesis variant 2: (yaw command, roll angle, yaw rate) -> "
        "rudder; the aileron stays with the classical roll loop", "lateral",
        (OutputSpec("rudder", ("r_cmd", "phi", "r"), outer_integral="int_e_beta"),),
        _LAT_TEACHER, ("sideslip_hold", "yaw_damper"), ("phi",), ("aileron", "rudder"),
        both_roll_modes=True, n_flights=16, n_check=4, flight_duration_s=24.0),
    ControllerSpec(
        "lateral_roll_sideslip", "thesis variant 3: (roll angle, roll error, sideslip) -> "
        "aileron and rudder (two ANFIS models)", "lateral",
        (OutputSpec("aileron", ("p", "e_phi", "beta")),
         OutputSpec("rudder", ("phi", "e_phi", "beta"), outer_integral="int_e_beta")),
        _LAT_TEACHER, ("roll_attitude", "sideslip_hold"), ("phi",),
        ("aileron", "rudder"), flight_duration_s=24.0),
)}


def available_controllers() -> list[str]:
    """The names of the controllers that can be trained and flown."""
    return list(SPECS)


def get_spec(name: str) -> ControllerSpec:
    """The spec of a controller; ValueError listing the valid names otherwise."""
    if name not in SPECS:
        raise ValueError(f"unknown ANFIS controller {name!r}; available: "
                         f"{', '.join(SPECS)}")
    return SPECS[name]


# -- where the trained files live ----------------------------------------------------------
_dir_override: list[Path] = []


@contextlib.contextmanager
def models_dir(path: Path | str) -> Iterator[Path]:
    """Within the block, controllers are read from (and trained into) ``path`` instead of
    ``controllers/anfis/`` (what ``--models-dir`` of the CLI does; scenarios naming
    ``anfis:<name>`` resolve there too)."""
    p = Path(path)
    _dir_override.append(p)
    try:
        yield p
    finally:
        _dir_override.pop()


def _models_dir(d: Path | str | None) -> Path:
    if d is not None:
        return Path(d)
    return _dir_override[-1] if _dir_override else controllers_dir() / "anfis"


def controller_path(name: str, directory: Path | str | None = None) -> Path:
    """``<models dir>/<name>.json``."""
    return _models_dir(directory) / f"{get_spec(name).name}.json"


def trained_controllers(directory: Path | str | None = None) -> list[str]:
    """The known controllers that have a trained file in the models directory."""
    d = _models_dir(directory)
    return [n for n in SPECS if (d / f"{n}.json").is_file()]


# -- the input layer, shared by recording and flying -----------------------------------------
class Features:
    """Every input of :data:`FEATURES` from a measurement and the references, with the
    states the loop keeps: the error integrals, the pitch-rate filter and the yaw-rate
    washout (the teacher's own dynamic elements; the ANFIS is the static map after them).

    Per step, :meth:`update` returns the inputs (the integrals as they were before this
    step, as the teacher's PIDs use them), then :meth:`integrate` advances the integrals
    with back-calculation anti-windup as the teacher's PIDs do,
    ``I += dt (e + aw (u_sat - u_raw))``, ``aw = 1 / (Ki Tt)`` of the teacher loop and
    ``u_sat - u_raw`` the saturation excess of the integral's surface. References default
    to trim (theta_trim, wings level, zero sideslip) when absent.

    Parameters: ``theta_trim_rad`` (of the trim flown), and :data:`FEATURE_PARAMS`:
    ``b_theta`` (set-point weight), ``n_derivative_radps`` (derivative filter),
    ``washout_cutoff_radps``, ``aw_<integral>`` (anti-windup gains, 0 = none)."""

    def __init__(self, theta_trim_rad: float, b_theta: float = 1.0,
                 n_derivative_radps: float = 40.0, washout_cutoff_radps: float = 1.0,
                 aw_int_e_theta: float = 0.0, aw_int_e_phi: float = 0.0,
                 aw_int_e_beta: float = 0.0) -> None:
        vals = {"theta_trim_rad": theta_trim_rad, "b_theta": b_theta,
                "aw_int_e_theta": aw_int_e_theta, "aw_int_e_phi": aw_int_e_phi,
                "aw_int_e_beta": aw_int_e_beta}
        for k, v in vals.items():
            if not math.isfinite(v):
                raise ValueError(f"feature parameter {k} = {v!r} must be finite")
        for k, v in (("n_derivative_radps", n_derivative_radps),
                     ("washout_cutoff_radps", washout_cutoff_radps)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"feature parameter {k} = {v!r} must be a positive number "
                                 "(rad/s)")
        self.theta_trim = float(theta_trim_rad)
        self.b_theta = float(b_theta)
        self.n = float(n_derivative_radps)
        self.washout_cutoff = float(washout_cutoff_radps)
        self.aw = {"int_e_theta": float(aw_int_e_theta), "int_e_phi": float(aw_int_e_phi),
                   "int_e_beta": float(aw_int_e_beta)}
        self._washout = washout(1.0, self.washout_cutoff)
        self.reset()

    def params(self) -> dict[str, float]:
        """The :data:`FEATURE_PARAMS` (what a controller file stores)."""
        return {"b_theta": self.b_theta, "n_derivative_radps": self.n,
                "washout_cutoff_radps": self.washout_cutoff,
                **{f"aw_{k}": v for k, v in self.aw.items()}}

    def reset(self) -> None:
        self.integrals = dict.fromkeys(INTEGRAL_CHANNEL, 0.0)
        self._errors = dict.fromkeys(INTEGRAL_CHANNEL, 0.0)
        self._washout.reset()
        self._d = 0.0
        self._prev: float | None = None

    def update(self, m: Measurement, refs: Mapping[str, float], dt: float
               ) -> dict[str, float]:
        th_ref = refs.get("theta", self.theta_trim)
        phi_ref = refs.get("phi", 0.0)
        e_phi = phi_ref - m.phi
        e_beta = refs.get("beta", 0.0) - m.beta
        self._errors = {"int_e_theta": th_ref - m.theta, "int_e_phi": e_phi,
                        "int_e_beta": e_beta}
        # the teacher's filtered derivative on the measurement, backward Euler (pid.py)
        s = -m.theta
        if self._prev is None:
            self._prev = s
        self._d = (self._d + self.n * (s - self._prev)) / (1.0 + self.n * dt)
        self._prev = s
        tt = self.theta_trim
        return {
            "e_theta_w": self.b_theta * (th_ref - tt) - (m.theta - tt),
            "de_theta": self._d,
            "int_e_theta": self.integrals["int_e_theta"],
            "q": m.q,
            "e_phi": e_phi,
            "int_e_phi": self.integrals["int_e_phi"],
            "p": m.p,
            "e_beta": e_beta,
            "int_e_beta": self.integrals["int_e_beta"],
            "r_washout": self._washout.filter(m.r, dt),
            "r_cmd": G * math.sin(phi_ref) / max(m.airspeed, 5.0),
            "phi": m.phi,
            "r": m.r,
            "beta": m.beta,
        }

    def integrate(self, dt: float, excess: Mapping[str, float] | None = None) -> None:
        """Advance the error integrals by dt; ``excess[channel] = u_sat - u_raw`` of the
        surfaces (missing = 0, not saturated)."""
        excess = excess or {}
        for k, ch in INTEGRAL_CHANNEL.items():
            self.integrals[k] += dt * (self._errors[k] + self.aw[k] * excess.get(ch, 0.0))


# -- the flying loop -------------------------------------------------------------------------
class ANFISController(Loop):
    """A trained ANFIS controller as an autopilot loop: adds its saturated surface commands
    (deltas from trim, rad) to ``cmd``.

    Each model's inputs are clipped to the range of its training data (its universe of
    discourse): beyond it a first-order Sugeno map extrapolates its edge rules' linear
    consequents, which nothing in the data constrains (flown unclipped in turbulence, the
    ``lateral_bank_sideslip`` aileron reversed at a 50 deg bank error and rolled the
    aircraft over). An integral that is a map input is held within that range too, which
    is its anti-windup where the teacher's (on its roll-rate command) cannot be copied."""

    def __init__(self, spec: ControllerSpec, models: Mapping[str, ANFIS],
                 features: Features, integral_gains: Mapping[str, float] | None = None
                 ) -> None:
        self.spec = spec
        self.name = f"anfis:{spec.name}"
        missing = [o.channel for o in spec.outputs if o.channel not in models]
        if missing:
            raise ValueError(f"controller {spec.name!r}: no model for {', '.join(missing)}")
        for o in spec.outputs:
            if models[o.channel].n_inputs != len(o.inputs):
                raise ValueError(f"controller {spec.name!r}: the {o.channel} model has "
                                 f"{models[o.channel].n_inputs} inputs, the spec "
                                 f"{len(o.inputs)} ({', '.join(o.inputs)})")
        gains = dict(integral_gains or {})
        for o in spec.outputs:
            if o.outer_integral and o.outer_integral not in gains:
                raise ValueError(f"controller {spec.name!r}: no gain for the outer integral "
                                 f"{o.outer_integral} of the {o.channel} output")
        self.models = dict(models)
        self.features = features
        self.integral_gains = gains
        self._outs = [(o.channel, o.inputs, self.models[o.channel], CHANNEL_LIMITS[o.channel],
                       o.outer_integral, gains.get(o.outer_integral or "", 0.0),
                       self.models[o.channel].input_min[None, :],
                       self.models[o.channel].input_max[None, :])
                      for o in spec.outputs]
        # integrals used as map inputs are held within the range the map was trained on
        self._clamps: dict[str, tuple[float, float]] = {}
        for o in spec.outputs:
            lo, hi = self.models[o.channel].input_min, self.models[o.channel].input_max
            for j, n in enumerate(o.inputs):
                if n in INTEGRAL_CHANNEL:
                    a, b = self._clamps.get(n, (-math.inf, math.inf))
                    self._clamps[n] = (max(a, float(lo[j])), min(b, float(hi[j])))
        self.last_output: dict[str, float] = {}

    def reset(self) -> None:
        self.features.reset()
        self.last_output = {}

    def step(self, m: Measurement, refs: dict[str, float], cmd: dict[str, float],
             dt: float) -> None:
        f = self.features.update(m, refs, dt)
        excess = {}
        for ch, names, model, lim, outer, ki, lo, hi in self._outs:
            x = np.minimum(np.maximum(np.array([[f[n] for n in names]]), lo), hi)
            u = float(model.predict(x)[0])
            if outer:
                u += ki * f[outer]
            us = min(max(u, -lim), lim)
            excess[ch] = us - u
            cmd[ch] += us
            self.last_output[ch] = us
        self.features.integrate(dt, excess)
        ints = self.features.integrals
        for n, (a, b) in self._clamps.items():
            ints[n] = min(max(ints[n], a), b)


def load_controller(name: str, trim: Any, directory: Path | str | None = None
                    ) -> ANFISController:
    """The trained controller ``name`` at a trim point (a :class:`~jsbcub.trim.TrimResult`
    or anything with ``theta_rad``): reads ``<models dir>/<name>.json``, validating it."""
    spec = get_spec(name)
    path = controller_path(name, directory)
    if not path.is_file():
        have = trained_controllers(directory)
        raise FileNotFoundError(
            f"no trained ANFIS controller {name!r}: {path} does not exist (train it with "
            f"`jsbcub anfis train {name}`; trained in {path.parent}: "
            f"{', '.join(have) if have else 'none'})")
    from ..schema import AnfisControllerFile, read_json, validate
    doc = read_json(path, "ANFIS controller file")
    validate(AnfisControllerFile, doc, path)     # keys, types, finite numbers: InputError
    models, fp, gains = _parse_controller(doc, spec, path)
    return ANFISController(spec, models, Features(float(trim.theta_rad), **fp), gains)


def build_anfis_loop(name: str, trim: Any) -> Loop:
    """The loop of a scenario's ``"anfis:<name>"``: :func:`load_controller` from the
    models directory (``controllers/anfis/`` unless :func:`models_dir` says otherwise)."""
    return load_controller(name, trim)


# a scenario's "anfis:<name>" loops: this module is jsbcub.loops.LOOP_FAMILIES["anfis"]
register_family("anfis", build_anfis_loop, available_controllers,
                "a trained ANFIS controller in controllers/anfis/")


def _parse_controller(doc: Any, spec: ControllerSpec, path: Path
                      ) -> tuple[dict[str, ANFIS], dict[str, float], dict[str, float]]:
    def bad(msg: str) -> ValueError:
        from ..errors import InputError
        return InputError(f"{path}: {msg}; valid: a controller file written by `jsbcub anfis "
                          f"train {spec.name}`")

    if not isinstance(doc, dict):
        raise bad("must hold a JSON object")
    keys = {"format", "format_version", "name", "description", "replaces",
            "feature_params", "outputs", "provenance"}
    if set(doc) != keys:
        miss, extra = sorted(keys - set(doc)), sorted(set(doc) - keys)
        raise bad(f"missing field {miss[0]!r}" if miss else f"unexpected field {extra[0]!r}")
    if doc["format"] != FORMAT_NAME or doc["format_version"] != FORMAT_VERSION:
        raise bad(f"not a {FORMAT_NAME} v{FORMAT_VERSION} file (format {doc['format']!r}, "
                  f"version {doc['format_version']!r})")
    if doc["name"] != spec.name:
        raise bad(f"field 'name' is {doc['name']!r}, expected {spec.name!r}")
    fp = doc["feature_params"]
    if not isinstance(fp, dict) or set(fp) != set(FEATURE_PARAMS):
        raise bad(f"field 'feature_params' must have exactly {', '.join(FEATURE_PARAMS)}")
    for k, v in fp.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise bad(f"field 'feature_params.{k}' must be a finite number, got {v!r}")
    outs = doc["outputs"]
    if not isinstance(outs, list) or len(outs) != len(spec.outputs):
        raise bad(f"field 'outputs' must list {len(spec.outputs)} model(s) "
                  f"({', '.join(spec.channels)})")
    models, gains = {}, {}
    for i, (o, want) in enumerate(zip(outs, spec.outputs, strict=True)):
        if not isinstance(o, dict) or set(o) != {"channel", "inputs", "outer_integral",
                                                 "model"}:
            raise bad(f"field 'outputs[{i}]' must have exactly channel, inputs, "
                      "outer_integral, model")
        if o["channel"] != want.channel or o["inputs"] != list(want.inputs):
            raise bad(f"field 'outputs[{i}]': {o['channel']!r} from {o['inputs']!r}, the "
                      f"spec says {want.channel!r} from {list(want.inputs)!r}")
        oi = o["outer_integral"]
        if want.outer_integral is None:
            if oi is not None:
                raise bad(f"field 'outputs[{i}].outer_integral' must be null")
        else:
            if (not isinstance(oi, dict) or set(oi) != {"input", "gain"}
                    or oi["input"] != want.outer_integral
                    or isinstance(oi["gain"], bool) or not isinstance(oi["gain"], int | float)
                    or not math.isfinite(oi["gain"])):
                raise bad(f"field 'outputs[{i}].outer_integral' must be {{\"input\": "
                          f"\"{want.outer_integral}\", \"gain\": <finite number>}}")
            gains[oi["input"]] = float(oi["gain"])
        try:
            models[want.channel] = ANFIS.from_dict(o["model"])
        except ValueError as exc:
            raise bad(f"field 'outputs[{i}].model': {exc}") from exc
    return models, {k: float(v) for k, v in fp.items()}, gains
